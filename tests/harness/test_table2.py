"""Table 2 (random spheres): config, published transcription, measures, analysis, reproducibility, atomicity."""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import curvature
from curvature import mesh as mg
from curvature.generate import icosphere, random_sphere
from experiments.core.config import ConfigError
from experiments.paper import table2 as t2
from experiments.paper import table2_analysis as rep
from experiments.paper import table2_tables as rep_tables
from experiments.paper import table2_tails as rep_tails
from tests.harness.smokeruns import without_figures

ROOT = Path(__file__).resolve().parents[2]
SCHEMES = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]


def _cfg(d, source="<dict>"):
    return t2.load_config({"schemes": SCHEMES, **d}, source)


# --- config ----------------------------------------------------------------------


@pytest.mark.parametrize("name", ["table2.yaml", "table2_large.yaml"])
def test_shipped_configs_are_valid(name):
    cfg = t2.load_config(ROOT / "configs" / name)
    assert len(cfg.trials) == len(cfg.N)
    assert set(cfg.schemes) <= set(curvature.list_schemes())
    assert cfg.trials == [100] * 5 or name != "table2.yaml"  # issue 13: at least 100 trials per N


def test_default_config_matches_the_paper_sizes():
    cfg = t2.load_config(ROOT / "configs" / "table2.yaml")
    pub = rep.load_published(ROOT / "configs" / "published" / "table2.yaml")
    assert cfg.N == list(pub.index)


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
        ({"fit": {"n_finest": 1}}, "fit.n_finest"),
        ({"schemes": ["G2"], "g5_starts": True}, "g5_starts"),
        ({"g5_starts": "yes"}, "g5_starts"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_config_values_name_the_key(bad, key):
    with pytest.raises(ConfigError, match=rf"cfg\.yaml: .*{key}"):
        _cfg(bad, "cfg.yaml")


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"N": [30, 3]}, "N[1]: must be >= 4 (got 3)"),
        ({"N": [30, 100, 30]}, "N: 30 is listed twice"),
        ({"N": []}, "N: must not be empty"),
        ({"schemes": ["G2", "G7"]}, "schemes: scheme: unknown name 'G7'"),
        ({"schemes": ["G2", "defect"]}, "schemes: scheme 'defect': an auxiliary quantity"),
        ({"schemes": ["G2", "no_such_module_xyz:f"]}, "schemes: scheme 'no_such_module_xyz:f': cannot import"),
        ({"tail_fraction": 0.7}, "tail_fraction: must be < 0.5 (got 0.7)"),
        ({"schemes": ["G2", "G5", "G2"]}, "schemes: 'G2' is listed twice"),
        ({"fit": {"n_finest": 1}}, "fit.n_finest: must be >= 2 (got 1)"),
        ({"trials": [2, 0, 2, 2, 2]}, "trials: every entry must be >= 1, 0 is not"),
    ],
)
def test_bad_config_messages_are_precise(bad, message):
    with pytest.raises(ConfigError, match="^cfg\\.yaml: " + re.escape(message)) as exc:
        _cfg(bad, "cfg.yaml")
    assert "\n" not in str(exc.value)


def test_schemes_key_is_required():
    with pytest.raises(ConfigError, match="schemes"):
        t2.load_config({"N": [30]}, "cfg.yaml")


