"""Helpers shared by the experiments (counterexample, theorem41, cubic, valence3, twomesh,
noise, surfaces, table2).

* polynomial graph surfaces ``z = f(x, y)`` with exact curvature at the origin;
* per-level error tables and power-law fits, number formatting for findings.md;
* the common command line (:func:`run_cli`: ``--config``, ``--out``,
  ``--schemes``, one-line errors, exit status), :class:`Outcome` and its atomic
  writing with ``provenance.json`` (:func:`write_outcome`, :func:`cli`),
  which refuses a run whose results are all NaN/inf;
* lazy matplotlib (:func:`mpl`) and :func:`save_figure`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from .analysis import fit_power_law
from .config import ConfigError, config_overrides, load_config
from .runner import (
    TEMP_MARKER, OutputError, RunError, atomic_output_dir, check_output_dir, check_runner_config, one_line_showwarning,
    write_provenance,
)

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
    "ResultError",
    "check_results",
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
    ``extra``: more provenance fields; ``result_columns``: table name -> the
    columns holding the measured results, checked by :func:`check_results`
    (``None``: the result-like float columns of ``summary.csv``).
    """

    tables: dict
    figures: dict
    findings: str | None
    seeds: object = None
    extra: dict = field(default_factory=dict)
    texts: dict = field(default_factory=dict)
    float_format: str | None = "%.10g"
    result_columns: dict | None = None


class ResultError(RunError):
    """A run produced no finite result (exit status 1; the previous results are kept)."""


#: Default result columns of summary.csv: errors, orders, limits, constants, statistics, scheme values ...
_RESULT_NAME = re.compile(r"err|order|limit|constant|mean|median|max|min|bias|^p\d|^rel_|^G\d|^H\d|^k_(min|max)")
#: ... but not the inputs and references beside them.
_NOT_RESULT = re.compile(r"predicted|exact|published|theory|eta|seed|^n_|count|trials")


def _default_result_columns(tables: dict) -> dict:
    df = tables["summary.csv"]
    floats = [c for c in df.columns if getattr(df[c].dtype, "kind", "") == "f"]
    named = [c for c in floats if _RESULT_NAME.search(str(c)) and not _NOT_RESULT.search(str(c))]
    return {"summary.csv": named or floats}


def check_results(out: Outcome) -> None:
    """Refuse an outcome whose numeric results are all NaN or inf.

    The checked values are ``out.result_columns`` (default: the float columns
    of ``summary.csv`` named like results: errors, orders, limits, constants,
    statistics, scheme values; not the inputs or references such as ``eta``,
    ``published``, ``theory``).  A table without any checked column passes.

    Raises
    ------
    ResultError
        One line naming the tables and columns.
    """
    spec = out.result_columns if out.result_columns is not None else _default_result_columns(out.tables)
    values, named = [], []
    for name, cols in spec.items():
        df = out.tables.get(name)
        if df is None:
            raise ValueError(f"internal: result_columns names {name}, which the experiment did not produce")
        cols = [c for c in (cols if cols is not None else df.columns) if c in df.columns]
        for c in cols:
            v = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
            values.append(v)
            named.append(f"{name}:{c}")
    if not named:
        return
    allv = np.concatenate(values) if values else np.empty(0)
    if allv.size == 0 or np.isfinite(allv).any():
        return
    shown = ", ".join(named[:6]) + (", ..." if len(named) > 6 else "")
    raise ResultError(
        f"no finite result: every value of {shown} is NaN or inf (scales or levels out of floating-point range?)"
    )


#: The experiment being run by :func:`run_cli` (its name is recorded in provenance and checked in --out).
_RUNNING: list = []


@contextlib.contextmanager
def _running(name: str):
    _RUNNING.append(name)
    try:
        yield
    finally:
        _RUNNING.pop()


def write_outcome(
    out: Outcome, folder: Path, cfg: dict, config_path: str | None, t0: float, experiment: str | None = None
) -> None:
    """Write every table, text, figure and findings.md, then ``provenance.json``, into `folder`.

    First :func:`check_results` (all-NaN/inf results: :class:`ResultError`).
    The folder is replaced atomically (:func:`experiments.runner.atomic_output_dir`):
    it must be missing, empty or a previous output of `experiment` (default:
    the experiment :func:`run_cli` is running), and on any error it is left
    untouched.  ``wall_time_s`` in the provenance is measured from `t0` (a
    ``time.perf_counter()`` value); ``files`` lists what was written.
    """
    if "summary.csv" not in out.tables:
        raise ValueError("internal: the experiment produced no summary.csv")
    check_results(out)
    if experiment is None and _RUNNING:
        experiment = _RUNNING[-1]
    with atomic_output_dir(folder, experiment) as tmp:
        for name, df in out.tables.items():
            df.to_csv(tmp / name, index=False, float_format=out.float_format)
        for name, text in out.texts.items():
            (tmp / name).write_text(text)
        for name, plot in out.figures.items():
            plot(tmp / name)
        if out.findings is not None:
            (tmp / "findings.md").write_text(out.findings.rstrip() + "\n")
        files = [p.name for p in tmp.iterdir() if p.name != TEMP_MARKER] + ["provenance.json"]
        write_provenance(
            tmp, cfg, config_path=config_path, seeds=out.seeds, wall_time_s=round(time.perf_counter() - t0, 3),
            written_by=experiment, files=files, **out.extra,
        )


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _quiet_broken_pipe() -> None:
    """stdout's reader went away: point stdout at /dev/null so that the final flush cannot complain."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


@contextlib.contextmanager
def _one_line_warnings(prog: str):
    """Within the block, a Python warning is one line on stderr (``<prog>: warning: <Category>: <message>``),
    each message once, and only the first of numpy's floating-point warnings ("overflow encountered in ...")."""
    import warnings

    previous = warnings.showwarning
    warnings.showwarning = one_line_showwarning(prog)
    try:
        yield
    finally:
        warnings.showwarning = previous


