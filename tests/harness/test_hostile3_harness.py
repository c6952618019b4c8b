"""Issue 21 (hostile plugins, files and configs, round three): the harness."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from experiments.core.outcome import Outcome, ResultError, check_results
from tests.harness.smokeruns import without_figures

ROOT = Path(__file__).resolve().parents[2]

NAN_PLUGIN = """
import numpy as np
import curvature

@curvature.scheme(name="as_nan", estimates="K")
def as_nan(rings):
    return np.full(rings.shape[0], np.nan)

@curvature.scheme(name="as_inf", estimates="K")
def as_inf(rings):
    return np.full(rings.shape[0], np.inf)
"""


# --- 3. a scheme whose every accuracy value is NaN/inf is an error naming it, in every target ------------------------
def test_one_scheme_all_nan_is_refused_by_name_in_long_and_wide_tables():
    long = pd.DataFrame({"scheme": ["G2", "G2", "G1", "G1"], "eta": [0.1, 0.2, 0.1, 0.2],
                         "err": [1e-3, 2e-3, np.nan, np.inf]})
    with pytest.raises(ResultError, match=r"scheme 'G1' gave no finite result: every value of it in summary.csv"):
        check_results(Outcome(tables={"summary.csv": long}, figures={}, findings=None))
    wide = pd.DataFrame({"c": [1.0, 2.0], "G1": [1.0, 2.0], "G2": [np.nan, np.inf]})
    with pytest.raises(ResultError, match=r"scheme 'G2' gave no finite result: every value of it in summary.csv:G2"):
        check_results(Outcome(tables={"summary.csv": wide}, figures={}, findings=None))
    long.loc[2, "err"] = 0.5  # one finite value of G1 somewhere: fine
    check_results(Outcome(tables={"summary.csv": long}, figures={}, findings=None))


@pytest.mark.parametrize("schemes", [["nanplug:as_nan"], ["nanplug:as_inf"], ["G2", "nanplug:as_nan"]])
def test_the_leaderboard_refuses_all_nan_or_inf_schemes(tmp_path, monkeypatch, run_main, plugin_dir, schemes):
    """The speed column is finite, so the leaderboard used to succeed; now it is exit 1 naming the scheme."""
    from experiments.studies import leaderboard as lb

    plugin_dir("nanplug", NAN_PLUGIN)
    cfg = tmp_path / "c.yaml"
    cfg.write_text((ROOT / "tests" / "smoke" / "leaderboard.yaml").read_text())
    rc, _, err = run_main(lb.main, "--config", cfg, "--out", tmp_path / "out", "--schemes", *schemes)
    name = schemes[-1].split(":")[1]
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert rc == 1 and len(lines) == 1 and "no finite result" in lines[0], err[-2000:]
    assert (f"scheme {name!r} gave" if len(schemes) > 1 else f"(scheme {name!r})") in lines[0], lines[0]
    assert not (tmp_path / "out").exists()
    sys.modules.pop("nanplug", None)


# --- 8. make ... SCHEMES=... reaches the experiment through the environment: no shell, no make expansion ------------
@pytest.mark.slow  # make in subprocesses (make test passes an unimportable name through make: test_make_targets.py)
@pytest.mark.parametrize("hostile", [  # each of these ran (or broke the recipe) when SCHEMES was pasted into it
    "G2 $(info leaked) ;touch {m}/semicolon >{m}/redirect `touch {m}/backtick` $(shell touch {m}/make_shell) "
    "$$(touch {m}/dollar) a'b",
    "G*",
])
def test_make_schemes_is_never_interpreted_and_bad_names_are_one_line(tmp_path, hostile):
    import shutil
    import subprocess

    m = tmp_path / "markers"
    m.mkdir()
    value = hostile.format(m=m)
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS")}
    before = sorted(p.name for p in ROOT.iterdir())
    r = subprocess.run([shutil.which("make"), "--no-print-directory", "-o", ".venv/.installed", "counterexample",
                        f"PY={sys.executable}", f"SCHEMES={value}", f"CONFIG_DIR={ROOT / 'tests' / 'smoke'}",
                        f"RESULTS_DIR={tmp_path / 'res'}"], cwd=ROOT, env=env, capture_output=True, text=True,
                       timeout=120)
    assert list(m.iterdir()) == [] and sorted(p.name for p in ROOT.iterdir()) == before  # nothing ran, no file
    assert "leaked" not in r.stdout + r.stderr
    ours = [ln for ln in r.stderr.splitlines() if not ln.startswith("make")]
    assert r.returncode == 2 and len(ours) == 1, r.stderr
    first = "$(info" if hostile != "G*" else "G*"  # the first word that is not a scheme spec, as it was given
    assert ours[0] == f"experiments.studies.counterexample: error: --schemes: {first!r} is not a scheme name " \
        "(letters, digits, _ . + -) or package.module:function", ours[0]
    assert not (tmp_path / "res").exists()


def test_schemes_env_gives_the_same_names_as_schemes(tmp_path, monkeypatch, run_main):
    from experiments.studies import counterexample

    cfg = ROOT / "tests" / "smoke" / "counterexample.yaml"
    monkeypatch.setenv("MY_SCHEMES", "  G2\tG5 \n")
    with without_figures():  # the tables are compared; the smoke run draws counterexample's figure
        rc, _, err = run_main(counterexample.main, "--config", cfg, "--out", tmp_path / "a", "--schemes-env",
                              "MY_SCHEMES")
        assert rc == 0, err
        rc, _, err = run_main(counterexample.main, "--config", cfg, "--out", tmp_path / "b", "--schemes", "G2", "G5")
        assert rc == 0, err
        assert (tmp_path / "a" / "summary.csv").read_bytes() == (tmp_path / "b" / "summary.csv").read_bytes()
        monkeypatch.setenv("MY_SCHEMES", "")  # empty: the config's list
        rc, _, err = run_main(counterexample.main, "--config", cfg, "--out", tmp_path / "c", "--schemes-env",
                              "MY_SCHEMES")
        assert rc == 0, err


# --- 2. BaseException from a plugin, in loky workers too: one line naming it, exit 2 --------------------------------
BASE_PLUGIN = """
class Odd(BaseException):
    pass

