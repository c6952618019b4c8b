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
import warnings
from concurrent.futures import ThreadPoolExecutor
from functools import cached_property

import numpy as np

from ._validate import as_n_threads, as_rings

__all__ = [
    "RingStatus",
    "RingGeometry",
    "ring_curvature",
    "ring_status",
    "DEGENERATE_SIN",
    "AREA_RTOL",
    "DEFECT_ROUNDING",
]

TWO_PI = 2.0 * np.pi

#: A triangle ``p_i p p_{i+1}`` whose corner angle has ``sin(gamma_i)`` at or
#: below this value is treated as degenerate (collinear or zero area).
DEGENERATE_SIN = 1e-12

#: Chunk length (rings) of the blocked evaluation; keeps temporaries in cache.
_CHUNK = 8192


class StatusFlags(enum.IntFlag):
    """Base of the status flag enums: adds :meth:`describe`."""

    @classmethod
    def describe(cls, code: int) -> str:
        """Human-readable reason for a status code, e.g. ``'zero_edge|degenerate_triangle'``; ``'ok'`` for 0."""
        code = int(code)
        if code == 0:
            return "ok"
        names = [f.name.lower() for f in cls if f and code & f]
        unknown = code & ~sum(int(f) for f in cls)
        if unknown:
            names.append(f"unknown(0x{unknown:x})")
        return "|".join(names)


class RingStatus(StatusFlags):
    """Why a ring's curvature is undefined (bit flags; ``OK`` = 0).

    ``NONFINITE``: a coordinate is NaN or infinite (such a ring carries this
    flag alone: the geometric tests below are meaningless for it).
    ``ZERO_EDGE``: a neighbour coincides with the centre, or two consecutive
    neighbours coincide.
    ``DEGENERATE_TRIANGLE``: a triangle ``p_i p p_{i+1}`` is flat (collinear
    points, ``sin(gamma_i) <= DEGENERATE_SIN``).
    ``SCALE_RANGE``: no edge is zero, but the ring's edge lengths span more than
    double precision can hold (a neighbour ~1e200 times farther than another),
    so a squared length underflows; or every coordinate of the ring is
    subnormal (below ``2^-1022``), so its digits are lost.

    These four make every scheme NaN.  The next four make only the schemes
    whose denominator they concern NaN (:attr:`curvature.Scheme.denominators`;
    the other schemes of the ring keep their values); they are set only on
    rings free of the four above:

    ``NONPOSITIVE_AREA``: the circumcentric Voronoi area ``S_p`` (the module of
    eq:k2, the denominator of eq:k3) is ``<= 0``, as at some vertices with
    several obtuse triangles: G2, G3, G4, H1, H1_signed, G5 and the principal
    curvatures are NaN.
    ``NONPOSITIVE_MIXED_AREA``: the mixed area is ``<= 0``: G4_mixed, H_mixed.
    ``G5_ILL_CONDITIONED``: ``|2A - S_p| <= G5_RTOL * |S_p|``, the denominator of
    G5 is lost to cancellation: G5, the principal curvatures, the discriminant.
    ``AREA_ILL_CONDITIONED``: ``S_p > 0`` but far from the ring's own area scale
    ``A(p)`` (the total area of its triangles), on either side: ``S_p >=
    A(p) / AREA_RTOL`` (a corner angle within about ``AREA_RTOL`` of pi, where
    ``1 / sin(gamma_i)`` blows the module up: a centre angle with ``sin = 3e-9``
    gave ``S_p = 1.4e8`` against a mixed area of 0.4, and G2, G5, H1 near 0), or
    ``S_p <= AREA_RTOL * A(p)`` (the Voronoi sum cancels to almost nothing):
    the same schemes as ``NONPOSITIVE_AREA``.

    ``OVERFLOW`` is not about the ring but about a value: set by
    :func:`ring_curvature` where a scheme asked for gives ``+-inf`` from
    finite, usable geometry (its value is beyond double precision, e.g. ``K``
    of a ring of radius ``1e-160``).  The value stays ``inf``; the flag says
    it is not a number that was computed.  :func:`ring_status` (no scheme)
    never sets it.
    """

    OK = 0
    NONFINITE = 1
    ZERO_EDGE = 2
    DEGENERATE_TRIANGLE = 4
    NONPOSITIVE_AREA = 8
    NONPOSITIVE_MIXED_AREA = 16
    G5_ILL_CONDITIONED = 32
    SCALE_RANGE = 64
    AREA_ILL_CONDITIONED = 128
    OVERFLOW = 256


#: Status bits that make every scheme of a ring NaN (the ring itself is unusable).
DEGENERACY = RingStatus.NONFINITE | RingStatus.ZERO_EDGE | RingStatus.DEGENERATE_TRIANGLE | RingStatus.SCALE_RANGE

#: G5's denominator ``2A - S_p`` is taken as lost to cancellation at or below this fraction of ``|S_p|``
#: (rounding leaves it accurate to about ``1e-15 |S_p|``; at ``1e-9`` some six digits survive).
G5_RTOL = 1e-9

#: ``S_p`` is taken as ill-conditioned (:attr:`RingStatus.AREA_ILL_CONDITIONED`) outside
#: ``[AREA_RTOL, 1 / AREA_RTOL]`` times the ring's area ``A(p)``.  On the random spheres of Table 2
#: (10^6 vertices) ``S_p / A`` stays within [0.077, 12.5], on the paper's regular rings near 1/3.
AREA_RTOL = 1e-6

#: Absolute rounding bound of the angular defect ``2 pi - sum gamma_i`` (radians): ``4 eps 2 pi``
#: (README, Accuracy; the tests check it against 50-digit arithmetic).
DEFECT_ROUNDING = 4.0 * np.finfo(np.float64).eps * TWO_PI


def _corner_sum(a: np.ndarray) -> np.ndarray:
    """Sum of a corner-major ``(n, ...)`` array over its corners, left to right.

    A fixed order, so that a ring's value does not depend on the batch it comes
    in: ``ndarray.sum(axis=0)`` switches to pairwise summation when the batch
    holds a single ring (the reduced axis is then contiguous).
    """
    s = a[0].copy()
    for row in a[1:]:
        s += row
    return s


