"""Cable and motor sizing from the worst-case tension (docs/physics.md §8).

Per design point and model, over the study's required poses (its workspace) and samples (its
trajectories): the largest tension along any cable (its upper end), where it occurs, the
rope it calls for and the drum and motor figures. A design that leaves any required pose or
sample not ``ok`` does not meet its workspace: its row says so, with the count, and sizes
nothing. With ``select_cable`` each catalogue cable, lightest first, is re-solved with its own
density and the upper bound ``min(cable.max_tension, breaking_load / safety_factor)``; the
first for which every required pose and sample is ``ok`` is chosen (so it is, by construction,
stable under re-solving with its own density). When none is, even the strongest with its
breaking bound lifted, the row's counts are the design's own (its own rope and bounds, as its
stored results show). Selection changes a rope's density and upper bound, and, for an elastic
robot, its stiffness where the catalogue gives the rope's EA (``stiffness``); a catalogue
without it leaves the robot file's EA. Without it,
the lightest rope whose breaking load covers ``safety_factor`` x the worst tension is
named, and ``density_ok`` says whether that rope is no heavier than the density the design
was solved with (its lightest cable's, where the cables differ).

The winch figures (docs/physics.md §8, arithmetic in :mod:`.winch`) come from the accepted
solve's trajectory samples, with the four-quadrant motor torque (τ/η motoring or holding, τη
generating); the drum's stroke from its required poses and samples. Each row also returns
its trajectories' figures (:data:`PER_TRAJECTORY`) and its samples (:data:`SERIES`), which
the driver writes to DIR/sizing_per_trajectory.csv and DIR/sizing_trajectories.parquet; a
row that sizes nothing has NaN figures and no samples.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pyarrow as pa

from ..solvers.status import LIMIT_NAMES
from ..storage.design_columns import MOTOR_TORQUE, SIZING_COLUMNS, SIZING_TYPES, lead_fields
from ..storage.layout import FORMAT_VERSION, VERSION_KEY
from ..study.spec import Study
from .paths import solve_path, solve_required
from .summaries import TIE
from .winch import drum_winding, rope_inertia, series_figures, winch_series

__all__ = ["COLUMNS", "PER_TRAJECTORY", "SERIES", "DesignSizing", "StudySizing", "rope_robot",
           "size_design", "size_study"]

COLUMNS = SIZING_COLUMNS
# the trajectory figures (winch.series_figures), per design x model x trajectory
PER_TRAJECTORY = ("motor_torque", "motor_torque_motoring", "motor_torque_braking",
                  "motor_torque_rms", "motor_speed", "motor_speed_rpm", "power",
                  "power_regenerative", "energy_motoring", "energy_regenerated")
# per-cable column stem of the sizing pass's samples -> (WinchSeries field, unit, description)
SERIES = {
    "tension_exit": ("tension_exit", "N", "tension at the exit (winch) end"),
    "speed": ("speed", "m/s", "dL/dt of the unstretched length (negative reeling in)"),
    "acceleration": ("acceleration", "m/s^2", "d2L/dt2 of the unstretched length"),
    "drum_torque": ("drum_torque", "N m", "T r"),
    "motor_torque": ("motor_torque", "N m", "signed, positive reeling in: " + MOTOR_TORQUE),
    "motor_speed": ("motor_speed", "rad/s", "ω_m = −i (dL/dt) / r, positive reeling in"),
    "power": ("power", "W", "τ_motor ω_m; negative where the motor generates"),
}


@dataclass(frozen=True)
class DesignSizing:
    """What sizing one design x model gives (one dask task's result).

    ``row``: the sizing row (:data:`COLUMNS`); ``per_trajectory``: one row of the
    :data:`PER_TRAJECTORY` figures per trajectory; ``series``: the samples of the accepted
    solve (:data:`SERIES`), None when the row sizes nothing.
    """

    row: dict
    per_trajectory: list
    series: pa.Table | None


@dataclass(frozen=True)
class StudySizing:
    """The sizing of a study: the three tables the driver writes."""

    table: pa.Table              # sizing.parquet / sizing.csv
    per_trajectory: pa.Table     # sizing_per_trajectory.csv
    series: pa.Table             # sizing_trajectories.parquet


def _solve_all(study: Study, robot, model):
    """Solve the workspace and every trajectory; returns the arrays the sizing needs.

    The workspace is solved for every case of its acceleration requirement (each row the
    worst or the first failing case, :func:`.paths.solve_required`), the trajectories with
    the platform's inertia where their ``dynamics`` says so.
    """
    objective = study.sizing.objective or study.objective
    kw = dict(model=model, objective=objective, method=study.method)
    ws, _ = solve_required(robot, study.workspace.poses(robot), study.workspace.acceleration,
                           **kw)
    trajectories = []
    for traj in study.trajectories:
        t, _, result = solve_path(robot, traj, **kw)
        trajectories.append((t, result))
    return ws, trajectories


def _stiffness(robot, cable) -> dict:
    """Give the rope's EA for an elastic robot where the catalogue has it (``replace`` keywords).

    An inextensible robot stays inextensible (its model leaves stretch out), and a rope
    without a catalogue EA keeps the robot file's.
    """
    if robot.elastic and cable.stiffness is not None:
        return {"cable_stiffness": np.full(robot.n_cables, cable.stiffness)}
    return {}


def rope_robot(study: Study, robot, cable):
    """Return ``robot`` built with catalogue ``cable``, as the sizing's selection solves it.

    Its density, its EA where the robot is elastic (:func:`_stiffness`), and the upper bound
    min(max_tension, breaking load / safety factor) [N].
    """
    bound = np.minimum(robot.max_tension, cable.breaking_load / study.sizing.safety_factor)
    return replace(robot, cable_density=cable.density, max_tension=bound,
                   **_stiffness(robot, cable))


def _fails_on(study: Study, robot, model, probe) -> bool:
    """Whether one of the workspace poses ``probe`` (indices) is not ok for ``robot``.

    A rope is rejected as soon as one required pose fails with it, and the poses the last
    (lighter) rope failed on are the likeliest to fail again: solving those first spares
    the whole workspace's solve of every rope that cannot be chosen. Each pose is solved on
    its own (the kernel carries nothing from one pose to the next), so a pose's status in
    this solve is its status in the whole workspace's (tests/test_sizing_report.py checks
    it); only the rope chosen, or the last one tried, is solved over everything.
    """
    if len(probe) == 0:
        return False
    objective = study.sizing.objective or study.objective
    poses = study.workspace.poses(robot)[probe]
    result, _ = solve_required(robot, poses, study.workspace.acceleration, model=model,
                               objective=objective, method=study.method)
    return bool(np.any(result.status != 0))


def _clearance(results):
    """Figures of the cables' heights and clearances over the ok rows of TensionResults.

    ``min_lowest_z``: the lowest point of any cable [m]; ``min_clearance``: the smallest
    signed clearance from the floor and the obstacles [m] (NaN without environment);
    ``min_cable_gap``: the smallest distance between two cables [m] (NaN unless the
    environment sets ``cable_gap``); and
    ``count_limit_<limit>``: the required poses and samples (every row) per limit.
    """
    def smallest(values):
        v = [np.nanmin(a[r.status == 0]) for a, r in values
             if np.any(r.status == 0) and np.any(np.isfinite(a[r.status == 0]))]
        return float(min(v)) if v else np.nan

    out = {"min_lowest_z": smallest([(r.lowest_z, r) for r in results]),
           "min_clearance": smallest([(r.clearance, r) for r in results]),
           "min_cable_gap": smallest([(r.cable_gap, r) for r in results])}
    for code, name in enumerate(LIMIT_NAMES):
        out[f"count_limit_{name}"] = sum(int(np.sum(r.limit == code)) for r in results)
    return out


def _worst(results):
    """Worst upper-end tension over TensionResults: (count not ok, T, cable, pose, longest).

    Ties (within :data:`.summaries.TIE`: symmetric cables at symmetric poses) go to the
    lowest cable, then the lowest pose (x, then y, then z), as in designs.parquet, so that
    the sizing and the designs name the same cable and pose.
    """
    bad = sum(int(np.sum(r.status != 0)) for r in results)
    oks = [(r, r.status == 0) for r in results if np.any(r.status == 0)]
    uppers = [(np.maximum(r.tension_platform, r.tension_exit)[ok], r.poses[ok]) for r, ok in oks]
    longest = max((float(np.nanmax(r.length[ok])) for r, ok in oks), default=0.0)
    if not uppers:
        return bad, -np.inf, 0, np.full(3, np.nan), longest
    top = max(float(np.max(u)) for u, _ in uppers)
    tied = []                                   # (cable index, pose) within TIE of top
    for upper, poses in uppers:
        for i in np.flatnonzero(np.max(upper, axis=0) >= top * (1.0 - TIE)):
            at = np.flatnonzero(upper[:, i] >= top * (1.0 - TIE))
            k = at[np.lexsort(poses[at, :3].T[::-1])[0]]
            tied.append((int(i), poses[k]))
    cable, pose = min(tied, key=lambda p: (p[0], tuple(p[1][:3])))
    return bad, top, cable + 1, pose, longest


def _length_range(results):
    """Return each cable's (longest, shortest) unstretched length [m] over the ok rows.

    Two (m,) arrays; None when no row is ok.
    """
    lengths = [r.length[r.status == 0] for r in results if np.any(r.status == 0)]
    if not lengths:
        return None
    lengths = np.concatenate(lengths)
    return np.max(lengths, axis=0), np.min(lengths, axis=0)


def _stroke(results):
    """Return the working stroke [m] over the ok rows of TensionResults.

    Per cable the longest minus the shortest unstretched length, the largest over cables
    (NaN when no row is ok).
    """
    extremes = _length_range(results)
    return np.nan if extremes is None else float(np.max(extremes[0] - extremes[1]))


def _winch(sizing, solved, density):
    """Return the WinchSeries of each solved trajectory: [(t, WinchSeries), ...].

    ``solved`` is ``(workspace result, [(t, trajectory result), ...])``, every row ok;
    ``density`` [kg/m] the rope's on the drums. Each drum's inertia carries its rope's
    (:func:`.winch.rope_inertia`), with its cable's longest length over those rows.
    """
    ws, trajectories = solved
    longest, _ = _length_range([ws] + [r for _, r in trajectories])
    drum = sizing.drum_inertia + rope_inertia(longest, density, sizing.drum_radius,
                                              sizing.dead_wraps)
    kw = dict(drum_radius=sizing.drum_radius, gear_ratio=sizing.gear_ratio,
              efficiency=sizing.efficiency, motor_inertia=sizing.motor_inertia,
              drum_inertia=drum)
    return [(t, winch_series(t, res.length, res.tension_exit, **kw)) for t, res in trajectories]


_NOT_SIZED = {k: None if SIZING_TYPES.get(k) in (pa.bool_(), pa.string(), pa.int32(), pa.int64())
              else np.nan for k in COLUMNS}


def _row(study, design, model, solved, cable, shortfall, series):
    """Build the sizing row of an accepted (or final) solve; ``series`` from _winch."""
    sizing = study.sizing
    ws, trajectories = solved
    results = [ws] + [r for _, r in trajectories]
    bad, worst, cable_i, pose, longest = _worst(results)
    row = dict(study.design_values(design))
    row.update(design_id=design, model=model, objective=sizing.objective or study.objective)
    if bad:
        row.update(_NOT_SIZED, meets_workspace=False, infeasible_count=bad,
                   shortfall=shortfall, **{k: v for k, v in _clearance(results).items()
                                           if k.startswith("count_limit_")})
        return row
    row.update(meets_workspace=True, infeasible_count=0, **_clearance(results))
    r, i, eta = sizing.drum_radius, sizing.gear_ratio, sizing.efficiency
    holding = worst * r / (i * eta)
    figures = series_figures(series)
    diameter = cable.diameter if cable else np.nan
    min_r = sizing.drum_ratio * diameter / 2
    stroke = _stroke(results)
    winding = drum_winding(stroke, r, sizing.dead_wraps, diameter, sizing.drum_length,
                           sizing.max_layers)
    # the rope's density must not exceed the one the design was solved with (the lightest
    # cable's, with per-cable densities), or its sag (and so its worst tension) was
    # underestimated; a selected rope was solved with its own
    density_ok = (bool(cable.density <= float(np.min(study.design_robot(design).cable_density))
                       * (1 + 1e-12)) or sizing.select_cable) if cable else None
    row.update(figures)
    row.update(cable=cable.name if cable else None,
               cable_density=cable.density if cable else np.nan, density_ok=density_ok,
               worst_tension=worst, worst_cable=cable_i, worst_x=float(pose[0]),
               worst_y=float(pose[1]), worst_z=float(pose[2]),
               required_breaking_load=sizing.safety_factor * worst,
               breaking_load=cable.breaking_load if cable else np.nan, shortfall=shortfall,
               min_drum_radius=min_r, drum_radius_ok=bool(r >= min_r) if cable else None,
               drum_capacity=longest, drum_torque=worst * r, holding_torque=holding,
               motor_torque=max(holding, figures["motor_torque"]) if series else holding,
               stroke=stroke, drum_turns=winding.turns,
               drum_length_required=winding.length_required, drum_layers=winding.layers,
               drum_layers_ok=winding.layers_ok)
    return row


def _series_table(study, design, model, trajectories, series) -> pa.Table:
    """Tabulate one design x model's samples as the sizing pass solved them (SERIES)."""
    values = study.design_values(design)
    columns = {"trajectory": [], "design_id": [], **{k: [] for k in values}, "model": [],
               "t": []}
    m = study.robot.n_cables
    columns.update({f"{stem}_{c}": [] for stem in SERIES for c in range(1, m + 1)})
    for traj, (t, winch) in zip(study.trajectories, series):
        n = len(t)
        columns["trajectory"].append(np.full(n, traj.name, dtype=object))
        columns["design_id"].append(np.full(n, design, dtype=np.int32))
        for k, v in values.items():
            columns[k].append(np.full(n, v, dtype=float))
        columns["model"].append(np.full(n, model, dtype=object))
        columns["t"].append(np.asarray(t, float))
        for stem, (attr, _, _) in SERIES.items():
            block = getattr(winch, attr)
            for c in range(m):
                columns[f"{stem}_{c + 1}"].append(block[:, c])
    schema = series_schema(study)
    return pa.Table.from_arrays([pa.array(np.concatenate(columns[f.name]) if columns[f.name]
                                          else [], type=f.type) for f in schema],
                                schema=schema)


