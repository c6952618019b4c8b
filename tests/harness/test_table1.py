"""make table1: config strictness, reproducibility across backends, atomic output, theory, convergence."""

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import curvature
from curvature.sampling import borrelli_coefficients, patch_curvature, regular_rings
from experiments.core.config import ConfigError
from experiments.paper import table1 as T
from experiments.paper.table1_theory import (
    beta,
    error_law,
    has_closed_form,
    law_quantities,
    law_quantity,
    leading_defect,
    ratio_theory,
    rho,
    ring_coefficients,
    theory_limit_errors,
    theory_limits,
)
from tests.harness.smokeruns import without_figures

PUBLISHED = "configs/published/table1.yaml"

TINY = """
valences: [5, 6]
schemes: [G1, G2, G5, H1]
M: 30
chunk: 8
levels: {coarsest: 0.015625, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
symmetry_check: {enabled: false}
level_scan: {enabled: false}
published: %s
seed: 7
n_jobs: 1
backend: sequential
"""


def _tiny_config(folder):
    from pathlib import Path

    pub = Path(__file__).resolve().parents[2] / PUBLISHED
    p = folder / "tiny.yaml"
    p.write_text(TINY % pub)
    return p


@pytest.fixture
def tiny(tmp_path):
    return _tiny_config(tmp_path)


@pytest.fixture(scope="module")
def tiny_output(tmp_path_factory):
    """One ``T.run`` of TINY (``<tmp>/res``, written by ``T.run(cfg, out, config_path=...)``), shared: tests read it,
    or copy it (``shutil.copytree``) as the previous results a failed or refused run must keep."""
    d = tmp_path_factory.mktemp("table1_tiny")
    cfg_path = _tiny_config(d)
    out = d / "res"
    with without_figures():  # convergence.png: the slow tier's smoke run (tests/harness/test_make_targets.py)
        T.run(T.load_config(cfg_path), out, config_path=str(cfg_path))
    return out


def _write(tmp_path, text, name="c.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


# --- config strictness ----------------------------------------------------------------


@pytest.mark.parametrize(
    "text, key",
    [
        ("valences: [4, 5]\nbogus: 1\n", "unknown key bogus"),
        ("levels: {coarsest: 0.1, n_level: 3}\n", "unknown key levels.n_level"),
        ("M: ten\n", "M: Input should be a valid integer"),
        ("valences: 5\n", "valences: Input should be a valid list"),
        ("valences: [2, 5]\n", "valences[0]: must be >= 3"),
        ("valences: [5, 5]\n", "valences: 5 is listed twice"),
        ("M: 0\n", "M: must be > 0"),
        ("levels: {coarsest: 0.0}\n", "levels.coarsest: must be > 0"),
        ("levels: {coarsest: -0.125}\n", "levels.coarsest: must be > 0"),
        ("levels: {ratio: 1.5}\n", "levels.ratio: must be < 1"),
        ("schemes: [G2, G7]\n", "schemes: scheme: unknown name 'G7'"),
        ("schemes: [G2, area_mixed]\n", "schemes: scheme 'area_mixed': an auxiliary quantity"),
        ("schemes: [G2, not_a_module_zz:f]\n", "schemes: scheme 'not_a_module_zz:f': cannot import module"),
        ("coefficients: {family: cauchy}\n",
         "coefficients.family: Input should be 'uniform', 'uniform_positive' or 'normal'"),
        ("surface: quartic\n", "surface: Input should be 'quadratic' or 'cubic'"),
        ("backend: mpi\n", "backend: Input should be 'loky'"),
        ("fit: {n_finest: 20}\n", "fit.n_finest: 20 exceeds levels.n_levels"),
        ("valences: [4, 5\n", "malformed YAML"),
    ],
)
def test_config_errors_name_key_and_file(tmp_path, text, key):
    if not text.startswith("schemes:"):
        text = "schemes: [G2, G5]\n" + text  # the required key
    p = _write(tmp_path, text)
    with pytest.raises(ConfigError) as exc:
        T.load_config(p)
    msg = str(exc.value)
    assert key in msg
    assert str(p) in msg
    assert "\n" not in msg


def test_default_config_loads_and_matches_defaults():
    cfg = T.load_config("configs/table1.yaml")
    assert cfg.valences == list(range(3, 11))
    assert cfg.M == 10_000
    assert list(T.l1_levels(cfg)) == [2.0**-k for k in range(3, 13)]
    assert cfg.schemes == ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]  # the YAML's list, not code


