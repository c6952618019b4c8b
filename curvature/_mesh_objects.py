"""Mesh objects of other libraries in and out: ``trimesh.Trimesh``, ``pyvista.PolyData``, anything with
``.vertices``/``.faces``.

The library's primary form is the pair of arrays ``(V, F)``.  Every public mesh function
(:func:`curvature.vertex_curvature`, :func:`curvature.vertex_status`, :func:`curvature.one_rings` and the
pointwise entry points of :mod:`curvature._pointwise`) also takes one mesh object in place of the pair; this
module turns it into arrays.  Neither trimesh nor PyVista is imported here: an object is recognised by the
module its class comes from and read through its attributes, so passing arrays never loads either library.
"""

from __future__ import annotations

import numpy as np

__all__ = ["is_mesh_object", "mesh_arrays", "split_mesh_args", "attach_values"]


def _library(obj) -> str:
    """The top-level package of `obj`'s class (``"trimesh"``, ``"pyvista"``, ...)."""
    return (type(obj).__module__ or "").split(".", 1)[0]


def _kind(obj) -> str:
    """``"module.Class"`` of `obj`, for messages."""
    return f"{_library(obj)}.{type(obj).__name__}"


def is_mesh_object(obj) -> bool:
    """True for a mesh object (not an array): a PyVista dataset, or anything with ``.vertices`` and ``.faces``."""
    if isinstance(obj, (np.ndarray, list, tuple)) or obj is None:
        return False
    if _library(obj) == "pyvista":
        return True
    return hasattr(obj, "vertices") and hasattr(obj, "faces")


def _pyvista_arrays(obj) -> tuple[np.ndarray, np.ndarray]:
    """Points and triangles of a ``pyvista.PolyData``; ``ValueError`` (one line) for anything else."""
    kind = _kind(obj)
    if type(obj).__name__ != "PolyData" or not hasattr(obj, "GetPolys"):
        raise ValueError(f"mesh: {kind} is not a surface; pass a pyvista.PolyData "
                         "(e.g. mesh.extract_surface().triangulate())")
    n_strips = int(obj.GetNumberOfStrips())
    if n_strips:
        raise ValueError(f"mesh: {kind} has {n_strips} triangle strips; call mesh.triangulate() first")
    from vtkmodules.util.numpy_support import vtk_to_numpy  # pyvista is loaded, so vtk is

    polys = obj.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    sizes = np.diff(offsets)
    bad = np.flatnonzero(sizes != 3)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"mesh: {kind} face {i} has {int(sizes[i])} vertices ({bad.size} of {sizes.size} faces "
                         "are not triangles); call mesh.triangulate() first")
    points = np.asarray(obj.points)
    return points, conn.reshape(-1, 3)


