"""The study schema: one table, :data:`SCHEMA`, of every key a study file may hold.

Each row (:class:`Key`) gives a key's type, unit, default, allowed values, whether it is
required, its limits and its description. The validator (:mod:`.spec`) reads all of these
from here, through :func:`key`, :func:`default`, :func:`children` and :func:`required`, and
``studies/README.md`` is this table rendered (:func:`schema_markdown`, ``explorer schema``),
so that the documentation and the checks cannot drift apart.

Paths: ``a.b`` is key ``b`` of the mapping ``a``; ``a[].b`` is key ``b`` of every item of the
list ``a``; ``workspace.*.min`` is key ``min`` of each of ``workspace.x``, ``y`` and ``z``. The
keys of ``grid`` and ``design_space.parameters`` are dotted names themselves
(``grid.cable.density``); their rows are generated from :data:`GRID_KEYS`.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

from ..solvers.tension import METHODS, MODELS, OBJECTIVE_DESCRIPTIONS, OBJECTIVES
from .design_space import SAMPLINGS

__all__ = ["GRID_KEYS", "SCHEMA", "GridKey", "Key", "children", "default", "form_children",
           "key", "limits", "number_text", "required", "schema_markdown"]


@dataclass(frozen=True)
class Key:
    """One documented key of a study file.

    Attributes
    ----------
    path : str
        Where the key sits (see the module notes).
    kind : str
        Its type as the reference shows it: ``str``, ``path``, ``number``, ``integer``,
        ``bool``, ``mapping``, ``list of number``, ...
    unit : str
        SI unit of its numbers ("" when none).
    default : object
        Value when absent (None: no default). Lists are stored as tuples and mappings as
        read-only mappings; :func:`default` returns a fresh, mutable copy.
    required : bool
        The key must be given (in its ``form``, when it has one).
    allowed : tuple
        Allowed values (of a string or of each item of a list), or allowed child keys of a
        mapping whose children have no rows of their own; empty: any.
    lower, upper : float or None
        Limits of a number: at least ``lower`` (above it when ``strict``), at most ``upper``.
    strict : bool
        ``lower`` itself is excluded.
    form : str
        For a mapping that may be written in one of several exclusive forms (a workspace
        grid or points file; a straight line or waypoints): the form this key belongs to.
        Keys of two forms cannot be combined; the first form listed is the one used when no
        key of another is given.
    description : str
        What the key means.
    """

    path: str
    kind: str
    unit: str = ""
    default: object = None
    required: bool = False
    allowed: tuple = ()
    lower: float | None = None
    strict: bool = False
    upper: float | None = None
    form: str = ""
    description: str = ""


class GridKey(NamedTuple):
    """A robot parameter that a study's ``grid`` may vary."""

    unit: str
    lower: float | None          # values above (strict) or at least this; None: any
    strict: bool
    description: str
    robot_field: str | None      # the Robot field it sets; None: derived (see apply_design)


GRID_KEYS = {
    "cable.density": GridKey("kg/m", 0.0, True, "linear mass of every cable", "cable_density"),
    "cable.min_tension": GridKey("N", 0.0, False, "lower tension bound of every cable",
                                 "min_tension"),
    "cable.max_tension": GridKey("N", 0.0, True, "upper tension bound of every cable",
                                 "max_tension"),
    "cable.stiffness": GridKey("N", 0.0, True,
                               "axial stiffness EA of every cable (elastic catenary)",
                               "cable_stiffness"),
    "platform.mass": GridKey("kg", 0.0, True, "platform mass (a rigid platform's inertia "
                             "scales with it)", "platform_mass"),
    "gravity": GridKey("m/s^2", 0.0, True, "gravitational acceleration", "gravity"),
    "exits.height": GridKey("m", None, False,
                            "moves every exit vertically so that the highest sits at this "
                            "height, keeping their relative heights", None),
    "exits.spread": GridKey("-", 0.0, True,
                            "scales the exits' horizontal positions about their centroid", None),
    "environment.floor": GridKey("m", None, False,
                                 "height of the ground (the robot file's `environment` section "
                                 "must be given)", None),
    "environment.clearance": GridKey("m", 0.0, False,
                                     "smallest distance from a cable to the floor and obstacles "
                                     "(the robot file's `environment` section must be given; "
                                     "an `attachment_radius` not given follows it)", None),
    "environment.cable_gap": GridKey("m", 0.0, False,
                                     "smallest distance between any two cables' curves (the "
                                     "robot file's `environment` section must be given)", None),
}

