"""Table 1, issue 20: the n = 4 row is tested cell by cell (printed ranges), and the ratios before convergence."""

import numpy as np
import pandas as pd
import pytest

from experiments.paper import table1_analysis as t1


def _cell(v):
    return {"value": v, "eta": False, "text": f"{v:.4e}"}


def test_printed_range_of_two_five_digit_constants():
    lo, hi = t1._printed_range(_cell(33.571), _cell(33.570))
    assert lo == pytest.approx((33.5695 - 33.5715) / 33.5715) and hi == 0.0  # equal only on the rounding boundary
    lo5, hi5 = t1._printed_range(_cell(33.571), _cell(33.593))
    assert lo5 == pytest.approx((33.5925 - 33.5715) / 33.5715) and hi5 == pytest.approx((33.5935 - 33.5705) / 33.5705)


def _scan(rel4, rel5, family="uniform"):
    rows = []
    for lev, (a, b) in enumerate(zip(rel4, rel5)):
        for sc, e in (("G2", 10.0), ("G4_mixed", 10.0 * (1 + a)), ("G5", 10.0 * (1 + b))):
            rows.append(dict(family=family, scale=1.0, level=lev, l1=2.0**-lev, valence=4, scheme=sc,
                             mean_abs_error=e))
    return pd.DataFrame(rows)


def test_n4_row_fits_needs_both_cells():
    pub = {(4, "G2"): _cell(33.571), (4, "G4"): _cell(33.570), (4, "G5"): _cell(33.593)}
    f = t1.n4_row_fits(_scan([-3e-5, -3e-5, 1e-3], [-2e-5, 6.5e-4, 6.5e-4]), pub)
    assert list(f["fits4"]) == [True, True, False]
    assert list(f["fits5"]) == [False, True, True]
    assert list(f["fits_both"]) == [False, True, False]
    assert t1.n4_row_fits(None, pub) is None


def test_preasymptotic_ratios_against_the_printed_ones():
    rows = []
    for sc, vals in (("G1", {5: 4.0, 7: 2.0, 8: 3.0}), ("G2", {5: 6.0, 7: 3.0, 8: 4.0})):
        for n, e in vals.items():
            rows.append(dict(family="normal", scale=1.0, level=0, l1=0.5, valence=n, scheme=sc, mean_abs_error=e))
    printed = {"G1": {5: 8.2, 7: 3.8464, 8: 5.8387}, "G2": {5: 9.3792, 7: 4.5783, 8: 7.7628}}
    pub = {(n, s): _cell(v) for s, d in printed.items() for n, v in d.items()}
    r = t1.preasymptotic_ratios(pd.DataFrame(rows), pub).set_index(["scheme", "n", "m"])
    assert r.loc[("G1", 5, 7), "ours"] == pytest.approx(2.0) and r.loc[("G2", 5, 8), "ours"] == pytest.approx(1.5)
    assert r.loc[("G2", 5, 7), "published"] == pytest.approx(9.3792 / 4.5783)
    assert np.isfinite(r.loc[("G2", 5, 7), "theory"])  # |beta(5)| / |beta(7)|
