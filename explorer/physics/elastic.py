"""One elastic cable: Irvine's elastic catenary for a given unstretched length.

References
----------
.. [1] H. M. Irvine, *Cable Structures*, MIT Press, 1981, eq. (2.4)-(2.5): given H and the
   vertical force V_A at the lower end A, with V_B = V_A + w L0,

   l = H L0 / EA + (H / w) [asinh(V_B / H) - asinh(V_A / H)]
   h = (V_A L0 + w L0^2 / 2) / EA + (H / w) [sqrt(1 + (V_B/H)^2) - sqrt(1 + (V_A/H)^2)]
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numba
import numpy as np

from .catenary import cable_kernel

__all__ = ["ElasticEval", "ElasticState", "elastic_catenary", "elastic_kernel", "elastic_pull"]

#: One elastic cable evaluated at a chord tension (what :func:`elastic_kernel` returns): the
#: fields of :data:`explorer.physics.catenary.CableEval` (``L0`` unstretched), then the
#: stretched length ``L`` [m] and ``dL0 = dL0/dx`` [m/N].
ElasticEval = namedtuple("ElasticEval",
                         "H V_A V_B T_A T_B T_low L0 z_low dV d2V alpha L dL0")


@numba.njit(cache=True, error_model="numpy")
def _irvine(l, h, w, ea, H, va, L0):
    """Irvine's equations [1]_ minus the geometry, (f1, f2), and their derivatives.

    Returns ``(f1, f2, df1/dV_A, df1/dL0, df2/dV_A, df2/dL0, df1/dH, df2/dH)``.
    """
    vb = va + w * L0
    a = va / H
    b = vb / H
    ra = math.sqrt(1.0 + a * a)
    rb = math.sqrt(1.0 + b * b)
    arc = math.asinh(b) - math.asinh(a)
    f1 = H * L0 / ea + (H / w) * arc - l
    f2 = (va * L0 + 0.5 * w * L0 * L0) / ea + (H / w) * (rb - ra) - h
    return (f1, f2, (1.0 / rb - 1.0 / ra) / w, H / ea + 1.0 / rb,
            L0 / ea + (b / rb - a / ra) / w, vb / ea + b / rb,
            L0 / ea + (arc - b / rb + a / ra) / w, (1.0 / rb - 1.0 / ra) / w)


@numba.njit(cache=True, error_model="numpy")
def _residual(u, va, l, h, w, L0, EA):
    """Irvine's two equations minus the geometry, and their Jacobian in (log H, V_A)."""
    H = math.exp(u)
    f1, f2, dl_dva, _, dh_dva, _, dl_dh, dh_dh = _irvine(l, h, w, EA, H, va, L0)
    return f1, f2, dl_dh * H, dl_dva, dh_dh * H, dh_dva


@numba.njit(cache=True, error_model="numpy")
def _solve_one(l, h, w, L0, EA, max_iterations):
    """Newton in (log H, V_A) with step halving on the residual norm; returns (H, V_A, ok)."""
    c = math.sqrt(l * l + h * h)
    # start: the straight elastic cable when the length is short of the chord (taut), else a
    # moderately slack catenary's horizontal tension
    if L0 < c:
        T = EA * (c - L0) / L0
    else:
        T = max(w * c, w * L0 * L0 / (8.0 * math.sqrt(max(L0 * L0 - c * c, 1e-12 * c * c))))
    H = max(T * l / c, 1e-9 * (w * c + 1.0))
    va = T * h / c - 0.5 * w * L0
    u = math.log(H)
    scale = l + abs(h) + L0
    f1, f2, j11, j12, j21, j22 = _residual(u, va, l, h, w, L0, EA)
    norm = abs(f1) + abs(f2)
    for _ in range(max_iterations):
        if norm <= 1e-13 * scale:
            return math.exp(u), va, True
        det = j11 * j22 - j12 * j21
        if det == 0.0 or not math.isfinite(det):
            return math.exp(u), va, False
        du = (-f1 * j22 + f2 * j12) / det
        dv = (-f2 * j11 + f1 * j21) / det
        if abs(du) > 2.0:                  # at most e^2 per step in H
            s = 2.0 / abs(du)
            du *= s
            dv *= s
        t = 1.0
        for _ in range(40):
            r = _residual(u + t * du, va + t * dv, l, h, w, L0, EA)
            n = abs(r[0]) + abs(r[1])
            if math.isfinite(n) and n < norm:
                break
            t *= 0.5
        u += t * du
        va += t * dv
        f1, f2, j11, j12, j21, j22 = r
        norm = n
    return math.exp(u), va, norm <= 1e-9 * scale


