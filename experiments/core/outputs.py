"""Output folders of the experiments, and their provenance.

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
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from curvature._version import DISTRIBUTION
from curvature.atomic import pid_alive as _pid_alive  # one test of "is that process alive", shared with the library

__all__ = [
    "OutputError",
    "TEMP_MARKER",
    "TOOL",
    "check_output_dir",
    "is_previous_output",
    "clean_stale_temps",
    "atomic_output_dir",
    "provenance",
    "write_provenance",
    "sha256_file",
]

#: ``provenance.json["written_by"]["tool"]`` of every output we write.
TOOL = "curvature.experiments"

#: File inside every temporary output folder of ours (removed just before the folder is renamed).
TEMP_MARKER = ".curvature-partial-output"


class OutputError(ValueError):
    """The output folder may not be written (one line naming it; exit status 2)."""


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


def _git_commit(root: Path | None = None) -> dict:
    """``{"commit": HEAD's hash, "dirty": any change outside results/, untracked files included}`` of the work tree
    at `root` (default: this repository), from one ``git status --porcelain=v2 --branch``; both None outside a
    git work tree or without git (and the commit None before the first one)."""
    root = Path(__file__).resolve().parents[2] if root is None else root
    try:
        out = subprocess.run(["git", "status", "--porcelain=v2", "--branch", "--untracked-files=normal", "--", ".",
                              ":(exclude)results"],
                             cwd=root, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}
    lines = out.splitlines()
    oid = next((line.split()[2] for line in lines if line.startswith("# branch.oid ")), None)
    return {"commit": None if oid == "(initial)" else oid, "dirty": any(not line.startswith("#") for line in lines)}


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
