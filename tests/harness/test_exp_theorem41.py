"""Theorem 4.1: G1 and G3 converge quadratically at valence-6 parallelogram rings."""

from pathlib import Path

import numpy as np
import pytest

from experiments.core.config import ConfigError, validate_model
from experiments.core.patches import graph_curvature
from experiments.studies import theorem41 as t41


def test_parallelogram_criterion_holds():
    rng = np.random.default_rng(0)
    u = t41.parallelogram_ring(rng.uniform(0.6, 1.6, 50), rng.uniform(0.9, 2.2, 50))
    # u_j = u_{j-1} + u_{j+1}, cyclically
    assert np.allclose(u, np.roll(u, 1, axis=1) + np.roll(u, -1, axis=1), atol=1e-14)


def test_graph_curvature_of_a_tilted_paraboloid():
    # f = x + x^2 + y^2 (monomials x, y, x^2, xy, y^2, ...): f_x = 1, f_xx = f_yy = 2
    c = np.zeros((1, 14))
    c[0, 0], c[0, 2], c[0, 4] = 1.0, 1.0, 1.0
    e = graph_curvature(c)
    assert e["K"][0] == pytest.approx(4.0 / 4.0)  # 4 / (1 + 1)^2
    assert e["H"][0] == pytest.approx((2.0 + 2.0 * 2.0) / (2.0 * 2.0**1.5))


def test_g1_g3_order_two_on_random_surfaces():
    cfg = validate_model(
        {"M": 300, "chunk": 150, "backend": "sequential", "levels": {"coarsest": 0.125, "n_levels": 5, "ratio": 0.5},
         "fit": {"n_finest": 4}},
        t41.Config,
    )
    s = t41.compute(cfg).tables["summary.csv"].set_index("scheme")
    for scheme in ("G1", "G3"):
        assert s.loc[scheme, "order"] >= 1.8, s.loc[scheme].to_dict()
        assert s.loc[scheme, "converges"]




def test_config_rejects_bad_theta():
    with pytest.raises(ConfigError, match="ring.theta_deg"):
        validate_model({"ring": {"theta_deg": [10.0, 190.0]}}, t41.Config, "x.yaml")
    with pytest.raises(ConfigError, match="unknown key coefficients.sextic"):
        validate_model({"coefficients": {"sextic": 1.0}}, t41.Config, "x.yaml")


def test_verdict_threshold_comes_from_the_config():
    base = {"M": 60, "chunk": 30, "backend": "sequential", "levels": {"coarsest": 0.125, "n_levels": 5, "ratio": 0.5},
            "fit": {"n_finest": 4}, "schemes": ["G1", "G3", "G5"]}
    out = t41.compute(validate_model(base, t41.Config))
    order = out.tables["summary.csv"].set_index("scheme")["order"]
    assert (order[["G1", "G3"]] > 1.8).all()  # the measured orders the two verdicts below are judged on
    assert "The theorem holds" in out.findings
    assert "order >= claimed_order - order_tol = 2 - 0.2 = 1.8" in out.findings
    strict = t41.compute(validate_model({**base, "claimed_order": 3.0, "order_tol": 0.1}, t41.Config))
    assert "The theorem does NOT hold" in strict.findings
    assert "(claimed 3; 'holds' means order >= claimed_order - order_tol = 3 - 0.1 = 2.9)" in strict.findings


def test_config_rejects_bad_order_keys():
    with pytest.raises(ConfigError, match="claimed_order: must be > 0"):
        validate_model({"claimed_order": 0.0}, t41.Config, "x.yaml")
    with pytest.raises(ConfigError, match="order_tol: must be >= 0"):
        validate_model({"order_tol": -0.1}, t41.Config, "x.yaml")




def test_findings_without_g1_g3_g5():
    out = t41.compute(validate_model({"M": 20, "chunk": 20, "backend": "sequential", "levels": {"coarsest": 0.1,
                                                                                          "n_levels": 2, "ratio": 0.5},
                                "fit": {"n_finest": 2}, "schemes": ["G2", "H1_signed"]}, t41.Config))
    assert "The theorem is not tested" in out.findings and "G5 is built" not in out.findings
    out = t41.compute(validate_model({"M": 20, "chunk": 20, "backend": "sequential", "levels": {"coarsest": 0.1,
                                                                                          "n_levels": 2, "ratio": 0.5},
                                "fit": {"n_finest": 2}, "schemes": ["G3"]}, t41.Config))
    assert "(G1 not run)" in out.findings


SMOKE = Path(__file__).parents[1] / "smoke" / "theorem41.yaml"


@pytest.fixture
def smoke_output(smoke_runs):
    """The session's run of tests/smoke/theorem41.yaml (tests/conftest.py), copied by the tests as the previous
    results a refused config must keep."""
    r = smoke_runs("theorem41")
    assert r.returncode == 0, r.why()
    return r.out


@pytest.mark.parametrize("coeffs, msg", [
    ("{gradient: 1.0e300}", "coefficients.gradient: 1e+300 is outside [0.001, 30]"),  # all four: exit 1 after computing
    ("{gradient: 31.0}", "coefficients.gradient: 31 is outside [0.001, 30]"),
    ("{gradient: 1.0e-4}", "coefficients.gradient: 0.0001 is outside [0.001, 30]"),
    ("{quartic_scale: 1.0e300}", "coefficients.quartic_scale: 1e+300 is outside [0.001, 1000]"),
    ("{quartic_scale: 1.0e4}", "coefficients.quartic_scale: 1e+04 is outside [0.001, 1000]"),
    ("{cubic_scale: 1.0e300}", "coefficients.cubic_scale: 1e+300 is outside [0.001, 1000]"),
    ("{scale: 1.0e300}", "coefficients.scale: 1e+300 is outside [0.001, 1000]"),
    ("{scale: 1.0e-300}", "coefficients.scale: 1e-300 is outside [0.001, 1000]"),
])
def test_out_of_range_coefficients_are_one_line_exit_2_and_keep_previous_results(assert_refused, smoke_output,
                                                                                 coeffs, msg):
    smoke = SMOKE.read_text()
    line = next(ln for ln in smoke.splitlines() if ln.startswith("coefficients:"))
    assert_refused(t41, smoke_output, smoke.replace(line, f"coefficients: {coeffs}"), msg)


def test_zero_and_the_ends_of_the_coefficient_bounds_are_accepted():
    for key, ends in (("gradient", (0.0, 1e-3, t41.MAX_GRADIENT)), ("quartic_scale", (0.0, 1e-3, 1e3)), ("scale",
                                                                                                         (0.0, 1e3))):
        for x in ends:
            assert getattr(validate_model({"coefficients": {key: x}}, t41.Config).coefficients, key) == x


def test_the_gradient_bound_is_where_the_orders_stop_being_rounding():
    # MAX_GRADIENT's documented measurement (one seed here): at the bound G1 and G3 still have order 2; ~30 times
    # steeper, K ~ (1 + |grad f|^2)^-2 is at the rounding of the heights and G1's order is far from 2.
    cfg = validate_model({"M": 400, "chunk": 400, "backend": "sequential", "schemes": ["G1", "G3"]}, t41.Config)

    def orders(g):  # past the bound: the validated config with the gradient replaced
        c = cfg.model_copy(update={"coefficients": cfg.coefficients.model_copy(update={"gradient": g})})
        return t41.compute(c).tables["summary.csv"].set_index("scheme")["order"]

    assert (abs(orders(t41.MAX_GRADIENT) - 2.0) < 0.05).all()
    assert orders(1e3)["G1"] < 1.6
