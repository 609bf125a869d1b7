"""Tension distribution solvers, status codes and result types."""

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
from .tension import (
                     METHODS,
                     MODELS,
                     OBJECTIVES,
                     TensionResult,
                     equilibrium_residual,
                     solve_tensions,
)

__all__ = ["DIVERGED", "INFEASIBLE_BOUNDS", "INFEASIBLE_REACH", "METHODS", "MODELS",
           "NOT_CONVERGED", "OBJECTIVES", "OK", "STATUS_CODES", "STATUS_NAMES", "TensionResult",
           "equilibrium_residual", "solve_tensions", "status_name"]
