"""Mesh files in (OBJ, PLY, OFF, STL) and per-vertex values out (PLY, CSV)."""

from __future__ import annotations

import contextlib
import csv
import os
import re
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from curvature.generate import icosphere  # noqa: E402
from curvature.io import merge_duplicate_vertices, read_mesh, write_vertex_values  # noqa: E402
from curvature.mesh import VertexStatus, vertex_curvature  # noqa: E402


@pytest.fixture(scope="module")
def sphere():
    return icosphere(2)


@pytest.mark.parametrize("ext", ["obj", "ply", "off", "stl"])
def test_roundtrip_formats(tmp_path, sphere, ext):
    v, f = sphere
    path = tmp_path / f"s.{ext}"
    meshio.write(path, meshio.Mesh(v, [("triangle", f)]))
    v2, f2 = read_mesh(path)
    assert v2.dtype == np.float64 and f2.dtype == np.int64
    assert v2.shape == v.shape and f2.shape == f.shape
    k, st = vertex_curvature(v2, f2, ["defect", "G2"], return_status=True)
    assert not st.any()
    assert abs(k["defect"].sum() - 4 * np.pi) < 1e-9
    # same surface: compare per vertex after matching coordinates (STL stores float32)
    ref = vertex_curvature(v, f, "G2")
    d = np.linalg.norm(v2[:, None, :] - v[None, :, :], axis=2)
    match = d.argmin(axis=1)
    assert np.allclose(k["G2"], ref[match], rtol=1e-4 if ext == "stl" else 1e-9)


def test_stl_without_merging_has_no_rings(tmp_path, sphere):
    v, f = sphere
    path = tmp_path / "s.stl"
    meshio.write(path, meshio.Mesh(v, [("triangle", f)]))
    vm, fm = read_mesh(path, merge_duplicates=False)
    # meshio itself may already merge exact duplicates; split them again to test our merge
    split_v = vm[fm].reshape(-1, 3)
    split_f = np.arange(split_v.shape[0]).reshape(-1, 3)
    st = vertex_curvature(split_v, split_f, "G2", return_status=True)[1]
    assert (st == VertexStatus.BOUNDARY).all()
    mv, mf = merge_duplicate_vertices(split_v, split_f)
    assert mv.shape == v.shape and not vertex_curvature(mv, mf, "G2", return_status=True)[1].any()


def test_merge_drops_collapsed_faces():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0.0], [-0.0, 0, 0]])
    f = np.array([[0, 1, 2], [0, 3, 2], [1, 3, 2]])
    with pytest.warns(UserWarning, match="collapsed 1 faces"):
        mv, mf = merge_duplicate_vertices(v, f)
    assert mv.shape == (3, 3)
    assert np.array_equal(mf, [[0, 1, 2], [0, 1, 2]])


def test_quads_are_triangulated(tmp_path):
    c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])
    path = tmp_path / "cube.obj"
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in c) + "".join(
        "f " + " ".join(str(i + 1) for i in q) + "\n" for q in quads))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # quads are split silently
        v, f = read_mesh(path)
    assert f.shape == (12, 3)
    k = vertex_curvature(v, f, "defect", fix_orientation=True)
    assert np.allclose(k, np.pi / 2) and abs(k.sum() - 4 * np.pi) < 1e-12


def _obj(path, vertices, faces):
    path.write_text("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in vertices)
                    + "".join("f " + " ".join(str(i + 1) for i in q) + "\n" for q in faces))
    return path


def test_pentagon_among_triangles_is_fan_triangulated(tmp_path):
    """A closed pentagonal pyramid: five triangles and a pentagonal base."""
    t = 2 * np.pi * np.arange(5) / 5
    v = np.vstack([np.column_stack([np.cos(t), np.sin(t), np.zeros(5)]), [[0.0, 0.0, 1.0]]])
    sides = [[k, (k + 1) % 5, 5] for k in range(5)]
    base = [4, 3, 2, 1, 0]  # clockwise seen from +z: outward on the bottom
    path = _obj(tmp_path / "pyramid.obj", v, sides[:2] + [base] + sides[2:])
    with pytest.warns(UserWarning, match=r"pyramid\.obj: fan-triangulated 1 polygon cell \(1 with 5 vertices\) "
                                         r"into 3 triangles"):
        rv, rf = read_mesh(path)
    assert np.array_equal(rf, sides[:2] + [[4, 3, 2], [4, 2, 1], [4, 1, 0]] + sides[2:])  # file order kept
    values, status = vertex_curvature(rv, rf, ["defect", "G2"], return_status=True)
    assert not status.any() and np.isfinite(values["G2"]).all()  # closed: no boundary vertex
    assert values["defect"].sum() == pytest.approx(4 * np.pi, rel=1e-13)  # Gauss-Bonnet, chi = 2


