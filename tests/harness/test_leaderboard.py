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
import yaml

import curvature
from curvature.generate import random_sphere

ROOT = Path(__file__).resolve().parents[2]
PEER_LIBS = ("igl", "pyvista", "pymeshlab", "gpytoolbox", "robust_laplacian")

#: The run the tests below read: the session's shared smoke run of `make leaderboard` (tests/conftest.py
#: ``smoke_runs``), on this config.
SMOKE_CONFIG = ROOT / "tests" / "smoke" / "leaderboard.yaml"


def _need_peers():
    missing = [m for m in PEER_LIBS if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"{', '.join(missing)} not installed (pip install 'discrete-curvature[peers]')")


@pytest.fixture(scope="module")
def tiny(smoke_runs):
    """The output folder of `make leaderboard` on tests/smoke/leaderboard.yaml, run once per session in this process
    and shared with tests/harness/test_make_targets.py (which tests its command line and Makefile path)."""
    _need_peers()
    r = smoke_runs("leaderboard")
    assert r.returncode == 0, r.why()
    return r.out


def test_outputs(tiny):
    # (its four figures: tests/harness/test_make_targets.py::test_target_renders_its_figures)
    for name in ("summary.csv", "levels.csv", "speed.csv", "agreement.csv", "tuning.csv", "leaderboard.md",
                 "findings.md", "provenance.json"):
        assert (tiny / name).is_file(), name
    s = pd.read_csv(tiny / "summary.csv", keep_default_na=False, na_values=[""])
    for col in ("scheme", "library", "quantity", "protocol", "size", "error_mean", "error_median", "order",
                "converges"):
        assert col in s.columns
    assert set(s.protocol) == {"regular", "sphere", "ellipsoid", "torus", "noise"}
    prov = json.loads((tiny / "provenance.json").read_text())
    assert prov["written_by"]["experiment"] == "leaderboard"
    md = (tiny / "leaderboard.md").read_text()
    assert "#### K" in md and "#### H" in md and "#### principal" in md


def test_three_peer_libraries_on_all_five_protocols(tiny):
    s = pd.read_csv(tiny / "summary.csv")
    finite = s[np.isfinite(s.error_mean)]
    full = [lib for lib, g in finite.groupby("library") if set(g.protocol) == {"regular", "sphere", "ellipsoid",
                                                                               "torus", "noise"}]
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
    # every adapter of the smoke config that equals a built-in (curvature.peers.EQUIVALENT), and only those
    assert pairs == {"igl_K_mixed": "G4_mixed", "igl_H": "H_mixed", "vtk_K": "G1", "meshlab_meyer_K": "G4_mixed",
                     "gpy_H": "H_mixed"}
    double = a[a.scheme != "meshlab_meyer_K"]
    assert double.max_abs_diff.max() < 1e-10
    # MeshLab's single precision: the K difference times the mixed area is the float rounding of the defect
    assert a[a.scheme == "meshlab_meyer_K"].max_diff_times_area.max() < 2e-6
    f = (tiny / "findings.md").read_text()
    assert "igl_K_mixed = G4_mixed" in f and "vtk_K = G1" in f and "meshlab_meyer_K = G4_mixed" in f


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
    cfg = yaml.safe_load(SMOKE_CONFIG.read_text())
    n = cfg["speed"]["N"]
    assert set(sp.scheme) == set(s.scheme[~s.variant])  # the swept variants are not timed
    assert (sp.seconds > 0).all() and (sp.vertices == n).all()
    scaled = sp[sp.scaled]
    np.testing.assert_allclose(scaled.seconds, scaled.measured_seconds * n / scaled.measured_vertices)
    # slow schemes stopped at slow_max_N in the accuracy protocols (the sphere's other sizes are above it)
    assert "igl_quadric_k_min" in cfg["slow"] and max(cfg["sphere"]["N"]) > cfg["slow_max_N"]
    lv = pd.read_csv(tiny / "levels.csv")
    q = lv[(lv.scheme == "igl_quadric_k_min") & (lv.protocol == "sphere")]
    assert list(q["size"]) == [m for m in cfg["sphere"]["N"] if m <= cfg["slow_max_N"]] == [100]


