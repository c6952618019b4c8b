"""The experiments report progress through the shared reporter (curvature._progress) when stderr is a file."""

from __future__ import annotations


def _neg(x):
    return -x


def test_run_tasks_reports_when_stderr_is_not_a_terminal(capsys):
    from experiments.core.runner import run_tasks

    assert run_tasks(_neg, [{"x": -i} for i in range(4)], n_jobs=1, desc="tasks-demo") == [0, 1, 2, 3]
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith("tasks-demo: 4 tasks in ") and len(err) == 4  # 25, 50, 75 %, then the final line
    run_tasks(_neg, [{"x": 1}], n_jobs=1, progress=False)
    assert capsys.readouterr().err == ""
