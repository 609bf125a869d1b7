"""Batched tension distribution: the public entry point.

:func:`solve_tensions` takes a :class:`~explorer.physics.Robot` and poses, ``(N, 3)`` positions
for a point mass or ``(N, 6)`` ``x, y, z, roll, pitch, yaw`` [m, rad] for a rigid platform,
and returns a :class:`TensionResult` with one status per pose
(:mod:`explorer.solvers.status`). Methods (``method=``):

``newton-kkt`` (default)
    Equilibrium and optimality solved together (Newton on the KKT conditions of the nonlinear
    problem, exact Hessian, bounds by an active set), compiled with numba; the true optimum.
    Inextensible point-mass robots with ``min-variance`` or ``min-norm`` use the specialised
    3-row kernel (:mod:`._point_mass`); rigid platforms, elastic cables and the
    ``mid-range`` and ``min-max`` objectives use the general kernel (:mod:`._general`).
``liu-qiu-2015``
    The paper's steps 1-8, faithfully: fixed point ``H <- J(H)^+ W`` from the straight-line
    solution, then one QP with ``J`` frozen there (piqp). Its rows carry the equilibrium
    residual that the frozen-J answer leaves; ``diverged`` where the fixed point diverges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..physics.catenary import cable_state
from ..physics.robot import Robot
from . import _general, _point_mass
from .status import NOT_CONVERGED, OK, STATUS_NAMES

__all__ = ["METHODS", "MODELS", "OBJECTIVES", "OBJECTIVE_DESCRIPTIONS", "TensionResult",
           "equilibrium_residual", "method_refusal", "rotation_matrices", "solve_tensions"]

MODELS = ("catenary", "straight")
# name -> general kernel code; the point-mass kernel shares the first two codes
OBJECTIVES = {"min-variance": _general.MIN_VARIANCE, "min-norm": _general.MIN_NORM,
              "mid-range": _general.MID_RANGE, "min-max": _general.MIN_MAX}
OBJECTIVE_DESCRIPTIONS = {
    "min-variance": "variance of the horizontal tensions (Eq. 8 of Liu & Qiu)",
    "min-norm": "sum of the squared platform-end tensions",
    "mid-range": "sum of squared distances of the chord tensions from the middle of "
                 "[T_min, T_max] (Pott's closed form for straight cables)",
    "min-max": "the largest tension along any cable (what sizing needs)",
}

# An 'ok' answer must hold the platform to this fraction of |W| (the 1e-9 m g).
RESIDUAL_LIMIT = 1e-9


@dataclass(frozen=True)
class TensionResult:
    """Per-pose answers of a batched solve; arrays of shape (N,) or (N, m).

    Attributes
    ----------
    poses : ndarray (N, 3) or (N, 6)
        Platform positions [m] (and roll, pitch, yaw [rad] for a rigid platform).
    status : ndarray (N,) int8
        Status codes, see :mod:`explorer.solvers.status`.
    horizontal : ndarray (N, m)
        Horizontal tension H [N].
    vertical : ndarray (N, m)
        Vertical pull of each cable on the platform, up positive [N].
    tension_platform, tension_exit : ndarray (N, m)
        Tension at the platform end and at the exit [N].
    length : ndarray (N, m)
        Unstretched length [m].
    stretched_length : ndarray (N, m)
        Length under load [m] (equal to ``length`` for inextensible cables).
    lowest_z : ndarray (N, m)
        Height of the cable's lowest point [m] (clearance over the floor z = 0).
    residual : ndarray (N,)
        Largest equilibrium residual ``|sum f_i - W|`` over the rows [N; N m for the moment
        rows of a rigid platform].
    iterations : ndarray (N,)
        Newton (or fixed-point) iterations used.
    model, objective, method : str
    """

    poses: np.ndarray
    status: np.ndarray
    horizontal: np.ndarray
    vertical: np.ndarray
    tension_platform: np.ndarray
    tension_exit: np.ndarray
    length: np.ndarray
    lowest_z: np.ndarray
    residual: np.ndarray
    stretched_length: np.ndarray
    iterations: np.ndarray
    model: str
    objective: str
    method: str

    @property
    def feasible(self) -> np.ndarray:
        """``status == ok`` per pose."""
        return self.status == OK

    @property
    def status_names(self) -> np.ndarray:
        """Status names per pose (object array of str)."""
        return np.asarray(STATUS_NAMES, dtype=object)[self.status]

    def counts(self) -> dict[str, int]:
        """Count the poses of each status name."""
        return {name: int(np.sum(self.status == code)) for code, name in enumerate(STATUS_NAMES)}


def _geometry(exits, poses):
    d = exits[None, :, :] - poses[:, None, :]
    span = np.hypot(d[..., 0], d[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = np.where(span > 0, d[..., 0] / np.where(span > 0, span, 1.0), 0.0)
        uy = np.where(span > 0, d[..., 1] / np.where(span > 0, span, 1.0), 0.0)
    return span, d[..., 2], ux, uy


def rotation_matrices(poses) -> np.ndarray:
    """Rotation matrices ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (N, 3, 3) of (N, 6) poses.

    Body-frame vectors map to the world frame as ``R b``: roll about the world x axis first,
    then pitch about world y, then yaw about world z (extrinsic x-y-z; the aerospace and
    ROS REP 103 convention). Three-column poses have R = I.
    """
    from scipy.spatial.transform import Rotation

    poses = np.asarray(poses, float)
    if poses.shape[1] < 6:
        return np.broadcast_to(np.eye(3), (poses.shape[0], 3, 3)).copy()
    return Rotation.from_euler("xyz", poses[:, 3:6]).as_matrix()


def equilibrium_residual(robot: Robot, poses, horizontal, vertical):
    """Largest residual of the platform's equilibrium [N; N m for moments], per pose.

    Computed from the cables' pulls alone, independently of the solvers: forces
    ``sum_i f_i + m g + F_ext`` and, for a rigid platform, moments about the reference point
    ``sum_i (R b_i) x f_i + (R c) x m g + M_ext`` (PHYSICS.md section 2), with
    ``f_i = H_i u_i + V_i e_z``.

    Parameters
    ----------
    robot : Robot
    poses : array_like (N, 3) or (N, 6)
        [m, rad].
    horizontal, vertical : array_like (N, m)
        H and V_A of each cable [N].
    """
    poses = np.asarray(poses, float)
    horizontal = np.asarray(horizontal, float)
    vertical = np.asarray(vertical, float)
    if robot.rigid:
        R = rotation_matrices(poses)
        arms = np.einsum("nij,mj->nmi", R, robot.attachments)
    else:
        arms = np.zeros((poses.shape[0], robot.n_cables, 3))
    d = robot.exit_points[None] - poses[:, None, :3] - arms
    span = np.hypot(d[..., 0], d[..., 1])
    safe = np.where(span > 0, span, 1.0)
    f = np.stack([np.where(span > 0, horizontal * d[..., 0] / safe, 0.0),
                  np.where(span > 0, horizontal * d[..., 1] / safe, 0.0), vertical], axis=-1)
    gravity = np.array([0.0, 0.0, -robot.platform_mass * robot.gravity])
    rows = f.sum(axis=1) + gravity + robot.external_force
    if robot.rigid:
        com = R @ robot.centre_of_mass
        moments = (np.cross(arms, f).sum(axis=1) + np.cross(com, gravity)
                   + robot.external_moment)
        rows = np.concatenate([rows, moments], axis=1)
    return np.max(np.abs(rows), axis=1)


def _weights(robot, model):
    if model == "catenary":
        return robot.weight_per_length.copy()
    return np.zeros(robot.n_cables)


def result_from_chord(robot, poses, model, x, status, iterations, objective, method,
                      check=True):
    """Evaluate the cables at chord tensions ``x`` [N] and pack a TensionResult.

    With ``check``, an ``ok`` row whose residual or bounds fail becomes ``not-converged``.
    """
    span, rise, _, _ = _geometry(robot.exit_points, poses)
    w = np.broadcast_to(_weights(robot, model), span.shape)
    ok = status == OK
    xs = np.where(ok[:, None], x, 1.0)
    st = cable_state(span, rise, w, xs)
    fields = {
        "stretched_length": st.unstretched_length,
        "horizontal": st.horizontal_tension,
        "vertical": st.vertical_platform,
        "tension_platform": st.tension_platform,
        "tension_exit": st.tension_exit,
        "length": st.unstretched_length,
        "lowest_z": st.lowest_z + poses[:, 2:3],
    }
    residual = equilibrium_residual(robot, poses, fields["horizontal"], fields["vertical"])
    status = status.copy()
    if check:
        # the answer must hold: residual within the promise, bounds met
        tol = _point_mass.BOUND_TOL * robot.max_tension
        t_up = np.maximum(st.tension_platform, st.tension_exit)
        good = ((residual <= RESIDUAL_LIMIT * np.max(np.abs(robot.wrench)))
                & np.all(st.tension_lowest >= robot.min_tension - tol, axis=1)
                & np.all(t_up <= robot.max_tension + tol, axis=1))
        status[ok & ~good] = NOT_CONVERGED
        ok = status == OK
    for k in fields:
        fields[k] = np.where(ok[:, None], fields[k], np.nan)
    residual = np.where(ok, residual, np.nan)
    return TensionResult(poses=poses, status=status.astype(np.int8), residual=residual,
                         iterations=iterations, model=model, objective=objective, method=method,
                         **fields)


def _solve_newton(robot, poses, model, objective, max_iterations):
    N, m = poses.shape[0], robot.n_cables
    x = np.empty((N, m))
    status = np.empty(N, dtype=np.int64)
    iterations = np.empty(N, dtype=np.int64)
    nu = np.zeros((N, 3))
    out = np.empty((6, m, N))
    residual = np.empty(N)
    _point_mass.solve_batch(poses, robot.exit_points, _weights(robot, model),
                            robot.min_tension, robot.max_tension, robot.wrench,
                            OBJECTIVES[objective], max_iterations, x, status, iterations, nu,
                            out, residual)
    return _packed(poses, status, out, out[4], residual, iterations, model, objective)


def _packed(poses, status, out, stretched, residual, iterations, model, objective):
    """TensionResult of a kernel's ``out`` rows (H, V_A, T_A, T_B, L0, lowest z; (k, m, N))."""
    return TensionResult(poses=poses, status=status.astype(np.int8), horizontal=out[0].T,
                         vertical=out[1].T, tension_platform=out[2].T, tension_exit=out[3].T,
                         length=out[4].T, lowest_z=out[5].T, stretched_length=stretched.T,
                         residual=residual, iterations=iterations, model=model,
                         objective=objective, method="newton-kkt")


