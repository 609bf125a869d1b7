"""Pose geometry: the rotation convention, each cable's span and rise, the equilibrium rows.

One implementation of each fact, in two forms where both the compiled solvers and numpy code
need it; ``tests/test_geometry.py`` holds the two forms equal.

- :func:`rotation` (compiled, one pose) and :func:`rotation_matrices` (numpy, a batch):
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``, roll about the world x axis first, then pitch about
  world y, then yaw about world z (extrinsic x-y-z, the aerospace and ROS REP 103 convention;
  ``scipy.spatial.transform.Rotation.from_euler("xyz", [roll, pitch, yaw])``).
- :func:`pose_rows` (compiled): a pose's cable geometry and its equilibrium rows
  ``A x + B V(x) = W`` in the cables' chord tensions (docs/physics.md §4).
- :func:`cable_geometry` and :func:`equilibrium_residual` (numpy): spans, rises and
  horizontal directions of a batch, and the residual of the platform's equilibrium recomputed
  from the cables' pulls alone.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["cable_geometry", "equilibrium_residual", "pose_rows", "rotation",
           "rotation_matrices"]


@numba.njit(cache=True, error_model="numpy")
def rotation(roll, pitch, yaw, R):
    """Fill ``R`` (3, 3) with ``Rz(yaw) Ry(pitch) Rx(roll)``: the body axes in the world frame.

    Parameters
    ----------
    roll, pitch, yaw : float
        [rad], see the module notes.
    R : ndarray (3, 3)
        Output.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


