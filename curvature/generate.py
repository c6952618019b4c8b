"""Test meshes: random sphere triangulations, icospheres and grid tori.

Every generator returns ``(vertices, faces)`` with ``vertices`` a ``(V, 3)``
float64 array and ``faces`` an ``(F, 3)`` int64 array of vertex indices,
oriented consistently with outward normals (counter-clockwise seen from
outside), so the meshes can be fed straight to
:func:`curvature.vertex_curvature`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["random_sphere", "icosphere", "grid_torus", "orient_outward", "outward_hull_faces"]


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
