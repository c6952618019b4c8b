r"""The compiled path of :mod:`curvature.rings`: every per-ring quantity and status of a batch in one call.

:class:`CompiledRings` has the per-ring attributes of :class:`curvature.rings.RingGeometry` that the kernels of
:mod:`curvature.kernels` read (``defect``, ``area``, ``module``, ``area_k3``, ``area_voronoi``, ``area_mixed``,
``area_g5``, ``area_g5_cyclic``, ``orientation``, ``mean_curvature``, ``mean_curvature_mixed``, ``status``, ...),
computed by one compiled function (:func:`_ring_sums`, numba through :mod:`curvature._jit`) instead of numpy's
corner-major arrays.  The kernels, masks and scalings of :mod:`curvature.evaluate` then run on them unchanged, so
each scheme's formula exists once; what is compiled is the shared part, the per-corner quantities (eta_i,
gamma_i, the cotangents, the Voronoi parts) and their sums over the corners (the defect, ``A(p)`` of eq:k1,
``S_p`` of eq:k2, the denominator of eq:k3, the areas, the Laplacian of eq:dism, Section 5's ``A``), and the
status tests.  It runs corner by corner over tiles of :data:`TILE` rings, as numpy runs over a block, but on rows
that stay in the first-level cache and in loops that LLVM vectorises across the rings of a tile.

The numpy code of :class:`curvature.rings.RingGeometry` is the reference; the compiled code repeats each of its
operations on the same operands with the same association, sums the corners left to right like
:func:`curvature.rings.corner_sum`, and never contracts into fused multiply-adds (no ``fastmath``).  ``+``,
``*``, ``/`` and ``sqrt`` are correctly rounded in both, and ``atan2`` is the same libm function (numpy calls it
too on CPUs without AVX-512; with AVX-512 numpy may use its own vectorised ``arctan2``, and the two paths could
then differ in the last bit of ``gamma_i``), so the values, statuses and bounds are bit-identical to numpy's:
``tests/lib/test_rings_compiled.py`` compares both paths bit for bit.

Every output and scratch array is allocated by numpy before the compiled call (the compiled code allocates
nothing), so ``tracemalloc`` sees the memory of this path too.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .rings import (
    AREA_RTOL,
    DEGENERATE_SIN,
    G5_RTOL,
    TWO_PI,
    RingQuantities,
    RingStatus,
)

__all__ = ["CompiledRings", "ROWS"]

#: The per-ring quantities the compiled loop writes, one row each of its ``(len(ROWS), M)`` output, by the
#: names of :class:`curvature.rings.RingGeometry`'s attributes.
ROWS = ("defect", "area", "module", "area_k3", "area_voronoi", "area_mixed", "area_g5", "area_g5_cyclic",
        "_laplacian_norm", "orientation", "area_voronoi_abs")
(_DEFECT, _AREA, _MODULE, _AREA_K3, _VORONOI, _MIXED, _G5, _G5_CYCLIC, _LAP_NORM, _ORIENT,
 _VORONOI_ABS) = range(len(ROWS))
_NS = len(ROWS)

_NONFINITE = int(RingStatus.NONFINITE)
_ZERO_EDGE = int(RingStatus.ZERO_EDGE)
_DEGENERATE_TRIANGLE = int(RingStatus.DEGENERATE_TRIANGLE)
_NONPOSITIVE_AREA = int(RingStatus.NONPOSITIVE_AREA)
_NONPOSITIVE_MIXED_AREA = int(RingStatus.NONPOSITIVE_MIXED_AREA)
_G5_ILL = int(RingStatus.G5_ILL_CONDITIONED)
_SCALE_RANGE = int(RingStatus.SCALE_RANGE)
_AREA_ILL = int(RingStatus.AREA_ILL_CONDITIONED)
_TINY = float(np.finfo(np.float64).tiny)

#: Rings per tile: the compiled loop runs corner by corner over a tile of rings, as numpy does over a block, but
#: on rows short enough to stay in the first-level caches, in loops simple enough to be vectorised across rings.
TILE = 64

# per-corner scratch rows of a tile, (_NW, n + 1, TILE): coordinates of e_i (row n repeats row 0), eta_i^2, eta_i,
# sin gamma_i, cos gamma_i, cos 2 phi_i
_X, _Y, _Z, _ETA2, _ETA, _SIN, _COS, _C2PHI = range(8)
_NW = 8
# per-ring scratch rows of a tile, (_NA, TILE): the current corner's quantities, the sums over the corners (from
# -0.0, so that the first term stays as it is: -0.0 + x is x), the rotation exp(2 i phi), the input tests
(_CX, _CY, _CZ, _CROSS, _DOT, _D2, _COTA, _COTB, _PART,
 _GAMMA, _AREA2, _MOD, _K3, _VOR, _VOR_ABS, _MIX, _LX, _LY, _LZ, _NX, _NY, _NZ, _G5S, _G5C,
 _RE, _IM, _MAG, _NOT_FINITE, _TINY_EDGE, _FLAT) = range(30)
_NA = 30


@jit(error_model="numpy")
def _ring_sums(rings, chunk, lo, hi, out, status, exps, w, a):  # pragma: no cover - compiled (the tests run it)
    """Per-ring quantities and :class:`RingStatus` codes of `rings` (``(M, n, 3)`` float64, any strides).

    Writes ``out`` (``(len(ROWS), M)`` float64), ``status`` (``(M,)`` uint16) and ``exps`` (``(M,)`` int64, the
    exponent ``k`` each ring was scaled by, ``2**-k``; 0 where it was not); ``w`` (``(8, n + 1, TILE)``) and
    ``a`` (``(30, TILE)``) are scratch.  Blocks of `chunk` rings from the start are scaled or not as a whole, as
    :func:`curvature.evaluate._geometry` does (every ring to ``[0.5, 1)`` by its exponent, unless each
    ``max eta_i^2`` of the block is in ``(lo, hi)``).  Each operation is RingGeometry's, in its order.
    """
    m, n, _ = rings.shape
    x_, y_, z_, eta2_, eta_, sin_, cos_, c2phi_ = w[_X], w[_Y], w[_Z], w[_ETA2], w[_ETA], w[_SIN], w[_COS], w[_C2PHI]
    cx_, cy_, cz_, cross_, dot_, d2_, cot_a_, cot_b_, part_ = (a[_CX], a[_CY], a[_CZ], a[_CROSS], a[_DOT], a[_D2],
                                                               a[_COTA], a[_COTB], a[_PART])
    gamma_, area2_, mod_, k3_ = a[_GAMMA], a[_AREA2], a[_MOD], a[_K3]
    vor_, vor_abs_, mix_ = a[_VOR], a[_VOR_ABS], a[_MIX]
    lx_, ly_, lz_, nx_, ny_, nz_ = a[_LX], a[_LY], a[_LZ], a[_NX], a[_NY], a[_NZ]
    g5s_, g5c_, re_, im_ = a[_G5S], a[_G5C], a[_RE], a[_IM]
    mag_, not_finite_, tiny_edge_, flat_ = a[_MAG], a[_NOT_FINITE], a[_TINY_EDGE], a[_FLAT]
    for start in range(0, m, chunk):
        stop = min(start + chunk, m)
        scaled = False  # does the block hold a tiny, huge or non-finite ring?
        for r in range(start, stop):  # max_i eta_i^2 in (lo, hi): every eta_i^2 < hi (no NaN), one > lo
            above = False
            for i in range(n):
                x, y, z = rings[r, i, 0], rings[r, i, 1], rings[r, i, 2]
                e2 = x * x + y * y + z * z
                if not e2 < hi:
                    scaled = True
                above = above or e2 > lo
            if scaled or not above:
                scaled = True
                break
        for r0 in range(start, stop, TILE):  # a tile of nt rings
            nt = min(TILE, stop - r0)
            # coordinates, exactly scaled by 2**-k where the chunk is scaled (k of max |coordinate| = f 2**k,
            # 0.5 <= f < 1); p_{n+1} = p_1
            for i in range(n + 1):
                for c in range(3):
                    row = w[c, i]
                    for t in range(nt):
                        row[t] = rings[r0 + t, i if i < n else 0, c]
            for t in range(nt):
                exps[r0 + t] = 0
                mag_[t] = 0.0
            if scaled:
                for t in range(nt):
                    mag = 0.0
                    for i in range(n):
                        for c in range(3):
                            v = abs(w[c, i, t])
                            if v > mag or v != v:  # numpy's max: once NaN, stays NaN
                                mag = v
                    mag_[t] = mag
                    if math.isfinite(mag):
                        k = math.frexp(mag)[1]
                        exps[r0 + t] = k
                        for i in range(n + 1):
                            for c in range(3):
                                w[c, i, t] = math.ldexp(w[c, i, t], -k)
            for q in range(_GAMMA, _G5C + 1):
                for t in range(nt):
                    a[q, t] = -0.0
            for q in (_NOT_FINITE, _TINY_EDGE, _FLAT):
                for t in range(nt):
                    a[q, t] = 0.0
            for i in range(n + 1):
                for t in range(nt):
                    e2 = x_[i, t] * x_[i, t] + y_[i, t] * y_[i, t] + z_[i, t] * z_[i, t]
                    eta2_[i, t] = e2  # eta_i^2
                    eta_[i, t] = math.sqrt(e2)
            # a ring has a non-finite coordinate iff an eta_i^2 is not finite: a NaN or inf coordinate makes its
            # sum of squares NaN or inf, and a finite ring's eta_i^2 is < hi (unscaled chunk) or <= 3 (scaled)
            for i in range(n):
                for t in range(nt):
                    not_finite_[t] += 0.0 if eta2_[i, t] < math.inf else 1.0  # the count of non-finite eta_i^2
            # the corners, triangle p_i p p_{i+1}, one at a time: its quantities, then its terms of the sums
            for i in range(n):
                for t in range(nt):  # e_i x e_{i+1}: twice the oriented area of the triangle
                    x, y, z = x_[i, t], y_[i, t], z_[i, t]
                    xn, yn, zn = x_[i + 1, t], y_[i + 1, t], z_[i + 1, t]
                    cx, cy, cz = y * zn - z * yn, z * xn - x * zn, x * yn - y * xn
                    cx_[t], cy_[t], cz_[t] = cx, cy, cz
                    cross_[t] = math.sqrt(cx * cx + cy * cy + cz * cz)  # |e_i x e_{i+1}|
                for t in range(nt):
                    x, y, z = x_[i, t], y_[i, t], z_[i, t]
                    xn, yn, zn = x_[i + 1, t], y_[i + 1, t], z_[i + 1, t]
                    dot = x * xn + y * yn + z * zn  # e_i . e_{i+1}
                    dx, dy, dz = xn - x, yn - y, zn - z
                    d2_[t] = dx * dx + dy * dy + dz * dz  # d_i^2
                    eta_eta = eta_[i, t] * eta_[i + 1, t]
                    dot_[t] = dot
                    sin_[i, t] = cross_[t] / eta_eta  # sin gamma_i
                    cos_[i, t] = dot / eta_eta  # cos gamma_i
                for t in range(nt):  # the cotangents share the denominator |e_i x e_{i+1}|
                    inv_cross = 1.0 / cross_[t]
                    dot, eta2, eta2n = dot_[t], eta2_[i, t], eta2_[i + 1, t]
                    cot_a = (eta2 - dot) * inv_cross  # at p_i
                    cot_b = (eta2n - dot) * inv_cross  # at p_{i+1}
                    cot_a_[t], cot_b_[t] = cot_a, cot_b
                    part_[t] = (eta2 * cot_b + eta2n * cot_a) * 0.125  # the circumcentric Voronoi part at p
                    k3_[t] += dot * inv_cross * d2_[t]  # cot(gamma_i) d_i^2, eq:k3
                for t in range(nt):
                    cross, part = cross_[t], part_[t]
                    area2_[t] += cross
                    vor_[t] += part
                    vor_abs_[t] += abs(part)
                    # mixed area (Meyer et al.): half the triangle if obtuse at p, a quarter if obtuse at p_i, p_{i+1}
                    quarter = (cot_a_[t] < 0.0) | (cot_b_[t] < 0.0)
                    mix_[t] += 0.5 * (0.5 * cross) if dot_[t] < 0.0 else (0.25 * (0.5 * cross) if quarter else part)
                for t in range(nt):  # the i-th term of S_p (eq:k2)
                    mod_[t] += ((eta2_[i, t] + eta2_[i + 1, t]) * cos_[i, t] * -0.5
                                   + eta_[i, t] * eta_[i + 1, t]) / sin_[i, t]
                for t in range(nt):  # cot_b_i e_i + cot_a_i e_{i+1}: the Laplacian of eq:dism
                    lx_[t] += x_[i, t] * cot_b_[t] + x_[i + 1, t] * cot_a_[t]
                    ly_[t] += y_[i, t] * cot_b_[t] + y_[i + 1, t] * cot_a_[t]
                    lz_[t] += z_[i, t] * cot_b_[t] + z_[i + 1, t] * cot_a_[t]
                for t in range(nt):  # the fan normal
                    nx_[t] += cx_[t]
                    ny_[t] += cy_[t]
                    nz_[t] += cz_[t]
                for t in range(nt):
                    tiny_edge_[t] += 1.0 if (eta2_[i, t] == 0.0) | (d2_[t] == 0.0) else 0.0
                    flat_[t] += 0.0 if cross_[t] > DEGENERATE_SIN * eta_[i, t] * eta_[i + 1, t] else 1.0
                for t in range(nt):
                    gamma_[t] += math.atan2(cross_[t], dot_[t])  # gamma_i
            # Section 5's A: cos 2 phi_i by rotations by 2 gamma_j, phi_i = gamma_1 + ... + gamma_i
            for i in range(n + 1):
                j = i if i < n else 0  # gamma_{n+1} = gamma_1
                for t in range(nt):
                    c, s = cos_[j, t], sin_[j, t]
                    c2 = (c - s) * (c + s)  # cos 2 gamma_j
                    s2 = 2.0 * s * c  # sin 2 gamma_j
                    re, im = re_[t], im_[t]
                    if i > 0:
                        c2, s2 = re * c2 - im * s2, re * s2 + im * c2
                    re_[t], im_[t] = c2, s2
                    c2phi_[i, t] = c2
            # the n terms of A (before its factor 1/4), then (step n) the cyclic reading phi_{n+1} = phi_1, whose
            # sum differs in its last term only: the first n - 1 terms plus that term with row n = row 0
            for step in range(n + 1):
                i = min(step, n - 1)
                if step == n - 1:
                    for t in range(nt):
                        g5c_[t] = g5s_[t]
                if step == n:
                    for t in range(nt):
                        c2phi_[n, t] = c2phi_[0, t]
                acc = g5s_ if step < n else g5c_
                for t in range(nt):
                    c2a, c2b = c2phi_[i, t], c2phi_[i + 1, t]
                    b = ((1.0 - c2a) * 0.5 * eta2_[i, t] + (1.0 - c2b) * 0.5 * eta2_[i + 1, t]) * cos_[i, t] * -0.25
                    acc[t] += ((1.0 - c2a * c2b) * (eta_[i, t] * eta_[i + 1, t]) * 0.5 + b) / sin_[i, t]
            # per ring: the quantities, then the status, as RingGeometry.status
            for t in range(nt):
                r = r0 + t
                area = 0.5 * area2_[t]
                s_p = 0.25 * mod_[t]
                lx, ly, lz = lx_[t], ly_[t], lz_[t]
                o = nx_[t] * lx + ny_[t] * ly + nz_[t] * lz
                out[_DEFECT, r] = TWO_PI - gamma_[t]
                out[_AREA, r] = area
                out[_MODULE, r] = s_p
                out[_AREA_K3, r] = 0.5 * area - 0.125 * k3_[t]
                out[_VORONOI, r] = vor_[t]
                out[_MIXED, r] = mix_[t]
                out[_G5, r] = 0.25 * g5s_[t]
                out[_G5_CYCLIC, r] = 0.25 * g5c_[t]
                out[_LAP_NORM, r] = math.sqrt(lx * lx + ly * ly + lz * lz)
                out[_ORIENT, r] = -1.0 if o > 0.0 else (1.0 if o < 0.0 else (-0.0 if o == 0.0 else o))  # -sign(o)
                out[_VORONOI_ABS, r] = vor_abs_[t]
            for t in range(nt):
                r = r0 + t
                s_p, area = out[_MODULE, r], out[_AREA, r]
                code = 0
                if not_finite_[t] != 0.0:
                    code = _NONFINITE
                elif tiny_edge_[t] != 0.0:  # eta_i^2 = 0 or d_i^2 = 0: a zero edge in the input, tested exactly?
                    code = _SCALE_RANGE
                    for i in range(n):
                        j = i + 1 if i + 1 < n else 0
                        if (rings[r, i, 0] == 0.0 and rings[r, i, 1] == 0.0 and rings[r, i, 2] == 0.0) or (
                                rings[r, i, 0] == rings[r, j, 0] and rings[r, i, 1] == rings[r, j, 1]
                                and rings[r, i, 2] == rings[r, j, 2]):
                            code = _ZERO_EDGE
                elif flat_[t] != 0.0:
                    code = _DEGENERATE_TRIANGLE
                else:
                    if s_p <= 0 or out[_VORONOI, r] <= 0 or out[_AREA_K3, r] <= 0:
                        code |= _NONPOSITIVE_AREA
                    if out[_MIXED, r] <= 0:
                        code |= _NONPOSITIVE_MIXED_AREA
                    if abs(2.0 * out[_G5, r] - s_p) <= G5_RTOL * abs(s_p):
                        code |= _G5_ILL
                    if s_p > 0 and (s_p >= area / AREA_RTOL or s_p <= AREA_RTOL * area):
                        code |= _AREA_ILL
                mag = mag_[t]
                if scaled and mag > 0.0 and mag < _TINY:  # every coordinate subnormal: its digits are lost
                    code = _SCALE_RANGE
                status[r] = code


class CompiledRings(RingQuantities):
    """The per-ring quantities of a batch of rings by the compiled loop: a stand-in for ``RingGeometry``.

    Parameters
    ----------
    rings : (M, n, 3) float64 ndarray
        Validated rings (:func:`curvature._validate.as_rings`).
    chunk : int
        Rings are scaled (tiny, huge or non-finite ones present) in blocks of `chunk` from the start, as
        :func:`curvature.evaluate._evaluate` scales its blocks.
    safe : (float, float)
        The range of ``max eta_i^2`` in which a ring is evaluated as it is.

    Attributes
    ----------
    defect, area, module, area_k3, area_voronoi, area_mixed, area_g5, area_g5_cyclic, orientation : (M,) ndarray
        As on :class:`curvature.rings.RingGeometry` (of the scaled rings, where scaled), bit for bit;
        ``mean_curvature``, ``mean_curvature_mixed`` and ``area_voronoi_abs`` too.
    status : (M,) uint16 ndarray
        :class:`RingStatus` codes, as ``RingGeometry.status`` with the subnormal rings' ``SCALE_RANGE``.
    exponent : (M,) int64 ndarray or None
        Ring ``m`` was evaluated scaled by ``2**-exponent[m]``; None if no ring was scaled.
    n : int
        The valence.
    """

    def __init__(self, rings: np.ndarray, chunk: int, safe: tuple[float, float]):
        rings = np.asarray(rings, dtype=np.float64)  # any strides (the mesh path gives a transposed view)
        m, n, _ = rings.shape
        self.n = n
        out = np.empty((_NS, m))
        self.status = np.empty(m, dtype=np.uint16)
        exps = np.empty(m, dtype=np.int64)
        _ring_sums(rings, chunk, float(safe[0]), float(safe[1]), out, self.status, exps,
                   np.empty((_NW, n + 1, TILE)), np.empty((_NA, TILE)))
        for name, row in zip(ROWS, out):
            setattr(self, name, row)
        self.exponent = exps if exps.any() else None
