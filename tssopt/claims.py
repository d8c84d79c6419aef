"""The claims of a reproduction of the paper, and the measurements they are made of.

A :class:`Claim` sets one of the paper's numbers beside its closed form and our
simulation; :class:`Reproduction` collects them with the runs behind them
(:mod:`tssopt.reproduce` makes them, :mod:`tssopt.reproduce_report` writes them).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = [
    "ATTITUDE_BOUND_DEG",
    "CRITICAL_HORIZON_ORBITS",
    "CRITICAL_TOLERANCE",
    "Claim",
    "Reproduction",
    "attitude_peak_deg",
    "oscillation_period",
    "peak_deg",
    "turn_times",
]

ATTITUDE_BOUND_DEG = 1.0
CRITICAL_HORIZON_ORBITS = 1.0
CRITICAL_TOLERANCE = 0.02


@dataclass
class Claim:
    """One quantitative claim of the paper and what we find for it."""

    claim: str
    figure: str
    quantity: str
    paper: float | str
    closed_form: float | str
    simulated: float | str
    note: str = ""

    @property
    def rel_diff_paper(self) -> float | str:
        """(ours - paper)/paper, ours being the simulated value, else the closed form."""
        ours = self.simulated if isinstance(self.simulated, float) else self.closed_form
        if isinstance(self.paper, float) and isinstance(ours, float) and self.paper != 0:
            return (ours - self.paper) / abs(self.paper)
        return "n/a"

    def row(self) -> dict:
        return {
            "claim": self.claim,
            "figure": self.figure,
            "quantity": self.quantity,
            "paper": self.paper,
            "closed_form": self.closed_form,
            "simulated": self.simulated,
            "rel_diff_paper": self.rel_diff_paper,
            "note": self.note,
        }


@dataclass
class Reproduction:
    """The claims and the runs behind them."""

    claims: list[Claim] = field(default_factory=list)
    trajectories: dict[str, Trajectory] = field(default_factory=dict)
    searches: dict[str, dict] = field(default_factory=dict)

    def add(self, *args, **kwargs) -> None:
        self.claims.append(Claim(*args, **kwargs))


# --- measurements on trajectories ------------------------------------------------------
def peak_deg(values) -> float:
    """Largest |value| [deg] of angles in radians."""
    return float(np.degrees(np.max(np.abs(values))))


def attitude_peak_deg(trajectory: Trajectory, names=("chi", "phi", "gamma"), mask=None) -> float:
    """Largest |angle| [deg] of satellite 1 among ``names``, over the samples in ``mask``."""
    columns = trajectory.columns()
    selection = slice(None) if mask is None else mask
    return max(peak_deg(columns[f"{name}_1"][selection]) for name in names)


def _linear_crossings(theta, values) -> np.ndarray:
    """θ where ``values`` changes sign (linear interpolation between samples)."""
    sign = np.signbit(values)
    index = np.flatnonzero(sign[1:] != sign[:-1])
    return theta[index] - values[index] * (theta[index + 1] - theta[index]) / (
        values[index + 1] - values[index]
    )


def oscillation_period(theta, values) -> float:
    """Mean period [rad] of an oscillation, from the crossings of its mean."""
    crossings = _linear_crossings(theta, values - np.mean(values))
    if crossings.size < 3:
        return float("nan")
    return float(2 * (crossings[-1] - crossings[0]) / (crossings.size - 1))


def turn_times(trajectory: Trajectory, tether: int = 1) -> np.ndarray:
    """θ at which β_j passes each multiple of 2π."""
    beta = trajectory.state(f"beta_{tether}")
    turns = np.floor(beta / TWO_PI)
    index = np.flatnonzero(np.diff(turns) != 0)
    level = TWO_PI * turns[index + 1]
    theta = trajectory.theta
    return theta[index] + (level - beta[index]) * (theta[index + 1] - theta[index]) / (
        beta[index + 1] - beta[index]
    )
