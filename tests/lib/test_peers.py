"""curvature.peers: the estimators of libigl, trimesh, VTK (PyVista) and MeshLab as mesh-level schemes.

Each test needing a library is skipped with a reason when it is missing (``make test``
installs the ``peers`` extra).  ``curvature.peers`` is imported at collection: the adapters' own
records say what each needs (:attr:`curvature.Scheme.requires`).  The contract tests load every entry point
themselves, so the registry they see does not depend on this file.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import warnings

import numpy as np
import pytest

import curvature
from curvature.generate import random_sphere
from curvature.sampling import regular_rings, ring_truth

LIBS = {"igl": "libigl", "trimesh": "trimesh", "pyvista": "pyvista", "pymeshlab": "pymeshlab", "rtree": "rtree",
        "gpytoolbox": "gpytoolbox", "robust_laplacian": "robust-laplacian"}
import curvature.peers  # noqa: E402 - registers the adapters whose records are read below

#: What each adapter needs, as its registration declares it (:attr:`curvature.Scheme.requires`).
NEEDS = {name: curvature.get_scheme(name).requires for name in curvature.peers.PEERS}
#: MeshLab's PCA method, registered as shipped: its values are not curvatures (test_meshlab_pca_is_not_a_curvature)
NOT_CURVATURES = ("meshlab_pca_K", "meshlab_pca_H")
ALL = list(NEEDS)
CURVATURES = [n for n in ALL if n not in NOT_CURVATURES]
H_LIKE = [n for n in ALL if n.endswith("_H")]


def _need(*modules):
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"{', '.join(LIBS[m] for m in missing)} not installed (pip install 'discrete-curvature[peers]')")


@pytest.fixture(scope="module")
def peers():
    import curvature.peers as p

    return p


# The fits (quadrics, MeshLab) are accurate on a fine sphere; the one-ring defect/area and
# dihedral-angle estimators and trimesh's balls of 2 edge lengths are not, and do not converge on random
# spheres (measured medians of |value - 1|, N = 20000 / 5000: igl_K_mixed, igl_H 0.081 / 0.082,
# trimesh_ball_K 0.073 / 0.072, trimesh_ball_H 0.034 / 0.034, vtk_K 0.16 / 0.16, vtk_H 0.20 / 0.20, VTK's mean
# curvature biased by ~+20 %), but every estimator's median is near 1 (this catches a wrong factor or sign).
# So every peer runs on a 5000-vertex sphere (signs, medians near 1: make test), and the fits' accuracy is checked
# on a 20000-vertex one (the slow tier: 1.2-2.8 s for the six fits here; the others' numbers are the same there,
# at four times the cost: trimesh_ball_H took 2.4 s at 20000).
ACCURATE = ("igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max", "meshlab_K", "meshlab_H")
# MeshLab's other methods, gpytoolbox and robust-laplacian on the COARSE sphere (measured medians of |value - 1| at
# N = 5000: meshlab_taubin_K / _H 0.275 / 0.077, meshlab_nc 0.18 / 0.086, meshlab_sdq 0.046 / 0.023 (scale 10 %),
# meshlab_apss 0.14 / 0.072, meshlab_meyer = gpy = igl_K_mixed / igl_H 0.085, robust_H 0.16)
FINE, COARSE = 20000, 5000


@pytest.fixture(scope="module")
def sphere_values(peers):
    """Each installed peer on the outward random sphere of COARSE vertices."""
    return _on_sphere(COARSE, ALL)


def _on_sphere(n: int, names) -> dict:
    """``{name: values}`` of each installed peer of `names` on the outward random sphere of `n` vertices (seed 5)."""
    v, f = random_sphere(n, 5)
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for name in names:
            if all(importlib.util.find_spec(m) is not None for m in NEEDS[name]):
                out[name] = curvature.vertex_curvature(v, f, name)
    return out


def test_registered_as_mesh_level_signed_schemes(peers):
    assert len(ALL) == 27 and ALL[0] == "igl_K_mixed" and ALL[-1] == "robust_H"  # the display order
    package = {"libigl": "igl", "trimesh": "trimesh", "VTK": "pyvista", "MeshLab": "pymeshlab",
               "gpytoolbox": "gpytoolbox", "robust-laplacian": "robust_laplacian"}
    for name in ALL:  # each declares the package of its library first, and only packages of the extra
        assert NEEDS[name][0] == package[peers.LIBRARY[name]] and set(NEEDS[name]) <= set(LIBS), name
    assert NEEDS["trimesh_ball_H"] == ("trimesh", "rtree")  # trimesh's edge tree
    for name in ALL:
        rec = curvature.get_scheme(name)
        assert rec.level == "mesh" and rec.signed and not rec.builtin and rec.module == "curvature.peers"
        suffix = name[-5:] if name.endswith(("k_min", "k_max")) else name[-1]
        assert rec.estimates == ("K" if name.endswith("_K_mixed") else suffix)
        assert peers.LIBRARY[name] in ("libigl", "trimesh", "VTK", "MeshLab", "gpytoolbox", "robust-laplacian")
        # package.module:function names the same record (entry points use these)
        assert curvature.get_scheme(f"curvature.peers:{name}") is rec


@pytest.mark.slow  # a subprocess importing the library
def test_library_imports_without_the_peers_extra():
    """`import curvature.peers` imports no peer library; an adapter without its library says which extra, in one
    line."""
    code = r"""
