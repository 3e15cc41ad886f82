"""Reading a study file (TOML) and checking it against the FMU's
modelDescription.xml before anything runs.

Every check raises StudyError with a message that names the study file's
key and, for variables, the variable, its causality and variability.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

DESIGN_KINDS = ("grid", "lhs", "montecarlo", "saltelli")
RECORD_KINDS = ("final", "max", "min", "at", "rms", "series")
SCENARIO_KEYS = {"case", "input", "inputs", "start_values", "stop_time", "step", "max_step", "tolerance",
                 "control_mode", "muscle_model"}
#: The longest communication step by default. The FMU's integrator gives up
#: after 100,000 internal steps in one fmi2DoStep (fmi2Discard, "too many
#: steps in one call"); where a guard of the model makes it crawl, one long
#: step of 0.2 s exceeds that while 10 ms steps do not (docs/sensitivity.md).
DEFAULT_MAX_STEP = 0.01
ENUM_PARAMETERS = {"controlMode": "control_mode", "muscleModel": "muscle_model"}


class StudyError(ValueError):
    """A study that cannot run as written (raised before any run)."""


@dataclass(frozen=True)
class Parameter:
    """One varied parameter: a uniform range, a normal distribution, or a
    list of values (grid designs only)."""

    name: str
    kind: str  # "uniform" | "normal" | "values"
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    sd: float = math.nan
    values: tuple = ()


@dataclass(frozen=True)
class Record:
    """One recorded quantity: a column (or, for "at", one column per time)."""

    name: str
    variable: str
    kind: str
    times: tuple = ()  # "at" and "series"
    reference: tuple = ()  # "rms": (times, values)


@dataclass
class Study:
    name: str
    path: Path
    case: int | None
    input_file: Path | None
    inputs: dict  # constant input values (variable -> value)
    start_values: dict  # fixed start values of the scenario
    stop_time: float
    step: float
    max_step: float
    tolerance: float
    parameters: list[Parameter]
    design: dict
    records: list[Record]
    batch_size: int
    memory_bytes: int | None
    raw: dict = field(repr=False, default_factory=dict)


def load_study(path, model_description) -> Study:
    """Read and check a study file. model_description: fmpy's
    read_model_description of the FMU the study will run."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise StudyError(f"{path}: no such study file") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: not valid TOML: {e}") from None
    return parse_study(raw, model_description, path)


def parse_study(raw: dict, model_description, path=Path("<study>")) -> Study:
    unknown = set(raw) - {"name", "scenario", "parameters", "design", "record", "execution"}
    if unknown:
        raise StudyError(f"{path}: unknown section(s) {sorted(unknown)}")
    variables = {v.name: v for v in model_description.modelVariables}
    scen = _table(raw, "scenario", path)
    _known_keys(scen, SCENARIO_KEYS, "scenario", path)
    _known_keys(raw.get("execution", {}), {"batch_size", "memory"}, "execution", path)
    case, input_file, start_values = _scenario_source(scen, path)
    start_values.update(_enum_start_values(scen, variables, path))
    for name, value in dict(scen.get("start_values", {})).items():
        _check_settable(name, variables, path, "scenario.start_values")
        start_values[name] = value
    inputs = {}
    for name, value in dict(scen.get("inputs", {})).items():
        var = _variable(name, variables, path, "scenario.inputs")
        if var.causality != "input":
            raise StudyError(f"{path}: scenario.inputs: {name} is not an input "
                             f"(causality {var.causality})")
        inputs[name] = float(value)
    stop_time = _positive(scen.get("stop_time", 0.2), "scenario.stop_time", path)
    step = _positive(scen.get("step", 1e-3), "scenario.step", path)
    max_step = _positive(scen.get("max_step", max(DEFAULT_MAX_STEP, step)), "scenario.max_step", path)
    if max_step < step:
        raise StudyError(f"{path}: scenario.max_step ({max_step}) is shorter than scenario.step ({step})")
    tolerance = _positive(scen.get("tolerance", 1e-6), "scenario.tolerance", path)
    params = [_parameter(n, d, variables, path) for n, d in _table(raw, "parameters", path).items()]
    if not params:
        raise StudyError(f"{path}: [parameters] is empty: nothing to vary")
    design = _design(_table(raw, "design", path), params, path)
    records = [_record(r, variables, stop_time, path) for r in raw.get("record", [])]
    if not records:
        raise StudyError(f"{path}: no [[record]]: nothing to record")
    names = [c for r in records for c in record_columns(r)]
    dup = {n for n in names if names.count(n) > 1} | (set(names) & {p.name for p in params})
    if dup:
        raise StudyError(f"{path}: record column name(s) used twice: {sorted(dup)}")
    exe = dict(raw.get("execution", {}))
    batch_size = int(exe.get("batch_size", 64))
    if batch_size < 1:
        raise StudyError(f"{path}: execution.batch_size must be at least 1")
    memory = parse_bytes(exe["memory"], path) if "memory" in exe else None
    return Study(
        name=str(raw.get("name", path.stem)), path=path, case=case, input_file=input_file,
        inputs=inputs, start_values=start_values, stop_time=stop_time, step=step, max_step=max_step,
        tolerance=tolerance, parameters=params, design=design, records=records,
        batch_size=batch_size, memory_bytes=memory, raw=raw,
    )


