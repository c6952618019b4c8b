"""experiments.core.outcome: the shared command line, atomic writing with provenance, figures."""

import json
from typing import Annotated

import pandas as pd
import pytest
from pydantic import Field

from experiments.core.config import ConfigError, Model
from experiments.core.outcome import Outcome, cli, run_cli, write_outcome
from experiments.core.plots import mpl, save_figure


def _outcome(**over):
    base = dict(
        tables={"summary.csv": pd.DataFrame({"x": [0.1, 1 / 3]})},
        figures={},
        findings="# F\n\ntext\n\n\n",
        texts={"note.txt": "as is\n\n"},
        seeds=[1, 2],
        extra={"experiment": "t"},
    )
    base.update(over)
    return Outcome(**base)


def test_write_outcome_files_and_provenance(tmp_path):
    class K(Model):
        k: int = 1

    write_outcome(_outcome(), tmp_path / "out", K(), "c.yaml", 0.0)
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir()) == ["findings.md", "note.txt", "provenance.json", "summary.csv"]
    assert (out / "summary.csv").read_text() == "x\n0.1\n0.3333333333\n"  # %.10g by default
    assert (out / "findings.md").read_text() == "# F\n\ntext\n"  # trailing blank lines folded to one newline
    assert (out / "note.txt").read_text() == "as is\n\n"  # other texts verbatim
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["config"] == {"k": 1} and prov["seeds"] == [1, 2] and prov["experiment"] == "t"
    assert prov["config_path"] == "c.yaml" and prov["wall_time_s"] > 0


def test_write_outcome_without_findings_and_full_precision(tmp_path):
    write_outcome(_outcome(findings=None, texts={}, float_format=None), tmp_path / "o", Model(), None, 0.0)
    assert not (tmp_path / "o" / "findings.md").exists()
    assert (tmp_path / "o" / "summary.csv").read_text() == f"x\n0.1\n{1 / 3!r}\n"


def test_write_outcome_needs_summary_and_leaves_old_folder_on_error(tmp_path):
    out = tmp_path / "o"
    write_outcome(_outcome(findings=None, texts={"old.txt": "keep"}), out, Model(), None, 0.0, experiment="demo")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(before) == ["old.txt", "provenance.json", "summary.csv"]
    with pytest.raises(RuntimeError, match="no summary.csv"):  # a bug of the experiment, not bad input (exit 1)
        write_outcome(_outcome(tables={"other.csv": pd.DataFrame()}), out, Model(), None, 0.0, experiment="demo")

    def boom(path):
        raise RuntimeError("plot failed")

    with pytest.raises(RuntimeError, match="plot failed"):
        write_outcome(_outcome(figures={"f.png": boom}), out, Model(), None, 0.0, experiment="demo")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["o"]  # no temporary folder left behind


