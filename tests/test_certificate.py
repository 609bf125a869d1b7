"""The general infeasibility certificate (explorer.solvers.feasibility.certificate), its 1-D maxima.

The certificate is weak duality (docs/physics.md §5): for multipliers ``lam``,
``lam . G(x) <= sum_i max_{[lo_i, hi_i]} (lam . A_i x + lam . B_i V_i(x))`` for every x in
the box, so a right-hand side above ``lam . W`` proves that no x in the box gives
``G(x) = W``. The oracle for each 1-D maximum is a dense grid on log x refined by scipy's
bounded scalar search, written without the solver's code.
"""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from explorer.physics.catenary import cable_kernel
from explorer.physics.elastic import elastic_kernel
from explorer.solvers.feasibility import _max_1d, certificate


def _cable(rng, k):
    l = rng.uniform(1.0, 200.0)
    h = rng.uniform(-50.0, 150.0)
    w = rng.uniform(0.01, 20.0)
    ea = None if k % 2 == 0 else rng.uniform(1e4, 1e7)
    return l, h, w, ea


def _problem(rng, k, elastic):
    """A random problem: 4 cables for a point mass (k even) or 8 for a rigid platform, and a
    box of chord tensions [lo, hi] of each cable."""
    n, m = (3, 4) if k % 2 == 0 else (6, 8)
    cables = [_cable(rng, 2 * i + elastic) for i in range(m)]
    l, h, w = (np.array([c[j] for c in cables]) for j in range(3))
    ea = np.array([c[3] for c in cables]) if elastic else None
    lo = np.exp(rng.uniform(np.log(w * (l + np.abs(h))), np.log(20 * w * (l + np.abs(h)))))
    hi = lo * np.exp(rng.uniform(0.1, 3.0, m))
    return n, m, l, h, w, ea, lo, hi


def _v(l, h, w, ea, x):
    return (cable_kernel(l, h, w, x) if ea is None else elastic_kernel(l, h, w, ea, x)).V_A


def _dense_max(l, h, w, ea, p, q, a, b):
    """The oracle: 2,001 points on log x, the best refined by scipy's bounded search."""
    xs = np.geomspace(a, b, 2001)
    vs = np.array([_v(l, h, w, ea, x) for x in xs])
    gs = p * xs + q * vs
    if not np.any(np.isfinite(gs)):
        return math.nan, vs, -1
    j = int(np.nanargmax(gs))
    best = gs[j]
    left, right = xs[max(j - 1, 0)], xs[min(j + 1, len(xs) - 1)]
    if right > left:
        r = minimize_scalar(lambda x: -(p * x + q * _v(l, h, w, ea, x)), bounds=(left, right),
                            method="bounded", options={"xatol": 1e-13 * right})
        best = max(best, -r.fun)
    return best, vs, j


@pytest.mark.parametrize("elastic", [False, True])
def test_max_1d_is_the_maximum_to_round_off(elastic):
    """On 300 random cables (slack to taut, exits above and below) and terms
    ``p x + q V(x)``, ``_max_1d`` is at least the oracle's maximum and at most 1e-9 above it,
    relative to the terms' size (the certificate's own tolerance). Half the terms put a
    stationary point of g inside [a, b] (``p = -q V'(x*)``), so that the concave pieces'
    search is exercised, not only the endpoints; elastic boxes reach up to e^7 times their
    lower end, so that many hold both of the pull's inflections. Elastic cables with no
    finite solution on the grid (a few slack ones) are left out."""
    rng = np.random.default_rng(11 + elastic)
    interior = skipped = 0
    for k in range(300):
        l, h, w, ea = _cable(rng, 2 * k + elastic)
        a = math.exp(rng.uniform(math.log(0.5 * w + 1.0), math.log(50 * w * (l + abs(h)) + 10)))
        b = a * math.exp(rng.uniform(0.0, 7.0 if elastic else 4.0))
        q = rng.normal() * rng.choice([0.1, 1.0, 10.0])
        if k % 2:
            x_star = a * (b / a) ** rng.uniform(0.05, 0.95)
            dv = (cable_kernel(l, h, w, x_star) if ea is None
                  else elastic_kernel(l, h, w, ea, x_star)).dV
            p = -q * dv
        else:
            p = rng.normal()
        best, vs, j = _dense_max(l, h, w, ea, p, q, a, b)
        bound = _max_1d(l, h, w, ea, p, q, a, b)
        if not np.all(np.isfinite(vs)):
            assert elastic
            skipped += 1
            continue
        interior += 0 < j < len(vs) - 1
        size = abs(p) * b + abs(q) * np.abs(vs).max()
        assert bound >= best - 1e-12 * size, (k, bound, best)
        assert bound <= best + 1e-9 * size, (k, bound, best)
    assert skipped < 30                     # 17 of the 300 elastic cables
    assert interior > 30


