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

__all__ = ["order_vertices", "count_corners", "partition_corners", "walk_fans", "gather_offsets"]

#: Fans of up to this many wedges are walked by linear scans; larger ones are sorted first (a scan per step
#: would cost ``n^2``).
_SCAN = 32


@jit()
def order_vertices(valence, first_rank, first_corner, shift, by_valence, rank, bucket_start):  # pragma: no cover
    """Counting sort of the vertices by valence, and where each bucket of ``2 ** shift`` ranks starts.

    Parameters
    ----------
    valence : (V,) int64 ndarray
    first_rank, first_corner : (N + 1,) int64 ndarray
        The first rank and the first corner of each valence (exclusive prefix sums of the counts of each valence
        and of the corners they hold); used as cursors, so overwritten.
    shift : int
    by_valence : (V,) int32 or int64 ndarray, out
        The vertices by valence, ascending ids within a valence.
    rank : (V,) int32 or int64 ndarray, out
        Its inverse: each vertex's rank.
    bucket_start : (B + 1,) int64 ndarray, out
        The first corner of the ranks ``b * 2 ** shift`` (``B = ceil(V / 2 ** shift)``), then the corner count.
    """
    mask = (1 << shift) - 1
    for p in range(valence.shape[0]):
        n = valence[p]
        r = first_rank[n]
        first_rank[n] = r + 1
        by_valence[r] = p
        rank[p] = r
        if r & mask == 0:
            bucket_start[r >> shift] = first_corner[n]
        first_corner[n] += n
    bucket_start[-1] = first_corner[-1]


@jit()
def count_corners(faces, f0, f1, rank, shift, counts):  # pragma: no cover - compiled
    """``counts[b]`` += the corners of faces ``f0 .. f1 - 1`` whose vertex's rank is in bucket ``b``."""
    for f in range(f0, f1):
        for k in range(3):
            counts[rank[faces[f, k]] >> shift] += 1


@jit()
def partition_corners(faces, f0, f1, rank, bits, shift, bucket_cursor, wedges):  # pragma: no cover - compiled
    """Write the wedges of the corners of faces ``f0 .. f1 - 1`` in the buckets of their vertices' ranks.

    The first pass of a counting sort of the corners by vertex.  Corner ``k`` of face ``f`` sits at
    ``p = faces[f, k]``; its wedge runs from its head ``faces[f, k + 1]`` to its third vertex
    ``faces[f, k + 2]``.  A bucket holds the corners of ``2 ** shift`` consecutive ranks, in the range they take
    in the sorted order; writing to a few hundred buckets in turn stays in cache, where writing each corner at
    its final place would miss the cache at nearly every corner.

    Parameters
    ----------
    faces : (F, 3) int64 ndarray
    f0, f1 : int
    rank : (V,) int ndarray
    bits, shift : int
        Bits of a vertex id, and of a rank within a bucket (``2 bits + shift <= 63``).
    bucket_cursor : (B,) int64 ndarray
        Where these faces' corners of each bucket go; advanced.
    wedges : (3 F,) int64 ndarray, out
        ``head << (bits + shift) | third << shift | (rank within the bucket)``.
    """
    mask = (1 << shift) - 1
    sh_head = bits + shift
    for f in range(f0, f1):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        r = rank[a]
        i = bucket_cursor[r >> shift]
        bucket_cursor[r >> shift] = i + 1
        wedges[i] = (b << sh_head) | (c << shift) | (r & mask)
        r = rank[b]
        i = bucket_cursor[r >> shift]
        bucket_cursor[r >> shift] = i + 1
        wedges[i] = (c << sh_head) | (a << shift) | (r & mask)
        r = rank[c]
        i = bucket_cursor[r >> shift]
        bucket_cursor[r >> shift] = i + 1
        wedges[i] = (a << sh_head) | (b << shift) | (r & mask)


