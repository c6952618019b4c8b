"""Regular valence-3 vertices: G5's denominator vanishes, the defect sees only H, K is ambiguous."""


import numpy as np
import pytest

from curvature.rings import RingGeometry
from curvature.sampling import quadratic_form_on_circle, regular_rings
from experiments.core.config import level_values, validate_model
from experiments.studies import valence3 as v3
from experiments.studies import valence3_sphere as v3s

SMALL_SPHERE = {"M": 200, "perturbations": [0.0, 0.01, 1.0], "scaled_perturbations": [2], "N": [1000, 8000],
                "trials": 2}


@pytest.fixture(scope="module")
def out():
    cfg = validate_model(
        {
            "M": 150,
            "chunk": 75,
            "backend": "sequential",
            "levels": {"coarsest": 0.125, "n_levels": 5, "ratio": 0.5},
            "fit": {"n_finest": 4},
            "ambiguity": {"M": 40, "n_starts": 32},
            "sphere": SMALL_SPHERE,
        },
        v3.Config,
    )
    return v3.compute(cfg)


def test_g5_denominator_vanishes_relative_to_sp():
    # A' - 2B' = 0 at n = 3: (2A - S_p) / S_p = O(eta^2) on every ring.
    rng = np.random.default_rng(3)
    a = rng.uniform(-1, 1, (50, 3))
    ratio = []
    for l1 in (0.1, 0.05, 0.025):
        g = RingGeometry(regular_rings(a, 3, l1))
        ratio.append(np.abs(2 * g.area_g5 - g.module) / g.module)
    ratio = np.array(ratio)
    assert (ratio[1] < 0.3 * ratio[0]).all() and (ratio[2] < 0.3 * ratio[1]).all()
    assert ratio[-1].max() < 1e-2


def test_summary_truths(out):
    s = out.tables["summary.csv"].set_index(["surface", "scheme"])
    assert s.loc[("quadratic", "G5_den_over_Sp"), "order"] >= 1.8
    for g in ("G1", "G2", "G4", "G5"):
        assert not s.loc[("quadratic", g), "converges"]
    # the defect carries H^2 only: G2 -> H^2 at valence 3
    assert s.loc[("quadratic", "G2_vs_H2"), "order"] >= 1.8
    assert s.loc[("quadratic", "m_k_error"), "order"] >= 1.8


def test_leading_order_invariants_and_ambiguity(out):
    a = np.array([[0.3, -0.7, 0.5]])
    e = quadratic_form_on_circle(a, v3.THETA3)
    assert v3.k_of_e(e)[0] == pytest.approx(4 * 0.3 * 0.5 - 0.49)
    m = v3.m_of_e(e)
    err = [np.abs(v3.measured_m(regular_rings(a, 3, h)) - m).max() for h in (0.02, 0.01)]
    assert err[1] < 0.3 * err[0]
    amb = out.tables["ambiguity.csv"]
    assert amb["true_K_found"].all()
    assert (amb["n_distinct_K"] >= 2).mean() > 0.5
    # an alternative patch reproduces the same m exactly
    ok = amb["K_alt"].notna()
    assert ok.any() and (np.abs(amb.loc[ok, "K_alt"] - amb.loc[ok, "K_true"]) > 1e-6).all()
    tw = out.tables["twins.csv"]
    assert tw["gamma_diff"].iloc[-1] < 1e-3 * tw["gamma_diff"].iloc[0]




def test_sphere_rings_regular_and_perturbed():
    rng = np.random.default_rng(5)
    u, v = rng.uniform(-1, 1, (2, 30, 3))
    reg = v3s.sphere_rings(0.05, u, v, 0.0)
    p = reg + np.array([0.0, 0.0, 1.0])
    assert np.allclose(np.linalg.norm(p, axis=-1), 1.0, atol=1e-15)  # on the unit sphere
    d = np.linalg.norm(reg, axis=-1)
    assert np.allclose(d, d[:, :1], rtol=1e-14)  # regular: equal edges, projected angles 2 pi / 3
    assert np.allclose(np.arctan2(reg[..., 1], reg[..., 0]) % (2 * np.pi), v3.THETA3, atol=1e-14)
    pert = v3s.sphere_rings(0.05, u, v, 1.0)
    a, b = pert[..., :2], np.roll(pert[..., :2], -1, axis=1)  # consecutive projected neighbours
    gaps = np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], (a * b).sum(axis=-1))
    assert (gaps > np.pi / 3 - 1e-12).all() and (gaps < np.pi + 1e-12).all()  # a valid fan, counter-clockwise
    # counter-clockwise about the outward normal: the signed mean curvature is +1
    import curvature

    h = curvature.ring_curvature(pert, "H1_signed")
    assert np.allclose(h, 1.0, atol=0.05)


def test_g5_fails_on_regular_and_converges_on_irregular_valence3_rings_of_the_sphere():
    cfg = validate_model({"levels": {"coarsest": 0.125, "n_levels": 6, "ratio": 0.5}, "fit": {"n_finest": 4},
                    "backend": "sequential",
                    "schemes": ["G5", "G2"],
                    "sphere": {"M": 300, "perturbations": [0.0, 1.0], "scaled_perturbations": [2],
                               "N": [1000, 8000], "trials": 2}}, v3.Config)
    table, fits, _ = v3.sphere_study(cfg, ["G5", "G2"], sorted(level_values(cfg.levels).tolist(), reverse=True))
    f = fits[fits.scheme == "G5"].set_index(["setting", "delta"])
    regular, irregular = f.loc[("perturbed", 0.0)], f.loc[("perturbed", 1.0)]
    assert not regular["converges"] and regular["err_finest"] > 0.3  # the 0/0 of the regular ring
    assert irregular["converges"] and irregular["order"] > 1.5 and irregular["err_finest"] < 1e-3
    scaled = fits[(fits.scheme == "G5") & (fits.setting == "delta = eta^2")].iloc[0]
    assert not scaled["converges"]  # regular up to O(eta^2): still 0/0
    mesh = table[(table.setting == "random sphere") & (table.scheme == "G5")].sort_values("N")
    assert mesh["mean"].iloc[-1] < 0.5 * mesh["mean"].iloc[0] and mesh["median"].iloc[-1] < 0.2 * mesh["median"].iloc[0]
    assert (mesh["G5_den_over_Sp_median"] > 0.05).all()  # Table 2's valence-3 vertices are irregular
    g2 = fits[fits.scheme == "G2"].set_index(["setting", "delta"]).loc[("perturbed", 0.0)]
    assert g2["converges"]  # umbilic: G2 -> H^2 = K even at the regular ring


def test_sphere_findings_with_and_without_g5(out):
    assert "G5 on the sphere: regular and near-regular valence-3 rings fail, irregular ones converge" in out.findings
    assert {"sphere.csv", "sphere_summary.csv"} <= set(out.tables)
    cfg = validate_model({"M": 20, "chunk": 20, "backend": "sequential", "levels": {"coarsest": 0.1, "n_levels": 2,
                                                                              "ratio": 0.5}, "fit": {"n_finest": 2},
                    "ambiguity": {"M": 5, "n_starts": 8}, "schemes": ["H1"],
                    "sphere": {"M": 20, "perturbations": [0.0], "scaled_perturbations": [], "N": [500, 1000],
                               "trials": 1}}, v3.Config)
    assert "G5 not run" in v3.compute(cfg).findings
