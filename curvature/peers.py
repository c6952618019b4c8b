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
``meshlab_taubin_*``   K, H       the same filter, ``"Taubin approximation"`` (Taubin 1995:
                                  the one-ring's directional-curvature tensor)
``meshlab_nc_*``       K, H       ``"Normal Cycles"`` (Cohen-Steiner & Morvan 2003): MeshLab's
                                  *integrated* tensor over the spokes, divided by
                                  ``2 A_mixed`` per principal value (ours; see
                                  :func:`make_meshlab_principal`)
``meshlab_pca_*``      K, H       ``"Principal Component Analysis"`` (Yang et al. 2006) at
                                  ``scale`` 10 % of the bounding-box diagonal, as shipped
                                  (its values are not curvatures: about -1500 for H on the
                                  unit sphere)
``meshlab_sdq_*``      K, H       ``"Scale Dependent Quadric Fitting"``: a quadric fitted to
                                  the vertices within ``scale`` (10 %) of the diagonal
``meshlab_apss_*``     K, H       ``compute_curvature_and_color_apss_per_vertex`` (APSS,
                                  algebraic-sphere MLS fit, ``filterscale`` 2): ``"Gauss"``,
                                  and half its ``"Mean"`` (which is ``K1 + K2``)
``meshlab_meyer_K``    K          ``compute_scalar_by_discrete_curvature_per_vertex``: the
                                  defect over the mixed area (Meyer et al.), i.e. ``G4_mixed``
                                  in single precision
``meshlab_meyer_H``    H          the same filter's mean curvature: ``H_mixed`` in single
                                  precision
``gpy_K_mixed``        K          ``gpytoolbox.angle_defect / massmatrix("voronoi")``: equals
                                  ``G4_mixed``
``gpy_H``              H          ``0.5 |M^-1 L V|`` from ``gpytoolbox.cotangent_laplacian``
                                  and the Voronoi mass, signed: equals ``H_mixed``
``robust_H``           H          ``0.5 |M^-1 L V|`` from ``robust_laplacian.mesh_laplacian``
                                  (Sharp & Crane 2020: intrinsic Delaunay, mollified; defined
                                  on non-manifold meshes), barycentric mass, signed
=====================  =========  ==========================================================

Every value is *pointwise* (a curvature, not an integral over an area): the
libraries that return integrated quantities (trimesh's measures, MeshLab's
Normal Cycles, the angle defects) are divided by the area named above.

Not registered, with the reason: MeshLab's RIMLS curvature filter
(``compute_curvature_and_color_rimls_per_vertex``) returns 0 at every vertex
in pymeshlab 2025.07 (whatever the normals); gpytoolbox's ``*_intrinsic``
variants equal ``gpy_K_mixed`` / ``gpy_H`` (the same formulas from edge
lengths); robust-laplacian's point-cloud Laplacian needs no mesh (this
harness compares mesh estimators).  VTK's ``vtkCurvatures`` also offers
maximum and minimum curvature, derived from its K and H.

Where an estimator is undefined the value is NaN, for a documented reason:

* ``igl_K_mixed``, ``igl_H``: a vertex whose mixed area is not positive;
* ``gpy_*``, ``robust_H``: boundary vertices and a vertex whose mass is not positive;
* ``igl_quadric_*``: the vertices libigl reports as bad (too few neighbours
  for the fit);
* ``trimesh_ball_*``: a vertex whose ball contains a boundary vertex (the
  measures of an open ball that leaves the surface are not curvatures: on a
  single one-ring, :func:`curvature.ring_curvature` of a mesh-level scheme,
  every centre is undefined);
* ``meshlab_*``: the connected components on which MeshLab's filter aborts or
  that it refuses (a non-manifold edge), with a RuntimeWarning;
