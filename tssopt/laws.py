"""Input laws: what drives the model's inputs u (unstretched lengths, offsets, tension force).

An :class:`Inputs` combines one length law per tether, an offset law and a tension law
into the model input ``u(θ, x)`` as a CasADi expression, so that the same law goes into
IDAS and into collocation. Every law keeps its numbers (lengths, gains) as symbolic
parameters: a simulator built for one law structure is reused for other values.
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
    "ConstantLength",
    "CubicLaw",
    "FixedOffsets",
    "Inputs",
    "LengthLaw",
    "NoTension",
    "OffsetControl",
    "OffsetLaw",
    "PiecewiseCubicLaw",
    "SineLaw",
    "SmoothStepLaw",
    "TableLaw",
    "TensionControl",
    "TensionLaw",
]

TWO_PI = 2.0 * math.pi


class LengthLaw(Protocol):
    """Unstretched length of one tether as a function of the true anomaly."""

    def parameter_values(self) -> np.ndarray:
        """The law's numbers, in the order :meth:`expression` reads them."""

    def structure(self) -> Hashable:
        """What, beyond the parameter values, distinguishes one law from another."""

    def expression(self, theta, params) -> tuple:
        """``(l0, dl0)``: the length and its θ-rate as CasADi expressions of θ."""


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
class ConstantLength:
    """A tether of fixed unstretched length ``length`` (l_j0, nondimensional)."""

    length: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.length) and self.length > 0):
            raise ValueError(f"length = {self.length!r}: an unstretched length must be positive")

    def parameter_values(self) -> np.ndarray:
        return np.array([self.length])

    def structure(self) -> Hashable:
        return ()

    def expression(self, theta, params) -> tuple:
        return params[0], 0 * theta


