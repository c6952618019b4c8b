"""The leaderboard: the paper's schemes and the estimators of libigl, trimesh, VTK, MeshLab, gpytoolbox and
robust-laplacian on the same work.

Every scheme of ``schemes:`` (built-in, a peer of :mod:`curvature.peers`, or any
registered or ``package.module:function`` scheme, ring- or mesh-level) runs on
five protocols, each compared with :meth:`curvature.Scheme.truth` (signed ``H``
in the library's convention, ``+1`` on an outward unit sphere):

``regular``
    The paper's Table 1 regular vertices (:func:`curvature.regular_rings`,
    valences from the config, ``l1`` halving from ``coarsest``, ``a ~ U[-s, s]``,
    :func:`curvature.sampling.ring_truth`); ring-level schemes on the rings,
    mesh-level schemes on ``regular.patch_rings``-ring patches around them
    (:func:`curvature.sampling.regular_patch`,
    :mod:`experiments.core.patch_eval`).  Error: mean over the patches of
    ``|G - truth|``.
``sphere``
    Table 2's random unit spheres (:func:`experiments.core.random_spheres.sphere_curvature`,
    the same seeds rule, so with Table 2's master seed trial ``t`` of size ``N``
    is Table 2's mesh).  Error: mean over the vertices (and trials).
``ellipsoid``, ``torus``
    Random irregular meshes of :mod:`experiments.studies.surfaces`
    (:func:`experiments.studies.surfaces.mesh_errors`).  Error: median over the vertices.
``noise``
    Random spheres with radial noise ``sigma = c eta^p``
    (:func:`experiments.studies.noise_sampling.sphere_errors`); ``p = 0`` is the noiseless mesh.

Per (protocol, case, scheme) the error of the protocol's statistic is fitted
against the mean edge length ``eta`` over the finest levels
(:func:`experiments.core.fitting.fit_rows`, the one convergence verdict:
``converges`` = order >= ``fit.min_order``).  Schemes listed in ``slow:`` (default:
every registered scheme with :attr:`curvature.Scheme.slow`) run only on meshes of at
most ``slow_max_N`` vertices.

Speed: every scheme is timed on a random sphere of ``speed.N`` (10^6) vertices:
built-ins through :func:`curvature.vertex_curvature`, mesh-level schemes by
calling their function.  A scheme whose time on a ``speed.pilot_N`` sphere
predicts more than ``speed.budget_s`` at ``speed.N`` runs at the largest size it
handles in that budget among ``pilot_N``, ``N/10``, ``N/4``, ``N/2`` (predicted linearly
from the pilot, with a margin: at most ``speed.margin`` of the budget), and
its time is scaled linearly to ``speed.N`` (``scaled`` = True in ``speed.csv``).  Schemes that share
one library call (the four ``igl_quadric_*``) are timed once.

Tuning (``tuning:``): a scheme with a parameter declares it by a *factory*
``f(value)`` / ``f(**params)`` that registers the scheme(s) for that value and
returns their records, ``f()`` being the default (:func:`tuning_variants`;
the peers' are :func:`curvature.peers.make_igl_quadric`,
:func:`~curvature.peers.make_trimesh_ball`, :func:`~curvature.peers.make_meshlab_principal`,
:func:`~curvature.peers.make_meshlab_apss`; a user's factory is named the same
way, ``package.module:function``).  Each entry's grid is swept for the
quantities whose default scheme is in ``schemes:``; every variant runs on every
protocol (slow ones up to ``slow_max_N``).  Per (family, quantity, protocol,
case) the tuned variant is chosen by :data:`SELECTION` (on the next-to-finest
level, reported at the finest), and ``tuning.csv`` / ``leaderboard.md`` show the
default and the tuned variant, each labelled with its parameter.  The entries,
the variants and the rule are recorded in ``provenance.json``.

Outputs (``results/leaderboard``): ``summary.csv`` (scheme, library, quantity,
protocol, case, size, eta, error_mean, error_median, order, converges, ...,
parameter, variant), ``levels.csv`` (every level), ``speed.csv`` (scheme,
library, vertices, seconds, measured size and time; the swept variants are not
timed), ``agreement.csv`` (every adapter against the built-in it reproduces,
:data:`curvature.peers.EQUIVALENT`), ``tuning.csv``, ``leaderboard.md`` (one
table per quantity: K, H, principal; then the tuned peers), the figures
``leaderboard_K.png``, ``leaderboard_H.png``, ``leaderboard_principal.png``
(error against eta, one panel per protocol, every scheme in its
:func:`experiments.core.style.scheme_style`) and ``leaderboard_speed.png``
(sphere error against seconds per 10^6 vertices), ``findings.md`` ("which
estimator when", and which tuned parameter wins where), ``provenance.json``.

Run ``python -m experiments.studies.leaderboard --config configs/leaderboard.yaml --out results/leaderboard``.
"""

