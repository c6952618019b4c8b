"""Table 2: summary statistics, comparison with the published table, Markdown/LaTeX output.

Verdict (per N and scheme, published value ``p`` printed with 4 significant
digits, so it stands for the interval ``[p - h, p + h]`` with ``h`` half a unit
of its last digit):

* ``inside``: that interval meets ``[min, max]`` of our trials' errors;
* ``paper lower``: ``p + h < min`` (every one of our trials is worse);
* ``paper higher``: ``p - h > max`` (every one of our trials is better);
* ``no published value``: the paper has no such number.

``z = (p - mean) / std`` (sample std over the trials, ``ddof = 1``) is given as
well; NaN with a single trial.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .analysis import fit_power_law
from .config import ConfigError, Field, list_of, load_config, validate

__all__ = [
    "PAPER_COLUMNS",
    "PUBLISHED_OF",
    "load_published",
    "half_unit",
    "verdict",
    "summarize",
    "fit_orders",
    "published_orders",
    "g4_area_evidence",
    "table_markdown",
    "table_latex",
    "comparison_markdown",
]

#: The paper's columns and the scheme each one reports.
PAPER_COLUMNS = (("eps1", "G1"), ("eps2", "G2"), ("eps4", "G4"), ("eps5", "G5"), ("epsH", "H1"))
#: Published column to compare each scheme with (G4_mixed: the paper's eps4 too).
PUBLISHED_OF = {"G1": "eps1", "G2": "eps2", "G4": "eps4", "G4_mixed": "eps4", "G5": "eps5", "H1": "epsH"}
LATEX_HEAD = {"eps1": r"$\varepsilon^{(1)}$", "eps2": r"$\varepsilon^{(2)}$", "eps4": r"$\varepsilon^{(4)}$",
              "eps5": r"$\varepsilon^{(5)}$", "epsH": r"$\varepsilon^{(H)}$"}
MD_HEAD = {"eps1": "ε1 (G1)", "eps2": "ε2 (G2)", "eps4": "ε4 (G4)", "eps5": "ε5 (G5)", "epsH": "εH (H1)"}

#: Mean edge length of the planar Poisson-Delaunay triangulation of intensity
#: lambda is 32 / (9 pi sqrt(lambda)); with lambda = N / (4 pi) on the unit
#: sphere, eta ~ C / sqrt(N) with C = 32 sqrt(4 pi) / (9 pi).
POISSON_DELAUNAY_C = 32.0 * math.sqrt(4.0 * math.pi) / (9.0 * math.pi)


def _published_schema():
    row = {
        "N": Field(int), "eta": Field(float),
        **{c: Field(float) for c, _ in PAPER_COLUMNS},
    }
    return {"source": Field(str), "caption": Field(str, default=""), "rows": Field(list_of(dict))}, row


def load_published(path: str | Path) -> pd.DataFrame:
    """The transcribed Table 2 (``configs/published/table2.yaml``) as a DataFrame indexed by N.

    Columns ``eta, eps1, eps2, eps4, eps5, epsH`` (floats, as printed).

    Raises
    ------
    ConfigError
        Missing file, unknown/missing key or non-numeric entry (naming the row).
    """
    top, row = _published_schema()
    data = load_config(path, top)
    rows = [validate(r, row, str(path), f"rows[{i}].") for i, r in enumerate(data["rows"])]
    if not rows:
        raise ConfigError(f"{path}: rows: must not be empty")
    df = pd.DataFrame(rows).set_index("N").sort_index()
    if df.index.has_duplicates:
        raise ConfigError(f"{path}: rows: duplicate N {df.index[df.index.duplicated()][0]}")
    df.attrs["source"] = data["source"]
    return df


def half_unit(p: float, digits: int = 4) -> float:
    """Half a unit of the last printed digit of `p` shown with `digits` significant digits."""
    if not np.isfinite(p) or p == 0:
        return 0.0
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(p))) - digits + 1)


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


def summarize(errors: pd.DataFrame, published: pd.DataFrame | None, schemes) -> pd.DataFrame:
    """Per N and scheme: trial statistics of the mean error and the comparison with the paper.

    Parameters
    ----------
    errors : DataFrame
        ``errors.csv`` rows (``N, trial, eta, scheme, mean_abs_error, ...``).
    published : DataFrame or None
        :func:`load_published`.
    schemes : sequence of str
        Order of the output rows within each N.

    Returns
    -------
    DataFrame
        ``N, scheme, eta_mean, error_mean, error_std, trials, published, ratio,
        verdict`` then ``eta_std, error_min, error_max, z, median_mean, p95_mean,
        max_mean, published_eta``.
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
        col = PUBLISHED_OF.get(scheme)
        if published is None or col is None or n not in published.index:
            return np.nan
        return float(published.loc[n, col])

    s["published"] = [pub(n, sc) for n, sc in zip(s["N"], s["scheme"])]
    s["published_eta"] = [
        float(published.loc[n, "eta"]) if published is not None and n in published.index else np.nan for n in s["N"]
    ]
    with np.errstate(divide="ignore", invalid="ignore"):
        s["ratio"] = s["error_mean"] / s["published"]
        s["z"] = (s["published"] - s["error_mean"]) / s["error_std"]
    s["verdict"] = [verdict(p, lo, hi) for p, lo, hi in zip(s["published"], s["error_min"], s["error_max"])]
    first = ["N", "scheme", "eta_mean", "error_mean", "error_std", "trials", "published", "ratio", "verdict"]
    return s[first + [c for c in s.columns if c not in first]]


