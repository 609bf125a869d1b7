"""Figures for the report: data in, matplotlib Figure out (no I/O, no solving).

The figures are :class:`matplotlib.figure.Figure` objects built directly, without pyplot:
importing this module neither selects nor switches matplotlib's backend, and no figure is
registered with pyplot's global figure manager (so none needs closing). :func:`save` renders
PNG files with the Agg renderer whatever backend the caller's session uses.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.figure import Figure

CABLE_COLOURS = matplotlib.colormaps["tab10"].colors


def _cable_colour(i):
    return CABLE_COLOURS[i % len(CABLE_COLOURS)]


def trajectory_tensions(t, catenary, straight, title):
    """Draw the paper's Fig. 3 for our numbers.

    Platform-end tensions of both models along the path, and epsilon (Eq. 10) per cable.
    ``catenary``/``straight``: (samples, m) [N].
    """
    fig = Figure(figsize=(8, 6.4))
    ax, ax_eps = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    m = catenary.shape[1]
    for i in range(m):
        ax.plot(t, catenary[:, i], color=_cable_colour(i), lw=1.8, label=f"cable {i + 1}")
        if straight is not None:
            ax.plot(t, straight[:, i], color=_cable_colour(i), lw=1.2, ls="--")
    ax.set_ylabel("platform-end tension T_A [N]")
    ax.set_title(title + ("\nsolid: catenary, dashed: straight massless" if straight is not None
                          else ""), fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=min(m, 4))
    if straight is not None:
        eps = 100 * (catenary - straight) / straight
        for i in range(m):
            ax_eps.plot(t, eps[:, i], color=_cable_colour(i), lw=1.5)
        ax_eps.set_ylabel("epsilon, Eq. (10) [%]")
    else:
        ax_eps.text(0.5, 0.5, "epsilon needs both models", ha="center", va="center",
                    transform=ax_eps.transAxes)
    ax_eps.set_xlabel("time along the path t [s]")
    ax_eps.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def trajectory_exit_tensions(t, platform, exit_, title):
    """Draw the paper's Fig. 4 for our numbers.

    Tension at the exit and at the platform end of the catenary, and omega (Eq. 11) per
    cable. Arrays (samples, m) [N].
    """
    fig = Figure(figsize=(8, 6.4))
    ax, ax_om = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    m = platform.shape[1]
    for i in range(m):
        ax.plot(t, exit_[:, i], color=_cable_colour(i), lw=1.8, label=f"cable {i + 1}, exit")
        ax.plot(t, platform[:, i], color=_cable_colour(i), lw=1.2, ls=":")
    ax.set_ylabel("tension [N]")
    ax.set_title(title + "\nsolid: at the exit (winch side), dotted: at the platform",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=min(m, 4))
    omega = 100 * (exit_ - platform) / platform
    for i in range(m):
        ax_om.plot(t, omega[:, i], color=_cable_colour(i), lw=1.5)
    ax_om.set_ylabel("omega, Eq. (11) [%]")
    ax_om.set_xlabel("time along the path t [s]")
    ax_om.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def workspace_maps(x, y, z, values, slices, label, title, cmap="viridis", categorical=None):
    """Map ``values`` over (x, y) on a few z slices [m]; NaN shown blank.

    ``categorical``: list of (code, name, colour) to draw a status map instead.
    """
    n = len(slices)
    fig = Figure(figsize=(4.2 * n, 4.0))
    axes = fig.subplots(1, n, squeeze=False)
    finite = values[np.isfinite(values)] if categorical is None else values
    vmin = np.min(finite) if finite.size else 0.0
    vmax = np.max(finite) if finite.size else 1.0
    mappable = None
    for ax, zs in zip(axes[0], slices):
        sel = np.isclose(z, zs)
        if categorical is None:
            mappable = ax.scatter(x[sel], y[sel], c=values[sel], s=12, marker="s", cmap=cmap,
                                  vmin=vmin, vmax=vmax)
        else:
            for code, name, colour in categorical:
                pick = sel & (values == code)
                if np.any(pick):
                    ax.scatter(x[pick], y[pick], s=12, marker="s", color=colour, label=name)
        ax.set_title(f"z = {zs:.2f} m", fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal", adjustable="box")
    axes[0][0].set_ylabel("y [m]")
    if categorical is None and mappable is not None:
        fig.colorbar(mappable, ax=axes[0].tolist(), label=label, shrink=0.85)
    else:
        handles, labels = [], []
        for ax in axes[0]:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                if lab not in labels:
                    handles.append(h)
                    labels.append(lab)
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 5), fontsize=8)
    fig.suptitle(title, fontsize=11)
    return fig


def sensitivity(values_by_key, title):
    """Worst-case tension against each grid parameter.

    ``values_by_key``: {key: {"unit": str, "models": {model: (x, worst)}}}: for each value of
    the key, the largest worst tension over the other keys [N].
    """
    keys = list(values_by_key)
    fig = Figure(figsize=(4.2 * len(keys), 3.6))
    axes = fig.subplots(1, len(keys), squeeze=False)
    for ax, key in zip(axes[0], keys):
        info = values_by_key[key]
        for model, (xs, ws) in info["models"].items():
            ax.plot(xs, ws, marker="o", lw=1.5, label=model,
                    ls="-" if model == "catenary" else "--")
        ax.set_xlabel(f"{key} [{info['unit']}]")
        ax.set_ylabel("worst-case tension [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def save(fig, path):
    """Save a figure as PNG without volatile metadata.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure of this module (not registered with pyplot: nothing to close).
    path : str or os.PathLike
        Where to write the PNG.
    """
    fig.savefig(path, format="png", dpi=100, metadata={"Software": None})


def winch_duty(segments, title):
    """Motor torque and power against time, one line per cable, trajectories end to end.

    ``segments``: list of ``(name, t, torque, power)``, one per trajectory: sample times
    (samples,) [s] from its start, the signed motor torque [N m] and power [W], each
    (samples, m) (docs/physics.md §8: positive reeling in; negative power is regenerated).
    The trajectories are drawn one after another on one time axis, a dotted line between.
    """
    fig = Figure(figsize=(9, 6.4))
    ax_t, ax_p = fig.subplots(2, 1, sharex=True)
    start = 0.0
    for k, (name, t, torque, power) in enumerate(segments):
        t = np.asarray(t, float)
        for i in range(torque.shape[1]):
            label = f"cable {i + 1}" if k == 0 else None
            ax_t.plot(start + t, torque[:, i], color=_cable_colour(i), lw=1.5, label=label)
            ax_p.plot(start + t, power[:, i], color=_cable_colour(i), lw=1.5)
        ax_t.text(start + 0.01 * (t[-1] - t[0]), 1.0, name, transform=ax_t.get_xaxis_transform(),
                  va="bottom", fontsize=8)
        if k:
            for ax in (ax_t, ax_p):
                ax.axvline(start, color="#888", ls=":", lw=1)
        start += float(t[-1] - t[0])
    for ax in (ax_t, ax_p):
        ax.axhline(0.0, color="#444", lw=0.8)
        ax.grid(alpha=0.3)
    ax_t.set_ylabel("motor torque τ_motor [N m]")
    ax_p.set_ylabel("motor power P [W]")
    ax_p.set_xlabel("time along the trajectories, end to end [s]")
    ax_t.legend(fontsize=8, ncol=min(segments[0][2].shape[1], 4) if segments else 1)
    fig.suptitle(title + "\npositive reeling in; P < 0: the motor generates (regenerated)",
                 fontsize=10)
    fig.tight_layout()
    return fig
