"""Frozen-structure-matrix methods: the paper's algorithm and the per-pose QP loop baseline.

Both work in the horizontal tensions ``H`` with the structure matrix ``J(H)`` of Eq. (4) in
[1]_, whose column i is ``[u_i; tan(gamma_A,i)]`` (``u_i`` the horizontal unit vector towards
the exit, ``tan(gamma_A,i)`` the catenary's slope at the platform), so that ``J(H) H = W``.

References
----------
.. [1] P. Liu, Y. Qiu, "Cable tension distributions of a cable-driven parallel robot with
   non-negligible cable mass", section 3.2, steps 1-8.
"""

from __future__ import annotations

import numpy as np
import piqp

from ..physics.catenary import cable_state
from ..physics.geometry import cable_geometry
from .feasibility import reach_verdict
from .result import result_from_chord
from .status import DIVERGED, INFEASIBLE_BOUNDS, INFEASIBLE_REACH, NOT_CONVERGED, OK
from .tolerances import FIXED_POINT_TOL, RUNAWAY


def _pose_geometry(robot, pose):
    d = robot.exit_points - pose[None, :]
    span = np.hypot(d[:, 0], d[:, 1])
    rise = d[:, 2]
    return span, rise, d[:, 0] / span, d[:, 1] / span


def _slopes(span, rise, w, H):
    """Catenary slope at the platform, tan(gamma_A), for horizontal tensions H (Eq. 2)."""
    if np.all(w == 0):
        return rise / span
    return cable_state(span, rise, w, H * np.hypot(span, rise) / span).slope_platform


class _FrozenQP:
    """min f(H) s.t. J H = W, T_min <= H sqrt(1 + s^2) <= T_max, with J and s frozen (piqp)."""

    def __init__(self, m, objective):
        self.m = m
        self.objective = objective
        self.solver = None

    def solve(self, J, W, slopes, tmin, tmax):
        m = self.m
        secant = np.sqrt(1.0 + slopes**2)
        if self.objective == "min-variance":
            P = 2.0 / m * (np.eye(m) - np.ones((m, m)) / m)      # variance of H, Eq. (8)
        else:
            P = 2.0 * np.diag(secant**2)                          # sum of T_A^2
        args = dict(P=np.asfortranarray(P), c=np.zeros(m), A=np.asfortranarray(J), b=W,
                    x_l=tmin / secant, x_u=tmax / secant)
        if self.solver is None:
            self.solver = piqp.DenseSolver()
            self.solver.settings.verbose = False
            self.solver.setup(**args)
        else:
            self.solver.update(**args)
        status = self.solver.solve()
        if status == piqp.PIQP_SOLVED:
            return self.solver.result.x.copy(), True
        return None, False


def _straight_reachable(robot, pose, W):
    span, rise, ux, uy = (np.nan_to_num(a) for a in _pose_geometry(robot, pose))
    return reach_verdict(ux, uy, span, rise, W[0], W[1], W[2], np.empty(robot.n_cables)) != 0


def supplied(robot, wrench):
    """``W = (0, 0, m g) - F_ext`` [N] per row of a (K, 6) external wrench: (K, 3)."""
    W = -np.asarray(wrench, float)[:, :3].copy()
    W[:, 2] += robot.platform_mass * robot.gravity
    return W


