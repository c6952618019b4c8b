"""The leaderboard: the paper's schemes and the estimators of libigl, trimesh, VTK and MeshLab on the same work.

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
    Table 2's random unit spheres (:func:`experiments.paper.table2.sphere_curvature`,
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

Outputs (``results/leaderboard``): ``summary.csv`` (scheme, library, quantity,
protocol, case, size, eta, error_mean, error_median, order, converges, ...),
``levels.csv`` (every level), ``speed.csv`` (scheme, library, vertices,
seconds, measured size and time), ``agreement.csv`` (adapters against the
built-ins they reproduce), ``leaderboard.md`` (one table per quantity: K, H,
principal), ``leaderboard.png``, ``findings.md`` ("which estimator when"),
``provenance.json``.

Run ``python -m experiments.studies.leaderboard --config configs/leaderboard.yaml --out results/leaderboard``.
"""

from __future__ import annotations

import time
import warnings
from typing import Annotated, Literal, Optional

import numpy as np
import pandas as pd
from pydantic import model_validator

import curvature
from curvature.sampling import regular_patch

from ..core.fitting import fit_rows, sign_hint
from ..core.outcome import Outcome, cli
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order
from ..core.schemes import schemes_check, spec_names, study_schemes
from ..core.config import (
    DEFAULT_PATCH_RINGS, MAX_VALENCE, MAX_VERTICES, Coefficients, Field, Fit, Float, Levels, Model, NonNegative,
    PatchRings, Positive, Runner,
    Trials, Valences, check, level_values, nonempty,
)
from ..core.runner import derive_seeds, run_tasks
from ..core.patch_eval import GUARD_SAMPLES, REGULAR_CONSTRUCTION, evaluate_on_patches, guard_rng, patch_section
from ..core.patch_eval import regular_guard
from .surfaces import ellipsoid_check, torus_check  # one bound for both studies: the surfaces study's

PROTOCOLS = ("regular", "sphere", "ellipsoid", "torus", "noise")
#: What each quantity's table holds.
QUANTITIES = {"K": ("K",), "H": ("H",), "principal": ("k_min", "k_max")}
#: The statistic each protocol is judged by.
STATISTIC = {"regular": "mean", "sphere": "mean", "ellipsoid": "median", "torus": "median", "noise": "mean"}


def _peers() -> None:
    """Register the peer adapters (the ``curvature.schemes`` entry points do it too, where installed)."""
    import curvature.peers  # noqa: F401


def default_schemes() -> list[str]:
    """Every registered pointwise scheme: the built-ins, then the peers (and whatever else is registered)."""
    _peers()
    return [s for s in curvature.list_schemes() if curvature.get_scheme(s).estimates is not None]


def slow_schemes() -> list[str]:
    """Every registered scheme with ``Scheme.slow`` (the default ``slow:``): the quadric fits, trimesh's H ball, plugins."""
    _peers()
    return [s for s in curvature.list_schemes(estimates=...) if curvature.get_scheme(s).slow]


def _schemes_field_check(names):
    _peers()
    return schemes_check()(names)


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


class Config(Runner):
    """``configs/leaderboard.yaml``."""

    #: registered names (peers included) or package.module:function; default: every registered pointwise scheme
    schemes: Optional[Annotated[nonempty(str), check(_distinct), check(_schemes_field_check)]] = None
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

    @model_validator(mode="after")
    def _checks(self):
        if "torus" in self.protocols:
            torus_check(self.torus, min(self.torus.N))
        if "noise" in self.protocols:
            from .noise import noise_check, sphere_edge_length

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

    from ..paper.table2 import sphere_curvature, sphere_truth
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


