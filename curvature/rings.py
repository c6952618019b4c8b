r"""Discrete curvature schemes on batches of one-rings.

The schemes are those of Z. Xu and G. Xu, *Discrete Schemes for Gaussian
Curvature and Their Convergence* (labels below refer to equations of that
paper), plus the mixed-area variant of Meyer et al. (2003).

A batch of one-rings is an ``(M, n, 3)`` array ``rings`` with
``rings[m, i] = p_i - p``: the offsets of the ``n`` neighbours of a centre
vertex ``p``, in cyclic order (either orientation).  The paper's ``p_1`` is
``rings[:, 0]``; indices are cyclic (``p_{n+1} = p_1``).

Notation (per ring, per corner ``i`` = triangle ``p_i p p_{i+1}``):

* ``eta_i = |p_i - p|``, ``d_i = |p_{i+1} - p_i|``;
* ``gamma_i = angle(p_i, p, p_{i+1})``, computed as
  ``atan2(|e_i x e_{i+1}|, e_i . e_{i+1})``;
* angular defect ``2 pi - sum_i gamma_i`` (integrated curvature);
* ``cot`` of the three angles of each triangle share the denominator
  ``|e_i x e_{i+1}| = 2 area_i``.

Proof that the module ``S_p`` of eq:k2 is the circumcentric Voronoi area.
In the triangle ``p_i p p_{i+1}`` write ``a = eta_i``, ``b = eta_{i+1}``,
``gamma = gamma_i`` and let ``alpha``, ``beta`` be the angles at ``p_i`` and
``p_{i+1}``.  The part of the triangle nearer to ``p`` than to the other two
vertices (bounded by the perpendicular bisectors through the circumcentre) has
area ``(a^2 cot(beta) + b^2 cot(alpha)) / 8`` (Meyer et al. 2003, Sec. 3.3;
signed, so it holds for obtuse triangles too).  With ``2 area = a b sin(gamma)``
and the law of cosines, ``cot(alpha) = (a^2 - a b cos(gamma)) / (a b sin(gamma))``
and ``cot(beta) = (b^2 - a b cos(gamma)) / (a b sin(gamma))``, hence

.. math::

    \frac{a^2\cot\beta + b^2\cot\alpha}{8}
    = \frac{2ab - (a^2+b^2)\cos\gamma}{8\sin\gamma}
    = \frac{1}{4\sin\gamma}\Big[ab - \frac{\cos\gamma}{2}(a^2+b^2)\Big],

which is the ``i``-th term of ``S_p``.  Summing over ``i``: ``S_p`` equals the
circumcentric Voronoi area, so G2 == G4 identically.  The paper (Sec. 4) shows
the denominator of eq:k3 equals ``S_p`` too, so G2 == G3 == G4; the three are
computed below by three different formulas, and the tests check the identity.
"""

from __future__ import annotations

import enum
import os
from concurrent.futures import ThreadPoolExecutor
from functools import cached_property

import numpy as np

from ._validate import as_rings, as_scheme_names

__all__ = [
    "SCHEMES",
    "RingStatus",
    "RingGeometry",
    "ring_curvature",
    "ring_status",
    "DEGENERATE_SIN",
]

TWO_PI = 2.0 * np.pi

#: A triangle ``p_i p p_{i+1}`` whose corner angle has ``sin(gamma_i)`` at or
#: below this value is treated as degenerate (collinear or zero area).
DEGENERATE_SIN = 1e-12

#: Chunk length (rings) of the blocked evaluation; keeps temporaries in cache.
_CHUNK = 16384


