"""Global sensitivity of a sampled design space's outcomes to its parameters (SALib).

For every model and outcome (a designs.parquet column, :data:`OUTCOMES`), one row per
parameter of ``DIR/sensitivity.csv``:

- on any sample (``sobol``, ``lhs``, ``random``), SALib's moment-independent ``delta``
  estimator on the designs as sampled: ``S1`` (first-order Sobol' index) with ``S1_conf``,
  and Borgonovo's ``delta`` with ``delta_conf`` (SALib's ``delta_raw``: bootstrapped on the
  sample as drawn);
- on Saltelli's sample, Sobol' indices from SALib's ``sobol`` analysis: ``S1``, ``S1_conf``,
  ``ST`` (total) and ``ST_conf``.

On a sample other than Saltelli's, each outcome also gets a row for :data:`DUMMY`, a
parameter drawn at random (seeded) on which no outcome depends, analysed apart: its indices
are what the estimators give for no effect at this sample size (delta's floor is well above
0: 0.03-0.09 at 1,024 designs, from one random draw to another), so that a parameter whose
index is not clearly above it is not shown to matter.

``*_conf`` are half-widths of 95 % bootstrap intervals. An outcome is skipped, with its
reason in ``note`` and blank indices, when some design has no value of it (a design with no
ok pose has no worst tension; one that was not sized has no motor torque) or when it does
not vary over the designs: the estimators need a value per design and a spread. The
indices and their estimators: docs/physics.md §11.
"""

from __future__ import annotations

import contextlib
import io
import os
import warnings

import numpy as np
import pandas as pd

from ..storage.layout import temporary_path

__all__ = ["DUMMY", "OUTCOMES", "dummy_indices", "estimate_indices", "sensitivity_table",
           "write_sensitivity"]

#: outcome column of designs.parquet -> what it is (unit)
OUTCOMES = {
    "worst_tension": "worst-case tension [N]",
    "feasible_fraction": "feasible fraction of the workspace [-]",
    "sizing_motor_torque": "peak motor torque [N m]",
    "sizing_power": "peak motor power [W]",
}
CONFIDENCE = 0.95
RESAMPLES = 100
#: the name of the random parameter whose indices show the estimators' floor
DUMMY = "dummy (no effect)"


def _quiet(analyse, *args, **kwargs):
    """Call a SALib analysis with its printed notes and warnings silenced.

    SALib seeds numpy's global generator (``np.random.seed``); its state is restored, so a
    caller's own random stream is left alone.
    """
    state = np.random.get_state()
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            warnings.simplefilter("ignore")
            return analyse(*args, **kwargs)
    finally:
        np.random.set_state(state)


def estimate_indices(space, x, y, seed) -> dict:
    """Return the sensitivity indices of one outcome ``y`` (designs,) to every parameter.

    ``x``: the designs (designs, parameters) of ``space``, in its sample's order (Saltelli's
    analysis reads ``y`` alone, in that order); ``seed`` seeds the bootstrap (SALib 1.6 seeds
    only with a non-zero seed, so ``seed + 1`` is passed: seed 0 is reproducible too). An
    index SALib cannot estimate on this sample (its kernel density estimate fails on a
    resample whose values all agree, e.g. an outcome equal for most designs) is NaN, and
    SALib's reason, per parameter, is under the key ``failed``.
    """
    problem = space.problem
    d = len(space.keys)
    salib_seed = int(seed) + 1
    if space.sampling == "saltelli":
        from SALib.analyze import sobol

        calls = (("sobol", sobol.analyze, (problem, y),
                  {"calc_second_order": True},
                  (("S1", "S1"), ("S1_conf", "S1_conf"), ("ST", "ST"), ("ST_conf", "ST_conf"))),)
    else:
        from SALib.analyze import delta

        calls = (("S1", delta.analyze, (problem, x, y), {"method": "sobol"},
                  (("S1", "S1"), ("S1_conf", "S1_conf"))),
                 ("delta", delta.analyze, (problem, x, y), {"method": "delta"},
                  (("delta", "delta_raw"), ("delta_conf", "delta_raw_conf"))))
    out = {}
    failed = [[] for _ in range(d)]          # per parameter: why an index of it is blank
    for label, analyse, args, kwargs, names in calls:
        try:
            r = _quiet(analyse, *args, num_resamples=RESAMPLES, conf_level=CONFIDENCE,
                       seed=salib_seed, **kwargs)
            out.update({ours: np.asarray(r[theirs], float) for ours, theirs in names})
            notes = list(r.get("notes", [""] * d))
            for j in range(d):
                if not all(np.isfinite(out[ours][j]) for ours, _ in names):
                    # SALib's note of this parameter, without its "step" variant's (the
                    # explorer does not use it: every parameter is positive)
                    why = [n.strip() for n in str(notes[j] if j < len(notes) else "")
                           .split(";") if n.strip() and not n.strip().startswith("Step")]
                    failed[j].append(f"{label}: " + (why[0][:160] if why else
                                                     "SALib gave no estimate"))
        except Exception as exc:          # SALib's estimators raise several kinds
            out.update({ours: np.full(d, np.nan) for ours, _ in names})
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            for j in range(d):
                failed[j].append(f"{label}: SALib could not estimate it ({first[:160]})")
    if any(failed):
        out["failed"] = ["; ".join(f) for f in failed]
    return out


