"""Per-vertex curvature of triangle meshes: the public mesh API.

A mesh is ``vertices`` ``(V, 3)`` float and ``faces`` ``(F, 3)`` int (vertex
indices).  The one-ring of every vertex is built from the faces, fully
vectorized (:mod:`curvature._topology`, whose docstring gives the ring order and
how fans are found), then every ring-level scheme is evaluated on all rings of
one valence at once; mesh-level schemes get the whole mesh.  Ring-level values
are exactly those of :func:`curvature.ring_curvature` on the rings returned by
:func:`one_rings` (there is a single implementation of each scheme).

Layout: :mod:`curvature._mesh_validate` checks the arrays,
:mod:`curvature._topology` builds statuses and rings, this module evaluates.
The mesh measures :func:`unique_edges`, :func:`euler_characteristic`,
:func:`mean_edge_length` and :func:`check_closed_manifold` share the ring
builder's edge pairing.
"""

from __future__ import annotations

import numpy as np

from ._edges import orient_faces
from ._measures import check_closed_manifold, euler_characteristic, mean_edge_length, unique_edges
from ._mesh_objects import split_mesh_args
from ._mesh_validate import validate_mesh
from ._topology import (
    _compiled,
    _eval_tasks,
    _offsets,
    _run,
    _topology,
    gather_rings,
    one_rings,
)
from ._validate import as_n_threads
from ._vertex_status import _UNUSABLE, VertexStatus
from .evaluate import call_scheme, ring_curvature, ring_status

__all__ = [
    "VertexStatus",
    "vertex_curvature",
    "vertex_status",
    "one_rings",
    "gather_rings",
    "validate_mesh",
    "orient_faces",
    "unique_edges",
    "euler_characteristic",
    "mean_edge_length",
    "check_closed_manifold",
]


