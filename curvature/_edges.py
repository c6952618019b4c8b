"""The half-edge pairing of a face list: undirected edges with their faces, consistent orientation, edge status.

The fallback of :mod:`curvature._topology` (its docstring: built only when some vertex's fan walk fails) and
what :func:`orient_faces` and the mesh measures (:mod:`curvature._measures`) read: one sort of the undirected
edge keys ``lo * V + hi`` pairs the half-edges; an edge with one face is a boundary, with more than two
non-manifold, and two faces running it in the same direction are inconsistently oriented.
"""

from __future__ import annotations

import numpy as np

from ._vertex_status import VertexStatus

__all__ = ["orient_faces"]


class _Edges:
    """Half-edge pairing of a face list (the fallback of the module docstring)."""

    def __init__(self, faces: np.ndarray, n_vertices: int):
        self.faces = faces
        self.n_vertices = n_vertices
        self.tail = faces.ravel()
        head = np.empty_like(faces)
        head[:, :2] = faces[:, 1:]
        head[:, 2] = faces[:, 0]
        self.head = head = head.ravel()
        tail = self.tail
        h = tail.shape[0]
        key = np.minimum(tail, head)  # undirected edge key lo * V + hi, in place
        key *= np.int64(n_vertices)
        key += np.maximum(tail, head)
        key_bits = int(n_vertices * n_vertices - 1).bit_length()
        h_bits = int(h - 1).bit_length()
        if key_bits + h_bits <= 64:
            # Pack (edge key, half-edge id) into one uint64 and sort values: numpy's
            # SIMD sort of integers is several times faster than argsort.
            packed = key.view(np.uint64)  # keys are non-negative
            packed <<= np.uint64(h_bits)
            packed |= np.arange(h, dtype=np.uint64)
            packed.sort()
            order = (packed & np.uint64((1 << h_bits) - 1)).view(np.int64)
            packed >>= np.uint64(h_bits)
            ks = packed
        else:
            order = np.argsort(key)
            ks = key[order]
        first = np.empty(h, dtype=bool)
        first[0] = True
        np.not_equal(ks[1:], ks[:-1], out=first[1:])
        starts = np.flatnonzero(first)
        counts = np.diff(np.append(starts, h))
        self.order, self.starts, self.counts = order, starts, counts
        #: ``(E,)`` the distinct undirected keys ``lo * V + hi``, ascending (the edges of :func:`unique_edges`).
        self.keys = ks[starts].view(np.int64)
        two = starts[counts == 2]
        a, b = order[two], order[two + 1]
        forward = tail < head  # 1 byte per half-edge: cheaper to gather than tail itself
        self.same_direction = forward[a] == forward[b]
        self.pair_a, self.pair_b = a, b

    def inconsistent_pairs(self):
        """Half-edge pairs ``(a, b)`` of manifold edges run in the same direction."""
        return self.pair_a[self.same_direction], self.pair_b[self.same_direction]

    def flagged_vertices(self, count_mask: np.ndarray) -> np.ndarray:
        """``(V,)`` bool: endpoints of the edges whose face count satisfies `count_mask`."""
        sel = self.starts[count_mask]
        hs = self.order[sel]
        out = np.zeros(self.n_vertices, dtype=bool)
        out[self.tail[hs]] = True
        out[self.head[hs]] = True
        return out


def _orientation_error(faces: np.ndarray, edges: _Edges) -> ValueError:
    a, b = edges.inconsistent_pairs()
    fa, fb = int(a[0] // 3), int(b[0] // 3)
    u, w = int(edges.tail[a[0]]), int(edges.head[a[0]])
    return ValueError(
        f"faces: faces {fa} = {faces[fa].tolist()} and {fb} = {faces[fb].tolist()} share edge "
        f"({u}, {w}) but are inconsistently oriented (both run it as {u} -> {w}); "
        f"{a.shape[0]} such edges in all. Reorder the faces or pass fix_orientation=True."
    )


def orient_faces(faces: np.ndarray, n_vertices: int) -> tuple[np.ndarray, int]:
    """Orient faces consistently across every manifold edge.

    Faces are connected through edges with exactly two faces.  In each
    connected component the orientation held by the majority of faces is kept
    (ties: that of the lowest-numbered face) and the other faces are flipped
    (their last two vertices swapped).  Implemented with one
    ``scipy.sparse.csgraph.connected_components`` call on the doubled graph
    whose nodes are (face, keep) and (face, flip).

    Parameters
    ----------
    faces : (F, 3) int64 ndarray
        Validated faces.
    n_vertices : int

    Returns
    -------
    faces : (F, 3) int64 ndarray
        A consistently oriented copy.
    n_flipped : int

    Raises
    ------
    ValueError
        If a component is not orientable (e.g. a Moebius strip), naming a face of it.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nf = faces.shape[0]
    e = _Edges(faces, n_vertices)
    fa, fb = e.pair_a // 3, e.pair_b // 3
    flip = e.same_direction
    rows = np.concatenate([fa, fa + nf])
    cols = np.concatenate([np.where(flip, fb + nf, fb), np.where(flip, fb, fb + nf)])
    graph = coo_matrix((np.ones(rows.shape[0], dtype=np.int8), (rows, cols)), shape=(2 * nf, 2 * nf))
    _, lab = connected_components(graph, directed=False)
    keep_lab, flip_lab = lab[:nf], lab[nf:]
    bad = keep_lab == flip_lab
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"faces: the connected component containing face {i} = {faces[i].tolist()} "
            "is not orientable (e.g. a Moebius strip); it cannot be oriented consistently"
        )
    n_lab = int(lab.max()) + 1
    keep_count = np.bincount(keep_lab, minlength=n_lab)
    first_face = np.full(n_lab, nf, dtype=np.int64)
    np.minimum.at(first_face, keep_lab, np.arange(nf))
    kf, kk = keep_count[flip_lab], keep_count[keep_lab]
    do_flip = (kf > kk) | ((kf == kk) & (first_face[flip_lab] < first_face[keep_lab]))
    out = faces.copy()
    out[do_flip, 1], out[do_flip, 2] = faces[do_flip, 2], faces[do_flip, 1]
    return out, int(do_flip.sum())


def _edge_status(edges: _Edges, n_vertices: int) -> np.ndarray:
    """``(V,)`` uint16 ``BOUNDARY`` / ``NON_MANIFOLD`` flags from the edge pairing.

    ``BOUNDARY``: an incident edge with one face; ``NON_MANIFOLD``: an incident
    edge with more than two faces, or more than one open fan (corners whose
    entering edge, ``faces[f, k + 2] -> faces[f, k]``, has no twin).  Assumes a
    consistent orientation.
    """
    status = np.zeros(n_vertices, dtype=np.uint16)
    status[edges.flagged_vertices(edges.counts == 1)] |= np.uint8(VertexStatus.BOUNDARY)
    status[edges.flagged_vertices(edges.counts > 2)] |= np.uint8(VertexStatus.NON_MANIFOLD)
    paired = np.zeros(edges.tail.shape[0], dtype=bool)
    paired[edges.pair_a] = True
    paired[edges.pair_b] = True
    # The half-edge entering corner 3f + k is 3f + (k + 2) % 3.
    open_corner = ~paired.reshape(-1, 3)[:, [2, 0, 1]].ravel()
    open_ends = np.bincount(edges.tail[open_corner], minlength=n_vertices)
    status[open_ends > 1] |= np.uint8(VertexStatus.NON_MANIFOLD)
    return status
