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
* G1 -> ``rho (K + beta (k_M - k_m)^2)``, ``rho = 3 S_p' / A(p) = 3 / (2 (1 + cos theta))``.
  This, too, is a fixed multiple of one invariant (:func:`error_law`):
  ``8 B' / A(p) = (1/2 - c)/(1 + c) = rho - 1`` (``c = cos theta``; with
  ``cos 2 theta = 2c^2 - 1`` the numerator of ``B'`` is ``n (c - 1)(c - 1/2)`` and
  ``sin^2 theta = (1 - c)(1 + c)``), so ``3 B' / A(p) = (3/8)(rho - 1)`` and with
  ``(k_M - k_m)^2 = 4 (H^2 - K)``

  .. math::

      G^{(1)} - K \to (\rho - 1) K + \tfrac32 (\rho - 1)(H^2 - K)
                  = \tfrac12 (\rho - 1)(3H^2 - K),

  where ``3H^2 - K = (3 k_1^2 + 2 k_1 k_2 + 3 k_2^2)/4 >= 0`` (positive definite), so
  ``|G1 - K| -> |rho - 1| (3H^2 - K) / 2`` pointwise and ``eps1(n) / eps1(m) =
  |rho(n) - 1| / |rho(m) - 1|`` whatever the distribution of ``a`` (``n, m != 4``;
  ``rho(6) = 1``: G1 converges at ``n = 6``);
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

Likewise ``|G2 - K| -> |beta| (k_M - k_m)^2`` (``n != 4``), and at ``n = 4``
``|G2 - K| -> a11^2``, ``|G1 - K| -> |2 a20 a02 + a11^2|``.  :func:`error_law`
returns these laws ``factor(n) * Q(a)``; two cells of one scheme have a
distribution-free ratio exactly when they share ``Q``.

