"""Studies: the schema and its validator, design ids, the dask runner, resume and faults."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from explorer.cli import main
from explorer.errors import InputError
from explorer.runner import plan_chunks, run_study
from explorer.runner.faults import FAULT_KILL, FAULT_RAISE
from explorer.runner.plan import chunk_segments
from explorer.solvers import solve_tensions
from explorer.storage.layout import RUN_LOCK
from explorer.study.spec import load_study, schema_markdown

from .conftest import CAMERA_ROBOT, CONFIG_CAMERA_ROBOT, ROOT

BASE = {
    "name": "t",
    "robot": str(CAMERA_ROBOT),
    "models": ["catenary", "straight"],
    "objective": "min-variance",
    "grid": {"cable.density": [0.1, 0.3], "platform.mass": [25, 50, 100]},
    "workspace": {"x": {"min": 20, "max": 80, "num": 7}, "y": {"min": 20, "max": 70, "num": 6},
                  "z": {"min": 2, "max": 18, "num": 5}},
    "chunk_size": 700,
}


_SIZING = {"catalogue": str(ROOT / "configs" / "cables" / "steel_6x19_iwrc_1960.yaml"),
           "drum_radius": 0.1}


def write_study(tmp_path, data=None, filename="study.yaml", **changes):
    data = json.loads(json.dumps(data or BASE))
    data.update(changes)
    path = tmp_path / filename
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_studies_readme_is_generated_from_the_schema():
    """studies/README.md is the validator's own schema rendered: the two cannot drift."""
    assert (ROOT / "studies" / "README.md").read_text().strip() == schema_markdown().strip()


def test_design_ids_last_key_fastest(tmp_path):
    """design_id is the index in the cartesian product, keys in file order, last fastest."""
    study = load_study(write_study(tmp_path))
    assert study.n_designs == 6
    assert study.design_values(0) == {"cable.density": 0.1, "platform.mass": 25.0}
    assert study.design_values(1) == {"cable.density": 0.1, "platform.mass": 50.0}
    assert study.design_values(3) == {"cable.density": 0.3, "platform.mass": 25.0}
    assert study.n_rows == 6 * 2 * 210


def test_chunks_cover_every_row_once(tmp_path):
    """The deterministic chunking covers each (design, model, pose) row exactly once."""
    study = load_study(write_study(tmp_path, chunk_size=333))
    seen = []
    for k in range(plan_chunks(study)):
        for design, model, p0, p1 in chunk_segments(study, k):
            seen += [(design, model, p) for p in range(p0, p1)]
    assert len(seen) == study.n_rows == len(set(seen))


def test_derived_grid_keys_and_relative_workspace(tmp_path):
    """exits.height puts the highest exit at the value, exits.spread scales about the
    centroid, and a relative workspace follows both."""
    data = dict(BASE, grid={"exits.height": [30.0], "exits.spread": [0.5]},
                workspace={"relative": True, "x": {"min": 0, "max": 1, "num": 3},
                           "y": {"min": 0, "max": 1, "num": 3}, "z": {"min": 0.5, "max": 0.5,
                                                                      "num": 1}})
    study = load_study(write_study(tmp_path, data))
    robot = study.design_robot(0)
    assert robot.exit_points[:, 2].max() == 30.0
    np.testing.assert_allclose(robot.exit_points[:, :2],
                               [[25, 22.5], [75, 22.5], [75, 67.5], [25, 67.5]])
    poses = study.workspace.poses(robot)
    np.testing.assert_allclose(poses[0], [25, 22.5, 15.0])
    np.testing.assert_allclose(poses[-1], [75, 67.5, 15.0])


