"""The robot file's `environment` section: the floor, the clearance, the cable gap and obstacle
boxes.

Expected values here are the inputs themselves (a parsed section must give back what was
written) and the section's documented defaults (explorer/study/robot_file.py): no published
source is involved.
"""

import dataclasses
import json
import pickle

import numpy as np
import pytest
import yaml

from explorer.cli import main
from explorer.physics import Environment, Obstacle, Robot
from explorer.study.robot_file import environment_to_mapping, load_robot, robot_from_mapping
from explorer.study.spec import apply_design, load_study

from .conftest import CAMERA_ROBOT, ROOT

PITCH_ROBOT = ROOT / "configs" / "pitch_camera_4_cable.yaml"
PITCH_STUDY = ROOT / "studies" / "pitch_camera.yaml"
ROBOT = yaml.safe_load(CAMERA_ROBOT.read_text())
SECTION = {
    "floor": 0.0,
    "clearance": 1.0,
    "attachment_radius": 1.5,
    "obstacles": [{"name": "north-stand", "min": [0, -12, 0], "max": [125, 0, 18]},
                  {"name": "gantry", "min": [40, 40, 10], "max": [60, 50, 12]}],
}
STUDY = {
    "name": "env",
    "models": ["catenary"],
    "workspace": {"x": {"min": 20, "max": 80, "num": 2}, "y": {"min": 20, "max": 70, "num": 2},
                  "z": {"min": 2, "max": 18, "num": 2}},
}


def _robot_data(environment=None):
    data = json.loads(json.dumps(ROBOT))
    if environment is not None:
        data["environment"] = json.loads(json.dumps(environment))
    return data


def _write(tmp_path, robot_data, **study):
    robot = tmp_path / "robot.yaml"
    robot.write_text(yaml.safe_dump(robot_data, sort_keys=False))
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(dict(STUDY, robot=str(robot), **study), sort_keys=False))
    return path


