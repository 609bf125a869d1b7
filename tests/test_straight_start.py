"""The straight-line start in closed form equals newton's one step (explorer.solvers._newton).

Expected values come from :func:`explorer.solvers._newton.newton` itself, run as the kernel
ran it before the closed form (massless straight cables, one unbounded iteration from
``x = 1``, ``nu = 0``): the step and the multipliers of that equality-constrained quadratic
programme, which the closed form (docs/physics.md §5) must reproduce to round-off.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from explorer.benchmarks import rigid_poses, uniform_poses
from explorer.physics.geometry import pose_rows
from explorer.solvers._newton import MID_RANGE, MIN_NORM, MIN_VARIANCE, newton, straight_start
from explorer.solvers._work import allocate
from explorer.study import load_robot

from .conftest import CAMERA_ROBOT, ROOT, random_robot

OBJECTIVES = [MIN_VARIANCE, MIN_NORM, MID_RANGE]


def _rows(robot, pose):
    """The kernel's geometry of one pose and its start's right-hand side (W_hefty)."""
    m = robot.n_cables
    n = 6 if robot.rigid else 3
    l, h, chord = np.empty(m), np.empty(m), np.empty(m)
    arm, A, B = np.empty((m, 3)), np.empty((n, m)), np.empty((n, m))
    W, R = np.empty(n), np.empty((3, 3))
    attach = robot.attachments if robot.rigid else np.zeros((m, 3))
    assert pose_rows(np.ascontiguousarray(pose, dtype=float), robot.exit_points,
                     np.ascontiguousarray(attach), robot.centre_of_mass,
                     robot.platform_mass * robot.gravity, np.zeros(6), robot.rigid, l, h,
                     chord, arm, A, B, W, R)
    W_hefty = W + (0.5 * robot.weight_per_length * chord * B).sum(axis=1)
    return l, h, chord, A, B, W_hefty


def _compare(robot, poses, objective):
    m = robot.n_cables
    n = 6 if robot.rigid else 3
    mid = 0.5 * (robot.min_tension + robot.max_tension)
    lo, hi = np.zeros(m), np.zeros(m)
    compared = 0
    for pose in poses:
        l, h, chord, A, B, W = _rows(robot, pose)
        ws = allocate(m, n)
        x_newton = np.ones(m)
        newton(x_newton, l, h, np.zeros(m), None, A, B, W, np.int64(objective), mid, lo, hi,
               np.bool_(False), np.int64(1), ws)
        nu_newton = ws[8].copy()
        mine = allocate(m, n)
        x = np.ones(m)
        if not straight_start(x, l, h, chord, A, B, W, np.int64(objective), mid, mine):
            continue
        compared += 1
        scale = np.max(np.abs(x_newton))
        np.testing.assert_allclose(x, x_newton, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(mine[8], nu_newton, rtol=1e-8,
                                   atol=1e-8 * np.max(np.abs(nu_newton)))
    return compared


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_camera_robot(objective):
    """200 camera-robot poses (the bench's box): every one solved in closed form, equal."""
    robot = load_robot(CAMERA_ROBOT)
    assert _compare(robot, uniform_poses(200), objective) == 200


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_random_point_mass_robots(objective):
    """Random 4-6 cable point-mass robots (tests/conftest.py), 20 poses each."""
    rng = np.random.default_rng(11)
    compared = 0
    for trial in range(15):
        robot = random_robot(rng, m=int(rng.integers(4, 7)))
        poses = rng.uniform([40.0, 40.0, 1.0], [60.0, 60.0, 8.0], size=(20, 3))
        compared += _compare(robot, poses, objective)
    assert compared >= 250


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_eight_cable_rigid_robot(objective):
    """The crossed 8-cable rigid robot, 100 poses of the bench's rigid_poses(): the closed form
    is right there too, though the kernel keeps newton's step for a rigid platform."""
    robot = load_robot(ROOT / "configs" / "field_robot_8_cable_crossed.yaml")
    assert _compare(robot, rigid_poses(100), objective) == 100


def test_rank_deficient_rows_fall_back():
    """Exits in one vertical plane with the platform (every cable's plan direction along x)
    leave the y row of J zero: M is singular, the factorisation refuses it, and x and nu
    are left as they were (the fallback after work has begun)."""
    robot = load_robot(CAMERA_ROBOT)
    exits = robot.exit_points.copy()
    exits[:, 1] = 45.0
    flat = replace(robot, exit_points=exits)
    l, h, chord, A, B, W = _rows(flat, np.array([40.0, 45.0, 5.0]))
    assert np.all(A[1] == 0.0)
    for objective in OBJECTIVES:
        ws = allocate(4, 3)
        ws[8][:] = [7.0, 8.0, 9.0]
        x = np.ones(4)
        assert not straight_start(x, l, h, chord, A, B, W, np.int64(objective),
                                  np.full(4, 500.0), ws)
        assert np.all(x == 1.0) and list(ws[8]) == [7.0, 8.0, 9.0]


def test_vertical_cable_falls_back():
    """A cable right under its exit has no horizontal tension to take the variance of: the
    closed form declines (False), leaving x at its start for newton."""
    robot = load_robot(CAMERA_ROBOT)
    pose = robot.exit_points[0] - np.array([0.0, 0.0, 10.0])
    l, h, chord, A, B, W = _rows(robot, pose)
    x = np.ones(robot.n_cables)
    assert not straight_start(x, l, h, chord, A, B, W, np.int64(MIN_VARIANCE),
                              np.zeros(robot.n_cables), allocate(robot.n_cables, 3))
    assert np.all(x == 1.0)