class RingStatus(enum.IntFlag):
    """Why a ring's curvature is undefined (bit flags; ``OK`` = 0).

    ``NONFINITE``: a coordinate is NaN or infinite.
    ``ZERO_EDGE``: a neighbour coincides with the centre, or two consecutive
    neighbours coincide.
    ``DEGENERATE_TRIANGLE``: a triangle ``p_i p p_{i+1}`` is flat (collinear
    points, ``sin(gamma_i) <= DEGENERATE_SIN``).
    """

    OK = 0
    NONFINITE = 1
    ZERO_EDGE = 2
    DEGENERATE_TRIANGLE = 4

    @classmethod
    def describe(cls, code: int) -> str:
        """Human-readable reason for a status code, e.g. ``'zero_edge|degenerate_triangle'``."""
        code = int(code)
        if code == 0:
            return "ok"
        return "|".join(f.name.lower() for f in cls if f and code & f)


class RingGeometry:
    """Shared per-ring quantities of a batch, each computed once, on demand.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray
        One-ring offsets ``p_i - p`` (already validated, float64).

    Attributes are ``(M, n)`` per-corner or ``(M,)`` per-ring arrays; corner
    ``i`` is the triangle ``p_i p p_{i+1}``.  Values for degenerate rings are
    meaningless (they are masked by :func:`ring_curvature`).
    """

    def __init__(self, rings: np.ndarray):
        # Component arrays (M, n) of e_i and e_{i+1}.
        self.x, self.y, self.z = (np.ascontiguousarray(rings[..., k]) for k in range(3))
        self.xn, self.yn, self.zn = (np.roll(c, -1, axis=1) for c in (self.x, self.y, self.z))

    # --- corner quantities -------------------------------------------------
    @cached_property
    def eta2(self):
        """``eta_i^2 = |p_i - p|^2``, (M, n)."""
        return self.x * self.x + self.y * self.y + self.z * self.z

    @cached_property
    def eta2_next(self):
        """``eta_{i+1}^2``, (M, n)."""
        return np.roll(self.eta2, -1, axis=1)

    @cached_property
    def eta(self):
        """``eta_i``, (M, n)."""
        return np.sqrt(self.eta2)

    @cached_property
    def eta_eta(self):
        """``eta_i eta_{i+1}``, (M, n)."""
        return self.eta * np.roll(self.eta, -1, axis=1)

    @cached_property
    def cross_norm(self):
        """``|e_i x e_{i+1}| = 2 area(p_i p p_{i+1})``, (M, n)."""
        cx = self.y * self.zn - self.z * self.yn
        cy = self.z * self.xn - self.x * self.zn
        cz = self.x * self.yn - self.y * self.xn
        return np.sqrt(cx * cx + cy * cy + cz * cz)

    @cached_property
    def dot(self):
        """``e_i . e_{i+1}``, (M, n)."""
        return self.x * self.xn + self.y * self.yn + self.z * self.zn

    @cached_property
    def d2(self):
        """``d_i^2 = |p_{i+1} - p_i|^2``, (M, n)."""
        dx, dy, dz = self.xn - self.x, self.yn - self.y, self.zn - self.z
        return dx * dx + dy * dy + dz * dz

    @cached_property
    def gamma(self):
        """Corner angle ``gamma_i = atan2(|e_i x e_{i+1}|, e_i . e_{i+1})``, (M, n)."""
        return np.arctan2(self.cross_norm, self.dot)

    @cached_property
    def sin_gamma(self):
        """``sin(gamma_i)``, (M, n)."""
        return self.cross_norm / self.eta_eta

    @cached_property
    def cos_gamma(self):
        """``cos(gamma_i)``, (M, n)."""
        return self.dot / self.eta_eta

    @cached_property
    def cot_p(self):
        """Cotangent of the angle at ``p`` (``gamma_i``), (M, n)."""
        return self.dot / self.cross_norm

    @cached_property
    def cot_a(self):
        """Cotangent of the angle at ``p_i`` of triangle ``i`` (opposite edge ``p p_{i+1}``)."""
        return (self.eta2 - self.dot) / self.cross_norm

    @cached_property
    def cot_b(self):
        """Cotangent of the angle at ``p_{i+1}`` of triangle ``i`` (opposite edge ``p p_i``)."""
        return (self.eta2_next - self.dot) / self.cross_norm

    @cached_property
    def voronoi_part(self):
        """Circumcentric Voronoi part of triangle ``i`` at ``p`` (signed), (M, n)."""
        return 0.125 * (self.eta2 * self.cot_b + self.eta2_next * self.cot_a)

    # --- ring quantities ---------------------------------------------------
    @cached_property
    def defect(self):
        """Angular defect ``2 pi - sum_i gamma_i`` (integrated Gaussian curvature), (M,)."""
        return TWO_PI - self.gamma.sum(axis=1)

    @cached_property
    def area(self):
        """``A(p)``: total area of the ``n`` triangles, (M,)."""
        return 0.5 * self.cross_norm.sum(axis=1)

    @cached_property
    def module(self):
        """The module ``S_p`` of eq:k2, by the paper's sine/cosine formula, (M,)."""
        t = self.eta_eta - 0.5 * self.cos_gamma * (self.eta2 + self.eta2_next)
        return (t / (4.0 * self.sin_gamma)).sum(axis=1)

    @cached_property
    def area_k3(self):
        """Denominator of eq:k3, ``sum area / 2 - sum cot(gamma_i) d_i^2 / 8``, (M,)."""
        return 0.5 * self.area - 0.125 * (self.cot_p * self.d2).sum(axis=1)

    @cached_property
    def area_voronoi(self):
        """Circumcentric Voronoi area ``sum_i (cot a_i + cot d_i) eta_i^2 / 8``, (M,)."""
        return self.voronoi_part.sum(axis=1)

    @cached_property
    def area_mixed(self):
        """Mixed Voronoi area of Meyer et al. 2003 (obtuse triangles: area/2 or area/4), (M,)."""
        tri = 0.5 * self.cross_norm
        part = np.where(
            self.dot < 0.0,
            0.5 * tri,
            np.where((self.cot_a < 0.0) | (self.cot_b < 0.0), 0.25 * tri, self.voronoi_part),
        )
        return part.sum(axis=1)

    @cached_property
    def edge_weight(self):
        """Cotangent weight ``cot alpha_i + cot delta_i`` of edge ``p p_i``, (M, n)."""
        return self.cot_b + np.roll(self.cot_a, 1, axis=1)

    @cached_property
    def mean_curvature(self):
        """``H1`` of eq:dism (unsigned), (M,)."""
        w = self.edge_weight
        vx, vy, vz = ((w * c).sum(axis=1) for c in (self.x, self.y, self.z))
        den = (w * self.eta2).sum(axis=1)
        return 2.0 * np.sqrt(vx * vx + vy * vy + vz * vz) / np.abs(den)

    @cached_property
    def area_g5(self):
        """The quantity ``A`` of Section 5 (defining G5), with ``phi_i = gamma_1 + ... + gamma_i``, (M,).

        ``phi_{n+1} = phi_n + gamma_1`` (the paper's sum with ``gamma_{n+1} = gamma_1``).
        """
        g = self.gamma
        phi = np.cumsum(g, axis=1)
        phi_next = np.concatenate([phi[:, 1:], phi[:, -1:] + g[:, :1]], axis=1)
        s2 = np.sin(phi) ** 2
        s2n = np.sin(phi_next) ** 2
        t = 0.5 * self.eta_eta * (1.0 - np.cos(2.0 * phi) * np.cos(2.0 * phi_next)) - 0.25 * self.cos_gamma * (
            self.eta2 * s2 + self.eta2_next * s2n
        )
        return (t / (4.0 * self.sin_gamma)).sum(axis=1)

    @cached_property
    def status(self):
        """:class:`RingStatus` codes, (M,) uint8."""
        coords = np.stack([self.x, self.y, self.z])
        code = np.where(~np.isfinite(coords).all(axis=(0, 2)), RingStatus.NONFINITE, 0)
        zero = ((self.eta2 == 0.0) | (self.d2 == 0.0)).any(axis=1)
        code |= np.where(zero, RingStatus.ZERO_EDGE, 0)
        flat = ~(self.cross_norm > DEGENERATE_SIN * self.eta_eta).all(axis=1)
        code |= np.where(flat & ~zero, RingStatus.DEGENERATE_TRIANGLE, 0)
        return code.astype(np.uint8)


