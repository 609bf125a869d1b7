"""`explorer solve`: the parquet contract and bad input (exit code 2, one line, nothing written)."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from explorer.cli import main
from explorer.storage import read_table

from .conftest import CAMERA_ROBOT, PAPER_PATH

ROBOT = yaml.safe_load(CAMERA_ROBOT.read_text())


def _write_robot(tmp_path, data, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if name.endswith(".yaml") else json.dumps(data))
    return path


def test_solve_writes_the_contract(tmp_path):
    """Columns, order, units and input order of the output parquet (the issue's contract; the
    clearance issues' limit, limit_cable, cable_gap and clearance_i, NaN without an environment)."""
    out = tmp_path / "path.parquet"
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(PAPER_PATH), "--out", str(out)]) == 0
    table = pd.read_parquet(out)
    expected = ["x", "y", "z", "status", "feasible", "residual", "iterations", "limit",
                "limit_cable", "cable_gap"]
    for stem in ("horizontal", "vertical", "tension_platform", "tension_exit", "length",
                 "lowest_z", "stretched_length", "clearance"):
        expected += [f"{stem}_{i}" for i in range(1, 5)]
    assert list(table.columns) == expected
    poses = pd.read_csv(PAPER_PATH)
    np.testing.assert_array_equal(table[["x", "y", "z"]].to_numpy(), poses[["x", "y", "z"]])
    assert set(table["status"]) == {"ok"} and table["feasible"].all()
    assert set(table["limit"]) == {"none"} and (table["limit_cable"] == 0).all()
    assert table[[f"clearance_{i}" for i in range(1, 5)]].isna().all().all()
    assert table["cable_gap"].isna().all()
    schema = pq.read_schema(out)
    assert schema.field("tension_exit_3").metadata[b"unit"] == b"N"
    assert schema.field("length_1").metadata[b"unit"] == b"m"
    assert schema.field("x").metadata[b"unit"] == b"m"
    assert read_table(out).shape == table.shape
    # the first pose: the engine's value for the paper's start pose (tests/test_solver.py)
    assert table["tension_platform_1"].iloc[0] == pytest.approx(934.02326528, rel=1e-9)


def test_file_holds_the_solver_arrays_and_compresses_what_compresses(tmp_path):
    """Every column of the written file equals the solver's array bit for bit (the columns are
    cut from one transposed copy, explorer.storage.parquet.by_column); where every row is ok
    the continuous solver columns are stored uncompressed, the others with snappy, and where
    one is not (NaN in those columns, which snappy shrinks) every column with snappy
    (write_parquet's rule)."""
    from explorer.solvers import solve_tensions
    from explorer.solvers.result import PER_CABLE
    from explorer.study import load_robot

    out = tmp_path / "path.parquet"
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(PAPER_PATH), "--out", str(out)]) == 0
    table = pd.read_parquet(out)
    poses = pd.read_csv(PAPER_PATH)[["x", "y", "z"]].to_numpy()
    result = solve_tensions(load_robot(CAMERA_ROBOT), poses)
    for k, axis in enumerate("xyz"):
        np.testing.assert_array_equal(table[axis], result.poses[:, k])
    for stem, (attr, _, _) in PER_CABLE.items():
        for i in range(4):
            np.testing.assert_array_equal(table[f"{stem}_{i + 1}"], getattr(result, attr)[:, i])
    group = pq.ParquetFile(out).metadata.row_group(0)
    codecs = {group.column(j).path_in_schema: group.column(j).compression
              for j in range(group.num_columns)}
    plain = {name for name in codecs
             if name.rsplit("_", 1)[0] in ("horizontal", "vertical", "tension_platform",
                                           "tension_exit", "length", "stretched_length")}
    assert len(plain) == 24 and table["feasible"].all()
    assert {codecs[name] for name in plain} == {"UNCOMPRESSED"}
    assert {codecs[name] for name in set(codecs) - plain} == {"SNAPPY"}
    unreachable = tmp_path / "far.csv"                  # the last pose 500 m up: not ok
    pd.DataFrame(np.vstack([poses, [[50.0, 45.0, 500.0]]]), columns=list("xyz")).to_csv(
        unreachable, index=False)
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(unreachable), "--out",
                 str(out)]) == 0
    assert not pd.read_parquet(out)["feasible"].iloc[-1]
    group = pq.ParquetFile(out).metadata.row_group(0)
    assert {group.column(j).compression for j in range(group.num_columns)} == {"SNAPPY"}


