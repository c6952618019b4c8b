"""experiments.studies.surfaces (its generators and their truths are tested in test_generate.py)."""

import json

import pandas as pd
import pytest

from experiments.studies import surfaces
from tests.harness.smokeruns import without_figures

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
    with without_figures():  # surfaces.png: the slow tier's smoke run (tests/harness/test_make_targets.py)
        assert surfaces.main(["--config", str(cfg_path), "--out", str(out)]) == 0
    for name in ("summary.csv", "fits.csv", "meshes.csv", "anisotropy.csv", "findings.md", "provenance.json"):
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
        ("N: [200, 400]\ntorus: {R: 1.0, r: 2.0}\n", "torus.r: must be < R"),
        ("N: [200, 400]\nellipsoid: {axes: [1.0, 2.0]}\n", "three"),
        # was exit 1 "internal error: All-NaN slice" after computing; the leaderboard's bound, one copy
        ("N: [200, 400]\nellipsoid: {axes: [1.0e-25, 1.0, 1.0e+25]}\n",
         "ellipsoid.axes: [1e-25, 1.0, 1e+25] has an axis outside"),
        ("N: [200, 400]\nellipsoid: {axes: [1.0, 1.0, 100.0]}\n", "aspect ratio max / min = 100 exceeds 30"),
        ("N: [200, 400]\ntrials: two\n", "trials"),
    ],
)
def test_config_strict(tmp_path, run_main, body, match):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    rc, _, stderr = run_main(surfaces.main, "--config", p, "--out", tmp_path / "o")
    assert rc == 2
    err = stderr.strip().splitlines()
    assert len(err) == 1 and match in err[0] and str(p) in err[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "torus, words",
    [
        # the audit's radii: were a qhull message or "face repeats a vertex"
        ("{R: 1e3, r: 0.4}", ["torus.R: R/r = 2500 needs N >= 40 sqrt((R/r)^2 - 1) = 100000", "got N = 500"]),
        ("{R: 1e300, r: 0.4}", ["torus.R: must be in [1e-100, 1e+100]", "1e+300"]),
        ("{R: 1.2, r: 1.0}", ["torus.R: R/r = 1.2 is below 1.5", "horn torus"]),
        ("{R: 1.0, r: 1e-120}", ["torus.r: must be in [1e-100, 1e+100]"]),
    ],
)
def test_out_of_range_torus_is_refused_up_front(tmp_path, run_main, torus, words):
    p = tmp_path / "bad.yaml"
    p.write_text(f"N: [500, 1000]\ntorus: {torus}\n")
    rc, _, stderr = run_main(surfaces.main, "--config", p, "--out", tmp_path / "tmp")
    assert rc == 2, stderr
    err = stderr.strip().splitlines()
    assert len(err) == 1 and str(p) in err[0] and "Traceback" not in stderr, stderr
    for w in words:
        assert w in err[0], (w, err[0])
    assert not (tmp_path / "tmp").exists()


def test_torus_bound_is_checked_only_where_the_torus_is_meshed():
    from experiments.core.config import validate_model

    ok = validate_model({"surfaces": ["ellipsoid"], "N": [100, 200], "torus": {"R": 6.0, "r": 1.0}}, surfaces.Config)
    assert ok.torus.R == 6.0  # not meshed: no N bound
    with pytest.raises(Exception,
                       match=r"torus.R: R/r = 6 needs N >= 40 sqrt\(\(R/r\)\^2 - 1\) = 237 vertices, got N = 100"):
        validate_model({"N": [100, 200], "torus": {"R": 6.0, "r": 1.0}}, surfaces.Config)
    assert validate_model({"N": [237, 400], "torus": {"R": 6.0, "r": 1.0}}, surfaces.Config).N == [237, 400]


def test_shipped_config_is_valid():
    from pathlib import Path

    from experiments.core.config import load_model

    cfg = load_model(Path(__file__).resolve().parents[2] / "configs" / "surfaces.yaml", surfaces.Config)
    assert cfg.ellipsoid.axes == [1.0, 1.5, 2.0] and cfg.torus.model_dump() == {"R": 1.0, "r": 0.4}

