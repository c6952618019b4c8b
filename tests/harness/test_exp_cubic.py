"""Regular vertices with cubic terms: where linear convergence appears."""


import pytest

from experiments.studies import cubic
from experiments.core.config import ConfigError, validate


@pytest.fixture(scope="module")
def summary():
    cfg = validate(
        {
            "M": 200,
            "chunk": 100,
            "backend": "sequential",
            "valences": [3, 5, 6],
            "levels": {"coarsest": 0.0625, "n_levels": 5, "ratio": 0.5},
            "fit": {"n_finest": 4},
            "schemes": ["G5", "H1"],
        },
        cubic.Config,
    )
    return cubic.compute(cfg).tables["summary.csv"].set_index(["surface", "valence", "scheme"])


def test_h1_is_linear_at_valence_3_with_cubic_terms_quadratic_without(summary):
    # z -> -z symmetry: on a pure quadratic patch the error is even in eta (order 2);
    # cubic terms add an O(eta) term, which survives the 3-fold sum at n = 3.
    assert 0.8 <= summary.loc[("cubic", 3, "H1"), "order"] <= 1.2
    assert summary.loc[("quadratic", 3, "H1"), "order"] >= 1.8


def test_g5_linear_at_5_quadratic_at_6_with_cubic_terms(summary):
    assert 0.8 <= summary.loc[("cubic", 5, "G5"), "order"] <= 1.2
    assert summary.loc[("cubic", 6, "G5"), "order"] >= 1.8
    assert summary.loc[("quadratic", 5, "G5"), "order"] >= 1.8
    assert not summary.loc[("cubic", 3, "G5"), "converges"]


def test_config_is_strict():
    with pytest.raises(ConfigError, match="valences"):
        validate({"valences": [2, 5]}, cubic.Config, "c.yaml")
    with pytest.raises(ConfigError, match="surfaces"):
        validate({"surfaces": ["quartic"]}, cubic.Config, "c.yaml")


from conftest import PLUGIN  # noqa: E402  (the fixture `handwritten` lives there too)


def test_plugin_schemes_give_the_builtins_numbers(tmp_path, handwritten):
    import numpy as np

    cfg = tmp_path / "c.yaml"
    cfg.write_text("M: 60\nchunk: 30\nn_jobs: 2\nvalences: [5, 6]\nlevels: {coarsest: 0.125, n_levels: 3, ratio: 0.5}\n"
                   "fit: {n_finest: 3}\nschemes: [G1, H1, G4_mixed, k_max_signed]\n")
    out = tmp_path / "out"
    argv = ["--config", str(cfg), "--out", str(out), "--schemes", "G1", "H1", "G4_mixed", PLUGIN + "G1_copy",
            PLUGIN + "H1_copy", PLUGIN + "G4_mixed_mesh", "k_max_signed"]
    assert cubic.main(argv) == 0
    import pandas as pd

    s = pd.read_csv(out / "summary.csv").set_index(["surface", "valence", "scheme"])
    lv = pd.read_csv(out / "levels.csv")
    for copy, orig in (("G1_copy", "G1"), ("H1_copy", "H1"), ("G4_mixed_mesh", "G4_mixed")):
        np.testing.assert_allclose(lv[f"err_{copy}"], lv[f"err_{orig}"], rtol=1e-7)
        for kind in ("quadratic", "cubic"):
            for n in (5, 6):
                assert s.loc[(kind, n, copy), "order"] == pytest.approx(s.loc[(kind, n, orig), "order"], abs=1e-6)
    # a signed principal curvature against the signed truth of ring_truth (library sign), converging
    assert s.loc[("quadratic", 6, "k_max_signed"), "converges"]
    assert "G1_copy" in (out / "findings.md").read_text()
    assert (out / "cubic_errors.png").exists()
