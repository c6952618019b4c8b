"""Per-vertex curvature on triangle meshes: truth (Gauss-Bonnet, convergence, libigl), topology, errors."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from curvature import ring_curvature
from curvature.generate import grid_torus, icosphere, random_sphere
from curvature.mesh import (
    VertexStatus,
    gather_rings,
    one_rings,
    orient_faces,
    validate_mesh,
    vertex_curvature,
    vertex_status,
)

ALL = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max", "defect", "area_voronoi", "area_mixed"]
SEVEN = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]
B, NM, UN, DG = (int(VertexStatus.BOUNDARY), int(VertexStatus.NON_MANIFOLD), int(VertexStatus.UNREFERENCED),
                 int(VertexStatus.DEGENERATE))


def _neighbours(faces, n_vertices):
    nb = [set() for _ in range(n_vertices)]
    for a, b, c in faces.tolist():
        nb[a] |= {b, c}
        nb[b] |= {a, c}
        nb[c] |= {a, b}
    return nb


# --- Gauss-Bonnet ------------------------------------------------------------------


@pytest.mark.parametrize(
    "mesh, chi",
    [(icosphere(3), 2), (random_sphere(500, 3), 2), (grid_torus(24, 12), 0), (grid_torus(9, 5, 2.0, 0.5), 0)],
    ids=["icosphere", "random_sphere", "torus", "coarse_torus"],
)
def test_gauss_bonnet_sum_of_defects(mesh, chi):
    v, f = mesh
    defect, status = vertex_curvature(v, f, "defect", return_status=True)
    assert not status.any()
    assert abs(defect.sum() - 2 * np.pi * chi) < 1e-9


def test_torus_has_both_signs_of_curvature():
    v, f = grid_torus(40, 20, 1.0, 0.4)
    k = vertex_curvature(v, f, "G2")
    outer = np.hypot(v[:, 0], v[:, 1]) > 1.3
    inner = np.hypot(v[:, 0], v[:, 1]) < 0.7
    assert (k[outer] > 0).all() and (k[inner] < 0).all()
    # K = cos(w) / (r (R + r cos w)) on the torus; outermost circle: 1 / (0.4 * 1.4).
    assert abs(np.max(k) - 1 / (0.4 * 1.4)) < 0.05 / (0.4 * 1.4)


# --- random sphere triangulations (the paper's Table 2 point) -------------------


def _mean_errors(n):
    v, f = random_sphere(n, 20240 + n)
    k = vertex_curvature(v, f, ["G1", "G2", "G4_mixed"])
    return {s: float(np.mean(np.abs(x - 1.0))) for s, x in k.items()}


def test_random_sphere_g2_converges_g1_g4_mixed_do_not():
    ns = [100, 400, 1600, 6400]
    err = [_mean_errors(n) for n in ns]
    g2 = np.array([e["G2"] for e in err])
    # G2 decreases at every refinement; measured: about O(h^2) = O(1/N).
    assert (np.diff(g2) < 0).all()
    slope = np.polyfit(np.log(ns), np.log(g2), 1)[0]
    assert slope < -0.8, slope
    assert g2[-1] < 2e-3
    # G1 and the mixed-area G4 keep an O(1) error (measured ~0.27 and ~0.16).
    for e in err:
        assert e["G1"] > 0.15
        assert e["G4_mixed"] > 0.08
    assert err[-1]["G1"] > 50 * err[-1]["G2"]
    assert err[-1]["G4_mixed"] > 50 * err[-1]["G2"]


# --- libigl cross-checks --------------------------------------------------------


def _circumcentric_voronoi_area(v, f):
    """Pure circumcentric Voronoi area per vertex, from the faces (independent code)."""
    area = np.zeros(v.shape[0])
    for k in range(3):
        i, j, m = f[:, k], f[:, (k + 1) % 3], f[:, (k + 2) % 3]
        # angle at j (opposite edge i-m) and at m (opposite edge i-j)
        def cot(at, p, q):
            a, b = v[p] - v[at], v[q] - v[at]
            return np.einsum("ij,ij->i", a, b) / np.linalg.norm(np.cross(a, b), axis=1)
        eij = np.sum((v[j] - v[i]) ** 2, axis=1)
        eil = np.sum((v[m] - v[i]) ** 2, axis=1)
        np.add.at(area, i, (eij * cot(m, i, j) + eil * cot(j, i, m)) / 8.0)
    return area


@pytest.fixture(scope="module")
def igl():
    return pytest.importorskip("igl")


@pytest.mark.parametrize("mesh", [random_sphere(2000, 11), grid_torus(30, 13, 1.0, 0.35)], ids=["sphere", "torus"])
def test_against_libigl(igl, mesh):
    v, f = mesh
    k = vertex_curvature(v, f, ["defect", "G4_mixed", "H1", "area_mixed", "area_voronoi"])
    assert np.abs(k["defect"] - igl.gaussian_curvature(v, f)).max() < 1e-12
    mass = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_VORONOI).diagonal()
    assert np.allclose(k["area_mixed"], mass, rtol=1e-12, atol=0)
    assert np.allclose(k["G4_mixed"], k["defect"] / mass, rtol=1e-12, atol=1e-14)
    area = _circumcentric_voronoi_area(v, f)
    assert np.allclose(k["area_voronoi"], area, rtol=1e-10, atol=0)
    h = np.linalg.norm(igl.cotmatrix(v, f) @ v, axis=1) / (2.0 * area)
    assert np.allclose(k["H1"], h, rtol=1e-9, atol=1e-12)


def test_random_sphere_has_obtuse_triangles_so_mixed_area_differs():
    v, f = random_sphere(2000, 11)
    k = vertex_curvature(v, f, ["G4", "G4_mixed"])
    assert np.abs(k["G4"] - k["G4_mixed"]).max() > 1e-3


# --- rings: order, bit-equality with ring_curvature ----------------------------


def test_one_rings_order_and_bit_equality_with_ring_curvature():
    v, f = random_sphere(3000, 5)  # valences 3..12 or so
    rings = one_rings(v, f)
    assert len(rings) >= 6 and list(rings) == sorted(rings)
    values = vertex_curvature(v, f, ALL)
    nb = _neighbours(f, v.shape[0])
    seen = np.zeros(v.shape[0], dtype=int)
    for n, (vids, ring) in rings.items():
        assert ring.shape == (vids.shape[0], n) and (np.diff(vids) > 0).all()
        seen[vids] += 1
        # start at the smallest neighbour, every neighbour once
        assert (ring[:, 0] == ring.min(axis=1)).all()
        for m in range(0, vids.shape[0], max(1, vids.shape[0] // 20)):
            assert set(ring[m].tolist()) == nb[vids[m]] and len(set(ring[m].tolist())) == n
        # counter-clockwise about the outward normal
        off = gather_rings(v, vids, ring)
        cross = np.cross(off, np.roll(off, -1, axis=1))
        assert (np.einsum("mnk,mk->mn", cross, v[vids]) > 0).all()
        ref = ring_curvature(off, ALL)
        for s in ALL:
            assert np.array_equal(values[s][vids], ref[s], equal_nan=True), (n, s)
    assert (seen == 1).all()


def test_g5_fixed_by_convention_independent_of_face_listing():
    v, f = random_sphere(800, 9)
    base = vertex_curvature(v, f, ALL)
    rng = np.random.default_rng(0)
    g = f[rng.permutation(f.shape[0])]
    shift = rng.integers(0, 3, g.shape[0])
    g = np.take_along_axis(g, (np.arange(3)[None, :] + shift[:, None]) % 3, axis=1)
    other = vertex_curvature(v, g, ALL)
    for s in ALL:
        assert np.array_equal(base[s], other[s]), s


def test_g5_depends_on_first_neighbour_other_schemes_do_not():
    v, f = random_sphere(400, 2)
    n, (vids, ring) = next(iter(one_rings(v, f).items()))
    r0 = gather_rings(v, vids, ring)
    r1 = np.roll(r0, 1, axis=1)
    a, b = ring_curvature(r0, SEVEN), ring_curvature(r1, SEVEN)
    for s in ["G1", "G2", "G4_mixed", "H1"]:
        assert np.allclose(a[s], b[s], rtol=1e-12)
    assert not np.allclose(a["G5"], b["G5"], rtol=1e-9)


def test_single_and_many_schemes_agree_and_status_function():
    v, f = icosphere(2)
    many, st = vertex_curvature(v, f, SEVEN, return_status=True)
    for s in SEVEN:
        assert np.array_equal(vertex_curvature(v, f, s), many[s])
    assert np.array_equal(vertex_status(v, f), st)
    assert st.dtype == np.uint16 and not st.any()


def test_icosphere_values():
    v, f = icosphere(4)
    k = vertex_curvature(v, f, ["G2", "H1"])
    assert np.abs(k["G2"] - 1).max() < 5e-3
    assert np.abs(k["H1"] - 1).max() < 5e-3


# --- open, non-manifold, unreferenced, degenerate -------------------------------


def test_open_mesh_boundary_vertices_nan_interior_unchanged():
    v, f = icosphere(3)
    closed = vertex_curvature(v, f, ALL)
    keep = (v[f].mean(axis=1)[:, 2] < 0.6)  # cut off a cap
    g = f[keep]
    k, st = vertex_curvature(v, g, ALL, return_status=True)
    boundary_edge_ends = set()
    und = np.sort(np.concatenate([g[:, [0, 1]], g[:, [1, 2]], g[:, [2, 0]]]), axis=1)
    e, c = np.unique(und, axis=0, return_counts=True)
    boundary_edge_ends = set(e[c == 1].ravel().tolist())
    used = set(g.ravel().tolist())
    assert boundary_edge_ends
    for i in range(v.shape[0]):
        if i in boundary_edge_ends:
            assert st[i] == B and all(np.isnan(k[s][i]) for s in ALL)
        elif i not in used:
            assert st[i] == UN and np.isnan(k["G2"][i])
        else:
            assert st[i] == 0
            assert all(k[s][i] == closed[s][i] for s in ALL)


def test_two_spheres_sharing_a_vertex_is_non_manifold():
    v1, f1 = icosphere(2)
    top = int(np.argmax(v1[:, 2]))
    v2 = v1.copy()
    v2[:, 2] = -v2[:, 2] + 2 * v1[top, 2]  # mirror: its bottom vertex touches the top of sphere 1
    bottom = int(np.argmin(v2[:, 2]))
    assert np.allclose(v2[bottom], v1[top])
    f2 = f1[:, [0, 2, 1]] + v1.shape[0]  # mirrored, so reverse to stay outward
    f2 = np.where(f2 == bottom + v1.shape[0], top, f2)
    v = np.concatenate([v1, v2])
    f = np.concatenate([f1, f2])
    k, st = vertex_curvature(v, f, "G2", return_status=True)
    assert st[top] == NM and np.isnan(k[top])
    assert st[bottom + v1.shape[0]] == UN
    ok = np.ones(v.shape[0], dtype=bool)
    ok[[top, bottom + v1.shape[0]]] = False
    assert not st[ok].any() and np.isfinite(k[ok]).all()
    assert top not in {int(x) for r in one_rings(v, f).values() for x in r[0]}


def test_edge_with_three_faces():
    v, f = icosphere(2)
    a, b = int(f[0, 0]), int(f[0, 1])
    w = v.shape[0]
    v2 = np.concatenate([v, [1.5 * (v[a] + v[b])]])
    f2 = np.concatenate([f, [[a, b, w]]])
    k, st = vertex_curvature(v2, f2, SEVEN, return_status=True)
    assert st[a] & NM and st[b] & NM
    assert st[w] == B
    others = np.setdiff1d(np.arange(v.shape[0]), [a, b])
    assert not st[others].any()
    for s in SEVEN:
        assert np.isnan(k[s][[a, b, w]]).all() and np.isfinite(k[s][others]).all()


def test_two_open_fans_at_a_vertex():
    # two triangles touching at vertex 0 only ("bowtie")
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0.0]])
    f = np.array([[0, 1, 2], [0, 3, 4]])
    st = vertex_status(v, f)
    assert st[0] == B | NM
    assert (st[1:] == B).all()


def test_unreferenced_vertex():
    v, f = icosphere(1)
    v2 = np.concatenate([v, [[5.0, 5.0, 5.0]]])
    k, st = vertex_curvature(v2, f, "G2", return_status=True)
    assert st[-1] == UN and np.isnan(k[-1])
    assert np.array_equal(k[:-1], vertex_curvature(v, f, "G2"))
    assert VertexStatus.describe(st[-1]) == "unreferenced"


def test_zero_area_face_is_degenerate():
    v, f = icosphere(2)
    a, b, c = (int(x) for x in f[7])
    v = v.copy()
    v[c] = 0.5 * (v[a] + v[b])  # face 7 becomes flat
    k, st = vertex_curvature(v, f, ALL, return_status=True)
    for i in (a, b, c):
        assert st[i] == DG | VertexStatus.DEGENERATE_TRIANGLE
        assert all(np.isnan(k[s][i]) for s in ALL)
    rest = np.setdiff1d(np.arange(v.shape[0]), [a, b, c])
    assert not st[rest].any() and np.isfinite(k["G2"][rest]).all()
    assert "degenerate_triangle" in VertexStatus.describe(st[a])


def test_coincident_vertices_zero_edge():
    v, f = icosphere(2)
    a, b = int(f[3, 0]), int(f[3, 1])
    v = v.copy()
    v[b] = v[a]
    st = vertex_status(v, f)
    assert st[a] & VertexStatus.ZERO_EDGE and st[b] & VertexStatus.ZERO_EDGE and st[a] & DG


def test_low_valence_closed_fan():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    f = np.array([[0, 1, 2], [0, 2, 1]])
    k, st = vertex_curvature(v, f, "G2", return_status=True)
    assert (st == DG | VertexStatus.LOW_VALENCE).all() and np.isnan(k).all()
    assert one_rings(v, f) == {}


# --- orientation ----------------------------------------------------------------


def test_inconsistent_orientation_names_faces_and_edge():
    v, f = icosphere(2)
    g = f.copy()
    g[17] = g[17, [0, 2, 1]]
    with pytest.raises(ValueError, match=r"faces (\d+) .* and (\d+) .* share edge \(\d+, \d+\)") as exc:
        vertex_curvature(v, g, "G2")
    assert "17" in str(exc.value) and "fix_orientation" in str(exc.value)


def test_fix_orientation_restores_values():
    v, f = icosphere(2)
    base = vertex_curvature(v, f, ALL)
    g = f.copy()
    g[[3, 40, 41]] = g[[3, 40, 41]][:, [0, 2, 1]]
    with pytest.warns(UserWarning, match=r"flipped 3 of 320 faces"):
        k = vertex_curvature(v, g, ALL, fix_orientation=True)
    for s in ALL:
        assert np.array_equal(k[s], base[s])


def test_fix_orientation_keeps_majority():
    v, f = icosphere(2)
    rng = np.random.default_rng(1)
    bad = rng.permutation(f.shape[0])[:200]  # 200 of 320 flipped: the majority is reversed
    g = f.copy()
    g[bad] = g[bad][:, [0, 2, 1]]
    with pytest.warns(UserWarning, match=r"flipped 120 of 320 faces"):
        k = vertex_curvature(v, g, ["defect", "G2", "H1"], fix_orientation=True)
    fixed, n = orient_faces(g, v.shape[0])
    assert n == 120
    assert np.array_equal(np.sort(fixed, axis=1), np.sort(f, axis=1))
    # the majority (reversed) orientation won: every directed edge of `fixed` is reversed in `f`
    def directed(faces):
        return {tuple(e) for e in np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]).tolist()}
    assert directed(fixed) == {(b, a) for a, b in directed(f)}
    base = vertex_curvature(v, f, ["defect", "G2", "H1"])
    for s in base:
        assert np.allclose(k[s], base[s], rtol=1e-12)


def test_moebius_strip_cannot_be_oriented():
    m = 12
    t = 2 * np.pi * np.arange(m) / m
    v = np.concatenate(
        [np.stack([np.cos(t) * (1 + s * np.cos(t / 2)), np.sin(t) * (1 + s * np.cos(t / 2)), s * np.sin(t / 2)], 1)
         for s in (-0.3, 0.3)]
    )
    i = np.arange(m)
    j = (i + 1) % m
    lo, hi = i, i + m
    lo_n = np.where(j == 0, m + 0, j)  # crossing the seam swaps the two borders
    hi_n = np.where(j == 0, 0, j + m)
    f = np.concatenate([np.stack([lo, lo_n, hi_n], 1), np.stack([lo, hi_n, hi], 1)])
    with pytest.raises(ValueError, match="inconsistently oriented"):
        vertex_curvature(v, f, "G2")
    with pytest.raises(ValueError, match="not orientable"):
        vertex_curvature(v, f, "G2", fix_orientation=True)


def test_consistent_mesh_gives_no_warning():
    v, f = icosphere(1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        vertex_curvature(v, f, "G2", fix_orientation=True)


# --- bad input ------------------------------------------------------------------


@pytest.mark.parametrize(
    "faces, pattern",
    [
        ([[0, 1, 2], [0, 2, 12]], r"face 1 = \[0, 2, 12\].*out of range"),
        ([[0, 1, 2], [0, -1, 3]], r"face 1 = \[0, -1, 3\].*negative"),
        ([[0, 1, 2, 3]], r"triangles.*4 vertices per face"),
        ([[0, 1, 2], [0, 1, 2, 3]], r"face 1 has 4 vertices"),
        ([[0, 1, 2], [0.5, 1, 2]], r"face 1 = \[0.5, 1.0, 2.0\].*non-integer"),
        ([[0, 1, 1]], r"face 0 = \[0, 1, 1\] repeats a vertex"),
        (np.zeros((0, 3), dtype=int), r"no faces"),
        ([["a", "b", "c"]], r"integer"),
        ([[True, False, True]], r"integer"),
    ],
)
def test_bad_faces(faces, pattern):
    v = np.random.default_rng(0).standard_normal((12, 3))
    with pytest.raises(ValueError, match=pattern):
        vertex_curvature(v, faces, "G2")


def test_float_faces_with_integer_values_are_accepted():
    v, f = icosphere(1)
    assert np.array_equal(vertex_curvature(v, f.astype(float), "G5"), vertex_curvature(v, f, "G5"))


@pytest.mark.parametrize(
    "vertices, pattern",
    [
        (np.zeros((12, 2)), r"vertices: expected shape \(V, 3\)"),
        (np.zeros((0, 3)), r"no vertices"),
        ("abc", r"vertices"),
    ],
)
def test_bad_vertices(vertices, pattern):
    with pytest.raises(ValueError, match=pattern):
        vertex_curvature(vertices, [[0, 1, 2]], "G2")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_vertex_is_named(bad):
    v, f = icosphere(1)
    v = v.copy()
    v[9, 1] = bad
    with pytest.raises(ValueError, match=r"vertex 9 has a non-finite coordinate"):
        vertex_curvature(v, f, "G2")
    with pytest.raises(ValueError, match=r"vertex 9"):
        validate_mesh(v, f)


def test_unknown_scheme():
    v, f = icosphere(0)
    with pytest.raises(ValueError, match="unknown name 'G7'"):
        vertex_curvature(v, f, ["G2", "G7"])


# --- fan walk: several closed fans, high valence, blocks/threads, wide ids -------


def _bipyramids(lengths, seed):
    """Closed bipyramids glued at their top apex, vertex 0 (outward faces), ids shuffled.

    Returns ``(v, f, glued, rings)``: ``glued`` the id of the shared apex and
    ``rings[i]`` the expected counter-clockwise ring (ids) of bipyramid i's
    bottom apex.  Bipyramid i has its equator (``lengths[i]`` vertices, a unit
    circle) around the direction ``d_i`` at distance 1 from the apex, bottom apex at ``2 d_i``.
    """
    rng = np.random.default_rng(seed)
    pts, faces, bottoms = [np.zeros(3)], [], []
    for i, n in enumerate(lengths):
        d = np.array([np.cos(2.0 * i), np.sin(2.0 * i), 0.3 * i - 0.5])
        d /= np.linalg.norm(d)
        e1 = np.cross(d, [0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.cross(d, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(d, e1)
        t = 2 * np.pi * np.arange(n) / n
        ring = len(pts) + np.arange(n)
        pts += list(d + np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)
        bottom = len(pts)
        pts.append(2 * d)
        # (0, r_j, r_{j+1}) turns about -d: outward at the apex; (b, r_{j+1}, r_j) outward at b
        faces += [[0, ring[j], ring[(j + 1) % n]] for j in range(n)]
        faces += [[bottom, ring[(j + 1) % n], ring[j]] for j in range(n)]
        bottoms.append((bottom, ring[::-1]))
    perm = rng.permutation(len(pts))  # new id of old vertex k: perm[k]
    v = np.empty((len(pts), 3))
    v[perm] = np.array(pts)
    f = perm[np.array(faces)]
    expected = []
    for b, r in bottoms:
        r = perm[r]
        expected.append((int(perm[b]), np.roll(r, -int(np.argmin(r)))))
    return v, f[rng.permutation(len(f))], int(perm[0]), expected


@pytest.mark.parametrize("lengths", [(5,), (4, 4), (3, 3, 3), (3, 5), (4, 6), (3, 6), (5, 5, 7)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_glued_closed_fans_are_non_manifold_only_at_the_shared_vertex(lengths, seed):
    # Every edge has two consistent faces, so only the fan walk sees the problem; cycle
    # lengths that divide the valence (4 + 4, 3 + 3 + 3, 3 + 6) and ones that do not.
    v, f, glued, expected = _bipyramids(lengths, seed)
    k, st = vertex_curvature(v, f, SEVEN, return_status=True)
    others = np.setdiff1d(np.arange(v.shape[0]), [glued])
    assert st[glued] == (0 if len(lengths) == 1 else NM)
    assert not st[others].any()
    for s in SEVEN:
        assert np.isfinite(k[s][others]).all() and np.isnan(k[s][glued]) == (len(lengths) > 1)
    rings = one_rings(v, f)
    where = {int(x): (n, m) for n, (vids, _) in rings.items() for m, x in enumerate(vids)}
    assert (glued in where) == (len(lengths) == 1)
    for b, ring in expected:
        n, m = where[b]
        assert n == len(ring) and np.array_equal(rings[n][1][m], ring)


def test_high_valence_fan_ring_order():
    # valence 300 > 255 (wider rank counters) next to valence-4 vertices
    v, f, apex, expected = _bipyramids((300,), 3)
    rings = one_rings(v, f)
    assert sorted(rings) == [4, 300]
    (b, ring), = expected
    assert np.array_equal(rings[300][0], [apex, b] if apex < b else [b, apex])
    m = int(np.flatnonzero(rings[300][0] == b)[0])
    assert np.array_equal(rings[300][1][m], ring)
    assert not vertex_status(v, f).any()


def test_results_do_not_depend_on_blocks_or_threads(monkeypatch):
    import curvature._topology as _topology

    v, f = random_sphere(600, 4)
    cut = f[v[f].mean(axis=1)[:, 2] < 0.7]  # with boundary: also the edge-pairing path
    for faces in (f, cut):
        ref_rings, ref_st = one_rings(v, faces, return_status=True)
        ref = vertex_curvature(v, faces, ALL, n_threads=1)
        monkeypatch.setattr(_topology, "_BLOCK", 7)  # many blocks per valence
        monkeypatch.setattr(_topology, "_THREADS_FROM", 0)  # threads even on a small mesh
        rings, st = one_rings(v, faces, return_status=True)
        assert np.array_equal(st, ref_st) and list(rings) == list(ref_rings)
        for n in rings:
            assert all(np.array_equal(a, b) for a, b in zip(rings[n], ref_rings[n]))
        for threads in (1, 2, 3):
            out = vertex_curvature(v, faces, ALL, n_threads=threads)
            for s in ALL:
                assert np.array_equal(out[s], ref[s], equal_nan=True), (threads, s)
        monkeypatch.undo()


def test_vertex_ids_wider_than_the_packed_sort_key():
    # more than 2^21 vertices: three ids no longer fit one 64-bit key (lexsort path)
    v, f = random_sphere(300, 8)
    ref_rings, ref_st = one_rings(v, f, return_status=True)
    ref = vertex_curvature(v, f, SEVEN)
    big = 2**21 + 5
    ids = np.random.default_rng(0).choice(big, v.shape[0], replace=False)
    vb = np.zeros((big, 3))
    vb[ids] = v
    rings, st = one_rings(vb, ids[f], return_status=True)
    assert list(rings) == list(ref_rings)
    unused = np.ones(big, dtype=bool)
    unused[ids] = False
    assert (st[unused] == UN).all() and np.array_equal(st[ids], ref_st)
    for n, (vids, ring) in rings.items():
        order = np.argsort(ids[ref_rings[n][0]])
        assert np.array_equal(vids, ids[ref_rings[n][0]][order])
        # same cyclic ring, started at the smallest (new) id
        exp = ids[ref_rings[n][1][order]]
        start = np.argmin(exp, axis=1)
        exp = np.take_along_axis(exp, (start[:, None] + np.arange(n)) % n, axis=1)
        assert np.array_equal(ring, exp)
    out = vertex_curvature(vb, ids[f], SEVEN)
    for vids, ring in rings.values():
        exact = ring_curvature(gather_rings(vb, vids, ring), SEVEN)
        assert all(np.array_equal(out[s][vids], exact[s]) for s in SEVEN)
    for s in ["G1", "H1", "G4_mixed"]:  # other ring starts: equal up to rounding
        assert np.allclose(out[s][ids], ref[s], rtol=1e-12, atol=0) and np.isnan(out[s][unused]).all()


def test_duplicate_face_is_named_in_a_warning():
    import curvature

    V, F = curvature.generate.icosphere(1)
    F2 = np.vstack([F, F[3:4, [1, 2, 0]]])
    with pytest.warns(UserWarning, match=rf"face {len(F)} = .* uses the same vertices as face 3"):
        out, st = curvature.vertex_curvature(V, F2, "G2", return_status=True)
    assert np.isnan(out[F[3]]).all()
    assert all(curvature.VertexStatus.describe(c) == "non_manifold" for c in st[F[3]])
