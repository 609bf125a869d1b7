"""Execute studies: deterministic chunks on dask, resumable, with progress."""

from .run import RunSummary, plan_chunks, run_study, solve_chunk

__all__ = ["RunSummary", "plan_chunks", "run_study", "solve_chunk"]
