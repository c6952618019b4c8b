"""Face blocks shared by the readers: cell blocks in meshio's shape, fan triangulation, token counts."""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_INDEX", "Cells", "PrecomputedTriangles", "triangulate_cells", "fan_triangles", "tokens_per_line"]

#: Largest vertex index accepted from a file (int64 arithmetic stays exact below it).
MAX_INDEX = 1 << 62


def triangulate_cells(cells) -> tuple[list, dict, dict]:
    """Triangle blocks from meshio-style cell blocks (``type``, ``data``), in file order.

    ``triangle`` blocks are kept; ``quad`` and ``polygon*`` blocks with ``k >= 3``
    vertices per cell are fan-triangulated, ``(c_0, c_i, c_{i+1})`` for
    ``i = 1 .. k-2`` (one block per ``i``: for quads the split along the
    diagonal ``(0, 2)``); every other cell type (``line``, ``vertex``, volume
    or higher-order cells) is skipped.

    Returns
    -------
    blocks : list of (F_b, 3) int64 ndarray
    polygons : dict int -> int
        Number of polygon cells (not triangles or quads) fan-triangulated, per ``k``.
    skipped : dict str -> int
        Number of skipped cells per cell type.
    """
    blocks, polygons, skipped = [], {}, {}
    for block in cells:
        data = np.asarray(block.data)
        if data.dtype.kind not in "iu":
            data = data.astype(np.int64)
        n = data.shape[0] if data.ndim else 0
        k = data.shape[1] if data.ndim == 2 else 0
        surface = block.type in ("triangle", "quad") or block.type.startswith("polygon")
        if not surface or k < 3:
            if n:
                skipped[block.type] = skipped.get(block.type, 0) + n
            continue
        if k == 3:
            blocks.append(data)
            continue
        blocks.extend(data[:, [0, i, i + 1]] for i in range(1, k - 1))  # loop over the corners of one cell size
        if block.type != "quad" and n:
            polygons[k] = polygons.get(k, 0) + n
    return blocks, polygons, skipped


class Cells:
    """A cell block in meshio's shape (``type``, ``data``)."""

    def __init__(self, type_: str, data):
        self.type, self.data = type_, np.asarray(data, dtype=np.int64)


class PrecomputedTriangles(Cells):
    """Triangles a reader already fan-triangulated, with the polygon counts it saw."""

    def __init__(self, data, polygons: dict):
        super().__init__("triangle", data)
        self.polygons = polygons


def fan_triangles(flat: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Fan triangles ``(c_0, c_i, c_{i+1})`` of polygons given as concatenated corners, in polygon order.

    Parameters
    ----------
    flat : (sum(sizes),) int64 ndarray
    sizes : (P,) int64 ndarray
        Corners per polygon, each ``>= 3``.

    Returns
    -------
    (sum(sizes - 2), 3) int64 ndarray
    """
    start = np.cumsum(sizes) - sizes
    n_tri = sizes - 2
    owner = np.repeat(np.arange(sizes.shape[0]), n_tri)
    i = np.arange(owner.shape[0]) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    s = start[owner]
    return np.stack([flat[s], flat[s + 1 + i], flat[s + 2 + i]], axis=1)


def tokens_per_line(lines: list) -> np.ndarray:
    """Number of whitespace-separated tokens on each of `lines`, vectorised over the joined bytes.

    Returns
    -------
    (len(lines),) int64 ndarray
    """
    if not lines:
        return np.zeros(0, dtype=np.int64)
    b = np.frombuffer(("\n".join(lines) + "\n").encode("utf-8", errors="replace"), dtype=np.uint8)
    space = (b <= 32) & ((b == 32) | ((b >= 9) & (b <= 13)))
    start = np.flatnonzero(~space[1:] & space[:-1]) + 1  # first byte of every token but one at byte 0
    if not space[0]:
        start = np.concatenate([[0], start])
    line = np.searchsorted(np.flatnonzero(b == 10), start)  # the line each token starts on
    return np.bincount(line, minlength=len(lines)).astype(np.int64)[: len(lines)]
