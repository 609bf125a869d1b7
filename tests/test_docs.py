"""docs/api.md's examples run as written and give the values their comments state.

The examples are a notebook user's first contact with the API: a comment that no longer
holds (the camera robot's file gained its ground, and the slice's counts and largest tension
changed with it, while the page still gave the old ones) is believed. Each block is run in
order in one namespace, from a folder that holds the repository's ``configs`` and
``studies`` (the paths the examples use), so that the study's outputs go there.
"""

import os
import re

import matplotlib
import numpy as np
import pytest

from .conftest import ROOT

API = ROOT / "docs" / "api.md"


def _blocks():
    """The python blocks of docs/api.md, signatures (``f(...) -> type``) left out."""
    blocks = re.findall(r"```python\n(.*?)```", API.read_text(encoding="utf-8"), re.S)
    return [b for b in blocks if not re.search(r"\)\s*->", b)]


def _run(blocks, folder):
    """Run ``blocks`` in order in one namespace from ``folder``; returns the namespace after
    each block (shallow copies: a later block may rebind a name)."""
    (folder / "configs").symlink_to(ROOT / "configs")
    (folder / "studies").symlink_to(ROOT / "studies")
    namespace = {}
    after = []
    here = os.getcwd()
    backend = matplotlib.get_backend()
    matplotlib.use("agg")              # the map example plots with pandas (pyplot)
    try:
        os.chdir(folder)
        for block in blocks:
            exec(compile(block, str(API), "exec"), namespace)
            after.append(dict(namespace))
    finally:
        os.chdir(here)
        import matplotlib.pyplot as plt

        plt.close("all")
        matplotlib.use(backend)
    return after


def _where(blocks, text):
    return next(i for i, b in enumerate(blocks) if text in b)


def test_the_solver_examples_give_their_comments_values(tmp_path):
    """Every block before the study's, run in order; the values are docs/api.md's comments
    (the path's ratio and Eq. 11's 8.26 % are docs/physics.md §7's too)."""
    blocks = _blocks()
    after = _run(blocks[:_where(blocks, "load_study")], tmp_path)
    robot = after[0]["robot"]
    assert (robot.n_cables, robot.dof, robot.rigid, robot.elastic) == (4, 3, False, False)
    ns = after[_where(blocks, "np.meshgrid")]
    res = ns["res"]
    assert res.counts() == {"ok": 7209, "infeasible-reach": 380, "infeasible-bounds": 0,
                            "not-converged": 0, "diverged": 0, "infeasible-clearance": 1602,
                            "infeasible-interference": 0}
    assert round(float(ns["worst"])) == 1484
    ns = after[_where(blocks, "res.to_frame()")]
    assert ns["frame"].shape[0] == res.status.shape[0] and "worst" in ns["frame"]
    ns = after[_where(blocks, 'model="straight"')]
    assert ns["ratio"].shape == (101, 4)
    assert (round(float(ns["ratio"].min()), 2), round(float(ns["ratio"].max()), 2)) == \
        (1.50, 1.53)
    assert round(float(ns["omega"].max()), 2) == 8.26
    ns = after[_where(blocks, "[50.0, 45.0, 10.0]")]
    assert ns["r"].status_names[0] == "ok" and ns["r"].tension_exit.shape == (1, 4)
    ns = after[_where(blocks, 'objective="min-max"')]
    mm, cat = ns["mm"], ns["cat"]
    top = np.max(np.maximum(mm.tension_exit, mm.tension_platform), axis=1)
    top_mv = np.max(np.maximum(cat.tension_exit, cat.tension_platform), axis=1)
    assert np.all(top <= top_mv * (1 + 1e-9))
    paper = ns["paper"]
    counts = paper.counts()
    assert (counts["ok"], counts["diverged"], counts["not-converged"]) == (74, 26, 1)
    assert round(float(paper.residual[paper.feasible].max()), 1) == 5.8
    assert ns["explorer"].STATUS_NAMES[paper.status[0]] == "diverged"
    ns = after[_where(blocks, "field_robot_8_cable_crossed")]
    stretch = ns["res"].stretched_length - ns["res"].length
    assert np.all((stretch > 0.019) & (stretch < 0.025))       # "about 0.02 m"


@pytest.mark.slow
def test_the_study_examples_run(tmp_path):
    """Every block, the study's included (load, run, report, read the outputs, decide
    again), runs as written: the run is complete and its report written, as docs/api.md's
    comments say."""
    ns = _run(_blocks(), tmp_path)[-1]
    assert ns["summary"].complete
    page = tmp_path / ns["page"]          # a path relative to where the examples ran
    assert page.resolve() == (tmp_path / "reports" / "camera" / "index.html").resolve()
    assert page.is_file()
    assert len(ns["best"]) == 1
    assert {"meets_requirements", "pareto", "rank"} <= set(ns["decided"].columns)
