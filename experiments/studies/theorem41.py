"""Theorem 4.1: valence-6 rings under the parallelogram criterion.

The parameter-domain ring of Theorem 4.1 (proof): ``u_1 = (1, 0)``,
``u_2 = a (cos th, sin th)``, ``u_3 = u_2 - u_1``, ``u_{j+3} = -u_j``, scaled
by ``r``, so that ``u_j = u_{j-1} + u_{j+1}`` (the parallelogram criterion).
Each random surface is a graph ``z = f(x, y)`` with random linear (a tilted
tangent plane), quadratic, cubic and quartic terms, and its own random
``(a, th)``; ``p_j = (r u_j, f(r u_j))``.  The theorem claims
``G3 = K + O(r^2)`` (and, by [xugau], ``G1 = K + O(r^2)``).  We measure the
order of every scheme, from the mean ``|error|`` over the surfaces against ``r``.

Exact values at the origin: ``K = (f_xx f_yy - f_xy^2) / (1 + |grad f|^2)^2``
and the signed ``H`` in the library's convention: the parameter ring runs
counter-clockwise about ``+z`` and the tilted graph's normal ``(-f_x, -f_y, 1)``
points to ``+z``, so ``H = -H_graph`` (positive where the graph bends away from
its upward normal).  Each scheme of the config's ``schemes:`` (any registered
scheme, ring- or mesh-level) is compared with :meth:`curvature.Scheme.truth`:
``K``, ``|H|`` for unsigned schemes such as ``H1``, and the principal
curvatures (oriented so that the mean curvature is >= 0 for ``k_min``/``k_max``).

Outputs: ``summary.csv`` (scheme, order, constant, residual, ...),
``levels.csv`` (mean |error| per r and scheme), ``theorem41.png``,
``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.theorem41 --config configs/theorem41.yaml --out results/theorem41``.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
import pandas as pd

from curvature.sampling import lattice_patch

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    MIN_SCALE,
    Chunk,
    Fit,
    Float,
    Levels,
    Model,
    NonNegative,
    PatchRings,
    Positive,
    Runner,
    Samples,
    Schemes,
    check,
    level_values,
)
from ..core.config import Coefficients as ScaleBounds
from ..core.fitting import fit_rows
from ..core.outcome import Outcome, cli
from ..core.patch_eval import GUARD_SAMPLES, evaluate_on_patches, guard_rng, patch_section, ring_guard
from ..core.patches import MONOMIALS, graph_curvature, graph_heights
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order, md_table
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import exact_truths, spec_names, styles
from ..core.yamlfile import experiment_loader


def _range_check(x):
    if len(x) != 2 or not (x[0] < x[1]):
        return "must be [low, high] with low < high"
    return None


def _theta_check(x):
    msg = _range_check(x)
    if msg:
        return msg
    if not (0.0 < x[0] and x[1] < 180.0):
        return "angles must lie strictly between 0 and 180 degrees"
    return None


#: The bound on ``coefficients.gradient``: 0 (no tilt) or in [1e-3, 30].  ``K`` falls like
#: ``(1 + |grad f|^2)^-2`` while the ring's heights grow like ``|grad f| r``, so a steep tilt leaves ``K`` at the
#: rounding of the heights.  Measured (the shipped levels and fit, 5 seeds each at M = 400, 1000, 4000): the
#: fitted orders of G1 and G3 are 2.00 +- 0.01 up to gradient 30; at 100 G1's is 1.76 .. 2.00 (one seed in five
#: below the claim's 1.8 from rounding alone), at 300 0.51 .. 1.91, at 1e3 -0.93 .. 1.18; NaN everywhere at
#: 1e100 (1e300: exit 1 after computing).  30 is x 1/3 of the first tilt where an order is lost.  Below 1e-3 a
#: tilt changes K by a factor (1 + |grad f|^2)^-2 > 1 - 1e-5: write 0 (as for the scales).
MAX_GRADIENT = 30.0


def _gradient_range(g):
    if g and not MIN_SCALE <= g <= MAX_GRADIENT:
        return f"{g:.3g} is outside [{MIN_SCALE:g}, {MAX_GRADIENT:g}] (0: no tilt; see theorem41.MAX_GRADIENT)"
    return None


class Coefficients(ScaleBounds):
    """Graph coefficients ~ U(-s, s) per degree; ``gradient != 0`` tilts the tangent plane (0 or in [1e-3, 30]:
    :data:`MAX_GRADIENT`).  ``scale``, ``cubic_scale``, ``quartic_scale``: 0 (no such terms) or in [1e-3, 1e3],
    the shared bound of :class:`experiments.core.config.Coefficients`; measured for ``quartic_scale`` (shipped
    config, M = 1000, 5 seeds): G1 and G3 have order 2.00 up to 100, 2.02 .. 2.05 at 1e3 (the quartic terms
    dominate the coarsest rings), 2.53 .. 2.56 at 1e4, no order from 1e8 (the errors grow as r falls); NaN at 1e100
    (1e300: exit 1 after computing)."""

    gradient: Annotated[NonNegative, check(_gradient_range)] = 0.5
    scale: NonNegative = 1.0  #: quadratic
    cubic_scale: NonNegative = 1.0
    quartic_scale: NonNegative = 1.0


class Ring(Model):
    """``u_2 = a (cos theta, sin theta)``, ``a ~ U(low, high)``, ``theta ~ U(low, high)`` degrees."""

    a: Annotated[list[Float], check(_range_check)] = [0.6, 1.6]
    theta_deg: Annotated[list[Float], check(_theta_check)] = [50.0, 130.0]


class Config(Runner):
    """``configs/theorem41.yaml``."""

    M: Samples = 4000  #: random surfaces (each one ring per level)
    chunk: Chunk = 1000  #: surfaces per task
    levels: Levels = Levels(coarsest=0.25, n_levels=9)  #: ring scales r
    fit: Fit = Fit(n_finest=5)
    claimed_order: Positive = 2.0  #: the order Theorem 4.1 claims for G1 and G3
    order_tol: NonNegative = 0.2  #: 'the theorem holds' if G1, G3 have order >= claimed_order - order_tol
    schemes: Schemes = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max"]
    coefficients: Coefficients = Coefficients()
    ring: Ring = Ring()
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the lattice patches on which mesh-level schemes run


def _surface(cfg: Config) -> dict:
    """The per-degree scales of ``coefficients``: ``{gradient, quadratic, cubic, quartic}``."""
    co = cfg.coefficients
    return {
        "gradient": co.gradient,
        "quadratic": co.scale,
        "cubic": co.cubic_scale,
        "quartic": co.quartic_scale,
    }


def parallelogram_ring(a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The Theorem 4.1 parameter ring ``u_1..u_6`` (unit scale).

    Parameters
    ----------
    a, theta : (M,) float ndarray
        ``u_2 = a (cos theta, sin theta)``, ``0 < theta < pi``.

    Returns
    -------
    u : (M, 6, 2) float ndarray
        ``u_1 = (1, 0)``, ``u_2``, ``u_3 = u_2 - u_1``, ``u_{j+3} = -u_j``:
        counter-clockwise, and ``u_j = u_{j-1} + u_{j+1}`` for every j (cyclic).
    """
    u1 = np.broadcast_to(np.array([1.0, 0.0]), (a.size, 2))
    u2 = np.stack([a * np.cos(theta), a * np.sin(theta)], axis=-1)
    u3 = u2 - u1
    return np.stack([u1, u2, u3, -u1, -u2, -u3], axis=1)