@jit()
def walk_fans(by_valence, valence, bits, shift, bucket_start, b0, b1, wedges, scratch, ring, closed
              ):  # pragma: no cover - compiled
    """Sort the corners of buckets ``b0 .. b1 - 1`` by vertex and walk their fans into `ring`.

    In each bucket the wedges are put in rank order (the second pass of the counting sort, within the bucket's
    range, through `scratch`), then each vertex's fan is walked.  A vertex of valence ``n`` passes (``closed``)
    iff, from the wedge of its smallest head, following "the wedge whose head is my third vertex" (exactly one
    at each step) first comes back after exactly ``n`` steps: then its ``n`` heads are distinct, every
    neighbour is the head of one wedge and the third vertex of one, and the wedges form one closed fan (the
    verdict of :func:`curvature._topology._fans`).  Its ring is then the heads in the walk's order:
    counter-clockwise from the smallest neighbour.

    Parameters
    ----------
    by_valence, valence : (V,) ndarray
    bits, shift : int
    bucket_start : (B + 1,) int64 ndarray
        From :func:`order_vertices`.
    b0, b1 : int
    wedges : (3 F,) int64 ndarray
        From :func:`partition_corners`; the wedges of these buckets are rearranged in place.
    scratch : (S,) int64 ndarray
        ``S`` at least the corners of a bucket plus ``2 ** shift + 2 * _SCAN``.
    ring : (3 F,) int32 or int64 ndarray, out
        The rings of the passing vertices, each at its vertex's corners.
    closed : (V,) bool ndarray, out
        Written at the vertices of these buckets.

    Returns
    -------
    failed : int
        The number of these vertices that do not pass.
    """
    failed = 0
    n_ranks = by_valence.shape[0]
    size = 1 << shift
    mask = size - 1
    id_mask = (1 << bits) - 1
    sh_head = bits + shift
    for b in range(b0, b1):
        lo, hi = bucket_start[b], bucket_start[b + 1]
        r0 = b << shift
        r1 = min(r0 + size, n_ranks)
        m = hi - lo
        # where each rank's corners start (a prefix sum of the valences), then every wedge moved there
        start = scratch[m : m + size]
        c = lo
        for r in range(r0, r1):
            start[r - r0] = c
            c += valence[by_valence[r]]
        scratch[:m] = wedges[lo:hi]
        for i in range(m):
            x = scratch[i]
            q = x & mask
            j = start[q]
            start[q] = j + 1
            wedges[j] = x
        heads = scratch[m + size : m + size + _SCAN]  # one fan at a time, unpacked
        nxt = scratch[m + size + _SCAN : m + size + 2 * _SCAN]
        e = lo
        for r in range(r0, r1):
            p = by_valence[r]
            n = valence[p]
            s = e
            e = s + n
            if n == 0:
                continue
            ok = True
            if n <= _SCAN:
                # Linear scans, no sort and few branches to mispredict: the wedge following each wedge is the
                # one whose head is its third vertex (exactly one, or it fails); then the walk from the
                # smallest head.
                first = 0
                for i in range(n):
                    heads[i] = wedges[s + i] >> sh_head
                    first = i if heads[i] < heads[first] else first
                for j in range(n):
                    t = (wedges[s + j] >> shift) & id_mask
                    found = 0
                    k = 0
                    for i in range(n):
                        hit = heads[i] == t
                        found += hit
                        k = i if hit else k
                    ok &= found == 1
                    nxt[j] = k
                cur = first
                ring[s] = heads[first]
                for i in range(1, n):
                    cur = nxt[cur]
                    ok &= cur != first  # back at the start too early: more than one cycle
                    ring[s + i] = heads[cur]
                ok &= nxt[cur] == first
            else:
                # A large fan: its wedges sorted by head (a head twice fails), binary searches.
                srt = np.sort(wedges[s:e])
                for j in range(1, n):
                    if srt[j] >> sh_head == srt[j - 1] >> sh_head:
                        ok = False
                cur = 0
                ring[s] = srt[0] >> sh_head
                for i in range(1, n + 1):
                    if not ok:
                        break
                    t = (srt[cur] >> shift) & id_mask
                    lo_, hi_ = 0, n
                    while lo_ < hi_:
                        mid = (lo_ + hi_) >> 1
                        if srt[mid] >> sh_head < t:
                            lo_ = mid + 1
                        else:
                            hi_ = mid
                    if lo_ == n or srt[lo_] >> sh_head != t or (lo_ == 0) != (i == n):
                        ok = False
                    elif i < n:
                        ring[s + i] = t
                    cur = lo_
            failed += not ok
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
