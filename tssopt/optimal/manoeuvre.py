"""The manoeuvre to optimise, read from a problem, and what physics says of it first.

A :class:`Manoeuvre` is the deployment or retrieval of a problem's sine laws: lengths,
window, gains, initial state. :func:`spin_screen` warns before solving when angular
momentum alone rules the spin constraint out (eqs. 9 and 10 for any n).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tssopt.inputs import Inputs, control_gains, feedback_inputs, offset_radii
from tssopt.laws import ReeledLaw, SineLaw
from tssopt.metrics import spin_threshold
from tssopt.model import Layout
from tssopt.models import ArrayModel, build
from tssopt.ocp_settings import OcpSettings, OptimizationError
from tssopt.params import TWO_PI, SystemParameters

if TYPE_CHECKING:
    from tssopt.problem import Problem

__all__ = [
    "Manoeuvre",
    "manoeuvre_of",
    "predicted_final_spin_rate",
    "settle_window",
    "spin_refusal",
    "spin_screen",
]


@dataclass(frozen=True, kw_only=True)
class Manoeuvre:
    """The deployment or retrieval to optimise: lengths, window, gains, initial state.

    Attributes
    ----------
    system : SystemParameters
    start_lengths, final_lengths : numpy.ndarray
        l_s and l_f of every tether.
    theta_start : float
        Start of the window [rad]; the profile is free from there.
    duration : float
        Length of the manoeuvre [rad] (the sine law's 2πτ, or a guess if free).
    horizon : float
        Length of the window [rad], >= duration; after the manoeuvre the lengths hold.
    spin_rate : float
        β0' of the initial steady spin.
    initial_state : numpy.ndarray
        x0 with l_j' = the profile's initial rate.
    baseline_state : numpy.ndarray
        The problem's own x0 (l_j' as its ``separation_rate`` says): the sine law's start.
    gains : dict
        Offset- and tension-control gains (fixed, or the initial guess of free ones).
    offset_radius : numpy.ndarray
        r̂ of every tether (offset control).
    initial_rates : numpy.ndarray
        l_j0'(θ_start) of the profile, equal to the initial separation rates l_j'.
    saturation : float
        Offset-control saturation (fraction of r̂).
    time_constant : float
        The offset mechanism's lag T̂ = T Ω (0: ideal); with a lag the NLP's state carries
        the (a, c) of every attachment point too (:attr:`n_states`).
    settle : float
        With a free duration, the window after the reel stops [rad] in which the
        constraints still hold (:func:`settle_window`); ``horizon = duration + settle``.
    scenarios : tuple of Manoeuvre
        A robust design's other systems (:mod:`tssopt.optimal.scenarios`): the same
        manoeuvre flown by each scenario's system from its initial state.
    factors : mapping
        Of a scenario: its factors on the nominal (empty for the nominal).
    margin : bool
        Of a scenario: a corner of ``optimize.uncertainty``, which the design must fly
        (its constraints hold) but the objective does not count.
    reel_rate, reel_lag : float
        Of a scenario: the reel's speed over the commanded and its lag [rad of θ]
        (:class:`~tssopt.laws.ReeledLaw`); 1 and 0 for the nominal.
    """

    system: SystemParameters
    start_lengths: np.ndarray
    final_lengths: np.ndarray
    theta_start: float
    duration: float
    horizon: float
    spin_rate: float
    initial_state: np.ndarray
    baseline_state: np.ndarray
    gains: Mapping[str, float]
    offset_radius: np.ndarray
    initial_rates: np.ndarray
    saturation: float = 0.9
    time_constant: float = 0.0
    settle: float = 0.0
    scenarios: tuple = ()
    factors: Mapping[str, float] = dataclasses.field(default_factory=dict)
    margin: bool = False
    reel_rate: float = 1.0
    reel_lag: float = 0.0

    @property
    def n_tethers(self) -> int:
        return self.system.n_tethers

    @property
    def mechanism_size(self) -> int:
        """Number of mechanism states: (a, c) of both ends of every tether if lagged, else 0."""
        return 4 * self.n_tethers if self.time_constant > 0 else 0

    @property
    def n_states(self) -> int:
        """Length of the extended state (x, w): the model's and the mechanism's."""
        return self.model.n_states + self.mechanism_size

    @property
    def initial_extended_state(self) -> np.ndarray:
        """(x0, w0): the initial state, the mechanism at its nominal position."""
        return np.concatenate((self.initial_state, np.zeros(self.mechanism_size)))

    @property
    def model(self) -> ArrayModel:
        """The symbolic model of the system (built once per process)."""
        return build(self.system)

    @property
    def layout(self) -> Layout:
        """Names of the chain quantities, inputs and parameters."""
        return self.model.layout

    @property
    def state_layout(self):
        """The model's own coordinates: the chain :class:`~tssopt.model.Layout`, or the node
        model's :class:`~tssopt.nodes.NodeLayout`."""
        return getattr(self.model, "nodes", self.model.layout)

    def inputs(self, lengths: tuple, gains: Mapping[str, float]) -> Inputs:
        """Model inputs with the given length laws and the feedback of eq. (17)."""
        return feedback_inputs(
            lengths,
            gains,
            self.system,
            saturation=self.saturation,
            time_constant=self.time_constant,
        )

    @property
    def exact_reel(self) -> bool:
        """Whether the reel follows its command exactly (the nominal's does)."""
        return self.reel_rate == 1.0 and self.reel_lag <= 0

    def reeled(self, laws: tuple) -> tuple:
        """The laws as this scenario's reel follows them (:class:`~tssopt.laws.ReeledLaw`:
        its speed factor and lag); the laws themselves for an exact reel."""
        if self.exact_reel:
            return tuple(laws)
        return tuple(
            ReeledLaw(
                law=law, start=self.theta_start, rate_factor=self.reel_rate, lag=self.reel_lag
            )
            for law in laws
        )

    def sine_laws(self) -> tuple:
        """The paper's sine law over the manoeuvre, per tether (the baseline and guess)."""
        return tuple(
            SineLaw(
                start_length=float(s),
                final_length=float(f),
                duration=self.duration / TWO_PI,
                start=self.theta_start / TWO_PI,
            )
            for s, f in zip(self.start_lengths, self.final_lengths, strict=True)
        )


