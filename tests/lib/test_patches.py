"""k-ring patches around a centre (curvature.sampling.regular_patch, lattice_patch, polar_patch).

Analytic truth first: the centre's one-ring is the paper's ring bit for bit (so every ring-level built-in gives the
same bits through the patch and through ring_curvature), the outer vertices are lattice / polar points lifted onto the
same surface, the patch is a disk whose centre has k complete rings; then the layout (batching, separation) and bad
input.
"""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import SCHEMES
from curvature.mesh import VertexStatus
from curvature.sampling import (
    MAX_PATCH_RINGS,
    lattice_patch,
    patch_height,
    polar_patch,
    regular_patch,
    regular_rings,
    separate_patches,
)  # fmt: skip

RNG = np.random.default_rng(17)
A = RNG.uniform(-10, 10, (5, 3))
C3 = RNG.uniform(-10, 10, (5, 4))


@pytest.mark.parametrize("n", range(3, 11))
@pytest.mark.parametrize("cubic", [None, C3])
@pytest.mark.parametrize("k", [1, 3])
def test_every_ring_level_builtin_is_bit_identical_on_the_patch_and_the_ring(n, cubic, k):
    v, f, c = regular_patch(A, n, 0.05, rings=k, cubic=cubic)
    at_centres = curvature.vertex_curvature(v, f, list(SCHEMES))
    on_rings = curvature.ring_curvature(regular_rings(A, n, 0.05, cubic=cubic), list(SCHEMES))
    for s in SCHEMES:
        np.testing.assert_array_equal(at_centres[s][c], on_rings[s], err_msg=s)


@pytest.mark.parametrize("n", [3, 4, 6, 7])
def test_the_centres_mesh_ring_starts_at_p1_and_is_the_papers_ring(n):
    v, f, c = regular_patch(A, n, 0.1, rings=2)
    vids, ring = curvature.one_rings(v, f)[n]
    rings = regular_rings(A, n, 0.1)
    for m, centre in enumerate(c):
        (pos,) = np.flatnonzero(vids == centre)
        np.testing.assert_array_equal(ring[pos], centre + 1 + np.arange(n))  # p_1 first, counter-clockwise
        np.testing.assert_array_equal(v[ring[pos]] - v[centre], rings[m])


@pytest.mark.parametrize("n", range(3, 11))
def test_the_centre_has_k_complete_rings_on_a_disk(n):
    k = 4
    v, f, c = regular_patch(A[:1], n, 0.1, rings=k)
    edges = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    assert len(v) - len(edges) + len(f) == 1  # Euler characteristic of a disk
    # graph distance from the centre: every vertex within k - 1 hops is interior, the boundary k hops away or more
    # (k + 1 at the corners of the 4-8 lattice's square)
    hops = np.full(len(v), -1)
    hops[c[0]] = 0
    for d in range(1, k + 2):
        near = hops[edges] == d - 1
        nxt = np.concatenate([edges[near[:, 0], 1], edges[near[:, 1], 0]])
        hops[nxt[hops[nxt] < 0]] = d
    assert (hops >= 0).all() and hops.max() == (k + 1 if n == 4 else k)
    status = curvature.vertex_status(v, f)
    boundary = (status & int(VertexStatus.BOUNDARY)) != 0
    assert not boundary[hops < k].any() and boundary.any()
    if n != 4:
        np.testing.assert_array_equal(boundary, hops == k)


def test_outer_vertices_are_lattice_and_polar_points_on_the_same_surface():
    a = A[:2]
    height = patch_height(a)
    l1 = 0.05
    # n = 6: the triangular lattice of basis l1 (1, 0), l1 (1/2, sqrt 3 / 2); its 2-ring has 12 points
    v, _, _ = regular_patch(a, 6, l1, rings=2)
    v = v.reshape(2, -1, 3)
    assert v.shape[1] == 19
    b1, b2 = l1 * np.array([1.0, 0.0]), l1 * np.array([0.5, np.sqrt(3) / 2])
    ij = np.array([[2, 0], [0, 2], [-2, 2], [-2, 0], [0, -2], [2, -2], [1, 1], [-1, 2], [-2, 1], [-1, -1], [1, -2],
                   [2, -1]])
    want = ij[:, :1] * b1 + ij[:, 1:] * b2
    got = v[0, 7:, :2]
    d = np.linalg.norm(got[:, None] - want[None], axis=-1)
    assert np.all(d.min(axis=1) < 1e-15) and np.all(d.min(axis=0) < 1e-15)
    np.testing.assert_allclose(v[:, 7:, 2], height(v[:, 7:, 0], v[:, 7:, 1]), rtol=1e-14, atol=0)
    # n = 5: polar ring j has 5 j vertices at radius j l1
    v, _, _ = regular_patch(a, 5, l1, rings=3)
    v = v.reshape(2, -1, 3)
    assert v.shape[1] == 1 + 5 * (1 + 2 + 3)
    r = np.hypot(v[..., 0], v[..., 1])
    np.testing.assert_allclose(r[:, 6:16], 2 * l1, rtol=1e-14)
    np.testing.assert_allclose(r[:, 16:], 3 * l1, rtol=1e-14)
    np.testing.assert_allclose(v[:, 6:, 2], height(v[:, 6:, 0], v[:, 6:, 1]), rtol=1e-14)


