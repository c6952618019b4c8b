"""Our own readers of OBJ and OFF files (geometry only; why not trimesh's or meshio's: :mod:`curvature.readers`)."""

from __future__ import annotations

import re
import warnings

import numpy as np

from ._cells import MAX_INDEX, Cells, PrecomputedTriangles, fan_triangles, tokens_per_line

__all__ = ["read_obj", "read_off"]


def _line(name: str, lineno: int, text: str) -> str:
    return f"{name}: line {lineno}: {text.strip()[:80]!r}"


def read_obj(name: str):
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
    """:func:`read_obj` on the decoded `text`, line by line (a bounded loop; 2M lines take about 3 s)."""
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
            if min(ids) < -n or max(ids) > MAX_INDEX or 0 in ids:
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
    tri = fan_triangles(np.asarray(flat, dtype=np.int64), sizes) if sizes.size else np.zeros((0, 3), np.int64)
    ks, counts = np.unique(sizes[sizes > 4], return_counts=True)
    cells = [PrecomputedTriangles(tri, {int(k): int(c) for k, c in zip(ks, counts)})]
    if n_lines:
        cells.append(Cells("line", np.zeros((n_lines, 2))))
    if n_points:
        cells.append(Cells("vertex", np.zeros((n_points, 1))))
    return np.asarray(points, dtype=np.float64).reshape(-1, 3), cells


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
    if (tokens_per_line(vertex_lines) != 3).any() or (n_f and (tokens_per_line(face_lines) != idx.size // n_f).any()):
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


def read_off(name: str):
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
        tri = fan_triangles(faces.ravel(), np.full(n_f, k, dtype=np.int64)) if n_f else np.zeros((0, 3), np.int64)
        return points, [PrecomputedTriangles(tri, {k: n_f} if k > 4 and n_f else {})]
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
    tri = fan_triangles(flat, sizes) if n_f else np.zeros((0, 3), dtype=np.int64)
    ks, counts = np.unique(sizes[sizes > 4], return_counts=True)
    return points, [PrecomputedTriangles(tri, {int(k): int(c) for k, c in zip(ks, counts)})]
