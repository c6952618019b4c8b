"""Test-mesh generators: orientation, size and closedness."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature.generate import grid_torus, icosphere, random_sphere


def _signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize("n", [4, 5, 6, 10])
def test_random_sphere_is_oriented_outward_for_every_seed(n):
    """500 seeds: consistent orientation (nothing to flip), closed, outward (positive volume)."""
    for seed in range(500):
        v, f = random_sphere(n, seed)
        assert f.shape == (2 * n - 4, 3) and f.dtype == np.int64
        _, n_flipped = curvature.orient_faces(curvature.validate_mesh(v, f)[1], n)
        assert n_flipped == 0, (n, seed)
        assert _signed_volume(v, f) > 0, (n, seed)
        # every face's normal points away from the hull's interior (its vertex mean)
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        out = np.einsum("ij,ij->i", np.cross(b - a, c - a), (a + b + c) / 3 - v.mean(axis=0))
        assert (out > 0).all(), (n, seed)
        defect, status = curvature.vertex_curvature(v, f, "defect", return_status=True)  # raises if inconsistent
        topo = curvature.VertexStatus.BOUNDARY | curvature.VertexStatus.NON_MANIFOLD
        assert not (status & topo).any() and np.isfinite(defect).all(), (n, seed)  # closed, every vertex a disk
        assert defect.sum() == pytest.approx(4 * np.pi, rel=1e-12)  # Gauss-Bonnet, chi = 2


def test_random_sphere_large_and_seed_types():
    v, f = random_sphere(2000, np.random.default_rng(7))
    assert _signed_volume(v, f) == pytest.approx(4 / 3 * np.pi, rel=0.01)
    assert curvature.orient_faces(f, len(v))[1] == 0
    v1, f1 = random_sphere(50, 3)
    v2, f2 = random_sphere(50, np.random.SeedSequence(3))
    assert np.array_equal(v1, v2) and np.array_equal(f1, f2)


def test_random_sphere_rejects_too_few_points():
    with pytest.raises(ValueError, match="n_points must be >= 4"):
        random_sphere(3, 0)


@pytest.mark.parametrize("mesh", [icosphere(0), icosphere(2), grid_torus(8, 5)], ids=["ico0", "ico2", "torus"])
def test_other_generators_are_consistently_oriented_outward(mesh):
    v, f = mesh
    assert curvature.orient_faces(f, len(v))[1] == 0
    assert _signed_volume(v, f) > 0


def test_outward_hull_faces_on_hulls_away_from_the_origin():
    """orient_outward's centre test fails on a hull that does not contain the origin; this one does not."""
    from curvature.generate import orient_outward, outward_hull_faces

    rng = np.random.default_rng(5)
    wrong_before = 0
    for _ in range(200):
        p = rng.standard_normal((6, 3)) + np.array([5.0, 0.0, 0.0])  # the origin is outside the hull
        f = outward_hull_faces(p)
        assert curvature.orient_faces(f, 6)[1] == 0 and _signed_volume(p, f) > 0
        wrong_before += curvature.orient_faces(orient_outward(p, f), 6)[1] > 0 or _signed_volume(p, orient_outward(p, f)) < 0
    assert wrong_before > 0  # the old method really fails here
