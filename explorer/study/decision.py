"""A study's decision: which designs are acceptable, which are best, and why the others lost.

The study key ``decision`` holds thresholds on the columns of ``DIR/designs.parquet``
(``require``) and the columns to minimise, in priority order (``minimise``). Without it the
requirement is ``meets_workspace`` and the designs are ranked by ``worst_tension``.
:func:`decide` adds to the designs table:

- ``meets_requirements``: every threshold holds, every ``minimise`` column has a value
  (a column without one, NaN, fails its threshold: a design that was never sized has no
  ``sizing_power`` and cannot be recommended on it) and, in a sized study, a catalogue rope
  was found that holds it (``sizing_cable``): a design no rope can carry is never
  recommended;
- ``pareto``: among the designs of the same model that meet the requirements, not dominated
  over the ``minimise`` columns (design j dominates k when it is no worse in every column
  and better in one);
- ``rank``: within each model, the designs that meet the requirements ordered by the first
  ``minimise`` column, then the next (then by ``design_id``), from 1; the others get none
  (docs/physics.md §11).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pyarrow as pa

from .schema import default

__all__ = ["DEFAULT_MINIMISE", "DEFAULT_REQUIRE", "Decision", "Threshold", "decide",
           "parse_decision", "rejection"]


@dataclass(frozen=True)
class Threshold:
    """One requirement on a designs.parquet column: equal to ``value`` (a flag) or in a range."""

    column: str
    value: bool | None = None        # a boolean column must equal it
    lower: float | None = None       # a numeric column must be >= lower ...
    upper: float | None = None       # ... and <= upper

    def holds(self, values: np.ndarray) -> np.ndarray:
        """Where the column's values meet the threshold (NaN and missing never do)."""
        if self.value is not None:
            return np.array([v is not None and not (isinstance(v, float) and math.isnan(v))
                             and bool(v) == self.value for v in values], dtype=bool)
        x = np.asarray(values, dtype=float)
        ok = np.isfinite(x)
        if self.lower is not None:
            ok &= x >= self.lower
        if self.upper is not None:
            ok &= x <= self.upper
        return ok

    def text(self) -> str:
        """Say the requirement in words, e.g. ``min_clearance >= 2``."""
        if self.value is not None:
            return f"{self.column} is {str(self.value).lower()}"
        if self.lower is not None and self.upper is not None:
            return f"{self.lower:g} <= {self.column} <= {self.upper:g}"
        if self.lower is not None:
            return f"{self.column} >= {self.lower:g}"
        return f"{self.column} <= {self.upper:g}"


# the defaults are the schema's (one place for each fact); require's are flags
DEFAULT_REQUIRE = tuple(Threshold(k, value=bool(v)) for k, v in default("decision.require").items())
DEFAULT_MINIMISE = tuple(default("decision.minimise"))


@dataclass(frozen=True)
class Decision:
    """The validated ``decision`` key (defaults: :data:`DEFAULT_REQUIRE`, ``DEFAULT_MINIMISE``)."""

    require: tuple = DEFAULT_REQUIRE
    minimise: tuple = DEFAULT_MINIMISE

    def describe(self) -> dict:
        """JSON-able description (study.json); :meth:`from_description` reads it back."""
        return {"require": [{"column": t.column, "value": t.value, "min": t.lower,
                             "max": t.upper, "text": t.text()} for t in self.require],
                "minimise": list(self.minimise)}

    @classmethod
    def from_description(cls, description: dict) -> Decision:
        """Rebuild a decision from :meth:`describe`'s output."""
        return cls(require=tuple(Threshold(t["column"], value=t["value"], lower=t["min"],
                                           upper=t["max"]) for t in description["require"]),
                   minimise=tuple(description["minimise"]))


def _kind(arrow_type) -> str:
    if pa.types.is_boolean(arrow_type):
        return "bool"
    if pa.types.is_integer(arrow_type) or pa.types.is_floating(arrow_type):
        return "number"
    return "text"


