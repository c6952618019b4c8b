"""The curvature estimators of other libraries, registered as mesh-level schemes.

Importing this module registers the adapters below (``level="mesh"``:
``f(V (nV, 3) float64, F (nF, 3) int64) -> (nV,) float64``), so that every
function, the command line and every experiment accepts their names like the
paper's schemes.  Each adapter imports its library only when it is called: the
library :mod:`curvature` stays importable without them, and an adapter whose
library is missing raises ``ImportError`` with one line naming the extra
(``pip install 'discrete-curvature[peers]'``).

Signed mean and principal curvatures follow the library's convention
(:mod:`curvature.schemes`): positive on an outward-oriented sphere.  Every
adapter gives NaN at vertices that no face references.

=====================  =========  ==========================================================
name                   estimates  definition
=====================  =========  ==========================================================
``igl_K_mixed``        K          ``igl.gaussian_curvature`` (angle defect) over the Voronoi
                                  ``igl.massmatrix`` diagonal (Meyer et al.'s mixed area);
                                  equals the built-in ``G4_mixed`` up to the rounding of the
                                  defect
``igl_H``              H          ``0.5 |M^-1 L V|`` (``igl.cotmatrix`` ``L``, Voronoi mass
                                  ``M``) with the sign of ``-(L V) . N`` (``N``: libigl's
                                  area-weighted vertex normal); equals the built-in
                                  ``H_mixed``
``igl_quadric_K``      K          ``k_1 k_2`` of ``igl.principal_curvature`` (a quadric
                                  fitted over the ``radius``-ring, default
                                  :data:`QUADRIC_RADIUS`)
``igl_quadric_H``      H          ``(k_1 + k_2) / 2`` of the same fit
``igl_quadric_k_min``  k_min      the smaller principal curvature of the fit
``igl_quadric_k_max``  k_max      the larger one
``trimesh_ball_K``     K          ``trimesh.curvature.discrete_gaussian_curvature_measure``
                                  (the angle defects inside a ball of radius
                                  ``r = c * mean edge length``, default ``c =``
                                  :data:`BALL_FACTOR`) over ``pi r^2``
``trimesh_ball_H``     H          ``discrete_mean_curvature_measure`` (edge length inside the
                                  ball times dihedral angle, halved) over ``pi r^2``
``vtk_K``              K          PyVista's ``PolyData.curvature("gaussian")``
                                  (``vtkCurvatures``: the defect over a third of the
                                  incident area); equals the built-in ``G1``
``vtk_H``              H          PyVista's ``PolyData.curvature("mean")`` (``vtkCurvatures``,
                                  from the dihedral angles of the incident edges)
``meshlab_K``          K          pymeshlab's ``compute_curvature_principal_directions_per_
                                  vertex`` with its default method, ``"Quadric Fitting"``
                                  (a quadric fitted to the one-ring), Gaussian curvature
``meshlab_H``          H          the same filter and method, mean curvature
=====================  =========  ==========================================================

Where an estimator is undefined the value is NaN, for a documented reason:

* ``igl_K_mixed``, ``igl_H``: a vertex whose mixed area is not positive;
* ``igl_quadric_*``: the vertices libigl reports as bad (too few neighbours
  for the fit);
* ``trimesh_ball_*``: a vertex whose ball contains a boundary vertex (the
  measures of an open ball that leaves the surface are not curvatures: on a
  single one-ring, :func:`curvature.ring_curvature` of a mesh-level scheme,
  every centre is undefined);
* ``meshlab_*``: the connected components on which MeshLab's filter aborts,
  with a RuntimeWarning (it runs in forked child processes for that reason,
  one bad component does not poison the others; :data:`MESHLAB_ABORT`);
* every adapter: unreferenced vertices.

Factories :func:`make_igl_quadric` and :func:`make_trimesh_ball` register the
same estimators with another radius (``igl_quadric_r3_K``,
``trimesh_ball_c1.5_H``, ...).  :data:`EQUIVALENT` names the built-in each
adapter reproduces.  One ``igl.principal_curvature`` fit per mesh and radius
serves all four ``igl_quadric_*`` schemes (a one-entry cache keyed by the
mesh's bytes; :func:`clear_cache` empties it, e.g. before timing one scheme).

Notes
-----
MeshLab computes in single precision: its values carry rounding errors of
about ``1e-7`` relative (seen as a floor in convergence studies).
``trimesh_ball_H`` needs the ``rtree`` package (trimesh's edge tree).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import threading

import numpy as np

from ._extras import install_hint
from .schemes import Scheme, register_scheme

__all__ = [
    "EXTRA",
    "QUADRIC_RADIUS",
    "BALL_FACTOR",
    "LIBRARY",
    "EQUIVALENT",
    "PEERS",
    "make_igl_quadric",
    "make_trimesh_ball",
    "clear_cache",
    "igl_K_mixed",
    "igl_H",
    "igl_quadric_K",
    "igl_quadric_H",
    "igl_quadric_k_min",
    "igl_quadric_k_max",
    "trimesh_ball_K",
    "trimesh_ball_H",
    "vtk_K",
    "vtk_H",
    "meshlab_K",
    "meshlab_H",
]

#: How to install every peer library.
EXTRA = install_hint("peers")
#: Default ``radius`` of ``igl.principal_curvature`` (its own default; 1 = the one-ring).
QUADRIC_RADIUS = 5
#: Default ball radius of the trimesh measures, in mean edge lengths.
BALL_FACTOR = 2.0
#: The built-in scheme each adapter equals (to rounding), where there is one.
EQUIVALENT = {"igl_K_mixed": "G4_mixed", "igl_H": "H_mixed", "vtk_K": "G1"}
#: Registered adapter name -> the library it calls (filled by the registrations below).
LIBRARY: dict[str, str] = {}

_PACKAGES = {"igl": "libigl", "trimesh": "trimesh", "pyvista": "pyvista", "pymeshlab": "pymeshlab", "rtree": "rtree"}


def _lib(module: str, who: str):
    """Import a peer library, or raise ImportError with one line naming the extra."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(f"{who} needs the {_PACKAGES.get(module, module)} package, which is not installed "
                          f"({EXTRA}): {exc}") from None


