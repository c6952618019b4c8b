"""Input validation shared by the public functions.

Every structural problem with an argument is reported here, as a ``ValueError``
that says what was expected and what came.  Geometric degeneracy (a zero-length
edge, a flat triangle, a non-finite coordinate) is *not* an error: it is
reported per ring through :func:`curvature.ring_status` and gives NaN.
"""

from __future__ import annotations

import numpy as np

__all__ = ["as_rings", "as_n_threads"]


def _describe(x) -> str:
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape} and dtype {x.dtype}"
    return f"{type(x).__name__} {x!r:.60}"


def as_rings(rings, name: str = "rings") -> np.ndarray:
    """Return `rings` as a float64 ``(M, n, 3)`` array, or raise ``ValueError``.

    Parameters
    ----------
    rings : array_like
        Candidate ``(M, n, 3)`` one-ring offsets.
    name : str
        The argument's name, used in the message.
    """
    try:
        arr = np.asarray(rings)
    except Exception as exc:  # ragged nested lists and similar
        raise ValueError(
            f"{name}: expected a numeric (M, n, 3) array of one-ring offsets (all rings of one "
            f"valence n; group rings of different valences into separate batches), "
            f"could not convert {type(rings).__name__} ({exc})"
        ) from None
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise ValueError(
            f"{name}: expected a numeric (M, n, 3) array of one-ring offsets, got {_describe(arr)}"
        )
    if arr.ndim != 3 or arr.shape[2] != 3:
        hint = "; a single ring of shape (n, 3) is rings[None]" if arr.ndim == 2 and arr.shape[1] == 3 else ""
        raise ValueError(
            f"{name}: expected shape (M, n, 3) (M rings of n neighbours in 3-D), "
            f"got shape {arr.shape}{hint}"
        )
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: expected at least one ring, got shape {arr.shape}")
    if arr.shape[1] < 3:
        raise ValueError(
            f"{name}: a one-ring needs n >= 3 neighbours, got n = {arr.shape[1]} (shape {arr.shape})"
        )
    return np.asarray(arr, dtype=np.float64)


def as_n_threads(n_threads) -> int | None:
    """Return `n_threads` (None or a positive int), or raise ``ValueError``."""
    if n_threads is None:
        return None
    if isinstance(n_threads, bool) or not isinstance(n_threads, (int, np.integer)) or n_threads < 1:
        raise ValueError(f"n_threads: expected None or a positive integer, got {_describe(n_threads)}")
    return int(n_threads)
