"""``explorer bench``: the engine's speed, printed as a table (never a timed test)."""

from __future__ import annotations

import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

# The workspace box for the camera robot [m]
BOX = {"x": (15.0, 85.0), "y": (15.0, 75.0), "z": (2.0, 19.0)}


def _environments():
    """Return the camera robot's bench environments (docs/physics.md §9).

    A floor at z = 0 with 1 m clearance; then also a camera tower standing on the floor by
    the east edge and a scoreboard hanging over the north side (an overhanging box).
    """
    from .physics.robot import Environment, Obstacle

    floor = Environment(floor=0.0, clearance=1.0)
    boxes = Environment(floor=0.0, clearance=1.0, obstacles=(
        Obstacle("camera-tower", np.array([90.0, 40.0, 0.0]), np.array([95.0, 45.0, 12.0])),
        Obstacle("scoreboard", np.array([45.0, 85.0, 10.0]), np.array([55.0, 88.0, 16.0]))))
    return {"floor 0 m, clearance 1 m": floor,
            "floor and 2 boxes (camera tower [90, 40, 0]-[95, 45, 12] m, scoreboard "
            "[45, 85, 10]-[55, 88, 16] m)": boxes}


def _plain_robot_file(robot_path, folder):
    """Write a copy of the robot file without its ``environment`` into ``folder``; its path."""
    import yaml

    data = yaml.safe_load(Path(robot_path).read_text())
    data.pop("environment", None)
    path = Path(folder) / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def uniform_poses(n, seed=20150101):
    """``n`` poses drawn uniformly from :data:`BOX` [m] (a fixed seed: the same each run)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(*BOX[k], n) for k in "xyz"])


def _time(function, repeat=2):
    """Best wall time of ``repeat`` runs [s] and the last result.

    The previous result is released before each run, so that a run reuses its memory
    instead of paying the first touch of fresh pages again.
    """
    best = np.inf
    out = None
    for _ in range(repeat):
        out = None
        start = time.perf_counter()
        out = function()
        best = min(best, time.perf_counter() - start)
    return best, out


#: alternating runs behind each environment row's ratio to the row without environment
_RATIO_ROUNDS = 9


def _interleaved_ratios(plain, with_env, poses):
    """Each environment's time over the plain robot's, from runs that alternate.

    The rows themselves are timed minutes apart, and on a shared machine the speed drifts by
    20-40 % over that time (the same row has measured 2.8 and 4.2 us per pose in one
    afternoon); a ratio of two such times measures the drift as much as the environment.
    Here the plain robot and each environment take turns, :data:`_RATIO_ROUNDS` times, on at
    most 200,000 poses, and each keeps its best time. Returns ``({label: ratio}, poses)``.
    """
    from .solvers import solve_tensions

    sub = np.ascontiguousarray(poses[:200_000])
    robots = {None: plain, **with_env}
    best = dict.fromkeys(robots, np.inf)
    for _ in range(_RATIO_ROUNDS):
        for label, robot in robots.items():
            best[label] = min(best[label], _time(lambda: solve_tensions(robot, sub),
                                                 repeat=1)[0])
    return {label: best[label] / best[None] for label in with_env}, len(sub)


def rigid_poses(n, seed=6):
    """Draw ``n`` poses of the 8-cable field robot (a fixed seed).

    x in [-24, 24], y in [-15, 15], z in [2, 20] m, roll, pitch, yaw in [-0.1, 0.1] rad.
    """
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-24, 24, n), rng.uniform(-15, 15, n),
                            rng.uniform(2, 20, n), rng.uniform(-0.1, 0.1, (n, 3))])


def _rigid_rows(rows, rigid_robot_path, n_poses):
    """Rows for the 8-cable rigid platform (default configs/field_robot_8_cable_crossed.yaml)."""
    from .solvers import solve_tensions
    from .study import load_robot

    shipped = load_robot(rigid_robot_path)
    elastic = replace(shipped, environment=None)
    robot = replace(elastic, cable_stiffness=np.inf)
    n = max(1000, n_poses // 5)
    poses = rigid_poses(n)
    solve_tensions(elastic, poses[:100])                      # load the compiled kernel
    cases = [("8-cable rigid platform, catenary, min-variance", robot, {}, n),
             ("8-cable rigid platform, elastic catenary, min-variance", elastic, {}, n),
             ("8-cable rigid platform, catenary, min-max", robot, {"objective": "min-max"},
              max(100, n // 100))]
    env = shipped.environment
    if env is not None:
        no_gap = replace(env, cable_gap=None)
        cases += [(f"8-cable rigid platform, catenary, min-variance, floor {env.floor:g} m, "
                   f"clearance {env.clearance:g} m", replace(robot, environment=no_gap), {}, n)]
        if env.cable_gap is not None:
            cases += [(f"the same with cable_gap {env.cable_gap:g} m",
                       replace(robot, environment=env), {}, n)]
    with_env = {}
    for label, rb, kw, count in cases:
        solve_tensions(rb, poses[:100], **kw)                  # load the compiled kernel
        seconds, res = _time(lambda: solve_tensions(rb, poses[:count], **kw))
        notes = (f"ok {res.counts()['ok']}/{count}, max residual "
                 f"{np.nanmax(res.residual):.1e} N")
        if rb.environment is not None:
            with_env[label] = rb
            gaps = res.cable_gap[np.isfinite(res.cable_gap)]
            notes += (f"; smallest cable_gap {gaps.min():.3f} m, "
                      f"{int(np.sum(res.status_names == 'infeasible-interference'))} poses "
                      "infeasible-interference" if gaps.size else "")
        rows.append((label, count, seconds, notes))
    ratios, n_ratio = _interleaved_ratios(robot, with_env, poses[:n // 4])
    for k, (label, *_rest) in enumerate(rows):
        if label in ratios:
            rows[k] = rows[k][:3] + (rows[k][3] + f"; {ratios[label]:.2f}x the first 8-cable "
                                     f"row (alternating runs, {n_ratio:,} poses, best of "
                                     f"{_RATIO_ROUNDS})",)


def _motion_rows(rows, robot, poses, static_s):
    """Time the lexicographic min-max against its first stage, and a 9-case acceleration box."""
    from .runner.paths import solve_required
    from .solvers import solve_tensions, tension

    n = max(1000, len(poses) // 10)
    sub = np.ascontiguousarray(poses[:n])
    wrench = np.ascontiguousarray(robot.external_wrench[None, :])
    solve_tensions(robot, sub[:100], objective="min-max")      # load the compiled kernels
    first_s, _ = _time(lambda: tension.run_kernel(robot, sub, wrench, "catenary", "min-max",
                                                  50, robot.environment))
    seconds, res = _time(lambda: solve_tensions(robot, sub, objective="min-max"))
    rows.append(("newton-kkt, catenary, min-max (lexicographic: + min-variance within "
                 "t* (1 + 1e-8))", n, seconds,
                 f"ok {res.counts()['ok']}/{n}; {seconds / first_s:.2f}x its first stage "
                 f"alone ({1e6 * first_s / n:.1f} us/pose)"))
    box = (2.0, 2.0, 3.0)
    solve_required(robot, sub[:100], box, model="catenary", objective="min-variance")
    seconds, (res, _) = _time(lambda: solve_required(robot, poses, box, model="catenary",
                                                     objective="min-variance"))
    rows.append((f"workspace.acceleration {list(box)} m/s^2: static + 8 corners, catenary, "
                 "min-variance", len(poses), seconds,
                 f"ok {res.counts()['ok']}/{len(poses)}; {seconds / static_s:.2f}x the static "
                 "row"))


def run_benchmarks(robot_path, rigid_robot_path, n_poses=1_000_000, loop_poses=1_000,
                   end_to_end=True) -> str:
    """Run the benchmark rows and return the table as text."""
    from dataclasses import replace

    from .solvers import solve_tensions
    from .solvers._liu_qiu import frozen_qp_loop
    from .storage import atomic_write_table, result_table
    from .study import load_robot

    environments = _environments()
    # the rows are the robot without its environment (the camera robot's file has its
    # ground); the environment rows then add the bench's own
    robot = replace(load_robot(robot_path), environment=None)
    poses = uniform_poses(n_poses)
    solve_tensions(robot, poses[:1000])                      # load the compiled kernels
    rows = []

    def kernel_row(label, **kw):
        seconds, res = _time(lambda: solve_tensions(robot, poses, **kw))
        ok = res.counts()["ok"]
        rows.append((label, n_poses, seconds, f"ok {ok}/{n_poses}, max residual "
                     f"{np.nanmax(res.residual):.1e} N"))
        return seconds, res

    kernel_s, result = kernel_row("newton-kkt, catenary, min-variance")
    kernel_row("newton-kkt, straight, min-variance", model="straight")
    kernel_row("newton-kkt, catenary, min-norm", objective="min-norm")
    _motion_rows(rows, robot, poses, kernel_s)
    plain = robot
    with_env = {label: replace(plain, environment=e) for label, e in environments.items()}
    for label, robot in with_env.items():
        solve_tensions(robot, poses[:1000])                  # load the compiled kernel
        kernel_row(f"newton-kkt, catenary, min-variance, {label}")
    robot = plain
    ratios, n_ratio = _interleaved_ratios(plain, with_env, poses)
    for k, label in enumerate(with_env, start=len(rows) - len(with_env)):
        rows[k] = rows[k][:3] + (rows[k][3] + f"; {ratios[label]:.2f}x the row without "
                                 f"environment (alternating runs, {n_ratio:,} poses, best of "
                                 f"{_RATIO_ROUNDS})",)

    _rigid_rows(rows, rigid_robot_path, n_poses)

    sub = poses[:loop_poses]
    loop_s, (H_loop, rounds) = _time(lambda: frozen_qp_loop(robot, sub))
    diff = np.nanmax(np.abs(H_loop - result.horizontal[:loop_poses]))
    rows.append(("per-pose loop: frozen slopes + piqp dense QP", loop_poses, loop_s,
                 f"mean {rounds.mean():.1f} QPs/pose; max |H - H_newton| {diff:.2g} N"))

    scratch = Path(tempfile.gettempdir()) / f"explorer-bench-{os.getpid()}.parquet"
    write_s, _ = _time(lambda: atomic_write_table(result_table(result), scratch))
    scratch.unlink()
    rows.append(("parquet writer (result_table + atomic write)", n_poses, write_s,
                 f"{len(result_table(result).column_names)} columns"))

    e2e = None
    if end_to_end:
        with tempfile.TemporaryDirectory() as tmp:
            import pyarrow as pa
            import pyarrow.parquet as pq

            src = Path(tmp) / "poses.parquet"
            pq.write_table(pa.table({k: poses[:, i] for i, k in enumerate("xyz")}), src)
            out = Path(tmp) / "out.parquet"
            cmd = [sys.executable, "-m", "explorer.cli", "solve",
                   str(_plain_robot_file(robot_path, tmp)), "--poses", str(src), "--out",
                   str(out)]
            start = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            e2e = time.perf_counter() - start
            peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024**2  # GiB
        rows.append(("explorer solve, parquet -> parquet (new process)", n_poses, e2e,
                     f"peak RSS {peak:.2f} GiB; {e2e / kernel_s:.2f}x the kernel time"))

    lines = [f"# explorer bench: {robot.name}, poses uniform in x {BOX['x']}, y {BOX['y']}, "
             f"z {BOX['z']} m; one core ({os.cpu_count()} on this machine); the 8-cable rows: "
             "rigid_poses() (x in [-24, 24], y in [-15, 15], z in [2, 20] m, angles in "
             "[-0.1, 0.1] rad); each row the best of two runs",
             "",
             "| what | poses | time [s] | per pose [us] | poses/s | notes |",
             "|---|---:|---:|---:|---:|---|"]
    for label, n, seconds, notes in rows:
        lines.append(f"| {label} | {n:,} | {seconds:.3f} | {1e6 * seconds / n:.2f} | "
                     f"{n / seconds:,.0f} | {notes} |")
    per_kernel = kernel_s / n_poses
    per_loop = loop_s / loop_poses
    lines += ["", f"speed-up of the engine over the per-pose loop: {per_loop / per_kernel:,.0f}x"]
    return "\n".join(lines)


def run_study_benchmark(robot_path, n_rows=2_400_000, workers=None, chunk_size=100_000,
                        store="poses", rounds=3, precision="float64") -> str:
    """Time a sweep on the embedded cluster against the kernel's one-core rate x workers.

    ``store``: the sweep's ``store`` key (``summary``: no pose rows written); ``precision``
    its ``precision`` key (``float32``: the rows' result columns in single precision). ``rounds``
    alternating runs of the one-core reference and of the sweep (a new ``explorer run
    --fresh`` each), each timing the best of its own. Also reports the output folder's size
    and the ``explorer report`` time and peak memory in a new process (the last run's).
    """
    import json

    import yaml

    from .runner.tasks import retain_freed_memory
    from .solvers import solve_tensions
    from .study import load_robot

    workers = workers or os.cpu_count() or 1
    # the robot without its environment, as the kernel rows take it
    robot = replace(load_robot(robot_path), environment=None)
    masses = [25.0, 37.5, 50.0, 62.5, 75.0, 87.5, 100.0, 112.5]
    per_design = -(-n_rows // len(masses))
    nx = 50
    ny = 40
    nz = -(-per_design // (nx * ny))
    rows = len(masses) * nx * ny * nz
    with tempfile.TemporaryDirectory() as tmp:
        study = {"name": "bench-sweep", "robot": str(_plain_robot_file(robot_path, tmp)),
                 "models": ["catenary"], "objective": "min-variance",
                 "grid": {"platform.mass": masses},
                 "workspace": {"x": {"min": 15, "max": 85, "num": nx},
                               "y": {"min": 15, "max": 75, "num": ny},
                               "z": {"min": 2, "max": 19, "num": nz}},
                 "chunk_size": chunk_size, "store": store, "precision": precision}
        path = Path(tmp) / "bench.yaml"
        path.write_text(yaml.safe_dump(study, sort_keys=False))
        # the kernel's one-core rate on the same poses (first design), after warm-up
        from .study.spec import load_study

        spec = load_study(path)
        # the reference keeps its freed memory too, as the workers do (warm_up): it is the
        # kernel's rate without page faults, the fastest this process gives
        retain_freed_memory()
        solve_tensions(robot, spec.workspace.poses(robot, 0, 1000))
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "explorer.cli", "run", str(path), "--out", str(out),
               "--workers", str(workers), "--fresh"]
        # the one-core reference and the sweep take turns, each keeping its best: on this
        # shared machine the speed drifts by 20-40 % over a minute, and a reference timed once
        # moved the efficiency by as much (72 % and 83 % for the same code)
        kernel_s = wall = solve_phase = startup = math.inf
        driver_rss = 0.0
        for _ in range(max(1, rounds)):
            seconds = 0.0
            for design in range(spec.n_designs):       # the same pose-solves, one core
                design_robot = spec.design_robot(design)
                poses = spec.workspace.poses(design_robot)
                seconds += _time(lambda: solve_tensions(design_robot, poses), repeat=1)[0]
                poses = None
            kernel_s = min(kernel_s, seconds)
            start = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            wall = min(wall, time.perf_counter() - start)
            manifest = json.loads((out / "manifest.json").read_text())
            solve_phase = min(solve_phase, manifest["solve_s"])
            startup = min(startup, manifest["startup_s"])
            driver_rss = max(driver_rss, manifest["driver_peak_rss_mib"])
        kernel_rate = rows / kernel_s
        folder = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-c", "import sys; from explorer.reporting import build_report; "
             "from explorer.runner.manifest import peak_rss_mib; build_report(sys.argv[1]); "
             "print(peak_rss_mib())", str(out)], check=True, capture_output=True, text=True)
        report_s = time.perf_counter() - start
        report_rss = float(done.stdout.split()[-1])
    ideal = kernel_rate * workers
    lines = [f"# explorer bench --study: {rows:,} pose-solves ({len(masses)} designs x "
             f"{nx * ny * nz:,} poses, catenary, min-variance), chunks of {chunk_size:,}, "
             f"store: {store}, precision: {precision}, "
             f"{workers} workers on {os.cpu_count()} cores; each time the best of {rounds} "
             "alternating runs of the one-core reference and the sweep", "",
             "| what | time [s] | pose-solves/s | parallel efficiency |",
             "|---|---:|---:|---:|",
             f"| kernel, the same pose-solves on one core | {kernel_s:.2f} | {kernel_rate:,.0f} "
             "| - |",
             f"| sweep, solve phase (solve, tables, parquet writes, scheduling) | "
             f"{solve_phase:.2f} | {rows / solve_phase:,.0f} | {rows / solve_phase / ideal:.0%} |",
             f"| cluster start-up and worker warm-up | {startup:.2f} | - | - |",
             f"| whole command (process start, cluster, manifest, HTML report) | {wall:.2f} | "
             f"{rows / wall:,.0f} | {rows / wall / ideal:.0%} |",
             f"| the report, rebuilt from the folder (new process, imports included; peak RSS "
             f"{report_rss:,.0f} MiB) | {report_s:.2f} | - | - |",
             "", f"driver peak RSS: {driver_rss:.0f} MiB (the largest of the runs); output folder "
             f"{folder / 1e6:,.1f} MB"]
    return "\n".join(lines)
