"""experiments.core.sweep: the one regular-vertex sweep (sums per valence, level and scheme, or every patch's error)."""

import numpy as np
import pytest

import curvature
from curvature.sampling import regular_rings, ring_truth
from experiments.core.sweep import sweep_means, sweep_regular, sweep_samples


def _draw(seed, m=80):
    rng = np.random.default_rng(seed)
    return {"coeffs": rng.uniform(-1, 1, (m, 3)), "cubic": rng.uniform(-1, 1, (m, 4))}


def test_sums_are_those_of_the_loop_it_replaces():
    d = _draw(1)
    levels = [0.1, 0.05]
    t = sweep_regular([4, 6], levels, ["G1", "H1", "k_max_signed"], d)
    assert list(t.columns) == ["valence", "level", "l1", "quantity", "sum", "count", "eta_sum", "n"]
    assert len(t) == 2 * 2 * 3
    exact = ring_truth(d["coeffs"])
    for nv in (4, 6):
        for li, l1 in enumerate(levels):
            rings = regular_rings(d["coeffs"], nv, l1, cubic=d["cubic"])
            vals = curvature.ring_curvature(rings, ["G1", "H1", "k_max_signed"])
            rows = t[(t.valence == nv) & (t.level == li)].set_index("quantity")
            assert rows.loc["G1", "sum"] == np.abs(vals["G1"] - exact["K"]).sum()
            assert rows.loc["H1", "sum"] == np.abs(vals["H1"] - np.abs(exact["H"])).sum()  # unsigned: |H|
            assert rows.loc["k_max_signed", "sum"] == np.abs(vals["k_max_signed"] - exact["k_max"]).sum()  # signed
            assert rows.loc["G1", "eta_sum"] == np.linalg.norm(rings[:, 0], axis=-1).sum()
            assert (rows["count"] == 80).all() and (rows["n"] == 80).all()


def test_means_over_chunks_and_convergence_at_valence_6():
    levels = [2.0**-k for k in range(3, 7)]
    parts = [sweep_regular([6], levels, ["G1", "G5"], {"coeffs": _draw(s)["coeffs"]}) for s in (2, 3)]
    eta, means = sweep_means(parts, 6)
    assert list(means) == ["G1", "G5"]
    assert eta.shape == (4,) and (np.diff(eta) < 0).all()
    for s in ("G1", "G5"):  # both converge quadratically at the regular hexagon
        order = np.polyfit(np.log(eta), np.log(means[s]), 1)[0]
        assert order == pytest.approx(2.0, abs=0.15), s
    tot = parts[0].query("quantity == 'G1'")["sum"].to_numpy() + parts[1].query("quantity == 'G1'")["sum"].to_numpy()
    np.testing.assert_array_equal(means["G1"], tot / 160)


def test_extra_quantities_and_undefined_values():
    d = _draw(4, m=10)

    def extra(rings, vals):
        v = vals["G2"].copy()
        v[:3] = np.nan  # undefined rings are not counted
        return {"G2_again": (v, ring_truth(d["coeffs"])["K"]), "plain": (np.ones(len(v)), None)}

    t = sweep_regular([5], [0.1], ["G2"], d, extra=extra).set_index("quantity")
    assert t.loc["G2_again", "count"] == 7 and t.loc["plain", "sum"] == 10.0
    assert t.loc["G2_again", "sum"] <= t.loc["G2", "sum"]


def test_combine_sees_every_valence_of_a_level():
    d = _draw(5, m=20)
    seen = []

    def combine(rings, vals):
        seen.append(sorted(rings))
        assert set(vals) == {5, 7} and all(r.shape == (20, n, 3) for n, r in rings.items())
        # eta = |p_1| does not depend on the valence: the two rings share p_1
        np.testing.assert_array_equal(rings[5][:, 0], rings[7][:, 0])
        return {"G2_5_minus_7": (vals[5]["G2"] - vals[7]["G2"], None)}

    t = sweep_regular([5, 7], [0.1, 0.05], ["G2"], d, combine=combine)
    assert seen == [[5, 7], [5, 7]]
    c = t[t.valence == 0]
    assert list(c["quantity"]) == ["G2_5_minus_7"] * 2 and list(c["level"]) == [0, 1]
    assert (c["eta_sum"].to_numpy() == t[(t.valence == 5) & (t.quantity == "G2")]["eta_sum"].to_numpy()).all()


def test_samples_are_the_terms_of_the_sums():
    d = _draw(4, m=50)
    levels, valences, schemes = [0.2, 0.1, 0.05], [3, 4, 7], ["G1", "G5", "H1_signed"]
    s = sweep_samples(valences, levels, schemes, d)
    t = sweep_regular(valences, levels, schemes, d)
    assert s["schemes"] == schemes and s["errors"].shape == (3, 3, 3, 50) and s["eta"].shape == (3, 50)
    for (i, nv), (li, _l1), (k, q) in ((a, b, c) for a in enumerate(valences) for b in enumerate(levels)
                                      for c in enumerate(schemes)):
        e = s["errors"][i, li, k]
        row = t[(t.valence == nv) & (t.level == li) & (t.quantity == q)].iloc[0]
        ok = np.isfinite(e)
        assert row["sum"] == e[ok].sum() and row["count"] == ok.sum()
        if i == 0:
            assert row["eta_sum"] == s["eta"][li].sum()
    # the first valence's eta, |p_1| of its rings
    rings = regular_rings(d["coeffs"], 3, 0.1, cubic=d["cubic"])
    np.testing.assert_array_equal(s["eta"][1], np.linalg.norm(rings[:, 0], axis=-1))
    # and the terms are |scheme - truth| of the rings themselves
    vals = curvature.ring_curvature(rings, ["G1"])
    np.testing.assert_array_equal(s["errors"][0, 1, 0], np.abs(vals["G1"] - ring_truth(d["coeffs"])["K"]))
