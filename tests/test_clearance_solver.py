"""Clearance as part of feasibility (docs/physics.md §9): the solver honours the environment.

Every expected value here comes from an independent computation in the test itself: each
cable's curve sampled from the closed-form catenary (docs/physics.md §2) with the solver's
H and V_A, distances to the floor and to boxes computed point by point, and scipy searches
over the chord tensions.
"""

import math
from dataclasses import fields, replace

import numpy as np
import pytest
from scipy.optimize import least_squares, minimize

from explorer.physics import Environment, Obstacle
from explorer.physics.catenary import cable_state
from explorer.physics.geometry import cable_geometry
from explorer.solvers import solve_tensions
from explorer.solvers._intervals import cable_interval
from explorer.solvers.feasibility import pairwise_certificate, split_certificate
from explorer.solvers.tolerances import COMPASS_STEPS, SPLIT_BOXES
from explorer.study import load_robot

from .conftest import CAMERA_ROBOT, CONFIG_CAMERA_ROBOT, ROOT

PITCH = load_robot(ROOT / "configs" / "pitch_camera_4_cable.yaml")
CAMERA = load_robot(CAMERA_ROBOT)
MM = 1e-3


def _curve(a, b, H, V_A, w, n=1000):
    """(n, 3) world points of the inextensible catenary from a to b with H, V_A (§2)."""
    d = b - a
    span = np.hypot(d[0], d[1])
    u = d[:2] / span
    xi = np.linspace(0.0, span, n)
    if w == 0.0:
        z = xi * d[2] / span
    else:
        c = H / w
        s_a = V_A / H
        z = c * (np.cosh(xi / c + np.arcsinh(s_a)) - np.sqrt(1 + s_a**2))
    return np.column_stack([a[0] + xi * u[0], a[1] + xi * u[1], a[2] + z])


def _box_distance(p, lo, hi):
    """Signed Euclidean distance of points p (n, 3) to the box [lo, hi] (negative inside)."""
    outside = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    inside = np.min(np.minimum(p - lo, hi - p), axis=1)
    return np.where(np.all((p >= lo) & (p <= hi), axis=1), -inside,
                    np.linalg.norm(outside, axis=1))


def _sampled_clearance(points, a, b, env):
    """Smallest distance of sampled points beyond the attachment radius of both ends."""
    keep = (np.linalg.norm(points - a, axis=1) >= env.radius) \
        & (np.linalg.norm(points - b, axis=1) >= env.radius)
    p = points[keep]
    if not len(p):
        return np.inf
    d = p[:, 2] - env.floor
    for box in env.obstacles:
        d = np.minimum(d, _box_distance(p, box.minimum, box.maximum))
    return float(np.min(d))


def _sampled(robot, pose, res_row_H, res_row_V, w, n=1000):
    out = []
    for i, exit_ in enumerate(robot.exit_points):
        a = np.asarray(pose[:3], float)
        out.append(_sampled_clearance(_curve(a, exit_, res_row_H[i], res_row_V[i], w[i], n),
                                      a, exit_, robot.environment))
    return np.array(out)


def _pitch_with_boxes():
    env = Environment(floor=0.0, clearance=2.0, obstacles=(
        Obstacle("north-stand", np.array([0.0, 92.0, 0.0]), np.array([125.0, 104.0, 18.0])),
        Obstacle("camera-tower", np.array([60.0, -8.0, 0.0]), np.array([66.0, -2.0, 14.0])),
        Obstacle("canopy", np.array([0.0, 92.0, 19.0]), np.array([125.0, 104.0, 24.0]))))
    return replace(PITCH, environment=env)


