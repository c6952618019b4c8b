"""The meshes users actually have: six mesh families of an implicit surface, each at a chosen resolution.

Every generator takes a :class:`Target` (the implicit surface, :mod:`curvature.implicit`, and its template: the
unit sphere for genus 0, the torus of revolution for genus 1) and a resolution, and returns
``(vertices (V, 3) float64, faces (F, 3) int64)``: a closed, consistently oriented, outward mesh
(:func:`check_family_mesh`).  Most families build the template's mesh and map it onto the surface: genus 0 by
``x -> axes * x`` (the sphere onto the ellipsoid), then every vertex by its closest surface point
(:meth:`curvature.implicit.ImplicitSurface.project`, a no-op to rounding on the sphere, the ellipsoid and the
torus; on :func:`curvature.implicit.wobbly_torus` a smooth map of the torus onto it).

=================  =====================================================================================
family             mesh (resolution: target edge length ``h``, or Loop's number of subdivisions)
=================  =====================================================================================
``random``         Table 2's protocol: the convex hull of ``N`` uniform random points on the sphere
                   (:func:`curvature.generate.random_sphere`; area-uniform on the ellipsoid,
                   :func:`curvature.generate.random_ellipsoid`); the torus: the periodic Delaunay mesh of
                   :func:`curvature.generate.random_torus`.  ``N = 2 A / (sqrt(3) h^2)``, ``A`` the area.
``marching_cubes`` scikit-image's ``marching_cubes`` of ``F`` sampled on a grid of spacing ``h`` over the
                   surface's box (degenerate triangles dropped by ``allow_degenerate=False``).  The vertices
                   are interpolated along grid edges, so they lie off the surface by ``O(h^2)``.
``gmsh``           gmsh's surface mesher (default 2-D algorithm, ``Mesh.MeshSizeMin = Max = h``) on the OCC
                   sphere (dilated to the ellipsoid) or torus, run in-process, quiet, one thread.
``loop``           Loop subdivision (``trimesh.remesh.subdivide_loop``) of a coarse mesh (the icosphere of
                   42 vertices; the 10 x 5 grid torus), every vertex projected onto the surface after each
                   level.  Valence 6 everywhere but at the coarse mesh's vertices.
``remeshed``       pymeshlab's ``meshing_isotropic_explicit_remeshing`` (target length ``h``, its other
                   parameters at their defaults: 10 iterations, reprojection onto the input) of a
                   ``random`` mesh of the same ``h``.  The vertices lie on the random mesh's facets, off the
                   smooth surface.
``cad``            A CAD-style tessellation: the parameter grid (longitude-latitude with pole fans; the
                   torus's two angles) with cells ``aspect`` times longer in one direction (long thin
                   triangles); vertices on the surface.
=================  =====================================================================================

``marching_cubes`` and ``remeshed`` leave their vertices off the surface (``O(h^2)``); the study also evaluates
each of their meshes with every vertex moved to its closest surface point (family name + :data:`PROJECTED`),
which separates the error of the positions from that of the connectivity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curvature import generate, implicit
from curvature.mesh import check_closed_manifold

from ..core.random_spheres import sphere_mesh
from ..core.runner import RunError

__all__ = ["FAMILIES", "ON_SURFACE", "PROJECTED", "SURFACES", "Target", "make_target", "family_mesh",
           "check_family_mesh",
           "signed_volume"]

FAMILIES = ("random", "marching_cubes", "gmsh", "loop", "remeshed", "cad")
#: Families whose vertices are on the surface (to the projection tolerance); the others are off it.
ON_SURFACE = ("random", "gmsh", "loop", "cad")
#: The suffix of an off-surface family's second route: the same connectivity, every vertex moved to its closest
#: surface point (:mod:`experiments.studies.meshers` evaluates both).
PROJECTED = "_projected"
SURFACES = ("sphere", "ellipsoid", "torus", "wobbly_torus")

#: Loop's coarse meshes: icosphere subdivisions (genus 0), grid torus (n_major, n_minor) (genus 1).
LOOP_ICOSPHERE, LOOP_GRID = 1, (10, 5)


@dataclass(frozen=True)
class Target:
    """An implicit surface and how its template maps onto it.

    ``genus0_axes``: the semi-axes ``x -> axes * x`` takes the unit sphere to (genus 0), else None;
    ``torus``: ``(R, r)`` of the template torus (genus 1), else None; ``area``: the surface's area (measured on
    a fine mesh for the wobbly torus), for the vertex counts of the random family.
    """

    surface: implicit.ImplicitSurface
    genus0_axes: tuple | None
    torus: tuple | None
    area: float


def _ellipsoid_area(a, b, c) -> float:
    """Area of the ellipsoid (Knud Thomsen's formula, within 1.1 %; only used to size the random meshes)."""
    p = 1.6075
    return 4.0 * np.pi * (((a * b) ** p + (a * c) ** p + (b * c) ** p) / 3.0) ** (1.0 / p)


def make_target(name: str, *, axes=(1.0, 1.5, 2.0), R: float = 1.0, r: float = 0.4, amplitude: float = 0.5) -> Target:
    """The :class:`Target` of one of :data:`SURFACES` (``axes`` for the ellipsoid, ``R, r`` for both tori)."""
    if name == "sphere":
        return Target(implicit.sphere(1.0), (1.0, 1.0, 1.0), None, 4.0 * np.pi)
    if name == "ellipsoid":
        return Target(implicit.ellipsoid(axes), tuple(float(a) for a in axes), None, _ellipsoid_area(*axes))
    if name == "torus":
        return Target(implicit.torus(R, r), None, (float(R), float(r)), 4.0 * np.pi**2 * R * r)
    if name == "wobbly_torus":
        s = implicit.wobbly_torus(R, r, amplitude)
        v, f = generate.grid_torus(160, 64, R, r)
        v, _ = s.project(v)
        return Target(s, None, (float(R), float(r)), float(_area(v, f)))
    raise ValueError(f"surface: unknown name {name!r}; choose one of {', '.join(SURFACES)}")


def _area(v, f) -> float:
    return 0.5 * float(np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum())


def signed_volume(vertices, faces) -> float:
    """The enclosed volume ``sum det(a, b, c) / 6`` over the faces: positive iff a closed mesh is oriented outward."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    return float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0)


def _onto(target: Target, v: np.ndarray) -> np.ndarray:
    """Template points (unit sphere or template torus) mapped onto the surface (closest points)."""
    if target.genus0_axes is not None:
        v = v * np.asarray(target.genus0_axes)
    return target.surface.project(v)[0]


def _random_template(target: Target, n: int, seed) -> tuple[np.ndarray, np.ndarray]:
    if target.genus0_axes is not None:
        ax = target.genus0_axes
        if ax[0] == ax[1] == ax[2]:
            return sphere_mesh(n, seed)  # Table 2's mesh (experiments.core.random_spheres)
        v, f = generate.random_ellipsoid(n, seed, axes=ax, area_uniform=True)
        return v / np.asarray(ax), f  # back on the template (mapped again by _onto)
    R, r = target.torus
    return generate.random_torus(max(n, 100), seed, R=R, r=r, area_uniform=True)


def random_count(target: Target, h: float) -> int:
    """Vertices of a mesh of ``F = 2 V`` equilateral triangles of edge ``h`` on the surface: ``2 A / (sqrt 3 h^2)``."""
    return max(20, int(round(2.0 * target.area / (np.sqrt(3.0) * h * h))))


def _marching_cubes(target: Target, h: float) -> tuple[np.ndarray, np.ndarray]:
    from skimage.measure import marching_cubes

    s = target.surface
    lo, hi = s.bounds[0] - 2.0 * h, s.bounds[1] + 2.0 * h
    n = np.ceil((hi - lo) / h).astype(int) + 1
    axes = [lo[k] + h * np.arange(n[k]) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    vol = s.value(grid).reshape(tuple(n))
    v, f, _, _ = marching_cubes(vol, 0.0, spacing=(h, h, h), allow_degenerate=False, method="lewiner")
    v = v.astype(np.float64) + lo
    f = f.astype(np.int64)
    if signed_volume(v, f) < 0:  # scikit-image's winding follows the gradient; make it outward for F < 0 inside
        f = f[:, [0, 2, 1]]
    # marching cubes can leave unreferenced vertices when degenerate faces are dropped: keep the used ones
    used = np.unique(f)
    remap = np.full(v.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    return v[used], remap[f]


def _gmsh(target: Target, h: float) -> tuple[np.ndarray, np.ndarray]:
    try:
        import gmsh
    except (ImportError, OSError) as exc:  # OSError: a system library of the wheel (libGLU, libX11) is missing
        raise RunError(f"family gmsh: cannot import gmsh ({type(exc).__name__}: {exc}); "
                           "install the harness extra (pip install curvature[harness])") from None
    import locale

    if gmsh.isInitialized():
        gmsh.finalize()
    saved = locale.setlocale(locale.LC_ALL, None)  # gmsh.initialize sets the process's locale from the environment
    gmsh.initialize(readConfigFiles=False, interruptible=False)  # leaves SIGINT to the harness
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.RandomSeed", 1.0)
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.model.add("meshers")
        if target.genus0_axes is not None:
            tag = gmsh.model.occ.addSphere(0, 0, 0, 1.0)
            a, b, c = target.genus0_axes
            if not a == b == c:
                gmsh.model.occ.dilate([(3, tag)], 0, 0, 0, a, b, c)
            elif a != 1.0:
                gmsh.model.occ.dilate([(3, tag)], 0, 0, 0, a, a, a)
        else:
            gmsh.model.occ.addTorus(0, 0, 0, *target.torus)
        gmsh.model.occ.synchronize()
        gmsh.model.mesh.generate(2)
        gmsh.model.mesh.removeDuplicateNodes()
        tags, coords, _ = gmsh.model.mesh.getNodes()
        _, elem_nodes = gmsh.model.mesh.getElementsByType(2)  # 3-node triangles
    finally:
        gmsh.finalize()
        locale.setlocale(locale.LC_ALL, saved)
    v = np.asarray(coords, dtype=np.float64).reshape(-1, 3)
    index = np.full(int(np.max(tags)) + 1, -1, dtype=np.int64)
    index[np.asarray(tags, dtype=np.int64)] = np.arange(len(tags))
    f = index[np.asarray(elem_nodes, dtype=np.int64).reshape(-1, 3)]
    used = np.unique(f)  # nodes of the seam and poles that no triangle uses
    remap = np.full(v.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    v, f = v[used], remap[f]
    if target.genus0_axes is not None:
        v = v / np.asarray(target.genus0_axes)
    v = _onto(target, v)
    if signed_volume(v, f) < 0:
        f = f[:, [0, 2, 1]]
    return v, f


def _loop(target: Target, levels: int) -> tuple[np.ndarray, np.ndarray]:
    from trimesh.remesh import subdivide_loop

    if target.genus0_axes is not None:
        v, f = generate.icosphere(LOOP_ICOSPHERE)
    else:
        v, f = generate.grid_torus(*LOOP_GRID, *target.torus)
    v = _onto(target, v)
    for _ in range(int(levels)):  # one level at a time: the projection comes after each
        v, f = subdivide_loop(v, f, iterations=1)
        v = target.surface.project(np.asarray(v, dtype=np.float64))[0]
    return v, np.asarray(f, dtype=np.int64)


def _remeshed(target: Target, h: float, seed) -> tuple[np.ndarray, np.ndarray]:
    import pymeshlab

    v, f = _random_template(target, random_count(target, h), seed)
    v = _onto(target, v)
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f.astype(np.int32)))
    ms.meshing_isotropic_explicit_remeshing(targetlen=pymeshlab.PureValue(float(h)))
    m = ms.current_mesh()
    v2 = np.asarray(m.vertex_matrix(), dtype=np.float64)
    f2 = np.asarray(m.face_matrix(), dtype=np.int64)
    used = np.unique(f2)
    remap = np.full(v2.shape[0], -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    v2, f2 = v2[used], remap[f2]
    if signed_volume(v2, f2) < 0:
        f2 = f2[:, [0, 2, 1]]
    return v2, f2


def _uv_sphere(n_lon: int, n_lat: int) -> tuple[np.ndarray, np.ndarray]:
    """Longitude-latitude grid of the unit sphere: ``n_lat - 1`` rings of ``n_lon`` vertices and two poles."""
    lon = 2.0 * np.pi * np.arange(n_lon) / n_lon
    lat = np.pi * np.arange(1, n_lat) / n_lat  # polar angle of the rings
    th, ph = np.meshgrid(lat, lon, indexing="ij")  # (n_lat - 1, n_lon)
    ring = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=-1).reshape(-1, 3)
    v = np.concatenate([[[0.0, 0.0, 1.0]], ring, [[0.0, 0.0, -1.0]]])
    idx = lambda i, j: 1 + i * n_lon + (j % n_lon)  # noqa: E731 - ring i, longitude j
    j = np.arange(n_lon)
    top = np.stack([np.zeros(n_lon, np.int64), idx(0, j), idx(0, j + 1)], axis=1)
    south = v.shape[0] - 1
    bottom = np.stack([np.full(n_lon, south), idx(n_lat - 2, j + 1), idx(n_lat - 2, j)], axis=1)
    i, jj = np.meshgrid(np.arange(n_lat - 2), j, indexing="ij")
    i, jj = i.ravel(), jj.ravel()
    quads_a = np.stack([idx(i, jj), idx(i + 1, jj), idx(i + 1, jj + 1)], axis=1)
    quads_b = np.stack([idx(i, jj), idx(i + 1, jj + 1), idx(i, jj + 1)], axis=1)
    f = np.concatenate([top, quads_a, quads_b, bottom]).astype(np.int64)
    if signed_volume(v, f) < 0:
        f = f[:, [0, 2, 1]]
    return v, f


def _cad(target: Target, h: float, aspect: float) -> tuple[np.ndarray, np.ndarray]:
    if target.genus0_axes is not None:
        scale = float(np.mean(target.genus0_axes))  # the grid's steps on the unit sphere, for edges ~ h on the surface
        n_lat = max(4, int(np.ceil(np.pi * scale / h)))
        n_lon = max(4, int(np.ceil(2.0 * np.pi * scale / (aspect * h))))
        v, f = _uv_sphere(n_lon, n_lat)
    else:
        R, r = target.torus
        n_minor = max(3, int(np.ceil(2.0 * np.pi * r / h)))
        n_major = max(3, int(np.ceil(2.0 * np.pi * R / (aspect * h))))
        v, f = generate.grid_torus(n_major, n_minor, R, r)
    return _onto(target, v), f


def family_mesh(family: str, target: Target, resolution, seed=None, *, aspect: float = 4.0):
    """One mesh of `family` (:data:`FAMILIES`) of `target`.

    Parameters
    ----------
    family : str
    target : Target
    resolution : float or int
        The target edge length ``h`` (length units of the surface), or for ``loop`` the number of subdivisions.
    seed : int, optional
        The random families' seed (``random``, ``remeshed``).
    aspect : float
        ``cad``: the cells' aspect ratio.

    Returns
    -------
    vertices : (V, 3) float64 ndarray
    faces : (F, 3) int64 ndarray
        Closed, consistently oriented, outward (checked: :func:`check_family_mesh`).
    """
    if family == "random":
        v, f = _random_template(target, random_count(target, resolution), seed)
        v = _onto(target, v)
    elif family == "marching_cubes":
        v, f = _marching_cubes(target, resolution)
    elif family == "gmsh":
        v, f = _gmsh(target, resolution)
    elif family == "loop":
        v, f = _loop(target, resolution)
    elif family == "remeshed":
        v, f = _remeshed(target, resolution, seed)
    elif family == "cad":
        v, f = _cad(target, resolution, aspect)
    else:
        raise ValueError(f"family: unknown name {family!r}; choose one of {', '.join(FAMILIES)}")
    check_family_mesh(v, f, target, where=f"{family} mesh of the {target.surface.name} at {resolution}")
    return v, f


def check_family_mesh(vertices, faces, target: Target, where: str = "mesh") -> None:
    """Raise ``ValueError`` (one line starting with `where`) unless the mesh is closed, consistently oriented,
    of the surface's Euler characteristic, and outward (positive enclosed volume)."""
    check_closed_manifold(vertices, faces, expected_chi=target.surface.chi, where=where)
    if not signed_volume(vertices, faces) > 0:
        raise ValueError(f"{where}: the faces are oriented inward (negative enclosed volume)")
