"""Sizing (the rule, density feedback, bounds, 'none acceptable') and the static report."""

import json
import os
import re
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from explorer.cli import main
from explorer.reporting import build_report, claims
from explorer.runner.sizing import size_design
from explorer.solvers import solve_tensions
from explorer.study.spec import load_study

from .conftest import CAMERA_ROBOT, ROOT
from .test_study import BASE, write_study

STEEL = ROOT / "configs" / "cables" / "steel_6x19_iwrc_1960.yaml"
SLOPING = {"name": "sloping-line", "from": [25, 25, 5], "to": [65, 53, 18], "duration": 10.0,
           "samples": 21}
# up and down again, at rest at both ends and between: the winches motor, then generate
LIFT = {"name": "lift-lower", "waypoints": [[0, 50, 45, 4], [4, 50, 45, 14], [8, 50, 45, 4]],
        "profile": "smooth", "samples": 33}
SMALL_WS = {"x": {"min": 25, "max": 75, "num": 5}, "y": {"min": 25, "max": 65, "num": 5},
            "z": {"min": 2, "max": 16, "num": 3}}


def catalogue(tmp_path, cables, name="cat.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump({"cables": cables}))
    return path


def sized_study(tmp_path, cables, select=True, **extra):
    sizing = {"safety_factor": 5, "catalogue": str(catalogue(tmp_path, cables)),
              "select_cable": select, "drum_radius": 0.1, "drum_ratio": 18, "gear_ratio": 10,
              "efficiency": 0.9, "motor_inertia": 2e-4, "drum_inertia": 2e-3}
    data = dict(BASE, grid={"platform.mass": [50]}, workspace=SMALL_WS,
                trajectories=[SLOPING], sizing=sizing)
    data.update(extra)
    return load_study(write_study(tmp_path, data))


def _all_ok(study, robot, model="catenary"):
    ws = solve_tensions(robot, study.workspace.poses(robot), model=model)
    tr = solve_tensions(robot, study.trajectories[0].sample()[1], model=model)
    return bool(np.all(ws.status == 0) and np.all(tr.status == 0)), ws, tr


def test_select_cable_takes_the_lightest_acceptable_and_is_stable(tmp_path):
    """The rule: each cable re-solved with its own density and the bound
    min(max_tension, breaking_load / SF); the lightest acceptable one wins, the lighter ones
    fail, and re-solving with the winner's density gives the same answer (density feedback)."""
    cables = [{"name": "weak", "diameter": 0.004, "density": 0.05, "breaking_load": 8000.0},
              {"name": "mid", "diameter": 0.006, "density": 0.15, "breaking_load": 30000.0},
              {"name": "strong", "diameter": 0.01, "density": 0.4, "breaking_load": 90000.0}]
    study = sized_study(tmp_path, cables)
    row = size_design(study, 0, "catenary").row
    assert row["cable"] == "mid" and row["meets_workspace"]
    robot = study.design_robot(0)
    weak = replace(robot, cable_density=0.05, max_tension=np.minimum(robot.max_tension, 1600.0))
    assert not _all_ok(study, weak)[0]            # 8 kN / 5 = 1.6 kN is too little
    mid = replace(robot, cable_density=0.15, max_tension=np.minimum(robot.max_tension, 6000.0))
    ok, ws, tr = _all_ok(study, mid)
    assert ok
    worst = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["worst_tension"] == pytest.approx(worst, rel=1e-12)
    assert row["required_breaking_load"] == pytest.approx(5 * worst)
    assert row["breaking_load"] == 30000.0
    # the lowest point of any cable over the required poses and samples (floor at z = 0);
    # no environment in this robot: no clearance
    assert row["min_lowest_z"] == pytest.approx(min(np.nanmin(ws.lowest_z),
                                                    np.nanmin(tr.lowest_z)))
    assert np.isnan(row["min_clearance"])
    # stable: the same choice when the robot already has the chosen rope's density
    again = sized_study(tmp_path, cables, robot=str(_robot_with_density(tmp_path, 0.15)))
    assert size_design(again, 0, "catenary").row["cable"] == "mid"


def _robot_with_density(tmp_path, density):
    data = yaml.safe_load((CAMERA_ROBOT).read_text())
    data["cable"]["density"] = density
    path = tmp_path / "robot-feedback.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_no_acceptable_cable_reports_the_shortfall(tmp_path):
    """Only weak ropes: no cable is chosen, and the shortfall is SF x worst - the strongest
    rope's breaking load (its bound lifted), as the issue asks."""
    cables = [{"name": "thin", "diameter": 0.003, "density": 0.03, "breaking_load": 5000.0},
              {"name": "thinner", "diameter": 0.002, "density": 0.02, "breaking_load": 3000.0}]
    study = sized_study(tmp_path, cables)
    row = size_design(study, 0, "catenary").row
    assert row["cable"] is None
    robot = replace(study.design_robot(0), cable_density=0.03)
    ok, ws, tr = _all_ok(study, robot)
    assert ok
    worst = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["shortfall"] == pytest.approx(5 * worst - 5000.0, rel=1e-9)
    assert row["shortfall"] > 0



def test_a_pose_solves_alone_as_in_the_whole_workspace(tmp_path):
    """The premise of the sizing's early rejection (runner/sizing.py ``_fails_on``): a
    pose's status and tensions solved with a few others are those it gets in the whole
    workspace's solve (the kernel carries nothing from one pose to the next). Here the 4 mm
    rope's bound, 1,600 N, leaves some required poses infeasible."""
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.004, "density": 0.05,
                                    "breaking_load": 8000.0}])
    robot = study.design_robot(0)
    robot = replace(robot, cable_density=0.05, max_tension=np.minimum(robot.max_tension, 1600.0))
    poses = study.workspace.poses(robot)
    whole = solve_tensions(robot, poses)
    bad = np.flatnonzero(whole.status != 0)
    assert 0 < len(bad) < len(poses)
    for some in (bad, bad[::2], np.r_[bad[:3], np.flatnonzero(whole.status == 0)[:3]]):
        alone = solve_tensions(robot, poses[some])
        assert np.array_equal(alone.status, whole.status[some])
        assert np.array_equal(alone.horizontal, whole.horizontal[some], equal_nan=True)


def test_early_rejection_chooses_what_solving_every_rope_chooses(tmp_path):
    """The rule as the module notes state it, computed here by solving every rope over the
    whole workspace and trajectory (``_all_ok``): the lightest rope whose re-solve leaves
    every required pose ok. Two light ropes fail (their bounds, 1,600 and 1,500 N, are too
    low); the second is rejected on the poses the first failed on; the row is the third's."""
    cables = [{"name": "weak", "diameter": 0.004, "density": 0.05, "breaking_load": 8000.0},
              {"name": "weak2", "diameter": 0.0045, "density": 0.06, "breaking_load": 7500.0},
              {"name": "mid", "diameter": 0.006, "density": 0.15, "breaking_load": 30000.0},
              {"name": "strong", "diameter": 0.01, "density": 0.4, "breaking_load": 90000.0}]
    study = sized_study(tmp_path, cables)
    robot = study.design_robot(0)
    chosen = None
    for cable in cables:
        bound = np.minimum(robot.max_tension, cable["breaking_load"] / 5)
        ok, ws, tr = _all_ok(study, replace(robot, cable_density=cable["density"],
                                            max_tension=bound))
        if ok:
            chosen = (cable["name"], ws, tr)
            break
    assert chosen is not None and chosen[0] == "mid"
    row = size_design(study, 0, "catenary").row
    assert row["cable"] == "mid" and row["meets_workspace"]
    ws, tr = chosen[1:]
    worst = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["worst_tension"] == worst

