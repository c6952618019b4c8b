"""The one progress reporter of the command line and the harness.

On a terminal it is a tqdm bar (the ``progress`` extra; without tqdm, the plain lines below).  When standard
error is not a terminal (a log file, CI, ``make ... 2> log``) it prints a line whenever another 10 % of the
work is done or 10 s have passed since the last line, even while one long step runs, and one final line with
the total time::

    leaderboard: 3/25 tasks (12 %), 14.2 s
    leaderboard: 25 tasks in 216.0 s
"""

from __future__ import annotations

import contextlib
import re
import sys
import threading
import time

__all__ = ["Progress", "progress", "INTERVAL_S", "STEP", "LINE", "without_progress"]

#: Seconds without a line after which a line is printed anyway.
INTERVAL_S = 10.0
#: Fraction of the work between two lines.
STEP = 0.1
#: A line of the ``lines`` mode (progress or final), for readers of a log.
LINE = re.compile(r"^.+: (\d+/\d+ \w+ \(\d+ %\),|\d+ \w+ in) \d+\.\d s$")


def without_progress(text: str) -> str:
    """`text` (e.g. a captured stderr) without the lines :class:`Progress` printed."""
    return "".join(x for x in text.splitlines(keepends=True) if not LINE.match(x.rstrip("\n")))


def _tqdm_available() -> bool:
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


class Progress:
    """Count finished units of work and report them; use as a context manager (or through :func:`progress`).

    Parameters
    ----------
    total : int
        Units of work (tasks, steps).
    desc : str
        What runs; every line starts with it.
    unit : str
        Name of a unit, plural with an ``s`` (``"task"`` -> ``"3/25 tasks"``).
    stream : text file, optional
        Where to report; default ``sys.stderr`` at the time of the call.
    mode : {"auto", "bar", "lines", "off"}
        ``auto``: a tqdm bar if `stream` is a terminal and tqdm is installed,
        lines otherwise.
    interval : float
        Seconds of silence after which ``lines`` mode prints anyway
        (:data:`INTERVAL_S`; a background thread keeps the promise while one
        unit takes long).
    clock : callable, optional
        ``time.monotonic`` by default (tests pass a fake one).

    Notes
    -----
    :meth:`update` is thread-safe.  The final line (``"<desc>: N units in T s"``)
    is printed only when the block ends without an exception; on an error or
    Ctrl-C the caller's one-line message is the last word.
    """

    def __init__(self, total: int, desc: str, *, unit: str = "task", stream=None, mode: str = "auto",
                 interval: float = INTERVAL_S, clock=None):
        self.total, self.desc, self.unit = max(int(total), 0), desc, unit
        self.stream = sys.stderr if stream is None else stream
        if mode == "auto":
            isatty = getattr(self.stream, "isatty", lambda: False)
            try:
                tty = bool(isatty())
            except (OSError, ValueError):
                tty = False
            mode = "bar" if tty and _tqdm_available() else "lines"
        if mode not in ("bar", "lines", "off"):
            raise ValueError(f"progress mode must be auto, bar, lines or off, got {mode!r}")
        self.mode, self.interval = mode, float(interval)
        self.clock = clock or time.monotonic
        self.done = 0
        self._lock = threading.Lock()
        self._bar = None
        self._stop = threading.Event()
        self._thread = None
        self._start = self._last = self.clock()
        self._step = 0

    # --- lines ---------------------------------------------------------------------------------------------
    def _plural(self, n: int) -> str:
        return self.unit if n == 1 else f"{self.unit}s"

    def _write(self, text: str) -> None:
        with contextlib.suppress(OSError, ValueError):  # a closed or full stderr must not stop the work
            self.stream.write(text + "\n")
            self.stream.flush()

    def _line(self, now: float) -> None:
        pct = int(100 * self.done / self.total) if self.total else 100
        self._write(f"{self.desc}: {self.done}/{self.total} {self._plural(self.total)} ({pct} %), "
                    f"{now - self._start:.1f} s")
        self._last = now

    def _heartbeat(self) -> None:
        while not self._stop.wait(min(1.0, self.interval)):
            with self._lock:
                now = self.clock()
                if now - self._last >= self.interval:
                    self._line(now)

    # --- the protocol ----------------------------------------------------------------------------------------
    def __enter__(self) -> "Progress":
        self._start = self._last = self.clock()
        if self.mode == "bar":
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.total, desc=self.desc, unit=self.unit, dynamic_ncols=True, file=self.stream)
        elif self.mode == "lines":
            self._thread = threading.Thread(target=self._heartbeat, name="progress", daemon=True)
            self._thread.start()
        return self

    def update(self, n: int = 1) -> None:
        """`n` more units are done."""
        with self._lock:
            self.done += n
            if self._bar is not None:
                self._bar.update(n)
            elif self.mode == "lines" and self.done < self.total:
                step = int(self.done / (self.total * STEP)) if self.total else 0
                now = self.clock()
                if step > self._step or now - self._last >= self.interval:
                    self._step = step
                    self._line(now)

    def __exit__(self, exc_type, exc, tb) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self._bar is not None:
            self._bar.close()
        if exc_type is None and self.mode == "lines":
            with self._lock:
                self._write(f"{self.desc}: {self.done} {self._plural(self.done)} in {self.clock() - self._start:.1f} s")

    @property
    def elapsed(self) -> float:
        """Seconds since the start."""
        return self.clock() - self._start


def progress(iterable, total: int, desc: str, *, show: bool | None = None, unit: str = "task", stream=None):
    """Yield the items of `iterable`, reporting each as one unit done (see :class:`Progress`).

    Parameters
    ----------
    iterable : iterable
        Finished units (e.g. results as they arrive).
    total : int
        Their number.
    desc : str
        Label of every line.
    show : bool, optional
        None: a bar on a terminal, lines otherwise; True: the same; False: no output.
    unit : str
    stream : text file, optional
        Default ``sys.stderr``.
    """
    with Progress(total, desc, unit=unit, stream=stream, mode="off" if show is False else "auto") as p:
        for item in iterable:
            yield item
            p.update()
