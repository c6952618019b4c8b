"""Helpers shared by the experiments (counterexample, theorem41, cubic, valence3, twomesh,
noise, surfaces, table2).

* polynomial graph surfaces ``z = f(x, y)`` with exact curvature at the origin;
* per-level error tables and power-law fits, number formatting for findings.md;
* the common command line (:func:`run_cli`: ``--config``, ``--out``, one-line
  errors, exit status), :class:`Outcome` and its atomic writing with
  ``provenance.json`` (:func:`write_outcome`, :func:`cli`);
* lazy matplotlib (:func:`mpl`) and :func:`save_figure`.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from .analysis import fit_power_law
from .config import ConfigError, load_config
from .runner import atomic_output_dir, write_provenance

__all__ = [
    "MONOMIALS",
    "graph_heights",
    "graph_curvature",
    "unsigned_principal",
    "fit_rows",
    "fmt",
    "fmt_order",
    "md_table",
    "Outcome",
    "write_outcome",
    "run_cli",
    "cli",
    "mpl",
    "save_figure",
]

#: Exponents ``(i, j)`` of the monomials ``x^i y^j`` of a graph patch, degree 1..4.
MONOMIALS = (
    (1, 0), (0, 1),
    (2, 0), (1, 1), (0, 2),
    (3, 0), (2, 1), (1, 2), (0, 3),
    (4, 0), (3, 1), (2, 2), (1, 3), (0, 4),
)  # fmt: skip
_IDX = {m: k for k, m in enumerate(MONOMIALS)}


def graph_heights(coeffs: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``f(x, y) = sum_k coeffs[:, k] x^i y^j`` over :data:`MONOMIALS` (``f(0, 0) = 0``).

    Parameters
    ----------
    coeffs : (M, 14) float ndarray
    x, y : (M, n) float ndarray

    Returns
    -------
    (M, n) float ndarray
    """
    z = np.zeros_like(x)
    for k, (i, j) in enumerate(MONOMIALS):
        z = z + coeffs[:, k : k + 1] * x**i * y**j
    return z


def graph_curvature(coeffs: np.ndarray) -> dict:
    """Exact Gaussian and (signed) mean curvature of ``z = f(x, y)`` at the origin.

    ``K = (f_xx f_yy - f_xy^2) / (1 + f_x^2 + f_y^2)^2`` and
    ``H = ((1 + f_y^2) f_xx - 2 f_x f_y f_xy + (1 + f_x^2) f_yy) / (2 (1 + f_x^2 + f_y^2)^{3/2})``.

    Parameters
    ----------
    coeffs : (M, 14) float ndarray, columns as :data:`MONOMIALS`

    Returns
    -------
    dict with ``"K"``, ``"H"``, ``"k_min"``, ``"k_max"`` : (M,) float ndarrays
    """
    fx, fy = coeffs[:, _IDX[1, 0]], coeffs[:, _IDX[0, 1]]
    fxx, fxy, fyy = 2.0 * coeffs[:, _IDX[2, 0]], coeffs[:, _IDX[1, 1]], 2.0 * coeffs[:, _IDX[0, 2]]
    w = 1.0 + fx * fx + fy * fy
    k = (fxx * fyy - fxy * fxy) / (w * w)
    h = ((1.0 + fy * fy) * fxx - 2.0 * fx * fy * fxy + (1.0 + fx * fx) * fyy) / (2.0 * w**1.5)
    root = np.sqrt(np.maximum(h * h - k, 0.0))
    return {"K": k, "H": h, "k_min": h - root, "k_max": h + root}


