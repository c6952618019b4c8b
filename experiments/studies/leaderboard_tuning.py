"""The leaderboard's tuning: a factory per parameterised scheme, swept over a grid (``tuning:``), the variants it
registers, and the tuned-against-default table (``tuning.csv``, ``tuning.md``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.report import fmt, fmt_order
from ..core.schemes import (
    import_object,
)
from .leaderboard_tasks import STATISTIC, _err

if TYPE_CHECKING:  # that module imports this one
    from .leaderboard import Config


# --- tuning: a factory per parameterised scheme, swept over a grid ----------------------------------------------
def _records(out, spec: str, label: str) -> list:
    """A factory's return value (dict of Scheme, list of Scheme or one Scheme) as a list of Scheme."""
    vals = list(out.values()) if isinstance(out, dict) else list(out) if isinstance(out, (list, tuple)) else [out]
    if not vals or not all(isinstance(r, curvature.Scheme) for r in vals):
        raise ValueError(f"factory {spec!r} ({label}): must return registered curvature.Scheme records (a dict, a "
                         f"list or one), got {type(out).__name__}")
    return vals


def _label(params: dict) -> str:
    return ", ".join(f"{k}={fmt(v) if isinstance(v, float) else v}" for k, v in params.items())


def tuning_variants(tuning) -> list[dict]:
    """Every scheme the ``tuning:`` entries ask for: each factory at its default and at every grid item.

    The one mechanism by which a scheme (a peer's or a user's) declares a
    parameter: a *factory* ``f(value)`` or ``f(**params)`` that registers the
    scheme(s) for that parameter and returns their :class:`curvature.Scheme`
    records (a dict by quantity, a list, or one record), as
    :func:`curvature.peers.make_igl_quadric` does.  ``f()`` is the default;
    a grid item is a value for the factory's first parameter, or a mapping of
    keyword arguments.

    Parameters
    ----------
    tuning : list of dict
        ``{"factory": "package.module:function", "grid": [...]}`` entries.

    Returns
    -------
    list of dict
        One per (entry, grid item, quantity): ``family`` (the default
        record's name without its quantity), ``factory``, ``quantity``,
        ``scheme`` (registered name), ``parameter`` (label such as
        ``radius=2``), ``default`` (bool).  Items that give the default's
        schemes are folded into the default.

    Raises
    ------
    ValueError
        One line naming the entry and grid item (unimportable factory, a
        parameter the factory refuses, or a return value that is not records).
    """
    import inspect

    rows = []
    for i, t in enumerate(tuning):
        spec = t["factory"]
        try:
            fac = import_object(spec)
            first = next(iter(inspect.signature(fac).parameters.values()), None)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"tuning[{i}]: {exc}") from None
        if first is None or first.default is inspect.Parameter.empty:
            raise ValueError(f"tuning[{i}]: factory {spec!r} must take its parameter with a default (f(value=...))")
        calls = [({}, {first.name: first.default})] + [
            (dict(g), dict(g)) if isinstance(g, dict) else ({first.name: g}, {first.name: g}) for g in t["grid"]]
        seen, family = {}, None
        for j, (kw, shown) in enumerate(calls):
            where = f"tuning[{i}]" + (f".grid[{j - 1}]" if j else " (default)")
            try:
                recs = _records(fac(**kw), spec, _label(shown))
            except (ValueError, TypeError) as exc:
                raise ValueError(f"{where}: {spec}({_label(shown)}): {' '.join(str(exc).split())}") from None
            if j == 0:
                r0 = recs[0]
                family = r0.name[: -len(r0.estimates) - 1] if r0.estimates and r0.name.endswith("_" + r0.estimates) \
                    else r0.name
            key = tuple(r.name for r in recs)
            if key in seen:  # the default again (or an item listed twice): one variant
                continue
            seen[key] = j
            rows += [{"family": family, "factory": spec, "quantity": r.estimates, "scheme": r.name,
                      "parameter": _label(shown), "default": j == 0} for r in recs if r.estimates is not None]
    return rows


# --- tables ----------------------------------------------------------------------------------------------------------
#: How a tuned value is chosen (recorded in provenance and stated in findings.md).
SELECTION = ("per (family, quantity, protocol, case): the variant with the smallest error of the protocol's statistic "
             "at the selection level, the next-to-finest level that every variant of the family reached (the finest "
             "when there is only one: then the choice is best-on-test, flagged); its finest-level error and order "
             "are reported.  The finest level of the family is never used to select, but the fitted order includes "
             "the selection level.")


TUNING_COLUMNS = ["family", "quantity", "protocol", "case", "default_scheme", "default_parameter", "default_error",
                  "default_order", "default_converges", "tuned_scheme", "tuned_parameter", "tuned_error", "tuned_order",
                  "tuned_converges", "tuned_exact", "tuned_size", "selected_at", "selection_error", "best_on_test",
                  "n_variants"]


