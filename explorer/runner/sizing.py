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
stored results show). Selection changes a rope's density and upper bound, not its stiffness:
the catalogue gives no EA, so an elastic robot keeps the EA of its robot file. Without it,
the lightest rope whose breaking load covers ``safety_factor`` x the worst tension is
named, and ``density_ok`` says whether that rope is no heavier than the density the design
was solved with.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pyarrow as pa

from ..solvers import solve_tensions
from ..solvers.status import LIMIT_NAMES
from ..storage.layout import FORMAT_VERSION, VERSION_KEY
from ..storage.trajectories import cable_rates
from ..study.spec import Study
from .paths import solve_path

__all__ = ["COLUMNS", "size_study"]

# column -> unit
COLUMNS = {
    "meets_workspace": "", "infeasible_count": "", "cable": "", "cable_density": "kg/m",
    "density_ok": "",
    "worst_tension": "N", "worst_cable": "", "worst_x": "m", "worst_y": "m", "worst_z": "m",
    "required_breaking_load": "N", "breaking_load": "N", "shortfall": "N",
    "min_lowest_z": "m", "min_clearance": "m", "min_cable_gap": "m",
    **{f"count_limit_{name}": "" for name in LIMIT_NAMES},
    "min_drum_radius": "m", "drum_radius_ok": "", "drum_capacity": "m", "drum_torque": "N m",
    "motor_torque": "N m", "motor_torque_rms": "N m", "motor_speed": "rad/s",
    "motor_speed_rpm": "rpm", "power": "W",
}


def _solve_all(study: Study, robot, model):
    """Solve the workspace and every trajectory; returns the arrays the sizing needs."""
    objective = study.sizing.objective or study.objective
    kw = dict(model=model, objective=objective, method=study.method)
    ws = solve_tensions(robot, study.workspace.poses(robot), **kw)
    trajectories = []
    for traj in study.trajectories:
        t, _, result = solve_path(robot, traj, **kw)
        trajectories.append((t, result))
    return ws, trajectories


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
    """Worst upper-end tension over TensionResults: (count not ok, T, cable, pose, longest)."""
    bad = sum(int(np.sum(r.status != 0)) for r in results)
    best = (-np.inf, 0, np.full(3, np.nan))
    longest = 0.0
    for r in results:
        ok = r.status == 0
        if not np.any(ok):
            continue
        upper = np.maximum(r.tension_platform, r.tension_exit)[ok]
        k, i = np.unravel_index(np.argmax(upper), upper.shape)
        if upper[k, i] > best[0]:
            best = (float(upper[k, i]), int(i) + 1, r.poses[ok][k])
        longest = max(longest, float(np.nanmax(r.length[ok])))
    return bad, best[0], best[1], best[2], longest


def _motor(sizing, trajectories, worst):
    """Drum and motor figures: static from the worst tension, dynamic from trajectories."""
    r, i, eta = sizing.drum_radius, sizing.gear_ratio, sizing.efficiency
    inertia = sizing.motor_inertia + sizing.drum_inertia / i**2
    drum_torque = worst * r
    peak = worst * r / (i * eta)
    rms = speed = power = np.nan
    if trajectories:
        torques, speeds, powers = [], [], []
        for t, res in trajectories:
            v, a = cable_rates(t, res.length)
            tension = res.tension_exit                    # the winch side
            tau = tension * r / (i * eta) + inertia * a * i / r
            torques.append(tau)
            speeds.append(np.abs(v) * i / r)
            powers.append(tension * np.abs(v) / eta)
        tau = np.concatenate(torques)
        peak = max(peak, float(np.nanmax(np.abs(tau))))
        rms = float(np.nanmax(np.sqrt(np.nanmean(tau**2, axis=0))))
        speed = float(np.nanmax(np.concatenate(speeds)))
        power = float(np.nanmax(np.concatenate(powers)))
    return drum_torque, peak, rms, speed, power


def _row(study, design, model, bad, worst, cable_i, pose, longest, trajectories, cable,
         shortfall=np.nan, clearance=None):
    sizing = study.sizing
    row = dict(study.design_values(design))
    row.update(design_id=design, model=model, objective=sizing.objective or study.objective,
               meets_workspace=bad == 0, infeasible_count=bad)
    row.update(clearance)
    nan = np.nan
    if bad:
        row.update(cable=None, cable_density=nan, density_ok=None, worst_tension=nan,
                   worst_cable=None,
                   worst_x=nan, worst_y=nan, worst_z=nan, required_breaking_load=nan,
                   breaking_load=nan, shortfall=shortfall, min_lowest_z=nan,
                   min_clearance=nan, min_cable_gap=nan, min_drum_radius=nan,
                   drum_radius_ok=None, drum_capacity=nan, drum_torque=nan, motor_torque=nan,
                   motor_torque_rms=nan, motor_speed=nan, motor_speed_rpm=nan, power=nan)
        return row
    required = sizing.safety_factor * worst
    drum_torque, motor_torque, rms, speed, power = _motor(sizing, trajectories, worst)
    min_r = sizing.drum_ratio * cable.diameter / 2 if cable else nan
    # the rope's density must not exceed the one the design was solved with, or its sag (and
    # so its worst tension) was underestimated; a selected rope was solved with its own
    density_ok = (bool(cable.density <= float(np.max(study.design_robot(design).cable_density))
                       * (1 + 1e-12)) or sizing.select_cable) if cable else None
    row.update(cable=cable.name if cable else None,
               cable_density=cable.density if cable else nan, density_ok=density_ok,
               worst_tension=worst,
               worst_cable=cable_i, worst_x=float(pose[0]), worst_y=float(pose[1]),
               worst_z=float(pose[2]), required_breaking_load=required,
               breaking_load=cable.breaking_load if cable else nan, shortfall=shortfall,
               min_drum_radius=min_r,
               drum_radius_ok=bool(sizing.drum_radius >= min_r) if cable else None,
               drum_capacity=longest, drum_torque=drum_torque, motor_torque=motor_torque,
               motor_torque_rms=rms, motor_speed=speed,
               motor_speed_rpm=speed * 60 / (2 * np.pi), power=power)
    return row


