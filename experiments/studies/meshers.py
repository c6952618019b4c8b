"""The meshes users actually have: every scheme on marching cubes, gmsh, subdivision, remeshed and CAD meshes.

Table 2 judges the schemes on convex hulls of random points; practitioners bring marching-cubes surfaces,
gmsh meshes, subdivision surfaces, isotropically remeshed scans and CAD tessellations.  For every surface of
``surfaces:`` (the unit sphere, the ellipsoid ``(1, 1.5, 2)``, the torus ``R = 1, r = 0.4`` and the
asymmetric genus-1 :func:`curvature.implicit.wobbly_torus`), every family of ``families:``
(:mod:`experiments.studies.mesh_families`) and every resolution (target edge lengths ``h``; Loop: numbers of
subdivisions), one mesh (``trials`` for the random families) is built, checked (closed, consistently oriented,
outward, of the surface's Euler characteristic) and measured:

* **truth**: every vertex is compared with the exact ``K`` and ``H`` (Goldman's formulas,
  :meth:`curvature.implicit.ImplicitSurface.curvature`) at its closest surface point (Newton projection,
  :data:`curvature.implicit.PROJECTION_TOL`); the distances off the surface are reported (``dist_*``);
* **structure** (:mod:`experiments.studies.mesh_measures`): the valence histogram, the share of valence-6
  vertices and of rings meeting Theorem 4.1's parallelogram criterion within ``parallelogram_tol`` (and the
  median deviation ``delta``, whose order in ``eta`` tells a lattice image, order 1, from an irregular mesh,
  order 0), the shares of obtuse triangles and of vertices with ``S_p <= 0``;
* **errors**: for every scheme (default: every registered pointwise scheme, the built-ins and the peers of
  :mod:`curvature.peers`; ``--schemes`` / ``make meshers SCHEMES=...`` replaces them) the mean, median and
  95th percentile of ``|value - truth|`` (:meth:`curvature.Scheme.truth`: ``K``, ``H`` or ``|H|``, principal
  curvatures) over all vertices, over the valence-6 vertices and over the parallelogram vertices; the orders
  and the verdict are :func:`experiments.core.fitting.fit_rows` of the error against the mean edge length
  ``eta`` over the ``fit.n_finest`` finest resolutions (``converges``: order >= ``fit.min_order``).  The
  verdict of a scheme on a family is that of its **median** error (heavy tails: a few bad rings carry the
  mean); the mean's order is reported beside it.

Outputs (``results/meshers``): ``summary.csv`` (surface, family, level, eta, scheme, subset, statistics),
``fits.csv`` (orders and verdicts), ``meshes.csv`` (every mesh: sizes, structure, distances off the surface,
seconds), ``valence.csv`` (the valence histograms), ``meshers.md`` (the README's tables), ``meshers.png``,
``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.meshers --config configs/meshers.yaml --out results/meshers``.
"""

from __future__ import annotations

import time
from typing import Annotated, Literal, Optional

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

import curvature
from curvature.mesh import mean_edge_length, vertex_curvature

from ..core.config import (
    MAX_TOTAL_VERTICES,
    MAX_VERTICES,
    Fit,
    Float,
    Levels,
    Model,
    Positive,
    Runner,
    Trials,
    Unit,
    check,
    level_values,
    nonempty,
)
from ..core.fitting import fit_power_law, fit_rows
from ..core.outcome import Outcome, cli
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order, md_table
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import default_schemes, exact_truths, peer_schemes_check, spec_names, study_schemes
from ..core.style import scheme_style
from ..core.yamlfile import experiment_loader
from .mesh_families import FAMILIES, ON_SURFACE, PROJECTED, SURFACES, family_mesh, make_target, random_count
from .mesh_measures import nonpositive_area, obtuse_share, ring_measures, valence_counts
from .meshers_findings import findings as _findings
from .surfaces import ellipsoid_check

