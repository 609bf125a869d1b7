"""Newton's method on the KKT conditions, and the barrier method, for ``G(x) = A x + B V(x) = W``.

The shared building blocks of the one tension-distribution kernel
(:mod:`explorer.solvers._kernel`): cable evaluation, the equilibrium residual and Jacobian,
the objectives' gradients and Hessians, a small dense linear solve, Newton-KKT iterations with
an optional primal active set, and a primal barrier method with an l1-merit line search
(docs/physics.md §5). Every array argument is a borrowed view (:mod:`._work`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from ..physics.catenary import cable_kernel
from ..physics.elastic import elastic_kernel
from ._work import C_ALPHA, C_D2V, C_DL0, C_DV, C_H, C_L, C_L0, C_T_A, C_T_B, C_T_LOW, C_V, C_Z_LOW
from .tolerances import (
    ACCEPT_STEP,
    BARRIER_MU_FLOOR,
    BARRIER_MU_START,
    BOUND_TOL,
    EQ_TOL,
    LINE_SEARCH_HALVINGS,
    RELEASE_TOL,
    STAGNATION_WINDOW,
)

__all__ = ["MID_RANGE", "MIN_MAX", "MIN_NORM", "MIN_VARIANCE", "barrier", "bounds_met",
           "evaluate", "hessian", "in_box", "inextensible", "jacobian", "lin_solve", "newton",
           "objective_value", "residual", "residual_l1", "schur_solve", "stiffness",
           "straight_start", "to_boundary", "trial_point"]

# objective codes of the kernel (names in explorer.solvers.tension.OBJECTIVES)
MIN_VARIANCE = 0
MIN_NORM = 1
MID_RANGE = 2
MIN_MAX = 3


@numba.njit(cache=True, error_model="numpy")
def lin_solve(K, rhs, n):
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


def stiffness(ea, i):
    """Cable i's axial stiffness [N] from ``ea`` (m,); None when ``ea`` is None (inextensible).

    An ``ea`` of None (:func:`explorer.solvers._kernel._solve_batch` passes it for inextensible
    robots) lets numba leave the elastic cable's code out: every ``ea is None`` branch is
    decided at compile time by the argument's type. In compiled code an overload, chosen by
    the type: a jitted ``if ea is None`` would type the result Optional(float64) for an array
    (numba prunes the branch only for a None-typed argument), and compile each callee once
    more for the Optional.
    """
    return None if ea is None else ea[i]


@overload(stiffness, jit_options={"cache": True})
def _stiffness(ea, i):
    if isinstance(ea, types.NoneType):
        return lambda ea, i: None
    return lambda ea, i: ea[i]


@numba.njit(cache=True, error_model="numpy")
def evaluate(l, h, w, ea, x, st):
    """Evaluate every cable at ``x`` [N] into ``st`` (12, m), rows :data:`~._work.CABLE_ROWS`.

    ``ea`` None: inextensible cables, the values :func:`~explorer.physics.elastic.elastic_kernel`
    gives for ``ea = inf`` (the catenary's, ``L = L0``, ``dL0`` NaN) without its code.
    """
    if ea is None:
        for i in range(l.shape[0]):
            s = cable_kernel(l[i], h[i], w[i], x[i])
            st[C_H, i] = s.H
            st[C_V, i] = s.V_A
            st[C_T_A, i] = s.T_A
            st[C_T_B, i] = s.T_B
            st[C_T_LOW, i] = s.T_low
            st[C_L0, i] = s.L0
            st[C_Z_LOW, i] = s.z_low
            st[C_DV, i] = s.dV
            st[C_D2V, i] = s.d2V
            st[C_ALPHA, i] = s.alpha
            st[C_L, i] = s.L0
            st[C_DL0, i] = math.nan
        return
    for i in range(l.shape[0]):
        r = elastic_kernel(l[i], h[i], w[i], ea[i], x[i])
        st[C_H, i] = r.H
        st[C_V, i] = r.V_A
        st[C_T_A, i] = r.T_A
        st[C_T_B, i] = r.T_B
        st[C_T_LOW, i] = r.T_low
        st[C_L0, i] = r.L0
        st[C_Z_LOW, i] = r.z_low
        st[C_DV, i] = r.dV
        st[C_D2V, i] = r.d2V
        st[C_ALPHA, i] = r.alpha
        st[C_L, i] = r.L
        st[C_DL0, i] = r.dL0


@numba.njit(cache=True, error_model="numpy")
def residual(x, st, A, B, W, c):
    """Fill ``c = A x + B V - W``; return max |c|."""
    n, m = A.shape
    worst = 0.0
    for k in range(n):
        s = -W[k]
        for i in range(m):
            s += A[k, i] * x[i] + B[k, i] * st[C_V, i]
        c[k] = s
        worst = max(worst, abs(s))
    return worst


@numba.njit(cache=True, error_model="numpy")
def residual_l1(x, st, A, B, W, c):
    """Fill ``c = A x + B V - W``; return sum |c|."""
    residual(x, st, A, B, W, c)
    s = 0.0
    for k in range(c.shape[0]):
        s += abs(c[k])
    return s


@numba.njit(cache=True, error_model="numpy")
def jacobian(st, A, B, J):
    n, m = A.shape
    for k in range(n):
        for i in range(m):
            J[k, i] = A[k, i] + B[k, i] * st[C_DV, i]


@numba.njit(cache=True, error_model="numpy")
def objective_value(x, st, objective, mid):
    m = x.shape[0]
    f = 0.0
    if objective == MIN_VARIANCE:
        hbar = 0.0
        for i in range(m):
            hbar += st[C_H, i]
        hbar /= m
        for i in range(m):
            f += (st[C_H, i] - hbar) ** 2
        return f / m
    if objective == MIN_NORM:
        for i in range(m):
            f += st[C_H, i] ** 2 + st[C_V, i] ** 2
        return f
    for i in range(m):
        f += (x[i] - mid[i]) ** 2
    return f


@numba.njit(cache=True, error_model="numpy")
def hessian(x, st, objective, mid, nu, B, grad, Hm, dense):
    """Gradient and (convexified) Hessian of the Lagrangian ``f + nu . G`` in x.

    The constraint curvature ``(B^T nu)_i d2V_i`` (and min-norm's ``2 V_i d2V_i``) is kept
    only where it is positive, so that the Newton step is a descent step; that changes the
    path, never the KKT point the iteration converges to. ``dense`` False: only the
    diagonal of ``Hm`` (what :func:`schur_solve` reads), the same values as the dense
    matrix's; its other entries are left as they were.
    """
    n, m = B.shape
    if dense:
        for i in range(m):
            for j in range(m):
                Hm[i, j] = 0.0
    for i in range(m):
        nub = 0.0
        for k in range(n):
            nub += nu[k] * B[k, i]
        curv = nub * st[C_D2V, i]
        if objective == MIN_NORM:
            curv += 2.0 * st[C_V, i] * st[C_D2V, i]
        Hm[i, i] = max(curv, 0.0)
    if objective == MIN_VARIANCE:
        hbar = 0.0
        for i in range(m):
            hbar += st[C_H, i]
        hbar /= m
        for i in range(m):
            a = st[C_ALPHA, i]
            grad[i] = 2.0 / m * a * (st[C_H, i] - hbar)
            if dense:
                for j in range(m):
                    Hm[i, j] -= 2.0 / (m * m) * a * st[C_ALPHA, j]
            else:
                Hm[i, i] -= 2.0 / (m * m) * a * st[C_ALPHA, i]
            Hm[i, i] += 2.0 / m * a * a
    elif objective == MIN_NORM:
        for i in range(m):
            a = st[C_ALPHA, i]
            grad[i] = 2.0 * a * st[C_H, i] + 2.0 * st[C_V, i] * st[C_DV, i]
            Hm[i, i] += 2.0 * a * a + 2.0 * st[C_DV, i] * st[C_DV, i]
    else:
        for i in range(m):
            grad[i] = 2.0 * (x[i] - mid[i])
            Hm[i, i] += 2.0


@numba.njit(cache=True, error_model="numpy")
def schur_solve(objective, st, Hm, J, free, nf, r, S):
    """Solve the Newton-KKT system on the free cables by its Schur complement, in place.

    The system is ``[H_ff J_f^T; J_f 0] [d; nu] = r`` (``r[:nf]``, then ``r[nf:nf + n]``)
    with ``H_ff = D - c a a^T``: ``D`` diagonal and, for min-variance, the rank-one term of
    the variance (``c = 2 / m^2``, ``a`` the cables' ``alpha``; ``c = 0`` otherwise). With
    ``s = a^T d`` the unknowns ``(nu, s)`` solve the (n + 1) system
    ``[J Z, -c J z; a^T Z, 1 - c a^T z] [nu; s] = [J y - r_c; a^T y]`` (``Z = D^-1 J^T``,
    ``z = D^-1 a``, ``y = D^-1 r_f``), and ``d = y + c z s - Z nu``: the full system's
    solution in O(n^2 m) instead of O((m + n)^3). Returns False, changing nothing in ``r``,
    when an entry of ``D`` is not safely positive (the caller then solves in full). ``S``
    (2 n + 4, >= max(nf, n + 2)) is work space.
    """
    n = J.shape[0]
    m = Hm.shape[0]
    if S.shape[0] == 0:                 # no work space: the caller solves in full
        return False
    c = 2.0 / (m * m) if objective == MIN_VARIANCE else 0.0
    zr = n + 1          # rows zr .. zr + n - 1: Z^T
    yr = 2 * n + 1      # row yr: y; row yr + 1: z; row yr + 2: the small right-hand side
    dmax = 0.0
    for a in range(nf):
        i = free[a]
        dmax = max(dmax, Hm[i, i] + c * st[C_ALPHA, i] * st[C_ALPHA, i])
    for a in range(nf):
        i = free[a]
        alpha = st[C_ALPHA, i]
        di = Hm[i, i] + c * alpha * alpha
        if not (di > 1e-12 * dmax):
            return False
        inv = 1.0 / di
        for k in range(n):
            S[zr + k, a] = J[k, i] * inv
        S[yr, a] = r[a] * inv
        S[yr + 1, a] = alpha * inv
    rhs = S[yr + 2]
    size = n + 1 if c != 0.0 else n
    for k in range(n):
        jy = 0.0
        jz = 0.0
        for j in range(n):
            S[k, j] = 0.0
        for a in range(nf):
            jki = J[k, free[a]]
            jy += jki * S[yr, a]
            jz += jki * S[yr + 1, a]
            for j in range(n):
                S[k, j] += jki * S[zr + j, a]
        if c != 0.0:
            S[k, n] = -c * jz
        rhs[k] = jy - r[nf + k]
    if c != 0.0:
        ay = 0.0
        az = 0.0
        for j in range(n):
            S[n, j] = 0.0
        for a in range(nf):
            alpha = st[C_ALPHA, free[a]]
            ay += alpha * S[yr, a]
            az += alpha * S[yr + 1, a]
            for j in range(n):
                S[n, j] += alpha * S[zr + j, a]
        S[n, n] = 1.0 - c * az
        rhs[n] = ay
    if not lin_solve(S, rhs, size):
        return False
    s = rhs[n] if c != 0.0 else 0.0
    for a in range(nf):
        v = S[yr, a] + c * S[yr + 1, a] * s
        for k in range(n):
            v -= S[zr + k, a] * rhs[k]
        r[a] = v
    for k in range(n):
        r[nf + k] = rhs[k]
    return True


@numba.njit(cache=True, error_model="numpy")
def newton(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, bounded, max_iter, ws):
    """Newton-KKT iterations from ``x`` (updated in place); returns (converged, iterations).

    ``bounded``: a primal active set keeps ``x`` in [lo, hi] (``active[i]`` -1/+1 at a
    bound, released when its multiplier has the wrong sign). Unbounded, steps keep x > 0.
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, _, S = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    evaluate(l, h, w, ea, x, st)
    for it in range(max_iter):
        residual(x, st, A, B, W, c)
        jacobian(st, A, B, J)
        nf = np.int64(0)    # not the literal 0: a call with it would compile schur_solve twice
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
        # the whole Hessian only where more than its diagonal is read: active cables, the
        # bounds' multipliers, or the full solve below
        dense = bounded or nf < m
        hessian(x, st, objective, mid, nu, B, grad, Hm, dense)
        size = nf + n
        for a in range(nf):
            i = free[a]
            s = -grad[i]
            if nf < m:                      # the active cables' fixed steps
                for j in range(m):
                    if active[j] != 0:
                        s -= Hm[i, j] * d[j]
            r[a] = s
        for k in range(n):
            s = -c[k]
            if nf < m:
                for j in range(m):
                    if active[j] != 0:
                        s -= J[k, j] * d[j]
            r[nf + k] = s
        if not schur_solve(objective, st, Hm, J, free, nf, r, S):
            if not dense:
                hessian(x, st, objective, mid, nu, B, grad, Hm, np.bool_(True))
            for a in range(size):
                for b in range(size):
                    K[a, b] = 0.0
            for a in range(nf):
                i = free[a]
                for b in range(nf):
                    K[a, b] = Hm[i, free[b]]
                for k in range(n):
                    K[a, nf + k] = J[k, i]
                    K[nf + k, a] = J[k, i]
            if not lin_solve(K, r, size):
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
        evaluate(l, h, w, ea, x, st)
        if block >= 0:
            continue
        if dmax <= ACCEPT_STEP * xmax:
            if residual(x, st, A, B, W, c) <= EQ_TOL * scale:
                if worst_i >= 0 and worst > RELEASE_TOL * (1.0 + abs(grad[worst_i])):
                    active[worst_i] = 0
                    continue
                return True, it + 1
    return False, max_iter


@numba.njit(cache=True, error_model="numpy")
def straight_start(x, l, h, chord, A, B, W, objective, mid, ws):
    """Take the straight-line problem's Newton step from ``x = 1`` in closed form.

    What :func:`newton` gives for massless straight cables (``w = 0``), ``max_iter = 1``,
    unbounded, from ``x = 1`` and ``nu = 0``, without its two cable evaluations and its
    general KKT solve: the problem is an equality-constrained quadratic programme (the
    cables' pulls are linear in ``x``: ``H = alpha x``, ``V = (h / c) x``), so that step
    ends at its minimiser ``x*`` (up to round-off) with its multipliers ``nu``, unless it is
    shortened to keep every ``x`` above a tenth of its start. With ``J = A + B diag(h / c)``
    (n, m) and ``M = J E J^T`` (n, n, positive definite when ``J`` has full rank):

    - min-norm (``f = sum (H^2 + V^2) = sum D x^2``, ``D = alpha^2 + (h/c)^2``) and
      mid-range (``f = sum (x - mid)^2``, ``D = 1``): ``E = D^-1``, ``M mu = W - J x0``,
      ``x* = x0 + E J^T mu`` (``x0`` 0 or ``mid``), ``nu = -2 mu``;
    - min-variance (``f = (1/m) sum (H - Hbar)^2``), in ``H``: ``E = diag(alpha^-2)``,
      ``g = J alpha^-1``, ``H = t + (J^T lam) / alpha`` with ``lam = M^-1 W - t M^-1 g`` and
      ``t = g . M^-1 W / g . M^-1 g`` (the mean tension), ``x* = H / alpha``,
      ``nu = -(2/m) lam``.

    Writes ``x`` and ``ws.nu``; uses ``J``, ``K``, ``r``, ``c``, ``d`` and ``grad`` as work
    space. Returns False, with ``x`` and ``nu`` unchanged, where a chord is zero, a cable is
    vertical (min-variance), or ``M`` is not safely positive definite: the caller then runs
    :func:`newton` (tests/test_straight_start.py checks the two agree).
    """
    _, c, J, _, grad, K, r, d, nu, _, _, _, _ = ws
    n, m = A.shape
    t = 0.0
    for i in range(m):
        ch = chord[i]
        if not (ch > 0.0):
            return False
        alpha = l[i] / ch
        dv = h[i] / ch
        for k in range(n):
            J[k, i] = A[k, i] + B[k, i] * dv
        if objective == MIN_VARIANCE:
            if not (alpha > 0.0):
                return False
            d[i] = 1.0 / (alpha * alpha)
        elif objective == MIN_NORM:
            d[i] = 1.0 / (alpha * alpha + dv * dv)
        else:
            d[i] = 1.0
        grad[i] = alpha
    for k in range(n):
        bk = W[k]
        gk = 0.0
        for i in range(m):
            if objective == MIN_VARIANCE:
                gk += J[k, i] / grad[i]
            elif objective != MIN_NORM:
                bk -= J[k, i] * mid[i]
        r[k] = bk
        r[n + k] = gk
        c[k] = gk
        for j in range(k + 1):
            v = 0.0
            for i in range(m):
                v += J[k, i] * J[j, i] * d[i]
            K[k, j] = v
    if not _ldl(K, n):
        return False
    _ldl_solve(K, r, np.int64(0), n)
    if objective == MIN_VARIANCE:
        _ldl_solve(K, r, n, n)
        num = 0.0
        den = 0.0
        for k in range(n):
            num += c[k] * r[k]
            den += c[k] * r[n + k]
        if not (den > 0.0):
            return False
        t = num / den
        for k in range(n):
            r[k] -= t * r[n + k]             # lam
    # x* and the step from x = 1, shortened as newton's unbounded step is
    tt = 1.0
    for i in range(m):
        v = 0.0
        for k in range(n):
            v += J[k, i] * r[k]
        if objective == MIN_VARIANCE:
            xi = (t + v / grad[i]) / grad[i]
        elif objective == MIN_NORM:
            xi = d[i] * v
        else:
            xi = mid[i] + v
        step = xi - 1.0
        d[i] = step
        if 1.0 + step < 0.1:
            tt = min(tt, 0.9 / (-step))
    scale = -2.0 / m if objective == MIN_VARIANCE else -2.0
    for k in range(n):
        nu[k] = scale * r[k]
    for i in range(m):
        x[i] = 1.0 + tt * d[i]
    return True


@numba.njit(cache=True, error_model="numpy")
def _ldl(K, n):
    """LDL^T of the symmetric positive definite ``K[:n, :n]`` (its lower triangle), in place.

    ``K[k, k]`` becomes ``D_k``, ``K[k, j < k]`` the unit lower factor. False where a pivot
    is not safely positive (below 1e-14 of its diagonal entry, or NaN).
    """
    for k in range(n):
        for j in range(k):
            v = K[k, j]
            for q in range(j):
                v -= K[k, q] * K[j, q] * K[q, q]
            K[k, j] = v / K[j, j]
        v = K[k, k]
        for q in range(k):
            v -= K[k, q] * K[k, q] * K[q, q]
        if not (v > 1e-14 * K[k, k]):
            return False
        K[k, k] = v
    return True


@numba.njit(cache=True, error_model="numpy")
def _ldl_solve(K, y, o, n):
    """Solve ``(L D L^T) z = y[o:o + n]`` in place, the factor from :func:`_ldl`."""
    for k in range(n):
        v = y[o + k]
        for j in range(k):
            v -= K[k, j] * y[o + j]
        y[o + k] = v
    for k in range(n):
        y[o + k] /= K[k, k]
    for k in range(n - 1, -1, -1):
        v = y[o + k]
        for j in range(k + 1, n):
            v -= K[j, k] * y[o + j]
        y[o + k] = v


@numba.njit(cache=True, error_model="numpy", inline="always")
def to_boundary(x, d, lo, hi):
    """Largest step in (0, 1] along ``d`` that keeps ``x`` strictly inside [lo, hi].

    Fraction to the boundary 0.99: the step stops 1 % short of the nearest bound.
    """
    t = 1.0
    for i in range(x.shape[0]):
        if d[i] < 0.0:
            t = min(t, 0.99 * (x[i] - lo[i]) / (-d[i]))
        elif d[i] > 0.0:
            t = min(t, 0.99 * (hi[i] - x[i]) / d[i])
    return t


@numba.njit(cache=True, error_model="numpy", inline="always")
def trial_point(x, d, t, lo, hi, x_trial):
    """Fill ``x_trial = x + t d`` inside the box.

    A component that rounding puts on or past a bound goes halfway from ``x`` to that bound.
    """
    for i in range(x.shape[0]):
        x_trial[i] = x[i] + t * d[i]
        if not (lo[i] < x_trial[i] < hi[i]):
            x_trial[i] = x[i] + 0.5 * ((lo[i] if d[i] < 0.0 else hi[i]) - x[i])


@numba.njit(cache=True, error_model="numpy")
def _barrier_merit(x, st, objective, mid, lo, hi, mu, rho, A, B, W, c):
    f = objective_value(x, st, objective, mid)
    for i in range(x.shape[0]):
        f -= mu * (math.log(x[i] - lo[i]) + math.log(hi[i] - x[i]))
    return f + rho * residual_l1(x, st, A, B, W, c)


@numba.njit(cache=True, error_model="numpy")
def barrier(x, l, h, w, ea, A, B, W, objective, mid, lo, hi, max_iter, ws):
    """Primal barrier method with an l1-merit line search inside the box [lo, hi].

    Minimises ``f - mu sum(log(x - lo) + log(hi - x))`` subject to ``G(x) = W`` for a
    falling ``mu``, each by Newton-KKT steps kept inside the box (fraction to the boundary
    0.99) and shortened until the merit ``f + barrier + rho |c|_1`` falls (Armijo). Converged
    means equilibrium within EQ_TOL and ``mu`` at its floor: the answer is within
    ``2 m mu_floor`` of the optimum of the objective. ``x`` must start strictly inside.
    Returns (converged, iterations).
    """
    st, c, J, Hm, grad, K, r, d, nu, active, free, x_trial, _ = ws
    n, m = A.shape
    scale = 1e-300
    for k in range(n):
        scale = max(scale, abs(W[k]))
    fscale = (scale / m) ** 2
    mu = BARRIER_MU_START * fscale
    mu_floor = BARRIER_MU_FLOOR * fscale
    rho = 0.0
    size = m + n
    evaluate(l, h, w, ea, x, st)
    for k in range(n):
        nu[k] = 0.0
    best_c = np.inf
    last_c = np.inf
    for it in range(max_iter):
        cmax = residual(x, st, A, B, W, c)
        jacobian(st, A, B, J)
        hessian(x, st, objective, mid, nu, B, grad, Hm, np.bool_(True))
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
        if not lin_solve(K, r, size):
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
        t = to_boundary(x, d, lo, hi)
        phi0 = _barrier_merit(x, st, objective, mid, lo, hi, mu, rho, A, B, W, c)
        dphi = slope - rho * cnorm
        accepted = False
        for _ in range(LINE_SEARCH_HALVINGS):
            trial_point(x, d, t, lo, hi, x_trial)
            evaluate(l, h, w, ea, x_trial, st)
            phi = _barrier_merit(x_trial, st, objective, mid, lo, hi, mu, rho, A, B, W, c)
            if phi <= phi0 + 1e-4 * t * min(dphi, 0.0) or t * dmax <= 1e-15 * xmax:
                accepted = True
                break
            t *= 0.5
        for i in range(m):
            x[i] = x_trial[i]
        for k in range(n):
            nu[k] = r[m + k]
        cmax = residual(x, st, A, B, W, c)
        feasible = cmax <= EQ_TOL * scale
        if not accepted and not feasible:
            return False, it + 1
        best_c = min(best_c, cmax)
        if it % STAGNATION_WINDOW == STAGNATION_WINDOW - 1:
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
def bounds_met(x, st, tmin, tmax):
    for i in range(x.shape[0]):
        tol = BOUND_TOL * tmax[i]
        t_up = max(st[C_T_A, i], st[C_T_B, i])
        if st[C_T_LOW, i] < tmin[i] - tol or t_up > tmax[i] + tol or not (x[i] > 0.0):
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def inextensible(ea):
    if ea is None:
        return True
    for i in range(ea.shape[0]):
        if math.isfinite(ea[i]):
            return False
    return True


@numba.njit(cache=True, error_model="numpy")
def in_box(x, lo, hi):
    for i in range(x.shape[0]):
        if not (lo[i] <= x[i] <= hi[i]):
            return False
    return True
