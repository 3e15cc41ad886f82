"""More importers than fmpy (issue 11): the Open Simulation Platform's
libcosim (libcosimpy, with the FMI Library inside) and Ecos (ecospy) run the
thesis's case 2 from the packed FMU and reproduce fmpy's angle at 0.2 s.

Each importer runs in its own process (this file, run as a script), so that
what its C++ core prints about the FMU is captured and checked: a warning
other than the one recorded below fails the test.

Ecos runs the `unzip` program to unpack the FMU (scripts/setup installs it
for the tests: a fresh machine found it missing, and Ecos then crashed).

Recorded: libcosim 0.0.6 prints, once per Enumeration variable,
"FMI 2.0 Enumeration variable type not supported, variable with name
<name> will be ignored". The cause is libcosim's: FMI 2.0 allows
Enumeration variables and the FMU's five (controlMode, jointMode,
muscleModel, activationInitialization, fiberInitialization) are valid;
libcosim cannot set them, so under libcosim they keep their start values
(the defaults). Turning them into Integers would take the item names from
every other importer, so the FMU keeps them.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

CASE2 = {"soleus.excitation": 0.02, "gasmed.excitation": 0.02, "gaslat.excitation": 0.02, "tibant.excitation": 1.0}
STEP = 1e-3
STEPS = 200
LIBCOSIM_ENUM_WARNING = re.compile(
    r"\[warning\] FMI 2\.0 Enumeration variable type not supported, variable with name (\S+) will be ignored"
)


def run_libcosim(fmu: str) -> dict:
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
    step_ns = round(STEP * 1e9)  # libcosim's time is integer nanoseconds
    execution = CosimExecution.from_step_size(step_size=step_ns)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=fmu, instance_name="ankle"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    for name, value in CASE2.items():
        execution.real_initial_value(index, vr[name], value)
    assert execution.simulate_until(target_time=STEPS * step_ns)
    return {"time": STEPS * STEP, "angle": observer.last_real_values(index, [vr["ankle.angle"]])[0]}


def run_ecos(fmu: str) -> dict:
    from ecospy import EcosSimulation, EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("ankle", fmu)
    structure.add_parameter_set("case2", {f"ankle::{n}": v for n, v in CASE2.items()})
    sim = EcosSimulation(structure=structure, step_size=STEP)
    assert sim.init(parameter_set="case2")
    # 200 steps, not step_until(0.2): Ecos adds up its time, and 0.2 then
    # falls one step short.
    t = sim.step(STEPS)
    angle = sim.get_real("ankle::ankle.angle")
    sim.terminate()
    sim.free()
    return {"time": t, "angle": angle}


def run_importer(name: str, fmu) -> tuple[dict, list[str]]:
    """(the importer's result, the warning lines it printed)."""
    out = subprocess.run([sys.executable, __file__, name, str(fmu)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    result = json.loads(out.stdout.strip().splitlines()[-1])
    text = out.stdout + out.stderr
    warnings = [line for line in text.splitlines() if re.search(r"warn|error", line, re.IGNORECASE)]
    return result, warnings


@pytest.fixture(scope="module")
def fmpy_angle(simulate):
    result = simulate(case=2)
    assert abs(result["time"][-1] - 0.2) < 1e-12
    return float(result["ankle.angle"][-1])


def test_libcosim_reproduces_fmpys_angle(fmu_path, fmpy_angle, model_description):
    result, warnings = run_importer("libcosim", fmu_path)
    # Same communication points (integer nanoseconds) as fmpy: same numbers.
    assert result["angle"] == pytest.approx(fmpy_angle, abs=1e-12)
    enums = {v.name for v in model_description.modelVariables if v.type == "Enumeration"}
    ignored = set()
    for line in warnings:
        m = LIBCOSIM_ENUM_WARNING.search(line)
        assert m, f"libcosim printed an unexpected warning: {line}"
        ignored.add(m.group(1))
    assert ignored == enums, "the recorded warning names exactly the Enumeration variables"


def test_ecos_reproduces_fmpys_angle(fmu_path, fmpy_angle):
    result, warnings = run_importer("ecos", fmu_path)
    assert warnings == []
    assert result["time"] == pytest.approx(0.2, abs=1e-12)
    # Ecos's summed time puts its communication points a few ulps off
    # fmpy's, so the angles agree to rounding, not bit for bit.
    assert result["angle"] == pytest.approx(fmpy_angle, abs=1e-12)


if __name__ == "__main__":
    runner = {"libcosim": run_libcosim, "ecos": run_ecos}[sys.argv[1]]
    print(json.dumps(runner(sys.argv[2])))
