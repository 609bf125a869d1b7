"""Inverse dynamics along trajectories: time laws, angular rates, the d'Alembert wrench, and
the equilibrium checked from trajectories.parquet and the robot file alone."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml

from explorer.cli import main
from explorer.physics import Robot
from explorer.physics.geometry import rotation_matrices
from explorer.physics.motion import Motion, angular_rates, effective_wrench, time_law
from explorer.runner import run_study
from explorer.runner.paths import solve_path
from explorer.solvers import solve_tensions
from explorer.study.robot_file import load_robot
from explorer.study.spec import Trajectory, load_study

from .conftest import ROOT

PITCH_ROBOT = ROOT / "configs" / "pitch_camera_4_cable.yaml"
FIELD_ROBOT = ROOT / "configs" / "field_robot_8_cable_crossed.yaml"


def _trajectory(points, times, profile="smooth", samples=61, angles=None, dynamics=True):
    return Trajectory(name="t", times=tuple(times), points=tuple(map(tuple, points)),
                      profile=profile, samples=samples, orientation=(0.0, 0.0, 0.0),
                      angles=None if angles is None else tuple(map(tuple, angles)),
                      dynamics=dynamics)


def test_time_laws_and_their_derivatives():
    """s', s'' of both laws against central differences of s; the quintic's peaks are
    s' = 15/8 at u = 1/2 and s'' = 10/sqrt(3) at u = 1/2 -+ sqrt(3)/6 (differentiating
    10 u^3 - 15 u^4 + 6 u^5), so a 40 m move in 6 s peaks at 12.5 m/s and 6.415 m/s^2."""
    u = np.linspace(1e-3, 1 - 1e-3, 999)
    d = 1e-6
    for profile in ("constant", "smooth"):
        s, ds, dds = time_law(profile, u)
        np.testing.assert_allclose(ds, (time_law(profile, u + d)[0]
                                        - time_law(profile, u - d)[0]) / (2 * d), atol=1e-7)
        np.testing.assert_allclose(dds, (time_law(profile, u + d)[1]
                                         - time_law(profile, u - d)[1]) / (2 * d), atol=1e-6)
    robot = load_robot(PITCH_ROBOT)
    traj = _trajectory([[42.5, 45, 10], [82.5, 45, 10]], [0, 6], samples=6001)
    _, _, motion = traj.sample_motion(robot)
    assert np.max(np.linalg.norm(motion.velocity, axis=1)) == pytest.approx(12.5, rel=1e-6)
    assert np.max(np.abs(motion.acceleration[:, 0])) == pytest.approx(
        40 / 36 * 10 / np.sqrt(3), rel=1e-6)
    # the constant law: a = 0 everywhere
    _, _, flat = _trajectory([[42.5, 45, 10], [82.5, 45, 10]], [0, 6],
                             profile="constant").sample_motion(robot)
    assert np.all(flat.acceleration == 0)


def test_angular_rates_match_the_rotation_matrices():
    """Angular rates: omega from the skew part of dR/dt R^T, alpha from d omega/dt, both by central
    differences of R = Rz Ry Rx along a smooth random angle history."""
    t = np.linspace(0, 2, 401)
    angles = np.column_stack([0.4 * np.sin(1.3 * t), 0.3 * np.cos(0.7 * t), 1.1 * t**2 - t])
    rates = np.column_stack([0.52 * np.cos(1.3 * t), -0.21 * np.sin(0.7 * t), 2.2 * t - 1])
    accels = np.column_stack([-0.676 * np.sin(1.3 * t), -0.147 * np.cos(0.7 * t),
                              np.full_like(t, 2.2)])
    omega, alpha = angular_rates(angles, rates, accels)
    poses = np.column_stack([np.zeros((len(t), 3)), angles])
    R = rotation_matrices(poses)
    dt = t[1] - t[0]
    dR = (R[2:] - R[:-2]) / (2 * dt)
    S = dR @ np.transpose(R[1:-1], (0, 2, 1))
    fd_omega = np.column_stack([S[:, 2, 1], S[:, 0, 2], S[:, 1, 0]])
    np.testing.assert_allclose(omega[1:-1], fd_omega, atol=2e-4)
    np.testing.assert_allclose(alpha[1:-1], (omega[2:] - omega[:-2]) / (2 * dt), atol=2e-4)


def test_vertical_acceleration_scales_straight_tensions_by_g_plus_a():
    """A symmetric 4-cable straight-cable robot on its vertical axis: every tension is the
    static one times (g + a_z) / g (the cables supply m (g + a_z) along the same directions;
    min-variance with no bound active is linear in W)."""
    robot = Robot(exit_points=[[0, 0, 30], [40, 0, 30], [40, 40, 30], [0, 40, 30]],
                  platform_mass=30.0, cable_density=0.1, min_tension=1.0, max_tension=1e5,
                  gravity=9.81)
    traj = _trajectory([[20, 20, 5], [20, 20, 15], [20, 20, 8]], [0, 3, 6])
    t, motion, res = solve_path(robot, traj, model="straight", objective="min-variance")
    _, poses = traj.sample_poses(robot)
    static = solve_tensions(robot, poses, model="straight")
    assert np.all(res.status == 0) and np.ptp(motion.acceleration[:, 2]) > 10
    scale = (robot.gravity + motion.acceleration[:, 2]) / robot.gravity
    np.testing.assert_allclose(res.tension_platform, static.tension_platform * scale[:, None],
                               rtol=1e-10)


def test_dynamics_false_and_the_constant_law_are_quasi_static():
    """dynamics: false solves with no d'Alembert terms; the constant law has a = 0, so the
    paper's constant-speed line is the quasi-static solve either way."""
    robot = load_robot(PITCH_ROBOT)
    points, times = [[20, 30, 10], [60, 40, 12]], [0, 6]
    _, poses = _trajectory(points, times).sample_poses(robot)
    static = solve_tensions(robot, poses)
    _, _, off = solve_path(robot, _trajectory(points, times, dynamics=False), model="catenary",
                           objective="min-variance")
    _, _, const = solve_path(robot, _trajectory(points, times, profile="constant"),
                             model="catenary", objective="min-variance")
    np.testing.assert_array_equal(off.tension_exit, static.tension_exit)
    _, const_poses = _trajectory(points, times, profile="constant").sample_poses(robot)
    np.testing.assert_array_equal(const.tension_exit,
                                  solve_tensions(robot, const_poses).tension_exit)


