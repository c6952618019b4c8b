"""The curvature estimators of other libraries, registered as mesh-level schemes.

One module per library: :mod:`curvature.peers.libigl`, :mod:`curvature.peers.trimesh_balls`,
:mod:`curvature.peers.pyvista_vtk`, :mod:`curvature.peers.meshlab`, :mod:`curvature.peers.laplacians`
(gpytoolbox, robust-laplacian); what they share is in ``curvature.peers._common``.  Every adapter and factory is
importable from here (``curvature.peers:make_igl_quadric``, ``curvature.peers:igl_K_mixed``) and presents itself
as ``curvature.peers.<name>``; each record says which packages it needs (:attr:`curvature.Scheme.requires`).

Importing this package registers the adapters below (``level="mesh"``:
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
  that it refuses (a non-manifold edge), with a RuntimeWarning
  (:data:`MESHLAB_ABORT`; each call runs in a child process of a lean MeshLab
  server, :class:`curvature.peers.meshlab.MeshLabServer`, so an abort costs
  only that child, and one bad component does not poison the others);
* ``meshlab_pca_*``, ``meshlab_sdq_*``, ``meshlab_apss_*`` and ``trimesh_ball_f*``
  (spatial neighbourhoods: a ball of a fixed fraction of the bounding-box
  diagonal, APSS's point neighbourhood): every vertex of a mesh with more than
  one connected component, with a RuntimeWarning (:data:`BALL_SPANS_PIECES`:
  on :func:`curvature.ring_curvature`'s batch of fans the ball would hold other
  fans; it was also quadratic there, 21 s per valence for PCA);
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

# Importing a module registers its adapters: this order is the display order (PEERS, list_schemes).
# isort: off
from ._common import BALL_SPANS_PIECES, EXTRA, LIBRARY, clear_cache  # noqa: F401 - BALL_SPANS_PIECES: public
from .libigl import (
    QUADRIC_RADIUS,
    igl_H,
    igl_K_mixed,
    igl_quadric_H,
    igl_quadric_K,
    igl_quadric_k_max,
    igl_quadric_k_min,
    make_igl_quadric,
)
from .trimesh_balls import BALL_FACTOR, make_trimesh_ball, trimesh_ball_H, trimesh_ball_K
from .pyvista_vtk import vtk_H, vtk_K
from .meshlab import (  # noqa: F401 - its constants: public, named in the docstring
    APSS_SCALE,
    MESHLAB_ABORT,
    MESHLAB_METHOD,
    MESHLAB_METHODS,
    MESHLAB_SCALE,
    MESHLAB_SCALED,
    make_meshlab_apss,
    make_meshlab_principal,
    meshlab_apss_H,
    meshlab_apss_K,
    meshlab_H,
    meshlab_K,
    meshlab_meyer_H,
    meshlab_meyer_K,
    meshlab_nc_H,
    meshlab_nc_K,
    meshlab_pca_H,
    meshlab_pca_K,
    meshlab_sdq_H,
    meshlab_sdq_K,
    meshlab_taubin_H,
    meshlab_taubin_K,
)
from .laplacians import gpy_H, gpy_K_mixed, robust_H
# isort: on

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

#: Adapters whose value changes (beyond a sign) when the orientation is reversed: MeshLab's Normal Cycles (see Notes).
ORIENTATION_DEPENDENT = ("meshlab_nc_K", "meshlab_nc_H")
#: Name prefixes of the adapters that look at a spatial neighbourhood, NaN on a mesh of several components
#: (:data:`BALL_SPANS_PIECES`), so on every batch of one-ring fans; trimesh's balls are NaN on a lone fan anyway.
SPATIAL = ("meshlab_pca", "meshlab_sdq", "meshlab_apss", "trimesh_ball_f")
#: The built-in scheme each adapter equals (to rounding), where there is one.
EQUIVALENT = {"igl_K_mixed": "G4_mixed", "igl_H": "H_mixed", "vtk_K": "G1", "meshlab_meyer_K": "G4_mixed",
              "meshlab_meyer_H": "H_mixed", "gpy_K_mixed": "G4_mixed", "gpy_H": "H_mixed"}

#: The default adapters, in display order (the order of the imports above, which register them).
PEERS = tuple(LIBRARY)
