"""What a design optimises, under which limits, on which mesh: :class:`OcpSettings`.

The one translator and checker of a problem file's ``optimize:`` section
(:func:`settings_from_spec`): the schema (:mod:`tssopt.schema`) has checked types and
ranges; :class:`OcpSettings` checks every rule between its fields, naming the key of
the file that breaks it, so a settings object built in Python is checked the same way.
Every field is documented in ``docs/optimize.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tssopt.control import GAINS, OFFSET_GAINS, TENSION_GAINS
from tssopt.scales import ReferenceScales
from tssopt.schema import OptimizeSpec, ProblemError

__all__ = [
    "ANGLES",
    "DAMPED_FLOOR_GAINS",
    "DEFAULT_GAIN_BOUNDS",
    "GAINS",
    "GUESSES",
    "OBJECTIVE_TERMS",
    "OFFSET_GAINS",
    "SCENARIO_FACTORS",
    "TENSION_GAINS",
    "UNCERTAINTY_DEFAULTS",
    "OcpSettings",
    "OptimizationError",
    "default_gain_bounds",
    "settings_from_spec",
]

SCENARIO_FACTORS = (
    "EA",
    "masses",
    "inertias",
    "tether_density",
    "separation_rate",
    "spin_rate",
    "attitude_rates",
    "reel_rate",
    "reel_lag_s",
)
"""What a scenario of ``optimize.scenarios`` may change, each by a factor on the nominal:
every tether's EA, every satellite's mass and inertia, every tether's mass per length, the
initial separation rate, spin rate (β0') and attitude rates, the reel's speed over the
commanded; and ``reel_lag_s``, the reel's lag behind the command [s] (not a factor)."""

UNCERTAINTY_DEFAULTS = {
    "EA": 0.1,
    "tether_density": 0.05,
    "separation_rate": 0.01,
    "spin_rate": 0.01,
    "attitude_rates": 1.0,
    "reel_rate": 0.01,
    "reel_lag_s": 0.05,
}
"""``optimize.uncertainty``'s defaults, each a relative ± on the nominal (docs/optimize.md):
a polymer line's EA known to 10 % (load history, temperature, creep), its mass per length
to 5 %, relative navigation's separation and spin rates to 1 % (the initial state is
measured), the initial attitude rates from none to twice the nominal excitation, the
reel's speed loop tracking the commanded speed to 1 %; and its lag, 0.05 s (a speed loop
of about 3 Hz), one-sided, in seconds."""

OBJECTIVE_TERMS = ("attitude", "peak", "residual", "effort", "offset_motion", "time", "spin")
ANGLES = ("chi", "phi", "gamma", "eta")
GUESSES = ("sine", "smooth")
DEFAULT_GAIN_BOUNDS = {
    # Upper bounds ten times the paper's largest gains (Table 1: mu_alpha 0.2, nu_alpha 1,
    # mu_phi 0.05, nu_phi 5): stiffer feedback always helps in the model, so they stand for
    # the offset mechanism's authority and speed. The derivative gains keep a floor: the
    # stiff pitch and roll modes the feedback creates (100-500 rad/rad) must be damped
    # physically, not by the collocation scheme (an optimum with mu_phi = 0 relied on the
    # numerical damping of Radau collocation and rang on in re-simulation). State your
    # own in optimize.gains.
    "mu_alpha": (0.05, 2.0),
    "nu_alpha": (0.0, 10.0),
    "mu_phi": (0.01, 0.5),
    "nu_phi": (0.0, 50.0),
    "mu_l": (0.0, 100.0),
    "nu_l": (0.0, 100.0),
}
DAMPED_FLOOR_GAINS = ("mu_alpha", "mu_phi")
"""The derivative gains whose default floor a stated ``min_damping`` replaces."""


def default_gain_bounds(min_damping: float | None) -> dict[str, tuple[float, float]]:
    """The gain bounds a file that states none gets.

    The derivative gains' floors (μα 0.05, μφ 0.01) stand for a damping requirement the
    file did not state: without them an optimum can lean on the numerical damping of
    Radau collocation. A file that states ``min_damping`` imposes that requirement itself
    (on the least damped pitch or roll mode, :mod:`tssopt.optimal.modes`), so its floors
    are 0 and the requirement, not a default, sets how little rate feedback the design
    keeps. Measured on Fig. 5 with its 1 s mechanism and sensor noise: with the floor μα
    ends on it (0.05, warned); without it at 0.015, where the least damped mode meets
    min_damping + 0.01.

    Parameters
    ----------
    min_damping : float or None
        ``optimize.constraints.min_damping`` (0 or None: no requirement stated).

    Returns
    -------
    dict
        ``{gain: (low, high)}`` for every gain of eq. (17); ``optimize.gains`` overrides it.
    """
    bounds = dict(DEFAULT_GAIN_BOUNDS)
    if min_damping:
        bounds.update({name: (0.0, bounds[name][1]) for name in DAMPED_FLOOR_GAINS})
    return bounds


class OptimizationError(ValueError):
    """The problem cannot be optimised as stated (not an IPOPT failure)."""


@dataclass(frozen=True, kw_only=True)
class OcpSettings:
    """What is optimised, under which constraints, on which mesh, with which solver.

    Every field is documented in ``docs/optimize.md`` (the ``optimize:`` section of a
    problem file). Rates and accelerations are per radian of true anomaly; angles in
    radians; ``horizon`` and ``duration_bounds`` in orbits. The mechanism's and the
    tether's limits are nondimensional (:class:`~tssopt.params.ReferenceScales`):
    ``max_offset_stroke`` the largest displacement of an attachment point from its
    nominal place [L_ref]; ``max_offset_speed`` its largest speed [L_ref Ω]; ``max_tension``
    [m2 L_ref Ω²]; ``max_reel_power`` the largest |T dl0/dt| [m2 L_ref² Ω³].
    ``attitude_noise`` [rad] and ``rate_noise`` [rad per unit of τ = Ω t] are the 1σ errors
    of the attitude and rate the offset law feeds back: the stroke and speed limits keep
    ``noise_sigmas`` σ of the motion they command in reserve
    (:func:`~tssopt.optimal.constraints.noise_reserves`). ``taut_backoff`` is not a file
    key: the solve sets it when a re-simulation went below the taut floor between
    collocation points, and the collocation then keeps the strain (or the tension)
    ``min_strain + taut_backoff`` (``min_tension + taut_backoff``) at its points, while the
    re-simulation is still checked against the floor itself.

    Raises
    ------
    ValueError
        One line per broken rule, each naming the ``optimize.`` key of the file.
    """

    free_profile: bool = True
    free_offset_gains: bool = False
    free_tension_gains: bool = False
    free_duration: bool = False
    weights: Mapping[str, float] = field(default_factory=lambda: {"attitude": 1.0})
    attitude_weights: Mapping[str, float] = field(
        default_factory=lambda: dict.fromkeys(ANGLES, 1.0)
    )
    target_spin_rate: float | None = None
    min_strain: float | None = 1e-6
    min_tension: float | None = None
    taut_backoff: float = 0.0
    spin_margin: float | None = 0.1
    max_rate: float | None = None
    max_acceleration: float | None = None
    max_jerk: float | None = None
    max_attitude: float | None = None
    max_offset_stroke: float | None = None
    max_offset_speed: float | None = None
    max_tension: float | None = None
    max_reel_power: float | None = None
    attitude_noise: float | None = None
    rate_noise: float | None = None
    noise_sigmas: float = 3.0
    min_damping: float | None = 0.0
    initial_rate: float | str | None = "law"
    initial_acceleration: float | None = 0.0
    final_rate: float | None = 0.0
    final_acceleration: float | None = 0.0
    duration_bounds: tuple[float, float] = (0.01, 2.0)
    gain_bounds: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: dict(DEFAULT_GAIN_BOUNDS)
    )
    horizon: float | None = None
    settle: float | None = None
    scenarios: tuple[Mapping[str, float], ...] = ()
    scenario_objective: str = "mean"
    uncertainty: Mapping[str, float] = field(default_factory=lambda: dict(UNCERTAINTY_DEFAULTS))
    margins: bool = False
    intervals: int = 100
    degree: int = 3
    points: str = "radau"
    grading: str = "spin"
    refine_tolerance: float = 1e-4
    refine_rounds: int = 6
    max_intervals: int = 1500
    jit: bool = True
    guess: str = "sine"
    verify_tether: bool | None = None
    ipopt: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        problems = self.problems()
        if problems:
            raise ValueError("\n".join(problems))

    @property
    def free_gains(self) -> tuple[str, ...]:
        """The gains the NLP optimises, in the order of ``GAINS``."""
        return tuple(
            name
            for name in GAINS
            if (name in OFFSET_GAINS and self.free_offset_gains)
            or (name in TENSION_GAINS and self.free_tension_gains)
        )

    def _scenario_problems(self) -> list[str]:
        """What is wrong with the scenarios, by key (``optimize.scenarios.cases[k].KEY``),
        and with the uncertainty (``optimize.uncertainty.KEY``)."""
        problems = []
        for key, value in self.uncertainty.items():
            where = f"optimize.uncertainty.{key}"
            if key not in UNCERTAINTY_DEFAULTS:
                allowed = ", ".join(UNCERTAINTY_DEFAULTS)
                problems.append(f"{where}: unknown; the uncertainty's keys are {allowed}")
            elif key in ("attitude_rates", "reel_lag_s"):
                if not (math.isfinite(value) and value >= 0):
                    unit = "s" if key == "reel_lag_s" else "(relative)"
                    problems.append(f"{where}: {value!r} must be >= 0 {unit}")
            elif not (math.isfinite(value) and 0 <= value < 1):
                problems.append(f"{where}: {value!r} must be a relative error in [0, 1)")
        for number, scenario in enumerate(self.scenarios):
            for key, value in scenario.items():
                where = f"optimize.scenarios.cases[{number}].{key}"
                if key not in SCENARIO_FACTORS:
                    allowed = ", ".join(SCENARIO_FACTORS)
                    problems.append(f"{where}: unknown; a scenario's factors are {allowed}")
                elif key == "reel_lag_s":
                    if not (math.isfinite(value) and value >= 0):
                        problems.append(f"{where}: {value!r} must be a lag >= 0 s")
                elif not (math.isfinite(value) and value > 0):
                    problems.append(f"{where}: {value!r} must be a factor > 0 on the nominal")
        if self.scenario_objective not in ("mean", "worst"):
            problems.append(
                f"optimize.scenarios.objective: {self.scenario_objective!r}; allowed: mean, worst"
            )
        if self.scenarios and self.weights.get("peak"):
            problems.append(
                "optimize.objective.peak: not with scenarios (each scenario has its own peak); "
                "weigh attitude instead"
            )
        return problems

    def problems(self) -> list[str]:
        """Every rule between the fields that these settings break, by file key."""
        problems = []
        for name, weight in self.weights.items():
            if name not in OBJECTIVE_TERMS:
                allowed = ", ".join(OBJECTIVE_TERMS)
                problems.append(f"optimize.objective.{name}: unknown term; allowed: {allowed}")
            elif weight < 0:
                problems.append(f"optimize.objective.{name}: {weight!r} must be >= 0")
        for name in ("attitude_noise", "rate_noise"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0):
                problems.append(f"optimize.constraints.{name}: {value!r} must be >= 0")
        if not (math.isfinite(self.noise_sigmas) and self.noise_sigmas > 0):
            problems.append(f"optimize.constraints.noise_sigmas: {self.noise_sigmas!r} must be > 0")
        noisy = bool(self.attitude_noise) or bool(self.rate_noise)
        if noisy and self.max_offset_stroke is None and self.max_offset_speed is None:
            problems.append(
                "optimize.constraints: sensor noise (attitude_noise, rate_noise) is kept in "
                "reserve in the offset stroke and speed limits; give max_offset_stroke or "
                "max_offset_speed"
            )
        if not any(self.weights.values()):
            problems.append("optimize.objective: every weight is zero; give at least one term")
        if self.weights.get("spin") and self.target_spin_rate is None:
            problems.append("optimize.target_spin_rate: required by the spin objective term")
        if self.weights.get("time") and not self.free_duration:
            problems.append("optimize.objective.time: needs 'duration' in optimize.free")
        if self.settle is not None and not self.free_duration:
            problems.append(
                f"optimize.settle: {self.settle!r} orbits, but the duration is fixed: its "
                "window runs on to optimize.horizon (settle is the window after a free "
                "duration's manoeuvre)"
            )
        if self.settle is not None and not (math.isfinite(self.settle) and self.settle >= 0):
            problems.append(f"optimize.settle: {self.settle!r} must be >= 0 orbits")
        problems += self._scenario_problems()
        if self.free_duration and not self.free_profile:
            problems.append(
                "optimize.free: a free duration needs a free profile (add 'profile' to free)"
            )
        unknown = set(self.attitude_weights) - set(ANGLES)
        if unknown:
            problems.append(
                f"optimize.attitude_weights: unknown angle(s) {', '.join(sorted(unknown))}; "
                f"allowed: {', '.join(ANGLES)}"
            )
        for name, (low, high) in self.gain_bounds.items():
            if name not in GAINS:
                problems.append(f"optimize.gains.{name}: unknown gain; allowed: {', '.join(GAINS)}")
            elif low < 0:
                problems.append(f"optimize.gains.{name}: lower bound {low!r} must be >= 0")
            elif low > high:
                problems.append(f"optimize.gains.{name}: [{low!r}, {high!r}] needs low <= high")
        low, high = self.duration_bounds
        if low > high:
            problems.append(f"optimize.duration: min {low!r} exceeds max {high!r}")
        if self.min_strain is not None and self.min_tension is not None:
            problems.append("optimize.constraints: give min_strain or min_tension, not both")
        if self.points not in ("radau", "legendre"):
            problems.append(f"optimize.mesh.points: {self.points!r}; allowed: radau, legendre")
        if self.grading not in ("uniform", "spin"):
            problems.append(f"optimize.mesh.grading: {self.grading!r}; allowed: spin, uniform")
        return problems