def test_max_1d_elastic_second_inflection():
    """An elastic cable's V turns concave again where its stretch takes over (a second
    inflection: here V' turns near 670 and 1,800 N), so its search must not rely on the
    inextensible ``d2V`` that the elastic kernel returns for curvature. Case from a review:
    (l, h, w, EA) = (50 m, 30 m, 10 N/m, 1e4 N) on [3,000, 1e5] N, p = -0.52, q = 1, whose
    maximum (-198.22 N, near x = 12,975 N) the dense search gives."""
    l, h, w, ea, p, q, a, b = 50.0, 30.0, 10.0, 1e4, -0.52, 1.0, 3000.0, 1e5
    best, vs, _ = _dense_max(l, h, w, ea, p, q, a, b)
    assert best == pytest.approx(-198.22, abs=0.01)
    bound = _max_1d(l, h, w, ea, p, q, a, b)
    size = abs(p) * b + abs(q) * np.abs(vs).max()
    assert best - 1e-12 * size <= bound <= best + 1e-9 * size


@pytest.mark.parametrize("elastic", [False, True])
def test_certificate_never_proves_a_reachable_wrench(elastic):
    """Weak duality is a proof: where ``W = A x0 + B V(x0)`` for an x0 inside the box, no
    multipliers prove infeasibility (60 random problems, 40 multipliers each). The same
    multipliers do prove it once ``lam . W`` exceeds the bound by 1e-6 of its size, so the
    check is not vacuous."""
    rng = np.random.default_rng(12 + elastic)
    for k in range(60):
        n, m, l, h, w, ea, lo, hi = _problem(rng, k, elastic)
        x0 = lo * (hi / lo) ** rng.uniform(0.0, 1.0, m)
        v0 = np.array([_v(l[i], h[i], w[i], None if ea is None else ea[i], x0[i])
                       for i in range(m)])
        A = rng.normal(size=(n, m))
        B = rng.normal(size=(n, m))
        W = A @ x0 + B @ v0
        for _ in range(40):
            lam = rng.normal(size=n)
            assert not certificate(l, h, w, ea, A, B, W, lo, hi, lam)
        # the bound for the last lam, and a wrench just beyond it along lam
        total = sum(_max_1d(l[i], h[i], w[i], None if ea is None else ea[i],
                            lam @ A[:, i], lam @ B[:, i], lo[i], hi[i]) for i in range(m))
        size = np.abs(lam) @ (np.abs(W) + 1.0) + abs(total)
        beyond = W + lam * ((total - lam @ W) + 1e-6 * size) / (lam @ lam)
        assert certificate(l, h, w, ea, A, B, beyond, lo, hi, lam)


def test_max_1d_elastic_spanning_both_inflections():
    """An elastic cable's pull V is concave, convex, then concave again (V' turns near 670
    and 1,800 N for this cable), so a search that assumes one inflection misses a maximum on
    a box that holds both: on [700, 1e5] N, p = -0.528, q = 1, the golden-section search on
    V' that elastic cables used before ``elastic_pull`` gave a bound about 9 N below the
    maximum the dense search finds (case from a review). The bound must hold."""
    l, h, w, ea, p, q, a, b = 50.0, 30.0, 10.0, 1e4, -0.528, 1.0, 700.0, 1e5
    best, vs, _ = _dense_max(l, h, w, ea, p, q, a, b)
    bound = _max_1d(l, h, w, ea, p, q, a, b)
    size = abs(p) * b + abs(q) * np.abs(vs).max()
    assert best - 1e-12 * size <= bound <= best + 1e-9 * size


