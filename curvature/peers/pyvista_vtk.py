"""VTK's ``vtkCurvatures`` through PyVista: Gaussian and mean curvature."""

from __future__ import annotations

import numpy as np

from ._common import PeerMesh, import_library, register

__all__ = ['vtk_K', 'vtk_H']


# --- VTK (PyVista) -----------------------------------------------------------------------------------------------
def _vtk(V, F, kind: str, who: str) -> np.ndarray:
    pv = import_library("pyvista", who)
    m = PeerMesh(V, F)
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


register(vtk_K, "vtk_K", "VTK", "K", "VTK (PyVista) Gaussian curvature", r"K^{\mathrm{vtk}}",
          "VTK vtkCurvatures via pyvista.PolyData.curvature('gaussian')", requires=("pyvista",))
register(vtk_H, "vtk_H", "VTK", "H", "VTK (PyVista) mean curvature", r"H^{\mathrm{vtk}}",
          "VTK vtkCurvatures via pyvista.PolyData.curvature('mean')", requires=("pyvista",))