def rotation_matrices(poses) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of (N, 6) poses ``x, y, z, roll, pitch, yaw`` [m, rad].

    Body-frame vectors map to the world frame as ``R b``; three-column poses have ``R = I``.
    """
    poses = np.asarray(poses, float)
    if poses.shape[1] < 6:
        return np.broadcast_to(np.eye(3), (poses.shape[0], 3, 3)).copy()
    roll, pitch, yaw = poses[:, 3], poses[:, 4], poses[:, 5]
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=-1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=-1),
        np.stack([-sp, cp * sr, cp * cr], axis=-1)], axis=1)


@numba.njit(cache=True, error_model="numpy")
def pose_rows(pose, exits, attach, com, weight, wrench, rigid, l, h, chord, arm, A, B, W, R):
    """Geometry and equilibrium rows of one pose. Returns False if an attachment is on its exit.

    Parameters
    ----------
    pose : ndarray (6,), or (3,) for a point mass
        ``x, y, z`` [m] and ``roll, pitch, yaw`` [rad] (not read for a point mass).
    exits : ndarray (m, 3)
        Exit points [m].
    attach : ndarray (m, 3)
        Body-frame attachment points [m] (rigid platform).
    com : ndarray (3,)
        Body-frame centre of mass [m] (rigid platform).
    weight : float
        ``m g`` [N].
    wrench : ndarray (6,)
        External wrench besides gravity [N, N m], world frame, at the reference point.
    rigid : bool
        6 rows (forces and moments about the reference point) instead of 3.
    l, h, chord : ndarray (m,)
        Outputs: span, rise and chord of each cable [m].
    arm : ndarray (m, 3)
        Output: ``R b_i`` [m] (zero for a point mass).
    A, B : ndarray (n, m)
        Outputs: the rows' coefficients of the chord tensions and of the vertical pulls.
    W : ndarray (n,)
        Output: what the cables must supply [N, N m].
    R : ndarray (3, 3)
        Output: the rotation.

    Notes
    -----
    The pull of cable i on the platform is ``alpha_i x_i u_i + V_i e_z`` with
    ``alpha_i = l_i / c_i`` and ``u_i`` the horizontal unit vector towards the exit; the moment
    rows are ``sum_i (R b_i) x f_i + (R c) x (m g) + M_ext = 0`` (docs/physics.md §4).
    """
    m = exits.shape[0]
    if rigid:
        rotation(pose[3], pose[4], pose[5], R)
    ok = True
    for i in range(m):
        for k in range(3):
            if rigid:
                arm[i, k] = R[k, 0] * attach[i, 0] + R[k, 1] * attach[i, 1] + R[k, 2] * attach[i, 2]
            else:
                arm[i, k] = 0.0
        dx = exits[i, 0] - pose[0] - arm[i, 0]
        dy = exits[i, 1] - pose[1] - arm[i, 1]
        l[i] = math.sqrt(dx * dx + dy * dy)
        h[i] = exits[i, 2] - pose[2] - arm[i, 2]
        chord[i] = math.sqrt(l[i] * l[i] + h[i] * h[i])
        if chord[i] == 0.0:
            ok = False
        ux = dx / l[i] if l[i] > 0.0 else 0.0
        uy = dy / l[i] if l[i] > 0.0 else 0.0
        alpha = l[i] / chord[i] if chord[i] > 0.0 else 0.0
        A[0, i] = alpha * ux
        A[1, i] = alpha * uy
        A[2, i] = 0.0
        B[0, i] = 0.0
        B[1, i] = 0.0
        B[2, i] = 1.0
        if rigid:
            rx, ry, rz = arm[i, 0], arm[i, 1], arm[i, 2]
            # r x (alpha x ux, alpha x uy, V)
            A[3, i] = -rz * alpha * uy
            A[4, i] = rz * alpha * ux
            A[5, i] = alpha * (rx * uy - ry * ux)
            B[3, i] = ry
            B[4, i] = -rx
            B[5, i] = 0.0
    W[0] = -wrench[0]
    W[1] = -wrench[1]
    W[2] = weight - wrench[2]
    if rigid:
        cx = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
        cy = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
        # - (R c) x (0, 0, -m g) - M_ext
        W[3] = cy * weight - wrench[3]
        W[4] = -cx * weight - wrench[4]
        W[5] = -wrench[5]
    return ok


def cable_geometry(exits, poses, arms=None):
    """Spans, rises and horizontal unit vectors of every cable at every pose.

    Parameters
    ----------
    exits : ndarray (m, 3)
        [m].
    poses : ndarray (N, 3+)
        Positions of the reference point [m] (further columns ignored).
    arms : ndarray (N, m, 3), optional
        ``R b_i`` [m] of a rigid platform.

    Returns
    -------
    span, rise, ux, uy : ndarray (N, m)
        [m, m, -, -]; ``u = 0`` for a vertical cable.
    """
    d = exits[None, :, :] - np.asarray(poses, float)[:, None, :3]
    if arms is not None:
        d = d - arms
    span = np.hypot(d[..., 0], d[..., 1])
    safe = np.where(span > 0, span, 1.0)
    ux = np.where(span > 0, d[..., 0] / safe, 0.0)
    uy = np.where(span > 0, d[..., 1] / safe, 0.0)
    return span, d[..., 2], ux, uy


def equilibrium_residual(robot, poses, horizontal, vertical, wrench=None):
    """Largest residual of the platform's equilibrium [N; N m for moments], per pose.

    Computed from the cables' pulls alone, independently of the solvers: forces
    ``sum_i f_i + m g + F_ext`` and, for a rigid platform, moments about the reference point
    ``sum_i (R b_i) x f_i + (R c) x m g + M_ext`` (docs/physics.md §4), with
    ``f_i = H_i u_i + V_i e_z``.

    Parameters
    ----------
    robot : Robot
    poses : array_like (N, 3) or (N, 6)
        [m, rad].
    horizontal, vertical : array_like (N, m)
        H and V_A of each cable [N].
    wrench : array_like (6,), (1, 6) or (N, 6), optional
        The external wrench besides gravity [N, N m] in place of the robot's (a motion's
        d'Alembert terms included, :func:`explorer.physics.motion.effective_wrench`).
    """
    poses = np.asarray(poses, float)
    horizontal = np.asarray(horizontal, float)
    vertical = np.asarray(vertical, float)
    arms = None
    if robot.rigid:
        R = rotation_matrices(poses)
        arms = np.einsum("nij,mj->nmi", R, robot.attachments)
    _, _, ux, uy = cable_geometry(robot.exit_points, poses, arms)
    f = np.stack([horizontal * ux, horizontal * uy, vertical], axis=-1)
    gravity = np.array([0.0, 0.0, -robot.platform_mass * robot.gravity])
    external = (robot.external_wrench[None, :] if wrench is None
                else np.atleast_2d(np.asarray(wrench, float)))
    rows = f.sum(axis=1) + gravity + external[:, :3]
    if robot.rigid:
        com = R @ robot.centre_of_mass
        moments = (np.cross(arms, f).sum(axis=1) + np.cross(com, gravity)
                   + external[:, 3:])
        rows = np.concatenate([rows, moments], axis=1)
    return np.max(np.abs(rows), axis=1)
