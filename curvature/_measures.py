"""Mesh measures: unique edges, Euler characteristic, mean edge length, closed-manifold check."""

from __future__ import annotations

import numpy as np

from ._edges import _Edges
from ._mesh_validate import _as_faces, validate_mesh
from ._topology import _topology
from ._vertex_status import VertexStatus

__all__ = ["unique_edges", "euler_characteristic", "mean_edge_length", "check_closed_manifold"]

# --- mesh measures (edges, Euler characteristic, closedness) ---------------------------------------------------


#: Largest vertex index :func:`unique_edges` takes without a vertex array (its keys ``i * V + j`` fit in int64).
_MAX_INDEX = 3_037_000_498


def _edge_keys(f: np.ndarray, n_vertices: int) -> np.ndarray:
    """``(E,)`` int64 distinct undirected edge keys ``lo * V + hi`` of validated faces, ascending (:class:`_Edges`)."""
    return _Edges(f, n_vertices).keys


def unique_edges(faces) -> np.ndarray:
    """The undirected edges of a triangle mesh.

    Parameters
    ----------
    faces : (F, 3) int array_like
        Vertex indices (``F = 0`` allowed).

    Returns
    -------
    edges : (E, 2) int64 ndarray
        Each edge once, as ``(i, j)`` with ``i < j``, sorted lexicographically
        (the same rows as ``np.unique(np.sort(edges, axis=1), axis=0)``).

    Raises
    ------
    ValueError
        Faces that are not an ``(F, 3)`` array of non-negative integers, or a
        face repeating a vertex (see :func:`validate_mesh`).

    Notes
    -----
    The edge pairing of the ring builder (one sort of the packed keys
    ``i * V + j``); ``np.unique(..., axis=0)`` on the 6e6 half-edges of a
    10^6-vertex mesh is several times slower.
    """
    f = np.asarray(faces)
    if f.ndim == 2 and f.shape == (0, 3):
        return np.zeros((0, 2), dtype=np.int64)
    f = _as_faces(f, np.iinfo(np.int64).max)  # non-negative integers, no repeated vertex
    n = int(f.max()) + 1  # V: the largest index + 1
    if n > _MAX_INDEX + 1:
        raise ValueError(f"faces: vertex index {n - 1} is too large (at most {_MAX_INDEX}, so that the edge keys "
                         "i * V + j fit in int64)")
    key = _edge_keys(f, n)
    return np.stack([key // n, key % n], axis=1)


def euler_characteristic(vertices, faces) -> int:
    """``V - E + F`` over the referenced vertices.

    Parameters
    ----------
    vertices : (V, 3) float array_like
    faces : (F, 3) int array_like

    Returns
    -------
    chi : int
        2 for a closed genus-0 mesh, 0 for a torus.
    """
    v, f = validate_mesh(vertices, faces)
    used = np.bincount(f.ravel(), minlength=v.shape[0]) > 0
    return int(np.count_nonzero(used) - _edge_keys(f, v.shape[0]).shape[0] + f.shape[0])


def mean_edge_length(vertices, faces, *, return_std: bool = False):
    """Mean length of the undirected edges (the paper's ``eta`` of Table 2).

    Parameters
    ----------
    vertices : (V, 3) float array_like
    faces : (F, 3) int array_like
    return_std : bool
        Also return the standard deviation of the edge lengths.

    Returns
    -------
    eta : float
        Mean over :func:`unique_edges` (each edge counted once).
    eta_std : float
        Only with ``return_std``: their (population) standard deviation.
    """
    v, f = validate_mesh(vertices, faces)
    n = v.shape[0]
    key = _edge_keys(f, n)  # the rows of unique_edges(f), in its order
    length = np.linalg.norm(v[key % n] - v[key // n], axis=1)
    if return_std:
        return float(length.mean()), float(length.std())
    return float(length.mean())


def check_closed_manifold(vertices, faces, expected_chi: int | None = None, where: str = "mesh") -> None:
    """Raise ``ValueError`` unless the mesh is a closed, consistently oriented manifold.

    Parameters
    ----------
    vertices : (V, 3) float array_like
    faces : (F, 3) int array_like
    expected_chi : int, optional
        Also require ``V - E + F == expected_chi``.
    where : str
        Prefix of the message (e.g. the generator's name).

    Raises
    ------
    ValueError
        One line ``"<where>: ..."`` naming the first failed check, in this
        order: invalid arrays (:func:`validate_mesh`, e.g. a face repeating a
        vertex); an edge with a single face (boundary) or more than two
        faces; two faces running an edge in the same direction (inconsistent
        orientation); an unreferenced vertex; a vertex whose faces are not one
        closed disk fan (:func:`one_rings` status); the Euler characteristic.
    """
    try:
        v, f = validate_mesh(vertices, faces)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    nv = v.shape[0]
    e = _Edges(f, nv)

    def edge(i):  # the half-edge of the first edge of group i
        h = e.order[e.starts[i]]
        return int(e.tail[h]), int(e.head[h])

    if (one := np.flatnonzero(e.counts == 1)).size:
        raise ValueError(f"{where}: edge {edge(one[0])} has a single face (boundary; {one.size} such edges)")
    if (many := np.flatnonzero(e.counts > 2)).size:
        raise ValueError(f"{where}: edge {edge(many[0])} has {int(e.counts[many[0]])} faces (non-manifold)")
    if e.same_direction.any():
        a, _ = e.inconsistent_pairs()
        raise ValueError(f"{where}: directed edge ({int(e.tail[a[0]])}, {int(e.head[a[0]])}) is used by two faces "
                         "(inconsistent orientation)")
    used = np.zeros(nv, dtype=bool)
    used[f.ravel()] = True
    if not used.all():
        raise ValueError(f"{where}: vertex {np.flatnonzero(~used)[0]} is unreferenced")
    _, _, _, status = _topology(v, f, False)
    if np.any(status):
        i = int(np.flatnonzero(status)[0])
        raise ValueError(f"{where}: vertex {i} is {VertexStatus.describe(int(status[i]))} (not a closed disk fan)")
    if expected_chi is not None:
        chi = nv - e.keys.shape[0] + f.shape[0]
        if chi != expected_chi:
            raise ValueError(f"{where}: Euler characteristic {chi}, expected {expected_chi}")
