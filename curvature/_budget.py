"""Guards for calls into third-party code that may hang or swallow Ctrl-C: a time budget and a Ctrl-C memory.

:func:`bounded` runs a reader under a watchdog (:data:`READ_SECONDS`); :func:`remember_ctrl_c` lets a caller
raise ``KeyboardInterrupt`` again after a library swallowed it (the readers, the atomic writer).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time

__all__ = ["READ_SECONDS", "ReadTimeout", "bounded", "remember_ctrl_c"]

#: Time budget of one trimesh / meshio read: ``READ_SECONDS[0] + READ_SECONDS[1] * megabytes``.
READ_SECONDS = (10.0, 5.0)


class ReadTimeout(BaseException):
    """Delivered into a reader that exceeded its time budget (see :func:`bounded`)."""


@contextlib.contextmanager
def remember_ctrl_c():
    """Yield a list that gets an entry when Ctrl-C (SIGINT) arrives in the block (main thread only).

    The signal still raises ``KeyboardInterrupt`` as usual; the list lets the caller raise it
    again if a library swallowed it (trimesh's loaders have ``except BaseException``, so a
    Ctrl-C during a PLY read was lost and the command ran to the end with exit status 0).
    """
    hits: list = []
    prev = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    if not callable(prev):  # not the main thread, or Ctrl-C ignored / left to the OS
        yield hits
        return

    def on_sigint(signum, frame):
        hits.append(signum)
        prev(signum, frame)

    signal.signal(signal.SIGINT, on_sigint)
    try:
        yield hits
    finally:
        signal.signal(signal.SIGINT, prev)


def bounded(fn, name: str):
    """``fn()``, stopped with a ``ValueError`` if it runs past the file's time budget.

    Readers of third-party libraries can loop forever on a truncated file
    (meshio's ANSYS reader on a cut ``.msh``, its PLY reader on a cut
    header).  A watchdog thread raises :class:`ReadTimeout` in the reading
    thread once the budget (:data:`READ_SECONDS`) is spent, again every 50 ms
    until the reader gives up (some readers swallow exceptions).  Python-level
    loops are interrupted; a read blocked inside C is not, which is why
    :func:`curvature.read_mesh` refuses everything but regular files.
    """
    import ctypes

    seconds = READ_SECONDS[0] + READ_SECONDS[1] * os.path.getsize(name) / 1e6
    tid, done = threading.get_ident(), threading.Event()
    raise_in = ctypes.pythonapi.PyThreadState_SetAsyncExc

    def watch():
        if done.wait(seconds):
            return
        while not done.is_set():
            raise_in(ctypes.c_ulong(tid), ctypes.py_object(ReadTimeout))
            done.wait(0.05)

    watcher = threading.Thread(target=watch, name="curvature-read-watchdog", daemon=True)
    t0 = time.monotonic()
    try:
        watcher.start()
        try:
            with remember_ctrl_c() as interrupted:
                result = fn()
            if interrupted:  # trimesh catches BaseException in its loaders: a Ctrl-C must not vanish there
                raise KeyboardInterrupt
            return result
        finally:
            done.set()
            watcher.join()
            raise_in(ctypes.c_ulong(tid), None)  # drop an exception sent but not yet delivered
    except ReadTimeout:
        raise ValueError(
            f"{name}: cannot read mesh (the reader was stopped after {time.monotonic() - t0:.0f} s: "
            "a truncated or corrupt file)"
        ) from None
