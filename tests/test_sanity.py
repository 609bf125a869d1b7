"""Inputs that look like unit slips (warnings, exit 0) and what a run will cost."""

import json
import subprocess
import sys
import time

import pytest
import yaml

from explorer.cli import main
from explorer.runner.estimate import cost_lines, estimate_cost
from explorer.study.sanity import unit_slip_warnings
from explorer.study.spec import load_study

from .conftest import CAMERA_ROBOT, ROOT
from .test_study import BASE, write_study

CAMERA = yaml.safe_load((CAMERA_ROBOT).read_text())


def _robot(tmp_path, **changes):
    data = json.loads(json.dumps(CAMERA))
    for dotted, value in changes.items():
        section, _, k = dotted.partition(".")
        if k:
            data[section][k] = value
        else:
            data[section] = value
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("robot_changes, study_changes, words", [
    ({"exits": [[0, 0, 23000], [100000, 0, 23000], [100000, 90000, 23000], [0, 90000, 23000]]},
     {"workspace": {"x": {"min": 10000, "max": 90000, "num": 3},
                    "y": {"min": 10000, "max": 80000, "num": 3},
                    "z": {"min": 2000, "max": 18000, "num": 3}}},
     ["exits lie up to", "workspace reaches"]),
    ({"exits": [[0, 0, 0.023], [0.1, 0, 0.023], [0.1, 0.09, 0.023], [0, 0.09, 0.023]]},
     {"workspace": {"x": {"min": 0.01, "max": 0.09, "num": 3},
                    "y": {"min": 0.01, "max": 0.08, "num": 3},
                    "z": {"min": 0.002, "max": 0.018, "num": 3}}},
     ["span only"]),
    ({"cable.density": 188.0}, {}, ["cable density 188 kg/m"]),
    ({"cable.density": 1e-5}, {}, ["cable density 1e-05 kg/m"]),
    ({"platform.mass": 50000.0 * 1000}, {}, ["platform mass"]),
    ({}, {"workspace": {"x": {"min": 150, "max": 200, "num": 3},
                        "y": {"min": 10, "max": 80, "num": 3},
                        "z": {"min": 2, "max": 18, "num": 3}}},
     ["entirely outside the exits' horizontal hull"]),
    ({"cable.min_tension": 700.0}, {}, ["min_tension pulls"]),
])
def test_unit_slips_warn_and_go_on(tmp_path, capsys, robot_changes, study_changes, words):
    """Each file is built to look like one unit slip (the issue's list: exits or workspace
    beyond 5 km, spans under 0.5 m, densities outside [1e-4, 50] kg/m, masses above 1e5 kg,
    a workspace outside the exits' hull, a min_tension whose vertical pull at the workspace's
    centre exceeds the weight — 700 N on 4 cables lifts 530 N, more than 490 N, at the
    centre of the camera robot); check warns with one line each and still exits 0."""
    robot = _robot(tmp_path, **robot_changes)
    data = dict(BASE, robot=str(robot), grid={})
    data.update(study_changes)
    study = write_study(tmp_path, data)
    assert main(["check", str(study)]) == 0
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err
    assert all(line.startswith("warning: ") for line in err.strip().splitlines())


def test_catalogue_slips_warn(tmp_path, capsys):
    """A catalogue in mm and kN: diameters above 0.2 m and breaking loads under 100 N."""
    cat = tmp_path / "cat.yaml"
    cat.write_text(yaml.safe_dump({"cables": [
        {"name": "mm", "diameter": 5.0, "density": 0.1, "breaking_load": 17400.0},
        {"name": "kN", "diameter": 0.005, "density": 0.1, "breaking_load": 17.4}]}))
    data = dict(BASE, grid={}, sizing={"catalogue": str(cat), "drum_radius": 0.1})
    study = write_study(tmp_path, data)
    assert main(["check", str(study)]) == 0
    err = capsys.readouterr().err
    assert "'mm': diameter 5 m" in err and "'kN': breaking load 17.4 N" in err


def test_shipped_studies_raise_no_warning():
    """The shipped examples are in SI units: no finding."""
    for path in sorted((ROOT / "studies").glob("*.yaml")):
        assert unit_slip_warnings(load_study(path)) == [], path


@pytest.mark.slow
def test_estimate_is_within_a_factor_of_two(tmp_path, capsys):
    """Estimated time (a short solve here, fixed costs measured on this machine) against the
    measured wall time of `explorer run` for two study sizes (about 4e4 and 1.2e6
    pose-solves): within a factor of 2 (the issue's bound). The run is a new process, as a
    user starts it: the estimate includes the process's start and imports, which a call of
    `main` inside this warm test process would not pay."""
    for nx, name in ((10, "small"), (60, "large")):
        data = dict(BASE, name=name, chunk_size=100_000,
                    grid={"platform.mass": [25, 50, 75, 100]},
                    workspace={"x": {"min": 15, "max": 85, "num": nx},
                               "y": {"min": 15, "max": 75, "num": nx},
                               "z": {"min": 2, "max": 18, "num": 40}})
        path = write_study(tmp_path, data, filename=f"{name}.yaml")
        study = load_study(path)
        estimate = estimate_cost(study, tmp_path / name)
        lines, warnings = cost_lines(estimate)
        assert not warnings
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "explorer", "run", str(path),
                        "--out", str(tmp_path / name)], check=True, capture_output=True)
        measured = time.perf_counter() - start
        predicted = estimate.seconds + estimate.sizing_seconds + estimate.fixed_seconds
        assert measured / 2 <= predicted <= 2 * measured, (name, predicted, measured)
    capsys.readouterr()


@pytest.mark.slow
def test_estimated_disk_counts_the_trajectory_files(tmp_path):
    """The disk estimate against the folder `explorer run` writes (its files but the report's
    page and figures), with two trajectories and sizing, in both store modes: within 0.6-1.6x
    (the per-row bytes come from 2,000 sampled poses, which compress a little worse than a
    whole chunk). In summary mode most of the folder is the trajectory files (their parts, the
    joined parquet, the MCAP and the sizing's samples), which the estimate left out before."""
    sloping = {"name": "sloping-line", "from": [25, 25, 5], "to": [65, 53, 18],
               "duration": 10.0, "samples": 201}
    lift = {"name": "lift", "waypoints": [[0, 50, 45, 4], [4, 50, 45, 14]],
            "profile": "smooth", "samples": 201}
    sizing = {"catalogue": str(ROOT / "configs" / "cables" / "steel_6x19_iwrc_1960.yaml"),
              "drum_radius": 0.1}
    for store in ("summary", "poses"):
        data = dict(BASE, name=store, store=store, trajectories=[sloping, lift], sizing=sizing,
                    grid={"platform.mass": [25, 50, 75, 100]})
        path = write_study(tmp_path, data, filename=f"{store}.yaml")
        out = tmp_path / store
        estimate = estimate_cost(load_study(path), out)
        assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
        written = sum(p.stat().st_size for p in out.rglob("*")
                      if p.is_file() and "figures" not in p.parts and p.suffix != ".html")
        assert 0.6 * written <= estimate.bytes <= 1.6 * written, (store, estimate.bytes, written)