def manoeuvre_of(problem: Problem, settings: OcpSettings) -> Manoeuvre:
    """The manoeuvre to optimise: the problem's sine laws, gains and initial spin."""
    laws = problem.inputs.lengths
    if any(isinstance(law, ReeledLaw) for law in laws):
        raise OptimizationError(
            "control.reel: tssopt solve designs the command of a reel that follows it; "
            "state the reel's errors in optimize.uncertainty (reel_rate, reel_lag_s) or "
            "optimize.scenarios, and simulate or replay with control.reel"
        )
    if not all(isinstance(law, SineLaw) for law in laws):
        raise OptimizationError(
            "tethers: tssopt solve needs a sine law on every tether (it defines the "
            "manoeuvre's lengths and duration and the baseline it is compared with)"
        )
    durations = {law.duration for law in laws}
    starts = {law.start for law in laws}
    if len(durations) > 1 or len(starts) > 1:
        raise OptimizationError(
            "tethers: the sine laws of all tethers must share orbits and start for tssopt solve"
        )
    start = TWO_PI * starts.pop()
    if not math.isclose(start, problem.theta_start, abs_tol=1e-12):
        raise OptimizationError(
            f"tethers[0].start: the manoeuvre must start with the run (simulate.start = "
            f"{problem.theta_start / TWO_PI:g} orbits)"
        )
    duration = TWO_PI * durations.pop()
    horizon = duration if settings.horizon is None else TWO_PI * settings.horizon
    if horizon < duration - 1e-12:
        raise OptimizationError(
            f"optimize.horizon: {horizon / TWO_PI:g} orbits is shorter than the manoeuvre "
            f"({duration / TWO_PI:g} orbits)"
        )
    if settings.free_duration and horizon > duration + 1e-12:
        raise OptimizationError(
            "optimize.horizon: with a free duration the window is the manoeuvre itself; "
            "leave horizon unset"
        )
    if horizon > duration + 1e-12:
        for key in ("final_rate", "final_acceleration"):
            if getattr(settings, key) not in (None, 0.0):
                raise OptimizationError(
                    f"optimize.boundary.{key}: {getattr(settings, key)!r}, but the length "
                    f"holds after the manoeuvre ({duration / TWO_PI:g} of "
                    f"{horizon / TWO_PI:g} orbits), so it must end at rest (0)"
                )
    gains = control_gains(problem.inputs)
    saturation = getattr(problem.inputs.offsets, "saturation", 0.9)
    time_constant = problem.offset_time_constant
    noisy = bool(settings.attitude_noise) or bool(settings.rate_noise)
    if noisy and settings.max_offset_speed is not None and time_constant == 0:
        raise OptimizationError(
            "optimize.constraints.max_offset_speed: with sensor noise (attitude_noise, "
            "rate_noise) an ideal mechanism would follow the noise at any speed; give the "
            "mechanism's lag, control.offset.time_constant (or time_constant_s)"
        )
    system = problem.system
    model = build(system)
    layout = model.layout
    # The profile starts at the satellites' separation rate: with the problem's
    # ``separation_rate: law`` (the paper's l'_j0 = l'_je) that is the sine law's own
    # initial rate, so the optimum and the baseline leave the same initial state.
    baseline_state = problem.initial_state()
    chain = np.asarray(model.chain(baseline_state)).ravel()
    separation = np.array([chain[layout.rate(layout.length(j))] for j in range(system.n_tethers)])
    if settings.initial_rate in ("law", "step"):  # "step": the reel's own start is free
        rates = separation
    else:
        rates = np.full(system.n_tethers, float(settings.initial_rate or 0.0))
    if layout.formulation == "chain":
        x0 = baseline_state.copy()
        for j in range(system.n_tethers):
            x0[layout.rate(layout.length(j))] = rates[j]
    elif np.array_equal(rates, separation):
        x0 = baseline_state.copy()
    else:
        x0 = problem.initial_state(separation_rates=rates)
    manoeuvre = Manoeuvre(
        system=system,
        start_lengths=np.array([law.start_length for law in laws]),
        final_lengths=np.array([law.final_length for law in laws]),
        theta_start=start,
        duration=duration,
        horizon=horizon,
        spin_rate=problem.spin_rate,
        initial_state=x0,
        baseline_state=baseline_state,
        gains=gains,
        offset_radius=offset_radii(system),
        initial_rates=rates,
        saturation=saturation,
        time_constant=time_constant,
    )
    if not settings.free_duration:
        return manoeuvre
    settle = settle_window(manoeuvre, settings)
    return dataclasses.replace(manoeuvre, settle=settle, horizon=duration + settle)


