"""Why a pose fails, or what binds at its optimum: the ``limit`` of a solved pose.

Codes and names in :mod:`explorer.solvers.status` (``LIMIT_*``); docs/physics.md §9.

- An ``ok`` pose's limit is the bound active at the optimum with the largest multiplier: the
  multipliers of the equilibrium rows are the least-squares solution of stationarity on the
  cables that are not at a bound (:func:`limit_at_optimum`), and an active bound's multiplier
  is what remains of the Lagrangian's gradient on its cable.
- A pose proved infeasible by a dual certificate takes the bound with the largest weight in
  it (:func:`limit_of_certificate`): the outward slope, at the bound, of the cable's term of
  the certificate, the multiplier of that bound in the cable's 1-D maximum.
- A determinate pose (m = n) whose only equilibrium breaks a bound takes the bound it breaks
  most, relative to the cable's ``T_max`` (:func:`limit_of_violation`).

A lower end ``lo_i`` of a cable's interval is the clearance's when the environment raised it
(``raised``), the upper tension bound's when the cable is so slack there that its largest
tension meets ``T_max`` (the left root of the quasi-convex largest tension), else the lower
tension bound's; an upper end is always the upper tension bound's.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..physics.catenary import cable_kernel
from ..physics.elastic import elastic_kernel
from ._min_max import upper_tension
from ._newton import hessian, jacobian, lin_solve
from ._work import C_T_A, C_T_B, C_T_LOW
from .feasibility import cable_term
from .status import LIMIT_CLEARANCE, LIMIT_MAX_TENSION, LIMIT_MIN_TENSION, LIMIT_NONE
from .tolerances import ACTIVE_TOL, MAX_SET_TOL

__all__ = ["limit_at_optimum", "limit_of_certificate", "limit_of_violation", "lower_family"]


@numba.njit(cache=True, error_model="numpy")
def _state(l, h, w, ea, i, x):
    """Return (V_A, dV/dx, largest tension) of cable i at ``x``; ``ea`` None: inextensible."""
    if ea is None:
        s = cable_kernel(l[i], h[i], w[i], x)
        return s.V_A, s.dV, max(s.T_A, s.T_B)
    r = elastic_kernel(l[i], h[i], w[i], ea[i], x)
    return r.V_A, r.dV, max(r.T_A, r.T_B)


@numba.njit(cache=True, error_model="numpy")
def lower_family(l, h, w, ea, i, lo_i, raised_i, tmax_i):
    """Return the bound family of cable i's lower interval end ``lo_i`` (module notes)."""
    if raised_i:
        return LIMIT_CLEARANCE
    if w[i] == 0.0:
        return LIMIT_MIN_TENSION
    _, _, upper = _state(l, h, w, ea, i, lo_i)
    if upper >= tmax_i * (1.0 - 1e-6):
        return LIMIT_MAX_TENSION
    return LIMIT_MIN_TENSION


