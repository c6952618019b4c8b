"""MeshLab's curvature filters (pymeshlab), each run in a child process of a lean MeshLab server
(:class:`MeshLabServer`, :mod:`curvature.peers._meshlab_server`): principal-curvature methods, APSS and the discrete
(Meyer) curvatures.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import threading
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..schemes import Scheme
from ._common import BALL_SPANS_PIECES, PeerMesh, import_library, register, several_pieces
from ._meshlab_server import CALL as _CALL
from ._meshlab_server import DONE as _DONE
from ._meshlab_server import KILL as _KILL
from ._meshlab_server import READY as _READY
from ._meshlab_server import answer as _answer
from ._meshlab_server import frame as _frame
from ._meshlab_server import identity as _identity
from ._meshlab_server import meshlab_values as _meshlab_values

if TYPE_CHECKING:
    import socket
    import subprocess

__all__ = [
    "MESHLAB_METHOD", "MESHLAB_METHODS", "MESHLAB_SCALED", "MESHLAB_SCALE", "APSS_SCALE", "MESHLAB_ABORT",
    "MESHLAB_GIVE_UP", "make_meshlab_principal", "make_meshlab_apss", "meshlab_K", "meshlab_H", "meshlab_taubin_K",
    "meshlab_taubin_H", "meshlab_nc_K", "meshlab_nc_H", "meshlab_pca_K", "meshlab_pca_H", "meshlab_sdq_K",
    "meshlab_sdq_H", "meshlab_apss_K", "meshlab_apss_H", "meshlab_meyer_K", "meshlab_meyer_H",
]


# --- MeshLab (pymeshlab) -----------------------------------------------------------------------------------------
#: The method of MeshLab's principal-curvature filter used by ``meshlab_K`` / ``meshlab_H`` (its default).
MESHLAB_METHOD = "Quadric Fitting"
#: The methods of ``compute_curvature_principal_directions_per_vertex`` (pymeshlab 2025.07) -> name tag.
MESHLAB_METHODS = {"Quadric Fitting": "", "Taubin approximation": "taubin", "Normal Cycles": "nc",
                   "Principal Component Analysis": "pca", "Scale Dependent Quadric Fitting": "sdq"}
#: The methods that read the filter's ``scale`` (a percentage of the bounding-box diagonal; its default 10 %).
MESHLAB_SCALED = ("Principal Component Analysis", "Scale Dependent Quadric Fitting")
MESHLAB_SCALE = 10.0
#: Default ``filterscale`` of MeshLab's APSS curvature filter (a multiple of the local point spacing).
APSS_SCALE = 2.0
_ML_PRINCIPAL = "compute_curvature_principal_directions_per_vertex"
_ML_DISCRETE = "compute_scalar_by_discrete_curvature_per_vertex"
_ML_APSS = "compute_curvature_and_color_apss_per_vertex"


def _meshlab_child(conn, v, f, job) -> None:
    """The child forked from the caller itself (no server): answer one call, silenced."""
    import faulthandler
    import os

    faulthandler.disable()  # an abort here is expected and reported by the parent

    # an abort's "double free or corruption" goes to this child's stderr: silence it (the parent warns)
    os.environ["LIBC_FATAL_STDERR_"] = "1"
    # and its progress lines ("average vertex num in each fit") go to this child's stdout: silence that too
    with contextlib.suppress(OSError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.dup2(devnull, 1)
    try:
        _answer(conn, v, f, job)
    finally:
        conn.close()


class MeshLabServer:
    """The caller's side of :mod:`curvature.peers._meshlab_server`: a lean process that forks a child per call.

    The server is started on first use (about 0.3 s: an interpreter importing numpy and pymeshlab), in a session of
    its own, and again if it has died or stopped answering; it exits, killing any call in progress, when this
    process closes its control socket (at exit, or :meth:`stop`).  Calls from several threads each get a child of
    their own; a call given up (an exception while it waits, Ctrl-C among them) has its child killed.  A process
    forked from this one starts its own server when it needs one.  If the server cannot be started (no usable
    ``sys.executable``, a frozen application, a pymeshlab the fresh interpreter cannot import, another Python,
    numpy or pymeshlab than this process's, ...), :meth:`call` returns None and :func:`_meshlab_forked` forks this
    process instead, for the rest of this process: the same values, at this process's fork cost.
    """

    #: Seconds the server may take to import numpy and pymeshlab.
    START_TIMEOUT = 60.0
    #: Seconds a call may wait for its child's first message before the server is taken as hung (killed, restarted).
    FORK_TIMEOUT = 30.0

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._proc: subprocess.Popen | None = None
        self._ctrl: socket.socket | None = None
        self._starting: socket.socket | None = None  # the control socket of a server being started
        self._failed = False
        self._hooked = False
        self._inherited: list = []  # servers of the process this one was forked from: not ours to wait for

    def call(self, v: np.ndarray, f: np.ndarray, job: tuple) -> tuple[str, object] | None:
        """``(status, payload)`` of MeshLab's filter `job` on ``(v, f)``, computed in a child of the server.

        `status` is ``"ok"`` (payload: the values), ``"refused"`` or ``"error"`` (payload: the reason) or
        ``"abort"`` (the child died before answering).  None: no server could be started.
        """
        import socket
        import sys
        from multiprocessing.connection import Connection

        f = np.ascontiguousarray(f, dtype=np.int32)  # what MeshLab takes (fewer than 2^31 vertices: _meshlab)
        for _ in range(2):  # a server found dead or hung is started again, once
            ctrl = self._control()
            if ctrl is None:
                return None
            ours, theirs = socket.socketpair()
            conn = Connection(ours.detach())
            child = None
            try:
                try:
                    with self._lock:
                        socket.send_fds(ctrl, [_frame(_CALL)], [theirs.fileno()])
                except OSError:
                    self._dead(ctrl)
                    continue
                finally:
                    # macOS may drop a socket closed before the server received it (CPython bpo-14669): there it is
                    # kept open until the child's first message, which the bounded wait below allows
                    if sys.platform != "darwin":
                        theirs.close()
                child = self._first_message(conn, ctrl)
                if child is None:  # the server died or hung before forking
                    self._dead(ctrl, kill=True)
                    continue
                theirs.close()
                try:
                    conn.send((v, f, job))
                    answer = conn.recv()
                except (EOFError, OSError):
                    answer = ("abort", None)
                self._tell(ctrl, _DONE, child)
                child = None
                return answer
            finally:
                theirs.close()
                conn.close()
                if child is not None:  # given up while it ran (an exception here, Ctrl-C among them)
                    self._tell(ctrl, _KILL, child)
        return None

    def stop(self) -> None:
        """Close the control socket and wait for the server to exit (it is started again by the next call)."""
        with self._lock:
            self._close()

    def _first_message(self, conn, ctrl) -> int | None:
        """The pid the call's child sends first; None if the server died, or sent nothing in :data:`FORK_TIMEOUT`."""
        import time

        end = time.monotonic() + self.FORK_TIMEOUT
        while time.monotonic() < end:
            try:
                if conn.poll(0.05):
                    tag, pid = conn.recv()
                    return int(pid) if tag == "pid" else None
            except (EOFError, OSError):
                return None
            proc = self._proc
            if self._ctrl is not ctrl or proc is None or proc.poll() is not None:
                return None
        return None

    def _tell(self, ctrl, kind: bytes, pid: int) -> None:
        import socket

        with self._lock, contextlib.suppress(OSError):  # a dead server has nothing left to wait for
            if self._ctrl is ctrl:
                socket.send_fds(ctrl, [_frame(kind, pid)], [])

    def _control(self) -> socket.socket | None:
        with self._lock:
            if self._proc is not None and self._proc.poll() is not None:
                self._close()
            if self._ctrl is None and not self._failed:
                self._failed = not self._start()
            return self._ctrl

    def _start(self) -> bool:  # with the lock held
        import json
        import socket
        import subprocess
        import sys
        from pathlib import Path

        if not sys.executable or getattr(sys, "frozen", False):  # a frozen application's executable is not Python
            return False
        try:
            code = Path(__file__).with_name("_meshlab_server.py").read_text(encoding="utf-8")
        except OSError:
            return False
        if not self._hooked:  # at exit the server is stopped; a forked child forgets it (and one being started)
            atexit.register(self.stop)
            os.register_at_fork(after_in_child=self._after_fork_in_child)
            self._hooked = True
        import pymeshlab  # imported by the adapter already (import_library)

        expected = _READY + _identity(pymeshlab) + b"\n"
        ours, theirs = socket.socketpair()
        self._starting = ours
        path = [str(p) for p in sys.path if isinstance(p, (str, os.PathLike))]  # the caller's pymeshlab
        proc = None
        try:
            try:
                proc = subprocess.Popen([sys.executable, "-c", code, str(theirs.fileno()), json.dumps(path)],
                                        pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        env={**os.environ, "LIBC_FATAL_STDERR_": "1"}, start_new_session=True)
            except (OSError, ValueError):
                return False
            finally:
                theirs.close()
            ours.settimeout(self.START_TIMEOUT)
            got = b""
            with contextlib.suppress(OSError):  # a timeout, or the server gone
                while not got.endswith(b"\n") and len(got) <= len(expected) and (chunk := ours.recv(65536)):
                    got += chunk
            if got != expected:  # not started, or another Python, numpy or pymeshlab than this process's
                return False
            ours.settimeout(None)
            self._proc, self._ctrl = proc, ours
            proc = ours = None  # kept
            return True
        finally:
            self._starting = None
            if ours is not None:
                ours.close()
            if proc is not None:  # not kept (refused, or an exception such as Ctrl-C while it started)
                proc.kill()
                proc.wait()

    def _dead(self, ctrl: socket.socket, kill: bool = False) -> None:
        with self._lock:
            if self._ctrl is ctrl:
                if kill and self._proc is not None:
                    self._proc.kill()
                self._close()

    def _close(self) -> None:  # with the lock held
        import subprocess

        if self._ctrl is not None:
            self._ctrl.close()
            self._ctrl = None
        if self._proc is not None:
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
            self._proc = None

    def _after_fork_in_child(self) -> None:
        self._lock = threading.Lock()
        for sock in (self._ctrl, self._starting):
            if sock is not None:  # the server exits when the parent closes its end, whatever this child does
                sock.close()
        self._inherited.append(self._proc)
        self._proc = self._ctrl = self._starting = None


#: The server of this process (:class:`MeshLabServer`).
SERVER = MeshLabServer()


#: Why a MeshLab value can be NaN for a whole connected component (its filter aborted the process that ran it,
#: or refused the mesh).
MESHLAB_ABORT = ("MeshLab's filter aborted (Quadric Fitting does on some meshes with valence-4 vertices, e.g. the "
                 "octahedron, on every valence-4 one-ring fan and on some fans with a gap) or refused the mesh "
                 "(e.g. 'not 2-manifold faces'); values set to NaN")


def _meshlab_forked(v: np.ndarray, f: np.ndarray, job: tuple, reasons: list):
    """MeshLab's values on one mesh, computed in a child process (of :data:`SERVER`, or else of this process); None
    if the child aborted or the filter refused."""
    res = SERVER.call(v, f, job)
    status, payload = res if res is not None else _forked_here(v, f, job)
    if status == "error":
        raise RuntimeError(payload)
    if status == "refused":
        reasons.append(payload)
    return payload if status == "ok" else None


def _forked_here(v: np.ndarray, f: np.ndarray, job: tuple) -> tuple[str, object]:
    """``(status, payload)`` of one call in a child forked from this process (:meth:`MeshLabServer.call`)."""
    import multiprocessing
    import warnings

    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # Python >= 3.12: fork of a threaded process
        proc = ctx.Process(target=_meshlab_child, args=(send, v, f, job), daemon=True)
        proc.start()
    send.close()
    try:
        return recv.recv()
    except EOFError:
        return "abort", None
    finally:
        recv.close()
        proc.join()


#: An aborting group of at least this many connected components whose two halves both abort is given up
#: (NaN) instead of being split further.
MESHLAB_GIVE_UP = 16


def _meshlab_by_components(v: np.ndarray, f: np.ndarray, job: tuple, reasons: list) -> tuple[np.ndarray, int]:
    """After an abort: the values per group of connected components, bisecting the groups that abort.

    Returns the values (NaN on the components of aborting groups) and the
    number of such components.  A group of :data:`MESHLAB_GIVE_UP` or more
    components whose two halves both abort is not split further.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(v)
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]]])
    _, label = connected_components(coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n)),
                                    directed=False)
    face_label = label[f[:, 0]]
    out = np.full(n, np.nan)
    lost = [0]

    def run(group):
        keep = np.isin(face_label, group)
        used = np.unique(f[keep])
        compact = np.zeros(n, dtype=np.int64)
        compact[used] = np.arange(used.size)
        vals = _meshlab_forked(np.ascontiguousarray(v[used]), np.ascontiguousarray(compact[f[keep]]), job, reasons)
        if vals is not None:
            out[used] = vals
        return vals is not None

    def bisect(group):  # `group` is known to abort
        if len(group) == 1:
            lost[0] += 1
            return
        left, right = group[: len(group) // 2], group[len(group) // 2:]
        ok_left, ok_right = run(left), run(right)
        if not ok_left and not ok_right and len(group) >= MESHLAB_GIVE_UP:
            lost[0] += len(group)
            return
        for ok, half in ((ok_left, left), (ok_right, right)):
            if not ok:
                bisect(half)

    groups = np.unique(label[f.ravel()])
    if groups.size > 1:
        bisect(groups)
    else:
        lost[0] = 1
    return out, lost[0]


def _meshlab(V, F, job: tuple, who: str, normalise=None) -> np.ndarray:
    """Run one MeshLab filter in a child process where the platform has ``fork`` (Linux, macOS): a child of the
    MeshLab server (:class:`MeshLabServer`), or else of this process.

    MeshLab's quadric fitting aborts the whole process on some meshes ("double
    free or corruption"), and every principal-curvature method refuses a mesh
    with a non-manifold edge; in a child either only costs the child.  The mesh
    is then split into its connected components, bisecting the groups that fail,
    so that one bad component (a degenerate ring in a batch of fans) does not
    cost the others their values; the components of failing groups get NaN,
    with a RuntimeWarning saying why (:data:`MESHLAB_ABORT`).  Without ``fork``
    the filter runs in this process.

    Parameters
    ----------
    job : (str, dict)
        The pymeshlab filter and its keyword arguments; the result is the vertex quality.
    normalise : callable, optional
        ``normalise(values (nU,), v, f) -> (nU,)`` on the compacted mesh (Normal Cycles' area).
    """
    import multiprocessing
    import warnings

    import_library("pymeshlab", who)
    # MeshLab aborts on unreferenced vertices and on faces with two coincident corners: it sees neither
    m = PeerMesh(V, F, drop_coincident=True)
    if m.empty:
        return m.nan()
    if len(m.v) >= 2**31:
        raise ValueError(f"MeshLab takes at most 2^31 - 1 vertices, got {len(m.v)}")
    if ("scale" in job[1] or job[0] == _ML_APSS) and several_pieces(m.f, len(m.v)):
        warnings.warn(f"{who}: {BALL_SPANS_PIECES}", RuntimeWarning, stacklevel=3)
        return m.nan()
    if "fork" not in multiprocessing.get_all_start_methods():
        vals = _meshlab_values(m.v, m.f, job)
    else:
        reasons: list[str] = []
        vals = _meshlab_forked(m.v, m.f, job, reasons)
        if vals is None:
            vals, lost = _meshlab_by_components(m.v, m.f, job, reasons)
            why = f" ({reasons[0]})" if reasons else ""
            warnings.warn(f"{who}: {MESHLAB_ABORT} on {lost} connected component(s){why}", RuntimeWarning,
                          stacklevel=3)
    if normalise is not None:
        vals = normalise(vals, m.v, m.f)
    return m.expand(vals)


def _double_mixed_area(power: int):
    """Normal Cycles' normalisation: divide by ``(2 A_mixed)**power`` (NaN where the mixed area is not positive)."""

    def normalise(vals, v, f):
        from ..mesh import vertex_curvature

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            area = np.asarray(vertex_curvature(v, f, "area_mixed"), dtype=np.float64)
        with np.errstate(all="ignore"):
            return np.where(area > 0, vals / (2.0 * area) ** power, np.nan)

    return normalise


def make_meshlab_principal(method: str = MESHLAB_METHOD, *, scale: float | None = None,
                           suffix: str | None = None) -> dict[str, Scheme]:
    """Register ``K`` and ``H`` of MeshLab's principal-curvature filter for one method (and scale).

    ``compute_curvature_principal_directions_per_vertex(method=..., curvcolormethod="Gaussian Curvature" / "Mean
    Curvature")`` in pymeshlab, single precision.  The quality MeshLab writes is ``K1 K2`` and ``(K1 + K2) / 2``
    (checked against its "Min" and "Max" colours), signed by its vertex normal (positive on an outward sphere).

    ``"Quadric Fitting"`` (default; ``meshlab_K`` / ``meshlab_H``)
        a quadric fitted to the one-ring, pointwise.
    ``"Taubin approximation"`` (``meshlab_taubin_*``)
        Taubin 1995: the tensor ``sum_i w_i k_i T_i T_i^t`` of the directional curvatures
        ``k_i = 2 N.(x - x_i) / |x - x_i|^2`` over the one-ring, area weights summing to 1; pointwise.
        Registered ``start_dependent``: vcglib's weight of the first neighbour reads
        ``vertices[(i - 1) % size]`` with an unsigned ``i = 0`` (not the last neighbour), so the value
        depends on where MeshLab starts the ring (measured: a cyclic shift of a fan changes it).
    ``"Normal Cycles"`` (``meshlab_nc_*``)
        Cohen-Steiner & Morvan 2003: the eigenvalues of ``sum_e beta_e |e| e e^T`` over the spokes ``e`` of the
        vertex (``beta_e`` the signed dihedral angle).  MeshLab returns them unnormalised, i.e. *integrated*
        over a region of about twice the vertex's area (each spoke is counted at both ends: the trace is
        ``2 sum beta |e| ~ 4 H A``).  We divide ``H`` by ``2 A_mixed`` and ``K`` by ``(2 A_mixed)^2`` (the
        built-in ``area_mixed``): on an icosphere the raw ``H / A_mixed`` is 1.999 (median, level 4).
    ``"Principal Component Analysis"`` (``meshlab_pca_*``)
        Yang et al. 2006: from the eigenvalues of the covariance of Monte-Carlo samples within a ball of radius
        ``scale`` % of the bounding-box diagonal.  On the unit sphere MeshLab's values are not curvatures
        (median H about -600 at the default 10 %, and not 1 at any scale we tried): registered as shipped.
    ``"Scale Dependent Quadric Fitting"`` (``meshlab_sdq[_s<scale>]_*``)
        a quadric fitted to the vertices within ``scale`` % of the bounding-box diagonal.

    Parameters
    ----------
    method : str
        One of :data:`MESHLAB_METHODS`.
    scale : float, optional
        Only for :data:`MESHLAB_SCALED` methods: the filter's ``scale`` in percent of the bounding-box diagonal
        (of the mesh passed: on a batch of disjoint patches, of the batch); default :data:`MESHLAB_SCALE`.
    suffix : str, optional
        Name part after ``meshlab``; default from the method tag and, if not the default, the scale.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"`` -> the registered records.
    """
    if method not in MESHLAB_METHODS:
        raise ValueError(f"make_meshlab_principal: method must be one of {', '.join(map(repr, MESHLAB_METHODS))}, "
                         f"got {method!r}")
    if scale is not None:
        if method not in MESHLAB_SCALED:
            raise ValueError(f"make_meshlab_principal: method {method!r} has no scale (only "
                             f"{' and '.join(MESHLAB_SCALED)})")
        scale = float(scale)
        if not (np.isfinite(scale) and 0 < scale <= 100):
            raise ValueError(f"make_meshlab_principal: scale must be a percentage in (0, 100], got {scale!r}")
        if scale == MESHLAB_SCALE:
            scale = None
    tag = MESHLAB_METHODS[method]
    if suffix is None:
        suffix = (f"_{tag}" if tag else "") + (f"_s{scale:g}" if scale is not None else "")
    base = f"meshlab{suffix}"
    pct = MESHLAB_SCALE if scale is None else scale
    where = f" (scale {pct:g} % of the bounding-box diagonal)" if method in MESHLAB_SCALED else ""
    ref = f"MeshLab compute_curvature_principal_directions_per_vertex, method '{method}'{where} (pymeshlab)"
    kwargs = {"method": method, "autoclean": False}
    if method in MESHLAB_SCALED:
        kwargs["scale"] = pct

    def quantity(q: str):
        name = f"{base}_{q}"
        job = (_ML_PRINCIPAL, {**kwargs, "curvcolormethod": "Gaussian Curvature" if q == "K" else "Mean Curvature"})
        normalise = _double_mixed_area(2 if q == "K" else 1) if method == "Normal Cycles" else None

        def scheme_func(V, F):
            return _meshlab(V, F, job, name, normalise)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"{'Gaussian' if q == 'K' else 'Mean (signed)'} curvature of MeshLab's principal-"
                               f"curvature filter, method {method!r}{where}, (nV,) float64, pointwise"
                               + (" (divided by 2 A_mixed per principal value)" if normalise else "")
                               + "; NaN at unreferenced vertices and on components MeshLab fails on.")
        label = f"MeshLab {method[0].lower() + method[1:] if tag else 'quadric fitting'}{where}, {q}"
        return register(scheme_func, name, "MeshLab", q, label,
                         q + r"^{\mathrm{mlab" + (f",{tag}" if tag else "") + "}}", ref, slow=method in MESHLAB_SCALED,
                         start_dependent=method == "Taubin approximation", requires=("pymeshlab",))

    return {q: quantity(q) for q in ("K", "H")}


def make_meshlab_apss(filterscale: float = APSS_SCALE, *, suffix: str | None = None) -> dict[str, Scheme]:
    """Register ``K`` and ``H`` of MeshLab's APSS curvature (``compute_curvature_and_color_apss_per_vertex``).

    Guennebaud & Gross 2007: an algebraic sphere fitted (moving least squares)
    to the points within ``filterscale`` times the local point spacing, its
    curvature at the projected vertex; pointwise.  ``K`` is its ``"Gauss"``
    output; ``H`` is *half* its ``"Mean"`` output (MeshLab's APSS "Mean" is
    ``K1 + K2``: about 2.14 on the unit sphere, where its K1 and K2 are 1.16 and
    0.98).  Signed as MeshLab's vertex normals (positive on an outward sphere).

    Parameters
    ----------
    filterscale : float
        MeshLab's ``filterscale`` (> 0; its default :data:`APSS_SCALE`).

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"`` -> the registered records (``meshlab_apss[_f<filterscale>]_K`` ...).
    """
    filterscale = float(filterscale)
    if not (np.isfinite(filterscale) and filterscale > 0):
        raise ValueError(f"make_meshlab_apss: filterscale must be a positive number, got {filterscale!r}")
    if suffix is None:
        suffix = "" if filterscale == APSS_SCALE else f"_f{filterscale:g}"
    base = f"meshlab_apss{suffix}"
    ref = f"MeshLab compute_curvature_and_color_apss_per_vertex, filterscale {filterscale:g} (APSS; pymeshlab)"

    def quantity(q: str):
        name = f"{base}_{q}"
        job = (_ML_APSS, {"filterscale": filterscale, "curvaturetype": "Gauss" if q == "K" else "Mean"})
        half = (lambda vals, v, f: 0.5 * vals) if q == "H" else None

        def scheme_func(V, F):
            return _meshlab(V, F, job, name, half)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"MeshLab's APSS {'Gaussian' if q == 'K' else 'mean (half its Mean)'} curvature, "
                               f"filterscale {filterscale:g}, (nV,) float64, pointwise; NaN at unreferenced vertices.")
        return register(scheme_func, name, "MeshLab", q, f"MeshLab APSS (filterscale {filterscale:g}), {q}",
                         q + r"^{\mathrm{apss}}", ref, requires=("pymeshlab",))

    return {q: quantity(q) for q in ("K", "H")}