def random_surfaces(rng: np.random.Generator, m: int, surface: dict) -> np.ndarray:
    """Random coefficients ``(M, 14)`` over :data:`MONOMIALS`, each ~ U(-s, s) by degree."""
    scale = {1: surface["gradient"], 2: surface["quadratic"], 3: surface["cubic"], 4: surface["quartic"]}
    s = np.array([scale[i + j] for i, j in MONOMIALS])
    return rng.uniform(-1.0, 1.0, size=(m, len(MONOMIALS))) * s


def graph_truth(coeffs: np.ndarray) -> dict:
    """Exact ``K`` and signed ``H`` at the origin of the graph, in the library's sign convention.

    The rings run counter-clockwise about ``+z`` and the graph's normal
    ``(-f_x, -f_y, 1) / |.|`` has a positive ``z`` component, so the ring's
    oriented normal is the graph's upward normal and ``H = -H_graph``.

    Parameters
    ----------
    coeffs : (M, 14) float ndarray, columns as :data:`experiments.core.patches.MONOMIALS`

    Returns
    -------
    dict with ``"K"``, ``"H"`` : (M,) float ndarrays
    """
    g = graph_curvature(coeffs)
    return {"K": g["K"], "H": -g["H"]}


#: How mesh-level schemes get their patches here (the report's words).
CONSTRUCTION = (
    "curvature.sampling.lattice_patch: the parallelogram lattice of basis r u_1, r u_2, whose one-ring is the "
    "Theorem 4.1 ring, lifted onto the same graph z = f(x, y)"
)


