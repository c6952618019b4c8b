"""Table 2 figures: convergence (error against eta, log-log), the heavy tail of the per-vertex
errors, and the random triangulations (Fig. 3).

matplotlib is imported lazily with the Agg backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.fitting import rounding_floor
from ..core.plots import mpl, save_figure
from ..core.style import scheme_style
from .table2_analysis import published_of

__all__ = ["convergence_plot", "heavy_tail_plot", "triangulations_plot"]



def convergence_plot(summary: pd.DataFrame, published: pd.DataFrame | None, fits: pd.DataFrame,
                     path: str | Path) -> Path:
    """Mean error (bars: [min, max] over trials) against mean eta per scheme, with fitted slopes and the paper's points.

    Parameters
    ----------
    summary : DataFrame
        :func:`experiments.paper.table2_analysis.summarize`.
    published : DataFrame or None
        The paper's table (hollow markers, dotted).
    fits : DataFrame
        :func:`experiments.paper.table2_analysis.fit_orders` (slope over all levels in the legend).
    """
    plt = mpl()
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=120)
    order = dict(zip(fits["scheme"], fits["order_all"]))
    shown_paper = set()
    exact_of = dict(zip(fits["scheme"], fits["exact"])) if "exact" in fits else {}
    floor = float(rounding_floor(1.0))  # truth 1 on the unit sphere
    for scheme, d in summary.groupby("scheme", sort=False):
        st = scheme_style(scheme)
        c, mk = st["color"], st["marker"]
        y = d["error_mean"].to_numpy(dtype=float)
        low = np.isfinite(y) & (y <= floor)
        if low.all() and low.any():  # exact to rounding: drawn at the floor, marked, never squashing the axis
            ax.plot(d["eta_mean"], np.full(len(d), floor), color=c, marker="v", mfc="none", ms=8, ls=st["linestyle"],
                    lw=1.0, label=f"{scheme}: exact (error <= {floor:.1e}, drawn at it)")
            continue
        # Bars: the central 95 % of single trials (std bars cross zero on a log axis).
        err = np.vstack([d["error_mean"] - d["trial_low"], d["trial_high"] - d["error_mean"]]).clip(min=0.0)
        slope = "exact" if exact_of.get(scheme) else f"{order.get(scheme, np.nan):.2f}"
        ax.errorbar(d["eta_mean"], np.where(low, floor, y), yerr=err, color=c, marker=mk, ls=st["linestyle"], ms=5,
                    lw=1.3, capsize=2, label=f"{scheme}: slope {slope}")
        col = published_of(published, scheme)
        if published is not None and col is not None and col not in shown_paper:
            shown_paper.add(col)
            ax.plot(published["eta"], published[col], ls=":", color=c, marker=mk, mfc="none", ms=7, lw=1,
                    label=f"paper {col}")
    eta = summary["eta_mean"].to_numpy()
    if eta.size:
        x = np.geomspace(eta.min(), eta.max(), 20)
        yref = np.nanmedian(summary["error_mean"].to_numpy())
        for p, ls in ((1, "--"), (2, "-.")):
            ax.plot(x, yref * (x / x[-1]) ** p, color="0.6", ls=ls, lw=0.8, label=f"η^{p}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("η (mean edge length)")
    ax.set_ylabel("ε = mean |G − 1| over vertices (bars: central 95 % of trials)")
    ax.set_title("Random triangulations of the unit sphere (Table 2)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    save_figure(fig, path, dpi=None)
    return Path(path)


def heavy_tail_plot(pooled: dict, scheme: str, fraction: float, path: str | Path, reference: str | None = None,
                    published=None, summary: pd.DataFrame | None = None) -> Path:
    """The per-vertex distribution of ``|scheme - 1|``: survival function (log-log) and eps with the worst removed.

    Parameters
    ----------
    pooled : dict
        :func:`experiments.paper.table2_analysis.pool_vertex_errors`.
    scheme : str
        The scheme shown (G5 by default in the experiment).
    fraction : float
        Share of worst vertices removed in the right panel.
    reference : str, optional
        A second scheme drawn at the largest N for contrast (dashed).
    published : DataFrame, optional
        The paper's values of `scheme` in the right panel.
    summary : DataFrame, optional
        :func:`experiments.paper.table2_analysis.summarize`: the median trial of `scheme` (with the
        distribution-free interval of the median) in the right panel, the statistic its verdicts use.
    """
    plt = mpl()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.5, 4.6), dpi=120)
    ns = sorted(pooled)
    cmap = plt.get_cmap("viridis")
    xs_all = []
    for i, n in enumerate(ns):
        e = pooled[n]["errors"].get(scheme)
        if e is None:
            continue
        x = np.sort(e[np.isfinite(e) & (e > 0)])
        if not x.size:
            continue
        i_s = _log_spaced(x.size)
        sf = 1.0 - i_s / x.size  # P(error >= x_i)
        ax.loglog(
            x[i_s], sf, color=cmap(i / max(1, len(ns) - 1)), lw=1.2, label=f"{scheme}, N = {n} ({x.size} vertices)"
        )
        xs_all.append(x)
    if reference is not None and ns and reference in pooled[ns[-1]]["errors"]:
        e = pooled[ns[-1]]["errors"][reference]
        x = np.sort(e[np.isfinite(e) & (e > 0)])
        if x.size:
            i_s = _log_spaced(x.size)
            ax.loglog(x[i_s], 1.0 - i_s / x.size, "k--", lw=1, label=f"{reference}, N = {ns[-1]}")
    if xs_all:
        x = xs_all[-1]
        x0 = np.quantile(x, 0.9)
        xx = np.geomspace(x0, x[-1], 10)
        ax.loglog(xx, 0.1 * x0 / xx, color="tab:red", ls=":", lw=1.5, label="∝ 1/x")
    ax.axhline(fraction, color="0.5", lw=0.8, ls="-.")
    ax.text(ax.get_xlim()[0] if xs_all else 1e-6, fraction * 1.15, f" worst {fraction:.1%}", fontsize=7, color="0.4")
    ax.set_xlabel(f"|{scheme} − 1| at a vertex")
    ax.set_ylabel("P(error ≥ x) over the pooled vertices")
    ax.set_title("Per-vertex error: survival function")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    full, trimmed, nn = [], [], []
    for n in ns:
        e = pooled[n]["errors"].get(scheme)
        if e is None:
            continue
        x = np.sort(e[np.isfinite(e)])
        k = int(np.ceil(fraction * x.size))
        if x.size > k:
            nn.append(n)
            full.append(x.mean())
            trimmed.append(x[:-k].mean())
    bx.loglog(nn, full, "o-", color="tab:green", label=f"ε ({scheme}), all vertices")
    bx.loglog(nn, trimmed, "s--", color="tab:blue", label=f"ε ({scheme}), worst {fraction:.1%} removed")
    if summary is not None and "median_trial" in summary:
        d = summary[summary["scheme"] == scheme].sort_values("N")
        if len(d):
            yerr = np.vstack([d["median_trial"] - d["median_ci_low"], d["median_ci_high"] - d["median_trial"]])
            bx.errorbar(d["N"], d["median_trial"], yerr=np.nan_to_num(yerr.clip(min=0.0)), fmt="^-", ms=5,
                        color="tab:purple", capsize=2, label=f"ε ({scheme}), median trial (95 % interval)")
    col = published_of(published, scheme)
    if col is not None:
        bx.loglog(published.index, published[col], "D:", mfc="none", color="k", label=f"paper {col}")
    bx.set_xlabel("N")
    bx.set_ylabel("ε (pooled over trials; median trial)")
    bx.set_title(f"ε with and without the worst {fraction:.1%}; the median trial")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize=7, loc="upper right")
    save_figure(fig, path, dpi=None)
    return Path(path)


def _log_spaced(m: int, k: int = 1500) -> np.ndarray:
    """About `k` sorted indices into ``0 .. m-1``, dense towards the top (the tail of a sorted sample)."""
    top = np.unique(np.round(np.geomspace(1, m, k)).astype(np.int64))
    return np.unique(m - top)


def triangulations_plot(meshes, scheme: str, path: str | Path) -> Path:
    """The paper's Fig. 3: one random triangulation per N, faces coloured by the vertex error of `scheme`.

    Parameters
    ----------
    meshes : list of (N, vertices, faces, err)
        ``vertices (N, 3)``, ``faces (F, 3)``, ``err (N,)`` = ``|scheme - 1|`` per
        vertex (NaN where undefined).  A face gets the mean of its vertices' errors.
    scheme : str
        For the colour-bar label.
    """
    plt = mpl()
    from matplotlib.colors import LogNorm
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    k = len(meshes)
    fig = plt.figure(figsize=(3.0 * k + 1.0, 3.4), dpi=120)
    face_err = []
    for _, _v, f, e in meshes:
        with np.errstate(invalid="ignore"):
            face_err.append(np.nanmean(e[f], axis=1))
    allv = np.concatenate(face_err)
    allv = allv[np.isfinite(allv) & (allv > 0)]
    lo, hi = (np.percentile(allv, 1), allv.max()) if allv.size else (1e-6, 1.0)
    norm = LogNorm(vmin=max(lo, hi * 1e-6), vmax=hi)
    cmap = plt.get_cmap("viridis")
    for i, ((n, v, f, _), fe) in enumerate(zip(meshes, face_err)):
        ax = fig.add_subplot(1, k, i + 1, projection="3d")
        # Only the front hemisphere is visible; drawing it alone avoids depth-sorting artefacts.
        view = np.array([1.0, -1.0, 0.7])
        view /= np.linalg.norm(view)
        front = (v[f].mean(axis=1) @ view) > -0.05
        colours = cmap(norm(np.clip(np.nan_to_num(fe[front], nan=hi), norm.vmin, norm.vmax)))
        lw = 0.3 if n <= 500 else 0.1
        poly = Poly3DCollection(v[f[front]], facecolors=colours, edgecolors="k", linewidths=lw)
        ax.add_collection3d(poly)
        ax.set_xlim(-1, 1)
        ax.set_ylim(-1, 1)
        ax.set_zlim(-1, 1)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=np.degrees(np.arcsin(view[2])), azim=np.degrees(np.arctan2(view[1], view[0])))
        ax.set_axis_off()
        ax.set_title(f"N = {n}", fontsize=10)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cax = fig.add_axes([0.93, 0.15, 0.012, 0.7])
    fig.colorbar(sm, cax=cax, label=f"|{scheme} − 1| (face mean of vertices)")
    fig.suptitle("Random triangulations of the unit sphere (paper's Fig. 3), one trial per N", fontsize=10)
    fig.subplots_adjust(left=0.01, right=0.91, top=0.85, bottom=0.02, wspace=0.02)
    save_figure(fig, path, tight_layout=False, dpi=None)
    return Path(path)
