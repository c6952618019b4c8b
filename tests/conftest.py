"""Shared fixtures."""

from __future__ import annotations

import signal
import sys

import pytest

# Started in the background (nohup, `cmd &` from a script, some CI runners), this process and every child
# it starts would ignore SIGINT, and the Ctrl-C tests would test nothing. Take Ctrl-C back, as a terminal
# would give it: children then start with the default disposition (Python's KeyboardInterrupt).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: Prefix of the hand-written plugin schemes (tests/plugins/handwritten.py): ``PLUGIN + "G1_copy"``.
PLUGIN = "tests.plugins.handwritten:"


@pytest.fixture
def handwritten():
    """The hand-written plugin schemes' prefix; they are unregistered afterwards."""
    yield PLUGIN
    mod = sys.modules.get("tests.plugins.handwritten")
    if mod is not None:
        mod.unregister()
