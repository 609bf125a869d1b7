"""Reference outputs: today's ``solve_tensions`` against the committed ones.

Source of the expected values: the committed files ``tests/data/reference/<robot>.parquet``,
written by ``python tests/data/make_reference.py`` at commit
7f4d68666cb1386432bb62d53231c504f1b34475 (before the point-mass and general kernels were
merged; each file records its commit in its metadata) for the camera robot, random 4-, 5- and
6-cable point-mass robots and the 8-cable rigid robot, inextensible and elastic, 1000 poses
each, every objective and both models (``tests/data/README.md``). Each case is re-solved here
with ``explorer.solve_tensions`` at the stored poses and compared by the rules of
``tests/data/reference_cases.py`` (the issue's): rows ok in both agree to 1e-7 (tensions
relative to the pose's largest tension, + 1e-9 N; lengths relative; lowest points relative to
max(|z|, 1 m)); ``min-max`` on its largest tension only (its distribution is not unique); at
most max(1, ceil(1e-4 N)) status flips per N-pose case, each involving ``not-converged`` or
at a feasibility boundary (the stored status is found within 1e-2 m / rad of the pose).
"""

import pytest

from tests.data import reference_cases as rc

CASES = [(robot, objective, model) for robot in rc.ROBOTS for objective in rc.OBJECTIVES
         for model in rc.MODELS]


@pytest.fixture(scope="module")
def references():
    """Robot name -> (Robot, stored DataFrame, metadata), loaded once."""
    return {}


def _reference(references, name):
    if name not in references:
        case = rc.ROBOTS[name]
        df, meta = rc.load_reference(rc.REFERENCE_DIR, name)
        references[name] = (case.build(), df, meta)
    return references[name]


@pytest.mark.parametrize("name", list(rc.ROBOTS))
def test_reference_robot_unchanged(references, name):
    """The robot rebuilt from the case definitions (files, seeds) is the one the reference
    was solved for, number for number, and the stored file holds every case."""
    robot, df, meta = _reference(references, name)
    assert rc.check_robot_numbers(rc.ROBOTS[name], robot, meta) == []
    assert meta["n_poses"] == 1000
    counts = df.groupby(["objective", "model"]).size()
    assert len(counts) == len(rc.OBJECTIVES) * len(rc.MODELS)
    assert set(counts) == {meta["n_poses"]}


@pytest.mark.parametrize("name, objective, model", CASES,
                         ids=[f"{r}-{o}-{m}" for r, o, m in CASES])
def test_reference_outputs(references, name, objective, model):
    robot, df, meta = _reference(references, name)
    c = rc.compare_case(robot, df, objective, model, name)
    problems = c.problems()
    flips = "\n".join(f"  flip: {f}" for f in c.flips)
    assert not problems, (f"{c.label} against commit {meta['git_commit'][:12]}:\n  "
                          + "\n  ".join(problems) + (f"\nall flips:\n{flips}" if flips else ""))
