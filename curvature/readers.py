"""Reading triangle meshes (trimesh and meshio, imported lazily): :func:`read_mesh`.

Readers, by extension:

* ``.obj``: our own geometry-only reader (``v`` and ``f`` lines; ``vt``/``vn``,
  vertex colours ``v x y z r g b``, groups and materials are ignored; negative
  indices are relative).  trimesh and meshio are not used for OBJ: trimesh
  splits the vertices at every ``o``/``usemtl`` and drops unreferenced ones
  (renumbering the mesh and cutting it open along the seams), and meshio gets
  relative indices wrong and refuses files whose ``vt``/``vn`` counts differ
  from the ``v`` count.
* ``.off``: our own reader too (trimesh reads a truncated OFF as a smaller
  mesh and fails on files mixing triangles with larger polygons; meshio
  refuses quads).
* ``.ply``, ``.stl``, ``.glb``, ``.gltf``: trimesh with ``process=False`` (no
  merging, no reordering of vertices).  PLY headers are checked first (a PLY
  cut inside its header hangs meshio), and element counts are compared with
  what was read.
* everything else (``.vtk``, ``.vtu``, ``.msh``, ...): meshio.

The file's vertex numbering is kept, and G5 depends on it: each one-ring starts
at its smallest-index neighbour.  The OBJ and OFF readers are in
:mod:`curvature._text_readers`; every third-party read runs under the time
budget of :mod:`curvature._budget`.
"""


from __future__ import annotations

import contextlib
import io as _io
import os
import re
import warnings

import numpy as np

from ._budget import bounded
from ._cells import PrecomputedTriangles, tokens_per_line, triangulate_cells
from ._text_readers import read_obj, read_off
from .repair import merge_duplicate_vertices

__all__ = ["read_mesh", "TRIMESH_FORMATS"]

#: Extensions read with trimesh (``process=False``); ``.obj`` and ``.off`` have our own readers, the rest goes to
#: meshio.
TRIMESH_FORMATS = (".ply", ".stl", ".glb", ".gltf")


#: A PLY header longer than this is refused (real headers are a few hundred bytes).
_PLY_HEADER_MAX = 1 << 16


def _check_ply_header(name: str) -> dict:
    """Refuse a PLY file whose header is not complete, before any reader parses it; return its element counts.

    A header cut short (``printf 'ply\\nformat ascii 1.0\\n'``) makes some
    readers loop forever waiting for ``end_header``.
    """
    with open(name, "rb") as fh:
        head = fh.read(_PLY_HEADER_MAX)
    if not head.startswith(b"ply"):
        raise ValueError(f"{name}: not a PLY file (it does not start with 'ply')")
    m = re.search(rb"^end_header[ \t]*\r?$", head, flags=re.MULTILINE)
    if m is None:
        where = "before the end of the file" if len(head) < _PLY_HEADER_MAX else f"in its first {_PLY_HEADER_MAX} bytes"
        raise ValueError(f"{name}: incomplete PLY header (no 'end_header' line {where})")
    header = head[: m.start()].decode("ascii", errors="replace")
    fmt = re.search(r"^format\s+(\S+)", header, flags=re.MULTILINE)
    if fmt is None or fmt.group(1) not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ValueError(f"{name}: bad PLY header (no 'format ascii|binary_little_endian|binary_big_endian' line)")
    counts = {}
    for el, count in re.findall(r"^element\s+(\S+)\s+(\S+)", header, flags=re.MULTILINE):
        if not count.isdigit() or int(count) > os.path.getsize(name):  # every element takes at least a byte
            raise ValueError(f"{name}: bad PLY header: element {el!r} has count {count!r} "
                             f"(the file has {os.path.getsize(name)} bytes)")
        counts[el] = int(count)
    return counts