def test_json_robot_file_loads_the_same(tmp_path):
    """JSON is YAML too: the same robot written as JSON gives the same answers."""
    a, b = tmp_path / "a.parquet", tmp_path / "b.parquet"
    robot_json = _write_robot(tmp_path, ROBOT, "robot.json")
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(PAPER_PATH), "--out", str(a)]) == 0
    assert main(["solve", str(robot_json), "--poses", str(PAPER_PATH), "--out", str(b)]) == 0
    pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b))


def test_table_without_out(capsys):
    """Without --out a readable table is printed, with units in the headers."""
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(PAPER_PATH), "--model",
                 "straight"]) == 0
    text = capsys.readouterr().out
    assert "T_platform_1 [N]" in text and "ok" in text and "more rows" in text


def test_parquet_poses_and_other_options(tmp_path):
    """Poses from parquet; the paper's method reports its residual."""
    poses = tmp_path / "poses.parquet"
    pd.read_csv(PAPER_PATH).to_parquet(poses)
    out = tmp_path / "lq.parquet"
    assert main(["solve", str(CAMERA_ROBOT), "--poses", str(poses), "--method", "liu-qiu-2015",
                 "--objective", "min-variance", "--out", str(out)]) == 0
    table = pd.read_parquet(out)
    assert table["status"].iloc[0] == "diverged"
    assert table.loc[table["feasible"], "residual"].min() > 1e-6


def _bad(tmp_path, capsys, robot=None, poses=None, extra=()):
    out = tmp_path / "out.parquet"
    argv = ["solve", str(robot or CAMERA_ROBOT), "--poses", str(poses or PAPER_PATH),
            "--out", str(out), *extra]
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert "\n" not in err and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob(".out.parquet*"))
    return err


def _robot_with(tmp_path, change):
    data = json.loads(json.dumps(ROBOT))
    change(data)
    return _write_robot(tmp_path, data)


@pytest.mark.parametrize("change, words", [
    (lambda d: d["cable"].update(densty=0.1), "cable.densty"),
    (lambda d: d.update(colour="red"), "colour"),
    (lambda d: d["platform"].update(mass=-50), "platform.mass"),
    (lambda d: d["platform"].update(mass=0), "platform.mass"),
    (lambda d: d["cable"].update(density=0), "cable.density"),
    (lambda d: d["cable"].update(max_tension=5.0), "cable.max_tension"),
    (lambda d: d.update(exits=d["exits"][:2]), "at least 3"),
    (lambda d: d["exits"].__setitem__(1, [100, 0]), "exits[1]"),
    (lambda d: d["exits"].__setitem__(2, [100, "ninety", 23]), "exits[2][1]"),
    (lambda d: d["cable"].pop("min_tension"), "cable.min_tension"),
    (lambda d: d.update(gravity=float("nan")), "gravity"),
    # a designer's review: an exit 5 m under the floor passed, and every pose then failed
    (lambda d: (d["exits"].__setitem__(0, [0, 0, -5]),
                d.update(environment={"floor": 0.0, "clearance": 0.5})),
     "exits[0] is at z = -5 m, not above environment.floor (0 m)"),
])
def test_bad_robot_file(tmp_path, capsys, change, words):
    """Each bad robot gets a one-line message naming the key, exit code 2, nothing written."""
    err = _bad(tmp_path, capsys, robot=_robot_with(tmp_path, change))
    assert words in err and "robot.yaml" in err


def test_broken_yaml_names_the_line(tmp_path, capsys):
    """A YAML syntax error names the file and its line."""
    path = tmp_path / "robot.yaml"
    path.write_text("name: x\nplatform:\n  mass: [50\ncable: {}\n")
    err = _bad(tmp_path, capsys, robot=path)
    assert "robot.yaml" in err and "line" in err


def test_a_key_given_twice_names_both_lines(tmp_path, capsys):
    """A key given twice in one mapping is refused, naming the key and both lines (a
    designer's review: PyYAML kept the second gravity, 98 m/s^2, and said nothing)."""
    path = tmp_path / "robot.yaml"
    text = yaml.safe_dump(ROBOT, sort_keys=False)
    assert text.startswith("name:") and "\ngravity:" in text
    path.write_text(text.replace("\ngravity:", "\ngravity: 98\ngravity:", 1))
    line = text.splitlines().index(next(t for t in text.splitlines()
                                        if t.startswith("gravity:"))) + 1
    err = _bad(tmp_path, capsys, robot=path)
    assert "robot.yaml" in err and "key 'gravity' given twice" in err
    assert f"line {line + 1}" in err and f"first on line {line}" in err
    flow = tmp_path / "flow.yaml"
    flow.write_text("{name: a, name: b}\n")                     # flow style, one line
    assert "key 'name' given twice" in _bad(tmp_path, capsys, robot=flow)


