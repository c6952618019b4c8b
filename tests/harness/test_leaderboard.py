"""experiments.studies.leaderboard: a tiny run of every protocol, the peers, a user plugin through --schemes."""

from __future__ import annotations

import importlib.util
import json
import sys
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import curvature
from curvature.generate import random_sphere

ROOT = Path(__file__).resolve().parents[2]
PEER_LIBS = ("igl", "pyvista", "pymeshlab")

TINY = """
seed: 20260101
n_jobs: 1
backend: sequential
schemes: [G2, G4_mixed, H1_signed, k_max_signed, igl_K_mixed, igl_H, igl_quadric_k_min, trimesh_ball_K, vtk_K, meshlab_H]
slow: [igl_quadric_k_min]
slow_max_N: 300
regular: {valences: [5, 6], M: 12, levels: {n_levels: 3}}
sphere: {N: [100, 400], trials: 1}
ellipsoid: {N: [200, 400]}
torus: {N: [200, 400]}
noise: {N: [200, 400], powers: [2, 3], c: [0.5]}
fit: {n_finest: 2}
speed: {N: 3000, pilot_N: 1000, budget_s: 1.0}
"""


def _need_peers():
    missing = [m for m in PEER_LIBS if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"{', '.join(missing)} not installed (pip install curvature[peers])")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory, run_quiet):
    """One run of TINY through ``main(argv)`` in this process (the subprocess and Makefile path of the same
    command is `make leaderboard`'s smoke run, tests/harness/test_make_targets.py)."""
    from experiments.studies import leaderboard as lb

    _need_peers()
    d = tmp_path_factory.mktemp("leaderboard")
    cfg = d / "tiny.yaml"
    cfg.write_text(TINY)
    out = d / "out"
    rc, _, err = run_quiet(lb.main, "--config", cfg, "--out", out)
    assert rc == 0, err[-3000:]
    return out


@pytest.fixture
def fresh_loky_workers():
    """No loky worker of an earlier test is reused: the run's workers start with this process' sys.path (a plugin
    folder put there by the test), as a new ``python -m ...`` process' workers would; they are killed afterwards
    too (they hold the test's plugin module)."""
    from experiments.core.runner import _kill_loky_workers

    _kill_loky_workers()
    yield
    _kill_loky_workers()


def test_outputs(tiny):
    for name in ("summary.csv", "levels.csv", "speed.csv", "agreement.csv", "leaderboard.md", "leaderboard.png",
                 "findings.md", "provenance.json"):
        assert (tiny / name).is_file(), name
    s = pd.read_csv(tiny / "summary.csv", keep_default_na=False, na_values=[""])
    for col in ("scheme", "library", "quantity", "protocol", "size", "error_mean", "error_median", "order", "converges"):
        assert col in s.columns
    assert set(s.protocol) == {"regular", "sphere", "ellipsoid", "torus", "noise"}
    prov = json.loads((tiny / "provenance.json").read_text())
    assert prov["written_by"]["experiment"] == "leaderboard"
    md = (tiny / "leaderboard.md").read_text()
    assert "#### K" in md and "#### H" in md and "#### principal" in md


def test_three_peer_libraries_on_all_five_protocols(tiny):
    s = pd.read_csv(tiny / "summary.csv")
    finite = s[np.isfinite(s.error_mean)]
    full = [lib for lib, g in finite.groupby("library") if set(g.protocol) == {"regular", "sphere", "ellipsoid", "torus", "noise"}]
    assert {"libigl", "VTK", "MeshLab"} <= set(full)
    # regular vertices: mesh-level schemes run on 6-ring patches, not lone fans, so trimesh's ball has a surface
    # around the centre; its radius is tied to the patch's mean edge length, so the k-vs-2k guard says it depends on
    # more than k rings (in findings.md), and the quadric fits are exact on the quadratic patches
    t = s[(s.scheme == "trimesh_ball_K") & (s.protocol == "regular")]
    assert len(t) == 2 and (t.n_levels_defined > 0).all()
    f = (tiny / "findings.md").read_text()
    assert "## Mesh-level schemes" in f and "Depends on more than k = 6 rings:** `trimesh_ball_K`" in f


