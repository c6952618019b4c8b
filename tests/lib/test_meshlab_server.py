"""The MeshLab server (curvature/peers/_meshlab_server.py, curvature.peers.meshlab.MeshLabServer): every MeshLab call
runs in a child of a lean process, with the values a child of this process gives, and the server lives and dies with
its caller: started on first use and again after it died, a forked caller's own, gone when its caller is.

What MeshLab's values are (signs, aborts, refusals, the bisection over components) is tests/lib/test_peers.py's.
"""

from __future__ import annotations

import ast
import contextlib
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import curvature
from curvature.generate import random_sphere
from tests.processes import alive, wait_gone

#: A scheme of each kind of MeshLab filter whose values do not depend on the process that runs it.
SCHEMES = ("meshlab_H", "meshlab_meyer_K", "meshlab_taubin_K", "meshlab_nc_H", "meshlab_sdq_H")
#: APSS's values move with the state of the process that runs it: the same within one process, but between a child
#: of the server and a child of this pytest worker they differ, by 1e-6 relative at most vertices and up to 2.6e-5
#: at one vertex in one run of 14 (measured on this sphere; it is a single-precision fit).  No bound on rounding is
#: honest there, so APSS is checked to 1e-3, which catches a wrong filter, factor or sign, not rounding.
APSS = ("meshlab_apss_K", "meshlab_apss_H")
OCTAHEDRON = (np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float),
              np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]))


#: The lifecycle tests read process states from /proc (Linux).
NEEDS_PROC = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process states from /proc")


@pytest.fixture(scope="module")
def ml():
    pytest.importorskip("pymeshlab")
    from curvature.peers import meshlab

    return meshlab


@pytest.fixture
def server_only(ml, monkeypatch):
    """The process's server, with the fallback (a child of this process) made an error."""

    def forbidden(*args):
        raise AssertionError("MeshLab ran in a child of this process, not of the server")

    monkeypatch.setattr(ml, "_forked_here", forbidden)
    return ml.SERVER


@pytest.fixture
def no_server(ml, monkeypatch):
    """A server that cannot start: every call falls back to a child of this process."""
    server = ml.MeshLabServer()
    server._failed = True
    monkeypatch.setattr(ml, "SERVER", server)
    return server


def _values(names, v, f) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {name: curvature.vertex_curvature(v, f, name) for name in names}


def _same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_the_server_gives_the_bits_of_a_child_of_this_process(ml, monkeypatch):
    v, f = random_sphere(400, 3)
    ours = _values(SCHEMES + APSS, v, f)
    assert ml.SERVER._proc is not None and ml.SERVER._proc.poll() is None  # the server ran them
    server = ml.MeshLabServer()
    server._failed = True
    monkeypatch.setattr(ml, "SERVER", server)
    theirs = _values(SCHEMES + APSS, v, f)
    assert server._proc is None
    for name in APSS:
        np.testing.assert_allclose(ours.pop(name), theirs.pop(name), rtol=1e-3, err_msg=name)
    _same(ours, theirs)


def test_an_abort_costs_the_child_only(ml, server_only):
    v, f = random_sphere(400, 4)
    before = _values(["meshlab_H"], v, f)
    pid = server_only._proc.pid
    with pytest.warns(RuntimeWarning, match="aborted"):
        k = curvature.vertex_curvature(*OCTAHEDRON, "meshlab_K")
    assert np.isnan(k).all()
    assert server_only._proc.pid == pid and server_only._proc.poll() is None  # the same server lives on
    _same(before, _values(["meshlab_H"], v, f))


@pytest.mark.slow  # two servers started again
@NEEDS_PROC
@pytest.mark.parametrize("reaped", [True, False], ids=["found-dead", "dies-unnoticed"])
def test_a_dead_server_is_started_again(ml, server_only, reaped):
    """Killed and reaped, the next call sees it dead and starts another; killed but not yet reaped, the call's
    message is lost with it, and the call starts another and runs there (not an abort)."""
    v, f = random_sphere(400, 5)
    before = _values(["meshlab_H"], v, f)
    old = server_only._proc
    old.kill()
    if reaped:
        old.wait()
    else:
        assert not wait_gone([old.pid], 20.0)  # a zombie: dead, not waited for (poll() would reap it: watch /proc)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no "aborted"
        _same(before, _values(["meshlab_H"], v, f))
    assert server_only._proc is not old and server_only._proc.poll() is None and old.returncode is not None


