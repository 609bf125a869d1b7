"""The report's opening: the recommended design, why the others lost, the Pareto front.

Read from ``DIR/designs.parquet`` alone (its decision columns ``meets_requirements``,
``pareto`` and ``rank``, :mod:`explorer.study.decision`). The recommendation is the
catenary model's rank-1 design (the straight model is for comparison: its own choice is
named beside it); the runners-up are said with the first minimised column in which they are
worse; the designs that fail the requirements are grouped by the first requirement they
miss, with the limit most of their failing poses name.
"""

from __future__ import annotations

import html
import json
import math

import numpy as np
import pandas as pd

from . import figures, tables

__all__ = ["RUNNERS_UP", "recommendation_section"]

#: runners-up said in words; the ranked table shows this many more
RUNNERS_UP = 4
RANKED_ROWS = 10
NEAR_BEST = 0.05          # designs within this fraction of the best's first column
EDGE = 0.03               # a parameter this close (fraction of its range) to a bound
EDGE_GAIN = 0.01          # below this, the objective is nearly flat towards a range's end
#: the best design's figures shown, by group: (designs.parquet column, label); "as solved"
#: is with the study's own cables, "sized" with the rope the sizing pass chose
_FIGURES = {
    "as solved": [("worst_tension", "worst-case tension"), ("worst_cable", "on cable"),
                  ("feasible_fraction",
                   "feasible fraction of the workspace poses (each counts once)"),
                  ("feasible_volume", "feasible volume (each pose weighted by its grid cell)"),
                  ("min_clearance", "smallest clearance to floor and obstacles"),
                  ("min_lowest_z", "lowest cable point"),
                  ("longest_cable", "longest cable")],
    "rope": [("sizing_cable", "rope chosen"), ("sizing_cable_density", "its density"),
             ("sizing_worst_tension", "worst-case tension with it"),
             ("sizing_required_breaking_load", "required breaking load"),
             ("sizing_breaking_load", "the rope's breaking load"),
             ("sizing_min_lowest_z", "lowest cable point with it"),
             ("sizing_min_clearance", "smallest clearance with it")],
    "drum": [("sizing_min_drum_radius", "smallest drum radius (D/d)"),
             ("sizing_drum_capacity",
              "longest cable, exit point to platform (add the run to the drum)"),
             ("sizing_drum_torque", "drum torque"),
             ("sizing_stroke", "working stroke"),
             ("sizing_drum_turns", "turns on the drum (the stroke and the dead wraps)"),
             ("sizing_drum_layers", "layers")],
    "motor": [("sizing_motor_torque", "peak motor torque (one winch)"),
              ("sizing_motor_torque_rms", "rms motor torque (the largest winch)"),
              ("sizing_motor_speed_rpm", "peak motor speed (one winch)"),
              ("sizing_power", "peak motoring power (one winch)"),
              ("sizing_power_regenerative", "peak regenerated power (one winch)")],
}


def report_model(study: dict) -> str:
    """Return the model the report recommends from: catenary when solved, else the first."""
    return "catenary" if "catenary" in study["models"] else study["models"][0]


