"""Table 2, issue 20: the heavy-tail rule (median trial, percentile), eps / eta^p, two seeds, the Voronoi identity."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from curvature.generate import random_sphere
from experiments.paper import table2 as t2
from experiments.paper import table2_analysis as rep
from experiments.paper import table2_tails


def test_heavy_tail_is_decided_from_the_tail_index():
    assert rep.is_heavy_tailed(0.99) and rep.is_heavy_tailed(1.9)
    assert not rep.is_heavy_tailed(2.0) and not rep.is_heavy_tailed(7.5)
    assert not rep.is_heavy_tailed(float("nan"))  # unmeasured: not heavy


def test_median_interval_is_the_binomial_order_statistic_interval():
    from scipy.stats import binom  # here: scipy.stats takes 0.7 s to import, at collection in every worker

    x = np.random.default_rng(0).standard_cauchy(100)  # no mean at all
    lo, hi = rep.median_interval(x, 0.95)
    s = np.sort(x)
    assert lo <= np.median(x) <= hi
    # Coverage of [x_(k), x_(n+1-k)] is P(k <= B < n+1-k), B ~ Bin(100, 1/2): at least 95 %, the smallest such.
    k = int(np.searchsorted(s, lo)) + 1  # 1-based rank of lo
    assert s[k - 1] == lo and s[100 - k] == hi
    cover = binom.cdf(100 - k, 100, 0.5) - binom.cdf(k - 1, 100, 0.5)
    assert cover >= 0.95 and binom.cdf(100 - k - 1, 100, 0.5) - binom.cdf(k, 100, 0.5) < 0.95
    assert rep.median_interval([2.0], 0.95) == (2.0, 2.0)
    assert all(math.isnan(v) for v in rep.median_interval([np.nan], 0.95))


def test_verdict_from_median():
    mci, band = (1.0, 1.1), (0.5, 3.0)
    assert rep.verdict_from_median(1.05, mci, band) == rep.MEDIAN_VERDICT
    assert rep.verdict_from_median(2.5, mci, band) == "within single-trial scatter"
    assert rep.verdict_from_median(0.4, mci, band) == "paper lower"
    assert rep.verdict_from_median(3.5, mci, band) == "paper higher"
    assert rep.verdict_from_median(1.1004, mci, band) == rep.MEDIAN_VERDICT  # printed 1.100 meets it
    assert rep.verdict_from_median(float("nan"), mci, band) == "no published value"


def _pareto_errors(trials=101, seed=0):
    """G5-like trials: each trial's eps is the mean of 500 Pareto(alpha = 1) vertex errors; G2 light-tailed."""
    rng = np.random.default_rng(seed)
    rows = []
    for t in range(trials):
        e5 = float((1e-3 / rng.uniform(size=500)).mean())
        e2 = 1e-3 * (1 + 0.01 * rng.standard_normal())
        for sc, e in (("G5", e5), ("G2", e2)):
            rows.append(dict(N=100, trial=t, seed=t, eta=0.4, scheme=sc, mean_abs_error=e, median_abs_error=e,
                             p95_abs_error=e, max_abs_error=e, n_undefined=0))
    return pd.DataFrame(rows)


def _pub(eps2, eps5, eta=0.4):
    pub = pd.DataFrame({"eta": [eta], "eps2": [eps2], "eps5": [eps5]}, index=pd.Index([100], name="N"))
    pub.attrs["columns"] = {"eps2": "G2", "eps5": "G5"}
    pub.attrs["columns_of"] = {"G2": "eps2", "G5": "eps5"}
    pub.attrs["compare"] = dict(pub.attrs["columns_of"])
    return pub


def test_summarize_uses_the_median_trial_for_heavy_tailed_cells_only():
    err = _pareto_errors()
    g5 = np.sort(err[err["scheme"] == "G5"]["mean_abs_error"].to_numpy())
    med = float(np.median(g5))
    s = rep.summarize(err, _pub(1e-3, med), ["G2", "G5"], tail_index={(100, "G5"): 1.0, (100, "G2"): 8.0})
    s = s.set_index("scheme")
    assert bool(s.loc["G5", "heavy_tail"]) and not bool(s.loc["G2", "heavy_tail"])
    assert s.loc["G5", "median_trial"] == pytest.approx(med)
    assert s.loc["G5", "error_center"] == pytest.approx(med)
    assert s.loc["G2", "error_center"] == s.loc["G2", "error_mean"]
    assert s.loc["G5", "ratio"] == pytest.approx(med / float(f"{med:.4g}"), rel=1e-3)  # median trial / printed
    assert s.loc["G5", "ratio_mean"] == pytest.approx(g5.mean() / med, rel=1e-3)
    assert s.loc["G5", "verdict"] == rep.MEDIAN_VERDICT and s.loc["G5", "verdict_basis"].startswith("median")
    assert s.loc["G2", "verdict_basis"] == "mean"
    assert s.loc["G5", "frac_trials_le_paper"] == pytest.approx(np.mean(g5 <= med))
    # Without a measured tail index every cell is judged by its mean, as before.
    plain = rep.summarize(err, _pub(1e-3, med), ["G2", "G5"]).set_index("scheme")
    assert not plain["heavy_tail"].any() and (plain["verdict_basis"] == "mean").all()
    assert plain.loc["G5", "ratio"] == pytest.approx(plain.loc["G5", "ratio_mean"])


