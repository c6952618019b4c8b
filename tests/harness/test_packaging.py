"""Packaging: a clean ``pip install .`` (no extras, in a new venv, from the package index pip is configured with)
gives a working library and ``curvature`` command under the distribution name, holds the library only, and
everything that needs an extra says which one; the version has one source."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

import curvature
from curvature._version import DISTRIBUTION

ROOT = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.xdist_group("packaging"), pytest.mark.slow]  # a clean venv and pip install


def _run(*cmd, cwd=None, check=True):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=cwd, timeout=600)
    if check and r.returncode:
        raise AssertionError(f"{cmd} exited {r.returncode}: {r.stderr[-2000:]}")
    return r


@pytest.fixture(scope="module")
def clean_install(tmp_path_factory):
    """A venv with ``pip install <copy of the source>`` and no extras: (python, curvature command, work folder)."""
    tmp = tmp_path_factory.mktemp("clean")
    src = tmp / "src"  # a copy, so that the build writes nothing into the repository
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "curvature", src / "curvature", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "experiments", src / "experiments", ignore=shutil.ignore_patterns("__pycache__"))
    env_dir = tmp / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    py = env_dir / "bin" / "python"
    r = _run(py, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(src), check=False)
    if r.returncode and re.search(r"No matching distribution|Could not find a version|Network|resolve", r.stderr):
        pytest.skip(f"the package index is not reachable: {r.stderr.strip().splitlines()[-1]}")
    assert r.returncode == 0, r.stderr[-2000:]
    work = tmp / "work"
    work.mkdir()
    V, F = curvature.generate.icosphere(2)
    (work / "sphere.obj").write_text("".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in V.tolist())
                                     + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F.tolist()))
    return py, env_dir / "bin" / "curvature", work


def test_the_clean_install_has_the_library_and_the_command_only(clean_install):
    py, _, work = clean_install
    r = _run(py, "-c", "import importlib.metadata as m, curvature, sys; "
             f"d = m.distribution({DISTRIBUTION!r}); "
             "print(d.version, curvature.__version__); "
             "print(sorted({f.parts[0] for f in d.files if f.suffix == '.py'})); "
             "print(sorted(m.packages_distributions().get('experiments', [])))", cwd=work)
    version, top, owners = r.stdout.splitlines()
    assert version.split() == [curvature.__version__, curvature.__version__]
    assert top == "['curvature']"  # no top-level experiments (nor bench, tools) in site-packages
    assert owners == "[]"
    assert _run(py, "-c", "import experiments", cwd=work, check=False).returncode != 0


def test_the_clean_install_computes_and_writes(clean_install):
    py, cli, work = clean_install
    r = _run(py, "-c", "import curvature; V, F = curvature.generate.icosphere(3); "
             "print(abs(curvature.gaussian_curvature(V, F) - 1).max() < 0.05, "
             "abs(curvature.mean_curvature(V, F) - 1).max() < 0.05)", cwd=work)
    assert r.stdout.split() == ["True", "True"]
    r = _run(cli, "sphere.obj", "--out", "v.vtu", cwd=work)
    assert "H1_signed" in r.stdout and (work / "v.vtu").exists()
    _run(cli, "sphere.obj", "--out", "v.ply", cwd=work)
    assert _run(cli, "--version", cwd=work).stdout.strip() == f"curvature {curvature.__version__}"


@pytest.mark.parametrize("argv, extra", [
    (["sphere.obj", "--plot", "m.png"], "plot"),
    (["sphere.obj", "--out", "m.vtp"], "vtk"),
    (["missing.obj", "--plot", "m.png"], "plot"),  # checked before the mesh is read
])
def test_the_clean_install_names_the_missing_extra_in_one_line(clean_install, argv, extra):
    _, cli, work = clean_install
    r = _run(cli, *argv, cwd=work, check=False)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and f"pip install '{DISTRIBUTION}[{extra}]'" in r.stderr, r.stderr
    assert not (work / argv[-1]).exists()


def test_the_clean_install_peer_schemes_name_the_peers_extra(clean_install):
    _, cli, work = clean_install
    r = _run(cli, "sphere.obj", "--scheme", "igl_H", cwd=work, check=False)
    # a scheme that raises is exit 2 (the command's rule for misbehaving schemes), its one line naming the extra
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert f"pip install '{DISTRIBUTION}[peers]'" in r.stderr, r.stderr


def test_the_version_has_one_source():
    text = (ROOT / "pyproject.toml").read_text()
    project = text.split("[project]", 1)[1].split("\n[", 1)[0]
    assert re.search(r'^dynamic = \["version"\]', project, re.M) and not re.search(r"^version\s*=", project, re.M)
    assert 'version = {attr = "curvature._version.__version__"}' in text
    assert re.search(rf'^name = "{DISTRIBUTION}"', text, re.M)
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(rf'^version: "?{re.escape(curvature.__version__)}"?$', cff, re.M), "CITATION.cff version"
    changelog = (ROOT / "CHANGELOG.md").read_text()
    first = re.search(r"^## \[?(\d+\.\d+\.\d+)", changelog, re.M)
    assert first and first.group(1) == curvature.__version__, "the newest CHANGELOG.md entry is the version"
    assert sys.modules["curvature"].__version__ == curvature.__version__