``n = 4`` is excluded from Borrelli's formula above (the defect depends on the
principal directions there).  Borrelli et al. give the valence-4 result separately:
at a regular valence-4 vertex ``defect / S_p -> K + (k_1 - k_2)^2 sin^2(2 psi) / 4``,
``psi`` the angle between the ring's axes and the principal directions
(:func:`curvature.sampling.borrelli_valence4`, checked against the measured G2 to
better than 1e-3 relative in ``tests/lib/test_valence4_limit.py``).  This is the closed
form of every ``n = 4`` cell (:func:`theory_limits`): the ring of Section 7 lies on the
axes (``psi`` = the angle of a principal direction), so the correction is ``a11^2``.
An independent derivation of the same leading term comes from the Gauss
map: in gnomonic coordinates the unit normal of triangle ``p_0 p_k p_{k+1}`` is
``-g_k`` (``g_k`` the gradient of the linear interpolant of ``f`` on the projected
triangle), the defect is the area of the spherical polygon of these normals, so
``defect = eta^2 area(G_1 ... G_n) + O(eta^4)`` with ``u_k . G_k = e_k``,
``u_{k+1} . G_k = e_{k+1}``.  :func:`leading_defect` implements this for every
``n``; for ``n != 4`` it reproduces Borrelli's ``A' K + B' (k_M^2 + k_m^2)`` (tested),
and at ``n = 4`` it gives ``4 a20 a02 = K + a11^2``, Borrelli's valence-4 limit at
``psi`` for the axis-aligned ring (tested; the mesh does not see ``a11``: Section 6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curvature import sampling
from curvature.sampling import patch_curvature, quadratic_form_on_circle

__all__ = [
    "ring_coefficients", "beta", "rho", "leading_defect", "theory_limits", "theory_limit_errors", "ErrorLaw",
    "error_law", "law_quantity", "law_quantities", "ratio_theory", "NO_CLOSED_FORM", "has_closed_form",
]

#: What the theory columns say for a scheme (or cell) without a closed-form limit.
NO_CLOSED_FORM = "no closed form"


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


def rho(n: int) -> float:
    """``3 S_p' / A(p) = 3 / (2 (1 + cos(2 pi / n)))``: G1 tends to ``rho (K + beta (k_M - k_m)^2)`` (``n != 4``)."""
    return float(1.5 / (1.0 + np.cos(2.0 * np.pi / n)))


@dataclass(frozen=True)
class ErrorLaw:
    """Leading-order limit error of one cell: ``|G - K| -> factor * Q(a)``, ``Q >= 0``.

    ``quantity`` names ``Q`` (:func:`law_quantity` evaluates it); ``factor`` is
    0 for a converging cell.
    """

    factor: float
    quantity: str


#: ``Q(a)`` of the error laws, each >= 0 for every ``a``.
_QUANTITIES = {
    "3H^2-K": lambda pc, a: 3.0 * pc["H"] ** 2 - pc["K"],
    "(k_max-k_min)^2": lambda pc, a: (pc["k_max"] - pc["k_min"]) ** 2,
    "2H^2-K": lambda pc, a: 2.0 * pc["H"] ** 2 - pc["K"],
    "a11^2": lambda pc, a: a[:, 1] ** 2,
    "|2a20a02+a11^2|": lambda pc, a: np.abs(2.0 * a[:, 0] * a[:, 2] + a[:, 1] ** 2),
    "0": lambda pc, a: np.zeros_like(pc["K"]),
}


def law_quantity(name: str, coeffs) -> np.ndarray:
    """``Q(a)`` of an :class:`ErrorLaw` for coefficient vectors ``coeffs`` (M, 3), (M,)."""
    return law_quantities([name], coeffs)[name]


def law_quantities(names, coeffs) -> dict[str, np.ndarray]:
    """``{name: Q(a)}`` of several :class:`ErrorLaw` quantities, the exact curvatures of ``coeffs`` (M, 3) computed
    once for all of them; each ``(M,)``, the same array as :func:`law_quantity` gives."""
    a = np.atleast_2d(np.asarray(coeffs, dtype=np.float64))
    pc = patch_curvature(a)
    return {name: _QUANTITIES[name](pc, a) for name in names}


def error_law(scheme: str, n: int) -> ErrorLaw | None:
    """The closed-form leading-order error of `scheme` at valence `n`, or None (no closed form).

    Built-in schemes only (by name; a registered copy of a built-in under another
    name has no known law).  See the module docstring for the derivations:

    * G1: ``|rho - 1| / 2 * (3H^2 - K)`` (``n != 4``), ``|2 a20 a02 + a11^2|`` (``n = 4``);
    * G2, G3, G4: ``|beta| (k_M - k_m)^2`` (``n != 4``), ``a11^2`` (``n = 4``);
    * G4_mixed: as G4 for ``n >= 4``, ``2H^2 - K`` at ``n = 3``;
    * G5: 0 for ``n >= 5`` (converges), ``a11^2`` at ``n = 4``, None at ``n = 3`` (0/0);
    * H1 (compared with ``|H|``): 0.
    """
    law = _error_law(scheme, n)
    if law is not None and law.factor < 1e-12:  # beta(6), rho(6) - 1: zero up to rounding
        return ErrorLaw(0.0, "0")
    return law


def _error_law(scheme: str, n: int) -> ErrorLaw | None:
    if scheme in ("G2", "G3", "G4") or (scheme == "G4_mixed" and n >= 4):
        return ErrorLaw(1.0, "a11^2") if n == 4 else ErrorLaw(abs(beta(n)), "(k_max-k_min)^2")
    if scheme == "G4_mixed" and n == 3:
        return ErrorLaw(1.0, "2H^2-K")
    if scheme == "G1":
        return ErrorLaw(1.0, "|2a20a02+a11^2|") if n == 4 else ErrorLaw(abs(rho(n) - 1.0) / 2.0, "3H^2-K")
    if scheme == "G5":
        return None if n == 3 else (ErrorLaw(1.0, "a11^2") if n == 4 else ErrorLaw(0.0, "0"))
    if scheme == "H1":
        return ErrorLaw(0.0, "0")
    return None


def ratio_theory(scheme: str, n: int, m: int) -> tuple[float, str]:
    """Distribution-free ``eps(n) / eps(m)`` of `scheme`, or ``(nan, why not)``.

    The ratio is ``factor(n) / factor(m)`` when both laws (:func:`error_law`)
    exist, share ``Q`` and ``factor(m) > 0``; the reason then is ``""``.
    """
    ln, lm = error_law(scheme, n), error_law(scheme, m)
    if ln is None or lm is None:
        return float("nan"), NO_CLOSED_FORM
    if ln.factor == 0.0 or lm.factor == 0.0:
        return float("nan"), "a converging cell (limit error 0)"
    if ln.quantity != lm.quantity:
        return float(
            "nan"
        ), f"depends on the distribution of a (Q = {ln.quantity} at n = {n}, {lm.quantity} at n = {m})"
    return ln.factor / lm.factor, ""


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


def _g5_limit(q):
    a5 = q["A_sum"]  # = the paper's A' except at n = 4
    den5 = 2.0 * a5 - q["S"]
    if abs(den5) < 1e-12 * q["S"]:
        return np.full_like(q["K"], np.nan)
    return (q["defect"] - 2.0 * (q["S"] - a5) * q["H"] * q["H"]) / den5


#: The closed-form leading-order limit of each scheme the theory covers, from the per-valence quantities ``q``
#: (:func:`ring_coefficients` plus ``n``, ``defect``, ``K``, ``H``).  By name: a registered copy of a built-in under
#: another name, or any other scheme, has none (:func:`has_closed_form`).
_LIMITS = {
    "G1": lambda q: 3.0 * q["defect"] / q["area"],                                # rho (K + beta (k_M - k_m)^2)
    "G2": lambda q: q["defect"] / q["S"],                                          # K + beta (k_M - k_m)^2
    "G3": lambda q: q["defect"] / q["S"],
    "G4": lambda q: q["defect"] / q["S"],
    "G4_mixed": lambda q: 2.0 * q["defect"] / q["area"] if q["n"] == 3 else q["defect"] / q["S"],  # n = 3: obtuse
    "G5": _g5_limit,
    "H1": lambda q: np.abs(q["H"]),                                                # Lemma 5.1
}


def has_closed_form(scheme: str) -> bool:
    """Whether :func:`theory_limits` has a closed form for the registered name `scheme`."""
    return scheme in _LIMITS


def theory_limits(coeffs, n: int) -> dict:
    """Leading-order limits (eta -> 0) of each scheme's value, (M,) arrays.

    ``n != 4`` uses Borrelli's ``A' K + B' (k_M^2 + k_m^2)``; ``n = 4`` Borrelli et al.'s
    valence-4 result ``defect / S_p -> K + (k_1 - k_2)^2 sin^2(2 psi) / 4`` with the ring's
    first axis along x (:func:`curvature.sampling.borrelli_valence4`; ``S_p' = eta^2``).
    G5 at ``n = 3`` is NaN (0/0).
    """
    pc = patch_curvature(coeffs)
    q = dict(ring_coefficients(n), n=n, K=pc["K"], H=pc["H"])
    if n == 4:
        q["defect"] = q["S"] * sampling.borrelli_valence4(coeffs, axis_angle=0.0)
    else:
        q["defect"] = q["A"] * pc["K"] + q["B"] * (pc["k_max"] ** 2 + pc["k_min"] ** 2)
    return {name: limit(q) for name, limit in _LIMITS.items()}


def theory_limit_errors(coeffs, n: int, schemes) -> dict:
    """Leading-order limit of ``|G - K|`` (``|H1 - |H||`` for H1) per scheme, (M,) arrays.

    A scheme that is not a built-in (no closed form here) gets NaN.
    """
    pc = patch_curvature(coeffs)
    lim = theory_limits(coeffs, n)
    out = {}
    for s in schemes:
        if s == "H1":
            out[s] = np.zeros_like(pc["K"])
        elif s in lim:
            out[s] = np.abs(lim[s] - pc["K"])
        else:
            out[s] = np.full_like(pc["K"], np.nan)
    return out
