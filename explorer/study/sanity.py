"""Inputs that look like unit slips: warnings, never refusals.

A user may truly build a 2 km robot, so nothing here refuses a study: each finding is one
``warning:`` line that ``explorer check`` and ``explorer run`` print before they go on
(:func:`unit_slip_warnings`).
"""

from __future__ import annotations

import numpy as np

from .spec import Study

__all__ = ["unit_slip_warnings"]

#: Limits beyond which a value looks like a unit slip (SI units).
FAR = 5000.0                   # m: exits or workspace farther from the origin (mm for m?)
SMALL_FRAME = 0.5              # m: the exits' largest horizontal distance (km for m?)
DENSITY_RANGE = (1e-4, 50.0)   # kg/m: a rope's linear mass (g/m for kg/m?)
HEAVY = 1e5                    # kg: a platform's mass (g for kg?)
WIDE_ROPE = 0.2                # m: a catalogue rope's diameter (mm for m?)
WEAK_ROPE = 100.0              # N: a catalogue rope's breaking load (kN for N?)
#: Designs whose robots are checked one by one; beyond, the first and last ones.
DESIGNS_CHECKED = 10_000


def _hull_contains(points, hull_pts) -> np.ndarray:
    """Which 2-D ``points`` (k, 2) lie in the convex hull of ``hull_pts`` (m, 2)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(hull_pts)
    except (QhullError, ValueError):
        return np.zeros(len(points), dtype=bool)       # degenerate frame: a line or a point
    eq = hull.equations                                # a x + b y + c <= 0 inside
    return np.all(points @ eq[:, :2].T + eq[:, 2] <= 1e-9, axis=1)


def _workspace_xy_z(study: Study, robot):
    """Sample the workspace's poses of one design: (k, 3) [m]."""
    ws = study.workspace
    if ws.points is not None:
        pts = ws.points[:, :3]
        return pts[:: max(1, len(pts) // 20000)]
    if ws.size <= 20000:
        return ws.poses(robot)[:, :3]
    idx = np.unique(np.linspace(0, ws.size - 1, 20000).astype(np.int64))
    full = ws.poses(robot, 0, ws.size) if ws.size <= 200_000 else None
    if full is not None:
        return full[idx, :3]
    return np.vstack([ws.poses(robot, int(i), int(i) + 1)[:, :3] for i in idx[:2000]])


def _designs(study: Study):
    n = study.n_designs
    ids = range(n) if n <= DESIGNS_CHECKED else (0, n - 1)
    for d in ids:
        yield d, study.design_robot(d)


def unit_slip_warnings(study: Study) -> list[str]:
    """Return the findings that look like unit slips, one message each (module notes)."""
    found = []

    def once(message):
        if message not in found:
            found.append(message)

    for design, robot in _designs(study):
        where = f" (design {design})" if study.n_designs > 1 else ""
        far = float(np.max(np.linalg.norm(robot.exit_points, axis=1)))
        if far > FAR:
            once(f"exits lie up to {far:,.0f} m from the origin{where}: beyond {FAR:,.0f} m; "
                 "are they in mm?")
        xy = robot.exit_points[:, :2]
        frame = float(np.max(np.linalg.norm(xy[:, None] - xy[None], axis=2)))
        if frame < SMALL_FRAME:
            once(f"the exits span only {frame:.3g} m horizontally{where}: under "
                 f"{SMALL_FRAME} m; are they in km?")
        lo, hi = DENSITY_RANGE
        for rho in np.unique(robot.cable_density):
            if not lo <= rho <= hi:
                once(f"cable density {rho:g} kg/m{where} is outside [{lo:g}, {hi:g}] kg/m; "
                     "is it in g/m?")
        if robot.platform_mass > HEAVY:
            once(f"platform mass {robot.platform_mass:,.0f} kg{where} is above {HEAVY:,.0f} kg;"
                 " is it in g?")
        pts = _workspace_xy_z(study, robot)
        reach = float(np.max(np.linalg.norm(pts, axis=1)))
        if reach > FAR:
            once(f"the workspace reaches {reach:,.0f} m from the origin{where}: beyond "
                 f"{FAR:,.0f} m; is it in mm?")
        if not np.any(_hull_contains(pts[:, :2], xy)):
            once(f"the workspace lies entirely outside the exits' horizontal hull{where}: "
                 "no pose can be held by pulls from above")
        # min_tension along straight chords at the workspace's centre: its vertical pull
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        d = robot.exit_points - centre
        chord = np.linalg.norm(d, axis=1)
        lift = float(np.sum(robot.min_tension * np.where(chord > 0, d[:, 2] / chord, 0.0)))
        weight = robot.platform_mass * robot.gravity
        if lift > weight:
            once(f"min_tension pulls {lift:,.0f} N up at the workspace's centre{where}, more "
                 f"than the platform's weight {weight:,.0f} N: every pose there would fail on "
                 "min_tension")
    if study.sizing is not None:
        for c in study.sizing.catalogue:
            if c.diameter > WIDE_ROPE:
                once(f"catalogue rope {c.name!r}: diameter {c.diameter:g} m above "
                     f"{WIDE_ROPE} m; is it in mm?")
            if c.breaking_load < WEAK_ROPE:
                once(f"catalogue rope {c.name!r}: breaking load {c.breaking_load:g} N under "
                     f"{WEAK_ROPE:g} N; is it in kN?")
    return found
