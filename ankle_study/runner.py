"""The worker side: runs design points on one FMU instance, reused.

Each worker thread keeps one instance of fmpy's low-level FMU2Slave per FMU
(the FMU extracted once per worker process) and, between runs, calls
fmi2Reset, which FMI 2.0 defines as returning the instance to the state
right after fmi2Instantiate. Within a run the FMI functions are called
directly (the FMU's library as fmpy's FMU2Slave loaded it), with
every argument as a ctypes object made once per plan (value-reference
arrays, times, step sizes, the sample buffer's row pointers; see
raw_functions): fmpy's convenience wrappers build new ctypes arrays and
check the status with an exception on every call, which costs more than a
1 ms step of the FMU itself.

A run's outcome is one of:
- "ok": the recorded quantities;
- "refused": fmi2ExitInitializationMode (or setting a value) returned an
  error, e.g. a tendon slack length longer than the musculotendon unit;
- "discarded": fmi2DoStep returned fmi2Discard (the integrator could not
  meet the tolerance); the message says at what time;
- "error": fmi2Error/fmi2Fatal from a step.
The message is what the FMU logged (its last error or warning lines).
"""

from __future__ import annotations

import ctypes
import os
import threading
from ctypes import POINTER, c_double, c_int, c_size_t, c_uint, c_void_p

import numpy as np

from .plan import RunPlan, evaluate_records

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
STATUS = {OK: "ok", WARNING: "warning", DISCARD: "discard", ERROR: "error", FATAL: "fatal"}

_local = threading.local()  # per thread: {fmu_sha256: Instance}
_extracted: dict = {}  # per process: fmu_sha256 -> extracted directory
_extract_lock = threading.Lock()


def register_fmu(sha256: str, directory: str) -> None:
    """Tell this process where an FMU is extracted (done by the worker
    plugin, or by the serial runner)."""
    with _extract_lock:
        _extracted[sha256] = directory


def extract_fmu_bytes(data: bytes, sha256: str, base_dir: str) -> str:
    """Extract an FMU (its zip bytes) once into base_dir/ankle-fmu-<sha>."""
    import io
    import zipfile

    with _extract_lock:
        if sha256 in _extracted and os.path.isdir(_extracted[sha256]):
            return _extracted[sha256]
        target = os.path.join(base_dir, f"ankle-fmu-{sha256[:16]}")
        tmp = f"{target}.{os.getpid()}.{threading.get_ident()}.tmp"
        if not os.path.isdir(target):
            with zipfile.ZipFile(io.BytesIO(data)) as z:
                z.extractall(tmp)
            try:
                os.rename(tmp, target)
            except OSError:  # another process extracted it first
                import shutil

                shutil.rmtree(tmp, ignore_errors=True)
        _extracted[sha256] = target
        return target


def instance_for(plan: RunPlan) -> "Instance":
    cache = getattr(_local, "instances", None)
    if cache is None:
        cache = _local.instances = {}
    inst = cache.get(plan.fmu_sha256)
    if inst is None or inst.broken:
        directory = _extracted.get(plan.fmu_sha256)
        if directory is None:
            raise RuntimeError(
                f"FMU {plan.fmu_sha256[:16]} is not on this worker: the study's worker plugin "
                "did not run here (register it with ankle_study.execute.FMUPlugin)")
        inst = cache[plan.fmu_sha256] = Instance(plan, directory)
    return inst


