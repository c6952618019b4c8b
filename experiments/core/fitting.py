"""Convergence of error against mesh size: the power-law fit and the one convergence verdict.

:func:`fit_power_law` fits ``err ~ C eta^p`` over the finest levels; :func:`fit_rows` (one row per
scheme: order, constant, ``converges = order >= min_order``) and :func:`classify_convergence`
(Table 1's wording) both decide convergence from that fit.  Also the table helpers shared by
Table 1 and Table 2 (scale factors, paper cells, scheme checks, bootstrap intervals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


# --- convergence verdicts, calibration, paper-style formatting -------------------

__all__ += ["Convergence", "classify_convergence", "log_scale_factor", "format_paper_cell"]


@dataclass(frozen=True)
class Convergence:
    """Verdict on one error sequence ``err(eta)``.

    ``converges``: the fitted order over the finest levels is at least
    ``min_order``.  ``order``, ``constant``, ``residual``, ``n_points``: the
    :class:`PowerFit` over those levels (reported in every case).  ``limit``:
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


def classify_convergence(eta, err, n_finest: int = 4, min_order: float = 0.5) -> Convergence:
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
    """
    if n_finest < 2:
        raise ValueError(f"n_finest: need at least 2 levels for a fit, got {n_finest}")
    eta = np.asarray(eta, dtype=float)
    err = np.asarray(err, dtype=float)
    fit = fit_power_law(eta, err, n_finest=n_finest)
    idx = np.argsort(eta)
    e_sorted = err[idx]
    limit = float(e_sorted[0]) if e_sorted.size else np.nan
    change = float(abs(e_sorted[0] - e_sorted[1]) / abs(e_sorted[1])) if e_sorted.size > 1 and e_sorted[1] != 0 else np.nan
    return Convergence(converges(fit.order, min_order), fit.order, fit.constant, fit.residual, fit.n_points, limit, change)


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


def fit_rows(eta: np.ndarray, errs: dict, n_finest: int | None, min_order: float) -> list[dict]:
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
        ``converges`` is ``order >= min_order``.
    """
    finest = int(np.argmin(eta))
    rows = []
    for s, e in errs.items():
        fit = fit_power_law(eta, e, n_finest)
        rows.append(
            {
                "scheme": s,
                "converges": converges(fit.order, min_order),
                "order": fit.order,
                "constant": fit.constant,
                "residual": fit.residual,
                "n_points": fit.n_points,
                "err_finest": float(e[finest]),
                "err_coarsest": float(e[int(np.argmax(eta))]),
            }
        )
    return rows
