"""Table 2's statistics: summary over trials, intervals, verdicts against the published table, heavy tails, orders
(the rendering: :mod:`.table2_report`).

The paper prints one number per ``N`` and scheme, from one random triangulation
(its Fig. 3 shows one mesh per ``N``); we run many trials.  Two intervals per
``N`` and scheme, at coverage ``level`` (default 95 %):

* ``[ci_low, ci_high]``: seeded percentile bootstrap of the *mean* over trials
  (:func:`experiments.core.fitting.bootstrap_mean_ci`, trials resampled jointly for
  every scheme);
* ``[trial_low, trial_high]``: the central ``level`` of *single* trials (what one
  mesh, like the paper's, can give).

Verdict (published value ``p`` printed with 4 significant digits stands for
``[p - h, p + h]``, ``h`` half a unit of its last digit;
:func:`verdict_from_intervals`):

* ``consistent with our mean``: that interval meets ``[ci_low, ci_high]``;
* ``within single-trial scatter``: outside the interval of the mean, inside the
  central ``level`` of single trials (the paper's one mesh may simply have been
  a lucky or unlucky draw);
* ``paper lower`` / ``paper higher``: below / above the central ``level`` of our
  single trials;
* ``no published value``: the paper has no such number.

``frac_trials_le_paper`` is the share of our trials whose error is at most the
paper's number (the percentile of the printed value among our trials).

**Heavy tails.**  Where the per-vertex errors of a cell have a measured tail index
below 2 (:func:`is_heavy_tailed`, from :func:`.table2_tails.tail_table`; G5: about 1), their variance
is infinite and the mean over trials does not settle (a second master seed moves it by
half, :func:`.table2_tails.seed_stability`).  Such a cell is judged by its median trial instead
(:func:`verdict_from_median`: the distribution-free interval of the median,
:func:`median_interval`, then the single-trial band) and by that percentile; its
``ratio``, its rank and its order fit use the median trial.  A z-score is not
reported: trial means are skewed and a standard deviation from a few trials misleads.

**eta.**  :func:`eta_normalised` divides each trial's ``eps`` by its ``eta^p`` and the
paper's by its printed ``eta^p`` (``p`` the fitted order), so that the paper's slightly
finer meshes are not mistaken for a smaller error.

Which published number a scheme is compared with comes from the published YAML
(``columns:`` paper column -> scheme, ``also_compare:`` scheme -> paper column),
never from code; any other scheme (a plug-in, say) gets the published numbers of
its row and its ratio to the best published scheme estimating the same quantity.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.fitting import at_rounding, bootstrap_mean_ci, fit_power_law
from ..core.verdict import Measure, compare, half_unit, rank_within
from . import published as published_tables

__all__ = [
    "load_published",
    "paper_columns",
    "published_of",
    "half_unit",
    "verdict",
    "verdict_from_intervals",
    "summarize",
    "ranking_at_largest_n",
    "fit_orders",
    "published_orders",
    "g4_g2_gap_per_size",
]


def _scheme(name):
    import curvature

    return curvature.get_scheme(name)


#: Mean edge length of the planar Poisson-Delaunay triangulation of intensity
#: lambda is 32 / (9 pi sqrt(lambda)); with lambda = N / (4 pi) on the unit
#: sphere, eta ~ C / sqrt(N) with C = 32 sqrt(4 pi) / (9 pi).
POISSON_DELAUNAY_C = 32.0 * math.sqrt(4.0 * math.pi) / (9.0 * math.pi)


def load_published(path: str | Path) -> pd.DataFrame:
    """The transcribed Table 2 (``configs/published/table2.yaml``, :mod:`.published`) as a DataFrame indexed by N.

    Columns ``eta`` and the paper's columns (``eps1, eps2, eps4, eps5, epsH``;
    floats, as printed).  ``attrs["columns"]``: paper column -> scheme;
    ``attrs["compare"]``: scheme -> paper column (``columns`` inverted, plus
    ``also_compare``); ``attrs["columns_of"]``: scheme -> its own column only;
    ``attrs["halfwidths"]``: ``(N, column)`` -> half a unit of the last printed digit.

    Raises
    ------
    ConfigError
        Missing file, unknown/missing key, a scheme name that is not registered,
        or a non-numeric entry (naming the row).
    """
    return published_tables.as_frame(published_tables.load(path))


def paper_columns(published: pd.DataFrame | None) -> list[tuple[str, str]]:
    """``(paper column, scheme)`` pairs of the published table, in its order (empty without one)."""
    return [] if published is None else list(published.attrs.get("columns", {}).items())


def published_of(published: pd.DataFrame | None, scheme: str) -> str | None:
    """The paper column `scheme` is compared with (published YAML), or None."""
    return None if published is None else published.attrs.get("compare", {}).get(scheme)


def verdict(published: float, lo: float, hi: float, digits: int = 4, halfwidth: float | None = None) -> str:
    """Whether the printed `published` value is inside our trials' range ``[lo, hi]`` (module docstring).

    `halfwidth` overrides the rounding half-width ``half_unit(published, digits)``
    (e.g. 0.0005 for a number printed with 3 decimals).
    """
    if published is None or not np.isfinite(published):
        return "no published value"
    h = half_unit(published, digits) if halfwidth is None else halfwidth
    if published + h < lo:
        return "paper lower"
    if published - h > hi:
        return "paper higher"
    return "inside"


def verdict_from_intervals(published: float, ci: tuple[float, float], trials: tuple[float, float],
                           digits: int = 4, halfwidth: float | None = None) -> str:
    """The verdict of the module docstring from the interval of the mean `ci` and the single-trial band `trials`.

    `halfwidth` overrides the rounding half-width ``half_unit(published, digits)`` (e.g. the
    uncertainty of ``eps / eta^p`` that the 3 printed decimals of the paper's ``eta`` leave).
    """
    if published is None or not np.isfinite(published):
        return "no published value"
    h = half_unit(published, digits) if halfwidth is None else halfwidth
    lo, hi = ci
    if published + h >= lo and published - h <= hi:
        return "consistent with our mean"
    if published + h < trials[0]:
        return "paper lower"
    if published - h > trials[1]:
        return "paper higher"
    return "within single-trial scatter"


# --- the heavy-tail rule ---------------------------------------------------------------

#: A cell whose per-vertex errors have a measured tail index below this (:func:`.table2_tails.tail_table`, Hill) has
#: infinite variance: the mean over trials does not settle, and its verdict uses the median trial instead.
HEAVY_TAIL_INDEX = 2.0

#: Verdict of a heavy-tailed cell whose printed value meets the interval of our median trial.
MEDIAN_VERDICT = "consistent with our median trial"


def is_heavy_tailed(tail_index: float) -> bool:
    """Whether a measured tail index (``P(error > x) ~ x^-alpha``) means infinite variance (``alpha < 2``).

    Decided from the data of the cell (``tails.csv``), never from the scheme's name; an
    unmeasured index (NaN) is not heavy.
    """
    return bool(np.isfinite(tail_index) and tail_index < HEAVY_TAIL_INDEX)


def median_interval(x, level: float = 0.95) -> tuple[float, float]:
    """Distribution-free ``level`` confidence interval of the median of `x` ((T,) float array_like).

    From the order statistics of the sample (:func:`scipy.stats.quantile_test`, binomial):
    valid whatever the tail, unlike a bootstrap of the mean.  ``(nan, nan)`` without
    finite entries; the single value when there is one; the interval may be
    unbounded (``-inf``/``inf``) for very few trials.
    """
    from scipy.stats import quantile_test

    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return float("nan"), float("nan")
    if x.size == 1 or np.all(x == x[0]):
        return float(x[0]), float(x[0])
    ci = quantile_test(x, q=float(np.median(x)), p=0.5).confidence_interval(level)
    return float(ci.low), float(ci.high)


def verdict_from_median(published: float, median_ci: tuple[float, float], trials: tuple[float, float],
                        digits: int = 4) -> str:
    """The verdict of a heavy-tailed cell: the median trial and the single-trial band.

    ``consistent with our median trial`` if the printed value (± half a unit of its last
    digit) meets `median_ci`; ``paper lower`` / ``paper higher`` if it lies below / above the
    central band of single trials `trials`; ``within single-trial scatter`` otherwise.  The
    percentile of the printed value among the trials (``frac_trials_le_paper``) goes with it.
    """
    if published is None or not np.isfinite(published):
        return "no published value"
    h = half_unit(published, digits)
    if published + h >= median_ci[0] and published - h <= median_ci[1]:
        return MEDIAN_VERDICT
    if published + h < trials[0]:
        return "paper lower"
    if published - h > trials[1]:
        return "paper higher"
    return "within single-trial scatter"


def _estimates(name: str):
    try:
        return _scheme(name).estimates
    except ValueError:
        return None


def summarize(errors: pd.DataFrame, published: pd.DataFrame | None, schemes, *, bootstrap_seeds=None,
              resamples: int = 2000, level: float = 0.95, tail_index=None) -> pd.DataFrame:
    """Per N and scheme: trial statistics of the mean error and the comparison with the paper.

    Parameters
    ----------
    errors : DataFrame
        ``errors.csv`` rows (``N, trial, eta, scheme, mean_abs_error, ...``).
    published : DataFrame or None
        :func:`load_published`.
    schemes : sequence of str
        Order of the output rows within each N (registered names).
    bootstrap_seeds : mapping N -> int, optional
        Seed of the bootstrap of size N (default: N itself).
    resamples, level : int, float
        Bootstrap resamples; coverage of both intervals.
    tail_index : mapping (N, scheme) -> float, optional
        Measured tail index of each cell (:func:`.table2_tails.tail_table`).  A heavy-tailed cell
        (:func:`is_heavy_tailed`) gets the median-trial verdict (:func:`verdict_from_median`)
        and ``error_center`` = its median trial; every other cell the verdict of the mean
        (:func:`verdict_from_intervals`) and ``error_center`` = the mean.

    Returns
    -------
    DataFrame
        ``N, scheme, eta_mean, error_mean, ci_low, ci_high, local_order, trials,
        published, ratio, verdict`` (``ratio`` = ``error_center`` / published: the median trial's for a
        heavy-tailed cell; ``local_order``: slope of log ``error_center`` against log
        eta from the next coarser N; NaN at the coarsest) then ``heavy_tail, verdict_basis, error_center,
        median_trial, median_ci_low, median_ci_high, ratio_mean, error_std, trial_low, trial_high, frac_trials_le_paper,
        best_published_scheme, best_published, ratio_to_best_published,
        ratio_to_best_ours, eta_std, error_min, error_max, median_mean, p95_mean,
        max_mean, published_eta``.  ``best_published_scheme``: of the paper's
        schemes estimating the same quantity, the one with the smallest printed
        error at that N; ``ratio_to_best_published`` = our ``error_center`` / its printed value,
        ``ratio_to_best_ours`` = our ``error_center`` / ours of that scheme (NaN if not run).
    """
    g = errors.groupby(["N", "scheme"], sort=False)
    s = g.agg(
        eta_mean=("eta", "mean"), eta_std=("eta", "std"),
        error_mean=("mean_abs_error", "mean"), error_std=("mean_abs_error", "std"),
        error_min=("mean_abs_error", "min"), error_max=("mean_abs_error", "max"),
        trials=("mean_abs_error", "size"),
        median_mean=("median_abs_error", "mean"), p95_mean=("p95_abs_error", "mean"),
        max_mean=("max_abs_error", "mean"),
    ).reset_index()
    order = {name: i for i, name in enumerate(schemes)}
    s = s.assign(_o=s["scheme"].map(order)).sort_values(["N", "_o"]).drop(columns="_o").reset_index(drop=True)

    def pub(n, scheme):
        col = published_of(published, scheme)
        if col is None or n not in published.index:
            return np.nan
        return float(published.loc[n, col])

    s["published"] = [pub(n, sc) for n, sc in zip(s["N"], s["scheme"])]
    s["published_eta"] = [
        float(published.loc[n, "eta"]) if published is not None and n in published.index else np.nan for n in s["N"]
    ]
    # Intervals: bootstrap of the mean (trials resampled jointly for every scheme) and single-trial quantiles.
    q = (50.0 * (1.0 - level), 50.0 * (1.0 + level))
    ci, band = {}, {}
    for n, d in errors.groupby("N", sort=False):
        w = d.pivot_table(index="trial", columns="scheme", values="mean_abs_error", dropna=False).sort_index()
        seed = int(n) if bootstrap_seeds is None else int(bootstrap_seeds[n])
        lo, hi = bootstrap_mean_ci(w.to_numpy(), seed, resamples=resamples, level=level)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN scheme
            tl, th = np.nanpercentile(w.to_numpy(), q, axis=0)
        for k, sc in enumerate(w.columns):
            ci[(n, sc)], band[(n, sc)] = (float(lo[k]), float(hi[k])), (float(tl[k]), float(th[k]))
    keys = list(zip(s["N"], s["scheme"]))
    s["ci_low"] = [ci[k][0] for k in keys]
    s["ci_high"] = [ci[k][1] for k in keys]
    s["trial_low"] = [band[k][0] for k in keys]
    s["trial_high"] = [band[k][1] for k in keys]
    s["frac_trials_le_paper"] = [
        float((errors[(errors["N"] == n) & (errors["scheme"] == sc)]["mean_abs_error"] <= p).mean())
        if np.isfinite(p) else np.nan for (n, sc), p in zip(keys, s["published"])
    ]
    # The best published scheme estimating the same quantity, per N.
    best_name, best_val = [], []
    for n, sc in keys:
        best = None
        if published is not None and n in published.index:
            row = [(name, float(published.loc[n, c]), False) for c, name in paper_columns(published)]
            best = published_tables.best_published(row, _estimates, _estimates(sc))
        name, v = (best[0], best[1]) if best else ("", np.nan)
        best_name.append(name)
        best_val.append(v)
    s["best_published_scheme"] = best_name
    s["best_published"] = best_val
    # The heavy-tail rule: the median trial (distribution-free interval) where the tail index is below 2.
    med, med_ci = {}, {}
    for (n, sc), d in errors.groupby(["N", "scheme"], sort=False):
        x = d["mean_abs_error"].to_numpy(dtype=float)
        med[(n, sc)] = float(np.nanmedian(x)) if np.isfinite(x).any() else np.nan
        med_ci[(n, sc)] = median_interval(x, level)
    alpha = {} if tail_index is None else dict(tail_index)
    heavy = [is_heavy_tailed(alpha.get(k, np.nan)) for k in keys]
    s["heavy_tail"] = heavy
    s["verdict_basis"] = ["median trial (heavy tail)" if h else "mean" for h in heavy]
    s["median_trial"] = [med[k] for k in keys]
    s["median_ci_low"] = [med_ci[k][0] for k in keys]
    s["median_ci_high"] = [med_ci[k][1] for k in keys]
    s["error_center"] = np.where(heavy, s["median_trial"], s["error_mean"])
    with np.errstate(divide="ignore", invalid="ignore"):
        s["ratio_mean"] = s["error_mean"] / s["published"]
        s["ratio"] = s["error_center"] / s["published"]
        s["ratio_to_best_published"] = s["error_center"] / s["best_published"]
        ours = dict(zip(keys, s["error_center"]))
        s["ratio_to_best_ours"] = [e / ours.get((n, b), np.nan) if b else np.nan
                                   for e, n, b in zip(s["error_center"], s["N"], s["best_published_scheme"])]
    s["verdict"] = [verdict_from_median(p, med_ci[k], band[k]) if h else verdict_from_intervals(p, ci[k], band[k])
                    for p, k, h in zip(s["published"], keys, heavy)]
    # Exact to rounding: every trial's mean error at the floor (truth 1 on the unit sphere; fitting.rounding_floor).
    s["exact"] = at_rounding(s["error_max"].to_numpy(), 1.0)
    # Local order of each cell: slope of log(error) against log(eta) from the next coarser N (none at rounding level).
    s["local_order"] = np.nan
    for _, d in s.groupby("scheme", sort=False):
        d = d.sort_values("N")
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.diff(np.log(d["error_center"].to_numpy())) / np.diff(np.log(d["eta_mean"].to_numpy()))
        ex = d["exact"].to_numpy()
        s.loc[d.index[1:], "local_order"] = np.where(ex[1:] | ex[:-1], np.nan, slope)
    s = add_published_verdicts(s, published)
    first = ["N", "scheme", "eta_mean", "error_mean", "ci_low", "ci_high", "local_order", "trials", "published",
             "ratio", "verdict", "heavy_tail", "verdict_basis", "error_center", "median_trial", "median_ci_low",
             "median_ci_high", "ratio_mean",
             "error_std", "trial_low", "trial_high", "frac_trials_le_paper", "best_published_scheme",
             "best_published", "ratio_to_best_published", "ratio_to_best_ours", "exact", "published_verdict"]
    return s[first + [c for c in s.columns if c not in first]]


def published_measures(published: pd.DataFrame | None, n: int, estimates) -> list:
    """The paper's numbers at size `n` of the schemes estimating `estimates`, as :class:`Measure` s (4 significant
    digits: ``[p - h, p + h]``; no convergence: one size)."""
    if published is None or n not in published.index:
        return []
    return [Measure(name, float(published.loc[n, c]), halfwidth=published_tables.frame_halfwidth(published, n, c))
            for c, name in paper_columns(published)
            if _estimates(name) == estimates and np.isfinite(published.loc[n, c])]


def add_published_verdicts(s: pd.DataFrame, published: pd.DataFrame | None) -> pd.DataFrame:
    """``published_verdict`` of every cell of a scheme without a published column of its own: our interval of the
    mean (``ci_low``, ``ci_high``; for a heavy-tailed cell the median trial and its interval) against the paper's
    schemes estimating the same quantity at that N
    (:func:`experiments.core.verdict.compare`); empty for the paper's own columns."""
    out = []
    for r in s.itertuples():
        if np.isfinite(r.published):
            out.append("")
            continue
        heavy = bool(getattr(r, "heavy_tail", False))  # heavy tail: the median trial and its interval
        ours = Measure(r.scheme, r.error_center, r.median_ci_low if heavy else r.ci_low,
                       r.median_ci_high if heavy else r.ci_high, exact=bool(r.exact))
        out.append(compare(ours, published_measures(published, r.N, _estimates(r.scheme))).verdict)
    return s.assign(published_verdict=out)


