"""Section 6 counterexample: the valence-4 ring does not see c."""


import numpy as np
import pytest

from experiments.core.config import ConfigError, load_model, validate_model
from experiments.studies import counterexample as ce

G_SCHEMES = ("G1", "G2", "G3", "G4", "G4_mixed", "G5")
def tiny():
    return validate_model({"c_values": [-2.0, 0.0, 0.7, 3.0], "r": 1e-2, "levels": {"coarsest": 0.1, "n_levels": 3,
                                                                              "ratio": 0.1}}, ce.Config)


def test_rings_and_values_are_c_independent_bit_for_bit():
    rings = ce.valence4_rings(np.array([-2.0, 0.0, 0.7, 3.0]), 0.05)
    assert (rings == rings[:1]).all()
    out = ce.compute(tiny())
    s = out.tables["summary.csv"]
    for scheme in G_SCHEMES:
        v = s[scheme].to_numpy()
        assert (v == v[0]).all(), scheme
    lim = out.tables["limit.csv"]
    for scheme in G_SCHEMES:
        assert (lim[f"{scheme}_cmin"] == lim[f"{scheme}_cmax"]).all()


def test_limits_are_those_of_c_zero():
    # The c-independent mesh is the c = 0 paraboloid's: G2..G5 -> 4 = K(c=0), G1 -> 6 (3 defect / A).
    lim = ce.compute(tiny()).tables["limit.csv"].iloc[-1]
    assert lim["G1_cmin"] == pytest.approx(6.0, abs=1e-4)
    for s in ("G2", "G3", "G4", "G4_mixed", "G5"):
        assert lim[f"{s}_cmin"] == pytest.approx(4.0, abs=1e-4)
    assert lim["H1_cmin"] == pytest.approx(2.0, abs=1e-4)




@pytest.fixture
def good_output(smoke_runs):
    """The session's run of tests/smoke/counterexample.yaml (tests/conftest.py): read by test_cli_writes_outputs,
    copied (``shutil.copytree``) by the tests as the previous results a refused config must keep."""
    r = smoke_runs("counterexample")
    assert r.returncode == 0, r.why()
    return r.out


def test_cli_writes_outputs(good_output):
    for f in ("summary.csv", "limit.csv", "findings.md", "provenance.json"):  # its figure: test_make_targets.py
        assert (good_output / f).exists()


def test_config_is_strict(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("c_values: [0.0, 1.0]\nradius: 0.1\n")
    with pytest.raises(ConfigError, match="unknown key radius"):
        load_model(bad, ce.Config)
    bad.write_text("r: -1.0\n")
    assert ce.main(["--config", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "r" in err[0] and "must be > 0" in err[0]
    assert not (tmp_path / "o").exists()




def test_bad_scheme_is_one_line_exit_2(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("c_values: [-1.0, 1.0]\nr: 0.01\nlevels: {coarsest: 0.1, n_levels: 2, ratio: 0.1}\n"
                   "schemes: [G1, nope]\n")
    assert ce.main(["--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "schemes" in err[0] and "'nope'" in err[0]
    assert ce.main(["--config", str(cfg), "--out", str(tmp_path / "o"), "--schemes", "area_mixed"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'area_mixed'" in err[0] and "auxiliary" in err[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("body, msg", [
    ("c_values: [-1.0, 1.0]\nr: 1.0e300\n", "r: 1e+300 is outside [1e-08, 100]"),  # was exit 1 after computing
    ("c_values: [-1.0, 1.0]\nr: 1.0e-300\n", "r: 1e-300 is outside [1e-08, 100]"),  # was exit 0: r^2 = 0, a flat ring
    ("c_values: [-1.0, 1.0e200]\nr: 1.0e-3\n",
     "c_values[1]: 1e+200 is outside [-1e+06, 1e+06]"),  # was K = -inf, exit 0
    ("c_values: [-1000001.0, 1.0]\nr: 1.0e-3\n", "c_values[0]: -1e+06 is outside [-1e+06, 1e+06]"),
])
def test_out_of_range_r_and_c_are_one_line_exit_2_and_keep_previous_results(assert_refused, good_output, body, msg):
    assert_refused(ce, good_output, body, msg)


def test_the_c_bound_is_where_k_keeps_its_four():
    # MAX_C's documented measurement: the mesh does not see c, K = 4 - c^2 does; its 4 is kept to the spacing of
    # doubles at c^2 (1.2e-4 at the bound), is gone bit for bit from 1.9e8 and K overflows past 1.34e154.
    assert ce.MAX_C == 1e6 and np.spacing(ce.MAX_C**2) < 2e-4 and (4.0 - ce.MAX_C**2) + ce.MAX_C**2 == 4.0
    assert 4.0 - 1.9e8**2 == -(1.9e8**2) and np.spacing(1e8**2) == 2.0
    with np.errstate(over="ignore"):
        assert np.isneginf(4.0 - np.float64(1.4e154) ** 2) and np.isfinite(4.0 - np.float64(1.3e154) ** 2)
    cfg = validate_model({"c_values": [-ce.MAX_C, 0.0, ce.MAX_C], "r": 1e-3, "levels": {"coarsest": 0.1, "n_levels": 2,
                                                                                  "ratio": 0.1}}, ce.Config)
    s = ce.compute(cfg).tables["summary.csv"]
    assert np.isfinite(s.to_numpy(dtype=float)).all() and s["K_exact"].tolist() == [4.0 - 1e12, 4.0, 4.0 - 1e12]


def test_theory_column_is_borrelli_valence4_and_matches_the_limit():
    # Borrelli et al. at n = 4: defect / S_p -> K + (k1 - k2)^2 sin^2(2 psi) / 4 = 4 - c^2 + c^2 (psi = 45 degrees).
    import curvature

    c = np.array([-2.0, 0.5, 3.0])
    th = ce.theory_limits(c, ["G1", "G2", "G5", "H1_copy_without_closed_form"])
    np.testing.assert_allclose(th["G2"], 4.0, rtol=1e-14)
    np.testing.assert_allclose(th["G5"], th["G2"], rtol=1e-14)  # G5 -> G2 at n = 4
    np.testing.assert_allclose(th["G1"], 6.0, rtol=1e-14)  # 3 S_p' / A(p) = 3/2
    assert np.isnan(th["H1_copy_without_closed_form"]).all()
    v = curvature.ring_curvature(ce.valence4_rings(c, 2.0**-12), ["G1", "G2", "G5"])
    for s in ("G1", "G2", "G5"):
        np.testing.assert_allclose(v[s], th[s], rtol=1e-3)