def series_schema(study: Study) -> pa.Schema:
    """Return the schema of DIR/sizing_trajectories.parquet (units in the field metadata)."""
    def field(name, typ, unit, description):
        return pa.field(name, typ, metadata={"unit": unit, "description": description})

    fields = [field("trajectory", pa.string(), "", "trajectory name"),
              field("design_id", pa.int32(), "", "index of the design point in the grid")]
    fields += [field(k, pa.float64(), u, f"grid key {k}") for k, u in study.grid_units.items()]
    fields += [field("model", pa.string(), "", "cable model"),
               field("t", pa.float64(), "s", "time from the path's start")]
    fields += [field(f"{stem}_{c}", pa.float64(), unit, f"cable {c}: {description}")
               for stem, (_, unit, description) in SERIES.items()
               for c in range(1, study.robot.n_cables + 1)]
    return pa.schema(fields, metadata={VERSION_KEY: FORMAT_VERSION.encode()})


def _sized(study, design, model, solved, cable, shortfall=np.nan) -> DesignSizing:
    """Size one design x model from its accepted (or final) solve ``(ws, trajectories)``."""
    bad = _worst([solved[0]] + [r for _, r in solved[1]])[0]
    # the rope on the drums: the one chosen, else the design's heaviest cable
    density = cable.density if cable else float(np.max(study.design_robot(design).cable_density))
    series = [] if bad else _winch(study.sizing, solved, density)
    row = _row(study, design, model, solved, cable, shortfall, series)
    per_trajectory = []
    for k, traj in enumerate(study.trajectories):
        figures = series_figures(series[k:k + 1]) if series else dict.fromkeys(PER_TRAJECTORY,
                                                                               np.nan)
        per_trajectory.append({"design_id": design, **study.design_values(design),
                               "model": model, "trajectory": traj.name, **figures})
    table = _series_table(study, design, model, solved[1], series) if series else None
    return DesignSizing(row=row, per_trajectory=per_trajectory, series=table)