def over_n_verdicts(summary: pd.DataFrame, fits: pd.DataFrame, published: pd.DataFrame | None,
                    min_order: float) -> pd.DataFrame:
    """Per scheme without a published column: convergence over N against the paper's schemes (the ``finest`` order
    fits, ours and :func:`published_orders`; converges = order >= `min_order`, or exact), and the error at the largest
    N against the paper's there, through :func:`experiments.core.verdict.compare`.

    Returns one row per such scheme: ``scheme, order, exact, N, error_mean, best, best_published, ratio, verdict``.
    """
    cols = ["scheme", "order", "exact", "N", "error_mean", "best", "best_published", "ratio", "verdict"]
    if published is None or summary.empty:
        return pd.DataFrame(columns=cols)
    po = published_orders(published, fits.attrs.get("n_finest", 3) if hasattr(fits, "attrs") else 3)
    paper_conv = {r.scheme: bool(np.isfinite(r.order_finest) and r.order_finest >= min_order) for r in po.itertuples()}
    fo = fits.set_index("scheme")
    rows = []
    for scheme, d in summary.groupby("scheme", sort=False):
        if np.isfinite(d["published"]).any():
            continue
        common = [n for n in d["N"] if n in published.index]
        if not common:
            continue
        n = max(common)
        r = d[d["N"] == n].iloc[0]
        exact = bool(d["exact"].all())
        order = float(fo.loc[scheme, "order_finest"]) if scheme in fo.index else np.nan
        ours = Measure(scheme, r["error_mean"], r["ci_low"], r["ci_high"], exact=exact,
                       converges=exact or bool(np.isfinite(order) and order >= min_order))
        est = _estimates(scheme)
        refs = [Measure(m.name, m.value, halfwidth=m.halfwidth, converges=paper_conv.get(m.name, False))
                for m in published_measures(published, n, est)]
        v = compare(ours, refs)
        rows.append(dict(scheme=scheme, order=np.nan if exact else order, exact=exact, N=int(n),
                         error_mean=r["error_mean"], best=v.best or "", best_published=v.best_value,
                         ratio=v.ratio, verdict=v.verdict))
    return pd.DataFrame(rows, columns=cols)


