"""The mesh path's corner-major layout against the ring path, on hostile meshes (issue 24).

``vertex_curvature`` builds its rings corner-major (``_topology`` groups of ``(n, M)`` int32 ring ids,
``_offsets`` gathering whole rows into an ``(n, M, 3)`` block) and, with two threads, sorts the corners in
two parts at once.  None of this may change a value, a NaN or a status: every vertex must get, bit for bit,
what :func:`curvature.ring_curvature` gives on its one-ring from :func:`curvature.one_rings` and
:func:`curvature.gather_rings` (the ring path), on meshes with boundaries, non-manifold vertices, degenerate
and obtuse faces, tiny coordinates, fans of many faces and the real meshes of tests/data.  The compiled path
(numba, ``CURVATURE_NUMBA=1``; :mod:`curvature._topology_jit`) must give the numpy path's rings, values and
statuses, bit for bit, whatever the threads and buckets.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import curvature
import curvature._topology as topology
from curvature import VertexStatus, gather_rings, one_rings, ring_curvature, vertex_curvature, vertex_status
from curvature.generate import icosphere, random_sphere
from curvature.io import read_mesh

ALL = list(curvature.SCHEMES)
#: One xdist worker runs this module and tests/lib/test_rings_compiled.py: it alone builds the meshes below,
#: imports numba and loads the compiled kernels.
pytestmark = pytest.mark.xdist_group("numba")
DATA = Path(__file__).parents[1] / "data"


def _cut(v, f):
    return f[v[f].mean(axis=1)[:, 2] < 0.6]  # a hole: boundary vertices


def _glued(v, f, shared=0):
    """Two copies of a sphere sharing vertex `shared`: it has two closed fans (NON_MANIFOLD)."""
    n = v.shape[0]
    w = v + np.array([2.0, 0.0, 0.0])
    w[shared] = v[shared]
    g = f + n
    g[g == n + shared] = shared
    return np.concatenate([v, w]), np.concatenate([f, g])


def _bipyramid(n):
    """Two apexes of valence `n` (above ``_topology_jit._SCAN``: the compiled path's large-fan walk)."""
    t = 2 * np.pi * np.arange(n) / n
    v = np.concatenate([np.stack([np.cos(t), np.sin(t), 0.3 * np.sin(3 * t)], axis=1), [[0, 0, 1], [0, 0, -1]]])
    i = np.arange(n)
    j = (i + 1) % n
    f = np.concatenate([np.stack([i, j, np.full(n, n)], axis=1), np.stack([j, i, np.full(n, n + 1)], axis=1)])
    return v, f


def _meshes():
    v, f = random_sphere(3000, 5)
    out = {"sphere": (v, f), "holed": (v, _cut(v, f)), "glued": _glued(v, f)}
    w = v.copy()
    w[f[0, 0]] = w[f[0, 1]]  # coincident points: ZERO_EDGE
    a, b, c = f[10]
    w[a] = 0.5 * (w[b] + w[c])  # a flat triangle: DEGENERATE_TRIANGLE
    out["degenerate"] = (w, f)
    rng = np.random.default_rng(1)
    out["noisy"] = (v + rng.normal(0, 0.02, v.shape), f)  # obtuse fans: NONPOSITIVE_AREA and the like
    out["tiny"] = (v * 1e-170, f)  # exact rescaling in the ring path
    out["duplicate face"] = (v, np.concatenate([f, f[:1, [1, 2, 0]]]))  # an edge of 3 faces: NON_MANIFOLD
    out["icosphere"] = icosphere(3)
    bv, bf = _bipyramid(40)
    out["bipyramid"] = (bv, bf)
    out["bipyramid, open fan"] = (bv, bf[1:])  # apex n's fan open: BOUNDARY
    out["bipyramid, duplicate face"] = (bv, np.concatenate([bf, bf[:1]]))  # a head twice in the apex's fan
    out["bipyramids glued"] = _glued(bv, bf, 40)  # an apex with two closed fans of 40 faces
    for name in ("scan_face_crop.ply", "airplane.ply", "ant.ply", "nut.ply"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out[name] = read_mesh(DATA / name)
    return out


#: The names of :func:`_meshes` (the parameters of the tests; the meshes are built once, by the fixture).
NAMES = ("airplane.ply", "ant.ply", "bipyramid", "bipyramid, duplicate face", "bipyramid, open fan",
         "bipyramids glued", "degenerate", "duplicate face", "glued", "holed", "icosphere", "noisy", "nut.ply",
         "scan_face_crop.ply", "sphere", "tiny")


@pytest.fixture(scope="module")
def meshes():
    """``{name: (V, F)}`` of :data:`NAMES`, built once for the module (and so in one xdist worker)."""
    out = _meshes()
    assert tuple(sorted(out)) == NAMES
    return out


@pytest.mark.parametrize("name", NAMES)
def test_mesh_path_is_the_ring_path_bit_for_bit(meshes, name):
    v, f = meshes[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the duplicate face is named in a warning
        values, status, bound = vertex_curvature(v, f, ALL, return_status=True, return_bound=True)
        rings, topo = one_rings(v, f, return_status=True)
        st = vertex_status(v, f)
    v = np.asarray(v, dtype=np.float64)
    expected = topo.copy()
    seen = np.zeros(v.shape[0], dtype=bool)
    for vids, ring in rings.values():
        assert vids.dtype == np.int64 and ring.dtype == np.int64 and ring.flags.c_contiguous
        ref, code, ref_bound = ring_curvature(gather_rings(v, vids, ring), ALL, return_status=True,
                                              return_bound=True)
        expected[vids] |= VertexStatus.from_ring_status(code)
        seen[vids] = True
        for s in ALL:
            assert np.array_equal(values[s][vids], ref[s], equal_nan=True), s
            assert np.array_equal(bound[s][vids], ref_bound[s], equal_nan=True), s
    assert np.array_equal(status, expected)
    # vertex_status has no OVERFLOW (that is about the values asked for)
    assert np.array_equal(st, expected & ~np.uint16(VertexStatus.OVERFLOW))
    for s in ALL:  # no ring: NaN, and a status that says why
        assert np.isnan(values[s][~seen]).all()
    assert (status[~seen] != 0).all()


@pytest.mark.parametrize("name", ["sphere", "holed", "degenerate", "glued"])
def test_offsets_are_gather_rings_in_the_corner_major_layout(meshes, name):
    v, f = meshes[name]
    v = np.asarray(v, dtype=np.float64)
    _, _, groups, _ = topology._topology(v, f, False)
    assert groups
    for n, vids, ring in groups:
        assert ring.shape == (n, vids.shape[0]) and ring.dtype == np.int32
        off = topology._offsets(v, vids, ring)
        assert off.shape == (vids.shape[0], n, 3)
        assert off.transpose(1, 0, 2).flags.c_contiguous  # the (n, M, 3) block RingGeometry copies row by row
        assert np.array_equal(off, gather_rings(v, vids, ring.T))


def test_split_sort_gives_the_same_wedges(meshes):
    v, f = meshes["glued"]
    nv = v.shape[0]
    valence = np.bincount(f.ravel(), minlength=nv)
    order = np.argsort(valence, kind="stable")
    rank = np.empty(nv, dtype=np.int64)
    rank[order] = np.arange(nv)
    cum = np.concatenate([[0], np.cumsum(valence[order])])
    r0 = int(np.count_nonzero(valence == 0))  # the first rank with corners
    assert r0 == 1
    whole = topology._sorted_corners(f, rank)
    for r in (r0 + 1, nv // 3, nv - 1):  # split before the vertex of rank r
        c = int(cum[r])
        parts = topology._sorted_corners(f, rank, [(r0, 0), (r, c)], 2)
        for sl in (slice(0, c), slice(c, cum[-1]), slice(0, min(5, c)), slice(c, c + 7)):
            a, b = whole(sl), parts(sl)
            assert all(np.array_equal(x, y) for x, y in zip(a, b)), (r, sl)


def _everything(v, f, threads=None, status=True):
    """Values, bounds and status of every scheme, the one-rings and (`status`) vertex_status; warnings ignored."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the duplicate face is named in a warning
        return (vertex_curvature(v, f, ALL, n_threads=threads, return_status=True, return_bound=True),
                one_rings(v, f, return_status=True), vertex_status(v, f) if status else None)


def _assert_same(out, ref, what):
    (values, status, bound), (rings, topo), st = out
    (ref_values, ref_status, ref_bound), (ref_rings, ref_topo), ref_st = ref
    assert np.array_equal(status, ref_status) and np.array_equal(topo, ref_topo), what
    assert st is None or np.array_equal(st, ref_st), what
    assert list(rings) == list(ref_rings), what
    for n in rings:
        for a, b in zip(rings[n], ref_rings[n]):
            assert a.dtype == b.dtype and np.array_equal(a, b), (what, n)
    for s in ALL:
        assert np.array_equal(values[s], ref_values[s], equal_nan=True), (what, s)
        assert np.array_equal(bound[s], ref_bound[s], equal_nan=True), (what, s)


def _spy_compiled(monkeypatch) -> list:
    """Count the calls of the compiled fan builder (so that a test knows the compiled path ran)."""
    calls = []
    compiled = topology._compiled_fans
    monkeypatch.setattr(topology, "_compiled_fans", lambda *a, _c=calls, _f=compiled: _c.append(1) or _f(*a))
    return calls


@pytest.mark.parametrize("name", NAMES)
def test_compiled_path_is_the_numpy_path_bit_for_bit(meshes, name, monkeypatch):
    pytest.importorskip("numba")
    v, f = meshes[name]
    monkeypatch.setenv("CURVATURE_NUMBA", "0")
    ref = _everything(v, f)
    monkeypatch.setenv("CURVATURE_NUMBA", "1")  # every size
    calls = _spy_compiled(monkeypatch)
    _assert_same(_everything(v, f), ref, name)
    assert len(calls) == 3  # vertex_curvature, one_rings, vertex_status: all on the compiled path


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_threads_and_blocks_give_the_same_bits(meshes, monkeypatch, path):
    # Blocks of 64 vertices (several per valence) evaluated 29 at a time, threads from the first vertex, and
    # (compiled path) buckets of 4 ranks and one part of the faces per thread, on small meshes; against one
    # thread and the default blocks.  (vertex_status runs on the default threads: the first test has it.)
    if path == "compiled":
        pytest.importorskip("numba")
    flag = "1" if path == "compiled" else "0"
    threads = [t for t in (2, 3) if t <= (os.cpu_count() or 1)] or [2]  # n_threads is capped at cpu_count
    for name in ("holed", "glued", "degenerate", "bipyramids glued"):
        v, f = meshes[name]
        monkeypatch.setenv("CURVATURE_NUMBA", flag)
        ref = _everything(v, f, threads=1, status=False)
        monkeypatch.setattr(topology, "_THREADS_FROM", 0)
        monkeypatch.setattr(topology, "_BLOCK", 64)
        monkeypatch.setattr(topology, "_EVAL_BLOCK", 29)
        bits = topology._bucket_bits(np.asarray(v).shape[0])[0]
        monkeypatch.setattr(topology, "_bucket_bits", lambda n, _b=bits: (_b, 2))
        calls = _spy_compiled(monkeypatch)
        for t in threads:
            _assert_same(_everything(v, f, t, status=False), ref, (name, t))
        assert len(calls) == (2 * len(threads) if path == "compiled" else 0)
        monkeypatch.undo()


@pytest.mark.slow  # emulates a mesh of > 2^21 vertices: hundreds of sorted parts per mesh
def test_keys_of_many_parts_give_the_same_bits(meshes, monkeypatch):
    # Beyond 2^21 vertices three ids no longer fit a key and the corners are sorted in parts of at most
    # 2^rank_bits ranks; here parts of 16 ranks (tasks of 5 vertices) on small meshes, against one sort.
    for name in ("glued", "degenerate", "airplane.ply"):
        v, f = meshes[name]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = vertex_curvature(v, f, ALL, return_status=True, n_threads=1)
            ref_rings = one_rings(v, f)
        bits = topology._key_bits(np.asarray(v).shape[0])[0]
        monkeypatch.setattr(topology, "_key_bits", lambda n, _b=bits: (_b, 4))
        monkeypatch.setattr(topology, "_BLOCK", 5)
        calls = []
        sorted_corners = topology._sorted_corners
        monkeypatch.setattr(topology, "_sorted_corners",
                            lambda *a, _c=calls, _s=sorted_corners: _c.append(len(a[2])) or _s(*a))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = vertex_curvature(v, f, ALL, return_status=True, n_threads=1)
            rings = one_rings(v, f)
        monkeypatch.undo()
        assert min(calls) > 10  # many parts
        assert np.array_equal(out[1], ref[1])
        assert list(rings) == list(ref_rings)
        assert all(np.array_equal(a, b) for n in rings for a, b in zip(rings[n], ref_rings[n]))
        for s in ALL:
            assert np.array_equal(out[0][s], ref[0][s], equal_nan=True), (name, s)
