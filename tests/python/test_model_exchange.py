"""The FMU as Model Exchange through fmpy (issue 12): fmpy's CVode and its
fixed-step Euler integrate the FMU's equations for the thesis's cases 1 and
2, in both control modes and with the thelen2003 model; the angle converges
to the Co-Simulation run's as the importer's tolerance (CVode) or step
(Euler) shrinks; and the importer stops at the FMU's state events (the angle
leaving the fitted range, the fiber reaching its minimum length)."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import run_case

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))

RUNS = [
    (1, 1, {}),
    (2, 1, {}),
    (1, 2, {}),
    (2, 2, {}),
    (1, 1, {"muscleModel": 2}),
    (2, 1, {"muscleModel": 2}),
]
IDS = ["case1", "case2", "case1-fiberLength", "case2-fiberLength", "case1-thelen2003", "case2-thelen2003"]


def angle(fmu_dir, model_description, case, mode, start, **options):
    r = run_case.simulate_case(
        fmu_dir,
        case,
        control_mode=mode,
        start_values=start,
        output=["ankle.angle"],
        model_description=model_description,
        **options,
    )
    return r["time"], r["ankle.angle"]


def error_vs(reference, t, x):
    """Largest difference from `reference` = (time, angle) at its times (the
    ME result also has rows at the events)."""
    tr, xr = reference
    return float(np.max(np.abs(np.interp(tr, t, x) - xr)))


@pytest.fixture(scope="module")
def tight(fmu_dir, model_description):
    """Co-Simulation at tolerance 1e-10: the reference."""
    cache = {}

    def get(case, mode, start):
        key = (case, mode, tuple(sorted(start.items())))
        if key not in cache:
            cache[key] = angle(fmu_dir, model_description, case, mode, start, tolerance=1e-10)
        return cache[key]

    return get


@pytest.mark.parametrize("case,mode,start", RUNS, ids=IDS)
def test_cvode_converges_to_co_simulation(fmu_dir, model_description, tight, case, mode, start):
    ref = tight(case, mode, start)
    scale = max(1.0, float(np.max(np.abs(ref[1]))))
    errors = {}
    for tol in (1e-6, 1e-8):
        t, x = angle(fmu_dir, model_description, case, mode, start, tolerance=tol, fmi_type="ModelExchange")
        errors[tol] = error_vs(ref, t, x)
    print(case, mode, start, errors)
    # CVode's global error is ten to a hundred times its local tolerance.
    for tol, e in errors.items():
        assert e < 100 * tol * scale, errors
    assert errors[1e-8] < errors[1e-6] / 10, errors


@pytest.mark.parametrize("case,mode,start", RUNS, ids=IDS)
def test_euler_converges_at_first_order(fmu_dir, model_description, tight, case, mode, start):
    ref = tight(case, mode, start)
    errors = {}
    for h in (1e-4, 1e-5):
        t, x = angle(
            fmu_dir, model_description, case, mode, start,
            step=h, fmi_type="ModelExchange", solver="Euler", step_size=h,
        )
        errors[h] = error_vs(ref, t, x)
    print(case, mode, start, errors)
    assert errors[1e-5] < errors[1e-4] / 5, errors
    assert errors[1e-5] < 1e-3, errors


def test_model_exchange_stops_at_the_state_events(fmu_dir, model_description):
    """Case 1: the angle leaves the fitted range (-45 deg), then the soleus's
    fiber reaches its minimum length LMmin = L0*sin(alpha0)/sin(89 deg)
    (MODEL.md 6); fmpy records a row at each event it stops at."""
    r = run_case.simulate_case(
        fmu_dir, 1, tolerance=1e-8, model_description=model_description,
        output=["ankle.angle", "soleus.fiberLength"], fmi_type="ModelExchange",
    )
    t = r["time"]
    events = t[1:][np.diff(t) == 0.0]
    print("events at", events)
    assert len(events) >= 2
    row = lambda te: int(np.flatnonzero(t == te)[0])
    edge = -math.pi / 4
    at_edge = [te for te in events if abs(r["ankle.angle"][row(te)] - edge) < 1e-7]
    assert at_edge, [r["ankle.angle"][row(te)] for te in events]
    assert abs(at_edge[0] - 0.1001979742) < 1e-6, at_edge
    lm_min = 0.05 * math.sin(math.radians(25)) / math.sin(math.radians(89))
    at_min = [te for te in events if abs(r["soleus.fiberLength"][row(te)] - lm_min) < 1e-7]
    assert at_min, [r["soleus.fiberLength"][row(te)] for te in events]
    # The same switches, at the same times, as the FMU's own integrator
    # locates them in Co-Simulation (tests/events.rs, tolerance 1e-12): the
    # angle range, the LMmin rest, the force-velocity clamp, the slack tendon.
    co_simulation = [0.1001979743, 0.1063235230, 0.1066431906, 0.1066801591]
    later = [te for te in events if te > 0.06]
    assert len(later) == len(co_simulation), later
    for te, tc in zip(later, co_simulation):
        assert abs(te - tc) < 1e-6, (later, co_simulation)


def test_radau_with_directional_derivatives_beats_the_co_simulation_coupling(fmu_path, tmp_path, capsys):
    """examples/radau_plant.py: the ankle's ME interface and a plant as one
    system under scipy's Radau (Jacobian from fmi2GetDirectionalDerivative)
    converge with Radau's tolerance; the Co-Simulation coupling of the same
    plant is off by its communication step."""
    import radau_plant

    t = np.linspace(0.0, radau_plant.STOP, 201)
    reference, _ = radau_plant.radau(fmu_path, 1e-10, t)
    me, stats = radau_plant.radau(fmu_path, 1e-6, t)
    cs = radau_plant.co_simulation(fmu_path, 1e-3, t)
    e_me, e_cs = np.max(np.abs(me - reference)), np.max(np.abs(cs - reference))
    print(f"Radau 1e-6: {e_me:.2e} rad ({stats}), Co-Simulation 1 ms: {e_cs:.2e} rad")
    assert stats["jacobians"] > 0
    assert e_me < 1e-7
    assert e_cs > 100 * e_me
