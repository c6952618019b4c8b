"""Table 1's sampling: coefficient families, the regular rings at every level, the errors of every scheme
(the one regular-vertex sweep, :func:`experiments.core.sweep.sweep_samples`), as arrays and as ``errors.csv``.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    level_values,
)  # fmt: skip
from ..core.fitting import (
    table_schemes,
)
from ..core.runner import chunk_sizes, derive_seeds, run_tasks
from ..core.schemes import exact_truths
from ..core.sweep import sweep_samples
from .table1_theory import theory_limit_errors

if TYPE_CHECKING:  # table1 imports this module
    from .table1 import RunConfig

FAMILIES = ("uniform", "uniform_positive", "normal")


def l1_levels(cfg: RunConfig) -> np.ndarray:
    """``l1 = coarsest * ratio^k``, (L,)."""
    return level_values(cfg.levels)


def _draw(rng: np.random.Generator, size: int, width: int, family: str, scale: float) -> np.ndarray:
    if family == "uniform":
        return rng.uniform(-scale, scale, (size, width))
    if family == "uniform_positive":
        return rng.uniform(0.0, scale, (size, width))
    return rng.normal(0.0, scale, (size, width))


def chunk_task(
    size, valences, l1s, schemes, family, scale, surface, cubic_scale, seed, patch_rings=DEFAULT_PATCH_RINGS
):
    """One task: ``size`` coefficient vectors drawn from `seed`, every valence and level.

    `schemes`: names as written in the config (``package.module:function`` is
    imported here, in the worker).  The errors are those of the one
    regular-vertex sweep, :func:`experiments.core.sweep.sweep_samples` (truth:
    :meth:`curvature.Scheme.truth` of :func:`curvature.sampling.ring_truth`, the
    library's sign convention).  Returns a dict with ``errors`` (V, L, S, size),
    ``eta`` (L, size), ``theory`` (V, S, size) (leading-order limit errors, NaN
    without a closed form).
    """
    rng = np.random.default_rng(seed)
    a = _draw(rng, size, 3, family, scale)
    cubic = _draw(rng, size, 4, family, cubic_scale) if surface == "cubic" else None
    swept = sweep_samples(valences, l1s, schemes, {"coeffs": a, "cubic": cubic}, patch_rings=patch_rings)
    names = swept["schemes"]
    # sum of |truth| over the patches, per scheme (the scale of the rounding floor; the cubic terms do not change
    # the curvatures at the vertex)
    truth = exact_truths(schemes, curvature.sampling.ring_truth(a))
    truth_sum = np.array([float(np.abs(truth[s]).sum()) for s in names])
    theory = np.empty((len(valences), len(names), size))
    for i, n in enumerate(valences):
        th = theory_limit_errors(a, n, names)
        for k, s in enumerate(names):
            theory[i, k] = th[s]
    return {"errors": swept["errors"], "eta": swept["eta"], "theory": theory, "truth_sum": truth_sum}


def sample(cfg: RunConfig, *, M=None, surface=None, cubic_scale=None, salt=0, desc="table1") -> dict:
    """Run every chunk through :func:`run_tasks`; concatenate along the sample axis."""
    M = cfg.M if M is None else M
    surface = cfg.surface if surface is None else surface
    cubic_scale = cfg.coefficients.cubic_scale if cubic_scale is None else cubic_scale
    cs = cfg.chunk
    sizes = chunk_sizes(M, cs)
    common = dict(
        valences=list(cfg.valences),
        l1s=l1_levels(cfg),
        schemes=list(cfg.scheme_specs),
        family=cfg.coefficients.family,
        scale=cfg.coefficients.scale,
        surface=surface,
        cubic_scale=cubic_scale,
        patch_rings=cfg.patch_rings,
    )
    tasks = [dict(size=s, **common) for s in sizes]
    seed = cfg.seed if salt == 0 else derive_seeds(cfg.seed, 1, salt=(salt,))[0]
    parts = run_tasks(
        chunk_task,
        tasks,
        seed=seed,
        n_jobs=cfg.n_jobs,
        backend=cfg.backend,
        scheduler=cfg.scheduler,
        desc=desc,
    )
    return {
        "errors": np.concatenate([p["errors"] for p in parts], axis=-1),
        "eta": np.concatenate([p["eta"] for p in parts], axis=-1),
        "theory": np.concatenate([p["theory"] for p in parts], axis=-1),
        "truth_scale": np.sum([p["truth_sum"] for p in parts], axis=0) / M,  # (S,) mean |truth| per scheme
        "l1": common["l1s"],
        "valences": common["valences"],
        "schemes": [r.name for r in table_schemes(common["schemes"])],
        "surface": surface,
        "M": M,
        "task_seeds": derive_seeds(seed, len(tasks)),
    }


def errors_frame(res: dict) -> pd.DataFrame:
    """Tidy per-level statistics (the ``errors.csv`` table)."""
    err = res["errors"]
    eta = res["eta"].mean(axis=-1)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN slices (degenerate rings only)
        mean, med, mx = np.nanmean(err, -1), np.nanmedian(err, -1), np.nanmax(err, -1)
    count = np.isfinite(err).sum(-1)
    rows = []
    for (i, n), (j, l1), (k, s) in itertools.product(
        enumerate(res["valences"]), enumerate(res["l1"]), enumerate(res["schemes"])
    ):
        rows.append(
            dict(valence=n, scheme=s, level=j, l1=float(l1), eta=float(eta[j]), mean_abs_error=float(mean[i, j, k]),
                 median_abs_error=float(med[i, j, k]), max_abs_error=float(mx[i, j, k]), n_samples=int(count[i, j, k]))
        )
    return pd.DataFrame(rows)
