"""Leaving a process quickly: what a command-line entry point does once its work is done and written."""

from __future__ import annotations

import gc
import sys

__all__ = ["leaving", "is_entry_point"]


def leaving(status: int) -> int:
    """`status`, after freezing the heap (:func:`gc.freeze`): for the entry point of a process about to exit.

    At exit the interpreter's garbage collections walk every object left on the heap: about 0.1 s of a one-second
    ``curvature`` command here, more in a process that has loaded the peers.  Frozen objects are skipped.  The
    atexit handlers and the modules' teardown still run, and every output of ours is written, closed and renamed
    into place before this is called; only reference cycles still alive at exit are not collected (their
    finalizers do not run), which Python does not promise either.  Not for a function that a program may call and
    then go on running: the console script (:func:`curvature.__main__.main`), ``python -m curvature.cli`` and
    ``python -m experiments.<...>`` (:func:`is_entry_point`) call it.
    """
    gc.freeze()
    return status


def is_entry_point(module: str) -> bool:
    """Whether `module` is what this process runs as ``__main__`` (``python -m <module>``)."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    return spec is not None and spec.name == module