def solve_liu_qiu(robot, poses, wrench, model, objective, max_iterations):
    """Run the paper's steps 1-8 at each pose; see :func:`explorer.solvers.solve_tensions`.

    Notes
    -----
    Steps 2-5: ``H_0 = J_0^+ W`` with the straight-line slopes ``h/l``, then
    ``H_j = J(H_{j-1})^+ W`` until ``max |H_j - H_{j-1}| < 1e-9 max |H_j|``. An iterate with a
    non-positive or runaway ``H`` (the catenary is then undefined) is ``diverged``. Step 6:
    one QP, Eq. (8), with ``J`` and the slopes frozen at the fixed point, the bounds (7) on
    the platform-end tensions of Eq. (6). The rows report the catenary state of the answer's
    ``H`` and the equilibrium residual ``|J(H) H - W|`` it leaves, which the frozen-J QP does
    not drive to zero.
    """
    N, m = poses.shape[0], robot.n_cables
    w = robot.weight_per_length if model == "catenary" else np.zeros(m)
    W_rows = supplied(robot, wrench)
    H_out = np.full((N, m), np.nan)
    status = np.empty(N, dtype=np.int64)
    iterations = np.zeros(N, dtype=np.int64)
    qp = _FrozenQP(m, objective)
    for p in range(N):
        pose = poses[p]
        W = W_rows[p if len(W_rows) > 1 else 0]
        limit = RUNAWAY * (np.max(np.abs(W)) + np.sum(w * 100.0))
        span = np.hypot(*(robot.exit_points[:, :2] - pose[None, :2]).T)
        if np.any(span == 0) or not _straight_reachable(robot, pose, W):
            status[p] = INFEASIBLE_REACH if np.all(span > 0) else NOT_CONVERGED
            continue
        span, rise, ux, uy = _pose_geometry(robot, pose)
        # step 2: straight-line slopes and H_0 = J_0^+ W
        H = np.linalg.pinv(np.vstack([ux, uy, rise / span])) @ W
        verdict = None
        for j in range(1, max_iterations + 1):
            iterations[p] = j
            if not np.all(np.isfinite(H)) or np.any(H <= 0) or np.max(H) > limit:
                verdict = DIVERGED
                break
            # steps 3-4: slopes from H_{j-1}, then H_j = J(H_{j-1})^+ W
            H_new = np.linalg.pinv(np.vstack([ux, uy, _slopes(span, rise, w, H)])) @ W
            # step 5
            if np.max(np.abs(H_new - H)) < FIXED_POINT_TOL * np.max(np.abs(H_new)):
                H = H_new
                verdict = OK
                break
            H = H_new
        if verdict is None:
            status[p] = NOT_CONVERGED
            continue
        if verdict == DIVERGED:
            status[p] = DIVERGED
            continue
        if not np.all(H > 0):
            status[p] = DIVERGED
            continue
        # step 6: one QP with J frozen at the fixed point
        s = _slopes(span, rise, w, H)
        J = np.vstack([ux, uy, s])
        H_opt, solved = qp.solve(J, W, s, robot.min_tension, robot.max_tension)
        if not solved or not np.all(H_opt > 0):
            status[p] = INFEASIBLE_BOUNDS
            continue
        H_out[p] = H_opt
        status[p] = OK
    span_all, rise_all, _, _ = cable_geometry(robot.exit_points, poses)
    with np.errstate(divide="ignore", invalid="ignore"):
        chord_tension = H_out * np.hypot(span_all, rise_all) / span_all
    return result_from_chord(robot, poses, model, chord_tension, status, iterations, objective,
                             "liu-qiu-2015", check=False, wrench=wrench)


def frozen_qp_loop(robot, poses, objective="min-variance", rounds=50, tol=1e-6):
    """Run the straightforward per-pose loop, for benchmarks.

    From the straight-line solution, repeat: freeze the slopes, solve the QP with piqp's dense
    solver (reused with ``update``), recompute the slopes; stop when ``max |dH| < tol max H``
    or after ``rounds`` rounds. Returns the horizontal tensions (N, m) [N] (NaN where a QP
    failed) and the rounds used per pose.
    """
    N, m = poses.shape[0], robot.n_cables
    w = robot.weight_per_length
    W = robot.wrench
    qp = _FrozenQP(m, objective)
    H_out = np.full((N, m), np.nan)
    used = np.zeros(N, dtype=np.int64)
    for p in range(N):
        span, rise, ux, uy = _pose_geometry(robot, poses[p])
        s = rise / span
        H, solved = qp.solve(np.vstack([ux, uy, s]), W, s, robot.min_tension,
                             robot.max_tension)
        for k in range(rounds):
            if not solved or not np.all(H > 0):
                H = None
                break
            s = _slopes(span, rise, w, H)
            H_new, solved = qp.solve(np.vstack([ux, uy, s]), W, s, robot.min_tension,
                                     robot.max_tension)
            used[p] = k + 1
            if solved and np.max(np.abs(H_new - H)) < tol * np.max(H_new):
                H = H_new
                break
            H = H_new
        if H is not None:
            H_out[p] = H
    return H_out, used