def test_adapters_reproduce_the_builtins_on_table2_spheres(tiny):
    a = pd.read_csv(tiny / "agreement.csv")
    pairs = dict(zip(a.scheme, a.builtin))
    assert pairs == {"igl_K_mixed": "G4_mixed", "igl_H": "H_mixed", "vtk_K": "G1"}
    assert a.max_abs_diff.max() < 1e-10
    f = (tiny / "findings.md").read_text()
    assert "igl_K_mixed = G4_mixed" in f and "vtk_K = G1" in f


def test_sphere_numbers_are_table2s(tiny):
    """Trial 0 of N = 100 is Table 2's mesh (same seed rule): the mean |G2 - 1| recomputed here."""
    from experiments.core.runner import derive_seeds

    v, f = random_sphere(100, derive_seeds(20260101, 1, salt=(100,))[0])
    ref = np.mean(np.abs(curvature.vertex_curvature(v, f, "G2") - 1.0))
    lv = pd.read_csv(tiny / "levels.csv", keep_default_na=False, na_values=[""])
    got = lv[(lv.protocol == "sphere") & (lv["size"] == 100) & (lv.scheme == "G2")].error_mean
    assert len(got) == 1 and got.iloc[0] == pytest.approx(ref, rel=1e-12)


def test_every_scheme_timed(tiny):
    sp = pd.read_csv(tiny / "speed.csv")
    s = pd.read_csv(tiny / "summary.csv")
    assert set(sp.scheme) == set(s.scheme)
    assert (sp.seconds > 0).all() and (sp.vertices == 3000).all()
    scaled = sp[sp.scaled]
    np.testing.assert_allclose(scaled.seconds, scaled.measured_seconds * 3000 / scaled.measured_vertices)
    # slow schemes stopped at slow_max_N in the accuracy protocols
    lv = pd.read_csv(tiny / "levels.csv")
    q = lv[(lv.scheme == "igl_quadric_k_min") & (lv.protocol == "sphere")]
    assert list(q["size"]) == [100]


def test_user_plugin_through_schemes(tmp_path, monkeypatch, run_main, fresh_loky_workers):
    """--schemes replaces the config's list; a plugin module (in worker processes too) is treated like a built-in."""
    from curvature import schemes as registry
    from experiments.studies import leaderboard as lb

    (tmp_path / "lb_plugin.py").write_text(textwrap.dedent('''
        import curvature

        @curvature.scheme(name="lb_G1_copy", estimates="K")
        def lb_g1(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area
    '''))
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = tmp_path / "c.yaml"
    text = TINY.replace("n_jobs: 1\nbackend: sequential", "n_jobs: 2\nbackend: loky")
    assert "backend: loky" in text
    cfg.write_text(text)
    out = tmp_path / "out"
    try:
        rc, _, err = run_main(lb.main, "--config", cfg, "--out", out, "--schemes", "G1", "lb_plugin:lb_g1")
    finally:
        sys.modules.pop("lb_plugin", None)
        registry._REGISTRY.pop("lb_G1_copy", None)
    assert rc == 0, err[-3000:]
    lv = pd.read_csv(out / "levels.csv", keep_default_na=False, na_values=[""])
    assert set(lv.scheme) == {"G1", "lb_G1_copy"}
    a = lv[lv.scheme == "G1"].reset_index(drop=True)
    b = lv[lv.scheme == "lb_G1_copy"].reset_index(drop=True)
    np.testing.assert_allclose(b.error_mean, a.error_mean, rtol=1e-9)
    sp = pd.read_csv(out / "speed.csv")
    assert sp.set_index("scheme").loc["lb_G1_copy", "library"] == "plugin (lb_plugin)"


def test_slow_default_comes_from_the_registry(tmp_path):
    from experiments.core.config import load_config
    from experiments.studies import leaderboard as lb

    assert not hasattr(lb, "SLOW")  # the one list of scheme names is the registry
    p = tmp_path / "lb.yaml"
    p.write_text("seed: 1\n")
    assert load_config(p, lb.Config)["slow"] is None  # resolved in compute, after plugins are registered
    assert set(lb.slow_schemes()) == {"igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max",
                                      "trimesh_ball_H"}
    assert all(curvature.get_scheme(s).slow for s in lb.slow_schemes())


