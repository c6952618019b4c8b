"""Pointwise curvature of a mesh in one call, in libigl's spirit: K, H and the principal curvatures.

Each function takes ``(V, F)`` arrays or one mesh object (``trimesh.Trimesh``, triangulated
``pyvista.PolyData``, anything with ``.vertices``/``.faces``), runs :func:`curvature.vertex_curvature` with
the scheme :data:`curvature.schemes.PREFERRED` gives for the quantity (whose comment says why each was
chosen) or the one asked for, and checks that the scheme estimates that quantity.
"""

from __future__ import annotations

from .mesh import vertex_curvature
from .schemes import PREFERRED, SchemeError, get_scheme

__all__ = ["gaussian_curvature", "mean_curvature", "principal_curvatures"]


def _checked(function: str, scheme, quantity: str):
    rec = get_scheme(scheme)
    if rec.estimates != quantity:
        raise SchemeError(f"{function}: {rec.where} estimates {rec.estimates or 'no curvature'}, not {quantity}; "
                          f"use vertex_curvature for it")
    return rec


def _evaluate(function, vertices, faces, names, return_status, fix_orientation, n_threads):
    out = vertex_curvature(vertices, faces, list(names), return_status=return_status,
                           fix_orientation=fix_orientation, n_threads=n_threads)
    return out if return_status else (out, None)


def gaussian_curvature(vertices, faces=None, *, scheme: str | None = None, return_status: bool = False,
                       fix_orientation: bool = False, n_threads: int | None = None):
    """Pointwise Gaussian curvature at every vertex.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        Vertex positions, or a ``trimesh.Trimesh`` / triangulated
        ``pyvista.PolyData`` / object with ``.vertices`` and ``.faces`` in
        place of both arrays.
    faces : (F, 3) int array_like
        Consistently oriented triangles (omit with a mesh object).
    scheme : str, optional
        Any scheme estimating ``K`` (``package.module:function`` too).
        Default ``PREFERRED["K"]`` = ``"G2"``, the defect over the
        circumcentric area ``S_p`` (eq:k2): it converges with order 2 on
        irregular meshes of umbilic surfaces and at regular vertices of
        valence 6, and does not depend on the vertex numbering (G5 does).
    return_status : bool
        Also return the :class:`curvature.VertexStatus` codes.
    fix_orientation : bool
        As for :func:`curvature.vertex_curvature`.
    n_threads : int, optional
        As for :func:`curvature.vertex_curvature`.

    Returns
    -------
    K : (V,) float64 ndarray
        Pointwise (not integrated: the angular defect divided by an area).
        NaN at boundary, non-manifold, unreferenced and degenerate vertices.
    status : (V,) uint16 ndarray
        Only with ``return_status=True``.

    Raises
    ------
    curvature.SchemeError
        A scheme that does not estimate K (or an unknown one).
    ValueError
        An invalid mesh, as for :func:`curvature.vertex_curvature`.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> V, F = curvature.generate.icosphere(4)
    >>> K = curvature.gaussian_curvature(V, F)
    >>> bool(np.abs(K - 1).max() < 0.01)
    True
    """
    name = _checked("gaussian_curvature", PREFERRED["K"] if scheme is None else scheme, "K").name
    out, status = _evaluate("gaussian_curvature", vertices, faces, [name], return_status, fix_orientation, n_threads)
    return (out[name], status) if return_status else out[name]


def mean_curvature(vertices, faces=None, *, scheme: str | None = None, return_status: bool = False,
                   fix_orientation: bool = False, n_threads: int | None = None):
    """Pointwise mean curvature at every vertex, signed by default.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        As for :func:`gaussian_curvature`.
    faces : (F, 3) int array_like
        Consistently oriented triangles (omit with a mesh object).
    scheme : str, optional
        Any scheme estimating ``H``.  Default ``PREFERRED["H"]`` =
        ``"H1_signed"``: the paper's cotangent mean curvature (eq:dism) over
        ``S_p`` with a sign, positive on a sphere whose faces are oriented
        outward (libigl's and trimesh's convention), so concave regions are
        negative.  It converges with order 2 on irregular meshes of umbilic
        surfaces and at regular vertices of every valence; libigl's
        mixed-area H (``"H_mixed"``) does not converge on random meshes.
        ``"H1"`` is the paper's unsigned value ``|H|``.
    return_status, fix_orientation, n_threads
        As for :func:`gaussian_curvature`.

    Returns
    -------
    H : (V,) float64 ndarray
        Pointwise; NaN where the vertex is undefined.
    status : (V,) uint16 ndarray
        Only with ``return_status=True``.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> V, F = curvature.generate.icosphere(4)
    >>> H = curvature.mean_curvature(V, F)           # unit sphere, outward faces: H = +1
    >>> bool(np.abs(H - 1).max() < 0.01)
    True
    >>> bool(np.abs(curvature.mean_curvature(V, F[:, ::-1]) + 1).max() < 0.01)   # inward: -1
    True
    """
    name = _checked("mean_curvature", PREFERRED["H"] if scheme is None else scheme, "H").name
    out, status = _evaluate("mean_curvature", vertices, faces, [name], return_status, fix_orientation, n_threads)
    return (out[name], status) if return_status else out[name]


def principal_curvatures(vertices, faces=None, *, schemes: tuple[str, str] | None = None,
                         return_status: bool = False, fix_orientation: bool = False, n_threads: int | None = None):
    """Pointwise principal curvatures ``k_min <= k_max`` at every vertex.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        As for :func:`gaussian_curvature`.
    faces : (F, 3) int array_like
        Consistently oriented triangles (omit with a mesh object).
    schemes : (str, str), optional
        Schemes estimating ``k_min`` and ``k_max``.  Default
        ``(PREFERRED["k_min"], PREFERRED["k_max"])`` = ``("k_min_signed",
        "k_max_signed")``: ``H1_signed -/+ sqrt(max(H1_signed^2 - G5, 0))``
        (remark after Theorem 5.2), signed like :func:`mean_curvature`.
        They need G5, so they inherit its limits: undefined or inaccurate at
        valence-3 and valence-4 vertices, about ``sqrt(eps)`` accurate at
        umbilic points, and dependent on the vertex numbering (each ring
        starts at its smallest-index neighbour).
    return_status, fix_orientation, n_threads
        As for :func:`gaussian_curvature`.

    Returns
    -------
    k_min, k_max : (V,) float64 ndarray
        Pointwise; NaN where the vertex is undefined.
    status : (V,) uint16 ndarray
        Only with ``return_status=True`` (a third element).

    Examples
    --------
    >>> import numpy as np, curvature
    >>> V, F = curvature.generate.icosphere(4)
    >>> k1, k2 = curvature.principal_curvatures(V, F)
    >>> bool(np.all(k1 <= k2)) and bool(np.abs(k2 - 1).max() < 0.05)
    True
    """
    pair = (PREFERRED["k_min"], PREFERRED["k_max"]) if schemes is None else tuple(schemes)
    if len(pair) != 2:
        raise SchemeError(f"principal_curvatures: schemes must be two names (k_min, k_max), got {schemes!r:.80}")
    lo, hi = pair
    names = [_checked("principal_curvatures", lo, "k_min").name, _checked("principal_curvatures", hi, "k_max").name]
    out, status = _evaluate("principal_curvatures", vertices, faces, names, return_status, fix_orientation,
                            n_threads)
    k = (out[names[0]], out[names[1]])
    return (*k, status) if return_status else k