def size_design(study: Study, design: int, model: str) -> dict:
    """One sizing row (see :data:`COLUMNS`)."""
    sizing = study.sizing
    robot = study.design_robot(design)
    if not sizing.select_cable:
        ws, trajectories = _solve_all(study, robot, model)
        bad, worst, cable_i, pose, longest = _worst([ws] + [r for _, r in trajectories])
        required = sizing.safety_factor * worst
        cable = next((c for c in sizing.catalogue if c.breaking_load >= required), None)
        shortfall = np.nan if cable or bad else required - sizing.catalogue[-1].breaking_load
        return _row(study, design, model, bad, worst, cable_i, pose, longest, trajectories,
                    cable, shortfall, _clearance([ws] + [r for _, r in trajectories]))
    for cable in sizing.catalogue:
        bound = np.minimum(robot.max_tension, cable.breaking_load / sizing.safety_factor)
        if np.any(bound <= robot.min_tension):
            continue
        candidate = replace(robot, cable_density=cable.density, max_tension=bound)
        ws, trajectories = _solve_all(study, candidate, model)
        bad, worst, cable_i, pose, longest = _worst([ws] + [r for _, r in trajectories])
        if bad == 0:
            return _row(study, design, model, 0, worst, cable_i, pose, longest, trajectories,
                        cable, clearance=_clearance([ws] + [r for _, r in trajectories]))
    # none acceptable: the strongest rope with its breaking bound lifted, and its shortfall
    strongest = max(sizing.catalogue, key=lambda c: c.breaking_load)
    ws, trajectories = _solve_all(study, replace(robot, cable_density=strongest.density),
                                  model)
    bad, worst, cable_i, pose, longest = _worst([ws] + [r for _, r in trajectories])
    if bad == 0:
        shortfall = sizing.safety_factor * worst - strongest.breaking_load
        return _row(study, design, model, 0, worst, cable_i, pose, longest, trajectories,
                    None, shortfall, _clearance([ws] + [r for _, r in trajectories]))
    # not even the strongest rope, its breaking bound lifted, holds every required pose: no
    # rope does. The row counts the design as it is (its own rope and bounds, as its stored
    # results show), not the last rope tried
    ws, trajectories = _solve_all(study, robot, model)
    bad, worst, cable_i, pose, longest = _worst([ws] + [r for _, r in trajectories])
    return _row(study, design, model, bad, worst, cable_i, pose, longest, trajectories, None,
                np.nan, _clearance([ws] + [r for _, r in trajectories]))


def size_study(study: Study, client=None) -> pa.Table:
    """Size a study: one row per design point x model.

    With a dask ``client`` each row is one task on the workers (a row re-solves the workspace
    and trajectories once per candidate rope); without one, they run here, in order.
    """
    cases = [(d, m) for d in range(study.n_designs) for m in study.models]
    if client is not None:
        futures = client.map(size_design, [study] * len(cases), [d for d, _ in cases],
                             [m for _, m in cases], pure=False)
        rows = client.gather(futures)
    else:
        rows = [size_design(study, d, m) for d, m in cases]
    return sizing_table(study, rows)


def sizing_table(study: Study, rows) -> pa.Table:
    """Arrow table of sizing rows, with units in the field metadata."""
    fields = [pa.field("design_id", pa.int32(), metadata={"unit": ""})]
    fields += [pa.field(k, pa.float64(), metadata={"unit": u})
               for k, u in study.grid_units.items()]
    fields += [pa.field("model", pa.string(), metadata={"unit": ""}),
               pa.field("objective", pa.string(), metadata={"unit": ""})]
    types = {"meets_workspace": pa.bool_(), "infeasible_count": pa.int64(),
             **{f"count_limit_{name}": pa.int64() for name in LIMIT_NAMES},
             "cable": pa.string(), "worst_cable": pa.int32(), "drum_radius_ok": pa.bool_(),
             "density_ok": pa.bool_()}
    fields += [pa.field(k, types.get(k, pa.float64()), metadata={"unit": u})
               for k, u in COLUMNS.items()]
    schema = pa.schema(fields, metadata={VERSION_KEY: FORMAT_VERSION.encode()})
    return pa.Table.from_pylist(rows, schema=schema)
