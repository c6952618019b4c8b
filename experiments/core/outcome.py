"""The experiment protocol's output side: :class:`Outcome` (what ``compute(config)`` returns), its
atomic writing with ``provenance.json`` (:func:`write_outcome`, which refuses a run whose results
are all NaN/inf: :func:`check_results`), and the one command line of every experiment
(:func:`run_cli`: ``--config``, ``--out``, ``--schemes``, one-line errors, exit status; :func:`cli`
for an experiment given as its config model and ``compute``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import linecache
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from curvature._exit import is_entry_point, leaving
from curvature._stdout import (  # shared with the library's CLI
    StdoutError,
    print_parser_message,
    quiet_stdout,
    require_stdout,
    writing_stdout,
)
from curvature.schemes import scheme_spec_problem

from .config import ConfigError, Model, config_overrides, load_model
from .outputs import TEMP_MARKER, OutputError, atomic_output_dir, check_output_dir, experiment_module, write_provenance
from .runner import RunError, one_line_showwarning

__all__ = [
    "Outcome",
    "ResultError",
    "check_results",
    "write_outcome",
    "run_cli",
    "cli",
]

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
    (``None``: the result-like float columns of ``summary.csv``); ``stdout``: printed after writing.
    """

    tables: dict
    figures: dict
    findings: str | None
    seeds: object = None
    extra: dict = field(default_factory=dict)
    texts: dict = field(default_factory=dict)
    float_format: str | None = "%.10g"
    result_columns: dict | None = None
    stdout: str = ""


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
    """Refuse an outcome whose accuracy results are all NaN or inf, in all or for one scheme.

    The checked values are ``out.result_columns`` (default: the float columns
    of ``summary.csv`` named like results: errors, orders, limits, constants,
    statistics, scheme values; not the inputs or references such as ``eta``,
    ``published``, ``theory``; an experiment lists only accuracy columns, never
    timings).  A table without any checked column passes.  Then per scheme:
    the rows of each scheme (tables with a ``scheme`` column) and the columns
    named like a registered scheme (wide tables) must hold a finite value
    somewhere; a scheme with none gave no result at all (``--schemes
    bad:as_nan``).

    Raises
    ------
    ResultError
        One line naming the tables and columns, or the scheme.
    """
    from curvature import list_schemes

    spec = out.result_columns if out.result_columns is not None else _default_result_columns(out.tables)
    values, named = [], []
    per_scheme: dict[str, bool] = {}  # scheme -> has a finite accuracy value
    where: dict[str, list] = {}
    registered = set(list_schemes())
    for name, cols in spec.items():
        df = out.tables.get(name)
        if df is None:  # a bug of the experiment, not bad input
            raise RuntimeError(f"result_columns names {name}, which the experiment did not produce")
        cols = [c for c in (cols if cols is not None else df.columns) if c in df.columns]
        if not cols:
            continue
        block = np.column_stack([pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float) for c in cols])
        finite = np.isfinite(block)
        values.append(block.ravel())
        named.extend(f"{name}:{c}" for c in cols)
        if "scheme" in df.columns:
            rows = finite.any(axis=1)
            for s, ok in pd.Series(rows, index=df.index).groupby(df["scheme"].astype(str)).any().items():
                per_scheme[s] = per_scheme.get(s, False) or bool(ok)
                where.setdefault(s, []).append(name)
        for j, c in enumerate(cols):
            if str(c) in registered:
                per_scheme[str(c)] = per_scheme.get(str(c), False) or bool(finite[:, j].any())
                where.setdefault(str(c), []).append(f"{name}:{c}")
    if not named:
        return
    allv = np.concatenate(values) if values else np.empty(0)
    bad = [s for s, ok in per_scheme.items() if not ok]
    if allv.size and not np.isfinite(allv).any():
        shown = ", ".join(named[:6]) + (", ..." if len(named) > 6 else "")
        schemes = f" (scheme {', '.join(map(repr, bad[:6]))}{', ...' if len(bad) > 6 else ''})" if bad else ""
        raise ResultError(
            f"no finite result: every value of {shown} is NaN or inf{schemes} "
            "(scales or levels out of floating-point range?)"
        )
    if bad:
        raise ResultError(f"scheme {bad[0]!r} gave no finite result: every value of it in "
                          f"{', '.join(dict.fromkeys(where[bad[0]]))} is NaN or inf"
                          + (f" (also {', '.join(map(repr, bad[1:4]))}{', ...' if len(bad) > 4 else ''})"
                             if len(bad) > 1 else ""))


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
    out: Outcome, folder: Path, cfg: Model, config_path: str | None, t0: float, experiment: str | None = None
) -> None:
    """Write every table, text, figure and findings.md, then ``provenance.json``, into `folder`.

    First :func:`check_results` (all-NaN/inf results: :class:`ResultError`).
    The folder is replaced atomically (:func:`experiments.core.outputs.atomic_output_dir`):
    it must be missing, empty or a previous output of `experiment` (default:
    the experiment :func:`run_cli` is running), and on any error it is left
    untouched.  ``wall_time_s`` in the provenance is measured from `t0` (a
    ``time.perf_counter()`` value); ``files`` lists what was written; ``config`` is ``cfg.model_dump()`` (the
    config `compute` ran, derived keys included).
    """
    if "summary.csv" not in out.tables:  # a bug of the experiment, not bad input
        raise RuntimeError("the experiment produced no summary.csv")
    check_results(out)
    if experiment is None and _RUNNING:
        experiment = _RUNNING[-1]
    with atomic_output_dir(folder, experiment) as tmp, _naming_failed_writes(folder):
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
            tmp, cfg.model_dump(), config_path=config_path, seeds=out.seeds,
            wall_time_s=round(time.perf_counter() - t0, 3), written_by=experiment, files=files, **out.extra,
        )