def test_design_that_misses_its_workspace_is_not_sized(tmp_path):
    """A workspace reaching outside the frame: the row says the workspace is not met, with
    the count of infeasible poses and samples, and sizes nothing."""
    ws = {"x": {"min": 50, "max": 120, "num": 8}, "y": {"min": 45, "max": 45, "num": 1},
          "z": {"min": 5, "max": 5, "num": 1}}
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.01, "density": 0.2,
                                    "breaking_load": 1e6}], select=False, workspace=ws)
    row = size_design(study, 0, "catenary").row
    poses = study.workspace.poses(study.design_robot(0))
    expected = int(np.sum(solve_tensions(study.design_robot(0), poses).status != 0))
    assert not row["meets_workspace"] and row["infeasible_count"] == expected > 0
    assert row["cable"] is None and np.isnan(row["worst_tension"])
    for name in ("holding_torque", "motor_torque", "motor_torque_braking", "energy_motoring",
                 "stroke", "drum_turns", "drum_length_required"):
        assert np.isnan(row[name]), name
    assert row["drum_layers"] is None and row["drum_layers_ok"] is None
    sized = size_design(study, 0, "catenary")      # no samples: nothing was sized
    assert sized.series is None
    assert [r["trajectory"] for r in sized.per_trajectory] == ["sloping-line"]
    assert np.isnan(sized.per_trajectory[0]["motor_torque"])


def test_motor_figures_follow_the_formulas(tmp_path):
    """The four-quadrant winch of docs/physics.md §8, recomputed here from
    the trajectory's own solve (the same path, with the platform's inertia): ω_m = -i
    (dL/dt) / r, α_m = -i (d2L/dt2) / r, τ = T r / i + (J_m + J_d / i^2) α_m with J_d the
    drum's 2e-3 kg m^2 and its rope's, ρ (2π r n_dead + L_max) r^2 (0.188 kg/m, 3 dead
    wraps, L_max each cable's longest over the workspace, solved here, and the path), the
    motor's torque τ / η where τ ω_m >= 0 and τ η where τ ω_m < 0, P = τ_motor ω_m; drum
    torque T_worst r and holding torque T_worst r / (i η)."""
    from explorer.runner.paths import solve_path
    from explorer.storage.trajectories import cable_rates

    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.01, "density": 0.188,
                                    "breaking_load": 1e6}], select=False)
    row = size_design(study, 0, "catenary").row
    t, _, res = solve_path(study.design_robot(0), study.trajectories[0], model="catenary",
                           objective=study.objective)
    v, a = cable_rates(t, res.length)
    r, i, eta = 0.1, 10.0, 0.9
    robot = study.design_robot(0)
    ws = solve_tensions(robot, study.workspace.poses(robot), objective=study.objective)
    assert np.all(ws.status == 0)
    longest = np.maximum(ws.length.max(axis=0), res.length.max(axis=0))
    assert np.max(longest) == pytest.approx(row["drum_capacity"])
    rope = 0.188 * (2 * np.pi * r * 3 + longest) * r**2
    J = 2e-4 + (2e-3 + rope) / i**2
    assert np.min(rope) > 2e-3                          # the rope outweighs the drum here
    omega, alpha = -i * v / r, -i * a / r
    load = res.tension_exit * r / i + J * alpha
    tau = np.where(load * omega < 0, load * eta, load / eta)
    power = tau * omega
    assert np.any(power < 0) and np.any(power > 0)      # the path motors and generates
    assert row["drum_torque"] == pytest.approx(row["worst_tension"] * r)
    assert row["holding_torque"] == pytest.approx(row["worst_tension"] * r / (i * eta))
    assert row["motor_torque"] == pytest.approx(max(np.max(np.abs(tau)),
                                                    row["holding_torque"]))
    assert row["motor_torque_motoring"] == pytest.approx(np.max(np.abs(tau[power >= 0])))
    assert row["motor_torque_braking"] == pytest.approx(np.max(np.abs(tau[power < 0])))
    rms = np.sqrt(np.trapezoid(tau**2, t, axis=0) / (t[-1] - t[0]))
    assert row["motor_torque_rms"] == pytest.approx(np.max(rms))
    assert row["motor_speed"] == pytest.approx(np.max(np.abs(v)) * i / r)
    assert row["motor_speed_rpm"] == pytest.approx(row["motor_speed"] * 60 / (2 * np.pi))
    assert row["power"] == pytest.approx(np.max(power))
    assert row["power_regenerative"] == pytest.approx(-np.min(power))
    assert row["energy_motoring"] == pytest.approx(
        np.sum(np.trapezoid(np.maximum(power, 0), t, axis=0)))
    assert row["energy_regenerated"] == pytest.approx(
        np.sum(np.trapezoid(np.maximum(-power, 0), t, axis=0)))
    assert row["min_drum_radius"] == pytest.approx(18 * 0.01 / 2)
    assert row["drum_radius_ok"] is True            # 0.1 m >= 18 x 10 mm / 2 = 0.09 m


def test_drum_stroke_turns_and_layers(tmp_path):
    """The drum (docs/physics.md §8): each cable's stroke is its longest minus shortest
    unstretched length over the required poses and samples of the accepted solve; turns =
    the largest stroke / (2π r) + dead_wraps; single-layer length turns x 1.1 d; layers on
    drum_length ceil(turns / (drum_length / 1.1 d)), checked against max_layers."""
    from explorer.runner.paths import solve_path

    cables = [{"name": "a", "diameter": 0.01, "density": 0.188, "breaking_load": 1e6}]
    study = sized_study(tmp_path, cables, select=False)
    robot = study.design_robot(0)
    ws = solve_tensions(robot, study.workspace.poses(robot))
    _, _, tr = solve_path(robot, study.trajectories[0], model="catenary",
                          objective=study.objective)
    lengths = np.vstack([ws.length, tr.length])
    stroke = float(np.max(lengths.max(axis=0) - lengths.min(axis=0)))
    row = size_design(study, 0, "catenary").row
    assert row["stroke"] == pytest.approx(stroke, rel=1e-12)
    turns = stroke / (2 * np.pi * 0.1) + 3
    assert row["drum_turns"] == pytest.approx(turns, rel=1e-12)
    assert row["drum_length_required"] == pytest.approx(turns * 0.011, rel=1e-12)
    assert row["drum_layers"] is None and row["drum_layers_ok"] is None
    sizing = dict(safety_factor=5, catalogue=str(catalogue(tmp_path, cables)),
                  drum_radius=0.1, drum_length=0.2, dead_wraps=2, max_layers=2)
    data = dict(BASE, grid={"platform.mass": [50]}, workspace=SMALL_WS,
                trajectories=[SLOPING], sizing=sizing)
    row = size_design(load_study(write_study(tmp_path, data)), 0, "catenary").row
    turns = stroke / (2 * np.pi * 0.1) + 2
    layers = int(np.ceil(turns / (0.2 / 0.011)))
    assert row["drum_layers"] == layers and row["drum_layers_ok"] is (layers <= 2)


