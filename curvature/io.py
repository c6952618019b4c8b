"""Reading triangle meshes and writing per-vertex values (trimesh and meshio, imported lazily).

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

Values are written as PLY vertex properties or as CSV, atomically.  The file's
vertex numbering is kept, and G5 depends on it: each one-ring starts at its
smallest-index neighbour.
"""

from __future__ import annotations

import contextlib
import csv
import io as _io
import os
import re
import signal
import stat
import tempfile
import threading
import time
import warnings

import numpy as np

__all__ = ["read_mesh", "merge_duplicate_vertices", "write_vertex_values", "output_path_problem", "OUTPUT_FORMATS"]

#: File extensions :func:`write_vertex_values` writes.
OUTPUT_FORMATS = (".ply", ".csv")
#: Extensions read with trimesh (``process=False``); ``.obj`` and ``.off`` have our own readers, the rest goes to meshio.
TRIMESH_FORMATS = (".ply", ".stl", ".glb", ".gltf")
#: Column / property names :func:`write_vertex_values` writes itself; a value key may not use them.
RESERVED_KEYS = ("vertex", "x", "y", "z", "status", "reason")
#: A PLY header longer than this is refused (real headers are a few hundred bytes).
_PLY_HEADER_MAX = 1 << 16
#: Largest vertex index accepted from a file (int64 arithmetic stays exact below it).
_MAX_INDEX = 1 << 62
#: Rows of a CSV written per block (Ctrl-C is looked at between blocks).
_CSV_ROWS = 1 << 14
#: Time budget of one trimesh / meshio read: ``READ_SECONDS[0] + READ_SECONDS[1] * megabytes``.
READ_SECONDS = (10.0, 5.0)


class _ReadTimeout(BaseException):
    """Delivered into a reader that exceeded its time budget (see :func:`_bounded`)."""


@contextlib.contextmanager
def _remember_ctrl_c():
    """Yield a list that gets an entry when Ctrl-C (SIGINT) arrives in the block (main thread only).

    The signal still raises ``KeyboardInterrupt`` as usual; the list lets the caller raise it
    again if a library swallowed it (trimesh's loaders have ``except BaseException``, so a
    Ctrl-C during a PLY read was lost and the command ran to the end with exit status 0).
    """
    hits: list = []
    prev = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    if not callable(prev):  # not the main thread, or Ctrl-C ignored / left to the OS
        yield hits
        return

    def on_sigint(signum, frame):
        hits.append(signum)
        prev(signum, frame)

    signal.signal(signal.SIGINT, on_sigint)
    try:
        yield hits
    finally:
        signal.signal(signal.SIGINT, prev)


def _bounded(fn, name: str):
    """``fn()``, stopped with a ``ValueError`` if it runs past the file's time budget.

    Readers of third-party libraries can loop forever on a truncated file
    (meshio's ANSYS reader on a cut ``.msh``, its PLY reader on a cut
    header).  A watchdog thread raises :class:`_ReadTimeout` in the reading
    thread once the budget (:data:`READ_SECONDS`) is spent, again every 50 ms
    until the reader gives up (some readers swallow exceptions).  Python-level
    loops are interrupted; a read blocked inside C is not, which is why
    :func:`read_mesh` refuses everything but regular files.
    """
    import ctypes

    seconds = READ_SECONDS[0] + READ_SECONDS[1] * os.path.getsize(name) / 1e6
    tid, done = threading.get_ident(), threading.Event()
    raise_in = ctypes.pythonapi.PyThreadState_SetAsyncExc

    def watch():
        if done.wait(seconds):
            return
        while not done.is_set():
            raise_in(ctypes.c_ulong(tid), ctypes.py_object(_ReadTimeout))
            done.wait(0.05)

    watcher = threading.Thread(target=watch, name="curvature-read-watchdog", daemon=True)
    t0 = time.monotonic()
    try:
        watcher.start()
        try:
            with _remember_ctrl_c() as interrupted:
                result = fn()
            if interrupted:  # trimesh catches BaseException in its loaders: a Ctrl-C must not vanish there
                raise KeyboardInterrupt
            return result
        finally:
            done.set()
            watcher.join()
            raise_in(ctypes.c_ulong(tid), None)  # drop an exception sent but not yet delivered
    except _ReadTimeout:
        raise ValueError(
            f"{name}: cannot read mesh (the reader was stopped after {time.monotonic() - t0:.0f} s: "
            "a truncated or corrupt file)"
        ) from None


