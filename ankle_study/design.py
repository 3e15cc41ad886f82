"""Design points of a study: one row per run, one column per parameter.

grid: the full factorial of `levels` evenly spaced values per range (or the
listed values). lhs / montecarlo: `samples` points, seeded (scipy's Latin
hypercube, numpy's PCG64). saltelli: SALib's Sobol-sequence Saltelli design
for first-order and total indices, samples*(D+2) rows, in blocks of D+2 per
base sample, so the first n blocks are the design of samples = n (used for
the convergence of the indices).
"""

from __future__ import annotations

import math

import numpy as np

from .spec import Parameter, Study, StudyError


def design_size(study: Study) -> int:
    """The number of runs, computed without building the design (so that a
    design too large for memory is refused before it is allocated)."""
    kind, params = study.design["kind"], study.parameters
    if kind == "grid":
        levels = study.design["levels"]
        return math.prod(len(p.values) if p.kind == "values" else levels for p in params)
    if kind == "saltelli":
        return study.design["samples"] * (len(params) + 2)
    return study.design["samples"]


def salib_problem(params: list[Parameter]) -> dict:
    """The SALib problem of the varied parameters."""
    bounds, dists = [], []
    for p in params:
        if p.kind == "normal":
            bounds.append([p.mean, p.sd])
            dists.append("norm")
        else:
            bounds.append([p.low, p.high])
            dists.append("unif")
    return {"num_vars": len(params), "names": [p.name for p in params], "bounds": bounds, "dists": dists}


def build_design(study: Study) -> np.ndarray:
    """The design matrix (runs x parameters). Discrete values of a grid are
    stored as float (Boolean as 0/1) and converted back when set."""
    kind, params = study.design["kind"], study.parameters
    if kind == "grid":
        return _grid(params, study.design["levels"])
    if kind == "saltelli":
        from SALib.sample import sobol

        return sobol.sample(salib_problem(params), study.design["samples"],
                            calc_second_order=False, scramble=True, seed=study.design["seed"])
    n, d, seed = study.design["samples"], len(params), study.design["seed"]
    if kind == "lhs":
        from scipy.stats import qmc

        unit = qmc.LatinHypercube(d=d, seed=seed).random(n)
    elif kind == "montecarlo":
        unit = np.random.default_rng(seed).random((n, d))
    else:  # checked by spec._design
        raise StudyError(f"unknown design kind {kind!r}")
    return _from_unit(unit, params)


def _grid(params, levels) -> np.ndarray:
    axes = [np.asarray(p.values, dtype=float) if p.kind == "values"
            else np.linspace(p.low, p.high, levels) for p in params]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _from_unit(unit, params) -> np.ndarray:
    """Map points of the unit cube through each parameter's distribution."""
    from scipy.stats import norm

    out = np.empty_like(unit)
    for j, p in enumerate(params):
        if p.kind == "normal":
            out[:, j] = norm.ppf(unit[:, j], loc=p.mean, scale=p.sd)
        else:
            out[:, j] = p.low + unit[:, j] * (p.high - p.low)
    return out
