"""Published claims beside the computed values: the comparison and its note, from the numbers.

A study may declare a reference (``reference:`` with ``source``, ``trajectory`` and
``claims``). Along that trajectory the report computes the same quantities from the stored
catenary and straight-line rows, says for each claim whether the computed value agrees with it
within :data:`TOLERANCE` (relative to the claim) or by how much it differs, and gives the
physical explanation only where the numbers call for one (docs/physics.md §7):

- a claimed ω (Eq. 11) above what T_B − T_A = w h allows;
- a claimed tension ratio or ε (Eq. 10) far from the computed one, while the computed one is
  what "each cable hangs about half its own weight on the platform" predicts.

No I/O and no plotting here: arrays in, numbers and HTML out.
"""

from __future__ import annotations

import html
from dataclasses import dataclass

import numpy as np

__all__ = ["CLAIM_DESCRIPTIONS", "TOLERANCE", "ClaimComparison", "compare_claims",
           "computed_values", "half_weight_ratio", "note_html", "omega_bound"]

# A claim agrees with the computed value when they are within this fraction of the claim.
TOLERANCE = 0.05

CLAIM_DESCRIPTIONS = {
    "tension_ratio": "catenary / straight platform-end tension, mean over samples and cables",
    "epsilon_max_percent": "largest ε, Eq. (10): catenary vs straight platform-end tension [%]",
    "epsilon_mean_percent": "mean ε, Eq. (10) [%]",
    "omega_max_percent": "largest ω, Eq. (11): exit end vs platform end, catenary [%]",
}

_RATIO_CLAIMS = ("tension_ratio", "epsilon_mean_percent", "epsilon_max_percent")


@dataclass(frozen=True)
class ClaimComparison:
    """One claim beside its computed value.

    Attributes
    ----------
    quantity : str
        The claim's key (see :data:`CLAIM_DESCRIPTIONS`).
    claimed, computed : float
        The published and the computed value (NaN when nothing feasible was computed).
    relative : float
        ``(computed - claimed) / |claimed|`` [-] (NaN when either is missing).
    agrees : bool or None
        ``|relative| <= tolerance``; None when the computed value is missing.
    """

    quantity: str
    claimed: float
    computed: float
    relative: float
    agrees: bool | None

    @property
    def verdict(self) -> str:
        """The comparison in words, with the relative difference."""
        if self.agrees is None:
            return "not computed: no feasible sample on the trajectory"
        if self.agrees:
            return f"agrees ({100 * self.relative:+.1f} %)"
        side = "above" if self.relative > 0 else "below"
        return f"differs: computed {100 * abs(self.relative):.0f} % {side} the claim"


def _finite_pairs(*arrays):
    """Mask of the entries where every array is finite (so reductions see no NaN)."""
    mask = np.ones(np.shape(arrays[0]), dtype=bool)
    for a in arrays:
        mask &= np.isfinite(a)
    return mask


def computed_values(catenary_platform, straight_platform, catenary_exit) -> dict[str, float]:
    """Compute the claims' quantities along a trajectory, over the samples both models solved.

    Parameters
    ----------
    catenary_platform, straight_platform : array_like (samples, m)
        Platform-end tensions of the catenary and of the straight model [N]; NaN where a
        sample is not ok.
    catenary_exit : array_like (samples, m)
        Exit-end tensions of the catenary [N].

    Returns
    -------
    dict
        ``tension_ratio`` [-], ``epsilon_max_percent``, ``epsilon_mean_percent``,
        ``omega_max_percent`` [%]; NaN where no sample has both models' answers.

    Notes
    -----
    ε = 100 (T_cat − T_str) / T_str (Eq. 10 in [1]_) and ω = 100 (T_B − T_A) / T_A of the
    catenary (Eq. 11 in [1]_), both per cable and sample.

    References
    ----------
    .. [1] P. Liu, Y. Qiu, "Cable tension distributions of a cable-driven parallel robot with
       non-negligible cable mass".
    """
    c = np.asarray(catenary_platform, float)
    s = np.asarray(straight_platform, float)
    e = np.asarray(catenary_exit, float)
    out = dict.fromkeys(CLAIM_DESCRIPTIONS, np.nan)
    both = _finite_pairs(c, s) & (s > 0)
    if np.any(both):
        ratio = c[both] / s[both]
        eps = 100.0 * (ratio - 1.0)
        out["tension_ratio"] = float(np.mean(ratio))
        out["epsilon_max_percent"] = float(np.max(eps))
        out["epsilon_mean_percent"] = float(np.mean(eps))
    ends = _finite_pairs(c, e) & (c > 0)
    if np.any(ends):
        out["omega_max_percent"] = float(np.max(100.0 * (e[ends] - c[ends]) / c[ends]))
    return out


