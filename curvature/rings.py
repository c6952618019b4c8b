r"""The geometry of a batch of one-rings: the per-corner and per-ring quantities every scheme is built from.

The kernels over it are in :mod:`curvature.kernels`, their evaluation in :mod:`curvature.evaluate`.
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
from functools import cached_property

import numpy as np

from ._validate import as_rings

__all__ = [
    "RingStatus",
    "RingGeometry",
    "RingQuantities",
    "DEGENERATE_SIN",
    "AREA_RTOL",
    "DEFECT_ROUNDING",
]

TWO_PI = 2.0 * np.pi

#: A triangle ``p_i p p_{i+1}`` whose corner angle has ``sin(gamma_i)`` at or
#: below this value is treated as degenerate (collinear or zero area).
DEGENERATE_SIN = 1e-12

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


def corner_sum(a: np.ndarray) -> np.ndarray:
    """Sum of a corner-major ``(n, ...)`` array over its corners, left to right.

    A fixed order, so that a ring's value does not depend on the batch it comes
    in: ``ndarray.sum(axis=0)`` switches to pairwise summation when the batch
    holds a single ring (the reduced axis is then contiguous).
    """
    s = a[0].copy()
    for row in a[1:]:
        s += row
    return s


class RingQuantities:
    """The per-ring quantities the scheme kernels are written in, and those derived from them, (M,) each.

    Subclasses provide ``defect``, ``area``, ``module``, ``area_k3``, ``area_voronoi``, ``area_mixed``,
    ``area_g5``, ``area_g5_cyclic``, ``orientation``, ``_laplacian_norm``, ``area_voronoi_abs``, ``status``
    and ``n`` (the valence): :class:`RingGeometry` from its corners with numpy (the reference), and
    :class:`curvature._rings_jit.CompiledRings` by one compiled loop (the same values, bit for bit).  The
    kernels of :mod:`curvature.kernels` read only these, so each scheme's formula is written once.
    """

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


class RingGeometry(RingQuantities):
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
        self.n = n  # the valence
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
    gamma = property(lambda self: self._gamma.T,
                     doc="Corner angle ``gamma_i = atan2(|e_i x e_{i+1}|, e_i . e_{i+1})``, (M, n).")
    sin_gamma = property(lambda self: self._sin_gamma.T, doc="``sin(gamma_i)``, (M, n).")
    cos_gamma = property(lambda self: self._cos_gamma.T, doc="``cos(gamma_i)``, (M, n).")
    cot_p = property(lambda self: self._cot_p.T, doc="Cotangent of the angle at ``p`` (``gamma_i``), (M, n).")
    cot_a = property(lambda self: self._cot_a.T,
                     doc="Cotangent of the angle at ``p_i`` of triangle ``i`` (opposite edge ``p p_{i+1}``), (M, n).")
    cot_b = property(lambda self: self._cot_b.T,
                     doc="Cotangent of the angle at ``p_{i+1}`` of triangle ``i`` (opposite edge ``p p_i``), (M, n).")
    voronoi_part = property(lambda self: self._voronoi_part.T,
                            doc="Circumcentric Voronoi part of triangle ``i`` at ``p`` (signed), (M, n).")

    @cached_property
    def edge_weight(self):
        """Cotangent weight ``cot alpha_i + cot delta_i`` of edge ``p p_i``, (M, n)."""
        return (self._cot_b + np.roll(self._cot_a, 1, axis=0)).T

    # --- ring quantities, (M,) ----------------------------------------------
    @cached_property
    def defect(self):
        """Angular defect ``2 pi - sum_i gamma_i`` (integrated Gaussian curvature), (M,)."""
        return TWO_PI - corner_sum(self._gamma)

    @cached_property
    def area(self):
        """``A(p)``: total area of the ``n`` triangles, (M,)."""
        return 0.5 * corner_sum(self._cross_norm)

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
        return 0.25 * corner_sum(t)

    @cached_property
    def area_k3(self):
        """Denominator of eq:k3, ``sum area / 2 - sum cot(gamma_i) d_i^2 / 8``, (M,)."""
        return 0.5 * self.area - 0.125 * corner_sum(self._cot_p * self._d2)

    @cached_property
    def area_voronoi(self):
        """Circumcentric Voronoi area ``sum_i (cot a_i + cot d_i) eta_i^2 / 8``, (M,)."""
        return corner_sum(self._voronoi_part)

    @cached_property
    def area_voronoi_abs(self):
        """``sum_i |voronoi part_i|``: the condition scale of :attr:`area_voronoi`'s sum (rounding bounds), (M,)."""
        return corner_sum(np.abs(self._voronoi_part))

    @cached_property
    def area_mixed(self):
        """Mixed Voronoi area of Meyer et al. 2003 (obtuse triangles: area/2 or area/4), (M,)."""
        tri = 0.5 * self._cross_norm
        part = self._voronoi_part.copy()
        # obtuse at p_i or p_{i+1} (cot < 0 there): a quarter of the triangle ...
        np.multiply(0.25, tri, out=part, where=(self._cot_a < 0.0) | (self._cot_b < 0.0))
        # ... obtuse at p: half of it.
        np.multiply(0.5, tri, out=part, where=self._dot < 0.0)
        return corner_sum(part)

    @cached_property
    def _laplacian(self):
        """``sum_i (cot_b_i e_i + cot_a_i e_{i+1})``, coordinate-major, (3, M)."""
        t = self._cur * self._cot_b
        t += self._nxt * self._cot_a
        return corner_sum(t.transpose(1, 0, 2))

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
        nrm = corner_sum(self._cross.transpose(1, 0, 2))  # (3, M)
        v = self._laplacian
        return -np.sign(nrm[0] * v[0] + nrm[1] * v[1] + nrm[2] * v[2])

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
        return 0.25 * corner_sum(t)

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
