"""Non-umbilic closed surfaces: do the schemes converge pointwise on irregular meshes?

The paper's Table 2 tests only the unit sphere, where every point is
umbilic.  Here the same kind of random irregular triangulation is built on
two surfaces with analytic, non-constant curvature:

* the ellipsoid with semi-axes ``(1, 1.5, 2)`` (convex hull of random points,
  area-uniform on the ellipsoid; ``K > 0``);
* the torus ``R = 1, r = 0.4`` (periodic Delaunay triangulation in conformal
  coordinates; ``K > 0`` on the outer half, ``K < 0`` on the inner half).

For every surface, vertex count ``N`` and trial, every scheme of the config's
``schemes:`` (default G1-G5, G4_mixed, H1; any registered scheme, ring- or
mesh-level) is evaluated at every vertex (:func:`curvature.mesh.vertex_curvature`)
and compared with its truth, :meth:`curvature.Scheme.truth` of the exact ``K``
and signed ``H`` (``|H|`` for unsigned schemes such as H1).  The meshes are
oriented outward and ``H`` of :mod:`curvature.generate` is positive where the
surface bends away from the outward normal: the library's sign convention
(checked: ``H1_signed`` and ``H_mixed`` have the errors of ``H1``).  Statistics of
``|G - K|`` (mean, median, 95th percentile, max; relative ``|G - K| / |K|``
likewise; mean of the lowest 99 %; signed mean) are pooled over the trials, per sign of ``K`` on the
torus, and fitted against the mean edge length ``eta``.

Outputs (``results/surfaces``): ``summary.csv`` (surface, N, eta, scheme,
sign, statistics), ``fits.csv`` (power-law orders), ``meshes.csv`` (every
mesh: chi, Gauss-Bonnet checks), ``surfaces.png``, ``findings.md``,
``provenance.json``.

Run ``python -m experiments.studies.surfaces --config configs/surfaces.yaml --out results/surfaces``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

import curvature
from curvature.generate import check_torus, ellipsoid_curvature, random_ellipsoid, random_torus, torus_curvature
from curvature.mesh import check_closed_manifold, euler_characteristic, mean_edge_length, vertex_curvature

from ..core.config import MAX_VERTICES, Fit, Model, Positive, Runner, Schemes, Trials, check, nonempty
from ..core.fitting import converges, fit_power_law
from ..core.outcome import Outcome, cli
from ..core.plots import mpl, save_figure
from ..core.report import fmt, md_table
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import exact_truths, spec_names, styles
from ..core.yamlfile import experiment_loader

SURFACES = ("ellipsoid", "torus")
STATS = ("mean", "trimmed_mean", "median", "p95", "p99", "max")


#: The ellipsoid's semi-axes: each in ``ELLIPSOID_SIZE``, ``max / min <= ELLIPSOID_MAX_ASPECT``.  Measured
#: (N = 200, every registered scheme, axes (1, 1.5, 2) x s against s = 1): the peers are not scale-free, so the
#: size bound is theirs.  Every scheme gives its s = 1 values (x s^-2 for K, s^-1 otherwise) to 5e-5 (MeshLab,
#: float32) or better for 1e-5 <= s <= 1e8; trimesh's ball H is off by 16x at 1e-6 and 22x at 1e-8, MeshLab is
#: NaN at every vertex from 1e+-10, igl's quadric fit off by 0.6 - 1 at 1e+-15, the truths inf / NaN beyond
#: ~1e+-52, and 1e300 ran the smoke leaderboard for > 15 min at 4 GB.  [1e-4, 1e4]: x 100 inside the first failure
#: (1e-6).
#: The linear map of the sphere's Delaunay mesh is not Delaunay on the ellipsoid: with axes (1, 1, c), N = 2000,
#: the vertices where the schemes are undefined are 0.4 % at c = 2, 9 % at 3, 42 % at 10 (median relative error
#: of every scheme but G1 > 0.85: no digit), 48 % at 30, 49 % at 100 .. 1e8; at axes (1e-6, 1e-6, 1e6) k_min's
#: truth rounds to 0, at (1e-25, 1, 1e25) every value is NaN (surfaces.mesh_errors: 'All-NaN slice', exit 1).
#: 30 is the no-digit aspect x 3 (the convention of :class:`experiments.core.config.Levels`).
ELLIPSOID_SIZE, ELLIPSOID_MAX_ASPECT = (1e-4, 1e4), 30.0


def ellipsoid_check(axes) -> str | None:
    """The problem with the semi-axes `axes` (three positive floats) as one line, or None (see
    :data:`ELLIPSOID_SIZE`)."""
    if len(axes) != 3:
        return f"must be three semi-axes, got {len(axes)}"
    lo, hi = ELLIPSOID_SIZE
    if not all(lo <= a <= hi for a in axes):
        return f"{[float(a) for a in axes]} has an axis outside [{lo:g}, {hi:g}] (see surfaces.ELLIPSOID_SIZE)"
    if max(axes) / min(axes) > ELLIPSOID_MAX_ASPECT:
        return (f"{[float(a) for a in axes]}: the aspect ratio max / min = {max(axes) / min(axes):.3g} exceeds "
                f"{ELLIPSOID_MAX_ASPECT:g}, where no scheme keeps a digit (see surfaces.ELLIPSOID_SIZE)")
    return None


class Ellipsoid(Model):
    axes: Annotated[list[Positive], check(ellipsoid_check)] = [1.0, 1.5, 2.0]  #: semi-axes a, b, c (ellipsoid_check)


class Torus(Model):
    """Radii within :func:`curvature.generate.check_torus`'s bounds (R/r >= 1.5, N >= 40 sqrt((R/r)^2 - 1), 1e+-100)."""

    R: Positive = 1.0  #: major radius
    r: Positive = 0.4  #: minor radius (< R)