import sys, importlib.abc
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ('igl', 'trimesh', 'pyvista', 'pymeshlab', 'vtk', 'rtree', 'gpytoolbox',
                                  'robust_laplacian'):
            raise ImportError(f'No module named {name!r} (blocked)')
        return None
sys.meta_path.insert(0, Block())
import numpy as np
import curvature.generate, curvature.peers as p
assert not [m for m in ('igl', 'pyvista', 'pymeshlab', 'vtk', 'gpytoolbox', 'robust_laplacian') if m in sys.modules]
V = np.array([[1., 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]); F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
for name in p.PEERS:
    if name == 'trimesh_ball_K':  # trimesh is a dependency of curvature itself
        continue
    try:
        getattr(p, name)(V, F)
    except ImportError as exc:
        msg = str(exc)
        assert '\n' not in msg and "pip install 'discrete-curvature[peers]'" in msg and name in msg, msg
    else:
        raise AssertionError(name + ' ran without its library')
print('ok')
"""
    # trimesh is a core dependency of curvature (imported by curvature.io) - block it only after that import
    code = code.replace("'trimesh', ", "")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and res.stdout.strip().endswith("ok"), res.stderr[-2000:]


@pytest.mark.parametrize("name", ALL)
def test_shape_dtype_and_unreferenced_vertex(name, peers):
    _need(*NEEDS[name])
    v, f = random_sphere(600, 1)
    v = np.vstack([v, [[3.0, 3.0, 3.0]]])  # an unreferenced vertex
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # MeshLab must not abort here
        out = getattr(peers, name)(v, f)
    assert isinstance(out, np.ndarray) and out.shape == (len(v),) and out.dtype == np.float64
    assert np.isnan(out[-1]) and np.isfinite(out[:-1]).all()


def test_igl_K_mixed_is_G4_mixed_and_igl_H_is_H_mixed(peers):
    """On random spheres (closed): equal up to the rounding of the angle defect and the cotangent sum."""
    _need("igl")
    for n, seed in ((200, 0), (2000, 1), (5000, 2)):
        v, f = random_sphere(n, seed)
        ours = curvature.vertex_curvature(v, f, ["G4_mixed", "H_mixed", "area_mixed"])
        k, h = peers.igl_K_mixed(v, f), peers.igl_H(v, f)
        assert np.abs(k - ours["G4_mixed"]).max() < 1e-10
        assert np.abs(h - ours["H_mixed"]).max() < 1e-10
        # the difference is the defect's rounding: |dK| * area < a few eps * 2 pi
        assert (np.abs(k - ours["G4_mixed"]) * ours["area_mixed"]).max() < 1e-14


def test_vtk_K_is_G1(peers):
    """VTK divides the angle defect by a third of the incident area: the paper's G1 (measured, to rounding)."""
    _need("pyvista")
    for n, seed in ((200, 0), (5000, 3)):
        v, f = random_sphere(n, seed)
        g1 = curvature.vertex_curvature(v, f, "G1")
        np.testing.assert_allclose(peers.vtk_K(v, f), g1, rtol=1e-11, atol=0)


@pytest.mark.parametrize("name", CURVATURES)
def test_signs_on_outward_and_inward_spheres(name, peers, sphere_values):
    _need(*NEEDS[name])
    assert np.nanmedian(sphere_values[name]) > 0.5  # the outward random sphere
    if curvature.get_scheme(name).estimates == "K":
        return
    if name == "meshlab_nc_H":  # MeshLab's Normal Cycles is not orientation-symmetric (documented, tested below)
        return
    v, f = random_sphere(2000, 6)  # a sign needs no fine mesh
    scheme = getattr(peers, name)
    assert np.nanmedian(scheme(v, f)) > 0.5
    assert np.nanmedian(scheme(v, f[:, ::-1].copy())) < -0.5  # inward orientation: signed H and k flip


@pytest.mark.parametrize("name", CURVATURES)
def test_close_to_one_on_a_sphere(name, sphere_values):
    _need(*NEEDS[name])
    val = sphere_values[name]
    assert np.isfinite(val).all()
    assert abs(np.median(val) - 1.0) < 0.25, (name, np.median(val))
    assert np.median(np.abs(val - 1.0)) < 0.35, (name, np.median(np.abs(val - 1.0)))


@pytest.mark.slow  # the six fits on a 20000-vertex sphere
def test_fits_are_accurate_on_a_fine_sphere():
    fine = _on_sphere(FINE, ACCURATE)
    if not fine:
        pytest.skip("no peer library installed (pip install 'discrete-curvature[peers]')")
    for name, val in fine.items():
        assert np.isfinite(val).all()
        assert np.median(np.abs(val - 1.0)) < 0.02, (name, np.median(np.abs(val - 1.0)))


def test_quadric_fits_are_exact_on_quadratic_regular_rings(peers):
    """Six neighbours determine the osculating quadric of z = a20 x^2 + a11 xy + a02 y^2 exactly."""
    _need("igl")
    rng = np.random.default_rng(4)
    a = rng.uniform(-3, 3, (40, 3))
    rings = regular_rings(a, 6, 0.05)
    truth = ring_truth(a)
    out = curvature.ring_curvature(rings, ["igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max"])
    for q in ("K", "H", "k_min", "k_max"):
        np.testing.assert_allclose(out[f"igl_quadric_{q}"], truth[q], rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("name", ["igl_H", "vtk_H", "meshlab_H", "igl_quadric_H"])
def test_signed_H_at_regular_vertices_follows_ring_truth(name):
    """Saddles and bowls of both signs: the signed estimate has the sign of the library-convention truth."""
    _need(*NEEDS[name])
    import curvature.peers  # noqa: F401

    rng = np.random.default_rng(5)
    a = rng.uniform(-3, 3, (200, 3))
    a = a[np.abs(a[:, 0] + a[:, 2]) > 0.5]
    h = curvature.ring_curvature(regular_rings(a, 7, 1e-3), name)
    assert np.all(np.sign(h) == np.sign(ring_truth(a)["H"]))


def test_meshlab_abort_is_contained(peers):
    """MeshLab's quadric fitting aborts its process on the octahedron: NaN and a warning, this process lives on."""
    _need("pymeshlab")
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    with pytest.warns(RuntimeWarning, match="aborted"):
        out = peers.meshlab_K(v, f)
    assert out.shape == (6,) and np.isnan(out).all()


def test_meshlab_one_bad_ring_does_not_poison_the_batch():
    """A zero edge or a non-finite coordinate in one ring: NaN there only (MeshLab sees the other fans)."""
    _need("pymeshlab")
    import curvature.peers  # noqa: F401

    a = np.random.default_rng(6).uniform(-1, 1, (4, 3))
    good = regular_rings(a, 6, 0.1)
    ref = curvature.ring_curvature(good, "meshlab_K")
    bad = good.copy()
    bad[1, 2] = 0.0
    bad[2, 3, 1] = np.nan
    out = curvature.ring_curvature(bad, "meshlab_K")
    assert np.isnan(out[1:3]).all()
    np.testing.assert_allclose(out[[0, 3]], ref[[0, 3]], rtol=1e-6)  # MeshLab works in single precision


def test_meshlab_aborting_component_does_not_poison_the_others():
    """Slightly irregular fans where the zero edge and the NaN together make MeshLab abort on the whole batch:
    the batch is bisected by connected components, and only the degenerate rings are NaN."""
    _need("pymeshlab")
    import curvature.peers  # noqa: F401

    rng = np.random.default_rng([6, 0])
    a = rng.uniform(-1, 1, (4, 3))
    t = 2 * np.pi * (np.arange(6) + rng.uniform(-0.15, 0.15, (4, 6))) / 6
    r = rng.uniform(0.08, 0.12, (4, 6))
    x, y = r * np.cos(t), r * np.sin(t)
    good = np.stack([x, y, a[:, :1] * x * x + a[:, 1:2] * x * y + a[:, 2:] * y * y], axis=-1)
    ref = curvature.ring_curvature(good, "meshlab_K")
    bad = good.copy()
    bad[1, 2] = 0.0
    bad[2, 3, 1] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        out = curvature.ring_curvature(bad, "meshlab_K")
    assert np.isnan(out[1:3]).all()
    np.testing.assert_allclose(out[[0, 3]], ref[[0, 3]], rtol=1e-6)  # MeshLab works in single precision


def test_trimesh_ball_undefined_where_the_ball_leaves_the_surface(peers, sphere_values):
    """On a lone one-ring fan the ball always contains boundary vertices: NaN (documented), never a number."""
    _need("trimesh", "rtree")
    a = np.random.default_rng(7).uniform(-1, 1, (5, 3))
    out = curvature.ring_curvature(regular_rings(a, 6, 0.1), ["trimesh_ball_K", "trimesh_ball_H"])
    assert np.isnan(out["trimesh_ball_K"]).all() and np.isnan(out["trimesh_ball_H"]).all()
    assert np.isfinite(sphere_values["trimesh_ball_K"]).all()


def test_trimesh_ball_is_the_measure_over_pi_r2(peers):
    """K: the defects of the vertices within r, over pi r^2 (r = 2 mean edge lengths), recomputed here."""
    _need("trimesh")
    from scipy.spatial import cKDTree

    from curvature.mesh import mean_edge_length

    v, f = random_sphere(1500, 8)
    r = peers.BALL_FACTOR * mean_edge_length(v, f)
    defect = curvature.vertex_curvature(v, f, "defect")
    near = cKDTree(v).query_ball_point(v, r)
    ref = np.array([defect[i].sum() for i in near]) / (np.pi * r * r)
    np.testing.assert_allclose(peers.trimesh_ball_K(v, f), ref, rtol=1e-12, atol=1e-12)


def test_factories_register_other_parameters(peers, monkeypatch):
    _need("igl", "trimesh")
    from curvature import _registry as registry

    # the registry and the peers' library map as they were after this test (the leaderboard's slow default reads them)
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    from curvature.peers import _common

    monkeypatch.setattr(_common, "LIBRARY", dict(_common.LIBRARY))  # where register() fills it
    monkeypatch.setattr(peers, "LIBRARY", _common.LIBRARY)
    recs = peers.make_igl_quadric(2)
    assert [r.name for r in recs.values()] == ["igl_quadric_r2_K", "igl_quadric_r2_H", "igl_quadric_r2_k_min",
                                               "igl_quadric_r2_k_max"]
    ball = peers.make_trimesh_ball(1.5)
    assert ball["K"].name == "trimesh_ball_c1.5_K" and peers.LIBRARY["trimesh_ball_c1.5_H"] == "trimesh"
    v, f = random_sphere(800, 9)
    a = curvature.vertex_curvature(v, f, ["igl_quadric_r2_K", "igl_quadric_K", "trimesh_ball_c1.5_K", "trimesh_ball_K"])
    assert not np.allclose(a["igl_quadric_r2_K"], a["igl_quadric_K"])
    assert not np.allclose(a["trimesh_ball_c1.5_K"], a["trimesh_ball_K"])
    with pytest.raises(ValueError, match="radius"):
        peers.make_igl_quadric(0)
    with pytest.raises(ValueError, match="replaces 1 by 2"):  # libigl would silently fit the 2-ring
        peers.make_igl_quadric(1)
    with pytest.raises(ValueError, match="fraction"):
        peers.make_trimesh_ball(fraction=1.5)
    with pytest.raises(ValueError, match="method"):
        peers.make_meshlab_principal("Quadric fitting")  # MeshLab's names are case-sensitive
    with pytest.raises(ValueError, match="has no scale"):
        peers.make_meshlab_principal("Taubin approximation", scale=2.0)
    assert peers.make_meshlab_principal("Scale Dependent Quadric Fitting", scale=2.0)["K"].name == "meshlab_sdq_s2_K"
    assert peers.make_meshlab_principal("Scale Dependent Quadric Fitting", scale=10.0)["H"].name == "meshlab_sdq_H"
    assert peers.make_meshlab_apss(4.0)["H"].name == "meshlab_apss_f4_H"
    with pytest.raises(ValueError, match="factor"):
        peers.make_trimesh_ball(-1.0)


def test_one_quadric_fit_serves_all_four(peers, monkeypatch):
    _need("igl")
    import igl

    calls = []
    real = igl.principal_curvature

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(igl, "principal_curvature", counting)
    peers.clear_cache()
    v, f = random_sphere(500, 10)
    out = curvature.vertex_curvature(v, f, ["igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max"])
    assert len(calls) == 1
    np.testing.assert_allclose(out["igl_quadric_K"], out["igl_quadric_k_min"] * out["igl_quadric_k_max"], rtol=1e-14)
    assert np.all(out["igl_quadric_k_min"] <= out["igl_quadric_k_max"])
    v2 = v * 2.0  # another mesh: recomputed, and scaled like a curvature
    k2 = peers.igl_quadric_K(v2, f)
    assert len(calls) == 2
    np.testing.assert_allclose(k2, out["igl_quadric_K"] / 4.0, rtol=1e-9)
    # the shared fit gives exactly what each scheme computes alone
    for q in ("K", "H", "k_min", "k_max"):
        peers.clear_cache()
        alone = getattr(peers, f"igl_quadric_{q}")(v, f)
        assert np.array_equal(alone, out[f"igl_quadric_{q}"], equal_nan=True), q
    # the same arrays changed in place: new values, not the cached ones
    n_calls = len(calls)
    h = peers.igl_quadric_H(v, f)
    assert len(calls) == n_calls  # cached
    v *= 0.5
    np.testing.assert_allclose(peers.igl_quadric_H(v, f), 2.0 * h, rtol=1e-9)
    assert len(calls) == n_calls + 1
    f[:] = f[:, ::-1]  # inward orientation: the signed mean curvature flips
    np.testing.assert_allclose(peers.igl_quadric_H(v, f), -2.0 * h, rtol=1e-9)
    assert len(calls) == n_calls + 2


def test_the_shared_quadric_fit_is_thread_safe(peers):
    """Threads alternating two meshes get each mesh's own values (the cache never hands one to the other)."""
    _need("igl")
    from concurrent.futures import ThreadPoolExecutor

    meshes = [random_sphere(400, 11), random_sphere(500, 12)]
    names = ["igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max"]
    ref = []
    for v, f in meshes:
        ref.append({})
        for name in names:
            peers.clear_cache()
            ref[-1][name] = getattr(peers, name)(v, f)
    jobs = [(i % 2, names[i % 4]) for i in range(32)]
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda job: getattr(peers, job[1])(*meshes[job[0]]), jobs))
    for (m, name), val in zip(jobs, got):
        assert np.array_equal(val, ref[m][name], equal_nan=True), (m, name)


