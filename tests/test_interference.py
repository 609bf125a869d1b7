"""Distance between cables' curves (explorer.physics.interference).

Expected values come from a brute force written out here: each curve sampled at 1,000 points
from the closed-form catenary of docs/physics.md §2 and §9 (not via the module), the
exclusion spheres applied to the samples, all pairwise distances, then a second sampling of
1,000 points around the best pair (so the reference's own error is far below the 1 cm
tolerance); from hand-computed segment-segment distances of straight cables; and from the
geometry of the 8-cable robot's crossed pairs.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from explorer.physics.geometry import cable_geometry, rotation_matrices
from explorer.physics.interference import cables_gap, cables_gap_work_size, pair_gap
from explorer.solvers import solve_tensions
from explorer.study import load_robot

from .conftest import CAMERA_ROBOT

ROOT = Path(__file__).resolve().parents[1]
FIELD = ROOT / "tests" / "data" / "field_robot_8_cable_rigid.yaml"
CAMERA = CAMERA_ROBOT
N_BRUTE = 1000
# the test's promise: the module agrees with the brute force to 1 cm (the module itself aims
# at 1 mm; the refined brute force is good to about 0.1 mm)
CM = 1e-2
# exclusion sphere used in the tests [m]
GAP = 0.3


def curve_points(a, u, l, h, w, H, V_A, x0=0.0, x1=None, n=N_BRUTE):
    """World points of an inextensible cable for ``x0 <= xi <= x1``, docs/physics.md §2, (n, 3).

    z(x) = a [cosh(x / a + asinh s_A) - sqrt(1 + s_A^2)], a = H / w, s_A = V_A / H; the chord
    for w = 0.
    """
    xi = np.linspace(x0, l if x1 is None else x1, n)
    if w == 0.0:
        z = xi * h / l
    else:
        aa, sa = H / w, V_A / H
        z = aa * (np.cosh(xi / aa + np.arcsinh(sa)) - np.sqrt(1.0 + sa * sa))
    return xi, np.column_stack([a[0] + xi * u[0], a[1] + xi * u[1], a[2] + z])


def brute_gap(ai, ui, ci, aj, uj, cj, gap):
    """Brute-force distance of two cables; ``c = (l, h, w, H, V_A)``, exclusion as the module's.

    When the attachments lie within ``gap`` of each other, each cable's samples within ``gap``
    of its own attachment are dropped. The best sampled pair is refined by a second sampling
    of each curve over the neighbouring sample intervals.
    """
    near = np.linalg.norm(np.subtract(ai, aj)) < gap

    def sample(a, u, c, x0=0.0, x1=None):
        xi, p = curve_points(a, u, *c, x0=x0, x1=x1)
        ok = np.linalg.norm(p - np.asarray(a), axis=1) >= gap if near else np.ones(len(xi), bool)
        return xi, p, ok

    xi_i, p, ok_i = sample(ai, ui, ci)
    xi_j, q, ok_j = sample(aj, uj, cj)
    d = np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2)
    d[~ok_i, :] = np.inf
    d[:, ~ok_j] = np.inf
    search = d
    if near:
        # cables from one attachment diverge from it: a minimum where either measured arc
        # starts (on the sphere) is not a contact; only local minima of the grid beyond it
        # count (docs/physics.md §9)
        padded = np.pad(d, 1, constant_values=np.inf)
        local = np.ones(d.shape, bool)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if di or dj:
                    local &= d <= padded[1 + di:1 + di + d.shape[0], 1 + dj:1 + dj + d.shape[1]]
        local[np.argmax(ok_i), :] = False
        local[:, np.argmax(ok_j)] = False
        search = np.where(local, d, np.inf)
        if not np.isfinite(search).any():
            return np.inf, np.inf
    k, m = np.unravel_index(np.argmin(search), d.shape)
    coarse = search[k, m]
    # the neighbouring intervals of the full grid (they reach the sphere if k is the first
    # sample kept)
    _, fi, oki = sample(ai, ui, ci, xi_i[max(k - 1, 0)], xi_i[min(k + 1, N_BRUTE - 1)])
    _, fj, okj = sample(aj, uj, cj, xi_j[max(m - 1, 0)], xi_j[min(m + 1, N_BRUTE - 1)])
    fine = np.linalg.norm(fi[oki][:, None, :] - fj[okj][None, :, :], axis=2).min()
    if near:
        fine = max(fine, coarse - 0.02)    # the refinement may reach back to the sphere
    return coarse, min(fine, coarse)


def assert_pair(g, coarse, fine):
    """The module's pair distance against the brute force's (1 cm; inf where neither finds
    an approach of two cables from one attachment)."""
    if math.isinf(fine):
        assert math.isinf(g)
        return
    assert g <= coarse + 1e-9
    assert g == pytest.approx(fine, abs=CM)


def pose_arrays(robot, poses):
    """Per-pose argument tuples of the module's functions, from the project's tension solve."""
    res = solve_tensions(robot, poses, model="catenary")
    assert np.all(res.status == 0)
    m = robot.exit_points.shape[0]
    if robot.rigid:
        arms = np.einsum("nij,mj->nmi", rotation_matrices(poses), robot.attachments)
    else:
        arms = np.zeros((len(poses), m, 3))
    l, h, ux, uy = cable_geometry(robot.exit_points, poses, arms)
    w = np.broadcast_to(robot.weight_per_length, (m,)).astype(float).copy()
    ea = np.full(m, np.inf)
    out = []
    for n in range(len(poses)):
        out.append((poses[n, 0], poses[n, 1], poses[n, 2], np.ascontiguousarray(arms[n]),
                    ux[n].copy(), uy[n].copy(), l[n].copy(), h[n].copy(), w, ea,
                    res.horizontal[n].copy(), res.vertical[n].copy(), res.length[n].copy()))
    return out


def cable_of(args, i):
    """``(A, u, (l, h, w, H, V_A))`` of cable ``i`` from an argument tuple."""
    px, py, pz, arm, ux, uy, l, h, w, ea, H, V_A, L0 = args
    a = (px + arm[i, 0], py + arm[i, 1], pz + arm[i, 2])
    return a, (ux[i], uy[i]), (l[i], h[i], w[i], H[i], V_A[i])


@pytest.fixture(scope="module")
def field_robot():
    """The 8-cable field robot, inextensible cables."""
    return dataclasses.replace(load_robot(FIELD), cable_stiffness=np.inf)


def field_poses():
    """Poses with small roll/pitch/yaw inside the field robot's frame."""
    rng = np.random.default_rng(7)
    n = 6
    return np.column_stack([rng.uniform(-15, 15, n), rng.uniform(-10, 10, n),
                            rng.uniform(5, 15, n), rng.uniform(-0.08, 0.08, (n, 3))])