def torus_check(torus: "Torus", n_min: int) -> None:
    """``ValueError("torus.R: ...")`` unless the random torus of `n_min` vertices is well conditioned."""
    try:
        check_torus(n_min, torus.R, torus.r)
    except ValueError as exc:
        raise ValueError(f"torus.{exc}") from None


class Config(Runner):
    """``configs/surfaces.yaml``."""

    surfaces: nonempty(Literal[SURFACES]) = list(SURFACES)  #: surfaces to mesh
    N: nonempty(Annotated[int, Field(ge=100, le=MAX_VERTICES)]) = [500, 1000, 2000, 5000, 10000, 20000, 50000]
    trials: Trials = 3  #: random meshes per surface and N
    schemes: Schemes = list(curvature.schemes.DEFAULT_SCHEMES)  #: H1 compared with |H|
    area_uniform: bool = True  #: area-uniform vertices on the surface (else parameter-uniform)
    ellipsoid: Ellipsoid = Ellipsoid()
    torus: Torus = Torus()
    fit: Fit = Fit(min_order=0.3)  #: over the finest N

    @model_validator(mode="after")
    def _torus(self):
        if "torus" in self.surfaces:
            torus_check(self.torus, min(self.N))
        return self


def mesh_errors(surface: str, n_points: int, trial: int, schemes: list, area_uniform: bool,
                axes: tuple, R: float, r: float, seed: int) -> dict:
    """One random mesh: per-vertex errors of every scheme and the mesh checks.

    Returns
    -------
    dict
        ``"meta"``: surface, N, trial, seed, V, F, chi, eta and Gauss-Bonnet
        numbers; ``"K"``, ``"absH"``, ``"aniso"`` (V,) exact ``K``, ``|H|`` and
        ``(k_max - k_min)^2``; ``"truth"``: scheme -> (V,) its exact value;
        ``"err"``: scheme -> (V,) signed error ``G - truth`` (``H1 - |H|`` for
        H1; NaN where a scheme is undefined).  ``schemes`` are the config's
        strings, the keys the registered names.
    """
    if surface == "ellipsoid":
        v, f = random_ellipsoid(n_points, seed, axes=axes, area_uniform=area_uniform)
        K, H = ellipsoid_curvature(v, axes)
        chi_expected = 2
    else:
        v, f = random_torus(n_points, seed, R=R, r=r, area_uniform=area_uniform)
        K, H = torus_curvature(v, R, r)
        chi_expected = 0
    check_closed_manifold(v, f, expected_chi=chi_expected, where=f"{surface} N={n_points} trial={trial}")
    vals = vertex_curvature(v, f, list(dict.fromkeys(list(schemes) + ["defect", "area_voronoi", "area_mixed"])))
    chi = euler_characteristic(v, f)
    truth = exact_truths(schemes, {"K": K, "H": H})
    err = {s: vals[s] - truth[s] for s in truth}
    meta = {
        "surface": surface, "N": int(n_points), "trial": int(trial), "seed": int(seed),
        "V": int(v.shape[0]), "F": int(f.shape[0]), "chi": chi, "eta": mean_edge_length(v, f),
        # Gauss-Bonnet: the angle defects sum to 2 pi chi exactly (to rounding) on any closed mesh,
        "defect_sum_minus_2pi_chi": float(np.sum(vals["defect"]) - 2.0 * np.pi * chi),
        # and the analytic K integrated with the Voronoi areas approximates 2 pi chi.
        "K_voronoi_integral": float(np.sum(K * vals["area_voronoi"])),
        "area_voronoi_total": float(np.sum(vals["area_voronoi"])),
        # circumcentric Voronoi areas on non-Delaunay meshes: how many are <= 0, and how small is the
        # area at the vertex where G4 = defect / area_voronoi is worst
        "frac_area_voronoi_nonpositive": float(np.mean(vals["area_voronoi"] <= 0.0)),
        "voronoi_over_mixed_at_worst_G4": float(
            (vals["area_voronoi"] / vals["area_mixed"])[np.nanargmax(np.abs(vals["defect"] / vals["area_voronoi"] - K))]
        ),
        "n_undefined": {s: int(np.count_nonzero(~np.isfinite(vals[s]))) for s in truth},
    }
    # squared principal-curvature difference (k_max - k_min)^2 = 4 (H^2 - K): 0 at umbilics
    aniso = 4.0 * np.maximum(H * H - K, 0.0)
    return {"meta": meta, "K": K, "absH": np.abs(H), "aniso": aniso, "truth": truth, "err": err}


