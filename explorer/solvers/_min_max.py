"""min-max: the smallest largest tension, by a barrier method on the epigraph form.

Should the barrier fail, a bracket on the largest tension with phase one as the feasibility
oracle (:func:`min_max_bracket`) stands in (docs/physics.md §5).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._intervals import cable_interval
from ._newton import bounds_met, evaluate, jacobian, lin_solve, residual, residual_l1, stiffness
from ._phase_one import phase_one
from ._work import C_ALPHA, C_D2V, C_DL0, C_DV, C_H, C_L0, C_T_A, C_T_B, C_V
from .feasibility import certificate
from .tolerances import (
    EPIGRAPH_HALVINGS,
    EPIGRAPH_MU_FLOOR,
    EPIGRAPH_MU_START,
    EPIGRAPH_SCHUR_SPREAD,
    EQ_TOL,
    MINMAX_BRACKET_STEPS,
    MINMAX_RTOL,
    PHASE_ONE_FACTOR,
)

__all__ = ["epigraph", "feasible_below", "largest_tension", "min_max_bracket", "proved_below",
           "upper_tension"]


@numba.njit(cache=True, error_model="numpy")
def upper_tension(st, i, h, w):
    """Largest tension along cable i [N] and its first and second derivatives in x_i.

    The upper end's: the exit's when it is above the platform, else the platform end's.
    The first derivative is exact (``T_B = T_A + w h`` for inextensible cables; for elastic
    ones ``T_B' = (alpha H + V_B V_B') / T_B`` with ``V_B = V_A + w L0``); the second is
    the inextensible platform-end tension's, used only as curvature.
    """
    H = st[C_H, i]
    V = st[C_V, i]
    a = st[C_ALPHA, i]
    dv = st[C_DV, i]
    ta = st[C_T_A, i]
    dta = (a * H + V * dv) / ta
    d2ta = max((a * a + dv * dv + V * st[C_D2V, i] - dta * dta) / ta, 0.0)
    if h <= 0.0:
        return ta, dta, d2ta
    tb = st[C_T_B, i]
    dl0 = st[C_DL0, i]
    if math.isnan(dl0):
        return tb, dta, d2ta
    vb = V + w * st[C_L0, i]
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
        u = upper_tension(st, i, h[i], w[i])[0]
        if not (t - u > 0.0) or not (lo[i] < x[i] < hi[i]):
            return np.inf
        f -= mu * (math.log(t - u) + math.log(x[i] - lo[i]))
        if math.isfinite(hi[i]):
            f -= mu * math.log(hi[i] - x[i])
    return f + rho * residual_l1(x, st, A, B, W, c)


@numba.njit(cache=True, error_model="numpy")
def epigraph_step(D, e, ktt, J, r, K):
    """Solve the epigraph's Newton-KKT system in place; False where it is singular.

    The system, in ``(dx (m), dt, nu (n))``::

        [diag(D)  e    J^T] [dx]   [r_x]
        [e^T      ktt  0  ] [dt] = [r_t]
        [J        0    0  ] [nu]   [r_c]

    With ``D > 0`` (always, from the lower bounds' barrier, unless round-off swamps it)
    ``dx = D^-1 (r_x - e dt - J^T nu)`` leaves the (n + 1) system in ``(dt, nu)``::

        [ktt - e^T D^-1 e   -(J D^-1 e)^T ] [dt]   [r_t - e^T D^-1 r_x]
        [-J D^-1 e          -J D^-1 J^T   ] [nu] = [r_c - J D^-1 r_x  ]

    O(n^2 m) instead of O((m + n)^3). Where ``D`` spreads wider than EPIGRAPH_SCHUR_SPREAD
    (min over max), or an entry is not positive, the system is solved in full. ``K``
    (>= m + 1 + n square) is work space; ``r`` becomes ``(dx, dt, nu)``.
    """
    n, m = J.shape
    size = m + 1 + n
    dmax = 0.0
    for i in range(m):
        dmax = max(dmax, D[i])
    schur = True
    for i in range(m):
        if not (D[i] > EPIGRAPH_SCHUR_SPREAD * dmax):
            schur = False
    if not schur:
        for a in range(size):
            for b in range(size):
                K[a, b] = 0.0
        K[m, m] = ktt
        for i in range(m):
            K[i, i] = D[i]
            K[i, m] = e[i]
            K[m, i] = e[i]
            for k in range(n):
                K[i, m + 1 + k] = J[k, i]
                K[m + 1 + k, i] = J[k, i]
        return lin_solve(K, r, size)
    # K's rows: 0..n the small system, with its right-hand side in column n + 1
    q = n + 1
    K[0, 0] = ktt
    K[0, q] = r[m]
    for k in range(n):
        K[0, 1 + k] = 0.0
        K[1 + k, 0] = 0.0
        K[1 + k, q] = r[m + 1 + k]
        for j in range(n):
            K[1 + k, 1 + j] = 0.0
    for i in range(m):
        inv = 1.0 / D[i]
        zi = e[i] * inv
        yi = r[i] * inv
        K[0, 0] -= e[i] * zi
        K[0, q] -= e[i] * yi
        for k in range(n):
            jk = J[k, i]
            K[0, 1 + k] -= jk * zi
            K[1 + k, 0] -= jk * zi
            K[1 + k, q] -= jk * yi
            jki = jk * inv
            for j in range(n):
                K[1 + k, 1 + j] -= jki * J[j, i]
    rhs = K[q + 1]
    for a in range(q):
        rhs[a] = K[a, q]
    if not lin_solve(K, rhs, q):
        return False
    dt = rhs[0]
    for i in range(m):
        v = r[i] - e[i] * dt
        for k in range(n):
            v -= J[k, i] * rhs[1 + k]
        r[i] = v / D[i]
    r[m] = dt
    for k in range(n):
        r[m + 1 + k] = rhs[1 + k]
    return True


@numba.njit(cache=True, error_model="numpy")
def epigraph(x, l, h, w, ea, A, B, W, lo, hi, tcap, max_iter, ws, K, r, d, x_trial):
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
    st, c, J, Hm, grad, _, _, _, nu, _, _, _, _ = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    evaluate(l, h, w, ea, x, st)
    t = 0.0
    for i in range(m):
        t = max(t, upper_tension(st, i, h[i], w[i])[0])
    t_start = t * (1.0 + 1e-3)
    t = min(t_start, 0.5 * (t + tcap)) if math.isfinite(tcap) else t_start
    mu = EPIGRAPH_MU_START * t / m
    mu_floor = EPIGRAPH_MU_FLOOR * t / m
    rho = 0.0
    for k in range(n):
        nu[k] = 0.0
    # the merit at the accepted trial point, and its weights: the next iteration's merit at x
    phi_at = math.nan
    mu_at = -1.0
    rho_at = -1.0
    for it in range(max_iter):
        cmax = residual(x, st, A, B, W, c)
        jacobian(st, A, B, J)
        # the system's x block is diagonal: D (into d) and the x-t column e (into x_trial),
        # both free until the step is solved
        gt = 1.0
        ktt = 0.0
        if math.isfinite(tcap):
            gt += mu / (tcap - t)
            ktt += mu / ((tcap - t) * (tcap - t))
        for i in range(m):
            nub = 0.0
            for k in range(n):
                nub += nu[k] * B[k, i]
            u, du, d2u = upper_tension(st, i, h[i], w[i])
            su = t - u
            sl = x[i] - lo[i]
            gx = mu * du / su - mu / sl
            d[i] = (mu * du * du / (su * su) + mu * d2u / su + mu / (sl * sl)
                    + max(nub * st[C_D2V, i], 0.0))
            if math.isfinite(hi[i]):
                sh = hi[i] - x[i]
                gx += mu / sh
                d[i] += mu / (sh * sh)
            x_trial[i] = -mu * du / (su * su)
            ktt += mu / (su * su)
            gt -= mu / su
            grad[i] = gx
            r[i] = -gx
        r[m] = -gt
        cnorm = 0.0
        for k in range(n):
            r[m + 1 + k] = -c[k]
            cnorm += abs(c[k])
        if not epigraph_step(d, x_trial, ktt, J, r, K):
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
        if mu == mu_at and rho == rho_at:
            phi0 = phi_at       # the same x, t, cables' state and weights: the same value
        else:
            phi0 = _epigraph_merit(x, t, st, h, w, lo, hi, tcap, mu, rho, A, B, W, c)
        dphi = slope - rho * cnorm
        accepted = False
        for _ in range(EPIGRAPH_HALVINGS):
            for i in range(m):
                x_trial[i] = x[i] + step * d[i]
            evaluate(l, h, w, ea, x_trial, st)
            phi = _epigraph_merit(x_trial, t + step * dtt, st, h, w, lo, hi, tcap, mu, rho, A,
                                  B, W, c)
            if phi <= phi0 + 1e-4 * step * min(dphi, 0.0):
                accepted = True
                break
            step *= 0.5
        if not accepted:
            evaluate(l, h, w, ea, x, st)
            return False, it + 1
        for i in range(m):
            x[i] = x_trial[i]
        t += step * dtt
        phi_at = phi
        mu_at = mu
        rho_at = rho
        for k in range(n):
            nu[k] = r[m + 1 + k]
        cmax = residual(x, st, A, B, W, c)
        small = step * dmax <= 1e-9 * t
        if (step == 1.0 and dmax <= 1e-4 * t and cmax <= 1e-6 * scale) or small:
            if mu <= mu_floor:
                if cmax <= EQ_TOL * scale:
                    return True, it + 1
            else:
                mu = max(0.1 * mu, mu_floor)
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def largest_tension(st):
    t = 0.0
    for i in range(st.shape[1]):
        t = max(t, st[C_T_A, i], st[C_T_B, i])
    return t


@numba.njit(cache=True, error_model="numpy")
def feasible_below(t, x, x_from, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, floor, max_iter,
                   ws, again):
    """Look for a distribution whose largest tension is at most ``t`` [N]: one bracket step.

    Each cable's interval with ``min(t, T_max)`` as its upper bound (into ``lo``, ``hi``;
    ``lo`` at least ``floor[i]`` [N], the lower ends the caller holds, which keep the
    environment's clearing tensions), then phase one from ``x_from`` kept inside them, and
    (``again`` True) once more from the middle of the box where a certificate does not prove
    its failure. Returns
    ``(found, iterations)``:
    ``found`` 1 when ``x`` holds such a distribution (bounds met, ``ws.cable`` evaluated at
    it), -1 when an interval is empty (proved: none exists), 0 otherwise (``c`` then holds
    the residual of the last try).
    """
    st = ws.cable
    c = ws.c
    n, m = A.shape
    for i in range(m):
        lo[i], hi[i] = cable_interval(l[i], h[i], w[i], stiffness(ea, i), tmin[i],
                                      min(t, tmax[i]))
        lo[i] = max(lo[i], floor[i])
        if lo[i] > hi[i]:
            return -1, 0
    for i in range(m):
        span_i = hi[i] - lo[i]
        x[i] = min(max(x_from[i], lo[i] + 1e-3 * span_i), hi[i] - 1e-3 * span_i)
    feasible, total = phase_one(x, l, h, w, ea, A, B, W, lo, hi, PHASE_ONE_FACTOR * max_iter,
                                ws)
    if not feasible and again:
        lam = ws.nu
        for k in range(n):
            lam[k] = -c[k]
        if not certificate(l, h, w, ea, A, B, W, lo, hi, lam):
            # not proved: phase one again, from the middle of the box
            for i in range(m):
                x[i] = 0.5 * (lo[i] + hi[i])
            feasible, its = phase_one(x, l, h, w, ea, A, B, W, lo, hi,
                                      PHASE_ONE_FACTOR * max_iter, ws)
            total += its
    if feasible:
        evaluate(l, h, w, ea, x, st)
        if bounds_met(x, st, tmin, tmax):
            return 1, total
    return 0, total


@numba.njit(cache=True, error_model="numpy")
def proved_below(t, x, l, h, w, ea, A, B, W, tmax, lo_held, hi_held, lo, hi, ws, y):
    """Return True where a certificate proves no distribution has a largest tension <= ``t``.

    The min-max check's first try, at a KKT point ``x`` of :func:`epigraph` (``ws.cable``
    evaluated at it, ``ws.nu`` its multipliers): the box ``[lo_held, y]`` (into ``lo``,
    ``hi``) holds every cable's interval at ``min(t, T_max)``. ``lo_held`` are the lower
    ends the caller holds, at most the new ones; ``y`` lies above each new upper end: two
    Newton steps from ``x`` on ``U_i(y_i) = min(t, T_max_i)`` (``U_i`` the largest tension),
    raised by 1e-9 and confirmed by an evaluation, ``U_i(y_i)`` at least the target with
    ``U_i' > 0`` (past the interval, as ``U_i`` is quasi-convex). The certificate then uses
    the multipliers ``-nu``. False, nothing proved, where a step or a confirmation fails.
    ``ws.grad`` and ``y`` (m,) are work space; ``ws.cable`` is left evaluated at ``y``.
    """
    st = ws.cable
    n, m = A.shape
    for i in range(m):
        y[i] = x[i]
    for sweep in range(3):
        for i in range(m):
            target = min(t, tmax[i])
            u, du, _ = upper_tension(st, i, h[i], w[i])
            if not (du > 0.0):
                return False
            if sweep == 2:
                if not (u >= target):
                    return False
                lo[i] = lo_held[i]
                hi[i] = min(y[i], hi_held[i])
                if not (lo[i] < hi[i]):
                    return False
                continue
            y[i] -= (u - target) / du
            if sweep == 1:
                y[i] *= 1.0 + 1e-9
            if not (y[i] > 0.0):
                return False
        if sweep < 2:
            evaluate(l, h, w, ea, y, st)
    lam = ws.grad                       # (m,), and m >= n (explorer.robot checks it)
    for k in range(n):
        lam[k] = -ws.nu[k]
    return certificate(l, h, w, ea, A, B, W, lo, hi, lam)


@numba.njit(cache=True, error_model="numpy")
def min_max_bracket(x, l, h, w, ea, A, B, W, tmin, tmax, lo, hi, floor, max_iter, ws, x_best):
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
    st = ws.cable
    c = ws.c
    n, m = A.shape
    evaluate(l, h, w, ea, x, st)
    t_hi = largest_tension(st)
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
    for _ in range(MINMAX_BRACKET_STEPS):
        tol = MINMAX_RTOL * t_hi
        if t_hi - t_lo <= tol:
            break
        t = 0.5 * (t_lo + t_hi)
        if t1 >= 0.0 and t2 > t1 and r1 > r2 > 0.0:
            est = t2 + r2 * (t2 - t1) / (r1 - r2)
            if t_lo < est < t_hi:
                t = est
        t = min(max(t, t_lo + 0.3 * tol), t_hi - 0.3 * tol)
        found, its = feasible_below(t, x, x_best, l, h, w, ea, A, B, W, tmin, tmax, lo, hi,
                                    floor, max_iter, ws, np.bool_(True))
        total += its
        if found < 0:
            t_lo = t
            continue
        if found > 0:
            t_new = largest_tension(st)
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
    evaluate(l, h, w, ea, x, st)
    return total
