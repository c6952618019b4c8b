"""Table 2's printed tables: ``table2.md`` and ``table2.tex`` in the paper's layout, from the summary of
:mod:`.table2_analysis` (the comparison document is :mod:`.table2_report`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..core.report import fmt_fixed, fmt_sci
from .table2_analysis import _scheme, paper_columns


def _md_head(name: str, published) -> str:
    """Markdown column head of a scheme: ``ε1 (G1)`` for the paper's columns, ``ε (name)`` otherwise."""
    col = published.attrs.get("columns_of", {}).get(name) if published is not None else None
    if col is not None and col.startswith("eps"):
        return f"ε{col[3:]} ({name})"
    return f"ε ({name})"


def _tex_head(name: str) -> str:
    """LaTeX column head: ``$\\varepsilon(<the scheme's LaTeX symbol>)$`` (registry ``latex``)."""
    return r"$\varepsilon(" + _scheme(name).latex + ")$"


def _cell(summary, n, scheme):
    r = summary[(summary["N"] == n) & (summary["scheme"] == scheme)]
    return None if r.empty else r.iloc[0]


def table_markdown(summary: pd.DataFrame, published: pd.DataFrame | None, schemes) -> str:
    """Table 2 in the paper's layout: rows N (ours, paper, ratio), one column per scheme run.

    Schemes with a column of the paper come first (its order), then the others
    (their ratio row is to the best published scheme of the same kind).
    """
    ns = sorted(summary["N"].unique())
    trials = summary.groupby("N")["trials"].first()
    run = list(dict.fromkeys(summary["scheme"]))
    own = [s for _, s in paper_columns(published) if s in run]
    cols = own + [s for s in schemes if s in run and s not in own]
    head = "| N | | η | " + " | ".join(_md_head(s, published) for s in cols) + " |"
    lines = [
        "# Table 2: random triangulations of the unit sphere",
        "",
        "Mean over vertices of |G - truth| (truth 1 for every scheme on the unit sphere); *ours* is the mean over "
        "the trials with its 95 % bootstrap interval (trials per N in brackets), *paper* the published value of "
        "that scheme (for a scheme without a column of its own: of the best published scheme estimating the same "
        "quantity, named), *ratio* ours / paper. G4 is the circumcentric-Voronoi version (see comparison.md). "
        "† a heavy-tailed cell (per-vertex tail index below 2, `tails.csv`): *ours* is the median trial with the "
        "distribution-free 95 % interval of the median, because the mean over trials does not settle there; "
        "the ratio is the median trial's.",
        "",
        head,
        "|" + "---|" * (3 + len(cols)),
    ]
    for n in ns:
        any_row = summary[summary["N"] == n].iloc[0]
        eta = f"{any_row['eta_mean']:.4g} ± {any_row['eta_std']:.1e}" if np.isfinite(any_row["eta_std"]) else \
            f"{any_row['eta_mean']:.4g}"
        rows = [_cell(summary, n, s) for s in cols]
        ours = [_ci(r["median_trial"], r["median_ci_low"], r["median_ci_high"]) + " †" if _heavy(r)
                else _ci(r["error_mean"], r["ci_low"], r["ci_high"]) for r in rows]
        lines.append(f"| {n} | ours ({trials[n]}) | {eta} | " + " | ".join(ours) + " |")
        if published is not None and n in published.index:
            p = published.loc[n]
            paper, ratio = [], []
            for r in rows:
                exact = bool(r.get("exact", False))
                if np.isfinite(r["published"]):
                    paper.append(fmt_sci(r["published"]))
                    ratio.append("exact" if exact else fmt_fixed(r["ratio"], 2))
                elif r["best_published_scheme"]:
                    paper.append(f"{fmt_sci(r['best_published'])} (best: {r['best_published_scheme']})")
                    ratio.append("exact" if exact else fmt_fixed(r["ratio_to_best_published"], 2))
                else:
                    paper.append("–")
                    ratio.append("–")
            lines.append(f"| | paper | {p['eta']:.3f} | " + " | ".join(paper) + " |")
            lines.append(f"| | ratio | {any_row['eta_mean'] / p['eta']:.3f} | " + " | ".join(ratio) + " |")
    return "\n".join(lines) + "\n"


def _heavy(r) -> bool:
    """Whether a summary row is a heavy-tailed cell (its verdict and *ours* use the median trial)."""
    return bool(r is not None and "heavy_tail" in r and r["heavy_tail"])


def _ci(mean, lo, hi, latex=False) -> str:
    if not np.isfinite(mean):
        return "–"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"${mean:.3e}$" if latex else f"{mean:.3e}"
    body = f"{mean:.3e}\\,[{lo:.3e}, {hi:.3e}]" if latex else f"{mean:.3e} [{lo:.3e}, {hi:.3e}]"
    return f"${body}$" if latex else body


def table_latex(summary: pd.DataFrame, published: pd.DataFrame | None, schemes=None) -> str:
    """Table 2 as a LaTeX ``tabular`` in the paper's layout (ours: mean [95 % interval], then the paper's row)."""
    ns = sorted(summary["N"].unique())
    run = list(dict.fromkeys(summary["scheme"]))
    own = [s for _, s in paper_columns(published) if s in run]
    cols = own + [s for s in (schemes or run) if s in run and s not in own]
    lines = [
        "% Generated by python -m experiments.paper.table2; ours = mean over trials [95 % bootstrap interval].",
        r"\begin{table*}[h!]",
        r"\caption{The asymptotic error $\varepsilon^{(i)}$ over random triangulations of the unit sphere: "
        r"ours (mean over trials and its 95\,\% bootstrap interval; $^\dagger$ heavy-tailed cells: median trial and "
        r"the distribution-free 95\,\% interval of the median) and the published values.}",
        r"\centerline{",
        r"\begin{tabular}{c|c|c|" + "|".join("c" for _ in cols) + "}",
        r"\hline",
        r"N & & $\eta$ & " + " & ".join(_tex_head(s) for s in cols) + r" \\",
        r"\hline",
    ]
    for n in ns:
        r0 = summary[summary["N"] == n].iloc[0]
        rows = [_cell(summary, n, s) for s in cols]
        ours = [_ci(r["median_trial"], r["median_ci_low"], r["median_ci_high"], latex=True) + r"$^\dagger$"
                if _heavy(r) else _ci(r["error_mean"], r["ci_low"], r["ci_high"], latex=True) for r in rows]
        lines.append(f"{n} & ours & {r0['eta_mean']:.3f} & " + " & ".join(ours) + r" \\")
        if published is not None and n in published.index:
            p = published.loc[n]
            pv = [f"${r['published']:.3e}$" if np.isfinite(r["published"]) else "--" for r in rows]
            lines.append(f" & paper & {p['eta']:.3f} & " + " & ".join(pv) + r" \\")
        lines.append(r"\hline")
    lines += [r"\end{tabular}", "}", r"\end{table*}"]
    return "\n".join(lines) + "\n"