def test_meshlab_meyer_and_gpytoolbox_reproduce_the_builtins(peers):
    """gpytoolbox (double precision) equals G4_mixed / H_mixed to rounding; MeshLab's discrete filter is the same
    formula in single precision: the K difference times the mixed area is the float rounding of the angle defect
    (2 pi - sum of float angles, ~1e-7 rad), the H difference ~1e-5 relative."""
    _need("gpytoolbox", "pymeshlab")
    for n, seed in ((300, 0), (5000, 2)):
        v, f = random_sphere(n, seed)
        ours = curvature.vertex_curvature(v, f, ["G4_mixed", "H_mixed", "area_mixed"])
        np.testing.assert_allclose(peers.gpy_K_mixed(v, f), ours["G4_mixed"], rtol=1e-9, atol=0)
        np.testing.assert_allclose(peers.gpy_H(v, f), ours["H_mixed"], rtol=1e-9, atol=0)
        dk = np.abs(peers.meshlab_meyer_K(v, f) - ours["G4_mixed"]) * ours["area_mixed"]
        assert dk.max() < 2e-6, dk.max()
        np.testing.assert_allclose(peers.meshlab_meyer_H(v, f), ours["H_mixed"], rtol=1e-4, atol=0)


def test_gpytoolbox_and_robust_laplacian_are_undefined_at_the_boundary(peers):
    """A lone one-ring: the centre is defined, its boundary neighbours are NaN (gpytoolbox would give a 0 defect)."""
    _need("gpytoolbox", "robust_laplacian")
    from curvature.evaluate import fan_mesh

    v, f = fan_mesh(regular_rings(np.array([[1.0, 0.3, 2.0]]), 6, 1e-2))  # vertex 0 is the centre
    for name in ("gpy_K_mixed", "gpy_H", "robust_H"):
        out = getattr(peers, name)(v, f)
        assert np.isfinite(out[0]) and np.isnan(out[1:]).all(), name


