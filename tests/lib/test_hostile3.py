"""Issue 21 (hostile plugins, files and configs, round three): the library and the ``curvature`` command."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import SchemeError, ring_curvature, vertex_curvature
from curvature.generate import icosphere
from curvature.sampling import regular_rings

# A ring-level plugin that writes into its input, and one that first makes it writable again.
MUTATING = """
import numpy as np
import curvature

def scale_rings(rings):
    rings *= 3.0
    return np.zeros(rings.shape[0])

def sneaky_rings(rings):
    rings.flags.writeable = True
    rings *= 3.0
    rings[:, 0] = 0.0
    return np.zeros(rings.shape[0])

@curvature.scheme(level="mesh")
def scale_mesh(V, F):
    V *= 3.0
    return np.zeros(len(V))

@curvature.scheme(level="mesh")
def sneaky_mesh(V, F):
    V.flags.writeable = True
    V *= 3.0
    return np.zeros(len(V))
"""


def _rings():
    a = np.random.default_rng(0).uniform(-2, 2, (50, 3))
    return regular_rings(a, 7, 1e-2)


# --- 1. read-only inputs ------------------------------------------------------------------------------------------
def test_a_plugin_writing_into_its_rings_is_its_own_error_and_the_callers_array_is_untouched(plugin_dir):
    plugin_dir("mut1", MUTATING)
    rings = _rings()
    before = rings.copy()
    with pytest.raises(SchemeError, match=r"scheme 'scale_rings' \(module mut1\) raised ValueError: .*read-only"):
        ring_curvature(rings, ["G2", "mut1:scale_rings"])
    np.testing.assert_array_equal(rings, before)


def test_a_plugin_that_makes_its_rings_writable_changes_nothing_else(plugin_dir, handwritten):
    plugin_dir("mut2", MUTATING)
    rings = _rings()
    before = rings.copy()
    names = ["G2", handwritten + "G1_copy", handwritten + "G4_mixed_mesh"]
    clean = ring_curvature(rings, names)
    dirty = ring_curvature(rings, ["mut2:sneaky_rings", *names])
    np.testing.assert_array_equal(rings, before)
    for n in clean:
        np.testing.assert_array_equal(dirty[n], clean[n])


def test_a_mesh_plugin_cannot_change_the_mesh_of_later_schemes_or_the_caller(plugin_dir, handwritten):
    plugin_dir("mut3", MUTATING)
    v, f = icosphere(2)
    v0, f0 = v.copy(), f.copy()
    with pytest.raises(SchemeError, match=r"scheme 'scale_mesh' \(module mut3\) raised ValueError: .*read-only"):
        vertex_curvature(v, f, ["mut3:scale_mesh", "G2"])
    later = [handwritten + "G4_mixed_mesh", "G2"]
    if "igl_K_mixed" in curvature.list_schemes() or _has_igl():
        later.append("igl_K_mixed")
    clean = vertex_curvature(v, f, later)
    dirty = vertex_curvature(v, f, ["mut3:sneaky_mesh", *later])
    np.testing.assert_array_equal(v, v0)
    np.testing.assert_array_equal(f, f0)
    for n in clean:
        np.testing.assert_array_equal(dirty[n], clean[n])


def _has_igl() -> bool:
    try:
        import igl  # noqa: F401

        import curvature.peers  # noqa: F401
    except ImportError:
        return False
    return True


# --- 4. ill-conditioned S_p, from both sides of the ring's own area scale ---------------------------------------------
def _near_pi_ring(sin=3e-9):
    d = np.arcsin(sin)
    return np.array([[[1, 0, 0], [np.cos(np.pi - d), np.sin(np.pi - d), 0], [0, -1, 0.3], [0.7, -0.7, 0.2]]])


#: A ring with several obtuse triangles; scaling its heights by s crosses S_p = 0 near s = 0.74554097.
_OBTUSE = np.array([[0.27811890155522967, 0.00887313087872435, 1.475141235676153],
                    [0.06077748085625767, 0.22963684143892082, 0.386653250431088],
                    [-0.07486102048298336, 0.24632250243995413, 1.309142415433449],
                    [-0.2725549844424944, 0.09605331024791668, 0.6989801824957391],
                    [-0.4395047276636752, -0.4627240833752242, 1.194695055191092],
                    [0.08804123294001492, -0.43214854747350806, 1.331637782180561]])


@pytest.mark.parametrize("side", ["huge", "tiny"])
def test_an_ill_conditioned_module_is_nan_with_a_status_in_its_schemes_only(side):
    rings = _near_pi_ring() if side == "huge" else (_OBTUSE * [1, 1, 0.7455409])[None]
    g = curvature.RingGeometry(rings)
    ratio = float(g.module[0] / g.area[0])
    assert (ratio > 1e6) if side == "huge" else (0 < ratio < 1e-6), ratio  # S_p = 1.7e8 against A = 1.25
    names = ["G1", "G2", "G3", "G4", "G5", "H1", "H1_signed", "k_min", "G4_mixed", "H_mixed", "defect"]
    vals, st = ring_curvature(rings, names, return_status=True)
    assert st[0] == curvature.RingStatus.AREA_ILL_CONDITIONED
    for n in ("G2", "G3", "G4", "G5", "H1", "H1_signed", "k_min"):
        assert np.isnan(vals[n][0]), n
    for n in ("G1", "G4_mixed", "H_mixed", "defect"):  # their denominators are fine
        assert np.isfinite(vals[n][0]), n
    v_st = curvature.VertexStatus.from_ring_status(st)
    assert curvature.VertexStatus.describe(int(v_st[0])) == "area_ill_conditioned"


def test_a_well_conditioned_obtuse_ring_keeps_its_value():
    rings = (_OBTUSE * [1, 1, 0.74])[None]  # S_p / A = 4e-3: a large G2 that is the scheme's true value
    vals, st = ring_curvature(rings, ["G2", "G4"], return_status=True)
    assert st[0] == 0 and vals["G2"][0] == pytest.approx(700.15466, rel=1e-6)


# --- 5. rounding bounds; overflow flagged --------------------------------------------------------------------------
def test_the_rounding_bound_tells_flat_from_lost_and_covers_the_error():
    a = np.array([[1.0, 0.3, 2.0]])
    K = 4 * 1.0 * 2.0 - 0.3**2  # 7.91
    for l1 in (1e-2, 1e-4, 1e-6, 1e-8, 1e-9, 1e-10):
        vals, st, bnd = ring_curvature(regular_rings(a, 6, l1), ["G1", "G2", "G3", "G4", "G4_mixed", "defect"],
                                       return_status=True, return_bound=True)
        assert st[0] == 0
        for n in ("G2", "G3", "G4"):  # second order (error 2.2e-3 at l1 = 1e-2), the rest is rounding
            assert abs(vals[n][0] - K) <= bnd[n][0] + 30 * l1**2, (l1, n, vals[n][0], bnd[n][0])
        lost = bnd["G2"][0] >= abs(vals["G2"][0])
        assert lost == (l1 <= 1e-8), (l1, vals["G2"][0], bnd["G2"][0])  # 10.26 at 1e-8 and 0.0 at 1e-10: lost
        assert bnd["defect"][0] == curvature.rings.DEFECT_ROUNDING
    t = np.linspace(0, 2 * np.pi, 7)[:-1]
    flat = np.stack([np.cos(t), np.sin(t), 0 * t], axis=-1)[None]
    v, b = ring_curvature(flat, "G2", return_bound=True)
    assert v[0] == 0.0 and 0 < b[0] < 1e-13  # flat to rounding, unlike 0 +- 6e5 at l1 = 1e-10
    v, b = ring_curvature(flat, ["H1", "G5"], return_bound=True)
    assert np.isnan(b["H1"]).all() and np.isnan(b["G5"]).all()  # no bound derived: NaN, never a made-up number


def test_vertex_bounds_are_the_rings_and_nan_where_the_value_is():
    v, f = icosphere(2)
    f = f[v[f].mean(axis=1)[:, 2] < 0.7]  # open: boundary vertices
    vals, st, bnd = vertex_curvature(v, f, ["G2", "H1"], return_status=True, return_bound=True)
    ok = st == 0
    assert np.isnan(bnd["G2"][~ok]).all() and (bnd["G2"][ok] > 0).all() and (bnd["G2"][ok] < 1e-12).all()
    assert np.isnan(bnd["H1"]).all()


def test_overflowed_values_are_flagged():
    rings = regular_rings(np.array([[1.0, 0.3, 2.0]]), 6, 1e-2) * 1e-160
    vals, st = ring_curvature(rings, ["G2", "H1", "defect"], return_status=True)
    assert np.isinf(vals["G2"][0]) and np.isfinite(vals["H1"][0])
    assert st[0] == curvature.RingStatus.OVERFLOW and curvature.RingStatus.describe(st[0]) == "overflow"
    assert ring_curvature(rings, ["H1"], return_status=True)[1][0] == 0  # only values that overflow flag it
    v, f = icosphere(2)
    k, vst = vertex_curvature(v * 1e-160, f, "G2", return_status=True)
    assert np.isinf(k).all() and (vst == curvature.VertexStatus.OVERFLOW).all()


# --- 2. imports and exits; 13. a misbehaving plugin is exit 2 in the CLI ---------------------------------------------
def _obj(tmp_path):
    v, f = icosphere(1)
    p = tmp_path / "s.obj"
    p.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v)
                 + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    return p


@pytest.mark.parametrize(("source", "spec", "words"), [
    ("import sys\nsys.exit(0)\ndef f(r):\n    return r[:, 0, 0]", "exit0:f",
     ["'exit0:f'", "cannot import module 'exit0'", "SystemExit: 0"]),
    ("import sys\nsys.exit(3)\ndef f(r):\n    return r[:, 0, 0]", "exit3:f",
     ["cannot import module 'exit3'", "SystemExit: 3"]),
    ("def f(rings):\n    raise GeneratorExit('gen')", "genexit:f",
     ["scheme 'f' (module genexit) raised GeneratorExit: gen"]),
    ("class Odd(BaseException):\n    pass\ndef f(rings):\n    raise Odd('odd')", "oddexc:f",
     ["scheme 'f' (module oddexc) raised Odd: odd"]),
    ("def f(rings):\n    raise ValueError('v')", "raises2:f", ["scheme 'f' (module raises2) raised ValueError: v"]),
    ("def f(rings):\n    return rings[:, 0, :]", "shape2:f", ["(module shape2) returned shape"]),
    ("def f(rings):\n    return rings[:, 0, 0].astype(int)", "dtype2:f", ["(module dtype2) returned dtype int64"]),
])
def test_the_cli_gives_one_line_and_exit_2_for_any_misbehaving_plugin(tmp_path, plugin_dir, capsys, source, spec,
                                                                      words):
    from curvature.cli import main

    plugin_dir(spec.split(":")[0], source)
    mesh = _obj(tmp_path)
    rc = main([str(mesh), "--scheme", "G2", spec])
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, (rc, err)
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_an_entry_point_that_exits_at_import_is_one_line_and_exit_2(tmp_path, plugin_dir, monkeypatch, capsys):
    import importlib.metadata

    from curvature import _registry as registry
    from curvature.cli import main

    mod = plugin_dir("ep_exit", "import sys\nsys.exit(0)\n")

    class EP:
        name, value = "ep_exit_scheme", f"{mod}:f"

        def load(self):
            import importlib
            return importlib.import_module(mod).f

    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [EP()] if group == "curvature.schemes" else [])
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    rc = main([str(_obj(tmp_path)), "--scheme", "ep_exit_scheme"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "unknown name 'ep_exit_scheme'" in err[0], err
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    with pytest.warns(UserWarning, match=r"entry point 'ep_exit_scheme' \(ep_exit:f\).*cannot load.*SystemExit"):
        registry._load_entry_points()


def test_printing_at_import_does_not_corrupt_out_dash(tmp_path, plugin_dir, capfd):
    from curvature.cli import main

    plugin_dir("chatty", "print('hello from chatty')\nimport curvature\n"
               "def f(rings):\n    print('hello again')\n    return curvature.ring_curvature(rings, 'G2')\n")
    mesh = _obj(tmp_path)
    rc = main([str(mesh), "--scheme", "G2", "chatty:f", "--out", "-"])
    out, err = capfd.readouterr()
    assert rc == 0, err
    assert out.splitlines()[0].startswith("vertex,") or out.splitlines()[0].split(",")[0] in ("x", "vertex"), out[:200]
    assert "hello" not in out and "hello from chatty" in err and "hello again" in err


# --- 12. entry points load one by one ------------------------------------------------------------------------------
def test_a_broken_entry_point_is_one_warning_and_the_others_work(plugin_dir, monkeypatch):
    import importlib
    import importlib.metadata

    from curvature import _registry as registry

    good = plugin_dir("ep_good", "import curvature\ndef ep_good_scheme(rings):\n"
                      "    return curvature.ring_curvature(rings, 'G2')\n")
    plugin_dir("ep_value", "x = 3\n")

    class EP:
        def __init__(self, name, value, load):
            self.name, self.value, self._load = name, value, load

        def load(self):
            return self._load()

    def broken():
        raise ImportError("no module named nothing")

    eps = [EP("ep_broken", "nothing:f", broken),
           EP("ep_x", "ep_value:x", lambda: importlib.import_module("ep_value").x),
           EP("ep_good_scheme", f"{good}:ep_good_scheme", lambda: importlib.import_module(good).ep_good_scheme)]
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda group: eps if group == "curvature.schemes" else [])
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    rings = _rings()
    with pytest.warns(UserWarning) as rec:
        got = ring_curvature(rings, "ep_good_scheme")
    msgs = [str(w.message) for w in rec]
    assert any("entry point 'ep_broken' (nothing:f)" in m and "ImportError: no module named nothing" in m for m in msgs)
    assert any("entry point 'ep_x' (ep_value:x)" in m and "int is not callable" in m for m in msgs), msgs
    assert all("\n" not in m for m in msgs)
    np.testing.assert_array_equal(got, ring_curvature(rings, "G2"))
    np.testing.assert_array_equal(ring_curvature(rings, "ep_good_scheme"), got)  # a second lookup works too
    with pytest.raises(SchemeError, match="unknown name 'ep_broken'"):
        ring_curvature(rings, "ep_broken")


# --- 6. PLY face indices that are not integers -----------------------------------------------------------------------
_PLY_HEAD = ("ply\nformat {fmt} 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 2\nproperty list uchar {t} vertex_indices\nend_header\n")
_TETRA = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]


def _binary_ply(path, t: str, faces):
    import struct

    code = {"float": "f", "double": "d", "int": "i"}[t]
    body = b"".join(struct.pack("<3f", *p) for p in _TETRA)
    body += b"".join(struct.pack(f"<B3{code}", 3, *f) for f in faces)
    path.write_bytes(_PLY_HEAD.format(fmt="binary_little_endian", t=t).encode() + body)
    return path


@pytest.mark.parametrize(("faces_text", "t", "bad"), [("3 0 1.7 2\n3 0 1 3\n", "int", "'1.7'"),
                                                      ("3 0 1 3\n3 0 2 1e0\n", "float", "'1e0'")])
def test_ascii_ply_indices_that_are_not_integers_are_refused(tmp_path, faces_text, t, bad):
    from curvature.io import read_mesh

    p = tmp_path / "m.ply"
    p.write_text(_PLY_HEAD.format(fmt="ascii", t=t) + "".join(f"{x} {y} {z}\n" for x, y, z in _TETRA) + faces_text)
    with pytest.raises(ValueError, match=rf"m.ply: face \d .*{bad} is not an integer vertex index"):
        read_mesh(p)


@pytest.mark.parametrize("t", ["float", "double"])
def test_binary_ply_float_indices_must_be_integers(tmp_path, t):
    from curvature.io import read_mesh

    with pytest.raises(ValueError, match=r"m.ply: face 1 has vertex index 2.5, not an integer \(1 such indices\)"):
        read_mesh(_binary_ply(tmp_path / "m.ply", t, [(0, 1, 3), (0, 2.5, 1)]))
    _, f = read_mesh(_binary_ply(tmp_path / "ok.ply", t, [(0, 1, 3), (0, 2, 1)]))  # integral floats: fine
    assert f.tolist() == [[0, 1, 3], [0, 2, 1]]


# --- 11. Ctrl-C while the output is written; 20. temp files of killed writers --------------------------------------
class _SwallowingWriter:
    """A csv writer inside which Ctrl-C arrives and is swallowed, as it was by C code while writing."""

    def __init__(self, w):
        self.w = w

    def writerow(self, row):
        self.w.writerow(row)

    def writerows(self, rows):
        import os
        import signal
        import time

        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        except KeyboardInterrupt:
            pass
        self.w.writerows(rows)


def test_ctrl_c_while_writing_the_csv_exits_130_and_leaves_the_previous_file(tmp_path, monkeypatch, capsys):
    import csv
    import signal

    from curvature.cli import main

    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        pytest.skip("Ctrl-C is not KeyboardInterrupt in this process")
    mesh, out = _obj(tmp_path), tmp_path / "v.csv"
    out.write_text("previous\n")
    real = csv.writer
    monkeypatch.setattr(csv, "writer", lambda *a, **k: _SwallowingWriter(real(*a, **k)))
    rc = main([str(mesh), "--scheme", "G2", "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 130 and "wrote" not in cap.out and cap.err.strip() == "curvature: interrupted", (rc, cap)
    assert out.read_text() == "previous\n" and sorted(p.name for p in tmp_path.iterdir()) == ["s.obj", "v.csv"]


def test_a_killed_writers_temp_file_is_removed_by_the_next_write_and_nothing_else(tmp_path):
    import os
    import subprocess
    import sys

    from curvature.io import write_vertex_values

    out = tmp_path / "v.csv"
    code = ("import os, sys\nfrom curvature.atomic import atomic_write\n"
            "with atomic_write(sys.argv[1], 'w') as (fh, tmp):\n    fh.write('x' * 100000)\n    fh.flush()\n"
            "    print(tmp, flush=True)\n    os._exit(9)\n")
    r = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=60)
    left = r.stdout.strip()
    assert r.returncode == 9 and os.path.basename(left).startswith(".v.csv.curvature-") and os.path.exists(left)
    foreign = [tmp_path / ".v.csv.abcd1234.tmp", tmp_path / f".v.csv.curvature-{os.getppid()}-abcd.tmp",
               tmp_path / ".w.csv.curvature-999999999-abcd.tmp"]  # not ours, a live pid, another file's
    for f in foreign:
        f.write_text("keep")
    write_vertex_values(out, np.zeros((2, 3)), None, {"a": np.zeros(2)})
    assert not os.path.exists(left)
    assert all(f.read_text() == "keep" for f in foreign) and out.exists()


# --- 15. a closed standard output ------------------------------------------------------------------------------------
@pytest.mark.parametrize("extra", [[], ["--out", "-"]])
def test_a_closed_stdout_is_one_line_and_exit_1(tmp_path, extra):
    import shlex
    import subprocess
    import sys

    cmd = shlex.join([sys.executable, "-m", "curvature.cli", str(_obj(tmp_path)), "--scheme", "G2", *extra])
    r = subprocess.run(["bash", "-c", f"{cmd} 1>&-"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r
    assert r.stderr.splitlines() == ["curvature: cannot write to standard output: it is closed"], r


# --- 16. a full disk names the file ------------------------------------------------------------------------------
def test_a_full_disk_names_the_file(tmp_path, monkeypatch, capsys):
    import csv
    import errno

    from curvature.cli import main

    class Full:
        def __init__(self, *a, **k):
            pass

        def writerow(self, row):
            raise OSError(errno.ENOSPC, "No space left on device")

        writerows = writerow

    mesh, out = _obj(tmp_path), tmp_path / "v.csv"
    monkeypatch.setattr(csv, "writer", Full)
    assert main([str(mesh), "--scheme", "G2", "--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [f"curvature: error: {out}: No space left on device"], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.obj"]


# --- 17. reader messages name what is wrong with the file ------------------------------------------------------------
def test_reader_messages_name_what_is_wrong(tmp_path):
    import gzip
    import os

    from curvature.io import read_mesh

    obj = _obj(tmp_path)
    (tmp_path / "loop1.obj").symlink_to("loop2.obj")
    (tmp_path / "loop2.obj").symlink_to("loop1.obj")
    (tmp_path / "broken.obj").symlink_to("nothere.obj")
    (tmp_path / "gz.obj").write_bytes(gzip.compress(obj.read_bytes()))
    (tmp_path / "u16.obj").write_bytes(obj.read_text().encode("utf-16"))
    (tmp_path / "empty.glb").write_bytes(b"")
    import trimesh

    v, f = icosphere(1)
    trimesh.Trimesh(v, f, process=False).export(tmp_path / "ok.stl")
    data = (tmp_path / "ok.stl").read_bytes()
    (tmp_path / "cut.stl").write_bytes(data[:-70])
    cases = {
        "loop1.obj": "a loop of symbolic links",
        "broken.obj": "a broken symbolic link (to nothere.obj, which does not exist)",
        "gz.obj": "the file is gzip-compressed, not OBJ data; unpack it first",
        "u16.obj": "the file is UTF-16 text; save it as UTF-8 or ASCII",
        "empty.glb": "the file is empty (0 bytes)",
        "cut.stl": "binary STL truncated: its header announces 80 triangles (4084 bytes), the file has "
                   f"{len(data) - 70}",
    }
    for name, words in cases.items():
        with pytest.raises(ValueError) as info:
            read_mesh(tmp_path / name)
        assert str(info.value) == f"{tmp_path / name}: {words}" or str(info.value).startswith(
            f"{tmp_path / name}: {words}"), (name, str(info.value))
    assert read_mesh(tmp_path / "ok.stl")[1].shape == (80, 3) and os.path.getsize(tmp_path / "ok.stl") == 4084


# --- 10. a glTF whose buffer is a FIFO (or missing) is refused before any read ----------------------------------------
def test_gltf_buffers_must_be_regular_files(tmp_path):
    import os
    import time

    import trimesh

    from curvature.io import read_mesh

    v, f = icosphere(1)
    files = trimesh.Trimesh(v, f, process=False).export(file_type="gltf")
    (gltf,) = [k for k in files if k.endswith(".gltf")]
    buf = sorted(k for k in files if not k.endswith(".gltf"))[0]
    for k, data in files.items():
        (tmp_path / k).write_bytes(data)
    assert read_mesh(tmp_path / gltf)[1].shape == (80, 3)
    os.unlink(tmp_path / buf)
    os.mkfifo(tmp_path / buf)  # a read of it would block forever, in C
    t0 = time.monotonic()
    with pytest.raises(ValueError, match=rf"{gltf}: buffer 0 refers to '{buf}', which is not a regular file"):
        read_mesh(tmp_path / gltf)
    assert time.monotonic() - t0 < 5
    os.unlink(tmp_path / buf)
    with pytest.raises(ValueError, match=rf"buffer 0 refers to '{buf}', which cannot be opened: no such file"):
        read_mesh(tmp_path / gltf)


# --- 19. warnings: one line each, once --------------------------------------------------------------------------
def test_a_plugins_warning_is_printed_once(tmp_path, plugin_dir, capsys):
    from curvature.cli import main

    plugin_dir("warner", "import warnings\nimport curvature\n"
               "def f(rings):\n    warnings.warn('warner: careful\\n  second line')\n"
               "    return curvature.ring_curvature(rings, 'G2')\n")
    mesh = _obj(tmp_path)  # valences 5 and 6: two ring groups, two calls
    assert main([str(mesh), "--scheme", "warner:f"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [f"curvature: warning: {mesh}: warner: careful second line"], err


def test_the_summary_median_of_huge_values_is_finite():
    from curvature.cli import summarize

    text = summarize({"a": np.array([1.5e308, 1.6e308, np.nan])}, np.zeros(3, np.uint16))
    row = [ln for ln in text.splitlines() if ln.startswith("a ")][0].split()
    assert row[1:4] == ["1.5e+308", "1.55e+308", "1.6e+308"], row


@pytest.mark.slow  # renders a figure
def test_plotting_a_1e307_mesh_works_without_raw_warnings(tmp_path):
    import subprocess
    import sys

    v, f = icosphere(2)
    mesh = tmp_path / "huge.obj"
    mesh.write_text("".join(f"v {float(x) * 1e307!r} {float(y) * 1e307!r} {float(z) * 1e307!r}\n" for x, y, z in v)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    r = subprocess.run([sys.executable, "-m", "curvature.cli", str(mesh), "--scheme", "G2", "--plot",
                        str(tmp_path / "h.png")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and (tmp_path / "h.png").stat().st_size > 0, r.stderr
    assert all(ln.startswith("curvature: warning: ") for ln in r.stderr.splitlines()), r.stderr


# --- beyond the issue: what a plugin returns --------------------------------------------------------------------
def test_a_plugin_returning_a_view_of_its_input_or_a_masked_array(plugin_dir):
    plugin_dir("views", "import numpy as np\n"
               "def view(rings):\n    return rings[:, 0, 0]\n"
               "def masked(rings):\n"
               "    return np.ma.masked_array(np.ones(len(rings)), mask=np.arange(len(rings)) % 2 == 0)\n")
    rings = _rings()
    v = ring_curvature(rings, "views:view")
    v *= 2.0  # the caller's result is an array of its own, writable
    np.testing.assert_array_equal(v, 2.0 * rings[:, 0, 0])
    m = ring_curvature(rings, "views:masked")
    assert np.isnan(m[::2]).all() and (m[1::2] == 1.0).all()  # masked: undefined, not the hidden data


def test_the_cli_writes_the_input_coordinates_whatever_a_mesh_plugin_does(tmp_path, plugin_dir, capsys):
    import csv

    from curvature.cli import main

    plugin_dir("mut4", MUTATING)
    mesh, out = _obj(tmp_path), tmp_path / "v.csv"
    assert main([str(mesh), "--scheme", "mut4:sneaky_mesh", "G2", "--out", str(out)]) == 0, capsys.readouterr().err
    rows = list(csv.DictReader(out.open()))
    v, _ = icosphere(1)
    got = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    np.testing.assert_array_equal(got, v)  # was 3 v: the plugin's V *= 3 reached the output
