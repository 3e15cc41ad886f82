"""Helpers for the circuit cross-check (docs/circuit.md): write the ngspice
deck with ankle-netlist, run it with `ngspice -b`, run the same case through
the FMU with fmpy, and compare the two trajectories.

    .venv/bin/python tests/circuit/circuit.py      # prints the comparison table

The FMU is $ANKLE_FMU (default target/fmu/ankle.fmu); the netlist writer is
$ANKLE_NETLIST, or `cargo run --bin ankle-netlist` (the debug build that
`cargo test` leaves behind).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import run_case  # noqa: E402  (scripts/run_case.py)

MUSCLES = run_case.MUSCLES
F0 = {"soleus": 3549.0, "gasmed": 1558.0, "gaslat": 683.0, "tibant": 905.0}
ENABLED = {1: ("soleus",), 2: MUSCLES}
#: The runs the issue asks for: (case, control mode).
RUNS = ((2, 1), (1, 1), (1, 2))
#: Acceptance bounds: angle in degrees, tendon force as a fraction of F0.
ANGLE_BOUND_DEG = 0.01
FORCE_BOUND_F0 = 1e-3
FMU_TOLERANCE = 1e-8
STEP = 1e-3


def ngspice() -> str | None:
    return shutil.which("ngspice")


def ngspice_version() -> str:
    p = subprocess.run([ngspice(), "--version"], capture_output=True, text=True)
    return next((l.strip("* ").strip() for l in p.stdout.splitlines() if "ngspice-" in l), "ngspice")


def fmu_path() -> Path:
    return Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu"))


def netlist_command() -> list[str]:
    exe = os.environ.get("ANKLE_NETLIST")
    if exe:
        return [exe]
    return ["cargo", "run", "--quiet", "--bin", "ankle-netlist", "--"]


def write_deck(case: int, mode: int, workdir: Path, extra: list[str] | None = None) -> Path:
    """Writes the deck for a case into workdir/case<N>_mode<M>.cir (its data
    file is case<N>_mode<M>.data beside it) and returns its path."""
    stem = f"case{case}_mode{mode}"
    deck = workdir / f"{stem}.cir"
    cmd = netlist_command() + [
        "--case", str(case), "--mode", str(mode),
        "--data-file", f"{stem}.data", "-o", str(deck),
    ] + (extra or [])
    subprocess.run(cmd, cwd=ROOT, check=True)
    return deck


def read_data(path: Path) -> dict[str, np.ndarray]:
    """Reads a wrdata file (wr_singlescale, wr_vecnames): a header of vector
    names, then one row per output time."""
    with open(path) as f:
        names = f.readline().split()
    data = np.loadtxt(path, skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def run_ngspice(deck: Path) -> tuple[dict[str, np.ndarray], float, str]:
    """Runs `ngspice -b deck` in the deck's directory; returns the data, the
    wall-clock run time in s, and ngspice's log."""
    t0 = time.perf_counter()
    p = subprocess.run([ngspice(), "-b", deck.name], cwd=deck.parent, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    log = p.stdout + p.stderr
    if p.returncode != 0:
        raise RuntimeError(f"ngspice failed ({p.returncode}):\n{log}")
    data_file = deck.with_suffix(".data")
    if not data_file.is_file():
        raise RuntimeError(f"ngspice wrote no {data_file.name}:\n{log}")
    data = read_data(data_file)
    # The deck ends with `quit 0`, so a failed analysis shows as a short file.
    stop = float(next(l.split()[2] for l in deck.read_text().splitlines() if l.startswith(".tran")))
    if abs(data["time"][-1] - stop) > 1e-9:
        raise RuntimeError(f"ngspice stopped at t = {data['time'][-1]} of {stop}:\n{log}")
    return data, elapsed, log


def run_fmu(case: int, mode: int, fmu=None, model_description=None):
    """The case through the FMU with fmpy at relative tolerance 1e-8, output
    every 1e-3 s; returns (result, wall-clock time in s)."""
    fmu = fmu or fmu_path()
    outputs = ["ankle.angle", "ankle.angularVelocity"]
    for m in MUSCLES:
        outputs += [f"{m}.tendonForce", f"{m}.fiberLength", f"{m}.activation"]
    t0 = time.perf_counter()
    res = run_case.simulate_case(
        fmu, case, control_mode=mode, step=STEP, tolerance=FMU_TOLERANCE,
        output=outputs, model_description=model_description,
    )
    return res, time.perf_counter() - t0


@dataclass
class Comparison:
    case: int
    mode: int
    rows: int
    angle_deg: float  # max |theta_spice - theta_fmu| in deg
    angle_at: float   # where
    force: dict[str, float] = field(default_factory=dict)     # max |dFT|/F0
    force_at: dict[str, float] = field(default_factory=dict)
    fiber_mm: dict[str, float] = field(default_factory=dict)  # max |dLM| in mm
    final_angle_deg: float = 0.0
    spice_s: float = 0.0
    fmu_s: float = 0.0

    def ok(self) -> bool:
        return self.angle_deg < ANGLE_BOUND_DEG and all(v < FORCE_BOUND_F0 for v in self.force.values())

    def describe(self) -> str:
        forces = ", ".join(
            f"{m} {100 * v:.4f} % F0 at {self.force_at[m]:.3f} s" for m, v in self.force.items()
        )
        return (f"case {self.case} mode {self.mode}: max angle diff {self.angle_deg:.2e} deg "
                f"at {self.angle_at:.3f} s; max tendon force diff {forces}")


def compare(spice: dict[str, np.ndarray], fmu, case: int, mode: int) -> Comparison:
    """Compares on the common output grid (the deck's rows start at the first
    output step; ngspice does not compute algebraic nodes at t = 0 under uic)."""
    ts = spice["time"]
    idx = np.rint(ts / STEP).astype(int)
    tf = fmu["time"]
    assert np.allclose(tf[idx], ts, atol=1e-9), "time grids differ"
    f = fmu[idx]
    d_th = np.degrees(np.abs(spice["v(theta)"] - f["ankle.angle"]))
    i = int(np.argmax(d_th))
    c = Comparison(case, mode, len(ts), float(d_th[i]), float(ts[i]))
    c.final_angle_deg = float(np.degrees(f["ankle.angle"][-1]))
    for m in ENABLED[case]:
        d = np.abs(spice[f"v(ft_{m})"] - f[f"{m}.tendonForce"]) / F0[m]
        j = int(np.argmax(d))
        c.force[m] = float(d[j])
        c.force_at[m] = float(ts[j])
        c.fiber_mm[m] = float(1e3 * np.max(np.abs(spice[f"v(lm_{m})"] - f[f"{m}.fiberLength"])))
    return c


def run_all(workdir: Path, runs=RUNS) -> list[Comparison]:
    out = []
    for case, mode in runs:
        deck = write_deck(case, mode, workdir)
        spice, t_spice, _ = run_ngspice(deck)
        fmu, t_fmu = run_fmu(case, mode)
        c = compare(spice, fmu, case, mode)
        c.spice_s, c.fmu_s = t_spice, t_fmu
        out.append(c)
    return out


def markdown_table(results: list[Comparison]) -> str:
    lines = [
        "| case | mode | final angle (FMU) [deg] | max angle diff [deg] | max tendon force diff [% F0] | max fiber length diff [mm] | ngspice run [s] | FMU run (fmpy) [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in results:
        forces = "<br>".join(f"{m} {100 * v:.2e}" for m, v in c.force.items())
        fibers = "<br>".join(f"{m} {v:.2e}" for m, v in c.fiber_mm.items())
        lines.append(
            f"| {c.case} | {c.mode} | {c.final_angle_deg:.3f} | {c.angle_deg:.2e} | {forces} | {fibers} "
            f"| {c.spice_s:.3f} | {c.fmu_s:.3f} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import tempfile

    if ngspice() is None:
        sys.exit("ngspice not found (apt-get install ngspice)")
    with tempfile.TemporaryDirectory() as d:
        res = run_all(Path(d))
    for c in res:
        print(c.describe(), "OK" if c.ok() else "MISS")
    print()
    print(markdown_table(res))
