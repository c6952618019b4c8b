"""What every experiment promises, tested once for each (the list is the Makefile's: tests/harness/smokeruns.py).

* **Plugin parity**: hand-written copies of built-ins (tests/plugins/handwritten.py: ``G1_copy`` at ring level,
  ``H1_copy`` of an unsigned H, ``G4_mixed_mesh`` at mesh level, run on fan meshes where the experiment has rings)
  give the built-ins' numbers in every table, and are named in the findings like them.
* **Backends**: the same config run sequentially and on loky's process pool (two workers, which import the plugin
  module themselves) writes the same tables, value for value (timings aside).  In ``make test`` for the experiments
  of :data:`FAST_BACKEND`, for every experiment in ``make test-slow`` (a second run of each, on a process pool).
* **Refused configs**: an unknown key or a bad ``n_jobs`` is one line naming the key and the file, exit status 2,
  and a previous output in the ``--out`` folder is left byte for byte as it was.

Each experiment runs on its smoke config (tests/smoke/<name>.yaml) with the scheme list replaced by the built-ins and
their copies; the previous output of the refusals is the session's shared smoke run (tests/conftest.py).  The
refusals run for every experiment in ``make test``; the parity runs of the experiments of :data:`FAST_PARITY` there
too, the others' in ``make test-slow`` (and CI) only.
"""

from __future__ import annotations

import re
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from tests.harness import smokeruns

H = "tests.plugins.handwritten:"
#: (copy, built-in) pairs of the hand-written plugins.
COPIES = (("G1_copy", "G1"), ("H1_copy", "H1"), ("G4_mixed_mesh", "G4_mixed"))
#: The built-ins, their copies and two signed schemes (whose truths carry the library's sign).
SCHEMES = [orig for _, orig in COPIES] + [H + copy for copy, _ in COPIES] + ["H1_signed", "k_max_signed"]
#: The copies are written from the formulas with plain numpy, not through the library's code: the same numbers to
#: rounding, amplified in fitted constants and residuals (3e-6 relative in a residual of 6e-5 seen).
RTOL = 1e-5
#: Columns that are timings or depend on them (leaderboard speed.csv, table2 meshes.csv): not numbers of a scheme.
TIMING = re.compile(r"second|time|_s$|maxrss|scaled|pilot|measured|^call$|^note$")
#: Columns of references looked up by a scheme's name (the paper's values, closed-form theory): a copy has none.
REFERENCE = re.compile(r"theory|published|paper|^ratio|reference")
#: Fitted columns, and the error columns they are fitted to: a fit to errors at rounding (<= 1e-12, an exact scheme)
#: is a fit to noise, compared only through those errors.
FIT = re.compile(r"^(order|constant|residual|order_median|local_order|n_points|n_levels_at_floor)$")
ERROR = re.compile(r"^(err|error|mean|median)")
EXPERIMENTS = smokeruns.experiments()
#: The experiments whose parity run (on their smoke configs with the plugin copies) is in ``make test``, one per way a
#: scheme is evaluated: the regular-vertex sweep (table1; cubic, noise, valence3 and twomesh evaluate through the same
#: sweep), random meshes (table2), mesh-level and signed schemes on closed surfaces (surfaces), and two cheap ones with
#: checks of their own.  The others' parity and signed-scheme checks are in ``make test-slow`` (and CI): the costliest
#: (measured under load: leaderboard 54 s, compare 28 s, meshers 21 s) and the sweep's other users (0.5-0.7 s each).
FAST_PARITY = ("counterexample", "surfaces", "table1", "table2", "theorem41")
#: The parity runs write their tables, texts and findings only (:func:`smokeruns.without_figures`): the tests here
#: read nothing else, and every figure is drawn by the slow tier's smoke run of its target.