def test_without_trajectories_the_motor_is_the_holding_torque(tmp_path):
    """A study without trajectories (docs/physics.md §8): motor_torque is the static holding
    torque T_worst r / (i η), every trajectory figure is NaN, the stroke comes from the
    workspace alone, and the row returns no samples and no per-trajectory rows."""
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.01, "density": 0.188,
                                    "breaking_load": 1e6}], select=False, trajectories=[])
    sized = size_design(study, 0, "catenary")
    row = sized.row
    assert row["holding_torque"] == pytest.approx(row["worst_tension"] * 0.1 / (10 * 0.9))
    assert row["motor_torque"] == row["holding_torque"]
    for name in ("motor_torque_motoring", "motor_torque_braking", "motor_torque_rms",
                 "motor_speed", "motor_speed_rpm", "power", "power_regenerative",
                 "energy_motoring", "energy_regenerated"):
        assert np.isnan(row[name]), name
    robot = study.design_robot(0)
    lengths = solve_tensions(robot, study.workspace.poses(robot)).length
    assert row["stroke"] == pytest.approx(np.max(lengths.max(axis=0) - lengths.min(axis=0)))
    assert sized.series is None and sized.per_trajectory == []


def test_design_density_is_checked_against_the_named_rope(tmp_path):
    """Without select_cable: the lightest rope whose breaking load covers SF x worst is named,
    and density_ok says whether it is no heavier than the density the design assumed."""
    cables = [{"name": "light", "diameter": 0.004, "density": 0.1, "breaking_load": 9000.0},
              {"name": "heavy", "diameter": 0.008, "density": 0.3, "breaking_load": 60000.0}]
    study = sized_study(tmp_path, cables, select=False)       # the robot assumes 0.188 kg/m
    row = size_design(study, 0, "catenary").row
    assert row["required_breaking_load"] > 9000.0
    assert row["cable"] == "heavy" and row["density_ok"] is False


def test_drum_smaller_than_d_over_d_is_flagged(tmp_path):
    """A 12 mm rope needs a drum radius of at least 18 x 12 mm / 2 = 0.108 m: 0.1 m is flagged."""
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.012, "density": 0.188,
                                    "breaking_load": 1e6}], select=False)
    row = size_design(study, 0, "catenary").row
    assert row["min_drum_radius"] == pytest.approx(0.108) and row["drum_radius_ok"] is False


def test_select_cable_with_a_density_grid_is_refused(tmp_path, capsys):
    """The catalogue decides the density: a study that also sweeps cable.density gets exit 2."""
    data = dict(BASE, grid={"cable.density": [0.1, 0.2]}, workspace=SMALL_WS,
                sizing={"catalogue": str(STEEL), "select_cable": True, "drum_radius": 0.1})
    path = write_study(tmp_path, data)
    assert main(["check", str(path)]) == 2
    assert "cable.density" in capsys.readouterr().err


def test_select_cable_with_a_stiffness_grid_is_refused(tmp_path, capsys):
    """The catalogue gives each rope's EA: an elastic study that also sweeps cable.stiffness
    gets exit 2, naming the key; without catalogue EAs the grid stays allowed."""
    cables = [{"name": "a", "diameter": 0.004, "density": 0.064, "breaking_load": 11100.0,
               "stiffness": 6.4e5}]
    data = dict(BASE, grid={"cable.stiffness": [1e6, 2e6]}, workspace=SMALL_WS,
                sizing={"catalogue": str(catalogue(tmp_path, cables)), "select_cable": True,
                        "drum_radius": 0.1})
    assert main(["check", str(write_study(tmp_path, data))]) == 2
    assert "cable.stiffness" in capsys.readouterr().err
    del cables[0]["stiffness"]
    catalogue(tmp_path, cables)
    assert main(["check", str(write_study(tmp_path, data))]) == 0


def test_select_cable_re_solves_an_elastic_robot_with_each_ropes_ea(tmp_path):
    """An elastic robot (EA 2e6 N in its file) sized from a catalogue that gives each rope's
    EA: the row is the re-solve with the chosen rope's density, bound and EA (recomputed
    here with solve_tensions), not with the robot file's EA, whose worst tension differs."""
    robot_file = tmp_path / "elastic.yaml"
    robot = yaml.safe_load(CAMERA_ROBOT.read_text())
    robot["cable"]["stiffness"] = 2e6
    robot_file.write_text(yaml.safe_dump(robot))
    cables = [{"name": "soft", "diameter": 0.006, "density": 0.144, "breaking_load": 25100.0,
               "stiffness": 2e5}]
    study = sized_study(tmp_path, cables, robot=str(robot_file))
    row = size_design(study, 0, "catenary").row
    assert row["cable"] == "soft"
    base = study.design_robot(0)
    assert np.all(base.cable_stiffness == 2e6)
    bound = np.minimum(base.max_tension, 25100.0 / 5)
    worst = {}
    for ea in (2e5, 2e6):
        ok, ws, tr = _all_ok(study, replace(base, cable_density=0.144, max_tension=bound,
                                            cable_stiffness=np.full(4, ea)))
        assert ok
        worst[ea] = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                        np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["worst_tension"] == pytest.approx(worst[2e5], rel=1e-12)
    assert abs(worst[2e5] - worst[2e6]) > 1e-6 * worst[2e6]


@pytest.fixture(scope="module")
def paper_like_run(tmp_path_factory):
    """A small version of the paper's study, run through `explorer run` (report included)."""
    tmp = tmp_path_factory.mktemp("report")
    data = dict(BASE, grid={"platform.mass": [25, 50]}, workspace=SMALL_WS,
                trajectories=[SLOPING, LIFT],
                sizing={"catalogue": str(STEEL), "select_cable": True, "drum_radius": 0.1,
                        "gear_ratio": 10, "efficiency": 0.9, "motor_inertia": 2e-4,
                        "drum_inertia": 2e-3, "drum_length": 0.5},
                reference={"source": "Liu & Qiu", "trajectory": "sloping-line",
                           "claims": {"tension_ratio": 2.0, "epsilon_max_percent": 186,
                                      "epsilon_mean_percent": 155, "omega_max_percent": 26}})
    path = write_study(tmp, data)
    out = tmp / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "2"]) == 0
    return out


