"""experiments.studies.noise: normal noise sigma = c eta^p."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import curvature
from curvature.generate import random_sphere
from curvature.mesh import mean_edge_length, vertex_curvature
from curvature.sampling import patch_curvature, regular_rings
from experiments.studies import noise, noise_sampling
from tests.harness.smokeruns import without_figures


def test_patch_normals_are_normal():
    rng = np.random.default_rng(1)
    a = rng.uniform(-2, 2, (50, 3))
    rings = regular_rings(a, 7, 0.3)
    nrm = noise_sampling.patch_normals(a, rings)
    x, y = rings[..., 0], rings[..., 1]
    fx = 2 * a[:, :1] * x + a[:, 1:2] * y
    fy = a[:, 1:2] * x + 2 * a[:, 2:] * y
    tu = np.stack([np.ones_like(x), np.zeros_like(x), fx], axis=-1)
    tv = np.stack([np.zeros_like(x), np.ones_like(x), fy], axis=-1)
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=-1), 1.0, rtol=1e-15)
    assert np.abs((nrm * tu).sum(-1)).max() < 1e-15 and np.abs((nrm * tv).sum(-1)).max() < 1e-15
    assert np.all(nrm[..., 2] > 0)


def test_noisy_rings_displacement():
    rng = np.random.default_rng(2)
    a = rng.uniform(-1, 1, (20, 3))
    rings = regular_rings(a, 6, 0.1)
    nrm = noise_sampling.patch_normals(a, rings)
    xi = rng.standard_normal((20, 7))
    sigma = np.full(20, 1e-3)
    # sigma = 0 is bit-identical
    assert np.array_equal(noise_sampling.noisy_rings(rings, nrm, xi, np.zeros(20), True), rings)
    out = noise_sampling.noisy_rings(rings, nrm, xi, sigma, False)
    np.testing.assert_allclose(out - rings, 1e-3 * xi[:, 1:, None] * nrm, atol=1e-18)
    out_c = noise_sampling.noisy_rings(rings, nrm, xi, sigma, True)
    np.testing.assert_allclose((out_c - out)[..., 2], -1e-3 * np.repeat(xi[:, :1], 6, axis=1), atol=1e-18)


def test_sigma_zero_reproduces_noiseless_regular():
    cases = [(0, 0.0), (3, 0.0), (1, 0.0)]  # c = 0: sigma = 0 whatever p
    l1 = [0.1, 0.05]
    rows = pd.DataFrame(noise_sampling.regular_errors(7, 64, 1.0, l1, cases, ["G2", "G5", "H1"], True, seed=123))
    rng = np.random.default_rng(123)
    a = rng.uniform(-1.0, 1.0, (64, 3))
    ex = patch_curvature(a)
    for level, l1_level in enumerate(l1):
        vals = curvature.ring_curvature(regular_rings(a, 7, l1_level), ["G2", "G5", "H1"])
        for s in ("G2", "G5", "H1"):
            ref = np.mean(np.abs(vals[s] - (np.abs(ex["H"]) if s == "H1" else ex["K"])))
            got = rows[(rows.level == level) & (rows.scheme == s)]["mean"].to_numpy()
            assert got.shape == (3,) and np.all(got == ref)  # exactly, for every p


def test_sigma_zero_reproduces_noiseless_sphere():
    rows = pd.DataFrame(noise_sampling.sphere_errors(300, 0, [(0, 0.0), (2, 0.0)], ["G2", "G4", "H1"], seed=99))
    mesh_seed, _ = np.random.SeedSequence(99).spawn(2)
    v, f = random_sphere(300, mesh_seed)
    vals = vertex_curvature(v, f, ["G2", "G4", "H1"])
    for s in ("G2", "G4", "H1"):
        ref = np.mean(np.abs(vals[s] - 1.0))
        assert np.all(rows[rows.scheme == s]["mean"].to_numpy() == ref)
    assert rows["eta"].iloc[0] == mean_edge_length(v, f)


def test_predicted_orders():
    assert [noise.predicted_noise_order("G5", p) for p in (1, 2, 3)] == [-2.0, 0.0, 1.0]
    assert [noise.predicted_noise_order("H1", p) for p in (1, 2, 3)] == [-1.0, 0.0, 1.0]


TINY = """
seed: 3
n_jobs: 1
backend: sequential
settings: [regular]
powers: [1, 3]
c: [0.5]
schemes: [G2, G5, H1]
regular:
  valences: [7]
  M: 200
  levels: {coarsest: 0.0625, n_levels: 5, ratio: 0.5}
