#!/usr/bin/env python3
"""What Model Exchange buys: the ankle and a plant integrated as one system.

The plant is the foot with an extra inertia and a torsional spring on the
ankle axis: (I_foot + J) * domega/dt = M_ankle - k * theta. The FMU runs as
Model Exchange with jointMode = prescribedKinematics: its muscle states are
integrated together with the plant's theta and omega by scipy's implicit
Radau method, with ankle.angleIn = theta and ankle.angularVelocityIn =
omega, and Radau's Jacobian assembled from fmi2GetDirectionalDerivative
(derivatives and ankle.moment with respect to the FMU's states and the
two angle inputs: exact, not differenced).

The same plant coupled through Co-Simulation (the FMU's own integrator,
the moment held over each communication step H, the plant's spring-mass
step solved exactly for that moment, the angle input's acceleration given
to the FMU as an input derivative) converges to it at first order in H.
The thesis's case 2 excitations (MODEL.md 11), 0.2 s.

    .venv/bin/python examples/radau_plant.py            # table, out/radau_plant.png
    .venv/bin/python examples/radau_plant.py --quick    # fewer CS steps sizes

Prints the table of max angle differences against a tight Radau run.
"""

from __future__ import annotations

import argparse
import ctypes
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ankle_slave import DEFAULT_FMU, MUSCLES, ROOT, AnkleSlave  # noqa: E402

CASE2 = {"soleus": 0.02, "gasmed": 0.02, "gaslat": 0.02, "tibant": 1.0}
EXTRA_INERTIA = 0.01  # kg·m², J
SPRING = 40.0  # N·m/rad, k
STOP = 0.2


class AnkleEquations:
    """ankle.fmu's Model Exchange interface through fmpy's FMU2Model."""

    def __init__(self, fmu, tolerance: float):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Model

        fmu = str(fmu)
        self.md = read_model_description(fmu)
        self.dir = extract(fmu)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.model = FMU2Model(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.modelExchange.modelIdentifier,
                               instanceName="ankle-me")
        m = self.model
        m.instantiate()
        m.setupExperiment(tolerance=tolerance, startTime=0.0)
        m.setInteger([self.vr("jointMode")], [2])
        m.enterInitializationMode()
        m.setReal([self.vr(f"{k}.excitation") for k in MUSCLES], [CASE2[k] for k in MUSCLES])
        m.exitInitializationMode()
        m.newDiscreteStates()
        m.enterContinuousTimeMode()
        self.n = len(self.md.derivatives)
        self.states = [self.md.derivatives[i].variable.derivative.valueReference for i in range(self.n)]
        self.ders = [d.variable.valueReference for d in self.md.derivatives]
        self.x = (ctypes.c_double * self.n)()
        self.dx = (ctypes.c_double * self.n)()
        m.getContinuousStates(self.x, self.n)
        self.x0 = np.array(self.x)
        self.angle_in = [self.vr("ankle.angleIn"), self.vr("ankle.angularVelocityIn")]
        self.moment = self.vr("ankle.moment")
        self.rhs_calls = 0
        self.jacobians = 0

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def set_point(self, t: float, y: np.ndarray) -> None:
        self.model.setTime(t)
        self.model.setReal(self.angle_in, [y[0], y[1]])
        self.x[:] = y[2:]
        self.model.setContinuousStates(self.x, self.n)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """[theta, omega, FMU states]' for the coupled system."""
        self.rhs_calls += 1
        self.set_point(t, y)
        self.model.getDerivatives(self.dx, self.n)
        m = self.model.getReal([self.moment])[0]
        omega_rate = (m - SPRING * y[0]) / (foot_inertia(self) + EXTRA_INERTIA)
        return np.concatenate(([y[1], omega_rate], np.array(self.dx)))

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """d(rhs)/dy from directional derivatives: one call per column."""
        self.jacobians += 1
        self.set_point(t, y)
        unknowns = self.ders + [self.moment]
        knowns = self.angle_in + self.states
        n = len(y)
        j = np.zeros((n, n))
        i_total = foot_inertia(self) + EXTRA_INERTIA
        for c, known in enumerate(knowns):
            d = np.array(self.model.getDirectionalDerivative(unknowns, [known], [1.0]))
            j[2:, c] = d[:-1]
            j[1, c] = d[-1] / i_total
        j[0, 1] += 1.0
        j[1, 0] -= SPRING / i_total
        return j

    def close(self):
        self.model.terminate()
        self.model.freeInstance()


_inertia = {}


def foot_inertia(eq) -> float:
    if "I" not in _inertia:
        _inertia["I"] = eq.model.getReal([eq.vr("foot.inertia")])[0]
    return _inertia["I"]


