"""``tssopt solve``: optimise a deployment/retrieval, verify it by re-simulation, compare.

:func:`optimize` takes a :class:`~tssopt.problem.Problem` whose tethers follow the
paper's sine law (the manoeuvre and the baseline) and an
:class:`~tssopt.ocp.OcpSettings`, and

1. simulates the baseline (the sine law with the problem's gains) with IDAS;
2. builds the initial guess from an IDAS run (the sine law by default, or a smooth
   step, or a profile file) and a mesh graded by the baseline's spin rate;
3. solves the collocation NLP with IPOPT, estimates each interval's local error by
   integrating the model across it from its collocation start state
   (:func:`~tssopt.ocp.interval_errors`), refines the mesh where it is above the
   tolerance and re-solves from the previous solution, up to a limit;
4. replays the optimal profile (exactly: piecewise cubic) and gains through
   :func:`~tssopt.simulate.simulate` with the full model and the same feedback, and
   reports the largest state difference from the collocation solution and whether
   every constraint holds in the re-simulation between the collocation points;
5. evaluates the objective's terms for the optimum and for the baseline on the same
   window, and the usual metrics of both over the problem's horizon.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import simpson, trapezoid

from tssopt import ocp
from tssopt.laws import PiecewiseCubicLaw, SineLaw, SmoothStepLaw
from tssopt.metrics import spin_margin, trajectory_metrics
from tssopt.model import build_model
from tssopt.problem import Problem
from tssopt.results import read_csv
from tssopt.simulate import sampled_trajectory, simulate
from tssopt.trajectory import Trajectory

__all__ = ["OptimizationError", "OptimizationReport", "manoeuvre_of", "optimize"]

TWO_PI = 2.0 * math.pi


class OptimizationError(ValueError):
    """The problem cannot be optimised as stated (not an IPOPT failure)."""


@dataclass
class OptimizationReport:
    """Everything ``tssopt solve`` writes."""

    status: str
    message: str
    settings: ocp.OcpSettings
    manoeuvre: ocp.Manoeuvre
    result: ocp.CollocationResult
    rounds: list = field(default_factory=list)
    collocation: Trajectory | None = None
    optimal: Trajectory | None = None
    baseline: Trajectory | None = None
    terms: dict = field(default_factory=dict)
    weighted: dict = field(default_factory=dict)
    reference: dict = field(default_factory=dict)
    verification: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    timing: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status in ("optimal", "acceptable")


def problem_gains(problem: Problem) -> dict[str, float]:
    """The six gains of eq. (17) in the problem (0 for a controller it does not use)."""
    gains = {name: 0.0 for name in ocp.GAINS}
    gains.update(getattr(problem.inputs.offsets, "gains", {}))
    gains.update(getattr(problem.inputs.tension, "gains", {}))
    return gains


def manoeuvre_of(problem: Problem, settings: ocp.OcpSettings) -> ocp.Manoeuvre:
    """The manoeuvre to optimise: the problem's sine laws, gains and initial spin."""
    laws = problem.inputs.lengths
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
    gains = problem_gains(problem)
    saturation = getattr(problem.inputs.offsets, "saturation", 0.9)
    system = problem.system
    layout = build_model(system.n_bodies).layout
    # The profile starts at the satellites' separation rate: with the problem's
    # ``separation_rate: law`` (the paper's l'_j0 = l'_je) that is the sine law's own
    # initial rate, so the optimum and the baseline leave the same initial state.
    x0 = problem.initial_state()
    if settings.initial_rate == "law":
        rates = np.array([x0[layout.rate(layout.length(j))] for j in range(system.n_tethers)])
    else:
        rates = np.full(system.n_tethers, float(settings.initial_rate or 0.0))
    for j in range(system.n_tethers):
        x0[layout.rate(layout.length(j))] = rates[j]
    return ocp.Manoeuvre(
        system=system,
        start_lengths=np.array([law.start_length for law in laws]),
        final_lengths=np.array([law.final_length for law in laws]),
        theta_start=start,
        duration=duration,
        horizon=horizon,
        spin_rate=problem.spin_rate,
        initial_state=x0,
        gains=gains,
        offset_radius=np.linalg.norm(system.attachment_array[:, 0, :], axis=1),
        initial_rates=rates,
        saturation=saturation,
    )


