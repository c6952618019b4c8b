"""Table 2 figures: convergence (error against eta, log-log) and the random triangulations (Fig. 3).

matplotlib is imported lazily with the Agg backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ._common import mpl, save_figure
from .table2_report import PUBLISHED_OF

__all__ = ["convergence_plot", "triangulations_plot"]

_COLOURS = {"G1": "tab:red", "G2": "tab:blue", "G3": "tab:cyan", "G4": "tab:purple", "G4_mixed": "tab:orange",
            "G5": "tab:green", "H1": "tab:brown", "k_min": "tab:olive", "k_max": "tab:gray"}
_MARKERS = {"G1": "o", "G2": "s", "G3": "v", "G4": "x", "G4_mixed": "^", "G5": "D", "H1": "P", "k_min": "<",
            "k_max": ">"}


def convergence_plot(summary: pd.DataFrame, published: pd.DataFrame | None, fits: pd.DataFrame,
                     path: str | Path) -> Path:
    """Mean error (bars: [min, max] over trials) against mean eta per scheme, with fitted slopes and the paper's points.

    Parameters
    ----------
    summary : DataFrame
        :func:`experiments.table2_report.summarize`.
    published : DataFrame or None
        The paper's table (hollow markers, dotted).
    fits : DataFrame
        :func:`experiments.table2_report.fit_orders` (slope over all levels in the legend).
    """
    plt = mpl()
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=120)
    order = dict(zip(fits["scheme"], fits["order_all"]))
    shown_paper = set()
    for scheme, d in summary.groupby("scheme", sort=False):
        c = _COLOURS.get(scheme, "k")
        mk = _MARKERS.get(scheme, "o")
        # Bars: [min, max] over the trials (the range the verdict uses; std bars cross zero on a log axis).
        err = np.vstack([d["error_mean"] - d["error_min"], d["error_max"] - d["error_mean"]])
        ax.errorbar(d["eta_mean"], d["error_mean"], yerr=err, color=c, marker=mk, ms=5, lw=1.3, capsize=2,
                    label=f"{scheme}: slope {order.get(scheme, np.nan):.2f}")
        col = PUBLISHED_OF.get(scheme)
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
    ax.set_ylabel("ε = mean |G − 1| over vertices (bars: trial range)")
    ax.set_title("Random triangulations of the unit sphere (Table 2)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    save_figure(fig, path, dpi=None)
    return Path(path)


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
    for _, v, f, e in meshes:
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