def _value(v, unit) -> str:
    """Format a value with its unit, as plain text (escape it for HTML)."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v)).lower()
    if isinstance(v, str):
        return v
    if v is None or v is pd.NA or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    text = tables.UNIT_FORMATS.get(unit, "{:,.4g}").format(v)
    return f"{text} {unit}" if unit and unit != "-" else text


def _v(v, unit) -> str:
    return html.escape(_value(v, unit))


def _pct(a, b) -> str:
    return f"{100 * (a - b) / abs(b):+.1f} %" if b else "-"


def _percent(fraction) -> str:
    """Format a fraction as a percentage in plain digits, three significant below 100 %."""
    v = 100 * fraction
    if abs(v) >= 100:
        return f"{v:,.0f}"
    return np.format_float_positional(v, precision=3, unique=False, fractional=False,
                                      trim="-")


def _runner_up(row, best, minimise, units) -> str:
    """Say why ``row`` ranks after ``best``: the first minimised column it is worse in."""
    for c in minimise:
        a, b = float(row[c]), float(best[c])
        if a != b:
            text = (f"{html.escape(c)} {_v(a, units.get(c, ''))} against "
                    f"{_v(b, units.get(c, ''))} ({_pct(a, b)})")
            break
    else:
        text = "ties with the best in every minimised column (ranked after it by design_id)"
    if bool(row["pareto"]) and len(minimise) > 1:
        better = [c for c in minimise if float(row[c]) < float(best[c])]
        if better:
            text += ("; on the Pareto front: better in " + ", ".join(
                f"{html.escape(c)} ({_v(float(row[c]), units.get(c, ''))})" for c in better))
    return text


def _near_end(study, best, sags) -> str:
    """Say why a lowest cable point may sit nearer the floor than the clearance allows.

    The clearance leaves out the part of each cable within the attachment radius of its ends
    (docs/physics.md §9); the lowest point counts the whole cable. ``sags``: (label, lowest
    point [m]) of the recommended design's figures.
    """
    env = study["robot"].get("environment") or {}
    if not env:
        return ""
    floor = _parameter(best, "environment.floor", env["floor"])
    clearance = _parameter(best, "environment.clearance", env["clearance"])
    radius = env.get("attachment_radius")
    radius = clearance if radius is None else float(radius)
    low = [(w, z) for w, z in sags if np.isfinite(z) and z < floor + clearance]
    if not low:
        return ""
    return ("<p>The lowest cable point ("
            + "; ".join(f"{w}: z = {z:,.3f} m" for w, z in low)
            + f") lies less than the clearance, {clearance:g} m, above the floor at z = "
            f"{floor:g} m, and every clearance still holds: it is within the attachment "
            f"radius, {radius:g} m, of one of the cable's ends (the platform or the exit), "
            "the part of each cable that the clearance leaves out (docs/physics.md §9).</p>")


def _parameter(row, key, robot_value) -> float:
    """Return a design's value of ``key``: its grid parameter, else the robot file's."""
    return float(row[key]) if key in row.index else float(robot_value)


def _density(study, row) -> float:
    """Return the cable density [kg/m] a design was solved with (its parameter or the robot's)."""
    return _parameter(row, "cable.density", study["robot"]["density"])


def _rejected(frame, study, units) -> str:
    """Group the designs that fail the requirements by the first requirement they miss."""
    from ..study.decision import Decision, rejection

    decision = Decision.from_description(study["decision"])
    failing = frame[~frame["meets_requirements"].astype(bool)]
    if not len(failing):
        return "<p>Every design meets the requirements.</p>"
    missed = rejection(failing, decision)
    items = []
    for (reason, column), group in failing.groupby([missed["reason"], missed["column"]],
                                                   sort=False):
        ids = group["design_id"].astype(int).tolist()
        shown = ", ".join(str(d) for d in ids[:12]) + (", ..." if len(ids) > 12 else "")
        text = f"<b>{html.escape(reason)}</b> fails for {len(ids)} design(s) ({shown})"
        named = _failures_by_limit(group)
        bad = sum(named.values())
        if column == "meets_workspace" and bad:
            text += (f": {bad:,} of their required poses and samples are not ok, "
                     + _by_limit(named, "these designs"))
        elif column.startswith("sizing_") and "sizing_cable" in group:
            none = group["sizing_cable"].isna().to_numpy()
            said = []
            if np.any(none):
                said.append(f"{int(none.sum())} have no catalogue rope with which every "
                            "required pose and sample is ok (each tried with its breaking load "
                            "over the safety factor as its upper bound, then the strongest "
                            "without that bound)")
                unsized = _failures_by_limit(group[none])
                if unsized:
                    said[-1] += (f"; with the rope they were solved with, "
                                 f"{sum(unsized.values()):,} of their required poses and "
                                 "samples are not ok, " + _by_limit(unsized, "them"))
            need = group["sizing_cable_density"].to_numpy(dtype=float)[~none]
            have = np.array([_density(study, r) for _, r in group[~none].iterrows()])
            if column == "sizing_density_ok" and len(need) and np.any(np.isfinite(need)):
                said.append(f"{len(need)} need a rope of {np.nanmin(need):g} to "
                            f"{np.nanmax(need):g} kg/m, heavier than the {np.min(have):g}"
                            + (f" to {np.max(have):g}" if np.ptp(have) else "")
                            + " kg/m their workspace was solved with (solve them with that "
                            "density to size them)")
            if said:
                text += ": " + "; ".join(said)
        elif column in group and pd.api.types.is_numeric_dtype(group[column]) \
                and not pd.api.types.is_bool_dtype(group[column]):
            values = group[column].to_numpy(dtype=float)
            if np.any(np.isfinite(values)):
                text += (f": {html.escape(column)} from "
                         f"{_v(float(np.nanmin(values)), units.get(column, ''))} to "
                         f"{_v(float(np.nanmax(values)), units.get(column, ''))}")
        items.append(f"<li>{text}.</li>")
    return ("<p>Designs that fail the requirements (grouped by the first they miss; "
            "the Workspace section says why poses fail):</p><ul>" + "".join(items) + "</ul>")


def _failures_by_limit(group) -> dict:
    """Count the not-ok required poses and samples of these designs by limit."""
    named = {}
    for part in ("failures", "trajectory_failures"):
        for text_json in group.get(part, []):
            for k, n in json.loads(text_json or "{}").items():
                limit = k.split("/")[1]
                named[limit] = named.get(limit, 0) + int(n)
    return named


def _by_limit(named, whom) -> str:
    """'most of them limited by X (counted by limit over <whom>: ...)'."""
    top = max(named, key=named.get)
    return (f"most of them limited by {top} (counted by limit over {whom}: " + ", ".join(
        f"{c:,} at {n}" for n, c in sorted(named.items(), key=lambda kv: -kv[1])) + ")")


def _ranges(study) -> dict:
    """Each design parameter's range: (low, high) of a design space or a grid's values."""
    space = study.get("design_space")
    if space:
        return {k: (lo, hi) for k, lo, hi in space["parameters"]}
    return {k: (min(v), max(v)) for k, v in study["grid"] if len(v) > 1}


def _grid_step_in(study, best, k, end, frame):
    """Return the design one grid step in from ``best`` along ``k``, or None.

    One step away from ``k``'s ``end`` (low or high), the other grid keys as in ``best``: a
    row of ``frame`` (the model's designs). None where the study has no grid over ``k`` (a
    sampled design space has no such neighbour).
    """
    if frame is None or study.get("design_space"):
        return None
    grid = {key: sorted(float(x) for x in values) for key, values in study.get("grid") or []}
    if k not in grid or k not in frame:
        return None
    v = float(best[k])
    inward = [x for x in grid[k] if (x > v if end == "low" else x < v)]
    if not inward:
        return None
    step = min(inward) if end == "low" else max(inward)
    match = frame[k].to_numpy(dtype=float) == step
    for other in grid:
        if other != k and other in frame:
            match &= frame[other].to_numpy(dtype=float) == float(best[other])
    rows = frame[match]
    return rows.iloc[0] if len(rows) else None


def _slice(study, k, step, first, b, unit, units):
    """Say how ``step`` (the design one grid step in along ``k``) compares with the best.

    ``b`` is the best design's ``first`` column. None where the designs carry no
    ``meets_requirements`` column (nothing can be said of the step).
    """
    if "meets_requirements" not in step.index:
        return None
    others = len(study.get("grid") or []) > 1
    where = (f"one grid step in, at {html.escape(k)} = {_v(float(step[k]), unit)}"
             + (" with the other parameters as in the recommended design" if others else ""))
    if not bool(step["meets_requirements"]):
        return f"{where}, the design misses the requirements"
    a = float(step[first])
    column = f"<code>{html.escape(first)}</code>"
    if a == b:
        return f"{where}, {column} is equal"
    if b == 0:
        u = units.get(first, "")
        return f"{where}, {column} is {_v(a, u)} against {_v(b, u)}"
    return f"{where}, {column} is {_percent((a - b) / abs(b))} % higher"


def _edges(study, best, units, ranked=None, first=None, frame=None) -> str:
    """Say which of the best design's parameters sit at an end of their range.

    With ``ranked`` (the ranked designs) and ``first`` (the first minimised column): by how
    much the best design away from that end is worse; with ``frame`` too (every design of the
    model) on a grid, also the one-parameter slice: the design one grid step in, the other
    parameters as in the best design (worse by how much, or missing the requirements).
    """
    steep = []
    flat = []
    alone = []
    grid = not study.get("design_space")
    for k, (lo, hi) in _ranges(study).items():
        v, span = float(best[k]), hi - lo
        unit = units.get(k, "")
        # on a grid a value is at an end only when it is the end (the next grid value may be
        # within EDGE of it); a sampled design space has no value exactly at its bounds
        ends = ((("low", lo, v == lo), ("high", hi, v == hi)) if grid else
                (("low", lo, v - lo <= EDGE * span), ("high", hi, hi - v <= EDGE * span)))
        for end, bound, near in ends:
            if not near:
                continue
            text = (f"{html.escape(k)} = {_v(v, unit)} is at the {end} end of its range "
                    f"[{lo:g}, {hi:g}]{(' ' + html.escape(unit)) if unit else ''}")
            gain = math.nan
            away = None
            b = float(best[first]) if first is not None else math.nan
            if ranked is not None and first is not None:
                values = ranked[k].to_numpy(dtype=float)
                away = ranked[values != bound if grid else np.abs(values - bound) > EDGE * span]
                if len(away) and b != 0:
                    gain = (float(away[first].min()) - b) / abs(b)
            clauses = []
            step = _grid_step_in(study, best, k, end, frame) if first is not None else None
            slice_clause = None if step is None else _slice(study, k, step, first, b, unit,
                                                            units)
            if slice_clause:
                clauses.append(slice_clause)
            if math.isfinite(gain):
                clauses.append(f"the best design away from that end has <code>"
                               f"{html.escape(first)}</code> {_percent(gain)} % higher")
            if clauses:
                text += " (" + "; ".join(clauses) + ")"
            if math.isfinite(gain):
                (flat if gain < EDGE_GAIN else steep).append(text)
            elif away is not None and not len(away):
                alone.append(text)
            else:
                steep.append(text)
    out = ""
    if steep:
        out += ("<p>" + "; ".join(steep) + ": the objective still falls towards that end, so "
                "where the parameter is the designer's to choose, a better design may lie "
                "beyond the range studied.</p>")
    if flat:
        out += ("<p>" + "; ".join(flat) + f": the best design away from the end is less "
                f"than {100 * EDGE_GAIN:g} % worse, so, with the other parameters chosen "
                "again, the objective is nearly flat towards that end: the end gains little "
                "over the rest of the range studied.</p>")
    if alone:
        out += ("<p>" + "; ".join(alone) + ": no design that meets the requirements lies away "
                "from that end, so the range studied says nothing of how the objective runs "
                "there.</p>")
    return out


def _near_best(study, ranked, best, minimise, units) -> str:
    """Say how the parameters spread over the designs nearly as good as the best."""
    first = minimise[0]
    b = float(best[first])
    near = ranked[ranked[first].to_numpy(dtype=float) <= b + NEAR_BEST * abs(b)]
    keys = study["design_keys"]
    if len(near) < 2 or not keys:
        return ""
    spans = ", ".join(f"{html.escape(k)} {near[k].min():.4g} to {near[k].max():.4g}"
                      + (f" {html.escape(units[k])}" if units.get(k) else "") for k in keys)
    return (f"<p>{len(near)} designs are within {100 * NEAR_BEST:g} % of the best's "
            f"<code>{html.escape(first)}</code>; over them {spans}. A parameter that spans "
            "most of its range there matters little near the optimum.</p>")


def recommendation_section(study: dict, designs: pd.DataFrame, units: dict, figure) -> str:
    """Return the Recommendation section's HTML (see the module).

    ``designs``: DIR/designs.parquet as a frame; ``units``: its columns' units;
    ``figure(fig, name)`` saves a figure and returns its ``<img>``.
    """
    model = report_model(study)
    decision = study["decision"]
    minimise = decision["minimise"]
    keys = study["design_keys"]
    frame = designs[designs["model"].astype(str) == model].copy()
    rules = "; ".join(html.escape(t["text"]) for t in decision["require"])
    n_front = int(frame["pareto"].sum())
    parts = [f"<p>From the <b>{html.escape(model)}</b> model (the straight model is for "
             f"comparison). Requirements: {rules}; minimised, in priority order: "
             + ", ".join(f"<code>{html.escape(c)}</code>" for c in minimise)
             + f" (study key <code>decision</code>). {int(frame['meets_requirements'].sum())} "
             f"of {len(frame)} designs meet the requirements, {n_front} of them on the "
             "Pareto front.</p>"]
    ranked = frame[frame["rank"].notna()].sort_values("rank")
    if not len(ranked):
        parts.append("<p class='bad'>No design meets the requirements: none is "
                     "recommended.</p>")
    else:
        best = ranked.iloc[0]
        params = ", ".join(f"{html.escape(k)} = {_v(float(best[k]), units.get(k, ''))}"
                           for k in keys) or "the robot file's own parameters"
        parts.append(f"<p><b>Recommended: design {int(best['design_id'])}</b> ({params}).</p>")
        sized = "sizing_cable" in best.index
        density = _density(study, best)
        resolved = bool((study.get("sizing") or {}).get("select_cable"))
        rows = []
        for group, items in _FIGURES.items():
            label = (f"as solved ({density:g} kg/m cables)" if group == "as solved" and sized
                     else group)
            for column, name in items:
                if not resolved and name.endswith(" with it"):
                    # no re-solve with the rope chosen: these are the solved cables' figures
                    name = name[:-len(" with it")] + " (sizing pass, the cables as solved)"
                if column in best.index and not (
                        isinstance(best[column], float) and np.isnan(best[column])):
                    rows.append({"": label, "quantity": name,
                                 "value": _value(best[column], units.get(column, "")),
                                 "designs.csv column": column})
        if not sized:
            parts.append("<p>The study has no <code>sizing</code> key: no rope, drum or "
                         "motor is chosen.</p>")
        elif best.get("sizing_cable_density") is not None and \
                float(best["sizing_cable_density"]) != density:
            chosen = float(best["sizing_cable_density"])
            # the sizing pass's own verdict: no heavier than the lightest cable solved
            safe_side = bool(best["sizing_density_ok"])
            per = (study["robot"].get("per_cable") or {}).get("density")
            lightest = (float(min(per)) if per and "cable.density" not in best.index
                        else density)
            if resolved:
                solved_ea = study["robot"].get("stiffness")
                rope_ea = (study.get("sizing") or {}).get("stiffness", {}).get(
                    str(best.get("sizing_cable")))
                ea = ""
                if solved_ea is not None:
                    ea = (f" and EA {rope_ea:.3g} N (the catalogue's; the workspace's "
                          f"{solved_ea:.3g} N)" if rope_ea is not None else
                          f" (the catalogue gives no EA: the robot file's {solved_ea:.3g} N "
                          "is kept)")
                elif rope_ea is not None:
                    ea = (f" (its EA, {rope_ea:.3g} N in the catalogue, is not used: the "
                          "robot file gives no <code>cable.stiffness</code>, so every cable "
                          "is solved inextensible)")
                parts.append(f"<p>The workspace was solved with {density:g} kg/m cables; the "
                             f"rope chosen weighs {chosen:g} kg/m{ea}, and the rope, drum and "
                             "motor rows are from the sizing pass's re-solve with it, its "
                             "breaking load over the safety factor as its upper bound (the "
                             "ranking uses the columns named above).</p>")
                note = (study.get("sizing") or {}).get("notes", {}).get(
                    str(best.get("sizing_cable")))
                if note:
                    parts.append(f"<p class='bad'>The catalogue's figures for "
                                 f"{html.escape(str(best.get('sizing_cable')))} are not a "
                                 f"maker's datasheet values: {html.escape(note)}. Confirm its "
                                 "density and breaking load with the maker of the rope bought "
                                 "before building to this recommendation.</p>")
            else:
                safe = ("none of those cables is lighter than the rope chosen, so these rows are "
                        "expected to err on the safe side (a lighter rope sags less and carries "
                        "less of its own weight), but only a re-solve shows it"
                        if safe_side else
                        "some are lighter than the rope chosen, whose own sag and tensions are "
                        "larger: these rows underestimate them")
                tag = "<p>" if safe_side else "<p class='bad'>"
                solved = (f"{density:g} kg/m cables" if lightest == density else
                          f"cables of {lightest:g} to {density:g} kg/m")
                drop = (" (and drop the grid over <code>cable.density</code>, which "
                        "<code>select_cable</code> cannot be combined with)"
                        if "cable.density" in study.get("design_keys", []) else "")
                parts.append(f"{tag}The "
                             f"workspace was solved with {solved}; the rope "
                             f"chosen weighs {chosen:g} kg/m. The sizing pass did not re-solve "
                             "with it (<code>sizing.select_cable</code> is false): the rope, "
                             f"drum and motor rows use the tensions of those cables, and {safe}"
                             f". Set <code>select_cable: true</code>{drop} to re-solve with "
                             "each candidate rope, lightest first.</p>")
        parts.append(tables.table(pd.DataFrame(rows)))
        sags = [(f"as solved ({density:g} kg/m)", float(best.get("min_lowest_z", np.nan)))]
        if sized and resolved:
            sags.append(("with the rope chosen", float(best.get("sizing_min_lowest_z", np.nan))))
        below = [(w, z) for w, z in sags if np.isfinite(z) and z < 0]
        if not (study["robot"].get("environment") or {}) and below:
            parts.append("<p class='bad'>Its cables sag below z = 0 ("
                         + "; ".join(f"{w}: to z = {z:,.1f} m" for w, z in below)
                         + "), and those poses still count as feasible: the robot file has no "
                         "<code>environment</code> section, so no floor bounds them. Give "
                         "<code>environment.floor</code> and <code>clearance</code> to make "
                         "clearance part of feasibility (docs/physics.md §9).</p>")
        parts.append(_near_end(study, best, sags))
        parts.append(_edges(study, best, units, ranked, minimise[0], frame))
        others = ranked.iloc[1:1 + RUNNERS_UP]
        if len(others):
            parts.append("<p>Why the runners-up lost:</p><ul>" + "".join(
                f"<li>rank {int(r['rank'])}, design {int(r['design_id'])}: "
                f"{_runner_up(r, best, minimise, units)}.</li>" for _, r in others.iterrows())
                + "</ul>")
        parts.append(_near_best(study, ranked, best, minimise, units))
        if model != "straight" and "straight" in study["models"]:
            parts.append(_straight(designs, best, minimise[0], units))
        lead = ["rank", "design_id", *keys, *minimise, "pareto"]
        top = ranked.head(RANKED_ROWS)[[c for c in dict.fromkeys(lead) if c in ranked]]
        top = top.astype({"rank": int})
        parts.append(f"<h3>Ranked designs</h3><p>The first {len(top)} of {len(ranked)} "
                     "ranked designs; all are in <code>designs.csv</code> (columns "
                     "<code>meets_requirements</code>, <code>pareto</code>, "
                     "<code>rank</code>).</p>"
                     + tables.narrow_tables(top, ["rank", "design_id"], units,
                                            tables.formats(units)))
    parts.append(_rejected(frame, study, units))
    if len(minimise) >= 2:
        x, y = minimise[0], minimise[1]
        best_index = None
        if len(ranked):
            best_index = int(np.flatnonzero(frame["rank"].to_numpy(dtype=float) == 1)[0])
        if len(ranked) == 1:
            parts.append("<p>Only one design meets the requirements, so it is the whole "
                         "Pareto front: there is nothing to trade between the minimised "
                         "columns here.</p>")
        elif n_front == 1:
            parts.append(f"<p>One design is on the Pareto front: of the {len(ranked)} that "
                         "meet the requirements it is the best in every minimised column at "
                         "once, so over this design space they do not conflict.</p>")
        label = [f"{c} [{units[c]}]" if units.get(c) else c for c in (x, y)]
        parts.append(figure(figures.pareto(
            frame[x].to_numpy(dtype=float), frame[y].to_numpy(dtype=float),
            frame["meets_requirements"].to_numpy(dtype=bool),
            frame["pareto"].to_numpy(dtype=bool), best_index, label,
            f"{y} against {x} ({model} model)\nthe Pareto front among the designs that meet "
            "the requirements"), "pareto.png"))
    else:
        parts.append("<p>One minimised column: no Pareto plot (the front is the best "
                     "design and its ties). Give two or more in "
                     "<code>decision.minimise</code> to trade them off.</p>")
    return "".join(parts)


def _straight(designs, best, column, units) -> str:
    """Set the straight model's figure for the recommended design, and its own pick, beside."""
    straight = designs[designs["model"].astype(str) == "straight"]
    same = straight[straight["design_id"] == best["design_id"]]
    text = ""
    a, b = float(best[column]), float(same[column].iloc[0]) if len(same) else np.nan
    unit = units.get(column, "")
    if np.isfinite(a) and np.isfinite(b):
        side = "below" if b < a else "above"
        text = (f"The straight (massless) model gives this design {html.escape(column)} "
                f"{_v(b, unit)}, {abs(100 * (b - a) / a) if a else 0:.1f} % {side} the "
                f"catenary model's {_v(a, unit)}")
    ranked = straight[straight["rank"].notna()]
    if len(ranked):
        pick = int(ranked.sort_values("rank")["design_id"].iloc[0])
        text += ("; it would recommend " + ("the same design" if pick == int(best["design_id"])
                                              else f"design {pick} instead"))
    return f"<p>{text}.</p>" if text else ""