def test_polygon_sizes_are_counted(tmp_path):
    v = [[np.cos(a), np.sin(a), 0.0] for a in 2 * np.pi * np.arange(6) / 6] + [[3.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    path = _obj(tmp_path / "poly.obj", v, [[0, 1, 2, 3, 4, 5], [0, 6, 1, 2, 3], [0, 1, 7]])
    with pytest.warns(UserWarning, match=r"2 polygon cells \(1 with 5 vertices, 1 with 6 vertices\) into 7 triangles"):
        _, f = read_mesh(path)
    assert f.shape == (8, 3)


def test_lines_and_vertices_are_skipped_with_a_warning(tmp_path, sphere):
    v, f = sphere
    path = tmp_path / "mixed.vtk"
    cells = [("triangle", f), ("line", np.array([[0, 1], [1, 2]])), ("vertex", np.array([[3]]))]
    meshio.write(path, meshio.Mesh(v, cells))
    with pytest.warns(UserWarning, match=r"mixed\.vtk: skipped 2 'line' cells, 1 'vertex' cell \(not surface "
                                         r"polygons\)"):
        rv, rf = read_mesh(path)
    assert np.array_equal(rf, f) and np.array_equal(rv, v)


def test_missing_file(tmp_path):
    p = tmp_path / "nope.obj"
    with pytest.raises(ValueError, match=r"nope\.obj: no such file"):
        read_mesh(p)


def test_directory(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        read_mesh(tmp_path)


@pytest.mark.parametrize(
    "name, content",
    [
        ("bad.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n"),
        ("bad.off", b"this is not an off file\n\x00\x01"),
        ("bad.stl", b"\x00" * 10),
        ("bad.xyz123", b"1 2 3\n"),
    ],
)
def test_corrupt_or_unknown_file(tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        read_mesh(p)


def test_file_without_triangles(tmp_path):
    p = tmp_path / "points.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n")
    with pytest.raises(ValueError, match=r"points\.obj: the file holds no triangles"):
        read_mesh(p)


def _open_sphere():
    v, f = icosphere(2)
    return v, f[v[f].mean(axis=1)[:, 2] < 0.7]


def test_write_ply_vertex_properties(tmp_path):
    v, f = _open_sphere()
    vals, st = vertex_curvature(v, f, ["G2", "G4_mixed", "H1"], return_status=True)
    assert st.any()
    p = tmp_path / "out.ply"
    write_vertex_values(p, v, f, vals, st)
    m = meshio.read(p)
    assert np.array_equal(m.points, v)
    assert np.array_equal(m.cells_dict["triangle"], f)
    for s in vals:
        assert np.array_equal(m.point_data[s], vals[s], equal_nan=True)
    assert np.array_equal(m.point_data["status"], st)


def test_write_csv(tmp_path):
    v, f = _open_sphere()
    vals, st = vertex_curvature(v, f, ["G2", "G5"], return_status=True)
    p = tmp_path / "out.csv"
    write_vertex_values(p, v, f, vals, st)
    with open(p, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["vertex", "x", "y", "z", "G2", "G5", "status", "reason"]
    body = rows[1:]
    assert len(body) == v.shape[0]
    assert [int(r[0]) for r in body] == list(range(v.shape[0]))
    xyz = np.array([[float(x) for x in r[1:4]] for r in body])
    assert np.array_equal(xyz, v)
    g2 = np.array([float(r[4]) for r in body])
    assert np.array_equal(g2, vals["G2"], equal_nan=True)
    assert [int(r[6]) for r in body] == st.tolist()
    assert {r[7] for r in body if int(r[6])} == {"boundary"} or "boundary" in {r[7] for r in body}
    assert all(r[7] == "ok" for r in body if int(r[6]) == 0)


def test_write_unknown_extension_and_bad_length(tmp_path, sphere):
    v, f = sphere
    vals = {"G2": np.zeros(v.shape[0])}
    with pytest.raises(ValueError, match="unsupported output format"):
        write_vertex_values(tmp_path / "x.vtk", v, f, vals)
    with pytest.raises(ValueError, match=r"values\['G2'\] has shape"):
        write_vertex_values(tmp_path / "x.csv", v, f, {"G2": np.zeros(3)})


def test_obj_with_normals_and_texture_coordinates_is_read(tmp_path):
    """meshio refuses OBJs whose vt/vn counts differ from v; read_mesh reads their geometry."""
    from curvature import read_mesh, vertex_curvature

    text = ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1",
            "vt 0 0", "vn 0 0 -1", "vn 0 0 1",
            "f 1/1/1 4/1/1 3/1/1 2/1/1", "f 5//2 6//2 7//2 8//2", "f 1 2 6 5",
            "f -7 -6 -2 -3",  # relative indices: 2 3 7 6
            "f 3/1 4/1 8/1 7/1", "f 4 1 5 8"]  # fmt: skip
    p = tmp_path / "cube.obj"
    p.write_text("\n".join(text) + "\n")
    V, F = read_mesh(p)
    assert V.shape == (8, 3) and F.shape == (12, 3)
    np.testing.assert_allclose(vertex_curvature(V, F, "defect"), np.pi / 2, rtol=1e-14)
    p.write_text("v 0 0 0\nvn 0 0 1\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ValueError, match=r"cube\.obj: a face refers to a vertex that does not exist"):
        read_mesh(p)


# --- the reader on the problem cases of issue 11 ----------------------------------------------------------


TETRA_V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])  # outward


def _tetra_defects_ok(v, f):
    k, st = vertex_curvature(v, f, "defect", return_status=True)
    assert not st.any()
    assert k.sum() == pytest.approx(4 * np.pi, rel=1e-13)


def test_obj_relative_indices_are_resolved_against_the_vertices_above(tmp_path):
    p = tmp_path / "rel.obj"
    # vertices interleaved with faces: -1 is the last vertex defined above the face line
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -1 -2\nv 0 0 1\nf -4 -3 -1\nf 2 3 4\nf -4 -1 -2\n")
    v, f = read_mesh(p)
    assert np.array_equal(v, TETRA_V) and np.array_equal(f, TETRA_F)
    _tetra_defects_ok(v, f)


def test_obj_vertex_colours_texture_normals_objects_and_materials(tmp_path):
    """trimesh would split the vertices per object/material; the file numbering must survive."""
    p = tmp_path / "c.obj"
    p.write_text("mtllib none.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 0 0 1 1 1 1\nv 5 5 5 0 0 0\n"
                 "vt 0 0\nvt 1 0\nvn 0 0 1\no a\nusemtl red\nf 1/1/1 3/2/1 2/1/1\nf 1//1 2//1 4//1\n"
                 "o b\nusemtl blue\ng side\nf 2/1 3/2 4/1\nf 1 4 3\n")
    v, f = read_mesh(p)
    assert np.array_equal(v[:4], TETRA_V) and v.shape == (5, 3)  # the unreferenced vertex 5 is kept
    assert np.array_equal(f, TETRA_F)
    st = vertex_curvature(v, f, "defect", return_status=True)[1]
    assert st[:4].tolist() == [0, 0, 0, 0] and st[4] == VertexStatus.UNREFERENCED


@pytest.mark.parametrize(
    "line, message",
    [
        ("f 1 2 123456789012345678901", r"line 4: 'f 1 2 123456789012345678901': vertex index "
                                        r"123456789012345678901 is out of range"),
        ("f 1 2 -7", r"line 4: 'f 1 2 -7': relative index -7 points before the first vertex \(3 vertices"),
        ("f 0 1 2", r"line 4: 'f 0 1 2': vertex index 0 \(OBJ indices start at 1\)"),
        ("f 1 2 x", r"line 4: 'f 1 2 x': a face entry is not an integer index"),
        ("f 1 2", r"line 4: 'f 1 2': a face needs at least 3 vertices"),
        ("f 1 2 9", r"a face refers to a vertex that does not exist: face 0 = \[0, 1, 8\]"),
    ],
)
def test_obj_bad_indices_give_one_line(tmp_path, line, message):
    p = tmp_path / "bad.obj"
    p.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\n{line}\n")
    with pytest.raises(ValueError, match=r"bad\.obj: " + message) as info:
        read_mesh(p)
    assert "\n" not in str(info.value)


def test_off_with_quads_and_a_pentagon(tmp_path):
    c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    body = "".join(f"{x} {y} {z}\n" for x, y, z in c) + "".join(f"4 {' '.join(map(str, q))}\n" for q in quads)
    p = tmp_path / "cube.off"
    p.write_text(f"OFF\n# a comment\n8 6 0\n{body}")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # quads are split silently
        v, f = read_mesh(p)
    assert np.array_equal(v, c) and f.shape == (12, 3)
    k = vertex_curvature(v, f, "defect", fix_orientation=True)
    np.testing.assert_allclose(k, np.pi / 2, rtol=1e-14)
    t = 2 * np.pi * np.arange(5) / 5
    ring = "".join(f"{float(np.cos(a))!r} {float(np.sin(a))!r} 0\n" for a in t)
    p = tmp_path / "pyramid.off"
    p.write_text(f"OFF\n6 6 0\n{ring}0 0 1\n" + "".join(f"3 {k} {(k + 1) % 5} 5\n" for k in range(5)) + "5 4 3 2 1 0\n")
    with pytest.warns(UserWarning, match=r"pyramid\.off: fan-triangulated 1 polygon cell \(1 with 5 vertices\)"):
        v, f = read_mesh(p)
    assert f.shape == (8, 3)
    assert vertex_curvature(v, f, "defect").sum() == pytest.approx(4 * np.pi, rel=1e-13)


def test_off_truncated_face_list_is_an_error(tmp_path):
    p = tmp_path / "cut.off"
    p.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n")
    with pytest.raises(ValueError, match=r"cut\.off: the header announces 4 vertices and 4 faces, the file "
                                         r"holds 7 lines of data \(truncated\?\)"):
        read_mesh(p)
    p.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3\n")
    with pytest.raises(ValueError, match=r"cut\.off: face record 3 \('3 0 3'\): fewer indices than its size"):
        read_mesh(p)


PLY_CAMERA = """ply
format ascii 1.0
comment a range scan with its scanner position
element camera 1
property float view_px
property float view_py
property float view_pz
element vertex 4
property float x
property float y
property float z
property float confidence
property uchar red
element face 4
property list uchar int vertex_indices
end_header
1 2 3
0 0 0 1 9
1 0 0 1 9
0 1 0 1 9
0 0 1 1 9
3 0 2 1
3 0 1 3
3 1 2 3
3 0 3 2
"""


def test_ply_range_scan_with_camera_element(tmp_path):
    p = tmp_path / "scan.ply"
    p.write_text(PLY_CAMERA)
    v, f = read_mesh(p)
    assert np.array_equal(v, TETRA_V) and np.array_equal(f, TETRA_F)
    p.write_text(PLY_CAMERA.rsplit("3 0 3 2", 1)[0])  # a truncated body is not read as a smaller mesh
    with pytest.raises(ValueError, match=r"scan\.ply: the header announces 4 faces, the file holds 3"):
        read_mesh(p)


# --- readers that could hang run in child processes --------------------------------------------------------
# A reader that hangs where the watchdog cannot stop it (a loop inside C) must fail its test, not block the
# suite, so these cases run in a child Python with a deadline per case.  Python's start-up and the readers'
# lazy imports (~0.7 s) are paid once per test function, not per case: one child runs every case in turn and
# reports each outcome as one JSON line; after a hang (the deadline passed: the child is killed) or a crash, a
# fresh child goes on with the next case, so one bad case fails alone.

_CHILD_HEAD = r"""
import json, os, sys, traceback
_report = os.fdopen(os.dup(1), "w")  # the JSON reports; anything a reader prints goes to stderr
os.dup2(2, 1)
sys.stdout = sys.stderr
"""
_CHILD_LOOP = r"""
_cases = json.loads(sys.argv[1])
for _i in range(int(sys.argv[2]), len(_cases)):
    print(json.dumps({"start": _i}), file=_report, flush=True)
    try:
        _out = {"returned": run(*_cases[_i])}
    except BaseException as _exc:  # reported: the parent asserts on the type and the message
        _out = {"exception": traceback.format_exception_only(type(_exc), _exc)[-1].rstrip("\n"),
                "traceback": traceback.format_exc()}
    print(json.dumps({"done": _i, **_out}), file=_report, flush=True)
"""


def _run_cases_in_children(body, cases, timeout, tmp):
    """``run(*case)`` of every case in a child Python; one outcome dict per case.

    Parameters
    ----------
    body : str
        Code defining ``run(*case)``; it returns a JSON-able value or raises.
    cases : list of list
        JSON-able arguments of ``run``.
    timeout : float
        Seconds each case may take (the first one's include the child's start-up).
    tmp : pathlib.Path
        Folder for the children's stderr.

    Returns
    -------
    list of dict
        Per case: ``{"returned": value}``, ``{"exception": "Type: message", "traceback": text}``, or
        ``{"failed": why}`` (the case hung, and the child was killed, or the child died in it); every one
        holds ``"stderr"``, the end of its child's stderr.
    """
    import json
    import queue
    import threading

    results, start = [None] * len(cases), 0
    while start < len(cases):
        err_path = tmp / f"stderr-{start}.txt"
        with open(err_path, "w") as err:
            proc = subprocess.Popen([sys.executable, "-c", _CHILD_HEAD + body + _CHILD_LOOP, json.dumps(cases),
                                     str(start)], stdout=subprocess.PIPE, stderr=err, text=True,
                                    start_new_session=True)  # its own process group: killed with any children
        lines: queue.Queue = queue.Queue()

        def pump(out=proc.stdout, q=lines):
            for line in out:
                q.put(line)
            q.put(None)

        reader = threading.Thread(target=pump, daemon=True)
        reader.start()
        current, deadline, failed = start, time.monotonic() + timeout, None
        try:
            while True:
                try:
                    line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
                except queue.Empty:
                    failed = f"no outcome after {timeout} s: a hang (the child was killed)"
                    break
                if line is None:
                    break
                msg = json.loads(line)
                if "start" in msg:
                    current, deadline = msg["start"], time.monotonic() + timeout
                else:
                    results[msg.pop("done")] = msg
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            reader.join(10)
            proc.stdout.close()
        tail = err_path.read_text(errors="replace")[-2000:]
        if results[current] is None:  # hung, or the child died in it (or before reaching it)
            results[current] = {"failed": failed or f"the child died (exit status {proc.returncode})"}
        for i in range(start, current + 1):
            results[i].setdefault("stderr", tail)
        start = current + 1
    return results


PLY_HEADERS = [
    (b"ply\nformat ascii 1.0\n", r"incomplete PLY header \(no 'end_header' line before the end of the file\)"),
    (b"ply\nformat ascii 1.0\nelement vertex 3\n" + b"comment x\n" * 8000,
     r"incomplete PLY header \(no 'end_header' line in its first 65536 bytes\)"),
    (b"ply\nformat weird 1.0\nend_header\n", "bad PLY header"),
    (b"ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nend_header\n",
     r"element 'vertex' has count '99999999999'"),
    (b"solid x\n", "not a PLY file"),
]

_READ = r"""
from curvature.io import read_mesh

def run(path):
    read_mesh(path)
"""


@pytest.fixture(scope="module")
def ply_header_outcomes(tmp_path_factory):
    """Each of PLY_HEADERS, as ``h.ply``, read by a child process (60 s each)."""
    tmp = tmp_path_factory.mktemp("ply_headers")
    paths = []
    for i, (content, _) in enumerate(PLY_HEADERS):
        (tmp / str(i)).mkdir()
        (tmp / str(i) / "h.ply").write_bytes(content)
        paths.append([str(tmp / str(i) / "h.ply")])
    return _run_cases_in_children(_READ, paths, 60, tmp)


@pytest.mark.parametrize("case", range(len(PLY_HEADERS)), ids=[m for _, m in PLY_HEADERS])
def test_ply_header_is_checked_before_parsing(ply_header_outcomes, case):
    """The cut header hung meshio forever at 100% CPU; it must be one line, at once."""
    r, message = ply_header_outcomes[case], PLY_HEADERS[case][1]
    assert "exception" in r and re.search(r"ValueError: .*h\.ply: (bad PLY header: )?" + message, r["exception"]), r


@pytest.mark.slow  # a test of the helper above: waits out a 1 s hang, three child processes
def test_a_case_that_hangs_or_kills_its_child_fails_alone(tmp_path):
    """The protection of the two tests above: a hang is cut at its deadline (with a forked grandchild that
    holds the report pipe), a dead child is reported, and a fresh child runs the cases after either; a case's
    output on stdout does not disturb the reports."""
    body = r"""
import time

def run(x):
    print("noise", x)
    if x == 1:
        os.fork()
        time.sleep(60)
    if x == 2:
        os._exit(3)
    if x == 3:
        raise TypeError("bad")
    return 10 * x
"""
    t0 = time.monotonic()
    r = _run_cases_in_children(body, [[0], [1], [2], [3], [4]], 1.0, tmp_path)
    assert time.monotonic() - t0 < 8  # not the 10 s the report reader is given to end
    assert [c.get("returned") for c in r] == [0, None, None, None, 40]
    assert r[1]["failed"] == "no outcome after 1.0 s: a hang (the child was killed)"
    assert r[2]["failed"] == "the child died (exit status 3)"
    assert r[3]["exception"] == "TypeError: bad" and "noise 3" in r[3]["stderr"]


def test_watchdog_stops_a_reader_that_loops(tmp_path, monkeypatch):
    """meshio's ANSYS reader loops forever on a cut .msh; the watchdog turns that into one line."""
    import curvature._budget as budget

    monkeypatch.setattr(budget, "READ_SECONDS", (0.5, 0.0))
    p = tmp_path / "cut.msh"
    p.write_bytes(b'(1 "m')
    t0 = time.monotonic()
    with pytest.raises(ValueError, match=r"cut\.msh: cannot read mesh \(the reader was stopped after \d+ s"):
        read_mesh(p)
    assert time.monotonic() - t0 < 5
    v, f = read_mesh(_write(tmp_path / "ok.vtu", *icosphere(1)))  # and the next read is unaffected
    assert f.shape == (80, 3)
    time.sleep(0.2)  # no late exception from the watchdog


def _write(path, v, f, **kw):
    meshio.write(path, meshio.Mesh(v, [("triangle", f)]), **kw)
    return path


_FUZZ = r"""
import warnings
import curvature._budget as budget
from curvature.io import read_mesh
budget.READ_SECONDS = (2.0, 0.0)

def run(src, out):
    data = open(src, "rb").read()
    cuts = sorted(set(range(0, len(data), max(1, len(data) // 60))) | {len(data) - 1})
    lines = []
    for n in cuts:
        open(out, "wb").write(data[:n])
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                V, F = read_mesh(out)
            lines.append(f"read {n} {len(F)}")
        except ValueError as exc:
            assert "\n" not in str(exc), repr(str(exc))
            lines.append(f"error {n}")
    return lines
"""

TRUNCATED = [("s.obj", {}), ("a.ply", {"binary": False}), ("b.ply", {"binary": True}), ("s.off", {}),
             ("a.stl", {"binary": False}), ("b.stl", {"binary": True}), ("s.vtk", {}), ("s.vtu", {}),
             ("s.msh", {"file_format": "gmsh"})]


@pytest.fixture(scope="module")
def truncated_outcomes(tmp_path_factory):
    """Each file of TRUNCATED cut at ~60 places, read by a child process (300 s per file)."""
    tmp = tmp_path_factory.mktemp("truncated")
    cases = []
    for name, kw in TRUNCATED:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            src = _write(tmp / name, *icosphere(1), **kw)
        cases.append([str(src), str(tmp / f"cut{src.suffix}")])
    return _run_cases_in_children(_FUZZ, cases, 300, tmp)


@pytest.mark.parametrize("case", range(len(TRUNCATED)), ids=[f"{n}-kw{i}" for i, (n, _) in enumerate(TRUNCATED)])
def test_truncated_files_never_hang_or_escape(truncated_outcomes, case):
    """Every file cut at ~60 places: one-line ValueError or a mesh, never a hang or another exception;
    formats that announce their counts (PLY, OFF, binary STL) never give a smaller mesh."""
    name, r = TRUNCATED[case][0], truncated_outcomes[case]
    assert "returned" in r, r
    reads = [line.split() for line in r["returned"] if line.startswith("read")]
    if name in ("b.ply", "b.stl"):
        assert reads == []  # binary: any cut is missing data
    else:
        assert reads and reads[-1][2] == "80"  # text: the whole file minus its last newline still reads
    if name in ("a.ply", "s.off"):
        assert all(nf == "80" for _, _, nf in reads), reads


def test_fifo_is_refused(tmp_path):
    p = tmp_path / "pipe.ply"
    os.mkfifo(p)
    with pytest.raises(ValueError, match=r"pipe\.ply: not a regular file"):
        read_mesh(p)


def test_stl_near_duplicates_merge_with_a_tolerance(tmp_path):
    v, f = icosphere(1)
    tri = v[f]  # one copy of each corner per facet, as in STL
    jitter = np.random.default_rng(0).uniform(-1e-7, 1e-7, tri.shape)
    path = tmp_path / "j.stl"
    meshio.write(path, meshio.Mesh((tri + jitter).reshape(-1, 3), [("triangle", np.arange(3 * len(f)).reshape(-1, 3))]))
    v0, f0 = read_mesh(path)  # exact merging (the STL default) leaves the copies apart: all boundary
    assert v0.shape[0] == 3 * len(f)
    v1, f1 = read_mesh(path, merge_duplicates=1e-6)
    assert v1.shape == v.shape and f1.shape == f.shape
    k, st = vertex_curvature(v1, f1, "defect", return_status=True)
    assert not st.any() and k.sum() == pytest.approx(4 * np.pi, abs=1e-5)
    v2, _ = read_mesh(path, merge_duplicates=False)
    assert v2.shape[0] == 3 * len(f)


def test_merge_tolerance_semantics():
    v = np.array([[0.0, 0, 0], [1e-7, 0, 0], [1, 0, 0], [0, 1, 0], [3e-7, 0, 0]])
    f = np.array([[1, 2, 3], [0, 2, 3]])
    with pytest.warns(UserWarning, match="collapsed"):
        mv, mf = merge_duplicate_vertices(v, np.array([[0, 1, 2], [4, 2, 3]]), tol=2e-7)  # chain 0-1-4
    assert mv.shape == (3, 3) and np.array_equal(mv[0], v[0]) and np.array_equal(mf, [[0, 1, 2]])
    mv, mf = merge_duplicate_vertices(v, f, tol=1e-8)
    assert mv.shape == v.shape and np.array_equal(mf, f)
    for bad in (-1.0, np.nan, np.inf, "x"):
        with pytest.raises(ValueError, match="tol: expected"):
            merge_duplicate_vertices(v, f, tol=bad)


@pytest.mark.parametrize(
    "faces, message",
    [
        (np.array([[0, 1, 2**63 + 5]], dtype=np.uint64), r"face 0 = \[0, 1, 9223372036854775813\] has a vertex "
                                                         r"index out of range \(uint64 indices\)"),
        (np.array([[0.0, 1.0, 1e19]]), r"face 0 = \[0.0, 1.0, 1e\+19\] has a vertex index out of range "
                                       r"\(float64 indices\)"),
        (np.array([[0.0, 1.0, -1e19]]), r"face 0 = \[0.0, 1.0, -1e\+19\] has a negative vertex index \(float64 "
                                        r"indices\)"),
        (np.array([[0, 1, 3]], dtype=np.uint8), r"face 0 = \[0, 1, 3\] has a vertex index out of range \(uint8 "
                                                r"indices\)"),
    ],
)
def test_huge_float_and_unsigned_faces_are_reported_as_given(faces, message):
    from curvature.mesh import validate_mesh

    with pytest.raises(ValueError, match=message) as info:
        validate_mesh(np.eye(3), faces)
    assert "-9223372036854775808" not in str(info.value)


# --- writing ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("key", ["x", "y", "z", "status", "vertex", "reason"])
@pytest.mark.parametrize("ext", ["ply", "csv"])
def test_reserved_keys_are_refused(tmp_path, sphere, key, ext):
    v, f = sphere
    with pytest.raises(ValueError, match=rf"values key '{key}' clashes with a column"):
        write_vertex_values(tmp_path / f"o.{ext}", v, f, {key: np.zeros(len(v))}, np.zeros(len(v), np.uint8))
    assert os.listdir(tmp_path) == []


def test_ply_keys_must_be_one_word_csv_keys_are_quoted(tmp_path, sphere):
    v, f = sphere
    vals = {"mean curvature": np.arange(len(v)) / 7, "a,b": np.full(len(v), 2.5), 'q"uote': np.ones(len(v))}
    with pytest.raises(ValueError, match=r"values key 'mean curvature' cannot be a PLY property name"):
        write_vertex_values(tmp_path / "o.ply", v, f, vals)
    p = tmp_path / "o.csv"
    write_vertex_values(p, v, f, vals, np.full(len(v), 300, dtype=np.uint16))
    with open(p, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["vertex", "x", "y", "z", "mean curvature", "a,b", 'q"uote', "status", "reason"]
    assert all(len(r) == 9 for r in rows)
    assert [float(r[4]) for r in rows[1:]] == (np.arange(len(v)) / 7).tolist()  # round trip, bit for bit
    assert {r[5] for r in rows[1:]} == {"2.5"} and {r[7] for r in rows[1:]} == {"300"}
    assert rows[1][8] == VertexStatus.describe(300)


def test_ply_status_is_wide_enough_and_reads_back(tmp_path, sphere):
    v, f = sphere
    st = np.zeros(len(v), dtype=np.uint16)
    st[:3] = [300, 1024 | 128, 65535]
    p = tmp_path / "o.ply"
    write_vertex_values(p, v, f, {"G2": np.ones(len(v)), "H_mixed": np.zeros(len(v))}, st)
    m = meshio.read(p)
    assert m.point_data["status"][:3].tolist() == [300, 1152, 65535]
    v2, f2 = read_mesh(p)  # our own reader reads it back too
    assert np.array_equal(v2, v) and np.array_equal(f2, f)
    for bad in (np.full(len(v), -1), np.full(len(v), 2**32), np.full(len(v), 0.5)):
        with pytest.raises(ValueError, match="status"):
            write_vertex_values(p, v, f, {}, bad)


def test_writes_are_atomic_and_clean_up(tmp_path, sphere, monkeypatch):
    v, f = sphere
    p = tmp_path / "o.ply"
    p.write_bytes(b"precious")
    import meshio as _meshio

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(_meshio, "write", boom)
    with pytest.raises(OSError, match="disk full"):
        write_vertex_values(p, v, f, {"G2": np.ones(len(v))})
    assert p.read_bytes() == b"precious" and sorted(os.listdir(tmp_path)) == ["o.ply"]
    monkeypatch.undo()
    q = tmp_path / "o.csv"
    write_vertex_values(q, v, f, {"G2": np.ones(len(v))})
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(q).st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0o600
    assert sorted(os.listdir(tmp_path)) == ["o.csv", "o.ply"]


def test_csv_to_a_stream(sphere):
    v, f = sphere
    buf = __import__("io").StringIO()
    write_vertex_values(buf, v, f, {"G2": np.ones(len(v))})
    lines = buf.getvalue().splitlines()
    assert lines[0] == "vertex,x,y,z,G2" and len(lines) == len(v) + 1


def test_off_fast_and_line_by_line_paths_agree(tmp_path):
    """Plain OFF is parsed in C; colours, comments or mixed sizes take the line-by-line path: same mesh."""
    v, f = icosphere(2)
    plain = "OFF\n%d %d 0\n" % (len(v), len(f)) + "".join("%r %r %r\n" % tuple(map(float, p)) for p in v)
    faces = "".join("3 %d %d %d\n" % tuple(t) for t in f)
    (tmp_path / "plain.off").write_text(plain + faces)
    (tmp_path / "colour.off").write_text(plain.replace("\n", " # c\n", 3) + faces.replace("\n", " 255 0 0\n"))
    a, b = read_mesh(tmp_path / "plain.off"), read_mesh(tmp_path / "colour.off")
    assert np.array_equal(a[0], v) and np.array_equal(a[1], f)
    assert np.array_equal(b[0], v) and np.array_equal(b[1], f)
    (tmp_path / "big.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999999\n")
    with pytest.raises(ValueError, match=r"big\.off: bad vertex index in the OFF faces"):
        read_mesh(tmp_path / "big.off")  # not clipped to 2**63 - 1 and reported as that


def test_glb_scene_is_read_with_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from curvature.generate import grid_torus

    v, f = icosphere(2)
    trimesh.Trimesh(v, f, process=False).export(tmp_path / "s.glb")
    rv, rf = read_mesh(tmp_path / "s.glb")
    assert np.array_equal(rf, f) and np.abs(rv - v).max() < 1e-7  # float32 in the file
    scene = trimesh.Scene([trimesh.Trimesh(v, f, process=False), trimesh.Trimesh(*grid_torus(6, 4), process=False)])
    scene.export(tmp_path / "two.glb")
    rv, rf = read_mesh(tmp_path / "two.glb")  # the scene's meshes, concatenated
    assert rv.shape == (162 + 24, 3) and rf.shape == (320 + 48, 3)
    k, st = vertex_curvature(rv, rf, "defect", return_status=True)
    assert not (st & (VertexStatus.BOUNDARY | VertexStatus.NON_MANIFOLD)).any()
    assert k.sum() == pytest.approx(4 * np.pi, abs=1e-5)  # chi = 2 + 0
    data = (tmp_path / "s.glb").read_bytes()
    for n in (10, len(data) // 2, len(data) - 1):
        (tmp_path / "cut.glb").write_bytes(data[:n])
        with pytest.raises(ValueError, match=r"cut\.glb: "):
            read_mesh(tmp_path / "cut.glb")


def test_ply_point_cloud_has_no_triangles(tmp_path):
    p = tmp_path / "cloud.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "end_header\n0 0 0\n1 0 0\n0 1 0\n")
    with pytest.raises(ValueError, match=r"cloud\.ply: the file holds no triangles"):
        read_mesh(p)


def test_merge_tolerance_must_be_small_against_the_edges(tmp_path):
    v, f = icosphere(3)  # edges about 0.16
    with pytest.raises(ValueError, match=r"tol: 0.1 is not small against the edges \(median edge length 0.157\)"):
        merge_duplicate_vertices(v, f, tol=0.1)
    with pytest.raises(ValueError, match="not small against the edges"):
        merge_duplicate_vertices(v, f, tol=1e300)
    assert merge_duplicate_vertices(v, f, tol=1e-3)[0].shape == v.shape


# --- reading and writing (from the second hostile-input audit, issue 11: each test failed without its fix) -----------


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
TETRA_FACES = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def test_obj_with_byte_order_mark_keeps_its_first_vertex(tmp_path):
    # Before: the BOM made line 1 '\ufeffv ...', silently skipped: every index shifted by one and,
    # with a spare vertex at the end, a wrong mesh was read without any error.
    p = tmp_path / "bom.obj"
    p.write_bytes(b"\xef\xbb\xbf" + (TETRA + "v 5 5 5\n" + TETRA_FACES).encode())
    V, F = read_mesh(p)
    assert V.shape == (5, 3)
    np.testing.assert_array_equal(V[0], [0, 0, 0])
    np.testing.assert_array_equal(F[0], [0, 2, 1])


def test_off_with_byte_order_mark(tmp_path):
    p = tmp_path / "bom.off"
    p.write_bytes(b"\xef\xbb\xbfOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    V, F = read_mesh(p)
    assert V.shape == (3, 3) and F.tolist() == [[0, 1, 2]]


def test_off_vertex_lines_of_unequal_length_are_not_reflowed(tmp_path):
    # Before: "0 0 0 1" and "1 0" have 6 numbers in all, so the fast path read (0,0,0), (1,1,0):
    # a silently wrong vertex.  The line-by-line path names the bad line.
    p = tmp_path / "mix.off"
    p.write_text("OFF\n3 1 0\n0 0 0 1\n1 0\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"mix.off: vertex 1 \('1 0'\) needs 3 coordinates"):
        read_mesh(p)


def test_off_face_records_of_unequal_length_are_not_reflowed(tmp_path):
    # "3 0 1 2 3" (an extra number) then "3 1 2" (one index missing): 8 numbers, read as two faces
    # (0,1,2) and (3,1,2) before.
    p = tmp_path / "mixf.off"
    p.write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2 3\n3 1 2\n")
    with pytest.raises(ValueError, match=r"face record 1 \('3 1 2'\): fewer indices than its size"):
        read_mesh(p)


def test_off_token_counts_match_split():
    from curvature._cells import tokens_per_line as _tokens_per_line

    lines = ["", " a  b ", "c", "\tx\ty z\r", "1\x0b2"]
    assert _tokens_per_line(lines).tolist() == [len(s.split()) for s in lines]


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
    V, F = icosphere(0)
    p = tmp_path / "w.ply"
    with pytest.raises(ValueError, match=rf"^{p}: faces: .*{match}"):
        write_vertex_values(p, V, faces(F), {"G1": np.ones(len(V))})
    assert not p.exists() and list(tmp_path.iterdir()) == []


def test_write_refuses_complex_values_and_flat_vertices(tmp_path):
    V, F = icosphere(0)
    p = tmp_path / "w.csv"
    with pytest.raises(ValueError, match=r"w.csv: values\['G1'\]: expected real numbers, got dtype complex128"):
        write_vertex_values(p, V, F, {"G1": np.ones(len(V)) * (1 + 1j)})  # was: imaginary part dropped
    with pytest.raises(ValueError, match=r"w.csv: vertices: expected shape \(V, 3\), got shape \(12, 2\)"):
        write_vertex_values(p, V[:, :2], F, {"G1": np.ones(len(V))})  # was: IndexError
    write_vertex_values(p, V, F.astype(np.uint64), {"flag": np.ones(len(V), dtype=bool)})
    assert p.read_text().splitlines()[1].split(",")[4] == "1.0"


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

    V, F = icosphere(1)
    p = tmp_path / "s.ply"
    write_vertex_values(p, V, F, {})
    monkeypatch.setattr(trimesh, "load", swallowing_load)
    with pytest.raises(KeyboardInterrupt):
        read_mesh(p)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    monkeypatch.setattr(trimesh, "load", real_load)
    assert read_mesh(p)[0].shape == V.shape


PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n")


@pytest.mark.parametrize("body, face", [("4 0 1 2\n3 0 2 3\n", 0), ("3 0 1 2\n2 0 2 3\n", 1),
                                        ("3 0 1 2\n3 0 2 3 1\n", 1)])
def test_ascii_ply_list_count_must_match_its_record(tmp_path, body, face):
    # Before: trimesh ignored the count of equally long records: '4 0 1 2' was read as triangle 0 1 2.
    p = tmp_path / "c.ply"
    p.write_text(PLY_HEAD + body)
    says = r"its list count says \d indices, the record holds"
    with pytest.raises(ValueError, match=rf"c.ply: face {face} \('.*'\): {says}"):
        read_mesh(p)


def test_ascii_ply_good_lists_still_read(tmp_path):
    p = tmp_path / "g.ply"
    p.write_text(PLY_HEAD + "3 0 1 2\n3 0 2 3\n")
    assert read_mesh(p)[1].tolist() == [[0, 1, 2], [0, 2, 3]]
