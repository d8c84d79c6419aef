"""What a tether with mass did in a run: its shape, its elements, and the massless model's
difference.

:func:`shape_columns` are the columns of ``tether_shape.csv`` (the bow of every tether's
middle from the straight line between its attachment points, every bead's offset from
it, in metres, and every element's strain); :func:`plot_tether_shape` draws snapshots of
the shapes; :func:`mass_effect` says, from the metrics of a run with mass and of the same
run without, how far the massless model is off (final spin, peak attitude, slack).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tssopt.plotting import plt  # the one place that picks the backend
from tssopt.trajectory import Trajectory

__all__ = ["mass_effect", "plot_tether_shape", "shape_columns", "tether_shape"]


def tether_shape(trajectory: Trajectory, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(along, in-plane, out-of-plane) of tether j's points from its attachment chord.

    Each (samples, points) in L_ref: the points are the model's ``tether_points`` (its
    beads, or its modal shape at even σ), the first and last its attachment points; along
    is the distance on the chord from the first, the offsets are across it (in the
    orbital plane, positive ahead of the spin; along the orbit normal).
    """
    points = trajectory.outputs["tether_points"]  # (samples, 3, all points), line frame
    first = sum(_points_per_tether(trajectory)[:j])
    count = _points_per_tether(trajectory)[j]
    points = points[:, :, first : first + count]
    starts, ends = points[:, :, 0], points[:, :, -1]
    chord = ends - starts
    along_unit = chord / np.linalg.norm(chord, axis=1, keepdims=True)
    ahead = np.cross(np.array([1.0, 0.0, 0.0]), along_unit)
    relative = points - starts[:, :, None]
    along = np.einsum("sk,skn->sn", along_unit, relative)
    across = relative - along[:, None, :] * along_unit[:, :, None]
    in_plane = np.einsum("sk,skn->sn", ahead, across)
    return along, in_plane, across[:, 0, :]


def _points_per_tether(trajectory: Trajectory) -> list[int]:
    from tssopt.tether import basis_of

    return [
        basis_of(*tether).shape_values.shape[0]
        for tether in trajectory.system.tether_discretisation
    ]


def shape_columns(trajectory: Trajectory, metres_per_unit: float) -> dict[str, np.ndarray]:
    """The columns of ``tether_shape.csv``: per tether j the middle's deflection
    (``bow_in_j_m``, ``bow_out_j_m``), the offset of every inner point k of its shape (a
    bead, or the modal shape at even σ: ``offset_in_j_k_m``, ``offset_out_j_k_m``) and the
    strain at every strain point e (an element, or a Gauss point: ``strain_j_e``)."""
    columns = {"theta": trajectory.theta, "orbits": trajectory.orbits}
    system = trajectory.system
    deflection = trajectory.outputs["deflection"]  # (samples, 2, tethers)
    strains = trajectory.outputs["element_strain"]
    for j, (first, last) in enumerate(system.element_slices):
        tag = j + 1
        columns[f"bow_in_{tag}_m"] = deflection[:, 0, j] * metres_per_unit
        columns[f"bow_out_{tag}_m"] = deflection[:, 1, j] * metres_per_unit
        _, in_plane, out_of_plane = tether_shape(trajectory, j)
        for k in range(1, in_plane.shape[1] - 1):
            columns[f"offset_in_{tag}_{k}_m"] = in_plane[:, k] * metres_per_unit
            columns[f"offset_out_{tag}_{k}_m"] = out_of_plane[:, k] * metres_per_unit
        for e in range(last - first):
            columns[f"strain_{tag}_{e + 1}"] = strains[:, first + e]
    return columns


def plot_tether_shape(
    trajectory: Trajectory, directory: Path, metres_per_unit: float, *, snapshots: int = 8
) -> Path:
    """``tether_shape.png``: each tether's shape at ``snapshots`` times, in metres.

    Across the chord against along it, in the orbital plane (top) and along the orbit
    normal (bottom), one colour per time (the colour bar gives the orbits).
    """
    system = trajectory.system
    count = system.n_tethers
    figure, axes = plt.subplots(
        2, count, figsize=(6.5 * count, 6.5), squeeze=False, constrained_layout=True
    )
    picks = np.unique(np.linspace(0, trajectory.theta.size - 1, snapshots).round().astype(int))
    colours = plt.cm.viridis(np.linspace(0.0, 1.0, picks.size))
    for j in range(count):
        along, in_plane, out_of_plane = tether_shape(trajectory, j)
        for colour, k in zip(colours, picks, strict=True):
            for row, offsets in enumerate((in_plane, out_of_plane)):
                axes[row, j].plot(
                    along[k] * metres_per_unit,
                    offsets[k] * metres_per_unit,
                    "o-",
                    color=colour,
                    ms=3,
                    lw=1,
                )
        axes[0, j].set_title(f"tether {j + 1}")
        axes[0, j].set_ylabel("in-plane offset [m] (+ ahead of the spin)")
        axes[1, j].set_ylabel("out-of-plane offset [m]")
        axes[1, j].set_xlabel("along the line between the attachment points [m]")
        for axis in axes[:, j]:
            axis.grid(True, lw=0.3)
    mappable = plt.cm.ScalarMappable(
        cmap="viridis",
        norm=plt.Normalize(trajectory.orbits[picks[0]], trajectory.orbits[picks[-1]]),
    )
    figure.colorbar(mappable, ax=axes, label="orbits", shrink=0.8)
    path = Path(directory) / "tether_shape.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def mass_effect(massive: dict, massless: dict) -> dict:
    """How far the massless model is off, from the two runs' metrics
    (:func:`tssopt.metrics.trajectory_metrics`): final spin rate, peak attitude and slack,
    each with the massive run's value, the massless run's and their difference."""
    rows = {}
    for k, (with_mass, without) in enumerate(
        zip(massive["tethers"], massless["tethers"], strict=True), start=1
    ):
        final = with_mass["spin_rate"]["final"], without["spin_rate"]["final"]
        rows[f"tether_{k}"] = {
            "final_spin_rate": _pair(*final),
            "went_slack": {
                "with_mass": with_mass["slack"]["went_slack"],
                "massless": without["slack"]["went_slack"],
            },
            "least_strain": _pair(
                with_mass.get("element_strain", with_mass["strain"])["min"],
                without["strain"]["min"],
            ),
            "spin_margin_min": _pair(with_mass["spin_margin_min"], without["spin_margin_min"]),
        }
    for k, (with_mass, without) in enumerate(
        zip(massive["satellites"], massless["satellites"], strict=True), start=1
    ):
        rows[f"satellite_{k}"] = {
            f"max_abs_{name}_deg": _pair(
                with_mass["max_abs_deg"][name], without["max_abs_deg"][name]
            )
            for name in ("chi", "phi", "gamma")
        }
    return rows


def _pair(with_mass: float, massless: float) -> dict:
    difference = with_mass - massless
    scale = abs(massless)
    return {
        "with_mass": with_mass,
        "massless": massless,
        "difference": difference,
        "relative": difference / scale if scale > 0 else None,
    }