def size_design(study: Study, design: int, model: str) -> DesignSizing:
    """Size one design point x model: its row, per-trajectory figures and samples."""
    sizing = study.sizing
    robot = study.design_robot(design)
    if not sizing.select_cable:
        solved = _solve_all(study, robot, model)
        bad, worst = _worst([solved[0]] + [r for _, r in solved[1]])[:2]
        required = sizing.safety_factor * worst
        cable = next((c for c in sizing.catalogue if c.breaking_load >= required), None)
        shortfall = np.nan if cable or bad else required - sizing.catalogue[-1].breaking_load
        return _sized(study, design, model, solved, cable, shortfall)
    probe = np.zeros(0, dtype=np.intp)  # workspace poses the last rope tried left not ok
    for cable in sizing.catalogue:
        if np.any(cable.breaking_load / sizing.safety_factor <= robot.min_tension):
            continue                    # (the bound min(max_tension, ...) is no higher)
        candidate = rope_robot(study, robot, cable)
        if _fails_on(study, candidate, model, probe):
            continue
        solved = _solve_all(study, candidate, model)
        if _worst([solved[0]] + [r for _, r in solved[1]])[0] == 0:
            return _sized(study, design, model, solved, cable)
        probe = np.flatnonzero(solved[0].status != 0)
    # none acceptable: the strongest rope with its breaking bound lifted, and its shortfall
    strongest = max(sizing.catalogue, key=lambda c: c.breaking_load)
    candidate = replace(robot, cable_density=strongest.density, **_stiffness(robot, strongest))
    if not _fails_on(study, candidate, model, probe):
        solved = _solve_all(study, candidate, model)
        bad, worst = _worst([solved[0]] + [r for _, r in solved[1]])[:2]
        if bad == 0:
            shortfall = sizing.safety_factor * worst - strongest.breaking_load
            return _sized(study, design, model, solved, None, shortfall)
    # not even the strongest rope, its breaking bound lifted, holds every required pose: no
    # rope does. The row counts the design as it is (its own rope and bounds, as its stored
    # results show), not the last rope tried
    return _sized(study, design, model, _solve_all(study, robot, model), None)


