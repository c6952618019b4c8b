"""Table 2 of Xu & Xu (Section 7, second part): random triangulations of the unit sphere.

For every ``N`` of the config and every trial, ``N`` independent uniform points
on the unit sphere are triangulated by their convex hull
(:func:`curvature.generate.random_sphere`, faces outward) and every scheme of
``schemes:`` (any registered name or ``package.module:function``,
:func:`curvature.get_scheme`) is evaluated at every vertex
(:func:`curvature.mesh.vertex_curvature`).  The unit sphere has ``K = 1`` and
``H = 1`` (and ``k_min = k_max = 1``); each scheme is compared with
``Scheme.truth`` of these, so the error at vertex ``p_i`` is ``|G(p_i) - 1|``;
the paper's ``eps`` is its mean over the vertices, ``eta`` the mean length of the
(unique) edges.  Per trial we also keep the median, the 95th percentile and the
maximum over the vertices, and (pooled over the trials of one ``N``) the
per-vertex errors for the heavy-tail study (:mod:`experiments.paper.table2_analysis`).

Statistics over trials: a seeded percentile-bootstrap 95 % interval of the mean
(``ci_low``, ``ci_high``) and the central 95 % of single trials; the verdicts
come from these intervals (:func:`experiments.paper.table2_analysis.verdict_from_intervals`).

Seeds: trial ``t`` of size ``N`` uses ``derive_seeds(seed, trials_N, salt=(N,))[t]``
(:func:`experiments.core.runner.derive_seeds`), so a mesh depends only on
``(seed, N, t)``: not on ``n_jobs``, the backend, or the other sizes listed.

Usage::

    python -m experiments.paper.table2 --config configs/table2.yaml --out results/table2

writes ``errors.csv``, ``meshes.csv``, ``summary.csv``, ``tails.csv``, ``g5_starts.csv``,
``eta_normalised.csv``, ``seeds.csv`` (with ``replicate_seed``), ``voronoi.csv``,
``table2.md``, ``table2.tex``, ``comparison.md``, ``convergence.png``, ``heavy_tail.png``,
``triangulations.png`` and ``provenance.json`` into the output folder, atomically.
"""

from __future__ import annotations

import resource
import time
from pathlib import Path
from typing import Annotated, Optional, Union

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from curvature.mesh import mean_edge_length, unique_edges

from ..core.config import (
    MAX_LEVELS,
    MAX_TOTAL_VERTICES,
    MAX_TRIALS,
    ExistingFile,
    Fit,
    Float,
    Model,
    Runner,
    Schemes,
    Sizes,
    resolve_path,
)
from ..core.fitting import table_schemes
from ..core.outcome import Outcome, cli, write_outcome
from ..core.random_spheres import sphere_curvature, sphere_mesh, sphere_truth, trial_seeds
from ..core.runner import derive_seeds, run_tasks
from ..core.yamlfile import derived, experiment_loader

#: Most bootstrap resamples (``bootstrap.resamples``); each draws ``trials`` indices ((resamples, trials) int64 array).
MAX_RESAMPLES = 100_000

__all__ = [
    "Config",
    "RunConfig",
    "load_config",
    "obtuse_fraction",
    "error_stats",
    "run_trial",
    "trial_plan",
    "compute",
    "run",
    "main",
]


#: Salt of the bootstrap seeds: interval of size N uses derive_seeds(seed, 1, salt=(N, BOOTSTRAP_SALT))[0].
BOOTSTRAP_SALT = 0xB007

ERROR_COLUMNS = [
    "N", "trial", "seed", "eta", "scheme",
    "mean_abs_error", "median_abs_error", "p95_abs_error", "max_abs_error", "n_undefined",
]
MESH_COLUMNS = [
    "N", "trial", "seed", "n_vertices", "n_faces", "n_edges", "eta", "eta_std",
    "obtuse_fraction", "hull_time_s", "curvature_time_s", "worker_maxrss_mib",
]


class Bootstrap(Model):
    """Bootstrap interval of the mean over trials."""

    resamples: Annotated[int, Field(ge=100, le=MAX_RESAMPLES)] = 2000
    level: Annotated[Float, Field(ge=0.5, lt=1.0)] = 0.95  #: coverage of the intervals