# --- the heavy tail of the per-vertex errors ---------------------------------------


def ranking_at_largest_n(summary: pd.DataFrame) -> pd.DataFrame:
    """Every scheme run at the largest N, ranked by error among the schemes estimating the same quantity.

    Table 2's ranking (random spheres, with the intervals); Table 1's, per valence, is
    :func:`experiments.paper.table1_analysis.ranking_per_valence`; both rank by
    :func:`experiments.core.verdict.rank_within`.

    Columns ``rank, scheme, estimates, statistic, error, low, high, vs_best``: ``error`` is the
    cell's ``error_center`` (the mean, or the median trial of a heavy-tailed cell: ``statistic``),
    ``[low, high]`` its interval, ``vs_best``: ours / the best of the same kind in this run.
    """
    cols = ["rank", "scheme", "estimates", "statistic", "error", "low", "high", "vs_best"]
    if summary.empty:
        return pd.DataFrame(columns=cols)
    n = summary["N"].max()
    d = summary[summary["N"] == n].copy()
    heavy = d["heavy_tail"].astype(bool) if "heavy_tail" in d else pd.Series(False, index=d.index)
    center = d["error_center"] if "error_center" in d else d["error_mean"]
    d = pd.DataFrame({
        "scheme": d["scheme"], "estimates": [str(_estimates(s)) for s in d["scheme"]],
        "statistic": np.where(heavy, "median trial", "mean"), "error": center,
        "low": np.where(heavy, d.get("median_ci_low", np.nan), d["ci_low"]),
        "high": np.where(heavy, d.get("median_ci_high", np.nan), d["ci_high"]),
    })
    d = d.sort_values(["estimates", "error"], na_position="last", kind="stable")
    # Equal to 1e-9 (G2, G3, G4 are one number by three formulas): one rank.
    d.insert(0, "rank", rank_within(d["error"], d["estimates"]).astype("Int64"))
    d["vs_best"] = d["error"] / d.groupby("estimates")["error"].transform("min")
    d = d.reset_index(drop=True)[cols]
    d.attrs["N"] = int(n)
    return d


