"""Phase one: the least residual of equilibrium within the bounds, and a Newton projection.

Used where the clipped active-set start fails (:mod:`explorer.solvers._kernel`) and by the
min-max bracket as its feasibility oracle. When the least residual stays positive, its
residual vector gives the multipliers of an infeasibility certificate
(:func:`explorer.solvers.feasibility.certificate`).
"""

from __future__ import annotations

import math

import numba

from ._newton import evaluate, jacobian, lin_solve, residual, to_boundary, trial_point
from ._work import C_D2V
from .tolerances import (
    EQ_TOL,
    LINE_SEARCH_HALVINGS,
    PHASE_ONE_HANDOVER,
    PHASE_ONE_MU_FLOOR,
    PROJECTION_ITERATIONS,
)

__all__ = ["phase_one", "project"]


@numba.njit(cache=True, error_model="numpy")
def phase_one(x, l, h, w, ea, A, B, W, lo, hi, max_iter, ws):
    """Least residual of equilibrium in the box: minimise ``|G(x) - W|^2 / 2`` over [lo, hi].

    An interior point method (log barrier, Gauss-Newton Hessian ``J^T J`` plus the positive
    part of the residual's curvature, Armijo line search, ``mu`` falling to 1e-14 of the
    scale). When the least residual is (near) zero, Newton steps on the equations alone
    (minimum-norm, on the cables away from their bounds) then make it exact. Returns
    (feasible, iterations); on return ``c`` holds ``G(x) - W`` at ``x``.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial, _ = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    # barrier weight relative to |W|^2, smaller when the start is nearly in equilibrium
    mu_floor = PHASE_ONE_MU_FLOOR * scale * scale / m
    evaluate(l, h, w, ea, x, st)
    cmax = residual(x, st, A, B, W, c)
    mu = max(min(1e-4 * scale * scale, 1e-2 * cmax * cmax) / m, 100.0 * mu_floor)
    its = 0
    for it in range(max_iter):
        its = it + 1
        if cmax <= PHASE_ONE_HANDOVER * scale or mu <= mu_floor:
            # close enough: finish with exact Newton on the equations (below)
            if cmax <= PHASE_ONE_HANDOVER * scale:
                break
        jacobian(st, A, B, J)
        f0 = 0.0
        for k in range(n):
            f0 += 0.5 * c[k] * c[k]
        for i in range(m):
            f0 -= mu * (math.log(x[i] - lo[i]) + math.log(hi[i] - x[i]))
        for i in range(m):
            g = 0.0
            for k in range(n):
                g += J[k, i] * c[k]
            sl = x[i] - lo[i]
            su = hi[i] - x[i]
            grad[i] = g - mu / sl + mu / su
            curv = 0.0
            for k in range(n):
                curv += c[k] * B[k, i]
            curv *= st[C_D2V, i]
            for j in range(m):
                s = 0.0
                for k in range(n):
                    s += J[k, i] * J[k, j]
                K[i, j] = s
            K[i, i] += max(curv, 0.0) + mu / (sl * sl) + mu / (su * su) + 1e-14 * K[i, i]
            r[i] = -grad[i]
        if not lin_solve(K, r, m):
            break
        slope = 0.0
        for i in range(m):
            d[i] = r[i]
            slope += grad[i] * d[i]
        t = to_boundary(x, d, lo, hi)
        accepted = False
        for _ in range(LINE_SEARCH_HALVINGS):
            trial_point(x, d, t, lo, hi, x_trial)
            evaluate(l, h, w, ea, x_trial, st)
            ctrial = residual(x_trial, st, A, B, W, c)
            f = 0.0
            for k in range(n):
                f += 0.5 * c[k] * c[k]
            for i in range(m):
                f -= mu * (math.log(x_trial[i] - lo[i]) + math.log(hi[i] - x_trial[i]))
            if f <= f0 + 1e-4 * t * min(slope, 0.0):
                accepted = True
                break
            t *= 0.5
        if accepted:
            for i in range(m):
                x[i] = x_trial[i]
            cmax = ctrial
        else:
            evaluate(l, h, w, ea, x, st)
            cmax = residual(x, st, A, B, W, c)
        # the barrier subproblem is solved when the step is small: lower mu
        small = 0.0
        xmax = 0.0
        for i in range(m):
            small = max(small, abs(t * d[i]))
            xmax = max(xmax, abs(x[i]))
        if small <= 1e-8 * xmax or not accepted:
            if mu <= mu_floor:
                break
            mu = max(0.05 * mu, mu_floor)
    if cmax > PHASE_ONE_HANDOVER * scale:
        return False, its
    feasible, more = project(x, l, h, w, ea, A, B, W, lo, hi, ws)
    return feasible, its + more


@numba.njit(cache=True, error_model="numpy")
def project(x, l, h, w, ea, A, B, W, lo, hi, ws):
    """Take Newton steps on the equations alone from ``x`` in [lo, hi].

    (Minimum-norm, on the
    cables away from their bounds, each step kept halfway from the bounds). Returns
    (equilibrium within EQ_TOL reached, iterations); on return ``c`` holds ``G(x) - W``.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial, _ = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    evaluate(l, h, w, ea, x, st)
    cmax = residual(x, st, A, B, W, c)
    its = 0
    for it in range(PROJECTION_ITERATIONS):
        its += 1
        if cmax <= EQ_TOL * scale:
            return True, its
        jacobian(st, A, B, J)
        nf = 0
        for i in range(m):
            span = hi[i] - lo[i]
            if x[i] - lo[i] > 1e-9 * span and hi[i] - x[i] > 1e-9 * span:
                free[nf] = i
                nf += 1
        if nf < n:
            return False, its
        # d = J_f^T (J_f J_f^T)^-1 (-c)
        for a in range(n):
            for b in range(n):
                s = 0.0
                for q in range(nf):
                    s += J[a, free[q]] * J[b, free[q]]
                K[a, b] = s
            r[a] = -c[a]
        if not lin_solve(K, r, n):
            return False, its
        for i in range(m):
            d[i] = 0.0
        for q in range(nf):
            i = free[q]
            s = 0.0
            for k in range(n):
                s += J[k, i] * r[k]
            d[i] = s
        t = 1.0
        for i in range(m):
            if d[i] < 0.0:
                t = min(t, 0.5 * (x[i] - lo[i]) / (-d[i]))
            elif d[i] > 0.0:
                t = min(t, 0.5 * (hi[i] - x[i]) / d[i])
        for i in range(m):
            x[i] += t * d[i]
        evaluate(l, h, w, ea, x, st)
        new = residual(x, st, A, B, W, c)
        if not (new < cmax) and t < 1.0:
            return new <= EQ_TOL * scale, its
        cmax = new
    return cmax <= EQ_TOL * scale, its