def _solve_general(robot, poses, model, objective, max_iterations):
    N, m = poses.shape[0], robot.n_cables
    full = np.zeros((N, 6))
    full[:, :poses.shape[1]] = poses
    x = np.empty((N, m))
    status = np.empty(N, dtype=np.int64)
    iterations = np.empty(N, dtype=np.int64)
    out = np.empty((7, m, N))
    residual = np.empty(N)
    attach = robot.attachments if robot.rigid else np.zeros((m, 3))
    _general.solve_batch(full, robot.exit_points, np.ascontiguousarray(attach),
                         robot.centre_of_mass, robot.platform_mass * robot.gravity,
                         robot.external_wrench, robot.rigid, _weights(robot, model),
                         robot.cable_stiffness, robot.min_tension, robot.max_tension,
                         OBJECTIVES[objective], max_iterations, x, status, iterations, out,
                         residual)
    return _packed(poses, status, out, out[6], residual, iterations, model, objective)


def _solve_engine(robot, poses, model, objective, max_iterations):
    if (robot.rigid or objective not in ("min-variance", "min-norm")
            or (robot.elastic and model == "catenary")):
        return _solve_general(robot, poses, model, objective, max_iterations)
    return _solve_newton(robot, poses, model, objective, max_iterations)


def method_refusal(robot: Robot, objective: str, method: str) -> str | None:
    """Why ``method`` cannot solve this robot with this objective (None when it can).

    The paper's algorithm (``liu-qiu-2015``) takes a point-mass platform, inextensible
    cables and min-variance or min-norm only.
    """
    if method != "newton-kkt" and (robot.rigid or robot.elastic
                                   or objective not in ("min-variance", "min-norm")):
        return (f"method {method} is the paper's algorithm: it takes a point-mass platform, "
                "inextensible cables and min-variance or min-norm")
    return None