def _check_ascii_ply_lists(name: str) -> None:
    """Refuse an ASCII PLY whose face records do not hold the number of indices their list count says.

    trimesh ignores the count when every record has the same length (``4 0 1 2`` was read as the
    triangle 0 1 2, ``2 0 1 2`` as well).  Checked for the common layout only: elements ``vertex``
    then ``face``, the face element a single list property, one element per line.
    """
    with open(name, "rb") as fh:
        data = fh.read()
    m = re.search(rb"^end_header[ \t]*\r?\n", data, flags=re.MULTILINE)
    if m is None:
        return
    header = data[: m.start()].decode("ascii", errors="replace")
    if not re.search(r"^format\s+ascii\b", header, flags=re.MULTILINE):
        return
    elements = []  # [name, count, properties]
    for line in header.splitlines():
        t = line.split()
        if t[:1] == ["element"] and len(t) >= 3 and t[2].isdigit():
            elements.append([t[1], int(t[2]), []])
        elif t[:1] == ["property"] and elements:
            elements[-1][2].append(t)
    if [e[0] for e in elements] != ["vertex", "face"] or len(elements[1][2]) != 1 or elements[1][2][0][1:2] != ["list"]:
        return
    n_v, n_f = elements[0][1], elements[1][1]
    lines = [line for line in data[m.end():].decode("utf-8", errors="replace").splitlines() if line.strip()]
    if len(lines) != n_v + n_f:  # not one element per line: leave it to trimesh and the count checks
        return
    records = lines[n_v:]
    # an index that is not an integer (`3 0 1.7 2`) was truncated by trimesh: refuse it, as the OBJ/OFF readers do
    body = "\n".join(records)
    odd = re.search(r"(?:(?<=\s)|^)(?![-+]?\d+(?:\s|$))\S+", body)
    if odd is not None:
        i = body.count("\n", 0, odd.start())
        raise ValueError(f"{name}: face {i} ({records[i].strip()[:80]!r}): {odd.group()!r} is not an integer "
                         "vertex index")
    have = tokens_per_line(records) - 1
    try:
        said = np.asarray([r.split(None, 1)[0] for r in records], dtype=np.float64)
    except ValueError:
        return  # not numbers: trimesh reports it
    bad = said != have
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: face {i} ({records[i].strip()[:80]!r}): its list count says {records[i].split()[0]} "
                         f"indices, the record holds {int(have[i])} ({int(bad.sum())} such faces)")


def _read_trimesh(name: str, ext: str):
    """Vertices and cell blocks of a PLY / STL / GLB / glTF file, read by trimesh (``process=False``)."""
    import trimesh

    counts = _check_ply_header(name) if ext == ".ply" else {}
    if ext == ".ply":
        _check_ascii_ply_lists(name)
    kwargs = {"process": False, "force": "mesh"}
    if ext == ".ply":
        kwargs.update(fix_texture=False)
    chatter = _io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
        warnings.simplefilter("ignore")
        mesh = trimesh.load(name, file_type=ext[1:], **kwargs)
    if not hasattr(mesh, "faces"):  # an empty scene
        return np.zeros((0, 3)), []
    points = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    if faces.shape[0] == 0:  # a point cloud, or faces trimesh could not use: "no triangles"
        return points, []
    polygons = {}
    if ext == ".ply":
        raw = (mesh.metadata or {}).get("_ply_raw", {}).get("face", {}).get("data", {})
        idx = raw.get("vertex_indices", raw.get("vertex_index")) if hasattr(raw, "get") else None
        # trimesh returns a truncated ASCII body as fewer elements, silently: compare with the header
        if "vertex" in counts and points.shape[0] != counts["vertex"]:
            raise ValueError(f"{name}: the header announces {counts['vertex']} vertices, the file holds "
                             f"{points.shape[0]} (truncated?)")
        if idx is not None and "face" in counts and len(idx) != counts["face"]:
            raise ValueError(f"{name}: the header announces {counts['face']} faces, the file holds "
                             f"{len(idx)} (truncated?)")
        if isinstance(raw, np.ndarray) and raw.dtype.names:  # binary: a structured array (count, list) per face
            key = next((k for k in ("vertex_indices", "vertex_index") if k in raw.dtype.names), None)
            lists = raw[key] if key else None
            _check_integer_indices(name, lists[lists.dtype.names[-1]] if lists is not None and lists.dtype.names
                                   else lists)
        _check_integer_indices(name, idx)
        if idx is not None and np.asarray(idx).dtype == object:
            sizes = np.fromiter((len(c) for c in idx), dtype=np.int64, count=len(idx))
            if (sizes < 3).any():
                i = int(np.flatnonzero(sizes < 3)[0])
                raise ValueError(f"{name}: face {i} has {int(sizes[i])} vertices (a face needs at least 3; "
                                 "truncated?)")
            polygons = dict(zip(*np.unique(sizes[sizes > 4], return_counts=True)))
    return points, [PrecomputedTriangles(faces, {int(k): int(n) for k, n in polygons.items()})]


def _check_integer_indices(name: str, idx) -> None:
    """Refuse PLY face indices stored as floats that are not integers (binary ``float`` lists), naming the face;
    trimesh truncated them."""
    if idx is None:
        return
    arr = np.asarray(idx)
    if arr.dtype == object:  # faces of several sizes: one flat array, and the face of each index
        if not len(arr):
            return
        sizes = np.fromiter((len(c) for c in arr), dtype=np.int64, count=len(arr))
        flat, face = np.concatenate([np.asarray(c).ravel() for c in arr]), np.repeat(np.arange(len(arr)), sizes)
    else:
        flat, face = arr.reshape(-1), np.repeat(np.arange(len(arr)), arr[0].size if arr.ndim > 1 and len(arr) else 1)
    if flat.dtype.kind != "f":
        return
    bad = ~np.isfinite(flat) | (flat != np.round(flat))
    if bad.any():
        j = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: face {int(face[j])} has vertex index {float(flat[j])!r}, not an integer "
                         f"({int(bad.sum())} such indices)")


