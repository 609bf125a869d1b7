"""Feasibility verdicts: reach, and dual certificates that no tensions within bounds exist.

Every verdict here is a proof, never a guess (docs/physics.md §5):

- :func:`reach_verdict`: no positive horizontal pulls balance the horizontal wrench (a cone
  test on the cables' horizontal directions), or every exit is at or below the platform;
- :func:`pairwise_certificate` (point mass, inextensible cables): weak duality on the
  vertical pull, with multipliers of the two horizontal equations from pairs of cables;
  :func:`split_certificate` the same on the pieces of a bisected box, where the duality gap
  of the whole box leaves no proof;
- :func:`certificate` (any platform, elastic too): weak duality on all rows for given
  multipliers (phase one's least residual gives them).

Both certificates rest on a checked property of a cable's vertical pull ``V(x)``: the sign
of ``V''`` in the chord tension runs -, +, - (concave, convex, concave; an inextensible cable
has no second -, a cable whose exit is below the platform is concave), so that every 1-D
extreme they need is exact (:func:`_max_1d`, docs/physics.md §5).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..physics.catenary import cable_kernel
from ..physics.elastic import elastic_pull
from ._newton import stiffness
from .tolerances import (
    CERTIFICATE_TOL,
    COMPASS_STEPS,
    MAX_1D_INFLECTION,
    MAX_1D_NEWTON,
    MAX_1D_SCAN,
    MAX_1D_SCAN_STEP,
    SPLIT_BOXES,
)

__all__ = ["certificate", "pairwise_certificate", "reach_verdict", "split_certificate"]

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
def _pull(l, h, w, ea, x):
    """Return a cable's vertical pull ``(V, dV/dx, d2V/dx2)`` [N, -, 1/N], exact.

    The pull on the platform and its derivatives in the chord tension; ``ea`` None:
    inextensible. An elastic cable's ``V''`` within its round-off estimate of zero is returned
    as minus that estimate.
    """
    if ea is None:
        s = cable_kernel(l, h, w, x)
        return s.V_A, s.dV, s.d2V
    v, dv, d2v, err = elastic_pull(l, h, w, ea, x)
    if math.isfinite(d2v) and not (abs(d2v) > err):
        # round-off alone (a taut, stiff cable): read as concave, the true |V''| being at
        # most 2 err there, so that a stretch of such values is one of the shape's concave
        # pieces (docs/physics.md §5)
        d2v = -err
    return v, dv, d2v


@numba.njit(cache=True, error_model="numpy")
def _sign_change(l, h, w, ea, a, b, fa, fb):
    """Return the x in [a, b] where ``V''`` changes sign; NaN if an evaluation is not finite.

    ``V''(a) = fa`` and ``V''(b) = fb`` have opposite signs. Regula falsi (Illinois) on log
    x, with a bisection where the bracket does not halve in two steps (``V''`` spans decades:
    regula falsi alone can crawl), and every trial at least 0.4 of the tolerance (1e-12 in
    log x) from both ends, so that a converged end closes the bracket.
    """
    sign = 1.0 if fa < 0.0 else -1.0        # sign * V'' rises through zero
    u0 = math.log(a)
    u1 = math.log(b)
    f0 = sign * fa
    f1 = sign * fb
    side = 0
    slow = 0
    for _ in range(MAX_1D_INFLECTION):
        width = u1 - u0
        tol = 1e-12 * max(1.0, abs(u0))
        if width <= tol:
            break
        u = (u0 * f1 - u1 * f0) / (f1 - f0)
        if slow >= 2 or not (u0 < u < u1):
            u = 0.5 * (u0 + u1)
            slow = 0
        u = min(max(u, u0 + 0.4 * tol), u1 - 0.4 * tol)
        f = sign * _pull(l, h, w, ea, math.exp(u))[2]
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
    return min(max(math.exp(0.5 * (u0 + u1)), a), b)


@numba.njit(cache=True, error_model="numpy")
def _convex_piece(l, h, w, ea, a, b, fa, fb):
    """Return ``(x1, x2)``, the part of [a, b] where the vertical pull V is convex.

    ``x1 = x2 = b``: none. ``V''(a) = fa``, ``V''(b) = fb``; NaN where an evaluation is not
    finite.

    Rests on the checked shape of ``V''`` in the chord tension (tests/test_physics.py,
    docs/physics.md §5): its sign runs -, +, -, any part possibly absent. An inextensible cable
    has no second - (V is concave, then convex); a cable whose exit is not above the platform
    is concave throughout. So only an elastic cable with its exit above can hide a convex piece
    between two ends where ``V'' < 0`` (a slack lower end, an upper end past the stretch's
    inflection): there a scan of ``V''`` on log x, in steps of MAX_1D_SCAN_STEP (wider on
    boxes past MAX_1D_SCAN steps), stops at the first positive value, and the two sign changes
    either side of it bound the piece. ``V''`` itself is not unimodal there (it has a minimum
    past the second sign change), so a search for its largest value could miss the piece; the
    scan misses only a piece narrower than its step (docs/physics.md §5: the sizes).
    """
    if fa >= 0.0 and fb >= 0.0:
        return a, b
    if fa < 0.0 and fb > 0.0:
        return _sign_change(l, h, w, ea, a, b, fa, fb), b
    if fa > 0.0 and fb < 0.0:
        return a, _sign_change(l, h, w, ea, a, b, fa, fb)
    if ea is None or not (h > 0.0):
        return b, b
    # scan log x for a point of the convex piece, from a up
    u0 = math.log(a)
    k = min(MAX_1D_SCAN, int(math.ceil((math.log(b) - u0) / MAX_1D_SCAN_STEP)))
    left = a
    fl = fa
    mid = math.nan
    fm = 0.0
    for j in range(1, k):
        x = math.exp(u0 + (math.log(b) - u0) * j / k)
        f = _pull(l, h, w, ea, x)[2]
        if not math.isfinite(f):
            return math.nan, math.nan
        if f > 0.0:
            mid = x
            fm = f
            break
        left = x
        fl = f
    if not (mid > 0.0):
        return b, b
    return (_sign_change(l, h, w, ea, left, mid, fl, fm),
            _sign_change(l, h, w, ea, mid, b, fm, fb))


@numba.njit(cache=True, error_model="numpy")
def _concave_max(l, h, w, ea, p, q, lo, hi, gl, gh):
    """Return an upper bound on g = p x + q V(x) over [lo, hi], where g is concave.

    ``g'`` is ``gl`` at lo and ``gh`` at hi; -inf where the maximum is an endpoint (the
    caller has those), NaN where an evaluation is not finite.
    The stationary point by Newton's method (``g'' = q V''``) kept inside a bisection bracket;
    the tangent at a point y of the last bracket bounds the whole piece,
    ``g(x) <= g(y) + |g'(y)| (hi - lo)``, since g is concave there.
    """
    if not (hi > lo and gl > 0.0 > gh):
        return -math.inf
    width = hi - lo
    y = lo + width * gl / (gl - gh)
    for _ in range(MAX_1D_NEWTON):
        if not (lo < y < hi):
            y = 0.5 * (lo + hi)
        _, dvy, d2y = _pull(l, h, w, ea, y)
        gy = p + q * dvy
        if not math.isfinite(gy + d2y):
            return math.nan
        if gy > 0.0:
            lo = y
        elif gy < 0.0:
            hi = y
        done = gy == 0.0 or hi - lo <= 1e-15 * hi
        curv = q * d2y
        if curv < 0.0:
            step = -gy / curv
            done = done or abs(step) <= 1e-15 * y
            y += step
        else:
            y = 0.5 * (lo + hi)
        if done:
            break
    y = min(max(y, lo), hi)                 # a last step may leave the concave piece
    vy, dvy, _ = _pull(l, h, w, ea, y)
    return p * y + q * vy + abs(p + q * dvy) * width


@numba.njit(cache=True, error_model="numpy")
def _piecewise_max(l, h, w, ea, p, q, a, va, da, b, vb, db, x1, x2):
    """Return an upper bound on g = p x + q V(x) over [a, b], tight to round-off.

    V is concave but on [x1, x2], where it is convex; V and V' at a and b are given. NaN
    where an evaluation is not finite. g is convex where ``q V'' > 0``, with its maximum at an
    end of that piece; on the pieces where it is concave (:func:`_concave_max`) the maximum
    may be inside.
    """
    best = max(p * a + q * va, p * b + q * vb)
    if q == 0.0:
        return best
    if x1 == a:
        v1, d1 = va, da
    elif x1 == b:
        v1, d1 = vb, db
    else:
        v1, d1, _ = _pull(l, h, w, ea, x1)
    if x2 == b:
        v2, d2 = vb, db
    else:
        v2, d2, _ = _pull(l, h, w, ea, x2)
    if not math.isfinite(v1 + d1 + v2 + d2):
        return math.nan
    best = max(best, p * x1 + q * v1, p * x2 + q * v2)
    if q > 0.0:
        c1 = _concave_max(l, h, w, ea, p, q, a, x1, p + q * da, p + q * d1)
        c2 = _concave_max(l, h, w, ea, p, q, x2, b, p + q * d2, p + q * db)
    else:
        c1 = _concave_max(l, h, w, ea, p, q, x1, x2, p + q * d1, p + q * d2)
        c2 = -math.inf
    if math.isnan(c1) or math.isnan(c2):
        return math.nan
    return max(best, c1, c2)


@numba.njit(cache=True, error_model="numpy")
def _max_1d(l, h, w, ea, p, q, a, b):
    """Return an upper bound on max over x in [a, b] of g(x) = p x + q V(x), tight to round-off.

    ``ea`` None: inextensible. NaN where an evaluation is not finite (a NaN proves nothing).

    The convex piece of V (:func:`_convex_piece`) splits [a, b] into pieces where g is concave
    or convex (:func:`_piecewise_max`).
    """
    va, da, fa = _pull(l, h, w, ea, a)
    ga = p * a + q * va
    if not math.isfinite(ga + da + fa):
        return math.nan
    if not (b > a):
        return ga
    vb, db, fb = _pull(l, h, w, ea, b)
    gb = p * b + q * vb
    if not math.isfinite(gb + db + fb):
        return math.nan
    if q == 0.0:
        return max(ga, gb)
    x1, x2 = _convex_piece(l, h, w, ea, a, b, fa, fb)
    if not math.isfinite(x1 + x2):
        return math.nan
    return _piecewise_max(l, h, w, ea, p, q, a, va, da, b, vb, db, x1, x2)


@numba.njit(cache=True, error_model="numpy")
def _inflection(l, h, w, lo, hi):
    """Return the chord tension in [lo, hi] above which an inextensible cable's V is convex.

    hi: concave throughout, lo: convex throughout; NaN where an evaluation is not finite.
    """
    fa = _pull(l, h, w, None, lo)[2]
    fb = _pull(l, h, w, None, hi)[2]
    if not math.isfinite(fa + fb):
        return math.nan
    return _convex_piece(l, h, w, None, lo, hi, fa, fb)[0]


@numba.njit(cache=True, error_model="numpy")
def _dual_bound(l, h, w, ax, ay, lo, hi, infl, lam0, lam1, W, upper):
    """Weak-duality bound on the vertical pull over Q = {x in box : horizontal equilibrium}.

    For any multipliers lam of the two horizontal equations,
    ``max_Q sum V_i <= lam.W_xy + sum_i max_{x_i} (V_i(x_i) - lam.a_i x_i)`` (``upper``), and
    ``min_Q sum V_i >= lam.W_xy + sum_i min_{x_i} (V_i(x_i) - lam.a_i x_i)``; each 1-D extreme
    is :func:`_piecewise_max` of ``+-(V_i - s x)``, V_i convex above ``infl[i]``. NaN (no
    proof) where an evaluation is not finite.
    """
    total = lam0 * W[0] + lam1 * W[1]
    for i in range(l.shape[0]):
        s = lam0 * ax[i] + lam1 * ay[i]
        q = 1.0 if upper else -1.0
        a = lo[i]
        b = hi[i]
        va, da, _ = _pull(l[i], h[i], w[i], None, a)
        vb, db, _ = _pull(l[i], h[i], w[i], None, b)
        v = _piecewise_max(l[i], h[i], w[i], None, -q * s, q, a, va, da, b, vb, db, infl[i], b)
        total += q * v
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
def split_certificate(l, h, w, alpha, ux, uy, lo, hi, W, x_hint, infl, ax, ay, slope,
                      lam_out, stack):
    """Return True when :func:`pairwise_certificate` proves every piece of a bisection empty.

    Weak duality bounds the pull over the convex hull of what the cables can give, so near
    the edge of the feasible set a box may hold no equilibrium and yet no multipliers prove
    it. On a smaller box each cable's pull is nearer a straight line: depth first, a box that one
    certificate does not prove is halved on log x along its widest finite interval, at most
    SPLIT_BOXES boxes in all. The union of the pieces is the box, so all proved is a proof.
    ``stack`` (2 SPLIT_BOXES + 2, m) is work space. ``lam_out`` leaves with the multipliers
    of the piece that holds ``x_hint`` (clipped into the box: the solver's best point), from
    which the limit names the bound (docs/physics.md §5): the pieces' certificates may name
    different bounds, and that piece is the one nearest to an equilibrium.
    """
    m = l.shape[0]
    for i in range(m):
        stack[0, i] = lo[i]
        stack[1, i] = hi[i]
    top = 1
    tested = 0
    kept0 = kept1 = kept2 = 0.0
    while top > 0:
        top -= 1
        a = stack[2 * top]
        b = stack[2 * top + 1]
        if tested == SPLIT_BOXES:
            return False
        tested += 1
        if pairwise_certificate(l, h, w, alpha, ux, uy, a, b, W, x_hint, infl, ax, ay, slope,
                                lam_out, np.int64(COMPASS_STEPS)):
            holds = True
            for i in range(m):
                xi = min(max(x_hint[i], lo[i]), hi[i]) if math.isfinite(x_hint[i]) else lo[i]
                holds = holds and a[i] <= xi <= b[i]
            if holds or tested == 1:
                kept0, kept1, kept2 = lam_out[0], lam_out[1], lam_out[2]
            continue
        k = -1
        widest = 0.0
        for i in range(m):
            if a[i] > 0.0 and math.isfinite(b[i]) and math.log(b[i] / a[i]) > widest:
                widest = math.log(b[i] / a[i])
                k = i
        if k < 0 or widest < 1e-6:
            return False
        # the lower half stays in place, the upper half is pushed above it
        middle = math.sqrt(a[k]) * math.sqrt(b[k])
        for i in range(m):
            stack[2 * top + 2, i] = a[i]
            stack[2 * top + 3, i] = b[i]
        stack[2 * top + 1, k] = middle
        stack[2 * top + 2, k] = middle
        top += 2
    lam_out[0] = kept0
    lam_out[1] = kept1
    lam_out[2] = kept2
    return True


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

    Each maximum is at least the larger of its ends' values, so where those already sum to
    ``lam . W`` (less the tolerance's part that does not depend on the maxima) nothing can be
    proved, and the 1-D maxima are not searched: the same answer, sooner.
    """
    n, m = A.shape
    lw = 0.0
    lnorm = 0.0
    for k in range(n):
        lw += lam[k] * W[k]
        lnorm += abs(lam[k]) * (abs(W[k]) + 1.0)
    ends = 0.0
    for i in range(m):
        p, q = cable_term(lam, A, B, i)
        k_i = stiffness(ea, i)
        end = p * lo[i] + q * _pull(l[i], h[i], w[i], k_i, lo[i])[0]
        if hi[i] > lo[i]:                   # as _max_1d: a box of one point is its lower end
            end = max(end, p * hi[i] + q * _pull(l[i], h[i], w[i], k_i, hi[i])[0])
        ends += end
    if ends >= lw - CERTIFICATE_TOL * lnorm:
        return False
    total = 0.0
    size = 0.0
    for i in range(m):
        p, q = cable_term(lam, A, B, i)
        v = _max_1d(l[i], h[i], w[i], stiffness(ea, i), p, q, lo[i], hi[i])
        total += v
        size += abs(v)
    return total < lw - CERTIFICATE_TOL * (lnorm + size)