# --- the schemes: each a few lines over the shared geometry ---------------------


def _g1(g: RingGeometry):  # eq:k1
    return 3.0 * g.defect / g.area


def _g2(g: RingGeometry):  # eq:k2
    return g.defect / g.module


def _g3(g: RingGeometry):  # eq:k3
    return g.defect / g.area_k3


def _g4(g: RingGeometry):  # remark after Theorem 4.1, pure circumcentric Voronoi area
    return g.defect / g.area_voronoi


def _g4_mixed(g: RingGeometry):  # Meyer et al. 2003 mixed area
    return g.defect / g.area_mixed


def _g5(g: RingGeometry):  # Section 5
    s_p, a, h = g.module, g.area_g5, g.mean_curvature
    return (g.defect - 2.0 * (s_p - a) * h * h) / (2.0 * a - s_p)


def _h1(g: RingGeometry):  # eq:dism
    return g.mean_curvature


def _discriminant(g: RingGeometry, cache: dict):
    if "_disc" not in cache:
        h = g.mean_curvature
        cache["_disc"] = np.sqrt(np.maximum(h * h - cache.setdefault("G5", _g5(g)), 0.0))
    return cache["_disc"]


_SCHEMES = {
    "G1": _g1,
    "G2": _g2,
    "G3": _g3,
    "G4": _g4,
    "G4_mixed": _g4_mixed,
    "G5": _g5,
    "H1": _h1,
    "defect": lambda g: g.defect,
    "area_voronoi": lambda g: g.area_voronoi,
    "area_mixed": lambda g: g.area_mixed,
}