def _read_meshio(name: str):
    import meshio

    chatter = _io.StringIO()  # meshio prints its complaints; keep them for the message
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            warnings.simplefilter("ignore")
            mesh = meshio.read(name)
    except SystemExit:  # meshio sys.exit()s on some files
        raise ValueError(" ".join(chatter.getvalue().split()) or "meshio gave up") from None
    return mesh.points, mesh.cells


def _missing_reason(name: str) -> str:
    """Why `name` does not exist as a file: a symlink loop, a broken link, a missing folder, or no such file."""
    import errno

    try:
        os.stat(name)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "a loop of symbolic links (it never reaches a file)"
        if os.path.islink(name):
            return f"a broken symbolic link (to {os.readlink(name)}, which does not exist)"
        if exc.errno == errno.ENOTDIR:
            return "no such file (a part of the path is not a folder)"
        if exc.errno in (errno.EACCES, errno.EPERM):
            return "cannot be reached (permission denied on a folder of the path)"
    return "no such file"


#: File signatures that mean "not a mesh in the named format": compressed or archived content.
_MAGIC = ((b"\x1f\x8b", "gzip-compressed"), (b"BZh", "bzip2-compressed"), (b"\xfd7zXZ\x00", "xz-compressed"),
          (b"\x28\xb5\x2f\xfd", "zstd-compressed"), (b"PK\x03\x04", "a zip archive"),
          (b"7z\xbc\xaf", "a 7-zip archive"))


#: Formats that are zip archives themselves.
_ZIP_FORMATS = (".3mf", ".zae", ".zip")


#: Text formats (a UTF-16 file or one with NUL bytes is not theirs).
_TEXT_FORMATS = (".obj", ".off")