from __future__ import annotations

import time
import warnings
from typing import Annotated, Literal, Optional, Union

import pandas as pd
from pydantic import model_validator

import curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    MAX_VALENCE,
    MAX_VERTICES,
    Coefficients,
    Field,
    Fit,
    Float,
    Levels,
    Model,
    NonNegative,
    PatchRings,
    Positive,
    Runner,
    Trials,
    Valences,
    check,
    level_values,
    nonempty,
)
from ..core.outcome import Outcome, cli
from ..core.patch_eval import (
    GUARD_SAMPLES,
    REGULAR_CONSTRUCTION,
    guard_rng,
    patch_section,
    regular_guard,
)
from ..core.random_spheres import trial_seeds
from ..core.runner import derive_seeds, run_tasks
from ..core.schemes import (
    default_schemes,
    peer_schemes_check,
    study_schemes,
)
from ..core.yamlfile import experiment_loader
from .leaderboard_report import _findings, _plot_quantity, _plot_speed, _quantities, leaderboard_markdown
from .leaderboard_tasks import (
    EQUIVALENT_COLUMNS,
    PROTOCOLS,
    _levels,
    _library,
    _peers,
    _task,
    summarize,
)
from .leaderboard_tuning import SELECTION, _tuning_findings, tuning_markdown, tuning_table, tuning_variants
from .surfaces import ellipsoid_check, torus_check  # one bound for both studies: the surfaces study's


def slow_schemes() -> list[str]:
    """Every registered scheme with ``Scheme.slow`` (the default ``slow:``): the quadric fits, trimesh's H ball,
    plugins."""
    _peers()
    return [s for s in curvature.list_schemes(estimates=...) if curvature.get_scheme(s).slow]


Sizes = Annotated[nonempty(Annotated[int, Field(ge=4, le=MAX_VERTICES)]), check(lambda xs: _distinct(xs))]
Sizes100 = Annotated[nonempty(Annotated[int, Field(ge=100, le=MAX_VERTICES)]), check(lambda xs: _distinct(xs))]


def _distinct(xs):
    return next((f"{x!r} is listed twice" for k, x in enumerate(xs) if x in xs[:k]), None)


class Regular(Model):
    """Table 1's regular vertices: ``a ~ U[-scale, scale]``, ``l1`` over the levels."""

    valences: Valences = list(range(3, 11))
    M: Annotated[int, Field(gt=0, le=1_000_000)] = 200  #: random patches per valence
    coefficients: Coefficients = Coefficients(scale=10.0)
    levels: Levels = Levels()
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the patches on which mesh-level schemes run (patch_eval)


class Sphere(Model):
    N: Sizes = [30, 100, 400, 1300, 5000, 20000, 100000]  #: vertex counts
    trials: Trials | nonempty(Trials) = 2  #: one count, or one per N


class Ellipsoid(Model):
    axes: Annotated[list[Positive], check(ellipsoid_check)] = [1.0, 1.5, 2.0]  #: semi-axes (surfaces.ellipsoid_check)
    N: Sizes100 = [1000, 4000, 16000, 64000]
    trials: Trials = 1


class Torus(Model):
    R: Positive = 1.0  #: major radius
    r: Positive = 0.4  #: minor radius (< R)
    N: Sizes100 = [1000, 4000, 16000, 64000]
    trials: Trials = 1


class Noise(Model):
    N: Sizes = [1000, 4000, 16000, 64000]
    trials: Trials = 1
    powers: nonempty(Literal[1, 2, 3]) = [2, 3]  #: p in sigma = c eta^p
    c: nonempty(Positive) = [0.5]  #: c in sigma = c eta^p; sigma <= one edge length of the smallest N (noise.MAX_NOISE)


class LeaderboardFit(Fit):
    #: levels with error <= this x mean |truth| are at rounding: not fitted; all of them there = exact
    rounding_floor: NonNegative = 1e-6


class Speed(Model):
    N: Annotated[int, Field(ge=100, le=MAX_VERTICES)] = 1_000_000  #: vertices of the timing sphere
    pilot_N: Annotated[int, Field(ge=100, le=MAX_VERTICES)] = 100_000  #: vertices of the pilot sphere
    budget_s: Positive = 30.0  #: seconds a scheme may take at speed.N
    margin: Annotated[Float, Field(ge=0.01, le=1.0)] = 0.5  #: a size is used if the pilot predicts <= margin x budget