def fit_orders(summary: pd.DataFrame, n_finest: int) -> pd.DataFrame:
    """Observed order of every scheme: log-log fit of the mean error (the median trial, at every N, for a scheme
    with a heavy-tailed cell: :func:`is_heavy_tailed`) against mean eta.

    Returns
    -------
    DataFrame
        One row per scheme: ``order_all, constant_all, residual_all, levels_all``
        (every N) and ``order_finest, ..., levels_finest`` (the `n_finest`
        smallest eta).
    """
    rows = []
    for scheme, d in summary.groupby("scheme", sort=False):
        # sizes at rounding level are not fitted; a scheme exact at every N has no order (experiments.core.fitting)
        exact_n = d["exact"].to_numpy() if "exact" in d else np.zeros(len(d), dtype=bool)
        e = d[~exact_n]
        # The median trial at every N if any cell of the scheme is heavy-tailed (one statistic per fit).
        y = e["median_trial"] if "heavy_tail" in e and e["heavy_tail"].astype(bool).any() else e["error_mean"]
        a = fit_power_law(e["eta_mean"], y)
        f = fit_power_law(e["eta_mean"], y, n_finest=n_finest)
        rows.append(dict(scheme=scheme, order_all=a.order, constant_all=a.constant, residual_all=a.residual,
                         levels_all=a.n_points, order_finest=f.order, constant_finest=f.constant,
                         residual_finest=f.residual, levels_finest=f.n_points, exact=bool(exact_n.all())))
    out = pd.DataFrame(rows)
    out.attrs["n_finest"] = n_finest
    return out


