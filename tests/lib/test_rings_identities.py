"""Exact identities of the ring schemes, and their values where the answer is known.

* Every scheme against an independent 40-digit mpmath evaluation of the paper's
  formulas (angles at all three corners, Heron-free cross products, Meyer's
  mixed-area rules written out case by case).
* G2 == G3 == G4 (three different formulas for the same area, Sec. 4 and the
  proof in ``curvature.rings``), G4_mixed == G4 exactly without obtuse angles.
* Flat star-shaped rings: every curvature vanishes.
* Closed polyhedra: Descartes / discrete Gauss-Bonnet (sum of defects = 4 pi),
  and the Voronoi, mixed and one-third areas each partition the surface.
* Rings on a sphere (umbilic points, Theorem 5.2's second case and Lemma 5.1):
  G2, G5 -> 1/R^2 and H1 -> 1/R with the observed order 2, G1 does not.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from scipy.spatial import ConvexHull

import curvature
from curvature import ring_curvature

ALL = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max", "defect", "area_voronoi", "area_mixed"]


def random_ring(rng, n, *, irregular=0.4, z_scale=0.4, r_range=(0.3, 1.5)):
    """A star-shaped ring: angular gaps ``2 pi / n * (1 +- irregular)`` (all < 0.9 pi), radii in `r_range`,
    heights ``z_scale * r * N(0, 1)``."""
    while True:  # star-shaped: every angular gap below 0.9 pi
        gaps = 2 * np.pi / n * (1 + irregular * rng.uniform(-1, 1, n))
        gaps *= 2 * np.pi / gaps.sum()
        if gaps.max() < 0.9 * np.pi:
            break
    t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps)
    r = rng.uniform(*r_range, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t), z_scale * r * rng.standard_normal(n)])


# --- independent reference: the paper's formulas in 40-digit arithmetic -------------


def _mp_reference(ring):
    """All schemes of one ring, literally from the paper's definitions, in mpmath."""
    with mpmath.workdps(40):
        P = [mpmath.matrix([mpmath.mpf(float(c)) for c in p]) for p in ring]
        n = len(P)

        def dot(u, v):
            return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]

        def cross(u, v):
            return mpmath.matrix([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])

        def norm(u):
            return mpmath.sqrt(dot(u, u))

        def angle(u, v):
            return mpmath.atan2(norm(cross(u, v)), dot(u, v))

        eta = [norm(p) for p in P]
        gam, tri, at_i, at_next = [], [], [], []  # per triangle i = (p_i, p, p_{i+1})
        for i in range(n):
            u, v = P[i], P[(i + 1) % n]
            gam.append(angle(u, v))
            tri.append(norm(cross(u, v)) / 2)
            at_i.append(angle(-u, v - u))  # angle at p_i
            at_next.append(angle(-v, u - v))  # angle at p_{i+1}
        nxt = lambda i: (i + 1) % n  # noqa: E731
        defect = 2 * mpmath.pi - sum(gam)
        area = sum(tri)
        s_p = sum(
            (eta[i] * eta[nxt(i)] - mpmath.cos(gam[i]) / 2 * (eta[i] ** 2 + eta[nxt(i)] ** 2))
            / (4 * mpmath.sin(gam[i]))
            for i in range(n)
        )
        d2 = [dot(P[nxt(i)] - P[i], P[nxt(i)] - P[i]) for i in range(n)]
        a3 = area / 2 - sum(mpmath.cot(gam[i]) * d2[i] for i in range(n)) / 8
        vor = [(eta[i] ** 2 * mpmath.cot(at_next[i]) + eta[nxt(i)] ** 2 * mpmath.cot(at_i[i])) / 8 for i in range(n)]
        half_pi = mpmath.pi / 2
        mixed = []
        for i in range(n):
            if gam[i] > half_pi:
                mixed.append(tri[i] / 2)
            elif at_i[i] > half_pi or at_next[i] > half_pi:
                mixed.append(tri[i] / 4)
            else:
                mixed.append(vor[i])
        # eq:dism: alpha_i at p_{i-1} in triangle i-1, delta_i at p_{i+1} in triangle i.
        w = [mpmath.cot(at_i[(i - 1) % n]) + mpmath.cot(at_next[i]) for i in range(n)]
        vec = sum((w[i] * P[i] for i in range(1, n)), w[0] * P[0])
        h1 = 2 * norm(vec) / abs(sum(w[i] * eta[i] ** 2 for i in range(n)))
        phi = [sum(gam[: i + 1]) for i in range(n)] + [sum(gam) + gam[0]]  # phi_1 .. phi_{n+1}
        a5 = sum(
            (
                eta[i] * eta[nxt(i)] / 2 * (1 - mpmath.cos(2 * phi[i]) * mpmath.cos(2 * phi[i + 1]))
                - mpmath.cos(gam[i]) / 4
                * (eta[i] ** 2 * mpmath.sin(phi[i]) ** 2 + eta[nxt(i)] ** 2 * mpmath.sin(phi[i + 1]) ** 2)
            )
            / (4 * mpmath.sin(gam[i]))
            for i in range(n)
        )
        g5 = (defect - 2 * (s_p - a5) * h1**2) / (2 * a5 - s_p)
        return {
            "G1": 3 * defect / area,
            "G2": defect / s_p,
            "G3": defect / a3,
            "G4": defect / sum(vor),
            "G4_mixed": defect / sum(mixed),
            "G5": g5,
            "H1": h1,
            "disc2": max(h1**2 - g5, 0),
            "defect": defect,
            "area_voronoi": sum(vor),
            "area_mixed": sum(mixed),
            "g5_cond": abs(s_p) / abs(2 * a5 - s_p),
            "max_angle": max(max(gam), max(at_i), max(at_next)),
        }


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 9])
@pytest.mark.parametrize("kind", ["convex", "general"])
def test_every_scheme_matches_the_paper_formulas_in_high_precision(n, kind):
    rng = np.random.default_rng([n, len(kind)])
    z = 0.15 if kind == "convex" else 0.8
    rings = np.stack([random_ring(rng, n, irregular=0.5, z_scale=z) for _ in range(6)])
    got = ring_curvature(rings, ALL)
    for m, ring in enumerate(rings):
        ref = {k: float(v) for k, v in _mp_reference(ring).items()}
        # A scheme whose denominator is <= 0 in exact arithmetic is NaN (RingStatus), never a number.
        undefined = {"G2", "G3", "G4", "H1", "G5", "k_min", "k_max"} if ref["area_voronoi"] <= 0 else set()
        undefined |= {"G4_mixed"} if ref["area_mixed"] <= 0 else set()
        for k in undefined:
            assert np.isnan(got[k][m]), (k, m)
        if "G5" in undefined:
            continue
        for k in ["G1", "G2", "G3", "G4", "G4_mixed", "H1", "defect", "area_voronoi", "area_mixed"]:
            if k not in undefined:
                assert got[k][m] == pytest.approx(ref[k], rel=1e-10, abs=1e-12), (k, m)
        # G5 loses cond = |S_p| / |2A - S_p| digits (2A - S_p -> 0 at valence 3, Sec. 5).
        assert got["G5"][m] == pytest.approx(ref["G5"], rel=1e-11 * (1 + ref["g5_cond"]), abs=1e-12), m
        # k_min/k_max: H1 -/+ sqrt(disc); check the well-conditioned sum and squared half-difference.
        kmin, kmax = got["k_min"][m], got["k_max"][m]
        assert kmin + kmax == pytest.approx(2 * ref["H1"], rel=1e-10)
        scale = ref["H1"] ** 2 + abs(ref["G5"])
        assert ((kmax - kmin) / 2) ** 2 == pytest.approx(ref["disc2"], abs=1e-9 * scale * (1 + ref["g5_cond"]))


