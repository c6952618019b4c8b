"""The Rusinkiewicz (2004) reference plugin (tests/plugins/rusinkiewicz.py): exact on spheres, order 2 at regular
valence-6 vertices on quadratic patches, the issue's number, and what a lone fan does to it."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import curvature
from curvature.sampling import regular_patch, regular_rings, ring_truth

R = pytest.importorskip("tests.plugins.rusinkiewicz")


def test_exact_on_a_sphere_with_the_library_sign():
    v, f = curvature.generate.random_sphere(2000, seed=3)
    k, h = R.rusink_K(v * 2.0, f), R.rusink_H(v * 2.0, f)  # radius 2: K = 1/4, H = +1/2 (outward faces)
    np.testing.assert_allclose(k, 0.25, rtol=1e-9)
    np.testing.assert_allclose(h, 0.5, rtol=1e-9)
    np.testing.assert_allclose(R.rusink_H(v, f[:, ::-1]), -1.0, rtol=1e-9)  # reversed faces: H changes sign


def test_boundary_and_unreferenced_vertices_are_nan():
    v, f, c = regular_patch([[1.0, 0.3, 2.0]], 6, 0.1, rings=2)
    v = np.concatenate([v, [[5.0, 5.0, 5.0]]])
    k = R.rusink_K(v, f)
    st = curvature.vertex_status(v, f)
    assert np.isnan(k[st != 0]).all() and np.isfinite(k[st == 0]).all()


def test_the_issue_number_on_the_regular_patch():
    a = np.array([[1.0, 0.3, 2.0]])
    v, f, c = regular_patch(a, 6, 1e-3)
    assert R.rusink_K(v, f)[c][0] == pytest.approx(7.91, rel=1e-3)
    assert R.rusink_H(v, f)[c][0] == pytest.approx(ring_truth(a)["H"][0], rel=1e-3)


def test_on_a_lone_fan_it_gives_K_over_4_with_one_warning():
    import curvature.evaluate as rings_mod

    rings_mod._fan_warned = False
    r = regular_rings([[1.0, 0.3, 2.0]], 6, 1e-3)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        k = curvature.ring_curvature(r, "tests.plugins.rusinkiewicz:rusink_K")
        curvature.ring_curvature(r, "tests.plugins.rusinkiewicz:rusink_H")
    assert k[0] == pytest.approx(7.91 / 4, rel=1e-3)
    fan = [w for w in seen if "lone fans" in str(w.message)]
    assert len(fan) == 1 and "rusink_K" in str(fan[0].message)


@pytest.mark.parametrize("n", [4, 6])
def test_order_two_at_regular_lattice_vertices_on_quadratic_patches(n):
    a = np.random.default_rng(8).uniform(-10, 10, (50, 3))
    truth = ring_truth(a)
    l1 = 2.0 ** -np.arange(4, 9)
    err = {"K": [], "H": []}
    for eta in l1:
        v, f, c = regular_patch(a, n, eta, rings=3)
        err["K"].append(np.mean(np.abs(R.rusink_K(v, f)[c] - truth["K"])))
        err["H"].append(np.mean(np.abs(R.rusink_H(v, f)[c] - truth["H"])))
    for q, e in err.items():
        order = np.polyfit(np.log(l1[-3:]), np.log(e[-3:]), 1)[0]
        assert 1.8 < order < 2.2, (q, order, e)