@pytest.mark.slow
def test_sizing_files(paper_like_run):
    """sizing.parquet and sizing.csv: one row per design x model with the issue's columns."""
    frame = pd.read_parquet(paper_like_run / "sizing.parquet")
    csv = pd.read_csv(paper_like_run / "sizing.csv")
    assert len(frame) == len(csv) == 2 * 2
    for col in ("platform.mass", "model", "meets_workspace", "infeasible_count", "cable",
                "density_ok",
                "worst_tension", "worst_cable", "worst_x", "worst_y", "worst_z",
                "required_breaking_load", "breaking_load", "min_clearance", "min_drum_radius",
                "drum_capacity",
                "drum_torque", "motor_torque", "motor_torque_rms", "motor_speed",
                "motor_speed_rpm", "power"):
        assert col in frame.columns and col in csv.columns
    assert frame["meets_workspace"].all()
    assert (frame["breaking_load"] >= frame["required_breaking_load"]).all()


@pytest.mark.slow
def test_columns_csv_gives_every_csv_column_its_unit(paper_like_run):
    """DIR/columns.csv: a row for every column of each CSV file, in its order, with the unit
    and description its parquet counterpart carries in the field metadata (the CSV headers
    hold names only)."""
    import pyarrow.parquet as pq

    columns = pd.read_csv(paper_like_run / "columns.csv", keep_default_na=False)
    for name, parquet in (("designs.csv", "designs.parquet"), ("sizing.csv", "sizing.parquet"),
                          ("sizing_per_trajectory.csv", None)):
        header = list(pd.read_csv(paper_like_run / name, nrows=0).columns)
        rows = columns[columns["file"] == name]
        assert list(rows["column"]) == header, name
        if parquet is None:
            continue
        schema = pq.read_schema(paper_like_run / parquet)
        for _, r in rows.iterrows():
            meta = schema.field(r["column"]).metadata or {}
            assert r["unit"] == meta.get(b"unit", b"").decode(), r["column"]
            assert r["description"] == meta.get(b"description", b"").decode(), r["column"]
    # every column is described (a designer's review found design_id, the grid keys, model,
    # objective and trajectory blank in sizing.csv and sizing_per_trajectory.csv)
    assert (columns["description"].str.strip() != "").all(), \
        columns[columns["description"].str.strip() == ""]
    units = dict(zip(columns["column"][columns["file"] == "sizing.csv"],
                     columns["unit"][columns["file"] == "sizing.csv"]))
    assert units["worst_tension"] == "N" and units["motor_speed_rpm"] == "rpm"
    assert units["power"] == "W" and units["drum_capacity"] == "m"


def _figures_from_samples(frame, m):
    """The trajectory figures of docs/physics.md §8 recomputed from sizing_trajectories rows
    of one design x model (one or more trajectories), with numpy only."""
    tau = frame[[f"motor_torque_{i}" for i in range(1, m + 1)]].to_numpy()
    omega = frame[[f"motor_speed_{i}" for i in range(1, m + 1)]].to_numpy()
    power = frame[[f"power_{i}" for i in range(1, m + 1)]].to_numpy()
    squared, duration, e_in, e_out = np.zeros(m), 0.0, 0.0, 0.0
    for _, part in frame.groupby("trajectory", sort=False):
        t = part["t"].to_numpy()
        p = part[[f"power_{i}" for i in range(1, m + 1)]].to_numpy()
        tt = part[[f"motor_torque_{i}" for i in range(1, m + 1)]].to_numpy()
        squared += np.trapezoid(tt**2, t, axis=0)
        duration += t[-1] - t[0]
        e_in += np.sum(np.trapezoid(np.maximum(p, 0), t, axis=0))
        e_out += np.sum(np.trapezoid(np.maximum(-p, 0), t, axis=0))
    return {"motor_torque": np.max(np.abs(tau)),
            "motor_torque_motoring": np.max(np.abs(tau[power >= 0])),
            "motor_torque_braking": np.max(np.abs(tau[power < 0])),
            "motor_torque_rms": np.max(np.sqrt(squared / duration)),
            "motor_speed": np.max(np.abs(omega)),
            "motor_speed_rpm": np.max(np.abs(omega)) * 60 / (2 * np.pi),
            "power": np.max(power), "power_regenerative": -np.min(power),
            "energy_motoring": e_in, "energy_regenerated": e_out}


@pytest.mark.slow
def test_sizing_figures_equal_the_stored_samples(paper_like_run):
    """Every trajectory-derived peak, RMS and energy of sizing.csv (and of
    sizing_per_trajectory.csv) equals what DIR/sizing_trajectories.parquet gives, recomputed
    from that table alone; the table's own columns agree with the winch formulas of
    docs/physics.md §8 (P = τ_motor ω_m, ω_m = -i (dL/dt) / r, drum torque T r); its units
    are in the field metadata. The run used two dask workers: the samples came back from the
    rows' tasks."""
    import pyarrow.parquet as pq

    table = pq.read_table(paper_like_run / "sizing_trajectories.parquet")
    units = {f.name: f.metadata[b"unit"].decode() for f in table.schema}
    assert units["t"] == "s" and units["motor_torque_1"] == "N m" and units["power_4"] == "W"
    assert units["motor_speed_2"] == "rad/s" and units["speed_3"] == "m/s"
    samples = table.to_pandas()
    sizing = pd.read_csv(paper_like_run / "sizing.csv")
    per = pd.read_csv(paper_like_run / "sizing_per_trajectory.csv")
    assert len(per) == 2 * 2 * 2                      # designs x models x trajectories
    m, r, i = 4, 0.1, 10.0
    for c in range(1, m + 1):
        np.testing.assert_allclose(samples[f"power_{c}"],
                                   samples[f"motor_torque_{c}"] * samples[f"motor_speed_{c}"],
                                   rtol=1e-15)
        np.testing.assert_allclose(samples[f"motor_speed_{c}"], -i * samples[f"speed_{c}"] / r,
                                   rtol=1e-15)
        np.testing.assert_allclose(samples[f"drum_torque_{c}"],
                                   samples[f"tension_exit_{c}"] * r, rtol=1e-15)
    assert sizing["meets_workspace"].all() and len(sizing) == 4
    for _, row in sizing.iterrows():
        rows = samples[(samples.design_id == row.design_id) & (samples.model == row.model)]
        assert len(rows) == 21 + 33
        expected = _figures_from_samples(rows, m)
        assert (rows[[f"power_{c}" for c in range(1, m + 1)]].to_numpy() < 0).any()
        for name, value in expected.items():
            if name == "motor_torque":        # the larger of it and the static holding torque
                value = max(value, row["holding_torque"])
            assert row[name] == pytest.approx(value, rel=1e-12), name
        for name_t, part in rows.groupby("trajectory"):
            got = per[(per.design_id == row.design_id) & (per.model == row.model)
                      & (per.trajectory == name_t)].iloc[0]
            for name, value in _figures_from_samples(part, m).items():
                assert got[name] == pytest.approx(value, rel=1e-12), (name_t, name)
        assert row["drum_layers"] == np.ceil(row["drum_turns"] / (0.5 / (1.1 * row[
            "min_drum_radius"] * 2 / 20)))          # d = 2 min_drum_radius / drum_ratio (20)