class _Mesh:
    """The mesh a peer library sees: its referenced, finite part, compacted.

    Faces touching a non-finite vertex are dropped (and, with
    ``drop_coincident``, faces with two coincident corners); the vertices then
    referenced by no face are left out, so that one bad or stray vertex cannot
    poison a library's whole-mesh computation (MeshLab aborts on them, trimesh
    counts an isolated vertex's "defect" 2 pi in every ball around it, libigl
    sizes some outputs by the largest index).  :meth:`expand` maps values back:
    NaN at the left-out vertices.

    Attributes
    ----------
    n : int
        Vertices of the input.
    v : (nU, 3) float64 ndarray
    f : (nF', 3) int64 ndarray
        The compacted mesh.
    used : (nU,) int64 ndarray
        Input index of each compacted vertex.
    """

    def __init__(self, V, F, drop_coincident: bool = False):
        v = np.ascontiguousarray(V, dtype=np.float64)
        f = np.ascontiguousarray(F, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"expected V (nV, 3) and F (nF, 3), got {v.shape} and {f.shape}")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError(f"face indices must be in [0, {len(v)}), got [{f.min()}, {f.max()}]")
        self.n = len(v)
        keep = np.isfinite(v).all(axis=1)[f].all(axis=1)
        if drop_coincident:
            c = v[f]
            keep &= ~((c[:, 0] == c[:, 1]).all(axis=1) | (c[:, 1] == c[:, 2]).all(axis=1)
                      | (c[:, 2] == c[:, 0]).all(axis=1))
        if not keep.all():
            f = f[keep]
        self.used = np.unique(f)
        if self.used.size == self.n:
            self.v, self.f = v, np.ascontiguousarray(f)
        else:
            compact = np.zeros(self.n, dtype=np.int64)
            compact[self.used] = np.arange(self.used.size)
            self.v, self.f = np.ascontiguousarray(v[self.used]), np.ascontiguousarray(compact[f])

    @property
    def empty(self) -> bool:
        return self.f.shape[0] == 0

    def expand(self, values, bad=None) -> np.ndarray:
        """(nU,) values of the compacted mesh -> (n,) float64, NaN at the left-out vertices and where `bad`."""
        vals = np.array(values, dtype=np.float64).reshape(-1)
        if vals.shape != (self.v.shape[0],):
            raise ValueError(f"the library returned {vals.shape[0]} values for {self.v.shape[0]} vertices")
        if bad is not None:
            vals[np.asarray(bad, dtype=bool)] = np.nan
        out = np.full(self.n, np.nan)
        out[self.used] = vals
        return out

    def nan(self) -> np.ndarray:
        return np.full(self.n, np.nan)