class Fit2(Fit):
    """The 'asymptotic' order fit over the ``n_finest`` largest N (null: 3, or every N if fewer)."""

    n_finest: Optional[Annotated[int, Field(ge=2, le=MAX_LEVELS)]] = None


class Config(Runner):
    """``configs/table2*.yaml`` (cross-key checks: :meth:`_cross_keys`)."""

    N: Annotated[Sizes, Field(min_length=1)] = [30, 100, 400, 1300, 5000]  #: numbers of vertices (>= 4)
    trials: Union[int, list[int]] = 100  #: trials per N: one int, or one per entry of N
    schemes: Schemes  #: registered names or package.module:function (required)
    bootstrap: Bootstrap = Bootstrap()
    tail_fraction: Annotated[Float, Field(gt=0.0, lt=0.5)] = 0.001  #: worst vertices removed (heavy-tail study)
    published: Optional[ExistingFile] = "configs/published/table2.yaml"  #: the paper's Table 2, or null
    figure_scheme: Optional[str] = None  #: colours triangulations.png (null: G2 if run, else the first)
    figure_max_n: Annotated[int, Field(ge=0)] = 5000  #: draw trial 0 of every N <= this (0: no figure)
    g5_starts: Optional[bool] = None  #: G5 with every ring start (true needs G5; null: whenever G5 is run)
    g5_starts_trials: Optional[Annotated[int, Field(gt=0)]] = 20  #: ... on the first this many trials (null: all)
    fit: Fit2 = Fit2()
    #: a second master seed: every trial again with it, to show which figures are stable across seeds (null: none)
    replicate_seed: Optional[Annotated[int, Field(ge=0)]] = None
    #: check defect = spherical Voronoi area on trial 0 of every N up to this (0: no check; scipy's SphericalVoronoi)
    voronoi_check_max_n: Annotated[int, Field(ge=0, le=100_000)] = 5000

    @model_validator(mode="after")
    def _cross_keys(self):
        """``trials`` (one per N, each in [1, MAX_TRIALS], N x trials bounded), ``fit.n_finest`` (at most the number
        of N), ``figure_scheme`` (a scheme run, where a figure is drawn) and ``g5_starts`` (true needs G5)."""
        ns, trials = self.N, self.trials  # N: non-empty, every entry >= 4, no duplicates: checked by the field
        if isinstance(trials, int):
            trials = [trials] * len(ns)
        elif len(trials) != len(ns):
            raise ValueError(f"trials: a list must have one entry per N ({len(ns)} entries), got {len(trials)}")
        bad = [t for t in trials if t < 1]
        if bad:
            raise ValueError(f"trials: every entry must be >= 1, {bad[0]!r} is not")
        big = [t for t in trials if t > MAX_TRIALS]
        if big:
            raise ValueError(f"trials: every entry must be <= {MAX_TRIALS} (a bound on run time), {big[0]!r} is not")
        total = sum(n * t for n, t in zip(ns, trials))
        if total > MAX_TOTAL_VERTICES:
            raise ValueError(f"trials: N x trials adds up to {total:.3g} vertices, more than {MAX_TOTAL_VERTICES:.0e} "
                             f"(a bound on run time); reduce N or trials")
        fit_finest = self.fit.n_finest
        if fit_finest is not None and len(ns) >= 2 and fit_finest > len(ns):  # (one N: no order fit at all)
            raise ValueError(f"fit.n_finest: {fit_finest} exceeds the number of N ({len(ns)}); set fit.n_finest <= "
                             f"{len(ns)}")
        schemes = [r.name for r in table_schemes(self.schemes)]  # registered names (a:b -> b's registered name)
        figure = self.figure_scheme
        if figure is None:  # auto: G2 if run, else the first scheme (so --schemes never trips on it)
            figure = "G2" if "G2" in schemes else schemes[0]
        g5 = ("G5" in schemes) if self.g5_starts is None else self.g5_starts
        if self.figure_max_n > 0 and any(n <= self.figure_max_n for n in ns) and figure not in schemes:
            raise ValueError(f"figure_scheme: {figure!r} is not one of the configured schemes ({', '.join(schemes)})")
        if g5 and "G5" not in schemes:
            raise ValueError("g5_starts: true needs G5 in schemes")
        return self


