"""Regular vertices (Section 7, eq:lk) on patches with and without cubic terms, valences 3..10.

Table 1's set-up (``curvature.sampling.regular_rings``): ``z = a20 x^2 + a11 x y
+ a02 y^2`` (``quadratic``) or that plus random ``a30 x^3 + a21 x^2 y + a12 x y^2
+ a03 y^3`` (``cubic``), neighbours at projected angles ``2 pi (k-1)/n`` with
all ``|p_k| = eta``, ``l_1 -> 0``.  The curvatures at the origin do not depend
on the cubic terms.  The schemes are the config's ``schemes:`` (any registered
scheme, ring- or mesh-level), each compared with :meth:`curvature.Scheme.truth`
of :func:`curvature.sampling.ring_truth` (library sign: ``H = -(a20 + a02)``).

Question: Lemma 5.1 says ``H1`` converges *linearly* at regular vertices;
where does linear convergence appear?  Expectation (to be checked by the
data): on a pure quadratic patch ``z -> -z`` maps the patch ``a`` to ``-a``
with the same mesh up to reflection, so every error is even in ``eta`` and
converging schemes have order 2; cubic terms break the symmetry and give
order 1.

Outputs: ``summary.csv`` (surface, valence, scheme, converges, order,
constant, residual, err_finest), ``levels.csv`` (mean |error| per surface,
valence, level, scheme), ``cubic_orders.png``, ``cubic_errors.png``,
``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.cubic --config configs/cubic.yaml --out results/cubic``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import Field

import curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    Chunk,
    CubicCoefficients,
    Fit,
    Float,
    Levels,
    PatchRings,
    Runner,
    Samples,
    Schemes,
    Valences,
    level_values,
    nonempty,
)
from ..core.fitting import fit_rows
from ..core.outcome import Outcome, cli
from ..core.patch_eval import REGULAR_CONSTRUCTION, patch_section
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order, md_table
from ..core.runner import derive_seeds
from ..core.schemes import listed, spec_names
from ..core.sweep import run_study_sweep, sweep_levels, sweep_means, sweep_regular
from ..core.yamlfile import experiment_loader

SURFACES = ("quadratic", "cubic")


class Config(Runner):
    """``configs/cubic.yaml``."""

    M: Samples = 2000  #: random patches per surface kind
    chunk: Chunk = 500  #: patches per task
    valences: Valences = list(range(3, 11))
    levels: Levels = Levels()  #: l_1 = 2^-3 .. 2^-10
    fit: Fit = Fit(n_finest=5)
    linear_band: Annotated[list[Float], Field(min_length=2, max_length=2)] = [0.75, 1.25]  #: an order in it is linear
    schemes: Schemes = list(curvature.schemes.DEFAULT_SCHEMES)
    surfaces: nonempty(Literal[SURFACES]) = list(SURFACES)
    coefficients: CubicCoefficients = CubicCoefficients()
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the patches on which mesh-level schemes run (patch_eval)


def chunk_errors(
    n: int,
    kinds: list,
    valences: list,
    levels: list,
    schemes: list,
    qscale: float,
    cscale: float,
    seed: int,
    patch_rings: int = DEFAULT_PATCH_RINGS,
) -> dict:
    """One task: ``n`` random patches; sums of |error| for every kind, valence, level and scheme.

    The same quadratic coefficients serve both kinds (the cubic kind adds
    random cubic terms), so the two differ only by the cubic terms.  ``schemes``
    are the config's strings; results are keyed by the registered names.

    Returns
    -------
    dict ``kind ->`` :func:`experiments.core.sweep.sweep_regular` table (sums and counts per valence, level, scheme)
    """
    rng = np.random.default_rng(seed)
    a = rng.uniform(-qscale, qscale, size=(n, 3))
    c3 = rng.uniform(-cscale, cscale, size=(n, 4))
    return {kind: sweep_regular(valences, levels, schemes, {"coeffs": a, "cubic": c3 if kind == "cubic" else None},
                          patch_rings=patch_rings)
            for kind in kinds}


def compute(cfg: Config) -> Outcome:
    """Observed orders per valence and scheme at regular vertices, quadratic vs cubic patches."""
    levels = sweep_levels(cfg)
    band = cfg.linear_band
    if len(band) != 2 or not band[0] < band[1]:
        raise ValueError(f"linear_band: must be [low, high] with low < high, got {band!r}")
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    kinds = list(dict.fromkeys(cfg.surfaces))
    valences = sorted(set(cfg.valences))
    parts, moved, n_tasks = run_study_sweep(cfg, chunk_errors, specs, valences, levels, kinds, where="cubic",
                                   valences=valences)

    rows, lv_rows = [], []
    for kind in kinds:
        for nv in valences:
            eta, mean_err = sweep_means([p[kind] for p in parts], nv, schemes)
            for r in fit_rows(eta, mean_err, cfg.fit.n_finest, cfg.fit.min_order):
                rows.append({"surface": kind, "valence": nv, **r})
            for li, l1 in enumerate(levels):
                lv_rows.append(
                    {
                        "surface": kind,
                        "valence": nv,
                        "l1": l1,
                        "eta": eta[li],
                        **{f"err_{s}": mean_err[s][li] for s in schemes},
                    }
                )
    summary = pd.DataFrame(rows)
    summary["linear"] = summary["converges"] & summary["order"].between(band[0], band[1])
    cols = [
        "surface",
        "valence",
        "scheme",
        "converges",
        "order",
        "constant",
        "residual",
        "linear",
        "err_coarsest",
        "err_finest",
        "n_points",
    ]
    summary = summary[cols]
    lv = pd.DataFrame(lv_rows)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv},
        figures={
            "cubic_orders.png": lambda p: _plot_orders(p, summary, kinds, valences, schemes),
            "cubic_errors.png": lambda p: _plot_errors(p, lv, kinds, valences, schemes),
        },
        findings=_findings(cfg, summary, kinds, schemes, valences)
        + patch_section(specs, cfg.patch_rings, moved, REGULAR_CONSTRUCTION),
        seeds={"master": cfg.seed, "tasks": derive_seeds(cfg.seed, n_tasks)},
        extra={"experiment": "cubic"},
    )


def _cells(df) -> str:
    return ", ".join(f"{r.scheme}@{r.valence} ({fmt_order(r.order)})" for r in df.itertuples()) or "none"


def _findings(cfg: Config, summary, kinds, schemes, valences) -> str:
    band = cfg.linear_band
    lines = [
        "# Regular vertices with and without cubic terms",
        "",
        f"{cfg.M} random patches per kind (a ~ U(+-{fmt(cfg.coefficients.scale)})"
        + (f", cubic terms ~ U(+-{fmt(cfg.coefficients.cubic_scale)})" if "cubic" in kinds else "")
        + f"), valences {valences[0]}..{valences[-1]}, l1 = {fmt(max(level_values(cfg.levels)))} .. "
          f"{fmt(min(level_values(cfg.levels)))}; "
        f"orders fitted against eta on the {cfg.fit.n_finest} finest levels; 'converges' means order >= "
        f"{fmt(cfg.fit.min_order)}, "
        f"'linear' means converging with order in [{fmt(band[0])}, {fmt(band[1])}].",
        "",
    ]
    conv = summary[summary["converges"]]
    parts = []
    for kind in kinds:
        c = conv[conv["surface"] == kind]
        lin = c[c["linear"]]
        rest = c[~c["linear"]]
        parts.append(
            f"on {kind} patches {len(c)} of {int((summary['surface'] == kind).sum())} (scheme@valence) cells converge; "
            f"linear ones: {_cells(lin)}; the other {len(rest)} have orders "
            f"{fmt_order(rest['order'].min()) if len(rest) else 'nan'}.."
            f"{fmt_order(rest['order'].max()) if len(rest) else 'nan'}"
        )
    text = "; ".join(parts)
    lines += ["**Finding.** " + text[:1].upper() + text[1:] + ".", ""]
    if "cubic" in kinds:
        cc = conv[conv["surface"] == "cubic"]
        lin_n = sorted(set(cc[cc["linear"]]["valence"]))
        lines += [
            "So the expectation 'cubic terms give order 1 for H1 and for the converging G-schemes' holds only at "
            "valence(s) "
            f"{', '.join(map(str, lin_n)) or 'none'}; elsewhere the order stays 2. This matches a symmetry/scaling "
            "argument: the "
            "O(eta) error term is odd under z -> -z, hence linear in the cubic coefficients c; by scaling it is c "
            "times a "
            "polynomial of degree (d - 1) in the quadratic coefficients a, where d = 1 for H1 and d = 2 for G; the "
            "cubic form on "
            "the circle has angular harmonics 1 and 3 and the quadratic form 0 and 2, so H1's O(eta) term has "
            "harmonics 1, 3 and "
            "G's 1, 3, 5; a sum over n equally spaced directions keeps harmonic m only if n divides m. Hence linear "
            "terms survive "
            "for H1 only at n = 3 and for G (G5, and k_min/k_max through it) only at n = 3 or 5.",
            "",
            "Converging schemes per valence (cubic patches): "
            + "; ".join(f"n={nv}: {', '.join(cc[cc['valence'] == nv]['scheme']) or 'none'}" for nv in valences)
            + ".",
            "",
        ]
    if {"quadratic", "cubic"} <= set(kinds):
        q = summary[summary["surface"] == "quadratic"].set_index(["valence", "scheme"])
        cu = summary[summary["surface"] == "cubic"].set_index(["valence", "scheme"])
        both = q["converges"] & cu["converges"]
        drop = (q["order"] - cu["order"])[both]
        if len(drop):
            lines += [
                f"Where a scheme converges on both kinds ({int(both.sum())} cells) the cubic terms lower the order by "
                f"{fmt_order(drop.min())}..{fmt_order(drop.max())} (median {fmt_order(drop.median())}).",
                "",
            ]
        nc = ~q["converges"] & ~cu["converges"]
        rel = ((cu["err_finest"] - q["err_finest"]).abs() / q["err_finest"])[nc]
        if rel.notna().any():  # NaN everywhere (errors out of floating-point range): no sentence, not a crash
            worst = rel.idxmax()
            lines += [
                f"Non-converging cells ({int(nc.sum())}) have nearly the same limit error with or without cubic "
                "terms (the limit is "
                f"set by the quadratic part): median relative difference {fmt(rel.median())}, largest "
                f"{fmt(rel.max())} at "
                f"{worst[1]}@{worst[0]}.",
                "",
            ]
    lines += ["## Non-converging cells (mean |error| at the finest level)", ""]
    for kind in kinds:
        nc = summary[(summary["surface"] == kind) & ~summary["converges"]]
        lines.append(
            f"- {kind}: "
            + (", ".join(f"{r.scheme}@{r.valence} ({fmt(r.err_finest)})" for r in nc.itertuples()) or "none")
        )
    lines += ["", "## Orders (all cells)", ""]
    for kind in kinds:
        piv = (
            summary[summary["surface"] == kind]
            .pivot(index="valence", columns="scheme", values="order")[schemes]
            .reset_index()
        )
        lines += [f"### {kind}", "", md_table(piv, digits=3), ""]
    return "\n".join(lines)


def _plot_orders(path, summary, kinds, valences, schemes):
    plt = mpl()
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.5 * len(kinds), 4.5), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        d = summary[summary["surface"] == kind]
        order = d.pivot(index="valence", columns="scheme", values="order").loc[valences, schemes].to_numpy()
        conv = (
            d.pivot(index="valence", columns="scheme", values="converges")
            .loc[valences, schemes]
            .to_numpy()
            .astype(bool)
        )
        shown = np.where(conv, order, np.nan)
        im = ax.imshow(shown, vmin=0.0, vmax=2.5, cmap="viridis", aspect="auto")
        for i in range(len(valences)):
            for j in range(len(schemes)):
                txt = f"{order[i, j]:.2f}" if conv[i, j] else "x"
                ax.text(
                    j,
                    i,
                    txt,
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="w" if conv[i, j] and order[i, j] < 1.5 else "k",
                )
        ax.set_xticks(range(len(schemes)), schemes, rotation=45, fontsize=8)
        ax.set_yticks(range(len(valences)), valences)
        ax.set_ylabel("valence")
        ax.set_title(f"{kind} patches: observed order (x = no convergence)", fontsize=9)
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label="order")
    save_figure(fig, path, tight_layout=False, bbox_inches="tight")


def _plot_errors(path, lv, kinds, valences, schemes):
    """Error against eta per valence: G5 and H1 (those run), then every scheme that is not a built-in (else the first
    two)."""
    plt = mpl()
    shown = listed(["G5", "H1"], schemes) + [s for s in schemes if not curvature.get_scheme(s).builtin]
    shown = shown or schemes[:2]  # neither G5 nor H1 nor a plugin run: the first schemes
    fig, axes = plt.subplots(1, len(shown), figsize=(5.5 * max(len(shown), 1), 4.2), squeeze=False)
    styles = {"quadratic": "-", "cubic": "--"}
    cmap = plt.get_cmap("tab10")
    for ax, s in zip(axes[0], shown):
        for k, nv in enumerate(valences):
            for kind in kinds:
                d = lv[(lv["surface"] == kind) & (lv["valence"] == nv)]
                ax.loglog(
                    d["eta"],
                    d[f"err_{s}"],
                    styles[kind],
                    color=cmap(k % 10),
                    label=f"n={nv}" if kind == kinds[0] else None,
                )
        ax.set_xlabel("eta")
        ax.set_ylabel(f"mean |error| of {s}")
        ax.set_title(f"{s}: solid quadratic, dashed cubic", fontsize=9)
        ax.legend(fontsize=6, ncol=2)
    save_figure(fig, path)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("cubic", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