@pytest.mark.slow
def test_field_robot_matches_brute_force(field_robot):
    """Every pair of the 8-cable robot at six tilted poses, and cables_gap, vs the brute force.

    The module's distance is that of two points on the curves, so it is never above the
    coarse sampled minimum (up to rounding, 1e-9 m); it agrees with the refined one to 1 cm.
    """
    work = np.empty(cables_gap_work_size(8))
    pair = np.zeros(2, np.int64)
    for args in pose_arrays(field_robot, field_poses()):
        table = np.full((8, 8), np.inf)
        for i in range(8):
            for j in range(i + 1, 8):
                g = pair_gap(i, j, *args, GAP)
                coarse, fine = brute_gap(*cable_of(args, i), *cable_of(args, j), GAP)
                assert_pair(g, coarse, fine)
                table[i, j] = g
        best = cables_gap(*args, GAP, work, pair)
        # cables_gap may stop at the first pair closer than 1e-6 m
        assert best == pytest.approx(table.min(), abs=1e-6)
        assert table[pair[0], pair[1]] == pytest.approx(best, abs=1e-6)


def test_camera_robot_shared_attachment(camera_robot):
    """The point-mass camera robot (Liu & Qiu 2015): all four cables start at one point.

    With the exclusion sphere, every pair against the brute force (1 cm); without it
    (gap = 0) the cables meet at the attachment: distance 0.
    """
    poses = np.array([[50.0, 45.0, 5.0], [25.0, 25.0, 5.0], [65.0, 53.0, 18.0],
                      [10.0, 80.0, 2.0]])
    work = np.empty(cables_gap_work_size(4))
    pair = np.zeros(2, np.int64)
    for args in pose_arrays(camera_robot, poses):
        gaps = []
        for i in range(4):
            for j in range(i + 1, 4):
                g = pair_gap(i, j, *args, GAP)
                coarse, fine = brute_gap(*cable_of(args, i), *cable_of(args, j), GAP)
                assert_pair(g, coarse, fine)
                assert pair_gap(i, j, *args, 0.0) == pytest.approx(0.0, abs=1e-9)
                gaps.append(g)
        assert cables_gap(*args, GAP, work, pair) == pytest.approx(min(gaps), abs=1e-6)


