"""Borrelli's two-valence method recovers K, k_min, k_max of a quadratic patch to O(eta^2)."""


import numpy as np
import pytest

import curvature
from curvature.sampling import borrelli_coefficients, patch_curvature, regular_rings
from experiments.studies import twomesh as tm
from experiments.core.config import ConfigError, validate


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
        errs.append([np.abs(est["K"] - ex["K"]).max(), np.abs(est["k_min"] - kmin).max(), np.abs(est["k_max"] - kmax).max()])
    errs = np.array(errs)
    assert (errs[1] < 1e-3).all()
    assert (errs[0] / errs[1] > 3.0).all()  # O(eta^2): halving eta divides the error by ~4


def test_compute_tiny_and_strict_config():
    cfg = validate(
        {"M": 100, "chunk": 50, "backend": "sequential", "pairs": [[5, 7]], "levels": {"coarsest": 0.0625, "n_levels": 4, "ratio": 0.5}, "fit": {"n_finest": 3}, "surfaces": ["quadratic"]},
        tm.Config,
    )
    s = tm.compute(cfg).tables["summary.csv"].set_index(["quantity", "method"])
    assert s.loc[("K", "twomesh"), "order"] >= 1.8
    with pytest.raises(ConfigError, match="not 4"):
        validate({"pairs": [[4, 6]]}, tm.Config, "t.yaml")
    with pytest.raises(ConfigError, match="must differ"):
        validate({"pairs": [[5, 5]]}, tm.Config, "t.yaml")


from conftest import PLUGIN  # noqa: E402  (the fixture `handwritten` lives there too)


def test_plugin_schemes_give_the_builtins_numbers(tmp_path, handwritten):
    import pandas as pd

    cfg = tmp_path / "t.yaml"
    cfg.write_text("M: 60\nchunk: 30\nn_jobs: 2\npairs: [[5, 7]]\nlevels: {coarsest: 0.125, n_levels: 3, ratio: 0.5}\n"
                   "fit: {n_finest: 3}\nsurfaces: [quadratic]\n")
    out = tmp_path / "out"
    argv = ["--config", str(cfg), "--out", str(out), "--schemes", "G1", "H1", "G4_mixed", PLUGIN + "G1_copy",
            PLUGIN + "H1_copy", PLUGIN + "G4_mixed_mesh", "H1_signed"]
    assert tm.main(argv) == 0
    s = pd.read_csv(out / "summary.csv").set_index(["quantity", "method"])
    for copy, orig in (("G1_copy", "G1"), ("H1_copy", "H1"), ("G4_mixed_mesh", "G4_mixed")):
        for n in (5, 7):
            a, b = s.loc[(s.index.get_level_values(1) == f"{copy}@{n}")], s.loc[s.index.get_level_values(1) == f"{orig}@{n}"]
            assert len(a) == len(b) == 1
            for col in ("order", "err_finest", "err_coarsest"):
                assert a[col].iloc[0] == pytest.approx(b[col].iloc[0], rel=1e-7), (copy, n, col)
    # H1_signed is compared with the signed H (library sign), H1 with |H|: same errors
    assert s.loc[("H", "H1_signed@7"), "err_finest"] == pytest.approx(s.loc[("H", "H1@7"), "err_finest"], rel=1e-9)
    text = (out / "findings.md").read_text()
    assert "One-ring schemes of K (G1, G4_mixed, G1_copy, G4_mixed_mesh)" in text
    # the default comparison (G5) still runs without the two-valence method needing it
    assert ("K", "twomesh") in s.index and not any(m.startswith("G5@") for m in s.index.get_level_values(1))


def test_findings_without_k_schemes():
    cfg = validate({"M": 20, "chunk": 20, "backend": "sequential", "pairs": [[5, 7]], "levels": {"coarsest": 0.1, "n_levels": 2, "ratio": 0.5},
                    "fit": {"n_finest": 2}, "surfaces": ["quadratic"], "schemes": ["H1"]}, tm.Config)
    out = tm.compute(cfg)
    assert "One-ring schemes of K (none run)" in out.findings
