r"""Leading-order (eta -> 0) limits of every scheme at the regular vertex of Section 7.

Borrelli et al.'s expansion, quoted in the proof of Theorem 5.2, gives for a
regular vertex of valence ``n != 4`` (``theta = 2 pi / n``)

.. math::

    2\pi - \sum_i\gamma_i = A' G + B' (k_M^2 + k_m^2) + o(\eta^2),\qquad
    A' = \frac{2n - n\cos 2\theta - n\cos\theta}{16\sin\theta}\eta^2,\quad
    B' = \frac{n + \frac n2\cos 2\theta - \frac{3n}{2}\cos\theta}{16\sin\theta}\eta^2,

with ``S_p = S_p' + O(eta^4)``, ``S_p' = A' + 2B'``, ``A = A' + O(eta^4)`` (the
``A`` of G5) and the ring area ``A(p) = (n/2) eta^2 sin theta + O(eta^4)``.
Every scheme is then (leading order) a ratio of these, so its limit, and the
limit of its error, is a closed-form function of ``a = (a20, a11, a02)``:

* G2 = G3 = G4 -> ``K + beta (k_M - k_m)^2``, ``beta = B'/S_p'``;
* G1 -> ``rho (K + beta (k_M - k_m)^2)``, ``rho = 3 S_p' / A(p) = 3 / (2 (1 + cos theta))``;
* G4_mixed: for ``n >= 4`` no triangle is obtuse in the limit (at ``n = 4`` the
  corner is a right angle, where the mixed and the Voronoi parts coincide), so it
  has G4's limit; at ``n = 3`` the 120-degree corner is obtuse, the mixed area is
  ``A(p)/2`` and G4_mixed = ``(2/3) G1``;
* G5 -> ``(defect - 2 (S_p' - A') H^2) / (2A' - S_p')`` = ``K`` for ``n >= 5`` (the
  paper's Theorem 5.2); ``2A' - S_p' = 0`` at ``n = 3`` (0/0 at leading order, no
  limit from this expansion).  At ``n = 4`` the paper's closed form of ``A'``
  (``3/4 eta^2``) is wrong: summing the definition of ``A`` with ``phi_i = i pi/2``
  gives ``eta^2 = S_p'``, so G5 reduces to G2 there (which is why the published
  G5 and G2 columns agree at ``n = 4``);
* H1 -> ``|H|`` (Lemma 5.1).

``n = 4`` is excluded from Borrelli's formula (the defect depends on the
principal directions there).  Its leading term is obtained here from the Gauss
map: in gnomonic coordinates the unit normal of triangle ``p_0 p_k p_{k+1}`` is
``-g_k`` (``g_k`` the gradient of the linear interpolant of ``f`` on the projected
triangle), the defect is the area of the spherical polygon of these normals, so
``defect = eta^2 area(G_1 ... G_n) + O(eta^4)`` with ``u_k . G_k = e_k``,
``u_{k+1} . G_k = e_{k+1}``.  :func:`leading_defect` implements this for every
``n``; for ``n != 4`` it reproduces Borrelli's ``A' K + B' (k_M^2 + k_m^2)`` (tested),
and at ``n = 4`` it gives ``4 a20 a02`` (the mesh does not see ``a11``: Section 6).
"""

from __future__ import annotations

import numpy as np

from curvature import sampling
from curvature.sampling import patch_curvature, quadratic_form_on_circle

__all__ = ["ring_coefficients", "beta", "leading_defect", "theory_limits", "theory_limit_errors"]