class RingGeometry:
    """Shared per-ring quantities of a batch, each computed once, on demand.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray
        One-ring offsets ``p_i - p`` (already validated, float64).

    Attributes are ``(M, n)`` per-corner or ``(M,)`` per-ring arrays; corner
    ``i`` is the triangle ``p_i p p_{i+1}``.  Values for degenerate rings are
    meaningless (they are masked by :func:`ring_curvature`).

    Notes
    -----
    Internally every per-corner quantity is stored *corner-major*, as an
    ``(n, M)`` array (private names with a leading underscore; the public
    ``(M, n)`` attributes are transposed views of them).  Coordinates are kept
    as one ``(3, n + 1, M)`` array whose last corner row repeats the first, so
    ``e_i`` and ``e_{i+1}`` are the contiguous views ``[:, :n]`` and
    ``[:, 1:]`` (no ``np.roll``), and every elementwise operation and every sum
    over the corners of a ring runs over whole contiguous rows of ``M``
    values.
    """

    def __init__(self, rings, _exponent: np.ndarray | None = None):
        rings = as_rings(rings)
        self._input = rings  # unscaled, for the exact zero-edge test
        m, n, _ = rings.shape
        e = np.empty((3, n + 1, m))
        e[:, :n] = rings.transpose(2, 1, 0)
        if _exponent is not None:  # private: ring m scaled by 2**-_exponent[m] (exact)
            np.ldexp(e[:, :n], -_exponent, out=e[:, :n])
        e[:, n] = e[:, 0]  # wrap-around: p_{n+1} = p_1
        self._n = n
        self._e = e  # (3, n+1, M)
        self._cur = e[:, :n]  # e_i,     (3, n, M)
        self._nxt = e[:, 1:]  # e_{i+1}, (3, n, M)

    # --- coordinates, (M, n) views ------------------------------------------
    x = property(lambda self: self._cur[0].T, doc="x of ``e_i = p_i - p``, (M, n).")
    y = property(lambda self: self._cur[1].T, doc="y of ``e_i``, (M, n).")
    z = property(lambda self: self._cur[2].T, doc="z of ``e_i``, (M, n).")
    xn = property(lambda self: self._nxt[0].T, doc="x of ``e_{i+1}``, (M, n).")
    yn = property(lambda self: self._nxt[1].T, doc="y of ``e_{i+1}``, (M, n).")
    zn = property(lambda self: self._nxt[2].T, doc="z of ``e_{i+1}``, (M, n).")

    # --- corner quantities, corner-major (n, M) -----------------------------
    @cached_property
    def _eta2_wrap(self):
        """``eta_i^2`` for ``i = 1 .. n+1``, (n+1, M)."""
        return np.einsum("kim,kim->im", self._e, self._e)

    @cached_property
    def _eta_wrap(self):
        """``eta_i`` for ``i = 1 .. n+1``, (n+1, M)."""
        return np.sqrt(self._eta2_wrap)

    @property
    def _eta2(self):
        """``eta_i^2``, (n, M)."""
        return self._eta2_wrap[:-1]

    @property
    def _eta2_next(self):
        """``eta_{i+1}^2``, (n, M)."""
        return self._eta2_wrap[1:]

    @cached_property
    def _eta_eta(self):
        """``eta_i eta_{i+1}``, (n, M)."""
        return self._eta_wrap[:-1] * self._eta_wrap[1:]

    @cached_property
    def _cross(self):
        """``e_i x e_{i+1}`` (twice the oriented area vector of triangle ``i``), (3, n, M)."""
        (x, y, z), (xn, yn, zn) = self._cur, self._nxt
        c = np.empty_like(self._cur)
        np.multiply(y, zn, out=c[0])
        c[0] -= z * yn
        np.multiply(z, xn, out=c[1])
        c[1] -= x * zn
        np.multiply(x, yn, out=c[2])
        c[2] -= y * xn
        return c

    @cached_property
    def _cross_norm(self):
        """``|e_i x e_{i+1}| = 2 area(p_i p p_{i+1})``, (n, M)."""
        c = self._cross
        return np.sqrt(np.einsum("kim,kim->im", c, c))

    @cached_property
    def _dot(self):
        """``e_i . e_{i+1}``, (n, M)."""
        return np.einsum("kim,kim->im", self._cur, self._nxt)

    @cached_property
    def _d2(self):
        """``d_i^2 = |p_{i+1} - p_i|^2``, (n, M)."""
        d = self._nxt - self._cur
        return np.einsum("kim,kim->im", d, d)

    @cached_property
    def _gamma(self):
        """``gamma_i = atan2(|e_i x e_{i+1}|, e_i . e_{i+1})``, (n, M)."""
        return np.arctan2(self._cross_norm, self._dot)

    @cached_property
    def _sin_gamma(self):
        """``sin(gamma_i)``, (n, M)."""
        return self._cross_norm / self._eta_eta

    @cached_property
    def _cos_gamma(self):
        """``cos(gamma_i)``, (n, M)."""
        return self._dot / self._eta_eta

    @cached_property
    def _inv_cross(self):
        """``1 / |e_i x e_{i+1}|``, the denominator shared by the three cotangents, (n, M)."""
        return 1.0 / self._cross_norm

    @cached_property
    def _cot_p(self):
        """Cotangent of the angle at ``p`` (``gamma_i``), (n, M)."""
        return self._dot * self._inv_cross

    @cached_property
    def _cot_a(self):
        """Cotangent of the angle at ``p_i`` of triangle ``i`` (opposite edge ``p p_{i+1}``), (n, M)."""
        t = self._eta2 - self._dot
        t *= self._inv_cross
        return t

    @cached_property
    def _cot_b(self):
        """Cotangent of the angle at ``p_{i+1}`` of triangle ``i`` (opposite edge ``p p_i``), (n, M)."""
        t = self._eta2_next - self._dot
        t *= self._inv_cross
        return t

    @cached_property
    def _voronoi_part(self):
        """Circumcentric Voronoi part of triangle ``i`` at ``p`` (signed), (n, M)."""
        t = self._eta2 * self._cot_b
        t += self._eta2_next * self._cot_a
        t *= 0.125
        return t

    @cached_property
    def _cos2phi_wrap(self):
        """``cos(2 phi_i)`` for ``i = 1 .. n+1``, ``phi_i = gamma_1 + ... + gamma_i``, (n+1, M).

        ``phi_{n+1} = phi_n + gamma_1`` (the paper's sum with ``gamma_{n+1} =
        gamma_1``).  Computed without trigonometric calls, as the real part of
        ``exp(2 i phi_i) = prod_{j <= i} exp(2 i gamma_j)``: one rotation by
        ``2 gamma_j`` per step, ``cos 2 gamma = (cos - sin)(cos + sin)`` and
        ``sin 2 gamma = 2 sin cos``.  A loop over the ``n`` corner positions,
        each step vectorised over all ``M`` rings.
        """
        c, s = self._cos_gamma, self._sin_gamma
        c2 = (c - s) * (c + s)  # cos(2 gamma_j)
        s2 = 2.0 * s * c  # sin(2 gamma_j)
        n = self._n
        re = np.empty((n + 1, c.shape[1]))
        im = np.empty_like(re)
        re[0], im[0] = c2[0], s2[0]
        for i in range(1, n + 1):
            j = i % n  # gamma_{n+1} = gamma_1
            np.multiply(re[i - 1], c2[j], out=re[i])
            re[i] -= im[i - 1] * s2[j]
            np.multiply(re[i - 1], s2[j], out=im[i])
            im[i] += im[i - 1] * c2[j]
        return re

    # --- public (M, n) corner quantities: transposed views ------------------
    eta2 = property(lambda self: self._eta2.T, doc="``eta_i^2 = |p_i - p|^2``, (M, n).")
    eta2_next = property(lambda self: self._eta2_next.T, doc="``eta_{i+1}^2``, (M, n).")
    eta = property(lambda self: self._eta_wrap[:-1].T, doc="``eta_i``, (M, n).")
    eta_eta = property(lambda self: self._eta_eta.T, doc="``eta_i eta_{i+1}``, (M, n).")
    cross_norm = property(lambda self: self._cross_norm.T, doc="``|e_i x e_{i+1}| = 2 area(p_i p p_{i+1})``, (M, n).")
    dot = property(lambda self: self._dot.T, doc="``e_i . e_{i+1}``, (M, n).")
    d2 = property(lambda self: self._d2.T, doc="``d_i^2 = |p_{i+1} - p_i|^2``, (M, n).")
    gamma = property(lambda self: self._gamma.T, doc="Corner angle ``gamma_i = atan2(|e_i x e_{i+1}|, e_i . e_{i+1})``, (M, n).")
    sin_gamma = property(lambda self: self._sin_gamma.T, doc="``sin(gamma_i)``, (M, n).")
    cos_gamma = property(lambda self: self._cos_gamma.T, doc="``cos(gamma_i)``, (M, n).")
    cot_p = property(lambda self: self._cot_p.T, doc="Cotangent of the angle at ``p`` (``gamma_i``), (M, n).")
    cot_a = property(lambda self: self._cot_a.T, doc="Cotangent of the angle at ``p_i`` of triangle ``i`` (opposite edge ``p p_{i+1}``), (M, n).")
    cot_b = property(lambda self: self._cot_b.T, doc="Cotangent of the angle at ``p_{i+1}`` of triangle ``i`` (opposite edge ``p p_i``), (M, n).")
    voronoi_part = property(lambda self: self._voronoi_part.T, doc="Circumcentric Voronoi part of triangle ``i`` at ``p`` (signed), (M, n).")

    @cached_property
    def edge_weight(self):
        """Cotangent weight ``cot alpha_i + cot delta_i`` of edge ``p p_i``, (M, n)."""
        return (self._cot_b + np.roll(self._cot_a, 1, axis=0)).T

    # --- ring quantities, (M,) ----------------------------------------------
    @cached_property
    def defect(self):
        """Angular defect ``2 pi - sum_i gamma_i`` (integrated Gaussian curvature), (M,)."""
        return TWO_PI - _corner_sum(self._gamma)

    @cached_property
    def area(self):
        """``A(p)``: total area of the ``n`` triangles, (M,)."""
        return 0.5 * _corner_sum(self._cross_norm)

    @cached_property
    def module(self):
        """The module ``S_p`` of eq:k2, by the paper's sine/cosine formula, (M,).

        ``S_p = sum_i [eta_i eta_{i+1} - cos(gamma_i) (eta_i^2 + eta_{i+1}^2) / 2] / (4 sin gamma_i)``.
        """
        t = self._eta2 + self._eta2_next
        t *= self._cos_gamma
        t *= -0.5
        t += self._eta_eta
        t /= self._sin_gamma
        return 0.25 * _corner_sum(t)

    @cached_property
    def area_k3(self):
        """Denominator of eq:k3, ``sum area / 2 - sum cot(gamma_i) d_i^2 / 8``, (M,)."""
        return 0.5 * self.area - 0.125 * _corner_sum(self._cot_p * self._d2)

    @cached_property
    def area_voronoi(self):
        """Circumcentric Voronoi area ``sum_i (cot a_i + cot d_i) eta_i^2 / 8``, (M,)."""
        return _corner_sum(self._voronoi_part)

    @cached_property
    def area_mixed(self):
        """Mixed Voronoi area of Meyer et al. 2003 (obtuse triangles: area/2 or area/4), (M,)."""
        tri = 0.5 * self._cross_norm
        part = self._voronoi_part.copy()
        # obtuse at p_i or p_{i+1} (cot < 0 there): a quarter of the triangle ...
        np.multiply(0.25, tri, out=part, where=(self._cot_a < 0.0) | (self._cot_b < 0.0))
        # ... obtuse at p: half of it.
        np.multiply(0.5, tri, out=part, where=self._dot < 0.0)
        return _corner_sum(part)

    @cached_property
    def _laplacian(self):
        """``sum_i (cot_b_i e_i + cot_a_i e_{i+1})``, coordinate-major, (3, M)."""
        t = self._cur * self._cot_b
        t += self._nxt * self._cot_a
        return _corner_sum(t.transpose(1, 0, 2))

    laplacian = property(lambda self: self._laplacian.T, doc="""``sum_i (cot alpha_i + cot delta_i) e_i``, (M, 3).

        Twice the cotangent Laplacian of the centre, regrouped by triangle as
        ``sum_i (cot_b_i e_i + cot_a_i e_{i+1})``.  It points against the outward
        normal on a convex surface; its ``eta^2``-weighted counterpart is
        ``8 * area_voronoi``.""")

    @cached_property
    def _laplacian_norm(self):
        v = self._laplacian
        return np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])

    @cached_property
    def orientation(self):
        """Sign of the mean curvature: ``+1`` where the Laplacian points against the fan normal, (M,).

        The fan normal is ``sum_i e_i x e_{i+1}`` (the ring's orientation:
        outward for counter-clockwise rings on an outward-oriented sphere), so
        ``+1`` on such a sphere; 0 where the Laplacian is orthogonal to it
        (a flat ring, ``H = 0``).
        """
        nrm = _corner_sum(self._cross.transpose(1, 0, 2))  # (3, M)
        v = self._laplacian
        return -np.sign(nrm[0] * v[0] + nrm[1] * v[1] + nrm[2] * v[2])

    @cached_property
    def mean_curvature(self):
        """``H1`` of eq:dism (unsigned), ``|laplacian| / (4 S_p)``, (M,).  Undefined (masked) where ``S_p <= 0``."""
        return self._laplacian_norm / (4.0 * self.area_voronoi)

    @cached_property
    def mean_curvature_mixed(self):
        """Meyer et al.'s mean curvature, ``|laplacian| / (4 A_mixed)`` with the sign of :attr:`orientation`, (M,).

        This is libigl's ``0.5 |M^-1 L V|`` (Voronoi mass matrix, cotangent
        matrix), signed.
        """
        return self.orientation * self._laplacian_norm / (4.0 * self.area_mixed)

    @cached_property
    def area_g5(self):
        """The quantity ``A`` of Section 5 (defining G5), with ``phi_i = gamma_1 + ... + gamma_i``, (M,).

        ``A = sum_i [eta_i eta_{i+1} (1 - cos 2phi_i cos 2phi_{i+1}) / 2
        - cos(gamma_i) (eta_i^2 sin^2 phi_i + eta_{i+1}^2 sin^2 phi_{i+1}) / 4] / (4 sin gamma_i)``,
        with ``phi_{n+1} = phi_n + gamma_1`` and ``sin^2 phi = (1 - cos 2 phi) / 2``.
        """
        return self._area_g5_of(self._cos2phi_wrap)

    @cached_property
    def area_g5_cyclic(self):
        """Section 5's ``A`` under the cyclic reading ``phi_{n+1} = phi_1`` (the ``G5_cyclic`` variant), (M,).

        The same sum as :attr:`area_g5`; only the last term's ``phi_{n+1}`` differs: ``phi_1``
        instead of ``phi_n + gamma_1 = phi_1 + 2 pi - defect``.  So ``cos 2 phi_{n+1}`` moves by
        ``O(defect)``: the two readings agree to leading order and differ in the ``O(eta^2)``
        relative correction, which decides G5 where ``2A - S_p`` is itself small (valence 3).
        """
        c2 = self._cos2phi_wrap.copy()
        c2[-1] = c2[0]
        return self._area_g5_of(c2)

    def _area_g5_of(self, c2: np.ndarray) -> np.ndarray:
        """Section 5's ``A`` from ``cos(2 phi_i)``, ``i = 1 .. n+1`` ((n+1, M) float ndarray), (M,)."""
        w = 1.0 - c2
        w *= 0.5  # sin^2(phi_i)
        w *= self._eta2_wrap  # eta_i^2 sin^2(phi_i), i = 1 .. n+1
        b = w[:-1] + w[1:]
        b *= self._cos_gamma
        b *= -0.25
        t = c2[:-1] * c2[1:]
        np.subtract(1.0, t, out=t)
        t *= self._eta_eta
        t *= 0.5
        t += b
        t /= self._sin_gamma
        return 0.25 * _corner_sum(t)

    @cached_property
    def status(self):
        """:class:`RingStatus` codes, (M,) uint16.

        ``NONFINITE`` alone for a ring with a NaN or infinite coordinate
        (its other tests are meaningless); otherwise ``ZERO_EDGE`` (a zero
        vector in the input, tested exactly, whatever the ring's scale),
        ``SCALE_RANGE`` (a squared length underflows although no edge is zero),
        ``DEGENERATE_TRIANGLE`` (only when neither of those); on rings free of
        all these, the denominator flags ``NONPOSITIVE_AREA``,
        ``NONPOSITIVE_MIXED_AREA``, ``G5_ILL_CONDITIONED`` and ``AREA_ILL_CONDITIONED``.
        """
        nonfinite = ~np.isfinite(self._e).all(axis=(0, 1))
        tiny = ((self._eta2 == 0.0) | (self._d2 == 0.0)).any(axis=0) & ~nonfinite
        zero = np.zeros_like(tiny)
        if tiny.any():  # the exact test, on the few candidate rings only
            r = self._input[tiny]
            zero[tiny] = ((r == 0.0).all(axis=2) | (np.roll(r, -1, axis=1) == r).all(axis=2)).any(axis=1)
        lost = tiny & ~zero
        flat = ~(self._cross_norm > DEGENERATE_SIN * self._eta_eta).all(axis=0) & ~tiny & ~nonfinite
        code = nonfinite * np.uint16(RingStatus.NONFINITE)
        code |= zero * np.uint16(RingStatus.ZERO_EDGE)
        code |= lost * np.uint16(RingStatus.SCALE_RANGE)
        code |= flat * np.uint16(RingStatus.DEGENERATE_TRIANGLE)
        ok = code == 0
        s_p = self.module
        code |= (ok & ((s_p <= 0) | (self.area_voronoi <= 0) | (self.area_k3 <= 0))) * np.uint8(
            RingStatus.NONPOSITIVE_AREA)
        code |= (ok & (self.area_mixed <= 0)) * np.uint16(RingStatus.NONPOSITIVE_MIXED_AREA)
        code |= (ok & (np.abs(2.0 * self.area_g5 - s_p) <= G5_RTOL * np.abs(s_p))) * np.uint16(
            RingStatus.G5_ILL_CONDITIONED)
        a = self.area
        code |= (ok & (s_p > 0) & ((s_p >= a / AREA_RTOL) | (s_p <= AREA_RTOL * a))) * np.uint16(
            RingStatus.AREA_ILL_CONDITIONED)
        return code.astype(np.uint16)


