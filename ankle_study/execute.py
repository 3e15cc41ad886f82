"""Running a study: checks before anything runs, then the batches, serially
in this process or on a Dask cluster, written to Parquet as they arrive.

On Dask, the FMU travels to the workers by itself: its bytes are in a
WorkerPlugin that every worker (also one that joins or is restarted later)
runs at start, extracting the FMU once into its local directory; this
package is sent with Client.upload_file. Each batch is one task; a task
whose worker dies is run again by the scheduler elsewhere, and its rows
replace nothing but its own batch file.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import runner
from .design import build_design, design_size
from .plan import RunPlan, make_plan
from .spec import Study, StudyError, load_study
from .store import ResultStore, result_schema

#: Client memory per run beyond the design and the recorded values: the
#: run, status and message columns (a message of a few hundred bytes for a
#: failed run) and pyarrow's copy when a batch is written.
ROW_OVERHEAD_BYTES = 256


@dataclass
class Prepared:
    study: Study
    plan: RunPlan
    design: np.ndarray
    fmu_bytes: bytes
    warnings: list[str]


def fmu_digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def prepare(study_path, fmu_path, probe: bool = True) -> Prepared:
    """Read and check the study, build its design and plan, and (probe)
    run the design's centre point and each parameter's ends one at a time
    in this process: a centre the FMU refuses is an error before anything
    runs; an end it refuses is a warning (those points will be recorded as
    refused)."""
    from fmpy import read_model_description

    fmu_path = Path(fmu_path)
    if not fmu_path.is_file():
        raise StudyError(f"no FMU at {fmu_path} (run: cargo run -p fmu-pack --release)")
    data = fmu_path.read_bytes()
    md = read_model_description(str(fmu_path))
    study = load_study(study_path, md)
    check_memory(study)
    plan = make_plan(study, md, fmu_digest(data))
    design = build_design(study)
    warnings = probe_ranges(study, plan, data) if probe else []
    return Prepared(study, plan, design, data, warnings)


def estimate_bytes(study: Study) -> int:
    """Memory the client needs for the study: the design and every row of
    the result (what an analysis of the whole study reads back)."""
    n = design_size(study)
    per_row = 8 * len(study.parameters) + ROW_OVERHEAD_BYTES
    for r in study.records:
        per_row += 8 * (len(r.times) if r.kind in ("at", "series") else 1)
    return n * per_row


def check_memory(study: Study) -> None:
    import psutil

    n, need = design_size(study), estimate_bytes(study)
    limit = study.memory_bytes
    stated = "execution.memory"
    if limit is None:
        limit, stated = psutil.virtual_memory().available, "this machine's available memory"
    if need > limit:
        raise StudyError(
            f"{study.path}: the design has {n:.4g} runs and needs about {_gib(need)} of memory "
            f"for its points and rows, more than {stated} ({_gib(limit)}); use fewer levels or "
            "samples, or split the study")


def _gib(b) -> str:
    return f"{b / 2**30:.3g} GiB"


def probe_ranges(study: Study, plan: RunPlan, data: bytes) -> list[str]:
    centre = np.array([_centre(p) for p in study.parameters], dtype=float)
    with tempfile.TemporaryDirectory(prefix="ankle-study-probe-") as tmp:
        runner.register_fmu(plan.fmu_sha256, runner.extract_fmu_bytes(data, plan.fmu_sha256, tmp))
        inst = runner.Instance(plan, runner._extracted[plan.fmu_sha256])
        try:
            status, message, _ = inst.run(plan, centre)
            if status == "refused":
                raise StudyError(f"{study.path}: the FMU refuses the centre of the design "
                                 f"({_point_text(study, centre)}): {message}")
            warnings = []
            for j, p in enumerate(study.parameters):
                for end in _ends(p):
                    point = centre.copy()
                    point[j] = end
                    status, message, _ = inst.run(plan, point)
                    if status != "ok":
                        warnings.append(f"{p.name} = {end:.6g} (the others at their centre) is "
                                        f"{status}: {message}")
        finally:
            inst.slave.freeInstance()
            runner._extracted.pop(plan.fmu_sha256, None)
    return warnings


def _centre(p) -> float:
    if p.kind == "values":
        return float(p.values[0])
    return p.mean if p.kind == "normal" else 0.5 * (p.low + p.high)


def _ends(p) -> list[float]:
    if p.kind == "values":
        return [float(v) for v in p.values[1:]]
    if p.kind == "normal":
        return [p.mean - 3 * p.sd, p.mean + 3 * p.sd]
    return [p.low, p.high]


def _point_text(study, point) -> str:
    return ", ".join(f"{p.name} = {v:.6g}" for p, v in zip(study.parameters, point))


def open_store(prep: Prepared, out, fresh=False) -> ResultStore:
    study, plan = prep.study, prep.plan
    series = {r.name for r in study.records if r.kind == "series"}
    manifest = {
        "study": study.name, "study_file": str(study.path),
        # the plan and the design points: a directory is continued only by the same runs
        "digest": hashlib.sha256(plan.digest().encode() + np.ascontiguousarray(prep.design).tobytes()).hexdigest(),
        "design": {k: v for k, v in study.design.items()}, "parameters": list(plan.param_names),
        "columns": list(plan.columns), "n_runs": int(len(prep.design)), "batch_size": study.batch_size,
    }
    return ResultStore.open(out, manifest, result_schema(plan.param_names, plan.columns, series), fresh)


def batches(prep: Prepared, done: set[int]):
    """(batch number, first run, points) of every batch not done yet."""
    b = prep.study.batch_size
    n = len(prep.design)
    for k in range((n + b - 1) // b):
        if k not in done:
            yield k, k * b, prep.design[k * b:(k + 1) * b]


def _rows(prep: Prepared, first: int, points, columns: dict) -> dict:
    rows = {"run": columns["run"]}
    for j, name in enumerate(prep.plan.param_names):
        rows[name] = points[:, j]
    rows.update((k, v) for k, v in columns.items() if k != "run")
    return rows


def _progress(total, initial, enabled):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", disable=not enabled, dynamic_ncols=True,
                smoothing=0.1)


def run_serial(prep: Prepared, out, fresh=False, progress=True) -> ResultStore:
    """The study in this process, one instance reused for every run."""
    store = open_store(prep, out, fresh)
    todo = list(batches(prep, store.done_batches()))
    bar = _progress(len(prep.design), len(prep.design) - sum(len(p) for _, _, p in todo), progress)
    with tempfile.TemporaryDirectory(prefix="ankle-study-") as tmp:
        runner.register_fmu(prep.plan.fmu_sha256,
                            runner.extract_fmu_bytes(prep.fmu_bytes, prep.plan.fmu_sha256, tmp))
        try:
            for k, first, points in todo:
                store.write_batch(k, _rows(prep, first, points, runner.run_batch(prep.plan, first, points)))
                bar.update(len(points))
        finally:
            bar.close()
            runner.forget_fmu(prep.plan.fmu_sha256)
    return store


def available_cores() -> int:
    """The cores this process may run on (Linux: its affinity mask)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def local_cluster(n_workers: int | None = None):
    """A LocalCluster sized to the machine: one single-threaded worker
    process per core (the FMU computes, it does not wait: more threads than
    cores would only share them)."""
    import logging

    import dask
    from distributed import LocalCluster

    n = n_workers or available_cores()
    # Without the workers' statistical profiler: it samples every thread's
    # stack every 10 ms, CPU time taken from the runs (the nannies pass this
    # configuration on to the worker processes).
    with dask.config.set(WORKER_CONFIG):
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR)