# --- a one-entry cache per computation, keyed by the mesh's bytes ---------------------------------------------
_CACHE_LOCK = threading.Lock()
_CACHE: dict[str, tuple] = {}


def _mesh_key(v: np.ndarray, f: np.ndarray, params: tuple) -> tuple:
    """The cache key of a computation on the mesh ``(v, f)`` with `params`: shapes, params, a hash of the bytes.

    Keyed by content, not by the arrays' identity, so that an array changed in place (or a new array with
    another mesh at a recycled address) never gets the values of the mesh it held before; the hash is
    O(N), 1.6 ms on a 20k-vertex sphere against 0.45 s for its ``igl.principal_curvature`` fit.

    Parameters
    ----------
    v : (nV, 3) float64 ndarray
    f : (nF, 3) int64 ndarray
        C-contiguous (as :class:`_Mesh` makes them).
    params : tuple
        Everything else the computation depends on (e.g. the fitting radius).
    """
    h = hashlib.blake2b(digest_size=16)
    h.update(v.reshape(-1).view(np.uint8))
    h.update(f.reshape(-1).view(np.uint8))
    return (v.shape, f.shape, params, h.digest())


def _cached(family: str, v: np.ndarray, f: np.ndarray, params: tuple, compute):
    """``compute()``, or its value from the last call of this `family` if that had the same :func:`_mesh_key`.

    One entry per family.  Thread-safe: the lookup and the store hold :data:`_CACHE_LOCK`, the computation
    does not (two threads may both compute; each value is stored with its own key, so none is handed to
    another mesh).  The cached value is shared by every caller: make its arrays read-only.
    """
    key = _mesh_key(v, f, params)
    with _CACHE_LOCK:
        hit = _CACHE.get(family)
        if hit is not None and hit[0] == key:
            return hit[1]
    value = compute()
    with _CACHE_LOCK:
        _CACHE[family] = (key, value)
    return value


def clear_cache() -> None:
    """Forget the cached ``igl.principal_curvature`` fits (the next call recomputes)."""
    with _CACHE_LOCK:
        _CACHE.clear()


# ``slow=True`` (:attr:`curvature.Scheme.slow`, experiments run it only on small meshes) marks the adapters that take
# more than 30 us per vertex, i.e. over the leaderboard's speed budget of 30 s on a 10^6-vertex sphere.  Timed on
# random spheres of 2e4 / 1e5 vertices (2 cores; seconds per mesh; the built-in G1 0.027 / 0.10): igl_quadric_*
# 0.45-0.50 / 3.3-4.2 (superlinear) and trimesh_ball_H 1.3 / 11.6 are slow; meshlab_K/H 0.26-0.32 / 1.9-2.2,
# trimesh_ball_K 0.27 / 1.35 and igl_K_mixed, igl_H, vtk_K, vtk_H (<= 0.05 / 0.30) are not.
def _register(func, name: str, library: str, estimates: str, label: str, latex: str, reference: str,
              slow: bool = False) -> Scheme:
    rec = register_scheme(func, name=name, estimates=estimates, level="mesh", signed=True, label=label, latex=latex,
                          reference=reference, slow=slow)
    LIBRARY[name] = library
    return rec


# --- libigl ------------------------------------------------------------------------------------------------------
def _igl_mass(igl, v, f) -> np.ndarray:
    return np.asarray(igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_VORONOI).diagonal(), dtype=np.float64)


