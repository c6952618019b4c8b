"""The compiled (numba) path of :mod:`curvature._topology`: O(n) corner sort, fan walk and ring gather.

The numpy path of :mod:`curvature._topology` is the reference; this one gives the same rings, the same ring
starts and the same fan verdicts, bit for bit, in a few linear passes (the tests run both).  It is taken for
meshes of at least :data:`curvature._jit.MIN_SIZE` vertices when numba is installed
(:func:`curvature._jit.enabled`); nothing here imports numba before a function is first called.

Every array of a size that grows with the mesh is allocated by the caller with numpy (so ``tracemalloc`` sees
it) and filled here; the compiled functions allocate nothing of that size.  They release the GIL
(``nogil``), so the callers run them in blocks on the library's thread runner
(:func:`curvature._threads.run_blocks`); each block writes only its own vertices, so the results do not depend
on the blocks or the threads.

Passes (``V`` vertices, ``F`` faces, ``3 F`` corners):

1. :func:`order_vertices`: the vertices ordered by valence, ascending ids within a valence (a counting sort,
   the order of the numpy path's stable sort), and each vertex's first corner in that order;
2. :func:`scatter_corners`: every corner's wedge (head, third vertex) written at its vertex's next slot (a
   counting sort of the corners by vertex, in place of the comparison sort of packed keys);
3. :func:`walk_fans`: per vertex, the walk "the wedge whose head is my third vertex" from the smallest head
   (linear scans of its few wedges), which overwrites the heads with the ring;
4. :func:`gather_offsets`: ``vertices[ring] - vertices[centre]`` of a block of rings, corner-major.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit

__all__ = ["order_vertices", "scatter_corners", "walk_fans", "gather_offsets"]

#: Fans of up to this many wedges are walked by linear scans; larger ones are sorted first (a scan per step
#: would cost ``n^2``).
_SCAN = 32


@jit()
def order_vertices(valence, first_rank, first_corner, by_valence, cursor):  # pragma: no cover - compiled
    """Counting sort of the vertices by valence.

    Parameters
    ----------
    valence : (V,) int64 ndarray
    first_rank, first_corner : (N + 1,) int64 ndarray
        The first rank and the first corner of each valence (exclusive prefix sums of the counts of each valence
        and of the corners they hold); used as cursors, so overwritten.
    by_valence : (V,) int32 or int64 ndarray, out
        The vertices by valence, ascending ids within a valence.
    cursor : (V,) int64 ndarray, out
        Each vertex's first corner in that order.
    """
    for p in range(valence.shape[0]):
        n = valence[p]
        r = first_rank[n]
        first_rank[n] = r + 1
        by_valence[r] = p
        cursor[p] = first_corner[n]
        first_corner[n] += n


@jit()
def scatter_corners(faces, cursor, heads, thirds):  # pragma: no cover - compiled
    """Write every corner's wedge at its vertex's next slot: a counting sort of the corners by vertex.

    Corner ``k`` of face ``f`` sits at ``faces[f, k]``; its wedge runs from its head ``faces[f, k + 1]`` to its
    third vertex ``faces[f, k + 2]``.

    Parameters
    ----------
    faces : (F, 3) int64 ndarray
    cursor : (V,) int64 ndarray
        Each vertex's first corner (:func:`order_vertices`); advanced, so each vertex's corners end at its
        cursor afterwards.
    heads, thirds : (3 F,) int32 or int64 ndarray, out
    """
    for f in range(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        i = cursor[a]
        heads[i], thirds[i] = b, c
        cursor[a] = i + 1
        i = cursor[b]
        heads[i], thirds[i] = c, a
        cursor[b] = i + 1
        i = cursor[c]
        heads[i], thirds[i] = a, b
        cursor[c] = i + 1


@jit()
def walk_fans(by_valence, cursor, valence, heads, thirds, r0, r1, max_valence, closed):  # pragma: no cover - compiled
    """Walk the fans of the vertices of ranks ``r0 .. r1 - 1``; the heads become their rings.

    A vertex of valence ``n`` passes (``closed``) iff its ``n`` heads are distinct and, from the wedge of the
    smallest head, following "the wedge whose head is my third vertex" first comes back after exactly ``n``
    steps: then every neighbour is the head of one wedge and the third vertex of one, and the wedges form one
    closed fan (the verdict of :func:`curvature._topology._fans`).  Its heads are then overwritten by its ring,
    the heads in the walk's order: counter-clockwise from the smallest neighbour.

    Parameters
    ----------
    by_valence, cursor, valence : (V,) ndarray
        From :func:`order_vertices` and :func:`scatter_corners` (the corners of vertex ``p`` are
        ``cursor[p] - valence[p] .. cursor[p] - 1``).
    heads, thirds : (3 F,) int ndarray
        From :func:`scatter_corners`; the corners of these vertices are sorted by head in place and the heads
        of the passing vertices replaced by their rings.
    r0, r1 : int
    max_valence : int
        At least the largest valence of these vertices (the length of a scratch ring).
    closed : (V,) bool ndarray, out
        Written at the vertices of these ranks.

    Returns
    -------
    failed : int
        The number of these vertices that do not pass.
    """
    failed = 0
    ring = np.empty(max(max_valence, 1), dtype=heads.dtype)  # one ring: at most the largest valence
    nxt = np.empty(_SCAN, dtype=np.int64)
    for r in range(r0, r1):
        p = by_valence[r]
        n = valence[p]
        s = cursor[p] - n
        ok = True
        if n <= _SCAN:
            # Linear scans, no sort and few branches to mispredict: the wedge following each wedge is the one
            # whose head is its third vertex (exactly one, or it fails); then the walk from the smallest head.
            start = s
            for j in range(s, s + n):
                t = thirds[j]
                found = 0
                k = 0
                for i in range(n):
                    hit = heads[s + i] == t
                    found += hit
                    k = i if hit else k
                ok &= found == 1
                nxt[j - s] = k
                start = j if heads[j] < heads[start] else start
            cur = start - s
            ring[0] = heads[start]
            for i in range(1, n):
                cur = nxt[cur]
                ok &= cur != start - s  # back at the start too early: more than one cycle
                ring[i] = heads[s + cur]
            ok &= nxt[cur] == start - s
        else:
            # A large fan: its wedges sorted by head (in place; a head twice fails), binary searches.
            order = np.argsort(heads[s : s + n]) + s
            hs, ts = heads[order], thirds[order]
            heads[s : s + n] = hs
            thirds[s : s + n] = ts
            for j in range(s + 1, s + n):
                if heads[j] == heads[j - 1]:
                    ok = False
            cur = 0
            ring[0] = heads[s]
            for i in range(1, n + 1):
                if not ok:
                    break
                t = thirds[s + cur]
                lo, hi = 0, n
                while lo < hi:
                    mid = (lo + hi) >> 1
                    if heads[s + mid] < t:
                        lo = mid + 1
                    else:
                        hi = mid
                if lo == n or heads[s + lo] != t or (lo == 0) != (i == n):
                    ok = False
                elif i < n:
                    ring[i] = t
                cur = lo
        if ok:
            for i in range(n):
                heads[s + i] = ring[i]
        else:
            failed += 1
        closed[p] = ok
    return failed


@jit()
def gather_offsets(vertices, vertex_ids, ring_ids, out):  # pragma: no cover - compiled
    """``out[i, m] = vertices[ring_ids[m, i]] - vertices[vertex_ids[m]]``: a block of one-ring offsets.

    Parameters
    ----------
    vertices : (V, 3) float64 ndarray
    vertex_ids : (M,) int ndarray
    ring_ids : (M, n) int ndarray
    out : (n, M, 3) float64 ndarray, out
        Corner-major (the layout of :func:`curvature._topology._offsets`); the same subtraction, so the same
        bits.
    """
    m_count, n = ring_ids.shape
    for m in range(m_count):
        c = vertex_ids[m]
        x, y, z = vertices[c, 0], vertices[c, 1], vertices[c, 2]
        for i in range(n):
            q = ring_ids[m, i]
            out[i, m, 0] = vertices[q, 0] - x
            out[i, m, 1] = vertices[q, 1] - y
            out[i, m, 2] = vertices[q, 2] - z