def mesh_arrays(obj) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices, faces)`` of a mesh object, as arrays (not copied where the object's arrays can be used).

    Parameters
    ----------
    obj : trimesh.Trimesh, pyvista.PolyData, or any object with ``.vertices`` and ``.faces``
        A PyVista mesh must be all triangles (``mesh.triangulate()``); its
        float32 points are used as they are (the library computes in float64).

    Returns
    -------
    vertices : (V, 3) ndarray
    faces : (F, 3) ndarray

    Raises
    ------
    ValueError
        One line naming the object's type: a PyVista dataset that is not a
        ``PolyData``, or one with non-triangular faces or triangle strips.
    TypeError
        An object that is not a mesh.
    """
    if _library(obj) == "pyvista":
        return _pyvista_arrays(obj)
    if not is_mesh_object(obj):
        raise TypeError(f"mesh: expected (vertices, faces) arrays or a mesh object with .vertices and .faces, "
                        f"got {type(obj).__name__}")
    return np.asarray(obj.vertices), np.asarray(obj.faces)


def split_mesh_args(vertices, faces, rest, *, function: str, rest_name: str | None):
    """The ``(V, F, rest)`` of a call that may pass a mesh object in place of ``(vertices, faces)``.

    With a mesh object first, the second positional argument is the one after
    the pair (``vertex_curvature(mesh, "G2")``: the scheme).  Returns the arrays
    and the value of that argument.

    Raises
    ------
    TypeError
        A mesh object together with both later arguments, or arrays without faces.
    """
    if is_mesh_object(vertices):
        if faces is not None and rest is not None:
            raise TypeError(f"{function}: a mesh object replaces (vertices, faces); pass it with "
                            f"{rest_name or 'nothing else'}, not with faces too")
        if faces is not None:
            if rest_name is None:
                raise TypeError(f"{function}: a mesh object replaces (vertices, faces); pass no faces with it")
            rest = faces
        v, f = mesh_arrays(vertices)
        return v, f, rest
    if _library(vertices) in ("trimesh", "open3d", "meshio"):  # e.g. a trimesh.Scene or PointCloud
        raise TypeError(f"{function}: {_kind(vertices)} is not a triangle mesh with .vertices and .faces"
                        + (" (a trimesh.Scene: scene.to_geometry())" if type(vertices).__name__ == "Scene" else ""))
    if faces is None:
        raise TypeError(f"{function}: missing faces; pass (vertices, faces) arrays or one mesh object "
                        "(trimesh.Trimesh, pyvista.PolyData, or anything with .vertices and .faces)")
    return vertices, faces, rest


def attach_values(mesh, values, status=None):
    """Store per-vertex values on a mesh object, for its own viewers and writers.

    Parameters
    ----------
    mesh : trimesh.Trimesh or pyvista.PolyData
        trimesh: each array goes into ``mesh.vertex_attributes[name]`` (which
        trimesh's PLY exporter writes as vertex properties); PyVista: into
        ``mesh.point_data[name]`` (shown by ``mesh.plot(scalars=name)`` and
        written by ``mesh.save("m.vtp")``).
    values : dict of str to (V,) float ndarray, or (V,) float ndarray
        E.g. the dict of :func:`curvature.vertex_curvature`; a single array is
        stored as ``"curvature"``.
    status : (V,) int ndarray, optional
        :class:`curvature.VertexStatus` codes, stored as ``"status"`` (uint32,
        as in the library's files; trimesh's PLY export writes uint16 as
        ``ushort``, which meshio cannot read).

    Returns
    -------
    mesh
        The same object (changed in place).

    Raises
    ------
    ValueError
        An array whose length is not the mesh's vertex count, or a key that is not a non-empty string.
    TypeError
        An object other than a trimesh or PyVista mesh.

    Examples
    --------
    >>> import trimesh, curvature
    >>> m = trimesh.creation.icosphere(subdivisions=3)
    >>> m = curvature.attach_values(m, {"K": curvature.gaussian_curvature(m)})
    >>> round(float(m.vertex_attributes["K"].mean()), 2)
    1.0
    """
    lib = _library(mesh)
    if lib == "trimesh" and hasattr(mesh, "vertex_attributes"):
        store, nv = mesh.vertex_attributes, len(mesh.vertices)
    elif lib == "pyvista" and hasattr(mesh, "point_data"):
        store, nv = mesh.point_data, int(mesh.n_points)
    else:
        raise TypeError(f"attach_values: expected a trimesh.Trimesh or a pyvista mesh, got {_kind(mesh)}")
    items = dict(values) if isinstance(values, dict) else {"curvature": values}
    if status is not None:
        items["status"] = np.asarray(status).astype(np.uint32)
    arrays = {}
    for key, val in items.items():
        if not isinstance(key, str) or not key:
            raise ValueError(f"attach_values: key {key!r:.60} is not a non-empty string")
        arr = np.asarray(val)
        if arr.shape != (nv,):
            raise ValueError(f"attach_values: {key!r} has shape {arr.shape}, but the mesh has {nv} vertices")
        arrays[key] = arr
    for key, arr in arrays.items():  # all checked first: nothing is stored if one is wrong
        store[key] = arr
    return mesh
