"""Sizing (the rule, density feedback, bounds, 'none acceptable') and the static report."""

import json
import os
import re
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from explorer.cli import main
from explorer.reporting import build_report, claims
from explorer.runner.sizing import size_design
from explorer.solvers import solve_tensions
from explorer.study.spec import load_study

from .conftest import ROOT
from .test_study import BASE, write_study

STEEL = ROOT / "configs" / "cables" / "steel_6x19_iwrc_1960.yaml"
SLOPING = {"name": "sloping-line", "from": [25, 25, 5], "to": [65, 53, 18], "duration": 10.0,
           "samples": 21}
SMALL_WS = {"x": {"min": 25, "max": 75, "num": 5}, "y": {"min": 25, "max": 65, "num": 5},
            "z": {"min": 2, "max": 16, "num": 3}}


def catalogue(tmp_path, cables, name="cat.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump({"cables": cables}))
    return path


def sized_study(tmp_path, cables, select=True, **extra):
    sizing = {"safety_factor": 5, "catalogue": str(catalogue(tmp_path, cables)),
              "select_cable": select, "drum_radius": 0.1, "drum_ratio": 18, "gear_ratio": 10,
              "efficiency": 0.9, "motor_inertia": 2e-4, "drum_inertia": 2e-3}
    data = dict(BASE, grid={"platform.mass": [50]}, workspace=SMALL_WS,
                trajectories=[SLOPING], sizing=sizing)
    data.update(extra)
    return load_study(write_study(tmp_path, data))


def _all_ok(study, robot, model="catenary"):
    ws = solve_tensions(robot, study.workspace.poses(robot), model=model)
    tr = solve_tensions(robot, study.trajectories[0].sample()[1], model=model)
    return bool(np.all(ws.status == 0) and np.all(tr.status == 0)), ws, tr


def test_select_cable_takes_the_lightest_acceptable_and_is_stable(tmp_path):
    """The rule: each cable re-solved with its own density and the bound
    min(max_tension, breaking_load / SF); the lightest acceptable one wins, the lighter ones
    fail, and re-solving with the winner's density gives the same answer (density feedback)."""
    cables = [{"name": "weak", "diameter": 0.004, "density": 0.05, "breaking_load": 8000.0},
              {"name": "mid", "diameter": 0.006, "density": 0.15, "breaking_load": 30000.0},
              {"name": "strong", "diameter": 0.01, "density": 0.4, "breaking_load": 90000.0}]
    study = sized_study(tmp_path, cables)
    row = size_design(study, 0, "catenary")
    assert row["cable"] == "mid" and row["meets_workspace"]
    robot = study.design_robot(0)
    weak = replace(robot, cable_density=0.05, max_tension=np.minimum(robot.max_tension, 1600.0))
    assert not _all_ok(study, weak)[0]            # 8 kN / 5 = 1.6 kN is too little
    mid = replace(robot, cable_density=0.15, max_tension=np.minimum(robot.max_tension, 6000.0))
    ok, ws, tr = _all_ok(study, mid)
    assert ok
    worst = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["worst_tension"] == pytest.approx(worst, rel=1e-12)
    assert row["required_breaking_load"] == pytest.approx(5 * worst)
    assert row["breaking_load"] == 30000.0
    # the lowest point of any cable over the required poses and samples (floor at z = 0);
    # no environment in this robot: no clearance
    assert row["min_lowest_z"] == pytest.approx(min(np.nanmin(ws.lowest_z),
                                                    np.nanmin(tr.lowest_z)))
    assert np.isnan(row["min_clearance"])
    # stable: the same choice when the robot already has the chosen rope's density
    again = sized_study(tmp_path, cables, robot=str(_robot_with_density(tmp_path, 0.15)))
    assert size_design(again, 0, "catenary")["cable"] == "mid"


def _robot_with_density(tmp_path, density):
    data = yaml.safe_load((ROOT / "configs" / "liu_qiu_2015_camera_robot.yaml").read_text())
    data["cable"]["density"] = density
    path = tmp_path / "robot-feedback.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_no_acceptable_cable_reports_the_shortfall(tmp_path):
    """Only weak ropes: no cable is chosen, and the shortfall is SF x worst - the strongest
    rope's breaking load (its bound lifted), as the issue asks."""
    cables = [{"name": "thin", "diameter": 0.003, "density": 0.03, "breaking_load": 5000.0},
              {"name": "thinner", "diameter": 0.002, "density": 0.02, "breaking_load": 3000.0}]
    study = sized_study(tmp_path, cables)
    row = size_design(study, 0, "catenary")
    assert row["cable"] is None
    robot = replace(study.design_robot(0), cable_density=0.03)
    ok, ws, tr = _all_ok(study, robot)
    assert ok
    worst = max(np.max(np.maximum(ws.tension_exit, ws.tension_platform)),
                np.max(np.maximum(tr.tension_exit, tr.tension_platform)))
    assert row["shortfall"] == pytest.approx(5 * worst - 5000.0, rel=1e-9)
    assert row["shortfall"] > 0


def test_design_that_misses_its_workspace_is_not_sized(tmp_path):
    """A workspace reaching outside the frame: the row says the workspace is not met, with
    the count of infeasible poses and samples, and sizes nothing."""
    ws = {"x": {"min": 50, "max": 120, "num": 8}, "y": {"min": 45, "max": 45, "num": 1},
          "z": {"min": 5, "max": 5, "num": 1}}
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.01, "density": 0.2,
                                    "breaking_load": 1e6}], select=False, workspace=ws)
    row = size_design(study, 0, "catenary")
    poses = study.workspace.poses(study.design_robot(0))
    expected = int(np.sum(solve_tensions(study.design_robot(0), poses).status != 0))
    assert not row["meets_workspace"] and row["infeasible_count"] == expected > 0
    assert row["cable"] is None and np.isnan(row["worst_tension"])


