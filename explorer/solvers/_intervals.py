"""Per-cable tension bounds as intervals of chord tension, for inextensible and elastic cables.

Used by the kernel (:mod:`explorer.solvers._kernel`) and the min-max bracket: the smallest
tension along a cable rises with its chord tension ``x``; the largest is quasi-convex in
``x`` (it grows without bound as the cable goes slack and as it is pulled taut), so
``T_min <= smallest`` and ``largest <= T_max`` hold on one interval ``[lo, hi]``.
"""

from __future__ import annotations

import math

import numba

from ..physics.catenary import cable_kernel
from ..physics.elastic import elastic_kernel
from .tolerances import GOLDEN_ITERATIONS, INTERVAL_ITERATIONS

__all__ = ["cable_interval", "lower_end"]

# the brackets from the tension's bounds are widened by this much in log x: where a bound is
# tight (T_low = H when the cable dips below both ends) the crossing lies on it, and the
# evaluation there may fall short of the target by round-off
_MARGIN = 1e-9


@numba.njit(cache=True, error_model="numpy")
def _truth(x):
    """Return True for any float ``x``, typed as a run-time bool.

    A literal ``True`` or ``False`` argument makes numba compile the callee once more for it.
    """
    return x == x or x != x


@numba.njit(cache=True, error_model="numpy")
def _tension_of(l, h, w, ea, logx, upper):
    """Largest (``upper``) or smallest tension along a cable at chord tension exp(logx).

    Where the elastic solution does not exist in floating point (slack cables hanging a
    weight of 1e12 N and more, met only by the interval search) the inextensible values
    stand in: the smallest tension is H in both, the largest is far above any bound in both.
    ``ea`` None: an inextensible cable (what ``ea = inf`` gives, without the elastic code).
    """
    if ea is None:
        s = cable_kernel(l, h, w, math.exp(logx))
        return max(s.T_A, s.T_B) if upper else s.T_low
    r = elastic_kernel(l, h, w, ea, math.exp(logx))
    if math.isnan(r.T_A):
        s = cable_kernel(l, h, w, math.exp(logx))
        return max(s.T_A, s.T_B) if upper else s.T_low
    return max(r.T_A, r.T_B) if upper else r.T_low


@numba.njit(cache=True, error_model="numpy")
def _crossing(l, h, w, ea, a, b, target, upper):
    """Log x in [a, b] where the tension crosses ``target`` (Illinois regula falsi).

    The returned end is on the side where the bound holds.
    """
    fa = _tension_of(l, h, w, ea, a, upper) - target
    fb = _tension_of(l, h, w, ea, b, upper) - target
    side = 0
    nudged = False
    for _ in range(INTERVAL_ITERATIONS):
        tol = 1e-14 * max(1.0, abs(a), abs(b))
        if b - a <= tol:
            break
        cc = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (min(a, b) <= cc <= max(a, b)) or not math.isfinite(cc):
            cc = 0.5 * (a + b)
        near = min(a, b) + 0.5 * tol
        far = max(a, b) - 0.5 * tol
        if cc < near or cc > far:
            # the secant point is within half the tolerance of an end. Either that end is
            # that close to the root (a step of half the tolerance inward then closes the
            # bracket, as in Brent's method, where bisecting would halve it some twenty
            # times), or the other end's value is so large that the secant cannot move: the
            # first time such a step, the next time a bisection
            cc = 0.5 * (a + b) if nudged else min(max(cc, near), far)
            nudged = not nudged
        else:
            nudged = False
        fc = _tension_of(l, h, w, ea, cc, upper) - target
        if fc == 0.0:
            return cc
        if (fc > 0.0) == (fb > 0.0):
            b, fb = cc, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = cc, fc
            if side == 1:
                fb *= 0.5
            side = 1
    if upper:
        return a if fa <= 0.0 else b
    return a if fa >= 0.0 else b


@numba.njit(cache=True, error_model="numpy")
def _within(l, h, w, ea, a, b, target, upper):
    """:func:`_crossing` on ``[a, b]`` (log x) where two evaluations prove it brackets the crossing.

    The tension must be at most ``target`` at ``a`` and at least ``target`` at ``b`` (the
    smallest tension rises with x; the largest does on the taut side); NaN where they do
    not, or where ``[a, b]`` is not a finite interval, and the caller searches its whole range.
    """
    if not (a < b) or not math.isfinite(a) or not math.isfinite(b):
        return math.nan
    if not (_tension_of(l, h, w, ea, a, upper) <= target
            and _tension_of(l, h, w, ea, b, upper) >= target):
        return math.nan
    return _crossing(l, h, w, ea, a, b, target, upper)