SETTLE_ORBITS = (0.1, 0.5)
"""The default settle window's least and largest length [orbits] (:func:`settle_window`)."""


def settle_window(manoeuvre: Manoeuvre, settings: OcpSettings) -> float:
    """The window after a free duration's manoeuvre [rad]: ``optimize.settle``, or the default.

    The default is 0.1 orbit (the attitude's and the tether's transients after the stop).
    When angular momentum leaves the spin condition to the line's orientation at the stop
    (:func:`spin_screen` warns: the predicted |β'_f| is below (1 + m)√3), it is the time
    the line takes to turn half a revolution at that rate, so that it passes the local
    vertical, where the condition asks the most, at most 0.5 orbit (a slower line is
    refused or warned of). Above (1 + m)√3 the condition holds at every orientation
    after the stop (eq. 12), and no half turn is needed to check it.
    """
    if settings.settle is not None:
        return TWO_PI * settings.settle
    least, most = (TWO_PI * orbits for orbits in SETTLE_ORBITS)
    rate = abs(predicted_final_spin_rate(manoeuvre))
    if settings.spin_margin is None or spin_screen(manoeuvre, settings) is None:
        return least
    half_turn = math.pi / rate if rate > 0 else math.inf
    return float(min(max(half_turn, least), most))


def predicted_final_spin_rate(manoeuvre: Manoeuvre) -> float:
    """β' after the manoeuvre of a rigid spinning line that keeps its angular momentum.

    ``(1 + β_f') J_f = (1 + β0') J_s``, J the in-line moment of inertia of the point
    masses at the centre distances l0_j + (attachment lengths): eq. (10) for two bodies,
    eq. (9) for three, and the same law for any n. Strain, the satellites' own inertia and
    the gravity-gradient torque are left out (they change it by a few per cent here).
    """
    system = manoeuvre.system
    masses = np.asarray(system.masses, dtype=float)
    extra = np.asarray(system.offset_lengths, dtype=float)

    def inertia(lengths):
        positions = np.concatenate(([0.0], np.cumsum(np.asarray(lengths) + extra)))
        centre = np.dot(masses, positions) / masses.sum()
        return float(np.dot(masses, (positions - centre) ** 2))

    if system.massive:
        inertia = functools.partial(line_inertia, system)
    start, final = inertia(manoeuvre.start_lengths), inertia(manoeuvre.final_lengths)
    return (1.0 + manoeuvre.spin_rate) * start / final - 1.0


def line_inertia(system: SystemParameters, lengths) -> float:
    """In-line moment of inertia of a straight line with tethers of mass (eq. 10 extended).

    The satellites as point masses at the centre distances l0_j + (attachment lengths),
    each tether's deployed mass λ_j l0_j spread evenly between its attachment points, its
    stowed mass λ_j (L_j - l0_j) at the reeling satellite; strain and the satellites' own
    inertia left out. tests/test_tether_mass.py checks the final spin it predicts.
    """
    lengths = np.asarray(lengths, dtype=float)
    offsets = system.attachment_array[:, :, 1]  # b of each end: +r̂ near, -r̂ far
    positions = np.concatenate(([0.0], np.cumsum(lengths + system.offset_lengths)))
    masses = np.array(system.masses, dtype=float)
    density = np.asarray(system.tether_density)
    stowed = density * (np.asarray(system.tether_length) - lengths)
    reel_second = system.reel_at_second
    masses[:-1] += (1 - reel_second) * stowed
    masses[1:] += reel_second * stowed
    starts = positions[:-1] + np.abs(offsets[:, 0])
    ends = positions[1:] - np.abs(offsets[:, 1])
    deployed = density * lengths
    total = masses.sum() + deployed.sum()
    centre = (np.dot(masses, positions) + np.dot(deployed, 0.5 * (starts + ends))) / total
    tethers = np.sum(density * ((ends - centre) ** 3 - (starts - centre) ** 3) / 3)
    return float(np.dot(masses, (positions - centre) ** 2) + tethers)


