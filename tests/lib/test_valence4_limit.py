"""Borrelli et al.'s valence-4 result: defect / S_p -> K + (k1 - k2)^2 sin^2(2 psi) / 4 at a regular valence 4."""

import numpy as np
import pytest

import curvature
from curvature.sampling import borrelli_valence4, patch_curvature, regular_rings


def _rotated(coeffs, alpha):
    """Coefficients of f(R(alpha) (u, v)): the patch seen from a frame rotated by `alpha` (its u axis at `alpha`)."""
    a20, a11, a02 = np.asarray(coeffs, dtype=float).T
    q = np.array([[a20, a11 / 2], [a11 / 2, a02]]).transpose(2, 0, 1)  # (M, 2, 2)
    c, s = np.cos(alpha), np.sin(alpha)
    r = np.array([[c, -s], [s, c]])
    qr = r.T @ q @ r
    return np.stack([qr[:, 0, 0], 2 * qr[:, 0, 1], qr[:, 1, 1]], axis=1)


def test_closed_form_in_principal_terms():
    a = np.random.default_rng(0).uniform(-3, 3, size=(500, 3))
    alpha = np.random.default_rng(1).uniform(0, np.pi, size=500)
    pc = patch_curvature(a)
    phi = 0.5 * np.arctan2(a[:, 1], a[:, 0] - a[:, 2])  # a principal direction
    expect = pc["K"] + (pc["k_max"] - pc["k_min"]) ** 2 * np.sin(2 * (phi - alpha)) ** 2 / 4
    np.testing.assert_allclose(borrelli_valence4(a, alpha), expect, rtol=1e-12, atol=1e-12)
    # Aligned rings see K; at 45 degrees the defect sees H^2; the axis-aligned ring of Section 7 K + a11^2.
    np.testing.assert_allclose(borrelli_valence4(a, phi), pc["K"], rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(borrelli_valence4(a, phi + np.pi / 4), pc["H"] ** 2, rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(borrelli_valence4(a, 0.0), pc["K"] + a[:, 1] ** 2, rtol=1e-12, atol=1e-11)


@pytest.mark.parametrize("alpha", [0.0, 0.3, np.pi / 4, 1.2])
def test_measured_defect_over_sp_matches_to_1e_3(alpha):
    a = np.random.default_rng(7).uniform(-1, 1, size=(400, 3))
    rings = regular_rings(_rotated(a, alpha), 4, 2.0**-10)  # the ring's axes at alpha in the patch's frame
    g2 = curvature.ring_curvature(rings, "G2")
    lim = borrelli_valence4(a, alpha)
    big = np.abs(lim) > 0.05  # relative comparison away from a zero limit
    assert big.mean() > 0.8
    assert np.max(np.abs(g2[big] - lim[big]) / np.abs(lim[big])) < 1e-3
    assert np.max(np.abs(g2 - lim)) < 1e-4


def test_section6_counterexample_limit():
    # z = x^2 + c x y + y^2, axis-aligned ring: principal directions at 45 degrees, limit K + c^2 = 4 for every c.
    c = np.linspace(-3, 3, 13)
    np.testing.assert_allclose(borrelli_valence4(np.c_[np.ones_like(c), c, np.ones_like(c)]), 4.0, rtol=1e-14)
