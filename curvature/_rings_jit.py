r"""The compiled path of :mod:`curvature.rings`: every per-ring quantity and status of a batch in one loop.

:class:`CompiledRings` has the per-ring attributes of :class:`curvature.rings.RingGeometry` that the kernels of
:mod:`curvature.kernels` read (``defect``, ``area``, ``module``, ``area_k3``, ``area_voronoi``, ``area_mixed``,
``area_g5``, ``area_g5_cyclic``, ``orientation``, ``mean_curvature``, ``mean_curvature_mixed``, ``status``, ...),
computed by one compiled loop over the rings (:func:`_ring_sums`, numba through :mod:`curvature._jit`) instead of
numpy's corner-major arrays.  The kernels, masks and scalings of :mod:`curvature.evaluate` then run on them
unchanged, so each scheme's formula exists once.

The numpy code of :class:`curvature.rings.RingGeometry` is the reference; the loop repeats each of its
operations in the same order (same operands, the same association, corners summed left to right like
:func:`curvature.rings.corner_sum`, no ``fastmath`` so no contraction into fused multiply-adds), and ``+``,
``*``, ``/`` and ``sqrt`` are correctly rounded in both while ``atan2`` is the same libm function, so the values
are bit-identical to numpy's (the tests compare both paths bit for bit, ``tests/lib/test_rings_compiled.py``).

Every output is allocated by numpy before the compiled call (the compiled code allocates nothing), so
``tracemalloc`` sees the memory of this path too.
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

# scratch rows, (_NSCRATCH, n + 1): coordinates of e_i (wrapped), eta_i^2, eta_i, cos gamma_i, sin gamma_i,
# cos 2 phi_i (the paper's sum), cos 2 phi_i (cyclic reading)
_X, _Y, _Z, _ETA2, _ETA, _COS, _SIN, _C2PHI, _C2CYC = range(9)
_NSCRATCH = 9


@jit(error_model="numpy")
def _ring_sums(rings, chunk, lo, hi, out, status, exps, w):  # pragma: no cover - compiled (the tests run it)
    """Per-ring quantities and :class:`RingStatus` codes of `rings` (``(M, n, 3)`` float64, C order).

    Writes ``out`` (``(len(ROWS), M)`` float64), ``status`` (``(M,)`` uint16) and ``exps`` (``(M,)`` int64, the
    exponent ``k`` each ring was scaled by, ``2**-k``; 0 where it was not); ``w`` is scratch, ``(9, n + 1)``.
    Blocks of `chunk` rings from the start are scaled or not as a whole, as :func:`curvature.evaluate._evaluate`
    does (every ring to ``[0.5, 1)`` by its exponent, unless each ``max eta_i^2`` of the block is in ``(lo, hi)``).
    """
    m, n, _ = rings.shape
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
        for r in range(start, stop):
            # --- coordinates (exactly scaled by 2**-k), the input tests --------------------------------------
            k = 0
            mag = 0.0
            if scaled:  # max |coordinate| (NaN if one is NaN, as numpy's max) = f 2**k, 0.5 <= f < 1
                for i in range(n):
                    for c in range(3):
                        a = abs(rings[r, i, c])
                        if a > mag or a != a:  # once NaN, stays NaN
                            mag = a
                if math.isfinite(mag):
                    k = math.frexp(mag)[1]
            exps[r] = k
            finite = True
            zero = False  # a zero edge in the input, tested exactly: p_i = p or p_{i+1} = p_i
            for i in range(n):
                j = (i + 1) % n
                x, y, z = rings[r, i, 0], rings[r, i, 1], rings[r, i, 2]
                if x == 0.0 and y == 0.0 and z == 0.0:
                    zero = True
                if x == rings[r, j, 0] and y == rings[r, j, 1] and z == rings[r, j, 2]:
                    zero = True
                w[_X, i] = math.ldexp(x, -k) if k != 0 else x
                w[_Y, i] = math.ldexp(y, -k) if k != 0 else y
                w[_Z, i] = math.ldexp(z, -k) if k != 0 else z
                finite = finite and math.isfinite(w[_X, i]) and math.isfinite(w[_Y, i]) and math.isfinite(w[_Z, i])
            w[_X, n], w[_Y, n], w[_Z, n] = w[_X, 0], w[_Y, 0], w[_Z, 0]  # p_{n+1} = p_1
            for i in range(n + 1):
                w[_ETA2, i] = w[_X, i] * w[_X, i] + w[_Y, i] * w[_Y, i] + w[_Z, i] * w[_Z, i]
                w[_ETA, i] = math.sqrt(w[_ETA2, i])
            # --- the corners i = triangle p_i p p_{i+1}: sums from -0.0, so that the first term stays as it is
            tiny = False  # eta_i^2 = 0 or d_i^2 = 0
            flat = False  # sin(gamma_i) <= DEGENERATE_SIN
            gamma_sum = area2 = module = k3 = voronoi = mixed = voronoi_abs = -0.0
            lx = ly = lz = nx = ny = nz = -0.0
            for i in range(n):
                x, y, z = w[_X, i], w[_Y, i], w[_Z, i]
                xn, yn, zn = w[_X, i + 1], w[_Y, i + 1], w[_Z, i + 1]
                eta2, eta2n = w[_ETA2, i], w[_ETA2, i + 1]
                eta_eta = w[_ETA, i] * w[_ETA, i + 1]
                cx = y * zn - z * yn  # e_i x e_{i+1}: twice the oriented area of the triangle
                cy = z * xn - x * zn
                cz = x * yn - y * xn
                cross = math.sqrt(cx * cx + cy * cy + cz * cz)  # |e_i x e_{i+1}|
                dot = x * xn + y * yn + z * zn  # e_i . e_{i+1}
                dx, dy, dz = xn - x, yn - y, zn - z
                d2 = dx * dx + dy * dy + dz * dz  # d_i^2
                if eta2 == 0.0 or d2 == 0.0:
                    tiny = True
                if not cross > DEGENERATE_SIN * eta_eta:
                    flat = True
                sin = cross / eta_eta
                cos = dot / eta_eta
                w[_SIN, i], w[_COS, i] = sin, cos
                inv_cross = 1.0 / cross  # the three cotangents' common denominator
                cot_p = dot * inv_cross  # at p (gamma_i)
                cot_a = (eta2 - dot) * inv_cross  # at p_i
                cot_b = (eta2n - dot) * inv_cross  # at p_{i+1}
                part = (eta2 * cot_b + eta2n * cot_a) * 0.125  # the triangle's circumcentric Voronoi part at p
                gamma_sum += math.atan2(cross, dot)  # gamma_i
                area2 += cross
                module += ((eta2 + eta2n) * cos * -0.5 + eta_eta) / sin  # the i-th term of S_p (eq:k2)
                k3 += cot_p * d2  # eq:k3
                voronoi += part
                voronoi_abs += abs(part)
                if dot < 0.0:  # mixed area (Meyer et al.): obtuse at p, half the triangle ...
                    mixed += 0.5 * (0.5 * cross)
                elif cot_a < 0.0 or cot_b < 0.0:  # ... obtuse at p_i or p_{i+1}: a quarter of it
                    mixed += 0.25 * (0.5 * cross)
                else:
                    mixed += part
                lx += x * cot_b + xn * cot_a  # cot_b_i e_i + cot_a_i e_{i+1}: the cotangent Laplacian (eq:dism)
                ly += y * cot_b + yn * cot_a
                lz += z * cot_b + zn * cot_a
                nx += cx  # the fan normal
                ny += cy
                nz += cz
            area = 0.5 * area2
            s_p = 0.25 * module
            area_k3 = 0.5 * area - 0.125 * k3
            # --- Section 5's A: cos 2 phi_i by rotations, phi_i = gamma_1 + ... + gamma_i -----------------------
            re = im = 0.0
            for i in range(n + 1):
                j = i % n  # gamma_{n+1} = gamma_1
                c, s = w[_COS, j], w[_SIN, j]
                c2 = (c - s) * (c + s)  # cos 2 gamma_j
                s2 = 2.0 * s * c  # sin 2 gamma_j
                if i == 0:
                    re, im = c2, s2
                else:
                    re, im = re * c2 - im * s2, re * s2 + im * c2
                w[_C2PHI, i] = re
                w[_C2CYC, i] = re
            w[_C2CYC, n] = w[_C2CYC, 0]  # the cyclic reading phi_{n+1} = phi_1
            for row in (_C2PHI, _C2CYC):
                t_sum = -0.0
                for i in range(n):
                    c2a, c2b = w[row, i], w[row, i + 1]
                    sa = (1.0 - c2a) * 0.5 * w[_ETA2, i]  # eta_i^2 sin^2 phi_i
                    sb = (1.0 - c2b) * 0.5 * w[_ETA2, i + 1]
                    b = (sa + sb) * w[_COS, i] * -0.25
                    t_sum += ((1.0 - c2a * c2b) * (w[_ETA, i] * w[_ETA, i + 1]) * 0.5 + b) / w[_SIN, i]
                out[_G5 if row == _C2PHI else _G5_CYCLIC, r] = 0.25 * t_sum
            lap_norm = math.sqrt(lx * lx + ly * ly + lz * lz)
            o = nx * lx + ny * ly + nz * lz
            out[_DEFECT, r] = TWO_PI - gamma_sum
            out[_AREA, r] = area
            out[_MODULE, r] = s_p
            out[_AREA_K3, r] = area_k3
            out[_VORONOI, r] = voronoi
            out[_MIXED, r] = mixed
            out[_LAP_NORM, r] = lap_norm
            out[_ORIENT, r] = -1.0 if o > 0.0 else (1.0 if o < 0.0 else (-0.0 if o == 0.0 else o))  # -sign
            out[_VORONOI_ABS, r] = voronoi_abs
            # --- the status, as RingGeometry.status ----------------------------------------------------------
            code = 0
            if not finite:
                code = _NONFINITE
            elif tiny:
                code = _ZERO_EDGE if zero else _SCALE_RANGE
            elif flat:
                code = _DEGENERATE_TRIANGLE
            else:
                if s_p <= 0 or voronoi <= 0 or area_k3 <= 0:
                    code |= _NONPOSITIVE_AREA
                if mixed <= 0:
                    code |= _NONPOSITIVE_MIXED_AREA
                if abs(2.0 * out[_G5, r] - s_p) <= G5_RTOL * abs(s_p):
                    code |= _G5_ILL
                if s_p > 0 and (s_p >= area / AREA_RTOL or s_p <= AREA_RTOL * area):
                    code |= _AREA_ILL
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
        rings = np.ascontiguousarray(rings, dtype=np.float64)
        m, n, _ = rings.shape
        self.n = n
        out = np.empty((_NS, m))
        self.status = np.empty(m, dtype=np.uint16)
        exps = np.empty(m, dtype=np.int64)
        _ring_sums(rings, chunk, float(safe[0]), float(safe[1]), out, self.status, exps,
                   np.empty((_NSCRATCH, n + 1)))
        for name, row in zip(ROWS, out):
            setattr(self, name, row)
        self.exponent = exps if exps.any() else None