@pytest.mark.slow
def test_report_shows_the_winch_and_the_cables_mass(paper_like_run):
    """The report's sizing section lists the new columns with their units and draws the
    governing design's motor torque and power per model; its summary gives the cables'
    total mass beside the platform's per design, Σ density x each cable's longest unstretched
    length over the design's stored ok workspace rows and trajectory samples (recomputed
    here), each design with its own platform mass (25 and 50 kg): the largest and smallest
    ratio."""
    page = (paper_like_run / "index.html").read_text()
    sizing = page.split("<h2>Sizing</h2>")[1]
    for header in ("holding_torque [N m]", "motor_torque_braking [N m]",
                   "power_regenerative [W]", "energy_regenerated [J]", "stroke [m]",
                   "drum_length_required [m]", "drum_layers_ok", "(from the catalogue)"):
        assert header in sizing, header
    assert "figures/sizing-winch-catenary.png" in sizing
    assert "figures/sizing-winch-straight.png" in sizing
    # no motor limit in the decision: the peaks are named, the largest over the sized rows
    sz = pd.read_parquet(paper_like_run / "sizing.parquet")
    assert (f"Checked against no motor: speed up to {sz['motor_speed_rpm'].max():,.0f} rpm, "
            f"torque up to {sz['motor_torque'].max():,.2f} N m") in sizing
    cols = [f"length_{i}" for i in range(1, 5)]
    keep = cols + ["status", "design_id", "platform.mass"]
    results = pd.read_parquet(paper_like_run / "results", columns=keep)
    traj = pd.read_parquet(paper_like_run / "trajectories.parquet", columns=keep)
    both = pd.concat([results, traj])
    both = both[both["status"].astype(str) == "ok"]
    study = json.loads((paper_like_run / "study.json").read_text())
    density = np.asarray(study["robot"]["per_cable"]["density"])
    ratios = []
    for design, rows in both.groupby("design_id"):
        mass = float(np.sum(density * rows[cols].max().to_numpy()))
        platform = float(rows["platform.mass"].iloc[0])
        ratios.append((mass / platform, int(design), mass, platform))
    assert sorted(r[3] for r in ratios) == [25.0, 50.0]
    top, low = max(ratios), min(ratios)
    summary = page.split("<h2>Summary</h2>")[1].split("<h2>")[0]
    assert (f"at most {100 * top[0]:.1f} % (design {top[1]}: {top[2]:,.1f} kg of cable, "
            f"platform {top[3]:g} kg)") in summary
    assert f"at least {100 * low[0]:.1f} % (design {low[1]}: {low[2]:,.1f} kg" in summary
    # the small paper-like robot's cables outweigh its platform (more than 100 %)
    assert top[0] > 1.0 and "The cables outweigh the platform" in summary
    assert "neglect the cables' own inertia" in summary
    # and with the rope the sizing chose (its solve gives the sizing's figures): density x m
    # x the longest length any cable reaches in the sizing pass, from DIR/sizing.parquet
    sz = pd.read_parquet(paper_like_run / "sizing.parquet")
    sz = sz[sz["cable"].notna()]
    assert len(sz)
    sized = [(float(r.cable_density * 4 * r.drum_capacity / r["platform.mass"]),
              int(r.design_id), r.model, float(r.cable_density * 4 * r.drum_capacity),
              float(r["platform.mass"])) for _, r in sz.iterrows()]
    top = max(sized)
    assert (f"With the rope the sizing chose, whose solve gives the sizing's figures "
            f"(density × 4 cables × the longest length any of them reaches in that solve, "
            f"again an upper bound): at most {100 * top[0]:.1f} % (design {top[1]}, "
            f"{top[2]}: {top[3]:,.1f} kg of ") in summary
    assert ("still outweigh the platform" in summary) == (top[0] > 1.0)


@pytest.mark.slow
def test_report_rebuilt_from_stored_results_is_the_same(paper_like_run, tmp_path):
    """`explorer report DIR` rebuilds index.html and every figure from the stored results
    (no solving), identical to the ones the run wrote; every image it names exists."""
    page = (paper_like_run / "index.html").read_text()
    figures = {p.name: p.read_bytes() for p in (paper_like_run / "figures").glob("*.png")}
    names = re.findall(r"src='(figures/[^']+)'", page)
    assert names and all((paper_like_run / n).is_file() for n in names)
    assert {Path(n).name for n in names} == set(figures)
    copy = tmp_path / "copy"
    shutil.copytree(paper_like_run, copy)
    (copy / "index.html").unlink()
    shutil.rmtree(copy / "figures")
    assert main(["report", str(copy)]) == 0
    assert (copy / "index.html").read_text() == page
    assert {p.name: p.read_bytes() for p in (copy / "figures").glob("*.png")} == figures
    for words in ("Comparison with the published claims", "186", "Sizing", "Workspace",
                  "Sensitivity", "sloping-line"):
        assert words in page


