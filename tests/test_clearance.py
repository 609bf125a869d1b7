"""Clearance of cables to the floor and to boxes (explorer.physics.clearance).

Expected values come from the closed-form curves written out here (docs/physics.md §2 and
§3), sampled densely and independently of the module, from analytic
limits and from hand-computed box distances.
"""

import math

import numpy as np
import pytest

from explorer.physics.catenary import cable_kernel
from explorer.physics.clearance import (
    _MINIMISER_TOL,
    BEYOND_X_HI,
    CHORD_BLOCKED,
    CLEAR,
    box_distance,
    cable_clearance,
    clearance_bound,
    curve_point,
    sample_curve,
    window_empty,
)
from explorer.physics.elastic import elastic_kernel

NO_BOXES = np.zeros((0, 6))
# brute-force reference: points per cable (their spacing bounds the reference's own error)
N_BRUTE = 20_000
# the module's promise: exact to 1 mm
MM = 1e-3


def state(l, h, w, ea, x):
    """(H, V_A, L0) from the project's cable kernels (the curve itself is computed here)."""
    r = cable_kernel(l, h, w, x) if math.isinf(ea) else elastic_kernel(l, h, w, ea, x)
    return r.H, r.V_A, r.L0


def brute_curve(a, u, l, h, w, ea, H, V_A, L0, n=N_BRUTE):
    """World points of the cable from the closed forms of docs/physics.md §2 and §3, (n, 3)."""
    if w == 0.0 or l == 0.0:
        t = np.linspace(0.0, 1.0, n)
        xi, z = t * l, t * h
    elif math.isinf(ea):
        # docs/physics.md §2: z(x) = a [cosh(x / a + asinh s_A) - sqrt(1 + s_A^2)]
        xi = np.linspace(0.0, l, n)
        aa, sa = H / w, V_A / H
        z = aa * (np.cosh(xi / aa + np.arcsinh(sa)) - np.sqrt(1.0 + sa * sa))
    else:
        # Irvine's elastic catenary along the unstretched arc p (docs/physics.md §3)
        p = np.linspace(0.0, L0, n)
        v = V_A + w * p
        xi = H * p / ea + H / w * (np.arcsinh(v / H) - np.arcsinh(V_A / H))
        z = (V_A * p + w * p * p / 2) / ea + H / w * (np.sqrt(1 + (v / H) ** 2)
                                                        - np.sqrt(1 + (V_A / H) ** 2))
    return np.column_stack([a[0] + xi * u[0], a[1] + xi * u[1], a[2] + z])


def brute_box_distance(p, b, down):
    """Signed distance of points p (n, 3) to box b, written out: outside norm, inside -depth."""
    lo = b[:3].copy()
    if down:
        lo[2] = -np.inf
    d = np.maximum(lo - p, p - b[3:])
    outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
    return outside + np.minimum(d.max(axis=1), 0.0)


def brute_clearance(pts, a, b_end, floor, radius, boxes, selection):
    """Minimum over the sampled points outside both exempt spheres; and the sample spacing."""
    keep = (np.linalg.norm(pts - a, axis=1) > radius) & (np.linalg.norm(pts - b_end, axis=1)
                                                          > radius)
    spacing = np.linalg.norm(np.diff(pts, axis=0), axis=1).max()
    if not keep.any():
        return math.inf, spacing
    q = pts[keep]
    best = math.inf
    if selection != 2 and math.isfinite(floor):
        best = min(best, (q[:, 2] - floor).min())
    for b in boxes:
        down = b[2] <= floor
        if (selection == 1 and not down) or (selection == 2 and down):
            continue
        best = min(best, brute_box_distance(q, b, down).min())
    return best, spacing


