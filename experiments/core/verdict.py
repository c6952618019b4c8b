"""The one verdict of a scheme against a set of others in one cell: the published schemes, or the built-ins and peers.

Table 1 (:mod:`experiments.paper.table1`), Table 2 (:mod:`experiments.paper.table2_analysis`) and the
scorecard of ``make compare`` (:mod:`experiments.compare`) all call :func:`compare`; nothing else
decides "better", "within", "worse" or a convergence contradiction.

A cell is one number per scheme for one quantity (K or H) under one protocol setting: Table 1's
valence ``n``, Table 2's ``N``, a leaderboard protocol case.  Each scheme's number is a
:class:`Measure`: the error, an interval when there are trials (a bootstrap interval of the mean, or
whatever band the caller judges by), the half-unit of a printed number's last digit, and where known
whether it converges and whether it is exact to rounding
(:func:`experiments.core.fitting.rounding_floor`).

The verdict of `ours` against the references (in this order):

``exact to rounding``
    ours is at rounding level (so below every reference that is not).
``does not converge where a published scheme does``
    ours does not converge and some reference does.
``converges where none does``
    ours converges and no reference does.
``converges, as a published scheme does``
    both converge and the references' numbers are not comparable with ours (Table 1 prints
    ``C eta`` for a converging cell: a constant of another power of eta, not an error).
``better than every published scheme`` / ``worse than every published scheme`` / ``within the published range``
    otherwise, among the references of the same convergence status (all of them where it is not
    known): ours' interval lies below every reference's interval (a printed value ``p`` stands for
    ``[p - h, p + h]``), above every one, or neither.
``no published scheme here``
    no reference for this quantity in this cell.
``undefined here (NaN at every level)``
    ours has no finite value (and no convergence) in this cell: nothing to compare.

``published`` in the wording becomes ``reference`` when the references are our own runs
(``what="reference"``).  ``ratio`` is ours / the best reference's number (the smallest among those of
the best convergence status; NaN when either is not an error of the same kind, or the best is exact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Measure", "Verdict", "compare", "VERDICTS", "verdict_label", "half_unit", "rank_key", "rank_within"]


def rank_key(errors):
    """The key that ranks errors (a pandas Series): ``log10`` rounded to 9 decimals, so that errors equal to 1e-9
    relative (G2, G3, G4: one number by three formulas) share a rank (``rank(method="min")``); NaN for errors <= 0."""
    return np.round(np.log10(errors.where(errors > 0)), 9)


def rank_within(errors, by):
    """Rank 1, 2, ... of `errors` (a pandas Series) within each group of `by` (what :meth:`Series.groupby` takes:
    the quantity a scheme estimates, and the cell), smallest first; equal by :func:`rank_key` share a rank, NaN
    (no error > 0) has none."""
    return rank_key(errors).groupby(by).rank(method="min")


def half_unit(p: float, digits: int = 4) -> float:
    """Half a unit of the last printed digit of `p` shown with `digits` significant digits (0 for 0 or NaN)."""
    if not np.isfinite(p) or p == 0:
        return 0.0
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(p))) - digits + 1)

#: The verdicts, as templates of ``what`` ("published" or "reference").
VERDICTS = {
    "exact": "exact to rounding",
    "no_converge": "does not converge where a {what} scheme does",
    "converges_alone": "converges where none does",
    "both_converge": "converges, as a {what} scheme does",
    "better": "better than every {what} scheme",
    "within": "within the {what} range",
    "worse": "worse than every {what} scheme",
    "none": "no {what} scheme here",
    "undefined": "undefined here (NaN at every level)",
}


def verdict_label(key: str, what: str = "published") -> str:
    """The wording of verdict `key` (:data:`VERDICTS`)."""
    return VERDICTS[key].format(what=what)


@dataclass(frozen=True)
class Measure:
    """One scheme's number in one cell.

    ``value``: the error (NaN: not an error comparable with the others, e.g. the paper's ``C eta``);
    ``lo``, ``hi``: an interval around it (NaN: the value alone); ``halfwidth``: half a unit of the
    last printed digit (a published number); ``converges``: None where the cell has no convergence
    verdict (one ``N`` of Table 2); ``exact``: at rounding level; ``key``: what picks the best reference when
    ``value`` is NaN (Table 1: the constant ``C`` of a ``C eta`` cell).
    """

    name: str
    value: float
    lo: float = math.nan
    hi: float = math.nan
    halfwidth: float = 0.0
    converges: bool | None = None
    exact: bool = False
    key: float = math.nan

    def interval(self) -> tuple[float, float]:
        """``[lo, hi]`` widened by ``halfwidth`` (the value itself without an interval)."""
        lo = self.lo if np.isfinite(self.lo) else self.value
        hi = self.hi if np.isfinite(self.hi) else self.value
        return lo - self.halfwidth, hi + self.halfwidth


@dataclass(frozen=True)
class Verdict:
    """``key`` (:data:`VERDICTS`), its wording ``verdict``, ``ratio`` ours / best, the ``best`` reference
    (name, None without one) and ``best_value`` (its number; NaN if not an error)."""

    key: str
    verdict: str
    ratio: float
    best: str | None
    best_value: float


def _rank_key(m: Measure):
    # converging (or exact) before not, then the smallest finite value
    status = 0 if (m.exact or m.converges) else 1
    v = m.value if np.isfinite(m.value) else m.key
    return (status, v if np.isfinite(v) else math.inf)


def compare(ours: Measure, refs, what: str = "published") -> Verdict:
    """The verdict of `ours` against the references `refs` (sequence of :class:`Measure`; module docstring)."""
    refs = [r for r in refs if r.name != ours.name and (np.isfinite(r.value) or r.converges is not None)]
    if not refs:
        return Verdict("none", verdict_label("none", what), math.nan, None, math.nan)
    best = min(refs, key=_rank_key)

    def out(key, ratio=math.nan, b=best):
        return Verdict(key, verdict_label(key, what), ratio, b.name, b.value)

    def ratio_to(b):  # NaN against an exact reference: a ratio to rounding noise says nothing
        ok = np.isfinite(ours.value) and np.isfinite(b.value) and b.value > 0 and not b.exact
        return ours.value / b.value if ok else math.nan

    if not np.isfinite(ours.value) and not (ours.converges or ours.exact):
        return out("undefined")
    if ours.exact and not best.exact:
        return out("exact", ratio_to(best))
    known = ours.converges is not None and all(r.converges is not None for r in refs)
    if known:
        ref_conv = [r for r in refs if r.converges or r.exact]
        if not (ours.converges or ours.exact) and ref_conv:
            return out("no_converge")
        if (ours.converges or ours.exact) and not ref_conv:
            return out("converges_alone")
        pool = ref_conv if (ours.converges or ours.exact) else refs
    else:
        pool = refs
    pool = [r for r in pool if np.isfinite(r.value)]
    if not pool or not np.isfinite(ours.value):
        return out("both_converge" if known and (ours.converges or ours.exact) else "none")
    best = min(pool, key=_rank_key)
    lo, hi = ours.interval()
    ivs = [r.interval() for r in pool]
    if hi < min(a for a, _ in ivs):
        key = "better"
    elif lo > max(b for _, b in ivs):
        key = "worse"
    else:
        key = "within"
    return out(key, ratio_to(best), best)
