"""The robot: frame exits, platform and cables, as a validated frozen dataclass."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Robot", "STANDARD_GRAVITY"]

STANDARD_GRAVITY = 9.80665  # m/s^2


def _positive(name, value, unit):
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be > 0 {unit}, got {value!r}")
    return v


@dataclass(frozen=True)
class Robot:
    """A cable robot with a point-mass platform.

    Attributes
    ----------
    exit_points : ndarray, shape (m, 3)
        Where each cable leaves its pulley [m].
    platform_mass : float
        [kg], > 0.
    cable_density : ndarray, shape (m,)
        Linear mass of each cable [kg/m], > 0.
    min_tension, max_tension : ndarray, shape (m,)
        Bounds on the tension along each cable [N], ``0 <= min < max``.
    gravity : float
        [m/s^2], > 0.
    external_force : ndarray, shape (3,)
        Constant force on the platform in addition to gravity [N].
    name : str
    """

    exit_points: np.ndarray
    platform_mass: float
    cable_density: np.ndarray
    min_tension: np.ndarray
    max_tension: np.ndarray
    gravity: float = STANDARD_GRAVITY
    external_force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = "robot"

    def __post_init__(self):
        exits = np.array(self.exit_points, dtype=float)
        if exits.ndim != 2 or exits.shape[1] != 3:
            raise ValueError(f"exits must be a list of [x, y, z] points, got shape {exits.shape}")
        if exits.shape[0] < 3:
            raise ValueError(f"exits must hold at least 3 points, got {exits.shape[0]}")
        if not np.all(np.isfinite(exits)):
            raise ValueError("exits must be finite numbers")
        m = exits.shape[0]

        def per_cable(name, value):
            a = np.array(np.broadcast_to(np.asarray(value, dtype=float), (m,)))
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name} must be finite, got {value!r}")
            return a

        density = per_cable("cable.density", self.cable_density)
        if np.any(density <= 0):
            raise ValueError(f"cable.density must be > 0 kg/m, got {self.cable_density!r}")
        tmin = per_cable("cable.min_tension", self.min_tension)
        tmax = per_cable("cable.max_tension", self.max_tension)
        if np.any(tmin < 0):
            raise ValueError(f"cable.min_tension must be >= 0 N, got {self.min_tension!r}")
        if np.any(tmax <= tmin):
            raise ValueError("cable.max_tension must be above cable.min_tension, got "
                             f"{self.max_tension!r} <= {self.min_tension!r}")
        force = np.array(np.broadcast_to(np.asarray(self.external_force, float), (3,)))
        if not np.all(np.isfinite(force)):
            raise ValueError("external force must be finite")
        object.__setattr__(self, "exit_points", exits)
        object.__setattr__(self, "platform_mass",
                           _positive("platform.mass", self.platform_mass, "kg"))
        object.__setattr__(self, "gravity", _positive("gravity", self.gravity, "m/s^2"))
        object.__setattr__(self, "cable_density", density)
        object.__setattr__(self, "min_tension", tmin)
        object.__setattr__(self, "max_tension", tmax)
        object.__setattr__(self, "external_force", force)
        for a in (exits, density, tmin, tmax, force):
            a.setflags(write=False)

    @property
    def n_cables(self) -> int:
        """Number of cables m."""
        return self.exit_points.shape[0]

    @property
    def weight_per_length(self) -> np.ndarray:
        """``w = rho g`` of each cable [N/m]."""
        return self.cable_density * self.gravity

    @property
    def wrench(self) -> np.ndarray:
        """``W = (0, 0, m g) - F_ext`` [N]: what the cables must supply (PHYSICS.md section 2)."""
        return np.array([0.0, 0.0, self.platform_mass * self.gravity]) - self.external_force
