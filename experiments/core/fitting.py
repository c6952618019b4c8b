"""Convergence of error against mesh size: the power-law fit and the one convergence verdict.

:func:`fit_power_law` fits ``err ~ C eta^p`` over the finest levels; :func:`fit_rows` (one row per
scheme: order, constant, ``converges = order >= min_order``) and :func:`classify_convergence`
(Table 1's wording) both decide convergence from that fit.  Also the table helpers shared by
Table 1 and Table 2 (scale factors, paper cells, scheme checks, bootstrap intervals).

**Exact to rounding.**  A level whose error is at most :func:`rounding_floor` of the truth's magnitude,
``sqrt(eps) |truth| = 2^-26 |truth|`` by default (:data:`EXACT_REL`), is at rounding level: it is never
fitted.  A sequence whose every level is at rounding level is **exact**: ``exact = converges = True``
and ``order = NaN`` (never a negative order or a ratio printed as 0.00; figures clip such points
to the floor and mark them).  Why ``sqrt(eps)``: a scheme that is exact in real arithmetic returns
``truth (1 + delta)`` with ``|delta|`` a modest multiple of ``eps`` times the cancellation of its
formula; the worst cancellation in our protocols is a second difference of coordinates at the finest
level of Table 1 (``l1 = 2^-12``), a loss of ``1/l1^2 = 2^24``, so ``|delta| <= c eps 2^24`` with
``c ~ 1..4``, below ``eps 2^26 = sqrt(eps)``.  A scheme that converges with order ``p`` has errors far
above it at every level we run (the smallest are ~1e-6 |truth|, Table 2 at N = 10^6).  A scheme
computed in single precision (MeshLab) needs ``rel = 1e-6`` (8 float32 eps; the leaderboard's
``fit.rounding_floor``).  :func:`sign_hint` flags a signed quantity whose error is near ``2 |truth|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import curvature

__all__ = ["PowerFit", "fit_power_law", "converges", "fit_rows"]


@dataclass(frozen=True)
class PowerFit:
    """``err ~ constant * eta**order`` fitted by least squares in log-log.

    ``residual`` is the RMS of the log10 residuals (0 for an exact power law);
    ``n_points`` the number of levels used.
    """

    order: float
    constant: float
    residual: float
    n_points: int


def fit_power_law(eta, err, n_finest: int | None = None) -> PowerFit:
    """Fit ``err ~ C eta^p`` over the `n_finest` smallest `eta` (all if None).

    Parameters
    ----------
    eta, err : (L,) float array_like
        Mesh sizes and errors; non-finite or non-positive pairs are dropped.
    n_finest : int, optional
        Use only this many of the smallest-eta levels.

    Returns
    -------
    PowerFit
        NaN fields if fewer than two usable points remain.
    """
    eta = np.asarray(eta, dtype=float)
    err = np.asarray(err, dtype=float)
    ok = np.isfinite(eta) & np.isfinite(err) & (eta > 0) & (err > 0)
    eta, err = eta[ok], err[ok]
    order = np.argsort(eta)
    eta, err = eta[order], err[order]
    if n_finest is not None:
        eta, err = eta[:n_finest], err[:n_finest]
    if eta.size < 2:
        return PowerFit(np.nan, np.nan, np.nan, int(eta.size))
    x, y = np.log10(eta), np.log10(err)
    p, c = np.polyfit(x, y, 1)
    res = float(np.sqrt(np.mean((y - (p * x + c)) ** 2)))
    return PowerFit(float(p), float(10.0**c), res, int(eta.size))


def converges(order: float, min_order: float) -> bool:
    """The convergence verdict of every experiment: the fitted order is finite and ``>= min_order``."""
    return bool(np.isfinite(order) and order >= min_order)


__all__ += ["EXACT_REL", "rounding_floor", "at_rounding", "exact_text", "sign_hint"]

#: Relative error at or below which a value is "exact to rounding": sqrt(double eps) = 2^-26 (module docstring).
EXACT_REL = float(np.sqrt(np.finfo(np.float64).eps))


def rounding_floor(truth_scale, rel: float | None = None):
    """The error at or below which a level is at rounding level: ``rel * |truth_scale|``.

    Parameters
    ----------
    truth_scale : float or (L,) float array_like
        Mean ``|truth|`` of the values the error is averaged over (1 on the unit sphere).
    rel : float, optional
        Relative floor; default :data:`EXACT_REL` (``sqrt(eps)`` of float64, see the module docstring).
    """
    rel = EXACT_REL if rel is None else float(rel)
    return rel * np.abs(np.asarray(truth_scale, dtype=float))


def at_rounding(err, truth_scale=1.0, rel: float | None = None) -> np.ndarray:
    """Boolean mask, same shape as `err`: finite errors at or below :func:`rounding_floor` (NaN: False)."""
    err = np.asarray(err, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.isfinite(err) & (err <= rounding_floor(truth_scale, rel))


def exact_text(rel: float | None = None, quantity: str = "truth") -> str:
    """The one wording of the exact verdict: ``"exact to rounding (error <= 1.5e-08 |truth|)"``."""
    return f"exact to rounding (error <= {EXACT_REL if rel is None else rel:.1e} |{quantity}|)"


def orientation_signed(scheme) -> bool:
    """Whether a scheme's sign follows the surface's orientation convention: a signed ``H``, ``k_min`` or ``k_max``.

    The one rule behind :func:`sign_hint`'s ``signed`` argument.  ``K`` is registered ``signed=True`` too, but its
    sign does not depend on the orientation convention, so an error near ``2 |K|`` is no hint of a flipped sign.
    """
    rec = curvature.get_scheme(scheme)
    return bool(rec.signed) and rec.estimates in ("H", "k_min", "k_max")


def sign_hint(err: float, truth_scale: float, signed: bool, tol: float = 0.15) -> str | None:
    """One line suggesting a flipped sign convention, or None.

    A signed quantity (``signed``: :func:`orientation_signed` of the scheme) compared with a truth of magnitude
    `truth_scale` whose error is within
    ``tol`` (relative) of ``2 |truth|`` is what ``-truth`` gives: the scheme's sign convention may be the
    opposite of the library's (``H > 0`` on an outward-oriented sphere).
    """
    if not signed or not (np.isfinite(err) and np.isfinite(truth_scale) and truth_scale > 0):
        return None
    r = float(err) / (2.0 * float(truth_scale))
    if abs(r - 1.0) > tol:
        return None
    return (f"error {err:.3g} = {r:.2f} x 2|truth|: the sign convention may be flipped "
            "(the library's H is positive on an outward-oriented sphere)")


def _fit_above_floor(eta, err, n_finest, min_order, truth_scale, rel):
    """(fit over the levels above the rounding floor, exact, mask of the levels at the floor)."""
    eta = np.asarray(eta, dtype=float)
    err = np.asarray(err, dtype=float)
    if truth_scale is None:
        floor = np.zeros(err.shape, dtype=bool)
    else:
        floor = at_rounding(err, np.broadcast_to(np.asarray(truth_scale, dtype=float), err.shape), rel)
    finite = np.isfinite(err)
    exact = bool(finite.any() and floor[finite].all())
    keep = ~floor
    fit = fit_power_law(eta[keep], err[keep], n_finest) if not exact else PowerFit(np.nan, np.nan, np.nan, 0)
    return fit, exact, floor


# --- convergence verdicts, calibration, paper-style formatting -------------------

__all__ += ["Convergence", "classify_convergence", "log_scale_factor", "format_paper_cell"]


@dataclass(frozen=True)
class Convergence:
    """Verdict on one error sequence ``err(eta)``.

    ``converges``: the fitted order over the finest levels is at least
    ``min_order``, or ``exact``.  ``order``, ``constant``, ``residual``, ``n_points``: the
    :class:`PowerFit` over those levels above the rounding floor (NaN when ``exact``: every
    level at rounding level, module docstring).  ``limit``:
    the error at the finest level (the estimate of ``eps_inf`` when it does not
    converge; 0 is not claimed when it does).  ``limit_change``: relative change
    of the error between the two finest levels (small for a settled limit).
    """

    converges: bool
    order: float
    constant: float
    residual: float
    n_points: int
    limit: float
    limit_change: float
    exact: bool = False


def classify_convergence(eta, err, n_finest: int = 4, min_order: float = 0.5, truth_scale=None,
                         rel: float | None = None) -> Convergence:
    """Fit ``err ~ C eta^p`` over the `n_finest` smallest ``eta`` and decide convergence.

    Parameters
    ----------
    eta, err : (L,) float array_like
        Mesh size and error per level (any order).
    n_finest : int
        Levels used by the fit (at least 2).
    min_order : float
        ``p >= min_order`` counts as convergent; a bounded, non-vanishing
        error has ``p ~ 0``.
    truth_scale : float or (L,) float array_like, optional
        Mean ``|truth|`` per level; with it, levels at :func:`rounding_floor` are not fitted and a
        sequence at rounding level everywhere is ``exact``.  None: no floor (every level fitted).
    rel : float, optional
        The relative floor (default :data:`EXACT_REL`).
    """
    if n_finest < 2:
        raise ValueError(f"n_finest: need at least 2 levels for a fit, got {n_finest}")
    eta = np.asarray(eta, dtype=float)
    err = np.asarray(err, dtype=float)
    fit, exact, _ = _fit_above_floor(eta, err, n_finest, min_order, truth_scale, rel)
    idx = np.argsort(eta)
    e_sorted = err[idx]
    limit = float(e_sorted[0]) if e_sorted.size else np.nan
    change = (
        float(abs(e_sorted[0] - e_sorted[1]) / abs(e_sorted[1])) if e_sorted.size > 1 and e_sorted[1] != 0 else np.nan
    )
    if exact:
        change = np.nan  # a ratio of two rounding errors says nothing
    return Convergence(exact or converges(fit.order, min_order), fit.order, fit.constant, fit.residual, fit.n_points,
                       limit, change, exact)


def log_scale_factor(ours, reference) -> tuple[float, float]:
    """The factor ``s`` minimising ``sum (log(s * ours) - log(reference))^2``.

    Returns ``(s, rms)``: the geometric mean of ``reference / ours`` and the RMS of
    the remaining log10 ratios.  Non-positive or non-finite pairs are ignored.
    """
    ours = np.asarray(ours, dtype=float)
    ref = np.asarray(reference, dtype=float)
    ok = np.isfinite(ours) & np.isfinite(ref) & (ours > 0) & (ref > 0)
    if not ok.any():
        return float("nan"), float("nan")
    r = np.log10(ref[ok] / ours[ok])
    c = float(np.mean(r))
    return float(10.0**c), float(np.sqrt(np.mean((r - c) ** 2)))


def format_paper_cell(value: float, order: float | None = None) -> str:
    """Format like the paper's Table 1: ``"4.6016e+01"`` or ``"1.2226e+01 eta^2"``.

    With `order` (a converging cell) the value is the constant ``C`` of
    ``C eta^p``; ``p`` is printed as an integer when within 0.1 of one.
    """
    if value is None or not np.isfinite(value):
        return "nan"
    if order is None:
        return f"{value:.4e}"
    p = round(order)
    ps = f"{p:d}" if abs(order - p) <= 0.1 else f"{order:.2f}"
    return f"{value:.4e} eta^{ps}"


# --- schemes of a table config, bootstrap intervals -------------------------------

__all__ += ["check_table_schemes", "table_schemes", "bootstrap_mean_ci"]


def table_schemes(names) -> list:
    """Registry records of a table's ``schemes:``, in order (:func:`experiments.core.schemes.study_schemes`).

    Raises
    ------
    ValueError
        (:class:`curvature.schemes.SchemeError`) one line naming the scheme: unknown
        or unimportable, an auxiliary quantity (nothing to compare with), or two
        entries naming the same registered scheme.
    """
    from .schemes import study_schemes

    return study_schemes(names)


def check_table_schemes(names):
    """Config check for ``schemes:`` (:func:`experiments.core.schemes.schemes_check`): None or the one-line problem."""
    from .schemes import schemes_check

    return schemes_check()(names)


def bootstrap_mean_ci(x, seed: int, resamples: int = 2000, level: float = 0.95):
    """Percentile bootstrap interval of the mean over rows, per column (paired resampling).

    Parameters
    ----------
    x : (T, S) float array_like
        ``T`` trials (rows) of ``S`` quantities; every column is resampled with the
        same row indices.  NaN entries are ignored in each resampled mean.
    seed : int
        ``numpy.random.default_rng(seed)`` draws the ``(resamples, T)`` indices.
    resamples : int
    level : float
        Central coverage, e.g. 0.95.

    Returns
    -------
    lo, hi : (S,) float ndarray
        ``[lo, hi]`` with ``lo <= mean <= hi`` up to resampling noise; both equal
        the single value when ``T = 1``.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    t = x.shape[0]
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, t, size=(resamples, t))
    with np.errstate(invalid="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns
            means = np.nanmean(x[idx], axis=1)  # (resamples, S)
            q = np.nanpercentile(means, [50.0 * (1.0 - level), 50.0 * (1.0 + level)], axis=0)
    return q[0], q[1]


def fit_rows(eta: np.ndarray, errs: dict, n_finest: int | None, min_order: float, truth_scale=None,
             rel: float | None = None) -> list[dict]:
    """One row per scheme: power-law fit of ``err(eta)`` plus the finest-level error.

    Parameters
    ----------
    eta : (L,) float ndarray
        Mesh size per level.
    errs : dict of str to (L,) float ndarray
        Mean absolute error per level and scheme.
    n_finest : int or None
        Levels used by the fit (the finest ones).
    min_order : float
        ``converges`` is ``order >= min_order`` (or ``exact``).
    truth_scale : float, (L,) array_like or dict of str to either, optional
        Mean ``|truth|`` per level (per scheme if a dict).  With it, levels at
        :func:`rounding_floor` are left out of the fit, ``n_levels_at_floor`` counts them, and a
        scheme at rounding level at every level is ``exact`` (order NaN).  None: no floor.
    rel : float, optional
        The relative floor (default :data:`EXACT_REL`).
    """
    finest = int(np.argmin(eta))
    rows = []
    for s, e in errs.items():
        ts = truth_scale.get(s) if isinstance(truth_scale, dict) else truth_scale
        fit, exact, floor = _fit_above_floor(eta, e, n_finest, min_order, ts, rel)
        rows.append(
            {
                "scheme": s,
                "converges": exact or converges(fit.order, min_order),
                "exact": exact,
                "n_levels_at_floor": int(floor.sum()),
                "order": fit.order,
                "constant": fit.constant,
                "residual": fit.residual,
                "n_points": fit.n_points,
                "err_finest": float(e[finest]),
                "err_coarsest": float(e[int(np.argmax(eta))]),
            }
        )
    return rows