# --- the built-in schemes: each a few lines over the shared geometry ----------------
# kernel(g, cache) -> (M,); `cache` holds the values already computed for this block.


def _g5(g: RingGeometry, c: dict):  # Section 5
    if "G5" not in c:
        s_p, a, h = g.module, g.area_g5, g.mean_curvature
        c["G5"] = (g.defect - 2.0 * (s_p - a) * h * h) / (2.0 * a - s_p)
    return c["G5"]


def _g5_cyclic(g: RingGeometry, c: dict):
    """G5 of Section 5 under the cyclic reading ``phi_{n+1} = phi_1`` (:attr:`RingGeometry.area_g5_cyclic`).

    NaN where its own denominator is lost, ``|2A_cyc - S_p| <= G5_RTOL |S_p|`` (the test of
    ``G5_ILL_CONDITIONED``, applied to this reading's ``A``; no status bit of its own).
    """
    s_p, a, h = g.module, g.area_g5_cyclic, g.mean_curvature
    den = 2.0 * a - s_p
    val = (g.defect - 2.0 * (s_p - a) * h * h) / den
    return np.where(np.abs(den) <= G5_RTOL * np.abs(s_p), np.nan, val)


def _principal(h: np.ndarray, g5: np.ndarray, sign: float) -> np.ndarray:
    """``h -/+ sqrt(max(h^2 - G5, 0))`` (remark after Theorem 5.2)."""
    return h + sign * np.sqrt(np.maximum(h * h - g5, 0.0))


