"""Mesh files in (OBJ, PLY, OFF, STL) and per-vertex values out (PLY, CSV)."""

from __future__ import annotations

import csv
import warnings

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from curvature.generate import icosphere  # noqa: E402
from curvature.io import merge_duplicate_vertices, read_mesh, write_vertex_values  # noqa: E402
from curvature.mesh import VertexStatus, vertex_curvature  # noqa: E402


@pytest.fixture(scope="module")
def sphere():
    return icosphere(2)


@pytest.mark.parametrize("ext", ["obj", "ply", "off", "stl"])
def test_roundtrip_formats(tmp_path, sphere, ext):
    v, f = sphere
    path = tmp_path / f"s.{ext}"
    meshio.write(path, meshio.Mesh(v, [("triangle", f)]))
    v2, f2 = read_mesh(path)
    assert v2.dtype == np.float64 and f2.dtype == np.int64
    assert v2.shape == v.shape and f2.shape == f.shape
    k, st = vertex_curvature(v2, f2, ["defect", "G2"], return_status=True)
    assert not st.any()
    assert abs(k["defect"].sum() - 4 * np.pi) < 1e-9
    # same surface: compare per vertex after matching coordinates (STL stores float32)
    ref = vertex_curvature(v, f, "G2")
    d = np.linalg.norm(v2[:, None, :] - v[None, :, :], axis=2)
    match = d.argmin(axis=1)
    assert np.allclose(k["G2"], ref[match], rtol=1e-4 if ext == "stl" else 1e-9)


def test_stl_without_merging_has_no_rings(tmp_path, sphere):
    v, f = sphere
    path = tmp_path / "s.stl"
    meshio.write(path, meshio.Mesh(v, [("triangle", f)]))
    vm, fm = read_mesh(path, merge_duplicates=False)
    # meshio itself may already merge exact duplicates; split them again to test our merge
    split_v = vm[fm].reshape(-1, 3)
    split_f = np.arange(split_v.shape[0]).reshape(-1, 3)
    st = vertex_curvature(split_v, split_f, "G2", return_status=True)[1]
    assert (st == VertexStatus.BOUNDARY).all()
    mv, mf = merge_duplicate_vertices(split_v, split_f)
    assert mv.shape == v.shape and not vertex_curvature(mv, mf, "G2", return_status=True)[1].any()


def test_merge_drops_collapsed_faces():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0.0], [-0.0, 0, 0]])
    f = np.array([[0, 1, 2], [0, 3, 2], [1, 3, 2]])
    with pytest.warns(UserWarning, match="collapsed 1 faces"):
        mv, mf = merge_duplicate_vertices(v, f)
    assert mv.shape == (3, 3)
    assert np.array_equal(mf, [[0, 1, 2], [0, 1, 2]])


def test_quads_are_triangulated(tmp_path):
    c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])
    path = tmp_path / "cube.obj"
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in c) + "".join(
        "f " + " ".join(str(i + 1) for i in q) + "\n" for q in quads))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # quads are split silently
        v, f = read_mesh(path)
    assert f.shape == (12, 3)
    k = vertex_curvature(v, f, "defect", fix_orientation=True)
    assert np.allclose(k, np.pi / 2) and abs(k.sum() - 4 * np.pi) < 1e-12