def igl_K_mixed(V, F):
    """``igl.gaussian_curvature(V, F) / diag(igl.massmatrix(V, F, VORONOI))``.

    Parameters
    ----------
    V : (nV, 3) float ndarray
    F : (nF, 3) int ndarray

    Returns
    -------
    (nV,) float64 ndarray
        NaN where the mixed area is not positive or the vertex is unreferenced.
    """
    igl = _lib("igl", "igl_K_mixed")
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    mass = _igl_mass(igl, m.v, m.f)
    with np.errstate(all="ignore"):
        k = np.asarray(igl.gaussian_curvature(m.v, m.f)) / mass
    return m.expand(k, ~(mass > 0))


def igl_H(V, F):
    """Signed mean curvature ``0.5 |M^-1 L V|`` from ``igl.cotmatrix`` and the Voronoi ``igl.massmatrix``.

    ``L V`` (``L_ij = (cot a_ij + cot b_ij) / 2``) is ``-2 H N M``: it points
    against the normal where the surface bends away from it.  The sign is that
    of ``-(L V) . N`` with ``N`` libigl's area-weighted vertex normal (the
    direction of the fan normal ``sum_i e_i x e_{i+1}`` of the built-ins), so
    the result equals the built-in ``H_mixed``.

    Parameters
    ----------
    V : (nV, 3) float ndarray
    F : (nF, 3) int ndarray

    Returns
    -------
    (nV,) float64 ndarray
        Positive on an outward sphere; NaN where the mixed area is not
        positive or the vertex is unreferenced.
    """
    igl = _lib("igl", "igl_H")
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    mass = _igl_mass(igl, m.v, m.f)
    lv = np.asarray(igl.cotmatrix(m.v, m.f) @ m.v)
    normal = np.asarray(igl.per_vertex_normals(m.v, m.f, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA))
    sign = -np.sign(np.einsum("ij,ij->i", lv, normal))
    with np.errstate(all="ignore"):
        h = sign * 0.5 * np.linalg.norm(lv, axis=1) / mass
    return m.expand(h, ~(mass > 0))


def _igl_principal(v: np.ndarray, f: np.ndarray, radius: int, who: str):
    """``(k_min, k_max, bad)`` of ``igl.principal_curvature(V, F, radius)``, cached per mesh and radius."""
    igl = _lib("igl", who)

    def compute():
        _, _, pv1, pv2, bad = igl.principal_curvature(v, f, int(radius))
        pv1, pv2 = np.asarray(pv1, dtype=np.float64), np.asarray(pv2, dtype=np.float64)
        mask = np.zeros(len(v), dtype=bool)
        mask[np.asarray(bad, dtype=np.int64)] = True
        # libigl returns (PV1, PV2) = (maximal, minimal), signed positive on an outward sphere
        out = np.minimum(pv1, pv2), np.maximum(pv1, pv2), mask
        for a in out:  # shared by every caller with this mesh (see _cached)
            a.flags.writeable = False
        return out

    return _cached("igl.principal_curvature", v, f, (int(radius),), compute)


def make_igl_quadric(radius: int = QUADRIC_RADIUS, *, suffix: str | None = None) -> dict[str, Scheme]:
    """Register the four ``igl.principal_curvature`` schemes for one fitting radius.

    Parameters
    ----------
    radius : int
        ``radius`` of ``igl.principal_curvature`` (with its ``useKring``:
        the quadric is fitted to the ``radius``-ring; 1 = the one-ring).
    suffix : str, optional
        Name part after ``igl_quadric``; default ``""`` for
        :data:`QUADRIC_RADIUS`, else ``"_r<radius>"``.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"``, ``"k_min"``, ``"k_max"`` -> the registered records
        (``igl_quadric<suffix>_K`` ...).
    """
    if isinstance(radius, bool) or not isinstance(radius, (int, np.integer)) or radius < 1:
        raise ValueError(f"make_igl_quadric: radius must be a positive integer, got {radius!r}")
    radius = int(radius)
    if suffix is None:
        suffix = "" if radius == QUADRIC_RADIUS else f"_r{radius}"
    base = f"igl_quadric{suffix}"
    ref = f"libigl principal_curvature (quadric fit over the {radius}-ring; Panozzo et al. 2010)"

    def quantity(q: str):
        name = f"{base}_{q}"

        def scheme_func(V, F):
            m = _Mesh(V, F)
            if m.empty:
                return m.nan()
            kmin, kmax, bad = _igl_principal(m.v, m.f, radius, name)
            val = {"K": kmin * kmax, "H": 0.5 * (kmin + kmax), "k_min": kmin, "k_max": kmax}[q]
            return m.expand(val, bad)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"``{q}`` of ``igl.principal_curvature(V, F, radius={radius})``, (nV,) float64; "
                               "NaN at the vertices libigl reports as bad and at unreferenced vertices.")
        latex = {"K": "K", "H": "H", "k_min": r"k_{\min}", "k_max": r"k_{\max}"}[q]
        return _register(scheme_func, name, "libigl", q, f"libigl quadric fit (radius {radius}), {q}",
                         latex + r"^{\mathrm{igl,quad}" + (f",{radius}" if suffix else "") + "}", ref, slow=True)

    return {q: quantity(q) for q in ("K", "H", "k_min", "k_max")}