class Instance:
    """One FMU2Slave instance, its logger and its preallocated buffers."""

    def __init__(self, plan: RunPlan, directory: str):
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        self.messages: list[str] = []
        self.broken = False
        self.fresh = True

        def log(env, instance, status, category, message):
            self.messages.append(f"[{STATUS.get(status, status)}] {message.decode(errors='replace')}")

        self._logger = fmi2CallbackLoggerTYPE(log)  # kept alive with the instance
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self.slave = FMU2Slave(guid=plan.guid, unzipDirectory=directory,
                               modelIdentifier=plan.model_identifier,
                               instanceName=f"study-{os.getpid()}-{threading.get_ident()}")
        self.slave.instantiate(callbacks=self._callbacks)
        self.c = c_void_p(self.slave.component)
        self.fmi = raw_functions(self.slave.dll)
        self._buffers_for = None

    def _prepare(self, plan: RunPlan):
        """Buffers for this plan (kept while consecutive batches share it):
        every argument of every call as a ctypes object, made once."""
        key = plan.plan_id
        if self._buffers_for == key:
            return
        n_pts, n_rec, n_in = len(plan.times), len(plan.record_vrs), len(plan.input_vrs)
        self.samples = np.zeros((n_pts, n_rec))
        base, stride = self.samples.ctypes.data, self.samples.strides[0]
        rows = [ctypes.cast(base + k * stride, POINTER(c_double)) for k in range(n_pts)]
        self.row0 = rows[0]
        self.rec_vr, self.n_rec = (c_uint * n_rec)(*plan.record_vrs), c_size_t(n_rec)
        self.in_vr, self.n_in = (c_uint * n_in)(*plan.input_vrs), c_size_t(n_in)
        in_rows = [(c_double * n_in)(*plan.input_values[k]) for k in range(n_pts)]
        self.in_row0 = in_rows[0]
        self.in_order = (c_int * n_in)(*([1] * n_in))
        slopes = (None if plan.input_slopes is None else
                  [(c_double * n_in)(*plan.input_slopes[k]) for k in range(n_pts)])
        # The steps in segments between input changes: (inputs to set or
        # None, slopes to set or None, [(t, h, row after the step), ...]).
        self.segments = []
        set_at = set(int(k) for k in plan.input_set_at)
        for k in range(n_pts - 1):
            if k == 0 or k in set_at:
                self.segments.append((in_rows[k] if k > 0 and n_in else None,
                                      slopes[k] if slopes is not None else None, []))
            t, h = float(plan.times[k]), float(plan.times[k + 1] - plan.times[k])
            self.segments[-1][2].append((c_double(t), c_double(h), rows[k + 1]))
        self.fixed = [(kind, (c_uint * len(v))(*v), c_size_t(len(v)), _array(kind, x))
                      for kind, (v, x) in plan.fixed.items() if v]
        groups = {}
        for j, (kind, vr) in enumerate(zip(plan.param_types, plan.param_vrs)):
            groups.setdefault("Integer" if kind == "Enumeration" else kind, []).append((j, vr))
        self.param_groups = [(kind, [j for j, _ in g], (c_uint * len(g))(*[vr for _, vr in g]),
                              c_size_t(len(g))) for kind, g in groups.items()]
        self.setup_args = (c_int(1), c_double(plan.tolerance), c_double(0.0), c_int(1),
                           c_double(plan.stop_time))
        self._buffers_for = key

    def run(self, plan: RunPlan, point):
        """One design point -> (status, message, quantities or None)."""
        self._prepare(plan)
        fmi, c = self.fmi, self.c
        if not self.fresh and fmi.fmi2Reset(c) > WARNING:
            return self._fail("error", "fmi2Reset", ERROR)
        self.fresh = False
        self.messages.clear()
        fmi.fmi2SetupExperiment(c, *self.setup_args)
        setter = {"Real": fmi.fmi2SetReal, "Integer": fmi.fmi2SetInteger, "Boolean": fmi.fmi2SetBoolean}
        for kind, vr, n, values in self.fixed:
            if setter[kind](c, vr, n, values) > WARNING:
                return self._fail("refused", "setting the scenario's start values", ERROR)
        for kind, cols, vr, n in self.param_groups:
            if setter[kind](c, vr, n, _array(kind, [point[j] for j in cols])) > WARNING:
                return self._fail("refused", "setting the design point's values", ERROR)
        fmi.fmi2EnterInitializationMode(c)
        if self.n_in.value:
            fmi.fmi2SetReal(c, self.in_vr, self.n_in, self.in_row0)
        status = fmi.fmi2ExitInitializationMode(c)
        if status > WARNING:
            return self._fail("refused", "fmi2ExitInitializationMode", status)
        get, do_step, rec_vr, n_rec, no_prior = fmi.fmi2GetReal, fmi.fmi2DoStep, self.rec_vr, self.n_rec, TRUE
        get(c, rec_vr, n_rec, self.row0)
        for inputs, slopes, steps in self.segments:
            if inputs is not None:
                fmi.fmi2SetReal(c, self.in_vr, self.n_in, inputs)
            if slopes is not None:
                fmi.fmi2SetRealInputDerivatives(c, self.in_vr, self.n_in, self.in_order, slopes)
            for t, h, row in steps:  # the hot loop: two C calls per step
                status = do_step(c, t, h, no_prior)
                if status > WARNING:
                    kind = "discarded" if status == DISCARD else "error"
                    return self._fail(kind, f"fmi2DoStep({t.value:.6g}, {h.value:.6g})", status)
                get(c, rec_vr, n_rec, row)
        return "ok", _last_warning(self.messages), evaluate_records(plan, self.samples)

    def _fail(self, kind, where, status):
        if status >= FATAL:
            self.broken = True  # only fmi2FreeInstance is allowed now
        logged = [m for m in self.messages if m.startswith(("[error]", "[fatal]", "[discard]"))]
        detail = "; ".join(logged or self.messages[-3:]) or "(the FMU logged nothing)"
        return kind, f"{where} returned {STATUS.get(status, status)}: {detail}", None


