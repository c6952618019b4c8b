"""Borrelli's two-valence method recovers K, k_min, k_max of a quadratic patch to O(eta^2)."""


import numpy as np
import pytest

import curvature
from curvature.sampling import borrelli_coefficients, patch_curvature, regular_rings
from experiments.core.config import ConfigError, load_model, validate_model
from experiments.studies import twomesh as tm


def test_coefficients_known_values():
    a6, b6 = borrelli_coefficients(6)
    assert b6 == pytest.approx(0.0, abs=1e-14)  # defect = A' G at the regular hexagon
    assert a6 == pytest.approx(6 * np.sqrt(3) / 4 / 3)  # a third of six equilateral triangles (eta = 1)
    a3, b3 = borrelli_coefficients(3)
    assert a3 == pytest.approx(2 * b3)  # A' - 2B' = 0 at n = 3


@pytest.mark.parametrize("pair", [(5, 7), (3, 5), (6, 8)])
def test_recovers_known_quadratic_patch(pair):
    a = np.array([[0.7, -0.4, 0.2], [-0.5, 0.3, 0.9]])
    ex = patch_curvature(a)
    errs = []
    for l1 in (0.02, 0.01):
        d = {}
        for n in pair:
            rings = regular_rings(a, n, l1)
            d[n] = curvature.ring_curvature(rings, "defect")
            eta2 = (rings[:, 0] ** 2).sum(axis=1)
        est = tm.two_valence_curvature(d[pair[0]], d[pair[1]], eta2, *pair)
        kmin = np.where(ex["H"] < 0, -ex["k_max"], ex["k_min"])
        kmax = np.where(ex["H"] < 0, -ex["k_min"], ex["k_max"])
        errs.append([np.abs(est["K"] - ex["K"]).max(), np.abs(est["k_min"] - kmin).max(),
                     np.abs(est["k_max"] - kmax).max()])
    errs = np.array(errs)
    assert (errs[1] < 1e-3).all()
    assert (errs[0] / errs[1] > 3.0).all()  # O(eta^2): halving eta divides the error by ~4


def test_compute_tiny_and_strict_config():
    cfg = validate_model(
        {"M": 100, "chunk": 50, "backend": "sequential", "pairs": [[5, 7]],
         "levels": {"coarsest": 0.0625, "n_levels": 4, "ratio": 0.5}, "fit": {"n_finest": 3},
         "surfaces": ["quadratic"]},
        tm.Config,
    )
    s = tm.compute(cfg).tables["summary.csv"].set_index(["quantity", "method"])
    assert s.loc[("K", "twomesh"), "order"] >= 1.8
    with pytest.raises(ConfigError, match="not 4"):
        validate_model({"pairs": [[4, 6]]}, tm.Config, "t.yaml")
    with pytest.raises(ConfigError, match="must differ"):
        validate_model({"pairs": [[5, 5]]}, tm.Config, "t.yaml")




def test_findings_without_k_schemes():
    cfg = validate_model({"M": 20, "chunk": 20, "backend": "sequential", "pairs": [[5, 7]],
                    "levels": {"coarsest": 0.1, "n_levels": 2, "ratio": 0.5},
                    "fit": {"n_finest": 2}, "surfaces": ["quadratic"], "schemes": ["H1"]}, tm.Config)
    out = tm.compute(cfg)
    assert "One-ring schemes of K (none run)" in out.findings


# --- config checks (from the second hostile-input audit, issue 11: each test failed without its fix) -----------------


def test_twomesh_duplicate_pair_and_table2_huge_resamples_are_config_errors(tmp_path):
    # Before: twomesh "The truth value of a Series is ambiguous" (exit 2, naming nothing);
    # table2 bootstrap.resamples: 2**70 "Maximum allowed dimension exceeded".
    from experiments.paper import table2
    from experiments.studies import twomesh

    p = tmp_path / "c.yaml"
    p.write_text("pairs: [[5, 6], [5, 6]]\n")
    with pytest.raises(ConfigError, match=r"c.yaml: pairs: the pair \[5, 6\] is listed twice"):
        load_model(p, twomesh.Config)
    p.write_text("pairs: [[5, 6], [6, 8]]\n")
    assert load_model(p, twomesh.Config).pairs == [[5, 6], [6, 8]]
    p.write_text("schemes: [G2]\nbootstrap: {resamples: 1180591620717411303424}\n")
    with pytest.raises(ConfigError, match=r"c.yaml: bootstrap.resamples: must be <= 100000"):
        table2.load_config(p)