def patch_builder(coeffs: np.ndarray, u: np.ndarray, r: float, rings: np.ndarray | None = None):
    """``build(k) -> (V, F, centres)``: the parallelogram lattice of basis ``r u_1``, ``r u_2`` on ``z = f(x, y)``.

    Parameters
    ----------
    coeffs : (M, 14) float ndarray
    u : (M, 6, 2) float ndarray
        :func:`parallelogram_ring` (the lattice's one-ring, ``u_3 = u_2 - u_1``).
    r : float
    rings : (M, 6, 3) float ndarray, optional
        The one-rings, put in place verbatim (default: the lifted lattice points, the same values).
    """
    basis = r * u[:, :2]
    return lambda k: lattice_patch(basis, lambda x, y: graph_heights(coeffs, x, y), valence=6, rings=k,
                                   one_ring=rings, separate=True)


def surface_errors(n: int, levels: list, surface: dict, ring: dict, schemes: list, seed: int,
                   patch_rings: int = DEFAULT_PATCH_RINGS) -> dict:
    """One task: ``n`` random surfaces, every level; sums of |error| per level and scheme.

    ``schemes`` are the config's strings (names or ``package.module:function``);
    the results are keyed by the registered names.

    Returns
    -------
    dict with ``"sum"`` : {scheme: (L,)}, ``"count"`` : {scheme: (L,)} (finite values),
    ``"obtuse"`` : (L,) rings with an obtuse angle, ``"n"`` : int.
    """
    rng = np.random.default_rng(seed)
    coeffs = random_surfaces(rng, n, surface)
    a = rng.uniform(*ring["a"], size=n)
    theta = np.deg2rad(rng.uniform(*ring["theta_deg"], size=n))
    u = parallelogram_ring(a, theta)
    truth = exact_truths(schemes, graph_truth(coeffs))
    names = spec_names(schemes)
    out_sum = {s: np.zeros(len(levels)) for s in names}
    out_cnt = {s: np.zeros(len(levels), dtype=np.int64) for s in names}
    obtuse = np.zeros(len(levels), dtype=np.int64)
    for li, r in enumerate(levels):  # loop over levels only
        x, y = r * u[..., 0], r * u[..., 1]
        rings = np.stack([x, y, graph_heights(coeffs, x, y)], axis=-1)
        vals = evaluate_on_patches(rings, list(schemes) + ["area_voronoi", "area_mixed"],
                                   patch_builder(coeffs, u, r, rings), patch_rings)
        obtuse[li] = int(np.sum(vals["area_voronoi"] != vals["area_mixed"]))
        for s in names:
            err = np.abs(vals[s] - truth[s])
            ok = np.isfinite(err)
            out_sum[s][li] = err[ok].sum()
            out_cnt[s][li] = int(ok.sum())
    return {"sum": out_sum, "count": out_cnt, "obtuse": obtuse, "n": n}