def _guess_path(guess: str, base: Path | None) -> str:
    """``sine``, ``smooth``, or the profile file's path (relative to the problem file)."""
    if guess in GUESSES:
        return guess
    path = Path(guess)
    return str(path if path.is_absolute() or base is None else base / path)


def _start_gain_problems(settings: OcpSettings, start_gains: Mapping[str, float]) -> list[str]:
    """Free gains start from the problem's: they must lie within their bounds.

    IPOPT would move them into the bounds silently, away from the simulated guess (measured
    on Fig. 3, mu_phi = 0.001 below the floor 0.01: primal infeasibility 99 instead of 4 at
    the start, and no convergence).
    """
    problems = []
    for name in settings.free_gains:
        low, high = settings.gain_bounds[name]
        value = start_gains.get(name, 0.0)
        if not low <= value <= high:
            group = "offset" if name in OFFSET_GAINS else "tension"
            problems.append(
                f"control.{group}.{name} = {value:g} is where the optimisation starts, but "
                f"optimize.gains.{name} allows [{low:g}, {high:g}]: start inside the bounds "
                f"or state your own bounds (optimize.gains.{name}: [low, high])"
            )
    return problems


# optimize.constraints key -> (OcpSettings field, its SI twin, the ReferenceScales unit).
LIMIT_KEYS = {
    "max_offset_stroke": ("max_offset_stroke_m", "length"),
    "max_offset_speed": ("max_offset_speed_m_s", "speed"),
    "max_tension": ("max_tension_N", "force"),
    "max_reel_power": ("max_reel_power_W", "power"),
}