def gen_exit(rings):
    raise GeneratorExit("closing")

def odd(rings):
    raise Odd("odd one")
"""


@pytest.mark.slow  # a loky pool per case
@pytest.mark.parametrize(("spec", "words"), [("baseplug:gen_exit", "raised GeneratorExit: closing"),
                                             ("baseplug:odd", "raised Odd: odd one")])
def test_a_base_exception_from_a_plugin_in_workers_is_one_line_and_exit_2(tmp_path, run_main, plugin_dir, spec, words):
    from experiments.core.runner import _kill_loky_workers
    from experiments.studies import theorem41

    plugin_dir("baseplug", BASE_PLUGIN)
    cfg = tmp_path / "c.yaml"
    text = (ROOT / "tests" / "smoke" / "theorem41.yaml").read_text()
    cfg.write_text(text.replace("n_jobs: 1\nbackend: sequential", "n_jobs: 2\nbackend: loky"))
    _kill_loky_workers()  # fresh workers see the plugin folder on sys.path
    try:
        rc, _, err = run_main(theorem41.main, "--config", cfg, "--out", tmp_path / "out", "--schemes", "G2", spec)
    finally:
        _kill_loky_workers()
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err[-3000:]
    assert f"scheme '{spec.split(':')[1]}' (module baseplug) {words}" in lines[0], lines[0]


# --- 7. configs are YAML 1.2: no sexagesimal, octal, binary, underscores or yes/no ---------------------------------
@pytest.mark.parametrize(("text", "expect"), [("M: 1:20", "1:20"), ("M: 024", 24), ("M: 0b11", "0b11"),
                                              ("M: 1_000", "1_000"), ("M: yes", "yes"), ("M: 1e-4", 1e-4),
                                              ("M: 0o17", 15), ("M: 2026-01-01", "2026-01-01")])
def test_config_scalars_are_yaml_1_2(tmp_path, text, expect):
    from experiments.core.yamlfile import read_yaml

    p = tmp_path / "c.yaml"
    p.write_text(text + "\n")
    got = read_yaml(p)["M"]
    assert got == expect and type(got) is type(expect), (text, got)


def test_a_yaml_1_1_sexagesimal_is_refused_and_a_leading_zero_is_decimal(tmp_path, assert_refused, run_quiet):
    from experiments.core.config import load_model
    from experiments.studies import theorem41

    smoke = (ROOT / "tests" / "smoke" / "theorem41.yaml").read_text()
    assert "M: 40\n" in smoke
    good = tmp_path / "good.yaml"
    good.write_text(smoke.replace("M: 40\n", "M: 024\n"))
    assert load_model(good, theorem41.Config).M == 24  # YAML 1.1 read it as the octal 20
    with without_figures():  # a previous output to keep (tables and text are enough)
        rc, _, err = run_quiet(theorem41.main, "--config", good, "--out", tmp_path / "prev")
    assert rc == 0, err
    assert_refused(theorem41, tmp_path / "prev", smoke.replace("M: 40\n", "M: 1:20\n"), "M:")  # was M = 80


# --- 15. a closed standard output is one line, not a silent success -------------------------------------------------
@pytest.mark.slow  # a subprocess with its standard output closed
def test_an_experiment_with_stdout_closed_says_so(tmp_path):
    import shlex
    import subprocess

    cmd = shlex.join([sys.executable, "-m", "experiments.studies.counterexample", "--config",
                      str(ROOT / "tests" / "smoke" / "counterexample.yaml"), "--out", str(tmp_path / "o")])
    r = subprocess.run(["bash", "-c", f"{cmd} 1>&-"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 1 and r.stderr.splitlines() == [
        f"experiments.studies.counterexample: error: cannot write to standard output: it is closed "
        f"(the results in {tmp_path / 'o'} were written)"], r
    assert (tmp_path / "o" / "summary.csv").exists()


# --- 14. `~` in paths: one meaning everywhere --------------------------------------------------------------------
def test_a_tilde_out_is_the_home_folder_for_the_experiments_and_the_cli(tmp_path, monkeypatch, run_main, capsys):
    from curvature.cli import main as curvature_main
    from experiments.studies import counterexample

    home, cwd = tmp_path / "home", tmp_path / "cwd"
    home.mkdir()
    cwd.mkdir()
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(cwd)
    with without_figures():  # where the folder goes is checked, not what is drawn
        rc, out, err = run_main(counterexample.main, "--config", ROOT / "tests" / "smoke" / "counterexample.yaml",
                                "--out", "~/t1")
    assert rc == 0, err
    assert (home / "t1" / "summary.csv").exists() and list(cwd.iterdir()) == []
    mesh = tmp_path / "m.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    assert curvature_main(["~/../m.obj", "--scheme", "G2", "--out", "~/v.csv"]) == 0, capsys.readouterr().err
    assert (home / "v.csv").exists() and list(cwd.iterdir()) == []


# --- 16. a full disk names the results folder --------------------------------------------------------------------
def test_a_full_disk_names_the_results_folder(tmp_path, monkeypatch, run_main):
    import errno

    from experiments.studies import counterexample

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    out = tmp_path / "o"
    rc, _, err = run_main(counterexample.main, "--config", ROOT / "tests" / "smoke" / "counterexample.yaml",
                          "--out", out)
    assert rc == 1 and err.splitlines() == [
        f"experiments.studies.counterexample: error: {out}: cannot write the results (No space left on device)"], err
    assert list(tmp_path.iterdir()) == []


# --- 9. a scheduler address that accepts TCP but never answers: the whole handshake is bounded ---------------------
# --- 17. something else answering there is named as such, not "(MemoryError)" ---------------------------------------
@pytest.mark.slow  # waits for the 1 s handshake bound, a dask client per case
@pytest.mark.parametrize(("reply", "words"), [
    (None, "accepted the connection but gave no dask handshake within 1 s"),
    (b"\xff" * 64, "answered, but not as a dask scheduler"),
], ids=["silent", "garbage"])
def test_a_scheduler_that_never_answers_or_answers_garbage_is_one_line(tmp_path, monkeypatch, run_main, reply, words):
    import socket
    import threading
    import time

    pytest.importorskip("dask.distributed")
    from experiments.core import runner
    from experiments.studies import theorem41

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns = []

    def serve():
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            conns.append(c)
            if reply:
                c.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()
    monkeypatch.setattr(runner, "DASK_HANDSHAKE_TIMEOUT_S", 1)
    cfg = tmp_path / "c.yaml"
    text = (ROOT / "tests" / "smoke" / "theorem41.yaml").read_text()
    cfg.write_text(text.replace("n_jobs: 1\nbackend: sequential",
                                f"n_jobs: 1\nbackend: dask\nscheduler: tcp://127.0.0.1:{srv.getsockname()[1]}"))
    t0 = time.monotonic()
    try:
        rc, _, err = run_main(theorem41.main, "--config", cfg, "--out", tmp_path / "out")
    finally:
        srv.close()
        for c in conns:
            c.close()
    lines = err.strip().splitlines()
    assert rc == 1 and len(lines) == 1 and words in lines[0] and "MemoryError" not in lines[0], err
    assert time.monotonic() - t0 < 30