def test_effective_wrench_of_a_rigid_platform():
    """The d'Alembert wrench by hand (docs/physics.md §10): a_c = a + alpha x r_c +
    omega x (omega x r_c); F = F_ext - m a_c; M = M_ext - r_c x m a_c - I_w alpha -
    omega x I_w omega, here at yaw 0.5 rad."""
    inertia = np.array([[100.0, 5, 10], [5, 150, -8], [10, -8, 200]])
    robot = replace(load_robot(FIELD_ROBOT), inertia=inertia)
    pose = np.array([[1.0, 2.0, 8.0, 0.0, 0.0, 0.5]])
    a, w, al = np.array([1.0, -0.5, 2.0]), np.array([0.1, 0.2, 0.7]), np.array([0.3, 0, -0.4])
    out = effective_wrench(robot, pose, Motion(np.zeros((1, 3)), a[None], w[None], al[None]))
    c, s = np.cos(0.5), np.sin(0.5)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    r_c = R @ robot.centre_of_mass
    a_c = a + np.cross(al, r_c) + np.cross(w, np.cross(w, r_c))
    I_w = R @ inertia @ R.T
    m = robot.platform_mass
    np.testing.assert_allclose(out[0, :3], -m * a_c, rtol=1e-12)
    np.testing.assert_allclose(out[0, 3:], -np.cross(r_c, m * a_c) - I_w @ al
                               - np.cross(w, I_w @ w), rtol=1e-12)


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _pull(table, robot, i, rigid):
    """f_i = H_i u_i + V_i e_z from the stored H, V and the geometry alone [N]."""
    pos = table[["x", "y", "z"]].to_numpy()
    anchor = pos
    if rigid:
        R = rotation_matrices(table[["x", "y", "z", "roll", "pitch", "yaw"]].to_numpy())
        anchor = pos + R @ robot.attachments[i]
    d = robot.exit_points[i][None, :2] - anchor[:, :2]
    u = d / np.linalg.norm(d, axis=1)[:, None]
    H = table[f"horizontal_{i + 1}"].to_numpy()
    V = table[f"vertical_{i + 1}"].to_numpy()
    return np.column_stack([H * u[:, 0], H * u[:, 1], V]), anchor - pos