#: Valid scheme names, in display order.  ``defect`` (integrated angular
#: defect) and the two areas are auxiliary quantities.
SCHEMES = ("G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max", "defect", "area_voronoi", "area_mixed")


def _evaluate(rings: np.ndarray, names: list[str]) -> tuple[dict, np.ndarray]:
    g = RingGeometry(rings)
    out: dict[str, np.ndarray] = {}
    with np.errstate(all="ignore"):
        for s in names:
            if s in out:
                continue
            if s in ("k_min", "k_max"):
                root = _discriminant(g, out)
                h = g.mean_curvature
                out[s] = h - root if s == "k_min" else h + root
            else:
                out[s] = _SCHEMES[s](g)
        status = g.status
    bad = status != 0
    if bad.any():
        for s in out:
            out[s] = np.where(bad, np.nan, out[s])
    return {s: out[s] for s in names}, status


def _blocked(rings: np.ndarray, names: list[str], n_threads: int | None):
    m = rings.shape[0]
    starts = range(0, m, _CHUNK)
    if n_threads is None:
        n_threads = min(2, os.cpu_count() or 1)
    if len(starts) == 1 or n_threads <= 1:
        parts = [_evaluate(rings[s : s + _CHUNK], names) for s in starts]
    else:
        with ThreadPoolExecutor(max_workers=n_threads) as pool:
            parts = list(pool.map(lambda s: _evaluate(rings[s : s + _CHUNK], names), starts))
    if len(parts) == 1:
        return parts[0]
    values = {s: np.concatenate([p[0][s] for p in parts]) for s in names}
    return values, np.concatenate([p[1] for p in parts])


