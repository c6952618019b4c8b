"""The experiment harness never loses data, never succeeds over garbage, bounds its work and prints no traceback.

Issue 11, items 4-8, 10, 12 (harness side): ``--out`` checks, temp folders of killed runs, workers that die
with their parent, all-NaN results, ``n_jobs`` and size bounds, one-line errors (Ctrl-C, broken pipe,
dask), messages naming the key or file, ``--schemes``.
"""

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
import pytest

from curvature._progress import without_progress
from experiments.core.config import ConfigError, Model, Runner, load_model
from experiments.core.outcome import Outcome, ResultError, check_results, cli, run_cli, write_outcome
from experiments.core.outputs import TEMP_MARKER, OutputError, atomic_output_dir, check_output_dir, clean_stale_temps
from experiments.core.runner import RunError, effective_n_jobs, run_tasks
from experiments.paper import table1 as T
from experiments.paper import table2 as T2
from tests.harness.smokeruns import without_figures
from tests.processes import alive, wait_gone

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable

TINY1 = f"""
valences: [5, 6]
schemes: [G1, G2, G5, H1]
M: 30
chunk: 8
levels: {{coarsest: 0.015625, n_levels: 4, ratio: 0.5}}
fit: {{n_finest: 3, min_order: 0.5}}
symmetry_check: {{enabled: false}}
level_scan: {{enabled: false}}
published: {ROOT / "configs/published/table1.yaml"}
seed: 7
n_jobs: 1
backend: sequential
"""


def _outcome(values=(0.1, 0.2), **over):
    base = dict(tables={"summary.csv": pd.DataFrame({"err_finest": list(values)})}, figures={}, findings="# F\n")
    base.update(over)
    return Outcome(**base)


def _neg(x):
    return -x


def _temps(*folders):
    return sorted(str(p) for f in folders for p in Path(f).iterdir() if p.name.startswith(".tmp-"))


def _dead_pid() -> int:
    p = subprocess.Popen([PY, "-c", "pass"])
    p.wait()
    return p.pid


# --- 1. --out never deletes what we did not write --------------------------------------------------------


@pytest.mark.parametrize("case", ["empty", "dot", "dotdot", "file", "foreign", "under_file", "other_experiment",
                                  "foreign_file_in_output", "symlink", "too_long", "nul"])
