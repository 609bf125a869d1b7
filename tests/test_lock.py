"""One run per output folder: the run lock (explorer/runner/lock.py)."""

import json
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from explorer.cli import main
from explorer.errors import InputError
from explorer.runner import run_study
from explorer.runner.faults import FAULT_DELAY
from explorer.storage.layout import RUN_LOCK
from explorer.study.spec import load_study

from .test_study import write_study

SMALL = {"grid": {"platform.mass": [25, 50]},
         "workspace": {"x": {"min": 40, "max": 60, "num": 3}, "y": {"min": 40, "max": 50,
                                                                    "num": 2},
                       "z": {"min": 5, "max": 10, "num": 2}}}


@pytest.mark.slow
def test_a_second_run_into_a_folder_being_written_is_refused(tmp_path, capsys):
    """While `explorer run` writes a folder, a second run into it exits 2 naming the first's
    pid, with or without --fresh. The first run's 126 tasks wait 50 ms each (FAULT_DELAY), so
    that it is still writing when the second starts: without, a warm run of them had once
    finished in between."""
    path = write_study(tmp_path, chunk_size=20)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "explorer.cli", "run", str(path), "--out",
                             str(out), "--workers", "1"], stderr=subprocess.PIPE,
                            start_new_session=True, env={**os.environ, FAULT_DELAY: "0.05"})
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not list((out / "results").glob("part-*.parquet")):
            time.sleep(0.01)
        assert (out / RUN_LOCK).exists()
        assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 2
        err = capsys.readouterr().err
        assert f"pid {proc.pid}" in err and "another explorer run" in err
        assert "Traceback" not in err
        # --fresh would delete the first run's results: it is refused the same way
        assert main(["run", str(path), "--out", str(out), "--fresh"]) == 2
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _lock(out, **owner):
    out.mkdir(parents=True, exist_ok=True)
    (out / RUN_LOCK).write_text(json.dumps(owner))


def _dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


@pytest.mark.parametrize("owner", [
    lambda: {"pid": _dead_pid(), "host": socket.gethostname(), "started": "earlier"},
    lambda: "not json",
])
@pytest.mark.slow
def test_a_stale_lock_is_taken_over(tmp_path, owner):
    """A lock left by a killed run (its process gone) or a half-written one is taken over;
    the run completes and removes its own lock."""
    out = tmp_path / "out"
    value = owner()
    if isinstance(value, dict):
        _lock(out, **value)
    else:
        out.mkdir()
        (out / RUN_LOCK).write_text(value)
    run = run_study(load_study(write_study(tmp_path, **SMALL)), out, workers=1)
    assert run.complete and not (out / RUN_LOCK).exists()


def test_a_lock_of_another_host_is_refused(tmp_path, capsys):
    """A lock held on another host cannot be checked from here: refused, naming the host
    and the file to delete once that run is known to be dead; nothing else is written."""
    out = tmp_path / "out"
    _lock(out, pid=1234, host="render-node-7", started="2026-12-17T01:00:00")
    path = write_study(tmp_path, **SMALL)
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "render-node-7" in err and f"delete {out / RUN_LOCK}" in err
    assert sorted(p.name for p in out.iterdir()) == [RUN_LOCK]


@pytest.mark.slow
def test_a_refused_run_leaves_no_folder(tmp_path, capsys):
    """A run refused by the folder's checks (here: another format's manifest) removes the
    lock and leaves the folder as it was."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text(json.dumps({"format_version": "0"}))
    assert main(["run", str(write_study(tmp_path, **SMALL)), "--out", str(out)]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]
    new = tmp_path / "new"
    main(["run", str(write_study(tmp_path, **SMALL)), "--out", str(new), "--workers", "1"])
    assert not (new / RUN_LOCK).exists()


def test_a_zombie_holds_no_lock(tmp_path):
    """A run killed with SIGKILL stays a zombie until its parent reaps it (1.2 s here when
    reparented to init): its lock is stale at once, as ``/proc/PID/stat`` state Z says."""
    from explorer.runner.lock import RunLock

    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        out = tmp_path / "out"
        _lock(out, pid=proc.pid, host=socket.gethostname(), started="earlier")
        with pytest.raises(InputError, match=f"pid {proc.pid}"):
            RunLock(out).acquire()
        proc.kill()
        deadline = time.time() + 10
        while time.time() < deadline:          # killed, not reaped: a zombie
            with open(f"/proc/{proc.pid}/stat") as fh:
                if fh.read().rsplit(")", 1)[1].split()[0] == "Z":
                    break
            time.sleep(0.01)
        lock = RunLock(out).acquire()
        assert json.loads((out / RUN_LOCK).read_text())["pid"] == os.getpid()
        lock.release()
    finally:
        proc.kill()
        proc.wait()
