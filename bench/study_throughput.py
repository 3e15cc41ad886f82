#!/usr/bin/env python3
"""Throughput of studies (issue 14): runs per second of the thesis's case 2
at 1 ms communication steps (200 fmi2DoStep, the tibialis anterior force
read after each for its peak, the angle at 0.2 s), serially in this process
and on a LocalCluster of 1 and 2 workers; the per-run time split into the
FMU's own time and the Python/Dask overhead; what 10^6 runs would take.

    .venv/bin/python bench/study_throughput.py [--runs 4000] [--batch 256]

The FMU's own time is measured inside this process: every FMI call of a
run timed with perf_counter_ns (the timer's own cost subtracted), less the
ctypes cost of a call (measured on fmi2GetReal with nvr = 0, which returns
at once); each of 300 design points is run 7 times and its smallest time
kept, so that a call preempted by another process does not count its wait.
The design varies each muscle's F0, L0, lts and pennation by +-10 % (Latin
hypercube), as the built-in sensitivity study does. The Dask figures are
wall clock, the better of two passes, on a machine that may be shared: the
script prints the load average, the share of a core each worker process
got (its CPU time over the wall time) and the workers' CPU time per run,
which is what the throughput would be with a core per worker.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ankle_study import execute, runner  # noqa: E402
from ankle_study.store import read_results  # noqa: E402

MUSCLES = ("soleus", "gasmed", "gaslat", "tibant")
PROPS = ("maxIsometricForce", "optimalFiberLength", "tendonSlackLength", "optimalPennationAngle")


def study_file(tmp: Path, runs: int, batch: int) -> Path:
    params = "\n".join(f'"{m}.{p}" = {{ relative = 0.1 }}' for m in MUSCLES for p in PROPS)
    path = tmp / "bench.toml"
    path.write_text(f"""name = "bench"
[scenario]
case = 2
stop_time = 0.2
step = 1e-3
[parameters]
{params}
[design]
kind = "lhs"
samples = {runs}
seed = 1
[[record]]
name = "angle"
variable = "ankle.angle"
[[record]]
name = "peak_tibant_force"
variable = "tibant.tendonForce"
kind = "max"
[execution]
batch_size = {batch}
""")
    return path


class Timed:
    """The FMU's functions with a clock around each call."""

    def __init__(self, fmi):
        self._dll, self.ns, self.calls = fmi, 0, 0

    def __getattr__(self, name):
        f = getattr(self._dll, name)
        clock = time.perf_counter_ns

        def timed(*args):
            t = clock()
            r = f(*args)
            self.ns += clock() - t
            self.calls += 1
            return r

        setattr(self, name, timed)
        return timed


def clock_cost_ns(n=200_000) -> float:
    clock = time.perf_counter_ns
    acc = 0
    for _ in range(n):
        t = clock()
        acc += clock() - t
    return acc / n


def ctypes_cost_ns(inst, n=200_000) -> float:
    """A call through ctypes that does nothing in the FMU (nvr = 0)."""
    from ctypes import c_double, c_size_t, c_uint

    get, c = inst.fmi.fmi2GetReal, inst.c
    vr, buf, zero = (c_uint * 1)(0), (c_double * 1)(), c_size_t(0)
    t0 = time.perf_counter_ns()
    for _ in range(n):
        get(c, vr, zero, buf)
    return (time.perf_counter_ns() - t0) / n


def serial_figures(prep, n_points=300, repeats=7):
    """Per run, in this process: wall time, time inside the FMI calls, the
    FMU's own time, CPU time. Each run of n_points design points is
    repeated `repeats` times, plain and timed alternately, and each point's
    smallest time is kept: on a shared machine the smallest is the one
    least disturbed by other processes (a preempted call counts its wait)."""
    plan, points = prep.plan, prep.design[:n_points]
    with tempfile.TemporaryDirectory() as tmp:
        runner.register_fmu(plan.fmu_sha256, runner.extract_fmu_bytes(prep.fmu_bytes, plan.fmu_sha256, tmp))
        inst = runner.Instance(plan, runner._extracted[plan.fmu_sha256])
        for p in points[:50]:  # warm up
            inst.run(plan, p)
        ctypes_ns, clock_ns = np.inf, np.inf
        raw, clock = inst.fmi, time.perf_counter_ns
        wall = np.full(len(points), np.inf)
        in_fmi = np.full(len(points), np.inf)
        cpu = np.inf
        for _ in range(repeats):
            for _ in range(10):  # short bursts: the least disturbed one counts
                ctypes_ns = min(ctypes_ns, ctypes_cost_ns(inst, 20_000))
                clock_ns = min(clock_ns, clock_cost_ns(20_000))
            c0 = time.process_time()
            for i, p in enumerate(points):
                t = clock()
                inst.run(plan, p)
                wall[i] = min(wall[i], clock() - t)
            cpu = min(cpu, (time.process_time() - c0) / len(points))
            for i, p in enumerate(points):
                inst.fmi = timer = Timed(raw)
                inst.run(plan, p)
                in_fmi[i] = min(in_fmi[i], timer.ns)
            inst.fmi = raw
        calls = timer.calls
        in_fmi -= calls * clock_ns
        inst.slave.freeInstance()
        runner.forget_fmu(plan.fmu_sha256)
    in_fmi_s = in_fmi.mean() * 1e-9
    return {"wall": wall.mean() * 1e-9, "in_fmi": in_fmi_s, "own": in_fmi_s - calls * ctypes_ns * 1e-9,
            "calls": calls, "ctypes_ns": ctypes_ns, "cpu": cpu}


