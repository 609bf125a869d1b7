"""The robot (frame exits, platform, cables) and its environment, as validated dataclasses."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ANGLES", "ROTATION", "Environment", "Obstacle", "Robot", "STANDARD_GRAVITY",
           "pose_columns"]

STANDARD_GRAVITY = 9.80665  # m/s^2
# a rigid platform's orientation columns [rad], and their meaning
ANGLES = ("roll", "pitch", "yaw")
ROTATION = "R = Rz(yaw) Ry(pitch) Rx(roll)"


def pose_columns(names, orientation: bool) -> tuple[list, list, list]:
    """Which columns of a pose table with columns ``names`` give the poses.

    ``x, y, z`` [m], then, with ``orientation`` (a rigid platform), ``roll, pitch, yaw``
    [rad] when the table has all three (none: a level platform); other columns are ignored.
    Returns ``(columns, missing, partial)``: the columns to read, the position columns the
    table lacks, and the angle columns it has when it has some but not all three (the
    caller refuses the table unless both are empty, in its own words).
    """
    names = [str(c) for c in names]
    missing = [c for c in ("x", "y", "z") if c not in names]
    angles = [c for c in ANGLES if c in names] if orientation else []
    partial = angles if len(angles) < len(ANGLES) else []
    return ["x", "y", "z", *(angles if not partial else [])], missing, partial


def _plain(value) -> str:
    """Spell a value for an error message: ``0.2``, ``[0.2, 0.3]``, never ``array([...])``."""
    try:
        return repr(np.asarray(value).tolist())
    except (TypeError, ValueError):
        return repr(value)


def _positive(name, value, unit):
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be > 0 {unit}, got {_plain(value)}")
    return v


def _finite(name, value, unit, *, non_negative=False):
    """Return ``value`` as a float; refuse a non-number, a non-finite or (maybe) a negative one."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a finite number [{unit}], got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number [{unit}], got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number [{unit}], got {value!r}")
    if non_negative and v < 0:
        raise ValueError(f"{name} must be >= 0 {unit}, got {value!r}")
    return v


@dataclass(frozen=True)
class Obstacle:
    """An axis-aligned box the cables must keep clear of.

    Attributes
    ----------
    name : str
        Non-empty; unique within an :class:`Environment`.
    minimum, maximum : ndarray, shape (3,)
        Opposite corners ``[x, y, z]`` [m], ``minimum <= maximum`` in every axis (a flat box,
        equal in one axis, is allowed).

    Notes
    -----
    Equal obstacles (same name and corners) compare and hash equal, so that an
    :class:`Environment` does too.
    """

    name: str
    minimum: np.ndarray
    maximum: np.ndarray

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"obstacle name must be a non-empty string, got {self.name!r}")
        where = f"obstacle {self.name!r}"
        corners = []
        for key, value in (("min", self.minimum), ("max", self.maximum)):
            try:
                a = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"{where}: {key} must be [x, y, z] in m, got "
                                 f"{_plain(value)}") from None
            if a.shape != (3,) or not np.all(np.isfinite(a)):
                raise ValueError(f"{where}: {key} must be [x, y, z] in m (finite), got "
                                 f"{_plain(value)}")
            a.setflags(write=False)
            corners.append(a)
        if np.any(corners[0] > corners[1]):
            raise ValueError(f"{where}: min must be <= max in every axis, got min "
                             f"{_plain(corners[0])}, max {_plain(corners[1])}")
        object.__setattr__(self, "minimum", corners[0])
        object.__setattr__(self, "maximum", corners[1])

    def _key(self):
        return self.name, tuple(self.minimum.tolist()), tuple(self.maximum.tolist())

    def __eq__(self, other):
        if not isinstance(other, Obstacle):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self):
        return hash(self._key())


