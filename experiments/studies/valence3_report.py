"""The valence-3 study's rendering: ``findings.md`` and the figures from the tables of :mod:`.valence3`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.config import (
    level_values,
)
from ..core.fitting import fit_power_law
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order, md_table
from ..core.schemes import listed

if TYPE_CHECKING:  # that module imports this one
    from .valence3 import Config


def _readings_text(sph: pd.DataFrame, sph_fits: pd.DataFrame, summary: pd.DataFrame) -> str:
    """G5 against G5_cyclic (the two readings of Section 5's phi_{n+1}) at the regular valence-3 ring, if both run."""
    if sph.empty or not {"G5", "G5_cyclic"} <= set(sph.scheme):
        return ""
    reg = sph[(sph.setting == "perturbed") & (sph.delta == 0.0)]
    c = reg[(reg.scheme == "G5_cyclic") & np.isfinite(reg["mean"])].sort_values("eta", ascending=False)
    g5 = reg[reg.scheme == "G5"].sort_values("eta")
    f = sph_fits[(sph_fits.setting == "perturbed") & (sph_fits.delta == 0.0)].set_index("scheme")
    if c.empty or g5.empty or "G5_cyclic" not in f.index:
        return ""
    scaled = (c["mean"] * c["eta"] ** 2).to_numpy()
    lost = reg[(reg.scheme == "G5_cyclic") & (reg.n_undefined == reg.n_rings)]
    out = (f"**The two readings of G5's phi_(n+1).** G5 reads it as phi_n + gamma_1, G5_cyclic as phi_1. At the "
           f"regular valence-3 ring of the unit sphere G5 tends to a wrong finite limit (mean |G5 - 1| = "
           f"{fmt(float(g5['mean'].iloc[0]))} at eta = {fmt(float(g5['eta'].iloc[0]))}), while G5_cyclic diverges: "
           f"mean |G5_cyclic - 1| = {', '.join(fmt(x) for x in c['mean'])} at eta = "
           f"{', '.join(fmt(x) for x in c['eta'])} (fitted order {fmt_order(f.loc['G5_cyclic', 'order'])}, i.e. like "
           f"eta^{fmt_order(f.loc['G5_cyclic', 'order'])}; |G5_cyclic - 1| eta^2 = "
           f"{', '.join(fmt(x) for x in scaled)})")
    if len(lost):
        out += (f", and from eta = {fmt(float(lost['eta'].max()))} its denominator is lost to rounding "
                "(|2A - S_p| <= 1e-9 S_p: NaN)")
    s = summary.set_index(["surface", "scheme"])
    quad = [k for k in s.index if k[1] == "G5_cyclic"]
    if quad:
        out += ("; on the quadratic and cubic patches neither reading converges (limit errors "
                + ", ".join(f"{k[0]}: G5 {fmt(s.loc[(k[0], 'G5'), 'err_finest'])}, G5_cyclic "
                            f"{fmt(s.loc[k, 'err_finest'])}" for k in quad if (k[0], "G5") in s.index) + ")")
    rs = sph_fits[(sph_fits.setting == "random sphere")].set_index("scheme")
    if {"G5", "G5_cyclic"} <= set(rs.index):
        out += (f". At Table 2's irregular valence-3 vertices both converge (median order "
                f"{fmt_order(rs.loc['G5', 'order_median'])} and {fmt_order(rs.loc['G5_cyclic', 'order_median'])})")
    return out + ". The readings agree to leading order wherever 2A - S_p stays away from 0 (n >= 5)."


def _scheme_text(s, name: str, what: str) -> str:
    """``name``'s order and limit error from the summary rows `s` (indexed by scheme), or 'not run'."""
    if name not in s.index:
        return f"{name} ({what}) not run"
    return (f"{name} {'converges' if s.loc[name, 'converges'] else 'does not converge'} (order "
            f"{fmt_order(s.loc[name, 'order'])}, limit error {fmt(s.loc[name, 'err_finest'])})")


def _findings(cfg: Config, summary, lv, amb, kinds, twins, n_fit, schemes) -> str:
    k_schemes = [x for x in schemes if curvature.get_scheme(x).estimates == "K"]
    others = [x for x in schemes if x not in k_schemes and x not in ("H1", "k_min", "k_max")]
    lines = [
        "# Regular vertices of valence 3 (the open problem of Section 6)",
        "",
        f"{cfg.M} random patches per kind (a ~ U(+-{fmt(cfg.coefficients.scale)})"
        + (f", cubic ~ U(+-{fmt(cfg.coefficients.cubic_scale)})" if "cubic" in kinds else "")
        + f"), l1 = {fmt(max(level_values(cfg.levels)))} .. {fmt(min(level_values(cfg.levels)))}, orders on "
          f"the {cfg.fit.n_finest} finest levels "
        f"(fit against eta; 'converges' = order >= {fmt(cfg.fit.min_order)}).",
        "",
    ]
    for kind in kinds:
        s = summary[summary["surface"] == kind].set_index("scheme")
        conv_g = [x for x in k_schemes if s.loc[x, "converges"]]
        h1 = (
            f"H1 converges with order {fmt_order(s.loc['H1', 'order'])}"
            if "H1" in s.index and s.loc["H1", "converges"]
            else _scheme_text(s, "H1", "unsigned H")
        )
        if "k_min" in s.index and "k_max" in s.index:
            kk = (f"k_min/k_max (through G5) "
                  f"{'converge' if s.loc['k_min', 'converges'] and s.loc['k_max', 'converges'] else 'do not converge'} "
                  f"(limit errors {fmt(s.loc['k_min', 'err_finest'])}, {fmt(s.loc['k_max', 'err_finest'])})")
        else:
            kk = "; ".join(_scheme_text(s, x, "through G5") for x in ("k_min", "k_max"))
        g5 = (f"G5 is a 0/0 quotient whose limit is wrong (error {fmt(s.loc['G5', 'err_finest'])}, order "
              f"{fmt_order(s.loc['G5', 'order'])}) rather than a blow-up" if "G5" in s.index
              else "G5 (not run) is a 0/0 quotient")
        lines += [
            f"**{kind} patches.** Gaussian-curvature schemes converging: {', '.join(conv_g) or 'none'}; limit errors "
            + (", ".join(f"{x} {fmt(s.loc[x, 'err_finest'])}" for x in k_schemes) or "none (no scheme of K run)")
            + f" (mean |K| = {fmt(amb['K_true'].abs().mean())} on the ambiguity sample). "
            f"{h1}; {kk}. "
            + ("".join(f"{_scheme_text(s, x, curvature.get_scheme(x).estimates)}; " for x in others))
            + f"G5's denominator: mean |2A - S_p| / S_p falls with order {fmt_order(s.loc['G5_den_over_Sp', 'order'])} "
            f"(to {fmt(s.loc['G5_den_over_Sp', 'err_finest'])}), and so does its numerator / S_p (order "
            f"{fmt_order(s.loc['G5_num_over_Sp', 'order'])}): "
            f"{g5}. The defect sees only H: |G2 - H^2| -> 0 with order {fmt_order(s.loc['G2_vs_H2', 'order'])} "
            f"(error {fmt(s.loc['G2_vs_H2', 'err_finest'])}), and sqrt(defect / 4B'_3) recovers |H| with order "
            f"{fmt_order(s.loc['H_defect', 'order'])}.",
            "",
        ]
    n_amb = int((amb["n_distinct_K"] > 1).sum())
    found = float(amb["true_K_found"].mean())
    cnt = amb["n_distinct_K"].value_counts().sort_index()
    kc = amb[[c for c in amb.columns if c.startswith("K_candidate_")]].to_numpy()
    spread = np.nanmax(kc, axis=1) - np.nanmin(kc, axis=1)
    kt = amb["K_true"].to_numpy()
    is_max = float(np.mean(np.abs(np.nanmax(kc, axis=1) - kt) <= 1e-6 * (1.0 + np.abs(kt))))
    mk = summary[summary["scheme"] == "m_k_error"].set_index("surface")
    lines += [
        "**Can any one-ring scheme work?** To leading order a regular valence-3 ring is (eta, m_1, m_2, m_3) with "
        "m_k = (e_k^2 + e_{k+1}^2)/2 + 2 e_k e_{k+1} (checked: the measured m_k converge to it with order "
        + ", ".join(f"{fmt_order(mk.loc[k, 'order'])} on {k}" for k in kinds)
        + f" patches). Inverting m for {len(amb)} random quadratic patches ({cfg.ambiguity.n_starts} Newton "
          "starts each; "
        f"the true K was among the solutions for {fmt(100 * found)} % of them): {n_amb} patches "
        f"({fmt(100 * n_amb / len(amb))} %) "
        "admit more than one quadratic patch, with different K, giving the same leading-order ring; "
        + "counts of distinct K: "
        + ", ".join(f"{int(k)}: {int(v)}" for k, v in cnt.items())
        + f"; median spread max K - min K = {fmt(np.median(spread))}. The true K is the largest candidate for "
        f"{fmt(100 * is_max)} % of the patches, so not even a selection rule like 'take the largest' recovers it "
        "always. "
        + _twin_text(twins, n_fit)
        + "So, unlike valence 4, the valence-3 ring does depend on the surface beyond H, but only up to a finite "
          "ambiguity: "
        "K is not a function of the leading-order ring geometry, and a convergent scheme would have to separate "
        "candidates "
        "from O(eta^2)-relative corrections of the angles, which cubic terms perturb at O(eta). No linear "
        "combination of the "
        "defect, H1 and the areas can do it (the defect and S_p carry H^2 only, as above). This is evidence, not a "
        "proof, "
        "that no convergent one-ring scheme exists at regular valence-3 vertices.",
        "",
        "## Summary",
        "",
        md_table(summary),
    ]
    return "\n".join(lines)


def _twin_text(twins, n_fit) -> str:
    if twins.empty:
        return ""
    eta = twins["eta"].to_numpy()
    fo = {
        c: fit_power_law(eta, twins[c].to_numpy(), n_fit).order
        for c in ("d_rel_diff", "gamma_diff", "defect_rel_diff", "G2_diff", "G5_diff")
    }
    fin = twins.iloc[int(np.argmin(eta))]
    g5min = twins.iloc[int(np.argmin(twins["G5_diff"].to_numpy()))]
    return (
        f"Built explicitly (each patch against its farthest twin, mean |K - K'| = {fmt(fin['K_diff'])}), the two "
        "regular rings "
        f"at equal eta differ in edge lengths by {fmt(fin['d_rel_diff'])} eta (order {fmt_order(fo['d_rel_diff'])}) "
        "and in corner "
        f"angles by {fmt(fin['gamma_diff'])} rad (order {fmt_order(fo['gamma_diff'])}) at eta = {fmt(fin['eta'])}; "
        "their defects "
        f"differ by a relative {fmt(fin['defect_rel_diff'])} (order {fmt_order(fo['defect_rel_diff'])}), |G2 - G2'| = "
        f"{fmt(fin['G2_diff'])} (order {fmt_order(fo['G2_diff'])}; G1, G3, G4 divide the same defects by areas that "
        "are functions of eta and the d_k, which agree to relative O(eta^4)), "
        f"and |G5 - G5'| falls to {fmt(g5min['G5_diff'])} at eta = {fmt(g5min['eta'])} before round-off in its 0/0 "
        "quotient takes over "
        f"({fmt(fin['G5_diff'])} at the finest level): the schemes give both twins the same limit. "
    )


def _plot(path, lv, amb, kinds, schemes):
    plt = mpl()
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    ax = axes[0]
    styles = {"quadratic": "-", "cubic": "--"}
    cmap = plt.get_cmap("tab10")
    shown = listed(["G1", "G2", "G4_mixed", "G5", "H1", "k_min"], schemes)
    shown += [x for x in schemes if not curvature.get_scheme(x).builtin] + ["G2_vs_H2"]
    for kind in kinds:
        d = lv[lv["surface"] == kind]
        for j, s in enumerate(shown):
            ax.loglog(
                d["eta"],
                d[f"err_{s}"],
                styles[kind],
                color=cmap(j),
                label=(s if s != "G2_vs_H2" else "|G2 - H^2|") if kind == kinds[0] else None,
            )
    ax.set_xlabel("eta")
    ax.set_ylabel("mean |error|")
    ax.set_title("valence 3: errors (solid quadratic, dashed cubic)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1]
    for kind in kinds:
        d = lv[lv["surface"] == kind]
        ax.loglog(
            d["eta"],
            d["G5_den_over_Sp"],
            styles[kind],
            color="C0",
            label="|2A - S_p| / S_p" if kind == kinds[0] else None,
        )
        ax.loglog(
            d["eta"],
            d["G5_num_over_Sp"],
            styles[kind],
            color="C3",
            label="|defect - 2(S_p - A) H1^2| / S_p" if kind == kinds[0] else None,
        )
        if "err_G5" in d.columns:
            ax.loglog(d["eta"], d["err_G5"], styles[kind], color="C2", label="|G5 - K|" if kind == kinds[0] else None)
    ax.set_xlabel("eta")
    ax.set_title("G5 at n = 3: numerator and denominator both -> 0", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[2]
    kc = amb[[c for c in amb.columns if c.startswith("K_candidate_")]].to_numpy()
    kt = np.repeat(amb["K_true"].to_numpy()[:, None], kc.shape[1], axis=1)
    ax.plot(kt.ravel(), kc.ravel(), ".", ms=2, color="0.4", label="K of another patch with the same leading-order ring")
    lim = [np.nanmin(amb["K_true"]), np.nanmax(amb["K_true"])]
    ax.plot(lim, lim, "r-", lw=1, label="true K")
    ax.set_xlabel("true K")
    ax.set_ylabel("K consistent with the ring (leading order)")
    ax.set_title("valence 3: K is not determined by the ring", fontsize=9)
    ax.legend(fontsize=7)
    save_figure(fig, path)


def _plot_sphere(path, table, schemes):
    """Mean |error| against eta on the sphere: G5 (if run, else the first scheme) per perturbation, and at the
    random spheres' valence-3 vertices; right panel: G5's relative denominator."""
    plt = mpl()
    shown = "G5" if "G5" in schemes else schemes[0]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    cmap = plt.get_cmap("viridis")
    pert = table[table.setting == "perturbed"]
    deltas = sorted(pert["delta"].unique())
    for j, d in enumerate(deltas):
        g = pert[(pert.delta == d) & (pert.scheme == shown)].sort_values("eta")
        col = cmap(j / max(len(deltas) - 1, 1))
        axes[0].loglog(g["eta"], g["mean"], "o-", ms=3, color=col, label=f"delta = {d:g}")
        axes[1].loglog(g["eta"], g["G5_den_over_Sp_median"], "o-", ms=3, color=col, label=f"delta = {d:g}")
    for k, st in enumerate(x for x in dict.fromkeys(table["setting"]) if x.startswith("delta = eta^")):
        g = table[(table.setting == st) & (table.scheme == shown)].sort_values("eta")
        ls = ":" if k % 2 else "-."
        axes[0].loglog(g["eta"], g["mean"], ls, color="0.4", label=st)
        axes[1].loglog(g["eta"], g["G5_den_over_Sp_median"], ls, color="0.4", label=st)
    m = table[(table.setting == "random sphere") & (table.scheme == shown)].sort_values("eta")
    if len(m):
        axes[0].loglog(m["eta"], m["mean"], "s--", color="C3", label="random spheres (valence-3 vertices)")
        axes[1].loglog(m["eta"], m["G5_den_over_Sp_median"], "s--", color="C3", label="random spheres")
    axes[0].set_xlabel("eta")
    axes[0].set_ylabel(f"mean |{shown} - 1|")
    axes[0].set_title(f"valence 3 on the unit sphere: {shown}", fontsize=9)
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("eta")
    axes[1].set_ylabel("median |2A - S_p| / S_p")
    axes[1].set_title("G5's relative denominator", fontsize=9)
    axes[1].legend(fontsize=7)
    save_figure(fig, path)
