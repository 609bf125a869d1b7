"""Compiled kernel: the sag-coupled tension distribution for any platform, pose by pose.

The general engine. Each pose gives ``n`` equilibrium rows (3 for a point mass; 6, forces and
moments about the reference point, for a rigid platform) that are all of one form in the
chord tensions ``x`` of the ``m`` cables (see :mod:`explorer.physics.catenary`)::

    G(x) = A x + B V(x) = W

where ``V_i(x_i)`` is cable i's vertical pull on the platform and the ``n x m`` matrices ``A``
(horizontal pulls ``alpha_i x_i u_i`` and their moments) and ``B`` (the moment arms of the
vertical pulls) depend on the pose only. The problem::

    minimise    f(x)                                       (objective)
    subject to  G(x) = W                                   (n rows)
                lo_i <= x_i <= hi_i                        (T_min <= smallest tension,
                                                            largest tension <= T_max)

Cables may be elastic (Irvine's catenary, :func:`explorer.physics.elastic.elastic_kernel`).

Path per pose: Newton on the KKT conditions from the "hefty cable" straight-line solution
(Gouttefarde et al., ICRA 2012); where bounds are violated, an active-set Newton from the
clipped answer; where that fails, phase one (box-constrained least squares on ``G(x) - W`` by
an interior point method) finds an equilibrium inside the bounds or, when the least residual
stays positive, gives the multipliers ``lam = W - G(x)`` of a weak-duality proof of
infeasibility (:func:`_certificate`), checked exactly; from a phase-one point a barrier method
and an active-set polish find the optimum. ``min-max`` starts from the min-variance answer
and runs a barrier method on its epigraph form (minimise ``t`` subject to every cable's
largest tension ``<= t``); should that fail, a bracket on ``t`` with phase one as the
feasibility oracle (:func:`_min_max`) stands in.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..physics.elastic import elastic_kernel
from ._intervals import cable_interval, lower_end
from ._point_mass import _dual_certificate, _lin_solve, reach_verdict
from .status import INFEASIBLE_BOUNDS, INFEASIBLE_REACH, NOT_CONVERGED, OK

MIN_VARIANCE = 0
MIN_NORM = 1
MID_RANGE = 2
MIN_MAX = 3

EQ_TOL = 1e-10       # equilibrium: max |G - W| <= EQ_TOL * max |W|
ACCEPT_STEP = 1e-5   # Newton step relative to x below which the residual is checked
BOUND_TOL = 1e-9     # a bound is met when violated by less than BOUND_TOL * T_max [N]
MINMAX_RTOL = 1e-6   # min-max: relative width of the final bracket on the largest tension

S_H, S_V, S_TA, S_TB, S_TLOW, S_L, S_ZLOW, S_DV, S_D2V, S_ALPHA, S_LS, S_DL0 = range(12)
N_STATE = 12


@numba.njit(cache=True, error_model="numpy")
def _evaluate(l, h, w, ea, x, st):
    """Evaluate every cable at ``x``; rows of ``st`` as named by the S_* indices."""
    for i in range(l.shape[0]):
        r = elastic_kernel(l[i], h[i], w[i], ea[i], x[i])
        st[S_H, i] = r[0]
        st[S_V, i] = r[1]
        st[S_TA, i] = r[3]
        st[S_TB, i] = r[4]
        st[S_TLOW, i] = r[5]
        st[S_L, i] = r[6]
        st[S_ZLOW, i] = r[7]
        st[S_DV, i] = r[8]
        st[S_D2V, i] = r[9]
        st[S_ALPHA, i] = r[10]
        st[S_LS, i] = r[11]
        st[S_DL0, i] = r[12]


@numba.njit(cache=True, error_model="numpy")
def _residual(x, st, A, B, W, c):
    """Fill ``c = A x + B V - W``; return max |c|."""
    n, m = A.shape
    worst = 0.0
    for k in range(n):
        s = -W[k]
        for i in range(m):
            s += A[k, i] * x[i] + B[k, i] * st[S_V, i]
        c[k] = s
        worst = max(worst, abs(s))
    return worst


@numba.njit(cache=True, error_model="numpy")
def _residual_l1(x, st, A, B, W, c):
    """Fill ``c = A x + B V - W``; return sum |c|."""
    _residual(x, st, A, B, W, c)
    s = 0.0
    for k in range(c.shape[0]):
        s += abs(c[k])
    return s


@numba.njit(cache=True, error_model="numpy")
def _jacobian(st, A, B, J):
    n, m = A.shape
    for k in range(n):
        for i in range(m):
            J[k, i] = A[k, i] + B[k, i] * st[S_DV, i]


@numba.njit(cache=True, error_model="numpy")
def _objective(x, st, objective, mid):
    m = x.shape[0]
    f = 0.0
    if objective == MIN_VARIANCE:
        hbar = 0.0
        for i in range(m):
            hbar += st[S_H, i]
        hbar /= m
        for i in range(m):
            f += (st[S_H, i] - hbar) ** 2
        return f / m
    if objective == MIN_NORM:
        for i in range(m):
            f += st[S_H, i] ** 2 + st[S_V, i] ** 2
        return f
    for i in range(m):
        f += (x[i] - mid[i]) ** 2
    return f


@numba.njit(cache=True, error_model="numpy")
def _hessian(x, st, objective, mid, nu, B, grad, Hm):
    """Gradient and (convexified) Hessian of the Lagrangian ``f + nu . G`` in x.

    The constraint curvature ``(B^T nu)_i d2V_i`` (and min-norm's ``2 V_i d2V_i``) is kept
    only where it is positive, so that the Newton step is a descent step; that changes the
    path, never the KKT point the iteration converges to.
    """
    n, m = B.shape
    for i in range(m):
        for j in range(m):
            Hm[i, j] = 0.0
    for i in range(m):
        nub = 0.0
        for k in range(n):
            nub += nu[k] * B[k, i]
        curv = nub * st[S_D2V, i]
        if objective == MIN_NORM:
            curv += 2.0 * st[S_V, i] * st[S_D2V, i]
        Hm[i, i] = max(curv, 0.0)
    if objective == MIN_VARIANCE:
        hbar = 0.0
        for i in range(m):
            hbar += st[S_H, i]
        hbar /= m
        for i in range(m):
            a = st[S_ALPHA, i]
            grad[i] = 2.0 / m * a * (st[S_H, i] - hbar)
            for j in range(m):
                Hm[i, j] -= 2.0 / (m * m) * a * st[S_ALPHA, j]
            Hm[i, i] += 2.0 / m * a * a
    elif objective == MIN_NORM:
        for i in range(m):
            a = st[S_ALPHA, i]
            grad[i] = 2.0 * a * st[S_H, i] + 2.0 * st[S_V, i] * st[S_DV, i]
            Hm[i, i] += 2.0 * a * a + 2.0 * st[S_DV, i] * st[S_DV, i]
    else:
        for i in range(m):
            grad[i] = 2.0 * (x[i] - mid[i])
            Hm[i, i] += 2.0


@numba.njit(cache=True, error_model="numpy")
def _newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, bounded, max_iter, ws):
    """Newton-KKT iterations from ``x`` (updated in place); returns (converged, iterations).

    ``bounded``: a primal active set keeps ``x`` in [lo, hi] (``active[i]`` -1/+1 at a
    bound, released when its multiplier has the wrong sign). Unbounded, steps keep x > 0.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, _ = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    _evaluate(l, h, w, ea, x, st)
    for it in range(max_iter):
        _residual(x, st, A, B, W, c)
        _jacobian(st, A, B, J)
        _hessian(x, st, objective, mid, nu, B, grad, Hm)
        nf = 0
        for i in range(m):
            if active[i] == 0:
                free[nf] = i
                nf += 1
            d[i] = 0.0
            if active[i] < 0:
                d[i] = lo[i] - x[i]
            elif active[i] > 0:
                d[i] = hi[i] - x[i]
        if nf < n:
            return False, it
        size = nf + n
        for a in range(size):
            for b in range(size):
                K[a, b] = 0.0
        for a in range(nf):
            i = free[a]
            s = -grad[i]
            for j in range(m):
                if active[j] != 0:
                    s -= Hm[i, j] * d[j]
            r[a] = s
            for b in range(nf):
                K[a, b] = Hm[i, free[b]]
            for k in range(n):
                K[a, nf + k] = J[k, i]
                K[nf + k, a] = J[k, i]
        for k in range(n):
            s = -c[k]
            for j in range(m):
                if active[j] != 0:
                    s -= J[k, j] * d[j]
            r[nf + k] = s
        if not _lin_solve(K, r, size):
            return False, it
        for a in range(nf):
            d[free[a]] = r[a]
        for k in range(n):
            nu[k] = r[nf + k]
        # multipliers of the active bounds: dL/dx_i must not point into the box
        worst = 0.0
        worst_i = -1
        if bounded:
            for i in range(m):
                if active[i] != 0:
                    g = grad[i]
                    for j in range(m):
                        g += Hm[i, j] * d[j]
                    for k in range(n):
                        g += nu[k] * J[k, i]
                    viol = g * active[i]
                    if viol > worst:
                        worst = viol
                        worst_i = i
        t = 1.0
        block = -1
        block_side = 0
        for a in range(nf):
            i = free[a]
            if bounded:
                if x[i] + d[i] < lo[i]:
                    ti = (lo[i] - x[i]) / d[i]
                    if ti < t:
                        t, block, block_side = ti, i, -1
                elif x[i] + d[i] > hi[i]:
                    ti = (hi[i] - x[i]) / d[i]
                    if ti < t:
                        t, block, block_side = ti, i, 1
            elif x[i] + d[i] < 0.1 * x[i]:
                ti = 0.9 * x[i] / (-d[i])
                if ti < t:
                    t = ti
        t = max(t, 0.0)
        dmax = 0.0
        xmax = 0.0
        for i in range(m):
            step = d[i] if active[i] != 0 else t * d[i]
            x[i] += step
            if active[i] < 0:
                x[i] = lo[i]
            elif active[i] > 0:
                x[i] = hi[i]
            dmax = max(dmax, abs(step))
            xmax = max(xmax, abs(x[i]))
        if block >= 0:
            active[block] = block_side
            x[block] = lo[block] if block_side < 0 else hi[block]
        _evaluate(l, h, w, ea, x, st)
        if block >= 0:
            continue
        if dmax <= ACCEPT_STEP * xmax:
            if _residual(x, st, A, B, W, c) <= EQ_TOL * scale:
                if worst_i >= 0 and worst > 1e-9 * (1.0 + abs(grad[worst_i])):
                    active[worst_i] = 0
                    continue
                return True, it + 1
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def _barrier_merit(x, st, objective, mid, lo, hi, mu, rho, A, B, W, c):
    f = _objective(x, st, objective, mid)
    for i in range(x.shape[0]):
        f -= mu * (math.log(x[i] - lo[i]) + math.log(hi[i] - x[i]))
    return f + rho * _residual_l1(x, st, A, B, W, c)


@numba.njit(cache=True, error_model="numpy")
def _barrier(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, max_iter, ws):
    """Primal barrier method with an l1-merit line search inside the box [lo, hi].

    As in :func:`explorer.solvers._point_mass._barrier`, for n rows: minimises
    ``f - mu sum(log(x - lo) + log(hi - x))`` subject to ``G(x) = W`` for a falling ``mu``.
    ``x`` must start strictly inside. Returns (converged, iterations).
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    fscale = (scale / m) ** 2
    mu = 1e-2 * fscale
    mu_floor = 1e-9 * fscale
    rho = 0.0
    size = m + n
    _evaluate(l, h, w, ea, x, st)
    for k in range(n):
        nu[k] = 0.0
    best_c = np.inf
    last_c = np.inf
    for it in range(max_iter):
        cmax = _residual(x, st, A, B, W, c)
        _jacobian(st, A, B, J)
        _hessian(x, st, objective, mid, nu, B, grad, Hm)
        for a in range(size):
            for b in range(size):
                K[a, b] = 0.0
        for i in range(m):
            sl = x[i] - lo[i]
            su = hi[i] - x[i]
            bar_g = -mu / sl + mu / su
            for j in range(m):
                K[i, j] = Hm[i, j]
            K[i, i] += mu / (sl * sl) + mu / (su * su)
            for k in range(n):
                K[i, m + k] = J[k, i]
                K[m + k, i] = J[k, i]
            grad[i] += bar_g
            r[i] = -grad[i]
        cnorm = 0.0
        for k in range(n):
            r[m + k] = -c[k]
            cnorm += abs(c[k])
        if not _lin_solve(K, r, size):
            return False, it
        dmax = 0.0
        xmax = 0.0
        slope = 0.0
        for i in range(m):
            d[i] = r[i]
            dmax = max(dmax, abs(d[i]))
            xmax = max(xmax, abs(x[i]))
            slope += grad[i] * d[i]
        numax = 0.0
        for k in range(n):
            numax = max(numax, abs(r[m + k]))
        if rho < 1.1 * numax:
            rho = 2.0 * numax
        t = 1.0
        for i in range(m):
            if d[i] < 0.0:
                t = min(t, 0.99 * (x[i] - lo[i]) / (-d[i]))
            elif d[i] > 0.0:
                t = min(t, 0.99 * (hi[i] - x[i]) / d[i])
        phi0 = _barrier_merit(x, st, objective, mid, lo, hi, mu, rho, A, B, W, c)
        dphi = slope - rho * cnorm
        accepted = False
        for _ in range(40):
            for i in range(m):
                x_trial[i] = x[i] + t * d[i]
                if not (lo[i] < x_trial[i] < hi[i]):
                    x_trial[i] = x[i] + 0.5 * ((lo[i] if d[i] < 0.0 else hi[i]) - x[i])
            _evaluate(l, h, w, ea, x_trial, st)
            phi = _barrier_merit(x_trial, st, objective, mid, lo, hi, mu, rho, A, B, W, c)
            if phi <= phi0 + 1e-4 * t * min(dphi, 0.0) or t * dmax <= 1e-15 * xmax:
                accepted = True
                break
            t *= 0.5
        for i in range(m):
            x[i] = x_trial[i]
        for k in range(n):
            nu[k] = r[m + k]
        cmax = _residual(x, st, A, B, W, c)
        feasible = cmax <= EQ_TOL * scale
        if not accepted and not feasible:
            return False, it + 1
        best_c = min(best_c, cmax)
        if it % 200 == 199:
            if not feasible and best_c > 0.5 * last_c:
                return False, it + 1
            last_c = best_c
        inner_done = (t == 1.0 and accepted and dmax <= 1e-3 * xmax
                      and cmax <= 1e-6 * scale)
        if (feasible and (t * dmax <= 1e-6 * xmax or not accepted)) or \
                (inner_done and mu > mu_floor):
            if mu <= mu_floor:
                return True, it + 1
            mu = max(0.1 * mu, mu_floor)
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def _phase_one(x, l, h, w, ea, A, B, W, lo, hi, max_iter, ws):
    """Least residual of equilibrium in the box: minimise ``|G(x) - W|^2 / 2`` over [lo, hi].

    An interior point method (log barrier, Gauss-Newton Hessian ``J^T J`` plus the positive
    part of the residual's curvature, Armijo line search, ``mu`` falling to 1e-14 of the
    scale). When the least residual is (near) zero, Newton steps on the equations alone
    (minimum-norm, on the cables away from their bounds) then make it exact. Returns
    (feasible, iterations); on return ``c`` holds ``G(x) - W`` at ``x``.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    # barrier weight relative to |W|^2, smaller when the start is nearly in equilibrium
    mu_floor = 1e-14 * scale * scale / m
    _evaluate(l, h, w, ea, x, st)
    cmax = _residual(x, st, A, B, W, c)
    mu = max(min(1e-4 * scale * scale, 1e-2 * cmax * cmax) / m, 100.0 * mu_floor)
    its = 0
    for it in range(max_iter):
        its = it + 1
        if cmax <= 1e-3 * scale or mu <= mu_floor:
            # close enough: finish with exact Newton on the equations (below)
            if cmax <= 1e-3 * scale:
                break
        _jacobian(st, A, B, J)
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
            curv *= st[S_D2V, i]
            for j in range(m):
                s = 0.0
                for k in range(n):
                    s += J[k, i] * J[k, j]
                K[i, j] = s
            K[i, i] += max(curv, 0.0) + mu / (sl * sl) + mu / (su * su) + 1e-14 * K[i, i]
            r[i] = -grad[i]
        if not _lin_solve(K, r, m):
            break
        t = 1.0
        slope = 0.0
        for i in range(m):
            d[i] = r[i]
            slope += grad[i] * d[i]
            if d[i] < 0.0:
                t = min(t, 0.99 * (x[i] - lo[i]) / (-d[i]))
            elif d[i] > 0.0:
                t = min(t, 0.99 * (hi[i] - x[i]) / d[i])
        accepted = False
        for _ in range(40):
            for i in range(m):
                x_trial[i] = x[i] + t * d[i]
                if not (lo[i] < x_trial[i] < hi[i]):
                    x_trial[i] = x[i] + 0.5 * ((lo[i] if d[i] < 0.0 else hi[i]) - x[i])
            _evaluate(l, h, w, ea, x_trial, st)
            ctrial = _residual(x_trial, st, A, B, W, c)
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
            _evaluate(l, h, w, ea, x, st)
            cmax = _residual(x, st, A, B, W, c)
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
    if cmax > 1e-3 * scale:
        return False, its
    feasible, more = _project(x, l, h, w, ea, A, B, W, lo, hi, ws)
    return feasible, its + more


@numba.njit(cache=True, error_model="numpy")
def _project(x, l, h, w, ea, A, B, W, lo, hi, ws):
    """Take Newton steps on the equations alone from ``x`` in [lo, hi].

    (Minimum-norm, on the
    cables away from their bounds, each step kept halfway from the bounds). Returns
    (equilibrium within EQ_TOL reached, iterations); on return ``c`` holds ``G(x) - W``.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    _evaluate(l, h, w, ea, x, st)
    cmax = _residual(x, st, A, B, W, c)
    its = 0
    for it in range(30):
        its += 1
        if cmax <= EQ_TOL * scale:
            return True, its
        _jacobian(st, A, B, J)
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
        if not _lin_solve(K, r, n):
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
        _evaluate(l, h, w, ea, x, st)
        new = _residual(x, st, A, B, W, c)
        if not (new < cmax) and t < 1.0:
            return new <= EQ_TOL * scale, its
        cmax = new
    return cmax <= EQ_TOL * scale, its


@numba.njit(cache=True, error_model="numpy")
def _dv(l, h, w, ea, x):
    return elastic_kernel(l, h, w, ea, x)[8]


@numba.njit(cache=True, error_model="numpy")
def _max_1d(l, h, w, ea, p, q, a, b):
    """Return an upper bound on max over x in [a, b] of g(x) = p x + q V(x), tight to round-off.

    Uses the checked shape of a cable's vertical pull (tests/test_physics.py): ``V`` is concave
    then convex in x (one inflection; concave only when the exit is below the platform), so
    ``V'`` falls then rises. Golden section on ``V'`` finds the inflection; on the piece where
    g is concave its maximiser is an endpoint or the one root of ``g'``, bracketed by
    bisection, and the concavity bound ``g(y) + |g'(y)| (bracket width)`` covers the rest; on
    the piece where g is convex the maximum is an endpoint.
    """
    ga = p * a + q * elastic_kernel(l, h, w, ea, a)[1]
    if not (b > a):
        return ga
    gb = p * b + q * elastic_kernel(l, h, w, ea, b)[1]
    best = max(ga, gb)
    if q == 0.0:
        return best
    # inflection: argmin of V' over [a, b], golden section on log x
    u0 = math.log(a)
    u1 = math.log(b)
    gr = 0.6180339887498949
    y1 = u1 - gr * (u1 - u0)
    y2 = u0 + gr * (u1 - u0)
    f1 = _dv(l, h, w, ea, math.exp(y1))
    f2 = _dv(l, h, w, ea, math.exp(y2))
    for _ in range(80):
        if u1 - u0 <= 1e-12 * max(1.0, abs(u0)):
            break
        if f1 < f2:
            u1 = y2
            y2 = y1
            f2 = f1
            y1 = u1 - gr * (u1 - u0)
            f1 = _dv(l, h, w, ea, math.exp(y1))
        else:
            u0 = y1
            y1 = y2
            f1 = f2
            y2 = u0 + gr * (u1 - u0)
            f2 = _dv(l, h, w, ea, math.exp(y2))
    xi = math.exp(0.5 * (u0 + u1))
    xi = min(max(xi, a), b)
    best = max(best, p * xi + q * elastic_kernel(l, h, w, ea, xi)[1])
    # g concave where q V'' < 0: below the inflection for q > 0, above it for q < 0
    lo_, hi_ = (a, xi) if q > 0.0 else (xi, b)
    if hi_ > lo_:
        gl = p + q * _dv(l, h, w, ea, lo_)
        gh = p + q * _dv(l, h, w, ea, hi_)
        if gl > 0.0 > gh:
            for _ in range(200):
                mid = 0.5 * (lo_ + hi_)
                gm = p + q * _dv(l, h, w, ea, mid)
                if gm > 0.0:
                    lo_ = mid
                else:
                    hi_ = mid
                if hi_ - lo_ <= 1e-15 * hi_:
                    break
            for y in (lo_, hi_):
                gy = p * y + q * elastic_kernel(l, h, w, ea, y)[1]
                slope = abs(p + q * _dv(l, h, w, ea, y))
                best = max(best, gy + slope * (hi_ - lo_))
    return best


@numba.njit(cache=True, error_model="numpy")
def _certificate(l, h, w, ea, A, B, W, lo, hi, lam):
    """Return True when ``lam`` proves that no x in [lo, hi] satisfies ``G(x) = W``.

    Weak duality: ``lam . G(x) <= sum_i max_{[lo_i, hi_i]} (lam.A_i x + lam.B_i V_i(x))``
    for every x in the box, so a right-hand side below ``lam . W`` (by more than round-off)
    leaves no equilibrium in the box.
    """
    n, m = A.shape
    lw = 0.0
    lnorm = 0.0
    for k in range(n):
        lw += lam[k] * W[k]
        lnorm += abs(lam[k]) * (abs(W[k]) + 1.0)
    total = 0.0
    size = 0.0
    for i in range(m):
        p = 0.0
        q = 0.0
        for k in range(n):
            p += lam[k] * A[k, i]
            q += lam[k] * B[k, i]
        v = _max_1d(l[i], h[i], w[i], ea[i], p, q, lo[i], hi[i])
        total += v
        size += abs(v)
    return total < lw - 1e-9 * (lnorm + size)


@numba.njit(cache=True, error_model="numpy")
def _bounds_met(x, st, tmin, tmax):
    for i in range(x.shape[0]):
        tol = BOUND_TOL * tmax[i]
        t_up = max(st[S_TA, i], st[S_TB, i])
        if st[S_TLOW, i] < tmin[i] - tol or t_up > tmax[i] + tol or not (x[i] > 0.0):
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def rotation(roll, pitch, yaw, R):
    """Fill R = Rz(yaw) Ry(pitch) Rx(roll): the body frame's axes in the world frame.

    Roll about the world x axis first, then pitch about world y, then yaw about world z
    (extrinsic x-y-z, the same as intrinsic z-y'-x'': the aerospace / ROS REP 103 convention).
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


@numba.njit(cache=True, error_model="numpy")
def pose_rows(pose, exits, attach, com, weight, wrench, rigid, l, h, chord, arm, A, B, W, R):
    """Geometry and equilibrium rows of one pose. Returns False if an attachment is on its exit.

    ``pose`` (6,) [m, rad]; ``attach`` (m, 3) body-frame attachment points [m]; ``com`` (3,)
    body-frame centre of mass [m]; ``weight`` = m g [N]; ``wrench`` (6,) the external wrench
    [N, N m] (world frame, at the reference point). Point mass (``rigid`` False): 3 force rows.
    Rigid: 3 force rows and 3 moment rows about the reference point ``p``:
    ``sum_i (R b_i) x f_i + (R c) x (m g) + M_ext = 0`` (PHYSICS.md section 2).
    """
    m = exits.shape[0]
    rotation(pose[3], pose[4], pose[5], R)
    ok = True
    for i in range(m):
        for k in range(3):
            if rigid:
                arm[i, k] = R[k, 0] * attach[i, 0] + R[k, 1] * attach[i, 1] + R[k, 2] * attach[i, 2]
            else:
                arm[i, k] = 0.0
        dx = exits[i, 0] - pose[0] - arm[i, 0]
        dy = exits[i, 1] - pose[1] - arm[i, 1]
        l[i] = math.sqrt(dx * dx + dy * dy)
        h[i] = exits[i, 2] - pose[2] - arm[i, 2]
        chord[i] = math.sqrt(l[i] * l[i] + h[i] * h[i])
        if chord[i] == 0.0:
            ok = False
        ux = dx / l[i] if l[i] > 0.0 else 0.0
        uy = dy / l[i] if l[i] > 0.0 else 0.0
        alpha = l[i] / chord[i] if chord[i] > 0.0 else 0.0
        A[0, i] = alpha * ux
        A[1, i] = alpha * uy
        A[2, i] = 0.0
        B[0, i] = 0.0
        B[1, i] = 0.0
        B[2, i] = 1.0
        if rigid:
            rx, ry, rz = arm[i, 0], arm[i, 1], arm[i, 2]
            # r x (alpha x ux, alpha x uy, V)
            A[3, i] = -rz * alpha * uy
            A[4, i] = rz * alpha * ux
            A[5, i] = alpha * (rx * uy - ry * ux)
            B[3, i] = ry
            B[4, i] = -rx
            B[5, i] = 0.0
    W[0] = -wrench[0]
    W[1] = -wrench[1]
    W[2] = weight - wrench[2]
    if rigid:
        cx = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]
        cy = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
        # - (R c) x (0, 0, -m g) - M_ext
        W[3] = cy * weight - wrench[3]
        W[4] = -cx * weight - wrench[4]
        W[5] = -wrench[5]
    return ok


@numba.njit(cache=True, error_model="numpy")
def _solve_bounded(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, max_iter, ws, x_keep,
                   feasible_only):
    """Optimum inside [lo, hi] (any point in it with ``feasible_only``).

    Returns (verdict, iterations), verdict OK, INFEASIBLE_BOUNDS (proved) or NOT_CONVERGED;
    ``x`` holds the starting point and leaves with the answer.
    """
    st = ws[0]
    c = ws[1]
    active = ws[9]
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
    ok, its = _newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, True, max_iter, ws)
    total += its
    if ok and _in_box(x, lo, hi):
        return OK, total
    # 2. phase one from inside the box
    for i in range(m):
        span_i = hi[i] - lo[i]
        xi = x_keep[i]
        if not (lo[i] < xi < hi[i]):
            xi = math.sqrt(lo[i] * hi[i]) if lo[i] > 0.0 else 0.5 * (lo[i] + hi[i])
        x[i] = min(max(xi, lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
    feasible, its = _phase_one(x, l, h, w, ea, A, B, W, lo, hi, 40 * max_iter, ws)
    total += its
    if not feasible:
        lam = ws[8]
        for k in range(n):
            lam[k] = -c[k]
        if _certificate(l, h, w, ea, A, B, W, lo, hi, lam):
            return INFEASIBLE_BOUNDS, total
        if n == 3 and _inextensible(ea):
            # a point mass: the specialised kernel's certificate (pairs of cables' slopes)
            ones = np.ones(m)
            if _dual_certificate(l, h, w, ones, A[0], A[1], lo, hi, W, x, np.empty(m),
                                 np.empty(m), np.empty(m), np.empty(m)):
                return INFEASIBLE_BOUNDS, total
        return NOT_CONVERGED, total
    if feasible_only:
        return OK, total
    # 3. barrier from the phase-one point (strictly inside), then the active-set polish
    for i in range(m):
        span_i = hi[i] - lo[i]
        x[i] = min(max(x[i], lo[i] + 1e-9 * span_i), hi[i] - 1e-9 * span_i)
        x_keep[i] = x[i]
    ok, its = _barrier(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, 20 * max_iter, ws)
    total += its
    if not ok:
        for i in range(m):
            x[i] = x_keep[i]
        _evaluate(l, h, w, ea, x, st)
        return NOT_CONVERGED, total
    for i in range(m):
        x_keep[i] = x[i]
        gap = 1e-6 * (hi[i] - lo[i])
        active[i] = 0
        if x[i] - lo[i] < gap:
            active[i] = -1
        elif hi[i] - x[i] < gap:
            active[i] = 1
    polished, its = _newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, True, max_iter,
                            ws)
    total += its
    if not (polished and _in_box(x, lo, hi)):
        for i in range(m):
            x[i] = x_keep[i]
        _evaluate(l, h, w, ea, x, st)
    return OK, total


@numba.njit(cache=True, error_model="numpy")
def _inextensible(ea):
    for i in range(ea.shape[0]):
        if math.isfinite(ea[i]):
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def _in_box(x, lo, hi):
    for i in range(x.shape[0]):
        if not (lo[i] <= x[i] <= hi[i]):
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def _workspace(m, n):
    """Allocate the work arrays of one pose solve, reused across poses.

    (st, c, J, Hm, grad, K, r, d, nu,
    active, free, x_trial).
    """
    return (np.empty((N_STATE, m)), np.empty(n), np.empty((n, m)), np.empty((m, m)),
            np.empty(m), np.empty((m + n, m + n)), np.empty(m + n), np.empty(m),
            np.zeros(n), np.zeros(m, dtype=np.int64), np.empty(m, dtype=np.int64),
            np.empty(m))


@numba.njit(cache=True, error_model="numpy", nogil=True)
def solve_batch(poses, exits, attach, com, weight, wrench, rigid, w, ea, tmin, tmax,
                objective, max_iter, x_out, status_out, iter_out, out, residual_out):
    """Solve every pose of ``poses`` (N, 6) [m, rad]; results go into the ``*_out`` arrays.

    ``w`` (m,) [N/m] is zero for the massless straight model; ``ea`` (m,) [N] is ``inf`` for
    inextensible cables. ``out`` (7, m, N) receives H, V_A, T_A, T_B, L0, the lowest point's
    height and the stretched length; NaN where the status is not ``ok``.
    """
    N = poses.shape[0]
    m = exits.shape[0]
    n = 6 if rigid else 3
    ws = _workspace(m, n)
    st = ws[0]
    c = ws[1]
    nu = ws[8]
    active = ws[9]
    l = np.empty(m)
    h = np.empty(m)
    chord = np.empty(m)
    arm = np.empty((m, 3))
    A = np.empty((n, m))
    B = np.empty((n, m))
    W = np.empty(n)
    W_hefty = np.empty(n)
    R = np.empty((3, 3))
    x = np.empty(m)
    lo = np.empty(m)
    hi = np.empty(m)
    mid = np.empty(m)
    x_keep = np.empty(m)
    x_best = np.empty(m)
    K_t = np.empty((m + 1 + n, m + 1 + n))
    r_t = np.empty(m + 1 + n)
    d_t = np.empty(m)
    ux = np.empty(m)
    uy = np.empty(m)
    angles = np.empty(m)
    zero_w = np.zeros(m)
    inf_ea = np.full(m, np.inf)
    same_tmax = True
    for i in range(m):
        if tmax[i] != tmax[0]:
            same_tmax = False
    for p in range(N):
        for i in range(m):
            x_out[p, i] = np.nan
            for k in range(7):
                out[k, i, p] = np.nan
        residual_out[p] = np.nan
        iter_out[p] = 0
        if not pose_rows(poses[p], exits, attach, com, weight, wrench, rigid, l, h, chord,
                         arm, A, B, W, R):
            status_out[p] = INFEASIBLE_REACH
            continue
        if not rigid:
            for i in range(m):
                ux[i] = A[0, i] * chord[i] / l[i] if l[i] > 0.0 else 0.0
                uy[i] = A[1, i] * chord[i] / l[i] if l[i] > 0.0 else 0.0
            if reach_verdict(ux, uy, l, h, W[0], W[1], W[2], angles) == 0:
                status_out[p] = INFEASIBLE_REACH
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
        _newton(x, l, h, zero_w, inf_ea, A, B, W_hefty, first, mid, lo, hi, False, 1, ws)
        for i in range(m):
            floor = max(tmin[i], w[i] * chord[i], 1e-3 * scale / m)
            if not (x[i] > floor) or not math.isfinite(x[i]):
                x[i] = floor
        ok, total = _newton(x, l, h, w, ea, A, B, W, first, mid, lo, hi, False, max_iter, ws)
        if ok:
            ok = _bounds_met(x, st, tmin, tmax)
        verdict = OK
        tcap = math.inf
        if ok and objective == MIN_MAX and same_tmax:
            # a feasible start: only the lower ends are needed when every cable has the same
            # T_max (then t < T_max bounds every cable's largest tension)
            tcap = tmax[0]
            for i in range(m):
                lo[i] = lower_end(l[i], h[i], w[i], ea[i], tmin[i], tmax[i])
                hi[i] = math.inf
        if not ok or (objective == MIN_MAX and not math.isfinite(tcap)):
            empty = False
            for i in range(m):
                lo[i], hi[i] = cable_interval(l[i], h[i], w[i], ea[i], tmin[i], tmax[i])
                if lo[i] > hi[i]:
                    empty = True
            if empty:
                status_out[p] = INFEASIBLE_BOUNDS
                iter_out[p] = total
                continue
            if not ok:
                verdict, its = _solve_bounded(x, l, h, w, ea, A, B, W, first, mid, lo, hi,
                                              max_iter, ws, x_keep, objective == MIN_MAX)
                total += its
        if verdict == OK and objective == MIN_MAX:
            # from inside the box: the barrier on the epigraph; the bracket if it fails
            for i in range(m):
                x_keep[i] = x[i]
                if math.isfinite(hi[i]):
                    span_i = hi[i] - lo[i]
                    x[i] = min(max(x[i], lo[i] + 1e-6 * span_i), hi[i] - 1e-6 * span_i)
                else:
                    x[i] = max(x[i], lo[i] * (1.0 + 1e-6) + 1e-300)
            done, its = _epigraph(x, l, h, w, ea, A, B, W, lo, hi, tcap, 20 * max_iter, ws,
                                  K_t, r_t, d_t, x_best)
            total += its
            if not done:
                for i in range(m):
                    x[i] = x_keep[i]
                its = _min_max(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, max_iter, ws,
                               x_best)
                total += its
        if verdict == OK and (not ok or objective == MIN_MAX):
            _evaluate(l, h, w, ea, x, st)
            if not _bounds_met(x, st, tmin, tmax):
                verdict = NOT_CONVERGED
        iter_out[p] = total
        if verdict != OK:
            status_out[p] = verdict
            continue
        res = _residual(x, st, A, B, W, c)
        if not (res <= EQ_TOL * scale * 10.0):
            status_out[p] = NOT_CONVERGED
            continue
        status_out[p] = OK
        residual_out[p] = res
        for i in range(m):
            x_out[p, i] = x[i]
            out[0, i, p] = st[S_H, i]
            out[1, i, p] = st[S_V, i]
            out[2, i, p] = st[S_TA, i]
            out[3, i, p] = st[S_TB, i]
            out[4, i, p] = st[S_L, i]
            out[5, i, p] = st[S_ZLOW, i] + poses[p, 2] + arm[i, 2]
            out[6, i, p] = st[S_LS, i]


@numba.njit(cache=True, error_model="numpy")
def _upper(st, i, h, w):
    """Largest tension along cable i [N] and its first and second derivatives in x_i.

    The upper end's: the exit's when it is above the platform, else the platform end's.
    The first derivative is exact (``T_B = T_A + w h`` for inextensible cables; for elastic
    ones ``T_B' = (alpha H + V_B V_B') / T_B`` with ``V_B = V_A + w L0``); the second is
    the inextensible platform-end tension's, used only as curvature.
    """
    H = st[S_H, i]
    V = st[S_V, i]
    a = st[S_ALPHA, i]
    dv = st[S_DV, i]
    ta = st[S_TA, i]
    dta = (a * H + V * dv) / ta
    d2ta = max((a * a + dv * dv + V * st[S_D2V, i] - dta * dta) / ta, 0.0)
    if h <= 0.0:
        return ta, dta, d2ta
    tb = st[S_TB, i]
    dl0 = st[S_DL0, i]
    if math.isnan(dl0):
        return tb, dta, d2ta
    vb = V + w * st[S_L, i]
    return tb, (a * H + vb * (dv + w * dl0)) / tb, d2ta


@numba.njit(cache=True, error_model="numpy")
def _epigraph_merit(x, t, st, h, w, lo, hi, tcap, mu, rho, A, B, W, c):
    """Return the barrier merit of min-max.

    ``t - mu sum(log(t - U_i) + log(x - lo) + log(hi - x)) - mu log(tcap - t) + rho |c|_1``,
    terms with an infinite bound left out; ``inf`` outside the barrier's domain.
    """
    m = x.shape[0]
    f = t
    if math.isfinite(tcap):
        if not (t < tcap):
            return np.inf
        f -= mu * math.log(tcap - t)
    for i in range(m):
        u = _upper(st, i, h[i], w[i])[0]
        if not (t - u > 0.0) or not (lo[i] < x[i] < hi[i]):
            return np.inf
        f -= mu * (math.log(t - u) + math.log(x[i] - lo[i]))
        if math.isfinite(hi[i]):
            f -= mu * math.log(hi[i] - x[i])
    return f + rho * _residual_l1(x, st, A, B, W, c)


@numba.njit(cache=True, error_model="numpy")
def _epigraph(x, l, h, w, ea, A, B, W, lo, hi, tcap, max_iter, ws, K, r, d, x_trial):
    """Solve min-max by a barrier method on its epigraph form, in (x, t).

    The problem::

        minimise t  subject to  G(x) = W,  U_i(x_i) <= t,  lo_i < x_i < hi_i

    (``U_i`` the largest tension along cable i; ``t < tcap`` too when ``tcap`` is finite,
    and an infinite ``hi_i`` is no bound). Newton-KKT steps on
    ``t - mu sum(log(t - U_i) + log(x_i - lo_i) + log(hi_i - x_i))`` with an l1-merit line
    search, ``mu`` falling from 1e-3 of the tensions to 1e-11 of them; the answer is then
    within ``3 m mu`` (about 3e-10 relative) of a KKT point. ``x`` must start inside the box;
    ``K`` is (m + 1 + n) square. Returns (converged, iterations).
    """
    st, c, J, Hm, grad, _, _, _, nu, _, _, _ = ws
    n, m = A.shape
    size = m + 1 + n
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    _evaluate(l, h, w, ea, x, st)
    t = 0.0
    for i in range(m):
        t = max(t, _upper(st, i, h[i], w[i])[0])
    t_start = t * (1.0 + 1e-3)
    t = min(t_start, 0.5 * (t + tcap)) if math.isfinite(tcap) else t_start
    mu = 1e-3 * t / m
    mu_floor = 1e-11 * t / m
    rho = 0.0
    for k in range(n):
        nu[k] = 0.0
    for it in range(max_iter):
        cmax = _residual(x, st, A, B, W, c)
        _jacobian(st, A, B, J)
        for a in range(size):
            r[a] = 0.0
            for b in range(size):
                K[a, b] = 0.0
        gt = 1.0
        if math.isfinite(tcap):
            gt += mu / (tcap - t)
            K[m, m] += mu / ((tcap - t) * (tcap - t))
        for i in range(m):
            nub = 0.0
            for k in range(n):
                nub += nu[k] * B[k, i]
            u, du, d2u = _upper(st, i, h[i], w[i])
            su = t - u
            sl = x[i] - lo[i]
            gx = mu * du / su - mu / sl
            K[i, i] = (mu * du * du / (su * su) + mu * d2u / su + mu / (sl * sl)
                       + max(nub * st[S_D2V, i], 0.0))
            if math.isfinite(hi[i]):
                sh = hi[i] - x[i]
                gx += mu / sh
                K[i, i] += mu / (sh * sh)
            K[i, m] = -mu * du / (su * su)
            K[m, i] = K[i, m]
            K[m, m] += mu / (su * su)
            gt -= mu / su
            for k in range(n):
                K[i, m + 1 + k] = J[k, i]
                K[m + 1 + k, i] = J[k, i]
            grad[i] = gx
            r[i] = -gx
        r[m] = -gt
        cnorm = 0.0
        for k in range(n):
            r[m + 1 + k] = -c[k]
            cnorm += abs(c[k])
        if not _lin_solve(K, r, size):
            return False, it
        slope = gt * r[m]
        dmax = abs(r[m])
        for i in range(m):
            d[i] = r[i]
            slope += grad[i] * d[i]
            dmax = max(dmax, abs(d[i]))
        dtt = r[m]
        numax = 0.0
        for k in range(n):
            numax = max(numax, abs(r[m + 1 + k]))
        if rho < 1.1 * numax:
            rho = 2.0 * numax
        step = 1.0
        for i in range(m):
            if d[i] < 0.0:
                step = min(step, 0.99 * (x[i] - lo[i]) / (-d[i]))
            elif d[i] > 0.0 and math.isfinite(hi[i]):
                step = min(step, 0.99 * (hi[i] - x[i]) / d[i])
        if dtt > 0.0 and math.isfinite(tcap):
            step = min(step, 0.99 * (tcap - t) / dtt)
        phi0 = _epigraph_merit(x, t, st, h, w, lo, hi, tcap, mu, rho, A, B, W, c)
        dphi = slope - rho * cnorm
        accepted = False
        for _ in range(50):
            for i in range(m):
                x_trial[i] = x[i] + step * d[i]
            _evaluate(l, h, w, ea, x_trial, st)
            phi = _epigraph_merit(x_trial, t + step * dtt, st, h, w, lo, hi, tcap, mu, rho, A,
                                  B, W, c)
            if phi <= phi0 + 1e-4 * step * min(dphi, 0.0):
                accepted = True
                break
            step *= 0.5
        if not accepted:
            _evaluate(l, h, w, ea, x, st)
            return False, it + 1
        for i in range(m):
            x[i] = x_trial[i]
        t += step * dtt
        for k in range(n):
            nu[k] = r[m + 1 + k]
        cmax = _residual(x, st, A, B, W, c)
        small = step * dmax <= 1e-9 * t
        if (step == 1.0 and dmax <= 1e-4 * t and cmax <= 1e-6 * scale) or small:
            if mu <= mu_floor:
                if cmax <= EQ_TOL * scale:
                    return True, it + 1
            else:
                mu = max(0.1 * mu, mu_floor)
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def _largest(st):
    t = 0.0
    for i in range(st.shape[1]):
        t = max(t, st[S_TA, i], st[S_TB, i])
    return t


@numba.njit(cache=True, error_model="numpy")
def _min_max(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, max_iter, ws, x_best):
    """Smallest largest tension: a bracket on ``t`` with phase one as the feasibility oracle.

    ``x`` enters feasible (within [tmin, tmax]) and its largest tension is the first upper
    end of the bracket; the lower end starts at the larger of max(T_min) and ``W_z / m`` (the
    cables' vertical pulls sum to ``W_z`` and none exceeds its largest tension). Each step
    tries a ``t``: the secant estimate of where phase one's least residual (linear in ``t``
    below the optimum) reaches zero, else the bracket's middle; a feasible answer lowers the
    upper end to its own largest tension, an infeasible one raises the lower end. Stops
    when the bracket is narrower than MINMAX_RTOL of its upper end; ``x`` leaves as the
    feasible point of the upper end. Returns the iterations used.
    """
    st = ws[0]
    c = ws[1]
    n, m = A.shape
    _evaluate(l, h, w, ea, x, st)
    t_hi = _largest(st)
    for i in range(m):
        x_best[i] = x[i]
    t_lo = 0.0
    for i in range(m):
        t_lo = max(t_lo, tmin[i])
    t_lo = max(t_lo, W[2] / m)
    total = 0
    # the last two infeasible tries (t, least residual)
    t1 = -1.0
    r1 = 0.0
    t2 = -1.0
    r2 = 0.0
    for _ in range(200):
        tol = MINMAX_RTOL * t_hi
        if t_hi - t_lo <= tol:
            break
        t = 0.5 * (t_lo + t_hi)
        if t1 >= 0.0 and t2 > t1 and r1 > r2 > 0.0:
            est = t2 + r2 * (t2 - t1) / (r1 - r2)
            if t_lo < est < t_hi:
                t = est
        t = min(max(t, t_lo + 0.3 * tol), t_hi - 0.3 * tol)
        empty = False
        for i in range(m):
            lo[i], hi[i] = cable_interval(l[i], h[i], w[i], ea[i], tmin[i], min(t, tmax[i]))
            if lo[i] > hi[i]:
                empty = True
        if empty:
            t_lo = t
            continue
        for i in range(m):
            span_i = hi[i] - lo[i]
            x[i] = min(max(x_best[i], lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
        feasible, its = _phase_one(x, l, h, w, ea, A, B, W, lo, hi, 40 * max_iter, ws)
        total += its
        if not feasible:
            lam = ws[8]
            for k in range(n):
                lam[k] = -c[k]
            if not _certificate(l, h, w, ea, A, B, W, lo, hi, lam):
                # not proved: phase one again, from the middle of the box
                for i in range(m):
                    x[i] = 0.5 * (lo[i] + hi[i])
                feasible, its = _phase_one(x, l, h, w, ea, A, B, W, lo, hi, 40 * max_iter,
                                           ws)
                total += its
        if feasible:
            _evaluate(l, h, w, ea, x, st)
            if _bounds_met(x, st, tmin, tmax):
                t_new = _largest(st)
                if t_new < t_hi:
                    t_hi = t_new
                    for i in range(m):
                        x_best[i] = x[i]
                    continue
        # infeasible (proved or not): the answer lies above t
        res = 0.0
        for k in range(n):
            res += c[k] * c[k]
        res = math.sqrt(res)
        if t > t2:
            t1, r1 = t2, r2
            t2, r2 = t, res
        t_lo = t
    for i in range(m):
        x[i] = x_best[i]
    _evaluate(l, h, w, ea, x, st)
    return total
