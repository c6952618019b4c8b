"""experiments.core.runner: derived seeds, task order, backends, atomic output folders, provenance."""

import json
from pathlib import Path

import numpy as np
import pytest

from experiments.core.outputs import _git_commit, atomic_output_dir, write_provenance
from experiments.core.runner import derive_seeds, run_tasks


def _draw(k, seed):
    return k, float(np.random.default_rng(seed).random())


def test_derived_seeds_are_stable_prefixes_and_distinct():
    a = derive_seeds(5, 4)
    assert a == derive_seeds(5, 4)
    assert derive_seeds(5, 6)[:4] == a  # task i's seed does not depend on the number of tasks
    assert len(set(a)) == 4
    assert derive_seeds(6, 4) != a
    assert derive_seeds(5, 4, salt=(1,)) != a


@pytest.mark.parametrize("backend, n_jobs", [("sequential", 1), ("threading", 2), ("loky", 2), ("loky", 1)])
def test_results_in_task_order_and_independent_of_backend(backend, n_jobs):
    tasks = [dict(k=k) for k in range(7)]
    ref = run_tasks(_draw, tasks, seed=3, backend="sequential", n_jobs=1)
    out = run_tasks(_draw, tasks, seed=3, backend=backend, n_jobs=n_jobs)
    assert out == ref
    assert [k for k, _ in out] == list(range(7))


def test_bad_backend_and_n_jobs():
    with pytest.raises(ValueError, match="backend: 'mpi' is not one of"):
        run_tasks(_draw, [dict(k=0)], seed=1, backend="mpi")
    with pytest.raises(ValueError, match="n_jobs: must be >= 1"):
        run_tasks(_draw, [dict(k=0)], seed=1, n_jobs=0)


def _previous_output(final, experiment="demo"):
    """A folder as a previous run of `experiment` leaves it: old.txt and a provenance listing it."""
    final.mkdir()
    (final / "old.txt").write_text("old")
    write_provenance(final, {}, written_by=experiment, files=["old.txt", "provenance.json"])


def test_atomic_output_dir_replaces_on_success(tmp_path):
    final = tmp_path / "res"
    _previous_output(final)
    with atomic_output_dir(final, "demo") as tmp:
        assert tmp != final and tmp.parent == tmp_path
        (tmp / "new.txt").write_text("new")
        assert (final / "old.txt").exists()  # untouched until the block ends
    assert sorted(p.name for p in final.iterdir()) == ["new.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["res"]


def test_atomic_output_dir_keeps_previous_on_error(tmp_path):
    final = tmp_path / "res"
    _previous_output(final)
    with pytest.raises(KeyError):
        with atomic_output_dir(final, "demo") as tmp:
            (tmp / "half.txt").write_text("half")
            raise KeyError("boom")
    assert sorted(p.name for p in final.iterdir()) == ["old.txt", "provenance.json"]
    assert [p.name for p in tmp_path.iterdir()] == ["res"]


def test_provenance_record(tmp_path):
    p = write_provenance(tmp_path, {"M": np.int64(3)}, config_path="c.yaml", seeds=[1, 2], wall_time_s=1.5,
                         extra=np.float64(2.0))
    rec = json.loads(p.read_text())
    assert rec["config"] == {"M": 3} and rec["seeds"] == [1, 2] and rec["wall_time_s"] == 1.5 and rec["extra"] == 2.0
    assert rec["packages"]["numpy"] == np.__version__


def test_provenance_hashes_the_config_file_and_records_the_command(tmp_path):
    import hashlib
    import json

    cfg = tmp_path / "c.yaml"
    cfg.write_text("seed: 1\n")
    rec = json.loads(write_provenance(tmp_path, {"seed": 1}, config_path=str(cfg)).read_text())
    assert rec["config_sha256"] == hashlib.sha256(b"seed: 1\n").hexdigest()
    assert isinstance(rec["argv"], list) and rec["argv"]
    assert set(rec["git"]) == {"commit", "dirty"}


def test_provenance_git_commit_and_dirty_flag(tmp_path, monkeypatch):
    """The commit is HEAD's; dirty means a change outside results/ (tracked, staged or untracked, whatever the
    user's status.showUntrackedFiles), as `git status` sees it; outside a work tree both are None."""
    import os
    import shutil
    import subprocess

    if shutil.which("git") is None:
        pytest.skip("git not installed")
    for key in [k for k in os.environ if k.startswith("GIT_")]:  # e.g. GIT_DIR when run from a git hook
        monkeypatch.delenv(key)
    monkeypatch.setenv("GIT_CONFIG_NOSYSTEM", "1")
    home, repo = tmp_path / "home", tmp_path / "repo"
    home.mkdir()
    repo.mkdir()
    monkeypatch.setenv("HOME", str(home))  # no global config of the user's (signing, hooks), but this one:
    (home / ".gitconfig").write_text("[status]\n\tshowUntrackedFiles = no\n")

    def git(*args):
        return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=repo,
                              capture_output=True, text=True, check=True).stdout.strip()

    assert _git_commit(repo) == {"commit": None, "dirty": None}  # not a work tree
    git("init", "-q")
    assert _git_commit(repo) == {"commit": None, "dirty": False}  # no commit yet
    (repo / "a.txt").write_text("a\n")
    (repo / "results").mkdir()
    (repo / "results" / "r.csv").write_text("1\n")
    git("add", "-A")
    git("commit", "-q", "-m", "one")
    head = git("rev-parse", "HEAD")
    assert _git_commit(repo) == {"commit": head, "dirty": False}
    (repo / "results" / "r.csv").write_text("2\n")
    (repo / "results" / "new.csv").write_text("3\n")
    assert _git_commit(repo) == {"commit": head, "dirty": False}  # results/ does not count
    (repo / "b.txt").write_text("b\n")
    assert _git_commit(repo) == {"commit": head, "dirty": True}  # untracked
    (repo / "b.txt").unlink()
    (repo / "a.txt").write_text("changed\n")
    assert _git_commit(repo) == {"commit": head, "dirty": True}  # modified
    git("add", "a.txt")
    assert _git_commit(repo) == {"commit": head, "dirty": True}  # staged