fit: {n_finest: 4}
"""


def test_p3_keeps_g5_convergence_at_valence_7(tmp_path):
    cfg = tmp_path / "n.yaml"
    cfg.write_text(TINY)
    out = tmp_path / "out"
    with without_figures():  # noise.png: the slow tier's smoke run (tests/harness/test_make_targets.py)
        assert noise.main(["--config", str(cfg), "--out", str(out)]) == 0
    s = pd.read_csv(out / "summary.csv")
    r = s[(s.setting == "regular n=7") & (s.scheme == "G5")].set_index("p")
    assert bool(r.loc[3, "converges"]) and abs(r.loc[3, "order"] - 1.0) < 0.2  # sigma = c eta^3: O(eta)
    assert r.loc[1, "behaviour"] == "diverges" and r.loc[1, "order"] < -1.5  # sigma = c eta: ~ eta^-2
    assert r.loc[0, "order"] > 1.5  # noiseless: converges
    g2 = s[(s.scheme == "G2")].set_index("p")
    assert not g2.loc[3, "converges"]  # G2 does not converge at n = 7 even without noise
    assert {"setting", "p", "c", "scheme", "order", "limit", "converges"} <= set(s.columns)
    for name in ("levels.csv", "findings.md", "provenance.json"):
        assert (out / name).is_file()


@pytest.mark.parametrize(
    "body, match",
    [
        ("powers: [4]\n", "powers"),
        ("c: [-1.0]\n", "c"),
        ("regular: {M: 10, bogus: 1}\n", "unknown key regular.bogus"),
        ("settings: [plane]\n", "plane"),
        ("regular: {levels: {coarsest: 0.1, n_levels: 1, ratio: 0.5}}\nsettings: [regular]\n",
         "regular.levels.n_levels: must be >= 2"),
    ],
)
def test_config_strict(tmp_path, run_main, body, match):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    rc, _, stderr = run_main(noise.main, "--config", p, "--out", tmp_path / "o")
    assert rc == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0] and str(p) in lines[0]
    assert not (tmp_path / "o").exists()


def test_shipped_config_is_valid():
    from pathlib import Path

    from experiments.core.config import load_model

    load_model(Path(__file__).resolve().parents[2] / "configs" / "noise.yaml", noise.Config)




def test_predicted_order_follows_what_a_scheme_estimates():
    assert noise.predicted_noise_order("k_min", 1) == -1.0
    assert noise.predicted_noise_order("H1_signed", 3) == 1.0
    assert noise.predicted_noise_order("G4_mixed", 1) == -2.0


SMOKE = Path(__file__).parents[1] / "smoke" / "noise.yaml"


@pytest.fixture
def smoke_output(smoke_runs):
    """The session's run of tests/smoke/noise.yaml (tests/conftest.py), copied by the tests as the previous results a
    refused config must keep."""
    r = smoke_runs("noise")
    assert r.returncode == 0, r.why()
    return r.out


@pytest.mark.parametrize("edit, msg", [
    ("c: [1.0e300]", "c: 1e+300 gives sigma = c eta^p = 1e+300 eta at p = 1 on the coarsest mesh (eta ~ 0.125: "
                     "regular.levels.coarsest = 0.125), more than 1 edge length"),  # was exit 0, a finite summary
    ("c: [0.5, 1.5]", "c: 1.5 gives sigma = c eta^p = 1.5 eta at p = 1"),
    ("c: [60.0]\npowers: [3]",
     "c: 60 gives sigma = c eta^p = 4.94 eta at p = 3 on the coarsest mesh (eta ~ 0.287: sphere.N = 200)"),
])
def test_noise_beyond_one_edge_length_is_one_line_exit_2_and_keeps_previous_results(assert_refused, smoke_output,
                                                                                     edit, msg):
    keys = [ln.split(":")[0] + ":" for ln in edit.splitlines()]
    kept = [ln for ln in SMOKE.read_text().splitlines() if not any(ln.startswith(k) for k in keys)]
    text = "".join(ln + "\n" for ln in kept) + edit + "\n"
    assert_refused(noise, smoke_output, text, msg)


def test_the_noise_bound_is_one_edge_length_on_the_coarsest_mesh():
    # sigma = eta exactly is allowed; for p >= 2 the coarsest level is the worst (eta < 1), p = 1 is c itself
    assert noise.noise_check([1.0], [1, 2, 3], 0.125, "x") is None and noise.noise_check([1.01], [1], 0.125, "x")
    assert noise.noise_check([64.0], [2, 3], 1 / 64, "x") is None and noise.noise_check([65.0], [2], 1 / 64, "x")
    assert noise.noise_check([0.5], [3], 2.0, "x") and noise.noise_check([0.25], [3], 2.0,
                                                                         "x") is None  # eta > 1: p = 3
    # the sphere's edge-length estimate is an upper one, within 10 % for 30 <= N
    for n in (10, 30, 200, 1000, 5000):
        eta = max(mean_edge_length(*random_sphere(n, s)) for s in range(3))
        assert eta <= noise.sphere_edge_length(n) and (n < 30 or eta > noise.sphere_edge_length(n) / 1.1), n
