"""The OpenSim side of the validation (issue 4): the model is what it claims
to be, and it reproduces the committed reference run.

Skipped where the `opensim` package (PyPI, 4.6) is not installed.
"""

import math
import os
import sys

import pytest

osim = pytest.importorskip("opensim")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ankle_setup as A  # noqa: E402
import compare  # noqa: E402
import opensim_model as om  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def test_version():
    assert osim.__version__.startswith("4.6")


@pytest.mark.parametrize("case", [1, 2])
def test_model_geometry_inertia_and_properties(case):
    model = om.build_model(case)
    state = model.initSystem()
    m = osim.Matrix()
    model.getMatterSubsystem().calcM(state, m)
    assert m.nrow() == 1 and m.get(0, 0) == pytest.approx(A.FOOT_INERTIA, rel=1e-14)
    g = model.getGravity()
    assert [g.get(i) for i in range(3)] == [0.0, 0.0, 0.0]
    coord = model.getCoordinateSet().get("ankle_angle")
    names = [model.getMuscles().get(i).getName() for i in range(model.getMuscles().getSize())]
    assert names == list(A.CASES[case])
    # lMT and moment arm equal the FMU's, inside the fitted range and on its
    # linear continuation outside.
    for theta in (-2.4, -0.9, A.ANGLE_MIN, -0.3, 0.0, 0.3, A.ANGLE_MAX, 0.8, 1.5):
        coord.setValue(state, theta)
        for k in names:
            mus = model.getMuscles().get(k)
            length, slope = A.path_length(A.MUSCLES[k][4], theta)
            assert mus.getLength(state) == pytest.approx(length, abs=1e-15)
            assert mus.getPath().computeMomentArm(state, coord) == pytest.approx(-slope, abs=1e-15)
    for k in names:
        mus = osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(k))
        for prop, value in A.THELEN.items():
            assert getattr(mus, "get_" + prop)() == value
        f0, l0, lts, alpha0, _ = A.MUSCLES[k]
        assert (mus.get_max_isometric_force(), mus.get_optimal_fiber_length(),
                mus.get_tendon_slack_length()) == (f0, l0, lts)
        assert mus.get_pennation_angle_at_optimal() == pytest.approx(math.radians(alpha0), abs=1e-16)


def test_moment_sign_is_dorsiflexion_positive():
    """A tibialis anterior pulling alone accelerates theta upward (dorsiflexion);
    the soleus downward: the coordinate's sign is the FMU's."""
    for case, sign in ((1, -1.0), (2, 1.0)):
        model = om.build_model(case)
        state = model.initSystem()
        for k in A.CASES[case]:
            model.getMuscles().get(k).setActivation(state, A.excitation(case, k, 0.0))
        model.equilibrateMuscles(state)
        model.realizeAcceleration(state)
        qdd = model.getCoordinateSet().get("ankle_angle").getAccelerationValue(state)
        assert qdd * sign > 0


@pytest.mark.parametrize("case", [1, 2])
def test_reproduces_the_committed_reference(case):
    header, rows = om.run_case(case)
    ref = compare.load_csv(os.path.join(HERE, "data", f"opensim_case{case}.csv"))
    assert header == list(ref)
    now = {h: [r[i] for r in rows] for i, h in enumerate(header)}
    for h in header:
        assert max(abs(a - b) for a, b in zip(ref[h], now[h])) <= 1e-9 * (1 + max(map(abs, ref[h])))
