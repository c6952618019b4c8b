"""Regular vertices of Section 7 (curvature.sampling)."""

import numpy as np
import pytest

from curvature.sampling import borrelli_coefficients, patch_curvature, regular_rings


def _lk_as_printed(coeffs, n, l1):
    """eq:lk exactly as printed: l_k from l_{k-1} (only valid when every e_k != 0)."""
    theta = 2 * np.pi * np.arange(n) / n
    a20, a11, a02 = (np.asarray(coeffs, float)[:, i : i + 1] for i in range(3))
    e = a20 * np.cos(theta) ** 2 + a11 * np.cos(theta) * np.sin(theta) + a02 * np.sin(theta) ** 2
    lk = np.empty_like(e)
    lk[:, 0] = l1
    for k in range(1, n):
        prev = lk[:, k - 1] ** 2 + lk[:, k - 1] ** 4 * e[:, k - 1] ** 2
        lk[:, k] = np.sqrt((np.sqrt(1 + 4 * e[:, k] ** 2 * prev) - 1) / (2 * e[:, k] ** 2))
    return lk


def _rel_spread(rings):
    eta = np.linalg.norm(rings, axis=-1)
    return np.max(np.abs(eta / eta[:, :1] - 1.0))


RNG = np.random.default_rng(12345)
COEFFS = np.vstack([RNG.uniform(-10, 10, (50, 3)), [[0, 1, 0], [1, 0, -1], [0, 0, 0], [3, 0, 3]]])
CUBIC = RNG.uniform(-10, 10, (COEFFS.shape[0], 4))


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8, 10])
@pytest.mark.parametrize("l1", [2.0**-3, 2.0**-12, 2.0**-20])
@pytest.mark.parametrize("with_cubic", [False, True])
def test_equal_edge_lengths(n, l1, with_cubic):
    rings = regular_rings(COEFFS, n, l1, cubic=CUBIC if with_cubic else None)
    assert rings.shape == (COEFFS.shape[0], n, 3)
    assert _rel_spread(rings) < 1e-14
    assert np.all(rings[:, 0, 0] == l1)  # l_1 is given exactly


