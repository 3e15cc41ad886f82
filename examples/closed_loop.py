#!/usr/bin/env python3
"""A reflex controller holds the ankle at a target angle: ankle.fmu in a
closed loop through fmpy's low-level API, communication step 1 ms.

The FMU runs its own foot (jointMode = forwardDynamics). At every
communication point the controller reads the angle and angular velocity and
sets the excitations of an antagonist pair, tibialis anterior (dorsiflexor)
and soleus (plantarflexor), from a PD-like reflex on the angle error
e = theta_target - theta, with a slow integral term that takes out the
steady error the passive fibers and the gastrocnemii leave:

    c        = Kp·e - Kd·omega + Ki·integral(e dt)
    u_tibant = clip(u0 + c, u_min, 1)
    u_soleus = clip(u0 - c, u_min, 1)

(Kp = 3 /rad, Kd = 0.03 s/rad, Ki = 20 /(rad·s)). u0 is a co-contraction
baseline, which stiffens the joint; the gastrocnemii keep the minimum
excitation. The excitations are then held over the step
(the FMU's default) - a controller that knows its own rate could also pass
it with fmi2SetRealInputDerivatives.

    .venv/bin/python examples/closed_loop.py
    .venv/bin/python examples/closed_loop.py --target 5 --stop-time 0.5

Writes out/closed_loop.png (angle, excitations, moments) and prints when the
angle entered and stayed within 2 deg of the target.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ankle_slave import DEFAULT_FMU, MUSCLES, ROOT, AnkleSlave  # noqa: E402

STEP = 1e-3
U_MIN = 0.01


class Reflex:
    """PD-like reflex on the ankle angle for an antagonist pair, with a slow
    integral term. Call once per communication step of `step` seconds."""

    def __init__(self, target: float, kp: float = 3.0, kd: float = 0.03, ki: float = 20.0, u0: float = 0.1,
                 u_min: float = U_MIN, step: float = STEP):
        self.target, self.kp, self.kd, self.ki, self.u0, self.u_min = target, kp, kd, ki, u0, u_min
        self.step, self.integral = step, 0.0

    def __call__(self, theta: float, omega: float) -> dict:
        e = self.target - theta
        c = self.kp * e - self.kd * omega + self.ki * self.integral
        self.integral += e * self.step
        return {
            "tibant.excitation": float(np.clip(self.u0 + c, self.u_min, 1.0)),
            "soleus.excitation": float(np.clip(self.u0 - c, self.u_min, 1.0)),
            "gasmed.excitation": self.u_min,
            "gaslat.excitation": self.u_min,
        }


def run(fmu, target_deg: float = 10.0, stop_time: float = 1.0, step: float = STEP, controller=None,
        tolerance: float = 1e-6):
    """The closed loop from theta = 0 at rest. Returns a dict of arrays:
    time, angle (rad), angular velocity, the four excitations and moments,
    ankle.moment."""
    target = np.radians(target_deg)
    controller = controller or Reflex(target, step=step)
    outputs = ["ankle.angle", "ankle.angularVelocity", "ankle.moment"] + [f"{m}.moment" for m in MUSCLES]
    rows = []
    with AnkleSlave(fmu, tolerance=tolerance, instance_name="closed_loop") as ankle:
        # The first command (at rest, theta = 0) also sets the initial
        # activations (their steady state, MODEL.md 10).
        u = controller(0.0, 0.0)
        ankle.set(u)
        ankle.initialize()
        first = u
        n = int(round(stop_time / step))
        for k in range(n + 1):
            values = dict(zip(outputs, ankle.get_many(outputs)))
            u = first if k == 0 else controller(values["ankle.angle"], values["ankle.angularVelocity"])
            rows.append({"time": k * step, **values, **u})
            if k == n:
                break
            ankle.set(u)
            ankle.time = k * step
            ankle.step(step)
    return {name: np.array([r[name] for r in rows]) for name in rows[0]}


def settling_time(result, target_deg: float, band_deg: float = 2.0) -> float:
    """The time from which on the angle stays within band_deg of the target
    (inf if it is outside at the end)."""
    err = np.abs(np.degrees(result["ankle.angle"]) - target_deg)
    outside = np.nonzero(err > band_deg)[0]
    if len(outside) == 0:
        return float(result["time"][0])
    if outside[-1] == len(err) - 1:
        return float("inf")
    return float(result["time"][outside[-1] + 1])


def plot(result, target_deg: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 9), constrained_layout=True)
    axes[0].plot(t, np.degrees(result["ankle.angle"]), color="black", label="ankle angle")
    axes[0].axhline(target_deg, color="tab:green", linestyle="--", label="target")
    axes[0].axhspan(target_deg - 2, target_deg + 2, color="tab:green", alpha=0.1, label="target ± 2 deg")
    axes[0].set_ylabel("angle [deg] (dorsiflexion +)")
    axes[0].legend(loc="best", fontsize="small")
    for m in MUSCLES:
        axes[1].plot(t, result[f"{m}.excitation"], label=m)
        axes[2].plot(t, result[f"{m}.moment"], label=m)
    axes[2].plot(t, result["ankle.moment"], color="black", linewidth=1, label="ankle.moment (sum)")
    axes[1].set_ylabel("excitation")
    axes[1].legend(loc="best", fontsize="small")
    axes[2].set_ylabel("moment [N·m]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(loc="best", fontsize="small")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Reflex control of ankle.fmu, communication step 1 ms")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", type=Path, default=DEFAULT_FMU,
                        help="the FMU (default: $ANKLE_FMU or target/fmu/ankle.fmu)")
    parser.add_argument("--target", type=float, default=10.0, help="target angle [deg] (default 10)")
    parser.add_argument("--stop-time", type=float, default=1.0)
    parser.add_argument("--out", type=Path, default=ROOT / "out")
    parser.add_argument("--no-plot", action="store_true")
    args = parser.parse_args(argv)
    if not args.fmu.is_file():
        print(f"closed_loop: error: no FMU at {args.fmu} (run: cargo run -p fmu-pack --release)", file=sys.stderr)
        return 1
    result = run(args.fmu, args.target, args.stop_time)
    ts = settling_time(result, args.target)
    final = np.degrees(result["ankle.angle"][-1])
    print(f"target {args.target:g} deg: within 2 deg from t = {ts:.3f} s on; "
          f"angle at {result['time'][-1]:.3f} s = {final:.3f} deg")
    if not args.no_plot:
        args.out.mkdir(parents=True, exist_ok=True)
        path = args.out / "closed_loop.png"
        plot(result, args.target, path)
        print(f"wrote {path}")
    return 0 if ts <= 0.3 else 1


if __name__ == "__main__":
    sys.exit(main())
