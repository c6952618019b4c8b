"""Second hostile-input audit (issue 11): each test fails without its fix."""

from __future__ import annotations

import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import curvature
from curvature.cli import main
from experiments.core.config import ConfigError, Model, load_config

TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
TETRA_FACES = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
PLUGIN = '''
import sys
import numpy as np

def chatty(rings):
    print("hello from a plugin")
    return np.zeros(rings.shape[0])

def quits(rings):
    sys.exit(0)
'''


# --- reading -----------------------------------------------------------------------------------


def test_obj_with_byte_order_mark_keeps_its_first_vertex(tmp_path):
    # Before: the BOM made line 1 '\ufeffv ...', silently skipped: every index shifted by one and,
    # with a spare vertex at the end, a wrong mesh was read without any error.
    p = tmp_path / "bom.obj"
    p.write_bytes(b"\xef\xbb\xbf" + (TETRA + "v 5 5 5\n" + TETRA_FACES).encode())
    V, F = curvature.read_mesh(p)
    assert V.shape == (5, 3)
    np.testing.assert_array_equal(V[0], [0, 0, 0])
    np.testing.assert_array_equal(F[0], [0, 2, 1])


def test_off_with_byte_order_mark(tmp_path):
    p = tmp_path / "bom.off"
    p.write_bytes(b"\xef\xbb\xbfOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    V, F = curvature.read_mesh(p)
    assert V.shape == (3, 3) and F.tolist() == [[0, 1, 2]]


def test_off_vertex_lines_of_unequal_length_are_not_reflowed(tmp_path):
    # Before: "0 0 0 1" and "1 0" have 6 numbers in all, so the fast path read (0,0,0), (1,1,0):
    # a silently wrong vertex.  The line-by-line path names the bad line.
    p = tmp_path / "mix.off"
    p.write_text("OFF\n3 1 0\n0 0 0 1\n1 0\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"mix.off: vertex 1 \('1 0'\) needs 3 coordinates"):
        curvature.read_mesh(p)


def test_off_face_records_of_unequal_length_are_not_reflowed(tmp_path):
    # "3 0 1 2 3" (an extra number) then "3 1 2" (one index missing): 8 numbers, read as two faces
    # (0,1,2) and (3,1,2) before.
    p = tmp_path / "mixf.off"
    p.write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2 3\n3 1 2\n")
    with pytest.raises(ValueError, match=r"face record 1 \('3 1 2'\): fewer indices than its size"):
        curvature.read_mesh(p)


def test_off_token_counts_match_split():
    from curvature._cells import tokens_per_line as _tokens_per_line

    lines = ["", " a  b ", "c", "\tx\ty z\r", "1\x0b2"]
    assert _tokens_per_line(lines).tolist() == [len(s.split()) for s in lines]


# --- command line --------------------------------------------------------------------------------


@pytest.fixture
def tetra_obj(tmp_path):
    p = tmp_path / "t.obj"
    p.write_text(TETRA + TETRA_FACES)
    return p


@pytest.fixture
def plugin(tmp_path, monkeypatch):
    (tmp_path / "audit2_plugin.py").write_text(PLUGIN)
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


# --- configs -------------------------------------------------------------------------------------

class _Inner(Model):
    kind: str = "a"


class SCHEMA(Model):
    seed: int = 0
    names: list[str] = []
    inner: _Inner = _Inner()
    M: int = 1


def _bomb(levels: int = 9) -> str:
    parts = ["&l0 [3, 3, 3, 3, 3, 3, 3, 3, 3]"]
    parts += [f"&l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


@pytest.mark.parametrize("text", [f"seed: {_bomb()}\n", f"inner: {{kind: {_bomb()}}}\n", f"names: [{_bomb()}]\n"])
def test_alias_bomb_in_a_value_is_a_quick_short_error(tmp_path, text):
    # Before: the message held repr(value), 9^9 entries long: the run never ended.
    p = tmp_path / "bomb.yaml"
    p.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(ConfigError) as info:
        load_config(p, SCHEMA)
    assert time.perf_counter() - t0 < 5
    msg = str(info.value)
    assert msg.startswith(f"{p}: ") and "Input should be" in msg and len(msg) < 400 and "\n" not in msg


@pytest.mark.parametrize("text", ["? [a, b]\n: 1\n", "{[a]: 1}\n"])
def test_unhashable_key_is_malformed_yaml_with_its_line(tmp_path, text):
    # Before: "internal error: TypeError: unhashable type: 'list'".
    p = tmp_path / "key.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"malformed YAML at line 1, column \d+: found unhashable key"):
        load_config(p, SCHEMA)


def test_yaml_merge_key_works_and_explicit_keys_win(tmp_path):
    # Before: "malformed YAML ... could not determine a constructor for the tag ...merge".
    p = tmp_path / "merge.yaml"
    p.write_text(textwrap.dedent("""\
        inner: &d {kind: b}
        <<: {seed: 5, M: 7}
        M: 9
        """))
    cfg = load_config(p, SCHEMA)
    assert (cfg["seed"], cfg["M"], cfg["inner"]["kind"]) == (5, 9, "b")


def test_duplicate_key_still_refused(tmp_path):
    p = tmp_path / "dup.yaml"
    p.write_text("seed: 1\nseed: 2\n")
    with pytest.raises(ConfigError, match=r"key 'seed' is given twice \(line 2"):
        load_config(p, SCHEMA)


# --- table1 --------------------------------------------------------------------------------------


def _table1_config(tmp_path: Path, scale: str) -> Path:
    root = Path(__file__).resolve().parents[2]
    text = (root / "configs" / "table1.yaml").read_text()
    for a, b in [("valences: [3, 4, 5, 6, 7, 8, 9, 10]", "valences: [4, 6]"), ("M: 10000", "M: 50"),
                 ("chunk: 2500", "chunk: 50"), ("n_levels: 10", "n_levels: 4"),
                 ("symmetry_check: {enabled: true", "symmetry_check: {enabled: false"),
                 ("n_jobs: 2", "n_jobs: 1"), ("backend: loky", "backend: sequential"),
                 ("scale: 10.0, cubic", f"scale: {scale}, cubic")]:
        assert a in text
        text = text.replace(a, b)
    p = tmp_path / "t1.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("scale", ["1e-300", "1e50"])
def test_table1_extreme_scales_do_not_crash(tmp_path, capsys, scale):
    # Before: 1e-300 gave "internal error: ZeroDivisionError" (the n = 4 G2 limit underflows to 0),
    # 1e50 "internal error: KeyError: 'G4_mixed'" (a scheme NaN everywhere leaves pivot_table).
    # Now the shared bound of Coefficients refuses both before computing (one line naming the key, exit 2) ...
    from experiments.core.outcome import ResultError, check_results
    from experiments.paper import table1

    path = _table1_config(tmp_path, scale)
    rc = table1.main(["--config", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1 and f"{path}: coefficients.scale: {float(scale):.3g} is outside" in err[0]
    assert not (tmp_path / "out").exists()
    # ... and compute itself, given such a scale anyway, still does not crash: finite results or none at all.
    cfg = table1.load_config(_table1_config(tmp_path, "10.0"))
    cfg["coefficients"]["scale"] = float(scale)
    out = table1.compute(cfg)
    if scale == "1e50":
        with pytest.raises(ResultError, match="no finite result"):
            check_results(out)


# --- runner --------------------------------------------------------------------------------------


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the signal mask from /proc")
def test_loky_workers_start_with_ctrl_c_blocked():
    # Before: workers got the terminal's Ctrl-C while their interpreter started (before the initializer
    # ignores it), and each printed a "Fatal Python error" traceback of 20-50 lines.
    import signal

    from experiments.core.runner import run_tasks

    status = run_tasks(Path.read_text, [dict(self=Path("/proc/self/status"))] * 4, n_jobs=2, backend="loky")
    for text in status:
        blocked = int(next(line for line in text.splitlines() if line.startswith("SigBlk:")).split()[1], 16)
        assert blocked & (1 << (signal.SIGINT - 1))
    # ... and the main process is interruptible again afterwards
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())


# --- write_vertex_values -------------------------------------------------------------------------


@pytest.mark.parametrize("faces, match", [
    (lambda F: np.vstack([F, [[0, 1, 10**6]]]), r"face 20 = \[0, 1, 1000000\] is not three vertex indices in 0\.\.11"),
    (lambda F: np.vstack([F, [[0, 1, -1]]]), r"face 20 = \[0, 1, -1\]"),
    (lambda F: F + 0.5, r"face 0 = \[0\.5, "),
    (lambda F: np.hstack([F, F[:, :1]]), r"expected an \(F, 3\) integer array, got shape \(20, 4\)"),
    (lambda F: F.ravel(), r"got shape \(60,\)"),
])
def test_write_ply_refuses_faces_it_could_not_read_back(tmp_path, faces, match):
    # Before: out-of-range or negative indices were written into a PLY that read_mesh refuses,
    # x.5 indices were truncated silently, and (F, 4) / 1-D faces gave meshio's WriteError / IndexError.
    V, F = curvature.generate.icosphere(0)
    p = tmp_path / "w.ply"
    with pytest.raises(ValueError, match=rf"^{p}: faces: .*{match}"):
        curvature.write_vertex_values(p, V, faces(F), {"G1": np.ones(len(V))})
    assert not p.exists() and list(tmp_path.iterdir()) == []


def test_write_refuses_complex_values_and_flat_vertices(tmp_path):
    V, F = curvature.generate.icosphere(0)
    p = tmp_path / "w.csv"
    with pytest.raises(ValueError, match=r"w.csv: values\['G1'\]: expected real numbers, got dtype complex128"):
        curvature.write_vertex_values(p, V, F, {"G1": np.ones(len(V)) * (1 + 1j)})  # was: imaginary part dropped
    with pytest.raises(ValueError, match=r"w.csv: vertices: expected shape \(V, 3\), got shape \(12, 2\)"):
        curvature.write_vertex_values(p, V[:, :2], F, {"G1": np.ones(len(V))})  # was: IndexError
    curvature.write_vertex_values(p, V, F.astype(np.uint64), {"flag": np.ones(len(V), dtype=bool)})
    assert p.read_text().splitlines()[1].split(",")[4] == "1.0"


# --- Ctrl-C --------------------------------------------------------------------------------------


def test_ctrl_c_swallowed_by_trimesh_still_interrupts_read_mesh(tmp_path, monkeypatch):
    # trimesh's loaders have `except BaseException`: before, a Ctrl-C during a PLY read vanished
    # there and the command ran to the end with exit status 0.
    import os
    import signal

    import trimesh

    real_load = trimesh.load

    def swallowing_load(*args, **kwargs):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)  # the handler runs here
        except BaseException:  # noqa: BLE001 - what trimesh does
            pass
        return real_load(*args, **kwargs)

    V, F = curvature.generate.icosphere(1)
    p = tmp_path / "s.ply"
    curvature.write_vertex_values(p, V, F, {})
    monkeypatch.setattr(trimesh, "load", swallowing_load)
    with pytest.raises(KeyboardInterrupt):
        curvature.read_mesh(p)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    monkeypatch.setattr(trimesh, "load", real_load)
    assert curvature.read_mesh(p)[0].shape == V.shape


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


def test_cubic_out_of_range_scale_is_no_finite_result_not_a_pandas_message(tmp_path, capsys):
    # Before: "experiments.cubic: error: Encountered all NA values" (pandas' idxmax on all-NaN
    # errors in the findings), exit status 2 as if the config were malformed, naming nothing.
    import yaml

    from experiments.studies import cubic

    root = Path(__file__).resolve().parents[2]
    cfg = yaml.safe_load((root / "configs" / "cubic.yaml").read_text())
    cfg.update(M=20, chunk=20, valences=[4, 6], levels={"coarsest": 0.125, "n_levels": 4, "ratio": 0.5},
               fit={"n_finest": 3}, n_jobs=1, backend="sequential", coefficients={"scale": 1e300, "cubic_scale": 1.0})
    p = tmp_path / "cubic.yaml"
    p.write_text(yaml.safe_dump(cfg))
    rc = cubic.main(["--config", str(p), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()  # now refused by the shared bound of Coefficients, before computing
    assert rc == 2 and err == [f"experiments.studies.cubic: error: {p}: coefficients.scale: 1e+300 is outside [0.001, 1000] (see Coefficients)"]
    from experiments.core.config import load_config
    from experiments.core.outcome import ResultError, check_results

    cfg["coefficients"]["scale"] = 1.0
    p.write_text(yaml.safe_dump(cfg))
    good = load_config(p, cubic.Config)
    good["coefficients"]["scale"] = 1e300  # compute given it anyway: all-NaN results, not a pandas message
    with pytest.raises(ResultError, match="no finite result"):
        check_results(cubic.compute(good))


PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n")


@pytest.mark.parametrize("body, face", [("4 0 1 2\n3 0 2 3\n", 0), ("3 0 1 2\n2 0 2 3\n", 1), ("3 0 1 2\n3 0 2 3 1\n", 1)])
def test_ascii_ply_list_count_must_match_its_record(tmp_path, body, face):
    # Before: trimesh ignored the count of equally long records: '4 0 1 2' was read as triangle 0 1 2.
    p = tmp_path / "c.ply"
    p.write_text(PLY_HEAD + body)
    with pytest.raises(ValueError, match=rf"c.ply: face {face} \('.*'\): its list count says \d indices, the record holds"):
        curvature.read_mesh(p)


def test_ascii_ply_good_lists_still_read(tmp_path):
    p = tmp_path / "g.ply"
    p.write_text(PLY_HEAD + "3 0 1 2\n3 0 2 3\n")
    assert curvature.read_mesh(p)[1].tolist() == [[0, 1, 2], [0, 2, 3]]


def test_twomesh_duplicate_pair_and_table2_huge_resamples_are_config_errors(tmp_path):
    # Before: twomesh "The truth value of a Series is ambiguous" (exit 2, naming nothing);
    # table2 bootstrap.resamples: 2**70 "Maximum allowed dimension exceeded".
    from experiments.paper import table2
    from experiments.studies import twomesh

    p = tmp_path / "c.yaml"
    p.write_text("pairs: [[5, 6], [5, 6]]\n")
    with pytest.raises(ConfigError, match=r"c.yaml: pairs: the pair \[5, 6\] is listed twice"):
        load_config(p, twomesh.Config)
    p.write_text("pairs: [[5, 6], [6, 8]]\n")
    assert load_config(p, twomesh.Config)["pairs"] == [[5, 6], [6, 8]]
    p.write_text("schemes: [G2]\nbootstrap: {resamples: 1180591620717411303424}\n")
    with pytest.raises(ConfigError, match=r"c.yaml: bootstrap.resamples: must be <= 100000"):
        table2.load_config(p)
