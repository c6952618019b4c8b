"""The make targets and the experiments they run, read from the Makefile, and one shared run of each on its smoke
config (tests/smoke/<name>.yaml).

One source of truth: the experiments are the ``make help`` targets whose recipe is ``$(PY) -m experiments.<...>
--config ... --out ...`` (``make -n <target>``); nothing here lists them by hand.

:func:`smoke_run` runs a target's recipe line on its smoke config **in this process** (the module's ``main(argv)``,
the same function ``python -m`` calls; exceptions become its one line and exit status there) and writes into a
folder shared by every pytest-xdist worker of the session, under a lock: each target runs once per session, whichever
worker asks first, and the other workers read its outputs.  The process itself (start-up, signals, ``make``) is
tested by the subprocess tests in tests/harness/test_make_targets.py and tests/harness/test_harness_safety.py.
"""

from __future__ import annotations

import contextlib
import fcntl
import importlib
import io
import json
import os
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "tests" / "smoke"
PY = sys.executable
MAKE = shutil.which("make")
STAMP = ".venv/.installed"  # the Makefile's $(STAMP): taken as up to date, so `make -n` prints no install

#: make targets not run by the smoke tests, and why.
NOT_SMOKED = {
    "help": "prints the target list (read by test_every_target_is_smoked)",
    "install": "creates the venv the suite already runs in",
    "test": "is this suite",
    "test-full": "is this suite with its slow tests",
    "test-slow": "is the slow part of this suite",
    "lint": "is ruff (run by make test itself)",
    "clean": "deletes the venv",
}
#: Targets with a test of their own rather than the generic `--config/--out` run.
SPECIAL = {"experiments", "bench", "readme", "docs"}  # docs: tests/harness/test_docs.py


def make_env() -> dict:
    """The environment of the runs, without the outer make's flags and variables (``make test X=1``)."""
    env = dict(os.environ)
    for key in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES", "GNUMAKEFLAGS"):
        env.pop(key, None)
    return env


