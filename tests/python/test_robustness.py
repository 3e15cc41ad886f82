"""Robustness of the packed FMU as fmpy sees it (issue 3): validation, the
GUID check, loading and unloading many times, the refusals an importer can
run into, save/restore through fmpy, and printf-safe log messages.

Every test drives the packed FMU ($ANKLE_FMU) through fmpy's FMU2Slave with
a logger callback that records the raw messages (no printf proxy in between,
so a '%' the FMU sent would arrive as it is)."""

from __future__ import annotations

from ctypes import c_double, c_uint
import json
import math
import re
import struct
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
    fmi2Warning,
)

CASE2 = {"soleus": 0.02, "gasmed": 0.02, "gaslat": 0.02, "tibant": 1.0}
STEP = 1e-3


def packed_guid(fmu_path: Path) -> str:
    """The GUID of the packed modelDescription.xml, read from the zip."""
    with zipfile.ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return root.attrib["guid"]


# Every message any Log of this module received (checked for '%' at the end).
ALL_RECORDS: list[tuple[str, int, str, str]] = []


class Log:
    """An fmi2CallbackFunctions whose logger records every message as
    (instance, status, category, message), all str."""

    def __init__(self):
        self.records: list[tuple[str, int, str, str]] = []

        def logger(env, instance, status, category, message):
            dec = lambda b: b.decode("utf-8", "replace") if b is not None else ""  # noqa: E731
            record = (dec(instance), status, dec(category), dec(message))
            self.records.append(record)
            ALL_RECORDS.append(record)

        # keep the ctypes function objects alive as long as this object
        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def since(self, n: int) -> list[tuple[str, int, str, str]]:
        return self.records[n:]

    def messages(self, status: int | None = None) -> list[str]:
        return [m for (_, s, _, m) in self.records if status is None or s == status]


@pytest.fixture(scope="module")
def md(fmu_path):
    return read_model_description(str(fmu_path))


@pytest.fixture(scope="module")
def unzipdir(fmu_path, tmp_path_factory) -> str:
    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("robust_fmu")))


@pytest.fixture(scope="module")
def vr(md):
    refs = {v.name: v.valueReference for v in md.modelVariables}
    return lambda name: refs[name]


@pytest.fixture
def open_slave(md, unzipdir):
    """open_slave(name, guid=None) -> (FMU2Slave, Log), instantiated; every
    slave opened is freed (and its library handle closed) at the end."""
    opened = []

    def make(name="robust", guid=None, log=None):
        log = Log() if log is None else log
        fmu = FMU2Slave(
            guid=md.guid if guid is None else guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        try:
            fmu.instantiate(callbacks=log.callbacks, loggingOn=False)
        except Exception:
            fmu.freeLibrary()
            raise
        opened.append((fmu, log))
        return fmu, log

    yield make
    for fmu, _ in opened:
        fmu.freeInstance()  # fmi2FreeInstance, then dlclose (fmpy 0.3.32)


def initialize(fmu, vr, excitations=CASE2, tolerance=1e-6):
    fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr(f"{m}.excitation") for m in excitations], list(excitations.values()))
    fmu.exitInitializationMode()


def output_vrs(md) -> list[int]:
    return [v.valueReference for v in md.modelVariables if v.causality == "output"]


def run(fmu, vr, outs, k0: int, k1: int, excitations=CASE2) -> list[list[float]]:
    """Communication steps k0 .. k1-1 of STEP (t = k·STEP), setting the
    excitations before each; every output after each step."""
    rows = []
    evrs = [vr(f"{m}.excitation") for m in excitations]
    for k in range(k0, k1):
        fmu.setReal(evrs, list(excitations.values()))
        fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        rows.append(fmu.getReal(outs))
    return rows


def bits(rows: list[list[float]]) -> bytes:
    return b"".join(struct.pack("<%dd" % len(r), *r) for r in rows)


# ---------------------------------------------------------------------------
# The FMU as a file
# ---------------------------------------------------------------------------


