#!/usr/bin/env python3
"""The built-in study (docs/sensitivity.md): Sobol sensitivity of case 2 and
of a plantarflexion to each muscle's F0, L0, lts and pennation angle.

    .venv/bin/python scripts/sensitivity.py            # run (or resume) both studies, analyse, plot
    .venv/bin/python scripts/sensitivity.py --analyse-only

Runs studies/sensitivity-case2.toml and studies/sensitivity-plantarflexion.toml
on a LocalCluster (results in out/studies/<name>, resumed if present), then
prints the first-order and total indices with their 95 % confidence
intervals and their convergence with the sample size, and writes
docs/img/sensitivity-indices.png, sensitivity-convergence.png and
sensitivity-scatter.png.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ankle_study import execute  # noqa: E402
from ankle_study.design import salib_problem  # noqa: E402
from ankle_study.sobol import convergence, sobol_indices  # noqa: E402
from ankle_study.store import read_results  # noqa: E402

STUDIES = {
    "sensitivity-case2": {
        "title": "case 2 (dorsiflexion)",
        "outputs": {"angle": ("ankle angle at 0.2 s", "deg", np.degrees),
                    "peak_tibant_force": ("peak tibialis anterior tendon force", "N", None)},
    },
    "sensitivity-plantarflexion": {
        "title": "plantarflexion",
        "outputs": {"angle": ("ankle angle at 0.2 s", "deg", np.degrees),
                    "peak_soleus_force": ("peak soleus tendon force", "N", None)},
    },
}
SIZES = (32, 64, 128, 256, 512, 1024, 2048, 4096)


def short(name: str) -> str:
    muscle, prop = name.split(".")
    return f"{muscle} " + {"maxIsometricForce": "F0", "optimalFiberLength": "L0",
                           "tendonSlackLength": "lts", "optimalPennationAngle": "α0"}[prop]


def run_studies(fmu, workers, fresh=False):
    from distributed import Client

    with execute.local_cluster(workers) as cluster, Client(cluster) as client:
        for name in STUDIES:
            prep = execute.prepare(ROOT / "studies" / f"{name}.toml", fmu)
            print(f"{name}: {len(prep.design)} runs on {len(cluster.workers)} workers")
            execute.run_dask(prep, ROOT / "out" / "studies" / name, client, fresh=fresh)


def analyse(fmu):
    results = {}
    for name, info in STUDIES.items():
        prep = execute.prepare(ROOT / "studies" / f"{name}.toml", fmu, probe=False)
        table = read_results(ROOT / "out" / "studies" / name).to_pandas()
        if len(table) != len(prep.design):
            raise SystemExit(f"{name}: {len(table)} of {len(prep.design)} rows: run the study first")
        problem = salib_problem(prep.study.parameters)
        counts = table["status"].value_counts().to_dict()
        print(f"\n## {name}: {len(table)} runs, status {counts}")
        failed = table[table["status"] != "ok"]
        for msg in failed["message"].str.slice(0, 160).value_counts().head(5).index:
            print(f"   failed: {msg}")
        results[name] = {"table": table, "problem": problem, "indices": {}, "conv": {}}
        for out, (label, unit, _) in info["outputs"].items():
            y = table[out].to_numpy(dtype=float)
            ind = sobol_indices(problem, y, out, seed=1)
            results[name]["indices"][out] = ind
            results[name]["conv"][out] = convergence(problem, y, out, SIZES, seed=1)
            print_indices(name, label, ind, y)
            print_convergence(results[name]["conv"][out], ind)
            print_without_guards(problem, table, y, out, ind)
    return results


def print_indices(name, label, ind, y):
    print(f"\n### {name}: {label} (mean {np.nanmean(y):.6g}, sd {np.nanstd(y):.3g}; "
          f"{ind.n_base} base samples, {ind.n_dropped} left out)")
    print("| parameter | S1 | ±95 % | ST | ±95 % |\n|---|---|---|---|---|")
    order = np.argsort(-ind.ST)
    for j in order:
        if ind.ST[j] < 0.005 and j not in order[:4]:
            continue
        print(f"| {short(ind.names[j])} | {ind.S1[j]:.3f} | {ind.S1_conf[j]:.3f} | {ind.ST[j]:.3f} | "
              f"{ind.ST_conf[j]:.3f} |")
    print(f"sum S1 = {ind.S1.sum():.3f}, sum ST = {ind.ST.sum():.3f}")


def print_without_guards(problem, table, y, out, ind):
    """The check of docs/sensitivity.md: the indices again without the
    blocks in which any run logged a warning (a model guard acted: the
    force-velocity clamp, a fiber at its minimum length, the angle beyond
    the fitted range), i.e. of the parameter space where no guard acts."""
    warned = (table["message"] != "").to_numpy()
    masked = np.where(warned, np.nan, y)
    sub = sobol_indices(problem, masked, out, seed=1)
    top = np.argsort(-ind.ST)[:4]
    print(f"without the blocks with a warning ({sub.n_dropped} of {sub.n_dropped + sub.n_base} left out): "
          + ", ".join(f"ST {short(ind.names[j])} {sub.ST[j]:.3f} ± {sub.ST_conf[j]:.3f}" for j in top))


def print_convergence(conv, final):
    top = np.argsort(-final.ST)[:3]
    print("| N | " + " | ".join(f"ST {short(final.names[j])}" for j in top) + " |")
    print("|---|" + "---|" * len(top))
    for c in conv:
        print(f"| {c.n_base} | " + " | ".join(f"{c.ST[j]:.3f} ± {c.ST_conf[j]:.3f}" for j in top) + " |")


def plot(results, img: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [(name, out) for name, info in STUDIES.items() for out in info["outputs"]]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.2 * len(panels)), constrained_layout=True)
    for ax, (name, out) in zip(axes, panels):
        ind = results[name]["indices"][out]
        x = np.arange(len(ind.names))
        ax.bar(x - 0.2, ind.S1, 0.4, yerr=ind.S1_conf, capsize=2, label="first order S1")
        ax.bar(x + 0.2, ind.ST, 0.4, yerr=ind.ST_conf, capsize=2, label="total ST")
        ax.set_xticks(x, [short(n) for n in ind.names], rotation=45, ha="right", fontsize=8)
        ax.set_ylabel("Sobol index")
        ax.set_title(f"{STUDIES[name]['title']}: {STUDIES[name]['outputs'][out][0]} "
                     f"(N = {ind.n_base}, 95 % intervals)", fontsize=10)
        ax.axhline(0, color="grey", lw=0.5)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(img / "sensitivity-indices.png", dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    for ax, (name, out) in zip(axes.ravel(), panels):
        conv, final = results[name]["conv"][out], results[name]["indices"][out]
        ns = [c.n_base for c in conv]
        for j in np.argsort(-final.ST)[:4]:
            st = np.array([c.ST[j] for c in conv])
            ci = np.array([c.ST_conf[j] for c in conv])
            line, = ax.plot(ns, st, "o-", label=f"ST {short(final.names[j])}")
            ax.fill_between(ns, st - ci, st + ci, color=line.get_color(), alpha=0.2)
            ax.plot(ns, [c.S1[j] for c in conv], "x--", color=line.get_color(), lw=0.8)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("base samples N (runs = 18 N)")
        ax.set_ylabel("index (ST solid, S1 dashed)")
        ax.set_title(f"{STUDIES[name]['title']}: {STUDIES[name]['outputs'][out][0]}", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.savefig(img / "sensitivity-convergence.png", dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(len(panels), 2, figsize=(10, 3.0 * len(panels)), constrained_layout=True)
    for row, (name, out) in zip(axes, panels):
        t, final = results[name]["table"], results[name]["indices"][out]
        label, unit, conv_fn = STUDIES[name]["outputs"][out]
        y = t[out].to_numpy(float)
        y = conv_fn(y) if conv_fn else y
        for ax, j in zip(row, np.argsort(-final.ST)[:2]):
            ax.scatter(t[final.names[j]], y, s=1, alpha=0.25, rasterized=True)
            ax.set_xlabel(f"{final.names[j]} ({short(final.names[j])})")
            ax.set_ylabel(f"{label} [{unit}]", fontsize=8)
            ax.set_title(f"{STUDIES[name]['title']}: ST = {final.ST[j]:.2f}", fontsize=9)
            ax.grid(True, alpha=0.3)
    fig.savefig(img / "sensitivity-scatter.png", dpi=90)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu", type=Path,
                   default=Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu")))
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    p.add_argument("--analyse-only", action="store_true", help="analyse the results in out/studies")
    p.add_argument("--fresh", action="store_true", help="run the studies again from the start")
    p.add_argument("--img", type=Path, default=ROOT / "docs" / "img")
    args = p.parse_args(argv)
    if not args.analyse_only:
        run_studies(args.fmu, args.workers, args.fresh)
    results = analyse(args.fmu)
    args.img.mkdir(parents=True, exist_ok=True)
    plot(results, args.img)
    print(f"\nwrote {args.img}/sensitivity-indices.png, sensitivity-convergence.png, sensitivity-scatter.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
