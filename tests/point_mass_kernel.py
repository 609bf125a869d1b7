"""The retired specialised point-mass kernel, kept as a test oracle (was explorer/solvers).

The problem solved at each pose (docs/physics.md §4-§5), in the chord tensions ``x`` of the
cables (see :mod:`explorer.physics.catenary`)::

    minimise    f(x)                                  (objective)
    subject to  sum_i alpha_i x_i u_i = W_xy           (horizontal equilibrium, linear)
                sum_i V_i(x_i)        = W_z            (vertical equilibrium, sag-coupled)
                T_min <= smallest tension along cable i,  largest tension <= T_max

Both equilibrium and optimality are solved together by Newton's method on the KKT conditions,
with the Hessian of the Lagrangian (``d2V/dx2`` from the catenary; a term of negative
curvature is dropped so that the step is a descent step: that changes the path, never the KKT
point it converges to, and near the optimum the dropped term is ~1e-5 of the kept ones, so the
rate stays effectively quadratic), started from the
"hefty cable" straight-line solution (Gouttefarde et al., ICRA 2012). Cable bounds are
separable: each is turned into an interval ``[lo_i, hi_i]`` of chord tension, and a primal
active-set method keeps the iterates in that box when bounds are active.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from explorer.physics.catenary import cable_kernel
from explorer.solvers._intervals import cable_interval
from explorer.solvers.status import INFEASIBLE_BOUNDS, INFEASIBLE_REACH, NOT_CONVERGED, OK

MIN_VARIANCE = 0
MIN_NORM = 1

# Relative tolerances. Newton converges quadratically: once a step is below ACCEPT_STEP of
# the tensions the error left is of the order of its square, and the iteration stops when the
# equilibrium residual there is below EQ_TOL * |W|, ten times inside the 1e-9 m g promised.
EQ_TOL = 1e-10
ACCEPT_STEP = 1e-5
BOUND_TOL = 1e-9     # a bound is met when violated by less than BOUND_TOL * T_max [N]
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, error_model="numpy")
def _lin_solve(K, rhs, n):
    """Solve K[:n,:n] y = rhs[:n] in place (rhs becomes y); partial pivoting. False if singular."""
    for col in range(n):
        piv = col
        best = abs(K[col, col])
        for r in range(col + 1, n):
            v = abs(K[r, col])
            if v > best:
                best = v
                piv = r
        if best == 0.0 or not math.isfinite(best):
            return False
        if piv != col:
            for j in range(n):
                K[col, j], K[piv, j] = K[piv, j], K[col, j]
            rhs[col], rhs[piv] = rhs[piv], rhs[col]
        inv = 1.0 / K[col, col]
        for r in range(col + 1, n):
            f = K[r, col] * inv
            if f != 0.0:
                for j in range(col, n):
                    K[r, j] -= f * K[col, j]
                rhs[r] -= f * rhs[col]
    for col in range(n - 1, -1, -1):
        s = rhs[col]
        for j in range(col + 1, n):
            s -= K[col, j] * rhs[j]
        rhs[col] = s / K[col, col]
    return True


@numba.njit(cache=True, error_model="numpy")
def reach_verdict(ux, uy, l, h, wx, wy, wz, angles):
    """Classify reachability: 0 unreachable (certain), 1 reachable (certain), 2 undecided.

    Unreachable when no strictly positive horizontal tensions balance ``(wx, wy)`` (the 2-D
    cone test on the cables' horizontal directions), or when every exit lies at or below the
    platform while the platform must be held up. Reachable for sure when the horizontal
    directions positively span the plane, the wrench has no horizontal part and every exit is
    above the platform: scaling the tensions then reaches any upward force.
    """
    m = l.shape[0]
    all_up = True
    any_up = False
    for i in range(m):
        if h[i] <= 0.0:
            all_up = False
        else:
            any_up = True
    if wz > 0.0 and not any_up:
        return 0
    k = 0
    for i in range(m):
        if l[i] > 0.0:
            v = math.atan2(uy[i], ux[i])
            j = k
            while j > 0 and angles[j - 1] > v:       # insertion sort
                angles[j] = angles[j - 1]
                j -= 1
            angles[j] = v
            k += 1
    if k == 0:
        if wx == 0.0 and wy == 0.0:
            return 1 if all_up else 2
        return 0
    a = angles
    gap = a[0] + _TWO_PI - a[k - 1]
    start = a[0]
    for j in range(1, k):
        g = a[j] - a[j - 1]
        if g > gap:
            gap = g
            start = a[j]
    if gap < math.pi:
        if wx == 0.0 and wy == 0.0 and all_up:
            return 1
        return 2
    # the directions lie in a closed half-plane: the cone is [start, start + width]
    if wx == 0.0 and wy == 0.0:
        return 0
    width = _TWO_PI - gap
    rel = math.atan2(wy, wx) - start
    while rel < 0.0:
        rel += _TWO_PI
    while rel >= _TWO_PI:
        rel -= _TWO_PI
    if width == 0.0:
        return 2 if rel == 0.0 else 0
    if 0.0 < rel < width:
        return 2
    return 0


@numba.njit(cache=True, error_model="numpy")
def _evaluate(l, h, w, x, st):
    """Evaluate every cable at ``x``; rows of ``st`` as named by the S_* indices."""
    for i in range(l.shape[0]):
        r = cable_kernel(l[i], h[i], w[i], x[i])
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


S_H, S_V, S_TA, S_TB, S_TLOW, S_L, S_ZLOW, S_DV, S_D2V, S_ALPHA = range(10)
N_STATE = 10


@numba.njit(cache=True, error_model="numpy")
def _residual(x, st, ux, uy, W):
    c0 = -W[0]
    c1 = -W[1]
    c2 = -W[2]
    for i in range(x.shape[0]):
        c0 += st[S_ALPHA, i] * x[i] * ux[i]
        c1 += st[S_ALPHA, i] * x[i] * uy[i]
        c2 += st[S_V, i]
    return c0, c1, c2


@numba.njit(cache=True, error_model="numpy", inline="always")
def _put_constraint_gradient(K, a, n, jx, jy, jz):
    """Put variable a's equilibrium gradients into the KKT matrix.

    (jx, jy, jz) go into row a, columns n..n+2, and symmetrically into column a.
    """
    K[a, n] = jx
    K[a, n + 1] = jy
    K[a, n + 2] = jz
    K[n, a] = jx
    K[n + 1, a] = jy
    K[n + 2, a] = jz


@numba.njit(cache=True, error_model="numpy")
def _newton(x, l, h, w, ux, uy, W, objective, lo, hi, bounded, max_iter, K, r, st, active,
            nu_out, grad, Bd, d, free):
    """Newton-KKT iterations from ``x`` (updated in place). Returns (converged, iterations).

    ``active[i]``: 0 free, -1 at its lower bound, +1 at its upper bound (``bounded`` only).
    On return ``st`` holds the cables evaluated at ``x``. Convergence: a step below
    ``ACCEPT_STEP`` relative (Newton's quadratic rate then leaves an error of its square),
    confirmed by the equilibrium residual at the new point.
    """
    m = x.shape[0]
    scale = max(abs(W[0]), abs(W[1]), abs(W[2]), 1e-300)
    nu_z = nu_out[2]
    alpha = st[S_ALPHA]
    V = st[S_V]
    H = st[S_H]
    dV = st[S_DV]
    d2V = st[S_D2V]
    _evaluate(l, h, w, x, st)
    for it in range(max_iter):
        hbar = 0.0
        for i in range(m):
            hbar += H[i]
        hbar /= m
        c0, c1, c2 = _residual(x, st, ux, uy, W)
        nf = 0
        for i in range(m):
            if active[i] == 0:
                free[nf] = i
                nf += 1
        n = nf + 3
        if nf < 3:
            return False, it
        for a in range(n):
            r[a] = 0.0
            for b in range(n):
                K[a, b] = 0.0
        for i in range(m):
            if active[i] < 0:
                d[i] = lo[i] - x[i]
            elif active[i] > 0:
                d[i] = hi[i] - x[i]
            else:
                d[i] = 0.0
        if objective == MIN_VARIANCE:
            # f = (1/m) sum (H_i - Hbar)^2, H = alpha x: grad = (2/m) alpha (H - Hbar),
            # Hessian = (2/m) diag(alpha) (I - 1 1^T / m) diag(alpha)
            for i in range(m):
                grad[i] = 2.0 / m * alpha[i] * (H[i] - hbar)
            for a in range(nf):
                i = free[a]
                for b in range(nf):
                    j = free[b]
                    v = -2.0 / (m * m) * alpha[i] * alpha[j]
                    if i == j:
                        v += 2.0 / m * alpha[i] * alpha[i] + max(nu_z * d2V[i], 0.0)
                    K[a, b] = v
            sad = 0.0
            for j in range(m):
                if active[j] != 0:
                    sad += alpha[j] * d[j]
            for i in range(m):
                Bd[i] = -2.0 / (m * m) * alpha[i] * sad
                if active[i] != 0:
                    Bd[i] += (2.0 / m * alpha[i] * alpha[i] + max(nu_z * d2V[i], 0.0)) * d[i]
        else:
            # f = sum T_A^2 = sum (H_i^2 + V_i^2)
            for i in range(m):
                grad[i] = 2.0 * alpha[i] * H[i] + 2.0 * V[i] * dV[i]
            for i in range(m):
                Bd[i] = (2.0 * alpha[i] * alpha[i] + 2.0 * dV[i] * dV[i]
                         + max((2.0 * V[i] + nu_z) * d2V[i], 0.0))
            for a in range(nf):
                i = free[a]
                K[a, a] = Bd[i]
            for i in range(m):
                Bd[i] = Bd[i] * d[i] if active[i] != 0 else 0.0
        Jd0 = 0.0
        Jd1 = 0.0
        Jd2 = 0.0
        for i in range(m):
            if active[i] != 0:
                Jd0 += alpha[i] * ux[i] * d[i]
                Jd1 += alpha[i] * uy[i] * d[i]
                Jd2 += dV[i] * d[i]
        for a in range(nf):
            i = free[a]
            _put_constraint_gradient(K, a, nf, alpha[i] * ux[i], alpha[i] * uy[i], dV[i])
            r[a] = -grad[i] - Bd[i]
        r[nf] = -c0 - Jd0
        r[nf + 1] = -c1 - Jd1
        r[nf + 2] = -c2 - Jd2
        if not _lin_solve(K, r, n):
            return False, it
        for a in range(nf):
            d[free[a]] = r[a]
        nu0 = r[nf]
        nu1 = r[nf + 1]
        nu2 = r[nf + 2]
        # multipliers of the active bounds, dL/dx_i, from this iterate's derivatives
        worst = 0.0
        worst_i = -1
        if bounded:
            for i in range(m):
                if active[i] != 0:
                    g = grad[i] + Bd[i] + nu0 * alpha[i] * ux[i] + nu1 * alpha[i] * uy[i] \
                        + nu2 * dV[i]
                    # at a lower bound the objective must not fall inward (g >= 0), at an
                    # upper bound g <= 0
                    viol = g * active[i]
                    if viol > worst:
                        worst = viol
                        worst_i = i
        # step length: stay positive (unbounded) or inside the box (bounded)
        t = 1.0
        block = -1
        block_side = 0
        for a in range(nf):
            i = free[a]
            if bounded:
                if x[i] + d[i] < lo[i]:
                    ti = (lo[i] - x[i]) / d[i]
                    if ti < t:
                        t = ti
                        block = i
                        block_side = -1
                elif x[i] + d[i] > hi[i]:
                    ti = (hi[i] - x[i]) / d[i]
                    if ti < t:
                        t = ti
                        block = i
                        block_side = 1
            elif x[i] + d[i] < 0.1 * x[i]:
                ti = 0.9 * x[i] / (-d[i])
                if ti < t:
                    t = ti
        if t < 0.0:
            t = 0.0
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
        nu_z = nu2
        nu_out[0] = nu0
        nu_out[1] = nu1
        nu_out[2] = nu2
        _evaluate(l, h, w, x, st)
        if block >= 0:
            continue
        if dmax <= ACCEPT_STEP * xmax:
            c0, c1, c2 = _residual(x, st, ux, uy, W)
            if max(abs(c0), abs(c1), abs(c2)) <= EQ_TOL * scale:
                if worst_i >= 0 and worst > 1e-9 * (1.0 + abs(grad[worst_i])):
                    active[worst_i] = 0
                    continue
                return True, it + 1
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def _objective(x, st, objective):
    m = x.shape[0]
    if objective == MIN_VARIANCE:
        hbar = 0.0
        for i in range(m):
            hbar += st[S_H, i]
        hbar /= m
        f = 0.0
        for i in range(m):
            f += (st[S_H, i] - hbar) ** 2
        return f / m
    f = 0.0
    for i in range(m):
        f += st[S_H, i] ** 2 + st[S_V, i] ** 2
    return f


@numba.njit(cache=True, error_model="numpy")
def _merit(x, st, ux, uy, W, objective, lo, hi, mu, rho):
    f = _objective(x, st, objective)
    for i in range(x.shape[0]):
        f -= mu * (math.log(x[i] - lo[i]) + math.log(hi[i] - x[i]))
    c0, c1, c2 = _residual(x, st, ux, uy, W)
    return f + rho * (abs(c0) + abs(c1) + abs(c2))


@numba.njit(cache=True, error_model="numpy")
def _barrier(x, l, h, w, ux, uy, W, objective, lo, hi, max_iter, K, r, st, nu, grad, d,
             x_trial):
    """Primal barrier method with an l1-merit line search, inside the box [lo, hi].

    Minimises ``f(x) - mu sum(log(x - lo) + log(hi - x))`` subject to equilibrium for a falling
    ``mu``, each by Newton-KKT steps kept inside the box (fraction to the boundary 0.99) and
    shortened until the merit ``f + barrier + rho |c|_1`` falls (Armijo). Returns (converged,
    iterations); converged means equilibrium within EQ_TOL and ``mu`` at its floor, the answer
    within ``2 m mu_floor`` of the optimum of the objective. ``x`` must start strictly inside.
    """
    m = x.shape[0]
    scale = max(abs(W[0]), abs(W[1]), abs(W[2]), 1e-300)
    fscale = (scale / m) ** 2
    mu = 1e-2 * fscale
    # the polish step makes the answer exact; going lower would put the barrier's optimum
    # closer to a bound than one ulp of it
    mu_floor = 1e-9 * fscale
    rho = 0.0
    n = m + 3
    _evaluate(l, h, w, x, st)
    alpha = st[S_ALPHA]
    V = st[S_V]
    H = st[S_H]
    dV = st[S_DV]
    d2V = st[S_D2V]
    nu_z = 0.0
    last_c = np.inf
    best_c = np.inf
    for it in range(max_iter):
        c0, c1, c2 = _residual(x, st, ux, uy, W)
        hbar = 0.0
        for i in range(m):
            hbar += H[i]
        hbar /= m
        for a in range(n):
            r[a] = 0.0
            for b in range(n):
                K[a, b] = 0.0
        for i in range(m):
            sl = x[i] - lo[i]
            su = hi[i] - x[i]
            bar_g = -mu / sl + mu / su
            bar_h = mu / (sl * sl) + mu / (su * su)
            if objective == MIN_VARIANCE:
                grad[i] = 2.0 / m * alpha[i] * (H[i] - hbar)
                for j in range(m):
                    K[i, j] = -2.0 / (m * m) * alpha[i] * alpha[j]
                K[i, i] += 2.0 / m * alpha[i] * alpha[i] + max(nu_z * d2V[i], 0.0) + bar_h
            else:
                grad[i] = 2.0 * alpha[i] * H[i] + 2.0 * V[i] * dV[i]
                K[i, i] = (2.0 * alpha[i] * alpha[i] + 2.0 * dV[i] * dV[i]
                           + max((2.0 * V[i] + nu_z) * d2V[i], 0.0) + bar_h)
            _put_constraint_gradient(K, i, m, alpha[i] * ux[i], alpha[i] * uy[i], dV[i])
            r[i] = -grad[i] - bar_g
            grad[i] += bar_g                      # gradient of objective + barrier
        r[m] = -c0
        r[m + 1] = -c1
        r[m + 2] = -c2
        if not _lin_solve(K, r, n):
            return False, it
        dmax = 0.0
        xmax = 0.0
        slope = 0.0
        for i in range(m):
            d[i] = r[i]
            dmax = max(dmax, abs(d[i]))
            xmax = max(xmax, abs(x[i]))
            slope += grad[i] * d[i]
        numax = max(abs(r[m]), abs(r[m + 1]), abs(r[m + 2]))
        cnorm = abs(c0) + abs(c1) + abs(c2)
        if rho < 1.1 * numax:
            rho = 2.0 * numax
        # fraction to the boundary
        t = 1.0
        for i in range(m):
            if d[i] < 0.0:
                t = min(t, 0.99 * (x[i] - lo[i]) / (-d[i]))
            elif d[i] > 0.0:
                t = min(t, 0.99 * (hi[i] - x[i]) / d[i])
        phi0 = _merit(x, st, ux, uy, W, objective, lo, hi, mu, rho)
        dphi = slope - rho * cnorm
        accepted = False
        for _ in range(40):
            for i in range(m):
                x_trial[i] = x[i] + t * d[i]
                if not (lo[i] < x_trial[i] < hi[i]):        # rounding at a bound
                    x_trial[i] = x[i] + 0.5 * ((lo[i] if d[i] < 0.0 else hi[i]) - x[i])
            _evaluate(l, h, w, x_trial, st)
            phi = _merit(x_trial, st, ux, uy, W, objective, lo, hi, mu, rho)
            if phi <= phi0 + 1e-4 * t * min(dphi, 0.0) or t * dmax <= 1e-15 * xmax:
                accepted = True
                break
            t *= 0.5
        for i in range(m):
            x[i] = x_trial[i]
        nu[0] = r[m]
        nu[1] = r[m + 1]
        nu[2] = r[m + 2]
        nu_z = r[m + 2]
        c0, c1, c2 = _residual(x, st, ux, uy, W)
        cmax = max(abs(c0), abs(c1), abs(c2))
        feasible = cmax <= EQ_TOL * scale
        if not accepted and not feasible:
            return False, it + 1
        # stagnation: the best residual has not halved in 200 iterations while infeasible
        if cmax < best_c:
            best_c = cmax
        if it % 200 == 199:
            if not feasible and best_c > 0.5 * last_c:
                return False, it + 1
            last_c = best_c
        # this mu is done when a full, small Newton step was taken (the barrier subproblem is
        # nearly solved), or when a line search stalls at a feasible point (round-off)
        inner_done = (t == 1.0 and accepted and dmax <= 1e-3 * xmax
                      and cmax <= 1e-6 * scale)
        if (feasible and (t * dmax <= 1e-6 * xmax or not accepted)) or \
                (inner_done and mu > mu_floor):
            if mu <= mu_floor:
                return True, it + 1
            mu = max(0.1 * mu, mu_floor)
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def _inflection(l, h, w, lo, hi):
    """Chord tension in [lo, hi] where d2V/dx2 changes sign (hi if it stays negative).

    Checked property of the catenary (tests/test_physics.py): for an exit above the platform
    ``V`` is concave, then convex, with one inflection; for an exit below it, concave.
    """
    if w == 0.0:
        return hi
    if cable_kernel(l, h, w, hi)[9] <= 0.0:
        return hi
    if cable_kernel(l, h, w, lo)[9] >= 0.0:
        return lo
    a = math.log(lo)
    b = math.log(hi)
    for _ in range(60):
        mid = 0.5 * (a + b)
        if cable_kernel(l, h, w, math.exp(mid))[9] < 0.0:
            a = mid
        else:
            b = mid
        if b - a < 1e-10:
            break
    return math.exp(0.5 * (a + b))


@numba.njit(cache=True, error_model="numpy")
def _extreme_1d(l, h, w, s, a, b, find_max):
    """Return max (or min) over x in [a, b] of phi(x) = V(x) - s x.

    ``phi`` must be concave (``find_max``) or convex (not ``find_max``) on [a, b]; the extreme
    is an endpoint, or the root of ``phi' = dV - s`` found by safeguarded Newton
    (``phi'' = d2V``), whose final bracket is evaluated too.
    """
    ra = cable_kernel(l, h, w, a)
    if not (b > a):
        return ra[1] - s * a
    rb = cable_kernel(l, h, w, b)
    ga = ra[8] - s
    gb = rb[8] - s
    sign = 1.0 if find_max else -1.0
    # phi' falls (concave) when maximising, rises (convex) when minimising
    if sign * ga <= 0.0:
        return ra[1] - s * a
    if sign * gb >= 0.0:
        return rb[1] - s * b
    lo_ = a
    hi_ = b
    x = 0.5 * (a + b)
    for _ in range(60):
        r = cable_kernel(l, h, w, x)
        g = r[8] - s
        if sign * g > 0.0:
            lo_ = x
        else:
            hi_ = x
        xn = x - g / r[9] if r[9] != 0.0 else 0.5 * (lo_ + hi_)
        if not (lo_ < xn < hi_):
            xn = 0.5 * (lo_ + hi_)
        done = abs(xn - x) <= 1e-13 * x or hi_ - lo_ <= 1e-13 * hi_
        x = xn
        if done:
            break
    best = cable_kernel(l, h, w, x)[1] - s * x
    for y in (lo_, hi_):
        v = cable_kernel(l, h, w, y)[1] - s * y
        if (find_max and v > best) or (not find_max and v < best):
            best = v
    return best


@numba.njit(cache=True, error_model="numpy")
def _dual_bound(l, h, w, ax, ay, lo, hi, infl, lam0, lam1, W, upper):
    """Weak-duality bound on the vertical pull over Q = {x in box : horizontal equilibrium}.

    For any multipliers lam of the two horizontal equations,
    ``max_Q sum V_i <= lam.W_xy + sum_i max_{x_i} (V_i(x_i) - lam.a_i x_i)`` (``upper``), and
    ``min_Q sum V_i >= lam.W_xy + sum_i min_{x_i} (V_i(x_i) - lam.a_i x_i)``; each 1-D extreme
    is exact because ``V_i - s x`` is concave below the inflection and convex above it.
    """
    total = lam0 * W[0] + lam1 * W[1]
    for i in range(l.shape[0]):
        s = lam0 * ax[i] + lam1 * ay[i]
        cut = min(max(infl[i], lo[i]), hi[i])
        if upper:
            v = _extreme_1d(l[i], h[i], w[i], s, lo[i], cut, True)
            v = max(v, cable_kernel(l[i], h[i], w[i], hi[i])[1] - s * hi[i])
        else:
            v = _extreme_1d(l[i], h[i], w[i], s, cut, hi[i], False)
            v = min(v, cable_kernel(l[i], h[i], w[i], lo[i])[1] - s * lo[i])
        total += v
    return total


@numba.njit(cache=True, error_model="numpy")
def _dual_certificate(l, h, w, alpha, ux, uy, lo, hi, W, x_hint, infl, ax, ay, slope):
    """Return True when weak duality proves that no x in [lo, hi] holds the platform.

    Candidate multipliers come from pairs of cables (``lam.a_j = dV_j``, ``lam.a_k = dV_k``:
    the dual of a vertex of Q, at the slopes of ``x_hint``) and lam = 0; a compass search then
    refines the best. Any lam that pushes the upper bound below W_z, or the lower bound above
    it, is a proof (up to the 1e-9 |W| tolerance).
    """
    m = l.shape[0]
    tol = 1e-9 * max(abs(W[0]), abs(W[1]), abs(W[2]), 1.0)
    for i in range(m):
        ax[i] = alpha[i] * ux[i]
        ay[i] = alpha[i] * uy[i]
        infl[i] = _inflection(l[i], h[i], w[i], lo[i], hi[i])
        xi = min(max(x_hint[i], lo[i]), hi[i]) if math.isfinite(x_hint[i]) else lo[i]
        slope[i] = cable_kernel(l[i], h[i], w[i], xi)[8]
    for upper in (True, False):
        best = _dual_bound(l, h, w, ax, ay, lo, hi, infl, 0.0, 0.0, W, upper)
        b0 = 0.0
        b1 = 0.0
        for j in range(m):
            for k in range(j + 1, m):
                det = ax[j] * ay[k] - ax[k] * ay[j]
                if det == 0.0:
                    continue
                lam0 = (slope[j] * ay[k] - slope[k] * ay[j]) / det
                lam1 = (ax[j] * slope[k] - ax[k] * slope[j]) / det
                v = _dual_bound(l, h, w, ax, ay, lo, hi, infl, lam0, lam1, W, upper)
                if (upper and v < best) or (not upper and v > best):
                    best = v
                    b0 = lam0
                    b1 = lam1
        if (upper and best < W[2] - tol) or (not upper and best > W[2] + tol):
            return True
        step = 0.1 * (abs(b0) + abs(b1)) + 0.01
        for _ in range(80):
            improved = False
            for dirn in range(4):
                t0 = b0 + (step if dirn == 0 else (-step if dirn == 1 else 0.0))
                t1 = b1 + (step if dirn == 2 else (-step if dirn == 3 else 0.0))
                v = _dual_bound(l, h, w, ax, ay, lo, hi, infl, t0, t1, W, upper)
                if (upper and v < best) or (not upper and v > best):
                    best = v
                    b0 = t0
                    b1 = t1
                    improved = True
                    break
            if (upper and best < W[2] - tol) or (not upper and best > W[2] + tol):
                return True
            if not improved:
                step *= 0.5
                if step < 1e-9 * (abs(b0) + abs(b1) + 1e-3):
                    break
    return False


@numba.njit(cache=True, error_model="numpy", nogil=True)
def solve_batch(poses, exits, w, tmin, tmax, wrench, objective, max_iter, x_out, status_out,
                iter_out, nu_out, out, residual_out):
    """Solve every pose of ``poses`` (N, 3) [m]; results are written into the ``*_out`` arrays.

    ``w`` (m,) [N/m] is zero for the massless straight model; ``wrench`` (3,) [N] is
    ``W = (0, 0, m g) - F_ext``; ``tmin``/``tmax`` (m,) [N]. ``out`` receives H,
    V_A, T_A, T_B, L0 and the lowest point's height, laid out (6, m, N) so that each cable's
    column is contiguous; NaN where the status is not ``ok``.
    """
    N = poses.shape[0]
    m = exits.shape[0]
    l = np.empty(m)
    h = np.empty(m)
    ux = np.empty(m)
    uy = np.empty(m)
    x = np.empty(m)
    st = np.empty((N_STATE, m))
    lo = np.empty(m)
    hi = np.empty(m)
    active = np.zeros(m, dtype=np.int64)
    nu = np.zeros(3)
    K = np.empty((m + 3, m + 3))
    r = np.empty(m + 3)
    grad = np.empty(m)
    Bd = np.empty(m)
    d = np.empty(m)
    free = np.empty(m, dtype=np.int64)
    angles = np.empty(m)
    zero_w = np.zeros(m)
    W_hefty = np.empty(3)
    chord = np.empty(m)
    x_trial = np.empty(m)
    infl = np.empty(m)
    ax = np.empty(m)
    ay = np.empty(m)
    slope = np.empty(m)
    for p in range(N):
        degenerate = False
        for i in range(m):
            dx = exits[i, 0] - poses[p, 0]
            dy = exits[i, 1] - poses[p, 1]
            l[i] = math.sqrt(dx * dx + dy * dy)
            h[i] = exits[i, 2] - poses[p, 2]
            chord[i] = math.sqrt(l[i] * l[i] + h[i] * h[i])
            if chord[i] == 0.0:
                degenerate = True
            if l[i] > 0.0:
                ux[i] = dx / l[i]
                uy[i] = dy / l[i]
            else:
                ux[i] = 0.0
                uy[i] = 0.0
        for i in range(m):
            x_out[p, i] = np.nan
            for k in range(6):
                out[k, i, p] = np.nan
        residual_out[p] = np.nan
        iter_out[p] = 0
        verdict = reach_verdict(ux, uy, l, h, wrench[0], wrench[1], wrench[2], angles)
        if verdict == 0 or degenerate:
            status_out[p] = INFEASIBLE_REACH
            continue
        # start: the straight-line solution where each cable also lifts half its own weight
        # (one Newton step solves that linear problem exactly)
        W_hefty[0] = wrench[0]
        W_hefty[1] = wrench[1]
        W_hefty[2] = wrench[2]
        for i in range(m):
            W_hefty[2] += 0.5 * w[i] * chord[i]
            x[i] = 1.0
            active[i] = 0
        nu[:] = 0.0
        _newton(x, l, h, zero_w, ux, uy, W_hefty, objective, lo, hi, False, 1, K, r, st,
                active, nu, grad, Bd, d, free)
        # a cable the straight problem leaves slack or pushing starts taut enough that its
        # sag stays a fraction of its chord (beta <= 1/2), and never below its lower bound
        for i in range(m):
            floor = max(tmin[i], w[i] * chord[i], 1e-3 * abs(wrench[2]) / m)
            if not (x[i] > floor) or not math.isfinite(x[i]):
                x[i] = floor
        # the straight problem's multipliers are the first estimate of the catenary's
        ok, total = _newton(x, l, h, w, ux, uy, wrench, objective, lo, hi, False, max_iter, K,
                            r, st, active, nu, grad, Bd, d, free)
        ok_free = ok
        if ok:
            ok = _bounds_met(x, st, tmin, tmax)
        if not ok:
            # bounds are active (or the free iteration failed): solve within the box
            converged_free = ok_free
            empty = False
            for i in range(m):
                lo[i], hi[i] = cable_interval(l[i], h[i], w[i], math.inf, tmin[i],
                                              tmax[i])
                if lo[i] > hi[i]:
                    empty = True
            if empty:
                status_out[p] = INFEASIBLE_BOUNDS
                iter_out[p] = total
                continue
            if m == 3:
                # determinate: the free solve found the equilibrium; it is the only one when
                # the exits are above the platform and the pulls span the plane (each V_i
                # rises with its tension along a one-parameter family of the same sign)
                iter_out[p] = total
                if converged_free and verdict == 1:
                    status_out[p] = INFEASIBLE_BOUNDS
                else:
                    status_out[p] = NOT_CONVERGED
                continue
            _evaluate(l, h, w, x, st)
            if _dual_certificate(l, h, w, st[S_ALPHA], ux, uy, lo, hi, wrench, x, infl, ax,
                                 ay, slope):
                status_out[p] = INFEASIBLE_BOUNDS
                iter_out[p] = total
                continue
            # start strictly inside the box: near the free answer when it ended inside,
            # else at the box's geometric middle
            inside = True
            for i in range(m):
                if not (lo[i] < x[i] < hi[i]):
                    inside = False
            for i in range(m):
                span_i = hi[i] - lo[i]
                if not inside:
                    x[i] = math.sqrt(lo[i] * hi[i])
                x[i] = min(max(x[i], lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
                active[i] = 0
            nu[:] = 0.0
            ok, its = _barrier(x, l, h, w, ux, uy, wrench, objective, lo, hi, 20 * max_iter,
                               K, r, st, nu, grad, d, Bd)
            total += its
            if ok:
                # polish: fix the bounds the barrier ended against, then exact Newton-KKT
                for i in range(m):
                    x_trial[i] = x[i]
                    gap = 1e-6 * (hi[i] - lo[i])
                    if x[i] - lo[i] < gap:
                        active[i] = -1
                    elif hi[i] - x[i] < gap:
                        active[i] = 1
                polished, its = _newton(x, l, h, w, ux, uy, wrench, objective, lo, hi, True,
                                        max_iter, K, r, st, active, nu, grad, Bd, d, free)
                total += its
                if not (polished and _bounds_met(x, st, tmin, tmax)):
                    for i in range(m):
                        x[i] = x_trial[i]
                    _evaluate(l, h, w, x, st)
                ok = _bounds_met(x, st, tmin, tmax)
            for i in range(m):
                active[i] = 0
            if not ok:
                iter_out[p] = total
                status_out[p] = NOT_CONVERGED
                continue
        iter_out[p] = total
        status_out[p] = OK
        c0, c1, c2 = _residual(x, st, ux, uy, wrench)
        residual_out[p] = max(abs(c0), abs(c1), abs(c2))
        for i in range(m):
            x_out[p, i] = x[i]
            out[0, i, p] = st[S_H, i]
            out[1, i, p] = st[S_V, i]
            out[2, i, p] = st[S_TA, i]
            out[3, i, p] = st[S_TB, i]
            out[4, i, p] = st[S_L, i]
            out[5, i, p] = st[S_ZLOW, i] + poses[p, 2]
        nu_out[p, 0] = nu[0]
        nu_out[p, 1] = nu[1]
        nu_out[p, 2] = nu[2]


@numba.njit(cache=True, error_model="numpy")
def _bounds_met(x, st, tmin, tmax):
    for i in range(x.shape[0]):
        tol = BOUND_TOL * tmax[i]
        t_up = max(st[S_TA, i], st[S_TB, i])
        if st[S_TLOW, i] < tmin[i] - tol or t_up > tmax[i] + tol or not (x[i] > 0.0):
            return False
    return True
