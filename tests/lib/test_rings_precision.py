"""Floating-point accuracy of the angular defect at small eta.

``2 pi - sum gamma_i`` subtracts two numbers near 2 pi, so in float64 its
absolute error cannot be expected below about ``eps * 2 pi`` (the cancellation
bound), while the defect itself shrinks like ``K eta^2``.  These tests check
that the implementation stays within a small multiple of that bound over
``eta = 2^-1 ... 2^-16`` against an independent 50-digit mpmath evaluation of
the *same float64 input coordinates* (so only the arithmetic is compared, not
the construction).  The worst ratio measured when this test was written was
about 1.3; the bound asserted is C = 4.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from curvature import ring_curvature

EPS = np.finfo(float).eps
C = 4.0
ETAS = 2.0 ** -np.arange(1, 17)


def regular_quadratic_ring(a, n, eta):
    """The paper's Section-7 regular vertex of f_a = a20 x^2 + a11 x y + a02 y^2, all |p_k| = eta."""
    a20, a11, a02 = a
    t = 2 * np.pi * np.arange(n) / n
    c, s = np.cos(t), np.sin(t)
    e = a20 * c * c + a11 * c * s + a02 * s * s
    lk = np.sqrt(2 * eta**2 / (1 + np.sqrt(1 + 4 * e * e * eta**2)))  # l^2 + e^2 l^4 = eta^2, stably
    x, y = lk * c, lk * s
    return np.column_stack([x, y, a20 * x * x + a11 * x * y + a02 * y * y])


def sphere_ring(n, eta, R, rng):
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / n
    a = eta * rng.uniform(0.7, 1.3, n) / R
    p = np.column_stack([R * np.sin(a) * np.cos(t), R * np.sin(a) * np.sin(t), R * np.cos(a)])
    return p - [0.0, 0.0, R]


def mp_defect(ring):
    """2 pi - sum atan2(|u x v|, u . v) at 50 digits, on the exact values of the float64 coordinates."""
    with mpmath.workdps(50):
        P = [[mpmath.mpf(float(c)) for c in p] for p in ring]
        total = mpmath.mpf(0)
        for i in range(len(P)):
            u, v = P[i], P[(i + 1) % len(P)]
            cr = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            total += mpmath.atan2(mpmath.sqrt(sum(c * c for c in cr)), sum(a * b for a, b in zip(u, v)))
        return 2 * mpmath.pi - total


def _check(rings):
    got = ring_curvature(rings, "defect")
    for ring, d in zip(rings, got):
        ref = mp_defect(ring)
        err = abs(mpmath.mpf(float(d)) - ref)
        assert err <= C * EPS * 2 * np.pi, (float(err) / (EPS * 2 * np.pi), float(ref))
    return got


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8, 12])
def test_defect_within_cancellation_bound_on_regular_quadratic_rings(n):
    rng = np.random.default_rng(n)
    for a in rng.uniform(-1, 1, (3, 3)):
        rings = np.stack([regular_quadratic_ring(a, n, eta) for eta in ETAS])
        d = _check(rings)
        # the defect really is small there, so its *relative* error is what the bound allows
        assert abs(d[-1]) < 1e-8


@pytest.mark.parametrize("n", [4, 6, 9])
def test_defect_within_cancellation_bound_on_sphere_rings(n):
    rng = np.random.default_rng(100 + n)
    rings = np.stack([sphere_ring(n, eta, 1.5, rng) for eta in ETAS])
    d = _check(rings)
    # and the value is right: on a sphere the defect is S_p / R^2 + O(eta^4) > 0
    assert np.all(d > 0)


def test_g2_relative_error_is_the_cancellation_bound_over_the_defect():
    """Propagated to G2 = defect / S_p: relative error <= C eps 2 pi / |defect| + a few eps."""
    a = (0.7, -0.3, 0.4)
    rings = np.stack([regular_quadratic_ring(a, 6, eta) for eta in ETAS])
    got = ring_curvature(rings, ["G2", "defect"])
    for ring, g2, _d in zip(rings, got["G2"], got["defect"]):
        with mpmath.workdps(50):
            ref_d = mp_defect(ring)
            P = [[mpmath.mpf(float(c)) for c in p] for p in ring]
            n = len(P)
            s_p = mpmath.mpf(0)
            for i in range(n):
                u, v = P[i], P[(i + 1) % n]
                nu, nv = mpmath.sqrt(sum(c * c for c in u)), mpmath.sqrt(sum(c * c for c in v))
                dot = sum(x * y for x, y in zip(u, v))
                cr = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
                sin, cos = mpmath.sqrt(sum(c * c for c in cr)) / (nu * nv), dot / (nu * nv)
                s_p += (nu * nv - cos / 2 * (nu**2 + nv**2)) / (4 * sin)
            ref = ref_d / s_p
        rel = abs((mpmath.mpf(float(g2)) - ref) / ref)
        assert rel <= C * EPS * 2 * np.pi / abs(float(ref_d)) + 16 * EPS


@pytest.mark.parametrize("delta", [1e-3, 1e-5, 1e-7, 1e-9])
def test_defect_accurate_with_a_sliver_triangle(delta):
    """A corner angle ``delta`` near 0 (and its neighbour near pi/2 + ...): atan2 keeps full accuracy
    where ``arccos(u.v / |u||v|)`` would lose ``eps / delta``."""
    rng = np.random.default_rng(7)
    rings = []
    for eta in (1.0, 2.0**-6, 2.0**-12):
        t = np.array([0.0, delta, 0.5 * np.pi, np.pi, 1.5 * np.pi])
        r = eta * rng.uniform(0.8, 1.2, 5)
        rings.append(np.column_stack([r * np.cos(t), r * np.sin(t), 0.3 * (r**2) * rng.standard_normal(5)]))
    _check(np.stack(rings))