def fit_orders(summary: pd.DataFrame, n_finest: int) -> pd.DataFrame:
    """Observed order of every scheme: log-log fit of mean error against mean eta.

    Returns
    -------
    DataFrame
        One row per scheme: ``order_all, constant_all, residual_all, levels_all``
        (every N) and ``order_finest, ..., levels_finest`` (the `n_finest`
        smallest eta).
    """
    rows = []
    for scheme, d in summary.groupby("scheme", sort=False):
        a = fit_power_law(d["eta_mean"], d["error_mean"])
        f = fit_power_law(d["eta_mean"], d["error_mean"], n_finest=n_finest)
        rows.append(dict(scheme=scheme, order_all=a.order, constant_all=a.constant, residual_all=a.residual,
                         levels_all=a.n_points, order_finest=f.order, constant_finest=f.constant,
                         residual_finest=f.residual, levels_finest=f.n_points))
    return pd.DataFrame(rows)


def published_orders(published: pd.DataFrame, n_finest: int) -> pd.DataFrame:
    """The same fits on the paper's own numbers (its eta and eps columns)."""
    rows = []
    for col, scheme in PAPER_COLUMNS:
        a = fit_power_law(published["eta"], published[col])
        f = fit_power_law(published["eta"], published[col], n_finest=n_finest)
        rows.append(dict(column=col, scheme=scheme, order_all=a.order, order_finest=f.order,
                         levels_all=a.n_points, levels_finest=f.n_points))
    return pd.DataFrame(rows)


