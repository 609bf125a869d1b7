"""Independent, slow checks of a tension solution: finite-difference KKT and a global search.

They use only the public one-cable physics (``explorer.physics.cable_state``) and scipy, never
the solver's own derivatives or iterations.
"""

import numpy as np
from scipy.optimize import lsq_linear, minimize

from explorer.physics import cable_state


class PoseProblem:
    """The nonlinear program at one pose, in chord tensions x [N] (see explorer.physics)."""

    def __init__(self, robot, pose, model="catenary", objective="min-variance"):
        d = robot.exit_points - np.asarray(pose)[None, :]
        self.span = np.hypot(d[:, 0], d[:, 1])
        self.rise = d[:, 2]
        self.u = d[:, :2] / self.span[:, None]
        self.w = robot.weight_per_length if model == "catenary" else np.zeros(robot.n_cables)
        self.W = robot.wrench
        self.tmin = robot.min_tension
        self.tmax = robot.max_tension
        self.objective = objective
        self.m = robot.n_cables

    def state(self, x):
        return cable_state(self.span, self.rise, self.w, x)

    def f(self, x):
        s = self.state(x)
        if self.objective == "min-variance":
            return np.var(s.horizontal_tension)                      # Eq. (8): (1/m) sum
        return np.sum(s.horizontal_tension**2 + s.vertical_platform**2)

    def c(self, x):
        s = self.state(x)
        H = s.horizontal_tension
        return np.array([H @ self.u[:, 0], H @ self.u[:, 1], np.sum(s.vertical_platform)]) - self.W

    def g(self, x):
        """Inequalities g(x) <= 0: T_min - lowest tension, largest tension - T_max."""
        s = self.state(x)
        return np.concatenate([self.tmin - s.tension_lowest,
                               np.maximum(s.tension_platform, s.tension_exit) - self.tmax])

    def chord_from_horizontal(self, H):
        return H * np.hypot(self.span, self.rise) / self.span


def _fd_gradient(fun, x, rel=1e-6):
    x = np.asarray(x, float)
    out = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = rel * x[i]
        out.append((np.atleast_1d(fun(x + e)) - np.atleast_1d(fun(x - e))) / (2 * e[i]))
    return np.array(out).T          # (n_functions, n_variables)


def kkt_residual(problem, x, active_tol=1e-6):
    """Relative stationarity residual of the KKT conditions at x and the smallest multiplier.

    Active inequalities are those within ``active_tol`` relative of equality; multipliers of
    the equalities are free, those of the active inequalities must be >= 0 (bounded least
    squares enforces the sign, so a wrong-signed active set shows up as a residual).
    """
    grad = _fd_gradient(problem.f, x)[0]
    J = _fd_gradient(problem.c, x)
    gvals = problem.g(x)
    scale = np.concatenate([problem.tmin, problem.tmax]) + 1.0
    active = np.flatnonzero(gvals > -active_tol * scale)
    G = _fd_gradient(problem.g, x)[active] if active.size else np.zeros((0, x.size))
    A = np.vstack([J, G]).T
    lb = np.concatenate([np.full(J.shape[0], -np.inf), np.zeros(active.size)])
    sol = lsq_linear(A, -grad, bounds=(lb, np.full(A.shape[1], np.inf)))
    resid = np.linalg.norm(A @ sol.x + grad)
    return resid / (np.linalg.norm(grad) + np.linalg.norm(A, ord=2) * 1e-3 + 1e-12)


def global_search(problem, starts=24, seed=0):
    """Best feasible objective found by SLSQP (finite differences) from random starts.

    Returns (best objective or inf, smallest equilibrium residual met [N]).
    """
    rng = np.random.default_rng(seed)
    best, best_resid = np.inf, np.inf
    lo = np.maximum(problem.tmin, 1e-3)
    hi = problem.tmax
    scale = np.max(np.abs(problem.W))
    for _ in range(starts):
        x0 = np.exp(rng.uniform(np.log(lo), np.log(hi)))
        cons = [{"type": "eq", "fun": lambda x: problem.c(x) / scale},
                {"type": "ineq", "fun": lambda x: -problem.g(x) / hi.max()}]
        try:
            res = minimize(lambda x: problem.f(x) / scale**2, x0, method="SLSQP",
                           bounds=list(zip(lo * 0.5, hi)), constraints=cons,
                           options={"maxiter": 300, "ftol": 1e-14})
        except (ValueError, FloatingPointError):
            continue
        x = res.x
        r = np.max(np.abs(problem.c(x)))
        best_resid = min(best_resid, r)
        if r < 1e-6 * scale and np.all(problem.g(x) < 1e-6 * hi.max()):
            best = min(best, problem.f(x))
    return best, best_resid


def phase_one(problem, starts=24, seed=0):
    """Smallest equilibrium residual [N] SLSQP finds within the bounds (feasibility search)."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(problem.tmin, 1e-3)
    hi = problem.tmax
    scale = np.max(np.abs(problem.W))
    best = np.inf
    for _ in range(starts):
        x0 = np.exp(rng.uniform(np.log(lo), np.log(hi)))
        cons = [{"type": "ineq", "fun": lambda x: -problem.g(x) / hi.max()}]
        try:
            res = minimize(lambda x: np.sum((problem.c(x) / scale) ** 2), x0, method="SLSQP",
                           bounds=list(zip(lo * 0.5, hi)), constraints=cons,
                           options={"maxiter": 300, "ftol": 1e-16})
        except (ValueError, FloatingPointError):
            continue
        if np.all(problem.g(res.x) < 1e-9 * hi.max()):
            best = min(best, np.max(np.abs(problem.c(res.x))))
    return best


def min_max_search(problem, starts=24, seed=0):
    """Smallest largest tension [N] SLSQP finds from random starts (epigraph form).

    Minimises t over (x, t) subject to equilibrium, the tension bounds and every cable's
    largest tension <= t; returns inf when no start ends feasible.
    """
    rng = np.random.default_rng(seed)
    lo = np.maximum(problem.tmin, 1e-3)
    hi = problem.tmax
    scale = np.max(np.abs(problem.W))

    def top(x):
        s = problem.state(x)
        return np.maximum(s.tension_platform, s.tension_exit)

    best = np.inf
    for _ in range(starts):
        x0 = np.exp(rng.uniform(np.log(lo), np.log(hi)))
        cons = [{"type": "eq", "fun": lambda z: problem.c(z[:-1]) / scale},
                {"type": "ineq", "fun": lambda z: -problem.g(z[:-1]) / hi.max()},
                {"type": "ineq", "fun": lambda z: (z[-1] - top(z[:-1])) / hi.max()}]
        try:
            res = minimize(lambda z: z[-1] / hi.max(), np.append(x0, top(x0).max()),
                           method="SLSQP", bounds=list(zip(lo * 0.5, hi)) + [(0, 2 * hi.max())],
                           constraints=cons, options={"maxiter": 500, "ftol": 1e-14})
        except (ValueError, FloatingPointError):
            continue
        x = res.x[:-1]
        if np.max(np.abs(problem.c(x))) < 1e-6 * scale and np.all(problem.g(x) < 1e-6 * hi.max()):
            best = min(best, top(x).max())
    return best