@pytest.mark.slow
def test_report_renders_in_headless_chromium(paper_like_run, tmp_path):
    """The page renders, not blank, in Debian's chromium (.ci/run installs it)."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing in CI")
        pytest.skip("chromium not installed")
    shot = tmp_path / "shot.png"
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    # let the figures load before the shot: on a loaded machine the page was
                    # once taken with its text only (41 colours)
                    "--virtual-time-budget=10000",
                    # tall enough to reach the figures: the summary and sizing tables fill
                    # the first ~2,300 px, where a 1200x2400 shot held text only (62 colours)
                    f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1200,6000",
                    f"--screenshot={shot}", (paper_like_run / "index.html").as_uri()],
                   check=True, capture_output=True, timeout=120)
    import matplotlib.image as mpimg

    pixels = mpimg.imread(shot)[..., :3]
    assert pixels.std() > 0.05                           # not a blank page
    # the page without its figures gives 93 colours at this size, with them ~560
    assert len(np.unique((pixels * 15).astype(int).reshape(-1, 3), axis=0)) > 200
    # matplotlib's first line colour (tab:blue, #1f77b4) is drawn: a figure loaded
    tab_blue = np.array([0x1F, 0x77, 0xB4]) / 255
    assert (np.abs(pixels - tab_blue).max(axis=-1) < 0.04).sum() > 500


@pytest.mark.slow
def test_report_claims_from_the_stored_numbers(paper_like_run, tmp_path):
    """The report's comparison is written from the stored numbers: the paper's claims differ
    (with the w h reason); the same folder with claims set to the computed values reads
    'agrees' and never 'differ'."""
    page = (paper_like_run / "index.html").read_text()
    section = page.split("Comparison with the published claims")[1].split("<h2>")[0]
    assert "differ" in section and "T_B − T_A = w h" in section
    copy = tmp_path / "copy"
    shutil.copytree(paper_like_run, copy)
    study = json.loads((copy / "study.json").read_text())
    traj = pd.read_parquet(copy / "trajectories.parquet")
    traj["model"] = traj["model"].astype(str)
    rows = traj[(traj.trajectory == "sloping-line") & (traj.design_id == 1)]   # 50 kg
    tp = [f"tension_platform_{i}" for i in range(1, 5)]
    te = [f"tension_exit_{i}" for i in range(1, 5)]
    cat, st = rows[rows.model == "catenary"], rows[rows.model == "straight"]
    computed = claims.computed_values(cat[tp].to_numpy(), st[tp].to_numpy(),
                                      cat[te].to_numpy())
    study["reference"]["claims"] = [[k, v] for k, v in computed.items()]
    (copy / "study.json").write_text(json.dumps(study))
    build_report(copy)
    section = (copy / "index.html").read_text().split(
        "Comparison with the published claims")[1].split("<h2>")[0]
    assert "agrees" in section and "differ" not in section


@pytest.mark.slow
def test_designs_carry_the_sizing_columns(paper_like_run):
    """designs.parquet merges the sizing table's own columns with the prefix sizing_, row
    for row on design_id and model (equal to sizing.parquet's values), beside the study's
    own summaries."""
    designs = pd.read_parquet(paper_like_run / "designs.parquet")
    sizing = pd.read_parquet(paper_like_run / "sizing.parquet")
    merged = designs.merge(sizing, on=["design_id", "model"], suffixes=("", "_s"))
    assert len(merged) == len(designs) == len(sizing)
    for col in ("worst_tension", "cable", "power", "motor_torque", "holding_torque"):
        a, b = merged[f"sizing_{col}"], merged[col if col not in designs else f"{col}_s"]
        pd.testing.assert_series_equal(a.reset_index(drop=True), b.reset_index(drop=True),
                                       check_names=False)
    assert "count_ok" in designs and "sizing_count_ok" not in designs


@pytest.mark.slow
def test_recommendation_says_whether_the_rope_chosen_was_re_solved(tmp_path):
    """With ``select_cable: false`` the sizing pass names the lightest rope whose breaking
    load covers the safety factor x the worst tension of the cables as solved, without
    re-solving with it (explorer/runner/sizing.py): the Recommendation must not say its rows
    come from a re-solve, must say they use the solved cables' tensions (here 0.188 kg/m
    against the 4 mm rope's 0.064 kg/m: expected on the safe side), and must not label the solved
    cables' figures "with it" (a report reviewed by a designer said the opposite)."""
    data = dict(BASE, grid={"platform.mass": [25, 50]}, workspace=SMALL_WS,
                sizing={"catalogue": str(STEEL), "select_cable": False, "drum_radius": 0.1,
                        "gear_ratio": 10, "efficiency": 0.9})
    out = tmp_path / "out"
    assert main(["run", str(write_study(tmp_path, data)), "--out", str(out),
                 "--workers", "1"]) == 0
    page = (out / "index.html").read_text()
    section = page.split("<h2>Recommendation</h2>")[1].split("<h2>")[0]
    assert "Recommended: design" in section
    assert "from the sizing pass's re-solve" not in section and " with it<" not in section
    assert "did not re-solve" in section and "expected to err on the safe side" in section
    assert "worst-case tension (sizing pass, the cables as solved)" in section


def test_range_end_sentences_give_the_gain_in_plain_digits():
    """A best design at a range's end: the gain of the best design away from that end in
    plain digits (129 %, 1,000 %, 0.999 %: never 1.3e+02), 'nearly flat' only below 1 %, and
    no claim at all where no ranked design lies away from the end (a designer's audit found
    "still falls" said of 0.008 % and of nothing)."""
    from explorer.reporting import recommendation as rec

    assert [rec._percent(g) for g in (1.294, 10.0, 0.00999, 0.0000800)] == \
        ["129", "1,000", "0.999", "0.008"]
    study = {"grid": [["platform.mass", [25.0, 50.0, 100.0]]]}
    ranked = pd.DataFrame({"platform.mass": [25.0, 50.0, 100.0],
                           "worst_tension": [1000.0, 1005.0, 1500.0]})
    best = ranked.iloc[0]
    text = rec._edges(study, best, {"platform.mass": "kg"}, ranked, "worst_tension")
    assert "0.5 % higher" in text and "nearly flat" in text and "still falls" not in text
    ranked.loc[1, "worst_tension"] = 2294.0
    text = rec._edges(study, best, {}, ranked, "worst_tension")
    assert "50 % higher" in text and "still falls" in text
    text = rec._edges(study, best, {}, ranked.iloc[:1], "worst_tension")
    assert "no design that meets the requirements lies away" in text
    assert "still falls" not in text and "nearly flat" not in text


def test_range_end_sentences_give_the_one_parameter_slice_on_a_grid():
    """On a grid, the best design at a range's end is also compared with its neighbour one
    grid step in along that parameter, the other parameters held at the best's (a designer's
    audit: the best design away from the end may differ in every parameter).

    Values from the synthetic frame below (worst_tension [N] by platform.mass [kg] and
    pulley.height [m]): the best is 1000 N at 25 kg / 10 m; one step in along the mass,
    37.5 kg / 10 m, gives 1100 N (10 %); along the height, 25 kg / 12 m gives 1050 N (5 %);
    the best away from either end is 1020 N at 37.5 kg / 12 m (2 %). Then: the neighbour
    missing the requirements; a best at the high end (50 kg / 12 m = 900 N against 37.5 kg /
    12 m = 990 N: 10 %); a tie (1000 N both); a first column that is 0 at the best (0 against
    3 poses); no meets_requirements column (no slice said); a sampled design space (no grid
    neighbour).
    """
    from explorer.reporting import recommendation as rec

    study = {"grid": [["platform.mass", [25.0, 37.5, 50.0]], ["pulley.height", [10.0, 12.0]]]}
    base = pd.DataFrame({"platform.mass": [25.0, 37.5, 50.0, 25.0, 37.5, 50.0],
                         "pulley.height": [10.0, 10.0, 10.0, 12.0, 12.0, 12.0],
                         "worst_tension": [1000.0, 1100.0, 1300.0, 1050.0, 1020.0, 1200.0],
                         "meets_requirements": [True] * 6})
    units = {"platform.mass": "kg", "pulley.height": "m"}

    def edges(frame, first="worst_tension", spec=study):
        ranked = frame[frame["meets_requirements"]] if "meets_requirements" in frame \
            else frame
        ranked = ranked.sort_values(first, kind="stable")
        return rec._edges(spec, ranked.iloc[0], units, ranked, first, frame)

    text = edges(base)
    mass = text.split("platform.mass = 25 kg is at the low end")[1].split(")")[0]
    assert "one grid step in, at platform.mass = 37.5 kg with the other parameters as in " \
        "the recommended design, <code>worst_tension</code> is 10 % higher" in mass
    assert "the best design away from that end has <code>worst_tension</code> 2 % higher" \
        in mass
    height = text.split("pulley.height = 10.000 m is at the low end")[1].split(")")[0]
    assert "at pulley.height = 12.000 m" in height and "is 5 % higher" in height

    frame = base.copy()
    frame.loc[1, "meets_requirements"] = False
    assert "at platform.mass = 37.5 kg with the other parameters as in the recommended " \
        "design, the design misses the requirements" in edges(frame)

    frame = base.copy()
    frame.loc[5, "worst_tension"] = 900.0
    frame.loc[4, "worst_tension"] = 990.0
    high = edges(frame).split("platform.mass = 50 kg is at the high end")[1].split(")")[0]
    assert "one grid step in, at platform.mass = 37.5 kg" in high and "is 10 % higher" in high

    frame = base.copy()
    frame.loc[1, "worst_tension"] = 1000.0
    assert "at platform.mass = 37.5 kg with the other parameters as in the recommended " \
        "design, <code>worst_tension</code> is equal" in edges(frame)

    frame = base.assign(count=[0.0, 3.0, 5.0, 1.0, 2.0, 4.0])
    text = edges(frame, first="count")
    assert "<code>count</code> is 3 against 0" in text and "misses" not in text

    text = edges(base.drop(columns="meets_requirements"))
    assert "grid step" not in text and "the best design away from that end" in text

    space = {"design_space": {"parameters": [["platform.mass", 25.0, 50.0]]}}
    text = edges(base, spec=space)
    assert "grid step" not in text and "the best design away from that end" in text


def test_on_a_grid_only_the_end_value_is_at_the_end():
    """On a fine grid (41 values of a over [0, 40], the next value 2.5 % of the span from
    the end, within the 3 % that marks a sampled design's value as at its end), a best design
    at a = 1 is not at the low end: a = 0 is worse (5 against 1), so "still falls towards
    that end" would be false (a designer's review). At a = 0 it is."""
    from explorer.reporting import recommendation as rec

    values = [float(v) for v in range(41)]
    study = {"grid": [["a", values]]}
    frame = pd.DataFrame({"a": values, "f": [5.0, 1.0] + [2.0 + v for v in values[2:]],
                          "meets_requirements": [True] * 41})
    ranked = frame.sort_values("f")
    assert rec._edges(study, ranked.iloc[0], {}, ranked, "f", frame) == ""
    frame.loc[0, "f"] = 0.5
    ranked = frame.sort_values("f")
    text = rec._edges(study, ranked.iloc[0], {}, ranked, "f", frame)
    assert "a = 0 is at the low end" in text and "one grid step in, at a = 1, " \
        "<code>f</code> is 100 % higher" in text
    # on a grid "away from that end" is every other grid value, the next one included
    assert "the best design away from that end has <code>f</code> 100 % higher" in text


def test_a_design_without_a_rope_says_why_its_poses_fail():
    """A design for which no catalogue rope makes every required pose ok (sizing_cable
    empty) is rejected with the count of its failing poses and samples by limit, from its
    stored failures (here the ground's clearance, as on the paper's camera robot over its
    ground): the report does not blame the ropes' strength when the clearance is why."""
    from explorer.reporting.recommendation import _rejected

    failures = {"infeasible-clearance/clearance/1": 720, "infeasible-clearance/clearance/3": 703,
                "infeasible-bounds/max_tension/2": 5}
    frame = pd.DataFrame({
        "design_id": [0, 1], "model": ["catenary"] * 2, "meets_requirements": [False, True],
        "sizing_meets_workspace": [False, True], "sizing_cable": [None, "steel 4 mm"],
        "sizing_cable_density": [np.nan, 0.064], "sizing_power": [np.nan, 9860.0],
        "failures": [json.dumps(failures), "{}"], "trajectory_failures": ["{}", "{}"]})
    study = {"decision": {"require": [{"column": "sizing_meets_workspace", "value": True,
                                       "min": None, "max": None,
                                       "text": "sizing_meets_workspace is true"}],
                          "minimise": ["sizing_power"]},
             "robot": {"density": 0.188}}
    text = _rejected(frame, study, {})
    assert "1 have no catalogue rope with which every required pose and sample is ok" in text
    assert "1,428 of their required poses and samples are not ok" in text
    assert "most of them limited by clearance" in text
    assert "1,423 at clearance, 5 at max_tension" in text
    assert "too weak" not in text


@pytest.mark.slow
def test_a_rerun_after_changing_only_the_sizing_keeps_the_solved_chunks(tmp_path, capsys):
    """Changing the sizing (its safety factor, its catalogue's file), the decision or the
    reference changes no solved row: a rerun without --fresh skips every chunk, sizes anew
    (required breaking load = the new safety factor x the worst tension) and says so; a
    changed workspace is still refused (exit 2). A folder whose manifest predates
    rows_sha256 is held to the whole study file, as before."""
    sizing = {"safety_factor": 5, "catalogue": str(catalogue(tmp_path, [
        {"name": "a", "diameter": 0.008, "density": 0.2, "breaking_load": 40000.0}])),
        "drum_radius": 0.1}
    data = dict(BASE, grid={"platform.mass": [50]}, workspace=SMALL_WS, sizing=sizing)
    path = write_study(tmp_path, data)
    out = tmp_path / "out"
    run = ["run", str(path), "--out", str(out), "--workers", "1"]
    assert main(run) == 0
    stamps = {f: f.stat().st_mtime_ns for f in (out / "results").glob("part-*.parquet")}
    first = pd.read_csv(out / "sizing.csv")
    capsys.readouterr()
    write_study(tmp_path, dict(data, sizing=dict(sizing, safety_factor=7),
                               decision={"minimise": ["sizing_worst_tension"]}))
    assert main(run) == 0
    assert "already done, skipped" in capsys.readouterr().err
    assert {f: f.stat().st_mtime_ns for f in stamps} == stamps
    second = pd.read_csv(out / "sizing.csv")
    assert np.array_equal(second["worst_tension"], first["worst_tension"])
    assert np.allclose(second["required_breaking_load"], 7 * second["worst_tension"])
    assert (out / "designs.csv").exists() and (out / "index.html").exists()
    catalogue(tmp_path, [{"name": "b", "diameter": 0.009, "density": 0.2,
                          "breaking_load": 50000.0}])                 # the same file, new rope
    assert main(run) == 0
    assert pd.read_csv(out / "sizing.csv")["cable"].tolist() == ["b"] * len(first)
    manifest_path = out / "manifest.json"
    old = json.loads(manifest_path.read_text())
    write_study(tmp_path, dict(data, workspace=dict(SMALL_WS, z={"min": 3, "max": 16,
                                                                   "num": 3})))
    capsys.readouterr()
    assert main(run) == 2
    err = capsys.readouterr().err
    assert "study (a key other than sizing, decision, reference) changed" in err
    assert json.loads(manifest_path.read_text()) == old               # nothing written
    del old["rows_sha256"]                                             # an older folder
    manifest_path.write_text(json.dumps(old))
    write_study(tmp_path, dict(data, sizing=dict(sizing, safety_factor=6)))
    assert main(run) == 2


def test_sizing_and_designs_name_the_same_cable_and_pose_on_a_tie(tmp_path):
    """On the paper's symmetric frame (exits at the corners of 100 x 90 m) over a workspace
    symmetric about its centre, the worst tension is reached by two or more cables at
    mirrored poses. The rule of designs.parquet (runner/summaries.py: ties within TIE to the
    lowest cable, then the lowest pose) holds for the sizing too: with the study's own rope
    (no selection) both solve the same rows and name the same cable and pose."""
    ws = {"x": {"min": 30, "max": 70, "num": 5}, "y": {"min": 25, "max": 65, "num": 5},
          "z": {"min": 4, "max": 16, "num": 3}}
    sizing = {"catalogue": str(STEEL), "drum_radius": 0.1}
    path = write_study(tmp_path, dict(BASE, grid={"platform.mass": [50]}, workspace=ws,
                                      models=["catenary"], sizing=sizing))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    rows = pd.read_parquet(out / "results")
    upper = np.maximum(rows[[f"tension_exit_{i}" for i in range(1, 5)]].to_numpy(),
                       rows[[f"tension_platform_{i}" for i in range(1, 5)]].to_numpy())
    top = upper.max()
    tied = np.argwhere(upper >= top * (1 - 1e-9))
    assert len({int(c) for _, c in tied}) >= 2          # a tie between cables
    cable = int(tied[:, 1].min())
    at = tied[tied[:, 1] == cable, 0]
    pose = min(tuple(rows.loc[k, ["x", "y", "z"]]) for k in at)
    designs = pd.read_parquet(out / "designs.parquet").iloc[0]
    sized = pd.read_parquet(out / "sizing.parquet").iloc[0]
    assert designs["worst_cable"] == sized["worst_cable"] == cable + 1
    assert (designs["worst_x"], designs["worst_y"], designs["worst_z"]) == pose
    assert (sized["worst_x"], sized["worst_y"], sized["worst_z"]) == pose
    assert sized["worst_tension"] == designs["worst_tension"] == top


def test_without_selection_the_cable_mass_warning_covers_the_sizing(tmp_path):
    """Without select_cable the sizing names a rope it never solved, and its motor figures
    come from the cables as solved: the report gives no mass for the named rope and says
    that the heavy cables' warning covers the sizing's figures too (the paper-like robot's
    0.188 kg/m cables outweigh a 25 kg platform)."""
    data = dict(BASE, grid={"platform.mass": [25]}, workspace=SMALL_WS, models=["catenary"],
                trajectories=[SLOPING], sizing={"catalogue": str(STEEL), "drum_radius": 0.1})
    out = tmp_path / "out"
    assert main(["run", str(write_study(tmp_path, data)), "--out", str(out),
                 "--workers", "1"]) == 0
    summary = (out / "index.html").read_text().split("<h2>Summary</h2>")[1].split("<h2>")[0]
    assert "The cables outweigh the platform" in summary
    assert "so is what they add to the sizing's motor figures" in summary
    assert "With the rope the sizing chose" not in summary


@pytest.mark.slow
def test_the_workspace_maps_show_the_recommended_design(paper_like_run):
    """The maps are of the design the report recommends (rank 1 of the catenary model, from
    designs.parquet), which the reader will build, and name the largest worst case's design
    when that is another (a review found the maps of a design that was not recommended)."""
    designs = pd.read_parquet(paper_like_run / "designs.parquet")
    cat = designs[designs["model"] == "catenary"]
    best = int(cat.loc[cat["rank"] == 1, "design_id"].iloc[0])
    worst = int(cat.sort_values("worst_tension", ascending=False)["design_id"].iloc[0])
    page = (paper_like_run / "index.html").read_text()
    if best != worst:
        said = (f"Design point {best} (the recommended design; the largest worst-case tension "
                f"is design {worst}'s; re-solved with the rope the sizing chose")
    else:
        said = (f"Design point {best} (the recommended design, which also has the largest "
                "worst-case tension; re-solved with the rope the sizing chose")
    assert said in page


@pytest.mark.slow
def test_the_maps_show_the_recommended_design_as_built(paper_like_run):
    """With select_cable the maps re-solve the recommended design with the rope the sizing
    chose (a designer's review found them drawn with the study's own heavier cables, failing
    poses that the built design holds): every mapped pose is ok where the sizing says the
    design meets the workspace, and no mapped tension exceeds the sizing's worst case (the
    three z layers are among the poses that worst case is over)."""
    import json

    from explorer.reporting.report import _as_built

    study = json.loads((paper_like_run / "study.json").read_text())
    designs = pd.read_parquet(paper_like_run / "designs.parquet")
    cat = designs[designs["model"] == "catenary"]
    row = cat[cat["rank"] == 1].iloc[0]
    cols = ["x", "y", "z", "status"] + [f"tension_exit_{i}" for i in range(1, 5)] \
        + [f"tension_platform_{i}" for i in range(1, 5)]
    frame, text = _as_built(study, designs, int(row["design_id"]), "catenary", cols)
    assert row["sizing_cable"] in text
    assert bool(row["sizing_meets_workspace"]) and (frame["status"] == "ok").all()
    upper = frame[[c for c in cols if c.startswith("tension_")]].to_numpy().max()
    assert upper <= row["sizing_worst_tension"] * (1 + 1e-12)
    assert len(np.unique(frame["z"])) == 3


@pytest.mark.slow
def test_report_says_which_motor_peaks_a_constant_speed_path_sets(paper_like_run):
    """The sloping line moves at constant speed: its start and stop (a step in speed) are not
    modelled. The report says so, and counts the sized rows whose peak power comes from it,
    recomputed here from DIR/sizing_per_trajectory.csv; a motor torque that a row's holding
    torque sets (DIR/sizing.parquet) is not credited to the line."""
    study = json.loads((paper_like_run / "study.json").read_text())
    assert study["trajectory_profiles"] == {"sloping-line": "constant", "lift-lower": "smooth"}
    page = (paper_like_run / "index.html").read_text()
    sizing = page.split("<h2>Sizing</h2>")[1]
    assert ("<b>Constant speed:</b> trajectory <code>sloping-line</code> moves at constant "
            "speed") in sizing
    per = pd.read_csv(paper_like_run / "sizing_per_trajectory.csv").dropna(subset=["power"])
    sz = pd.read_parquet(paper_like_run / "sizing.parquet")
    sz["model"] = sz["model"].astype(str)
    top = per.loc[per.groupby(["design_id", "model"])["power"].idxmax()]
    by_line = int((top["trajectory"] == "sloping-line").sum())
    assert 0 < by_line <= len(top)
    assert f"the peak power of {by_line} of the {len(top)} sized design/model rows" in sizing
    top = per.loc[per.groupby(["design_id", "model"])["motor_torque"].idxmax()].merge(
        sz[["design_id", "model", "holding_torque"]], on=["design_id", "model"])
    by_line = int(((top["trajectory"] == "sloping-line")
                   & ~(top["holding_torque"] > top["motor_torque"])).sum())
    said = f"the peak motor torque of {by_line} of the {len(top)} sized" in sizing
    assert said == (by_line > 0)
    assert "has no margin for the start or the stop" in sizing
    # the recommended design (rank 1, catenary) by name, with both trajectories' peaks
    designs = pd.read_parquet(paper_like_run / "designs.parquet")
    designs["model"] = designs["model"].astype(str)
    best = int(designs[(designs["model"] == "catenary") & (designs["rank"] == 1)]
               ["design_id"].iloc[0])
    mine = per[(per["design_id"] == best) & (per["model"] == "catenary")].set_index(
        "trajectory")["power"]
    if mine.idxmax() == "sloping-line":
        assert (f"the recommended design {best}'s (catenary) among them: "
                f"{mine['sloping-line']:,.0f} W on <code>sloping-line</code>, against "
                f"{mine['lift-lower']:,.0f} W on <code>lift-lower</code>") in sizing
    else:
        assert f"the recommended design {best}'s" not in sizing
