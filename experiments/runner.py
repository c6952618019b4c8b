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
for a throw-away local cluster.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "BACKENDS",
    "derive_seeds",
    "run_tasks",
    "atomic_output_dir",
    "provenance",
    "write_provenance",
    "sha256_file",
    "runner_schema",
]

BACKENDS = ("loky", "threading", "sequential", "dask")


def derive_seeds(seed: int, n: int, salt: Sequence[int] = ()) -> list[int]:
    """``n`` independent 64-bit seeds derived from `seed` (and an optional `salt`).

    Task ``i`` always gets the same seed, whatever ``n_jobs`` or backend.
    """
    ss = np.random.SeedSequence(entropy=int(seed), spawn_key=tuple(int(s) for s in salt))
    return [int(c.generate_state(1, dtype=np.uint64)[0]) for c in ss.spawn(n)]


def _progress(iterable, total: int, desc: str, show: bool):
    if not show:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, total=total, desc=desc, unit="task", dynamic_ncols=True, file=sys.stderr)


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
        Workers for ``loky``/``threading`` (default 2, the cores here).
    backend : {"loky", "threading", "sequential", "dask"}
    scheduler : str, optional
        ``dask`` only: scheduler address; ``None`` starts a local cluster.
    desc : str
        Label of the tqdm progress bar (shown on stderr when it is a terminal,
        or when `progress` is True).
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend: {backend!r} is not one of {', '.join(BACKENDS)}")
    if n_jobs < 1:
        raise ValueError(f"n_jobs: must be >= 1, got {n_jobs}")
    calls = [dict(t) for t in tasks]
    if seed is not None:
        for t, s in zip(calls, derive_seeds(seed, len(calls))):
            t["seed"] = s
    if progress is None:
        progress = sys.stderr.isatty()
    if backend == "sequential" or (backend != "dask" and (n_jobs == 1 or len(calls) <= 1)):
        return [func(**t) for t in _progress(calls, len(calls), desc, progress)]
    if backend == "dask":
        return _run_dask(func, calls, scheduler, desc, progress)
    from joblib import Parallel, delayed

    par = Parallel(n_jobs=n_jobs, backend=backend, return_as="generator")
    gen = par(delayed(func)(**t) for t in calls)
    return list(_progress(gen, len(calls), desc, progress))


def _run_dask(func, calls, scheduler, desc, progress):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - depends on the install
        raise ValueError("backend: 'dask' needs the dask extra (pip install 'curvature[dask]')") from None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = stack.enter_context(
                LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
            )
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(scheduler, timeout="20s"))
        futures = [client.submit(func, pure=False, **t) for t in calls]
        index = {f.key: i for i, f in enumerate(futures)}
        out: list[Any] = [None] * len(futures)
        for fut in _progress(as_completed(futures), len(futures), desc, progress):
            out[index[fut.key]] = fut.result()
        return out


def runner_schema():
    """The config keys every experiment shares (``seed``, ``n_jobs``, ``backend``, ``scheduler``)."""
    from .config import Field, non_negative, one_of, positive

    return {
        "seed": Field(int, default=20260101, check=non_negative, doc="master seed"),
        "n_jobs": Field(int, default=2, check=positive, doc="parallel workers"),
        "backend": Field(str, default="loky", check=one_of(*BACKENDS), doc="joblib backend or dask"),
        "scheduler": Field((str, type(None)), default=None, doc="dask scheduler address (backend: dask)"),
    }


@contextlib.contextmanager
def atomic_output_dir(final: str | Path) -> Iterator[Path]:
    """Write a results folder atomically.

    Yields a fresh temporary folder beside `final`; when the block ends
    without error it replaces `final` (the old one is removed only after the
    new one is in place).  On error the temporary folder is deleted and
    `final` is left untouched.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{final.name}-", dir=final.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    os.chmod(tmp, 0o755)  # mkdtemp makes it private; results are meant to be read
    old = None
    if final.exists():
        old = final.parent / f".tmp-old-{final.name}-{os.getpid()}"
        shutil.rmtree(old, ignore_errors=True)
        os.replace(final, old)
    os.replace(tmp, final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _git_commit() -> dict:
    root = Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = bool(
            subprocess.run(
                ["git", "status", "--porcelain", "--", ".", ":(exclude)results"], cwd=root, capture_output=True, text=True
            ).stdout.strip()
        )
        return {"commit": commit, "dirty": dirty}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}


_PACKAGES = ("curvature", "numpy", "scipy", "pandas", "matplotlib", "joblib", "PyYAML", "tqdm", "meshio")


def provenance(config: dict, *, config_path: str | None = None, seeds: Any = None, wall_time_s: float | None = None, **extra) -> dict:
    """A provenance record: command, config (and its file's SHA-256), seeds, package versions,
    git commit (``dirty`` if the work tree has any change outside ``results/``, untracked files included),
    machine, wall time; `extra` keys are added as they are (e.g. the published table's hash)."""
    versions = {}
    for p in _PACKAGES:
        try:
            versions[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            versions[p] = None
    rec = {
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
