"""Table 1's statistics: convergence verdicts per cell, the comparison with the published table
(:mod:`.published`) and the leading-order theory (:mod:`.table1_theory`), ratios, calibrations of the coefficient
distribution, the level scan of the n = 4 row, the G4-area evidence and the ranking.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.config import (
    resolve_path,
)  # fmt: skip
from ..core.fitting import (
    classify_convergence,
    exact_text,
    log_scale_factor,
    orientation_signed,
    sign_hint,
)
from ..core.runner import derive_seeds
from ..core.verdict import Measure, compare, rank_within
from . import published as published_tables
from . import table1_theory as theory
from .table1_sampling import FAMILIES, _draw, errors_frame, sample
from .table1_theory import NO_CLOSED_FORM

if TYPE_CHECKING:  # table1 imports this module
    from .table1 import RunConfig


def load_published(path) -> dict:
    """The published table (:mod:`.published`): ``{(n, scheme): {"value": float, "eta": bool, "text": str}}``, with
    ``columns``, the paper's schemes in its column order."""
    return published_tables.cells_by_scheme(published_tables.load(path))


def _estimates(name: str):
    try:
        return curvature.get_scheme(name).estimates
    except ValueError:
        return None


def best_published(published: dict, n: int, estimates) -> tuple[str, dict] | None:
    """The paper's best scheme at valence `n` among those estimating `estimates` (:func:`.published.best_published`):
    ``(name, cell)`` or None."""
    row = [(name, cell["value"], cell["eta"]) for (m, name), cell in published.items() if m == n]
    best = published_tables.best_published(row, _estimates, estimates)
    return None if best is None else (best[0], published[(n, best[0])])


def _verdict(conv, limit, published, calibration: bool = False) -> tuple[str, str, float]:
    """(verdict, reason, ratio ours/published) for one cell.

    A `calibration` cell informed the choice of the coefficient distribution
    (config ``calibration_cells``), so agreement there is by construction and
    is not counted as a reproduction.
    """
    if published is None:
        return "not in the paper", "the paper prints no such cell", np.nan
    pv = published["value"]
    if published["eta"]:
        if conv.converges:
            return (
                "same behaviour, different order",
                f"both converge; ours ~ {conv.constant:.3e} eta^{conv.order:.2f}, the paper marks {published['text']} "
                f"(order 1): constants of different powers of eta are not comparable",
                np.nan,
            )
        return (
            "contradicts",
            f"the paper says it converges ({published['text']}); ours stays at {limit:.4e} (order {conv.order:.2f})",
            np.nan,
        )
    if conv.converges:
        return (
            "contradicts",
            f"the paper gives a constant error {published['text']}; ours converges (order {conv.order:.2f})",
            np.nan,
        )
    r = limit / pv
    if calibration:
        return (
            "calibration cell",
            "the coefficient distribution was chosen to match this cell, so agreement is by construction; "
            f"ours/paper = {r:.3f}",
            r,
        )
    if abs(r - 1.0) <= 0.10:
        return "reproduced within 10%", f"both bounded away from 0; ours/paper = {r:.3f}", r
    return "same behaviour, different constant", f"both bounded away from 0; ours/paper = {r:.3f}", r


def _theory_check(conv, limit, th, scheme: str = "") -> str:
    if not np.isfinite(th):
        return NO_CLOSED_FORM + (" (numerator and denominator vanish at leading order)"
                                 if theory.has_closed_form(scheme) else "")
    theory_value = th
    if conv.converges:
        return ("agrees (theory 0, converges)" if theory_value <= 1e-9 * max(1.0, limit)
                else f"disagrees: theory {theory_value:.4e} but converges")
    if theory_value <= 1e-9:
        return "disagrees: theory 0 but no convergence"
    d = abs(limit - theory_value) / theory_value
    return f"{'agrees' if d <= 0.02 else 'disagrees'} (rel. diff {d:.1e})"