def test_threads_share_the_server(ml, server_only):
    meshes = [random_sphere(200 + 50 * i, 10 + i) for i in range(4)]
    alone = [_values(["meshlab_H", "meshlab_meyer_K"], v, f) for v, f in meshes]
    got: dict = {}

    def work(i):
        got[i] = _values(["meshlab_H", "meshlab_meyer_K"], *meshes[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(meshes))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, values in enumerate(alone):
        _same(values, got[i])


def _in_forked_child(conn, v, f):
    from curvature.peers import meshlab

    assert meshlab.SERVER._proc is None  # forgotten at the fork
    values = _values(["meshlab_H"], v, f)
    conn.send((values, meshlab.SERVER._proc.pid, os.getpid()))
    conn.close()


@pytest.mark.slow  # a forked pytest worker starting a server of its own
@NEEDS_PROC
def test_a_forked_caller_starts_a_server_of_its_own(ml, server_only):
    v, f = random_sphere(400, 6)
    before = _values(["meshlab_H"], v, f)
    pid = server_only._proc.pid
    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # Python >= 3.12: fork of a threaded process
        child = ctx.Process(target=_in_forked_child, args=(send, v, f))
        child.start()
    send.close()
    values, child_server, child_pid = recv.recv()
    child.join(timeout=60)
    assert child.exitcode == 0
    _same(before, values)
    assert child_pid != os.getpid() and child_server != pid
    assert not wait_gone([child_server], 20.0), "the forked caller's server outlived it"
    assert server_only._proc.pid == pid
    _same(before, _values(["meshlab_H"], v, f))  # this process's server was not disturbed


@pytest.mark.parametrize("why", ["no executable", pytest.param("another pymeshlab", marks=pytest.mark.slow),
                                 pytest.param("a longer identity", marks=pytest.mark.slow)])  # slow: starts one
def test_without_a_server_a_child_of_this_process_computes_the_values(ml, monkeypatch, why):
    """Without a server the values are the same, and deciding so is quick: an impostor whose identity line is
    shorter than this process's is refused when its line ends, not after START_TIMEOUT."""
    v, f = random_sphere(400, 7)
    before = _values(["meshlab_H"], v, f)
    server = ml.MeshLabServer()
    monkeypatch.setattr(ml, "SERVER", server)
    if why == "no executable":
        monkeypatch.setattr(sys, "executable", "")
    else:  # the fresh interpreter reports another identity: it is killed, not used
        other = b'["another", "pymeshlab"]' if why == "another pymeshlab" else b'["' + b"x" * 20000 + b'"]'
        monkeypatch.setattr(ml, "_identity", lambda pymeshlab: other)
    server.START_TIMEOUT = 30.0
    t0 = time.monotonic()
    _same(before, _values(["meshlab_H"], v, f))
    assert time.monotonic() - t0 < 15  # not the start timeout
    assert server._failed and server._proc is None and server._ctrl is None


@pytest.mark.slow  # a 200000-vertex call
@NEEDS_PROC
def test_a_call_given_up_has_its_child_killed(ml, server_only, monkeypatch):
    """An exception while the call waits for its answer (here a KeyboardInterrupt, as a Ctrl-C in a notebook gives)
    kills the call's child at once, instead of leaving it to finish a filter nobody waits for; the server goes on."""
    from multiprocessing.connection import Connection

    v, f = random_sphere(200000, 2)
    job = (ml._ML_PRINCIPAL, {"method": "Quadric Fitting", "autoclean": False, "curvcolormethod": "Mean Curvature"})
    t0 = time.monotonic()
    assert server_only.call(v, f, job)[0] == "ok"
    busy = time.monotonic() - t0
    pids, recv = [], Connection.recv

    def interrupted(self):
        out = recv(self)
        if isinstance(out, tuple) and out[0] == "pid":  # the child's first message; the answer is next
            pids.append(out[1])
            monkeypatch.setattr(Connection, "recv", lambda self: (_ for _ in ()).throw(KeyboardInterrupt))
        return out

    monkeypatch.setattr(Connection, "recv", interrupted)
    with pytest.raises(KeyboardInterrupt):
        server_only.call(v, f, job)
    monkeypatch.setattr(Connection, "recv", recv)
    t1 = time.monotonic()
    assert pids and not wait_gone(pids[:1], timeout=busy)
    assert time.monotonic() - t1 < busy / 2, "the child was not killed, it finished its filter"
    v, f = random_sphere(400, 9)
    _values(["meshlab_H"], v, f)  # and the same server goes on
    assert server_only._proc.poll() is None


@pytest.mark.slow  # a server stopped, waited out and replaced
@NEEDS_PROC
def test_a_server_that_stops_answering_is_replaced(ml, server_only, monkeypatch):
    """A server that forks no child within FORK_TIMEOUT (here: stopped with SIGSTOP) is killed and replaced; the
    call runs in the new one."""
    v, f = random_sphere(400, 8)
    before = _values(["meshlab_H"], v, f)
    old = server_only._proc
    monkeypatch.setattr(server_only, "FORK_TIMEOUT", 1.0)
    os.kill(old.pid, signal.SIGSTOP)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)  # no "aborted"
            _same(before, _values(["meshlab_H"], v, f))
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(old.pid, signal.SIGCONT)
    assert old.returncode == -signal.SIGKILL and server_only._proc is not old and server_only._proc.poll() is None