def _spin_needed(settings: OcpSettings) -> float:
    """The least |β'| at the reel's stop that can keep the spin condition afterwards.

    With the reel stopped (a rigid line, circular orbit) β'' + 3 sin β cos β = 0 keeps
    C = β'² − 3 cos²β (eq. 12). The condition |β'| ≥ (1 + m) √3 |cos β| asks most at the
    local vertical, where β'² = C + 3: it holds for ever iff C ≥ 3((1 + m)² − 1). C is
    largest when the reel stops with the line horizontal (C = β'_f²), so |β'_f| below
    √(3((1 + m)² − 1)) cannot keep it whatever the line's orientation at the stop.
    """
    margin = settings.spin_margin
    return math.sqrt(3.0 * ((1.0 + margin) ** 2 - 1.0))


SPIN_REFUSAL_FACTOR = 2.0
"""A manoeuvre is refused when angular momentum leaves less than 1/2 of the least spin rate
that can keep the spin condition (:func:`spin_refusal`): a margin for what the rigid-line
estimate leaves out (strain, the satellites' inertia, the gravity-gradient torque during
the manoeuvre, an eccentric orbit), four times in the integral C's units."""


def spin_refusal(manoeuvre: Manoeuvre, settings: OcpSettings) -> str | None:
    """Why angular momentum rules the spin condition out after the manoeuvre (or None).

    Refused (before any solve) when the predicted |β'_f| is below 1/``SPIN_REFUSAL_FACTOR``
    of :func:`_spin_needed`; nearer, :func:`spin_screen` warns and the solve tries.
    """
    if settings.spin_margin is None:
        return None
    predicted = predicted_final_spin_rate(manoeuvre)
    needed = _spin_needed(settings)
    if SPIN_REFUSAL_FACTOR * abs(predicted) >= needed:
        return None
    return (
        f"optimize.constraints.spin_margin = {settings.spin_margin:g}: angular momentum "
        f"leaves beta' = {predicted:.3g} after the manoeuvre (eq. 9/10, rigid tethers), "
        f"less than 1/{SPIN_REFUSAL_FACTOR:g} of the {needed:.3g} that keeps "
        f"(1 + spin_margin)·√3|cos β| once the reel stops (eq. 12, the line horizontal "
        "at the stop): the line cannot keep spinning; shorten the manoeuvre's change of "
        "length, spin faster at the start, or set spin_margin: null to design without it"
    )


def spin_screen(manoeuvre: Manoeuvre, settings: OcpSettings) -> str | None:
    """A warning when angular momentum leaves the spin condition to the line's orientation.

    With |β'_f| ≥ (1 + m)√3 the condition holds after the stop at any orientation
    (C ≥ 3((1 + m)² − 1), :func:`_spin_needed`); below it only if the reel stops with the
    line near the local horizontal (where β' is slowest, so C largest), and below
    :func:`_spin_needed` at none.
    """
    if settings.spin_margin is None:
        return None
    predicted = abs(predicted_final_spin_rate(manoeuvre))
    required = float(spin_threshold(0.0, settings.spin_margin))
    if predicted >= required:
        return None
    needed = _spin_needed(settings)
    rate = f"angular momentum predicts beta' = {predicted_final_spin_rate(manoeuvre):.3g}"
    if predicted < needed:
        return (
            f"{rate} after the manoeuvre (eq. 9/10, rigid tethers), below the {needed:.3g} "
            "that keeps the spin constraint after the reel stops at any orientation "
            "(eq. 12): expect it infeasible"
        )
    # cos²β_f ≤ (β'² − C_needed)/3: the stop within this angle of the local horizontal.
    largest_cos = math.sqrt((predicted**2 - needed**2) / 3.0)
    angle = 90.0 - math.degrees(math.acos(min(largest_cos, 1.0)))
    return (
        f"{rate} after the manoeuvre (eq. 9/10, rigid tethers), below the {required:.3g} "
        f"= (1 + spin_margin)·√3 of the local vertical: the spin constraint then holds "
        f"after the reel stops only if the line is within {angle:.3g} deg of the local "
        "horizontal at the stop (eq. 12)"
    )