def test_ranking_and_orders_use_the_median_of_heavy_tailed_schemes():
    err = _pareto_errors()
    s = rep.summarize(err, None, ["G2", "G5"], tail_index={(100, "G5"): 1.0})
    rk = rep.ranking_at_largest_n(s).set_index("scheme")
    assert rk.loc["G5", "statistic"] == "median trial" and rk.loc["G2", "statistic"] == "mean"
    assert rk.loc["G5", "error"] == pytest.approx(s.set_index("scheme").loc["G5", "median_trial"])


def test_eta_normalised_takes_out_the_mesh_size():
    # eps = 0.3 eta^2 exactly, the paper's mesh 3 % finer with the same constant: eps / eta^2 agrees, eps does not.
    rows = []
    rng = np.random.default_rng(2)
    for n in (100, 400, 1300):
        for t in range(30):
            eta = 4.0 / math.sqrt(n) * (1 + 0.002 * rng.standard_normal())
            rows.append(dict(N=n, trial=t, seed=t, eta=eta, scheme="G2", mean_abs_error=0.3 * eta**2,
                             median_abs_error=0.0, p95_abs_error=0.0, max_abs_error=0.0, n_undefined=0))
    err = pd.DataFrame(rows)
    peta = {n: round(0.97 * 4.0 / math.sqrt(n), 3) for n in (100, 400, 1300)}
    pub = pd.DataFrame({"eta": list(peta.values()), "eps2": [float(f"{0.3 * e**2:.4g}") for e in peta.values()]},
                       index=pd.Index(list(peta), name="N"))
    pub.attrs["columns"] = {"eps2": "G2"}
    pub.attrs["columns_of"] = {"G2": "eps2"}
    pub.attrs["compare"] = {"G2": "eps2"}
    s = rep.summarize(err, pub, ["G2"])
    fits = rep.fit_orders(s, 3)
    nz = rep.eta_normalised(err, pub, s, fits)
    assert list(nz["p"]) == [2, 2, 2]
    assert nz["ours_mean"].to_numpy() == pytest.approx(0.3, rel=1e-12)
    assert (nz["paper_low"] <= nz["paper"]).all() and (nz["paper"] <= nz["paper_high"]).all()
    assert nz["ratio"].to_numpy() == pytest.approx(1.0, abs=2e-3)
    assert (nz["verdict"] == "consistent with our mean").all()
    assert (nz["verdict_raw"] == "paper lower").all()  # raw eps: the paper's finer mesh looks better


def test_eta_normalised_skips_heavy_tailed_and_non_converging_schemes():
    err = _pareto_errors()
    s = rep.summarize(err, _pub(1e-3, 1e-2), ["G2", "G5"], tail_index={(100, "G5"): 1.0})
    fits = pd.DataFrame({"scheme": ["G2", "G5"], "order_finest": [0.1, 2.0]})
    assert rep.eta_normalised(err, _pub(1e-3, 1e-2), s, fits).empty


def test_seed_stability_table():
    a, b = _pareto_errors(seed=0), _pareto_errors(seed=1)
    runs = {}
    for seed, e in ((1, a), (2, b)):
        s = rep.summarize(e, _pub(1e-3, 5e-3), ["G2", "G5"], tail_index={(100, "G5"): 1.0})
        tails = pd.DataFrame({"N": [100, 100], "scheme": ["G2", "G5"], "tail_index": [8.0, 1.0],
                              "eps_trimmed": [1e-3, 2e-3], "worst_share": [0.01, 0.5]})
        runs[seed] = (s, tails, e)
    t = table2_tails.seed_stability(runs)
    assert len(t) == 4 and set(t["seed"]) == {1, 2}
    r = t[(t["seed"] == 2) & (t["scheme"] == "G5")].iloc[0]
    assert r["median_trial"] == pytest.approx(np.median(b[b["scheme"] == "G5"]["mean_abs_error"]))
    assert r["max_trial"] == pytest.approx(b[b["scheme"] == "G5"]["mean_abs_error"].max())


@pytest.mark.parametrize("n", [30, 400, 5000])
def test_voronoi_identity_on_random_spheres(n):
    v, f = random_sphere(n, seed=n)
    d = t2.voronoi_identity(v, f)
    assert d["max_abs_diff"] < 1e-13 and d["max_rel_diff"] < 1e-10
    assert abs(d["area_sum_minus_4pi"]) < 1e-11
    assert d["eps2_voronoi"] == pytest.approx(d["eps2"], rel=1e-10)