class Plot(Model):
    regular_valence: Annotated[int, Field(ge=3, le=MAX_VALENCE)] = 6  #: valence drawn for the regular protocol


Scalar = Union[int, Float, str]


class Tuning(Model):
    """One ``tuning:`` entry: a factory (``package.module:function``) and the grid it is swept over."""

    factory: str
    grid: Annotated[nonempty(Union[Scalar, dict[str, Scalar]]), check(lambda xs: _distinct(xs))]


class Config(Runner):
    """``configs/leaderboard.yaml``."""

    #: registered names (peers included) or package.module:function; default: every registered pointwise scheme
    schemes: Optional[Annotated[nonempty(str), check(_distinct), check(peer_schemes_check)]] = None
    #: registered names run only on meshes of <= slow_max_N vertices; default: every registered scheme with slow=True
    slow: Optional[list[str]] = None
    slow_max_N: Annotated[int, Field(ge=4, le=MAX_VERTICES)] = 20000
    protocols: Annotated[nonempty(Literal[PROTOCOLS]), check(_distinct)] = list(PROTOCOLS)
    regular: Regular = Regular()
    sphere: Sphere = Sphere()
    ellipsoid: Ellipsoid = Ellipsoid()
    torus: Torus = Torus()
    noise: Noise = Noise()
    fit: LeaderboardFit = LeaderboardFit()
    speed: Speed = Speed()
    plot: Plot = Plot()
    #: parameter sweeps (tuning_variants): the default and the tuned value of each family, per protocol
    tuning: list[Tuning] = []

    @model_validator(mode="after")
    def _checks(self):
        if self.tuning:
            _peers()
            tuning_variants([t.model_dump() for t in self.tuning])
        if "torus" in self.protocols:
            torus_check(self.torus, min(self.torus.N))
        if "noise" in self.protocols:
            from ..core.random_spheres import sphere_edge_length
            from .noise import noise_check

            n = min(self.noise.N)
            if msg := noise_check(self.noise.c, self.noise.powers, sphere_edge_length(n), f"noise.N = {n}"):
                raise ValueError(f"noise.c: {msg}")
        t = self.sphere.trials
        if isinstance(t, list) and len(t) != len(self.sphere.N):
            raise ValueError(f"sphere.trials: one count per N ({len(self.sphere.N)}), got {len(t)}")
        return self


# --- speed ---------------------------------------------------------------------------------------------------------
def _time_once(rec, v, f) -> float:
    from curvature.evaluate import readonly_inputs
    from curvature.peers import clear_cache

    clear_cache()
    args = readonly_inputs((v, f))  # as every scheme call: a plugin cannot change the mesh the next one times
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if rec.level == "mesh" and not rec.builtin:
            rec.func(*args)
        else:
            curvature.vertex_curvature(v, f, rec.name)
    return time.perf_counter() - t0


#: Schemes served by another scheme's library call (timed once, under the first name).
def _shared_call(name: str) -> str | None:
    from curvature.peers import LIBRARY

    if LIBRARY.get(name) == "libigl" and name.startswith("igl_quadric") and not name.endswith("_K"):
        base = name.rsplit("_", 2 if name.endswith(("k_min", "k_max")) else 1)[0]
        return f"{base}_K"
    return None