def test_yaml_merge_keys_may_be_overridden():
    """A merged mapping's keys (<<) may be given again: that is what a merge is for, also
    where a merged mapping merges in turn and is used again by alias; a second << in one
    mapping is refused (PyYAML keeps the last, dropping the first's keys; a review)."""
    from explorer.study.robot_file import _Loader

    def load(text):
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass

    assert load("base: &b {p: 1, q: 2}\nx:\n  <<: *b\n  p: 5\n")["x"] == {"p": 5, "q": 2}
    nested = load("b: &b {p: 1}\ny: {<<: &x {<<: *b, p: 5}}\nz: *x\n")
    assert nested["y"] == nested["z"] == {"p": 5}
    assert load("a: &a {p: 1}\nb: &b {q: 2}\nc: {<<: [*a, *b]}\n")["c"] == {"p": 1, "q": 2}
    with pytest.raises(yaml.YAMLError, match="'<<' given twice"):
        load("a: &a {p: 1}\nb: &b {q: 2}\nc: {<<: *a, <<: *b}\n")


def test_missing_files(tmp_path, capsys):
    """A missing robot or poses file is named."""
    assert "nope.yaml" in _bad(tmp_path, capsys, robot=tmp_path / "nope.yaml")
    assert "nope.csv" in _bad(tmp_path, capsys, poses=tmp_path / "nope.csv")


@pytest.mark.parametrize("text, words", [
    ("x,y\n1,2\n", "missing column"),
    ("x,y,z\n1,2,3\n4,abc,6\n", "row 2"),
    ("x,y,z\n1,2,\n", "row 1"),
    ("x,y,z\n", "no poses"),
])
def test_bad_poses(tmp_path, capsys, text, words):
    """A malformed point names the file and the row."""
    poses = tmp_path / "poses.csv"
    poses.write_text(text)
    err = _bad(tmp_path, capsys, poses=poses)
    assert words in err and "poses.csv" in err