@dataclass(frozen=True, kw_only=True)
class SineLaw:
    """The paper's deployment/retrieval law, eq. (2).

    ``l0 = l_s + (l_f - l_s) sin[(θ - θ_0) / 4τ]`` for ``0 <= θ - θ_0 < 2πτ``,
    ``l0 = l_f`` after it and ``l0 = l_s`` before it, with the rate
    ``l0' = [(l_f - l_s)/4τ] cos[(θ - θ_0)/4τ]`` inside the window and zero outside.
    The rate jumps from 0 to ``(l_f - l_s)/4τ`` at θ_0 (the law starts at full speed
    and ends at rest).

    Parameters
    ----------
    start_length, final_length : float
        l_s and l_f (nondimensional).
    duration : float
        τ, in orbits (2π rad of θ each).
    start : float
        θ_0, in orbits.
    """

    start_length: float
    final_length: float
    duration: float
    start: float = 0.0

    def __post_init__(self) -> None:
        for name in ("start_length", "final_length"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: an unstretched length must be positive")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"duration = {self.duration!r} orbits: must be positive")
        if self.final_length == self.start_length:
            raise ValueError(
                f"final_length = start_length = {self.start_length!r}: a sine law must change "
                "the length (use a constant length instead)"
            )
        if not math.isfinite(self.start):
            raise ValueError(f"start = {self.start!r} orbits: must be finite")

    def parameter_values(self) -> np.ndarray:
        return np.array([self.start_length, self.final_length, self.duration, self.start])

    def structure(self) -> Hashable:
        return ()

    def derivatives(self, theta) -> tuple[np.ndarray, ...]:
        """Numeric l0, l0', l0" and l0''' at θ (:mod:`tssopt.analytic`, eq. 2)."""
        from tssopt import analytic

        keys = {
            "start_length": self.start_length,
            "final_length": self.final_length,
            "duration": self.duration,
            "start": self.start,
        }
        length, rate = analytic.sine_law(theta, **keys)
        acceleration, jerk = analytic.sine_law_higher_derivatives(theta, **keys)
        return length, rate, acceleration, jerk

    def expression(self, theta, params) -> tuple:
        start_length, final_length, duration, start = (params[k] for k in range(4))
        elapsed = theta - TWO_PI * start
        phase = elapsed / (4 * duration)
        change = final_length - start_length
        inside = ca.logic_and(elapsed >= 0, elapsed < TWO_PI * duration)
        before = elapsed < 0
        length = ca.if_else(
            inside,
            start_length + change * ca.sin(phase),
            ca.if_else(before, start_length, final_length),
        )
        rate = ca.if_else(inside, change / (4 * duration) * ca.cos(phase), 0)
        return length, rate


@dataclass(frozen=True, kw_only=True)
class SmoothStepLaw:
    """A quintic change of length that ends at rest (zero rate and acceleration).

    On s = (θ - θ0)/(2πτ) in [0, 1], l0(s) is the quintic that starts at l_s with the
    given rate and acceleration and ends at l_f at rest; from rest it is the
    minimum-jerk step ``l_s + Δ (10 s³ - 15 s⁴ + 6 s⁵)``. Held at l_s before and l_f after
    the window. Unlike the sine law (2), whose acceleration jumps to zero at its end,
    it is smooth at both ends: the dynamically consistent initial guess for profiles
    that must end smoothly.

    Parameters
    ----------
    start_length, final_length : float
        l_s and l_f.
    duration : float
        τ, in orbits.
    start : float
        θ0, in orbits.
    initial_rate, initial_acceleration : float
        l0' and l0" at θ0 (per radian of θ).
    """

    start_length: float
    final_length: float
    duration: float
    start: float = 0.0
    initial_rate: float = 0.0
    initial_acceleration: float = 0.0

    def __post_init__(self) -> None:
        for name in ("start_length", "final_length"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: an unstretched length must be positive")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"duration = {self.duration!r} orbits: must be positive")

    def parameter_values(self) -> np.ndarray:
        return np.array(
            [
                self.start_length,
                self.final_length,
                self.duration,
                self.start,
                self.initial_rate,
                self.initial_acceleration,
            ]
        )

    def structure(self) -> Hashable:
        return ()

    @staticmethod
    def _coefficients(start_length, final_length, span, rate, acceleration):
        c0, c1, c2 = start_length, rate * span, acceleration * span**2 / 2
        a = final_length - (c0 + c1 + c2)
        b = -(c1 + 2 * c2)
        c = -2 * c2
        return c0, c1, c2, 10 * a - 4 * b + c / 2, -15 * a + 7 * b - c, 6 * a - 3 * b + c / 2

    def expression(self, theta, params) -> tuple:
        start_length, final_length, duration, start, rate, acceleration = (
            params[k] for k in range(6)
        )
        span = TWO_PI * duration
        raw = (theta - TWO_PI * start) / span
        s = ca.fmin(ca.fmax(raw, 0), 1)
        c = self._coefficients(start_length, final_length, span, rate, acceleration)
        length = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        slope = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        inside = ca.logic_and(raw >= 0, raw <= 1)
        return ca.if_else(raw < 0, start_length, length), ca.if_else(inside, slope / span, 0)

    def derivatives(self, theta) -> tuple[np.ndarray, ...]:
        """Numeric l0, l0', l0" and l0''' at θ."""
        span = TWO_PI * self.duration
        raw = (np.asarray(theta, dtype=float) - TWO_PI * self.start) / span
        inside = (raw >= 0) & (raw <= 1)
        s = np.clip(raw, 0, 1)
        c = self._coefficients(
            self.start_length, self.final_length, span, self.initial_rate, self.initial_acceleration
        )
        length = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
        length = np.where(raw < 0, self.start_length, length)
        first = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))
        second = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))
        third = 6 * c[3] + s * (24 * c[4] + s * 60 * c[5])
        return (
            length,
            np.where(inside, first / span, 0.0),
            np.where(inside, second / span**2, 0.0),
            np.where(inside, third / span**3, 0.0),
        )


@dataclass(frozen=True, kw_only=True, eq=False)
class TableLaw:
    """An unstretched length given as a table of (θ, l0), interpolated by a cubic B-spline.

    Used to replay optimal profiles. The length is C² inside the table and held at its
    first and last values outside it, where its rate is zero. The table is part of the
    law's structure (a new table builds a new integrator).

    Parameters
    ----------
    theta : array-like
        Strictly increasing true anomalies [rad], at least 4.
    length : array-like
        l0 at those θ (positive).
    """

    theta: np.ndarray = field(repr=False)
    length: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        theta = np.array(self.theta, dtype=float).ravel()
        length = np.array(self.length, dtype=float).ravel()
        if theta.size != length.size:
            raise ValueError(
                f"table: {theta.size} θ values but {length.size} lengths; they must pair up"
            )
        if theta.size < 4:
            raise ValueError(f"table: {theta.size} points; a cubic spline needs at least 4")
        if not (np.all(np.isfinite(theta)) and np.all(np.diff(theta) > 0)):
            raise ValueError("table: θ must be finite and strictly increasing")
        bad = np.flatnonzero(~(np.isfinite(length) & (length > 0)))
        if bad.size:
            raise ValueError(
                f"table: length[{bad[0]}] = {length[bad[0]]!r}; "
                "unstretched lengths must be positive"
            )
        theta.setflags(write=False)
        length.setflags(write=False)
        object.__setattr__(self, "theta", theta)
        object.__setattr__(self, "length", length)

    def parameter_values(self) -> np.ndarray:
        return np.zeros(0)

    def structure(self) -> Hashable:
        return (self.theta.tobytes(), self.length.tobytes())

    def expression(self, theta, params) -> tuple:
        spline = ca.interpolant("l0_table", "bspline", [self.theta.tolist()], self.length.tolist())
        first, last = float(self.theta[0]), float(self.theta[-1])
        point = ca.SX.sym("theta")
        slope = ca.Function("dl0_table", [point], [ca.jacobian(spline(point), point)])
        clamped = ca.fmin(ca.fmax(theta, first), last)
        inside = ca.logic_and(theta >= first, theta <= last)
        return spline(clamped), ca.if_else(inside, slope(clamped), 0)