@pytest.mark.parametrize("kind", ["convex", "general"])
def test_g2_g3_g4_coincide(kind):
    rng = np.random.default_rng(11 if kind == "convex" else 12)
    z = 0.15 if kind == "convex" else 0.8
    rings = [random_ring(rng, n, irregular=0.6, z_scale=z) for n in range(3, 13) for _ in range(40)]
    defined = 0
    for rs in rings:
        g = ring_curvature(rs[None], ["G2", "G3", "G4", "defect", "area_voronoi"])
        g2 = g["G2"][0]
        if g["area_voronoi"][0] <= 0:  # S_p <= 0: all three undefined (NONPOSITIVE_AREA)
            assert np.isnan([g2, g["G3"][0], g["G4"][0]]).all()
            continue
        defined += 1
        assert np.isfinite(g2)
        # G = defect / area: the relative difference is that of the three areas.
        assert g["G3"][0] == pytest.approx(g2, rel=1e-12, abs=1e-12 * abs(g2) + 1e-300)
        assert g["G4"][0] == pytest.approx(g2, rel=1e-12, abs=1e-12 * abs(g2) + 1e-300)
    assert defined > 0.9 * len(rings)
    geo = curvature.RingGeometry(np.stack([r for r in rings if len(r) == 6]))
    np.testing.assert_allclose(geo.module, geo.area_voronoi, rtol=1e-12)
    np.testing.assert_allclose(geo.area_k3, geo.area_voronoi, rtol=1e-12)


def _max_angle(rings):
    """Largest angle of any triangle p_i p p_{i+1} of each ring, in degrees (numpy, arccos-free)."""
    e, en = rings, np.roll(rings, -1, axis=1)

    def ang(u, v):
        return np.degrees(np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.einsum("...k,...k", u, v)))

    return np.max(np.stack([ang(e, en), ang(-e, en - e), ang(-en, e - en)]), axis=(0, 2))