def analyse(res: dict, cfg: RunConfig, published: dict) -> pd.DataFrame:
    """Per (valence, scheme): convergence verdict, order, constant, limit, theory, published, verdict."""
    ef = errors_frame(res)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN theory (G5 at n = 3)
        theory_mean = np.nanmean(res["theory"], axis=-1)
    rows = []
    for i, n in enumerate(res["valences"]):
        for k, s in enumerate(res["schemes"]):
            sub = ef[(ef.valence == n) & (ef.scheme == s)]
            scale = float(res["truth_scale"][k]) if "truth_scale" in res else None
            conv = classify_convergence(sub.eta, sub.mean_abs_error, cfg.fit.n_finest, cfg.fit.min_order,
                                        truth_scale=scale)
            th = float(theory_mean[i, k])
            pub = published.get((n, s))
            verdict, reason, ratio = _verdict(conv, conv.limit, pub, f"{n}:{s}" in cfg.calibration_cells)
            rows.append(
                dict(
                    valence=n, scheme=s, converges=conv.converges,
                    order=conv.order, constant=conv.constant, limit=conv.limit, theory_limit=th,
                    published=pub["text"] if pub else "", verdict=verdict,
                    fit_residual=conv.residual, fit_points=conv.n_points, limit_rel_change=conv.limit_change,
                    ratio_to_published=ratio, theory_check=_theory_check(conv, conv.limit, th, s), reason=reason,
                    published_value=pub["value"] if pub else np.nan, published_eta=bool(pub["eta"]) if pub else False,
                    median_limit=float(sub.sort_values("eta").median_abs_error.iloc[0]),
                    max_limit=float(sub.sort_values("eta").max_abs_error.iloc[0]),
                    exact=conv.exact, truth_scale=scale if scale is not None else np.nan,
                )
            )
    out = pd.DataFrame(rows)
    return _add_published_verdicts(_add_best_published(out, published), published, cfg.calibration_cells)


def published_measures(published: dict, n: int, estimates) -> list:
    """The paper's cells at valence `n` of the schemes estimating `estimates`, as :class:`Measure` s.

    A constant cell is an error (printed with 5 significant digits: ``[p - h, p + h]``); a ``C eta`` cell
    converges and its constant is not an error comparable with ours (value NaN).
    """
    out = []
    for (m, name), cell in (published or {}).items():
        if m != n or curvature.get_scheme(name).estimates != estimates:
            continue
        if cell["eta"]:
            out.append(Measure(name, np.nan, converges=True, key=cell["value"]))
        else:
            out.append(Measure(name, cell["value"], halfwidth=published_tables.text_halfwidth(cell["text"]),
                                converges=False))
    return out


