"""Table 2's comparison document ``comparison.md`` from the statistics of :mod:`.table2_analysis` (the verdicts
and intervals are described there); the printed tables ``table2.md`` and ``table2.tex``: :mod:`.table2_tables`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..core.fitting import exact_text, orientation_signed, sign_hint
from ..core.report import fmt_fixed, md_table_spec
from .table2_analysis import (
    HEAVY_TAIL_INDEX,
    MEDIAN_VERDICT,
    POISSON_DELAUNAY_C,
    g4_g2_gap_per_size,
    over_n_verdicts,
    published_of,
    published_orders,
    ranking_at_largest_n,
    verdict,
)
from .table2_tails import _spread

if TYPE_CHECKING:  # that module imports this one
    from .table2 import RunConfig


def comparison_markdown(cfg: RunConfig, errors, meshes, summary, fits, published, *, timing=None, memory=None,
                        g5_starts=None, tails=None, pooled=None, normalised=None, replicate=None,
                        voronoi=None) -> str:
    """The narrative comparison with the paper; every number is computed from the data passed in."""
    L: list[str] = []
    ns = list(cfg.N)
    L += [
        "# Table 2 (random spheres): comparison with the paper",
        "",
        f"Sizes N = {', '.join(map(str, ns))}; trials per N = {', '.join(map(str, cfg.trials))}; "
        f"master seed {cfg.seed}; schemes {', '.join(cfg.schemes)}.",
        "Per trial: N independent uniform points on the unit sphere, their convex hull (faces outward); "
        "η = mean length of the unique edges; ε = mean over vertices of |G − 1| (|H1 − 1| for H1).",
    ]
    if timing is not None:
        L.append(
            f"Wall time {timing['total_s']:.1f} s before writing the files (trials {timing['trials_s']:.1f} s with "
            f"n_jobs = {cfg.n_jobs}, backend {cfg.backend}; summed over trials: convex hulls "
            f"{timing['hull_time_s_sum']:.1f} s, vertex_curvature {timing['curvature_time_s_sum']:.1f} s; meshes of "
            "the "
            f"triangulation figure {timing['triangulations_figure_s']:.1f} s)."
        )
    if memory is not None:
        L.append(
            f"Peak resident memory (ru_maxrss): main process {memory['self_maxrss_mib']:.0f} MiB, "
            f"largest worker {memory['max_worker_maxrss_mib']:.0f} MiB, terminated children "
            f"{memory['children_maxrss_mib']:.0f} MiB."
        )
    undefined = int(errors["n_undefined"].sum())
    L.append(f"Vertices where a scheme was undefined (NaN, excluded from the means): {undefined}.")
    L.append("")

    # eta
    L += ["## Mesh size η", ""]
    m = meshes.groupby("N").agg(eta_mean=("eta", "mean"), eta_std=("eta", "std"),
                                obtuse=("obtuse_fraction", "mean"), trials=("eta", "size")).reset_index()
    m["eta_sqrtN"] = m["eta_mean"] * np.sqrt(m["N"])
    if published is not None:
        m["paper_eta"] = [published.loc[n, "eta"] if n in published.index else np.nan for n in m["N"]]
        m["ratio"] = m["eta_mean"] / m["paper_eta"]
        m["paper_inside"] = [
            "–" if not np.isfinite(p) else verdict(p, lo, hi, halfwidth=0.0005)
            for p, lo, hi in zip(m["paper_eta"],
                                 meshes.groupby("N")["eta"].min().reindex(m["N"]).to_numpy(),
                                 meshes.groupby("N")["eta"].max().reindex(m["N"]).to_numpy())
        ]
    L += md_table_spec(m, {"eta_mean": ".4f", "eta_std": ".4f", "obtuse": ".3f", "eta_sqrtN": ".3f",
                       "paper_eta": ".3f", "ratio": ".3f"})
    L += ["",
          f"`eta_sqrtN` = η·√N; the planar Poisson–Delaunay limit is 32·√(4π)/(9π) = {POISSON_DELAUNAY_C:.3f}. "
          "`obtuse` = fraction of triangles with an obtuse angle (where mixed and circumcentric Voronoi areas "
          "differ). For η the verdict uses the 3 printed decimals (±0.0005) against our [min, max] over trials.",
          ""]
    if published is not None:
        common = [n for n in m["N"] if n in published.index]
        if common:
            c = published.loc[common, "eta"].to_numpy() * np.sqrt(common)
            L += [f"The paper's η·√N: {', '.join(f'{x:.3f}' for x in c)} (N = {', '.join(map(str, common))}).", ""]

    # per scheme comparison
    level = cfg.bootstrap.level
    L += ["## ε per scheme against the paper", "",
          f"The paper's numbers come from one triangulation per N; ours from {', '.join(map(str, cfg.trials))} "
          f"trials. `ci` = {level:.0%} percentile-bootstrap interval of our mean "
          f"({cfg.bootstrap.resamples} resamples of the trials, seeded); `trials` = the "
          "central "
          f"{level:.0%} of single trials. Verdict: `consistent with our mean` if the printed value (± half a unit of "
          "its 4th significant digit) meets `ci`; `within single-trial scatter` if it misses `ci` but lies within "
          "the single-trial band (one mesh can give it); `paper lower` / `paper higher` if it lies below / above "
          "that band. `≤ paper` = share of our trials whose ε is at most the printed value (the percentile of the "
          f"printed value among our trials). **Heavy-tailed cells** (measured per-vertex tail index below "
          f"{HEAVY_TAIL_INDEX:g}, `tails.csv`; `basis` = median trial): the variance is infinite and the mean over "
          "trials does not settle, so the verdict uses the median trial instead of the mean: `consistent with our "
          f"median trial` if the printed value meets the distribution-free {level:.0%} interval of the median "
          "(`median low`, `median high`; order statistics), otherwise the single-trial band as above, and `ratio` "
          "is the median trial's. The mean of such a cell is listed (`mean`) but settles nothing.", ""]
    view = summary[["N", "scheme", "verdict_basis", "error_mean", "ci_low", "ci_high", "median_trial",
                    "median_ci_low", "median_ci_high", "trial_low", "trial_high", "published", "ratio",
                    "frac_trials_le_paper", "verdict"]].assign(
        verdict_basis=lambda d: d["verdict_basis"].map(lambda b: "median" if b.startswith("median") else "mean")
    ).rename(columns={"verdict_basis": "basis", "error_mean": "mean", "ci_low": "ci low", "ci_high": "ci high",
                      "median_trial": "median trial", "median_ci_low": "median low", "median_ci_high": "median high",
                      "trial_low": "trials low", "trial_high": "trials high", "frac_trials_le_paper": "≤ paper"})
    L += md_table_spec(view, {"mean": ".4e", "ci low": ".4e", "ci high": ".4e", "median trial": ".4e",
                          "median low": ".4e", "median high": ".4e", "trials low": ".4e",
                          "trials high": ".4e", "published": ".4e", "ratio": ".3f", "≤ paper": ".2f"})
    L.append("")
    compared = summary[summary["verdict"] != "no published value"]
    if len(compared):
        tally = compared.groupby("scheme", sort=False)["verdict"].agg(
            lambda v: ", ".join(f"{k}: {c}" for k, c in v.value_counts().items()))
        L += ["Verdicts per scheme: " + "; ".join(f"{s} ({t})" for s, t in tally.items()) + ".", ""]
        n_mean = int((compared["verdict"] == "consistent with our mean").sum())
        n_med = int((compared["verdict"] == MEDIAN_VERDICT).sum())
        n_scatter = int((compared["verdict"] == "within single-trial scatter").sum())
        L += [f"Overall: {n_mean} of {len(compared)} published numbers are consistent with our mean, "
              + (f"{n_med} (heavy-tailed cells) with our median trial, " if n_med else "")
              + f"{n_scatter} more lie within the scatter of single trials, "
              f"{len(compared) - n_mean - n_med - n_scatter} outside it.", ""]
    L += _heavy_paragraph(summary, replicate is not None)
    others = summary[~np.isfinite(summary["published"])]
    if len(others):
        L += ["Schemes without a published number of their own (a plug-in, G3, ...): compared with the best "
              "published scheme estimating the same quantity at that N (`best`; its printed value and ours of it).",
              ""]
        ov = others[["N", "scheme", "error_mean", "ci_low", "ci_high", "best_published_scheme", "best_published",
                     "ratio_to_best_published", "ratio_to_best_ours", "published_verdict"]].copy()
        for c in ("ratio_to_best_published", "ratio_to_best_ours"):  # an exact cell is "exact", never a 0.000 ratio
            ov[c] = ["exact" if ex else fmt_fixed(x, 3) for x, ex in zip(ov[c], others["exact"])]
        ov = ov.rename(columns={"best_published_scheme": "best", "best_published": "best printed",
                                "ratio_to_best_published": "ours / best printed",
                                "ratio_to_best_ours": "ours / ours of best", "published_verdict": "verdict"})
        L += md_table_spec(ov, {"error_mean": ".4e", "ci_low": ".4e", "ci_high": ".4e", "best printed": ".4e"})
        L.append("")
        over = over_n_verdicts(summary, fits, published, cfg.fit.min_order)
        if len(over):
            L += ["Over all N (convergence: the `finest` order fit, ours and the paper's, order >= "
                  f"{cfg.fit.min_order}; error: ours at the largest N, interval of the mean, "
                  "against the paper's there; experiments/core/verdict.py):", ""]
            ov2 = over.assign(order=["exact" if e else fmt_fixed(o, 2) for o, e in zip(over["order"], over["exact"])],
                              ratio=["exact" if e else fmt_fixed(x, 3) for x, e in zip(over["ratio"], over["exact"])])
            L += md_table_spec(ov2.drop(columns="exact"), {"error_mean": ".4e", "best_published": ".4e"})
            L.append("")
    hints = []
    for scheme, d in summary.groupby("scheme", sort=False):
        r = d.sort_values("N").iloc[-1]
        hint = sign_hint(r["error_mean"], 1.0, orientation_signed(scheme))
        if hint:
            hints.append(f"* **{scheme}** (N = {int(r['N'])}): {hint}.")
    if hints:
        L += ["**Sign convention.**", ""] + hints + [""]

    L += _normalised_section(normalised, voronoi)

    # distribution of the vertex errors
    L += ["## Distribution over the vertices (means over trials)", ""]
    dist = summary[["N", "scheme", "error_mean", "median_mean", "p95_mean", "max_mean"]].rename(
        columns={"error_mean": "mean", "median_mean": "median", "p95_mean": "p95", "max_mean": "max"})
    L += md_table_spec(dist, {c: ".3e" for c in ("mean", "median", "p95", "max")})
    L.append("")

    # orders
    L += ["## Observed orders (ε ≈ C η^p, least squares in log–log over the N levels)", ""]
    fo = fits.copy()
    if published is not None:
        po = published_orders(published, cfg.fit.n_finest)
        colmap = dict(zip(po["column"], po["order_all"]))
        colmap_f = dict(zip(po["column"], po["order_finest"]))
        fo["paper_order_all"] = [colmap.get(published_of(published, s), np.nan) for s in fo["scheme"]]
        fo["paper_order_finest"] = [colmap_f.get(published_of(published, s), np.nan) for s in fo["scheme"]]
    if "exact" in fo:  # exact at every N: no order ("exact"), never a negative or nan one
        for c in ("order_all", "order_finest"):
            fo[c] = [exact_text() if e else fmt_fixed(x, 3) for x, e in zip(fo[c], fo["exact"])]
    keep = [c for c in ("scheme", "order_all", "residual_all", "levels_all", "order_finest", "residual_finest",
                        "levels_finest", "paper_order_all", "paper_order_finest") if c in fo]
    L += md_table_spec(fo[keep], {"order_all": ".3f", "residual_all": ".3f", "order_finest": ".3f",
                              "residual_finest": ".3f", "paper_order_all": ".3f", "paper_order_finest": ".3f"})
    L += ["", f"`finest` uses the {cfg.fit.n_finest} smallest η; `residual` is the RMS log10 residual. "
          "The paper's orders are fitted to its own printed η and ε.", ""]

    # G4 area
    ev = g4_g2_gap_per_size(errors, published)
    L += ["## Which area the paper's G4 used", ""]
    if ev is None:
        L += ["Not determined: G2 and G4_mixed must both be in `schemes`.", ""]
    else:
        L += md_table_spec(ev, {"rel_diff_mixed_G2_min": ".2e", "rel_diff_mixed_G2_mean": ".2e",
                            "rel_diff_G4_G2_max": ".1e", "paper_rel_diff": ".1e"})
        L.append("")
        L.append(_g4_conclusion(ev))
        L.append("")
    L += ["Table 1 does not decide the question either way: its n = 4 row (ε2 = 3.3571e+01, ε4 = 3.3570e+01, "
          "ε5 = 3.3593e+01) fits neither area at any level of our sweep (results/table1/comparison.md, 'The n = 4 "
          "row'), so it is reported there as unexplained (a misprint or an unstated protocol).", ""]

    if g5_starts is not None and len(g5_starts):
        L += _g5_section(g5_starts, published)

    if tails is not None and len(tails):
        L += _tail_section(tails, summary, cfg, replicate is not None)
    L += _seeds_section(replicate, tails, cfg.tail_fraction)
    L += _readings_section(summary, replicate)

    L += ["## Notes", "",
          "* G2, G3 and G4 (circumcentric Voronoi area) are the same number computed by three formulas "
          "(the module S_p of eq:k2 is the circumcentric Voronoi area; see curvature/rings.py).",
          "* The paper's G5 (Section 5) depends on where the ring starts (phi_i = gamma_1 + ... + gamma_i); on "
          "meshes the ring of each vertex starts at its neighbour with the smallest vertex index "
          "(curvature.mesh), so G5 numbers depend on that convention, and the paper does not state its own.",
          "* The paper's sum over i = 1..n needs phi_{n+1}; G5 reads it as phi_n + gamma_1 (the sum continued), "
          "G5_cyclic (when run) as phi_1 (the index taken cyclically). The README says which is the default and why.",
          "* H1 is the unsigned cotangent mean curvature (eq:dism); on the unit sphere H = 1.",
          ""]
    rk = ranking_at_largest_n(summary)
    if len(rk):
        L += [f"## Ranking at the finest level (N = {rk.attrs['N']})", "",
              "Every scheme run, within what it estimates, by its mean error over the trials with the bootstrap "
              "interval, or (a heavy-tailed cell, `statistic` = median trial) by its median trial with the "
              "distribution-free interval of the median; `vs_best` = ours / the best of the same kind here. Schemes "
              "whose intervals overlap are not distinguished by this run.", ""]
        L += md_table_spec(rk, {"error": ".4e", "low": ".4e", "high": ".4e", "vs_best": ".2f"})
        L.append("")
    return "\n".join(L)


def _heavy_paragraph(summary: pd.DataFrame, replicate: bool = False) -> list[str]:
    """The heavy-tailed cells with a published value: median trial, percentile of the printed value, verdict."""
    if "heavy_tail" not in summary:
        return []
    heavy = summary[summary["heavy_tail"].astype(bool) & np.isfinite(summary["published"])]
    if not len(heavy):
        return []
    parts = [f"{r.scheme}, N = {r.N} (α = {r.tail_index:.2f}): paper {r.published:.3e} = {1.0 / r.ratio:.2f}× our "
             f"median trial {r.median_trial:.3e}, at the {r.frac_trials_le_paper:.0%} point of our trials; {r.verdict}"
             for r in heavy.itertuples()]
    return ["**Heavy tails: verdicts from the median trial.** " + "; ".join(parts) + ". (The means over trials of "
            "these cells are in the table, but with a tail index below 2 they do not settle"
            + (": a single vertex can move them by a factor of 2, see 'Stable and unstable figures' below" if replicate
               else "; run with `replicate_seed` to see them move between seeds") + ".)", ""]


def _normalised_section(normalised: pd.DataFrame | None, voronoi: pd.DataFrame | None) -> list[str]:
    """Why G2 converges like eta^2 on spheres (the Voronoi identity) and the verdicts with eps / eta^p."""
    L: list[str] = []
    if voronoi is not None and len(voronoi):
        L += ["## G2 on spheres: the defect is the spherical Voronoi area (voronoi.csv)", "",
              "On the convex hull of points on the unit sphere, the face normals are the circumcentres of the "
              "spherical Delaunay triangles, i.e. the vertices of the spherical Voronoi diagram, so the Gauss image "
              "of a vertex (whose area is its angular defect) is its Voronoi cell: defect = A_sph and G2 = A_sph / "
              "S_p. Checked against scipy's SphericalVoronoi on trial 0 of every N: |defect − A_sph| ≤ "
              f"{voronoi['max_abs_diff'].max():.1e} rad ({voronoi['max_rel_diff'].max():.1e} relative), and "
              "mean |A_sph / S_p − 1| equals ε2 to "
              f"{(voronoi['eps2_voronoi'] - voronoi['eps2']).abs().max():.1e}. So ε2 measures how far the planar "
              "circumcentric cell S_p is from the spherical one, a relative O(η²) mismatch; the constant of ε2 / η² "
              "is a property of the random cells, and a mesh that is slightly finer than ours gives a proportionally "
              "smaller ε2.", ""]
    if normalised is None or not len(normalised):
        return L
    er = normalised["eta_ratio"]
    L += ["## Normalised by η^p: the paper's finer meshes (eta_normalised.csv)", "",
          f"Our mean η is {er.min():.3f}-{er.max():.3f} times the paper's printed η (`eta_ratio`; table 'Mesh "
          "size η'), and a scheme converging like η^p has an ε that scales with η^p. Each of our trials is divided "
          "by its own η^p and the paper's value by "
          "its printed η^p (p: the fitted order over the finest sizes, rounded), with the interval that the 3 printed "
          "decimals of η leave (η ± 0.0005); verdicts as above on the normalised values.", ""]
    view = normalised.rename(columns={"ours_mean": "ours ε/η^p", "paper": "paper ε/η^p", "ci_low": "ci low",
                                      "ci_high": "ci high", "trial_low": "trials low", "trial_high": "trials high",
                                      "paper_low": "paper low", "paper_high": "paper high", "frac_trials_le_paper":
                                      "≤ paper", "verdict_raw": "verdict of ε", "verdict": "verdict of ε/η^p"})
    L += md_table_spec(view, {c: ".4f" for c in ("ours ε/η^p", "ci low", "ci high", "trials low", "trials high",
                                              "paper ε/η^p", "paper low", "paper high")}
                   | {"ratio": ".3f", "≤ paper": ".2f", "eta_ratio": ".3f"})
    L.append("")
    rank = {"consistent with our mean": 0, "within single-trial scatter": 1, "paper lower": 2, "paper higher": 2}
    better = normalised[normalised["verdict"].map(rank) < normalised["verdict_raw"].map(rank)]
    worse = normalised[normalised["verdict"].map(rank) > normalised["verdict_raw"].map(rank)]
    for sc, d in normalised.groupby("scheme", sort=False):
        L.append(f"{sc}: ours/paper of ε/η^{int(d['p'].iloc[0])} = "
                 + ", ".join(f"{r.ratio:.3f} (N = {r.N})" for r in d.itertuples()) + ".")
    def item(r):
        return (f"{r.scheme} at N = {r.N}: '{r.verdict_raw}' becomes '{r.verdict}' "
                f"(paper/ours of ε/η^p = {1 / r.ratio:.3f})")

    L += ["", "Verdicts that η explains (closer once ε is divided by η^p): "
          + ("; ".join(item(r) for r in better.itertuples()) if len(better) else "none") + "."]
    L += ["", "Verdicts that η does not explain (farther once ε is divided by η^p: the paper's smaller η would call "
          "for a smaller ε than it prints): " + ("; ".join(item(r) for r in worse.itertuples()) if len(worse)
                                                 else "none") + "."]
    L.append("")
    return L


def _seeds_section(replicate: pd.DataFrame | None, tails: pd.DataFrame | None, frac: float) -> list[str]:
    """Which figures of the heavy-tailed cells are stable across two master seeds (seeds.csv)."""
    if replicate is None or not len(replicate) or not replicate["heavy_tail"].any():
        return []
    seeds = list(dict.fromkeys(replicate["seed"]))
    heavy = replicate[replicate["heavy_tail"].astype(bool)]
    keys = list(dict.fromkeys(zip(heavy["N"], heavy["scheme"])))
    L = ["## Stable and unstable figures: the heavy-tailed cells under two master seeds (seeds.csv)", "",
         f"Every trial run again with master seed {seeds[1]} (the tables above use {seeds[0]}). Per cell and seed: "
         "the mean over trials, the median trial, the percentile of the printed value among the trials, the "
         f"ε with the worst {frac:.1%} of the pooled vertices removed (`trimmed`), their share of ε (`worst share`), "
         "the tail index. `spread` = (max − min) / mean over the two seeds.", ""]
    figures = (("error_mean", "mean", ".3e"), ("median_trial", "median trial", ".3e"),
               ("frac_trials_le_paper", "≤ paper", ".0%"), ("eps_trimmed", "trimmed", ".3e"),
               ("worst_share", "worst share", ".0%"), ("tail_index", "tail index", ".2f"))
    L += ["| N | scheme | " + " | ".join(name for _, name, _ in figures) + " |", "|---|---|" + "---|" * len(figures)]
    spread = {}
    for n, sc in keys:
        d = replicate[(replicate["N"] == n) & (replicate["scheme"] == sc)].set_index("seed")
        if len(d) < 2:
            continue
        cells = []
        for col, name, f in figures:
            a, b = d.loc[seeds[0], col], d.loc[seeds[1], col]
            sp = abs(a - b) if col == "frac_trials_le_paper" else _spread([a, b])
            spread[(n, sc, name)] = sp
            cells.append(f"{format(a, f)} / {format(b, f)} ({sp:.0%})")
        L.append(f"| {n} | {sc} | " + " | ".join(cells) + " |")
    L += ["", f"Each cell: seed {seeds[0]} / seed {seeds[1]} (spread; for `≤ paper` the difference).", ""]
    n_max = max(n for n, _ in keys)
    for sc in dict.fromkeys(sc for n, sc in keys if n == n_max):
        d = replicate[(replicate["N"] == n_max) & (replicate["scheme"] == sc)].set_index("seed")
        if len(d) < 2:
            continue
        def v(col, f, k, d=d):
            return format(d.loc[seeds[k], col], f)

        L.append(
            f"At N = {n_max}, {sc}: the mean over trials is {v('error_mean', '.3e', 0)} with one seed and "
            f"{v('error_mean', '.3e', 1)} with the other (spread {spread[(n_max, sc, 'mean')]:.0%}), and the worst "
            f"{frac:.1%} of the vertices carry {v('worst_share', '.0%', 0)} of ε against {v('worst_share', '.0%', 1)}: "
            "neither is a property of the scheme. Stable across the seeds: the median trial "
            f"({v('median_trial', '.3e', 0)}, {v('median_trial', '.3e', 1)}; spread "
            f"{spread[(n_max, sc, 'median trial')]:.0%}), the percentile of the printed value "
            f"({v('frac_trials_le_paper', '.0%', 0)}, {v('frac_trials_le_paper', '.0%', 1)}), the trimmed ε "
            f"({v('eps_trimmed', '.3e', 0)}, {v('eps_trimmed', '.3e', 1)}; spread "
            f"{spread[(n_max, sc, 'trimmed')]:.1%}) and the tail index ({v('tail_index', '.2f', 0)}, "
            f"{v('tail_index', '.2f', 1)}).")
    L += ["", "The verdicts above use the stable ones (median trial, percentile).", ""]
    return L


def _readings_section(summary: pd.DataFrame, replicate: pd.DataFrame | None) -> list[str]:
    """G5 against G5_cyclic (the two readings of Section 5's phi_{n+1}), when both were run."""
    if not {"G5", "G5_cyclic"} <= set(summary["scheme"]):
        return []
    a = summary[summary["scheme"] == "G5"].set_index("N")
    b = summary[summary["scheme"] == "G5_cyclic"].set_index("N")
    ns = [n for n in a.index if n in b.index]
    med = [b.loc[n, "median_trial"] / a.loc[n, "median_trial"] - 1.0 for n in ns]
    mean = [b.loc[n, "error_mean"] / a.loc[n, "error_mean"] - 1.0 for n in ns]
    L = ["## The two readings of G5's φ_{n+1} (G5, G5_cyclic)", "",
         "G5 reads the paper's φ_{n+1} as φ_n + γ_1, G5_cyclic as φ_1. Change of G5_cyclic against G5: median trial "
         + ", ".join(f"{m:+.1%} (N = {n})" for m, n in zip(med, ns)) + "; mean over trials "
         + ", ".join(f"{m:+.1%}" for m in mean)]
    if replicate is not None and len(replicate):
        seeds = list(dict.fromkeys(replicate["seed"]))[1:]
        for sd in seeds:
            r = replicate[replicate["seed"] == sd]
            ra, rb = r[r["scheme"] == "G5"].set_index("N"), r[r["scheme"] == "G5_cyclic"].set_index("N")
            L[-1] += (f" (with seed {sd}: " + ", ".join(f"{rb.loc[n, 'error_mean'] / ra.loc[n, 'error_mean'] - 1:+.1%}"
                                                      for n in ns if n in ra.index and n in rb.index) + ")")
    L[-1] += (". The typical mesh hardly sees the reading; the mean moves by an amount that changes sign and size "
              "with the seed, because both readings are heavy-tailed and their worst vertices differ. Where the "
              "readings really differ is the regular valence-3 ring (results/valence3).")
    L.append("")
    return L


def _tail_section(tails: pd.DataFrame, summary: pd.DataFrame, cfg: RunConfig, replicate: bool = False) -> list[str]:
    frac = cfg.tail_fraction
    L = ["## Heavy tails of the per-vertex errors (heavy_tail.png, tails.csv)", "",
         f"Per-vertex errors pooled over all trials of one N. `eps_trimmed` = ε with the worst {frac:.1%} of the "
         f"pooled vertices removed (`removed` of them); `worst_share` = their share of ε; `tail_index` = Hill "
         "estimate α of P(error > x) ~ x^-α from the largest 1 % (α < 2: infinite variance; α ≤ 1: even the "
         "expected error is infinite, diverging like the log of the sample at α = 1, so ε is carried by rare "
         "vertices and grows with the number averaged; α well above 2: a light tail). For G5, `den_*` is "
         "|2A − S_p| / S_p, "
         "G5's denominator relative to the Voronoi area, over all vertices (median) and over the worst ones.", ""]
    L += md_table_spec(tails, {"eps": ".4e", "eps_trimmed": ".4e", "worst_share": ".3f", "tail_index": ".2f",
                           "den_median_all": ".3f", "den_median_worst": ".2e", "den_max_worst": ".2e"})
    L.append("")
    g5 = tails[tails["scheme"] == "G5"]
    if len(g5):
        last = g5.iloc[-1]
        others = tails[(tails["N"] == last["N"]) & ~tails["scheme"].isin(_heavy_schemes(summary))]
        L.append(
            f"At N = {int(last['N'])} G5's tail index is {last['tail_index']:.2f}"
            + (f" (schemes with a light tail: {others['tail_index'].min():.2f} .. {others['tail_index'].max():.2f})"
               if len(others) else "")
            + f"; removing the worst {frac:.1%} of the pooled vertices ({int(last['removed'])} of "
            f"{int(last['vertices'])}) gives a trimmed ε5 = {last['eps_trimmed']:.3e}. "
            + ("The trimmed ε and the tail index are stable across seeds; the share of ε5 that these vertices carry "
               "is not (it is set by the largest few errors of the sample: 'Stable and unstable figures' below)."
               if replicate else "The share of ε5 that these vertices carry (`worst_share`) is set by the largest few "
               "errors of the sample and is not a property of the scheme (`replicate_seed` shows it moving).")
        )
        if np.isfinite(last.get("den_median_worst", np.nan)):
            L.append(
                f" The tail sits where G5's denominator nearly vanishes: on the worst vertices the median of "
                f"|2A − S_p| / S_p is {last['den_median_worst']:.2e} (at most {last['den_max_worst']:.2e}), against "
                f"{last['den_median_all']:.3f} over all vertices; G5 divides by 2A − S_p, so a vertex with "
                "|2A − S_p| / S_p = d gets an error of order 1/d, and a density of d that stays positive at 0 gives "
                "exactly P(error > x) ~ 1/x. A tail index this close to 1 means that the expected ε5 over random "
                "meshes is infinite or nearly so: ε5 of one mesh is finite, but averages over meshes do not settle, "
                "and no number of trials pins the 'mean ε5' down; the median trial does settle."
            )
        L.append("")
    return L


def _heavy_schemes(summary: pd.DataFrame) -> list[str]:
    """Schemes with at least one heavy-tailed cell (:func:`is_heavy_tailed`)."""
    if "heavy_tail" not in summary:
        return []
    return list(dict.fromkeys(summary.loc[summary["heavy_tail"].astype(bool), "scheme"]))


def _g5_section(g5: pd.DataFrame, published: pd.DataFrame | None) -> list[str]:
    cols = ["eps5_smallest", "eps5_random", "eps5_start_mean", "eps5_best", "eps5_worst", "start_spread_mean"]
    t = g5.groupby("N")[cols].median().reset_index()  # the median trial: G5's tail makes means unsettled
    t.insert(1, "trials", g5.groupby("N").size().to_numpy())
    c5 = published_of(published, "G5")
    if published is not None and c5:
        t["paper_eps5"] = [published.loc[n, c5] if n in published.index else np.nan for n in t["N"]]
    L = ["## G5 and the ring start", "",
         "G5 of Section 5 uses phi_i = gamma_1 + ... + gamma_i, so it changes with the neighbour taken as p_1. "
         "Each ring evaluated with every start (means over vertices, then the median over trials, because G5's "
         "heavy tail leaves means over trials unsettled): `smallest` = the "
         "mesh module's convention (the G5 column above), `random` = one uniformly random start per vertex, "
         "`start_mean` = averaged over all starts, `best`/`worst` = the start with the smallest/largest error "
         "per vertex, `start_spread_mean` = mean over vertices of max − min of G5 over the starts.", ""]
    L += md_table_spec(t, {c: ".3e" for c in cols + ["paper_eps5"]})
    L.append("")
    if "paper_eps5" in t and t["paper_eps5"].notna().any():
        x = t[t["paper_eps5"].notna()]
        within = ((x["paper_eps5"] >= x["eps5_best"]) & (x["paper_eps5"] <= x["eps5_worst"])).sum()
        last = x.iloc[-1]
        L += [f"The paper's ε5 lies between our best-start and worst-start median trials at {int(within)} of "
              f"{len(x)} sizes; that band is only a bound (no convention picks the best or worst start). At N = "
              f"{int(last['N'])} the paper's ε5 is {last['paper_eps5'] / last['eps5_smallest']:.2f}× our "
              f"smallest-index start, {last['paper_eps5'] / last['eps5_random']:.2f}× a random start and "
              f"{last['paper_eps5'] / last['eps5_worst']:.2f}× the worst start (median trials of the "
              f"{int(last['trials'])} trials of the start study).", ""]
    return L


def _g4_conclusion(ev: pd.DataFrame) -> str:
    n_total = len(ev)
    min_rel = float(ev["rel_diff_mixed_G2_min"].min())
    same_mixed = int(ev["same_4_digits_mixed"].sum())
    trials = int(ev["trials"].sum())
    parts = [
        f"On our meshes the mixed-area G4 differs from G2 by at least {min_rel:.2e} (relative, smallest over "
        f"all {trials} trials at {n_total} sizes); its mean error agrees with G2's to 4 significant digits in "
        f"{same_mixed} of {trials} trials."
    ]
    if "rel_diff_G4_G2_max" in ev:
        parts.append(f"The circumcentric G4 differs from G2 by at most {float(ev['rel_diff_G4_G2_max'].max()):.1e} "
                     "(rounding).")
    if "paper_same_4_digits" in ev and ev["paper_same_4_digits"].notna().any():
        k = int(ev["paper_same_4_digits"].fillna(False).sum())
        m = int(ev["paper_same_4_digits"].notna().sum())
        parts.append(f"The paper prints ε4 = ε2 to all 4 digits in {k} of {m} rows.")
        if k == m and same_mixed == 0:
            parts.append("So, as far as Table 2 goes, the paper's G4 used the circumcentric (pure) Voronoi area, "
                         "i.e. S_p: the mixed area would have changed the 4th digit in every trial.")
        elif k == m:
            parts.append("The data favour the circumcentric Voronoi area (identical to G2), but some trials of "
                         "the mixed area also agree to 4 digits, so the evidence is not conclusive at every N.")
        else:
            parts.append("The paper's ε4 and ε2 differ in some rows, so the identification is not clear-cut.")
    return " ".join(parts)