def _check_content(name: str, ext: str) -> None:
    """Refuse, naming what is wrong, a file whose first bytes say it is not a mesh of its extension's format.

    An empty file; a compressed or archived one (gzip, bzip2, xz, zstd, zip, 7z); UTF-16 or NUL bytes in a text
    format (OBJ, OFF); a binary STL shorter than its triangle count says.  Without this, readers said
    "holds no triangles" or "index 0 is out of bounds".
    """
    size = os.path.getsize(name)
    if size == 0:
        raise ValueError(f"{name}: the file is empty (0 bytes)")
    with open(name, "rb") as fh:
        head = fh.read(4096)
    for magic, what in _MAGIC:
        if head.startswith(magic) and not (ext in _ZIP_FORMATS and magic.startswith(b"PK")):
            raise ValueError(f"{name}: the file is {what}, not {ext[1:].upper() or 'mesh'} data; unpack it first")
    if ext in _TEXT_FORMATS:
        if head.startswith((b"\xff\xfe", b"\xfe\xff")) or (b"\x00" in head and head[1::2].count(0) > len(head) // 4):
            raise ValueError(f"{name}: the file is UTF-16 text; save it as UTF-8 or ASCII")
        if b"\x00" in head:
            raise ValueError(f"{name}: not a {ext[1:].upper()} text file (it holds NUL bytes)")
    if ext == ".stl" and size >= 84 and not head.lstrip().lower().startswith(b"solid"):
        n = int(np.frombuffer(head[80:84], dtype="<u4")[0])
        if size < 84 + 50 * n:  # (bytes after the last triangle, which some exporters add, are left alone)
            raise ValueError(f"{name}: binary STL truncated: its header announces {n} triangles "
                             f"({84 + 50 * n} bytes), the file has {size} bytes")
    elif ext == ".stl" and size < 84 and not head.lstrip().lower().startswith(b"solid"):
        raise ValueError(f"{name}: truncated STL ({size} bytes: not even the 84-byte binary header)")
    if ext == ".gltf":
        _check_gltf_uris(name)


def _check_gltf_uris(name: str) -> None:
    """Refuse a glTF whose buffers or images name a file that is missing or not a regular file.

    A reader blocked on a FIFO (or ``/dev/zero``) in C cannot be stopped by the watchdog of :func:`bounded`, so
    every file the glTF refers to is checked before it is read, as :func:`read_mesh` checks the mesh file itself.
    """
    import json
    from urllib.parse import unquote

    if os.path.getsize(name) > 64 * 2**20:
        return  # not a plain JSON glTF of any sensible size: left to the reader and its watchdog
    try:
        with open(name, "rb") as fh:
            doc = json.loads(fh.read().decode("utf-8"))
    except (ValueError, UnicodeDecodeError):
        return  # not JSON: the reader says so
    if not isinstance(doc, dict):
        return
    folder = os.path.dirname(os.path.abspath(name))
    for kind in ("buffers", "images"):
        items = doc.get(kind)
        for i, item in enumerate(items if isinstance(items, list) else []):
            uri = item.get("uri") if isinstance(item, dict) else None
            if not isinstance(uri, str) or uri.startswith("data:"):
                continue
            target = os.path.join(folder, unquote(uri))
            if not os.path.exists(target):
                why = f"cannot be opened: {_missing_reason(target)}"
            elif os.path.isdir(target):
                why = "is a directory"
            elif not os.path.isfile(target):
                why = "is not a regular file (a FIFO or device would block the reader)"
            else:
                continue
            raise ValueError(f"{name}: {kind[:-1]} {i} refers to {uri!r}, which {why}")


def read_mesh(path, *, merge_duplicates: bool | float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh from a file (OBJ, PLY, OFF, STL, GLB, VTK, VTU, ...).

    OBJ and OFF are read by our own geometry-only readers, PLY/STL/GLB/glTF
    by trimesh (``process=False``), every other format by meshio (see the
    module docstring for why).  trimesh and meshio run under a time budget
    (:data:`READ_SECONDS`), so that no file can hang the reader.

    Parameters
    ----------
    path : str or os.PathLike
    merge_duplicates : bool or float, optional
        Merge coincident vertices (see :func:`merge_duplicate_vertices`):
        ``True`` merges identical coordinates, a float ``tol >= 0`` merges
        vertices within distance ``tol`` (``0.0`` is the same as ``True``),
        ``False`` never merges.  Default (None): exact merging only for STL,
        which stores every facet with its own copy of its corners, so that
        without merging no vertex would have a one-ring.

    Returns
    -------
    vertices : (V, 3) float64 ndarray
        In file order (merged: in order of first appearance), unreferenced
        vertices included.  G5 depends on this numbering: each one-ring starts
        at its smallest-index neighbour.
    faces : (F, 3) int64 ndarray
        The triangles of the file, with every quad or polygon of ``k`` vertices
        fan-triangulated into the ``k - 2`` triangles ``(c_0, c_i, c_{i+1})``
        (a quad is split along its diagonal ``(0, 2)``; a fan is a valid
        triangulation of convex and star-shaped-from-``c_0`` polygons).
        Polygons other than quads raise a ``UserWarning`` with their count;
        cells that are not surface polygons (``line``, ``vertex``, volume
        cells, ...) are skipped with a ``UserWarning`` naming their type and
        count.

    Raises
    ------
    ValueError
        One line naming the file (and the line or face where known): it does
        not exist, is a directory, cannot be parsed (unknown format, corrupt
        or truncated content, a PLY header without ``end_header``, an index
        that is 0, too large or before the first vertex), its points are not
        3-D, it holds no triangles, or a face refers to a vertex that does
        not exist.
    """
    name = os.fspath(path)
    if not os.path.exists(name):
        raise ValueError(f"{name}: {_missing_reason(name)}")
    if os.path.isdir(name):
        raise ValueError(f"{name}: is a directory, not a mesh file")
    if not os.path.isfile(name):  # a FIFO or device could block a reader forever
        raise ValueError(f"{name}: not a regular file")
    ext = os.path.splitext(name)[1].lower()
    _check_content(name, ext)
    try:
        if ext == ".obj":
            points, cells = read_obj(name)  # a bounded loop over the lines
        elif ext == ".off":
            points, cells = read_off(name)
        elif ext in TRIMESH_FORMATS:
            points, cells = bounded(lambda: _read_trimesh(name, ext), name)
        else:
            points, cells = bounded(lambda: _read_meshio(name), name)
    except MemoryError:
        raise ValueError(f"{name}: cannot read mesh (out of memory)") from None
    except (Exception, SystemExit) as exc:  # the readers raise many types
        text = str(exc).strip()
        if text.startswith(f"{name}:"):
            raise ValueError(text) from None
        text = (text.splitlines() or [""])[0][:300] or type(exc).__name__
        raise ValueError(f"{name}: cannot read mesh ({text})") from None
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected 3-D points, got an array of shape {points.shape}")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(points.shape[0])])
    blocks, polygons, skipped = triangulate_cells(cells)
    for c in cells:
        for k, n in getattr(c, "polygons", {}).items():
            polygons[k] = polygons.get(k, 0) + n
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
    faces = faces.astype(np.int64, copy=False)
    if merge_duplicates is None:
        merge_duplicates = ext == ".stl"
    if merge_duplicates is not False:
        tol = 0.0 if merge_duplicates is True else merge_duplicates
        try:
            points, faces = merge_duplicate_vertices(points, faces, tol=tol)
        except ValueError as exc:
            raise ValueError(f"{name}: merging duplicate vertices: {exc}") from None
    return points, faces
