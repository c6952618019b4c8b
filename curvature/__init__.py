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
"""

import sys as _sys

if _sys.argv[:1] and _sys.argv[0].rsplit("/", 1)[-1] == "curvature":  # the console script (curvature.cli.main)
    import os as _os
    import signal as _signal

    def _interrupted_while_loading(signum, frame):
        """Ctrl-C before :func:`curvature.cli.main` runs: one line and exit 130, like Ctrl-C in it."""
        _os.write(2, b"curvature: interrupted\n")
        _os._exit(130)

    if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _interrupted_while_loading)

from . import generate, sampling
from ._mesh_objects import attach_values
from ._pointwise import gaussian_curvature, mean_curvature, principal_curvatures
from ._version import __version__
from .io import merge_duplicate_vertices, read_mesh, write_vertex_values
from .mesh import VertexStatus, gather_rings, one_rings, orient_faces, validate_mesh, vertex_curvature, vertex_status
from .rings import DEGENERATE_SIN, RingGeometry, RingStatus, fan_mesh, ring_curvature, ring_status
from .schemes import SCHEMES, Scheme, SchemeError, get_scheme, list_schemes, register_scheme, scheme
from .sampling import borrelli_coefficients, patch_curvature, regular_rings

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
    "DEGENERATE_SIN",
    "RingStatus",
    "RingGeometry",
    "ring_curvature",
    "ring_status",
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
