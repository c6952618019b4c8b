"""G5_cyclic: Section 5's G5 read with phi_{n+1} = phi_1 (README, "G5's convention").

Analytic truth first (the two readings' A coincide when the defect is 0), then the
orders: both readings converge to K at regular vertices of valence >= 5 and differ
there by O(eta^2); at the regular valence-3 ring on the unit sphere G5 tends to
5/3 while G5_cyclic diverges like eta^-2.
"""

import numpy as np
import pytest

import curvature
from curvature import RingGeometry, ring_curvature
from curvature.sampling import patch_curvature, regular_rings


def sphere_rings(eta, u, v, delta):
    """Regular valence-3 ring on the unit sphere about (0, 0, 1), geodesic edge `eta` (delta = 0 only), (1, 3, 3)."""
    assert delta == 0.0
    phi = 2 * np.pi * np.arange(3) / 3
    sp = np.sin(eta)
    return np.stack([sp * np.cos(phi), sp * np.sin(phi), np.full(3, -2.0 * np.sin(0.5 * eta) ** 2)], axis=-1)[None]


def _planar_rings(rng, m, n):
    """Random star-shaped planar rings (defect 0 up to rounding), counter-clockwise, (m, n, 3)."""
    gaps = rng.uniform(0.5, 1.5, size=(m, n))
    theta = np.cumsum(gaps / gaps.sum(axis=1, keepdims=True) * 2 * np.pi, axis=1)
    r = rng.uniform(0.5, 2.0, size=(m, n))
    return np.stack([r * np.cos(theta), r * np.sin(theta), np.zeros_like(r)], axis=-1)


def test_registered_as_a_start_dependent_K_scheme():
    rec = curvature.get_scheme("G5_cyclic")
    assert rec.estimates == "K" and rec.start_dependent and rec.builtin
    assert "G5_cyclic" in curvature.SCHEMES


def test_both_readings_agree_when_the_defect_vanishes():
    # phi_n + gamma_1 = 2 pi - defect + gamma_1 = phi_1 + 2 pi when the defect is 0: cos 2 phi_{n+1} is the same.
    rings = _planar_rings(np.random.default_rng(1), 200, 6)
    g = RingGeometry(rings)
    assert np.abs(g.defect).max() < 1e-13
    np.testing.assert_allclose(g.area_g5_cyclic, g.area_g5, rtol=1e-12, atol=0)


def test_readings_differ_on_curved_rings():
    rings = regular_rings(np.array([[1.0, 0.3, 2.0]]), n=7, l1=0.1)
    g = RingGeometry(rings)
    assert abs(g.area_g5_cyclic[0] - g.area_g5[0]) > 1e-6 * g.area_g5[0]


@pytest.mark.parametrize("n", [5, 7, 8])
def test_both_converge_at_regular_vertices_n_ge_5_and_differ_by_eta2(n):
    a = np.random.default_rng(n).uniform(-1, 1, size=(50, 3))
    k = patch_curvature(a)["K"]
    l1s = [2.0**-6, 2.0**-7, 2.0**-8]
    err5, err5c, diff = [], [], []
    for l1 in l1s:
        d = ring_curvature(regular_rings(a, n, l1), ["G5", "G5_cyclic"])
        err5.append(np.abs(d["G5"] - k).mean())
        err5c.append(np.abs(d["G5_cyclic"] - k).mean())
        diff.append(np.abs(d["G5_cyclic"] - d["G5"]).mean())
    order = lambda e: np.polyfit(np.log(l1s), np.log(e), 1)[0]  # noqa: E731
    assert order(err5) == pytest.approx(2.0, abs=0.1)
    assert order(err5c) == pytest.approx(2.0, abs=0.1)
    assert order(diff) == pytest.approx(2.0, abs=0.1)


def test_valence3_sphere_limit_diverges_like_eta_minus_2():
    etas = np.array([2.0**-4, 2.0**-5, 2.0**-6, 2.0**-7])
    zero = np.zeros((1, 3))
    e5 = np.array([ring_curvature(sphere_rings(float(t), zero, zero, 0.0), "G5")[0] - 1.0 for t in etas])
    e5c = np.array([ring_curvature(sphere_rings(float(t), zero, zero, 0.0), "G5_cyclic")[0] - 1.0 for t in etas])
    assert np.abs(e5 - 2.0 / 3.0).max() < 0.01  # G5: a finite, wrong limit
    slope = np.polyfit(np.log(etas), np.log(np.abs(e5c)), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.02)
    assert np.all(e5c < 0)


def test_on_meshes_bit_identical_to_the_rings():
    v, f = curvature.generate.random_sphere(300, seed=3)
    out = curvature.vertex_curvature(v, f, ["G5_cyclic"])
    vals = out["G5_cyclic"] if isinstance(out, dict) else out
    ref = np.full(len(v), np.nan)
    for _, (vids, ring_ids) in curvature.one_rings(v, f).items():
        from curvature.mesh import gather_rings

        ref[vids] = ring_curvature(gather_rings(v, vids, ring_ids), "G5_cyclic")
    np.testing.assert_array_equal(vals, ref)