def radau(fmu, rtol: float, t_eval: np.ndarray):
    """The coupled system by scipy's Radau with the FMU's exact Jacobian."""
    from scipy.integrate import solve_ivp

    eq = AnkleEquations(fmu, tolerance=rtol)
    y0 = np.concatenate(([0.0, 0.0], eq.x0))
    start = time.perf_counter()
    sol = solve_ivp(eq.rhs, (0.0, STOP), y0, method="Radau", jac=eq.jacobian,
                    rtol=rtol, atol=rtol * np.maximum(1e-2, np.abs(y0)), t_eval=t_eval)
    elapsed = time.perf_counter() - start
    stats = {"rhs": eq.rhs_calls, "jacobians": eq.jacobians, "seconds": elapsed}
    eq.close()
    assert sol.success, sol.message
    return sol.y[0], stats


def co_simulation(fmu, h: float, t_eval: np.ndarray):
    """The plant coupled through Co-Simulation at communication step h: the
    moment held over each step, the plant's step solved exactly for it."""
    i_total = None
    with AnkleSlave(fmu, start_values={"jointMode": 2}, tolerance=1e-10) as s:
        s.set({f"{k}.excitation": CASE2[k] for k in MUSCLES})
        s.initialize()
        i_total = s.get("foot.inertia") + EXTRA_INERTIA
        w = math.sqrt(SPRING / i_total)
        theta, omega = 0.0, 0.0
        times, angles = [0.0], [0.0]
        n = int(round(STOP / h))
        for k in range(n):
            s.set({"ankle.angleIn": theta, "ankle.angularVelocityIn": omega})
            m = s.get("ankle.moment")
            s.set_derivatives({"ankle.angularVelocityIn": (m - SPRING * theta) / i_total})
            s.step(h)
            # theta'' = (m - k theta)/I with m held: a shifted oscillator.
            eq = m / SPRING
            c, sn = math.cos(w * h), math.sin(w * h)
            theta, omega = eq + (theta - eq) * c + omega / w * sn, -(theta - eq) * w * sn + omega * c
            times.append((k + 1) * h)
            angles.append(theta)
    return np.interp(t_eval, times, angles)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default=str(DEFAULT_FMU))
    p.add_argument("--quick", action="store_true", help="Co-Simulation at 10 and 1 ms only")
    p.add_argument("--plot", default=str(ROOT / "out" / "radau_plant.png"))
    a = p.parse_args(argv)
    t = np.linspace(0.0, STOP, 201)
    reference, ref_stats = radau(a.fmu, 1e-10, t)
    rows = []
    for rtol in (1e-4, 1e-6, 1e-8):
        x, st = radau(a.fmu, rtol, t)
        rows.append((f"Model Exchange + plant, Radau rtol {rtol:g}", np.max(np.abs(x - reference)), st))
    steps = (1e-2, 1e-3) if a.quick else (1e-2, 1e-3, 1e-4)
    cs = {}
    for h in steps:
        start = time.perf_counter()
        cs[h] = co_simulation(a.fmu, h, t)
        rows.append((f"Co-Simulation + plant, H = {h * 1e3:g} ms", np.max(np.abs(cs[h] - reference)),
                     {"seconds": time.perf_counter() - start}))
    print(f"reference: Radau at rtol 1e-10 ({ref_stats['jacobians']} Jacobians from directional derivatives)")
    print()
    print("| coupling | max angle difference [deg] | FMU rhs calls | Jacobians | wall time [s] |")
    print("|---|---|---|---|---|")
    for name, err, st in rows:
        print(f"| {name} | {math.degrees(err):.2e} | {st.get('rhs', '')} | "
              f"{st.get('jacobians', '')} | {st['seconds']:.2f} |")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6), constrained_layout=True)
    ax[0].plot(t, np.degrees(reference), color="black", label="Model Exchange + plant (Radau)")
    for h, x in cs.items():
        ax[0].plot(t, np.degrees(x), "--", label=f"Co-Simulation, H = {h * 1e3:g} ms")
        ax[1].semilogy(t[1:], np.degrees(np.abs(x - reference))[1:] + 1e-12, label=f"H = {h * 1e3:g} ms")
    ax[0].set_ylabel("ankle angle [deg]")
    ax[0].legend(fontsize="small")
    ax[1].set_ylabel("|Co-Simulation - Radau| [deg]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(fontsize="small")
    fig.suptitle(f"case 2, foot + {EXTRA_INERTIA} kg·m² + spring {SPRING} N·m/rad")
    Path(a.plot).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.plot, dpi=110)
    print(f"\nwrote {a.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
