"""Issue 18: one published verdict (experiments/core/verdict.py), one "exact to rounding" verdict
(experiments/core/fitting.py), the sign hint, ``make compare`` and user runs that never touch results/.

The experiments run in this process (their ``main(argv)``, :func:`_run`); the plugins of
``tests/plugins/exact_sphere.py`` are unregistered after each run (``K_sphere`` = 1/|v|^2 is exact on every
origin-centred sphere and not translation invariant, so it must not stay in this process's registry, where the scheme
contract test would pick it up).  ``make table1 SCHEMES=...`` in a subprocess (git status stays clean) is in
``make test-slow``.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from experiments.core.fitting import EXACT_REL, classify_convergence, fit_rows, rounding_floor, sign_hint
from experiments.core.verdict import Measure, compare
from tests.harness.smokeruns import in_process, without_figures

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "tests" / "smoke"
EXACT = "tests.plugins.exact_sphere:K_sphere"
FLIPPED = "tests.plugins.exact_sphere:H_flipped"
RING = "tests.plugins.handwritten:G1_copy"  # a ring-level plugin
MESH = "tests.plugins.rusinkiewicz:rusink_K"  # a mesh-level plugin (Rusinkiewicz 2004)


def _env():
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE") and k not in ("MFLAGS", "GNUMAKEFLAGS")}
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _main(module: str, config: Path, out: Path, *schemes: str, figures: bool = False) -> tuple[int, str]:
    """``python -m <module> --config <config> --out <out> [--schemes ...]``, in this process (``main(argv)``):
    ``(exit status, stderr)``.  The plugin modules of tests/plugins/ it loaded, and the schemes they registered, are
    unregistered afterwards (those registered before, e.g. a plugin another test module imported, stay; so do the
    peers, registered when curvature.peers is first imported).  Without `figures` the run draws none
    (``without_figures``: the tests read its tables and text; the slow tier's smoke runs draw every target's)."""
    from curvature import schemes as registry

    argv = ["--config", config, "--out", out]
    if schemes:
        argv += ["--schemes", *schemes]
    known, loaded = set(registry._REGISTRY), {m for m in sys.modules if m.startswith("tests.plugins.")}
    try:
        with contextlib.nullcontext() if figures else without_figures():
            rc, _, err = in_process(module, argv)
    finally:
        for name in [m for m in sys.modules if m.startswith("tests.plugins.") and m not in loaded]:
            del sys.modules[name]
        for key in set(registry._REGISTRY) - known:
            if registry._REGISTRY[key].module.startswith("tests.plugins."):
                del registry._REGISTRY[key]
    return rc, err


def _run(module: str, config: Path, out: Path, *schemes: str, figures: bool = False) -> None:
    """:func:`_main`, which must succeed."""
    rc, err = _main(module, config, out, *schemes, figures=figures)
    assert rc == 0, err[-3000:]


# --- the exact verdict and the sign hint (analytic) -------------------------------------------------------------
ETA = 0.5 ** np.arange(1, 9)


def test_rounding_floor_is_sqrt_eps_of_the_truth():
    assert EXACT_REL == math.sqrt(np.finfo(np.float64).eps) == 2.0**-26
    assert rounding_floor(4.0) == pytest.approx(4.0 * 2.0**-26)


def test_rounding_level_errors_are_exact_never_a_negative_order():
    err = 1e-16 / ETA**2  # rounding amplified by 1/eta^2: a "negative order" if it were fitted
    conv = classify_convergence(ETA, err, n_finest=4, truth_scale=1.0)
    assert conv.exact and conv.converges and math.isnan(conv.order)
    (row,) = fit_rows(ETA, {"s": err}, 4, 0.5, truth_scale=1.0)
    assert row["exact"] and row["converges"] and math.isnan(row["order"]) and row["n_levels_at_floor"] == len(ETA)
    # without the truth's scale the floor is off: the old behaviour, a negative order
    assert classify_convergence(ETA, err, n_finest=4).order == pytest.approx(-2.0)


def test_a_converging_scheme_that_reaches_rounding_is_fitted_above_the_floor():
    err = np.maximum(3.0 * ETA**2, 1e-17)
    err[-2:] = 1e-17  # the two finest levels at rounding
    (row,) = fit_rows(ETA, {"s": err}, 4, 0.5, truth_scale=1.0)
    assert not row["exact"] and row["n_levels_at_floor"] == 2 and row["order"] == pytest.approx(2.0)


def test_sign_hint_near_twice_the_truth_only_for_signed_quantities():
    assert "sign convention may be flipped" in sign_hint(1.88, 1.0, True)
    assert sign_hint(1.88, 1.0, False) is None
    assert sign_hint(1.0, 1.0, True) is None
    assert sign_hint(float("nan"), 1.0, True) is None


# --- the one published verdict (analytic cases) -----------------------------------------------------------------
PUB = [Measure("A", 0.2, halfwidth=5e-5, converges=False), Measure("B", 0.4, halfwidth=5e-5, converges=False)]


@pytest.mark.parametrize("ours, key", [
    (Measure("x", 0.1, converges=False), "better"),
    (Measure("x", 0.3, converges=False), "within"),
    (Measure("x", 0.5, converges=False), "worse"),
    (Measure("x", 0.5, 0.15, 0.6, converges=False), "within"),  # an interval that overlaps the range
    (Measure("x", 1e-3, converges=True), "converges_alone"),
    (Measure("x", 1e-16, converges=True, exact=True), "exact"),
    (Measure("x", float("nan"), converges=False), "undefined"),
])
def test_verdict_against_constant_published_cells(ours, key):
    v = compare(ours, PUB)
    assert v.key == key
    if key in ("better", "within", "worse"):
        assert v.best == "A" and v.ratio == pytest.approx(ours.value / 0.2)


def test_verdict_against_converging_published_cells():
    pub = PUB + [Measure("C", float("nan"), converges=True, key=12.0),
                 Measure("D", float("nan"), converges=True, key=3.0)]
    assert compare(Measure("x", 5.0, converges=False), pub).key == "no_converge"
    v = compare(Measure("x", 1e-3, converges=True), pub)
    assert v.key == "both_converge" and v.best == "D" and math.isnan(v.ratio)  # C eta constants are not errors
    assert compare(Measure("x", 1.0), []).key == "none"
    assert compare(Measure("x", 1.0), [], what="reference").verdict == "no reference scheme here"


# --- the exact plugin in Table 2 and the leaderboard ------------------------------------------------------------------
@pytest.fixture(scope="module")
def table2_exact(tmp_path_factory):
    out = tmp_path_factory.mktemp("t2") / "table2"
    _run("experiments.paper.table2", SMOKE / "table2.yaml", out, "G1", "G2", "H1", EXACT, FLIPPED)
    return out


@pytest.mark.slow  # a table2 run of its own (the exact verdict in the scorecard: make test)
def test_table2_calls_the_exact_scheme_exact_everywhere(table2_exact):
    s = pd.read_csv(table2_exact / "summary.csv")
    k = s[s.scheme == "K_sphere"]
    assert len(k) and k.exact.all() and (k.published_verdict == "exact to rounding").all()
    assert k.local_order.isna().all()  # no order from rounding noise
    md = (table2_exact / "table2.md").read_text()
    def cells(line):
        return [c.strip() for c in line.strip().strip("|").split("|")]

    ratio_rows = [cells(line) for line in md.splitlines() if line.startswith("| | ratio")]
    head = cells(next(line for line in md.splitlines() if line.startswith("| N |")))
    kcol = [i for i, c in enumerate(head) if "K_sphere" in c][0]
    assert ratio_rows and all(r[kcol] == "exact" for r in ratio_rows)
    comp = (table2_exact / "comparison.md").read_text()
    lines = [line for line in comp.splitlines() if "K_sphere" in line]
    zero_ratio = re.compile(r"(?<![\d.])0\.0+(?![\de])")  # "0.00" as a ratio (0.000e+00 is a median error of 0)
    assert lines and not any(" nan" in line or "| -" in line or zero_ratio.search(line) for line in lines), lines


@pytest.mark.slow  # the same table2 run (sign_hint itself: the analytic tests above)
def test_table2_hints_at_a_flipped_sign(table2_exact):
    comp = (table2_exact / "comparison.md").read_text()
    assert any("H_flipped" in line and "sign convention may be flipped" in line for line in comp.splitlines())
    s = pd.read_csv(table2_exact / "summary.csv")
    assert not any("sign convention" in line and ("G2" in line or "H1**" in line) for line in comp.splitlines())
    assert (s[s.scheme == "H_flipped"].published_verdict == "worse than every published scheme").all()


@pytest.fixture(scope="module")
def leaderboard_exact(tmp_path_factory):
    pytest.importorskip("igl")
    out = tmp_path_factory.mktemp("lb") / "leaderboard"
    _run("experiments.studies.leaderboard", SMOKE / "leaderboard.yaml", out, "G2", "H1_signed", EXACT, FLIPPED)
    return out


@pytest.mark.slow  # a leaderboard run of its own (the exact verdict in the scorecard: make test)
def test_leaderboard_calls_the_exact_scheme_exact(leaderboard_exact):
    s = pd.read_csv(leaderboard_exact / "summary.csv", keep_default_na=False, na_values=["", "nan"])
    sph = s[(s.scheme == "K_sphere") & (s.protocol == "sphere")]
    assert sph.exact.all() and sph.converges.all() and sph.order.isna().all()
    text = (leaderboard_exact / "findings.md").read_text()
    assert "K_sphere (exact)" in text
    assert not any("K_sphere" in line and "K_sphere (nan)" in line for line in text.splitlines())
    assert "Exact to rounding on random spheres, so not ranked" in text
    assert any("H_flipped" in line and "sign convention may be flipped" in line for line in text.splitlines())


# --- make compare --------------------------------------------------------------------------------------------------
def _three_targets(path: Path, references: Path | None = None) -> Path:
    """tests/smoke/compare.yaml with ``targets: [table1, table2, leaderboard]`` (and `references`, if given), at
    `path`."""
    lines = ["targets: [table1, table2, leaderboard]" if line.startswith("targets:")
             else f"references: {references}" if references is not None and line.startswith("references:") else line
             for line in (SMOKE / "compare.yaml").read_text().splitlines()]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def scorecard(tmp_path_factory, smoke_runs):
    """``make compare`` of three plugins on the three targets' smoke configs, against references that are (copies of)
    the session's smoke runs of those configs: compare checks and reuses them, as it does the committed results (its
    recomputing of references that do not match: test_compare_reuses_checked_committed_results_and_refuses_...)."""
    tmp = tmp_path_factory.mktemp("cmp")
    out, refs = tmp / "compare", tmp / "refs"
    for target in ("table1", "table2", "leaderboard"):
        r = smoke_runs(target)
        assert r.returncode == 0, r.why()
        shutil.copytree(r.out, refs / target)
    cfg = _three_targets(tmp / "compare.yaml", refs)
    # no figure: scorecard.png (two thirds of this run's CPU time) is rendered by the slow tier's smoke run of
    # make compare (tests/harness/test_make_targets.py::test_target_renders_its_figures)
    _run("experiments.studies.compare", cfg, out, RING, MESH, EXACT)
    return out


def test_scorecard_has_a_published_verdict_for_every_table_cell(scorecard):
    out = scorecard
    s = pd.read_csv(out / "summary.csv", keep_default_na=False, na_values=["", "nan"])
    assert set(s.scheme) == {"G1_copy", "rusink_K", "K_sphere"}
    tables = s[s.protocol.isin(["table1", "table2"])]
    cells = {("table1", f"n={n}") for n in (4, 6)} | {("table2", f"N={n}") for n in (30, 100)}
    for scheme in ("G1_copy", "rusink_K"):
        mine = tables[tables.scheme == scheme]
        assert cells <= set(zip(mine.protocol, mine.cell))
        assert (mine.vs_published.str.len() > 0).all()
    protocols = set(s.protocol)
    assert {"leaderboard regular", "leaderboard sphere", "leaderboard ellipsoid", "leaderboard torus",
            "leaderboard noise"} <= protocols
    # G1_copy is G1 by hand: its numbers are G1's, and so are its verdicts against the references
    t1 = s[(s.protocol == "table1") & (s.scheme == "G1_copy")]
    assert (t1["rank"].str.len() > 0).all()
    md = (out / "scorecard.md").read_text()
    assert "## table1" in md and "## table2" in md and "## leaderboard sphere" in md
    refs = json.loads((out / "provenance.json").read_text())["references"]
    assert all(refs[t]["reused"] for t in ("table1", "table2", "leaderboard")), refs


@pytest.mark.slow  # recomputes three references and draws scorecard.png (the leaderboard's panels among them)
def test_recomputed_references_give_the_same_scorecard_and_draw_every_panel(scorecard, tmp_path):
    """The scorecard's run with ``references: results`` (the committed results, which do not match the smoke
    configs: every reference recomputed, the leaderboard's split by protocol) and its figure: the same rows and
    numbers as against the reused references."""
    out = tmp_path / "compare"
    _run("experiments.studies.compare", _three_targets(tmp_path / "compare.yaml"), out, RING, MESH, EXACT,
         figures=True)
    refs = json.loads((out / "provenance.json").read_text())["references"]
    assert not any(refs[t]["reused"] for t in ("table1", "table2", "leaderboard")), refs
    assert (out / "scorecard.png").stat().st_size > 10_000
    a = pd.read_csv(scorecard / "summary.csv", keep_default_na=False, na_values=["", "nan"])
    b = pd.read_csv(out / "summary.csv", keep_default_na=False, na_values=["", "nan"])
    assert list(a.columns) == list(b.columns) and len(a) == len(b)
    for c in a.columns:
        if pd.api.types.is_float_dtype(a[c]):
            np.testing.assert_allclose(b[c], a[c], rtol=1e-9, equal_nan=True, err_msg=c)
        else:
            assert list(a[c]) == list(b[c]), c


def test_scorecard_calls_the_exact_plugin_exact(scorecard):
    out = scorecard
    s = pd.read_csv(out / "summary.csv", keep_default_na=False, na_values=["", "nan"])
    k = s[(s.scheme == "K_sphere") & s.protocol.isin(["table2", "leaderboard sphere"])]
    assert len(k) and k.exact.all()
    assert (k[k.protocol == "table2"].vs_published == "exact to rounding").all()
    md = (out / "scorecard.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("|") and "K_sphere" in line and "exact" in line]
    assert rows and not any(" nan" in r or "| -" in r for r in rows)


def _compare(config: Path, out: Path) -> None:
    """``python -m experiments.studies.compare --config <config> --out <out>``, in this process."""
    _run("experiments.studies.compare", config, out)


@pytest.mark.slow  # five compare runs, three recomputing Table 1 (a reuse that passes its checks: the scorecard)
def test_compare_reuses_checked_committed_results_and_refuses_tampered_ones(tmp_path, smoke_runs):
    refs = tmp_path / "refs"
    table1 = smoke_runs("table1")  # the session's run of tests/smoke/table1.yaml, as committed results
    assert table1.returncode == 0, table1.why()
    shutil.copytree(table1.out, refs / "table1")
    cfg = tmp_path / "compare.yaml"
    cfg.write_text(f"schemes: ['{RING}']\ntargets: [table1]\ntable1: {SMOKE / 'table1.yaml'}\n"
                   f"references: {refs}\nn_jobs: 1\nbackend: sequential\n")
    _compare(cfg, tmp_path / "a")
    info = json.loads((tmp_path / "a" / "provenance.json").read_text())["references"]["table1"]
    assert info["reused"] and info["spot_check"] == "G1" and info["spot_check_rel_diff"] <= 1e-9
    a = pd.read_csv(tmp_path / "a" / "summary.csv")
    # tamper with the spot-checked scheme's committed numbers: not reused, recomputed, the same scorecard numbers
    summ = refs / "table1" / "summary.csv"
    d = pd.read_csv(summ)
    d.loc[d.scheme == "G1", "limit"] *= 1.01
    d.to_csv(summ, index=False)
    _compare(cfg, tmp_path / "b")
    info = json.loads((tmp_path / "b" / "provenance.json").read_text())["references"]["table1"]
    assert not info["reused"] and "spot check failed" in info["why"]
    b = pd.read_csv(tmp_path / "b" / "summary.csv")
    assert np.allclose(a.error, b.error, rtol=1e-12, equal_nan=True) and list(a["rank"]) == list(b["rank"])
    # a config that differs from the one recorded: not reused
    other = tmp_path / "t1.yaml"
    other.write_text((SMOKE / "table1.yaml").read_text().replace("seed: 7", "seed: 8"))
    cfg.write_text(cfg.read_text().replace(str(SMOKE / "table1.yaml"), str(other)))
    _compare(cfg, tmp_path / "c")
    info = json.loads((tmp_path / "c" / "provenance.json").read_text())["references"]["table1"]
    assert not info["reused"] and "seed" in info["why"]
    # overrides (make compare's smaller Table 1): the committed config no longer matches, so not reused; said
    cfg.write_text(cfg.read_text().replace(str(other), str(SMOKE / "table1.yaml")) + "overrides: {table1: {M: 12}}\n")
    _compare(cfg, tmp_path / "d")
    info = json.loads((tmp_path / "d" / "provenance.json").read_text())["references"]["table1"]
    assert not info["reused"] and "overrides" in info["why"] and "M" in info["why"]
    assert "**table1 at a smaller size**: `M: 12`" in (tmp_path / "d" / "scorecard.md").read_text()
    # an override of a key the target does not have: one line naming it, exit 2
    cfg.write_text(cfg.read_text().replace("{M: 12}", "{M: 12, bogus: 1}"))
    rc, err = _main("experiments.studies.compare", cfg, tmp_path / "e")
    assert rc == 2 and "bogus" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "e").exists()


# --- user runs never touch results/ -------------------------------------------------------------------------------
def _make_n(*args) -> str:
    res = subprocess.run(["make", "-n", "--no-print-directory", "-o", ".venv/.installed", *args,
                          f"PY={sys.executable}"], cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return res.stdout


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_writes_user_runs_to_runs_unless_results_dir_is_given():
    assert "--out results/table1" in _make_n("table1")
    assert "--out runs/table1" in _make_n("table1", "SCHEMES=G2 G5")
    assert "--out /tmp/mine/table1" in _make_n("table1", "SCHEMES=G2", "RESULTS_DIR=/tmp/mine")
    assert "--out runs/compare" in _make_n("compare", "SCHEMES=G2")
    assert "--out runs/compare" in _make_n("compare")
    assert "--out /tmp/mine/compare" in _make_n("compare", "RESULTS_DIR=/tmp/mine")
    assert "runs/" in (ROOT / ".gitignore").read_text().split()


@pytest.mark.slow  # make and a table1 run in a subprocess; the routing to runs/ and its .gitignore line are checked by
# test_make_writes_user_runs_to_runs_unless_results_dir_is_given in make test
@pytest.mark.skipif(shutil.which("make") is None or shutil.which("git") is None, reason="needs make and git")
def test_make_table1_with_schemes_leaves_git_status_clean():
    if (ROOT / "runs" / "table1").exists():
        pytest.skip("runs/table1 exists: a user's run, not overwritten by a test")
    if not (ROOT / ".git").exists():
        pytest.skip("not a git work tree")
    before = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
    made_runs = not (ROOT / "runs").exists()
    try:
        argv = ["make", "--no-print-directory", "-o", ".venv/.installed", "table1", f"PY={sys.executable}",
                f"CONFIG_DIR={SMOKE}", f"SCHEMES=G2 {RING}"]
        res = subprocess.run(argv, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stderr[-2000:]
        assert "wrote runs/table1" in res.stdout
        after = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
        assert after == before
        from tools import readme

        text = (ROOT / "README.md").read_text()
        assert readme.render(text, ROOT) == text  # the README still matches the committed results
    finally:  # remove only what this test wrote
        shutil.rmtree(ROOT / "runs" / "table1", ignore_errors=True)
        if made_runs and (ROOT / "runs").is_dir() and not any((ROOT / "runs").iterdir()):
            (ROOT / "runs").rmdir()


def test_sign_hint_only_for_orientation_signed_quantities():
    """K is registered signed, but its sign does not follow the orientation: no hint for K at 2|K| (leaderboard)."""
    from experiments.core.fitting import orientation_signed

    assert orientation_signed("H1_signed") and orientation_signed("k_max_signed") and orientation_signed("H_mixed")
    assert not orientation_signed("G5") and not orientation_signed("G4_mixed") and not orientation_signed("H1")