def test_cli_bad_config_exits_nonzero_with_one_line(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("N: [30, 2]\ntrials: 1\nschemes: [G2]\n")
    code = t2.main(["--config", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code != 0
    assert err.count("\n") == 1 and "N" in err and str(p) in err
    assert err.startswith(f"experiments.paper.table2: error: {p}: N[1]: must be >= 4 (got 2)")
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
    p.write_text("source: x\nkey: N\nquantities: [eta]\ncolumns: {eps1: G1, eps2: G2, eps4: G4, eps5: G5, epsH: H1}\n"
                 "rows:\n  - {N: 30, eta: '0.7', eps1: '1', eps2: '1', eps4: '1', eps5: one, epsH: '1'}\n")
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
    a = t2.trial_plan(_cfg({"N": [30], "trials": 3}))
    b = t2.trial_plan(_cfg({"N": [100, 30], "trials": [2, 3]}))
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
    lo = s[s["scheme"] == "G2"].sort_values("N")["local_order"].to_numpy()
    assert np.isnan(lo[0]) and lo[1:] == pytest.approx(2.0, abs=0.05)  # every cell gets its order
    # Mean of eta and of C eta^2 over trials: not exactly a power law, but close.
    assert fits.loc["G2", "order_all"] == pytest.approx(2.0, abs=0.01)
    assert fits.loc["G1", "order_all"] == pytest.approx(0.0, abs=1e-9)
    assert fits.loc["G2", "levels_finest"] == 3


def _published(**cols):
    pub = pd.DataFrame({"eta": [0.7, 0.4, 0.2, 0.1], **cols}, index=pd.Index([30, 100, 400, 1300], name="N"))
    pub.attrs["columns"] = {c: {"eps1": "G1", "eps2": "G2", "epsH": "H1"}[c] for c in cols}
    pub.attrs["columns_of"] = {v: k for k, v in pub.attrs["columns"].items()}
    pub.attrs["compare"] = dict(pub.attrs["columns_of"])
    return pub


def test_summarize_statistics_and_interval_verdicts():
    err = _synthetic_errors(trials=40)
    rng = np.random.default_rng(1)
    err["mean_abs_error"] *= 1 + 0.05 * rng.standard_normal(len(err))  # scatter over trials
    g1 = err[(err["scheme"] == "G1") & (err["N"] == 100)]["mean_abs_error"].to_numpy()
    lo_band, hi_band = np.percentile(g1, [2.5, 97.5])
    pub = _published(eps1=[3.0, (g1.mean() + hi_band) / 2, 1e9, 1e-9], eps2=[1e9] * 4)
    s = rep.summarize(err, pub, ["G1", "G2"], bootstrap_seeds={n: 5 for n in (30, 100, 400, 1300)})
    r = s[(s["scheme"] == "G1") & (s["N"] == 100)].iloc[0]
    assert r["error_mean"] == pytest.approx(g1.mean()) and r["error_std"] == pytest.approx(g1.std(ddof=1))
    assert r["trials"] == 40
    assert r["trial_low"] == pytest.approx(lo_band) and r["trial_high"] == pytest.approx(hi_band)
    # The bootstrap interval of the mean is about mean +- 1.96 sd / sqrt(T), far narrower than the band.
    half = 1.96 * g1.std(ddof=1) / math.sqrt(40)
    assert r["ci_low"] < r["error_mean"] < r["ci_high"]
    assert (r["ci_high"] - r["ci_low"]) / 2 == pytest.approx(half, rel=0.2)
    assert r["verdict"] == "within single-trial scatter"  # between the interval of the mean and the band
    assert r["frac_trials_le_paper"] == pytest.approx(np.mean(g1 <= r["published"]))
    g1n = s[s["scheme"] == "G1"].set_index("N")
    assert g1n.loc[30, "verdict"] == "consistent with our mean"  # exactly the constant 3.0 * (1 + noise)
    assert g1n.loc[400, "verdict"] == "paper higher" and g1n.loc[1300, "verdict"] == "paper lower"
    assert "z" not in s.columns
    assert list(s.columns[:11]) == ["N", "scheme", "eta_mean", "error_mean", "ci_low", "ci_high", "local_order",
                                    "trials", "published", "ratio", "verdict"]
    # Seeded: the same seeds give the same interval, another seed another one.
    again = rep.summarize(err, pub, ["G1", "G2"], bootstrap_seeds={n: 5 for n in (30, 100, 400, 1300)})
    pd.testing.assert_frame_equal(s, again)
    other = rep.summarize(err, pub, ["G1", "G2"], bootstrap_seeds={n: 6 for n in (30, 100, 400, 1300)})
    assert not np.array_equal(other["ci_low"], s["ci_low"])


def test_verdict_from_intervals():
    ci, band = (1.0, 1.1), (0.8, 1.4)
    assert rep.verdict_from_intervals(1.05, ci, band) == "consistent with our mean"
    assert rep.verdict_from_intervals(1.3, ci, band) == "within single-trial scatter"
    assert rep.verdict_from_intervals(0.9, ci, band) == "within single-trial scatter"
    assert rep.verdict_from_intervals(0.7, ci, band) == "paper lower"
    assert rep.verdict_from_intervals(1.5, ci, band) == "paper higher"
    assert rep.verdict_from_intervals(1.1004, ci, band) == "consistent with our mean"  # printed 1.100 meets it
    assert rep.verdict_from_intervals(float("nan"), ci, band) == "no published value"


def test_bootstrap_interval_covers_the_mean_and_is_paired():
    from experiments.core.fitting import bootstrap_mean_ci

    x = np.random.default_rng(0).normal(5.0, 2.0, (400, 1))
    lo, hi = bootstrap_mean_ci(np.hstack([x, 2 * x]), seed=3)
    assert lo[0] < x.mean() < hi[0]
    assert (hi[0] - lo[0]) / 2 == pytest.approx(1.96 * 2.0 / 20, rel=0.15)
    np.testing.assert_allclose([lo[1], hi[1]], [2 * lo[0], 2 * hi[0]])  # same resampled rows for every column
    lo1, hi1 = bootstrap_mean_ci(x[:1], seed=3)
    assert lo1[0] == hi1[0] == x[0, 0]


def test_tail_table_on_a_pareto_sample():
    rng = np.random.default_rng(0)
    pareto = 1.0 / rng.uniform(size=200_000)  # P(X > x) = 1/x for x >= 1
    light = np.abs(rng.normal(size=200_000))
    pooled = {100: {"errors": {"G5": pareto, "G2": light}, "g5_denominator": 1.0 / pareto}}
    t = rep_tails.tail_table(pooled, 0.001).set_index("scheme")
    assert t.loc["G5", "tail_index"] == pytest.approx(1.0, abs=0.1)
    assert t.loc["G2", "tail_index"] > 3
    x = np.sort(pareto)
    assert t.loc["G5", "removed"] == 200
    assert t.loc["G5", "eps_trimmed"] == pytest.approx(x[:-200].mean())
    assert t.loc["G5", "worst_share"] == pytest.approx(x[-200:].sum() / x.sum())
    assert t.loc["G5", "den_median_worst"] < 1e-3 < t.loc["G5", "den_median_all"]
    assert np.isnan(t.loc["G2", "den_median_all"])


def test_verdict_uses_the_printed_rounding():
    assert rep.half_unit(9.648e-4) == pytest.approx(5e-8)
    assert rep.half_unit(0.1905) == pytest.approx(5e-5)
    # 0.19054 printed as 1.905e-01 is consistent with a trial at 0.19054.
    assert rep.verdict(0.1905, 0.19054, 0.2) == "inside"
    assert rep.verdict(0.1905, 0.19056, 0.2) == "paper lower"
    assert rep.verdict(0.1905, 0.1, 0.19044) == "paper higher"
    assert rep.verdict(float("nan"), 0, 1) == "no published value"
    assert rep.verdict(0.056, 0.0565, 0.057, halfwidth=5e-4) == "inside"


def test_g4_g2_gap_per_size_detects_identical_and_different_areas():
    err = _synthetic_errors()
    g4 = err[err["scheme"] == "G2"].assign(scheme="G4")
    mixed = err[err["scheme"] == "G2"].assign(scheme="G4_mixed")
    mixed["mean_abs_error"] *= 1.01
    ev = rep.g4_g2_gap_per_size(pd.concat([err, g4, mixed]), None)
    assert (ev["rel_diff_G4_G2_max"] == 0).all()
    assert ev["rel_diff_mixed_G2_min"].to_numpy() == pytest.approx(0.01)
    assert (ev["same_4_digits_mixed"] == 0).all()
    assert rep.g4_g2_gap_per_size(err, None) is None


def test_tables_render_every_size_and_column():
    err = _synthetic_errors()
    pub = _published(eps1=[1.0] * 4, eps2=[1.0] * 4)
    s = rep.summarize(err, pub, ["G1", "G2"])
    md = rep_tables.table_markdown(s, pub, ["G1", "G2"])
    tex = rep_tables.table_latex(s, pub)
    for n in (30, 100, 400, 1300):
        assert f"| {n} |" in md and f"{n} & ours" in tex
    assert "ε1 (G1)" in md and "ε2 (G2)" in md and "ε5" not in md
    assert r"\varepsilon(" + curvature.get_scheme("G2").latex + ")" in tex
    md0 = rep_tables.table_markdown(rep.summarize(err, None, ["G1", "G2"]), None, ["G1", "G2"])
    assert "ε (G1)" in md0 and "paper" not in md0.split("\n", 4)[-1]


# --- end to end ---------------------------------------------------------------------------

TINY = {"N": [20, 60], "trials": [3, 2], "schemes": ["G1", "G2", "G4", "G4_mixed", "G5", "H1"], "seed": 11,
        "figure_max_n": 60, "fit": {"n_finest": 2}}


def _run(tmp_path, name, **over):
    cfg = t2.load_config({**TINY, **over}, f"{name}.yaml")
    return t2.run(cfg, tmp_path / name, progress=False)


@pytest.fixture(scope="module")
def seq_output(tmp_path_factory):
    """One sequential run of TINY (``<tmp>/seq``), shared: tests read it, or copy it (``shutil.copytree``) as the
    previous results a failed run must keep."""
    with without_figures():  # its figures: the slow tier's smoke run (tests/harness/test_make_targets.py)
        return _run(tmp_path_factory.mktemp("table2_tiny"), "seq", n_jobs=1, backend="sequential")


def test_outputs_of_a_run(seq_output):
    # (the same numbers on loky: tests/harness/test_experiment_contract.py)
    a = seq_output
    for name in ("comparison.md", "provenance.json", "meshes.csv", "tails.csv"):
        assert (a / name).stat().st_size > 0
    sm = pd.read_csv(a / "summary.csv")
    assert ((sm["ci_low"] <= sm["error_mean"] + 1e-15) & (sm["error_mean"] <= sm["ci_high"] + 1e-15)).all()
    assert (sm["trial_low"] <= sm["trial_high"]).all()
    assert sm["tail_index"].notna().all()  # merged from tails.csv
    tails = pd.read_csv(a / "tails.csv")
    assert set(tails["scheme"]) == set(TINY["schemes"]) and (tails["eps_trimmed"] <= tails["eps"]).all()
    # tails.csv pools the same per-vertex errors errors.csv averages per trial (every trial has N vertices).
    g2 = tails[(tails["scheme"] == "G2") & (tails["N"] == 60)].iloc[0]
    assert g2["eps"] == pytest.approx(sm[(sm["scheme"] == "G2") & (sm["N"] == 60)]["error_mean"].iloc[0])
    assert "## Ranking at the finest level (N = 60)" in (a / "comparison.md").read_text()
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


def test_failed_run_leaves_previous_results(tmp_path, monkeypatch, seq_output):
    out = tmp_path / "res"
    shutil.copytree(seq_output, out)  # a previous table2 output
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    from experiments.paper import table2_plots

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(table2_plots, "convergence_plot", boom)  # the first figure, written after the tables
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


PLUGIN = """
import numpy as np
import curvature


@curvature.scheme(name="t2_my_g2", estimates="K", label="G2 by hand")
def my_g2(rings):
    g = curvature.RingGeometry(rings)
    return g.defect / g.module


@curvature.scheme(name="t2_my_h", estimates="H", signed=False)
def my_h(rings):
    return curvature.ring_curvature(rings, "H1")
"""


def test_a_plugin_scheme_is_treated_like_a_builtin(tmp_path, monkeypatch):
    (tmp_path / "c_plugin_table2.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = t2.load_config({**TINY, "schemes": ["G2", "c_plugin_table2:my_g2", "H1", "c_plugin_table2:my_h", "G5"],
                        "published": str(ROOT / "configs" / "published" / "table2.yaml"), "N": [30, 100],
                        "trials": [3, 2], "figure_max_n": 0, "backend": "sequential", "n_jobs": 1},
                       "plugin.yaml")
    assert cfg.schemes == ["G2", "t2_my_g2", "H1", "t2_my_h", "G5"]  # outputs use the registered names
    with without_figures(keep=("convergence.png",)):  # the others: the slow tier's smoke run
        out = t2.run(cfg, tmp_path / "res", progress=False)
    assert (out / "convergence.png").stat().st_size > 10_000  # drawn with the plugins' names and the paper's values
    err = pd.read_csv(out / "errors.csv")
    w = err.pivot_table(index=["N", "trial"], columns="scheme", values="mean_abs_error")
    np.testing.assert_allclose(w["t2_my_g2"], w["G2"], rtol=1e-12)  # a copy of G2 gives G2's numbers
    np.testing.assert_allclose(w["t2_my_h"], w["H1"], rtol=1e-12)  # an unsigned H scheme is compared with |H| = 1
    sm = pd.read_csv(out / "summary.csv").set_index(["N", "scheme"])
    for n in (30, 100):
        mine = sm.loc[(n, "t2_my_g2")]
        assert np.isnan(mine["published"]) and mine["verdict"] == "no published value"
        assert mine["best_published_scheme"] == "G2"  # the smallest printed eps of a K scheme at N = 30, 100
        assert mine["ratio_to_best_ours"] == pytest.approx(1.0, rel=1e-12)
        assert sm.loc[(n, "t2_my_h"), "best_published_scheme"] == "H1"
    md = (out / "table2.md").read_text()
    assert "ε (t2_my_g2)" in md and "(best: G2)" in md
    comp = (out / "comparison.md").read_text()
    assert "t2_my_g2" in comp.split("## Ranking at the finest level")[1]




def test_schemes_without_g2_or_g5_need_no_other_key(tmp_path):
    # make table2 SCHEMES="G1 H1": the triangulation figure takes the first scheme, no G5 start study.
    cfg = _cfg({**TINY, "schemes": ["G1", "H1"], "backend": "sequential", "n_jobs": 1})
    assert cfg.figure_scheme == "G1" and cfg.g5_starts is False
    with without_figures(keep=("triangulations.png",)):  # the figure checked here; the smoke run draws the others
        out = t2.run(cfg, tmp_path / "o", progress=False)
    assert not (out / "g5_starts.csv").exists() and (out / "triangulations.png").exists()
    with pytest.raises(ConfigError, match="g5_starts: true needs G5"):
        _cfg({"schemes": ["G1"], "g5_starts": True})