def meshlab_meyer_K(V, F):
    """MeshLab's ``compute_scalar_by_discrete_curvature_per_vertex`` "Gaussian Curvature", (nV,) float64, pointwise.

    vcglib's ``MeanAndGaussian``: the angle defect over Meyer et al.'s mixed
    area, i.e. the built-in ``G4_mixed`` computed in single precision (the
    defect ``2 pi - sum`` of float angles loses about ``1e-7`` rad: relative
    differences of ~1e-3 on fine meshes, where the defect is small).  NaN at
    unreferenced vertices.
    """
    return _meshlab(V, F, (_ML_DISCRETE, {"curvaturetype": "Gaussian Curvature"}), "meshlab_meyer_K")


def meshlab_meyer_H(V, F):
    """MeshLab's discrete "Mean Curvature" (Meyer et al.'s cotangent operator), (nV,) float64, pointwise.

    ``|sum cot-weighted edges| / (4 A_mixed)`` signed by MeshLab's vertex normal: the built-in ``H_mixed`` in single
    precision (positive on an outward sphere).  NaN at unreferenced vertices.
    """
    return _meshlab(V, F, (_ML_DISCRETE, {"curvaturetype": "Mean Curvature"}), "meshlab_meyer_H")


_ml = {m: make_meshlab_principal(m) for m in ("Quadric Fitting", "Taubin approximation", "Normal Cycles",
                                               "Principal Component Analysis", "Scale Dependent Quadric Fitting")}
