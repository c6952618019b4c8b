"""Convergence (and non-convergence) of the schemes, with observed orders.

Regular vertices (Definition 3.1, built as in Section 7): ``q_k = l_k (cos t_k,
sin t_k)``, ``t_k = 2 pi (k - 1) / n``, ``p_k = (q_k, f_a(q_k))`` with
``f_a = a20 x^2 + a11 x y + a02 y^2`` and every ``|p_k| = eta``.  At the
origin ``K = 4 a20 a02 - a11^2`` and ``H = a20 + a02``.

Observed orders (fits of log err against log eta over eta = 2^-4 .. 2^-10):
G5 at n = 5..8, G1/G2 at n = 6 and H1 at every n converge with order **2**,
not 1 as Table 1 of the paper reports: f_a is even, ``f(-q) = f(q)``, so the
ring for ``-eta`` is the ring for ``eta`` turned by pi about the normal; every
scheme is invariant under that rotation, so its error is an even function of
eta and the O(eta) term vanishes.  (Surfaces with cubic terms show order 1;
that is an experiment, not a unit test.)  The tests assert order >= 1.8.

Theorem 4.1 (valence 6, parallelogram criterion, general smooth graph with a
tilt and cubic/quartic terms): G1 and G3 have order 2 (measured 2.00).
"""

from __future__ import annotations

import numpy as np
import pytest

from curvature import RingGeometry, ring_curvature

ETAS = 2.0 ** -np.arange(4, 11)
# fixed, clearly non-umbilic quadratic patches: (k1 - k2)^2 / 4 = H^2 - K >= 0.05
A_COEFFS = [(0.35, -0.57, -0.38), (0.60, 0.99, -0.72), (-0.84, -0.64, -0.28), (-0.66, 0.18, 0.23)]


def regular_ring(a, n, eta):
    """Regular vertex of f_a with all |p_k| = eta: l^2 + e^2 l^4 = eta^2 solved stably."""
    a20, a11, a02 = a
    t = 2 * np.pi * np.arange(n) / n
    c, s = np.cos(t), np.sin(t)
    e = a20 * c * c + a11 * c * s + a02 * s * s  # f_a(cos t, sin t)
    lk = np.sqrt(2 * eta**2 / (1 + np.sqrt(1 + 4 * e * e * eta**2)))
    x, y = lk * c, lk * s
    return np.column_stack([x, y, a20 * x * x + a11 * x * y + a02 * y * y])


def regular_rings(a, n, etas=ETAS):
    return np.stack([regular_ring(a, n, eta) for eta in etas])


def observed_order(etas, err):
    """Least-squares slope of log(err) against log(eta)."""
    return np.polyfit(np.log(etas), np.log(err), 1)[0]


def curvatures(a):
    a20, a11, a02 = a
    return 4 * a20 * a02 - a11**2, a20 + a02  # K, H (signed)


def borrelli_limits(a, n):
    """Limits of G1 and G2 at the regular vertex, from the expansion quoted in Sec. 5:
    defect = A' K + B' (k1^2 + k2^2) + o(eta^2), S_p = S_p' + O(eta^4), A(p) -> n/2 sin(theta) eta^2."""
    K, H = curvatures(a)
    th = 2 * np.pi / n
    A1 = (2 * n - n * np.cos(2 * th) - n * np.cos(th)) / (16 * np.sin(th))
    B1 = (n + n / 2 * np.cos(2 * th) - 1.5 * n * np.cos(th)) / (16 * np.sin(th))
    S1 = n / (4 * np.sin(th)) * (1 - np.cos(th))
    defect = A1 * K + B1 * (4 * H * H - 2 * K)
    return 3 * defect / (n / 2 * np.sin(th)), defect / S1


def test_coefficients_are_non_umbilic():
    for a in A_COEFFS:
        K, H = curvatures(a)
        assert H * H - K >= 0.05


@pytest.mark.parametrize("n", [5, 6, 7, 8])
def test_g5_converges_with_order_two_at_regular_vertices(n):
    for a in A_COEFFS:
        K, _ = curvatures(a)
        err = np.abs(ring_curvature(regular_rings(a, n), "G5") - K)
        assert err[-1] < 1e-4
        assert observed_order(ETAS, err) >= 1.8, (a, observed_order(ETAS, err))


def test_valence_six_g1_g2_g3_g4_converge_with_order_two():
    for a in A_COEFFS:
        K, _ = curvatures(a)
        g = ring_curvature(regular_rings(a, 6), ["G1", "G2", "G3", "G4"])
        for k, v in g.items():
            err = np.abs(v - K)
            assert err[-1] < 1e-4 and observed_order(ETAS, err) >= 1.8, k


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
def test_h1_converges_to_abs_h_with_order_two(n):
    for a in A_COEFFS:
        _, H = curvatures(a)
        err = np.abs(ring_curvature(regular_rings(a, n), "H1") - abs(H))
        assert err[-1] < 1e-4 and observed_order(ETAS, err) >= 1.8


