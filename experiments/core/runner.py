"""The shared experiment runner: chunks, derived seeds, parallel backends.

Every experiment splits its work into *tasks* (chunks), calls :func:`run_tasks`
and writes its results through :func:`experiments.core.outputs.atomic_output_dir`.  Each task gets its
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

Output folders and provenance: :mod:`experiments.core.outputs`.
"""

from __future__ import annotations

import contextlib
import gc
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from curvature._progress import progress as progress_report

__all__ = [
    "BACKENDS",
    "RunError",
    "effective_n_jobs",
    "derive_seeds",
    "chunk_sizes",
    "run_tasks",
]

BACKENDS = ("loky", "threading", "sequential", "dask")

#: Seconds to wait for a dask scheduler given by address.
DASK_CONNECT_TIMEOUT_S = 3
#: Seconds for the whole handshake with it (connect, then its reply): something that accepts TCP but never
#: answers hung the run (300 s) despite the connect timeout.
DASK_HANDSHAKE_TIMEOUT_S = 10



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


def chunk_sizes(total: int, chunk: int) -> list[int]:
    """Task sizes that split `total` samples into chunks of `chunk` (the last one smaller if it does not divide)."""
    return [min(chunk, total - start) for start in range(0, total, chunk)]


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
            # The half-built Client is kept alive by the tracebacks' frames, then is cyclic garbage whose __del__
            # closes it under a lock all of distributed's clients share (LoopRunner._lock).  Collected later, from
            # the thread a LoopRunner.start() holding that lock waits for, it deadlocks the process (seen in
            # make test: a LocalCluster start hung).  Drop the tracebacks and finalise it here, in this thread.
            err, seen = exc, set()
            while err is not None and id(err) not in seen:
                seen.add(id(err))
                err.__traceback__ = None
                err = err.__cause__ or err.__context__
            box["exc"] = exc
            del exc
            gc.collect()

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