_EMPTY = MappingProxyType({})
_CLAIMS = ("tension_ratio", "epsilon_max_percent", "epsilon_mean_percent", "omega_max_percent")

SCHEMA = (
    Key("name", "str", required=True,
        description="study name; also the default output folder `reports/<name>/` "
                    "(letters, digits, `.`, `_`, `-`)"),
    Key("robot", "path", required=True,
        description="robot file (YAML or JSON), relative to the study file"),
    Key("models", "list of str", default=("catenary",), allowed=MODELS,
        description="cable models to solve; each is a column value `model` of the results"),
    Key("objective", "str", default="min-variance", allowed=tuple(OBJECTIVES),
        description="tension distribution objective: "
                    + "; ".join(f"`{k}`: {v}" for k, v in OBJECTIVE_DESCRIPTIONS.items())),
    Key("method", "str", default="newton-kkt", allowed=tuple(METHODS),
        description="solver method"),
    Key("grid", "mapping", default=_EMPTY,
        description="cartesian product over robot parameters: each key a non-empty list of "
                    "numbers, in the order written (the last varies fastest); keys below"),
    *(Key(f"grid.{k}", "list of number", unit=g.unit, lower=g.lower, strict=g.strict,
          description=g.description)
      for k, g in GRID_KEYS.items()),
    Key("design_space", "mapping",
        description="instead of `grid`: a sample of designs over ranges of the same keys "
                    "(space-filling, for many parameters); keys below"),
    Key("design_space.sampling", "str", required=True, allowed=SAMPLINGS,
        description="`sobol`: scrambled Sobol' points (scipy.stats.qmc); `lhs`: a Latin "
                    "hypercube; `random`: independent uniform points; `saltelli`: Saltelli's "
                    "sample (SALib), from which Sobol' first-order and total indices follow"),
    Key("design_space.samples", "integer", required=True, lower=1,
        description="the number of designs (`design_id` 0 ... samples - 1); for `saltelli` "
                    "Saltelli's base N, and the study solves N (2 D + 2) designs for D "
                    "parameters; a power of 2 for `sobol` and `saltelli`"),
    Key("design_space.seed", "integer", default=0, lower=0, upper=2**32 - 2,
        description="seed of the sample: the same file and seed give the same designs"),
    Key("design_space.parameters", "mapping", required=True,
        description="the parameters varied, each `{min, max}` with min < max, any of the "
                    "grid's keys (below)"),
    *(Key(f"design_space.parameters.{k}", "mapping", unit=g.unit, lower=g.lower,
          strict=g.strict, description=f"`{{min, max}}`: {g.description}")
      for k, g in GRID_KEYS.items()),
    Key("decision", "mapping",
        description="which designs are acceptable and which is best (columns of "
                    "`DIR/designs.parquet`); gives its columns `meets_requirements`, `pareto` "
                    "and `rank`"),
    Key("decision.require", "mapping", default=MappingProxyType({"meets_workspace": True}),
        description="thresholds: a flag column `true`/`false`, a numeric one `{min, max}` "
                    "(either or both); a design meets the requirements when all hold and "
                    "every `minimise` column has a value"),
    Key("decision.minimise", "list of str", default=("worst_tension",),
        description="numeric columns to minimise, in priority order: `rank` orders by the "
                    "first, then the next; `pareto` marks the designs no other beats on all "
                    "of them"),
    Key("workspace", "mapping", required=True,
        description="the poses: a regular grid (`x`, `y`, `z`, optional `relative`) or a "
                    "file (`points`)"),
    Key("workspace.x", "mapping", unit="m", required=True, form="grid",
        description="`{min, max, num}`: inclusive range"),
    Key("workspace.y", "mapping", unit="m", required=True, form="grid",
        description="`{min, max, num}`: inclusive range"),
    Key("workspace.z", "mapping", unit="m", required=True, form="grid",
        description="`{min, max, num}`: inclusive range"),
    Key("workspace.*.min", "number", unit="m (or fraction)", required=True,
        description="lower end"),
    Key("workspace.*.max", "number", unit="m (or fraction)", required=True,
        description="upper end, >= min"),
    Key("workspace.*.num", "integer", required=True, lower=1, description="number of values"),
    Key("workspace.relative", "bool", default=False, form="grid",
        description="x and y as fractions of the exits' horizontal bounding box, z as a "
                    "fraction of the lowest exit's height above z = 0, so that the workspace "
                    "follows `exits.spread` and `exits.height`"),
    Key("workspace.orientation", "list of number", unit="rad", default=(0, 0, 0), form="grid",
        description="rigid platform: `[roll, pitch, yaw]` of every grid pose, "
                    "R = Rz(yaw) Ry(pitch) Rx(roll) (roll about world x first, then pitch "
                    "about world y, then yaw about world z)"),
    Key("workspace.acceleration", "list of number", unit="m/s^2",
        description="`[ax, ay, az]` >= 0: half-widths of a box of platform accelerations "
                    "every pose must hold; each pose is solved for the static case and the "
                    "box's 8 corners (column `case`), ok only when all 9 are"),
    Key("workspace.points", "path", form="points",
        description="CSV or parquet file with columns x, y, z [m] (and, for a rigid platform, "
                    "roll, pitch, yaw [rad]; zero when absent), relative to the study file "
                    "(instead of x, y, z)"),
    Key("trajectories", "list of mapping", default=(),
        description="paths to solve sample by sample; each a straight line (`from`, `to`, "
                    "`duration`) or a waypoint path (`waypoints`)"),
    Key("trajectories[].name", "str", required=True,
        description="unique; part of the MCAP topic `/<name>/<design_id>/<model>` "
                    "(letters, digits, `.`, `_`, `-`)"),
    Key("trajectories[].from", "list of number", unit="m", required=True, form="line",
        description="start [x, y, z]"),
    Key("trajectories[].to", "list of number", unit="m", required=True, form="line",
        description="end [x, y, z]"),
    Key("trajectories[].duration", "number", unit="s", required=True, form="line", lower=0.0,
        strict=True, description="time from `from` to `to`"),
    Key("trajectories[].waypoints", "list of list", unit="s, m", required=True,
        form="waypoints", description="`[[t, x, y, z], ...]`, at least 2, t strictly "
                                      "increasing; a rigid platform's may all be "
                                      "`[t, x, y, z, roll, pitch, yaw]` (rad), the orientation "
                                      "interpolated with the time law"),
    Key("trajectories[].profile", "str", default="constant", allowed=("constant", "smooth"),
        description="`constant`: constant speed on each segment (the paper's case; the steps "
                    "in speed at its ends and waypoints are not modelled, and the report "
                    "says which motor peaks such a path sets); `smooth`: a quintic time law "
                    "on each segment, at rest at its ends"),
    Key("trajectories[].samples", "integer", required=True, lower=3,
        description="samples evenly spaced in time over the whole path"),
    Key("trajectories[].orientation", "list of number", unit="rad", default=(0, 0, 0),
        description="rigid platform: `[roll, pitch, yaw]` held along the path (unless the "
                    "waypoints carry it)"),
    Key("trajectories[].dynamics", "bool", default=True,
        description="solve each sample with the platform's inertia (d'Alembert: the cables "
                    "supply m (a - g) - F_ext, and a rigid platform's I alpha + omega x I omega); "
                    "`false`: quasi-static, for comparison"),
    Key("chunk_size", "integer", default=200_000, lower=1,
        description="pose-solves per task; tasks should run for about a second"),
    Key("store", "str", default="poses", allowed=("poses", "summary"),
        description="`poses`: every pose-solve as a row of `DIR/results/`; `summary`: no "
                    "per-pose rows, only the per-design summaries (`DIR/designs.parquet`), "
                    "trajectories, sizing and the report (whose maps re-solve the one design "
                    "they show)"),
    Key("precision", "str", default="float64", allowed=("float64", "float32"),
        description="storage of the pose rows' result columns (tensions, lengths, "
                    "clearances, residuals); `float32` halves the disk. Design parameters, "
                    "pose coordinates and the summaries stay float64"),
    Key("sizing", "mapping",
        description="size cables and motors from the worst-case tension over the workspace "
                    "and trajectories (the required ones)"),
    Key("sizing.objective", "str", allowed=tuple(OBJECTIVES),
        description="objective of the sizing pass (default: the study's `objective`); "
                    "`min-max` gives the smallest worst-case tension any distribution allows"),
    Key("sizing.safety_factor", "number", default=5.0, lower=1.0,
        description="required breaking load / worst tension, at least 1 (ISO 4308 Z_p: "
                    "3.15-9); when "
                    "not given, the catalogue's own `safety_factor` if it has one, else this "
                    "default"),
    Key("sizing.catalogue", "path", required=True,
        description="cable catalogue file, relative to the study file"),
    Key("sizing.select_cable", "bool", default=False,
        description="choose the lightest acceptable catalogue cable, re-solving with its "
                    "density and an upper bound min(cable.max_tension, breaking_load / "
                    "safety_factor); refused together with a `cable.density` grid"),
    Key("sizing.drum_radius", "number", unit="m", required=True, lower=0.0, strict=True,
        upper=5.0, description="drum radius to the rope axis (at most 5 m: a larger value is "
                               "taken for a slip of units)"),
    Key("sizing.drum_ratio", "number", default=18.0, lower=0.0, strict=True,
        description="minimum drum diameter / rope diameter (D/d); when not given, the "
                    "catalogue's own `drum_ratio` if it has one, else this default"),
    Key("sizing.drum_length", "number", unit="m", lower=0.0, strict=True,
        description="usable length of the drum (along its axis); with it the sizing counts "
                    "the layers the rope needs (`drum_layers`, at a winding pitch of 1.1 x the "
                    "rope's diameter)"),
    Key("sizing.dead_wraps", "number", default=3.0, lower=0.0,
        description="turns that stay on the drum at the cable's longest (they relieve the "
                    "rope's anchorage), added to the working stroke's turns"),
    Key("sizing.max_layers", "integer", default=1, lower=1,
        description="most layers of rope the drum may carry (`drum_layers_ok`)"),
    Key("sizing.gear_ratio", "number", default=1.0, lower=0.0, strict=True,
        description="motor / drum speed"),
    Key("sizing.efficiency", "number", default=1.0, lower=0.0, strict=True, upper=1.0,
        description="drive efficiency"),
    Key("sizing.motor_inertia", "number", unit="kg m^2", default=0.0, lower=0.0,
        description="rotor inertia"),
    Key("sizing.drum_inertia", "number", unit="kg m^2", default=0.0, lower=0.0,
        description="drum inertia without its rope (the rope's is added: docs/physics.md "
                    "§8)"),
    Key("reference", "mapping",
        description="published claims to compare with: `source`, `trajectory` (one of the "
                    "study's; both models needed), `claims`"),
    Key("reference.source", "str", default="", description="where the claims are published"),
    Key("reference.trajectory", "str", required=True,
        description="the study's trajectory the claims are about"),
    Key("reference.claims", "mapping", default=_EMPTY, allowed=_CLAIMS,
        description="claimed values: mean catenary/straight tension ratio, max and mean "
                    "epsilon [%], max omega [%] along the trajectory"),
)

