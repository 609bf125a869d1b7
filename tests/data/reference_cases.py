"""Reference-output cases of ``solve_tensions``: definitions, storage and comparison.

One place for what ``make_reference.py`` (writes the committed reference files),
``compare_reference.py`` (the 10^5-pose comparison) and ``tests/test_reference.py`` (the
10^3-pose test) share:

* the robots (:data:`ROBOTS`): the camera robot and the 8-cable rigid robot read from the
  copies in this folder, the random 4-, 5- and 6-cable point-mass robots built from fixed seeds
  by :func:`random_robot` (a copy of ``tests/conftest.random_robot``, so that a change there
  does not move the references);
* the poses (:func:`draw_poses`): uniform in a box per robot, from a fixed seed, drawn as one
  ``(N, k)`` block so that the first ``n`` poses of a larger draw are the ``n``-pose draw (the
  10^3 committed poses are the first rows of the 10^5 comparison);
* the cases: every robot x :data:`OBJECTIVES` x :data:`MODELS`, each solved with
  ``explorer.solve_tensions`` and its default method (``newton-kkt``) and iteration cap;
* the storage: one zstd parquet file per robot, one row per (objective, model, pose), with
  the git commit and the recipe in the schema metadata (key ``explorer.reference``);
* the comparison rules (:func:`compare_case`), as the issue states them: on rows ``ok`` in
  both, tensions [N] within 1e-7 x the pose's largest tension + 1e-9 N, lengths within 1e-7
  relative, lowest points within 1e-7 x max(|z|, 1 m); for ``min-max`` (whose distribution
  is not unique) only the largest tension along any cable, 1e-7 relative. Status flips are
  counted (at most ``max(1, ceil(1e-4 N))`` per N-pose case) and each must be explained:
  either side ``not-converged``, or the pose lies at a feasibility boundary, i.e. the current
  code gives the stored status at a pose within 1e-2 m (positions) / 1e-2 rad (angles) of it
  (:func:`explain_flip`; the active bounds of the ``ok`` side are printed alongside).
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
REFERENCE_DIR = HERE / "reference"
CAMERA_ROBOT_FILE = HERE / "liu_qiu_2015_camera_robot.yaml"
RIGID_ROBOT_FILE = HERE / "field_robot_8_cable_rigid.yaml"

OBJECTIVES = ("min-variance", "min-norm", "mid-range", "min-max")
MODELS = ("catenary", "straight")
# per-cable result fields, stored as FIELD_i (i = 1..m, as `explorer solve` names them)
TENSION_FIELDS = ("horizontal", "vertical", "tension_platform", "tension_exit")
LENGTH_FIELDS = ("length", "stretched_length")
CABLE_FIELDS = TENSION_FIELDS + LENGTH_FIELDS + ("lowest_z",)
POSE_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")
METADATA_KEY = b"explorer.reference"
FORMAT = 1

# tolerances of the comparison (the numbers)
RELATIVE = 1e-7
ABSOLUTE_TENSION = 1e-9          # N
LOWEST_Z_SCALE = 1.0             # m
FLIP_RATE = 1e-4                 # allowed flips: max(1, ceil(FLIP_RATE * N))
BOUND_RELATIVE = 1e-3            # "active bound" on the ok side of a flip (reported)

#: Stored min-max largest tensions [N] known to be wrong, each with the value compared in its
#: place: (robot, objective, model, pose index) -> (largest tension [N], why). The evidence is
#: tests/test_min_max_check.py, which checks each corrected value independently of the solver.
CORRECTIONS = {
    ("random-5", "min-max", "catenary", 760): (
        1395.311796664076,
        "stored 1583.63 N: the epigraph barrier's KKT point, not the least largest tension. "
        "A distribution with 1395.31 N exists (equilibrium to 1e-9 N and every bound met, "
        "checked with explorer.physics.cable_state), and a multistart search finds the same "
        "least value; corrected with the min-max check of tolerances.MINMAX_CHECK"),
}
NEIGHBOUR_STEPS = (1e-4, 1e-3, 1e-2)   # m for x, y, z; rad for roll, pitch, yaw


def random_robot(rng, m=4, mass=None, density=None, tmin=None, tmax=None):
    """A random frame: m exits on a jittered ring 20-80 m wide, 10-30 m high.

    A verbatim copy of ``tests/conftest.random_robot`` (commit 7f4d686): the same draws in the
    same order from ``rng``.
    """
    from explorer.physics import Robot

    angles = np.sort(rng.uniform(0, 2 * np.pi, m)) + np.linspace(0, 0.3, m)
    radius = rng.uniform(10, 40, m)
    exits = np.column_stack([50 + radius * np.cos(angles), 50 + radius * np.sin(angles),
                             rng.uniform(10, 30, m)])
    return Robot(exit_points=exits,
                 platform_mass=mass if mass is not None else rng.uniform(5, 80),
                 cable_density=density if density is not None else rng.uniform(0.05, 1.0),
                 min_tension=tmin if tmin is not None else rng.uniform(1, 50),
                 max_tension=tmax if tmax is not None else rng.uniform(800, 5000),
                 gravity=9.81)


@dataclass(frozen=True)
class RobotCase:
    """A robot of the references, how it is built and where its poses are drawn.

    Attributes
    ----------
    name : str
        Also the file stem: ``<name>.parquet``.
    description : str
    pose_seed : int
        Seed of ``numpy.random.default_rng`` for the poses.
    robot_seed : int or None
        Seed of the random robot (None: read from a file).
    """

    name: str
    description: str
    pose_seed: int
    robot_seed: int | None = None
    n_cables: int | None = None
    robot_file: Path | None = None
    inextensible: bool = False
    box: dict = field(default_factory=dict)

    def build(self):
        """The :class:`explorer.physics.Robot` of this case."""
        from explorer import load_robot

        if self.robot_file is not None:
            robot = load_robot(self.robot_file)
            if self.inextensible:   # as explorer/benchmarks.py:_rigid_rows does
                robot = replace(robot, cable_stiffness=np.inf)
            return robot
        return random_robot(np.random.default_rng(self.robot_seed), m=self.n_cables)

    def pose_box(self, robot=None):
        """``(low, high)`` arrays of the pose box [m, rad]."""
        if self.box:
            keys = POSE_COLUMNS[:len(self.box)]
            return (np.array([self.box[k][0] for k in keys], float),
                    np.array([self.box[k][1] for k in keys], float))
        robot = robot if robot is not None else self.build()
        exits = robot.exit_points
        margin = RANDOM_BOX_MARGIN
        low = np.array([exits[:, 0].min() - margin, exits[:, 1].min() - margin, 0.0])
        high = np.array([exits[:, 0].max() + margin, exits[:, 1].max() + margin,
                         exits[:, 2].max() + RANDOM_BOX_ABOVE])
        return low, high

    def recipe(self) -> dict:
        """JSON-able description of the robot and its pose draw."""
        low, high = self.pose_box()
        out = {"description": self.description, "pose_seed": self.pose_seed,
               "pose_box": {k: [float(a), float(b)]
                            for k, a, b in zip(POSE_COLUMNS, low, high)}}
        if self.robot_file is not None:
            out["robot_file"] = str(self.robot_file.relative_to(ROOT))
            out["inextensible"] = self.inextensible
        else:
            out["robot_seed"] = self.robot_seed
            out["n_cables"] = self.n_cables
        return out


# random robots' pose box: the exits' horizontal bounding box grown by this much [m], z from
# 0 to the highest exit plus RANDOM_BOX_ABOVE [m]
RANDOM_BOX_MARGIN = 5.0
RANDOM_BOX_ABOVE = 5.0
RIGID_BOX = {"x": (-24.0, 24.0), "y": (-15.0, 15.0), "z": (2.0, 20.0),
             "roll": (-0.1, 0.1), "pitch": (-0.1, 0.1), "yaw": (-0.1, 0.1)}

ROBOTS = {c.name: c for c in (
    RobotCase("camera", "Liu & Qiu's camera robot (tests/data/liu_qiu_2015_camera_robot.yaml),"
              " poses beyond the frame and above the exits: reach and bounds infeasible too",
              pose_seed=20151, robot_file=CAMERA_ROBOT_FILE,
              box={"x": (-5.0, 105.0), "y": (-5.0, 95.0), "z": (-2.0, 25.0)}),
    RobotCase("random-4", "random point-mass robot, 4 cables (random_robot, seed 401)",
              pose_seed=40401, robot_seed=401, n_cables=4),
    RobotCase("random-5", "random point-mass robot, 5 cables (random_robot, seed 514)",
              pose_seed=50501, robot_seed=514, n_cables=5),
    RobotCase("random-6", "random point-mass robot, 6 cables (random_robot, seed 628)",
              pose_seed=60601, robot_seed=628, n_cables=6),
    RobotCase("rigid-8-inextensible", "8-cable rigid robot "
              "(tests/data/field_robot_8_cable_rigid.yaml) with cable_stiffness = inf",
              pose_seed=8801, robot_file=RIGID_ROBOT_FILE, inextensible=True, box=RIGID_BOX),
    RobotCase("rigid-8-elastic", "8-cable rigid robot "
              "(tests/data/field_robot_8_cable_rigid.yaml) as in the file, EA = 2.6e6 N",
              pose_seed=8802, robot_file=RIGID_ROBOT_FILE, box=RIGID_BOX),
)}


def draw_poses(case: RobotCase, n: int, robot=None) -> np.ndarray:
    """``n`` poses uniform in the case's box, one ``(n, k)`` draw from its seed.

    The draw fills row by row, so the first ``n`` poses of a larger draw are these.
    """
    low, high = case.pose_box(robot)
    rng = np.random.default_rng(case.pose_seed)
    return rng.uniform(low, high, size=(n, low.size))


def robot_record(robot) -> dict:
    """JSON-able record of a Robot's numbers (non-finite numbers as strings)."""
    def num(a):
        if a is None:
            return None
        a = np.asarray(a, float)
        if a.ndim == 0:
            v = float(a)
            return v if math.isfinite(v) else str(v)
        return [num(v) for v in a]

    return {"exit_points": num(robot.exit_points), "platform_mass": num(robot.platform_mass),
            "cable_density": num(robot.cable_density), "min_tension": num(robot.min_tension),
            "max_tension": num(robot.max_tension), "gravity": num(robot.gravity),
            "external_force": num(robot.external_force),
            "external_moment": num(robot.external_moment),
            "attachments": num(robot.attachments), "centre_of_mass": num(robot.centre_of_mass),
            "cable_stiffness": num(robot.cable_stiffness)}