@dataclass(frozen=True)
class CubicLaw:
    """One cubic in θ for all θ: ``l0 = a + b s + c s²/2 + d s³/6`` with s = θ - θ_k.

    One interval of a :class:`PiecewiseCubicLaw` with its constants as parameters, so
    that one integrator serves every interval of every mesh (the local-error check of
    mesh refinement).

    Parameters
    ----------
    start : float
        θ_k [rad].
    length, rate, acceleration, jerk : float
        a = l0, b = l0', c = l0" at θ_k and d = l0''' (nondimensional, per rad^n).
    """

    start: float
    length: float
    rate: float
    acceleration: float
    jerk: float

    def parameter_values(self) -> np.ndarray:
        return np.array([self.start, self.length, self.rate, self.acceleration, self.jerk])

    def structure(self) -> Hashable:
        return ()

    def expression(self, theta, params) -> tuple:
        start, a, b, c, d = (params[k] for k in range(5))
        s = theta - start
        return a + s * (b + s * (c / 2 + s * d / 6)), b + s * (c + s * d / 2)


@dataclass(frozen=True, kw_only=True, eq=False)
class PiecewiseCubicLaw:
    """An unstretched length that is a cubic in θ on each mesh interval (constant jerk).

    This is exactly the profile of the collocation problem (states l0, l0', l0" driven by
    a piecewise-constant jerk), so replaying an optimum through :func:`simulate` needs no
    interpolation. On [θ_k, θ_{k+1}], with s = θ - θ_k,
    ``l0 = l0_k + l0'_k s + l0"_k s²/2 + jerk_k s³/6``; held at its end values outside.

    The interval constants are looked up by a linear interpolant whose breakpoints sit
    a relative 1e-10 before each mesh point, so the lookup is exact except within that
    sliver, where it blends two polynomials that agree to C².

    Parameters
    ----------
    mesh : array-like, shape (N + 1,)
        Strictly increasing θ of the interval ends [rad].
    length, rate, acceleration : array-like, shape (N + 1,)
        l0, l0', l0" at the mesh points.
    jerk : array-like, shape (N,)
        l0''' on each interval.
    """

    mesh: np.ndarray = field(repr=False)
    length: np.ndarray = field(repr=False)
    rate: np.ndarray = field(repr=False)
    acceleration: np.ndarray = field(repr=False)
    jerk: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        mesh = np.array(self.mesh, dtype=float).ravel()
        if mesh.size < 2 or not np.all(np.diff(mesh) > 0):
            raise ValueError("mesh: need at least two strictly increasing θ")
        arrays = {"mesh": mesh}
        for name in ("length", "rate", "acceleration"):
            values = np.array(getattr(self, name), dtype=float).ravel()
            if values.size != mesh.size:
                raise ValueError(f"{name}: expected {mesh.size} values, got {values.size}")
            arrays[name] = values
        jerk = np.array(self.jerk, dtype=float).ravel()
        if jerk.size != mesh.size - 1:
            raise ValueError(f"jerk: expected {mesh.size - 1} values, got {jerk.size}")
        arrays["jerk"] = jerk
        for name, values in arrays.items():
            values.setflags(write=False)
            object.__setattr__(self, name, values)

    def evaluate(self, theta) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Numeric (l0, l0', l0") at θ."""
        theta = np.clip(np.asarray(theta, dtype=float), self.mesh[0], self.mesh[-1])
        k = np.clip(np.searchsorted(self.mesh, theta, side="right") - 1, 0, self.jerk.size - 1)
        s = theta - self.mesh[k]
        a, b, c, d = self.length[k], self.rate[k], self.acceleration[k], self.jerk[k]
        return (
            a + s * (b + s * (c / 2 + s * d / 6)),
            b + s * (c + s * d / 2),
            c + s * d,
        )

    def derivatives(self, theta) -> tuple[np.ndarray, ...]:
        """Numeric (l0, l0', l0", jerk) at θ, the interface of the other laws."""
        k = np.clip(
            np.searchsorted(self.mesh, np.asarray(theta, dtype=float), side="right") - 1,
            0,
            self.jerk.size - 1,
        )
        return (*self.evaluate(theta), self.jerk[k])

    def pieces(self) -> tuple[CubicLaw, ...]:
        """The cubic of every interval, in order."""
        return tuple(
            CubicLaw(
                start=float(self.mesh[k]),
                length=float(self.length[k]),
                rate=float(self.rate[k]),
                acceleration=float(self.acceleration[k]),
                jerk=float(self.jerk[k]),
            )
            for k in range(self.jerk.size)
        )

    def parameter_values(self) -> np.ndarray:
        return np.zeros(0)

    def structure(self) -> Hashable:
        names = ("mesh", "length", "rate", "acceleration", "jerk")
        return tuple(getattr(self, name).tobytes() for name in names)

    def expression(self, theta, params) -> tuple:
        count = self.jerk.size
        starts, ends = self.mesh[:-1], self.mesh[1:]
        grid = np.empty(2 * count)
        grid[0::2] = starts
        grid[1::2] = ends - 1e-10 * (ends - starts)
        constants = np.column_stack(
            (starts, self.length[:-1], self.rate[:-1], self.acceleration[:-1], self.jerk)
        )
        values = np.repeat(constants, 2, axis=0)  # both breakpoints of interval k
        table = ca.interpolant("l0_cubic", "linear", [grid.tolist()], values.ravel().tolist())
        first, last = float(self.mesh[0]), float(self.mesh[-1])
        clamped = ca.fmin(ca.fmax(theta, first), last)
        start, a, b, c, d = ca.vertsplit(table(clamped))
        s = clamped - start
        length = a + s * (b + s * (c / 2 + s * d / 6))
        rate = b + s * (c + s * d / 2)
        inside = ca.logic_and(theta >= first, theta <= last)
        return length, ca.if_else(inside, rate, 0)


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
    """

    mu_alpha: float = 0.0
    nu_alpha: float = 0.0
    mu_phi: float = 0.0
    nu_phi: float = 0.0
    radius: tuple = (2.0,)
    saturation: float = 0.9

    def __post_init__(self) -> None:
        for name in ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value!r}: gains must be finite")
        radius = tuple(float(r) for r in np.atleast_1d(self.radius))
        if not all(math.isfinite(r) and r > 0 for r in radius):
            raise ValueError(f"radius = {radius!r}: offset control needs r̂ > 0")
        object.__setattr__(self, "radius", radius)
        if not 0 < self.saturation < 1:
            raise ValueError(f"saturation = {self.saturation!r}: must lie in (0, 1)")

    @property
    def gains(self) -> dict[str, float]:
        return {
            "mu_alpha": self.mu_alpha,
            "nu_alpha": self.nu_alpha,
            "mu_phi": self.mu_phi,
            "nu_phi": self.nu_phi,
        }

    def parameter_values(self) -> np.ndarray:
        return np.array([*self.gains.values(), *self.radius])

    def structure(self) -> Hashable:
        return (len(self.radius), self.saturation)

    def expression(self, layout: Layout, theta, x, params) -> list[tuple]:
        mu_alpha, nu_alpha, mu_phi, nu_phi = (params[k] for k in range(4))
        if len(self.radius) != layout.n_tethers:
            raise ValueError(f"radius: {len(self.radius)} values for {layout.n_tethers} tethers")
        points = []
        for j in range(layout.n_tethers):
            radius = params[4 + j]
            ends = []
            for satellite, sign in ((j, 1.0), (j + 1, -1.0)):
                chi = x[layout.alpha(satellite)] - x[layout.beta(j)]
                dchi = x[layout.rate(layout.alpha(satellite))] - x[layout.rate(layout.beta(j))]
                phi = x[layout.phi(satellite)]
                dphi = x[layout.rate(layout.phi(satellite))]
                pitch = mu_alpha * dchi + nu_alpha * chi
                roll = mu_phi * dphi + nu_phi * phi
                a, c = _saturated(-sign * roll, sign * pitch, self.saturation * radius)
                b = sign * ca.sqrt(radius**2 - a**2 - c**2)
                ends.append(ca.vertcat(a, b, c))
            points.append(tuple(ends))
        return points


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
        for name in ("mu_l", "nu_l"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} = {value!r}: gains must be finite")
        object.__setattr__(
            self, "offset_lengths", tuple(float(v) for v in np.atleast_1d(self.offset_lengths))
        )

    @property
    def gains(self) -> dict[str, float]:
        return {"mu_l": self.mu_l, "nu_l": self.nu_l}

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


def _split(values: ca.SX, sizes: list[int]) -> list:
    parts, start = [], 0
    for size in sizes:
        parts.append(values[start : start + size])
        start += size
    return parts


@dataclass(frozen=True, kw_only=True)
class Inputs:
    """The model input u(θ, x): one length law per tether, an offset law, a tension law.

    Parameters
    ----------
    lengths : tuple of LengthLaw
        One per tether.
    offsets : OffsetLaw
        Attachment points (fixed, or moved by feedback).
    tension : TensionLaw
        Generalised force on l_j (default: none).
    """

    lengths: tuple
    offsets: OffsetLaw
    tension: TensionLaw = NoTension()

    def __post_init__(self) -> None:
        object.__setattr__(self, "lengths", tuple(self.lengths))
        if not self.lengths:
            raise ValueError("lengths: need one length law per tether")

    @property
    def n_tethers(self) -> int:
        return len(self.lengths)

    def _components(self) -> list:
        return [*self.lengths, self.offsets, self.tension]

    def structure(self) -> Hashable:
        """A hashable key: equal keys give the same expression for any parameter values."""
        return tuple((type(c).__name__, c.structure()) for c in self._components())

    def parameter_values(self) -> np.ndarray:
        """All law parameters, concatenated in component order."""
        return np.concatenate([c.parameter_values() for c in self._components()])

    def _sizes(self) -> list[int]:
        return [len(c.parameter_values()) for c in self._components()]

    def expression(self, layout: Layout, theta, x, params):
        """The input vector u as a CasADi expression of θ, x and the law parameters."""
        if layout.n_tethers != self.n_tethers:
            raise ValueError(
                f"inputs have {self.n_tethers} length laws for a model with "
                f"{layout.n_tethers} tethers"
            )
        parts = _split(params, self._sizes())
        lengths = [
            law.expression(theta, part) for law, part in zip(self.lengths, parts, strict=False)
        ]
        offsets = self.offsets.expression(layout, theta, x, parts[-2])
        forces = self.tension.expression(layout, theta, x, lengths, parts[-1])
        entries = []
        for j in range(layout.n_tethers):
            l0, dl0 = lengths[j]
            near, far = offsets[j]
            entries += [l0, dl0, near, far, forces[j]]
        return ca.vertcat(*entries)

    def evaluate(self, theta: float, x: np.ndarray) -> np.ndarray:
        """Numeric u at one θ and state."""
        function = self.function(Layout(_n_bodies_of(len(x))))
        return np.asarray(function(theta, x, self.parameter_values())).ravel()

    def commanded_lengths(self, theta: float) -> tuple[np.ndarray, np.ndarray]:
        """``(l0, l0')`` of every tether at θ (length laws depend on θ only)."""
        layout = Layout(self.n_tethers + 1)
        u = self.evaluate(theta, np.zeros(layout.n_states))
        lengths = [u[layout.input_index(j, "l0")] for j in range(self.n_tethers)]
        rates = [u[layout.input_index(j, "dl0")] for j in range(self.n_tethers)]
        return np.array(lengths), np.array(rates)

    def function(self, layout: Layout) -> ca.Function:
        """``u(θ, x, law parameters)`` as a CasADi Function (cached per structure)."""
        key = (layout.n_bodies, self.structure())
        function = _INPUT_FUNCTIONS.get(key)
        if function is None:
            theta = ca.SX.sym("theta")
            x = ca.SX.sym("x", layout.n_states)
            params = ca.SX.sym("law", len(self.parameter_values()))
            u = self.expression(layout, theta, x, params)
            function = ca.Function("inputs", [theta, x, params], [u], ["theta", "x", "law"], ["u"])
            _INPUT_FUNCTIONS[key] = function
        return function


def _n_bodies_of(n_states: int) -> int:
    """n from the state length 2 (3n + 3(n - 1)) = 12 n - 6."""
    return (n_states + 6) // 12


_INPUT_FUNCTIONS: dict = {}
