"""Shared fixtures."""

from __future__ import annotations

import sys

import pytest

#: Prefix of the hand-written plugin schemes (tests/plugins/handwritten.py): ``PLUGIN + "G1_copy"``.
PLUGIN = "tests.plugins.handwritten:"


@pytest.fixture
def handwritten():
    """The hand-written plugin schemes' prefix; they are unregistered afterwards."""
    yield PLUGIN
    mod = sys.modules.get("tests.plugins.handwritten")
    if mod is not None:
        mod.unregister()
