"""Interference between sagging cables: the smallest distance between two cables' curves.

Compiled (numba) scalar geometry for the solver kernels: :func:`pair_gap` for one pair of
cables, :func:`cables_gap` for the closest pair of a pose. No allocation in either.

Conventions (as in :mod:`explorer.physics.clearance`, docs/physics.md §1-§3): cable ``i``
leaves the platform at ``A_i = (px, py, pz) + arm[i]`` [m] and hangs in the vertical plane
through ``A_i`` and its exit ``B_i = A_i + l[i] (ux[i], uy[i], 0) + h[i] e_z``; ``w`` [N/m] is
the weight per unstretched length (0: straight), ``ea`` [N] the axial stiffness (``inf``:
inextensible), ``H``, ``V_A`` [N] and ``L0`` [m] the cable's state (horizontal tension,
vertical pull on the platform, unstretched length), as returned by the cable kernels. The
curves are parametrised by :mod:`explorer.physics.curve`'s ``parametrise`` and ``evaluate``.

Exclusion sphere: when two cables' platform attachments lie within ``gap`` [m] of each other
(always for a point mass, whose cables all start at the same point, and for the cables of a
rigid platform that share a corner), each cable's part within ``gap`` of its own attachment is
not measured; otherwise the two curves would touch there by construction. The measured part
of a cable is then the arc from its first exit from that sphere (walking from ``A``) to ``B``.

Notes
-----
docs/physics.md §9: the distance between two cables is a 2-D minimisation over the two
curve parameters, started near the closest points of the two chords. Here each step replaces
both curves by their tangent lines at the current points and moves to the closest points of
the two tangent *segments* over the measured parameter ranges (the segment-segment closest
points of C. Ericson, *Real-Time Collision Detection*, 2005, §5.1.9, on a box of parameters),
a Gauss-Newton step on the squared distance that keeps the bounds; a step that does not
decrease the distance is halved. Where the curves cross, the step converges quadratically;
elsewhere linearly at a rate of about the distance times the curvature (``w / H``, small for
a taut cable). The ends of the measured arcs are checked as well (a point-to-curve descent
from each end), unless a lower bound proves them farther than the best distance found.

Lower bound of a pair (:func:`cables_gap`): a catenary (inextensible or elastic) is convex in
its plane and lies below its chord, each point at most ``depth`` below the chord point above
it, ``depth`` being the depth below the chord at the point whose slope equals the chord's
(``dz/dxi = V / H = h / l``). So the distance of the two measured arcs is at least the 3-D
distance of the two chord segments minus both depths; with an exclusion sphere the chord
segment starts ``gap - depth`` from ``A``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .curve import CHORD, ELASTIC, INEXTENSIBLE, evaluate, exit_a, parametrise, vertex

__all__ = ["cables_gap", "cables_gap_work_size", "pair_gap"]

# descent: stop once both points move less than this [m] in one step
_STEP_TOL = 1e-7
_MAX_DESCENT_ITERATIONS = 60
# a step that does not decrease the distance is halved at most this many times
_MAX_HALVINGS = 30
# cables_gap stops once a pair is closer than this [m]: no pair can be closer by more
_TOUCH = 1e-6
# tangents this close to parallel (sin^2 of their angle) get the alternating step
_PARALLEL = 1e-12


@numba.njit(cache=True, error_model="numpy")
def _closest_on_box(rx, ry, rz, dx, dy, dz, ex, ey, ez, s_lo, s_hi, t_lo, t_hi):
    """Minimise ``|r + d s - e t|**2`` over ``s_lo <= s <= s_hi``, ``t_lo <= t <= t_hi``.

    Ericson (2005) §5.1.9 for two segments, written for parameter boxes (which may be a single
    value). Returns ``(s, t)``.
    """
    a = dx * dx + dy * dy + dz * dz
    e = ex * ex + ey * ey + ez * ez
    b = dx * ex + dy * ey + dz * ez
    c = dx * rx + dy * ry + dz * rz
    f = ex * rx + ey * ry + ez * rz
    if a <= 0.0 and e <= 0.0:
        return min(max(0.0, s_lo), s_hi), min(max(0.0, t_lo), t_hi)
    if a <= 0.0:
        return min(max(0.0, s_lo), s_hi), min(max(f / e, t_lo), t_hi)
    if e <= 0.0:
        return min(max(-c / a, s_lo), s_hi), min(max(0.0, t_lo), t_hi)
    denom = a * e - b * b
    if denom > _PARALLEL * a * e:
        s = min(max((b * f - c * e) / denom, s_lo), s_hi)
    else:
        s = min(max(0.0, s_lo), s_hi)
    t = (b * s + f) / e
    if t < t_lo or t > t_hi:
        t = min(max(t, t_lo), t_hi)
        s = min(max((b * t - c) / a, s_lo), s_hi)
    return s, t


@numba.njit(cache=True, error_model="numpy")
def _point(s, cab):
    """World point and world tangent ``(x, y, z, tx, ty, tz)`` of cable ``cab`` at ``s``."""
    ax, ay, az, ux, uy, mode, l, h, w, ea, H, V_A, c, sa, ca = cab
    xi, ze, dxi, dze = evaluate(s, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return ax + xi * ux, ay + xi * uy, az + ze, dxi * ux, dxi * uy, dze


@numba.njit(cache=True, error_model="numpy")
def _descend(s, t, s_lo, s_hi, t_lo, t_hi, ci, cj):
    """Safeguarded Gauss-Newton descent of the distance between two curves (module notes).

    Returns the smallest distance [m] evaluated, and the two parameters where it was.
    """
    p = _point(s, ci)
    q = _point(t, cj)
    rx, ry, rz = p[0] - q[0], p[1] - q[1], p[2] - q[2]
    d2 = rx * rx + ry * ry + rz * rz
    for _ in range(_MAX_DESCENT_ITERATIONS):
        ds, dt = _closest_on_box(rx, ry, rz, p[3], p[4], p[5], q[3], q[4], q[5],
                                 s_lo - s, s_hi - s, t_lo - t, t_hi - t)
        move = max(abs(ds) * math.sqrt(p[3] * p[3] + p[4] * p[4] + p[5] * p[5]),
                   abs(dt) * math.sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5]))
        accepted = False
        for _ in range(_MAX_HALVINGS):
            p1 = _point(s + ds, ci)
            q1 = _point(t + dt, cj)
            r1x, r1y, r1z = p1[0] - q1[0], p1[1] - q1[1], p1[2] - q1[2]
            e2 = r1x * r1x + r1y * r1y + r1z * r1z
            if e2 <= d2:
                s += ds
                t += dt
                p, q = p1, q1
                rx, ry, rz = r1x, r1y, r1z
                d2 = e2
                accepted = True
                break
            ds *= 0.5
            dt *= 0.5
            move *= 0.5
            if move <= _STEP_TOL:
                break
        if not accepted or move <= _STEP_TOL:
            break
    return math.sqrt(d2), s, t


@numba.njit(cache=True, error_model="numpy")
def _cable(i, px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0):
    """Cable ``i``'s curve ``(cab, smax, sv)``: ``cab`` the tuple :func:`_point` reads."""
    mode, smax, c, sa, ca, sv = parametrise(l[i], h[i], w[i], ea[i], H[i], V_A[i], L0[i])
    cab = (px + arm[i, 0], py + arm[i, 1], pz + arm[i, 2], ux[i], uy[i], mode, l[i], h[i], w[i],
           ea[i], H[i], V_A[i], c, sa, ca)
    return cab, smax, sv


