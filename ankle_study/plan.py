"""What every run of a study does, as plain data (numpy arrays and tuples)
that travels to the workers with each batch: value references, the
scenario's start values, the communication points, the input schedule and
how each recorded quantity is read from the samples.

Communication points are placed only where something is recorded or an
input changes: 0, the stop time, every breakpoint of the input table, every
time a record asks for, and the regular grid of `step` only when a record
needs the whole trajectory (max, min); then no step is longer than
`max_step` (default 10 ms, see spec.DEFAULT_MAX_STEP). Between breakpoints an input is a
line, given to the FMU as its value and first derivative
(fmi2SetRealInputDerivatives), so a sparse grid loses nothing of the input.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from .spec import Study, StudyError, record_columns

TIME_EPS = 1e-12


@dataclass
class RunPlan:
    guid: str
    model_identifier: str
    fmu_sha256: str
    tolerance: float
    stop_time: float
    fixed: dict  # type -> (vrs, values) of the scenario's start values
    param_types: tuple  # per design column: "Real" | "Integer" | "Boolean"
    param_vrs: tuple
    times: np.ndarray  # communication points, times[0] = 0, times[-1] = stop
    input_vrs: np.ndarray
    input_values: np.ndarray  # (len(times), n_inputs): value from times[k] on
    input_slopes: np.ndarray | None  # same shape, or None when all are steps
    input_set_at: np.ndarray  # indices k at which the inputs are set again
    record_vrs: np.ndarray  # the Real variables sampled at every point
    records: tuple  # (kind, column in samples, point indices, reference)
    columns: tuple  # the result columns the records make, in order
    param_names: tuple
    plan_id: str = ""  # digest(), set by make_plan: the workers' buffer key

    def digest(self) -> str:
        """A hash of everything that determines a run's result (the
        resume check: a directory is only continued by the same study)."""
        h = hashlib.sha256()
        for key in ("guid", "fmu_sha256", "tolerance", "stop_time", "param_types", "param_vrs",
                    "columns", "param_names"):
            h.update(json.dumps(getattr(self, key)).encode())
        h.update(json.dumps({k: (list(map(int, v[0])), list(map(float, v[1])))
                             for k, v in self.fixed.items()}).encode())
        for arr in (self.times, self.input_vrs, self.input_values, self.record_vrs):
            h.update(np.ascontiguousarray(arr).tobytes())
        if self.input_slopes is not None:
            h.update(self.input_slopes.tobytes())
        h.update(repr(self.records).encode())
        return h.hexdigest()


def make_plan(study: Study, model_description, fmu_sha256: str) -> RunPlan:
    variables = {v.name: v for v in model_description.modelVariables}
    times_in, table = _input_table(study, variables)
    times = _communication_points(study, times_in)
    input_names = list(table)
    values, slopes = _input_schedule(times, times_in, table)
    changed = np.ones(len(times), dtype=bool)
    changed[1:] = np.any(values[1:] != values[:-1], axis=1)
    if slopes is not None:
        changed[1:] |= np.any(slopes[1:] != slopes[:-1], axis=1)
    record_names = sorted({r.variable for r in study.records}, key=lambda n: variables[n].valueReference)
    records = tuple(_record_reader(r, record_names.index(r.variable), times) for r in study.records)
    plan = RunPlan(
        guid=model_description.guid,
        model_identifier=model_description.coSimulation.modelIdentifier,
        fmu_sha256=fmu_sha256,
        tolerance=study.tolerance,
        stop_time=study.stop_time,
        fixed=_by_type(study.start_values, variables),
        param_types=tuple(variables[p.name].type for p in study.parameters),
        param_vrs=tuple(int(variables[p.name].valueReference) for p in study.parameters),
        times=times,
        input_vrs=np.array([variables[n].valueReference for n in input_names], dtype=np.uint32),
        input_values=values,
        input_slopes=slopes,
        input_set_at=np.flatnonzero(changed[:-1]),
        record_vrs=np.array([variables[n].valueReference for n in record_names], dtype=np.uint32),
        records=records,
        columns=tuple(c for r in study.records for c in record_columns(r)),
        param_names=tuple(p.name for p in study.parameters),
    )
    plan.plan_id = plan.digest()
    return plan


def _by_type(values: dict, variables) -> dict:
    """Start values grouped by FMI type: {"Real": (vrs, values), ...};
    Enumerations are set as Integer."""
    out = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
    for name, value in values.items():
        var = variables[name]
        kind = "Integer" if var.type == "Enumeration" else var.type
        if kind not in out:
            raise StudyError(f"start value of {name}: type {var.type} is not supported")
        out[kind][0].append(int(var.valueReference))
        out[kind][1].append(float(value) if kind == "Real" else int(value))
    return out


def _input_table(study: Study, variables):
    """(times, {input name: values}) of the scenario: the input file's
    columns, then the constant inputs (which override a file's column)."""
    table, times = {}, np.array([0.0])
    if study.input_file is not None:
        from fmpy.util import read_csv

        data = read_csv(str(study.input_file))
        times = np.asarray(data["time"], dtype=float)
        if np.any(np.diff(times) < 0):
            raise StudyError(f"{study.input_file}: times must not decrease")
        for name in data.dtype.names[1:]:
            var = variables.get(name)
            if var is None or var.causality != "input":
                raise StudyError(f"{study.input_file}: column {name!r} is not an input of the FMU")
            table[name] = np.asarray(data[name], dtype=float)
    for name, value in study.inputs.items():
        table[name] = np.full(len(times), value)
    return times, table


def _communication_points(study: Study, input_times) -> np.ndarray:
    stop = study.stop_time
    points = [np.array([0.0, stop]), input_times[(input_times > 0) & (input_times < stop)]]
    for r in study.records:
        points.append(np.asarray(r.times, dtype=float))
        if r.kind == "rms":
            points.append(np.asarray(r.reference[0], dtype=float))
        if r.kind in ("max", "min"):
            n = int(np.floor(stop / study.step + 1e-9))
            points.append(np.arange(n + 1) * study.step)
    t = np.sort(np.concatenate(points))
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = np.diff(t) > TIME_EPS * max(stop, 1.0)
    t = t[keep]
    t[-1] = stop  # a grid point within TIME_EPS of the stop time is the stop time
    return _limit_steps(t, study.max_step)


def _limit_steps(t: np.ndarray, max_step: float) -> np.ndarray:
    """Split every interval longer than max_step into equal steps."""
    out = [t[:1]]
    for a, b in zip(t[:-1], t[1:]):
        n = int(np.ceil((b - a) / max_step - 1e-9))
        out.append(a + (b - a) * np.arange(1, n + 1) / n if n > 1 else np.array([b]))
    return np.concatenate(out)


def _input_schedule(times, input_times, table):
    """Each input's value from each communication point on, and its slope
    over the step (None when every input is piecewise constant there)."""
    n = len(times)
    if not table:
        return np.zeros((n, 0)), None
    values = np.empty((n, len(table)))
    slopes = np.zeros((n, len(table)))
    for j, column in enumerate(table.values()):
        for k, t in enumerate(times):
            # the row the signal continues from: the last with time <= t
            i = int(np.searchsorted(input_times, t + TIME_EPS, side="right")) - 1
            if i < 0:
                values[k, j] = column[0]
            elif i + 1 < len(input_times) and input_times[i + 1] > input_times[i]:
                slope = (column[i + 1] - column[i]) / (input_times[i + 1] - input_times[i])
                values[k, j] = column[i] + slope * (t - input_times[i])
                slopes[k, j] = slope
            else:
                values[k, j] = column[i]
    return values, (slopes if np.any(slopes != 0) else None)


def _record_reader(record, column: int, times):
    def index(t):
        k = int(np.argmin(np.abs(times - t)))
        if abs(times[k] - t) > 1e-9:
            raise StudyError(f"record {record.name!r}: time {t} is not a communication point")
        return k

    if record.kind == "final":
        return ("final", column, (len(times) - 1,), ())
    if record.kind in ("max", "min"):
        return (record.kind, column, (), ())
    if record.kind in ("at", "series"):
        return (record.kind, column, tuple(index(t) for t in record.times), ())
    ref_t, ref_v = record.reference
    return ("rms", column, tuple(index(t) for t in ref_t), tuple(ref_v))


def evaluate_records(plan: RunPlan, samples: np.ndarray) -> list:
    """The recorded quantities of one run from its samples
    (len(times) x len(record_vrs)), in plan.columns order."""
    out = []
    for kind, col, idx, ref in plan.records:
        x = samples[:, col]
        if kind == "final" or kind == "at":
            out.extend(float(x[k]) for k in idx)
        elif kind == "max":
            out.append(float(x.max()))
        elif kind == "min":
            out.append(float(x.min()))
        elif kind == "series":
            out.append([float(x[k]) for k in idx])
        else:
            out.append(float(np.sqrt(np.mean((x[list(idx)] - np.asarray(ref)) ** 2))))
    return out