@pytest.mark.slow
def test_point_mass_equilibrium_from_the_stored_files(tmp_path):
    """The pitch camera's 40 m move in 6 s (smooth law, the issue's case): from
    trajectories.parquet and the robot file alone, sum f_i + m g + F_ext - m a = 0 to 1e-6 of
    m (g + |a|) on every sample of both models; the acceleration moves the tensions by tens of
    per cent against dynamics: false."""
    robot = load_robot(PITCH_ROBOT)
    move = {"waypoints": [[0, 42.5, 45, 10], [6, 82.5, 45, 10]], "profile": "smooth",
            "samples": 61}
    data = {"name": "pitch-move", "robot": str(PITCH_ROBOT),
            "models": ["catenary", "straight"],
            "workspace": {"x": {"min": 60, "max": 60, "num": 1},
                          "y": {"min": 45, "max": 45, "num": 1},
                          "z": {"min": 10, "max": 10, "num": 1}},
            "trajectories": [dict(move, name="dynamic"),
                             dict(move, name="static", dynamics=False)]}
    run = run_study(load_study(_write(tmp_path, "s.yaml", data)), tmp_path / "out", workers=1)
    assert run.complete
    table = pd.read_parquet(tmp_path / "out" / "trajectories.parquet")
    assert set(table.status) == {"ok"}
    for (traj, model), rows in table.groupby(["trajectory", "model"], observed=True):
        forces = sum(_pull(rows, robot, i, False)[0] for i in range(robot.n_cables))
        acc = rows[["ax", "ay", "az"]].to_numpy()
        m = robot.platform_mass
        inertial = m * acc if rows["dynamics"].all() else 0.0
        residual = forces + m * np.array([0, 0, -robot.gravity]) + robot.external_force \
            - inertial
        scale = m * (robot.gravity + np.linalg.norm(acc, axis=1))
        assert np.all(np.linalg.norm(residual, axis=1) <= 1e-6 * scale), (traj, model)
    dyn = table[(table.trajectory == "dynamic") & (table.model == "catenary")]
    qs = table[(table.trajectory == "static") & (table.model == "catenary")]
    change = dyn["tension_exit_1"].to_numpy() / qs["tension_exit_1"].to_numpy() - 1
    assert np.max(np.abs(change)) > 0.2