meshlab_K, meshlab_H = _ml["Quadric Fitting"]["K"].func, _ml["Quadric Fitting"]["H"].func
meshlab_taubin_K, meshlab_taubin_H = _ml["Taubin approximation"]["K"].func, _ml["Taubin approximation"]["H"].func
meshlab_nc_K, meshlab_nc_H = _ml["Normal Cycles"]["K"].func, _ml["Normal Cycles"]["H"].func
meshlab_pca_K, meshlab_pca_H = (_ml["Principal Component Analysis"][q].func for q in ("K", "H"))
meshlab_sdq_K, meshlab_sdq_H = (_ml["Scale Dependent Quadric Fitting"][q].func for q in ("K", "H"))
_apss = make_meshlab_apss(APSS_SCALE)
meshlab_apss_K, meshlab_apss_H = _apss["K"].func, _apss["H"].func
_MESHLAB_MEYER = "MeshLab compute_scalar_by_discrete_curvature_per_vertex (vcglib MeanAndGaussian; Meyer et al. 2003)"
register(meshlab_meyer_K, "meshlab_meyer_K", "MeshLab", "K", "MeshLab discrete K (Meyer, mixed area)",
          r"K^{\mathrm{mlab,Meyer}}", _MESHLAB_MEYER, requires=("pymeshlab",))
register(meshlab_meyer_H, "meshlab_meyer_H", "MeshLab", "H", "MeshLab discrete H (Meyer, mixed area)",
          r"H^{\mathrm{mlab,Meyer}}", _MESHLAB_MEYER, requires=("pymeshlab",))