def vertex_curvature(vertices, faces=None, scheme=None, *, return_status: bool = False, fix_orientation: bool = False,
                     n_threads: int | None = None, return_bound: bool = False):
    """Per-vertex discrete curvature of a triangle mesh.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        Vertex positions (finite).  Or, in place of ``vertices, faces``, one
        ``trimesh.Trimesh``, triangulated ``pyvista.PolyData`` or any object
        with ``.vertices`` and ``.faces``: ``vertex_curvature(mesh, "G2")``
        gives the values of its arrays (neither library is imported
        otherwise).
    faces : (F, 3) int array_like
        Triangles, consistently oriented.  The orientation fixes the ring
        direction (counter-clockwise about it) and so only affects G5 and
        ``k_min``/``k_max``.
    scheme : str or sequence of str
        Names from :data:`curvature.SCHEMES`, as in
        :func:`curvature.ring_curvature`; with a sequence the shared per-ring
        geometry is computed once.  Pointwise schemes (G1-G5, G4_mixed, H1,
        k_min, k_max) are curvatures; ``defect`` is integrated (radians),
        ``area_voronoi`` / ``area_mixed`` are areas.
    return_status : bool
        Also return the per-vertex :class:`VertexStatus` codes.
    fix_orientation : bool
        If two faces sharing an edge are inconsistently oriented, re-orient
        the faces (majority orientation of each connected component, see
        :func:`orient_faces`) and warn with the number of flipped faces,
        instead of raising ``ValueError``.
    n_threads : int, optional
        Threads over blocks of vertices (ring building and evaluation; numpy
        and the compiled path release the GIL); default ``min(2, cpu_count)``,
        never more than ``cpu_count``.  Results do not depend on it.
    return_bound : bool
        Also return each vertex's rounding bound per scheme (absolute, in the
        value's units; ``return_bound`` of :func:`curvature.ring_curvature`):
        ``|value| <= bound`` means no correct digit.  NaN where the value is
        NaN or no bound is derived (mesh-level schemes among them).

    Returns
    -------
    values : (V,) float64 ndarray, or dict of str to (V,) float64 ndarray
        One array for a single name, a dict in the order asked for a
        sequence.  Value at vertex ``p`` = ``ring_curvature`` of its one-ring
        (order: counter-clockwise, starting at the smallest neighbour index),
        bit for bit.  NaN where the vertex status is non-zero: boundary
        vertices (open fan), non-manifold and unreferenced vertices, and
        degenerate rings.
    status : (V,) uint16 ndarray
        Only with ``return_status=True``; see :class:`VertexStatus`.
    bound : (V,) float64 ndarray, or dict of str to (V,) float64 ndarray
        Only with ``return_bound=True``, shaped like `values` (last).

    Raises
    ------
    ValueError
        Invalid arrays, naming the vertex or face (see :func:`validate_mesh`);
        inconsistent orientation without `fix_orientation`, naming both faces
        and the edge; non-orientable component with `fix_orientation`;
        unknown scheme names; a PyVista mesh with non-triangular faces.
    TypeError
        No scheme, or no faces with arrays.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> from curvature.generate import icosphere
    >>> v, f = icosphere(3)
    >>> k = curvature.vertex_curvature(v, f, "G2")
    >>> bool(np.abs(k - 1).max() < 0.05)
    True
    """
    from .schemes import resolve_schemes

    vertices, faces, scheme = split_mesh_args(vertices, faces, scheme, function="vertex_curvature",
                                              rest_name="the scheme")
    if scheme is None:
        raise TypeError("vertex_curvature: missing scheme, e.g. 'G2' or ['G2', 'H1_signed'] (curvature.SCHEMES); "
                        "curvature.gaussian_curvature / mean_curvature / principal_curvatures pick one for you")
    recs, single = resolve_schemes(scheme)
    n_threads = as_n_threads(n_threads)
    v, f, groups, status = _topology(vertices, faces, fix_orientation, n_threads)
    out = {r.name: np.full(v.shape[0], np.nan) for r in recs}
    bound = {r.name: np.full(v.shape[0], np.nan) for r in recs} if return_bound else None
    ring_level = [r for r in recs if r.level == "ring"]
    compiled = _compiled(v.shape[0])

    def evaluate(vids, ring):
        # mesh-level schemes are not evaluated here; [] still gives the ring status
        rings = _offsets(v, vids, ring, compiled)
        # jit_size: the mesh's vertex count chooses the compiled ring path, as it chose the topology's
        vals, st, *bnd = ring_curvature(rings, ring_level or ["defect"], n_threads=1, return_status=True,
                                        return_bound=return_bound, jit_size=v.shape[0])
        for r in ring_level:
            out[r.name][vids] = vals[r.name]
            if bnd:
                bound[r.name][vids] = bnd[0][r.name]
        if st.any():
            status[vids] |= VertexStatus.from_ring_status(st)

    _run(evaluate, _eval_tasks(groups), n_threads, sum(g[1].shape[0] for g in groups))
    for r in recs:
        if r.level == "mesh":  # the whole mesh at once; NaN where the vertex or its ring is unusable
            with np.errstate(all="ignore"):
                val = call_scheme(r, (v, f), v.shape[0])
            out[r.name] = np.where((status & int(_UNUSABLE)) != 0, np.nan, val)
            status[np.isinf(out[r.name])] |= np.uint16(VertexStatus.OVERFLOW)
    result = out[recs[0].name] if single else out
    extra = (status,) if return_status else ()
    if return_bound:
        extra += (bound[recs[0].name] if single else bound,)
    return (result, *extra) if extra else result


def vertex_status(vertices, faces=None, *, fix_orientation: bool = False) -> np.ndarray:
    """Per-vertex :class:`VertexStatus` codes: why a vertex's curvature is NaN.

    Parameters
    ----------
    vertices : (V, 3) float array_like, or a mesh object
        As for :func:`vertex_curvature` (a mesh object replaces both arrays).
    faces : (F, 3) int array_like
    fix_orientation : bool
        As for :func:`vertex_curvature`.

    Returns
    -------
    status : (V,) uint16 ndarray
        0 where every scheme is defined; otherwise the OR of ``BOUNDARY``,
        ``NON_MANIFOLD``, ``UNREFERENCED``, ``DEGENERATE`` (with the ring
        reason ``ZERO_EDGE`` / ``DEGENERATE_TRIANGLE`` / ``LOW_VALENCE``).
        ``VertexStatus.describe(code)`` gives words.  Identical to the status
        returned by ``vertex_curvature(..., return_status=True)``, except for
        ``OVERFLOW``, which is about the values of the schemes asked there.
    """
    vertices, faces, _ = split_mesh_args(vertices, faces, None, function="vertex_status", rest_name=None)
    v, _, groups, status = _topology(vertices, faces, fix_orientation)
    compiled = _compiled(v.shape[0])

    def evaluate(vids, ring):
        st = ring_status(_offsets(v, vids, ring, compiled), jit_size=v.shape[0])
        if st.any():
            status[vids] |= VertexStatus.from_ring_status(st)

    _run(evaluate, _eval_tasks(groups), None, sum(g[1].shape[0] for g in groups))
    return status