# --- trimesh -----------------------------------------------------------------------------------------------------
def _trimesh_ball(V, F, factor: float, which: str, who: str) -> np.ndarray:
    trimesh = _lib("trimesh", who)
    if which == "H":
        _lib("rtree", who)  # trimesh's face_adjacency_tree
    from scipy.spatial import cKDTree

    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    v, f = m.v, m.f

    mesh = trimesh.Trimesh(vertices=v, faces=f, process=False, validate=False)
    eta = float(mesh.edges_unique_length.mean())
    r = factor * eta
    # undefined where the ball contains a boundary vertex (of an edge with a single face); those balls are
    # not measured at all (on a batch of one-ring fans, all near the origin, every ball would hold every fan)
    edges = np.sort(mesh.edges, axis=1)
    key = edges[:, 0] * len(v) + edges[:, 1]
    uniq, count = np.unique(key, return_counts=True)
    once = uniq[count == 1]
    bad = np.zeros(len(v), dtype=bool)
    if once.size:
        boundary = np.unique(np.concatenate([once // len(v), once % len(v)]))
        dist, _ = cKDTree(v[boundary]).query(v, distance_upper_bound=r)
        bad = np.isfinite(dist)
    values = np.full(len(v), np.nan)
    good = np.flatnonzero(~bad)
    if good.size:
        if which == "K":
            measure = trimesh.curvature.discrete_gaussian_curvature_measure(mesh, v[good], r)
        else:
            measure = trimesh.curvature.discrete_mean_curvature_measure(mesh, v[good], r)
        values[good] = np.asarray(measure, dtype=np.float64) / (np.pi * r * r)
    return m.expand(values, bad)


def make_trimesh_ball(factor: float = BALL_FACTOR, *, suffix: str | None = None) -> dict[str, Scheme]:
    """Register ``trimesh_ball_K`` / ``trimesh_ball_H`` for a ball of radius ``factor`` mean edge lengths.

    Parameters
    ----------
    factor : float
        Ball radius ``r = factor * mean edge length`` (> 0).
    suffix : str, optional
        Name part after ``trimesh_ball``; default ``""`` for
        :data:`BALL_FACTOR`, else ``"_c<factor>"``.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"`` -> the registered records.
    """
    factor = float(factor)
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"make_trimesh_ball: factor must be a positive number, got {factor!r}")
    if suffix is None:
        suffix = "" if factor == BALL_FACTOR else f"_c{factor:g}"
    base = f"trimesh_ball{suffix}"
    ref = (f"trimesh.curvature discrete curvature measures (Cohen-Steiner & Morvan 2003) over a ball of radius "
           f"{factor:g} mean edge lengths, divided by pi r^2")

    def quantity(q: str):
        name = f"{base}_{q}"

        def scheme_func(V, F):
            return _trimesh_ball(V, F, factor, q, name)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"trimesh's discrete {'Gaussian' if q == 'K' else 'mean'} curvature measure over a "
                               f"ball of radius {factor:g} x mean edge length, divided by pi r^2, (nV,) float64; NaN "
                               "where the ball contains a boundary vertex and at unreferenced vertices.")
        return _register(scheme_func, name, "trimesh", q, f"trimesh ball measure (r = {factor:g} eta), {q}",
                         q + r"^{\mathrm{ball}}", ref, slow=q == "H")

    return {q: quantity(q) for q in ("K", "H")}


# --- VTK (PyVista) -----------------------------------------------------------------------------------------------
def _vtk(V, F, kind: str, who: str) -> np.ndarray:
    pv = _lib("pyvista", who)
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    cells = np.empty((len(m.f), 4), dtype=np.int64)
    cells[:, 0] = 3
    cells[:, 1:] = m.f
    mesh = pv.PolyData(m.v, cells.ravel())
    if mesh.n_points != len(m.v):
        raise ValueError(f"PyVista kept {mesh.n_points} of {len(m.v)} vertices")
    return m.expand(mesh.curvature(kind))


def vtk_K(V, F):
    """PyVista's ``PolyData.curvature("gaussian")`` (VTK's ``vtkCurvatures``), (nV,) float64.

    VTK divides the angle defect by a third of the incident triangles' area:
    this is the paper's G1.  NaN at unreferenced vertices.
    """
    return _vtk(V, F, "gaussian", "vtk_K")


def vtk_H(V, F):
    """PyVista's ``PolyData.curvature("mean")`` (VTK's ``vtkCurvatures``), (nV,) float64.

    From the dihedral angles of the edges at each vertex; signed, positive on
    an outward sphere.  NaN at unreferenced vertices.
    """
    return _vtk(V, F, "mean", "vtk_H")


# --- MeshLab (pymeshlab) -----------------------------------------------------------------------------------------
#: The method of MeshLab's principal-curvature filter used by ``meshlab_K`` / ``meshlab_H`` (its default).
MESHLAB_METHOD = "Quadric Fitting"


def _meshlab_values(v: np.ndarray, f: np.ndarray, colour: str) -> np.ndarray:
    """MeshLab's filter on one mesh, in this process (it may abort the process: see :func:`_meshlab`)."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f.astype(np.int32)))
    ms.compute_curvature_principal_directions_per_vertex(method=MESHLAB_METHOD, curvcolormethod=colour,
                                                         autoclean=False)
    m = ms.current_mesh()
    if m.vertex_number() != len(v):
        raise ValueError(f"MeshLab kept {m.vertex_number()} of {len(v)} vertices")
    return np.asarray(m.vertex_scalar_array(), dtype=np.float64)


def _meshlab_child(conn, v, f, colour) -> None:
    import faulthandler
    import os

    faulthandler.disable()  # an abort here is expected and reported by the parent

    # an abort's "double free or corruption" goes to this child's stderr: silence it (the parent warns)
    os.environ["LIBC_FATAL_STDERR_"] = "1"
    with contextlib.suppress(OSError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
    try:
        conn.send(("ok", _meshlab_values(v, f, colour)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent in one line
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


#: Why a MeshLab value can be NaN for a whole mesh (its filter aborted the process that ran it).
MESHLAB_ABORT = ("MeshLab's Quadric Fitting aborted (it does on some meshes with valence-4 vertices, e.g. the "
                 "octahedron, on every valence-4 one-ring fan and on some fans with a gap); values set to NaN")


def _meshlab_forked(v: np.ndarray, f: np.ndarray, colour: str):
    """MeshLab's values on one mesh, computed in a forked child; None if the child aborted."""
    import multiprocessing
    import warnings

    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # Python >= 3.12: fork of a threaded process
        proc = ctx.Process(target=_meshlab_child, args=(send, v, f, colour), daemon=True)
        proc.start()
    send.close()
    try:
        status, payload = recv.recv()
    except EOFError:
        status, payload = "abort", None
    finally:
        recv.close()
        proc.join()
    if status == "error":
        raise RuntimeError(payload)
    return None if status == "abort" else payload


#: An aborting group of at least this many connected components whose two halves both abort is given up
#: (NaN) instead of being split further.
MESHLAB_GIVE_UP = 16


def _meshlab_by_components(v: np.ndarray, f: np.ndarray, colour: str) -> tuple[np.ndarray, int]:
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
        vals = _meshlab_forked(np.ascontiguousarray(v[used]), np.ascontiguousarray(compact[f[keep]]), colour)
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


def _meshlab(V, F, colour: str, who: str) -> np.ndarray:
    """Run MeshLab's filter in a forked child process where the platform has ``fork`` (Linux, macOS).

    MeshLab's quadric fitting aborts the whole process on some meshes ("double
    free or corruption"); in a child that only costs the child.  The mesh is
    then split into its connected components, bisecting the groups that abort,
    so that one bad component (a degenerate ring in a batch of fans) does not
    cost the others their values; the components of aborting groups get NaN,
    with a RuntimeWarning saying why (:data:`MESHLAB_ABORT`).  Without ``fork``
    the filter runs in this process.
    """
    import multiprocessing
    import warnings

    _lib("pymeshlab", who)
    # MeshLab aborts on unreferenced vertices and on faces with two coincident corners: it sees neither
    m = _Mesh(V, F, drop_coincident=True)
    if m.empty:
        return m.nan()
    if len(m.v) >= 2**31:
        raise ValueError(f"MeshLab takes at most 2^31 - 1 vertices, got {len(m.v)}")
    if "fork" not in multiprocessing.get_all_start_methods():
        return m.expand(_meshlab_values(m.v, m.f, colour))
    vals = _meshlab_forked(m.v, m.f, colour)
    if vals is None:
        vals, lost = _meshlab_by_components(m.v, m.f, colour)
        warnings.warn(f"{who}: {MESHLAB_ABORT} on {lost} connected component(s)", RuntimeWarning, stacklevel=3)
    return m.expand(vals)


def meshlab_K(V, F):
    """Gaussian curvature of MeshLab's principal-curvature filter, method ``"Quadric Fitting"``, (nV,) float64.

    pymeshlab's ``compute_curvature_principal_directions_per_vertex`` (its
    default method), computed in single precision.  NaN at unreferenced vertices.
    """
    return _meshlab(V, F, "Gaussian Curvature", "meshlab_K")


def meshlab_H(V, F):
    """Mean curvature of MeshLab's principal-curvature filter, method ``"Quadric Fitting"``, (nV,) float64.

    Signed, positive on an outward sphere; single precision.  NaN at
    unreferenced vertices.
    """
    return _meshlab(V, F, "Mean Curvature", "meshlab_H")


# --- registrations -----------------------------------------------------------------------------------------------
_MEYER = "Meyer, Desbrun, Schroeder, Barr 2003 (libigl)"
_register(igl_K_mixed, "igl_K_mixed", "libigl", "K", "libigl K over the mixed area", r"K^{\mathrm{igl}}",
          f"libigl gaussian_curvature / massmatrix(VORONOI); {_MEYER}")
_register(igl_H, "igl_H", "libigl", "H", "libigl cotangent H (signed)", r"H^{\mathrm{igl}}",
          f"libigl cotmatrix and massmatrix(VORONOI); {_MEYER}")
_quadric = make_igl_quadric(QUADRIC_RADIUS)
_ball = make_trimesh_ball(BALL_FACTOR)
# module attributes, so that ``curvature.peers:igl_quadric_K`` (and an entry point) names them
igl_quadric_K, igl_quadric_H, igl_quadric_k_min, igl_quadric_k_max = (_quadric[q].func for q in ("K", "H", "k_min", "k_max"))
trimesh_ball_K, trimesh_ball_H = _ball["K"].func, _ball["H"].func
_register(vtk_K, "vtk_K", "VTK", "K", "VTK (PyVista) Gaussian curvature", r"K^{\mathrm{vtk}}",
          "VTK vtkCurvatures via pyvista.PolyData.curvature('gaussian')")
_register(vtk_H, "vtk_H", "VTK", "H", "VTK (PyVista) mean curvature", r"H^{\mathrm{vtk}}",
          "VTK vtkCurvatures via pyvista.PolyData.curvature('mean')")
_register(meshlab_K, "meshlab_K", "MeshLab", "K", "MeshLab quadric fitting, K", r"K^{\mathrm{mlab}}",
          "MeshLab compute_curvature_principal_directions_per_vertex, method 'Quadric Fitting' (pymeshlab)")
_register(meshlab_H, "meshlab_H", "MeshLab", "H", "MeshLab quadric fitting, H", r"H^{\mathrm{mlab}}",
          "MeshLab compute_curvature_principal_directions_per_vertex, method 'Quadric Fitting' (pymeshlab)")

#: The default adapters, in display order.
PEERS = tuple(LIBRARY)
