r"""Borrelli et al.'s two-valence method: K and the principal curvatures from two regular rings.

At a regular vertex of valence ``n`` (Theorem 3 of [angular], used in the
proof of Theorem 5.2)

.. math:: 2\pi - \sum_i \gamma_i = A'_n G + B'_n (k_M^2 + k_m^2) + o(\eta^2),

.. math:: A'_n = \frac{2n - n\cos 2\theta - n\cos\theta}{16\sin\theta}\eta^2,\quad
          B'_n = \frac{n + \frac n2\cos 2\theta - \frac{3n}2\cos\theta}{16\sin\theta}\eta^2,
          \quad \theta = 2\pi/n.

Two regular rings of different valences ``n1 != n2`` (neither 4, where the
defect also depends on the principal directions) around the same point, at the
same ``eta`` (the same ``l_1``; ``eta = |p_1|`` does not depend on ``n``), give
two equations for ``G`` and ``S = k_M^2 + k_m^2``.  Then
``(k_1 + k_2)^2 = S + 2G`` and ``(k_1 - k_2)^2 = S - 2G`` (both clamped at 0)
give ``|H| = sqrt(S + 2G) / 2`` and ``k_max - k_min = sqrt(S - 2G)``.  The sign of
``H`` is not recoverable from angles (they are invariant under ``z -> -z``):
like ``H1``, the method is unsigned, and ``k_min``, ``k_max`` are oriented so that
the mean curvature is >= 0.

Compared with the config's ``schemes:`` (default ``G5``, ``H1`` and ``k_min``,
``k_max`` from ``G5`` and ``H1``; any registered scheme, ring- or mesh-level) on
each of the two rings at the same ``eta``, on quadratic and cubic patches: a
scheme ``s`` on the valence-``n`` ring is the method ``s@n``, compared on what it
estimates with :meth:`curvature.Scheme.truth` (library sign, ``H = -(a20 +
a02)``; ``|H|`` for unsigned schemes).  The two-valence method itself needs only
the angular defects, computed whatever the schemes.

Outputs: ``summary.csv`` (pair, surface, quantity, method, converges, order,
constant, residual, err_finest), ``levels.csv``, ``twomesh.png``,
``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.twomesh --config configs/twomesh.yaml --out results/twomesh``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pandas as pd

import curvature
from curvature.sampling import borrelli_coefficients, patch_curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    MAX_VALENCE,
    Chunk,
    CubicCoefficients,
    Fit,
    Levels,
    PatchRings,
    Runner,
    Samples,
    Schemes,
    check,
    level_values,
    nonempty,
)
from ..core.fitting import fit_rows
from ..core.outcome import Outcome, cli
from ..core.patch_eval import REGULAR_CONSTRUCTION, patch_section
from ..core.patches import unsigned_principal
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order, md_table
from ..core.runner import derive_seeds
from ..core.schemes import spec_names
from ..core.sweep import run_study_sweep, sweep_levels, sweep_means, sweep_regular
from ..core.yamlfile import experiment_loader

SURFACES = ("quadratic", "cubic")


def _pairs_check(pairs):
    if not pairs:
        return "must not be empty"
    for p in pairs:
        if len(p) != 2:
            return f"every pair must have two valences, {p!r} does not"
        if p[0] == p[1]:
            return f"the two valences of a pair must differ, {p!r} does not"
        if max(p) > MAX_VALENCE:
            return f"valences must be <= {MAX_VALENCE} (a bound on run time and memory), {p!r} is not"
        if min(p) < 3 or 4 in p:
            return f"valences must be >= 3 and not 4 (the defect depends on principal directions there), {p!r} is not"
        if abs(borrelli_det(*p)) < 1e-9:
            return f"the 2x2 system of {p!r} is singular"
    seen = set()
    for p in pairs:  # a pair given twice made its rows ambiguous in the summary (a pandas error, exit 2)
        key = tuple(p)
        if key in seen:
            return f"the pair {p!r} is listed twice"
        seen.add(key)
    return None


def borrelli_det(n1: int, n2: int) -> float:
    """Determinant ``A'_1 B'_2 - A'_2 B'_1`` (per eta^4) of the two-valence system."""
    a1, b1 = borrelli_coefficients(n1)
    a2, b2 = borrelli_coefficients(n2)
    return float(a1 * b2 - a2 * b1)


class Config(Runner):
    """``configs/twomesh.yaml``."""

    M: Samples = 2000  #: random patches per kind
    chunk: Chunk = 500  #: patches per task
    pairs: Annotated[nonempty(list[int]), check(_pairs_check)] = [
        [3, 5],
        [3, 7],
        [5, 6],
        [5, 7],
        [5, 8],
        [6, 8],
        [7, 9],
    ]
    levels: Levels = Levels()  #: l_1 (same eta for both rings)
    fit: Fit = Fit(n_finest=5)
    surfaces: nonempty(Literal[SURFACES]) = list(SURFACES)
    schemes: Schemes = ["G5", "H1", "k_min", "k_max"]  #: one-ring schemes compared on each ring
    coefficients: CubicCoefficients = CubicCoefficients()
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the patches on which mesh-level schemes run (patch_eval)


def two_valence_curvature(defect1, defect2, eta2, n1: int, n2: int) -> dict:
    """Solve Borrelli's expansion at two valences for ``G`` and ``S = k_M^2 + k_m^2``.

    Parameters
    ----------
    defect1, defect2 : (M,) float ndarray
        Angular defects of the valence-``n1`` and valence-``n2`` rings.
    eta2 : (M,) float ndarray
        ``eta^2`` (common to both rings).
    n1, n2 : int
        Different valences, neither 4.

    Returns
    -------
    dict of (M,) float ndarrays
        ``"K"``, ``"S"``, ``"H"`` (unsigned, ``sqrt(max(S + 2K, 0)) / 2``),
        ``"k_min"``, ``"k_max"`` (``H -/+ sqrt(max(S - 2K, 0)) / 2``).
    """
    a1, b1 = borrelli_coefficients(n1)
    a2, b2 = borrelli_coefficients(n2)
    det = a1 * b2 - a2 * b1
    if abs(det) < 1e-12:
        raise ValueError(f"valences ({n1}, {n2}): the two-valence system is singular")
    r1, r2 = defect1 / eta2, defect2 / eta2
    k = (r1 * b2 - r2 * b1) / det
    s = (a1 * r2 - a2 * r1) / det
    h = 0.5 * np.sqrt(np.maximum(s + 2.0 * k, 0.0))
    d = 0.5 * np.sqrt(np.maximum(s - 2.0 * k, 0.0))
    return {"K": k, "S": s, "H": h, "k_min": h - d, "k_max": h + d}


QUANTITIES = ("K", "H", "k_min", "k_max")


def chunk_errors(n: int, kinds: list, pairs: list, levels: list, schemes: list, qscale: float, cscale: float,
                 seed: int, patch_rings: int = DEFAULT_PATCH_RINGS) -> dict:
    """One task: ``n`` random patches; :func:`experiments.core.sweep.sweep_regular` over the pairs' valences.

    ``schemes`` are the config's strings: their rows (per valence, quantity =
    registered name) are the methods ``s@n``; the two-valence method's rows
    (valence 0) are the quantities ``"twomesh:n1-n2:q"``, ``q`` in K, H,
    k_min, k_max, compared with the unsigned truths.

    Returns
    -------
    dict ``kind ->`` sweep table
    """
    rng = np.random.default_rng(seed)
    a = rng.uniform(-qscale, qscale, size=(n, 3))
    c3 = rng.uniform(-cscale, cscale, size=(n, 4))
    ex = patch_curvature(a)
    kmin, kmax = unsigned_principal(ex["H"], ex["k_min"], ex["k_max"])
    truth = {"K": ex["K"], "H": np.abs(ex["H"]), "k_min": kmin, "k_max": kmax}  # of the (unsigned) two-valence method
    valences = sorted({v for p in pairs for v in p})

    def method(rings, vals):
        defect = {nv: curvature.ring_curvature(r, "defect", n_threads=1) for nv, r in rings.items()}
        eta2 = (rings[valences[0]][:, 0] ** 2).sum(axis=1)  # eta = |p_1| does not depend on the valence
        out = {}
        for n1, n2 in pairs:
            for q, v in two_valence_curvature(defect[n1], defect[n2], eta2, n1, n2).items():
                if q in truth:  # S = k_M^2 + k_m^2 has no truth here
                    out[f"twomesh:{n1}-{n2}:{q}"] = (v, truth[q])
        return out

    return {kind: sweep_regular(valences, levels, schemes, {"coeffs": a, "cubic": c3 if kind == "cubic" else None},
                                combine=method, patch_rings=patch_rings) for kind in kinds}


def compute(cfg: Config) -> Outcome:
    """Errors and orders of the two-valence method against G5 at the same eta."""
    levels = sweep_levels(cfg)
    pairs = [tuple(p) for p in cfg.pairs]
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    kinds = list(dict.fromkeys(cfg.surfaces))
    valences = sorted({v for p in pairs for v in p})
    parts, moved, n_tasks = run_study_sweep(cfg, chunk_errors, specs, valences, levels, kinds, where="twomesh",
                                            pairs=pairs)
    estimates = {name: curvature.get_scheme(sp).estimates for name, sp in zip(schemes, specs)}
    rows, lv_rows = [], []
    for kind in kinds:
        tabs = [p[kind] for p in parts]
        eta, per_valence = None, {}
        for nv in valences:
            e, per_valence[nv] = sweep_means(tabs, nv, schemes)
            eta = e if eta is None else eta  # the first valence's, as every valence has the same eta
        _, two = sweep_means(tabs, 0)
        keys = []
        for n1, n2 in pairs:
            keys += [(n1, n2, "twomesh", q, two[f"twomesh:{n1}-{n2}:{q}"]) for q in QUANTITIES
                     if f"twomesh:{n1}-{n2}:{q}" in two]
            keys += [
                (n1, n2, f"{name}@{nv}", estimates[name], per_valence[nv][name]) for nv in (n1, n2) for name in schemes
            ]
        for n1, n2, label, q, err in keys:
            (r,) = fit_rows(eta, {label: err}, cfg.fit.n_finest, cfg.fit.min_order)
            rows.append(
                {
                    "pair": f"{n1}-{n2}",
                    "n1": n1,
                    "n2": n2,
                    "surface": kind,
                    "quantity": q,
                    "method": label,
                    **{k: v for k, v in r.items() if k != "scheme"},
                }
            )
            for li in range(len(levels)):
                lv_rows.append(
                    {
                        "pair": f"{n1}-{n2}",
                        "surface": kind,
                        "quantity": q,
                        "method": label,
                        "l1": levels[li],
                        "eta": eta[li],
                        "err": err[li],
                    }
                )
    summary = pd.DataFrame(rows)
    summary["det"] = [borrelli_det(a, b) for a, b in zip(summary["n1"], summary["n2"])]
    summary = summary[
        [
            "pair",
            "surface",
            "quantity",
            "method",
            "converges",
            "order",
            "constant",
            "residual",
            "err_coarsest",
            "err_finest",
            "n_points",
            "det",
        ]
    ]
    lv = pd.DataFrame(lv_rows)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv},
        figures={"twomesh.png": lambda p: _plot(p, lv, pairs, kinds, schemes)},
        findings=_findings(cfg, summary, pairs, kinds, schemes)
        + patch_section(specs, cfg.patch_rings, moved, REGULAR_CONSTRUCTION),
        seeds={"master": cfg.seed, "tasks": derive_seeds(cfg.seed, n_tasks)},
        extra={
            "experiment": "twomesh",
            "borrelli": {
                str(n): list(map(float, borrelli_coefficients(n))) for n in sorted({v for p in pairs for v in p})
            },
        },
    )


def _k_schemes(schemes) -> list:
    """The schemes of K among `schemes` (registered names), in order."""
    return [s for s in schemes if curvature.get_scheme(s).estimates == "K"]


def _findings(cfg: Config, summary, pairs, kinds, schemes) -> str:
    k_schemes = _k_schemes(schemes)
    k_txt = ", ".join(k_schemes) or "none run"
    lines = [
        "# Two regular rings of different valences (Borrelli et al.'s expansion)",
        "",
        f"{cfg.M} random patches per kind (a ~ U(+-{fmt(cfg.coefficients.scale)})"
        + (f", cubic ~ U(+-{fmt(cfg.coefficients.cubic_scale)})" if "cubic" in kinds else "")
        + f"), pairs {', '.join(f'{a}-{b}' for a, b in pairs)}, l1 = {fmt(max(level_values(cfg.levels)))} .. "
          f"{fmt(min(level_values(cfg.levels)))}, "
        f"orders on the {cfg.fit.n_finest} finest levels; s@n is the one-ring scheme s on the valence-n ring "
        "at the same "
        f"eta (schemes {', '.join(schemes)}); "
        "H and the principal curvatures are unsigned (oriented so that H >= 0).",
        "",
    ]
    for kind in kinds:
        d = summary[(summary["surface"] == kind)]
        tk = d[(d["method"] == "twomesh") & (d["quantity"] == "K")].set_index("pair")
        tm = d[(d["method"] == "twomesh") & (d["quantity"].isin(["k_min", "k_max"]))]
        g5 = d[(d["quantity"] == "K") & (d["method"] != "twomesh")]
        g5c = g5[g5["converges"]]
        better, ratio = [], []
        for pr in tk.index:
            g = g5c[g5c["pair"] == pr]
            if len(g):
                better.append(tk.loc[pr, "err_finest"] < g["err_finest"].min())
                ratio.append(tk.loc[pr, "err_finest"] / g["err_finest"].min())
        lin = tk[tk["converges"] & (tk["order"] < 1.5)]
        lines += [
            f"**{kind} patches.** The two-valence K converges for "
            f"{int(tk['converges'].sum())} of {len(tk)} pairs, orders "
            f"{fmt_order(tk['order'].min())}..{fmt_order(tk['order'].max())}; "
            f"finest-level mean |error| {fmt(tk['err_finest'].min())}..{fmt(tk['err_finest'].max())}; "
            f"its k_min/k_max converge with orders {fmt_order(tm['order'].min())}..{fmt_order(tm['order'].max())}. "
            f"One-ring schemes of K ({k_txt}) on the same rings: orders of the converging ones "
            f"{fmt_order(g5c['order'].min()) if len(g5c) else 'nan'}.."
            f"{fmt_order(g5c['order'].max()) if len(g5c) else 'nan'}; not converging: "
            + (", ".join(sorted(set(g5[~g5["converges"]]["method"]))) or "none")
            + ". Against the best converging one-ring K of each pair, the two-valence K is more accurate at the "
              "finest level for "
            f"{sum(better)} of {len(better)} pairs (error ratio two-valence / best one-ring: median "
            f"{fmt(np.median(ratio)) if ratio else 'nan'}, "
            f"range {fmt(min(ratio)) if ratio else 'nan'}..{fmt(max(ratio)) if ratio else 'nan'}). "
            f"Pairs with a linear K: {', '.join(lin.index) or 'none'}.",
            "",
        ]
        piv = d[d["quantity"] == "K"][["pair", "method", "order", "err_finest"]]
        lines += [f"### {kind}: K", "", md_table(piv), ""]
        piv = d[(d["method"] == "twomesh") & (d["quantity"] != "K")][["pair", "quantity", "order", "err_finest"]]
        lines += [f"### {kind}: two-valence H, k_min, k_max", "", md_table(piv), ""]
    lines += [
        "Notes. With valence 6 in a pair, B'_6 = 0 and K comes from the valence-6 defect alone (K = defect_6 / A'_6, "
        "the "
        "classical G1/G4 at a regular hexagon), while S needs the other ring. On cubic patches the defect of a "
        "valence-3 or "
        "valence-5 ring has an O(eta) term (see the cubic experiment), which enters K unless the pair contains 6, "
        "and enters S "
        "(hence H, k_min, k_max) for every pair containing 3 or 5. H, k_min and k_max come through square roots of "
        "S + 2K = (k1 + k2)^2 and S - 2K = (k1 - k2)^2; near H = 0 or near umbilics an O(eta^p) error there becomes "
        "O(eta^(p/2)), which is why their mean-error orders sit a little below those of K. A valence-3 ring, useless "
        "alone "
        "(see valence3), is a valid partner: the pair (3, n) determines K.",
    ]
    return "\n".join(lines)


def _plot(path, lv, pairs, kinds, schemes):
    """Two-valence K (solid) against the first one-ring scheme of K (dotted; G5 by default) per pair."""
    plt = mpl()
    k_schemes = _k_schemes(schemes)
    ref = k_schemes[0] if k_schemes else None
    fig, axes = plt.subplots(1, len(kinds), figsize=(6.5 * len(kinds), 4.8), squeeze=False)
    cmap = plt.get_cmap("tab10")
    for ax, kind in zip(axes[0], kinds):
        for j, (n1, n2) in enumerate(pairs):
            pr = f"{n1}-{n2}"
            d = lv[(lv["surface"] == kind) & (lv["pair"] == pr) & (lv["quantity"] == "K")]
            t = d[d["method"] == "twomesh"]
            ax.loglog(t["eta"], t["err"], "-", color=cmap(j % 10), label=f"two-valence {pr}")
            if ref is not None:
                g = d[d["method"] == f"{ref}@{max(n1, n2)}"]
                ax.loglog(g["eta"], g["err"], ":", color=cmap(j % 10), label=f"{ref}@{max(n1, n2)}")
        ax.set_xlabel("eta")
        ax.set_ylabel("mean |K error|")
        ax.set_title(f"{kind} patches: two-valence K (solid)" + (f" vs {ref} (dotted)" if ref else ""), fontsize=9)
        ax.legend(fontsize=6, ncol=2)
    save_figure(fig, path)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("twomesh", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
