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
    (:func:`experiments.studies.noise.sphere_errors`); ``p = 0`` is the noiseless mesh.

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
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
import pandas as pd
from pydantic import model_validator

import curvature
from curvature.sampling import regular_patch

from ..core.fitting import fit_rows, orientation_signed, sign_hint
from ..core.outcome import Outcome, cli
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order
from ..core.schemes import (default_schemes, import_object, peer_schemes_check, register_peers, schemes_check, spec_names,
                            study_schemes)
from ..core.config import (
    DEFAULT_PATCH_RINGS, MAX_VALENCE, MAX_VERTICES, Coefficients, Field, Fit, Float, Levels, Model, NonNegative,
    PatchRings, Positive, Runner,
    Trials, Valences, check, level_values, nonempty,
)
from ..core.random_spheres import trial_seeds
from ..core.runner import derive_seeds, run_tasks
from ..core.patch_eval import GUARD_SAMPLES, REGULAR_CONSTRUCTION, evaluate_on_patches, guard_rng, patch_section
from ..core.patch_eval import regular_guard
from .surfaces import ellipsoid_check, torus_check  # one bound for both studies: the surfaces study's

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
        tuning_variants(tuning)


# --- tuning: a factory per parameterised scheme, swept over a grid ----------------------------------------------
def _records(out, spec: str, label: str) -> list:
    """A factory's return value (dict of Scheme, list of Scheme or one Scheme) as a list of Scheme."""
    vals = list(out.values()) if isinstance(out, dict) else list(out) if isinstance(out, (list, tuple)) else [out]
    if not vals or not all(isinstance(r, curvature.Scheme) for r in vals):
        raise ValueError(f"factory {spec!r} ({label}): must return registered curvature.Scheme records (a dict, a "
                         f"list or one), got {type(out).__name__}")
    return vals


def _label(params: dict) -> str:
    return ", ".join(f"{k}={fmt(v) if isinstance(v, float) else v}" for k, v in params.items())


def tuning_variants(tuning) -> list[dict]:
    """Every scheme the ``tuning:`` entries ask for: each factory at its default and at every grid item.

    The one mechanism by which a scheme (a peer's or a user's) declares a
    parameter: a *factory* ``f(value)`` or ``f(**params)`` that registers the
    scheme(s) for that parameter and returns their :class:`curvature.Scheme`
    records (a dict by quantity, a list, or one record), as
    :func:`curvature.peers.make_igl_quadric` does.  ``f()`` is the default;
    a grid item is a value for the factory's first parameter, or a mapping of
    keyword arguments.

    Parameters
    ----------
    tuning : list of dict
        ``{"factory": "package.module:function", "grid": [...]}`` entries.

    Returns
    -------
    list of dict
        One per (entry, grid item, quantity): ``family`` (the default
        record's name without its quantity), ``factory``, ``quantity``,
        ``scheme`` (registered name), ``parameter`` (label such as
        ``radius=2``), ``default`` (bool).  Items that give the default's
        schemes are folded into the default.

    Raises
    ------
    ValueError
        One line naming the entry and grid item (unimportable factory, a
        parameter the factory refuses, or a return value that is not records).
    """
    import inspect

    rows = []
    for i, t in enumerate(tuning):
        spec = t["factory"]
        try:
            fac = import_object(spec)
            first = next(iter(inspect.signature(fac).parameters.values()), None)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"tuning[{i}]: {exc}") from None
        if first is None or first.default is inspect.Parameter.empty:
            raise ValueError(f"tuning[{i}]: factory {spec!r} must take its parameter with a default (f(value=...))")
        calls = [({}, {first.name: first.default})] + [
            (dict(g), dict(g)) if isinstance(g, dict) else ({first.name: g}, {first.name: g}) for g in t["grid"]]
        seen, family = {}, None
        for j, (kw, shown) in enumerate(calls):
            where = f"tuning[{i}]" + (f".grid[{j - 1}]" if j else " (default)")
            try:
                recs = _records(fac(**kw), spec, _label(shown))
            except (ValueError, TypeError) as exc:
                raise ValueError(f"{where}: {spec}({_label(shown)}): {' '.join(str(exc).split())}") from None
            if j == 0:
                r0 = recs[0]
                family = r0.name[: -len(r0.estimates) - 1] if r0.estimates and r0.name.endswith("_" + r0.estimates) \
                    else r0.name
            key = tuple(r.name for r in recs)
            if key in seen:  # the default again (or an item listed twice): one variant
                continue
            seen[key] = j
            rows += [{"family": family, "factory": spec, "quantity": r.estimates, "scheme": r.name,
                      "parameter": _label(shown), "default": j == 0} for r in recs if r.estimates is not None]
    return rows


def slow_schemes() -> list[str]:
    """Every registered scheme with ``Scheme.slow`` (the default ``slow:``): the quadric fits, trimesh's H ball, plugins."""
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
    for l in l1s:  # a loop over levels: each level's patches are one mesh
        rings = curvature.regular_rings(a, n, float(l))
        etas.append(float(np.linalg.norm(rings[:, 0], axis=-1).mean()))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # MeshLab's aborts: NaN, counted as undefined
            vals.append(evaluate_on_patches(rings, list(schemes), lambda k, l=float(l): regular_patch(
                a, n, l, rings=k, separate=True), patch_rings))
    rows = []
    for rec in study_schemes(schemes):
        truth = rec.truth(exact)
        for k, l in enumerate(l1s):
            rows.append({"protocol": "regular", "case": f"n={n}", "level": k, "l1": float(l), "size": M,
                         "eta": etas[k], "scheme": rec.name, **_stats(np.abs(vals[k][rec.name] - truth), truth)})
    return rows


