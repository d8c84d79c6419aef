"""Matplotlib figures of trajectories, in the manner of the paper's Figs. 2-5."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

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


def _labelled(trajectories: Sequence[Trajectory], labels: Sequence[str] | None):
    if labels is None:
        labels = [""] * len(trajectories)
    return list(zip(trajectories, labels, strict=True))


def plot_attitude(
    trajectories: Sequence[Trajectory], labels: Sequence[str] | None = None, title: str = ""
):
    """χ_i, φ_i, γ_i of every satellite and η_j of every tether [deg] against orbits."""
    figure, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True, constrained_layout=True)
    for trajectory, label in _labelled(trajectories, labels):
        columns = trajectory.columns()
        layout = trajectory.layout
        for axis, name in zip(axes[:3], ("chi", "phi", "gamma"), strict=True):
            for i in range(1, layout.n_bodies + 1):
                tag = f"{label} sat {i}".strip()
                axis.plot(trajectory.orbits, np.degrees(columns[f"{name}_{i}"]), lw=0.8, label=tag)
        for j in range(1, layout.n_tethers + 1):
            tag = f"{label} tether {j}".strip()
            axes[3].plot(trajectory.orbits, np.degrees(columns[f"eta_{j}"]), lw=0.8, label=tag)
    for axis, name in zip(axes, ("χ [deg]", "φ [deg]", "γ [deg]", "η [deg]"), strict=True):
        axis.set_ylabel(name)
        axis.grid(True, lw=0.3)
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[3].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1].set_xlabel("orbits")
    if title:
        figure.suptitle(title)
    return figure


def plot_tethers(
    trajectories: Sequence[Trajectory], labels: Sequence[str] | None = None, title: str = ""
):
    """Δl_j = l_j - l_j0 - 2r̂ (the paper's Δl), β_j' and strain ε_j against orbits."""
    figure, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True, constrained_layout=True)
    for trajectory, label in _labelled(trajectories, labels):
        columns = trajectory.columns()
        offsets = trajectory.system.offset_lengths
        for j in range(1, trajectory.layout.n_tethers + 1):
            tag = f"{label} tether {j}".strip()
            stretch = columns[f"l_{j}"] - columns[f"l0_{j}"] - offsets[j - 1]
            axes[0].plot(trajectory.orbits, columns[f"l0_{j}"], lw=0.8, label=tag)
            axes[1].plot(trajectory.orbits, stretch, lw=0.8, label=tag)
            axes[2].plot(trajectory.orbits, columns[f"dbeta_{j}"], lw=0.8, label=tag)
            axes[3].plot(trajectory.orbits, columns[f"strain_{j}"], lw=0.8, label=tag)
    names = ("l0", "Δl = l - l0 - 2r̂", "β'", "strain ε")
    for axis, name in zip(axes, names, strict=True):
        axis.set_ylabel(name)
        axis.grid(True, lw=0.3)
    axes[3].axhline(0.0, color="k", lw=0.5)
    axes[0].legend(fontsize=7, ncol=3, loc="best")
    axes[-1].set_xlabel("orbits")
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
    ("stretch_1", "Δl1", False),
    ("dbeta_1", "β1'", False),
    ("strain_1", "ε1", False),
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
    """l0, l0' and l0" of the optimal profile against the sine law, per tether."""
    figure, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    result = report.result
    theta = np.linspace(result.theta[0], result.theta[-1], 2000)
    orbits = theta / TWO_PI
    for j, (law, sine) in enumerate(
        zip(result.profile_laws(), report.manoeuvre.sine_laws(), strict=True), start=1
    ):
        optimal = law.derivatives(theta)[:3]
        baseline = sine.derivatives(theta)[:3]
        for axis, a, b in zip(axes, optimal, baseline, strict=True):
            axis.plot(orbits, a, lw=0.9, label=f"optimal, tether {j}")
            axis.plot(orbits, b, lw=0.9, ls="--", label=f"sine law, tether {j}")
    for axis, name in zip(axes, ("l0", "l0'", 'l0"'), strict=True):
        axis.set_ylabel(name)
        axis.grid(True, lw=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("orbits")
    if title:
        figure.suptitle(title)
    return figure
