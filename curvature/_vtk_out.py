"""Per-vertex values as VTK files that ParaView opens: ``.vtu`` (meshio) and ``.vtp`` (PyVista).

Called by :func:`curvature.write_vertex_values` after it has checked the arrays; each value becomes one point
array (float64, NaN kept), the status codes one ``uint32`` point array ``status``.  Both are VTK XML files,
written to a temp file beside the target and moved onto it, like every output of the library.
"""

from __future__ import annotations

import numpy as np

__all__ = ["VTK_FORMATS", "write_vtk"]

#: Extension -> (extra needed, or None for a core dependency).
VTK_FORMATS = {".vtu": None, ".vtp": "vtk"}


def _vtu(tmp: str, v: np.ndarray, f: np.ndarray, point_data: dict) -> None:
    import meshio

    meshio.write(tmp, meshio.Mesh(v, [("triangle", f)], point_data=point_data), file_format="vtu",
                 compression="zlib")


def _vtp(tmp: str, v: np.ndarray, f: np.ndarray, point_data: dict) -> None:
    import pyvista as pv
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    mesh = pv.PolyData.from_regular_faces(v, f) if f.size else pv.PolyData(v)
    for key, arr in point_data.items():
        mesh.point_data[key] = arr
    writer = vtkXMLPolyDataWriter()  # pyvista's save() picks the writer from the extension; the temp file has none
    writer.SetFileName(tmp)
    writer.SetInputData(mesh)
    writer.SetDataModeToBinary()
    if writer.Write() != 1:
        raise OSError(f"VTK could not write {tmp}")


def write_vtk(name: str, ext: str, v: np.ndarray, f: np.ndarray, cols: dict, status) -> None:
    """Write checked arrays to `name` (``.vtu`` or ``.vtp``) atomically.

    Parameters
    ----------
    name : str
        Target path.
    ext : {".vtu", ".vtp"}
    v : (V, 3) float64 ndarray
    f : (F, 3) int64 ndarray
        Valid vertex indices.
    cols : dict of str to (V,) float64 ndarray
        One point array each.
    status : (V,) uint32 ndarray or None
        Stored as the point array ``status``.

    Raises
    ------
    curvature._extras.MissingExtra
        ``.vtp`` without PyVista (the ``vtk`` extra).
    OSError
        The file cannot be written (`name` is then untouched).
    """
    from ._extras import require_extra
    from .atomic import atomic_write

    extra = VTK_FORMATS[ext]
    if extra:
        require_extra(extra, f"{name}: writing {ext}")
    point_data = dict(cols)
    if status is not None:
        point_data["status"] = np.asarray(status, dtype=np.uint32)
    write = _vtp if ext == ".vtp" else _vtu
    with atomic_write(name, "wb") as (fh, tmp):
        fh.close()
        write(tmp, v, np.asarray(f, dtype=np.int64), point_data)