def test_validate_fmu_reports_nothing(fmu_path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_the_binary_checks_the_packed_xmls_guid(fmu_path, md, open_slave):
    guid = packed_guid(fmu_path)
    assert guid == md.guid
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}", guid), guid

    # The packed XML's GUID is accepted ...
    fmu, log = open_slave("guid-ok", guid=guid)
    assert fmu.component is not None
    assert log.messages(fmi2Error) == []

    # ... and the same GUID with one character changed, in upper case, or
    # empty is not.
    changed = guid[:1] + ("1" if guid[1] != "1" else "2") + guid[2:]
    for wrong in (changed, guid.upper(), ""):
        assert wrong != guid
        log = Log()
        with pytest.raises(Exception, match="Failed to instantiate"):
            open_slave("guid-wrong", guid=wrong, log=log)
        errors = log.messages(fmi2Error)
        assert len(errors) == 1 and "GUID" in errors[0], log.records
    # The refusal names both GUIDs: the one the binary checks is the packed XML's.
    log = Log()
    with pytest.raises(Exception, match="Failed to instantiate"):
        open_slave("guid-wrong", guid=changed, log=log)
    m = re.search(r"GUID (\{[^}]*\}) does not match this binary's (\{[^}]*\})", log.messages(fmi2Error)[0])
    assert m, log.records
    assert m.group(1) == changed
    assert m.group(2) == guid, f"the binary checks {m.group(2)}, the packed XML says {guid}"

    # And the GUID string is in the shared library itself.
    with zipfile.ZipFile(fmu_path) as z:
        so = z.read(f"binaries/linux64/{md.coSimulation.modelIdentifier}.so")
    assert guid.encode() in so


# ---------------------------------------------------------------------------
# Loading and unloading
# ---------------------------------------------------------------------------

LOAD_UNLOAD = textwrap.dedent(
    r"""
    import json, shutil, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu_path, n, warmup = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    exc = [refs[m + ".excitation"] for m in ("soleus", "gasmed", "gaslat", "tibant")]
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]

    def rss_kib():
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])

    def maps_with_library():
        with open("/proc/self/maps") as f:
            return sum(1 for line in f if line.rstrip().endswith("/ankle.so"))

    rss, loaded, last = [], [], None
    for i in range(n):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="load-%d" % i)
        fmu.instantiate()
        fmu.setupExperiment(tolerance=1e-6, startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal(exc, [0.02, 0.02, 0.02, 1.0])
        fmu.exitInitializationMode()
        for k in range(20):   # 0.02 s
            fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        y = fmu.getReal(outs)
        if last is not None and y != last:
            raise SystemExit("run %d differs from run %d" % (i, i - 1))
        last = y
        fmu.terminate()
        fmu.freeInstance()   # fmi2FreeInstance, then fmpy's freeLibrary (dlclose)
        del fmu
        rss.append(rss_kib())
        loaded.append(maps_with_library())
    shutil.rmtree(unzipdir, ignore_errors=True)
    print(json.dumps({"rss_kib": rss, "mapped_after_unload": loaded, "warmup": warmup}))
    """
)


