"""The ``curvature`` console script (and ``python -m curvature``): Ctrl-C while it loads is one line and exit 130.

No module of the library installs a signal handler when imported.  The console script's :func:`main` installs
one first (:func:`install_loading_handler`), then imports the command (:mod:`curvature.cli`, numpy and the rest:
about half a second), puts Python's handler back and runs :func:`curvature.cli.main`, which turns Ctrl-C
(``KeyboardInterrupt``) into the same line and exit status.  The package's ``__init__`` imports nothing heavy
(its names load on first use), so the window before the handler is Python's own start-up.
"""

from __future__ import annotations

import os
import signal
import sys

__all__ = ["main", "install_loading_handler"]

#: Exit status of an interrupted command (128 + SIGINT), as :mod:`curvature.cli` uses it.
EXIT_INTERRUPT = 130


def _interrupted_while_loading(signum, frame):
    """Ctrl-C before :func:`curvature.cli.main` runs: one line and exit 130, like Ctrl-C in it."""
    os.write(2, b"curvature: interrupted\n")
    os._exit(EXIT_INTERRUPT)


def install_loading_handler() -> bool:
    """Make Ctrl-C exit at once with one line and status 130 (unless SIGINT is not Python's default); True if done."""
    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:  # ignored, or someone else's handler
        return False
    signal.signal(signal.SIGINT, _interrupted_while_loading)
    return True


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script: the loading handler, then :func:`curvature.cli.main`; the exit status.

    For the console script and ``python -m curvature`` only: before returning, it freezes the heap so that the exit
    does not walk it (:func:`curvature._exit.leaving`); a program calls :func:`curvature.cli.main` instead."""
    installed = install_loading_handler()
    from .cli import main as cli_main

    if installed and signal.getsignal(signal.SIGINT) is _interrupted_while_loading:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # loaded: Ctrl-C is KeyboardInterrupt again
    from ._exit import leaving

    return leaving(cli_main(argv))  # the process exits next (curvature._exit)


if __name__ == "__main__":
    sys.exit(main())