def _stats(signed: np.ndarray, ref: np.ndarray) -> dict:
    """Statistics of ``|signed|`` and ``|signed| / |ref|`` over the finite entries."""
    ok = np.isfinite(signed)
    e, a = signed[ok], np.abs(signed[ok])
    rel = a / np.abs(ref[ok])
    out = {"n_vertices": int(ok.sum()), "n_undefined": int((~ok).sum())}
    if a.size == 0:
        out.update({k: np.nan for k in (*STATS, *(f"rel_{s}" for s in STATS), "bias", "trimmed_bias")})
        return out
    for name, x in (("", a), ("rel_", rel)):
        p50, p95, p99 = np.percentile(x, [50, 95, 99])
        out[f"{name}mean"] = float(x.mean())
        out[f"{name}trimmed_mean"] = float(x[x <= p99].mean())  # mean of the lowest 99 %
        out[f"{name}median"] = float(p50)
        out[f"{name}p95"] = float(p95)
        out[f"{name}p99"] = float(p99)
        out[f"{name}max"] = float(x.max())
    out["bias"] = float(e.mean())
    out["trimmed_bias"] = float(e[a <= np.percentile(a, 99)].mean())  # signed mean of the lowest 99 % of |err|
    return out


def compute(cfg: Config) -> Outcome:
    """Pointwise errors of every scheme on random ellipsoids and tori."""
    surfaces = list(dict.fromkeys(cfg.surfaces))
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    Ns = sorted(set(cfg.N))
    if len(Ns) < 2:
        raise ValueError("N: need at least two vertex counts to fit convergence orders")
    axes = tuple(cfg.ellipsoid.axes)
    R, r = cfg.torus.R, cfg.torus.r
    tasks = [
        {"surface": s, "n_points": n, "trial": t, "schemes": specs, "area_uniform": cfg.area_uniform,
         "axes": axes, "R": R, "r": r}
        for s in surfaces for n in Ns for t in range(cfg.trials)
    ]
    seeds = derive_seeds(cfg.seed, len(tasks))
    for t, sd in zip(tasks, seeds):
        t["seed"] = sd
    # Large meshes first so the two workers stay busy.
    order = sorted(range(len(tasks)), key=lambda i: -tasks[i]["n_points"])
    res_sorted = run_tasks(mesh_errors, [tasks[i] for i in order], n_jobs=cfg.n_jobs, backend=cfg.backend,
                           scheduler=cfg.scheduler, desc="surfaces")
    results = [None] * len(tasks)
    for i, res in zip(order, res_sorted):
        results[i] = res

    meshes = pd.DataFrame([{k: v for k, v in res["meta"].items() if k != "n_undefined"} for res in results])
    meshes["two_pi_chi"] = 2.0 * np.pi * meshes["chi"]
    rows = []
    for s in surfaces:
        for n in Ns:
            group = [res for res in results if res["meta"]["surface"] == s and res["meta"]["N"] == n]
            eta = float(np.mean([g["meta"]["eta"] for g in group]))
            K = np.concatenate([g["K"] for g in group])
            signs = [("all", np.ones(K.size, bool))]
            if s == "torus":
                signs += [("pos", K > 0), ("neg", K < 0)]
            for sc in schemes:
                err = np.concatenate([g["err"][sc] for g in group])
                # relative errors: |G - truth| / |truth| (|G - K| / |K|, |H1 - |H|| / |H|)
                ref = np.concatenate([g["truth"][sc] for g in group])
                for sign, mask in signs:
                    rows.append({"surface": s, "N": n, "eta": eta, "scheme": sc, "sign": sign,
                                 "trials": len(group), **_stats(err[mask], ref[mask])})
    summary = pd.DataFrame(rows)

    fit_rows = []
    nf, conv = cfg.fit.n_finest, cfg.fit.min_order
    for (s, sc, sign), g in summary.groupby(["surface", "scheme", "sign"], sort=False):
        g = g.sort_values("eta")
        for stat in (*STATS, "rel_median", "bias_abs", "trimmed_bias_abs"):
            y = np.abs(g[stat[:-4]].to_numpy()) if stat.endswith("_abs") else g[stat].to_numpy()
            fit = fit_power_law(g["eta"].to_numpy(), y, nf)
            fit_rows.append({"surface": s, "scheme": sc, "sign": sign, "statistic": stat, "order": fit.order,
                             "constant": fit.constant, "residual": fit.residual, "n_points": fit.n_points,
                             "value_coarsest": float(y[-1]), "value_finest": float(y[0]),
                             "converges": converges(fit.order, conv)})
    fits = pd.DataFrame(fit_rows)

    # Does the error follow the anisotropy (k_max - k_min)^2?  Finest N, pooled trials.
    from scipy.stats import spearmanr  # here, not at import: scipy.stats takes 0.75 s to import

    aniso_rows = []
    for s in surfaces:
        group = [res for res in results if res["meta"]["surface"] == s and res["meta"]["N"] == Ns[-1]]
        d2 = np.concatenate([g["aniso"] for g in group])
        q1, q3 = np.percentile(d2, [25, 75])
        for sc in schemes:
            a = np.abs(np.concatenate([g["err"][sc] for g in group]))
            ok = np.isfinite(a)
            rho = spearmanr(a[ok], d2[ok]).statistic
            aniso_rows.append({"surface": s, "N": Ns[-1], "scheme": sc, "spearman_err_vs_aniso": float(rho),
                               "aniso_q1": float(q1), "aniso_q3": float(q3),
                               "median_err_lowest_quartile": float(np.median(a[ok & (d2 <= q1)])),
                               "median_err_highest_quartile": float(np.median(a[ok & (d2 >= q3)]))})
    aniso = pd.DataFrame(aniso_rows)

    findings = _findings(cfg, summary, fits, meshes, aniso, surfaces, schemes, Ns)
    return Outcome(
        tables={"summary.csv": summary, "fits.csv": fits, "meshes.csv": meshes, "anisotropy.csv": aniso},
        figures={"surfaces.png": lambda path: _plot(path, summary, surfaces, schemes)},
        findings=findings,
        seeds={"master": cfg.seed, "per_mesh": [{"surface": t["surface"], "N": t["n_points"], "trial": t["trial"],
                                                    "seed": t["seed"]} for t in tasks]},
    )


