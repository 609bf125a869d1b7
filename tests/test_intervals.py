"""Per-cable chord-tension intervals (explorer/solvers/_intervals.py), against their definition.

docs/physics.md §5 ("Bounds as intervals"): ``[lo, hi]`` is the set of chord tensions ``x``
at which the smallest tension along the cable is at least T_min and the largest at most
T_max. The checks here evaluate the cable models themselves (explorer.physics, tested
against MoorPy in test_physics.py), not the interval search.
"""

import math

import numba
import numpy as np
import pytest

from explorer.physics.catenary import cable_kernel
from explorer.physics.elastic import elastic_kernel
from explorer.solvers._intervals import cable_interval


@numba.njit
def _tensions(l, h, w, ea, x):
    """(smallest, largest) tension [N] along a cable at chord tension ``x`` [N]."""
    if math.isfinite(ea):
        r = elastic_kernel(l, h, w, ea, x)
        if not math.isnan(r.T_A):
            return r.T_low, max(r.T_A, r.T_B)
    s = cable_kernel(l, h, w, x)
    return s.T_low, max(s.T_A, s.T_B)


@numba.njit
def _intervals(l, h, w, ea, tmin, tmax, out):
    for k in range(l.shape[0]):
        out[k, 0], out[k, 1] = cable_interval(l[k], h[k], w[k], ea[k], tmin[k], tmax[k])


def _cables(n, seed, elastic):
    """Random cables: spans 0.5-300 m, rises -300-300 m, 0.01-30 N/m, T_min 0.1-1,000 N,
    T_max 1-10^6 N above it (some intervals empty, some lower ends breaking T_max)."""
    rng = np.random.default_rng(seed)
    l = rng.uniform(0.5, 300.0, n)
    h = rng.uniform(-300.0, 300.0, n)
    w = 10.0 ** rng.uniform(-2.0, 1.5, n)
    tmin = 10.0 ** rng.uniform(-1.0, 3.0, n)
    tmax = tmin * 10.0 ** rng.uniform(0.0, 3.0, n)
    ea = 10.0 ** rng.uniform(4.0, 8.0, n) if elastic else np.full(n, np.inf)
    return l, h, w, ea, tmin, tmax


def test_tension_bounds_behind_the_brackets():
    """docs/physics.md §5: H = x l / c <= smallest tension <= x <= largest tension, for the
    inextensible catenary (to round-off), on 20,000 random cables and chord tensions."""
    rng = np.random.default_rng(11)
    l, h, w, _, _, _ = _cables(20_000, 11, False)
    x = 10.0 ** rng.uniform(-1.0, 6.0, l.size)
    c = np.hypot(l, h)
    low = np.empty(l.size)
    high = np.empty(l.size)
    for k in range(l.size):
        low[k], high[k] = _tensions(l[k], h[k], w[k], np.inf, x[k])
    assert np.all(low >= x * l / c * (1.0 - 1e-12))
    assert np.all(low <= x * (1.0 + 1e-12))
    assert np.all(high >= x * (1.0 - 1e-12))


@pytest.mark.parametrize("elastic", [False, True])
def test_interval_is_the_set_where_both_bounds_hold(elastic):
    """docs/physics.md §5: at lo and hi both bounds hold (to 1e-9 relative), 1e-6 outside
    them one fails, and on a log grid of 200 chord tensions between them both hold; an
    empty interval has no grid point where both hold (3,000 random cables each)."""
    l, h, w, ea, tmin, tmax = _cables(3_000, 5 if elastic else 4, elastic)
    out = np.empty((l.size, 2))
    _intervals(l, h, w, ea, tmin, tmax, out)
    checked = empty = 0
    for k in range(l.size):
        lo, hi = out[k]
        args = (l[k], h[k], w[k], ea[k])
        if lo > hi:
            grid = np.geomspace(1e-3, 1e2 * tmax[k], 400)
            both = [_tensions(*args, x)[0] >= tmin[k] and _tensions(*args, x)[1] <= tmax[k]
                    for x in grid]
            assert not any(both), k
            empty += 1
            continue
        for x in (lo, hi, *np.geomspace(lo, hi, 200)[1:-1]):
            t_low, t_high = _tensions(*args, x)
            assert t_low >= tmin[k] * (1.0 - 1e-9), (k, x)
            assert t_high <= tmax[k] * (1.0 + 1e-9), (k, x)
        below = _tensions(*args, lo * (1.0 - 1e-6))
        assert below[0] < tmin[k] or below[1] > tmax[k], k
        above = _tensions(*args, hi * (1.0 + 1e-6))
        assert above[0] < tmin[k] or above[1] > tmax[k], k
        checked += 1
    assert checked > 1_000 and empty > 50