def test_motor_figures_follow_the_formulas(tmp_path):
    """Drum torque T r, motor torque T r / (i eta) + (J_m + J_d / i^2) a i / r, speed v i / r,
    power T v / eta (docs/physics.md §8), recomputed from the trajectory's own tensions,
    speeds and accelerations."""
    from explorer.storage.trajectories import cable_rates

    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.01, "density": 0.188,
                                    "breaking_load": 1e6}], select=False)
    row = size_design(study, 0, "catenary")
    t, poses = study.trajectories[0].sample()
    res = solve_tensions(study.design_robot(0), poses)
    v, a = cable_rates(t, res.length)
    r, i, eta, J = 0.1, 10.0, 0.9, 2e-4 + 2e-3 / 100
    tau = res.tension_exit * r / (i * eta) + J * a * i / r
    assert row["drum_torque"] == pytest.approx(row["worst_tension"] * r)
    assert row["motor_torque"] == pytest.approx(max(np.max(np.abs(tau)),
                                                    row["worst_tension"] * r / (i * eta)))
    assert row["motor_torque_rms"] == pytest.approx(np.max(np.sqrt(np.mean(tau**2, axis=0))))
    assert row["motor_speed"] == pytest.approx(np.max(np.abs(v)) * i / r)
    assert row["motor_speed_rpm"] == pytest.approx(row["motor_speed"] * 60 / (2 * np.pi))
    assert row["power"] == pytest.approx(np.max(res.tension_exit * np.abs(v) / eta))
    assert row["min_drum_radius"] == pytest.approx(18 * 0.01 / 2)
    assert row["drum_radius_ok"] is True            # 0.1 m >= 18 x 10 mm / 2 = 0.09 m


def test_design_density_is_checked_against_the_named_rope(tmp_path):
    """Without select_cable: the lightest rope whose breaking load covers SF x worst is named,
    and density_ok says whether it is no heavier than the density the design assumed."""
    cables = [{"name": "light", "diameter": 0.004, "density": 0.1, "breaking_load": 9000.0},
              {"name": "heavy", "diameter": 0.008, "density": 0.3, "breaking_load": 60000.0}]
    study = sized_study(tmp_path, cables, select=False)       # the robot assumes 0.188 kg/m
    row = size_design(study, 0, "catenary")
    assert row["required_breaking_load"] > 9000.0
    assert row["cable"] == "heavy" and row["density_ok"] is False


def test_drum_smaller_than_d_over_d_is_flagged(tmp_path):
    """A 12 mm rope needs a drum radius of at least 18 x 12 mm / 2 = 0.108 m: 0.1 m is flagged."""
    study = sized_study(tmp_path, [{"name": "a", "diameter": 0.012, "density": 0.188,
                                    "breaking_load": 1e6}], select=False)
    row = size_design(study, 0, "catenary")
    assert row["min_drum_radius"] == pytest.approx(0.108) and row["drum_radius_ok"] is False


def test_select_cable_with_a_density_grid_is_refused(tmp_path, capsys):
    """The catalogue decides the density: a study that also sweeps cable.density gets exit 2."""
    data = dict(BASE, grid={"cable.density": [0.1, 0.2]}, workspace=SMALL_WS,
                sizing={"catalogue": str(STEEL), "select_cable": True, "drum_radius": 0.1})
    path = write_study(tmp_path, data)
    assert main(["check", str(path)]) == 2
    assert "cable.density" in capsys.readouterr().err


