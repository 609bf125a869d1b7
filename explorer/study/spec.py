"""Study files: the schema, its validator, and the validated frozen :class:`Study`.

One table, :data:`SCHEMA`, describes every key (type, unit, default, allowed values); the
validator walks it and ``studies/README.md`` is generated from it (:func:`schema_markdown`),
so that the documentation and the checks cannot drift apart.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..physics.robot import Robot
from ..solvers.tension import METHODS, MODELS, OBJECTIVE_DESCRIPTIONS, OBJECTIVES, method_refusal
from .poses import read_poses
from .robot_file import load_robot, read_yaml

__all__ = ["GRID_KEYS", "SCHEMA", "Study", "Workspace", "load_study", "schema_markdown"]

DEFAULT_CHUNK_SIZE = 200_000


@dataclass(frozen=True)
class Key:
    """One documented key of a study file."""

    path: str
    kind: str                    # str, path, number, integer, bool, list, mapping, ...
    unit: str = ""
    default: object = None
    required: bool = False
    allowed: tuple = ()
    description: str = ""


# name -> (unit, lower limit, strict, description)
GRID_KEYS = {
    "cable.density": ("kg/m", 0.0, True, "linear mass of every cable"),
    "cable.min_tension": ("N", 0.0, False, "lower tension bound of every cable"),
    "cable.max_tension": ("N", 0.0, True, "upper tension bound of every cable"),
    "cable.stiffness": ("N", 0.0, True, "axial stiffness EA of every cable (elastic catenary)"),
    "platform.mass": ("kg", 0.0, True, "platform mass"),
    "gravity": ("m/s^2", 0.0, True, "gravitational acceleration"),
    "exits.height": ("m", None, False,
                     "moves every exit vertically so that the highest sits at this height, "
                     "keeping their relative heights"),
    "exits.spread": ("-", 0.0, True,
                     "scales the exits' horizontal positions about their centroid"),
}

SCHEMA = (
    Key("name", "str", required=True,
        description="study name; also the default output folder `reports/<name>/` "
                    "(letters, digits, `.`, `_`, `-`)"),
    Key("robot", "path", required=True,
        description="robot file (YAML or JSON), relative to the study file"),
    Key("models", "list of str", default=["catenary"], allowed=MODELS,
        description="cable models to solve; each is a column value `model` of the results"),
    Key("objective", "str", default="min-variance", allowed=tuple(OBJECTIVES),
        description="tension distribution objective: "
                    + "; ".join(f"`{k}`: {v}" for k, v in OBJECTIVE_DESCRIPTIONS.items())),
    Key("method", "str", default="newton-kkt", allowed=tuple(METHODS),
        description="solver method"),
    Key("grid", "mapping", default={},
        description="cartesian product over robot parameters: each key a non-empty list of "
                    "numbers, in the order written (the last varies fastest); keys below"),
    *(Key(f"grid.{k}", "list of number", unit=u,
          description=d + (f" (> {lim:g})" if strict else (f" (>= {lim:g})" if lim is not None
                                                           else "")))
      for k, (u, lim, strict, d) in GRID_KEYS.items()),
    Key("workspace", "mapping", required=True,
        description="the poses: a regular grid (`x`, `y`, `z`, optional `relative`) or a "
                    "file (`points`)"),
    Key("workspace.x", "mapping", unit="m", description="`{min, max, num}`: inclusive range"),
    Key("workspace.y", "mapping", unit="m", description="`{min, max, num}`: inclusive range"),
    Key("workspace.z", "mapping", unit="m", description="`{min, max, num}`: inclusive range"),
    Key("workspace.*.min", "number", unit="m (or fraction)", required=True,
        description="lower end"),
    Key("workspace.*.max", "number", unit="m (or fraction)", required=True,
        description="upper end, >= min"),
    Key("workspace.*.num", "integer", required=True, description="number of values, >= 1"),
    Key("workspace.relative", "bool", default=False,
        description="x and y as fractions of the exits' horizontal bounding box, z as a "
                    "fraction of the lowest exit's height above z = 0, so that the workspace "
                    "follows `exits.spread` and `exits.height`"),
    Key("workspace.orientation", "list of number", unit="rad", default=[0, 0, 0],
        description="rigid platform: `[roll, pitch, yaw]` of every grid pose, "
                    "R = Rz(yaw) Ry(pitch) Rx(roll) (roll about world x first, then pitch "
                    "about world y, then yaw about world z)"),
    Key("workspace.points", "path",
        description="CSV or parquet file with columns x, y, z [m] (and, for a rigid platform, "
                    "roll, pitch, yaw [rad]; zero when absent), relative to the study file "
                    "(instead of x, y, z)"),
    Key("trajectories", "list of mapping", default=[],
        description="paths to solve sample by sample; each a straight line (`from`, `to`, "
                    "`duration`) or a waypoint path (`waypoints`)"),
    Key("trajectories[].name", "str", required=True,
        description="unique; part of the MCAP topic `/<name>/<design_id>/<model>` "
                    "(letters, digits, `.`, `_`, `-`)"),
    Key("trajectories[].from", "list of number", unit="m", description="start [x, y, z]"),
    Key("trajectories[].to", "list of number", unit="m", description="end [x, y, z]"),
    Key("trajectories[].duration", "number", unit="s", description="time from `from` to `to`, "
                                                                   "> 0"),
    Key("trajectories[].waypoints", "list of list", unit="s, m",
        description="`[[t, x, y, z], ...]`, at least 2, t strictly increasing"),
    Key("trajectories[].profile", "str", default="constant", allowed=("constant", "smooth"),
        description="`constant`: constant speed on each segment (the paper's case); "
                    "`smooth`: a quintic time law on each segment, at rest at its ends"),
    Key("trajectories[].samples", "integer", required=True,
        description="samples evenly spaced in time over the whole path, >= 3"),
    Key("trajectories[].orientation", "list of number", unit="rad", default=[0, 0, 0],
        description="rigid platform: `[roll, pitch, yaw]` held along the path"),
    Key("chunk_size", "integer", default=DEFAULT_CHUNK_SIZE,
        description="pose-solves per task (>= 1); tasks should run for about a second"),
    Key("sizing", "mapping",
        description="size cables and motors from the worst-case tension over the workspace "
                    "and trajectories (the required ones)"),
    Key("sizing.objective", "str", allowed=tuple(OBJECTIVES),
        description="objective of the sizing pass (default: the study's `objective`); "
                    "`min-max` gives the smallest worst-case tension any distribution allows"),
    Key("sizing.safety_factor", "number", default=5.0,
        description="required breaking load / worst tension, > 0 (ISO 4308 Z_p: 3.15-9)"),
    Key("sizing.catalogue", "path", required=True,
        description="cable catalogue file, relative to the study file"),
    Key("sizing.select_cable", "bool", default=False,
        description="choose the lightest acceptable catalogue cable, re-solving with its "
                    "density and an upper bound min(cable.max_tension, breaking_load / "
                    "safety_factor); refused together with a `cable.density` grid"),
    Key("sizing.drum_radius", "number", unit="m", required=True,
        description="drum radius to the rope axis, > 0"),
    Key("sizing.drum_ratio", "number", default=18.0,
        description="minimum drum diameter / rope diameter (D/d), > 0"),
    Key("sizing.gear_ratio", "number", default=1.0, description="motor / drum speed, > 0"),
    Key("sizing.efficiency", "number", default=1.0, description="drive efficiency, in (0, 1]"),
    Key("sizing.motor_inertia", "number", unit="kg m^2", default=0.0,
        description="rotor inertia, >= 0"),
    Key("sizing.drum_inertia", "number", unit="kg m^2", default=0.0,
        description="drum inertia, >= 0"),
    Key("reference", "mapping",
        description="published claims to compare with: `source`, `trajectory` (one of the "
                    "study's; both models needed), `claims`"),
    Key("reference.claims", "mapping",
        allowed=("tension_ratio", "epsilon_max_percent", "epsilon_mean_percent",
                 "omega_max_percent"),
        description="claimed values: mean catenary/straight tension ratio, max and mean "
                    "epsilon [%], max omega [%] along the trajectory"),
)

SIZING_KEYS = {"safety_factor", "catalogue", "select_cable", "drum_radius", "drum_ratio",
               "gear_ratio", "efficiency", "motor_inertia", "drum_inertia", "objective"}
CLAIMS = ("tension_ratio", "epsilon_max_percent", "epsilon_mean_percent", "omega_max_percent")

TRAJECTORY_KEYS = {"name", "from", "to", "duration", "waypoints", "profile", "samples",
                   "orientation"}

_TOP = {k.path for k in SCHEMA if "." not in k.path}
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


def schema_markdown() -> str:
    """Render the reference of every study key as Markdown (``studies/README.md``)."""
    lines = ["# Study files", "",
             "<!-- generated by `explorer schema`; do not edit by hand -->", "",
             "A study fans `explorer solve` over a grid of robot designs, cable models and a "
             "workspace of poses. Run one with `explorer run STUDY.yaml`; check one (and the "
             "size of its work) with `explorer check STUDY.yaml`.", "",
             "| key | type | unit | default | allowed | description |",
             "|---|---|---|---|---|---|"]
    for k in SCHEMA:
        default = "required" if k.required else ("" if k.default is None else f"`{k.default}`")
        allowed = ", ".join(f"`{a}`" for a in k.allowed)
        lines.append(f"| `{k.path}` | {k.kind} | {k.unit} | {default} | {allowed} | "
                     f"{k.description} |")
    lines += ["", "`design_id` is a design point's index in the grid's cartesian product "
              "(from 0, keys in the order the study writes them, the last varying fastest).",
              "", "## Results", "",
              "`DIR/results/` (default `reports/<name>/results/`) is a parquet dataset, one row "
              "per (design point, model, pose): every grid key under its exact name, "
              "`design_id`, `model`, then the columns of `explorer solve`. Read it with "
              "`pandas.read_parquet(DIR / \"results\")` or DuckDB "
              "(`SELECT ... FROM 'DIR/results/*.parquet'`). `DIR/manifest.json` records the "
              "hashes of the study and of every file it uses, versions, the grid, chunks done "
              "and failed, status counts per design, wall time and throughput.", ""]
    return "\n".join(lines)


def with_orientation(robot: Robot, positions, orientation) -> np.ndarray:
    """Append a constant ``orientation`` (roll, pitch, yaw [rad]) for a rigid platform."""
    if not robot.rigid:
        return positions
    angles = np.broadcast_to(np.asarray(orientation, float), (len(positions), 3))
    return np.column_stack([positions, angles])


@dataclass(frozen=True)
class Workspace:
    """The poses of a study: a regular (maybe relative) grid, or fixed points [m]."""

    axes: tuple = ()             # ((min, max, num) for x, y, z) when a grid
    relative: bool = False
    points: np.ndarray | None = None      # (N, 3), or (N, 6) for a rigid platform
    orientation: tuple = (0.0, 0.0, 0.0)  # roll, pitch, yaw [rad] of grid poses

    def poses(self, robot: Robot, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Poses ``start:stop`` for one design's robot: (N, 3) [m], (N, 6) [m, rad] if rigid.

        Grid order is x slowest, z fastest; relative grids follow the design's exits.
        """
        stop = self.size if stop is None else stop
        if self.points is not None:
            return self.points[start:stop]
        return with_orientation(robot, self._positions(robot, start, stop), self.orientation)

    def _positions(self, robot, start, stop):
        if self.relative:
            e = robot.exit_points
            base = [(e[:, 0].min(), e[:, 0].max()), (e[:, 1].min(), e[:, 1].max()),
                    (0.0, e[:, 2].min())]
        else:
            base = [(0.0, 1.0)] * 3
        values = []
        for (a, b, n), (b0, b1) in zip(self.axes, base):
            v = np.linspace(a, b, n)
            values.append(b0 + v * (b1 - b0) if self.relative else v)
        index = np.unravel_index(np.arange(start, stop), [n for _, _, n in self.axes])
        return np.column_stack([v[i] for v, i in zip(values, index)])

    @property
    def size(self) -> int:
        """Number of poses per design."""
        if self.points is not None:
            return len(self.points)
        return int(np.prod([n for _, _, n in self.axes]))