def test_slow_default_comes_from_the_registry(tmp_path):
    from experiments.core.config import load_model
    from experiments.studies import leaderboard as lb

    assert not hasattr(lb, "SLOW")  # the one list of scheme names is the registry
    p = tmp_path / "lb.yaml"
    p.write_text("seed: 1\n")
    assert load_model(p, lb.Config).slow is None  # resolved in compute, after plugins are registered
    # the default peers' (variants registered by factories, e.g. by another test's tuning:, are slow too)
    assert {"igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min", "igl_quadric_k_max", "trimesh_ball_H",
            "meshlab_pca_K", "meshlab_pca_H", "meshlab_sdq_K", "meshlab_sdq_H"} <= set(lb.slow_schemes())
    import curvature.peers as peers

    assert {s for s in peers.PEERS if curvature.get_scheme(s).slow} <= set(lb.slow_schemes())
    assert all(curvature.get_scheme(s).slow for s in lb.slow_schemes())


def test_a_plugin_registered_slow_is_skipped_on_big_meshes(tmp_path, monkeypatch):
    """No slow: key: a plugin with slow=True runs only on meshes of <= slow_max_N vertices; the built-in on all."""
    from curvature import schemes as registry
    from experiments.core.config import validate_model
    from experiments.studies import leaderboard as lb

    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "lb_slow_plugin.py").write_text(textwrap.dedent('''
        import curvature

        @curvature.scheme(name="lb_slow_G1", estimates="K", slow=True)
        def lb_slow_g1(rings):
            g = curvature.RingGeometry(rings)
            return 3.0 * g.defect / g.area
    '''))
    cfg = validate_model({"seed": 3, "n_jobs": 1, "backend": "sequential",
                          "schemes": ["G1", "lb_slow_plugin:lb_slow_g1"], "slow_max_N": 300, "protocols": ["sphere"],
                          "sphere": {"N": [100, 400], "trials": 1},
                          "fit": {"n_finest": 2}, "speed": {"N": 1000, "pilot_N": 1000, "budget_s": 5.0}},
                         lb.Config)
    try:
        assert cfg.slow is None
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
    np.testing.assert_allclose(lv[lv.scheme == "lb_slow_G1"].error_mean.to_numpy(), g1.error_mean.to_numpy(),
                               rtol=1e-12)


def test_bad_scheme_is_one_line_and_exit_2(tmp_path, run_main):
    from experiments.studies import leaderboard as lb

    out = tmp_path / "out"
    rc, stdout, stderr = run_main(lb.main, "--config", SMOKE_CONFIG, "--out", out, "--schemes", "G2", "no_such_scheme")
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
    ("tuning: [{factory: 'curvature.peers:make_igl_quadric', grid: [2, 1]}]\n",
     ["tuning[0].grid[1]", "make_igl_quadric(radius=1)", "replaces 1 by 2"]),
    ("tuning: [{factory: 'curvature.peers:no_such_factory', grid: [2]}]\n", ["tuning[0]", "no_such_factory"]),
    ("tuning: [{factory: 'curvature.peers:make_trimesh_ball', grid: [{radius: 2.0}]}]\n",
     ["tuning[0].grid[0]", "radius"]),
    ("tuning: [{factory: 'curvature.peers:make_igl_quadric', grid: [2, 2]}]\n", ["tuning[0].grid: 2 is listed twice"]),
])
def test_bad_configs_are_one_line_naming_the_key(tmp_path, text, words):
    from experiments.core.config import ConfigError, load_model
    from experiments.studies.leaderboard import Config

    p = tmp_path / "lb.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_model(p, Config)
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


@pytest.mark.parametrize(("text", "msg"), [
    ("ellipsoid: {axes: [1.0e300, 1.0e300, 1.0e300]}\n",  # was > 15 min at 4 GB (smoke config), no result
     "ellipsoid.axes: [1e+300, 1e+300, 1e+300] has an axis outside [0.0001, 10000]"),
    ("ellipsoid: {axes: [1.0e-300, 1.0, 1.0]}\n",
     "ellipsoid.axes: [1e-300, 1.0, 1.0] has an axis outside [0.0001, 10000]"),
    ("ellipsoid: {axes: [1.0e-3, 1.0, 1.0e3]}\n",
     "ellipsoid.axes: [0.001, 1.0, 1000.0]: the aspect ratio max / min = 1e+06 exceeds 30"),
    ("ellipsoid: {axes: [1.0, 2.0]}\n", "ellipsoid.axes: must be three semi-axes, got 2"),
    ("protocols: [sphere, noise]\nnoise: {N: [1000, 4000], c: [1.0e300]}\n",  # was exit 0, a meaningless summary
     "noise.c: 1e+300 gives sigma = c eta^p = 1.28e+299 eta at p = 2 on the coarsest mesh "
     "(eta ~ 0.128: noise.N = 1000)"),
])
def test_out_of_range_ellipsoid_and_noise_are_one_line_exit_2_and_keep_previous_results(assert_refused, tiny, text,
                                                                                       msg):
    """Refused before any work; the previous results (a copy of the session's smoke run) are kept."""
    from experiments.studies import leaderboard as lb

    assert_refused(lb, tiny,
                   CHEAP.replace("protocols: [sphere]\n",
                                 "" if "protocols" in text else "protocols: [sphere]\n") + text, msg)


