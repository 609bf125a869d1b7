"""CSV copies of a study's tables, and the one file that gives their columns' units.

A CSV header holds names only, and the CSV files keep the parquet files' column names (so
that a filter written for one works on the other). The units and descriptions, which the
parquet files carry in each field's metadata, go to ``DIR/columns.csv``: one row per CSV
file and column (``file, column, unit, description``), rewritten whenever one of those
files is.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import pyarrow as pa

from .layout import COLUMNS_CSV, temporary_path

__all__ = ["write_csv"]

_FIELDS = ("file", "column", "unit", "description")


def _meta(field: pa.Field, key: bytes) -> str:
    return ((field.metadata or {}).get(key) or b"").decode()


def write_csv(table: pa.Table, path) -> None:
    """Write ``table`` to the CSV ``path`` and its columns to ``columns.csv`` beside it.

    Both through a dot-prefixed temporary and ``os.replace``; the rows of ``columns.csv``
    for other files are kept.
    """
    path = Path(path)
    tmp = temporary_path(path)
    table.to_pandas().to_csv(tmp, index=False)
    os.replace(tmp, path)
    columns = path.parent / COLUMNS_CSV
    rows = []
    if columns.exists():
        with open(columns, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh) if r.get("file") != path.name]
    rows += [{"file": path.name, "column": f.name, "unit": _meta(f, b"unit"),
              "description": _meta(f, b"description")} for f in table.schema]
    tmp = temporary_path(columns)
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=_FIELDS)
        writer.writeheader()
        writer.writerows(sorted(rows, key=lambda r: r["file"]))
    os.replace(tmp, columns)
