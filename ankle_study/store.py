"""The result of a study: a directory of Parquet files, one per batch.

    <out>/_study.json         what the directory holds (study, digest of its
                              plan and design, number of runs, batch size)
    <out>/part-000017.parquet the rows of batch 17 (runs 17*B .. 18*B-1)

Names that start with "_" or "." are skipped by pyarrow's dataset reader,
so `pandas.read_parquet(out)` reads the rows and nothing else (also while
a batch is being written: its temporary file starts with ".").

A batch's file is written to a temporary name and renamed when complete,
so the directory never holds a partial batch: after an interruption the
batches present are exactly the batches done, and a resumed study runs the
others. A batch computed twice (a task retried after its worker died)
replaces its own file with identical rows, so no row is ever duplicated.
`read_results` gives the whole table sorted by run.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from .spec import StudyError

PART = re.compile(r"^part-(\d{6,})\.parquet$")


class ResultStore:
    def __init__(self, directory, manifest: dict, schema: pa.Schema):
        self.dir = Path(directory)
        self.manifest = manifest
        self.schema = schema

    @classmethod
    def open(cls, directory, manifest: dict, schema: pa.Schema, fresh: bool = False) -> "ResultStore":
        """Open (or create) the result directory for a study. An existing
        directory is continued only if it holds the same study."""
        d = Path(directory)
        path = d / "_study.json"
        if fresh and d.exists():
            for p in [*d.glob("part-*.parquet"), *d.glob(".part-*.tmp")]:
                p.unlink()
            path.unlink(missing_ok=True)
        if path.exists():
            old = json.loads(path.read_text())
            if old.get("digest") != manifest["digest"] or old.get("batch_size") != manifest["batch_size"] \
                    or old.get("n_runs") != manifest["n_runs"]:
                raise StudyError(
                    f"{d} holds the results of a different study (or of this study with another "
                    "FMU, design or batch size); use --fresh to start over or --out for another directory")
        else:
            if d.is_dir() and any(PART.match(p.name) for p in d.iterdir()):
                raise StudyError(f"{d} holds result files but no _study.json saying of which study; "
                                 "use --fresh to start over or --out for another directory")
            d.mkdir(parents=True, exist_ok=True)
            tmp = d / "._study.json.tmp"
            tmp.write_text(json.dumps(manifest, indent=2))
            os.replace(tmp, path)
        return cls(d, manifest, schema)

    def done_batches(self) -> set[int]:
        return {int(m.group(1)) for p in self.dir.iterdir() if (m := PART.match(p.name))}

    def write_batch(self, batch: int, columns: dict) -> None:
        table = pa.Table.from_pydict(columns, schema=self.schema)
        final = self.dir / f"part-{batch:06d}.parquet"
        tmp = self.dir / f".part-{batch:06d}.parquet.{os.getpid()}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, final)


def result_schema(param_names, columns, series_columns) -> pa.Schema:
    fields = [pa.field("run", pa.int64())]
    fields += [pa.field(p, pa.float64()) for p in param_names]
    fields += [pa.field("status", pa.string()), pa.field("message", pa.string())]
    fields += [pa.field(c, pa.list_(pa.float64()) if c in series_columns else pa.float64())
               for c in columns]
    return pa.schema(fields)


def read_results(directory) -> pa.Table:
    """Every row written so far, sorted by run."""
    d = Path(directory)
    parts = sorted(p for p in d.iterdir() if PART.match(p.name))
    if not parts:
        raise StudyError(f"{d}: no results yet")
    table = pa.concat_tables([pq.read_table(p) for p in parts])
    return table.take(np.argsort(table["run"].to_numpy(), kind="stable"))