# --- guesses -------------------------------------------------------------------------------
def _profile_from_laws(laws, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(profile at θ as (points, 3 nt), a function giving the jerk at θ)."""
    columns = []
    for law in laws:
        length, rate, acceleration, _ = law.derivatives(theta)
        columns += [length, rate, acceleration]
    return np.column_stack(columns)


def _jerk_of_laws(laws, mesh: ocp.Mesh, window: float, theta_start: float) -> np.ndarray:
    middle = theta_start + 0.5 * (mesh.breakpoints[:-1] + mesh.breakpoints[1:]) * window
    return np.column_stack([law.derivatives(middle)[3] for law in laws])


def _file_laws(path: Path, n_tethers: int) -> tuple:
    columns = read_csv(path)
    theta = columns["theta"] if "theta" in columns else TWO_PI * columns["orbits"]
    theta, unique = np.unique(theta, return_index=True)
    laws = []
    for j in range(1, n_tethers + 1):
        try:
            length = columns[f"l0_{j}"][unique]
            rate = columns[f"dl0_{j}"][unique]
            acceleration = columns[f"ddl0_{j}"][unique]
        except KeyError as error:
            raise OptimizationError(
                f"optimize.guess: {path} lacks column {error.args[0]} (needs l0_j, dl0_j, ddl0_j)"
            ) from None
        jerk = np.diff(acceleration) / np.diff(theta)
        laws.append(
            PiecewiseCubicLaw(
                mesh=theta, length=length, rate=rate, acceleration=acceleration, jerk=jerk
            )
        )
    return tuple(laws)


def _guess_laws(kind, manoeuvre: ocp.Manoeuvre) -> tuple:
    """The guess's length law per tether: the sine law, the smooth step, or a file's."""
    sines = manoeuvre.sine_laws()
    if kind == "sine":
        return sines
    if kind == "smooth":
        smooth = tuple(
            SmoothStepLaw(
                start_length=law.start_length,
                final_length=law.final_length,
                duration=law.duration,
                start=law.start,
                initial_rate=float(rate),
            )
            for law, rate in zip(sines, manoeuvre.initial_rates, strict=True)
        )
        return smooth
    return _file_laws(Path(kind), manoeuvre.n_tethers)


def _initial_guess(
    kind, manoeuvre, settings, mesh, baseline_state, reference_terms
) -> tuple[dict, np.ndarray]:
    """A guess dict and its points, from an IDAS run of the guess law on exactly them."""
    laws = _guess_laws(kind, manoeuvre)
    inputs = manoeuvre.inputs(laws, manoeuvre.gains)
    theta = ocp.transcription_points(manoeuvre, settings, mesh)
    unique, inverse = np.unique(theta, return_inverse=True)
    # The sine law starts at its own commanded rate (the paper's l'_j0 = l'_je).
    start = baseline_state if kind == "sine" else manoeuvre.initial_state
    trajectory = simulate(manoeuvre.system, start, unique, inputs=inputs)
    if not trajectory.success:
        raise OptimizationError(
            f"optimize.guess: the IDAS run of the guess failed: {trajectory.message}"
        )
    states = trajectory.states[inverse]
    profile = _profile_from_laws(laws, theta)
    jerk = _jerk_of_laws(laws, mesh, manoeuvre.horizon, manoeuvre.theta_start)
    guess = ocp.make_guess(
        manoeuvre,
        settings,
        mesh,
        theta,
        states,
        profile,
        jerk,
        manoeuvre.gains,
        duration=manoeuvre.duration,
        reference_terms=reference_terms,
    )
    return guess, theta


def _warm_guess(result: ocp.CollocationResult, manoeuvre, settings, mesh, reference_terms) -> dict:
    """The next round's guess: the last optimum replayed onto the refined mesh's points.

    The replay (CVODES through the compiled interval integrator,
    :func:`tssopt.ocp.restarted_states` with ``chained``) is dynamically consistent, so
    only the discretisation error of the new mesh remains. Measured on Fig. 4, IPOPT
    iterations of rounds 2-5: 15, 27, 15, 16 (an IDAS replay: 15, 15, 14, 16; restarting
    each old interval from its collocation state, consistent only within intervals:
    15, 16, 25, 46). Fig. 5: 6 per round with any of the three.
    """
    window = result.duration if settings.free_duration else manoeuvre.horizon
    theta = ocp.transcription_points(manoeuvre, settings, mesh, window)
    old = result.mesh.breakpoints
    place = (theta - manoeuvre.theta_start) / window
    k = np.clip(np.searchsorted(old, place, side="right") - 1, 0, result.mesh.intervals - 1)
    fraction = np.clip((place - old[k]) / (old[k + 1] - old[k]), 0.0, 1.0)
    states = ocp.restarted_states(result, manoeuvre, settings, k, fraction, chained=True)
    laws = result.profile_laws()
    profile = _profile_from_laws(laws, theta)
    middle = 0.5 * (mesh.breakpoints[:-1] + mesh.breakpoints[1:])
    k_mid = np.clip(np.searchsorted(old, middle, side="right") - 1, 0, result.mesh.intervals - 1)
    return ocp.make_guess(
        manoeuvre,
        settings,
        mesh,
        theta,
        states,
        profile,
        result.jerk[k_mid],
        result.gains,
        duration=result.duration,
        reference_terms=reference_terms,
    )


# --- objective terms of a simulated run ----------------------------------------------------
def trajectory_terms(
    trajectory: Trajectory,
    manoeuvre: ocp.Manoeuvre,
    settings: ocp.OcpSettings,
    gains,
    window: float,
    effort: float,
) -> dict:
    """The objective's terms evaluated on a simulated run over [θ_start, θ_start + window].

    The integrals use the trapezoidal rule on the run's samples (which include the window's
    end); ``effort`` (∫ jerk² dθ) is computed from the profile itself.
    """
    layout = trajectory.layout
    end = manoeuvre.theta_start + window
    inside = trajectory.theta <= end + 1e-9
    theta = trajectory.theta[inside]
    states = trajectory.states[inside]
    profile = np.zeros((theta.size, 3 * layout.n_tethers))
    for j in range(layout.n_tethers):
        profile[:, 3 * j] = trajectory.input(f"l0_{j + 1}")[inside]
        profile[:, 3 * j + 1] = trajectory.input(f"dl0_{j + 1}")[inside]
    point = ocp._point_function(manoeuvre, settings).map(theta.size)
    transform = ocp.relative_coordinates(layout)
    gain_vector = np.array([gains[name] for name in ocp.GAINS])
    outputs = point(
        theta[None, :],
        transform @ states.T,
        trajectory.accelerations[inside].T,
        profile.T,
        np.repeat(gain_vector[:, None], theta.size, axis=1),
    )
    attitude = np.asarray(outputs[5]).ravel()
    motion = np.asarray(outputs[6]).ravel()
    last = transform @ states[-1]
    residual = 0.0
    for i in range(layout.n_bodies):
        for name in ("alpha", "phi", "gamma"):
            residual += last[layout.rate(getattr(layout, name)(i))] ** 2
    for j in range(layout.n_tethers):
        residual += last[layout.rate(layout.eta(j))] ** 2
        residual += (states[-1][layout.rate(layout.length(j))] - profile[-1, 3 * j + 1]) ** 2
    spin = 0.0
    if settings.target_spin_rate is not None:
        spin = sum(
            (states[-1][layout.rate(layout.beta(j))] - settings.target_spin_rate) ** 2
            for j in range(layout.n_tethers)
        )
    selected = [
        index
        for index, name in ocp.attitude_components(layout)
        if settings.attitude_weights.get(name, 0.0) > 0
    ]
    relative = transform @ states.T
    peak = float(np.max(np.abs(relative[selected]))) if selected else 0.0
    # Trapezoids: the samples are not evenly spaced (collocation points are merged in).
    return {
        "attitude": float(trapezoid(attitude, x=theta)),
        "peak": peak,
        "residual": float(residual),
        "effort": float(effort),
        "offset_motion": float(trapezoid(motion, x=theta)),
        "time": window / TWO_PI,
        "spin": float(spin),
    }


def _weighted(terms: dict, settings: ocp.OcpSettings, reference: dict) -> float:
    total = 0.0
    for name, weight in settings.weights.items():
        if weight:
            base = reference.get(name) or 1.0
            total += weight * terms[name] / (base if base > 0 else 1.0)
    return total


def minimum_jerk_effort(manoeuvre: ocp.Manoeuvre) -> float:
    """∫ jerk² dθ of the minimum-jerk rest-to-rest profiles: 720 Δ²/T⁵ per tether.

    The reference of the effort term. The sine law's own jerk integral is smaller but
    not comparable: its acceleration jumps to zero at its end, an impulse of jerk the
    integral does not see, which any profile that ends smoothly must spread out.
    """
    change = manoeuvre.final_lengths - manoeuvre.start_lengths
    return float(np.sum(720.0 * change**2 / manoeuvre.duration**5))


def _profile_effort(result: ocp.CollocationResult) -> float:
    widths = np.diff(result.mesh_theta)
    return float(np.sum(widths[:, None] * result.jerk**2))


# --- verification ------------------------------------------------------------------------------
def _verify(
    result: ocp.CollocationResult,
    collocation: Trajectory,
    optimal: Trajectory,
    manoeuvre: ocp.Manoeuvre,
    settings: ocp.OcpSettings,
) -> dict:
    """Collocation against re-simulation, and the constraints between collocation points."""
    layout = optimal.layout
    position = {t: k for k, t in enumerate(optimal.theta)}
    rows = [position[t] for t in collocation.theta if t in position]
    # Compared in relative coordinates (χ, not α = χ + β), each state over its largest
    # magnitude in the collocation solution (at least 1e-6).
    transform = ocp.relative_coordinates(layout)
    simulated = optimal.states[rows] @ transform.T
    colocated = collocation.states[: len(rows)] @ transform.T
    scale = np.maximum(np.max(np.abs(colocated), axis=0), 1e-6)
    absolute = np.abs(simulated - colocated)
    difference = absolute / scale
    worst = np.unravel_index(np.argmax(difference), difference.shape)
    names = ocp.relative_state_names(layout)
    window_end = manoeuvre.theta_start + (
        result.duration if settings.free_duration else manoeuvre.horizon
    )
    inside = optimal.theta <= window_end + 1e-9
    checks = {}
    for j in range(layout.n_tethers):
        strain = optimal.outputs["strain"][inside, j]
        tension = optimal.outputs["tension"][inside, j]
        if settings.min_tension is not None:
            slack = tension - settings.min_tension
            tolerance = 1e-2 * max(settings.min_tension, 1e-12)
        else:
            bound = settings.min_strain if settings.min_strain is not None else 0.0
            slack = strain - bound
            tolerance = 1e-2 * max(bound, 1e-9)
        k = int(np.argmin(slack))
        checks[f"taut_{j + 1}"] = {
            "min_slack": float(slack[k]),
            "theta": float(optimal.theta[inside][k]),
            "tolerance": tolerance,
            "holds": bool(slack[k] >= -tolerance),
        }
        if settings.spin_margin is not None:
            beta = optimal.state(f"beta_{j + 1}")[inside]
            rate = optimal.state(f"dbeta_{j + 1}")[inside]
            factor = 1 + settings.spin_margin
            slack = rate - factor * math.sqrt(3) * np.abs(np.cos(beta))
            k = int(np.argmin(slack))
            tolerance = 1e-3 * math.sqrt(3)
            checks[f"spin_{j + 1}"] = {
                "min_slack": float(slack[k]),
                "theta": float(optimal.theta[inside][k]),
                "tolerance": tolerance,
                "holds": bool(slack[k] >= -tolerance),
                "min_plain_spin_margin": float(spin_margin(beta, rate).min()),
            }
    if settings.max_attitude is not None:
        columns = optimal.columns()
        peak = 0.0
        for i in range(1, layout.n_bodies + 1):
            for name in ("chi", "phi", "gamma"):
                peak = max(peak, float(np.max(np.abs(columns[f"{name}_{i}"][inside]))))
        for j in range(1, layout.n_tethers + 1):
            peak = max(peak, float(np.max(np.abs(columns[f"eta_{j}"][inside]))))
        tolerance = 1e-2 * settings.max_attitude
        checks["attitude"] = {
            "min_slack": settings.max_attitude - peak,
            "tolerance": tolerance,
            "holds": bool(peak <= settings.max_attitude + tolerance),
        }
    return {
        "max_state_difference": float(difference[worst]),
        "max_state_difference_absolute": float(absolute[worst]),
        "max_state_difference_state": names[worst[1]],
        "max_state_difference_theta": float(collocation.theta[worst[0]]),
        "state_difference_note": "largest |re-simulated - collocation| over the collocation "
        "points, per state over its largest magnitude there (at least 1e-6), in relative "
        "coordinates (chi = alpha - beta)",
        "resimulation_status": optimal.status,
        "constraints": checks,
        "constraints_hold": all(c["holds"] for c in checks.values()),
        "samples": int(inside.sum()),
    }


def predicted_final_spin_rate(manoeuvre: ocp.Manoeuvre) -> float:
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

    start, final = inertia(manoeuvre.start_lengths), inertia(manoeuvre.final_lengths)
    return (1.0 + manoeuvre.spin_rate) * start / final - 1.0


def _spin_screen(manoeuvre: ocp.Manoeuvre, settings: ocp.OcpSettings) -> str | None:
    """A warning when angular momentum alone rules out the spin constraint at the end."""
    if settings.spin_margin is None:
        return None
    predicted = predicted_final_spin_rate(manoeuvre)
    required = (1 + settings.spin_margin) * math.sqrt(3.0)
    if predicted >= required:
        return None
    return (
        f"angular momentum predicts beta' = {predicted:.3g} after the manoeuvre (eq. 9/10, "
        f"rigid tethers), below the (1 + spin_margin)·√3 = {required:.3g} the spin "
        "constraint needs once the line passes the local vertical: expect it infeasible"
    )


def _failure_message(result: ocp.CollocationResult) -> str:
    if not result.constraint_margins:
        return f"IPOPT: {result.status}"
    name = min(result.constraint_margins, key=result.constraint_margins.get)
    if result.constraint_margins[name] < 0:
        return f"IPOPT: {result.status}; {result.worst[name]['message']}"
    return f"IPOPT: {result.status} (no path constraint violated at its last iterate)"


# --- the whole solve ----------------------------------------------------------------------------
def optimize(
    problem: Problem,
    settings: ocp.OcpSettings,
    *,
    guess: str = "sine",
    verbose: bool = False,
    log: Callable[[str], None] = lambda message: None,
) -> OptimizationReport:
    """Optimise the problem's manoeuvre; see the module docstring for the steps."""
    started = time.perf_counter()
    manoeuvre = manoeuvre_of(problem, settings)
    system = problem.system
    baseline_inputs = problem.inputs
    baseline_state = problem.initial_state()
    horizon_end = max(problem.theta()[-1], manoeuvre.theta_start + manoeuvre.horizon)
    samples = max(problem.samples_per_orbit, 200)
    count = max(2, round((horizon_end - problem.theta_start) / TWO_PI * samples) + 1)
    comparison = np.linspace(problem.theta_start, horizon_end, count)
    comparison = np.union1d(comparison, [manoeuvre.theta_start + manoeuvre.horizon])
    log(f"baseline: sine law with the problem's gains, {comparison.size} samples")
    baseline = simulate(
        system, baseline_state, comparison, inputs=baseline_inputs, options=problem.options
    )
    window = manoeuvre.horizon
    theta = manoeuvre.theta_start + np.linspace(0.0, manoeuvre.duration, 4001)
    sine_effort = float(
        sum(simpson(law.derivatives(theta)[3] ** 2, x=theta) for law in manoeuvre.sine_laws())
    )
    baseline_terms = trajectory_terms(
        baseline, manoeuvre, settings, manoeuvre.gains, window, sine_effort
    )
    reference = dict(baseline_terms, effort=minimum_jerk_effort(manoeuvre))
    in_window = baseline.theta <= manoeuvre.theta_start + manoeuvre.horizon + 1e-9
    fraction = (baseline.theta[in_window] - manoeuvre.theta_start) / manoeuvre.horizon
    rates = np.abs(
        baseline.states[in_window][
            :, [baseline.layout.rate(baseline.layout.beta(j)) for j in range(system.n_tethers)]
        ]
    ).max(axis=1)
    mesh = ocp.initial_mesh(manoeuvre, settings, (fraction, rates))
    source = guess if guess in ("sine", "smooth") else "file's"
    log(f"initial guess: IDAS run of the {source} profile on {mesh.intervals} intervals")
    current, _ = _initial_guess(guess, manoeuvre, settings, mesh, baseline_state, reference)
    rounds, warnings = [], []
    screen = _spin_screen(manoeuvre, settings)
    if screen is not None:
        warnings.append(screen)
        log(f"warning: {screen}")
    result = None
    for round_number in range(settings.refine_rounds + 1):
        log(f"round {round_number + 1}: {mesh.intervals} intervals, degree {settings.degree}")
        result, _, solver_warnings = ocp.solve_collocation(
            manoeuvre, settings, mesh, current, verbose=verbose, warm_start=round_number > 0
        )
        warnings += [w for w in solver_warnings if w not in warnings]
        checked = time.perf_counter()
        try:
            errors = ocp.interval_errors(result, manoeuvre, settings)
        except RuntimeError as error:  # CVODES gave up on an interval: keep this round
            errors = np.full(mesh.intervals, np.nan)
            stop = (
                "mesh refinement stopped: the interval-error check failed "
                f"({ocp.error_line(error)})"
            )
            warnings.append(stop)
            log(f"warning: {stop}")
        result.interval_errors = errors
        rounds.append(
            {
                "intervals": mesh.intervals,
                "status": result.status,
                "iterations": result.iterations,
                "solve_time_s": result.solve_time,
                # IPOPT's own split: NLP function and derivative evaluations; the rest of
                # solve_time_s is IPOPT itself, mostly the KKT factorisations.
                "function_time_s": sum(
                    float(result.stats.get(f"t_wall_{name}", 0.0))
                    for name in ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
                ),
                "build_time_s": result.build_time,
                "interval_error_time_s": time.perf_counter() - checked,
                "max_interval_error": float(errors.max()),
                "objective": result.objective,
            }
        )
        log(
            f"  IPOPT {result.status} after {result.iterations} iterations "
            f"({result.solve_time:.1f} s); largest interval error {errors.max():.2e}"
        )
        if not result.success or not np.all(np.isfinite(errors)):
            break
        if errors.max() <= settings.refine_tolerance:
            break
        last_round = round_number == settings.refine_rounds
        if last_round or mesh.intervals >= settings.max_intervals:
            warnings.append(
                f"mesh refinement stopped at the {'round' if last_round else 'interval'} "
                f"limit with a largest interval error of {errors.max():.2e} "
                f"(tolerance {settings.refine_tolerance:.1e})"
            )
            break
        mesh = ocp.refine_mesh(
            mesh, errors, settings.refine_tolerance, settings.degree, settings.max_intervals
        )
        try:
            current = _warm_guess(result, manoeuvre, settings, mesh, reference)
        except RuntimeError as error:  # the replay onto the new mesh failed: keep this round
            stop = (
                f"mesh refinement stopped: replaying the optimum failed ({ocp.error_line(error)})"
            )
            warnings.append(stop)
            log(f"warning: {stop}")
            break

    laws = result.profile_laws()
    optimal_inputs = manoeuvre.inputs(laws, result.gains)
    collocation_theta = np.unique(result.theta)
    collocation_states = result.states[np.unique(result.theta, return_index=True)[1]]
    collocation = sampled_trajectory(
        system,
        collocation_theta,
        collocation_states,
        optimal_inputs,
        status="success" if result.success else "failed",
        message=result.status,
    )
    log("verification: re-simulating the optimum with IDAS")
    verified = time.perf_counter()
    window = result.duration if settings.free_duration else manoeuvre.horizon
    replay_end = max(horizon_end, manoeuvre.theta_start + window)
    replay_theta = np.union1d(
        np.linspace(problem.theta_start, replay_end, count), collocation_theta
    )
    optimal = simulate(
        system,
        manoeuvre.initial_state,
        replay_theta,
        inputs=optimal_inputs,
        options=problem.options,
    )
    verification = _verify(result, collocation, optimal, manoeuvre, settings)
    verified = time.perf_counter() - verified
    terms = {
        "optimal_collocation": dict(result.objective_terms),
        "optimal": trajectory_terms(
            optimal, manoeuvre, settings, result.gains, window, _profile_effort(result)
        ),
        "baseline": baseline_terms,
    }
    weighted = {name: _weighted(values, settings, reference) for name, values in terms.items()}
    if not result.success:
        status = "infeasible" if "Infeasible" in result.status else "failed"
        message = _failure_message(result)
    elif not verification["constraints_hold"]:
        status = "acceptable"
        failing = [k for k, c in verification["constraints"].items() if not c["holds"]]
        message = (
            f"IPOPT {result.status}, but the re-simulation violates {', '.join(failing)} between "
            "collocation points"
        )
    else:
        status = "optimal"
        message = (
            f"IPOPT {result.status}; objective {weighted['optimal']:.4g} against the sine law's "
            f"{weighted['baseline']:.4g} (re-simulated)"
        )
    return OptimizationReport(
        status=status,
        message=message,
        settings=settings,
        manoeuvre=manoeuvre,
        result=result,
        rounds=rounds,
        collocation=collocation,
        optimal=optimal,
        baseline=baseline,
        terms=terms,
        weighted=weighted,
        reference=reference,
        verification=verification,
        warnings=warnings,
        timing={
            "total_s": time.perf_counter() - started,
            "ipopt_s": sum(r["solve_time_s"] for r in rounds),
            "function_evaluations_s": sum(r["function_time_s"] for r in rounds),
            "build_s": sum(r["build_time_s"] for r in rounds),
            "interval_errors_s": sum(r["interval_error_time_s"] for r in rounds),
            "verification_s": verified,
        },
    )