#: The experiments whose loky run (a second run, on a pool of two worker processes that import the library and the
#: plugin) is in ``make test``: a cheap one with a backend key (table1's own smoke run is on loky too, with the
#: built-ins); the loky runs of the others are in ``make test-slow`` (and CI).
FAST_BACKEND = ("theorem41",)


def _params(names, fast):
    """`names`, sorted, those not in `fast` marked slow."""
    return [n if n in fast else pytest.param(n, marks=pytest.mark.slow) for n in sorted(names)]


pytestmark = pytest.mark.skipif(smokeruns.MAKE is None,
                                reason="needs make (the experiments are read from the Makefile)")


def _config(tmp_path, name: str, backend: str, n_jobs: int):
    """The smoke config of `name` with `backend` and `n_jobs` (written to ``<tmp>/<name>-<backend>.yaml``)."""
    data = yaml.safe_load(smokeruns.smoke_config(EXPERIMENTS[name]).read_text())
    if "backend" in data:
        data.update(backend=backend, n_jobs=n_jobs)
    path = tmp_path / f"{name}-{backend}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``runs(name, backend="sequential") -> output folder`` (None for loky if the experiment has no backend key): the
    parity run of experiment `name` on `backend` (loky: two workers), computed once."""
    from experiments.core.runner import _kill_loky_workers

    done = {}

    def get(name, backend="sequential"):
        if (name, backend) not in done:
            module = smokeruns.recipe_module(EXPERIMENTS[name])
            has_backend = "backend" in yaml.safe_load(smokeruns.smoke_config(EXPERIMENTS[name]).read_text())
            if backend != "sequential" and not has_backend:
                done[name, backend] = None
                return None
            tmp = tmp_path_factory.mktemp(f"{name}-{backend}")
            out = tmp / f"out-{backend}"
            n_jobs = 1 if backend == "sequential" else 2
            argv = ["--config", _config(tmp, name, backend, n_jobs), "--out", out, "--schemes", *SCHEMES]
            with smokeruns.without_figures():
                rc, _, err = smokeruns.in_process(module, argv)
            assert rc == 0, f"{module} {' '.join(map(str, argv))}: exit {rc}\n{err[-3000:]}"
            done[name, backend] = out
        return done[name, backend]

    _kill_loky_workers()  # the pool's workers start with this process' sys.path and import the plugin afresh
    yield get
    _kill_loky_workers()
    mod = __import__("sys").modules.get("tests.plugins.handwritten")
    if mod is not None:
        mod.unregister()


def _tables(folder) -> dict[str, pd.DataFrame]:
    return {p.name: pd.read_csv(p, keep_default_na=False, na_values=[""]) for p in sorted(folder.glob("*.csv"))}


def _token(name: str) -> re.Pattern:
    """`name` as a whole scheme name inside a column name or cell (``err_G1``, ``G1@5``; not ``G1_copy``)."""
    return re.compile(rf"(?<![A-Za-z0-9]){re.escape(name)}(?![A-Za-z0-9]|_(?:copy|mesh|signed)\b)")


def _numbers(df: pd.DataFrame) -> list[str]:
    return [c for c in df.columns if not TIMING.search(c) and (pd.api.types.is_numeric_dtype(df[c])
                                                               or pd.api.types.is_bool_dtype(df[c]))]


def _assert_same(a: pd.Series, b: pd.Series, what: str) -> None:
    if pd.api.types.is_bool_dtype(a) or pd.api.types.is_integer_dtype(a):
        assert a.tolist() == b.tolist(), what
    else:
        np.testing.assert_allclose(a.to_numpy(float), b.to_numpy(float), rtol=RTOL, atol=1e-12, equal_nan=True,
                                   err_msg=what)


def _compare_rows(name, fname, df, text, copy, orig) -> int:
    """The rows of `copy` against those of `orig`, matched on the leading text columns (the rows' keys: protocol,
    cell, scheme, ...) with `copy` renamed to `orig`; a key column where the two never agree (a plugin's library)
    is left out.  Returns 1 if rows were compared."""
    cells = df[text].astype(str)
    cell = {n: re.compile(rf"{re.escape(n)}(@\S+)?") for n in (copy, orig)}  # a scheme's cell: G1, G1@5
    named = [c for c in text if cells[c].str.fullmatch(cell[copy]).any()]  # the columns naming the schemes
    if not named:
        return 0
    of_copy = cells[named].apply(lambda col: col.str.fullmatch(cell[copy])).any(axis=1)
    of_orig = cells[named].apply(lambda col: col.str.fullmatch(cell[orig])).any(axis=1)
    a = df[of_copy].copy()
    for c in text:
        a[c] = a[c].astype(str).str.replace(_token(copy), orig, regex=True)
    b = df[of_orig].copy()
    for c in text:
        b[c] = b[c].astype(str)
    if len(a) == len(b):  # the same rows, in the same order
        a, b = a.reset_index(drop=True), b.reset_index(drop=True)
        m = a.merge(b, left_index=True, right_index=True, suffixes=("", "_orig"))
        keys = []
    else:  # rows of user schemes only (compare's 'all N'): matched on the key columns before the first float one
        first = next((i for i, c in enumerate(df.columns) if pd.api.types.is_float_dtype(df[c])), len(df.columns))
        keys = [c for c in df.columns[:first] if set(a[c]) & set(b[c])]
        m = a.merge(b, on=keys, suffixes=("", "_orig"))
    assert len(m) == min(len(a), len(b)) > 0, f"{name} {fname}: rows of {copy} and {orig} do not match on {keys}"
    numbers = [c for c in _numbers(df) if c not in keys and not REFERENCE.search(c)]
    errors = [c for c in numbers if ERROR.search(c) and pd.api.types.is_float_dtype(df[c])]
    at_rounding = (m[[f"{c}_orig" for c in errors]].abs() <= 1e-12).all(axis=1) if errors else pd.Series(False,
                                                                                                         index=m.index)
    for col in numbers:
        rows = ~at_rounding if FIT.match(col) else slice(None)
        _assert_same(m.loc[rows, col], m.loc[rows, f"{col}_orig"], f"{name} {fname}: {col} of {copy} vs {orig}")
    return 1


@pytest.mark.parametrize("name", _params(EXPERIMENTS, FAST_PARITY))
def test_plugin_copies_give_the_builtins_numbers(runs, name):
    seq = runs(name)
    compared = 0
    for fname, df in _tables(seq).items():
        text = [c for c in df.columns if c not in _numbers(df) and not TIMING.search(c)]
        for copy, orig in COPIES:
            # wide tables: a column per scheme (err_G1, G1_cmin)
            for col in df.columns:
                if _token(copy).search(col) and not REFERENCE.search(col):
                    twin = _token(copy).sub(orig, col)
                    assert twin in df.columns, f"{fname}: {col} but no {twin}"
                    _assert_same(df[col], df[twin], f"{name} {fname}: {col} vs {twin}")
                    compared += 1
            # long tables: rows of a scheme (scheme == G1, method == G1@5)
            if text:
                compared += _compare_rows(name, fname, df, text, copy, orig)
    assert compared, f"{name}: no table has numbers of the plugin copies"
    findings = seq / "findings.md"
    if findings.is_file():
        text = findings.read_text()
        for copy, orig in COPIES:
            if _token(orig).search(text):
                assert copy in text, f"{name}: findings.md names {orig} but not its copy {copy}"


def _read(out, name):
    return pd.read_csv(out / name, keep_default_na=False, na_values=[""])


def _counterexample(out):
    s, lim, text = _read(out, "summary.csv"), _read(out, "limit.csv"), (out / "findings.md").read_text()
    # the truth comes from the registry: H1 (unsigned) against |H| = 2, H1_signed against H = -2 (library sign)
    # (to O(r^2 + eta^2): eta = 1/32 at the smoke config's finest level)
    assert lim["H1_signed_cmin"].iloc[-1] == pytest.approx(-2.0, abs=5e-3)
    assert "H1_signed (of H) is not fooled" in text and "G1_copy is never right" in text and "G1_copy ->" in text
    assert list(s.columns).count("H1") == 1


def _cubic(out):
    s = _read(out, "summary.csv").set_index(["surface", "valence", "scheme"])
    # a signed principal curvature against the signed truth of ring_truth (library sign), converging
    assert s.loc[("quadratic", 6, "k_max_signed"), "converges"]


def _leaderboard(out):
    lv, sp = _read(out, "levels.csv"), _read(out, "speed.csv").set_index("scheme")
    assert set(lv.scheme) == {s.split(":")[-1] for s in SCHEMES}  # --schemes replaces the config's list
    assert sp.loc["G1_copy", "library"] == "plugin (tests.plugins.handwritten)"


def _noise(out):
    lv = _read(out, "levels.csv").set_index(["setting", "level", "p", "c", "scheme"])["mean"]
    # the truth of a signed H is H = 1 on the outward sphere and -(a20 + a02) at the regular vertex: without noise
    # H1_signed has H1's errors (a wrong sign would give errors of about 2 |H|)
    np.testing.assert_allclose(lv.xs("H1_signed", level="scheme").xs(0, level="p").to_numpy(),
                               lv.xs("H1", level="scheme").xs(0, level="p").to_numpy(), rtol=1e-9)


def _surfaces(out):
    s = _read(out, "summary.csv").set_index(["surface", "N", "sign", "scheme"])
    # H > 0 on both surfaces and the meshes are outward: the signed H1 has H1's errors where its sign is right
    assert (s.xs("H1_signed", level="scheme").loc["ellipsoid", "median"].to_numpy()
            == s.xs("H1", level="scheme").loc["ellipsoid", "median"].to_numpy()).all()


def _theorem41(out):
    s, text = _read(out, "summary.csv").set_index("scheme"), (out / "findings.md").read_text()
    for copy, _ in COPIES:
        assert f"{copy} (order" in text
    # signed H of the tilted graphs in the library convention (H = -H_graph): H1_signed converges like H1
    assert s.loc["H1_signed", "converges"] and s.loc["H1_signed", "order"] > 1.8
    assert s.loc["H1_signed", "err_finest"] == pytest.approx(s.loc["H1", "err_finest"], rel=1e-9)


def _twomesh(out):
    s, text = _read(out, "summary.csv").set_index(["pair", "quantity", "method"]), (out / "findings.md").read_text()
    # H1_signed is compared with the signed H (library sign), H1 with |H|: same errors
    h = s.xs("H", level="quantity").xs("5-7", level="pair")
    assert h.loc["H1_signed@7", "err_finest"].tolist() == pytest.approx(h.loc["H1@7", "err_finest"].tolist(), rel=1e-9)
    assert "One-ring schemes of K (G1, G4_mixed, G1_copy, G4_mixed_mesh)" in text
    # the default comparison (G5) still runs without the two-valence method needing it
    methods = s.index.get_level_values("method")
    assert "twomesh" in methods and not any(m.startswith("G5@") for m in methods)


def _valence3(out):
    s, lv, text = _read(out, "summary.csv").set_index(["surface", "scheme"]), _read(out, "levels.csv"), (
        out / "findings.md").read_text()
    for copy, orig in COPIES:
        for kind in ("quadratic", "cubic"):
            assert s.loc[(kind, copy), "target"] == s.loc[(kind, orig), "target"]
    assert s.loc[("quadratic", "H1_signed"), "target"] == "H"
    # signed truth -(a20 + a02): on quadratic patches H1_signed has H1's errors (with cubic terms its O(eta) error
    # flips the sign where |H| is small, so they differ there)
    q = lv["surface"] == "quadratic"
    np.testing.assert_allclose(lv.loc[q, "err_H1_signed"], lv.loc[q, "err_H1"], rtol=1e-9)
    # G2 and G5 are not among the schemes: the diagnostics still run, the findings say what was not run
    assert ("quadratic", "G2_vs_H2") in s.index and ("quadratic", "G5") not in s.index
    assert "G5 (not run)" in text and "k_min (through G5) not run" in text


#: What a parity run shows beyond the shared numbers, per experiment (its tables differ): the signed schemes against
#: the library's sign, what the findings say of the copies, what a plugin's rows carry.
SPECIFIC = {"counterexample": _counterexample, "cubic": _cubic, "leaderboard": _leaderboard, "noise": _noise,
            "surfaces": _surfaces, "theorem41": _theorem41, "twomesh": _twomesh, "valence3": _valence3}


@pytest.mark.parametrize("name", _params(SPECIFIC, FAST_PARITY))
def test_signed_schemes_and_plugins_in_the_parity_run(runs, name):
    assert name in EXPERIMENTS, f"{name} is no longer a make target"
    SPECIFIC[name](runs(name))


#: Rows that differ from run to run, whatever the backend (a bug to fix, left out here, reported): pymeshlab's
#: isotropic remeshing (meshers' 'remeshed' families) gave 188 or 194 vertices for the same seed and target length.
UNSTABLE = {"meshers": ("family", re.compile(r"remeshed"))}


@pytest.mark.parametrize("name", _params(EXPERIMENTS, FAST_BACKEND))
def test_loky_gives_the_sequential_numbers(runs, name):
    seq, loky = runs(name), runs(name, "loky")
    if loky is None:
        pytest.skip(f"{name} has no backend key (it runs in its own process only)")
    a, b = _tables(seq), _tables(loky)
    assert a.keys() == b.keys()
    for fname in a:
        x, y = a[fname], b[fname]
        if name in UNSTABLE and UNSTABLE[name][0] in x.columns:
            col, pattern = UNSTABLE[name]
            x, y = (t[~t[col].astype(str).str.contains(pattern)].reset_index(drop=True) for t in (x, y))
        assert list(x.columns) == list(y.columns) and len(x) == len(y), fname
        for col in x.columns:
            if TIMING.search(col):
                continue
            if col in _numbers(x):
                # the same tasks with the same seeds: equal to the last bit, not to a tolerance
                assert x[col].astype(float).equals(y[col].astype(float)), f"{name} {fname}: {col} differs on loky"
            else:
                assert x[col].astype(str).tolist() == y[col].astype(str).tolist(), f"{name} {fname}: {col}"


@pytest.mark.parametrize("edit, key, msg", [
    ({"no_such_key": 1}, "no_such_key", "unknown key no_such_key"),
    ({"n_jobs": 0}, "n_jobs", "n_jobs: must be > 0 (got 0)"),
])
@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_a_refused_config_is_one_line_exit_2_and_keeps_the_previous_output(smoke_runs, tmp_path, name, edit, key,
                                                                            msg):
    target = EXPERIMENTS[name]
    previous = smoke_runs(target)
    assert previous.returncode == 0, previous.why()
    module = smokeruns.recipe_module(target)
    out = tmp_path / "res"
    shutil.copytree(previous.out, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    data = yaml.safe_load(smokeruns.smoke_config(target).read_text())
    if key != "no_such_key" and key not in data:
        pytest.skip(f"{name} has no {key} key")
    data.update(edit)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data, sort_keys=False))
    rc, stdout, stderr = smokeruns.in_process(module, ["--config", bad, "--out", out])
    lines = stderr.splitlines()
    assert rc == 2 and len(lines) == 1, stderr
    assert lines[0].startswith(f"{module}: error: {bad}: ") and msg in lines[0], lines[0]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "res"]  # no temporary folder left