#: Built-in kernels, looked up by :mod:`curvature.schemes`, which holds their metadata.
KERNELS = {
    "G1": lambda g, c: 3.0 * g.defect / g.area,  # eq:k1
    "G2": lambda g, c: g.defect / g.module,  # eq:k2
    "G3": lambda g, c: g.defect / g.area_k3,  # eq:k3
    "G4": lambda g, c: g.defect / g.area_voronoi,  # remark after Theorem 4.1, pure circumcentric Voronoi area
    "G4_mixed": lambda g, c: g.defect / g.area_mixed,  # Meyer et al. 2003 mixed area
    "G5": _g5,
    "G5_cyclic": _g5_cyclic,
    "H1": lambda g, c: g.mean_curvature,  # eq:dism
    "k_min": lambda g, c: _principal(g.mean_curvature, _g5(g, c), -1.0),
    "k_max": lambda g, c: _principal(g.mean_curvature, _g5(g, c), +1.0),
    "H1_signed": lambda g, c: g.orientation * g.mean_curvature,
    "H_mixed": lambda g, c: g.mean_curvature_mixed,
    "k_min_signed": lambda g, c: _principal(g.orientation * g.mean_curvature, _g5(g, c), -1.0),
    "k_max_signed": lambda g, c: _principal(g.orientation * g.mean_curvature, _g5(g, c), +1.0),
    "discriminant": lambda g, c: g.mean_curvature**2 - _g5(g, c),  # before the clamp of k_min / k_max
    "defect": lambda g, c: g.defect,
    "area_voronoi": lambda g, c: g.area_voronoi,
    "area_mixed": lambda g, c: g.area_mixed,
}


