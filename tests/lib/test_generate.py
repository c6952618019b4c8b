"""Test-mesh generators: orientation, size, closedness, exact curvature; the mesh measures of curvature.mesh."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

import curvature
from curvature import generate as mg
from curvature.generate import grid_torus, icosphere, random_sphere
from curvature.mesh import check_closed_manifold, euler_characteristic, vertex_curvature

AXES = (1.0, 1.5, 2.0)


def _signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize("n", [4, 5, 6, 10])
def test_random_sphere_is_oriented_outward_for_every_seed(n):
    """500 seeds: consistent orientation (nothing to flip), closed, outward (positive volume).

    The 500 meshes are checked at once, as the disjoint union of their copies (mesh ``s`` holds vertices
    ``s n .. s n + n - 1``): every check below is per connected component (orient_faces keeps each
    component's majority orientation; the defect and status of a vertex depend on its own component only),
    and a failure names its seeds.
    """
    seeds = np.arange(500)
    meshes = [random_sphere(n, int(seed)) for seed in seeds]
    for _v, f in meshes:
        assert f.shape == (2 * n - 4, 3) and f.dtype == np.int64
    v = np.concatenate([m[0] for m in meshes])
    f = np.concatenate([m[1] + s * n for s, m in enumerate(meshes)])
    seed_of_face, seed_of_vertex = np.repeat(seeds, 2 * n - 4), np.repeat(seeds, n)
    oriented, _ = curvature.orient_faces(curvature.validate_mesh(v, f)[1], len(v))
    flipped = np.unique(seed_of_face[(oriented != f).any(axis=1)])
    assert flipped.size == 0, (n, flipped)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    volume = np.bincount(seed_of_face, np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0)
    assert (volume > 0).all(), (n, seeds[~(volume > 0)])
    # every face's normal points away from the hull's interior (its vertex mean)
    centre = np.stack([m[0].mean(axis=0) for m in meshes])[seed_of_face]
    out = np.einsum("ij,ij->i", np.cross(b - a, c - a), (a + b + c) / 3 - centre)
    assert (out > 0).all(), (n, np.unique(seed_of_face[~(out > 0)]))
    defect, status = curvature.vertex_curvature(v, f, "defect", return_status=True)  # raises if inconsistent
    topo = curvature.VertexStatus.BOUNDARY | curvature.VertexStatus.NON_MANIFOLD
    bad = (status & topo).astype(bool) | ~np.isfinite(defect)
    assert not bad.any(), (n, np.unique(seed_of_vertex[bad]))  # closed, every vertex a disk
    total = np.bincount(seed_of_vertex, defect)
    off = np.abs(total - 4 * np.pi) > 1e-12 * 4 * np.pi  # Gauss-Bonnet, chi = 2 (pytest.approx's rel=1e-12)
    assert not off.any(), (n, seeds[off], total[off])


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
        old = orient_outward(p, f)
        wrong_before += curvature.orient_faces(old, 6)[1] > 0 or _signed_volume(p, old) < 0
    assert wrong_before > 0  # the old method really fails here


# --- random ellipsoids and tori, their exact curvature -------------------------------------------------


def _face_normals(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.cross(b - a, c - a), (a + b + c) / 3.0


@pytest.mark.parametrize("n", [100, 400, 3000])
def test_torus_closed_oriented_manifold(n):
    v, f = mg.random_torus(n, seed=n)
    assert v.shape == (n, 3) and f.shape == (2 * n, 3)  # chi = 0 and closed: F = 2V
    check_closed_manifold(v, f, expected_chi=0)
    assert euler_characteristic(v, f) == 0
    # every edge in exactly two faces, opposite directions
    he = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    assert np.unique(he, axis=0).shape[0] == he.shape[0]
    assert {tuple(e) for e in he} == {tuple(e) for e in he[:, ::-1]}
    # outward: positive enclosed volume (2 pi^2 R r^2 in the limit) ...
    vol = _signed_volume(v, f) / (2 * np.pi**2 * 1.0 * 0.4**2)
    assert 0.5 < vol < 1.1 and (n < 1000 or abs(vol - 1) < 0.02)
    # ... and every face normal points away from the core circle
    nrm, cen = _face_normals(v, f)
    core = cen.copy()
    core[:, 2] = 0.0
    core[:, :2] /= np.linalg.norm(core[:, :2], axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", nrm, cen - core) > 0)
    # vertices on the torus
    R, r = 1.0, 0.4
    assert np.allclose((np.hypot(v[:, 0], v[:, 1]) - R) ** 2 + v[:, 2] ** 2, r * r, atol=1e-14)


def test_ellipsoid_mesh():
    v, f = mg.random_ellipsoid(2000, seed=3, axes=AXES)
    check_closed_manifold(v, f, expected_chi=2)
    assert np.allclose(((v / np.array(AXES)) ** 2).sum(axis=1), 1.0, atol=1e-14)
    nrm, cen = _face_normals(v, f)
    assert np.all(np.einsum("ij,ij->i", nrm, cen) > 0)
    assert _signed_volume(v, f) == pytest.approx(4 / 3 * np.pi * np.prod(AXES), rel=1e-2)


def test_check_closed_manifold_rejects():
    v, f = mg.random_torus(100, seed=1)
    with pytest.raises(ValueError, match="single face"):
        check_closed_manifold(v, f[1:])
    g = f.copy()
    g[0] = g[0, [0, 2, 1]]
    with pytest.raises(ValueError, match="inconsistent orientation|single face"):
        check_closed_manifold(v, g)
    with pytest.raises(ValueError, match="Euler characteristic 0, expected 2"):
        check_closed_manifold(v, f, expected_chi=2)


def _ks_distance(x, cdf):
    """Kolmogorov-Smirnov distance ``sup |F_N - F|`` of the sample `x` (N,) to the continuous CDF `cdf`."""
    f = cdf(np.sort(x))
    k = np.arange(1, len(x) + 1) / len(x)
    return float(max((k - f).max(), (f - (k - 1 / len(x))).max()))


def test_area_uniform_torus_sampling():
    """The tube angle v of the vertices follows the area density (R + r cos v) / (2 pi R), or is uniform.

    N = 5000 (the periodic triangulation costs superlinearly: 20000 took ~1.5 s per torus).  The fraction
    with cos v > 0, 1/2 + r / (pi R) (area) or 1/2, is checked to 4.4 binomial standard errors
    sqrt(p (1 - p) / N) (0.030 and 0.031 here; the former 0.015 at N = 20000 was 4.4 of them).  The whole
    distribution of v, and the uniform u, by the Kolmogorov-Smirnov distance D: by the Dvoretzky-Kiefer-Wolfowitz
    inequality P(D > eps) <= 2 exp(-2 N eps^2) = 1e-3 for eps = 0.028; the other sampler's CDF (at distance
    up to r / (2 pi R) = 0.064 from this one's) is rejected by the same test.
    """
    n, R, r = 5000, 1.0, 0.4
    eps = np.sqrt(np.log(2 / 1e-3) / (2 * n))
    area_cdf = lambda x: (x + r / R * np.sin(x)) / (2 * np.pi)  # noqa: E731
    uniform_cdf = lambda x: x / (2 * np.pi)  # noqa: E731
    for area_uniform, p, cdf, other in ((True, 0.5 + r / (np.pi * R), area_cdf, uniform_cdf),
                                        (False, 0.5, uniform_cdf, area_cdf)):
        v, _ = mg.random_torus(n, seed=11, area_uniform=area_uniform)
        uu, vv = mg.torus_uv(v)
        frac = np.mean(np.cos(vv) > 0)
        assert abs(frac - p) < 4.4 * np.sqrt(p * (1 - p) / n), (area_uniform, frac, p)
        d, d_u, d_other = _ks_distance(vv, cdf), _ks_distance(uu, uniform_cdf), _ks_distance(vv, other)
        assert d < eps and d_u < eps and d_other > eps, (area_uniform, d, d_u, d_other, eps)


def test_conformal_coordinate():
    for x in (0.3, 2.0, 3.5, 6.0):
        ref = quad(lambda t: 0.4 / (1.0 + 0.4 * np.cos(t)), 0.0, x)[0]
        assert mg.torus_conformal_w(np.array([x]))[0] == pytest.approx(ref, rel=1e-12)


def _fundamental_forms_K_H(F, s, t, h=1e-4):
    """K and |H| of a parametrised surface by central differences (independent of the closed forms)."""
    Fs = (F(s + h, t) - F(s - h, t)) / (2 * h)
    Ft = (F(s, t + h) - F(s, t - h)) / (2 * h)
    Fss = (F(s + h, t) - 2 * F(s, t) + F(s - h, t)) / h**2
    Ftt = (F(s, t + h) - 2 * F(s, t) + F(s, t - h)) / h**2
    Fst = (F(s + h, t + h) - F(s + h, t - h) - F(s - h, t + h) + F(s - h, t - h)) / (4 * h * h)
    n = np.cross(Fs, Ft)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    E, Fm, G = (Fs * Fs).sum(-1), (Fs * Ft).sum(-1), (Ft * Ft).sum(-1)
    L, M, N = (Fss * n).sum(-1), (Fst * n).sum(-1), (Ftt * n).sum(-1)
    K = (L * N - M * M) / (E * G - Fm * Fm)
    H = (E * N - 2 * Fm * M + G * L) / (2 * (E * G - Fm * Fm))
    return K, np.abs(H)


def test_analytic_curvatures_match_fundamental_forms():
    rng = np.random.default_rng(0)
    s, t = rng.uniform(0.3, 2.8, 20), rng.uniform(0, 2 * np.pi, 20)
    a, b, c = AXES

    def ell(s, t):
        return np.stack([a * np.sin(s) * np.cos(t), b * np.sin(s) * np.sin(t), c * np.cos(s)], axis=-1)

    K, H = mg.ellipsoid_curvature(ell(s, t), AXES)
    Kf, Hf = _fundamental_forms_K_H(ell, s, t)
    np.testing.assert_allclose(K, Kf, rtol=1e-5)
    np.testing.assert_allclose(H, Hf, rtol=1e-5)
    assert np.all(H > 0)

    u, w = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0, 2 * np.pi, 20)
    K, H = mg.torus_curvature(mg.torus_point(u, w))
    Kf, Hf = _fundamental_forms_K_H(lambda x, y: mg.torus_point(x, y), u, w)
    np.testing.assert_allclose(K, Kf, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(np.abs(H), Hf, rtol=1e-5)
    # sphere limit of the ellipsoid formula
    K1, H1 = mg.ellipsoid_curvature(ell(s, t) / np.array(AXES), (1.0, 1.0, 1.0))
    np.testing.assert_allclose(K1, 1.0, rtol=1e-14)
    np.testing.assert_allclose(H1, 1.0, rtol=1e-14)


@pytest.mark.parametrize("surface, chi", [("ellipsoid", 2), ("torus", 0)])
def test_gauss_bonnet(surface, chi):
    if surface == "ellipsoid":
        v, f = mg.random_ellipsoid(8000, seed=5, axes=AXES)
        K, _ = mg.ellipsoid_curvature(v, AXES)
    else:
        v, f = mg.random_torus(8000, seed=5)
        K, _ = mg.torus_curvature(v)
    vals = vertex_curvature(v, f, ["defect", "area_voronoi", "area_mixed"])
    # angle defects: exactly 2 pi chi (to rounding)
    assert abs(vals["defect"].sum() - 2 * np.pi * chi) < 1e-9
    # the analytic K integrated with the Voronoi areas: 2 pi chi up to discretisation
    assert abs((K * vals["area_voronoi"]).sum() - 2 * np.pi * chi) < 0.02 * 4 * np.pi
    # the Voronoi areas tile the surface (ellipsoid area 4 pi * 1.5173... is not needed: compare with the mixed areas)
    assert vals["area_voronoi"].sum() == pytest.approx(vals["area_mixed"].sum(), rel=1e-2)


# --- the torus generator's bounds (check_torus) ---------------------------------------------------------------


@pytest.mark.parametrize(
    "n, R, r, match",
    [
        (500, 1e3, 0.4,
         r"random_torus: R: R/r = 2500 needs N >= 40 sqrt\(\(R/r\)\^2 - 1\) = 100000 vertices, got N = 500"),
        (500, 1e300, 0.4, r"random_torus: R: must be in \[1e-100, 1e\+100\]"),
        (500, 1.0, 1e-101, r"random_torus: r: must be in \[1e-100, 1e\+100\]"),
        (500, 1.4, 1.0, r"random_torus: R: R/r = 1.4 is below 1.5"),
        (500, 1.0, 1.0, r"random_torus: r: must be < R"),
        (500, np.inf, 1.0, r"random_torus: R: must be a positive finite number"),
        (500, 1.0, -0.4, r"random_torus: r: must be a positive finite number"),
        (236, 6.0, 1.0, r"needs N >= 40 sqrt\(\(R/r\)\^2 - 1\) = 237 vertices, got N = 236"),
    ],
)
def test_random_torus_refuses_ill_conditioned_radii_up_front(n, R, r, match):
    with pytest.raises(ValueError, match=match):
        mg.random_torus(n, 0, R=R, r=r)


@pytest.mark.slow  # 60 tori at the bounds (the refusals just beyond them: the test above)
def test_random_torus_at_its_bounds_is_a_closed_torus():
    """At the edge of the bounds (R/r = 1.5; N = 40 sqrt((R/r)^2 - 1)) every draw is a closed torus."""
    for R, r, n in ((1.5, 1.0, 100), (6.0, 1.0, 237), (20.0, 1.0, 799)):  # 40 sqrt(20^2 - 1) = 799.0
        mg.check_torus(n, R, r)
        for seed in range(10):
            for au in (True, False):
                v, f = mg.random_torus(n, seed, R=R, r=r, area_uniform=au)
                assert f.shape == (2 * n, 3)
                check_closed_manifold(v, f, expected_chi=0)


def test_random_torus_does_not_depend_on_the_scale():
    """The bounds on the magnitudes are about squaring the radii, not the mesh: an exact rescaling rescales it."""
    v, f = mg.random_torus(300, 4)
    s = 2.0**300
    vs, fs = mg.random_torus(300, 4, R=s, r=0.4 * s)
    assert np.array_equal(fs, f) and np.array_equal(vs, v * s)
    K, H = mg.torus_curvature(vs, s, 0.4 * s)
    np.testing.assert_allclose(K * s * s, mg.torus_curvature(v)[0], rtol=1e-12)


def test_area_uniform_ellipsoid_never_hangs_on_huge_or_tiny_axes():
    """The rejection weight |s / axes| / max(1 / axes) underflowed to 0 at axes 1e300: nothing was ever accepted."""
    for scale in (1e-300, 1e300):
        v, f = mg.random_ellipsoid(100, 0, axes=(scale, 1.5 * scale, 2 * scale))
        assert v.shape == (100, 3) and f.shape == (196, 3) and np.isfinite(v).all()
        ref, ref_f = mg.random_ellipsoid(100, 0, axes=(1.0, 1.5, 2.0))
        np.testing.assert_array_equal(f, ref_f)  # the weight is scale-free: the same draws, the same mesh