def compute(cfg: Config) -> Outcome:
    """Observed order of every scheme at valence-6 parallelogram rings (Theorem 4.1)."""
    levels = sorted(set(level_values(cfg.levels).tolist()), reverse=True)
    if len(levels) < 2:
        raise ValueError("levels: need at least two distinct ring scales r")
    if cfg.fit.n_finest < 2:
        raise ValueError("fit.n_finest: a power-law fit needs at least 2 levels")
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    sizes = [cfg.chunk] * (cfg.M // cfg.chunk)
    if cfg.M % cfg.chunk:
        sizes.append(cfg.M % cfg.chunk)
    tasks = [dict(n=k, levels=levels, surface=_surface(cfg), ring=cfg.ring.model_dump(), schemes=specs,
                  patch_rings=cfg.patch_rings) for k in sizes]
    g = guard_rng(cfg.seed)
    g_coeffs = random_surfaces(g, GUARD_SAMPLES, _surface(cfg))
    g_u = parallelogram_ring(g.uniform(*cfg.ring.a, size=GUARD_SAMPLES),
                             np.deg2rad(g.uniform(*cfg.ring.theta_deg, size=GUARD_SAMPLES)))
    moved = ring_guard(specs, [patch_builder(g_coeffs, g_u, r) for r in (levels[0], levels[-1])], cfg.patch_rings,
                       where="theorem41")
    parts = run_tasks(
        surface_errors, tasks, seed=cfg.seed, n_jobs=cfg.n_jobs, backend=cfg.backend,
        scheduler=cfg.scheduler, desc="theorem41",
    )  # fmt: skip
    total = {s: sum(p["sum"][s] for p in parts) for s in schemes}
    count = {s: sum(p["count"][s] for p in parts) for s in schemes}
    obtuse = sum(p["obtuse"] for p in parts) / cfg.M
    mean_err = {s: np.where(count[s] > 0, total[s] / np.maximum(count[s], 1), np.nan) for s in schemes}
    r = np.array(levels)

    summary = pd.DataFrame(fit_rows(r, mean_err, cfg.fit.n_finest, cfg.fit.min_order))
    summary.insert(1, "n_surfaces", cfg.M)
    lv = pd.DataFrame({"r": r, "obtuse_fraction": obtuse, **{f"err_{s}": mean_err[s] for s in schemes}})

    findings = _findings(cfg, summary, lv, schemes) + patch_section(specs, cfg.patch_rings, moved, CONSTRUCTION)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv},
        figures={"theorem41.png": lambda p: _plot(p, lv, summary, schemes)},
        findings=findings,
        seeds={"master": cfg.seed, "tasks": derive_seeds(cfg.seed, len(tasks))},
        extra={"experiment": "theorem41"},
    )


