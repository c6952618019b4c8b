"""Validation of mesh arrays: every structural problem is one ``ValueError`` naming the vertex or face."""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["validate_mesh"]



def _as_vertices(vertices) -> np.ndarray:
    try:
        v = np.asarray(vertices)
    except Exception as exc:
        raise ValueError(f"vertices: expected a numeric (V, 3) array, could not convert ({exc})") from None
    if v.dtype == object or v.dtype == bool or not (
        np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)
    ):
        raise ValueError(f"vertices: expected a numeric (V, 3) array, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices: expected shape (V, 3), got shape {v.shape}")
    if v.shape[0] == 0:
        raise ValueError("vertices: the mesh has no vertices")
    v = np.ascontiguousarray(v, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflowing sum of finite values is checked exactly below
        total = v.sum()
    if not np.isfinite(total):  # one pass; NaN/inf (or overflow) propagate into the sum
        bad = ~np.isfinite(v).all(axis=1)
    else:
        bad = np.zeros(1, dtype=bool)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"vertices: vertex {i} has a non-finite coordinate {v[i].tolist()} "
            f"({int(bad.sum())} such vertices)"
        )
    return v


def _as_faces(faces, n_vertices: int) -> np.ndarray:
    try:
        f = np.asarray(faces)
    except Exception:
        f = None
    if f is None or f.dtype == object:
        # Ragged input: name the first face that is not a triangle.
        try:
            for i, face in enumerate(faces):
                if len(face) != 3:
                    raise ValueError(
                        f"faces: face {i} has {len(face)} vertices; only triangles are supported"
                    )
        except TypeError:
            pass
        raise ValueError("faces: expected an (F, 3) integer array of vertex indices")
    if f.ndim != 2 or f.shape[1] != 3:
        if f.ndim == 2:
            raise ValueError(
                f"faces: expected triangles, shape (F, 3); got {f.shape[1]} vertices per face "
                f"(shape {f.shape}, face 0 = {f[0].tolist() if len(f) else []})"
            )
        raise ValueError(f"faces: expected shape (F, 3), got shape {f.shape}")
    if f.shape[0] == 0:
        raise ValueError("faces: the mesh has no faces")
    if f.dtype == bool or not (np.issubdtype(f.dtype, np.integer) or np.issubdtype(f.dtype, np.floating)):
        raise ValueError(f"faces: expected integer vertex indices, got dtype {f.dtype}")
    if np.issubdtype(f.dtype, np.floating):
        bad = ~(np.isfinite(f) & (f == np.round(f))).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"faces: face {i} = {f[i].tolist()} has a non-integer vertex index")
    # Range checks in the input's own dtype, before the cast to int64 (which would wrap uint64
    # and float indices >= 2**63 to negative numbers); messages show the values as given.
    lo, hi = f.min(), f.max()  # cheap global checks; per-face search only on error
    given = "" if f.dtype == np.int64 else f" ({f.dtype} indices)"
    if lo < 0:
        neg = (f < 0).any(axis=1)
        i = int(np.flatnonzero(neg)[0])
        raise ValueError(f"faces: face {i} = {f[i].tolist()} has a negative vertex index{given}")
    if hi >= n_vertices:
        big = (f >= n_vertices).any(axis=1)
        i = int(np.flatnonzero(big)[0])
        raise ValueError(
            f"faces: face {i} = {f[i].tolist()} has a vertex index out of range{given} "
            f"(the mesh has {n_vertices} vertices, valid indices 0..{n_vertices - 1})"
        )
    f = np.ascontiguousarray(f, dtype=np.int64)
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    rep = a == b
    rep |= b == c
    rep |= c == a
    if rep.any():
        i = int(np.flatnonzero(rep)[0])
        raise ValueError(f"faces: face {i} = {f[i].tolist()} repeats a vertex ({int(rep.sum())} such faces)")
    return f


def _warn_duplicate_faces(f: np.ndarray) -> None:
    """Warn, naming the first pair, if two faces use the same three vertices.

    Duplicate faces are a common cause of non-manifold edges (each of their
    edges then has more than two faces), so the status alone would hide it.
    """
    key = np.sort(f, axis=1)
    order = np.lexsort(key.T[::-1])
    same = (key[order[1:]] == key[order[:-1]]).all(axis=1)
    if same.any():
        k = int(np.flatnonzero(same)[0])
        i, j = sorted((int(order[k]), int(order[k + 1])))
        warnings.warn(
            f"faces: face {j} = {f[j].tolist()} uses the same vertices as face {i} = {f[i].tolist()} "
            f"({int(same.sum())} duplicate faces); their edges are non-manifold, so their vertices get NaN",
            UserWarning,
            stacklevel=4,
        )


def validate_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """Check a mesh's arrays and return them as ``float64`` / ``int64``.

    Parameters
    ----------
    vertices : (V, 3) float array_like
    faces : (F, 3) int array_like
        Integer dtype, or floats with integral values.

    Returns
    -------
    vertices : (V, 3) float64 ndarray
    faces : (F, 3) int64 ndarray

    Raises
    ------
    ValueError
        Naming the first offending vertex or face: non-finite coordinate,
        non-triangular faces, non-integer / negative / out-of-range index,
        a face repeating a vertex.  Orientation is checked by the functions
        that build rings.
    """
    v = _as_vertices(vertices)
    return v, _as_faces(faces, v.shape[0])