def record_columns(record: Record) -> list[str]:
    """The result columns a record makes."""
    if record.kind == "at":
        return [f"{record.name}@{t:g}" for t in record.times]
    return [record.name]


def _known_keys(table: dict, known: set, where: str, path) -> None:
    unknown = set(table) - known
    if unknown:
        raise StudyError(f"{path}: {where}: unknown key(s) {sorted(unknown)}; known: {sorted(known)}")


def _table(raw, key, path) -> dict:
    value = raw.get(key)
    if not isinstance(value, dict):
        raise StudyError(f"{path}: missing [{key}] table")
    return value


def _variable(name, variables, path, where):
    if name not in variables:
        import difflib

        close = difflib.get_close_matches(name, list(variables), n=3)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise StudyError(f"{path}: {where}: unknown variable {name!r}: "
                         f"the FMU has no such variable{hint}")
    return variables[name]


def _check_settable(name, variables, path, where):
    var = _variable(name, variables, path, where)
    if var.causality != "parameter" or var.variability not in ("fixed", "tunable"):
        raise StudyError(
            f"{path}: {where}: {name} is not a tunable parameter (causality "
            f"{var.causality}, variability {var.variability}); a study can set "
            "only variables with causality=\"parameter\" (inputs come from the scenario)")
    return var


def _scenario_source(scen, path):
    case, input_file = scen.get("case"), scen.get("input")
    if case is not None and input_file is not None:
        raise StudyError(f"{path}: scenario: give either case or input, not both")
    if case is not None:
        cases = thesis_cases()
        if case not in cases:
            raise StudyError(f"{path}: scenario.case must be one of {sorted(cases)}, not {case!r}")
        return case, Path(cases[case]["input"]), dict(cases[case]["start_values"])
    if input_file is not None:
        p = Path(input_file)
        p = p if p.is_absolute() else (path.parent / p)
        if not p.is_file():
            raise StudyError(f"{path}: scenario.input: no such file {p}")
        return None, p, {}
    return None, None, {}


