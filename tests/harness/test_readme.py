"""README.md shows the committed results, spliced in by `make readme`, never typed."""

from pathlib import Path

import pytest

from tools import readme

ROOT = Path(__file__).resolve().parents[2]


def test_readme_tables_match_results():
    text = (ROOT / "README.md").read_text()
    assert readme.BLOCK.search(text), "README.md has no include blocks"
    assert readme.render(text, ROOT) == text, "README.md is out of date with results/: run `make readme`"


def test_render_replaces_block_and_demotes_headings(tmp_path):
    (tmp_path / "r.md").write_text("# Title\n\n| a |\n")
    src = "x\n<!-- include: r.md -->\nstale\n<!-- end include -->\ny\n"
    assert readme.render(src, tmp_path) == "x\n<!-- include: r.md -->\n### Title\n\n| a |\n<!-- end include -->\ny\n"


def test_missing_include_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="nope.md"):
        readme.render("<!-- include: nope.md -->\n<!-- end include -->", tmp_path)