def _noise(constraints, scales: ReferenceScales | None, problems: list) -> dict:
    """The sensors' 1σ errors: attitude [rad], rate [per unit τ], from either form of key."""
    noise = {"noise_sigmas": constraints.noise_sigmas}
    pairs = {"attitude_noise": "attitude_noise_deg", "rate_noise": "rate_noise_deg_s"}
    for key, si_key in pairs.items():
        value, si_value = getattr(constraints, key), getattr(constraints, si_key)
        if value is not None and si_value is not None:
            problems.append(f"optimize.constraints: give {key} or {si_key}, not both")
        elif si_value is not None and key == "attitude_noise":
            value = math.radians(si_value)
        elif si_value is not None:
            if scales is None:
                problems.append(
                    f"optimize.constraints.{si_key}: SI units need the problem's physical "
                    f"scales (system.physical or system.scales); or give {key} (rad per "
                    "unit of Ω t)"
                )
            else:
                value = math.radians(si_value) / scales.rate
        noise[key] = value
    return noise


def _limits(constraints, scales: ReferenceScales | None, problems: list) -> dict:
    """The mechanism's and the tether's limits, nondimensional, from either form of key."""
    limits = {}
    for key, (si_key, unit) in LIMIT_KEYS.items():
        value, si_value = getattr(constraints, key), getattr(constraints, si_key)
        if value is not None and si_value is not None:
            problems.append(f"optimize.constraints: give {key} or {si_key}, not both")
        elif si_value is not None:
            if scales is None:
                problems.append(
                    f"optimize.constraints.{si_key}: SI units need the problem's physical "
                    f"scales (system.physical or system.scales); or give {key} (nondimensional)"
                )
            else:
                value = si_value / getattr(scales, unit)
        limits[key] = value
    return limits


