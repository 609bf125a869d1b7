"""Pose files: CSV or parquet with columns ``x, y, z`` [m]."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["read_poses"]


def read_poses(path) -> np.ndarray:
    """Read poses (N, 3) [m] from a ``.csv`` or ``.parquet`` file with columns x, y, z.

    Other columns are ignored. A missing column, a non-numeric or non-finite value, or an
    empty file raises :class:`InputError` naming the file (and the row, for a bad value).
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".csv":
            frame = pd.read_csv(path, skipinitialspace=True)
        elif suffix in (".parquet", ".pq"):
            frame = pd.read_parquet(path)
        else:
            raise InputError(f"{path}: poses must be a .csv or .parquet file")
    except InputError:
        raise
    except Exception as exc:  # pandas/pyarrow parse errors of many kinds
        first = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        raise InputError(f"{path}: cannot read poses: {first}") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in ("x", "y", "z") if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)} (need x, y, z in m)")
    if len(frame) == 0:
        raise InputError(f"{path}: no poses")
    columns = []
    for c in ("x", "y", "z"):
        values = pd.to_numeric(frame[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            row = int(bad[0])
            raise InputError(f"{path}: row {row + 1}: {c} = {frame[c].iloc[row]!r} is not a "
                             "finite number [m]")
        columns.append(values)
    return np.ascontiguousarray(np.column_stack(columns))