@numba.njit(cache=True, error_model="numpy")
def _solve_array(l, h, w, L0, EA, H, va, ok):
    for i in range(l.shape[0]):
        H[i], va[i], ok[i] = _solve_one(l[i], h[i], w[i], L0[i], EA[i], np.int64(100))


@dataclass(frozen=True)
class ElasticState:
    """Elastic cables, every field shaped like the broadcast inputs.

    Attributes
    ----------
    horizontal_tension : ndarray
        ``H`` [N].
    vertical_platform, vertical_exit : ndarray
        ``V_A`` (pull on the platform, up positive) and ``V_B`` (on the frame, down positive)
        [N].
    tension_platform, tension_exit : ndarray
        ``T_A``, ``T_B`` [N].
    unstretched_length, stretched_length : ndarray
        [m].
    converged : ndarray of bool
        False where Newton did not meet the geometry to 1e-9 of its size (values then NaN).
    """

    horizontal_tension: np.ndarray
    vertical_platform: np.ndarray
    vertical_exit: np.ndarray
    tension_platform: np.ndarray
    tension_exit: np.ndarray
    unstretched_length: np.ndarray
    stretched_length: np.ndarray
    converged: np.ndarray


def elastic_catenary(span, rise, weight_per_length, unstretched_length, stiffness):
    """Elastic catenary of a given unstretched length between two points (Irvine [1]_).

    Parameters
    ----------
    span : array_like
        Horizontal span ``l`` [m], > 0.
    rise : array_like
        Rise of the exit above the platform end ``h`` [m].
    weight_per_length : array_like
        ``w`` [N/m], > 0.
    unstretched_length : array_like
        ``L0`` [m], > 0 (it may be shorter than the chord: the cable then stretches).
    stiffness : array_like
        Axial stiffness ``EA`` [N], > 0.

    Returns
    -------
    ElasticState

    Notes
    -----
    Newton's method on Irvine's two equations in (log H, V_A) with the analytic 2x2 Jacobian
    and step halving. As ``EA -> oo`` the answer tends to the inextensible catenary
    (:func:`explorer.physics.catenary_from_length`). The stretched length is
    ``L0 + (1 / (2 w EA)) [V_B T_B - V_A T_A + H^2 (asinh(V_B/H) - asinh(V_A/H))]``, the
    integral of T / EA along the unstretched cable.
    """
    arrays = np.broadcast_arrays(*(np.asarray(a, float) for a in
                                   (span, rise, weight_per_length, unstretched_length,
                                    stiffness)))
    l, h, w, L0, EA = arrays
    for name, a in (("span", l), ("weight_per_length", w), ("unstretched_length", L0),
                    ("stiffness", EA)):
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"{name} must be finite and > 0")
    if not np.all(np.isfinite(h)):
        raise ValueError("rise must be finite")
    shape = l.shape
    flat = [np.ascontiguousarray(a).ravel() for a in (l, h, w, L0, EA)]
    H = np.empty(l.size)
    va = np.empty(l.size)
    ok = np.empty(l.size, dtype=np.bool_)
    _solve_array(*flat, H, va, ok)
    H = np.where(ok, H, np.nan)
    va = np.where(ok, va, np.nan)
    w_, L0_, EA_ = flat[2], flat[3], flat[4]
    vb = va + w_ * L0_
    ta = np.hypot(H, va)
    tb = np.hypot(H, vb)
    stretch = (vb * tb - va * ta + H**2 * (np.arcsinh(vb / H) - np.arcsinh(va / H))) \
        / (2 * w_ * EA_)
    out = [a.reshape(shape) for a in (H, va, vb, ta, tb, L0_, L0_ + stretch, ok)]
    return ElasticState(*out)