def size_study(study: Study, client=None, stream=None) -> StudySizing:
    """Size a study: one row per design point x model, its trajectories' figures and samples.

    With a dask ``client`` each row is one task on the workers (a row re-solves the workspace
    and trajectories once per candidate rope) and returns its own samples only; without one,
    they run here, in order. With a ``stream`` (the CLI's stderr) the rows sized are reported
    as they finish.
    """
    from .progress import Progress

    cases = [(d, m) for d in range(study.n_designs) for m in study.models]
    progress = Progress(len(cases), stream, unit="designs x models sized",
                        label="sizing") if stream is not None else None
    if client is not None:
        from distributed import as_completed

        futures = client.map(size_design, [study] * len(cases), [d for d, _ in cases],
                             [m for _, m in cases], pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        sized = [None] * len(cases)
        for fut in as_completed(futures):
            sized[index[fut.key]] = fut.result()
            if progress is not None:
                progress.update(1)
    else:
        sized = []
        for d, m in cases:
            sized.append(size_design(study, d, m))
            if progress is not None:
                progress.update(1)
    if progress is not None:
        progress.close()
    series = [s.series for s in sized if s.series is not None]
    return StudySizing(
        table=sizing_table(study, [s.row for s in sized]),
        per_trajectory=per_trajectory_table(study, [r for s in sized for r in s.per_trajectory]),
        series=pa.concat_tables(series) if series else series_schema(study).empty_table())


def sizing_table(study: Study, rows) -> pa.Table:
    """Arrow table of sizing rows, with units and descriptions in the field metadata."""
    fields = lead_fields(study.grid_units) + [pa.field("objective", pa.string(), metadata={
        "unit": "", "description": "the tension distribution's objective in the sizing's "
        "solve (sizing.objective)"})]
    fields += [pa.field(k, SIZING_TYPES.get(k, pa.float64()),
                        metadata={"unit": u, "description": d})
               for k, (u, d) in COLUMNS.items()]
    schema = pa.schema(fields, metadata={VERSION_KEY: FORMAT_VERSION.encode()})
    return pa.Table.from_pylist(rows, schema=schema)


def per_trajectory_table(study: Study, rows) -> pa.Table:
    """Arrow table of the per design x model x trajectory figures (:data:`PER_TRAJECTORY`).

    Its ``motor_torque`` is the peak over that trajectory's samples only (the static
    ``holding_torque`` is in the sizing table).
    """
    fields = lead_fields(study.grid_units) + [pa.field("trajectory", pa.string(), metadata={
        "unit": "", "description": "trajectory name"})]
    fields += [pa.field(k, pa.float64(), metadata={"unit": COLUMNS[k][0],
                                                   "description": COLUMNS[k][1]})
               for k in PER_TRAJECTORY]
    schema = pa.schema(fields, metadata={VERSION_KEY: FORMAT_VERSION.encode()})
    return pa.Table.from_pylist(rows, schema=schema)
