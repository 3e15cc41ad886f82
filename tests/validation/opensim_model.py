"""The 1-DOF ankle in OpenSim 4.6 with Thelen2003Muscle, built programmatically.

    .venv/bin/python tests/validation/opensim_model.py [--accuracy 1e-10] [--out DIR]

writes DIR/opensim_case1.csv and DIR/opensim_case2.csv (default DIR:
tests/validation/data, the reference the Rust test tests/thelen2003.rs
compares against).

The model (issue 4, MODEL.md 2, 3, 9, 11):
- one body `foot` (mass 1 kg at the joint centre, so its inertia about the
  pin axis is just Izz = foot.inertia = 0.0147663 kg m^2) on a PinJoint to
  ground; its coordinate `ankle_angle` is theta, dorsiflexion positive. The
  sign needs no spatial convention: the muscles' paths are
  FunctionBasedPaths of that coordinate, which apply the generalized force
  -FT*dlMT/dtheta = r*FT, the moment of MODEL.md 9;
- gravity off, no damping, no joint limits;
- Thelen2003Muscles with the gait2392 parameters and the property values of
  ankle_setup.THELEN set explicitly (not left to OpenSim's defaults);
- each path's length function is an ExpressionBasedFunction (Lepton) of the
  coordinate: the quartic inside the fitted range and its linear
  continuation outside, written with step(); Lepton differentiates it
  symbolically, so lMT and the moment arm are exactly the FMU's (to
  rounding);
- excitations from a PrescribedController (an ExpressionBasedFunction of
  time for case 1's switch at t = 0.05 s: u = 0.01 up to and including
  0.05, 1 after);
- activation starts at the excitation's steady state (Thelen: a = u), fibers
  at OpenSim's own equilibrium (Model::equilibrateMuscles).
"""

import argparse
import csv
import math
import os
import sys

import opensim as osim

osim.Logger.removeFileSink()  # no opensim.log in the working directory
osim.Logger.setLevelString("warn")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ankle_setup as A  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
COORD = "/jointset/ankle/ankle_angle"


def _num(x):
    return repr(float(x))


def length_expression(c, var="q"):
    """lMT(q) as a Lepton expression, linear outside [ANGLE_MIN, ANGLE_MAX]."""
    a, b = A.ANGLE_MIN, A.ANGLE_MAX
    la, sa = A.path_polynomial(c, a)
    lb, sb = A.path_polynomial(c, b)
    quartic = (f"((((({_num(c[4])})*{var} + ({_num(c[3])}))*{var} + ({_num(c[2])}))*{var}"
               f" + ({_num(c[1])}))*{var} + ({_num(c[0])}))")
    low = f"(({_num(la)}) + ({_num(sa)})*({var} - ({_num(a)})))"
    high = f"(({_num(lb)}) + ({_num(sb)})*({var} - ({_num(b)})))"
    below = f"step(({_num(a)}) - {var} - 1e-300)"  # 1 for q < a (strictly)
    above = f"step({var} - ({_num(b)}) - 1e-300)"  # 1 for q > b
    return f"{below}*{low} + {above}*{high} + (1 - {below} - {above})*{quartic}"


def expression_function(expr, var):
    f = osim.ExpressionBasedFunction()
    f.setExpression(expr)
    f.setVariables(osim.StdVectorString([var]))
    return f


def excitation_function(case, key):
    before, t_switch, after = A.CASES[case][key]
    if t_switch is None:
        return osim.Constant(before)
    # step(x) is 1 for x >= 0: step(t_switch - t) is 1 up to and including t_switch.
    return expression_function(
        f"({_num(after)}) + ({_num(before - after)})*step({_num(t_switch)} - t)", "t")


