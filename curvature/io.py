"""Mesh I/O in one import, for existing call sites: :mod:`curvature.readers`, :mod:`curvature.writers` and
:mod:`curvature.repair` hold the code (reading, writing with the output-path rules, merging duplicate vertices)."""

from .readers import TRIMESH_FORMATS, read_mesh
from .repair import merge_duplicate_vertices
from .writers import OUTPUT_FORMATS, RESERVED_KEYS, output_path_problem, write_vertex_values

__all__ = ["read_mesh", "merge_duplicate_vertices", "write_vertex_values", "output_path_problem", "OUTPUT_FORMATS",
           "RESERVED_KEYS", "TRIMESH_FORMATS"]