@dataclass(frozen=True)
class Trajectory:
    """A path sampled in time: waypoints ``(t [s], x, y, z [m])`` and a time law.

    ``constant`` moves at constant speed along each segment (the velocity jumps at a
    waypoint); ``smooth`` follows ``s(u) = 10 u^3 - 15 u^4 + 6 u^5`` on each segment, so that
    it starts and stops at rest with finite acceleration.
    """

    name: str
    times: tuple
    points: tuple
    profile: str
    samples: int
    orientation: tuple = (0.0, 0.0, 0.0)   # roll, pitch, yaw [rad] (rigid platforms)

    def sample_poses(self, robot: Robot):
        """Sample times (samples,) [s] and the robot's poses (with orientation if rigid)."""
        t, positions = self.sample()
        return t, with_orientation(robot, positions, self.orientation)

    def sample(self):
        """Sample times from the path's start (samples,) [s] and poses (samples, 3) [m]."""
        times = np.asarray(self.times, float)
        points = np.asarray(self.points, float)
        t = np.linspace(times[0], times[-1], self.samples)
        k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        u = (t - times[k]) / (times[k + 1] - times[k])
        if self.profile == "smooth":
            u = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
        poses = points[k] + u[:, None] * (points[k + 1] - points[k])
        return t - times[0], poses