def tuning_table(levels: pd.DataFrame, summary: pd.DataFrame, variants: list, cfg: Config) -> pd.DataFrame:
    """The default and the tuned variant of every family, per (quantity, protocol, case) (:data:`SELECTION`)."""
    if not variants:
        return pd.DataFrame(columns=TUNING_COLUMNS)
    var = pd.DataFrame(variants)
    rows = []
    summ = summary.set_index(["scheme", "protocol", "case"])
    for (fam, q), g in var.groupby(["family", "quantity"], sort=False):
        members = list(g.scheme)
        label = dict(zip(g.scheme, g.parameter))
        default = g[g.default].scheme.iloc[0]
        lv = levels[levels.scheme.isin(members)]
        for (proto, case), h in lv.groupby(["protocol", "case"], sort=False):
            col = f"error_{STATISTIC[proto]}"
            key = "l1" if proto == "regular" else "size"
            h = h[np.isfinite(h[col])]
            # the levels every variant reached, finest (smallest eta) first
            per = h.groupby(key)[col].count()
            common = sorted(per[per == len(members)].index, reverse=key == "size")
            if not common:
                continue
            usable = common[1:]  # the finest level all variants reached is held out of the selection
            best_on_test = not usable
            sel = (usable or common)[0]
            at = h[h[key] == sel].set_index("scheme")[col]
            best = str(at.idxmin())
            d, b = summ.loc[(default, proto, case)], summ.loc[(best, proto, case)]
            rows.append({"family": fam, "quantity": q, "protocol": proto, "case": case,
                         "default_scheme": default, "default_parameter": label[default],
                         "default_error": _err(d), "default_order": d.order, "default_converges": bool(d.converges),
                         "tuned_scheme": best, "tuned_parameter": label[best], "tuned_error": _err(b),
                         "tuned_order": b.order, "tuned_converges": bool(b.converges), "tuned_exact": bool(b.exact),
                         "tuned_size": int(b["size"]), "selected_at": float(sel), "selection_error": float(at.min()),
                         "best_on_test": best_on_test, "n_variants": len(members)})
    return pd.DataFrame(rows, columns=TUNING_COLUMNS)


def _tcell(err, order, conv, exact=False) -> str:
    if not np.isfinite(err):
        return "n/a"
    if exact:
        return f"{fmt(err)} (exact)"
    return f"{fmt(err)} ({fmt_order(order)}{'' if conv else ', no'})"


def tuning_markdown(tuned: pd.DataFrame, cfg: Config) -> str:
    """One table per quantity: each family's default and tuned cell per protocol, labelled with the parameter."""
    if tuned.empty:
        return ""
    valence = f"n={cfg.plot.regular_valence}"
    t = tuned[(tuned.protocol != "regular") | (tuned.case == valence)]
    t = t[~t.case.str.startswith("p=0")]
    cols = list(dict.fromkeys(zip(t.protocol, t.case)))
    head = ["family", "choice"] + [f"{p}{' ' + c if c else ''}" for p, c in cols]
    lines = ["", "### Tuned peers: the default and the best swept parameter, per protocol", "",
             "Each family runs at its default and over the grid of its `tuning:` entry (configs/leaderboard.yaml).  "
             "Tuned: " + SELECTION + "  Cells: finest-level error (order; ', no' = does not converge) [parameter].  "
             f"regular: valence {valence[2:]} only (every valence: tuning.csv).  '*': best-on-test.", ""]
    for q in dict.fromkeys(t.quantity):
        sub = t[t.quantity == q]
        lines += [f"#### {q}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for fam, g in sub.groupby("family", sort=False):
            for which in ("default", "tuned"):
                cells = [fam, which]
                for p, c in cols:
                    r = g[(g.protocol == p) & (g.case == c)]
                    if r.empty:
                        cells.append("")
                        continue
                    r = r.iloc[0]
                    exact = bool(r.tuned_exact) and which == "tuned"
                    star = "*" if which == "tuned" and r.best_on_test else ""
                    cells.append(_tcell(r[f"{which}_error"], r[f"{which}_order"], r[f"{which}_converges"], exact)
                                 + f" [{r[f'{which}_parameter']}]{star}")
                lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _tuning_findings(tuned: pd.DataFrame, cfg: Config) -> str:
    """'Which choice wins where', from tuning.csv."""
    if tuned.empty:
        return ""
    lines = ["", "## Tuned peers: which parameter wins where", "", "Selection rule: " + SELECTION, ""]
    for (fam, q), g in tuned.groupby(["family", "quantity"], sort=False):
        g = g[~g.case.str.startswith("p=0")]
        if g.empty:
            continue
        parts = []
        for r in g.itertuples():
            where = f"{r.protocol}{' ' + r.case if r.case else ''}"
            if r.tuned_scheme == r.default_scheme:
                parts.append(f"{where}: the default [{r.default_parameter}] ({fmt(r.default_error)})")
            else:
                gain = r.default_error / r.tuned_error if r.tuned_error > 0 else np.inf
                parts.append(f"{where}: [{r.tuned_parameter}] {fmt(r.tuned_error)} against the default's "
                             f"{fmt(r.default_error)} ({fmt(gain)}x"
                             + (", converges where the default does not" if r.tuned_converges and not
                                r.default_converges else "") + (", best-on-test" if r.best_on_test else "") + ")")
        lines.append(f"- **{fam} {q}** ({int(g.n_variants.iloc[0])} variants): " + "; ".join(parts) + ".")
    return "\n".join(lines) + "\n"
