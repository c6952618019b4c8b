"""The leaderboard's rendering: ``leaderboard.md``, the figures and ``findings.md`` from the tables of
:mod:`.leaderboard`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..core.fitting import orientation_signed, sign_hint
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order
from .leaderboard_tasks import QUANTITIES, STATISTIC, _err

if TYPE_CHECKING:  # that module imports this one
    from .leaderboard import Config


def _cell(r) -> str:
    if r is None or r.n_levels_defined == 0:
        return "n/a"
    e = r.error_mean if r.statistic == "mean" else r.error_median
    if r.exact:
        return f"{fmt(e)} (exact)"
    return f"{fmt(e)} ({fmt_order(r.order)}{'' if r.converges else ', no'})"


def _regular_cell(g: pd.DataFrame) -> str:
    if g.empty or (g.n_levels_defined == 0).all():
        return "n/a"
    c = g[g.converges].assign(n=lambda d: d.case.str[2:].astype(int)).sort_values("n")
    if c.empty:
        return "none"
    return ",".join(f"{n}{'=' if e else ''}" for n, e in zip(c.n, c.exact))


def leaderboard_markdown(summary: pd.DataFrame, speed: pd.DataFrame, names: list, cfg: Config) -> str:
    """One table per quantity (K, H, principal): every scheme's cell per protocol and its time at 10^6 vertices."""
    sp = speed.set_index("scheme")
    protos = list(dict.fromkeys(summary.protocol))
    noise_cases = [c for c in dict.fromkeys(summary[summary.protocol == "noise"].case) if not c.startswith("p=0")]
    lines = ["### Leaderboard: the paper's schemes and the peer libraries on the same work", "",
             "Cells: error at the finest level (fitted order; ', no' = does not converge, order < "
             f"{fmt(cfg.fit.min_order)}; 'exact' = every level within {fmt(cfg.fit.rounding_floor)} x "
             "|truth|, i.e. rounding).  regular: valences n at which the scheme converges ('=': exact, to rounding) "
             "(mean |error| over patches); sphere: mean |error| over vertices at the largest N the scheme ran; "
             "ellipsoid, torus: median |error|; noise: mean |error| on noisy spheres; n/a: undefined everywhere "
             "(see findings.md).  Time: seconds on a 10^6-vertex random sphere (* scaled linearly from a smaller "
             "sphere).", ""]
    for q, ests in QUANTITIES.items():
        sub = summary[summary.estimates.isin(ests)]
        if sub.empty:
            continue
        cols = []
        if "regular" in protos:
            cols.append(("regular", None, "regular: converges at n"))
        for p in ("sphere", "ellipsoid", "torus"):
            if p in protos:
                cols.append((p, "", p))
        for c in noise_cases:
            cols.append(("noise", c, f"noise {c}"))
        head = ["scheme", "library"] + [c[2] for c in cols] + ["time (s)"]
        lines += [f"#### {q}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for s in [n for n in names if n in set(sub.scheme)]:
            g = sub[sub.scheme == s]
            cells = [s, g.library.iloc[0]]
            for p, c, _ in cols:
                if p == "regular":
                    cells.append(_regular_cell(g[g.protocol == "regular"]))
                else:
                    r = g[(g.protocol == p) & (g.case == c)]
                    cells.append(_cell(next(r.itertuples()) if len(r) else None))
            if s in sp.index:
                cells.append(fmt(sp.loc[s, "seconds"]) + ("*" if sp.loc[s, "scaled"] else ""))
            else:
                cells.append("")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


# --- figure ----------------------------------------------------------------------------------------------------------
#: Font sizes of the figures, in points (>= 10 at 100 %: 120 dpi).
FONT = {"title": 12, "label": 11, "tick": 10, "legend": 10}


def _quantities(summary: pd.DataFrame) -> list[str]:
    return [q for q, ests in QUANTITIES.items() if summary.estimates.isin(ests).any()]


def _style_log_axes(ax, title: str, xlabel: str) -> None:
    """The look of one log-log panel: title, labels and tick labels at :data:`FONT` (matplotlib labels minor ticks
    only where a panel spans less than a decade or two), a grid."""
    ax.set_title(title, fontsize=FONT["title"])
    ax.set_xlabel(xlabel, fontsize=FONT["label"])
    ax.tick_params(which="both", labelsize=FONT["tick"])
    ax.grid(True, which="both", alpha=0.25)


def _panels(levels, cfg: Config, protos) -> list[tuple]:
    panels = []
    if "regular" in protos:
        n = cfg.plot.regular_valence
        panels.append(("regular", f"n={n}", f"regular vertex, n = {n} (mean)"))
    for p in ("sphere", "ellipsoid", "torus"):
        if p in protos:
            panels.append((p, "", f"{p} ({STATISTIC[p]})"))
    for c in dict.fromkeys(levels[levels.protocol == "noise"].case):
        if not c.startswith("p=0"):
            panels.append(("noise", c, f"noisy sphere, {c} (mean)"))
    return panels


def _plot_quantity(path, q, levels, summary, names, cfg: Config, protos):
    """``leaderboard_<q>.png``: error against eta, one panel per protocol, every scheme estimating `q`."""
    from ..core.style import scheme_style

    plt = mpl()
    est_of = dict(zip(summary.scheme, summary.estimates))
    members = [n for n in names if est_of.get(n) in QUANTITIES[q]]
    panels = _panels(levels, cfg, protos)
    ncol = min(3, len(panels))
    nrow = -(-len(panels) // ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(5.2 * ncol + 3.2, 4.4 * nrow), squeeze=False)
    handles = {}
    for j, (p, c, title) in enumerate(panels):
        ax = axs.flat[j]
        g0 = levels[(levels.protocol == p) & (levels.case == c)]
        col = f"error_{STATISTIC[p]}"
        for n in members:
            g = g0[g0.scheme == n].sort_values("eta")
            ok = np.isfinite(g[col]) & (g[col] > 0)
            if ok.any():
                (h,) = ax.loglog(g["eta"][ok], g[col][ok], ms=5, lw=1.2, label=n, **scheme_style(n))
                handles.setdefault(n, h)
        _style_log_axes(ax, title, "mean edge length eta")
        if j % ncol == 0:
            ax.set_ylabel(f"|error| of {q}", fontsize=FONT["label"])
    for ax in list(axs.flat)[len(panels):]:
        ax.set_visible(False)
    order = [n for n in members if n in handles]
    fig.legend([handles[n] for n in order], order, loc="center right", fontsize=FONT["legend"], frameon=False,
               ncol=1 if len(order) <= 22 else 2)
    fig.suptitle(f"Leaderboard, {q}: error against mesh size per protocol (fixed style per scheme; peers dashed)",
                 fontsize=FONT["title"] + 1)
    save_figure(fig, path, tight_layout={"rect": (0, 0, 1 - 3.0 / (5.2 * ncol + 3.2), 1)})


def _plot_speed(path, summary, speed, names):
    """``leaderboard_speed.png``: sphere error (largest N each ran) against seconds per 10^6 vertices, per quantity."""
    from ..core.style import scheme_style

    plt = mpl()
    qs = _quantities(summary)
    fig, axs = plt.subplots(1, len(qs), figsize=(6.4 * len(qs), 5.6), squeeze=False)
    spd = speed.set_index("scheme")
    for ax, q in zip(axs.flat, qs):
        sph = summary[(summary.protocol == "sphere") & summary.estimates.isin(QUANTITIES[q])
                      & summary.scheme.isin(names)]
        for r in sph.itertuples():
            if r.scheme in spd.index and np.isfinite(r.error_mean) and r.error_mean > 0:
                st = scheme_style(r.scheme)
                x = spd.loc[r.scheme, "seconds"]
                ax.loglog(x, r.error_mean, marker=st["marker"], color=st["color"], ls="none", ms=7)
                ax.annotate(r.scheme, (x, r.error_mean), fontsize=FONT["tick"], xytext=(4, 2),
                            textcoords="offset points")
        _style_log_axes(ax, f"{q}: sphere error against time", "seconds per 10^6 vertices")
        ax.set_ylabel("mean |error|, largest N run", fontsize=FONT["label"])
    fig.suptitle("Leaderboard: accuracy against speed on random spheres", fontsize=FONT["title"] + 1)
    save_figure(fig, path)


# --- findings --------------------------------------------------------------------------------------------------------
def _best(sub: pd.DataFrame, col: str = None):
    """The row with the smallest finest-level error of its statistic (None if none is finite)."""
    if sub.empty:
        return None
    e = np.where(sub.statistic == "mean", sub.error_mean, sub.error_median)
    e = np.where(np.isfinite(e), e, np.inf)
    if not np.isfinite(e).any() or np.min(e) == np.inf:
        return None
    return sub.iloc[int(np.argmin(e))]


def _order_text(r) -> str:
    """A converging row's order for the prose: ``"exact"`` for a scheme at rounding level (never "nan")."""
    return "exact" if bool(r.exact) else fmt_order(r.order)


def _sign_hints(sub: pd.DataFrame) -> list[str]:
    """One line per signed scheme whose finest error on a protocol is near 2|truth| (fitting.sign_hint)."""
    out = []
    for r in sub.itertuples():
        scale = getattr(r, "truth_scale", 1.0)
        hint = sign_hint(_err(r), scale if np.isfinite(scale) else 1.0, orientation_signed(r.scheme))
        if hint:
            out.append(f"- **{r.scheme}, {r.protocol}{(' ' + r.case) if r.case else ''}**: {hint}.")
    return out


def _findings(cfg: Config, summary, speed, agree, names, protos) -> str:
    sp = speed.set_index("scheme")
    reg = cfg.regular
    lines = [
        "# Leaderboard: which estimator when", "",
        f"{len(names)} schemes ({', '.join(names)}) on the protocols {', '.join(protos)}.  Errors against "
        "Scheme.truth (signed H: library convention, +1 on the outward unit sphere); orders fitted against eta over "
        f"the {cfg.fit.n_finest} finest levels, 'converges' = order >= {fmt(cfg.fit.min_order)}.  "
        f"Slow schemes ({', '.join(s for s in cfg.slow if s in names) or 'none'}) ran on meshes of at most "
        f"{cfg.slow_max_N} vertices.  Every number below is computed from summary.csv, speed.csv and "
        "agreement.csv.", "",
    ]
    # 1. adapters that reproduce a built-in
    if len(agree):
        lines += ["## Adapters that reproduce a built-in", ""]
        tab2 = agree[agree.N <= 5000]
        for s, g in agree.groupby("scheme", sort=False):
            t = tab2[tab2.scheme == s]
            b = g.builtin.iloc[0]
            txt = (f"- **{s} = {b}**: on the Table 2 spheres (N <= 5000, {len(t)} meshes) the largest |difference| "
                   f"over all vertices is {fmt(t.max_abs_diff.max())} (relative {fmt(t.max_rel_diff.max())}); on all "
                   f"{len(g)} spheres up to N = {int(g.N.max())}: {fmt(g.max_abs_diff.max())} (relative "
                   f"{fmt(g.max_rel_diff.max())}).") if len(t) else (
                   f"- **{s} = {b}**: largest |difference| {fmt(g.max_abs_diff.max())} (relative "
                   f"{fmt(g.max_rel_diff.max())}) on {len(g)} spheres.")
            if b == "G4_mixed":
                txt += (f"  The difference times the mixed area stays below {fmt(g.max_diff_times_area.max())} rad: "
                        "the rounding of the angle defect, amplified where a vertex's area is tiny.")
            lines.append(txt)
        lines.append("")
    # 2. per quantity
    for q, ests in QUANTITIES.items():
        sub = summary[summary.estimates.isin(ests)]
        if sub.empty:
            continue
        lines += [f"## {q}", ""]
        if "regular" in protos:
            r = sub[sub.protocol == "regular"]
            conv = {s: sorted(int(c[2:]) for c in g[g.converges].case) for s, g in r.groupby("scheme", sort=False)}
            exact = {s: sorted(int(c[2:]) for c in g[g.exact].case) for s, g in r.groupby("scheme", sort=False)}
            undefined = [s for s, g in r.groupby("scheme", sort=False) if (g.n_levels_defined == 0).all()]
            most = max((len(v) for v in conv.values()), default=0)
            top = [s for s, v in conv.items() if len(v) == most and most > 0]
            n6 = r[r.case == f"n={cfg.plot.regular_valence}"]
            b6 = _best(n6[n6.converges]) if len(n6) else None
            lines.append(
                f"- **Regular vertices** (valences {', '.join(map(str, reg.valences))}, M = {reg.M}, "
                f"a ~ U[-{fmt(reg.coefficients.scale)}, {fmt(reg.coefficients.scale)}]): converging at "
                "the most valences "
                f"({most}): {', '.join(f'{s} (n = ' + ','.join(map(str, conv[s])) + ')' for s in top) or 'none'}."
                + (
                    f" At n = {cfg.plot.regular_valence} the smallest finest-level error among the converging "
                    f"schemes is {b6.scheme}'s ({fmt(_err(b6))}, "
                    + ("exact to rounding" if b6.exact else f"order {fmt_order(b6.order)}")
                    + ")."
                    if b6 is not None
                    else ""
                )
                + (f" Undefined on a lone one-ring (NaN by design): {', '.join(undefined)}." if undefined else "")
                + (
                    " Exact to rounding (every level within "
                    + fmt(cfg.fit.rounding_floor)
                    + " x |truth|): "
                    + "; ".join(f"{s} at n = {','.join(map(str, v))}" for s, v in exact.items() if v)
                    + "."
                    if any(exact.values())
                    else ""
                )
            )
        if "sphere" in protos:
            r = sub[sub.protocol == "sphere"]
            nmin = int(r[r.n_levels_defined > 0]["size"].min()) if (r.n_levels_defined > 0).any() else 0
            lv = r.sort_values("error_mean")
            conv = lv[lv.converges]
            lines.append(
                "- **Random spheres**: converging: "
                f"{', '.join(f'{x.scheme} ({_order_text(x)})' for x in conv.itertuples()) or 'none'}; "
                "not converging: "
                f"{', '.join(f'{x.scheme} ({fmt(x.error_mean)})' for x in lv[~lv.converges].itertuples()) or 'none'}. "
                f"Smallest mean error at the finest N each ran: " + ", ".join(
                    f"{x.scheme} {fmt(x.error_mean)} (N = {x.size})" for x in lv.head(3).itertuples()) + "."
                + (f" (Slow schemes stop at N = {nmin}.)" if nmin and nmin < int(r["size"].max()) else ""))
        for p in ("ellipsoid", "torus"):
            if p in protos:
                r = sub[sub.protocol == p].sort_values("error_median")
                conv = r[r.converges]
                lines.append(
                    f"- **{p.capitalize()}** (irregular, non-umbilic; median |error|): converging pointwise: "
                    f"{', '.join(f'{x.scheme} ({_order_text(x)})' for x in conv.itertuples()) or 'none'}; smallest: "
                    + ", ".join(f"{x.scheme} {fmt(x.error_median)} (N = {x.size})" for x in r.head(3).itertuples())
                    + "; largest: "
                    + ", ".join(f"{x.scheme} {fmt(x.error_median)}" for x in r.tail(2).itertuples())
                    + "."
                )
        if "noise" in protos:
            r = sub[sub.protocol == "noise"]
            parts = []
            for c in dict.fromkeys(r.case):
                if c.startswith("p=0"):
                    continue
                g = r[r.case == c].sort_values("error_mean")
                conv = g[g.converges]
                grow = g[g.order <= -cfg.fit.min_order]
                parts.append(
                    f"{c}: converging {', '.join(conv.scheme) or 'none'}; growing "
                    f"{', '.join(grow.scheme) or 'none'}; smallest {g.scheme.iloc[0]} ({fmt(g.error_mean.iloc[0])})"
                )
            lines.append("- **Noisy spheres**: " + "; ".join(parts) + ".")
        s_rows = sp[sp.index.isin(sub.scheme.unique())]
        if len(s_rows):
            fast = s_rows.sort_values("seconds")
            lines.append(
                "- **Speed** (10^6 vertices): fastest "
                + ", ".join(f"{s} {fmt(t)} s" for s, t in fast.seconds.head(3).items())
                + "; slowest "
                + ", ".join(
                    f"{s} {fmt(t)} s{' (scaled)' if fast.loc[s, 'scaled'] else ''}"
                    for s, t in fast.seconds.tail(2).items()
                )
                + "."
            )
        lines += _sign_hints(sub)
        lines.append("")
        lines += _recommend(q, sub, sp, protos) + [""]
    # 3. undefined values
    und = summary[summary.n_undefined > 0]
    if len(und):
        lines += ["## Undefined values", "",
                  "NaN counts (vertices or patches over all levels): " + "; ".join(
                      f"{r.scheme} {r.protocol}{(' ' + r.case) if r.case else ''}: {r.n_undefined} of {r.n_samples}"
                      for r in und.itertuples()) + ".  Reasons: see the curvature.peers docstring (igl quadric: too "
                  "few neighbours, n <= 4; trimesh balls leave a lone one-ring; MeshLab aborts on valence-4 fans; "
                  "spatial "
                  "neighbourhoods - fixed-fraction balls, MeshLab's scaled methods, APSS - are undefined on the "
                  "batch of "
                  "fans, which overlap at the origin) and "
                  "the built-ins' VertexStatus/RingStatus.", ""]
    scaled = speed[speed.scaled]
    lines += [
        "## Speed",
        "",
        f"Timed on a random sphere of {int(speed.vertices.iloc[0]):,} vertices, one run each (built-ins through "
        "vertex_curvature, which builds the one-rings; peers by calling their function), after a warm-up and a "
        "pilot on "
        f"{int(speed.pilot_vertices.iloc[0]):,} vertices.  "
        + (
            (
                f"Scaled linearly to {int(speed.vertices.iloc[0]):,} vertices from the largest size (of the pilot, "
                "N/10, N/4, N/2) whose time the pilot "
                f"predicts within {fmt(cfg.speed.margin)} x {fmt(cfg.speed.budget_s)} s: "
                + ", ".join(
                    f"{r.scheme} (measured {fmt(r.measured_seconds)} s at {r.measured_vertices:,})"
                    for r in scaled.itertuples()
                )
                + "."
            )
            if len(scaled)
            else "No scheme needed scaling."
        )
        + "  The four igl_quadric schemes are one libigl call, timed once.",
        "",
    ]
    return "\n".join(lines)


def _recommend(q, sub, sp, protos) -> list[str]:
    """'Which estimator when' for one quantity, from the finest-level errors and the times."""
    out = [f"**Which {q} estimator when.**"]
    irregular = [p for p in ("ellipsoid", "torus") if p in protos]
    if irregular:
        g = sub[sub.protocol.isin(irregular)].groupby("scheme").error_median.apply(
            lambda x: float(np.exp(np.mean(np.log(x)))) if np.isfinite(x).all() and (x > 0).all() else np.inf)
        g = g[np.isfinite(g)].sort_values()
        if len(g):
            s = g.index[0]
            t = f", {fmt(sp.loc[s, 'seconds'])} s per 10^6 vertices" if s in sp.index else ""
            out.append(
                f"- General irregular meshes: **{s}** (geometric-mean median error {fmt(g.iloc[0])} over "
                f"{' and '.join(irregular)}{t}); next {', '.join(f'{k} ({fmt(v)})' for k, v in g.iloc[1:3].items())}."
            )
    if "sphere" in protos and len(sp):
        r = sub[(sub.protocol == "sphere") & sub.scheme.isin(sp.index)].copy()
        r = r[np.isfinite(r.error_mean)]
        if len(r):
            r["seconds"] = [sp.loc[s, "seconds"] for s in r.scheme]
            exact = r[r.exact.astype(bool)]
            r = r[~r.exact.astype(bool)]  # exact on the sphere (it may build the sphere in): reported, not ranked
            pareto = [x for x in r.itertuples()
                      if not ((r.error_mean < x.error_mean) & (r.seconds <= x.seconds)).any()
                      and not ((r.error_mean <= x.error_mean) & (r.seconds < x.seconds)).any()]
            pareto.sort(key=lambda x: x.seconds)
            if len(r):
                out.append("- Accuracy against speed on random spheres (no scheme both faster and more accurate): "
                           + ", ".join(f"{x.scheme} ({fmt(x.error_mean)} at N = {x.size}, {fmt(x.seconds)} s)"
                                       for x in pareto) + ".")
            if len(exact):
                out.append("- Exact to rounding on random spheres, so not ranked for accuracy there (a scheme can be "
                           "exact on the sphere alone; judge it on the other protocols): "
                           + ", ".join(f"{x.scheme} ({fmt(x.seconds)} s)" for x in exact.itertuples()) + ".")
    if "regular" in protos:
        r = sub[sub.protocol == "regular"]
        c = (
            r[r.converges]
            .groupby("scheme")
            .agg(n=("case", "size"), err=("error_mean", lambda x: float(np.exp(np.mean(np.log(x))))))
        )
        if len(c):
            c = c.sort_values(["n", "err"], ascending=[False, True])
            out.append(f"- Regular (structured) meshes: **{c.index[0]}** converges at {int(c.n.iloc[0])} of "
                       f"{r.case.nunique()} valences (geometric-mean finest error there {fmt(c.err.iloc[0])})"
                       + (f"; next {', '.join(f'{k} ({int(v.n)}, {fmt(v.err)})' for k, v in c.iloc[1:3].iterrows())}"
                          if len(c) > 1 else "") + ".")
    if "noise" in protos:
        r = sub[(sub.protocol == "noise") & ~sub.case.str.startswith("p=0")]
        for c in dict.fromkeys(r.case):
            g = r[r.case == c].sort_values("error_mean")
            if len(g) and np.isfinite(g.error_mean.iloc[0]):
                out.append(
                    f"- Noisy data ({c}): **{g.scheme.iloc[0]}** has the smallest error ({fmt(g.error_mean.iloc[0])})."
                )
    return out
