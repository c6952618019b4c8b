"""Test meshes and their exact curvature: spheres, icospheres, grid tori, random ellipsoids and tori.

Every generator returns ``(vertices, faces)`` with ``vertices`` a ``(V, 3)``
float64 array and ``faces`` an ``(F, 3)`` int64 array of vertex indices,
oriented consistently with outward normals (counter-clockwise seen from
outside), so the meshes can be fed straight to
:func:`curvature.vertex_curvature`.

The random irregular meshes of non-umbilic closed surfaces come with their
closed-form Gaussian curvature ``K`` and mean curvature ``H`` at every vertex:

* the ellipsoid ``x^2/a^2 + y^2/b^2 + z^2/c^2 = 1`` (:func:`random_ellipsoid`,
  :func:`ellipsoid_curvature`; Euler characteristic 2, ``K > 0`` everywhere,
  umbilic only at 4 points);
* the torus of revolution with radii ``R > r`` (:func:`random_torus`,
  :func:`torus_curvature`; Euler characteristic 0, ``K > 0`` on the outer
  half, ``K < 0`` on the inner half).

Their vertices are random (area-uniform on the surface by rejection) and lie
exactly on the surface (to rounding); the triangulations are irregular
(random valences), as in the paper's Table 2 sphere (:func:`random_sphere`).

Sign conventions: ``H = (k_1 + k_2) / 2`` with principal curvatures positive
where the surface bends away from the outward normal (a sphere of radius
``rho`` has ``H = 1 / rho``), the library's convention; ``H1`` (eq:dism) is
unsigned and is compared with ``|H|``.
"""

from __future__ import annotations

import numpy as np

from ._measures import check_closed_manifold

__all__ = [
    "random_sphere",
    "icosphere",
    "grid_torus",
    "orient_outward",
    "outward_hull_faces",
    "random_ellipsoid",
    "ellipsoid_curvature",
    "random_torus",
    "check_torus",
    "torus_curvature",
    "torus_uv",
    "torus_point",
    "torus_conformal_w",
]