@pytest.mark.slow
def test_rigid_platform_spinning_balances_the_gyroscopic_moment(tmp_path):
    """The crossed 8-cable robot turning about the vertical at a constant 1 rad/s (constant
    law on yaw, alpha = 0), with products of inertia: from trajectories.parquet and the robot
    file alone the cables' moment about the reference point balances r_c x m (a_c - g) +
    omega x I_w omega (docs/physics.md §10), forces and moments to 1e-6 of m (g + |a_c|); the
    gyroscopic term itself is tens of N m, far above that."""
    spec = yaml.safe_load(FIELD_ROBOT.read_text())
    spec["platform"]["inertia"] = [108.3, 166.7, 208.3, 0.0, 30.0, 20.0]
    robot_path = _write(tmp_path, "robot.yaml", spec)
    robot = load_robot(robot_path)
    data = {"name": "spin", "robot": str(robot_path), "models": ["catenary"],
            "workspace": {"x": {"min": 0, "max": 0, "num": 1}, "y": {"min": 0, "max": 0,
                                                                     "num": 1},
                          "z": {"min": 10, "max": 10, "num": 1}},
            "trajectories": [{"name": "spin", "profile": "constant", "samples": 21,
                              "waypoints": [[0, 0, 0, 10, 0, 0, -0.5], [1, 0, 0, 10, 0, 0,
                                                                        0.5]]}]}
    assert run_study(load_study(_write(tmp_path, "s.yaml", data)), tmp_path / "out",
                     workers=1).complete
    table = pd.read_parquet(tmp_path / "out" / "trajectories.parquet")
    assert set(table.status) == {"ok"}
    omega = table[["wx", "wy", "wz"]].to_numpy()
    np.testing.assert_allclose(omega, np.tile([0, 0, 1.0], (len(table), 1)), atol=1e-12)
    np.testing.assert_array_equal(table[["alpha_x", "alpha_y", "alpha_z"]].to_numpy(), 0.0)
    m, g = robot.platform_mass, np.array([0, 0, -robot.gravity])
    R = rotation_matrices(table[["x", "y", "z", "roll", "pitch", "yaw"]].to_numpy())
    r_c = R @ robot.centre_of_mass
    a_c = table[["ax", "ay", "az"]].to_numpy() + np.cross(omega, np.cross(omega, r_c))
    I_w = R @ robot.inertia @ np.transpose(R, (0, 2, 1))
    gyro = np.cross(omega, np.einsum("nij,nj->ni", I_w, omega))
    assert np.min(np.linalg.norm(gyro, axis=1)) > 30
    force = np.zeros((len(table), 3))
    moment = np.zeros((len(table), 3))
    for i in range(robot.n_cables):
        f, arm = _pull(table, robot, i, True)
        force += f
        moment += np.cross(arm, f)
    scale = m * (robot.gravity + np.linalg.norm(a_c, axis=1))
    force_residual = force + m * g - m * a_c
    moment_residual = moment + np.cross(r_c, m * g - m * a_c) - gyro
    assert np.all(np.linalg.norm(force_residual, axis=1) <= 1e-6 * scale)
    assert np.all(np.linalg.norm(moment_residual, axis=1) <= 1e-6 * scale)


@pytest.mark.slow
def test_mcap_messages_carry_the_motion(tmp_path):
    """Each MCAP message holds the row's ax, ay, az, dynamics and per-cable H and V."""
    from mcap.reader import make_reader

    from .test_trajectories import JsonDecoder

    data = {"name": "m", "robot": str(PITCH_ROBOT), "models": ["straight"],
            "workspace": {"x": {"min": 60, "max": 60, "num": 1},
                          "y": {"min": 45, "max": 45, "num": 1},
                          "z": {"min": 10, "max": 10, "num": 1}},
            "trajectories": [{"name": "move", "samples": 11, "profile": "smooth",
                              "waypoints": [[0, 42.5, 45, 10], [6, 82.5, 45, 10]]}]}
    run_study(load_study(_write(tmp_path, "s.yaml", data)), tmp_path / "out", workers=1)
    table = pd.read_parquet(tmp_path / "out" / "trajectories.parquet")
    with open(tmp_path / "out" / "trajectories.mcap", "rb") as fh:
        msgs = [d for _, _, _, d in make_reader(fh, decoder_factories=[JsonDecoder()])
                .iter_decoded_messages()]
    assert len(msgs) == len(table)
    for msg, (_, row) in zip(msgs, table.iterrows()):
        assert msg["ax"] == row["ax"] and msg["dynamics"] is True
        assert msg["horizontal"] == [row[f"horizontal_{i}"] for i in range(1, 5)]
        assert msg["vertical"] == [row[f"vertical_{i}"] for i in range(1, 5)]


