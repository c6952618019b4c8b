"""Regular vertices with cubic terms: where linear convergence appears."""

import pytest

from experiments import cubic
from experiments.config import ConfigError, validate


@pytest.fixture(scope="module")
def summary():
    cfg = validate(
        {
            "n_surfaces": 200,
            "chunk": 100,
            "backend": "sequential",
            "valences": [3, 5, 6],
            "levels": [2.0**-k for k in range(4, 9)],
            "fit_levels": 4,
            "schemes": ["G5", "H1"],
        },
        cubic.SCHEMA,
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
        validate({"valences": [2, 5]}, cubic.SCHEMA, "c.yaml")
    with pytest.raises(ConfigError, match="surfaces"):
        validate({"surfaces": ["quartic"]}, cubic.SCHEMA, "c.yaml")
