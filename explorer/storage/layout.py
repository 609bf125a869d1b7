"""The layout of a study's output folder and the one format version, defined once.

A study's folder ``DIR`` (default ``reports/<name>/``) holds::

    DIR/manifest.json              what ran: hashes, versions, chunks done and failed, counts
    DIR/study.json                 the resolved study, as the report reads it
    DIR/results/part-000000.parquet ...   one file per workspace chunk
    DIR/summaries/part-000000.parquet ... the same chunks' summaries (``store: summary``)
    DIR/designs.parquet, designs.csv     one row per design point x model (summaries)
    DIR/trajectories/part-t000-d000000.parquet ...   one file per trajectory x design
    DIR/trajectories.parquet       the trajectory parts joined
    DIR/trajectories.mcap          the same rows for Foxglove
    DIR/sizing.parquet, sizing.csv one row per design point x model
    DIR/sizing_per_trajectory.csv  the sizing's figures per design x model x trajectory
    DIR/columns.csv                every CSV file's columns with their units and descriptions
    DIR/sizing_trajectories.parquet  every sample as the sizing pass solved it (winch series)
    DIR/index.html, DIR/figures/   the static report

Every file is written through a dot-prefixed temporary (:func:`temporary_path`) and renamed
into place, so a reader never sees half a file. Writers and readers, the runner and the
reporting, name these files through this module only; it imports nothing of the explorer's,
so that any layer may use it.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CASES", "CHUNK_GLOB", "COLUMNS_CSV", "DESIGNS_CSV", "DESIGNS_TABLE", "FIGURES",
           "FORMAT_VERSION", "MANIFEST", "REPORT_INDEX", "RESULTS", "RUN_LOCK", "SENSITIVITY_CSV",
           "SIZING_CSV", "SIZING_PER_TRAJECTORY_CSV", "SIZING_TABLE", "SIZING_TRAJECTORIES",
           "STUDY_JSON", "SUMMARY_CHUNKS", "TEMPORARY_GLOB", "TRAJECTORY_CHUNKS",
           "TRAJECTORY_MCAP", "TRAJECTORY_TABLE", "VERSION_KEY", "chunk_file", "temporary_path"]

# The format of everything the explorer writes: parquet schema metadata (VERSION_KEY), the
# manifest's "format_version". Readers refuse, and reruns will not mix, another version.
# 1: the first; 2: the columns limit, limit_cable and clearance_i, the status
# infeasible-clearance, and the sizing table's min_lowest_z (the old min_clearance); 3: the
# trajectories' motion columns (ax ... alpha_z, dynamics, horizontal_i, vertical_i), the
# sizing pass's time series and its four-quadrant motor columns; 4: designs.parquet's decision
# columns (meets_requirements, pareto, rank) and sensitivity.csv; 5: the result and chunk
# tables' columns declared non-nullable (the values are unchanged).
FORMAT_VERSION = "5"
VERSION_KEY = b"explorer.format_version"

#: The cases of an acceleration requirement (``workspace.acceleration``), in the order a
#: failing pose reports the first: the static case, then the box's 8 corners (the signs of
#: ax, ay, az); the ``case`` column's values
CASES = ("static", "+x+y+z", "+x+y-z", "+x-y+z", "+x-y-z", "-x+y+z", "-x+y-z", "-x-y+z",
         "-x-y-z")

MANIFEST = "manifest.json"
RUN_LOCK = ".explorer-run.lock"              # the writing run's host and pid (runner.lock)
STUDY_JSON = "study.json"
RESULTS = "results"                          # workspace chunks
SUMMARY_CHUNKS = "summaries"                 # workspace chunks of a `store: summary` study
DESIGNS_TABLE = "designs.parquet"            # one row per design x model
DESIGNS_CSV = "designs.csv"
COLUMNS_CSV = "columns.csv"                  # the CSV files' columns: unit, description
SENSITIVITY_CSV = "sensitivity.csv"          # a sampled design space's sensitivity indices
TRAJECTORY_CHUNKS = "trajectories"           # per (trajectory, design) parts
TRAJECTORY_TABLE = "trajectories.parquet"
TRAJECTORY_MCAP = "trajectories.mcap"
SIZING_TABLE = "sizing.parquet"
SIZING_CSV = "sizing.csv"
SIZING_PER_TRAJECTORY_CSV = "sizing_per_trajectory.csv"
SIZING_TRAJECTORIES = "sizing_trajectories.parquet"
REPORT_INDEX = "index.html"
FIGURES = "figures"

CHUNK_GLOB = "part-*.parquet"                # finished chunk files of a chunk folder
TEMPORARY_GLOB = ".part-*"                   # a chunk's temporaries (left by a killed run)


def chunk_file(chunk: int | str) -> str:
    """File name of a chunk in its folder.

    ``part-000042.parquet`` for workspace chunk 42; ``part-<id>.parquet`` for a trajectory
    part, whose id is a string such as ``t000-d000003``.
    """
    stem = chunk if isinstance(chunk, str) else f"{int(chunk):06d}"
    return f"part-{stem}.parquet"


def temporary_path(path) -> Path:
    """Return the dot-prefixed temporary that ``path`` is written to before ``os.replace``."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")