* ``meshlab_pca_*``, ``meshlab_sdq_*``, ``meshlab_apss_*`` and ``trimesh_ball_f*``
  (spatial neighbourhoods: a ball of a fixed fraction of the bounding-box
  diagonal, APSS's point neighbourhood): every vertex of a mesh with more than
  one connected component, with a RuntimeWarning (:data:`BALL_SPANS_PIECES`:
  on :func:`curvature.ring_curvature`'s batch of fans the ball would hold other
  fans; it was also quadratic there, 21 s per valence for PCA) (it runs in forked child processes for that reason,
  one bad component does not poison the others; :data:`MESHLAB_ABORT`);
* every adapter: unreferenced vertices.

Factories register the same estimators with other parameters:
:func:`make_igl_quadric` (``igl_quadric_r3_K``), :func:`make_trimesh_ball`
(``trimesh_ball_c1.5_H``; ``fraction=`` for a ball of a fixed fraction of
the bounding-box diagonal, ``trimesh_ball_f0.05_K``),
:func:`make_meshlab_principal` (a method and scale, ``meshlab_sdq_s2_K``) and
:func:`make_meshlab_apss` (``meshlab_apss_f4_H``).  A factory is how a scheme
declares a parameter: the leaderboard's ``tuning:`` key sweeps any such
factory over a grid (:mod:`experiments.studies.leaderboard`).  :data:`EQUIVALENT` names the built-in each
adapter reproduces.  One ``igl.principal_curvature`` fit per mesh and radius
serves all four ``igl_quadric_*`` schemes (a one-entry cache keyed by the
mesh's bytes; :func:`clear_cache` empties it, e.g. before timing one scheme).

Notes
-----
MeshLab computes in single precision: its values carry rounding errors of
about ``1e-7`` relative (seen as a floor in convergence studies).  MeshLab's
Normal Cycles is not symmetric under a reversal of the orientation: on the
inward random sphere its normalised H is about -0.4, not -1 (the outward one
gives +1.00; measured at N = 5000).
``trimesh_ball_H`` needs the ``rtree`` package (trimesh's edge tree).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import threading
import warnings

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
    "make_meshlab_principal",
    "make_meshlab_apss",
    "MESHLAB_METHODS",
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
    "meshlab_taubin_K",
    "meshlab_taubin_H",
    "meshlab_nc_K",
    "meshlab_nc_H",
    "meshlab_pca_K",
    "meshlab_pca_H",
    "meshlab_sdq_K",
    "meshlab_sdq_H",
    "meshlab_apss_K",
    "meshlab_apss_H",
    "meshlab_meyer_K",
    "meshlab_meyer_H",
    "gpy_K_mixed",
    "gpy_H",
    "robust_H",
]

#: How to install every peer library.
EXTRA = install_hint("peers")
#: Default ``radius`` of ``igl.principal_curvature`` (its own default; at least 2: libigl replaces 1 by 2).
QUADRIC_RADIUS = 5
#: Default ball radius of the trimesh measures, in mean edge lengths.
BALL_FACTOR = 2.0
#: Adapters whose value changes (beyond a sign) when the orientation is reversed: MeshLab's Normal Cycles (see Notes).
ORIENTATION_DEPENDENT = ("meshlab_nc_K", "meshlab_nc_H")
#: Name prefixes of the adapters that look at a spatial neighbourhood, NaN on a mesh of several components
#: (:data:`BALL_SPANS_PIECES`), so on every batch of one-ring fans; trimesh's balls are NaN on a lone fan anyway.
SPATIAL = ("meshlab_pca", "meshlab_sdq", "meshlab_apss", "trimesh_ball_f")
#: The built-in scheme each adapter equals (to rounding), where there is one.
EQUIVALENT = {"igl_K_mixed": "G4_mixed", "igl_H": "H_mixed", "vtk_K": "G1", "meshlab_meyer_K": "G4_mixed",
              "meshlab_meyer_H": "H_mixed", "gpy_K_mixed": "G4_mixed", "gpy_H": "H_mixed"}
#: Registered adapter name -> the library it calls (filled by the registrations below).
LIBRARY: dict[str, str] = {}

_PACKAGES = {"igl": "libigl", "trimesh": "trimesh", "pyvista": "pyvista", "pymeshlab": "pymeshlab", "rtree": "rtree",
             "gpytoolbox": "gpytoolbox", "robust_laplacian": "robust-laplacian"}


def _lib(module: str, who: str):
    """Import a peer library, or raise ImportError with one line naming the extra."""
    try:
        with warnings.catch_warnings():  # gpytoolbox 0.3.8 imports deprecated scipy/numpy names: not ours to print
            warnings.simplefilter("ignore", DeprecationWarning)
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


#: Why a ball-based estimator of a fixed size on the surface (MeshLab's scaled methods, trimesh's ``fraction`` balls)
#: is NaN on a mesh of several connected components.
BALL_SPANS_PIECES = ("a spatial neighbourhood (a ball of a fixed fraction of the bounding-box diagonal, APSS's point "
                     "neighbourhood) needs one surface: on a mesh of several connected components (e.g. "
                     "ring_curvature's batch of fans, all at the origin) it would span other pieces; values set to NaN")


def _several_pieces(f: np.ndarray, n: int) -> bool:
    """True if the faces `f` on `n` vertices form more than one connected component."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if f.shape[0] == 0:
        return False
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]]])
    k, label = connected_components(coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)), directed=False)
    return np.unique(label[np.unique(f)]).size > 1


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
              slow: bool = False, start_dependent: bool = False) -> Scheme:
    rec = register_scheme(func, name=name, estimates=estimates, level="mesh", signed=True, label=label, latex=latex,
                          reference=reference, slow=slow, start_dependent=start_dependent)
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
        the quadric is fitted to the ``radius``-ring), >= 2: libigl 2.6
        fits at least the 2-ring (it replaces ``radius=1`` by 2).
    suffix : str, optional
        Name part after ``igl_quadric``; default ``""`` for
        :data:`QUADRIC_RADIUS`, else ``"_r<radius>"``.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"``, ``"k_min"``, ``"k_max"`` -> the registered records
        (``igl_quadric<suffix>_K`` ...).
    """
    if isinstance(radius, bool) or not isinstance(radius, (int, np.integer)) or radius < 2:
        raise ValueError(f"make_igl_quadric: radius must be an integer >= 2 (libigl replaces 1 by 2, with a "
                         f"warning on stdout), got {radius!r}")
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
def _trimesh_ball(V, F, factor: float | None, fraction: float | None, which: str, who: str) -> np.ndarray:
    trimesh = _lib("trimesh", who)
    if which == "H":
        _lib("rtree", who)  # trimesh's face_adjacency_tree
    from scipy.spatial import cKDTree

    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    v, f = m.v, m.f

    if fraction is not None and _several_pieces(f, len(v)):
        warnings.warn(f"{who}: {BALL_SPANS_PIECES}", RuntimeWarning, stacklevel=3)
        return m.nan()
    mesh = trimesh.Trimesh(vertices=v, faces=f, process=False, validate=False)
    if fraction is None:
        r = factor * float(mesh.edges_unique_length.mean())
    else:
        r = fraction * float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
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
    if good.size and r > 0:
        if which == "K":
            measure = trimesh.curvature.discrete_gaussian_curvature_measure(mesh, v[good], r)
        else:
            measure = trimesh.curvature.discrete_mean_curvature_measure(mesh, v[good], r)
        values[good] = np.asarray(measure, dtype=np.float64) / (np.pi * r * r)
    return m.expand(values, bad)


def make_trimesh_ball(factor: float = BALL_FACTOR, *, fraction: float | None = None,
                      suffix: str | None = None) -> dict[str, Scheme]:
    """Register ``trimesh_ball_K`` / ``trimesh_ball_H`` for one ball radius.

    The ball radius is ``r = factor * mean edge length`` (it shrinks with the
    mesh), or, with `fraction`, ``r = fraction * bounding-box diagonal`` of the
    mesh passed (a fixed size on the surface; on a batch of disjoint patches,
    of the batch).  The measures are integrals over the ball divided by
    ``pi r^2``: pointwise.  On the unit sphere the surface inside a ball of
    radius ``r`` around a surface point has area exactly ``pi r^2``
    (Archimedes), so a fixed ball is unbiased there; on other surfaces it
    averages over the ball (a bias of order ``r^2``).

    Parameters
    ----------
    factor : float
        Ball radius in mean edge lengths (> 0); ignored with `fraction`.
    fraction : float, optional
        Ball radius as a fraction of the bounding-box diagonal, in (0, 1].
        Such balls hold ever more vertices as the mesh is refined: these
        schemes are registered ``slow``.
    suffix : str, optional
        Name part after ``trimesh_ball``; default ``""`` for
        :data:`BALL_FACTOR`, ``"_c<factor>"`` for another factor,
        ``"_f<fraction>"`` with `fraction`.

    Returns
    -------
    dict of str to Scheme
        ``"K"``, ``"H"`` -> the registered records.
    """
    factor = float(factor)
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"make_trimesh_ball: factor must be a positive number, got {factor!r}")
    if fraction is not None:
        fraction = float(fraction)
        if not (np.isfinite(fraction) and 0 < fraction <= 1):
            raise ValueError(f"make_trimesh_ball: fraction must be in (0, 1], got {fraction!r}")
    if suffix is None:
        suffix = (f"_f{fraction:g}" if fraction is not None else
                  "" if factor == BALL_FACTOR else f"_c{factor:g}")
    base = f"trimesh_ball{suffix}"
    size = (f"{fraction:g} x the bounding-box diagonal" if fraction is not None else
            f"{factor:g} mean edge lengths")
    ref = (f"trimesh.curvature discrete curvature measures (Cohen-Steiner & Morvan 2003) over a ball of radius "
           f"{size}, divided by pi r^2")

    def quantity(q: str):
        name = f"{base}_{q}"

        def scheme_func(V, F):
            return _trimesh_ball(V, F, factor, fraction, q, name)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"trimesh's discrete {'Gaussian' if q == 'K' else 'mean'} curvature measure over a "
                               f"ball of radius {size}, divided by pi r^2, (nV,) float64; NaN "
                               "where the ball contains a boundary vertex and at unreferenced vertices.")
        label = (f"trimesh ball measure (r = {fraction:g} diag), {q}" if fraction is not None else
                 f"trimesh ball measure (r = {factor:g} eta), {q}")
        return _register(scheme_func, name, "trimesh", q, label, q + r"^{\mathrm{ball}}", ref,
                         slow=q == "H" or fraction is not None)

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