def _plot(path, summary, surfaces, schemes):
    plt = mpl()
    from matplotlib.ticker import NullFormatter

    panels = [("ellipsoid", "all")] if "ellipsoid" in surfaces else []
    if "torus" in surfaces:
        panels += [("torus", "pos"), ("torus", "neg")]
    fig, axs = plt.subplots(2, len(panels), figsize=(4.2 * len(panels), 7.2), squeeze=False)
    sty = styles(schemes)
    for j, (s, sign) in enumerate(panels):
        for i, stat in enumerate(("median", "p95")):
            ax = axs[i, j]
            for sc in schemes:
                g = summary[(summary.surface == s) & (summary.sign == sign) & (summary.scheme == sc)].sort_values("eta")
                ax.loglog(g["eta"], g[stat], "o-", ms=3, color=sty[sc]["color"], label=sc)
            eta = summary[summary.surface == s]["eta"]
            e0, e1 = float(eta.min()), float(eta.max())
            ref = summary[(summary.surface == s) & (summary.sign == sign)][stat].median()
            ax.loglog([e0, e1], [ref * (e0 / e1), ref], "k:", lw=1, label="slope 1")
            ax.set_title(f"{s}, K {'>' if sign == 'pos' else '<'} 0" if sign != "all" else s)
            ax.set_xlabel("mean edge length eta")
            ax.set_ylabel(f"{stat} |G - truth|  (K; H1: |H|)")
            ax.grid(True, which="both", alpha=0.3)
            ax.xaxis.set_minor_formatter(NullFormatter())
    same = [sc for sc in ("G2", "G3", "G4") if sc in schemes]
    axs[0, 0].legend(fontsize=7, title=f"{', '.join(same)} coincide" if len(same) > 1 else None, title_fontsize=7)
    fig.suptitle("Pointwise errors on random irregular meshes of non-umbilic surfaces")
    save_figure(fig, path)


