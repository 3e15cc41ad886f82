#!/usr/bin/env python3
"""Run a study of ankle.fmu (a TOML file: scenario, parameters, design,
records) on Dask and write its rows to a Parquet directory.

    .venv/bin/python scripts/study.py studies/sensitivity-case2.toml
    .venv/bin/python scripts/study.py my.toml --workers 2 --out out/my
    .venv/bin/python scripts/study.py my.toml --scheduler tcp://10.0.0.5:8786
    .venv/bin/python scripts/study.py my.toml --serial          # no Dask, this process

By default an embedded LocalCluster runs one single-threaded worker per
core. An interrupted study (Ctrl-C, a crash, a killed machine) continues
where it stopped when run again with the same --out; --fresh starts over.
Every check of the study file runs before the first run; a run the FMU
refuses or discards is a row with status "refused"/"discarded" and the
FMU's message.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ankle_study import execute  # noqa: E402
from ankle_study.spec import StudyError  # noqa: E402
from ankle_study.store import read_results  # noqa: E402

DEFAULT_FMU = ROOT / "target" / "fmu" / "ankle.fmu"


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("study", type=Path, help="the study file (TOML)")
    p.add_argument("--fmu", type=Path, default=Path(os.environ.get("ANKLE_FMU", DEFAULT_FMU)),
                   help="the FMU (default: $ANKLE_FMU or target/fmu/ankle.fmu)")
    p.add_argument("--out", type=Path, help="result directory (default: out/studies/<study name>)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler (e.g. tcp://host:8786) instead of a LocalCluster")
    where.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    p.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    p.add_argument("--fresh", action="store_true", help="delete the results in --out and start over")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--check", action="store_true", help="check the study and print its size; run nothing")
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        prep = execute.prepare(args.study, args.fmu)
    except StudyError as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 2
    for w in prep.warnings:
        print(f"study: warning: {w}", file=sys.stderr)
    n = len(prep.design)
    print(f"study {prep.study.name}: {n} runs, {len(prep.plan.times) - 1} communication steps each, "
          f"batches of {prep.study.batch_size}")
    if args.check:
        return 0
    out = args.out or ROOT / "out" / "studies" / prep.study.name
    progress = not args.no_progress
    try:
        if args.serial:
            execute.run_serial(prep, out, fresh=args.fresh, progress=progress)
        else:
            run_on_cluster(prep, out, args, progress)
    except StudyError as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"study: interrupted; the batches done are in {out}; run the same command to resume",
              file=sys.stderr)
        return 130
    except Exception as e:  # e.g. distributed's KilledWorker: a batch whose workers kept dying
        print(f"study: error: {type(e).__name__}: {e}\nstudy: the batches done are in {out}; "
              "run the same command to resume", file=sys.stderr)
        return 1
    summarize(out)
    return 0


def run_on_cluster(prep, out, args, progress):
    from distributed import Client

    if args.scheduler:
        with Client(args.scheduler) as client:
            print(f"study: on {args.scheduler} ({len(client.scheduler_info()['workers'])} workers)")
            execute.run_dask(prep, out, client, fresh=args.fresh, progress=progress)
        return
    with execute.local_cluster(args.workers) as cluster, Client(cluster) as client:
        print(f"study: LocalCluster with {len(cluster.workers)} workers")
        execute.run_dask(prep, out, client, fresh=args.fresh, progress=progress)


def summarize(out):
    table = read_results(out)
    status = table["status"].to_pylist()
    counts = {s: status.count(s) for s in sorted(set(status))}
    print(f"wrote {out}: {table.num_rows} rows ({', '.join(f'{v} {k}' for k, v in counts.items())})")


if __name__ == "__main__":
    sys.exit(main())