@numba.njit(cache=True, error_model="numpy")
def elastic_kernel(l, h, w, ea, x):
    """Evaluate one elastic cable for a chord tension ``x`` (the solvers' unknown).

    The horizontal tension is ``H = x l / c`` as for the inextensible cable
    (:func:`explorer.physics.catenary.cable_kernel`); given ``H`` and the geometry, Irvine's two
    equations [1]_ fix ``V_A`` and the unstretched length ``L0``, found by Newton's method in
    ``(V_A, L0)`` from the inextensible cable of the same ``H``.

    Parameters
    ----------
    l, h : float
        Span and rise [m].
    w : float
        Weight per length [N/m], > 0.
    ea : float
        Axial stiffness [N], > 0; ``inf`` gives the inextensible cable.
    x : float
        Chord tension [N], > 0.

    Returns
    -------
    ElasticEval
        The 11 values of :func:`~explorer.physics.catenary.cable_kernel` (``L0`` unstretched;
        ``d2V`` is the inextensible cable's, used only as curvature by the solvers; the exact
        one is :func:`elastic_pull`'s), the
        stretched length ``L`` [m] and ``dL0 = dL0/dx`` [m/N] (NaN where the tensions are the
        inextensible cable's, so that ``T_B - T_A = w h`` holds exactly).

    Notes
    -----
    ``dV/dx`` is exact, by implicit differentiation of Irvine's equations. A vertical cable
    (``l = 0``) keeps the inextensible tensions of its chord tension and stretches under them:
    ``L0 (1 + T_low / EA) + w L0^2 / (2 EA) = |h|``.
    """
    r = cable_kernel(l, h, w, x)
    H, va, vb, ta, tb, t_low, L0, z_low, dv, d2v, alpha = r
    if not math.isfinite(ea) or w == 0.0:
        if not math.isfinite(ea):
            return ElasticEval(H, va, vb, ta, tb, t_low, L0, z_low, dv, d2v, alpha, L0,
                               math.nan)
        # massless elastic cable: straight, tension x, stretched to the chord
        q = 1.0 + x / ea
        return ElasticEval(H, va, vb, ta, tb, t_low, L0 / q, z_low, dv, d2v, alpha, L0,
                           -L0 / (ea * q * q))
    if l == 0.0:
        # L0 (1 + t_low / EA) + w L0^2 / (2 EA) = |h|, the smaller positive root
        p = 1.0 + t_low / ea
        q = w / (2.0 * ea)
        L0 = 2.0 * abs(h) / (p + math.sqrt(p * p + 4.0 * q * abs(h)))
        return ElasticEval(H, va, vb, ta, tb, t_low, L0, z_low, dv, d2v, alpha, abs(h),
                           math.nan)
    # Newton on Irvine's equations in (V_A, L0) at fixed H, from the inextensible cable,
    # with step halving on |f1| + |f2|; NaN everywhere if it fails
    L0 = L0 / (1.0 + 0.5 * (ta + tb) / ea)
    scale = l + abs(h)
    f1, f2, j11, j12, j21, j22, f1h, f2h = _irvine(l, h, w, ea, H, va, L0)
    norm = abs(f1) + abs(f2)
    for _ in range(60):
        if norm <= 1e-13 * scale:
            break
        det = j11 * j22 - j12 * j21
        if det == 0.0 or not math.isfinite(det):
            break
        dva = (-f1 * j22 + f2 * j12) / det
        dl0 = (-f2 * j11 + f1 * j21) / det
        t = 1.0
        for _ in range(50):
            if L0 + t * dl0 > 0.0:
                r2 = _irvine(l, h, w, ea, H, va + t * dva, L0 + t * dl0)
                n2 = abs(r2[0]) + abs(r2[1])
                if n2 < norm:
                    break
            t *= 0.5
        else:
            break
        va += t * dva
        L0 += t * dl0
        f1, f2, j11, j12, j21, j22, f1h, f2h = r2
        norm = n2
    if not (norm <= 1e-9 * scale):
        nan = math.nan
        return ElasticEval(nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, alpha, nan, nan)
    # derivatives in H at fixed geometry, by the implicit function theorem (the Jacobian is
    # the last evaluated one: at the final (V_A, L0))
    vb = va + w * L0
    a = va / H
    b = vb / H
    ra = math.sqrt(1.0 + a * a)
    rb = math.sqrt(1.0 + b * b)
    det = j11 * j22 - j12 * j21
    dva_dh = (-f1h * j22 + f2h * j12) / det
    dl0_dh = (-f2h * j11 + f1h * j21) / det
    ta = H * ra
    tb = H * rb
    if va < 0.0 < vb:
        t_low = H
        s = -va / w                                 # unstretched arc length to the low point
        z_low = (va * s + 0.5 * w * s * s) / ea + (H / w) * (1.0 - ra)
    else:
        t_low = min(ta, tb)
        z_low = min(0.0, h)
    stretch = (vb * tb - va * ta + H * H * (math.asinh(b) - math.asinh(a))) / (2.0 * w * ea)
    return ElasticEval(H, va, vb, ta, tb, t_low, L0, z_low, alpha * dva_dh, d2v, alpha,
                       L0 + stretch, alpha * dl0_dh)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _curvature_terms(v, H, ea, dv):
    """One end's ``d2/dH2`` of Irvine's two potentials along the solution, (r1, r2).

    With ``T = sqrt(H^2 + v^2)``, Irvine's equations [1]_ are ``(P(v_B) - P(v_A)) / w = (l, h)``
    for ``P1(v, H) = H asinh(v / H) + H v / EA`` and ``P2(v, H) = T + v^2 / (2 EA)``; this is
    ``P_HH + 2 P_vH v' + P_vv v'^2`` at one end, ``v' = dv/dH``.
    """
    t3 = (H * H + v * v) ** 1.5
    r1 = -v * v * v / (H * t3) + 2.0 * (v * v / t3 + 1.0 / ea) * dv - H * v / t3 * dv * dv
    r2 = v * v / t3 - 2.0 * v * H / t3 * dv + (H * H / t3 + 1.0 / ea) * dv * dv
    return r1, r2