@pytest.mark.parametrize("valence", [4, 6])
def test_lattice_patch_general_basis_is_counter_clockwise_and_keeps_the_given_ring(valence):
    rng = np.random.default_rng(3)
    theta = rng.uniform(0.9, 2.2, 4)
    a = rng.uniform(0.6, 1.6, 4)
    basis = np.stack([np.broadcast_to([1.0, 0.0], (4, 2)), np.stack([a * np.cos(theta), a * np.sin(theta)], -1)], 1)
    coeffs = rng.uniform(-1, 1, (4, 3))
    height = patch_height(coeffs)
    v0, f, c = lattice_patch(0.1 * basis, height, valence=valence, rings=3)
    p = v0[f]
    d1, d2 = p[:, 1, :2] - p[:, 0, :2], p[:, 2, :2] - p[:, 0, :2]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    assert (cross > 0).all()  # every face counter-clockwise seen from +z
    vids, _ = curvature.one_rings(v0, f)[valence]
    assert set(c) <= set(vids)  # the centre has the lattice's valence
    ring = v0.reshape(4, -1, 3)[:, 1 : valence + 1] * (1 + 1e-3)  # a given one-ring is put in place verbatim
    v1, f1, _ = lattice_patch(0.1 * basis, height, valence=valence, rings=3, one_ring=ring)
    np.testing.assert_array_equal(v1.reshape(4, -1, 3)[:, 1 : valence + 1], ring)
    np.testing.assert_array_equal(f1, f)


def test_batches_are_disjoint_and_separate_moves_them_apart():
    v, f, c = regular_patch(A, 7, 0.1, rings=3)
    p = len(v) // len(A)
    np.testing.assert_array_equal(c, np.arange(len(A)) * p)
    assert (f // p == f[:, :1] // p).all()  # no face spans two patches
    vs, fs, cs = regular_patch(A, 7, 0.1, rings=3, separate=True)
    np.testing.assert_array_equal(fs, f)
    np.testing.assert_array_equal(cs, c)
    boxes = vs.reshape(len(A), p, 3)
    lo, hi = boxes.min(axis=1), boxes.max(axis=1)
    for i in range(len(A)):
        for j in range(i):
            assert (lo[i] > hi[j]).any() or (lo[j] > hi[i]).any()  # bounding boxes apart
    np.testing.assert_allclose(vs.reshape(len(A), p, 3) - vs[cs][:, None], v.reshape(len(A), p, 3), atol=1e-15)
    np.testing.assert_array_equal(separate_patches(v.reshape(len(A), p, 3)).reshape(-1, 3), vs)


def test_polar_patch_takes_any_ring():
    rng = np.random.default_rng(5)
    n = 5
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.2, 0.2, (3, n))) / n
    ring = np.stack([0.1 * np.cos(t), 0.1 * np.sin(t), np.zeros((3, n))], -1)
    v, f, c = polar_patch(ring, lambda x, y: 0 * x, 0.1, rings=3)
    np.testing.assert_array_equal(v.reshape(3, -1, 3)[:, 1 : n + 1], ring)
    np.testing.assert_allclose(curvature.vertex_curvature(v, f, "G2")[c], 0.0, atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    (dict(rings=0), "rings"), (dict(rings=MAX_PATCH_RINGS + 1), "rings"), (dict(rings=2.5), "rings"),
    (dict(rings=True), "rings"), (dict(n=2), "valence"), (dict(l1=-1.0), "l1"),
])  # fmt: skip
def test_bad_input_is_one_valueerror_naming_the_argument(kwargs, match):
    args = dict(coeffs=A, n=6, l1=0.1, rings=2) | kwargs
    with pytest.raises(ValueError, match=match):
        regular_patch(**args)


def test_bad_lattice_and_polar_input():
    with pytest.raises(ValueError, match="valence"):
        lattice_patch(np.eye(2), lambda x, y: 0 * x, valence=5)
    with pytest.raises(ValueError, match="basis"):
        lattice_patch(np.ones(3), lambda x, y: 0 * x)
    with pytest.raises(ValueError, match="one_ring"):
        lattice_patch(np.eye(2), lambda x, y: 0 * x, valence=6, one_ring=np.zeros((1, 4, 3)))
    with pytest.raises(ValueError, match="height"):
        lattice_patch(np.eye(2), lambda x, y: np.zeros(3))
    with pytest.raises(ValueError, match="one_ring"):
        polar_patch(np.zeros((2, 2, 3)), lambda x, y: 0 * x, 0.1)