#: Dask settings for the workers of a study (README: how to give them to
#: `dask worker` on other machines).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


def run_dask(prep: Prepared, out, client, fresh=False, progress=True) -> ResultStore:
    """The study on a Dask cluster (client: a distributed.Client)."""
    from distributed import as_completed

    store = open_store(prep, out, fresh)
    install_on_workers(client, prep)
    todo = list(batches(prep, store.done_batches()))
    bar = _progress(len(prep.design), len(prep.design) - sum(len(p) for _, _, p in todo), progress)
    # Task keys name the plan and the design points (the directory's digest):
    # a key still held from an earlier study on this client is the same runs.
    key = store.manifest["digest"][:16]
    futures = {}
    for k, first, points in todo:
        fut = client.submit(runner.run_batch, prep.plan, first, points, key=f"ankle-study-{key}-{k}",
                            pure=False)
        futures[fut] = (k, first, points)
    try:
        for fut in as_completed(list(futures)):
            k, first, points = futures.pop(fut)
            store.write_batch(k, _rows(prep, first, points, fut.result()))
            bar.update(len(points))
            fut.release()
    finally:
        bar.close()
        for fut in futures:
            fut.cancel()
    return store


def install_on_workers(client, prep: Prepared) -> None:
    """This package (Client.upload_file) and the FMU (a worker plugin) on
    every worker, present and future."""
    import io
    import zipfile

    pkg = Path(__file__).resolve().parent
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for f in sorted(pkg.glob("*.py")):
            z.write(f, f"ankle_study/{f.name}")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ankle_study.zip"
        path.write_bytes(buf.getvalue())
        client.upload_file(str(path), load=True)
    from .plugin import FMUPlugin

    client.register_plugin(FMUPlugin(prep.fmu_bytes, prep.plan.fmu_sha256))