@numba.njit(cache=True, error_model="numpy")
def elastic_pull(l, h, w, ea, x):
    """``(V_A, dV_A/dx, d2V_A/dx2, e)`` of one elastic cable at chord tension ``x``.

    [N], [-], [1/N], [1/N]. :func:`elastic_kernel` returns the same ``V_A`` and ``dV``; its
    ``d2V`` is the inextensible cable's (Newton's curvature). Here ``d2V`` is the second
    derivative of Irvine's equations [1]_ at fixed geometry, by implicit differentiation in the
    unknowns ``(V_A, V_B)``: ``J u'' = -(r(V_B) - r(V_A))`` with ``J`` their Jacobian and ``r``
    from :func:`_curvature_terms`, ``u' = (V_A', V_A' + w L0')`` from the kernel. The
    certificates use it: an elastic cable's ``V`` turns concave again where the stretch takes
    over (docs/physics.md §5).

    ``e`` estimates the round-off of ``d2V``: the two ends' terms nearly cancel on a taut
    cable (``V_B - V_A = w L0`` is small against the tension), so that past about 10^4 times
    the cable's weight a stiff cable's ``d2V`` has no correct digit. It is first-order error
    propagation through the 2x2 solve with a relative error of 1e-13 in each term (the
    kernel's geometric tolerance); where ``|d2V| <= e`` its sign is unknown. Vertical,
    massless or ``ea = inf`` cables: the kernel's values, exact there (``e = 0``).
    """
    r = elastic_kernel(l, h, w, ea, x)
    if not math.isfinite(ea) or w == 0.0 or l == 0.0:
        return r.V_A, r.dV, r.d2V, 0.0
    H = r.H
    va = r.V_A
    vb = r.V_B
    da = r.dV / r.alpha                 # dV_A/dH
    db = da + w * r.dL0 / r.alpha       # dV_B/dH
    ta = math.sqrt(H * H + va * va)
    tb = math.sqrt(H * H + vb * vb)
    # J = d(P(v_B) - P(v_A))/d(v_A, v_B), rows P1, P2 (the common 1/w cancels)
    j11 = -(H / ta + H / ea)
    j12 = H / tb + H / ea
    j21 = -(va / ta + va / ea)
    j22 = vb / tb + vb / ea
    det = j11 * j22 - j12 * j21
    a1, a2 = _curvature_terms(va, H, ea, da)
    b1, b2 = _curvature_terms(vb, H, ea, db)
    r1 = b1 - a1
    r2 = b2 - a2
    dda = (-r1 * j22 + r2 * j12) / det
    err = 1e-11 * ((abs(a1) + abs(b1)) * abs(j22) + (abs(a2) + abs(b2)) * abs(j12)
                   + abs(dda) * (abs(j11 * j22) + abs(j12 * j21))) / abs(det)
    scale = r.alpha * r.alpha
    return va, r.dV, scale * dda, scale * err