#: The vertex subsets whose errors are reported: every vertex, the valence-6 ones, the parallelogram ones.
SUBSETS = ("all", "valence6", "parallelogram")
STATS = ("mean", "median", "p95")
#: Finest and coarsest target edge lengths (length units of the unit-size surfaces): the finest keeps a mesh
#: below ~3e5 vertices (the ellipsoid at h = 0.02: 8e4; its marching cubes 1.1e5), the coarsest above ~40.
MIN_H, MAX_H = 0.02, 0.5
#: Most Loop subdivisions (the genus-1 coarse mesh of 50 vertices has 50 x 4^6 = 2e5 after six).
MAX_LOOP = 6


def _distinct(xs):
    return next((f"{x!r} is listed twice" for k, x in enumerate(xs) if x in xs[:k]), None)


class Resolutions(Levels):
    """Target edge lengths ``h = coarsest * ratio^k``, ``k = 0 .. n_levels - 1``, all in [0.02, 0.5]."""

    coarsest: Annotated[Positive, Field(le=MAX_H)] = 0.2
    n_levels: Annotated[int, Field(ge=2, le=12)] = 5
    ratio: Unit = 0.7071

    @model_validator(mode="after")
    def _finest_h(self):
        if (finest := self.coarsest * self.ratio ** (self.n_levels - 1)) < MIN_H:
            raise ValueError(f"the finest h = coarsest x ratio^(n_levels - 1) = {finest:.3g} is below {MIN_H:g} "
                             "(meshes of more than ~3e5 vertices; see meshers.MIN_H)")
        return self


class Ellipsoid(Model):
    axes: Annotated[list[Positive], check(ellipsoid_check)] = [1.0, 1.5, 2.0]  #: semi-axes (surfaces.ellipsoid_check)


class Torus(Model):
    """Radii of the torus and of the wobbly torus's base torus: ``0.25 <= r``, ``R <= 2``, ``R / r >= 2``."""

    R: Annotated[Positive, Field(le=2.0)] = 1.0  #: major radius
    r: Annotated[Positive, Field(ge=0.25)] = 0.4  #: minor radius
    amplitude: Annotated[Float, Field(ge=0.0, le=1.0)] = 0.5  #: the wobbly torus's cubic (implicit.wobbly_torus)

    @model_validator(mode="after")
    def _ratio(self):
        if self.R < 2.0 * self.r:
            raise ValueError(f"R: R / r = {self.R / self.r:.3g} is below 2 (the families' meshes of a fat torus are "
                             "not checked here; the coarsest h must also stay below r / 2)")
        return self


class Config(Runner):
    """``configs/meshers.yaml``."""

    surfaces: Annotated[nonempty(Literal[SURFACES]), check(_distinct)] = ["sphere", "ellipsoid", "wobbly_torus"]
    families: Annotated[nonempty(Literal[FAMILIES]), check(_distinct)] = list(FAMILIES)
    h: Resolutions = Resolutions()  #: target edge lengths of every family but loop
    loop_levels: Annotated[nonempty(Annotated[int, Field(ge=0, le=MAX_LOOP)]), check(_distinct)] = [1, 2, 3, 4]
    cad_aspect: Annotated[Float, Field(ge=1.0, le=20.0)] = 4.0  #: cell aspect ratio of the cad family
    trials: Trials = 1  #: meshes per resolution of the random families (random, remeshed)
    #: registered names (peers included) or package.module:function; default: every registered pointwise scheme
    schemes: Optional[Annotated[nonempty(str), check(_distinct), check(peer_schemes_check)]] = None
    parallelogram_tol: Unit = 0.1  #: a valence-6 ring meets Theorem 4.1's criterion if delta <= this (mesh_measures)
    ellipsoid: Ellipsoid = Ellipsoid()
    torus: Torus = Torus()
    fit: Fit = Fit(n_finest=4, min_order=0.5)

    @model_validator(mode="after")
    def _work(self):
        tori = [s for s in self.surfaces if s in ("torus", "wobbly_torus")]
        if tori and self.h.coarsest > self.torus.r / 2:
            raise ValueError(f"h.coarsest: {self.h.coarsest:g} exceeds r / 2 = {self.torus.r / 2:g} (torus.r), where "
                             "marching cubes and gmsh need not give a closed torus")
        n_res = {f: len(self.loop_levels) if f == "loop" else self.h.n_levels for f in self.families}
        if any(n < 2 for n in n_res.values()):
            raise ValueError("loop_levels: need at least two resolutions to fit convergence orders")
        if self.fit.n_finest > max(n_res.values()):
            raise ValueError(f"fit.n_finest: {self.fit.n_finest} exceeds the number of resolutions "
                             f"({max(n_res.values())})")
        finest = self.h.coarsest * self.h.ratio ** (self.h.n_levels - 1)
        per_mesh = 2.0 * 4 * np.pi * max(self.ellipsoid.axes) ** 2 / (np.sqrt(3.0) * finest**2)  # a bound on V
        total = per_mesh * len(self.surfaces) * len(self.families) * self.trials * self.h.n_levels
        if per_mesh > MAX_VERTICES or total > MAX_TOTAL_VERTICES:
            raise ValueError(f"h: up to {per_mesh:.3g} vertices per mesh, {total:.3g} in all exceed the bounds "
                             f"{MAX_VERTICES:g} / {MAX_TOTAL_VERTICES:g}")
        return self