def settings_from_spec(
    spec: OptimizeSpec,
    *,
    orbits: float,
    start_gains: Mapping[str, float],
    base: Path | None = None,
    scales: ReferenceScales | None = None,
) -> OcpSettings:
    """The :class:`OcpSettings` of a validated ``optimize:`` section.

    Parameters
    ----------
    spec : OptimizeSpec
        The section, as the schema validated it.
    orbits : float
        The problem's run (``simulate.orbits``): the window when neither ``horizon`` nor
        a free duration says otherwise.
    start_gains : mapping
        The problem's gains of eq. (17), where free gains start.
    base : Path, optional
        The problem file's folder, for a relative profile file in ``guess``.
    scales : ReferenceScales, optional
        The problem's units, for limits given in SI units (None: the file stated none).

    Raises
    ------
    ProblemError
        One line per mistake, naming its key.
    """
    constraints, boundary = spec.constraints, spec.boundary

    def end(value):
        return None if value == "free" else value

    gain_bounds = default_gain_bounds(constraints.min_damping)
    gain_bounds.update({name: tuple(bounds) for name, bounds in spec.gains.items()})
    free = set(spec.free)
    problems = []
    if not free:
        # (OcpSettings with nothing free is the collocation of a given law: tests use it.)
        problems.append(
            "optimize.free: nothing to optimise; list any of profile, offset_gains, "
            "tension_gains, duration"
        )
    if "duration" in free and spec.horizon is not None:
        problems.append(
            "optimize.horizon: with a free duration the window is the manoeuvre and its "
            "settle (optimize.settle)"
        )
    horizon = spec.horizon
    if horizon is None and "duration" not in free:
        horizon = orbits
    guess = _guess_path(spec.guess, base) if "profile" in free else "sine"
    if guess not in GUESSES and not Path(guess).is_file():
        problems.append(
            f"optimize.guess: {spec.guess!r} is neither sine, smooth nor a readable profile file"
        )
    limits = _limits(constraints, scales, problems)
    noise = _noise(constraints, scales, problems)
    problems += solver_option_problems(spec.solver)
    try:
        settings = OcpSettings(
            **limits,
            **noise,
            free_profile="profile" in free,
            free_offset_gains="offset_gains" in free,
            free_tension_gains="tension_gains" in free,
            free_duration="duration" in free,
            weights=dict(spec.objective),
            attitude_weights=spec.attitude_weights.model_dump(),
            target_spin_rate=spec.target_spin_rate,
            min_strain=constraints.min_strain,
            min_tension=constraints.min_tension,
            spin_margin=constraints.spin_margin,
            max_rate=constraints.max_rate,
            max_acceleration=constraints.max_acceleration,
            max_jerk=constraints.max_jerk,
            min_damping=constraints.min_damping,
            max_attitude=math.radians(constraints.max_attitude_deg)
            if constraints.max_attitude_deg is not None
            else None,
            initial_rate=None if boundary.initial_rate == "free" else boundary.initial_rate,
            initial_acceleration=end(boundary.initial_acceleration),
            final_rate=end(boundary.final_rate),
            final_acceleration=end(boundary.final_acceleration),
            duration_bounds=(spec.duration.min, spec.duration.max),
            gain_bounds=gain_bounds,
            horizon=horizon,
            settle=spec.settle,
            scenarios=_scenarios(spec.scenarios, problems),
            uncertainty=_uncertainty(spec.uncertainty),
            margins=spec.uncertainty is not None and spec.uncertainty.design,
            scenario_objective=spec.scenarios.objective if spec.scenarios else "mean",
            intervals=spec.mesh.intervals,
            degree=spec.mesh.degree,
            points=spec.mesh.points,
            grading=spec.mesh.grading,
            refine_tolerance=spec.refine.tolerance,
            refine_rounds=spec.refine.rounds,
            max_intervals=spec.refine.max_intervals,
            guess=guess,
            verify_tether=spec.verify_tether,
            ipopt=dict(spec.solver),
        )
    except ValueError as error:
        raise ProblemError(problems + str(error).splitlines()) from None
    problems += _start_gain_problems(settings, start_gains)
    if problems:
        raise ProblemError(problems)
    return settings


