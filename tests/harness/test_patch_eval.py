"""Mesh-level schemes at ring protocols: k-ring patches (experiments/core/patch_eval.py), the k-vs-2k guard, and the
regular-vertex sweep's use of them."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature.sampling import regular_patch, regular_rings, ring_truth
from experiments.core import patch_eval as pe
from experiments.core.config import validate_model
from experiments.core.sweep import sweep_means, sweep_regular
from experiments.studies import counterexample as ce

RUS = "tests.plugins.rusinkiewicz:"
FAR = "tests.plugins.far_reaching:component_mean_G2"
A = np.random.default_rng(4).uniform(-10, 10, (6, 3))


def _build(n, l1):
    return lambda k: regular_patch(A, n, l1, rings=k, separate=True)


@pytest.mark.parametrize("n", [5, 6])
def test_ring_level_on_rings_bit_for_bit_and_mesh_level_at_the_patch_centres(n):
    rings = regular_rings(A, n, 0.05)
    got = pe.evaluate_on_patches(rings, ["G2", RUS + "rusink_K", "G5", RUS + "rusink_H"], _build(n, 0.05), 4)
    assert list(got) == ["G2", "rusink_K", "G5", "rusink_H"]
    ref = curvature.ring_curvature(rings, ["G2", "G5"])
    for s in ("G2", "G5"):
        np.testing.assert_array_equal(got[s], ref[s])
    v, f, c = regular_patch(A, n, 0.05, rings=4, separate=True)
    np.testing.assert_array_equal(got["rusink_K"], curvature.vertex_curvature(v, f, RUS + "rusink_K")[c])


def test_the_guard_fires_on_a_scheme_that_needs_more_than_k_rings(capsys):
    builds = [_build(6, 0.1), _build(7, 0.01)]
    moved = pe.ring_guard(["G2", FAR, RUS + "rusink_K"], builds, 3, where="probe")
    err = capsys.readouterr().err.strip().splitlines()
    assert list(moved) == ["component_mean_G2"] and moved["component_mean_G2"] > pe.GUARD_RTOL
    assert len(err) == 1 and err[0].startswith("probe: warning: component_mean_G2") and "k = 3" in err[0]
    note = pe.patch_section(["G2", FAR], 3, moved, "probe patches")
    assert "Depends on more than k = 3 rings" in note and "`component_mean_G2`" in note


def test_the_guard_is_silent_for_schemes_of_the_centres_neighbourhood(capsys):
    # Rusinkiewicz needs 2 rings, a mesh-level copy of G4_mixed 1: k = 3 and 6 give the same values
    builds = [_build(n, l1) for n in (3, 4, 6, 9) for l1 in (0.1, 2.0**-10)]
    assert pe.ring_guard([RUS + "rusink_K", RUS + "rusink_H", "tests.plugins.handwritten:G4_mixed_mesh"], builds, 3,
                         where="probe") == {}
    assert capsys.readouterr().err == ""
    assert pe.ring_guard(["G1", "G5"], builds, 3, where="probe") == {}  # ring-level schemes: nothing to check
    assert pe.patch_section(["G1"], 3, {}, "x") == ""


def test_the_sweep_judges_a_mesh_level_scheme_on_patches_and_keeps_the_builtins_bits():
    levels = [2.0**-6, 2.0**-7, 2.0**-8, 2.0**-9]
    draw = {"coeffs": A}
    alone = sweep_regular([6], levels, ["G2", "G5"], draw)
    both = sweep_regular([6], levels, ["G2", RUS + "rusink_K", "G5"], draw, patch_rings=3)
    for q in ("G2", "G5"):
        np.testing.assert_array_equal(alone[alone.quantity == q]["sum"], both[both.quantity == q]["sum"])
    eta, means = sweep_means([both], 6)
    order = np.polyfit(np.log(eta[1:]), np.log(means["rusink_K"][1:]), 1)[0]
    assert 1.8 < order < 2.2  # on a lone fan it would not converge (K/4)
    assert means["rusink_K"][-1] < 1e-2 * np.abs(ring_truth(A)["K"]).mean()


def test_counterexample_notes_a_scheme_that_depends_on_more_rings(capsys):
    cfg = validate_model({"c_values": [-2.0, 0.0, 3.0], "r": 1e-2,
                          "levels": {"coarsest": 0.1, "n_levels": 2, "ratio": 0.1},
                          "schemes": ["G2", FAR, RUS + "rusink_K"], "patch_rings": 2}, ce.Config)
    out = ce.compute(cfg)
    assert "counterexample: warning: component_mean_G2" in capsys.readouterr().err
    assert "Depends on more than k = 2 rings" in out.findings and "`rusink_K`" in out.findings
    # the 4-8 lattice patch sees c beyond the one-ring: Rusinkiewicz tells the c apart (K = 4 - c^2 to O(r^2)),
    # which no one-ring scheme can (G2 is one number for every c)
    s = out.tables["summary.csv"]
    np.testing.assert_allclose(s["rusink_K"], 4.0 - np.array([-2.0, 0.0, 3.0]) ** 2, atol=0.05)
    assert (s["G2"] == s["G2"].iloc[0]).all()


def test_a_value_defined_at_only_one_of_k_and_2k_counts_as_moved():
    nan = np.nan
    assert pe._moved(np.array([1.0, nan]), np.array([1.0, nan])) == 0.0
    assert pe._moved(np.array([1.0, nan]), np.array([1.0, 2.0])) == np.inf
    assert pe._moved(np.array([2.0, 4.0]), np.array([2.0, 5.0])) == pytest.approx(0.2)
    assert "NaN with one of k, 2k" in pe.guard_note({"x": np.inf}, 3)