@dataclass(frozen=True)
class Environment:
    """What a cable must keep clear of: the floor and obstacles (robot file ``environment``).

    Attributes
    ----------
    floor : float
        Height of the ground [m] (world z).
    clearance : float
        Smallest allowed distance from a cable to the floor and to every obstacle [m], >= 0.
    attachment_radius : float or None
        The part of a cable within this distance of either of its ends (its platform
        attachment, its exit) is exempt from the clearance [m], >= 0; None: the clearance
        (see :attr:`radius`), which then follows a gridded clearance.
    obstacles : tuple of Obstacle
        Axis-aligned boxes, uniquely named; empty by default.
    cable_gap : float or None
        Smallest allowed distance between any two cables' curves at a pose [m], >= 0; None
        (the default): not checked.
    """

    floor: float
    clearance: float
    attachment_radius: float | None = None
    obstacles: tuple = ()
    cable_gap: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "floor", _finite("environment.floor", self.floor, "m"))
        object.__setattr__(self, "clearance", _finite("environment.clearance", self.clearance,
                                                      "m", non_negative=True))
        if self.attachment_radius is not None:
            object.__setattr__(self, "attachment_radius",
                               _finite("environment.attachment_radius",
                                       self.attachment_radius, "m", non_negative=True))
        if self.cable_gap is not None:
            object.__setattr__(self, "cable_gap", _finite("environment.cable_gap",
                                                          self.cable_gap, "m",
                                                          non_negative=True))
        if isinstance(self.obstacles, (str, bytes, dict, Obstacle)):
            raise ValueError("environment.obstacles must be a sequence of Obstacle, got "
                             f"{type(self.obstacles).__name__}")
        try:
            obstacles = tuple(self.obstacles)
        except TypeError:
            raise ValueError("environment.obstacles must be a sequence of Obstacle, got "
                             f"{type(self.obstacles).__name__}") from None
        seen = {}
        for i, ob in enumerate(obstacles):
            if not isinstance(ob, Obstacle):
                raise ValueError(f"environment.obstacles[{i}] must be an Obstacle, got "
                                 f"{type(ob).__name__}")
            if ob.name in seen:
                raise ValueError(f"environment.obstacles[{i}] ({ob.name!r}): name is used "
                                 f"twice (also environment.obstacles[{seen[ob.name]}])")
            seen[ob.name] = i
        object.__setattr__(self, "obstacles", obstacles)

    @property
    def radius(self) -> float:
        """The exempt distance from either end of a cable [m].

        ``attachment_radius``, or the clearance when that was not given.
        """
        return self.clearance if self.attachment_radius is None else self.attachment_radius

    @property
    def boxes(self) -> np.ndarray:
        """The obstacles as boxes, (K, 6) [m], read-only.

        Each row ``[min_x, min_y, min_z, max_x, max_y, max_z]``; shape (0, 6) when there are
        none.
        """
        out = np.zeros((len(self.obstacles), 6))
        for k, ob in enumerate(self.obstacles):
            out[k, :3] = ob.minimum
            out[k, 3:] = ob.maximum
        out.setflags(write=False)
        return out

    @property
    def down_reaching(self) -> np.ndarray:
        """(K,) bool: the obstacle reaches down to the floor (``min_z <= floor``).

        A cable cannot pass beneath such an obstacle.
        """
        return self.boxes[:, 2] <= self.floor

    @property
    def names(self) -> tuple:
        """The obstacles' names, in order."""
        return tuple(ob.name for ob in self.obstacles)