@numba.njit(cache=True, error_model="numpy")
def lower_end(l, h, w, ea, tmin, tmax):
    """Smallest chord tension with T_min <= the smallest tension along the cable [N].

    Searched up to ``10 tmax``; returns ``inf`` when even that is too slack. ``ea`` is
    ``inf`` or None for an inextensible cable.
    """
    if w == 0.0:
        return max(tmin, 1e-300)
    upper = not _truth(tmax)        # False, a run-time bool: the smallest tension
    c = math.sqrt(l * l + h * h)
    small = math.log(1e-14 * (w * c + tmax + 1.0))
    big = math.log(tmax * 10.0 + 1.0)
    if l > 0.0 and tmin > 0.0:
        # the smallest tension lies between H = x l / c and x (docs/physics.md §5), so it
        # meets T_min between x = T_min and x = T_min c / l: a bracket of width log(c / l)
        # instead of the whole range, where two evaluations confirm it
        a = math.log(tmin) - _MARGIN
        b = math.log(tmin) + math.log(c / l) + _MARGIN
        if small < a and b < big:
            root = _within(l, h, w, ea, a, b, tmin, upper)
            if math.isfinite(root):
                return math.exp(root)
    if _tension_of(l, h, w, ea, small, upper) >= tmin:
        return math.exp(small)
    if _tension_of(l, h, w, ea, big, upper) < tmin:
        return math.inf
    return math.exp(_crossing(l, h, w, ea, small, big, tmin, upper))


@numba.njit(cache=True, error_model="numpy")
def cable_interval(l, h, w, ea, tmin, tmax):
    """Chord-tension interval [lo, hi] where T_min <= smallest and largest tension <= T_max.

    ``ea = inf`` (or None) for an inextensible cable. From a moderately taut reference
    (``x = 10 w c``) each end is found by regula falsi on log x; golden section looks for the
    minimum of the largest tension only when the reference itself breaks T_max. Returns
    (lo, hi); lo > hi when empty.
    """
    c = math.sqrt(l * l + h * h)
    if w == 0.0:
        return max(tmin, 1e-300), tmax
    small = math.log(1e-14 * (w * c + tmax + 1.0))
    big = math.log(tmax * 10.0 + 1.0)
    lo_min = lower_end(l, h, w, ea, tmin, tmax)
    upper = _truth(tmax)            # True, a run-time bool: the largest tension
    if lo_min > tmax * 10.0:
        return 1.0, 0.0
    ref = math.log(max(10.0 * w * c, 1e-300))
    ref = min(max(ref, small), big)
    if _tension_of(l, h, w, ea, ref, upper) > tmax:
        a = small
        b = big
        gr = 0.6180339887498949
        x1 = b - gr * (b - a)
        x2 = a + gr * (b - a)
        f1 = _tension_of(l, h, w, ea, x1, upper)
        f2 = _tension_of(l, h, w, ea, x2, upper)
        for _ in range(GOLDEN_ITERATIONS):
            if f1 < f2:
                b = x2
                x2 = x1
                f2 = f1
                x1 = b - gr * (b - a)
                f1 = _tension_of(l, h, w, ea, x1, upper)
            else:
                a = x1
                x1 = x2
                f1 = f2
                x2 = a + gr * (b - a)
                f2 = _tension_of(l, h, w, ea, x2, upper)
            if min(f1, f2) <= tmax or b - a < 1e-12:
                break
        ref = x1 if f1 <= f2 else x2
        if _tension_of(l, h, w, ea, ref, upper) > tmax:
            return 1.0, 0.0
    if _tension_of(l, h, w, ea, small, upper) <= tmax:
        lo_up = math.exp(small)
    elif lo_min > math.exp(ref) or (lo_min > 0.0 and _tension_of(l, h, w, ea, math.log(lo_min),
                                                                 upper) <= tmax):
        # the slack-side crossing lies at or below lo_min (the largest tension falls on
        # [small, ref]), so max(lo_min, lo_up) is lo_min: no search
        lo_up = lo_min
    else:
        # lo_min itself breaks T_max, so the slack-side crossing lies in [lo_min, ref], and
        # only its part above lo_min counts
        lo_up = math.exp(_crossing(l, h, w, ea, math.log(lo_min), ref, tmax, upper))
    # on the taut side the largest tension is at least x and exceeds it by about the weight
    # of the cable's drop (docs/physics.md §5): T_max is met near x = T_max, bracketed where
    # two evaluations confirm it
    root = _within(l, h, w, ea, max(ref, math.log(max(tmax - w * (abs(h) + c), 1e-300))),
                   math.log(tmax) + _MARGIN, tmax, upper)
    if math.isfinite(root):
        hi_up = math.exp(root)
    elif _tension_of(l, h, w, ea, big, upper) <= tmax:
        hi_up = math.exp(big)
    else:
        hi_up = math.exp(_crossing(l, h, w, ea, ref, big, tmax, upper))
    return max(lo_min, lo_up), hi_up