class _OneLineParser(argparse.ArgumentParser):
    """argparse with its usage errors as one line (exit status 2), like every other error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


class _Terminated(BaseException):
    """SIGTERM (``kill``, ``timeout``) raised in the main thread, so that temp folders and workers are cleaned up."""


def _raise_terminated(signum, frame):
    raise _Terminated


@contextlib.contextmanager
def _sigterm_raises():
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _default_ctrl_c() -> None:
    """Ctrl-C raises KeyboardInterrupt again (an import-time guard may have replaced the handler; an
    inherited SIG_IGN, as in a background job, is kept)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


#: Exit status when stdout's reader went away (128 + SIGPIPE, as a shell reports a tool killed by it).
EXIT_BROKEN_PIPE = 141
#: Exit status after Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM (128 + SIGTERM).
EXIT_TERMINATED = 143


def run_cli(name: str, work: Callable[[str, str, float], object], argv=None, description: str = "") -> int:
    """``python -m experiments.<name> [--config C] [--out O] [--schemes NAME ...]``; returns the exit status.

    ``work(config_path, out, t0)`` loads the config and writes the results
    folder (``t0``: ``time.perf_counter()`` at the start).  Before it runs,
    ``--out`` is checked (:func:`experiments.runner.check_output_dir`).
    ``--schemes`` replaces the config file's ``schemes`` key before validation
    (:func:`experiments.config.config_overrides`); an experiment without that
    key says so.  No traceback reaches the user: a ``ValueError``
    (:class:`ConfigError`, :class:`OutputError` included) is one line on
    stderr and exit status 2 (the output folder is then left untouched); a
    failed run (:class:`ResultError`, an unreachable scheduler, an ``OSError``,
    memory, any other error) one line and exit status 1; Ctrl-C one line and
    130, SIGTERM one line and 143 (temp folder and workers cleaned up in both
    cases); a broken stdout pipe exits quietly with 141; a Python warning is one
    line (``<prog>: warning: <Category>: <message>``).  Set the environment
    variable ``CURVATURE_TRACEBACK=1`` to get the traceback of an unexpected
    error instead.  Success prints one line on stdout.
    """
    parser = _OneLineParser(prog=f"python -m experiments.{name}", description=description)
    parser.add_argument("--config", default=f"configs/{name}.yaml", help="strict YAML config (default: %(default)s)")
    parser.add_argument(
        "--out", default=f"results/{name}",
        help="results folder: new, empty, or a previous output of this experiment; replaced atomically (default: %(default)s)",
    )
    parser.add_argument(
        "--schemes", nargs="+", metavar="NAME",
        help="schemes to run, replacing the config's schemes list (checked like the config)",
    )
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    prog = f"experiments.{name}"
    _default_ctrl_c()

    def fail(msg: str, code: int) -> int:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: error: {msg}", file=sys.stderr, flush=True)
        return code

    try:
        check_output_dir(args.out, name)
        overrides = {"schemes": list(args.schemes)} if args.schemes else {}
        with _sigterm_raises(), _running(name), _one_line_warnings(prog), config_overrides(args.config, overrides):
            work(args.config, args.out, t0)
        print(f"{prog}: wrote {args.out} in {time.perf_counter() - t0:.1f} s", flush=True)
    except KeyboardInterrupt:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: interrupted; {args.out} left as it was", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    except _Terminated:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: terminated; {args.out} left as it was", file=sys.stderr, flush=True)
        return EXIT_TERMINATED
    except BrokenPipeError:
        _quiet_broken_pipe()
        return EXIT_BROKEN_PIPE
    except ValueError as exc:  # ConfigError, OutputError
        return fail(_one_line(exc), 2)
    except RunError as exc:  # ResultError, unreachable scheduler
        return fail(_one_line(exc), 1)
    except MemoryError:
        return fail("out of memory (reduce the sizes in the config)", 1)
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        return fail(f"{where}{exc.strerror or _one_line(exc)}", 1)
    except Exception as exc:  # a bug: still one line, the traceback on request
        if os.environ.get("CURVATURE_TRACEBACK"):
            raise
        return fail(f"internal error: {type(exc).__name__}: {_one_line(exc)} (CURVATURE_TRACEBACK=1 shows the traceback)", 1)
    return 0


def cli(name: str, schema: dict, compute: Callable[[dict], Outcome], argv=None) -> int:
    """:func:`run_cli` for an experiment given as ``compute(cfg) -> Outcome`` and its config schema."""

    def work(config_path: str, out: str, t0: float) -> None:
        cfg = load_config(config_path, schema)
        if "backend" in cfg:
            check_runner_config(cfg, str(config_path))
        write_outcome(compute(cfg), Path(out), cfg, str(config_path), t0, experiment=name)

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