def test_field_robot_crossed_pairs_touch(field_robot):
    """The crossed pairs 1-3, 2-8, 4-6, 5-7 (1-based) meet at level poses.

    Source: the robot file's geometry. Cables 1 and 3 leave attachments (-1, 0.75, 0.5) and
    (1, 0.75, 0.5) for exits (29, 20, 25) and (-29, 20, 25): both chords share their (y, z)
    line, so with the platform level they lie in one plane and cross at 1/30 of their length.
    The sagging curves pass over the chords' plan crossing at heights that differ by their
    sags' difference there: at the centre, by the mirror symmetry x -> -x, not at all (0);
    elsewhere that vertical separation (computed here from the closed form) bounds the
    distance from above. The other crossed pairs are the same by the robot's symmetries.
    """
    poses = np.array([[0.0, 0.0, 10.0, 0.0, 0.0, 0.0], [5.0, 3.0, 12.0, 0.0, 0.0, 0.0],
                      [-12.0, 6.0, 8.0, 0.0, 0.0, 0.0], [10.0, -8.0, 15.0, 0.0, 0.0, 0.0]])
    crossed = [(0, 2), (1, 7), (3, 5), (4, 6)]
    for n, args in enumerate(pose_arrays(field_robot, poses)):
        for i, j in crossed:
            g = pair_gap(i, j, *args, GAP)
            (ai, ui, ci), (aj, uj, cj) = cable_of(args, i), cable_of(args, j)
            # plan crossing: ai + xi ui = aj + xj uj
            xi, xj = np.linalg.solve(np.array([[ui[0], -uj[0]], [ui[1], -uj[1]]]),
                                     np.subtract(aj[:2], ai[:2]))
            zi = curve_points(ai, ui, *ci, x0=xi, x1=xi, n=1)[1][0, 2]
            zj = curve_points(aj, uj, *cj, x0=xj, x1=xj, n=1)[1][0, 2]
            if n == 0:
                assert g == pytest.approx(0.0, abs=1e-6)
            assert g <= abs(zi - zj) + 1e-9
            coarse, fine = brute_gap(ai, ui, ci, aj, uj, cj, GAP)
            assert g == pytest.approx(fine, abs=CM)


def straight(cables, gap=0.0):
    """``pair_gap(0, 1, ...)`` for straight cables ``[(A, exit), ...]``."""
    m = len(cables)
    a = np.array([c[0] for c in cables], float)
    b = np.array([c[1] for c in cables], float)
    d = b - a
    l = np.hypot(d[:, 0], d[:, 1])
    ux = np.where(l > 0, d[:, 0] / np.where(l > 0, l, 1), 0.0)
    uy = np.where(l > 0, d[:, 1] / np.where(l > 0, l, 1), 0.0)
    args = (0.0, 0.0, 0.0, a, ux, uy, l, d[:, 2].copy(), np.zeros(m), np.full(m, np.inf),
            np.ones(m), np.zeros(m), np.hypot(l, d[:, 2]))
    return pair_gap(0, 1, *args, gap)


@pytest.mark.parametrize(("cables", "expected"), [
    # perpendicular skew segments, closest points interior: the offset 1 m in z
    ([((0, 0, 0), (10, 0, 0)), ((5, -5, 1), (5, 5, 1))], 1.0),
    # the closest points are an end of the first and an interior point of the second:
    # (10, 0, 0) to (12, 0, 1): sqrt(2^2 + 1^2)
    ([((0, 0, 0), (10, 0, 0)), ((12, -5, 1), (12, 5, 1))], math.sqrt(5.0)),
    # two ends: (10, 0, 0) to (12, 3, 1)
    ([((0, 0, 0), (10, 0, 0)), ((12, 3, 1), (12, 9, 1))], math.sqrt(14.0)),
    # parallel segments 2 m apart, overlapping in x
    ([((0, 0, 0), (10, 0, 0)), ((4, 0, 2), (20, 0, 2))], 2.0),
    # crossing segments, one rising: they meet at (5, 0, 1)
    ([((0, 0, 0), (10, 0, 2)), ((5, -5, 1), (5, 5, 1))], 0.0),
    # a vertical cable (span 0) at 3 m from a horizontal one's end
    ([((0, 0, 0), (10, 0, 0)), ((13, 0, -5), (13, 0, 5))], 3.0),
])
def test_straight_cables_segment_distance(cables, expected):
    """Straight cables (w = 0): the segment-segment distance, computed by hand."""
    assert straight(cables) == pytest.approx(expected, abs=1e-9)
    assert straight(cables[::-1]) == pytest.approx(expected, abs=1e-9)


def test_straight_cables_exclusion_sphere():
    """Two straight cables from one point at 60 degrees: the measured arcs start ``gap`` out.

    They diverge from the point, so their distance where they leave the sphere, 2 gap sin(30
    deg) = gap, is not a contact, and they never approach again: inf (docs/physics.md §9);
    nothing is measured when the sphere holds a whole cable (inf).
    """
    th = math.radians(60.0)
    cables = [((0, 0, 0), (10, 0, 0)), ((0, 0, 0), (10 * math.cos(th), 10 * math.sin(th), 0))]
    assert straight(cables, gap=0.5) == math.inf
    assert straight(cables, gap=0.0) == pytest.approx(0.0, abs=1e-12)
    assert straight(cables, gap=11.0) == math.inf


def test_cables_gap_no_pair():
    """One cable: no pair, inf and (-1, -1) (the documented convention)."""
    pair = np.zeros(2, np.int64)
    one = np.ones(1)
    g = cables_gap(0.0, 0.0, 0.0, np.zeros((1, 3)), one, 0 * one, 10 * one, one, 0 * one,
                   np.full(1, np.inf), one, 0 * one, 10 * one, 0.1,
                   np.empty(cables_gap_work_size(1)), pair)
    assert g == math.inf
    assert tuple(pair) == (-1, -1)
