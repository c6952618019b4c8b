"""Local structure of a mesh, as the paper's convergence results see it.

* :func:`parallelogram_deviation`: how far each valence-6 ring is from Theorem 4.1's (``th:val``) parallelogram
  criterion ``u_j - u = (u_{j-1} - u) + (u_{j+1} - u)``, ``j = 1 .. 6`` (indices mod 6);
* :func:`valence_counts`, :func:`obtuse_share`: the valence histogram and the share of obtuse triangles;
* :func:`vertex_shares`: the shares of vertices with ``S_p <= 0`` (the circumcentric Voronoi area, the
  denominator of G2, G3, G4, H1; :class:`curvature.VertexStatus` ``NONPOSITIVE_AREA``), of valence 6, and of
  rings meeting the criterion.

The criterion is about parameter points ``u_j`` of a smooth parametrisation ``F``; a mesh gives only
``p_j = F(u_j)``.  With ``e_j = p_j - p = J d_j + O(h^2)`` (``d_j = u_j - u``, ``J`` the Jacobian, ``h`` the edge
length), the ring of a parameter lattice has ``e_{j-1} + e_{j+1} - e_j = O(h^2)``: second-order terms of ``F``,
the normal part ``II(d, d) / 2`` and, in the tangent plane, the parametrisation's own curvature.  The measure
removes the normal part (projection onto the plane of the ring's normal, the normalised sum of
``e_j x e_{j+1}``) and compares the rest with the ring's size:

    ``delta = max_j |t_{j-1} + t_{j+1} - t_j| / mean_j |t_j|``   (``t_j``: ``e_j`` projected on the plane)

``delta = 0`` (to rounding) on a planar lattice, ``O(h)`` on the image of a lattice under a smooth map, and of
order 1 on a random (Delaunay) ring.  A ring *meets the criterion* when its valence is 6 and ``delta <= tol``.
Because ``delta = O(h)`` on a lattice image, the share of rings within a fixed tolerance grows with the
resolution; the shipped ``tol = 0.1`` (configs/meshers.yaml ``parallelogram_tol``) is met, at the finest
resolution of ``make meshers``, by 98-100 % of the Loop meshes' rings, 12-22 % of the CAD grid's (its 4 : 1
cells give a larger ``delta`` at the same ``h``), 40-46 % of gmsh's, at most 3 % of the remeshed and 12 % of
the marching-cubes rings, and by none of a random mesh's (``results/meshers/structure.csv``).  The measure free
of a tolerance is the order of the median ``delta`` in ``eta``: about 1 on a lattice image, 0 on an irregular
mesh (``structure.csv`` ``delta_order``).
"""

from __future__ import annotations

import numpy as np

import curvature
from curvature.mesh import gather_rings, one_rings

__all__ = ["parallelogram_deviation", "ring_measures", "valence_counts", "obtuse_share", "nonpositive_area",
           "MAX_VALENCE_BIN"]

#: Valences above this are counted in one bin, ``>= MAX_VALENCE_BIN`` (pole fans of the CAD grid).
MAX_VALENCE_BIN = 10


def parallelogram_deviation(rings) -> np.ndarray:
    """Theorem 4.1's parallelogram deviation ``delta`` of valence-6 rings (module docstring).

    Parameters
    ----------
    rings : (M, 6, 3) float array_like
        One-ring offsets ``p_j - p`` in cyclic order.

    Returns
    -------
    delta : (M,) float64 ndarray
        ``max_j |t_{j-1} + t_{j+1} - t_j| / mean_j |t_j|``, dimensionless; NaN for a ring with a zero normal.
    """
    e = np.asarray(rings, dtype=np.float64)
    if e.ndim != 3 or e.shape[1:] != (6, 3):
        raise ValueError(f"rings: expected an (M, 6, 3) array of valence-6 rings, got shape {e.shape}")
    n = np.cross(e, np.roll(e, -1, axis=1)).sum(axis=1)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = n / norm
        t = e - np.einsum("mjk,mk->mj", e, n)[:, :, None] * n[:, None, :]
        d = np.roll(t, 1, axis=1) + np.roll(t, -1, axis=1) - t
        delta = np.linalg.norm(d, axis=2).max(axis=1) / np.linalg.norm(t, axis=2).mean(axis=1)
    delta[norm[:, 0] == 0] = np.nan
    return delta


def ring_measures(vertices, faces, tol: float) -> dict:
    """Per-vertex valence, parallelogram deviation and criterion of a closed mesh.

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    tol : float
        The criterion's tolerance on ``delta``.

    Returns
    -------
    dict
        ``"valence"`` (V,) int64 (0 where the vertex has no closed ring); ``"delta"`` (V,) float64 (NaN but at
        valence 6); ``"parallelogram"`` (V,) bool: valence 6 and ``delta <= tol``.
    """
    v = np.asarray(vertices, dtype=np.float64)
    valence = np.zeros(v.shape[0], dtype=np.int64)
    delta = np.full(v.shape[0], np.nan)
    for n, (vids, ring) in one_rings(v, faces).items():
        valence[vids] = n
        if n == 6:
            delta[vids] = parallelogram_deviation(gather_rings(v, vids, ring))
    with np.errstate(invalid="ignore"):
        par = (valence == 6) & (delta <= tol)
    return {"valence": valence, "delta": delta, "parallelogram": par}


def valence_counts(valence) -> dict:
    """``{"v3": count, ..., "v9": count, "v>=10": count}`` of a valence array (0 = no ring: not counted)."""
    valence = np.asarray(valence)
    out = {f"v{k}": int(np.count_nonzero(valence == k)) for k in range(3, MAX_VALENCE_BIN)}
    out[f"v>={MAX_VALENCE_BIN}"] = int(np.count_nonzero(valence >= MAX_VALENCE_BIN))
    return out


def obtuse_share(vertices, faces) -> float:
    """The share of triangles with an angle > 90 degrees (a corner whose two edges have a negative dot product)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    dots = np.stack([np.einsum("ij,ij->i", b - a, c - a), np.einsum("ij,ij->i", a - b, c - b),
                     np.einsum("ij,ij->i", a - c, b - c)], axis=1)
    return float(np.mean((dots < 0).any(axis=1)))


def nonpositive_area(vertices, faces) -> np.ndarray:
    """(V,) bool: vertices whose circumcentric Voronoi area ``S_p <= 0`` (:class:`curvature.VertexStatus`)."""
    st = curvature.vertex_status(vertices, faces)
    return (st & int(curvature.VertexStatus.NONPOSITIVE_AREA)) != 0
