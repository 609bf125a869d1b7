"""The kernel's clearance steps: each cable's clearance at a state, the tensions that clear.

Compiled helpers of :mod:`explorer.solvers._kernel` over :mod:`explorer.physics.clearance`
(docs/physics.md §9). ``env`` is ``[floor, clearance, attachment radius, cable gap]`` [m]
and ``boxes`` the obstacles, one row each, as :func:`explorer.solvers._kernel._solve_batch`
takes them; ``st`` is the kernel's cable-state work array (:mod:`._work`).
"""

from __future__ import annotations

import math

import numba

from ..physics.clearance import (
    ALL_BOXES,
    BEYOND_X_HI,
    CLEAR,
    MODEL_FAILED,
    OVERHANGING,
    cable_clearance,
    clearance_bound,
    floor_clearance,
    window_empty,
)
from ._work import C_H, C_L0, C_V
from .status import INFEASIBLE_CLEARANCE, NOT_CONVERGED, OK
from .tolerances import CLEARANCE_TOL

__all__ = ["all_clear", "all_clear_of", "clearance_of", "ea_at", "raise_for_clearance",
           "roof_verdict"]


@numba.njit(cache=True, error_model="numpy", inline="always")
def ea_at(ea, i):
    """Cable i's stiffness as a float: ``inf`` when ``ea`` is None (inextensible)."""
    if ea is None:
        return math.inf
    return ea[i]


@numba.njit(cache=True, error_model="numpy")
def clearance_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, i, selection):
    """Cable i's signed clearance [m] at the state in ``st`` (physics.clearance)."""
    return cable_clearance(pose[0] + arm[i, 0], pose[1] + arm[i, 1], pose[2] + arm[i, 2],
                           ux[i], uy[i], l[i], h[i], w[i], ea_at(ea, i), st[C_H, i],
                           st[C_V, i], st[C_L0, i], env[0], env[2], boxes, selection)


@numba.njit(cache=True, error_model="numpy")
def all_clear(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, clear, selection):
    """Fill ``clear`` (m,) with every cable's clearance [m]; True when all clear ``selection``.

    ``selection`` 1: the floor and the obstacles standing on it (whose clearance is a lower
    bound on the tensions); 2: the overhanging ones; to CLEARANCE_TOL. The clearance from
    everything is the smallest of the two, so only a cable that does not clear everything is
    measured again.
    """
    if boxes.shape[0] == 0:
        # the floor alone: the scalar function, whose pass costs about a fifth less here
        # than the general one's with its array of boxes (alternating runs, camera robot)
        for i in range(l.shape[0]):
            clear[i] = floor_clearance(pose[2] + arm[i, 2], l[i], h[i], w[i], ea_at(ea, i),
                                       st[C_H, i], st[C_V, i], st[C_L0, i], env[0], env[2])
    else:
        for i in range(l.shape[0]):
            clear[i] = clearance_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, i,
                                    ALL_BOXES)
    return all_clear_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, clear, selection)


@numba.njit(cache=True, error_model="numpy")
def all_clear_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, clear, selection):
    """:func:`all_clear` on the clearances already in ``clear``, which it does not change."""
    c = env[1] - CLEARANCE_TOL
    for i in range(l.shape[0]):
        if clear[i] < c and clearance_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, i,
                                         selection) < c:
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def raise_for_clearance(pose, arm, ux, uy, l, h, w, ea, env, boxes, lo, hi, raised, known):
    """Raise each cable's lower end ``lo`` to its smallest clearing chord tension.

    That is the smallest tension that clears the floor and the obstacles standing on it
    (monotone in the tension: docs/physics.md §9). ``known[i] > 0`` is a chord tension known
    to clear cable i (the free answer, where it cleared): the root lies below it.

    Returns the 1-based cable that no tension within its interval clears (proved: its chord
    is too close, or it needs more than its upper end), 0 when every cable can clear, and
    minus the cable whose elastic state could not be computed (no verdict).
    """
    for i in range(l.shape[0]):
        raised[i] = 0.0
        top = hi[i]
        if known[i] > 0.0:
            if known[i] <= lo[i]:
                continue                 # lo is above a tension that clears: it clears
            top = min(top, known[i])
        x, code = clearance_bound(pose[0] + arm[i, 0], pose[1] + arm[i, 1],
                                  pose[2] + arm[i, 2], ux[i], uy[i], l[i], h[i], w[i],
                                  ea_at(ea, i), env[0], env[1], env[2], boxes, lo[i], top)
        if code == MODEL_FAILED:
            return -(i + 1)
        if code == BEYOND_X_HI and top < hi[i]:
            x, code = top, CLEAR         # round-off at the known clearing tension
        if code != CLEAR:
            return i + 1
        if x > lo[i]:
            lo[i] = x
            raised[i] = 1.0
    return 0


@numba.njit(cache=True, error_model="numpy")
def roof_verdict(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, lo, hi):
    """Check the overhanging obstacles on the answer in ``st``.

    Returns (status, 1-based cable): OK when every cable clears them; INFEASIBLE_CLEARANCE
    when a cable that does not is proved unable to clear one at any tension of its interval
    [lo, hi] (:func:`~explorer.physics.clearance.window_empty`); NOT_CONVERGED otherwise
    (a window may exist that the objective's optimum did not use).
    """
    c = env[1]
    for i in range(l.shape[0]):
        if clearance_of(pose, arm, ux, uy, l, h, w, ea, st, env, boxes, i,
                        OVERHANGING) >= c - CLEARANCE_TOL:
            continue
        for k in range(boxes.shape[0]):
            if boxes[k, 2] <= env[0]:
                continue
            if window_empty(pose[0] + arm[i, 0], pose[1] + arm[i, 1], pose[2] + arm[i, 2],
                            ux[i], uy[i], l[i], h[i], w[i], ea_at(ea, i), c, env[2],
                            boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3], boxes[k, 4],
                            boxes[k, 5], lo[i], hi[i]):
                return INFEASIBLE_CLEARANCE, i + 1
        return NOT_CONVERGED, 0
    return OK, 0
