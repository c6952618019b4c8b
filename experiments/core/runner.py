"""The shared experiment runner: chunks, derived seeds, parallel backends, atomic outputs.

Every experiment splits its work into *tasks* (chunks), calls :func:`run_tasks`
and writes its results through :func:`atomic_output_dir`.  Each task gets its
own seed, derived from the config seed and the task's index with
``numpy.random.SeedSequence`` (joblib's guidance for reproducible parallel
randomness), so the numbers do not depend on ``n_jobs`` or the backend.

Backends
--------
``loky`` (default): joblib's process pool on this machine.
``threading``: joblib threads (useful when the task is numpy-heavy).
``sequential``: in-process loop (debugging).
``dask``: the same tasks on a ``dask.distributed`` cluster; needs the
``dask`` extra and a scheduler address (``tcp://host:port``), or ``None``
for a throw-away local cluster.  An unreachable scheduler is a one-line
:class:`RunError` after :data:`DASK_CONNECT_TIMEOUT_S` seconds.

``n_jobs`` larger than ``os.cpu_count()`` is capped there, with a one-line
warning on stderr.  loky workers ignore Ctrl-C (the main process handles it and
kills them) and exit by themselves when the main process dies (even by
SIGKILL): each watches its parent.

Output folders
--------------
:func:`atomic_output_dir` never deletes what we did not write: the target may
be missing, an empty folder, or a previous output of the same experiment
(recognised by its ``provenance.json``; files that this record does not list
are not ours, and the folder is then refused).  Anything else, a file, the
working directory, or a folder whose parent is not a writable folder, is an
:class:`OutputError` (checked before computing by :func:`check_output_dir`).
Temporary folders are named ``.tmp-<name>-<pid>-<random>`` beside the target
and hold a marker file (:data:`TEMP_MARKER`); the next run removes those of
dead processes (pattern, marker and pid all have to match).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from curvature._progress import progress as progress_report
from curvature._version import DISTRIBUTION
from curvature.atomic import pid_alive as _pid_alive  # one test of "is that process alive", shared with the library

__all__ = [
    "BACKENDS",
    "OutputError",
    "RunError",
    "check_output_dir",
    "is_previous_output",
    "clean_stale_temps",
    "effective_n_jobs",
    "derive_seeds",
    "run_tasks",
    "atomic_output_dir",
    "provenance",
    "write_provenance",
    "sha256_file",
]

BACKENDS = ("loky", "threading", "sequential", "dask")

#: Seconds to wait for a dask scheduler given by address.
DASK_CONNECT_TIMEOUT_S = 3
#: Seconds for the whole handshake with it (connect, then its reply): something that accepts TCP but never
#: answers hung the run (300 s) despite the connect timeout.
DASK_HANDSHAKE_TIMEOUT_S = 10

#: ``provenance.json["written_by"]["tool"]`` of every output we write.
TOOL = "curvature.experiments"

#: File inside every temporary output folder of ours (removed just before the folder is renamed).
TEMP_MARKER = ".curvature-partial-output"


class OutputError(ValueError):
    """The output folder may not be written (one line naming it; exit status 2)."""


class RunError(RuntimeError):
    """The run failed for a reason other than bad input (one line; exit status 1)."""


_WARNED_JOBS: set = set()


def effective_n_jobs(n_jobs: int, backend: str = "loky") -> int:
    """`n_jobs` capped at ``os.cpu_count()`` (a one-line warning on stderr, once per value).

    ``sequential`` and ``dask`` ignore `n_jobs` and get it back unchanged.
    """
    cpus = os.cpu_count() or 1
    if backend in ("sequential", "dask") or n_jobs <= cpus:
        return n_jobs
    if n_jobs not in _WARNED_JOBS:
        _WARNED_JOBS.add(n_jobs)
        print(f"experiments: warning: n_jobs: {n_jobs} exceeds the {cpus} CPUs of this machine; using {cpus}",
              file=sys.stderr, flush=True)
    return cpus


def one_line_showwarning(prog: str):
    """A ``warnings.showwarning`` printing ``<prog>: warning: <Category>: <message>`` as one line on stderr,
    each message once, and only the first of numpy's floating-point warnings ("overflow encountered in ...")."""
    seen: set = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = " ".join(str(message).split())
        fp = category is RuntimeWarning and " encountered in " in text
        key = (category, "fp" if fp else text)
        if key in seen:
            return
        seen.add(key)
        more = " (further floating-point warnings are not shown)" if fp else ""
        with contextlib.suppress(OSError, ValueError):
            print(f"{prog}: warning: {category.__name__}: {text}{more}", file=sys.stderr, flush=True)

    return show