def test_cli_bad_config_one_line_no_traceback(tmp_path, capsys):
    p = _write(tmp_path, "schemes: [G2]\nM: -3\n")
    rc = T.main(["--config", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc != 0
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "M: must be > 0" in err and str(p) in err
    assert not (tmp_path / "out").exists()


def test_cli_missing_config(tmp_path, capsys):
    rc = T.main(["--config", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc != 0 and "config file not found" in err and err.count("\n") == 1


# --- published table ----------------------------------------------------------------


def test_published_table_transcription():
    pub = T.load_published(PUBLISHED)
    assert len(pub) == 20  # 5 valences x 4 columns
    assert pub[(4, "G1")] == {"value": 46.016, "eta": False, "text": "4.6016e+01"}
    assert pub[(6, "G2")]["eta"] and pub[(6, "G2")]["value"] == 12.903
    assert [n for n in range(4, 9) if pub[(n, "G5")]["eta"]] == [5, 6, 7, 8]
    assert [n for n in range(4, 9) if pub[(n, "G1")]["eta"]] == [6]


@pytest.mark.parametrize(
    "cell, match",
    [('"1.0 eps"', "expected '<number>' or '<number> eta'"), ("1.0", "quoted string"), ('"x eta"', "is not a number")],
)
def test_published_table_rejects_bad_cells(tmp_path, cell, match):
    p = _write(tmp_path, f"source: x\nkey: n\ncolumns: {{eps2: G2}}\nrows:\n  - {{n: 5, eps2: {cell}}}\n")
    with pytest.raises(ConfigError, match=match):
        T.load_published(p)


# --- reproducibility ------------------------------------------------------------------


def _numbers(cfg):
    res = T.sample(cfg)
    return res["errors"], res["eta"]


def test_the_seed_sets_the_numbers(tiny):
    # (the same numbers on every backend: tests/harness/test_experiment_contract.py and test_runner.py)
    cfg = T.load_config(tiny)
    e1, eta1 = _numbers(cfg)
    assert e1.shape == (2, 4, 4, 30)
    # a different seed gives different coefficients
    e3, _ = _numbers(cfg.model_copy(update={"seed": 8}))
    assert not np.array_equal(e1, e3)


@pytest.mark.slow  # a dask LocalCluster
def test_identical_with_dask_local_cluster(tiny):
    pytest.importorskip("dask.distributed")
    cfg = T.load_config(tiny)
    e1, _ = _numbers(cfg)
    e2, _ = _numbers(cfg.model_copy(update={"backend": "dask", "scheduler": None}))
    np.testing.assert_array_equal(e1, e2)


# --- outputs --------------------------------------------------------------------------


def test_run_writes_every_output(tiny_output):
    out = tiny_output
    names = {p.name for p in out.iterdir()}
    assert {"errors.csv", "summary.csv", "ratios.csv", "table1.md", "table1.tex", "comparison.md",
            "provenance.json"} <= names
    ef = pd.read_csv(out / "errors.csv")
    assert list(ef.columns) == ["valence", "scheme", "level", "l1", "eta", "mean_abs_error", "median_abs_error",
                                "max_abs_error", "n_samples"]
    assert len(ef) == 2 * 4 * 4 and (ef.n_samples == 30).all()
    sm = pd.read_csv(out / "summary.csv")
    assert list(sm.columns[:9]) == ["valence", "scheme", "converges", "order", "constant", "limit", "theory_limit",
                                    "published", "verdict"]
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["wall_time_s"] > 0 and prov["config"]["M"] == 30


def test_atomic_output_keeps_previous_results_on_failure(tiny, tiny_output, tmp_path, monkeypatch):
    cfg = T.load_config(tiny)
    out = tmp_path / "res"
    shutil.copytree(tiny_output, out)  # a previous table1 output (the harness only replaces its own outputs)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def boom(*a, **k):
        raise RuntimeError("plot failed")

    monkeypatch.setattr(T, "plot_convergence", boom)
    with pytest.raises(RuntimeError, match="plot failed"):
        T.run(cfg.model_copy(update={"seed": 8}), out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir() if p.name != "tiny.yaml"] == ["res"]  # no temporary folder left


# --- theory ---------------------------------------------------------------------------


A_FEW = np.array([[1.0, 0.5, -2.0], [3.0, -1.0, 1.0], [-0.7, 2.0, 0.4], [2.0, 0.0, 2.0]])


@pytest.mark.parametrize("n", [3, 5, 7, 8, 9])
def test_gauss_map_defect_equals_borrelli(n):
    pc = patch_curvature(A_FEW)
    b = ring_coefficients(n)
    assert (b["A"], b["B"]) == borrelli_coefficients(n)  # one source for A', B'
    bor = b["A"] * pc["K"] + b["B"] * (pc["k_max"] ** 2 + pc["k_min"] ** 2)
    np.testing.assert_allclose(leading_defect(A_FEW, n), bor, rtol=1e-12, atol=1e-12)
    assert b["A"] + 2 * b["B"] == pytest.approx(b["S"], rel=1e-14)  # S_p' = A' + 2B'
    assert b["A_sum"] == pytest.approx(b["A"], rel=1e-13)


def test_valence4_defect_and_A():
    np.testing.assert_allclose(leading_defect(A_FEW, 4), 4 * A_FEW[:, 0] * A_FEW[:, 2], rtol=1e-13)
    # The Gauss map and Borrelli et al.'s valence-4 result (the theory column at n = 4) agree: K + a11^2.
    from curvature.sampling import borrelli_valence4

    np.testing.assert_allclose(leading_defect(A_FEW, 4), borrelli_valence4(A_FEW), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(theory_limits(A_FEW, 4)["G2"], borrelli_valence4(A_FEW), rtol=1e-13)
    b = ring_coefficients(4)
    assert b["A"] == pytest.approx(0.75) and b["A_sum"] == pytest.approx(1.0)


@pytest.mark.parametrize("n", [3, 4, 5, 7, 8])
def test_theory_limit_matches_measured_at_small_eta(n):
    lim = theory_limits(A_FEW, n)
    schemes = ["G1", "G2", "G3", "G4", "G4_mixed", "H1"] + (["G5"] if n != 3 else [])
    prev = None
    for l1 in (2.0**-8, 2.0**-10):
        vals = curvature.ring_curvature(regular_rings(A_FEW, n, l1), schemes)
        dev = max(np.max(np.abs(vals[s] - lim[s])) for s in schemes)
        assert dev < 1000 * l1**2  # O(eta^2 |a|^4) with |a| <= 3 (values are O(10))
        if prev is not None:
            assert dev < prev / 8  # and shrinking like eta^2 (factor 16 per halving)
        prev = dev


@pytest.mark.parametrize("n", [5, 7, 8])
def test_g2_limit_is_beta_times_principal_gap(n):
    a = np.array([[1.3, -0.4, 0.2]])
    pc = patch_curvature(a)
    g2 = curvature.ring_curvature(regular_rings(a, n, 2.0**-11), "G2")
    gap2 = (pc["k_max"] - pc["k_min"]) ** 2
    assert (g2 - pc["K"]) / gap2 == pytest.approx(beta(n), abs=1e-5)


def test_beta_values():
    assert beta(6) == pytest.approx(0.0, abs=1e-15)
    assert beta(5) == pytest.approx(0.0477458, rel=1e-5)
    assert beta(7) == pytest.approx(-0.0308725, rel=1e-5)
    assert beta(8) == pytest.approx(-0.0517767, rel=1e-5)
    assert abs(beta(7)) / abs(beta(8)) == pytest.approx(0.5963, abs=1e-4)
    assert abs(beta(5)) / abs(beta(8)) == pytest.approx(0.9221, abs=1e-4)


@pytest.mark.parametrize("n", [3, 5, 6, 7, 8, 9, 12])
def test_rho_minus_one_is_eight_b_over_ring_area(n):
    # The identity behind G1's distribution-free ratios: 8 B' / A(p) = rho - 1 = (1/2 - c) / (1 + c).
    b = ring_coefficients(n)
    c = np.cos(2 * np.pi / n)
    assert 8 * b["B"] / b["area"] == pytest.approx(rho(n) - 1, abs=1e-14)
    assert rho(n) - 1 == pytest.approx((0.5 - c) / (1 + c), abs=1e-14)


@pytest.mark.parametrize("n", [3, 5, 7, 8, 9])
def test_g1_error_tends_to_rho_minus_one_times_half_3h2_minus_k(n):
    # Measured on the paper's rings, for coefficient vectors of every sign pattern: pointwise,
    # (G1 - K) / ((3H^2 - K)/2) -> rho - 1, so eps1(n)/eps1(m) cannot depend on how a is drawn.
    rng = np.random.default_rng(n)
    a = np.vstack([rng.uniform(-3, 3, (50, 3)), rng.uniform(0, 3, (50, 3)), rng.normal(0, 2, (50, 3))])
    pc = patch_curvature(a)
    q = 3 * pc["H"] ** 2 - pc["K"]
    assert (q > 0).all()
    g1 = curvature.ring_curvature(regular_rings(a, n, 2.0**-11), "G1")
    np.testing.assert_allclose((g1 - pc["K"]) / (q / 2), rho(n) - 1, atol=2e-4)


def test_g1_ratios_are_distribution_free():
    by_family = []
    for draw in (lambda r: r.uniform(-10, 10, (400, 3)), lambda r: r.uniform(0, 10, (400, 3)),
                 lambda r: r.normal(0, 3, (400, 3))):
        a = draw(np.random.default_rng(3))
        e = {n: np.mean(np.abs(curvature.ring_curvature(regular_rings(a, n, 2.0**-11), "G1")
                               - patch_curvature(a)["K"])) for n in (5, 7, 8)}
        by_family.append((e[5] / e[7], e[5] / e[8], e[7] / e[8]))
    c = {n: np.cos(2 * np.pi / n) for n in (5, 7, 8)}
    f = {n: abs(0.5 - c[n]) / (1 + c[n]) for n in c}
    expected = (f[5] / f[7], f[5] / f[8], f[7] / f[8])
    assert ratio_theory("G1", 5, 7)[0] == pytest.approx(expected[0], rel=1e-12)
    assert expected == pytest.approx((1.91809, 1.20259, 0.62697), abs=1e-5)
    for got in by_family:
        assert got == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
def test_error_laws_are_the_theory_limits(n):
    a = np.random.default_rng(0).normal(0, 4, (200, 3))
    schemes = [s for s in curvature.list_schemes() if has_closed_form(s)]
    assert schemes == ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]  # the paper's schemes, in registry order
    assert set(theory_limits(a, n)) == set(schemes)
    te = theory_limit_errors(a, n, schemes)
    for s in schemes:
        law = error_law(s, n)
        if law is None:
            assert s == "G5" and n == 3 and np.isnan(te[s]).all()
            continue
        np.testing.assert_allclose(law.factor * law_quantity(law.quantity, a), te[s], rtol=1e-10, atol=1e-9)
        assert (law_quantity(law.quantity, a) >= 0).all()
    names = {law.quantity for s in schemes if (law := error_law(s, n)) is not None}
    for name, q in law_quantities(names, a).items():  # all at once (the family calibrations): the same bits
        assert np.array_equal(q, law_quantity(name, a)), name


def test_ratio_theory_says_why_there_is_none():
    assert ratio_theory("G2", 7, 8)[0] == pytest.approx(abs(beta(7)) / abs(beta(8)))
    assert "distribution of a" in ratio_theory("G2", 4, 5)[1]  # a11^2 at n = 4, (k_M - k_m)^2 at 5
    assert "converging" in ratio_theory("G1", 5, 6)[1]  # rho(6) = 1
    assert ratio_theory("my_scheme", 5, 7)[1] == "no closed form"
    assert not has_closed_form("my_scheme") and not has_closed_form("G1_copy")  # by name: a copy has none
    assert np.isnan(theory_limit_errors(A_FEW, 5, ["my_scheme"])["my_scheme"]).all()


# --- convergence behaviour ------------------------------------------------------------


def test_g5_converges_for_valence_5_to_8_and_g2_only_at_6(tmp_path):
    p = _write(
        tmp_path,
        "valences: [5, 6, 7, 8]\nschemes: [G2, G5]\nM: 40\nchunk: 20\n"
        "levels: {coarsest: 0.0078125, n_levels: 4, ratio: 0.5}\nfit: {n_finest: 3}\n"
        "symmetry_check: {enabled: false}\nbackend: sequential\n",
    )
    cfg = T.load_config(p)
    res = T.sample(cfg)
    sm = T.analyse(res, cfg, {}).set_index(["valence", "scheme"])
    for n in (5, 6, 7, 8):
        assert sm.loc[(n, "G5"), "converges"]
        assert sm.loc[(n, "G5"), "order"] == pytest.approx(2.0, abs=0.1)  # even powers only
    assert sm.loc[(6, "G2"), "converges"] and sm.loc[(6, "G2"), "order"] == pytest.approx(2.0, abs=0.1)
    for n in (5, 7, 8):
        assert not sm.loc[(n, "G2"), "converges"]
        assert sm.loc[(n, "G2"), "limit"] == pytest.approx(sm.loc[(n, "G2"), "theory_limit"], rel=1e-3)


def test_cubic_terms_give_linear_order_at_valence_5_only(tmp_path):
    p = _write(
        tmp_path,
        "valences: [5, 7]\nschemes: [G5]\nM: 40\nchunk: 20\nsurface: cubic\ncoefficients: {cubic_scale: 10.0}\n"
        "levels: {coarsest: 0.0078125, n_levels: 4, ratio: 0.5}\nfit: {n_finest: 3}\n"
        "symmetry_check: {enabled: false}\nbackend: sequential\n",
    )
    cfg = T.load_config(p)
    sm = T.analyse(T.sample(cfg), cfg, {}).set_index(["valence", "scheme"])
    assert sm.loc[(5, "G5"), "order"] == pytest.approx(1.0, abs=0.15)
    assert sm.loc[(7, "G5"), "order"] == pytest.approx(2.0, abs=0.15)


# --- ratios, calibrations, the G4 area, any scheme ---------------------------------------------


def _summary_of(tmp_path, text, name="c.yaml"):
    cfg = T.load_config(_write(tmp_path, text, name))
    res = T.sample(cfg)
    return cfg, res, T.analyse(res, cfg, T.load_published(PUBLISHED))


RATIO_RUN = (
    "valences: [4, 5, 6, 7, 8]\nschemes: [G1, G2, G4, G5]\nM: 200\nchunk: 100\n"
    "levels: {coarsest: 0.00390625, n_levels: 4, ratio: 0.5}\nfit: {n_finest: 3}\n"
    "symmetry_check: {enabled: false}\nlevel_scan: {enabled: false}\nbackend: sequential\npublished: %s\n"
)


def test_ratio_rows_cover_g1_and_g2_for_every_pair_of_published_valences(tmp_path):
    from pathlib import Path

    pub_path = Path(__file__).resolve().parents[2] / PUBLISHED
    cfg, res, sm = _summary_of(tmp_path, RATIO_RUN % pub_path)
    rows = pd.DataFrame(T.ratio_rows(sm, T.load_published(PUBLISHED)))
    assert list(rows.columns[:6]) == ["scheme", "n", "m", "theory", "ours", "published"]
    for s in ("G1", "G2", "G4"):
        pairs = set(zip(rows[rows.scheme == s].n, rows[rows.scheme == s].m))
        # n = 6 converges (rho(6) = 1, beta(6) = 0): every other pair of the published valences 4..8.
        assert pairs == {(4, 5), (4, 7), (4, 8), (5, 7), (5, 8), (7, 8)}
    assert "G5" not in set(rows.scheme)  # converges at 5..8
    g1 = rows[(rows.scheme == "G1") & (rows.n == 5) & (rows.m == 7)].iloc[0]
    assert g1.theory == pytest.approx(1.918085, abs=1e-6)
    assert g1.ours == pytest.approx(g1.theory, rel=2e-3)  # measured, M = 200, l1 down to 2^-11
    assert g1.published == pytest.approx(8.2 / 3.8464)
    n4 = rows[(rows.scheme == "G2") & (rows.n == 4)]
    assert n4.theory.isna().all() and n4.theory_note.str.contains("distribution of a").all()
    g2 = rows[(rows.scheme == "G2") & (rows.n == 7) & (rows.m == 8)].iloc[0]
    assert g2.theory == pytest.approx(abs(beta(7)) / abs(beta(8)))


def test_family_calibrations_reproduce_the_referee_numbers():
    fc = T.family_calibrations(T.load_published(PUBLISHED), seed=1).set_index(["n", "scheme"])
    assert fc.attrs["anchor"] == (4, "G2")
    assert list(fc.loc[(4, "G2"), [f + "_ratio" for f in T.FAMILIES]]) == pytest.approx([1.0] * 3)
    # U[0, s] calibrated on G2, n = 4: n = 5 within 3 %, n = 7 and 8 some 35 % high (issue 13).
    assert fc.loc[(5, "G2"), "uniform_positive_ratio"] == pytest.approx(1.03, abs=0.02)
    assert fc.loc[(7, "G2"), "uniform_positive_ratio"] == pytest.approx(1.36, abs=0.03)
    assert fc.loc[(8, "G2"), "uniform_positive_ratio"] == pytest.approx(1.34, abs=0.03)
    # U[-s, s]: E[a11^2] = s^2/3, so s^2 = 3 x 33.571; everything else twice too high.
    assert fc.attrs["s2"]["uniform"] == pytest.approx(3 * 33.571, rel=0.01)
    assert fc.loc[(5, "G2"), "uniform_ratio"] == pytest.approx(2.05, abs=0.05)


def test_g4_g2_gap_per_level_at_valence_4(tmp_path):
    from pathlib import Path

    pub_path = Path(__file__).resolve().parents[2] / PUBLISHED
    cfg = T.load_config(_write(tmp_path, (
        "valences: [4]\nschemes: [G2, G4, G4_mixed]\nM: 200\nchunk: 200\n"
        "levels: {coarsest: 0.0078125, n_levels: 6, ratio: 0.5}\nfit: {n_finest: 3}\n"
        f"symmetry_check: {{enabled: false}}\nbackend: sequential\npublished: {pub_path}\n")))
    ev = T.g4_g2_gap_per_level(T.errors_frame(T.sample(cfg)), T.load_published(PUBLISHED))
    assert (ev.rel_G4_minus_G2.abs() < 1e-13).all()  # circumcentric = S_p: the printed 33.570 vs 33.571 is impossible
    d = -ev.rel_mixed_minus_G2.to_numpy()
    assert (d > 0).all()  # the mixed area lowers the mean error, as printed
    np.testing.assert_allclose(d[:-1] / d[1:], 4.0, rtol=0.1)  # O(eta^2)
    assert ev.attrs["lo"] == pytest.approx(-0.002 / 33.5715) and ev.attrs["hi"] == 0.0
    assert list(ev.in_printed_range) == [bool(ev.attrs["lo"] <= x <= 0) for x in ev.rel_mixed_minus_G2]


PLUGIN = """
import numpy as np
import curvature


@curvature.scheme(name="my_g1", estimates="K")
def my_g1(rings):
    g = curvature.RingGeometry(rings)
    return 3.0 * g.defect / g.area


@curvature.scheme(name="my_h", estimates="H", signed=False)
def my_h(rings):
    return curvature.ring_curvature(rings, "H1")


@curvature.scheme(name="my_h_signed", estimates="H")
def my_h_signed(rings):
    return curvature.ring_curvature(rings, "H1_signed")
"""


def test_a_plugin_scheme_gets_every_column_of_a_builtin(tmp_path, monkeypatch):
    from pathlib import Path

    (tmp_path / "c_plugin_table1.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    pub_path = Path(__file__).resolve().parents[2] / PUBLISHED
    text = (RATIO_RUN % pub_path).replace(
        "schemes: [G1, G2, G4, G5]",
        "schemes: [G1, G2, G5, H1, c_plugin_table1:my_g1, c_plugin_table1:my_h, c_plugin_table1:my_h_signed]")
    cfg = T.load_config(_write(tmp_path, text))
    assert cfg.schemes[-3:] == ["my_g1", "my_h", "my_h_signed"]
    out = tmp_path / "res"
    with without_figures():  # (convergence.png with a plugin: test_scorecard.py's make table1 SCHEMES=..., slow)
        T.run(cfg, out)
    ef = pd.read_csv(out / "errors.csv")
    w = ef.pivot_table(index=["valence", "level"], columns="scheme", values="mean_abs_error")
    np.testing.assert_allclose(w["my_g1"], w["G1"], rtol=1e-12)  # a copy of G1 gives G1's numbers
    np.testing.assert_allclose(w["my_h"], w["H1"], rtol=1e-12)  # unsigned H: compared with |H|
    np.testing.assert_allclose(w["my_h_signed"], w["H1"], rtol=1e-9)  # signed: with the library's sign of H
    sm = pd.read_csv(out / "summary.csv").set_index(["valence", "scheme"])
    mine = sm.loc[(5, "my_g1")]
    assert mine["theory_check"] == "no closed form" and np.isnan(mine["theory_limit"])
    assert mine["best_published_scheme"] == "G5" and mine["ratio_to_best_ours"] == pytest.approx(
        sm.loc[(5, "G1"), "limit"] / sm.loc[(5, "G5"), "limit"])
    assert pd.isna(sm.loc[(7, "my_h"), "best_published_scheme"])  # the paper's Table 1 has no H column
    comp = (out / "comparison.md").read_text()
    assert "no closed form" in comp and "0/0" not in comp and "KeyError" not in comp
    assert "my_g1" in comp.split("## Ranking at the finest level")[1]
    rows = pd.read_csv(out / "ratios.csv")
    mg = rows[rows.scheme == "my_g1"]
    assert len(mg) and mg.theory.isna().all() and (mg.theory_note == "no closed form").all()
    tex = (out / "table1.tex").read_text()
    assert curvature.get_scheme("my_g1").latex in tex


HANDWRITTEN = "tests.plugins.handwritten:"


def test_handwritten_copies_and_a_mesh_level_scheme_give_the_builtins_numbers(tmp_path):
    # Issue 9: a hand-written G1 gives G1's numbers, an estimates="H" copy H1's, and a mesh-level
    # mixed-area scheme (run on fan meshes) G4_mixed's, cell by cell.
    cfg = T.load_config(_write(tmp_path, (
        "valences: [3, 4, 5, 6]\nschemes: [G1, H1, G4_mixed, "
        f"{HANDWRITTEN}G1_copy, {HANDWRITTEN}H1_copy, {HANDWRITTEN}G4_mixed_mesh]\nM: 60\nchunk: 30\n"
        "levels: {coarsest: 0.0078125, n_levels: 3, ratio: 0.5}\nfit: {n_finest: 3}\n"
        "symmetry_check: {enabled: false}\nbackend: sequential\n")))
    assert cfg.schemes[3:] == ["G1_copy", "H1_copy", "G4_mixed_mesh"]
    res = T.sample(cfg)
    w = T.errors_frame(res).pivot_table(index=["valence", "level"], columns="scheme", values="mean_abs_error")
    np.testing.assert_allclose(w["G1_copy"], w["G1"], rtol=1e-9)
    np.testing.assert_allclose(w["H1_copy"], w["H1"], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(w["G4_mixed_mesh"], w["G4_mixed"], rtol=1e-9)
    sm = T.analyse(res, cfg, T.load_published(PUBLISHED)).set_index(["valence", "scheme"])
    assert sm.loc[(6, "G4_mixed_mesh"), "converges"] and not sm.loc[(5, "G4_mixed_mesh"), "converges"]
    assert sm.loc[(5, "G1_copy"), "theory_check"] == "no closed form"  # by name: the theory knows only built-ins


def test_schemes_override_drops_calibration_cells_of_schemes_not_run(tmp_path, capsys):
    text = TINY.replace("valences: [5, 6]", "valences: [4, 5]") % (
        __import__("pathlib").Path(__file__).resolve().parents[2] / PUBLISHED) + 'calibration_cells: ["4:G2", "4:G5"]\n'
    p = _write(tmp_path, text)
    assert T.load_config(p).calibration_cells == ["4:G2", "4:G5"]
    # make table1 SCHEMES="G1 G2": the G5 cell does not occur, no error; in the file itself it would be one.
    with without_figures():
        rc = T.main(["--config", str(p), "--out", str(tmp_path / "out"), "--schemes", "G1", "G2"])
    assert rc == 0, capsys.readouterr().err
    sm = pd.read_csv(tmp_path / "out" / "summary.csv").set_index(["valence", "scheme"])
    assert sm.loc[(4, "G2"), "verdict"] == "calibration cell" and set(sm.index.get_level_values(1)) == {"G1", "G2"}
    with pytest.raises(ConfigError, match="names scheme G5, which is not run"):
        T.load_config(_write(tmp_path, text.replace("schemes: [G1, G2, G5, H1]", "schemes: [G1, G2]"), "d.yaml"))


@pytest.mark.parametrize("cubic, msg", [
    ("1.0e300", "symmetry_check.cubic_scale: 1e+300 is outside [0.001, 1000]"),  # was exit 0 with 17 % of summary NaN
    ("1.0e-300", "symmetry_check.cubic_scale: 1e-300 is outside [0.001, 1000]"),
    ("1001.0", "symmetry_check.cubic_scale: 1e+03 is outside [0.001, 1000]"),
])
def test_symmetry_check_cubic_scale_has_the_coefficients_bound(tiny, tiny_output, tmp_path, assert_refused, cubic, msg):
    bad = f"symmetry_check: {{enabled: true, M: 20, cubic_scale: {cubic}}}"
    assert_refused(T, tiny_output, tiny.read_text().replace("symmetry_check: {enabled: false}", bad), msg)
    ok = tiny.read_text().replace("symmetry_check: {enabled: false}",
                                  "symmetry_check: {enabled: true, M: 20, cubic_scale: 1000.0}")
    assert T.load_config(_write(tmp_path, ok, "ok.yaml")).symmetry_check.cubic_scale == 1000.0


# --- extreme coefficient scales (from the second hostile-input audit, issue 11: each test failed without its fix) ----


def _table1_config(tmp_path: Path, scale: str) -> Path:
    root = Path(__file__).resolve().parents[2]
    text = (root / "configs" / "table1.yaml").read_text()
    for a, b in [("valences: [3, 4, 5, 6, 7, 8, 9, 10]", "valences: [4, 6]"), ("M: 10000", "M: 50"),
                 ("chunk: 2500", "chunk: 50"), ("n_levels: 10", "n_levels: 4"),
                 ("symmetry_check: {enabled: true", "symmetry_check: {enabled: false"),
                 ("n_jobs: 2", "n_jobs: 1"),
                 ("level_scan: {enabled: true, M: 4000}", "level_scan: {enabled: true, M: 10}"),
                 ("backend: loky", "backend: sequential"),
                 ("scale: 10.0, cubic", f"scale: {scale}, cubic")]:
        assert a in text
        text = text.replace(a, b)
    p = tmp_path / "t1.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("scale", ["1e-300", "1e50"])
def test_table1_extreme_scales_do_not_crash(tmp_path, capsys, scale):
    # Before: 1e-300 gave "internal error: ZeroDivisionError" (the n = 4 G2 limit underflows to 0),
    # 1e50 "internal error: KeyError: 'G4_mixed'" (a scheme NaN everywhere leaves pivot_table).
    # Now the shared bound of Coefficients refuses both before computing (one line naming the key, exit 2) ...
    from experiments.core.outcome import ResultError, check_results
    from experiments.paper import table1

    path = _table1_config(tmp_path, scale)
    rc = table1.main(["--config", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1 and f"{path}: coefficients.scale: {float(scale):.3g} is outside" in err[0]
    assert not (tmp_path / "out").exists()
    # ... and compute itself, given such a scale anyway, still does not crash: finite results or none at all.
    cfg = table1.load_config(_table1_config(tmp_path, "10.0"))
    cfg.coefficients.scale = float(scale)
    out = table1.compute(cfg)
    if scale == "1e50":
        with pytest.raises(ResultError, match="no finite result"):
            check_results(out)