def _refused(tmp_path, capsys, path):
    """`explorer check` and `explorer run` both exit 2 with one line and write nothing."""
    out = tmp_path / "out"
    errors = []
    for argv in (["check", str(path)], ["run", str(path), "--out", str(out)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and "Traceback" not in err
        errors.append(err)
    assert not out.exists()
    return errors[0]


def test_round_trip_of_the_example_section():
    """The documented example parses to the values written, and writing it back gives a
    mapping that parses to an equal environment."""
    env = robot_from_mapping(_robot_data(SECTION)).environment
    assert env.floor == 0.0 and env.clearance == 1.0 and env.attachment_radius == 1.5
    assert env.radius == 1.5
    assert env.names == ("north-stand", "gantry")
    np.testing.assert_array_equal(env.boxes, [[0, -12, 0, 125, 0, 18], [40, 40, 10, 60, 50, 12]])
    assert env.boxes.dtype == np.float64 and not env.boxes.flags.writeable
    back = environment_to_mapping(env)
    assert back == SECTION and yaml.safe_load(yaml.safe_dump(back)) == back
    assert robot_from_mapping(_robot_data(back)).environment == env
    assert environment_to_mapping(None) is None


def test_defaults_radius_follows_the_clearance_and_no_obstacles():
    """Without attachment_radius the exempt radius is the clearance; without obstacles the
    boxes are an empty (0, 6) array; without the section the robot has no environment."""
    env = robot_from_mapping(_robot_data({"floor": -1.5, "clearance": 2.0})).environment
    assert env.attachment_radius is None and env.radius == 2.0
    assert env.obstacles == () and env.names == ()
    assert env.boxes.shape == (0, 6) and env.down_reaching.shape == (0,)
    assert "attachment_radius" not in environment_to_mapping(env)
    assert env.cable_gap is None and "cable_gap" not in environment_to_mapping(env)
    assert robot_from_mapping(_robot_data()).environment is None
    assert robot_from_mapping(_robot_data() | {"environment": None}).environment is None


def test_round_trip_of_cable_gap():
    """A given cable_gap parses to the value written (0 included: touching is allowed),
    is written back, and re-reads to an equal environment."""
    for gap in (0.1, 0):
        section = dict(SECTION, cable_gap=gap)
        env = robot_from_mapping(_robot_data(section)).environment
        assert env.cable_gap == gap and isinstance(env.cable_gap, float)
        back = environment_to_mapping(env)
        assert back == section and yaml.safe_load(yaml.safe_dump(back)) == back
        assert robot_from_mapping(_robot_data(back)).environment == env
    assert Environment(floor=0.0, clearance=1.0, cable_gap=0.2) != Environment(floor=0.0,
                                                                               clearance=1.0)


def test_down_reaching():
    """An obstacle whose bottom is at or below the floor reaches down; one above does not."""
    env = Environment(floor=0.0, clearance=1.0, obstacles=(
        Obstacle("stand", [0, -12, 0], [125, 0, 18]),
        Obstacle("gantry", [40, 40, 10], [60, 50, 12]),
        Obstacle("pit", [0, 0, -3], [1, 1, 1])))
    np.testing.assert_array_equal(env.down_reaching, [True, False, True])


def test_environment_rides_with_the_robot():
    """The robot stays frozen, copies (dataclasses.replace) keep the environment, and robot
    and environment survive pickling (dask ships the robot to its workers)."""
    robot = load_robot(PITCH_ROBOT)
    assert robot.environment == Environment(floor=0.0, clearance=2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.environment = None
    assert dataclasses.replace(robot, platform_mass=30.0).environment is robot.environment
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.environment == robot.environment
    env = robot_from_mapping(_robot_data(SECTION)).environment
    assert pickle.loads(pickle.dumps(env)) == env and hash(pickle.loads(pickle.dumps(env))) \
        == hash(env)
    with pytest.raises(ValueError, match="environment must be an Environment"):
        dataclasses.replace(robot, environment={"floor": 0})


@pytest.mark.parametrize("kwargs, words", [
    (dict(floor="low", clearance=1.0), "environment.floor must be a finite number"),
    (dict(floor=float("nan"), clearance=1.0), "environment.floor must be a finite number"),
    (dict(floor=0.0, clearance=-1.0), "environment.clearance must be >= 0 m"),
    (dict(floor=0.0, clearance=1.0, attachment_radius=-0.5),
     "environment.attachment_radius must be >= 0 m"),
    (dict(floor=0.0, clearance=1.0, cable_gap=-0.1), "environment.cable_gap must be >= 0 m"),
    (dict(floor=0.0, clearance=1.0, cable_gap=float("inf")),
     "environment.cable_gap must be a finite number"),
    (dict(floor=0.0, clearance=1.0, obstacles=({"name": "a"},)),
     "environment.obstacles[0] must be an Obstacle"),
    (dict(floor=0.0, clearance=1.0, obstacles=(Obstacle("a", [0, 0, 0], [1, 1, 1]),
                                               Obstacle("a", [2, 2, 2], [3, 3, 3]))),
     "environment.obstacles[1] ('a'): name is used twice"),
])
def test_environment_refuses_bad_values(kwargs, words):
    """Environment's own validation names the key (for programmatic use)."""
    with pytest.raises(ValueError) as info:
        Environment(**kwargs)
    assert words in str(info.value)


@pytest.mark.parametrize("kwargs, words", [
    (dict(name="box", minimum=[0, 0, 5], maximum=[1, 1, 1]), "min must be <= max"),
    (dict(name="box", minimum=[0, 0], maximum=[1, 1, 1]), "min must be [x, y, z]"),
    (dict(name="", minimum=[0, 0, 0], maximum=[1, 1, 1]), "name must be a non-empty"),
])
def test_obstacle_refuses_bad_values(kwargs, words):
    """Obstacle's own validation names the box and the corner."""
    with pytest.raises(ValueError) as info:
        Obstacle(**kwargs)
    assert words in str(info.value)


def _box(**changes):
    return dict({"name": "north-stand", "min": [0, -12, 0], "max": [125, 0, 18]}, **changes)


@pytest.mark.parametrize("section, words", [
    ({"floor": 0.0, "clearance": -1.0}, "environment.clearance"),
    ({"floor": "ground", "clearance": 1.0}, "environment.floor"),
    ({"floor": 0.0, "clearance": 1.0, "attachment_radius": -2}, "environment.attachment_radius"),
    ({"floor": 0.0, "clearance": 1.0, "cable_gap": -0.1}, "environment.cable_gap"),
    ({"floor": 0.0, "clearance": 1.0, "cable_gap": "wide"}, "environment.cable_gap"),
    ({"floor": 0.0, "clearance": 1.0, "colour": "green"}, "environment.colour"),
    ({"clearance": 1.0}, "environment.floor"),
    ({"floor": 0.0}, "environment.clearance"),
    ([0.0, 1.0], "environment must be a mapping"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [_box(min=[200, -12, 0])]},
     "environment.obstacles[0] ('north-stand'): min must be <= max"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [{"name": "a", "min": [0, 0, 0]}]},
     "environment.obstacles[0].max"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [_box(), _box(name="b", max=[1, 2])]},
     "environment.obstacles[1].max"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [_box(min=[0, "x", 0])]},
     "environment.obstacles[0].min[1]"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [_box(), _box()]},
     "environment.obstacles[1] ('north-stand'): name is used twice"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": [_box(height=3)]},
     "environment.obstacles[0].height"),
    ({"floor": 0.0, "clearance": 1.0, "obstacles": {"name": "a"}}, "environment.obstacles"),
])
def test_bad_environment_exits_2_and_writes_nothing(tmp_path, capsys, section, words):
    """Each bad value of the section: exit code 2, one line naming the robot file and the
    key, no traceback, nothing written."""
    err = _refused(tmp_path, capsys, _write(tmp_path, _robot_data(section)))
    assert words in err and "robot.yaml" in err


