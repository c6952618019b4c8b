"""Property-based invariances of the ring schemes (hypothesis).

Every scheme is a function of the triangle fan, not of its placement:
rigid motions of the whole configuration (applied to absolute points, so the
offsets are recomputed in floating point), reflections, and scaling
(``G(s ring) s^2 = G(ring)``, ``H(s ring) s = H(ring)``; bit-exact for
``s = 2^k``).  All schemes except G5 are also invariant under reversing the
ring order and under cyclic shifts.  G5 (and so k_min, k_max) is not: the paper's
``phi_i = gamma_1 + ... + gamma_i`` measure angles from ``p_1``, so G5 depends on
which neighbour comes first (documented in ``ring_curvature``); it changes on
an irregular ring when the ring is shifted.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curvature import RingGeometry, ring_curvature

SYMMETRIC = ["G1", "G2", "G3", "G4", "G4_mixed", "H1", "defect", "area_voronoi", "area_mixed"]
ALL = SYMMETRIC + ["G5", "k_min", "k_max"]  # k_min, k_max = H1 -/+ sqrt(H1^2 - G5) inherit G5's order dependence
# how each quantity scales with the ring: value(s ring) = s^POWER value(ring)
POWER = {"G1": -2, "G2": -2, "G3": -2, "G4": -2, "G4_mixed": -2, "G5": -2, "H1": -1, "k_min": -1, "k_max": -1}
POWER.update(defect=0, area_voronoi=2, area_mixed=2)

SETTINGS = settings(max_examples=50, deadline=None)


def random_ring(rng, n, irregular, z_scale):
    """Star-shaped ring (angular gaps < 0.9 pi), radii in [0.4, 1.5], heights z_scale * r * N(0, 1)."""
    while True:
        gaps = 2 * np.pi / n * (1 + irregular * rng.uniform(-1, 1, n))
        gaps *= 2 * np.pi / gaps.sum()
        if gaps.max() < 0.9 * np.pi:
            break
    t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps)
    r = rng.uniform(0.4, 1.5, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t), z_scale * r * rng.standard_normal(n)])


def rotation(rng):
    q = rng.standard_normal(4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


rings_params = st.tuples(
    st.integers(3, 10),  # valence
    st.integers(0, 2**32 - 1),  # seed of the geometry
    st.floats(0.0, 0.6),  # irregularity of the angles
    st.floats(0.0, 1.0),  # height scale (0: flat)
)


def condition(ring):
    """Scale-free sizes used in tolerances: L = max |e_i|, and G5's conditioning |S_p| / |2A - S_p|."""
    geo = RingGeometry(ring[None])
    return np.linalg.norm(ring, axis=1).max(), float(np.abs(geo.module / (2 * geo.area_g5 - geo.module))[0])


def assert_same(a, b, ring, names, *, rtol):
    """a[name] == b[name] up to rounding, compared in scale-free units (G L^2, H L, ...)."""
    L, cond5 = condition(ring)
    for k in names:
        x, y = a[k] * L ** -POWER[k], b[k] * L ** -POWER[k]
        if np.isnan(x) and np.isnan(y):  # undefined in both (a denominator <= 0): the same verdict
            continue
        tol = rtol * (1 + abs(x)) * (1 + cond5 if k in ("G5", "k_min", "k_max") else 1)
        if k in ("k_min", "k_max"):  # sqrt(max(H^2 - G5, 0)) near 0 amplifies rounding to ~sqrt(eps)
            tol = max(tol, np.sqrt(rtol) * (1 + abs(x)))
        assert abs(x - y) <= tol, (k, x, y)


def evaluate(ring, names=ALL):
    out = ring_curvature(ring[None], names)
    return {k: float(v[0]) for k, v in out.items()}


@SETTINGS
@given(rings_params, st.integers(0, 2**32 - 1), st.booleans())
def test_rigid_motions_and_reflections(params, seed, reflect):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    rng = np.random.default_rng(seed)
    Q = rotation(rng)
    if reflect:
        Q = Q @ np.diag([1.0, 1.0, -1.0])
    p = rng.uniform(-5, 5, 3)  # absolute position of the centre
    t = rng.uniform(-5, 5, 3)
    moved = ((ring + p) @ Q.T + t) - (p @ Q.T + t)  # offsets recomputed after the motion
    assert_same(evaluate(ring), evaluate(moved), ring, ALL, rtol=1e-9)


@SETTINGS
@given(rings_params, st.integers(-30, 30))
def test_power_of_two_scaling_is_bit_exact(params, k):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    s = 2.0**k
    a, b = evaluate(ring), evaluate(s * ring)
    tiny = np.finfo(float).tiny
    for name in ALL:
        if min(abs(a[name]), abs(b[name])) < tiny:  # a subnormal value has fewer digits: exactness cannot hold
            assert abs(b[name] * s ** -POWER[name] - a[name]) <= 2.0 ** abs(POWER[name] * k) * 2 * tiny, name
            continue
        assert np.array_equal(b[name] * s ** -POWER[name], a[name], equal_nan=True), name


@SETTINGS
@given(rings_params, st.floats(1e-3, 1e3))
def test_scaling(params, s):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    a, b = evaluate(ring), evaluate(s * ring)
    scaled = {k: b[k] * s ** -POWER[k] for k in ALL}
    assert_same(a, scaled, ring, ALL, rtol=1e-11)


@SETTINGS
@given(rings_params, st.integers(1, 9))
def test_reversal_and_cyclic_shift(params, shift):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    a = evaluate(ring, SYMMETRIC)
    assert_same(a, evaluate(ring[::-1].copy(), SYMMETRIC), ring, SYMMETRIC, rtol=1e-11)
    assert_same(a, evaluate(np.roll(ring, shift % n, axis=0), SYMMETRIC), ring, SYMMETRIC, rtol=1e-11)


def test_g5_depends_on_the_first_neighbour_of_an_irregular_ring():
    rng = np.random.default_rng(3)
    rings = np.stack([random_ring(rng, 6, 0.5, 0.5) for _ in range(200)])
    g5 = ring_curvature(rings, "G5")
    shifted = ring_curvature(np.roll(rings, 1, axis=1), "G5")
    rel = np.abs(shifted - g5) / np.abs(g5)
    assert np.mean(rel > 1e-6) > 0.95
    assert np.median(rel) > 1e-2  # not a rounding effect: a different number
    # ... whereas G5 of the shifted ring is still invariant under rigid motions (checked above)
    # and, on a regular ring of a symmetric surface (a sphere), does not change with the shift:
    t = 2 * np.pi * np.arange(6) / 6
    a = 0.1
    sph = np.column_stack([np.sin(a) * np.cos(t), np.sin(a) * np.sin(t), np.full(6, np.cos(a) - 1.0)])[None]
    assert ring_curvature(np.roll(sph, 2, axis=1), "G5")[0] == pytest.approx(ring_curvature(sph, "G5")[0], rel=1e-12)
