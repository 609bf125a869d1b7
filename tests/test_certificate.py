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


def _v(l, h, w, ea, x):
    return (cable_kernel(l, h, w, x) if ea is None else elastic_kernel(l, h, w, ea, x)).V_A


def test_max_1d_is_the_maximum_to_round_off():
    """On 300 random cables (slack to taut, exits above and below, inextensible and elastic)
    and random terms ``p x + q V(x)``, ``_max_1d`` is at least the oracle's maximum and at
    most 1e-9 above it, relative to the terms' size (the certificate's own tolerance)."""
    rng = np.random.default_rng(11)
    skipped = 0
    for k in range(300):
        l, h, w, ea = _cable(rng, k)
        a = math.exp(rng.uniform(math.log(0.5 * w + 1.0), math.log(50 * w * (l + abs(h)) + 10)))
        b = a * math.exp(rng.uniform(0.0, 4.0))
        p = rng.normal()
        q = rng.normal() * rng.choice([0.1, 1.0, 10.0])
        xs = np.geomspace(a, b, 2001)
        vs = np.array([_v(l, h, w, ea, x) for x in xs])
        if not np.all(np.isfinite(vs)):
            # an elastic cable so slack that its solution does not exist in floating point:
            # a NaN bound, which proves nothing
            skipped += 1
            continue
        gs = p * xs + q * vs
        j = int(np.argmax(gs))
        best = gs[j]
        left, right = xs[max(j - 1, 0)], xs[min(j + 1, len(xs) - 1)]
        if right > left:
            r = minimize_scalar(lambda x: -(p * x + q * _v(l, h, w, ea, x)),
                                bounds=(left, right), method="bounded",
                                options={"xatol": 1e-13 * right})
            best = max(best, -r.fun)
        bound = _max_1d(l, h, w, ea, p, q, a, b)
        size = abs(p) * b + abs(q) * np.abs(vs).max()
        assert bound >= best - 1e-12 * size, (k, bound, best)
        assert bound <= best + 1e-9 * size, (k, bound, best)
    assert skipped < 15


@pytest.mark.parametrize("elastic", [False, True])
def test_certificate_never_proves_a_reachable_wrench(elastic):
    """Weak duality is a proof: where ``W = A x0 + B V(x0)`` for an x0 inside the box, no
    multipliers prove infeasibility (60 random problems, 40 multipliers each). The same
    multipliers do prove it once ``lam . W`` exceeds the bound by 1e-6 of its size, so the
    check is not vacuous."""
    rng = np.random.default_rng(12 + elastic)
    for k in range(60):
        n, m = (3, 4) if k % 2 == 0 else (6, 8)
        cables = [_cable(rng, 2 * i + elastic) for i in range(m)]
        l, h, w = (np.array([c[j] for c in cables]) for j in range(3))
        ea = np.array([c[3] for c in cables]) if elastic else None
        lo = np.exp(rng.uniform(np.log(w * (l + np.abs(h))), np.log(20 * w * (l + np.abs(h)))))
        hi = lo * np.exp(rng.uniform(0.1, 3.0, m))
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
