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

import numpy as np
import pandas as pd

from . import figures, tables

__all__ = ["RUNNERS_UP", "recommendation_section"]

#: runners-up said in words; the ranked table shows this many more
RUNNERS_UP = 4
RANKED_ROWS = 10
#: the best design's figures shown, by group: (designs.parquet column, label)
_FIGURES = {
    "workspace": [("worst_tension", "worst-case tension"), ("worst_cable", "on cable"),
                  ("feasible_fraction", "feasible fraction of the workspace"),
                  ("feasible_volume", "feasible volume"),
                  ("min_clearance", "smallest clearance to floor and obstacles"),
                  ("min_lowest_z", "lowest cable point"),
                  ("longest_cable", "longest cable")],
    "rope": [("sizing_cable", "rope"), ("sizing_cable_density", "its density"),
             ("sizing_worst_tension", "worst-case tension (sizing pass)"),
             ("sizing_required_breaking_load", "required breaking load"),
             ("sizing_breaking_load", "the rope's breaking load")],
    "drum": [("sizing_min_drum_radius", "smallest drum radius (D/d)"),
             ("sizing_drum_torque", "drum torque"),
             ("sizing_stroke", "working stroke"), ("sizing_drum_turns", "turns on the drum"),
             ("sizing_drum_layers", "layers")],
    "motor": [("sizing_motor_torque", "peak motor torque"),
              ("sizing_motor_torque_rms", "rms motor torque"),
              ("sizing_motor_speed_rpm", "peak motor speed"),
              ("sizing_power", "peak motoring power"),
              ("sizing_power_regenerative", "peak regenerated power")],
}


def _value(v, unit) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v)).lower()
    if isinstance(v, str):
        return html.escape(v)
    if v is None or v is pd.NA or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    text = tables.UNIT_FORMATS.get(unit, "{:,.4g}").format(v)
    return f"{text} {html.escape(unit)}" if unit and unit != "-" else text


def _pct(a, b) -> str:
    return f"{100 * (a - b) / abs(b):+.1f} %" if b else "-"


def _runner_up(row, best, minimise, units) -> str:
    """Say why ``row`` ranks after ``best``: the first minimised column it is worse in."""
    for c in minimise:
        a, b = float(row[c]), float(best[c])
        if a != b:
            text = (f"{html.escape(c)} {_value(a, units.get(c, ''))} against "
                    f"{_value(b, units.get(c, ''))} ({_pct(a, b)})")
            break
    else:
        text = "ties with the best in every minimised column (ranked after it by design_id)"
    if bool(row["pareto"]) and len(minimise) > 1:
        better = [c for c in minimise if float(row[c]) < float(best[c])]
        if better:
            text += ("; on the Pareto front: better in " + ", ".join(
                f"{html.escape(c)} ({_value(float(row[c]), units.get(c, ''))})" for c in better))
    return text


def _rejected(frame, study, units) -> str:
    """Group the designs that fail the requirements by the first requirement they miss."""
    from ..study.decision import Decision, Threshold, rejection

    decision = Decision(
        require=tuple(Threshold(t["column"], value=t["value"], lower=t["min"], upper=t["max"])
                      for t in study["decision"]["require"]),
        minimise=tuple(study["decision"]["minimise"]))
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
        named = {}            # the failing poses and samples counted by limit
        for part in ("failures", "trajectory_failures"):
            for text_json in group.get(part, []):
                for k, n in json.loads(text_json or "{}").items():
                    limit = k.split("/")[1]
                    named[limit] = named.get(limit, 0) + int(n)
        bad = sum(named.values())
        if column == "meets_workspace" and bad:
            top = max(named, key=named.get)
            text += (f": {bad:,} required poses and samples not ok, most of them limited by "
                     f"{top} (" + ", ".join(f"{n} {c:,}" for n, c in
                                            sorted(named.items(), key=lambda kv: -kv[1]))
                     + ")")
        elif column in group and pd.api.types.is_numeric_dtype(group[column]) \
                and not pd.api.types.is_bool_dtype(group[column]):
            values = group[column].to_numpy(dtype=float)
            if np.any(np.isfinite(values)):
                text += (f": {html.escape(column)} from "
                         f"{_value(float(np.nanmin(values)), units.get(column, ''))} to "
                         f"{_value(float(np.nanmax(values)), units.get(column, ''))}")
        items.append(f"<li>{text}.</li>")
    return ("<p>Designs that fail the requirements (grouped by the first they miss; "
            "the Workspace section says why poses fail):</p><ul>" + "".join(items) + "</ul>")


