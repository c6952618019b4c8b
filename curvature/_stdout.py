"""Standard output of the command lines (``curvature`` and the experiments' ``python -m experiments...``).

A closed pipe (``| head -1``) stays :class:`BrokenPipeError`: the caller exits quietly.  Any other failed
write (a full disk, ``> /dev/full``) is :class:`StdoutError`: the caller says "cannot write to standard
output" in one line.  argparse ignores write errors of ``--help``/``--version``; :func:`print_parser_message`
is its ``_print_message`` that does not.
"""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["StdoutError", "writing_stdout", "quiet_stdout", "print_parser_message", "require_stdout"]


class StdoutError(Exception):
    """Standard output could not be written (a full disk, ``/dev/full``, an I/O error; not a closed pipe)."""


@contextlib.contextmanager
def writing_stdout(active: bool = True):
    """Within the block, an ``OSError`` (but a broken pipe) is :class:`StdoutError` if `active`: we were writing
    standard output."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        if not active:
            raise
        raise StdoutError(exc.strerror or str(exc)) from None


#: The reason given when there is no standard output at all (``1>&-``: Python's ``sys.stdout`` is None).
CLOSED = "it is closed"


def require_stdout() -> None:
    """:class:`StdoutError` if standard output is closed (``cmd 1>&-``), before any work is done."""
    if sys.stdout is None:
        raise StdoutError(CLOSED)


def quiet_stdout() -> None:
    """After a broken pipe or a failed write: point stdout at /dev/null so the interpreter's final flush of what
    is still buffered stays silent (no second complaint at exit)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # not a real file (e.g. captured in tests)
        pass


def print_parser_message(message: str, file=None) -> None:
    """``argparse.ArgumentParser._print_message``: `message` on `file`; on standard output a failed write is
    :class:`StdoutError`, on standard error (nowhere left to complain) it is ignored."""
    if not message:
        return
    if file is None or file is sys.stderr:
        with contextlib.suppress(OSError, ValueError):
            sys.stderr.write(message)
            sys.stderr.flush()
        return
    with writing_stdout():
        file.write(message)
        file.flush()
