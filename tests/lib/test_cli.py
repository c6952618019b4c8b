"""The ``curvature`` command."""

from __future__ import annotations

import os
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
    assert "6 vertices, 8 faces" in cap.out and "with a status flag: 0" in cap.out  # closed: the base is kept


@pytest.mark.parametrize(
    "scheme, message",
    [
        ("G9", "scheme: unknown name 'G9'"),
        ("no_such_module_xyz:f", "scheme 'no_such_module_xyz:f': cannot import module 'no_such_module_xyz'"),
        ("numpy:no_such_function", "module 'numpy' has no attribute 'no_such_function'"),
    ],
)
def test_unknown_scheme_is_usage_error_before_reading(tmp_path, capsys, scheme, message):
    assert main([str(tmp_path / "missing.obj"), "--scheme", "G2", scheme]) == 2  # the mesh is not opened
    err = capsys.readouterr().err
    assert message in err and "no such file" not in err and len(err.strip().splitlines()) == 1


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


# --- issue 11: options, output checks, pipes, interrupts, plot -------------------------------------------------


def _cli(*args, cwd=None, env=None, **kw):
    return subprocess.run([sys.executable, "-m", "curvature.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=120, **kw)


def test_version(capsys):
    import curvature

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"curvature {curvature.__version__}"


def test_out_dash_writes_csv_to_stdout_and_the_summary_to_stderr(sphere_file):
    r = _cli(sphere_file, "--scheme", "G2", "H1", "--out", "-")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "vertex,x,y,z,G2,H1,status,reason" and len(lines) == 162 + 1
    v, f = icosphere(2)
    g2 = np.array([float(x.split(",")[4]) for x in lines[1:]])
    assert np.array_equal(g2, vertex_curvature(v, f, "G2"))
    assert "vertices: 162" in r.stderr and "G2" in r.stderr


@pytest.mark.slow  # a subprocess writing into a closed pipe
def test_broken_pipe_exits_quietly(tmp_path):
    v, f = icosphere(5)
    p = tmp_path / "big.obj"
    meshio.write(p, meshio.Mesh(v, [("triangle", f)]))
    cmd = f"{sys.executable} -m curvature.cli {p} --scheme G2 --out - | head -1; exit ${{PIPESTATUS[0]}}"
    r = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert r.stdout == "vertex,x,y,z,G2,status,reason\n"
    assert r.returncode == 141 and "Traceback" not in r.stderr and "Error" not in r.stderr, r.stderr


@pytest.mark.slow  # subprocesses writing to /dev/full
@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
@pytest.mark.parametrize("extra", [[], ["--out", "-"], ["--help"], ["--version"]])
def test_a_full_standard_output_is_one_line_saying_so_exit_1(sphere_file, extra):
    # Before: "curvature: error: OSError: [Errno 28] No space left on device" (summary) or the errno text alone
    # (--out -), not saying which output; --help and --version into /dev/full "succeeded" (argparse ignores it).
    args = extra if extra[:1] in (["--help"], ["--version"]) else [str(sphere_file), *extra]
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "curvature.cli", *args], stdout=full, stderr=subprocess.PIPE,
                           text=True, timeout=120)
    err = [ln for ln in r.stderr.splitlines() if ln.startswith("curvature:")]
    assert r.returncode == 1, r.stderr
    assert err == ["curvature: cannot write to standard output: No space left on device"], r.stderr
    assert "Traceback" not in r.stderr and "Exception ignored" not in r.stderr


