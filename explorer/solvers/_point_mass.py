"""Compiled kernel: sag-coupled tension distribution of a point-mass platform, pose by pose.

The problem solved at each pose (PHYSICS.md sections 2-3), in the chord tensions ``x`` of the
cables (see :mod:`explorer.physics.catenary`)::

    minimise    f(x)                                  (objective)
    subject to  sum_i alpha_i x_i u_i = W_xy           (horizontal equilibrium, linear)
                sum_i V_i(x_i)        = W_z            (vertical equilibrium, sag-coupled)
                T_min <= smallest tension along cable i,  largest tension <= T_max

Both equilibrium and optimality are solved together by Newton's method on the KKT conditions,
with the exact Hessian of the Lagrangian (``d2V/dx2`` from the catenary), started from the
"hefty cable" straight-line solution (Gouttefarde et al., ICRA 2012). Cable bounds are
separable: each is turned into an interval ``[lo_i, hi_i]`` of chord tension, and a primal
active-set method keeps the iterates in that box when bounds are active.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..physics.catenary import cable_kernel
from .status import INFEASIBLE_BOUNDS, INFEASIBLE_REACH, NOT_CONVERGED, OK

MIN_VARIANCE = 0
MIN_NORM = 1

# Relative tolerances. Newton converges quadratically: once a step is below ACCEPT_STEP of
# the tensions the error left is of the order of its square, and the iteration stops when the
# equilibrium residual there is below EQ_TOL * |W|, ten times inside the 1e-9 m g promised.
EQ_TOL = 1e-10
ACCEPT_STEP = 1e-5
BOUND_TOL = 1e-9     # a bound is met when violated by less than BOUND_TOL * T_max [N]
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _residual(x, st, ux, uy, W):
    c0 = -W[0]
    c1 = -W[1]
    c2 = -W[2]
    for i in range(x.shape[0]):
        c0 += st[S_ALPHA, i] * x[i] * ux[i]
        c1 += st[S_ALPHA, i] * x[i] * uy[i]
        c2 += st[S_V, i]
    return c0, c1, c2


@numba.njit(cache=True)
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
                        v += 2.0 / m * alpha[i] * alpha[i] + nu_z * d2V[i]
                    K[a, b] = v
            sad = 0.0
            for j in range(m):
                if active[j] != 0:
                    sad += alpha[j] * d[j]
            for i in range(m):
                Bd[i] = -2.0 / (m * m) * alpha[i] * sad
                if active[i] != 0:
                    Bd[i] += (2.0 / m * alpha[i] * alpha[i] + nu_z * d2V[i]) * d[i]
        else:
            # f = sum T_A^2 = sum (H_i^2 + V_i^2)
            for i in range(m):
                grad[i] = 2.0 * alpha[i] * H[i] + 2.0 * V[i] * dV[i]
            for a in range(nf):
                i = free[a]
                K[a, a] = (2.0 * alpha[i] * alpha[i] + 2.0 * (dV[i] * dV[i] + V[i] * d2V[i])
                           + nu_z * d2V[i])
            for i in range(m):
                Bd[i] = 0.0
                if active[i] != 0:
                    Bd[i] = (2.0 * alpha[i] * alpha[i] + 2.0 * (dV[i] * dV[i] + V[i] * d2V[i])
                             + nu_z * d2V[i]) * d[i]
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
            K[a, nf] = alpha[i] * ux[i]
            K[a, nf + 1] = alpha[i] * uy[i]
            K[a, nf + 2] = dV[i]
            K[nf, a] = alpha[i] * ux[i]
            K[nf + 1, a] = alpha[i] * uy[i]
            K[nf + 2, a] = dV[i]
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


@numba.njit(cache=True)
def _cable_interval(l, h, w, tmin, tmax):
    """Chord-tension interval [lo, hi] where T_min <= smallest and largest tension <= T_max.

    The smallest tension along a cable increases with its chord tension; the largest is
    quasi-convex in it (it grows without bound both as the cable goes slack and as it is pulled
    taut), so each bound is found by bisection on log x. Returns (lo, hi); lo > hi when empty.
    """
    if w == 0.0:
        return tmin, tmax
    c = math.sqrt(l * l + h * h)
    base = w * c + tmax + 1.0
    # smallest x with T_low(x) >= tmin
    a = math.log(1e-14 * base)
    b = math.log(tmax * 10.0 + 1.0)
    if cable_kernel(l, h, w, math.exp(a))[5] >= tmin:
        lo_min = math.exp(a)
    else:
        for _ in range(200):
            mid = 0.5 * (a + b)
            if cable_kernel(l, h, w, math.exp(mid))[5] >= tmin:
                b = mid
            else:
                a = mid
            if b - a < 1e-14:
                break
        lo_min = math.exp(b)
    # minimiser of the largest tension: golden section on log x
    a = math.log(1e-14 * base)
    b = math.log(tmax * 10.0 + 1.0)
    gr = 0.6180339887498949
    x1 = b - gr * (b - a)
    x2 = a + gr * (b - a)
    r1 = cable_kernel(l, h, w, math.exp(x1))
    r2 = cable_kernel(l, h, w, math.exp(x2))
    f1 = max(r1[3], r1[4])
    f2 = max(r2[3], r2[4])
    for _ in range(200):
        if f1 < f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - gr * (b - a)
            r1 = cable_kernel(l, h, w, math.exp(x1))
            f1 = max(r1[3], r1[4])
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + gr * (b - a)
            r2 = cable_kernel(l, h, w, math.exp(x2))
            f2 = max(r2[3], r2[4])
        if b - a < 1e-12:
            break
    xm = 0.5 * (a + b)
    rm = cable_kernel(l, h, w, math.exp(xm))
    if max(rm[3], rm[4]) > tmax:
        return 1.0, 0.0
    # left branch: smallest x with T_up <= tmax
    a = math.log(1e-14 * base)
    b = xm
    ra = cable_kernel(l, h, w, math.exp(a))
    if max(ra[3], ra[4]) <= tmax:
        lo_up = math.exp(a)
    else:
        for _ in range(200):
            mid = 0.5 * (a + b)
            rr = cable_kernel(l, h, w, math.exp(mid))
            if max(rr[3], rr[4]) <= tmax:
                b = mid
            else:
                a = mid
            if b - a < 1e-14:
                break
        lo_up = math.exp(b)
    # right branch: largest x with T_up <= tmax
    a = xm
    b = math.log(tmax * 10.0 + 1.0)
    for _ in range(200):
        mid = 0.5 * (a + b)
        rr = cable_kernel(l, h, w, math.exp(mid))
        if max(rr[3], rr[4]) <= tmax:
            a = mid
        else:
            b = mid
        if b - a < 1e-14:
            break
    hi_up = math.exp(a)
    return max(lo_min, lo_up), hi_up


@numba.njit(cache=True)
def _box_certificate(l, h, w, ux, uy, alpha, lo, hi, W):
    """Prove infeasibility within the bounds, or return False when it cannot.

    Enumerates the vertices of Q = {x in [lo, hi] : horizontal equilibrium} (two free chord
    tensions, every other at a bound). No vertex: Q is empty. Otherwise, when every exit is at
    or above the platform each V_i increases with x_i, so the vertical pull over Q lies within
    [sum V_i(min_Q x_i), sum V_i(max_Q x_i)]; W_z outside that range proves infeasibility.
    """
    m = l.shape[0]
    xmin = np.full(m, np.inf)
    xmax = np.full(m, -np.inf)
    found = False
    rest = np.empty(m)
    n_other = m - 2
    for j in range(m):
        for k in range(j + 1, m):
            a00 = alpha[j] * ux[j]
            a01 = alpha[k] * ux[k]
            a10 = alpha[j] * uy[j]
            a11 = alpha[k] * uy[k]
            det = a00 * a11 - a01 * a10
            if abs(det) <= 1e-14 * (abs(a00 * a11) + abs(a01 * a10)) or det == 0.0:
                continue
            for mask in range(1 << n_other):
                bit = 0
                r0 = W[0]
                r1 = W[1]
                for i in range(m):
                    if i == j or i == k:
                        continue
                    v = hi[i] if (mask >> bit) & 1 else lo[i]
                    rest[i] = v
                    bit += 1
                    r0 -= alpha[i] * ux[i] * v
                    r1 -= alpha[i] * uy[i] * v
                xj = (r0 * a11 - a01 * r1) / det
                xk = (a00 * r1 - a10 * r0) / det
                tj = 1e-12 * (hi[j] + 1.0)
                tk = 1e-12 * (hi[k] + 1.0)
                if xj < lo[j] - tj or xj > hi[j] + tj or xk < lo[k] - tk or xk > hi[k] + tk:
                    continue
                found = True
                rest[j] = min(max(xj, lo[j]), hi[j])
                rest[k] = min(max(xk, lo[k]), hi[k])
                for i in range(m):
                    xmin[i] = min(xmin[i], rest[i])
                    xmax[i] = max(xmax[i], rest[i])
    if not found:
        return True
    for i in range(m):
        if h[i] < 0.0:
            return False
    vmin = 0.0
    vmax = 0.0
    for i in range(m):
        vmin += cable_kernel(l[i], h[i], w[i], xmin[i])[1]
        vmax += cable_kernel(l[i], h[i], w[i], xmax[i])[1]
    tol = 1e-9 * max(abs(W[2]), 1.0)
    return vmax < W[2] - tol or vmin > W[2] + tol


@numba.njit(cache=True)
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
        xs = 0.0
        for i in range(m):
            xs += abs(x[i])
        xs = xs / m + 1.0
        for i in range(m):
            if not (x[i] > 0.0) or not math.isfinite(x[i]):
                x[i] = 0.1 * xs
        nu[:] = 0.0
        ok, total = _newton(x, l, h, w, ux, uy, wrench, objective, lo, hi, False, max_iter, K,
                            r, st, active, nu, grad, Bd, d, free)
        if ok:
            ok = _bounds_met(x, st, tmin, tmax)
        if not ok:
            # bounds are active (or the free iteration failed): solve within the box
            empty = False
            for i in range(m):
                lo[i], hi[i] = _cable_interval(l[i], h[i], w[i], tmin[i], tmax[i])
                if lo[i] > hi[i]:
                    empty = True
            if empty:
                status_out[p] = INFEASIBLE_BOUNDS
                iter_out[p] = total
                continue
            for i in range(m):
                if not (x[i] > lo[i]) or not math.isfinite(x[i]):
                    x[i] = lo[i]
                if x[i] > hi[i]:
                    x[i] = hi[i]
                active[i] = 0
            nu[:] = 0.0
            ok, its = _newton(x, l, h, w, ux, uy, wrench, objective, lo, hi, True,
                              4 * max_iter, K, r, st, active, nu, grad, Bd, d, free)
            total += its
            for i in range(m):
                active[i] = 0
            if ok:
                ok = _bounds_met(x, st, tmin, tmax)
            if not ok:
                iter_out[p] = total
                if _box_certificate(l, h, w, ux, uy, st[S_ALPHA], lo, hi, wrench):
                    status_out[p] = INFEASIBLE_BOUNDS
                else:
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


@numba.njit(cache=True)
def _bounds_met(x, st, tmin, tmax):
    for i in range(x.shape[0]):
        tol = BOUND_TOL * tmax[i]
        t_up = max(st[S_TA, i], st[S_TB, i])
        if st[S_TLOW, i] < tmin[i] - tol or t_up > tmax[i] + tol or not (x[i] > 0.0):
            return False
    return True