def _add_published_verdicts(summary: pd.DataFrame, published: dict, calibration=()) -> pd.DataFrame:
    """For every cell without a published number of its own: the verdict against the paper's schemes estimating the
    same quantity at that valence (:func:`experiments.core.verdict.compare`), in ``verdict`` and ``reason`` (and
    ``published_verdict``, ``published_verdict_ratio``, ``published_verdict_best``); ``published_verdict`` is empty
    for the paper's own cells, which keep their cell-by-cell verdict.  Where the best published cell is one of the
    `calibration` cells (``"n:scheme"``), the reason says that the agreement there is partly by construction."""
    keys, ratios, bests = [], [], []
    verdicts, reasons = list(summary.get("verdict", [])), list(summary.get("reason", []))
    for i, r in enumerate(summary.itertuples()):
        if r.published:
            keys.append(""), ratios.append(np.nan), bests.append("")
            continue
        ours = Measure(r.scheme, r.limit, converges=bool(r.converges), exact=bool(r.exact))
        v = compare(ours, published_measures(published, r.valence, curvature.get_scheme(r.scheme).estimates))
        keys.append(v.verdict), ratios.append(v.ratio), bests.append(v.best or "")
        verdicts[i] = v.verdict
        rec = curvature.get_scheme(r.scheme)
        hint = sign_hint(r.limit, r.truth_scale, orientation_signed(rec)) if not r.converges else None
        if v.key in ("none", "undefined"):
            reasons[i] = ("the paper prints no cell of a scheme estimating the same quantity at this valence"
                          if v.key == "none" else "NaN at every level (see the scheme's status flags)")
            reasons[i] += f"; {hint}" if hint else ""
            continue
        cell = published[(r.valence, v.best)]
        ours_txt = (exact_text() if r.exact else f"ours ~ {r.constant:.3e} eta^{r.order:.2f}" if r.converges
                    else f"ours stays at {r.limit:.4e}")
        reasons[i] = (f"{ours_txt}; best published {v.best}: {cell['text']}"
                      + (f"; ours / {v.best} = {v.ratio:.3g}" if np.isfinite(v.ratio) and not r.exact else "")
                      + ("; constants of different powers of eta are not comparable"
                         if v.key == "both_converge" else "")
                      + (f"; {hint}" if hint else "")
                      + (f"; the coefficient distribution was chosen to match {r.valence}:{v.best} (calibration cell), "
                         "so this comparison is partly by construction" if f"{r.valence}:{v.best}" in calibration
                         and v.key in ("better", "within", "worse") else ""))
    return summary.assign(verdict=verdicts, reason=reasons, published_verdict=keys, published_verdict_ratio=ratios,
                          published_verdict_best=bests)


