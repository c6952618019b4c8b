"""Cotangent-Laplacian estimators of gpytoolbox and robust-laplacian (Sharp & Crane 2020)."""

from __future__ import annotations

import numpy as np

from ._common import PeerMesh, boundary_vertices, import_library, register, signed_laplacian_H

__all__ = ['gpy_K_mixed', 'gpy_H', 'robust_H']


def gpy_K_mixed(V, F):
    """``gpytoolbox.angle_defect(V, F) / diag(gpytoolbox.massmatrix(V, F, "voronoi"))``, (nV,) float64, pointwise.

    gpytoolbox's Voronoi mass is Meyer et al.'s mixed area: this is the built-in
    ``G4_mixed`` (to rounding).  gpytoolbox sets the defect of boundary vertices
    to 0; we give NaN there (undefined), where the mixed area is not positive,
    and at unreferenced vertices.
    """
    gpy = import_library("gpytoolbox", "gpy_K_mixed")
    m = PeerMesh(V, F)
    if m.empty:
        return m.nan()
    mass = np.asarray(gpy.massmatrix(m.v, m.f, "voronoi").diagonal(), dtype=np.float64)
    with np.errstate(all="ignore"):
        k = np.asarray(gpy.angle_defect(m.v, m.f), dtype=np.float64) / mass
    return m.expand(k, ~(mass > 0) | boundary_vertices(m.f, len(m.v)))


def gpy_H(V, F):
    """Signed mean curvature ``0.5 |M^-1 L V|`` from ``gpytoolbox.cotangent_laplacian`` and its Voronoi mass matrix.

    gpytoolbox's ``L`` is positive semi-definite (``-`` libigl's cotmatrix); the
    sign is that of ``(L V) . N`` with ``N`` gpytoolbox's per-vertex normal, so the
    result is the built-in ``H_mixed`` (positive on an outward sphere).  NaN at
    boundary vertices, where the mixed area is not positive, and at unreferenced
    vertices.
    """
    gpy = import_library("gpytoolbox", "gpy_H")
    m = PeerMesh(V, F)
    if m.empty:
        return m.nan()
    mass = np.asarray(gpy.massmatrix(m.v, m.f, "voronoi").diagonal(), dtype=np.float64)
    lv = -np.asarray(gpy.cotangent_laplacian(m.v, m.f) @ m.v)
    normal = np.asarray(gpy.per_vertex_normals(m.v, m.f), dtype=np.float64)
    return m.expand(signed_laplacian_H(lv, mass, normal), ~(mass > 0) | boundary_vertices(m.f, len(m.v)))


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
    rl = import_library("robust_laplacian", "robust_H")
    m = PeerMesh(V, F)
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
    return m.expand(signed_laplacian_H(lv, mass, normal), ~(mass > 0) | boundary_vertices(m.f, len(m.v)))


register(gpy_K_mixed, "gpy_K_mixed", "gpytoolbox", "K", "gpytoolbox K over the mixed area", r"K^{\mathrm{gpy}}",
          "gpytoolbox angle_defect / massmatrix('voronoi')", requires=("gpytoolbox",))
register(gpy_H, "gpy_H", "gpytoolbox", "H", "gpytoolbox cotangent H (signed)", r"H^{\mathrm{gpy}}",
          "gpytoolbox cotangent_laplacian and massmatrix('voronoi')", requires=("gpytoolbox",))
register(robust_H, "robust_H", "robust-laplacian", "H", "robust-laplacian (intrinsic Delaunay) H",
          r"H^{\mathrm{iDT}}", "Sharp & Crane 2020, A Laplacian for Nonmanifold Triangle Meshes (robust_laplacian)",
         requires=("robust_laplacian",))
