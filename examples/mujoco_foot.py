#!/usr/bin/env python3
"""ankle.fmu as the muscles of a MuJoCo foot: a co-simulation.

The plant is a foot on a hinge built in MuJoCo (moment of inertia about the
hinge equal to the FMU's `foot.inertia`, gravity off, no contact). The FMU
runs with `jointMode = prescribedKinematics`: at every communication point
t_k it gets MuJoCo's hinge angle and velocity, and MuJoCo applies the
FMU's `ankle.moment` over the step [t_k, t_k + H]:

    1. theta_k, omega_k = MuJoCo's qpos, qvel
    2. FMU: ankle.angleIn = theta_k, ankle.angularVelocityIn = omega_k, and
       d(angularVelocityIn)/dt = M_k / I (fmi2SetRealInputDerivatives: the
       acceleration MuJoCo will have over the step)
    3. M_k = FMU's ankle.moment (it has direct feedthrough from the angle:
       read after setting the angle, it is the moment at theta_k)
    4. MuJoCo: qfrc_applied = M_k, one mj_step of H (RK4; exact for a
       constant moment)
    5. FMU: fmi2DoStep(t_k, H); the muscles follow the same quadratic
       angle theta_k + omega_k·tau + M_k/(2I)·tau² that MuJoCo integrates.

The only coupling error is holding the moment over a step (zero-order
hold), so the coupled run converges to the FMU's own forward dynamics
(jointMode = forwardDynamics) at first order in H. The thesis's case 2
(MODEL.md 11) is simulated at each of the given communication steps and
compared with the FMU's own forward dynamics.

    .venv/bin/python examples/mujoco_foot.py                    # 10, 1, 0.1 ms
    .venv/bin/python examples/mujoco_foot.py --steps 1e-3 --stop-time 0.05
    .venv/bin/python examples/mujoco_foot.py --steps 1e-2 5e-3 2e-3 1e-3 5e-4 2e-4 1e-4 5e-5

Writes out/mujoco_foot.png and prints the table of max angle differences.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ankle_slave import DEFAULT_FMU, MUSCLES, ROOT, AnkleSlave  # noqa: E402

CASE2 = {"soleus": 0.02, "gasmed": 0.02, "gaslat": 0.02, "tibant": 1.0}
TOLERANCE = 1e-8


def foot_model(inertia: float, timestep: float):
    """A foot on a hinge about the y axis: angle positive = dorsiflexion
    (the FMU's sign), moment of inertia `inertia` about the hinge, gravity
    off, no contact, no damping, no armature."""
    import mujoco

    xml = f"""
<mujoco model="foot">
  <option timestep="{timestep!r}" gravity="0 0 0" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="foot">
      <joint name="ankle" type="hinge" axis="0 1 0" damping="0" armature="0" frictionloss="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>
      <geom type="box" size="0.1 0.04 0.02" pos="0.05 0 -0.03" contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>
</mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, m)  # MuJoCo >= 3.3 signature (model, data, dst)
    assert abs(m[0, 0] - inertia) <= 1e-12 * inertia, f"MuJoCo's inertia {m[0, 0]} != {inertia}"
    return model, data


def forward_dynamics(fmu, step: float, stop_time: float, excitations=CASE2, tolerance=TOLERANCE):
    """The FMU's own forward dynamics (jointMode = forwardDynamics): time,
    angle, angular velocity, moment at every communication point."""
    rows = []
    with AnkleSlave(fmu, tolerance=tolerance, instance_name="forward") as fmu_:
        fmu_.set({f"{m}.excitation": u for m, u in excitations.items()})
        fmu_.initialize()
        n = int(round(stop_time / step))
        names = ["ankle.angle", "ankle.angularVelocity", "ankle.moment"]
        rows.append([0.0, *fmu_.get_many(names)])
        for k in range(n):
            fmu_.time = k * step
            fmu_.step(step)
            rows.append([(k + 1) * step, *fmu_.get_many(names)])
    return np.array(rows)


def cosimulate(fmu, step: float, stop_time: float, excitations=CASE2, tolerance=TOLERANCE,
               use_acceleration: bool = True):
    """MuJoCo foot + ankle.fmu (prescribedKinematics) at communication step
    `step`. Returns rows [t, theta, omega, moment, excitations...] at every
    communication point. `use_acceleration`: give the FMU the foot's
    acceleration over the step as the derivative of angularVelocityIn (so
    both sides follow the same angle within the step)."""
    import mujoco

    rows = []
    with AnkleSlave(fmu, start_values={"jointMode": 2}, tolerance=tolerance, instance_name="prescribed") as ankle:
        inertia = ankle.get("foot.inertia")
        model, data = foot_model(inertia, step)
        data.qpos[0] = 0.0
        data.qvel[0] = 0.0
        ankle.set({f"{m}.excitation": u for m, u in excitations.items()})
        ankle.set({"ankle.angleIn": data.qpos[0], "ankle.angularVelocityIn": data.qvel[0]})
        ankle.initialize()
        n = int(round(stop_time / step))
        for k in range(n + 1):
            t = k * step
            # 1-3: the plant's state into the FMU, the FMU's moment out.
            ankle.set({"ankle.angleIn": data.qpos[0], "ankle.angularVelocityIn": data.qvel[0]})
            moment = ankle.get("ankle.moment")
            rows.append([t, data.qpos[0], data.qvel[0], moment])
            if k == n:
                break
            if use_acceleration:
                ankle.set_derivatives({"ankle.angularVelocityIn": moment / inertia})
            # 4: the plant applies the moment over the step.
            data.qfrc_applied[0] = moment
            mujoco.mj_step(model, data)
            # 5: the muscles follow.
            ankle.time = t
            ankle.step(step)
    return np.array(rows)