def test_console_script_prints_no_traceback(tmp_path):
    """The installed console script turns bad input into one line and exit code 2."""
    result = subprocess.run([sys.executable, "-m", "explorer.cli", "solve",
                             str(tmp_path / "missing.yaml"), "--poses", str(PAPER_PATH)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("explorer: error:")
    assert "Traceback" not in result.stderr


def test_reader_refuses_unknown_format_versions(tmp_path):
    """The reader refuses a format version it does not know (OpenMDAO's recorder habit)."""
    import pyarrow as pa

    path = tmp_path / "future.parquet"
    pq.write_table(pa.table({"x": [1.0]}).replace_schema_metadata(
        {b"explorer.format_version": b"99"}), path)
    from explorer.errors import InputError

    with pytest.raises(InputError, match="format version 99"):
        read_table(path)


def test_per_cable_ropes(tmp_path, capsys):
    """`cable` as a list, one rope per exit: equal ropes give the same answers as the single
    mapping; a heavier rope on cable 3 changes its tensions; a wrong count is refused."""
    from explorer import load_robot, solve_tensions

    data = json.loads(json.dumps(ROBOT))
    rope = data["cable"]
    data["cable"] = [dict(rope) for _ in range(4)]
    same = load_robot(_write_robot(tmp_path, data, "same.yaml"))
    base = load_robot(CAMERA_ROBOT)
    poses = pd.read_csv(PAPER_PATH)[["x", "y", "z"]].to_numpy()
    np.testing.assert_array_equal(solve_tensions(same, poses).tension_exit,
                                  solve_tensions(base, poses).tension_exit)
    data["cable"][2]["density"] = 0.6
    heavy = load_robot(_write_robot(tmp_path, data, "heavy.yaml"))
    assert list(heavy.cable_density) == [0.188, 0.188, 0.6, 0.188]
    res = solve_tensions(heavy, poses)
    assert np.all(res.status == 0)
    w = heavy.weight_per_length
    rise = heavy.exit_points[2, 2] - poses[:, 2]
    np.testing.assert_allclose(res.tension_exit[:, 2] - res.tension_platform[:, 2], w[2] * rise)
    data["cable"] = data["cable"][:3]
    err = _bad(tmp_path, capsys, robot=_write_robot(tmp_path, data, "robot.yaml"))
    assert "3 ropes for 4 exits" in err
    data["cable"] = [dict(rope) for _ in range(4)]
    data["cable"][1]["density"] = -1
    err = _bad(tmp_path, capsys, robot=_write_robot(tmp_path, data, "robot.yaml"))
    assert "cable[1].density" in err


def test_messages_print_plain_numbers(tmp_path, capsys):
    """A bad value given as a numpy array or scalar is printed as plain numbers (0.2,
    [0.2, 0.3]), never as array([...]) or np.float64(...)."""
    from explorer.physics import Robot

    base = dict(exit_points=[[0, 0, 10], [10, 0, 10], [10, 10, 10], [0, 10, 10]],
                platform_mass=1.0, cable_density=0.1, min_tension=0.0, max_tension=1e4)
    with pytest.raises(ValueError) as info:
        Robot(**dict(base, cable_density=np.array([-0.2, 0.1, 0.1, 0.1])))
    assert "array(" not in str(info.value)
    assert str(info.value) == "cable.density must be > 0 kg/m, got [-0.2, 0.1, 0.1, 0.1]"
    for change in (dict(min_tension=np.array([-1.0, 0.0, 0.0, 0.0])),
                   dict(min_tension=np.full(4, 10.0), max_tension=np.full(4, 5.0)),
                   dict(cable_stiffness=np.array([-1.0, 1e6, 1e6, 1e6])),
                   dict(cable_density=np.full(4, np.nan)),
                   dict(platform_mass=np.float64(-2.0)), dict(gravity=np.float64(0.0))):
        with pytest.raises(ValueError) as info:
            Robot(**dict(base, **change))
        assert "array(" not in str(info.value) and "np." not in str(info.value)
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y,z\n1,2,\n")
    err = _bad(tmp_path, capsys, poses=poses)
    assert "z = nan" in err and "np." not in err


def test_interrupted_runs_quiet_the_loggers_distributed_configures():
    """After a signal, no dask, tornado or asyncio log reaches the terminal, including the
    loggers to which distributed's own logging configuration gives a level (its config.py:
    ``tornado.application`` ERROR, ``distributed.client`` WARNING). CI once failed on the
    former: a SIGTERM landed as distributed's ``sync`` began, and its cancel callback logged a
    NameError traceback through ``tornado.application``, whose level the handler, which only
    set ``tornado``, had left at ERROR. Run in a subprocess: logger levels are global."""
    code = ("import logging, distributed\n"
            "from explorer._quiet import quiet_dask_logs\n"
            "names = ['tornado.application', 'distributed.client', 'distributed.scheduler',"
            " 'asyncio']\n"
            "before = [logging.getLogger(n).isEnabledFor(logging.ERROR) for n in names]\n"
            "quiet_dask_logs()\n"
            "after = [logging.getLogger(n).isEnabledFor(logging.ERROR) for n in names]\n"
            "print(before, after)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split("] [")
    assert out[0] == "[True, True, True, True"
    assert out[1].strip() == "False, False, False, False]"


def test_an_in_process_run_gives_the_loggers_their_levels_back(tmp_path, monkeypatch):
    """A caller of main() in a process that goes on (a script, a notebook) keeps its logging:
    the interrupt handler's quieting (test above) is undone when main() returns, here after
    a KeyboardInterrupt that the SIGINT handler raised (a review found asyncio, tornado's
    and distributed's loggers left at CRITICAL for the rest of the session)."""
    import logging
    import signal

    import explorer.cli as cli

    names = ["asyncio", "tornado.application", "distributed.client"]
    logging.getLogger("distributed.client").setLevel(logging.WARNING)
    before = [logging.getLogger(n).level for n in names]

    def interrupted(args):
        signal.raise_signal(signal.SIGINT)          # the handler quiets, then raises
        raise AssertionError("not interrupted")

    monkeypatch.setattr(cli, "_parser", lambda: _one_command(interrupted))
    # Python's own Ctrl-C, as in a terminal: main() keeps a SIGINT that is ignored (a
    # shell's background job) ignored, and installs no handler then
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert main(["go"]) == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert [logging.getLogger(n).level for n in names] == before


def _one_command(handler):
    import argparse

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(required=True)
    sub.add_parser("go").set_defaults(handler=handler)
    return parser