def build_model(case):
    model = osim.Model()
    model.setName(f"ankle_thelen2003_case{case}")
    model.setGravity(osim.Vec3(0, 0, 0))
    I = A.FOOT_INERTIA
    foot = osim.Body("foot", 1.0, osim.Vec3(0, 0, 0), osim.Inertia(I, I, I))
    model.addBody(foot)
    joint = osim.PinJoint("ankle", model.getGround(), osim.Vec3(0), osim.Vec3(0),
                          foot, osim.Vec3(0), osim.Vec3(0))
    q = joint.updCoordinate()
    q.setName("ankle_angle")
    q.setRangeMin(-math.pi)
    q.setRangeMax(math.pi)
    q.setDefaultValue(0.0)
    q.setDefaultSpeedValue(0.0)
    model.addJoint(joint)

    controller = osim.PrescribedController()
    controller.setName("excitations")
    muscles = []
    for key, _ in A.CASES[case].items():
        f0, l0, lts, alpha0_deg, coeffs = A.MUSCLES[key]
        m = osim.Thelen2003Muscle()
        m.setName(key)
        m.set_max_isometric_force(f0)
        m.set_optimal_fiber_length(l0)
        m.set_tendon_slack_length(lts)
        m.set_pennation_angle_at_optimal(math.radians(alpha0_deg))
        for prop, value in A.THELEN.items():
            getattr(m, "set_" + prop)(value)
        m.set_min_control(A.THELEN["minimum_activation"])
        m.set_max_control(1.0)
        m.set_default_activation(A.excitation(case, key, 0.0))
        path = osim.FunctionBasedPath()
        path.setCoordinatePaths(osim.StdVectorString([COORD]))
        path.setLengthFunction(expression_function(length_expression(coeffs), "q"))
        m.set_path(path)
        model.addForce(m)
        controller.addActuator(m)
        muscles.append(m)
    model.addController(controller)
    for key in A.CASES[case]:
        controller.prescribeControlForActuator(key, excitation_function(case, key))
    model.finalizeConnections()
    return model


def run_case(case, accuracy=1e-10, method="RungeKuttaMerson", theta0=0.0, omega0=0.0):
    """OpenSim's run of `case`, from the angle theta0 (rad) and the angular
    velocity omega0 (rad/s): a start in motion when omega0 != 0, where
    equilibrateMuscles gives each fiber its share of the path's lengthening
    speed (Thelen2003Muscle::initMuscleState)."""
    model = build_model(case)
    state = model.initSystem()
    keys = list(A.CASES[case])
    muscles = [osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(k)) for k in keys]
    coord = model.getCoordinateSet().get("ankle_angle")
    coord.setValue(state, theta0)
    coord.setSpeedValue(state, omega0)
    for k, m in zip(keys, muscles):
        m.setActivation(state, A.excitation(case, k, 0.0))
    model.equilibrateMuscles(state)

    manager = osim.Manager(model)
    manager.setIntegratorMethod(getattr(osim.Manager, "IntegratorMethod_" + method))
    manager.setIntegratorAccuracy(accuracy)
    manager.setIntegratorMaximumStepSize(1e-3)
    state.setTime(0.0)
    manager.initialize(state)

    header = ["time", "theta", "omega"]
    for k in keys:
        header += [f"{k}_activation", f"{k}_fiber_length", f"{k}_tendon_force"]
    rows = []

    def record(s):
        model.realizeDynamics(s)
        row = [s.getTime(), coord.getValue(s), coord.getSpeedValue(s)]
        for m in muscles:
            row += [m.getActivation(s), m.getFiberLength(s), m.getTendonForce(s)]
        rows.append(row)

    record(state)
    n = int(round(A.T_END / A.DT_OUT))
    for i in range(1, n + 1):
        state = manager.integrate(i * A.DT_OUT)
        record(state)
    return header, rows


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([repr(float(x)) for x in r])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--accuracy", type=float, default=1e-10)
    ap.add_argument("--method", default="RungeKuttaMerson")
    ap.add_argument("--out", default=os.path.join(HERE, "data"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    print(f"OpenSim {osim.__version__}, integrator {args.method}, accuracy {args.accuracy}")
    for case in (1, 2):
        header, rows = run_case(case, args.accuracy, args.method)
        path = os.path.join(args.out, f"opensim_case{case}.csv")
        write_csv(path, header, rows)
        last = rows[-1]
        print(f"case {case}: theta(0.2) = {math.degrees(last[1]):.6f} deg -> {path}")


if __name__ == "__main__":
    main()
