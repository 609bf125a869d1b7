"""min-max reaches the least largest tension where the epigraph barrier stops above it.

The barrier (explorer/solvers/_min_max.py) stops at a KKT point of a problem that is not
convex, which on 5- and 6-cable point-mass robots was up to 54 % above the least largest
tension; the kernel checks its answer with one bracket step (tolerances.MINMAX_CHECK,
docs/physics.md §5). Sources: the committed reference file (tests/data/reference/
random-5.parquet) for the pose and its stored value, the public cable physics
(``explorer.physics.cable_state``) for feasibility, and a slow multistart search
(tests/oracles.py ``min_max_search``) for the least value.
"""

import numpy as np
import pytest

from explorer import solve_tensions
from tests.data import reference_cases as rc
from tests.oracles import PoseProblem, min_max_search


def _stored_pose(name, pose):
    df, _ = rc.load_reference(rc.REFERENCE_DIR, name)
    row = df[(df["objective"] == "min-max") & (df["model"] == "catenary") & (df["pose"] == pose)]
    largest = max(np.max(row[[f"tension_platform_{i}" for i in range(1, 6)]].to_numpy()),
                  np.max(row[[f"tension_exit_{i}" for i in range(1, 6)]].to_numpy()))
    return row[["x", "y", "z"]].to_numpy(float)[0], float(largest)


@pytest.mark.parametrize("key", list(rc.CORRECTIONS))
def test_corrected_reference_values_are_attained(key):
    """Each corrected reference value is the largest tension of a distribution that the
    public cable physics confirms: equilibrium to 1e-9 of the weight, every cable's smallest
    tension >= T_min and largest <= T_max; and it is at least 1 % below the stored value, so
    the stored one was not the least."""
    name, objective, model, pose = key
    value, _ = rc.CORRECTIONS[key]
    robot = rc.ROBOTS[name].build()
    p, stored = _stored_pose(name, pose)
    res = solve_tensions(robot, p, objective=objective, model=model)
    assert res.status[0] == 0
    problem = PoseProblem(robot, p)
    x = problem.chord_from_horizontal(res.horizontal[0])
    s = problem.state(x)
    assert np.max(np.abs(problem.c(x))) <= 1e-9 * np.max(np.abs(problem.W))
    assert np.all(s.tension_lowest >= robot.min_tension * (1 - 1e-9))
    top = np.maximum(s.tension_platform, s.tension_exit)
    assert np.all(top <= robot.max_tension * (1 + 1e-9))
    assert top.max() == pytest.approx(value, rel=1e-7)
    assert value < 0.99 * stored


@pytest.mark.slow
@pytest.mark.parametrize("name, n, pose", [("random-5", 1000, 760), ("random-6", 5000, 4664)])
def test_min_max_not_above_a_multistart_search(name, n, pose):
    """At two poses where the barrier stopped 12 % and 35 % above the least largest tension
    (random-5 reference pose 760; random-6, pose 4664 of draw_poses(case, 5000)), the
    answer is within MINMAX_CHECK (1e-3) of the best of a 24-start SLSQP search."""
    case = rc.ROBOTS[name]
    robot = case.build()
    p = rc.draw_poses(case, n, robot)[pose]
    res = solve_tensions(robot, p, objective="min-max")
    assert res.status[0] == 0
    ours = max(res.tension_platform[0].max(), res.tension_exit[0].max())
    best = min_max_search(PoseProblem(robot, p), starts=24)
    assert np.isfinite(best)
    assert ours <= best * (1 + 1e-3)


def test_check_keeps_the_environments_bounds():
    """The check and the bracket keep the lower ends that the floor's clearance raised
    (docs/physics.md §9): on 2,000 camera poses (explorer.benchmarks.uniform_poses) with a
    floor at 0 and 1 m clearance, min-max is ok wherever min-variance is (both solve the
    same feasible set) and every ok answer keeps every cable 1 m clear (to 1e-6 m)."""
    from dataclasses import replace

    from explorer import load_robot
    from explorer.benchmarks import _environments, uniform_poses

    robot = replace(load_robot(rc.CAMERA_ROBOT_FILE), environment=None)
    floor = next(e for label, e in _environments().items() if "boxes" not in label)
    robot = replace(robot, environment=floor)
    poses = uniform_poses(2_000)
    mv = solve_tensions(robot, poses)
    mm = solve_tensions(robot, poses, objective="min-max")
    assert np.array_equal(mm.status == 0, mv.status == 0)
    ok = mm.status == 0
    assert np.all(mm.clearance[ok] >= 1.0 - 1e-6)