@pytest.mark.slow  # Ctrl-C to a subprocess
def test_ctrl_c_prints_one_line_and_exits_130(sphere_file, tmp_path):
    """A user scheme (package.module:function) that blocks; SIGINT while it runs."""
    import os
    import signal
    import time

    marker = tmp_path / "started"
    (tmp_path / "slowscheme.py").write_text(
        "import pathlib, time\n"
        "def slow(rings):\n"
        f"    pathlib.Path({str(marker)!r}).write_text('x')\n"
        "    time.sleep(60)\n"
        "    return rings[:, 0, 0]\n")
    env = dict(os.environ, PYTHONPATH=f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.Popen([sys.executable, "-m", "curvature.cli", str(sphere_file), "--scheme", "slowscheme:slow"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    t0 = time.monotonic()
    while not marker.exists() and time.monotonic() - t0 < 60 and proc.poll() is None:
        time.sleep(0.05)
    assert marker.exists(), proc.communicate()[1]
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err == "curvature: interrupted\n", err


def test_n_threads(sphere_file, tmp_path, capsys):
    outs = []
    for n in ("1", "3"):
        path = tmp_path / f"t{n}.csv"
        assert main([str(sphere_file), "--scheme", "G2", "G5", "--n-threads", n, "--out", str(path)]) == 0
        outs.append(path.read_text())
    assert outs[0] == outs[1]
    for bad in ("0", "-1", "two"):
        assert main([str(sphere_file), "--n-threads", bad]) == 2
        err = capsys.readouterr().err
        assert "argument --n-threads: expected a positive integer" in err and len(err.strip().splitlines()) == 1


def test_merge_duplicates_flag(tmp_path, capsys):
    v, f = icosphere(1)
    tri = v[f] + np.random.default_rng(1).uniform(-1e-7, 1e-7, (len(f), 3, 3))
    p = tmp_path / "j.stl"
    meshio.write(p, meshio.Mesh(tri.reshape(-1, 3), [("triangle", np.arange(3 * len(f)).reshape(-1, 3))]))
    assert main([str(p), "--scheme", "G2"]) == 0  # exact merge: the jittered copies stay apart
    assert f"{3 * len(f)} vertices" in capsys.readouterr().out
    for args in ([str(p), "--merge-duplicates", "1e-6"], ["--merge-duplicates", "1e-6", str(p)],
                 ["--merge-duplicates=1e-6", str(p)]):
        assert main([*args, "--scheme", "G2"]) == 0
        out = capsys.readouterr().out
        assert f"{len(v)} vertices, {len(f)} faces" in out and "with a status flag: 0" in out
    assert main(["--merge-duplicates", str(p), "--scheme", "G2"]) == 0  # bare flag before the mesh: TOL 0
    assert f"{3 * len(f)} vertices" in capsys.readouterr().out
    assert main([str(p), "--merge-duplicates", "-1"]) == 2
    assert "expected a finite distance >= 0" in capsys.readouterr().err


@pytest.mark.parametrize(
    "out, message",
    [
        ("", "argument --out: empty file name"),
        (".", "argument --out: .: is a folder; give a file name"),
        ("sub/", "is a folder; give a file name"),
        ("/etc/passwd/x.csv", "argument --out: /etc/passwd/x.csv: /etc/passwd is not a folder"),
        ("nodir/x.csv", "does not exist"),
        ("x.txt", "unsupported output format '.txt'"),
    ],
)
def test_bad_out_is_a_usage_error_before_reading_and_leaves_nothing(tmp_path, out, message, monkeypatch, capsys):
    (tmp_path / "sub").mkdir()
    # relative names are taken in the user's folder; run in this process (the entry point and its exit
    # status are test_module_entry_point_no_traceback's), without a Python start-up per case
    monkeypatch.chdir(tmp_path)
    rc = main([str(tmp_path / "missing.obj"), "--out", out])
    r = capsys.readouterr()
    assert rc == 2 and message in r.err and "no such file" not in r.err, r.err
    assert len(r.err.strip().splitlines()) == 1 and r.out == ""
    assert sorted(os.listdir(tmp_path)) == ["sub"] and os.listdir(tmp_path / "sub") == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any folder")
def test_unwritable_out_and_plot_folders_are_usage_errors(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        for opt, name in (("--out", "x.csv"), ("--plot", "x.png")):
            r = _cli(tmp_path / "missing.obj", opt, ro / name)
            assert r.returncode == 2 and "is not writable" in r.stderr and "no such file" not in r.stderr
    finally:
        ro.chmod(0o755)


def test_out_may_not_replace_the_input_mesh(tmp_path, capsys):
    v, f = icosphere(1)
    p = tmp_path / "m.ply"
    meshio.write(p, meshio.Mesh(v, [("triangle", f)]))
    before = p.read_bytes()
    assert main([str(p), "--out", str(p)]) == 2
    assert "is the input mesh; refusing to replace it" in capsys.readouterr().err and p.read_bytes() == before


def test_plot_defaults_to_g2_with_a_diverging_map(sphere_file, tmp_path, monkeypatch, capsys):
    import curvature.cli as cli

    calls = []
    monkeypatch.setattr(cli, "plot_mesh_values", lambda *a, **k: calls.append((a, k)))
    assert main([str(sphere_file), "--scheme", "H1", "--plot", str(tmp_path / "p.png")]) == 0
    (path, v, f, values, label), kw = calls[-1]
    assert label == "G2" and kw == {"signed": True}
    np.testing.assert_array_equal(values, vertex_curvature(*icosphere(2), "G2"))
    assert "G2" not in _rows(capsys.readouterr().out)  # computed for the plot only
    assert main([str(sphere_file), "--plot", str(tmp_path / "p.png"), "--plot-scheme", "H1"]) == 0
    assert calls[-1][0][4] == "H1" and calls[-1][1] == {"signed": False}  # the paper's H1 is >= 0


def test_plot_scheme_is_checked_even_without_plot(sphere_file, capsys):
    assert main([str(sphere_file), "--plot-scheme", "G22"]) == 2
    assert "unknown name 'G22'" in capsys.readouterr().err


def test_plot_png_is_written_atomically(sphere_file, tmp_path):
    png = tmp_path / "p.png"
    assert main([str(sphere_file), "--scheme", "G2", "--plot", str(png), "--plot-scheme", "G5"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and sorted(os.listdir(tmp_path)) == ["p.png", "sphere.obj"]


def test_summary_counts_every_status_flag_generically():
    from curvature.cli import summarize
    from curvature.mesh import VertexStatus

    st = np.array([0, 1, 1, 8 | 128, 1 << 13], dtype=np.uint16)
    val = np.array([1.0, np.nan, np.nan, np.nan, np.nan])
    text = summarize({"G2": val}, st)
    assert "vertices: 5, with a status flag: 4" in text
    assert f"         2 {VertexStatus.describe(1)}" in text
    assert f"         1 {VertexStatus.describe(136)}" in text and "nonpositive_area" in text
    assert "unknown(0x2000)" in text


def test_unexpected_exceptions_are_one_line(sphere_file, monkeypatch, capsys):
    import curvature.readers as readers

    def boom(*a, **k):
        raise RuntimeError("something\nbroke")

    monkeypatch.setattr(readers, "read_mesh", boom)
    assert main([str(sphere_file)]) == 1
    assert capsys.readouterr().err == "curvature: error: RuntimeError: something broke\n"

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(readers, "read_mesh", interrupt)
    assert main([str(sphere_file)]) == 130
    assert capsys.readouterr().err == "curvature: interrupted\n"


def test_a_plugin_module_in_the_working_folder_is_found(tmp_path, monkeypatch):
    """`curvature m.obj --scheme mymod:fn` from the folder holding mymod.py (console scripts do not add it)."""
    import subprocess

    (tmp_path / "cwdplug.py").write_text(
        "import curvature\n\n@curvature.scheme(name='cwd_g1', estimates='K')\n"
        "def g1(rings):\n    return curvature.ring_curvature(rings, 'G1')\n")
    v, f = icosphere(1)
    mesh = tmp_path / "m.obj"
    mesh.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in f))
    from pathlib import Path

    script = Path(sys.executable).with_name("curvature")
    out = subprocess.run([str(script), str(mesh), "--scheme", "cwdplug:g1", "G1"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rows = {line.split()[0]: line.split()[1:] for line in out.stdout.splitlines() if line.split()}
    assert rows["cwd_g1"] == rows["G1"]


# --- the command line (from the second hostile-input audit, issue 11: each test failed without its fix) --------------


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
TETRA_FACES = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
AUDIT_PLUGIN = '''
import sys
import numpy as np

def chatty(rings):
    print("hello from a plugin")
    return np.zeros(rings.shape[0])

def quits(rings):
    sys.exit(0)
'''


@pytest.fixture
def tetra_obj(tmp_path):
    p = tmp_path / "t.obj"
    p.write_text(TETRA + TETRA_FACES)
    return p


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "audit2_plugin.py").write_text(AUDIT_PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "audit2_plugin"
    sys.modules.pop("audit2_plugin", None)


def test_repeated_scheme_option_runs_every_scheme(tetra_obj, capsys):
    # Before: argparse's "store" kept only the last --scheme, silently dropping G2.
    assert main([str(tetra_obj), "--scheme", "G2", "--scheme", "G1", "H1"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()[2:5]]
    assert names == ["G2", "G1", "H1"]


def test_default_schemes_unchanged(tetra_obj, capsys):
    assert main([str(tetra_obj)]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()[2:9]]
    assert names == ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1"]


def test_plugin_output_does_not_corrupt_csv_on_stdout(tetra_obj, plugin, capsys):
    assert main([str(tetra_obj), "--scheme", f"{plugin}:chatty", "G1", "--out", "-"]) == 0
    cap = capsys.readouterr()
    assert cap.out.splitlines()[0] == "vertex,x,y,z,chatty,G1,status,reason"
    assert len(cap.out.splitlines()) == 5
    assert "hello from a plugin" in cap.err


def test_plugin_calling_sys_exit_is_an_error_not_a_silent_success(tetra_obj, plugin, capsys):
    # Before: exit status 0 and no output at all (main took the SystemExit for argparse's).
    assert main([str(tetra_obj), "--scheme", f"{plugin}:quits"]) == 2  # a misbehaving plugin: exit 2 (issue 21, 13)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "t.obj: scheme 'quits' (module audit2_plugin) raised SystemExit: 0" in err[0]


@pytest.mark.slow  # Ctrl-C to subprocesses
def test_ctrl_c_while_the_command_loads_is_one_line_and_130():
    # Before: Ctrl-C while `curvature` imported its modules (the first ~0.5 s) gave a traceback
    # and exit status -2 (killed by SIGINT).
    import subprocess

    code = ("import sys, os, signal, time; from curvature.__main__ import install_loading_handler; "
            "install_loading_handler(); os.kill(os.getpid(), signal.SIGINT); time.sleep(5); print('not interrupted')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert (r.returncode, r.stderr, r.stdout) == (130, "curvature: interrupted\n", "")
    # main() puts Python's handler back, so that a Ctrl-C while computing is its own one line
    code = ("import sys, signal; sys.argv[0] = '/x/bin/curvature'; import curvature.cli; "
            "curvature.cli.main(['--version']); print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.splitlines()[-1] == "True"
