"""Whether a process is still running, read from /proc (Linux): for the tests that check that no process outlives
the one that started it (tests/harness/test_harness_safety.py, tests/lib/test_meshlab_server.py)."""

from __future__ import annotations

import time
from pathlib import Path


def alive(pid: int) -> bool:
    """Whether `pid` is running: it has a /proc entry and is not a zombie (dead, not yet waited for)."""
    try:
        state = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "\nState:\tZ" not in state


def wait_gone(pids, timeout: float = 10.0) -> list[int]:
    """Wait up to `timeout` seconds for every pid of `pids` to be gone; the ones still alive."""
    deadline = time.monotonic() + timeout
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return [p for p in pids if alive(p)]
