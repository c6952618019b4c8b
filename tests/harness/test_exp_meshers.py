"""experiments.studies.meshers end to end on a tiny config, and its config checks (the families and measures are
tested in test_mesh_families.py, the implicit surfaces in tests/lib/test_implicit.py)."""

import json

import pandas as pd
import pytest

from experiments.studies import meshers
from tests.harness.smokeruns import without_figures

TINY = """
seed: 7
n_jobs: 1
backend: sequential
surfaces: [sphere, ellipsoid]
families: [random, marching_cubes, loop, cad]
h: {coarsest: 0.4, n_levels: 3, ratio: 0.7071}
loop_levels: [1, 2, 3]
schemes: [G1, G2, G5, H1]
fit: {n_finest: 3, min_order: 0.5}
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("meshers")
    (d / "m.yaml").write_text(TINY)
    out = d / "out"
    with without_figures():  # meshers.png: the slow tier's smoke run (tests/harness/test_make_targets.py)
        assert meshers.main(["--config", str(d / "m.yaml"), "--out", str(out)]) == 0
    return out


def test_outputs_and_their_columns(run):
    for name in ("summary.csv", "fits.csv", "meshes.csv", "structure.csv", "valence.csv", "meshers.md",
                 "findings.md", "provenance.json"):
        assert (run / name).is_file(), name
    s = pd.read_csv(run / "summary.csv")
    assert list(s.columns[:6]) == ["surface", "family", "level", "eta", "scheme", "subset"]
    # the off-surface family comes with its projected second route
    assert set(s.family) == {"random", "marching_cubes", "marching_cubes_projected", "loop", "cad"}
    assert set(s.subset) == set(meshers.SUBSETS) and set(s.scheme) == {"G1", "G2", "G5", "H1"}
    ok = s["n_vertices"] > s["n_undefined"]
    assert (s.loc[ok, "median"] <= s.loc[ok, "p95"]).all()
    m = pd.read_csv(run / "meshes.csv")
    assert len(m) == 2 * (3 + 3 + 3 + 3) + 2 * 3  # surfaces x (families x levels), plus the projected copies
    assert (m[m.on_surface].dist_max < 1e-10).all() and (m[~m.on_surface].dist_max > 1e-6).all()
    v = pd.read_csv(run / "valence.csv")
    bins = [c for c in v.columns if c.startswith("v")]
    assert bins[0] == "v3" and bins[-1] == "v>=10"
    assert (v[bins].sum(axis=1) == v["V"]).all()  # every vertex of a closed mesh has a ring


def test_verdicts_are_the_fit_of_the_median(run):
    s = pd.read_csv(run / "summary.csv")
    f = pd.read_csv(run / "fits.csv")
    from experiments.core.fitting import fit_power_law

    g = s[(s.surface == "sphere") & (s.family == "random") & (s.scheme == "G2") & (s.subset == "all")]
    g = g.sort_values("eta")
    fit = fit_power_law(g["eta"], g["median"], 3)
    r = f[(f.surface == "sphere") & (f.family == "random") & (f.scheme == "G2") & (f.subset == "all")
          & (f.statistic == "median")].iloc[0]
    assert r["order"] == pytest.approx(fit.order) and bool(r["converges"]) == (fit.order >= 0.5)
    # analytic truth first: on the sphere's Loop meshes G1 converges (Theorem 4.1, lattice images), order ~2
    loop = f[(f.surface == "sphere") & (f.family == "loop") & (f.scheme == "G1") & (f.subset == "all")
             & (f.statistic == "median")].iloc[0]
    assert loop["converges"] and 1.5 < loop["order"] < 2.5


def test_findings_and_tables_come_from_the_data(run):
    f = pd.read_csv(run / "fits.csv")
    text = (run / "findings.md").read_text()
    md = (run / "meshers.md").read_text()
    r = f[(f.surface == "ellipsoid") & (f.family == "cad") & (f.scheme == "G1") & (f.subset == "all")
          & (f.statistic == "median")].iloc[0]
    assert f"ellipsoid {r['order']:.2f}" in text
    st = pd.read_csv(run / "structure.csv")
    loop = st[(st.family == "loop") & (st.surface == "sphere")].iloc[0]
    assert f"{100 * loop.share_valence6:.0f} %" in md
    prov = json.loads((run / "provenance.json").read_text())
    assert prov["config"]["families"] == ["random", "marching_cubes", "loop", "cad"]
    assert len(prov["seeds"]["per_mesh"]) == 2 * 12


@pytest.mark.parametrize("body, msg", [
    ("families: [voronoi]\n", "families[0]: Input should be"),
    ("h: {coarsest: 0.05, n_levels: 4, ratio: 0.5}\n", "h: the finest h"),
    ("surfaces: [torus]\nh: {coarsest: 0.4, n_levels: 3, ratio: 0.7}\n", "h.coarsest: 0.4 exceeds r / 2"),
    ("loop_levels: [9]\n", "loop_levels[0]: must be <= 6"),
    ("schemes: [G9]\n", "schemes"),
    ("torus: {R: 1.0, r: 0.6}\n", "torus: R: R / r"),
    ("fit: {n_finest: 9}\n", "fit.n_finest: 9 exceeds"),
    ("surfaces: [sphere, sphere]\n", "surfaces: 'sphere' is listed twice"),
    ("cad_aspect: 0.5\n", "cad_aspect: must be >= 1"),
    ("torus: {amplitude: 2}\n", "torus.amplitude: must be <= 1"),
])
def test_bad_configs_are_one_line_and_exit_2(run, assert_refused, body, msg):
    keys = {line.split(":")[0] for line in body.splitlines()}
    kept = [line for line in TINY.splitlines() if line.split(":")[0] not in keys]  # body replaces those keys
    assert_refused(meshers, run, "\n".join(kept) + "\n" + body, msg)
