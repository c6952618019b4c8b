"""Plugins whose answer is known: exact on origin-centred spheres, and a sign-flipped mean curvature (test helpers).

Used by the tests of the "exact to rounding" verdict and of the sign hint
(``tests/harness/test_scorecard.py``) as ``tests.plugins.exact_sphere:<function>``:

* ``K_sphere`` (mesh level, estimates K): ``1 / |v|^2`` per vertex, the Gaussian curvature of the
  origin-centred sphere through ``v``: exact to rounding on every vertex of Table 2's random spheres,
  whatever the mesh.  NaN at the origin (a fan mesh's centre in Table 1's protocol: no sphere passes
  through it).  Not translation invariant, so it fails the scheme contract on purpose: never registered
  in the test process (the tests run it through ``make`` / a subprocess).
* ``H_flipped`` (ring level, estimates H, signed): ``-H1_signed``, the library's signed mean curvature with
  the opposite sign convention; its error on the unit sphere is about ``2 |H|``.
"""

from __future__ import annotations

import numpy as np

import curvature


@curvature.scheme(name="K_sphere", estimates="K", level="mesh", label="1/|v|^2 (exact on origin-centred spheres)")
def K_sphere(V: np.ndarray, F: np.ndarray) -> np.ndarray:  # noqa: N802, N803 - named like the scheme
    """``1 / |v|^2`` per vertex; V (nV, 3), F (nF, 3) -> (nV,) pointwise, NaN where ``v = 0``."""
    r2 = np.einsum("ij,ij->i", np.asarray(V, dtype=float), np.asarray(V, dtype=float))
    with np.errstate(divide="ignore"):
        return np.where(r2 > 0.0, 1.0 / np.where(r2 > 0.0, r2, 1.0), np.nan)


@curvature.scheme(name="H_flipped", estimates="H", signed=True, label="-H1_signed (flipped sign convention)")
def H_flipped(rings: np.ndarray) -> np.ndarray:  # noqa: N802
    """``-H1_signed``; rings (M, n, 3) -> (M,) pointwise."""
    return -curvature.ring_curvature(rings, "H1_signed")