def dask_runs_per_s(prep, workers, out: Path):
    from distributed import Client

    with execute.local_cluster(workers) as cluster, Client(cluster) as client:
        warm = execute.Prepared(prep.study, prep.plan, prep.design[: 2 * workers * prep.study.batch_size],
                                prep.fmu_bytes, [])
        execute.run_dask(warm, out / f"warm{workers}", client, fresh=True, progress=False)
        best = None
        for _ in range(2):  # the less disturbed of two passes
            cpu0 = client.run(time.process_time)
            t0 = time.perf_counter()
            execute.run_dask(prep, out / f"w{workers}", client, fresh=True, progress=False)
            dt = time.perf_counter() - t0
            cpu1 = client.run(time.process_time)
            if best is None or dt < best[0]:
                best = (dt, [cpu1[w] - cpu0[w] for w in cpu0])
    assert read_results(out / f"w{workers}").num_rows == len(prep.design)
    dt, cpu = best
    # the CPU time each worker process got over the wall time: 1.0 = a core to itself
    return len(prep.design) / dt, [c / dt for c in cpu], sum(cpu) / len(prep.design)


def _shares(shares) -> str:
    return " ".join(f"{x:.2f}" for x in shares)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=4000)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--fmu", type=Path, default=Path(os.environ.get("ANKLE_FMU", ROOT / "target/fmu/ankle.fmu")))
    args = ap.parse_args(argv)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          f"({execute.available_cores()} cores)")
    with tempfile.TemporaryDirectory(prefix="ankle-bench-") as tmp:
        tmp = Path(tmp)
        prep = execute.prepare(study_file(tmp, args.runs, args.batch), args.fmu, probe=False)
        s = serial_figures(prep)
        r1, share1, cpu1 = dask_runs_per_s(prep, 1, tmp)
        r2, share2, cpu2 = dask_runs_per_s(prep, 2, tmp)
    us = 1e6
    dask1 = 1 / r1
    print(f"case 2, 1 ms steps ({len(prep.plan.times) - 1} fmi2DoStep + fmi2GetReal per run, "
          f"{s['calls']:.0f} FMI calls per run), {args.runs} runs, batches of {args.batch}")
    print(f"  FMU's own time per run          {s['own'] * us:8.1f} us")
    print(f"  + ctypes marshalling            {(s['in_fmi'] - s['own']) * us:8.1f} us "
          f"({s['ctypes_ns']:.0f} ns per call)")
    print(f"  serial (this process) per run   {s['wall'] * us:8.1f} us  = {1 / s['wall']:7.0f} runs/s "
          f"(CPU time {s['cpu'] * us:.1f} us)")
    print(f"  Dask, 1 worker, per run         {dask1 * us:8.1f} us  = {r1:7.0f} runs/s")
    print(f"  Dask, 2 workers                 {1 / r2 * us:8.1f} us  = {r2:7.0f} runs/s "
          f"({r2 / r1:.2f}x one worker)")
    print(f"  CPU each worker got (1 = a whole core): 1 worker {_shares(share1)}, 2 workers {_shares(share2)}")
    print(f"  worker CPU time per run: 1 worker {cpu1 * us:.1f} us, 2 workers {cpu2 * us:.1f} us "
          f"(2 workers with a core each: {2 * cpu1 / cpu2:.2f}x one)")
    over = dask1 - s["own"]
    print(f"  Python + Dask overhead per run  {over * us:8.1f} us  = {over / s['own']:.2f}x the FMU's own time "
          f"(wall clock; of which Dask {(dask1 - s['wall']) * us:.1f} us)")
    over_cpu = cpu1 - s["own"]
    print(f"  the same in CPU time            {over_cpu * us:8.1f} us  = {over_cpu / s['own']:.2f}x the FMU's own time "
          f"(worker CPU per run less the FMU's; of which Dask {(cpu1 - s['cpu']) * us:.1f} us)")
    print(f"  10^6 runs: {1e6 / r2 / 60:.1f} min as measured on 2 workers here; "
          f"{1e6 * cpu2 / 2 / 60:.1f} min with a core for each of 2 workers; "
          f"{1e6 * cpu1 / 3600:.2f} core-hours in all ({1e6 * cpu1 / 64 / 60:.1f} min on 64 cores)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    sys.exit(main())