class RunConfig(Config):
    """A checked :class:`Config` with the keys :func:`_derive` fills in or adds: what :func:`compute` runs (never
    read from a file)."""

    trials: list[int]  #: one entry per N
    fit: Fit2  #: ``n_finest`` an int
    figure_scheme: str
    g5_starts: bool
    scheme_specs: list[str]  #: the names as written (package.module:function), what the workers import


def _derive(cfg: Config) -> RunConfig:
    """The keys derived from a checked config: ``trials`` one entry per N; ``fit.n_finest`` (null: 3, or every N if
    fewer); ``figure_scheme`` (null: G2 if run, else the first scheme) and ``g5_starts`` (null: whether G5 is run);
    ``schemes`` the registered names, ``scheme_specs`` the names as written (what workers import)."""
    ns, trials = cfg.N, cfg.trials
    names = [r.name for r in table_schemes(cfg.schemes)]
    fit_finest = cfg.fit.n_finest
    return derived(
        cfg, RunConfig,
        trials=[trials] * len(ns) if isinstance(trials, int) else list(trials),
        fit=cfg.fit.model_copy(update={"n_finest": fit_finest if fit_finest is not None else max(2, min(3, len(ns)))}),
        # auto: G2 if run, else the first scheme (so --schemes never trips on it)
        figure_scheme=("G2" if "G2" in names else names[0]) if cfg.figure_scheme is None else cfg.figure_scheme,
        g5_starts=("G5" in names) if cfg.g5_starts is None else cfg.g5_starts,
        scheme_specs=list(cfg.schemes),
        schemes=names,
    )


#: ``load_config(path)`` (or a mapping): :class:`Config` with its cross-key checks, then :func:`_derive`.
load_config = experiment_loader(Config, _derive)


# --- per-trial measures --------------------------------------------------------


