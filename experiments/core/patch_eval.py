"""Ring protocols with mesh-level schemes: evaluate them on k-ring patches, and guard against too few rings.

Every ring protocol (Table 1 and cubic, valence3, twomesh through
:mod:`experiments.core.sweep`; theorem41, counterexample, noise; the
leaderboard's regular vertices) evaluates its schemes with
:func:`evaluate_on_patches`:

* ring-level schemes (the built-ins included) go through
  :func:`curvature.ring_curvature` on the protocol's one-rings, as before (so
  every number of the built-ins is unchanged, bit for bit);
* mesh-level schemes (``f(V, F) -> (nV,)``) run on the batch of ``k``-ring
  patches that the protocol builds around the same centres
  (:func:`curvature.sampling.regular_patch`,
  :func:`curvature.sampling.lattice_patch`,
  :func:`curvature.sampling.polar_patch`): the centre's one-ring is exactly the
  protocol's ring and the other rings lie on the same surface; the centres'
  values are taken.  Never a lone fan, on which every neighbour is a boundary
  vertex.

``k`` is each config's ``patch_rings`` (default :data:`DEFAULT_PATCH_RINGS`,
6: one more than libigl's quadric-fit radius, 5 rings; a normal-based
estimator needs 2).  The patches are translated apart (``separate=True``) so
that estimators that search space (trimesh's balls) see one patch at a time.

**The guard** (:func:`ring_guard`): on a small subsample each mesh-level scheme
is evaluated on patches of ``k`` and ``2k`` rings.  If a centre value moves by
more than :data:`GUARD_RTOL` relative (or becomes NaN, or finite), the scheme
"depends on more than k rings": one warning line on standard error, and the
experiment says so in its ``comparison.md`` / ``findings.md``
(:func:`guard_note`).
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Callable

import numpy as np

import curvature
from curvature.sampling import DEFAULT_PATCH_RINGS, regular_patch

from .runner import derive_seeds

if TYPE_CHECKING:  # the config models import pydantic; the workers need not
    from .config import Model

__all__ = ["DEFAULT_PATCH_RINGS", "GUARD_RTOL", "GUARD_SAMPLES", "split_levels", "evaluate_on_patches",
           "mesh_values", "ring_guard", "regular_guard", "guard_note", "guard_rng", "patch_section",
           "study_guard", "REGULAR_CONSTRUCTION"]

#: Relative change of a centre value from ``k`` to ``2k`` patch rings above which the guard fires.  A scheme whose
#: value depends only on the centre's ``j``-neighbourhood with ``j < k`` gives the same value to rounding (measured:
#: at most ~1e-12 relative for libigl's quadric fit and the Rusinkiewicz plugin, whose outer faces change only the
#: summation order); MeshLab computes in single precision (~1e-7).  1e-5 leaves room for both.
GUARD_RTOL = 1e-5
#: Patches per valence and level on which the guard runs.
GUARD_SAMPLES = 4
#: Salt of the guard's subsample seed (derived from the config's seed, apart from every task's).
GUARD_SALT = 17


def guard_rng(seed: int) -> np.random.Generator:
    """The generator of the guard's subsample: one seed derived from the config's `seed` (salt :data:`GUARD_SALT`)."""
    return np.random.default_rng(derive_seeds(seed, 1, salt=(GUARD_SALT,))[0])


def split_levels(schemes) -> tuple[list, list]:
    """The config strings of `schemes` split into ring-level and mesh-level, each in config order."""
    ring, mesh = [], []
    for s in schemes:
        (mesh if curvature.get_scheme(s).level == "mesh" else ring).append(s)
    return ring, mesh


def mesh_values(mesh_specs, patch) -> dict:
    """Mesh-level schemes at the patches' centres.

    Parameters
    ----------
    mesh_specs : list of str
        Mesh-level scheme names (config strings).
    patch : tuple
        ``(V (nV, 3), F (nF, 3), centres (M,))`` of one of the patch builders.

    Returns
    -------
    dict of str to (M,) float ndarray
        Keyed by registered name.
    """
    v, f, centres = patch
    out = curvature.vertex_curvature(v, f, list(mesh_specs))
    if not isinstance(out, dict):
        out = {curvature.get_scheme(mesh_specs[0]).name: out}
    return {name: np.asarray(val)[centres] for name, val in out.items()}


def evaluate_on_patches(rings: np.ndarray, schemes, build: Callable, k: int = DEFAULT_PATCH_RINGS, *,
                        n_threads: int = 1) -> dict:
    """Every scheme at the centres of `rings`: ring-level ones on the rings, mesh-level ones on ``k``-ring patches.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray
        The protocol's one-rings.
    schemes : list of str
        Config strings (names or ``package.module:function``).
    build : callable
        ``build(k) -> (V, F, centres)``: the batch of ``k``-ring patches whose
        centres have exactly `rings` as one-rings (called only if some scheme
        is mesh-level).
    k : int
        Patch rings.
    n_threads : int
        Threads of :func:`curvature.ring_curvature`.

    Returns
    -------
    dict of str to (M,) float ndarray
        Keyed by registered name, in the order of `schemes`.
    """
    ring_specs, mesh_specs = split_levels(schemes)
    vals = curvature.ring_curvature(rings, ring_specs, n_threads=n_threads) if ring_specs else {}
    if mesh_specs:
        vals.update(mesh_values(mesh_specs, build(k)))
    return {curvature.get_scheme(s).name: vals[curvature.get_scheme(s).name] for s in schemes}


def _by(d: float) -> str:
    """How far a centre value moved, in words: a relative change, or defined at only one of k, 2k."""
    return "NaN with one of k, 2k rings only" if np.isinf(d) else f"by up to {d:.2g} relative"


def _moved(a: np.ndarray, b: np.ndarray) -> float:
    """Largest relative change between two arrays of centre values (inf where exactly one is NaN)."""
    fa, fb = np.isfinite(a), np.isfinite(b)
    if (fa != fb).any():
        return np.inf
    if not fa.any():
        return 0.0
    a, b = a[fa], b[fa]
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.finfo(float).tiny)
    return float(np.max(np.abs(a - b) / scale))


def ring_guard(schemes, builds, k: int, *, where: str) -> dict:
    """Which mesh-level schemes move by more than :data:`GUARD_RTOL` from ``k`` to ``2k`` patch rings.

    Parameters
    ----------
    schemes : list of str
        Config strings; the ring-level ones are skipped.
    builds : list of callable
        ``build(k) -> (V, F, centres)`` on subsamples of the protocol's patches
        (e.g. one per valence and level).
    k : int
    where : str
        Prefix of the warning line (the experiment's name).

    Returns
    -------
    dict of str to float
        Registered name -> largest relative change, for the schemes that moved.
        One warning line on standard error when it is not empty.
    """
    _, mesh_specs = split_levels(schemes)
    if not mesh_specs:
        return {}
    worst = {curvature.get_scheme(s).name: 0.0 for s in mesh_specs}
    for build in builds:
        a, b = mesh_values(mesh_specs, build(k)), mesh_values(mesh_specs, build(2 * k))
        for name in worst:
            worst[name] = max(worst[name], _moved(a[name], b[name]))
    moved = {name: d for name, d in worst.items() if d > GUARD_RTOL}
    if moved:
        what = ", ".join(f"{name} ({_by(d)})" for name, d in moved.items())
        print(f"{where}: warning: {what} depend on more than k = {k} patch rings (centre values move by more "
              f"than {GUARD_RTOL:g} relative from {k} to {2 * k} rings); see the experiment's report",
              file=sys.stderr, flush=True)
    return moved


def regular_guard(schemes, valences, levels, k: int, coeffs: np.ndarray, *, cubic=None, where: str) -> dict:
    """:func:`ring_guard` on :func:`curvature.sampling.regular_patch` of every valence, at the coarsest and finest
    level.

    Parameters
    ----------
    coeffs : (S, 3) float ndarray
        The subsample (``S`` about :data:`GUARD_SAMPLES`); `cubic` ``(S, 4)`` or None.
    """
    lv = sorted({float(max(levels)), float(min(levels))})
    builds = [lambda kk, n=int(n), l1=l1: regular_patch(coeffs, n, l1, rings=kk, cubic=cubic, separate=True)
              for n in valences for l1 in lv]
    return ring_guard(schemes, builds, k, where=where)


#: How :func:`curvature.sampling.regular_patch` extends the paper's regular ring (the reports' words).
REGULAR_CONSTRUCTION = ("curvature.sampling.regular_patch: the triangular lattice at n = 6, the 4-8 lattice at n = 4, "
                        "polar rings of n j vertices at radius j l1 at every other valence, lifted onto z = f(x, y)")


def study_guard(cfg: Model, specs, valences, levels, kinds, *, where: str) -> dict:
    """:func:`regular_guard` for a study of the regular-vertex sweep (cubic, valence3, twomesh).

    The subsample: :data:`GUARD_SAMPLES` coefficient vectors ``~ U(-scale, scale)``
    (cubic terms ``~ U(-cubic_scale, cubic_scale)`` if the study has the cubic
    surface) from :func:`guard_rng` of the config's seed; ``k`` is
    ``cfg.patch_rings``.
    """
    g = guard_rng(cfg.seed)
    co = cfg.coefficients
    a = g.uniform(-co.scale, co.scale, (GUARD_SAMPLES, 3))
    c3 = g.uniform(-co.cubic_scale, co.cubic_scale, (GUARD_SAMPLES, 4)) if "cubic" in kinds else None
    return regular_guard(specs, valences, levels, cfg.patch_rings, a, cubic=c3, where=where)


def guard_note(moved: dict, k: int) -> str:
    """The report's line about the guard (markdown), empty when no scheme moved."""
    if not moved:
        return ""
    what = ", ".join(f"`{name}` ({_by(d)})" for name, d in moved.items())
    return (f"**Depends on more than k = {k} rings:** {what}: the centre value changes from {k} to {2 * k} patch "
            f"rings by more than {GUARD_RTOL:g}, so its numbers here are those of a {k}-ring patch, not of the "
            "surface (raise `patch_rings`).")


def patch_section(schemes, k: int, moved: dict, construction: str) -> str:
    """The report's paragraph on how mesh-level schemes were evaluated (markdown), empty without any.

    Parameters
    ----------
    construction : str
        Which patch the protocol builds (e.g. "regular_patch: the triangular lattice at n = 6, ...").
    """
    _, mesh_specs = split_levels(schemes)
    if not mesh_specs:
        return ""
    names = ", ".join(f"`{curvature.get_scheme(s).name}`" for s in mesh_specs)
    text = (f"\n## Mesh-level schemes\n\n{names} ran on patches of k = {k} rings around each centre "
            f"({construction}), translated apart; the centre's one-ring is exactly the protocol's ring and the "
            "centres' values are taken (never a lone fan, whose neighbours are all boundary vertices). Guard: on "
            f"{GUARD_SAMPLES} patches per valence at the coarsest and finest level, k and 2k = {2 * k} rings give the "
            f"same centre values to {GUARD_RTOL:g} relative")
    note = guard_note(moved, k)
    return text + (" for every scheme but those below.\n\n" + note + "\n" if note else " for every one.\n")