def solve_arrays(robot, poses, objective, model) -> dict:
    """Solve one case with today's public entry point; the stored fields as arrays."""
    from explorer import solve_tensions

    res = solve_tensions(robot, poses, objective=objective, model=model)
    out = {"status": np.asarray(res.status_names, dtype=object),
           "iterations": np.asarray(res.iterations, dtype=np.int32),
           "residual": np.asarray(res.residual, float)}
    for name in CABLE_FIELDS:
        out[name] = np.asarray(getattr(res, name), float)
    return out


def case_frame(robot, poses, objective, model):
    """The rows of one case as a DataFrame (objective, model, pose, pose columns, results)."""
    import pandas as pd

    arrays = solve_arrays(robot, poses, objective, model)
    n = poses.shape[0]
    cols = {"objective": [objective] * n, "model": [model] * n,
            "pose": np.arange(n, dtype=np.int32)}
    for k, name in enumerate(POSE_COLUMNS[:poses.shape[1]]):
        cols[name] = poses[:, k]
    cols["status"] = arrays["status"]
    cols["iterations"] = arrays["iterations"]
    cols["residual"] = arrays["residual"]
    for name in CABLE_FIELDS:
        for i in range(robot.n_cables):
            cols[f"{name}_{i + 1}"] = arrays[name][:, i]
    return pd.DataFrame(cols)


