"""The documentation site builds with warnings as errors, has a page per experiment (generated from results/,
never typed) and an API entry for every public name; the docstring examples run as doctests."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import curvature
import experiments

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.xdist_group("docs")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "tools.docs", "--out", str(out)], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, f"make docs failed (strict: warnings are errors):\n{r.stderr[-4000:]}"
    assert not list(ROOT.glob(".docs-*")), "the temporary source folder was left in the repository"
    return out


@pytest.mark.slow  # builds the site (make docs, strict)
def test_every_experiment_has_a_generated_page_with_its_figures_and_findings(site):
    from tools.docs import experiments

    found = experiments()
    names = {folder.name for _, _, folder in found}
    assert {"table1", "table2", "leaderboard", "counterexample", "noise"} <= names, names
    for target, _, folder in found:
        page = (site / "experiments" / folder.name / "index.html").read_text()
        assert f"make {target}" in page
        for fig in folder.glob("*.png"):
            assert f'src="{fig.name}"' in page and (site / "experiments" / folder.name / fig.name).is_file()
        findings = folder / "findings.md"
        if findings.is_file():  # a line of the generated findings appears on the page
            line = next(x for x in findings.read_text().splitlines() if len(x) > 40 and not x.startswith(("#", "|")))
            words = re.findall(r"[A-Za-z]{5,}", line)[:4]
            assert all(w in page for w in words), (folder.name, words)


@pytest.mark.slow  # builds the site (make docs, strict)
def test_the_api_reference_documents_every_public_name(site):
    page = (site / "api" / "index.html").read_text()
    missing = [n for n in curvature.__all__ if n != "__version__" and f'id="curvature.{n}"' not in page]
    assert not missing, missing
    for mod in (curvature.generate, curvature.sampling):
        missing = [n for n in mod.__all__ if f'id="{mod.__name__}.{n}"' not in page]
        assert not missing, (mod.__name__, missing)


@pytest.mark.slow  # builds the site (make docs, strict)
def test_the_site_has_the_guide_pages(site):
    for page in ("quickstart", "library", "cli", "own-scheme", "changelog"):
        assert (site / page / "index.html").is_file(), page
    assert "discrete-curvature" in (site / "quickstart" / "index.html").read_text()
    assert curvature.__version__ in (site / "changelog" / "index.html").read_text()


def _modules(package) -> list[str]:
    return [package.__name__, *(m.name for m in pkgutil.walk_packages(package.__path__, package.__name__ + "."))]


@pytest.mark.parametrize("name", sorted(_modules(curvature) + _modules(experiments)))
def test_docstring_examples_run(name):
    from curvature import schemes

    mod = importlib.import_module(name)  # what importing registers (curvature.peers' adapters) stays registered
    before = set(schemes._REGISTRY)
    try:
        result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    finally:  # an example that registers a scheme (curvature.scheme's) leaves the registry as it was
        for key in set(schemes._REGISTRY) - before:
            del schemes._REGISTRY[key]
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} doctest examples failed"
