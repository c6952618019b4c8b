"""curvature: discrete Gaussian- and mean-curvature schemes for triangle meshes.

Implements every scheme of Z. Xu and G. Xu, "Discrete Schemes for Gaussian
Curvature and Their Convergence" (G1-G5, H1, principal curvatures) on batches
of one-rings (:func:`ring_curvature`) and on whole meshes
(:func:`vertex_curvature`; :func:`gaussian_curvature`, :func:`mean_curvature` and
:func:`principal_curvatures` with a documented default scheme each; ``trimesh`` and
``pyvista`` meshes accepted in place of arrays, :func:`attach_values` to store results on
them), with mesh I/O (:func:`read_mesh`,
:func:`write_vertex_values`), surface generators (:mod:`curvature.generate`)
and the paper's regular-vertex construction (:mod:`curvature.sampling`).

Importing the package is light: each public name below is imported from its module the first time it is
used (PEP 562), so that the ``curvature`` command (:mod:`curvature.__main__`) can install its Ctrl-C handler
before numpy and the rest load.  ``from curvature import ring_curvature`` and ``curvature.ring_curvature``
work as they always did.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._version import __version__

#: Public name -> the module that defines it (``None``: the name is that submodule).
_EXPORTS = {
    "gaussian_curvature": "._pointwise",
    "mean_curvature": "._pointwise",
    "principal_curvatures": "._pointwise",
    "attach_values": "._mesh_objects",
    "SCHEMES": ".schemes",
    "Scheme": ".schemes",
    "SchemeError": ".schemes",
    "register_scheme": ".schemes",
    "scheme": ".schemes",
    "get_scheme": ".schemes",
    "list_schemes": ".schemes",
    "fan_mesh": ".evaluate",
    "ring_curvature": ".evaluate",
    "ring_status": ".evaluate",
    "DEGENERATE_SIN": ".rings",
    "RingStatus": ".rings",
    "RingGeometry": ".rings",
    "VertexStatus": ".mesh",
    "vertex_curvature": ".mesh",
    "vertex_status": ".mesh",
    "one_rings": ".mesh",
    "gather_rings": ".mesh",
    "orient_faces": ".mesh",
    "validate_mesh": ".mesh",
    "read_mesh": ".readers",
    "write_vertex_values": ".writers",
    "merge_duplicate_vertices": ".repair",
    "regular_rings": ".sampling",
    "patch_curvature": ".sampling",
    "borrelli_coefficients": ".sampling",
    "generate": None,
    "sampling": None,
}

__all__ = [
    "gaussian_curvature",
    "mean_curvature",
    "principal_curvatures",
    "attach_values",
    "SCHEMES",
    "Scheme",
    "SchemeError",
    "register_scheme",
    "scheme",
    "get_scheme",
    "list_schemes",
    "fan_mesh",
    "ring_curvature",
    "ring_status",
    "DEGENERATE_SIN",
    "RingStatus",
    "RingGeometry",
    "VertexStatus",
    "vertex_curvature",
    "vertex_status",
    "one_rings",
    "gather_rings",
    "orient_faces",
    "validate_mesh",
    "read_mesh",
    "write_vertex_values",
    "merge_duplicate_vertices",
    "regular_rings",
    "patch_curvature",
    "borrelli_coefficients",
    "generate",
    "sampling",
    "__version__",
]
#: Public submodules reachable as attributes (``curvature.schemes.DEFAULT_SCHEMES`` after ``import curvature``),
#: imported on first use like the names above.
_SUBMODULES = ("schemes", "evaluate", "rings", "kernels", "mesh", "readers", "writers", "repair", "io", "implicit",
               "generate", "sampling", "peers", "cli")

if TYPE_CHECKING:  # what the names are, for type checkers and the API reference (mkdocstrings)
    from . import generate, sampling
    from ._mesh_objects import attach_values
    from ._pointwise import gaussian_curvature, mean_curvature, principal_curvatures
    from .evaluate import fan_mesh, ring_curvature, ring_status
    from .mesh import (
        VertexStatus,
        gather_rings,
        one_rings,
        orient_faces,
        validate_mesh,
        vertex_curvature,
        vertex_status,
    )
    from .readers import read_mesh
    from .repair import merge_duplicate_vertices
    from .rings import DEGENERATE_SIN, RingGeometry, RingStatus
    from .sampling import borrelli_coefficients, patch_curvature, regular_rings
    from .schemes import SCHEMES, Scheme, SchemeError, get_scheme, list_schemes, register_scheme, scheme
    from .writers import write_vertex_values


def __getattr__(name: str):
    """Import a public name from its module on first use (and keep it: later look-ups are plain attributes)."""
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)  # the import sets the attribute too
    if name not in _EXPORTS:
        raise AttributeError(f"module 'curvature' has no attribute {name!r}")
    where = _EXPORTS[name]
    value = importlib.import_module(f".{name}" if where is None else where, __name__)
    if where is not None:
        value = getattr(value, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
