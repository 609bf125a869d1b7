"""The compiled and numpy forms of the pose geometry agree, and the public result API."""

import numpy as np
from scipy.spatial.transform import Rotation

from explorer import equilibrium_residual, load_robot, solve_tensions
from explorer.physics.geometry import pose_rows, rotation, rotation_matrices
from explorer.storage import result_table

from .conftest import CAMERA_ROBOT, ROOT


def test_rotation_forms_agree_with_scipy():
    """R = Rz(yaw) Ry(pitch) Rx(roll): the compiled rotation(), the numpy
    rotation_matrices() and scipy's Rotation.from_euler("xyz") (extrinsic x-y-z, the
    convention of docs/physics.md §4) give the same matrices to round-off."""
    rng = np.random.default_rng(3)
    angles = rng.uniform(-np.pi, np.pi, (200, 3))
    poses = np.column_stack([rng.uniform(-5, 5, (200, 3)), angles])
    batch = rotation_matrices(poses)
    expected = Rotation.from_euler("xyz", angles).as_matrix()
    np.testing.assert_allclose(batch, expected, atol=1e-14)
    R = np.empty((3, 3))
    for k in range(20):
        rotation(*angles[k], R)
        np.testing.assert_allclose(R, expected[k], atol=1e-14)


def test_equilibrium_rows_equal_the_numpy_residual():
    """pose_rows' rows A x + B V - W (the kernel's equilibrium, docs/physics.md §4) equal
    the forces and moments that equilibrium_residual recomputes from the cables' pulls
    (f_i = H_i u_i + V_i e_z), at random pulls on the 8-cable rigid robot."""
    robot = load_robot(ROOT / "tests" / "data" / "field_robot_8_cable_rigid.yaml")
    m, n = robot.n_cables, 6
    rng = np.random.default_rng(4)
    for _ in range(20):
        pose = np.r_[rng.uniform([-10, -8, 3], [10, 8, 15]), rng.uniform(-0.2, 0.2, 3)]
        l, h, chord = np.empty(m), np.empty(m), np.empty(m)
        arm, A, B, W, R = (np.empty((m, 3)), np.empty((n, m)), np.empty((n, m)), np.empty(n),
                           np.empty((3, 3)))
        assert pose_rows(pose, robot.exit_points, robot.attachments, robot.centre_of_mass,
                         robot.platform_mass * robot.gravity, robot.external_wrench, True,
                         l, h, chord, arm, A, B, W, R)
        x = rng.uniform(100, 5000, m)                     # chord tensions [N]
        V = rng.uniform(-500, 3000, m)                    # vertical pulls [N]
        rows = A @ x + B @ V - W
        H = x * l / chord
        expected = equilibrium_residual(robot, pose[None], H[None], V[None])[0]
        assert np.max(np.abs(rows)) == np.float64(expected) or \
            abs(np.max(np.abs(rows)) - expected) <= 1e-9 * np.max(np.abs(W))


def test_to_frame_has_the_columns_of_explorer_solve():
    """TensionResult.to_frame() gives the columns (names, order, values) that explorer solve
    writes (storage.result_table), and one pose of shape (3,) solves as a one-row batch."""
    robot = load_robot(CAMERA_ROBOT)
    poses = np.array([[40.0, 30.0, 10.0], [25.0, 25.0, 5.0], [-20.0, 50.0, 5.0]])
    result = solve_tensions(robot, poses)
    frame = result.to_frame()
    table = result_table(result).to_pandas()
    assert list(frame.columns) == list(table.columns)
    for column in frame.columns:
        if column == "status":
            assert list(frame[column].astype(str)) == list(table[column].astype(str))
        else:
            np.testing.assert_array_equal(frame[column].to_numpy(), table[column].to_numpy())
    one = solve_tensions(robot, poses[0])
    assert one.tension_exit.shape == (1, 4)
    np.testing.assert_array_equal(one.tension_exit[0], result.tension_exit[0])