def test_grid_over_clearance_is_applied_to_the_designs(tmp_path):
    """A grid over environment.clearance gives each design its clearance; an
    attachment_radius that was not given follows it, one that was given stays; the floor
    and the obstacles are kept."""
    section = {k: v for k, v in SECTION.items() if k != "attachment_radius"}
    study = load_study(_write(tmp_path, _robot_data(section),
                              grid={"environment.clearance": [0.5, 2.0, 3.0]}))
    assert study.n_designs == 3 and study.grid_units == {"environment.clearance": "m"}
    robots = [study.design_robot(d) for d in range(3)]
    assert [r.environment.clearance for r in robots] == [0.5, 2.0, 3.0]
    assert [r.environment.radius for r in robots] == [0.5, 2.0, 3.0]
    assert all(r.environment.obstacles == study.robot.environment.obstacles for r in robots)
    given = robot_from_mapping(_robot_data(SECTION))
    both = apply_design(given, {"environment.clearance": 4.0, "environment.floor": -1.0})
    assert both.environment.clearance == 4.0 and both.environment.radius == 1.5
    assert both.environment.floor == -1.0 and given.environment.clearance == 1.0


def test_grid_over_cable_gap_is_applied_to_the_designs(tmp_path):
    """A grid over environment.cable_gap gives each design its gap, on a robot file with or
    without one; the floor, clearance, radius and obstacles are kept."""
    for section in (SECTION, dict(SECTION, cable_gap=0.05)):
        study = load_study(_write(tmp_path, _robot_data(section),
                                  grid={"environment.cable_gap": [0.0, 0.1, 0.3]}))
        assert study.n_designs == 3 and study.grid_units == {"environment.cable_gap": "m"}
        robots = [study.design_robot(d) for d in range(3)]
        assert [r.environment.cable_gap for r in robots] == [0.0, 0.1, 0.3]
        kept = {"floor", "clearance", "attachment_radius", "obstacles"}
        for r in robots:
            assert all(getattr(r.environment, k) == getattr(study.robot.environment, k)
                       for k in kept)


def test_grid_over_negative_cable_gap_is_refused(tmp_path, capsys):
    """The grid key's limit (>= 0 m) comes from the schema."""
    path = _write(tmp_path, _robot_data(SECTION), grid={"environment.cable_gap": [0.1, -0.1]})
    assert "grid.environment.cable_gap[1] must be >= 0 m" in _refused(tmp_path, capsys, path)


def test_grid_over_cable_gap_needs_an_environment_section(tmp_path, capsys):
    """Like the other environment keys, a cable gap cannot be gridded without the section."""
    path = _write(tmp_path, _robot_data(), grid={"environment.cable_gap": [0.1]})
    err = _refused(tmp_path, capsys, path)
    assert "grid.environment.cable_gap" in err and "environment section" in err


def test_grid_over_negative_clearance_is_refused(tmp_path, capsys):
    """The grid key's limit (>= 0 m) comes from the schema."""
    path = _write(tmp_path, _robot_data(SECTION), grid={"environment.clearance": [1.0, -1.0]})
    assert "grid.environment.clearance[1] must be >= 0 m" in _refused(tmp_path, capsys, path)


def test_grid_over_floor_needs_an_environment_section(tmp_path, capsys):
    """A robot file without an environment section cannot have its floor gridded."""
    path = _write(tmp_path, _robot_data(), grid={"environment.floor": [0.0, 1.0]})
    err = _refused(tmp_path, capsys, path)
    assert "grid.environment.floor" in err and "environment section" in err


def test_shipped_pitch_camera_study_loads():
    """The shipped example reads its robot's environment (floor 0 m, clearance 2 m) and its
    designs are those the study file lists."""
    study = load_study(PITCH_STUDY)
    assert study.robot.environment == Environment(floor=0.0, clearance=2.0)
    assert study.n_designs == 8 and study.workspace.size == 400
    tallest = study.design_robot(study.n_designs - 1)
    assert tallest.exit_points[:, 2].max() == 40.0 and tallest.environment.clearance == 2.0
    assert isinstance(tallest, Robot)
