"""Fault injection: hooks for the runner's tests only, off unless a test sets them.

Environment variables, read on the worker at the start of every task (workers inherit the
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

``EXPLORER_FAULT_DELAY`` (:data:`FAULT_DELAY`)
    Seconds every task sleeps before it starts: a run that lasts long enough for a test to
    act while it writes (a second run into its folder).

They are not a user interface and not documented as one; unset, :func:`inject` reads the
three environment variables and returns. Each task calls it once, on its first line.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

__all__ = ["FAULT_DELAY", "FAULT_KILL", "FAULT_RAISE", "inject"]

FAULT_RAISE = "EXPLORER_FAULT_RAISE"
FAULT_KILL = "EXPLORER_FAULT_KILL"
FAULT_DELAY = "EXPLORER_FAULT_DELAY"


def inject(chunk: int | str) -> None:
    """Raise, kill this worker process or wait, when a test asked for it for ``chunk``."""
    delay = os.environ.get(FAULT_DELAY)
    if delay:
        time.sleep(float(delay))
    raise_list = os.environ.get(FAULT_RAISE, "")
    if raise_list and str(chunk) in raise_list.split(","):
        raise RuntimeError(f"injected fault in chunk {chunk}")
    kill = os.environ.get(FAULT_KILL, "")
    if kill:
        k, marker = kill.split(":", 1)
        if k == str(chunk) and not os.path.exists(marker):
            Path(marker).write_text("killed")
            os._exit(1)