def published_orders(published: pd.DataFrame, n_finest: int) -> pd.DataFrame:
    """The same fits on the paper's own numbers (its eta and eps columns)."""
    rows = []
    for col, scheme in paper_columns(published):
        a = fit_power_law(published["eta"], published[col])
        f = fit_power_law(published["eta"], published[col], n_finest=n_finest)
        rows.append(dict(column=col, scheme=scheme, order_all=a.order, order_finest=f.order,
                         levels_all=a.n_points, levels_finest=f.n_points))
    return pd.DataFrame(rows)


#: Columns of ``eta_normalised.csv``.
NORMALISED_COLUMNS = ["scheme", "N", "p", "eta_ratio", "ours_mean", "ci_low", "ci_high", "trial_low", "trial_high",
                      "paper", "paper_low", "paper_high", "ratio", "frac_trials_le_paper", "verdict_raw", "verdict"]


def eta_normalised(errors: pd.DataFrame, published: pd.DataFrame | None, summary: pd.DataFrame,
                   fits: pd.DataFrame, bootstrap_seeds=None, *, resamples: int = 2000,
                   level: float = 0.95) -> pd.DataFrame:
    """``eps / eta^p`` per trial against the paper's ``eps / eta^p`` with its printed ``eta`` (``eta_normalised.csv``).

    A scheme that converges like ``eta^p`` makes ``eps`` depend on the mesh size, and our
    meshes are 1-3 % coarser than the paper's printed ``eta``; dividing by ``eta^p`` (each
    trial by its own ``eta``, the paper's value by its printed one) takes that out.  Rows:
    every scheme with a published column, no heavy-tailed cell (:func:`is_heavy_tailed`) and
    a fitted order over the finest sizes (``fits.order_finest``) that rounds to ``p >= 1``.

    Columns: ``eta_ratio`` (our mean eta / the printed one), ``ours_mean`` (mean over trials of
    ``eps_t / eta_t^p``) with its seeded bootstrap
    interval ``[ci_low, ci_high]`` and the central band of single trials ``[trial_low,
    trial_high]``; ``paper`` = printed ``eps / eta^p`` and ``[paper_low, paper_high]`` from the
    3 printed decimals of ``eta`` (``eta ± 0.0005``); ``ratio`` = ours / paper;
    ``frac_trials_le_paper``; ``verdict_raw`` (the un-normalised verdict of ``summary``) and
    ``verdict`` (:func:`verdict_from_intervals` on the normalised values, with the half-width
    of the paper's interval).
    """
    if published is None or not len(fits):
        return pd.DataFrame(columns=NORMALISED_COLUMNS)
    q = (50.0 * (1.0 - level), 50.0 * (1.0 + level))
    order = dict(zip(fits["scheme"], fits["order_finest"]))
    rows = []
    for sc, d in summary.groupby("scheme", sort=False):
        col = published_of(published, sc)
        if col is None or published.attrs.get("columns", {}).get(col) != sc:  # its own column only
            continue
        if "heavy_tail" in d and d["heavy_tail"].astype(bool).any():
            continue
        o = order.get(sc, np.nan)
        if not np.isfinite(o) or round(o) < 1:
            continue
        p = int(round(o))
        for r in d.itertuples():
            if r.N not in published.index:
                continue
            e = errors[(errors["N"] == r.N) & (errors["scheme"] == sc)]
            x = (e["mean_abs_error"] / e["eta"] ** p).to_numpy(dtype=float)
            seed = int(r.N) if bootstrap_seeds is None else int(bootstrap_seeds[r.N])
            lo, hi = bootstrap_mean_ci(x, seed, resamples=resamples, level=level)
            tl, th = np.nanpercentile(x, q)
            pe, pv = float(published.loc[r.N, "eta"]), float(published.loc[r.N, col])
            c, c_lo, c_hi = pv / pe**p, pv / (pe + 0.0005) ** p, pv / (pe - 0.0005) ** p
            rows.append(dict(scheme=sc, N=int(r.N), p=p, eta_ratio=float(e["eta"].mean()) / pe,
                             ours_mean=float(np.nanmean(x)), ci_low=float(lo[0]),
                             ci_high=float(hi[0]), trial_low=float(tl), trial_high=float(th), paper=c,
                             paper_low=c_lo, paper_high=c_hi, ratio=float(np.nanmean(x)) / c,
                             frac_trials_le_paper=float(np.mean(x <= c)), verdict_raw=r.verdict,
                             verdict=verdict_from_intervals(c, (float(lo[0]), float(hi[0])), (float(tl), float(th)),
                                                            halfwidth=max(c_hi - c, c - c_lo))))
    return pd.DataFrame(rows, columns=NORMALISED_COLUMNS)