@lru_cache(maxsize=None)
def make_help_targets() -> tuple[str, ...]:
    """The targets ``make help`` lists, in its order."""
    res = subprocess.run([MAKE, "--no-print-directory", "help"], cwd=ROOT, env=make_env(), capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, f"make help failed: {res.stderr.strip()}"
    return tuple(line.split()[0] for line in res.stdout.splitlines() if line.strip())


@lru_cache(maxsize=None)
def _make_n(target: str, variables: tuple) -> tuple[str, ...]:
    argv = [MAKE, "-n", "--no-print-directory", "-o", STAMP, target, f"PY={PY}", *(f"{k}={v}" for k, v in variables)]
    res = subprocess.run(argv, cwd=ROOT, env=make_env(), capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, f"make -n {target}: {res.stderr.strip()}"
    lines = tuple(line for line in res.stdout.splitlines() if line.strip())
    assert lines, f"make -n {target} prints no command"
    return lines


def make_recipe(target: str, **variables: str) -> list[str]:
    """The command lines ``make -n <target>`` prints (``PY`` = this interpreter), one per recipe line."""
    return list(_make_n(target, tuple(sorted(variables.items()))))


def generic_targets() -> list[str]:
    """The targets run as ``--config/--out`` commands: every `make help` target but the special ones."""
    return [t for t in make_help_targets() if t not in NOT_SMOKED and t not in SPECIAL]


def recipe_module(target: str) -> str:
    """The module ``make <target>`` runs (``-m <module>`` of its one recipe line)."""
    (line,) = make_recipe(target)
    argv = shlex.split(line)
    i = argv.index("-m")
    return argv[i + 1]


def experiments() -> dict[str, str]:
    """``{name: target}`` of every experiment module the Makefile runs (``experiments.<pkg>.<name>``), each by the
    target whose config is ``<name>.yaml`` (``table2``, not ``table2-large``)."""
    found: dict[str, str] = {}
    for target in generic_targets():
        module = recipe_module(target)
        if module.startswith("experiments."):
            name = module.rsplit(".", 1)[1]
            if name not in found or target == name:
                found[name] = target
    return found


def smoke_config(target: str) -> Path:
    """The smoke config of `target`: ``tests/smoke/<name of its --config>``."""
    argv = shlex.split(make_recipe(target)[0])
    return SMOKE / Path(argv[argv.index("--config") + 1]).name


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


@contextlib.contextmanager
def without_figures(keep: tuple[str, ...] = ()):
    """Inside, every :class:`experiments.core.outcome.Outcome` is built with no figures but those named in `keep`, so
    a run writes its tables, texts, findings and provenance but renders no other PNG (matplotlib's layout and drawing
    are most of a smoke run's CPU time, tests/smoke/README.md).

    For the runs whose tests read tables and text only (the fast smoke runs, the plugin-parity runs, the module
    tests' own runs): every figure is rendered by the slow tier's complete smoke run of its target
    (``smoke_run(..., figures=True)``, checked by tests/harness/test_make_targets.py), and with plugin schemes by
    the runs that keep a figure: table2's plugin test (``convergence.png``, make test), and in the slow tier the
    smoke run of ``make compare`` and the scorecard with recomputed references (``scorecard.png``) and
    ``make table1 SCHEMES=...`` (tests/harness/test_scorecard.py)."""
    from experiments.core.outcome import Outcome

    init = Outcome.__init__

    def tables_only(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.figures = {name: plot for name, plot in self.figures.items() if name in keep}

    Outcome.__init__ = tables_only
    try:
        yield
    finally:
        Outcome.__init__ = init


def in_process(module: str, argv: list[str], env: dict | None = None) -> tuple[int, str, str]:
    """``module.main(argv)`` in this process with stdout and stderr captured and the variables `env` set for the
    call: ``(exit status, stdout, stderr)``."""
    main = importlib.import_module(module).main
    out, err = io.StringIO(), io.StringIO()
    old = {k: os.environ.get(k) for k in (env or {})}
    os.environ.update(env or {})
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main([str(a) for a in argv])
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return rc, out.getvalue(), err.getvalue()


def shared_folder(tmp_path_factory) -> Path:
    """A folder every pytest-xdist worker of this session sees (the parent of the workers' base temp folders)."""
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = root / "shared-smoke-runs"
    folder.mkdir(exist_ok=True)
    return folder


@contextlib.contextmanager
def _locked(path: Path):
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def smoke_run(target: str, folder: Path, figures: bool = False) -> Run:
    """``make <target> CONFIG_DIR=tests/smoke RESULTS_DIR=<folder>/<target>``, its one recipe line run in this
    process, once per session (the first caller runs it under a lock, the others read its record).

    Without `figures` (``make test``) the run writes every table, text, findings.md and provenance.json but renders
    no figure (:func:`without_figures`: matplotlib's layout and drawing are two thirds of the smoke runs' CPU time);
    with `figures` (the slow tier: ``make test-slow``, ``make test-full`` and CI) it is a second, complete run of the
    target into ``<folder>/figure-runs/<target>``, whose figures tests/harness/test_make_targets.py checks."""
    parent = folder / "figure-runs" if figures else folder
    parent.mkdir(exist_ok=True)
    results = parent / target  # a folder of its own: a check for temp files left next to it sees its run only
    results.mkdir(exist_ok=True)
    record = parent / f"{target}.json"
    with _locked(parent / f"{target}.lock"):
        if record.is_file():
            d = json.loads(record.read_text())
            return Run(**{**d, "out": Path(d["out"]), "cfg": Path(d["cfg"])})
        (line,) = make_recipe(target, CONFIG_DIR=str(SMOKE), RESULTS_DIR=str(results))
        argv = shlex.split(line)
        assert argv[:2] == [PY, "-m"], f"make {target}: not `$(PY) -m <module> ...`: {line}"
        cfg = Path(argv[argv.index("--config") + 1])
        out = Path(argv[argv.index("--out") + 1])
        t0 = time.perf_counter()
        # make exports SCHEMES (empty here) as CURVATURE_SCHEMES, which the recipe's --schemes-env reads
        with contextlib.nullcontext() if figures else without_figures():
            rc, so, se = in_process(argv[2], argv[3:], env={"CURVATURE_SCHEMES": ""})
        run = Run(target, line, out, cfg, rc, so, se, time.perf_counter() - t0)
        record.write_text(json.dumps({**asdict(run), "out": str(out), "cfg": str(cfg)}))
        return run