def test_the_server_program_imports_nothing_of_curvature():
    """It runs as ``python -c <its text>``: stdlib, numpy and pymeshlab only, and no relative import."""
    tree = ast.parse(Path(curvature.__file__).with_name("peers").joinpath("_meshlab_server.py").read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            assert node.level == 0, ast.unparse(node)
            found.add(node.module.split(".")[0])
        elif isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
    assert found - set(sys.stdlib_module_names) == {"numpy", "pymeshlab"}, found


@pytest.mark.slow  # four interpreters importing curvature and pymeshlab
@NEEDS_PROC
@pytest.mark.parametrize("end", ["exit", "SIGKILL", "Ctrl-C", "ignored Ctrl-C"])
def test_the_server_goes_with_its_caller(ml, end):
    """At exit the caller stops its server; killed, its server sees the control socket close, kills the call in
    progress and exits; a Ctrl-C (SIGINT to the caller's process group, which the server, in a session of its own,
    does not get) gives the caller's KeyboardInterrupt, its call's child killed and no process left behind; a caller
    that ignores SIGINT gets its call's values."""
    code = textwrap.dedent(f"""
        import sys, time
        import curvature, curvature.peers
        from curvature.generate import random_sphere
        from curvature.peers import meshlab
        v, f = random_sphere(400, 1)
        curvature.vertex_curvature(v, f, "meshlab_H")
        print(meshlab.SERVER._proc.pid, flush=True)
        if {end!r} == "exit":
            sys.exit(0)
        v, f = random_sphere(200000, 2)
        if {end!r} == "ignored Ctrl-C":
            import signal
            import numpy as np
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            print("busy", flush=True)
            print("nan", int(np.isnan(curvature.vertex_curvature(v, f, "meshlab_H")).sum()), flush=True)
            sys.exit(0)
        print("busy", flush=True)
        try:
            while True:
                curvature.vertex_curvature(v, f, "meshlab_H")
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        server = int(proc.stdout.readline())
        if end != "exit":
            assert proc.stdout.readline().strip() == "busy"
            children: list = []
            end_by = time.monotonic() + 30
            while not children and time.monotonic() < end_by:  # into a call: the server has a child
                time.sleep(0.05)
                children = Path(f"/proc/{server}/task/{server}/children").read_text().split()
            assert children, "no call in progress"
            if end.endswith("Ctrl-C"):
                os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
            else:
                proc.kill()
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if end in ("exit", "ignored Ctrl-C"):
        assert proc.returncode == 0, err
        assert not alive(server)  # stopped and waited for by the caller
        if end == "ignored Ctrl-C":
            assert out.splitlines()[-1] == "nan 0", out  # the call was not lost
        return
    if end == "Ctrl-C":
        assert proc.returncode == 130 and out.strip() == "interrupted", (proc.returncode, out, err)
    else:
        assert proc.returncode == -signal.SIGKILL
    assert not wait_gone([server], 20.0), f"the server {server} outlived its caller"
    for pid in map(int, children):
        assert not wait_gone([pid], 20.0), f"the call's child {pid} outlived the caller"