def _worker_init(parent: int) -> None:
    """loky worker initializer: ignore Ctrl-C (the parent kills us), exit when `parent` dies,
    print each warning as one line (once per message)."""
    import warnings

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warnings.showwarning = one_line_showwarning("experiments (worker)")

    def watch():
        while True:
            if os.getppid() != parent:
                os._exit(70)
            time.sleep(0.5)

    threading.Thread(target=watch, name="curvature-parent-watch", daemon=True).start()


def _kill_loky_workers() -> None:
    """Kill the workers of joblib's reusable loky executor, if there is one (never creates one)."""
    try:
        from joblib.externals.loky import reusable_executor

        executor = reusable_executor._executor
        if executor is not None:
            executor.shutdown(wait=False, kill_workers=True)
    except Exception:  # pragma: no cover - private loky API; best effort
        pass


def derive_seeds(seed: int, n: int, salt: Sequence[int] = ()) -> list[int]:
    """``n`` independent 64-bit seeds derived from `seed` (and an optional `salt`).

    Task ``i`` always gets the same seed, whatever ``n_jobs`` or backend.
    """
    ss = np.random.SeedSequence(entropy=int(seed), spawn_key=tuple(int(s) for s in salt))
    return [int(c.generate_state(1, dtype=np.uint64)[0]) for c in ss.spawn(n)]


def _progress(iterable, total: int, desc: str, show: bool | None):
    """The shared reporter (:mod:`curvature._progress`): a tqdm bar on a terminal, else a line every 10 % or 10 s
    and a final line with the time; nothing with ``show=False``."""
    return progress_report(iterable, total, desc, show=show, unit="task")