def _findings(cfg: Config, summary, lv, schemes) -> str:
    by = summary.set_index("scheme")
    gs = [s for s in ("G1", "G3") if s in by.index]
    claim = " and ".join(f"{s} has order {fmt_order(by.loc[s, 'order'])}" for s in gs)
    claim += "".join(f" ({s} not run)" for s in ("G1", "G3") if s not in by.index) if gs else ""
    threshold = cfg.claimed_order - cfg.order_tol
    holds = bool(gs) and all(by.loc[s, "order"] >= threshold for s in gs)
    conv = [s for s in schemes if by.loc[s, "converges"]]
    nonconv = [s for s in schemes if not by.loc[s, "converges"]]
    surf = _surface(cfg)
    rmin = fmt(lv["r"].min())
    conv_txt = ", ".join(f"{s} (order {fmt_order(by.loc[s, 'order'])})" for s in conv) or "none"
    nonconv_txt = (
        ", ".join(
            f"{s} (mean error {fmt(by.loc[s, 'err_finest'])} at r = {rmin}, order {fmt_order(by.loc[s, 'order'])})"
            for s in nonconv
        )
        or "none"
    )
    lines = [
        "# Theorem 4.1: valence 6 under the parallelogram criterion",
        "",
        f"{cfg.M} random graph surfaces (gradient ~ U(+-{fmt(surf['gradient'])}), quadratic ~ "
        f"U(+-{fmt(surf['quadratic'])}), "
        f"cubic ~ U(+-{fmt(surf['cubic'])}), quartic ~ U(+-{fmt(surf['quartic'])})), each with its own parallelogram "
        "ring "
        f"(a ~ U{tuple(cfg.ring.a)}, theta ~ U{tuple(cfg.ring.theta_deg)} deg), r = {fmt(lv['r'].max())} "
        f".. {fmt(lv['r'].min())}; "
        f"orders fitted on the {cfg.fit.n_finest} finest levels; 'converges' means order >= "
        f"{fmt(cfg.fit.min_order)}.",
        "",
        (
            f"**Finding.** The theorem {'holds' if holds else 'does NOT hold'}: {claim} (claimed "
            f"{fmt(cfg.claimed_order)}; "
            if gs
            else "**Finding.** The theorem is not tested (neither G1 nor G3 is among the schemes; claimed "
                 f"{fmt(cfg.claimed_order)}; "
        )
        + f"'holds' means order >= claimed_order - order_tol = {fmt(cfg.claimed_order)} - {fmt(cfg.order_tol)} "
          f"= {fmt(threshold)}). "
        + f"Converging: {conv_txt}. Not converging: {nonconv_txt}.",
        "",
    ]  # fmt: skip
    if "G4_mixed" in by.index:
        g4m = by.loc["G4_mixed"]
        g4m_text = f"converges with order {fmt_order(g4m['order'])}" if g4m["converges"] else "does not converge"
        lines += [
            "G4_mixed differs from G4 only on rings with an obtuse angle; here "
            f"{fmt(100 * lv['obtuse_fraction'].iloc[-1])} % of the rings "
            "have one (at the finest r), yet G4_mixed "
            f"{g4m_text}: "
            "a parallelogram ring is (to first order) a lattice triangulation, whose six triangles are congruent to "
            "one triangle T; "
            "if T is obtuse, two of the six are obtuse at p (mixed area T/2 each) and four elsewhere (T/4 each), "
            "total 2T = A/3, "
            "the same as the Voronoi area, so the mixed area does not spoil the leading term.",
            "",
        ]
    if "G5" in by.index:
        g5 = by.loc["G5"]
        g5_text = (f"converges with order {fmt_order(g5['order'])}" if g5["converges"]
                   else f"does not converge: its mean error tends to {fmt(g5['err_finest'])}")
        lines += [
            f"G5 is built for regular vertices (equal edge lengths, equal angles); a parallelogram ring is neither, "
            f"and G5 {g5_text}.",
            "",
        ]
    lines += [
        "## Fitted orders",
        "",
        md_table(summary[["scheme", "converges", "order", "constant", "residual", "err_coarsest", "err_finest"]]),
        "",
        "## Mean |error| per level",
        "",
        md_table(lv),
    ]
    return "\n".join(lines)


def _plot(path, lv, summary, schemes):
    plt = mpl()
    fig, ax = plt.subplots(figsize=(7, 5))
    by = summary.set_index("scheme")
    sty = styles(schemes)
    for s in schemes:
        ax.loglog(lv["r"], lv[f"err_{s}"], sty[s]["marker"] + "-", ms=4, label=f"{s} (order {by.loc[s, 'order']:.2f})")
    r = lv["r"].to_numpy()
    ref = lv[[f"err_{s}" for s in schemes]].to_numpy()
    y0 = np.nanmin(ref[0]) if np.isfinite(ref[0]).any() else 1.0
    ax.loglog(r, y0 * (r / r[0]) ** 2, "k:", label="slope 2")
    ax.set_xlabel("r")
    ax.set_ylabel("mean |error| over surfaces")
    ax.set_title("valence 6, parallelogram criterion (Theorem 4.1)")
    ax.legend(fontsize=7)
    save_figure(fig, path)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("theorem41", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
