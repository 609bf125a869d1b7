"""Execute studies: deterministic chunks on dask, resumable, with progress.

:mod:`.plan` says what the work is and what is left, :mod:`.tasks` what runs on a worker,
:mod:`.driver` runs the loop on the cluster of :mod:`.cluster`, :mod:`.manifest` records it
and :mod:`.outputs` writes what follows the loop; :mod:`.sizing` sizes cables and motors by
re-solving; :mod:`.faults` holds the tests' fault-injection hooks.
"""

from .driver import RunSummary, run_study
from .plan import plan_chunks
from .tasks import solve_chunk

__all__ = ["RunSummary", "plan_chunks", "run_study", "solve_chunk"]