def _poses(n, seed=11, top=20.0):
    """Poses over the pitch study's workspace, z from 2 m to ``top`` [m]."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(10, 115, n), rng.uniform(11, 79, n),
                            rng.uniform(2, top, n)])


@pytest.mark.slow
def test_every_ok_pose_clears_the_floor_and_each_box():
    """Every ok pose of the pitch robot (floor, two stands on the ground and a canopy) keeps
    each cable's curve, sampled at 1,000 points from the closed-form catenary with the
    solver's H and V_A, at least `clearance` from the floor and every box, to 1 mm; and the
    stored clearance_i, an exact minimum, lie below the minimum over 20,000 samples by at
    most 1 cm (the sampling's own error) and never above it by more than 1e-9 m."""
    robot = _pitch_with_boxes()
    poses = _poses(300)
    for model in ("catenary", "straight"):
        res = solve_tensions(robot, poses, model=model)
        w = robot.weight_per_length if model == "catenary" else np.zeros(4)
        ok = np.flatnonzero(res.status == 0)
        assert len(ok) > 200
        for k in ok:
            sampled = _sampled(robot, poses[k], res.horizontal[k], res.vertical[k], w)
            assert np.all(sampled >= 2.0 - MM), (model, poses[k], sampled)
            dense = _sampled(robot, poses[k], res.horizontal[k], res.vertical[k], w, 20000)
            assert np.all(res.clearance[k] <= dense + 1e-9), (res.clearance[k], dense)
            assert np.all(res.clearance[k] >= dense - 1e-2), (res.clearance[k], dense)


def test_cables_below_the_floor_are_lifted_or_proved_infeasible():
    """Poses that are ok without the environment with a cable below the clearance (sampled)
    become ok with that cable's chord tension raised (its curve then clears), or
    infeasible-clearance; never ok with the cable below."""
    poses = _poses(1000, seed=3, top=4.0)
    free = solve_tensions(replace(PITCH, environment=None), poses)
    held = solve_tensions(PITCH, poses)
    w = PITCH.weight_per_length
    low = 0
    for k in np.flatnonzero(free.status == 0):
        before = _sampled(PITCH, poses[k], free.horizontal[k], free.vertical[k], w)
        if np.all(before >= 2.0 - MM):
            continue
        low += 1
        assert held.status_names[k] in ("ok", "infeasible-clearance")
        if held.status[k] == 0:
            after = _sampled(PITCH, poses[k], held.horizontal[k], held.vertical[k], w)
            assert np.all(after >= 2.0 - MM)
            raised = before < 2.0 - MM
            assert np.all(held.horizontal[k][raised] > free.horizontal[k][raised])
    assert low >= 10


def _chord_clear_bound(robot, pose, i, c):
    """Smallest chord tension [N] at which cable i clears the floor by c (bisection on the
    sampled curve, 4,000 points; the clearance rises with the tension, docs/physics.md §9)."""
    exit_ = robot.exit_points[i]
    a = np.asarray(pose, float)
    span, rise, _, _ = cable_geometry(robot.exit_points[i:i + 1], a[None, :])
    w = robot.weight_per_length[i]

    def clear(x):
        st = cable_state(span, rise, np.array([[w]]), np.array([[x]]))
        pts = _curve(a, exit_, st.horizontal_tension[0, 0], st.vertical_platform[0, 0], w,
                     4000)
        return _sampled_clearance(pts, a, exit_, robot.environment) >= c

    lo, hi = 1.0, 1e6
    if clear(lo):
        return lo
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if clear(mid) else (mid, hi)
    return hi


def _equilibrium(robot, pose):
    span, rise, ux, uy = cable_geometry(robot.exit_points, np.asarray(pose, float)[None, :])
    chord = np.hypot(span, rise)[0]
    alpha = span[0] / chord
    w = robot.weight_per_length[None, :]

    def state(x):
        return cable_state(span, rise, w, x[None, :])

    def rows(x):
        st = state(x)
        H = alpha * x
        return np.array([np.sum(H * ux[0]), np.sum(H * uy[0]),
                         np.sum(st.vertical_platform[0])]) - robot.wrench

    return state, rows, alpha


@pytest.mark.slow
def test_optimum_under_the_clearance_matches_a_multistart_search():
    """Poses whose optimum is held by the clearance: the solver's min-variance answer
    equals the best of a multistart SLSQP over the chord tensions with the equilibrium rows
    as equalities, the tension bounds as inequalities and each cable's clearance bound
    (found by bisection on the sampled curve) as a lower bound."""
    poses = _poses(1000, seed=5, top=4.0)
    res = solve_tensions(PITCH, poses)
    picked = np.flatnonzero((res.status == 0) & (res.limit_names == "clearance"))[:3]
    assert len(picked) >= 2
    rng = np.random.default_rng(0)
    for k in picked:
        pose = poses[k]
        state, rows, alpha = _equilibrium(PITCH, pose)
        lower = np.array([_chord_clear_bound(PITCH, pose, i, 2.0) for i in range(4)])

        def variance(x):
            H = alpha * x
            return np.mean((H - H.mean()) ** 2)

        cons = [{"type": "eq", "fun": rows},
                {"type": "ineq", "fun": lambda x: state(x).tension_lowest[0] - 50.0},
                {"type": "ineq", "fun": lambda x: 3e4 - state(x).tension_exit[0]}]
        best = None
        for _ in range(12):
            x0 = lower * rng.uniform(1.0, 3.0, 4)
            r = minimize(variance, x0, method="SLSQP", constraints=cons,
                         bounds=[(b, 3e4) for b in lower],
                         options={"ftol": 1e-14, "maxiter": 500})
            if r.success and np.max(np.abs(rows(r.x))) < 1e-6 * PITCH.wrench[2]:
                if best is None or r.fun < best.fun:
                    best = r
        assert best is not None
        x_solver = res.horizontal[k] / alpha
        assert variance(x_solver) <= best.fun * (1 + 1e-6) + 1e-9
        np.testing.assert_allclose(x_solver, best.x, rtol=2e-4)


@pytest.mark.slow
def test_infeasible_clearance_is_confirmed_by_a_feasibility_search():
    """Poses called infeasible-clearance: a multistart least-squares search for an
    equilibrium with every cable at or above its clearance bound (bisection on the sampled
    curve) and within its tension bounds leaves a residual of at least 1e-4 m g; and without
    the environment the same pose is ok (the clearance is the reason)."""
    poses = _poses(1000, seed=3, top=4.0)
    res = solve_tensions(PITCH, poses)
    picked = np.flatnonzero(res.status_names == "infeasible-clearance")[:3]
    assert len(picked) >= 1
    free = solve_tensions(replace(PITCH, environment=None), poses[picked])
    assert np.all(free.status == 0)
    rng = np.random.default_rng(1)
    for k in picked:
        pose = poses[k]
        state, rows, _ = _equilibrium(PITCH, pose)
        lower = np.array([_chord_clear_bound(PITCH, pose, i, 2.0) for i in range(4)])
        cons = [{"type": "ineq", "fun": lambda x: state(x).tension_lowest[0] - 50.0},
                {"type": "ineq", "fun": lambda x: 3e4 - state(x).tension_exit[0]}]
        best = np.inf
        for _ in range(12):
            x0 = lower * rng.uniform(1.0, 4.0, 4)
            r = minimize(lambda x: np.sum(rows(x) ** 2), x0, method="SLSQP",
                         constraints=cons, bounds=[(b, 3e4) for b in lower],
                         options={"ftol": 1e-14, "maxiter": 500})
            best = min(best, np.sqrt(r.fun))
        assert best > 1e-4 * PITCH.wrench[2], (pose, best)


def _camera_with(**env):
    return replace(CAMERA, environment=Environment(floor=0.0, clearance=0.5, **env))


def test_a_roof_the_chord_crosses_but_the_sagging_cable_passes_under():
    """Camera robot, pose (50, 45, 5) m: cable 1's chord to (0, 0, 23) m passes (25, 22.5,
    14) m; with H = 696 N its catenary sags about 1.5 m below there (w l^2 / 8H). A roof
    spanning 14.3-16 m over x 23-27 m is cleared by the sagging cable by its 0.5 m (ok,
    though the chord passes through it); a canopy reaching from 0.5 m to 15 m holds the
    cable at every tension of its interval (its point there lies in the box at both ends):
    infeasible-clearance."""
    pose = np.array([[50.0, 45.0, 5.0]])
    roof = _camera_with(obstacles=(Obstacle("roof", np.array([23.0, 20.5, 14.3]),
                                            np.array([27.0, 24.5, 16.0])),))
    res = solve_tensions(roof, pose)
    assert res.status_names[0] == "ok"
    chord = np.linspace(pose[0], CAMERA.exit_points[0], 1001)
    assert np.min(_box_distance(chord, np.array([23.0, 20.5, 14.3]),
                                np.array([27.0, 24.5, 16.0]))) < 0
    sampled = _sampled(roof, pose[0], res.horizontal[0], res.vertical[0],
                       CAMERA.weight_per_length)
    assert sampled[0] >= 0.5 - MM
    wall = _camera_with(obstacles=(Obstacle("canopy", np.array([23.0, 20.5, 0.5]),
                                            np.array([27.0, 24.5, 15.0])),))
    res = solve_tensions(wall, pose)
    assert res.status_names[0] == "infeasible-clearance"
    assert res.limit_names[0] == "clearance" and res.limit_cable[0] == 1


@pytest.mark.parametrize("robot, pose, status, limit", [
    (CAMERA, [150.0, 45.0, 5.0], "infeasible-reach", "reach"),
    (replace(CAMERA, max_tension=np.full(4, 100.0)), [50.0, 45.0, 5.0], "infeasible-bounds",
     "max_tension"),
    (replace(CAMERA, min_tension=np.full(4, 1500.0), max_tension=np.full(4, 5e4)),
     [50.0, 45.0, 10.0], "infeasible-bounds", "min_tension"),
    (PITCH, [113.96, 27.67, 2.73], "infeasible-clearance", "clearance"),
])
def test_limit_names_why_a_pose_fails(robot, pose, status, limit):
    """Robots built to fail each way: outside the exits' hull (reach); a 100 N T_max for a
    490 N platform (max_tension); a 1.5 kN T_min on four cables, whose vertical pulls at
    (50, 45, 10) m (about 0.15 x 1.5 kN each, the catenary's slope at the platform) exceed the
    490 N weight (min_tension); the pitch robot 2.7 m above the pitch near
    its east edge, where the far cable to (0, 0, 35) m cannot be lifted 2 m clear without
    lifting the platform (clearance, cable 1; ok without the environment)."""
    res = solve_tensions(robot, np.array([pose]))
    assert res.status_names[0] == status
    assert res.limit_names[0] == limit
    if limit == "clearance":
        assert res.limit_cable[0] == 1


def test_limit_of_ok_poses_is_the_bound_that_binds():
    """Poses that are ok: a limit min_tension / max_tension / clearance names a cable at that bound
    (its lowest tension at T_min, its largest at T_max, its clearance at c, each to 1e-6
    relative), and `none` leaves every cable strictly inside its bounds."""
    robot = replace(PITCH, max_tension=np.full(4, 450.0), min_tension=np.full(4, 80.0))
    poses = _poses(400, seed=9, top=5.0)
    res = solve_tensions(robot, poses)
    names = res.limit_names
    seen = set()
    for k in np.flatnonzero(res.status == 0):
        i = res.limit_cable[k] - 1
        upper = np.maximum(res.tension_platform[k], res.tension_exit[k])
        v_b = res.vertical[k] + robot.weight_per_length * res.length[k]
        dips = (res.vertical[k] < 0) & (v_b > 0)         # a "U": the vertex carries H (§2)
        lowest = np.where(dips, res.horizontal[k],
                          np.minimum(res.tension_platform[k], res.tension_exit[k]))
        if names[k] == "max_tension":
            assert upper[i] == pytest.approx(450.0, rel=1e-6)
        elif names[k] == "min_tension":
            assert lowest[i] == pytest.approx(80.0, rel=1e-6)
        elif names[k] == "clearance":
            assert res.clearance[k, i] == pytest.approx(2.0, rel=1e-6)
        else:
            assert names[k] == "none"
            assert np.all(upper < 450.0 * (1 - 1e-7)) and np.all(res.clearance[k] > 2.0)
        seen.add(names[k])
    assert {"none", "clearance", "max_tension"} <= seen, seen


def test_the_configs_camera_robot_is_the_papers_over_the_ground():
    """configs/liu_qiu_2015_camera_robot.yaml is the paper's robot as published (Table 1 of
    Liu & Qiu, the copy in tests/data) with the ground under it: the floor at z = 0 and a
    0.5 m clearance, which the paper does not give (its heights are heights above the
    ground); nothing else differs."""
    config = load_robot(CONFIG_CAMERA_ROBOT)
    assert config.environment == Environment(floor=0.0, clearance=0.5)
    assert CAMERA.environment is None
    for field in fields(CAMERA):
        if field.name != "environment":
            np.testing.assert_array_equal(getattr(config, field.name),
                                          getattr(CAMERA, field.name), err_msg=field.name)


@pytest.mark.slow
def test_the_papers_method_checks_its_distribution_against_the_environment():
    """The paper's method does not know the environment (docs/physics.md §9): on the camera
    robot with a floor and a 12 m tower under cable 1, a pose whose distribution leaves a
    cable closer than the clearance to the floor or the tower (by the brute-force sampled
    clearance of this file, 20,000 points, 1 mm) is not-converged with limit clearance and
    that cable; every other pose keeps the distribution and the status of the robot without
    an environment, with clearance_i the stored minimum (1 cm of the samples). Poses around
    the middle, where the paper's fixed point converges."""
    env = Environment(floor=0.0, clearance=0.5, obstacles=(
        Obstacle("tower", np.array([20.0, 17.5, 0.0]), np.array([30.0, 27.5, 12.0])),))
    robot = replace(CAMERA, environment=env)
    grid = np.stack(np.meshgrid(np.linspace(40.0, 60.0, 5), np.linspace(35.0, 55.0, 5),
                                [4.0, 8.0, 12.0]), axis=-1).reshape(-1, 3)
    free = solve_tensions(CAMERA, grid, method="liu-qiu-2015")
    res = solve_tensions(robot, grid, method="liu-qiu-2015")
    w = CAMERA.weight_per_length
    flagged = kept = 0
    for k in np.flatnonzero(free.status == 0):
        sampled = _sampled(robot, grid[k], free.horizontal[k], free.vertical[k], w, 20000)
        if np.all(sampled >= 0.5 + MM):
            kept += 1
            assert res.status[k] == 0
            np.testing.assert_array_equal(res.tension_exit[k], free.tension_exit[k])
            np.testing.assert_allclose(res.clearance[k], sampled, atol=1e-2)
        elif np.any(sampled < 0.5 - MM):
            flagged += 1
            assert res.status_names[k] == "not-converged"
            assert res.limit_names[k] == "clearance"
            assert sampled[res.limit_cable[k] - 1] < 0.5
            assert np.all(np.isnan(res.tension_exit[k]))
    assert flagged >= 10 and kept >= 10
    np.testing.assert_array_equal(res.status[free.status != 0], free.status[free.status != 0])


# the camera robot's design of 25 kg under pulleys 30 m up, over its ground: at (10, 20) m the
# poses up to z = 10.2 m cannot keep cable 3 clear of the ground, and from about 10.21 m they
# can (a multistart search, below); one weak-duality certificate leaves a band of ~0.25 m
# below that edge unproved (its convex hull holds the wrench there)
EDGE = replace(CAMERA, platform_mass=25.0, exit_points=CAMERA.exit_points + [0.0, 0.0, 7.0],
               environment=Environment(floor=0.0, clearance=0.5))


def _edge_box(pose):
    """The raised box: each cable's tension interval (tension bounds), its lower end lifted
    to the cable's clearance bound (bisection on the sampled curve, _chord_clear_bound)."""
    span, rise, ux, uy = cable_geometry(EDGE.exit_points, np.asarray(pose, float)[None, :])
    lo = np.empty(4)
    hi = np.empty(4)
    for i in range(4):
        lo[i], hi[i] = cable_interval(span[0, i], rise[0, i], EDGE.weight_per_length[i],
                                      math.inf, EDGE.min_tension[i], EDGE.max_tension[i])
        lo[i] = max(lo[i], _chord_clear_bound(EDGE, pose, i, 0.5))
    return span[0], rise[0], ux[0], uy[0], lo, hi


def _least_residual(pose, lo, hi):
    """Least equilibrium residual [N] in the box [lo, hi] of chord tensions: scipy's bounded
    least squares from 40 starts uniform on log x (hi capped at 3 kN for the starts)."""
    _, rows, _ = _equilibrium(EDGE, pose)
    rng = np.random.default_rng(2)
    best = np.inf
    for _ in range(40):
        x0 = np.exp(rng.uniform(np.log(lo), np.log(np.minimum(hi, 3e3))))
        r = least_squares(rows, x0, bounds=(lo, hi), x_scale="jac", xtol=1e-15, ftol=1e-15,
                          gtol=1e-15)
        best = min(best, np.linalg.norm(r.fun))
    return best


@pytest.mark.slow
@pytest.mark.parametrize("z", [10.0, 10.1, 10.2])
def test_a_box_that_one_certificate_cannot_prove_is_proved_in_pieces(z):
    """Below the edge of the feasible set one pairwise certificate (with its full compass
    search) proves nothing, while the split certificate (docs/physics.md §5) proves every
    piece of a bisection; the solver then calls the pose infeasible-clearance, for
    min-variance and min-max, where it was not-converged. The verdict is confirmed by a
    multistart least-squares search for an equilibrium in the raised box (tension bounds and
    the sampled clearance bounds, as in test_infeasible_clearance_is_confirmed_by_a_...):
    its residual stays above 1e-4 m g."""
    pose = [10.0, 20.0, z]
    l, h, ux, uy, lo, hi = _edge_box(pose)
    w = EDGE.weight_per_length.copy()
    alpha = l / np.hypot(l, h)
    work = [np.empty(4) for _ in range(5)]
    hint = np.sqrt(lo * hi)
    assert not pairwise_certificate(l, h, w, alpha, ux, uy, lo, hi, EDGE.wrench, hint,
                                    *work[:4], np.empty(3), np.int64(COMPASS_STEPS))
    stack = np.empty((2 * SPLIT_BOXES + 2, 4))
    assert split_certificate(l, h, w, alpha, ux, uy, lo, hi, EDGE.wrench, hint, *work[:4],
                             np.empty(3), stack)
    for objective in ("min-variance", "min-max"):
        res = solve_tensions(EDGE, np.array([pose]), objective=objective)
        assert res.status_names[0] == "infeasible-clearance", objective
        assert res.limit_names[0] == "clearance"
    best = _least_residual(pose, lo, hi)
    assert best > 1e-4 * EDGE.wrench[2], best


@pytest.mark.slow
def test_just_above_the_edge_the_pose_is_solved():
    """At z = 10.3 m, above the edge of the test before, the solver's answer is ok and keeps
    cable 3 at the clearance (its limit), and the multistart search of that test finds an
    equilibrium in the raised box (residual below 1e-6 m g)."""
    pose = [10.0, 20.0, 10.3]
    res = solve_tensions(EDGE, np.array([pose]))
    assert res.status_names[0] == "ok"
    assert res.limit_names[0] == "clearance" and res.limit_cable[0] == 3
    assert abs(res.clearance[0, 2] - 0.5) < 1e-6
    _, _, _, _, lo, hi = _edge_box(pose)
    best = _least_residual(pose, lo, hi)
    assert best < 1e-6 * EDGE.wrench[2], best