def compare(fmu, steps, stop_time: float, use_acceleration: bool = True):
    """For each communication step: the coupled run, the FMU's own forward
    dynamics at the same step, and the max angle difference in degrees."""
    results = []
    for h in steps:
        co = cosimulate(fmu, h, stop_time, use_acceleration=use_acceleration)
        fd = forward_dynamics(fmu, h, stop_time)
        diff = np.degrees(np.max(np.abs(co[:, 1] - fd[:, 1])))
        results.append({"step": h, "cosim": co, "forward": fd, "max_diff_deg": diff})
    return results


def observed_orders(results) -> list[float]:
    """log10(e(H_i)/e(H_i+1)) / log10(H_i/H_i+1) between successive steps."""
    out = []
    for a, b in zip(results, results[1:]):
        out.append(np.log(a["max_diff_deg"] / b["max_diff_deg"]) / np.log(a["step"] / b["step"]))
    return out


def plot(results, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(8, 10), constrained_layout=True)
    grid = fig.add_gridspec(3, 1)
    axes = [fig.add_subplot(grid[0])]
    axes.append(fig.add_subplot(grid[1], sharex=axes[0]))
    conv = fig.add_subplot(grid[2])
    ref = results[-1]["forward"]
    axes[0].plot(ref[:, 0], np.degrees(ref[:, 1]), color="black", linewidth=2.5, alpha=0.4,
                 label="FMU forward dynamics (jointMode 1)")
    for r in results:
        co = r["cosim"]
        label = f"MuJoCo + FMU, H = {r['step'] * 1e3:g} ms"
        axes[0].plot(co[:, 0], np.degrees(co[:, 1]), label=label)
        fd = r["forward"]
        axes[1].semilogy(co[1:, 0], np.maximum(np.degrees(np.abs(co[1:, 1] - fd[1:, 1])), 1e-12), label=label)
    axes[0].set_ylabel("ankle angle [deg] (dorsiflexion +)")
    axes[0].legend(loc="best", fontsize="small")
    axes[0].set_title("Case 2: MuJoCo foot driven by ankle.fmu (prescribedKinematics)")
    axes[1].set_ylabel("|MuJoCo - FMU forward dynamics| [deg]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="best", fontsize="small")
    h = np.array([r["step"] for r in results]) * 1e3
    e = np.array([r["max_diff_deg"] for r in results])
    conv.loglog(h, e, "o-", label="max angle difference over the run")
    if len(h) > 1:
        conv.loglog(h, e[-1] * h / h[-1], "k--", linewidth=0.8, label="first order")
    conv.set_xlabel("communication step H [ms]")
    conv.set_ylabel("max |difference| [deg]")
    conv.legend(loc="best", fontsize="small")
    for ax in (*axes, conv):
        ax.grid(True, alpha=0.3, which="both")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", type=Path, default=DEFAULT_FMU,
                        help="the FMU (default: $ANKLE_FMU or target/fmu/ankle.fmu)")
    parser.add_argument("--steps", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4],
                        help="communication steps [s] (default: 1e-2 1e-3 1e-4)")
    parser.add_argument("--stop-time", type=float, default=0.2)
    parser.add_argument("--out", type=Path, default=ROOT / "out")
    parser.add_argument("--no-acceleration", action="store_true",
                        help="do not pass the foot's acceleration as the derivative of angularVelocityIn "
                             "(the angle is then linear within a step)")
    parser.add_argument("--no-plot", action="store_true")
    args = parser.parse_args(argv)
    if not args.fmu.is_file():
        print(f"mujoco_foot: error: no FMU at {args.fmu} (run: cargo run -p fmu-pack --release)", file=sys.stderr)
        return 1
    results = compare(args.fmu, sorted(args.steps, reverse=True), args.stop_time,
                      use_acceleration=not args.no_acceleration)
    print(f"case 2, {args.stop_time} s: max |theta_MuJoCo+FMU - theta_FMU forward dynamics|")
    print("| communication step | max angle difference [deg] |")
    print("|---|---|")
    for r in results:
        print(f"| {r['step'] * 1e3:g} ms | {r['max_diff_deg']:.3g} |")
    orders = observed_orders(results)
    if orders:
        print("observed order between successive steps: " + ", ".join(f"{p:.2f}" for p in orders))
    if not args.no_plot:
        args.out.mkdir(parents=True, exist_ok=True)
        path = args.out / "mujoco_foot.png"
        plot(results, path)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
