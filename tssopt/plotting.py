"""Matplotlib figures of trajectories, in the manner of the paper's Figs. 2-5."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import matplotlib

if "ipykernel" not in sys.modules and "matplotlib.pyplot" not in sys.modules:
    # Files, not windows: the command line and a sweep's workers draw off screen. A
    # notebook keeps its own (inline) backend, so that its figures show.
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = [
    "plot_attitude",
    "plot_paper_figure",
    "plot_profiles",
    "plot_tethers",
    "plot_trajectory",
]


_STYLES = ("-", "--", ":", "-.")
"""One line style per run (the optimum solid, the sine law dashed, a third run dotted)."""


def _labelled(trajectories: Sequence[Trajectory], labels: Sequence[str] | None):
    if labels is None:
        labels = [""] * len(trajectories)
    return list(zip(trajectories, labels, strict=True))


def _line(k: int, index: int) -> dict:
    """Run k's style and body (satellite or tether) index's colour: a body keeps its
    colour across the runs, a run its style across the bodies. The first bodies are drawn
    wider, underneath, so that equal satellites' curves show as a halo, not one line."""
    return {"color": f"C{index % 10}", "ls": _STYLES[k % len(_STYLES)], "lw": _width(index)}


def _width(index: int) -> float:
    return max(0.8, 2.0 - 0.6 * index)