def _quotient_bound(g: RingGeometry, c: dict, name: str, numer: float, denom: np.ndarray) -> np.ndarray:
    """Rounding bound of ``numer * defect / denom``: the defect's ``DEFECT_ROUNDING`` over the denominator, plus the
    denominator's own rounding (``(n + 4) eps`` times its condition ``sum_i |part_i| / |denom|``) times the value."""
    n = g._n
    cond = _corner_sum(np.abs(g._voronoi_part)) / np.abs(denom) if name != "G1" else 1.0
    return numer * DEFECT_ROUNDING / np.abs(denom) + (n + 4) * np.finfo(np.float64).eps * cond * np.abs(
        KERNELS[name](g, c))


#: Built-ins with a derived rounding bound, ``bound(g, cache) -> (M,)`` (absolute, in the value's units; the
#: ``return_bound=True`` of :func:`ring_curvature`).  The defect-based Gaussian curvatures: the defect is exact to
#: :data:`DEFECT_ROUNDING` radians, so ``defect / D`` to ``DEFECT_ROUNDING / |D|`` plus the rounding of ``D``.
BOUNDS = {
    "defect": lambda g, c: np.full(g._e.shape[2], DEFECT_ROUNDING),
    "G1": lambda g, c: _quotient_bound(g, c, "G1", 3.0, g.area),
    "G2": lambda g, c: _quotient_bound(g, c, "G2", 1.0, g.module),
    "G3": lambda g, c: _quotient_bound(g, c, "G3", 1.0, g.area_k3),
    "G4": lambda g, c: _quotient_bound(g, c, "G4", 1.0, g.area_voronoi),
    "G4_mixed": lambda g, c: _quotient_bound(g, c, "G4_mixed", 1.0, g.area_mixed),
}


