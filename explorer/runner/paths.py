"""Solving a trajectory: its samples, the platform's motion along it, and the tensions.

One function for every pass that solves a path (the study's trajectories and the sizing
pass), so that both solve the same samples with the same dynamics.
"""

from __future__ import annotations

from ..physics.motion import effective_wrench
from ..solvers import solve_tensions

__all__ = ["solve_path"]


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