def random_cable(rng, kind, slack=0.5, taut=100.0):
    """A random cable and its state: spans 1-150 m, rises +-30 m, w 0.1-50 N/m.

    The chord tension is ``(w c + 1) k`` N with ``k`` log-uniform in ``[slack, taut]``.
    """
    l = rng.uniform(1.0, 150.0)
    h = rng.uniform(-30.0, 30.0)
    w = rng.uniform(0.1, 50.0)
    ea = math.inf
    if kind == "vertical":
        l = 0.0
    elif kind == "straight":
        w = 0.0
    elif kind == "elastic":
        ea = 10.0 ** rng.uniform(5.0, 8.0)
    c = math.hypot(l, h)
    # chord tensions from moderately slack (U-shaped) to taut
    x = (w * c + 1.0) * 10.0 ** rng.uniform(math.log10(slack), math.log10(taut))
    if kind == "elastic":
        x = min(x, 0.3 * ea)
    H, va, L0 = state(l, h, w, ea, x)
    ang = rng.uniform(0.0, 2.0 * math.pi)
    u = np.array([math.cos(ang), math.sin(ang)])
    a = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0.0, 40.0)])
    return a, u, l, h, w, ea, H, va, L0


def random_boxes(rng, pts, floor, k):
    """Boxes around random points of the curve: some down-reaching, some overhanging."""
    boxes = []
    for _ in range(k):
        centre = pts[rng.integers(len(pts))] + rng.normal(0.0, 2.0, 3)
        half = rng.uniform(0.1, 3.0, 3)
        b = np.concatenate([centre - half, centre + half])
        if rng.random() < 0.4:
            b[2] = floor - 1.0              # a stand from the ground
        boxes.append(b)
    return np.array(boxes).reshape(k, 6)


KINDS = ["inextensible"] * 5 + ["elastic"] * 3 + ["vertical", "straight"]


# (seed, slackest and tautest k of random_cable, largest radius [m], most boxes): ordinary
# cables; then very slack and very taut ones with large radii, seed 220 holding a cable whose
# distance inside a box has two minima in neighbouring coarse intervals (a past bug)
BRUTE_CASES = [(s, 0.5, 100.0, 0.3, 5) for s in range(4)] + [(s, 0.05, 1e4, 1.0, 8)
                                                              for s in (220, 221)]


@pytest.mark.parametrize("seed, slack, taut, rmax, kmax", BRUTE_CASES)
def test_cable_clearance_matches_brute_force(seed, slack, taut, rmax, kmax):
    """Expected: the minimum over 20,000 points of the closed-form curve sampled here.

    The exact value must not exceed the brute force by more than 1 mm (the module's promise)
    and not fall below it by more than the sample spacing (distances are 1-Lipschitz along the
    curve, so the brute force overshoots the true minimum by less than one spacing).
    """
    rng = np.random.default_rng(seed if seed >= 100 else 1234 + seed)
    n_checked = 0
    for i in range(60):
        kind = KINDS[i % len(KINDS)]
        a, u, l, h, w, ea, H, va, L0 = random_cable(rng, kind, slack, taut)
        pts = brute_curve(a, u, l, h, w, ea, H, va, L0)
        b_end = pts[-1]
        floor = a[2] - rng.uniform(-5.0, 45.0) if rng.random() < 0.8 else -math.inf
        radius = rng.choice([0.0, 0.05, rng.uniform(0.0, rmax)])
        boxes = random_boxes(rng, pts, floor if math.isfinite(floor) else 0.0,
                             int(rng.integers(0, kmax)))
        for sel in (0, 1, 2):
            exact = cable_clearance(a[0], a[1], a[2], u[0], u[1], l, h, w, ea, H, va, L0,
                                    floor, radius, boxes, sel)
            ref, spacing = brute_clearance(pts, a, b_end, floor, radius, boxes, sel)
            if math.isinf(ref):
                assert math.isinf(exact), (kind, sel)
                continue
            assert ref >= exact - MM, (kind, sel, exact, ref)
            assert exact >= ref - spacing - 1e-9, (kind, sel, exact, ref, spacing)
            n_checked += 1
    assert n_checked > 100


