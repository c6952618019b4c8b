"""Splice generated result files into README.md (``make readme``).

README.md holds blocks of the form::

    <!-- include: results/table1/table1.md -->
    ...generated text...
    <!-- end include -->

This script replaces each block's body with the named file (headings demoted
by two levels so they nest under the README's sections), so the tables shown
in the README are the committed results, never typed by hand.  ``--check``
exits non-zero if README.md is out of date (the test suite runs it).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- include: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- end include -->)", re.S)


def _demote(text: str, levels: int = 2) -> str:
    return re.sub(r"^(#+) ", lambda m: "#" * min(6, len(m.group(1)) + levels) + " ", text, flags=re.M)


def render(readme: str, root: Path = ROOT) -> str:
    """Return `readme` with every include block refreshed from the files under `root`."""

    def sub(m: re.Match) -> str:
        path = root / m.group("path")
        if not path.is_file():
            raise ValueError(f"README.md: include {m.group('path')!r} does not exist (run its make target)")
        body = _demote(path.read_text().strip()) + "\n"
        return m.group(1) + body + m.group(4)

    return BLOCK.sub(sub, readme)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.readme", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only check that README.md is up to date")
    ap.add_argument("--readme", default=str(ROOT / "README.md"))
    args = ap.parse_args(argv)
    path = Path(args.readme)
    try:
        old = path.read_text()
        new = render(old, path.parent)
    except (OSError, ValueError) as exc:
        print(f"readme: error: {exc}", file=sys.stderr)
        return 2
    if args.check:
        if new != old:
            print("readme: README.md is out of date with results/; run `make readme`", file=sys.stderr)
            return 1
        return 0
    if new != old:
        path.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
