"""Feasibility verdicts: reach, and dual certificates that no tensions within bounds exist.

Every verdict here is a proof, never a guess (docs/physics.md §5):

- :func:`reach_verdict`: no positive horizontal pulls balance the horizontal wrench (a cone
  test on the cables' horizontal directions), or every exit is at or below the platform;
- :func:`pairwise_certificate` (point mass, inextensible cables): weak duality on the
  vertical pull, with multipliers of the two horizontal equations from pairs of cables;
- :func:`certificate` (any platform, elastic too): weak duality on all rows for given
  multipliers (phase one's least residual gives them).

Both certificates rest on a checked property of a cable's vertical pull ``V(x)``: concave,
then convex in the chord tension, with one inflection (concave only when the exit is below
the platform), so that every 1-D extreme they need is exact.
"""

from __future__ import annotations

import math

import numba

from ..physics.catenary import cable_kernel
from ..physics.elastic import elastic_kernel
from ._newton import stiffness
from .tolerances import (
    CERTIFICATE_TOL,
    EXTREME_ITERATIONS,
    INFLECTION_BISECTIONS,
    MAX_1D_BISECTIONS,
    MAX_1D_GOLDEN,
    MAX_1D_INFLECTION,
    MAX_1D_NEWTON,
)

__all__ = ["certificate", "pairwise_certificate", "reach_verdict"]

_TWO_PI = 2.0 * math.pi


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
def _inflection(l, h, w, lo, hi):
    """Chord tension in [lo, hi] where d2V/dx2 changes sign (hi if it stays negative).

    Checked property of the catenary (tests/test_physics.py): for an exit above the platform
    ``V`` is concave, then convex, with one inflection; for an exit below it, concave.
    """
    if w == 0.0:
        return hi
    if cable_kernel(l, h, w, hi).d2V <= 0.0:
        return hi
    if cable_kernel(l, h, w, lo).d2V >= 0.0:
        return lo
    a = math.log(lo)
    b = math.log(hi)
    for _ in range(INFLECTION_BISECTIONS):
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
        return ra.V_A - s * a
    rb = cable_kernel(l, h, w, b)
    ga = ra.dV - s
    gb = rb.dV - s
    sign = 1.0 if find_max else -1.0
    # phi' falls (concave) when maximising, rises (convex) when minimising
    if sign * ga <= 0.0:
        return ra.V_A - s * a
    if sign * gb >= 0.0:
        return rb.V_A - s * b
    lo_ = a
    hi_ = b
    x = 0.5 * (a + b)
    for _ in range(EXTREME_ITERATIONS):
        r = cable_kernel(l, h, w, x)
        g = r.dV - s
        if sign * g > 0.0:
            lo_ = x
        else:
            hi_ = x
        xn = x - g / r.d2V if r.d2V != 0.0 else 0.5 * (lo_ + hi_)
        if not (lo_ < xn < hi_):
            xn = 0.5 * (lo_ + hi_)
        done = abs(xn - x) <= 1e-13 * x or hi_ - lo_ <= 1e-13 * hi_
        x = xn
        if done:
            break
    best = cable_kernel(l, h, w, x).V_A - s * x
    for y in (lo_, hi_):
        v = cable_kernel(l, h, w, y).V_A - s * y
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
            v = _extreme_1d(l[i], h[i], w[i], s, lo[i], cut, upper)
            v = max(v, cable_kernel(l[i], h[i], w[i], hi[i]).V_A - s * hi[i])
        else:
            v = _extreme_1d(l[i], h[i], w[i], s, cut, hi[i], upper)
            v = min(v, cable_kernel(l[i], h[i], w[i], lo[i]).V_A - s * lo[i])
        total += v
    return total


@numba.njit(cache=True, error_model="numpy", inline="always")
def _proof(lam_out, b0, b1, upper):
    """Write the multipliers of all three rows, as :func:`certificate` takes them."""
    sign = 1.0 if upper else -1.0
    lam_out[0] = -sign * b0
    lam_out[1] = -sign * b1
    lam_out[2] = sign
    return True


