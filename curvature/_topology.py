r"""Mesh topology: vertex status, orientation and the ordered one-rings of a triangle mesh.

A mesh is ``vertices`` ``(V, 3)`` float and ``faces`` ``(F, 3)`` int (vertex
indices).  The one-ring of every vertex is built from the faces, fully
vectorized over half-edges, then every scheme of :func:`curvature.ring_curvature`
is evaluated on all rings of one valence at once.  The values are exactly
those of :func:`curvature.ring_curvature` on the rings returned by
:func:`one_rings` (there is a single implementation of each scheme).

Ring order
----------
The neighbours of a vertex ``p`` are listed **counter-clockwise about the face
orientation** (for outward-oriented faces: counter-clockwise seen from
outside, i.e. following face ``(p, a, b)`` from ``a`` to ``b``), **starting at
the neighbour with the smallest vertex index**.  The start matters only for
G5 (and ``k_min``/``k_max``), whose angles ``phi_i`` are measured from
``p_1``; this convention makes G5 on a mesh reproducible, and independent of
how the faces are listed.  Reversing all faces reverses the ring (same start)
and can change G5; every other scheme is invariant.

How fans are found (all vectorized)
-----------------------------------
Corner ``3 f + k`` of face ``f`` sits at ``p = faces[f, k]``; its wedge runs
from its *head* ``faces[f, k + 1]`` to its *third* vertex ``faces[f, k + 2]``.
One sort of the corners by ``(p, head, third)`` (packed into one uint64 and
sorted by value; vertices ordered by valence first, so that all wedges of
one valence ``n`` form one ``(M, n)`` block) lists every vertex's wedges
with ascending heads.  Within each row, the wedge following wedge ``j``
counter-clockwise is the one whose head is ``j``'s third vertex (its rank
among the sorted heads, a loop over ring positions); walking it ``n`` steps
from the smallest head lists the ring.  A vertex passes if every third
vertex is a head and the walk is one cycle of length ``n``: then each of its
edges has exactly two faces, consistently oriented, and its faces form one
closed disk fan.

Only when some vertex fails is the global half-edge pairing built (one sort
of the undirected edge keys), which sorts the failures out:

* one face: boundary edge, both ends are ``BOUNDARY``;
* more than two faces: non-manifold edge, both ends are ``NON_MANIFOLD``;
* two faces running the edge in the same direction: inconsistent
  orientation, an error (or fixed with ``fix_orientation=True``);
* more than one open fan at a vertex (e.g. a bowtie): ``NON_MANIFOLD``;
* all edges fine but several closed fans (e.g. two spheres glued at a
  vertex): ``NON_MANIFOLD``.

Ring building and evaluation run in blocks of vertices of one valence,
threaded (numpy releases the GIL); results do not depend on the blocks.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from . import _jit
from ._edges import _edge_status, _Edges, _orientation_error, orient_faces
from ._mesh_validate import _warn_duplicate_faces, validate_mesh
from ._threads import run_blocks
from ._vertex_status import VertexStatus

__all__ = ["VertexStatus", "one_rings", "gather_rings"]


# --- topology -------------------------------------------------------------------


def _key_bits(n_vertices: int) -> tuple[int, int]:
    """``(bits, rank_bits)``: bits of a vertex id, and of the rank left in a packed 64-bit corner key."""
    bits = max(1, int(n_vertices - 1).bit_length())
    return bits, 64 - 2 * bits


def _sorted_corners(faces: np.ndarray, rank: np.ndarray, splits: list | None = None, n_threads: int | None = None):
    """Corner wedges sorted by ``(rank[vertex], head, third)``: ``wedges(sl) -> (heads, thirds)``.

    Corner ``3 f + k`` sits at ``faces[f, k]``; its wedge runs from its head
    ``faces[f, k + 1]`` to its third vertex ``faces[f, k + 2]``.  `rank` ``(V,)``
    is a permutation of the vertices; after the sort the corners of the vertex
    of rank ``r`` are contiguous, in increasing head order, after those of the
    vertices of rank ``< r``.  The returned function gives the heads and third
    vertices of the sorted corners of a slice (int32 when the ids fit): the
    packed sort keys are unpacked block by block (on the threads of the fan
    walk) instead of into two more arrays of all ``3 F`` corners.

    `splits`, ascending ``(r, c)`` pairs (``c`` the number of corners at the
    vertices of rank ``< r``; the first, ``c = 0``, at the first rank with
    corners), cut the corners into parts by rank, which are sorted separately,
    on `n_threads` threads (numpy's sort releases the GIL); the slices asked of
    ``wedges`` must then not straddle a cut.  In a part the
    key holds the rank relative to the part's first one, so a part may span
    ``2 ** rank_bits`` ranks (:func:`_key_bits`): with more than ``2^21``
    vertices, three ids no longer fit one key, but a part's relative rank and
    two ids do.  The result does not depend on the cuts.  Without cuts and
    with ranks that do not fit, a lexsort (slower, more memory).
    """
    splits = list(splits or [])
    n_vertices = rank.shape[0]
    bits, rank_bits = _key_bits(n_vertices)
    dtype = np.int32 if n_vertices <= 2**31 else np.int64
    starts = [r for r, _ in splits] or [0]
    spans = np.diff(starts + [n_vertices])
    if rank_bits > 0 and (spans <= 2**rank_bits).all():
        # Pack (rank, head, third) into one uint64 and sort values: numpy's SIMD
        # sort of integers is several times faster than argsort or lexsort.
        sh2, sh1 = np.uint64(2 * bits), np.uint64(bits)
        fu = faces.view(np.uint64)  # validated indices are non-negative
        if splits:  # ranks below the first part have no corners: put in part 0, their key is never made
            small = np.uint8 if len(starts) <= 256 else np.uint16
            part = np.repeat(np.arange(len(starts), dtype=small), np.diff([0] + starts[1:] + [n_vertices]))
            rel = rank - np.asarray(starts, dtype=np.int64).take(part).take(rank)  # rank in its part
            key = rel.take(faces).view(np.uint64)
        else:
            key = rank.take(faces).view(np.uint64)
        key <<= sh2
        for k in range(3):
            key[:, k] |= fu[:, (k + 1) % 3] << sh1
            key[:, k] |= fu[:, (k + 2) % 3]
        key = key.ravel()
        if len(starts) > 1:
            of = part.take(rank).take(faces).ravel()  # each corner's part
            # two parts (threads): compress; more (big meshes): gather each part's keys, not all keys per part
            parts = ([key[of == i] for i in range(2)] if len(starts) == 2 else
                     [key.take(np.flatnonzero(of == i)) for i in range(len(starts))])
            del key, of
            run_blocks(np.ndarray.sort, [(x,) for x in parts], n_threads)
        else:
            key.sort()
            parts = [key]
        first = [c for _, c in splits] or [0]
        mask = np.uint64((1 << bits) - 1)

        def wedges(sl: slice) -> tuple[np.ndarray, np.ndarray]:
            i = int(np.searchsorted(first, sl.start, side="right")) - 1
            block = parts[i][sl.start - first[i] : sl.stop - first[i]]
            heads, thirds = np.empty(block.shape, dtype=dtype), np.empty(block.shape, dtype=dtype)
            np.bitwise_and(block, mask, out=thirds, casting="unsafe")
            np.bitwise_and(block >> sh1, mask, out=heads, casting="unsafe")  # one block-sized uint64 temporary
            return heads, thirds

        return wedges
    head = faces[:, [1, 2, 0]].ravel()
    third = faces[:, [2, 0, 1]].ravel()
    order = np.lexsort((third, head, rank.take(faces.ravel())))
    head, third = head[order].astype(dtype), third[order].astype(dtype)
    return lambda sl: (head[sl], third[sl])


def _fans(heads: np.ndarray, thirds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Walk the fans of ``M`` vertices of one valence ``n``.

    Parameters
    ----------
    heads, thirds : (M, n) int ndarray
        Each row: the wedges ``heads[m, j] -> thirds[m, j]`` of one vertex,
        heads ascending (from :func:`_sorted_corners`).

    Returns
    -------
    ring : (n, M) int ndarray
        Corner-major: ``ring[i, m]`` is the ``i``-th neighbour of vertex ``m``,
        counter-clockwise from the smallest one (the dtype of `heads`: int32
        when the ids fit); meaningful where `ok`.
    ok : (M,) bool ndarray
        The wedges form one closed fan: every neighbour is the head of exactly
        one wedge and the third vertex of exactly one (each incident edge has
        two consistently oriented faces), and following "the wedge whose head
        is my third vertex" visits all ``n`` wedges in one cycle.
    """
    m, n = heads.shape
    # nxt[m, j] = k with heads[m, k] == thirds[m, j] (the wedge that follows j): the
    # rank of thirds[m, j] among the sorted heads, #{k >= 1: heads[m, k] <= thirds[m, j]}.
    # A loop over ring positions.  Where some third vertex is not a head the check
    # below fails; where heads[m, k] == heads[m, k + 1], no rank is k, so nxt is not
    # a permutation and the walk fails.
    nxt = np.zeros((m, n), dtype=np.min_scalar_type(n))
    le = np.empty((m, n), dtype=bool)
    for k in range(1, n):
        np.less_equal(heads[:, k : k + 1], thirds, out=le)
        nxt += le
    base = np.arange(0, m * n, n)
    nxt = (nxt + base[:, None]).ravel()  # flat indices into heads.ravel()
    flat_heads = heads.ravel()
    ok = np.ones(m, dtype=bool)
    ok[np.flatnonzero(flat_heads.take(nxt) != thirds.ravel()) // n] = False
    # Walk from wedge 0 (smallest head).  Its cycle has length L = the first return
    # to wedge 0; it is back at step n iff L divides n, and then L < n iff it is
    # back at some proper divisor of n (namely L): only those steps are tested.
    ring = np.empty((n, m), dtype=heads.dtype)
    ring[0] = heads[:, 0]
    pos = base
    for i in range(1, n):
        pos = nxt.take(pos)
        ring[i] = flat_heads.take(pos)
        if n % i == 0:
            ok &= pos != base
    ok &= nxt.take(pos) == base
    return ring, ok


#: Vertices per task (one valence each) of the threaded ring building and evaluation.
_BLOCK = 1 << 15
#: Fewer vertices than this in all: no threads (their start-up and GIL hand-overs cost more).
_THREADS_FROM = 1 << 16


#: Vertices per task of the mesh evaluation: the ring evaluation's chunk, so that each task's
#: offsets and ring geometry stay small (in cache, and little memory per thread).
_EVAL_BLOCK = 1 << 13


def _eval_tasks(groups: list) -> list:
    """``(vertex_ids (m,), ring_ids (n, m))`` tasks of at most ``_EVAL_BLOCK`` vertices from `groups`."""
    return [(vids[s : s + _EVAL_BLOCK], ring[:, s : s + _EVAL_BLOCK])
            for _, vids, ring in groups for s in range(0, vids.shape[0], _EVAL_BLOCK)]


def _threads(n_threads: int | None, n_vertices: int) -> int:
    """The threads :func:`_run` uses for a mesh of `n_vertices`: `n_threads` (None: 2), at most ``cpu_count``."""
    if n_vertices < _THREADS_FROM:
        return 1
    cpus = os.cpu_count() or 1
    return min(2, cpus) if n_threads is None else max(1, min(n_threads, cpus))


def _run(fn, tasks: list, n_threads: int | None, n_vertices: int) -> list:
    """``[fn(*task) for task in tasks]`` on :func:`_threads` threads.

    The tasks cover `n_vertices` disjoint vertices, so `fn` may write its own
    vertices' entries of shared arrays; numpy releases the GIL in the heavy loops.
    """
    return run_blocks(fn, tasks, _threads(n_threads, n_vertices))


def _splits(cuts: list, n_vertices: int, n_corners: int, n_threads: int) -> list:
    """Where :func:`_sorted_corners` cuts the corners: a subset of the task starts `cuts` (``(rank, corner)``).

    As few parts as the packed keys allow (each spans at most ``2 ** rank_bits``
    ranks, :func:`_key_bits`), and at least two with two threads or more (cut at
    the task start nearest half the corners), so that two sorts run at once.
    """
    _, rank_bits = _key_bits(n_vertices)
    if 2**max(rank_bits, 0) < _BLOCK or not cuts:  # a part could not hold a task (beyond 2^24 vertices): lexsort
        return []
    out = [cuts[0]]  # the first rank with corners (the unreferenced vertices come before it)
    if n_vertices - cuts[0][0] > 2**rank_bits:
        for i in range(1, len(cuts)):
            stop = cuts[i + 1][0] if i + 1 < len(cuts) else n_vertices  # the end of task i
            if stop - out[-1][0] > 2**rank_bits:  # task i starts a new part
                out.append(cuts[i])
    elif n_threads > 1 and len(cuts) > 1:
        out.append(min(cuts[1:], key=lambda c: abs(2 * c[1] - n_corners)))
    return out if len(out) > 1 or n_vertices > 2**rank_bits else []


def _bucket_bits(n_vertices: int) -> tuple[int, int]:
    """``(bits, shift)`` of the compiled path: bits of a vertex id, and of a rank within a bucket of ranks.

    At most 256 buckets up to ``2^23`` vertices; a wedge ``(head, third, rank within its bucket)`` is packed
    into ``2 bits + shift <= 63`` bits of an int64 (:func:`curvature._topology_jit.partition_corners`).
    """
    bits = max(1, int(n_vertices - 1).bit_length())
    return bits, min(16, max(0, bits - 8))


def _compiled(n_vertices: int) -> bool:
    """Whether a mesh of `n_vertices` takes the compiled path (:mod:`curvature._topology_jit`) for its rings.

    :func:`curvature._jit.enabled`, for meshes whose packed wedges fit 63 bits (up to ``2^23`` vertices).
    """
    bits, shift = _bucket_bits(n_vertices)
    return 2 * bits + shift <= 63 and _jit.enabled(n_vertices)


def _numpy_fans(f: np.ndarray, valence: np.ndarray, per_valence: np.ndarray, n_threads: int | None):
    """The numpy path of :func:`_topology`: ``(fans, closed)``, ``fans`` a list of ``(n, vids, ring, ok)``.

    The vertices ordered by valence, the corners sorted by packed keys (:func:`_sorted_corners`), the fans
    walked in blocks of ``_BLOCK`` vertices of one valence (:func:`_fans`); ``closed`` ``(V,)`` bool says
    which vertices have one closed fan with two consistent faces per edge.
    """
    nv = valence.shape[0]
    # Vertices ordered by valence (ascending ids within a valence): the corners of
    # one valence are then one block of the sorted corners, an (M, n) array.
    small = np.uint16 if valence.max() < 2**16 else np.int64  # 16-bit keys: radix sort
    by_valence = np.argsort(valence.astype(small), kind="stable")
    if nv <= 2**31:  # the vertex ids of the groups are views of it: int32 halves what they hold
        by_valence = by_valence.astype(np.int32)
    rank = np.empty(nv, dtype=np.int64)
    rank[by_valence] = np.arange(nv)
    stop_vertex = np.cumsum(per_valence)
    tasks = []  # (n, vertex ids, their corners)
    cuts = []  # (rank, corner) where each task starts
    corner = 0
    for n in np.flatnonzero(per_valence[1:]) + 1:
        n, stop = int(n), stop_vertex[n]
        for start in range(stop - per_valence[n], stop, _BLOCK):
            vids = by_valence[start : min(start + _BLOCK, stop)]
            tasks.append((n, vids, slice(corner, corner + vids.shape[0] * n)))
            cuts.append((start, corner))
            corner += vids.shape[0] * n
    wedges = _sorted_corners(f, rank, _splits(cuts, nv, corner, _threads(n_threads, nv)), n_threads)
    closed = np.zeros(nv, dtype=bool)

    def walk(n, vids, corners):
        heads, thirds = wedges(corners)
        ring, ok = _fans(heads.reshape(-1, n), thirds.reshape(-1, n))
        closed[vids] = ok
        return n, vids, ring, ok

    return _run(walk, tasks, n_threads, nv), closed


def _compiled_fans(f: np.ndarray, valence: np.ndarray, per_valence: np.ndarray, n_threads: int | None):
    """The compiled path of :func:`_topology`, the same ``(fans, closed)`` as :func:`_numpy_fans`, bit for bit.

    A counting sort of the vertices by valence and of the corners by vertex, then the fan walk in blocks of
    ``_BLOCK`` ranks on the threads (:mod:`curvature._topology_jit`); one ``(n, vids, ring, ok)`` per valence,
    ``ring`` ``(n, M)`` a transposed view of the rings written over the sorted heads, and ``ok`` None where
    every vertex passed.  All arrays are allocated here, with numpy.
    """
    from . import _topology_jit as jt

    nv = valence.shape[0]
    dtype = np.int32 if nv <= 2**31 else np.int64
    first_rank = np.zeros(per_valence.shape[0], dtype=np.int64)
    np.cumsum(per_valence[:-1], out=first_rank[1:])
    first_corner = np.zeros(per_valence.shape[0], dtype=np.int64)
    np.cumsum(per_valence[:-1] * np.arange(per_valence.shape[0] - 1), out=first_corner[1:])
    bits, shift = _bucket_bits(nv)
    n_buckets = -(-nv // (1 << shift))
    by_valence, rank = np.empty(nv, dtype=dtype), np.empty(nv, dtype=dtype)
    bucket_start = np.empty(n_buckets + 1, dtype=np.int64)
    jt.order_vertices(valence, first_rank.copy(), first_corner.copy(), shift, by_valence, rank, bucket_start)
    threads = _threads(n_threads, nv)
    nf = f.shape[0]
    cuts = [nf * i // threads for i in range(threads + 1)]  # the faces in one part per thread
    parts = [(i,) for i in range(threads)]
    if threads > 1:
        counts = np.zeros((threads, n_buckets), dtype=np.int64)
        _run(lambda i: jt.count_corners(f, cuts[i], cuts[i + 1], rank, shift, counts[i]), parts, threads, nv)
        cursors = np.cumsum(counts, axis=0) - counts + bucket_start[:-1]  # part i after parts < i, in each bucket
    else:
        cursors = bucket_start[None, :-1].copy()
    wedges = np.empty(3 * nf, dtype=np.int64)
    _run(lambda i: jt.partition_corners(f, cuts[i], cuts[i + 1], rank, bits, shift, cursors[i], wedges), parts,
         threads, nv)
    closed = np.zeros(nv, dtype=bool)
    heads = np.empty(3 * nf, dtype=dtype)  # the rings, at their vertices' corners
    per_task = max(1, _BLOCK >> shift)  # buckets per task
    rows = int(np.diff(bucket_start).max()) + (1 << shift) + 2 * jt._SCAN

    def walk(b0, b1):
        scratch = np.empty(rows, dtype=np.int64)  # one per task: a bucket's wedges, in cache
        return jt.walk_fans(by_valence, valence, bits, shift, bucket_start, b0, b1, wedges, scratch, heads, closed)

    failed = sum(_run(walk, [(b, min(b + per_task, n_buckets)) for b in range(0, n_buckets, per_task)],
                      n_threads, nv))
    fans = []
    for n in np.flatnonzero(per_valence[1:]) + 1:
        r, c = int(first_rank[n]), int(first_corner[n])
        m = int(per_valence[n])
        vids = by_valence[r : r + m]
        fans.append((int(n), vids, heads[c : c + m * n].reshape(m, n).T, closed[vids] if failed else None))
    return fans, closed


def _topology(vertices, faces, fix_orientation: bool, n_threads: int | None = None):
    """Validate and build the rings: ``(v, f, groups, status)``.

    ``groups`` is a list of ``(n, vertex_ids (M,), ring_ids (n, M))`` (ring ids
    corner-major, as :func:`_offsets` takes them, int32 when they fit), blocks
    of vertices of one valence (ascending; a valence may span several
    blocks) with a closed disk fan of ``n >= 3`` faces; ``status`` ``(V,)``
    uint16 holds the topological :class:`VertexStatus` flags.  On the compiled
    path (:func:`_compiled`) the ring ids are transposed views of ``(M, n)``
    rows, one group per valence; the rings and their starts are the same.

    Every vertex's wedges are checked locally (:func:`_fans`); a vertex passes
    iff all its edges have two consistently oriented faces and its faces form
    one fan.  Only if some referenced vertex fails is the global edge pairing
    (:class:`_Edges`) built, for the orientation check and the flags.
    """
    v, f = validate_mesh(vertices, faces)
    nv = v.shape[0]
    valence = np.bincount(f.ravel(), minlength=nv)
    per_valence = np.bincount(valence)
    compiled = _compiled(nv)
    fans, closed = (_compiled_fans if compiled else _numpy_fans)(f, valence, per_valence, n_threads)

    status = np.zeros(nv, dtype=np.uint16)
    status[valence == 0] |= np.uint8(VertexStatus.UNREFERENCED)
    if not closed[valence > 0].all():
        e = _Edges(f, nv)
        if e.same_direction.any():
            if not fix_orientation:
                raise _orientation_error(f, e)
            f, n_flipped = orient_faces(f, nv)
            warnings.warn(
                f"fix_orientation: flipped {n_flipped} of {f.shape[0]} faces to orient the mesh consistently",
                UserWarning,
                stacklevel=3,
            )
            return _topology(v, f, False, n_threads)
        status |= _edge_status(e, nv)
        if (e.counts > 2).any():
            _warn_duplicate_faces(f)
        # Every edge consistent and two-faced, yet several closed fans (e.g. two
        # spheres glued at a vertex).
        status[(status == 0) & (valence > 0) & ~closed] |= np.uint8(VertexStatus.NON_MANIFOLD)
    low = (status == 0) & (valence > 0) & (valence < 3)
    status[low] |= np.uint8(VertexStatus.DEGENERATE | VertexStatus.LOW_VALENCE)
    groups = [(n, vids, ring) if ok is None or ok.all() else
              (n, vids[ok], ring.T[ok].T if compiled else ring[:, ok])  # keep the compiled path's (M, n) rows
              for n, vids, ring, ok in fans if n >= 3 and (ok is None or ok.any())]
    return v, f, groups, status


def gather_rings(vertices: np.ndarray, vertex_ids: np.ndarray, ring_ids: np.ndarray) -> np.ndarray:
    """One-ring offsets ``rings[m, i] = vertices[ring_ids[m, i]] - vertices[vertex_ids[m]]``.

    Parameters
    ----------
    vertices : (V, 3) float ndarray
    vertex_ids : (M,) int ndarray
    ring_ids : (M, n) int ndarray

    Returns
    -------
    rings : (M, n, 3) float64 ndarray
        Input of :func:`curvature.ring_curvature`.
    """
    v = np.asarray(vertices, dtype=np.float64)
    out = v.take(ring_ids, axis=0)  # take: about twice as fast as v[ring_ids]
    out -= v.take(vertex_ids, axis=0)[:, None, :]
    return out


def _offsets(vertices: np.ndarray, vertex_ids: np.ndarray, ring_ids: np.ndarray, compiled: bool = False) -> np.ndarray:
    """:func:`gather_rings` from corner-major ids: ``rings[m, i] = vertices[ring_ids[i, m]] - vertices[vertex_ids[m]]``.

    Parameters
    ----------
    vertices : (V, 3) float64 ndarray
    vertex_ids : (M,) int ndarray
    ring_ids : (n, M) int ndarray
        Corner-major ring ids (the ``groups`` of :func:`_topology`).
    compiled : bool
        Gather with :func:`curvature._topology_jit.gather_offsets` (the groups of the compiled path, whose
        ``ring_ids.T`` are C-contiguous rows); the same bits.

    Returns
    -------
    rings : (M, n, 3) float64 ndarray
        Equal to ``gather_rings(vertices, vertex_ids, ring_ids.T)``, element for
        element (the same subtraction), as a view of a contiguous ``(n, M, 3)``
        array: one gather of whole rows (one cache line per neighbour, where a
        gather per coordinate touches three), and the corner-major order in which
        :class:`curvature.RingGeometry` copies it (its ``(3, n, M)`` layout is then
        a transpose of a small block, in cache).
    """
    if compiled:
        from ._topology_jit import gather_offsets

        e = np.empty(ring_ids.shape + (3,))
        gather_offsets(vertices, vertex_ids, ring_ids.T, e)
    else:
        e = vertices.take(ring_ids, axis=0)  # (n, M, 3)
        e -= vertices.take(vertex_ids, axis=0)
    return e.transpose(1, 0, 2)


def one_rings(vertices, faces=None, *, fix_orientation: bool = False, return_status: bool = False):
    """Ordered one-rings of the interior manifold vertices of a mesh, grouped by valence.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        A ``trimesh.Trimesh``, triangulated ``pyvista.PolyData`` or object with
        ``.vertices``/``.faces`` replaces both arrays.
    faces : (F, 3) int array_like
        Consistently oriented triangles (see `fix_orientation`).
    fix_orientation : bool
        Re-orient inconsistently oriented faces (with a warning giving the
        number flipped) instead of raising.
    return_status : bool
        Also return the topological :class:`VertexStatus` codes.

    Returns
    -------
    rings : dict of int to (vertex_ids, ring_ids)
        For each valence ``n >= 3`` (ascending): ``vertex_ids`` ``(M,)`` int64,
        the centre vertices, ascending; ``ring_ids`` ``(M, n)`` int64, their
        neighbours counter-clockwise about the face orientation, starting at
        the smallest neighbour index.  Vertices that are boundary,
        non-manifold, unreferenced or of valence < 3 are absent.
        ``gather_rings(vertices, vertex_ids, ring_ids)`` gives the offsets.
    status : (V,) uint16 ndarray
        Only with ``return_status=True``: topological flags (``BOUNDARY``,
        ``NON_MANIFOLD``, ``UNREFERENCED``, ``LOW_VALENCE``); geometric
        degeneracy is not checked here (see :func:`vertex_status`).

    Raises
    ------
    ValueError
        For invalid arrays (see :func:`validate_mesh`) or, without
        `fix_orientation`, two faces sharing an edge in the same direction
        (the message names both faces and the edge).
    """
    from ._mesh_objects import split_mesh_args

    vertices, faces, _ = split_mesh_args(vertices, faces, None, function="one_rings", rest_name=None)
    _, _, groups, status = _topology(vertices, faces, fix_orientation)
    parts = {}
    for n, vids, ring in groups:
        parts.setdefault(n, []).append((vids, ring))
    # ring ids are kept corner-major and int32 inside; the API gives (M, n) int64
    rings = {n: (np.concatenate([x[0] for x in p]).astype(np.int64),
                 np.concatenate([x[1] for x in p], axis=1).T.astype(np.int64, order="C"))
             for n, p in parts.items()}
    return (rings, status) if return_status else rings
