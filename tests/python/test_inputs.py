"""The input files and how the excitation reaches the FMU."""

import numpy as np
import pytest

import run_case
from conftest import MUSCLES

BETA = 0.25
T_ACT = 0.01


def a_ss(u):
    return u / (BETA + (1 - BETA) * u)


@pytest.mark.parametrize("case", [1, 2])
def test_input_files_cover_the_run(case):
    from fmpy.util import read_csv

    signal = read_csv(str(run_case.CASES[case]["input"]))
    assert signal.dtype.names == ("time",) + tuple(f"{m}.excitation" for m in MUSCLES)
    assert signal["time"][0] == 0.0
    assert signal["time"][-1] == pytest.approx(0.2)
    assert np.all(np.diff(signal["time"]) >= 0)


def test_case1_switches_at_50_ms_in_fmpy():
    """fmpy's own interpolation (what simulate_fmu applies at each
    communication point, after_event=True) gives 0.01 strictly before
    0.05 s and 1 from 0.05 s on, on a 0.1 ms grid."""
    from fmpy.simulation import Input

    signal = run_case.read_input(1)
    t = signal["time"]
    assert np.all(signal["ankle.externalMoment"] == 0.0)
    table = np.stack([signal[f"{m}.excitation"] for m in MUSCLES])
    for k in range(0, 2001):
        time = k * 1e-4
        values, _ = Input.interpolate(time=time, t=t, table=table, after_event=True)
        expected = 1.0 if k >= 500 else 0.01
        assert values[0] == pytest.approx(expected, abs=1e-12), f"soleus u at t = {time}: {values[0]}"
        assert values[1:] == pytest.approx([0.01] * 3)
    assert 0.05 in Input.findEvents(signal, model_description=type("md", (), {"modelVariables": []})())


def test_case1_activation_switches_at_50_ms(simulate):
    """In the FMU: soleus activation rests at a_ss(0.01) up to 0.05 s and
    rises from there, as u = 1 held over [0.05, 0.051] gives
    a = 1 - (1 - a0)·exp(-dt/Tact)."""
    r = simulate(case=1)
    t, a = r["time"], r["soleus.activation"]
    before = t <= 0.05 + 1e-9
    assert np.max(np.abs(a[before] - a_ss(0.01))) < 1e-6, (
        f"activation before 0.05 s deviates from a_ss(0.01) = {a_ss(0.01):.6f} "
        f"by up to {np.max(np.abs(a[before] - a_ss(0.01))):.3g}"
    )
    i = int(np.argmin(np.abs(t - 0.051)))
    expected = 1 - (1 - a_ss(0.01)) * np.exp(-0.001 / T_ACT)
    assert t[i] == pytest.approx(0.051)
    assert a[i] == pytest.approx(expected, abs=1e-4), f"activation at 0.051 s: {a[i]:.6f}, expected {expected:.6f}"


def test_activation_starts_at_steady_state_of_constant_input(simulate):
    r = simulate(constant={m: 0.01 for m in MUSCLES}, stop_time=0.01)
    assert round(a_ss(0.01), 4) == 0.0388
    for m in MUSCLES:
        a0 = r[f"{m}.activation"][0]
        assert a0 == pytest.approx(a_ss(0.01), abs=1e-6), f"{m}.activation(0) = {a0:.6f}, expected 0.0388"


def test_case2_activations_start_at_steady_state(simulate):
    r = simulate(case=2)
    for m, u in (("soleus", 0.02), ("gasmed", 0.02), ("gaslat", 0.02), ("tibant", 1.0)):
        a0 = r[f"{m}.activation"][0]
        assert a0 == pytest.approx(a_ss(u), abs=1e-6), f"{m}.activation(0) = {a0:.6f}, expected {a_ss(u):.6f}"
