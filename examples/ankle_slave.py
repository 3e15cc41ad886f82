"""A thin wrapper around fmpy's low-level FMI 2.0 Co-Simulation API for
ankle.fmu, shared by the examples: instantiate, set start values and inputs
by name, step, read outputs by name.

    slave = AnkleSlave(fmu_path, start_values={"jointMode": 2}, tolerance=1e-8)
    slave.set({"tibant.excitation": 1.0})   # before initialization ends ...
    slave.initialize()
    slave.set({"ankle.angleIn": 0.1})       # ... or at a communication point
    slave.set_derivatives({"ankle.angularVelocityIn": -3.0})
    slave.step(1e-3)
    slave.get("ankle.moment")
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FMU = Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu"))
MUSCLES = ("soleus", "gasmed", "gaslat", "tibant")


class AnkleSlave:
    """One instance of ankle.fmu, driven through fmpy.fmi2.FMU2Slave."""

    def __init__(self, fmu, start_values: dict | None = None, tolerance: float = 1e-6,
                 start_time: float = 0.0, instance_name: str = "ankle", unzipdir: str | None = None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        fmu = str(fmu)
        self.md = read_model_description(fmu)
        self._own_dir = None
        if unzipdir is None:
            unzipdir = extract(fmu) if not os.path.isdir(fmu) else fmu
            self._own_dir = unzipdir if unzipdir != fmu else None
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=instance_name)
        self.slave.instantiate()
        self.slave.setupExperiment(tolerance=tolerance, startTime=start_time)
        self.time = start_time
        self._start_values = dict(start_values or {})
        self.set(self._start_values)
        self.slave.enterInitializationMode()
        self._initialized = False

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def set(self, values: dict) -> None:
        """Sets Reals, Integers/Enumerations and Booleans by name."""
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {v.type}")

    def set_derivatives(self, derivatives: dict) -> None:
        """First time derivatives of Real inputs (fmi2SetRealInputDerivatives,
        order 1), holding from the current communication point on."""
        names = list(derivatives)
        vrs = [self.vr(n) for n in names]
        self.slave.setRealInputDerivatives(vrs, [1] * len(vrs), [float(derivatives[n]) for n in names])

    def initialize(self) -> None:
        self.slave.exitInitializationMode()
        self._initialized = True

    def get(self, name: str) -> float:
        return self.slave.getReal([self.vr(name)])[0]

    def get_many(self, names) -> list[float]:
        return self.slave.getReal([self.vr(n) for n in names])

    def step(self, h: float) -> None:
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def close(self) -> None:
        if self._initialized:
            self.slave.terminate()
        self.slave.freeInstance()
        if self._own_dir is not None:
            import shutil

            shutil.rmtree(self._own_dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