def _obj(path, vertices, faces):
    path.write_text("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in vertices)
                    + "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in faces))
    return path


def test_pentagon_among_triangles_is_fan_triangulated(tmp_path):
    """A closed pentagonal pyramid: five triangles and a pentagonal base."""
    t = 2 * np.pi * np.arange(5) / 5
    v = np.vstack([np.column_stack([np.cos(t), np.sin(t), np.zeros(5)]), [[0.0, 0.0, 1.0]]])
    sides = [[k, (k + 1) % 5, 5] for k in range(5)]
    base = [4, 3, 2, 1, 0]  # clockwise seen from +z: outward on the bottom
    path = _obj(tmp_path / "pyramid.obj", v, sides[:2] + [base] + sides[2:])
    with pytest.warns(UserWarning, match=r"pyramid\.obj: fan-triangulated 1 polygon cell \(1 with 5 vertices\) into 3 triangles"):
        rv, rf = read_mesh(path)
    assert np.array_equal(rf, sides[:2] + [[4, 3, 2], [4, 2, 1], [4, 1, 0]] + sides[2:])  # file order kept
    values, status = vertex_curvature(rv, rf, ["defect", "G2"], return_status=True)
    assert not status.any() and np.isfinite(values["G2"]).all()  # closed: no boundary vertex
    assert values["defect"].sum() == pytest.approx(4 * np.pi, rel=1e-13)  # Gauss-Bonnet, chi = 2


def test_polygon_sizes_are_counted(tmp_path):
    v = [[np.cos(a), np.sin(a), 0.0] for a in 2 * np.pi * np.arange(6) / 6] + [[3.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    path = _obj(tmp_path / "poly.obj", v, [[0, 1, 2, 3, 4, 5], [0, 6, 1, 2, 3], [0, 1, 7]])
    with pytest.warns(UserWarning, match=r"2 polygon cells \(1 with 5 vertices, 1 with 6 vertices\) into 7 triangles"):
        _, f = read_mesh(path)
    assert f.shape == (8, 3)


def test_lines_and_vertices_are_skipped_with_a_warning(tmp_path, sphere):
    v, f = sphere
    path = tmp_path / "mixed.vtk"
    cells = [("triangle", f), ("line", np.array([[0, 1], [1, 2]])), ("vertex", np.array([[3]]))]
    meshio.write(path, meshio.Mesh(v, cells))
    with pytest.warns(UserWarning, match=r"mixed\.vtk: skipped 2 'line' cells, 1 'vertex' cell \(not surface polygons\)"):
        rv, rf = read_mesh(path)
    assert np.array_equal(rf, f) and np.array_equal(rv, v)


def test_missing_file(tmp_path):
    p = tmp_path / "nope.obj"
    with pytest.raises(ValueError, match=r"nope\.obj: no such file"):
        read_mesh(p)


def test_directory(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        read_mesh(tmp_path)


@pytest.mark.parametrize(
    "name, content",
    [
        ("bad.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n"),
        ("bad.off", b"this is not an off file\n\x00\x01"),
        ("bad.stl", b"\x00" * 10),
        ("bad.xyz123", b"1 2 3\n"),
    ],
)
def test_corrupt_or_unknown_file(tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        read_mesh(p)


def test_file_without_triangles(tmp_path):
    p = tmp_path / "points.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n")
    with pytest.raises(ValueError, match=r"points\.obj: the file holds no triangles"):
        read_mesh(p)


def _open_sphere():
    v, f = icosphere(2)
    return v, f[v[f].mean(axis=1)[:, 2] < 0.7]


def test_write_ply_vertex_properties(tmp_path):
    v, f = _open_sphere()
    vals, st = vertex_curvature(v, f, ["G2", "G4_mixed", "H1"], return_status=True)
    assert st.any()
    p = tmp_path / "out.ply"
    write_vertex_values(p, v, f, vals, st)
    m = meshio.read(p)
    assert np.array_equal(m.points, v)
    assert np.array_equal(m.cells_dict["triangle"], f)
    for s in vals:
        assert np.array_equal(m.point_data[s], vals[s], equal_nan=True)
    assert np.array_equal(m.point_data["status"], st)


def test_write_csv(tmp_path):
    v, f = _open_sphere()
    vals, st = vertex_curvature(v, f, ["G2", "G5"], return_status=True)
    p = tmp_path / "out.csv"
    write_vertex_values(p, v, f, vals, st)
    with open(p, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["vertex", "x", "y", "z", "G2", "G5", "status", "reason"]
    body = rows[1:]
    assert len(body) == v.shape[0]
    assert [int(r[0]) for r in body] == list(range(v.shape[0]))
    xyz = np.array([[float(x) for x in r[1:4]] for r in body])
    assert np.array_equal(xyz, v)
    g2 = np.array([float(r[4]) for r in body])
    assert np.array_equal(g2, vals["G2"], equal_nan=True)
    assert [int(r[6]) for r in body] == st.tolist()
    assert {r[7] for r in body if int(r[6])} == {"boundary"} or "boundary" in {r[7] for r in body}
    assert all(r[7] == "ok" for r in body if int(r[6]) == 0)


def test_write_unknown_extension_and_bad_length(tmp_path, sphere):
    v, f = sphere
    vals = {"G2": np.zeros(v.shape[0])}
    with pytest.raises(ValueError, match="unsupported output format"):
        write_vertex_values(tmp_path / "x.vtk", v, f, vals)
    with pytest.raises(ValueError, match=r"values\['G2'\] has shape"):
        write_vertex_values(tmp_path / "x.csv", v, f, {"G2": np.zeros(3)})


def test_obj_with_normals_and_texture_coordinates_is_read(tmp_path):
    """meshio refuses OBJs whose vt/vn counts differ from v; read_mesh reads their geometry."""
    from curvature import read_mesh, vertex_curvature

    text = ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1",
            "vt 0 0", "vn 0 0 -1", "vn 0 0 1",
            "f 1/1/1 4/1/1 3/1/1 2/1/1", "f 5//2 6//2 7//2 8//2", "f 1 2 6 5",
            "f -7 -6 -2 -3",  # relative indices: 2 3 7 6
            "f 3/1 4/1 8/1 7/1", "f 4 1 5 8"]  # fmt: skip
    p = tmp_path / "cube.obj"
    p.write_text("\n".join(text) + "\n")
    V, F = read_mesh(p)
    assert V.shape == (8, 3) and F.shape == (12, 3)
    np.testing.assert_allclose(vertex_curvature(V, F, "defect"), np.pi / 2, rtol=1e-14)
    p.write_text("v 0 0 0\nvn 0 0 1\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ValueError, match=r"cube\.obj: a face refers to a vertex that does not exist"):
        read_mesh(p)