def metrics_side_by_side(report: OptimizationReport) -> dict:
    """trajectory_metrics of the optimum and of the baseline."""
    return {
        "optimal": trajectory_metrics(report.optimal),
        "baseline": trajectory_metrics(report.baseline),
    }


def _check_start_gains(problem: Problem, spec, gain_bounds) -> None:
    """Free gains start from the problem's: they must lie within their bounds.

    IPOPT would move them into the bounds silently, away from the simulated guess (measured
    on Fig. 3, mu_phi = 0.001 below the floor 0.01: primal infeasibility 99 instead of 4 at
    the start, and no convergence).
    """
    free = []
    if "offset_gains" in spec.free:
        free += [("offset", name) for name in ocp.OFFSET_GAINS]
    if "tension_gains" in spec.free:
        free += [("tension", name) for name in ocp.TENSION_GAINS]
    gains = problem_gains(problem)
    problems = []
    for group, name in free:
        low, high = gain_bounds[name]
        value = gains[name]
        if not low <= value <= high:
            problems.append(
                f"control.{group}.{name} = {value:g} is where the optimisation starts, but "
                f"optimize.gains.{name} allows [{low:g}, {high:g}]: start inside the bounds "
                f"or state your own bounds (optimize.gains.{name}: [low, high])"
            )
    if problems:
        raise OptimizationError("; ".join(problems))