_BY_PATH = {k.path: k for k in SCHEMA}
# mappings whose child keys are dotted names themselves
_DOTTED_CHILDREN = ("grid", "design_space.parameters")


def key(path: str) -> Key:
    """Return the row of ``path``, e.g. ``"sizing.safety_factor"``."""
    return _BY_PATH[path]


def _thaw(value):
    """Return a mutable copy of a stored default: tuples become lists, read-only mappings dicts."""
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    if isinstance(value, MappingProxyType):
        return {k: _thaw(v) for k, v in value.items()}
    return copy.deepcopy(value)


def default(path: str):
    """Return a fresh copy of the default of ``path`` (None when it has none)."""
    return _thaw(key(path).default)


def children(parent: str = "") -> tuple:
    """List the names of the child keys of ``parent`` in table order ("" for the top level).

    ``children("sizing")`` gives ``("objective", "safety_factor", ...)``,
    ``children("trajectories[]")`` the keys of one trajectory, ``children("workspace.*")``
    ``("min", "max", "num")`` and ``children("grid")`` the grid's dotted names.
    """
    prefix = f"{parent}." if parent else ""
    out = []
    for k in SCHEMA:
        rest = k.path[len(prefix):]
        if k.path.startswith(prefix) and rest and ("." not in rest
                                                   or parent in _DOTTED_CHILDREN):
            out.append(rest)
    return tuple(out)