def test_zero_e_k_on_axes():
    # f = x y vanishes on the axes: e_k = 0 there (eq:lk as printed is 0/0)
    a = np.array([[0.0, 1.0, 0.0]])
    for n in (4, 8):
        for l1 in (2.0**-3, 2.0**-20):
            rings = regular_rings(a, n, l1)
            assert np.all(np.isfinite(rings))
            assert _rel_spread(rings) < 1e-14
            # on the axes the point stays in the plane and l_k = eta
            assert abs(rings[0, n // 4, 2]) < 1e-15 * l1**2  # cos(pi/2) is not exactly 0 in floating point
            np.testing.assert_allclose(np.hypot(rings[0, n // 4, 0], rings[0, n // 4, 1]), np.linalg.norm(rings[0, 0]),
                                       rtol=1e-15)
            rings_c = regular_rings(a, n, l1, cubic=np.array([[0.0, 2.0, -3.0, 0.0]]))
            assert _rel_spread(rings_c) < 1e-14


@pytest.mark.parametrize("n", [3, 4, 5, 7])
def test_projected_angles_are_two_pi_over_n(n):
    rings = regular_rings(COEFFS, n, 2.0**-5, cubic=CUBIC)
    q = rings[..., :2]
    qn = np.roll(q, -1, axis=1)
    cross = q[..., 0] * qn[..., 1] - q[..., 1] * qn[..., 0]
    dot = (q * qn).sum(-1)
    beta = np.arctan2(np.abs(cross), dot)
    np.testing.assert_allclose(beta, 2 * np.pi / n, rtol=0, atol=4e-15)
    assert np.all(cross > 0)  # counter-clockwise


def test_points_lie_on_the_surface():
    rings = regular_rings(COEFFS, 7, 0.1, cubic=CUBIC)
    x, y, z = rings[..., 0], rings[..., 1], rings[..., 2]
    a, c = COEFFS[:, :, None], CUBIC[:, :, None]
    f = (a[:, 0] * x**2 + a[:, 1] * x * y + a[:, 2] * y**2
         + c[:, 0] * x**3 + c[:, 1] * x**2 * y + c[:, 2] * x * y**2 + c[:, 3] * y**3)
    np.testing.assert_allclose(z, f, rtol=1e-13, atol=1e-16)


@pytest.mark.parametrize("n", [4, 5, 8])
def test_matches_eq_lk_as_printed_at_moderate_l1(n):
    a = RNG.uniform(0.5, 3.0, (40, 3))  # e_k bounded away from 0 (positive definite-ish)
    a[:, 1] = RNG.uniform(-0.5, 0.5, 40)
    l1 = 1.0 / 8
    lk = np.hypot(*np.moveaxis(regular_rings(a, n, l1)[..., :2], -1, 0))
    np.testing.assert_allclose(lk, _lk_as_printed(a, n, l1), rtol=1e-12)


def test_printed_eq_lk_loses_precision_where_ours_does_not():
    a = np.array([[1.0, 0.3, 2.0]])
    l1 = 2.0**-20
    lk_printed = _lk_as_printed(a, 6, l1)
    theta = 2 * np.pi * np.arange(6) / 6
    e = 1.0 * np.cos(theta) ** 2 + 0.3 * np.cos(theta) * np.sin(theta) + 2.0 * np.sin(theta) ** 2
    eta_printed = lk_printed * np.sqrt(1 + e**2 * lk_printed**2)
    assert np.max(np.abs(eta_printed / eta_printed[:, :1] - 1)) > 1e-6  # catastrophic cancellation
    assert _rel_spread(regular_rings(a, 6, l1)) < 1e-14


def test_cubic_zero_equals_quadratic():
    r0 = regular_rings(COEFFS, 6, 0.05)
    r1 = regular_rings(COEFFS, 6, 0.05, cubic=np.zeros((COEFFS.shape[0], 4)))
    np.testing.assert_allclose(r1, r0, rtol=1e-14, atol=1e-18)


def test_patch_curvature_values():
    a = np.array([[1.0, 1.0, 1.0], [1.0, 0.0, -1.0], [2.0, 0.0, 2.0], [0.0, 1.0, 0.0]])
    pc = patch_curvature(a)
    np.testing.assert_allclose(pc["K"], [3.0, -4.0, 16.0, -1.0])  # 4 - c^2 of Section 6 for c = 1
    np.testing.assert_allclose(pc["H"], [2.0, 0.0, 4.0, 0.0])
    np.testing.assert_allclose(pc["k_min"] * pc["k_max"], pc["K"], atol=1e-14)
    np.testing.assert_allclose((pc["k_min"] + pc["k_max"]) / 2, pc["H"], atol=1e-14)
    # principal curvatures are the eigenvalues of the Hessian [[2 a20, a11], [a11, 2 a02]]
    hess = np.stack([np.stack([2 * a[:, 0], a[:, 1]], -1), np.stack([a[:, 1], 2 * a[:, 2]], -1)], -2)
    ev = np.linalg.eigvalsh(hess)
    np.testing.assert_allclose(pc["k_min"], ev[:, 0], atol=1e-14)
    np.testing.assert_allclose(pc["k_max"], ev[:, 1], atol=1e-14)


@pytest.mark.parametrize(
    "args, match",
    [
        (dict(coeffs=np.ones((2, 3)), n=2, l1=0.1), "n: the valence must be >= 3"),
        (dict(coeffs=np.ones((2, 3)), n=4.0, l1=0.1), "n: the valence must be an integer"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=0.0), "l1: must be finite and > 0"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=-1.0), "l1: must be finite and > 0"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=np.nan), "l1: must be finite and > 0"),
        (dict(coeffs=np.ones((2, 2)), n=4, l1=0.1), r"coeffs: expected shape \(M, 3\)"),
        (dict(coeffs=np.array([[1.0, np.inf, 0.0]]), n=4, l1=0.1), "coeffs: non-finite coefficient in row 0"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=0.1, cubic=np.ones((3, 4))), "cubic: expected 2 rows"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=0.1, cubic=np.ones((2, 3))), r"cubic: expected shape \(M, 4\)"),
        (dict(coeffs=np.ones((2, 3)), n=4, l1=np.ones(3)), r"l1: expected a scalar or shape \(2,\)"),
    ],
)
def test_validation(args, match):
    with pytest.raises(ValueError, match=match):
        regular_rings(**args)


def test_valence_is_bounded_before_anything_is_allocated():
    from curvature.sampling import MAX_VALENCE

    with pytest.raises(ValueError, match=r"n: the valence must be <= MAX_VALENCE = 64 \(a bound on memory\), "
                                         r"got 1000000000"):
        regular_rings(np.ones((2, 3)), 10**9, 0.1)  # 24 GB per ring row if it were built
    with pytest.raises(ValueError, match="got 65"):
        regular_rings(np.ones((2, 3)), MAX_VALENCE + 1, 0.1)
    rings = regular_rings(COEFFS, MAX_VALENCE, 0.01)  # the bound itself is a regular vertex
    assert rings.shape == (COEFFS.shape[0], 64, 3)
    assert _rel_spread(rings) < 1e-14


def test_harness_configs_use_the_library_valence_bound():
    from curvature.sampling import MAX_VALENCE
    from experiments.core import config

    assert config.MAX_VALENCE == MAX_VALENCE


# --- Borrelli's A'(n), B'(n) (proof of Theorem 5.2) ---------------------------