def git_state() -> dict:
    """HEAD commit of the repository, and whether explorer/ differs from it."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                              text=True, check=True).stdout.strip()

    return {"commit": git("rev-parse", "HEAD"),
            "explorer_modified": bool(git("status", "--porcelain", "--", "explorer"))}


def write_robot(case: RobotCase, n_poses: int, out_dir: Path, metadata: dict) -> Path:
    """Solve every (objective, model) of a robot at ``n_poses`` and write its parquet file."""
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    robot = case.build()
    poses = draw_poses(case, n_poses, robot)
    frames = [case_frame(robot, poses, objective, model)
              for objective in OBJECTIVES for model in MODELS]
    df = pd.concat(frames, ignore_index=True)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(metadata, robot=case.name, recipe=case.recipe(), n_poses=n_poses,
                robot_numbers=robot_record(robot), objectives=list(OBJECTIVES),
                models=list(MODELS), format=FORMAT)
    if case.robot_file is not None:
        from explorer.provenance import sha256_file
        meta["robot_file_sha256"] = sha256_file(case.robot_file)
    schema_meta = dict(table.schema.metadata or {})
    schema_meta[METADATA_KEY] = json.dumps(meta).encode()
    table = table.replace_schema_metadata(schema_meta)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{case.name}.parquet"
    tmp = out_dir / f".{case.name}.parquet.tmp"
    pq.write_table(table, tmp, compression="zstd", compression_level=12)
    tmp.replace(path)
    return path


def load_reference(directory: Path, name: str):
    """``(DataFrame, metadata dict)`` of a robot's reference file."""
    import pyarrow.parquet as pq

    table = pq.read_table(Path(directory) / f"{name}.parquet")
    meta = json.loads(table.schema.metadata[METADATA_KEY])
    return table.to_pandas(), meta


