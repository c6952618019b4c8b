"""The one thread runner of the library (blocks of rings, blocks of a mesh's vertices)."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

__all__ = ["run_blocks"]


def run_blocks(fn, tasks, n_threads: int | None) -> list:
    """``[fn(*t) for t in tasks]``, on ``n_threads`` threads (default ``min(2, cpu_count)``); order kept.

    The one thread runner of the library (rings and meshes): numpy releases the
    GIL, and a task's result never depends on the thread count.
    """
    tasks = list(tasks)
    if n_threads is None:
        n_threads = min(2, os.cpu_count() or 1)
    if n_threads <= 1 or len(tasks) <= 1:
        return [fn(*t) for t in tasks]
    with ThreadPoolExecutor(max_workers=min(n_threads, len(tasks))) as pool:
        return list(pool.map(lambda t: fn(*t), tasks))