def _add_best_published(summary: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Columns ``best_published_scheme``, ``best_published`` (its printed cell), ``ratio_to_best_published``
    (our limit / its printed constant; NaN when either converges) and ``ratio_to_best_ours`` (our
    finest-level mean error / ours of that scheme, NaN if it was not run)."""
    if summary.empty:
        return summary.assign(best_published_scheme="", best_published="", ratio_to_best_published=np.nan,
                              ratio_to_best_ours=np.nan)
    ours = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    names, texts, r_pub, r_ours = [], [], [], []
    for r in summary.itertuples():
        best = best_published(published, r.valence, curvature.get_scheme(r.scheme).estimates) if published else None
        if best is None:
            names.append(""), texts.append(""), r_pub.append(np.nan), r_ours.append(np.nan)
            continue
        name, cell = best
        names.append(name)
        texts.append(cell["text"])
        r_pub.append(r.limit / cell["value"] if not (cell["eta"] or r.converges) else np.nan)
        other = ours.get((r.valence, name), np.nan)
        r_ours.append(r.limit / other if np.isfinite(other) and other > 0 else np.nan)
    return summary.assign(best_published_scheme=names, best_published=texts, ratio_to_best_published=r_pub,
                          ratio_to_best_ours=r_ours)


#: Columns of ``ratios.csv``.
RATIO_COLUMNS = ["scheme", "n", "m", "theory", "ours", "published", "theory_note", "ours_vs_theory",
                 "published_vs_theory"]


def ratio_rows(summary: pd.DataFrame, published: dict) -> list[dict]:
    """``eps(n) / eps(m)`` for every scheme run and every pair ``n < m`` of published valences (``ratios.csv``).

    A pair is listed when both of our cells have a constant (non-converging) limit.
    ``theory``: the distribution-free ratio of :func:`experiments.paper.table1_theory.ratio_theory`
    (G1: ``|rho(n) - 1| / |rho(m) - 1|``; G2/G3/G4/G4_mixed: ``|beta(n)| / |beta(m)|``),
    NaN with the reason in ``theory_note`` where there is none (n = 4: the limit
    depends on how ``a`` is drawn; a scheme without closed form).  ``published``:
    the ratio of the printed constants (NaN unless both cells are constants).
    """
    rows = []
    lim = {(r.valence, r.scheme): r for r in summary.itertuples()}
    pub_vals = sorted({n for n, _ in published}) if published else []
    vals = [v for v in pub_vals if v in set(summary.valence)]
    for s in dict.fromkeys(summary.scheme):
        for n, m in itertools.combinations(vals, 2):
            rn, rm = lim.get((n, s)), lim.get((m, s))
            if rn is None or rm is None or rn.converges or rm.converges or not rm.limit > 0:
                continue
            th, note = theory.ratio_theory(s, n, m)
            ours = rn.limit / rm.limit
            pn, pm = published.get((n, s)), published.get((m, s))
            pub = pn["value"] / pm["value"] if pn and pm and not pn["eta"] and not pm["eta"] else np.nan
            rows.append(dict(scheme=s, n=n, m=m, theory=th, ours=ours, published=pub, theory_note=note,
                             ours_vs_theory=ours / th - 1 if np.isfinite(th) else np.nan,
                             published_vs_theory=pub / th - 1 if np.isfinite(th) and np.isfinite(pub) else np.nan))
    return rows


#: Coefficient vectors per family for the side-by-side calibrations (leading-order theory, cheap).
CALIBRATION_M = 200_000


def family_calibrations(published: dict, seed: int, anchor=(4, "G2"), M: int = CALIBRATION_M) -> pd.DataFrame:
    """Every printed constant cell predicted under each coefficient family, calibrated on one cell.

    For each family of :data:`FAMILIES` (at scale 1: U[-1, 1], U[0, 1], N(0, 1)) the
    mean limit error of every published constant cell with a closed-form law
    (:func:`experiments.paper.table1_theory.error_law`) is evaluated on `M` draws; all
    of them are homogeneous of degree 2 in ``a``, so the scale of the family only
    multiplies them by ``s^2``, fixed here by the `anchor` cell (G2 at n = 4,
    whose limit is ``E[a11^2]``).

    Returns
    -------
    DataFrame
        One row per cell: ``n, scheme, published`` and per family ``<family>``
        (calibrated prediction) and ``<family>_ratio`` (prediction / published);
        ``attrs["s2"]``: family -> calibrated ``s^2``.
    """
    cells = sorted(k for k, c in published.items() if not c["eta"] and theory.error_law(k[1], k[0]) is not None)
    if anchor not in cells:
        return pd.DataFrame()
    out = pd.DataFrame({"n": [c[0] for c in cells], "scheme": [c[1] for c in cells],
                        "published": [published[c]["value"] for c in cells]})
    s2 = {}
    laws = {c: theory.error_law(c[1], c[0]) for c in cells}
    for k, fam in enumerate(FAMILIES):
        a = _draw(np.random.default_rng(derive_seeds(seed, 1, salt=(2, k))[0]), M, 3, fam, 1.0)
        q = theory.law_quantities({law.quantity for law in laws.values()}, a)  # each Q once, not once per cell
        unit = {c: float(np.mean(law.factor * q[law.quantity])) for c, law in laws.items()}
        f = published[anchor]["value"] / unit[anchor]
        s2[fam] = f
        out[fam] = [f * unit[c] for c in cells]
        out[f"{fam}_ratio"] = out[fam] / out["published"]
    out.attrs["s2"] = s2
    out.attrs["anchor"] = anchor
    return out


def calibrations(summary: pd.DataFrame, published: dict) -> dict:
    """Scale factors s^2 of the run's own family (limits are homogeneous of degree 2 in a).

    ``ls``: least squares in log over the published constant cells that have a
    distribution-free theory ratio (:func:`experiments.paper.table1_theory.ratio_theory`
    with n != 4: G1, G2, G4 at n in {5, 7, 8}); ``g2_n4``: the single cell G2 at
    n = 4, whose limit is exactly ``E[a11^2]``.
    """
    out = {}
    lim = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    cells = [(r.valence, r.scheme) for r in summary.itertuples()
             if (r.valence, r.scheme) in published and not published[(r.valence, r.scheme)]["eta"]
             and r.scheme in ("G2", "G4") and not r.converges
             and (law := theory.error_law(r.scheme, r.valence)) is not None and law.quantity != "a11^2"]
    if cells:
        s, rms = log_scale_factor([lim[c] for c in cells], [published[c]["value"] for c in cells])
        out["ls"] = dict(factor=s, rms_log10=rms, cells=cells)
    if (4, "G2") in lim and (4, "G2") in published and np.isfinite(lim[(4, "G2")]) and lim[(4, "G2")] > 0:
        out["g2_n4"] = dict(factor=published[(4, "G2")]["value"] / lim[(4, "G2")], rms_log10=0.0, cells=[(4, "G2")])
    return out


#: Schemes and valences of :func:`level_scan`: the n = 4 row (G2, G4 as G4_mixed, G5) and the distribution-free
#: ratios of the printed constants (G1, G2 at n = 5, 7, 8).
SCAN_SCHEMES = ("G1", "G2", "G4_mixed", "G5")


SCAN_VALENCES = (4, 5, 7, 8)


def _printed_range(pa: dict, pb: dict) -> tuple[float, float]:
    """Range of ``(b - a) / a`` allowed by two printed constants (each its true value rounded to the digits shown)."""
    ha, hb = published_tables.text_halfwidth(pa["text"]), published_tables.text_halfwidth(pb["text"])
    lo = (pb["value"] - hb - (pa["value"] + ha)) / (pa["value"] + ha)
    hi = (pb["value"] + hb - (pa["value"] - ha)) / (pa["value"] - ha)
    return tuple(0.0 if abs(x) < 1e-12 else float(x) for x in (lo, hi))  # rounding of the half-units


def level_scan(cfg: RunConfig, published: dict, fam_cal: pd.DataFrame) -> pd.DataFrame | None:
    """Mean errors of :data:`SCAN_SCHEMES` at :data:`SCAN_VALENCES` per coefficient family and level.

    Each family of :data:`FAMILIES` is drawn at the scale calibrated on the n = 4 G2 cell
    (``sqrt(s^2)`` of :func:`family_calibrations`), ``level_scan.M`` vectors, on the config's
    range of ``l1`` with twice the levels (ratio ``sqrt(levels.ratio)``).  Errors are
    homogeneous in ``l1 a``, so this scans the pre-asymptotic regime of every scale too.

    Returns
    -------
    DataFrame or None
        ``family, scale, level, l1, valence, scheme, mean_abs_error`` (None when disabled, without
        the calibration, or when G2 is not run).
    """
    sc = cfg.level_scan
    if not sc.enabled or fam_cal is None or not len(fam_cal) or "G2" not in cfg.schemes:
        return None
    schemes = [x for x in SCAN_SCHEMES if x in cfg.schemes]
    valences = [n for n in SCAN_VALENCES if n in cfg.valences]
    lv = cfg.levels
    levels = lv.model_copy(update=dict(n_levels=2 * lv.n_levels - 1, ratio=float(np.sqrt(lv.ratio))))
    parts = []
    for k, fam in enumerate(FAMILIES):
        scale = float(np.sqrt(fam_cal.attrs["s2"][fam]))
        sub = cfg.model_copy(update=dict(valences=valences, schemes=schemes, scheme_specs=schemes, levels=levels,
                                         coefficients=cfg.coefficients.model_copy(update=dict(family=fam,
                                                                                              scale=scale))))
        res = sample(sub, M=sc.M, surface="quadratic", salt=30 + k, desc=f"table1-scan ({fam})")
        ef = errors_frame(res)
        parts.append(ef[["level", "l1", "valence", "scheme", "mean_abs_error"]].assign(family=fam, scale=scale))
    out = pd.concat(parts, ignore_index=True)[["family", "scale", "level", "l1", "valence", "scheme", "mean_abs_error"]]
    out.attrs["M"] = sc.M
    return out


def n4_row_fits(scan: pd.DataFrame | None, published: dict) -> pd.DataFrame | None:
    """Per family and level: do our n = 4 mean errors reproduce both printed differences of the n = 4 row?

    The row prints eps2, eps4 and eps5; rounded to the digits shown, ``(eps4 - eps2) / eps2`` and
    ``(eps5 - eps2) / eps2`` each lie in a range (:func:`_printed_range`).  Columns ``rel4`` (the
    mixed-area G4, the only area that can move the 5th digit) and ``rel5`` (G5), ``fits4``,
    ``fits5``, ``fits_both``; ``attrs``: the two printed ranges.
    """
    if scan is None:
        return None
    p2, p4, p5 = (published.get((4, x)) for x in ("G2", "G4", "G5"))
    if not (p2 and p4 and p5) or any(p["eta"] for p in (p2, p4, p5)):
        return None
    w = scan[scan.valence == 4].pivot_table(index=["family", "scale", "level", "l1"], columns="scheme",
                                            values="mean_abs_error").reset_index()
    if not {"G2", "G4_mixed", "G5"} <= set(w.columns):
        return None
    r4, r5 = _printed_range(p2, p4), _printed_range(p2, p5)
    out = pd.DataFrame({"family": w["family"], "scale": w["scale"], "level": w["level"], "l1": w["l1"],
                        "rel4": (w["G4_mixed"] - w["G2"]) / w["G2"], "rel5": (w["G5"] - w["G2"]) / w["G2"]})
    out["fits4"] = (out["rel4"] >= r4[0]) & (out["rel4"] <= r4[1])
    out["fits5"] = (out["rel5"] >= r5[0]) & (out["rel5"] <= r5[1])
    out["fits_both"] = out["fits4"] & out["fits5"]
    out.attrs.update(range4=r4, range5=r5, p2=p2["text"], p4=p4["text"], p5=p5["text"], M=scan.attrs.get("M"))
    return out


def preasymptotic_ratios(scan: pd.DataFrame | None, published: dict,
                         pairs=((5, 7), (5, 8), (7, 8))) -> pd.DataFrame | None:
    """Per family and level: ``eps(n) / eps(m)`` of G1 and G2 before convergence, beside the printed ratio.

    The distribution-free ratios (:func:`experiments.paper.table1_theory.ratio_theory`) hold for the
    converged limits; at a coarse ``l1`` the ratio still moves (and depends on the family).
    """
    if scan is None:
        return None
    rows = []
    for (fam, lev, l1), d in scan.groupby(["family", "level", "l1"], sort=False):
        e = d.set_index(["scheme", "valence"])["mean_abs_error"]
        for s in ("G1", "G2"):
            for n, m in pairs:
                if (s, n) not in e.index or (s, m) not in e.index:
                    continue
                pn, pm = published.get((n, s)), published.get((m, s))
                pub = pn["value"] / pm["value"] if pn and pm and not pn["eta"] and not pm["eta"] else np.nan
                th, _ = theory.ratio_theory(s, n, m)
                rows.append(dict(family=fam, level=lev, l1=l1, scheme=s, n=n, m=m, ours=e[(s, n)] / e[(s, m)],
                                 theory=th, published=pub))
    return pd.DataFrame(rows)


def g4_g2_gap_per_level(ef: pd.DataFrame, published: dict, n: int = 4) -> pd.DataFrame | None:
    """Per level at valence `n`: relative difference of the mean errors of G4, G4_mixed and G5 from G2.

    Regular vertices (Table 1), signed, against the range the printed digits allow; the random-sphere
    counterpart, per N over trials, is :func:`experiments.paper.table2_analysis.g4_g2_gap_per_size`.

    Returns None unless G2 and G4_mixed were run at `n`.  ``attrs``: the printed
    ``p2, p4`` (``p5``) and the range ``[lo, hi]`` of ``(e4 - e2) / e2`` (``[lo5, hi5]`` of
    ``(e5 - e2) / e2``) the printed digits allow (each printed value is its true value
    rounded to the last digit shown); ``in_printed_range`` / ``in_printed_range5`` per level.
    """
    sub = ef[ef.valence == n]
    have = set(sub.scheme)
    if not {"G2", "G4_mixed"} <= have:
        return None
    w = sub.pivot_table(index=["level", "l1", "eta"], columns="scheme", values="mean_abs_error").reset_index()
    if not {"G2", "G4_mixed"} <= set(w.columns):  # pivot_table drops a scheme whose errors are all NaN
        return None
    out = pd.DataFrame({"level": w["level"], "l1": w["l1"], "eta": w["eta"],
                        "rel_mixed_minus_G2": (w["G4_mixed"] - w["G2"]) / w["G2"]})
    if "G4" in have:
        out["rel_G4_minus_G2"] = (w["G4"] - w["G2"]) / w["G2"]
    p2, p4, p5 = published.get((n, "G2")), published.get((n, "G4")), published.get((n, "G5"))
    if p2 and p4 and not p2["eta"] and not p4["eta"]:
        lo, hi = _printed_range(p2, p4)
        out["in_printed_range"] = (out["rel_mixed_minus_G2"] >= lo) & (out["rel_mixed_minus_G2"] <= hi)
        out.attrs.update(p2=p2["text"], p4=p4["text"], lo=lo, hi=hi)
    if "G5" in w.columns:
        out["rel_G5_minus_G2"] = (w["G5"] - w["G2"]) / w["G2"]
        if p2 and p5 and not p2["eta"] and not p5["eta"]:
            lo5, hi5 = _printed_range(p2, p5)
            out["in_printed_range5"] = (out["rel_G5_minus_G2"] >= lo5) & (out["rel_G5_minus_G2"] <= hi5)
            out.attrs.update(p5=p5["text"], lo5=lo5, hi5=hi5)
    return out


def ranking_per_valence(summary: pd.DataFrame) -> pd.DataFrame:
    """Every scheme run, by its finest-level mean error at each valence (rank within what it estimates).

    Table 1's ranking (regular vertices, every valence, mean rank); Table 2's, at the largest N with intervals,
    is :func:`experiments.paper.table2_analysis.ranking_at_largest_n`; both rank by
    :func:`experiments.core.verdict.rank_within`.

    Returns one row per scheme: ``scheme, estimates, mean_rank`` and per valence
    ``n=<v>`` (``"<error> (<rank>)"``), sorted by ``estimates`` then ``mean_rank``.
    Equal errors (to 1e-9, e.g. G2 = G3 = G4) share a rank.
    """
    d = summary[["valence", "scheme", "limit"]].copy()
    d["estimates"] = [str(curvature.get_scheme(s).estimates) for s in d.scheme]
    d["rank"] = rank_within(d["limit"], [d["estimates"], d["valence"]])
    rows = []
    for s, g in d.groupby("scheme", sort=False):
        row = {"scheme": s, "estimates": g.estimates.iloc[0], "mean_rank": float(g["rank"].mean())}
        for r in g.itertuples():
            row[f"n={r.valence}"] = f"{r.limit:.3e} ({int(r.rank) if np.isfinite(r.rank) else '–'})"
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["estimates", "mean_rank"], kind="stable").reset_index(drop=True)


def _table2_g4_rows(path="configs/published/table2.yaml"):
    """``(rows where the paper's Table 2 prints eps4 == eps2, rows)`` for the G4-area text, or None."""
    try:
        from .table2_analysis import load_published as load_t2
        from .table2_analysis import published_of

        pub = load_t2(resolve_path(path))
    except (ValueError, OSError):
        return None
    c2, c4 = published_of(pub, "G2"), published_of(pub, "G4")
    if not (c2 and c4):
        return None
    return int((pub[c2] == pub[c4]).sum()), len(pub)
