"""Length laws: the unstretched length l_j0(θ) of a tether and its θ-rate.

The paper's sine deployment law (eq. 2), constant and tabulated lengths, the smooth
step and the exact piecewise cubic of optimal profiles, and :class:`PointLength` (the
length and rate given as values, as at a collocation point). Every law keeps its
numbers as symbolic parameters, so a simulator built for one law structure is reused
for other values; :class:`tssopt.inputs.Inputs` combines them with the control laws of
:mod:`tssopt.control` into the model input u.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Protocol

import casadi as ca
import numpy as np

from tssopt.params import TWO_PI

__all__ = [
    "ConstantLength",
    "CubicLaw",
    "LengthLaw",
    "PiecewiseCubicLaw",
    "PointLength",
    "ReeledLaw",
    "SineLaw",
    "SmoothStepLaw",
    "TableLaw",
    "length_acceleration",
]


class LengthLaw(Protocol):
    """Unstretched length of one tether as a function of the true anomaly."""

    def parameter_values(self) -> np.ndarray:
        """The law's numbers, in the order :meth:`expression` reads them."""

    def structure(self) -> Hashable:
        """What, beyond the parameter values, distinguishes one law from another."""

    def expression(self, theta, params) -> tuple:
        """``(l0, dl0)``: the length and its θ-rate as CasADi expressions of θ."""


def length_acceleration(law, theta, params):
    """l0'' of a length law at θ: its own ``acceleration`` if it has one, else the
    θ-derivative of its rate (automatic differentiation).

    The node model needs it: the tether's material flows at l0'/l0, so its momentum
    changes with l0'' (:mod:`tssopt.nodes`).
    """
    own = getattr(law, "acceleration_expression", None)
    if own is not None:
        return own(theta, params)
    point = ca.SX.sym("theta")
    symbols = ca.SX.sym("law", params.numel()) if hasattr(params, "numel") else None
    _, rate = law.expression(point, symbols if symbols is not None else params)
    derivative = ca.jacobian(rate, point)
    if symbols is None:
        return ca.substitute(derivative, point, theta)
    return ca.substitute([derivative], [point, symbols], [theta, params])[0]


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

    def acceleration_expression(self, theta, params):
        return 0 * theta


@dataclass(frozen=True, kw_only=True)
class PointLength:
    """The length and its rates given as values: ``(l0, l0', l0")`` at any θ.

    The length law of one collocation point, where (l0, l0', l0") are the profile's NLP
    variables there: with it the collocation builds its model input through
    :class:`~tssopt.inputs.Inputs` exactly as the simulator does.
    """

    length: float = 0.0
    rate: float = 0.0
    acceleration: float = 0.0

    def parameter_values(self) -> np.ndarray:
        return np.array([self.length, self.rate, self.acceleration], dtype=float)

    def structure(self) -> Hashable:
        return ()

    def expression(self, theta, params) -> tuple:
        return params[0], params[1]

    def acceleration_expression(self, theta, params):
        return params[2]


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

    def acceleration_expression(self, theta, params):
        start_length, final_length, duration, start = (params[k] for k in range(4))
        elapsed = theta - TWO_PI * start
        inside = ca.logic_and(elapsed >= 0, elapsed < TWO_PI * duration)
        change = final_length - start_length
        phase = elapsed / (4 * duration)
        return ca.if_else(inside, -change / (4 * duration) ** 2 * ca.sin(phase), 0)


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

    def acceleration_expression(self, theta, params):
        start, c, d = params[0], params[3], params[4]
        return c + (theta - start) * d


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

    def acceleration_expression(self, theta, params):
        count = self.jerk.size
        starts, ends = self.mesh[:-1], self.mesh[1:]
        grid = np.empty(2 * count)
        grid[0::2] = starts
        grid[1::2] = ends - 1e-10 * (ends - starts)
        constants = np.column_stack((starts, self.acceleration[:-1], self.jerk))
        values = np.repeat(constants, 2, axis=0)
        table = ca.interpolant("ddl0_cubic", "linear", [grid.tolist()], values.ravel().tolist())
        first, last = float(self.mesh[0]), float(self.mesh[-1])
        clamped = ca.fmin(ca.fmax(theta, first), last)
        start, c, d = ca.vertsplit(table(clamped))
        inside = ca.logic_and(theta >= first, theta <= last)
        return ca.if_else(inside, c + (clamped - start) * d, 0)


@dataclass(frozen=True, kw_only=True)
class ReeledLaw:
    """What a reel makes of a length law it follows with a speed error and a lag.

    l0'(θ) = k P'(θ - τ) for the command P, with P running at its initial rate v0 before
    its start θ0: the length starts at the command's l_s (the state's), then
    ``l0(θ) = l_s + k v0 (θ - θ0)`` until θ0 + τ and ``l_s + k (P(θ - τ) - l_s) + k v0 τ``
    after; so it lags the command's changes of speed by τ, and its change of length is k
    times the commanded one (it ends k v0 τ off). k and τ are parameters: one integrator
    serves every k and τ of a sweep.

    Parameters
    ----------
    law : LengthLaw
        The command P.
    start : float
        θ0 [rad], where the command starts (the run's start).
    rate_factor : float
        k, the reel's speed over the commanded.
    lag : float
        τ [rad of θ], >= 0.
    """

    law: object
    start: float
    rate_factor: float = 1.0
    lag: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate_factor) and self.rate_factor > 0):
            raise ValueError(f"rate_factor = {self.rate_factor!r}: a reel's speed factor is > 0")
        if not (math.isfinite(self.lag) and self.lag >= 0):
            raise ValueError(f"lag = {self.lag!r}: a reel's lag is >= 0")

    def _start_values(self) -> tuple[float, float]:
        """(l_s, v0): the command at its start."""
        point = ca.SX.sym("theta")
        params = self.law.parameter_values()
        length, rate = self.law.expression(point, ca.DM(params))
        values = ca.Function("start", [point], [length, rate])(self.start)
        return float(values[0]), float(values[1])

    def parameter_values(self) -> np.ndarray:
        start_length, start_rate = self._start_values()
        own = [self.rate_factor, self.lag, self.start, start_length, start_rate]
        return np.concatenate((np.asarray(self.law.parameter_values(), dtype=float), own))

    def structure(self) -> Hashable:
        return ("reeled", self.law.structure())

    def _split(self, params):
        count = np.asarray(self.law.parameter_values()).size
        return params[:count], [params[count + k] for k in range(5)]

    def expression(self, theta, params) -> tuple:
        base, (factor, lag, start, start_length, start_rate) = self._split(params)
        length, rate = self.law.expression(theta - lag, base)
        early = theta < start + lag
        return (
            ca.if_else(
                early,
                start_length + factor * start_rate * (theta - start),
                start_length + factor * (length - start_length) + factor * start_rate * lag,
            ),
            ca.if_else(early, factor * start_rate, factor * rate),
        )

    def acceleration_expression(self, theta, params):
        base, (factor, lag, start, _, _) = self._split(params)
        acceleration = length_acceleration(self.law, theta - lag, base)
        return ca.if_else(theta < start + lag, 0, factor * acceleration)

    def evaluate(self, theta) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Numeric (l0, l0', l0") at θ."""
        point, params = ca.SX.sym("theta"), ca.DM(self.parameter_values())
        length, rate = self.expression(point, params)
        acceleration = self.acceleration_expression(point, params)
        function = ca.Function("reeled", [point], [length, rate, acceleration])
        values = function.map(np.size(theta))(np.atleast_1d(np.asarray(theta, dtype=float)))
        return tuple(np.asarray(value).ravel() for value in values)
