"""Real meshes (tests/data, see its README): every file reads; libigl agreement; Gauss-Bonnet.

libigl conventions used here: ``igl.gaussian_curvature`` is the angle defect ``2 pi - sum theta``
at every vertex (boundary ones too); ``igl.massmatrix(..., MASSMATRIX_TYPE_VORONOI)`` is Meyer et
al.'s mixed Voronoi area; ``igl.cotmatrix`` is ``L_ij = (cot a_ij + cot b_ij) / 2``, so
``HN = -M^-1 L V`` is the mean-curvature normal ``2 H n`` (pointing out of a sphere).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import curvature
from curvature import VertexStatus
from curvature.io import read_mesh

DATA = Path(__file__).parents[1] / "data"
REAL = ["scan_face_crop.ply", "airplane.ply", "ant.ply", "nut.ply"]
CLOSED = {"ant.ply": 30, "nut.ply": 0}  # Euler characteristic
TOPOLOGY = VertexStatus.BOUNDARY | VertexStatus.NON_MANIFOLD | VertexStatus.UNREFERENCED

#: file -> (vertices, faces) it must read as, or the one-line error it must give
EXPECTED = {
    "scan_face_crop.ply": (1990, 3618),
    "airplane.ply": (1335, 2452),
    "ant.ply": (486, 912),
    "nut.ply": (523, 1046),
    "negative_indices.obj": (6, 8),
    "vertex_colours.obj": (9, 12),
    "quads.off": (8, 12),
    "polygon_pyramid.off": (6, 8),
    "jittered_copies.stl": (237, 80),  # float32 rounding makes 3 of the jittered copies coincide
    "cut_header.ply": r"cut_header\.ply: incomplete PLY header \(no 'end_header' line before the end of the file\)$",
    "huge_index.obj": r"huge_index\.obj: line 5: 'f 1 2 123456789012345678901': vertex index "
                      r"123456789012345678901 is out of range$",
}


def _path(name):
    p = DATA / name
    if not p.exists():
        pytest.skip(f"{name} is not in tests/data (see its README)")
    return p


def _read(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_mesh(_path(name))


def test_the_corpus_is_small_and_documented():
    files = sorted(p.name for p in DATA.iterdir() if p.name != "README.md")
    assert sum((DATA / f).stat().st_size for f in files) <= 1 << 20
    readme = (DATA / "README.md").read_text()
    assert all(f"`{f}`" in readme for f in files), [f for f in files if f"`{f}`" not in readme]
    assert set(files) <= set(EXPECTED), set(files) - set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_file_reads_or_gives_its_one_line(name):
    want = EXPECTED[name]
    if isinstance(want, str):
        with pytest.raises(ValueError, match=want):
            read_mesh(_path(name))
        return
    v, f = _read(name)
    assert (v.shape, f.shape) == ((want[0], 3), (want[1], 3))
    assert v.dtype == np.float64 and f.dtype == np.int64


def _euler(f):
    edges = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    return np.unique(f).shape[0] - edges.shape[0] + f.shape[0]


def _angle_sums(v, f):
    """``(V,)`` sum of the triangle angles at each vertex."""
    total = np.zeros(v.shape[0])
    for k in range(3):
        a, b, c = v[f[:, k]], v[f[:, (k + 1) % 3]], v[f[:, (k + 2) % 3]]
        u, w = b - a, c - a
        ang = np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))
        np.add.at(total, f[:, k], ang)
    return total


def test_problem_files_read_right():
    v, f = _read("negative_indices.obj")
    assert np.array_equal(v, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]])
    g, st = curvature.vertex_curvature(v, f, "defect", return_status=True)
    assert not st.any() and np.allclose(g, 2 * np.pi - 4 * np.pi / 3, rtol=1e-14)  # four 60-degree angles
    assert np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6 == pytest.approx(4 / 3)

    v, f = _read("vertex_colours.obj")
    assert np.array_equal(v[8], [9, 9, 9])
    g, st = curvature.vertex_curvature(v, f, "defect", return_status=True)
    assert np.allclose(g[:8], np.pi / 2, rtol=1e-14) and st[8] == VertexStatus.UNREFERENCED and not st[:8].any()

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # quads: no warning
        v, f = read_mesh(_path("quads.off"))
    assert np.allclose(curvature.vertex_curvature(v, f, "defect"), np.pi / 2, rtol=1e-14)

    with pytest.warns(UserWarning, match=r"fan-triangulated 1 polygon cell \(1 with 5 vertices\) into 3 triangles"):
        v, f = read_mesh(_path("polygon_pyramid.off"))
    assert curvature.vertex_curvature(v, f, "defect").sum() == pytest.approx(4 * np.pi, rel=1e-13)

    v, f = read_mesh(_path("jittered_copies.stl"), merge_duplicates=1e-6)
    assert v.shape == (42, 3) and f.shape == (80, 3)
    g, st = curvature.vertex_curvature(v, f, "defect", return_status=True)
    assert not st.any() and g.sum() == pytest.approx(4 * np.pi, abs=1e-5)


def test_real_meshes_have_the_features_they_are_here_for():
    """What the README promises: an obtuse-heavy scan with S_p <= 0, boundary, non-manifold edges."""
    counts = {}
    for name in REAL:
        v, f = _read(name)
        _, st = curvature.vertex_curvature(v, f, "defect", return_status=True)
        counts[name] = {flag.name: int((st & flag != 0).sum()) for flag in VertexStatus if flag}
    scan = counts["scan_face_crop.ply"]
    assert scan["NONPOSITIVE_AREA"] == 6 and scan["BOUNDARY"] == 358 and scan["UNREFERENCED"] == 2
    assert counts["airplane.ply"]["NON_MANIFOLD"] == 8 and counts["airplane.ply"]["BOUNDARY"] == 217
    assert counts["ant.ply"]["NONPOSITIVE_AREA"] == 54 and counts["ant.ply"]["BOUNDARY"] == 0
    assert counts["nut.ply"]["BOUNDARY"] == 0


@pytest.mark.parametrize("name", REAL)
def test_gauss_bonnet(name):
    """Closed: sum of defects = 2 pi chi.  With boundary: interior defects + boundary turning
    (pi - angle sum) = 2 pi chi.  Needs a manifold mesh (airplane: only its interior is checked)."""
    v, f = _read(name)
    defect, st = curvature.vertex_curvature(v, f, "defect", return_status=True)
    chi = _euler(f)
    if name in CLOSED:
        assert chi == CLOSED[name] and not (st & TOPOLOGY).any()
        assert defect.sum() == pytest.approx(2 * np.pi * chi, abs=1e-10 * f.shape[0])
        return
    if (st & VertexStatus.NON_MANIFOLD).any():
        interior = (st & TOPOLOGY) == 0
        assert np.isfinite(defect[interior]).all()  # non-manifold: Gauss-Bonnet does not apply
        return
    interior, boundary = (st & TOPOLOGY) == 0, (st & VertexStatus.BOUNDARY) != 0
    assert np.isfinite(defect[interior]).all() and np.isnan(defect[boundary]).all()
    turning = np.pi - _angle_sums(v, f)[boundary]
    assert defect[interior].sum() + turning.sum() == pytest.approx(2 * np.pi * chi, abs=1e-10 * f.shape[0])


def _igl(v, f):
    igl = pytest.importorskip("igl")
    k = igl.gaussian_curvature(v, f)
    m = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_VORONOI).diagonal()
    with np.errstate(invalid="ignore", divide="ignore"):  # unreferenced vertices: 0 / 0
        hn = -(igl.cotmatrix(v, f) @ v) / m[:, None]
    n = igl.per_vertex_normals(v, f)
    return k, m, hn, n


@pytest.mark.parametrize("name", REAL)
def test_defect_and_g4_mixed_match_libigl(name):
    v, f = _read(name)
    vals, st = curvature.vertex_curvature(v, f, ["defect", "G4_mixed", "area_mixed"], return_status=True)
    k, m, _, _ = _igl(v, f)
    interior = (st & TOPOLOGY) == 0
    assert interior.sum() > 400
    np.testing.assert_allclose(vals["defect"][interior], k[interior], rtol=0, atol=1e-13)
    np.testing.assert_allclose(vals["area_mixed"][interior], m[interior], rtol=1e-13)
    ok = interior & np.isfinite(vals["G4_mixed"])
    assert ok.sum() == interior.sum() - int(((st & VertexStatus.NONPOSITIVE_MIXED_AREA) != 0).sum())
    ref = k[ok] / m[ok]
    err = np.abs(vals["G4_mixed"][ok] - ref) / np.maximum(np.abs(ref), 1e-300)
    # relative to the value, up to the cancellation bound of the defect itself (eps * 2 pi / |defect|)
    bound = 1e-12 + 8 * np.finfo(float).eps * 2 * np.pi / np.maximum(np.abs(k[ok]), 1e-300)
    assert (err <= bound).all(), (name, float(err.max()))


@pytest.mark.skipif("H_mixed" not in curvature.SCHEMES, reason="H_mixed is not a scheme yet")
@pytest.mark.parametrize("name", REAL)
def test_h_mixed_matches_libigl_signed_mean_curvature(name):
    """H = 0.5 |HN|, positive where HN points along the outward vertex normal (as on a sphere)."""
    v, f = _read(name)
    h, st = curvature.vertex_curvature(v, f, "H_mixed", return_status=True)
    _, _, hn, n = _igl(v, f)
    size = np.linalg.norm(hn, axis=1)
    cos = np.einsum("ij,ij->i", hn, n) / np.maximum(size, 1e-300)
    ref = 0.5 * np.sign(cos) * size
    ok = ((st & TOPOLOGY) == 0) & np.isfinite(h)
    assert ok.sum() > 400
    np.testing.assert_allclose(np.abs(h[ok]), np.abs(ref[ok]), rtol=1e-10, atol=1e-12 * np.abs(ref[ok]).max())
    # the sign is meaningful where HN is not nearly tangent and not round-off (flat parts of the nut)
    clear = ok & (np.abs(cos) > 0.2) & (size > 1e-9 * size[ok].max())
    assert clear.sum() > 0.5 * ok.sum()
    assert np.array_equal(np.sign(h[clear]), np.sign(ref[clear]))


def test_h_mixed_sign_convention_on_a_sphere():
    """The reference itself: positive on an outward sphere, negative once the faces are flipped."""
    v, f = curvature.generate.icosphere(3)
    _, _, hn, n = _igl(v, f)
    assert (np.einsum("ij,ij->i", hn, n) > 0).all()
    if "H_mixed" in curvature.SCHEMES:
        assert (curvature.vertex_curvature(v, f, "H_mixed") > 0).all()
        assert (curvature.vertex_curvature(v, f[:, ::-1], "H_mixed") < 0).all()


@pytest.mark.parametrize("name", ["scan_face_crop.ply", "ant.ply"])
def test_no_finite_value_over_a_nonpositive_area(name):
    """Issue 11's silent wrong numbers: where S_p <= 0, G2/G3/G4/H1/G5 are NaN with the reason."""
    v, f = _read(name)
    names = [s for s in ("G2", "G3", "G4", "G5", "H1") if s in curvature.SCHEMES]
    vals, st = curvature.vertex_curvature(v, f, ["area_voronoi", *names], return_status=True)
    interior = (st & TOPOLOGY) == 0
    bad = interior & (vals["area_voronoi"] <= 0)
    assert bad.sum() > 0
    assert ((st[bad] & VertexStatus.NONPOSITIVE_AREA) != 0).all()
    for s in names:
        assert np.isnan(vals[s][bad]).all(), s
        assert np.isfinite(vals[s][interior & ~bad & (st == 0)]).all(), s