def _uncertainty(spec) -> dict[str, float]:
    """``optimize.uncertainty``'s relative errors, the defaults for keys it leaves out."""
    stated = {} if spec is None else spec.model_dump(exclude={"design"}, exclude_none=True)
    return {**UNCERTAINTY_DEFAULTS, **stated}


def _scenarios(spec, problems: list[str]) -> tuple[dict[str, float], ...]:
    """The scenarios of ``optimize.scenarios``: its cases, then its samples (seeded)."""
    if spec is None:
        return ()
    cases = [dict(case) for case in spec.cases or ()]
    if spec.cases is not None and not spec.cases:
        problems.append("optimize.scenarios.cases: empty; give at least one scenario")
    if spec.samples is not None:
        unknown = sorted(set(spec.samples.parameters) - set(SCENARIO_FACTORS))
        for key in unknown:
            problems.append(
                f"optimize.scenarios.samples.parameters.{key}: unknown; a scenario's factors "
                f"are {', '.join(SCENARIO_FACTORS)}"
            )
        if not spec.samples.parameters:
            problems.append("optimize.scenarios.samples.parameters: empty; give a distribution")
        rng = np.random.default_rng(spec.samples.seed)
        for _ in range(spec.samples.count):
            case = {}
            for key, distribution in spec.samples.parameters.items():
                if distribution.distribution == "uniform":
                    case[key] = float(rng.uniform(distribution.low, distribution.high))
                else:
                    case[key] = float(rng.normal(distribution.mean, distribution.std))
            cases.append(case)
    if spec.cases is None and spec.samples is None:
        problems.append("optimize.scenarios: give cases (a list) or samples (distributions)")
    return tuple(cases)