_TARGETS: dict = {}  # per process: the wobbly torus's area is measured once


def _target(surface: str, axes: tuple, R: float, r: float, amplitude: float):
    key = (surface, axes, R, r, amplitude)
    if key not in _TARGETS:
        _TARGETS[key] = make_target(surface, axes=axes, R=R, r=r, amplitude=amplitude)
    return _TARGETS[key]


def _stats(err: np.ndarray) -> dict:
    a = np.abs(err[np.isfinite(err)])
    out = {"n_vertices": int(err.size), "n_undefined": int(err.size - a.size)}
    if a.size == 0:
        return {**out, **{s: np.nan for s in STATS}}
    return {**out, "mean": float(a.mean()), "median": float(np.median(a)), "p95": float(np.percentile(a, 95))}


def mesh_task(surface: str, family: str, level: int, resolution, trial: int, schemes: list, geometry: dict,
              aspect: float, tol: float, seed: int) -> dict:
    """One mesh: build, check, project, evaluate every scheme, measure.

    Returns
    -------
    dict
        ``"mesh"``: the rows of ``meshes.csv`` (one; two for an off-surface family: as meshed, and projected,
        family name + ``_projected``); ``"rows"``: the rows of ``summary.csv`` (family x scheme x subset) without
        the mean eta of the resolution (added by :func:`compute`).
    """
    t0 = time.perf_counter()
    target = _target(surface, tuple(geometry["axes"]), geometry["R"], geometry["r"], geometry["amplitude"])
    v, f = family_mesh(family, target, resolution, seed, aspect=aspect)
    t_mesh = time.perf_counter() - t0
    foot, dist = target.surface.project(v)
    K, H = target.surface.curvature(foot)
    truth = exact_truths(schemes, {"K": K, "H": H})
    out = {"mesh": [], "rows": []}
    # as meshed; off-surface families also with every vertex at its closest surface point (the second route)
    for name, pos in [(family, v)] + ([] if family in ON_SURFACE else [(family + PROJECTED, foot)]):
        t1 = time.perf_counter()
        vals = vertex_curvature(pos, f, list(schemes))
        rings = ring_measures(pos, f, tol)
        sp = nonpositive_area(pos, f)
        eta = mean_edge_length(pos, f)
        masks = {"all": np.ones(v.shape[0], bool), "valence6": rings["valence"] == 6,
                 "parallelogram": rings["parallelogram"]}
        for s in truth:
            err = vals[s] - truth[s]
            for sub, m in masks.items():
                out["rows"].append({"surface": surface, "family": name, "level": level, "trial": trial, "scheme": s,
                                    "subset": sub, **_stats(err[m])})
        d6 = rings["delta"][masks["valence6"]]
        off = dist if pos is v else np.linalg.norm(pos - foot, axis=1)
        out["mesh"].append({
            "surface": surface, "family": name, "level": level, "resolution": float(resolution), "trial": trial,
            "seed": int(seed), "V": int(v.shape[0]), "F": int(f.shape[0]), "eta": eta,
            "on_surface": pos is foot or family in ON_SURFACE,
            "dist_max": float(off.max()), "dist_median": float(np.median(off)),
            "dist_max_over_eta2": float(off.max() / eta**2),
            "share_valence6": float(masks["valence6"].mean()),
            "share_parallelogram": float(masks["parallelogram"].mean()),
            "delta_median": float(np.median(d6)) if d6.size else np.nan,
            "share_obtuse": obtuse_share(pos, f), "share_Sp_nonpositive": float(sp.mean()),
            **valence_counts(rings["valence"]),
            "seconds_mesh": t_mesh, "seconds_schemes": time.perf_counter() - t1,
        })
    return out


