"""The paper's published tables (``configs/published/table1.yaml``, ``table2.yaml``): one YAML shape, one loader.

The shape::

    source: "<citation>"
    caption: "<the table's caption>"          # optional
    key: n                                     # the column naming a row: n (valence, Table 1) or N (Table 2)
    quantities: [eta]                          # printed columns that are not schemes (optional)
    columns: {eps1: G1, eps2: G2, ...}         # printed column -> the registered scheme it reports
    also_compare: {G4_mixed: eps4}             # scheme -> printed column it is compared with as well (optional)
    rows:
      - {n: 4, eps1: "4.6016e+01", eps2: "3.3571e+01", ...}

Every cell is the printed text, quoted (nothing is reformatted): ``"<number>"``, or ``"<number> eta"`` (Table 1's
mark for an error that tends to zero like ``C eta``).  Its significant digits are those printed, so its rounding
interval is ``[p - h, p + h]`` with ``h`` half a unit of its last digit (:func:`halfwidth`).

:func:`load` returns a :class:`PublishedTable`; Table 1 reads it by (valence, scheme) (:func:`cells_by_scheme`),
Table 2 as a DataFrame indexed by N (:func:`as_frame`).  :func:`best_published` is the paper's best scheme of a
row among those estimating one quantity, for both tables.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd

from ..core.config import Model, load_model
from ..core.verdict import half_unit
from ..core.yamlfile import ConfigError

__all__ = ["Published", "Cell", "PublishedTable", "load", "parse_cell", "significant_digits", "halfwidth",
           "cells_by_scheme", "as_frame", "best_published", "CellTable", "text_halfwidth",
           "frame_halfwidth", "printed"]


class Published(Model):
    """The YAML shape of ``configs/published/*.yaml`` (the cells are checked by :func:`load`)."""

    source: str
    caption: str = ""
    key: Literal["n", "N"]  #: the column naming a row
    quantities: list[str] = []  #: printed columns that are not schemes
    columns: dict[str, str]  #: printed column -> the scheme it reports
    also_compare: dict[str, str] = {}  #: scheme -> printed column it is compared with as well
    rows: list[dict]


@dataclass(frozen=True)
class Cell:
    """One printed cell: its value, whether it is a ``C eta`` cell, the text as printed and its significant digits."""

    value: float
    eta: bool
    text: str
    digits: int


@dataclass
class PublishedTable:
    """A loaded published table: ``cells[(row, column)]`` for every printed column (quantities included)."""

    source: str
    caption: str
    key: str
    quantities: list
    columns: dict  #: printed column -> scheme, in the paper's order
    also_compare: dict
    cells: dict = field(default_factory=dict)

    @property
    def row_keys(self) -> list:
        """The rows, in the file's order."""
        return list(dict.fromkeys(r for r, _ in self.cells))


_NUMBER = re.compile(r"^[+-]?(\d+)?(?:\.(\d*))?(?:[eE][+-]?\d+)?$")


def significant_digits(number: str) -> int:
    """The significant digits of a printed number (``"4.6016e+01"``: 5; ``"0.710"``: 3; ``"9.648e-04"``: 4)."""
    m = _NUMBER.match(number)
    digits = ((m.group(1) or "") + (m.group(2) or "")).lstrip("0") if m else ""
    return max(1, len(digits))


def printed(x: float, digits: int = 4) -> str:
    """`x` as printed with `digits` significant digits (``3.801e-03``): two values print alike iff these agree."""
    return f"{x:.{digits - 1}e}"


def halfwidth(cell: Cell) -> float:
    """Half a unit of the last printed digit of `cell` (:func:`experiments.core.verdict.half_unit`)."""
    return half_unit(cell.value, cell.digits)


def parse_cell(text, where: str) -> Cell:
    """A printed cell ``"<number>"`` or ``"<number> eta"``; :class:`ConfigError` naming `where` otherwise."""
    if not isinstance(text, str):
        raise ConfigError(f"{where}: expected the printed cell as a quoted string, got {text!r}")
    parts = text.split()
    if len(parts) not in (1, 2) or (len(parts) == 2 and parts[1] != "eta"):
        raise ConfigError(f"{where}: expected '<number>' or '<number> eta', got {text!r}")
    try:
        value = float(parts[0])
    except ValueError:
        raise ConfigError(f"{where}: {parts[0]!r} is not a number") from None
    if not np.isfinite(value) or not _NUMBER.match(parts[0]):
        raise ConfigError(f"{where}: {parts[0]!r} is not a number")
    return Cell(value, len(parts) == 2, text, significant_digits(parts[0]))


def load(path: str | Path) -> PublishedTable:
    """Read and check a published table (the module docstring's shape).

    Raises
    ------
    ConfigError
        One line naming the file and the key: an unknown or missing key, a scheme that is not registered, a row
        without its key or with a key given twice, a missing or malformed cell.
    """
    import curvature

    data = load_model(path, Published)
    columns, also = data.columns, data.also_compare
    for col, name in list(columns.items()) + [(c, s) for s, c in also.items()]:
        try:
            curvature.get_scheme(name)
        except ValueError as exc:
            raise ConfigError(f"{path}: columns.{col}: {exc}") from None
    for s, c in also.items():
        if c not in columns:
            raise ConfigError(f"{path}: also_compare.{s}: {c!r} is not one of the columns ({', '.join(columns)})")
    if not data.rows:
        raise ConfigError(f"{path}: rows: must not be empty")
    printed = list(data.quantities) + list(columns)
    out = PublishedTable(data.source, data.caption, data.key, list(data.quantities), dict(columns), dict(also))
    seen = set()
    for i, row in enumerate(data.rows):
        k = row.get(data.key)
        if isinstance(k, bool) or not isinstance(k, int) or k < 3:
            raise ConfigError(f"{path}: rows[{i}].{data.key}: expected an integer >= 3, got {k!r}")
        if k in seen:
            raise ConfigError(f"{path}: rows: duplicate {data.key} {k}")
        seen.add(k)
        unknown = [c for c in row if c != data.key and c not in printed]
        if unknown:
            raise ConfigError(f"{path}: rows[{i}].{unknown[0]}: not a column; valid: {', '.join(printed)}")
        for c in printed:
            if c not in row:
                raise ConfigError(f"{path}: rows[{i}].{c}: required key is missing")
            out.cells[(k, c)] = parse_cell(row[c], f"{path}: rows[{i}].{c}")
    return out


class CellTable(dict):
    """``{(row, scheme): {"value", "eta", "text"}}`` plus ``columns`` (the paper's schemes in its column order)."""

    columns: list = []


def cells_by_scheme(table: PublishedTable) -> CellTable:
    """Table 1's view: the scheme cells by ``(row, scheme)`` (quantities left out), rows in the file's order."""
    out = CellTable()
    for (k, c), cell in table.cells.items():
        if c in table.columns:
            out[(k, table.columns[c])] = {"value": cell.value, "eta": cell.eta, "text": cell.text}
    out.columns = list(dict.fromkeys(table.columns.values()))
    return out


def text_halfwidth(text: str) -> float:
    """:func:`halfwidth` of the printed cell `text` (``"3.3571e+01"``, ``"1.2903e+01 eta"``)."""
    return halfwidth(parse_cell(text, "published cell"))


#: The digits of a Table 2 frame built by hand (without ``attrs["halfwidths"]``): the paper prints 4.
FRAME_DIGITS = 4


def frame_halfwidth(frame: pd.DataFrame, row, column: str) -> float:
    """Half a unit of the last printed digit of ``frame.loc[row, column]`` (:func:`as_frame`'s ``halfwidths``; a
    frame built by hand is read as printed with :data:`FRAME_DIGITS` digits)."""
    h = frame.attrs.get("halfwidths", {}).get((row, column))
    return half_unit(float(frame.loc[row, column]), FRAME_DIGITS) if h is None else h


def as_frame(table: PublishedTable) -> pd.DataFrame:
    """Table 2's view: one row per key (sorted), the quantities then the printed columns as floats.

    ``attrs``: ``source``, ``columns`` (printed column -> scheme), ``columns_of`` (scheme -> its own column),
    ``compare`` (scheme -> the column it is compared with: its own, or ``also_compare``) and ``halfwidths``
    (``(row, column) -> h``).
    """
    printed = list(table.quantities) + list(table.columns)
    rows = [{table.key: k, **{c: table.cells[(k, c)].value for c in printed}} for k in table.row_keys]
    df = pd.DataFrame(rows).set_index(table.key).sort_index()
    df.attrs["source"] = table.source
    df.attrs["columns"] = dict(table.columns)
    df.attrs["columns_of"] = {s: c for c, s in table.columns.items()}
    df.attrs["compare"] = {**df.attrs["columns_of"], **table.also_compare}
    df.attrs["halfwidths"] = {key: halfwidth(cell) for key, cell in table.cells.items()}
    return df


def best_published(cells, estimates_of, estimates) -> tuple | None:
    """The paper's best scheme among `cells` (``(scheme, value, eta)`` of one row, in the paper's column order)
    whose scheme estimates `estimates` (``estimates_of(scheme)``; None: not comparable): ``(scheme, value, eta)``.

    A converging cell (``C eta``) beats every constant; among converging cells the smallest ``C``, among constants
    the smallest value; a tie goes to the paper's first column.  NaN cells are left out; None if no cell is left.
    """
    cands = [(0 if eta else 1, value, i, (name, value, eta)) for i, (name, value, eta) in enumerate(cells)
             if np.isfinite(value) and estimates_of(name) == estimates]
    return min(cands)[3] if cands else None