@numba.njit(cache=True, error_model="numpy")
def pairwise_certificate(l, h, w, alpha, ux, uy, lo, hi, W, x_hint, infl, ax, ay, slope,
                         lam_out, compass_steps):
    """Return True when weak duality proves that no x in [lo, hi] holds the platform.

    Candidate multipliers come from pairs of cables (``lam.a_j = dV_j``, ``lam.a_k = dV_k``:
    the dual of a vertex of Q, at the slopes of ``x_hint``) and lam = 0; a compass search of
    at most ``compass_steps`` steps then refines the best (COMPASS_STEPS: the full search;
    0: the pairs alone, a quick test that proves most infeasible poses and costs little on
    feasible ones). Any lam that pushes the upper bound below W_z, or the lower bound above
    it, is a proof (up to the 1e-9 |W| tolerance); its multipliers of the three rows (those
    :func:`certificate` would take) are left in ``lam_out`` (3,).
    """
    m = l.shape[0]
    tol = CERTIFICATE_TOL * max(abs(W[0]), abs(W[1]), abs(W[2]), 1.0)
    for i in range(m):
        ax[i] = alpha[i] * ux[i]
        ay[i] = alpha[i] * uy[i]
        infl[i] = _inflection(l[i], h[i], w[i], lo[i], hi[i])
        xi = min(max(x_hint[i], lo[i]), hi[i]) if math.isfinite(x_hint[i]) else lo[i]
        slope[i] = cable_kernel(l[i], h[i], w[i], xi).dV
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
            return _proof(lam_out, b0, b1, upper)
        step = 0.1 * (abs(b0) + abs(b1)) + 0.01
        for _ in range(compass_steps):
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
                return _proof(lam_out, b0, b1, upper)
            if not improved:
                step *= 0.5
                if step < 1e-9 * (abs(b0) + abs(b1) + 1e-3):
                    break
    return False


@numba.njit(cache=True, error_model="numpy")
def _dv(l, h, w, ea, x):
    """``dV/dx`` of a cable; ``ea`` None: inextensible (what ``ea = inf`` gives)."""
    if ea is None:
        return cable_kernel(l, h, w, x).dV
    return elastic_kernel(l, h, w, ea, x).dV


@numba.njit(cache=True, error_model="numpy")
def _v(l, h, w, ea, x):
    """``V_A`` of a cable; ``ea`` None: inextensible (what ``ea = inf`` gives)."""
    if ea is None:
        return cable_kernel(l, h, w, x).V_A
    return elastic_kernel(l, h, w, ea, x).V_A


@numba.njit(cache=True, error_model="numpy")
def _max_1d_golden(l, h, w, ea, p, q, a, b):
    """Return an upper bound on max over x in [a, b] of g(x) = p x + q V(x), tight to round-off.

    The elastic cables' search (:func:`_max_1d`); ``d2V`` of an elastic cable is the
    inextensible one's, so this one finds the inflection from ``V'`` alone.

    Uses the checked shape of a cable's vertical pull (tests/test_physics.py): ``V`` is concave
    then convex in x (one inflection; concave only when the exit is below the platform), so
    ``V'`` falls then rises. Golden section on ``V'`` finds the inflection; on the piece where
    g is concave its maximiser is an endpoint or the one root of ``g'``, bracketed by
    bisection, and the concavity bound ``g(y) + |g'(y)| (bracket width)`` covers the rest; on
    the piece where g is convex the maximum is an endpoint.
    """
    ga = p * a + q * _v(l, h, w, ea, a)
    if not (b > a):
        return ga
    gb = p * b + q * _v(l, h, w, ea, b)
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
    for _ in range(MAX_1D_GOLDEN):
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
    best = max(best, p * xi + q * _v(l, h, w, ea, xi))
    # g concave where q V'' < 0: below the inflection for q > 0, above it for q < 0
    lo_, hi_ = (a, xi) if q > 0.0 else (xi, b)
    if hi_ > lo_:
        gl = p + q * _dv(l, h, w, ea, lo_)
        gh = p + q * _dv(l, h, w, ea, hi_)
        if gl > 0.0 > gh:
            for _ in range(MAX_1D_BISECTIONS):
                mid = 0.5 * (lo_ + hi_)
                gm = p + q * _dv(l, h, w, ea, mid)
                if gm > 0.0:
                    lo_ = mid
                else:
                    hi_ = mid
                if hi_ - lo_ <= 1e-15 * hi_:
                    break
            for y in (lo_, hi_):
                gy = p * y + q * _v(l, h, w, ea, y)
                slope = abs(p + q * _dv(l, h, w, ea, y))
                best = max(best, gy + slope * (hi_ - lo_))
    return best


@numba.njit(cache=True, error_model="numpy")
def _v_derivatives(l, h, w, x):
    """``(V_A, dV/dx, d2V/dx2)`` of an inextensible cable."""
    s = cable_kernel(l, h, w, x)
    return s.V_A, s.dV, s.d2V


