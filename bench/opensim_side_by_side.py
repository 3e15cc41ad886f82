#!/usr/bin/env python3
"""The thesis's case 2 in OpenSim 4.6 and in ankle.fmu (muscleModel =
thelen2003), timed in turn in one process, at matched accuracy.

    .venv/bin/python bench/opensim_side_by_side.py [--fmu target/fmu/ankle.fmu] [--repeat 20]

- OpenSim: the validation's equivalent model (tests/validation/opensim_model.py),
  initialized and equilibrated outside the timing; only `Manager.integrate(0.2)`
  is timed (RungeKuttaMerson, the given accuracy).
- FMU, one step: instantiate ... exitInitializationMode outside the timing,
  then one fmi2DoStep over 0.2 s timed (the FMU's own adaptive steps), the
  same job as Manager.integrate.
- FMU through fmpy: the whole simulate_fmu call with 1 ms communication
  steps, as a user runs it (instantiation and the Python loop included).

Accuracy is the angle error at 0.2 s against OpenSim at accuracy 1e-10
(tests/validation/data/opensim_case2.csv). Prints a table and the ratio.
"""

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "validation"))
sys.path.insert(0, str(ROOT / "scripts"))

import compare  # noqa: E402
import run_case  # noqa: E402


def reference_angle():
    ref = compare.load_csv(ROOT / "tests" / "validation" / "data" / "opensim_case2.csv")
    return ref["theta"][-1]


def time_opensim(accuracy, repeat):
    import opensim as osim
    import opensim_model as om
    import ankle_setup as A

    times, angle = [], None
    for _ in range(repeat):
        model = om.build_model(2)
        state = model.initSystem()
        for k in A.CASES[2]:
            m = osim.Thelen2003Muscle.safeDownCast(model.getMuscles().get(k))
            m.setActivation(state, A.excitation(2, k, 0.0))
        model.equilibrateMuscles(state)
        manager = osim.Manager(model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(accuracy)
        state.setTime(0.0)
        manager.initialize(state)
        t0 = time.perf_counter()
        state = manager.integrate(0.2)
        times.append(time.perf_counter() - t0)
        angle = model.getCoordinateSet().get("ankle_angle").getValue(state)
    return times, angle


def time_fmu_one_step(fmu, tol, repeat):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    unzip = extract(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="side-by-side")
    times, angle = [], None
    # fmpy's freeInstance also unloads the library: instantiate once and
    # reset between runs.
    slave.instantiate()
    for _ in range(repeat):
        slave.setupExperiment(tolerance=tol, startTime=0.0)
        slave.setInteger([vr["muscleModel"]], [2])
        slave.enterInitializationMode()
        slave.setReal([vr[f"{m}.excitation"] for m in run_case.MUSCLES], [0.02, 0.02, 0.02, 1.0])
        slave.exitInitializationMode()
        t0 = time.perf_counter()
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.2)
        times.append(time.perf_counter() - t0)
        angle = slave.getReal([vr["ankle.angle"]])[0]
        slave.reset()
    slave.freeInstance()
    return times, angle


def time_fmu_fmpy(fmu, tol, repeat):
    times, angle = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = run_case.simulate_case(fmu, 2, step=1e-3, tolerance=tol,
                                   start_values={"muscleModel": 2}, output=["ankle.angle"])
        times.append(time.perf_counter() - t0)
        angle = r["ankle.angle"][-1]
    return times, angle


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu", default=os.environ.get("ANKLE_FMU", str(ROOT / "target" / "fmu" / "ankle.fmu")))
    p.add_argument("--repeat", type=int, default=20)
    p.add_argument("--accuracy", type=float, default=1e-6, help="OpenSim accuracy and FMU tolerance")
    a = p.parse_args()
    ref = reference_angle()
    rows = []
    for name, (times, angle) in [
        ("OpenSim 4.6 Manager.integrate", time_opensim(a.accuracy, a.repeat)),
        ("ankle.fmu, one fmi2DoStep of 0.2 s", time_fmu_one_step(a.fmu, a.accuracy, a.repeat)),
        ("ankle.fmu through fmpy, 1 ms steps", time_fmu_fmpy(a.fmu, a.accuracy, max(3, a.repeat // 4))),
    ]:
        rows.append((name, statistics.median(times), min(times), abs(angle - ref)))
    print(f"case 2, 0.2 s simulated, accuracy/tolerance {a.accuracy:g}; angle error at 0.2 s vs OpenSim at 1e-10")
    print()
    print("| run | median | min | angle error [deg] |")
    print("|---|---|---|---|")
    for name, med, mn, err in rows:
        print(f"| {name} | {med * 1e3:.3f} ms | {mn * 1e3:.3f} ms | {math.degrees(err):.1e} |")
    print()
    print(f"OpenSim / FMU (one step): {rows[0][1] / rows[1][1]:.0f}x")
    print(f"OpenSim / FMU through fmpy: {rows[0][1] / rows[2][1]:.1f}x")


if __name__ == "__main__":
    main()
