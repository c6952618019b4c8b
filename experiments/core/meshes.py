"""Irregular triangulations of non-umbilic closed surfaces with analytic curvature.

Two surfaces, both with closed-form Gaussian curvature ``K`` and mean
curvature ``H`` at every vertex:

* the ellipsoid ``x^2/a^2 + y^2/b^2 + z^2/c^2 = 1`` (:func:`random_ellipsoid`,
  Euler characteristic 2, ``K > 0`` everywhere, umbilic only at 4 points);
* the torus of revolution with radii ``R > r`` (:func:`random_torus`,
  Euler characteristic 0, ``K > 0`` on the outer half, ``K < 0`` on the
  inner half).

The vertices are random (area-uniform on the surface by rejection) and lie
exactly on the surface (to rounding); the triangulations are irregular
(random valences), as in the paper's Table 2 sphere.

Sign conventions: ``H = (k_1 + k_2) / 2`` with principal curvatures positive
where the surface bends away from the outward normal (a sphere of radius
``rho`` has ``H = 1 / rho``); the faces are oriented outward
(counter-clockwise seen from outside).  ``H1`` (eq:dism) is unsigned and is
compared with ``|H|``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay

from curvature.generate import outward_hull_faces
from curvature.mesh import VertexStatus, one_rings

__all__ = [
    "random_ellipsoid",
    "ellipsoid_curvature",
    "random_torus",
    "torus_curvature",
    "torus_uv",
    "torus_point",
    "torus_conformal_w",
    "euler_characteristic",
    "check_closed_manifold",
    "unique_edges",
    "mean_edge_length",
]


def _sample_rejection(rng: np.random.Generator, n: int, propose, weight) -> np.ndarray:
    """Draw `n` samples from ``propose(rng, m)`` accepted with probability ``weight(x)`` in [0, 1]."""
    out = []
    have = 0
    while have < n:
        m = max(64, int(1.5 * (n - have)) + 16)
        x = propose(rng, m)
        keep = rng.random(m) < weight(x)
        out.append(x[keep])
        have += int(keep.sum())
    return np.concatenate(out)[:n]


# --- ellipsoid ------------------------------------------------------------------


def _check_axes(axes) -> np.ndarray:
    ax = np.asarray(axes, dtype=np.float64)
    if ax.shape != (3,) or not np.all(np.isfinite(ax)) or np.any(ax <= 0):
        raise ValueError(f"ellipsoid axes must be three positive numbers, got {axes!r}")
    return ax


def random_ellipsoid(n_points: int, seed, axes=(1.0, 1.5, 2.0), area_uniform: bool = True):
    """Random irregular triangulation of the ellipsoid with semi-axes `axes`.

    Points ``s`` are drawn on the unit sphere (with ``area_uniform`` by
    rejection with weight ``|diag(1/a, 1/b, 1/c) s| / max(1/a, 1/b, 1/c)``,
    the area ratio of the map ``s -> diag(a, b, c) s`` up to a constant, so the
    mapped points are uniform in area on the ellipsoid), triangulated by their
    convex hull (the spherical Delaunay triangulation), oriented outward, and
    mapped to the ellipsoid.  A linear map with positive determinant keeps
    the orientation, so the faces stay outward.

    Parameters
    ----------
    n_points : int
        Number of vertices ``N >= 4``.
    seed : int, SeedSequence or Generator
    axes : (3,) float
        Semi-axes ``a, b, c``.
    area_uniform : bool
        Area-uniform on the ellipsoid (True) or uniform on the sphere (False).

    Returns
    -------
    vertices : (N, 3) float64 ndarray
        On the ellipsoid.
    faces : (2N - 4, 3) int64 ndarray
        Outward oriented.
    """
    n = int(n_points)
    if n < 4:
        raise ValueError(f"random_ellipsoid: n_points must be >= 4, got {n_points!r}")
    ax = _check_axes(axes)
    rng = np.random.default_rng(seed)

    def propose(g, m):
        s = g.standard_normal((m, 3))
        return s / np.linalg.norm(s, axis=1, keepdims=True)

    if area_uniform:
        inv = 1.0 / ax
        s = _sample_rejection(rng, n, propose, lambda s: np.linalg.norm(s * inv, axis=1) / inv.max())
    else:
        s = propose(rng, n)
    faces = outward_hull_faces(s)
    return s * ax, faces


def ellipsoid_curvature(vertices, axes=(1.0, 1.5, 2.0)):
    """Analytic ``K`` and ``H`` of the ellipsoid at points on it.

    With ``q = x^2/a^4 + y^2/b^4 + z^2/c^4``:
    ``K = 1 / (a^2 b^2 c^2 q^2)`` and
    ``H = (a^2 + b^2 + c^2 - x^2 - y^2 - z^2) / (2 a^2 b^2 c^2 q^{3/2})``
    (positive; ``H = 1/rho`` on a sphere of radius ``rho``).

    Parameters
    ----------
    vertices : (V, 3) float ndarray
        Points on the ellipsoid.
    axes : (3,) float

    Returns
    -------
    K, H : (V,) float64 ndarray
        Pointwise Gaussian and mean curvature.
    """
    ax = _check_axes(axes)
    v = np.asarray(vertices, dtype=np.float64)
    abc2 = float(np.prod(ax**2))
    q = (v**2 / ax**4).sum(axis=1)
    K = 1.0 / (abc2 * q**2)
    H = (float((ax**2).sum()) - (v**2).sum(axis=1)) / (2.0 * abc2 * q**1.5)
    return K, H


# --- torus ----------------------------------------------------------------------


def _check_radii(R, r):
    if not (np.isfinite(R) and np.isfinite(r) and R > r > 0):
        raise ValueError(f"torus radii must satisfy R > r > 0, got R={R!r}, r={r!r}")


def torus_point(u, v, R=1.0, r=0.4) -> np.ndarray:
    """``F(u, v) = ((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``, (..., 3)."""
    w = R + r * np.cos(v)
    return np.stack([w * np.cos(u), w * np.sin(u), r * np.sin(v)], axis=-1)


def torus_uv(vertices, R=1.0, r=0.4):
    """Angles ``(u, v)`` in ``[0, 2 pi)`` of points on the torus, each (V,)."""
    x = np.asarray(vertices, dtype=np.float64)
    u = np.mod(np.arctan2(x[:, 1], x[:, 0]), 2 * np.pi)
    v = np.mod(np.arctan2(x[:, 2], np.hypot(x[:, 0], x[:, 1]) - R), 2 * np.pi)
    return u, v


def torus_conformal_w(v, R: float = 1.0, r: float = 0.4):
    """Conformal tube coordinate ``w(v) = int_0^v r / (R + r cos t) dt`` for ``v`` in ``[0, 2 pi)``.

    Closed form ``w = 2 r / s * atan2(k sin(v/2), cos(v/2))`` with
    ``s = sqrt(R^2 - r^2)``, ``k = sqrt((R - r) / (R + r))``; increasing, with
    ``w(2 pi) = 2 pi r / s``.
    """
    s = np.sqrt(R * R - r * r)
    k = np.sqrt((R - r) / (R + r))
    v = np.asarray(v, dtype=np.float64)
    return 2.0 * r / s * np.arctan2(k * np.sin(0.5 * v), np.cos(0.5 * v))


def random_torus(n_points: int, seed, R: float = 1.0, r: float = 0.4, area_uniform: bool = True):
    """Random irregular triangulation of the torus of revolution with radii ``R > r``.

    Parameters ``(u, v)`` are drawn in the periodic square ``[0, 2 pi)^2``
    (with ``area_uniform``: ``v`` accepted with probability
    ``(R + r cos v) / (R + r)``, the area element ``r (R + r cos v)`` up to a
    constant).  The triangulation is the Delaunay triangulation of the
    periodic parameter domain in *conformal* coordinates ``(u, w(v))``,
    ``w(v) = int_0^v r / (R + r cos t) dt``, in which the torus metric is
    ``(R + r cos v)^2 (du^2 + dw^2)``: Delaunay triangles of ``(u, w)`` are
    not stretched on the torus (in plain ``(u, v)`` they would be stretched
    by up to ``(R + r) / r``), so the mesh is the analogue of the spherical
    Delaunay triangulation of Table 2.  It is ``scipy.spatial.Delaunay`` of
    the points and their 8 periodic copies (periods ``2 pi`` and
    ``2 pi r / sqrt(R^2 - r^2)``), keeping triangles whose centroid is in the
    base cell, vertex indices taken mod ``N`` and duplicates removed.  Faces
    are counter-clockwise in ``(u, w)``, which is outward on the torus
    (``F_u x F_v`` is the outward normal and ``dw/dv > 0``).  The result is
    checked to be a closed oriented manifold with Euler characteristic 0.

    Parameters
    ----------
    n_points : int
        Number of vertices, ``N >= 100`` (coarser periodic Delaunay
        triangulations can join two vertices by two different edges, which is
        not a simplicial mesh; this is detected and raised).
    seed : int, SeedSequence or Generator
    R, r : float
        Major and minor radii.
    area_uniform : bool

    Returns
    -------
    vertices : (N, 3) float64 ndarray
        On the torus.
    faces : (2N, 3) int64 ndarray
        Outward oriented.

    Raises
    ------
    ValueError
        If ``N < 100``, the radii are invalid, or the periodic triangulation is
        not a closed manifold (names the failing check).
    """
    n = int(n_points)
    if n < 100:
        raise ValueError(f"random_torus: n_points must be >= 100, got {n_points!r}")
    _check_radii(R, r)
    rng = np.random.default_rng(seed)
    two_pi = 2.0 * np.pi
    u = rng.random(n) * two_pi
    if area_uniform:
        v = _sample_rejection(
            rng, n, lambda g, m: g.random(m) * two_pi, lambda v: (R + r * np.cos(v)) / (R + r)
        )
    else:
        v = rng.random(n) * two_pi
    Lu, Lv = two_pi, two_pi * r / np.sqrt(R * R - r * r)
    base = np.stack([u, torus_conformal_w(v, R, r)], axis=1)
    shifts = np.array([(i * Lu, j * Lv) for i in (0, -1, 1) for j in (0, -1, 1)])  # base cell first
    pts = (base[None, :, :] + shifts[:, None, :]).reshape(-1, 2)
    tri = Delaunay(pts).simplices
    cen = pts[tri].mean(axis=1)
    inside = (cen[:, 0] >= 0) & (cen[:, 0] < Lu) & (cen[:, 1] >= 0) & (cen[:, 1] < Lv)
    tri = tri[inside]
    # counter-clockwise in the plane
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tri = np.where((det < 0)[:, None], tri[:, [0, 2, 1]], tri)
    faces = tri % n
    # deduplicate (same vertex triple mod N): keep the first occurrence
    key = np.sort(faces, axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    faces = faces[np.sort(first)].astype(np.int64)
    vertices = torus_point(u, v, R, r)
    check_closed_manifold(vertices, faces, expected_chi=0, where="random_torus")
    return vertices, faces


def torus_curvature(vertices, R: float = 1.0, r: float = 0.4):
    """Analytic ``K`` and ``H`` of the torus at points on it.

    ``K = cos v / (r (R + r cos v))``,
    ``H = (R + 2 r cos v) / (2 r (R + r cos v))`` (signed with the outward
    normal; positive everywhere iff ``R > 2 r``), with ``v`` the tube angle.

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    R, r : float

    Returns
    -------
    K, H : (V,) float64 ndarray
        Pointwise curvatures.
    """
    _check_radii(R, r)
    _, v = torus_uv(vertices, R, r)
    w = R + r * np.cos(v)
    return np.cos(v) / (r * w), (R + 2.0 * r * np.cos(v)) / (2.0 * r * w)


# --- mesh checks ----------------------------------------------------------------


def _edges(faces: np.ndarray) -> np.ndarray:
    """Directed half-edges ``(i, j)`` of every face, (3F, 2) int64."""
    f = np.asarray(faces, dtype=np.int64)
    return np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])


def unique_edges(faces: np.ndarray) -> np.ndarray:
    """The undirected edges of a triangle mesh.

    Parameters
    ----------
    faces : (F, 3) int ndarray

    Returns
    -------
    edges : (E, 2) int64 ndarray
        Each edge once, as ``(i, j)`` with ``i < j``, sorted lexicographically
        (the same rows as ``np.unique(np.sort(edges, axis=1), axis=0)``).

    Notes
    -----
    Each edge is packed into one int64 key ``i * V + j`` and deduplicated by a
    sort and a neighbour comparison: ``np.unique(..., axis=0)`` on the 6e6
    half-edges of a 10^6-vertex mesh is several times slower.
    """
    f = np.asarray(faces, dtype=np.int64)
    a = f.ravel()
    b = f[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    n = int(f.max()) + 1 if f.size else 1
    key = np.sort(lo * n + hi)
    key = key[np.concatenate([[True], key[1:] != key[:-1]])] if key.size else key
    return np.stack([key // n, key % n], axis=1)


def euler_characteristic(vertices, faces) -> int:
    """``V - E + F`` over referenced vertices, (int)."""
    f = np.asarray(faces, dtype=np.int64)
    return int(np.unique(f).size - unique_edges(f).shape[0] + f.shape[0])


def check_closed_manifold(vertices, faces, expected_chi: int | None = None, where: str = "mesh") -> None:
    """Raise ValueError unless the mesh is a closed, consistently oriented manifold.

    Checks: no face repeats a vertex; every undirected edge has exactly two
    faces, traversing it in opposite directions; every vertex is referenced;
    the faces around every vertex form a single fan (``curvature.mesh.one_rings``
    status 0); optionally ``V - E + F``.
    """
    v = np.asarray(vertices)
    f = np.asarray(faces, dtype=np.int64)
    nv = v.shape[0]
    bad = np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0]))
    if bad.size:
        raise ValueError(f"{where}: face {bad[0]} repeats a vertex: {f[bad[0]].tolist()}")
    he = _edges(f)
    # directed half-edges must be unique, and each must have its reverse
    hkey = he[:, 0] * nv + he[:, 1]
    u, cnt = np.unique(hkey, return_counts=True)
    if np.any(cnt > 1):
        k = u[cnt > 1][0]
        raise ValueError(f"{where}: directed edge ({k // nv}, {k % nv}) is used by two faces (inconsistent orientation)")
    rkey = he[:, 1] * nv + he[:, 0]
    missing = ~np.isin(rkey, u)
    if missing.any():
        i = np.flatnonzero(missing)[0]
        raise ValueError(f"{where}: edge ({he[i, 0]}, {he[i, 1]}) has a single face (boundary)")
    used = np.zeros(nv, dtype=bool)
    used[f.ravel()] = True
    if not used.all():
        raise ValueError(f"{where}: vertex {np.flatnonzero(~used)[0]} is unreferenced")
    # single fan around every vertex (curvature.mesh walks the fans)
    _, status = one_rings(v, f, return_status=True)
    if np.any(status):
        i = int(np.flatnonzero(status)[0])
        raise ValueError(f"{where}: vertex {i} is {VertexStatus.describe(int(status[i]))} (not a closed disk fan)")
    if expected_chi is not None:
        chi = nv - unique_edges(f).shape[0] + f.shape[0]
        if chi != expected_chi:
            raise ValueError(f"{where}: Euler characteristic {chi}, expected {expected_chi}")


def mean_edge_length(vertices, faces, *, return_std: bool = False):
    """Mean length of the undirected edges (the paper's ``eta`` of Table 2).

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    return_std : bool
        Also return the standard deviation of the edge lengths.

    Returns
    -------
    eta : float
        Mean over :func:`unique_edges` (each edge counted once).
    eta_std : float
        Only with ``return_std``: their (population) standard deviation.
    """
    e = unique_edges(faces)
    v = np.asarray(vertices, dtype=np.float64)
    length = np.linalg.norm(v[e[:, 1]] - v[e[:, 0]], axis=1)
    if return_std:
        return float(length.mean()), float(length.std())
    return float(length.mean())
