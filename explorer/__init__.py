"""explorer: worst-case cable tensions of large cable-driven parallel robots with sag.

The public API, listed once here.
"""

from .errors import ExplorerWarning, InputError
from .physics import Robot, cable_state, catenary, catenary_from_length, straight
from .solvers import STATUS_NAMES, TensionResult, equilibrium_residual, solve_tensions
from .study import load_robot, read_poses

__all__ = ["ExplorerWarning", "InputError", "Robot", "STATUS_NAMES", "TensionResult",
           "cable_state", "catenary", "catenary_from_length", "equilibrium_residual",
           "load_robot", "read_poses", "solve_tensions", "straight"]
