"""Solving what a study requires: paths with the platform's motion, poses with a box.

Trajectories are solved with the platform's motion; workspace poses for every acceleration
of a required box.

One module for every pass that solves them (the study's chunks and trajectories, the sizing
pass), so that all solve the same samples and cases with the same dynamics.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..physics.motion import Motion, effective_wrench
from ..solvers import solve_tensions
from ..storage.layout import CASES

__all__ = ["CASES", "case_accelerations", "solve_path", "solve_required"]



def case_accelerations(box) -> np.ndarray:
    """Return the platform accelerations of :data:`CASES` (9, 3) [m/s^2] for ``box``."""
    box = np.asarray(box, float)
    corners = [[1.0 if c == "+" else -1.0 for c in name[::2]] for name in CASES[1:]]
    return np.vstack([np.zeros(3), np.asarray(corners) * box[None, :]])


def solve_path(robot, trajectory, *, model, objective, method="newton-kkt"):
    """Solve every sample of ``trajectory`` for ``robot``.

    With ``trajectory.dynamics`` each sample is solved with the platform's inertia (the
    d'Alembert wrench of :func:`explorer.physics.motion.effective_wrench`), otherwise
    quasi-statically. Returns ``(t, motion, result)``: the sample times (samples,) [s] from
    the path's start, the :class:`~explorer.physics.motion.Motion` (the path's kinematics,
    whether or not the solve used it) and the :class:`~explorer.solvers.TensionResult`.
    """
    t, poses, motion = trajectory.sample_motion(robot)
    wrench = effective_wrench(robot, poses, motion) if trajectory.dynamics else None
    result = solve_tensions(robot, poses, model=model, objective=objective, method=method,
                            wrench=wrench)
    return t, motion, result


def solve_required(robot, poses, acceleration=None, *, model, objective,
                   method="newton-kkt"):
    """Solve workspace poses for the static case and, with ``acceleration``, every corner.

    ``acceleration`` (3,) [m/s^2] is the half-width of the box of platform accelerations
    every pose must hold (``workspace.acceleration``); each pose is solved for the 9
    :data:`CASES`, with the d'Alembert wrench ``m (a - g) - F_ext`` of each (no rotation:
    a rigid platform's centre of mass accelerates with its reference point). A pose is ``ok``
    only when all 9 are; its row is the case with the largest upper-end tension, or the
    first case (in :data:`CASES` order) that fails. Returns ``(result, case)``: the
    :class:`~explorer.solvers.TensionResult` of those rows and the case codes (N,) int8,
    indices into :data:`CASES` (all 0 without ``acceleration``).

    For straight cables the corners decide the whole box (the wrenches that bounded tensions
    balance at a pose form a convex set); for sagging cables, and for the worst tension of
    objectives other than min-max, the corners' maximum approximates the box's
    (docs/physics.md §10).
    """
    poses = np.asarray(poses, float)
    kw = dict(model=model, objective=objective, method=method)
    if acceleration is None:
        result = solve_tensions(robot, poses, **kw)
        return result, np.zeros(result.status.shape[0], dtype=np.int8)
    n = poses.shape[0]
    zero = np.zeros((n, 3))
    results = []
    for a in case_accelerations(acceleration):
        motion = Motion(zero, np.broadcast_to(a, (n, 3)), zero, zero)
        results.append(solve_tensions(robot, poses, wrench=effective_wrench(robot, poses,
                                                                             motion), **kw))
    status = np.stack([r.status for r in results])                 # (9, N)
    upper = np.stack([np.max(np.maximum(r.tension_platform, r.tension_exit), axis=1)
                      for r in results])
    failed = status != 0
    case = np.where(failed.any(axis=0), np.argmax(failed, axis=0),
                    np.argmax(np.where(failed, -np.inf, upper), axis=0)).astype(np.int8)
    return pick_rows(results, case), case


def pick_rows(results, index):
    """One TensionResult whose row p is row p of ``results[index[p]]``."""
    rows = np.arange(index.shape[0])
    fields = {}
    for f in dataclasses.fields(results[0]):
        value = getattr(results[0], f.name)
        if isinstance(value, np.ndarray) and f.name != "poses":
            fields[f.name] = np.stack([getattr(r, f.name) for r in results])[index, rows]
        else:
            fields[f.name] = value
    return type(results[0])(**fields)