def ring_coefficients(n: int) -> dict:
    """Leading coefficients (per ``eta^2``) of a regular ring of valence `n`.

    Returns ``A`` and ``B``: Borrelli's ``A'`` and ``B'``
    (:func:`curvature.sampling.borrelli_coefficients`, the paper's closed forms),
    ``S`` (``S_p'``), ``area`` (``A(p)/eta^2 = (n/2) sin theta``) and ``A_sum``: the limit of
    G5's ``A / eta^2`` summed directly from its definition with ``gamma_i = theta``,
    ``phi_i = i theta``.  ``A_sum == A`` except at ``n = 4``, where
    ``sum_i cos 2phi_i cos 2phi_{i+1} = -n`` instead of ``(n/2) cos 2theta`` and
    ``A_sum = 1`` while the closed form gives ``3/4``.
    """
    th = 2.0 * np.pi / n
    s, c = np.sin(th), np.cos(th)
    a_prime, b_prime = sampling.borrelli_coefficients(n)
    s_prime = n * (1.0 - c) / (4.0 * s)
    phi = th * np.arange(1, n + 1)
    phin = phi + th
    a_sum = np.sum(
        (0.5 * (1.0 - np.cos(2 * phi) * np.cos(2 * phin)) - 0.25 * c * (np.sin(phi) ** 2 + np.sin(phin) ** 2)) / (4 * s)
    )
    return {"A": a_prime, "B": b_prime, "S": s_prime, "area": 0.5 * n * s, "A_sum": float(a_sum)}


def beta(n: int) -> float:
    """``B'/S_p'``: G2 = G3 = G4 tend to ``K + beta (k_M - k_m)^2`` (``n != 4``)."""
    b = ring_coefficients(n)
    return float(b["B"] / b["S"])


def leading_defect(coeffs, n: int) -> np.ndarray:
    """``lim defect / eta^2`` from the gnomonic image of the face normals, any ``n >= 3``, (M,)."""
    a = np.atleast_2d(np.asarray(coeffs, dtype=np.float64))
    th = 2.0 * np.pi * np.arange(n) / n
    e = quadratic_form_on_circle(a, th)  # (M, n)
    en = np.roll(e, -1, axis=1)
    c, s = np.cos(th), np.sin(th)
    cn, sn = np.roll(c, -1), np.roll(s, -1)
    det = c * sn - s * cn  # sin(theta) for every corner
    gx = (e * sn - en * s) / det
    gy = (c * en - cn * e) / det
    gxn, gyn = np.roll(gx, -1, axis=1), np.roll(gy, -1, axis=1)
    return 0.5 * (gx * gyn - gy * gxn).sum(axis=1)


def theory_limits(coeffs, n: int) -> dict:
    """Leading-order limits (eta -> 0) of each scheme's value, (M,) arrays.

    ``n != 4`` uses Borrelli's ``A' K + B' (k_M^2 + k_m^2)``; ``n = 4`` the Gauss-map
    defect ``4 a20 a02`` (see the module docstring).  G5 at ``n = 3`` is NaN (0/0).
    """
    pc = patch_curvature(coeffs)
    K, H = pc["K"], pc["H"]
    b = ring_coefficients(n)
    if n == 4:
        defect = leading_defect(coeffs, n)
    else:
        defect = b["A"] * K + b["B"] * (pc["k_max"] ** 2 + pc["k_min"] ** 2)
    g2 = defect / b["S"]
    g1 = 3.0 * defect / b["area"]
    a5 = b["A_sum"]  # = the paper's A' except at n = 4
    den5 = 2.0 * a5 - b["S"]
    if abs(den5) < 1e-12 * b["S"]:
        g5 = np.full_like(K, np.nan)
    else:
        g5 = (defect - 2.0 * (b["S"] - a5) * H * H) / den5
    g4m = 2.0 * defect / b["area"] if n == 3 else g2
    return {"G1": g1, "G2": g2, "G3": g2, "G4": g2, "G4_mixed": g4m, "G5": g5, "H1": np.abs(H)}


def theory_limit_errors(coeffs, n: int, schemes) -> dict:
    """Leading-order limit of ``|G - K|`` (``|H1 - |H||`` for H1) per scheme, (M,) arrays."""
    pc = patch_curvature(coeffs)
    lim = theory_limits(coeffs, n)
    out = {}
    for s in schemes:
        if s == "H1":
            out[s] = np.zeros_like(pc["K"])
        else:
            out[s] = np.abs(lim[s] - pc["K"])
    return out
