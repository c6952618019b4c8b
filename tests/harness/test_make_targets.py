"""CI smoke: every user-facing make target runs, on tiny configs, inside ``make test`` (issue 10).

Each target's command is read from the Makefile itself (``make -n <target> PY=<this python>``, the
install stamp taken as up to date), so a broken Makefile line fails here as well as a broken module.
The recipe's ``--config configs/<name>.yaml`` and ``--out results/<name>`` are replaced by
``tests/smoke/<name>.yaml`` and a folder under pytest's tmp_path (``<tmp>/results/<name>``); the
Makefile variables ``CONFIG_DIR``, ``RESULTS_DIR``, ``BENCH_ARGS`` and ``README`` are passed too, so
once the Makefile honours them the command runs exactly as make prints it.  Nothing is written into
``results/``, ``configs/`` or README.md.

Every target listed by ``make help`` is run except ``help``, ``install``, ``test`` and ``clean``
(:data:`NOT_SMOKED` says why); a new target needs a smoke config ``tests/smoke/<name>.yaml`` or a
test of its own, else :func:`test_every_target_is_smoked` fails.  ``leaderboard`` runs the command of
:data:`PENDING` until the Makefile has the target (then the Makefile's).  The runs go two at a time
(the machine's two cores) in one module fixture; the tests then check each run.

Deselect with ``pytest -m "not smoke"``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

pytestmark = pytest.mark.smoke

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "tests" / "smoke"
PY = sys.executable
MAKE = shutil.which("make")
STAMP = ".venv/.installed"  # the Makefile's $(STAMP): taken as up to date, so `make -n` prints no install
SHELL = ["bash", "-euo", "pipefail", "-c"]  # the Makefile's SHELL and .SHELLFLAGS
if MAKE is None or shutil.which("bash") is None:
    pytest.skip("needs make and bash (the Makefile's shell)", allow_module_level=True)
WORKERS = max(1, min(2, os.cpu_count() or 1))
TIMEOUT_S = 300  # one command; a hang fails instead of blocking the suite
BUDGET_CPU_S = 60.0  # CPU seconds of all runs: the 30 s on 2 cores

#: make targets not run here, and why.
NOT_SMOKED = {
    "help": "prints the target list (read by test_every_target_is_smoked)",
    "install": "creates the venv the suite already runs in",
    "test": "is this suite",
    "clean": "deletes the venv",
}
#: Targets with a test of their own rather than the generic `--config/--out` run.
SPECIAL = {"experiments", "bench", "readme"}
#: Modules a target needs; without them its test is skipped with the reason.
NEEDS = {"leaderboard": ("igl", "pyvista", "pymeshlab")}
#: Targets the Makefile does not have yet: the command they will run (as the other experiments do).
PENDING = {
    "leaderboard": "$(PY) -m experiments.studies.leaderboard --config configs/leaderboard.yaml --out results/leaderboard",
}
#: The slowest smoke runs (~3-7 s each here), started first.
SLOW_FIRST = ("leaderboard", "table2", "table2-large", "valence3", "surfaces", "noise")
#: Tiny sizes for `make bench` (bench.run_bench hands one argv to every bench module).
BENCH_ARGS = "--rings 2000 --repeats 1 --n 2000 --repeat 1"
PLUGIN_SCHEMES = "G2 examples.quadric_fit:quadric_K"


def _env() -> dict:
    """The environment of the runs, without the outer make's flags and variables (``make test X=1``)."""
    env = dict(os.environ)
    for key in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES", "GNUMAKEFLAGS"):
        env.pop(key, None)
    return env


