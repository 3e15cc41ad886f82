"""The thesis's reference scenarios (MODEL.md, section 11) and numerical
checks on them."""

import numpy as np
import pytest

from conftest import MUSCLES

PLANTARFLEXORS = ("soleus", "gasmed", "gaslat")


@pytest.mark.parametrize("control_mode", [1, 2])
def test_case1_plantarflexes(simulate, control_mode):
    r = simulate(case=1, control_mode=control_mode)
    angle, omega = r["ankle.angle"], r["ankle.angularVelocity"]
    assert angle[-1] < 0, f"angle at 0.2 s = {angle[-1]:.5f} rad, expected plantarflexion (< 0)"
    assert omega[-1] < 0, f"angular velocity at 0.2 s = {omega[-1]:.5f} rad/s, expected falling (< 0)"
    assert angle[-1] < angle[-2], "angle is not falling at 0.2 s"


@pytest.mark.parametrize("control_mode", [1, 2])
def test_case1_disabled_muscles_exert_nothing(simulate, control_mode):
    r = simulate(case=1, control_mode=control_mode)
    for m in ("gasmed", "gaslat", "tibant"):
        assert np.max(np.abs(r[f"{m}.moment"])) == 0.0, f"disabled {m} exerts a moment"


def test_case2_dorsiflexes(simulate):
    r = simulate(case=2, control_mode=1)
    assert r["ankle.angle"][-1] > 0, f"angle at 0.2 s = {r['ankle.angle'][-1]:.5f} rad, expected > 0"


@pytest.mark.parametrize("muscle", PLANTARFLEXORS)
def test_case2_plantarflexor_fibers_lengthen(simulate, muscle):
    r = simulate(case=2, control_mode=1)
    v, lm = r[f"{muscle}.fiberVelocity"], r[f"{muscle}.fiberLength"]
    assert v[-1] > 0, f"{muscle}.fiberVelocity at 0.2 s = {v[-1]:.3g} m/s, expected > 0 (lengthening)"
    assert lm[-1] > lm[0], f"{muscle}.fiberLength {lm[0]:.6f} -> {lm[-1]:.6f} m, expected longer"


def test_case2_tibialis_anterior_fiber_shortens(simulate):
    r = simulate(case=2, control_mode=1)
    v, lm = r["tibant.fiberVelocity"], r["tibant.fiberLength"]
    assert v[-1] < 0, f"tibant.fiberVelocity at 0.2 s = {v[-1]:.3g} m/s, expected < 0 (shortening)"
    assert lm[-1] < lm[0], f"tibant.fiberLength {lm[0]:.6f} -> {lm[-1]:.6f} m, expected shorter"


@pytest.mark.parametrize("control_mode", [1, 2])
@pytest.mark.parametrize("inputs", ["all 0.02", "case 2"])
def test_equilibrium_initialization(simulate, control_mode, inputs):
    if inputs == "case 2":
        r = simulate(case=2, control_mode=control_mode)
    else:
        r = simulate(control_mode=control_mode, constant={m: 0.02 for m in MUSCLES}, stop_time=0.01)
    assert r["time"][0] == 0.0
    for m in MUSCLES:
        v0 = r[f"{m}.fiberVelocity"][0]
        assert abs(v0) < 1e-6, f"{m}.fiberVelocity(0) = {v0:.3g} m/s with {inputs}, mode {control_mode}"


def test_communication_step_independence(simulate):
    final = {h: simulate(case=2, step=h, tolerance=1e-6)["ankle.angle"][-1] for h in (1e-4, 1e-3, 1e-2)}
    spread = max(final.values()) - min(final.values())
    assert spread < 1e-4, f"angle at 0.2 s by output interval: {final} (spread {spread:.3g} rad)"


def test_tolerance_convergence(simulate):
    # With 10 ms communication steps the tolerance, not the communication
    # grid, sets the integrator's steps; the error against a run at 1e-11
    # must fall steadily as the tolerance tightens (measured: about 100x per
    # two decades).
    final = {
        tol: simulate(case=2, step=1e-2, tolerance=tol)["ankle.angle"][-1]
        for tol in (1e-4, 1e-6, 1e-8, 1e-11)
    }
    errors = [abs(final[tol] - final[1e-11]) for tol in (1e-4, 1e-6, 1e-8)]
    assert errors[0] > 10 * errors[1] > 0 and errors[1] > 10 * errors[2], (
        f"angle at 0.2 s by tolerance: {final}; errors vs 1e-11: {errors}"
    )


@pytest.mark.parametrize(
    "run",
    [
        dict(case=1, control_mode=1),
        dict(case=1, control_mode=2),
        dict(case=2, control_mode=1),
        dict(case=2, control_mode=2),
    ],
    ids=["case1-mode1", "case1-mode2", "case2-mode1", "case2-mode2"],
)
def test_no_nan_or_inf(simulate, run):
    r = simulate(**run)  # the fixture checks every run it makes
    names = [n for n in r.dtype.names if n != "time"]
    assert len(names) >= 3 + 13 * 4
    for n in names:
        assert np.all(np.isfinite(r[n])), n
