"""Build the documentation site (``make docs``): MkDocs Material, API pages by mkdocstrings from the docstrings.

The hand-written pages live in ``docs/``.  The experiment pages are generated, never typed: one page per make
target whose ``## description`` the Makefile gives and whose results folder exists (``results/<target>``, with
``-`` read as ``_``), in the Makefile's order.  Each page is the optional prose ``docs/experiments/<name>.md``,
then every generated Markdown file of the folder (``findings.md`` first, headings nested under the page), then
every figure, then the data files as downloads.  A new experiment therefore gets its page by having a make
target and results.

The site is built from a temporary copy of ``docs/`` with ``mkdocs build --strict`` (warnings are errors).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = re.compile(r"^(?P<name>[a-zA-Z0-9_-]+):[^#\n]*## (?P<desc>.+)$", re.M)
#: Result files shown as text (in this order first), figures, and data offered for download.
TEXT_FIRST = ("findings.md",)
FIGURES = (".png", ".svg")
DATA = (".csv", ".json", ".tex")


def experiments(makefile: Path = ROOT / "Makefile", results: Path = ROOT / "results") -> list[tuple[str, str, Path]]:
    """``(target, description, results folder)`` of every make target with a results folder, in Makefile order."""
    found = []
    for m in TARGET.finditer(makefile.read_text()):
        folder = results / m.group("name").replace("-", "_")
        if folder.is_dir() and any(folder.iterdir()):
            found.append((m.group("name"), m.group("desc").strip(), folder))
    return found


def _demote(text: str, levels: int) -> str:
    return re.sub(r"^(#+) ", lambda m: "#" * min(6, len(m.group(1)) + levels) + " ", text, flags=re.M)


def experiment_page(target: str, desc: str, folder: Path, prose: Path | None) -> str:
    """The Markdown of one experiment's page (its files are copied beside it)."""
    lines = [f"# `make {target}`", "", f"*{desc}* Generated from `results/{folder.name}/` by `make docs`; "
             f"`make {target}` regenerates it.", ""]
    if prose is not None and prose.is_file():
        lines += [prose.read_text().strip(), ""]
    texts = sorted((p for p in folder.glob("*.md")), key=lambda p: (p.name not in TEXT_FIRST, p.name))
    for p in texts:
        lines += [f"## {p.name}", "", _demote(p.read_text().strip(), 2), ""]
    figures = sorted(p for p in folder.iterdir() if p.suffix in FIGURES)
    if figures:
        lines += ["## Figures", ""]
        lines += [f"![{p.stem}]({p.name})\n" for p in figures]
    data = sorted(p for p in folder.iterdir() if p.suffix in DATA)
    if data:
        lines += ["## Data", "", *[f"- [{p.name}]({p.name})" for p in data], ""]
    return "\n".join(lines).rstrip() + "\n"


def render(src: Path, root: Path = ROOT) -> list[str]:
    """Write the site's sources into `src` (a copy of ``docs/`` plus the experiment pages); return the nav
    entries of the experiment pages."""
    shutil.copytree(root / "docs", src, dirs_exist_ok=True, ignore=shutil.ignore_patterns("experiments"))
    nav = []
    for target, desc, folder in experiments(root / "Makefile", root / "results"):
        page_dir = src / "experiments" / folder.name
        page_dir.mkdir(parents=True, exist_ok=True)
        for p in folder.iterdir():
            if p.is_file() and (p.suffix in FIGURES or p.suffix in DATA):
                shutil.copy2(p, page_dir / p.name)
        prose = root / "docs" / "experiments" / f"{folder.name}.md"
        (page_dir / "index.md").write_text(experiment_page(target, desc, folder, prose))
        nav.append(f"      - 'make {target}': experiments/{folder.name}/index.md")
    return nav


def build(out: Path, root: Path = ROOT) -> int:
    """Build the site into `out` with ``mkdocs build --strict``; returns mkdocs' exit status."""
    with tempfile.TemporaryDirectory(prefix=".docs-", dir=root) as tmp:
        src = Path(tmp) / "docs"
        nav = render(src, root)
        config = (root / "mkdocs.yml").read_text()
        if "  # experiments: generated\n" not in config:
            raise ValueError("mkdocs.yml: no '  # experiments: generated' line under nav: to put the pages at")
        config = config.replace("  # experiments: generated\n", "  - Experiments:\n" + "".join(f"{n}\n" for n in nav))
        config = config.replace("docs_dir: docs", f"docs_dir: {src}")
        (Path(tmp) / "mkdocs.yml").write_text(config)
        path = os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])
        env = dict(os.environ, NO_MKDOCS_2_WARNING="1", PYTHONPATH=path)
        cmd = [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "-f", str(Path(tmp) / "mkdocs.yml"),
               "-d", str(out.resolve())]
        return subprocess.run(cmd, cwd=root, env=env).returncode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.docs", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "site"), help="folder of the built site (default: site/)")
    args = ap.parse_args(argv)
    try:
        import mkdocs  # noqa: F401
        import mkdocstrings  # noqa: F401
    except ImportError as exc:
        print(f"docs: {exc.name} is missing, from the 'docs' extra: pip install -e '.[docs]' (make install does it)",
              file=sys.stderr)
        return 2
    try:
        code = build(Path(args.out))
    except (OSError, ValueError) as exc:
        print(f"docs: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("docs: interrupted", file=sys.stderr)
        return 130
    if code == 0:
        print(f"wrote {args.out}")
    else:
        print(f"docs: mkdocs build --strict failed (exit {code}); its warnings are above", file=sys.stderr)
    return 1 if code else 0


if __name__ == "__main__":
    sys.exit(main())