def test_bad_out_is_one_line_exit_2_before_computing(case, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("user data\n")
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "notes.txt").write_text("mine\n")
    other = tmp_path / "other"
    write_outcome(_outcome(), other, Model(), None, 0.0, experiment="cubic")
    own = tmp_path / "own"
    write_outcome(_outcome(), own, Model(), None, 0.0, experiment="demo")
    (own / "mine.txt").write_text("added by the user\n")
    (tmp_path / "link").symlink_to(tmp_path / "user")
    out, expect = {
        "empty": ("", "empty path"),
        "dot": (".", "names the folder"),
        "dotdot": ("..", "names the folder"),
        "file": ("afile", "exists and is not a folder"),
        "foreign": ("user", "not a previous output of experiments.studies.demo"),
        "under_file": (str(tmp_path / "afile" / "x"), "is not a folder"),
        "other_experiment": ("other", "output of another experiment"),
        "foreign_file_in_output": ("own", "'mine.txt', which the previous run did not write"),
        "symlink": ("link", "symbolic link"),
        "too_long": ("x" * 250, "the folder name is too long (250 bytes"),  # its temp folders would not fit
        "nul": ("a\x00b", "embedded null byte"),
    }[case]
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    called = []
    code = run_cli("demo", lambda c, o, t0: called.append(o), ["--config", "c.yaml", "--out", out])
    err = capsys.readouterr().err
    assert code == 2 and not called  # refused before computing
    assert err.count("\n") == 1 and err.startswith("experiments.studies.demo: error: --out") and expect in err, err
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before  # nothing created, nothing removed
    assert (tmp_path / "afile").read_text() == "user data\n" and (tmp_path / "user" / "notes.txt").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_parent_is_refused_before_computing(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        called = []
        assert run_cli("demo", lambda c, o, t0: called.append(o), ["--out", str(ro / "new" / "x")]) == 2
        assert not called and f"the folder {ro} is not writable" in capsys.readouterr().err
    finally:
        ro.chmod(0o700)


def test_out_may_be_new_empty_or_a_previous_output_and_the_rest_is_untouched(tmp_path):
    (tmp_path / "keep.txt").write_text("beside the output\n")
    out = tmp_path / "new" / "deeper"
    write_outcome(_outcome(), out, Model(), None, 0.0, experiment="demo")  # new, parents created
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["written_by"] == {"tool": "curvature.experiments", "experiment": "demo"}
    assert prov["files"] == ["findings.md", "provenance.json", "summary.csv"]
    write_outcome(_outcome(values=(0.5,)), out, Model(), None, 0.0, experiment="demo")  # previous output: replaced
    assert pd.read_csv(out / "summary.csv").err_finest.tolist() == [0.5]
    empty = tmp_path / "empty"
    empty.mkdir()
    write_outcome(_outcome(), empty, Model(), None, 0.0, experiment="demo")
    assert (empty / "summary.csv").exists()
    assert (tmp_path / "keep.txt").read_text() == "beside the output\n"
    assert _temps(tmp_path, tmp_path / "new") == []


def test_previous_output_written_before_written_by_existed_is_recognised(tmp_path):
    """results/ of earlier versions: provenance with argv[0] = '<experiment>.py' and no written_by/files."""
    out = tmp_path / "res"
    out.mkdir()
    (out / "summary.csv").write_text("x\n1\n")
    rec = {"argv": ["table1.py", "--config", "c"], "config": {}, "git": {}, "packages": {}, "created_utc": "2026"}
    (out / "provenance.json").write_text(json.dumps(rec))
    assert check_output_dir(out, "table1") == out
    with pytest.raises(OutputError, match="holds the output of another experiment, not of experiments.studies.cubic"):
        check_output_dir(out, "cubic")


def test_failed_run_keeps_previous_results_and_leaves_no_temp(tmp_path):
    out = tmp_path / "res"
    write_outcome(_outcome(), out, Model(), None, 0.0, experiment="demo")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def boom(path):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_outcome(_outcome(figures={"f.png": boom}), out, Model(), None, 0.0, experiment="demo")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _temps(tmp_path) == []


_KILLED_WRITER = """
import os, signal, sys
sys.path.insert(0, {root!r})
from experiments.core.outputs import atomic_output_dir
with atomic_output_dir({final!r}, "demo") as tmp:
    (tmp / "half.csv").write_text("half")
    os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.slow  # SIGKILL to a subprocess
def test_temp_folder_of_a_killed_run_is_removed_by_the_next_run_and_nothing_else(tmp_path):
    final = tmp_path / "res"
    p = subprocess.run([PY, "-c", _KILLED_WRITER.format(root=str(ROOT), final=str(final))])
    assert p.returncode == -signal.SIGKILL
    left = _temps(tmp_path)
    assert len(left) == 1 and (Path(left[0]) / TEMP_MARKER).exists() and (Path(left[0]) / "half.csv").exists()
    dead = _dead_pid()
    # decoys that must survive: no marker; a live owner; a marker naming another pid; another output's temp; a file
    alive = subprocess.Popen([PY, "-c", "import time; time.sleep(60)"])
    try:
        decoys = {
            f".tmp-res-{dead}-nomarker": None,
            f".tmp-res-{alive.pid}-alive": {"pid": alive.pid, "final": "res"},
            f".tmp-res-{dead}-otherpid": {"pid": dead + 1, "final": "res"},
            f".tmp-other-{dead}-x": {"pid": dead, "final": "other"},
        }
        for name, marker in decoys.items():
            (tmp_path / name).mkdir()
            (tmp_path / name / "data.txt").write_text("not yours\n")
            if marker is not None:
                (tmp_path / name / TEMP_MARKER).write_text(json.dumps(marker))
        (tmp_path / f".tmp-res-{dead}-file").write_text("a file\n")
        with atomic_output_dir(final, "demo") as tmp:
            (tmp / "summary.csv").write_text("x\n")
        remaining = sorted(p.name for p in tmp_path.iterdir())
        assert remaining == sorted([*decoys, f".tmp-res-{dead}-file", "res"])
        assert not (final / TEMP_MARKER).exists() and sorted(p.name for p in final.iterdir()) == ["summary.csv"]
    finally:
        alive.kill()
        alive.wait()


def test_swap_folder_of_a_run_killed_mid_rename_is_restored(tmp_path):
    """Killed between moving the previous output aside and renaming the new one in: the next run puts it back."""
    final = tmp_path / "res"
    dead = _dead_pid()
    old = tmp_path / f".tmp-old-res-{dead}-abc123"
    write_outcome(_outcome(), old, Model(), None, 0.0, experiment="demo")
    assert not final.exists()
    clean_stale_temps(final, "demo")
    assert (final / "summary.csv").exists() and not old.exists()


def test_half_removed_swap_folder_of_a_killed_run_is_removed_when_the_output_exists(tmp_path):
    final = tmp_path / "res"
    write_outcome(_outcome(), final, Model(), None, 0.0, experiment="demo")
    dead = _dead_pid()
    half = tmp_path / f".tmp-old-res-{dead}-half01"  # killed while removing the previous output: provenance gone
    half.mkdir()
    (half / "figure.png").write_bytes(b"\x89PNG")
    (half / TEMP_MARKER).write_text(json.dumps({"pid": dead, "final": "res", "role": "old"}))
    unmarked = tmp_path / f".tmp-old-res-{dead}-nomark"
    unmarked.mkdir()
    (unmarked / "figure.png").write_bytes(b"\x89PNG")
    assert clean_stale_temps(final, "demo") == [half]
    assert not half.exists() and unmarked.exists() and (final / "summary.csv").exists()


_LOKY_PARENT = """
import os, sys, time
sys.path.insert(0, {root!r})
from experiments.core.outcome import run_cli
from experiments.core.runner import run_tasks

def spin(k, folder):
    open(os.path.join(folder, f"w{{os.getpid()}}"), "w").close()
    t = time.time()
    while time.time() - t < 60:  # a long task (sleeping, so the two workers do not take both cores from the suite)
        time.sleep(0.02)
    return k

def work(config, out, t0):
    run_tasks(spin, [dict(k=k, folder={folder!r}) for k in range(4)], n_jobs=2, backend={backend!r})

sys.exit(run_cli("demo", work, ["--config", "c.yaml", "--out", {out!r}]))
"""


def _start_loky_parent(tmp_path, backend="loky"):
    folder = tmp_path / "pids"
    folder.mkdir()
    script = _LOKY_PARENT.format(root=str(ROOT), folder=str(folder), out=str(tmp_path / "out"), backend=backend)
    p = subprocess.Popen([PY, "-c", script], start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.time() + 60
    while len(list(folder.iterdir())) < 2 and time.time() < deadline:
        time.sleep(0.1)
    workers = [int(q.name[1:]) for q in folder.iterdir()]
    assert len(workers) == 2 and all(alive(w) for w in workers)
    return p, workers


@pytest.mark.slow  # SIGKILL to a subprocess and its loky workers
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_loky_workers_die_when_the_main_process_is_killed(tmp_path):
    p, workers = _start_loky_parent(tmp_path)
    os.kill(p.pid, signal.SIGKILL)
    p.communicate()
    left = wait_gone(workers)
    for w in left:  # clean up before failing
        os.kill(w, signal.SIGKILL)
    assert not left


@pytest.mark.slow  # signals to subprocesses, a dask cluster
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
@pytest.mark.parametrize("backend, sig", [("loky", "INT"), ("dask", "INT"), ("loky", "TERM")])
def test_ctrl_c_or_sigterm_is_one_line_exit_130_143_and_kills_the_workers(backend, sig, tmp_path):
    if backend == "dask":
        pytest.importorskip("dask.distributed")
    p, workers = _start_loky_parent(tmp_path, backend)
    if sig == "INT":
        os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    else:
        os.kill(p.pid, signal.SIGTERM)  # what kill and timeout do: the main process only
    out, err = p.communicate(timeout=30)
    left = wait_gone(workers)
    for w in left:
        os.kill(w, signal.SIGKILL)
    word, code = {"INT": ("interrupted", 130), "TERM": ("terminated", 143)}[sig]
    assert p.returncode == code
    assert err == f"experiments.studies.demo: {word}; {tmp_path / 'out'} left as it was\n"
    assert not left and not (tmp_path / "out").exists()


def _die(k):
    if k == 1:
        os._exit(9)  # as the OOM killer would
    return k


@pytest.mark.slow  # a loky pool whose worker dies
def test_a_worker_that_dies_is_one_line(tmp_path, capsys):
    def work(config, out, t0):
        run_tasks(_die, [dict(k=k) for k in range(4)], n_jobs=2, backend="loky", desc="demo")

    assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == 1
    err = without_progress(capsys.readouterr().err)  # the progress lines before it are not the message
    assert err.count("\n") == 1 and "demo: a worker process died" in err and "reduce the sizes or n_jobs" in err


@pytest.mark.slow  # a subprocess writing into a closed pipe
def test_broken_pipe_exits_quietly(tmp_path):
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(ROOT)!r})
        from experiments.core.outcome import run_cli
        def work(config, out, t0):
            for _ in range(100000):
                print("a line of results " * 4)
        sys.exit(run_cli("demo", work, ["--config", "c.yaml", "--out", {str(tmp_path / "o")!r}]))
    """)
    p = subprocess.Popen([PY, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # the reader goes away (as `| head -1` does)
    err = p.stderr.read()
    p.wait(timeout=60)
    assert p.returncode == 141 and err == b""


@pytest.mark.slow  # subprocesses writing to /dev/full
@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
@pytest.mark.parametrize("args", [["--help"], ["--config", str(ROOT / "tests" / "smoke" / "counterexample.yaml")]])
def test_a_full_standard_output_is_one_line_saying_so_exit_1(args, tmp_path):
    # Before: "experiments.studies.counterexample: error: No space left on device" (which output?); --help
    # into /dev/full "succeeded" with exit 0 (argparse ignores the error).
    out = tmp_path / "o"
    with open("/dev/full", "w") as full:
        r = subprocess.run([PY, "-m", "experiments.studies.counterexample", *args, "--out", str(out)], cwd=ROOT,
                           stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    msg = "experiments.studies.counterexample: error: cannot write to standard output: No space left on device"
    if args == ["--help"]:
        assert r.returncode == 1 and r.stderr.splitlines() == [msg] and not out.exists()
    else:  # the results were written before the success line could not be
        assert r.returncode == 1 and r.stderr.splitlines() == [f"{msg} (the results in {out} were written)"], r.stderr
        assert (out / "provenance.json").is_file() and _temps(tmp_path) == []


@pytest.mark.slow  # waits for dask's connect timeout
def test_unreachable_dask_scheduler_is_one_line_within_5_s(tmp_path, capsys):
    pytest.importorskip("dask.distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # free once closed: nothing listens there
    raised = []

    def work(config, out, t0):
        try:
            run_tasks(_neg, [dict(x=1)], backend="dask", scheduler=f"tcp://127.0.0.1:{port}")
        except RunError as exc:
            raised.append(exc)
            raise

    capsys.readouterr()
    t = time.perf_counter()
    assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == 1
    assert time.perf_counter() - t <= 5.0
    assert len(raised) == 1 and f"scheduler: cannot reach the dask scheduler 'tcp://127.0.0.1:{port}'" in str(raised[0])
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot reach the dask scheduler" in err


@pytest.mark.parametrize(
    "exc, code, text",
    [
        (KeyError("x"), 1, "internal error: KeyError: 'x'"),
        (RuntimeError("boom\n  second line"), 1, "internal error: RuntimeError: boom second line"),
        (PermissionError(13, "Permission denied", "/x/y.csv"), 1, "/x/y.csv: Permission denied"),
        (MemoryError(), 1, "out of memory"),
        (ValueError("bad value"), 2, "bad value"),
    ],
)
def test_every_other_error_is_one_line(exc, code, text, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("CURVATURE_TRACEBACK", raising=False)

    def work(config, out, t0):
        raise exc

    assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and text in err, err


def test_warnings_are_one_line_each(tmp_path, capsys):
    def work(config, out, t0):
        with np.errstate(over="warn"):
            for _ in range(3):
                np.float64(1e300) * np.float64(1e300)
                np.array([1e300]) ** 2

    assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["experiments.studies.demo: warning: RuntimeWarning: overflow encountered in scalar multiply "
                   "(further floating-point warnings are not shown)"]


# --- 2. no success over garbage ---------------------------------------------------------------------------


def test_all_nan_results_fail_and_keep_the_previous_results(tmp_path):
    out = tmp_path / "res"
    write_outcome(_outcome(), out, Model(), None, 0.0, experiment="demo")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    for bad in ((np.nan, np.nan), (np.inf, -np.inf, np.nan)):
        with pytest.raises(ResultError, match="no finite result: every value of summary.csv:err_finest is NaN or inf"):
            write_outcome(_outcome(values=bad), out, Model(), None, 0.0, experiment="demo")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before and _temps(tmp_path) == []
    check_results(_outcome(values=(np.nan, 1.0)))  # some finite result: fine


def test_default_result_columns_skip_inputs_and_references():
    df = pd.DataFrame({"eta": [0.1, 0.2], "predicted_order": [2.0, 2.0], "order": [np.nan, np.nan],
                       "mean": [np.inf, np.nan], "published": [1.0, 2.0]})
    with pytest.raises(ResultError, match="summary.csv:order, summary.csv:mean is NaN"):
        check_results(Outcome(tables={"summary.csv": df}, figures={}, findings=None))
    with pytest.raises(ResultError):  # explicit columns
        check_results(Outcome(tables={"summary.csv": df}, figures={}, findings=None,
                              result_columns={"summary.csv": ["order"]}))
    check_results(Outcome(tables={"summary.csv": df}, figures={}, findings=None,
                          result_columns={"summary.csv": ["eta"]}))


@pytest.mark.parametrize("extra", ["coefficients: {family: uniform, scale: 1.0e200}\n",
                                   "levels: {coarsest: 1.0e300, n_levels: 4, ratio: 0.5}\n"])
def test_table1_out_of_range_scales_are_config_errors_and_keep_previous_results(extra, tmp_path, capsys, smoke_runs):
    # Before the shared bounds (Levels, Coefficients): "no finite result", exit 1, after computing NaN everywhere.
    good = smoke_runs("table1")  # a previous table1 output: (a copy of) the session's smoke run
    assert good.returncode == 0, good.why()
    out = tmp_path / "res"
    shutil.copytree(good.out, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY1.replace("levels: {coarsest: 0.015625, n_levels: 4, ratio: 0.5}\n", "") + extra)
    capsys.readouterr()
    assert T.main(["--config", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    key = "coefficients.scale: 1e+200" if "scale" in extra else "levels.coarsest: 1e+300"
    assert err == [f"experiments.paper.table1: error: {bad}: {key} is outside " + err[0].split(" is outside ")[1]]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before and _temps(tmp_path) == []


@pytest.mark.parametrize("name", ["counterexample", "theorem41", "cubic", "valence3"])
def test_out_of_range_levels_are_one_line_naming_the_key_exit_2_and_keep_previous_results(name, tmp_path, capsys,
                                                                                           smoke_runs):
    # Before: coarsest 1e300 gave NaN rows and exit 0 (counterexample), "no finite result" (theorem41, cubic),
    # "l1: must be finite and > 0, got np.float64(nan)" without the file (valence3); 1e-300 and a ratio driving
    # the finest level to underflow were refused only below 1e-30, far below where every digit is lost.
    import importlib

    main = importlib.import_module(f"experiments.studies.{name}").main
    text = (ROOT / "tests" / "smoke" / f"{name}.yaml").read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("levels:"))
    good = smoke_runs(name)  # the session's run of tests/smoke/<name>.yaml: (a copy of) it is the previous output
    assert good.returncode == 0, good.why()
    out = tmp_path / "res"
    shutil.copytree(good.out, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    for levels, msg in [
        ("{coarsest: 1.0e300, n_levels: 4, ratio: 0.5}", "levels.coarsest: 1e+300 is outside [1e-08, 100]"),
        ("{coarsest: 1.0e-300, n_levels: 4, ratio: 0.5}", "levels.coarsest: 1e-300 is outside [1e-08, 100]"),
        ("{coarsest: 200.0, n_levels: 4, ratio: 0.5}", "levels.coarsest: 200 is outside [1e-08, 100]"),
        ("{coarsest: 0.125, n_levels: 4, ratio: 1.0e-300}",
         "levels: the finest level coarsest x ratio^(n_levels - 1) = 0"),
        ("{coarsest: 0.125, n_levels: 30, ratio: 0.5}",
         "levels: the finest level coarsest x ratio^(n_levels - 1) = 2.33e-10"),
    ]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text.replace(line, f"levels: {levels}"))
        capsys.readouterr()
        assert main(["--config", str(bad), "--out", str(out)]) == 2, levels
        err = capsys.readouterr().err.splitlines()
        assert len(err) == 1 and err[0].startswith(f"experiments.studies.{name}: error: {bad}: {msg}"), (levels, err)
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before and _temps(tmp_path) == []


# --- 3. bounded work --------------------------------------------------------------------------------------


def test_n_jobs_is_capped_at_the_cpu_count_with_one_warning(capsys):
    cpus = os.cpu_count()
    assert effective_n_jobs(cpus, "loky") == cpus and capsys.readouterr().err == ""
    assert effective_n_jobs(cpus + 997, "loky") == cpus
    assert effective_n_jobs(cpus + 997, "threading") == cpus
    err = capsys.readouterr().err
    assert err == f"experiments: warning: n_jobs: {cpus + 997} exceeds the {cpus} CPUs of this machine; using {cpus}\n"
    out = run_tasks(_neg, [dict(x=-k) for k in range(5)], n_jobs=cpus + 998, backend="threading")
    assert out == list(range(5)) and without_progress(capsys.readouterr().err).count("\n") == 1


@pytest.mark.parametrize(
    "text, msg",
    [
        ("valences: [4, 100000]\n", "valences[1]: must be <= 64"),
        ("levels: {n_levels: 2000}\n", "levels.n_levels: must be <= 64"),
        ("levels: {n_levels: 64, ratio: 0.01}\n", "levels: the finest level"),
        ("M: 100000000\n", "M: must be <= 1000000"),
        ("chunk: 10000000\n", "chunk: must be <= 100000"),
        ("M: 1000000\nvalences: [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]\n", "M: 1000000 x 10 valences"),
    ],
)
def test_table1_sizes_are_bounded_naming_the_key(text, msg, tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(f"schemes: [G1, G2, G3, G4, G4_mixed, G5, H1]\n{text}")
    with pytest.raises(ConfigError) as exc:
        T.load_config(p)
    assert msg in str(exc.value) and str(p) in str(exc.value)
    assert "l1: must be finite" not in str(exc.value)


@pytest.mark.parametrize(
    "data, msg",
    [
        ({"N": [1_000_000_000]}, "N[0]: must be <= 2000000"),
        ({"N": [100], "trials": 100_000}, "trials: every entry must be <= 10000"),
        ({"N": [2_000_000, 1_000_000], "trials": 100}, "trials: N x trials adds up to"),
        ({"N": [100, 200], "fit": {"n_finest": 3}}, "fit.n_finest: 3 exceeds the number of N (2)"),
    ],
)
def test_table2_sizes_and_fit_finest_are_checked_naming_the_key(data, msg):
    with pytest.raises(ConfigError, match=re.escape(msg)):
        T2.load_config(dict({"schemes": ["G2"], "g5_starts": False}, **data), "t.yaml")


def test_bounds_in_the_other_experiments_name_the_key(tmp_path):
    from experiments.studies import cubic, noise, surfaces, twomesh

    cases = [
        (cubic.Config, "valences: [3, 100000]\n", r"valences\[1\]: must be <= 64"),
        (cubic.Config, "M: 100000000\n", "M: must be <= 1000000"),
        (noise.Config, "sphere: {N: [1000000000]}\n", r"sphere.N\[0\]: must be <= 2000000"),
        (surfaces.Config, "trials: 1000000\n", "trials: must be <= 10000"),
        (twomesh.Config, "pairs: [[3, 1000]]\n", "pairs: valences must be <= 64"),
    ]
    for schema, text, msg in cases:
        p = tmp_path / "c.yaml"
        p.write_text(text)
        with pytest.raises(ConfigError, match=msg):
            load_model(p, schema)


# --- 5. messages naming the key or file; values no longer accepted silently -------------------------------


class _M(Model):
    m: int = 1


def test_binary_and_empty_configs_name_the_file(tmp_path):
    schema = _M
    for name, data in (("b.yaml", b"\x89PNG\r\n\x1a\n\xff\xfe"), ("z.yaml", b"m: 1\n\x00\x00")):
        p = tmp_path / name
        p.write_bytes(data)
        with pytest.raises(ConfigError, match=f"{p}: not a YAML text file"):
            load_model(p, schema)
    for text in ("", "# only a comment\n", "\n\n"):
        p = tmp_path / "e.yaml"
        p.write_text(text)
        with pytest.raises(ConfigError, match=rf"{p}: empty config \(no keys\); expected a YAML mapping of keys \(m\)"):
            load_model(p, schema)
    p.write_text("{}\n")  # explicitly every default
    assert load_model(p, schema).model_dump() == {"m": 1}


def test_a_folder_device_or_huge_file_is_not_read_as_a_config(tmp_path):
    schema = _M
    with pytest.raises(ConfigError, match=f"{tmp_path}: is a folder"):
        load_model(tmp_path, schema)
    if Path("/dev/zero").exists():
        t = time.perf_counter()
        with pytest.raises(ConfigError, match="/dev/zero: not a regular file"):
            load_model("/dev/zero", schema)
        assert time.perf_counter() - t < 1.0
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ConfigError, match="not a regular file"):  # would block in open() otherwise
        load_model(fifo, schema)
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * (5 * 2**20) + "\nm: 1\n")
    with pytest.raises(ConfigError, match="larger than 4 MiB"):
        load_model(big, schema)


def test_missing_published_file_names_its_key(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(TINY1.replace(str(ROOT / "configs/published/table1.yaml"), str(tmp_path / "nope.yaml")))
    with pytest.raises(ConfigError, match=f"{p}: published: no such file {tmp_path / 'nope.yaml'}"):
        T.load_config(p)
    with pytest.raises(ConfigError, match="published: no such file"):
        T2.load_config({"schemes": ["G2"], "g5_starts": False, "published": str(tmp_path / "x.yaml")}, "t.yaml")


@pytest.mark.parametrize(
    "extra, msg",
    [
        ("calibration_cells: ['4:G2']\n", "calibration_cells: '4:G2' names valence 4, which is not run"),
        ("calibration_cells: ['5:G4']\n", "calibration_cells: '5:G4' names scheme G4, which is not run"),
        ("scheduler: tcp://127.0.0.1:8786\n", "scheduler: only used with backend: dask (backend is 'sequential')"),
    ],
)
def test_table1_values_no_longer_silently_accepted(extra, msg, tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(TINY1 + extra)
    with pytest.raises(ConfigError, match=re.escape(msg)):
        T.load_config(p)


def test_scheduler_without_dask_is_refused_for_every_cli_experiment(tmp_path, capsys):
    class schema(Runner):
        m: int = 1

    p = tmp_path / "c.yaml"
    p.write_text("backend: loky\nscheduler: tcp://127.0.0.1:8786\n")
    assert cli("demo", schema, lambda cfg: _outcome(), ["--config", str(p), "--out", str(tmp_path / "o")]) == 2
    assert "scheduler: only used with backend: dask (backend is 'loky')" in capsys.readouterr().err


# --- 6. --schemes -----------------------------------------------------------------------------------------


def test_schemes_option_replaces_the_list_before_validation(tmp_path, capsys):
    class schema(Model):
        schemes: list[Literal["G1", "G2", "G5"]] = ["G1", "G2"]

    p = tmp_path / "c.yaml"
    p.write_text("schemes: [G1]\n")
    seen = []

    def compute(cfg):
        seen.append(cfg.schemes)
        return _outcome()

    out = str(tmp_path / "o")
    assert cli("demo", schema, compute, ["--config", str(p), "--out", out, "--schemes", "G2", "G5"]) == 0
    assert seen == [["G2", "G5"]]
    assert json.loads((tmp_path / "o" / "provenance.json").read_text())["config"]["schemes"] == ["G2", "G5"]
    capsys.readouterr()
    assert cli("demo", schema, compute, ["--config", str(p), "--out", out, "--schemes", "G7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{p}: schemes[0]: Input should be 'G1', 'G2' or 'G5' (got 'G7')" in err
    assert cli("demo", schema, compute, ["--config", str(p), "--out", out]) == 0 and seen[-1] == ["G1"]  # file again


def test_schemes_option_for_an_experiment_without_schemes_says_so(tmp_path, capsys):
    p = tmp_path / "c.yaml"
    p.write_text("m: 2\n")
    code = cli("demo", _M, lambda cfg: _outcome(), ["--config", str(p), "--out", str(tmp_path / "o"),
                                                                   "--schemes", "G2"])
    err = capsys.readouterr().err
    assert code == 2 and err == (f"experiments.studies.demo: error: {p}: --schemes: this experiment has no "
                                 "'schemes' key (its keys: m)\n")
    assert not (tmp_path / "o").exists()


def test_table1_takes_schemes_through_the_shared_cli(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(TINY1)
    out = tmp_path / "res"
    with without_figures():  # the tables and provenance are read; the smoke run draws table1's figures
        assert T.main(["--config", str(p), "--out", str(out), "--schemes", "G2", "H1"]) == 0
    sm = pd.read_csv(out / "summary.csv")
    assert sorted(set(sm.scheme)) == ["G2", "H1"]
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["written_by"]["experiment"] == "table1" and prov["config"]["schemes"] == ["G2", "H1"]


def test_level_lists_are_bounded_in_every_experiment(tmp_path):
    from experiments.studies import counterexample, cubic, noise, theorem41, twomesh, valence3

    many = "{n_levels: 80}"
    for schema, text, key in [
        (cubic.Config, f"levels: {many}\n", "levels"),
        (theorem41.Config, f"levels: {many}\n", "levels"),
        (twomesh.Config, f"levels: {many}\n", "levels"),
        (valence3.Config, f"levels: {many}\n", "levels"),
        (noise.Config, f"regular: {{levels: {many}}}\n", "regular.levels"),
        (counterexample.Config, f"levels: {many}\n", "levels"),
    ]:
        p = tmp_path / "c.yaml"
        p.write_text(text)
        with pytest.raises(ConfigError, match=f"{p}: {re.escape(key)}.n_levels: must be <= 64"):
            load_model(p, schema)