def test_load_run_unload_200_times_without_crash_or_growth(fmu_path):
    n, warmup = 200, 10
    proc = subprocess.run(
        [sys.executable, "-c", LOAD_UNLOAD, str(fmu_path), str(n), str(warmup)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, (
        f"the load/unload loop died with exit code {proc.returncode}\n"
        f"stdout: {proc.stdout[-2000:]}\nstderr: {proc.stderr[-4000:]}"
    )
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    rss = data["rss_kib"]
    assert len(rss) == n
    growth_mib = (rss[-1] - rss[warmup - 1]) / 1024
    print(
        f"RSS after warm-up ({warmup} loads): {rss[warmup - 1] / 1024:.1f} MiB; "
        f"after {n}: {rss[-1] / 1024:.1f} MiB; growth {growth_mib:+.2f} MiB; "
        f"ankle.so mappings left after the last unload: {data['mapped_after_unload'][-1]}"
    )
    assert growth_mib < 8, f"RSS grew by {growth_mib:.2f} MiB over {n - warmup} load/run/unload cycles"


# ---------------------------------------------------------------------------
# Refusals an importer meets through fmpy
# ---------------------------------------------------------------------------


def test_nan_input_is_refused_with_error_naming_the_variable(md, vr, open_slave):
    fmu, log = open_slave("nan")
    initialize(fmu, vr)
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    before = fmu.getReal([vr("soleus.excitation")])[0]
    saved = fmu.getFMUstate()
    n = len(log.records)
    with pytest.raises(FMICallException) as e:
        fmu.setReal([vr("soleus.excitation")], [math.nan])
    assert e.value.function == "fmi2SetReal"
    assert e.value.status == fmi2Error
    new = log.since(n)
    assert [s for (_, s, _, _) in new] == [fmi2Error], new
    (_, _, category, message) = new[0]
    assert category == "logStatusError"
    assert "soleus.excitation" in message and "not finite" in message, message
    # Nothing changed; the instance is in the error state (FMI 2.0: no step
    # until a saved state is restored or the instance reset) ...
    assert fmu.getReal([vr("soleus.excitation")])[0] == before
    with pytest.raises(FMICallException):
        fmu.doStep(currentCommunicationPoint=STEP, communicationStepSize=STEP)
    assert "not allowed in state error" in log.messages()[-1]
    # ... and a state saved before goes on.
    fmu.setFMUstate(saved)
    fmu.freeFMUstate(saved)
    fmu.doStep(currentCommunicationPoint=STEP, communicationStepSize=STEP)


def test_excitation_above_one_is_clamped_with_a_warning(md, vr, open_slave):
    fmu, log = open_slave("clamp")
    initialize(fmu, vr)
    r = (vr("tibant.excitation"),)
    n = len(log.records)
    status = fmu.fmi2SetReal(fmu.component, (c_uint * 1)(*r), 1, (c_double * 1)(1.5))
    assert status == fmi2Warning
    new = log.since(n)
    assert [(s, c) for (_, s, c, _) in new] == [(fmi2Warning, "logStatusWarning")], new
    assert "tibant.excitation" in new[0][3] and "clamped to 1" in new[0][3], new[0][3]
    assert fmu.getReal(list(r)) == [1.0]
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    assert fmu.getReal(list(r)) == [1.0]


def test_do_step_at_the_wrong_communication_point_is_an_error(md, vr, open_slave):
    fmu, log = open_slave("wrong-time")
    initialize(fmu, vr)
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    angle = fmu.getReal([vr("ankle.angle")])
    saved = fmu.getFMUstate()
    for t in (0.0, 0.5, 2 * STEP, -STEP):
        n = len(log.records)
        with pytest.raises(FMICallException) as e:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        assert (e.value.function, e.value.status) == ("fmi2DoStep", fmi2Error)
        new = log.messages()[n:]
        assert len(new) == 1 and "currentCommunicationPoint" in new[0], new
        assert fmu.getReal([vr("ankle.angle")]) == angle
        fmu.setFMUstate(saved)  # out of the error state
    fmu.freeFMUstate(saved)
    # At the right time it goes on.
    fmu.doStep(currentCommunicationPoint=STEP, communicationStepSize=STEP)
    assert fmu.getReal([vr("ankle.angle")]) != angle


@pytest.mark.parametrize(
    "name, value, expect",
    [
        ("foot.inertia", -1.0, "foot.inertia = -1"),
        ("soleus.maxIsometricForce", 0.0, "soleus.maxIsometricForce = 0"),
        ("tibant.optimalFiberLength", -0.05, "tibant.optimalFiberLength = -0.05"),
    ],
)
def test_meaningless_parameter_is_refused_at_exit_initialization(md, vr, open_slave, name, value, expect):
    fmu, log = open_slave("param")
    fmu.setupExperiment(tolerance=1e-6, startTime=0.0)
    fmu.enterInitializationMode()
    good = fmu.getReal([vr(name)])[0]
    fmu.setReal([vr(name)], [value])  # accepted here; checked when initialization ends
    saved = fmu.getFMUstate()
    n = len(log.records)
    with pytest.raises(FMICallException) as e:
        fmu.exitInitializationMode()
    assert (e.value.function, e.value.status) == ("fmi2ExitInitializationMode", fmi2Error)
    errors = [m for (_, s, _, m) in log.since(n) if s == fmi2Error]
    assert errors and any(expect in m for m in errors), log.since(n)
    # No step: the instance is in the error state ...
    with pytest.raises(FMICallException):
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    assert "not allowed in state error" in log.messages()[-1]
    # ... but the state saved in initialization mode takes it back there,
    # where the value can be corrected.
    fmu.setFMUstate(saved)
    fmu.freeFMUstate(saved)
    fmu.setReal([vr(name)], [good])
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)


@pytest.mark.parametrize(
    "integers, name, value, excitation",
    [
        # a_ss = u/(beta + (1 - beta)u) cancels to 1/0 at u = 1
        ({}, "muscles.activationDeactivationRatio", 1e16, 1.0),
        # fiber-length mode has no equilibrium check to catch a path 1e16 m long
        ({"controlMode": 2}, "gasmed.path.c0", 1e16, 0.01),
    ],
)
def test_parameters_giving_a_non_finite_initial_state_are_refused(md, vr, open_slave, integers, name, value, excitation):
    fmu, log = open_slave("non-finite-start")
    if integers:
        fmu.setInteger([vr(k) for k in integers], list(integers.values()))
    fmu.setReal([vr(name)], [value])
    fmu.setupExperiment(tolerance=1e-6, startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr(f"{m}.excitation") for m in CASE2], [excitation] * len(CASE2))
    outs = output_vrs(md)
    # In initialization mode an output is either finite or refused ...
    try:
        y = fmu.getReal(outs)
    except FMICallException:
        y = []
    names = {v.valueReference: v.name for v in md.modelVariables}
    bad = [names[r] for r, x in zip(outs, y) if not math.isfinite(x)]
    assert bad == [], f"fmi2GetReal answered fmi2OK with non-finite {bad}"
    # ... and initialization does not end with a non-finite state.
    n = len(log.records)
    with pytest.raises(FMICallException) as e:
        fmu.exitInitializationMode()
    assert e.value.status == fmi2Error
    assert any(s == fmi2Error for (_, s, _, _) in log.since(n))