def speed_table(schemes: list, cfg: Config, seed: int) -> pd.DataFrame:
    """Seconds of every scheme on a ``speed.N``-vertex random sphere (measured, or scaled from a smaller one)."""
    from ..core.random_spheres import sphere_mesh

    sp = cfg.speed
    n_full, n_pilot, budget = sp.N, min(sp.pilot_N, sp.N), sp.budget_s
    seeds = derive_seeds(seed, 1, salt=(0x5EED,))[0]
    ladder = sorted({n_pilot, *(n for n in (n_full // 10, n_full // 4, n_full // 2, n_full) if n > n_pilot)})
    meshes: dict[int, tuple] = {}

    def mesh(n):  # one random sphere per size, made when first needed
        if n not in meshes:
            meshes[n] = sphere_mesh(n, trial_seeds(seeds, n, 1)[0])
        return meshes[n]

    recs = study_schemes(schemes)
    warm = sphere_mesh(500, trial_seeds(seeds, 500, 1)[0])
    for rec in recs:  # import each library and build its caches before any timing
        _time_once(rec, *warm)
    rows, done = [], {}
    for rec in recs:
        lib = _library(rec)
        shared = _shared_call(rec.name)
        if shared in done:
            r = dict(done[shared])
            r.update(scheme=rec.name, note=f"same igl.principal_curvature call as {shared}")
            rows.append(r)
            continue
        t_pilot = _time_once(rec, *mesh(n_pilot))
        # the largest size of the ladder (pilot, N/10, N/4, N/2, N) the pilot predicts within the budget, with a
        # margin (a linear prediction from the pilot is optimistic for superlinear or cache-bound codes)
        fits = [n for n in ladder if n == n_pilot or t_pilot * n / n_pilot <= sp.margin * budget]
        n = max(fits)
        t = t_pilot if n == n_pilot else _time_once(rec, *mesh(n))
        row = {
            "scheme": rec.name,
            "library": lib,
            "vertices": n_full,
            "seconds": t * n_full / n,
            "measured_vertices": n,
            "measured_seconds": t,
            "scaled": n != n_full,
            "pilot_vertices": n_pilot,
            "pilot_seconds": t_pilot,
            "call": "curvature.vertex_curvature"
            if rec.builtin or rec.level == "ring"
            else f"{rec.module}.{rec.func.__name__}",
            "note": "",
        }
        rows.append(row)
        done[rec.name] = row
    return pd.DataFrame(rows)


def compute(cfg: Config) -> Outcome:
    """Every scheme on the five protocols, and its speed on a 10^6-vertex sphere."""
    tuning = [t.model_dump() for t in cfg.tuning]  # plain data: the workers' task arguments, the provenance
    _peers(tuning)
    variants = tuning_variants(tuning) if tuning else []
    swept = {v["scheme"] for v in variants if not v["default"]}
    specs = list(dict.fromkeys(cfg.schemes or [s for s in default_schemes() if s not in swept]))
    recs = study_schemes(specs)
    names = [r.name for r in recs]
    # a family is tuned for the quantities whose default scheme is listed (so --schemes with other schemes runs none);
    # its variants not listed in schemes: run on every protocol too, shown in the tuning table only
    tuned_defaults = {(v["family"], v["quantity"]) for v in variants if v["default"] and v["scheme"] in names}
    variants = [v for v in variants if (v["family"], v["quantity"]) in tuned_defaults]
    extra = list(dict.fromkeys(v["scheme"] for v in variants if v["scheme"] not in names))
    specs_all, recs_all = specs + extra, recs + study_schemes(extra)
    if cfg.slow is None:  # after study_schemes: plugins named in schemes: are registered by now
        cfg = cfg.model_copy(update={"slow": slow_schemes()})
    slow = set(cfg.slow)
    cap = cfg.slow_max_N
    protos = list(dict.fromkeys(cfg.protocols))

    def at(n):  # the config strings of the schemes run on a mesh of n vertices
        return [s for s, r in zip(specs_all, recs_all) if n <= cap or r.name not in slow]

    tasks = []
    if "regular" in protos:
        reg = cfg.regular
        l1s = [float(x) for x in level_values(reg.levels)]
        for n, sd in zip(reg.valences, derive_seeds(cfg.seed, len(reg.valences), salt=(1,))):
            tasks.append(({"kind": "regular", "n": n, "M": reg.M, "coeff_range": reg.coefficients.scale,
                           "l1s": l1s, "schemes": specs_all, "seed": sd, "patch_rings": reg.patch_rings,
                           "tuning": tuning}, reg.M * len(l1s) * n * reg.patch_rings ** 2))  # ~ patch vertices
    if "sphere" in protos:
        sph = cfg.sphere
        trials = sph.trials if isinstance(sph.trials, list) else [sph.trials] * len(sph.N)
        if len(trials) != len(sph.N):
            raise ValueError(f"sphere.trials: a list must have one entry per N ({len(sph.N)}), got {len(trials)}")
        for N, t in zip(sph.N, trials):
            for i, sd in enumerate(trial_seeds(cfg.seed, N, t)):  # Table 2's rule
                tasks.append(({"kind": "sphere", "N": N, "trial": i, "seed": sd, "schemes": at(N), "tuning": tuning},
                              N))
    for surface in ("ellipsoid", "torus"):
        if surface in protos:
            sc = getattr(cfg, surface)
            for N in sc.N:
                for i, sd in enumerate(
                    derive_seeds(cfg.seed, sc.trials, salt=(2 if surface == "ellipsoid" else 3, N))
                ):
                    tasks.append(({"kind": "surface", "surface": surface, "N": N, "trial": i, "seed": sd,
                                   "schemes": at(N), "axes": tuple(cfg.ellipsoid.axes), "R": cfg.torus.R,
                                   "r": cfg.torus.r, "tuning": tuning}, 2 * N))
    if "noise" in protos:
        nz = cfg.noise
        cases = [(0, 0.0)] + [(int(p), float(c)) for p in sorted(set(nz.powers)) for c in sorted(set(nz.c))]
        for N in nz.N:
            for i, sd in enumerate(derive_seeds(cfg.seed, nz.trials, salt=(4, N))):
                tasks.append(({"kind": "noise", "N": N, "trial": i, "cases": cases, "seed": sd, "schemes": at(N),
                               "tuning": tuning}, N * len(cases)))
    moved = {}
    if "regular" in protos:
        g_a = guard_rng(cfg.seed).uniform(-reg.coefficients.scale, reg.coefficients.scale,
                                             (GUARD_SAMPLES, 3))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # MeshLab's aborts: NaN
            moved = regular_guard(specs, reg.valences, l1s, reg.patch_rings, g_a, where="leaderboard")
    tasks.sort(key=lambda t: -t[1])  # largest first: the two workers stay busy
    t0 = time.perf_counter()
    results = run_tasks(_task, [t for t, _ in tasks], n_jobs=cfg.n_jobs, backend=cfg.backend,
                        scheduler=cfg.scheduler, desc="leaderboard")
    t_protocols = time.perf_counter() - t0
    rows = [r for res in results for r in (res if isinstance(res, list) else res["rows"])]
    agree = pd.DataFrame([a for res in results if isinstance(res, dict) for a in res.get("agree", [])],
                         columns=EQUIVALENT_COLUMNS)
    levels = _levels(rows)
    summary = summarize(levels, recs_all, cfg)
    label = {v["scheme"]: v["parameter"] for v in variants}
    summary["parameter"] = summary.scheme.map(lambda s: label.get(s, ""))  # the tuning label, "" if not tuned
    summary["variant"] = ~summary.scheme.isin(names)  # a swept variant, not in schemes: (tuning table only)
    order = {s: i for i, s in enumerate(names + extra)}
    summary = summary.assign(_p=summary.protocol.map({p: i for i, p in enumerate(PROTOCOLS)}),
                             _s=summary.scheme.map(order)).sort_values(["_p", "case", "_s"]).drop(columns=["_p", "_s"])
    summary = summary.reset_index(drop=True)
    t1 = time.perf_counter()
    speed = speed_table(specs, cfg, cfg.seed)
    t_speed = time.perf_counter() - t1
    tuned = tuning_table(levels, summary, variants, cfg)
    texts = {"leaderboard.md": leaderboard_markdown(summary, speed, names, cfg) + tuning_markdown(tuned, cfg)}
    listed = summary[summary.scheme.isin(names)]
    findings = _findings(cfg, listed, speed, agree, names, protos) + _tuning_findings(tuned, cfg)
    if "regular" in protos:
        findings += patch_section(specs, cfg.regular.patch_rings, moved, REGULAR_CONSTRUCTION)
    figures = {f"leaderboard_{q}.png": (lambda path, q=q: _plot_quantity(path, q, levels, listed, names, cfg, protos))
               for q in _quantities(listed)}
    figures["leaderboard_speed.png"] = lambda path: _plot_speed(path, listed, speed, names)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": levels, "speed.csv": speed, "agreement.csv": agree,
                "tuning.csv": tuned},
        figures=figures,
        findings=findings, texts=texts, float_format=None,
        seeds={"master": cfg.seed, "rule": "sphere trial t of size N: derive_seeds(seed, trials, salt=(N,))[t] "
               "(Table 2's rule); regular: salt (1,); ellipsoid (2, N); torus (3, N); noise (4, N); speed (0x5EED,)"},
        extra={"timing": {"protocols_s": round(t_protocols, 2), "speed_s": round(t_speed, 2)},
               "slow_schemes": sorted(slow),  # the slow: list used (the registry's when the config gives none)
               "tuning": {"entries": tuning, "variants": variants, "selection": SELECTION}},
        # accuracy only: a finite time is no result (check_results refuses a scheme whose every error is NaN/inf)
        result_columns={"summary.csv": ["error_mean", "error_median", "order"]},
    )


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


def main(argv=None) -> int:
    _peers()
    return cli("leaderboard", Config, compute, argv)


if __name__ == "__main__":
    raise SystemExit(main())