def required(parent: str = "", form: str = "") -> tuple:
    """List the required child keys of ``parent`` that belong to ``form`` ("": to no form)."""
    prefix = f"{parent}." if parent else ""
    return tuple(c for c in children(parent)
                 if key(prefix + c).required and key(prefix + c).form == form)


def form_children(parent: str) -> dict:
    """Map each form of ``parent`` (in table order) to its child keys (see :class:`Key`)."""
    prefix = f"{parent}." if parent else ""
    out: dict = {}
    for c in children(parent):
        if key(prefix + c).form:
            out.setdefault(key(prefix + c).form, []).append(c)
    return out


def number_text(x: float) -> str:
    """Spell a limit: whole numbers in full (``4294967294``), others with ``:g``."""
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


def limits(k: Key) -> str:
    """Spell the limits of a number as the reference shows them: ``> 0``, ``in (0, 1]``."""
    lo = None if k.lower is None else number_text(k.lower)
    hi = None if k.upper is None else number_text(k.upper)
    if lo is None:
        return "" if hi is None else f"<= {hi}"
    if hi is None:
        return f"{'>' if k.strict else '>='} {lo}"
    return f"in {'(' if k.strict else '['}{lo}, {hi}]"


def _shown_default(k: Key) -> str:
    if k.required:
        if not k.form:
            return "required"
        others = [c for f, cs in form_children(k.path.rsplit(".", 1)[0]).items()
                  if f != k.form for c in cs]
        return "required without " + ", ".join(f"`{c}`" for c in others)
    if k.default is None:
        return ""
    return '`""`' if k.default == "" else f"`{_thaw(k.default)}`"


