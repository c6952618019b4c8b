"""Mesh repair: merging the duplicate vertices of a triangle soup (STL files, one copy of a vertex per facet)."""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["merge_duplicate_vertices"]


def merge_duplicate_vertices(vertices: np.ndarray, faces: np.ndarray,
                             tol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices that coincide (as in STL, one copy per facet), exactly or within `tol`.

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    tol : float
        0 (default): merge vertices with identical coordinates.  ``tol > 0``:
        merge vertices at Euclidean distance ``<= tol`` (pairs found with
        ``scipy.spatial.cKDTree.query_pairs``), and every vertex connected to
        them through such pairs (so a chain of close points merges even if its
        ends are farther apart than `tol`).  A merged vertex keeps the
        coordinates of its first copy.

    Returns
    -------
    vertices : (U, 3) float64 ndarray
        The distinct points, in order of first appearance.
    faces : (F', 3) int64 ndarray
        Faces re-indexed; faces that collapse (two corners merged into one
        vertex) are dropped with a ``UserWarning``.

    Raises
    ------
    ValueError
        If `tol` is negative or not finite, or not smaller than half the
        median edge length (it would then merge distinct vertices, and the
        pair search would grow like ``V**2``).
    """
    try:
        tol = float(tol)
    except (TypeError, ValueError):
        raise ValueError(f"tol: expected a distance >= 0, got {tol!r:.60}") from None
    if not np.isfinite(tol) or tol < 0:
        raise ValueError(f"tol: expected a finite distance >= 0, got {tol!r}")
    v = np.asarray(vertices, dtype=np.float64) + 0.0  # -0.0 -> 0.0
    f = np.asarray(faces, dtype=np.int64)
    if tol == 0.0:
        # Sort by a 64-bit hash of the coordinate bits (4x faster than a lexsort of the rows); stable,
        # so within a group of equal rows the first copy comes first.  Equal rows have equal hashes;
        # if two different rows share a hash, fall back to the exact lexsort.
        u = np.ascontiguousarray(v).view(np.uint64)
        h = np.zeros(v.shape[0], dtype=np.uint64)
        for j in range(3):  # splitmix64's finaliser over the three coordinates
            h ^= u[:, j]
            h ^= h >> np.uint64(30)
            h *= np.uint64(0xBF58476D1CE4E5B9)
            h ^= h >> np.uint64(27)
            h *= np.uint64(0x94D049BB133111EB)
            h ^= h >> np.uint64(31)
        order = np.argsort(h, kind="stable")
        vs = v[order]
        new_group = np.empty(v.shape[0], dtype=bool)
        new_group[:1] = True
        np.any(vs[1:] != vs[:-1], axis=1, out=new_group[1:])
        hs = h[order]
        if (new_group[1:] & (hs[1:] == hs[:-1])).any():  # a hash collision
            order = np.lexsort(v.T[::-1])
            vs = v[order]
            np.any(vs[1:] != vs[:-1], axis=1, out=new_group[1:])
        inv = np.empty(v.shape[0], dtype=np.int64)
        inv[order] = np.cumsum(new_group) - 1
        first = order[new_group]
    else:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

        if f.shape[0]:
            edge = float(np.median(np.linalg.norm(v[f[:, 1]] - v[f[:, 0]], axis=1)))
            if tol >= 0.5 * edge:  # and the pair search below would grow like V**2
                raise ValueError(
                    f"tol: {tol!r} is not small against the edges (median edge length {edge:.3g}); "
                    "merging would collapse the mesh, not join copies of a vertex"
                )

        pairs = cKDTree(v).query_pairs(tol, output_type="ndarray")
        graph = coo_matrix((np.ones(pairs.shape[0], dtype=np.int8), (pairs[:, 0], pairs[:, 1])),
                           shape=(v.shape[0], v.shape[0]))
        n_comp, inv = connected_components(graph, directed=False)
        first = np.full(n_comp, v.shape[0], dtype=np.int64)
        np.minimum.at(first, inv, np.arange(v.shape[0]))
    order = np.argsort(first)  # groups in order of first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.shape[0])
    new_f = rank[inv][f]
    collapsed = (new_f[:, 0] == new_f[:, 1]) | (new_f[:, 1] == new_f[:, 2]) | (new_f[:, 2] == new_f[:, 0])
    if collapsed.any():
        warnings.warn(
            f"merging duplicate vertices collapsed {int(collapsed.sum())} faces "
            f"(first: face {int(np.flatnonzero(collapsed)[0])}); they were dropped",
            UserWarning,
            stacklevel=3,
        )
        new_f = new_f[~collapsed]
    return v[first[order]], new_f