def thesis_cases() -> dict:
    """The thesis's scenarios (input file, start values) as
    scripts/run_case.py defines them. Loaded when a study names a case, on
    the client only (the workers get the finished plan)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("run_case", ROOT / "scripts" / "run_case.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.CASES


def _enum_start_values(scen, variables, path) -> dict:
    """control_mode / muscle_model given by item name or number."""
    values = {}
    for var_name, key in ENUM_PARAMETERS.items():
        if key not in scen:
            continue
        value = scen[key]
        var = variables[var_name]
        items = {item.name: int(item.value) for item in var.declaredType.items}
        if isinstance(value, str):
            if value not in items:
                raise StudyError(f"{path}: scenario.{key} must be one of {list(items)}, not {value!r}")
            value = items[value]
        elif value not in items.values():
            raise StudyError(f"{path}: scenario.{key} must be one of {items}, not {value!r}")
        values[var_name] = int(value)
    return values


def _positive(value, key, path) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise StudyError(f"{path}: {key} must be a number, not {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise StudyError(f"{path}: {key} must be finite and positive, not {value!r}")
    return v


def _parameter(name, spec, variables, path) -> Parameter:
    var = _check_settable(name, variables, path, "parameters")
    where = f"{path}: parameters.{name}"
    if not isinstance(spec, dict):
        raise StudyError(f"{where}: give a table, e.g. {{ relative = 0.1 }}")
    _known_keys(spec, {"values", "distribution", "mean", "sd", "relative", "range"}, f"parameters.{name}", path)
    if "values" in spec:
        values = tuple(spec["values"])
        if not values:
            raise StudyError(f"{where}: values is empty")
        for v in values:
            _check_bounds(var, v, where)
        return Parameter(name, "values", values=values)
    if var.type != "Real":
        raise StudyError(f"{where}: {name} is {var.type}; give it as values = [...]")
    if spec.get("distribution", "uniform") == "normal":
        mean, sd = float(spec["mean"]), float(spec["sd"])
        if not (sd > 0 and math.isfinite(mean)):
            raise StudyError(f"{where}: a normal distribution needs a finite mean and sd > 0")
        return Parameter(name, "normal", mean=mean, sd=sd)
    if "relative" in spec:
        start = float(var.start)
        rel = float(spec["relative"])
        if not 0 < rel < 1:
            raise StudyError(f"{where}: relative must be in (0, 1), not {rel}")
        low, high = sorted((start * (1 - rel), start * (1 + rel)))
    elif "range" in spec:
        low, high = (float(x) for x in spec["range"])
    else:
        raise StudyError(f"{where}: give range = [low, high], relative = r, "
                         "distribution = \"normal\" with mean and sd, or values = [...]")
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise StudyError(f"{where}: range must be finite with low < high, not [{low}, {high}]")
    for v in (low, high):
        _check_bounds(var, v, where)
    return Parameter(name, "uniform", low=low, high=high)


def _check_bounds(var, value, where):
    """The bounds the FMU declares (min/max in modelDescription.xml)."""
    if var.type == "Boolean":
        if not isinstance(value, bool):
            raise StudyError(f"{where}: {var.name} is Boolean: {value!r} is not true/false")
        return
    if var.type == "Enumeration":
        items = {item.name: int(item.value) for item in var.declaredType.items}
        if value not in items.values() or isinstance(value, bool):
            raise StudyError(f"{where}: {value!r} is not an item of {var.name} {items}")
        return
    lo = float(var.min) if var.min is not None else -math.inf
    hi = float(var.max) if var.max is not None else math.inf
    if not lo <= float(value) <= hi:
        raise StudyError(f"{where}: {value} is outside what the FMU accepts for "
                         f"{var.name}: [{var.min}, {var.max}] (modelDescription.xml)")


def _design(spec, params, path) -> dict:
    kind = spec.get("kind")
    _known_keys(spec, {"kind", "levels", "samples", "seed"}, "design", path)
    if kind not in DESIGN_KINDS:
        raise StudyError(f"{path}: design.kind must be one of {DESIGN_KINDS}, not {kind!r}")
    design = dict(spec)
    discrete = [p.name for p in params if p.kind == "values"]
    if kind == "grid":
        design["levels"] = int(spec.get("levels", 3))
        if design["levels"] < 2 and any(p.kind == "uniform" for p in params):
            raise StudyError(f"{path}: design.levels must be at least 2")
        if any(p.kind == "normal" for p in params):
            raise StudyError(f"{path}: a grid needs ranges or values, not distributions")
        return design
    if discrete:
        raise StudyError(f"{path}: values = [...] only in a grid design: {discrete}")
    samples = int(spec.get("samples", 0))
    if samples < 1:
        raise StudyError(f"{path}: design.samples must be a positive integer")
    if kind == "saltelli" and samples & (samples - 1):
        raise StudyError(f"{path}: design.samples must be a power of 2 for saltelli, not {samples}")
    design["samples"] = samples
    design["seed"] = int(spec.get("seed", 0))
    return design


def _record(spec, variables, stop_time, path) -> Record:
    name, variable, kind = spec.get("name"), spec.get("variable"), spec.get("kind", "final")
    _known_keys(spec, {"name", "variable", "kind", "times", "at", "reference", "column"}, f"record {name!r}", path)
    if not name or not variable:
        raise StudyError(f"{path}: every [[record]] needs name and variable")
    where = f"{path}: record {name!r}"
    var = _variable(variable, variables, where, "variable")
    if var.type != "Real":
        raise StudyError(f"{where}: {variable} is {var.type}; only Real variables are recorded")
    if kind not in RECORD_KINDS:
        raise StudyError(f"{where}: kind must be one of {RECORD_KINDS}, not {kind!r}")
    times, reference = (), ()
    if kind in ("at", "series"):
        raw = spec.get("times", spec.get("at"))
        if raw is None:
            raise StudyError(f"{where}: kind {kind!r} needs times = [...]")
        times = tuple(float(t) for t in (raw if isinstance(raw, list) else [raw]))
        bad = [t for t in times if not 0 <= t <= stop_time]
        if bad:
            raise StudyError(f"{where}: times {bad} outside [0, stop_time = {stop_time}]")
    if kind == "rms":
        reference = _reference(spec, variable, stop_time, where, path)
    return Record(name, variable, kind, times, reference)


def _reference(spec, variable, stop_time, where, path):
    """A reference trajectory: CSV with a time column and the variable's."""
    import numpy as np

    ref = spec.get("reference")
    if not ref:
        raise StudyError(f"{where}: kind 'rms' needs reference = \"file.csv\"")
    p = Path(ref) if Path(ref).is_absolute() else path.parent / ref
    try:
        data = np.genfromtxt(p, delimiter=",", names=True, deletechars="")
    except OSError:
        raise StudyError(f"{where}: no reference file {p}") from None
    column = spec.get("column", variable)
    if "time" not in data.dtype.names or column not in data.dtype.names:
        raise StudyError(f"{where}: {p} needs columns time and {column}")
    t, v = np.asarray(data["time"], float), np.asarray(data[column], float)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise StudyError(f"{where}: {p} has values that are not numbers")
    if t.min() < 0 or t.max() > stop_time:
        raise StudyError(f"{where}: reference times outside [0, {stop_time}]")
    return (tuple(float(x) for x in t), tuple(float(x) for x in v))


def parse_bytes(text, path) -> int:
    units = {"": 1, "b": 1, "kb": 1e3, "mb": 1e6, "gb": 1e9, "kib": 2**10, "mib": 2**20, "gib": 2**30}
    s = str(text).strip().lower().replace(" ", "")
    num = s.rstrip("abcdefghijklmnopqrstuvwxyz")
    unit = s[len(num):]
    if unit not in units or not num:
        raise StudyError(f"{path}: execution.memory: cannot read {text!r} (e.g. \"2 GiB\")")
    return int(float(num) * units[unit])
