"""Writing per-vertex values (PLY vertex properties, CSV, VTK XML), atomically, and the rules for output paths.

:func:`output_path_problem` checks an output path without creating anything (the command checks ``--out`` and
``--plot`` before any work with it and :func:`folder_problem`).  Every file is written through
:func:`curvature.atomic.atomic_write`.
"""

from __future__ import annotations

import csv
import os
import re

import numpy as np

from ._budget import remember_ctrl_c
from .atomic import atomic_write

__all__ = ["write_vertex_values", "output_path_problem", "unsupported_output_message", "folder_problem",
           "OUTPUT_FORMATS", "RESERVED_KEYS"]

#: File extensions :func:`write_vertex_values` writes.
OUTPUT_FORMATS = (".ply", ".csv", ".vtp", ".vtu")


#: Column / property names :func:`write_vertex_values` writes itself; a value key may not use them.
RESERVED_KEYS = ("vertex", "x", "y", "z", "status", "reason")


#: Rows of a CSV written per block (Ctrl-C is looked at between blocks).
_CSV_ROWS = 1 << 14


def unsupported_output_message(path) -> str | None:
    """``None`` if :func:`write_vertex_values` can write `path` (by its extension), else the error text."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower()
    if ext in OUTPUT_FORMATS:
        return None
    return f"{name}: unsupported output format {ext or '(none)'!r}; use {' or '.join(OUTPUT_FORMATS)}"


def output_path_problem(path) -> str | None:
    """``None`` if `path` can be written by :func:`write_vertex_values`, else one line saying why.

    Checks, without creating anything: the extension, that the name is not
    empty and not a folder, that its folder exists, is a folder and is
    writable, and that an existing file there may be replaced.
    """
    name = os.fspath(path)
    if not name:
        return "empty file name"
    if name.endswith(("/", os.sep)) or os.path.isdir(name):
        return f"{name}: is a folder; give a file name"
    msg = unsupported_output_message(name)
    if msg:
        return msg
    return folder_problem(name)


def folder_problem(name: str) -> str | None:
    """``None`` if the folder of `name` exists and a file there can be (re)placed, else why not."""
    parent = os.path.dirname(os.path.abspath(name))
    if not os.path.exists(parent):
        return f"{name}: the folder {parent} does not exist"
    if not os.path.isdir(parent):
        return f"{name}: {parent} is not a folder"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"{name}: the folder {parent} is not writable"
    if os.path.isdir(name):
        return f"{name}: is a folder; give a file name"
    if os.path.lexists(name) and not os.path.isfile(name):
        return f"{name}: exists and is not a regular file"
    if os.path.exists(name) and not os.access(name, os.W_OK):
        return f"{name}: exists and is not writable"
    return None


def _check_keys(name: str, keys, ply: bool) -> None:
    seen = {}
    for key in keys:
        text = key if isinstance(key, str) else None
        if text is None:
            raise ValueError(f"{name}: values key {key!r:.60} is not a string")
        if not text:
            raise ValueError(f"{name}: values key '' is empty")
        if text in RESERVED_KEYS:
            raise ValueError(
                f"{name}: values key {text!r} clashes with a column the file already has "
                f"({', '.join(RESERVED_KEYS)}); rename it"
            )
        if ply and not re.fullmatch(r"[!-~]+", text):
            raise ValueError(
                f"{name}: values key {text!r} cannot be a PLY property name (spaces, control or non-ASCII "
                "characters); rename it, or write .csv"
            )
        seen[text] = True


def _writer_array(name: str, what: str, x) -> np.ndarray:
    """`x` as a float64 array, or a ``ValueError`` naming the file and argument (no silent loss of an
    imaginary part, no numpy message without the file)."""
    raw = np.asarray(x)
    if raw.dtype.kind not in "iufb":
        raise ValueError(f"{name}: {what}: expected real numbers, got dtype {raw.dtype}")
    return raw.astype(np.float64, copy=False)


def _writer_faces(name: str, faces, nv: int) -> np.ndarray:
    """`faces` checked for a PLY: ``(F, 3)`` integer-valued indices in ``[0, nv)``; a ``ValueError`` naming
    the file and the first bad face otherwise (such a file could not be read back).

    Returns
    -------
    (F, 3) int64 ndarray
    """
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.dtype == bool or f.dtype.kind not in "iuf":
        raise ValueError(f"{name}: faces: expected an (F, 3) integer array, got shape {f.shape} and dtype {f.dtype}")
    bad = np.zeros(f.shape[0], dtype=bool)
    if f.dtype.kind == "f":
        bad |= ~(np.isfinite(f) & (f == np.round(f))).all(axis=1)
    with np.errstate(invalid="ignore"):
        bad |= ((f < 0) | (f >= nv)).any(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: faces: face {i} = {f[i].tolist()} is not three vertex indices in 0..{nv - 1} "
                         f"({int(bad.sum())} such faces)")
    return f.astype(np.int64)


def write_vertex_values(path, vertices, faces, values: dict, status=None) -> None:
    """Write per-vertex values as PLY vertex properties or as CSV, atomically.

    Parameters
    ----------
    path : str, os.PathLike or text file object
        Ending in ``.ply`` (binary PLY: the mesh, with one double vertex
        property per entry of `values` and a ``uint32`` property ``status``;
        meshio reads every field as ``point_data``, trimesh as
        ``mesh.metadata["_ply_raw"]["vertex"]["data"][name]`` (its PLY loader
        fills no ``vertex_attributes``), PyVista with
        ``pyvista.read(path, file_format="ply")``: VTK's own PLY reader keeps
        only coordinates, normals, colours and texture coordinates),
        ``.vtp`` / ``.vtu`` (VTK XML PolyData / UnstructuredGrid, for
        ParaView: one float64 point array per entry of `values` and a
        ``uint32`` point array ``status``; ``.vtp`` needs PyVista, the
        ``vtk`` extra), or ``.csv`` (one row per vertex: ``vertex, x, y, z``, one column per
        entry of `values`, ``status`` code and ``reason`` text; written with
        the ``csv`` module, so a key or reason with a comma or quote is
        quoted).  A file object (e.g. ``sys.stdout``) gets the CSV.  A path is
        written to a temp file in the same folder, then moved onto `path`
        (``os.replace``); on any failure the temp file is removed and `path`
        is untouched.
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    values : dict of str to (V,) float ndarray
        E.g. the dict returned by :func:`curvature.vertex_curvature`.  NaN is
        written as ``nan``.  Keys must not be ``vertex``, ``x``, ``y``, ``z``,
        ``status`` or ``reason`` (:data:`RESERVED_KEYS`; a ``ValueError``, not
        a silently overwritten column); for PLY they must also be printable
        ASCII without spaces (a PLY property name is one word).
    status : (V,) int ndarray, optional
        :class:`curvature.mesh.VertexStatus` codes, non-negative integers
        below ``2**32``.

    Raises
    ------
    ValueError
        For another extension, a reserved or unwritable key, arrays of the
        wrong shape, length or dtype (complex or non-numeric values), faces
        (for PLY) that are not ``(F, 3)`` integer indices of existing
        vertices, or status codes that are not integers in ``[0, 2**32)``.
    OSError
        If the file cannot be written (`path` is then untouched).
    """
    from .mesh import VertexStatus

    stream = hasattr(path, "write")
    name = "<stream>" if stream else os.fspath(path)
    ext = ".csv" if stream else os.path.splitext(name)[1].lower()
    if ext not in OUTPUT_FORMATS:
        raise ValueError(unsupported_output_message(name))
    v = _writer_array(name, "vertices", vertices)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"{name}: vertices: expected shape (V, 3), got shape {v.shape}")
    nv = v.shape[0]
    if ext != ".csv":
        faces = _writer_faces(name, faces, nv)
    _check_keys(name, values.keys(), ply=ext == ".ply")
    cols = {}
    for key, val in values.items():
        arr = _writer_array(name, f"values[{key!r}]", val)
        if arr.shape != (nv,):
            raise ValueError(f"{name}: values[{key!r}] has shape {arr.shape}, expected ({nv},)")
        cols[key] = arr
    if status is not None:
        raw = np.asarray(status)
        if raw.shape != (nv,):
            raise ValueError(f"{name}: status has shape {raw.shape}, expected ({nv},)")
        if raw.dtype.kind not in "iub" and not (
            raw.dtype.kind == "f" and np.isfinite(raw).all() and (raw == np.round(raw)).all()
        ):
            raise ValueError(f"{name}: status must hold integer codes, got dtype {raw.dtype}")
        if nv and (raw.min() < 0 or raw.max() >= 2**32):
            raise ValueError(f"{name}: status codes must lie in [0, 2**32), got {raw.min()} .. {raw.max()}")
        status = raw.astype(np.uint32)
    if ext in (".vtp", ".vtu"):
        from ._vtk_out import write_vtk

        write_vtk(name, ext, v, faces, cols, status)
        return
    if ext == ".ply":
        import meshio

        point_data = dict(cols)
        if status is not None:
            point_data["status"] = status
        cells = np.asarray(faces, dtype=np.int32 if nv < 2**31 else np.int64)
        mesh = meshio.Mesh(v, [("triangle", cells)], point_data=point_data)
        with atomic_write(name, "wb") as (fh, tmp):
            fh.close()
            meshio.write(tmp, mesh, file_format="ply", binary=True)
        return
    header = ["vertex", "x", "y", "z", *cols]
    text_cols = [np.arange(nv).astype(str), *(v[:, j].astype(str) for j in range(3)),
                 *(c.astype(str) for c in cols.values())]  # numpy's str(): shortest repr that round-trips
    if status is not None:
        header += ["status", "reason"]
        codes, inv = np.unique(status, return_inverse=True)
        reason = np.array([VertexStatus.describe(int(c)) for c in codes], dtype=object)[inv.reshape(-1)]
        text_cols += [status.astype(str), reason]

    def dump(fh, ctrl_c):
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for start in range(0, nv, _CSV_ROWS):  # in blocks, so that Ctrl-C (csv swallows it) stops the writing
            w.writerows(zip(*(c[start:start + _CSV_ROWS] for c in text_cols)))
            if ctrl_c:
                raise KeyboardInterrupt

    with remember_ctrl_c() as ctrl_c:
        if stream:
            dump(path, ctrl_c)
            return
        with atomic_write(name, "w") as (fh, _):
            dump(fh, ctrl_c)
