"""The collocation grid: mesh intervals, their collocation points, weights and matrices.

A :class:`Mesh` is the breakpoints of the window; a :class:`CollocationGrid` adds the
collocation points of every interval (like dymos' ``GridData``): where each NLP point
lies, the differentiation, continuity and quadrature coefficients, and which interval a
place in the window falls in. The transcription, the guess, the refinement and the
result all read their points from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.manoeuvre import Manoeuvre

__all__ = ["CollocationGrid", "Mesh", "TimeMap", "initial_mesh"]


@dataclass(frozen=True)
class Mesh:
    """Interval breakpoints in the normalised window s ∈ [0, 1]; ``end`` is the manoeuvre's end."""

    breakpoints: np.ndarray
    end: int

    @property
    def intervals(self) -> int:
        return self.breakpoints.size - 1

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.breakpoints)


@dataclass(frozen=True)
class TimeMap:
    """θ(s) of the normalised window s ∈ [0, 1]: one phase, or a manoeuvre and a settle.

    s ∈ [0, ``split``] spans the first ``first`` radians (the manoeuvre of a free duration
    T, or the whole window of a fixed one); s ∈ [``split``, 1] the ``settle`` radians after
    the reel stops, a fixed length, so a free duration stretches only the first phase.
    With ``settle = 0`` (``split = 1``) θ = θ_start + s · first, as the NLP always had it.
    """

    theta_start: float
    first: float
    settle: float = 0.0
    split: float = 1.0

    @property
    def window(self) -> float:
        """The window's length [rad]."""
        return self.first + self.settle

    def theta(self, places) -> np.ndarray:
        """θ [rad] of places s in [0, 1]."""
        places = np.asarray(places, dtype=float)
        first = self.theta_start + places / self.split * self.first
        if not self.settle:
            return first
        fraction = (places - self.split) / (1.0 - self.split)
        return np.where(
            places <= self.split, first, self.theta_start + self.first + fraction * self.settle
        )

    def places(self, theta) -> np.ndarray:
        """s of θ (the inverse of :meth:`theta`)."""
        elapsed = np.asarray(theta, dtype=float) - self.theta_start
        first = elapsed / self.first * self.split
        if not self.settle:
            return first
        after = self.split + (elapsed - self.first) / self.settle * (1.0 - self.split)
        return np.where(elapsed <= self.first, first, after)

    def __post_init__(self) -> None:
        if self.settle and not 0.0 < self.split < 1.0:
            raise ValueError(f"a settle window needs its split inside (0, 1), not {self.split!r}")

    def interval_rates(self, mesh: Mesh) -> np.ndarray:
        """dθ/ds [rad] on every interval of ``mesh`` (whose ``end`` is at ``split``)."""
        rates = np.full(mesh.intervals, self.first / self.split)
        if self.settle:
            rates[mesh.end :] = self.settle / (1.0 - self.split)
        return rates

    def interval_widths(self, mesh: Mesh) -> np.ndarray:
        """Every interval's length in θ [rad]."""
        return mesh.widths * self.interval_rates(mesh)

    def point_coefficients(self, mesh: Mesh, places, intervals) -> np.ndarray:
        """(a, b, da, db) of points at ``places`` in ``intervals``: θ = θ_start + a T + b
        and dθ/ds = da T + db, T the first phase's length (the NLP's free duration)."""
        places = np.asarray(places, dtype=float)
        if not self.settle:
            zeros = np.zeros(places.size)
            return np.vstack(
                (places / self.split, zeros, np.full(places.size, 1.0 / self.split), zeros)
            )
        settling = np.asarray(intervals) >= mesh.end
        a = np.where(settling, 1.0, places / self.split)
        da = np.where(settling, 0.0, 1.0 / self.split)
        b = np.where(settling, (places - self.split) / (1.0 - self.split) * self.settle, 0.0)
        db = np.where(settling, self.settle / (1.0 - self.split), 0.0)
        return np.vstack((a, b, da, db))