def _solve_liu_qiu(robot, poses, model, objective, max_iterations):
    from ._liu_qiu import solve_liu_qiu

    refusal = method_refusal(robot, objective, "liu-qiu-2015")
    if refusal:
        raise ValueError(refusal)

    return solve_liu_qiu(robot, poses, model, objective, max_iterations)


# method name -> (function, default max_iterations)
METHODS = {
    "newton-kkt": (_solve_engine, 50),
    "liu-qiu-2015": (_solve_liu_qiu, 200),
}


def solve_tensions(robot: Robot, poses, *, model: str = "catenary",
                   objective: str = "min-variance", method: str = "newton-kkt",
                   max_iterations: int | None = None) -> TensionResult:
    """Optimal bounded cable tensions at each pose of a batch.

    Parameters
    ----------
    robot : Robot
    poses : array_like (N, 3) or (N, 6)
        Platform positions [m]; for a rigid platform also roll, pitch, yaw [rad]
        (``R = Rz(yaw) Ry(pitch) Rx(roll)``; three columns mean zero orientation). A
        non-finite row gets ``not-converged``.
    model : {'catenary', 'straight'}
        Sagging cables (elastic where the robot gives a stiffness), or massless straight ones.
    objective : {'min-variance', 'min-norm', 'mid-range', 'min-max'}
        See ``OBJECTIVE_DESCRIPTIONS``.
    method : {'newton-kkt', 'liu-qiu-2015'}
        See the module notes.
    max_iterations : int, optional
        Per-pose iteration cap (default per method).

    Returns
    -------
    TensionResult

    References
    ----------
    .. [1] P. Liu, Y. Qiu, "Cable tension distributions of a cable-driven parallel robot with
       non-negligible cable mass".
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    function, default_iterations = METHODS[method]
    if max_iterations is None:
        max_iterations = default_iterations
    if int(max_iterations) < 1:
        raise ValueError(f"max_iterations must be >= 1, got {max_iterations}")
    poses = np.ascontiguousarray(np.asarray(poses, dtype=float))
    columns = (3, 6) if robot.rigid else (3,)
    if poses.ndim != 2 or poses.shape[1] not in columns:
        raise ValueError(f"poses must have shape (N, {' or '.join(map(str, columns))}) for "
                         f"this robot, got {poses.shape}")
    finite = np.all(np.isfinite(poses), axis=1)
    if not np.all(finite):
        safe = np.where(finite[:, None], poses, 0.0)
        res = function(robot, safe, model, objective, int(max_iterations))
        return _mask_rows(res, ~finite, poses)
    return function(robot, poses, model, objective, int(max_iterations))


def _mask_rows(res: TensionResult, bad, poses):
    status = res.status.copy()
    status[bad] = NOT_CONVERGED
    fields = {}
    for k in ("horizontal", "vertical", "tension_platform", "tension_exit", "length",
              "lowest_z", "stretched_length"):
        a = getattr(res, k).copy()
        a[bad] = np.nan
        fields[k] = a
    residual = res.residual.copy()
    residual[bad] = np.nan
    return TensionResult(poses=poses, status=status, residual=residual,
                         iterations=res.iterations, model=res.model, objective=res.objective,
                         method=res.method, **fields)
