"""Write the reference outputs of ``explorer.solve_tensions`` (tests/data/reference/).

Usage::

    python tests/data/make_reference.py [--poses N] [--out DIR]

(default 1000 poses per case, default DIR ``tests/data/reference/``). The script imports the
``explorer`` package of the checkout it lives in (it puts the repository root first on
``sys.path`` and refuses to run if ``explorer`` is found elsewhere), and refuses to run when
``explorer/`` has uncommitted changes (``--allow-dirty`` overrides; the metadata then says
so), so that the recorded commit is the code that made the numbers.

How the committed files were made
---------------------------------
``python tests/data/make_reference.py`` (1000 poses) at commit
7f4d68666cb1386432bb62d53231c504f1b34475 (the main branch of 2026-12-14, before the
point-mass and general kernels were merged), numpy 2.4.6, numba 0.68.1, Python 3.11, on
x86-64 Linux. Every file records ``git rev-parse HEAD``, the versions, the recipe below and
the robot's numbers in its parquet schema metadata (key ``explorer.reference``, JSON).

Robots (definitions in ``reference_cases.py``, :data:`ROBOTS`):

``camera``
    ``tests/data/liu_qiu_2015_camera_robot.yaml`` (a copy of
    ``configs/liu_qiu_2015_camera_robot.yaml``): poses uniform in x in [-5, 105],
    y in [-5, 95], z in [-2, 25] m, seed 20151, so that some poses lie outside the frame or
    above the exits (``infeasible-reach``) or beyond the bounds (``infeasible-bounds``).
``random-4``, ``random-5``, ``random-6``
    point-mass robots with 4, 5, 6 cables: ``random_robot(numpy.random.default_rng(s), m)``
    with s = 401, 514, 628 (``random_robot`` is a verbatim copy of
    ``tests/conftest.random_robot``: exits on a jittered ring, mass, density, min and max
    tension drawn too; the seeds are those of 400-439, 500-539, 600-639 with the most ``ok``
    poses, min-variance catenary, in the box: 28 %, 23 %, 26 %, the rest mostly
    ``infeasible-reach``, 10-12 % ``infeasible-bounds``); poses uniform in the exits'
    horizontal bounding box grown by 5 m on every side, z from 0 to the highest exit + 5 m,
    seeds 40401, 50501, 60601.
``rigid-8-inextensible``, ``rigid-8-elastic``
    ``tests/data/field_robot_8_cable_rigid.yaml`` (the retired layout, the 8-cable robot
    ``configs/`` shipped then), with ``cable_stiffness`` replaced by inf
    (as ``explorer/benchmarks.py:_rigid_rows`` does), and as in the file (EA = 2.6e6 N);
    poses in the box of ``explorer.benchmarks.rigid_poses`` (x in [-24, 24], y in [-15, 15],
    z in [2, 20] m, roll, pitch, yaw in [-0.1, 0.1] rad), seeds 8801 and 8802.

Poses are one ``numpy.random.default_rng(seed).uniform(low, high, size=(N, k))`` draw (row by
row, so a 10^5-pose draw starts with the 10^3 committed poses; ``rigid_poses`` draws column
by column, so its poses are not these, only its box is). Every robot is solved with
``explorer.solve_tensions(robot, poses, objective=o, model=m)`` (method ``newton-kkt``, its
default iteration cap) for o in min-variance, min-norm, mid-range, min-max and m in
catenary, straight.

Files: ``<robot>.parquet``, zstd (level 12), one row per (objective, model, pose): columns
``objective, model, pose`` (the pose's index in the draw), ``x, y, z`` (and ``roll, pitch,
yaw`` for the rigid robot) [m, rad], ``status`` (name), ``iterations``, ``residual`` [N] and
per cable i = 1..m ``horizontal_i, vertical_i, tension_platform_i, tension_exit_i`` [N],
``length_i, stretched_length_i, lowest_z_i`` [m], as ``TensionResult`` holds them (NaN on
rows that are not ``ok``).
"""

from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(1, str(HERE))

import reference_cases as rc  # noqa: E402


def base_metadata(allow_dirty: bool) -> dict:
    """Commit, versions and the generator of a reference run; refuses foreign code."""
    import explorer
    from explorer.provenance import versions

    where = Path(explorer.__file__).resolve()
    if rc.ROOT not in where.parents:
        raise SystemExit(f"explorer is imported from {where}, not from {rc.ROOT}")
    git = rc.git_state()
    if git["explorer_modified"] and not allow_dirty:
        raise SystemExit("explorer/ has uncommitted changes: the commit would not say what "
                         "made the numbers (--allow-dirty to write anyway)")
    return {"git_commit": git["commit"], "explorer_modified": git["explorer_modified"],
            "generator": "tests/data/make_reference.py", "versions": versions(),
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "method": "newton-kkt"}


def generate(out: Path, n_poses: int, allow_dirty: bool = False, robots=None) -> list[Path]:
    """Write one parquet file per robot into ``out``; return the paths."""
    meta = base_metadata(allow_dirty)
    paths = []
    for name in robots or rc.ROBOTS:
        path = rc.write_robot(rc.ROBOTS[name], n_poses, out, meta)
        print(f"{path}: {path.stat().st_size / 1e6:.2f} MB", flush=True)
        paths.append(path)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000, help="poses per case (1000)")
    parser.add_argument("--out", type=Path, default=rc.REFERENCE_DIR,
                        help="output folder (tests/data/reference/)")
    parser.add_argument("--allow-dirty", action="store_true",
                        help="write even if explorer/ has uncommitted changes")
    parser.add_argument("--robot", action="append", choices=list(rc.ROBOTS),
                        help="only this robot (repeatable; default all)")
    args = parser.parse_args(argv)
    generate(args.out, args.poses, args.allow_dirty, args.robot)


if __name__ == "__main__":
    main()
