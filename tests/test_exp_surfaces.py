"""experiments.studies.surfaces and its mesh generators (experiments.core.meshes)."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import quad

from curvature.mesh import vertex_curvature
from experiments.core import meshes as mg
from experiments.studies import surfaces

AXES = (1.0, 1.5, 2.0)


def _face_normals(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.cross(b - a, c - a), (a + b + c) / 3.0


def _signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0


@pytest.mark.parametrize("n", [100, 400, 3000])
def test_torus_closed_oriented_manifold(n):
    v, f = mg.random_torus(n, seed=n)
    assert v.shape == (n, 3) and f.shape == (2 * n, 3)  # chi = 0 and closed: F = 2V
    mg.check_closed_manifold(v, f, expected_chi=0)
    assert mg.euler_characteristic(v, f) == 0
    # every edge in exactly two faces, opposite directions
    he = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    assert np.unique(he, axis=0).shape[0] == he.shape[0]
    assert {tuple(e) for e in he} == {tuple(e) for e in he[:, ::-1]}
    # outward: positive enclosed volume (2 pi^2 R r^2 in the limit) ...
    vol = _signed_volume(v, f) / (2 * np.pi**2 * 1.0 * 0.4**2)
    assert 0.5 < vol < 1.1 and (n < 1000 or abs(vol - 1) < 0.02)
    # ... and every face normal points away from the core circle
    nrm, cen = _face_normals(v, f)
    core = cen.copy()
    core[:, 2] = 0.0
    core[:, :2] /= np.linalg.norm(core[:, :2], axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", nrm, cen - core) > 0)
    # vertices on the torus
    R, r = 1.0, 0.4
    assert np.allclose((np.hypot(v[:, 0], v[:, 1]) - R) ** 2 + v[:, 2] ** 2, r * r, atol=1e-14)


def test_ellipsoid_mesh():
    v, f = mg.random_ellipsoid(2000, seed=3, axes=AXES)
    mg.check_closed_manifold(v, f, expected_chi=2)
    assert np.allclose(((v / np.array(AXES)) ** 2).sum(axis=1), 1.0, atol=1e-14)
    nrm, cen = _face_normals(v, f)
    assert np.all(np.einsum("ij,ij->i", nrm, cen) > 0)
    assert _signed_volume(v, f) == pytest.approx(4 / 3 * np.pi * np.prod(AXES), rel=1e-2)


def test_check_closed_manifold_rejects():
    v, f = mg.random_torus(100, seed=1)
    with pytest.raises(ValueError, match="single face"):
        mg.check_closed_manifold(v, f[1:])
    g = f.copy()
    g[0] = g[0, [0, 2, 1]]
    with pytest.raises(ValueError, match="inconsistent orientation|single face"):
        mg.check_closed_manifold(v, g)
    with pytest.raises(ValueError, match="Euler characteristic 0, expected 2"):
        mg.check_closed_manifold(v, f, expected_chi=2)


def test_area_uniform_torus_sampling():
    # fraction of the area with cos v > 0 is 1/2 + r / (pi R)
    v, _ = mg.random_torus(20000, seed=11)
    _, vv = mg.torus_uv(v)
    frac = np.mean(np.cos(vv) > 0)
    assert abs(frac - (0.5 + 0.4 / np.pi)) < 0.015
    v2, _ = mg.random_torus(20000, seed=11, area_uniform=False)
    _, vv2 = mg.torus_uv(v2)
    assert abs(np.mean(np.cos(vv2) > 0) - 0.5) < 0.015


def test_conformal_coordinate():
    for x in (0.3, 2.0, 3.5, 6.0):
        ref = quad(lambda t: 0.4 / (1.0 + 0.4 * np.cos(t)), 0.0, x)[0]
        assert mg.torus_conformal_w(np.array([x]))[0] == pytest.approx(ref, rel=1e-12)


def _fundamental_forms_K_H(F, s, t, h=1e-4):
    """K and |H| of a parametrised surface by central differences (independent of the closed forms)."""
    Fs = (F(s + h, t) - F(s - h, t)) / (2 * h)
    Ft = (F(s, t + h) - F(s, t - h)) / (2 * h)
    Fss = (F(s + h, t) - 2 * F(s, t) + F(s - h, t)) / h**2
    Ftt = (F(s, t + h) - 2 * F(s, t) + F(s, t - h)) / h**2
    Fst = (F(s + h, t + h) - F(s + h, t - h) - F(s - h, t + h) + F(s - h, t - h)) / (4 * h * h)
    n = np.cross(Fs, Ft)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    E, Fm, G = (Fs * Fs).sum(-1), (Fs * Ft).sum(-1), (Ft * Ft).sum(-1)
    L, M, N = (Fss * n).sum(-1), (Fst * n).sum(-1), (Ftt * n).sum(-1)
    K = (L * N - M * M) / (E * G - Fm * Fm)
    H = (E * N - 2 * Fm * M + G * L) / (2 * (E * G - Fm * Fm))
    return K, np.abs(H)


def test_analytic_curvatures_match_fundamental_forms():
    rng = np.random.default_rng(0)
    s, t = rng.uniform(0.3, 2.8, 20), rng.uniform(0, 2 * np.pi, 20)
    a, b, c = AXES

    def ell(s, t):
        return np.stack([a * np.sin(s) * np.cos(t), b * np.sin(s) * np.sin(t), c * np.cos(s)], axis=-1)

    K, H = mg.ellipsoid_curvature(ell(s, t), AXES)
    Kf, Hf = _fundamental_forms_K_H(ell, s, t)
    np.testing.assert_allclose(K, Kf, rtol=1e-5)
    np.testing.assert_allclose(H, Hf, rtol=1e-5)
    assert np.all(H > 0)

    u, w = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0, 2 * np.pi, 20)
    K, H = mg.torus_curvature(mg.torus_point(u, w))
    Kf, Hf = _fundamental_forms_K_H(lambda x, y: mg.torus_point(x, y), u, w)
    np.testing.assert_allclose(K, Kf, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(np.abs(H), Hf, rtol=1e-5)
    # sphere limit of the ellipsoid formula
    K1, H1 = mg.ellipsoid_curvature(ell(s, t) / np.array(AXES), (1.0, 1.0, 1.0))
    np.testing.assert_allclose(K1, 1.0, rtol=1e-14)
    np.testing.assert_allclose(H1, 1.0, rtol=1e-14)


@pytest.mark.parametrize("surface, chi", [("ellipsoid", 2), ("torus", 0)])
def test_gauss_bonnet(surface, chi):
    if surface == "ellipsoid":
        v, f = mg.random_ellipsoid(8000, seed=5, axes=AXES)
        K, _ = mg.ellipsoid_curvature(v, AXES)
    else:
        v, f = mg.random_torus(8000, seed=5)
        K, _ = mg.torus_curvature(v)
    vals = vertex_curvature(v, f, ["defect", "area_voronoi", "area_mixed"])
    # angle defects: exactly 2 pi chi (to rounding)
    assert abs(vals["defect"].sum() - 2 * np.pi * chi) < 1e-9
    # the analytic K integrated with the Voronoi areas: 2 pi chi up to discretisation
    assert abs((K * vals["area_voronoi"]).sum() - 2 * np.pi * chi) < 0.02 * 4 * np.pi
    # the Voronoi areas tile the surface (ellipsoid area 4 pi * 1.5173... is not needed: compare with the mixed areas)
    assert vals["area_voronoi"].sum() == pytest.approx(vals["area_mixed"].sum(), rel=1e-2)


TINY = """
seed: 7
n_jobs: 1
backend: sequential
N: [200, 400, 800]
trials: 1
schemes: [G2, G4_mixed, H1]
fit: {n_finest: 3, min_order: 0.3}
"""


def test_experiment_end_to_end(tmp_path):
    cfg_path = tmp_path / "s.yaml"
    cfg_path.write_text(TINY)
    out = tmp_path / "out"
    assert surfaces.main(["--config", str(cfg_path), "--out", str(out)]) == 0
    for name in ("summary.csv", "fits.csv", "meshes.csv", "anisotropy.csv", "surfaces.png", "findings.md",
                 "provenance.json"):
        assert (out / name).is_file()
    s = pd.read_csv(out / "summary.csv")
    assert list(s.columns[:5]) == ["surface", "N", "eta", "scheme", "sign"]
    for col in ("mean", "median", "p95", "max", "rel_mean"):
        assert col in s.columns
    assert set(s[s.surface == "torus"].sign) == {"all", "pos", "neg"}
    assert set(s[s.surface == "ellipsoid"].sign) == {"all"}
    assert (s["median"] <= s["p95"]).all() and (s["p95"] <= s["max"]).all()
    m = pd.read_csv(out / "meshes.csv")
    assert (m[m.surface == "torus"].chi == 0).all() and (m[m.surface == "ellipsoid"].chi == 2).all()
    assert m["defect_sum_minus_2pi_chi"].abs().max() < 1e-9
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["config"]["N"] == [200, 400, 800]
    text = (out / "findings.md").read_text()
    # a number in findings.md comes from the data: the finest-N median error of G2 on the ellipsoid
    g = s[(s.surface == "ellipsoid") & (s.scheme == "G2") & (s.sign == "all")]
    from experiments.core.report import fmt

    assert fmt(float(g.loc[g.eta.idxmin(), "median"])) in text


@pytest.mark.parametrize(
    "body, match",
    [
        ("N: [200, 400]\nbogus: 1\n", "unknown key bogus"),
        ("N: [20, 400]\n", "N"),
        ("N: [200]\n", "at least two"),
        ("N: [200, 400]\nschemes: [G9]\n", "G9"),
        ("N: [200, 400]\ntorus: {R: 1.0, r: 2.0}\n", "r must be < R"),
        ("N: [200, 400]\nellipsoid: {axes: [1.0, 2.0]}\n", "three"),
        ("N: [200, 400]\ntrials: two\n", "trials"),
    ],
)
def test_config_strict(tmp_path, body, match):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.studies.surfaces", "--config", str(p), "--out", str(tmp_path / "o")],
        capture_output=True, text=True,
    )
    assert proc.returncode != 0
    err = proc.stderr.strip().splitlines()
    assert len(err) == 1 and match in err[0]
    assert not (tmp_path / "o").exists()


def test_shipped_config_is_valid():
    from pathlib import Path

    from experiments.core.config import load_config

    cfg = load_config(Path(__file__).resolve().parents[1] / "configs" / "surfaces.yaml", surfaces.Config)
    assert cfg["ellipsoid"]["axes"] == [1.0, 1.5, 2.0] and cfg["torus"] == {"R": 1.0, "r": 0.4}


from conftest import PLUGIN  # noqa: E402  (the fixture `handwritten` lives there too)


def test_plugin_schemes_give_the_builtins_numbers(tmp_path, handwritten):
    cfg = tmp_path / "s.yaml"
    cfg.write_text("seed: 8\nn_jobs: 2\nN: [300, 600]\ntrials: 1\nschemes: [G1]\nfit: {n_finest: 2}\n")
    out = tmp_path / "out"
    argv = ["--config", str(cfg), "--out", str(out), "--schemes", "G1", "H1", "G4_mixed", PLUGIN + "G1_copy",
            PLUGIN + "H1_copy", PLUGIN + "G4_mixed_mesh", "H1_signed"]
    assert surfaces.main(argv) == 0
    s = pd.read_csv(out / "summary.csv").set_index(["surface", "N", "sign", "scheme"])
    for copy, orig in (("G1_copy", "G1"), ("H1_copy", "H1"), ("G4_mixed_mesh", "G4_mixed")):
        a, b = s.xs(copy, level="scheme"), s.xs(orig, level="scheme")
        for col in ("mean", "median", "p95", "max", "rel_median", "bias"):
            np.testing.assert_allclose(a[col], b[col], rtol=1e-7, err_msg=f"{copy} {col}")
    # H > 0 on both surfaces and the meshes are outward: the signed H1 has H1's errors where its sign is right
    assert (s.xs("H1_signed", level="scheme").loc["ellipsoid", "median"].to_numpy()
            == s.xs("H1", level="scheme").loc["ellipsoid", "median"].to_numpy()).all()
    assert "G4_mixed_mesh" in (out / "findings.md").read_text()