def run_tasks(
    func: Callable[..., Any],
    tasks: Sequence[dict],
    *,
    seed: int | None = None,
    n_jobs: int = 2,
    backend: str = "loky",
    scheduler: str | None = None,
    desc: str = "tasks",
    progress: bool | None = None,
) -> list[Any]:
    """Run ``func(**task)`` for every task, in parallel, results in task order.

    Parameters
    ----------
    func : callable
        A module-level function (picklable for ``loky``/``dask``).
    tasks : sequence of dict
        Keyword arguments of each call.
    seed : int, optional
        If given, each call also receives ``seed=derive_seeds(seed, len(tasks))[i]``.
    n_jobs : int
        Workers for ``loky``/``threading`` (default 2, the cores here); capped at
        ``os.cpu_count()`` with a warning (:func:`effective_n_jobs`).
    backend : {"loky", "threading", "sequential", "dask"}
    scheduler : str, optional
        ``dask`` only: scheduler address; ``None`` starts a local cluster.
    desc : str
        Label of the progress report on stderr (:mod:`curvature._progress`): a
        tqdm bar on a terminal, otherwise a line every 10 % or 10 s and a
        final line with the time.
    progress : bool, optional
        False: no report; None or True: as just said.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: {backend!r} is not one of {', '.join(BACKENDS)}")
    if n_jobs < 1:
        raise ValueError(f"n_jobs: must be >= 1, got {n_jobs}")
    n_jobs = effective_n_jobs(n_jobs, backend)
    calls = [dict(t) for t in tasks]
    if seed is not None:
        for t, s in zip(calls, derive_seeds(seed, len(calls))):
            t["seed"] = s
    if backend == "sequential" or (backend != "dask" and (n_jobs == 1 or len(calls) <= 1)):
        return [func(**t) for t in _progress(calls, len(calls), desc, progress)]
    if backend == "dask":
        return _run_dask(func, calls, scheduler, desc, progress)
    from joblib import Parallel, delayed, parallel_config

    extra = dict(initializer=_worker_init, initargs=(os.getpid(),)) if backend == "loky" else {}
    try:
        with parallel_config(backend=backend, n_jobs=n_jobs, **extra):
            with _sigint_blocked() if backend == "loky" else contextlib.nullcontext():
                gen = Parallel(return_as="generator")(delayed(func)(**t) for t in calls)  # spawns the workers
            return list(_progress(gen, len(calls), desc, progress))
    except BaseException as exc:
        if backend == "loky":  # Ctrl-C or a failed task: no worker outlives the run
            _kill_loky_workers()
        if type(exc).__name__ in ("TerminatedWorkerError", "BrokenProcessPool"):
            raise RunError(f"{desc}: a worker process died unexpectedly (killed, or out of memory?); "
                           f"reduce the sizes or n_jobs") from None
        raise


@contextlib.contextmanager
def _sigint_blocked():
    """Block Ctrl-C (SIGINT) in the calling main thread for the block; a Ctrl-C meanwhile arrives at its end.

    Processes and threads started in the block inherit the blocked signal: loky workers
    (and loky's manager thread, which respawns them) are then never hit by the terminal's
    Ctrl-C, not even while their interpreter starts, before :func:`_worker_init` can
    ignore it (a Ctrl-C there printed a "Fatal Python error" traceback per worker).
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    try:  # start the resource trackers first: the stdlib's unblocks SIGINT after spawning its process
        from multiprocessing import resource_tracker as mp_tracker

        from joblib.externals.loky.backend import resource_tracker as loky_tracker

        mp_tracker.ensure_running()
        loky_tracker.ensure_running()
    except Exception:  # pragma: no cover - best effort; then only some workers are protected
        pass
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def _local_workers_quiet():
    """While a local dask cluster starts: its worker processes inherit an ignored Ctrl-C (the main
    process handles it and closes the cluster) and log errors only."""
    saved_env = os.environ.get("DASK_LOGGING__DISTRIBUTED")
    os.environ["DASK_LOGGING__DISTRIBUTED"] = "error"
    main = threading.current_thread() is threading.main_thread()
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        yield
    finally:
        if main:
            signal.signal(signal.SIGINT, handler)
        if saved_env is None:
            os.environ.pop("DASK_LOGGING__DISTRIBUTED", None)
        else:
            os.environ["DASK_LOGGING__DISTRIBUTED"] = saved_env


class _HandshakeTimeout(Exception):
    """The dask handshake did not finish within :data:`DASK_HANDSHAKE_TIMEOUT_S`."""


def _bounded_client(client_class, scheduler: str):
    """``Client(scheduler)``, the whole handshake bounded by :data:`DASK_HANDSHAKE_TIMEOUT_S` (the connect by
    :data:`DASK_CONNECT_TIMEOUT_S`); :class:`_HandshakeTimeout` past it (the connecting thread is abandoned,
    a daemon)."""
    box: dict = {}

    def connect():
        try:
            box["client"] = client_class(scheduler, timeout=f"{DASK_CONNECT_TIMEOUT_S}s")
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            box["exc"] = exc

    t = threading.Thread(target=connect, name="curvature-dask-handshake", daemon=True)
    t.start()
    t.join(DASK_HANDSHAKE_TIMEOUT_S)
    if t.is_alive():
        raise _HandshakeTimeout
    if "exc" in box:
        raise box["exc"]
    return box["client"]


def _run_dask(func, calls, scheduler, desc, progress):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - depends on the install
        raise ValueError("backend: 'dask' needs the dask extra (pip install 'discrete-curvature[dask]')") from None
    import logging

    log = logging.getLogger("distributed")
    with contextlib.ExitStack() as stack:
        stack.callback(log.setLevel, log.level)
        log.setLevel(logging.ERROR)  # no INFO/WARNING chatter (cancelled tasks at Ctrl-C, closing comms)
        if scheduler is None:
            with _local_workers_quiet():
                cluster = stack.enter_context(
                    LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                 dashboard_address=None)
                )
            client = stack.enter_context(Client(cluster))
        else:
            level = log.level
            log.setLevel(logging.CRITICAL)  # distributed logs every failed attempt; we say it in one line
            try:
                from distributed.comm.addressing import parse_address

                parse_address(scheduler)
            except (ValueError, TypeError) as exc:  # the address itself: a config error
                msg = " ".join(str(exc).split()) or type(exc).__name__
                raise ValueError(f"scheduler: {scheduler!r} is not a dask scheduler address ({msg})") from None
            try:
                client = stack.enter_context(_bounded_client(Client, scheduler))
            except (OSError, TimeoutError) as exc:
                raise RunError(
                    f"scheduler: cannot reach the dask scheduler {scheduler!r} within {DASK_CONNECT_TIMEOUT_S} s "
                    f"({type(exc).__name__})"
                ) from None
            except _HandshakeTimeout:
                raise RunError(
                    f"scheduler: {scheduler!r} accepted the connection but gave no dask handshake within "
                    f"{DASK_HANDSHAKE_TIMEOUT_S} s (not a dask scheduler, or a hung one)"
                ) from None
            except Exception as exc:  # e.g. MemoryError: something else answered on that port
                why = ("its reply is not dask's protocol: it announced a message too large to hold"
                       if isinstance(exc, MemoryError) else f"{type(exc).__name__}: {' '.join(str(exc).split())[:200]}")
                raise RunError(
                    f"scheduler: something at {scheduler!r} answered, but not as a dask scheduler ({why})"
                ) from None
            finally:
                log.setLevel(level)
        futures = [client.submit(func, pure=False, **t) for t in calls]
        index = {f.key: i for i, f in enumerate(futures)}
        out: list[Any] = [None] * len(futures)
        for fut in _progress(as_completed(futures), len(futures), desc, progress):
            out[index[fut.key]] = fut.result()
        return out


