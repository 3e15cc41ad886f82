"""Fixtures for the FMU tests: the FMU (from $ANKLE_FMU, default
target/fmu/ankle.fmu), extracted once, and a cached way to simulate it."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import run_case  # noqa: E402  (scripts/run_case.py)

MUSCLES = run_case.MUSCLES


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu"))
    if not path.is_file():
        pytest.fail(
            f"no FMU at {path}: build it with `cargo run -p fmu-pack --release` "
            "or point ANKLE_FMU at one",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def fmu_dir(fmu_path, tmp_path_factory) -> str:
    """The FMU extracted once for the whole session (fmpy would extract it
    again for every simulation)."""
    from fmpy import extract

    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("ankle_fmu")))


def non_finite_columns(result) -> list[str]:
    return [n for n in result.dtype.names if not np.all(np.isfinite(result[n]))]


@pytest.fixture(scope="session")
def simulate(fmu_dir, model_description):
    """simulate(case=2, control_mode=1, step=1e-3, tolerance=1e-6,
    constant=None, stop_time=0.2) -> fmpy result (every output and input).

    `constant` is a dict muscle -> excitation held from t = 0 (instead of the
    case's CSV file). Runs are cached for the session. Every run is checked
    for NaN and infinite values: a run that has any fails the test using it.
    """
    cache = {}

    def run(case=2, control_mode=1, step=1e-3, tolerance=1e-6, constant=None, stop_time=run_case.STOP_TIME):
        key = (case, control_mode, step, tolerance, tuple(sorted((constant or {}).items())), stop_time)
        if key not in cache:
            signal = None if constant is None else run_case.constant_input(constant, stop_time)
            result = run_case.simulate_case(
                fmu_dir,
                case,
                control_mode=control_mode,
                step=step,
                tolerance=tolerance,
                model_description=model_description,
                stop_time=stop_time,
                input_signal=signal,
            )
            bad = non_finite_columns(result)
            assert not bad, f"run {key}: NaN or infinite values in {bad}"
            assert result["time"][-1] == pytest.approx(stop_time, abs=1e-9), (
                f"run {key} stopped at t = {result['time'][-1]}"
            )
            cache[key] = result
        return cache[key]

    return run