def _legend(figure, labels: Sequence[str], bodies: Sequence[str]) -> None:
    """One legend outside the axes: a colour per body, a line style per run."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=f"C{i % 10}", lw=_width(i)) for i in range(len(bodies))]
    names = list(bodies)
    named_runs = [(k, label) for k, label in enumerate(labels) if label]
    if len(named_runs) > 1:
        styles = [_STYLES[k % len(_STYLES)] for k, _ in named_runs]
        handles += [Line2D([], [], color="0.3", ls=style) for style in styles]
        names += [label for _, label in named_runs]
    figure.legend(handles, names, loc="outside right upper", fontsize=8, frameon=False)


def plot_attitude(
    trajectories: Sequence[Trajectory], labels: Sequence[str] | None = None, title: str = ""
):
    """χ_i, φ_i, γ_i of every satellite and η_j of every tether [deg] against orbits.

    Each satellite (and tether) has one colour in every run; each run one line style
    (``labels`` in order: solid, dashed, dotted), named in a legend outside the axes.
    """
    figure, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True, layout="constrained")
    runs = _labelled(trajectories, labels)
    for k, (trajectory, _) in enumerate(runs):
        columns = trajectory.columns()
        layout = trajectory.layout
        for axis, name in zip(axes[:3], ("chi", "phi", "gamma"), strict=True):
            for i in range(1, layout.n_bodies + 1):
                degrees = np.degrees(columns[f"{name}_{i}"])
                axis.plot(trajectory.orbits, degrees, **_line(k, i - 1))
        for j in range(1, layout.n_tethers + 1):
            degrees = np.degrees(columns[f"eta_{j}"])
            axes[3].plot(trajectory.orbits, degrees, **_line(k, j - 1))
    names = ("χ (pitch to the tether) [deg]", "φ (roll) [deg]", "γ (yaw) [deg]")
    for axis, name in zip(axes, (*names, "η (tether out of plane) [deg]"), strict=True):
        axis.set_ylabel(name, fontsize=8)
        axis.grid(True, lw=0.3)
    axes[-1].set_xlabel("orbits (θ / 2π)")
    n_bodies = max(t.layout.n_bodies for t in trajectories)
    bodies = [f"satellite {i} (η: tether {i})" for i in range(1, n_bodies)]
    bodies.append(f"satellite {n_bodies}")
    _legend(figure, [label for _, label in runs], bodies)
    if title:
        figure.suptitle(title)
    return figure


def plot_tethers(
    trajectories: Sequence[Trajectory], labels: Sequence[str] | None = None, title: str = ""
):
    """l0_j, Δl_j = l_j - l_j0 - 2r̂ (the paper's Δl), β_j' and strain ε_j against orbits.

    Lengths in L_ref (the problem's nondimensional unit); each tether one colour, each run
    one line style, as :func:`plot_attitude`.
    """
    figure, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True, layout="constrained")
    runs = _labelled(trajectories, labels)
    for k, (trajectory, _) in enumerate(runs):
        columns = trajectory.columns()
        offsets = trajectory.system.offset_lengths
        for j in range(1, trajectory.layout.n_tethers + 1):
            stretch = columns[f"l_{j}"] - columns[f"l0_{j}"] - offsets[j - 1]
            style = _line(k, j - 1)
            axes[0].plot(trajectory.orbits, columns[f"l0_{j}"], **style)
            axes[1].plot(trajectory.orbits, stretch, **style)
            axes[2].plot(trajectory.orbits, columns[f"dbeta_{j}"], **style)
            axes[3].plot(trajectory.orbits, columns[f"strain_{j}"], **style)
    names = (
        "l0 (unstretched) [L_ref]",
        "Δl = l − l0 − 2r̂ [L_ref]",
        "β' (spin) [rad/rad]",
        "strain ε [–]",
    )
    for axis, name in zip(axes, names, strict=True):
        axis.set_ylabel(name, fontsize=8)
        axis.grid(True, lw=0.3)
    axes[3].axhline(0.0, color="k", lw=0.5)
    axes[-1].set_xlabel("orbits (θ / 2π)")
    n_tethers = max(t.layout.n_tethers for t in trajectories)
    _legend(figure, [label for _, label in runs], [f"tether {j}" for j in range(1, n_tethers + 1)])
    if title:
        figure.suptitle(title)
    return figure


def plot_trajectory(trajectory: Trajectory, directory: str | Path, title: str = "") -> list[Path]:
    """Write ``attitude.png`` and ``tethers.png`` of one trajectory; return their paths."""
    directory = Path(directory)
    paths = []
    for name, make in (("attitude.png", plot_attitude), ("tethers.png", plot_tethers)):
        figure = make([trajectory], title=title)
        path = directory / name
        figure.savefig(path, dpi=120)
        plt.close(figure)
        paths.append(path)
    return paths


_PAPER_PANELS = (
    ("chi_1", "χ1 [deg]", True),
    ("phi_1", "φ1 [deg]", True),
    ("gamma_1", "γ1 [deg]", True),
    ("eta_1", "η1 [deg]", True),
    ("stretch_1", "Δl1 [L_ref]", False),
    ("dbeta_1", "β1' [rad/rad]", False),
    ("strain_1", "ε1 [–]", False),
)


def plot_paper_figure(trajectories: Sequence[Trajectory], labels: Sequence[str], title: str = ""):
    """Satellite 1 and tether 1 in the manner of the paper's Figs. 2-5, one column per run.

    Rows: χ1, φ1, γ1, η1 [deg], Δl1 = l1 - l10 - 2r̂, β1' and the strain ε1, against
    orbits.
    """
    columns_count = len(trajectories)
    figure, axes = plt.subplots(
        len(_PAPER_PANELS),
        columns_count,
        figsize=(4.2 * columns_count, 11),
        sharex="col",
        squeeze=False,
        constrained_layout=True,
    )
    for column, (trajectory, label) in enumerate(zip(trajectories, labels, strict=True)):
        data = trajectory.columns()
        data["stretch_1"] = data["l_1"] - data["l0_1"] - trajectory.system.offset_lengths[0]
        for row, (name, axis_label, degrees) in enumerate(_PAPER_PANELS):
            axis = axes[row, column]
            values = np.degrees(data[name]) if degrees else data[name]
            axis.plot(trajectory.orbits, values, lw=0.7)
            axis.grid(True, lw=0.3)
            if column == 0:
                axis.set_ylabel(axis_label)
        axes[0, column].set_title(label, fontsize=9)
        axes[-1, column].set_xlabel("orbits")
    if title:
        figure.suptitle(title)
    return figure


def plot_profiles(report, title: str = ""):
    """l0, l0' and l0" of the optimal profile (solid) against the sine law (dashed), one
    colour per tether, in L_ref and per radian of θ."""
    figure, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True, layout="constrained")
    result = report.result
    theta = np.linspace(result.theta[0], result.theta[-1], 2000)
    orbits = theta / TWO_PI
    laws = list(zip(result.profile_laws(), report.manoeuvre.sine_laws(), strict=True))
    for j, (law, sine) in enumerate(laws):
        for k, profile in enumerate((law, sine)):
            for axis, values in zip(axes, profile.derivatives(theta)[:3], strict=True):
                axis.plot(orbits, values, **_line(k, j))
    names = ("l0 [L_ref]", "l0' [L_ref/rad]", 'l0" [L_ref/rad²]')
    for axis, name in zip(axes, names, strict=True):
        axis.set_ylabel(name, fontsize=8)
        axis.grid(True, lw=0.3)
    axes[-1].set_xlabel("orbits (θ / 2π)")
    _legend(figure, ["optimal", "sine law"], [f"tether {j}" for j in range(1, len(laws) + 1)])
    if title:
        figure.suptitle(title)
    return figure
