"""Regular vertices with cubic terms: where linear convergence appears."""

from pathlib import Path

import pytest

from experiments.core.config import ConfigError, validate_model
from experiments.studies import cubic


@pytest.fixture(scope="module")
def summary():
    cfg = validate_model(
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
        validate_model({"valences": [2, 5]}, cubic.Config, "c.yaml")
    with pytest.raises(ConfigError, match="surfaces"):
        validate_model({"surfaces": ["quartic"]}, cubic.Config, "c.yaml")



# --- out-of-range scales (from the second hostile-input audit, issue 11: each test failed without its fix) -----------


def test_cubic_out_of_range_scale_is_no_finite_result_not_a_pandas_message(tmp_path, capsys):
    # Before: "experiments.cubic: error: Encountered all NA values" (pandas' idxmax on all-NaN
    # errors in the findings), exit status 2 as if the config were malformed, naming nothing.
    import yaml

    from experiments.studies import cubic

    root = Path(__file__).resolve().parents[2]
    cfg = yaml.safe_load((root / "configs" / "cubic.yaml").read_text())
    cfg.update(M=20, chunk=20, valences=[4, 6], levels={"coarsest": 0.125, "n_levels": 4, "ratio": 0.5},
               fit={"n_finest": 3}, n_jobs=1, backend="sequential", coefficients={"scale": 1e300, "cubic_scale": 1.0})
    p = tmp_path / "cubic.yaml"
    p.write_text(yaml.safe_dump(cfg))
    rc = cubic.main(["--config", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()  # now refused by the shared bound of Coefficients, before computing
    assert rc == 2 and err == [f"experiments.studies.cubic: error: {p}: coefficients.scale: 1e+300 is outside "
                               "[0.001, 1000] (see Coefficients)"]
    from experiments.core.config import load_model
    from experiments.core.outcome import ResultError, check_results

    cfg["coefficients"]["scale"] = 1.0
    p.write_text(yaml.safe_dump(cfg))
    good = load_model(p, cubic.Config)
    good.coefficients.scale = 1e300  # compute given it anyway: all-NaN results, not a pandas message
    with pytest.raises(ResultError, match="no finite result"):
        check_results(cubic.compute(good))