def settings_of(problem: Problem) -> tuple[ocp.OcpSettings, str]:
    """OcpSettings and the guess from the problem's ``optimize:`` section (validated)."""
    spec = problem.optimize
    if spec is None:
        raise OptimizationError("optimize: the problem file has no optimize section")
    constraints = spec.constraints
    boundary = spec.boundary

    def end(value):
        return None if value == "free" else value

    gain_bounds = dict(ocp.DEFAULT_GAIN_BOUNDS)
    gain_bounds.update({name: tuple(bounds) for name, bounds in spec.gains.items()})
    _check_start_gains(problem, spec, gain_bounds)
    horizon = spec.horizon
    if horizon is None and "duration" not in spec.free:
        horizon = problem.orbits
    guess = spec.guess
    if guess not in ("sine", "smooth"):
        path = Path(guess)
        guess = str(path if path.is_absolute() or problem.base is None else problem.base / path)
    if "profile" not in spec.free and "duration" in spec.free:
        raise OptimizationError(
            "optimize.free: a free duration needs a free profile (add 'profile' to free)"
        )
    if "profile" not in spec.free:
        guess = "sine"  # the problem's own law is the profile: gains only
    settings = ocp.OcpSettings(
        free_profile="profile" in spec.free,
        free_offset_gains="offset_gains" in spec.free,
        free_tension_gains="tension_gains" in spec.free,
        free_duration="duration" in spec.free,
        weights=dict(spec.objective),
        attitude_weights=spec.attitude_weights.model_dump(),
        target_spin_rate=spec.target_spin_rate,
        min_strain=constraints.min_strain,
        min_tension=constraints.min_tension,
        spin_margin=constraints.spin_margin,
        max_rate=constraints.max_rate,
        max_acceleration=constraints.max_acceleration,
        max_jerk=constraints.max_jerk,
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
        intervals=spec.mesh.intervals,
        degree=spec.mesh.degree,
        points=spec.mesh.points,
        grading=spec.mesh.grading,
        refine_tolerance=spec.refine.tolerance,
        refine_rounds=spec.refine.rounds,
        max_intervals=spec.refine.max_intervals,
        ipopt=dict(spec.solver),
    )
    return settings, guess


