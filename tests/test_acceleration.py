"""Acceleration requirements over the workspace (workspace.acceleration) and the lexicographic
min-max distribution."""

import numpy as np
import pandas as pd
import pytest
import yaml

from explorer.cli import main
from explorer.physics import Robot
from explorer.physics.motion import Motion, effective_wrench
from explorer.runner import run_study
from explorer.runner.paths import case_accelerations, solve_required
from explorer.solvers import solve_tensions
from explorer.storage.layout import CASES
from explorer.study.robot_file import load_robot
from explorer.study.spec import load_study

from .conftest import ROOT

PITCH_ROBOT = ROOT / "configs" / "pitch_camera_4_cable.yaml"
SQUARE = Robot(exit_points=[[0, 0, 30], [40, 0, 30], [40, 40, 30], [0, 40, 30]],
               platform_mass=30.0, cable_density=0.1, min_tension=1.0, max_tension=1e5,
               gravity=9.81)


def test_cases_and_their_accelerations():
    """The 9 cases in the issue's order, each corner's signs those of its name."""
    assert CASES == ("static", "+x+y+z", "+x+y-z", "+x-y+z", "+x-y-z", "-x+y+z", "-x+y-z",
                     "-x-y+z", "-x-y-z")
    a = case_accelerations([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(a[0], 0)
    np.testing.assert_array_equal(a[1], [1, 2, 3])
    np.testing.assert_array_equal(a[6], [-1, 2, -3])


def test_vertical_box_on_a_symmetric_robot():
    """On the square robot's axis a box [0, 0, 3] m/s^2: the worst case is the first +z
    corner, every tension the static one times (g + 3)/g (the cables supply m (g + a_z)
    along the same directions)."""
    poses = np.array([[20.0, 20.0, 10.0], [20.0, 20.0, 20.0]])
    result, case = solve_required(SQUARE, poses, (0.0, 0.0, 3.0), model="straight",
                                  objective="min-variance")
    static = solve_tensions(SQUARE, poses, model="straight")
    assert [CASES[c] for c in case] == ["+x+y+z", "+x+y+z"]
    np.testing.assert_allclose(result.tension_platform,
                               static.tension_platform * (9.81 + 3.0) / 9.81, rtol=1e-10)


def test_a_box_beyond_free_fall_fails_at_its_first_downward_corner():
    """Accelerating down faster than g needs straight cables that push.

    The first failing case in order is +x+y-z, and the pose is not ok. (Sagging cables can
    pull the platform down with their own weight, so the straight model makes the case.)
    """
    result, case = solve_required(SQUARE, np.array([[20.0, 20.0, 10.0]]), (1.0, 1.0, 12.0),
                                  model="straight", objective="min-variance")
    assert result.status[0] != 0 and CASES[case[0]] == "+x+y-z"


def test_straight_corners_bound_the_whole_box():
    """Straight cables: the wrenches bounded tensions balance form a convex set, so where
    the 8 corners are feasible every acceleration inside the box is, and min-max's largest
    tension inside stays below the corners' largest (docs/physics.md §10): checked on 300
    random accelerations at 3 poses of the pitch robot."""
    robot = load_robot(PITCH_ROBOT)
    poses = np.array([[40.0, 30.0, 10.0], [62.5, 45.0, 5.0], [90.0, 60.0, 18.0]])
    box = (2.0, 2.0, 3.0)
    corners, case = solve_required(robot, poses, box, model="straight", objective="min-max")
    assert np.all(corners.status == 0)
    worst = np.max(np.maximum(corners.tension_platform, corners.tension_exit), axis=1)
    rng = np.random.default_rng(3)
    for p, pose in enumerate(poses):
        acc = rng.uniform(-1, 1, (300, 3)) * np.array(box)
        many = np.repeat(pose[None], 300, axis=0)
        zero = np.zeros((300, 3))
        res = solve_tensions(robot, many, model="straight", objective="min-max",
                             wrench=effective_wrench(robot, many, Motion(zero, acc, zero,
                                                                         zero)))
        assert np.all(res.status == 0)
        inside = np.max(np.maximum(res.tension_platform, res.tension_exit), axis=1)
        assert np.max(inside) <= worst[p] * (1 + 1e-8)


def _study(tmp_path, **workspace):
    data = {"name": "acc", "robot": str(PITCH_ROBOT), "models": ["catenary", "straight"],
            "workspace": {"x": {"min": 30, "max": 90, "num": 3},
                          "y": {"min": 30, "max": 60, "num": 2},
                          "z": {"min": 6, "max": 18, "num": 2}, **workspace}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.slow
def test_study_rows_carry_their_case(tmp_path):
    """Without workspace.acceleration every row is `static`; with one, each row is its
    worst corner (the static case never exceeds every corner of a box around zero for
    straight cables) and its tensions are that corner's solve."""
    run_study(load_study(_study(tmp_path)), tmp_path / "a", workers=1)
    plain = pd.read_parquet(tmp_path / "a" / "results")
    assert set(plain["case"]) == {"static"}
    study = load_study(_study(tmp_path, acceleration=[2.0, 2.0, 3.0]))
    run_study(study, tmp_path / "b", workers=1)
    rows = pd.read_parquet(tmp_path / "b" / "results")
    assert len(rows) == len(plain) and "static" not in set(rows["case"])
    robot = study.robot
    for _, row in rows[rows.model == "straight"].head(4).iterrows():
        a = case_accelerations([2.0, 2.0, 3.0])[CASES.index(row["case"])]
        pose = np.array([[row.x, row.y, row.z]])
        zero = np.zeros((1, 3))
        one = solve_tensions(robot, pose, model="straight",
                             wrench=effective_wrench(robot, pose, Motion(zero, a[None], zero,
                                                                         zero)))
        assert one.tension_exit[0, 0] == pytest.approx(row["tension_exit_1"], rel=1e-12)


@pytest.mark.parametrize("value,message", [
    ([1, 2], "workspace.acceleration must be [ax, ay, az]"),
    ([1, -2, 3], "workspace.acceleration[1] must be >= 0"),
    ([1, "x", 3], "workspace.acceleration[1]"),
])
def test_bad_acceleration_is_refused(tmp_path, capsys, value, message):
    """A malformed workspace.acceleration: exit 2, the key named, nothing written."""
    path = _study(tmp_path, acceleration=value)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_min_max_is_lexicographic():
    """min-max keeps the smallest largest tension (to 1e-8 relative: the first stage's
    optimum, docs/physics.md §5) and among those distributions takes the min-variance one:
    along the pitch robot's touchline move its variance of H is never above the first
    stage's answer's."""
    from explorer.solvers import tension

    robot = load_robot(PITCH_ROBOT)
    x = np.linspace(42.5, 82.5, 81)
    poses = np.column_stack([x, np.full_like(x, 13.0), np.full_like(x, 18.0)])
    res = solve_tensions(robot, poses, objective="min-max")
    assert np.all(res.status == 0)
    wrench = np.ascontiguousarray(robot.external_wrench[None, :])
    first = tension.run_kernel(robot, poses, wrench, "catenary", "min-max", 50,
                               robot.environment)
    top = np.max(np.maximum(res.tension_platform, res.tension_exit), axis=1)
    top_first = np.max(np.maximum(first.tension_platform, first.tension_exit), axis=1)
    np.testing.assert_allclose(top, top_first, rtol=1.01e-8)
    assert np.all(np.var(res.horizontal, axis=1) <= np.var(first.horizontal, axis=1)
                  * (1 + 1e-9))


@pytest.mark.slow
def test_envelope_equals_nine_explorer_solve_runs(tmp_path):
    """The 9-case envelope of a study equals 9 separate `explorer solve` runs, each with the
    robot file's platform.wrench set to the case's d'Alembert force -m a (point mass: the
    cables then supply m (a - g)), in status and worst tension: the row's status is ok only
    when all 9 are, and its worst tension is the largest of the 9 (or the first failing
    case's status)."""
    box = [6.0, 6.0, 4.0]
    study = load_study(_study(tmp_path, acceleration=box))
    run_study(study, tmp_path / "run", workers=1)
    rows = pd.read_parquet(tmp_path / "run" / "results")
    rows = rows[rows.model == "catenary"].reset_index(drop=True)
    pd.DataFrame({"x": rows.x, "y": rows.y, "z": rows.z}).to_csv(tmp_path / "p.csv",
                                                                 index=False)
    spec = yaml.safe_load(PITCH_ROBOT.read_text())
    mass = spec["platform"]["mass"]
    statuses, worst = [], []
    for k, a in enumerate(case_accelerations(box)):
        spec["platform"]["wrench"] = [float(-mass * v) for v in a] + [0.0, 0.0, 0.0]
        robot_path = tmp_path / f"robot{k}.yaml"
        robot_path.write_text(yaml.safe_dump(spec))
        out = tmp_path / f"case{k}.parquet"
        assert main(["solve", str(robot_path), "--poses", str(tmp_path / "p.csv"),
                     "--out", str(out)]) == 0
        one = pd.read_parquet(out)
        statuses.append(one.status.astype(str).to_numpy())
        upper = np.maximum(one.filter(like="tension_platform_").to_numpy(),
                           one.filter(like="tension_exit_").to_numpy())
        worst.append(np.max(upper, axis=1))
    statuses, worst = np.array(statuses), np.array(worst)
    all_ok = np.all(statuses == "ok", axis=0)
    assert 0 < np.sum(all_ok) < len(rows)          # the box fails some poses, not all
    np.testing.assert_array_equal(rows.status.astype(str) == "ok", all_ok)
    got = np.max(np.maximum(rows.filter(like="tension_platform_").to_numpy(),
                            rows.filter(like="tension_exit_").to_numpy()), axis=1)
    np.testing.assert_allclose(got[all_ok], np.max(worst[:, all_ok], axis=0), rtol=1e-12)
    first = np.argmax(statuses != "ok", axis=0)
    for p in np.flatnonzero(~all_ok):
        assert rows.loc[p, "case"] == CASES[first[p]]
        assert str(rows.loc[p, "status"]) == statuses[first[p], p]


@pytest.mark.parametrize("objective", ["min-variance", "min-norm", "mid-range", "min-max"])
def test_cable_speeds_along_smooth_paths(objective):
    """Continuity along smooth paths: on the pitch robot's two camera moves (40 m in 6 s,
    smooth law, with the head's inertia) the catenary cable speeds stay within 1.2x the
    straight-cable speeds, the geometry's own, for every objective, except mid-range along
    the touchline, documented (docs/physics.md §5): there a slack cable's tension reaches
    T_min and its length steps 3.6 m in one sample (41.7 m/s against 11.8 m/s)."""
    from explorer.runner.paths import solve_path
    from explorer.storage.trajectories import cable_rates
    from explorer.study.spec import Trajectory

    robot = load_robot(PITCH_ROBOT)
    paths = {"centre": [[42.5, 45, 10], [82.5, 45, 10]],
             "touchline": [[42.5, 13, 18], [82.5, 13, 18]]}
    for name, points in paths.items():
        traj = Trajectory(name="move", times=(0.0, 6.0), points=tuple(map(tuple, points)),
                          profile="smooth", samples=121, orientation=(0.0, 0.0, 0.0))
        peak = {}
        for model in ("catenary", "straight"):
            t, _, res = solve_path(robot, traj, model=model, objective=objective)
            assert np.all(res.status == 0)
            peak[model] = np.max(np.abs(cable_rates(t, res.length)[0]))
        if objective == "mid-range" and name == "touchline":
            assert peak["catenary"] > 3 * peak["straight"]     # the documented jump
        else:
            assert peak["catenary"] <= 1.2 * peak["straight"], name


def test_sizing_uses_the_acceleration_box(tmp_path):
    """The sizing pass solves the required poses for the box's corners: its worst tension is
    the largest upper-end tension of solve_required's rows (each pose's worst case), above
    the static worst case on the same poses (the +z corners pull harder)."""
    from explorer.runner.sizing import size_design

    box = [2.0, 2.0, 3.0]
    path = _study(tmp_path, acceleration=box)
    data = yaml.safe_load(path.read_text())
    data["sizing"] = {"catalogue": str(ROOT / "configs" / "cables" / "hmpe_12_strand.yaml"),
                      "drum_radius": 0.15}
    data["models"] = ["catenary"]
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    study = load_study(path)
    row = size_design(study, 0, "catenary").row
    robot = study.design_robot(0)
    poses = study.workspace.poses(robot)
    rows, _ = solve_required(robot, poses, box, model="catenary", objective="min-variance")
    static = solve_tensions(robot, poses)
    assert np.all(rows.status == 0) and row["meets_workspace"]
    upper = np.max(np.maximum(rows.tension_platform, rows.tension_exit))
    assert row["worst_tension"] == pytest.approx(upper, rel=1e-12)
    assert upper > 1.2 * np.max(np.maximum(static.tension_platform, static.tension_exit))
