"""What every peer adapter shares: importing its library, the mesh it sees, a per-mesh cache, registration."""

from __future__ import annotations

import hashlib
import importlib
import threading
import warnings

import numpy as np

from .._extras import install_hint
from ..schemes import Scheme, register_scheme

__all__ = ["EXTRA", "LIBRARY", "BALL_SPANS_PIECES", "import_library", "PeerMesh", "several_pieces", "cached",
           "clear_cache", "register", "boundary_vertices", "signed_laplacian_H"]

#: How to install every peer library.
EXTRA = install_hint("peers")
#: Registered adapter name -> the library it calls (filled by :func:`register`).
LIBRARY: dict[str, str] = {}

_PACKAGES = {"igl": "libigl", "trimesh": "trimesh", "pyvista": "pyvista", "pymeshlab": "pymeshlab", "rtree": "rtree",
             "gpytoolbox": "gpytoolbox", "robust_laplacian": "robust-laplacian"}


def import_library(module: str, who: str):
    """Import a peer library, or raise ImportError with one line naming the extra."""
    try:
        with warnings.catch_warnings():  # gpytoolbox 0.3.8 imports deprecated scipy/numpy names: not ours to print
            warnings.simplefilter("ignore", DeprecationWarning)
            return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(f"{who} needs the {_PACKAGES.get(module, module)} package, which is not installed "
                          f"({EXTRA}): {exc}") from None


class PeerMesh:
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


def several_pieces(f: np.ndarray, n: int) -> bool:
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
        C-contiguous (as :class:`PeerMesh` makes them).
    params : tuple
        Everything else the computation depends on (e.g. the fitting radius).
    """
    h = hashlib.blake2b(digest_size=16)
    h.update(v.reshape(-1).view(np.uint8))
    h.update(f.reshape(-1).view(np.uint8))
    return (v.shape, f.shape, params, h.digest())


def cached(family: str, v: np.ndarray, f: np.ndarray, params: tuple, compute):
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


def register(func, name: str, library: str, estimates: str, label: str, latex: str, reference: str,
             slow: bool = False, start_dependent: bool = False, requires: tuple = ()) -> Scheme:
    """Register an adapter as a mesh-level, signed scheme of `library` that needs the packages `requires`.

    The function presents itself as ``curvature.peers.<name>`` (its public home, where
    ``curvature.peers:<name>`` finds it), whichever module of the package defines it.
    """
    func.__module__ = __package__
    rec = register_scheme(func, name=name, estimates=estimates, level="mesh", signed=True, label=label, latex=latex,
                          reference=reference, slow=slow, start_dependent=start_dependent, requires=requires)
    LIBRARY[name] = library
    return rec


# --- cotangent Laplacians (gpytoolbox, robust-laplacian) ------------------------------------------------------
def boundary_vertices(f: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool: vertices of an edge used by one face only."""
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    key, count = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    once = key[count == 1]
    out = np.zeros(n, dtype=bool)
    out[once // n] = True
    out[once % n] = True
    return out


def signed_laplacian_H(lv: np.ndarray, mass: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """``0.5 |L V| / mass`` with the sign of ``-(L V) . normal`` (``L`` the cotangent matrix with negative diagonal)."""
    sign = -np.sign(np.einsum("ij,ij->i", lv, normal))
    with np.errstate(all="ignore"):
        return sign * 0.5 * np.linalg.norm(lv, axis=1) / mass