def merge_duplicate_vertices(vertices: np.ndarray, faces: np.ndarray, tol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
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


def _triangulate_cells(cells) -> tuple[list, dict, dict]:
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


class _Cells:
    """A cell block in meshio's shape (``type``, ``data``)."""

    def __init__(self, type_: str, data):
        self.type, self.data = type_, np.asarray(data, dtype=np.int64)


def _line(name: str, lineno: int, text: str) -> str:
    return f"{name}: line {lineno}: {text.strip()[:80]!r}"


def _fan_triangles(flat: np.ndarray, sizes: np.ndarray) -> np.ndarray:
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


def _read_obj(name: str):
    """Vertices and triangles of an OBJ file: ``v`` and ``f`` lines only.

    ``v x y z [w]`` and ``v x y z r g b`` (vertex colours) give a vertex;
    ``f`` entries may be ``i``, ``i/t``, ``i//n`` or ``i/t/n``, 1-based or
    negative (relative: ``-1`` is the last vertex defined above the face);
    ``l`` and ``p`` elements are counted as skipped cells; every other line
    (``vt``, ``vn``, ``o``, ``g``, ``usemtl``, ...) is ignored.  Vertices are
    kept in file order, unreferenced ones included; faces are fan-triangulated
    in file order.

    Raises
    ------
    ValueError
        Naming the file and line: a vertex without 3 numeric coordinates, a
        face entry that is not an integer, a face with fewer than 3 vertices,
        index 0, or an index that points before the first vertex or is beyond
        any vertex count.
    """
    with open(name, "rb") as fh:
        text = fh.read().decode("utf-8-sig", errors="replace")  # a byte-order mark is not part of line 1
    return _obj_lines(name, text)


def _obj_lines(name: str, text: str):
    """:func:`_read_obj` on the decoded `text`, line by line (a bounded loop; 2M lines take about 3 s)."""
    points, flat, sizes, n_lines, n_points = [], [], [], 0, 0
    for lineno, line in enumerate(text.splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            if len(parts) < 4:
                raise ValueError(f"{_line(name, lineno, line)}: a vertex needs 3 coordinates")
            try:
                points.append((float(parts[1]), float(parts[2]), float(parts[3])))
            except ValueError:
                raise ValueError(f"{_line(name, lineno, line)}: bad vertex coordinate") from None
        elif key == "f":
            try:
                ids = [int(t.split("/", 1)[0]) for t in parts[1:]]
            except ValueError:
                raise ValueError(f"{_line(name, lineno, line)}: a face entry is not an integer index") from None
            if len(ids) < 3:
                raise ValueError(f"{_line(name, lineno, line)}: a face needs at least 3 vertices")
            n = len(points)
            if min(ids) < -n or max(ids) > _MAX_INDEX or 0 in ids:
                i = 0 if 0 in ids else min(ids) if min(ids) < -n else max(ids)
                why = ("vertex index 0 (OBJ indices start at 1)" if i == 0
                       else f"relative index {i} points before the first vertex ({n} vertices defined above it)"
                       if i < 0 else f"vertex index {i} is out of range")
                raise ValueError(f"{_line(name, lineno, line)}: {why}")
            flat.extend(i - 1 if i > 0 else n + i for i in ids)
            sizes.append(len(ids))
        elif key == "l":
            n_lines += 1
        elif key == "p":
            n_points += 1
    sizes = np.asarray(sizes, dtype=np.int64)
    tri = _fan_triangles(np.asarray(flat, dtype=np.int64), sizes) if sizes.size else np.zeros((0, 3), np.int64)
    ks, counts = np.unique(sizes[sizes > 4], return_counts=True)
    cells = [_PrecomputedTriangles(tri, {int(k): int(c) for k, c in zip(ks, counts)})]
    if n_lines:
        cells.append(_Cells("line", np.zeros((n_lines, 2))))
    if n_points:
        cells.append(_Cells("vertex", np.zeros((n_points, 1))))
    return np.asarray(points, dtype=np.float64).reshape(-1, 3), cells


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


def _tokens_per_line(lines: list) -> np.ndarray:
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
    have = _tokens_per_line(records) - 1
    try:
        said = np.asarray([r.split(None, 1)[0] for r in records], dtype=np.float64)
    except ValueError:
        return  # not numbers: trimesh reports it
    bad = said != have
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: face {i} ({records[i].strip()[:80]!r}): its list count says {records[i].split()[0]} "
                         f"indices, the record holds {int(have[i])} ({int(bad.sum())} such faces)")


def _off_uniform(vertex_lines: list, face_lines: list):
    """``(points (V, 3), faces (F, k))`` if every vertex line is ``x y z`` and every face line ``k i_1 .. i_k``
    with one ``k >= 3``; else None (then the line-by-line path parses, and names any problem)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # np.fromstring stops at a bad token, with a warning or an error
            pts = np.fromstring(" ".join(vertex_lines), dtype=np.float64, sep=" ")
            idx = np.fromstring(" ".join(face_lines), dtype=np.int64, sep=" ") if face_lines else np.zeros(0, np.int64)
    except (ValueError, OverflowError):
        return None
    n_v, n_f = len(vertex_lines), len(face_lines)
    if pts.size != 3 * n_v or (n_f and idx.size % n_f):
        return None
    if (_tokens_per_line(vertex_lines) != 3).any() or (n_f and (_tokens_per_line(face_lines) != idx.size // n_f).any()):
        return None  # "0 0 0 1" next to "1 0" has the right total: count per line, or the numbers shift
    if idx.size and (idx.max() == np.iinfo(np.int64).max or idx.min() == np.iinfo(np.int64).min):
        return None  # np.fromstring clips numbers too large for int64: let the exact path report them
    if not n_f:
        return pts.reshape(-1, 3), np.zeros((0, 3), dtype=np.int64)
    rows = idx.reshape(n_f, -1)
    k = rows.shape[1] - 1
    if k < 3 or (rows[:, 0] != k).any():
        return None
    return pts.reshape(-1, 3), rows[:, 1:]


def _read_off(name: str):
    """Vertices and triangles of an OFF file (``OFF``/``COFF``/``NOFF`` header, ``#`` comments).

    Vertex lines: the first three numbers (colours or normals after them are
    ignored).  Face records ``k i_1 .. i_k [colour]``, fan-triangulated in file
    order.  Counts are checked: a file with fewer vertices or faces than its
    header announces, or a face record with fewer than ``k`` indices, is an
    error (trimesh reads such files as a smaller mesh, and fails on files
    mixing triangles with polygons of 5 or more vertices).
    """
    with open(name, "rb") as fh:
        text = fh.read().decode("utf-8-sig", errors="replace")  # a byte-order mark is not part of line 1
    raw = text.splitlines()
    if "#" in text:
        raw = [line.split("#", 1)[0] for line in raw]
    raw = [line for line in raw if line.strip()]
    first = raw[0].split() if raw else [""]
    if not re.fullmatch(r"[A-Z0-9]*OFF", first[0]):
        raise ValueError(f"{name}: not an OFF file (it does not start with 'OFF')")
    head = first[1:] or (raw[1].split() if len(raw) > 1 else [])
    data = raw[1:] if first[1:] else raw[2:]
    try:
        n_v, n_f = int(head[0]), int(head[1])
    except (IndexError, ValueError):
        raise ValueError(f"{name}: bad OFF header (expected the counts 'V F E', got {' '.join(head)[:80]!r})") from None
    if n_v < 0 or n_f < 0 or n_v + n_f > len(data):
        raise ValueError(f"{name}: the header announces {n_v} vertices and {n_f} faces, the file holds "
                         f"{len(data)} lines of data (truncated?)")
    fast = _off_uniform(data[:n_v], data[n_v : n_v + n_f])
    if fast is not None:  # plain coordinates and faces of one size: parsed in C
        points, faces = fast
        k = faces.shape[1]
        tri = _fan_triangles(faces.ravel(), np.full(n_f, k, dtype=np.int64)) if n_f else np.zeros((0, 3), np.int64)
        return points, [_PrecomputedTriangles(tri, {k: n_f} if k > 4 and n_f else {})]
    body = [line.split() for line in data[: n_v + n_f]]
    try:
        if any(len(t) < 3 for t in body[:n_v]):
            i = next(i for i, t in enumerate(body[:n_v]) if len(t) < 3)
            raise ValueError(f"{name}: vertex {i} ({' '.join(body[i])[:80]!r}) needs 3 coordinates")
        points = np.array([t[:3] for t in body[:n_v]], dtype=np.float64).reshape(-1, 3)
        records = body[n_v : n_v + n_f]
        sizes = np.array([int(t[0]) for t in records], dtype=np.int64)
    except ValueError as exc:
        if str(exc).startswith(name):
            raise
        raise ValueError(f"{name}: bad number in the OFF data ({exc})") from None
    have = np.fromiter((len(t) for t in records), dtype=np.int64, count=n_f)
    bad = (sizes < 3) | (have < sizes + 1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        why = "a face needs at least 3 vertices" if sizes[i] < 3 else "fewer indices than its size (truncated?)"
        raise ValueError(f"{name}: face record {i} ({' '.join(records[i])[:80]!r}): {why}")
    try:
        flat = np.array([x for t, k in zip(records, sizes.tolist()) for x in t[1 : k + 1]], dtype=np.int64)
    except (ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: bad vertex index in the OFF faces ({exc})") from None
    tri = _fan_triangles(flat, sizes) if n_f else np.zeros((0, 3), dtype=np.int64)
    ks, counts = np.unique(sizes[sizes > 4], return_counts=True)
    return points, [_PrecomputedTriangles(tri, {int(k): int(c) for k, c in zip(ks, counts)})]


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
    return points, [_PrecomputedTriangles(faces, {int(k): int(n) for k, n in polygons.items()})]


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


class _PrecomputedTriangles(_Cells):
    """Triangles a reader already fan-triangulated, with the polygon counts it saw."""

    def __init__(self, data, polygons: dict):
        super().__init__("triangle", data)
        self.polygons = polygons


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

    A reader blocked on a FIFO (or ``/dev/zero``) in C cannot be stopped by the watchdog of :func:`_bounded`, so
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
            points, cells = _read_obj(name)  # a bounded loop over the lines
        elif ext == ".off":
            points, cells = _read_off(name)
        elif ext in TRIMESH_FORMATS:
            points, cells = _bounded(lambda: _read_trimesh(name, ext), name)
        else:
            points, cells = _bounded(lambda: _read_meshio(name), name)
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
    blocks, polygons, skipped = _triangulate_cells(cells)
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
    return _folder_problem(name)


def _folder_problem(name: str) -> str | None:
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


def _pid_alive(pid: int) -> bool:
    """Whether process `pid` exists (a process of another user counts)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: alive, someone else's
        return True
    return True


def _temp_prefix(base: str, pid: int | None = None) -> str:
    """Name prefix of :func:`_atomic`'s temp files: ``.<base>.curvature-<pid>-`` (then random letters, ``.tmp``)."""
    return f".{base}.curvature-{os.getpid() if pid is None else pid}-"


def remove_dead_temp_files(name: str) -> list[str]:
    """Remove the temp files that killed writers of `name` left beside it; return their paths.

    Only regular files (not links) of this user named ``.<base>.curvature-<pid>-<random>.tmp`` whose
    process ``<pid>`` is dead are removed: what :func:`_atomic` writes, never anything else.
    """
    folder = os.path.dirname(os.path.abspath(name))
    pat = re.compile(rf"^\.{re.escape(os.path.basename(name))}\.curvature-(\d+)-[A-Za-z0-9_]+\.tmp$")
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = pat.match(e.name)
        if not m or int(m.group(1)) == os.getpid() or _pid_alive(int(m.group(1))):
            continue
        try:
            st = os.lstat(e.path)
            if stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid():
                os.unlink(e.path)
                removed.append(e.path)
        except OSError:
            continue
    return removed


@contextlib.contextmanager
def _atomic(name: str, mode: str):
    """Open a temp file beside `name`; on success move it onto `name` (``os.replace``), else delete it.

    The file gets the permissions a new file would get (``0o666 & ~umask``),
    not ``mkstemp``'s ``0o600``.  Its name carries our pid
    (:func:`_temp_prefix`), so a later write of `name` removes what a killed
    one left (:func:`remove_dead_temp_files`).  Ctrl-C stays effective while
    the block runs (some C writers swallow it): it raises ``KeyboardInterrupt``
    at the end of the block at the latest, and the temp file is deleted.
    """
    folder = os.path.dirname(os.path.abspath(name))
    remove_dead_temp_files(name)
    fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(os.path.basename(name)), suffix=".tmp", dir=folder)
    try:
        with _remember_ctrl_c() as ctrl_c:
            with os.fdopen(fd, mode, **({"newline": ""} if "b" not in mode else {})) as fh:
                yield fh, tmp
            if ctrl_c:
                raise KeyboardInterrupt
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, name)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not exc.filename:  # a full disk: say which file could not be written
            raise OSError(exc.errno, exc.strerror or str(exc), name) from None
        raise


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
        property per entry of `values` and a ``uint32`` property ``status``)
        or ``.csv`` (one row per vertex: ``vertex, x, y, z``, one column per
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
    if ext == ".ply":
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
    if ext == ".ply":
        import meshio

        point_data = dict(cols)
        if status is not None:
            point_data["status"] = status
        cells = np.asarray(faces, dtype=np.int32 if nv < 2**31 else np.int64)
        mesh = meshio.Mesh(v, [("triangle", cells)], point_data=point_data)
        with _atomic(name, "wb") as (fh, tmp):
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

    with _remember_ctrl_c() as ctrl_c:
        if stream:
            dump(path, ctrl_c)
            return
        with _atomic(name, "w") as (fh, _):
            dump(fh, ctrl_c)