def parse_decision(raw, columns: dict, fail) -> Decision:
    """Validate the ``decision`` mapping against the designs table's ``columns`` (name: type).

    ``fail(message)`` raises (the validator's error, naming the file); every message names
    the key.
    """
    if not isinstance(raw, dict):
        fail(f"decision must be a mapping, got {type(raw).__name__}")
    for k in raw:
        if k not in ("require", "minimise"):
            fail(f"unknown key 'decision.{k}' (allowed: minimise, require)")

    def column(path, name):
        if not isinstance(name, str) or name not in columns:
            sized = "" if "sizing_power" in columns else \
                " (sizing_* columns need a sizing key)"
            usable = [c for c in columns if _kind(columns[c]) != "text"]
            close = difflib.get_close_matches(str(name), usable, n=3)
            hint = (f"; did you mean {' or '.join(close)}?" if close else
                    "; columns: " + ", ".join(usable))
            fail(f"{path}: {name!r} is not a column of designs.parquet{sized}{hint}")
        return name

    require = DEFAULT_REQUIRE
    if "require" in raw:
        given = raw["require"]
        if not isinstance(given, dict):
            fail("decision.require must be a mapping of designs.parquet columns to "
                 "thresholds")
        out = []
        for name, spec in given.items():
            path = f"decision.require.{name}"
            kind = _kind(columns[column(path, name)])
            if kind == "bool":
                if not isinstance(spec, bool):
                    fail(f"{path} must be true or false, got {spec!r}")
                out.append(Threshold(name, value=spec))
            elif kind == "number":
                if not isinstance(spec, dict) or not spec or set(spec) - {"min", "max"}:
                    fail(f"{path} must be {{min: ..., max: ...}} (either or both), got {spec!r}")
                bounds = {}
                for side in ("min", "max"):
                    if side in spec:
                        v = spec[side]
                        if isinstance(v, bool) or not isinstance(v, (int, float)) \
                                or not math.isfinite(v):
                            fail(f"{path}.{side} must be a number, got {v!r}")
                        bounds[side] = float(v)
                if bounds.get("min", -math.inf) > bounds.get("max", math.inf):
                    fail(f"{path}: min ({bounds['min']:g}) must not exceed max "
                         f"({bounds['max']:g})")
                out.append(Threshold(name, lower=bounds.get("min"), upper=bounds.get("max")))
            else:
                fail(f"{path}: {name} is a text column; thresholds apply to numbers and flags")
        require = tuple(out)
    minimise = DEFAULT_MINIMISE
    if "minimise" in raw:
        given = raw["minimise"]
        if not isinstance(given, list) or not given:
            fail("decision.minimise must be a non-empty list of designs.parquet columns")
        for i, name in enumerate(given):
            column(f"decision.minimise[{i}]", name)
            if _kind(columns[name]) != "number":
                fail(f"decision.minimise[{i}]: {name} is not a numeric column")
        if len(set(given)) != len(given):
            fail("decision.minimise lists a column twice")
        minimise = tuple(given)
    return Decision(require=require, minimise=minimise)


def rejection(frame: pd.DataFrame, decision: Decision) -> pd.DataFrame:
    """Name the first requirement each design misses ("" where it meets all).

    Columns ``reason`` (in words, e.g. ``min_clearance >= 2`` or ``no value of
    sizing_power``) and ``column`` (the designs.parquet column it is about).
    """
    reason = np.full(len(frame), "", dtype=object)
    column = np.full(len(frame), "", dtype=object)
    for t in decision.require:
        miss = ~t.holds(frame[t.column].to_numpy()) & (reason == "")
        reason[miss], column[miss] = t.text(), t.column
    if "sizing_cable" in frame:
        miss = frame["sizing_cable"].isna().to_numpy() & (reason == "")
        reason[miss], column[miss] = "a catalogue rope holds it", "sizing_cable"
    for name in decision.minimise:
        miss = ~np.isfinite(frame[name].to_numpy(dtype=float)) & (reason == "")
        reason[miss], column[miss] = f"no value of {name}", name
    return pd.DataFrame({"reason": reason, "column": column}, index=frame.index)


def pareto_front(values: np.ndarray) -> np.ndarray:
    """Mark the non-dominated rows of ``values`` (n, k), all to be minimised (finite).

    In lexicographic order a dominating row comes before the rows it dominates, and a row
    dominated by anything is dominated by a row of the front found so far, so each row is
    checked against that front only.
    """
    values = np.asarray(values, dtype=float)
    order = np.lexsort(values.T[::-1])
    front = []
    out = np.zeros(len(values), dtype=bool)
    for i in order:
        v = values[i]
        if front:
            f = values[front]
            if np.any(np.all(f <= v, axis=1) & np.any(f < v, axis=1)):
                continue
        front.append(i)
        out[i] = True
    return out


def decide(frame: pd.DataFrame, decision: Decision) -> pd.DataFrame:
    """Return ``frame`` with ``meets_requirements``, ``pareto`` and ``rank`` (see the module)."""
    frame = frame.copy()
    meets = (rejection(frame, decision)["reason"] == "").to_numpy()
    pareto = np.zeros(len(frame), dtype=bool)
    rank = np.zeros(len(frame), dtype=np.int32)          # 0: no rank
    models = frame["model"].astype(str).to_numpy()
    for model in pd.unique(models):
        rows = np.flatnonzero((models == model) & meets)
        if not len(rows):
            continue
        values = frame[list(decision.minimise)].to_numpy(dtype=float)[rows]
        pareto[rows] = pareto_front(values)
        keys = [frame["design_id"].to_numpy()[rows]] + [values[:, j] for j in
                                                          range(values.shape[1] - 1, -1, -1)]
        order = np.lexsort(keys)
        rank[rows[order]] = np.arange(1, len(rows) + 1)
    frame["meets_requirements"] = meets
    frame["pareto"] = pareto
    ranked = pd.array(rank, dtype="Int32")
    ranked[rank == 0] = pd.NA
    frame["rank"] = ranked
    return frame
