"""The circuit cross-check of issue 7 (docs/circuit.md): the deck that
ankle-netlist writes, simulated by ngspice, against the FMU through fmpy at
relative tolerance 1e-8, for case 2 in mode 1 and case 1 in both modes.

Bounds: max angle difference below 0.01 deg, tendon forces within 0.1 % of
F0, on the 1 ms output grid from 1 ms to 0.2 s.

Skips only when ngspice is not installed (scripts/test installs it); every
other problem (no FMU, a failing writer or ngspice run) fails. The table of
docs/circuit.md is written to out/circuit/comparison.md and printed
(pytest -s shows it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import circuit  # noqa: E402  (tests/circuit/circuit.py)

pytestmark = pytest.mark.skipif(
    circuit.ngspice() is None,
    reason="ngspice is not installed (Debian package ngspice; scripts/test installs it)",
)

RESULTS: dict[tuple[int, int], circuit.Comparison] = {}


@pytest.fixture(scope="module")
def fmu():
    path = circuit.fmu_path()
    if not path.is_file():
        pytest.fail(f"no FMU at {path}: build it with `cargo run -p fmu-pack --release` "
                    "or point ANKLE_FMU at one", pytrace=False)
    return path


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("circuit")


@pytest.mark.parametrize("case,mode", circuit.RUNS, ids=[f"case{c}-mode{m}" for c, m in circuit.RUNS])
def test_ngspice_matches_fmu(case, mode, fmu, workdir):
    deck = circuit.write_deck(case, mode, workdir)
    spice, t_spice, _log = circuit.run_ngspice(deck)
    result, t_fmu = circuit.run_fmu(case, mode, fmu=fmu)
    c = circuit.compare(spice, result, case, mode)
    c.spice_s, c.fmu_s = t_spice, t_fmu
    RESULTS[(case, mode)] = c
    print(c.describe())
    assert c.rows == round(0.2 / circuit.STEP), f"{c.rows} rows"
    assert c.angle_deg < circuit.ANGLE_BOUND_DEG, c.describe()
    for m, v in c.force.items():
        assert v < circuit.FORCE_BOUND_F0, f"{m}: {c.describe()}"


def test_deck_documents_every_element(workdir):
    """Every element line of the deck has a comment line right above it."""
    deck = circuit.write_deck(1, 1, workdir)
    lines = deck.read_text().splitlines()[1:]  # the first line is the title
    lines = lines[: lines.index(".control")]  # ngspice commands follow
    assert any(l.startswith("Cw w 0 ") for l in lines) and any(l.startswith("Bm_soleus 0 w I=") for l in lines)
    for i, line in enumerate(lines):
        if line and line[0].isalpha():
            assert i > 0 and lines[i - 1].startswith("*"), f"element without a comment: {line}"


def test_write_table():
    """Writes the comparison table (after the comparisons ran)."""
    if len(RESULTS) < len(circuit.RUNS):
        pytest.skip("the comparisons did not all run")
    table = circuit.markdown_table([RESULTS[r] for r in circuit.RUNS])
    out = circuit.ROOT / "out" / "circuit"
    out.mkdir(parents=True, exist_ok=True)
    text = f"{circuit.ngspice_version()}, FMU at relative tolerance {circuit.FMU_TOLERANCE}\n\n{table}\n"
    (out / "comparison.md").write_text(text)
    print("\n" + text)