EQUIVALENT_COLUMNS = ["N", "trial", "scheme", "builtin", "max_abs_diff", "max_rel_diff", "max_diff_times_area"]


def sphere_task(N: int, trial: int, seed: int, schemes: list) -> dict:
    """One Table 2 sphere: error statistics of every scheme, and each adapter against the built-in it equals."""
    _peers()
    from curvature.peers import EQUIVALENT

    from ..core.random_spheres import sphere_curvature, sphere_truth
    from curvature.mesh import mean_edge_length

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
    """One noisy sphere per case (:func:`experiments.studies.noise.sphere_errors`)."""
    _peers()
    from .noise import sphere_errors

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


# --- speed ---------------------------------------------------------------------------------------------------------
def _time_once(rec, v, f) -> float:
    from curvature.peers import clear_cache
    from curvature.rings import readonly_inputs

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


def speed_table(schemes: list, cfg: dict, seed: int) -> pd.DataFrame:
    """Seconds of every scheme on a ``speed.N``-vertex random sphere (measured, or scaled from a smaller one)."""
    from ..core.random_spheres import sphere_mesh

    sp = cfg["speed"]
    n_full, n_pilot, budget = sp["N"], min(sp["pilot_N"], sp["N"]), sp["budget_s"]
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
        fits = [n for n in ladder if n == n_pilot or t_pilot * n / n_pilot <= sp["margin"] * budget]
        n = max(fits)
        t = t_pilot if n == n_pilot else _time_once(rec, *mesh(n))
        row = {"scheme": rec.name, "library": lib, "vertices": n_full, "seconds": t * n_full / n,
               "measured_vertices": n, "measured_seconds": t, "scaled": n != n_full,
               "pilot_vertices": n_pilot, "pilot_seconds": t_pilot,
               "call": "curvature.vertex_curvature" if rec.builtin or rec.level == "ring" else f"{rec.module}.{rec.func.__name__}",
               "note": ""}
        rows.append(row)
        done[rec.name] = row
    return pd.DataFrame(rows)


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


def summarize(levels: pd.DataFrame, recs: list, cfg: dict) -> pd.DataFrame:
    """One row per (protocol, case, scheme): the finest defined level and the power-law fit of the protocol's statistic."""
    by = {r.name: r for r in recs}
    rows = []
    nf, mo, floor = cfg["fit"]["n_finest"], cfg["fit"]["min_order"], cfg["fit"]["rounding_floor"]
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


