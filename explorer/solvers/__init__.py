"""Tension distribution solvers, status codes and result types."""

from ..physics.geometry import equilibrium_residual
from .result import PER_CABLE, TensionResult
from .status import (
    DIVERGED,
    INFEASIBLE_BOUNDS,
    INFEASIBLE_REACH,
    NOT_CONVERGED,
    OK,
    STATUS_CODES,
    STATUS_NAMES,
    status_name,
)
from .tension import METHODS, MODELS, OBJECTIVES, solve_tensions

__all__ = ["DIVERGED", "INFEASIBLE_BOUNDS", "INFEASIBLE_REACH", "METHODS", "MODELS",
           "NOT_CONVERGED", "OBJECTIVES", "OK", "PER_CABLE", "STATUS_CODES", "STATUS_NAMES",
           "TensionResult", "equilibrium_residual", "solve_tensions", "status_name"]