def test_borrelli_closed_forms_at_special_valences():
    r3 = np.sqrt(3.0)
    a3, b3 = borrelli_coefficients(3)
    assert a3 == pytest.approx(3 * r3 / 8, rel=1e-15) and b3 == pytest.approx(3 * r3 / 16, rel=1e-15)
    assert a3 - 2 * b3 == pytest.approx(0.0, abs=1e-15)  # G5's denominator 2A' - S_p' = A' - 2B' vanishes at n = 3
    a6, b6 = borrelli_coefficients(6)
    assert a6 == pytest.approx(r3 / 2, rel=1e-15) and b6 == pytest.approx(0.0, abs=1e-15)
    a4, b4 = borrelli_coefficients(4)  # evaluated, though n = 4 is outside the expansion (see below)
    assert a4 == pytest.approx(0.75, rel=1e-15) and b4 == pytest.approx(0.125, rel=1e-14)


def test_borrelli_vectorised_and_module_identity():
    ns = np.arange(3, 40)
    a, b = borrelli_coefficients(ns)
    assert a.shape == b.shape == ns.shape
    for k, n in enumerate(ns):  # the vectorised values are the scalar ones
        an, bn = borrelli_coefficients(int(n))
        assert np.ndim(an) == 0 and an == a[k] and bn == b[k]
    a2, b2 = borrelli_coefficients(ns.reshape(1, -1, 1))
    assert a2.shape == (1, ns.size, 1) and np.array_equal(a2.ravel(), a)
    th = 2 * np.pi / ns
    np.testing.assert_allclose(a + 2 * b, ns * (1 - np.cos(th)) / (4 * np.sin(th)), rtol=1e-14)  # S_p' = A' + 2B'
    # n -> infinity: S_p' = n tan(theta / 2) / 4 = (pi / 4) (1 + theta^2 / 12 + ...)
    a_big, b_big = borrelli_coefficients(1000)
    assert a_big + 2 * b_big == pytest.approx(np.pi / 4 * (1 + (2 * np.pi / 1000) ** 2 / 12), rel=1e-9)


@pytest.mark.parametrize("n", [3, 5, 7, 8])
def test_borrelli_is_the_leading_defect_of_regular_rings(n):
    """Independent of the paper's formula: angular defects of actual regular rings, eta -> 0."""
    import curvature

    coeffs = RNG.uniform(-2, 2, (40, 3))
    pc = patch_curvature(coeffs)
    a, b = borrelli_coefficients(n)
    pred = a * pc["K"] + b * (pc["k_max"] ** 2 + pc["k_min"] ** 2)
    errs = []
    for l1 in (2.0**-6, 2.0**-8):
        rings = regular_rings(coeffs, n, l1)
        eta2 = np.sum(rings[:, 0] ** 2, axis=-1)
        errs.append(np.max(np.abs(curvature.ring_curvature(rings, "defect") / eta2 - pred)))
    scale = np.max(np.abs(pred))
    assert errs[1] < 1e-3 * scale
    assert errs[1] < errs[0] / 8  # O(eta^2): l1 / 4 should divide the error by 16


def test_borrelli_at_valence_4_is_not_the_defect():
    """n = 4: the mesh of x^2 + c xy + y^2 does not depend on c (Section 6), Borrelli's formula does."""
    import curvature

    coeffs = np.array([[1.0, c, 1.0] for c in (0.0, 0.5, 1.0)])
    pc = patch_curvature(coeffs)
    a, b = borrelli_coefficients(4)
    pred = a * pc["K"] + b * (pc["k_max"] ** 2 + pc["k_min"] ** 2)
    rings = regular_rings(coeffs, 4, 2.0**-10)
    eta2 = np.sum(rings[:, 0] ** 2, axis=-1)
    d = curvature.ring_curvature(rings, "defect") / eta2
    np.testing.assert_allclose(d, d[0], rtol=1e-12)  # the same defect for every c
    assert np.ptp(pred) > 0.2  # the formula moves with c
    np.testing.assert_allclose(d, 4.0, rtol=1e-4)  # Gauss-map limit 4 a20 a02


@pytest.mark.parametrize("n", [4, 5, 7])
def test_g5_area_tends_to_borrelli_a_except_at_4(n):
    from curvature.rings import RingGeometry

    coeffs = RNG.uniform(-2, 2, (20, 3))
    rings = regular_rings(coeffs, n, 2.0**-12)
    eta2 = np.sum(rings[:, 0] ** 2, axis=-1)
    a_lim = RingGeometry(rings).area_g5 / eta2
    expected = 1.0 if n == 4 else float(borrelli_coefficients(n)[0])  # n = 4: A -> eta^2 = S_p', not 3/4 eta^2
    np.testing.assert_allclose(a_lim, expected, rtol=1e-5)


@pytest.mark.parametrize("n, match", [(2, "integer >= 3"), (3.5, "integer >= 3"), ([5, 1], "integer >= 3"),
                                      (np.nan, "integer >= 3"), ("six", "expected an integer valence")])
def test_borrelli_validation(n, match):
    with pytest.raises(ValueError, match=match):
        borrelli_coefficients(n)
