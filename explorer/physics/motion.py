"""Platform motion: the time laws of a path, angular rates, and the d'Alembert wrench.

The cables are quasi-static (their own inertia is neglected, docs/physics.md §10); the
platform's inertia enters the equilibrium as d'Alembert terms. For a point mass the cables
must supply ``W = m (a - g) - F_ext``; a rigid platform, moments taken about its reference
point ``p`` with ``r_c = R c`` the arm to its centre of mass, also
``r_c x m a_c + I_w alpha + omega x I_w omega``, with ``a_c = a_p + alpha x r_c + omega x
(omega x r_c)`` and ``I_w = R I_b R^T``. Both enter the solvers as an *effective external
wrench* at the reference point: ``F_ext - m a_c`` and ``M_ext - r_c x m a_c - (I_w alpha +
omega x I_w omega)``, which the equilibrium rows take where they take ``F_ext`` and ``M_ext``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import rotation_matrices

__all__ = ["Motion", "angular_rates", "effective_wrench", "time_law"]


def time_law(profile: str, u):
    """Path parameter ``s(u)`` and its derivatives ``s'(u)``, ``s''(u)`` on ``u`` in [0, 1].

    ``constant``: ``s = u`` (constant speed on a segment; the velocity steps at waypoints and
    at the ends, which is not modelled: its acceleration is zero everywhere). ``smooth``: the
    quintic ``s = 10 u^3 - 15 u^4 + 6 u^5``, at rest with zero acceleration at both ends.
    """
    u = np.asarray(u, float)
    if profile == "constant":
        return u, np.ones_like(u), np.zeros_like(u)
    if profile == "smooth":
        s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
        ds = 30.0 * u**2 * (1.0 - u) ** 2
        dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
        return s, ds, dds
    raise ValueError(f"profile must be 'constant' or 'smooth', got {profile!r}")


def angular_rates(angles, rates, accelerations):
    """World-frame angular velocity and acceleration from roll, pitch, yaw and their rates.

    For ``R = Rz(yaw) Ry(pitch) Rx(roll)``:
    ``omega = yaw' e_z + pitch' Rz(yaw) e_y + roll' Rz(yaw) Ry(pitch) e_x`` and
    ``alpha = d omega / dt``, differentiated in closed form.

    Parameters
    ----------
    angles, rates, accelerations : array_like (N, 3)
        ``(roll, pitch, yaw)`` [rad], their first [rad/s] and second [rad/s^2] derivatives.

    Returns
    -------
    omega, alpha : ndarray (N, 3)
        [rad/s], [rad/s^2], world frame.
    """
    angles, rates, accelerations = (np.asarray(a, float) for a in
                                    (angles, rates, accelerations))
    pitch, yaw = angles[:, 1], angles[:, 2]
    d_roll, d_pitch, d_yaw = rates.T
    dd_roll, dd_pitch, dd_yaw = accelerations.T
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    zero = np.zeros_like(pitch)
    e_z = np.stack([zero, zero, zero + 1.0], axis=1)
    e_pitch = np.stack([-sy, cy, zero], axis=1)                 # Rz(yaw) e_y
    e_roll = np.stack([cy * cp, sy * cp, -sp], axis=1)          # Rz(yaw) Ry(pitch) e_x
    d_e_pitch = d_yaw[:, None] * np.stack([-cy, -sy, zero], axis=1)
    d_e_roll = (d_yaw[:, None] * np.stack([-sy * cp, cy * cp, zero], axis=1)
                + d_pitch[:, None] * np.stack([-cy * sp, -sy * sp, -cp], axis=1))
    omega = d_yaw[:, None] * e_z + d_pitch[:, None] * e_pitch + d_roll[:, None] * e_roll
    alpha = (dd_yaw[:, None] * e_z + dd_pitch[:, None] * e_pitch + d_pitch[:, None] * d_e_pitch
             + dd_roll[:, None] * e_roll + d_roll[:, None] * d_e_roll)
    return omega, alpha


@dataclass(frozen=True)
class Motion:
    """The platform's motion at each sample of a path (world frame, SI units).

    ``velocity`` (N, 3) [m/s] and ``acceleration`` (N, 3) [m/s^2] of the reference point;
    ``omega`` (N, 3) [rad/s] and ``alpha`` (N, 3) [rad/s^2], the angular velocity and
    acceleration (zero for a point mass or a platform that does not turn).
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray

    @property
    def turning(self) -> bool:
        """True when the platform turns (some angular velocity or acceleration)."""
        return bool(np.any(self.omega != 0) or np.any(self.alpha != 0))


def effective_wrench(robot, poses, motion: Motion) -> np.ndarray:
    """Return the external wrench with the d'Alembert terms of ``motion``, per pose (N, 6).

    [N, N m]:

    ``F_ext - m a_c`` and, for a rigid platform, ``M_ext - r_c x m a_c - (I_w alpha +
    omega x I_w omega)``, at the reference point, world frame (module notes). A rigid
    platform that turns needs ``robot.inertia``.
    """
    poses = np.asarray(poses, float)
    n = poses.shape[0]
    m = robot.platform_mass
    out = np.empty((n, 6))
    acc = np.asarray(motion.acceleration, float)
    if not robot.rigid:
        out[:, :3] = robot.external_force[None, :] - m * acc
        out[:, 3:] = 0.0
        return out
    omega = np.asarray(motion.omega, float)
    alpha = np.asarray(motion.alpha, float)
    R = rotation_matrices(poses)
    r_c = R @ robot.centre_of_mass
    a_c = acc + np.cross(alpha, r_c) + np.cross(omega, np.cross(omega, r_c))
    out[:, :3] = robot.external_force[None, :] - m * a_c
    moment = np.cross(r_c, m * a_c)
    if motion.turning:
        if robot.inertia is None:
            raise ValueError("platform.inertia is needed: the platform turns along the path")
        I_w = R @ robot.inertia @ np.transpose(R, (0, 2, 1))
        I_alpha = np.einsum("nij,nj->ni", I_w, alpha)
        I_omega = np.einsum("nij,nj->ni", I_w, omega)
        moment = moment + I_alpha + np.cross(omega, I_omega)
    out[:, 3:] = robot.external_moment[None, :] - moment
    return out