def compute(cfg: dict) -> Outcome:
    """Every scheme on the five protocols, and its speed on a 10^6-vertex sphere."""
    _peers(cfg["tuning"])
    variants = tuning_variants(cfg["tuning"]) if cfg["tuning"] else []
    swept = {v["scheme"] for v in variants if not v["default"]}
    specs = list(dict.fromkeys(cfg["schemes"] or [s for s in default_schemes() if s not in swept]))
    recs = study_schemes(specs)
    names = [r.name for r in recs]
    # a family is tuned for the quantities whose default scheme is listed (so --schemes with other schemes runs none);
    # its variants not listed in schemes: run on every protocol too, shown in the tuning table only
    tuned_defaults = {(v["family"], v["quantity"]) for v in variants if v["default"] and v["scheme"] in names}
    variants = [v for v in variants if (v["family"], v["quantity"]) in tuned_defaults]
    extra = list(dict.fromkeys(v["scheme"] for v in variants if v["scheme"] not in names))
    specs_all, recs_all = specs + extra, recs + study_schemes(extra)
    if cfg["slow"] is None:  # after study_schemes: plugins named in schemes: are registered by now
        cfg = {**cfg, "slow": slow_schemes()}
    slow = set(cfg["slow"])
    cap = cfg["slow_max_N"]
    protos = list(dict.fromkeys(cfg["protocols"]))

    def at(n):  # the config strings of the schemes run on a mesh of n vertices
        return [s for s, r in zip(specs_all, recs_all) if n <= cap or r.name not in slow]

    tuning = cfg["tuning"]

    tasks = []
    if "regular" in protos:
        reg = cfg["regular"]
        l1s = [float(x) for x in level_values(reg["levels"])]
        for n, sd in zip(reg["valences"], derive_seeds(cfg["seed"], len(reg["valences"]), salt=(1,))):
            tasks.append(({"kind": "regular", "n": n, "M": reg["M"], "coeff_range": reg["coefficients"]["scale"],
                           "l1s": l1s, "schemes": specs_all, "seed": sd, "patch_rings": reg["patch_rings"],
                           "tuning": tuning}, reg["M"] * len(l1s) * n * reg["patch_rings"] ** 2))  # ~ patch vertices
    if "sphere" in protos:
        sph = cfg["sphere"]
        trials = sph["trials"] if isinstance(sph["trials"], list) else [sph["trials"]] * len(sph["N"])
        if len(trials) != len(sph["N"]):
            raise ValueError(f"sphere.trials: a list must have one entry per N ({len(sph['N'])}), got {len(trials)}")
        for N, t in zip(sph["N"], trials):
            for i, sd in enumerate(trial_seeds(cfg["seed"], N, t)):  # Table 2's rule
                tasks.append(({"kind": "sphere", "N": N, "trial": i, "seed": sd, "schemes": at(N), "tuning": tuning},
                              N))
    for surface in ("ellipsoid", "torus"):
        if surface in protos:
            sc = cfg[surface]
            for N in sc["N"]:
                for i, sd in enumerate(derive_seeds(cfg["seed"], sc["trials"], salt=(2 if surface == "ellipsoid" else 3, N))):
                    tasks.append(({"kind": "surface", "surface": surface, "N": N, "trial": i, "seed": sd,
                                   "schemes": at(N), "axes": tuple(cfg["ellipsoid"]["axes"]), "R": cfg["torus"]["R"],
                                   "r": cfg["torus"]["r"], "tuning": tuning}, 2 * N))
    if "noise" in protos:
        nz = cfg["noise"]
        cases = [(0, 0.0)] + [(int(p), float(c)) for p in sorted(set(nz["powers"])) for c in sorted(set(nz["c"]))]
        for N in nz["N"]:
            for i, sd in enumerate(derive_seeds(cfg["seed"], nz["trials"], salt=(4, N))):
                tasks.append(({"kind": "noise", "N": N, "trial": i, "cases": cases, "seed": sd, "schemes": at(N),
                               "tuning": tuning}, N * len(cases)))
    moved = {}
    if "regular" in protos:
        g_a = guard_rng(cfg["seed"]).uniform(-reg["coefficients"]["scale"], reg["coefficients"]["scale"],
                                             (GUARD_SAMPLES, 3))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # MeshLab's aborts: NaN
            moved = regular_guard(specs, reg["valences"], l1s, reg["patch_rings"], g_a, where="leaderboard")
    tasks.sort(key=lambda t: -t[1])  # largest first: the two workers stay busy
    t0 = time.perf_counter()
    results = run_tasks(_task, [t for t, _ in tasks], n_jobs=cfg["n_jobs"], backend=cfg["backend"],
                        scheduler=cfg["scheduler"], desc="leaderboard")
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
    speed = speed_table(specs, cfg, cfg["seed"])
    t_speed = time.perf_counter() - t1
    tuned = tuning_table(levels, summary, variants, cfg)
    texts = {"leaderboard.md": leaderboard_markdown(summary, speed, names, cfg) + tuning_markdown(tuned, cfg)}
    listed = summary[summary.scheme.isin(names)]
    findings = _findings(cfg, listed, speed, agree, names, protos) + _tuning_findings(tuned, cfg)
    if "regular" in protos:
        findings += patch_section(specs, cfg["regular"]["patch_rings"], moved, REGULAR_CONSTRUCTION)
    figures = {f"leaderboard_{q}.png": (lambda path, q=q: _plot_quantity(path, q, levels, listed, names, cfg, protos))
               for q in _quantities(listed)}
    figures["leaderboard_speed.png"] = lambda path: _plot_speed(path, listed, speed, names)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": levels, "speed.csv": speed, "agreement.csv": agree,
                "tuning.csv": tuned},
        figures=figures,
        findings=findings, texts=texts, float_format=None,
        seeds={"master": cfg["seed"], "rule": "sphere trial t of size N: derive_seeds(seed, trials, salt=(N,))[t] "
               "(Table 2's rule); regular: salt (1,); ellipsoid (2, N); torus (3, N); noise (4, N); speed (0x5EED,)"},
        extra={"timing": {"protocols_s": round(t_protocols, 2), "speed_s": round(t_speed, 2)},
               "slow_schemes": sorted(slow),  # the slow: list used (the registry's when the config gives none)
               "tuning": {"entries": cfg["tuning"], "variants": variants, "selection": SELECTION}},
        # accuracy only: a finite time is no result (check_results refuses a scheme whose every error is NaN/inf)
        result_columns={"summary.csv": ["error_mean", "error_median", "order"]},
    )


# --- tables ----------------------------------------------------------------------------------------------------------
#: How a tuned value is chosen (recorded in provenance and stated in findings.md).
SELECTION = ("per (family, quantity, protocol, case): the variant with the smallest error of the protocol's statistic "
             "at the selection level, the next-to-finest level that every variant of the family reached (the finest "
             "when there is only one: then the choice is best-on-test, flagged); its finest-level error and order "
             "are reported.  The finest level of the family is never used to select, but the fitted order includes "
             "the selection level.")

TUNING_COLUMNS = ["family", "quantity", "protocol", "case", "default_scheme", "default_parameter", "default_error",
                  "default_order", "default_converges", "tuned_scheme", "tuned_parameter", "tuned_error", "tuned_order",
                  "tuned_converges", "tuned_exact", "tuned_size", "selected_at", "selection_error", "best_on_test",
                  "n_variants"]


