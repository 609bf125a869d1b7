"""Trajectory results: the parquet table and its MCAP twin (Foxglove opens it directly).

Cable speeds and accelerations are differentiated from the unstretched lengths sampled along
the path with ``numpy.gradient(..., edge_order=2)``: second-order central differences inside,
second-order one-sided differences at both ends (exact for lengths quadratic in time); a speed
within the differences' truncation error is 0 (a winch at rest holds). Where a sample is not
``ok`` its length is NaN, and so are the derivatives that touch it.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pyarrow as pa

from ..physics.robot import ANGLES, ROTATION
from ..solvers.status import LIMIT_NAMES, STATUS_NAMES
from .layout import temporary_path
from .parquet import by_column

__all__ = ["PER_CABLE", "cable_rates", "speed_resolution", "trajectory_table", "write_mcap"]

# per-cable column stem -> (unit, description)
PER_CABLE = {
    "horizontal": ("N", "horizontal tension H (constant along the cable)"),
    "vertical": ("N", "vertical pull V on the platform at the attachment (up positive)"),
    "tension_platform": ("N", "tension at the platform end"),
    "tension_exit": ("N", "tension at the exit (pulley) end"),
    "length": ("m", "unstretched length"),
    "stretched_length": ("m", "length under load (equal to length for inextensible cables)"),
    "lowest_z": ("m", "height of the cable's lowest point"),
    "speed": ("m/s", "cable speed dL/dt (of the unstretched length: what the winch reels)"),
    "acceleration": ("m/s^2", "cable acceleration d2L/dt2"),
    "epsilon": ("%", "Eq. (10): (T_platform catenary - straight) / straight, catenary rows"),
    "omega": ("%", "Eq. (11): (T_exit - T_platform) / T_platform, catenary rows"),
    "clearance": ("m", "smallest signed distance to the floor and the obstacles outside the "
                  "attachment radius (NaN without environment)"),
}


def cable_rates(t, length):
    """Cable speeds [m/s] and accelerations [m/s^2] from lengths (samples, m) at times t [s].

    A speed within its estimate's error (:func:`speed_resolution`) is 0: where a path starts
    or stops at rest, the one-sided difference gives a speed of that size and of either sign,
    which would decide whether the winch there motors or generates. The accelerations are
    differentiated from the speeds as estimated.
    """
    t = np.asarray(t, float)
    length = np.asarray(length, float)
    speed = np.gradient(length, t, axis=0, edge_order=2)
    acceleration = np.gradient(speed, t, axis=0, edge_order=2)
    return np.where(np.abs(speed) <= speed_resolution(t, length), 0.0, speed), acceleration


def speed_resolution(t, length):
    """Return the truncation error of :func:`cable_rates`' speeds [m/s], (samples, m).

    A second-order difference misses the derivative by about h^2 |J| / 6 inside and
    h^2 |J| / 3 at the ends (one-sided; exact for a length cubic in time), h the sample spacing
    [s] and J the length's third derivative, here each sample's largest third difference of
    the lengths (samples, m) [m] over the four-sample stencils that hold it; twice that
    leading-order term is returned (the next terms, and J's own estimate, add to it). A speed
    within it has no resolved sign: where a path starts or stops at rest, the one-sided
    estimate of a zero speed is of this size, of either sign.
    """
    t = np.asarray(t, float)
    length = np.asarray(length, float)
    n = t.shape[0]
    if n < 4:
        return np.zeros_like(length)
    step = np.diff(t)
    third = np.abs(np.diff(length, 3, axis=0)) / (step[: n - 3, None] ** 3)
    jerk = np.zeros_like(length)
    for k in range(4):
        jerk[k:k + n - 3] = np.fmax(jerk[k:k + n - 3], third)
    error = 2.0 * np.gradient(t)[:, None] ** 2 * jerk / 6.0
    error[[0, -1]] *= 2.0
    return error


# motion column -> (Motion attribute, component, unit, description); the angular ones only
# for a rigid platform
MOTION = {
    "ax": ("acceleration", 0, "m/s^2", "platform acceleration, x (of the reference point)"),
    "ay": ("acceleration", 1, "m/s^2", "platform acceleration, y (of the reference point)"),
    "az": ("acceleration", 2, "m/s^2", "platform acceleration, z (of the reference point)"),
}
ANGULAR = {
    "wx": ("omega", 0, "rad/s", "platform angular velocity, x (world frame)"),
    "wy": ("omega", 1, "rad/s", "platform angular velocity, y (world frame)"),
    "wz": ("omega", 2, "rad/s", "platform angular velocity, z (world frame)"),
    "alpha_x": ("alpha", 0, "rad/s^2", "platform angular acceleration, x (world frame)"),
    "alpha_y": ("alpha", 1, "rad/s^2", "platform angular acceleration, y (world frame)"),
    "alpha_z": ("alpha", 2, "rad/s^2", "platform angular acceleration, z (world frame)"),
}


def trajectory_table(name, design_id, values, units, t, results, motion,
                     dynamics=True) -> pa.Table:
    """Rows of one trajectory x design, every model of ``results`` (model -> TensionResult).

    ``motion`` (:class:`~explorer.physics.motion.Motion`) gives the acceleration columns, the
    path's kinematics; ``dynamics`` says whether the samples were solved with them (the
    ``dynamics`` column).
    """
    columns = {}
    meta = {}

    def add(col, array, unit, description, typ=None):
        columns[col] = pa.array(array, type=typ)
        meta[col] = {"unit": unit, "description": description}

    straight = results.get("straight")
    blocks = []
    for model, res in results.items():
        n = len(t)
        speed, accel = cable_rates(t, res.length)
        eps = np.full_like(res.length, np.nan)
        omega = np.full_like(res.length, np.nan)
        if model == "catenary":
            omega = 100.0 * (res.tension_exit - res.tension_platform) / res.tension_platform
            if straight is not None:
                eps = 100.0 * (res.tension_platform - straight.tension_platform) \
                    / straight.tension_platform
        blocks.append((model, n, res, speed, accel, eps, omega))
    total = sum(b[1] for b in blocks)
    m = blocks[0][2].length.shape[1]
    add("trajectory", [name] * total, "", "trajectory name", pa.string())
    add("design_id", np.full(total, design_id, dtype=np.int32), "",
        "index of the design point in the grid's cartesian product")
    for key, v in values.items():
        add(key, np.full(total, v, dtype=float), units[key], f"grid key {key}")
    add("model", [b[0] for b in blocks for _ in range(b[1])], "", "cable model", pa.string())
    add("t", np.concatenate([t for _ in blocks]), "s", "time from the path's start")
    for k, axis in enumerate("xyz"):
        add(axis, np.concatenate([b[2].poses[:, k] for b in blocks]), "m",
            f"platform position, {axis}")
    if blocks[0][2].poses.shape[1] == 6:
        for k, angle in enumerate(ANGLES):
            add(angle, np.concatenate([b[2].poses[:, 3 + k] for b in blocks]), "rad",
                f"platform orientation, {angle} ({ROTATION})")
    rigid = blocks[0][2].poses.shape[1] == 6
    for col, (attr, k, unit, description) in {**MOTION, **(ANGULAR if rigid else {})}.items():
        add(col, np.tile(getattr(motion, attr)[:, k], len(blocks)), unit, description)
    add("dynamics", np.full(total, bool(dynamics)), "",
        "solved with the platform's inertia (d'Alembert); false: quasi-statically")
    status = np.concatenate([b[2].status for b in blocks]).astype(np.int8)
    columns["status"] = pa.DictionaryArray.from_arrays(pa.array(status), pa.array(STATUS_NAMES))
    meta["status"] = {"unit": "", "description": "solver status"}
    add("feasible", status == 0, "", "status is ok")
    limit = np.concatenate([b[2].limit for b in blocks]).astype(np.int8)
    columns["limit"] = pa.DictionaryArray.from_arrays(pa.array(limit), pa.array(LIMIT_NAMES))
    meta["limit"] = {"unit": "", "description": "why the sample fails, or the bound that binds "
                     "most at its optimum (docs/physics.md §9)"}
    add("limit_cable", np.concatenate([b[2].limit_cable for b in blocks]).astype(np.int16), "",
        "the limit's cable, 1-based (0: no single cable)")
    add("cable_gap", np.concatenate([b[2].cable_gap for b in blocks]), "m",
        "smallest distance between two cables' curves (NaN unless environment.cable_gap)")
    sources = {"horizontal": lambda b: b[2].horizontal, "vertical": lambda b: b[2].vertical,
               "tension_platform": lambda b: b[2].tension_platform,
               "tension_exit": lambda b: b[2].tension_exit,
               "length": lambda b: b[2].length,
               "stretched_length": lambda b: b[2].stretched_length,
               "lowest_z": lambda b: b[2].lowest_z, "speed": lambda b: b[3],
               "acceleration": lambda b: b[4], "epsilon": lambda b: b[5],
               "omega": lambda b: b[6], "clearance": lambda b: b[2].clearance}
    for stem, (unit, description) in PER_CABLE.items():
        stacked = by_column(np.concatenate([sources[stem](b) for b in blocks]))
        for i in range(m):
            add(f"{stem}_{i + 1}", stacked[i], unit, f"cable {i + 1}: {description}")
    fields = [pa.field(k, a.type, metadata=meta[k]) for k, a in columns.items()]
    return pa.Table.from_arrays(list(columns.values()), schema=pa.schema(fields))


def _json_number(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v


def message_schema(m: int, rigid: bool = False) -> dict:
    """JSON Schema of one MCAP message (SI units in the descriptions).

    A rigid platform's messages also carry ``roll, pitch, yaw`` [rad] and the angular
    velocity and acceleration.
    """
    per_cable = {"type": "array", "minItems": m, "maxItems": m,
                 "items": {"type": ["number", "null"]}}
    props = {"t": {"type": "number", "description": "time from the path's start [s]"},
             "x": {"type": "number", "description": "platform x [m]"},
             "y": {"type": "number", "description": "platform y [m]"},
             "z": {"type": "number", "description": "platform z [m]"},
             **({a: {"type": "number", "description": f"platform {a} [rad], "
                     f"{ROTATION}"} for a in ANGLES} if rigid else {}),
             **{c: {"type": "number", "description": f"{d} [{u}]"}
                for c, (_, _, u, d) in {**MOTION, **(ANGULAR if rigid else {})}.items()},
             "dynamics": {"type": "boolean", "description": "solved with the platform's "
                          "inertia; false: quasi-statically"},
             "feasible": {"type": "boolean"},
             "status": {"type": "string", "enum": list(STATUS_NAMES)},
             "limit": {"type": "string", "enum": list(LIMIT_NAMES),
                       "description": "why the sample fails, or the bound that binds most"},
             "limit_cable": {"type": "integer", "description": "the limit's cable, 1-based "
                             "(0: no single cable)"},
             "cable_gap": {"type": ["number", "null"], "description": "smallest distance "
                           "between two cables' curves [m] (null unless environment.cable_gap "
                           "is set, or when no two cables approach)"}}
    for stem, (unit, description) in PER_CABLE.items():
        if stem in ("epsilon", "omega"):
            continue
        props[stem] = dict(per_cable, description=f"{description}, per cable [{unit}]")
    return {"type": "object", "title": "explorer.TrajectorySample", "properties": props,
            "required": list(props)}


MCAP_BATCH_ROWS = 10_000      # rows turned into Python objects at once


def write_mcap(table: pa.Table, path, m: int, metadata: dict, attachments=()) -> int:
    """Write ``table`` (trajectory rows) as MCAP; returns the number of channels.

    One channel per (trajectory, design_id, model), topic ``/<trajectory>/<design_id>/<model>``,
    schema encoding ``jsonschema``, message encoding ``json``; log time = sample time in ns from
    the path's start; a missing value is ``null``. ``metadata`` (str -> str) goes in a Metadata
    record named ``provenance``; ``attachments`` are ``(name, media type, bytes)``. Written via
    a dot-prefixed temporary and ``os.replace``.
    """
    from mcap.well_known import SchemaEncoding
    from mcap.writer import CompressionType, Writer

    path = Path(path)
    tmp = temporary_path(path)
    names = set(table.column_names)
    rigid = all(a in names for a in ANGLES)
    stems = [stem for stem in PER_CABLE if stem not in ("epsilon", "omega")]
    motion = [c for c in {**MOTION, **ANGULAR} if c in names]
    channels = {}
    try:
        with open(tmp, "wb") as fh:
            writer = Writer(fh, compression=CompressionType.ZSTD)
            writer.start(profile="", library="cdpr-explorer")
            schema_id = writer.register_schema(
                name="explorer.TrajectorySample", encoding=SchemaEncoding.JSONSchema,
                data=json.dumps(message_schema(m, rigid)).encode())
            writer.add_metadata("provenance", {str(k): str(v) for k, v in metadata.items()})
            for name, media, blob in attachments:
                writer.add_attachment(create_time=0, log_time=0, name=name, media_type=media,
                                      data=blob)
            sequence = {}
            # a batch at a time: Python objects for every row at once would take ~4 kB a row
            for batch in table.to_batches(max_chunksize=MCAP_BATCH_ROWS):
                data = batch.to_pydict()
                per_cable = {stem: [data[f"{stem}_{i + 1}"] for i in range(m)]
                             for stem in stems}
                _add_messages(writer, data, batch.num_rows, schema_id, channels, sequence,
                              rigid, motion, per_cable)
            writer.finish()
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return len(channels)


def _add_messages(writer, data, n, schema_id, channels, sequence, rigid, motion, per_cable):
    """Add the messages of one batch of rows (``data``: its columns as lists)."""
    from mcap.well_known import MessageEncoding

    for r in range(n):
        topic = f"/{data['trajectory'][r]}/{data['design_id'][r]}/{data['model'][r]}"
        if topic not in channels:
            channels[topic] = writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.JSON, schema_id=schema_id,
                metadata={"units": "SI"})
            sequence[topic] = 0
        msg = {"t": data["t"][r], "x": data["x"][r], "y": data["y"][r], "z": data["z"][r]}
        if rigid:
            for a in ANGLES:
                msg[a] = data[a][r]
        for c in motion:
            msg[c] = data[c][r]
        msg["dynamics"] = bool(data["dynamics"][r])
        msg["feasible"] = bool(data["feasible"][r])
        msg["status"] = data["status"][r]
        msg["limit"] = data["limit"][r]
        msg["limit_cable"] = int(data["limit_cable"][r])
        msg["cable_gap"] = _json_number(data["cable_gap"][r])
        for stem, cols in per_cable.items():
            msg[stem] = [_json_number(c[r]) for c in cols]
        t_ns = int(round(data["t"][r] * 1e9))
        writer.add_message(channel_id=channels[topic], log_time=t_ns, publish_time=t_ns,
                           sequence=sequence[topic],
                           data=json.dumps(msg, separators=(",", ":"),
                                           allow_nan=False).encode())
        sequence[topic] += 1
