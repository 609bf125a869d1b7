"""HTML tables of the report, narrow enough for a printed page.

:func:`table` writes a frame as it is; :func:`narrow_tables` keeps a wide one printable: a
few rows are transposed (one column per row, one row per quantity), many rows are split
into tables of at most :data:`PAGE_COLUMNS` columns, each repeating the rows' identifying
columns.
"""

from __future__ import annotations

import html

import numpy as np
import pandas as pd

__all__ = ["PAGE_COLUMNS", "UNIT_FORMATS", "formats", "narrow_tables", "table"]

# number formats by unit
UNIT_FORMATS = {"N": "{:,.0f}", "m": "{:,.3f}", "N m": "{:,.2f}", "rpm": "{:,.0f}",
                "W": "{:,.0f}", "J": "{:,.0f}", "rad/s": "{:,.1f}", "kg": "{:g}",
                "kg/m": "{:g}", "m/s^2": "{:g}", "-": "{:g}", "m^3": "{:,.0f}"}
#: the most columns a table has on a printed A4 page at the report's font size
PAGE_COLUMNS = 9
#: at most this many rows are transposed rather than split
TRANSPOSED_ROWS = 4


def formats(units: dict) -> dict:
    """Map each column to its number format, from its unit."""
    return {c: UNIT_FORMATS.get(u, "{:,.4g}") for c, u in units.items()}


def _cell(value, fmt="{:,.4g}") -> str:
    if isinstance(value, (bool, np.bool_)):
        return f"<td class='l'>{str(bool(value)).lower()}</td>"
    if isinstance(value, (float, np.floating)):
        return f"<td>{'-' if not np.isfinite(value) else fmt.format(value)}</td>"
    if value is None or value is pd.NA:
        return "<td>-</td>"
    if isinstance(value, (int, np.integer)):
        return f"<td>{value}</td>"
    return f"<td class='l'>{html.escape(str(value))}</td>"


def _head(name, units) -> str:
    unit = units.get(name)
    return f"<th>{html.escape(str(name))}" + (f" [{html.escape(unit)}]" if unit else "") \
        + "</th>"


def table(frame: pd.DataFrame, units: dict | None = None, fmt=None) -> str:
    """Write ``frame`` as one HTML table (units in the headers, numbers formatted)."""
    units = units or {}
    fmt = fmt or {}
    head = "".join(_head(c, units) for c in frame.columns)
    rows = ["<tr>" + "".join(_cell(r[c], fmt.get(c, "{:,.4g}")) for c in frame.columns)
            + "</tr>" for _, r in frame.iterrows()]
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>"


def narrow_tables(frame: pd.DataFrame, lead, units: dict | None = None, fmt=None) -> str:
    """Write ``frame`` so that a printed page holds it (see the module).

    ``lead``: the columns that name a row (e.g. ``design_id``, ``model``); they head each
    transposed column, or start each split table.
    """
    units = units or {}
    fmt = fmt or {}
    lead = [c for c in lead if c in frame]
    rest = [c for c in frame.columns if c not in lead]
    if len(frame.columns) <= PAGE_COLUMNS:
        return table(frame, units, fmt)
    if len(frame) <= TRANSPOSED_ROWS:
        names = [", ".join(f"{c} {r[c]}" for c in lead) for _, r in frame.iterrows()]
        head = "<th class='l'>quantity</th>" + "".join(
            f"<th>{html.escape(n)}</th>" for n in names)
        rows = []
        for c in rest:
            label = html.escape(c) + (f" [{html.escape(units[c])}]" if units.get(c) else "")
            rows.append(f"<tr><th class='l'>{label}</th>"
                        + "".join(_cell(v, fmt.get(c, "{:,.4g}")) for v in frame[c]) + "</tr>")
        return f"<table><tr>{head}</tr>{''.join(rows)}</table>"
    width = max(1, PAGE_COLUMNS - len(lead))
    return "".join(table(frame[lead + rest[i:i + width]], units, fmt)
                   for i in range(0, len(rest), width))