def test_g4_mixed_equals_g4_exactly_without_obtuse_angles_and_differs_with():
    rng = np.random.default_rng(5)
    rings = np.stack([random_ring(rng, 6, irregular=0.6, z_scale=0.3, r_range=(0.5, 1.5)) for _ in range(400)])
    g = ring_curvature(rings, ["G4", "G4_mixed", "area_voronoi", "area_mixed"])
    big = _max_angle(rings)
    acute, obtuse = big < 89.9, big > 90.1
    assert acute.sum() > 20 and obtuse.sum() > 20  # the sample has both kinds
    np.testing.assert_array_equal(g["G4_mixed"][acute], g["G4"][acute])
    np.testing.assert_array_equal(g["area_mixed"][acute], g["area_voronoi"][acute])
    rel = np.abs(g["area_mixed"][obtuse] - g["area_voronoi"][obtuse]) / g["area_voronoi"][obtuse]
    assert np.all(rel > 1e-6)


def test_g1_is_three_defects_over_the_triangle_area():
    rng = np.random.default_rng(9)
    rings = np.stack([random_ring(rng, 7, z_scale=0.6) for _ in range(50)])
    g = ring_curvature(rings, ["G1", "defect", "G4", "area_voronoi"])
    area = 0.5 * np.linalg.norm(np.cross(rings, np.roll(rings, -1, axis=1)), axis=-1).sum(axis=1)
    np.testing.assert_allclose(g["G1"], 3 * g["defect"] / area, rtol=1e-13)
    np.testing.assert_allclose(g["G4"] * g["area_voronoi"], g["defect"], rtol=1e-13, atol=1e-15)


# --- flat rings ------------------------------------------------------------------


