"""Per-design summaries (DIR/designs.parquet), summary-only storage and single precision."""

import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from explorer.cli import main
from explorer.reporting import build_report
from explorer.runner import run_study
from explorer.runner.summaries import TIE
from explorer.solvers.status import LIMIT_NAMES, STATUS_NAMES
from explorer.study.spec import load_study

from .test_study import BASE, write_study

STUDY = dict(BASE, grid={"platform.mass": [25, 50]}, chunk_size=100,
             workspace={"x": {"min": 10, "max": 90, "num": 9},
                        "y": {"min": 10, "max": 80, "num": 8},
                        "z": {"min": 2, "max": 18, "num": 5}},
             trajectories=[{"name": "line", "from": [25, 25, 5], "to": [65, 53, 18],
                            "duration": 10.0, "samples": 21}])


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """The same study stored both ways: poses (float64) and summary (float32)."""
    tmp = tmp_path_factory.mktemp("designs")
    full = tmp / "full"
    full.mkdir()
    run_study(load_study(write_study(full, STUDY)), full / "out", workers=2)
    summary = tmp / "summary"
    summary.mkdir()
    run_study(load_study(write_study(summary, dict(STUDY, store="summary",
                                                   precision="float32"))),
              summary / "out", workers=2)
    build_report(summary / "out")
    return full / "out", summary / "out"


def _upper(frame, m):
    return np.maximum(frame[[f"tension_platform_{i}" for i in range(1, m + 1)]].to_numpy(),
                      frame[[f"tension_exit_{i}" for i in range(1, m + 1)]].to_numpy())


@pytest.mark.slow
def test_summary_equals_the_pose_rows(both):
    """Every figure of designs.parquet equals what the stored pose rows and trajectory
    samples give (computed here with pandas), and a summary-only run gives the same table."""
    full, summary = both
    designs = pd.read_parquet(full / "designs.parquet")
    rows = pd.read_parquet(full / "results")
    traj = pd.read_parquet(full / "trajectories.parquet")
    m = 4
    assert len(designs) == 2 * 2
    for _, d in designs.iterrows():
        sel = lambda f: f[(f.design_id == d.design_id) & (f.model.astype(str) == d.model)]  # noqa: E731
        ws, tr = sel(rows), sel(traj)
        both_rows = pd.concat([ws, tr])
        status = both_rows.status.astype(str)
        for name in STATUS_NAMES:
            assert d[f"count_{name.replace('-', '_')}"] == int((status == name).sum())
        limit = both_rows.limit.astype(str)
        for name in LIMIT_NAMES:
            assert d[f"count_limit_{name}"] == int((limit == name).sum())
        assert d.meets_workspace == bool((status == "ok").all())
        assert d.poses == len(ws)
        assert d.feasible_fraction == pytest.approx((ws.status.astype(str) == "ok").mean())
        ok = both_rows[status == "ok"]
        upper = _upper(ok, m)
        assert d.worst_tension == upper.max()
        # the named cable and pose carry it, to summaries.TIE: symmetric cables tie to
        # rounding, and the tie goes to the lowest cable, then pose
        at = np.all(ok[["x", "y", "z"]].to_numpy() == [d.worst_x, d.worst_y, d.worst_z],
                    axis=1)
        assert np.any(upper[at, d.worst_cable - 1] >= d.worst_tension * (1 - TIE))
        platform = ok[[f"tension_platform_{j}" for j in range(1, m + 1)]].to_numpy()
        assert d.worst_platform_tension == platform.max()
        assert d.min_lowest_z == ok[[f"lowest_z_{j}" for j in range(1, m + 1)]].to_numpy().min()
        lengths = ok[[f"length_{j}" for j in range(1, m + 1)]].to_numpy()
        np.testing.assert_array_equal([d[f"longest_{j}"] for j in range(1, m + 1)],
                                      lengths.max(axis=0))
        np.testing.assert_array_equal([d[f"shortest_{j}"] for j in range(1, m + 1)],
                                      lengths.min(axis=0))
        assert d.longest_cable == lengths.max() and d.shortest_cable == lengths.min()
        bad = ws[ws.status.astype(str) != "ok"]
        counted = bad.groupby([bad.status.astype(str), bad.limit.astype(str),
                               bad.limit_cable]).size()
        assert json.loads(d.failures) == {f"{s}/{lim}/{c}": int(n)
                                          for (s, lim, c), n in counted.items()}
    pd.testing.assert_frame_equal(designs, pd.read_parquet(summary / "designs.parquet"))


@pytest.mark.slow
def test_feasible_volume_with_trapezoid_weights(both):
    """A fully feasible grid's volume is its box's (80 x 70 x 16 m); a partly feasible
    one's is the sum of its ok poses' trapezoid cells (half spacings at the faces)."""
    full, _ = both
    designs = pd.read_parquet(full / "designs.parquet")
    rows = pd.read_parquet(full / "results")
    h = [10.0, 10.0, 4.0]

    def weight(v, lo, hi, step):
        return np.where((v == lo) | (v == hi), step / 2, step)

    for _, d in designs.iterrows():
        ws = rows[(rows.design_id == d.design_id) & (rows.model.astype(str) == d.model)]
        ok = ws[ws.status.astype(str) == "ok"]
        volume = np.sum(weight(ok.x, 10, 90, h[0]) * weight(ok.y, 10, 80, h[1])
                        * weight(ok.z, 2, 18, h[2]))
        assert d.feasible_volume == pytest.approx(volume, rel=1e-12)
        if d.feasible_fraction == 1.0:
            assert d.feasible_volume == pytest.approx(80 * 70 * 16, rel=1e-12)


