"""libigl's estimators: the mixed-area K and H, and the quadric fit of ``igl.principal_curvature``."""

from __future__ import annotations

import numpy as np

from ..schemes import Scheme
from ._common import PeerMesh, cached, import_library, register

__all__ = [
    "QUADRIC_RADIUS", "igl_K_mixed", "igl_H", "make_igl_quadric", "igl_quadric_K", "igl_quadric_H", "igl_quadric_k_min",
    "igl_quadric_k_max",
]

#: Default ``radius`` of ``igl.principal_curvature`` (its own default; at least 2: libigl replaces 1 by 2).
QUADRIC_RADIUS = 5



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
    igl = import_library("igl", "igl_K_mixed")
    m = PeerMesh(V, F)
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
    igl = import_library("igl", "igl_H")
    m = PeerMesh(V, F)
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
    igl = import_library("igl", who)

    def compute():
        _, _, pv1, pv2, bad = igl.principal_curvature(v, f, int(radius))
        pv1, pv2 = np.asarray(pv1, dtype=np.float64), np.asarray(pv2, dtype=np.float64)
        mask = np.zeros(len(v), dtype=bool)
        mask[np.asarray(bad, dtype=np.int64)] = True
        # libigl returns (PV1, PV2) = (maximal, minimal), signed positive on an outward sphere
        out = np.minimum(pv1, pv2), np.maximum(pv1, pv2), mask
        for a in out:  # shared by every caller with this mesh (see cached)
            a.flags.writeable = False
        return out

    return cached("igl.principal_curvature", v, f, (int(radius),), compute)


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
            m = PeerMesh(V, F)
            if m.empty:
                return m.nan()
            kmin, kmax, bad = _igl_principal(m.v, m.f, radius, name)
            val = {"K": kmin * kmax, "H": 0.5 * (kmin + kmax), "k_min": kmin, "k_max": kmax}[q]
            return m.expand(val, bad)

        scheme_func.__name__ = scheme_func.__qualname__ = name
        scheme_func.__doc__ = (f"``{q}`` of ``igl.principal_curvature(V, F, radius={radius})``, (nV,) float64; "
                               "NaN at the vertices libigl reports as bad and at unreferenced vertices.")
        latex = {"K": "K", "H": "H", "k_min": r"k_{\min}", "k_max": r"k_{\max}"}[q]
        return register(scheme_func, name, "libigl", q, f"libigl quadric fit (radius {radius}), {q}",
                         latex + r"^{\mathrm{igl,quad}" + (f",{radius}" if suffix else "") + "}", ref, slow=True,
                         requires=("igl",))

    return {q: quantity(q) for q in ("K", "H", "k_min", "k_max")}


# --- registrations -----------------------------------------------------------------------------------------------
_MEYER = "Meyer, Desbrun, Schroeder, Barr 2003 (libigl)"
register(igl_K_mixed, "igl_K_mixed", "libigl", "K", "libigl K over the mixed area", r"K^{\mathrm{igl}}",
          f"libigl gaussian_curvature / massmatrix(VORONOI); {_MEYER}", requires=("igl",))
register(igl_H, "igl_H", "libigl", "H", "libigl cotangent H (signed)", r"H^{\mathrm{igl}}",
          f"libigl cotmatrix and massmatrix(VORONOI); {_MEYER}", requires=("igl",))
_quadric = make_igl_quadric(QUADRIC_RADIUS)
# module attributes, so that ``curvature.peers:igl_quadric_K`` (and an entry point) names them
igl_quadric_K, igl_quadric_H, igl_quadric_k_min, igl_quadric_k_max = (
    _quadric[q].func for q in ("K", "H", "k_min", "k_max"))
