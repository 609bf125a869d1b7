"""Trajectories: sampling, cable speeds, epsilon/omega, and the MCAP/parquet contracts."""

import json

import numpy as np
import pandas as pd
import pytest
from mcap.decoder import DecoderFactory
from mcap.reader import make_reader

from explorer.cli import main
from explorer.runner import run_study
from explorer.study.spec import load_study

from .test_study import BASE, write_study

EXIT_1 = np.array([0.0, 0.0, 23.0])
START = np.array([60.0, 54.0, 5.0])
TOWARDS_EXIT = (START + 0.3 * (EXIT_1 - START)).tolist()

TRAJECTORIES = [
    {"name": "towards-exit-1", "from": START.tolist(), "to": TOWARDS_EXIT, "duration": 10.0,
     "samples": 21},
    {"name": "survey", "waypoints": [[0, 20, 20, 4], [6, 80, 20, 4], [12, 80, 70, 10]],
     "profile": "smooth", "samples": 25},
    {"name": "leaves-the-frame", "from": [50, 45, 10], "to": [130, 45, 10], "duration": 4.0,
     "samples": 9},
]


class JsonDecoder(DecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return (lambda b: json.loads(b)) if message_encoding == "json" else None


@pytest.fixture(scope="module")
def trajectory_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("traj")
    data = dict(BASE, grid={"platform.mass": [25, 50]}, trajectories=TRAJECTORIES,
                workspace={"x": {"min": 40, "max": 60, "num": 2}, "y": {"min": 40, "max": 50,
                                                                        "num": 2},
                           "z": {"min": 5, "max": 5, "num": 1}})
    path = write_study(tmp, data)
    study = load_study(path)
    run = run_study(study, tmp / "out", workers=2)
    assert run.complete and run.trajectory_channels == 3 * 2 * 2
    table = pd.read_parquet(tmp / "out" / "trajectories.parquet")
    return study, tmp / "out", table


def test_sampling_and_time_laws():
    """Constant speed: positions linear in time; smooth: a quintic per segment, at rest at
    every waypoint (zero finite-difference velocity there)."""
    study = load_study(write_study_tmp(TRAJECTORIES))
    t, p = study.trajectories[0].sample()
    np.testing.assert_allclose(t, np.linspace(0, 10, 21))
    np.testing.assert_allclose(p[10], (START + np.array(TOWARDS_EXIT)) / 2)
    t, p = study.trajectories[1].sample()
    assert t[-1] == 12.0 and np.allclose(p[12], [80, 20, 4]) and np.allclose(p[-1], [80, 70, 10])
    # the quintic s(u) = 10 u^3 - 15 u^4 + 6 u^5 at u = 0.5 s / 6 s on the first segment
    u = 0.5 / 6
    assert p[1][0] == pytest.approx(20 + 60 * (10 * u**3 - 15 * u**4 + 6 * u**5), rel=1e-12)
    assert p[6][0] == pytest.approx(50.0)        # s(1/2) = 1/2


def write_study_tmp(trajectories):
    import tempfile
    from pathlib import Path

    tmp = Path(tempfile.mkdtemp())
    return write_study(tmp, dict(BASE, trajectories=trajectories))


@pytest.mark.slow
def test_speed_of_a_cable_whose_length_changes_linearly(trajectory_run):
    """Moving straight towards exit 1 at constant speed v, the massless cable 1 shortens at
    exactly v: speed_1 = -v, acceleration_1 = 0 (analytic case named by the issue)."""
    _, _, table = trajectory_run
    rows = table[(table.trajectory == "towards-exit-1") & (table.model == "straight")
                 & (table.design_id == 0)]
    v = np.linalg.norm(np.array(TOWARDS_EXIT) - START) / 10.0
    np.testing.assert_allclose(rows["speed_1"], -v, rtol=1e-9)
    np.testing.assert_allclose(rows["acceleration_1"], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.diff(rows["length_1"]), -v * 0.5, rtol=1e-9)


@pytest.mark.slow
def test_epsilon_and_omega_follow_their_definitions(trajectory_run):
    """Epsilon (Eq. 10) and omega (Eq. 11) of the paper, recomputed from the table's own
    tensions; defined on catenary rows only."""
    _, _, table = trajectory_run
    key = ["trajectory", "design_id", "t"]
    cat = table[table.model == "catenary"].set_index(key).sort_index()
    st = table[table.model == "straight"].set_index(key).sort_index()
    for i in range(1, 5):
        eps = 100 * (cat[f"tension_platform_{i}"] - st[f"tension_platform_{i}"]) \
            / st[f"tension_platform_{i}"]
        np.testing.assert_allclose(cat[f"epsilon_{i}"], eps, rtol=1e-12)
        omega = 100 * (cat[f"tension_exit_{i}"] - cat[f"tension_platform_{i}"]) \
            / cat[f"tension_platform_{i}"]
        np.testing.assert_allclose(cat[f"omega_{i}"], omega, rtol=1e-12)
        assert st[f"epsilon_{i}"].isna().all() and st[f"omega_{i}"].isna().all()


@pytest.mark.slow
def test_mcap_matches_the_parquet_table(trajectory_run):
    """Read back with the mcap library: one channel per (trajectory, design, model), the
    issue's topics, JSON schema/encoding, message counts, monotonic log times in ns from the
    path's start, values equal to the parquet table, null (not NaN) where a value is missing,
    provenance metadata and the study attached."""
    study, out, table = trajectory_run
    with open(out / "trajectories.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[JsonDecoder()])
        summary = reader.get_summary()
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) == {f"/{t['name']}/{d}/{m}" for t in TRAJECTORIES for d in (0, 1)
                               for m in ("catenary", "straight")}
        schema = next(iter(summary.schemas.values()))
        assert schema.encoding == "jsonschema"
        assert all(c.message_encoding == "json" for c in topics.values())
        assert summary.statistics.message_count == len(table)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        assert meta["provenance"]["study"] == study.name
        assert meta["provenance"]["sha256.study"]
        attachments = list(reader.iter_attachments())
        assert attachments[0].data == study.path.read_bytes()
        saw_null = False
        for traj in TRAJECTORIES:
            for design in (0, 1):
                for model in ("catenary", "straight"):
                    topic = f"/{traj['name']}/{design}/{model}"
                    rows = table[(table.trajectory == traj["name"]) & (table.design_id == design)
                                 & (table.model == model)]
                    msgs = list(reader.iter_decoded_messages(topics=[topic]))
                    assert len(msgs) == traj["samples"] == len(rows)
                    times = [m[2].log_time for m in msgs]
                    assert times == sorted(times) and times[0] == 0
                    assert times[-1] == round(rows["t"].iloc[-1] * 1e9)
                    for (_, _, _, dec), (_, row) in zip(msgs, rows.iterrows()):
                        assert dec["status"] == row["status"]
                        for i in range(4):
                            for stem in ("tension_platform", "tension_exit", "length",
                                         "stretched_length", "speed", "acceleration"):
                                v = row[f"{stem}_{i + 1}"]
                                if np.isnan(v):
                                    assert dec[stem][i] is None
                                    saw_null = True
                                else:
                                    assert dec[stem][i] == v
    assert saw_null          # the path that leaves the frame has infeasible samples


@pytest.mark.slow
def test_trajectory_parquet_columns(trajectory_run):
    """The issue's columns, with units in the field metadata."""
    import pyarrow.parquet as pq

    _, out, table = trajectory_run
    for col in ("trajectory", "design_id", "platform.mass", "model", "t", "x", "y", "z",
                "status", "feasible", "tension_platform_1", "tension_exit_4", "length_2",
                "stretched_length_2",
                "speed_3", "acceleration_1", "epsilon_1", "omega_4"):
        assert col in table.columns
    schema = pq.read_schema(out / "trajectories.parquet")
    assert schema.field("speed_1").metadata[b"unit"] == b"m/s"
    assert schema.field("acceleration_1").metadata[b"unit"] == b"m/s^2"
    assert schema.field("epsilon_1").metadata[b"unit"] == b"%"


@pytest.mark.slow
def test_trajectory_chunks_resume(trajectory_run, capsys):
    """A rerun skips the finished trajectory chunks too, and rebuilds identical outputs."""
    study, out, table = trajectory_run
    before = (out / "trajectories.mcap").read_bytes()
    run = run_study(study, out, workers=1)
    assert run.done == 0 and run.skipped == run.chunks
    pd.testing.assert_frame_equal(pd.read_parquet(out / "trajectories.parquet"), table)
    assert (out / "trajectories.mcap").read_bytes() == before


@pytest.mark.parametrize("traj, words", [
    ({"name": "a", "from": [0, 0, 0], "to": [1, 1, 1], "duration": 1}, "samples"),
    ({"name": "a", "from": [0, 0, 0], "to": [1, 1, 1], "duration": 1, "samples": 2},
     "samples must be >= 3"),
    ({"name": "a", "from": [0, 0, 0], "to": [1, 1, 1], "duration": 0, "samples": 5},
     "duration"),
    ({"name": "a", "from": [0, 0], "to": [1, 1, 1], "duration": 1, "samples": 5}, "from"),
    ({"name": "a", "waypoints": [[0, 0, 0, 0], [0, 1, 1, 1]], "samples": 5}, "t must increase"),
    ({"name": "a", "waypoints": [[0, 0, 0, 0]], "samples": 5}, "at least 2"),
    ({"name": "a", "waypoints": [[0, 0, 0, 0], [1, 1, 1, 1]], "from": [0, 0, 0],
      "samples": 5}, "cannot be combined"),
    ({"name": "a", "waypoints": [[0, 0, 0, 0], [1, 1, 1, 1]], "profile": "jerky",
      "samples": 5}, "profile"),
    ({"name": "a/b", "waypoints": [[0, 0, 0, 0], [1, 1, 1, 1]], "samples": 5}, "name"),
    ({"name": "a", "waypoints": [[0, 0, 0, 0], [1, 1, 1, 1]], "samples": 5, "speed": 3},
     "trajectories[0].speed"),
])
def test_bad_trajectories(tmp_path, capsys, traj, words):
    """Each bad trajectory key: one line naming it, exit code 2, nothing written."""
    path = write_study(tmp_path, trajectories=[traj])
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and "\n" not in err
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()
