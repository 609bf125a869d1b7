"""One cable: the massless straight cable and the inextensible catenary.

The kernels here are scalar functions compiled with numba; the public functions broadcast
them over arrays of any shape (typically ``(n_poses, n_cables)``).

Geometry, per docs/physics.md §1-§2: the cable runs from its platform attachment ``A`` to its
exit ``B``; ``l`` is the horizontal span ``||(B - A)_xy||`` [m] and ``h = z_B - z_A`` [m] the
rise (negative when the exit is below the platform).

Parametrisation
---------------
The solvers do not use the horizontal tension ``H`` as the unknown of a cable, because a cable
right under its exit has ``H = 0`` whatever it carries. They use the *chord tension*
``x = H c / l`` [N], with ``c = sqrt(l**2 + h**2)`` the chord length. For a massless cable ``x``
is the cable's tension; for a catenary it is the tension a straight cable would have with the
same horizontal component. The map ``x -> H = x l / c`` is linear per cable, so objectives and
constraints keep their convexity, and ``x`` stays finite and well scaled as ``l -> 0``, where
the catenary tends to a vertical hanging cable (``H = 0``) with a finite tension.

References
----------
.. [1] P. Liu, Y. Qiu, "Cable tension distributions of a cable-driven parallel robot with
   non-negligible cable mass", Eq. (1)-(2).
.. [2] H. M. Irvine, *Cable Structures*, MIT Press, 1981, chapter 1.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numba
import numpy as np

__all__ = [
    "CableEval",
    "CableState",
    "catenary",
    "cable_state",
    "catenary_from_length",
    "straight",
]

# Below this |beta| the functions of beta / sinh(beta) use their Taylor series: the closed
# forms cancel there. At 0.05 the first omitted term is below 1e-16 relative.
_SERIES_BETA = 0.05
# sinh overflows past ~710; beyond this beta the cable carries astronomically large tensions
# (its sag is hundreds of spans) and the values saturate instead of overflowing.
_MAX_BETA = 700.0

#: One cable evaluated at a chord tension (what :func:`cable_kernel` returns): horizontal
#: tension ``H`` [N]; vertical pulls ``V_A`` on the platform (up positive) and ``V_B`` on the
#: frame (down positive) [N]; tensions ``T_A``, ``T_B`` at the ends and ``T_low`` the smallest
#: along the cable [N]; unstretched length ``L0`` [m]; height ``z_low`` of the lowest point
#: relative to the attachment [m]; ``dV = dV_A/dx`` [-]; ``d2V = d2V_A/dx2`` [1/N];
#: ``alpha = dH/dx = l/c`` [-].
CableEval = namedtuple("CableEval", "H V_A V_B T_A T_B T_low L0 z_low dV d2V alpha")


@numba.njit(cache=True, error_model="numpy")
def cable_kernel(l, h, w, x):
    """Evaluate one cable for a chord tension ``x``.

    Parameters
    ----------
    l : float
        Horizontal span [m], >= 0.
    h : float
        Rise of the exit above the attachment [m].
    w : float
        Weight per length ``rho g`` [N/m], >= 0 (0: massless straight cable).
    x : float
        Chord tension [N], > 0 (see the module notes).

    Returns
    -------
    CableEval
        ``(H, V_A, V_B, T_A, T_B, T_low, L0, z_low, dV, d2V, alpha)``, see :data:`CableEval`.

    Notes
    -----
    With ``beta = w l / (2 H)`` and ``q = asinh((h / l) beta / sinh(beta))`` (Eq. 1-2 in [1]):
    ``s_A = sinh(q - beta)``, ``s_B = sinh(q + beta)``, ``L0 = l cosh(q) sinh(beta) / beta``,
    ``T_A = H cosh(q - beta)``, ``T_B = H cosh(q + beta)``. The forms avoid the cancellation of
    ``(H / w)(s_B - s_A)`` for small sag. The derivatives follow from
    ``dV/dH = s_A + beta cosh(q - beta)(1 - q')`` and
    ``d2V/dH2 = (beta**2 / H)(s_A (1 - q')**2 + cosh(q - beta) q'')``, primes being
    derivatives with respect to beta. While ``beta < 1``, ``sinh(q -+ beta)`` come from the
    addition theorems (no ``asinh``); ``beta / sinh(beta)`` and its derivatives use their
    Taylor series below ``beta = 0.05``, where the closed forms cancel.
    """
    c = math.sqrt(l * l + h * h)
    if w == 0.0 or c == 0.0:
        # massless straight cable (docs/physics.md §2, the w -> 0 limit)
        if c == 0.0:
            return CableEval(0.0, 0.0, 0.0, x, x, x, 0.0, 0.0, 0.0, 0.0, 0.0)
        alpha = l / c
        va = x * h / c
        return CableEval(alpha * x, va, va, x, x, x, c, min(0.0, h), h / c, 0.0, alpha)
    if l == 0.0:
        # vertical cable: H = 0, the limit l -> 0 at fixed x of the catenary (see module notes)
        a = w * abs(h) / x
        em = -math.expm1(-a)              # 1 - exp(-a)
        t_low = w * abs(h) * math.exp(-a) / em   # w|h| / (exp(a) - 1)
        dv = a * a * math.exp(-a) / (em * em)
        d2 = (a * math.exp(-a) / (em * em * em)) * ((2.0 - a) * em - 2.0 * a * math.exp(-a))
        d2 = d2 * (-a / x)
        if h > 0.0:
            ta = t_low
            tb = t_low + w * h
            return CableEval(0.0, ta, tb, ta, tb, ta, h, 0.0, dv, d2, 0.0)
        ta = t_low + w * abs(h)
        return CableEval(0.0, -ta, -t_low, ta, t_low, t_low, abs(h), h, -dv, -d2, 0.0)
    alpha = l / c
    H = alpha * x
    beta = w * c / (2.0 * x)            # = w l / (2 H)
    if beta > _MAX_BETA:
        beta = _MAX_BETA
    k = h / l
    if beta < _SERIES_BETA:
        b2 = beta * beta
        g = 1.0 - b2 / 6.0 + 7.0 * b2 * b2 / 360.0 - 31.0 * b2 * b2 * b2 / 15120.0
        g1 = beta * (-1.0 / 3.0 + 7.0 * b2 / 90.0 - 31.0 * b2 * b2 / 2520.0
                     + 127.0 * b2 * b2 * b2 / 75600.0)
        g2 = -1.0 / 3.0 + 7.0 * b2 / 30.0 - 31.0 * b2 * b2 / 504.0 + 127.0 * b2 * b2 * b2 / 10800.0
        shb = beta * (1.0 + b2 / 6.0 * (1.0 + b2 / 20.0 * (1.0 + b2 / 42.0)))
        chb = 1.0 + b2 / 2.0 * (1.0 + b2 / 12.0 * (1.0 + b2 / 30.0 * (1.0 + b2 / 56.0)))
    else:
        e = math.exp(beta)
        shb = 0.5 * (e - 1.0 / e)
        chb = 0.5 * (e + 1.0 / e)
        g = beta / shb
        g1 = (shb - beta * chb) / (shb * shb)
        g2 = -2.0 * chb / (shb * shb) + beta * (1.0 + chb * chb) / (shb * shb * shb)
    sq = k * g                          # sinh(q)
    chq = math.sqrt(1.0 + sq * sq)      # cosh(q)
    if beta < 1.0:
        # addition theorems: no cancellation while sinh(beta), cosh(beta) are O(1)
        sa = sq * chb - chq * shb       # sinh(q - beta)
        sb = sq * chb + chq * shb       # sinh(q + beta)
    else:
        q = math.asinh(sq)
        sa = math.sinh(q - beta)
        sb = math.sinh(q + beta)
    ca = math.sqrt(1.0 + sa * sa)       # cosh(q - beta)
    cb = math.sqrt(1.0 + sb * sb)
    va = H * sa
    vb = H * sb
    ta = H * ca
    tb = H * cb
    length = l * chq / g
    if sa < 0.0 < sb:
        t_low = H
        # sinh^2((q - beta) / 2) = (cosh(q - beta) - 1) / 2 = s_A^2 / (2 (cosh(q - beta) + 1))
        z_low = -(l / beta) * sa * sa / (2.0 * (ca + 1.0))
    else:
        t_low = min(ta, tb)
        z_low = min(0.0, h)
    qb = k * g1 / chq                   # dq/dbeta
    qbb = k * g2 / chq - (sq / chq) * qb * qb
    one_m = 1.0 - qb
    dv_dh = sa + beta * ca * one_m
    d2v_dh2 = (beta * beta / H) * (sa * one_m * one_m + ca * qbb)
    return CableEval(H, va, vb, ta, tb, t_low, length, z_low, alpha * dv_dh,
                     alpha * alpha * d2v_dh2, alpha)


@numba.njit(cache=True, error_model="numpy")
def _kernel_array(l, h, w, x, out):
    for i in range(l.shape[0]):
        r = cable_kernel(l[i], h[i], w[i], x[i])
        out[0, i] = r.H
        out[1, i] = r.V_A
        out[2, i] = r.V_B
        out[3, i] = r.T_A
        out[4, i] = r.T_B
        out[5, i] = r.T_low
        out[6, i] = r.L0
        out[7, i] = r.z_low
        out[8, i] = r.dV
        out[9, i] = r.d2V
        out[10, i] = r.alpha


@dataclass(frozen=True)
class CableState:
    """State of cables, every field shaped like the broadcast inputs.

    Attributes
    ----------
    horizontal_tension : ndarray
        ``H`` [N], the same all along the cable.
    vertical_platform : ndarray
        ``V_A``, vertical component of the pull on the platform, up positive [N].
    vertical_exit : ndarray
        ``V_B``, vertical component of the pull on the frame at the exit, down positive [N].
    tension_platform, tension_exit : ndarray
        Tensions at the platform end ``T_A`` and at the exit ``T_B`` [N].
    tension_lowest : ndarray
        Smallest tension along the cable [N]: ``H`` when the low point lies inside the span.
    unstretched_length : ndarray
        ``L0`` [m].
    lowest_z : ndarray
        Height of the cable's lowest point relative to the platform attachment [m].
    slope_platform, slope_exit : ndarray
        ``tan(gamma_A) = V_A / H`` and ``tan(gamma_B) = V_B / H`` [-] (infinite for a vertical
        cable).
    dvertical_dchord : ndarray
        ``dV_A / dx`` at fixed geometry [-], ``x`` the chord tension.
    """

    horizontal_tension: np.ndarray
    vertical_platform: np.ndarray
    vertical_exit: np.ndarray
    tension_platform: np.ndarray
    tension_exit: np.ndarray
    tension_lowest: np.ndarray
    unstretched_length: np.ndarray
    lowest_z: np.ndarray
    slope_platform: np.ndarray
    slope_exit: np.ndarray
    dvertical_dchord: np.ndarray


def _validate_geometry(span, rise, weight_per_length, *others):
    """Broadcast the inputs together and check the geometry; returns the arrays."""
    arrays = np.broadcast_arrays(*(np.asarray(a, float) for a in
                                   (span, rise, weight_per_length) + others))
    span, rise, w = arrays[:3]
    if np.any(span < 0) or not np.all(np.isfinite(span)):
        raise ValueError("span must be finite and >= 0 m")
    if not np.all(np.isfinite(rise)):
        raise ValueError("rise must be finite")
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError("weight_per_length must be finite and >= 0 N/m")
    return arrays


def _evaluate(span, rise, w, chord_tension):
    span, rise, w, x = np.broadcast_arrays(span, rise, w, np.asarray(chord_tension, float))
    shape = span.shape
    out = np.empty((11, span.size))
    _kernel_array(np.ascontiguousarray(span).ravel(), np.ascontiguousarray(rise).ravel(),
                  np.ascontiguousarray(w).ravel(), np.ascontiguousarray(x).ravel(), out)
    H, va, vb, ta, tb, tl, L0, zl, dv, _, _ = (o.reshape(shape) for o in out)
    with np.errstate(divide="ignore", invalid="ignore"):
        sa = np.where(H > 0, va / np.where(H > 0, H, 1.0), np.sign(va) * np.inf)
        sb = np.where(H > 0, vb / np.where(H > 0, H, 1.0), np.sign(vb) * np.inf)
    return CableState(H, va, vb, ta, tb, tl, L0, zl, sa, sb, dv)


def catenary(span, rise, weight_per_length, horizontal_tension):
    """Inextensible catenary through both ends for a given horizontal tension.

    Parameters
    ----------
    span : array_like
        Horizontal span ``l`` [m], > 0.
    rise : array_like
        Rise of the exit above the platform end ``h`` [m].
    weight_per_length : array_like
        ``w = rho g`` [N/m], >= 0.
    horizontal_tension : array_like
        ``H`` [N], > 0.

    Returns
    -------
    CableState

    Notes
    -----
    Eq. (1)-(2) of [1]_ in the rearranged form of docs/physics.md §2. Identities:
    ``V_B - V_A = w L0`` and ``T_B - T_A = w h``.

    References
    ----------
    .. [1] P. Liu, Y. Qiu, "Cable tension distributions of a cable-driven parallel robot with
       non-negligible cable mass".
    """
    span, rise, w, H = _validate_geometry(span, rise, weight_per_length, horizontal_tension)
    if np.any(~(H > 0)):
        raise ValueError("horizontal_tension must be > 0 N")
    if np.any(span == 0):
        raise ValueError("span must be > 0 m for a given horizontal tension (a vertical cable "
                         "has H = 0)")
    chord = np.hypot(span, rise)
    return _evaluate(span, rise, w, H * chord / span)


def straight(span, rise, tension):
    """Massless straight cable of the given tension [N] (the ``w -> 0`` limit)."""
    span, rise, w, x = _validate_geometry(span, rise, 0.0, tension)
    return _evaluate(span, rise, w, x)


@numba.njit(cache=True, error_model="numpy")
def _length_to_chord_tension(l, h, w, target, max_iterations):
    """Chord tension whose catenary has unstretched length ``target`` (bisection on log x)."""
    c = math.sqrt(l * l + h * h)
    lo = math.log(1e-12 * (w * c + 1.0))
    hi = math.log(1e12 * (w * c + 1.0))
    for _ in range(max_iterations):
        mid = 0.5 * (lo + hi)
        length = cable_kernel(l, h, w, math.exp(mid)).L0
        if length > target:      # too slack: pull harder
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return math.exp(0.5 * (lo + hi))


@numba.njit(cache=True, error_model="numpy")
def _lengths_to_chord_tension(l, h, w, target, out):
    for i in range(l.shape[0]):
        out[i] = _length_to_chord_tension(l[i], h[i], w[i], target[i], np.int64(200))


def catenary_from_length(span, rise, weight_per_length, unstretched_length):
    """Inextensible catenary of a given unstretched length between two points.

    Parameters
    ----------
    span, rise : array_like
        ``l`` [m] (>= 0) and ``h`` [m].
    weight_per_length : array_like
        ``w`` [N/m], > 0.
    unstretched_length : array_like
        ``L0`` [m], longer than the chord ``sqrt(l**2 + h**2)``.

    Returns
    -------
    CableState
    """
    span, rise, w, L0 = _validate_geometry(span, rise, weight_per_length, unstretched_length)
    if np.any(w <= 0):
        raise ValueError("weight_per_length must be > 0 N/m to solve for a length")
    if np.any(L0 <= np.hypot(span, rise)):
        raise ValueError("unstretched_length must exceed the chord of an inextensible cable")
    x = np.empty(span.size)
    _lengths_to_chord_tension(span.ravel().copy(), rise.ravel().copy(), w.ravel().copy(),
                              L0.ravel().copy(), x)
    return _evaluate(span, rise, w, x.reshape(span.shape))


def cable_state(span, rise, weight_per_length, chord_tension):
    """Cable state for a chord tension ``x = H c / l`` [N] (see the module notes).

    Unlike :func:`catenary`, valid for vertical cables (``span = 0``) too.
    """
    span, rise, w, x = _validate_geometry(span, rise, weight_per_length, chord_tension)
    return _evaluate(span, rise, w, x)
