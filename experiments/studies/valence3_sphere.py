"""Valence 3 on the unit sphere: regular, near-regular (perturbed) and irregular (random-sphere) valence-3
rings, per-ring statistics, the order fits and their text (``sphere.csv``, ``sphere_summary.csv``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from curvature.mesh import gather_rings, one_rings
from curvature.rings import RingGeometry
from curvature.sampling import (
    DEFAULT_PATCH_RINGS,
    polar_patch,
)

from ..core import random_spheres
from ..core.fitting import fit_rows
from ..core.patch_eval import evaluate_on_patches
from ..core.random_spheres import sphere_exact
from ..core.report import fmt, fmt_order
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import exact_truths

if TYPE_CHECKING:  # that module imports this one
    from .valence3 import Config

THETA3 = 2.0 * np.pi * np.arange(3) / 3.0


def sphere_rings(eta: float, u: np.ndarray, v: np.ndarray, delta: float) -> np.ndarray:
    """Valence-3 one-rings on the unit sphere about ``p = (0, 0, 1)``, counter-clockwise about the outward normal.

    Neighbour ``k`` lies at the geodesic distance ``psi_k = eta (1 + delta v_k / 2)``
    in the direction ``phi_k = 2 pi k / 3 + delta (pi / 6) u_k``; ``delta = 0``
    is a regular vertex (Definition 2.1), and for ``delta <= 1`` consecutive
    directions stay between ``pi / 3`` and ``pi`` apart.

    Parameters
    ----------
    eta : float
        Geodesic edge length of the regular ring.
    u, v : (M, 3) float ndarray
        Perturbation draws in ``[-1, 1]``.
    delta : float
        Relative perturbation, ``0 <= delta <= 1``.

    Returns
    -------
    rings : (M, 3, 3) float ndarray
        ``p_k - p``.
    """
    phi = THETA3[None, :] + delta * (np.pi / 6.0) * u
    psi = eta * (1.0 + 0.5 * delta * v)
    sp = np.sin(psi)
    return np.stack([sp * np.cos(phi), sp * np.sin(phi), -2.0 * np.sin(0.5 * psi) ** 2], axis=-1)


def sphere_height(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The unit sphere through the origin, outward normal ``+z`` there: ``z = sqrt(1 - x^2 - y^2) - 1``."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(1.0 - x * x - y * y) - 1.0


def sphere_patches(rings: np.ndarray):
    """``build(k') -> (V, F, centres)``: polar patches on the unit sphere around valence-3 rings at its pole.

    The one-ring is `rings` verbatim; ring ``j`` has ``3 j`` vertices at radius ``j l1`` (``l1``: the ring's
    mean projected radius) lifted onto the sphere; at most ``floor(0.9 / max l1)`` rings, so that the patch
    stays on the upper hemisphere (at the paper's levels, ``l1 <= 1/8``, every ``k <= 7``).
    """
    l1 = np.hypot(rings[..., 0], rings[..., 1]).mean(axis=1)
    cap = max(int(0.9 / float(l1.max())), 1)
    return lambda kk: polar_patch(rings, sphere_height, l1, rings=min(kk, cap), separate=True)


def _sphere_stats(rings: np.ndarray, schemes: list, build, k: int = DEFAULT_PATCH_RINGS) -> dict:
    """Per ring: |error| of every scheme against K = H = 1, G5's relative denominator and the mean edge length.

    ``build(k) -> (V, F, centres)`` gives the mesh on which mesh-level schemes run (a whole mesh ignores ``k``).
    """
    vals = evaluate_on_patches(rings, schemes, build, k)
    truth = exact_truths(schemes, sphere_exact(rings.shape[0]))
    g = RingGeometry(rings)
    with np.errstate(all="ignore"):
        den = np.abs(2.0 * g.area_g5 - g.module) / g.module
    return {"err": {s: np.abs(vals[s] - truth[s]) for s in truth}, "den": den,
            "eta": np.sqrt(g.eta2).mean(axis=1)}


def sphere_perturbed(delta: float, power: int, n: int, levels: list, schemes: list, seed: int,
                     patch_rings: int = DEFAULT_PATCH_RINGS) -> list:
    """One task: `n` rings of perturbation ``delta * eta^power`` at every level (the same draws at every level).

    ``power = 0``: a fixed relative perturbation ``delta`` (setting ``perturbed``);
    ``power = q > 0``: ``delta = eta^q`` (setting ``delta = eta^q``, column delta NaN).

    Returns
    -------
    list of dict
        One row per level and scheme (see :func:`_sphere_rows`).
    """
    rng = np.random.default_rng(seed)
    u, v = rng.uniform(-1.0, 1.0, size=(2, n, 3))
    rows = []
    for li, eta in enumerate(levels):
        d = float(delta) if power == 0 else min(float(eta) ** power, 1.0)
        rings = sphere_rings(float(eta), u, v, d)
        st = _sphere_stats(rings, schemes, sphere_patches(rings), patch_rings)
        key = ({"setting": "perturbed", "delta": float(delta)} if power == 0
               else {"setting": f"delta = eta^{power}", "delta": np.nan})
        rows += _sphere_rows(st, {**key, "N": 0, "level": li})
    return rows


def sphere_mesh(N: int, trial: int, schemes: list, seed: int) -> dict:
    """One task: the valence-3 vertices of one random unit sphere (outward), per-ring statistics."""
    v, f = random_spheres.sphere_mesh(N, seed)
    vid, rid = one_rings(v, f).get(3, (np.empty(0, np.int64), np.empty((0, 3), np.int64)))
    if vid.size == 0:
        return {"N": N, "trial": trial, "n": 0}
    # mesh-level schemes run on the sphere itself (their values at its valence-3 vertices)
    return {"N": N, "trial": trial, "n": int(vid.size),
            **_sphere_stats(gather_rings(v, vid, rid), schemes, lambda k: (v, f, vid))}


def _sphere_rows(st: dict, key: dict) -> list:
    """Rows of sphere.csv from per-ring statistics `st` (mean and median |error| over the finite values)."""
    rows = []
    den = st["den"][np.isfinite(st["den"])]
    for s, e in st["err"].items():
        ok = np.isfinite(e)
        rows.append({**key, "eta": float(st["eta"].mean()), "scheme": s, "n_rings": int(e.size),
                     "n_undefined": int((~ok).sum()),
                     "mean": float(e[ok].mean()) if ok.any() else np.nan,
                     "median": float(np.median(e[ok])) if ok.any() else np.nan,
                     "G5_den_over_Sp_median": float(np.median(den)) if den.size else np.nan,
                     "G5_den_over_Sp_min": float(den.min()) if den.size else np.nan})
    return rows


def sphere_study(cfg: Config, specs: list, levels: list) -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """Every scheme at valence-3 vertices of the unit sphere: perturbed rings and random spheres.

    Returns
    -------
    table : DataFrame
        sphere.csv: setting (``perturbed`` / ``random sphere``), delta, N, level, eta, scheme,
        n_rings, n_undefined, mean and median |error|, median and min of G5's ``|2A - S_p| / S_p``.
    fits : DataFrame
        sphere_summary.csv: per setting, delta and scheme, the fit of the mean (and median) |error|
        against eta (:func:`experiments.core.fitting.fit_rows`).
    seeds : list of int
    """
    sp = cfg.sphere
    cases = [(d, 0) for d in sorted(set(sp.perturbations))] + [
        (1.0, q) for q in sorted(set(sp.scaled_perturbations))
    ]
    Ns = sorted(set(sp.N))
    n_pert = len(cases)
    seeds = derive_seeds(cfg.seed, n_pert + len(Ns) * sp.trials, salt=(3,))
    run = dict(n_jobs=cfg.n_jobs, backend=cfg.backend, scheduler=cfg.scheduler)
    pert = run_tasks(sphere_perturbed, [dict(delta=d, power=q, n=sp.M, levels=levels, schemes=specs, seed=sd,
                                             patch_rings=cfg.patch_rings)
                                        for (d, q), sd in zip(cases, seeds)], desc="valence3/sphere", **run)
    mesh_tasks = [dict(N=N, trial=t, schemes=specs) for N in Ns for t in range(sp.trials)]
    for t, sd in zip(mesh_tasks, seeds[n_pert:]):
        t["seed"] = sd
    meshes = run_tasks(sphere_mesh, mesh_tasks, desc="valence3/random spheres", **run)
    rows = [r for part in pert for r in part]
    tail = {}
    for li, N in enumerate(Ns):
        got = [m for m in meshes if m["N"] == N and m["n"] > 0]
        if not got:
            continue
        st = {"err": {s: np.concatenate([m["err"][s] for m in got]) for s in got[0]["err"]},
              "den": np.concatenate([m["den"] for m in got]), "eta": np.concatenate([m["eta"] for m in got])}
        rows += _sphere_rows(st, {"setting": "random sphere", "delta": np.nan, "N": int(N), "level": li})
        tail = {s: _tail(e, st["den"]) for s, e in st["err"].items()}  # at the largest N
    table = pd.DataFrame(rows)
    fits = []
    for (setting, delta), g in table.groupby(["setting", "delta"], sort=False, dropna=False):
        names = list(dict.fromkeys(g["scheme"]))
        per = {s: g[g.scheme == s].sort_values("eta") for s in names}
        eta = per[names[0]]["eta"].to_numpy()
        n_fit = min(cfg.fit.n_finest, eta.size)
        if eta.size < 2:
            continue
        med = {
            r["scheme"]: r
            for r in fit_rows(eta, {s: per[s]["median"].to_numpy() for s in names}, n_fit, cfg.fit.min_order)
        }
        for r in fit_rows(eta, {s: per[s]["mean"].to_numpy() for s in names}, n_fit, cfg.fit.min_order):
            fin = per[r["scheme"]].iloc[0]
            fits.append({"setting": setting, "delta": delta, **r, "order_median": med[r["scheme"]]["order"],
                         "median_finest": float(fin["median"]), "eta_finest": float(fin["eta"]),
                         "n_rings_finest": int(fin["n_rings"]),
                         "G5_den_over_Sp_median_finest": float(fin["G5_den_over_Sp_median"]),
                         **(tail.get(r["scheme"], {}) if setting == "random sphere" else {})})
    return table, pd.DataFrame(fits), seeds


def _tail(err: np.ndarray, den: np.ndarray) -> dict:
    """How much of the mean |error| the worst 1 % of the rings carry, how regular they are, and the rank correlation
    of |error| with G5's relative denominator (finite values)."""
    from scipy.stats import spearmanr

    ok = np.isfinite(err) & np.isfinite(den)
    e, d = err[ok], den[ok]
    if e.size < 2 or e.sum() == 0.0:
        return {"worst1pct_share": np.nan, "worst1pct_den_median": np.nan, "spearman_err_den": np.nan}
    k = max(1, int(np.ceil(0.01 * e.size)))
    worst = np.argsort(-e)[:k]
    return {"worst1pct_share": float(e[worst].sum() / e.sum()), "worst1pct_den_median": float(np.median(d[worst])),
            "spearman_err_den": float(spearmanr(e, d).statistic)}


def _sphere_text(fits: pd.DataFrame, table: pd.DataFrame, schemes: list, min_order: float) -> str:
    """The findings paragraph of the sphere measurement (G5 if run, and every scheme's verdict)."""
    if fits.empty:
        return ""
    pert = fits[fits.setting == "perturbed"]
    scaled = fits[fits.setting.str.startswith("delta = eta^")]
    mesh = fits[fits.setting == "random sphere"]

    def verdict(rows):
        return "; ".join(
            f"{r.scheme} exact to rounding (mean |error| {fmt(r.err_finest)})"
            if max(abs(r.err_finest), abs(r.err_coarsest)) < 1e-12 else
            f"{r.scheme} {'converges' if r.converges else 'does not converge'} (order {fmt_order(r.order)}, "
            f"mean |error| {fmt(r.err_coarsest)} -> {fmt(r.err_finest)})" for r in rows.itertuples())

    parts = []
    if "G5" in schemes:
        g5 = pert[pert.scheme == "G5"]
        by = ", ".join(
            f"delta = {fmt(r.delta)}: {'converges' if r.converges else 'fails'} (order {fmt_order(r.order)}, mean "
            "|G5 - 1| "
            f"{fmt(r.err_coarsest)} -> {fmt(r.err_finest)}, median {fmt(r.median_finest)}; median |2A - S_p| / S_p "
            f"{fmt(r.G5_den_over_Sp_median_finest)})" for r in g5.itertuples())
        gs = scaled[scaled.scheme == "G5"]
        by_s = ", ".join(
            f"{r.setting}: {'converges' if r.converges else 'fails'} (order {fmt_order(r.order)}, mean |G5 - 1| "
            f"{fmt(r.err_coarsest)} -> {fmt(r.err_finest)}; median |2A - S_p| / S_p "
            f"{fmt(r.G5_den_over_Sp_median_finest)})"
            for r in gs.itertuples())
        fail = [r for r in g5.itertuples() if not r.converges]
        conv = [r for r in g5.itertuples() if r.converges]
        big = [r for r in conv if r.err_coarsest > 0.1]
        eta_f = fmt(float(g5["eta_finest"].iloc[0])) if len(g5) else "nan"
        eta_c = fmt(float(table[table.setting == "perturbed"]["eta"].max())) if len(g5) else "nan"
        gm = mesh[mesh.scheme == "G5"]
        sq = gs[gs.setting == "delta = eta^2"]
        # at the random spheres' vertices the verdict is on the median (the typical, irregular vertex): the mean is
        # carried by the few nearly regular ones (reported below)
        med_conv = bool(len(gm)) and bool((gm["order_median"] >= min_order).all())
        claim = (len(fail) > 0 and min(r.delta for r in fail) == 0.0 and med_conv
                 and (sq.empty or not bool(sq["converges"].any())))
        parts.append(
            (
                "**G5 on the sphere: regular and near-regular valence-3 rings fail, irregular ones converge.** "
                if claim
                else "**G5 at valence-3 vertices of the sphere.** "
            )
            + f"Valence-3 rings on the unit sphere (K = H = 1), edge lengths eta down to {eta_f}, perturbed by a "
              "relative "
            f"delta (angles 2 pi k / 3 + delta (pi / 6) u_k, lengths eta (1 + delta v_k / 2), u, v ~ U(-1, 1)): {by}"
            + (f"; with a perturbation that vanishes as the ring shrinks, {by_s}" if by_s else "")
            + ". "
            + (
                (
                    "So G5 fails on the regular ring (delta = 0)"
                    if max(r.delta for r in fail) == 0.0
                    else f"So G5 fails at delta <= {fmt(max(r.delta for r in fail))}"
                )
                if fail
                else "G5 converges at every fixed delta"
            )
            + (
                f"; at a fixed delta > 0 it converges eventually, with a constant that grows as delta shrinks "
                f"(mean error >= 0.1 at eta = {eta_c} for delta = {', '.join(fmt(r.delta) for r in big)})"
                if big
                else ""
            )
            + ". The denominator 2A - S_p is O(delta) + O(eta^2) relative to S_p: G5 is the 0/0 of the regular ring "
            "until eta^2 is small against delta, so rings that are regular up to O(eta^2) never leave it."
        )
        if len(gm):
            r = gm.iloc[0]
            mt = table[(table.setting == "random sphere") & (table.scheme == "G5")].sort_values("N")
            parts.append(
                f"On Table 2's random spheres (N = {', '.join(str(int(n)) for n in mt['N'])}; "
                f"{', '.join(str(int(n)) for n in mt['n_rings'])} valence-3 vertices pooled over the trials), the "
                f"valence-3 vertices are irregular (median |2A - S_p| / S_p = {fmt(r.G5_den_over_Sp_median_finest)} "
                "at the "
                f"finest N, smallest {fmt(float(mt['G5_den_over_Sp_min'].iloc[-1]))}) and G5 "
                f"{'converges' if med_conv else 'does not converge'} there (typical vertex: median order "
                f"{fmt_order(r.order_median)}; mean {'converging' if r.converges else 'not converging'}): mean |G5 - "
                "1| "
                f"{', '.join(fmt(x) for x in mt['mean'])} (order {fmt_order(r.order)} in eta; median "
                f"{', '.join(fmt(x) for x in mt['median'])}, order {fmt_order(r.order_median)}"
                + f"; at the finest N the worst 1 % of these vertices carry {fmt(100 * r.worst1pct_share)} % of the "
                  "mean, "
                f"with median |2A - S_p| / S_p = {fmt(r.worst1pct_den_median)}: the nearly regular ones; Spearman "
                f"correlation of |G5 - 1| with |2A - S_p| / S_p {fmt(r.spearman_err_den, 2)})."
            )
    else:
        parts.append("**Valence 3 on the sphere.** G5 not run (not among the schemes).")
    reg = pert[pert.delta == pert.delta.min()] if len(pert) else pert
    if len(reg):
        parts.append(f"All schemes at delta = {fmt(float(reg.delta.iloc[0]))}: {verdict(reg)}.")
    if len(mesh):
        parts.append(f"At the random spheres' valence-3 vertices: {verdict(mesh)}.")
    if "G2" in schemes:
        parts.append(
            "(On the sphere every point is umbilic, H^2 = K, so G2 = defect / S_p -> H^2 is right there even at "
            "the regular ring; on the non-umbilic patches above it is not.)"
        )
    return " ".join(parts)
