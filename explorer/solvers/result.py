"""The result of a batched solve, its columns, and its packing from chord tensions.

:class:`TensionResult` holds one row per pose; :data:`PER_CABLE` names its per-cable columns
(stem, unit, description), the ones ``explorer solve`` writes and
:meth:`TensionResult.to_frame` gives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..physics.catenary import cable_state
from ..physics.clearance import ALL_BOXES, cable_clearance
from ..physics.geometry import cable_geometry, equilibrium_residual
from ..physics.robot import ANGLES
from .status import (
    INFEASIBLE_REACH,
    LIMIT_CLEARANCE,
    LIMIT_NAMES,
    LIMIT_NONE,
    LIMIT_REACH,
    NOT_CONVERGED,
    OK,
    STATUS_NAMES,
)
from .tolerances import BOUND_TOL, CLEARANCE_TOL, RESIDUAL_LIMIT

__all__ = ["PER_CABLE", "TensionResult", "result_from_chord"]

#: per-cable column stem -> (TensionResult attribute, unit, description)
PER_CABLE = {
    "horizontal": ("horizontal", "N", "horizontal tension H"),
    "vertical": ("vertical", "N", "vertical pull on the platform, up positive"),
    "tension_platform": ("tension_platform", "N", "tension at the platform end"),
    "tension_exit": ("tension_exit", "N", "tension at the exit (pulley) end"),
    "length": ("length", "m", "unstretched length"),
    "lowest_z": ("lowest_z", "m", "height of the cable's lowest point"),
    "stretched_length": ("stretched_length", "m", "length under load (elastic cables)"),
    "clearance": ("clearance", "m", "smallest signed distance to the floor and the obstacles "
                  "outside the attachment radius (negative: inside; NaN without environment)"),
}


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
    lowest_z : ndarray (N, m)
        Height of the cable's lowest point [m] (clearance over the floor z = 0).
    residual : ndarray (N,)
        Largest equilibrium residual ``|sum f_i - W|`` over the rows [N; N m for the moment
        rows of a rigid platform].
    stretched_length : ndarray (N, m)
        Length under load [m] (equal to ``length`` for inextensible cables).
    iterations : ndarray (N,)
        Newton (or fixed-point) iterations used.
    limit : ndarray (N,) int8
        Why the pose fails, or the bound that binds most at its optimum: codes of
        :data:`~.status.LIMIT_NAMES` (docs/physics.md §9).
    limit_cable : ndarray (N,) int16
        The limit's cable, 1-based; 0 when no single cable.
    cable_gap : ndarray (N,)
        Smallest distance between two cables' curves [m] (docs/physics.md §9); NaN unless the
        environment sets ``cable_gap``; kept on ``infeasible-interference`` rows (it is why).
    clearance : ndarray (N, m)
        Smallest signed distance of each cable to the floor and the obstacles [m], outside
        the attachment radius at both ends; NaN without an environment (or where the whole
        cable lies within that radius) and where the status is not ``ok``.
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
    limit: np.ndarray = None
    limit_cable: np.ndarray = None
    clearance: np.ndarray = None
    cable_gap: np.ndarray = None

    def __post_init__(self):
        N, m = self.horizontal.shape
        if self.limit is None:
            object.__setattr__(self, "limit", np.zeros(N, dtype=np.int8))
        if self.limit_cable is None:
            object.__setattr__(self, "limit_cable", np.zeros(N, dtype=np.int16))
        if self.clearance is None:
            object.__setattr__(self, "clearance", np.full((N, m), np.nan))
        if self.cable_gap is None:
            object.__setattr__(self, "cable_gap", np.full(N, np.nan))

    @property
    def feasible(self) -> np.ndarray:
        """``status == ok`` per pose."""
        return self.status == OK

    @property
    def status_names(self) -> np.ndarray:
        """Status names per pose (object array of str)."""
        return np.asarray(STATUS_NAMES, dtype=object)[self.status]

    @property
    def limit_names(self) -> np.ndarray:
        """Limit names per pose (object array of str)."""
        return np.asarray(LIMIT_NAMES, dtype=object)[self.limit]

    def counts(self) -> dict[str, int]:
        """Count the poses of each status name."""
        return {name: int(np.sum(self.status == code)) for code, name in enumerate(STATUS_NAMES)}

    def limit_counts(self) -> dict[str, int]:
        """Count the poses of each limit name."""
        return {name: int(np.sum(self.limit == code)) for code, name in enumerate(LIMIT_NAMES)}

    def to_frame(self):
        """Return the result as a pandas DataFrame with the columns of ``explorer solve``.

        ``x, y, z`` [m] (then ``roll, pitch, yaw`` [rad] for a rigid platform), ``status``
        (name), ``feasible``, ``residual`` [N], ``iterations``, ``limit`` (name) and
        ``limit_cable``, ``cable_gap`` [m], then for each cable ``i = 1..m`` the
        :data:`PER_CABLE` columns ``horizontal_i``, ... [N, m].
        """
        import pandas as pd

        columns = {axis: self.poses[:, k] for k, axis in enumerate("xyz")}
        if self.poses.shape[1] == 6:
            columns.update({a: self.poses[:, 3 + k] for k, a in enumerate(ANGLES)})
        columns["status"] = pd.Categorical.from_codes(self.status.astype(np.int8),
                                                      categories=list(STATUS_NAMES))
        columns["feasible"] = self.feasible
        columns["residual"] = self.residual
        columns["iterations"] = self.iterations.astype(np.int32)
        columns["limit"] = pd.Categorical.from_codes(self.limit.astype(np.int8),
                                                     categories=list(LIMIT_NAMES))
        columns["limit_cable"] = self.limit_cable.astype(np.int16)
        columns["cable_gap"] = self.cable_gap
        for stem, (attr, _, _) in PER_CABLE.items():
            values = getattr(self, attr)
            for i in range(values.shape[1]):
                columns[f"{stem}_{i + 1}"] = values[:, i]
        return pd.DataFrame(columns)


def result_from_chord(robot, poses, model, x, status, iterations, objective, method,
                      check=True, wrench=None):
    """Evaluate the cables at chord tensions ``x`` [N] and pack a TensionResult.

    Used by the frozen-structure-matrix methods (inextensible cables, point mass). With
    ``check``, an ``ok`` row whose residual or bounds fail becomes ``not-converged``.
    """
    span, rise, _, _ = cable_geometry(robot.exit_points, poses)
    w = np.broadcast_to(robot.weight_per_length if model == "catenary"
                        else np.zeros(robot.n_cables), span.shape)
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
    residual = equilibrium_residual(robot, poses, fields["horizontal"], fields["vertical"],
                                    wrench)
    status = status.copy()
    if check:
        # the answer must hold: residual within the promise, bounds met
        tol = BOUND_TOL * robot.max_tension
        t_up = np.maximum(st.tension_platform, st.tension_exit)
        scale = robot.wrench if wrench is None else np.concatenate(
            [np.asarray(wrench)[:, :3], [[0.0, 0.0, robot.platform_mass * robot.gravity]]])
        good = ((residual <= RESIDUAL_LIMIT * np.max(np.abs(scale)))
                & np.all(st.tension_lowest >= robot.min_tension - tol, axis=1)
                & np.all(t_up <= robot.max_tension + tol, axis=1))
        status[ok & ~good] = NOT_CONVERGED
        ok = status == OK
    # these methods prove no bound infeasible; reach is the one limit they know
    limit = np.where(status == INFEASIBLE_REACH, LIMIT_REACH, LIMIT_NONE).astype(np.int8)
    limit_cable = np.zeros(poses.shape[0], dtype=np.int16)
    if robot.environment is not None:
        fields["clearance"] = _clearances(robot, poses, span, rise, w, st, ok)
        # the distribution found does not clear (docs/physics.md §9): these methods do not
        # search for one that does, so the pose is not-converged, not proved infeasible
        short = np.where(ok[:, None], fields["clearance"], np.inf) < (
            robot.environment.clearance - CLEARANCE_TOL)
        failed = short.any(axis=1)
        status[failed] = NOT_CONVERGED
        limit[failed] = LIMIT_CLEARANCE
        limit_cable[failed] = np.argmax(short[failed], axis=1) + 1
        ok = status == OK
    for k in fields:
        fields[k] = np.where(ok[:, None], fields[k], np.nan)
    residual = np.where(ok, residual, np.nan)
    return TensionResult(poses=poses, status=status.astype(np.int8), residual=residual,
                         iterations=iterations, model=model, objective=objective, method=method,
                         limit=limit, limit_cable=limit_cable, **fields)


def _clearances(robot, poses, span, rise, w, st, ok):
    """Every cable's clearance [m] (physics.clearance, floor and every box) on ``ok`` rows.

    A point-mass platform (the frozen-structure-matrix methods take no other): every cable
    leaves the pose itself.
    """
    env = robot.environment
    boxes = env.boxes                  # a property that builds the array: once, not per cable
    exits = robot.exit_points
    clear = np.full(span.shape, np.nan)
    for p in np.flatnonzero(ok):
        a = poses[p, :3]
        for i in range(span.shape[1]):
            l = span[p, i]
            ux, uy = ((exits[i, :2] - a[:2]) / l) if l > 0 else (1.0, 0.0)
            clear[p, i] = cable_clearance(
                a[0], a[1], a[2], ux, uy, l, rise[p, i], w[p, i], np.inf,
                st.horizontal_tension[p, i], st.vertical_platform[p, i],
                st.unstretched_length[p, i], env.floor, env.radius, boxes, ALL_BOXES)
    return clear