def g4_area_evidence(errors: pd.DataFrame, published: pd.DataFrame | None) -> pd.DataFrame | None:
    """Per N: how far the mixed-area G4 is from G2 on the same meshes, against the paper's eps4 == eps2.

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
    same = np.array([_sig(a) == _sig(b) for a, b in zip(w["G4_mixed"], w["G2"])])
    d = pd.DataFrame({"rel_mixed": rel_mixed, "same": same})
    if "G4" in have:
        d["rel_g4"] = (w["G4"] - w["G2"]).abs() / w["G2"]
    rows = []
    for n, x in d.groupby(level="N"):
        r = dict(N=n, trials=len(x), rel_diff_mixed_G2_min=x["rel_mixed"].min(),
                 rel_diff_mixed_G2_mean=x["rel_mixed"].mean(), same_4_digits_mixed=int(x["same"].sum()))
        if "rel_g4" in x:
            r["rel_diff_G4_G2_max"] = x["rel_g4"].max()
        if published is not None and n in published.index:
            p2, p4 = published.loc[n, "eps2"], published.loc[n, "eps4"]
            r["paper_same_4_digits"] = bool(_sig(p2) == _sig(p4))
            r["paper_rel_diff"] = abs(p4 - p2) / p2
        rows.append(r)
    return pd.DataFrame(rows)


def _sig(x: float, digits: int = 4) -> str:
    return f"{x:.{digits - 1}e}"


# --- formatting -----------------------------------------------------------------


def _e(x, digits=3) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{x:.{digits}e}"


def _f(x, digits=3) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _pm(mean, std, latex=False) -> str:
    if not np.isfinite(mean):
        return "–"
    sep = r" \pm " if latex else " ± "
    if not np.isfinite(std):
        return f"${mean:.3e}$" if latex else f"{mean:.3e}"
    body = f"{mean:.3e}{sep}{std:.1e}"
    return f"${body}$" if latex else body


def _cell(summary, n, scheme):
    r = summary[(summary["N"] == n) & (summary["scheme"] == scheme)]
    return None if r.empty else r.iloc[0]


def table_markdown(summary: pd.DataFrame, published: pd.DataFrame | None, schemes) -> str:
    """Table 2 in the paper's layout: rows N (ours, paper, ratio), columns eta, eps1 eps2 eps4 eps5 epsH."""
    ns = sorted(summary["N"].unique())
    trials = summary.groupby("N")["trials"].first()
    cols = [(c, s) for c, s in PAPER_COLUMNS if s in set(summary["scheme"])]
    head = "| N | | η | " + " | ".join(MD_HEAD[c] for c, _ in cols) + " |"
    lines = [
        "# Table 2: random triangulations of the unit sphere",
        "",
        "Mean over vertices of |G - 1| (|H1 - 1| for εH); *ours* is mean ± std over the trials "
        "(trials per N in brackets), *paper* the published value, *ratio* ours / paper. "
        "G4 is the circumcentric-Voronoi version (see comparison.md).",
        "",
        head,
        "|" + "---|" * (3 + len(cols)),
    ]
    for n in ns:
        any_row = _cell(summary, n, cols[0][1]) if cols else summary[summary["N"] == n].iloc[0]
        eta = f"{any_row['eta_mean']:.4g} ± {any_row['eta_std']:.1e}" if np.isfinite(any_row["eta_std"]) else \
            f"{any_row['eta_mean']:.4g}"
        ours = [_pm(r["error_mean"], r["error_std"]) for r in (_cell(summary, n, s) for _, s in cols)]
        lines.append(f"| {n} | ours ({trials[n]}) | {eta} | " + " | ".join(ours) + " |")
        if published is not None and n in published.index:
            p = published.loc[n]
            lines.append(f"| | paper | {p['eta']:.3f} | " + " | ".join(_e(p[c]) for c, _ in cols) + " |")
            ratio = [_f(_cell(summary, n, s)["ratio"], 2) for _, s in cols]
            lines.append(f"| | ratio | {any_row['eta_mean'] / p['eta']:.3f} | " + " | ".join(ratio) + " |")
    extra = [s for s in schemes if s not in {s for _, s in PAPER_COLUMNS}]
    if extra:
        lines += ["", "Schemes not in the paper's table (G4_mixed is compared with the paper's ε4):", "",
                  "| N | " + " | ".join(extra) + " |", "|" + "---|" * (1 + len(extra))]
        for n in ns:
            vals = []
            for s in extra:
                r = _cell(summary, n, s)
                txt = _pm(r["error_mean"], r["error_std"])
                if np.isfinite(r["published"]):
                    txt += f" (paper ε4 {r['published']:.3e}, ratio {r['ratio']:.2f})"
                vals.append(txt)
            lines.append(f"| {n} | " + " | ".join(vals) + " |")
    return "\n".join(lines) + "\n"


def table_latex(summary: pd.DataFrame, published: pd.DataFrame | None) -> str:
    """Table 2 as a LaTeX ``tabular`` in the paper's layout (ours mean ± std, then the paper's row)."""
    ns = sorted(summary["N"].unique())
    cols = [(c, s) for c, s in PAPER_COLUMNS if s in set(summary["scheme"])]
    lines = [
        "% Generated by python -m experiments.table2; ours = mean \\pm std over trials.",
        r"\begin{table*}[h!]",
        r"\caption{The asymptotic error $\varepsilon^{(i)}$ over random triangulations of the unit sphere: "
        r"ours (mean $\pm$ std over trials) and the published values.}",
        r"\centerline{",
        r"\begin{tabular}{c|c|c|" + "|".join("c" for _ in cols) + "}",
        r"\hline",
        r"N & & $\eta$ & " + " & ".join(LATEX_HEAD[c] for c, _ in cols) + r" \\",
        r"\hline",
    ]
    for n in ns:
        r0 = _cell(summary, n, cols[0][1]) if cols else summary[summary["N"] == n].iloc[0]
        ours = [_pm(r["error_mean"], r["error_std"], latex=True) for r in (_cell(summary, n, s) for _, s in cols)]
        lines.append(f"{n} & ours & {r0['eta_mean']:.3f} & " + " & ".join(ours) + r" \\")
        if published is not None and n in published.index:
            p = published.loc[n]
            lines.append(f" & paper & {p['eta']:.3f} & " + " & ".join(f"${p[c]:.3e}$" for c, _ in cols) + r" \\")
        lines.append(r"\hline")
    lines += [r"\end{tabular}", "}", r"\end{table*}"]
    return "\n".join(lines) + "\n"