def _task(kind: str, **kw):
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
    from curvature.generate import random_sphere

    sp = cfg["speed"]
    n_full, n_pilot, budget = sp["N"], min(sp["pilot_N"], sp["N"]), sp["budget_s"]
    seeds = derive_seeds(seed, 1, salt=(0x5EED,))[0]
    ladder = sorted({n_pilot, *(n for n in (n_full // 10, n_full // 4, n_full // 2, n_full) if n > n_pilot)})
    meshes: dict[int, tuple] = {}

    def mesh(n):  # one random sphere per size, made when first needed
        if n not in meshes:
            meshes[n] = random_sphere(n, derive_seeds(seeds, 1, salt=(n,))[0])
        return meshes[n]

    recs = study_schemes(schemes)
    warm = random_sphere(500, derive_seeds(seeds, 1, salt=(500,))[0])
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
    _peers()
    specs = list(dict.fromkeys(cfg["schemes"] or default_schemes()))
    recs = study_schemes(specs)
    names = [r.name for r in recs]
    if cfg["slow"] is None:  # after study_schemes: plugins named in schemes: are registered by now
        cfg = {**cfg, "slow": slow_schemes()}
    slow = set(cfg["slow"])
    cap = cfg["slow_max_N"]
    protos = list(dict.fromkeys(cfg["protocols"]))

    def at(n):  # the config strings of the schemes run on a mesh of n vertices
        return [s for s, r in zip(specs, recs) if n <= cap or r.name not in slow]

    tasks = []
    if "regular" in protos:
        reg = cfg["regular"]
        l1s = [float(x) for x in level_values(reg["levels"])]
        for n, sd in zip(reg["valences"], derive_seeds(cfg["seed"], len(reg["valences"]), salt=(1,))):
            tasks.append(({"kind": "regular", "n": n, "M": reg["M"], "coeff_range": reg["coefficients"]["scale"],
                           "l1s": l1s, "schemes": specs, "seed": sd, "patch_rings": reg["patch_rings"]},
                          reg["M"] * len(l1s) * n * reg["patch_rings"] ** 2))  # ~ vertices of the patches
    if "sphere" in protos:
        sph = cfg["sphere"]
        trials = sph["trials"] if isinstance(sph["trials"], list) else [sph["trials"]] * len(sph["N"])
        if len(trials) != len(sph["N"]):
            raise ValueError(f"sphere.trials: a list must have one entry per N ({len(sph['N'])}), got {len(trials)}")
        for N, t in zip(sph["N"], trials):
            for i, sd in enumerate(derive_seeds(cfg["seed"], t, salt=(N,))):  # Table 2's rule
                tasks.append(({"kind": "sphere", "N": N, "trial": i, "seed": sd, "schemes": at(N)}, N))
    for surface in ("ellipsoid", "torus"):
        if surface in protos:
            sc = cfg[surface]
            for N in sc["N"]:
                for i, sd in enumerate(derive_seeds(cfg["seed"], sc["trials"], salt=(2 if surface == "ellipsoid" else 3, N))):
                    tasks.append(({"kind": "surface", "surface": surface, "N": N, "trial": i, "seed": sd,
                                   "schemes": at(N), "axes": tuple(cfg["ellipsoid"]["axes"]), "R": cfg["torus"]["R"],
                                   "r": cfg["torus"]["r"]}, 2 * N))
    if "noise" in protos:
        nz = cfg["noise"]
        cases = [(0, 0.0)] + [(int(p), float(c)) for p in sorted(set(nz["powers"])) for c in sorted(set(nz["c"]))]
        for N in nz["N"]:
            for i, sd in enumerate(derive_seeds(cfg["seed"], nz["trials"], salt=(4, N))):
                tasks.append(({"kind": "noise", "N": N, "trial": i, "cases": cases, "seed": sd, "schemes": at(N)},
                              N * len(cases)))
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
    summary = summarize(levels, recs, cfg)
    order = {s: i for i, s in enumerate(names)}
    summary = summary.assign(_p=summary.protocol.map({p: i for i, p in enumerate(PROTOCOLS)}),
                             _s=summary.scheme.map(order)).sort_values(["_p", "case", "_s"]).drop(columns=["_p", "_s"])
    summary = summary.reset_index(drop=True)
    t1 = time.perf_counter()
    speed = speed_table(specs, cfg, cfg["seed"])
    t_speed = time.perf_counter() - t1
    texts = {"leaderboard.md": leaderboard_markdown(summary, speed, names, cfg)}
    findings = _findings(cfg, summary, speed, agree, names, protos)
    if "regular" in protos:
        findings += patch_section(specs, cfg["regular"]["patch_rings"], moved, REGULAR_CONSTRUCTION)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": levels, "speed.csv": speed, "agreement.csv": agree},
        figures={"leaderboard.png": lambda path: _plot(path, levels, summary, speed, names, cfg, protos)},
        findings=findings, texts=texts, float_format=None,
        seeds={"master": cfg["seed"], "rule": "sphere trial t of size N: derive_seeds(seed, trials, salt=(N,))[t] "
               "(Table 2's rule); regular: salt (1,); ellipsoid (2, N); torus (3, N); noise (4, N); speed (0x5EED,)"},
        extra={"timing": {"protocols_s": round(t_protocols, 2), "speed_s": round(t_speed, 2)},
               "slow_schemes": sorted(slow)},  # the slow: list used (the registry's when the config gives none)
        # accuracy only: a finite time is no result (check_results refuses a scheme whose every error is NaN/inf)
        result_columns={"summary.csv": ["error_mean", "error_median", "order"]},
    )


# --- tables ----------------------------------------------------------------------------------------------------------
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
def _styles(names, libraries):
    """A colour per scheme (tab20, in order) and a marker per library."""
    import matplotlib

    libs = list(dict.fromkeys(libraries[n] for n in names))
    markers = dict(zip(libs, "os^vDx<>ph*" * 4))
    cmap = matplotlib.colormaps["tab20"]
    return {n: {"color": cmap(i % 20), "marker": markers[libraries[n]]} for i, n in enumerate(names)}


def _style_log_axes(ax, title: str, xlabel: str) -> None:
    """The leaderboard figure's look of one log-log panel: small title and labels, no minor tick labels, a grid."""
    from matplotlib.ticker import NullFormatter

    ax.set_title(title, fontsize=8)
    ax.set_xlabel(xlabel, fontsize=7)
    ax.tick_params(labelsize=6)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.25)


def _plot(path, levels, summary, speed, names, cfg, protos):
    plt = mpl()
    libraries = dict(zip(summary.scheme, summary.library))
    st = _styles(names, libraries)
    panels = []
    if "regular" in protos:
        panels.append(("regular", f"n={cfg['plot']['regular_valence']}", "regular vertex, n = "
                       f"{cfg['plot']['regular_valence']} (mean)"))
    for p in ("sphere", "ellipsoid", "torus"):
        if p in protos:
            panels.append((p, "", f"{p} ({STATISTIC[p]})"))
    for c in dict.fromkeys(levels[levels.protocol == "noise"].case):
        if not c.startswith("p=0"):
            panels.append(("noise", c, f"noisy sphere, {c} (mean)"))
    groups = [q for q, ests in QUANTITIES.items() if summary.estimates.isin(ests).any()]
    ncol = len(panels) + 1
    fig, axs = plt.subplots(len(groups), ncol, figsize=(3.3 * ncol, 3.0 * len(groups)), squeeze=False)
    est_of = dict(zip(summary.scheme, summary.estimates))
    for i, q in enumerate(groups):
        members = [n for n in names if est_of.get(n) in QUANTITIES[q]]
        for j, (p, c, title) in enumerate(panels):
            ax = axs[i, j]
            g0 = levels[(levels.protocol == p) & (levels.case == c)]
            col = f"error_{STATISTIC[p]}"
            for n in members:
                g = g0[g0.scheme == n].sort_values("eta")
                if np.isfinite(g[col]).any():
                    ax.loglog(g["eta"], g[col], "-", marker=st[n]["marker"], color=st[n]["color"], ms=3, lw=0.8,
                              label=n)
            _style_log_axes(ax, f"{q}: {title}", "mean edge length eta")
        # accuracy against speed: sphere error at the largest N every member ran, seconds at 10^6
        ax = axs[i, -1]
        sph = summary[(summary.protocol == "sphere") & summary.scheme.isin(members)]
        spd = speed.set_index("scheme")
        for r in sph.itertuples():
            if r.scheme in spd.index and np.isfinite(r.error_mean):
                ax.loglog(spd.loc[r.scheme, "seconds"], r.error_mean, marker=st[r.scheme]["marker"],
                          color=st[r.scheme]["color"], ls="none", ms=5, label=r.scheme)
                ax.annotate(r.scheme, (spd.loc[r.scheme, "seconds"], r.error_mean), fontsize=5)
        _style_log_axes(ax, f"{q}: sphere error vs time", "seconds per 10^6 vertices")
        axs[i, 0].set_ylabel("|error|", fontsize=7)
        axs[i, 0].legend(fontsize=5, ncol=2, loc="best")
    fig.suptitle("Leaderboard: error against mesh size per protocol (rows: K, H, principal curvatures; "
                 "marker = library)", fontsize=10)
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
        hint = sign_hint(_err(r), scale if np.isfinite(scale) else 1.0, bool(r.signed))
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
                  "few neighbours, n <= 4; trimesh balls leave a lone one-ring; MeshLab aborts on valence-4 fans) and "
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