@pytest.fixture(scope="module")
def paper_like_run(tmp_path_factory):
    """A small version of the paper's study, run through `explorer run` (report included)."""
    tmp = tmp_path_factory.mktemp("report")
    data = dict(BASE, grid={"platform.mass": [25, 50]}, workspace=SMALL_WS,
                trajectories=[SLOPING],
                sizing={"catalogue": str(STEEL), "select_cable": True, "drum_radius": 0.1,
                        "gear_ratio": 10, "efficiency": 0.9},
                reference={"source": "Liu & Qiu", "trajectory": "sloping-line",
                           "claims": {"tension_ratio": 2.0, "epsilon_max_percent": 186,
                                      "epsilon_mean_percent": 155, "omega_max_percent": 26}})
    path = write_study(tmp, data)
    out = tmp / "out"
    assert main(["run", str(path), "--out", str(out), "--workers", "2"]) == 0
    return out


@pytest.mark.slow
def test_sizing_files(paper_like_run):
    """sizing.parquet and sizing.csv: one row per design x model with the issue's columns."""
    frame = pd.read_parquet(paper_like_run / "sizing.parquet")
    csv = pd.read_csv(paper_like_run / "sizing.csv")
    assert len(frame) == len(csv) == 2 * 2
    for col in ("platform.mass", "model", "meets_workspace", "infeasible_count", "cable",
                "density_ok",
                "worst_tension", "worst_cable", "worst_x", "worst_y", "worst_z",
                "required_breaking_load", "breaking_load", "min_clearance", "min_drum_radius",
                "drum_capacity",
                "drum_torque", "motor_torque", "motor_torque_rms", "motor_speed",
                "motor_speed_rpm", "power"):
        assert col in frame.columns and col in csv.columns
    assert frame["meets_workspace"].all()
    assert (frame["breaking_load"] >= frame["required_breaking_load"]).all()


@pytest.mark.slow
def test_report_rebuilt_from_stored_results_is_the_same(paper_like_run, tmp_path):
    """`explorer report DIR` rebuilds index.html and every figure from the stored results
    (no solving), identical to the ones the run wrote; every image it names exists."""
    page = (paper_like_run / "index.html").read_text()
    figures = {p.name: p.read_bytes() for p in (paper_like_run / "figures").glob("*.png")}
    names = re.findall(r"src='(figures/[^']+)'", page)
    assert names and all((paper_like_run / n).is_file() for n in names)
    assert {Path(n).name for n in names} == set(figures)
    copy = tmp_path / "copy"
    shutil.copytree(paper_like_run, copy)
    (copy / "index.html").unlink()
    shutil.rmtree(copy / "figures")
    assert main(["report", str(copy)]) == 0
    assert (copy / "index.html").read_text() == page
    assert {p.name: p.read_bytes() for p in (copy / "figures").glob("*.png")} == figures
    for words in ("Comparison with the published claims", "186", "Sizing", "Workspace",
                  "Sensitivity", "sloping-line"):
        assert words in page


@pytest.mark.slow
def test_report_renders_in_headless_chromium(paper_like_run, tmp_path):
    """The page renders, not blank, in Debian's chromium (.ci/run installs it)."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing in CI")
        pytest.skip("chromium not installed")
    shot = tmp_path / "shot.png"
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1200,2400",
                    f"--screenshot={shot}", (paper_like_run / "index.html").as_uri()],
                   check=True, capture_output=True, timeout=120)
    import matplotlib.image as mpimg

    pixels = mpimg.imread(shot)[..., :3]
    assert pixels.std() > 0.05                           # not a blank page
    assert len(np.unique((pixels * 15).astype(int).reshape(-1, 3), axis=0)) > 50


@pytest.mark.slow
def test_report_claims_from_the_stored_numbers(paper_like_run, tmp_path):
    """The report's comparison is written from the stored numbers: the paper's claims differ
    (with the w h reason); the same folder with claims set to the computed values reads
    'agrees' and never 'differ'."""
    page = (paper_like_run / "index.html").read_text()
    section = page.split("Comparison with the published claims")[1].split("<h2>")[0]
    assert "differ" in section and "T_B − T_A = w h" in section
    copy = tmp_path / "copy"
    shutil.copytree(paper_like_run, copy)
    study = json.loads((copy / "study.json").read_text())
    traj = pd.read_parquet(copy / "trajectories.parquet")
    traj["model"] = traj["model"].astype(str)
    rows = traj[(traj.trajectory == "sloping-line") & (traj.design_id == 1)]   # 50 kg
    tp = [f"tension_platform_{i}" for i in range(1, 5)]
    te = [f"tension_exit_{i}" for i in range(1, 5)]
    cat, st = rows[rows.model == "catenary"], rows[rows.model == "straight"]
    computed = claims.computed_values(cat[tp].to_numpy(), st[tp].to_numpy(),
                                      cat[te].to_numpy())
    study["reference"]["claims"] = [[k, v] for k, v in computed.items()]
    (copy / "study.json").write_text(json.dumps(study))
    build_report(copy)
    section = (copy / "index.html").read_text().split(
        "Comparison with the published claims")[1].split("<h2>")[0]
    assert "agrees" in section and "differ" not in section