def unsigned_principal(h: np.ndarray, k_min: np.ndarray, k_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal curvatures re-oriented so that the mean curvature is >= 0 (as ``H1`` is).

    If ``h < 0`` the normal is flipped: ``(k_min, k_max) -> (-k_max, -k_min)``.
    """
    neg = h < 0.0
    return np.where(neg, -k_max, k_min), np.where(neg, -k_min, k_max)


def fit_rows(eta: np.ndarray, errs: dict, n_finest: int | None, min_order: float) -> list[dict]:
    """One row per scheme: power-law fit of ``err(eta)`` plus the finest-level error.

    Parameters
    ----------
    eta : (L,) float ndarray
        Mesh size per level.
    errs : dict of str to (L,) float ndarray
        Mean absolute error per level and scheme.
    n_finest : int or None
        Levels used by the fit (the finest ones).
    min_order : float
        ``converges`` is ``order >= min_order``.
    """
    finest = int(np.argmin(eta))
    rows = []
    for s, e in errs.items():
        fit = fit_power_law(eta, e, n_finest)
        rows.append(
            {
                "scheme": s,
                "converges": bool(np.isfinite(fit.order) and fit.order >= min_order),
                "order": fit.order,
                "constant": fit.constant,
                "residual": fit.residual,
                "n_points": fit.n_points,
                "err_finest": float(e[finest]),
                "err_coarsest": float(e[int(np.argmax(eta))]),
            }
        )
    return rows


def fmt(x, digits: int = 3) -> str:
    """A number for findings.md: ``digits`` significant digits, ``nan`` spelled out."""
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if not np.isfinite(x):
        return "nan" if np.isnan(x) else ("inf" if x > 0 else "-inf")
    if x != 0.0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def fmt_order(x) -> str:
    """An observed order for findings.md: two decimals."""
    x = float(x)
    return f"{x:.2f}" if np.isfinite(x) else "nan"


def md_table(df: pd.DataFrame, digits: int = 3) -> str:
    """A pipe table of `df` with every number through :func:`fmt`."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [fmt(v, digits) if isinstance(v, (float, int, np.floating, np.integer, bool, np.bool_)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


@dataclass
class Outcome:
    """What an experiment hands to :func:`write_outcome` (via :func:`cli`).

    ``tables``: file name -> DataFrame (``summary.csv`` must be one), written
    with ``float_format`` (``None``: pandas' shortest round-trip repr);
    ``figures``: file name -> ``plot(path)``; ``findings``: the Markdown text of
    ``findings.md`` (None: no such file); ``texts``: more text files, name ->
    content, written as they are; ``seeds``: recorded in provenance;
    ``extra``: more provenance fields.
    """

    tables: dict
    figures: dict
    findings: str | None
    seeds: object = None
    extra: dict = field(default_factory=dict)
    texts: dict = field(default_factory=dict)
    float_format: str | None = "%.10g"


def write_outcome(out: Outcome, folder: Path, cfg: dict, config_path: str | None, t0: float) -> None:
    """Write every table, text, figure and findings.md, then ``provenance.json``, into `folder`.

    The folder is replaced atomically (:func:`experiments.runner.atomic_output_dir`):
    on any error it is left untouched.  ``wall_time_s`` in the provenance is
    measured from `t0` (a ``time.perf_counter()`` value).
    """
    if "summary.csv" not in out.tables:
        raise ValueError("internal: the experiment produced no summary.csv")
    with atomic_output_dir(folder) as tmp:
        for name, df in out.tables.items():
            df.to_csv(tmp / name, index=False, float_format=out.float_format)
        for name, text in out.texts.items():
            (tmp / name).write_text(text)
        for name, plot in out.figures.items():
            plot(tmp / name)
        if out.findings is not None:
            (tmp / "findings.md").write_text(out.findings.rstrip() + "\n")
        write_provenance(
            tmp, cfg, config_path=config_path, seeds=out.seeds, wall_time_s=round(time.perf_counter() - t0, 3), **out.extra
        )


def run_cli(name: str, work: Callable[[str, str, float], object], argv=None, description: str = "") -> int:
    """``python -m experiments.<name> [--config C] [--out O]``; returns the exit status.

    ``work(config_path, out, t0)`` loads the config and writes the results
    folder (``t0``: ``time.perf_counter()`` at the start).  A ``ValueError``
    (:class:`ConfigError` included) is printed as one line on stderr and gives
    exit status 2 (the output folder is then left untouched); success prints
    one line on stdout.
    """
    parser = argparse.ArgumentParser(prog=f"python -m experiments.{name}", description=description)
    parser.add_argument("--config", default=f"configs/{name}.yaml", help="strict YAML config (default: %(default)s)")
    parser.add_argument("--out", default=f"results/{name}", help="results folder, replaced atomically (default: %(default)s)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    try:
        work(args.config, args.out, t0)
    except ValueError as exc:  # ConfigError is a ValueError
        msg = " ".join(str(exc).split())
        print(f"experiments.{name}: error: {msg}", file=sys.stderr)
        return 2
    print(f"experiments.{name}: wrote {args.out} in {time.perf_counter() - t0:.1f} s")
    return 0


def cli(name: str, schema: dict, compute: Callable[[dict], Outcome], argv=None) -> int:
    """:func:`run_cli` for an experiment given as ``compute(cfg) -> Outcome`` and its config schema."""

    def work(config_path: str, out: str, t0: float) -> None:
        cfg = load_config(config_path, schema)
        write_outcome(compute(cfg), Path(out), cfg, str(config_path), t0)

    return run_cli(name, work, argv, description=(compute.__doc__ or "").split("\n")[0])


def mpl():
    """matplotlib.pyplot with the Agg backend (imported lazily)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, *, tight_layout: bool | dict = True, dpi: float | None = 120, **savefig) -> None:
    """``fig.tight_layout()`` (False: skip; a dict: its arguments), ``fig.savefig(path, dpi=dpi, **savefig)``
    (``dpi=None``: matplotlib's ``savefig.dpi``), then close `fig`."""
    if tight_layout is not False:
        fig.tight_layout(**(tight_layout if isinstance(tight_layout, dict) else {}))
    if dpi is not None:
        savefig["dpi"] = dpi
    fig.savefig(path, **savefig)
    mpl().close(fig)
