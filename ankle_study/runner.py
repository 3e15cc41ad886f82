"""The worker side: runs design points on one FMU instance, reused.

Each worker thread keeps one instance of fmpy's low-level FMU2Slave per FMU
(the FMU extracted once per worker process) and, between runs, calls
fmi2Reset, which FMI 2.0 defines as returning the instance to the state
right after fmi2Instantiate. Within a run the FMI functions are called
directly (the ctypes functions fmpy loaded, slave.dll.fmi2...), with the
value-reference arrays and the sample buffer allocated once per plan:
fmpy's convenience wrappers build new ctypes arrays and check the status
with an exception on every call, which costs more than a 1 ms step of the
FMU itself.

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
import time
from ctypes import POINTER, c_double, c_int, c_uint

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
        self.c = self.slave.component
        self.dll = self.slave.dll
        self._buffers_for = None

    def _prepare(self, plan: RunPlan):
        """Buffers for this plan (kept while consecutive batches share it)."""
        key = plan.plan_id
        if self._buffers_for == key:
            return
        n_pts, n_rec = len(plan.times), len(plan.record_vrs)
        self.samples = np.zeros((n_pts, n_rec))
        base, stride = self.samples.ctypes.data, self.samples.strides[0]
        self.rows = [ctypes.cast(base + k * stride, POINTER(c_double)) for k in range(n_pts)]
        self.rec_vr = (c_uint * n_rec)(*plan.record_vrs)
        self.n_rec = n_rec
        self.in_vr = (c_uint * len(plan.input_vrs))(*plan.input_vrs)
        self.in_rows = [(c_double * len(plan.input_vrs))(*plan.input_values[k]) for k in range(n_pts)]
        self.in_order = (c_int * len(plan.input_vrs))(*([1] * len(plan.input_vrs)))
        self.in_slopes = (None if plan.input_slopes is None else
                          [(c_double * len(plan.input_vrs))(*plan.input_slopes[k]) for k in range(n_pts)])
        self.set_at = set(int(k) for k in plan.input_set_at)
        self.steps = [(float(plan.times[k]), float(plan.times[k + 1] - plan.times[k]))
                      for k in range(n_pts - 1)]
        self.fixed = [(kind, (c_uint * len(v))(*v), _array(kind, x)) for kind, (v, x) in plan.fixed.items() if v]
        groups = {}
        for j, (kind, vr) in enumerate(zip(plan.param_types, plan.param_vrs)):
            groups.setdefault("Integer" if kind == "Enumeration" else kind, []).append((j, vr))
        self.param_groups = [(kind, [j for j, _ in g], (c_uint * len(g))(*[vr for _, vr in g]))
                             for kind, g in groups.items()]
        self._buffers_for = key

    def _set(self, kind, vr, values) -> int:
        fn = {"Real": self.dll.fmi2SetReal, "Integer": self.dll.fmi2SetInteger,
              "Boolean": self.dll.fmi2SetBoolean}[kind]
        return fn(self.c, vr, len(vr), values)

    def run(self, plan: RunPlan, point, timing: dict | None = None):
        """One design point -> (status, message, quantities or None)."""
        self._prepare(plan)
        dll, c = self.dll, self.c
        t0 = time.perf_counter_ns() if timing is not None else 0
        if not self.fresh and dll.fmi2Reset(c) > WARNING:
            return self._fail("error", "fmi2Reset", ERROR)
        self.fresh = False
        self.messages.clear()
        dll.fmi2SetupExperiment(c, 1, plan.tolerance, 0.0, 1, plan.stop_time)
        for kind, vr, values in self.fixed:
            if self._set(kind, vr, values) > WARNING:
                return self._fail("refused", "setting the scenario's start values", ERROR)
        for kind, cols, vr in self.param_groups:
            if self._set(kind, vr, _array(kind, [point[j] for j in cols])) > WARNING:
                return self._fail("refused", "setting the design point's values", ERROR)
        dll.fmi2EnterInitializationMode(c)
        n_in = len(self.in_vr)
        if n_in:
            dll.fmi2SetReal(c, self.in_vr, n_in, self.in_rows[0])
        status = dll.fmi2ExitInitializationMode(c)
        if status > WARNING:
            return self._fail("refused", "fmi2ExitInitializationMode", status)
        get, do_step, rec_vr, n_rec, rows = dll.fmi2GetReal, dll.fmi2DoStep, self.rec_vr, self.n_rec, self.rows
        get(c, rec_vr, n_rec, rows[0])
        set_at, in_rows, slopes = self.set_at, self.in_rows, self.in_slopes
        t1 = time.perf_counter_ns() if timing is not None else 0
        for k, (t, h) in enumerate(self.steps):
            if k in set_at and k > 0:
                dll.fmi2SetReal(c, self.in_vr, n_in, in_rows[k])
            if slopes is not None and k in set_at:
                dll.fmi2SetRealInputDerivatives(c, self.in_vr, n_in, self.in_order, slopes[k])
            status = do_step(c, t, h, 1)
            if status > WARNING:
                kind = "discarded" if status == DISCARD else "error"
                return self._fail(kind, f"fmi2DoStep({t:.6g}, {h:.6g})", status)
            get(c, rec_vr, n_rec, rows[k + 1])
        if timing is not None:
            t2 = time.perf_counter_ns()
            timing["init_ns"] = timing.get("init_ns", 0) + (t1 - t0)
            timing["steps_ns"] = timing.get("steps_ns", 0) + (t2 - t1)
        return "ok", _last_warning(self.messages), evaluate_records(plan, self.samples)

    def _fail(self, kind, where, status):
        if status >= FATAL:
            self.broken = True  # only fmi2FreeInstance is allowed now
        logged = [m for m in self.messages if m.startswith(("[error]", "[fatal]", "[discard]"))]
        detail = "; ".join(logged or self.messages[-3:]) or "(the FMU logged nothing)"
        return kind, f"{where} returned {STATUS.get(status, status)}: {detail}", None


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
        if inst.broken:  # an fmi2Fatal: a new instance for the next point
            _local.instances.pop(plan.fmu_sha256, None)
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
