"""curvature.implicit: Goldman's K and H against the parametric truths, and the Newton closest-point projection."""

import numpy as np
import pytest

from curvature import generate, implicit


def _random_directions(n, seed):
    x = np.random.default_rng(seed).standard_normal((n, 3))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def test_sphere_curvature_is_exact():
    for rho in (0.5, 1.0, 3.0):
        s = implicit.sphere(rho)
        K, H = s.curvature(rho * _random_directions(500, 1))
        np.testing.assert_allclose(K, 1.0 / rho**2, rtol=1e-13)
        np.testing.assert_allclose(H, 1.0 / rho, rtol=1e-13)  # library convention: positive, outward normal


def test_ellipsoid_curvature_matches_the_parametric_one():
    axes = (1.0, 1.5, 2.0)
    v, _ = generate.random_ellipsoid(2000, 3, axes=axes)
    K, H = implicit.ellipsoid(axes).curvature(v)
    K0, H0 = generate.ellipsoid_curvature(v, axes)
    np.testing.assert_allclose(K, K0, rtol=1e-12)
    np.testing.assert_allclose(H, H0, rtol=1e-12)


def test_torus_curvature_matches_the_parametric_one_on_both_signs_of_K():
    R, r = 1.0, 0.4
    v, _ = generate.random_torus(2000, 5, R=R, r=r)
    K, H = implicit.torus(R, r).curvature(v)
    K0, H0 = generate.torus_curvature(v, R, r)
    assert (K0 < 0).any() and (K0 > 0).any()
    np.testing.assert_allclose(K, K0, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(H, H0, rtol=1e-11)


def test_wobbly_torus_reduces_to_the_torus_at_zero_amplitude_and_has_no_symmetry():
    v, _ = generate.random_torus(500, 2)
    flat = implicit.wobbly_torus(amplitude=0.0)
    np.testing.assert_allclose(flat.curvature(v)[0], generate.torus_curvature(v)[0], rtol=1e-11, atol=1e-12)
    s = implicit.wobbly_torus()
    x, _ = s.project(v)
    # no reflection in a coordinate plane and no half-turn about an axis maps the surface to itself
    for m in (np.diag([-1, 1, 1]), np.diag([1, -1, 1]), np.diag([1, 1, -1]), np.diag([-1, -1, 1]),
              np.diag([1, -1, -1]), np.diag([-1, 1, -1]), -np.eye(3)):
        assert np.abs(s.value(x @ m.T)).max() > 1e-2


def test_goldman_derivatives_against_finite_differences():
    s = implicit.wobbly_torus()
    x = np.random.default_rng(4).uniform(-1.2, 1.2, (50, 3))
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        np.testing.assert_allclose((s.value(x + e) - s.value(x - e)) / (2 * h), s.gradient(x)[:, k],
                                   rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose((s.gradient(x + e) - s.gradient(x - e)) / (2 * h), s.hessian(x)[:, :, k],
                                   rtol=1e-6, atol=1e-5)


def test_projection_finds_the_closest_point_within_its_tolerance():
    s = implicit.ellipsoid((1.0, 1.5, 2.0))
    v, _ = generate.random_ellipsoid(300, 8)
    n = s.normal(v)
    d = np.random.default_rng(9).uniform(-0.05, 0.05, v.shape[0])
    p = v + d[:, None] * n  # offset along the normal: the closest point is v itself (within the reach)
    foot, dist = s.project(p)
    np.testing.assert_allclose(foot, v, atol=1e-10)
    np.testing.assert_allclose(dist, np.abs(d), atol=1e-10)
    assert (np.abs(s.value(foot)) / np.linalg.norm(s.gradient(foot), axis=1)).max() <= implicit.PROJECTION_TOL * s.scale
    # the sphere: the closest point is p / |p|
    q = 1.1 * _random_directions(100, 3)
    foot, dist = implicit.sphere().project(q)
    np.testing.assert_allclose(foot, q / 1.1, atol=1e-12)
    np.testing.assert_allclose(dist, 0.1, atol=1e-12)


def test_projection_refuses_non_finite_points_with_one_line():
    with pytest.raises(ValueError, match=r"sphere: project: point 1 is not finite"):
        implicit.sphere().project([[1.0, 0, 0], [np.nan, 0, 0]])


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="radius"):
        implicit.sphere(-1.0)
    with pytest.raises(ValueError, match="axes"):
        implicit.ellipsoid((1.0, 2.0))
    with pytest.raises(ValueError, match="R > r > 0"):
        implicit.torus(0.4, 1.0)
    with pytest.raises(ValueError, match="amplitude"):
        implicit.wobbly_torus(amplitude=2.0)
