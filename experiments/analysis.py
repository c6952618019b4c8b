"""Shared analysis helpers: power-law fits of error against mesh size."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PowerFit", "fit_power_law"]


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