def test_floor_clearance_of_u_shape_is_its_vertex():
    """Expected: the vertex depth a (sqrt(1 + s_A^2) - 1) below A (docs/physics.md §2)."""
    l, h, w = 35.3553, 18.0, 1.8424
    r = cable_kernel(l, h, w, 30.0)            # slack: a U
    assert r.V_A < 0.0
    aa, sa = r.H / w, r.V_A / r.H
    depth = aa * (math.sqrt(1.0 + sa * sa) - 1.0)
    got = cable_clearance(0.0, 0.0, 10.0, 1.0, 0.0, l, h, w, math.inf, r.H, r.V_A, r.L0, 0.0,
                          0.05, NO_BOXES, 1)
    assert got == pytest.approx(10.0 - depth, abs=1e-12)


def test_floor_clearance_at_sphere_crossing():
    """Expected: a rising straight cable is lowest where it leaves A's sphere: radius h / c."""
    got = cable_clearance(0.0, 0.0, 2.0, 1.0, 0.0, 3.0, 4.0, 0.0, math.inf, 0.0, 0.0, 0.0, 0.0,
                          0.5, NO_BOXES, 0)
    assert got == pytest.approx(2.0 + 0.5 * 4.0 / 5.0, abs=1e-15)
    # the whole cable exempt: inf
    got = cable_clearance(0.0, 0.0, 2.0, 1.0, 0.0, 3.0, 4.0, 0.0, math.inf, 0.0, 0.0, 0.0, 0.0,
                          2.6, NO_BOXES, 0)
    assert math.isinf(got)
    # nothing selected: inf
    got = cable_clearance(0.0, 0.0, 2.0, 1.0, 0.0, 3.0, 4.0, 0.0, math.inf, 0.0, 0.0, 0.0, 0.0,
                          0.1, NO_BOXES, 2)
    assert math.isinf(got)


