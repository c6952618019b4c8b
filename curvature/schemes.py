"""The scheme registry: one record per curvature scheme, built-in or brought by a user.

Everything the library and the harness know about a scheme lives in its
:class:`Scheme` record: its name, the function, the level it works on, what
it estimates (and so what it is compared with), how it scales, whether it
depends on where a ring starts, and its labels.  Nothing else in the code
lists scheme names.

Two levels of scheme function:

``level="ring"``
    ``f(rings) -> values`` with ``rings`` a ``(M, n, 3)`` float64 array of
    one-ring offsets (see :func:`curvature.ring_curvature`) and ``values`` a
    ``(M,)`` float array.  On a mesh it runs on the mesh's one-rings.
``level="mesh"``
    ``f(V, F) -> values`` with ``V`` ``(nV, 3)`` float64, ``F`` ``(nF, 3)``
    int64 (consistently oriented) and ``values`` ``(nV,)`` float.  On rings it
    runs on a *fan mesh*: the batch as one disjoint mesh of ``M`` lone fans,
    the value of each fan's centre taken, with one warning per process (every
    neighbour of a fan's centre is a boundary vertex).  At the paper's regular
    vertices, evaluate it on :func:`curvature.sampling.regular_patch` instead
    (the harness does): ``k`` rings around the same one-ring.

Wherever a scheme name is accepted, ``package.module:function`` names a
function by import; its ``@scheme(...)`` metadata is used, else the defaults
of :func:`register_scheme`.  Installed packages can register schemes through
the entry-point group ``curvature.schemes``, loaded the first time an unknown
name is asked: an entry point naming a module (``mypkg.schemes``; one per
module) is imported, which registers the schemes it decorates; one naming a
function (``mypkg.schemes:fn``) registers it under the entry point's name unless
its import did.  The library's peers (:mod:`curvature.peers`) use the first form.

The built-ins' rows (kernel and metadata) are :data:`curvature.kernels.BUILTINS`;
the registry is implemented in :mod:`curvature._registry` and re-exported here.

Sign convention of signed mean and principal curvatures (``signed=True``):
positive on a sphere whose faces are oriented outward (libigl's and trimesh's
convention), i.e. ``Delta x = -2 H N`` for the oriented unit normal ``N``.
"""

from __future__ import annotations

from . import evaluate as _evaluate  # noqa: F401 - importing it registers the built-ins
from ._registry import (  # noqa: F401 - _LOCK, _REGISTRY, _load_entry_points: the test suites' clean-up hooks
    _LOCK,
    _REGISTRY,
    ENTRY_POINT_GROUP,
    ESTIMATES,
    LEVELS,
    Scheme,
    SchemeError,
    _load_entry_points,
    get_scheme,
    list_schemes,
    register_scheme,
    resolve_schemes,
    scheme,
    scheme_spec_problem,
)

__all__ = [
    "Scheme",
    "SchemeError",
    "register_scheme",
    "scheme",
    "get_scheme",
    "list_schemes",
    "resolve_schemes",
    "scheme_spec_problem",
    "ESTIMATES",
    "LEVELS",
    "ENTRY_POINT_GROUP",
    "SCHEMES",
    "DEFAULT_SCHEMES",
    "PREFERRED",
]

#: The built-in scheme names, in display order (``list_schemes()`` adds the registered ones).
SCHEMES = list_schemes(builtin=True)
#: What is evaluated when no scheme is named (the CLI, the benchmarks): the records with ``default=True``,
#: i.e. the paper's schemes, G4_mixed and H1_signed.
DEFAULT_SCHEMES = tuple(n for n in SCHEMES if get_scheme(n).default)
#: The scheme each pointwise entry point uses unless told otherwise (:func:`curvature.gaussian_curvature`,
#: :func:`curvature.mean_curvature`, :func:`curvature.principal_curvatures`), chosen on the measurements of
#: ``make leaderboard`` and ``make table2``:
#:
#: - ``K``: G2, the defect over the circumcentric area ``S_p`` (eq:k2): order 2 on random (irregular) spheres
#:   and at umbilics, at every valence; G5 is as accurate at regular vertices but is undefined or wrong at
#:   valences 3 and 4 and depends on the vertex numbering; libigl's mixed-area K (G4_mixed) does not converge
#:   on random meshes.
#: - ``H``: H1_signed, the cotangent mean curvature over ``S_p`` (eq:dism) with the sign of the library's
#:   convention (positive on an outward-oriented sphere): order 2 on random spheres and at regular vertices of
#:   every valence; libigl's mixed-area H (H_mixed) does not converge on random meshes.  Signed because a user
#:   of libigl or trimesh expects concave regions to be negative; the paper's unsigned H1 is ``|H1_signed|``.
#: - ``k_min``/``k_max``: the signed pair ``H1_signed -/+ sqrt(H1_signed^2 - G5)`` (remark after Theorem 5.2),
#:   the only one-ring principal curvatures of the library; they inherit G5's limits (valences 3 and 4).
PREFERRED = {"K": "G2", "H": "H1_signed", "k_min": "k_min_signed", "k_max": "k_max_signed"}
