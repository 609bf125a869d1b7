"""Clearance of a sagging cable to the floor and to axis-aligned box obstacles.

Compiled (numba) scalar geometry for the solver kernels, written on the curve parametrisation
of :mod:`.curve`, plus :func:`sample_curve`, a numpy convenience for reports and tests.

Conventions (docs/physics.md §1-§3): a cable hangs in the vertical plane through its platform
end ``A = (ax, ay, az)`` [m] and its exit ``B = A + l (ux, uy, 0) + h e_z``; in that plane
``xi`` [m] is horizontal from ``A`` towards ``B`` and ``zeta`` [m] the height above ``A``.
``l`` [m] is the span, ``h`` [m] the rise, ``w`` [N/m] the weight per (unstretched) length
(0: the massless straight cable), ``ea`` [N] the axial stiffness (``inf``: inextensible), ``H``
and ``V_A`` [N] the horizontal tension and the vertical pull on the platform, ``L0`` [m] the
unstretched length, as returned by :func:`explorer.physics.catenary.cable_kernel` or
:func:`explorer.physics.elastic.elastic_kernel`.

Environment: ``floor`` [m] is the height of the ground (``-inf``: no floor); ``radius`` [m] is
the attachment radius: the parts of the cable near its ends, within ``radius`` of ``A`` or of
``B``, are exempt. ``boxes`` is a ``(K, 6)`` float64 array of rows
``[min_x, min_y, min_z, max_x, max_y, max_z]`` [m]. A box with ``min_z <= floor`` is
*down-reaching* (a stand, a mast): its distance is measured as if it extended to ``-inf``, so
that a point's distance to it never decreases when the point rises. The others are
*overhanging* (roofs).

Notes
-----
The measured part of a cable is the arc between its first exit from the sphere of ``radius``
around ``A`` (walking from ``A``) and its first exit from the sphere around ``B`` (walking from
``B``). This is exactly "the points farther than ``radius`` from both ends" whenever the cable
leaves each sphere once, which holds unless the cable dips and comes back within ``radius`` of
an end (a U far slacker than its attachment radius; then the re-entering part is measured).

Monotonicity (docs/physics.md §9): with fixed ends, every interior point of a catenary
rises as its chord tension ``x`` grows, the curve tending to the chord. So the clearance to the
floor and to down-reaching boxes is non-decreasing in ``x`` and a clearance demand ``>= c`` is
a lower bound on ``x`` (:func:`clearance_bound`); the chord (``x -> inf``) is its limit. One
exception, from the attachment radius: the measured arc starts where the cable crosses an
end's sphere, and that crossing slides along the sphere as ``x`` changes (upwards, so the floor
clearance stays monotone; but sideways too). A box whose nearest measured point is that
crossing can therefore see its distance fall slightly as ``x`` grows, by at most about
``radius`` times the change of the cable's direction at that end; :func:`clearance_bound`'s
proofs (codes 1 and 2) hold up to that amount for such boxes.

Convexity (docs/physics.md §9): the signed distance to a convex set is convex in the point, and
a down-reaching box's never falls as the point rises; along a cable the plan position is affine
in ``xi`` and the height convex in ``xi``, so a down-reaching box's distance is convex in
``xi`` (unimodal in the cable's parameter, which grows with ``xi``): one Brent search finds its
minimum. An overhanging box's distance is the larger of those to the columns ``[min_z, inf)``
and ``(-inf, max_z]``, equal to the second above the box's mid-height: one search per arc above
it; the arc below it (two minima where a cable passes under a roof) is sampled.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .catenary import cable_kernel
from .curve import (
    CHORD,
    ELASTIC,
    INEXTENSIBLE,
    curve_point,
    evaluate,
    exit_a,
    exit_b,
    parametrise,
    vertex,
)
from .elastic import elastic_kernel

__all__ = [
    "ALL_BOXES",
    "BEYOND_X_HI",
    "CHORD_BLOCKED",
    "CLEAR",
    "DOWN_REACHING",
    "MODEL_FAILED",
    "OVERHANGING",
    "box_distance",
    "cable_clearance",
    "clearance_bound",
    "curve_point",
    "floor_clearance",
    "sample_curve",
    "window_empty",
]

#: :func:`clearance_bound` codes. ``CLEAR``: the returned chord tension clears.
CLEAR = 0
#: The chord (the limit x -> inf) itself is closer than the clearance: no tension clears.
CHORD_BLOCKED = 1
#: The chord clears but ``x_hi`` does not: more than ``x_hi`` is needed.
BEYOND_X_HI = 2
#: The cable model returned NaN (an elastic cable whose Newton solve failed).
MODEL_FAILED = 3

#: :func:`cable_clearance` selections: the floor and every box; the floor and the
#: down-reaching boxes (a lower bound on the tension); the overhanging boxes only. numpy
#: integers, not Python ones: numba types a Python int constant passed to a compiled
#: function as a literal, and compiles the callee once for each value.
ALL_BOXES = np.int64(0)
DOWN_REACHING = np.int64(1)
OVERHANGING = np.int64(2)

# box distances: coarse samples along the measured arc, Brent's minimiser around the best one,
# then in every interval whose lower bound could beat the best value by more than
# _REFINE_MARGIN [m]. The minimiser stops within 2 tol of a unimodal distance's minimiser in
# the parameter, with tol = _MINIMISER_TOL [m] over the largest speed |dP/ds| on its interval
# (at one of its ends, see _brent); the distance to a box moves by at most 1 m per metre
# moved, so the distance it returns exceeds the least by at most 2 _MINIMISER_TOL = 5e-7 m,
# half the solver's CLEARANCE_TOL (solvers.tolerances) and far inside the 1 mm promised
_COARSE_INTERVALS = 16
_REFINE_MARGIN = 1e-9
_MINIMISER_TOL = 2.5e-7
_MAX_MINIMISER_ITERATIONS = 100
# clearance_bound: bracket width in log x at which the root search stops (Brent)
_BOUND_LOG_TOL = 1e-10
_MAX_BOUND_ITERATIONS = 200
# window_empty: sampled plan points inside the box's footprint
_WINDOW_SAMPLES = 32

_INV_PHI = 0.6180339887498949   # (sqrt(5) - 1) / 2


@numba.njit(cache=True, error_model="numpy")
def box_distance(px, py, pz, b0, b1, b2, b3, b4, b5, down):
    """Signed Euclidean distance from a point to an axis-aligned box.

    Parameters
    ----------
    px, py, pz : float
        The point [m], world coordinates.
    b0, b1, b2, b3, b4, b5 : float
        The box ``min_x, min_y, min_z, max_x, max_y, max_z`` [m].
    down : bool
        True: the box extends to ``-inf`` in z (its bottom face ``b2`` is ignored).

    Returns
    -------
    float
        Distance [m] to the box, positive outside; inside, minus the distance to the nearest
        face.
    """
    dx = max(b0 - px, px - b3)
    dy = max(b1 - py, py - b4)
    dz = pz - b5 if down else max(b2 - pz, pz - b5)
    ox = max(dx, 0.0)
    oy = max(dy, 0.0)
    oz = max(dz, 0.0)
    outside = math.sqrt(ox * ox + oy * oy + oz * oz)
    return outside + min(max(dx, max(dy, dz)), 0.0)


@numba.njit(cache=True, error_model="numpy")
def _box_at(s, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """Distance from the cable's point at ``s`` to box ``bx``, the world point, the tangent.

    Returns ``(d, px, py, pz, dxi, dzeta)``: the tangent is the in-plane ``(dxi/ds, dzeta/ds)``.

    ``bx`` is the tuple ``(min_x, min_y, min_z, max_x, max_y, max_z, down)`` [m], ``down``
    1.0 for a down-reaching box (a tuple, not an array: no allocation).
    """
    xi, ze, dxi, dze = evaluate(s, mode, l, h, w, ea, H, V_A, c, sa, ca)
    px = ax + xi * ux
    py = ay + xi * uy
    pz = az + ze
    return box_distance(px, py, pz, bx[0], bx[1], bx[2], bx[3], bx[4], bx[5], bx[6] != 0.0), \
        px, py, pz, dxi, dze


@numba.njit(cache=True, error_model="numpy")
def _brent(a, b, tol, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """Brent's minimisation of the box distance over ``[a, b]``, to ``tol`` [m] of distance.

    Golden section with parabolic steps (R. P. Brent, *Algorithms for Minimization without
    Derivatives*, 1973, ch. 5); returns the smallest value evaluated. It stops within
    ``2 tol / v`` of the minimiser in the parameter, ``v`` the largest speed ``|dP/ds|`` on
    ``[a, b]``: the speed is ``1`` on the chord, ``cosh(xi / a + q0)`` on the inextensible
    curve and ``1 + T / EA`` on the elastic one, each convex along the cable (its tension is),
    so its largest value is at ``a`` or ``b``. The value returned is then within ``2 tol`` of
    the least (a unimodal distance).
    """
    ta = evaluate(a, mode, l, h, w, ea, H, V_A, c, sa, ca)
    tb = evaluate(b, mode, l, h, w, ea, H, V_A, c, sa, ca)
    speed = max(math.hypot(ta[2], ta[3]), math.hypot(tb[2], tb[3]), 1e-300)
    tol = tol / speed
    cg = 1.0 - _INV_PHI                  # 0.381966...
    x = wv = v = a + cg * (b - a)
    fx = _box_at(x, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)[0]
    fw = fv = fx
    d = 0.0
    e = 0.0
    for _ in range(_MAX_MINIMISER_ITERATIONS):
        xm = 0.5 * (a + b)
        tol2 = 2.0 * tol
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        parabolic = False
        if abs(e) > tol:
            r = (x - wv) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - wv) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            etemp = e
            e = d
            if abs(p) < abs(0.5 * q * etemp) and q * (a - x) < p < q * (b - x):
                d = p / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol if xm >= x else -tol
                parabolic = True
        if not parabolic:
            e = (a - x) if x >= xm else (b - x)
            d = cg * e
        u = x + d if abs(d) >= tol else x + (tol if d >= 0.0 else -tol)
        fu = _box_at(u, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)[0]
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv = wv, fw
            wv, fw = x, fx
            x, fx = u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or wv == x:
                v, fv = wv, fw
                wv, fw = u, fu
            elif fu <= fv or v == x or v == wv:
                v, fv = u, fu
    return fx


@numba.njit(cache=True, error_model="numpy")
def _arc_lower_bound(p0, p1, kappa, bx):
    """Lower bound [m] of the box distance along the sub-arc between two sampled points.

    ``p0``, ``p1`` are :func:`_box_at` results. The larger of the 1-Lipschitz bound
    ``(d0 + d1 - arc) / 2``, with ``arc <= chord / cos(theta / 2)`` for a convex arc whose
    tangent turns by ``theta`` (every tangent lies within ``theta / 2`` of the bisector of the
    end tangents), and of bounds over G, the points' bounding box grown by the most a curve of
    curvature at most ``kappa`` [1/m] can bow out from its chord (the circular arc's
    sagitta): the gap between G and the box when positive, else the largest of the slab
    distances' minima over G (the signed distance is at least each slab distance).
    """
    d0, x0, y0, z0, t0x, t0z = p0
    d1, x1, y1, z1, t1x, t1z = p1
    chord = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
    cos_t = (t0x * t1x + t0z * t1z) / math.sqrt((t0x * t0x + t0z * t0z) * (t1x * t1x
                                                                           + t1z * t1z))
    cos_half = math.sqrt(max(0.5 * (1.0 + cos_t), 0.0))
    lip = 0.5 * (d0 + d1 - chord / cos_half) if cos_half > 0.0 else -math.inf
    half = 0.5 * chord
    if kappa * half >= 0.5:
        return lip
    bow = 0.0
    if kappa > 0.0:
        rad = 1.0 / kappa
        bow = half * half / (rad + math.sqrt(rad * rad - half * half))
    # the sub-arc lies in the points' bounding box grown by the bow, G
    x0, x1 = min(x0, x1) - bow, max(x0, x1) + bow
    y0, y1 = min(y0, y1) - bow, max(y0, y1) + bow
    z0, z1 = min(z0, z1) - bow, max(z0, z1) + bow
    # outside the box: the gap between G and the box
    gx = max(bx[0] - x1, x0 - bx[3], 0.0)
    gy = max(bx[1] - y1, y0 - bx[4], 0.0)
    if bx[6] != 0.0:
        gz = max(z0 - bx[5], 0.0)
    else:
        gz = max(bx[2] - z1, z0 - bx[5], 0.0)
    gap = math.sqrt(gx * gx + gy * gy + gz * gz)
    if gap > 0.0:
        return max(lip, gap)
    # the signed distance is at least max_i d_i (d_i the slab distances of box_distance),
    # and each d_i at least its smallest value over G
    face = max(_slab_min(x0, x1, bx[0], bx[3]), _slab_min(y0, y1, bx[1], bx[4]))
    if bx[6] != 0.0:
        face = max(face, z0 - bx[5])
    else:
        face = max(face, _slab_min(z0, z1, bx[2], bx[5]))
    return max(lip, face)


@numba.njit(cache=True, error_model="numpy")
def _slab_min(t0, t1, lo, hi):
    """Smallest ``max(lo - t, t - hi)`` over ``t0 <= t <= t1`` [m]."""
    mid = 0.5 * (lo + hi)
    t = min(max(mid, t0), t1)
    return max(lo - t, t - hi)


@numba.njit(cache=True, error_model="numpy")
def _refine(sa_, sb_, p0, p1, best, bar, kappa, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H,
            V_A, c, sa, ca):
    """Brent over ``[sa_, sb_]`` (sampled as ``p0``, ``p1``) unless its bound is ``>= bar``."""
    if bar > -math.inf and _arc_lower_bound(p0, p1, kappa, bx) >= bar:
        return best
    arc = math.sqrt((p1[1] - p0[1]) ** 2 + (p1[2] - p0[2]) ** 2 + (p1[3] - p0[3]) ** 2)
    if arc == 0.0:
        return best
    return min(best, _brent(sa_, sb_, _MINIMISER_TOL, ax, ay, az, ux, uy, bx, mode, l, h, w,
                            ea, H, V_A, c, sa, ca))


@numba.njit(cache=True, error_model="numpy")
def _curve_box_min(s1, s2, best, kappa, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c,
                   sa, ca):
    """Smallest distance from the arc ``[s1, s2]`` to box ``bx``, or ``best`` if not smaller.

    Coarse samples; Brent in the intervals beside the best sample; then Brent in every other
    interval whose lower bound (:func:`_arc_lower_bound`, ``kappa`` [1/m] bounding the
    curvature) could beat the best value found by more than ``_REFINE_MARGIN``.
    """
    n = _COARSE_INTERVALS
    ds = (s2 - s1) / n
    # first pass: the best sample (cheap, no storage)
    imin = 0
    dmin = math.inf
    for i in range(n + 1):
        d = _box_at(s1 + i * ds if i < n else s2, ax, ay, az, ux, uy, bx, mode, l, h, w, ea,
                    H, V_A, c, sa, ca)[0]
        if d < dmin:
            dmin = d
            imin = i
    best = min(best, dmin)
    # Brent first in the (at most two) intervals beside the best sample, which lowers the
    # bar for the others; then in every other interval whose lower bound could beat it
    for k in (imin - 1, imin):
        if 0 <= k < n:
            sa_ = s1 + k * ds
            sb_ = s1 + (k + 1) * ds if k + 1 < n else s2
            p0 = _box_at(sa_, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)
            p1 = _box_at(sb_, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)
            best = _refine(sa_, sb_, p0, p1, best, -math.inf, kappa, ax, ay, az, ux, uy, bx,
                           mode, l, h, w, ea, H, V_A, c, sa, ca)
    p0 = _box_at(s1, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)
    for k in range(n):
        sb_ = s1 + (k + 1) * ds if k + 1 < n else s2
        p1 = _box_at(sb_, ax, ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)
        if k != imin - 1 and k != imin:
            best = _refine(s1 + k * ds, sb_, p0, p1, best, best - _REFINE_MARGIN, kappa, ax,
                           ay, az, ux, uy, bx, mode, l, h, w, ea, H, V_A, c, sa, ca)
        p0 = p1
    return best


@numba.njit(cache=True, error_model="numpy")
def _mid_crossings(t, sv, zv, mode, l, h, w, H, c, sa, ca):
    """Parameters ``(s_lo, s_hi)`` between which the cable lies below height ``t`` [m] (above A).

    The in-plane height is convex along a chord or an inextensible catenary, so the part
    below ``t`` is one interval; empty (``s_lo > s_hi``) when the cable lies above ``t``.
    Catenary: ``zeta(xi) = a [cosh(xi / a + q0) - cosh(q0)]`` with ``sinh(q0) = V_A / H``
    (docs/physics.md §2), so ``xi = a (+-acosh(cosh(q0) + t / a) - q0)``.
    """
    if t <= zv:
        return 1.0, 0.0
    if mode == CHORD:
        if h == 0.0:
            return 0.0, c                # level and below t (t > zv = 0)
        s = t * c / h
        return (0.0, min(s, c)) if h > 0.0 else (max(s, 0.0), c)
    a = H / w
    r = math.acosh(ca + t / a)
    q0 = math.asinh(sa)
    s_lo = 0.0 if t >= 0.0 else min(max(a * (-r - q0), 0.0), sv)
    s_hi = l if t >= h else max(min(a * (r - q0), l), sv)
    return s_lo, s_hi


@numba.njit(cache=True, error_model="numpy")
def _roof_min(s1, s2, best, kappa, ax, ay, az, ux, uy, bx, sv, zv, mode, l, h, w, ea, H, V_A,
              c, sa, ca):
    """Smallest distance from the arc ``[s1, s2]`` to an overhanging box, or ``best``.

    The box's signed distance is the larger of the distances to its two half-infinite
    columns, ``[min_z, inf)`` (``up``) and ``(-inf, max_z]`` (``dn``): below its mid-height
    it is ``up``'s, above it ``dn``'s. ``dn``'s is convex along the cable (as for a
    down-reaching box, module notes), so over the parts above the mid-height one unimodal
    search each finds the minimum; along a chord ``up``'s is convex too. The part of a
    catenary below the mid-height, where the cable may pass under the box (two minima), gets
    the sampled search of :func:`_curve_box_min` unless its bounding box is already farther
    than the best value.
    """
    mid = 0.5 * (bx[2] + bx[5])
    dn = (bx[0], bx[1], bx[2], bx[3], bx[4], bx[5], 1.0)
    up = (bx[0], bx[1], bx[2], bx[3], bx[4], math.inf, 0.0)
    lo, hi = _mid_crossings(mid - az, sv, zv, mode, l, h, w, H, c, sa, ca)
    lo = max(lo, s1)
    hi = min(hi, s2)
    if lo >= hi:
        return min(best, _brent(s1, s2, _MINIMISER_TOL, ax, ay, az, ux, uy, dn, mode, l, h, w,
                                ea, H, V_A, c, sa, ca))
    if lo > s1:
        best = min(best, _brent(s1, lo, _MINIMISER_TOL, ax, ay, az, ux, uy, dn, mode, l, h,
                                w, ea, H, V_A, c, sa, ca))
    if hi < s2:
        best = min(best, _brent(hi, s2, _MINIMISER_TOL, ax, ay, az, ux, uy, dn, mode, l, h,
                                w, ea, H, V_A, c, sa, ca))
    if mode == CHORD:
        return min(best, _brent(lo, hi, _MINIMISER_TOL, ax, ay, az, ux, uy, up, mode, l, h, w,
                                ea, H, V_A, c, sa, ca))
    # the part below the mid-height (xi = s) reaches the box's z range: its plan segment's
    # gap to the footprint bounds its distance from below
    gap = _plan_gap(ax + lo * ux, ay + lo * uy, ax + hi * ux, ay + hi * uy, bx[0], bx[1],
                    bx[3], bx[4])
    if gap > 0.0 and gap >= best:
        return best
    return _curve_box_min(lo, hi, best, kappa, ax, ay, az, ux, uy, up, mode, l, h, w, ea, H,
                          V_A, c, sa, ca)


@numba.njit(cache=True, error_model="numpy")
def _point_segment(px, py, ax, ay, bx, by):
    """Distance [m] from the point p to the segment a-b in the plane."""
    dx = bx - ax
    dy = by - ay
    d2 = dx * dx + dy * dy
    t = 0.0 if d2 == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / d2, 0.0), 1.0)
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


@numba.njit(cache=True, error_model="numpy")
def _clip(ax, ay, dx, dy, x0, y0, x1, y1, t0, t1):
    """Clip the plan line ``(ax, ay) + t (dx, dy)``, t in [t0, t1], to a rectangle.

    The rectangle is [x0, x1] x [y0, y1] (Liang-Barsky); returns the part (t0, t1) inside it,
    empty when t0 > t1.
    """
    for p, q in ((-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)):
        if p == 0.0:
            if q < 0.0:
                return 1.0, 0.0
        else:
            r = q / p
            if p < 0.0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
    return t0, t1


@numba.njit(cache=True, error_model="numpy")
def _plan_gap(ax, ay, bx, by, x0, y0, x1, y1):
    """Distance [m] in the plane from the segment a-b to the rectangle [x0, x1] x [y0, y1].

    0 when they meet; else the smallest of the ends' distances to the rectangle and of the
    corners' distances to the segment.
    """
    t0, t1 = _clip(ax, ay, bx - ax, by - ay, x0, y0, x1, y1, 0.0, 1.0)
    if t0 <= t1:
        return 0.0
    gap = math.inf
    for px, py in ((ax, ay), (bx, by)):
        gap = min(gap, math.hypot(max(x0 - px, px - x1, 0.0), max(y0 - py, py - y1, 0.0)))
    for cx, cy in ((x0, y0), (x0, y1), (x1, y0), (x1, y1)):
        gap = min(gap, _point_segment(cx, cy, ax, ay, bx, by))
    return gap


@numba.njit(cache=True, error_model="numpy")
def _far_where_near(ax, ay, az, bx_, by_, box, down, best, plan, sv, zv, smax, mode, l, h, w,
                    ea, H, V_A, c, sa, ca):
    """Return (far, s0, s1): whether the cable is farther than ``best`` [m] from the box.

    When it is not (far False), only its arc [s0, s1] can be closer.

    Only the part of the plan segment within ``best`` of the box's footprint (a superset:
    the footprint grown by ``best`` in x and y) can be; over it the parameter is linear in the
    plan position (chord and inextensible parametrisations), and the height, unimodal along
    the cable, lies between its ends' and the vertex's. Its vertical gap to the box's z range
    and ``plan`` (the plan gap of the whole segment) bound the distance from below.
    """
    if not best > 0.0:
        return False, 0.0, smax          # a point inside: its depth needs the full search
    t0, t1 = _clip(ax, ay, bx_ - ax, by_ - ay, box[0] - best, box[1] - best, box[3] + best,
                   box[4] + best, 0.0, 1.0)
    if t0 > t1:
        return True, 0.0, 0.0
    s0 = t0 * smax
    s1 = t1 * smax
    z0 = evaluate(s0, mode, l, h, w, ea, H, V_A, c, sa, ca)[1]
    z1 = evaluate(s1, mode, l, h, w, ea, H, V_A, c, sa, ca)[1]
    zlo = min(z0, z1)
    if s0 <= sv <= s1:
        zlo = min(zlo, zv)
    zhi = max(z0, z1)
    if down:
        gz = max(az + zlo - box[5], 0.0)
    else:
        gz = max(az + zlo - box[5], box[2] - az - zhi, 0.0)
    bound = math.sqrt(plan * plan + gz * gz)
    return bound > 0.0 and bound >= best, s0, s1


@numba.njit(cache=True, error_model="numpy")
def floor_clearance(az, l, h, w, ea, H, V_A, L0, floor, radius):
    """Height [m] of a cable's lowest measured point above the floor (negative: below).

    Arguments as for :func:`cable_clearance` (``az`` the platform end's height [m], ``floor``
    finite); ``inf`` when the whole cable lies within the exempt spheres of ``radius`` [m]
    around its ends. Scalars only, so that the kernel's floor-only pass passes no array.

    The height is unimodal along the cable (it falls to the vertex ``xi* = -a asinh(s_A)`` of
    a U, else to the lower end, and rises beyond), so the lowest measured point is the vertex
    or, when that lies within ``radius`` of an end, the cable's crossing of that end's sphere
    (Newton, :func:`~.curve.exit_a`, :func:`~.curve.exit_b`).
    """
    mode, smax, c, sa, ca, sv = parametrise(l, h, w, ea, H, V_A, L0)
    if c == 0.0:
        return math.inf
    xv, zv = vertex(sv, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    dva2 = xv * xv + zv * zv
    dvb2 = (l - xv) * (l - xv) + (h - zv) * (h - zv)
    return _floor_height(az, l, h, w, ea, H, V_A, floor, radius, mode, smax, c, sa, ca, sv,
                         zv, dva2, dvb2)


@numba.njit(cache=True, error_model="numpy")
def _floor_height(az, l, h, w, ea, H, V_A, floor, radius, mode, smax, c, sa, ca, sv, zv, dva2,
                  dvb2):
    """:func:`floor_clearance` of a cable already parametrised.

    ``zv`` [m] is its vertex's height above A, ``dva2`` and ``dvb2`` [m^2] the vertex's
    squared distances from A and from B.
    """
    r2 = radius * radius
    if dva2 >= r2 and dvb2 >= r2:
        return az + zv - floor
    if dva2 < r2 and dvb2 < r2:
        return math.inf                  # [0, sv] lies in A's sphere, [sv, smax] in B's
    if dva2 < r2:
        s1, x1, z1 = exit_a(radius, sv, dva2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
        if s1 >= smax or (l - x1) * (l - x1) + (h - z1) * (h - z1) < r2:
            return math.inf
        return az + z1 - floor
    s2, x2, z2 = exit_b(radius, sv, dvb2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    if s2 <= 0.0 or x2 * x2 + z2 * z2 < r2:
        return math.inf
    return az + z2 - floor


@numba.njit(cache=True, error_model="numpy")
def cable_clearance(ax, ay, az, ux, uy, l, h, w, ea, H, V_A, L0, floor, radius, boxes,
                    selection):
    """Smallest signed distance from a cable to the floor and to boxes.

    Parameters
    ----------
    ax, ay, az : float
        Platform end A [m], world coordinates.
    ux, uy : float
        Horizontal unit vector from A towards the exit [-] (unused when ``l == 0``).
    l, h : float
        Span [m] (>= 0) and rise [m].
    w : float
        Weight per unstretched length [N/m] (0: straight massless cable).
    ea : float
        Axial stiffness [N] (``inf``: inextensible).
    H, V_A, L0 : float
        Horizontal tension [N], vertical pull on the platform [N], unstretched length [m]
        (from ``cable_kernel`` or ``elastic_kernel``; unused for the chord).
    floor : float
        Height of the floor [m]; ``-inf``: no floor.
    radius : float
        Attachment radius [m]: the parts within ``radius`` of A or of B are not measured.
    boxes : ndarray, shape (K, 6)
        Obstacles ``[min_x, min_y, min_z, max_x, max_y, max_z]`` [m]; K may be 0.
    selection : int
        0 (:data:`ALL_BOXES`): floor and every box; 1 (:data:`DOWN_REACHING`): floor and
        down-reaching boxes (``min_z <= floor``); 2 (:data:`OVERHANGING`): overhanging boxes
        only (no floor).

    Returns
    -------
    float
        The clearance [m]: height above the floor or distance to a box, negative below the
        floor or inside a box; ``inf`` when nothing is selected or the whole cable lies within
        the exempt spheres.

    Notes
    -----
    Floor: :func:`floor_clearance`. Boxes: a quick reject by the cable's bounding box and plan
    gap, then Brent's minimiser (to 5e-7 m of distance) where the distance is unimodal (module
    notes: down-reaching boxes; the arcs above an overhanging box's mid-height; chords), and on
    the rest (a catenary's arc below an overhanging box's mid-height, and elastic cables under
    one) coarse samples and Brent refinement around the best sample and in every interval whose
    lower bound could beat the best value.
    """
    nbox = boxes.shape[0]
    floored = selection != 2 and math.isfinite(floor)
    if nbox == 0:
        return floor_clearance(az, l, h, w, ea, H, V_A, L0, floor, radius) if floored \
            else math.inf
    mode, smax, c, sa, ca, sv = parametrise(l, h, w, ea, H, V_A, L0)
    if c == 0.0:
        return math.inf
    xv, zv = vertex(sv, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    dva2 = xv * xv + zv * zv
    dvb2 = (l - xv) * (l - xv) + (h - zv) * (h - zv)
    best = math.inf
    if floored:
        best = _floor_height(az, l, h, w, ea, H, V_A, floor, radius, mode, smax, c, sa, ca,
                             sv, zv, dva2, dvb2)
        if best == math.inf:
            return best                  # the whole cable lies within the exempt spheres
    # the cable's bounding box: plan extents of the chord, z from the vertex to the higher end
    bx_ = ax + l * ux
    by_ = ay + l * uy
    cx0 = min(ax, bx_)
    cx1 = max(ax, bx_)
    cy0 = min(ay, by_)
    cy1 = max(ay, by_)
    cz0 = az + min(zv, 0.0, h)
    cz1 = az + max(0.0, h)
    s1 = -1.0
    s2 = -1.0
    # the largest curvature of a catenary is 1 / a = w / H, at its vertex (elastic: less)
    kappa = w / H if mode != CHORD else 0.0
    for k in range(nbox):
        down = boxes[k, 2] <= floor
        if (selection == 1 and not down) or (selection == 2 and down):
            continue
        gx = max(boxes[k, 0] - cx1, cx0 - boxes[k, 3], 0.0)
        gy = max(boxes[k, 1] - cy1, cy0 - boxes[k, 4], 0.0)
        if down:
            gz = max(cz0 - boxes[k, 5], 0.0)
        else:
            gz = max(boxes[k, 2] - cz1, cz0 - boxes[k, 5], 0.0)
        if math.sqrt(gx * gx + gy * gy + gz * gz) >= best > 0.0:
            continue                     # the cable's bounding box is farther than best
        # the cable lies in the vertical plane over its plan segment A-B: every point is at
        # least that segment's distance from the box's footprint away horizontally
        plan = max(_plan_gap(ax, ay, bx_, by_, boxes[k, 0], boxes[k, 1], boxes[k, 3],
                             boxes[k, 4]), math.sqrt(gx * gx + gy * gy))
        gap = math.sqrt(plan * plan + gz * gz)
        if gap > 0.0 and gap >= best:
            continue                     # every point of the cable is farther than best
        near0, near1 = 0.0, smax
        if mode != ELASTIC and math.isfinite(best):
            far, near0, near1 = _far_where_near(ax, ay, az, bx_, by_, boxes[k], down, best,
                                                plan, sv, zv, smax, mode, l, h, w, ea, H, V_A,
                                                c, sa, ca)
            if far:
                continue
        if s1 < 0.0:
            s1 = exit_a(radius, sv, dva2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)[0]
            s2 = exit_b(radius, sv, dvb2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)[0]
            if s1 >= s2:
                return math.inf
        bx = (boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3], boxes[k, 4], boxes[k, 5],
              1.0 if down else 0.0)
        # only the measured arc's part within best of the footprint can be closer than best
        arc0 = max(s1, near0)
        arc1 = min(s2, near1)
        if arc0 >= arc1:
            continue
        if down:
            # convex along the cable (module notes): one unimodal search finds its minimum
            best = min(best, _brent(arc0, arc1, _MINIMISER_TOL, ax, ay, az, ux, uy, bx, mode,
                                    l, h, w, ea, H, V_A, c, sa, ca))
        elif mode != ELASTIC:
            best = _roof_min(arc0, arc1, best, kappa, ax, ay, az, ux, uy, bx, sv, zv, mode, l,
                             h, w, ea, H, V_A, c, sa, ca)
        else:
            best = _curve_box_min(arc0, arc1, best, kappa, ax, ay, az, ux, uy, bx, mode, l, h,
                                  w, ea, H, V_A, c, sa, ca)
    return best


@numba.njit(cache=True, error_model="numpy")
def _state(l, h, w, ea, x):
    """``(H, V_A, L0)`` of a cable at chord tension ``x`` [N]."""
    if math.isfinite(ea):
        r = elastic_kernel(l, h, w, ea, x)
        return r.H, r.V_A, r.L0
    r = cable_kernel(l, h, w, x)
    return r.H, r.V_A, r.L0


@numba.njit(cache=True, error_model="numpy")
def clearance_bound(ax, ay, az, ux, uy, l, h, w, ea, floor, c, radius, boxes, x_lo, x_hi):
    """Smallest chord tension at which a cable clears the floor and down-reaching boxes.

    Parameters
    ----------
    ax, ay, az, ux, uy, l, h, w, ea, floor, radius, boxes
        As in :func:`cable_clearance` (units [m], [-], [N/m], [N]).
    c : float
        Required clearance [m].
    x_lo, x_hi : float
        Window of chord tensions [N], ``0 < x_lo <= x_hi``.

    Returns
    -------
    x : float
        ``CLEAR``: the smallest chord tension [N] in ``[x_lo, x_hi]`` whose clearance
        (``cable_clearance`` with ``selection=1``) is ``>= c`` (``x_lo`` when it already
        clears; otherwise within a relative 1e-10 above the root, on its clearing side).
        ``CHORD_BLOCKED``: ``inf``. ``BEYOND_X_HI``: ``x_hi``. ``MODEL_FAILED``: NaN.
    code : int
        ``CLEAR`` (0), ``CHORD_BLOCKED`` (1: the chord, the limit ``x -> inf``, is closer than
        ``c``: no tension clears), ``BEYOND_X_HI`` (2: the chord clears but ``x_hi`` does
        not: more than ``x_hi`` is needed), ``MODEL_FAILED`` (3: the cable model gave NaN).

    Notes
    -----
    Codes 1 and 2 are proofs by the monotonicity of the clearance in ``x`` (module notes).
    The root is bracketed and found by Brent's method (inverse quadratic interpolation,
    secant and bisection steps; R. P. Brent 1973, ch. 4, as in scipy's ``brentq``) on
    ``log x``, to a bracket of 1e-10 in ``log x``; the clearing end is returned.
    """
    chord = cable_clearance(ax, ay, az, ux, uy, l, h, 0.0, ea, 0.0, 0.0, 0.0, floor, radius,
                            boxes, DOWN_REACHING)
    if not chord >= c:
        return math.inf, CHORD_BLOCKED
    if w == 0.0 or l == 0.0:
        return x_lo, CLEAR           # the curve is the chord whatever x is
    H, va, L0 = _state(l, h, w, ea, x_lo)
    flo = cable_clearance(ax, ay, az, ux, uy, l, h, w, ea, H, va, L0, floor, radius, boxes,
                          DOWN_REACHING) - c
    if math.isnan(flo):
        return math.nan, MODEL_FAILED
    if flo >= 0.0:
        return x_lo, CLEAR
    H, va, L0 = _state(l, h, w, ea, x_hi)
    fhi = cable_clearance(ax, ay, az, ux, uy, l, h, w, ea, H, va, L0, floor, radius, boxes,
                          DOWN_REACHING) - c
    if math.isnan(fhi):
        return math.nan, MODEL_FAILED
    if fhi < 0.0:
        return x_hi, BEYOND_X_HI
    # Brent's root search on u = log x (as scipy's brentq): the bracket [xcur, xblk] keeps
    # a clearing and a failing end, both evaluated; f >= 0 clears
    xpre = math.log(x_lo)
    xcur = math.log(x_hi)
    fpre = flo
    fcur = fhi
    xblk = xpre
    fblk = fpre
    spre = scur = xcur - xpre
    for _ in range(_MAX_BOUND_ITERATIONS):
        if (fpre < 0.0) != (fcur < 0.0):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = 0.5 * _BOUND_LOG_TOL
        sbis = 0.5 * (xblk - xcur)
        if fcur == 0.0 or abs(sbis) < delta:
            break
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)            # secant
            else:
                dpre = (fpre - fcur) / (xpre - xcur)                    # inverse quadratic
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        H, va, L0 = _state(l, h, w, ea, math.exp(xcur))
        fcur = cable_clearance(ax, ay, az, ux, uy, l, h, w, ea, H, va, L0, floor, radius, boxes,
                               DOWN_REACHING) - c
        if math.isnan(fcur):
            return math.nan, MODEL_FAILED
    return math.exp(xcur if fcur >= 0.0 else xblk), CLEAR


@numba.njit(cache=True, error_model="numpy")
def window_empty(ax, ay, az, ux, uy, l, h, w, ea, c, radius, b0, b1, b2, b3, b4, b5, x_lo,
                 x_hi):
    """Whether an overhanging box is proved to block a cable for every chord tension.

    Parameters
    ----------
    ax, ay, az, ux, uy, l, h, w, ea, radius
        As in :func:`cable_clearance` (units [m], [-], [N/m], [N]).
    c : float
        Required clearance [m].
    b0, b1, b2, b3, b4, b5 : float
        The box ``min_x, min_y, min_z, max_x, max_y, max_z`` [m] (overhanging).
    x_lo, x_hi : float
        Window of chord tensions [N].

    Returns
    -------
    bool
        True only when it is proved that every ``x`` in ``[x_lo, x_hi]`` leaves the cable
        closer than ``c`` to the box; False means "not proved".

    Notes
    -----
    A straight or vertical cable does not move with ``x``: True when its chord is closer than
    ``c``. For an inextensible catenary the point at a fixed ``xi`` rises monotonically with
    ``x`` (module notes); if, at a ``xi`` farther than ``radius`` from both ends horizontally
    (so outside both exempt spheres for every ``x``), the plan point lies in the box's
    footprint and the heights at ``x_lo`` and ``x_hi`` both lie strictly within
    ``(min_z - c, max_z + c)``, then every ``x`` in between keeps that point within ``c`` of
    the box. Elastic cables return False: their point at a fixed unstretched arc length moves
    in plan as ``x`` changes, and the fixed-``xi`` argument is not established for them.
    """
    if w == 0.0 or l == 0.0:
        boxes = np.empty((1, 6))
        boxes[0, 0] = b0
        boxes[0, 1] = b1
        boxes[0, 2] = b2
        boxes[0, 3] = b3
        boxes[0, 4] = b4
        boxes[0, 5] = b5
        d = cable_clearance(ax, ay, az, ux, uy, l, h, 0.0, ea, 0.0, 0.0, 0.0, -math.inf, radius,
                            boxes, OVERHANGING)
        return d < c
    if math.isfinite(ea):
        return False
    # the xi interval whose plan point lies in the footprint, away from both ends
    lo, hi = _clip(ax, ay, ux, uy, b0, b1, b3, b4, radius, l - radius)
    if not lo < hi:
        return False
    r1 = cable_kernel(l, h, w, x_lo)
    r2 = cable_kernel(l, h, w, x_hi)
    s1 = r1.V_A / r1.H
    s2 = r2.V_A / r2.H
    c1 = math.sqrt(1.0 + s1 * s1)
    c2 = math.sqrt(1.0 + s2 * s2)
    for j in range(_WINDOW_SAMPLES):
        xi = lo + (hi - lo) * (j + 0.5) / _WINDOW_SAMPLES
        if not (radius < xi < l - radius):
            continue
        px = ax + xi * ux
        py = ay + xi * uy
        if not (b0 <= px <= b3 and b1 <= py <= b4):
            continue
        z1 = az + evaluate(xi, INEXTENSIBLE, l, h, w, ea, r1.H, r1.V_A, 0.0, s1, c1)[1]
        z2 = az + evaluate(xi, INEXTENSIBLE, l, h, w, ea, r2.H, r2.V_A, 0.0, s2, c2)[1]
        if b2 - c < min(z1, z2) and max(z1, z2) < b5 + c:
            return True
    return False


def sample_curve(a, u, l, h, w, ea, H, V_A, L0, n=1000):
    """World points along a cable, for reports and tests.

    Parameters
    ----------
    a : array_like, shape (3,)
        Platform end A [m].
    u : array_like, shape (2,)
        Horizontal unit vector from A towards the exit [-] (unused when ``l == 0``).
    l, h, w, ea, H, V_A, L0 : float
        As in :func:`curve_point` ([m], [m], [N/m], [N], [N], [N], [m]).
    n : int
        Number of points, evenly spaced in the parameter of :func:`curve_point`.

    Returns
    -------
    ndarray, shape (n, 3)
        The points [m], from A to B.
    """
    a = np.asarray(a, float)
    u = np.asarray(u, float)
    out = np.empty((n, 3))
    for i, t in enumerate(np.linspace(0.0, 1.0, n)):
        xi, zeta = curve_point(float(t), float(l), float(h), float(w), float(ea), float(H),
                               float(V_A), float(L0))
        out[i] = a[0] + xi * u[0], a[1] + xi * u[1], a[2] + zeta
    return out