def tuning_table(levels: pd.DataFrame, summary: pd.DataFrame, variants: list, cfg: dict) -> pd.DataFrame:
    """The default and the tuned variant of every family, per (quantity, protocol, case) (:data:`SELECTION`)."""
    if not variants:
        return pd.DataFrame(columns=TUNING_COLUMNS)
    var = pd.DataFrame(variants)
    rows = []
    summ = summary.set_index(["scheme", "protocol", "case"])
    for (fam, q), g in var.groupby(["family", "quantity"], sort=False):
        members = list(g.scheme)
        label = dict(zip(g.scheme, g.parameter))
        default = g[g.default].scheme.iloc[0]
        lv = levels[levels.scheme.isin(members)]
        for (proto, case), h in lv.groupby(["protocol", "case"], sort=False):
            col = f"error_{STATISTIC[proto]}"
            key = "l1" if proto == "regular" else "size"
            h = h[np.isfinite(h[col])]
            # the levels every variant reached, finest (smallest eta) first
            per = h.groupby(key)[col].count()
            common = sorted(per[per == len(members)].index, reverse=key == "size")
            if not common:
                continue
            usable = common[1:]  # the finest level all variants reached is held out of the selection
            best_on_test = not usable
            sel = (usable or common)[0]
            at = h[h[key] == sel].set_index("scheme")[col]
            best = str(at.idxmin())
            d, b = summ.loc[(default, proto, case)], summ.loc[(best, proto, case)]
            rows.append({"family": fam, "quantity": q, "protocol": proto, "case": case,
                         "default_scheme": default, "default_parameter": label[default],
                         "default_error": _err(d), "default_order": d.order, "default_converges": bool(d.converges),
                         "tuned_scheme": best, "tuned_parameter": label[best], "tuned_error": _err(b),
                         "tuned_order": b.order, "tuned_converges": bool(b.converges), "tuned_exact": bool(b.exact),
                         "tuned_size": int(b["size"]), "selected_at": float(sel), "selection_error": float(at.min()),
                         "best_on_test": best_on_test, "n_variants": len(members)})
    return pd.DataFrame(rows, columns=TUNING_COLUMNS)


def _tcell(err, order, conv, exact=False) -> str:
    if not np.isfinite(err):
        return "n/a"
    if exact:
        return f"{fmt(err)} (exact)"
    return f"{fmt(err)} ({fmt_order(order)}{'' if conv else ', no'})"