def test_ellipsoid_bounds_at_their_ends_and_the_shipped_configs():
    from experiments.core.config import load_model, validate_model
    from experiments.studies import leaderboard as lb
    from experiments.studies import surfaces as sf  # the one ellipsoid bound, used by both studies

    lo, hi = sf.ELLIPSOID_SIZE
    for axes in ([lo, lo, lo], [hi, hi, hi], [1.0, 1.0, sf.ELLIPSOID_MAX_ASPECT], [hi / sf.ELLIPSOID_MAX_ASPECT, hi,
                                                                                   hi]):
        assert validate_model({"ellipsoid": {"axes": axes}}, lb.Config).ellipsoid.axes == axes
    assert sf.ellipsoid_check([1.0, 1.0, 1.01 * sf.ELLIPSOID_MAX_ASPECT]) and sf.ellipsoid_check([1.0, 1.0, 1.01 * hi])
    for p in (ROOT / "configs" / "leaderboard.yaml", ROOT / "tests" / "smoke" / "leaderboard.yaml"):
        assert load_model(p, lb.Config).ellipsoid.axes == [1.0, 1.5, 2.0]


def test_the_ellipsoid_size_bound_is_where_trimesh_ball_h_stops_being_scale_free():
    # ELLIPSOID_SIZE's documented measurement, for the peer that fails first: trimesh's ball H on axes (1, 1.5, 2) x s
    # gives H(s = 1) / s at s = 1e-5 .. 1e4 and is off by 16x at 1e-6.
    import curvature.peers  # noqa: F401  (registers the peers)
    from curvature.generate import random_ellipsoid

    if importlib.util.find_spec("trimesh") is None:
        pytest.skip("trimesh not installed")

    def h(s):
        v, f = random_ellipsoid(200, 7, axes=tuple(s * np.array([1.0, 1.5, 2.0])))
        return curvature.vertex_curvature(v, f, "trimesh_ball_H") * s

    ref = h(1.0)
    for s in (1e-5, 1e-4, 1e4):
        np.testing.assert_allclose(h(s), ref, rtol=1e-9)
    assert np.max(np.abs(h(1e-6) / ref - 1.0)) > 10.0


def test_tuning_shows_the_default_and_the_tuned_variant_labelled(tiny):
    """Every tuned family has a default and a tuned cell per protocol, each labelled with its parameter."""
    t = pd.read_csv(tiny / "tuning.csv", keep_default_na=False, na_values=[""])
    assert set(t.family) == {"igl_quadric", "trimesh_ball"}
    # only the quantities whose default is in schemes: (igl_quadric_k_min, trimesh_ball_K)
    assert set(zip(t.family, t.quantity)) == {("igl_quadric", "k_min"), ("trimesh_ball", "K")}
    q = t[(t.family == "igl_quadric") & (t.quantity == "k_min")]
    assert set(q.protocol) == {"regular", "sphere", "ellipsoid", "torus", "noise"}
    assert set(q.default_parameter) == {"radius=5"} and set(q.tuned_parameter) <= {"radius=2", "radius=5"}
    ball = t[(t.family == "trimesh_ball") & (t.protocol == "sphere")]
    assert set(ball.default_parameter) == {"factor=2"} and set(ball.tuned_parameter) <= {"factor=2", "fraction=0.2"}
    # radius 5 in the grid is the default itself: folded into it (2 variants, not 3)
    assert (q.n_variants == 2).all()
    md = (tiny / "leaderboard.md").read_text()
    assert "### Tuned peers" in md and "| igl_quadric | default |" in md and "| igl_quadric | tuned |" in md
    assert "[radius=5]" in md and "[factor=2]" in md
    s = pd.read_csv(tiny / "summary.csv", keep_default_na=False, na_values=[""])
    r2 = s[s.scheme == "igl_quadric_r2_k_min"]
    assert r2.variant.all() and set(r2.parameter) == {"radius=2"}
    assert (s[s.scheme == "igl_quadric_r2_k_min"].protocol == "sphere").any()
    prov = json.loads((tiny / "provenance.json").read_text())
    assert prov["tuning"]["entries"][0]["factory"] == "curvature.peers:make_igl_quadric"
    assert {v["scheme"] for v in prov["tuning"]["variants"]} == {"igl_quadric_k_min", "igl_quadric_r2_k_min",
                                                                 "trimesh_ball_K", "trimesh_ball_f0.2_K"}
    assert "next-to-finest" in prov["tuning"]["selection"]
    f = (tiny / "findings.md").read_text()
    assert "## Tuned peers: which parameter wins where" in f and "next-to-finest" in f