def make_help_targets() -> list[str]:
    """The targets ``make help`` lists, in its order."""
    res = subprocess.run([MAKE, "--no-print-directory", "help"], cwd=ROOT, env=_env(), capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, f"make help failed: {res.stderr.strip()}"
    return [line.split()[0] for line in res.stdout.splitlines() if line.strip()]


def make_recipe(target: str, **variables: str) -> list[str]:
    """The command lines ``make -n <target>`` prints (``PY`` = this interpreter), one per recipe line."""
    argv = [MAKE, "-n", "--no-print-directory", "-o", STAMP, target, f"PY={PY}"]
    argv += [f"{k}={v}" for k, v in variables.items()]
    res = subprocess.run(argv, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, f"make -n {target}: {res.stderr.strip()}"
    lines = [line for line in res.stdout.splitlines() if line.strip()]
    assert lines, f"make -n {target} prints no command"
    return lines


def _option(argv: list[str], option: str, target: str) -> tuple[int, str]:
    """Index and value of `option` in `argv` (``--config x``, not ``--config=x``); the test fails without it."""
    for i, a in enumerate(argv[:-1]):
        if a == option:
            return i + 1, argv[i + 1]
    pytest.fail(f"make {target}: the command has no `{option} <path>`: {shlex.join(argv)}")


def smoke_command(target: str, line: str, out_parent: Path, results_var: Path) -> tuple[str, Path, Path]:
    """`line` with its config replaced by ``tests/smoke/<same name>`` and its output folder by one in `out_parent`.

    The recipe must name ``configs/<name>`` and ``results/<name>`` (or, once the Makefile honours
    ``CONFIG_DIR``/``RESULTS_DIR``, the smoke folder and `results_var`).  Returns the command, the
    smoke config and the output folder.
    """
    argv = shlex.split(line)
    assert argv[0] == PY, f"make {target}: the command does not start with $(PY): {line}"
    i, old_cfg = _option(argv, "--config", target)
    cfg = SMOKE / Path(old_cfg).name
    assert str(Path(old_cfg).parent) in ("configs", str(SMOKE)), f"make {target}: --config {old_cfg} is not in configs/"
    assert (ROOT / old_cfg).is_file(), f"make {target}: its config {old_cfg} does not exist"
    assert cfg.is_file(), f"make {target}: no smoke config {cfg.relative_to(ROOT)} (add a tiny one)"
    argv[i] = str(cfg)
    j, old_out = _option(argv, "--out", target)
    assert str(Path(old_out).parent) in ("results", str(results_var)), f"make {target}: --out {old_out} is not in results/"
    out = out_parent / Path(old_out).name
    argv[j] = str(out)
    return shlex.join(argv), cfg, out


@dataclass
class Run:
    """One command and what it did."""

    target: str
    cmd: str
    out: Path | None
    cfg: Path | None
    returncode: int
    stdout: str
    stderr: str
    seconds: float

    def why(self) -> str:
        return f"`{self.cmd}` exited {self.returncode}; stderr:\n{self.stderr[-3000:]}\nstdout:\n{self.stdout[-1500:]}"


def run(target: str, cmd: str, out: Path | None = None, cfg: Path | None = None) -> Run:
    """Run `cmd` as make's recipe shell does, from the repository root."""
    t0 = time.perf_counter()
    try:
        res = subprocess.run([*SHELL, cmd], cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired as exc:
        return Run(target, cmd, out, cfg, -1, "", f"timed out after {TIMEOUT_S} s", TIMEOUT_S)
    return Run(target, cmd, out, cfg, res.returncode, res.stdout, res.stderr, time.perf_counter() - t0)


def snapshot(folder: Path) -> dict:
    """Every file under `folder` with its sha256 and mtime, and the names in its parent that contain its name
    (its temp folders ``.tmp-<name>-*``; the other targets write next to it at the same time)."""
    files = {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
             for p in sorted(folder.rglob("*")) if p.is_file()}
    return {"files": files, "siblings": sorted(p.name for p in folder.parent.iterdir() if folder.name in p.name)}


def generic_targets() -> list[str]:
    """The targets run as ``--config/--out`` commands: every `make help` target but the special ones."""
    names = [t for t in make_help_targets() if t not in NOT_SMOKED and t not in SPECIAL]
    return names + [t for t in PENDING if t not in names]


def recipe_of(target: str, **variables) -> list[str]:
    if target in PENDING and target not in make_help_targets():
        return [PENDING[target].replace("$(PY)", shlex.quote(PY))]
    return make_recipe(target, **variables)


def _children_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes so far."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """Run every target (and the --schemes checks) two at a time; ``{name: Run}`` plus ``"_wall"``."""
    tmp = tmp_path_factory.mktemp("smoke")
    results = tmp / "results"
    results.mkdir()
    variables = {"CONFIG_DIR": str(SMOKE), "RESULTS_DIR": str(results)}
    jobs, broken_recipes = {}, {}

    def build(name: str, target: str, out_parent: Path, **extra) -> None:
        """jobs[name] = (command, output folder, smoke config) from ``make -n target``; a broken recipe
        is recorded in broken_recipes and fails that name's test, not the fixture."""
        try:
            lines = recipe_of(target, **variables, **extra)
            assert len(lines) == 1, f"make {target}: expected one command, got {lines}"
            cmd, cfg, out = smoke_command(target, lines[0], out_parent, results)
            if "SCHEMES" in extra:  # make exports it as CURVATURE_SCHEMES (make -n does not print the environment)
                cmd = f"CURVATURE_SCHEMES={shlex.quote(extra['SCHEMES'])} {cmd}"
            jobs[name] = (cmd, out, cfg)
        except (AssertionError, pytest.fail.Exception) as exc:
            broken_recipes[name] = str(exc).splitlines()[0]
            jobs[name] = None

    for target in generic_targets():
        missing = [m for m in NEEDS.get(target, ()) if importlib.util.find_spec(m) is None]
        if missing:
            jobs[target] = None  # skipped by its test
            continue
        build(target, target, results)
    build("schemes", "theorem41", tmp / "plugin", SCHEMES=PLUGIN_SCHEMES)
    # the broken plugin goes into counterexample's smoke output, after its good run
    build("broken", "counterexample", results, SCHEMES="nosuchmod:f")
    good, bad = jobs.pop("counterexample", None), jobs.pop("broken")

    (bench,) = make_recipe("bench", BENCH_ARGS=BENCH_ARGS)
    if "--rings" not in shlex.split(bench):
        bench = f"{bench} {BENCH_ARGS}"
    jobs["bench"] = (bench, None, None)

    def good_then_broken():
        if good is None:
            return None, None
        first = run("counterexample", *good)
        if first.returncode != 0 or bad is None:
            return first, None
        assert bad[1] == good[1], (bad, good)
        before = snapshot(good[1])
        second = run("counterexample", *bad)
        return first, (before, second, snapshot(good[1]))

    # longest first, so that two workers finish together
    order = sorted(jobs, key=lambda name: SLOW_FIRST.index(name) if name in SLOW_FIRST else len(SLOW_FIRST))
    t0, c0 = time.perf_counter(), _children_cpu()
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        futures = {name: pool.submit(run, name, *jobs[name]) for name in order if jobs[name] is not None}
        chain = pool.submit(good_then_broken)
        runs = {name: f.result() for name, f in futures.items()}
        first, broken = chain.result()
        if first is not None:
            runs["counterexample"] = first
        if broken is not None:
            runs["broken"] = broken
    runs["_wall"], runs["_cpu"] = time.perf_counter() - t0, _children_cpu() - c0
    runs["_skipped"] = [name for name, job in jobs.items() if job is None and name not in broken_recipes]
    runs["_broken_recipes"] = broken_recipes
    runs["_results"] = results
    timings = ", ".join(f"{n} {r.seconds:.1f}" for n, r in runs.items() if isinstance(r, Run))
    print(f"\nsmoke: {runs['_wall']:.1f} s wall on {WORKERS} workers, {runs['_cpu']:.1f} s CPU; "
          f"wall seconds per run: {timings}")
    return runs


def _check_ok(r: Run):
    assert r.returncode == 0, r.why()
    assert "Traceback" not in r.stderr, r.why()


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
def test_target_runs_on_its_smoke_config(smoke, target):
    if target in smoke["_broken_recipes"]:
        pytest.fail(smoke["_broken_recipes"][target])
    if target in smoke["_skipped"]:
        pytest.skip(f"make {target} needs {', '.join(NEEDS[target])} (pip install curvature[peers])")
    r = smoke[target]
    _check_ok(r)
    assert str(r.out) in r.stdout, f"no 'wrote {r.out}' line: {r.stdout[-500:]}"
    made = {p.name for p in r.out.iterdir()}
    assert made, f"make {target} wrote nothing into {r.out}"
    committed = ROOT / "results" / r.out.name
    if committed.is_dir():  # the same outputs as the committed results (read only)
        expected = {p.name for p in committed.iterdir() if p.is_file() and not p.name.startswith(".")}
        assert expected <= made, f"make {target}: missing {sorted(expected - made)} (results/{r.out.name} has them)"
    prov = json.loads((r.out / "provenance.json").read_text())
    assert Path(prov["config_path"]) == r.cfg, f"provenance.json names {prov['config_path']}, not the smoke config"
    import pandas as pd

    for csv in sorted(r.out.glob("*.csv")):  # every table parses (some are empty on tiny configs: table1 ratios.csv)
        assert len(pd.read_csv(csv).columns) > 0, f"{csv.name} has no columns"
    assert len(pd.read_csv(r.out / "summary.csv")) > 0, "summary.csv has no rows"
    assert not [p.name for p in r.out.parent.iterdir() if p.name.startswith(".")], "temp files left behind"


def test_experiments_target_runs_every_experiment():
    """`make experiments` is exactly the experiments' own recipes (each run above), in its order."""
    lines = make_recipe("experiments")
    assert len(lines) >= 7, lines
    modules = [re.search(r"-m experiments\.(?:studies\.)?(\w+)", line).group(1) for line in lines]
    assert set(modules) >= {"counterexample", "theorem41", "cubic", "surfaces", "noise", "valence3", "twomesh"}
    for module, line in zip(modules, lines):
        assert make_recipe(module) == [line]
        assert module in generic_targets()


def test_bench_runs_both_benchmarks_at_a_tiny_size(smoke):
    r = smoke["bench"]
    _check_ok(r)
    assert "== bench.bench_rings" in r.stdout and "== bench.bench_mesh" in r.stdout, r.stdout
    assert "--rings=2000" in r.stdout and "rings/s" in r.stdout, "bench_rings did not take --rings 2000"
    if importlib.util.find_spec("igl") is not None:
        assert "random sphere: 2000 vertices" in r.stdout, "bench_mesh did not take --n 2000"
        assert "ratio ours/libigl" in r.stdout


def test_readme_splices_the_smoke_tables_into_a_copy(smoke):
    """`make readme` on a copy of README.md next to the smoke results; the real README is not touched."""
    results = smoke["_results"]
    for t in ("table1", "table2"):
        _check_ok(smoke[t])
    copy = results.parent / "README.md"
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


def test_schemes_pass_through_make_to_an_experiment(smoke):
    """``make theorem41 SCHEMES="G2 examples.quadric_fit:quadric_K"`` replaces the config's schemes."""
    if "schemes" in smoke["_broken_recipes"]:
        pytest.fail(smoke["_broken_recipes"]["schemes"])
    r = smoke["schemes"]
    assert r.cmd.startswith("CURVATURE_SCHEMES='G2 examples.quadric_fit:quadric_K' "), r.cmd
    assert r.cmd.endswith("--schemes-env CURVATURE_SCHEMES"), r.cmd
    _check_ok(r)
    import pandas as pd

    s = pd.read_csv(r.out / "summary.csv").set_index("scheme")
    assert sorted(s.index) == ["G2", "quadric_K"]
    q = s.loc["quadric_K"]
    assert 0 < q["err_finest"] < q["err_coarsest"], q  # the plugin's own numbers, converging on smooth patches
    assert "quadric_K" in (r.out / "findings.md").read_text()


def test_a_broken_plugin_exits_2_with_one_line_and_keeps_the_previous_output(smoke):
    """``make counterexample SCHEMES=nosuchmod:f`` over the output of a good run: exit 2, one line, nothing touched."""
    if "broken" in smoke["_broken_recipes"]:
        pytest.fail(smoke["_broken_recipes"]["broken"])
    _check_ok(smoke["counterexample"])
    before, r, after = smoke["broken"]
    assert r.cmd.startswith("CURVATURE_SCHEMES=nosuchmod:f ") and r.cmd.endswith("--schemes-env CURVATURE_SCHEMES"), r.cmd
    assert r.returncode == 2, r.why()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "nosuchmod" in lines[0], r.stderr
    assert not r.stdout.strip(), r.stdout
    assert before["files"], "the good run wrote nothing"
    assert after == before, "the previous output (or its folder) was changed"


def test_smoke_stays_small(smoke):
    """All runs together fit the budget of 30 s on 2 cores, i.e. 60 CPU seconds (~25 measured here).

    CPU time, not wall time: a loaded shared machine stretches the wall time, not the work; a full
    config put into tests/smoke (minutes to hours of work) fails here.
    """
    assert smoke["_cpu"] <= BUDGET_CPU_S, (
        f"the smoke runs took {smoke['_cpu']:.0f} CPU seconds (> {BUDGET_CPU_S:.0f}, 30 s on 2 cores): "
        f"a config in tests/smoke is not tiny ({smoke['_wall']:.0f} s wall)"
    )