def test_box_distance_hand_values():
    """Expected: distances worked out by hand for a unit cube [0, 1]^3."""
    cube = (0.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    assert box_distance(2.0, 0.5, 0.5, *cube, False) == pytest.approx(1.0)
    assert box_distance(2.0, 2.0, 2.0, *cube, False) == pytest.approx(math.sqrt(3.0))
    assert box_distance(0.5, 0.5, 0.9, *cube, False) == pytest.approx(-0.1)
    assert box_distance(0.5, 0.5, 0.5, *cube, False) == pytest.approx(-0.5)
    assert box_distance(0.5, 0.5, -3.0, *cube, False) == pytest.approx(3.0)
    # down-reaching: the bottom face is gone, a point below is inside, 4 below the top
    assert box_distance(0.5, 0.5, -3.0, *cube, True) == pytest.approx(-0.5)
    assert box_distance(0.5, 0.2, -3.0, *cube, True) == pytest.approx(-0.2)
    assert box_distance(2.0, 0.5, -3.0, *cube, True) == pytest.approx(1.0)


def test_curve_point_end_and_closed_form():
    """Expected: the curve reaches the exit (l, h) at t = 1 (the kernels solve for it) and
    equals the closed forms of docs/physics.md §2 / Irvine (§3), written out here, inside."""
    rng = np.random.default_rng(7)
    for kind in ("inextensible", "elastic", "vertical", "straight"):
        for _ in range(20):
            a, u, l, h, w, ea, H, va, L0 = random_cable(rng, kind)
            xi, z = curve_point(1.0, l, h, w, ea, H, va, L0)
            assert xi == pytest.approx(l, abs=1e-8 * (l + abs(h)))
            assert z == pytest.approx(h, abs=1e-8 * (l + abs(h)))
            pts = brute_curve(np.zeros(3), np.array([1.0, 0.0]), l, h, w, ea, H, va, L0, n=11)
            for j, t in enumerate(np.linspace(0.0, 1.0, 11)):
                xi, z = curve_point(t, l, h, w, ea, H, va, L0)
                assert xi == pytest.approx(pts[j, 0], abs=1e-9 * (l + abs(h) + 1))
                assert z == pytest.approx(pts[j, 2], abs=1e-9 * (l + abs(h) + 1))


def test_curve_point_taut_cable_keeps_its_sag():
    """Expected: mid-span sag of a level cable l^2 / (8a) (1 + l^2 / (48 a^2)), the series of
    a (cosh(l / 2a) - 1); beta = 1e-9, where the direct cosh difference loses all digits."""
    l, w = 100.0, 1.0
    H = w * l / (2.0 * 1e-9)
    aa = H / w
    for ea in (math.inf, 1e30):
        xi, z = curve_point(0.5, l, 0.0, w, ea, H, -0.5 * w * l, l)
        sag = l * l / (8.0 * aa) * (1.0 + l * l / (48.0 * aa * aa))
        assert xi == pytest.approx(0.5 * l, rel=1e-14)
        assert -z == pytest.approx(sag, rel=1e-9)


def test_sample_curve_matches_curve_point():
    """Expected: A and B at the ends, curve_point's values in between (one formula)."""
    l, h, w = 35.3553, 18.0, 1.8424
    r = cable_kernel(l, h, w, 800.0)
    a, u = np.array([1.0, 2.0, 3.0]), np.array([0.6, 0.8])
    pts = sample_curve(a, u, l, h, w, math.inf, r.H, r.V_A, r.L0, n=5)
    assert pts.shape == (5, 3)
    np.testing.assert_allclose(pts[0], a, atol=1e-12)
    np.testing.assert_allclose(pts[-1], [1.0 + 0.6 * l, 2.0 + 0.8 * l, 3.0 + h], atol=1e-9)
    xi, z = curve_point(0.25, l, h, w, math.inf, r.H, r.V_A, r.L0)
    np.testing.assert_allclose(pts[1], [1.0 + 0.6 * xi, 2.0 + 0.8 * xi, 3.0 + z], atol=1e-12)


@pytest.mark.parametrize("kind", ["inextensible", "elastic"])
def test_clearance_monotone_in_chord_tension(kind):
    """Expected (docs/physics.md §9): with fixed ends every point rises as the tension grows, so the
    clearance to the floor and to down-reaching boxes never decreases; checked here on random
    cables, also on the points themselves (heights at fixed xi of the brute-force curve).

    With an attachment radius the measured arc starts at the sphere crossing, which moves
    along the sphere as the tension changes: the floor clearance stays monotone (the crossing
    rises), a box beside an end need not (see the module notes), so boxes are checked with
    radius 0 and the floor with and without a radius.
    """
    rng = np.random.default_rng(99 if kind == "inextensible" else 98)
    for _ in range(40):
        a, u, l, h, w, ea, _, _, _ = random_cable(rng, kind)
        c = math.hypot(l, h)
        floor = a[2] - rng.uniform(0.0, 40.0)
        pts0 = brute_curve(a, u, l, h, w, ea, *state(l, h, w, ea, 0.5 * w * c), n=200)
        boxes = random_boxes(rng, pts0, floor, 3)
        boxes[:, 2] = floor - 1.0                      # all down-reaching
        radius = rng.choice([0.05, 0.2])
        xs = 0.5 * w * c * 1.25 ** np.arange(40)
        if kind == "elastic":
            xs = xs[xs < 0.3 * ea]
        prev_box = prev_floor = -math.inf
        prev_z = None
        grid = np.linspace(0.0, l, 101)
        for x in xs:
            H, va, L0 = state(l, h, w, ea, x)
            got = cable_clearance(a[0], a[1], a[2], u[0], u[1], l, h, w, ea, H, va, L0, floor,
                                  0.0, boxes, 1)
            # a box distance is within 2 _MINIMISER_TOL (5e-7 m) of its least value
            # (Brent's stop, physics.clearance): a kink's value carries that much noise
            assert got >= prev_box - 2.0 * _MINIMISER_TOL, (x, got, prev_box)
            prev_box = got
            got = cable_clearance(a[0], a[1], a[2], u[0], u[1], l, h, w, ea, H, va, L0, floor,
                                  radius, NO_BOXES, 1)
            assert got >= prev_floor - 1e-9, (x, got, prev_floor)
            prev_floor = got
            p = brute_curve(np.zeros(3), np.array([1.0, 0.0]), l, h, w, ea, H, va, L0, n=4000)
            z = np.interp(grid, p[:, 0], p[:, 2])
            if prev_z is not None:
                assert np.all(z >= prev_z - 1e-6), x
            prev_z = z


def _clr(args, x, sel=1):
    ax, ay, az, ux, uy, l, h, w, ea, floor, radius, boxes = args
    H, va, L0 = state(l, h, w, ea, x)
    return cable_clearance(ax, ay, az, ux, uy, l, h, w, ea, H, va, L0, floor, radius, boxes,
                           sel)


@pytest.mark.parametrize("ea", [math.inf, 1e6])
def test_clearance_bound_is_the_root(ea):
    """Expected: at the returned x the clearance (computed by cable_clearance) is >= c and at
    x (1 - 1e-6) it is < c; random cables above a floor with a stand below the chord."""
    rng = np.random.default_rng(5)
    found = 0
    for _ in range(40):
        a, u, l, h, w, _, _, _, _ = random_cable(rng, "inextensible")
        c_req = rng.uniform(0.1, 2.0)
        floor = a[2] + min(0.0, h) - rng.uniform(0.5, 5.0)
        mid = a + 0.5 * l * np.array([u[0], u[1], 0.0])
        stand = np.array([[mid[0] - 0.5, mid[1] - 0.5, floor - 1.0, mid[0] + 0.5, mid[1] + 0.5,
                           mid[2] + 0.5 * h - rng.uniform(1.0, 3.0)]])
        radius = 0.05
        x_lo, x_hi = 0.3 * w * math.hypot(l, h), 1e3 * w * math.hypot(l, h)
        if math.isfinite(ea):
            x_hi = min(x_hi, 0.3 * ea)
        args = (a[0], a[1], a[2], u[0], u[1], l, h, w, ea, floor, radius, stand)
        x, code = clearance_bound(a[0], a[1], a[2], u[0], u[1], l, h, w, ea, floor, c_req,
                                  radius, stand, x_lo, x_hi)
        if code == CLEAR:
            assert _clr(args, x) >= c_req
            if x > x_lo:
                assert _clr(args, x * (1.0 - 1e-6)) < c_req
                found += 1
        elif code == BEYOND_X_HI:
            assert _clr(args, x_hi) < c_req
        else:
            assert code == CHORD_BLOCKED
    assert found >= 10


def test_clearance_bound_codes():
    """Expected: a mast through the chord cannot be cleared (code 1: the chord, the limit of
    infinite tension, is inside it); a tension window too low gives code 2; a straight cable
    gives x_lo or code 1 (its curve does not move)."""
    l, h, w = 40.0, 10.0, 5.0
    a = (0.0, 0.0, 5.0)
    mast = np.array([[19.0, -0.5, -1.0, 21.0, 0.5, 12.0]])    # chord height at xi=20: 10
    x, code = clearance_bound(*a, 1.0, 0.0, l, h, w, math.inf, 0.0, 0.5, 0.05, mast, 1.0,
                              1e9)
    assert code == CHORD_BLOCKED
    low = np.array([[19.0, -0.5, -1.0, 21.0, 0.5, 8.0]])
    x, code = clearance_bound(*a, 1.0, 0.0, l, h, w, math.inf, 0.0, 0.5, 0.05, low, 10.0,
                              50.0)
    assert code == BEYOND_X_HI and x == 50.0
    x, code = clearance_bound(*a, 1.0, 0.0, l, h, w, math.inf, 0.0, 0.5, 0.05, low, 10.0, 1e7)
    assert code == CLEAR and x > 50.0
    x, code = clearance_bound(*a, 1.0, 0.0, l, h, 0.0, math.inf, 0.0, 0.5, 0.05, low, 10.0,
                              1e7)
    assert code == CLEAR and x == 10.0
    x, code = clearance_bound(*a, 1.0, 0.0, l, h, 0.0, math.inf, 0.0, 0.5, 0.05, mast, 10.0,
                              1e7)
    assert code == CHORD_BLOCKED


def test_window_empty_roof():
    """Expected: a roof the chord passes through (chord height 11 m at xi = 10 m, roof 10.5-
    11.5 m) is passed under by the sagging cable at low tension (cable_clearance >= c there),
    so not proved blocked over a window reaching low tensions; over a window of high tensions
    every height at mid-span lies within the roof grown by c: proved blocked, and
    cable_clearance agrees at tensions across the window."""
    l, h, w = 20.0, 2.0, 2.0
    a = (0.0, 0.0, 10.0)
    roof = (8.0, -1.0, 10.5, 12.0, 1.0, 11.5)
    boxes = np.array([roof])
    c_req = 0.2
    args = (*a, 1.0, 0.0, l, h, w, math.inf, -math.inf, 0.05, boxes)
    assert _clr(args, 15.0, sel=2) >= c_req            # sags under the roof at x = 15 N
    assert not window_empty(*a, 1.0, 0.0, l, h, w, math.inf, c_req, 0.05, *roof, 15.0, 1e5)
    assert window_empty(*a, 1.0, 0.0, l, h, w, math.inf, c_req, 0.05, *roof, 300.0, 1e5)
    for x in np.geomspace(300.0, 1e5, 7):
        assert _clr(args, x, sel=2) < c_req
    # elastic cables: not proved (documented); a straight cable through the roof: proved
    assert not window_empty(*a, 1.0, 0.0, l, h, w, 1e7, c_req, 0.05, *roof, 300.0, 1e5)
    assert window_empty(*a, 1.0, 0.0, l, h, 0.0, math.inf, c_req, 0.05, *roof, 300.0, 1e5)


def test_interval_lower_bound_is_a_lower_bound():
    """Expected: the refinement's per-interval bound never exceeds the smallest box distance
    over that sub-arc, here the minimum of 2,000 points of the closed-form curve sampled in it
    (which the true minimum can only undercut, so a bound above it is wrong); boxes inside,
    beside and below the cables."""
    from explorer.physics.clearance import _arc_lower_bound, _box_at
    from explorer.physics.curve import parametrise

    rng = np.random.default_rng(31)
    n_inside = 0
    for i in range(80):
        kind = KINDS[i % len(KINDS)]
        a, u, l, h, w, ea, H, va, L0 = random_cable(rng, kind, 0.05, 1e4)
        mode, smax, c, sa, ca, _ = parametrise(l, h, w, ea, H, va, L0)
        pts = brute_curve(a, u, l, h, w, ea, H, va, L0, n=16 * 2000 + 1)
        kappa = w / H if mode != 0 else 0.0
        for b in random_boxes(rng, pts, a[2] - 50.0, 3):
            down = bool(rng.random() < 0.3)
            bx = tuple(b) + (1.0 if down else 0.0,)
            d = brute_box_distance(pts, b, down)
            for k in range(16):
                p0 = _box_at(k * smax / 16, a[0], a[1], a[2], u[0], u[1], bx, mode, l, h, w,
                             ea, H, va, c, sa, ca)
                p1 = _box_at((k + 1) * smax / 16, a[0], a[1], a[2], u[0], u[1], bx, mode, l,
                             h, w, ea, H, va, c, sa, ca)
                # the sampled minimum is at least the true one: the bound must stay below
                # it (1e-9 m: rounding)
                true_min = d[k * 2000:(k + 1) * 2000 + 1].min()
                n_inside += true_min < 0
                assert _arc_lower_bound(p0, p1, kappa, bx) <= true_min + 1e-9, (i, k)
    assert n_inside > 50