@pytest.mark.parametrize("l, h, w, ea, p, q, a, b", [
    # a stiff, short cable (EA / (w c) = 2.2e7): V'' is round-off past about 100 N, where
    # regula falsi once closed on a false sign change and missed the convex piece
    (0.3, 0.4, 0.007, 7.85e4, 0.799996748280896, -1.0, 0.0019, 131.07626807023422),
    # a soft cable (EA = w c) near the slope where its convex piece vanishes: the piece is
    # 0.046 wide in log x, narrower than the first scan's step
    (0.659485791031272, 0.7517170288265774, 1.0, 1.0, 0.8747950950637766, -1.0,
     0.5628900588078821, 0.5898197256149971),
])
def test_max_1d_elastic_review_cases(l, h, w, ea, p, q, a, b):
    """Two elastic cases from a review where the bound fell below the maximum (by 1.4e-6 and
    8e-8 of the terms' size) and the certificate proved a reachable wrench infeasible; the
    oracle is the dense search. With ``elastic_pull``'s round-off estimate (values within it
    read as concave) and the scan's step of 0.02 the bound holds, and the certificate does
    not prove W = g(x) at the maximiser."""
    best, vs, j = _dense_max(l, h, w, ea, p, q, a, b)
    bound = _max_1d(l, h, w, ea, p, q, a, b)
    size = abs(p) * b + abs(q) * np.abs(vs).max()
    assert best - 1e-12 * size <= bound <= best + 1e-9 * size
    one = np.ones(1)
    assert not certificate(l * one, h * one, w * one, ea * one, np.array([[p]]),
                           np.array([[q]]), np.array([best]), a * one, b * one, one)


@pytest.mark.parametrize("elastic", [False, True])
def test_min_max_check_box_holds_every_interval(elastic):
    """``_min_max.proved_below`` (min-max's first check) may prove only on a box that holds
    each cable's exact interval at the check's bound, ``cable_interval(T_min, min(t, T_max))``
    (explorer.solvers._intervals, tested against its definition in tests/test_intervals.py)
    above the lower ends held: 200 random 4-cable sets at random chord tensions, t just
    below their largest tension as in the check. Where it builds the box, the box's upper ends
    are at least the exact ones; and where an equilibrium lies inside the exact intervals,
    it proves nothing, whatever the multipliers."""
    from explorer.solvers._intervals import cable_interval
    from explorer.solvers._min_max import largest_tension, proved_below
    from explorer.solvers._newton import evaluate
    from explorer.solvers._work import Work, allocate

    rng = np.random.default_rng(31 + elastic)
    n, m = 3, 4
    built = 0
    for k in range(200):
        cables = [_cable(rng, 2 * i + elastic) for i in range(m)]
        l, h, w = (np.array([c[j] for c in cables]) for j in range(3))
        h = np.abs(h) + 1.0
        ea = np.array([c[3] for c in cables]) if elastic else None
        ws = Work(*allocate(m, n))
        x = w * np.hypot(l, h) * np.exp(rng.uniform(1.0, 4.0, m))
        evaluate(l, h, w, ea, x, ws.cable)
        t = largest_tension(ws.cable) * (1.0 - 1e-3)
        tmin = np.full(m, 1.0)
        tmax = np.full(m, 2.0 * t)
        held = np.array([cable_interval(l[i], h[i], w[i], np.inf if ea is None else ea[i],
                                        tmin[i], tmax[i])[0] for i in range(m)])
        hi_held = np.full(m, np.inf)
        exact = [cable_interval(l[i], h[i], w[i], np.inf if ea is None else ea[i], tmin[i], t)
                 for i in range(m)]
        A = rng.normal(size=(n, m))
        B = rng.normal(size=(n, m))
        # an equilibrium inside the exact intervals, where they are not empty
        inside = all(lo_i < hi_i for lo_i, hi_i in exact)
        if inside:
            x0 = np.array([lo_i + rng.uniform(0.1, 0.9) * (hi_i - lo_i) for lo_i, hi_i in exact])
            v0 = np.array([_v(l[i], h[i], w[i], None if ea is None else ea[i], x0[i])
                           for i in range(m)])
            W = A @ x0 + B @ v0
        else:
            W = rng.normal(size=n)
        ws.nu[:] = rng.normal(size=n)
        lo = np.full(m, np.nan)
        hi = np.full(m, np.nan)
        proved = proved_below(t, x, l, h, w, ea, A, B, W, tmax, held, hi_held, lo, hi, ws,
                              np.empty(m))
        if inside:
            assert not proved, k
        if np.all(np.isfinite(hi)):
            built += 1
            for i in range(m):
                assert lo[i] == held[i]
                assert hi[i] >= exact[i][1], (k, i, hi[i], exact[i][1])
    assert built > 100


