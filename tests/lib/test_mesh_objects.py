"""Mesh objects in and out: trimesh and PyVista meshes give the values of their (V, F) arrays; the pointwise
entry points and their default schemes; attaching results to the objects."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import curvature
from curvature.schemes import DEFAULT_SCHEMES, PREFERRED, SchemeError

trimesh = pytest.importorskip("trimesh")
ALL = [n for n in curvature.SCHEMES]


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_a_trimesh_icosphere_gives_the_values_of_its_arrays():
    m = trimesh.creation.icosphere(subdivisions=3)
    V, F = np.array(m.vertices), np.array(m.faces)
    got, st = curvature.vertex_curvature(m, ALL, return_status=True)
    want, st2 = curvature.vertex_curvature(V, F, ALL, return_status=True)
    _same(got, want)
    np.testing.assert_array_equal(st, st2)
    np.testing.assert_array_equal(curvature.vertex_status(m), curvature.vertex_status(V, F))
    r1, r2 = curvature.one_rings(m), curvature.one_rings(V, F)
    assert r1.keys() == r2.keys() and all(np.array_equal(r1[n][1], r2[n][1]) for n in r1)
    # analytic truth on the unit sphere, outward faces: K = 1, H = +1
    assert np.abs(curvature.gaussian_curvature(m) - 1).max() < 0.02
    assert np.abs(curvature.mean_curvature(m) - 1).max() < 0.02


def test_a_pyvista_sphere_gives_the_values_of_its_arrays():
    pv = pytest.importorskip("pyvista")
    s = pv.Sphere(radius=2.0, theta_resolution=24, phi_resolution=24)
    V, F = np.asarray(s.points), np.asarray(s.regular_faces)
    _same(curvature.vertex_curvature(s, ALL), curvature.vertex_curvature(V, F, ALL))
    np.testing.assert_array_equal(curvature.vertex_status(s), curvature.vertex_status(V, F))
    K = curvature.gaussian_curvature(s)
    np.testing.assert_array_equal(K, curvature.gaussian_curvature(V, F))
    # radius 2: K = 1/4 and H = +1/2 (PyVista orients the sphere outward); a UV sphere is far from regular, so
    # only the median is checked tightly
    assert abs(np.median(K) - 0.25) < 0.01 and abs(np.median(curvature.mean_curvature(s)) - 0.5) < 0.01


def test_any_object_with_vertices_and_faces_is_a_mesh():
    class Mesh:
        def __init__(self, v, f):
            self.vertices, self.faces = v, f

    V, F = curvature.generate.icosphere(2)
    np.testing.assert_array_equal(curvature.vertex_curvature(Mesh(V.tolist(), F.tolist()), "G5"),
                                  curvature.vertex_curvature(V, F, "G5"))


def test_passing_arrays_imports_neither_library():
    code = ("import sys, curvature; V, F = curvature.generate.icosphere(1); curvature.gaussian_curvature(V, F); "
            "curvature.vertex_curvature(V, F, 'G2'); "
            "print([m for m in ('pyvista', 'vtk', 'vtkmodules') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_non_triangles_and_non_surfaces_are_refused_in_one_line():
    pv = pytest.importorskip("pyvista")
    with pytest.raises(ValueError, match=r"^mesh: pyvista.PolyData face 0 has 4 vertices .*mesh.triangulate\(\)"):
        curvature.vertex_curvature(pv.Plane(i_resolution=2, j_resolution=2), "G2")
    # a triangulated copy works: K = 0 at the one interior vertex of the flat 2 x 2 grid, NaN on the boundary
    k = curvature.vertex_curvature(pv.Plane(i_resolution=2, j_resolution=2).triangulate(), "G2")
    assert np.isnan(k).sum() == 8 and np.nanmax(np.abs(k)) < 1e-15
    strips = pv.Sphere().strip()
    with pytest.raises(ValueError, match="triangle strips; call mesh.triangulate"):
        curvature.gaussian_curvature(strips)
    with pytest.raises(ValueError, match="is not a surface"):
        curvature.vertex_status(pv.ImageData(dimensions=(3, 3, 3)))
    with pytest.raises(ValueError) as info:
        curvature.vertex_curvature(pv.Plane(), "G2")
    assert "\n" not in str(info.value) and "(100 of 100 faces are not triangles)" in str(info.value)


def test_argument_mistakes_are_one_line():
    m = trimesh.creation.icosphere(subdivisions=1)
    V, F = np.array(m.vertices), np.array(m.faces)
    with pytest.raises(TypeError, match="missing scheme"):
        curvature.vertex_curvature(m)
    with pytest.raises(TypeError, match="missing faces"):
        curvature.vertex_curvature(V, scheme="G2")
    with pytest.raises(TypeError, match="not with faces too"):
        curvature.vertex_curvature(m, F, "G2")
    with pytest.raises(TypeError, match="pass no faces"):
        curvature.vertex_status(m, F)
    with pytest.raises(TypeError, match="trimesh.PointCloud is not a triangle mesh"):
        curvature.gaussian_curvature(trimesh.PointCloud(V))
    with pytest.raises(TypeError, match=r"trimesh.Scene is not a triangle mesh .*scene.to_geometry\(\)"):
        curvature.vertex_curvature(trimesh.Scene(m), "G2")
    with pytest.raises(SchemeError, match="'H1' estimates H, not K"):
        curvature.gaussian_curvature(m, scheme="H1")
    with pytest.raises(SchemeError, match="estimates K, not H"):
        curvature.mean_curvature(m, scheme="G2")
    with pytest.raises(SchemeError, match="two names"):
        curvature.principal_curvatures(m, schemes=("k_min",))


def test_the_pointwise_entry_points_use_the_documented_defaults():
    V, F = curvature.generate.random_sphere(2000, seed=1)
    full = curvature.vertex_curvature(V, F, list(PREFERRED.values()))
    np.testing.assert_array_equal(curvature.gaussian_curvature(V, F), full["G2"])
    np.testing.assert_array_equal(curvature.mean_curvature(V, F), full["H1_signed"])
    lo, hi, st = curvature.principal_curvatures(V, F, return_status=True)
    np.testing.assert_array_equal(lo, full["k_min_signed"])
    np.testing.assert_array_equal(hi, full["k_max_signed"])
    np.testing.assert_array_equal(st, curvature.vertex_status(V, F))
    assert PREFERRED == {"K": "G2", "H": "H1_signed", "k_min": "k_min_signed", "k_max": "k_max_signed"}
    # signed by default: turning the faces inward flips H and the principal pair, not K
    np.testing.assert_allclose(curvature.mean_curvature(V, F[:, ::-1]), -full["H1_signed"], rtol=1e-12)
    # the reversed ring sums its angles in the other order: the defect's rounding, eps * 2 pi / defect ~ 1e-12 here
    np.testing.assert_allclose(curvature.gaussian_curvature(V, F[:, ::-1]), full["G2"], rtol=1e-10)
    h1 = curvature.mean_curvature(V, F[:, ::-1], scheme="H1")  # the paper's unsigned H1 = |H1_signed|
    np.testing.assert_allclose(h1, np.abs(full["H1_signed"]), rtol=1e-12)


def test_the_default_scheme_list_comes_from_the_registry_and_holds_h1_signed():
    assert DEFAULT_SCHEMES == tuple(n for n in curvature.SCHEMES if curvature.get_scheme(n).default)
    assert DEFAULT_SCHEMES == ("G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "H1_signed")


def test_attach_values_to_trimesh_and_pyvista():
    m = trimesh.creation.icosphere(subdivisions=2)
    vals, st = curvature.vertex_curvature(m, ["G2", "H1_signed"], return_status=True)
    assert curvature.attach_values(m, vals, st) is m
    np.testing.assert_array_equal(m.vertex_attributes["G2"], vals["G2"])
    assert m.vertex_attributes["status"].dtype == np.uint32
    curvature.attach_values(m, vals["G2"])
    np.testing.assert_array_equal(m.vertex_attributes["curvature"], vals["G2"])
    with pytest.raises(ValueError, match="'G2' has shape \\(3,\\), but the mesh has 162 vertices"):
        curvature.attach_values(m, {"H": vals["G2"], "G2": np.zeros(3)})
    assert "H" not in m.vertex_attributes  # nothing stored when one array is wrong
    with pytest.raises(TypeError, match="expected a trimesh.Trimesh or a pyvista mesh"):
        curvature.attach_values(object(), vals)
    pv = pytest.importorskip("pyvista")
    s = pv.Sphere()
    curvature.attach_values(s, {"K": curvature.gaussian_curvature(s)})
    np.testing.assert_array_equal(s.point_data["K"], curvature.gaussian_curvature(s))


def test_values_attached_to_a_trimesh_survive_its_ply_export(tmp_path):
    meshio = pytest.importorskip("meshio")
    m = trimesh.creation.icosphere(subdivisions=2)
    vals, st = curvature.vertex_curvature(m, ["G2", "H1_signed"], return_status=True)
    curvature.attach_values(m, vals, st)
    m.export(tmp_path / "m.ply")
    r = meshio.read(tmp_path / "m.ply")
    for k in vals:
        np.testing.assert_array_equal(r.point_data[k], vals[k])
    np.testing.assert_array_equal(r.point_data["status"], st)
