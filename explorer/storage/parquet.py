"""Parquet tables of solve results: columns, units, format version, atomic writes.

A result table has, in input order, the columns ``x, y, z`` [m] (then ``roll, pitch, yaw``
[rad] for a rigid platform), ``status`` (a name from
:mod:`explorer.solvers.status`), ``feasible`` (status is ``ok``), ``residual`` [N],
``iterations``, ``limit`` (a name from :data:`explorer.solvers.status.LIMIT_NAMES`: why the
pose fails or what binds at its optimum), ``limit_cable`` (1-based, 0: no single cable) and
``cable_gap`` [m] (smallest distance between two cables; NaN unless the environment sets it),
and, for each cable ``i = 1..m``, ``horizontal_i``, ``vertical_i``, ``tension_platform_i``,
``tension_exit_i`` [N], ``length_i`` (unstretched) [m], ``lowest_z_i`` [m],
``stretched_length_i`` [m] (equal to ``length_i`` for inextensible cables) and
``clearance_i`` [m] (signed distance to the floor and the obstacles; NaN without environment).
Each field carries its unit in the field metadata (key ``unit``) and is declared non-nullable
(undefined values are NaN, never null); the schema metadata carries
``explorer.format_version`` and the provenance given by the writer.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..physics.robot import ANGLES, ROTATION
from ..solvers.result import PER_CABLE
from ..solvers.status import LIMIT_NAMES, STATUS_NAMES
from .layout import FORMAT_VERSION, VERSION_KEY, temporary_path

__all__ = ["FORMAT_VERSION", "PER_CABLE", "atomic_write_table", "by_column", "column_field",
           "read_table", "result_table", "write_parquet"]

def column_field(name, array, unit, description):
    """Return a column's field: unit and description in its metadata, declared without nulls.

    No result column holds a null (a value that is not defined is NaN, or a status or limit
    name); declaring so spares the writer the definition levels of every column, a third of
    its time (0.47 against 0.32 us per camera-robot row with snappy).
    """
    meta = {"unit": unit, "description": description}
    return pa.field(name, array.type, nullable=False, metadata=meta), array


def by_column(array: np.ndarray) -> np.ndarray:
    """Return the columns of a 2-D array as the contiguous rows of one array (a view if so).

    One transposing copy of an (N, m) row-major array in place of m strided column copies:
    a camera robot's 10^5-row chunk table takes 2.8 instead of 3.1 ms.
    """
    return np.ascontiguousarray(array.T)


def result_table(result, provenance: dict | None = None) -> pa.Table:
    """Arrow table of a :class:`~explorer.solvers.TensionResult` (see the module notes)."""
    fields, arrays = [], []

    def add(name, values, unit, description):
        f, a = column_field(name, values, unit, description)
        fields.append(f)
        arrays.append(a)

    poses = by_column(result.poses)
    for k, axis in enumerate("xyz"):
        add(axis, pa.array(poses[k]), "m", f"platform position, {axis}")
    if len(poses) == 6:
        for k, angle in enumerate(ANGLES):
            add(angle, pa.array(poses[3 + k]), "rad",
                f"platform orientation, {angle} ({ROTATION})")
    status = pa.DictionaryArray.from_arrays(pa.array(result.status.astype(np.int8)),
                                            pa.array(STATUS_NAMES))
    add("status", status, "", "solver status: " + ", ".join(STATUS_NAMES))
    add("feasible", pa.array(result.status == 0), "", "status is ok")
    add("residual", pa.array(result.residual), "N", "largest equilibrium residual")
    add("iterations", pa.array(result.iterations.astype(np.int32)), "", "solver iterations")
    limit = pa.DictionaryArray.from_arrays(pa.array(result.limit.astype(np.int8)),
                                           pa.array(LIMIT_NAMES))
    add("limit", limit, "", "why the pose fails, or the bound that binds most at its "
        "optimum: " + ", ".join(LIMIT_NAMES))
    add("limit_cable", pa.array(result.limit_cable.astype(np.int16)), "",
        "the limit's cable, 1-based (0: no single cable)")
    add("cable_gap", pa.array(result.cable_gap), "m", "smallest distance between two cables' "
        "curves (NaN unless environment.cable_gap is set)")
    m = result.horizontal.shape[1]
    for stem, (attr, unit, description) in PER_CABLE.items():
        values = by_column(getattr(result, attr))
        for i in range(m):
            add(f"{stem}_{i + 1}", pa.array(values[i]), unit, f"cable {i + 1}: {description}")
    meta = {VERSION_KEY: FORMAT_VERSION.encode()}
    meta[b"explorer.model"] = result.model.encode()
    meta[b"explorer.objective"] = result.objective.encode()
    meta[b"explorer.method"] = result.method.encode()
    if provenance:
        meta[b"explorer.provenance"] = json.dumps(provenance, sort_keys=True).encode()
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=meta))


#: columns of continuous solver output: where every row is ok they shrink by less than 0.1 %
#: under snappy (800.2 against 800.1 kB for 10^5 doubles), so such tables store them
#: uncompressed, which spares the compressor's pass over 90 % of a chunk's bytes; a row that
#: is not ok holds NaN there, which snappy does shrink (all NaN: 38 kB)
_INCOMPRESSIBLE = re.compile(r"(horizontal|vertical|tension_platform|tension_exit|length"
                             r"|stretched_length)_\d+")


def write_parquet(table: pa.Table, where) -> None:
    """Write ``table`` to ``where`` (a path or a writable buffer) as every explorer file is.

    Dictionary encoding is kept for the status-like columns only: for float columns it costs
    time and gains nothing. Snappy, not zstd: solver output compresses by about 10 % either
    way, and zstd triples the write time; in a table whose rows are all ok (its ``feasible``
    column all true) the continuous solver columns go uncompressed (:data:`_INCOMPRESSIBLE`).
    No column statistics: nothing reads them.
    """
    import pyarrow.compute as pc

    dictionary_columns = [f.name for f in table.schema
                          if pa.types.is_dictionary(f.type) or pa.types.is_string(f.type)]
    all_ok = ("feasible" in table.column_names and table.num_rows > 0
              and bool(pc.all(table["feasible"]).as_py()))
    compression = {name: "none" if all_ok and _INCOMPRESSIBLE.fullmatch(name) else "snappy"
                   for name in table.column_names}
    pq.write_table(table, where, compression=compression, use_dictionary=dictionary_columns,
                   write_statistics=False)


def atomic_write_table(table: pa.Table, path) -> None:
    """Write ``table`` to ``path`` via a dot-prefixed temporary file and ``os.replace``.

    A reader never sees a half-written file under the final name; dataset readers skip the
    dot-prefixed temporary. The temporary is synced to disk before it is renamed, so that
    after a power loss a file under its final name is whole. Options: :func:`write_parquet`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_path(path)
    try:
        write_parquet(table, tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_table(path):
    """Read an explorer parquet file or dataset to pandas, refusing unknown format versions."""
    import pandas as pd

    path = Path(path)
    schema = pq.read_schema(path) if path.is_file() else None
    if schema is None:
        import pyarrow.dataset as ds

        schema = ds.dataset(path, format="parquet").schema
    version = (schema.metadata or {}).get(VERSION_KEY)
    if version is None:
        raise InputError(f"{path}: not an explorer table (no format version)")
    if version.decode() != FORMAT_VERSION:
        raise InputError(f"{path}: format version {version.decode()} is not one this "
                         f"explorer reads ({FORMAT_VERSION})")
    return pd.read_parquet(path)
