"""CI smoke: every user-facing make target runs, on tiny configs (issue 10).

Each target's command is read from the Makefile itself (``make -n <target> PY=<this python> CONFIG_DIR=tests/smoke
RESULTS_DIR=<tmp>``, the install stamp taken as up to date; tests/harness/smokeruns.py), so a broken Makefile line
fails here as well as a broken module.  The experiments' lines are run in this process (the session's shared smoke
runs, tests/conftest.py ``smoke_runs``: the module's ``main`` on the line's arguments, read by the experiments'
own tests too): in ``make test`` once each without rendering figures, in the slow tier (``make test-slow``, CI) a
second time, complete, with every figure checked.  A broken plugin over a previous output runs through make in
``make test``; ``SCHEMES=`` through make, ``make bench`` and ``make readme`` run as make's recipe shell runs them,
in subprocesses, in the slow tier.  Nothing is written into ``results/``, ``configs/`` or README.md.

Every target listed by ``make help`` is run except those of :data:`NOT_SMOKED` (which says why); a new target needs a
smoke config ``tests/smoke/<name>.yaml`` or a test of its own, else :func:`test_every_target_is_smoked` fails.  The
smoke configs ask for little work (:func:`test_smoke_configs_ask_for_little_work`, from the configs themselves).

Deselect with ``pytest -m "not smoke"``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import re
import shlex
import shutil
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from tests.harness.smokeruns import (
    MAKE,
    NOT_SMOKED,
    PY,
    ROOT,
    SMOKE,
    SPECIAL,
    Run,
    generic_targets,
    make_env,
    make_help_targets,
    make_recipe,
)

pytestmark = pytest.mark.smoke

SHELL = ["bash", "-euo", "pipefail", "-c"]  # the Makefile's SHELL and .SHELLFLAGS
if MAKE is None or shutil.which("bash") is None:
    pytest.skip("needs make and bash (the Makefile's shell)", allow_module_level=True)
TIMEOUT_S = 300  # one command; a hang fails instead of blocking the suite
#: Modules a target needs; without them its test is skipped with the reason.
NEEDS = {"leaderboard": ("igl", "pyvista", "pymeshlab")}
#: Tiny sizes for `make bench` (bench.run_bench hands one argv to every bench module).
BENCH_ARGS = "--rings 2000 --repeats 1 --n 2000 --repeat 1"
PLUGIN_SCHEMES = "G2 examples.quadric_fit:quadric_K"
#: The most a smoke config may ask for, per key, anywhere in it (patches per level, mesh sizes, trials, levels,
#: bootstrap resamples, optimiser starts and iterations); meshers' target edge lengths at least ``h.coarsest``.
MOST = {"M": 40, "N": 1000, "trials": 2, "n_levels": 4, "resamples": 100, "n_starts": 4, "max_iter": 20}
LEAST = {"h.coarsest": 0.4}


def smoke_command(target: str, line: str, out_parent: Path) -> tuple[str, Path, Path]:
    """`line` (``make -n <target> CONFIG_DIR=tests/smoke``) with its output folder replaced by one in `out_parent`.
    Returns the command, the smoke config and the output folder."""
    argv = shlex.split(line)
    assert argv[0] == PY, f"make {target}: the command does not start with $(PY): {line}"
    i = argv.index("--config") + 1
    cfg = Path(argv[i])
    assert cfg.parent == SMOKE and cfg.is_file(), f"make {target}: no smoke config {cfg} (add a tiny one)"
    j = argv.index("--out") + 1
    out = out_parent / Path(argv[j]).name
    argv[j] = str(out)
    return shlex.join(argv), cfg, out


def run(target: str, cmd: str, out: Path | None = None, cfg: Path | None = None) -> Run:
    """Run `cmd` as make's recipe shell does, from the repository root."""
    t0 = time.perf_counter()
    try:
        res = subprocess.run([*SHELL, cmd], cwd=ROOT, env=make_env(), capture_output=True, text=True,
                             timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return Run(target, cmd, out, cfg, -1, "", f"timed out after {TIMEOUT_S} s", TIMEOUT_S)
    return Run(target, cmd, out, cfg, res.returncode, res.stdout, res.stderr, time.perf_counter() - t0)


def snapshot(folder: Path) -> dict:
    """Every file under `folder` with its sha256 and mtime, and the names in its parent that contain its name
    (its temp folders ``.tmp-<name>-*``)."""
    files = {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
             for p in sorted(folder.rglob("*")) if p.is_file()}
    return {"files": files, "siblings": sorted(p.name for p in folder.parent.iterdir() if folder.name in p.name)}


def _smoke(smoke_runs, target: str, figures: bool = False) -> Run:
    missing = [m for m in NEEDS.get(target, ()) if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"make {target} needs {', '.join(missing)} (pip install 'discrete-curvature[peers]')")
    return smoke_runs(target, figures)


def _check_ok(r: Run):
    assert r.returncode == 0, r.why()
    assert "Traceback" not in r.stderr, r.why()


def _with_schemes(target: str, schemes: str, out_parent: Path) -> tuple[str, Path, Path]:
    """``make <target> SCHEMES=<schemes>`` on its smoke config, into `out_parent`: (command, config, output)."""
    (line,) = make_recipe(target, CONFIG_DIR=str(SMOKE), RESULTS_DIR=str(out_parent), SCHEMES=schemes)
    cmd, cfg, out = smoke_command(target, line, out_parent)
    # make exports SCHEMES as CURVATURE_SCHEMES (make -n does not print the environment)
    return f"CURVATURE_SCHEMES={shlex.quote(schemes)} {cmd}", cfg, out


# --- the targets --------------------------------------------------------------------------------


def test_every_target_is_smoked():
    """Every `make help` target is run here or named in NOT_SMOKED (with a reason)."""
    targets = make_help_targets()
    assert {"table1", "table2", "table2-large", "experiments", "bench", "readme"} <= set(targets), targets
    for target in targets:
        if target in NOT_SMOKED or target in SPECIAL:
            continue
        for line in make_recipe(target):
            assert "--config" in shlex.split(line), (
                f"make {target}: no --config in `{line}`; give it a test in tests/harness/test_make_targets.py "
                f"or a reason in NOT_SMOKED"
            )


@pytest.mark.parametrize("target", generic_targets())
def test_target_runs_on_its_smoke_config(smoke_runs, target):
    r = _smoke(smoke_runs, target)
    _check_ok(r)
    assert str(r.out) in r.stdout, f"no 'wrote {r.out}' line: {r.stdout[-500:]}"
    made = {p.name for p in r.out.iterdir()}
    assert made, f"make {target} wrote nothing into {r.out}"
    assert not {n for n in made if n.endswith(".png")}, "the fast smoke run renders no figure"
    expected = {n for n in _committed(r) if not n.endswith(".png")}  # the figures: test_target_renders_its_figures
    assert expected <= made, f"make {target}: missing {sorted(expected - made)} (results/{r.out.name} has them)"
    prov = json.loads((r.out / "provenance.json").read_text())
    assert Path(prov["config_path"]) == r.cfg, f"provenance.json names {prov['config_path']}, not the smoke config"
    import pandas as pd

    for csv in sorted(r.out.glob("*.csv")):  # every table parses (some are empty on tiny configs: table1 ratios.csv)
        assert len(pd.read_csv(csv).columns) > 0, f"{csv.name} has no columns"
    assert len(pd.read_csv(r.out / "summary.csv")) > 0, "summary.csv has no rows"
    assert not [p.name for p in r.out.parent.iterdir() if p.name.startswith(".")], "temp files left behind"


@pytest.mark.slow  # renders every figure of every target (two thirds of a smoke run's CPU time)
@pytest.mark.parametrize("target", generic_targets())
def test_target_renders_its_figures(smoke_runs, target):
    """The complete run of the target (figures rendered) writes what the fast one does, plus every figure of its
    committed results, each a PNG image that provenance.json lists."""
    r, fast = _smoke(smoke_runs, target, figures=True), _smoke(smoke_runs, target)
    _check_ok(r)
    _check_ok(fast)
    made = {p.name for p in r.out.iterdir()}
    figures = {n for n in made if n.endswith(".png")}
    assert figures, f"make {target} rendered no figure"
    if target == "compare":  # (no committed results: runs/compare is the user's)
        assert "scorecard.png" in figures
    assert {n for n in _committed(r) if n.endswith(".png")} <= figures, f"make {target}: a figure is missing"
    assert made - figures == {p.name for p in fast.out.iterdir()}
    assert figures <= set(json.loads((r.out / "provenance.json").read_text())["files"])
    assert not [p.name for p in r.out.parent.iterdir() if p.name.startswith(".")], "temp files left behind"
    import numpy as np
    from PIL import Image

    for name in sorted(figures):
        with Image.open(r.out / name) as im:
            assert im.format == "PNG" and min(im.size) >= 200, f"{name}: {im.format} {im.size}"
            assert np.unique(np.asarray(im.convert("L"))).size > 2, f"{name} is blank"


def _committed(r: Run) -> set[str]:
    """The file names of the committed results of `r`'s target (``results/<its folder name>``; read only)."""
    committed = ROOT / "results" / r.out.name
    if not committed.is_dir():
        return set()
    return {p.name for p in committed.iterdir() if p.is_file() and not p.name.startswith(".")}


@pytest.mark.parametrize("target", ["leaderboard", "table2", "table1"])
def test_a_redirected_target_prints_progress_lines_and_its_time(smoke_runs, target):
    """Its stderr is not a terminal here: lines of the shared reporter (curvature._progress), ending
    with one "<desc>: N tasks in T s" line per run of tasks."""
    from curvature._progress import LINE

    r = _smoke(smoke_runs, target)
    _check_ok(r)
    lines = [x for x in r.stderr.splitlines() if LINE.match(x)]
    assert lines and any(re.search(r": \d+ tasks? in \d+\.\d s$", x) for x in lines), r.stderr[-2000:]
    assert "\r" not in r.stderr  # no tqdm bar off a terminal


def test_experiments_target_runs_every_experiment():
    """`make experiments` is exactly the experiments' own recipes (each run above), in its order."""
    lines = make_recipe("experiments")
    assert len(lines) >= 7, lines
    modules = [re.search(r"-m experiments\.(?:studies\.)?(\w+)", line).group(1) for line in lines]
    assert set(modules) >= {"counterexample", "theorem41", "cubic", "surfaces", "noise", "valence3", "twomesh"}
    for module, line in zip(modules, lines):
        assert make_recipe(module) == [line]
        assert module in generic_targets()


@pytest.mark.slow  # make bench in a subprocess
def test_bench_runs_both_benchmarks_at_a_tiny_size():
    (bench,) = make_recipe("bench", BENCH_ARGS=BENCH_ARGS)
    if "--rings" not in shlex.split(bench):
        bench = f"{bench} {BENCH_ARGS}"
    r = run("bench", bench)
    _check_ok(r)
    assert "== bench.bench_rings" in r.stdout and "== bench.bench_mesh" in r.stdout, r.stdout
    assert "--rings=2000" in r.stdout and "rings/s" in r.stdout, "bench_rings did not take --rings 2000"
    if importlib.util.find_spec("igl") is not None:
        assert "random sphere: 2000 vertices" in r.stdout, "bench_mesh did not take --n 2000"
        assert "ratio ours/libigl" in r.stdout


@pytest.mark.slow  # make readme in subprocesses (tools.readme itself: tests/harness/test_readme.py)
def test_readme_splices_the_smoke_tables_into_a_copy(smoke_runs, tmp_path):
    """`make readme` on a copy of README.md next to (copies of) the smoke results; the real README is not touched."""
    results = tmp_path / "results"
    for t in generic_targets():  # README.md includes outputs of several targets
        if not [m for m in NEEDS.get(t, ()) if importlib.util.find_spec(m) is None]:
            r = smoke_runs(t)
            _check_ok(r)
            shutil.copytree(r.out, results / r.out.name)
    copy = tmp_path / "README.md"
    shutil.copyfile(ROOT / "README.md", copy)
    real = hashlib.sha256((ROOT / "README.md").read_bytes()).hexdigest()
    (line,) = make_recipe("readme", README=str(copy))
    argv = shlex.split(line)
    assert argv[0] == PY and argv[1:3] == ["-m", "tools.readme"], line
    if "--readme" not in argv:
        argv += ["--readme", str(copy)]
    assert str(copy) in argv, f"make readme would not write the copy: {line}"
    old = copy.read_text()
    r = run("readme", shlex.join(argv))
    _check_ok(r)
    new = copy.read_text()
    assert new != old
    for name in ("table1/table1.md", "table2/table2.md"):
        for text in (results / name).read_text().splitlines():
            if text.strip() and not text.startswith("#"):
                assert text in new, f"{name} line not spliced: {text!r}"
    check = run("readme", shlex.join(argv + ["--check"]))
    assert check.returncode == 0, check.why()
    assert hashlib.sha256((ROOT / "README.md").read_bytes()).hexdigest() == real, "README.md was changed"


# --- SCHEMES through make -------------------------------------------------------------------------


@pytest.mark.slow  # make and the experiment in a subprocess (a broken plugin through make: the next test)
def test_schemes_pass_through_make_to_an_experiment(tmp_path):
    """``make theorem41 SCHEMES="G2 examples.quadric_fit:quadric_K"`` replaces the config's schemes (a subprocess,
    as make runs it)."""
    cmd, cfg, out = _with_schemes("theorem41", PLUGIN_SCHEMES, tmp_path)
    r = run("theorem41", cmd, out, cfg)
    assert r.cmd.startswith("CURVATURE_SCHEMES='G2 examples.quadric_fit:quadric_K' "), r.cmd
    assert r.cmd.endswith("--schemes-env CURVATURE_SCHEMES"), r.cmd
    _check_ok(r)
    import pandas as pd

    s = pd.read_csv(r.out / "summary.csv").set_index("scheme")
    assert sorted(s.index) == ["G2", "quadric_K"]
    q = s.loc["quadric_K"]
    assert 0 < q["err_finest"] < q["err_coarsest"], q  # the plugin's own numbers, converging on smooth patches
    assert "quadric_K" in (r.out / "findings.md").read_text()


def test_a_broken_plugin_exits_2_with_one_line_and_keeps_the_previous_output(smoke_runs, tmp_path):
    """``make counterexample SCHEMES=nosuchmod:f`` over (a copy of) the output of a good run, in a subprocess: exit 2,
    one line, nothing touched."""
    good = smoke_runs("counterexample")
    _check_ok(good)
    cmd, cfg, out = _with_schemes("counterexample", "nosuchmod:f", tmp_path)
    shutil.copytree(good.out, out)
    before = snapshot(out)
    r = run("counterexample", cmd, out, cfg)
    after = snapshot(out)
    assert r.cmd.startswith("CURVATURE_SCHEMES=nosuchmod:f "), r.cmd
    assert r.cmd.endswith("--schemes-env CURVATURE_SCHEMES"), r.cmd
    assert r.returncode == 2, r.why()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "nosuchmod" in lines[0], r.stderr
    assert not r.stdout.strip(), r.stdout
    assert before["files"], "the good run wrote nothing"
    assert after == before, "the previous output (or its folder) was changed"


def _sizes(node, path=()):
    """``(dotted key, number)`` of every number in a config (lists of numbers: each of them), and every string."""
    if isinstance(node, dict):
        if node.get("enabled") is False:  # a switched-off part asks for nothing
            return
        for k, v in node.items():
            yield from _sizes(v, (*path, str(k)))
    elif isinstance(node, list):
        for v in node:
            yield from _sizes(v, path)
    else:
        yield ".".join(path), node


def _too_much(config: Path) -> list[str]:
    """What in `config` asks for more than a smoke run may (:data:`MOST`, :data:`LEAST`), or names a config that is
    not a smoke config (``make compare``'s per-target configs)."""
    found = []
    for key, value in _sizes(yaml.safe_load(config.read_text())):
        last = key.rsplit(".", 1)[-1]
        if isinstance(value, bool):
            continue
        if isinstance(value, (int, float)) and last in MOST and value > MOST[last]:
            found.append(f"{key}: {value} > {MOST[last]}")
        if isinstance(value, (int, float)) and any(key.endswith(k) for k in LEAST):
            bound = next(b for k, b in LEAST.items() if key.endswith(k))
            if value < bound:
                found.append(f"{key}: {value} < {bound}")
        if (isinstance(value, str) and value.endswith(".yaml") and Path(value).parent != Path("tests/smoke")
                and Path(value).parent != Path("configs/published")):  # the paper's values, not a run
            found.append(f"{key}: {value} is not a smoke config")
    return found


@pytest.mark.parametrize("target", generic_targets())
def test_smoke_configs_ask_for_little_work(target):
    """The work a smoke config asks for is bounded, read from the config (not timed: timings flake on a loaded
    machine): patches, mesh sizes, trials, levels, resamples (:data:`MOST`), and the full config of the same target
    (configs/) exceeds a bound, so the bounds tell a smoke config from a real one."""
    (line,) = make_recipe(target)
    full = ROOT / shlex.split(line)[shlex.split(line).index("--config") + 1]
    smoke = SMOKE / full.name
    assert not _too_much(smoke), f"tests/smoke/{smoke.name} is not tiny: {_too_much(smoke)}"
    assert _too_much(full), f"configs/{full.name} is within the smoke bounds: they no longer tell a smoke config apart"
