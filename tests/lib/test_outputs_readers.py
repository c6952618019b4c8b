"""Outputs others can open: .vtp / .vtu for ParaView, and a PLY whose every field trimesh, PyVista and meshio
read back; missing extras are one line naming the extra, before the mesh is read."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import _extras
from curvature.cli import main
from curvature.schemes import DEFAULT_SCHEMES

meshio = pytest.importorskip("meshio")


@pytest.fixture(scope="module")
def open_sphere():
    """An icosphere with one face removed (three boundary vertices: NaN, status BOUNDARY) and its values."""
    V, F = curvature.generate.icosphere(3)
    F = F[1:]
    values, status = curvature.vertex_curvature(V, F, list(DEFAULT_SCHEMES), return_status=True)
    assert np.isnan(values["G2"]).sum() == 3 and (status != 0).sum() == 3
    return V, F, values, status


def _check(fields, V, values, status, points):
    np.testing.assert_allclose(np.asarray(points, dtype=float), V, rtol=0, atol=0)
    for k, want in values.items():
        np.testing.assert_array_equal(np.asarray(fields[k]), want, err_msg=k)
    np.testing.assert_array_equal(np.asarray(fields["status"]), status)


@pytest.mark.parametrize("ext", [".vtp", ".vtu"])
def test_a_vtk_output_read_back_by_pyvista_has_every_schemes_point_array(tmp_path, open_sphere, ext):
    pv = pytest.importorskip("pyvista")
    V, F, values, status = open_sphere
    path = tmp_path / f"values{ext}"
    curvature.write_vertex_values(path, V, F, values, status)
    m = pv.read(path)
    assert m.n_points == V.shape[0] and m.n_cells == F.shape[0]
    assert list(m.point_data.keys()) == [*DEFAULT_SCHEMES, "status"]
    _check(m.point_data, V, values, status, m.points)
    assert m.point_data["status"].dtype == np.uint32
    if ext == ".vtp":
        assert type(m).__name__ == "PolyData"
        np.testing.assert_array_equal(m.regular_faces, F)
    else:
        r = meshio.read(path)
        _check(r.point_data, V, values, status, r.points)
        np.testing.assert_array_equal(r.cells_dict["triangle"], F)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temp file left


def test_the_ply_output_keeps_every_field_for_trimesh_pyvista_and_meshio(tmp_path, open_sphere):
    trimesh = pytest.importorskip("trimesh")
    pv = pytest.importorskip("pyvista")
    V, F, values, status = open_sphere
    path = tmp_path / "values.ply"
    curvature.write_vertex_values(path, V, F, values, status)
    r = meshio.read(path)
    _check(r.point_data, V, values, status, r.points)
    # trimesh's PLY loader keeps non-standard vertex properties in the raw element table only
    t = trimesh.load(path, process=False)
    raw = t.metadata["_ply_raw"]["vertex"]["data"]
    _check({k: raw[k] for k in raw.dtype.names}, V, values, status, t.vertices)
    np.testing.assert_array_equal(t.faces, F)
    # PyVista through meshio (file_format=): VTK's own PLY reader drops them (see write_vertex_values)
    p = pv.read(path, file_format="ply")
    _check(p.point_data, V, values, status, p.points)


def test_cli_writes_vtp_with_the_default_schemes_and_status(tmp_path, sphere_obj):
    pv = pytest.importorskip("pyvista")
    out = tmp_path / "v.vtp"
    assert main([str(sphere_obj), "--out", str(out)]) == 0
    m = pv.read(out)
    assert list(m.point_data.keys()) == [*DEFAULT_SCHEMES, "status"]
    assert "H1_signed" in m.point_data


@pytest.fixture
def sphere_obj(tmp_path):
    V, F = curvature.generate.icosphere(2)
    path = tmp_path / "sphere.obj"
    path.write_text("".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in V.tolist()) + "".join(f"f {a + 1} {b + 1} {c + 1}\n"
                                                                                 for a, b, c in F))
    return path


@pytest.mark.parametrize("argv, extra, module", [
    (["--plot", "{tmp}/m.png"], "plot", "matplotlib"),
    (["--out", "{tmp}/m.vtp"], "vtk", "pyvista"),
])
def test_a_missing_extra_is_one_line_naming_it_before_the_mesh_is_read(tmp_path, capsys, monkeypatch, argv, extra,
                                                                       module):
    real = _extras._absent
    monkeypatch.setattr(_extras, "_absent", lambda m: m == module or real(m))
    argv = [a.format(tmp=tmp_path) for a in argv]
    # the mesh does not exist: reading it first would be exit 1 "cannot read", not exit 2 naming the extra
    assert main([str(tmp_path / "missing.obj"), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"the {extra!r} extra: pip install 'discrete-curvature[{extra}]'" in err, err
    assert module in err and not list(tmp_path.iterdir())


def test_writing_vtp_without_pyvista_from_the_library_names_the_extra(tmp_path, monkeypatch, open_sphere):
    real = _extras._absent
    monkeypatch.setattr(_extras, "_absent", lambda m: m == "pyvista" or real(m))
    V, F, values, status = open_sphere
    with pytest.raises(_extras.MissingExtra, match=r"writing \.vtp needs pyvista, from the 'vtk' extra"):
        curvature.write_vertex_values(tmp_path / "x.vtp", V, F, values, status)
    assert not list(tmp_path.iterdir())
    curvature.write_vertex_values(tmp_path / "x.vtu", V, F, values, status)  # meshio only: still works