def test_run_cli_error_is_one_line_and_exit_2(tmp_path, capsys):
    def work(config, out, t0):
        raise ConfigError(f"{config}: key: must be\n   > 0")

    code = run_cli("demo", work, ["--config", "c.yaml", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err == "experiments.studies.demo: error: c.yaml: key: must be > 0\n"
    assert not (tmp_path / "o").exists()


def test_run_cli_defaults_and_success_line(capsys):
    seen = {}

    def work(config, out, t0):
        seen.update(config=config, out=out)

    assert run_cli("demo", work, []) == 0
    assert seen == {"config": "configs/demo.yaml", "out": "results/demo"}
    assert capsys.readouterr().out.startswith("experiments.studies.demo: wrote results/demo in ")


def test_a_run_called_from_a_program_leaves_the_garbage_collector_alone(tmp_path, capsys, monkeypatch):
    """Only a process's entry point freezes its heap before it exits (curvature._exit): run_cli and the library's
    command called in-process, as here, on success and on error, do not; as ``__main__`` they do."""
    import gc
    import sys
    import types

    import curvature.cli

    def work(config, out, t0):
        if config == "bad.yaml":
            raise ConfigError("bad.yaml: no")

    before = gc.get_freeze_count()
    assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == 0
    assert run_cli("demo", work, ["--config", "bad.yaml", "--out", str(tmp_path / "o")]) == 2
    assert curvature.cli.main([str(tmp_path / "missing.ply")]) != 0  # a missing mesh file
    assert gc.get_freeze_count() == before
    # run as python -m experiments.studies.demo: frozen (thawed again here)
    main = types.ModuleType("__main__")
    main.__spec__ = types.SimpleNamespace(name="experiments.studies.demo")
    monkeypatch.setitem(sys.modules, "__main__", main)
    try:
        assert run_cli("demo", work, ["--out", str(tmp_path / "o")]) == 0
        assert gc.get_freeze_count() > before
    finally:
        gc.unfreeze()


def test_cli_validates_config_then_writes(tmp_path, capsys):
    class Demo(Model):
        m: Annotated[int, Field(gt=0)] = 1

    def compute(cfg):
        """Demo."""
        return _outcome(findings=f"m = {cfg.m}")

    bad = tmp_path / "bad.yaml"
    bad.write_text("m: 0\n")
    assert cli("demo", Demo, compute)(["--config", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert f"{bad}: m: must be > 0" in capsys.readouterr().err
    good = tmp_path / "good.yaml"
    good.write_text("m: 3\n")
    assert cli("demo", Demo, compute)(["--config", str(good), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "findings.md").read_text() == "m = 3\n"


def test_an_input_check_raised_while_computing_names_the_config_file(tmp_path, capsys):
    # Before: "experiments.studies.counterexample: error: c_values: need at least two values ..." (no file).
    from experiments.studies import counterexample

    p = tmp_path / "ce.yaml"
    p.write_text("c_values: [1.0]\n")  # valid for the model, refused by compute
    assert counterexample.main(["--config", str(p), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"experiments.studies.counterexample: error: {p}: c_values: need at least two values of c to show "
        "c-independence"]
    assert not (tmp_path / "o").exists()


def _valence2(backend):
    from curvature.sampling import regular_rings
    from experiments.core.runner import run_tasks

    return run_tasks(regular_rings, [dict(coeffs=[1.0, 0.0, 1.0], n=2, l1=0.1)] * 2, n_jobs=2, backend=backend)


def _numpy_bug(backend):
    import numpy as np

    from experiments.core.runner import run_tasks

    return run_tasks(np.ones, [dict(shape=-1)] * 2, n_jobs=2, backend=backend)


@pytest.mark.parametrize("backend", ["sequential", "threading",
                                     pytest.param("loky", marks=pytest.mark.slow)])  # slow: a loky pool per case
@pytest.mark.parametrize("fn, code, text", [
    (_valence2, 2, "{cfg}: n: the valence must be >= 3, got 2"),  # the library's input check, in a worker or not
    (_numpy_bug, 1, "internal error: ValueError: negative dimensions are not allowed (CURVATURE_TRACEBACK=1"),
])
def test_value_errors_of_compute_are_input_errors_only_when_our_checks_raise_them(fn, code, text, backend, tmp_path,
                                                                                  capsys, monkeypatch):
    monkeypatch.delenv("CURVATURE_TRACEBACK", raising=False)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("{}\n")
    assert cli("demo", Model, lambda c: fn(backend))(["--config", str(cfg), "--out", str(tmp_path / "o")]) == code
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("experiments.studies.demo: error: " + text.format(cfg=cfg)), err


@pytest.mark.parametrize("bug", [
    lambda: __import__("numpy").ones(3) + __import__("numpy").ones(2),  # broadcasting: an expression of ours
    lambda: pd.DataFrame({"a": [1, 2], "b": [1]}),  # raised inside pandas
    lambda: float("x"),  # a conversion
])
def test_a_value_error_of_a_bug_in_compute_is_an_internal_error_not_a_config_error(bug, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("CURVATURE_TRACEBACK", raising=False)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("{}\n")
    assert cli("demo", Model, lambda c: bug())(["--config", str(cfg), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("experiments.studies.demo: error: internal error: ValueError: ")
    assert str(cfg) not in err[0] and err[0].endswith("(CURVATURE_TRACEBACK=1 shows the traceback)")
    monkeypatch.setenv("CURVATURE_TRACEBACK", "1")
    with pytest.raises(ValueError):
        cli("demo", Model, lambda c: bug())(["--config", str(cfg), "--out", str(tmp_path / "o")])


def test_save_figure_writes_and_closes(tmp_path):
    plt = mpl()
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [0, 1])
    n_before = len(plt.get_fignums())
    save_figure(fig, tmp_path / "a.png", tight_layout={"rect": (0, 0.1, 1, 1)})
    assert len(plt.get_fignums()) == n_before - 1
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    fig, _ = plt.subplots(figsize=(2, 2))
    save_figure(fig, tmp_path / "b.png", tight_layout=False, dpi=50)
    from matplotlib.image import imread

    assert imread(tmp_path / "b.png").shape[:2] == (100, 100)  # 2 in x 50 dpi


def test_usage_errors_are_one_line_exit_2(capsys):
    for argv in (["--bogus"], ["--schemes"], ["--out"]):
        with pytest.raises(SystemExit) as exc:
            run_cli("demo", lambda c, o, t0: None, argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1
        assert err.startswith("python -m experiments.studies.demo: error: ")
