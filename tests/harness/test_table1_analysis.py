"""experiments.core.fitting: convergence verdicts, calibration and formatting on synthetic data."""

import numpy as np
import pytest

from experiments.core.fitting import classify_convergence, fit_power_law, format_paper_cell, log_scale_factor

ETA = 0.125 * 0.5 ** np.arange(8)


@pytest.mark.parametrize("p, c", [(1.0, 3.0), (2.0, 1.2e4), (1.5, 0.02)])
def test_power_law_recovered(p, c):
    conv = classify_convergence(ETA, c * ETA**p, n_finest=4)
    assert conv.converges
    assert conv.order == pytest.approx(p, rel=1e-12)
    assert conv.constant == pytest.approx(c, rel=1e-10)
    assert conv.residual < 1e-12 and conv.n_points == 4


def test_fit_uses_only_the_finest_levels():
    err = np.where(ETA > 0.01, 50.0, 7.0 * ETA**2)  # pre-asymptotic plateau, then eta^2
    fit = fit_power_law(ETA, err, n_finest=4)
    assert fit.order == pytest.approx(2.0, rel=1e-12)


def test_constant_limit_is_not_convergent():
    err = 9.3792 + 40.0 * ETA**2
    conv = classify_convergence(ETA, err, n_finest=4)
    assert not conv.converges
    assert abs(conv.order) < 0.01
    assert conv.limit == pytest.approx(err[-1])
    assert conv.limit_change < 1e-3


def test_order_is_independent_of_level_order():
    rng = np.random.default_rng(0)
    idx = rng.permutation(ETA.size)
    conv = classify_convergence(ETA[idx], (2.0 * ETA**2)[idx], n_finest=3)
    assert conv.order == pytest.approx(2.0) and conv.limit == pytest.approx(2.0 * ETA[-1] ** 2)


def test_classify_rejects_single_level_fit():
    with pytest.raises(ValueError, match="n_finest"):
        classify_convergence(ETA, ETA, n_finest=1)


def test_log_scale_factor():
    ours = np.array([1.0, 2.0, 4.0])
    s, rms = log_scale_factor(ours, 0.4 * ours)
    assert s == pytest.approx(0.4) and rms == pytest.approx(0.0, abs=1e-12)
    s, rms = log_scale_factor([1.0, 1.0], [2.0, 8.0])
    assert s == pytest.approx(4.0) and rms == pytest.approx(np.log10(2.0))


def test_format_like_the_paper():
    assert format_paper_cell(46.016) == "4.6016e+01"
    assert format_paper_cell(12.226, 2.03) == "1.2226e+01 eta^2"
    assert format_paper_cell(0.90676, 1.0) == "9.0676e-01 eta^1"
    assert format_paper_cell(3.0, 1.5) == "3.0000e+00 eta^1.50"
    assert format_paper_cell(float("nan")) == "nan"


def test_calibration_cells_are_not_counted_as_reproduced():
    from types import SimpleNamespace

    from experiments.paper.table1_analysis import _verdict

    conv = SimpleNamespace(converges=False, order=0.0, constant=float("nan"))
    pub = {"value": 33.571, "eta": False, "text": "3.3571e+01"}
    assert _verdict(conv, 33.0, pub)[0] == "reproduced within 10%"
    verdict, reason, ratio = _verdict(conv, 33.0, pub, calibration=True)
    assert verdict == "calibration cell" and "by construction" in reason and abs(ratio - 33.0 / 33.571) < 1e-12