# --- output folders -------------------------------------------------------------------


#: Experiments of the paper's tables (``experiments.paper.<name>``); every other one is ``experiments.studies.<name>``.
PAPER_EXPERIMENTS = ("table1", "table2")


def experiment_module(name: str) -> str:
    """The module of the experiment `name` (``"table1"`` -> ``"experiments.paper.table1"``).

    An experiment is recorded in ``provenance.json`` by its short name, so an output written by the
    old flat layout (``experiments.table1``) is recognised as an output of the same experiment.
    """
    return f"experiments.{'paper' if name in PAPER_EXPERIMENTS else 'studies'}.{name}"


def _read_provenance(folder: Path):
    try:
        rec = json.loads((folder / "provenance.json").read_text())
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) else None


def is_previous_output(folder: str | Path, experiment: str | None = None) -> bool:
    """Whether `folder` holds an output we wrote (of `experiment`, if given).

    Recognised by ``provenance.json``: ``written_by`` names :data:`TOOL` and the
    experiment (or no experiment: written by :func:`experiments.core.outcome.write_outcome`
    called outside a command line); records written before that field existed are recognised by
    their keys and by ``argv[0] == "<experiment>.py"``.
    """
    rec = _read_provenance(Path(folder))
    if rec is None:
        return False
    wb = rec.get("written_by")
    if isinstance(wb, dict):  # (a record of ours without a name: written outside run_cli, e.g. table2.run())
        return wb.get("tool") == TOOL and (experiment is None or wb.get("experiment") in (experiment, None))
    argv = rec.get("argv")
    legacy = isinstance(argv, list) and bool(argv) and {"config", "git", "packages", "created_utc"} <= rec.keys()
    return legacy and (experiment is None or argv[0] == f"{experiment}.py")


def check_output_dir(final: str | Path, experiment: str | None = None) -> Path:
    """Check that `final` may be written as the results folder of `experiment`; return it as a Path.

    Allowed: a path that does not exist, whose nearest existing parent is a
    writable folder; an empty folder; a previous output of the same experiment
    (:func:`is_previous_output`) holding no file its provenance does not list.

    Raises
    ------
    OutputError
        One line naming the folder and the reason; nothing is created or removed.
    """
    text = str(final)
    if not text.strip():
        raise OutputError("--out: empty path; give a results folder such as results/<name>")
    try:
        return _check_output_dir(Path(final), text, experiment)
    except OSError as exc:  # e.g. a name too long for the file system, a broken mount
        raise OutputError(f"--out {text}: {exc.strerror or exc}") from None
    except ValueError as exc:
        if isinstance(exc, OutputError):
            raise
        raise OutputError(f"--out {text!r}: {exc}") from None  # e.g. an embedded NUL byte


#: Characters added to the output folder's name by its temporary folders (``.tmp-old-<name>-<pid>-<random>``).
_TEMP_NAME_EXTRA = 40


