"""Number formatting and Markdown tables for findings.md."""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["fmt", "fmt_order", "md_table"]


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


def md_table(df: pd.DataFrame, digits: int = 3) -> str:
    """A pipe table of `df` with every number through :func:`fmt`."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [fmt(v, digits) if isinstance(v, (float, int, np.floating, np.integer, bool, np.bool_)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