def test_a_plugin_registered_slow_is_skipped_on_big_meshes(tmp_path, monkeypatch):
    """No slow: key: a plugin with slow=True runs only on meshes of <= slow_max_N vertices; the built-in on all."""
    from curvature import schemes as registry
    from experiments.core.config import validate
    from experiments.studies import leaderboard as lb

    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "lb_slow_plugin.py").write_text(textwrap.dedent('''
        import curvature

        @curvature.scheme(name="lb_slow_G1", estimates="K", slow=True)
        def lb_slow_g1(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area
    '''))
    cfg = validate({"seed": 3, "n_jobs": 1, "backend": "sequential", "schemes": ["G1", "lb_slow_plugin:lb_slow_g1"],
                    "slow_max_N": 300, "protocols": ["sphere"], "sphere": {"N": [100, 400], "trials": 1},
                    "fit": {"n_finest": 2}, "speed": {"N": 1000, "pilot_N": 1000, "budget_s": 5.0}}, lb.Config)
    try:
        assert cfg["slow"] is None
        out = lb.compute(cfg)
    finally:
        sys.modules.pop("lb_slow_plugin", None)
        registry._REGISTRY.pop("lb_slow_G1", None)
    lv = out.tables["levels.csv"]
    assert sorted(lv[lv.scheme == "G1"]["size"]) == [100, 400]
    assert list(lv[lv.scheme == "lb_slow_G1"]["size"]) == [100]
    assert "lb_slow_G1" in out.extra["slow_schemes"]
    # the same numbers where it ran: a copy of G1
    g1 = lv[(lv.scheme == "G1") & (lv["size"] == 100)]
    np.testing.assert_allclose(lv[lv.scheme == "lb_slow_G1"].error_mean.to_numpy(), g1.error_mean.to_numpy(), rtol=1e-12)


def test_bad_scheme_is_one_line_and_exit_2(tmp_path, run_main):
    from experiments.studies import leaderboard as lb

    cfg = tmp_path / "c.yaml"
    cfg.write_text(TINY)
    out = tmp_path / "out"
    rc, stdout, stderr = run_main(lb.main, "--config", cfg, "--out", out, "--schemes", "G2", "no_such_scheme")
    assert rc == 2
    err = stderr.strip().splitlines()
    assert len(err) == 1 and "no_such_scheme" in err[0] and "Traceback" not in stderr
    assert not out.exists()


@pytest.mark.parametrize(("text", "words"), [
    ("regular: {coeff_range: 10}\n", ["unknown key regular.coeff_range", "regular.coefficients"]),
    ("torus: {R: 1.0, r: 2.0}\n", ["torus.r: must be < R"]),
    ("torus: {R: 1000.0, r: 0.4}\n", ["torus.R: R/r = 2500 needs N >= 40 sqrt((R/r)^2 - 1) = 100000", "N = 1000"]),
    ("sphere: {N: [30, 100], trials: [1, 2, 3]}\n", ["sphere.trials: one count per N"]),
    ("schemes: [G2, nosuchmod:f]\n", ["schemes", "nosuchmod"]),
    ("noise: {powers: [4]}\n", ["noise.powers[0]"]),
])
def test_bad_configs_are_one_line_naming_the_key(tmp_path, text, words):
    from experiments.core.config import ConfigError, load_config
    from experiments.studies.leaderboard import Config

    p = tmp_path / "lb.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_config(p, Config)
    msg = str(info.value)
    assert "\n" not in msg and str(p) in msg
    for w in words:
        assert w in msg, (w, msg)


CHEAP = """seed: 1
n_jobs: 1
backend: sequential
schemes: [G2]
protocols: [sphere]
sphere: {N: [30, 100], trials: 1}
fit: {n_finest: 2}
speed: {N: 1000, pilot_N: 200, budget_s: 1.0}
"""