@pytest.mark.slow
def test_summary_mode_stores_no_pose_rows_and_still_maps(both):
    """store: summary writes no results/ dataset (only the chunks' summaries, no rows); its
    report maps the governing design by re-solving it, and equals the full run's maps'
    inputs: the same figures are listed."""
    full, summary = both
    assert not (summary / "results").exists()
    for part in (summary / "summaries").glob("part-*.parquet"):
        assert pq.read_metadata(part).num_rows == 0
    page = (summary / "index.html").read_text()
    for name in ("workspace-status.png", "workspace-tension.png", "sensitivity.png"):
        assert name in page and (summary / "figures" / name).exists()
    manifest = json.loads((summary / "manifest.json").read_text())
    assert manifest["store"] == "summary" and manifest["precision"] == "float32"


@pytest.mark.slow
def test_float32_halves_the_result_columns(tmp_path):
    """precision: float32 stores tensions, lengths and clearances in single precision (equal
    to the float64 values rounded), and keeps the pose and the design parameters float64."""
    small = dict(STUDY, trajectories=[], grid={"platform.mass": [50]})
    a = run_study(load_study(write_study(tmp_path, small, filename="a.yaml")), tmp_path / "a",
                  workers=1)
    b = run_study(load_study(write_study(tmp_path, dict(small, precision="float32"),
                                         filename="b.yaml")), tmp_path / "b", workers=1)
    assert a.complete and b.complete
    schema = pq.read_schema(next((tmp_path / "b" / "results").glob("part-*.parquet")))
    assert schema.field("x").type == pa.float64()
    assert schema.field("platform.mass").type == pa.float64()
    assert schema.field("tension_exit_1").type == pa.float32()
    assert schema.field("length_3").type == pa.float32()
    ra, rb = pd.read_parquet(tmp_path / "a" / "results"), pd.read_parquet(tmp_path / "b" /
                                                                           "results")
    np.testing.assert_array_equal(ra["tension_exit_1"].astype(np.float32),
                                  rb["tension_exit_1"])


@pytest.mark.parametrize("key,value", [("store", "everything"), ("precision", "float16")])
def test_bad_store_and_precision(tmp_path, capsys, key, value):
    """store: everything and precision: float16 exit 2 naming the key; nothing written."""
    path = write_study(tmp_path, STUDY, **{key: value})
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert key in err and value in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_worst_figures_do_not_depend_on_the_chunking():
    """The camera robot's exits are symmetric about x = 50 m and y = 45 m, so on this grid
    its worst tension occurs at four mirrored poses on four cables, equal to rounding (about
    1e-15 relative). Ties within summaries.TIE go to the lowest cable, then the lowest pose:
    cable 1 at (40, 10, 18) m, for the grid reduced whole, merged from shuffled random pieces
    (20 splits) and for two near-tied summaries merged in either order. (Taking the exact
    maximum instead named cable 3, which a chunk's rounding could change."""
    from explorer import load_robot, solve_tensions
    from explorer.runner.summaries import TIE, merge, reduce_rows

    from .test_study import CAMERA_ROBOT

    robot = load_robot(CAMERA_ROBOT)
    axes = np.meshgrid(np.linspace(10, 90, 9), np.linspace(10, 80, 8), np.linspace(2, 18, 5),
                       indexing="ij")
    poses = np.stack(axes, axis=-1).reshape(-1, 3)
    whole = reduce_rows(solve_tensions(robot, poses))
    assert (whole["worst_cable"], whole["worst_pose"]) == (1, [40.0, 10.0, 18.0])
    rng = np.random.default_rng(1)
    for _ in range(20):
        cuts = sorted(rng.choice(np.arange(1, len(poses)), 5, replace=False))
        parts = [reduce_rows(solve_tensions(robot, poses[i]))
                 for i in np.split(rng.permutation(len(poses)), cuts)]
        rng.shuffle(parts)
        merged = None
        for part in parts:
            merged = merge(merged, part)
        for key in ("worst_tension", "worst_cable", "worst_pose"):
            assert merged[key] == whole[key]
    base = {"counts": [1], "limits": [1], "poses": 1, "feasible": 1, "volume": None,
            "has_volume": False}
    a = dict(base, worst_tension=1000.0 * (1 + TIE / 10), worst_cable=4, worst_pose=[1, 0, 0])
    b = dict(base, worst_tension=1000.0, worst_cable=2, worst_pose=[2, 0, 0])
    for first, second in ((a, b), (b, a)):
        m = merge(first, second)
        assert (m["worst_tension"], m["worst_cable"]) == (a["worst_tension"], 2)


@pytest.mark.slow
def test_result_columns_are_declared_without_nulls(both):
    """Format version 5 (explorer/storage/layout.py) declares every column of a chunk's
    rows non-nullable: undefined values are NaN (clearance without an environment), never
    null, and read back as NaN."""
    full, _ = both
    part = next((full / "results").glob("part-*.parquet"))
    schema = pq.read_schema(part)
    assert [f.name for f in schema if f.nullable] == []
    frame = pd.read_parquet(part)
    assert frame["clearance_1"].isna().all() and not frame["tension_exit_1"].isna().any()