# ----------------------------------------------------------------------------- comparison

@dataclass
class Flip:
    """A pose whose status differs between the reference and the current code."""

    pose_index: int
    pose: np.ndarray
    reference: str
    current: str
    explanation: str | None    # None: unexplained (a failure)
    bounds: str                # the ok side's active bounds, for the record

    def __str__(self):
        pose = ", ".join(f"{v:.6g}" for v in self.pose)
        why = self.explanation or "UNEXPLAINED: no boundary found"
        return (f"pose {self.pose_index} ({pose}): {self.reference} -> {self.current}; {why}"
                f"{'; ' + self.bounds if self.bounds else ''}")


@dataclass
class Comparison:
    """The outcome of comparing one case with its reference."""

    robot: str
    objective: str
    model: str
    rows: int
    ok_both: int
    tension: float          # max |dT| / (pose's largest tension); min-max: largest tension
    length: float           # max |dL| / L (nan for min-max)
    lowest_z: float         # max |dz| / max(|z|, 1 m) (nan for min-max)
    out_of_tolerance: list  # descriptions of rows beyond the tolerances
    flips: list             # Flip
    allowed_flips: int

    @property
    def label(self):
        return f"{self.robot}/{self.objective}/{self.model}"

    def problems(self) -> list[str]:
        """What fails the rules (empty when the case passes)."""
        out = list(self.out_of_tolerance)
        if len(self.flips) > self.allowed_flips:
            out.append(f"{len(self.flips)} status flips, at most {self.allowed_flips} allowed")
        out += [f"unexplained flip: {f}" for f in self.flips if f.explanation is None]
        return out

    def flip_summary(self) -> str:
        if not self.flips:
            return "-"
        counts = {}
        for f in self.flips:
            key = f"{f.reference}->{f.current}"
            counts[key] = counts.get(key, 0) + 1
        return ", ".join(f"{v} {k}" for k, v in counts.items())


