"""The dask cluster a run uses: an existing scheduler, or an embedded local cluster.

The embedded cluster serves no dashboard. In distributed (checked with 2026.11), a
``LocalCluster(dashboard_address=None)`` only leaves out the Bokeh pages: its scheduler still
starts an HTTP server, on port 8787 (the well-known dashboard port; when another cluster holds
it, a "Port 8787 is already in use" warning reaches the terminal and another port is taken)
serving ``/info`` pages, ``/json``, ``/metrics`` and ``/health``, advertised as the service
``dashboard`` (dask/distributed issue 7207). So the embedded cluster sets no HTTP routes on
the scheduler or the workers, binds the scheduler's server to a free loopback port, and stops
it once the cluster is up: nothing is served, and the scheduler advertises no dashboard.

Ctrl-C at a terminal signals the whole foreground process group, the embedded cluster's
worker processes too. The driver alone handles it: it closes the cluster, whose nannies stop
the workers. A worker that took the signal would print asyncio's KeyboardInterrupt traceback
into the user's terminal, so the workers ignore SIGINT: from their first import of this
package (:data:`WORKER_ENV`), and in this module's ``dask_setup``, which every worker loads
as a preload (a worker started later to replace one that died has only that). The driver
blocks SIGINT and SIGTERM in its threads while it starts the cluster (the event-loop thread
that spawns the workers starts with them blocked, but the spawned processes do not keep
that mask): a Ctrl-C or SIGTERM that arrives then waits until the cluster is up, then ends
the run.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

from .._quiet import quiet_dask_logs
from ..solvers import precompile

__all__ = ["WORKER_ENV", "connect", "dask_setup", "embedded_cluster"]

#: ``-W`` filter that multiprocessing hands to the processes it spawns (the workers and its
#: resource tracker): after a SIGKILL of the driver, the tracker unlinks the semaphores the
#: cluster left, and would say so in a UserWarning in the user's terminal.
_QUIET_TRACKER = "ignore:resource_tracker:UserWarning"


def dask_setup(worker=None) -> None:
    """Worker preload of the embedded cluster: ignore SIGINT, keep quiet, die with the driver.

    The driver reports every failed task itself, so the worker's own dask logs are kept to
    CRITICAL: after a SIGKILL of the driver, an orphaned worker logged CommClosedError
    tracebacks into the user's terminal as it lost its scheduler. It also exits at once,
    quietly, when its parent (the driver, whose nanny spawned it) is gone: nothing can take
    its results any more.
    """
    quiet_dask_logs()
    precompile.no_helper()          # a replacement worker too: the cores are busy
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(0.2)
        os._exit(0)

    threading.Thread(target=watch, name="explorer-driver-watch", daemon=True).start()


#: the signals held back while the cluster starts
_HELD = {signal.SIGINT, signal.SIGTERM}

#: set in the environment of the worker processes the embedded cluster spawns as it starts:
#: importing ``explorer`` there ignores SIGINT at once and drops the variable
#: (explorer/__init__.py). A spawned worker re-imports the driver's main module by name or
#: path before it unpickles anything of dask's (multiprocessing leaves out a main module
#: named ``*.__main__``: explorer/__main__.py runs explorer.cli as the main module), so
#: under ``explorer``, ``python -m explorer`` or a script that imports ``explorer`` first
#: that comes before dask; the preload's own SIG_IGN comes after every import: about half a
#: second in which a Ctrl-C printed each worker's import traceback.
WORKER_ENV = "EXPLORER_EMBEDDED_WORKER"


def _deliver_pending() -> None:
    """Give Python a point to run a signal handler (entering a Python function is one)."""


def _stop_dashboard(dask_scheduler=None) -> None:
    """Stop the scheduler's HTTP server and drop it from its services (runs on the scheduler)."""
    server = dask_scheduler.services.pop("dashboard", None)
    if server is not None:
        server.stop()


def embedded_cluster(workers: int):
    """Start a local cluster of ``workers`` processes, one thread each, serving no dashboard.

    Parameters
    ----------
    workers : int
        Worker processes.

    Returns
    -------
    distributed.LocalCluster
    """
    import dask
    from distributed import LocalCluster

    if _QUIET_TRACKER not in sys.warnoptions:
        sys.warnoptions.append(_QUIET_TRACKER)

    # send each worker its next chunk ahead (no root-task queuing): on a machine whose cores
    # are all solving, the scheduler's round trip is otherwise idle time for the worker; and
    # poll the workers' memory once a second instead of ten times, and the processes' system
    # figures (for dashboards) every 5 s instead of 0.5, and tick the event loops once a
    # second instead of every 20 ms: on two cores every bit of the driver's CPU is taken from
    # a worker (the driver process, scheduler and nannies, took 7-9 % of a core during the
    # solve phase, 5.4 % so). No HTTP routes: see the module notes.
    main = threading.current_thread() is threading.main_thread()
    held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD) if main else None
    previous = os.environ.get(WORKER_ENV)
    os.environ[WORKER_ENV] = "1"            # the worker processes spawned now (see below)
    try:
        with dask.config.set({"distributed.scheduler.worker-saturation": "inf",
                              "distributed.worker.memory.monitor-interval": "1s",
                              "distributed.admin.system-monitor.interval": "5s",
                              "distributed.admin.tick.interval": "1s",
                              "distributed.scheduler.http.routes": [],
                              "distributed.worker.http.routes": []}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                   scheduler_kwargs={"dashboard": False}, silence_logs=40,
                                   preload=[__name__])
    except BaseException:
        if main:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
        raise
    finally:
        if previous is None:
            os.environ.pop(WORKER_ENV, None)
        else:
            os.environ[WORKER_ENV] = previous
    if main:
        try:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)  # a held signal arrives now
            _deliver_pending()
        except BaseException:
            cluster.close()
            raise
    return cluster


def connect(scheduler: str | None, workers: int | None):
    """Connect to ``scheduler`` or start the embedded cluster; returns (client, cluster).

    ``cluster`` is None for an existing scheduler. On the embedded cluster, waits for every
    worker and stops the scheduler's HTTP server (no dashboard).
    """
    from distributed import Client

    if scheduler:
        return Client(scheduler, timeout="30s"), None
    n = workers or os.cpu_count() or 1
    try:
        cluster = embedded_cluster(n)
    except (RuntimeError, OSError) as exc:
        # distributed's own chain is some 50 lines of its internals; a worker that failed
        # has printed why (e.g. a script that calls run_study without a __main__ guard)
        raise RuntimeError(f"the embedded dask cluster's worker processes ({n}) did not "
                           f"start ({exc}); see the messages above") from None
    client = None
    try:
        client = Client(cluster)
        client.run_on_scheduler(_stop_dashboard)
        client.wait_for_workers(n)
    except BaseException:
        if client is not None:
            client.close()
        cluster.close()
        raise
    return client, cluster
