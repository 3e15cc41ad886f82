"""Sobol indices of a Saltelli study (SALib's estimators: Saltelli 2010 for
first order, Jansen for total; bootstrap confidence intervals).

Runs that failed (refused, discarded) have no output. Sobol estimators need
every run of a base sample's block (A, AB_1..AB_D, B), so a block with a
failed run is left out whole; the indices are then those of the parameter
space the FMU accepts, and how many blocks were left out is returned with
them (docs/sensitivity.md reports it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Indices:
    output: str
    n_base: int  # base samples used
    n_dropped: int  # base samples left out for a failed run
    names: list
    S1: np.ndarray
    S1_conf: np.ndarray  # half-width of the confidence interval
    ST: np.ndarray
    ST_conf: np.ndarray


def complete_blocks(values: np.ndarray, d: int) -> np.ndarray:
    """Boolean per base sample: every run of its block has a value."""
    return np.all(np.isfinite(values.reshape(-1, d + 2)), axis=1)


def sobol_indices(problem: dict, values: np.ndarray, output: str, n_base: int | None = None,
                  conf_level: float = 0.95, resamples: int = 1000, seed: int = 0) -> Indices:
    """Indices of one output from the first n_base blocks (all by default)."""
    from SALib.analyze import sobol

    d = problem["num_vars"]
    blocks = values.reshape(-1, d + 2)
    if n_base is not None:
        blocks = blocks[:n_base]
    ok = np.all(np.isfinite(blocks), axis=1)
    y = blocks[ok].ravel()
    res = sobol.analyze(problem, y, calc_second_order=False, num_resamples=resamples,
                        conf_level=conf_level, seed=seed)
    return Indices(output, int(ok.sum()), int((~ok).sum()), list(problem["names"]),
                   np.asarray(res["S1"]), np.asarray(res["S1_conf"]),
                   np.asarray(res["ST"]), np.asarray(res["ST_conf"]))


def convergence(problem: dict, values: np.ndarray, output: str, sizes, **kw) -> list[Indices]:
    """The indices from the first n blocks, for each n in sizes (a Saltelli
    design's prefix of n blocks is the design of n base samples)."""
    return [sobol_indices(problem, values, output, n_base=n, **kw) for n in sizes]