def allowed_flips(n_rows: int) -> int:
    """At most max(1, ceil(1e-4 N)) status flips in an N-pose case."""
    return max(1, math.ceil(FLIP_RATE * n_rows))


def _cables(df, name, m):
    return df[[f"{name}_{i + 1}" for i in range(m)]].to_numpy(float)


def _largest(tp, te):
    return np.max(np.maximum(tp, te), axis=1)


def _active_bounds(robot, row, model) -> str:
    """The bounds within BOUND_RELATIVE of being active on an ok row (dict of cable arrays).

    The smallest tension along a cable is H where its lowest point lies inside the span
    (vertical pull negative at the platform, positive at the exit, ``V_B = V_A + w L``),
    else the smaller end tension; the largest is the larger end tension.
    """
    w = robot.cable_density * robot.gravity if model == "catenary" else 0.0
    v_exit = row["vertical"] + w * row["length"]
    smallest = np.where((row["vertical"] < 0) & (v_exit > 0), row["horizontal"],
                        np.minimum(row["tension_platform"], row["tension_exit"]))
    largest = np.maximum(row["tension_platform"], row["tension_exit"])
    parts = []
    for i in range(robot.n_cables):
        if largest[i] >= robot.max_tension[i] * (1 - BOUND_RELATIVE):
            parts.append(f"cable {i + 1} at max_tension ({largest[i]:.6g} N)")
        if smallest[i] <= robot.min_tension[i] * (1 + BOUND_RELATIVE):
            parts.append(f"cable {i + 1} at min_tension ({smallest[i]:.6g} N)")
    return "active bounds: " + (", ".join(parts) if parts else "none")


def explain_flip(robot, pose, reference, current, objective, model) -> str | None:
    """Why a pose's status flipped, or None when no explanation holds.

    A flip is explained when either side is ``not-converged`` (no verdict was made), or when
    the pose lies at a feasibility boundary: the current code gives the stored status at a
    pose moved by +-step along one coordinate, for step = 1e-4, 1e-3 or 1e-2 (m for x, y, z;
    rad for roll, pitch, yaw).
    """
    from explorer import solve_tensions

    if "not-converged" in (reference, current):
        return "not-converged: no verdict on one side"
    k = pose.size
    for step in NEIGHBOUR_STEPS:
        moved = np.repeat(pose[None, :], 2 * k, axis=0)
        for j in range(k):
            moved[2 * j, j] += step
            moved[2 * j + 1, j] -= step
        names = solve_tensions(robot, moved, objective=objective, model=model).status_names
        hits = [f"{'+-'[s % 2]}{POSE_COLUMNS[s // 2]}" for s in range(2 * k)
                if names[s] == reference]
        if hits:
            return (f"feasibility boundary: the current code gives {reference} at "
                    f"{step:g} along {', '.join(hits)}")
    return None


