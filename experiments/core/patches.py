"""Polynomial graph patches ``z = f(x, y)`` with their exact curvature at the origin (theorem41, twomesh)."""

from __future__ import annotations

import numpy as np

__all__ = ["MONOMIALS", "graph_heights", "graph_curvature", "unsigned_principal"]

#: Exponents ``(i, j)`` of the monomials ``x^i y^j`` of a graph patch, degree 1..4.
MONOMIALS = (
    (1, 0), (0, 1),
    (2, 0), (1, 1), (0, 2),
    (3, 0), (2, 1), (1, 2), (0, 3),
    (4, 0), (3, 1), (2, 2), (1, 3), (0, 4),
)  # fmt: skip
_IDX = {m: k for k, m in enumerate(MONOMIALS)}


def graph_heights(coeffs: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``f(x, y) = sum_k coeffs[:, k] x^i y^j`` over :data:`MONOMIALS` (``f(0, 0) = 0``).

    Parameters
    ----------
    coeffs : (M, 14) float ndarray
    x, y : (M, n) float ndarray

    Returns
    -------
    (M, n) float ndarray
    """
    z = np.zeros_like(x)
    for k, (i, j) in enumerate(MONOMIALS):
        z = z + coeffs[:, k : k + 1] * x**i * y**j
    return z


def graph_curvature(coeffs: np.ndarray) -> dict:
    """Exact Gaussian and (signed) mean curvature of ``z = f(x, y)`` at the origin.

    ``K = (f_xx f_yy - f_xy^2) / (1 + f_x^2 + f_y^2)^2`` and
    ``H = ((1 + f_y^2) f_xx - 2 f_x f_y f_xy + (1 + f_x^2) f_yy) / (2 (1 + f_x^2 + f_y^2)^{3/2})``.

    Parameters
    ----------
    coeffs : (M, 14) float ndarray, columns as :data:`MONOMIALS`

    Returns
    -------
    dict with ``"K"``, ``"H"``, ``"k_min"``, ``"k_max"`` : (M,) float ndarrays
    """
    fx, fy = coeffs[:, _IDX[1, 0]], coeffs[:, _IDX[0, 1]]
    fxx, fxy, fyy = 2.0 * coeffs[:, _IDX[2, 0]], coeffs[:, _IDX[1, 1]], 2.0 * coeffs[:, _IDX[0, 2]]
    w = 1.0 + fx * fx + fy * fy
    k = (fxx * fyy - fxy * fxy) / (w * w)
    h = ((1.0 + fy * fy) * fxx - 2.0 * fx * fy * fxy + (1.0 + fx * fx) * fyy) / (2.0 * w**1.5)
    root = np.sqrt(np.maximum(h * h - k, 0.0))
    return {"K": k, "H": h, "k_min": h - root, "k_max": h + root}


def unsigned_principal(h: np.ndarray, k_min: np.ndarray, k_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal curvatures re-oriented so that the mean curvature is >= 0 (as ``H1`` is).

    If ``h < 0`` the normal is flipped: ``(k_min, k_max) -> (-k_max, -k_min)``.
    """
    neg = h < 0.0
    return np.where(neg, -k_max, k_min), np.where(neg, -k_min, k_max)
