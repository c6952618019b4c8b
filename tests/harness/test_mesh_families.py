"""experiments.studies.mesh_families and mesh_measures: every family's mesh is closed, oriented outward and near
its surface; the parallelogram measure is 100 % on a lattice and ~0 % on a random mesh."""

import numpy as np
import pytest

from curvature import generate, implicit
from curvature.mesh import check_closed_manifold, one_rings
from experiments.studies import mesh_families as mf
from experiments.studies import mesh_measures as mm

H = 0.2  # coarse: small meshes


@pytest.fixture(scope="module")
def targets():
    return {s: mf.make_target(s) for s in mf.SURFACES}


def _face_normals_outward(v, f, surface):
    """Share of faces whose normal agrees with the surface's outward normal at the centroid's closest point."""
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    n = np.cross(b - a, c - a)
    foot, _ = surface.project((a + b + c) / 3.0)
    return float(np.mean(np.einsum("ij,ij->i", n, surface.normal(foot)) > 0))


@pytest.mark.parametrize("surface", mf.SURFACES)
@pytest.mark.parametrize("family", mf.FAMILIES)
def test_family_mesh_is_closed_outward_and_near_the_surface(targets, family, surface):
    t = targets[surface]
    v, f = mf.family_mesh(family, t, 1 if family == "loop" else H, seed=11)
    check_closed_manifold(v, f, expected_chi=t.surface.chi, where=family)  # closed, consistently oriented
    assert mf.signed_volume(v, f) > 0
    assert _face_normals_outward(v, f, t.surface) == 1.0  # every face, not only on balance
    _, dist = t.surface.project(v)
    if family in mf.ON_SURFACE:
        assert dist.max() <= 2 * implicit.PROJECTION_TOL * t.surface.scale
    else:  # interpolated along a grid edge (marching cubes) or on a facet of a random mesh (remeshed)
        assert 1e-6 < dist.max() <= H
    if family == "loop":
        assert v.shape[0] == (162 if t.surface.chi == 2 else 200)


def test_gmsh_leaves_the_locale_as_it_was(targets):
    import locale

    before = locale.setlocale(locale.LC_ALL, None)
    mf.family_mesh("gmsh", targets["sphere"], 0.4)
    assert locale.setlocale(locale.LC_ALL, None) == before


def test_families_are_deterministic(targets):
    t = targets["ellipsoid"]
    for family in mf.FAMILIES:
        v1, f1 = mf.family_mesh(family, t, 1 if family == "loop" else H, seed=3)
        v2, f2 = mf.family_mesh(family, t, 1 if family == "loop" else H, seed=3)
        assert np.array_equal(v1, v2) and np.array_equal(f1, f2), family


def test_remeshed_is_a_remeshing_of_the_random_mesh_and_the_random_sphere_is_table2s(targets):
    t = targets["sphere"]
    v, f = mf.family_mesh("random", t, H, seed=5)
    v0, f0 = generate.random_sphere(mf.random_count(t, H), 5)
    np.testing.assert_allclose(v, v0, atol=1e-12)
    assert np.array_equal(f, f0)
    r, _ = mf.family_mesh("remeshed", t, H, seed=5)
    assert r.shape[0] != v.shape[0]  # new vertices


def test_check_family_mesh_refuses_an_inward_mesh(targets):
    v, f = generate.icosphere(1)
    with pytest.raises(ValueError, match="oriented inward"):
        mf.check_family_mesh(v, f[:, [0, 2, 1]], targets["sphere"], where="inside-out")
    with pytest.raises(ValueError, match="single face"):
        mf.check_family_mesh(v, f[1:], targets["sphere"], where="holed")


def test_unknown_names_are_refused(targets):
    with pytest.raises(ValueError, match="family: unknown name 'voronoi'"):
        mf.family_mesh("voronoi", targets["sphere"], H)
    with pytest.raises(ValueError, match="surface: unknown name"):
        mf.make_target("klein_bottle")


def _lattice(n, shear=0.3, stretch=1.7):
    """A planar lattice (a sheared, stretched grid with one diagonal per cell): (V, 3), (F, 3)."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x = (i + shear * j).ravel().astype(float)
    y = (stretch * j).ravel().astype(float)
    v = np.stack([x, y, np.zeros_like(x)], axis=1)
    idx = lambda a, b: (a * n + b).ravel()  # noqa: E731
    a, b = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    f = np.concatenate([np.stack([idx(a, b), idx(a + 1, b), idx(a + 1, b + 1)], axis=1),
                        np.stack([idx(a, b), idx(a + 1, b + 1), idx(a, b + 1)], axis=1)])
    return v, f


def test_parallelogram_criterion_holds_at_every_ring_of_a_lattice():
    v, f = _lattice(12)
    rings = one_rings(v, f)
    assert list(rings) == [6]  # the interior vertices
    m = mm.ring_measures(v, f, 0.1)
    interior = m["valence"] == 6
    assert interior.sum() == 10 * 10
    assert m["parallelogram"][interior].all()  # 100 %
    assert np.nanmax(m["delta"]) < 1e-12  # exactly, to rounding
    # the criterion is affine-invariant: a rotated lattice in 3-D too
    q, _ = np.linalg.qr(np.random.default_rng(0).standard_normal((3, 3)))
    m2 = mm.ring_measures(v @ q.T + 5.0, f, 0.1)
    assert m2["parallelogram"][interior].all()


def test_parallelogram_criterion_fails_on_a_random_mesh():
    v, f = generate.random_sphere(4000, 1)
    m = mm.ring_measures(v, f, 0.1)
    assert m["parallelogram"].mean() < 0.01  # ~0 %
    assert np.nanmedian(m["delta"]) > 0.5


def test_parallelogram_deviation_of_a_lattice_image_falls_like_h():
    # the grid torus is the image of a parameter lattice under a smooth map: delta = O(h)
    d = [np.nanmedian(mm.ring_measures(*generate.grid_torus(10 * k, 4 * k), 0.1)["delta"]) for k in (2, 4, 8)]
    assert 1.7 < d[0] / d[1] < 2.3 and 1.7 < d[1] / d[2] < 2.3


def test_parallelogram_deviation_needs_valence_six_rings():
    with pytest.raises(ValueError, match=r"\(M, 6, 3\)"):
        mm.parallelogram_deviation(np.zeros((2, 5, 3)))


def test_valence_counts_obtuse_share_and_nonpositive_area():
    v, f = generate.icosphere(2)
    m = mm.ring_measures(v, f, 0.1)
    counts = mm.valence_counts(m["valence"])
    assert counts["v5"] == 12 and counts["v6"] == v.shape[0] - 12 and sum(counts.values()) == v.shape[0]
    assert mm.obtuse_share(v, f) == 0.0
    right = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1.0, 1.0, 0.0]])
    assert mm.obtuse_share(right, np.array([[0, 1, 2]])) == 0.0  # a right angle is not obtuse
    flat = np.array([[0.0, 0, 0], [2, 0, 0], [1, 0.2, 0]])  # 157 degrees at the apex
    assert mm.obtuse_share(flat, np.array([[0, 1, 2]])) == 1.0
    assert not mm.nonpositive_area(v, f).any()
