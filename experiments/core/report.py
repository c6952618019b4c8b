"""Number formatting and Markdown tables: the one set of formatters of findings.md, the tables' reports and the
leaderboard (:func:`fmt`, :func:`fmt_order`, :func:`fmt_spec`, :func:`fmt_sci`, :func:`fmt_fixed`, :func:`fmt_pct`;
:func:`md_table`, :func:`md_table_spec`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["fmt", "fmt_order", "fmt_spec", "fmt_sci", "fmt_fixed", "fmt_pct", "md_table", "md_table_spec"]


def fmt(x, digits: int = 3) -> str:
    """A number for findings.md: ``digits`` significant digits, ``nan`` spelled out."""
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if not np.isfinite(x):
        return "nan" if np.isnan(x) else ("inf" if x > 0 else "-inf")
    if x != 0.0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def fmt_order(x) -> str:
    """An observed order for findings.md: two decimals."""
    x = float(x)
    return f"{x:.2f}" if np.isfinite(x) else "nan"


def fmt_spec(x, spec: str = ".4e", missing: str = "") -> str:
    """`x` through the format spec `spec` (``".4e"``, ``".3g"``); `missing` for None, NaN or inf."""
    if x is None or (isinstance(x, (float, np.floating)) and not np.isfinite(x)):
        return missing
    return format(x, spec)


def fmt_sci(x, digits: int = 3, missing: str = "–") -> str:
    """`x` in scientific notation with `digits` decimals (``1.234e-02``); `missing` for None, NaN or inf."""
    return missing if x is None or not np.isfinite(x) else f"{x:.{digits}e}"


def fmt_fixed(x, digits: int = 3, missing: str = "–") -> str:
    """`x` with `digits` decimals; `missing` for None, NaN or inf."""
    return missing if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def fmt_pct(x) -> str:
    """A signed percentage with one decimal (``+1.2%``); empty for NaN or inf."""
    return "" if not np.isfinite(x) else f"{x:+.1%}"


def md_table(df: pd.DataFrame, digits: int = 3) -> str:
    """A pipe table of `df` with every number through :func:`fmt`."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [
            fmt(v, digits) if isinstance(v, (float, int, np.floating, np.integer, bool, np.bool_)) else str(v)
            for v in row
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def md_table_spec(df: pd.DataFrame, formats: dict) -> list[str]:
    """The lines of a pipe table of `df`: a float through its column's spec in `formats` (else ``str``), "–" for
    None, NaN or inf, ints kept as ints."""
    cols = list(df.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in df.astype(object).itertuples(index=False):  # object: keep ints as ints
        cells = []
        for c, v in zip(cols, r):
            spec = formats.get(c)
            if v is None or (isinstance(v, (float, np.floating)) and not np.isfinite(v)):
                cells.append("–")
            elif spec is not None and isinstance(v, (float, np.floating)):
                cells.append(format(v, spec))
            else:
                cells.append(str(v))
        out.append("| " + " | ".join(cells) + " |")
    return out