def _kernel_function(name: str):
    """The public ``f(rings) -> (M,)`` of a built-in (what :attr:`Scheme.func` holds)."""

    def func(rings):
        return ring_curvature(rings, name)

    func.__name__ = func.__qualname__ = name
    func.__module__ = "curvature"
    func.__doc__ = f"``ring_curvature(rings, {name!r})``."
    return func


#: ``max eta_i^2`` of a ring within this range: no intermediate (at most
#: ``|e|^4``, at least ``|e|^-4``) can overflow or underflow, so the ring is
#: evaluated as it is.
_SAFE_ETA2 = (2.0**-400, 2.0**400)


def _exponents(rings: np.ndarray) -> np.ndarray:
    """Per-ring binary exponent ``k`` with ``max |coordinate| = f 2**k``, ``0.5 <= f < 1``.

    Scaling a ring by ``2**-k`` is exact and brings its coordinates to
    ``[0.5, 1)``, so no intermediate (``|e|^4`` in the cross product, say)
    overflows or underflows, whatever the ring's size; the values are scaled
    back exactly.  Non-finite rings get 0.
    """
    mag = np.abs(rings).max(axis=(1, 2))
    return np.frexp(np.where(np.isfinite(mag), mag, 0.0))[1]


#: The one warning per process about mesh-level schemes on lone fans (:func:`ring_curvature`).
FAN_WARNING = ("a mesh-level scheme evaluated on one-rings runs on lone fans (curvature.fan_mesh), whose "
               "neighbours are all boundary vertices: its centre values are not the surface's (a normal-based "
               "estimator gives K/4 at a regular valence-6 vertex); evaluate it on "
               "curvature.sampling.regular_patch instead")
_fan_warned = False


def _warn_fans(rec) -> None:
    """Warn once per process (:data:`FAN_WARNING`) that `rec` is being evaluated on lone fans."""
    global _fan_warned
    if not _fan_warned:
        _fan_warned = True
        warnings.warn(f"{rec.where}: {FAN_WARNING}", UserWarning, stacklevel=5)