def _meshlab_values(v: np.ndarray, f: np.ndarray, job: tuple) -> np.ndarray:
    """MeshLab's filter ``job = (filter name, keyword arguments)`` on one mesh, in this process; the vertex quality.

    It may abort the process: see :func:`_meshlab`.  A ``scale`` keyword is a
    percentage (``pymeshlab.PercentageValue``).
    """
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


def _meshlab_child(conn, v, f, job) -> None:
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
        conn.send(("ok", _meshlab_values(v, f, job)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent in one line
        refused = type(exc).__name__ == "PyMeshLabException"  # the filter declined this mesh (non-manifold, ...)
        conn.send(("refused" if refused else "error", " ".join(f"{type(exc).__name__}: {exc}".split())))
    finally:
        conn.close()


#: Why a MeshLab value can be NaN for a whole connected component (its filter aborted the process that ran it,
#: or refused the mesh).
MESHLAB_ABORT = ("MeshLab's filter aborted (Quadric Fitting does on some meshes with valence-4 vertices, e.g. the "
                 "octahedron, on every valence-4 one-ring fan and on some fans with a gap) or refused the mesh "
                 "(e.g. 'not 2-manifold faces'); values set to NaN")


def _meshlab_forked(v: np.ndarray, f: np.ndarray, job: tuple, reasons: list):
    """MeshLab's values on one mesh, computed in a forked child; None if the child aborted or the filter refused."""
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
        status, payload = recv.recv()
    except EOFError:
        status, payload = "abort", None
    finally:
        recv.close()
        proc.join()
    if status == "error":
        raise RuntimeError(payload)
    if status == "refused":
        reasons.append(payload)
    return payload if status == "ok" else None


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
    """Run one MeshLab filter in a forked child process where the platform has ``fork`` (Linux, macOS).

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

    _lib("pymeshlab", who)
    # MeshLab aborts on unreferenced vertices and on faces with two coincident corners: it sees neither
    m = _Mesh(V, F, drop_coincident=True)
    if m.empty:
        return m.nan()
    if len(m.v) >= 2**31:
        raise ValueError(f"MeshLab takes at most 2^31 - 1 vertices, got {len(m.v)}")
    if ("scale" in job[1] or job[0] == _ML_APSS) and _several_pieces(m.f, len(m.v)):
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
        from .mesh import vertex_curvature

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
        return _register(scheme_func, name, "MeshLab", q, label,
                         q + r"^{\mathrm{mlab" + (f",{tag}" if tag else "") + "}}", ref, slow=method in MESHLAB_SCALED,
                         start_dependent=method == "Taubin approximation")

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
        return _register(scheme_func, name, "MeshLab", q, f"MeshLab APSS (filterscale {filterscale:g}), {q}",
                         q + r"^{\mathrm{apss}}", ref)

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


# --- gpytoolbox --------------------------------------------------------------------------------------------------
def _boundary_vertices(f: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool: vertices of an edge used by one face only."""
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    key, count = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    once = key[count == 1]
    out = np.zeros(n, dtype=bool)
    out[once // n] = True
    out[once % n] = True
    return out


def _signed_laplacian_H(lv: np.ndarray, mass: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """``0.5 |L V| / mass`` with the sign of ``-(L V) . normal`` (``L`` the cotangent matrix with negative diagonal)."""
    sign = -np.sign(np.einsum("ij,ij->i", lv, normal))
    with np.errstate(all="ignore"):
        return sign * 0.5 * np.linalg.norm(lv, axis=1) / mass


def gpy_K_mixed(V, F):
    """``gpytoolbox.angle_defect(V, F) / diag(gpytoolbox.massmatrix(V, F, "voronoi"))``, (nV,) float64, pointwise.

    gpytoolbox's Voronoi mass is Meyer et al.'s mixed area: this is the built-in
    ``G4_mixed`` (to rounding).  gpytoolbox sets the defect of boundary vertices
    to 0; we give NaN there (undefined), where the mixed area is not positive,
    and at unreferenced vertices.
    """
    gpy = _lib("gpytoolbox", "gpy_K_mixed")
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    mass = np.asarray(gpy.massmatrix(m.v, m.f, "voronoi").diagonal(), dtype=np.float64)
    with np.errstate(all="ignore"):
        k = np.asarray(gpy.angle_defect(m.v, m.f), dtype=np.float64) / mass
    return m.expand(k, ~(mass > 0) | _boundary_vertices(m.f, len(m.v)))


def gpy_H(V, F):
    """Signed mean curvature ``0.5 |M^-1 L V|`` from ``gpytoolbox.cotangent_laplacian`` and its Voronoi mass matrix.

    gpytoolbox's ``L`` is positive semi-definite (``-`` libigl's cotmatrix); the
    sign is that of ``(L V) . N`` with ``N`` gpytoolbox's per-vertex normal, so the
    result is the built-in ``H_mixed`` (positive on an outward sphere).  NaN at
    boundary vertices, where the mixed area is not positive, and at unreferenced
    vertices.
    """
    gpy = _lib("gpytoolbox", "gpy_H")
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    mass = np.asarray(gpy.massmatrix(m.v, m.f, "voronoi").diagonal(), dtype=np.float64)
    lv = -np.asarray(gpy.cotangent_laplacian(m.v, m.f) @ m.v)
    normal = np.asarray(gpy.per_vertex_normals(m.v, m.f), dtype=np.float64)
    return m.expand(_signed_laplacian_H(lv, mass, normal), ~(mass > 0) | _boundary_vertices(m.f, len(m.v)))


# --- robust-laplacian (Sharp & Crane 2020) ------------------------------------------------------------------------
def robust_H(V, F):
    """Signed mean curvature from Sharp & Crane's intrinsic-Delaunay ("tufted") Laplacian, (nV,) float64, pointwise.

    ``L, M = robust_laplacian.mesh_laplacian(V, F)`` (default mollification
    ``1e-5`` of the mean edge length; defined on non-manifold and degenerate
    meshes): ``0.5 |M^-1 L V|`` with the sign of ``(L V) . N``, ``N`` the
    area-weighted vertex normal (positive on an outward sphere).  ``M`` is the
    *barycentric* lumped mass (a third of the incident area, of the intrinsic
    triangulation); on a Delaunay mesh ``L`` is the cotangent Laplacian, so
    this is the cotangent mean curvature over the barycentric area, not
    ``H_mixed``.  NaN at boundary vertices, where ``M`` is not positive, and
    at unreferenced vertices.
    """
    rl = _lib("robust_laplacian", "robust_H")
    m = _Mesh(V, F)
    if m.empty:
        return m.nan()
    L, M = rl.mesh_laplacian(m.v, m.f)
    mass = np.asarray(M.diagonal(), dtype=np.float64)
    lv = -np.asarray(L @ m.v)
    c = m.v[m.f]
    fn = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    normal = np.zeros_like(m.v)
    for k in range(3):
        np.add.at(normal, m.f[:, k], fn)
    return m.expand(_signed_laplacian_H(lv, mass, normal), ~(mass > 0) | _boundary_vertices(m.f, len(m.v)))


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
_register(meshlab_meyer_K, "meshlab_meyer_K", "MeshLab", "K", "MeshLab discrete K (Meyer, mixed area)",
          r"K^{\mathrm{mlab,Meyer}}", _MESHLAB_MEYER)
_register(meshlab_meyer_H, "meshlab_meyer_H", "MeshLab", "H", "MeshLab discrete H (Meyer, mixed area)",
          r"H^{\mathrm{mlab,Meyer}}", _MESHLAB_MEYER)
_register(gpy_K_mixed, "gpy_K_mixed", "gpytoolbox", "K", "gpytoolbox K over the mixed area", r"K^{\mathrm{gpy}}",
          "gpytoolbox angle_defect / massmatrix('voronoi')")
_register(gpy_H, "gpy_H", "gpytoolbox", "H", "gpytoolbox cotangent H (signed)", r"H^{\mathrm{gpy}}",
          "gpytoolbox cotangent_laplacian and massmatrix('voronoi')")
_register(robust_H, "robust_H", "robust-laplacian", "H", "robust-laplacian (intrinsic Delaunay) H",
          r"H^{\mathrm{iDT}}", "Sharp & Crane 2020, A Laplacian for Nonmanifold Triangle Meshes (robust_laplacian)")

#: The default adapters, in display order.
PEERS = tuple(LIBRARY)
