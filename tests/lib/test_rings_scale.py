"""Rings of any size: no overflow or underflow in intermediates (|e|^4 in the cross product)."""

import numpy as np
import pytest

import curvature

POWER = {"G1": -2, "G2": -2, "G3": -2, "G4": -2, "G4_mixed": -2, "G5": -2, "H1": -1,
         "k_min": -1, "k_max": -1, "discriminant": -2, "defect": 0, "area_voronoi": 2, "area_mixed": 2}  # fmt: skip


@pytest.mark.parametrize("exponent", [-1000, -600, -300, -200, 0, 200, 300, 500])
def test_power_of_two_scaling_is_exact_at_any_magnitude(exponent):
    rings = curvature.regular_rings(np.array([[1.0, 0.3, 0.5], [-0.7, 0.2, 0.4]]), 6, 0.01)
    base = curvature.ring_curvature(rings, list(POWER))
    scaled, status = curvature.ring_curvature(np.ldexp(rings, exponent), list(POWER), return_status=True)
    over = np.zeros(len(rings), bool)
    for name, p in POWER.items():
        with np.errstate(over="ignore"):
            over |= np.isinf(np.ldexp(base[name], p * exponent))
    # usable rings; OVERFLOW exactly where a value is beyond double precision (K at 2^-1000)
    np.testing.assert_array_equal(status, over * np.uint16(curvature.RingStatus.OVERFLOW))
    for name, p in POWER.items():
        with np.errstate(over="ignore"):
            expect = np.ldexp(base[name], p * exponent)
        finite = np.isfinite(expect) & (expect != 0)  # the *result* may overflow for areas at 2^500
        np.testing.assert_array_equal(scaled[name][finite], expect[finite], err_msg=name)


@pytest.mark.parametrize("scale", [1e-78, 1e80, 1e-150, 1e150])
def test_tiny_and_huge_rings_give_the_right_curvature(scale):
    a = np.array([[1.0, 0.3, 0.5]])
    rings = curvature.regular_rings(a, 7, 1e-3) * scale
    g5 = curvature.ring_curvature(rings, "G5") * scale**2
    K = curvature.patch_curvature(a)["K"]
    np.testing.assert_allclose(g5, K, rtol=1e-4)


def test_discriminant_is_the_unclamped_radicand():
    rings = curvature.regular_rings(np.array([[1.0, 0.3, 0.5], [1.0, 0.0, 1.0]]), 7, 1e-2)
    d = curvature.ring_curvature(rings, ["H1", "G5", "discriminant", "k_min", "k_max"])
    np.testing.assert_array_equal(d["discriminant"], d["H1"] ** 2 - d["G5"])
    root = np.sqrt(np.maximum(d["discriminant"], 0.0))
    np.testing.assert_array_equal(d["k_min"], d["H1"] - root)
    np.testing.assert_array_equal(d["k_max"], d["H1"] + root)
