"""The ``curvature`` command."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from curvature.cli import main  # noqa: E402
from curvature.generate import icosphere  # noqa: E402
from curvature.mesh import vertex_curvature  # noqa: E402

SEVEN = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]


@pytest.fixture
def sphere_file(tmp_path):
    v, f = icosphere(2)
    p = tmp_path / "sphere.obj"
    meshio.write(p, meshio.Mesh(v, [("triangle", f)]))
    return p


def _rows(out):
    return {line.split()[0]: line.split()[1:] for line in out.splitlines() if line.split() and line.split()[0] in SEVEN}


def test_default_summary(sphere_file, capsys):
    assert main([str(sphere_file)]) == 0
    out = capsys.readouterr().out
    rows = _rows(out)
    assert list(rows) == SEVEN
    v, f = icosphere(2)
    g2 = vertex_curvature(v, f, "G2")
    lo, med, hi, nan = rows["G2"]
    assert float(lo) == pytest.approx(g2.min(), rel=1e-5)
    assert float(med) == pytest.approx(np.median(g2), rel=1e-5)
    assert float(hi) == pytest.approx(g2.max(), rel=1e-5)
    assert nan == "0"


def test_open_mesh_reports_nan_reasons(tmp_path, capsys):
    v, f = icosphere(2)
    g = f[v[f].mean(axis=1)[:, 2] < 0.7]
    p = tmp_path / "cap.ply"
    meshio.write(p, meshio.Mesh(v, [("triangle", g)]))
    assert main([str(p), "--scheme", "G2", "H1"]) == 0
    out = capsys.readouterr().out
    _, st = vertex_curvature(v, g, "G2", return_status=True)
    rows = _rows(out)
    assert int(rows["G2"][3]) == int((st != 0).sum()) > 0
    assert "boundary" in out and "unreferenced" in out


def test_out_csv_and_ply_and_plot(sphere_file, tmp_path, capsys):
    csv_path, ply_path, png = tmp_path / "o.csv", tmp_path / "o.ply", tmp_path / "o.png"
    assert main([str(sphere_file), "--scheme", "G5", "G2", "--out", str(csv_path), "--plot", str(png)]) == 0
    assert csv_path.read_text().splitlines()[0] == "vertex,x,y,z,G5,G2,status,reason"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main([str(sphere_file), "--scheme", "H1", "--out", str(ply_path)]) == 0
    m = meshio.read(ply_path)
    assert set(m.point_data) == {"H1", "status"}


@pytest.mark.parametrize("content", [None, b"garbage\x00\x01\x02"])
def test_missing_or_corrupt_file(tmp_path, capsys, content):
    p = tmp_path / "m.off"
    if content is not None:
        p.write_bytes(content)
    assert main([str(p)]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "m.off" in err and "Traceback" not in err


def test_bad_output_extension_is_rejected_before_reading(sphere_file, tmp_path, capsys):
    out = tmp_path / "o.txt"
    assert main([str(sphere_file), "--scheme", "G2", "--out", str(out)]) == 2  # a usage error
    cap = capsys.readouterr()
    assert f"argument --out: {out}: unsupported output format '.txt'; use .ply or .csv" in cap.err
    assert cap.out == "" and not out.exists()  # nothing was computed or printed
    # the mesh is not even opened: a missing mesh is not what gets reported
    assert main([str(tmp_path / "missing.obj"), "--out", str(tmp_path / "values")]) == 2
    err = capsys.readouterr().err
    assert "unsupported output format '(none)'" in err and "no such file" not in err


@pytest.mark.parametrize("out", ["v.csv", "V.PLY"])
def test_supported_output_extensions_pass_the_check(sphere_file, tmp_path, capsys, out):
    assert main([str(sphere_file), "--scheme", "G2", "--out", str(tmp_path / out)]) == 0
    assert (tmp_path / out).exists()


def test_mesh_validation_errors_name_the_file(tmp_path, capsys):
    p = tmp_path / "rep.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 4\n")
    assert main([str(p), "--scheme", "G2"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"curvature: error: {p}: faces: face 1 = [1, 3, 3] repeats a vertex")
    assert len(err.strip().splitlines()) == 1


def test_polygon_cells_are_reported_and_used(tmp_path, capsys):
    t = 2 * np.pi * np.arange(5) / 5
    v = np.vstack([np.column_stack([np.cos(t), np.sin(t), np.zeros(5)]), [[0.0, 0.0, 1.0]]])
    p = tmp_path / "pyramid.obj"
    p.write_text("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in v)
                 + "".join(f"f {k + 1} {(k + 1) % 5 + 1} 6\n" for k in range(5)) + "f 5 4 3 2 1\n")
    assert main([str(p), "--scheme", "G2"]) == 0
    cap = capsys.readouterr()
    assert f"curvature: warning: {p}: fan-triangulated 1 polygon cell (1 with 5 vertices) into 3 triangles" in cap.err
    assert "6 vertices, 8 faces" in cap.out and "undefined: 0" in cap.out  # closed: the base is not dropped


def test_unknown_scheme_is_usage_error(sphere_file, capsys):
    assert main([str(sphere_file), "--scheme", "G9"]) == 2
    assert "invalid choice" in capsys.readouterr().err


def test_orientation_error_and_fix(tmp_path, capsys):
    v, f = icosphere(1)
    g = f.copy()
    g[5] = g[5, [0, 2, 1]]
    p = tmp_path / "bad.obj"
    meshio.write(p, meshio.Mesh(v, [("triangle", g)]))
    assert main([str(p), "--scheme", "G2"]) == 1
    err = capsys.readouterr().err
    assert "inconsistently oriented" in err and len(err.strip().splitlines()) == 1
    assert err.startswith(f"curvature: error: {p}: ")
    assert main([str(p), "--scheme", "G2", "--fix-orientation"]) == 0
    err = capsys.readouterr().err
    assert "flipped 1 of 80 faces" in err and err.startswith(f"curvature: warning: {p}: ")


def test_module_entry_point_no_traceback(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "curvature.cli", str(tmp_path / "missing.stl")], capture_output=True, text=True
    )
    assert r.returncode == 1
    assert "Traceback" not in r.stderr and "missing.stl: no such file" in r.stderr


def test_g5_numbering_note_in_help_and_summary(sphere_file, capsys):
    assert main(["--help"]) == 0
    assert "G5 depends on the vertex numbering" in " ".join(capsys.readouterr().out.split())
    assert main([str(sphere_file), "--scheme", "G5"]) == 0
    assert capsys.readouterr().out.rstrip().splitlines()[-1] == (
        "note: G5 depends on the vertex numbering: each one-ring starts at its smallest-index neighbour."
    )
    assert main([str(sphere_file), "--scheme", "G2"]) == 0
    assert "G5 depends" not in capsys.readouterr().out


def test_g5_really_depends_on_the_numbering(tmp_path):
    """What the note says: renumbering the vertices moves G5 (not G2)."""
    from curvature.generate import random_sphere
    from curvature.io import read_mesh

    v, f = random_sphere(200, 3)
    perm = np.random.default_rng(0).permutation(len(v))  # new index of old vertex i: inv[i]
    inv = np.argsort(perm)
    paths = []
    for name, (vv, ff) in {"a.obj": (v, f), "b.obj": (v[perm], inv[f])}.items():
        meshio.write(tmp_path / name, meshio.Mesh(vv, [("triangle", ff)]))
        assert main([str(tmp_path / name), "--scheme", "G2", "G5", "--out", str(tmp_path / (name + ".csv"))]) == 0
        paths.append(tmp_path / (name + ".csv"))
    a, b = (np.genfromtxt(p, delimiter=",", names=True) for p in paths)
    np.testing.assert_allclose(b["G2"][inv], a["G2"], rtol=1e-12)
    assert np.max(np.abs(b["G5"][inv] - a["G5"])) > 1e-3


def test_cli_speaks_in_options_and_checks_plot_early(tmp_path, capsys):
    from curvature.cli import main

    p = tmp_path / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
    assert main([str(p)]) == 1
    err = capsys.readouterr().err
    assert "--fix-orientation" in err and "fix_orientation=True" not in err and "numbered from 0" in err
    assert main([str(p), "--fix-orientation", "--plot", str(tmp_path / "p")]) == 2
    assert "ending in .png" in capsys.readouterr().err
    assert main([str(p), "--out", str(tmp_path / "nodir" / "x.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
