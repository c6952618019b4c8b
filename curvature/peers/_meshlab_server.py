"""MeshLab's filters in a lean process of their own, which forks one child per call.

MeshLab aborts the process that runs its quadric fitting on some meshes, so every call runs in a child process
that only costs the child (:func:`curvature.peers.meshlab._meshlab`).  Forking the caller itself costs page-table
work in proportion to what the caller has mapped, once at the fork and once at the child's exit: about 25 ms for a
process that has imported pandas, trimesh, VTK and libigl, against about 4 ms for one that has imported numpy and
pymeshlab only (measured here, Python 3.11, Linux).  So the caller starts this file once, as a fresh interpreter
(``python -c <this file's text> <socket fd> <sys.path as JSON>``), and this server forks a child for each call:
every call still starts from the same clean state (no call sees what an aborted or corrupted one left), and no
call pays for the caller's size.

This file is the server's whole program: it imports the standard library, numpy and pymeshlab, and nothing of
``curvature`` (the caller runs the text of the file, so the package is never imported there).  The caller's side
is :class:`curvature.peers.meshlab.MeshLabServer`.

Protocol
--------
* The caller starts the server in a session of its own (a Ctrl-C in the terminal reaches the caller alone, which
  decides what it ends), passing one end of a Unix socket pair (the control socket) and its ``sys.path`` (so that
  the server imports the same pymeshlab).  The server imports numpy and pymeshlab, then sends ``b"r"`` and one
  line, :func:`identity`; the caller uses the server only if that line is its own.
* Control messages are :data:`FRAME` bytes (:func:`frame`).  For a call the caller sends :data:`CALL` with one
  end of a new socket pair attached (``SCM_RIGHTS``); the server forks a child that owns that end, and closes its
  own copy.
* The child sends ``("pid", pid)``, receives ``(v, f, job)`` and answers ``("ok", values)``, ``("refused",
  reason)`` (the filter declined the mesh) or ``("error", reason)``, each a
  :class:`multiprocessing.connection.Connection` message; an end of file instead of the answer means the child
  aborted.
* The caller then sends :data:`DONE` with the child's pid, or :data:`KILL` if it gave the call up (an exception,
  Ctrl-C among them, while it waited); the server waits for that child (after killing it).  A child is waited
  for only when the caller names it, so the pid the caller names is never another process's.
* End of file on the control socket means the caller has gone: the server kills its children and exits.

The server's and its children's standard output and error are the null device: MeshLab prints progress lines,
and an abort's "double free or corruption" (``LIBC_FATAL_STDERR_``) is reported by the caller as a warning.
"""

from __future__ import annotations

import os
import signal
import sys

READY = b"r"  # the server's first byte on the control socket: numpy and pymeshlab are imported
CALL = b"c"  # a call: its message carries the call's socket
KILL = b"k"  # the caller gave up a call: kill its child and wait for it
DONE = b"d"  # a call has its answer: wait for its child
FRAME = 9  # bytes of a control message: its kind and a child's pid (:func:`frame`)


def meshlab_values(v, f, job: tuple):
    """MeshLab's filter ``job = (filter name, keyword arguments)`` on one mesh, in this process; the vertex quality.

    It may abort the process: see :func:`curvature.peers.meshlab._meshlab`.  A ``scale`` keyword is a percentage
    (``pymeshlab.PercentageValue``).

    Parameters
    ----------
    v : (n, 3) float ndarray
    f : (m, 3) int ndarray
    job : (str, dict)

    Returns
    -------
    (n,) float64 ndarray
        The vertex quality the filter wrote.
    """
    import numpy as np
    import pymeshlab

    filt, kwargs = job
    kwargs = dict(kwargs)
    if "scale" in kwargs:
        kwargs["scale"] = pymeshlab.PercentageValue(float(kwargs["scale"]))
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f.astype(np.int32)))
    getattr(ms, filt)(**kwargs)
    m = ms.current_mesh()
    if m.vertex_number() != len(v):
        raise ValueError(f"MeshLab kept {m.vertex_number()} of {len(v)} vertices")
    return np.asarray(m.vertex_scalar_array(), dtype=np.float64)


def answer(conn, v, f, job: tuple) -> None:
    """Send the caller ``("ok", values)``, ``("refused", reason)`` or ``("error", reason)`` for one call."""
    try:
        conn.send(("ok", meshlab_values(v, f, job)))
    except BaseException as exc:  # noqa: BLE001 - reported to the caller in one line
        refused = type(exc).__name__ == "PyMeshLabException"  # the filter declined this mesh (non-manifold, ...)
        conn.send(("refused" if refused else "error", " ".join(f"{type(exc).__name__}: {exc}".split())))


def _child(fd: int) -> None:
    from multiprocessing.connection import Connection

    signal.signal(signal.SIGCHLD, signal.SIG_DFL)  # the filter's own children, if any, are its to wait for
    conn = Connection(fd)
    conn.send(("pid", os.getpid()))
    v, f, job = conn.recv()
    answer(conn, v, f, job)
    conn.close()


def frame(kind: bytes, pid: int = 0) -> bytes:
    """One control message (:data:`FRAME` bytes): its kind (:data:`CALL`, :data:`KILL`, :data:`DONE`), a pid."""
    return kind + pid.to_bytes(8, "little")


def serve(ctrl_fd: int) -> None:
    """Fork a child for each call received on the control socket `ctrl_fd`, until the caller closes it."""
    import socket
    from multiprocessing import connection  # noqa: F401 - imported once here, not in every child

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the caller decides what a Ctrl-C ends (KILL)
    ctrl = socket.socket(fileno=ctrl_fd)
    import numpy  # noqa: F401 - imported once here, not in every child
    import pymeshlab

    ctrl.sendall(READY + identity(pymeshlab) + b"\n")
    children: set[int] = set()  # forked, not yet waited for: a pid the caller names is one of ours, never reused
    while True:
        msg, fds = b"", []
        while len(msg) < FRAME:
            part, got, _, _ = socket.recv_fds(ctrl, FRAME - len(msg), 1)
            if not part:  # the caller has gone: so do its calls in progress, and this server
                for pid in children:
                    _kill(pid)
                os._exit(0)
            msg, fds = msg + part, fds + list(got)
        kind, pid = msg[:1], int.from_bytes(msg[1:], "little")
        if kind == CALL:
            for fd in fds:
                try:
                    child = os.fork()
                except OSError:  # no child: the caller sees the end of file before the child's first message
                    child = -1
                if child == 0:
                    status = 1
                    try:
                        ctrl.close()
                        _child(fd)
                        status = 0
                    finally:
                        os._exit(status)  # no interpreter shutdown in a child: nothing of it is ours to clean up
                os.close(fd)
                if child > 0:
                    children.add(child)
        elif kind in (KILL, DONE) and pid in children:
            if kind == KILL:
                _kill(pid)
            os.waitpid(pid, 0)
            children.discard(pid)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def identity(pymeshlab) -> bytes:
    """What the caller checks before it uses the server: the same Python, numpy and pymeshlab files (one line)."""
    import json

    import numpy

    here = os.path.dirname(os.path.realpath(pymeshlab.__file__))
    built = sorted(name for name in os.listdir(here) if name.startswith("pmeshlab"))
    stats = [(name, os.stat(os.path.join(here, name)).st_mtime_ns) for name in built]
    return json.dumps([sys.version, numpy.__version__, here, stats]).encode()


if __name__ == "__main__":
    import json

    sys.path[:] = json.loads(sys.argv[2])
    serve(int(sys.argv[1]))