def _geometry(cfg: Config) -> dict:
    return {"axes": list(cfg.ellipsoid.axes), "R": cfg.torus.R, "r": cfg.torus.r,
            "amplitude": cfg.torus.amplitude}


def _resolutions(cfg: Config, family: str) -> list:
    if family == "loop":
        return sorted(set(cfg.loop_levels))
    return [float(x) for x in level_values(cfg.h)]


def compute(cfg: Config) -> Outcome:
    """Every scheme on six kinds of meshes users have, against exact curvature: structure, errors, orders."""
    specs = list(dict.fromkeys(cfg.schemes or default_schemes()))
    study_schemes(specs)
    names = spec_names(specs)
    surfaces, families = list(cfg.surfaces), list(cfg.families)
    geometry = _geometry(cfg)
    tasks = []
    for s in surfaces:
        for fam in families:
            for li, res in enumerate(_resolutions(cfg, fam)):
                # one seed per surface, resolution and trial, shared by the families: the remeshed mesh is the
                # remeshing of the random family's mesh of the same h
                seeds = derive_seeds(cfg.seed, cfg.trials, salt=(SURFACES.index(s), li))
                for t in range(cfg.trials if fam in ("random", "remeshed") else 1):
                    tasks.append({"surface": s, "family": fam, "level": li, "resolution": res, "trial": t,
                                  "schemes": specs, "geometry": geometry, "aspect": cfg.cad_aspect,
                                  "tol": cfg.parallelogram_tol, "seed": seeds[t]})

    def size(t):
        if t["family"] == "loop":
            return 4.0 ** t["resolution"]
        return random_count(_target(t["surface"], tuple(geometry["axes"]), geometry["R"], geometry["r"],
                                    geometry["amplitude"]), t["resolution"]) / 160.0

    order = sorted(range(len(tasks)), key=lambda i: -size(tasks[i]))  # large meshes first: both workers stay busy
    out = run_tasks(mesh_task, [tasks[i] for i in order], n_jobs=cfg.n_jobs, backend=cfg.backend,
                    scheduler=cfg.scheduler, desc="meshers")
    results = [None] * len(tasks)
    for i, res in zip(order, out):
        results[i] = res
    meshes = pd.DataFrame([m for r in results for m in r["mesh"]])
    raw = pd.DataFrame([row for r in results for row in r["rows"]])
    eta = meshes.groupby(["surface", "family", "level"])["eta"].mean().rename("eta").reset_index()
    keys = ["surface", "family", "level", "scheme", "subset"]
    # pooled over the trials: the mean of the per-mesh statistics (one mesh but for random, remeshed)
    summary = raw.groupby(keys, sort=False).agg(
        trials=("trial", "size"), n_vertices=("n_vertices", "sum"), n_undefined=("n_undefined", "sum"),
        **{s: (s, "mean") for s in STATS}).reset_index()
    summary = summary.merge(eta, on=["surface", "family", "level"])
    summary = summary[["surface", "family", "level", "eta", "scheme", "subset", "trials", "n_vertices",
                       "n_undefined", *STATS]]
    fits = _fits(cfg, summary)
    structure = _structure(cfg, meshes)
    valence = meshes[["surface", "family", "level", "trial", "V", *valence_counts([])]]
    shown = [x for fam in families for x in ([fam] if fam in ON_SURFACE else [fam, fam + PROJECTED])]
    md = _tables(cfg, surfaces, shown, names, fits, structure)
    findings = _findings(cfg, surfaces, shown, names, summary, fits, structure, meshes)
    return Outcome(
        tables={"summary.csv": summary, "fits.csv": fits, "meshes.csv": meshes, "structure.csv": structure,
                "valence.csv": valence},
        figures={"meshers.png": lambda path: _plot(path, summary, surfaces, shown, names)},
        findings=findings,
        texts={"meshers.md": md},
        seeds={"master": cfg.seed, "per_mesh": [{k: t[k] for k in ("surface", "family", "level", "trial", "seed")}
                                                    for t in tasks]},
        result_columns={"summary.csv": list(STATS)},
    )