def test_tuning_selects_on_the_next_to_finest_level_not_the_finest():
    """A variant best at the finest level but worse at the one before is not chosen (the finest is held out)."""
    from experiments.studies import leaderboard as lb

    variants = [{"family": "fam", "factory": "m:f", "quantity": "K", "scheme": s, "parameter": p, "default": d}
                for s, p, d in (("a", "p=1", True), ("b", "p=2", False), ("c", "p=3", False))]
    err = {"a": [0.4, 0.2, 0.1], "b": [0.3, 0.05, 0.001], "c": [0.2, 0.01, 0.05]}  # sizes 100, 400, 1600
    levels = pd.DataFrame([{"protocol": "sphere", "case": "", "size": n, "scheme": s, "eta": 1.0 / n,
                            "error_mean": e[k], "error_median": e[k]} for s, e in err.items()
                           for k, n in enumerate((100, 400, 1600))])
    summary = pd.DataFrame([{"scheme": s, "protocol": "sphere", "case": "", "statistic": "mean", "error_mean": e[-1],
                             "error_median": e[-1], "order": 1.0, "converges": True, "exact": False, "size": 1600}
                            for s, e in err.items()])
    t = lb.tuning_table(levels, summary, variants, {"plot": {"regular_valence": 6}})
    assert len(t) == 1
    r = t.iloc[0]
    assert r.tuned_scheme == "c" and r.selected_at == 400 and r.selection_error == 0.01 and not r.best_on_test
    assert r.tuned_error == 0.05 and r.default_error == 0.1  # reported at the finest level
    # one common level only: chosen there, and flagged
    t1 = lb.tuning_table(levels[levels["size"] == 1600], summary, variants, {"plot": {"regular_valence": 6}})
    assert t1.iloc[0].tuned_scheme == "b" and bool(t1.iloc[0].best_on_test)


def test_a_users_factory_declares_its_grid_the_same_way(tmp_path, monkeypatch):
    """tuning: accepts any package.module:function factory returning registered records."""
    from curvature import schemes as registry
    from experiments.core.config import validate_model
    from experiments.studies import leaderboard as lb

    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "lb_factory.py").write_text(textwrap.dedent('''
        import curvature

        def make_scaled_g1(c=3.0):
            def f(rings):
                g = curvature.RingGeometry(rings)
                return c * g.defect / g.area
            return {"K": curvature.register_scheme(f, name=f"lb_g1_c{c:g}", estimates="K")}
    '''))
    try:
        import lb_factory

        lb_factory.make_scaled_g1()  # the default, listed in schemes: (a family is tuned where its default runs)
        cfg = validate_model({"seed": 3, "n_jobs": 1, "backend": "sequential", "schemes": ["G1", "lb_g1_c3"],
                        "protocols": ["sphere"], "sphere": {"N": [100, 400, 1600], "trials": 1}, "fit": {"n_finest": 2},
                        "speed": {"N": 1000, "pilot_N": 1000, "budget_s": 5.0},
                        "tuning": [{"factory": "lb_factory:make_scaled_g1", "grid": [2.0, 4.0]}]}, lb.Config)
        out = lb.compute(cfg)
    finally:
        sys.modules.pop("lb_factory", None)
        for c in ("3", "2", "4"):
            registry._REGISTRY.pop(f"lb_g1_c{c}", None)
    t = out.tables["tuning.csv"]
    assert len(t) == 1 and t.iloc[0].default_scheme == "lb_g1_c3" and t.iloc[0].default_parameter == "c=3"
    assert t.iloc[0].tuned_parameter == "c=3"  # c = 3 is G1; c = 2 and 4 are off by a third
    assert "lb_g1_c2" not in set(out.tables["speed.csv"].scheme)