def dummy_indices(space, x, y, seed) -> dict:
    """Return the indices of a parameter on which ``y`` does not depend (one value each).

    A uniform column on [0, 1], drawn with ``seed``, beside the designs ``x``; analysed in a
    call of its own, so that the real parameters' indices are those of
    :func:`estimate_indices` alone. Not for Saltelli's sample (its analysis needs the dummy
    inside the sample's design).
    """
    from types import SimpleNamespace

    u = np.random.default_rng(seed).random(len(y))
    problem = {"num_vars": 1, "names": [DUMMY], "bounds": [[0.0, 1.0]]}
    ghost = SimpleNamespace(problem=problem, keys=[DUMMY], sampling=space.sampling)
    values = estimate_indices(ghost, u[:, None], y, seed)
    return {k: v[0] for k, v in values.items()}


def _mode(y):
    """Return the most frequent value of ``y`` and how many designs have it."""
    values, counts = np.unique(y, return_counts=True)
    k = int(np.argmax(counts))
    return float(values[k]), int(counts[k])


def sensitivity_table(study, designs: pd.DataFrame) -> pd.DataFrame:
    """Return the sensitivity rows of a sampled study from its designs table (see the module)."""
    space = study.design_space
    index_columns = (["S1", "S1_conf", "ST", "ST_conf"] if space.sampling == "saltelli"
                     else ["S1", "S1_conf", "delta", "delta_conf"])
    rows = []
    models = designs["model"].astype(str)
    for model in study.models:
        frame = designs[models == model].sort_values("design_id")
        x = space.values[frame["design_id"].to_numpy()]
        for outcome in OUTCOMES:
            if outcome not in frame:
                continue
            y = frame[outcome].to_numpy(dtype=float)
            if outcome.startswith("sizing_") and "sizing_cable" in frame:
                # a design no catalogue rope holds is sized with its own rope, as solved:
                # not a design that would be built
                y = np.where(frame["sizing_cable"].notna().to_numpy(), y, np.nan)
            missing = int(np.sum(~np.isfinite(y)))
            note, values = "", None
            if missing:
                why = ("a design that no catalogue rope holds has no sized figures"
                       if outcome.startswith("sizing_")
                       else "a design with no ok pose has none")
                note = f"skipped: {missing} of {len(y)} designs have no {outcome} ({why})"
            elif np.ptp(y) <= 1e-12 * max(1.0, float(np.max(np.abs(y)))):
                note = f"skipped: {outcome} is {y[0]:g} for every design"
            else:
                values = estimate_indices(space, x, y, space.seed)
                common, count = _mode(y)
                if count > 0.9 * len(y):
                    note = (f"{count} of {len(y)} designs have {outcome} = {common:g}: the "
                            "indices rest on the few others")
            for j, parameter in enumerate(space.keys):
                row = {"outcome": outcome, "parameter": parameter, "model": model}
                for c in index_columns:
                    row[c] = float(values[c][j]) if values is not None else np.nan
                own = (values or {}).get("failed", [""] * len(space.keys))[j]
                row["note"] = "; ".join(n for n in (note, own) if n)
                rows.append(row)
            if space.sampling != "saltelli":
                ghost = (dummy_indices(space, x, y, space.seed) if values is not None
                         else None)
                row = {"outcome": outcome, "parameter": DUMMY, "model": model}
                for c in index_columns:
                    row[c] = float(ghost[c]) if ghost is not None else np.nan
                row["note"] = "; ".join(n for n in (
                    note, (ghost or {}).get("failed", ""),
                    "a random parameter no outcome depends on: the estimators' floor at "
                    "this sample size") if n)
                rows.append(row)
    return pd.DataFrame(rows, columns=["outcome", "parameter", "model", *index_columns,
                                       "note"])


def write_sensitivity(study, designs: pd.DataFrame, path) -> pd.DataFrame:
    """Compute the study's sensitivity rows and write them to ``path`` (CSV, atomically)."""
    table = sensitivity_table(study, designs)
    tmp = temporary_path(path)
    table.to_csv(tmp, index=False)
    os.replace(tmp, path)
    return table
