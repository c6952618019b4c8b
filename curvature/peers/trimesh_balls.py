"""trimesh's discrete curvature measures over a ball, divided by its area."""

from __future__ import annotations

import warnings

import numpy as np

from ..schemes import Scheme
from ._common import BALL_SPANS_PIECES, PeerMesh, import_library, register, several_pieces

__all__ = ['BALL_FACTOR', 'make_trimesh_ball', 'trimesh_ball_K', 'trimesh_ball_H']

#: Default ball radius of the trimesh measures, in mean edge lengths.
BALL_FACTOR = 2.0



# --- trimesh -----------------------------------------------------------------------------------------------------
def _trimesh_ball(V, F, factor: float | None, fraction: float | None, which: str, who: str) -> np.ndarray:
    trimesh = import_library("trimesh", who)
    if which == "H":
        import_library("rtree", who)  # trimesh's face_adjacency_tree
    from scipy.spatial import cKDTree

    m = PeerMesh(V, F)
    if m.empty:
        return m.nan()
    v, f = m.v, m.f

    if fraction is not None and several_pieces(f, len(v)):
        warnings.warn(f"{who}: {BALL_SPANS_PIECES}", RuntimeWarning, stacklevel=3)
        return m.nan()
    mesh = trimesh.Trimesh(vertices=v, faces=f, process=False, validate=False)
    if fraction is None:
        r = factor * float(mesh.edges_unique_length.mean())
    else:
        r = fraction * float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    # undefined where the ball contains a boundary vertex (of an edge with a single face); those balls are
    # not measured at all (on a batch of one-ring fans, all near the origin, every ball would hold every fan)
    edges = np.sort(mesh.edges, axis=1)
    key = edges[:, 0] * len(v) + edges[:, 1]
    uniq, count = np.unique(key, return_counts=True)
    once = uniq[count == 1]
    bad = np.zeros(len(v), dtype=bool)
    if once.size:
        boundary = np.unique(np.concatenate([once // len(v), once % len(v)]))
        dist, _ = cKDTree(v[boundary]).query(v, distance_upper_bound=r)
        bad = np.isfinite(dist)
    values = np.full(len(v), np.nan)
    good = np.flatnonzero(~bad)
    if good.size and r > 0:
        if which == "K":
            measure = trimesh.curvature.discrete_gaussian_curvature_measure(mesh, v[good], r)
        else:
            measure = trimesh.curvature.discrete_mean_curvature_measure(mesh, v[good], r)
        values[good] = np.asarray(measure, dtype=np.float64) / (np.pi * r * r)
    return m.expand(values, bad)


def make_trimesh_ball(factor: float = BALL_FACTOR, *, fraction: float | None = None,
                      suffix: str | None = None) -> dict[str, Scheme]:
    """Register ``trimesh_ball_K`` / ``trimesh_ball_H`` for one ball radius.

    The ball radius is ``r = factor * mean edge length`` (it shrinks with the
    mesh), or, with `fraction`, ``r = fraction * bounding-box diagonal`` of the
    mesh passed (a fixed size on the surface; on a batch of disjoint patches,
    of the batch).  The measures are integrals over the ball divided by
    ``pi r^2``: pointwise.  On the unit sphere the surface inside a ball of
    radius ``r`` around a surface point has area exactly ``pi r^2``
    (Archimedes), so a fixed ball is unbiased there; on other surfaces it
    averages over the ball (a bias of order ``r^2``).

    Parameters
    ----------
    factor : float
        Ball radius in mean edge lengths (> 0); ignored with `fraction`.
    fraction : float, optional
        Ball radius as a fraction of the bounding-box diagonal, in (0, 1].
        Such balls hold ever more vertices as the mesh is refined: these
        schemes are registered ``slow``.
    suffix : str, optional
        Name part after ``trimesh_ball``; default ``""`` for
        :data:`BALL_FACTOR`, ``"_c<factor>"`` for another factor,
        ``"_f<fraction>"`` with `fraction`.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"`` -> the registered records.
    """
    factor = float(factor)
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"make_trimesh_ball: factor must be a positive number, got {factor!r}")
    if fraction is not None:
        fraction = float(fraction)
        if not (np.isfinite(fraction) and 0 < fraction <= 1):
            raise ValueError(f"make_trimesh_ball: fraction must be in (0, 1], got {fraction!r}")
    if suffix is None:
        suffix = (f"_f{fraction:g}" if fraction is not None else
                  "" if factor == BALL_FACTOR else f"_c{factor:g}")
    base = f"trimesh_ball{suffix}"
    size = (f"{fraction:g} x the bounding-box diagonal" if fraction is not None else
            f"{factor:g} mean edge lengths")
    ref = (f"trimesh.curvature discrete curvature measures (Cohen-Steiner & Morvan 2003) over a ball of radius "
           f"{size}, divided by pi r^2")

    def quantity(q: str):
        name = f"{base}_{q}"

        def scheme_func(V, F):
            return _trimesh_ball(V, F, factor, fraction, q, name)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"trimesh's discrete {'Gaussian' if q == 'K' else 'mean'} curvature measure over a "
                               f"ball of radius {size}, divided by pi r^2, (nV,) float64; NaN "
                               "where the ball contains a boundary vertex and at unreferenced vertices.")
        label = (f"trimesh ball measure (r = {fraction:g} diag), {q}" if fraction is not None else
                 f"trimesh ball measure (r = {factor:g} eta), {q}")
        return register(scheme_func, name, "trimesh", q, label, q + r"^{\mathrm{ball}}", ref,
                         slow=q == "H" or fraction is not None,
                        requires=("trimesh",) + (("rtree",) if q == "H" else ()))

    return {q: quantity(q) for q in ("K", "H")}


_ball = make_trimesh_ball(BALL_FACTOR)
trimesh_ball_K, trimesh_ball_H = _ball["K"].func, _ball["H"].func