BAD_INERTIA = [
    ([108, 166, 208, 200, 0, 0], "positive definite"),   # |Ixy| beyond Ixx, Iyy
    ([108, 166, -208, 0, 0, 0], "positive definite"),
    ([108, 166, 208], "platform.inertia"),
    ([108, 166, 208, 0, 0, "x"], "platform.inertia[5]"),
]


@pytest.mark.parametrize("inertia,message", BAD_INERTIA)
def test_bad_inertia_is_refused(tmp_path, capsys, inertia, message):
    """A non-positive-definite or malformed platform.inertia: exit 2, the key named, nothing
    written."""
    spec = yaml.safe_load(FIELD_ROBOT.read_text())
    spec["platform"]["inertia"] = inertia
    robot_path = _write(tmp_path, "robot.yaml", spec)
    study = yaml.safe_load((ROOT / "studies" / "field_robot_8_cable_crossed.yaml").read_text())
    study["robot"] = str(robot_path)
    study.pop("sizing")
    path = _write(tmp_path, "s.yaml", study)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "platform.inertia" in err and message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def _pitch_study(tmp_path, trajectory, robot=PITCH_ROBOT):
    data = {"name": "p", "robot": str(robot), "workspace": {
        "x": {"min": 60, "max": 60, "num": 1}, "y": {"min": 45, "max": 45, "num": 1},
        "z": {"min": 10, "max": 10, "num": 1}}, "trajectories": [trajectory]}
    return _write(tmp_path, "s.yaml", data)


@pytest.mark.parametrize("change,message", [
    ({"waypoints": [[0, 40, 45, 10, 0, 0, 0], [6, 80, 45, 10, 0, 0, 0.3]]}, "point mass"),
    ({"waypoints": [[0, 40, 45, 10], [6, 80, 45, 10, 0, 0, 0.3]]}, "waypoints[1]"),
    ({"dynamics": "yes"}, "trajectories[0].dynamics"),
])
def test_bad_trajectory_motion_is_refused(tmp_path, capsys, change, message):
    """Orientation waypoints on a point mass, mixed waypoint widths, a non-boolean dynamics:
    exit 2, the key named, nothing written."""
    traj = dict({"name": "move", "samples": 11, "profile": "smooth",
                 "waypoints": [[0, 40, 45, 10], [6, 80, 45, 10]]}, **change)
    path = _pitch_study(tmp_path, traj)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_turning_a_rigid_platform_needs_its_inertia(tmp_path, capsys):
    """A rigid platform turned along a path with dynamics needs platform.inertia (exit 2,
    the key named); dynamics: false does not."""
    spec = yaml.safe_load(FIELD_ROBOT.read_text())
    del spec["platform"]["inertia"]
    robot_path = _write(tmp_path, "robot.yaml", spec)
    traj = {"name": "turn", "samples": 11, "profile": "smooth",
            "waypoints": [[0, 0, 0, 10, 0, 0, 0], [5, 0, 0, 10, 0, 0, 0.3]]}
    path = _pitch_study(tmp_path, traj, robot_path)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "platform.inertia" in err and "trajectories[0]" in err
    assert not (tmp_path / "out").exists()
    load_study(_pitch_study(tmp_path, dict(traj, dynamics=False), robot_path))


def test_grid_over_mass_scales_the_inertia():
    """platform.mass in a grid scales platform.inertia in proportion (the same platform)."""
    study = load_study(ROOT / "studies" / "field_robot_8_cable_crossed.yaml")
    robot = study.robot
    for design in range(study.n_designs):
        r = study.design_robot(design)
        np.testing.assert_allclose(r.inertia, robot.inertia * r.platform_mass
                                   / robot.platform_mass, rtol=1e-15)
