"""Reading triangle meshes and writing per-vertex values (meshio, imported lazily).

Formats: anything meshio reads with triangle (or quad / polygon) cells, in
particular OBJ, PLY, OFF and STL.  Values are written as PLY vertex properties or as CSV.
The file's vertex numbering is kept, and G5 depends on it: each one-ring starts at its smallest-index neighbour.
"""

from __future__ import annotations

import contextlib
import io as _io
import os
import warnings

import numpy as np

__all__ = ["read_mesh", "merge_duplicate_vertices", "write_vertex_values", "OUTPUT_FORMATS"]

#: File extensions :func:`write_vertex_values` writes.
OUTPUT_FORMATS = (".ply", ".csv")


def merge_duplicate_vertices(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices with identical coordinates (as in STL, one copy per facet).

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray

    Returns
    -------
    vertices : (U, 3) float64 ndarray
        The distinct points, in order of first appearance.
    faces : (F', 3) int64 ndarray
        Faces re-indexed; faces that collapse (two corners merged into one
        vertex) are dropped with a ``UserWarning``.
    """
    v = np.asarray(vertices, dtype=np.float64) + 0.0  # -0.0 -> 0.0
    f = np.asarray(faces, dtype=np.int64)
    _, first, inv = np.unique(v, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    order = np.argsort(first)  # unique rows in order of first appearance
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


def _triangulate_cells(cells) -> tuple[list, dict, dict]:
    """Triangle blocks from meshio cell blocks, in file order.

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
        data = np.asarray(block.data, dtype=np.int64)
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


class _Cells:
    """A cell block in meshio's shape (``type``, ``data``)."""

    def __init__(self, type_: str, data):
        self.type, self.data = type_, np.asarray(data, dtype=np.int64)


def _read_obj_geometry(name: str):
    """Vertices and polygon cells of an OBJ file, ignoring ``vt``/``vn`` and everything else.

    The fallback for OBJ files meshio refuses (it insists on as many normals
    and texture coordinates as vertices, which most exported files do not
    have).  ``f`` entries may be ``i``, ``i/t``, ``i//n`` or ``i/t/n``, with
    negative (relative) indices.  Returns ``(points (V, 3), [cell blocks])``.
    """
    points, faces = [], {}
    with open(name, encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                try:
                    points.append([float(x) for x in parts[1:4]])
                except ValueError:
                    raise ValueError(f"{name}: line {lineno}: bad vertex {line.strip()[:80]!r}") from None
                if len(points[-1]) != 3:
                    raise ValueError(f"{name}: line {lineno}: a vertex needs 3 coordinates, got {line.strip()[:80]!r}")
            elif parts[0] == "f":
                try:
                    ids = [int(t.split("/")[0]) for t in parts[1:]]
                except ValueError:
                    raise ValueError(f"{name}: line {lineno}: bad face {line.strip()[:80]!r}") from None
                ids = [i - 1 if i > 0 else len(points) + i for i in ids]  # 1-based, or relative
                faces.setdefault(len(ids), []).append(ids)
    cells = [_Cells("triangle" if k == 3 else "quad" if k == 4 else "polygon", f) for k, f in sorted(faces.items())]
    return np.asarray(points, dtype=np.float64).reshape(-1, 3), cells


def read_mesh(path, *, merge_duplicates: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh from a file (OBJ, PLY, OFF, STL, ... via meshio).

    Parameters
    ----------
    path : str or os.PathLike
    merge_duplicates : bool, optional
        Merge vertices with identical coordinates (see
        :func:`merge_duplicate_vertices`).  Default: only for STL, which
        stores every facet with its own copy of its corners, so that without
        merging no vertex would have a one-ring.

    Returns
    -------
    vertices : (V, 3) float64 ndarray
        In file order (merged: in order of first appearance).  G5 depends on this numbering: each
        one-ring starts at its smallest-index neighbour.
    faces : (F, 3) int64 ndarray
        The triangle cells of the file, in file order, with every quad or
        polygon cell of ``k`` vertices fan-triangulated into the ``k - 2``
        triangles ``(c_0, c_i, c_{i+1})`` (a quad is split along its diagonal
        ``(0, 2)``; a fan is a valid triangulation of convex and star-shaped-from-``c_0``
        polygons).  Polygons other than quads raise a ``UserWarning`` with
        their count; cells that are not surface polygons (``line``,
        ``vertex``, volume cells, ...) are skipped with a ``UserWarning``
        naming their type and count.

    Raises
    ------
    ValueError
        Naming the file: it does not exist, meshio cannot read it (unknown
        format, corrupt content), its points are not 3-D, or it holds no
        triangles.
    """
    import meshio

    name = os.fspath(path)
    if not os.path.exists(name):
        raise ValueError(f"{name}: no such file")
    if os.path.isdir(name):
        raise ValueError(f"{name}: is a directory, not a mesh file")
    chatter = _io.StringIO()  # meshio prints its complaints; keep them for the message
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            warnings.simplefilter("ignore")
            mesh = meshio.read(name)
    except (Exception, SystemExit) as exc:  # meshio raises many types, and sys.exit()s on some
        text = str(exc).strip() if not isinstance(exc, SystemExit) else ""
        text = text or " ".join(chatter.getvalue().split()) or type(exc).__name__
        if not name.lower().endswith(".obj"):
            raise ValueError(f"{name}: cannot read mesh ({text.splitlines()[0][:300]})") from None
        mesh = None
    if mesh is None:  # an OBJ meshio refused (vt/vn counts differ from v): read its geometry ourselves
        points, cells = _read_obj_geometry(name)
    else:
        points, cells = mesh.points, mesh.cells
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected 3-D points, got an array of shape {points.shape}")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(points.shape[0])])
    blocks, polygons, skipped = _triangulate_cells(cells)
    if not blocks or sum(b.shape[0] for b in blocks) == 0:
        kinds = ", ".join(sorted({b.type for b in cells if len(b.data)})) or "none"
        raise ValueError(f"{name}: the file holds no triangles (cell types: {kinds})")
    if polygons:
        n_cells = sum(polygons.values())
        sizes = ", ".join(f"{n} with {k} vertices" for k, n in sorted(polygons.items()))
        n_tri = sum(n * (k - 2) for k, n in polygons.items())
        warnings.warn(
            f"{name}: fan-triangulated {n_cells} polygon cell{'s' if n_cells != 1 else ''} ({sizes}) "
            f"into {n_tri} triangles",
            UserWarning,
            stacklevel=2,
        )
    if skipped:
        what = ", ".join(f"{n} {t!r} cell{'s' if n != 1 else ''}" for t, n in skipped.items())
        warnings.warn(f"{name}: skipped {what} (not surface polygons)", UserWarning, stacklevel=2)
    faces = np.concatenate(blocks)
    bad = ((faces < 0) | (faces >= points.shape[0])).any(axis=1)
    if bad.any():  # for every reader: a face index past the vertex list is a broken file
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name}: a face refers to a vertex that does not exist: face {i} = {faces[i].tolist()} "
            f"(0-based, after triangulation; the file has {points.shape[0]} vertices)"
        )
    if merge_duplicates is None:
        merge_duplicates = name.lower().endswith(".stl")
    if merge_duplicates:
        points, faces = merge_duplicate_vertices(points, faces)
    return points, faces


def unsupported_output_message(path) -> str | None:
    """``None`` if :func:`write_vertex_values` can write `path` (by its extension), else the error text."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower()
    if ext in OUTPUT_FORMATS:
        return None
    return f"{name}: unsupported output format {ext or '(none)'!r}; use {' or '.join(OUTPUT_FORMATS)}"


def write_vertex_values(path, vertices, faces, values: dict, status=None) -> None:
    """Write per-vertex values as PLY vertex properties or as CSV (by extension).

    Parameters
    ----------
    path : str or os.PathLike
        Ending in ``.ply`` (binary PLY: the mesh, with one double vertex
        property per entry of `values` and a ``uint8`` property ``status``)
        or ``.csv`` (one row per vertex: ``vertex, x, y, z``, one column per
        entry of `values`, ``status`` code and ``reason`` text).
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    values : dict of str to (V,) float ndarray
        E.g. the dict returned by :func:`curvature.vertex_curvature`.  NaN is
        written as ``nan``.
    status : (V,) uint8 ndarray, optional
        :class:`curvature.mesh.VertexStatus` codes.

    Raises
    ------
    ValueError
        For another extension or arrays of the wrong length.
    """
    from .mesh import VertexStatus

    name = os.fspath(path)
    v = np.asarray(vertices, dtype=np.float64)
    nv = v.shape[0]
    cols = {}
    for key, val in values.items():
        arr = np.asarray(val, dtype=np.float64)
        if arr.shape != (nv,):
            raise ValueError(f"{name}: values[{key!r}] has shape {arr.shape}, expected ({nv},)")
        cols[str(key)] = arr
    if status is not None:
        status = np.asarray(status).astype(np.uint8)
        if status.shape != (nv,):
            raise ValueError(f"{name}: status has shape {status.shape}, expected ({nv},)")
    ext = os.path.splitext(name)[1].lower()
    if ext == ".ply":
        import meshio

        point_data = dict(cols)
        if status is not None:
            point_data["status"] = status
        cells = np.asarray(faces, dtype=np.int32 if nv < 2**31 else np.int64)
        mesh = meshio.Mesh(v, [("triangle", cells)], point_data=point_data)
        meshio.write(name, mesh, file_format="ply", binary=True)
    elif ext == ".csv":
        header = ["vertex", "x", "y", "z", *cols]
        table = np.column_stack([np.arange(nv), v, *cols.values()]) if cols else np.column_stack([np.arange(nv), v])
        fmt = ["%d", "%.17g", "%.17g", "%.17g"] + ["%.17g"] * len(cols)
        if status is not None:
            header += ["status", "reason"]
            codes, inv = np.unique(status, return_inverse=True)
            reason = np.array([VertexStatus.describe(c) for c in codes], dtype=object)[inv.reshape(-1)]
            table = np.column_stack([table.astype(object), status.astype(np.int64), reason])
            table[:, 0] = table[:, 0].astype(np.int64)
            fmt += ["%d", "%s"]
        with open(name, "w", newline="") as fh:
            np.savetxt(fh, table, fmt=fmt, delimiter=",", header=",".join(header), comments="")
    else:
        raise ValueError(unsupported_output_message(name))
