"""Robot files (YAML; JSON is YAML too) -> :class:`explorer.physics.Robot`.

The contract::

    name: liu-qiu-2015-camera-robot
    gravity: 9.8            # m/s^2, optional, default 9.80665
    platform:
      mass: 50.0            # kg
      # optional:
      wrench: [0, 0, 0, 0, 0, 0]   # [Fx, Fy, Fz] N, [Mx, My, Mz] N m: world frame, at the
                                   # reference point, besides gravity (moments: rigid only)
      attachments:          # rigid platform (6 DOF): one body-frame [x, y, z] per exit, m
        - [-0.5, -0.5, 0.5]
        - ...
      centre_of_mass: [0, 0, 0]    # body frame, m (rigid only; default the reference point)
      inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]  # kg m^2, about the centre of mass, body
                                   # frame, Ixy = -∫ x y dm (rigid only; positive definite;
                                   # needed on trajectories that turn the platform)
    cable:
      density: 0.188        # kg/m
      min_tension: 10.0     # N
      max_tension: 10000.0  # N
      stiffness: 2.0e7      # N, axial stiffness EA; optional, absent or null: inextensible
    exits:                  # one [x, y, z] per cable, m
      - [0, 0, 23]
      - ...
    environment:            # optional: what the cables must keep clear of
      floor: 0.0            # m, height of the ground (z)
      clearance: 1.0        # m, smallest allowed distance from a cable to the floor and obstacles
      attachment_radius: 1.0  # m, optional (default: clearance): the cable within this
                              # distance of either end (attachment, exit) is exempt
      cable_gap: 0.1        # m, optional (default: not checked): the smallest allowed
                            # distance between any two cables' curves
      obstacles:            # optional axis-aligned boxes, m
        - name: north-stand
          min: [0, -12, 0]
          max: [125, 0, 18]

``cable`` may also be a list with one such mapping per exit, for frames with different ropes
or winches. With ``platform.attachments`` the poses are ``x, y, z, roll, pitch, yaw`` (m, rad):
the platform's reference point and ``R = Rz(yaw) Ry(pitch) Rx(roll)``, see
:func:`explorer.physics.geometry.rotation` (docs/physics.md §4).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import yaml

from ..errors import InputError
from ..physics.robot import STANDARD_GRAVITY, Environment, Obstacle, Robot

__all__ = ["environment_to_mapping", "load_robot", "read_yaml", "robot_from_mapping"]

_TOP = {"name", "gravity", "platform", "cable", "exits", "environment"}
_PLATFORM = {"mass"}
_PLATFORM_OPTIONAL = {"attachments", "centre_of_mass", "inertia", "wrench"}
_CABLE = {"density", "min_tension", "max_tension"}
_CABLE_OPTIONAL = {"stiffness"}
_ENVIRONMENT = {"floor", "clearance"}
_ENVIRONMENT_OPTIONAL = {"attachment_radius", "cable_gap", "obstacles"}
_OBSTACLE = {"name", "min", "max"}


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading ``2.6e6`` as a float as YAML 1.2 does (1.1: a string).

    It refuses a key given twice in one mapping: PyYAML keeps the last one silently, and a
    second ``safety_factor`` would size the ropes with a value nobody meant.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self._own_keys_checked = set()

    def flatten_mapping(self, node):
        """Check a mapping's own keys, then merge as PyYAML does (it merges in place).

        A key given twice is refused, and so is a second ``<<`` in one mapping (PyYAML keeps
        the last; ``<<: [*a, *b]`` merges several); keys a merge brings in may be given again,
        which is what a merge is for. Each mapping is checked once, before its merge: a
        merged mapping's node holds the merged keys afterwards.
        """
        if id(node) not in self._own_keys_checked:
            self._own_keys_checked.add(id(node))
            seen, merge = {}, None
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    if merge is not None:
                        raise yaml.constructor.ConstructorError(
                            None, None, f"'<<' given twice in one mapping (first on line "
                            f"{merge.line + 1}; merge several with <<: [*a, *b])",
                            key_node.start_mark)
                    merge = key_node.start_mark
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node.start_mark)
                except TypeError:
                    continue                        # unhashable: PyYAML's own error follows
                if first is not key_node.start_mark:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key {key!r} given twice (first on line {first.line + 1})",
                        key_node.start_mark)
        super().flatten_mapping(node)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                   |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                   |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                   |[-+]?\.(?:inf|Inf|INF)
                   |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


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
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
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


def _checked_mapping(where, name, section, required, optional=frozenset()):
    """Check that ``section`` is a mapping holding the keys ``required`` and no unknown key."""
    if not isinstance(section, dict):
        raise InputError(f"{where}{name} must be a mapping, got {type(section).__name__}")
    allowed = set(required) | set(optional)
    unknown = sorted(set(map(str, section)) - allowed)
    if unknown:
        raise InputError(f"{where}unknown key '{name}.{unknown[0]}' (allowed: "
                         f"{', '.join(sorted(allowed))})")
    for k in sorted(required):
        if k not in section:
            raise InputError(f"{where}missing key '{name}.{k}'")
    return section


def _section(where, data, key, required, optional=frozenset()):
    if key not in data:
        raise InputError(f"{where}missing key '{key}'")
    return _checked_mapping(where, key, data[key], required, optional)


def _points(where, name, value, count=None):
    """Validate a list of [x, y, z] points [m]."""
    if not isinstance(value, list):
        raise InputError(f"{where}{name} must be a list of [x, y, z] points [m]")
    if count is not None and len(value) != count:
        raise InputError(f"{where}{name} lists {len(value)} points for {count} exits (one "
                         "per exit)")
    points = []
    for i, point in enumerate(value):
        if not isinstance(point, list) or len(point) != 3:
            raise InputError(f"{where}{name}[{i}] must be [x, y, z] in m, got {point!r}")
        points.append([_number(where, f"{name}[{i}][{j}]", v, "m") for j, v in enumerate(point)])
    return points


def _vector(where, name, value, size, unit):
    if not isinstance(value, list) or len(value) != size:
        raise InputError(f"{where}{name} must be a list of {size} numbers [{unit}], got "
                         f"{value!r}")
    return [_number(where, f"{name}[{j}]", v, unit) for j, v in enumerate(value)]


def _rope(where, name, section):
    """Validate one rope mapping: (density [kg/m], min_tension [N], max_tension [N], EA [N])."""
    _checked_mapping(where, name, section, _CABLE, _CABLE_OPTIONAL)
    density = _number(where, f"{name}.density", section["density"], "kg/m", positive=True)
    tmin = _number(where, f"{name}.min_tension", section["min_tension"], "N", non_negative=True)
    tmax = _number(where, f"{name}.max_tension", section["max_tension"], "N", positive=True)
    if tmax <= tmin:
        raise InputError(f"{where}{name}.max_tension ({tmax:g} N) must be above "
                         f"{name}.min_tension ({tmin:g} N)")
    stiffness = section.get("stiffness")
    stiffness = math.inf if stiffness is None else _number(where, f"{name}.stiffness",
                                                           stiffness, "N", positive=True)
    return density, tmin, tmax, stiffness


def _environment(where, section) -> Environment:
    """Validate the ``environment`` section: floor, clearance, cable gap [m], obstacles (m)."""
    _checked_mapping(where, "environment", section, _ENVIRONMENT, _ENVIRONMENT_OPTIONAL)
    floor = _number(where, "environment.floor", section["floor"], "m")
    clearance = _number(where, "environment.clearance", section["clearance"], "m",
                        non_negative=True)
    radius = section.get("attachment_radius")
    if radius is not None:
        radius = _number(where, "environment.attachment_radius", radius, "m",
                         non_negative=True)
    gap = section.get("cable_gap")
    if gap is not None:
        gap = _number(where, "environment.cable_gap", gap, "m", non_negative=True)
    raw = section.get("obstacles")
    raw = [] if raw is None else raw
    if not isinstance(raw, list):
        raise InputError(f"{where}environment.obstacles must be a list of boxes "
                         f"({{name, min, max}} in m), got {type(raw).__name__}")
    obstacles, seen = [], {}
    for i, item in enumerate(raw):
        key = f"environment.obstacles[{i}]"
        _checked_mapping(where, key, item, _OBSTACLE)
        name = item["name"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}{key}.name must be a non-empty string, got {name!r}")
        if name in seen:
            raise InputError(f"{where}{key} ({name!r}): name is used twice (also "
                             f"environment.obstacles[{seen[name]}])")
        seen[name] = i
        lo = _vector(where, f"{key}.min", item["min"], 3, "m")
        hi = _vector(where, f"{key}.max", item["max"], 3, "m")
        if any(a > b for a, b in zip(lo, hi)):
            raise InputError(f"{where}{key} ({name!r}): min must be <= max in every axis, got "
                             f"min {lo}, max {hi}")
        obstacles.append(Obstacle(name=name, minimum=lo, maximum=hi))
    return Environment(floor=floor, clearance=clearance, attachment_radius=radius,
                       obstacles=tuple(obstacles), cable_gap=gap)


def environment_to_mapping(environment: Environment | None) -> dict | None:
    """Write an environment back as the robot file's ``environment`` section (None: none).

    ``attachment_radius`` appears only when it was given, so that a re-read environment
    still follows its clearance, and ``cable_gap`` only when it is checked;
    ``robot_from_mapping`` of the result gives an equal one.
    """
    if environment is None:
        return None
    out = {"floor": environment.floor, "clearance": environment.clearance}
    if environment.attachment_radius is not None:
        out["attachment_radius"] = environment.attachment_radius
    if environment.cable_gap is not None:
        out["cable_gap"] = environment.cable_gap
    if environment.obstacles:
        out["obstacles"] = [{"name": ob.name, "min": ob.minimum.tolist(),
                             "max": ob.maximum.tolist()} for ob in environment.obstacles]
    return out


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
    platform = _section(where, data, "platform", _PLATFORM, _PLATFORM_OPTIONAL)
    mass = _number(where, "platform.mass", platform["mass"], "kg", positive=True)
    if "exits" not in data:
        raise InputError(f"{where}missing key 'exits'")
    points = _points(where, "exits", data["exits"])
    if len(points) < 3:
        raise InputError(f"{where}exits must hold at least 3 points, got {len(points)}")
    wrench = [0.0] * 6
    if "wrench" in platform:
        wrench = _vector(where, "platform.wrench", platform["wrench"], 6, "N, N m")
    attachments = None
    if "attachments" in platform:
        attachments = _points(where, "platform.attachments", platform["attachments"],
                              len(points))
        if len(points) < 6:
            raise InputError(f"{where}platform.attachments: a rigid platform needs at least 6 "
                             f"cables, got {len(points)} exits")
    elif any(wrench[3:]):
        raise InputError(f"{where}platform.wrench: a point-mass platform takes no moment "
                         "(Mx, My, Mz must be 0; give platform.attachments for a rigid one)")
    com = [0.0, 0.0, 0.0]
    if "centre_of_mass" in platform:
        if attachments is None:
            raise InputError(f"{where}platform.centre_of_mass needs platform.attachments "
                             "(a rigid platform)")
        com = _vector(where, "platform.centre_of_mass", platform["centre_of_mass"], 3, "m")
    inertia = None
    if "inertia" in platform:
        if attachments is None:
            raise InputError(f"{where}platform.inertia needs platform.attachments (a rigid "
                             "platform; a point mass has no rotational inertia)")
        ixx, iyy, izz, ixy, ixz, iyz = _vector(where, "platform.inertia", platform["inertia"],
                                               6, "kg m^2")
        inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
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
    environment = None
    if data.get("environment") is not None:
        environment = _environment(where, data["environment"])
    density, tmin, tmax, stiffness = ([v[k] for v in values] for k in range(4))
    if len(values) == 1:
        density, tmin, tmax, stiffness = density[0], tmin[0], tmax[0], stiffness[0]
    try:
        return Robot(exit_points=points, platform_mass=mass, cable_density=density,
                     min_tension=tmin, max_tension=tmax, gravity=gravity, name=name,
                     external_force=wrench[:3], external_moment=wrench[3:],
                     attachments=attachments, centre_of_mass=com, inertia=inertia,
                     cable_stiffness=stiffness,
                     environment=environment)
    except ValueError as exc:
        raise InputError(f"{where}{exc}") from None


def load_robot(path) -> Robot:
    """Read and validate a robot file (YAML or JSON)."""
    return robot_from_mapping(read_yaml(path), str(path))