# --- writing the results ----------------------------------------------------------------------
SOLVE_FILES = (
    "profile.csv",
    "optimal.csv",
    "baseline.csv",
    "collocation.csv",
    "summary.json",
    "report.md",
)


def profile_columns(report: OptimizationReport) -> dict:
    """θ and every tether's l0, l0', l0" at the NLP points, and the jerk of their interval."""
    result = report.result
    theta = np.unique(result.theta)
    columns = {"theta": theta, "orbits": theta / TWO_PI}
    laws = result.profile_laws()
    for j, law in enumerate(laws, start=1):
        length, rate, acceleration, jerk = law.derivatives(theta)
        columns[f"l0_{j}"] = length
        columns[f"dl0_{j}"] = rate
        columns[f"ddl0_{j}"] = acceleration
        columns[f"dddl0_{j}"] = jerk
    return columns


def summary_of(report: OptimizationReport, problem: Problem) -> dict:
    """The JSON summary: status, solver, objective terms, gains, metrics, verification."""
    result = report.result
    return {
        "status": report.status,
        "message": report.message,
        "warnings": report.warnings,
        "ipopt": {
            "status": result.status,
            "iterations": sum(r["iterations"] for r in report.rounds),
            "time_s": report.timing["ipopt_s"],
            "rounds": report.rounds,
        },
        "timing_s": report.timing,
        "objective": {
            "weights": dict(report.settings.weights),
            "attitude_weights": dict(report.settings.attitude_weights),
            "weighted_total": report.weighted,
            "terms": report.terms,
            "reference": report.reference,
            "reference_note": "each weighted term is divided by its reference: the sine "
            "law's value, but for effort the minimum-jerk rest-to-rest profile's 720 Δ²/T⁵",
        },
        "gains": {"optimal": result.gains, "baseline": dict(report.manoeuvre.gains)},
        "duration_orbits": {
            "optimal": result.duration / TWO_PI,
            "baseline": report.manoeuvre.duration / TWO_PI,
        },
        "metrics": metrics_side_by_side(report),
        "verification": report.verification,
        "collocation_constraint_margins": result.constraint_margins,
        "mesh": {
            "intervals": result.mesh.intervals,
            "degree": report.settings.degree,
            "points": report.settings.points,
            "largest_interval_error": float(np.max(result.interval_errors))
            if result.interval_errors is not None
            else None,
        },
        "problem": problem.echo(),
    }


