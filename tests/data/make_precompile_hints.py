"""Record explorer/solvers/_precompile_hints.json: the callees each kernel family compiles.

Run from the repository root, after a change to the solver kernels::

    python tests/data/make_precompile_hints.py

Each case (a robot file of ``configs/``, with or without its environment, an objective) is
solved on two poses in a fresh process with an empty numba cache (``NUMBA_CACHE_DIR`` a new
folder) and no compile helper (``EXPLORER_COMPILE_HELPER=0``), listening to numba's
``numba:compile`` events. The explorer functions that the pose loop
(``explorer.solvers._kernel._solve_poses``) compiles directly are recorded in the order
it reaches them, with their argument types and compile time (seconds, inclusive, on this
machine), under the family's key (:func:`explorer.solvers.precompile.family_key`). Callees
whose argument types :func:`explorer.solvers.precompile.describe_type` cannot describe are
left out. Two cases run at a time; about 5 minutes on two cores.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ("liu_qiu_2015_camera_robot.yaml", "pitch_camera_4_cable.yaml",
          "field_robot_8_cable_crossed.yaml")
#: every study's objective, and min-max
OBJECTIVES = ("min-variance", "min-max")


def record(robot_file: str, environment: bool, objective: str) -> tuple[str, list]:
    """Compile one case's family in this process (empty cache); return its key and callees."""
    from dataclasses import replace

    import numpy as np
    from numba.core import event

    from explorer.solvers import solve_tensions
    from explorer.solvers.precompile import describe_type
    from explorer.study import load_robot

    robot = load_robot(ROOT / "configs" / robot_file)
    if not environment:
        robot = replace(robot, environment=None)
    events = []

    class Listener(event.Listener):
        def on_start(self, ev):
            events.append((time.perf_counter(), ev))

        def on_end(self, ev):
            events.append((time.perf_counter(), ev))

    event.register("numba:compile", Listener())
    centre = robot.exit_points.mean(axis=0)
    poses = np.array([[centre[0], centre[1], 0.5 * centre[2]],
                      [centre[0] + 1.0, centre[1] - 1.0, 0.4 * centre[2]]])
    if robot.rigid:
        poses = np.hstack([poses, np.zeros((2, 3))])
    solve_tensions(robot, poses, objective=objective)
    key, callees, stack = None, [], []
    for stamp, ev in events:
        function = ev.data["dispatcher"].py_func
        if ev.is_start:
            stack.append((stamp, function, tuple(ev.data["args"])))
            continue
        start, function, args = stack.pop()
        if function.__qualname__ == "_solve_poses":
            key = str(args)
        elif (len(stack) == 1 and stack[0][1].__qualname__ == "_solve_poses"
              and function.__module__.startswith("explorer.")
              and "<locals>" not in function.__qualname__):
            try:
                types = [describe_type(t) for t in args]
            except ValueError:
                continue
            callees.append([function.__module__, function.__qualname__, types,
                            round(stamp - start, 3)])
    return key, callees


def _case(case) -> tuple[str, list]:
    with tempfile.TemporaryDirectory() as cache:
        done = subprocess.run([sys.executable, __file__, "--case", *case], check=True,
                              capture_output=True, text=True, cwd=ROOT,
                              env={**os.environ, "NUMBA_CACHE_DIR": cache,
                                   "EXPLORER_COMPILE_HELPER": "0"})   # records alone
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    """Record every case; write the hints file."""
    cases = [(robot, str(env), objective) for robot in ROBOTS for env in (True, False)
             for objective in OBJECTIVES]
    with ThreadPoolExecutor(2) as pool:
        found = dict(pool.map(_case, cases))
    out = ROOT / "explorer" / "solvers" / "_precompile_hints.json"
    out.write_text(json.dumps(dict(sorted(found.items())), indent=0) + "\n")
    print(f"{out}: {len(found)} families from {len(cases)} cases")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--case"]:
        robot_file, env, objective = sys.argv[2:5]
        print(json.dumps(record(robot_file, env == "True", objective)))
    else:
        main()
