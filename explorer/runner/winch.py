"""Winch arithmetic: drum and motor motion, four-quadrant motor torque, drum winding.

Pure numpy functions of the winch notes in docs/physics.md §8 (the sizing section). Arrays
broadcast; along a trajectory they are (samples, n_cables).

Signs: the drum's speed is positive when it reels the cable in, ω_d = −(dL/dt) / r, with L
the unstretched length and r the drum radius to the rope axis; α_d = −(d²L/dt²) / r. The
motor turns i times faster, ω_m = i ω_d, α_m = i α_d (i the gear ratio). The load torque on
the motor shaft, positive in the reeling-in sense, is

    τ = T r / i + (J_motor + J_drum / i²) α_m

with T the tension at the exit (the winch side) and J_drum the drum's inertia with its
rope's (:func:`rope_inertia`). The motor *motors* where τ ω_m > 0 (it
reels in under tension, or accelerates the payout) and supplies τ / η; it *generates* where
τ ω_m < 0 (it pays out under tension: it brakes) and then sees only τ η, the drive's losses
helping it hold. Where ω_m = 0 (holding) the motor is taken to supply τ / η: the larger of
the two, a conservative choice. Its signed power is P = τ_motor ω_m (negative: regenerated).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..storage.trajectories import cable_rates

__all__ = ["WINDING_PITCH", "DrumWinding", "WinchSeries", "drum_winding", "motor_torque",
           "series_figures", "rope_inertia", "winch_from_rates", "winch_series"]

# winding pitch / rope diameter of a grooved drum (one turn per 1.1 d along the drum)
WINDING_PITCH = 1.1


def motor_torque(load, motor_speed, efficiency):
    """Torque the motor supplies in each quadrant [N m].

    Parameters
    ----------
    load : array_like
        Load torque on the motor shaft τ [N m], positive in the reeling-in sense.
    motor_speed : array_like
        Motor speed ω_m [rad/s], positive when reeling in.
    efficiency : float
        Drive efficiency η, in (0, 1].

    Returns
    -------
    numpy.ndarray
        τ / η where τ ω_m ≥ 0 (motoring, and holding at ω_m = 0), τ η where τ ω_m < 0
        (generating); NaN where either input is NaN.
    """
    load = np.asarray(load, float)
    motor_speed = np.asarray(motor_speed, float)
    torque = np.where(load * motor_speed < 0, load * efficiency, load / efficiency)
    return np.where(np.isnan(motor_speed), np.nan, torque)


@dataclass(frozen=True)
class WinchSeries:
    """One trajectory's winch quantities per sample and cable, each (samples, n_cables).

    ``speed`` dL/dt [m/s] and ``acceleration`` d²L/dt² [m/s²] of the unstretched length;
    ``tension_exit`` T [N]; ``drum_torque`` T r [N m]; ``load_torque`` τ on the motor shaft
    [N m]; ``motor_torque`` the torque the motor supplies (signed, four-quadrant) [N m];
    ``motor_speed`` ω_m [rad/s] (positive reeling in); ``power`` τ_motor ω_m [W] (negative
    where the motor generates).
    """

    speed: np.ndarray
    acceleration: np.ndarray
    tension_exit: np.ndarray
    drum_torque: np.ndarray
    load_torque: np.ndarray
    motor_torque: np.ndarray
    motor_speed: np.ndarray
    power: np.ndarray


def winch_from_rates(speed, acceleration, tension_exit, *, drum_radius, gear_ratio,
                     efficiency, motor_inertia=0.0, drum_inertia=0.0) -> WinchSeries:
    """Drum and motor from the cables' rates (see the module notes for the signs).

    Parameters
    ----------
    speed : array_like
        dL/dt of the unstretched lengths (samples, n_cables) [m/s]; negative reeling in.
    acceleration : array_like
        d²L/dt² (samples, n_cables) [m/s²].
    tension_exit : array_like
        Tensions at the exit (winch) end (samples, n_cables) [N].
    drum_radius : float
        Drum radius to the rope axis r [m].
    gear_ratio : float
        Motor speed / drum speed i.
    efficiency : float
        Drive efficiency η.
    motor_inertia : float
        Rotor inertia [kg m²].
    drum_inertia : float or array_like
        Drum inertia [kg m²], with its rope's (:func:`rope_inertia`); an array is one per
        cable.
    """
    r, i = drum_radius, gear_ratio
    speed = np.asarray(speed, float)
    acceleration = np.asarray(acceleration, float)
    tension = np.asarray(tension_exit, float)
    omega_m = -i * speed / r                 # i ω_d, ω_d = −(dL/dt) / r
    alpha_m = -i * acceleration / r          # i α_d, α_d = −(d²L/dt²) / r
    load = tension * r / i + (motor_inertia + drum_inertia / i**2) * alpha_m
    torque = motor_torque(load, omega_m, efficiency)
    return WinchSeries(speed=speed, acceleration=acceleration, tension_exit=tension,
                       drum_torque=tension * r, load_torque=load, motor_torque=torque,
                       motor_speed=omega_m, power=torque * omega_m)


def rope_inertia(longest, density, drum_radius, dead_wraps):
    """Inertia of a winch's rope about its drum's axis [kg m²], per cable.

    A drum keeps ``dead_wraps`` turns at its cable's ``longest`` unstretched length L_max
    [m] (:func:`drum_winding`), so its rope is 2π r n_dead + L_max long: the part wound on
    the drum turns with it at radius r [m], and the part paid out runs along its curve at
    the drum's surface speed r ω_d (the cable is inextensible on this scale), so both count
    as a ring of ``density`` [kg/m] at r, together ρ (2π r n_dead + L_max) r², whatever the
    cable's length. The paid-out part's motion across its curve, with the platform, is not
    counted; upper layers, which sit farther out, are counted at r. ``longest`` may be an
    array (one per cable).
    """
    r = float(drum_radius)
    return density * (2 * np.pi * r * dead_wraps + np.asarray(longest, float)) * r**2


def winch_series(t, length, tension_exit, **winch) -> WinchSeries:
    """Drum and motor along one trajectory: :func:`winch_from_rates` of its lengths.

    ``t`` (samples,) [s] and the unstretched lengths (samples, n_cables) [m] give the rates
    through :func:`explorer.storage.trajectories.cable_rates`; ``winch`` holds the keyword
    parameters of :func:`winch_from_rates`.
    """
    speed, acceleration = cable_rates(np.asarray(t, float), np.asarray(length, float))
    return winch_from_rates(speed, acceleration, tension_exit, **winch)


def _peak(values, mask=None):
    """Largest of ``values`` where ``mask`` and finite; 0 over an empty set."""
    values = np.asarray(values, float)
    keep = np.isfinite(values) if mask is None else (mask & np.isfinite(values))
    return float(np.max(values[keep])) if np.any(keep) else 0.0


def series_figures(parts) -> dict:
    """Compute the sizing's trajectory figures over one or more trajectories.

    Parameters
    ----------
    parts : sequence of (t, WinchSeries)
        Sample times (samples,) [s] and the winch series of each trajectory.

    Returns
    -------
    dict
        ``motor_torque``: peak |τ_motor| over every sample [N m]; ``motor_torque_motoring``
        and ``motor_torque_braking``: the peaks of |τ_motor| over the samples where P ≥ 0
        (motoring or holding) and where P < 0 (generating) [N m], 0 when there are none;
        ``motor_torque_rms``: per cable sqrt(Σ ∫ τ_motor² dt / Σ ∫ dt) over the trajectories
        (trapezoid in t), the largest over cables [N m]; ``motor_speed``: peak |ω_m|
        [rad/s] and ``motor_speed_rpm``; ``power``: peak P > 0 (motoring) [W];
        ``power_regenerative``: peak −P where P < 0, a positive magnitude [W];
        ``energy_motoring`` Σ ∫ max(P, 0) dt and ``energy_regenerated`` Σ ∫ max(−P, 0) dt,
        a positive magnitude [J], both summed over the trajectories and over the cables.
        NaN everywhere when ``parts`` is empty.
    """
    names = ("motor_torque", "motor_torque_motoring", "motor_torque_braking",
             "motor_torque_rms", "motor_speed", "motor_speed_rpm", "power",
             "power_regenerative", "energy_motoring", "energy_regenerated")
    if not parts:
        return dict.fromkeys(names, np.nan)
    tau = np.concatenate([s.motor_torque for _, s in parts])
    power = np.concatenate([s.power for _, s in parts])
    speed = np.concatenate([s.motor_speed for _, s in parts])
    squared = sum(np.trapezoid(s.motor_torque**2, t, axis=0) for t, s in parts)
    duration = sum(float(t[-1] - t[0]) for t, _ in parts)
    rms = np.sqrt(squared / duration)
    motor_speed = _peak(np.abs(speed))
    return {"motor_torque": _peak(np.abs(tau)),
            "motor_torque_motoring": _peak(np.abs(tau), power >= 0),
            "motor_torque_braking": _peak(np.abs(tau), power < 0),
            "motor_torque_rms": float(np.nanmax(rms)) if np.any(np.isfinite(rms)) else np.nan,
            "motor_speed": motor_speed, "motor_speed_rpm": motor_speed * 60 / (2 * np.pi),
            "power": _peak(power, power > 0), "power_regenerative": _peak(-power, power < 0),
            "energy_motoring": float(sum(np.sum(np.trapezoid(np.maximum(s.power, 0), t,
                                                             axis=0)) for t, s in parts)),
            "energy_regenerated": float(sum(np.sum(np.trapezoid(np.maximum(-s.power, 0), t,
                                                                axis=0))
                                            for t, s in parts))}


@dataclass(frozen=True)
class DrumWinding:
    """How a stroke winds onto a drum (see :func:`drum_winding`)."""

    turns: float              # turns needed
    length_required: float    # m, single layer
    layers: int | None        # None without a drum length
    layers_ok: bool | None    # None without a drum length


def drum_winding(stroke, drum_radius, dead_wraps, rope_diameter, drum_length=None,
                 max_layers=1) -> DrumWinding:
    """Count the turns, single-layer length and layers of a drum that stores ``stroke``.

    Parameters
    ----------
    stroke : float
        Working stroke: the longest minus the shortest unstretched length of the cable [m].
    drum_radius : float
        Drum radius to the rope axis r [m].
    dead_wraps : float
        Turns that stay on the drum.
    rope_diameter : float
        Rope diameter d [m]; NaN gives NaN lengths and no layers.
    drum_length : float or None
        Usable drum length [m]; None: the layers are not counted.
    max_layers : int
        Most layers allowed.

    Notes
    -----
    turns = stroke / (2π r) + dead_wraps; one layer holds drum_length / (1.1 d) turns
    (:data:`WINDING_PITCH`), so the single-layer length is turns × 1.1 d and the layers
    needed are ceil(turns / (drum_length / (1.1 d))). The radius of the upper layers is
    taken as r (the turns are counted at the first layer's radius, which overstates them).
    """
    turns = float(stroke) / (2 * np.pi * drum_radius) + dead_wraps
    pitch = WINDING_PITCH * rope_diameter
    layers = ok = None
    if drum_length is not None and np.isfinite(pitch):
        layers = int(np.ceil(turns / (drum_length / pitch)))
        ok = layers <= max_layers
    return DrumWinding(turns=turns, length_required=turns * pitch, layers=layers,
                       layers_ok=ok)