@dataclass(frozen=True)
class CollocationGrid:
    """The NLP points of ``mesh`` with collocation of ``degree`` at ``points``.

    Every interval k holds ``degree + 1`` points (its start, then its collocation points)
    and the window's end closes the list: ``N (d + 1) + 1`` points in all, in order.

    Attributes
    ----------
    tau : numpy.ndarray, shape (d + 1,)
        0 and the collocation points in [0, 1] of one interval.
    differentiation, continuity, quadrature : numpy.ndarray
        CasADi's collocation coefficients: the derivative at collocation point r is
        ``Σ_m differentiation[m, r - 1] x_m / h``; the interval's end is
        ``Σ_m continuity[m] x_m``; its integral ``h Σ_r quadrature[r - 1] f_r``.
    """

    mesh: Mesh
    degree: int = 3
    points: str = "radau"

    @classmethod
    def of(cls, mesh: Mesh, settings: OcpSettings) -> CollocationGrid:
        return cls(mesh=mesh, degree=settings.degree, points=settings.points)

    @cached_property
    def _tau(self) -> list:
        return ca.collocation_points(self.degree, self.points)

    @cached_property
    def tau(self) -> np.ndarray:
        return np.concatenate(([0.0], np.asarray(self._tau, dtype=float)))

    @cached_property
    def _coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        collocation, continuity, quadrature = ca.collocation_coeff(self._tau)
        return (
            np.asarray(collocation),
            np.asarray(continuity).ravel(),
            np.asarray(quadrature).ravel(),
        )

    @property
    def differentiation(self) -> np.ndarray:
        return self._coefficients[0]

    @property
    def continuity(self) -> np.ndarray:
        return self._coefficients[1]

    @property
    def quadrature(self) -> np.ndarray:
        return self._coefficients[2]

    @property
    def intervals(self) -> int:
        return self.mesh.intervals

    @property
    def n_points(self) -> int:
        """All NLP points: interval starts, collocation points and the window's end."""
        return self.intervals * (self.degree + 1) + 1

    @cached_property
    def places(self) -> np.ndarray:
        """Every point's place s in the normalised window [0, 1]."""
        mesh, tau = self.mesh, self.tau
        widths = mesh.widths
        return np.array(
            [
                mesh.breakpoints[k] + tau[r] * widths[k]
                for k in range(mesh.intervals)
                for r in range(tau.size)
            ]
            + [1.0]
        )

    def theta(self, theta_start: float, window: float) -> np.ndarray:
        """θ of every point for a window [θ_start, θ_start + window]."""
        return theta_start + self.places * window

    @cached_property
    def collocation_index(self) -> np.ndarray:
        """Indices of the collocation points among all points (interval by interval)."""
        d = self.degree
        return np.array([k * (d + 1) + r for k in range(self.intervals) for r in range(1, d + 1)])

    @property
    def start_index(self) -> np.ndarray:
        """Index of each interval's first point."""
        return np.arange(self.intervals) * (self.degree + 1)

    @property
    def interval_of(self) -> np.ndarray:
        """The interval of each collocation point."""
        return np.repeat(np.arange(self.intervals), self.degree)

    @property
    def local_of(self) -> np.ndarray:
        """The place r in 1..d of each collocation point in its interval."""
        return np.tile(np.arange(1, self.degree + 1), self.intervals)

    @property
    def quadrature_weights(self) -> np.ndarray:
        """Weight of each collocation point in ∫ f ds over the window."""
        return self.mesh.widths[self.interval_of] * self.quadrature[self.local_of - 1]

    def locate(self, places: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(interval k, fraction in [0, 1] of it) of places s in the window."""
        breakpoints = self.mesh.breakpoints
        k = np.clip(np.searchsorted(breakpoints, places, side="right") - 1, 0, self.intervals - 1)
        fraction = np.clip((places - breakpoints[k]) / (breakpoints[k + 1] - breakpoints[k]), 0, 1)
        return k, fraction


def initial_mesh(manoeuvre: Manoeuvre, settings: OcpSettings, guess_rate=None) -> Mesh:
    """Breakpoints over the window; with ``grading="spin"``, denser where β' is high."""
    end_fraction = manoeuvre.duration / manoeuvre.horizon
    total = settings.intervals
    hold = 0 if end_fraction >= 1 - 1e-12 else max(2, round(total * (1 - end_fraction) / 2))
    active = total - hold
    if settings.grading == "spin" and guess_rate is not None:
        theta_fraction, rate = guess_rate
        density = 1.0 + np.abs(rate) / max(np.median(np.abs(rate)), 1e-12)
        weight = np.concatenate(
            ([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(theta_fraction)))
        )
        inside = theta_fraction <= end_fraction + 1e-12
        target = np.linspace(0.0, weight[inside][-1], active + 1)
        manoeuvre_points = np.interp(target, weight[inside], theta_fraction[inside])
        manoeuvre_points[-1] = end_fraction
    else:
        manoeuvre_points = np.linspace(0.0, end_fraction, active + 1)
    layer = _initial_layer(manoeuvre.time_constant / manoeuvre.horizon, manoeuvre_points[1])
    manoeuvre_points = np.concatenate(([0.0], layer, manoeuvre_points[1:]))
    hold_points = np.linspace(end_fraction, 1.0, hold + 1)[1:] if hold else np.zeros(0)
    breakpoints = np.concatenate((manoeuvre_points, hold_points))
    return Mesh(breakpoints=breakpoints, end=active + layer.size)


def _initial_layer(time_constant: float, first: float) -> np.ndarray:
    """Breakpoints that resolve a lagged mechanism's start, in fractions of the window.

    The mechanism starts at its nominal position while eq. (17) commands an offset at
    once, so its states move over a layer of a few time constants T̂: intervals of
    T̂/4, T̂/2, T̂, 2T̂ ... doubling until they reach the mesh's own first interval.
    Without them the first interval's local error was 8e-2 on Fig. 5 with T = 1 s.
    """
    if time_constant <= 0:
        return np.zeros(0)
    points, width = [], 0.25 * time_constant
    position = width
    while position < 0.5 * first:
        points.append(position)
        width *= 2.0
        position += width
    return np.array(points)
