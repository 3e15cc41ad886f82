"""Co-simulation with external plants (issue 6): the MuJoCo foot coupled in
jointMode = prescribedKinematics converges to the FMU's own forward
dynamics, the joint power balance in prescribed kinematics, the closed-loop
reflex example, input derivatives through fmpy, and validation."""

import sys

import numpy as np
import pytest

from conftest import MUSCLES, ROOT

sys.path.insert(0, str(ROOT / "examples"))

import closed_loop  # noqa: E402  (examples/closed_loop.py)
import mujoco_foot  # noqa: E402  (examples/mujoco_foot.py)
from ankle_slave import AnkleSlave  # noqa: E402

# Max |theta_MuJoCo+FMU - theta_FMU| over case 2's 0.2 s, measured (deg):
# 10 ms 3.25, 1 ms 0.145, 0.1 ms 0.0137: first order (1.03 between 1 and
# 0.1 ms; the explicit coupling holds the moment over each step). First
# order from the 0.1 ms value predicts 0.137 deg at 1 ms; the bound leaves
# 40 % over the measured 0.145 for other platforms' rounding, and fails on
# anything that loses the first order (0.5 order would give 0.43 deg).
BOUND_1MS_DEG = 0.2


@pytest.fixture(scope="module")
def convergence(fmu_dir):
    return {r["step"]: r for r in mujoco_foot.compare(fmu_dir, [1e-3, 1e-4], 0.2)}


def test_mujoco_foot_has_the_fmu_inertia_and_no_gravity(fmu_dir):
    import mujoco

    model, data = mujoco_foot.foot_model(0.0147663, 1e-3)
    assert np.all(model.opt.gravity == 0.0)
    data.qfrc_applied[0] = 2.0
    mujoco.mj_step(model, data)
    # theta = M/(2I)·h² exactly for a constant moment (RK4).
    assert data.qpos[0] == pytest.approx(2.0 / 0.0147663 * 0.5e-6, rel=1e-9)


def test_mujoco_coupling_converges_at_first_order(convergence):
    e1 = convergence[1e-3]["max_diff_deg"]
    e01 = convergence[1e-4]["max_diff_deg"]
    assert e1 < BOUND_1MS_DEG, f"1 ms: max angle difference {e1:.4f} deg"
    assert e01 < 0.05, f"0.1 ms: max angle difference {e01:.4f} deg"
    order = np.log10(e1 / e01)
    assert 0.8 < order < 1.3, f"observed order {order:.2f}"


def test_mujoco_coupled_run_follows_case2(convergence):
    co = convergence[1e-4]["cosim"]
    # Case 2 dorsiflexes to about 0.282 rad at 0.2 s (README).
    assert co[-1, 0] == pytest.approx(0.2)
    assert co[-1, 1] == pytest.approx(0.282, abs=0.005)