@contextlib.contextmanager
def _naming_failed_writes(folder):
    """An ``OSError`` without a file name (a full disk: pandas and matplotlib say only "No space left on device")
    gets `folder`'s, so its one line says where."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        if exc.filename:
            raise
        raise OSError(exc.errno, f"cannot write the results ({exc.strerror or _one_line(exc)})",
                      os.fspath(folder)) from None


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


#: The packages whose ``raise ValueError(...)`` statements check their input: the library and the experiments.
_OUR_PACKAGES = (
    Path(__file__).resolve().parents[1],
    Path(importlib.util.find_spec("curvature").origin).resolve().parent,
)


def raised_to_reject_input(exc: BaseException) -> bool:
    """Whether `exc` was raised by a ``raise`` statement of :mod:`curvature` or :mod:`experiments` (a check of
    the input, which names the key or quantity), not inside numpy, pandas, scipy ... or by an expression of ours
    (a bug, such as a broadcasting error).  Works across joblib's workers (their traceback comes back as text)."""
    remote = exc.__cause__ if type(exc.__cause__).__name__ == "_RemoteTraceback" else None
    if remote is not None:
        frames = re.findall(r'File "([^"]+)", line (\d+)', str(remote))
        if not frames:
            return False
        file, line = frames[-1][0], int(frames[-1][1])
    else:
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        if tb is None:
            return False
        file, line = tb.tb_frame.f_code.co_filename, tb.tb_lineno
    try:
        path = Path(file).resolve()
    except (OSError, RuntimeError, ValueError):
        return False
    ours = any(path.is_relative_to(root) for root in _OUR_PACKAGES)
    return ours and linecache.getline(file, line).lstrip().startswith("raise ")


class _Bug(Exception):
    """An exception of ``compute`` that is not about the input (see :func:`raised_to_reject_input`); ``__cause__``."""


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


def _print_out(text: str, file=None) -> None:
    """Print `text` on standard output (flushed); an ``OSError`` other than a broken pipe is a :class:`StdoutError`."""
    if file is None:
        require_stdout()  # closed (`1>&-`): print would drop the line silently
    with writing_stdout():
        print(text, end="" if text.endswith("\n") else "\n", file=file or sys.stdout, flush=True)