def test_save_restore_and_serialize_through_fmpy_are_bit_identical(md, vr, open_slave):
    outs = output_vrs(md)
    fmu, log = open_slave("save")
    initialize(fmu, vr)
    run(fmu, vr, outs, 0, 100)  # to 0.1 s
    state = fmu.getFMUstate()
    a = run(fmu, vr, outs, 100, 200)  # to 0.2 s
    fmu.setFMUstate(state)
    assert fmu.getReal([vr("ankle.angle")]) != a[-1][outs.index(vr("ankle.angle"))]
    b = run(fmu, vr, outs, 100, 200)
    serialized = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    assert serialized.startswith(b"ANKLEFMU")

    fresh, _ = open_slave("save-fresh")  # never initialized
    state2 = fresh.deSerializeFMUstate(serialized)
    fresh.setFMUstate(state2)
    fresh.freeFMUstate(state2)
    c = run(fresh, vr, outs, 100, 200)

    assert len(a) == 100 and all(len(r) == len(outs) for r in a)
    assert all(math.isfinite(x) for r in a for x in r)
    assert bits(a) == bits(b), "restored run differs from the original"
    assert bits(a) == bits(c), "run from the deserialized state differs from the original"
    assert log.messages(fmi2Error) == []


# ---------------------------------------------------------------------------
# printf-safe messages
# ---------------------------------------------------------------------------


def test_messages_contain_no_percent_sign(md, vr, open_slave):
    """Provoke messages that would carry a '%' (from the instance name, a
    log category) besides the usual ones, and check what reaches fmpy's
    logger: these and every message of the tests above."""
    fmu, log = open_slave("100%ankle %s %n")
    with pytest.raises(FMICallException):
        fmu.setDebugLogging(True, ["%s%s%n"])
    fmu.setDebugLogging(True, [])  # everything on, logAll included
    fmu.reset()  # out of the error state the refusal left
    initialize(fmu, vr)
    for value in (1.5, -0.5, math.nan):
        try:
            fmu.fmi2SetReal(fmu.component, (c_uint * 1)(vr("gasmed.excitation")), 1, (c_double * 1)(value))
        except FMICallException:
            pass
    for t in (0.0, 0.7):
        try:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        except FMICallException:
            pass
    assert len(log.records) >= 5, log.records
    # The category was named (its '%' spelled out) ...
    assert any('unknown log category " percents percents percentn"' in m for m in log.messages()), log.records
    # ... and nothing anywhere carries a '%'.
    bad = [r for r in ALL_RECORDS if "%" in r[0] or "%" in r[2] or "%" in r[3]]
    assert bad == [], bad
    assert len(ALL_RECORDS) > len(log.records)  # the other tests' messages were seen too


PRINTF_LOGGER = textwrap.dedent(
    r"""
    import shutil, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(sys.argv[1])
    unzipdir = extract(sys.argv[1])
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="%s%s%s%s%n%n")
    fmu.instantiate()   # fmpy's default callbacks: vsnprintf(message, ...) then print
    try:
        fmu.setDebugLogging(True, ["%s%s%s%s%n%n"])
    except FMICallException:
        pass
    fmu.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    print("survived")
    """
)


def test_fmpys_printf_logger_survives_percent_in_names(fmu_path):
    """fmpy's default logger formats the message with vsnprintf: a '%s' or
    '%n' reaching it from the FMU would read or write through garbage."""
    proc = subprocess.run(
        [sys.executable, "-c", PRINTF_LOGGER, str(fmu_path)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, f"exit code {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    assert "[ERROR] fmi2SetDebugLogging: unknown log category" in proc.stdout, proc.stdout
    assert "%" not in proc.stdout, proc.stdout
    assert proc.stdout.rstrip().endswith("survived")
