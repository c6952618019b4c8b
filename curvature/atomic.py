"""Atomic file writes: the one way the library writes a file.

:func:`atomic_write` writes a temp file beside the target, moves it onto the target on success and removes it on
failure or Ctrl-C; its name carries the writer's pid, so what a killed writer left behind is removed by the next
write of the same file (:func:`remove_dead_temp_files`, :func:`pid_alive`).
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import tempfile

from ._budget import remember_ctrl_c

__all__ = ["atomic_write", "remove_dead_temp_files", "pid_alive", "temp_prefix"]


def pid_alive(pid: int) -> bool:
    """Whether process `pid` exists (a process of another user counts)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: alive, someone else's
        return True
    return True


def temp_prefix(base: str, pid: int | None = None) -> str:
    """Name prefix of :func:`atomic_write`'s temp files: ``.<base>.curvature-<pid>-`` (then random letters and
    ``.tmp``)."""
    return f".{base}.curvature-{os.getpid() if pid is None else pid}-"


def remove_dead_temp_files(name: str) -> list[str]:
    """Remove the temp files that killed writers of `name` left beside it; return their paths.

    Only regular files (not links) of this user named ``.<base>.curvature-<pid>-<random>.tmp`` whose
    process ``<pid>`` is dead are removed: what :func:`atomic_write` writes, never anything else.
    """
    folder = os.path.dirname(os.path.abspath(name))
    pat = re.compile(rf"^\.{re.escape(os.path.basename(name))}\.curvature-(\d+)-[A-Za-z0-9_]+\.tmp$")
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = pat.match(e.name)
        if not m or int(m.group(1)) == os.getpid() or pid_alive(int(m.group(1))):
            continue
        try:
            st = os.lstat(e.path)
            if stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid():
                os.unlink(e.path)
                removed.append(e.path)
        except OSError:
            continue
    return removed


@contextlib.contextmanager
def atomic_write(name: str, mode: str):
    """Open a temp file beside `name`; on success move it onto `name` (``os.replace``), else delete it.

    The file gets the permissions a new file would get (``0o666 & ~umask``),
    not ``mkstemp``'s ``0o600``.  Its name carries our pid
    (:func:`temp_prefix`), so a later write of `name` removes what a killed
    one left (:func:`remove_dead_temp_files`).  Ctrl-C stays effective while
    the block runs (some C writers swallow it): it raises ``KeyboardInterrupt``
    at the end of the block at the latest, and the temp file is deleted.
    """
    folder = os.path.dirname(os.path.abspath(name))
    remove_dead_temp_files(name)
    fd, tmp = tempfile.mkstemp(prefix=temp_prefix(os.path.basename(name)), suffix=".tmp", dir=folder)
    try:
        with remember_ctrl_c() as ctrl_c:
            with os.fdopen(fd, mode, **({"newline": ""} if "b" not in mode else {})) as fh:
                yield fh, tmp
            if ctrl_c:
                raise KeyboardInterrupt
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, name)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not exc.filename:  # a full disk: say which file could not be written
            raise OSError(exc.errno, exc.strerror or str(exc), name) from None
        raise