class _OneLineParser(argparse.ArgumentParser):
    """argparse with its usage errors as one line (exit status 2), like every other error; --help output that
    cannot be written is an error too (argparse ignores it)."""

    def _print_message(self, message, file=None):  # argparse API
        print_parser_message(message, file)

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
    ``--out`` is checked (:func:`experiments.core.outputs.check_output_dir`).
    ``--schemes`` replaces the config file's ``schemes`` key before validation
    (:func:`experiments.core.config.config_overrides`); an experiment without that
    key says so.  No traceback reaches the user: a ``ValueError``
    (:class:`ConfigError`, :class:`OutputError` included; :func:`cli` turns those of
    compute that are bugs into internal errors) is one line on
    stderr and exit status 2 (the output folder is then left untouched); a
    failed run (:class:`ResultError`, an unreachable scheduler, an ``OSError``,
    memory, any other error) one line and exit status 1; Ctrl-C one line and
    130, SIGTERM one line and 143 (temp folder and workers cleaned up in both
    cases); a broken stdout pipe exits quietly with 141; a Python warning is one
    line (``<prog>: warning: <Category>: <message>``); standard output that cannot be
    written (``> /dev/full``) is one line saying so and exit status 1.  Set the environment
    variable ``CURVATURE_TRACEBACK=1`` to get the traceback of an unexpected
    error instead.  Success prints one line on stdout.

    Run as the process's ``__main__``, it freezes the heap before returning, so that the exit does not walk it
    (:func:`curvature._exit.leaving`); called from a program, it does not.
    """
    status = _run_cli(name, work, argv, description)
    return leaving(status) if is_entry_point(experiment_module(name)) else status


def _run_cli(name: str, work: Callable[[str, str, float], object], argv, description: str) -> int:
    parser = _OneLineParser(prog=f"python -m {experiment_module(name)}", description=description)
    parser.add_argument("--config", default=f"configs/{name}.yaml", help="strict YAML config (default: %(default)s)")
    parser.add_argument(
        "--out",
        default=f"results/{name}",
        help="results folder: new, empty, or a previous output of this experiment; replaced atomically (default: "
             "%(default)s)",
    )
    parser.add_argument(
        "--schemes", nargs="+", metavar="NAME",
        help="schemes to run, replacing the config's schemes list (checked like the config)",
    )
    parser.add_argument(
        "--schemes-env", metavar="VAR",
        help="like --schemes, the whitespace-separated names in the environment variable VAR (make's SCHEMES=: "
        "no shell or make ever interprets them); empty or unset: the config's list",
    )
    prog = experiment_module(name)
    try:
        args = parser.parse_args(argv)
    except BrokenPipeError:
        quiet_stdout()
        return EXIT_BROKEN_PIPE
    except StdoutError as exc:
        quiet_stdout()
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: error: cannot write to standard output: {exc}", file=sys.stderr, flush=True)
        return 1
    # Paths one way everywhere: `~` expanded here, so our folders and pandas' files agree (pandas expands it alone)
    args.out, args.config = os.path.expanduser(args.out), os.path.expanduser(args.config)
    t0 = time.perf_counter()
    _default_ctrl_c()

    def fail(msg: str, code: int) -> int:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: error: {msg}", file=sys.stderr, flush=True)
        return code

    schemes = list(args.schemes or [])
    if args.schemes_env and not schemes:
        schemes = os.environ.get(args.schemes_env, "").split()
    bad = next((p for p in map(scheme_spec_problem, schemes) if p), None)
    if bad:
        return fail(f"--schemes: {bad}", 2)
    try:
        check_output_dir(args.out, name)
        overrides = {"schemes": schemes} if schemes else {}
        with _sigterm_raises(), _running(name), _one_line_warnings(prog), config_overrides(args.config, overrides):
            work(args.config, args.out, t0)
        _print_out(f"{prog}: wrote {args.out} in {time.perf_counter() - t0:.1f} s")
    except KeyboardInterrupt:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: interrupted; {args.out} left as it was", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    except _Terminated:
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: terminated; {args.out} left as it was", file=sys.stderr, flush=True)
        return EXIT_TERMINATED
    except BrokenPipeError:
        quiet_stdout()
        return EXIT_BROKEN_PIPE
    except StdoutError as exc:  # only after writing the results (the one line on success, Outcome.stdout)
        quiet_stdout()  # what is still buffered cannot be written either: no second complaint at exit
        return fail(f"cannot write to standard output: {exc} (the results in {args.out} were written)", 1)
    except ValueError as exc:  # ConfigError, OutputError, an input check raised while computing (named by cli)
        return fail(_one_line(exc), 2)
    except _Bug as bug:  # a ValueError from inside numpy, pandas ... while computing: a bug, not bad input
        exc = bug.__cause__
        if os.environ.get("CURVATURE_TRACEBACK"):
            exc.__suppress_context__ = True  # its own traceback (and a worker's), not the _Bug wrapper's
            raise exc from exc.__cause__
        return fail(
            f"internal error: {type(exc).__name__}: {_one_line(exc)} (CURVATURE_TRACEBACK=1 shows the traceback)", 1
        )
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
        return fail(
            f"internal error: {type(exc).__name__}: {_one_line(exc)} (CURVATURE_TRACEBACK=1 shows the traceback)", 1
        )
    return 0


_MAIN = object()


def cli(name: str, config, compute: Callable[[Model], Outcome], argv=_MAIN, *,
        load: Callable[[str], Model] | None = None, description: str | None = None):
    """The command line of an experiment given as its config and ``compute(config) -> Outcome``.

    ``main = cli("cubic", Config, compute)`` is the module's ``main(argv=None) -> int`` (:func:`run_cli`);
    with `argv` given (``cli(name, config, compute, argv)``) it runs at once and returns the exit status.
    The config file is read by ``load(path)`` when given, else by :func:`load_model` with `config`;
    after writing, :attr:`Outcome.stdout` (if any) is printed.  A ``ValueError`` raised while loading or
    computing by an input check of ours (:func:`raised_to_reject_input`: "c_values: need at least two values",
    the library's "l1: must be finite and > 0") is one line naming the config file too, ``<config>: <message>``,
    exit status 2; one from inside numpy, pandas ... (a bug) is an internal error, exit status 1.
    """

    def work(config_path: str, out: str, t0: float) -> None:
        try:
            cfg = load(config_path) if load is not None else load_model(config_path, config)
            outcome = compute(cfg)
        except (ConfigError, OutputError):  # name their file already
            raise
        except ValueError as exc:  # an input check names the config file too; anything else is a bug
            if raised_to_reject_input(exc):
                raise ConfigError(f"{config_path}: {_one_line(exc)}") from exc
            raise _Bug from exc
        write_outcome(outcome, Path(out), cfg, str(config_path), t0, experiment=name)
        if outcome.stdout:
            _print_out(outcome.stdout)

    doc = description if description is not None else (compute.__doc__ or "").split("\n")[0]

    def main(argv=None) -> int:
        return run_cli(name, work, argv, description=doc)

    main.__doc__ = (
        f"``python -m {experiment_module(name)} [--config C] [--out O] [--schemes NAME ...]``: the exit status."
    )
    return main if argv is _MAIN else main(argv)