def _check_output_dir(p: Path, text: str, experiment: str | None) -> Path:
    who = experiment_module(experiment) if experiment else "this experiment"
    if p.name in ("", ".", ".."):
        raise OutputError(f"--out {text}: names the folder {p.resolve()} itself, not a results folder inside it")
    try:
        here, target = Path.cwd().resolve(), p.resolve()
    except (OSError, RuntimeError) as exc:
        raise OutputError(f"--out {text}: cannot resolve the path ({exc})") from None
    if target == here or target in here.parents:
        raise OutputError(f"--out {text}: is the working directory or one of its parents")
    if p.is_symlink():
        raise OutputError(f"--out {text}: is a symbolic link; give the folder itself")
    if p.exists():
        if not p.is_dir():
            raise OutputError(f"--out {text}: exists and is not a folder; refusing to replace it")
        try:
            names = sorted(q.name for q in p.iterdir())
        except OSError as exc:
            raise OutputError(f"--out {text}: cannot list the folder ({exc.strerror or exc})") from None
        if names:
            if not is_previous_output(p, experiment):
                if experiment is not None and is_previous_output(p):
                    raise OutputError(
                        f"--out {text}: holds the output of another experiment, not of {who}; choose another folder"
                    )
                raise OutputError(
                    f"--out {text}: folder is not empty and is not a previous output of {who} (no provenance.json "
                    f"of ours); refusing to delete its files: choose a new folder or empty this one"
                )
            listed = (_read_provenance(p) or {}).get("files")
            if isinstance(listed, list):
                foreign = [n for n in names if n not in listed and n != TEMP_MARKER]
                if foreign:
                    raise OutputError(
                        f"--out {text}: holds {foreign[0]!r}, which the previous run did not write; move it away first"
                    )
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"--out {text}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"--out {text}: the folder {parent} is not writable")
    try:
        name_max = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        name_max = 255
    if len(p.name.encode()) + _TEMP_NAME_EXTRA > name_max:
        raise OutputError(
            f"--out {text}: the folder name is too long ({len(p.name.encode())} bytes; at most "
            f"{name_max - _TEMP_NAME_EXTRA} here)"
        )
    return p




def _write_marker(folder: Path, pid: int, final: Path, role: str, experiment: str | None) -> None:
    (folder / TEMP_MARKER).write_text(
        json.dumps({"pid": pid, "final": final.name, "role": role, "experiment": experiment}) + "\n"
    )