def _md_table(df: pd.DataFrame, formats: dict) -> list[str]:
    cols = list(df.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in df.astype(object).itertuples(index=False):  # object: keep ints as ints
        cells = []
        for c, v in zip(cols, r):
            fmt = formats.get(c)
            if v is None or (isinstance(v, (float, np.floating)) and not np.isfinite(v)):
                cells.append("–")
            elif fmt is not None and isinstance(v, (float, np.floating)):
                cells.append(format(v, fmt))
            else:
                cells.append(str(v))
        out.append("| " + " | ".join(cells) + " |")
    return out


def comparison_markdown(cfg, errors, meshes, summary, fits, published, *, timing=None, memory=None,
                        g5_starts=None) -> str:
    """The narrative comparison with the paper; every number is computed from the data passed in."""
    L: list[str] = []
    ns = list(cfg["N"])
    L += [
        "# Table 2 (random spheres): comparison with the paper",
        "",
        f"Sizes N = {', '.join(map(str, ns))}; trials per N = {', '.join(map(str, cfg['trials']))}; "
        f"master seed {cfg['seed']}; schemes {', '.join(cfg['schemes'])}.",
        "Per trial: N independent uniform points on the unit sphere, their convex hull (faces outward); "
        "η = mean length of the unique edges; ε = mean over vertices of |G − 1| (|H1 − 1| for H1).",
    ]
    if timing is not None:
        L.append(
            f"Wall time {timing['total_s']:.1f} s before writing the files (trials {timing['trials_s']:.1f} s with "
            f"n_jobs = {cfg['n_jobs']}, backend {cfg['backend']}; summed over trials: convex hulls "
            f"{timing['hull_time_s_sum']:.1f} s, vertex_curvature {timing['curvature_time_s_sum']:.1f} s; meshes of the "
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
    L += _md_table(m, {"eta_mean": ".4f", "eta_std": ".4f", "obtuse": ".3f", "eta_sqrtN": ".3f",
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
    L += ["## ε per scheme against the paper", "",
          "Verdict: `inside` if the printed value (± half a unit of its 4th significant digit) meets "
          "[min, max] of our trials; `paper lower` / `paper higher` if it lies below / above all our trials. "
          "z = (paper − mean) / std over trials.", ""]
    view = summary[["N", "scheme", "error_mean", "error_std", "error_min", "error_max", "published", "ratio", "z",
                    "verdict"]]
    L += _md_table(view, {"error_mean": ".4e", "error_std": ".2e", "error_min": ".4e", "error_max": ".4e",
                          "published": ".4e", "ratio": ".3f", "z": ".2f"})
    L.append("")
    compared = summary[summary["verdict"] != "no published value"]
    if len(compared):
        tally = compared.groupby("scheme", sort=False)["verdict"].agg(
            lambda v: ", ".join(f"{k}: {c}" for k, c in v.value_counts().items()))
        L += ["Verdicts per scheme: " + "; ".join(f"{s} ({t})" for s, t in tally.items()) + ".", ""]
        L += [f"Overall: {int((compared['verdict'] == 'inside').sum())} of {len(compared)} published numbers "
              "lie inside the range of our trials.", ""]

    # distribution of the vertex errors
    L += ["## Distribution over the vertices (means over trials)", ""]
    dist = summary[["N", "scheme", "error_mean", "median_mean", "p95_mean", "max_mean"]].rename(
        columns={"error_mean": "mean", "median_mean": "median", "p95_mean": "p95", "max_mean": "max"})
    L += _md_table(dist, {c: ".3e" for c in ("mean", "median", "p95", "max")})
    L.append("")

    # orders
    L += ["## Observed orders (ε ≈ C η^p, least squares in log–log over the N levels)", ""]
    fo = fits.copy()
    if published is not None:
        po = published_orders(published, cfg["fit_finest"])
        colmap = dict(zip(po["column"], po["order_all"]))
        colmap_f = dict(zip(po["column"], po["order_finest"]))
        fo["paper_order_all"] = [colmap.get(PUBLISHED_OF.get(s), np.nan) for s in fo["scheme"]]
        fo["paper_order_finest"] = [colmap_f.get(PUBLISHED_OF.get(s), np.nan) for s in fo["scheme"]]
    keep = [c for c in ("scheme", "order_all", "residual_all", "levels_all", "order_finest", "residual_finest",
                        "levels_finest", "paper_order_all", "paper_order_finest") if c in fo]
    L += _md_table(fo[keep], {"order_all": ".3f", "residual_all": ".3f", "order_finest": ".3f",
                              "residual_finest": ".3f", "paper_order_all": ".3f", "paper_order_finest": ".3f"})
    L += ["", f"`finest` uses the {cfg['fit_finest']} smallest η; `residual` is the RMS log10 residual. "
          "The paper's orders are fitted to its own printed η and ε.", ""]

    # G4 area
    ev = g4_area_evidence(errors, published)
    L += ["## Which area the paper's G4 used", ""]
    if ev is None:
        L += ["Not determined: G2 and G4_mixed must both be in `schemes`.", ""]
    else:
        L += _md_table(ev, {"rel_diff_mixed_G2_min": ".2e", "rel_diff_mixed_G2_mean": ".2e",
                            "rel_diff_G4_G2_max": ".1e", "paper_rel_diff": ".1e"})
        L.append("")
        L.append(_g4_conclusion(ev))
        L.append("")

    if g5_starts is not None and len(g5_starts):
        L += _g5_section(g5_starts, published)

    L += ["## Notes", "",
          "* G2, G3 and G4 (circumcentric Voronoi area) are the same number computed by three formulas "
          "(the module S_p of eq:k2 is the circumcentric Voronoi area; see curvature/rings.py).",
          "* The paper's G5 (Section 5) depends on where the ring starts (phi_i = gamma_1 + ... + gamma_i); on "
          "meshes the ring of each vertex starts at its neighbour with the smallest vertex index "
          "(curvature.mesh), so G5 numbers depend on that convention, and the paper does not state its own.",
          "* H1 is the unsigned cotangent mean curvature (eq:dism); on the unit sphere H = 1.",
          ""]
    return "\n".join(L)


def _g5_section(g5: pd.DataFrame, published: pd.DataFrame | None) -> list[str]:
    cols = ["eps5_smallest", "eps5_random", "eps5_start_mean", "eps5_best", "eps5_worst", "start_spread_mean"]
    t = g5.groupby("N")[cols].mean().reset_index()
    t.insert(1, "trials", g5.groupby("N").size().to_numpy())
    if published is not None:
        t["paper_eps5"] = [published.loc[n, "eps5"] if n in published.index else np.nan for n in t["N"]]
    L = ["## G5 and the ring start", "",
         "G5 of Section 5 uses phi_i = gamma_1 + ... + gamma_i, so it changes with the neighbour taken as p_1. "
         "Each ring evaluated with every start (means over vertices, then over trials): `smallest` = the "
         "mesh module's convention (the G5 column above), `random` = one uniformly random start per vertex, "
         "`start_mean` = averaged over all starts, `best`/`worst` = the start with the smallest/largest error "
         "per vertex, `start_spread_mean` = mean over vertices of max − min of G5 over the starts.", ""]
    L += _md_table(t, {c: ".3e" for c in cols + ["paper_eps5"]})
    L.append("")
    if published is not None and t["paper_eps5"].notna().any():
        x = t[t["paper_eps5"].notna()]
        within = ((x["paper_eps5"] >= x["eps5_best"]) & (x["paper_eps5"] <= x["eps5_worst"])).sum()
        last = x.iloc[-1]
        L += [f"The paper's ε5 lies between our best-start and worst-start means at {int(within)} of {len(x)} sizes; "
              "that band is only a bound (no convention picks the best or worst start). At N = "
              f"{int(last['N'])} the paper's ε5 is {last['paper_eps5'] / last['eps5_smallest']:.2f}× our "
              f"smallest-index start, {last['paper_eps5'] / last['eps5_random']:.2f}× a random start and "
              f"{last['paper_eps5'] / last['eps5_worst']:.2f}× the worst start.", ""]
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
            parts.append("So the paper's G4 must have used the circumcentric (pure) Voronoi area, i.e. S_p: the "
                         "mixed area would have changed the 4th digit in every trial.")
        elif k == m:
            parts.append("The data favour the circumcentric Voronoi area (identical to G2), but some trials of "
                         "the mixed area also agree to 4 digits, so the evidence is not conclusive at every N.")
        else:
            parts.append("The paper's ε4 and ε2 differ in some rows, so the identification is not clear-cut.")
    return " ".join(parts)