def _fits(cfg: Config, summary: pd.DataFrame) -> pd.DataFrame:
    """One row per surface, family, subset, statistic and scheme: :func:`fit_rows` of the error against eta."""
    rows = []
    nf, conv = cfg.fit.n_finest, cfg.fit.min_order
    for (s, fam, sub), g in summary.groupby(["surface", "family", "subset"], sort=False):
        by = {sc: gg.sort_values("level") for sc, gg in g.groupby("scheme", sort=False)}
        eta = next(iter(by.values()))["eta"].to_numpy()
        for stat in ("median", "mean"):
            for r in fit_rows(eta, {sc: gg[stat].to_numpy() for sc, gg in by.items()}, nf, conv):
                rows.append({"surface": s, "family": fam, "subset": sub, "statistic": stat, **r})
    return pd.DataFrame(rows)


def _structure(cfg: Config, meshes: pd.DataFrame) -> pd.DataFrame:
    """Per surface and family: the finest mesh's structure, and the order of the median parallelogram deviation."""
    rows = []
    for (s, fam), g in meshes.groupby(["surface", "family"], sort=False):
        per = g.groupby("level").mean(numeric_only=True).sort_values("eta")
        fine = per.iloc[0]
        delta_fit = fit_power_law(per["eta"], per["delta_median"], cfg.fit.n_finest)
        rows.append({"surface": s, "family": fam, "V_finest": int(fine["V"]), "eta_finest": float(fine["eta"]),
                     "share_valence6": float(fine["share_valence6"]),
                     "share_parallelogram": float(fine["share_parallelogram"]),
                     "delta_median": float(fine["delta_median"]), "delta_order": delta_fit.order,
                     "share_obtuse": float(fine["share_obtuse"]),
                     "share_Sp_nonpositive": float(fine["share_Sp_nonpositive"]),
                     "dist_max": float(g["dist_max"].max()), "dist_max_over_eta2": float(g["dist_max_over_eta2"].max()),
                     "on_surface": bool(g["on_surface"].iloc[0])})
    return pd.DataFrame(rows)


def _verdict(fits, s, fam, sc, sub="all", stat="median"):
    r = fits[(fits.surface == s) & (fits.family == fam) & (fits.scheme == sc) & (fits.subset == sub)
             & (fits.statistic == stat)]
    return r.iloc[0] if len(r) else None