@numba.njit(cache=True, error_model="numpy")
def _max_1d(l, h, w, ea, p, q, a, b):
    """Return an upper bound on max over x in [a, b] of g(x) = p x + q V(x), tight to round-off.

    ``ea`` None (inextensible): uses the checked shape of a cable's vertical pull
    (tests/test_physics.py): ``V`` is concave then convex in x (one inflection; concave only
    when the exit is below the platform), so ``V''`` changes sign once, from - to +. Regula
    falsi (Illinois) on the sign of ``V''`` over log x finds the inflection; on the piece
    where g is concave its maximiser is an endpoint or the one root of ``g'``, found by
    Newton's method kept inside a bisection bracket, and the tangent at the last point of
    that bracket bounds the whole piece (``g(x) <= g(y) + g'(y)(x - y)`` where g is concave);
    on the piece where g is convex the maximum is an endpoint. NaN where an evaluation is
    not finite (a NaN proves nothing). Elastic cables: :func:`_max_1d_golden`.
    """
    if ea is not None:
        return _max_1d_golden(l, h, w, ea, p, q, a, b)
    va, dva, d2a = _v_derivatives(l, h, w, a)
    ga = p * a + q * va
    if not math.isfinite(ga + dva + d2a):
        return math.nan
    if not (b > a):
        return ga
    vb, dvb, d2b = _v_derivatives(l, h, w, b)
    gb = p * b + q * vb
    if not math.isfinite(gb + dvb + d2b):
        return math.nan
    best = max(ga, gb)
    if q == 0.0:
        return best
    # the inflection xi: V'' < 0 below it, > 0 above it
    if not (d2a < 0.0):
        xi, dvi = a, dva                # convex on [a, b]
    elif not (d2b > 0.0):
        xi, dvi = b, dvb                # concave on [a, b]
    else:
        u0 = math.log(a)
        u1 = math.log(b)
        f0 = d2a
        f1 = d2b
        side = 0
        slow = 0
        for _ in range(MAX_1D_INFLECTION):
            width = u1 - u0
            tol = 1e-12 * max(1.0, abs(u0))
            if width <= tol:
                break
            u = (u0 * f1 - u1 * f0) / (f1 - f0)
            if slow >= 2 or not (u0 < u < u1):
                u = 0.5 * (u0 + u1)     # V'' spans decades: regula falsi alone can crawl
                slow = 0
            # at least 0.4 tol from either end, so that a converged end closes the bracket
            u = min(max(u, u0 + 0.4 * tol), u1 - 0.4 * tol)
            f = _v_derivatives(l, h, w, math.exp(u))[2]
            if not math.isfinite(f):
                return math.nan
            if f < 0.0:
                u0, f0 = u, f
                if side < 0:
                    f1 *= 0.5
                side = -1
            elif f > 0.0:
                u1, f1 = u, f
                if side > 0:
                    f0 *= 0.5
                side = 1
            else:
                u0 = u
                u1 = u
            slow = slow + 1 if u1 - u0 > 0.5 * width else 0
        xi = min(max(math.exp(0.5 * (u0 + u1)), a), b)
        vi, dvi, _ = _v_derivatives(l, h, w, xi)
        gi = p * xi + q * vi
        if not math.isfinite(gi + dvi):
            return math.nan
        best = max(best, gi)
    # g concave where q V'' < 0: below the inflection for q > 0, above it for q < 0
    if q > 0.0:
        lo_, hi_, gl, gh = a, xi, p + q * dva, p + q * dvi
    else:
        lo_, hi_, gl, gh = xi, b, p + q * dvi, p + q * dvb
    if hi_ > lo_ and gl > 0.0 > gh:
        width = hi_ - lo_
        y = lo_ + width * gl / (gl - gh)
        for _ in range(MAX_1D_NEWTON):
            if not (lo_ < y < hi_):
                y = 0.5 * (lo_ + hi_)
            vy, dvy, d2y = _v_derivatives(l, h, w, y)
            gy = p + q * dvy
            if not math.isfinite(gy + d2y):
                return math.nan
            if gy > 0.0:
                lo_ = y
            elif gy < 0.0:
                hi_ = y
            done = gy == 0.0 or hi_ - lo_ <= 1e-15 * hi_
            curv = q * d2y
            if curv < 0.0:
                step = -gy / curv
                done = done or abs(step) <= 1e-15 * y
                y += step
            else:
                y = 0.5 * (lo_ + hi_)
            if done:
                break
        y = min(max(y, lo_), hi_)       # a last step may leave the concave piece
        vy, dvy, _ = _v_derivatives(l, h, w, y)
        gy = p * y + q * vy + abs(p + q * dvy) * width
        if not math.isfinite(gy):
            return math.nan
        best = max(best, gy)
    return best


@numba.njit(cache=True, error_model="numpy", inline="always")
def cable_term(lam, A, B, i):
    """``(lam . A_i, lam . B_i)``: cable i's term of a certificate is ``p x + q V(x)``."""
    p = 0.0
    q = 0.0
    for k in range(A.shape[0]):
        p += lam[k] * A[k, i]
        q += lam[k] * B[k, i]
    return p, q


@numba.njit(cache=True, error_model="numpy")
def certificate(l, h, w, ea, A, B, W, lo, hi, lam):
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
        p, q = cable_term(lam, A, B, i)
        v = _max_1d(l[i], h[i], w[i], stiffness(ea, i), p, q, lo[i], hi[i])
        total += v
        size += abs(v)
    return total < lw - CERTIFICATE_TOL * (lnorm + size)