@dataclass(frozen=True)
class Sizing:
    """The sizing key (SI units); see :data:`SCHEMA`."""

    catalogue: tuple          # CatalogueCable, lightest first
    catalogue_path: Path
    objective: str | None = None    # None: the study's
    safety_factor: float = 5.0
    select_cable: bool = False
    drum_radius: float = 0.1
    drum_ratio: float = 18.0
    gear_ratio: float = 1.0
    efficiency: float = 1.0
    motor_inertia: float = 0.0
    drum_inertia: float = 0.0


@dataclass(frozen=True)
class Reference:
    """Published claims to set beside the computed values."""

    source: str
    trajectory: str
    claims: tuple             # ((name, value), ...)


@dataclass(frozen=True)
class Study:
    """A validated study (see :data:`SCHEMA`)."""

    name: str
    path: Path
    robot_path: Path
    robot: Robot
    models: tuple
    objective: str
    method: str
    grid: tuple                  # ((key, (values...)), ...) in file order
    workspace: Workspace
    chunk_size: int
    files: dict = field(default_factory=dict)   # role -> Path, every file the study uses
    trajectories: tuple = ()
    sizing: Sizing | None = None
    reference: Reference | None = None

    @property
    def grid_keys(self) -> tuple:
        """Grid keys in file order."""
        return tuple(k for k, _ in self.grid)

    @property
    def n_designs(self) -> int:
        """Number of design points."""
        return int(np.prod([len(v) for _, v in self.grid])) if self.grid else 1

    def design_values(self, design_id: int) -> dict:
        """Grid values of a design point (last key fastest)."""
        values = {}
        rest = int(design_id)
        for key, options in reversed(self.grid):
            rest, k = divmod(rest, len(options))
            values[key] = options[k]
        return dict(reversed(list(values.items())))

    def design_robot(self, design_id: int) -> Robot:
        """Build the robot of a design point."""
        return apply_design(self.robot, self.design_values(design_id))

    @property
    def n_rows(self) -> int:
        """Pose-solves in the whole study."""
        return self.n_designs * len(self.models) * self.workspace.size

    def hashes(self) -> dict:
        """sha256 of the study file and of every file it uses."""
        out = {}
        for role, p in self.files.items():
            out[role] = {"path": str(p), "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
        return out


def apply_design(robot: Robot, values: dict) -> Robot:
    """Copy ``robot`` with the grid values of one design point applied."""
    kw = {}
    exits = robot.exit_points.copy()
    for key, v in values.items():
        if key == "cable.density":
            kw["cable_density"] = v
        elif key == "cable.min_tension":
            kw["min_tension"] = v
        elif key == "cable.max_tension":
            kw["max_tension"] = v
        elif key == "cable.stiffness":
            kw["cable_stiffness"] = v
        elif key == "platform.mass":
            kw["platform_mass"] = v
        elif key == "gravity":
            kw["gravity"] = v
        elif key == "exits.height":
            exits[:, 2] += v - exits[:, 2].max()
        elif key == "exits.spread":
            centre = exits[:, :2].mean(axis=0)
            exits[:, :2] = centre + v * (exits[:, :2] - centre)
        else:  # pragma: no cover - validated before
            raise ValueError(f"unknown grid key {key!r}")
    return replace(robot, exit_points=exits, **kw)


def _fail(source, message):
    raise InputError(f"{source}: {message}")


def _number(source, path, value, *, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(source, f"{path} must be {'an integer' if integer else 'a number'}, got {value!r}")
    if integer and not float(value).is_integer():
        _fail(source, f"{path} must be an integer, got {value!r}")
    if not math.isfinite(float(value)):
        _fail(source, f"{path} must be finite, got {value!r}")
    return int(value) if integer else float(value)


def _mapping(source, path, value, allowed):
    if not isinstance(value, dict):
        _fail(source, f"{path} must be a mapping, got {type(value).__name__}")
    for k in value:
        if str(k) not in allowed:
            _fail(source, f"unknown key '{path}.{k}' (allowed: {', '.join(sorted(allowed))})")
    return value


def _choice(source, path, value, allowed):
    if not isinstance(value, str) or value not in allowed:
        _fail(source, f"{path} must be one of {', '.join(allowed)}, got {value!r}")
    return value


def _resolve(study_path, value, source, key):
    if not isinstance(value, str) or not value:
        _fail(source, f"{key} must be a file path, got {value!r}")
    p = Path(value)
    return p if p.is_absolute() else (study_path.parent / p)


def _point3(src, path, value):
    if not isinstance(value, list) or len(value) != 3:
        _fail(src, f"{path} must be [x, y, z] in m, got {value!r}")
    return tuple(_number(src, f"{path}[{j}]", v) for j, v in enumerate(value))


def _angles(src, path, value):
    if not isinstance(value, list) or len(value) != 3:
        _fail(src, f"{path} must be [roll, pitch, yaw] in rad, got {value!r}")
    return tuple(_number(src, f"{path}[{j}]", v) for j, v in enumerate(value))


def _trajectories(src, raw) -> tuple:
    if not isinstance(raw, list):
        _fail(src, "trajectories must be a list")
    out = []
    names = set()
    for i, item in enumerate(raw):
        where = f"trajectories[{i}]"
        _mapping(src, where, item, TRAJECTORY_KEYS)
        name = item.get("name")
        if not isinstance(name, str) or not _NAME.match(name):
            _fail(src, f"{where}.name must be letters, digits, '.', '_' or '-', got {name!r}")
        if name in names:
            _fail(src, f"{where}.name {name!r} is used twice")
        names.add(name)
        profile = _choice(src, f"{where}.profile", item.get("profile", "constant"),
                          ("constant", "smooth"))
        if "samples" not in item:
            _fail(src, f"missing key '{where}.samples'")
        samples = _number(src, f"{where}.samples", item["samples"], integer=True)
        if samples < 3:
            _fail(src, f"{where}.samples must be >= 3, got {samples}")
        line = {"from", "to", "duration"} & set(item)
        if "waypoints" in item:
            if line:
                _fail(src, f"{where}: waypoints cannot be combined with from, to or duration")
            wps = item["waypoints"]
            if not isinstance(wps, list) or len(wps) < 2:
                _fail(src, f"{where}.waypoints must list at least 2 [t, x, y, z] points")
            times, points = [], []
            for j, wp in enumerate(wps):
                if not isinstance(wp, list) or len(wp) != 4:
                    _fail(src, f"{where}.waypoints[{j}] must be [t, x, y, z] (s, m), got {wp!r}")
                values = [_number(src, f"{where}.waypoints[{j}][{c}]", v)
                          for c, v in enumerate(wp)]
                if times and values[0] <= times[-1]:
                    _fail(src, f"{where}.waypoints[{j}]: t must increase, got {values[0]:g} "
                               f"after {times[-1]:g} s")
                times.append(values[0])
                points.append(tuple(values[1:]))
        else:
            for k in ("from", "to", "duration"):
                if k not in item:
                    _fail(src, f"missing key '{where}.{k}' (or give waypoints)")
            duration = _number(src, f"{where}.duration", item["duration"])
            if duration <= 0:
                _fail(src, f"{where}.duration must be > 0 s, got {duration:g}")
            times = [0.0, duration]
            points = [_point3(src, f"{where}.from", item["from"]),
                      _point3(src, f"{where}.to", item["to"])]
        orientation = _angles(src, f"{where}.orientation", item.get("orientation", [0, 0, 0]))
        out.append(Trajectory(name=name, times=tuple(times), points=tuple(points),
                              profile=profile, samples=samples, orientation=orientation))
    return tuple(out)


def _sizing(src, path, raw, files) -> Sizing:
    from .catalogue import load_catalogue

    _mapping(src, "sizing", raw, SIZING_KEYS)
    for k in ("catalogue", "drum_radius"):
        if k not in raw:
            _fail(src, f"missing key 'sizing.{k}'")
    cat_path = _resolve(path, raw["catalogue"], src, "sizing.catalogue")
    catalogue = load_catalogue(cat_path)
    files["catalogue"] = cat_path
    kw = {}
    for key, default, lower, strict in (("safety_factor", 5.0, 0.0, True),
                                        ("drum_radius", None, 0.0, True),
                                        ("drum_ratio", 18.0, 0.0, True),
                                        ("gear_ratio", 1.0, 0.0, True),
                                        ("efficiency", 1.0, 0.0, True),
                                        ("motor_inertia", 0.0, 0.0, False),
                                        ("drum_inertia", 0.0, 0.0, False)):
        v = _number(src, f"sizing.{key}", raw.get(key, default))
        if (v <= lower) if strict else (v < lower):
            _fail(src, f"sizing.{key} must be {'>' if strict else '>='} {lower:g}, got {v:g}")
        kw[key] = v
    if kw["efficiency"] > 1:
        _fail(src, f"sizing.efficiency must be <= 1, got {kw['efficiency']:g}")
    select = raw.get("select_cable", False)
    if not isinstance(select, bool):
        _fail(src, f"sizing.select_cable must be true or false, got {select!r}")
    objective = None
    if "objective" in raw:
        objective = _choice(src, "sizing.objective", raw["objective"], tuple(OBJECTIVES))
    return Sizing(catalogue=catalogue, catalogue_path=cat_path, select_cable=select,
                  objective=objective, **kw)


def _reference(src, raw, trajectories, models) -> Reference:
    _mapping(src, "reference", raw, {"source", "trajectory", "claims"})
    source = raw.get("source", "")
    if not isinstance(source, str):
        _fail(src, "reference.source must be a string")
    names = [t.name for t in trajectories]
    traj = raw.get("trajectory")
    if traj not in names:
        _fail(src, f"reference.trajectory must name one of the study's trajectories "
                   f"({', '.join(names) or 'none'}), got {traj!r}")
    if set(models) != {"catenary", "straight"}:
        _fail(src, "reference needs both models (catenary and straight) to compare")
    claims = _mapping(src, "reference.claims", raw.get("claims") or {}, set(CLAIMS))
    values = tuple((k, _number(src, f"reference.claims.{k}", v)) for k, v in claims.items())
    return Reference(source=source, trajectory=traj, claims=values)


def load_study(path) -> Study:
    """Read and validate a study file and everything it uses; raises InputError."""
    path = Path(path)
    data = read_yaml(path)
    src = str(path)
    if not isinstance(data, dict):
        _fail(src, "a study file must be a mapping of keys")
    for k in data:
        if str(k) not in _TOP:
            _fail(src, f"unknown key '{k}' (allowed: {', '.join(sorted(_TOP))})")
    for k in SCHEMA:
        if k.required and "." not in k.path and k.path not in data:
            _fail(src, f"missing key '{k.path}'")
    name = data["name"]
    if not isinstance(name, str) or not _NAME.match(name):
        _fail(src, f"name must be letters, digits, '.', '_' or '-', got {name!r}")
    robot_path = _resolve(path, data["robot"], src, "robot")
    robot = load_robot(robot_path)
    models = data.get("models", ["catenary"])
    if not isinstance(models, list) or not models:
        _fail(src, "models must be a non-empty list")
    for i, m in enumerate(models):
        _choice(src, f"models[{i}]", m, MODELS)
    if len(set(models)) != len(models):
        _fail(src, "models lists a model twice")
    objective = _choice(src, "objective", data.get("objective", "min-variance"),
                        tuple(OBJECTIVES))
    method = _choice(src, "method", data.get("method", "newton-kkt"), tuple(METHODS))
    refusal = method_refusal(robot, objective, method)
    if refusal:
        _fail(src, refusal)
    grid_raw = _mapping(src, "grid", data.get("grid") or {}, set(GRID_KEYS))
    grid = []
    for key, values in grid_raw.items():
        unit, lower, strict, _ = GRID_KEYS[key]
        if not isinstance(values, list) or not values:
            _fail(src, f"grid.{key} must be a non-empty list of numbers [{unit}]")
        vals = []
        for i, v in enumerate(values):
            v = _number(src, f"grid.{key}[{i}]", v)
            if lower is not None and (v <= lower if strict else v < lower):
                _fail(src, f"grid.{key}[{i}] must be {'>' if strict else '>='} {lower:g} "
                           f"{unit}, got {v:g}")
            vals.append(v)
        if len(set(vals)) != len(vals):
            _fail(src, f"grid.{key} repeats a value")
        grid.append((key, tuple(vals)))
    files = {"study": path, "robot": robot_path}
    ws = _mapping(src, "workspace", data["workspace"],
                  {"x", "y", "z", "relative", "points", "orientation"})
    if "points" in ws:
        if set(ws) - {"points"}:
            _fail(src, "workspace.points cannot be combined with x, y, z, relative or "
                       "orientation")
        pts_path = _resolve(path, ws["points"], src, "workspace.points")
        workspace = Workspace(points=read_poses(pts_path, orientation=robot.rigid))
        files["points"] = pts_path
    else:
        relative = ws.get("relative", False)
        if not isinstance(relative, bool):
            _fail(src, f"workspace.relative must be true or false, got {relative!r}")
        axes = []
        for axis in "xyz":
            if axis not in ws:
                _fail(src, f"missing key 'workspace.{axis}'")
            spec = _mapping(src, f"workspace.{axis}", ws[axis], {"min", "max", "num"})
            for k in ("min", "max", "num"):
                if k not in spec:
                    _fail(src, f"missing key 'workspace.{axis}.{k}'")
            lo = _number(src, f"workspace.{axis}.min", spec["min"])
            hi = _number(src, f"workspace.{axis}.max", spec["max"])
            num = _number(src, f"workspace.{axis}.num", spec["num"], integer=True)
            if hi < lo:
                _fail(src, f"workspace.{axis}: min ({lo:g}) must not exceed max ({hi:g})")
            if num < 1:
                _fail(src, f"workspace.{axis}.num must be >= 1, got {num}")
            if num == 1 and hi != lo:
                _fail(src, f"workspace.{axis}: num = 1 needs min = max")
            axes.append((lo, hi, num))
        orientation = _angles(src, "workspace.orientation", ws.get("orientation", [0, 0, 0]))
        workspace = Workspace(axes=tuple(axes), relative=relative, orientation=orientation)
    trajectories = _trajectories(src, data.get("trajectories") or [])
    sizing = None
    if data.get("sizing") is not None:
        sizing = _sizing(src, path, data["sizing"], files)
        if sizing.select_cable and "cable.density" in dict(grid):
            _fail(src, "sizing.select_cable chooses the cable's density: it cannot be combined "
                       "with a grid over cable.density")
    reference = None
    if data.get("reference") is not None:
        reference = _reference(src, data["reference"], trajectories, models)
    chunk = _number(src, "chunk_size", data.get("chunk_size", DEFAULT_CHUNK_SIZE), integer=True)
    if chunk < 1:
        _fail(src, f"chunk_size must be >= 1, got {chunk}")
    study = Study(name=name, path=path, robot_path=robot_path, robot=robot,
                  models=tuple(models), objective=objective, method=method, grid=tuple(grid),
                  workspace=workspace, chunk_size=chunk, files=files,
                  trajectories=trajectories, sizing=sizing, reference=reference)
    # every design point must be a valid robot (e.g. max_tension above min_tension)
    for values in itertools.product(*[v for _, v in grid]):
        try:
            apply_design(robot, dict(zip(study.grid_keys, values)))
        except ValueError as exc:
            _fail(src, f"grid {dict(zip(study.grid_keys, values))}: {exc}")
    if workspace.size == 0:
        _fail(src, "workspace has no poses")
    return study