def tuning_markdown(tuned: pd.DataFrame, cfg: dict) -> str:
    """One table per quantity: each family's default and tuned cell per protocol, labelled with the parameter."""
    if tuned.empty:
        return ""
    valence = f"n={cfg['plot']['regular_valence']}"
    t = tuned[(tuned.protocol != "regular") | (tuned.case == valence)]
    t = t[~t.case.str.startswith("p=0")]
    cols = list(dict.fromkeys(zip(t.protocol, t.case)))
    head = ["family", "choice"] + [f"{p}{' ' + c if c else ''}" for p, c in cols]
    lines = ["", "### Tuned peers: the default and the best swept parameter, per protocol", "",
             "Each family runs at its default and over the grid of its `tuning:` entry (configs/leaderboard.yaml).  "
             "Tuned: " + SELECTION + "  Cells: finest-level error (order; ', no' = does not converge) [parameter].  "
             f"regular: valence {valence[2:]} only (every valence: tuning.csv).  '*': best-on-test.", ""]
    for q in dict.fromkeys(t.quantity):
        sub = t[t.quantity == q]
        lines += [f"#### {q}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for fam, g in sub.groupby("family", sort=False):
            for which in ("default", "tuned"):
                cells = [fam, which]
                for p, c in cols:
                    r = g[(g.protocol == p) & (g.case == c)]
                    if r.empty:
                        cells.append("")
                        continue
                    r = r.iloc[0]
                    exact = bool(r.tuned_exact) and which == "tuned"
                    star = "*" if which == "tuned" and r.best_on_test else ""
                    cells.append(_tcell(r[f"{which}_error"], r[f"{which}_order"], r[f"{which}_converges"], exact)
                                 + f" [{r[f'{which}_parameter']}]{star}")
                lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _tuning_findings(tuned: pd.DataFrame, cfg: dict) -> str:
    """'Which choice wins where', from tuning.csv."""
    if tuned.empty:
        return ""
    lines = ["", "## Tuned peers: which parameter wins where", "", "Selection rule: " + SELECTION, ""]
    for (fam, q), g in tuned.groupby(["family", "quantity"], sort=False):
        g = g[~g.case.str.startswith("p=0")]
        if g.empty:
            continue
        parts = []
        for r in g.itertuples():
            where = f"{r.protocol}{' ' + r.case if r.case else ''}"
            if r.tuned_scheme == r.default_scheme:
                parts.append(f"{where}: the default [{r.default_parameter}] ({fmt(r.default_error)})")
            else:
                gain = r.default_error / r.tuned_error if r.tuned_error > 0 else np.inf
                parts.append(f"{where}: [{r.tuned_parameter}] {fmt(r.tuned_error)} against the default's "
                             f"{fmt(r.default_error)} ({fmt(gain)}x"
                             + (", converges where the default does not" if r.tuned_converges and not
                                r.default_converges else "") + (", best-on-test" if r.best_on_test else "") + ")")
        lines.append(f"- **{fam} {q}** ({int(g.n_variants.iloc[0])} variants): " + "; ".join(parts) + ".")
    return "\n".join(lines) + "\n"


def _cell(r) -> str:
    if r is None or r.n_levels_defined == 0:
        return "n/a"
    e = r.error_mean if r.statistic == "mean" else r.error_median
    if r.exact:
        return f"{fmt(e)} (exact)"
    return f"{fmt(e)} ({fmt_order(r.order)}{'' if r.converges else ', no'})"


def _regular_cell(g: pd.DataFrame) -> str:
    if g.empty or (g.n_levels_defined == 0).all():
        return "n/a"
    c = g[g.converges].assign(n=lambda d: d.case.str[2:].astype(int)).sort_values("n")
    if c.empty:
        return "none"
    return ",".join(f"{n}{'=' if e else ''}" for n, e in zip(c.n, c.exact))


def leaderboard_markdown(summary: pd.DataFrame, speed: pd.DataFrame, names: list, cfg: dict) -> str:
    """One table per quantity (K, H, principal): every scheme's cell per protocol and its time at 10^6 vertices."""
    sp = speed.set_index("scheme")
    protos = list(dict.fromkeys(summary.protocol))
    noise_cases = [c for c in dict.fromkeys(summary[summary.protocol == "noise"].case) if not c.startswith("p=0")]
    lines = ["### Leaderboard: the paper's schemes and the peer libraries on the same work", "",
             "Cells: error at the finest level (fitted order; ', no' = does not converge, order < "
             f"{fmt(cfg['fit']['min_order'])}; 'exact' = every level within {fmt(cfg['fit']['rounding_floor'])} x "
             "|truth|, i.e. rounding).  regular: valences n at which the scheme converges ('=': exact, to rounding) "
             "(mean |error| over patches); sphere: mean |error| over vertices at the largest N the scheme ran; "
             "ellipsoid, torus: median |error|; noise: mean |error| on noisy spheres; n/a: undefined everywhere "
             "(see findings.md).  Time: seconds on a 10^6-vertex random sphere (* scaled linearly from a smaller "
             "sphere).", ""]
    for q, ests in QUANTITIES.items():
        sub = summary[summary.estimates.isin(ests)]
        if sub.empty:
            continue
        cols = []
        if "regular" in protos:
            cols.append(("regular", None, "regular: converges at n"))
        for p in ("sphere", "ellipsoid", "torus"):
            if p in protos:
                cols.append((p, "", p))
        for c in noise_cases:
            cols.append(("noise", c, f"noise {c}"))
        head = ["scheme", "library"] + [c[2] for c in cols] + ["time (s)"]
        lines += [f"#### {q}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for s in [n for n in names if n in set(sub.scheme)]:
            g = sub[sub.scheme == s]
            cells = [s, g.library.iloc[0]]
            for p, c, _ in cols:
                if p == "regular":
                    cells.append(_regular_cell(g[g.protocol == "regular"]))
                else:
                    r = g[(g.protocol == p) & (g.case == c)]
                    cells.append(_cell(next(r.itertuples()) if len(r) else None))
            if s in sp.index:
                cells.append(fmt(sp.loc[s, "seconds"]) + ("*" if sp.loc[s, "scaled"] else ""))
            else:
                cells.append("")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


# --- figure ----------------------------------------------------------------------------------------------------------
#: Font sizes of the figures, in points (>= 10 at 100 %: 120 dpi).
FONT = {"title": 12, "label": 11, "tick": 10, "legend": 10}


def _quantities(summary: pd.DataFrame) -> list[str]:
    return [q for q, ests in QUANTITIES.items() if summary.estimates.isin(ests).any()]


def _style_log_axes(ax, title: str, xlabel: str) -> None:
    """The look of one log-log panel: title, labels and tick labels at :data:`FONT` (matplotlib labels minor ticks
    only where a panel spans less than a decade or two), a grid."""
    ax.set_title(title, fontsize=FONT["title"])
    ax.set_xlabel(xlabel, fontsize=FONT["label"])
    ax.tick_params(which="both", labelsize=FONT["tick"])
    ax.grid(True, which="both", alpha=0.25)


def _panels(levels, cfg, protos) -> list[tuple]:
    panels = []
    if "regular" in protos:
        n = cfg["plot"]["regular_valence"]
        panels.append(("regular", f"n={n}", f"regular vertex, n = {n} (mean)"))
    for p in ("sphere", "ellipsoid", "torus"):
        if p in protos:
            panels.append((p, "", f"{p} ({STATISTIC[p]})"))
    for c in dict.fromkeys(levels[levels.protocol == "noise"].case):
        if not c.startswith("p=0"):
            panels.append(("noise", c, f"noisy sphere, {c} (mean)"))
    return panels


def _plot_quantity(path, q, levels, summary, names, cfg, protos):
    """``leaderboard_<q>.png``: error against eta, one panel per protocol, every scheme estimating `q`."""
    from ..core.style import scheme_style

    plt = mpl()
    est_of = dict(zip(summary.scheme, summary.estimates))
    members = [n for n in names if est_of.get(n) in QUANTITIES[q]]
    panels = _panels(levels, cfg, protos)
    ncol = min(3, len(panels))
    nrow = -(-len(panels) // ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(5.2 * ncol + 3.2, 4.4 * nrow), squeeze=False)
    handles = {}
    for j, (p, c, title) in enumerate(panels):
        ax = axs.flat[j]
        g0 = levels[(levels.protocol == p) & (levels.case == c)]
        col = f"error_{STATISTIC[p]}"
        for n in members:
            g = g0[g0.scheme == n].sort_values("eta")
            ok = np.isfinite(g[col]) & (g[col] > 0)
            if ok.any():
                (h,) = ax.loglog(g["eta"][ok], g[col][ok], ms=5, lw=1.2, label=n, **scheme_style(n))
                handles.setdefault(n, h)
        _style_log_axes(ax, title, "mean edge length eta")
        if j % ncol == 0:
            ax.set_ylabel(f"|error| of {q}", fontsize=FONT["label"])
    for ax in list(axs.flat)[len(panels):]:
        ax.set_visible(False)
    order = [n for n in members if n in handles]
    fig.legend([handles[n] for n in order], order, loc="center right", fontsize=FONT["legend"], frameon=False,
               ncol=1 if len(order) <= 22 else 2)
    fig.suptitle(f"Leaderboard, {q}: error against mesh size per protocol (fixed style per scheme; peers dashed)",
                 fontsize=FONT["title"] + 1)
    save_figure(fig, path, tight_layout={"rect": (0, 0, 1 - 3.0 / (5.2 * ncol + 3.2), 1)})


def _plot_speed(path, summary, speed, names):
    """``leaderboard_speed.png``: sphere error (largest N each ran) against seconds per 10^6 vertices, per quantity."""
    from ..core.style import scheme_style

    plt = mpl()
    qs = _quantities(summary)
    fig, axs = plt.subplots(1, len(qs), figsize=(6.4 * len(qs), 5.6), squeeze=False)
    spd = speed.set_index("scheme")
    for ax, q in zip(axs.flat, qs):
        sph = summary[(summary.protocol == "sphere") & summary.estimates.isin(QUANTITIES[q])
                      & summary.scheme.isin(names)]
        for r in sph.itertuples():
            if r.scheme in spd.index and np.isfinite(r.error_mean) and r.error_mean > 0:
                st = scheme_style(r.scheme)
                x = spd.loc[r.scheme, "seconds"]
                ax.loglog(x, r.error_mean, marker=st["marker"], color=st["color"], ls="none", ms=7)
                ax.annotate(r.scheme, (x, r.error_mean), fontsize=FONT["tick"], xytext=(4, 2),
                            textcoords="offset points")
        _style_log_axes(ax, f"{q}: sphere error against time", "seconds per 10^6 vertices")
        ax.set_ylabel("mean |error|, largest N run", fontsize=FONT["label"])
    fig.suptitle("Leaderboard: accuracy against speed on random spheres", fontsize=FONT["title"] + 1)
    save_figure(fig, path)


# --- findings --------------------------------------------------------------------------------------------------------
def _best(sub: pd.DataFrame, col: str = None):
    """The row with the smallest finest-level error of its statistic (None if none is finite)."""
    if sub.empty:
        return None
    e = np.where(sub.statistic == "mean", sub.error_mean, sub.error_median)
    e = np.where(np.isfinite(e), e, np.inf)
    if not np.isfinite(e).any() or np.min(e) == np.inf:
        return None
    return sub.iloc[int(np.argmin(e))]


def _err(r) -> float:
    return float(r.error_mean if r.statistic == "mean" else r.error_median)


def _order_text(r) -> str:
    """A converging row's order for the prose: ``"exact"`` for a scheme at rounding level (never "nan")."""
    return "exact" if bool(r.exact) else fmt_order(r.order)


def _sign_hints(sub: pd.DataFrame) -> list[str]:
    """One line per signed scheme whose finest error on a protocol is near 2|truth| (fitting.sign_hint)."""
    out = []
    for r in sub.itertuples():
        scale = getattr(r, "truth_scale", 1.0)
        hint = sign_hint(_err(r), scale if np.isfinite(scale) else 1.0, orientation_signed(r.scheme))
        if hint:
            out.append(f"- **{r.scheme}, {r.protocol}{(' ' + r.case) if r.case else ''}**: {hint}.")
    return out


def _findings(cfg, summary, speed, agree, names, protos) -> str:
    sp = speed.set_index("scheme")
    reg = cfg["regular"]
    lines = [
        "# Leaderboard: which estimator when", "",
        f"{len(names)} schemes ({', '.join(names)}) on the protocols {', '.join(protos)}.  Errors against "
        "Scheme.truth (signed H: library convention, +1 on the outward unit sphere); orders fitted against eta over "
        f"the {cfg['fit']['n_finest']} finest levels, 'converges' = order >= {fmt(cfg['fit']['min_order'])}.  "
        f"Slow schemes ({', '.join(s for s in cfg['slow'] if s in names) or 'none'}) ran on meshes of at most "
        f"{cfg['slow_max_N']} vertices.  Every number below is computed from summary.csv, speed.csv and "
        "agreement.csv.", "",
    ]
    # 1. adapters that reproduce a built-in
    if len(agree):
        lines += ["## Adapters that reproduce a built-in", ""]
        tab2 = agree[agree.N <= 5000]
        for s, g in agree.groupby("scheme", sort=False):
            t = tab2[tab2.scheme == s]
            b = g.builtin.iloc[0]
            txt = (f"- **{s} = {b}**: on the Table 2 spheres (N <= 5000, {len(t)} meshes) the largest |difference| "
                   f"over all vertices is {fmt(t.max_abs_diff.max())} (relative {fmt(t.max_rel_diff.max())}); on all "
                   f"{len(g)} spheres up to N = {int(g.N.max())}: {fmt(g.max_abs_diff.max())} (relative "
                   f"{fmt(g.max_rel_diff.max())}).") if len(t) else (
                   f"- **{s} = {b}**: largest |difference| {fmt(g.max_abs_diff.max())} (relative "
                   f"{fmt(g.max_rel_diff.max())}) on {len(g)} spheres.")
            if b == "G4_mixed":
                txt += (f"  The difference times the mixed area stays below {fmt(g.max_diff_times_area.max())} rad: "
                        "the rounding of the angle defect, amplified where a vertex's area is tiny.")
            lines.append(txt)
        lines.append("")
    # 2. per quantity
    for q, ests in QUANTITIES.items():
        sub = summary[summary.estimates.isin(ests)]
        if sub.empty:
            continue
        lines += [f"## {q}", ""]
        if "regular" in protos:
            r = sub[sub.protocol == "regular"]
            conv = {s: sorted(int(c[2:]) for c in g[g.converges].case) for s, g in r.groupby("scheme", sort=False)}
            exact = {s: sorted(int(c[2:]) for c in g[g.exact].case) for s, g in r.groupby("scheme", sort=False)}
            undefined = [s for s, g in r.groupby("scheme", sort=False) if (g.n_levels_defined == 0).all()]
            most = max((len(v) for v in conv.values()), default=0)
            top = [s for s, v in conv.items() if len(v) == most and most > 0]
            n6 = r[r.case == f"n={cfg['plot']['regular_valence']}"]
            b6 = _best(n6[n6.converges]) if len(n6) else None
            lines.append(
                f"- **Regular vertices** (valences {', '.join(map(str, reg['valences']))}, M = {reg['M']}, "
                f"a ~ U[-{fmt(reg['coefficients']['scale'])}, {fmt(reg['coefficients']['scale'])}]): converging at the most valences "
                f"({most}): {', '.join(f'{s} (n = ' + ','.join(map(str, conv[s])) + ')' for s in top) or 'none'}."
                + (f" At n = {cfg['plot']['regular_valence']} the smallest finest-level error among the converging "
                   f"schemes is {b6.scheme}'s ({fmt(_err(b6))}, "
                   + ("exact to rounding" if b6.exact else f"order {fmt_order(b6.order)}") + ")." if b6 is not None else "")
                + (f" Undefined on a lone one-ring (NaN by design): {', '.join(undefined)}." if undefined else "")
                + (" Exact to rounding (every level within " + fmt(cfg["fit"]["rounding_floor"]) + " x |truth|): "
                   + "; ".join(f"{s} at n = {','.join(map(str, v))}" for s, v in exact.items() if v) + "."
                   if any(exact.values()) else ""))
        if "sphere" in protos:
            r = sub[sub.protocol == "sphere"]
            nmin = int(r[r.n_levels_defined > 0]["size"].min()) if (r.n_levels_defined > 0).any() else 0
            lv = r.sort_values("error_mean")
            conv = lv[lv.converges]
            lines.append(
                "- **Random spheres**: converging: "
                f"{', '.join(f'{x.scheme} ({_order_text(x)})' for x in conv.itertuples()) or 'none'}; "
                f"not converging: {', '.join(f'{x.scheme} ({fmt(x.error_mean)})' for x in lv[~lv.converges].itertuples()) or 'none'}. "
                f"Smallest mean error at the finest N each ran: " + ", ".join(
                    f"{x.scheme} {fmt(x.error_mean)} (N = {x.size})" for x in lv.head(3).itertuples()) + "."
                + (f" (Slow schemes stop at N = {nmin}.)" if nmin and nmin < int(r["size"].max()) else ""))
        for p in ("ellipsoid", "torus"):
            if p in protos:
                r = sub[sub.protocol == p].sort_values("error_median")
                conv = r[r.converges]
                lines.append(
                    f"- **{p.capitalize()}** (irregular, non-umbilic; median |error|): converging pointwise: "
                    f"{', '.join(f'{x.scheme} ({_order_text(x)})' for x in conv.itertuples()) or 'none'}; smallest: "
                    + ", ".join(f"{x.scheme} {fmt(x.error_median)} (N = {x.size})" for x in r.head(3).itertuples())
                    + "; largest: " + ", ".join(f"{x.scheme} {fmt(x.error_median)}" for x in r.tail(2).itertuples()) + ".")
        if "noise" in protos:
            r = sub[sub.protocol == "noise"]
            parts = []
            for c in dict.fromkeys(r.case):
                if c.startswith("p=0"):
                    continue
                g = r[r.case == c].sort_values("error_mean")
                conv = g[g.converges]
                grow = g[g.order <= -cfg["fit"]["min_order"]]
                parts.append(f"{c}: converging {', '.join(conv.scheme) or 'none'}; growing "
                             f"{', '.join(grow.scheme) or 'none'}; smallest {g.scheme.iloc[0]} ({fmt(g.error_mean.iloc[0])})")
            lines.append("- **Noisy spheres**: " + "; ".join(parts) + ".")
        s_rows = sp[sp.index.isin(sub.scheme.unique())]
        if len(s_rows):
            fast = s_rows.sort_values("seconds")
            lines.append("- **Speed** (10^6 vertices): fastest " + ", ".join(
                f"{s} {fmt(t)} s" for s, t in fast.seconds.head(3).items()) + "; slowest " + ", ".join(
                f"{s} {fmt(t)} s{' (scaled)' if fast.loc[s, 'scaled'] else ''}" for s, t in fast.seconds.tail(2).items()) + ".")
        lines += _sign_hints(sub)
        lines.append("")
        lines += _recommend(q, sub, sp, protos) + [""]
    # 3. undefined values
    und = summary[summary.n_undefined > 0]
    if len(und):
        lines += ["## Undefined values", "",
                  "NaN counts (vertices or patches over all levels): " + "; ".join(
                      f"{r.scheme} {r.protocol}{(' ' + r.case) if r.case else ''}: {r.n_undefined} of {r.n_samples}"
                      for r in und.itertuples()) + ".  Reasons: see the curvature.peers docstring (igl quadric: too "
                  "few neighbours, n <= 4; trimesh balls leave a lone one-ring; MeshLab aborts on valence-4 fans; spatial "
                  "neighbourhoods - fixed-fraction balls, MeshLab's scaled methods, APSS - are undefined on the batch of "
                  "fans, which overlap at the origin) and "
                  "the built-ins' VertexStatus/RingStatus.", ""]
    scaled = speed[speed.scaled]
    lines += ["## Speed", "",
              f"Timed on a random sphere of {int(speed.vertices.iloc[0]):,} vertices, one run each (built-ins through "
              "vertex_curvature, which builds the one-rings; peers by calling their function), after a warm-up and a "
              "pilot on "
              f"{int(speed.pilot_vertices.iloc[0]):,} vertices.  "
              + ((f"Scaled linearly to {int(speed.vertices.iloc[0]):,} vertices from the largest size (of the pilot, N/10, N/4, N/2) whose time the pilot "
                  f"predicts within {fmt(cfg['speed']['margin'])} x {fmt(cfg['speed']['budget_s'])} s: "
                  + ", ".join(f"{r.scheme} (measured {fmt(r.measured_seconds)} s at {r.measured_vertices:,})"
                              for r in scaled.itertuples()) + ".") if len(scaled) else "No scheme needed scaling.")
              + "  The four igl_quadric schemes are one libigl call, timed once.", ""]
    return "\n".join(lines)


def _recommend(q, sub, sp, protos) -> list[str]:
    """'Which estimator when' for one quantity, from the finest-level errors and the times."""
    out = [f"**Which {q} estimator when.**"]
    irregular = [p for p in ("ellipsoid", "torus") if p in protos]
    if irregular:
        g = sub[sub.protocol.isin(irregular)].groupby("scheme").error_median.apply(
            lambda x: float(np.exp(np.mean(np.log(x)))) if np.isfinite(x).all() and (x > 0).all() else np.inf)
        g = g[np.isfinite(g)].sort_values()
        if len(g):
            s = g.index[0]
            t = f", {fmt(sp.loc[s, 'seconds'])} s per 10^6 vertices" if s in sp.index else ""
            out.append(f"- General irregular meshes: **{s}** (geometric-mean median error {fmt(g.iloc[0])} over "
                       f"{' and '.join(irregular)}{t}); next {', '.join(f'{k} ({fmt(v)})' for k, v in g.iloc[1:3].items())}.")
    if "sphere" in protos and len(sp):
        r = sub[(sub.protocol == "sphere") & sub.scheme.isin(sp.index)].copy()
        r = r[np.isfinite(r.error_mean)]
        if len(r):
            r["seconds"] = [sp.loc[s, "seconds"] for s in r.scheme]
            exact = r[r.exact.astype(bool)]
            r = r[~r.exact.astype(bool)]  # exact on the sphere (it may build the sphere in): reported, not ranked
            pareto = [x for x in r.itertuples()
                      if not ((r.error_mean < x.error_mean) & (r.seconds <= x.seconds)).any()
                      and not ((r.error_mean <= x.error_mean) & (r.seconds < x.seconds)).any()]
            pareto.sort(key=lambda x: x.seconds)
            if len(r):
                out.append("- Accuracy against speed on random spheres (no scheme both faster and more accurate): "
                           + ", ".join(f"{x.scheme} ({fmt(x.error_mean)} at N = {x.size}, {fmt(x.seconds)} s)"
                                       for x in pareto) + ".")
            if len(exact):
                out.append("- Exact to rounding on random spheres, so not ranked for accuracy there (a scheme can be "
                           "exact on the sphere alone; judge it on the other protocols): "
                           + ", ".join(f"{x.scheme} ({fmt(x.seconds)} s)" for x in exact.itertuples()) + ".")
    if "regular" in protos:
        r = sub[sub.protocol == "regular"]
        c = r[r.converges].groupby("scheme").agg(n=("case", "size"), err=("error_mean", lambda x: float(np.exp(np.mean(np.log(x))))))
        if len(c):
            c = c.sort_values(["n", "err"], ascending=[False, True])
            out.append(f"- Regular (structured) meshes: **{c.index[0]}** converges at {int(c.n.iloc[0])} of "
                       f"{r.case.nunique()} valences (geometric-mean finest error there {fmt(c.err.iloc[0])})"
                       + (f"; next {', '.join(f'{k} ({int(v.n)}, {fmt(v.err)})' for k, v in c.iloc[1:3].iterrows())}"
                          if len(c) > 1 else "") + ".")
    if "noise" in protos:
        r = sub[(sub.protocol == "noise") & ~sub.case.str.startswith("p=0")]
        for c in dict.fromkeys(r.case):
            g = r[r.case == c].sort_values("error_mean")
            if len(g) and np.isfinite(g.error_mean.iloc[0]):
                out.append(f"- Noisy data ({c}): **{g.scheme.iloc[0]}** has the smallest error ({fmt(g.error_mean.iloc[0])}).")
    return out


def main(argv=None) -> int:
    _peers()
    return cli("leaderboard", Config, compute, argv)


if __name__ == "__main__":
    raise SystemExit(main())
