"""The parametrised curve of one cable in its vertical plane, for compiled geometry.

A cable hangs in the vertical plane through its platform end ``A`` and its exit ``B``; in that
plane ``xi`` [m] is horizontal from ``A`` towards ``B`` and ``zeta`` [m] the height above
``A`` (docs/physics.md §1-§3). ``l`` [m] is the span, ``h`` [m] the rise, ``w`` [N/m] the
weight per unstretched length (0: the massless straight cable), ``ea`` [N] the axial stiffness
(``inf``: inextensible), ``H`` and ``V_A`` [N] the horizontal tension and the vertical pull on
the platform, ``L0`` [m] the unstretched length.

:func:`parametrise` chooses the parameter ``s`` of a cable (one of :data:`CHORD`,
:data:`INEXTENSIBLE`, :data:`ELASTIC`) and :func:`evaluate` gives the point and tangent at
``s``; :func:`exit_a` and :func:`exit_b` find where the cable leaves the attachment spheres
around its ends. The clearance (:mod:`.clearance`) and the cable-to-cable distance
(:mod:`.interference`) are both written on these.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = [
    "CHORD",
    "ELASTIC",
    "INEXTENSIBLE",
    "curve_point",
    "evaluate",
    "exit_a",
    "exit_b",
    "parametrise",
    "vertex",
]

#: Curve parametrisations returned by :func:`parametrise`: numpy integers, not Python ones,
#: since numba types a Python int constant passed to a compiled function as a literal and
#: compiles the callee once for each value.
CHORD = np.int64(0)          # arc length s along the chord, 0 <= s <= c
INEXTENSIBLE = np.int64(1)   # horizontal distance xi, 0 <= xi <= l
ELASTIC = np.int64(2)        # unstretched arc length p, 0 <= p <= L0

# sphere crossings: Newton stops when its step is below this fraction of the radius; the
# point returned is then off by about the step squared over the radius (1e-8 radius), far
# inside the 1 mm promised
_CROSSING_RTOL = 1e-4
_MAX_CROSSING_ITERATIONS = 60
# below this |u| = xi w / (2 H) the inextensible curve's sinh(u) is its Taylor series
_SERIES_U = 0.05


@numba.njit(cache=True, error_model="numpy")
def evaluate(s, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """Point and tangent ``(xi, zeta, dxi/ds, dzeta/ds)`` at parameter ``s`` of a cable.

    ``sa = V_A / H`` and ``ca = sqrt(1 + sa**2)`` come from :func:`parametrise`.
    """
    if mode == CHORD:
        return s * l / c, s * h / c, l / c, h / c
    if mode == INEXTENSIBLE:
        # z = a [cosh(xi/a + q0) - cosh(q0)] = 2 a sinh(u) sinh(u + q0), u = xi / (2a),
        # sinh(q0) = sa: no cancellation for a taut cable (a >> l)
        # a and 1 / (2a) are both taken from H and w (two divisions that do not wait for s),
        # so that u costs a product: in a sphere crossing s arrives last
        a = H / w
        u = s * (0.5 * w / H)
        if abs(u) < _SERIES_U:
            # sinh's Taylor series to u**7: the first omitted term, u**9 / 9!, is below
            # 1e-17 u here, and the series costs a fraction of the library's sinh (its
            # coefficients as products, not divisions)
            u2 = u * u
            su = u * (1.0 + u2 * (1.0 / 6.0) * (1.0 + u2 * (1.0 / 20.0)
                                                  * (1.0 + u2 * (1.0 / 42.0))))
        else:
            su = math.sinh(u)
        cu = math.sqrt(1.0 + su * su)
        z = 2.0 * a * su * (su * ca + cu * sa)
        slope = 2.0 * su * cu * ca + (1.0 + 2.0 * su * su) * sa   # sinh(2u + q0)
        return s, z, 1.0, slope
    # Irvine's elastic catenary at unstretched arc length p = s from A (docs/physics.md §3):
    # asinh(b) - asinh(a) = log1p(d (P_a + P_b) / ((r_a + r_b) P_a)), P = v + sqrt(1 + v^2)
    # computed without cancellation, d = b - a = w p / H; sqrt(1+b^2) - sqrt(1+a^2) =
    # d (a + b) / (r_a + r_b)
    v = V_A + w * s
    b = v / H
    rb = math.sqrt(1.0 + b * b)
    pa = sa + ca if sa >= 0.0 else 1.0 / (ca - sa)
    pb = b + rb if b >= 0.0 else 1.0 / (rb - b)
    d = w * s / H
    xi = H * s / ea + (H / w) * math.log1p(d * (pa + pb) / ((ca + rb) * pa))
    zeta = (V_A * s + 0.5 * w * s * s) / ea + s * (sa + b) / (ca + rb)
    return xi, zeta, H / ea + 1.0 / rb, v / ea + b / rb


@numba.njit(cache=True, error_model="numpy")
def parametrise(l, h, w, ea, H, V_A, L0):
    """Parametrisation of a cable: ``(mode, s_max, c, sa, ca, s_vertex)``.

    ``s_vertex`` is the parameter of the lowest point (the vertex of a U, else the lower end).
    """
    c = math.sqrt(l * l + h * h)
    if w == 0.0 or l == 0.0:
        return CHORD, c, c, 0.0, 1.0, (0.0 if h >= 0.0 else c)
    sa = V_A / H
    ca = math.sqrt(1.0 + sa * sa)
    if not math.isfinite(ea):
        sv = 0.0
        if sa < 0.0:
            sv = min(-(H / w) * math.asinh(sa), l)   # docs/physics.md §2, lowest point
        return INEXTENSIBLE, l, c, sa, ca, sv
    sv = min(max(-V_A / w, 0.0), L0)                  # where V(p) = V_A + w p changes sign
    return ELASTIC, L0, c, sa, ca, sv


@numba.njit(cache=True, error_model="numpy")
def vertex(sv, smax, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """In-plane point ``(xi, zeta)`` [m] of the lowest point, at parameter ``sv``."""
    if sv == 0.0:
        return 0.0, 0.0
    if sv == smax:
        return l, h
    xv, zv, _, _ = evaluate(sv, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return xv, zv


@numba.njit(cache=True, error_model="numpy")
def _crossing(ex, ez, radius, s_in, s_out, s0, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """Where the cable crosses the sphere of ``radius`` [m] around ``(ex, ez)``.

    ``s_in`` lies inside the sphere, ``s_out`` outside; safeguarded Newton from ``s0`` on
    ``g(s) = |P(s) - E|**2 - radius**2``, keeping the bracket. Returns ``(s, xi, zeta)``; the
    point is the last evaluated one moved along its tangent by the last Newton step, accepted
    once that step is below ``_CROSSING_RTOL radius`` (its error is then of the order of the
    step squared over the radius).
    """
    r2 = radius * radius
    tol = _CROSSING_RTOL * radius
    s = s0
    lo = min(s_in, s_out)
    hi = max(s_in, s_out)
    if not (lo < s < hi):
        s = 0.5 * (s_in + s_out)
    xi = 0.0
    ze = 0.0
    for _ in range(_MAX_CROSSING_ITERATIONS):
        xi, ze, dxi, dze = evaluate(s, mode, l, h, w, ea, H, V_A, c, sa, ca)
        dx = xi - ex
        dz = ze - ez
        g = dx * dx + dz * dz - r2
        gp = 2.0 * (dx * dxi + dz * dze)
        if g < 0.0:
            s_in = s
        else:
            s_out = s
        lo = min(s_in, s_out)
        hi = max(s_in, s_out)
        step = -g / gp if gp != 0.0 else math.inf
        if lo <= s + step <= hi:
            if abs(step) <= tol:
                return s + step, xi + step * dxi, ze + step * dze
            s = s + step
        else:
            s = 0.5 * (lo + hi)
            if hi - lo <= tol:
                break
    return s, xi, ze


@numba.njit(cache=True, error_model="numpy")
def _end_guess(radius, at_b, smax, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """Parameter offset from an end to its tangent line's crossing of the end's sphere."""
    if at_b:
        t = evaluate(smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
        return -radius / math.sqrt(t[2] * t[2] + t[3] * t[3])
    if mode == INEXTENSIBLE:
        # the tangent (1, s_A) at A meets the sphere at xi0 = radius / ca; one Newton step on
        # the osculating parabola zeta = s_A xi + (w ca / 2H) xi**2 corrects it to second
        # order, so that the first evaluation usually lands within _CROSSING_RTOL
        x0 = radius / ca
        k = 0.5 * w * ca / H
        z0 = sa * x0 + k * x0 * x0
        g = x0 * x0 + z0 * z0 - radius * radius
        gp = 2.0 * (x0 + z0 * (sa + 2.0 * k * x0))
        return x0 - g / gp if gp > 0.0 else x0
    if mode == ELASTIC:
        return radius / math.hypot(H / ea + 1.0 / ca, V_A / ea + sa / ca)
    return radius


@numba.njit(cache=True, error_model="numpy")
def exit_a(radius, sv, dva2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """First point (from A) outside the sphere around A: ``(s, xi, zeta)``.

    ``s = smax`` when there is none (the cable from its vertex on is treated as exempt).
    """
    r2 = radius * radius
    if r2 == 0.0:
        return 0.0, 0.0, 0.0
    if mode == CHORD:
        if c <= radius:
            return smax, l, h
        return radius, radius * l / c, radius * h / c
    if sv > 0.0 and dva2 >= r2:
        # the descending part [0, sv] moves away from A monotonically
        s0 = _end_guess(radius, np.bool_(False), smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
        return _crossing(0.0, 0.0, radius, 0.0, sv, s0, mode, l, h, w, ea, H, V_A, c, sa, ca)
    if c <= radius:
        return smax, l, h
    s0 = -1.0
    if sv == 0.0:
        s0 = _end_guess(radius, np.bool_(False), smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return _crossing(0.0, 0.0, radius, sv, smax, s0, mode, l, h, w, ea, H, V_A, c, sa, ca)


@numba.njit(cache=True, error_model="numpy")
def exit_b(radius, sv, dvb2, smax, mode, l, h, w, ea, H, V_A, c, sa, ca):
    """First point (from B) outside the sphere around B: ``(s, xi, zeta)``; ``s = 0`` if none."""
    r2 = radius * radius
    if r2 == 0.0:
        return smax, l, h
    if mode == CHORD:
        if c <= radius:
            return 0.0, 0.0, 0.0
        return c - radius, (c - radius) * l / c, (c - radius) * h / c
    if sv < smax and dvb2 >= r2:
        # the ascending part [sv, smax] moves away from B monotonically (walking from B)
        s0 = smax + _end_guess(radius, np.bool_(True), smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
        return _crossing(l, h, radius, smax, sv, s0, mode, l, h, w, ea, H, V_A, c, sa, ca)
    if c <= radius:
        return 0.0, 0.0, 0.0
    s0 = -1.0
    if sv == smax:
        s0 = smax + _end_guess(radius, np.bool_(True), smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return _crossing(l, h, radius, sv, 0.0, s0, mode, l, h, w, ea, H, V_A, c, sa, ca)


@numba.njit(cache=True, error_model="numpy")
def curve_point(t, l, h, w, ea, H, V_A, L0):
    """Point of a cable in its vertical plane at the parameter ``t``.

    Parameters
    ----------
    t : float
        Curve parameter [-], 0 at A, 1 at B: ``xi = t l`` for an inextensible catenary, the
        unstretched arc length ``t L0`` for an elastic one, ``t`` of the chord for a straight
        (``w == 0``) or vertical (``l == 0``) cable.
    l, h : float
        Span [m] (>= 0) and rise [m].
    w : float
        Weight per unstretched length [N/m] (0: massless straight cable).
    ea : float
        Axial stiffness [N] (``inf``: inextensible).
    H, V_A : float
        Horizontal tension and vertical pull on the platform [N] (unused for the chord).
    L0 : float
        Unstretched length [m] (used by the elastic cable only).

    Returns
    -------
    xi : float
        Horizontal distance from A towards B [m].
    zeta : float
        Height above A [m].

    Notes
    -----
    Inextensible (docs/physics.md §2): ``z(xi) = a [cosh(xi/a + q0) - cosh(q0)]``,
    ``a = H / w``, ``sinh(q0) = V_A / H``, evaluated as ``2 a sinh(u) sinh(u + q0)`` with
    ``u = xi / (2a)``, which keeps a taut cable's small sag to full precision. Elastic
    (Irvine, docs/physics.md §3): ``xi(p) = H p / EA + (H/w)[asinh((V_A + w p)/H) -
    asinh(V_A/H)]``, ``zeta(p) = (V_A p + w p**2 / 2)/EA + (H/w)[sqrt(1 + ((V_A + w p)/H)**2)
    - sqrt(1 + (V_A/H)**2)]``, with both differences rewritten without cancellation.
    """
    mode, smax, c, sa, ca, _ = parametrise(l, h, w, ea, H, V_A, L0)
    if mode == CHORD:
        return t * l, t * h
    r = evaluate(t * smax, mode, l, h, w, ea, H, V_A, c, sa, ca)
    return r[0], r[1]
