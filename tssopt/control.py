"""Control laws of eq. (17): where the tethers attach (offsets) and the tension force.

Offset control moves each attachment point in the body plane across the tether so
that the tension restores pitch and roll; tension control is a generalised force on
each separation. :data:`GAINS` names their six gains in the order the design code
reads them; :func:`control_gains` reads them back from a problem's inputs.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Protocol

import casadi as ca
import numpy as np

from tssopt.model import Layout

__all__ = [
    "GAINS",
    "OFFSET_GAINS",
    "TENSION_GAINS",
    "FixedOffsets",
    "NoTension",
    "OffsetControl",
    "OffsetLaw",
    "TensionControl",
    "TensionLaw",
]

OFFSET_GAINS = ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")
TENSION_GAINS = ("mu_l", "nu_l")
GAINS = OFFSET_GAINS + TENSION_GAINS


class OffsetLaw(Protocol):
    """Body-frame attachment points of every tether end."""

    def parameter_values(self) -> np.ndarray: ...

    def structure(self) -> Hashable: ...

    def expression(self, layout: Layout, theta, x, params) -> list[tuple]:
        """Per tether j, ``(near, far)``: (3,) vectors on satellites j and j+1."""


class TensionLaw(Protocol):
    """Generalised force Q_l on each separation l_j (tension control)."""

    def parameter_values(self) -> np.ndarray: ...

    def structure(self) -> Hashable: ...

    def expression(self, layout: Layout, theta, x, lengths, params) -> list:
        """Per tether j, Q_l_j; ``lengths`` holds the (l0, dl0) of each tether."""


@dataclass(frozen=True, kw_only=True)
class FixedOffsets:
    """Attachment points fixed in the body frames (no offset control).

    Parameters
    ----------
    attachments : array-like, shape (n-1, 2, 3)
        As :attr:`tssopt.params.SystemParameters.attachment_array`.
    """

    attachments: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        points = np.array(self.attachments, dtype=float)
        if points.ndim != 3 or points.shape[1:] != (2, 3):
            raise ValueError(f"attachments: expected shape (n-1, 2, 3), got {points.shape}")
        points.setflags(write=False)
        object.__setattr__(self, "attachments", points)

    def parameter_values(self) -> np.ndarray:
        return self.attachments.reshape(-1)

    def structure(self) -> Hashable:
        return self.attachments.shape

    def expression(self, layout: Layout, theta, x, params) -> list[tuple]:
        return [
            (params[6 * j : 6 * j + 3], params[6 * j + 3 : 6 * j + 6])
            for j in range(layout.n_tethers)
        ]


@dataclass(frozen=True)
class NoTension:
    """No tension control: Q_l = 0."""

    def parameter_values(self) -> np.ndarray:
        return np.zeros(0)

    def structure(self) -> Hashable:
        return ()

    def expression(self, layout: Layout, theta, x, lengths, params) -> list:
        return [0 * theta for _ in range(layout.n_tethers)]


def _saturated(first, second, limit):
    """Scale the vector (first, second) smoothly into the disc of radius ``limit``.

    ``v · tanh(|v|/limit) / (|v|/limit)``: the identity to within (|v|/limit)²/3 for small
    v (1e-7 for the paper's 1e-3 rad attitudes), never longer than ``limit``.
    """
    ratio = ca.sqrt(first**2 + second**2 + 1e-300) / limit
    factor = ca.tanh(ratio) / ratio
    return first * factor, second * factor


@dataclass(frozen=True, kw_only=True)
class OffsetControl:
    """Tether offset control, Kumar & Yasaka (2005) eq. (17), with a restoring pairing.

    Each attachment point moves in the body plane perpendicular to the tether (x, z) so
    that the tension gives a restoring torque, its distance from the mass centre staying
    r̂: ``b = ±sqrt(r̂² - a² - c²)``. With the tether along body y, a tension T along ±y
    applied at (a, b, c) gives the torque ±(-c T, 0, a T): the z-offset c makes the
    pitch torque and the x-offset a the roll torque. So, on the satellite at the near
    end of tether j (tension along +y) and at its far end (along -y),

    - ``c = ±(μ_α χ' + ν_α χ)``, χ = α_i - β_j the pitch of the satellite relative to
      that tether (the paper's â with α);
    - ``a = ∓(μ_φ φ' + ν_φ φ)`` (the paper's ĉ with φ).

    The paper's eq. (17) pairs â with α and ĉ with φ and feeds back α itself, which
    grows without bound on a spinning line; NOTES.md records why this mapping is the
    restoring one. (a, c) is saturated smoothly at ``saturation`` r̂ so that b stays
    real. With all gains zero the offsets are exactly the fixed (0, ±r̂, 0).

    Parameters
    ----------
    mu_alpha, nu_alpha, mu_phi, nu_phi : float
        Derivative and proportional gains of eq. (17) (nondimensional: offset per rad).
    radius : sequence of float
        r̂ of each tether (both ends).
    saturation : float
        Largest |(a, c)| as a fraction of r̂, in (0, 1).
    time_constant : float
        The mechanism's time constant T̂ = T Ω (nondimensional, per unit of τ = Ω t).
        0 (the default) is the ideal mechanism of eq. (17): the attachment points are
        where the law commands. With T̂ > 0 they follow the command through a
        first-order lag, ``T̂ d(a, c)/dτ = (a, c)_cmd - (a, c)``, and (a, c) are states
        of their own (:meth:`commanded`, :meth:`points`; :class:`tssopt.inputs.Inputs`
        carries them), starting at the nominal (0, 0).
    """

    mu_alpha: float = 0.0
    nu_alpha: float = 0.0
    mu_phi: float = 0.0
    nu_phi: float = 0.0
    radius: tuple = (2.0,)
    saturation: float = 0.9
    time_constant: float = 0.0

    def __post_init__(self) -> None:
        for name in OFFSET_GAINS:
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value!r}: gains must be finite")
        radius = tuple(float(r) for r in np.atleast_1d(self.radius))
        if not all(math.isfinite(r) and r > 0 for r in radius):
            raise ValueError(f"radius = {radius!r}: offset control needs r̂ > 0")
        object.__setattr__(self, "radius", radius)
        if not 0 < self.saturation < 1:
            raise ValueError(f"saturation = {self.saturation!r}: must lie in (0, 1)")
        if not (math.isfinite(self.time_constant) and self.time_constant >= 0):
            raise ValueError(
                f"time_constant = {self.time_constant!r}: must be >= 0 (0: ideal mechanism)"
            )

    @property
    def gains(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in OFFSET_GAINS}

    @property
    def lagged(self) -> bool:
        """True when the mechanism has a lag (its offsets are states)."""
        return self.time_constant > 0

    def parameter_values(self) -> np.ndarray:
        lag = [self.time_constant] if self.lagged else []
        return np.array([*self.gains.values(), *self.radius, *lag])

    def structure(self) -> Hashable:
        return (len(self.radius), self.saturation, self.lagged)

    def commanded(self, layout: Layout, theta, x, params, bends=None) -> ca.SX:
        """(a, c) that eq. (17) commands, per tether (a_near, c_near, a_far, c_far).

        Each attachment point feeds back its satellite's pitch relative to its own tether,
        χ = α - β_j, its rate χ' = α' - β_j' and its roll φ, φ'. ``bends`` (a tether with
        mass, :attr:`tssopt.nodes.NodeArrayModel.end_bends`: per tether the angles δ near
        and far by which it leaves its attachment points off their chord) turn the
        tether's direction there to β_j + δ: the pitch relative to the tether where the
        satellite holds it, as a tether-angle sensor at the arm's tip reads it. The rate
        stays the satellite's relative to the line (a gyro's, less the line's spin):
        differentiating the tether's angle would feed its transverse vibration, 15 times
        faster than the spin on Fig. 5's Dyneema line, into the offsets (measured on
        retrieve_dyneema.yaml: peak offset speed 7.7 mm/s with δ' fed back, 3.6 mm/s
        without; the chord's χ alone, 31 mm/s at the start, where the satellites face
        the bowed tether). None: a straight tether (the paper's), δ = 0.
        """
        mu_alpha, nu_alpha, mu_phi, nu_phi = (params[k] for k in range(4))
        if len(self.radius) != layout.n_tethers:
            raise ValueError(f"radius: {len(self.radius)} values for {layout.n_tethers} tethers")
        offsets = []
        for j in range(layout.n_tethers):
            radius = params[4 + j]
            for end, (satellite, sign) in enumerate(((j, 1.0), (j + 1, -1.0))):
                chi = x[layout.alpha(satellite)] - x[layout.beta(j)]
                dchi = x[layout.rate(layout.alpha(satellite))] - x[layout.rate(layout.beta(j))]
                if bends is not None:
                    chi = chi - bends[2 * j + end]
                phi = x[layout.phi(satellite)]
                dphi = x[layout.rate(layout.phi(satellite))]
                pitch = mu_alpha * dchi + nu_alpha * chi
                roll = mu_phi * dphi + nu_phi * phi
                offsets += _saturated(-sign * roll, sign * pitch, self.saturation * radius)
        return ca.vertcat(*offsets)

    def points(self, layout: Layout, offsets, params) -> list[tuple]:
        """Per tether, the (near, far) points (a, ±sqrt(r̂² - a² - c²), c) of (a, c)."""
        points = []
        for j in range(layout.n_tethers):
            radius = params[4 + j]
            ends = []
            for end, sign in enumerate((1.0, -1.0)):
                a, c = offsets[4 * j + 2 * end], offsets[4 * j + 2 * end + 1]
                ends.append(ca.vertcat(a, sign * ca.sqrt(radius**2 - a**2 - c**2), c))
            points.append(tuple(ends))
        return points

    def lag_rates(self, layout: Layout, offsets, commanded, params, rate) -> ca.SX:
        """d(a, c)/dθ of the lagged mechanism: (command - (a, c)) / (T̂ dθ/dτ)."""
        time_constant = params[4 + layout.n_tethers]
        return (commanded - offsets) / (time_constant * rate)

    def expression(self, layout: Layout, theta, x, params, bends=None) -> list[tuple]:
        """The commanded points (the ideal mechanism's, or the lag's target)."""
        return self.points(layout, self.commanded(layout, theta, x, params, bends), params)


@dataclass(frozen=True, kw_only=True)
class TensionControl:
    """Tension control of eq. (17): ``Q_l = -μ_l (l' - l0') - ν_l (l - l0 - 2|b̂|)``.

    A generalised force on each separation l_j that damps its rate relative to the
    commanded rate and pulls it towards the unstretched centre distance l0 + 2|b̂|.

    Parameters
    ----------
    mu_l, nu_l : float
        Derivative and proportional gains (per m2 L_ref Ω² and unit length or rate).
    offset_lengths : sequence of float
        2|b̂_j| of each tether: the centre distance the attachments add (2 r̂).
    """

    mu_l: float = 0.0
    nu_l: float = 0.0
    offset_lengths: tuple = (4.0,)

    def __post_init__(self) -> None:
        for name in TENSION_GAINS:
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value!r}: gains must be finite")
        object.__setattr__(
            self, "offset_lengths", tuple(float(v) for v in np.atleast_1d(self.offset_lengths))
        )

    @property
    def gains(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in TENSION_GAINS}

    def parameter_values(self) -> np.ndarray:
        return np.array([self.mu_l, self.nu_l, *self.offset_lengths])

    def structure(self) -> Hashable:
        return (len(self.offset_lengths),)

    def expression(self, layout: Layout, theta, x, lengths, params) -> list:
        mu_l, nu_l = params[0], params[1]
        forces = []
        for j in range(layout.n_tethers):
            l0, dl0 = lengths[j]
            separation = x[layout.length(j)]
            rate = x[layout.rate(layout.length(j))]
            forces.append(-mu_l * (rate - dl0) - nu_l * (separation - l0 - params[2 + j]))
        return forces