def recommendation_section(study: dict, designs: pd.DataFrame, units: dict, figure) -> str:
    """Return the Recommendation section's HTML (see the module).

    ``designs``: DIR/designs.parquet as a frame; ``units``: its columns' units;
    ``figure(fig, name)`` saves a figure and returns its ``<img>``.
    """
    model = "catenary" if "catenary" in study["models"] else study["models"][0]
    decision = study["decision"]
    minimise = decision["minimise"]
    keys = study["design_keys"]
    frame = designs[designs["model"].astype(str) == model].copy()
    rules = "; ".join(html.escape(t["text"]) for t in decision["require"])
    parts = [f"<p>From the <b>{html.escape(model)}</b> model (the straight model is for "
             f"comparison). Requirements: {rules}; minimised, in priority order: "
             + ", ".join(f"<code>{html.escape(c)}</code>" for c in minimise)
             + f" (study key <code>decision</code>). {int(frame['meets_requirements'].sum())} "
             f"of {len(frame)} designs meet the requirements, "
             f"{int(frame['pareto'].sum())} of them on the Pareto front.</p>"]
    ranked = frame[frame["rank"].notna()].sort_values("rank")
    if not len(ranked):
        parts.append("<p class='bad'>No design meets the requirements: none is "
                     "recommended.</p>")
    else:
        best = ranked.iloc[0]
        params = ", ".join(f"{html.escape(k)} = {_value(float(best[k]), units.get(k, ''))}"
                           for k in keys) or "the robot file's own parameters"
        parts.append(f"<p><b>Recommended: design {int(best['design_id'])}</b> ({params}).</p>")
        rows = []
        for group, items in _FIGURES.items():
            for column, label in items:
                if column in best.index and not (
                        isinstance(best[column], float) and np.isnan(best[column])):
                    rows.append({"group": group, "quantity": label,
                                 "value": _value(best[column], units.get(column, "")),
                                 "column": column})
        if "sizing_cable" not in best.index:
            parts.append("<p>The study has no <code>sizing</code> key: no rope, drum or "
                         "motor is chosen.</p>")
        parts.append(tables.table(pd.DataFrame(rows).rename(
            columns={"column": "designs.csv column"})))
        lowest = float(best.get("min_lowest_z", np.nan))
        floor = (study["robot"].get("environment") or {}).get("floor")
        if floor is None and np.isfinite(lowest) and lowest < 0:
            parts.append(f"<p class='bad'>Its cables sag to z = {lowest:,.1f} m, below "
                         "z = 0: the robot file has no <code>environment</code> section, so "
                         "no floor bounds them. Give <code>environment.floor</code> and "
                         "<code>clearance</code> to make clearance part of feasibility "
                         "(docs/physics.md §9).</p>")
        others = ranked.iloc[1:1 + RUNNERS_UP]
        if len(others):
            parts.append("<p>Why the runners-up lost:</p><ul>" + "".join(
                f"<li>rank {int(r['rank'])}, design {int(r['design_id'])}: "
                f"{_runner_up(r, best, minimise, units)}.</li>" for _, r in others.iterrows())
                + "</ul>")
        if model != "straight" and "straight" in study["models"]:
            st = designs[(designs["model"].astype(str) == "straight") & designs["rank"].notna()]
            if len(st):
                pick = st.sort_values("rank").iloc[0]
                same = int(pick["design_id"]) == int(best["design_id"])
                parts.append(
                    f"<p>The straight (massless) model would pick design "
                    f"{int(pick['design_id'])}" + (" too" if same else
                                                   f" instead of {int(best['design_id'])}")
                    + f", at {html.escape(minimise[0])} "
                    f"{_value(float(pick[minimise[0]]), units.get(minimise[0], ''))} against "
                    f"the catenary model's {_value(float(best[minimise[0]]), units.get(minimise[0], ''))}"  # noqa: E501
                    " for its own pick.</p>")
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
