"""Per-pose status codes of the tension solvers.

Every pose of a batch gets exactly one status. Rows that are not ``OK`` carry NaN tensions.

=====================  =====  =====================================================================
name                   code   meaning
=====================  =====  =====================================================================
``ok``                 0      equilibrium within tolerance, every bound satisfied, KKT point found
``infeasible-reach``   1      no positive cable pulls can hold the platform at this pose
``infeasible-bounds``  2      equilibria exist, but none keeps every cable within its bounds
``not-converged``      3      the solver stopped without an answer (no verdict is made)
``diverged``           4      the paper's fixed-point iteration diverged (``liu-qiu-2015`` only)
=====================  =====  =====================================================================
"""

OK = 0
INFEASIBLE_REACH = 1
INFEASIBLE_BOUNDS = 2
NOT_CONVERGED = 3
DIVERGED = 4

STATUS_NAMES = ("ok", "infeasible-reach", "infeasible-bounds", "not-converged", "diverged")
STATUS_CODES = {name: code for code, name in enumerate(STATUS_NAMES)}


def status_name(code: int) -> str:
    """Return the documented name of a status code."""
    return STATUS_NAMES[int(code)]
