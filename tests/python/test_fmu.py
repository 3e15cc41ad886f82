"""The FMU as a file: its layout, its model description, fmpy's validation
and fmpy's command line."""

import csv
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from conftest import MUSCLES

MUSCLE_OUTPUTS = (
    "activation", "tendonForce", "fiberForce", "activeFiberForce", "passiveFiberForce",
    "fiberLength", "normFiberLength", "fiberVelocity", "tendonLength", "mtuLength",
    "pennationAngle", "momentArm", "moment",
)


def test_zip_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = sorted(i.filename for i in z.infolist() if not i.is_dir())
    assert names == [
        "binaries/linux64/ankle.so",
        "documentation/index.html",
        "modelDescription.xml",
    ]


def test_validate_fmu(fmu_path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_model_description(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "no CoSimulation element"
    assert md.coSimulation.modelIdentifier == "ankle"
    # Model Exchange from the same binary (issue 12).
    assert md.modelExchange is not None, "no ModelExchange element"
    assert md.modelExchange.modelIdentifier == "ankle"
    for interface in (md.modelExchange, md.coSimulation):
        assert interface.providesDirectionalDerivative
    assert md.coSimulation.maxOutputDerivativeOrder == 1
    assert md.numberOfEventIndicators == 46
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states[:2] == ["ankle.state.angle", "ankle.state.angularVelocity"]
    assert len(states) == 2 + 2 * len(MUSCLES)
    de = md.defaultExperiment
    assert de is not None, "no DefaultExperiment"
    assert (float(de.startTime), float(de.stopTime)) == (0.0, 0.2)
    assert float(de.stepSize) == pytest.approx(1e-3)
    assert float(de.tolerance) == pytest.approx(1e-6)


def test_variables(model_description):
    by_name = {v.name: v for v in model_description.modelVariables}
    missing, wrong = [], []

    def expect(name, causality, type_=None):
        v = by_name.get(name)
        if v is None:
            missing.append(name)
        elif v.causality != causality or (type_ is not None and v.type != type_):
            wrong.append(f"{name}: causality {v.causality}, type {v.type}; expected {causality}, {type_}")

    for m in MUSCLES:
        expect(f"{m}.excitation", "input", "Real")
        expect(f"{m}.enabled", "parameter", "Boolean")
        for o in MUSCLE_OUTPUTS:
            expect(f"{m}.{o}", "output", "Real")
    expect("ankle.externalMoment", "input", "Real")
    for o in ("angle", "angularVelocity", "moment"):
        expect(f"ankle.{o}", "output", "Real")
    expect("controlMode", "parameter", "Enumeration")
    expect("ankle.initialAngle", "parameter", "Real")
    expect("foot.inertia", "parameter", "Real")
    assert not missing, f"missing variables: {missing}"
    assert not wrong, "\n".join(wrong)
    for m in MUSCLES:
        assert float(by_name[f"{m}.excitation"].start) == pytest.approx(0.01)
    assert int(by_name["controlMode"].start) == 1


def test_fmpy_simulate_cli(fmu_path, tmp_path):
    out = tmp_path / "cli.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "fmpy", "simulate", str(fmu_path), "--output-file", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, f"fmpy simulate exited {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0].strip('"') == "time"
    assert "ankle.angle" in [h.strip('"') for h in header]
    assert data[0, 0] == 0.0
    assert data[-1, 0] == pytest.approx(0.2)
    assert np.all(np.isfinite(data)), "NaN or infinite values in the CLI's result"