def write_solution(report: OptimizationReport, problem: Problem, directory: Path) -> list[Path]:
    """Write every file of ``tssopt solve`` into ``directory``."""
    from tssopt.plotting import plot_attitude, plot_profiles, plot_tethers, plt
    from tssopt.results import write_csv, write_json

    directory.mkdir(parents=True, exist_ok=True)
    written = [write_csv(directory / "profile.csv", profile_columns(report))]
    for name, trajectory in (
        ("optimal.csv", report.optimal),
        ("baseline.csv", report.baseline),
        ("collocation.csv", report.collocation),
    ):
        if trajectory is not None:
            written.append(write_csv(directory / name, trajectory.columns()))
    summary = summary_of(report, problem)
    written.append(write_json(directory / "summary.json", summary))
    labels = ["optimal (re-simulated)", "sine law"]
    runs = [report.optimal, report.baseline]
    figures = {
        "attitude.png": plot_attitude(runs, labels, title=f"{problem.name}: attitude"),
        "tethers.png": plot_tethers(runs, labels, title=f"{problem.name}: tethers"),
        "profile.png": plot_profiles(report, title=f"{problem.name}: length profiles"),
    }
    for name, figure in figures.items():
        figure.savefig(directory / name, dpi=110)
        plt.close(figure)
        written.append(directory / name)
    (directory / "report.md").write_text(_report_markdown(report, problem, summary))
    written.append(directory / "report.md")
    return written


