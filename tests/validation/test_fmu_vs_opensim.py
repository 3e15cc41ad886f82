"""The packed FMU with muscleModel = thelen2003, through fmpy, against
OpenSim 4.6's run of the same ankle (tests/validation/data/opensim_case*.csv,
which test_opensim.py checks OpenSim still reproduces).

Targets (issue 4): ankle angle within 0.05 deg and every tendon force within
0.5 % of F0 over 0 to 0.2 s, both sides at tight tolerance (FMU 1e-10,
OpenSim RungeKuttaMerson at accuracy 1e-10). Writes the table of
differences to out/validation/fmu_vs_opensim.md; plot_validation.py copies
it into docs/validation.md.

Starts in motion (issue 13, MODEL.md 10): the same targets from several
initial angles and angular velocities of both signs, OpenSim run live from
the same state (out/validation/start_in_motion_vs_opensim.md).
"""

import math
import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "scripts"))
import ankle_setup as A  # noqa: E402
import compare  # noqa: E402
import run_case  # noqa: E402

OUT = ROOT / "out" / "validation"
THELEN2003 = 2


def fmu_path():
    path = Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu"))
    if not path.is_file():
        pytest.fail(f"no FMU at {path}: run `cargo run -p fmu-pack --release`", pytrace=False)
    return path


def fmu_run(case, theta0=0.0, omega0=0.0, interface="CoSimulation"):
    """The FMU's run of `case` from angle theta0 and velocity omega0, in
    compare.py's columns, through `interface` (Model Exchange: fmpy's CVode
    integrates the FMU's equations)."""
    start = {"muscleModel": THELEN2003, "ankle.initialAngle": theta0, "ankle.initialAngularVelocity": omega0}
    r = run_case.simulate_case(
        fmu_path(), case, step=1e-3, tolerance=1e-10, start_values=start, fmi_type=interface
    )
    if interface == "ModelExchange":
        # Rows at the communication points only (fmpy adds rows at events).
        keep = [i for i, t in enumerate(r["time"]) if abs(t * 1e3 - round(t * 1e3)) < 1e-6]
        keep = [i for j, i in enumerate(keep) if j + 1 == len(keep) or r["time"][keep[j + 1]] != r["time"][i]]
        r = r[keep]
    run = {"time": list(r["time"]), "theta": list(r["ankle.angle"]), "omega": list(r["ankle.angularVelocity"])}
    keys = ["soleus"] if case == 1 else A.KEYS
    for k in keys:
        run[f"{k}_activation"] = list(r[f"{k}.activation"])
        run[f"{k}_fiber_length"] = list(r[f"{k}.fiberLength"])
        run[f"{k}_tendon_force"] = list(r[f"{k}.tendonForce"])
    return run


_results = {}


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("case", [1, 2])
def test_thelen2003_fmu_matches_opensim(case, interface):
    ref = compare.load_csv(HERE / "data" / f"opensim_case{case}.csv")
    run = fmu_run(case, interface=interface)
    diffs = compare.differences(ref, run)
    if interface == "CoSimulation":
        _results[case] = diffs
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "fmu_vs_opensim.md").write_text(compare.markdown_table(dict(sorted(_results.items()))))
    print(compare.markdown_table({case: diffs}))
    assert_within_targets(f"case {case}", diffs)


def assert_within_targets(what, diffs):
    for name, v, unit, at, target in diffs:
        if target is not None:
            assert v <= target, f"{what}: {name} differs by {v:.3g} {unit} at t = {at} (target {target})"


# Starts in motion (MODEL.md 10): OpenSim's equilibrateMuscles gives each
# fiber its share of the path's velocity, and so must the FMU. Angles in deg
# and velocities in rad/s of both signs, inside the fitted range; OpenSim is
# run live from the same angle and speed (opensim_model.run_case).
MOTION_STARTS = [
    (2, 20.0, -2.0),
    (2, 0.0, 1.0),
    (2, -15.0, 3.0),
    (2, 10.0, -4.0),
    (1, 0.0, -1.0),
    (1, -10.0, 2.0),
]


@pytest.mark.parametrize("case, theta0_deg, omega0", MOTION_STARTS)
def test_thelen2003_start_in_motion_matches_opensim(case, theta0_deg, omega0):
    import opensim_model

    theta0 = math.radians(theta0_deg)
    header, rows = opensim_model.run_case(case, theta0=theta0, omega0=omega0)
    ref = {h: [r[i] for r in rows] for i, h in enumerate(header)}
    diffs = compare.differences(ref, fmu_run(case, theta0, omega0))
    key = f"{case}, {theta0_deg:g} deg, {omega0:g} rad/s"
    _motion_results[key] = diffs
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "start_in_motion_vs_opensim.md").write_text(compare.markdown_table(_motion_results))
    print(compare.markdown_table({key: diffs}))
    assert_within_targets(key, diffs)
    # Both runs really start in motion.
    assert ref["omega"][0] == pytest.approx(omega0) and ref["theta"][0] == pytest.approx(theta0)


_motion_results = {}
