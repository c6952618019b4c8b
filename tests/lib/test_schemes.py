"""The scheme registry: registration, names anywhere, both levels, and plugins that misbehave."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import SchemeError, _registry, get_scheme, register_scheme, ring_curvature, vertex_curvature
from curvature import schemes as registry
from curvature.generate import random_sphere
from curvature.sampling import regular_rings, ring_truth


def _rings():
    a = np.random.default_rng(0).uniform(-2, 2, (50, 3))
    return a, regular_rings(a, 7, 1e-2)


# --- the registry itself ----------------------------------------------------------


def test_builtins_carry_their_metadata():
    assert curvature.SCHEMES[:7] == ("G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1")
    assert get_scheme("G5").start_dependent and not get_scheme("G2").start_dependent
    assert get_scheme("H1").estimates == "H" and not get_scheme("H1").signed and get_scheme("H1").scale_power == -1
    assert get_scheme("H_mixed").signed and get_scheme("G2").scale_power == -2
    assert get_scheme("defect").estimates is None and get_scheme("area_mixed").scale_power == 2
    assert set(curvature.list_schemes(estimates="H", builtin=True)) == {"H1", "H1_signed", "H_mixed"}
    assert all(get_scheme(s).latex and get_scheme(s).label for s in curvature.SCHEMES)


def test_truth_follows_what_a_scheme_estimates():
    exact = {"K": np.array([2.0]), "H": np.array([-1.5])}
    assert get_scheme("G2").truth(exact)[0] == 2.0
    assert get_scheme("H1").truth(exact)[0] == 1.5  # unsigned: |H|
    assert get_scheme("H1_signed").truth(exact)[0] == -1.5
    r = np.sqrt(1.5**2 - 2.0)
    assert get_scheme("k_min").truth(exact)[0] == pytest.approx(1.5 - r)
    assert get_scheme("k_max_signed").truth(exact)[0] == pytest.approx(-1.5 + r)
    with pytest.raises(SchemeError, match="defect.*no truth"):
        get_scheme("defect").truth(exact)


def test_signed_mean_curvature_is_positive_on_an_outward_sphere():
    v, f = random_sphere(3000, seed=4)
    out = vertex_curvature(v, f, ["H1", "H1_signed", "H_mixed", "k_min_signed", "k_max_signed"])
    for s in ("H1_signed", "k_min_signed", "k_max_signed"):
        assert np.nanmedian(out[s]) == pytest.approx(1.0, abs=0.02), s
    assert np.nanmedian(out["H_mixed"]) > 0.9
    np.testing.assert_array_equal(out["H1_signed"], out["H1"])  # same magnitude, positive everywhere here
    flipped = vertex_curvature(v, f[:, ::-1], "H1_signed")
    np.testing.assert_allclose(flipped, -out["H1_signed"], rtol=1e-12)


def test_regular_ring_truth_matches_the_signed_schemes():
    a, rings = _rings()
    out = ring_curvature(rings, ["H1_signed", "k_min_signed", "k_max_signed", "H_mixed"])
    exact = ring_truth(a)
    for s, v in out.items():
        assert np.abs(v - get_scheme(s).truth(exact)).max() < 0.05, s


# --- registering and naming -----------------------------------------------------------


def test_decorator_registers_and_names_reach_every_entry_point(plugin_dir):
    mod = plugin_dir("my_schemes", """
        import curvature

        @curvature.scheme(name="G1_hand", estimates="K", label="hand-written G1")
        def g1_copy(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area

        @curvature.scheme(estimates="H", signed=False)
        def h1_copy(rings):
            g = curvature.RingGeometry(rings)
            return g.mean_curvature

        def plain(rings):
            return curvature.RingGeometry(rings).defect / curvature.RingGeometry(rings).area_voronoi
    """)
    a, rings = _rings()
    out = ring_curvature(rings, [f"{mod}:g1_copy", f"{mod}:h1_copy", f"{mod}:plain", "G1", "H1", "G4"])
    assert list(out) == ["G1_hand", "h1_copy", "plain", "G1", "H1", "G4"]  # outputs use the registered names
    np.testing.assert_array_equal(out["G1_hand"], out["G1"])
    np.testing.assert_array_equal(out["h1_copy"], out["H1"])
    np.testing.assert_allclose(out["plain"], out["G4"], rtol=1e-14)
    rec = get_scheme("h1_copy")
    assert (rec.estimates, rec.signed, rec.scale_power, rec.label) == ("H", False, -1, "h1_copy")
    assert get_scheme("plain").estimates == "K" and get_scheme("plain").scale_power == -2  # the defaults
    v, f = random_sphere(500, seed=1)
    mesh = vertex_curvature(v, f, ["G1_hand", "G1"])
    np.testing.assert_array_equal(mesh["G1_hand"], mesh["G1"])


def test_a_plugin_h_scheme_is_right_on_tiny_and_huge_rings(plugin_dir):
    """The scale power comes from `estimates`: an H scheme on a ring scaled by 2^-300 is not off by 2^300."""
    plugin_dir("h_scale", """
        import curvature

        @curvature.scheme(name="h_plain", estimates="H", signed=False)
        def h_plain(rings):
            return curvature.RingGeometry(rings).mean_curvature
    """)
    _, rings = _rings()
    ref = ring_curvature(rings, "H1")
    for k in (-300, 300):
        got = ring_curvature(np.ldexp(rings, k), "h_scale:h_plain")
        np.testing.assert_allclose(np.ldexp(got, k), ref, rtol=1e-12)


def test_mesh_level_scheme_runs_on_rings_through_fan_meshes(plugin_dir):
    plugin_dir("mesh_level", """
        import numpy as np
        import curvature

        @curvature.scheme(name="G1_mesh", estimates="K", level="mesh")
        def g1_mesh(V, F):
            # angle defect over a third of the incident area, written on (V, F)
            e = [V[F[:, (i + 1) % 3]] - V[F[:, i]] for i in range(3)]
            ang = np.zeros(len(V))
            area = np.zeros(len(V))
            tri = 0.5 * np.linalg.norm(np.cross(e[0], -e[2]), axis=1)
            for i in range(3):
                u, w = e[i], -e[(i + 2) % 3]
                np.add.at(ang, F[:, i], np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), (u * w).sum(1)))
                np.add.at(area, F[:, i], tri)
            return (2 * np.pi - ang) / (area / 3)
    """)
    _, rings = _rings()
    np.testing.assert_allclose(ring_curvature(rings, "mesh_level:g1_mesh"), ring_curvature(rings, "G1"), rtol=1e-10)
    v, f = random_sphere(800, seed=2)
    f[:3] = f[:3]  # a closed mesh
    out, st = vertex_curvature(v, f, ["G1_mesh", "G1"], return_status=True)
    np.testing.assert_allclose(out["G1_mesh"], out["G1"], rtol=1e-10)
    # an open mesh: boundary vertices are NaN for the mesh-level scheme too
    out = vertex_curvature(v, f[10:], ["G1_mesh", "G1"])
    np.testing.assert_array_equal(np.isnan(out["G1_mesh"]), np.isnan(out["G1"]))
    assert np.isnan(out["G1"]).any()


def test_fan_mesh_layout():
    _, rings = _rings()
    v, f = curvature.fan_mesh(rings[:2])
    n = rings.shape[1]
    assert v.shape == (2 * (n + 1), 3) and f.shape == (2 * n, 3) and f.dtype == np.int64
    np.testing.assert_array_equal(v[n + 1 + 1 : 2 * (n + 1)], rings[1])
    assert (v[[0, n + 1]] == 0).all() and list(f[0]) == [0, 1, 2] and list(f[n - 1]) == [0, n, 1]


def test_entry_points_register_installed_schemes(plugin_dir, monkeypatch):
    mod = plugin_dir("ep_plugin", """
        def ep_scheme(rings):
            import curvature
            return curvature.ring_curvature(rings, "G2")
    """)

    class EP:
        name, value = "ep_scheme", f"{mod}:ep_scheme"

        def load(self):
            import importlib
            return importlib.import_module(mod).ep_scheme

    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [EP()] if group == "curvature.schemes" else [])
    monkeypatch.setattr(_registry, "_ENTRY_POINTS_LOADED", False)
    _, rings = _rings()
    np.testing.assert_array_equal(ring_curvature(rings, "ep_scheme"), ring_curvature(rings, "G2"))


def test_a_module_entry_point_registers_every_scheme_it_decorates(plugin_dir, monkeypatch):
    """One entry point per module (how the peers register): loading it imports the module, which registers all."""
    mod = plugin_dir("ep_module_plugin", """
        import curvature

        @curvature.scheme(name="ep_mod_a", estimates="K")
        def a(rings):
            return curvature.ring_curvature(rings, "G2")

        @curvature.scheme(name="ep_mod_b", estimates="H", requires=("numpy",))
        def b(rings):
            return curvature.ring_curvature(rings, "H1_signed")
    """)

    class EP:
        name, value = "whatever", mod

        def load(self):
            import importlib
            return importlib.import_module(mod)  # what importlib.metadata does for a value without ':'

    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [EP()] if group == "curvature.schemes" else [])
    monkeypatch.setattr(_registry, "_ENTRY_POINTS_LOADED", False)
    _, rings = _rings()
    np.testing.assert_array_equal(ring_curvature(rings, "ep_mod_b"), ring_curvature(rings, "H1_signed"))
    assert get_scheme("ep_mod_a").module == mod and get_scheme("ep_mod_b").requires == ("numpy",)
    with pytest.raises(SchemeError, match="unknown name 'whatever'"):  # the module's entry-point name is no scheme
        get_scheme("whatever")


# --- plugins that misbehave: one line naming the scheme and its module -------------------------


@pytest.mark.parametrize(("source", "spec", "words"), [
    ("raise ImportError('no such thing')", "broken_import:f", ["'broken_import:f'", "cannot import module "
                                                                                    "'broken_import'",
                                                              "ImportError: no such thing"]),
    ("x = 3", "not_callable:x", ["'not_callable:x'", "is a int, not a function"]),
    ("def f(r):\n    return r", "no_attr:g", ["module 'no_attr' has no attribute 'g'"]),
    ("def f(rings):\n    raise ZeroDivisionError('boom')", "raises:f", ["scheme 'f' (module raises) raised "
                                                                        "ZeroDivisionError: boom"]),
    ("def f(rings):\n    return rings[:, 0, 0].astype(int)", "int_dtype:f", ["(module int_dtype) returned dtype "
                                                                             "int64"]),
    ("def f(rings):\n    return rings[:, :, 0]", "bad_shape:f", ["(module bad_shape) returned shape (50, 7); "
                                                                 "expected (50,)"]),
    ("def f(rings):\n    return None", "returns_none:f", ["returned NoneType"]),
    ("import sys\ndef f(rings):\n    sys.exit(0)", "exits:f", ["scheme 'f' (module exits) raised SystemExit"]),
    ("import curvature\n@curvature.scheme(name='G1')\ndef f(rings):\n    return rings[:, 0, 0]", "clash:f",
     ["scheme 'G1' (module clash)", "clashes with the built-in scheme 'G1'"]),
    ("G2 = lambda rings: rings[:, 0, 0]", "lam:G2", ["clashes with the built-in scheme 'G2'"]),
])
def test_bad_plugins_give_one_line(plugin_dir, source, spec, words):
    plugin_dir(spec.split(":")[0], source)
    _, rings = _rings()
    with pytest.raises(SchemeError) as info:
        ring_curvature(rings, ["G2", spec])
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_unknown_names_and_bad_metadata():
    with pytest.raises(SchemeError, match="unknown name 'G7'; valid names are G1"):
        get_scheme("G7")
    with pytest.raises(SchemeError, match="expected package.module:function"):
        get_scheme(":f")
    with pytest.raises(SchemeError, match="estimates must be one of"):
        register_scheme(lambda r: r, name="x_bad", estimates="Q")
    with pytest.raises(SchemeError, match="level must be"):
        register_scheme(lambda r: r, name="x_bad", level="face")
    with pytest.raises(SchemeError, match="needs scale_power"):
        register_scheme(lambda r: r, name="x_bad", estimates=None)
    with pytest.raises(SchemeError, match="a scheme name must be a word"):
        register_scheme(lambda r: r)  # '<lambda>'
    assert "x_bad" not in curvature.list_schemes()


def test_slow_round_trips_through_register_scheme_and_the_decorator(plugin_dir):
    mod = plugin_dir("slow_plugin", """
        import curvature

        @curvature.scheme(name="slow_G1_deco", estimates="K", slow=True)
        def slow_deco(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area

        def slow_fn(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area

        def fast_fn(rings):
            return slow_fn(rings)
    """)
    m = __import__(mod)
    assert get_scheme("slow_G1_deco").slow is True
    rec = register_scheme(m.slow_fn, name="slow_G1_fn", slow=True)
    assert rec.slow is True and get_scheme("slow_G1_fn") is rec
    assert register_scheme(m.fast_fn, name="fast_G1_fn").slow is False  # the default
    assert register_scheme(m.slow_fn, name="slow_G1_fn", slow=False).slow is False  # re-registering updates it
    # the library runs a slow scheme like any other; slow is for the experiments to read
    a, rings = _rings()
    np.testing.assert_array_equal(ring_curvature(rings, "slow_G1_deco"), ring_curvature(rings, "G1"))
    assert not any(get_scheme(s).slow for s in curvature.SCHEMES)  # the built-ins are all fast
    with pytest.raises(SchemeError, match="slow must be True or False, got 'yes'"):
        register_scheme(m.fast_fn, name="x_bad", slow="yes")


def test_the_peers_costly_fits_are_registered_slow():
    import curvature.peers  # noqa: F401

    slow = {s for s in curvature.list_schemes(estimates=...) if get_scheme(s).slow}
    assert {"igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max", "trimesh_ball_H"} <= slow
    assert not slow & {"igl_K_mixed", "igl_H", "vtk_K", "vtk_H", "trimesh_ball_K", "meshlab_K", "meshlab_H"}


def test_two_functions_cannot_share_a_name():
    def one(rings):
        return rings[:, 0, 0]

    def two(rings):
        return rings[:, 0, 1]

    try:
        register_scheme(one, name="shared_name")
        register_scheme(one, name="shared_name")  # the same definition again: fine
        with pytest.raises(SchemeError, match="already registered"):
            register_scheme(two, name="shared_name")
    finally:
        registry._REGISTRY.pop("shared_name", None)
