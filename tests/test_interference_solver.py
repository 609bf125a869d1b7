"""The solver checks environment.cable_gap on the distribution it finds (docs/physics.md §9)."""

from dataclasses import replace

import numpy as np

from explorer.benchmarks import rigid_poses
from explorer.physics import Environment
from explorer.physics.geometry import rotation_matrices
from explorer.solvers import solve_tensions
from explorer.study import load_robot

from .conftest import CAMERA_ROBOT, ROOT

OLD = replace(load_robot(ROOT / "tests" / "data" / "field_robot_8_cable_rigid.yaml"),
              cable_stiffness=np.inf)
CAMERA = load_robot(CAMERA_ROBOT)


def _curves(robot, pose, res_H, res_V, n=1000):
    """Sampled world points (m, n, 3) of every cable from the closed-form catenary (§2)."""
    R = rotation_matrices(np.asarray(pose, float)[None, :])[0]
    attach = robot.attachments if robot.rigid else np.zeros((robot.n_cables, 3))
    out = []
    for i, exit_ in enumerate(robot.exit_points):
        a = np.asarray(pose[:3], float) + R @ attach[i]
        d = exit_ - a
        span = np.hypot(d[0], d[1])
        xi = np.linspace(0.0, span, n)
        c = res_H[i] / robot.weight_per_length[i]
        s_a = res_V[i] / res_H[i]
        z = c * (np.cosh(xi / c + np.arcsinh(s_a)) - np.sqrt(1 + s_a**2))
        out.append(np.column_stack([a[0] + xi * d[0] / span, a[1] + xi * d[1] / span,
                                    a[2] + z]))
    return np.array(out)


def test_the_retired_layout_collides_and_says_which_pair():
    """The retired 8-cable layout attaches two cables at each top corner and its crossed pairs
    (1-3, 2-8, 4-6, 5-7) cross near the platform: with cable_gap 0.1 m most poses are
    infeasible-interference, limit cable_gap on the lower-numbered cable of a crossed pair,
    with a stored gap below 0.1 m; and the gap of an interfering pose is no more than the
    smallest distance between the sampled curves of that pair (1,000 points each, from the
    distribution solved with the floor alone) plus 1 cm."""
    robot = replace(OLD, environment=Environment(floor=0.0, clearance=0.5, cable_gap=0.1))
    poses = rigid_poses(300, seed=4)
    res = solve_tensions(robot, poses)
    bad = np.flatnonzero(res.status_names == "infeasible-interference")
    assert len(bad) > 200
    assert set(res.limit_names[bad]) == {"cable_gap"}
    assert set(res.limit_cable[bad]) <= {1, 2, 4, 5}
    assert np.all(res.cable_gap[bad] < 0.1)
    # the same distribution without the gap check (which only checks): its tensions
    free = solve_tensions(replace(OLD, environment=Environment(floor=0.0, clearance=0.5)),
                          poses[bad[:20]])
    partner = {1: 3, 2: 8, 4: 6, 5: 7}
    for k, row in zip(bad[:20], range(20)):
        pts = _curves(OLD, poses[k], free.horizontal[row], free.vertical[row])
        i = res.limit_cable[k] - 1
        j = partner[i + 1] - 1
        d = np.min(np.linalg.norm(pts[i][:, None, :] - pts[j][None, :, :], axis=2))
        assert res.cable_gap[k] <= d + 1e-2


def test_cable_gap_is_nan_without_it_and_infinite_on_a_point_mass():
    """Without environment.cable_gap the column is NaN. On the camera robot (a point mass)
    every pair of cables leaves the one attachment in its own vertical plane, and two such
    planes meet only in the vertical line through it, so beyond the 0.5 m sphere no two
    cables approach again: every pose ok, with cable_gap inf (docs/physics.md §9); the
    sampled curves beyond the sphere confirm that the closest points of every pair lie on
    the sphere (they diverge from the attachment)."""
    poses = np.array([[50.0, 45.0, 5.0], [20.0, 30.0, 10.0], [80.0, 70.0, 15.0]])
    assert np.all(np.isnan(solve_tensions(CAMERA, poses).cable_gap))
    robot = replace(CAMERA, environment=Environment(floor=0.0, clearance=0.5, cable_gap=0.5))
    res = solve_tensions(robot, poses)
    assert np.all(res.status == 0) and np.all(np.isinf(res.cable_gap))
    for k in range(len(poses)):
        pts = _curves(CAMERA, poses[k], res.horizontal[k], res.vertical[k])
        r = np.linalg.norm(pts - poses[k], axis=2)
        for i in range(4):
            for j in range(i + 1, 4):
                a, b = pts[i][r[i] >= 0.5], pts[j][r[j] >= 0.5]
                d = np.linalg.norm(a[:, None] - b[None], axis=2)
                ka, kb = np.unravel_index(np.argmin(d), d.shape)
                assert ka == 0 or kb == 0