def omega_bound(weight_per_length, rise, catenary_platform) -> dict[str, float]:
    """Largest ω that T_B − T_A = w h allows along a trajectory (docs/physics.md §6-§7).

    Parameters
    ----------
    weight_per_length : float
        The heaviest cable's w [N/m].
    rise : float
        The largest rise of an exit above an attachment on the trajectory [m].
    catenary_platform : array_like (samples, m)
        Platform-end tensions of the catenary [N]; NaN where not ok.

    Returns
    -------
    dict
        ``wh`` [N], ``min_platform_tension`` [N] and ``bound_percent`` [%] (NaN when no
        sample is ok).
    """
    c = np.asarray(catenary_platform, float)
    finite = c[np.isfinite(c)]
    wh = float(weight_per_length * max(rise, 0.0))
    low = float(np.min(finite)) if finite.size else np.nan
    return {"wh": wh, "weight_per_length": float(weight_per_length), "rise": float(rise),
            "min_platform_tension": low,
            "bound_percent": 100.0 * wh / low if finite.size else np.nan}


def half_weight_ratio(weight_per_length, lengths, platform_weight) -> float:
    """Estimate the tension ratio from half the cables' weight: 1 + Σ w L / (2 m g) [-].

    Parameters
    ----------
    weight_per_length : array_like (m,)
        w of each cable [N/m].
    lengths : array_like (samples, m)
        Unstretched catenary lengths [m]; NaN where not ok.
    platform_weight : float
        m g [N].

    Returns
    -------
    float
        The mean over the samples where every cable has a length (NaN when none has).
    """
    L = np.asarray(lengths, float)
    rows = np.all(np.isfinite(L), axis=1)
    if not np.any(rows):
        return np.nan
    cables = np.sum(np.asarray(weight_per_length, float) * L[rows], axis=1)
    return float(1.0 + np.mean(cables) / (2.0 * platform_weight))


def compare_claims(claims, computed, tolerance: float = TOLERANCE) -> list[ClaimComparison]:
    """Compare each claim with its computed value.

    Parameters
    ----------
    claims : iterable of (str, float)
        The published values, by quantity.
    computed : dict
        The computed values (:func:`computed_values`).
    tolerance : float
        Largest relative difference, as a fraction of the claim, that still agrees [-].

    Returns
    -------
    list of ClaimComparison
    """
    rows = []
    for quantity, claimed in claims:
        claimed = float(claimed)
        value = float(computed.get(quantity, np.nan))
        if not np.isfinite(value):
            rows.append(ClaimComparison(quantity, claimed, value, np.nan, None))
            continue
        scale = abs(claimed)
        relative = (value - claimed) / scale if scale > 0 else (0.0 if value == 0 else np.inf)
        rows.append(ClaimComparison(quantity, claimed, value, float(relative),
                                    bool(abs(relative) <= tolerance)))
    return rows


def _fmt(v):
    return f"{v:.3g}" if abs(v) < 10 else f"{v:.0f}"