@pytest.fixture(scope="module")
def cheap_output(tmp_path_factory, run_quiet):
    """One command-line run of CHEAP (``<tmp>/res``), copied by the tests as the previous results a refused config
    must keep."""
    from experiments.studies import leaderboard as lb

    d = tmp_path_factory.mktemp("leaderboard_cheap")
    good = d / "good.yaml"
    good.write_text(CHEAP)
    rc, _, err = run_quiet(lb.main, "--config", good, "--out", d / "res")
    assert rc == 0, err
    return d / "res"


@pytest.mark.parametrize(("text", "msg"), [
    ("ellipsoid: {axes: [1.0e300, 1.0e300, 1.0e300]}\n",  # was > 15 min at 4 GB (smoke config), no result
     "ellipsoid.axes: [1e+300, 1e+300, 1e+300] has an axis outside [0.0001, 10000]"),
    ("ellipsoid: {axes: [1.0e-300, 1.0, 1.0]}\n", "ellipsoid.axes: [1e-300, 1.0, 1.0] has an axis outside [0.0001, 10000]"),
    ("ellipsoid: {axes: [1.0e-3, 1.0, 1.0e3]}\n", "ellipsoid.axes: [0.001, 1.0, 1000.0]: the aspect ratio max / min = 1e+06 exceeds 30"),
    ("ellipsoid: {axes: [1.0, 2.0]}\n", "ellipsoid.axes: must be three semi-axes, got 2"),
    ("protocols: [sphere, noise]\nnoise: {N: [1000, 4000], c: [1.0e300]}\n",  # was exit 0, a meaningless summary
     "noise.c: 1e+300 gives sigma = c eta^p = 1.28e+299 eta at p = 2 on the coarsest mesh (eta ~ 0.128: noise.N = 1000)"),
])
def test_out_of_range_ellipsoid_and_noise_are_one_line_exit_2_and_keep_previous_results(assert_refused, cheap_output,
                                                                                       text, msg):
    from experiments.studies import leaderboard as lb

    assert_refused(lb, cheap_output,
                   CHEAP.replace("protocols: [sphere]\n", "" if "protocols" in text else "protocols: [sphere]\n") + text, msg)


def test_ellipsoid_bounds_at_their_ends_and_the_shipped_configs():
    from experiments.core.config import load_config, validate
    from experiments.studies import leaderboard as lb
    from experiments.studies import surfaces as sf  # the one ellipsoid bound, used by both studies

    lo, hi = sf.ELLIPSOID_SIZE
    for axes in ([lo, lo, lo], [hi, hi, hi], [1.0, 1.0, sf.ELLIPSOID_MAX_ASPECT], [hi / sf.ELLIPSOID_MAX_ASPECT, hi, hi]):
        assert validate({"ellipsoid": {"axes": axes}}, lb.Config)["ellipsoid"]["axes"] == axes
    assert sf.ellipsoid_check([1.0, 1.0, 1.01 * sf.ELLIPSOID_MAX_ASPECT]) and sf.ellipsoid_check([1.0, 1.0, 1.01 * hi])
    for p in (ROOT / "configs" / "leaderboard.yaml", ROOT / "tests" / "smoke" / "leaderboard.yaml"):
        assert load_config(p, lb.Config)["ellipsoid"]["axes"] == [1.0, 1.5, 2.0]


def test_the_ellipsoid_size_bound_is_where_trimesh_ball_h_stops_being_scale_free():
    # ELLIPSOID_SIZE's documented measurement, for the peer that fails first: trimesh's ball H on axes (1, 1.5, 2) x s
    # gives H(s = 1) / s at s = 1e-5 .. 1e4 and is off by 16x at 1e-6.
    from curvature.generate import random_ellipsoid

    import curvature.peers  # noqa: F401  (registers the peers)

    if importlib.util.find_spec("trimesh") is None:
        pytest.skip("trimesh not installed")

    def h(s):
        v, f = random_ellipsoid(200, 7, axes=tuple(s * np.array([1.0, 1.5, 2.0])))
        return curvature.vertex_curvature(v, f, "trimesh_ball_H") * s

    ref = h(1.0)
    for s in (1e-5, 1e-4, 1e4):
        np.testing.assert_allclose(h(s), ref, rtol=1e-9)
    assert np.max(np.abs(h(1e-6) / ref - 1.0)) > 10.0
