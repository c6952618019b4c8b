"""Table 2 (random spheres): config, published transcription, measures, analysis, reproducibility, atomicity."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from curvature.generate import icosphere, random_sphere
from experiments import _meshgen as mg
from experiments import table2 as t2
from experiments import table2_report as rep
from experiments.config import ConfigError

ROOT = Path(__file__).resolve().parents[1]


# --- config ----------------------------------------------------------------------


@pytest.mark.parametrize("name", ["table2.yaml", "table2_large.yaml"])
def test_shipped_configs_are_valid(name):
    cfg = t2.load(ROOT / "configs" / name)
    assert len(cfg["trials"]) == len(cfg["N"])
    assert set(cfg["schemes"]) <= set(t2.SCHEME_CHOICES)


def test_default_config_matches_the_paper_sizes():
    cfg = t2.load(ROOT / "configs" / "table2.yaml")
    pub = rep.load_published(ROOT / "configs" / "published" / "table2.yaml")
    assert cfg["N"] == list(pub.index)


@pytest.mark.parametrize(
    "bad, key",
    [
        ({"N": [30, 3]}, "N"),
        ({"N": [30, 30]}, "N"),
        ({"N": []}, "N"),
        ({"N": "30"}, "N"),
        ({"trials": 0}, "trials"),
        ({"trials": [2, 2]}, "trials"),  # 5 default sizes
        ({"schemes": ["G2", "G7"]}, "schemes"),
        ({"schemes": ["G2", "G2"]}, "schemes"),
        ({"schemes": ["G1"], "figure_scheme": "G2"}, "figure_scheme"),
        ({"n_jobs": 0}, "n_jobs"),
        ({"backend": "mpi"}, "backend"),
        ({"fit_finest": 1}, "fit_finest"),
        ({"schemes": ["G2"], "g5_starts": True}, "g5_starts"),
        ({"g5_starts": "yes"}, "g5_starts"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_config_values_name_the_key(bad, key):
    with pytest.raises(ConfigError, match=rf"cfg\.yaml: .*{key}"):
        t2.from_dict(bad, "cfg.yaml")


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"N": [30, 3]}, "N: every entry must be >= 4, 3 is not"),
        ({"N": [30, 100, 30]}, "N: 30 is listed twice"),
        ({"N": []}, "N: must not be empty"),
        ({"schemes": ["G2", "G7"]}, "schemes: 'G7' is not one of G1"),
        ({"schemes": ["G2", "G5", "G2"]}, "schemes: 'G2' is listed twice"),
        ({"fit_finest": 1}, "fit_finest: must be >= 2"),
        ({"trials": [2, 0, 2, 2, 2]}, "trials: every entry must be >= 1, 0 is not"),
    ],
)
def test_bad_config_messages_are_precise(bad, message):
    with pytest.raises(ConfigError, match="^cfg\\.yaml: " + re.escape(message)):
        t2.from_dict(bad, "cfg.yaml")


def test_cli_bad_config_exits_nonzero_with_one_line(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("N: [30, 2]\ntrials: 1\n")
    code = t2.main(["--config", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code != 0
    assert err.count("\n") == 1 and "N" in err and str(p) in err
    assert err.startswith(f"experiments.table2: error: {p}: N: every entry must be >= 4, 2 is not")
    assert not (tmp_path / "out").exists()


def test_cli_missing_config_file(tmp_path, capsys):
    code = t2.main(["--config", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code != 0 and err.count("\n") == 1 and "not found" in err


# --- the published transcription ---------------------------------------------------


def test_published_table_structure_and_paper_identity():
    pub = rep.load_published(ROOT / "configs" / "published" / "table2.yaml")
    assert list(pub.columns) == ["eta", "eps1", "eps2", "eps4", "eps5", "epsH"]
    assert pub.index.is_monotonic_increasing
    # The paper prints eps4 == eps2 in every row, and eta decreases with N.
    assert (pub["eps4"] == pub["eps2"]).all()
    assert (np.diff(pub["eta"]) < 0).all()


def test_published_bad_entry_is_a_config_error(tmp_path):
    p = tmp_path / "pub.yaml"
    p.write_text("source: x\nrows:\n  - {N: 30, eta: 0.7, eps1: 1, eps2: 1, eps4: 1, eps5: one, epsH: 1}\n")
    with pytest.raises(ConfigError, match=r"rows\[0\]\.eps5"):
        rep.load_published(p)


# --- per-mesh measures --------------------------------------------------------------


def test_table2_uses_the_shared_edge_helpers():
    assert t2.unique_edges is mg.unique_edges and t2.mean_edge_length is mg.mean_edge_length


def test_unique_edges_and_eta_on_the_icosahedron():
    v, f = icosphere(0)
    e = mg.unique_edges(f)
    assert e.shape == (30, 2) and (e[:, 0] < e[:, 1]).all()
    eta, eta_std = mg.mean_edge_length(v, f, return_std=True)
    assert mg.mean_edge_length(v, f) == eta
    # Edge of the icosahedron inscribed in the unit sphere: 4 / sqrt(10 + 2 sqrt 5).
    assert eta == pytest.approx(4.0 / math.sqrt(10.0 + 2.0 * math.sqrt(5.0)), rel=1e-12)
    assert eta_std < 1e-12
    assert t2.obtuse_fraction(v, f) == 0.0


def test_unique_edges_match_numpy_unique_and_euler():
    v, f = random_sphere(300, 7)
    e = mg.unique_edges(f)
    ref = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    assert np.array_equal(e, ref)
    assert len(e) == 3 * len(v) - 6  # closed genus-0 triangulation
    assert mg.euler_characteristic(v, f) == 2
    assert mg.unique_edges(np.zeros((0, 3), int)).shape == (0, 2)


def test_obtuse_fraction_counts_obtuse_triangles():
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 0.1, 0], [0.5, 2.0, 0]], float)
    f = np.array([[0, 1, 2], [0, 1, 3]])  # first obtuse at vertex 2, second acute
    assert t2.obtuse_fraction(v, f) == 0.5


def test_error_stats_known_values_and_nan():
    vals = np.array([1.0, 1.5, 0.0, np.nan, 3.0])  # |.-1| = 0, .5, 1, nan, 2
    s = t2.error_stats(vals)
    assert s["n_undefined"] == 1
    assert s["mean_abs_error"] == pytest.approx(3.5 / 4)
    assert s["median_abs_error"] == pytest.approx(0.75)
    assert s["max_abs_error"] == 2.0
    assert s["p95_abs_error"] == pytest.approx(np.percentile([0, 0.5, 1, 2], 95))
    assert math.isnan(t2.error_stats(np.full(3, np.nan))["mean_abs_error"])


def test_trial_seeds_do_not_depend_on_other_sizes():
    a = t2.trial_plan(t2.from_dict({"N": [30], "trials": 3}))
    b = t2.trial_plan(t2.from_dict({"N": [100, 30], "trials": [2, 3]}))
    seeds_a = [(d["trial"], d["seed"]) for d in a]
    seeds_b = sorted((d["trial"], d["seed"]) for d in b if d["N"] == 30)
    assert sorted(seeds_a) == seeds_b
    assert len({d["seed"] for d in b}) == len(b)


# --- analysis on synthetic data ---------------------------------------------------------


def _synthetic_errors(order=2.0, const=3.0, ns=(30, 100, 400, 1300), trials=4, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for n in ns:
        for t in range(trials):
            eta = 4.0 / math.sqrt(n) * (1 + 0.01 * rng.standard_normal())
            for scheme, p in (("G2", order), ("G1", 0.0)):
                e = const * eta**p
                rows.append(dict(N=n, trial=t, seed=t, eta=eta, scheme=scheme, mean_abs_error=e,
                                 median_abs_error=e / 2, p95_abs_error=2 * e, max_abs_error=3 * e, n_undefined=0))
    return pd.DataFrame(rows)


def test_fit_orders_recovers_synthetic_power_law():
    err = _synthetic_errors(order=2.0)
    s = rep.summarize(err, None, ["G1", "G2"])
    fits = rep.fit_orders(s, 3).set_index("scheme")
    # Mean of eta and of C eta^2 over trials: not exactly a power law, but close.
    assert fits.loc["G2", "order_all"] == pytest.approx(2.0, abs=0.01)
    assert fits.loc["G1", "order_all"] == pytest.approx(0.0, abs=1e-9)
    assert fits.loc["G2", "levels_finest"] == 3


def test_summarize_statistics_and_verdicts():
    err = _synthetic_errors()
    pub = pd.DataFrame({"eta": [0.7, 0.4, 0.2, 0.1], "eps1": [3.0, 3.0, 3.0, 2.0], "eps2": [1e9] * 4,
                        "eps4": [1e9] * 4, "eps5": [1.0] * 4, "epsH": [1.0] * 4},
                       index=pd.Index([30, 100, 400, 1300], name="N"))
    s = rep.summarize(err, pub, ["G1", "G2"])
    g2 = s[(s["scheme"] == "G2") & (s["N"] == 100)].iloc[0]
    x = err[(err["scheme"] == "G2") & (err["N"] == 100)]["mean_abs_error"].to_numpy()
    assert g2["error_mean"] == pytest.approx(x.mean())
    assert g2["error_std"] == pytest.approx(x.std(ddof=1))
    assert g2["trials"] == 4
    assert g2["ratio"] == pytest.approx(x.mean() / 1e9)
    assert g2["z"] == pytest.approx((1e9 - x.mean()) / x.std(ddof=1))
    assert g2["verdict"] == "paper higher"
    g1 = s[s["scheme"] == "G1"].set_index("N")
    assert list(g1["verdict"]) == ["inside", "inside", "inside", "paper lower"]
    assert list(s.columns[:9]) == ["N", "scheme", "eta_mean", "error_mean", "error_std", "trials", "published",
                                   "ratio", "verdict"]


def test_verdict_uses_the_printed_rounding():
    assert rep.half_unit(9.648e-4) == pytest.approx(5e-8)
    assert rep.half_unit(0.1905) == pytest.approx(5e-5)
    # 0.19054 printed as 1.905e-01 is consistent with a trial at 0.19054.
    assert rep.verdict(0.1905, 0.19054, 0.2) == "inside"
    assert rep.verdict(0.1905, 0.19056, 0.2) == "paper lower"
    assert rep.verdict(0.1905, 0.1, 0.19044) == "paper higher"
    assert rep.verdict(float("nan"), 0, 1) == "no published value"
    assert rep.verdict(0.056, 0.0565, 0.057, halfwidth=5e-4) == "inside"


def test_g4_area_evidence_detects_identical_and_different_areas():
    err = _synthetic_errors()
    g4 = err[err["scheme"] == "G2"].assign(scheme="G4")
    mixed = err[err["scheme"] == "G2"].assign(scheme="G4_mixed")
    mixed["mean_abs_error"] *= 1.01
    ev = rep.g4_area_evidence(pd.concat([err, g4, mixed]), None)
    assert (ev["rel_diff_G4_G2_max"] == 0).all()
    assert ev["rel_diff_mixed_G2_min"].to_numpy() == pytest.approx(0.01)
    assert (ev["same_4_digits_mixed"] == 0).all()
    assert rep.g4_area_evidence(err, None) is None


def test_tables_render_every_size_and_column():
    err = _synthetic_errors()
    s = rep.summarize(err, None, ["G1", "G2"])
    md = rep.table_markdown(s, None, ["G1", "G2"])
    tex = rep.table_latex(s, None)
    for n in (30, 100, 400, 1300):
        assert f"| {n} |" in md and f"{n} & ours" in tex
    assert "ε1 (G1)" in md and r"\varepsilon^{(2)}" in tex and "ε5" not in md


# --- end to end ---------------------------------------------------------------------------

TINY = {"N": [20, 60], "trials": [3, 2], "schemes": ["G1", "G2", "G4", "G4_mixed", "G5", "H1"], "seed": 11,
        "figure_max_n": 60, "fit_finest": 2}


def _run(tmp_path, name, **over):
    cfg = t2.from_dict({**TINY, **over}, f"{name}.yaml")
    return t2.run(cfg, tmp_path / name, progress=False)


def test_results_identical_for_one_and_two_jobs(tmp_path):
    a = _run(tmp_path, "seq", n_jobs=1, backend="sequential")
    b = _run(tmp_path, "par", n_jobs=2, backend="loky")
    for name in ("errors.csv", "summary.csv", "g5_starts.csv", "table2.md", "table2.tex"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    for name in ("comparison.md", "convergence.png", "triangulations.png", "provenance.json", "meshes.csv"):
        assert (a / name).stat().st_size > 0
    err = pd.read_csv(a / "errors.csv")
    assert list(err.columns[:9]) == ["N", "trial", "seed", "eta", "scheme", "mean_abs_error", "median_abs_error",
                                     "p95_abs_error", "max_abs_error"]
    assert len(err) == (3 + 2) * 6
    w = err.pivot_table(index=["N", "trial"], columns="scheme", values="mean_abs_error")
    np.testing.assert_allclose(w["G4"], w["G2"], rtol=1e-12)  # circumcentric Voronoi area == S_p
    assert ((err["median_abs_error"] <= err["p95_abs_error"]) & (err["p95_abs_error"] <= err["max_abs_error"])).all()
    # g5_starts.csv: the smallest-index start is the mesh module's G5; best <= random, mean <= worst.
    g5 = pd.read_csv(a / "g5_starts.csv").set_index(["N", "trial"])
    np.testing.assert_allclose(g5["eps5_smallest"], w["G5"].loc[g5.index], rtol=1e-12)
    assert (g5["eps5_best"] <= g5["eps5_random"]).all() and (g5["eps5_random"] <= g5["eps5_worst"]).all()
    assert (g5["eps5_best"] <= g5["eps5_start_mean"]).all() and (g5["start_spread_mean"] > 0).all()
    # The per-trial seed reproduces the mesh: eta recomputed from random_sphere(N, seed).
    row = err.iloc[0]
    v, f = random_sphere(int(row["N"]), int(row["seed"]))
    assert mg.mean_edge_length(v, f) == row["eta"]


def test_failed_run_leaves_previous_results(tmp_path, monkeypatch):
    out = _run(tmp_path, "res", n_jobs=1, backend="sequential")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    from experiments import table2_plots

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(table2_plots, "triangulations_plot", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        _run(tmp_path, "res", n_jobs=1, backend="sequential", seed=12)
    after = {p.name: p.read_bytes() for p in out.iterdir()}
    assert after == before
    assert [p.name for p in tmp_path.iterdir()] == ["res"]  # no temporary folder left behind


def test_g5_start_study_is_start_free_on_a_regular_mesh():
    # Icosahedron: every ring is regular (equal edges and angles), so shifting p_1 re-indexes the
    # cyclic sums of Section 5 and G5 cannot depend on the start.
    v, f = icosphere(0)
    s = t2.g5_start_study(v, f, seed=0)
    assert s["start_spread_mean"] < 1e-12
    assert s["eps5_best"] == pytest.approx(s["eps5_worst"], rel=1e-10)
    assert s["eps5_smallest"] == pytest.approx(s["eps5_random"], rel=1e-10)
