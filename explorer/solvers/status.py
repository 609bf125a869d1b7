"""Per-pose status codes of the tension solvers.

Every pose of a batch gets exactly one status. Rows that are not ``OK`` carry NaN tensions.

=============================  ====  ==========================================================
name                           code  meaning
=============================  ====  ==========================================================
``ok``                         0     equilibrium within tolerance, bounds met, KKT point found
``infeasible-reach``           1     no positive cable pulls can hold the platform here
``infeasible-bounds``          2     equilibria exist, none within the bounds: proved
``not-converged``              3     the solver stopped without an answer (no verdict)
``diverged``                   4     the paper's fixed point diverged (``liu-qiu-2015`` only)
``infeasible-clearance``       5     the floor or an obstacle cannot be cleared: proved
``infeasible-interference``    6     two cables of the answer pass closer than cable_gap
=============================  ====  ==========================================================

Every pose also gets a *limit*, why it fails or what binds at its optimum (docs/physics.md §9):
``none`` (0), ``reach`` (1), ``min_tension`` (2), ``max_tension`` (3), ``clearance`` (4),
``cable_gap`` (5), with the 1-based cable it belongs to (0 when no single cable; for
``cable_gap`` the lower-numbered cable of the pair).
"""

OK = 0
INFEASIBLE_REACH = 1
INFEASIBLE_BOUNDS = 2
NOT_CONVERGED = 3
DIVERGED = 4
INFEASIBLE_CLEARANCE = 5
INFEASIBLE_INTERFERENCE = 6

STATUS_NAMES = ("ok", "infeasible-reach", "infeasible-bounds", "not-converged", "diverged",
                "infeasible-clearance", "infeasible-interference")
STATUS_CODES = {name: code for code, name in enumerate(STATUS_NAMES)}


LIMIT_NONE = 0
LIMIT_REACH = 1
LIMIT_MIN_TENSION = 2
LIMIT_MAX_TENSION = 3
LIMIT_CLEARANCE = 4
LIMIT_CABLE_GAP = 5

LIMIT_NAMES = ("none", "reach", "min_tension", "max_tension", "clearance", "cable_gap")
LIMIT_DESCRIPTIONS = {
    "none": "no bound binds (ok), or no verdict (not-converged)",
    "reach": "no positive cable pulls hold the platform here",
    "min_tension": "a cable's lower tension bound",
    "max_tension": "a cable's upper tension bound",
    "clearance": "a cable's clearance from the floor or an obstacle",
    "cable_gap": "two cables closer than environment.cable_gap",
}


def status_name(code: int) -> str:
    """Return the documented name of a status code."""
    return STATUS_NAMES[int(code)]