@pytest.mark.parametrize("change, words", [
    (dict(colour="red"), "unknown key 'colour'"),
    (dict(models=["elastic"]), "models[0]"),
    (dict(models=[]), "models"),
    (dict(objective="fastest"), "objective"),
    (dict(grid={"cable.colour": [1]}), "grid.cable.colour"),
    (dict(grid={"cable.density": []}), "grid.cable.density"),
    (dict(grid={"cable.density": [-0.2]}), "grid.cable.density[0]"),
    (dict(grid={"platform.mass": [".nan"]}), "grid.platform.mass[0]"),
    (dict(grid={"platform.mass": ["heavy"]}), "grid.platform.mass[0]"),
    (dict(grid={"cable.max_tension": [5.0]}), "max_tension"),
    (dict(workspace={"x": {"min": 5, "max": 1, "num": 3}, "y": {"min": 0, "max": 1, "num": 2},
                     "z": {"min": 0, "max": 1, "num": 2}}), "workspace.x"),
    (dict(workspace={"x": {"min": 0, "max": 1, "num": 0}, "y": {"min": 0, "max": 1, "num": 2},
                     "z": {"min": 0, "max": 1, "num": 2}}), "workspace.x.num"),
    (dict(workspace={"x": {"min": 0, "max": 1, "num": 2}, "y": {"min": 0, "max": 1, "num": 2}}),
     "workspace.z"),
    (dict(workspace={"points": "nowhere.csv"}), "nowhere.csv"),
    (dict(robot="missing-robot.yaml"), "robot: "),          # the key and the file named
    (dict(robot="missing-robot.yaml"), "missing-robot.yaml: no such file"),
    (dict(chunk_size=0), "chunk_size"),
    (dict(name="a b"), "name"),
    (dict(sizing=dict(_SIZING, drum_length=-1.0)), "sizing.drum_length"),
    (dict(sizing=dict(_SIZING, drum_length=0)), "sizing.drum_length"),
    (dict(sizing=dict(_SIZING, dead_wraps=-1)), "sizing.dead_wraps"),
    (dict(sizing=dict(_SIZING, max_layers=1.5)), "sizing.max_layers"),
    (dict(sizing=dict(_SIZING, max_layers=0)), "sizing.max_layers"),
    (dict(sizing=dict(_SIZING, max_layers="two")), "sizing.max_layers"),
    # a radius given in mm (a designer's review: 150 was accepted as a 300 m drum)
    (dict(sizing=dict(_SIZING, drum_radius=150)), "sizing.drum_radius must be <= 5 m"),
    # a designer's review: 0.5 was accepted, and sized a rope to half its worst tension
    (dict(sizing=dict(_SIZING, safety_factor=0.5)), "sizing.safety_factor must be >= 1"),
    # a grid that puts the pulleys of the paper's robot under its ground (floor z = 0)
    (dict(robot=str(CONFIG_CAMERA_ROBOT), grid={"exits.height": [23.0, -1.0]}),
     "exits[0] is at z = -1 m, not above environment.floor"),
])
def test_bad_studies_exit_2_and_write_nothing(tmp_path, capsys, change, words):
    """Every bad study: a one-line message naming the key or file, exit code 2, and nothing
    written, from both `explorer check` and `explorer run`."""
    if "grid" in change and "platform.mass" in change["grid"] and change["grid"]["platform.mass"] \
            == [".nan"]:
        change = dict(grid={"platform.mass": [float("nan")]})
    path = write_study(tmp_path, **change)
    out = tmp_path / "out"
    for argv in (["check", str(path)], ["run", str(path), "--out", str(out)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert words in err and "\n" not in err and "Traceback" not in err
    assert not out.exists()


def test_catalogue_defaults_and_the_study_overrides(tmp_path, capsys):
    """A catalogue's own drum_ratio and safety_factor (docs/physics.md §8) apply unless the
    study gives the key; the schema's default only when neither does; a bad catalogue value
    exits 2 naming the key and the catalogue file, and writes nothing."""
    cables = [{"name": "a", "diameter": 0.01, "density": 0.2, "breaking_load": 9e4}]
    own = tmp_path / "own.yaml"
    own.write_text(yaml.safe_dump({"drum_ratio": 12.5, "safety_factor": 7, "cables": cables}))
    plain = tmp_path / "plain.yaml"
    plain.write_text(yaml.safe_dump({"cables": cables}))

    def sizing(path, **given):
        data = dict(BASE, sizing={"catalogue": str(path), "drum_radius": 0.1, **given})
        return load_study(write_study(tmp_path, data)).sizing

    sz = sizing(own)
    assert (sz.drum_ratio, sz.safety_factor) == (12.5, 7.0)
    assert sz.sources == {"drum_ratio": "catalogue", "safety_factor": "catalogue"}
    sz = sizing(own, drum_ratio=18)
    assert (sz.drum_ratio, sz.safety_factor) == (18.0, 7.0)
    assert sz.sources == {"drum_ratio": "study", "safety_factor": "catalogue"}
    sz = sizing(plain)
    assert (sz.drum_ratio, sz.safety_factor) == (18.0, 5.0)      # the schema's defaults
    assert sz.sources == {"drum_ratio": "schema", "safety_factor": "schema"}
    for bad in ({"drum_ratio": -2}, {"safety_factor": "high"}, {"drum_ratio": float("nan")},
                {"colour": 1}):
        broken = tmp_path / "broken.yaml"
        broken.write_text(yaml.safe_dump({**bad, "cables": cables}))
        path = write_study(tmp_path, dict(BASE, sizing={"catalogue": str(broken),
                                                        "drum_radius": 0.1}))
        out = tmp_path / "out"
        for argv in (["check", str(path)], ["run", str(path), "--out", str(out)]):
            assert main(argv) == 2
            err = capsys.readouterr().err.strip()
            assert next(iter(bad)) in err and "broken.yaml" in err and "\n" not in err
        assert not out.exists()


def test_invalid_robot_and_yaml_syntax(tmp_path, capsys):
    """A study whose robot file is invalid names that file; a YAML error gives the line."""
    bad_robot = tmp_path / "robot.yaml"
    bad_robot.write_text("name: r\nplatform: {mass: -1}\ncable: {density: 1, min_tension: 1, "
                         "max_tension: 9}\nexits: [[0,0,1],[1,0,1],[0,1,1]]\n")
    assert main(["check", str(write_study(tmp_path, robot=str(bad_robot)))]) == 2
    assert "robot.yaml" in capsys.readouterr().err
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\nrobot: r.yaml\ngrid:\n  cable.density: [0.1\nworkspace: {}\n")
    assert main(["check", str(broken)]) == 2
    err = capsys.readouterr().err
    assert "broken.yaml" in err and "line" in err


def test_check_prints_the_size_of_the_work(tmp_path, capsys):
    """`explorer check` validates and prints designs, poses and pose-solves; runs nothing."""
    assert main(["check", str(write_study(tmp_path))]) == 0
    out = capsys.readouterr().out
    assert "6 design points" in out and "2,520 pose-solves" in out and "4 chunks" in out


def _read(out):
    frame = pd.read_parquet(Path(out) / "results")
    frame["model"] = frame["model"].astype(str)
    frame["status"] = frame["status"].astype(str)
    return frame.sort_values(["design_id", "model", "x", "y", "z"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def embedded_run(tmp_path_factory):
    """One run of the base study on the embedded cluster (2 workers)."""
    tmp = tmp_path_factory.mktemp("embedded")
    study = load_study(write_study(tmp))
    run = run_study(study, tmp / "out", workers=2)
    assert run.complete and run.done == plan_chunks(study)
    return study, tmp / "out", _read(tmp / "out")


@pytest.mark.slow
def test_results_are_the_engines_answers(embedded_run):
    """Each row equals `explorer solve` for its design and model; every grid key is a column
    under its exact name."""
    study, out, frame = embedded_run
    assert len(frame) == study.n_rows
    for col in ("design_id", "cable.density", "platform.mass", "model", "x", "y", "z",
                "status", "feasible", "residual", "tension_exit_4", "lowest_z_1"):
        assert col in frame.columns
    for design in (0, 4):
        robot = study.design_robot(design)
        for model in study.models:
            rows = frame[(frame.design_id == design) & (frame.model == model)]
            poses = rows[["x", "y", "z"]].to_numpy()
            ref = solve_tensions(robot, poses, model=model)
            np.testing.assert_array_equal(rows["tension_exit_1"].to_numpy(),
                                          ref.tension_exit[:, 0])
            assert rows["platform.mass"].iloc[0] == study.design_values(design)["platform.mass"]


@pytest.mark.slow
def test_manifest_records_the_run(embedded_run):
    """manifest.json: hashes of the study and robot, versions, grid, chunks, counts, speed."""
    study, out, frame = embedded_run
    m = json.loads((out / "manifest.json").read_text())
    assert m["state"] == "complete"
    assert set(m["hashes"]) == {"study", "robot"}
    assert m["chunks_done"] == list(range(plan_chunks(study))) and not m["chunks_failed"]
    assert m["grid"] == [["cable.density", [0.1, 0.3]], ["platform.mass", [25.0, 50.0, 100.0]]]
    # per design and model (the review found both models' poses summed under one design)
    assert list(m["status_counts_per_design_model"])[:2] == [f"0/{k}" for k in study.models]
    for model in study.models:
        counts = m["status_counts_per_design_model"][f"0/{model}"]
        assert sum(counts.values()) == study.workspace.size
        rows = (frame.design_id == 0) & (frame.model == model)
        assert counts["ok"] == int((rows & (frame.status == "ok")).sum())
        limits = m["limit_counts_per_design_model"][f"0/{model}"]
        assert limits == {k: int(n) for k, n in frame[rows].limit.value_counts().items()} | {
            k: 0 for k in limits if k not in set(frame[rows].limit)}
    assert m["versions"]["numpy"] and m["throughput_per_s"] > 0


@pytest.mark.slow
def test_rerun_skips_finished_chunks_and_refuses_changed_studies(tmp_path, capsys):
    """A rerun skips every finished chunk and leaves its file untouched; a changed study is
    refused with exit code 2 unless --fresh."""
    path = write_study(tmp_path, chunk_size=1000)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    files = sorted((out / "results").glob("part-*.parquet"))
    stamps = [f.stat().st_mtime_ns for f in files]
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert "3 of 3 chunks already done" in capsys.readouterr().err
    assert [f.stat().st_mtime_ns for f in files] == stamps
    write_study(tmp_path, chunk_size=1000, objective="min-norm")
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 2
    assert "--fresh" in capsys.readouterr().err
    assert main(["run", str(path), "--out", str(out), "--workers", "1", "--fresh"]) == 0
    assert json.loads((out / "manifest.json").read_text())["objective"] == "min-norm"


@pytest.mark.slow
def test_failed_chunk_is_recorded_and_the_rest_goes_on(tmp_path, capsys, monkeypatch):
    """A chunk that raises is retried, then recorded as failed with its error; the other
    chunks finish; the run ends non-zero naming it; a rerun completes it."""
    monkeypatch.setenv(FAULT_RAISE, "1")
    path = write_study(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "2"]) == 1
    err = capsys.readouterr().err
    assert "chunks failed: 1" in err
    m = json.loads((out / "manifest.json").read_text())
    assert "injected fault in chunk 1" in m["chunks_failed"]["1"]
    assert m["chunks_done"] == [0, 2, 3]
    monkeypatch.delenv(FAULT_RAISE)
    assert main(["run", str(path), "--out", str(out), "--workers", "2"]) == 0
    assert json.loads((out / "manifest.json").read_text())["chunks_done"] == [0, 1, 2, 3]


@pytest.mark.slow
def test_worker_killed_mid_run_loses_nothing(tmp_path, embedded_run, monkeypatch):
    """A worker process that dies mid-chunk (os._exit) is replaced; its chunk is redone and
    the results equal an uninterrupted run."""
    monkeypatch.setenv(FAULT_KILL, f"2:{tmp_path / 'killed-once'}")
    study = load_study(write_study(tmp_path))
    run = run_study(study, tmp_path / "out", workers=2)
    assert (tmp_path / "killed-once").exists()
    assert run.complete
    pd.testing.assert_frame_equal(_read(tmp_path / "out"), embedded_run[2])


def _run_then_signal(tmp_path, sig, group=True):
    """Start `explorer run` in its own process group; signal the group (or, ``group=False``,
    the driver alone) after 5 of its 126 chunks (polled every 10 ms, so the signal lands long
    before the last chunk)."""
    path = write_study(tmp_path, chunk_size=20)
    out = tmp_path / "out"
    # as a terminal starts a foreground job: SIGINT at its default, even where the tests run
    # in the background of a non-interactive shell, whose children inherit it ignored
    proc = subprocess.Popen([sys.executable, "-m", "explorer.cli", "run", str(path), "--out",
                             str(out), "--workers", "2"], stderr=subprocess.PIPE,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "results").glob("part-*.parquet"))) < 5:
        time.sleep(0.01)
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    return path, out, proc


@pytest.mark.slow
@pytest.mark.parametrize("group", [True, False], ids=["whole-run", "driver-only"])
def test_sigkill_and_resume_equals_an_uninterrupted_run(tmp_path, embedded_run, group):
    """SIGKILL of the whole run, or of the driver alone (its workers orphaned), leaves a
    state that a rerun completes: no half-written file is taken as whole, finished chunks
    are skipped, results equal an uninterrupted run."""
    path, out, proc = _run_then_signal(tmp_path, signal.SIGKILL, group)
    proc.wait()
    # the pipe closes once the orphaned workers and multiprocessing's resource tracker are
    # gone; they print nothing into the terminal (the tracker warned of leaked semaphores)
    err = proc.communicate(timeout=60)[1].decode()
    assert "Traceback" not in err and "Warning" not in err, err
    done_before = len(list((out / "results").glob("part-*.parquet")))
    assert 5 <= done_before < 126
    result = subprocess.run([sys.executable, "-m", "explorer.cli", "run", str(path), "--out",
                             str(out), "--workers", "2"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "chunks already done, skipped" in result.stderr
    pd.testing.assert_frame_equal(_read(out), embedded_run[2])


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_external_dask_cluster_equals_embedded(tmp_path, embedded_run):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1: --scheduler
    gives the same results as the embedded cluster."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                      "--dashboard-address", ":0"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                                           address, "--nthreads", "1", "--no-dashboard"],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=60)
        path = write_study(tmp_path)
        assert main(["run", str(path), "--out", str(tmp_path / "out"), "--scheduler",
                     address]) == 0
        pd.testing.assert_frame_equal(_read(tmp_path / "out"), embedded_run[2])
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def test_points_file_workspace(tmp_path):
    """A workspace given as a CSV of points is solved in file order, and hashed."""
    pts = tmp_path / "pts.csv"
    pts.write_text("x,y,z\n50,45,10\n25,25,5\n")
    study = load_study(write_study(tmp_path, workspace={"points": "pts.csv"}, grid={}))
    assert study.n_designs == 1 and study.workspace.size == 2
    assert set(study.hashes()) == {"study", "robot", "points"}
    with pytest.raises(InputError):
        load_study(write_study(tmp_path, workspace={"points": "pts.csv", "relative": True}))


@pytest.mark.slow
def test_ctrl_c_then_rerun_equals_an_uninterrupted_run(tmp_path, embedded_run):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) ends the run with
    exit code 130 and an 'interrupted' manifest; a rerun completes it, equal to one run."""
    path, out, proc = _run_then_signal(tmp_path, signal.SIGINT)
    assert proc.wait(timeout=60) == 130
    # the workers ignore SIGINT (they printed asyncio's KeyboardInterrupt tracebacks)
    err = proc.communicate(timeout=60)[1].decode()
    assert err.rstrip().endswith("explorer: interrupted") and "Traceback" not in err, err
    assert json.loads((out / "manifest.json").read_text())["state"] == "interrupted"
    assert not list((out / "results").glob(".*"))
    result = subprocess.run([sys.executable, "-m", "explorer.cli", "run", str(path), "--out",
                             str(out), "--workers", "2"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    pd.testing.assert_frame_equal(_read(out), embedded_run[2])


@pytest.mark.slow
def test_sigterm_ends_the_run_as_ctrl_c_does(tmp_path, embedded_run):
    """SIGTERM to the process group (``kill``, a batch scheduler's time limit) ends the run
    with exit code 128 + 15, an 'interrupted' manifest and no traceback; a rerun completes
    it. Before, the driver died at once, leaving its lock and a 'running' manifest."""
    path, out, proc = _run_then_signal(tmp_path, signal.SIGTERM)
    assert proc.wait(timeout=60) == 143
    err = proc.communicate(timeout=60)[1].decode()
    assert err.rstrip().endswith("explorer: terminated") and "Traceback" not in err, err
    assert json.loads((out / "manifest.json").read_text())["state"] == "interrupted"
    assert not (out / RUN_LOCK).exists()
    result = subprocess.run([sys.executable, "-m", "explorer.cli", "run", str(path), "--out",
                             str(out), "--workers", "2"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    pd.testing.assert_frame_equal(_read(out), embedded_run[2])


def _snapshot(folder):
    return {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in sorted(folder.rglob("*"))}


@pytest.mark.slow
def test_rerun_refuses_another_format_version(tmp_path, capsys):
    """A folder written by another format version, by its manifest or by a chunk file, is
    refused: exit code 2, one line naming the folder and both versions, nothing written;
    --fresh starts over."""
    import pyarrow.parquet as pq

    from explorer.storage.layout import FORMAT_VERSION, VERSION_KEY

    path = write_study(tmp_path, chunk_size=1000)
    out = tmp_path / "out"
    run = ["run", str(path), "--out", str(out), "--workers", "1"]
    assert main(run) == 0
    manifest_path = out / "manifest.json"
    good_manifest = manifest_path.read_text()
    manifest = json.loads(good_manifest)
    manifest["format_version"] = "0"
    manifest_path.write_text(json.dumps(manifest))
    chunk = sorted((out / "results").glob("part-*.parquet"))[1]
    table = pq.read_table(chunk)
    capsys.readouterr()
    for broken in ("manifest", "chunk"):
        if broken == "chunk":
            manifest_path.write_text(good_manifest)
            meta = {**table.schema.metadata, VERSION_KEY: b"0"}
            pq.write_table(table.replace_schema_metadata(meta), chunk)
        before = _snapshot(out)
        assert main(run) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and "Traceback" not in err
        assert str(out) in err and "format version 0" in err
        assert f"format version {FORMAT_VERSION}" in err and "--fresh" in err
        assert _snapshot(out) == before
    assert main(run + ["--fresh"]) == 0
    assert json.loads(manifest_path.read_text())["format_version"] == FORMAT_VERSION
    assert pq.read_schema(chunk).metadata[VERSION_KEY] == FORMAT_VERSION.encode()


def test_embedded_cluster_serves_no_dashboard():
    """The embedded cluster advertises no dashboard and serves no page: the scheduler's HTTP
    server is stopped (its port refuses connections) and the workers' answer nothing but
    404 (distributed starts both even with dashboard_address=None)."""
    import urllib.error
    import urllib.request

    from explorer.runner.cluster import connect

    def status(port, page):
        try:
            return urllib.request.urlopen(f"http://127.0.0.1:{port}{page}", timeout=10).status
        except urllib.error.HTTPError as exc:
            return exc.code
        except urllib.error.URLError:
            return "refused"

    client, cluster = connect(None, 1)
    try:
        assert "dashboard" not in client.scheduler_info()["services"]
        assert "dashboard" not in cluster.scheduler.services
        pages = ("/status", "/info/main/workers.html", "/json/counts.json", "/metrics",
                 "/health")
        port = cluster.scheduler.http_server.port
        assert [status(port, p) for p in pages] == ["refused"] * len(pages)
        for ports in client.run(lambda dask_worker: dask_worker.service_ports).values():
            for port in ports.values():
                assert [status(port, p) for p in pages] == [404] * len(pages)
    finally:
        client.close()
        cluster.close()


def test_the_validator_takes_defaults_and_required_keys_from_the_schema(tmp_path, capsys):
    """A minimal study gets every default from the schema table, the one place they are
    written; each required top-level key the table names is refused when absent."""
    from explorer.study.catalogue import DEFAULT_KEYS
    from explorer.study.schema import children, default, key, required

    data = {"name": "t", "robot": str(CAMERA_ROBOT), "workspace": BASE["workspace"],
            "trajectories": [{"name": "a", "from": [25, 25, 5], "to": [65, 53, 18],
                              "duration": 1.0, "samples": 3}],
            "sizing": {"catalogue": str(ROOT / "configs" / "cables" /
                                        "steel_6x19_iwrc_1960.yaml"), "drum_radius": 0.1}}
    study = load_study(write_study(tmp_path, data))
    assert list(study.models) == default("models") == ["catenary"]
    assert (study.objective, study.method) == (default("objective"), default("method"))
    assert study.chunk_size == default("chunk_size") and study.grid == ()
    assert study.workspace.relative == default("workspace.relative")
    assert list(study.workspace.orientation) == default("workspace.orientation")
    traj = study.trajectories[0]
    assert traj.profile == default("trajectories[].profile")
    assert list(traj.orientation) == default("trajectories[].orientation")
    own = yaml.safe_load(Path(data["sizing"]["catalogue"]).read_text())
    for name in children("sizing"):
        row = key(f"sizing.{name}")
        if name in DEFAULT_KEYS and name in own:       # the catalogue's own default wins
            assert getattr(study.sizing, name) == own[name], name
            assert study.sizing.sources[name] == "catalogue"
        elif row.default is not None:
            assert getattr(study.sizing, name) == row.default, name
    assert study.sizing.drum_length is None
    default("models").append("straight")        # a copy: the table cannot be changed
    assert default("models") == ["catenary"]
    assert required() == ("name", "robot", "workspace")
    for name in required():
        path = write_study(tmp_path, {k: v for k, v in data.items() if k != name})
        assert main(["check", str(path)]) == 2
        assert f"missing key '{name}'" in capsys.readouterr().err


@pytest.mark.slow
def test_a_study_of_one_pose_runs(tmp_path):
    """A workspace grid of one pose (num 1 on every axis) is valid, and the run warms its
    workers up on that one pose (the review's case: warm-up asked for two and failed)."""
    one = {k: {"min": v, "max": v, "num": 1} for k, v in (("x", 50.0), ("y", 45.0), ("z", 5.0))}
    path = write_study(tmp_path, workspace=one, grid={"platform.mass": [50]})
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
    frame = pd.read_parquet(out / "results")
    assert len(frame) == 2 and set(frame["status"]) == {"ok"}


def test_design_ids_outside_the_study_are_refused(tmp_path):
    """``design_values`` and ``design_robot`` take an integer in [0, n_designs): a notebook
    user's review found a grid study wrapping 4, 100 and -5 around to other designs and
    taking 1.5 and '2', so that a wrong id silently gave another robot."""
    study = load_study(write_study(tmp_path))
    assert study.design_values(study.n_designs - 1) == study.design_values(
        np.int64(study.n_designs - 1))
    for bad in (study.n_designs, 100, -1, 1.5, "2", True):
        with pytest.raises(ValueError, match=r"design_id must be an integer in \[0, "):
            study.design_values(bad)
        with pytest.raises(ValueError, match="design_id"):
            study.design_robot(bad)


def test_run_study_takes_a_study_file(tmp_path):
    """``run_study`` takes the study's path as well as a loaded Study (docs/api.md)."""
    path = write_study(tmp_path, grid={}, workspace={"x": {"min": 40, "max": 60, "num": 2},
                                                      "y": {"min": 40, "max": 50, "num": 2},
                                                      "z": {"min": 5, "max": 10, "num": 2}})
    run = run_study(path, tmp_path / "out", workers=1)
    assert run.complete and run.rows_solved == load_study(path).n_rows


@pytest.mark.slow
def test_a_script_without_a_main_guard_is_told_so(tmp_path):
    """A script that calls ``run_study`` at its top level: each spawned worker imports it and
    would call it again. Each says so in one line, and the script ends with a short
    RuntimeError (it printed some 120 lines of dask's tracebacks, among them the run lock
    refusing the script's own workers)."""
    path = write_study(tmp_path, grid={})
    script = tmp_path / "noguard.py"
    script.write_text("from explorer import run_study\n"
                      f"run_study({str(path)!r}, {str(tmp_path / 'out')!r}, workers=1)\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          cwd=tmp_path, timeout=120)
    assert done.returncode == 1
    assert 'put the call under `if __name__ == "__main__":`' in done.stderr
    assert ("RuntimeError: the embedded dask cluster's worker processes (1) did not start"
            in done.stderr)
    assert len(done.stderr.splitlines()) < 30, done.stderr


def test_a_catalogue_rope_may_say_what_its_figures_rest_on(tmp_path, capsys):
    """A catalogue rope's optional ``note`` (a designer's review: an estimated rope was
    flagged only by its name) reaches study.json, from which the report prints it beside a
    recommended rope; a note that is not a non-empty string exits 2 naming it."""
    from explorer.runner.outputs import study_description

    cables = [{"name": "a", "diameter": 0.01, "density": 0.2, "breaking_load": 9e4,
               "note": "scaled from the larger sizes"},
              {"name": "b", "diameter": 0.012, "density": 0.3, "breaking_load": 1e5}]
    cat = tmp_path / "cat.yaml"
    cat.write_text(yaml.safe_dump({"cables": cables}))
    study = load_study(write_study(tmp_path, dict(BASE, sizing={"catalogue": str(cat),
                                                                 "drum_radius": 0.1})))
    assert [c.note for c in study.sizing.catalogue] == ["scaled from the larger sizes", None]
    assert study_description(study)["sizing"]["notes"] == {"a": "scaled from the larger sizes"}
    cables[0]["note"] = ""
    cat.write_text(yaml.safe_dump({"cables": cables}))
    path = write_study(tmp_path, dict(BASE, sizing={"catalogue": str(cat), "drum_radius": 0.1}))
    assert main(["check", str(path)]) == 2
    assert "cables[0].note must be a non-empty string" in capsys.readouterr().err


def _default_sigint():
    import signal as sig

    sig.signal(sig.SIGINT, sig.SIG_DFL)


@pytest.mark.slow
def test_embedded_workers_ignore_ctrl_c_from_their_first_import():
    """A worker process of the embedded cluster starts with WORKER_ENV set, and importing
    explorer there ignores SIGINT before anything else is imported: a Ctrl-C 0.9-1.2 s
    after `explorer run` started (the workers importing dask) printed 89-111 lines of their
    import tracebacks (measured with a script that signals the run's process group at a
    delay; now one line at every delay from 0.3 to 2 s). The driver's own environment is as
    before once the cluster is up, and a process without the variable keeps Python's
    handler; `python -m explorer` runs explorer.cli as its main module, which a spawned
    worker re-imports first (multiprocessing skips a main module named *.__main__)."""
    import signal as sig

    from explorer.runner.cluster import WORKER_ENV, connect

    # as `python -m explorer --version` runs, the main module's name when it parses argv
    probe = ("import argparse, runpy, sys\n"
             "seen, parse = [], argparse.ArgumentParser.parse_args\n"
             "def spy(self, *a, **k):\n"
             "    seen.append(sys.modules['__main__'].__spec__.name)\n"
             "    return parse(self, *a, **k)\n"
             "argparse.ArgumentParser.parse_args = spy\n"
             "sys.argv = ['explorer', '--version']\n"
             "try:\n    runpy.run_module('explorer', run_name='__main__', alter_sys=True)\n"
             "except SystemExit:\n    pass\n"
             "print(seen[0])")
    assert subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          check=True).stdout.split()[-1] == "explorer.cli"

    code = "import signal, explorer; print(signal.getsignal(signal.SIGINT) == signal.SIG_IGN)"
    env = {k: v for k, v in os.environ.items() if k != WORKER_ENV}
    for value, ignored in (("1", "True"), (None, "False")):
        run_env = env if value is None else {**env, WORKER_ENV: value}
        # started with Python's own Ctrl-C, whatever this process has (a shell's background
        # job ignores SIGINT, and its children inherit that)
        out = subprocess.run([sys.executable, "-c", code], env=run_env, capture_output=True,
                             text=True, check=True, preexec_fn=_default_sigint).stdout.strip()
        assert out == ignored
    assert WORKER_ENV not in os.environ
    client, cluster = connect(None, 1)
    try:
        assert WORKER_ENV not in os.environ
        # the worker dropped the variable once it had read it: no child of its inherits it
        # and its preload turned the compile helper off (explorer.solvers.precompile)
        seen = client.run(lambda: (os.environ.get("EXPLORER_EMBEDDED_WORKER"),
                                   sig.getsignal(sig.SIGINT) == sig.SIG_IGN,
                                   __import__("explorer.solvers.precompile").solvers
                                   .precompile._helper))
        assert list(seen.values()) == [(None, True, False)]
    finally:
        client.close()
        cluster.close()
