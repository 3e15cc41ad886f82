"""The FMI Cross-Check files (issue 11): scripts/cross_check.py writes them
from a real run of the packed FMU and fmpy's cross-check validator accepts
them; a reference that the FMU does not reproduce is refused."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import cross_check  # noqa: E402  (scripts/cross_check.py)


def test_cross_check_files_are_written_and_valid(fmu_path, tmp_path):
    assert cross_check.main(["--fmu", str(fmu_path), "--out", str(tmp_path)]) == 0
    dirs = sorted(tmp_path.glob("fmus/2.0/cs/*/ankle-fmu/*/ankle"))
    assert dirs, "no Cross-Check folder written"
    model_dir = dirs[0]
    names = sorted(p.name for p in model_dir.iterdir())
    assert names == ["ReadMe.txt", "ankle.fmu", "ankle_in.csv", "ankle_ref.csv", "ankle_ref.opt"]
    ref = np.genfromtxt(model_dir / "ankle_ref.csv", delimiter=",", names=True, deletechars="")
    assert ref["time"][0] == 0.0 and abs(ref["time"][-1] - 0.2) < 1e-12
    assert len(ref) == 201
    assert 0.27 < ref["ankle.angle"][-1] < 0.30

    # The validator is not a formality: a reference 10 % off is refused.
    path = model_dir / "ankle_ref.csv"
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    col = header.index("ankle.angle")
    tampered = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[col] = repr(float(cells[col]) * 1.1 + 0.01)
        tampered.append(",".join(cells))
    path.write_text("\n".join(tampered) + "\n")
    problems = cross_check.check_folder(model_dir)
    assert any("ankle.angle" in p for p in problems), problems