def _report_markdown(report: OptimizationReport, problem: Problem, summary: dict) -> str:
    metrics = summary["metrics"]
    terms = report.terms
    lines = [
        f"# tssopt solve: {problem.name}",
        "",
        f"**{report.status}**: {report.message}",
        "",
    ]
    lines += [f"- warning: {warning}" for warning in report.warnings]
    lines += [
        "",
        "## Objective (re-simulated optimum against the sine law, same window)",
        "",
        "| term | weight | optimal (collocation) | optimal (re-simulated) | sine law |",
        "|---|---|---|---|---|",
    ]
    for name in ocp.OBJECTIVE_TERMS:
        lines.append(
            f"| {name} | {report.settings.weights.get(name, 0.0):g} | "
            f"{terms['optimal_collocation'].get(name, float('nan')):.4g} | "
            f"{terms['optimal'][name]:.4g} | {terms['baseline'][name]:.4g} |"
        )
    lines.append(
        f"| **weighted total** | | {report.weighted['optimal_collocation']:.4g} | "
        f"{report.weighted['optimal']:.4g} | {report.weighted['baseline']:.4g} |"
    )
    lines += ["", "## Peak attitude over the run [deg] (satellite 1, tether 1)", ""]
    lines += ["| | χ | φ | γ | η | min strain | min spin margin |", "|---|---|---|---|---|---|---|"]
    for label in ("optimal", "baseline"):
        satellite = metrics[label]["satellites"][0]["max_abs_deg"]
        tether = metrics[label]["tethers"][0]
        lines.append(
            f"| {label} | {satellite['chi']:.3g} | {satellite['phi']:.3g} | "
            f"{satellite['gamma']:.3g} | {tether['max_abs_eta_deg']:.3g} | "
            f"{tether['strain']['min']:.3g} | {tether['spin_margin_min']:.3g} |"
        )
    gains = summary["gains"]
    lines += ["", "## Gains", "", "| gain | optimal | baseline |", "|---|---|---|"]
    for name in ocp.GAINS:
        lines.append(f"| {name} | {gains['optimal'][name]:.4g} | {gains['baseline'][name]:.4g} |")
    verification = report.verification
    lines += [
        "",
        "## Verification by re-simulation (IDAS, full model, same feedback)",
        "",
        f"- largest state difference from the collocation solution: "
        f"{verification.get('max_state_difference', float('nan')):.3g} of its range "
        f"({verification.get('max_state_difference_state')}, θ = "
        f"{verification.get('max_state_difference_theta', float('nan')):.4g} rad)",
        f"- constraints hold between the collocation points: "
        f"{verification.get('constraints_hold')} ({verification.get('samples')} samples)",
    ]
    for name, check in verification.get("constraints", {}).items():
        lines.append(
            f"  - {name}: smallest slack {check['min_slack']:.3g} (tolerance "
            f"{check['tolerance']:.1g}): {'holds' if check['holds'] else 'VIOLATED'}"
        )
    lines += ["", "## Mesh", ""]
    for number, entry in enumerate(report.rounds, start=1):
        lines.append(
            f"- round {number}: {entry['intervals']} intervals, IPOPT {entry['status']} in "
            f"{entry['iterations']} iterations ({entry['solve_time_s']:.1f} s), largest "
            f"interval error {entry['max_interval_error']:.2e}"
        )
    lines += ["", "![profile](profile.png)", "", "![tethers](tethers.png)", ""]
    lines += ["![attitude](attitude.png)", ""]
    return "\n".join(lines)