def g4_g2_gap_per_size(errors: pd.DataFrame, published: pd.DataFrame | None) -> pd.DataFrame | None:
    """Per N: how far the mixed-area G4 is from G2 on the same meshes, against the paper's eps4 == eps2.

    Random spheres (Table 2), absolute, over the trials of each N, with agreement to 4 printed digits; the
    regular-vertex counterpart, per level, is :func:`experiments.paper.table1_analysis.g4_g2_gap_per_level`.

    Returns
    -------
    DataFrame or None
        Per N: ``rel_diff_G4_G2_max`` (circumcentric G4 vs G2, max over
        trials), ``rel_diff_mixed_G2_min/mean`` (mixed-area G4 vs G2),
        ``same_4_digits_mixed`` (trials whose mixed and G2 means agree to 4
        significant digits), ``paper_same_4_digits`` (published eps4 == eps2)
        and ``paper_rel_diff``.  None if G2 or G4_mixed was not run.
    """
    have = set(errors["scheme"])
    if not {"G2", "G4_mixed"} <= have:
        return None
    w = errors.pivot_table(index=["N", "trial"], columns="scheme", values="mean_abs_error")
    rel_mixed = (w["G4_mixed"] - w["G2"]).abs() / w["G2"]
    same = np.array(
        [published_tables.printed(a) == published_tables.printed(b) for a, b in zip(w["G4_mixed"], w["G2"])]
    )
    d = pd.DataFrame({"rel_mixed": rel_mixed, "same": same})
    if "G4" in have:
        d["rel_g4"] = (w["G4"] - w["G2"]).abs() / w["G2"]
    rows = []
    for n, x in d.groupby(level="N"):
        r = dict(N=n, trials=len(x), rel_diff_mixed_G2_min=x["rel_mixed"].min(),
                 rel_diff_mixed_G2_mean=x["rel_mixed"].mean(), same_4_digits_mixed=int(x["same"].sum()))
        if "rel_g4" in x:
            r["rel_diff_G4_G2_max"] = x["rel_g4"].max()
        c2, c4 = published_of(published, "G2"), published_of(published, "G4")
        if published is not None and n in published.index and c2 and c4:
            p2, p4 = published.loc[n, c2], published.loc[n, c4]
            r["paper_same_4_digits"] = bool(published_tables.printed(p2) == published_tables.printed(p4))
            r["paper_rel_diff"] = abs(p4 - p2) / p2
        rows.append(r)
    return pd.DataFrame(rows)


