"""The Schur-complement Newton-KKT steps (min-variance / min-norm, and min-max's epigraph)
equal the full system's LU solution."""

import numpy as np

from explorer.solvers._min_max import epigraph_step
from explorer.solvers._newton import MID_RANGE, MIN_NORM, MIN_VARIANCE, lin_solve, schur_solve
from explorer.solvers._work import C_ALPHA


def _full(Hm, J, free, r):
    """The KKT system on the free cables, solved densely by numpy (the reference)."""
    nf, n = len(free), J.shape[0]
    K = np.zeros((nf + n, nf + n))
    K[:nf, :nf] = Hm[np.ix_(free, free)]
    K[:nf, nf:] = J[:, free].T
    K[nf:, :nf] = J[:, free]
    return np.linalg.solve(K, r[:nf + n])


def test_schur_step_equals_the_full_solve():
    """Random KKT systems of the kernel's form (docs/physics.md §5): Hm = D - c a a^T with
    c = 2/m^2 (min-variance) or 0, J any n x m, any free subset of size >= n; the Schur
    complement's step and multipliers equal numpy's dense solve to 1e-10 relative."""
    rng = np.random.default_rng(5)
    for trial in range(300):
        m = int(rng.integers(4, 9))
        n = 3 if m < 6 else int(rng.choice([3, 6]))
        objective = [MIN_VARIANCE, MIN_NORM, MID_RANGE][trial % 3]
        st = np.zeros((12, m))
        st[C_ALPHA] = rng.uniform(0.2, 1.0, m)
        c = 2.0 / m**2 if objective == MIN_VARIANCE else 0.0
        D = rng.uniform(0.01, 2.0, m)
        Hm = np.diag(D) - c * np.outer(st[C_ALPHA], st[C_ALPHA])
        J = rng.normal(size=(n, m))
        nf = int(rng.integers(n, m + 1))
        free = np.sort(rng.choice(m, nf, replace=False)).astype(np.int64)
        r = rng.normal(size=m + n + 1)
        expected = _full(Hm, J, free, r)
        S = np.zeros((2 * n + 4, m + n + 1))
        got = r.copy()
        assert schur_solve(objective, st, Hm, J, np.r_[free, np.zeros(m - nf, np.int64)], nf,
                           got, S)
        np.testing.assert_allclose(got[:nf + n], expected, rtol=1e-10,
                                   atol=1e-10 * np.max(np.abs(expected)))
        K = np.zeros((m + n + 1, m + n + 1))
        K[:nf + n, :nf + n] = np.block([[Hm[np.ix_(free, free)], J[:, free].T],
                                        [J[:, free], np.zeros((n, n))]])
        lu = r.copy()
        assert lin_solve(K, lu, nf + n)
        np.testing.assert_allclose(lu[:nf + n], expected, rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(expected)))


def test_epigraph_step_solves_the_system():
    """Random systems of min-max's epigraph form (its docstring): a diagonal x block D > 0
    spread over up to twelve decades (a cable near its lower bound has a large barrier
    curvature), a coupling column e to t, J any n x m, the work matrix full of garbage. Each
    answer (the Schur step up to EPIGRAPH_SCHUR_SPREAD, the full solve past it or with an
    entry of D at zero) has a backward error below 1e-9 (|K y - r| against |K| |y| + |r|).
    Measured: the Schur step's ~1e-12, at worst 3.8e-11 among these 300; the full solve's and
    numpy's LU's 1e-16. A wrong term of the elimination gives errors of order one; a Newton
    step needs only a relative error well below one (tolerances.EPIGRAPH_SCHUR_SPREAD)."""
    rng = np.random.default_rng(8)
    for trial in range(300):
        m = int(rng.integers(3, 9))
        n = 3 if m < 6 else int(rng.choice([3, 6]))
        half = 4.0 if trial % 3 else 6.0        # eight or twelve decades
        D = 10.0 ** rng.uniform(-half, half, m)
        if trial % 10 == 0:
            D[rng.integers(m)] = 0.0           # not safely positive: the full solve
        e = rng.normal(size=m)
        ktt = float(rng.uniform(0.5, 5.0))
        J = rng.normal(size=(n, m))
        size = m + 1 + n
        K = np.zeros((size, size))
        K[:m, :m] = np.diag(D)
        K[:m, m] = K[m, :m] = e
        K[m, m] = ktt
        K[:m, m + 1:] = J.T
        K[m + 1:, :m] = J
        r = rng.normal(size=size)
        got = r.copy()
        assert epigraph_step(D, e, ktt, J, got, rng.normal(size=(size, size)))
        backward = np.abs(K @ got - r).max() / (np.abs(K).max() * np.abs(got).max()
                                                 + np.abs(r).max())
        assert backward < 1e-9
