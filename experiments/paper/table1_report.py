"""Table 1's rendering: ``table1.md``, ``table1.tex``, ``comparison.md`` and ``convergence.png`` from the
statistics of :mod:`.table1_analysis`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.fitting import (
    exact_text,
    format_paper_cell,
)
from ..core.report import fmt_pct, fmt_spec
from . import table1_theory as theory
from .table1_analysis import CALIBRATION_M, ranking_per_valence
from .table1_sampling import FAMILIES
from .table1_theory import NO_CLOSED_FORM, beta, ring_coefficients

if TYPE_CHECKING:  # that module imports this one
    from .table1 import RunConfig


def _cell(r) -> str:
    if getattr(r, "exact", False):
        return f"exact ({r.limit:.1e})"
    if not (r.converges or np.isfinite(r.limit)):
        return "undefined"
    return format_paper_cell(r.constant, r.order) if r.converges else format_paper_cell(r.limit)


def table_markdown(summary: pd.DataFrame, schemes, title: str) -> str:
    lines = [f"### {title}", "", "| n | " + " | ".join(schemes) + " |", "|---" * (len(schemes) + 1) + "|"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {r.scheme: _cell(r) for r in g.itertuples()}
        lines.append(f"| {n} | " + " | ".join(cells.get(s, "") for s in schemes) + " |")
    return "\n".join(lines) + "\n"


def published_markdown(published: dict) -> str:
    cols = list(getattr(published, "columns", None) or dict.fromkeys(s for _, s in published))
    lines = ["### Published (Xu & Xu, Table 1)", "", "| n | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for n in sorted({k[0] for k in published}):
        lines.append(f"| {n} | " + " | ".join(published.get((n, s), {}).get("text", "") for s in cols) + " |")
    return "\n".join(lines) + "\n"


def table_tex(summary: pd.DataFrame, schemes) -> str:
    # Column heads from the registry: eps(n) of the scheme's LaTeX symbol.
    head = {s: r"$\varepsilon(n;\," + curvature.get_scheme(s).latex + ")$" for s in schemes}
    out = [r"\begin{tabular}{c|" + "|".join("c" for _ in schemes) + "}", r"\hline",
           "n & " + " & ".join(head[s] for s in schemes) + r" \\", r"\hline"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {}
        for r in g.itertuples():
            if getattr(r, "exact", False):
                cells[r.scheme] = r"exact"
            elif r.converges:
                p = round(r.order)
                ps = f"{p}" if abs(r.order - p) <= 0.1 else f"{r.order:.2f}"
                cells[r.scheme] = f"${r.constant:.4e}\\eta^{{{ps}}}$"
            else:
                cells[r.scheme] = f"${r.limit:.4e}$"
        out.append(f"{n} & " + " & ".join(cells.get(s, "") for s in schemes) + r" \\")
    out += [r"\hline", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def plot_convergence(ef: pd.DataFrame, path: Path, title: str, published: dict | None = None,
                     truth_scale: dict | None = None) -> None:
    """Mean |error| against eta per valence, every scheme in its registry style
    (:func:`experiments.core.style.scheme_style`), with the paper's cells: a constant as a horizontal line at its
    value, a ``C eta`` cell as the line ``C eta``
    (hollow markers, the scheme's colour).  Errors at rounding level (:func:`experiments.core.fitting.rounding_floor` of
    the scheme's mean |truth|, `truth_scale`) are drawn at the floor with a down-pointing marker, never below it."""
    from ..core.fitting import rounding_floor
    from ..core.plots import mpl, save_figure
    from ..core.style import scheme_style

    plt = mpl()
    vals = sorted(ef.valence.unique())
    ncol = min(4, len(vals))
    nrow = int(np.ceil(len(vals) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol, 3.8 * nrow), squeeze=False, sharex=True)
    handles = {}
    for ax, n in zip(axes.flat, vals):
        sub = ef[ef.valence == n]
        for k, (s, g) in enumerate(sub.groupby("scheme", sort=False)):
            g = g.sort_values("eta")
            st = scheme_style(s)
            y = g.mean_abs_error.to_numpy(dtype=float)
            floor = float(rounding_floor((truth_scale or {}).get(s, 1.0)))
            low = np.isfinite(y) & (y <= floor)
            y = np.where(low, floor, y)
            # identical curves (G2 = G3 = G4) stay visible: each its own marker and dashes, markers staggered
            h, = ax.loglog(g.eta, y, color=st["color"], marker=st["marker"], ls=st["linestyle"], lw=1.2, ms=4,
                           markevery=(k % 3, 3), label=s)
            handles.setdefault(s, h)
            if low.any():
                ax.loglog(g.eta[low], y[low], ls="none", marker="v", ms=8, mfc="none", color=st["color"])
            cell = (published or {}).get((n, s))
            if cell is not None:
                e = g.eta.to_numpy()
                py = cell["value"] * e if cell["eta"] else np.full(e.shape, cell["value"])
                hp, = ax.loglog(e, py, color=st["color"], ls=":", lw=1.6, marker=st["marker"], mfc="none", ms=6,
                                markevery=[len(e) - 1], label=f"paper {s}" + (" (C eta)" if cell["eta"] else ""))
                handles.setdefault(f"paper {s}", hp)
        e = np.sort(sub.eta.unique())
        y0 = np.nanmax(sub.mean_abs_error) if np.isfinite(sub.mean_abs_error).any() else 1.0
        for p, st in ((1, ":"), (2, "--")):
            h, = ax.loglog(e, 0.3 * y0 * (e / e[-1]) ** p, "k" + st, lw=0.8, label=f"slope {p}")
            handles.setdefault(f"slope {p}", h)
        ax.set_title(f"n = {n}", fontsize=11)
        ax.tick_params(labelsize=9)
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes.flat[len(vals):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("eta", fontsize=10)
    for ax in axes[:, 0]:
        ax.set_ylabel("mean |error|", fontsize=10)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=min(8, len(handles)), fontsize=9,
               frameon=False)
    fig.suptitle(title + "; dotted, hollow: the paper's value (a constant, or C eta)", fontsize=12)
    save_figure(fig, path, tight_layout={"rect": (0, 0.06 + 0.03 * (len(handles) // 8), 1, 0.97)})


def _label(name: str) -> str:
    lab = curvature.get_scheme(name).label
    return lab if lab.startswith(name) else f"{name} ({lab})"


def _truth_name(name: str) -> str:
    rec = curvature.get_scheme(name)
    if rec.estimates in ("K", None):
        return str(rec.estimates)
    return (
        rec.estimates
        if rec.signed
        else {"H": "|H|", "k_min": "k_min (H >= 0)", "k_max": "k_max (H >= 0)"}[rec.estimates]
    )


def _theory_cell(r) -> str:
    return fmt_spec(r.theory_limit) if np.isfinite(r.theory_limit) else NO_CLOSED_FORM


def _n4_row_section(area, n4_fits, table2_published) -> list[str]:
    """The n = 4 row: which of its printed differences our mean errors can reproduce, at which level."""
    L = ["## The n = 4 row: unexplained\n"]
    if area is None:
        return L + ["Not determined: G2 and G4_mixed must both be run at n = 4.\n"]
    has5 = "rel_G5_minus_G2" in area
    L.append("Mean errors at n = 4 per level, relative to G2's (G4 = circumcentric Voronoi area, G4_mixed = mixed area "
             "of Meyer et al.), with the default coefficient family, and whether they fall in the range the printed "
             "digits allow:\n")
    cols = ["level", "l1", "eta", "(G4_mixed - G2)/G2"] + (["(G4 - G2)/G2"] if "rel_G4_minus_G2" in area else []) \
        + (["(G5 - G2)/G2"] if has5 else []) + (["fits eps4"] if "in_printed_range" in area else []) \
        + (["fits eps5"] if "in_printed_range5" in area else [])
    L.append("| " + " | ".join(cols) + " |")
    L.append("|" + "---|" * len(cols))
    yn = lambda b: "yes" if b else "no"  # noqa: E731
    for r in area.itertuples():
        cells = [str(r.level), f"{r.l1:.6g}", f"{r.eta:.4g}", f"{r.rel_mixed_minus_G2:+.2e}"]
        if "rel_G4_minus_G2" in area:
            cells.append(f"{r.rel_G4_minus_G2:+.1e}")
        if has5:
            cells.append(f"{r.rel_G5_minus_G2:+.2e}")
        if "in_printed_range" in area:
            cells.append(yn(r.in_printed_range))
        if "in_printed_range5" in area:
            cells.append(yn(r.in_printed_range5))
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    if "lo" not in area.attrs:
        return L
    g4max = float(area["rel_G4_minus_G2"].abs().max()) if "rel_G4_minus_G2" in area else np.nan
    fit4 = area[area.in_printed_range]
    text = (f"The paper prints eps2 = {area.attrs['p2']}, eps4 = {area.attrs['p4']}"
            + (f" and eps5 = {area.attrs['p5']}" if "p5" in area.attrs else "") + " at n = 4. Rounded to the digits "
            f"shown, (eps4 - eps2)/eps2 lies in [{area.attrs['lo']:+.1e}, {area.attrs['hi']:+.1e}]"
            + (f" and (eps5 - eps2)/eps2 in [{area.attrs['lo5']:+.2e}, {area.attrs['hi5']:+.2e}]" if "lo5" in area.attrs
               else "") + ". "
            + (("The circumcentric G4 equals G2 " + ("exactly" if g4max == 0 else f"to {g4max:.0e}")
                + " at every level, so it cannot give the eps4 cell. ") if np.isfinite(g4max) else "")
            + "The mixed-area difference falls in the eps4 range at "
            + (", ".join(f"l1 = {r.l1:.6g}" for r in fit4.itertuples()) if len(fit4) else "no level") + ".")
    if "in_printed_range5" in area:
        fit5 = area[area.in_printed_range5]
        both = area[area.in_printed_range & area.in_printed_range5]
        at4 = fit4["rel_G5_minus_G2"]
        text += (" But the eps5 cell needs G5 above G2 by a relative "
                 f"{area.attrs['lo5']:+.2e} .. {area.attrs['hi5']:+.2e}, and "
                 + (f"at the levels where the mixed area fits eps4 our (eps5 - eps2)/eps2 is {at4.max():+.1e} or "
                    "smaller" if len(fit4) else "")
                 + ("; " if len(fit4) else "")
                 + "G5's difference falls in the eps5 range at "
                 + (", ".join(f"l1 = {r.l1:.6g}" for r in fit5.itertuples()) if len(fit5) else "no level")
                 + f"; both cells at {len(both)} level(s).")
    L.append(text)
    if n4_fits is not None and len(n4_fits):
        labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
        parts = []
        for fam, d in n4_fits.groupby("family", sort=False):
            equal = d["rel4"].abs().max() < 1e-12
            parts.append(f"{labels.get(fam, fam)} (s = {d['scale'].iloc[0]:.3g}): eps4 fits at {int(d.fits4.sum())}, "
                         f"eps5 at {int(d.fits5.sum())}, both at {int(d.fits_both.sum())} of {len(d)} levels"
                         + (f" (here max |(G4_mixed - G2)/G2| = {d['rel4'].abs().max():.1e}: no corner of the ring is "
                            "obtuse, the mixed area is S_p, and eps4 = eps2 meets the printed range only at its "
                            "boundary)" if equal else "")
                         )
        L.append(
            " A scan with twice the levels (l1 = " + f"{n4_fits['l1'].max():.4g} .. {n4_fits['l1'].min():.4g}"
            + f") under the three coefficient families, each calibrated on the n = 4 G2 cell "
            f"({n4_fits.attrs.get('M')} samples per family; n4_row.csv): " + "; ".join(parts) + ".")
        nb = int(n4_fits.fits_both.sum())
        L.append(
            (" No family and no level reproduces both printed differences of the row. " if nb == 0 else
             f" {nb} (family, level) pairs reproduce both printed differences; see n4_scan in the results. ")
            + "We therefore leave the n = 4 row unexplained: a misprint, or a protocol the paper does not state (a "
            "different l1, coefficient distribution or area); in particular it is no evidence that the paper's G4 "
            "used the mixed area.")
    if table2_published is not None:
        L.append(
            f" Table 2 does decide the area: the paper prints eps4 = eps2 to all 4 digits in {table2_published[0]} "
            f"of {table2_published[1]} rows, while on random spheres the mixed-area G4 differs from G2 far beyond "
            "the 4th digit at every N and the circumcentric one not at all (results/table2/comparison.md, 'Which area "
            "the paper's G4 used'): the circumcentric area.")
    L.append("\n")
    return L


def _preasymptotic_section(pre: pd.DataFrame | None, ef: pd.DataFrame, published: dict, family: str) -> list[str]:
    """The distribution-free ratios hold for converged limits: how they move before convergence."""
    if pre is None or not len(pre):
        return []
    L = ["### Before convergence\n"]
    labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
    d57 = pre[(pre.n == 5) & (pre.m == 7)]
    pub = {s: d57[d57.scheme == s]["published"].iloc[0] for s in ("G1", "G2") if len(d57[d57.scheme == s])}
    rows = []
    for (fam, l1), d in d57.groupby(["family", "l1"], sort=False):
        v = d.set_index("scheme")["ours"]
        rows.append((fam, l1, v.get("G1", np.nan), v.get("G2", np.nan)))
    L.append("The ratios above are those of the converged limits; the printed cells may be values at a finite l1 "
             "(the paper does not give its levels), where the ratio still moves. eps(5)/eps(7) per level of the "
             "scan (each family calibrated on the n = 4 G2 cell), printed: "
             + ", ".join(f"{s} {v:.4f}" for s, v in pub.items()) + ":\n")
    fams = list(dict.fromkeys(r[0] for r in rows))
    L.append("| l1 | " + " | ".join(f"G1 {labels.get(f, f)} | G2 {labels.get(f, f)}" for f in fams) + " |")
    L.append("|---|" + "---|---|" * len(fams))
    for l1 in sorted({r[1] for r in rows}, reverse=True):
        cells = []
        for f in fams:
            r = [x for x in rows if x[0] == f and x[1] == l1]
            cells += [f"{r[0][2]:.4f}", f"{r[0][3]:.4f}"] if r else ["", ""]
        L.append(f"| {l1:.6g} | " + " | ".join(cells) + " |")
    sub = ef[(ef.scheme.isin(["G1", "G2"])) & (ef.valence.isin([5, 7]))]
    w = sub.pivot_table(index=["l1", "scheme"], columns="valence", values="mean_abs_error").reset_index()
    w["r"] = w[5] / w[7]
    l64 = w[np.isclose(w["l1"], 1.0 / 64)]
    if len(l64):
        v = l64.set_index("scheme")["r"]
        L.append(f"\nWith the default family ({family}, errors.csv, M = 10^4-sample means) at l1 = 1/64 the 5:7 ratio "
                 "is " + ", ".join(f"{s} {v[s]:.3f}" for s in ("G2", "G1") if s in v)
                 + " (printed " + ", ".join(f"{s} {pub[s]:.3f}" for s in ("G2", "G1") if s in pub) + ").")
    if {"G1", "G2"} <= set(pub):
        miss = [(max(abs(g1 / pub["G1"] - 1), abs(g2 / pub["G2"] - 1)), fam, l1, g1, g2) for fam, l1, g1, g2 in rows]
        best = min(miss)
        L.append(f" The level of the scan where both 5:7 ratios come closest to the printed ones at once: "
                 f"{labels.get(best[1], best[1])}, l1 = {best[2]:.4g}: G1 {best[3]:.3f}, G2 {best[4]:.3f} (worst of "
                 f"the two {best[0]:.0%} off). So the statement that the printed n = 5 column is inconsistent with "
                 "the n = 7 and n = 8 columns holds for converged limits, whatever the distribution. Values at a "
                 "coarse l1 move the ratios by tens of percent and can meet either printed ratio, but in this scan "
                 f"no single level meets both (the closest is {best[0]:.0%} off).")
    L.append("\n")
    return L


def comparison_markdown(summary, ratios, cal, sym_summary, cfg: RunConfig, res, published, *, fam_cal=None, area=None,
                        table2_published=None, n4_fits=None, pre=None, ef=None) -> str:
    L = []
    fam = cfg.coefficients
    L.append("# Table 1: ours vs the paper\n")
    L.append(
        f"Regular vertices (Section 7) on z = f_a(x, y), surface `{res['surface']}`, M = {res['M']} coefficient "
        "vectors "
        f"a ~ {fam.family}(scale {fam.scale}) (the paper does not say how a is drawn), "
        f"l1 = {res['l1'][0]:.6g} ... {res['l1'][-1]:.6g} ({len(res['l1'])} levels). Schemes, each compared with "
        "the truth of what it estimates (registry `Scheme.truth`): "
        + ", ".join(f"{_label(s)} vs {_truth_name(s)}" for s in res["schemes"]) + ". "
        f"'ours' is the mean |error| at the finest level for non-converging cells, "
        f"or C eta^p fitted over the {cfg.fit.n_finest} finest levels for converging ones "
        f"(order >= {cfg.fit.min_order}). 'theory' is the leading-order limit of the mean error from Borrelli "
        "et al.'s "
        f"expansion (n != 4) or Borrelli et al.'s valence-4 result defect/S_p -> K + (k_1 - k_2)^2 sin^2(2 psi)/4 "
        f"(n = 4; psi = angle between the ring's axes and the principal directions), evaluated on the same a's "
        f"(experiments/paper/table1_theory.py); '{NO_CLOSED_FORM}' for a scheme it has no formula for. "
        "'best published' is the paper's best scheme estimating the same quantity at that valence (a converging "
        "'C eta' cell beats any constant); 'vs best' = our finest-level error / ours of that scheme. A cell without a "
        "published number of its own gets the verdict against the paper's schemes estimating the same quantity at "
        "that valence (experiments/core/verdict.py): better than every published scheme there, within the published "
        "range, worse than every one, does not converge where a published scheme does, converges where none does, "
        "or converges as a published scheme does (a 'C eta' constant is not an error: not compared); "
        f"'{exact_text()}' at every level is 'exact', with no order.\n"
    )
    L.append("## Every cell\n")
    L.append(
        "| n | scheme | ours | median | theory | published | ours/paper | best published | vs best | verdict | "
        "theory check | reason |"
    )
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in summary.itertuples():
        best = f"{r.best_published_scheme}: {r.best_published}" if r.best_published_scheme else ""
        L.append(
            f"| {r.valence} | {r.scheme} | {_cell(r)} | {fmt_spec(r.median_limit)} | {_theory_cell(r)} | "
            f"{r.published} | "
            f"{fmt_spec(r.ratio_to_published, '.3f')} | {best} | {fmt_spec(r.ratio_to_best_ours, '.3g')} | "
            f"{r.verdict} | "
            f"{r.theory_check} | {r.reason} |"
        )
    counts = summary[summary.published != ""].verdict.value_counts()
    L.append("\nPublished cells by verdict: " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + ".\n")

    L.append("## Distribution-free ratios (ratios.csv)\n")
    L.append(
        "For n != 4 two schemes have a limit error that is a fixed multiple of one non-negative invariant of the "
        "patch, "
        "so eps(n)/eps(m) does not depend on how a is drawn (experiments/paper/table1_theory.py, `error_law`): "
        "G2 = G3 = G4 -> K + beta(n) (k_M - k_m)^2, beta = B'/S_p' (proof of Theorem 5.2), so "
        "|G2 - K| -> |beta(n)| (k_M - k_m)^2; and G1 -> rho (K + beta (k_M - k_m)^2) with rho = 3/(2(1 + cos theta)), "
        "theta = 2 pi/n, and the identity 8 B'/A(p) = rho - 1 give G1 - K -> (rho - 1)(3H^2 - K)/2, where "
        "3H^2 - K = (3k_1^2 + 2k_1k_2 + 3k_2^2)/4 >= 0. So eps1(n)/eps1(m) = |rho(n) - 1|/|rho(m) - 1| and "
        "eps2(n)/eps2(m) = |beta(n)|/|beta(m)|. G4_mixed equals G4 for n >= 4. At n = 4 (Borrelli et al.) the "
        "errors are "
        "a11^2 (G2, G4, G5) and |2 a20 a02 + a11^2| (G1): ratios with n = 4 depend on the distribution. "
        "beta(n): "
        + ", ".join(f"{beta(n):+.4f}" for n in res["valences"])
        + "; rho(n) - 1: "
        + ", ".join(f"{theory.rho(n) - 1:+.4f}" for n in res["valences"])
        + f" (n = {', '.join(map(str, res['valences']))}). "
        "Rows: every scheme run, every pair of published valences where both of our cells have a constant limit.\n"
    )
    L.append("| scheme | n | m | theory | ours | published | ours vs theory | published vs theory | note |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for q in ratios:
        pv = q["published_vs_theory"]
        pvs = "" if not np.isfinite(pv) else f"{pv:+.1%} ({'agrees' if abs(pv) <= 0.1 else 'disagrees'})"
        th = f"{q['theory']:.4f}" if np.isfinite(q["theory"]) else NO_CLOSED_FORM
        L.append(
            f"| {q['scheme']} | {q['n']} | {q['m']} | {th} | {q['ours']:.4f} | {fmt_spec(q['published'], '.4f')} | "
            f"{fmt_pct(q['ours_vs_theory'])} | {pvs} | {q['theory_note']} |"
        )
    df = [q for q in ratios if np.isfinite(q["theory"])]
    if df:
        worst = max(abs(q["ours_vs_theory"]) for q in df)
        pub = [q for q in df if np.isfinite(q["published"])]
        L.append(f"\nOur measured ratios agree with the closed forms to {worst:.1e} (relative) in all {len(df)} "
                 "distribution-free rows.")
        if pub:
            bad = [q for q in pub if abs(q["published_vs_theory"]) > 0.1]
            L.append(
                f" Of the {len(pub)} published distribution-free ratios, {len(bad)} miss the theory by more than 10 %"
                + (": " + ", ".join(f"{q['scheme']} {q['n']}:{q['m']} {q['published_vs_theory']:+.1%}" for q in bad)
                   if bad else "") +
                ". Whatever the distribution of a, such printed columns cannot all be converged limits of the schemes "
                "they name: for limits, this inconsistency is the one statement about the printed constants that does "
                "not depend on the unknown distribution (values at a finite l1 behave differently: 'Before "
                "convergence').")
        L.append("\n")
    if ef is not None:
        L += _preasymptotic_section(pre, ef, published, cfg.coefficients.family)
    L.append("## Valence 4\n")
    b4 = ring_coefficients(4)
    lim = {(r.valence, r.scheme): r for r in summary.itertuples()}
    L.append(
        "At n = 4 the ring directions are the axes, e_k = (a20, a02, a20, a02) does not contain a11 (Section 6), the "
        "leading defect is (K + (k_1 - k_2)^2 sin^2(2 psi)/4) eta^2 = 4 a20 a02 eta^2 (Borrelli et al.'s valence-4 "
        "result with the axes along x and y: (k_1 - k_2)^2 sin^2(2 psi)/4 = a11^2; the Gauss map gives the same), "
        "S_p' = eta^2, A(p) = 2 eta^2. Summing the definition of G5's A "
        f"with phi_i = i pi/2 gives A -> {b4['A_sum']:.4f} eta^2, not the paper's closed form A' = {b4['A']:.4f} eta^2 "
        "(sum_i cos 2phi_i cos 2phi_(i+1) = -4 instead of (n/2) cos 2theta); hence 2A - S_p -> S_p, S_p - A -> 0 and "
        "G5 -> G2. Limits: G2 = G3 = G4 = G4_mixed = G5 -> 4 a20 a02, error exactly a11^2; G1 -> 6 a20 a02, error "
        "|2 a20 a02 + a11^2|. So the published G2/G4/G5 at n = 4 all measure E[a11^2]:"
    )
    if (4, "G2") in lim:
        L.append(
            f" paper {published.get((4, 'G2'), {}).get('text', '?')}, ours {lim[(4, 'G2')].limit:.4e} "
            f"(sample E[a11^2] = {lim[(4, 'G2')].theory_limit:.4e} for {fam.family}(scale {fam.scale})).\n"
        )
    L += _n4_row_section(area, n4_fits, table2_published)
    L.append("## Calibrations side by side (labelled: CALIBRATED)\n")
    L.append(
        "Every non-converging limit is homogeneous of degree 2 in a, so the scale of the (unknown) distribution "
        "multiplies all of them by one factor s^2, but the shape of the distribution changes their relative sizes "
        "(except the distribution-free ratios above). Each family below is calibrated on the single cell G2, n = 4 "
        "(its limit is exactly E[a11^2], so s^2 = printed / E[a11^2]); every other printed constant is then predicted "
        f"from the leading-order theory on {CALIBRATION_M} draws of that family (the theory agrees with our measured "
        "limits: see 'theory check'). Ratio = prediction / printed.\n"
    )
    if fam_cal is not None and len(fam_cal):
        labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
        fams = [f for f in FAMILIES if f in fam_cal]
        L.append("| n | scheme | printed | " + " | ".join(f"{labels[f]} | ratio" for f in fams) + " |")
        L.append("|---|---|---|" + "---|---|" * len(fams))
        for r in fam_cal.itertuples():
            cells = " | ".join(f"{getattr(r, f):.4e} | {getattr(r, f + '_ratio'):.3f}" for f in fams)
            L.append(f"| {r.n} | {r.scheme} | {r.published:.4e} | {cells} |")
        anchor = fam_cal.attrs["anchor"]
        L.append("")
        L.append("s^2 per family: " + ", ".join(f"{labels[f]}: {fam_cal.attrs['s2'][f]:.4g}" for f in fams) + ".")
        rest = fam_cal[(fam_cal.n != anchor[0])]
        for f in fams:
            rr = rest[f + "_ratio"]
            within = rest[(rr - 1).abs() <= 0.1]
            L.append(f" {labels[f]}: away from n = 4, ratios {rr.min():.2f} .. {rr.max():.2f}; within 10 % at "
                     + (", ".join(f"n = {r.n} {r.scheme}" for r in within.itertuples()) or "no cell") + ".")
        if "ls" in cal:
            L.append(f" The run's own family ({fam.family}) calibrated instead by least squares in log over the "
                     f"distribution-free printed cells (G2, G4 at n = 5, 7, 8): s^2 = {cal['ls']['factor']:.4f}, "
                     f"rms log10 misfit {cal['ls']['rms_log10']:.3f}.")
        L.append(
            "\n\nWhat survives: which distribution the paper used, and hence whether its constants 'reproduce', "
            "cannot be decided from the table: one family matches one valence and misses another (see the ranges "
            "above), so no published column can be singled out as the wrong one. What does not depend on the "
            "distribution is the inconsistency of the printed ratios with the distribution-free theory (previous "
            "sections): the printed constants cannot all be limits of the schemes they are printed for.\n"
        )
    else:
        L.append("Not computed: the published table has no constant G2 cell at n = 4.\n")
    L.append("## Orders and the z -> -z symmetry\n")
    L.append(
        "A pure quadratic patch satisfies ring(-a, l1) = mirror image of ring(a, l1), and ring(a, l1) = l1 ring(l1 "
        "a, 1); "
        "every scheme is invariant under the mirror and scales like 1/length^2 (1/length for H1, whose square is "
        "analytic), "
        "so G(a, l1) = F(l1 a)/l1^2 with F even: the error expansion has only even powers of eta (eta = l1 times an "
        "even "
        "function of l1). Converging cells should show order 2, not the paper's 'eta'. Cubic terms c break the "
        "symmetry: "
        "the term linear in l1 is bilinear in (a, c). To first order it is a sum over the ring of circulant weights "
        "times "
        "e_j c_k; the quadratic form has angular frequencies 0, +-2 and the cubic one +-1, +-3, so only frequency "
        "differences 1, 3, 5 can occur and ring sums of exp(i m theta_k) vanish unless n divides m: a linear term "
        "can survive "
        "only at n = 3 and n = 5. Elsewhere even the cubic surface gives order 2 (for even n also by the symmetry "
        "(x, y) -> (-x, -y), which maps c to -c).\n"
    )
    conv = summary[summary.converges & ~summary.exact.astype(bool)]
    L.append(
        "| n | scheme | order ("
        + res["surface"]
        + ") | C | fit residual |"
        + (" order (" + sym_summary.attrs["surface"] + ") | C |" if sym_summary is not None else "")
    )
    L.append("|---|---|---|---|---|" + ("---|---|" if sym_summary is not None else ""))
    for r in conv.itertuples():
        extra = ""
        if sym_summary is not None:
            o = sym_summary[(sym_summary.valence == r.valence) & (sym_summary.scheme == r.scheme)]
            if len(o):
                o = o.iloc[0]
                extra = f" {o.order:.3f}{'' if o.converges else ' (not converging)'} | {o.constant:.4e} |"
        L.append(f"| {r.valence} | {r.scheme} | {r.order:.3f} | {r.constant:.4e} | {r.fit_residual:.1e} |{extra}")
    orders = conv.order.to_numpy()
    if orders.size:
        L.append(f"\nOn the {res['surface']} surface the {orders.size} converging cells have orders "
                 f"{orders.min():.3f} .. {orders.max():.3f}.")
    if sym_summary is not None:
        sc = sym_summary[sym_summary.converges]
        if len(sc):
            low = sc[sc.order < 1.5]
            L.append(
                f" On the {sym_summary.attrs['surface']} surface (M = {sym_summary.attrs['M']}) the {len(sc)} "
                "converging cells "
                f"have orders {sc.order.min():.3f} .. {sc.order.max():.3f}; order < 1.5 only at: "
                + (", ".join(f"n = {r.valence} {r.scheme} ({r.order:.3f})" for r in low.itertuples()) or "none")
                + "."
            )
    L.append("\n")
    rk = ranking_per_valence(summary)
    if len(rk):
        vcols = [c for c in rk.columns if c.startswith("n=")]
        L.append(f"## Ranking at the finest level (l1 = {res['l1'][-1]:.6g})\n")
        L.append("Every scheme run: mean |error| at the finest level and its rank among the schemes estimating the "
                 "same quantity at that valence (equal errors share a rank); sorted by the mean rank. A converging "
                 "cell's finest-level error is its value at that l1, not a limit.\n")
        L.append("| scheme | estimates | mean rank | " + " | ".join(vcols) + " |")
        L.append("|---|---|---|" + "---|" * len(vcols))
        for d in rk.to_dict("records"):
            L.append(f"| {d['scheme']} | {d['estimates']} | {d['mean_rank']:.2f} | "
                     + " | ".join("" if pd.isna(d[c]) else str(d[c]) for c in vcols) + " |")
        L.append("")
    return "\n".join(L)