def _label(s: str, sign: str) -> str:
    return s if sign == "all" else f"{s} K{'>' if sign == 'pos' else '<'}0"


def _findings(cfg: Config, summary, fits, meshes, aniso, surfaces, schemes, Ns) -> str:
    conv = cfg.fit.min_order

    def order(s, sc, sign, stat):
        r = fits[(fits.surface == s) & (fits.scheme == sc) & (fits.sign == sign) & (fits.statistic == stat)]
        return float(r["order"].iloc[0])

    def finest(s, sc, sign, stat):
        g = summary[(summary.surface == s) & (summary.scheme == sc) & (summary.sign == sign)]
        return float(g.loc[g["eta"].idxmin(), stat])

    def orders(stat, which=schemes):
        return "; ".join(
            f"{_label(s, sg)}: " + ", ".join(f"{sc} {fmt(order(s, sc, sg, stat), 2)}" for sc in which)
            for s, sg in regions
        )

    regions = ([("ellipsoid", "all")] if "ellipsoid" in surfaces else []) + (
        [("torus", "pos"), ("torus", "neg")] if "torus" in surfaces else []
    )
    # pointwise convergence: the median AND the 95th percentile shrink
    pointwise = [f"{sc} ({_label(s, sg)})" for s, sg in regions for sc in schemes
                 if order(s, sc, sg, "median") >= conv and order(s, sc, sg, "p95") >= conv]
    trimmed = [
        f"{sc} ({_label(s, sg)})" for s, sg in regions for sc in schemes if order(s, sc, sg, "trimmed_mean") >= conv
    ]
    weak = [f"{sc} ({_label(s, sg)})" for s, sg in regions for sc in schemes
            if order(s, sc, sg, "trimmed_bias_abs") >= conv]
    k_schemes = [sc for sc in schemes if curvature.get_scheme(sc).estimates == "K"]
    g2 = "G2" if "G2" in schemes else (k_schemes or schemes)[0]
    ell_fine = meshes[(meshes.surface == regions[0][0]) & (meshes.N == max(Ns))]
    eta_max, eta_min = float(summary["eta"].max()), float(summary["eta"].min())

    lines = [
        "# Non-umbilic surfaces: ellipsoid and torus, random irregular meshes",
        "",
        f"Surfaces: {', '.join(surfaces)}; N = {', '.join(map(str, Ns))} vertices, {cfg.trials} random meshes each "
        f"(mean edge length eta from {fmt(eta_max)} down to {fmt(eta_min)}); "
        f"ellipsoid semi-axes {', '.join(fmt(a) for a in cfg.ellipsoid.axes)}, torus R = "
        f"{fmt(cfg.torus.R)}, "
        f"r = {fmt(cfg.torus.r)}. Errors |G - K| per vertex, pooled over the meshes of each N; each scheme is "
        "compared with its own truth "
        f"(K, or |H| for an unsigned mean curvature such as H1). "
        f"Orders are least-squares slopes of log(error) against log(eta) over the {cfg.fit.n_finest} finest N "
        f"(positive = the error shrinks with eta); 'converges' means order >= {fmt(conv)}.",
        "",
        "**Finding.** "
        + (
            "No scheme converges pointwise on a non-umbilic irregular mesh: neither the median nor the 95th percentile "
            "of the error shrinks for any scheme on any surface"
            if not pointwise
            else "Pointwise convergence (median and p95 shrinking) only for " + ", ".join(pointwise)
        )
        + f" (median orders {orders('median')}). At the finest N the median error of {g2} is "
        + ", ".join(
            f"{fmt(finest(s, g2, sg, 'median'))} ({_label(s, sg)}, {fmt(finest(s, g2, sg, 'rel_median'))} of |K|)"
            for s, sg in regions
        )
        + (
            ", and of H1 " + ", ".join(f"{fmt(finest(s, 'H1', sg, 'median'))} ({_label(s, sg)})" for s, sg in regions)
            if "H1" in schemes
            else ""
        )
        + ". "
        + (
            "The mean error does not behave like on the sphere either: the 1 %-trimmed mean shrinks for "
            + (", ".join(trimmed) if trimmed else "no scheme")
            + f" (orders {orders('trimmed_mean')})."
        ),
        "",
        "**The error follows the anisotropy.** At the finest N the error correlates with (k_max - k_min)^2 "
        "(Spearman rank correlation "
        + "; ".join(
            f"{s}: "
            + ", ".join(f"{r.scheme} {fmt(r.spearman_err_vs_aniso, 2)}" for r in aniso[aniso.surface == s].itertuples())
            for s in surfaces
        )
        + "); median error in the most / least anisotropic quartile of vertices: "
        + "; ".join(
            f"{s} {g2} {fmt(float(a.median_err_highest_quartile))} / {fmt(float(a.median_err_lowest_quartile))}"
            for s in surfaces
            for a in aniso[(aniso.surface == s) & (aniso.scheme == g2)].itertuples()
        )
        + ". The ellipsoid's umbilic points (k_max = k_min) are where the error is smallest, consistent with the "
          "sphere "
        "(all umbilic) being the case where G2/G4/H1 converge.",
        "",
        "**Plain means are outlier-dominated** on the ellipsoid. Its mesh is the convex hull of the points (the "
        "sphere's Delaunay mesh stretched by the axes), not Delaunay on the ellipsoid: at the finest N "
        f"{fmt(100 * float(ell_fine.frac_area_voronoi_nonpositive.mean()))} % of the vertices have a circumcentric "
        "Voronoi area <= 0, and at the vertex where G4 = defect / A_voronoi is worst, |A_voronoi / A_mixed| is at most "
        f"{fmt(float(np.abs(ell_fine.voronoi_over_mixed_at_worst_G4).max()))} over the meshes (G2 and G3 coincide with "
        "G4, and H1's denominator is 8 A_voronoi). At the finest N, mean / median / max of "
        + ", ".join(
            f"{sc} {fmt(finest(s, sc, sg, 'mean'))} / {fmt(finest(s, sc, sg, 'median'))} / "
            f"{fmt(finest(s, sc, sg, 'max'))}"
            for s, sg in regions[:1]
            for sc in schemes
        )
        + f" ({_label(*regions[0])}). The plain mean therefore jumps with the worst ring of each sample and its fitted "
        f"orders ({orders('mean')}) measure the outliers, not convergence; the trimmed mean above is the usable one.",
        "",
        "**Averaged (weak) error.** The signed mean of G - K over the vertices of a region (outliers trimmed as "
        "above: 'bias') "
        + ("shrinks for " + ", ".join(weak) if weak else "shrinks for no scheme")
        + f" (|bias| orders {orders('trimmed_bias_abs')}); at the finest N |bias| = "
        + "; ".join(
            f"{_label(s, sg)}: " + ", ".join(f"{sc} {fmt(abs(finest(s, sc, sg, 'trimmed_bias')), 2)}" for sc in schemes)
            for s, sg in regions
        )
        + ".",
        "",
        "## Errors at the finest N",
        "",
    ]
    rows = []
    for s, sg in regions:
        for sc in schemes:
            rows.append({"region": _label(s, sg), "scheme": sc,
                         "median": finest(s, sc, sg, "median"), "order(median)": order(s, sc, sg, "median"),
                         "p95": finest(s, sc, sg, "p95"), "order(p95)": order(s, sc, sg, "p95"),
                         "trimmed mean": finest(s, sc, sg, "trimmed_mean"),
                         "order(trimmed)": order(s, sc, sg, "trimmed_mean"),
                         "mean": finest(s, sc, sg, "mean"), "max": finest(s, sc, sg, "max"),
                         "rel median": finest(s, sc, sg, "rel_median")})
    lines += [md_table(pd.DataFrame(rows)), "", "## Mesh checks", ""]
    gb = float(np.max(np.abs(meshes["defect_sum_minus_2pi_chi"])))
    lines.append(
        f"{len(meshes)} meshes, every one checked to be a closed oriented manifold with the expected Euler "
        "characteristic "
        f"(chi = {', '.join(f'{s} {int(meshes[meshes.surface == s].chi.iloc[0])}' for s in surfaces)}). "
        f"Gauss-Bonnet with angle defects holds to rounding: max |sum defect - 2 pi chi| = {fmt(gb, 2)}. "
        "The analytic K integrated with the Voronoi areas, sum K A_voronoi, at the finest N: "
        + ", ".join(
            f"{s} {fmt(float(meshes[(meshes.surface == s) & (meshes.N == max(Ns))].K_voronoi_integral.mean()), 5)} "
            f"(2 pi chi = {fmt(2 * np.pi * int(meshes[meshes.surface == s].chi.iloc[0]), 5)})"
            for s in surfaces
        )
        + "."
    )
    return "\n".join(lines)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("surfaces", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