@numba.njit(cache=True, error_model="numpy")
def _arc_start(radius, cab, smax, sv):
    """Parameter where the measured arc starts: the exit from the sphere of ``radius`` at A."""
    ax, ay, az, ux, uy, mode, l, h, w, ea, H, V_A, c, sa, ca = cab
    if radius <= 0.0:
        return 0.0
    xv, zv = vertex(sv, smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return exit_a(radius, sv, xv * xv + zv * zv, smax, mode, l, h, w, ea, H, V_A, c, sa,
                   ca)[0]


@numba.njit(cache=True, error_model="numpy")
def _depth(cab, smax):
    """Largest depth [m] of the curve below its chord, plus its end's miss of ``B``."""
    ax, ay, az, ux, uy, mode, l, h, w, ea, H, V_A, c, sa, ca = cab
    if mode == CHORD:
        return 0.0
    k = h / l                              # the chord's slope
    if mode == INEXTENSIBLE:
        # inextensible: slope sinh(xi / a + q0) = k at xi = a (asinh k - asinh sa)
        s = (H / w) * (math.asinh(k) - math.asinh(sa))
    else:
        # elastic: slope V(p) / H = k at p = (k H - V_A) / w
        s = (k * H - V_A) / w
    s = min(max(s, 0.0), smax)
    xi, ze, _, _ = evaluate(s, mode, l, h, w, ea, H, V_A, c, sa, ca)
    xe, zee, _, _ = evaluate(smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return max(k * xi - ze, 0.0) + math.hypot(xe - l, zee - h)


@numba.njit(cache=True, error_model="numpy")
def _chord_gap(ci, cj, f_i, f_j):
    """Distance [m] of the two chords' segments, from arc length ``f_i`` and ``f_j`` on.

    Returns ``(distance, s_i, s_j)`` with ``s`` the chord fractions of the closest points.
    """
    ax, ay, az, ux, uy = ci[0], ci[1], ci[2], ci[3], ci[4]
    li, hi_, c_i = ci[6], ci[7], ci[12]
    bx, by, bz, vx, vy = cj[0], cj[1], cj[2], cj[3], cj[4]
    lj, hj, c_j = cj[6], cj[7], cj[12]
    dx, dy, dz = li * ux, li * uy, hi_
    ex, ey, ez = lj * vx, lj * vy, hj
    lo_i = min(f_i / c_i, 1.0) if c_i > 0.0 else 0.0
    lo_j = min(f_j / c_j, 1.0) if c_j > 0.0 else 0.0
    rx, ry, rz = ax - bx, ay - by, az - bz
    s, t = _closest_on_box(rx, ry, rz, dx, dy, dz, ex, ey, ez, lo_i, 1.0, lo_j, 1.0)
    gx = rx + s * dx - t * ex
    gy = ry + s * dy - t * ey
    gz = rz + s * dz - t * ez
    return math.sqrt(gx * gx + gy * gy + gz * gz), s, t


@numba.njit(cache=True, error_model="numpy")
def _point_chord_gap(x, y, z, cj, f_j):
    """Distance [m] from a point to cable ``cj``'s chord segment from arc length ``f_j`` on."""
    bx, by, bz, vx, vy = cj[0], cj[1], cj[2], cj[3], cj[4]
    lj, hj, c_j = cj[6], cj[7], cj[12]
    lo = min(f_j / c_j, 1.0) if c_j > 0.0 else 0.0
    s, t = _closest_on_box(x - bx, y - by, z - bz, 0.0, 0.0, 0.0, lj * vx, lj * vy, hj,
                           0.0, 0.0, lo, 1.0)
    gx = x - bx - t * lj * vx
    gy = y - by - t * lj * vy
    gz = z - bz - t * hj
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@numba.njit(cache=True, error_model="numpy")
def _pair(ci, smax_i, sv_i, cj, smax_j, sv_j, dep_i, dep_j, gap, best):
    """:func:`pair_gap` on prepared cables; ``best`` [m] prunes the checks of the arc ends."""
    near = False
    if gap > 0.0:
        dx, dy, dz = ci[0] - cj[0], ci[1] - cj[1], ci[2] - cj[2]
        near = dx * dx + dy * dy + dz * dz < gap * gap
    s1 = _arc_start(gap, ci, smax_i, sv_i) if near else 0.0
    t1 = _arc_start(gap, cj, smax_j, sv_j) if near else 0.0
    if s1 >= smax_i or t1 >= smax_j:
        return math.inf
    f_i = max(gap - dep_i, 0.0) if near else 0.0
    f_j = max(gap - dep_j, 0.0) if near else 0.0
    _, fs, ft = _chord_gap(ci, cj, f_i, f_j)
    d, s, t = _descend(min(max(fs * smax_i, s1), smax_i), min(max(ft * smax_j, t1), smax_j),
                       s1, smax_i, t1, smax_j, ci, cj)
    # two cables from one attachment diverge from it: a smallest distance on the sphere
    # that bounds their measured arcs is where they leave it, not a contact (docs/physics.md
    # §9); only a minimum beyond it (the cables coming back together) counts
    if near:
        # the two cables' vertical planes meet only in the vertical line through their
        # (nearly) common attachment: beyond the sphere they do not come back together
        # unless the descent finds it
        if s <= s1 * (1.0 + 1e-9) + 1e-12 or t <= t1 * (1.0 + 1e-9) + 1e-12:
            return best
        return min(best, d)
    best = min(best, d)
    # the ends of the measured arcs: each against the other curve (skipped when its distance
    # to the other chord, less the other curve's depth, cannot beat best)
    for k in range(4):
        on_i = k < 2
        if on_i:
            s = s1 if k == 0 else smax_i
            p = _point(s, ci)
            if max(_point_chord_gap(p[0], p[1], p[2], cj, f_j) - dep_j,
                   _plane_gap(p[0], p[1], cj)) >= best:
                continue
            d, _, _ = _descend(s, min(max(ft * smax_j, t1), smax_j), s, s, t1, smax_j, ci,
                               cj)
        else:
            t = t1 if k == 2 else smax_j
            q = _point(t, cj)
            if max(_point_chord_gap(q[0], q[1], q[2], ci, f_i) - dep_i,
                   _plane_gap(q[0], q[1], ci)) >= best:
                continue
            d, _, _ = _descend(min(max(fs * smax_i, s1), smax_i), t, s1, smax_i, t, t, ci,
                               cj)
        best = min(best, d)
    return best


@numba.njit(cache=True, error_model="numpy")
def pair_gap(i, j, px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0, gap):
    """Smallest distance between the curves of cables ``i`` and ``j`` at a pose.

    Parameters
    ----------
    i, j : int
        The two cables (0-based).
    px, py, pz : float
        Platform reference point [m], world frame.
    arm : ndarray (m, 3)
        ``R b`` of each cable [m]: ``A = (px, py, pz) + arm[i]`` (zero for a point mass).
    ux, uy : ndarray (m,)
        Horizontal unit vector from A towards the exit [-].
    l, h : ndarray (m,)
        Span [m] (>= 0) and rise [m] of each cable.
    w : ndarray (m,)
        Weight per unstretched length [N/m] (0: straight cable).
    ea : ndarray (m,)
        Axial stiffness [N] (``inf``: inextensible).
    H, V_A : ndarray (m,)
        Horizontal tension and vertical pull on the platform [N].
    L0 : ndarray (m,)
        Unstretched length [m] (read for elastic cables only).
    gap : float
        Radius of the exclusion sphere [m] (module notes): when ``A_i`` and ``A_j`` lie within
        ``gap`` of each other, each cable's part within ``gap`` of its own attachment is not
        measured, and a smallest distance on the boundary of that sphere (where two cables
        that diverge from one attachment leave it, ``2 gap sin(angle / 2)`` apart) does not
        count: their vertical planes meet only in the vertical line through the attachment,
        so beyond the sphere they approach again only if the descent from there finds an
        interior minimum; otherwise the pair's distance is ``inf``. For a point mass all
        curves start at the same point.

    Returns
    -------
    float
        The smallest Euclidean distance [m] between the two measured arcs (exact to well below
        1 mm: the descent stops once its points move less than 1e-7 m); ``inf`` when one of
        the cables lies wholly within its exclusion sphere.

    Notes
    -----
    See the module notes: a safeguarded Gauss-Newton descent over the two curve parameters
    from the closest points of the two chords, and point-to-curve descents from the arcs'
    ends.
    """
    ci, smax_i, sv_i = _cable(i, px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0)
    cj, smax_j, sv_j = _cable(j, px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0)
    return _pair(ci, smax_i, sv_i, cj, smax_j, sv_j, _depth(ci, smax_i), _depth(cj, smax_j),
                 gap, math.inf)


#: floats :func:`cables_gap` keeps per cable: its curve tuple (15), smax and s_vertex
_CACHED = 17


@numba.njit(cache=True)
def cables_gap_work_size(m):
    """Length of the ``work`` array :func:`cables_gap` needs for ``m`` cables."""
    return m * (m - 1) // 2 + m + _CACHED * m


@numba.njit(cache=True, error_model="numpy", inline="always")
def _store(work, o, cab, smax, sv):
    """Keep a cable's curve tuple, smax and s_vertex in ``work[o:o + _CACHED]``."""
    (work[o], work[o + 1], work[o + 2], work[o + 3], work[o + 4], work[o + 5], work[o + 6],
     work[o + 7], work[o + 8], work[o + 9], work[o + 10], work[o + 11], work[o + 12],
     work[o + 13], work[o + 14]) = cab
    work[o + 15] = smax
    work[o + 16] = sv


@numba.njit(cache=True, error_model="numpy", inline="always")
def _load(work, o):
    """Return the ``(cab, smax, sv)`` that :func:`_store` kept at ``o``."""
    cab = (work[o], work[o + 1], work[o + 2], work[o + 3], work[o + 4], np.int64(work[o + 5]),
           work[o + 6], work[o + 7], work[o + 8], work[o + 9], work[o + 10], work[o + 11],
           work[o + 12], work[o + 13], work[o + 14])
    return cab, work[o + 15], work[o + 16]


@numba.njit(cache=True, error_model="numpy")
def _plane_gap(x, y, cab):
    """Return a lower bound [m] on a point's distance to a cable's curve.

    The point's horizontal distance to the vertical strip over the cable's plan segment:
    every curve point lies above or below that segment (for an elastic cable, whose end may
    miss its exit by round-off, only the distance across the plane is used; 0 for a
    vertical cable).
    """
    if cab[6] == 0.0:
        return 0.0
    dx = x - cab[0]
    dy = y - cab[1]
    along = dx * cab[3] + dy * cab[4]
    across = -dx * cab[4] + dy * cab[3]
    excess = max(-along, along - cab[6], 0.0) if cab[5] != ELASTIC else 0.0
    return math.sqrt(across * across + excess * excess)


@numba.njit(cache=True, error_model="numpy")
def _line_bound(ci, cj, dep_i, dep_j):
    """Lower bound [m] on two curves' distance from their chords' common normal.

    Along the unit common normal n of the two chords' lines, every pair of chord points is
    the lines' distance d apart; each curve hangs only downwards from its chord, by at most
    its depth, so every pair of curve points is at least ``d - max(dep_i, dep_j) |n_z|``
    apart. Much tighter than the segments' distance less both depths when the normal is
    nearly horizontal; ``-inf`` for nearly parallel chords.
    """
    if ci[5] == ELASTIC or cj[5] == ELASTIC:
        return -math.inf                 # an elastic curve's end misses its exit slightly
    ax, ay, az = ci[0], ci[1], ci[2]
    bx, by, bz = cj[0], cj[1], cj[2]
    px, py, pz = ci[6] * ci[3], ci[6] * ci[4], ci[7]       # chord vectors l u + h e_z
    qx, qy, qz = cj[6] * cj[3], cj[6] * cj[4], cj[7]
    nx = py * qz - pz * qy
    ny = pz * qx - px * qz
    nz = px * qy - py * qx
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    scale = math.sqrt((px * px + py * py + pz * pz) * (qx * qx + qy * qy + qz * qz))
    if not norm > 1e-6 * scale:
        return -math.inf
    d = abs((ax - bx) * nx + (ay - by) * ny + (az - bz) * nz) / norm
    return d - max(dep_i, dep_j) * abs(nz) / norm


@numba.njit(cache=True, error_model="numpy")
def cables_gap(px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0, gap, work, out_pair):
    """Smallest distance between any two cables' curves at a pose, and the closest pair.

    Parameters
    ----------
    px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0, gap
        As in :func:`pair_gap` ([m], [-], [m], [N/m], [N], [N], [m], [m]).
    work : ndarray (>= m (m - 1) / 2 + 18 m,), float64
        Scratch space (:func:`cables_gap_work_size`): the pairs' lower bounds [m], each
        cable's depth below its chord [m], then each cable's curve. Overwritten.
    out_pair : ndarray (2,), int64
        Output: ``(i, j)``, ``i < j``, of the closest pair (0-based); ``(-1, -1)`` when no pair
        is measured (fewer than two cables, or every distance ``inf``).

    Returns
    -------
    float
        ``min over i < j of pair_gap(i, j, ...)`` [m]; ``inf`` when there is no pair. Once a
        pair closer than 1e-6 m is found the search stops (no other pair can be closer by
        more than that): the pair reported is then one of the touching pairs.

    Notes
    -----
    Each pair gets a lower bound (module notes: chord-segment distance minus both cables'
    depths below their chords); pairs are measured in order of increasing bound, and the
    search ends when the smallest remaining bound is not below the best distance found.
    """
    m = l.shape[0]
    n_pairs = m * (m - 1) // 2
    out_pair[0] = -1
    out_pair[1] = -1
    best = math.inf
    cache = n_pairs + m
    for i in range(m):
        ci, smax_i, sv_i = _cable(i, px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0)
        work[n_pairs + i] = _depth(ci, smax_i)
        _store(work, cache + _CACHED * i, ci, smax_i, sv_i)
    k = 0
    for i in range(m):
        ci, _, _ = _load(work, cache + _CACHED * i)
        dep_i = work[n_pairs + i]
        for j in range(i + 1, m):
            cj, _, _ = _load(work, cache + _CACHED * j)
            dep_j = work[n_pairs + j]
            near = False
            if gap > 0.0:
                dx, dy, dz = ci[0] - cj[0], ci[1] - cj[1], ci[2] - cj[2]
                near = dx * dx + dy * dy + dz * dz < gap * gap
            f_i = max(gap - dep_i, 0.0) if near else 0.0
            f_j = max(gap - dep_j, 0.0) if near else 0.0
            bound = _chord_gap(ci, cj, f_i, f_j)[0] - dep_i - dep_j
            if not near:
                bound = max(bound, _line_bound(ci, cj, dep_i, dep_j))
            work[k] = bound
            k += 1
    for _ in range(n_pairs):
        # the unmeasured pair with the smallest bound (measured ones are set to inf)
        kbest = -1
        lb = math.inf
        for k in range(n_pairs):
            if work[k] < lb:
                lb = work[k]
                kbest = k
        if kbest < 0 or not lb < best:
            break
        work[kbest] = math.inf
        # pair index k -> (i, j): row i holds m - 1 - i pairs
        i = 0
        k = kbest
        while k >= m - 1 - i:
            k -= m - 1 - i
            i += 1
        j = i + 1 + k
        ci, smax_i, sv_i = _load(work, cache + _CACHED * i)
        cj, smax_j, sv_j = _load(work, cache + _CACHED * j)
        d = _pair(ci, smax_i, sv_i, cj, smax_j, sv_j, work[n_pairs + i], work[n_pairs + j],
                  gap, best)
        if d < best:
            best = d
            out_pair[0] = i
            out_pair[1] = j
            if best < _TOUCH:
                break
    return best