def fan_mesh(rings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A batch of one-rings as one disjoint mesh of fans: all that a one-ring alone can give a mesh-level scheme.

    Every neighbour of a fan's centre is a boundary vertex (one face each side at most, no ring of its own), so a
    mesh-level scheme that looks beyond the centre's faces (vertex normals, quadric fits over several rings, balls)
    sees a truncated surface.  :func:`ring_curvature` uses it for mesh-level schemes (and warns once);
    the harness never does: it evaluates them on :func:`curvature.sampling.regular_patch` and the other patch
    builders, whose centres have the same one-ring and ``k`` complete rings around it.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray

    Returns
    -------
    V : (M (n + 1), 3) float64 ndarray
        Fan ``m`` is vertices ``m (n + 1)`` (its centre, at the origin) to
        ``m (n + 1) + n`` (its ring, in order).
    F : (M n, 3) int64 ndarray
        Triangles ``(centre, p_i, p_{i+1})``, oriented like the ring.
    """
    m, n, _ = rings.shape
    v = np.zeros((m, n + 1, 3))
    v[:, 1:] = rings
    base = (np.arange(m) * (n + 1))[:, None]
    i = np.arange(n)
    f = np.stack([np.broadcast_to(base, (m, n)), base + 1 + i, base + 1 + (i + 1) % n], axis=-1)
    return v.reshape(-1, 3), f.reshape(-1, 3).astype(np.int64)


def readonly_inputs(args: tuple, fresh: bool = False) -> tuple:
    """The arrays of `args` as read-only arrays of their own, for a registered scheme function.

    A plugin that writes into its input (``V *= 3``, ``rings[...] = 0``) then
    raises inside itself (``ValueError: assignment destination is read-only``),
    which is reported as its error; neither the caller's arrays nor what later
    schemes see can change.  Each array is copied (a view, even read-only,
    could be made writable again), unless `fresh` (arrays made for this call
    only, such as a fan mesh).
    """
    out = []
    for a in args:
        if isinstance(a, np.ndarray):
            a = a if fresh else a.copy()
            a.flags.writeable = False
        out.append(a)
    return tuple(out)


def call_scheme(rec, args: tuple, size: int, *, fresh: bool = False) -> np.ndarray:
    """Call a registered (non-built-in) scheme function on read-only inputs and check what it returns.

    Parameters
    ----------
    rec : Scheme
    args : tuple of ndarray
        ``(rings,)`` or ``(V, F)``; passed as read-only copies (:func:`readonly_inputs`; `fresh`: not copied).
    size : int
        The expected length of the result.

    Raises
    ------
    SchemeError
        If it raises (a write into its read-only input included), or returns
        anything but a real ``(size,)`` float array; one line naming the
        scheme and its module.
    """
    from .schemes import SchemeError

    args = readonly_inputs(args, fresh)
    try:
        out = rec.func(*args)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - a plugin may fail in any way (exit, GeneratorExit): one line
        msg = str(exc).splitlines()[0] if str(exc) else ""
        raise SchemeError(f"{rec.where} raised {type(exc).__name__}: {msg:.200}") from None
    if isinstance(out, np.ma.MaskedArray):  # masked entries are undefined values, not their hidden data
        out = out.astype(np.float64).filled(np.nan) if np.issubdtype(out.dtype, np.floating) else out
    arr = np.asarray(out) if isinstance(out, np.ndarray) or np.isscalar(out) or isinstance(out, (list, tuple)) else out
    if not isinstance(arr, np.ndarray):
        raise SchemeError(f"{rec.where} returned {type(out).__name__}; expected a ({size},) float array")
    if not np.issubdtype(arr.dtype, np.floating):
        raise SchemeError(f"{rec.where} returned dtype {arr.dtype}; expected a ({size},) float array")
    if arr.shape != (size,):
        raise SchemeError(f"{rec.where} returned shape {arr.shape}; expected ({size},)")
    # a view of its read-only input (`return rings[:, 0, 0]`) must not reach the caller read-only
    return arr.astype(np.float64, copy=not arr.flags.writeable)


def _evaluate(rings: np.ndarray, recs: list, plugins: bool = True, bounds: dict | None = None
              ) -> tuple[dict, np.ndarray]:
    """Every scheme of `recs` on one block of rings; NaN where the ring or the scheme's denominator is degenerate.

    With ``plugins=False`` only the built-ins are evaluated (the others are
    called serially by :func:`_blocked`, never from worker threads).  With a
    dict `bounds`, each scheme's rounding bound (:data:`BOUNDS`; NaN where none
    is derived) is put there under its name.  A value that is ``+-inf`` where
    the scheme is defined sets :attr:`RingStatus.OVERFLOW`.
    """
    g = RingGeometry(rings)
    k = None
    with np.errstate(all="ignore"):
        big = g._eta2.max(axis=0)  # max eta_i^2 per ring
    if not ((big > _SAFE_ETA2[0]) & (big < _SAFE_ETA2[1])).all():
        # Some ring is tiny, huge or non-finite: scale every ring exactly to [0.5, 1).
        # In the safe range the scaled and unscaled evaluations are bit-identical.
        k = _exponents(rings)
        g = RingGeometry(rings, _exponent=k)
    out: dict[str, np.ndarray] = {}
    cache: dict[str, np.ndarray] = {}
    with np.errstate(all="ignore"):
        status = g.status
        if k is not None:  # a ring whose every coordinate is subnormal has lost its digits: SCALE_RANGE
            mag = np.abs(rings).max(axis=(1, 2))
            sub = (mag > 0.0) & (mag < np.finfo(np.float64).tiny)
            if sub.any():
                status = np.where(sub, np.uint16(RingStatus.SCALE_RANGE), status).astype(np.uint16)
        for rec in recs:
            if rec.kernel is not None:
                val = rec.kernel(g, cache)
            elif not plugins:
                continue
            else:
                x = rings if k is None else np.ldexp(rings, -k[:, None, None])
                if rec.level == "ring":  # a read-only copy: the caller's array and later schemes are safe
                    val = call_scheme(rec, (x,), x.shape[0])
                else:
                    _warn_fans(rec)
                    v, f = fan_mesh(x)
                    val = call_scheme(rec, (v, f), v.shape[0], fresh=True)[:: x.shape[1] + 1]
            bnd = None
            if bounds is not None:
                fb = BOUNDS.get(rec.name) if rec.kernel is not None else None
                bnd = fb(g, cache) if fb is not None else np.full(val.shape, np.nan)
            if k is not None and rec.scale_power:  # undo the exact per-ring scaling by 2**-k
                val = np.ldexp(val, rec.scale_power * k)
                bnd = None if bnd is None else np.ldexp(bnd, rec.scale_power * k)
            mask = (status & (int(DEGENERACY) | rec.denominators)) != 0
            over = np.isinf(val) & ~mask
            if over.any():
                status = status | (over * np.uint16(RingStatus.OVERFLOW))
            out[rec.name] = np.where(mask, np.nan, val) if mask.any() else val
            if bnd is not None:
                bounds[rec.name] = np.where(mask, np.nan, bnd)
    return out, status


def _blocks(m: int):
    return range(0, m, _CHUNK)


def run_blocks(fn, tasks, n_threads: int | None) -> list:
    """``[fn(*t) for t in tasks]``, on ``n_threads`` threads (default ``min(2, cpu_count)``); order kept.

    The one thread runner of the library (rings and meshes): numpy releases the
    GIL, and a task's result never depends on the thread count.
    """
    tasks = list(tasks)
    if n_threads is None:
        n_threads = min(2, os.cpu_count() or 1)
    if n_threads <= 1 or len(tasks) <= 1:
        return [fn(*t) for t in tasks]
    with ThreadPoolExecutor(max_workers=min(n_threads, len(tasks))) as pool:
        return list(pool.map(lambda t: fn(*t), tasks))


def _blocked(rings: np.ndarray, recs: list, n_threads: int | None, bounds: dict | None = None):
    """Evaluate block by block: the built-ins on threads over blocks, the other schemes serially after them."""
    m = rings.shape[0]
    if m <= _CHUNK:
        return _evaluate(rings, recs, bounds=bounds)
    values = {r.name: np.empty(m) for r in recs}
    if bounds is not None:
        bounds.update({r.name: np.empty(m) for r in recs})
    status = np.zeros(m, dtype=np.uint16)

    def run(start: int, part: list, plugins: bool) -> None:
        stop = min(start + _CHUNK, m)
        bnd = None if bounds is None else {}
        vals, code = _evaluate(rings[start:stop], part, plugins=plugins, bounds=bnd)
        for name, val in vals.items():
            values[name][start:stop] = val
            if bnd is not None:
                bounds[name][start:stop] = bnd[name]
        status[start:stop] |= code  # the plugins' pass adds its OVERFLOW flags to the built-ins'

    run_blocks(run, [(s, recs, False) for s in _blocks(m)], n_threads)  # the built-ins, threaded
    plugins = [r for r in recs if r.kernel is None]
    for s in _blocks(m) if plugins else ():  # registered functions: serially, never from worker threads
        run(s, plugins, True)
    return values, status


def ring_curvature(rings, scheme, *, n_threads: int | None = None, return_status: bool = False,
                   return_bound: bool = False):
    """Discrete curvature of a batch of one-rings by one or several schemes.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        ``rings[m, i] = p_i - p``: the ``n >= 3`` neighbours of centre ``p`` of
        ring ``m``, relative to ``p``, in cyclic order (either orientation).
        ``rings[:, 0]`` is the paper's ``p_1``.  The fan must wind once around
        ``p``; a ring that winds twice is not detected (its defect is near
        ``-2 pi``).
    scheme : str, Scheme, or sequence of them
        A registered name (:func:`curvature.list_schemes`; the built-ins are
        :data:`curvature.SCHEMES`), ``package.module:function``, or several.
        Registered ring-level schemes get the rescaled ring (tiny and huge rings
        are scaled by an exact power of two and the values scaled back by the
        scheme's ``scale_power``); mesh-level schemes run on the fan mesh of the
        batch (:func:`fan_mesh`) and give the centres' values, with one warning
        per process: on a lone fan every neighbour is a boundary vertex, so the
        value is not the surface's (evaluate them on
        :func:`curvature.sampling.regular_patch` instead).  Built-in
        pointwise schemes:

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
        ``A' - 2B' = 0``), so G5 is ill-conditioned there.  ``phi_{n+1}`` is read as
        ``phi_n + gamma_1`` (the sum continued with ``gamma_{n+1} = gamma_1``).
        ``"G5_cyclic"`` the same with the cyclic reading ``phi_{n+1} = phi_1``
        (:attr:`RingGeometry.area_g5_cyclic`): equal to G5 where the defect is 0,
        ``O(eta^2)`` from it at regular vertices of valence >= 5, but its regular
        valence-3 limit on the sphere diverges like ``eta^-2``.  NaN where its own
        denominator is lost (``|2A - S_p| <= G5_RTOL |S_p|``; no status bit of its own).
        ``"H1"``  eq:dism, the unsigned cotangent mean curvature
        ``|sum_i (cot alpha_i + cot delta_i) e_i| / (4 S_p)``.
        ``"H1_signed"``: H1 with the sign of the mean curvature, positive on
        an outward-oriented sphere (the ring counter-clockwise about the
        outward normal).  ``"H_mixed"``: the same over the mixed area
        (Meyer et al.; libigl's cotmatrix / Voronoi mass matrix), signed.
        ``"k_min_signed"``, ``"k_max_signed"``: ``H1_signed -/+ sqrt(max(H1_signed^2 - G5, 0))``.
        ``"k_min"``, ``"k_max"``: ``H1 -/+ sqrt(H1^2 - G5)`` (remark after
        Theorem 5.2).  A negative discriminant (``G5 > H1^2``, impossible for a
        smooth surface, it comes from discretisation error) is clamped to 0, so
        both equal ``H1``.  Since ``H1 >= 0`` the pair is oriented so that the
        mean curvature is non-negative.
        ``"discriminant"``: ``H1^2 - G5`` before that clamp, so the rings
        where it bites (``< 0``) can be found.

        Integrated / auxiliary: ``"defect"`` (angular defect, radians),
        ``"area_voronoi"``, ``"area_mixed"`` (areas).
    n_threads : int, optional
        Threads over blocks of rings (numpy releases the GIL); default
        ``min(2, cpu_count)``.  Results do not depend on it.
    return_status : bool
        Also return the ``(M,)`` uint16 :class:`RingStatus` codes.
    return_bound : bool
        Also return each value's rounding bound (:data:`BOUNDS`): the absolute
        error rounding can have put in it, in the value's units; NaN where the
        value is NaN or no bound is derived (the mean and principal
        curvatures, G5, registered functions).  A value with ``|value| <=
        bound`` has no correct digit: at ``l1 = 1e-10`` G2 of a ring of
        ``z = x^2 + 0.3 xy + 2 y^2`` is exactly 0 with a bound of about 1e5,
        while a flat unit hexagon is 0 with a bound of about 1e-14.

    Returns
    -------
    values : (M,) float ndarray, or dict of str to (M,) float ndarray
        An array for a single name, a dict (in the order asked, keyed by the
        registered names) for a sequence.  Degenerate rings (see
        :func:`ring_status`) give NaN in every scheme; a ring whose scheme's
        denominator is not positive or ill-conditioned (``NONPOSITIVE_AREA``,
        ``NONPOSITIVE_MIXED_AREA``, ``G5_ILL_CONDITIONED``,
        ``AREA_ILL_CONDITIONED``) gives NaN in the schemes of that denominator
        only.  The other rings are unaffected.
    status : (M,) uint16 ndarray
        Only with ``return_status=True``.  Besides the ring's flags,
        ``OVERFLOW`` where a scheme asked for gave ``+-inf`` (beyond double
        precision) on a usable ring.
    bound : (M,) float ndarray, or dict of str to (M,) float ndarray
        Only with ``return_bound=True``, shaped like `values` (after `status`
        when both are asked).

    Raises
    ------
    ValueError
        If `rings` is not a non-empty numeric ``(M, n, 3)`` array with
        ``n >= 3``, or `n_threads` is not None or a positive integer.
    SchemeError
        (a ``ValueError``) for an unknown or unimportable scheme, or a
        registered function that raises or returns anything but ``(M,)``
        floats; one line naming the scheme and its module.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> t = np.linspace(0, 2 * np.pi, 7)[:-1]
    >>> flat = np.stack([np.cos(t), np.sin(t), 0 * t], axis=-1)[None]
    >>> float(curvature.ring_curvature(flat, "G2")[0])
    0.0
    """
    from .schemes import resolve_schemes

    recs, single = resolve_schemes(scheme)
    arr = as_rings(rings)
    bounds = {} if return_bound else None
    values, status = _blocked(arr, recs, as_n_threads(n_threads), bounds)

    def pick(d):
        return d[recs[0].name] if single else {r.name: d[r.name] for r in recs}

    result = (pick(values),) + ((status,) if return_status else ()) + ((pick(bounds),) if return_bound else ())
    return result if len(result) > 1 else result[0]


def ring_status(rings) -> np.ndarray:
    """Per-ring degeneracy codes, the mask behind the NaNs of :func:`ring_curvature`.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        As for :func:`ring_curvature`.

    Returns
    -------
    status : (M,) uint16 ndarray
        Bitwise OR of :class:`RingStatus` flags; 0 where the ring is usable.
        ``RingStatus.describe(code)`` turns a code into words.
    """
    arr = as_rings(rings)
    with np.errstate(all="ignore"):
        blocks = (arr[s : s + _CHUNK] for s in range(0, arr.shape[0], _CHUNK))
        return np.concatenate([_evaluate(b, [])[1] for b in blocks])