def ring_curvature(rings, scheme, *, n_threads: int | None = None, return_status: bool = False):
    """Discrete curvature of a batch of one-rings by one or several schemes.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        ``rings[m, i] = p_i - p``: the ``n >= 3`` neighbours of centre ``p`` of
        ring ``m``, relative to ``p``, in cyclic order (either orientation).
        ``rings[:, 0]`` is the paper's ``p_1``.
    scheme : str or sequence of str
        One of :data:`SCHEMES`, or several.  Pointwise schemes:

        ``"G1"``  eq:k1, ``3 (2 pi - sum gamma_i) / A(p)``.
        ``"G2"``  eq:k2, defect over the module ``S_p``.
        ``"G3"``  eq:k3, defect over ``sum area / 2 - sum cot(gamma_i) d_i^2 / 8``
        (identical to G2; see the module docstring).
        ``"G4"``  defect over the circumcentric (pure) Voronoi area, the
        remark after Theorem 4.1 (identical to G2).
        ``"G4_mixed"`` defect over the mixed Voronoi area of Meyer et al. 2003
        (libigl's Voronoi mass matrix); equals G4 when no angle is obtuse.
        ``"G5"``  Section 5, ``(defect - 2 (S_p - A) H1^2) / (2A - S_p)`` with
        ``phi_i = gamma_1 + ... + gamma_i``.  **The only scheme that depends on
        which neighbour comes first**: ``A`` measures the angles ``phi_i`` from
        ``p_1 = rings[:, 0]``.  At valence 3, ``2A - S_p -> 0`` (the paper's
        ``A' - 2B' = 0``), so G5 is ill-conditioned there.
        ``"H1"``  eq:dism, the unsigned cotangent mean curvature.
        ``"k_min"``, ``"k_max"``: ``H1 -/+ sqrt(H1^2 - G5)`` (remark after
        Theorem 5.2).  A negative discriminant (``G5 > H1^2``, impossible for a
        smooth surface, it comes from discretisation error) is clamped to 0, so
        both equal ``H1``.  Since ``H1 >= 0`` the pair is oriented so that the
        mean curvature is non-negative.

        Integrated / auxiliary: ``"defect"`` (angular defect, radians),
        ``"area_voronoi"``, ``"area_mixed"`` (areas).
    n_threads : int, optional
        Threads over blocks of rings (numpy releases the GIL); default
        ``min(2, cpu_count)``.  Results do not depend on it.
    return_status : bool
        Also return the ``(M,)`` uint8 :class:`RingStatus` codes.

    Returns
    -------
    values : (M,) float ndarray, or dict of str to (M,) float ndarray
        An array for a single name, a dict (in the order asked) for a
        sequence.  Degenerate rings (see :func:`ring_status`) give NaN in every
        scheme; the other rings of the batch are unaffected.
    status : (M,) uint8 ndarray
        Only with ``return_status=True``.

    Raises
    ------
    ValueError
        If `rings` is not a non-empty numeric ``(M, n, 3)`` array with
        ``n >= 3``, or `scheme` holds an unknown name.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> t = np.linspace(0, 2 * np.pi, 7)[:-1]
    >>> flat = np.stack([np.cos(t), np.sin(t), 0 * t], axis=-1)[None]
    >>> float(curvature.ring_curvature(flat, "G2")[0])
    0.0
    """
    names, single = as_scheme_names(scheme, SCHEMES)
    arr = as_rings(rings)
    values, status = _blocked(arr, names, n_threads)
    result = values[names[0]] if single else values
    return (result, status) if return_status else result


def ring_status(rings) -> np.ndarray:
    """Per-ring degeneracy codes, the mask behind the NaNs of :func:`ring_curvature`.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        As for :func:`ring_curvature`.

    Returns
    -------
    status : (M,) uint8 ndarray
        Bitwise OR of :class:`RingStatus` flags; 0 where the ring is usable.
        ``RingStatus.describe(code)`` turns a code into words.
    """
    arr = as_rings(rings)
    with np.errstate(all="ignore"):
        return np.concatenate([RingGeometry(arr[s : s + _CHUNK]).status for s in range(0, arr.shape[0], _CHUNK)])