def obtuse_fraction(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Fraction of triangles with an angle > 90 degrees (where the mixed and circumcentric areas differ).

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray

    Returns
    -------
    float
        In ``[0, 1]``; a corner is obtuse when the dot product of its two edge vectors is negative.
    """
    v = np.asarray(vertices, dtype=np.float64)
    a, b, c = (v[np.asarray(faces)[:, k]] for k in range(3))
    da = np.einsum("ij,ij->i", b - a, c - a)
    db = np.einsum("ij,ij->i", a - b, c - b)
    dc = np.einsum("ij,ij->i", a - c, b - c)
    return float(np.mean((da < 0) | (db < 0) | (dc < 0)))


def error_stats(values: np.ndarray, exact: float = 1.0) -> dict:
    """Statistics of ``|values - exact|`` over the vertices where the scheme is defined.

    Parameters
    ----------
    values : (V,) float ndarray
        Pointwise curvature per vertex, NaN where undefined.
    exact : float

    Returns
    -------
    dict
        ``mean_abs_error``, ``median_abs_error``, ``p95_abs_error`` (linear
        interpolation, ``numpy.percentile``), ``max_abs_error`` over the finite
        entries (NaN if none) and ``n_undefined`` (the non-finite count).
    """
    err = np.abs(np.asarray(values, dtype=np.float64) - exact)
    ok = np.isfinite(err)
    n_bad = int(err.size - ok.sum())
    if not ok.any():
        nan = float("nan")
        return dict(mean_abs_error=nan, median_abs_error=nan, p95_abs_error=nan, max_abs_error=nan, n_undefined=n_bad)
    e = err[ok]
    med, p95 = np.percentile(e, [50.0, 95.0])
    return dict(
        mean_abs_error=float(e.mean()),
        median_abs_error=float(med),
        p95_abs_error=float(p95),
        max_abs_error=float(e.max()),
        n_undefined=n_bad,
    )


def _maxrss_mib(who=resource.RUSAGE_SELF) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0  # Linux: KiB


G5_START_COLUMNS = ["N", "trial", "seed", "eps5_smallest", "eps5_random", "eps5_start_mean", "eps5_best",
                    "eps5_worst", "start_spread_mean"]


def g5_start_study(vertices, faces, seed, n_threads: int | None = None) -> dict:
    """How much the paper's start-dependent G5 (Section 5) moves with the ring's first neighbour.

    Every ring (counter-clockwise about the outward normal) is evaluated with
    each of its ``n`` neighbours as ``p_1``.

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    seed : int
        For the random start (``numpy.random.default_rng(seed)``, one start per vertex).

    Returns
    -------
    dict
        Means over the vertices of ``|G5 - 1|`` with the smallest-index start
        (``eps5_smallest``: the mesh module's convention, equal to the main
        G5 column), a uniformly random start (``eps5_random``), averaged over
        the starts (``eps5_start_mean``), the best and the worst start per
        vertex (``eps5_best``, ``eps5_worst``), and the mean over vertices of
        ``max - min`` of G5 over the starts (``start_spread_mean``).
        Vertices with any undefined start are left out.
    """
    from curvature import ring_curvature
    from curvature.mesh import gather_rings, one_rings

    rng = np.random.default_rng([int(seed), 5])
    parts = {k: [] for k in ("smallest", "random", "mean", "best", "worst", "spread")}
    for n, (vids, ring_ids) in one_rings(vertices, faces).items():  # loop over distinct valences
        rings = gather_rings(vertices, vids, ring_ids)
        g = np.stack([ring_curvature(np.roll(rings, -k, axis=1), "G5", n_threads=n_threads) for k in range(n)],
                     axis=1)  # (M, n): start k
        ok = np.isfinite(g).all(axis=1)
        g = g[ok]
        e = np.abs(g - 1.0)
        parts["smallest"].append(e[:, 0])
        parts["random"].append(e[np.arange(len(e)), rng.integers(0, n, size=len(e))])
        parts["mean"].append(e.mean(axis=1))
        parts["best"].append(e.min(axis=1))
        parts["worst"].append(e.max(axis=1))
        parts["spread"].append(g.max(axis=1) - g.min(axis=1))
    out = {k: float(np.concatenate(v).mean()) for k, v in parts.items()}
    return dict(eps5_smallest=out["smallest"], eps5_random=out["random"], eps5_start_mean=out["mean"],
                eps5_best=out["best"], eps5_worst=out["worst"], start_spread_mean=out["spread"])


def g5_denominator_ratio(vertices, faces) -> np.ndarray:
    """``|2A - S_p| / S_p`` per vertex (G5's denominator relative to the Voronoi area), (V,); NaN off the rings.

    ``A`` is Section 5's quantity (:attr:`curvature.RingGeometry.area_g5`), ``S_p``
    the module (circumcentric Voronoi area); G5 divides by ``2A - S_p``, so vertices
    where this ratio is near 0 are where G5's error is large.
    """
    from curvature import RingGeometry
    from curvature.mesh import gather_rings, one_rings

    out = np.full(len(vertices), np.nan)
    for _, (vids, ring_ids) in one_rings(vertices, faces).items():
        g = RingGeometry(gather_rings(vertices, vids, ring_ids))
        with np.errstate(all="ignore"):
            out[vids] = np.abs(2.0 * g.area_g5 - g.module) / g.module
    return out


VORONOI_COLUMNS = ["N", "trial", "seed", "max_abs_diff", "max_rel_diff", "area_sum_minus_4pi", "eps2_voronoi",
                   "eps2"]


def voronoi_identity(vertices: np.ndarray, faces: np.ndarray) -> dict:
    """On the convex hull of points on the unit sphere, the angular defect at a vertex is its spherical Voronoi area.

    The face normals of the hull are the circumcentres of its (Delaunay) triangles on the
    sphere, i.e. the vertices of the spherical Voronoi diagram; the Gauss image of a vertex,
    whose area is its angular defect, is therefore exactly its Voronoi cell.  So G2 =
    ``A_sph / S_p`` and ``eps2 = mean |A_sph / S_p - 1|``: G2's error on a random sphere is the
    mismatch of the spherical and the planar (circumcentric) Voronoi areas.

    Parameters
    ----------
    vertices : (N, 3) float ndarray
        Points on the unit sphere (every one a hull vertex).
    faces : (2N - 4, 3) int ndarray
        Their convex hull, outward.

    Returns
    -------
    dict
        ``max_abs_diff`` (radians) and ``max_rel_diff`` of ``|defect - A_sph|`` over the
        vertices, ``area_sum_minus_4pi`` (``sum A_sph - 4 pi``), ``eps2_voronoi`` =
        ``mean |A_sph / S_p - 1|`` and ``eps2`` = ``mean |G2 - 1|`` (equal to rounding).
        ``A_sph`` from :meth:`scipy.spatial.SphericalVoronoi.calculate_areas`.
    """
    from scipy.spatial import SphericalVoronoi

    from curvature.mesh import vertex_curvature

    v = np.asarray(vertices, dtype=np.float64)
    a_sph = SphericalVoronoi(v, radius=1.0, center=np.zeros(3)).calculate_areas()
    d = vertex_curvature(v, faces, ["defect", "area_voronoi", "G2"])
    diff = np.abs(d["defect"] - a_sph)
    return dict(max_abs_diff=float(diff.max()), max_rel_diff=float((diff / a_sph).max()),
                area_sum_minus_4pi=float(a_sph.sum() - 4.0 * np.pi),
                eps2_voronoi=float(np.mean(np.abs(a_sph / d["area_voronoi"] - 1.0))),
                eps2=float(np.mean(np.abs(d["G2"] - 1.0))))


def run_trial(N: int, trial: int, seed: int, schemes, n_threads: int | None = None, g5_starts: bool = False) -> dict:
    """One trial: mesh, ``eta``, and the error statistics of every scheme.

    Parameters
    ----------
    schemes : sequence of str
        Registered names or ``package.module:function`` (imported here, so a
        worker process finds a plugin too).

    Returns
    -------
    dict
        ``mesh``: one row of ``meshes.csv``; ``errors``: one row of
        ``errors.csv`` per scheme (its registered name); ``g5_starts``: one row
        of ``g5_starts.csv`` (:func:`g5_start_study`) or None;
        ``vertex_errors``: registered name -> (N,) float32 ``|G - truth|`` per
        vertex (NaN where undefined); ``g5_denominator``: (N,)
        :func:`g5_denominator_ratio` when G5 is among the schemes, else None.
    """
    recs = table_schemes(schemes)
    t0 = time.perf_counter()
    v, f, vals, t_hull = sphere_curvature(N, seed, list(schemes), n_threads)
    t_curv = time.perf_counter() - t0 - t_hull
    eta, eta_std = mean_edge_length(v, f, return_std=True)
    mesh = dict(
        N=N, trial=trial, seed=seed, n_vertices=int(v.shape[0]), n_faces=int(f.shape[0]),
        n_edges=int(unique_edges(f).shape[0]), eta=eta, eta_std=eta_std,
        obtuse_fraction=obtuse_fraction(v, f), hull_time_s=t_hull, curvature_time_s=t_curv,
        worker_maxrss_mib=_maxrss_mib(),
    )
    truth = {r.name: sphere_truth(r, len(v)) for r in recs}
    rows = [dict(N=N, trial=trial, seed=seed, eta=eta, scheme=r.name, **error_stats(vals[r.name], truth[r.name]))
            for r in recs]
    verr = {r.name: np.abs(vals[r.name] - truth[r.name]).astype(np.float32) for r in recs}
    g5 = dict(N=N, trial=trial, seed=seed, **g5_start_study(v, f, seed, n_threads)) if g5_starts else None
    den = g5_denominator_ratio(v, f) if "G5" in verr else None
    return {"mesh": mesh, "errors": rows, "g5_starts": g5, "vertex_errors": verr, "g5_denominator": den}


def trial_plan(cfg: RunConfig) -> list[dict]:
    """The tasks of a checked config: one dict ``(N, trial, seed, schemes, n_threads)`` per trial, largest N first."""
    tasks = []
    # Worker processes share the 2 cores: one thread each; a single worker may use them all.
    n_threads = 1 if cfg.n_jobs > 1 and cfg.backend != "sequential" else None
    for n, t in zip(cfg.N, cfg.trials):
        for i, s in enumerate(trial_seeds(cfg.seed, n, t)):
            k = cfg.g5_starts_trials
            tasks.append(dict(N=n, trial=i, seed=s, schemes=tuple(cfg.scheme_specs),
                              n_threads=n_threads, g5_starts=cfg.g5_starts and (k is None or i < k)))
    # Largest meshes first: better load balance across workers.
    tasks.sort(key=lambda d: (-d["N"], d["trial"]))
    return tasks


def _trials(cfg: RunConfig, tasks: list, progress, desc: str):
    """Every trial of `tasks` (:func:`trial_plan`), then errors, meshes, pooled vertex errors, tails and summary."""
    from . import table2_tails as tails_

    results = run_tasks(run_trial, tasks, n_jobs=cfg.n_jobs, backend=cfg.backend, scheduler=cfg.scheduler,
                        desc=desc, progress=progress)
    meshes = pd.DataFrame([r["mesh"] for r in results], columns=MESH_COLUMNS).sort_values(["N", "trial"])
    errors = pd.DataFrame([row for r in results for row in r["errors"]], columns=ERROR_COLUMNS)
    order = {s: i for i, s in enumerate(cfg.schemes)}
    errors = errors.assign(_o=errors["scheme"].map(order)).sort_values(["N", "trial", "_o"]).drop(columns="_o")
    pooled = tails_.pool_vertex_errors(results)
    tails = tails_.tail_table(pooled, cfg.tail_fraction)
    return results, meshes.reset_index(drop=True), errors.reset_index(drop=True), pooled, tails


def _summary(cfg: RunConfig, errors, tails, published, seed: int):
    """:func:`experiments.paper.table2_analysis.summarize` with the bootstrap seeds of master `seed` and the tails."""
    from . import table2_analysis as analysis

    boot = {n: derive_seeds(seed, 1, salt=(n, BOOTSTRAP_SALT))[0] for n in cfg.N}
    alpha = {(r.N, r.scheme): r.tail_index for r in tails.itertuples()}
    summary = analysis.summarize(errors, published, cfg.schemes, bootstrap_seeds=boot,
                               resamples=cfg.bootstrap.resamples, level=cfg.bootstrap.level,
                               tail_index=alpha)
    # Per-vertex tail index of each cell (< 2: infinite variance, the interval of the mean is not reliable).
    return summary.merge(tails[["N", "scheme", "tail_index"]], on=["N", "scheme"], how="left"), boot


def compute(cfg: RunConfig, *, progress: bool | None = None, t_start: float | None = None) -> Outcome:
    """The paper's Table 2 on random spheres: every trial, the summary, the tables and the figures of a checked config.

    `t_start` (a ``time.perf_counter()`` value, default now) is where the
    wall time in ``comparison.md`` is counted from.
    """
    from . import table2_analysis as analysis
    from . import table2_plots as plots
    from . import table2_report as report
    from . import table2_tables as printed
    from . import table2_tails as tails_

    t_start = time.perf_counter() if t_start is None else t_start
    published = None
    if cfg.published is not None:
        published = analysis.load_published(resolve_path(cfg.published))
    tasks = trial_plan(cfg)
    total_vertices = sum(n * t for n, t in zip(cfg.N, cfg.trials))
    results, meshes, errors, pooled, tails = _trials(
        cfg, tasks, progress, f"table2 ({len(tasks)} meshes, {total_vertices:,} vertices)")
    t_trials = time.perf_counter() - t_start
    g5 = None
    if cfg.g5_starts:
        g5 = pd.DataFrame([r["g5_starts"] for r in results if r["g5_starts"] is not None], columns=G5_START_COLUMNS)
        g5 = g5.sort_values(["N", "trial"]).reset_index(drop=True)
    del results
    summary, boot = _summary(cfg, errors, tails, published, cfg.seed)
    fits = analysis.fit_orders(summary, cfg.fit.n_finest)
    normalised = analysis.eta_normalised(errors, published, summary, fits, boot,
                                       resamples=cfg.bootstrap.resamples, level=cfg.bootstrap.level)
    replicate = None
    if cfg.replicate_seed is not None:  # every trial again with another master seed: which figures are stable
        rcfg = cfg.model_copy(update=dict(seed=cfg.replicate_seed, g5_starts=False))
        _, _, rerr, rpooled, rtails = _trials(rcfg, trial_plan(rcfg), progress,
                                              f"table2 replicate ({len(tasks)} meshes)")
        rsummary, _ = _summary(rcfg, rerr, rtails, published, cfg.replicate_seed)
        replicate = tails_.seed_stability({cfg.seed: (summary, tails, errors),
                                           cfg.replicate_seed: (rsummary, rtails, rerr)})
        del rpooled
    voronoi = None
    vor_ns = [n for n in cfg.N if n <= cfg.voronoi_check_max_n]
    if vor_ns:
        rows = []
        for n in vor_ns:
            s0 = trial_seeds(cfg.seed, n, 1)[0]  # trial 0 of size n
            rows.append(dict(N=n, trial=0, seed=s0, **voronoi_identity(*sphere_mesh(n, s0))))
        voronoi = pd.DataFrame(rows, columns=VORONOI_COLUMNS)
    figures = {"convergence.png": lambda path: plots.convergence_plot(summary, published, fits, path)}
    tail_scheme = "G5" if "G5" in cfg.schemes else cfg.schemes[0]
    figures["heavy_tail.png"] = lambda path: plots.heavy_tail_plot(
        pooled, tail_scheme, cfg.tail_fraction, path, reference="G2" if "G2" in cfg.schemes else None,
        published=published, summary=summary)

    t_fig = time.perf_counter()
    fig_ns = [n for n in cfg.N if n <= cfg.figure_max_n]
    if fig_ns:
        seeds0 = {n: trial_seeds(cfg.seed, n, 1)[0] for n in fig_ns}
        drawn = []
        for n in fig_ns:
            v, f, vals, _ = sphere_curvature(n, seeds0[n], [cfg.figure_scheme])
            drawn.append((n, v, f, np.abs(vals[cfg.figure_scheme] - 1.0)))
        figures["triangulations.png"] = lambda path: plots.triangulations_plot(drawn, cfg.figure_scheme, path)
    t_fig = time.perf_counter() - t_fig
    wall = time.perf_counter() - t_start
    memory = {
        "self_maxrss_mib": _maxrss_mib(resource.RUSAGE_SELF),
        "children_maxrss_mib": _maxrss_mib(resource.RUSAGE_CHILDREN),
        "max_worker_maxrss_mib": float(meshes["worker_maxrss_mib"].max()),
        "note": "ru_maxrss (Linux, KiB -> MiB); children counts only terminated, waited-for children, "
        "so live pool workers report their own peak per task (max_worker_maxrss_mib)",
    }
    timing = {"trials_s": t_trials, "triangulations_figure_s": t_fig, "total_s": wall,
              "hull_time_s_sum": float(meshes["hull_time_s"].sum()),
              "curvature_time_s_sum": float(meshes["curvature_time_s"].sum())}
    tables = {"errors.csv": errors, "meshes.csv": meshes, "summary.csv": summary, "tails.csv": tails}
    if g5 is not None:
        tables["g5_starts.csv"] = g5
    if len(normalised):
        tables["eta_normalised.csv"] = normalised
    if replicate is not None:
        tables["seeds.csv"] = replicate
    if voronoi is not None:
        tables["voronoi.csv"] = voronoi
    texts = {
        "table2.md": printed.table_markdown(summary, published, cfg.schemes),
        "table2.tex": printed.table_latex(summary, published),
        "comparison.md": report.comparison_markdown(cfg, errors, meshes, summary, fits, published, timing=timing,
                                                    memory=memory, g5_starts=g5, tails=tails, pooled=pooled,
                                                    normalised=normalised, replicate=replicate, voronoi=voronoi),
    }
    seeds = {str(n): trial_seeds(cfg.seed, n, t) for n, t in zip(cfg.N, cfg.trials)}
    return Outcome(
        tables=tables, texts=texts, figures=figures, findings=None, seeds=seeds, float_format=None,
        extra=dict(
            seed_rule="trial t of size N: experiments.core.runner.derive_seeds(seed, trials_N, salt=(N,))[t]",
            bootstrap_seed_rule=f"intervals of size N: derive_seeds(seed, 1, salt=(N, {BOOTSTRAP_SALT}))[0]",
            bootstrap_seeds={str(n): b for n, b in boot.items()},
            timing=timing, peak_memory=memory, published=str(cfg.published) if cfg.published else None,
        ),
    )


def run(cfg: RunConfig, out: str | Path, *, config_path: str | None = None, progress: bool | None = None,
        t_start: float | None = None) -> Path:
    """Run the experiment of a checked config and write the results folder `out` atomically."""
    t_start = time.perf_counter() if t_start is None else t_start
    write_outcome(compute(cfg, progress=progress, t_start=t_start), Path(out), cfg, config_path, t_start)
    return Path(out)


main = cli("table2", Config, compute, load=load_config, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