@pytest.mark.parametrize("elastic", [False, True])
def test_certificate_answers_as_its_full_sum(elastic):
    """The certificate's early exit (its ends' values already reach ``lam . W``) gives the
    answer of the full sum of 1-D maxima, written here from ``_max_1d`` and the tolerance of
    its docstring. 40 random problems (some boxes one point wide), ``lam . W`` placed
    above the bound (proved), between the ends' sum and the bound (not proved, by the full
    sum), and below the ends' sum (not proved, by the early exit); each case occurs. Then
    ``lam . W`` at twice and at half the certificate's tolerance above the bound (its sign and
    size), and boxes with an infinite or an inverted end (the full sum is then NaN or its
    lower end's value): both answers agree there too."""
    rng = np.random.default_rng(31 + elastic)
    seen = {"proved": 0, "full sum": 0, "ends": 0}
    for k in range(40):
        n, m, l, h, w, ea, lo, hi = _problem(rng, k, elastic)
        if k % 5 == 0:
            hi[0] = lo[0]
        A = rng.normal(size=(n, m))
        B = rng.normal(size=(n, m))
        lam = rng.normal(size=n)
        for i in range(1, m):
            # g_i = p x + q V stationary at a point inside the box, concave there: an interior
            # maximum (V', V'' by central differences; the test needs no exact optimum)
            e_i = None if ea is None else ea[i]
            x_in = lo[i] * (hi[i] / lo[i]) ** rng.uniform(0.3, 0.7)
            d = 1e-4 * x_in
            v0, vp, vm = (_v(l[i], h[i], w[i], e_i, x) for x in (x_in, x_in + d, x_in - d))
            dv, d2v = (vp - vm) / (2 * d), (vp - 2 * v0 + vm) / d**2
            q = lam @ B[:, i]
            if q * d2v > 0:
                B[:, i] -= 2 * lam * q / (lam @ lam)        # q -> -q: concave at x_in
                q = -q
            A[:, i] += lam * (-q * dv - lam @ A[:, i]) / (lam @ lam)   # p = -q V'(x_in)
        maxima, ends = [], 0.0
        for i in range(m):
            e_i = None if ea is None else ea[i]
            p, q = lam @ A[:, i], lam @ B[:, i]
            maxima.append(_max_1d(l[i], h[i], w[i], e_i, p, q, lo[i], hi[i]))
            g = [p * x + q * _v(l[i], h[i], w[i], e_i, x) for x in {lo[i], hi[i]}]
            ends += max(g)
        total = sum(maxima)
        size = sum(abs(v) for v in maxima)
        scale = abs(total) + size
        for target, case in ((total + 1e-6 * scale, "proved"),
                             (0.5 * (ends + total), "full sum"),
                             (ends - 1e-6 * scale, "ends")):
            W = rng.normal(size=n)
            W += lam * (target - lam @ W) / (lam @ lam)
            full = total < lam @ W - 1e-9 * (np.abs(lam) @ (np.abs(W) + 1.0) + size)
            assert certificate(l, h, w, ea, A, B, W, lo, hi, lam) == full
            assert full == (case == "proved")
            if case != "full sum" or total - ends > 1e-6 * scale:
                seen[case] += 1
        W0 = rng.normal(size=n)
        W0 += lam * (total - lam @ W0) / (lam @ lam)
        tau = 1e-9 * (np.abs(lam) @ (np.abs(W0) + 1.0) + size)
        for factor in (2.0, 0.5):
            W = W0 + lam * factor * tau / (lam @ lam)
            full = total < lam @ W - 1e-9 * (np.abs(lam) @ (np.abs(W) + 1.0) + size)
            assert certificate(l, h, w, ea, A, B, W, lo, hi, lam) == full
            seen[f"tolerance x {factor:g}", full] = seen.get((f"tolerance x {factor:g}", full),
                                                            0) + 1
        for odd in (np.inf, 0.5 * lo[1]):
            hi_odd = hi.copy()
            hi_odd[1] = odd
            odd_max = [_max_1d(l[i], h[i], w[i], None if ea is None else ea[i], lam @ A[:, i],
                               lam @ B[:, i], lo[i], hi_odd[i]) for i in range(m)]
            W = W0 + lam * (sum(odd_max) - total + 1e-6 * scale) / (lam @ lam)
            full = sum(odd_max) < lam @ W - 1e-9 * (np.abs(lam) @ (np.abs(W) + 1.0)
                                                    + sum(abs(v) for v in odd_max))
            assert certificate(l, h, w, ea, A, B, W, lo, hi_odd, lam) == full
    assert min(seen[k] for k in ("proved", "full sum", "ends")) > 0, seen
    # the tolerance decides: twice it above the bound is proved, half of it is not
    assert seen.get(("tolerance x 2", True), 0) >= 30, seen
    assert seen.get(("tolerance x 0.5", False), 0) >= 30, seen