def _remove_marker_last(folder: Path) -> None:
    """Remove `folder`, its :data:`TEMP_MARKER` last: a kill part-way leaves a folder still recognisable as ours."""
    for q in list(folder.iterdir()):
        if q.name == TEMP_MARKER:
            continue
        if q.is_dir() and not q.is_symlink():
            shutil.rmtree(q, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                q.unlink()
    with contextlib.suppress(OSError):
        (folder / TEMP_MARKER).unlink()
    with contextlib.suppress(OSError):
        folder.rmdir()


def clean_stale_temps(final: str | Path, experiment: str | None = None) -> list[Path]:
    """Remove the temporary folders that killed runs left beside `final`; returns what was removed.

    Only folders named ``.tmp-<name>-<pid>-<random>`` (a new output being
    written) or ``.tmp-old-<name>-<pid>-<random>`` (the previous output, moved
    aside while the new one is renamed in) whose process ``<pid>`` is dead are
    considered, and only real folders (not links) holding :data:`TEMP_MARKER`
    with the same pid and name are removed.  If a kill left `final` missing, the
    swap folder is renamed back to `final` instead (also when the kill came
    before its marker was written: it then has to hold a previous output of ours).
    """
    final = Path(final)
    parent = final.parent if str(final.parent) else Path(".")
    pat = re.compile(rf"^\.tmp-(old-)?{re.escape(final.name)}-(\d+)-[A-Za-z0-9_]+$")
    removed: list[Path] = []
    try:
        entries = list(parent.iterdir())
    except OSError:
        return removed
    for q in entries:
        m = pat.match(q.name)
        if not m or q.is_symlink() or not q.is_dir():
            continue
        pid, swap = int(m.group(2)), bool(m.group(1))
        if pid == os.getpid() or _pid_alive(pid):
            continue
        try:
            marker = json.loads((q / TEMP_MARKER).read_text())
        except (OSError, ValueError):
            marker = None
        ours = isinstance(marker, dict) and marker.get("pid") == pid and marker.get("final") == final.name
        missing = not (final.exists() or final.is_symlink())
        if swap and missing and (ours or is_previous_output(q, experiment)):
            with contextlib.suppress(OSError):
                os.replace(q, final)
                (final / TEMP_MARKER).unlink(missing_ok=True)
            continue
        if ours:
            _remove_marker_last(q)
            removed.append(q)
    return removed


@contextlib.contextmanager
def atomic_output_dir(final: str | Path, experiment: str | None = None) -> Iterator[Path]:
    """Write a results folder atomically.

    `final` is checked first (:func:`check_output_dir`: missing, empty, or a
    previous output of `experiment`; else :class:`OutputError` and nothing is
    touched), and the temporary folders of killed runs beside it are removed
    (:func:`clean_stale_temps`).  Yields a fresh temporary folder beside
    `final` (holding :data:`TEMP_MARKER` until it is renamed); when the block ends
    without error it replaces `final` (the old one is moved aside, marked, and
    removed only after the new one is in place).  On error the temporary folder
    is deleted and `final` is left untouched.
    """
    final = check_output_dir(final, experiment)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {final}: cannot create {final.parent} ({exc.strerror or exc})") from None
    clean_stale_temps(final, experiment)
    pid = os.getpid()
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{final.name}-{pid}-", dir=final.parent))
    except OSError as exc:
        raise OutputError(f"--out {final}: cannot write in {final.parent} ({exc.strerror or exc})") from None
    try:
        _write_marker(tmp, pid, final, "new", experiment)
        yield tmp
        check_output_dir(final, experiment)  # nobody put a foreign folder there meanwhile
        os.chmod(tmp, 0o755)  # mkdtemp makes it private; results are meant to be read
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    try:
        if final.exists():
            old = Path(tempfile.mkdtemp(prefix=f".tmp-old-{final.name}-{pid}-", dir=final.parent))
            os.replace(final, old)  # onto the empty folder just made: a unique name
            _write_marker(old, pid, final, "old", experiment)
        os.replace(tmp, final)
    except BaseException:
        if old is not None and not final.exists():
            os.replace(old, final)
            with contextlib.suppress(OSError):
                (final / TEMP_MARKER).unlink()
            old = None
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        if old is not None:
            _remove_marker_last(old)
    with contextlib.suppress(OSError):
        (final / TEMP_MARKER).unlink()  # kept until now so that a kill never leaves an unmarked temp folder


def _git_commit() -> dict:
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = bool(
            subprocess.run(
                ["git", "status", "--porcelain", "--", ".", ":(exclude)results"],
                cwd=root,
                capture_output=True,
                text=True,
            ).stdout.strip()
        )
        return {"commit": commit, "dirty": dirty}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}


_PACKAGES = (DISTRIBUTION, "numpy", "scipy", "pandas", "matplotlib", "joblib", "PyYAML", "tqdm", "meshio")


def provenance(config: dict, *, config_path: str | None = None, seeds: Any = None, wall_time_s: float | None = None,
               written_by: str | None = None, files: Sequence[str] | None = None, **extra) -> dict:
    """A provenance record: who wrote it (``written_by``: :data:`TOOL` and the experiment's name), the files
    written (`files`, so a later run can tell them from the user's), command, config (and its file's
    SHA-256), seeds, package versions, git commit (``dirty`` if the work tree has any change outside
    ``results/``, untracked files included), machine, wall time; `extra` keys are added as they are
    (e.g. the published table's hash)."""
    versions = {}
    for p in _PACKAGES:
        try:
            versions[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            versions[p] = None
    rec = {
        "written_by": {"tool": TOOL, "experiment": written_by},
        "files": sorted(files) if files is not None else None,
        "argv": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "config_path": config_path,
        "config_sha256": sha256_file(config_path),
        "config": config,
        "seeds": seeds,
        "git": _git_commit(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "packages": versions,
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "wall_time_s": wall_time_s,
    }
    rec.update(extra)
    return rec


def sha256_file(path) -> str | None:
    """SHA-256 of a file's bytes (None if there is no such file)."""
    if path is None:
        return None
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def write_provenance(folder: str | Path, config: dict, **kwargs) -> Path:
    """Write :func:`provenance` as ``provenance.json`` in `folder`."""
    path = Path(folder) / "provenance.json"
    path.write_text(json.dumps(provenance(config, **kwargs), indent=2, default=_json_default) + "\n")
    return path


def _json_default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")
