"""The compiled kernel: the sag-coupled tension distribution of any robot, pose by pose.

Each pose gives ``n`` equilibrium rows (3 for a point mass; 6, forces and moments about the
reference point, for a rigid platform) of one form in the chord tensions ``x`` of the ``m``
cables (:func:`explorer.physics.geometry.pose_rows`, docs/physics.md §4)::

    G(x) = A x + B V(x) = W

and the problem (docs/physics.md §5)::

    minimise    f(x)                  (the objective)
    subject to  G(x) = W              (n rows)
                lo_i <= x_i <= hi_i   (T_min <= smallest tension, largest tension <= T_max)

Cables may be inextensible or elastic (:func:`explorer.physics.elastic.elastic_kernel`), or
massless (``w = 0``: the straight model). Path per pose:

1. reach (:func:`~explorer.solvers.feasibility.reach_verdict`, point mass);
2. Newton on the KKT conditions from the "hefty cable" straight-line solution (each cable
   also lifts half its own weight; Gouttefarde et al., ICRA 2012): the answer when no bound
   is violated (:func:`~explorer.solvers._newton.newton`);
3. otherwise the per-cable intervals of ``x`` (an empty one proves infeasibility) and a
   bounded solve, by one of two strategies:

   - *interior* (point mass, inextensible cables, min-variance or min-norm): the pairwise
     dual certificate first (exact and cheap when only the vertical row is nonlinear), then
     the barrier method from an interior point and an active-set polish;
   - *active set* (every other case): active-set Newton from the clipped answer; where that
     fails, phase one, whose least residual either gives an interior start for the barrier
     and polish or the multipliers of a certificate of infeasibility;

4. ``min-max``: the barrier method on the epigraph form from the min-variance answer
   (:mod:`explorer.solvers._min_max`), the bracket as its fallback.

Compile time: numba compiles a compiled callee once per distinct argument type, and types
three things apart that look alike: a Python int or bool constant (``Literal[int](0)``, one
specialisation per value: call sites pass ``np.int64(...)`` or a numpy-integer constant such
as :data:`~explorer.physics.clearance.DOWN_REACHING`), a read-only array (a frozen Robot's:
:func:`_solve_batch` passes writable copies, :func:`_plain`), and the Optional that
``if a is None: return None`` gives an array argument (the helpers that choose by type are
overloads: :func:`~._work.borrowed_or_none`, :func:`~._newton.stiffness`, :func:`_like`,
:func:`_ea_array`). tests/test_specialisations.py checks the first in the source.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np
from numba import types
from numba.extending import overload

from ..physics.clearance import (
    DOWN_REACHING,
    OVERHANGING,
)
from ..physics.geometry import pose_rows
from ..physics.interference import cables_gap, cables_gap_work_size
from . import precompile
from ._clearance_steps import all_clear, all_clear_of, raise_for_clearance, roof_verdict
from ._intervals import cable_interval, lower_end
from ._limits import limit_at_optimum, limit_of_certificate, limit_of_violation
from ._min_max import epigraph, feasible_below, largest_tension, min_max_bracket, proved_below
from ._newton import (
    MID_RANGE,
    MIN_MAX,
    MIN_NORM,
    MIN_VARIANCE,
    barrier,
    bounds_met,
    evaluate,
    in_box,
    inextensible,
    newton,
    residual,
    stiffness,
    straight_start,
)
from ._phase_one import phase_one
from ._work import (
    C_ALPHA,
    C_H,
    C_L,
    C_L0,
    C_T_A,
    C_T_B,
    C_V,
    C_Z_LOW,
    allocate,
    borrowed,
    borrowed_or_none,
    work,
)
from .feasibility import (
    certificate,
    pairwise_certificate,
    reach_verdict,
    split_certificate,
)
from .status import (
    INFEASIBLE_BOUNDS,
    INFEASIBLE_CLEARANCE,
    INFEASIBLE_INTERFERENCE,
    INFEASIBLE_REACH,
    LIMIT_CABLE_GAP,
    LIMIT_CLEARANCE,
    LIMIT_MAX_TENSION,
    LIMIT_NONE,
    LIMIT_REACH,
    NOT_CONVERGED,
    OK,
)
from .tolerances import (
    BARRIER_FACTOR,
    CLEARANCE_TOL,
    EQ_TOL,
    FINAL_RESIDUAL_FACTOR,
    MINMAX_CHECK,
    PHASE_ONE_FACTOR,
    POLISH_GAP,
    SPLIT_BOXES,
)

__all__ = ["KernelOutput", "kernel_for", "solve_batch_active_set", "solve_batch_interior",
           "solve_batch_min_max"]

#: What :func:`_solve_batch` writes, per pose (N,) or per pose and cable (N, m): the status
#: code, iterations used, the equilibrium residual [N], the limit code and its 1-based cable
#: (:mod:`._limits`), the smallest distance between two cables [m] (NaN unless the
#: environment sets ``cable_gap``), and per cable H, V_A, T_A, T_B [N], the unstretched
#: length, the lowest point's height, the stretched length and the clearance [m]. NaN where
#: the status is not ``ok`` (the clearance also without an environment).
KernelOutput = namedtuple("KernelOutput", "status iterations residual limit limit_cable "
                          "cable_gap horizontal vertical tension_platform tension_exit length "
                          "lowest_z stretched_length clearance")

#: Proofs a bounded strategy can end with: none, the determinate equilibrium breaks a bound,
#: a dual certificate (its multipliers in ``lam``).
_NO_PROOF, _DETERMINATE, _CERTIFICATE = 0, 1, 2


def _like(ea, inf_ea):
    """``inf_ea`` where ``ea`` is an array, None where it is None (decided by the type).

    The straight start's stiffness: inextensible, of the same type as ``ea`` so that one
    newton specialisation serves the straight start and the catenary. An overload, for the
    reason given in :func:`~._work.borrowed_or_none`.
    """
    return None if ea is None else inf_ea


@overload(_like, jit_options={"cache": True})
def _like_overload(ea, inf_ea):
    if isinstance(ea, types.NoneType):
        return lambda ea, inf_ea: None
    return lambda ea, inf_ea: borrowed(inf_ea)


def _ea_array(ea, inf_ea):
    """``ea``, or the all-``inf`` array where it is None (inextensible).

    An overload in compiled code, for the reason given in :func:`~._work.borrowed_or_none`.
    """
    return inf_ea if ea is None else ea


@overload(_ea_array, jit_options={"cache": True})
def _ea_array_overload(ea, inf_ea):
    if isinstance(ea, types.NoneType):
        return lambda ea, inf_ea: inf_ea
    return lambda ea, inf_ea: ea


@numba.njit(cache=True, error_model="numpy", inline="always")
def _polish_start(x, lo, hi, active, x_keep):
    """Keep the barrier's answer in ``x_keep`` and mark the bounds the polish starts on.

    Bounds within POLISH_GAP of the box width are taken as active. The polish itself is the
    caller's active-set Newton call (a compiled helper around it would compile newton's
    whole call tree once more).
    """
    for i in range(x.shape[0]):
        x_keep[i] = x[i]
        gap = POLISH_GAP * (hi[i] - lo[i])
        active[i] = 0
        if x[i] - lo[i] < gap:
            active[i] = -1
        elif hi[i] - x[i] < gap:
            active[i] = 1


@numba.njit(cache=True, error_model="numpy", inline="always")
def _solve_interior(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, tmin, tmax, max_iter, ws,
                    x_keep, scratch, reachable, converged_free, feasible_only, lam):
    """Solve within the box by the interior strategy (point mass, inextensible cables).

    ``reachable``: the reach verdict proved the pose reachable for sure; ``converged_free``:
    the free Newton iteration converged; ``scratch[4]``, ``scratch[5]``: the cables'
    horizontal directions. Returns (verdict, iterations, proof). Same arguments as
    :func:`_solve_active_set` (``feasible_only`` is not used: min-max takes that one).
    """
    st = ws.cable
    active = ws.active
    nu = ws.nu
    m = x.shape[0]
    if m == 3:
        # determinate: the free solve found the equilibrium; it is the only one when the
        # exits are above the platform and the pulls span the plane (each V_i rises with its
        # tension along a one-parameter family of the same sign)
        if converged_free and reachable:
            return INFEASIBLE_BOUNDS, 0, _DETERMINATE
        return NOT_CONVERGED, 0, _NO_PROOF
    # the barrier first, the proof of infeasibility only where it fails: a certificate
    # search that finds none (a feasible pose) costs about 0.5 ms, the barrier ~0.05 ms
    hint = scratch[6]
    raised = False
    total = 0
    for i in range(m):
        hint[i] = x[i]
        raised = raised or scratch[7, i] > 0.0
    if raised:
        # the clearance raised a lower bound: first the active-set Newton from the free answer
        # clipped into the box, the raised cables at their new lower ends (a few steps where
        # the barrier takes ~20; its answer is a KKT point, multipliers of the right sign)
        for i in range(m):
            active[i] = 0
            if x[i] <= lo[i]:
                x[i] = lo[i]
                active[i] = -1
            elif x[i] >= hi[i]:
                x[i] = hi[i]
                active[i] = 1
        ok, total = newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, np.bool_(True),
                           max_iter, ws)
        for i in range(m):
            active[i] = 0
        if ok and in_box(x, lo, hi):
            evaluate(l, h, w, ea, x, st)
            if bounds_met(x, st, tmin, tmax):
                return OK, total, _NO_PROOF
        for i in range(m):
            x[i] = hint[i]
        # where it fails the pose is often infeasible, and the barrier would spend its whole
        # budget (~0.4 ms) before the proof: the pairs' quick test (~40 us) first
        evaluate(l, h, w, ea, hint, st)
        if pairwise_certificate(l, h, w, st[C_ALPHA], scratch[4], scratch[5], lo, hi, W, hint,
                                scratch[0], scratch[1], scratch[2], scratch[3], lam, np.int64(0)):
            return INFEASIBLE_BOUNDS, total, _CERTIFICATE
    # start strictly inside the box: near the free answer when it ended inside, else at the
    # box's geometric middle
    inside = in_box(x, lo, hi)
    for i in range(m):
        if not (lo[i] < x[i] < hi[i]):
            inside = False
    for i in range(m):
        span_i = hi[i] - lo[i]
        if not inside:
            x[i] = math.sqrt(lo[i] * hi[i])
        x[i] = min(max(x[i], lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
        active[i] = 0
    for k in range(nu.shape[0]):
        nu[k] = 0.0
    ok, its = barrier(x, l, h, w, ea, A, B, W, objective, mid, lo, hi,
                      BARRIER_FACTOR * max_iter, ws)
    total += its
    if ok:
        # the polish: active-set Newton from the barrier's answer, which is kept if it fails
        _polish_start(x, lo, hi, active, x_keep)
        polished, its = newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, np.bool_(True),
                               max_iter, ws)
        total += its
        evaluate(l, h, w, ea, x, st)
        if not (polished and bounds_met(x, st, tmin, tmax)):
            for i in range(m):
                x[i] = x_keep[i]
            evaluate(l, h, w, ea, x, st)
        ok = bounds_met(x, st, tmin, tmax)
    for i in range(m):
        active[i] = 0
    if ok:
        return OK, total, _NO_PROOF
    evaluate(l, h, w, ea, hint, st)
    if split_certificate(l, h, w, st[C_ALPHA], scratch[4], scratch[5], lo, hi, W, hint,
                         scratch[0], scratch[1], scratch[2], scratch[3], lam, scratch[8:]):
        return INFEASIBLE_BOUNDS, total, _CERTIFICATE
    return NOT_CONVERGED, total, _NO_PROOF


@numba.njit(cache=True, error_model="numpy", inline="always")
def _solve_active_set(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, tmin, tmax, max_iter,
                      ws, x_keep, scratch, reachable, converged_free, feasible_only, lam):
    """Solve within the box by the active-set strategy (any point in it: ``feasible_only``).

    Returns (verdict, iterations, proof), verdict OK, INFEASIBLE_BOUNDS (proved; the
    certificate's multipliers in ``lam`` (n,)) or NOT_CONVERGED; ``x`` holds the starting
    point and leaves with the answer.
    """
    st = ws.cable
    c = ws.c
    active = ws.active
    n, m = A.shape
    total = 0
    # 1. active-set Newton from the clipped point
    for i in range(m):
        active[i] = 0
        if x[i] <= lo[i]:
            x[i] = lo[i]
            active[i] = -1
        elif x[i] >= hi[i]:
            x[i] = hi[i]
            active[i] = 1
        x_keep[i] = x[i]
    ok, its = newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, np.bool_(True), max_iter, ws)
    total += its
    if ok and in_box(x, lo, hi):
        return OK, total, _NO_PROOF
    # 2. phase one from inside the box
    for i in range(m):
        span_i = hi[i] - lo[i]
        xi = x_keep[i]
        if not (lo[i] < xi < hi[i]):
            xi = math.sqrt(lo[i] * hi[i]) if lo[i] > 0.0 else 0.5 * (lo[i] + hi[i])
        x[i] = min(max(xi, lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
    feasible, its = phase_one(x, l, h, w, ea, A, B, W, lo, hi, PHASE_ONE_FACTOR * max_iter, ws)
    total += its
    if not feasible:
        for k in range(n):
            lam[k] = -c[k]
        if certificate(l, h, w, ea, A, B, W, lo, hi, lam):
            return INFEASIBLE_BOUNDS, total, _CERTIFICATE
        if n == 3 and inextensible(ea):
            # a point mass: the pairwise certificate (pairs of cables' slopes)
            ones = scratch[6]
            for i in range(m):
                ones[i] = 1.0
            if split_certificate(l, h, w, ones, A[0], A[1], lo, hi, W, x, scratch[0],
                                 scratch[1], scratch[2], scratch[3], lam, scratch[8:]):
                return INFEASIBLE_BOUNDS, total, _CERTIFICATE
        return NOT_CONVERGED, total, _NO_PROOF
    if feasible_only:
        return OK, total, _NO_PROOF
    # 3. barrier from the phase-one point (strictly inside), then the active-set polish
    for i in range(m):
        span_i = hi[i] - lo[i]
        x[i] = min(max(x[i], lo[i] + 1e-9 * span_i), hi[i] - 1e-9 * span_i)
        x_keep[i] = x[i]
    ok, its = barrier(x, l, h, w, ea, A, B, W, objective, mid, lo, hi,
                      BARRIER_FACTOR * max_iter, ws)
    total += its
    if not ok:
        for i in range(m):
            x[i] = x_keep[i]
        evaluate(l, h, w, ea, x, st)
        return NOT_CONVERGED, total, _NO_PROOF
    _polish_start(x, lo, hi, active, x_keep)
    polished, its = newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, np.bool_(True),
                           max_iter, ws)
    total += its
    if not (polished and in_box(x, lo, hi)):
        for i in range(m):
            x[i] = x_keep[i]
        evaluate(l, h, w, ea, x, st)
    return OK, total, _NO_PROOF


@numba.njit(cache=True, error_model="numpy", inline="always")
def _min_max_refine(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, tcap, max_iter, ws, x_keep,
                    x_best, K_t, r_t, d_t):
    """min-max from a feasible start: the barrier on the epigraph, the bracket if it fails.

    Returns the iterations used; ``x`` leaves with the answer.
    """
    m = x.shape[0]
    for i in range(m):
        x_keep[i] = x[i]
        if math.isfinite(hi[i]):
            span_i = hi[i] - lo[i]
            x[i] = min(max(x[i], lo[i] + 1e-6 * span_i), hi[i] - 1e-6 * span_i)
        else:
            x[i] = max(x[i], lo[i] * (1.0 + 1e-6) + 1e-300)
    done, total = epigraph(x, l, h, w, ea, A, B, W, lo, hi, tcap, BARRIER_FACTOR * max_iter,
                           ws, K_t, r_t, d_t, x_best)
    for i in range(m):          # lo (with any clearing tensions), hi: in r_t, d_t, free now
        r_t[i] = lo[i]
        d_t[i] = hi[i]
    if not done:
        for i in range(m):
            x[i] = x_keep[i]
        return total + min_max_bracket(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, r_t,
                                       max_iter, ws, x_best)
    # a KKT point need not be the least (MINMAX_CHECK): one bracket step below it (first a
    # certificate from the epigraph's multipliers), and the bracket from what that finds
    for i in range(m):
        x_keep[i] = x[i]
    t_check = largest_tension(ws.cable) * (1.0 - MINMAX_CHECK)
    found = 0
    if not proved_below(t_check, x, l, h, w, ea, A, B, W, tmax, r_t, d_t, lo, hi, ws, x_best):
        found, its = feasible_below(t_check, x, x_keep, l, h, w, ea, A, B, W, tmin, tmax, lo,
                                    hi, r_t, max_iter, ws, np.bool_(False))
        total += its
    if found > 0:
        total += min_max_bracket(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, r_t, max_iter,
                                 ws, x_best)
    else:
        for i in range(m):
            x[i] = x_keep[i]          # the caller evaluates the cables at x again
    for i in range(m):
        lo[i] = r_t[i]
        hi[i] = d_t[i]
    return total


def _solve_batch(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                 objective, max_iter, out, interior, min_max, env, boxes):
    """Solve every pose of ``poses`` [m, rad]; results go into ``out`` (KernelOutput).

    ``poses`` is (N, 6) ``x, y, z, roll, pitch, yaw`` for a rigid platform, (N, 3) or wider
    for a point mass (only ``x, y, z`` are read).

    ``attach`` (m, 3) and ``com`` (3,) are the body-frame attachment points and centre of
    mass [m] of a rigid platform (``rigid``); ``weight`` = m g [N]; ``wrench`` (1, 6) or
    (N, 6) the external wrench besides gravity [N, N m], one for every pose or one per pose
    (with the d'Alembert terms of a motion, :mod:`explorer.physics.motion`); ``w`` (m,)
    [N/m] is zero for the massless straight model;
    ``ea`` (m,) [N] is ``inf`` for inextensible cables; ``tmin`` (m,) [N]; ``tmax`` (1, m)
    or (N, m) [N], for every pose or one row per pose (the second stage of a lexicographic
    min-max caps each pose at its own optimum, :mod:`explorer.solvers.tension`);
    ``objective`` a code of :mod:`explorer.solvers._newton`; ``interior`` and ``min_max``
    True or None (see :func:`_solve_poses`). ``env`` is None (no environment: no clearance
    code is compiled in) or ``[floor, clearance, attachment radius, cable gap]`` [m] (the
    cable gap NaN when not checked), with ``boxes``
    (K, 6) the obstacles' ``[min_x, min_y, min_z, max_x, max_y, max_z]`` [m].

    A robot whose cables are all inextensible is solved with ``ea`` None, which leaves the
    elastic cable's code out of the compiled family (:func:`~._newton.stiffness`).

    Plain Python: it allocates the work arrays, which it holds until the compiled pose loop
    (:func:`_solve_poses`) returns. Numba links and optimises the whole call tree again for
    every compiled caller, so a compiled wrapper here would cost its family's compile time
    once more.
    """
    m = exits.shape[0]
    n = 6 if rigid else 3
    size_t = m + 1 + n
    # scratch (8 + the split certificate's stack, m)
    owned = (np.empty((18, m)), np.empty((8 + 2 * SPLIT_BOXES + 2, m)), np.empty((2, n, m)),
             np.empty((3, n)),
             np.empty((m, 3)), np.empty((3, 3)), np.empty((size_t, size_t)),
             np.empty(size_t), np.empty(size_t), np.empty(cables_gap_work_size(m)),
             np.zeros(2, dtype=np.int64))
    # The Schur-complement Newton step (_newton.schur_solve, equal to the full solve to
    # round-off: tests/test_schur.py) serves the point mass with min-variance or min-norm.
    # The other cases keep the full solve's rounding, because their answers are sensitive to
    # round-off: the rigid platform, and mid-range, whose optimum is nearly flat where many
    # bounds are close (on 10^5 poses of random 4-6 cable robots, and on 1 % of the rigid
    # robot's, it reached other points of nearly the same objective). min-max's epigraph
    # barrier has its own Schur step (_min_max.epigraph_step), since only its largest tension
    # is its answer: its distribution may move with round-off (a 1e-14 change of its start
    # moved one pose in 1,000 of a random 5-cable robot by 8e-6), its largest tension did not
    # (to 5e-12 against the full solve on 20,000 camera-robot poses and 5,000 of the 8-cable
    # robot's, inextensible and elastic, with no status changed).
    schur = (not rigid) and (objective == MIN_VARIANCE or objective == MIN_NORM)
    stiff = None if not np.any(np.isfinite(ea)) else ea
    if env is None or boxes is None:
        boxes = np.zeros((0, 6))
    args = (_plain(poses), _plain(exits), _plain(attach), _plain(com), float(weight),
            _plain(wrench), bool(rigid), _plain(w), None if stiff is None else _plain(stiff),
            _plain(tmin), _plain(tmax), int(objective), int(max_iter), out,
            allocate(m, n, schur), owned, interior, None if interior else True, min_max,
            None if env is None else _plain(env), _plain(boxes))
    precompile.before_first_call(_solve_poses, args)      # a first compile, split
    _solve_poses(*args)
    if precompile.helpers:                  # the family is compiled: its helper is done
        precompile.stop_helpers()


def _plain(a):
    """Return ``a`` as a C-contiguous, writable float64 array (copied only where it is not).

    Numba types a read-only array (a frozen Robot's, a broadcast view) apart from a writable
    one, and compiles the whole pose loop once more for it.
    """
    a = np.ascontiguousarray(a, dtype=np.float64)
    return a if a.flags.writeable else a.copy()


@numba.njit(cache=True, inline="always")
def _same(a):
    """Return True when every entry of ``a`` equals the first."""
    for i in range(a.shape[0]):
        if a[i] != a[0]:
            return False
    return True


@numba.njit(cache=True, error_model="numpy", nogil=True)
def _solve_poses(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                 objective, max_iter, out, store, owned, interior, active_set, min_max, env,
                 boxes):
    """Run the pose loop of :func:`_solve_batch` on borrowed views of ``store`` and ``owned``.

    ``interior``, ``active_set`` and ``min_max`` are None or True, and decide at compile time
    which code this specialisation holds: the interior strategy, the active-set one (exactly
    one of the two is True), and the min-max refinement; ``env`` None leaves the clearance
    code out. Numba prunes an ``x is not None``
    branch when ``x`` is None-typed; a run-time bool from Python keeps its branch (only a
    literal argument would let numba prune on its value, and Python cannot pass one).
    """
    N = poses.shape[0]
    m = exits.shape[0]
    n = 6 if rigid else 3
    ws = work(store)
    st = ws.cable
    c = ws.c
    nu = ws.nu
    active = ws.active
    vectors = borrowed(owned[0])
    l, h, chord = vectors[0], vectors[1], vectors[2]
    x, lo, hi, mid = vectors[3], vectors[4], vectors[5], vectors[6]
    x_keep, x_best, ux, uy = vectors[7], vectors[8], vectors[9], vectors[10]
    angles, zero_w, inf_ea, d_t = vectors[11], vectors[12], vectors[13], vectors[14]
    clear = vectors[15]
    known = vectors[16]
    gap_work = borrowed(owned[9])
    pair = borrowed(owned[10])
    scratch = borrowed(owned[1])
    raised = scratch[7]
    for i in range(m):
        zero_w[i] = 0.0
        inf_ea[i] = math.inf
    rows = borrowed(owned[2])
    A, B = rows[0], rows[1]
    W = borrowed(owned[3])[0]
    W_hefty = borrowed(owned[3])[1]
    lam = borrowed(owned[3])[2]
    e_t = borrowed(owned[8])
    arm = borrowed(owned[4])
    R = borrowed(owned[5])
    K_t = borrowed(owned[6])
    r_t = borrowed(owned[7])
    poses = borrowed(poses)
    exits = borrowed(exits)
    attach = borrowed(attach)
    w = borrowed(w)
    straight_ea = _like(ea, inf_ea)
    ea = borrowed_or_none(ea)
    tmin = borrowed(tmin)
    tmax_rows = borrowed(tmax)
    tmax = vectors[17]
    for i in range(m):
        tmax[i] = tmax_rows[0, i]
    same_tmax = _same(tmax)
    per_pose_tmax = tmax_rows.shape[0] > 1
    for i in range(m):
        raised[i] = 0.0
    roofs = False
    if env is not None:
        for k in range(boxes.shape[0]):
            if boxes[k, 2] > env[0]:
                roofs = True
    gap_check = env is not None and math.isfinite(env[3])
    for p in range(N):
        if per_pose_tmax:
            for i in range(m):
                tmax[i] = tmax_rows[p, i]
            same_tmax = _same(tmax)
        out.limit[p] = LIMIT_NONE
        out.limit_cable[p] = 0
        out.cable_gap[p] = np.nan
        for i in range(m):
            out.clearance[p, i] = np.nan
            out.horizontal[p, i] = np.nan
            out.vertical[p, i] = np.nan
            out.tension_platform[p, i] = np.nan
            out.tension_exit[p, i] = np.nan
            out.length[p, i] = np.nan
            out.lowest_z[p, i] = np.nan
            out.stretched_length[p, i] = np.nan
        out.residual[p] = np.nan
        out.iterations[p] = 0
        q = p if wrench.shape[0] > 1 else 0
        if not pose_rows(poses[p], exits, attach, com, weight, wrench[q], rigid, l, h, chord,
                         arm, A, B, W, R):
            out.status[p] = INFEASIBLE_REACH
            out.limit[p] = LIMIT_REACH
            continue
        reach = 2
        if not rigid or env is not None:
            for i in range(m):
                ux[i] = A[0, i] * chord[i] / l[i] if l[i] > 0.0 else 0.0
                uy[i] = A[1, i] * chord[i] / l[i] if l[i] > 0.0 else 0.0
        if not rigid:
            reach = reach_verdict(ux, uy, l, h, W[0], W[1], W[2], angles)
            if reach == 0:
                out.status[p] = INFEASIBLE_REACH
                out.limit[p] = LIMIT_REACH
                continue
        scale = 1e-300
        for k in range(n):
            scale = max(scale, abs(W[k]))
        for i in range(m):
            mid[i] = 0.5 * (tmin[i] + tmax[i])
        # start: the straight-line problem where each cable also lifts half its own weight
        for k in range(n):
            W_hefty[k] = W[k]
            for i in range(m):
                W_hefty[k] += 0.5 * w[i] * chord[i] * B[k, i]
        for i in range(m):
            x[i] = 1.0
            active[i] = 0
        for k in range(n):
            nu[k] = 0.0
        first = objective if objective != MIN_MAX else MIN_VARIANCE
        # the straight problem in closed form for a point mass, min-variance or min-norm.
        # Elsewhere it is right too (tests/test_straight_start.py), but the paths after it
        # are not all smooth in their start: its round-off (1e-14) moved 2 of 1,000 rigid
        # mid-range poses, and on random 6-cable robots flipped 36 of 100,000 mid-range
        # poses and moved 40 min-max largest tensions by up to 16 %; those keep newton's step
        if (rigid or objective == MIN_MAX or first == MID_RANGE
                or not straight_start(x, l, h, chord, A, B, W_hefty, first, mid, ws)):
            newton(x, l, h, zero_w, straight_ea, A, B, W_hefty, first, mid, lo, hi,
                   np.bool_(False), np.int64(1), ws)
        # a cable the straight problem leaves slack or pushing starts taut enough that its
        # sag stays a fraction of its chord (beta <= 1/2), and never below its lower bound;
        # the straight problem's multipliers are the first estimate of the catenary's
        for i in range(m):
            floor = max(tmin[i], w[i] * chord[i], 1e-3 * scale / m)
            if not (x[i] > floor) or not math.isfinite(x[i]):
                x[i] = floor
        ok, total = newton(x, l, h, w, ea, A, B, W, first, mid, lo, hi, np.bool_(False), max_iter,
                           ws)
        converged_free = ok
        if ok:
            ok = bounds_met(x, st, tmin, tmax)
        if env is not None:
            for i in range(m):
                known[i] = 0.0
        if env is not None and ok:
            ok = all_clear(poses[p], arm, ux, uy, l, h, w, ea, st, env, boxes, clear,
                           DOWN_REACHING)
            for i in range(m):
                if clear[i] >= env[1]:
                    known[i] = x[i]
        verdict = OK
        proof = _NO_PROOF
        tcap = math.inf
        if ok and objective == MIN_MAX and same_tmax and env is None:
            # a feasible start: only the lower ends are needed when every cable has the same
            # T_max (then t < T_max bounds every cable's largest tension)
            tcap = tmax[0]
            for i in range(m):
                lo[i] = lower_end(l[i], h[i], w[i], stiffness(ea, i), tmin[i], tmax[i])
                hi[i] = math.inf
        bounded = not ok or objective == MIN_MAX
        if not ok or (objective == MIN_MAX and not math.isfinite(tcap)):
            empty = 0
            for i in range(m):
                lo[i], hi[i] = cable_interval(l[i], h[i], w[i], stiffness(ea, i), tmin[i],
                                              tmax[i])
                if lo[i] > hi[i] and empty == 0:
                    empty = i + 1
            if empty:
                out.status[p] = INFEASIBLE_BOUNDS
                out.limit[p] = LIMIT_MAX_TENSION
                out.limit_cable[p] = empty
                out.iterations[p] = total
                continue
            if env is not None:
                blocked = raise_for_clearance(poses[p], arm, ux, uy, l, h, w, ea, env, boxes,
                                              lo, hi, raised, known)
                if blocked > 0:
                    out.status[p] = INFEASIBLE_CLEARANCE
                    out.limit[p] = LIMIT_CLEARANCE
                    out.limit_cable[p] = blocked
                    out.iterations[p] = total
                    continue
                if blocked < 0:
                    out.status[p] = NOT_CONVERGED
                    out.iterations[p] = total
                    continue
            if not ok:
                for i in range(m):
                    scratch[4, i] = ux[i]
                    scratch[5, i] = uy[i]
                verdict, its = NOT_CONVERGED, 0
                if active_set is not None:
                    verdict, its, proof = _solve_active_set(
                        x, l, h, w, ea, A, B, W, first, mid, lo, hi, tmin, tmax, max_iter, ws,
                        x_keep, scratch, reach == 1, converged_free, objective == MIN_MAX, lam)
                if interior is not None:
                    verdict, its, proof = _solve_interior(
                        x, l, h, w, ea, A, B, W, first, mid, lo, hi, tmin, tmax, max_iter, ws,
                        x_keep, scratch, reach == 1, converged_free, np.bool_(False), lam)
                total += its
        if min_max is not None:
            if verdict == OK and objective == MIN_MAX:
                total += _min_max_refine(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, tcap,
                                         max_iter, ws, x_keep, x_best, K_t, r_t, d_t)
        if verdict == OK and bounded:
            evaluate(l, h, w, ea, x, st)
            if not bounds_met(x, st, tmin, tmax):
                verdict = NOT_CONVERGED
            elif env is not None and not all_clear(poses[p], arm, ux, uy, l, h, w, ea, st, env,
                                                   boxes, clear, DOWN_REACHING):
                verdict = NOT_CONVERGED
        out.iterations[p] = total
        if verdict == INFEASIBLE_BOUNDS:
            if proof == _CERTIFICATE:
                out.limit[p], out.limit_cable[p] = limit_of_certificate(
                    l, h, w, ea, A, B, lam, lo, hi, raised, tmax)
            elif proof == _DETERMINATE:
                out.limit[p], out.limit_cable[p] = limit_of_violation(x, st, lo, raised, tmin,
                                                                      tmax)
        if verdict == OK and roofs and not all_clear_of(poses[p], arm, ux, uy, l, h, w, ea, st,
                                                        env, boxes, clear, OVERHANGING):
            if not bounded:
                # the roofs' windows are searched within each cable's own interval
                for i in range(m):
                    lo[i], hi[i] = cable_interval(l[i], h[i], w[i], stiffness(ea, i), tmin[i],
                                                  tmax[i])
                raise_for_clearance(poses[p], arm, ux, uy, l, h, w, ea, env, boxes, lo, hi,
                                    raised, known)
            verdict, cable = roof_verdict(poses[p], arm, ux, uy, l, h, w, ea, st, env, boxes,
                                          lo, hi)
            if verdict == INFEASIBLE_CLEARANCE:
                out.limit[p] = LIMIT_CLEARANCE
                out.limit_cable[p] = cable
        if verdict == OK and gap_check:
            # a verdict on the distribution found, not a proof about every distribution
            g = cables_gap(poses[p, 0], poses[p, 1], poses[p, 2], arm, ux, uy, l, h, w,
                           _ea_array(ea, inf_ea), st[C_H], st[C_V], st[C_L0], env[3], gap_work,
                           pair)
            out.cable_gap[p] = g
            if g < env[3] - CLEARANCE_TOL:
                verdict = INFEASIBLE_INTERFERENCE
                out.limit[p] = LIMIT_CABLE_GAP
                out.limit_cable[p] = pair[0] + 1
        if verdict != OK:
            out.status[p] = verdict
            continue
        res = residual(x, st, A, B, W, c)
        if not (res <= EQ_TOL * scale * FINAL_RESIDUAL_FACTOR):
            out.status[p] = NOT_CONVERGED
            continue
        out.status[p] = OK
        out.residual[p] = res
        if bounded:
            out.limit[p], out.limit_cable[p] = limit_at_optimum(
                x, st, l, h, w, ea, A, B, first, objective == MIN_MAX, mid, lo, hi, raised,
                tmax, ws, K_t, r_t, e_t)
        for i in range(m):
            out.horizontal[p, i] = st[C_H, i]
            out.vertical[p, i] = st[C_V, i]
            out.tension_platform[p, i] = st[C_T_A, i]
            out.tension_exit[p, i] = st[C_T_B, i]
            out.length[p, i] = st[C_L0, i]
            out.lowest_z[p, i] = st[C_Z_LOW, i] + poses[p, 2] + arm[i, 2]
            out.stretched_length[p, i] = st[C_L, i]
            if env is not None:
                out.clearance[p, i] = clear[i]


# -- the three families, each its own specialisation of _solve_poses (numba compiles only the
# -- code its cases reach; in Python, so that no compiled wrapper links the whole tree again)

def solve_batch_interior(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                         objective, max_iter, out, env=None, boxes=None):
    """:func:`_solve_batch` for a point mass with inextensible cables, min-variance or min-norm.

    The interior strategy; no phase one, no min-max.
    """
    _solve_batch(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                 objective, max_iter, out, True, None, env, boxes)


def solve_batch_active_set(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin,
                           tmax, objective, max_iter, out, env=None, boxes=None):
    """:func:`_solve_batch` for every other case but min-max: the active-set strategy."""
    _solve_batch(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                 objective, max_iter, out, None, None, env, boxes)


def solve_batch_min_max(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                        objective, max_iter, out, env=None, boxes=None):
    """:func:`_solve_batch` for min-max: the active-set strategy, then the epigraph barrier."""
    _solve_batch(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                 objective, max_iter, out, None, True, env, boxes)


def kernel_for(rigid: bool, elastic: bool, objective: int):
    """Return the compiled family that solves a batch of this kind (see the module notes)."""
    if objective == MIN_MAX:
        return solve_batch_min_max
    if not rigid and not elastic and objective in (MIN_VARIANCE, MIN_NORM):
        return solve_batch_interior
    return solve_batch_active_set
