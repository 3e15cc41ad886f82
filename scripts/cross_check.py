#!/usr/bin/env python3
"""Write the FMI Cross-Check files for ankle.fmu from a real run, and check
them with fmpy's cross-check validator.

    .venv/bin/python scripts/cross_check.py [--fmu FMU] [--out DIR]

Simulates the thesis's case 2 with fmpy (scripts/run_case.py) and writes,
for each platform the FMU has a binary for among the Cross-Check platforms
(linux64, win64, ...), the vendor-repository folder

    DIR/fmus/2.0/cs/<platform>/ankle-fmu/<version>/ankle/
        ankle.fmu  ankle_ref.csv  ankle_in.csv  ankle_ref.opt  ReadMe.txt

(the layout and file rules of the FMI Cross-Check, as
fmpy.cross_check.validate_vendor_repo reads them). Then
validate_test_fmu() checks each folder, and a second fmpy run that uses
only the folder's own files (the _in.csv inputs and the _ref.opt options,
as an importing tool would) is checked against _ref.csv with fmpy's
validate_result(). Exits 1 on any problem. Default DIR: out/cross-check.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

import run_case  # noqa: E402

MODEL = "ankle"
CROSS_CHECK_PLATFORMS = ("c-code", "darwin64", "linux32", "linux64", "win32", "win64")
START, STOP, STEP, RELTOL = 0.0, 0.2, 1e-3, 1e-6
REFERENCE = ["ankle.angle", "ankle.angularVelocity", "ankle.moment"] + [
    f"{m}.tendonForce" for m in run_case.MUSCLES
]

README = """\
ankle: a muscle-driven human ankle (four Hill-type muscles, one degree of
freedom) as an FMI 2.0 Co-Simulation FMU, written in Rust (ankle-fmu {version}).

Experiment: the thesis's case 2 ("Application of Circuit Theory on Modeling
of Lower Leg Muscles"): soleus, gastrocnemius medialis and lateralis excited
at 0.02, tibialis anterior at 1, from 0 to 0.2 s. ankle_in.csv holds the
inputs (constant excitations; external moment and the prescribed-kinematics
inputs zero). ankle_ref.csv is the FMU's own result with 1 ms communication
steps at relative tolerance 1e-6 (ankle_ref.opt), computed by fmpy {fmpy}:
ankle angle [rad], angular velocity [rad/s], joint moment [N.m] and the four
tendon forces [N]. The FMU integrates internally with an adaptive Rosenbrock
method (RODAS4); no tool settings beyond the ref.opt are needed.

Made by scripts/cross_check.py of the ankle-fmu repository from a real run.
"""


def fmu_platforms(fmu: Path) -> list[str]:
    with zipfile.ZipFile(fmu) as z:
        folders = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2}
    return [p for p in CROSS_CHECK_PLATFORMS if p in folders]


def write_csv(path: Path, columns: dict) -> None:
    import numpy as np

    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def write_folder(model_dir: Path, fmu: Path, result, signal, version: str) -> None:
    import fmpy

    model_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy(fmu, model_dir / f"{MODEL}.fmu")
    write_csv(model_dir / f"{MODEL}_ref.csv", {"time": result["time"], **{n: result[n] for n in REFERENCE}})
    write_csv(model_dir / f"{MODEL}_in.csv", {n: signal[n] for n in signal.dtype.names})
    (model_dir / f"{MODEL}_ref.opt").write_text(
        f"StartTime,{START}\nStopTime,{STOP}\nStepSize,{STEP}\nRelTol,{RELTOL}\n"
    )
    (model_dir / "ReadMe.txt").write_text(README.format(version=version, fmpy=fmpy.__version__))


def check_folder(model_dir: Path) -> list[str]:
    """fmpy's checks of an exported FMU's folder, then an importer's run
    from the folder's own files validated against its _ref.csv."""
    from fmpy import simulate_fmu
    from fmpy.cross_check import validate_result
    from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu
    from fmpy.util import read_ref_opt_file

    problems = validate_test_fmu(str(model_dir))
    opts = read_ref_opt_file(str(model_dir / f"{MODEL}_ref.opt"))
    reference = read_csv(str(model_dir / f"{MODEL}_ref.csv"))
    inputs = read_csv(str(model_dir / f"{MODEL}_in.csv"))
    result = simulate_fmu(
        str(model_dir / f"{MODEL}.fmu"),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        relative_tolerance=opts["RelTol"],
        input=inputs,
        output=list(reference.dtype.names[1:]),
    )
    # validate_result answers None, or the first problem found.
    rejected = validate_result(result, reference, opts["StartTime"], opts["StopTime"])
    if rejected is not None:
        problems.append(f"{model_dir}: {rejected}")
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", type=Path, default=run_case.DEFAULT_FMU)
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "cross-check")
    args = ap.parse_args(argv)
    import tomllib

    version = tomllib.loads((ROOT / "Cargo.toml").read_text())["package"]["version"]
    platforms = fmu_platforms(args.fmu)
    if not platforms:
        print(f"cross_check: {args.fmu} has no binary for a Cross-Check platform", file=sys.stderr)
        return 1
    signal = run_case.read_input(2)
    result = run_case.simulate_case(args.fmu, 2, step=STEP, tolerance=RELTOL, stop_time=STOP, input_signal=signal)
    problems = []
    for platform in platforms:
        model_dir = args.out / "fmus" / "2.0" / "cs" / platform / "ankle-fmu" / version / MODEL
        if model_dir.exists():
            shutil.rmtree(model_dir)
        write_folder(model_dir, args.fmu, result, signal, version)
        found = check_folder(model_dir)
        problems += found
        print(f"cross_check: {model_dir}: " + ("FAILED" if found else "valid (fmpy.cross_check)"))
    for p in problems:
        print(f"cross_check: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