def schema_markdown() -> str:
    """Render the reference of every study key as Markdown (``studies/README.md``)."""
    lines = ["# Study files", "",
             "<!-- generated by `explorer schema`; do not edit by hand -->", "",
             "A study fans `explorer solve` over a grid of robot designs, cable models and a "
             "workspace of poses. Run one with `explorer run STUDY.yaml`; check one (and the "
             "size of its work) with `explorer check STUDY.yaml`.", "",
             "| key | type | unit | default | allowed | limits | description |",
             "|---|---|---|---|---|---|---|"]
    for k in SCHEMA:
        allowed = ", ".join(f"`{a}`" for a in k.allowed)
        lines.append(f"| `{k.path}` | {k.kind} | {k.unit} | {_shown_default(k)} | {allowed} | "
                     f"{limits(k)} | {k.description} |")
    lines += ["", "`design_id` is a design point's index in the grid's cartesian product "
              "(from 0, keys in the order the study writes them, the last varying fastest), "
              "or its row in a `design_space`'s sample.",
              "", "## Results", "",
              "`DIR/results/` (default `reports/<name>/results/`) is a parquet dataset, one row "
              "per (design point, model, pose): every grid key under its exact name, "
              "`design_id`, `model`, then the columns of `explorer solve`. Read it with "
              "`pandas.read_parquet(DIR / \"results\")` or DuckDB "
              "(`SELECT ... FROM 'DIR/results/*.parquet'`). `DIR/manifest.json` records the "
              "hashes of the study and of every file it uses, versions, the grid, chunks done "
              "and failed, status and limit counts per design and model, wall time and "
              "throughput.", ""]
    return "\n".join(lines)