def compare_case(robot, reference_df, objective, model, name="") -> Comparison:
    """Re-solve one case's stored poses with the current code and compare (module rules)."""
    ref = reference_df[(reference_df["objective"] == objective)
                       & (reference_df["model"] == model)].sort_values("pose")
    m = robot.n_cables
    k = 6 if "roll" in ref.columns else 3
    poses = ref[list(POSE_COLUMNS[:k])].to_numpy(float)
    new = solve_arrays(robot, poses, objective, model)
    old = {name_: _cables(ref, name_, m) for name_ in CABLE_FIELDS}
    old_status = ref["status"].to_numpy(object)
    new_status = new["status"]
    n = poses.shape[0]
    both = (old_status == "ok") & (new_status == "ok")
    problems = []

    def check(label, diff, scale, extra=0.0):
        """Max of diff / scale over the ok-both rows; record rows beyond RELATIVE."""
        d, s = diff[both], scale[both]
        if d.size == 0:
            return float("nan")
        bad = ~(d <= RELATIVE * s + extra)          # NaN counts as bad
        if bad.ndim > 1:
            bad = bad.any(axis=1)
        rel = np.where(np.isfinite(d), d, np.inf) / s
        if np.any(bad):
            rows = np.flatnonzero(both)[bad]
            worst = float(np.max(rel))
            problems.append(f"{label}: {bad.sum()} rows beyond tolerance, worst relative "
                            f"difference {worst:.3g}, pose indices {rows[:10].tolist()}")
        return float(np.max(rel))

    t_old = _largest(old["tension_platform"], old["tension_exit"])
    t_new = _largest(new["tension_platform"], new["tension_exit"])
    if objective == "min-max":
        for (robot_name, objective_, model_, pose), (value, _) in CORRECTIONS.items():
            if (robot_name, objective_, model_) == (name, objective, model):
                t_old[pose] = value
        tension = check("largest tension", np.abs(t_new - t_old), t_old)
        length = lowest = float("nan")
    else:
        tension = 0.0
        for f in TENSION_FIELDS:
            tension = max(tension, check(f, np.abs(new[f] - old[f]), t_old[:, None],
                                         ABSOLUTE_TENSION))
        length = max(check(f, np.abs(new[f] - old[f]), np.abs(old[f])) for f in LENGTH_FIELDS)
        lowest = check("lowest_z", np.abs(new["lowest_z"] - old["lowest_z"]),
                       np.maximum(np.abs(old["lowest_z"]), LOWEST_Z_SCALE))
    flips = []
    for r in np.flatnonzero(old_status != new_status):
        ok_side = ({f: old[f][r] for f in CABLE_FIELDS} if old_status[r] == "ok" else
                   {f: new[f][r] for f in CABLE_FIELDS} if new_status[r] == "ok" else None)
        flips.append(Flip(int(ref["pose"].iloc[r]), poses[r], old_status[r], new_status[r],
                          explain_flip(robot, poses[r], old_status[r], new_status[r],
                                       objective, model),
                          _active_bounds(robot, ok_side, model) if ok_side is not None else ""))
    return Comparison(name, objective, model, n, int(both.sum()), tension, length, lowest,
                      problems, flips, allowed_flips(n))


def check_robot_numbers(case: RobotCase, robot, meta) -> list[str]:
    """Differences between the robot rebuilt now and the one recorded in the metadata."""
    now, then = robot_record(robot), meta["robot_numbers"]
    return [f"{case.name}: robot {k} is {now[k]} now, {then[k]} in the reference"
            for k in now if now[k] != then.get(k)]


def format_table(comparisons) -> str:
    """The comparison as a plain-text table, one line per case, flips listed below."""
    def g(v):
        return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2e}"

    head = (f"{'case':44} {'rows':>7} {'ok both':>7} {'tension':>9} {'length':>9} "
            f"{'lowest_z':>9} {'flips':>5}  statuses")
    lines = [head, "-" * len(head)]
    for c in comparisons:
        lines.append(f"{c.label:44} {c.rows:7d} {c.ok_both:7d} {g(c.tension):>9} "
                     f"{g(c.length):>9} {g(c.lowest_z):>9} {len(c.flips):5d}  "
                     f"{c.flip_summary()}")
    lines.append("tension: max |dT| / (the pose's largest tension) over H, V, T_platform, "
                 "T_exit; min-max: largest tension only, relative. length: max |dL| / L over "
                 "length and stretched_length. lowest_z: max |dz| / max(|z|, 1 m). All on "
                 "rows ok in both.")
    for c in comparisons:
        for f in c.flips:
            lines.append(f"  flip {c.label}: {f}")
        for p in c.out_of_tolerance:
            lines.append(f"  FAIL {c.label}: {p}")
    return "\n".join(lines)
