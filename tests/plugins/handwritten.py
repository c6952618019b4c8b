"""Hand-written copies of built-in schemes, registered as plugins (test helpers).

Used by the experiment tests as ``tests.plugins.handwritten:<function>``: a
study must treat them like the built-ins they copy and give the same numbers
(to rounding: they are written here from the formulas, with plain numpy, not
through :class:`curvature.RingGeometry`).

* ``G1_copy`` (ring level, estimates K): ``3 (2 pi - sum gamma_i) / A(p)``, eq:k1.
* ``H1_copy`` (ring level, estimates H, unsigned): ``|sum_i (cot alpha_i + cot
  delta_i) e_i| / (4 S_p)`` with ``S_p = sum_i (cot alpha_i + cot delta_i)
  |e_i|^2 / 8``, eq:dism; NaN where ``S_p <= 0``, like H1.
* ``G4_mixed_mesh`` (mesh level, estimates K): the angle defect over Meyer et
  al.'s mixed Voronoi area, per vertex of ``(V, F)``.
"""

from __future__ import annotations

import numpy as np

import curvature


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle between the vectors ``u`` and ``v`` (..., 3) -> (...)."""
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.einsum("...k,...k->...", u, v))


def _cot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cotangent of the angle between ``u`` and ``v`` (..., 3) -> (...)."""
    return np.einsum("...k,...k->...", u, v) / np.linalg.norm(np.cross(u, v), axis=-1)


@curvature.scheme(name="G1_copy", estimates="K", label="G1 (hand-written copy)")
def G1_copy(rings: np.ndarray) -> np.ndarray:  # noqa: N802 - named like the scheme
    """eq:k1 by hand: ``3 * defect / A``; rings (M, n, 3) -> (M,)."""
    e, en = rings, np.roll(rings, -1, axis=1)
    defect = 2.0 * np.pi - _angle(e, en).sum(axis=1)
    area = 0.5 * np.linalg.norm(np.cross(e, en), axis=-1).sum(axis=1)
    return 3.0 * defect / area


@curvature.scheme(name="H1_copy", estimates="H", signed=False, label="H1 (hand-written copy)")
def H1_copy(rings: np.ndarray) -> np.ndarray:  # noqa: N802
    """eq:dism by hand, unsigned; rings (M, n, 3) -> (M,)."""
    e, en, ep = rings, np.roll(rings, -1, axis=1), np.roll(rings, 1, axis=1)
    # cotangents of the angles opposite the edge p p_i: at p_{i-1} and at p_{i+1}
    cot_a = _cot(e - ep, -ep)  # at p_{i-1}, triangle (p, p_{i-1}, p_i)
    cot_d = _cot(e - en, -en)  # at p_{i+1}, triangle (p, p_i, p_{i+1})
    w = cot_a + cot_d
    lap = (w[..., None] * e).sum(axis=1)
    s_p = (w * (e * e).sum(axis=-1)).sum(axis=1) / 8.0
    with np.errstate(divide="ignore", invalid="ignore"):  # like H1: NaN where S_p <= 0 (non-Delaunay rings)
        return np.where(s_p > 0.0, np.linalg.norm(lap, axis=-1) / (4.0 * s_p), np.nan)


@curvature.scheme(name="G4_mixed_mesh", estimates="K", level="mesh", label="G4_mixed (mesh level, hand-written)")
def G4_mixed_mesh(V: np.ndarray, F: np.ndarray) -> np.ndarray:  # noqa: N802, N803
    """Angle defect over the mixed Voronoi area (Meyer et al. 2003); V (nV, 3), F (nF, 3) -> (nV,).

    Boundary vertices get the same formula (their values are not curvatures;
    on a fan mesh only the centre is used).
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    nv = V.shape[0]
    P = V[F]  # (nF, 3 corners, 3)
    # corner k: edges to the two other corners
    a = np.roll(P, -1, axis=1) - P
    b = np.roll(P, 1, axis=1) - P
    ang = _angle(a, b)  # (nF, 3) interior angles
    area = 0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=-1)  # (nF,)
    cot = 1.0 / np.tan(ang)
    # Voronoi part of corner k: (|a|^2 cot(angle at k-1... ) ) / 8 with the cotangents of the opposite angles:
    # the edge to corner k+1 is opposite corner k+2, the edge to corner k-1 is opposite corner k+1.
    la2, lb2 = (a * a).sum(axis=-1), (b * b).sum(axis=-1)
    voronoi = (la2 * np.roll(cot, -2, axis=1) + lb2 * np.roll(cot, -1, axis=1)) / 8.0
    obtuse = ang > 0.5 * np.pi
    any_obtuse = obtuse.any(axis=1, keepdims=True)
    mixed = np.where(any_obtuse, np.where(obtuse, area[:, None] / 2.0, area[:, None] / 4.0), voronoi)
    angle_sum = np.bincount(F.ravel(), weights=ang.ravel(), minlength=nv)
    mixed_area = np.bincount(F.ravel(), weights=mixed.ravel(), minlength=nv)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (2.0 * np.pi - angle_sum) / mixed_area


def unregister() -> None:
    """Remove this module's schemes from the registry and the module from ``sys.modules`` (test isolation:
    another test may register a scheme of the same name, e.g. ``G1_copy``, from its own module)."""
    import sys

    from curvature import schemes as registry

    with registry._LOCK:
        for key in [k for k, r in registry._REGISTRY.items() if r.module == __name__]:
            del registry._REGISTRY[key]
    sys.modules.pop(__name__, None)