# (a star-shaped fan of 3 triangles around an interior point is always convex)
@pytest.mark.parametrize(("n", "convex"), [(n, c) for n in (3, 4, 5, 6, 8, 11) for c in (True, False) if c or n > 3])
def test_flat_star_shaped_rings_have_zero_curvature(n, convex):
    rng = np.random.default_rng([n, convex])
    r_range = (0.5, 2.0) if convex else (0.1, 3.0)
    rings = np.stack([random_ring(rng, n, irregular=0.5, z_scale=0.0, r_range=r_range) for _ in range(30)])
    if convex:  # keep the hull convex: equal radii, random gaps below pi
        rings[..., :2] /= np.linalg.norm(rings[..., :2], axis=-1, keepdims=True)
    scale = np.linalg.norm(rings, axis=-1).max(axis=1)
    g = ring_curvature(rings, ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max", "defect"])
    assert np.all(np.abs(g["defect"]) <= 8 * np.finfo(float).eps * 2 * np.pi)
    status = curvature.ring_status(rings)
    for k in ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max"]:
        bits = curvature.get_scheme(k).denominators
        assert np.array_equal(np.isnan(g[k]), (status & bits) != 0), k  # NaN exactly where its denominator <= 0
    if convex:
        assert not status.any()
    for k in ["G1", "G2", "G3", "G4", "G4_mixed", "G5"]:
        assert np.all(np.nan_to_num(np.abs(g[k])) * scale**2 <= 1e-12), k
    assert np.all(np.nan_to_num(np.abs(g["H1"])) * scale <= 1e-12)  # linear precision of the cotangent Laplacian
    # k = H1 -/+ sqrt(max(H1^2 - G5, 0)): the square root of a rounding-level G5 gives ~sqrt(eps).
    for k in ["k_min", "k_max"]:
        assert np.all(np.nan_to_num(np.abs(g[k])) * scale <= 1e-7), k


# --- closed polyhedra: Descartes / discrete Gauss-Bonnet --------------------------


def _closed_surface_rings(points, faces):
    """One-rings (one array per valence) of a closed, consistently oriented triangle mesh."""
    fans: dict[int, dict[int, int]] = {}
    for a, b, c in faces:
        for v, x, y in ((a, b, c), (b, c, a), (c, a, b)):
            fans.setdefault(v, {})[x] = y  # triangle (v, x, y): neighbour x is followed by y
    by_valence: dict[int, list] = {}
    for v, nxt in fans.items():
        start = next(iter(nxt))
        order = [start]
        while nxt[order[-1]] != start:
            order.append(nxt[order[-1]])
        assert len(order) == len(nxt)
        by_valence.setdefault(len(order), []).append(points[order] - points[v])
    return [np.stack(r) for r in by_valence.values()]


def _surface_area(points, faces):
    p = points[faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()


def test_octahedron_defects_sum_to_4pi():
    pts = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    faces = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    (rings,) = _closed_surface_rings(pts, faces)
    d = ring_curvature(rings, "defect")
    np.testing.assert_allclose(d, 2 * np.pi / 3, rtol=1e-14)
    assert d.sum() == pytest.approx(4 * np.pi, rel=1e-14)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_convex_polyhedron_gauss_bonnet_and_area_partitions(seed):
    rng = np.random.default_rng(seed)
    pts = rng.standard_normal((60, 3))
    pts *= rng.uniform(0.7, 1.3, (60, 1)) / np.linalg.norm(pts, axis=1, keepdims=True)
    hull = ConvexHull(pts)
    faces = hull.simplices.copy()
    p = pts[faces]
    outward = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p.mean(axis=1)) > 0
    faces[~outward] = faces[~outward][:, ::-1]
    total_area = _surface_area(pts, faces)
    defect = area_v = area_m = area_3 = 0.0
    valences = []
    for rings in _closed_surface_rings(pts, faces):
        g = ring_curvature(rings, ["defect", "area_voronoi", "area_mixed", "G1", "G4"], return_status=True)
        vals, status = g
        assert not np.any(status & curvature.rings.DEGENERACY)  # G4 may be NaN where S_p <= 0; the areas are not
        defect += vals["defect"].sum()
        area_v += vals["area_voronoi"].sum()
        area_m += vals["area_mixed"].sum()
        area_3 += (3 * vals["defect"] / vals["G1"]).sum() / 3  # A(p) / 3 recovered from G1
        valences.append(rings.shape[1])
    assert len(set(valences)) >= 3  # really irregular
    assert defect == pytest.approx(4 * np.pi, rel=1e-12)
    assert area_v == pytest.approx(total_area, rel=1e-12)  # signed circumcentric parts tile each triangle
    assert area_m == pytest.approx(total_area, rel=1e-12)  # Meyer's mixed areas tile each triangle
    assert area_3 == pytest.approx(total_area, rel=1e-12)


# --- umbilic points: rings on a sphere --------------------------------------------


def sphere_rings(n, etas, *, R, irregular, seed):
    """Rings at the north pole of the sphere of radius R; neighbours at geodesic distance ~eta.

    The same directions and relative distances at every eta (a refinement sequence)."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * (np.arange(n) + irregular * rng.uniform(-0.5, 0.5, n)) / n
    rel = 1 + irregular * rng.uniform(-0.5, 0.5, n)
    out = []
    for eta in etas:
        a = eta * rel / R
        p = np.column_stack([R * np.sin(a) * np.cos(t), R * np.sin(a) * np.sin(t), R * np.cos(a)])
        out.append(p - [0, 0, R])
    return np.stack(out)


def observed_order(etas, err):
    """Least-squares slope of log(err) against log(eta)."""
    return np.polyfit(np.log(etas), np.log(err), 1)[0]


SPHERE_ETAS = 2.0 ** -np.arange(2, 9)


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 9])
@pytest.mark.parametrize("irregular", [0.0, 0.6])
def test_sphere_umbilic_convergence(n, irregular):
    R = 2.0
    rings = sphere_rings(n, SPHERE_ETAS, R=R, irregular=irregular, seed=n)
    g = ring_curvature(rings, ["G1", "G2", "G5", "H1"])
    K, H = 1 / R**2, 1 / R
    # G2 (= G3 = G4) converges at umbilics for any ring, order 2 (Borrelli et al.'s Lemma 4: defect = S_p K + o).
    err2 = np.abs(g["G2"] - K)
    assert err2[-1] < 1e-4 * K and observed_order(SPHERE_ETAS, err2) > 1.8
    # H1 -> 1/R (Lemma 5.1); exact up to rounding on a regular ring, order 2 otherwise.
    errh = np.abs(g["H1"] - H)
    if irregular:
        assert errh[-1] < 1e-4 * H and observed_order(SPHERE_ETAS, errh) > 1.8
    else:  # only rounding, which grows like eps / eta^2 (cancellation in sum_i w_i e_i)
        assert np.all(errh <= 4 * np.finfo(float).eps * H * (R / SPHERE_ETAS) ** 2)
    err5 = np.abs(g["G5"] - K)
    if n == 3 and not irregular:
        # Theorem 5.2 (umbilic case) claims convergence for every ring, but its proof divides by
        # 2A - S_p, which vanishes at leading order on the regular valence-3 ring: no convergence.
        assert err5.min() > 0.05
    else:
        assert err5[-1] < 1e-3 * K and observed_order(SPHERE_ETAS, err5) > 1.8
    # G1 converges only on the regular valence-6 ring (the parallelogram criterion holds there).
    err1 = np.abs(g["G1"] - K)
    if n == 6 and not irregular:
        assert observed_order(SPHERE_ETAS, err1) > 1.8
    else:
        assert err1[-1] > 1e-3