def test_robust_laplacian_is_the_cotangent_H_over_the_barycentric_area(peers):
    """On a Delaunay mesh Sharp & Crane's L is the cotangent Laplacian and M the barycentric area (mollified by 1e-5
    of the mean edge length: equal to 1e-4 relative)."""
    _need("robust_laplacian", "igl")
    import igl

    v, f = random_sphere(3000, 13)
    lv = -(igl.cotmatrix(v, f) @ v)
    bary = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_BARYCENTRIC).diagonal()
    normal = igl.per_vertex_normals(v, f, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)
    ref = np.sign(np.einsum("ij,ij->i", lv, normal)) * 0.5 * np.linalg.norm(lv, axis=1) / bary
    np.testing.assert_allclose(peers.robust_H(v, f), ref, rtol=1e-4)


def test_meshlab_refuses_a_non_manifold_edge_with_nan_and_one_warning(peers):
    """Issue 21, item 18: a fin on one edge makes every principal-curvature method refuse the mesh: NaN there and a
    RuntimeWarning naming the reason, never an exception; robust_H is defined on the same mesh."""
    _need("pymeshlab", "robust_laplacian")
    v, f = random_sphere(300, 1)
    v2 = np.vstack([v, [[3.0, 3.0, 3.0]]])
    f2 = np.vstack([f, [[f[0, 0], f[0, 1], len(v)]]])
    with pytest.warns(RuntimeWarning, match="2-manifold"):
        out = peers.meshlab_K(v2, f2)
    assert out.shape == (301,) and np.isnan(out).all()
    assert np.isfinite(peers.robust_H(v2, f2)[:300]).mean() > 0.9


