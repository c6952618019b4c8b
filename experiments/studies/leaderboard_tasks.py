"""The leaderboard's protocols and their tasks (run in workers, which resolve scheme names themselves), and the
aggregation of their rows into ``levels.csv`` and ``summary.csv``.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature
from curvature.sampling import regular_patch

from ..core.config import (
    DEFAULT_PATCH_RINGS,
)
from ..core.fitting import fit_rows
from ..core.patch_eval import (
    evaluate_on_patches,
)
from ..core.report import fmt
from ..core.schemes import (
    register_peers,
    spec_names,
    study_schemes,
)

if TYPE_CHECKING:  # that module imports this one
    from .leaderboard import Config

PROTOCOLS = ("regular", "sphere", "ellipsoid", "torus", "noise")


#: What each quantity's table holds.
QUANTITIES = {"K": ("K",), "H": ("H",), "principal": ("k_min", "k_max")}


#: The statistic each protocol is judged by.
STATISTIC = {"regular": "mean", "sphere": "mean", "ellipsoid": "median", "torus": "median", "noise": "mean"}


def _peers(tuning=()) -> None:
    """Register the peer adapters (the ``curvature.schemes`` entry points do it too, where installed), and the
    variants of every ``tuning:`` entry (:func:`tuning_variants`; workers call this before resolving names)."""
    register_peers()
    if tuning:
        from .leaderboard_tuning import tuning_variants

        tuning_variants(tuning)


# --- the tasks (run in workers: they resolve scheme names themselves) --------------------------------------------
def _stats(err: np.ndarray, truth=1.0) -> dict:
    """Mean and median of the finite ``|error|``, the mean ``|truth|`` (the scale of the rounding floor), counts."""
    ok = np.isfinite(err)
    e = err[ok]
    t = np.abs(np.broadcast_to(np.asarray(truth, dtype=float), err.shape))[ok]
    return {"error_mean": float(e.mean()) if e.size else np.nan,
            "error_median": float(np.median(e)) if e.size else np.nan,
            "truth_scale": float(t.mean()) if e.size else np.nan,
            "n_undefined": int((~ok).sum()), "n_samples": int(err.size)}


def regular_task(n: int, M: int, coeff_range: float, l1s: list, schemes: list, seed: int,
                 patch_rings: int = DEFAULT_PATCH_RINGS) -> list[dict]:
    """Mean/median ``|G - truth|`` over `M` random patches at the regular vertex of valence `n`, every level.

    Ring-level schemes run on :func:`curvature.regular_rings`; mesh-level ones
    on the ``patch_rings``-ring :func:`curvature.sampling.regular_patch` of
    each level (one disjoint mesh of `M` patches, the centres' values taken;
    :func:`experiments.core.patch_eval.evaluate_on_patches`).
    """
    _peers()
    rng = np.random.default_rng(seed)
    a = rng.uniform(-coeff_range, coeff_range, (M, 3))
    exact = curvature.sampling.ring_truth(a)
    vals, etas = [], []
    for lv in l1s:  # a loop over levels: each level's patches are one mesh
        rings = curvature.regular_rings(a, n, float(lv))
        etas.append(float(np.linalg.norm(rings[:, 0], axis=-1).mean()))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # MeshLab's aborts: NaN, counted as undefined
            vals.append(evaluate_on_patches(rings, list(schemes), lambda k, lv=float(lv): regular_patch(
                a, n, lv, rings=k, separate=True), patch_rings))
    rows = []
    for rec in study_schemes(schemes):
        truth = rec.truth(exact)
        for k, lv in enumerate(l1s):
            rows.append({"protocol": "regular", "case": f"n={n}", "level": k, "l1": float(lv), "size": M,
                         "eta": etas[k], "scheme": rec.name, **_stats(np.abs(vals[k][rec.name] - truth), truth)})
    return rows


EQUIVALENT_COLUMNS = ["N", "trial", "scheme", "builtin", "max_abs_diff", "max_rel_diff", "max_diff_times_area"]


def sphere_task(N: int, trial: int, seed: int, schemes: list) -> dict:
    """One Table 2 sphere: error statistics of every scheme, and each adapter against the built-in it equals."""
    _peers()
    from curvature.mesh import mean_edge_length
    from curvature.peers import EQUIVALENT

    from ..core.random_spheres import sphere_curvature, sphere_truth

    names = spec_names(schemes)
    extra = [EQUIVALENT[s] for s in names if s in EQUIVALENT and EQUIVALENT[s] not in names]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        v, f, vals, _ = sphere_curvature(N, seed, list(schemes) + extra + ["area_mixed"])
    eta = mean_edge_length(v, f)
    rows = []
    for rec in study_schemes(schemes):
        rows.append({"protocol": "sphere", "case": "", "N": N, "trial": trial, "size": N, "eta": eta,
                     "scheme": rec.name, **_stats(np.abs(vals[rec.name] - sphere_truth(rec, len(v))))})
    agree = []
    for s in names:
        if s in EQUIVALENT:
            a, b = vals[s], vals[EQUIVALENT[s]]
            d = np.abs(a - b)
            with np.errstate(all="ignore"):
                agree.append({"N": N, "trial": trial, "scheme": s, "builtin": EQUIVALENT[s],
                              "max_abs_diff": float(np.nanmax(d)), "max_rel_diff": float(np.nanmax(d / np.abs(b))),
                              "max_diff_times_area": float(np.nanmax(d * vals["area_mixed"]))})
    return {"rows": rows, "agree": agree}


def surface_task(surface: str, N: int, trial: int, seed: int, schemes: list, axes: tuple, R: float, r: float) -> dict:
    """One random ellipsoid or torus (:func:`experiments.studies.surfaces.mesh_errors`): error statistics per scheme."""
    _peers()
    from .surfaces import mesh_errors

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = mesh_errors(surface, N, trial, list(schemes), True, axes, R, r, seed)
    rows = [{"protocol": surface, "case": "", "N": N, "trial": trial, "size": N, "eta": res["meta"]["eta"],
             "scheme": s, **_stats(np.abs(e), res["truth"][s])} for s, e in res["err"].items()]
    return {"rows": rows}


def noise_task(N: int, trial: int, cases: list, schemes: list, seed: int) -> dict:
    """One noisy sphere per case (:func:`experiments.studies.noise_sampling.sphere_errors`)."""
    _peers()
    from .noise_sampling import sphere_errors

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        raw = sphere_errors(N, trial, cases, list(schemes), seed)
    rows = [{"protocol": "noise", "case": f"p={r['p']}" + (f", c={fmt(r['c'])}" if r["p"] else ""), "N": N,
             "trial": trial, "size": N, "eta": r["eta"], "scheme": r["scheme"], "error_mean": r["mean"],
             "error_median": r["median"], "truth_scale": 1.0, "n_undefined": r["n_undefined"],
             "n_samples": r["n_samples"]} for r in raw]
    return {"rows": rows}


def _task(kind: str, tuning=(), **kw):
    _peers(tuning)  # a worker process registers the tuned variants before resolving their names
    return {"regular": regular_task, "sphere": sphere_task, "surface": surface_task, "noise": noise_task}[kind](**kw)


# --- aggregation ---------------------------------------------------------------------------------------------------
def _library(rec) -> str:
    if rec.builtin:
        return "curvature"
    from curvature.peers import LIBRARY

    return LIBRARY.get(rec.name, f"plugin ({rec.module})")


def _quantity(rec) -> str:
    return "principal" if rec.estimates in ("k_min", "k_max") else rec.estimates


def _levels(rows: list[dict]) -> pd.DataFrame:
    """Pool the trials: mean over trials of each statistic, per (protocol, case, size, scheme)."""
    df = pd.DataFrame(rows)
    keys = ["protocol", "case", "size", "scheme"]
    agg = {"eta": ("eta", "mean"), "error_mean": ("error_mean", "mean"), "error_median": ("error_median", "mean"),
           "truth_scale": ("truth_scale", "mean"), "n_undefined": ("n_undefined", "sum"),
           "n_samples": ("n_samples", "sum")}
    if "l1" in df:
        agg["l1"] = ("l1", "first")
    out = df.groupby(keys + (["level"] if "level" in df else []), dropna=False, as_index=False, sort=False).agg(**agg)
    if "level" in out:
        out = out.drop(columns="level")
    out["trials"] = df.groupby(keys + (["level"] if "level" in df else []), dropna=False, sort=False).size().to_numpy()
    return out


def summarize(levels: pd.DataFrame, recs: list, cfg: Config) -> pd.DataFrame:
    """One row per (protocol, case, scheme): the finest defined level and the power-law fit of the protocol's
    statistic."""
    by = {r.name: r for r in recs}
    rows = []
    nf, mo, floor = cfg.fit.n_finest, cfg.fit.min_order, cfg.fit.rounding_floor
    for (proto, case, scheme), g in levels.groupby(["protocol", "case", "scheme"], sort=False):
        rec = by[scheme]
        stat = STATISTIC[proto]
        g = g.sort_values("eta")
        col = f"error_{stat}"
        ok = g[np.isfinite(g[col])]
        # levels at the rounding floor (relative to the truth) are not fitted, and a scheme there at every level is
        # "exact" (a quadric fit on a quadratic patch, to double or MeshLab's single precision): the one verdict,
        # experiments.core.fitting.fit_rows
        if len(ok):
            fit = fit_rows(ok["eta"].to_numpy(), {scheme: ok[col].to_numpy()}, nf, mo,
                           truth_scale=ok["truth_scale"].to_numpy(), rel=floor)[0]
        else:
            fit = {"order": np.nan, "converges": False, "n_points": 0, "exact": False, "n_levels_at_floor": 0}
        exact = bool(fit["exact"])
        fin = ok.iloc[0] if len(ok) else g.iloc[0]
        rows.append({"scheme": scheme, "library": _library(rec), "quantity": _quantity(rec),
                     "estimates": rec.estimates, "signed": rec.signed, "protocol": proto, "case": case,
                     "size": int(fin["size"]), "eta": float(fin["eta"]), "error_mean": float(fin["error_mean"]),
                     "error_median": float(fin["error_median"]), "statistic": stat,
                     "truth_scale": float(fin["truth_scale"]),
                     "order": fit["order"], "exact": exact,
                     "converges": bool(fit["converges"]) and len(ok) > 0, "n_points": fit["n_points"],
                     "n_levels_at_floor": int(fit["n_levels_at_floor"]),
                     "n_levels_defined": int(len(ok)), "n_undefined": int(g["n_undefined"].sum()),
                     "n_samples": int(g["n_samples"].sum())})
    return pd.DataFrame(rows)


def _err(r) -> float:
    """The error of a summary row by its protocol's statistic (:data:`STATISTIC`)."""
    return float(r.error_mean if r.statistic == "mean" else r.error_median)
