"""Run every benchmark module ``bench/bench_*.py`` in turn (``make bench``).

Each module exposes ``main(argv=None) -> int``; a non-zero return fails the run.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import bench


def main(argv: list[str] | None = None) -> int:
    names = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    status = 0
    for name in names:
        print(f"== bench.{name}", flush=True)
        status |= int(importlib.import_module(f"bench.{name}").main(argv) or 0)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