def test_dask_backend_with_a_scheduler_address_on_loopback():
    """backend 'dask' with an explicit scheduler address (a cluster started here on 127.0.0.1)."""
    distributed = pytest.importorskip("dask.distributed")
    tasks = [dict(k=k) for k in range(5)]
    ref = run_tasks(_draw, tasks, seed=3, backend="sequential", n_jobs=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:  # fmt: skip
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        out = run_tasks(_draw, tasks, seed=3, backend="dask", scheduler=cluster.scheduler_address)
    assert out == ref


def test_previous_output_is_recognised_by_its_provenance(tmp_path):
    from experiments.core.outputs import is_previous_output

    a = tmp_path / "a"
    a.mkdir()
    write_provenance(a, {}, written_by="cubic")
    assert is_previous_output(a, "cubic") and is_previous_output(a) and not is_previous_output(a, "noise")
    b = tmp_path / "b"
    b.mkdir()
    write_provenance(b, {})  # ours, no experiment named (written outside run_cli)
    assert is_previous_output(b, "noise")
    c = tmp_path / "c"
    c.mkdir()
    (c / "provenance.json").write_text('{"written_by": {"tool": "someone-else", "experiment": "cubic"}}')
    assert not is_previous_output(c, "cubic") and not is_previous_output(c)
    (c / "provenance.json").write_text("not json")
    assert not is_previous_output(c)


def test_output_of_the_old_flat_layout_is_a_previous_output_of_the_moved_experiment(tmp_path):
    """`python -m experiments.table1` (before experiments/paper/) wrote results/table1; the moved module reuses it."""
    import json

    from experiments.core.outputs import TOOL, OutputError, check_output_dir, experiment_module, is_previous_output

    assert experiment_module("table1") == "experiments.paper.table1"
    assert experiment_module("cubic") == "experiments.studies.cubic"
    old = tmp_path / "table1"
    old.mkdir()
    (old / "summary.csv").write_text("a\n1\n")
    (old / "provenance.json").write_text(json.dumps({  # as the old layout wrote it
        "written_by": {"tool": TOOL, "experiment": "table1"}, "files": ["provenance.json", "summary.csv"],
        "argv": ["table1.py", "--config", "configs/table1.yaml", "--out", "results/table1"],
        "config": {}, "git": {}, "packages": {}, "created_utc": "2026-12-01T00:00:00Z"}))
    assert is_previous_output(old, "table1") and check_output_dir(old, "table1") == old
    assert not is_previous_output(old, "table2")
    with pytest.raises(OutputError, match="another experiment, not of experiments.paper.table2"):
        check_output_dir(old, "table2")
    legacy = tmp_path / "cubic"  # a record from before `written_by`: recognised by argv[0]
    legacy.mkdir()
    (legacy / "provenance.json").write_text(json.dumps({
        "argv": ["cubic.py", "--config", "configs/cubic.yaml"], "config": {}, "git": {}, "packages": {},
        "created_utc": "2026-11-01T00:00:00Z"}))
    assert is_previous_output(legacy, "cubic") and not is_previous_output(legacy, "noise")


# --- Ctrl-C in loky workers (from the second hostile-input audit, issue 11: each test failed without its fix) --------


@pytest.mark.slow  # loky workers' signal masks
@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the signal mask from /proc")
def test_loky_workers_start_with_ctrl_c_blocked():
    # Before: workers got the terminal's Ctrl-C while their interpreter started (before the initializer
    # ignores it), and each printed a "Fatal Python error" traceback of 20-50 lines.
    import signal

    from experiments.core.runner import run_tasks

    status = run_tasks(Path.read_text, [dict(self=Path("/proc/self/status"))] * 4, n_jobs=2, backend="loky")
    for text in status:
        blocked = int(next(line for line in text.splitlines() if line.startswith("SigBlk:")).split()[1], 16)
        assert blocked & (1 << (signal.SIGINT - 1))
    # ... and the main process is interruptible again afterwards
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())


def test_chunk_sizes_cover_the_samples_once():
    from experiments.core.runner import chunk_sizes

    assert chunk_sizes(10, 4) == [4, 4, 2]
    assert chunk_sizes(8, 4) == [4, 4]
    assert chunk_sizes(3, 2500) == [3]
    assert chunk_sizes(0, 5) == []