TRUE = c_int(1)
RAW = ("fmi2Reset", "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
       "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2GetReal", "fmi2DoStep",
       "fmi2SetRealInputDerivatives")


def raw_functions(dll):
    """The FMI functions as bare ctypes function pointers, without argtypes:
    every argument is passed as a ready ctypes object (made once per plan),
    which halves the cost of a call against fmpy's functions, whose
    argtypes convert each argument on every call (about 0.5 us instead of
    1.2 us per call, measured; a run of case 2 at 1 ms makes 400 calls)."""
    from types import SimpleNamespace

    funcs = {}
    for name in RAW:
        f = dll[name]  # a new function object: fmpy's (dll.<name>) keeps its argtypes
        f.restype = c_int
        funcs[name] = f
    return SimpleNamespace(**funcs)


def _array(kind, values):
    if kind == "Real":
        return (c_double * len(values))(*[float(v) for v in values])
    return (c_int * len(values))(*[int(v) for v in values])


def _last_warning(messages) -> str:
    warnings = [m for m in messages if m.startswith("[warning]")]
    return "; ".join(warnings)


def run_batch(plan: RunPlan, first: int, points: np.ndarray) -> dict:
    """Run the design points first, first+1, ... and return their rows as
    columns: run, status, message, then plan.columns."""
    inst = instance_for(plan)
    n = len(points)
    out = {"run": np.arange(first, first + n, dtype=np.int64), "status": [], "message": []}
    cols = {c: [] for c in plan.columns}
    for point in points:
        status, message, values = inst.run(plan, point)
        if inst.broken:  # an fmi2Fatal: free it, a new instance for the next point
            _local.instances.pop(plan.fmu_sha256, None)
            inst.slave.freeInstance()
            inst = instance_for(plan)
        out["status"].append(status)
        out["message"].append(message)
        for c, v in zip(plan.columns, values if values is not None else [None] * len(plan.columns)):
            cols[c].append(v)  # None (null in Parquet, NaN in pandas) for a failed run
    out.update(cols)
    return out


def forget_fmu(sha256: str) -> None:
    """Free this process's instances of an FMU and forget its directory
    (the serial runner, before its temporary directory goes)."""
    cache = getattr(_local, "instances", {})
    inst = cache.pop(sha256, None)
    if inst is not None and not inst.broken:
        inst.slave.freeInstance()
    with _extract_lock:
        _extracted.pop(sha256, None)
