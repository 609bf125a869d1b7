"""Fault injection: hooks for the runner's tests only, off unless a test sets them.

Two environment variables, read on the worker at the start of every task (workers inherit the
driver's environment), make a task fail the way real ones do, so that the tests can check
that a failed chunk is retried, then recorded while the rest goes on, and that a worker that
dies loses nothing:

``EXPLORER_FAULT_RAISE`` (:data:`FAULT_RAISE`)
    A comma-separated list of chunk ids, workspace chunk indices such as ``1`` or trajectory
    part ids such as ``t000-d000001``: their tasks raise
    ``RuntimeError("injected fault in chunk <id>")`` on every attempt.
``EXPLORER_FAULT_KILL`` (:data:`FAULT_KILL`)
    ``<chunk id>:<marker file>``: the task of that chunk kills its worker process
    (``os._exit(1)``) once, creating the marker file first so that the retry runs normally.

They are not a user interface and not documented as one; unset, :func:`inject` reads two
environment variables and returns. Each task calls it once, on its first line.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["FAULT_KILL", "FAULT_RAISE", "inject"]

FAULT_RAISE = "EXPLORER_FAULT_RAISE"
FAULT_KILL = "EXPLORER_FAULT_KILL"


def inject(chunk: int | str) -> None:
    """Raise, or kill this worker process, when a test asked for it for ``chunk``."""
    raise_list = os.environ.get(FAULT_RAISE, "")
    if raise_list and str(chunk) in raise_list.split(","):
        raise RuntimeError(f"injected fault in chunk {chunk}")
    kill = os.environ.get(FAULT_KILL, "")
    if kill:
        k, marker = kill.split(":", 1)
        if k == str(chunk) and not os.path.exists(marker):
            Path(marker).write_text("killed")
            os._exit(1)
