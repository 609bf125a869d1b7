"""Robot files (YAML; JSON is YAML too) -> :class:`explorer.physics.Robot`.

The contract::

    name: liu-qiu-2015-camera-robot
    gravity: 9.8            # m/s^2, optional, default 9.80665
    platform:
      mass: 50.0            # kg
    cable:
      density: 0.188        # kg/m
      min_tension: 10.0     # N
      max_tension: 10000.0  # N
    exits:                  # one [x, y, z] per cable, m
      - [0, 0, 23]
      - ...

``cable`` may also be a list with one such mapping per exit, for frames with different ropes
or winches.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from ..errors import InputError
from ..physics.robot import STANDARD_GRAVITY, Robot

__all__ = ["load_robot", "read_yaml", "robot_from_mapping"]

_TOP = {"name", "gravity", "platform", "cable", "exits"}
_PLATFORM = {"mass"}
_CABLE = {"density", "min_tension", "max_tension"}


def read_yaml(path) -> object:
    """Parse a YAML (or JSON) file; errors name the file and, for syntax, the line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read ({exc.__class__.__name__})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"{path}:{where}: invalid YAML: {problem}") from None


def _number(where, key, value, unit, *, positive=False, non_negative=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{where}{key} must be a number [{unit}], got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{where}{key} must be finite [{unit}], got {value!r}")
    if positive and v <= 0:
        raise InputError(f"{where}{key} must be > 0 {unit}, got {value!r}")
    if non_negative and v < 0:
        raise InputError(f"{where}{key} must be >= 0 {unit}, got {value!r}")
    return v


def _checked_mapping(where, name, section, allowed):
    """Check that ``section`` is a mapping holding exactly the keys ``allowed``."""
    if not isinstance(section, dict):
        raise InputError(f"{where}{name} must be a mapping, got {type(section).__name__}")
    unknown = sorted(set(map(str, section)) - allowed)
    if unknown:
        raise InputError(f"{where}unknown key '{name}.{unknown[0]}' (allowed: "
                         f"{', '.join(sorted(allowed))})")
    for k in sorted(allowed):
        if k not in section:
            raise InputError(f"{where}missing key '{name}.{k}'")
    return section


def _section(where, data, key, allowed):
    if key not in data:
        raise InputError(f"{where}missing key '{key}'")
    return _checked_mapping(where, key, data[key], allowed)


def _rope(where, name, section):
    """Validate one rope mapping: (density [kg/m], min_tension [N], max_tension [N])."""
    _checked_mapping(where, name, section, _CABLE)
    density = _number(where, f"{name}.density", section["density"], "kg/m", positive=True)
    tmin = _number(where, f"{name}.min_tension", section["min_tension"], "N", non_negative=True)
    tmax = _number(where, f"{name}.max_tension", section["max_tension"], "N", positive=True)
    if tmax <= tmin:
        raise InputError(f"{where}{name}.max_tension ({tmax:g} N) must be above "
                         f"{name}.min_tension ({tmin:g} N)")
    return density, tmin, tmax


def robot_from_mapping(data, source: str = "robot") -> Robot:
    """Validate a robot mapping (as loaded from YAML) and build the Robot.

    Every error raises :class:`InputError` naming ``source`` and the key path.
    """
    where = f"{source}: "
    if not isinstance(data, dict):
        raise InputError(f"{where}a robot file must be a mapping of keys, got "
                         f"{type(data).__name__}")
    unknown = sorted(set(map(str, data)) - _TOP)
    if unknown:
        raise InputError(f"{where}unknown key '{unknown[0]}' (allowed: {', '.join(sorted(_TOP))})")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise InputError(f"{where}name must be a non-empty string, got {name!r}")
    gravity = _number(where, "gravity", data.get("gravity", STANDARD_GRAVITY), "m/s^2",
                      positive=True)
    platform = _section(where, data, "platform", _PLATFORM)
    mass = _number(where, "platform.mass", platform["mass"], "kg", positive=True)
    if "exits" not in data:
        raise InputError(f"{where}missing key 'exits'")
    exits = data["exits"]
    if not isinstance(exits, list):
        raise InputError(f"{where}exits must be a list of [x, y, z] points [m]")
    if len(exits) < 3:
        raise InputError(f"{where}exits must hold at least 3 points, got {len(exits)}")
    points = []
    for i, point in enumerate(exits):
        if not isinstance(point, list) or len(point) != 3:
            raise InputError(f"{where}exits[{i}] must be [x, y, z] in m, got {point!r}")
        points.append([_number(where, f"exits[{i}][{j}]", v, "m") for j, v in enumerate(point)])
    for i in range(len(points)):
        for j in range(i):
            if points[i] == points[j]:
                raise InputError(f"{where}exits[{i}] repeats exits[{j}]")
    if "cable" not in data:
        raise InputError(f"{where}missing key 'cable'")
    if isinstance(data["cable"], list):
        # one rope per exit: frames with different ropes or winches
        ropes = data["cable"]
        if len(ropes) != len(points):
            raise InputError(f"{where}cable lists {len(ropes)} ropes for {len(points)} exits "
                             "(one per exit, or a single mapping for all)")
        values = [_rope(where, f"cable[{i}]", r) for i, r in enumerate(ropes)]
    else:
        values = [_rope(where, "cable", data["cable"])]
    density = [v[0] for v in values]
    tmin = [v[1] for v in values]
    tmax = [v[2] for v in values]
    if len(values) == 1:
        density, tmin, tmax = density[0], tmin[0], tmax[0]
    try:
        return Robot(exit_points=points, platform_mass=mass, cable_density=density,
                     min_tension=tmin, max_tension=tmax, gravity=gravity, name=name)
    except ValueError as exc:
        raise InputError(f"{where}{exc}") from None


def load_robot(path) -> Robot:
    """Read and validate a robot file (YAML or JSON)."""
    return robot_from_mapping(read_yaml(path), str(path))
