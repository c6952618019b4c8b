"""Table 2's heavy tails: the per-vertex errors pooled over the trials of one N, their Hill tail index and trimmed
mean (``tails.csv``), and which figures of a cell are stable across two master seeds (``seeds.csv``).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd


def pool_vertex_errors(results) -> dict:
    """Per-vertex errors of every trial pooled per N.

    Parameters
    ----------
    results : list of dict
        :func:`experiments.paper.table2.run_trial` outputs.

    Returns
    -------
    dict
        ``N -> {"errors": {scheme: (T*N,) float32}, "g5_denominator": (T*N,) float64 or None}``,
        trials concatenated in trial order (NaN kept).
    """
    by_n: dict = {}
    for r in sorted(results, key=lambda r: (r["mesh"]["N"], r["mesh"]["trial"])):
        d = by_n.setdefault(r["mesh"]["N"], {"errors": {}, "g5_denominator": []})
        for name, e in r["vertex_errors"].items():
            d["errors"].setdefault(name, []).append(np.asarray(e, dtype=np.float32))  # half the memory at 10^6 N
        if r.get("g5_denominator") is not None:
            d["g5_denominator"].append(np.asarray(r["g5_denominator"], dtype=np.float64))
    out = {}
    for n, d in sorted(by_n.items()):
        out[n] = {"errors": {k: np.concatenate(v) for k, v in d["errors"].items()},
                  "g5_denominator": np.concatenate(d["g5_denominator"]) if d["g5_denominator"] else None}
    return out


def _hill(x: np.ndarray, k: int) -> float:
    """Hill estimate of the tail index alpha (``P(X > x) ~ x^-alpha``) from the `k` largest of `x` > 0."""
    x = np.sort(x[np.isfinite(x) & (x > 0)])
    if x.size <= k or k < 2:
        return float("nan")
    top = x[-k:]
    m = float(np.mean(np.log(top / x[-k - 1])))
    return float(1.0 / m) if m > 0 else float("nan")  # all equal (e.g. an exact scheme's rounding errors): no tail


def tail_table(pooled: dict, fraction: float = 0.001) -> pd.DataFrame:
    """How much of each eps the worst vertices carry, per N and scheme (``tails.csv``).

    Columns: ``N, scheme, vertices`` (pooled over trials, finite ones), ``eps``
    (mean of the pooled errors), ``eps_trimmed`` (the worst `fraction` removed:
    ``removed = ceil(fraction * vertices)`` of them), ``worst_share`` (their share
    of the sum), ``tail_index`` (Hill estimate from the largest 1 %; about 1 when
    ``P(error > x) ~ 1/x``: at ``alpha <= 1`` the expected error is infinite, near 1
    the sample mean settles extremely slowly), and for G5
    ``den_median_all`` / ``den_median_worst`` / ``den_max_worst``: the median over
    all vertices / over the worst ones, and the largest over the worst ones, of
    ``|2A - S_p| / S_p`` (:func:`experiments.paper.table2.g5_denominator_ratio`).
    """
    rows = []
    for n, d in pooled.items():
        for name, e in d["errors"].items():
            ok = np.isfinite(e)
            x = e[ok].astype(np.float64)
            if not x.size:
                continue
            k = int(math.ceil(fraction * x.size))
            order = np.argsort(x, kind="stable")
            worst = order[-k:]
            total = float(x.sum())
            row = dict(N=n, scheme=name, vertices=int(x.size), eps=float(x.mean()),
                       eps_trimmed=float(x[order[:-k]].mean()) if x.size > k else np.nan, removed=k,
                       worst_share=float(x[worst].sum() / total) if total > 0 else np.nan,
                       tail_index=_hill(x, max(2, int(0.01 * x.size))))
            den = d["g5_denominator"]
            if name == "G5" and den is not None:
                dv = den[ok]
                row.update(den_median_all=float(np.nanmedian(dv)), den_median_worst=float(np.nanmedian(dv[worst])),
                           den_max_worst=float(np.nanmax(dv[worst])))
            rows.append(row)
    cols = ["N", "scheme", "vertices", "eps", "eps_trimmed", "removed", "worst_share", "tail_index",
            "den_median_all", "den_median_worst", "den_max_worst"]
    return pd.DataFrame(rows).reindex(columns=cols)


#: Columns of ``seeds.csv``.
SEED_COLUMNS = ["seed", "N", "scheme", "heavy_tail", "tail_index", "error_mean", "median_trial", "published",
                "frac_trials_le_paper", "eps_trimmed", "worst_share", "max_trial", "verdict"]


def seed_stability(runs: dict) -> pd.DataFrame:
    """The figures of every cell under two (or more) master seeds, to tell stable figures from unstable ones.

    Parameters
    ----------
    runs : dict
        master seed -> ``(summary, tails, errors)`` of one full run (:func:`summarize`,
        :func:`tail_table`, ``errors.csv``).

    Returns
    -------
    DataFrame
        ``seeds.csv``: per seed, N and scheme the mean over trials, the median trial, the
        share of trials at or below the published value, the trimmed and pooled tail
        figures (``eps_trimmed``, ``worst_share``, ``tail_index``), the largest trial mean
        and the verdict.
    """
    rows = []
    for seed, (summary, tails, errors) in runs.items():
        t = tails.set_index(["N", "scheme"])
        mx = errors.groupby(["N", "scheme"])["mean_abs_error"].max()
        for r in summary.itertuples():
            k = (r.N, r.scheme)
            rows.append(dict(seed=seed, N=r.N, scheme=r.scheme, heavy_tail=bool(r.heavy_tail),
                             tail_index=float(t.loc[k, "tail_index"]) if k in t.index else np.nan,
                             error_mean=r.error_mean, median_trial=r.median_trial, published=r.published,
                             frac_trials_le_paper=r.frac_trials_le_paper,
                             eps_trimmed=float(t.loc[k, "eps_trimmed"]) if k in t.index else np.nan,
                             worst_share=float(t.loc[k, "worst_share"]) if k in t.index else np.nan,
                             max_trial=float(mx.get(k, np.nan)), verdict=r.verdict))
    return pd.DataFrame(rows, columns=SEED_COLUMNS)


def _spread(values) -> float:
    """``(max - min) / mean`` of positive `values` (the relative spread of one figure across seeds)."""
    v = np.asarray(values, dtype=float)
    return float((v.max() - v.min()) / v.mean()) if v.size and np.all(np.isfinite(v)) and v.mean() > 0 else np.nan