def orient_outward(vertices: np.ndarray, faces: np.ndarray, centre=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Flip faces whose normal points towards `centre` (for star-shaped closed meshes).

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    centre : (3,) float array_like
        A point inside the (star-shaped) surface.

    Returns
    -------
    faces : (F, 3) int64 ndarray
        A copy of `faces` in which every face with
        ``((b - a) x (c - a)) . (centroid - centre) < 0`` has its last two
        vertices swapped.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.array(faces, dtype=np.int64, copy=True)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    normal = np.cross(b - a, c - a)
    centroid = (a + b + c) / 3.0 - np.asarray(centre, dtype=np.float64)
    wrong = np.einsum("ij,ij->i", normal, centroid) < 0.0
    f[wrong, 1], f[wrong, 2] = f[wrong, 2], f[wrong, 1].copy()
    return f


def random_sphere(n_points: int, seed) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay-like triangulation of ``n_points`` uniform random points on the unit sphere.

    The points are independent, uniform on the sphere (normalised standard
    Gaussian vectors drawn with ``numpy.random.default_rng(seed)``); the
    triangulation is their convex hull (``scipy.spatial.ConvexHull``), which
    for points on a sphere is the spherical Delaunay triangulation.  This is
    the irregular mesh of the paper's Table 2.

    Parameters
    ----------
    n_points : int
        Number of vertices ``N >= 4``.
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        Seed passed to ``numpy.random.default_rng``.

    Returns
    -------
    vertices : (N, 3) float64 ndarray
        Points with ``|v| = 1`` (to rounding).  Every point is a hull vertex,
        so every vertex is referenced.
    faces : (2N - 4, 3) int64 ndarray
        Triangles consistently oriented outward, for every ``N >= 4`` and
        every seed: ``(b - a) x (c - a)`` points out of the hull (along
        qhull's outward facet normal), so the signed volume is positive.

    Raises
    ------
    ValueError
        If ``n_points < 4``.
    """
    n = int(n_points)
    if n < 4:
        raise ValueError(f"random_sphere: n_points must be >= 4, got {n_points!r}")
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v, outward_hull_faces(v)


def outward_hull_faces(points: np.ndarray, hull=None) -> np.ndarray:
    """The convex hull's triangles, each ordered so that ``(b - a) x (c - a)`` points out of the hull.

    qhull lists a facet's vertices in no particular order, but its plane
    equation ``hull.equations[:, :3]`` is the outward unit normal.  Comparing
    with it is right for every hull; comparing with the direction from the
    origin (:func:`orient_outward`) is not when the origin lies outside the
    hull of a few random points (most seeds at ``N = 4``).

    Parameters
    ----------
    points : (N, 3) float ndarray
    hull : scipy.spatial.ConvexHull, optional
        The hull of `points`, if already computed.

    Returns
    -------
    faces : (F, 3) int64 ndarray
        ``hull.simplices`` with the last two vertices swapped where needed.
    """
    from scipy.spatial import ConvexHull

    v = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(v) if hull is None else hull
    f = np.array(hull.simplices, dtype=np.int64, copy=True)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    wrong = np.einsum("ij,ij->i", np.cross(b - a, c - a), hull.equations[:, :3]) < 0.0
    f[wrong, 1], f[wrong, 2] = f[wrong, 2], f[wrong, 1].copy()
    return f


def icosphere(subdivisions: int = 0, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Subdivided icosahedron projected to the sphere of radius `radius`.

    Parameters
    ----------
    subdivisions : int
        Number of 1-to-4 midpoint subdivisions (0 gives the icosahedron).
    radius : float

    Returns
    -------
    vertices : (10 * 4**s + 2, 3) float64 ndarray
        Valence 5 at the 12 original vertices, 6 elsewhere.
    faces : (20 * 4**s, 3) int64 ndarray
        Oriented outward.
    """
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
         [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
        dtype=np.float64,
    )
    f = np.array(
        [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]],
        dtype=np.int64,
    )
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(int(subdivisions)):
        edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        key = np.sort(edges, axis=1)
        uniq, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        nf = f.shape[0]
        m = inv.reshape(3, nf).T + v.shape[0]  # midpoints of edges 01, 12, 20
        v = np.concatenate([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        ab, bc, ca = m[:, 0], m[:, 1], m[:, 2]
        f = np.concatenate(
            [np.stack(x, axis=1) for x in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))]
        )
    return v * float(radius), orient_outward(v, f)


def grid_torus(n_major: int, n_minor: int, major_radius: float = 1.0, minor_radius: float = 0.4):
    """Regular grid triangulation of a torus of revolution (Euler characteristic 0).

    Vertex ``(i, j)`` sits at angles ``u = 2 pi i / n_major`` about the axis
    and ``v = 2 pi j / n_minor`` about the tube; each grid quad is cut into
    two triangles along the same diagonal, so every vertex has valence 6.

    Parameters
    ----------
    n_major, n_minor : int
        Grid sizes, each ``>= 3``.
    major_radius, minor_radius : float
        ``R > r > 0``.

    Returns
    -------
    vertices : (n_major * n_minor, 3) float64 ndarray
    faces : (2 * n_major * n_minor, 3) int64 ndarray
        Oriented with outward normals (away from the tube's core circle).
    """
    nu, nv = int(n_major), int(n_minor)
    if nu < 3 or nv < 3:
        raise ValueError(f"grid_torus: n_major and n_minor must be >= 3, got {n_major!r}, {n_minor!r}")
    u = 2.0 * np.pi * np.arange(nu) / nu
    w = 2.0 * np.pi * np.arange(nv) / nv
    uu, ww = np.meshgrid(u, w, indexing="ij")
    rr = major_radius + minor_radius * np.cos(ww)
    v = np.stack([rr * np.cos(uu), rr * np.sin(uu), minor_radius * np.sin(ww)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    i1, j1 = (i + 1) % nu, (j + 1) % nv
    idx = lambda a, b: (a * nv + b).ravel()  # noqa: E731
    f = np.concatenate(
        [np.stack([idx(i, j), idx(i1, j), idx(i1, j1)], axis=1),
         np.stack([idx(i, j), idx(i1, j1), idx(i, j1)], axis=1)]
    )
    # Orient outward: compare with the direction from the core circle.
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    normal = np.cross(b - a, c - a)
    cen = (a + b + c) / 3.0
    core = cen.copy()
    core[:, 2] = 0.0
    core[:, :2] *= major_radius / np.linalg.norm(core[:, :2], axis=1, keepdims=True)
    wrong = np.einsum("ij,ij->i", normal, cen - core) < 0.0
    f[wrong, 1], f[wrong, 2] = f[wrong, 2], f[wrong, 1].copy()
    return v, f.astype(np.int64)


# --- random irregular meshes of non-umbilic surfaces, and their exact curvature ---------------------------------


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
        inv = inv / inv.max()  # the weight's constant first: |s * inv| in [min/max, 1], never underflows to 0
        s = _sample_rejection(rng, n, propose, lambda s: np.linalg.norm(s * inv, axis=1))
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


#: :func:`random_torus` needs ``R / r >= TORUS_MIN_RATIO`` (see :func:`check_torus`).
TORUS_MIN_RATIO = 1.5
#: :func:`random_torus` needs ``N >= TORUS_POINTS_PER_CELL * sqrt((R / r)^2 - 1)`` vertices (see :func:`check_torus`).
TORUS_POINTS_PER_CELL = 40
#: :func:`random_torus` takes radii in ``[TORUS_SIZE[0], TORUS_SIZE[1]]`` (see :func:`check_torus`).
TORUS_SIZE = (1e-100, 1e100)


def check_torus(n_points: int, R, r) -> None:
    """Raise ``ValueError`` unless :func:`random_torus` is well conditioned for these sizes.

    The mesh is the periodic Delaunay triangulation of random points in the
    conformal cell ``[0, 2 pi) x [0, 2 pi r / s)``, ``s = sqrt(R^2 - r^2)``.  It
    is a closed manifold only if the points are dense enough everywhere in the
    cell; otherwise a vertex is joined to its own periodic copy, or two
    vertices by two edges, and the result is not a simplicial mesh (before
    this check: qhull errors or "face repeats a vertex").  Three bounds, from
    the failure rates of 100-200 seeds (both samplings) at each setting:

    * ``R / r >= 1.5`` (:data:`TORUS_MIN_RATIO`): near a horn torus the points'
      density in the conformal cell falls like ``(R + r cos v)^2``, to
      ``((R - r) / (R + r))^2`` of its peak on the inner equator (1/25 at 1.5),
      so the inner equator is left uncovered.  Measured at ``N = 100``:
      ``R / r = 1.3`` fails 15 of 200 draws, 1.4 fails 2, 1.5 none.
    * ``N >= 40 sqrt((R / r)^2 - 1)`` (:data:`TORUS_POINTS_PER_CELL`): the cell's
      aspect ratio is ``sqrt((R / r)^2 - 1)``, so a thin tube needs that many
      times more points to put a few across it.  Measured: 40 (R / r = 2.69,
      10.05, 50.01 at N = 100, 400, 2000) fails in none of 200 draws; 34
      (R / r = 6, N = 200) in 1 of 40; 17 in 19 of 40.  The default
      ``R = 1, r = 0.4`` needs ``N >= 92``.
    * ``1e-100 <= r < R <= 1e100`` (:data:`TORUS_SIZE`): the mesh does not depend
      on the scale, but the generator and the truths square the radii
      (``sqrt(R^2 - r^2)``, ``K = cos v / (r (R + r cos v))``), which overflows
      past ``1e154``; within ``1e+-100`` these and the curvature values stay
      normal doubles with a wide margin.

    Parameters
    ----------
    n_points : int
        Number of vertices ``N``.
    R, r : float
        Major and minor radii.

    Raises
    ------
    ValueError
        One line starting with the radius to change, ``"R: "`` or ``"r: "``.
    """
    for key, x in (("R", R), ("r", r)):
        number = isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)
        if not number or not np.isfinite(x) or x <= 0:
            raise ValueError(f"{key}: must be a positive finite number, got {x!r}")
    lo, hi = TORUS_SIZE
    for key, x in (("R", R), ("r", r)):
        if not lo <= x <= hi:
            raise ValueError(f"{key}: must be in [{lo:g}, {hi:g}] (the radii are squared; the mesh does not depend on "
                             f"the scale), got {x!r}")
    if not r < R:
        raise ValueError(f"r: must be < R, got R={R!r}, r={r!r}")
    ratio = R / r
    if ratio < TORUS_MIN_RATIO:
        raise ValueError(f"R: R/r = {ratio:.4g} is below {TORUS_MIN_RATIO:g} (near a horn torus random points leave "
                         "the inner equator uncovered and the periodic triangulation is not a closed manifold)")
    need = int(np.ceil(TORUS_POINTS_PER_CELL * np.sqrt(ratio * ratio - 1.0)))
    if int(n_points) < need:
        raise ValueError(f"R: R/r = {ratio:.4g} needs N >= {TORUS_POINTS_PER_CELL} sqrt((R/r)^2 - 1) = {need} "
                         f"vertices, got N = {int(n_points)} (the tube is too thin for that many random points to "
                         "cover it; use a smaller R/r or more vertices)")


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
        Number of vertices, ``N >= 100`` and ``N >= 40 sqrt((R/r)^2 - 1)``
        (coarser periodic Delaunay triangulations can join two vertices by
        two different edges, which is not a simplicial mesh; this is detected
        and raised).
    seed : int, SeedSequence or Generator
    R, r : float
        Major and minor radii, ``1e-100 <= r``, ``R / r >= 1.5``,
        ``R <= 1e100`` (:func:`check_torus` gives the reasons).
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
        If ``N < 100``, the radii are out of the bounds of :func:`check_torus`,
        or the periodic triangulation is not a closed manifold (names the
        failing check).
    """
    n = int(n_points)
    if n < 100:
        raise ValueError(f"random_torus: n_points must be >= 100, got {n_points!r}")
    try:
        check_torus(n, R, r)
    except ValueError as exc:
        raise ValueError(f"random_torus: {exc}") from None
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
    from scipy.spatial import Delaunay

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
