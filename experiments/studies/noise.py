"""Normal noise of size sigma = c eta^p: which schemes still converge?

Every vertex is displaced along the surface normal by ``sigma * xi`` with
``xi ~ N(0, 1)`` independent per vertex and ``sigma = c * eta^p``,
``p in {1, 2, 3}``.  Heuristic: the angular defect is ``O(eta^2) K``; it is
an even function of the vertices' heights over the tangent plane (heights
``O(kappa eta^2)``), so a displacement ``sigma`` changes it by
``O(kappa sigma) + O(sigma^2 / eta^2)``; divided by the ``O(eta^2)`` area,
the error of a defect-based scheme is
``O(kappa sigma / eta^2 + sigma^2 / eta^4)``, i.e. order
``min(p - 2, 2 p - 4)`` in ``eta``.  H1's numerator ``sum w_i (p_i - p)`` is
linear in the normal displacements, so its error is ``O(sigma / eta^2)``,
order ``p - 2``; we predict ``p - 2`` for every scheme of ``H``, ``k_min`` or
``k_max`` (the principal curvatures carry H's error, and K's through a square
root) and ``min(p - 2, 2 p - 4)`` for every scheme of ``K``.  Hence ``p = 1`` should destroy convergence (``eta^-2``
for G1-G5, ``eta^-1`` for H1), ``p = 2`` leave an ``O(1)`` error (linear in
``c`` for small ``c``, quadratic for large) and ``p = 3`` keep an ``O(eta)``
error.  The predicted order is the minimum of that and the noiseless order
(0 for a scheme that does not converge without noise).

Two settings:

* ``regular``: the paper's regular vertex (Section 7, :func:`curvature.sampling.regular_rings`)
  on random quadratic patches ``z = a20 x^2 + a11 x y + a02 y^2``, valences
  from the config (6 and 7: every scheme converges at 6; only G5 and H1 at 7);
  the ring vertices are displaced along the patch normal
  ``(-f_x, -f_y, 1) / |.|`` and (optionally) the centre along ``+z``.
  Error: mean over the patches of ``|G - K|`` (Table 1's epsilon).
* ``sphere``: random unit spheres (Table 2's meshes,
  :func:`curvature.generate.random_sphere`), vertices displaced radially.
  Error: mean over the vertices of ``|G - 1|``.

The same patches, meshes and standard normal draws ``xi`` are used for every
``(p, c)`` (common random numbers), so ``sigma = 0`` reproduces the noiseless
errors exactly.  The schemes are the config's ``schemes:`` (any registered
scheme, ring- or mesh-level), each compared with :meth:`curvature.Scheme.truth`
(``|H|`` for unsigned schemes such as H1; the library's sign: ``H = -(a20 +
a02)`` at the regular vertex, ``H = 1`` on the outward unit sphere).

Outputs (``results/noise``): ``summary.csv`` (setting, p, c, scheme, order,
limit, converges, ...), ``levels.csv`` (error per level), ``noise.png``,
``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.noise --config configs/noise.yaml --out results/noise``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import model_validator

import curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    Coefficients,
    Fit,
    Levels,
    Model,
    NonNegative,
    PatchRings,
    Positive,
    Runner,
    Samples,
    Schemes,
    Sizes,
    Trials,
    Valences,
    check,
    level_values,
    nonempty,
)
from ..core.fitting import converges, fit_power_law
from ..core.outcome import Outcome, cli
from ..core.patch_eval import (
    GUARD_SAMPLES,
    REGULAR_CONSTRUCTION,
    guard_rng,
    patch_section,
    regular_guard,
)
from ..core.plots import mpl, save_figure
from ..core.random_spheres import sphere_edge_length
from ..core.report import fmt, md_table
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import spec_names, styles
from ..core.yamlfile import experiment_loader
from .noise_sampling import noise_cases, regular_errors, sphere_errors

SETTINGS = ("regular", "sphere")

#: ``sigma = c eta^p`` may be at most ``MAX_NOISE`` edge lengths ``eta`` on the coarsest mesh of every setting
#: (:func:`noise_check`; for ``p >= 2`` the coarsest mesh, largest ``eta``, is the worst, for ``p = 1`` every mesh
#: is alike: ``sigma / eta = c``).  The heuristic above expands the scheme values in ``sigma / eta``; a vertex
#: moved by more than an edge length is no perturbation of the mesh (its triangles fold), and the summary is
#: finite but meaningless (``c: [1e300]`` gave exit 0).  Measured (this config with M = 500 and spheres up to
#: N = 5000; the fraction of the regular vertex's cases, scheme x valence, agreeing with the predicted order):
#: p = 1: all at c = 0.05 and 0.5, 0.6 - 1.0 for c = 1 .. 16, 0.4 - 0.6 at 64, none at 1e3; p = 2: all up to
#: c = 16 (sigma = 2 eta at the coarsest level), 0.2 - 0.4 at 64, none at 1e3.  So p = 1 reaches c = 1, p = 2 c = 8.
MAX_NOISE = 1.0


def noise_check(cs, powers, eta: float, mesh: str) -> str | None:
    """The problem (one line, no key) if some ``sigma = c eta^p`` exceeds :data:`MAX_NOISE` edge lengths.

    Parameters
    ----------
    cs, powers : sequences of float, int
        The amplitudes ``c`` and powers ``p``.
    eta : float
        The edge length of the coarsest mesh.
    mesh : str
        What that mesh is, for the message (``"regular.levels.coarsest = 0.125"``).
    """
    c, p = max(cs), max(powers, key=lambda q: eta ** (q - 1))
    if c * eta ** (p - 1) > MAX_NOISE:
        return (f"{c:.3g} gives sigma = c eta^p = {c * eta ** (p - 1):.3g} eta at p = {p} on the coarsest mesh "
                f"(eta ~ {eta:.3g}: {mesh}), more than {MAX_NOISE:g} edge length, where the noise is no perturbation "
                "(see noise.MAX_NOISE)")
    return None


def _powers_check(xs):
    if not xs:
        return "must not be empty"
    bad = [x for x in xs if x not in (1, 2, 3)]
    return f"every power must be 1, 2 or 3, {bad[0]!r} is not" if bad else None


class Regular(Model):
    """Regular vertices: ``M`` random patches per valence, ``a ~ U(-scale, scale)``."""

    valences: Valences = [6, 7]
    M: Samples = 2000
    coefficients: Coefficients = Coefficients()
    levels: Levels = Levels()  #: l_1 of eq:lk
    displace_centre: bool = True  #: also displace the centre vertex
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the noisy patches on which mesh-level schemes run


class Sphere(Model):
    """Random spheres of ``N`` vertices, ``trials`` per N."""

    N: Sizes = [500, 1000, 2000, 5000, 10000, 20000]
    trials: Trials = 2


class NoiseFit(Fit):
    """``converges`` if order >= min_order, diverges if <= -min_order; agrees with the prediction within agree_tol."""

    min_order: NonNegative = 0.3
    agree_tol: NonNegative = 0.35


class Config(Runner):
    """``configs/noise.yaml``."""

    settings: nonempty(Literal[SETTINGS]) = list(SETTINGS)  #: regular vertex and/or sphere
    powers: Annotated[nonempty(int), check(_powers_check)] = [1, 2, 3]  #: p in sigma = c eta^p
    c: nonempty(Positive) = [
        0.05,
        0.5,
    ]  #: c in sigma = c eta^p; sigma <= one edge length on the coarsest mesh (MAX_NOISE)
    schemes: Schemes = ["G1", "G2", "G4", "G5", "H1"]
    regular: Regular = Regular()
    sphere: Sphere = Sphere()
    fit: NoiseFit = NoiseFit()

    @model_validator(mode="after")
    def _noise(self):
        meshes = {
            "regular": (self.regular.levels.coarsest, f"regular.levels.coarsest = {self.regular.levels.coarsest:g}"),
            "sphere": (sphere_edge_length(min(self.sphere.N)), f"sphere.N = {min(self.sphere.N)}"),
        }
        for setting in dict.fromkeys(self.settings):
            if msg := noise_check(self.c, self.powers, *meshes[setting]):
                raise ValueError(f"c: {msg}")
        return self


def predicted_noise_order(scheme: str, p: int) -> float:
    """Order in ``eta`` of the noise-induced error: ``min(p - 2, 2 p - 4)`` for a scheme of K, else ``p - 2``.

    `scheme` is a registered name (or ``package.module:function``); what it
    estimates decides (H1, H1_signed, k_min, ...: ``p - 2``).
    """
    return float(min(p - 2, 2 * p - 4)) if curvature.get_scheme(scheme).estimates == "K" else float(p - 2)


def _behaviour(order: float, conv: float, noiseless_order: float) -> str:
    """'diverges', 'bounded', 'converges' or 'to noiseless limit' (shrinking towards a non-zero noiseless error)."""
    if not np.isfinite(order):
        return "undefined"
    if order <= -conv:
        return "diverges"
    if order < conv:
        return "bounded"
    return "converges" if converges(noiseless_order, conv) else "to noiseless limit"


def compute(cfg: Config) -> Outcome:
    """Errors of the schemes under normal noise sigma = c eta^p, regular vertices and random spheres."""
    settings = list(dict.fromkeys(cfg.settings))
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    cases = noise_cases(sorted(set(cfg.powers)), sorted(set(cfg.c)))
    reg, sph = cfg.regular, cfg.sphere
    l1 = sorted(set(level_values(reg.levels).tolist()), reverse=True)
    Ns = sorted(set(sph.N))
    if "regular" in settings and len(l1) < 2:
        raise ValueError("regular.l1: need at least two levels to fit convergence orders")
    if "sphere" in settings and len(Ns) < 2:
        raise ValueError("sphere.N: need at least two vertex counts to fit convergence orders")

    tasks, kinds = [], []
    moved = {}
    if "regular" in settings:
        g = guard_rng(cfg.seed)
        g_a = g.uniform(-reg.coefficients.scale, reg.coefficients.scale, (GUARD_SAMPLES, 3))
        moved = regular_guard(specs, list(dict.fromkeys(reg.valences)), l1, reg.patch_rings, g_a,
                              where="noise")
        for n in dict.fromkeys(reg.valences):
            tasks.append({"n": n, "M": reg.M, "coeff_range": reg.coefficients.scale, "l1": l1, "cases": cases,
                          "schemes": specs, "displace_centre": reg.displace_centre,
                          "patch_rings": reg.patch_rings})
            kinds.append("regular")
    if "sphere" in settings:
        for N in Ns:
            for t in range(sph.trials):
                tasks.append({"N": N, "trial": t, "cases": cases, "schemes": specs})
                kinds.append("sphere")
    seeds = derive_seeds(cfg.seed, len(tasks))
    for t, s in zip(tasks, seeds):
        t["seed"] = s
    # one runner call per kind (different functions); seeds fixed above per task index
    results = []
    for kind, func in (("regular", regular_errors), ("sphere", sphere_errors)):
        sub = [t for t, k in zip(tasks, kinds) if k == kind]
        if sub:
            for r in run_tasks(func, sub, n_jobs=cfg.n_jobs, backend=cfg.backend, scheduler=cfg.scheduler,
                               desc=f"noise/{kind}"):
                results.extend(r)
    raw = pd.DataFrame(results)
    # sphere: pool the trials of each N (mean of the per-mesh means; every mesh has N vertices)
    sph_rows = raw[raw.setting == "sphere"]
    if len(sph_rows):
        pooled = (sph_rows.groupby(["setting", "N", "p", "c", "scheme"], as_index=False)
                  .agg(eta=("eta", "mean"), sigma_mean=("sigma_mean", "mean"), mean=("mean", "mean"),
                       median=("median", "mean"), n_undefined=("n_undefined", "sum"), n_samples=("n_samples", "sum")))
        pooled["level"] = pooled.groupby(["p", "c", "scheme"]).cumcount()
        levels = pd.concat([raw[raw.setting != "sphere"], pooled.drop(columns="N")], ignore_index=True)
    else:
        levels = raw
    levels = levels[["setting", "level", "eta", "p", "c", "sigma_mean", "scheme", "mean", "median", "n_undefined",
                     "n_samples"]]

    nf, conv, tol = cfg.fit.n_finest, cfg.fit.min_order, cfg.fit.agree_tol
    rows = []
    for (setting, scheme), g0 in levels.groupby(["setting", "scheme"], sort=False):
        base = g0[g0.p == 0].sort_values("eta")
        base_fit = fit_power_law(base["eta"], base["mean"], nf)
        for (p, c), g in g0.groupby(["p", "c"], sort=True):
            g = g.sort_values("eta")
            fit = fit_power_law(g["eta"], g["mean"], nf)
            fit_med = fit_power_law(g["eta"], g["median"], nf)
            noiseless = max(base_fit.order, 0.0) if np.isfinite(base_fit.order) else np.nan
            if np.isfinite(noiseless) and noiseless < conv:
                noiseless = 0.0  # a non-convergent scheme stays non-convergent
            predicted = noiseless if p == 0 else min(predicted_noise_order(scheme, int(p)), noiseless)
            rows.append({"setting": setting, "p": int(p), "c": float(c), "scheme": scheme,
                         "order": fit.order, "order_median": fit_med.order, "residual": fit.residual,
                         "limit": float(g["mean"].iloc[0]), "err_coarsest": float(g["mean"].iloc[-1]),
                         "eta_finest": float(g["eta"].iloc[0]), "eta_coarsest": float(g["eta"].iloc[-1]),
                         "noiseless_order": base_fit.order, "predicted_order": predicted,
                         "agrees": bool(np.isfinite(fit.order) and abs(fit.order - predicted) <= tol),
                         "behaviour": _behaviour(fit.order, conv, base_fit.order),
                         "converges": _behaviour(fit.order, conv, base_fit.order) == "converges",
                         "n_undefined": int(g["n_undefined"].sum())})
    summary = pd.DataFrame(rows)
    findings = _findings(cfg, summary, levels, schemes)
    if "regular" in settings:
        findings += patch_section(specs, reg.patch_rings, moved, REGULAR_CONSTRUCTION + "; every vertex "
                                  "displaced along the normal by the same law as the ring's, sigma xi with its own "
                                  "xi; the guard runs on the noise-free patches")
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": levels},
        figures={"noise.png": lambda path: _plot(path, levels, schemes, cases)},
        findings=findings,
        seeds={
            "master": cfg.seed,
            "per_task": [{k: t[k] for k in ("n", "N", "trial", "seed") if k in t} for t in tasks],
        },
    )


def _plot(path, levels, schemes, cases):
    plt = mpl()
    from matplotlib.ticker import NullFormatter

    settings = list(dict.fromkeys(levels["setting"]))
    powers = sorted({p for p, _ in cases if p > 0})
    cs = sorted({c for p, c in cases if p > 0})
    colours = {s: st["color"] for s, st in styles(schemes).items()}
    styles_c = ["-", "--", "-.", ":"]
    fig, axs = plt.subplots(len(settings), len(powers), figsize=(4.3 * len(powers), 3.4 * len(settings)), squeeze=False)
    for i, st in enumerate(settings):
        for j, p in enumerate(powers):
            ax = axs[i, j]
            for s in schemes:
                g = levels[(levels.setting == st) & (levels.scheme == s)]
                b = g[g.p == 0].sort_values("eta")
                ax.loglog(b["eta"], b["mean"], color=colours[s], lw=0.8, alpha=0.45, marker=".", ms=2)
                for k, c in enumerate(cs):
                    h = g[(g.p == p) & (g.c == c)].sort_values("eta")
                    ax.loglog(h["eta"], h["mean"], styles_c[k % 4], color=colours[s], marker="o", ms=2.5,
                              label=s if k == 0 else None)
            ax.set_title(f"{st}, sigma = c eta^{p}")
            ax.set_xlabel("eta")
            ax.set_ylabel("mean |G - K|")
            ax.grid(True, which="both", alpha=0.3)
            ax.xaxis.set_minor_formatter(NullFormatter())
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="lower center",
        ncol=len(schemes),
        fontsize=8,
        title="thin lines: noiseless; " + ", ".join(f"'{styles_c[k % 4]}' c = {fmt(c)}" for k, c in enumerate(cs)),
        title_fontsize=8,
    )
    fig.suptitle("Errors under normal noise sigma = c eta^p")
    save_figure(fig, path, tight_layout={"rect": (0, 0.06, 1, 1)})


def _findings(cfg: Config, summary, levels, schemes) -> str:
    conv = cfg.fit.min_order
    settings = list(dict.fromkeys(summary["setting"]))
    powers = sorted(p for p in summary["p"].unique() if p > 0)
    cs = sorted(summary[summary.p > 0]["c"].unique())

    def row(st, p, c, s):
        r = summary[(summary.setting == st) & (summary.p == p) & (summary.c == c) & (summary.scheme == s)]
        return r.iloc[0]

    def conv_list(st, p, c):
        return [s for s in schemes if row(st, p, c, s)["converges"]]

    k_schemes = [s for s in schemes if curvature.get_scheme(s).estimates == "K"]
    n_agree = int(summary[summary.p > 0]["agrees"].sum())
    n_total = int((summary.p > 0).sum())
    noisy = summary[summary.p > 0]
    lines = [
        "# Normal noise sigma = c eta^p",
        "",
        f"Settings: {', '.join(settings)}; p in {{{', '.join(map(str, powers))}}}, c in "
        f"{{{', '.join(fmt(c) for c in cs)}}}; "
        f"schemes {', '.join(schemes)}. Error: mean |G - K| per level (each scheme against its own truth: K, or |H| "
        f"for an unsigned mean curvature such as H1); orders are least-squares slopes "
        f"of log(error) against log(eta) over the {cfg.fit.n_finest} finest levels; 'converges' means order >= "
        f"{fmt(conv)} for a scheme that also converges without noise ('to noiseless limit' if it does not), 'diverges' "
        f"order <= -{fmt(conv)}, else 'bounded'. Predicted order: min(p - 2, 2p - 4) for schemes of K (defect change "
        "kappa sigma + sigma^2 / eta^2 over an eta^2 area), p - 2 for schemes of H (H1) and of principal curvatures, "
        "capped by the noiseless order "
        "(0 where the scheme does not converge without noise).",
        "",
    ]
    head = []
    for p in powers:
        g = noisy[noisy.p == p]
        conv_by = []
        for st in settings:
            for c in cs:
                cl = conv_list(st, p, c)
                conv_by.append(f"{st} c={fmt(c)}: {', '.join(cl) if cl else 'none'}")
        of_k = g.scheme.isin(k_schemes)
        gg, hh = g[of_k], g[~of_k]
        rng_txt = (f"orders of K schemes in [{fmt(gg.order.min(), 2)}, {fmt(gg.order.max(), 2)}]" if len(gg) else "")
        if len(hh):
            rng_txt += (f"{', ' if rng_txt else ''}{', '.join(dict.fromkeys(hh.scheme))} in "
                        f"[{fmt(hh.order.min(), 2)}, {fmt(hh.order.max(), 2)}]")
        head.append(f"p = {p}: {rng_txt}; converging: " + "; ".join(conv_by))
    same = []
    if 3 in powers:
        for st in settings:
            base = {s for s in schemes if row(st, 0, 0.0, s)["behaviour"] == "converges"}
            for c in cs:
                same.append(set(conv_list(st, 3, c)) == base)
    verdict = []
    if 1 in powers:
        g = noisy[noisy.p == 1]
        nd = int((g.behaviour == "diverges").sum())
        verdict.append(f"p = 1 {'destroys' if nd == len(g) else 'does not always destroy'} convergence "
                       f"({nd} of {len(g)} cases diverge)")
    if 2 in powers:
        g = noisy[noisy.p == 2]
        nb = g[g.behaviour == "bounded"]
        ex = g[g.behaviour != "bounded"]
        txt = (f"p = 2 leaves {'an O(1) error' if 2 * len(nb) > len(g) else 'mostly growing errors'} "
               f"({len(nb)} of {len(g)} cases bounded")
        if len(ex):
            txt += ("; the others, " + ", ".join(f"{r.setting} c={fmt(r.c)} {r.scheme} (order {fmt(r.order, 2)})"
                                                  for r in ex.itertuples())
                    + f", grow in the mean while their median-error orders are in [{fmt(ex.order_median.min(), 2)}, "
                    f"{fmt(ex.order_median.max(), 2)}]")
        verdict.append(txt + ")")
    if 3 in powers:
        verdict.append(
            f"p = 3 keeps convergence, at order ~1, for {'exactly ' if same and all(same) else ''}the schemes that "
            "converge without noise" + ("" if not same or all(same) else " (not exactly: see the table)")
        )
    lines += [
        "**Finding.** "
        + ("; ".join(verdict) + ". " if verdict else "")
        + ". ".join(head)
        + f". The fitted orders agree with the prediction (within {fmt(cfg.fit.agree_tol)}) in {n_agree} of "
        f"{n_total} (setting, p, c, scheme) cases.",
        "",
    ]
    # p = 2: O(1) limit, scaling with c
    if 2 in powers and len(cs) >= 2:
        parts = []
        for st in settings:
            ex = []
            for s in schemes:
                l1, l2 = row(st, 2, cs[0], s)["limit"], row(st, 2, cs[-1], s)["limit"]
                b = row(st, 0, 0.0, s)["limit"]
                ex.append(f"{s} {fmt(l1)} -> {fmt(l2)} (noiseless {fmt(b)}; c-exponent "
                          f"{fmt(np.log(l2 / l1) / np.log(cs[-1] / cs[0]), 2)})")
            parts.append(f"{st}: " + ", ".join(ex))
        lines += [
            f"**p = 2 leaves an O(1) error.** Error at the finest level for c = {fmt(cs[0])} -> c = {fmt(cs[-1])}: "
            + "; ".join(parts)
            + ". A c-exponent near 1 means the linear kappa sigma / eta^2 term dominates, near 2 the sigma^2 / eta^4 "
              "term "
            "(the exponent is meaningful only where the noise error exceeds the noiseless one).",
            "",
        ]
    disagree = summary[(summary.p > 0) & ~summary["agrees"]]
    if len(disagree):
        lines += [
            "**Disagreements with the prediction** (|order - predicted| > "
            f"{fmt(cfg.fit.agree_tol)}): "
            + "; ".join(
                f"{r.setting} p={r.p} c={fmt(r.c)} {r.scheme}: order {fmt(r.order, 2)} vs {fmt(r.predicted_order, 2)}"
                for r in disagree.itertuples()
            )
            + ".",
            "",
        ]
    lines += ["## Orders and finest-level errors", ""]
    tab = summary[["setting", "p", "c", "scheme", "order", "order_median", "predicted_order", "limit", "err_coarsest",
                   "behaviour"]].rename(columns={"limit": "err finest", "err_coarsest": "err coarsest",
                                                 "order_median": "order (median err)"})
    lines += [md_table(tab), ""]
    und = int(summary["n_undefined"].sum())
    lines.append(f"Undefined values (degenerate noisy rings) over all levels and cases: {und}.")
    return "\n".join(lines)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("noise", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