# Keys of optimize.solver that tssopt reads itself; every other key is an IPOPT option.
SOLVER_KEYS = ("linear_solver", "hsl_library", "expand", "exact_derivatives")


def ipopt_option(key: str, value) -> tuple[str, object]:
    """The CasADi name and value of IPOPT option ``key`` as a problem file gives it.

    YAML reads yes/no as booleans, IPOPT wants the strings.
    """
    if isinstance(value, bool):
        value = "yes" if value else "no"
    return (key if key.startswith("ipopt.") else f"ipopt.{key}"), value


def solver_option_problems(solver: Mapping[str, object]) -> list[str]:
    """Every option of ``optimize.solver`` that IPOPT refuses, by key and reason.

    Each is handed to IPOPT on a one-variable problem: an unknown name, a wrong type
    (``max_iter: lots``) or a value outside its list is bad input, found before solving.
    """
    import casadi as ca

    from tssopt.compiled import captured_output

    problems = []
    x = ca.SX.sym("x")
    quiet = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False}
    for key, value in solver.items():
        if key in SOLVER_KEYS:
            continue
        name, value = ipopt_option(key, value)
        try:
            with captured_output():
                check = ca.nlpsol(
                    "option_check", "ipopt", {"x": x, "f": x**2}, {**quiet, name: value}
                )
                check(x0=0.0)
        except RuntimeError as error:
            reason = str(error).strip().splitlines()[-1]
            if "type mismatch" in reason:
                reason = "wrong type of value"
            elif "Invalid options" in reason or "No such" in reason:
                reason = "IPOPT refuses it (unknown option or value not allowed)"
            problems.append(f"optimize.solver.{key}: {value!r}: {reason}")
    return problems
