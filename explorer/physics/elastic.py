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
from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["ElasticState", "elastic_catenary"]


@numba.njit(cache=True, error_model="numpy")
def _residual(u, va, l, h, w, L0, EA):
    """Irvine's two equations minus the geometry, and their Jacobian in (log H, V_A)."""
    H = math.exp(u)
    vb = va + w * L0
    a = va / H
    b = vb / H
    ra = math.sqrt(1.0 + a * a)
    rb = math.sqrt(1.0 + b * b)
    f1 = H * L0 / EA + (H / w) * (math.asinh(b) - math.asinh(a)) - l
    f2 = (va * L0 + 0.5 * w * L0 * L0) / EA + (H / w) * (rb - ra) - h
    dl_dh = L0 / EA + (math.asinh(b) - math.asinh(a) - b / rb + a / ra) / w
    dl_dva = (1.0 / rb - 1.0 / ra) / w
    dh_dh = (1.0 / rb - 1.0 / ra) / w
    dh_dva = L0 / EA + (b / rb - a / ra) / w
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
        H[i], va[i], ok[i] = _solve_one(l[i], h[i], w[i], L0[i], EA[i], 100)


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