def _tables(cfg: Config, surfaces, families, names, fits, structure) -> str:
    """meshers.md: the structure table and the verdict table (spliced into the README)."""
    abbrev = {s: s[0].upper() if s != "wobbly_torus" else "W" for s in surfaces}
    lines = ["# The meshes users have: structure and convergence", "",
             "Structure of the finest mesh of each family (valence 6, parallelogram criterion of Theorem 4.1 at "
             f"delta <= {fmt(cfg.parallelogram_tol)}, obtuse triangles, S_p <= 0: shares of vertices or triangles; "
             "delta order: the slope of the median parallelogram deviation against eta, 1 for a lattice image, 0 for "
             "an irregular mesh; off surface: the largest vertex distance from the surface over eta^2).", ""]
    rows = []
    for fam in families:
        g = structure[structure.family == fam]
        rows.append({"family": fam, "V (finest)": " / ".join(str(int(x)) for x in g["V_finest"]),
                     "valence 6": " / ".join(f"{100 * x:.0f} %" for x in g["share_valence6"]),
                     "parallelogram": " / ".join(f"{100 * x:.0f} %" for x in g["share_parallelogram"]),
                     "delta order": " / ".join(fmt_order(x) for x in g["delta_order"]),
                     "obtuse": " / ".join(f"{100 * x:.0f} %" for x in g["share_obtuse"]),
                     "S_p <= 0": " / ".join(f"{100 * x:.1f} %" for x in g["share_Sp_nonpositive"]),
                     "off surface / eta^2": " / ".join(fmt(x, 2) for x in g["dist_max_over_eta2"])})
    lines += [f"Each cell: {' / '.join(surfaces)}.", "", md_table(pd.DataFrame(rows)), ""]
    lines += ["Convergence of the median error (order >= "
              f"{fmt(cfg.fit.min_order)} over the {cfg.fit.n_finest} finest resolutions): the surfaces on "
              f"which a scheme converges ({', '.join(f'{v} = {k}' for k, v in abbrev.items())}; '-' none), and its "
              "median order over the surfaces.", ""]
    rows = []
    for sc in names:
        row = {"scheme": sc, "estimates": curvature.get_scheme(sc).estimates}
        for fam in families:
            ok = [abbrev[s] for s in surfaces if (r := _verdict(fits, s, fam, sc)) is not None and r["converges"]]
            orders = [float(r["order"]) for s in surfaces if (r := _verdict(fits, s, fam, sc)) is not None]
            row[fam] = f"{''.join(ok) or '-'} ({fmt_order(np.nanmedian(orders) if orders else np.nan)})"
        rows.append(row)
    lines += [md_table(pd.DataFrame(rows))]
    return "\n".join(lines) + "\n"


def _plot(path, summary, surfaces, families, names):
    plt = mpl()
    from matplotlib.ticker import NullFormatter

    k_schemes = [s for s in names if curvature.get_scheme(s).estimates == "K"]
    fig, axs = plt.subplots(len(surfaces), len(families), figsize=(2.6 * len(families), 2.5 * len(surfaces)),
                            squeeze=False, sharey="row")
    for i, s in enumerate(surfaces):
        for j, fam in enumerate(families):
            ax = axs[i, j]
            g = summary[(summary.surface == s) & (summary.family == fam) & (summary.subset == "all")]
            for sc in k_schemes:
                gg = g[g.scheme == sc].sort_values("eta")
                ax.loglog(gg["eta"], gg["median"], ms=3, lw=1, label=sc, **scheme_style(sc))
            e = g["eta"]
            if len(e):
                e0, e1 = float(e.min()), float(e.max())
                ref = float(np.nanmedian(g["median"])) if g["median"].notna().any() else 1.0
                ax.loglog([e0, e1], [ref * (e0 / e1) ** 2, ref], "k:", lw=0.8)
            ax.set_title(f"{fam}\n{s}", fontsize=8)
            ax.xaxis.set_minor_formatter(NullFormatter())  # the minor labels of a short log axis overlap
            ax.tick_params(which="both", labelsize=6)
            ax.grid(True, which="both", alpha=0.3)
            if i == len(surfaces) - 1:
                ax.set_xlabel("mean edge length eta", fontsize=7)
            if j == 0:
                ax.set_ylabel("median |K_scheme - K|", fontsize=7)
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(8, len(labels)), fontsize=7)
    fig.suptitle("Median error of every Gaussian-curvature scheme on each mesh family (dotted: slope 2)", fontsize=10)
    save_figure(fig, path, tight_layout={"rect": (0, 0.07, 1, 0.97)})


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("meshers", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