@pytest.mark.parametrize("n", [3, 5, 7, 8])
def test_g1_g2_do_not_converge_off_valence_six_and_reach_the_predicted_limit(n):
    for a in A_COEFFS:
        K, _ = curvatures(a)
        g = ring_curvature(regular_rings(a, n), ["G1", "G2"])
        lim1, lim2 = borrelli_limits(a, n)
        for k, lim in (("G1", lim1), ("G2", lim2)):
            err = np.abs(g[k] - K)
            assert err[-1] > 5e-3 and err[-1] > 0.9 * err[-3], (k, a)  # bounded away from 0
            gap = np.abs(g[k] - lim)  # ... because the limit is another number, reached at order 2
            assert gap[-1] < 1e-4 and observed_order(ETAS, gap) >= 1.8, (k, a)


def test_valence_four_nothing_converges_and_g5_reduces_to_g2():
    """Section 6: the axis-aligned valence-4 ring does not see a11, so no scheme converges.

    Here ``sum_i cos(4 phi_i + 2 theta) = -4`` instead of 0, so the paper's ``A'`` does not hold:
    ``A = S_p + O(eta^4)``, and G5 = G2 + O(eta^2).  Both tend to ``4 a20 a02 = K + a11^2``."""
    for a in A_COEFFS:
        K, _ = curvatures(a)
        g = ring_curvature(regular_rings(a, 4), ["G1", "G2", "G5"])
        assert np.all(np.abs(g["G2"] - K)[-3:] > 0.5 * a[1] ** 2)
        gap = np.abs(g["G2"] - 4 * a[0] * a[2])
        assert gap[-1] < 1e-4 and observed_order(ETAS, gap) >= 1.8
        d52 = np.abs(g["G5"] - g["G2"])
        assert d52[-1] < 1e-4 and observed_order(ETAS, d52) >= 1.8


def test_valence_three_g5_denominator_vanishes_and_g5_fails():
    """At n = 3, ``2A' - S_p' = A' - 2B' = 0`` (Sec. 5): 2A - S_p is O(eta^2) relative to S_p."""
    for a in A_COEFFS:
        K, _ = curvatures(a)
        rings = regular_rings(a, 3)
        geo = RingGeometry(rings)
        rel = np.abs(2 * geo.area_g5 - geo.module) / geo.module
        assert rel[-1] < 1e-4 and observed_order(ETAS, rel) >= 1.8
        err = np.abs(ring_curvature(rings, "G5") - K)
        assert err.min() > 1e-2


# --- Theorem 4.1: valence 6 under the parallelogram criterion ----------------------


def _graph(seed):
    """f = linear + quadratic + cubic + quartic with seeded coefficients; exact K at the origin."""
    c = np.random.default_rng(seed).uniform(-1, 1, 12)

    def f(x, y):
        return (
            c[0] * x + c[1] * y
            + c[2] * x * x + c[3] * x * y + c[4] * y * y
            + c[5] * x**3 + c[6] * x * x * y + c[7] * x * y * y + c[8] * y**3
            + c[9] * x**4 + c[10] * x * x * y * y + c[11] * y**4
        )  # fmt: skip

    fx, fy, fxx, fxy, fyy = c[0], c[1], 2 * c[2], c[3], 2 * c[4]
    return f, (fxx * fyy - fxy**2) / (1 + fx * fx + fy * fy) ** 2


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_theorem_4_1_g1_g3_quadratic_under_parallelogram_criterion(seed):
    f, K = _graph(seed)
    rng = np.random.default_rng(100 + seed)
    a, th = rng.uniform(0.6, 1.6), rng.uniform(0.6, 2.5)
    u1, u2 = np.array([1.0, 0.0]), a * np.array([np.cos(th), np.sin(th)])
    U = np.array([u1, u2, u2 - u1, -u1, -u2, u1 - u2])  # u_j = u_{j-1} + u_{j+1}
    assert np.allclose(U, np.roll(U, 1, axis=0) + np.roll(U, -1, axis=0))
    rs = 2.0 ** -np.arange(4, 11)
    rings = np.stack([np.column_stack([r * U, f(r * U[:, 0], r * U[:, 1]) - f(0.0, 0.0)]) for r in rs])
    g = ring_curvature(rings, ["G1", "G3", "G5"])
    for k in ("G1", "G3"):
        err = np.abs(g[k] - K)
        assert err[-1] < 1e-4 and observed_order(rs, err) >= 1.8, k
    # G5 is built for regular vertices and umbilics; on these (irregular) rings it does not converge.
    assert np.abs(g["G5"] - K)[-1] > 1e-3