def note_html(comparisons, omega, ratio_estimate, tolerance: float = TOLERANCE) -> str:
    """Write the note under the comparison table from the numbers.

    Parameters
    ----------
    comparisons : list of ClaimComparison
    omega : dict
        :func:`omega_bound` of the trajectory.
    ratio_estimate : float
        :func:`half_weight_ratio` of the trajectory [-].
    tolerance : float
        The tolerance the comparisons used [-].

    Returns
    -------
    str
        One HTML paragraph.
    """
    tol = f"{100 * tolerance:g} %"
    done = [c for c in comparisons if c.agrees is not None]
    off = [c for c in done if not c.agrees]
    missing = [c for c in comparisons if c.agrees is None]
    parts = []
    if not comparisons:
        return "<p class='note'>The reference declares no claims.</p>"
    if done and not off:
        parts.append(f"Every computed claim agrees with the published value within {tol} "
                     "of it.")
    elif off:
        names = ", ".join(f"<code>{html.escape(c.quantity)}</code>" for c in off)
        agree = len(done) - len(off)
        parts.append(f"{len(off)} of {len(comparisons)} claims differ from the computed values "
                     f"by more than {tol} of the claim ({names})"
                     + (f"; {agree} agree within it." if agree else "."))
    if missing:
        parts.append(f"{len(missing)} could not be computed: the trajectory has no feasible "
                     "sample in both models.")
    by_name = {c.quantity: c for c in off}
    om = by_name.get("omega_max_percent")
    if om is not None and np.isfinite(omega["bound_percent"]) \
            and om.claimed > omega["bound_percent"] * (1 + tolerance):
        parts.append(
            "Along a catenary the tension grows linearly with height, T_B − T_A = w h "
            "(docs/physics.md §6), so the exit end can exceed the platform end by at most "
            f"w h ≤ {omega['weight_per_length']:.2f} N/m × {omega['rise']:.1f} m = "
            f"{omega['wh']:.0f} N, while the platform-end tensions here are at least "
            f"{omega['min_platform_tension']:.0f} N: ω cannot exceed "
            f"{omega['bound_percent']:.1f} %, and the claimed {_fmt(om.claimed)} % cannot "
            "follow from the stated parameters.")
    ratio_off = [by_name[k] for k in _RATIO_CLAIMS if k in by_name]
    computed_ratio = {c.quantity: c.computed for c in comparisons}.get("tension_ratio")
    if computed_ratio is None:
        eps = {c.quantity: c.computed for c in comparisons}.get("epsilon_mean_percent")
        computed_ratio = 1 + eps / 100 if eps is not None else None
    explained = (computed_ratio is not None and np.isfinite(ratio_estimate)
                 and np.isfinite(computed_ratio) and ratio_estimate > 1
                 and abs(computed_ratio - ratio_estimate) <= tolerance * ratio_estimate)
    if ratio_off and explained:
        first = ratio_off[0]
        claimed_ratio = first.claimed if first.quantity == "tension_ratio" \
            else 1 + first.claimed / 100
        heavier = (claimed_ratio - 1) / (ratio_estimate - 1)
        what = ("ratio" if first.quantity == "tension_ratio"
                else f"ε of {_fmt(first.claimed)} %")
        parts.append(
            "The sag raises the tensions because each cable hangs about half its own weight on "
            "the platform, which predicts a tension ratio near 1 + Σ w L / (2 m g) = "
            f"{ratio_estimate:.2f} on this path (ε ≈ {100 * (ratio_estimate - 1):.0f} %), "
            f"as computed ({computed_ratio:.2f}); by that estimate the claimed {what}"
            + (f" of {_fmt(first.claimed)}" if first.quantity == "tension_ratio" else "")
            + f" would need cables about {heavier:.1f} times as heavy as stated "
            "(docs/physics.md §7).")
    return "<p class='note'>" + " ".join(parts) + "</p>"