def test_mujoco_example_short_form(fmu_path, tmp_path, capsys):
    rc = mujoco_foot.main(["--fmu", str(fmu_path), "--steps", "1e-3", "--stop-time", "0.05", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert "| 1 ms |" in printed
    png = tmp_path / "mujoco_foot.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def prescribed_sinusoid(fmu_dir, step=1e-4, stop_time=0.5, amplitude=0.2, frequency=2.0):
    """jointMode = prescribedKinematics with theta = A·sin(2·pi·f·t), the
    angular acceleration passed as the derivative of angularVelocityIn.
    At every communication point: moment, omega, r_i, FT_i and the path's
    slope dlMT_i/dtheta by central differences of mtuLength (the angle has
    direct feedthrough, so it is read at theta ± delta)."""
    w = 2 * np.pi * frequency
    kin = lambda t: (amplitude * np.sin(w * t), amplitude * w * np.cos(w * t), -amplitude * w * w * np.sin(w * t))
    delta = 1e-6
    rows = []
    excitations = {"soleus": 0.3, "gasmed": 0.2, "gaslat": 0.1, "tibant": 0.4}
    names = ["ankle.moment", "ankle.angularVelocity"] + [f"{m}.{f}" for m in MUSCLES for f in ("momentArm", "tendonForce")]
    lmt = [f"{m}.mtuLength" for m in MUSCLES]
    with AnkleSlave(fmu_dir, start_values={"jointMode": 2}, tolerance=1e-8, unzipdir=fmu_dir) as a:
        a.set({f"{m}.excitation": u for m, u in excitations.items()})
        a.set({"ankle.angleIn": 0.0, "ankle.angularVelocityIn": kin(0.0)[1]})
        a.initialize()
        n = int(round(stop_time / step))
        for k in range(n + 1):
            t = k * step
            theta, omega, alpha = kin(t)
            a.set({"ankle.angleIn": theta + delta})
            up = np.array(a.get_many(lmt))
            a.set({"ankle.angleIn": theta - delta})
            down = np.array(a.get_many(lmt))
            a.set({"ankle.angleIn": theta, "ankle.angularVelocityIn": omega})
            rows.append([t, *a.get_many(names), *((up - down) / (2 * delta))])
            if k == n:
                break
            a.set_derivatives({"ankle.angularVelocityIn": alpha})
            a.time = t
            a.step(step)
    r = np.array(rows)
    moment, omega = r[:, 1], r[:, 2]
    arm = r[:, 3:11:2]
    force = r[:, 4:12:2]
    slope = r[:, 11:15]
    return moment, omega, arm, force, slope


def test_power_balance_in_prescribed_kinematics(fmu_dir):
    moment, omega, arm, force, slope = prescribed_sinusoid(fmu_dir)
    joint_power = moment * omega
    scale = np.max(np.abs(joint_power))
    assert scale > 1.0, "the muscles should do work on the joint"
    # The tendons deliver -sum FT_i·vMT_i with vMT_i = -r_i·omega.
    tendon_power = np.sum(force * (-arm) * omega[:, None], axis=1)
    residual = np.max(np.abs(joint_power + tendon_power)) / scale
    assert residual < 1e-14, f"relative power residual {residual:.3g}"
    # And the moment arm is the path's slope: vMT_i = (dlMT_i/dtheta)·omega
    # with the slope from the lengths themselves (to the difference's error).
    tendon_power_fd = np.sum(force * slope * omega[:, None], axis=1)
    residual_fd = np.max(np.abs(joint_power + tendon_power_fd)) / scale
    assert residual_fd < 1e-7, f"relative power residual with dlMT/dtheta by differences {residual_fd:.3g}"


def test_closed_loop_reaches_and_holds_the_target(fmu_dir):
    r = closed_loop.run(fmu_dir, target_deg=10.0, stop_time=1.0)
    ts = closed_loop.settling_time(r, 10.0, band_deg=2.0)
    assert ts <= 0.3, f"within 2 deg of 10 deg only from {ts} s on"
    late = np.degrees(r["ankle.angle"][r["time"] >= 0.3])
    assert np.max(np.abs(late - 10.0)) < 2.0
    # Both muscles of the pair are commanded above the minimum, within [0.01, 1].
    for m in ("tibant", "soleus"):
        u = r[f"{m}.excitation"]
        assert u.min() >= 0.01 and u.max() <= 1.0
        assert u.max() > 0.02


def test_closed_loop_example_short_form(fmu_path, tmp_path, capsys):
    rc = closed_loop.main(["--fmu", str(fmu_path), "--stop-time", "0.4", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert (tmp_path / "closed_loop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def ramp(fmu_dir, step, derivatives):
    """tibant's excitation as the ramp 0.2 + 20·t over 40 ms through fmpy's
    low-level API: one value and one derivative at t = 0, or the value at
    each communication point held over the step. (fmpy 0.3.32's
    simulate_fmu(set_input_derivatives=True) cannot be used: it sizes its
    derivative buffer for 9 inputs, and fails for any other number.)"""
    with AnkleSlave(fmu_dir, tolerance=1e-9, unzipdir=fmu_dir) as a:
        a.set({"tibant.excitation": 0.2})
        a.initialize()
        if derivatives:
            a.set_derivatives({"tibant.excitation": 20.0})
        n = int(round(0.04 / step))
        for k in range(n):
            if not derivatives:
                a.set({"tibant.excitation": 0.2 + 20.0 * k * step})
            a.time = k * step
            a.step(step)
        return a.get("tibant.activation"), a.get("tibant.excitation")


def test_input_derivatives_through_fmpy_make_a_coarse_ramp_exact(fmu_dir):
    coarse, u_end = ramp(fmu_dir, 1e-2, True)
    assert u_end == pytest.approx(1.0, abs=1e-12)
    fine = [ramp(fmu_dir, h, False)[0] for h in (1e-4, 5e-5)]
    held = ramp(fmu_dir, 1e-2, False)[0]
    # Held inputs converge at first order to the ramp: extrapolate.
    exact = 2 * fine[1] - fine[0]
    assert abs(coarse - exact) < 5e-6, f"with derivatives {coarse}, extrapolated held {exact}"
    assert abs(held - exact) > 1e-2


def test_model_description_declares_the_coupling(model_description, fmu_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_path)) == []
    md = model_description
    assert md.coSimulation.canInterpolateInputs
    v = {x.name: x for x in md.modelVariables}
    assert v["jointMode"].variability == "fixed" and v["jointMode"].causality == "parameter"
    assert [(i.name, int(i.value)) for i in v["jointMode"].declaredType.items] == [
        ("forwardDynamics", 1),
        ("prescribedKinematics", 2),
    ]
    for name, unit in (("ankle.angleIn", "rad"), ("ankle.angularVelocityIn", "rad/s")):
        assert v[name].causality == "input" and v[name].unit == unit