@dataclass(frozen=True)
class Robot:
    """A cable robot: frame exits, cables and a point-mass or rigid platform.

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
        Constant force on the platform in addition to gravity [N], world frame.
    external_moment : ndarray, shape (3,)
        Constant moment on the platform about its reference point [N m], world frame; zero
        for a point mass.
    attachments : ndarray, shape (m, 3), or None
        Body-frame attachment point of each cable [m] (a rigid platform, 6 DOF); None for a
        point mass (3 DOF).
    centre_of_mass : ndarray, shape (3,)
        Body-frame centre of mass [m] (rigid platform; zero for a point mass).
    inertia : ndarray, shape (3, 3), or None
        Inertia tensor of a rigid platform about its centre of mass, body frame [kg m^2]
        (symmetric positive definite; off-diagonal entries ``I_xy = -∫ x y dm``); None: not
        given (a point mass, or a rigid platform that is never turned along a trajectory).
    cable_stiffness : ndarray, shape (m,)
        Axial stiffness EA of each cable [N]; ``inf`` for inextensible cables.
    name : str
    environment : Environment or None
        The floor and obstacles the cables must keep clear of (robot file ``environment``);
        None: none given.
    """

    exit_points: np.ndarray
    platform_mass: float
    cable_density: np.ndarray
    min_tension: np.ndarray
    max_tension: np.ndarray
    gravity: float = STANDARD_GRAVITY
    external_force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    external_moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    attachments: np.ndarray | None = None
    centre_of_mass: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray | None = None
    cable_stiffness: np.ndarray = field(default_factory=lambda: np.array(np.inf))
    name: str = "robot"
    environment: Environment | None = None

    def __post_init__(self):
        if self.environment is not None and not isinstance(self.environment, Environment):
            raise ValueError("environment must be an Environment or None, got "
                             f"{type(self.environment).__name__}")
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
                raise ValueError(f"{name} must be finite, got {_plain(value)}")
            return a

        density = per_cable("cable.density", self.cable_density)
        if np.any(density <= 0):
            raise ValueError(f"cable.density must be > 0 kg/m, got {_plain(self.cable_density)}")
        tmin = per_cable("cable.min_tension", self.min_tension)
        tmax = per_cable("cable.max_tension", self.max_tension)
        if np.any(tmin < 0):
            raise ValueError(f"cable.min_tension must be >= 0 N, got {_plain(self.min_tension)}")
        if np.any(tmax <= tmin):
            raise ValueError("cable.max_tension must be above cable.min_tension, got "
                             f"{_plain(self.max_tension)} <= {_plain(self.min_tension)}")
        force = np.array(np.broadcast_to(np.asarray(self.external_force, float), (3,)))
        moment = np.array(np.broadcast_to(np.asarray(self.external_moment, float), (3,)))
        com = np.array(np.broadcast_to(np.asarray(self.centre_of_mass, float), (3,)))
        if not (np.all(np.isfinite(force)) and np.all(np.isfinite(moment))):
            raise ValueError("platform.wrench must be finite")
        if not np.all(np.isfinite(com)):
            raise ValueError("platform.centre_of_mass must be finite")
        stiffness = np.array(np.broadcast_to(np.asarray(self.cable_stiffness, float), (m,)))
        if np.any(np.isnan(stiffness)) or np.any(stiffness <= 0):
            raise ValueError(f"cable.stiffness must be > 0 N, got {_plain(self.cable_stiffness)}")
        attach = None
        if self.attachments is not None:
            attach = np.array(self.attachments, dtype=float)
            if attach.shape != (m, 3) or not np.all(np.isfinite(attach)):
                raise ValueError(f"platform.attachments must hold one finite [x, y, z] per "
                                 f"exit ({m}), got shape {attach.shape}")
            if m < 6:
                raise ValueError(f"a rigid platform (platform.attachments) needs at least 6 "
                                 f"cables, got {m}")
        else:
            if np.any(moment != 0):
                raise ValueError("platform.wrench has a moment, but a point-mass platform "
                                 "cannot take one (give platform.attachments)")
            if np.any(com != 0):
                raise ValueError("platform.centre_of_mass needs platform.attachments")
            if self.inertia is not None:
                raise ValueError("platform.inertia needs platform.attachments (a point mass "
                                 "has no rotational inertia)")
        inertia = None
        if self.inertia is not None:
            inertia = np.array(self.inertia, dtype=float)
            if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
                raise ValueError(f"platform.inertia must be a finite 3 x 3 tensor, got shape "
                                 f"{inertia.shape}")
            if not np.allclose(inertia, inertia.T, rtol=0.0,
                               atol=1e-12 * np.max(np.abs(inertia))):
                raise ValueError("platform.inertia must be symmetric")
            if np.min(np.linalg.eigvalsh(inertia)) <= 0:
                raise ValueError("platform.inertia must be positive definite (its smallest "
                                 f"principal moment is {np.min(np.linalg.eigvalsh(inertia)):g} "
                                 "kg m^2)")
        if self.environment is not None:
            low = np.flatnonzero(exits[:, 2] <= self.environment.floor)
            if low.size:
                i = int(low[0])
                raise ValueError(f"exits[{i}] is at z = {exits[i, 2]:g} m, not above "
                                 f"environment.floor ({self.environment.floor:g} m): its "
                                 "cable would leave its pulley in the ground")
        object.__setattr__(self, "exit_points", exits)
        object.__setattr__(self, "platform_mass",
                           _positive("platform.mass", self.platform_mass, "kg"))
        object.__setattr__(self, "gravity", _positive("gravity", self.gravity, "m/s^2"))
        object.__setattr__(self, "cable_density", density)
        object.__setattr__(self, "min_tension", tmin)
        object.__setattr__(self, "max_tension", tmax)
        object.__setattr__(self, "external_force", force)
        object.__setattr__(self, "external_moment", moment)
        object.__setattr__(self, "centre_of_mass", com)
        object.__setattr__(self, "cable_stiffness", stiffness)
        object.__setattr__(self, "attachments", attach)
        object.__setattr__(self, "inertia", inertia)
        for a in (exits, density, tmin, tmax, force, moment, com, stiffness, attach, inertia):
            if a is not None:
                a.setflags(write=False)

    @property
    def rigid(self) -> bool:
        """True for a rigid (6-DOF) platform, False for a point mass."""
        return self.attachments is not None

    @property
    def dof(self) -> int:
        """Degrees of freedom n of the platform: 3 or 6."""
        return 6 if self.rigid else 3

    @property
    def elastic(self) -> bool:
        """True when some cable has a finite stiffness."""
        return bool(np.any(np.isfinite(self.cable_stiffness)))

    @property
    def external_wrench(self) -> np.ndarray:
        """``[Fx, Fy, Fz, Mx, My, Mz]`` [N, N m]: the external wrench besides gravity."""
        return np.concatenate([self.external_force, self.external_moment])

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
        """``W = (0, 0, m g) - F_ext`` [N]: what the cables must supply (docs/physics.md §4)."""
        return np.array([0.0, 0.0, self.platform_mass * self.gravity]) - self.external_force
