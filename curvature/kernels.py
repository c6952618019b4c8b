"""The built-in schemes: each one's kernel beside its metadata row.

A kernel is ``kernel(g, cache) -> (M,)`` over the per-ring quantities ``g`` of a block of rings
(:class:`curvature.rings.RingQuantities`: a :class:`curvature.rings.RingGeometry`, the numpy reference, or a
:class:`curvature._rings_jit.CompiledRings`, the compiled path, bit-identical); ``cache`` holds what the kernels
of the same block already computed (G5, used by the principal curvatures and the discriminant).
:data:`BUILTINS` is the one list of the built-ins, in display order: :mod:`curvature.evaluate` registers every
row (:class:`curvature.Scheme`, ``builtin=True``) and the registry (:mod:`curvature.schemes`) is the source of
truth from then on; nothing else lists built-in names.

The kernels and the rounding bounds read only per-ring ``(M,)`` quantities (``g.defect``, ``g.module``,
``g.area_voronoi_abs``, ...), so each scheme is one line over them, whichever path computed them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .rings import DEFECT_ROUNDING, G5_RTOL, RingQuantities, RingStatus

__all__ = ["Builtin", "BUILTINS"]

PAPER = "Xu & Xu, Discrete Schemes for Gaussian Curvature and Their Convergence"
MEYER = "Meyer, Desbrun, Schroeder, Barr 2003, Discrete differential-geometry operators"
#: The denominators a scheme's value is NaN without (:attr:`curvature.Scheme.denominators`).
VOR = int(RingStatus.NONPOSITIVE_AREA | RingStatus.AREA_ILL_CONDITIONED)  # S_p <= 0, or far from the ring's area
MIXED = int(RingStatus.NONPOSITIVE_MIXED_AREA)
G5_DEN = int(RingStatus.G5_ILL_CONDITIONED)


@dataclass(frozen=True)
class Builtin:
    """One built-in scheme: its kernel and the metadata of its :class:`curvature.Scheme` record.

    Attributes
    ----------
    name, estimates, signed, start_dependent, label, latex, reference, denominators, default
        As on :class:`curvature.Scheme`.
    kernel : callable
        ``kernel(g: RingQuantities, cache: dict) -> (M,) float ndarray``.
    scale_power : int or None
        As on :class:`curvature.Scheme`; None: the default of `estimates` (-2 for K, -1 otherwise).
    bound : callable or None
        ``bound(g, cache) -> (M,)``: the value's rounding bound (absolute, in its units; the
        ``return_bound=True`` of :func:`curvature.ring_curvature`), where one is derived.
    """

    name: str
    kernel: Callable
    estimates: str | None
    label: str
    latex: str
    reference: str
    signed: bool = True
    scale_power: int | None = None
    start_dependent: bool = False
    denominators: int = 0
    default: bool = False
    bound: Callable | None = None


def _g5(g: RingQuantities, c: dict):  # Section 5
    if "G5" not in c:
        s_p, a, h = g.module, g.area_g5, g.mean_curvature
        c["G5"] = (g.defect - 2.0 * (s_p - a) * h * h) / (2.0 * a - s_p)
    return c["G5"]


def _g5_cyclic(g: RingQuantities, c: dict):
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


def _quotient_bound(kernel: Callable, numer: float, denom: Callable, conditioned: bool = True) -> Callable:
    """Rounding bound of ``numer * defect / denom``: the defect's ``DEFECT_ROUNDING`` over the denominator, plus the
    denominator's own rounding (``(n + 4) eps`` times its condition ``sum_i |part_i| / |denom|``; 1 if not
    `conditioned`) times the value.  The defect is exact to :data:`DEFECT_ROUNDING` radians, so ``defect / D`` to
    ``DEFECT_ROUNDING / |D|`` plus the rounding of ``D``."""

    def bound(g: RingQuantities, c: dict) -> np.ndarray:
        d = denom(g)
        cond = g.area_voronoi_abs / np.abs(d) if conditioned else 1.0
        return numer * DEFECT_ROUNDING / np.abs(d) + (g.n + 4) * np.finfo(np.float64).eps * cond * np.abs(kernel(g, c))

    return bound


def _g1(g, c):
    return 3.0 * g.defect / g.area  # eq:k1


def _g2(g, c):
    return g.defect / g.module  # eq:k2


def _g3(g, c):
    return g.defect / g.area_k3  # eq:k3


def _g4(g, c):
    return g.defect / g.area_voronoi  # remark after Theorem 4.1, pure circumcentric Voronoi area


def _g4_mixed(g, c):
    return g.defect / g.area_mixed  # Meyer et al. 2003 mixed area


_SIGNED_PAIR = f"{PAPER}, remark after Theorem 5.2"
#: The built-ins, in display order (``curvature.SCHEMES``).  ``default=True``: evaluated when no scheme is named
#: (the paper's schemes, G4_mixed, libigl's K, and H1_signed, the paper's H1 with the sign a libigl or trimesh user
#: expects).  G5_cyclic, the cyclic reading of G5's phi_{n+1} (README, "G5's convention"), is not a default.
BUILTINS: tuple[Builtin, ...] = (
    Builtin("G1", _g1, "K", "G1 (eq:k1)", r"K^{(1)}", f"{PAPER}, eq:k1", default=True,
            bound=_quotient_bound(_g1, 3.0, lambda g: g.area, conditioned=False)),
    Builtin("G2", _g2, "K", "G2 (eq:k2, module S_p)", r"K^{(2)}", f"{PAPER}, eq:k2; Borrelli et al. 2003",
            denominators=VOR, default=True, bound=_quotient_bound(_g2, 1.0, lambda g: g.module)),
    Builtin("G3", _g3, "K", "G3 (eq:k3)", r"K^{(3)}", f"{PAPER}, eq:k3", denominators=VOR, default=True,
            bound=_quotient_bound(_g3, 1.0, lambda g: g.area_k3)),
    Builtin("G4", _g4, "K", "G4 (circumcentric Voronoi)", r"K^{(4)}", f"{PAPER}, remark after Theorem 4.1",
            denominators=VOR, default=True, bound=_quotient_bound(_g4, 1.0, lambda g: g.area_voronoi)),
    Builtin("G4_mixed", _g4_mixed, "K", "G4_mixed (mixed Voronoi)", r"K^{(4m)}", MEYER, denominators=MIXED,
            default=True, bound=_quotient_bound(_g4_mixed, 1.0, lambda g: g.area_mixed)),
    Builtin("G5", _g5, "K", "G5 (Section 5)", r"K^{(5)}", f"{PAPER}, Section 5", start_dependent=True,
            denominators=VOR | G5_DEN, default=True),
    Builtin("H1", lambda g, c: g.mean_curvature, "H", "H1 (eq:dism, unsigned)", r"H^{(1)}", f"{PAPER}, eq:dism",
            signed=False, denominators=VOR, default=True),
    Builtin("k_min", lambda g, c: _principal(g.mean_curvature, _g5(g, c), -1.0), "k_min", "k_min (H1, G5)",
            r"k_{\min}", _SIGNED_PAIR, signed=False, start_dependent=True, denominators=VOR | G5_DEN),
    Builtin("k_max", lambda g, c: _principal(g.mean_curvature, _g5(g, c), +1.0), "k_max", "k_max (H1, G5)",
            r"k_{\max}", _SIGNED_PAIR, signed=False, start_dependent=True, denominators=VOR | G5_DEN),
    Builtin("H1_signed", lambda g, c: g.orientation * g.mean_curvature, "H", "H1 signed", r"H^{(1)}_{\pm}",
            f"{PAPER}, eq:dism, with the sign", denominators=VOR, default=True),
    Builtin("H_mixed", lambda g, c: g.mean_curvature_mixed, "H", "H_mixed (Meyer et al., signed)", r"H^{(m)}", MEYER,
            denominators=MIXED),
    Builtin("k_min_signed", lambda g, c: _principal(g.orientation * g.mean_curvature, _g5(g, c), -1.0), "k_min",
            "k_min signed (H1_signed, G5)", r"k_{\min,\pm}", f"{_SIGNED_PAIR}, signed", start_dependent=True,
            denominators=VOR | G5_DEN),
    Builtin("k_max_signed", lambda g, c: _principal(g.orientation * g.mean_curvature, _g5(g, c), +1.0), "k_max",
            "k_max signed (H1_signed, G5)", r"k_{\max,\pm}", f"{_SIGNED_PAIR}, signed", start_dependent=True,
            denominators=VOR | G5_DEN),
    Builtin("G5_cyclic", _g5_cyclic, "K", "G5 cyclic (Section 5, phi_{n+1} = phi_1)", r"K^{(5c)}",
            f"{PAPER}, Section 5, read with phi_(n+1) = phi_1", start_dependent=True, denominators=VOR),
    # auxiliary quantities (estimates=None): compared with no truth.  `signed=False`: plotted with a sequential
    # colour map (the areas; the discriminant, whose sign is what is looked at), unless the values change sign.
    Builtin("discriminant", lambda g, c: g.mean_curvature**2 - _g5(g, c), None, "H1^2 - G5 (before the clamp)",
            r"H_1^2 - K^{(5)}", PAPER, signed=False, scale_power=-2, start_dependent=True, denominators=VOR | G5_DEN),
    Builtin("defect", lambda g, c: g.defect, None, "angular defect (integrated, radians)", r"2\pi - \sum\gamma_i",
            PAPER, scale_power=0, bound=lambda g, c: np.full(g.defect.shape, DEFECT_ROUNDING)),
    Builtin("area_voronoi", lambda g, c: g.area_voronoi, None, "circumcentric Voronoi area S_p", r"S_p", PAPER,
            signed=False, scale_power=2),
    Builtin("area_mixed", lambda g, c: g.area_mixed, None, "mixed Voronoi area", r"A_{\mathrm{mixed}}", PAPER,
            signed=False, scale_power=2),
)
