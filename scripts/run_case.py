#!/usr/bin/env python3
"""Simulate one of the thesis's reference scenarios (MODEL.md, section 11)
with fmpy and write the result as CSV and as a plot.

    .venv/bin/python scripts/run_case.py --case 2
    .venv/bin/python scripts/run_case.py --case 1 --control-mode 2 --out out/mode2

Case 1: soleus alone (gasmed, gaslat and tibant disabled), excitation 0.01
before 0.05 s and 1 from 0.05 s on (data/case1.csv). Case 2: soleus, gasmed
and gaslat at 0.02, tibialis anterior at 1 (data/case2.csv).

Writes <out>/case<N>.csv (time, every output and the inputs) and
<out>/case<N>.png (ankle angle, muscle moments, tendon forces).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"
DEFAULT_FMU = ROOT / "target" / "fmu" / "ankle.fmu"

MUSCLES = ("soleus", "gasmed", "gaslat", "tibant")
MUSCLE_LABELS = {
    "soleus": "soleus",
    "gasmed": "gastrocnemius medialis",
    "gaslat": "gastrocnemius lateralis",
    "tibant": "tibialis anterior",
}
STOP_TIME = 0.2

CASES = {
    1: {
        "title": "Case 1: soleus alone, u = 0.01 then 1 from 0.05 s",
        "input": DATA / "case1.csv",
        "start_values": {f"{m}.enabled": False for m in ("gasmed", "gaslat", "tibant")},
    },
    2: {
        "title": "Case 2: plantarflexors u = 0.02, tibialis anterior u = 1",
        "input": DATA / "case2.csv",
        "start_values": {},
    },
}


def constant_input(excitations: dict[str, float], stop_time: float = STOP_TIME):
    """An fmpy input array holding each muscle's excitation constant from 0
    to stop_time (and no external moment)."""
    import numpy as np

    dtype = [("time", np.float64)] + [(f"{m}.excitation", np.float64) for m in MUSCLES]
    dtype.append(("ankle.externalMoment", np.float64))
    rows = [(t, *(float(excitations[m]) for m in MUSCLES), 0.0) for t in (0.0, stop_time)]
    return np.array(rows, dtype=dtype)


def read_input(case: int):
    """The fmpy input signal (structured array) of a case: its CSV file, and
    zeros for the inputs the reference scenarios do not drive
    (ankle.externalMoment; ankle.angleIn and ankle.angularVelocityIn, which
    only prescribedKinematics reads) unless the file has those columns."""
    import numpy as np
    from fmpy.util import read_csv
    from numpy.lib import recfunctions

    signal = read_csv(str(CASES[case]["input"]))
    for name in ("ankle.externalMoment", "ankle.angleIn", "ankle.angularVelocityIn"):
        if name not in signal.dtype.names:
            # An explicit zero keeps fmpy from warning about an input
            # without a signal.
            signal = recfunctions.append_fields(signal, name, np.zeros(len(signal)), usemask=False)
    return signal


def case_start_values(case: int, control_mode: int = 1, extra: dict | None = None) -> dict:
    values = {"controlMode": int(control_mode)}
    values.update(CASES[case]["start_values"])
    if extra:
        values.update(extra)
    return values


def recorded_variables(model_description) -> list[str]:
    """Every output, then every input, in model-description order."""
    outputs = [v.name for v in model_description.modelVariables if v.causality == "output"]
    inputs = [v.name for v in model_description.modelVariables if v.causality == "input"]
    return outputs + inputs


def simulate_case(
    fmu,
    case: int,
    control_mode: int = 1,
    step: float = 1e-3,
    tolerance: float = 1e-6,
    start_values: dict | None = None,
    output: list[str] | None = None,
    model_description=None,
    stop_time: float = STOP_TIME,
    input_signal=None,
    **simulate_options,
):
    """Simulate a case and return fmpy's structured result array.

    fmu: the .fmu file or a directory it was extracted to.
    step: the communication step (fmpy's output_interval).
    tolerance: the FMU's relative tolerance.
    start_values: further start values (they override the case's).
    output: variables to record (default: every output and input).
    input_signal: an fmpy input array to use instead of the case's CSV file.
    simulate_options: passed on to fmpy's simulate_fmu (fmi_type =
    "ModelExchange", solver = "CVode" or "Euler", step_size, ...).
    """
    from fmpy import read_model_description, simulate_fmu

    fmu = str(fmu)
    if model_description is None:
        model_description = read_model_description(fmu)
    if output is None:
        output = recorded_variables(model_description)
    return simulate_fmu(
        fmu,
        start_time=0.0,
        stop_time=stop_time,
        output_interval=step,
        relative_tolerance=tolerance,
        start_values=case_start_values(case, control_mode, start_values),
        input=read_input(case) if input_signal is None else input_signal,
        output=output,
        model_description=model_description,
        **simulate_options,
    )


def plot_case(result, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = result["time"]
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 9), constrained_layout=True)
    axes[0].plot(t, np.degrees(result["ankle.angle"]), color="black")
    axes[0].axhline(0.0, color="grey", linewidth=0.5)
    axes[0].set_ylabel("ankle angle [deg]\n(dorsiflexion +)")
    for m in MUSCLES:
        axes[1].plot(t, result[f"{m}.moment"], label=MUSCLE_LABELS[m])
        axes[2].plot(t, result[f"{m}.tendonForce"], label=MUSCLE_LABELS[m])
    axes[1].axhline(0.0, color="grey", linewidth=0.5)
    axes[1].set_ylabel("muscle moment [N·m]")
    axes[1].legend(loc="best", fontsize="small")
    axes[2].set_ylabel("tendon force [N]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(loc="best", fontsize="small")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", type=int, choices=sorted(CASES), default=2)
    parser.add_argument(
        "--fmu",
        type=Path,
        default=Path(os.environ.get("ANKLE_FMU", DEFAULT_FMU)),
        help="the FMU to simulate (default: $ANKLE_FMU or target/fmu/ankle.fmu)",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "out", help="output directory (default: out/)")
    parser.add_argument(
        "--control-mode",
        type=int,
        choices=(1, 2),
        default=1,
        help="1 = musculotendon-controlled (default), 2 = fiber-length-controlled",
    )
    parser.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 1e-3)")
    parser.add_argument("--tolerance", type=float, default=1e-6, help="relative tolerance (default 1e-6)")
    args = parser.parse_args(argv)

    if not args.fmu.is_file():
        print(f"run_case: error: no FMU at {args.fmu} (run: cargo run -p fmu-pack --release)", file=sys.stderr)
        return 1
    if args.step <= 0 or args.tolerance <= 0:
        print("run_case: error: --step and --tolerance must be positive", file=sys.stderr)
        return 2

    from fmpy.util import write_csv
    import numpy as np

    result = simulate_case(
        args.fmu, args.case, control_mode=args.control_mode, step=args.step, tolerance=args.tolerance
    )
    names = [n for n in result.dtype.names if n != "time"]
    bad = [n for n in names if not np.all(np.isfinite(result[n]))]
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path = args.out / f"case{args.case}.csv"
    png_path = args.out / f"case{args.case}.png"
    write_csv(str(csv_path), result)
    title = CASES[args.case]["title"] + f" (controlMode {args.control_mode})"
    plot_case(result, title, png_path)
    final = result[-1]
    print(f"case {args.case}, controlMode {args.control_mode}: {len(result)} rows, "
          f"ankle angle at {final['time']:.3f} s = {np.degrees(final['ankle.angle']):.3f} deg")
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")
    if bad:
        print(f"run_case: error: non-finite values in {', '.join(bad)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
