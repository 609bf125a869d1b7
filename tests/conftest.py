"""Shared fixtures: the paper's camera robot and small random robots."""

import os
from pathlib import Path

import numpy as np
import pytest

from explorer import _numba_cache, load_robot
from explorer.physics import Robot
from explorer.solvers import precompile

# The tests' own kernels (tests/point_mass_kernel.py, ...) compile explorer's kernels into
# theirs: cache them with explorer's, in the folder of its source (explorer/_numba_cache.py).
_numba_cache.configure()
# No helper compiles at a test process's first compile (explorer.solvers.precompile): two
# test processes already keep both cores busy; tests/test_precompile.py starts its own.
os.environ[precompile.HELPER_ENV] = "0"

ROOT = Path(__file__).resolve().parents[1]
# The paper's robot as published, without the ground that configs/liu_qiu_2015_camera_robot.yaml
# adds under it (tests/test_sanity.py checks that the two files agree on everything else).
CAMERA_ROBOT = ROOT / "tests" / "data" / "liu_qiu_2015_camera_robot.yaml"
CONFIG_CAMERA_ROBOT = ROOT / "configs" / "liu_qiu_2015_camera_robot.yaml"
PAPER_PATH = ROOT / "configs" / "liu_qiu_2015_path.csv"


@pytest.fixture(scope="session")
def camera_robot() -> Robot:
    """The paper's robot as published (docs/physics.md §7; Table 1 of Liu & Qiu), no ground."""
    return load_robot(CAMERA_ROBOT)


@pytest.fixture(scope="session")
def paper_path() -> np.ndarray:
    """The paper's sloping path (25, 25, 5) -> (65, 53, 18) m, 101 samples."""
    return np.loadtxt(PAPER_PATH, delimiter=",", skiprows=1)[:, 1:4]


def random_robot(rng, m=4, mass=None, density=None, tmin=None, tmax=None) -> Robot:
    """A random frame: m exits on a jittered ring 20-80 m wide, 10-30 m high."""
    angles = np.sort(rng.uniform(0, 2 * np.pi, m)) + np.linspace(0, 0.3, m)
    radius = rng.uniform(10, 40, m)
    exits = np.column_stack([50 + radius * np.cos(angles), 50 + radius * np.sin(angles),
                             rng.uniform(10, 30, m)])
    return Robot(exit_points=exits,
                 platform_mass=mass if mass is not None else rng.uniform(5, 80),
                 cable_density=density if density is not None else rng.uniform(0.05, 1.0),
                 min_tension=tmin if tmin is not None else rng.uniform(1, 50),
                 max_tension=tmax if tmax is not None else rng.uniform(800, 5000),
                 gravity=9.81)