@numba.njit(cache=True, error_model="numpy")
def limit_at_optimum(x, st, l, h, w, ea, A, B, objective, is_min_max, mid, lo, hi, raised,
                     tmax, ws, K, r, e):
    """(limit code, 1-based cable) of an optimum ``x`` whose cables are evaluated in ``st``.

    ``lo``, ``hi``: the box the answer was solved in; ``objective`` the objective's code
    (its gradient, from :func:`~._newton.hessian`); ``is_min_max``: the objective is the
    largest tension instead (its gradient is that of the cables carrying it, weighted by
    multipliers that sum to one, unknowns of the same least-squares problem). ``K`` (q, q),
    ``r`` and ``e`` (q,) with q >= n + m are work space.
    """
    n, m = A.shape
    active = ws.active
    grad = ws.grad
    J = ws.J
    idx = ws.free
    count = 0
    for i in range(m):
        active[i] = 0
        if x[i] <= lo[i] + ACTIVE_TOL * max(abs(x[i]), abs(lo[i])):
            active[i] = -1
        elif math.isfinite(hi[i]) and x[i] >= hi[i] - ACTIVE_TOL * abs(hi[i]):
            active[i] = 1
        if active[i] != 0:
            count += 1
    if count == 0:
        return LIMIT_NONE, 0
    jacobian(st, A, B, J)
    q = n
    dU = ws.d
    if is_min_max:
        t = 0.0
        for i in range(m):
            t = max(t, st[C_T_A, i], st[C_T_B, i])
        for i in range(m):
            grad[i] = 0.0
            idx[i] = -1
            u, du, _ = upper_tension(st, i, h[i], w[i])
            dU[i] = du
            if u >= t * (1.0 - MAX_SET_TOL):
                idx[i] = q
                q += 1
    else:
        hessian(x, st, objective, mid, ws.nu, B, grad, ws.Hm, np.bool_(True))
        for i in range(m):
            idx[i] = -1
    for a in range(q):
        r[a] = 0.0
        for b in range(q):
            K[a, b] = 0.0
    # normal equations of: sum_k J_ki lam_k - mu_i dU_i = -grad_i on the cables off their
    # bounds, and (min-max) sum mu = 1
    rows = 0
    for i in range(m + 1):
        if i < m:
            if active[i] != 0:
                continue
            for a in range(q):
                e[a] = 0.0
            for k in range(n):
                e[k] = J[k, i]
            if idx[i] >= 0:
                e[idx[i]] = -dU[i]
            rhs = -grad[i]
        else:
            if q == n:
                break
            for a in range(q):
                e[a] = 1.0 if a >= n else 0.0
            rhs = 1.0
        rows += 1
        for a in range(q):
            r[a] += e[a] * rhs
            for b in range(q):
                K[a, b] += e[a] * e[b]
    trace = 0.0
    for a in range(q):
        trace += K[a, a]
    for a in range(q):
        K[a, a] += 1e-12 * trace + 1e-300
    best = -1
    side = 0
    if rows > 0 and lin_solve(K, r, q):
        weight = -1.0
        for i in range(m):
            if active[i] == 0:
                continue
            z = grad[i]
            for k in range(n):
                z += J[k, i] * r[k]
            if idx[i] >= 0:
                z -= r[idx[i]] * dU[i]
            if abs(z) > weight:
                weight = abs(z)
                best = i
                side = active[i]
    else:
        for i in range(m):
            if active[i] != 0:
                best = i
                side = active[i]
                break
    for i in range(m):
        active[i] = 0
    if side > 0:
        return LIMIT_MAX_TENSION, best + 1
    return (lower_family(l, h, w, ea, np.int64(best), lo[best], raised[best], tmax[best]),
            best + 1)


@numba.njit(cache=True, error_model="numpy")
def limit_of_certificate(l, h, w, ea, A, B, lam, lo, hi, raised, tmax):
    """(limit code, 1-based cable) of the certificate of infeasibility with multipliers ``lam``.

    Cable i's term of the certificate is ``g_i(x) = (lam . A_i) x + (lam . B_i) V_i(x)``,
    maximised over [lo_i, hi_i]; the bound at the endpoint with the larger ``g_i``, when its
    slope points out of the box, weighs ``|g_i'|`` there (the multiplier of that bound).
    """
    n, m = A.shape
    best = -1
    best_side = 0
    weight = 0.0
    for i in range(m):
        p, q = cable_term(lam, A, B, i)
        v_lo, dv_lo, _ = _state(l, h, w, ea, i, lo[i])
        g_lo = p * lo[i] + q * v_lo
        s_lo = p + q * dv_lo
        side = -1
        slope = -s_lo
        if math.isfinite(hi[i]):
            v_hi, dv_hi, _ = _state(l, h, w, ea, i, hi[i])
            g_hi = p * hi[i] + q * v_hi
            if g_hi >= g_lo:
                side = 1
                slope = p + q * dv_hi
        if slope > weight:
            weight = slope
            best = i
            best_side = side
    if best < 0:
        return LIMIT_NONE, 0
    if best_side > 0:
        return LIMIT_MAX_TENSION, best + 1
    return (lower_family(l, h, w, ea, np.int64(best), lo[best], raised[best], tmax[best]),
            best + 1)


@numba.njit(cache=True, error_model="numpy")
def limit_of_violation(x, st, lo, raised, tmin, tmax):
    """(limit code, 1-based cable) of the bound that ``x`` breaks most, relative to T_max."""
    best = -1
    code = LIMIT_NONE
    worst = 0.0
    for i in range(x.shape[0]):
        under = (tmin[i] - st[C_T_LOW, i]) / tmax[i]
        over = (max(st[C_T_A, i], st[C_T_B, i]) - tmax[i]) / tmax[i]
        if under > worst:
            worst, best, code = under, i, LIMIT_MIN_TENSION
        if over > worst:
            worst, best, code = over, i, LIMIT_MAX_TENSION
        if raised[i] and x[i] < lo[i]:
            gap = (lo[i] - x[i]) / lo[i]
            if gap > worst:
                worst, best, code = gap, i, LIMIT_CLEARANCE
    return code, best + 1