def test_meshlab_normal_cycles_normalisation_and_orientation(peers):
    """MeshLab's Normal Cycles is the spokes' integrated tensor: over 2 A_mixed it is H on a near-regular sphere
    (icosphere, level 4: median within 0.5 %), K its square's scale.  Reversing the orientation does not just flip
    the sign (the documented asymmetry: median H about -0.4 on the inward sphere)."""
    _need("pymeshlab", "trimesh")
    import trimesh

    ico = trimesh.creation.icosphere(4)
    v, f = np.asarray(ico.vertices, dtype=float), np.asarray(ico.faces, dtype=np.int64)
    assert abs(np.median(peers.meshlab_nc_H(v, f)) - 1.0) < 5e-3
    assert abs(np.median(peers.meshlab_nc_K(v, f)) - 1.0) < 1e-2
    v, f = random_sphere(5000, 3)
    assert abs(np.median(peers.meshlab_nc_H(v, f)) - 1.0) < 0.02
    inward = np.median(peers.meshlab_nc_H(v, f[:, ::-1].copy()))
    assert -0.6 < inward < -0.2, inward


def test_meshlab_apss_mean_is_k1_plus_k2(peers):
    """Why meshlab_apss_H halves MeshLab's APSS "Mean": it equals its K1 + K2 (and "Gauss" K1 K2), vertex by vertex."""
    _need("pymeshlab")
    v, f = random_sphere(1500, 14)
    # through the adapters' own path (a child process): MeshLab's APSS values move by up to ~3e-5 relative with the
    # state of the process that runs it (measured: in this process against a child of the MeshLab server)
    raw = {c: peers.meshlab._meshlab_forked(v, f, (peers.meshlab._ML_APSS, {"curvaturetype": c}), [])
           for c in ("Mean", "Gauss", "K1", "K2")}
    np.testing.assert_allclose(raw["Mean"], raw["K1"] + raw["K2"], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(raw["Gauss"], raw["K1"] * raw["K2"], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(peers.meshlab_apss_H(v, f), 0.5 * raw["Mean"], rtol=1e-12)


def test_meshlab_pca_is_not_a_curvature_and_rimls_is_zero(peers):
    """The documented reasons: MeshLab's PCA values are orders of magnitude off on the unit sphere; its RIMLS filter
    returns 0 everywhere (not registered)."""
    _need("pymeshlab")
    v, f = random_sphere(2000, 15)
    assert np.median(np.abs(peers.meshlab_pca_H(v, f) - 1.0)) > 10.0
    rimls = peers.meshlab._meshlab_values(v, f, ("compute_curvature_and_color_rimls_per_vertex",
                                                 {"curvaturetype": "Mean"}))
    assert np.all(rimls == 0.0)


def test_trimesh_ball_at_a_fixed_fraction_of_the_diagonal(peers, monkeypatch):
    """fraction=: r = fraction x bounding-box diagonal, whatever the mesh size; the measure recomputed here."""
    _need("trimesh")
    from scipy.spatial import cKDTree

    from curvature import _registry as registry

    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    from curvature.peers import _common

    monkeypatch.setattr(_common, "LIBRARY", dict(_common.LIBRARY))  # where register() fills it
    monkeypatch.setattr(peers, "LIBRARY", _common.LIBRARY)
    rec = peers.make_trimesh_ball(fraction=0.1)["K"]
    assert rec.name == "trimesh_ball_f0.1_K" and rec.slow
    v, f = random_sphere(1500, 8)
    r = 0.1 * np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    defect = curvature.vertex_curvature(v, f, "defect")
    ref = np.array([defect[i].sum() for i in cKDTree(v).query_ball_point(v, r)]) / (np.pi * r * r)
    np.testing.assert_allclose(rec.func(v, f), ref, rtol=1e-12, atol=1e-12)


def test_fixed_size_balls_are_undefined_on_a_batch_of_pieces(peers, monkeypatch):
    """MeshLab's scaled methods and trimesh's fraction balls on ring_curvature's fans (all at the origin): NaN and a
    warning, not a ball that spans other fans."""
    _need("pymeshlab", "trimesh")
    from curvature import _registry as registry

    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    from curvature.peers import _common

    monkeypatch.setattr(_common, "LIBRARY", dict(_common.LIBRARY))  # where register() fills it
    monkeypatch.setattr(peers, "LIBRARY", _common.LIBRARY)
    ball = peers.make_trimesh_ball(fraction=0.05)["K"].name
    rings = regular_rings(np.random.default_rng(16).uniform(-1, 1, (6, 3)), 6, 0.1)
    for name in ("meshlab_sdq_H", "meshlab_pca_K", "meshlab_apss_H", ball):
        with pytest.warns(RuntimeWarning, match="connected components"):
            out = curvature.ring_curvature(rings, name)
        assert np.isnan(out).all(), name
    v, f = random_sphere(500, 17)  # one surface: defined
    assert np.isfinite(peers.meshlab_sdq_H(v, f)).all()
