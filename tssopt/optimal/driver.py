"""``tssopt solve``'s driver: optimise a deployment/retrieval, verify it, compare.

:func:`optimize` takes a :class:`~tssopt.problem.Problem` whose tethers follow the
paper's sine law (the manoeuvre and the baseline) and its
:class:`~tssopt.optimal.settings.OcpSettings`, and

1. simulates the baseline (the sine law with the problem's gains) with IDAS;
2. builds the initial guess from an IDAS run (the sine law by default, or a smooth
   step, or a profile file) on a mesh graded by the baseline's spin rate;
3. solves the collocation NLP with IPOPT, estimates each interval's local error
   (:func:`~tssopt.optimal.refinement.interval_errors`), refines the mesh where it is
   above the tolerance and re-solves from the previous solution, up to a limit;
4. replays the optimal profile (exactly: piecewise cubic) and gains through IDAS with
   the full model and the same feedback (:mod:`tssopt.optimal.verification`);
5. evaluates the objective's terms for the optimum and for the baseline on the same
   window (:mod:`tssopt.optimal.terms`), and the usual metrics of both.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from tssopt.compiled import error_line
from tssopt.optimal.constraints import taut_bound
from tssopt.optimal.grid import Mesh, initial_mesh
from tssopt.optimal.guess import initial_guess, warm_guess
from tssopt.optimal.manoeuvre import Manoeuvre, manoeuvre_of, spin_screen
from tssopt.optimal.modes import damping_cut, least_damped_of_run, unresolved_oscillations
from tssopt.optimal.nlp import (
    CollocationResult,
    SolveInterrupted,
    attempt_settings,
    fallback_settings,
    solve_collocation,
)
from tssopt.optimal.physics import relative_state_names
from tssopt.optimal.refinement import (
    interval_ends,
    interval_error_components,
    prefetch_interval_integrator,
    refine_mesh,
)
from tssopt.optimal.screens import initial_state_refusals, reel_refusals, start_damping_screen
from tssopt.optimal.settings import GUESSES, OFFSET_GAINS, OcpSettings, OptimizationError
from tssopt.optimal.terms import (
    actuator_peaks,
    minimum_jerk_effort,
    profile_effort,
    sine_law_effort,
    trajectory_terms,
    weighted_total,
)
from tssopt.optimal.verification import (
    agreement,
    failing_taut_checks,
    taut_backoff,
    verify,
)
from tssopt.params import TWO_PI
from tssopt.simulate import sampled_trajectory, simulate
from tssopt.trajectory import Trajectory

if TYPE_CHECKING:
    from tssopt.problem import Problem

__all__ = ["OptimizationReport", "gains_at_bounds", "optimize"]


@dataclass(frozen=True, kw_only=True)
class OptimizationReport:
    """Everything ``tssopt solve`` writes."""

    status: str
    message: str
    settings: OcpSettings
    manoeuvre: Manoeuvre
    result: CollocationResult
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
    baseline_actuators: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status in ("optimal", "acceptable")


def optimize(
    problem: Problem,
    settings: OcpSettings | None = None,
    *,
    guess: str | None = None,
    verbose: bool = False,
    log: Callable[[str], None] = lambda message: None,
) -> OptimizationReport:
    """Optimise the problem's manoeuvre; see the module docstring for the steps.

    ``settings`` default to the problem's own (its ``optimize:`` section), ``guess`` to
    theirs.
    """
    started = time.perf_counter()
    settings = settings if settings is not None else problem.optimize
    if settings is None:
        raise OptimizationError("optimize: the problem file has no optimize section")
    guess = guess if guess is not None else settings.guess
    manoeuvre = manoeuvre_of(problem, settings)
    _refuse(reel_refusals(manoeuvre, settings))
    prefetch_interval_integrator(manoeuvre, settings)  # compiles beside what follows
    grid = _comparison_grid(problem, manoeuvre)
    samples = np.union1d(grid, [manoeuvre.theta_start + manoeuvre.horizon])
    log(f"baseline: sine law with the problem's gains, {samples.size} samples")
    baseline = simulate(
        problem.system,
        manoeuvre.baseline_state,
        samples,
        inputs=problem.inputs,
        options=problem.options,
    )
    baseline_terms = trajectory_terms(
        baseline,
        manoeuvre,
        settings,
        manoeuvre.gains,
        manoeuvre.horizon,
        sine_law_effort(manoeuvre),
    )
    _refuse(initial_state_refusals(baseline, manoeuvre, settings, problem.scales.force))
    reference = dict(baseline_terms, effort=minimum_jerk_effort(manoeuvre))
    mesh = initial_mesh(manoeuvre, settings, _spin_rates(baseline, manoeuvre))
    source = guess if guess in GUESSES else "file's"
    log(f"initial guess: IDAS run of the {source} profile on {mesh.intervals} intervals")
    first, _ = initial_guess(guess, manoeuvre, settings, mesh, reference)
    warnings = []
    screen = spin_screen(manoeuvre, settings)
    if screen is not None:
        warnings.append(screen)
        log(f"warning: {screen}")
    damping = start_damping_screen(baseline, manoeuvre, settings, problem.scales.rate)
    if damping is not None:
        warnings.append(damping["message"])
        log(f"warning: {damping['message']}")
    replays = {}  # the last replay the rounds made (of their last optimum, as a rule)

    def replay_of(candidate: CollocationResult) -> dict:
        log("verification: re-simulating the optimum with IDAS")
        begun = time.perf_counter()
        replay = _replay(problem, manoeuvre, settings, candidate, grid)
        spent = replays.get("time", 0.0) + time.perf_counter() - begun
        replays.update(result=candidate, replay=replay, time=spent)
        return replay[2]

    result, rounds, interrupted = _solve_rounds(
        manoeuvre, settings, mesh, first, reference, warnings, verbose, log, replay_of
    )
    if interrupted:
        log("interrupted: writing IPOPT's last iterate, not verified")
        terms = {"optimal_collocation": dict(result.objective_terms), "baseline": baseline_terms}
        return OptimizationReport(
            status="interrupted",
            message=f"interrupted during IPOPT (round {len(rounds)}, after "
            f"{result.iterations} iterations): its last iterate, not an optimum, not verified",
            settings=settings,
            manoeuvre=manoeuvre,
            result=result,
            rounds=rounds,
            collocation=_collocation_trajectory(manoeuvre, result),
            baseline=baseline,
            terms=terms,
            weighted={k: weighted_total(v, settings, reference) for k, v in terms.items()},
            reference=reference,
            warnings=warnings,
            timing=_timing(started, rounds, 0.0),
        )
    if replays.get("result") is not result:  # the rounds kept an earlier optimum
        replay_of(result)
    collocation, optimal, verification = replays["replay"]
    verified = replays["time"]
    window = result.window
    terms = {
        "optimal_collocation": dict(result.objective_terms),
        "optimal": trajectory_terms(
            optimal, manoeuvre, settings, result.gains, window, profile_effort(result)
        ),
        "baseline": baseline_terms,
    }
    weighted = {name: weighted_total(values, settings, reference) for name, values in terms.items()}
    warnings += gains_at_bounds(result.gains, settings)
    warnings += _backoff_warnings(rounds, verification, settings)
    baseline_actuators = actuator_peaks(
        baseline, manoeuvre, settings, manoeuvre.gains, manoeuvre.horizon
    )
    verification["agreement"] = agreement(
        terms, settings, reference, verification.get("actuators", {})
    )
    verification["agrees"] = all(row["agrees"] for row in verification["agreement"].values())
    verification["modes"] = {
        "optimal": _least_damped(problem, manoeuvre, optimal, optimal_inputs(manoeuvre, result)),
        "baseline": _least_damped(problem, manoeuvre, baseline, problem.inputs),
        "min_damping": settings.min_damping,
    }
    warnings += damping_warnings(verification["modes"])
    status, message = _status(result, verification, weighted)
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
        baseline_actuators=baseline_actuators,
        timing=_timing(started, rounds, verified),
    )


TRUST_FACTOR = 3.0
"""With a lagged mechanism each round's free offset gains stay within this factor of the
last round's (continuation in the gains: measured on Fig. 4, the first round otherwise
jumps to an unstable closed loop, least damping -0.25)."""


def gain_trust_region(manoeuvre: Manoeuvre, settings: OcpSettings, centre) -> dict:
    """Bounds of each free offset gain for a round: [g/3, 3 g] within optimize.gains.

    Only with a lagged mechanism (its closed loop can go unstable between two rounds); a
    gain at zero keeps its own bounds. Empty otherwise.
    """
    if not manoeuvre.mechanism_size:
        return {}
    box = {}
    for name in settings.free_gains:
        low, high = settings.gain_bounds[name]
        value = centre[name]
        if name in OFFSET_GAINS and value > 0:
            box[name] = (max(low, value / TRUST_FACTOR), min(high, value * TRUST_FACTOR))
    return box


def gains_meeting(gains: dict, cuts: list[dict], box: dict, settings: OcpSettings) -> dict:
    """The free gains nearest to ``gains`` (relatively) that meet every damping condition.

    Each condition (:func:`~tssopt.optimal.modes.damping_cut`) is linear in the free
    gains, Σ c_k g_k >= lower, and a new one is broken by the gains of the round that
    made it (that is why it was made). The next round's warm start replays these gains
    instead, so IPOPT starts where its conditions hold: min Σ ((g_k - g0_k)/g0_k)²
    subject to the conditions, within ``box`` (the next round's trust region) and
    optimize.gains. The gains unchanged if that small problem has no solution.
    """
    from scipy.optimize import minimize

    free = settings.free_gains
    start = np.array([gains[name] for name in free])
    scale = np.maximum(np.abs(start), 1e-6)
    bounds = [box.get(name, settings.gain_bounds[name]) for name in free]
    conditions = [
        {
            "type": "ineq",
            "fun": lambda r, c=cut: (
                sum(c["coefficients"].get(n, 0.0) * r[k] * scale[k] for k, n in enumerate(free))
                - c["lower"]
            ),
        }
        for cut in cuts
    ]
    found = minimize(
        lambda r: float(np.sum((r - start / scale) ** 2)),
        start / scale,
        method="SLSQP",
        bounds=[(low / s, high / s) for (low, high), s in zip(bounds, scale, strict=True)],
        constraints=conditions,
    )
    if not found.success or min(condition["fun"](found.x) for condition in conditions) < -1e-9:
        return dict(gains)
    return {**gains, **{name: float(found.x[k] * scale[k]) for k, name in enumerate(free)}}


def _on_trust_edge(value: float, edges: tuple, settings: OcpSettings, name: str) -> bool:
    """True when a gain ends on its trust region's edge where that is not its own bound."""
    bounds = settings.gain_bounds[name]
    for edge, bound in zip(edges, bounds, strict=True):
        own = abs(edge - bound) <= 1e-9 * max(1.0, abs(bound))
        if not own and abs(value - edge) <= 1e-6 * max(1.0, abs(edge)):
            return True
    return False


DAMPING_MARGIN = 0.01
"""What a damping condition asks beyond ``min_damping`` (the replay's modes differ a little)."""


def _damping_cut(manoeuvre: Manoeuvre, settings: OcpSettings, result: CollocationResult, box: dict):
    """A condition on the free offset gains when the round's closed loop is too little damped.

    The least damped pitch/roll mode of the collocation solution (at most 101 of its
    points), asked for as far as the next round's bounds (``box`` within optimize.gains)
    let the linearisation reach; None when it meets ``min_damping``, or no offset gain is
    free.
    """
    if not settings.min_damping or not settings.free_offset_gains:
        return None
    laws = result.profile_laws()
    return damping_cut(
        _collocation_trajectory(manoeuvre, result),
        lambda gains: manoeuvre.inputs(laws, gains),
        dict(result.gains),
        settings.free_gains,
        settings.min_damping + DAMPING_MARGIN,
        bounds={name: box.get(name, settings.gain_bounds[name]) for name in settings.free_gains},
    )


def optimal_inputs(manoeuvre: Manoeuvre, result: CollocationResult):
    """The model inputs of an optimum: its profile and gains with eq. (17)."""
    return manoeuvre.inputs(result.profile_laws(), result.gains)


def _least_damped(problem: Problem, manoeuvre: Manoeuvre, run: Trajectory, inputs) -> dict | None:
    """The least damped pitch or roll mode over a run's window (at most 101 samples)."""
    until = manoeuvre.theta_start + manoeuvre.horizon
    return least_damped_of_run(run, inputs, until=until, rate_unit=problem.scales.rate)


def _timing(started: float, rounds: list[dict], verification: float) -> dict:
    """Where the solve's time went, in seconds."""
    return {
        "total_s": time.perf_counter() - started,
        "ipopt_s": sum(r["solve_time_s"] for r in rounds),
        "function_evaluations_s": sum(r["function_time_s"] for r in rounds),
        "build_s": sum(r["build_time_s"] for r in rounds),
        "interval_errors_s": sum(r["interval_error_time_s"] for r in rounds),
        "verification_s": verification,
    }


def _refuse(refusals: list[str]) -> None:
    """What physics rules out is refused before the solve (tssopt solve: exit 2)."""
    if refusals:
        raise OptimizationError("infeasible before any solve: " + "; ".join(refusals))


def _comparison_grid(problem: Problem, manoeuvre: Manoeuvre) -> np.ndarray:
    """Even θ over the problem's run (at least the window), at least 200 per orbit."""
    horizon_end = max(problem.theta()[-1], manoeuvre.theta_start + manoeuvre.horizon)
    samples = max(problem.samples_per_orbit, 200)
    count = max(2, round((horizon_end - problem.theta_start) / TWO_PI * samples) + 1)
    return np.linspace(problem.theta_start, horizon_end, count)


def _spin_rates(baseline: Trajectory, manoeuvre: Manoeuvre) -> tuple[np.ndarray, np.ndarray]:
    """(place in the window, largest |β'|) of the baseline's samples: the mesh's grading."""
    in_window = baseline.theta <= manoeuvre.theta_start + manoeuvre.horizon + 1e-9
    fraction = (baseline.theta[in_window] - manoeuvre.theta_start) / manoeuvre.horizon
    layout = baseline.layout
    columns = [layout.rate(layout.beta(j)) for j in range(manoeuvre.n_tethers)]
    return fraction, np.abs(baseline.states[in_window][:, columns]).max(axis=1)


BACKOFF_ROUNDS = 2
"""Most rounds that raise the collocation's taut floor after a re-simulation went below it
(:func:`~tssopt.optimal.verification.taut_backoff`), beyond ``refine.rounds``."""


def _solve_rounds(
    manoeuvre,
    settings,
    mesh: Mesh,
    current: dict,
    reference,
    warnings,
    verbose,
    log,
    replay_of: Callable[[CollocationResult], dict] | None = None,
) -> tuple[CollocationResult, list[dict], bool]:
    """Solve, check every interval's error, refine and re-solve, up to the limits.

    When the rounds are done (refined to the tolerance or at a limit), ``replay_of``
    re-simulates the optimum and returns its verification; if the re-simulation goes
    below the taut floor between collocation points, the same mesh is solved again with
    the collocation's floor raised (at most ``BACKOFF_ROUNDS`` times, beyond the
    refinement's rounds). Returns the last round's result, every round's record and
    whether the user interrupted IPOPT (the result is then its last iterate).
    """
    rounds = []
    fallback_used = False
    previous = None  # the last round that converged
    cuts = []  # linear conditions on the gains that keep the closed loop damped
    box = gain_trust_region(manoeuvre, settings, manoeuvre.gains)  # this round's gains
    current["gain_box"] = box
    backoffs = 0  # rounds that raised the taut floor, each one more round than refinement's
    for round_number in itertools.count():
        log(f"round {round_number + 1}: {mesh.intervals} intervals, degree {settings.degree}")
        warm = round_number > 0
        try:
            result, _, solver_warnings = _attempt(manoeuvre, settings, mesh, current, warm, verbose)
            failed_attempt = None
            if not result.success and not fallback_used and result.status not in NO_FALLBACK:
                # Once per solve: the same round again with the other KKT regularisation.
                fallback_used = True
                settings, description = fallback_settings(settings)
                failed_attempt = result
                log(
                    f"  IPOPT {result.status} after {result.iterations} iterations "
                    f"({result.solve_time:.1f} s); fallback: {description}"
                )
                result, _, solver_warnings = _attempt(
                    manoeuvre, settings, mesh, current, warm, verbose
                )
                warnings.append(
                    f"round {round_number + 1}: IPOPT {failed_attempt.status} after "
                    f"{failed_attempt.iterations} iterations; the fallback ({description}) "
                    f"ended {result.status} after {result.iterations} more"
                )
        except SolveInterrupted as interruption:
            result = interruption.result
            rounds.append(_round_record(result, np.full(mesh.intervals, np.nan), 0.0))
            return result, rounds, True
        warnings += [w for w in solver_warnings if w not in warnings]
        if not result.success and previous is not None:
            # A refinement round that fails does not undo the round before it.
            rounds.append(
                _round_record(result, np.full(mesh.intervals, np.nan), 0.0, failed_attempt)
            )
            if settings.taut_backoff:  # a round that raised the taut floor failed
                rounds[-1]["taut_backoff"] = settings.taut_backoff
            _warn(
                warnings,
                log,
                f"mesh refinement stopped: round {round_number + 1} ({mesh.intervals} "
                f"intervals) ended {result.status}; the optimum of round {round_number} "
                f"({previous.mesh.intervals} intervals, largest interval error "
                f"{rounds[-2]['max_interval_error']:.2e} against the tolerance "
                f"{settings.refine_tolerance:.1e}) is kept",
            )
            return previous, rounds, False
        checked = time.perf_counter()
        last_round = round_number >= settings.refine_rounds + backoffs
        final = last_round or mesh.intervals >= settings.max_intervals
        # No round follows the last: its check runs alone, on both threads.
        local_ends, chain_ends = (
            (None, None) if final else _ends_or_none(result, manoeuvre, settings)
        )
        try:
            components = interval_error_components(result, manoeuvre, settings, ends=local_ends)
            errors = components.max(axis=1)
        except RuntimeError as error:  # CVODES gave up on an interval: keep this round
            components = None
            errors = np.full(mesh.intervals, np.nan)
            _warn(
                warnings,
                log,
                f"mesh refinement stopped: the interval-error check failed ({error_line(error)})",
            )
        rounds.append(_round_record(result, errors, time.perf_counter() - checked, failed_attempt))
        if settings.taut_backoff:  # this round's collocation held its tethers above the floor
            rounds[-1]["taut_backoff"] = settings.taut_backoff
        if components is not None:
            rounds[-1]["largest_error_at"] = _largest_error_at(manoeuvre, result, components)
        log(
            f"  IPOPT {result.status} after {result.iterations} iterations "
            f"({result.solve_time:.1f} s); largest interval error {errors.max():.2e}"
        )
        if not result.success or not np.all(np.isfinite(errors)):
            break
        previous = result
        following = gain_trust_region(manoeuvre, settings, result.gains)  # the next round's
        cut = _damping_cut(manoeuvre, settings, result, following)
        if cut is not None:
            cuts.append(cut)
            log(
                f"  least damping {cut['damping']:.3g} at θ = {cut['theta']:.4g} rad, below "
                f"{settings.min_damping + DAMPING_MARGIN:g} (min_damping + {DAMPING_MARGIN:g}): "
                "the next round asks the gains for "
                f"{cut['target']:.3g}{' (what their bounds allow)' if cut['partial'] else ''} "
                f"(condition {len(cuts)})"
            )
        resolved = errors.max() <= settings.refine_tolerance
        held = [
            name for name in box if _on_trust_edge(result.gains[name], box[name], settings, name)
        ]
        if held:
            log(f"  {', '.join(held)} at the edge of this round's trust region: it moves on")
        done = resolved and cut is None and not held
        backoff = None
        if (done or final) and replay_of is not None and backoffs < BACKOFF_ROUNDS:
            backoff = taut_backoff(replay_of(result), settings)
        if backoff is not None:  # the same mesh again, its taut floor raised
            backoffs += 1
            label, floor = taut_bound(settings)
            log(
                f"  the re-simulation goes below the taut floor between collocation points: "
                f"the next round keeps the collocation's {label} {backoff:.3g} above "
                f"{floor:g} (round {round_number + 2}, not counted in refine.rounds)"
            )
            settings = replace(settings, taut_backoff=backoff)
        elif done:
            break
        elif final:
            if not resolved:
                where = rounds[-1]["largest_error_at"]
                where["unresolved"] = unresolved_oscillations(
                    manoeuvre.system,
                    optimal_inputs(manoeuvre, result),
                    where["theta"],
                    result.states[result.interval_start_index[where["interval"]]],
                    where["width"],
                )
                warnings.append(
                    f"mesh refinement stopped at the {'round' if last_round else 'interval'} "
                    f"limit with a largest interval error of {errors.max():.2e} "
                    f"(tolerance {settings.refine_tolerance:.1e}), "
                    f"{error_place_words(where, result.gains['mu_l'])}"
                )
            if held:
                warnings.append(
                    f"the round limit came before {', '.join(held)} left the edge of the "
                    f"gains' trust region (x{TRUST_FACTOR:g} a round from the start): raise "
                    "optimize.refine.rounds"
                )
            if cut is not None and cut["damping"] < settings.min_damping:
                warnings.append(
                    f"the round limit came before the closed loop's damping reached "
                    f"optimize.constraints.min_damping = {settings.min_damping:g} "
                    f"({cut['damping']:.3g} at the last round)"
                )
            break
        if not resolved and backoff is None:  # a back-off round keeps the mesh
            mesh = refine_mesh(
                mesh, errors, settings.refine_tolerance, settings.degree, settings.max_intervals
            )
        start = result
        if cut is not None:  # start the next round where its conditions hold
            start = replace(result, gains=gains_meeting(result.gains, cuts, following, settings))
        try:
            replayed = chain_ends if start is result else None  # the gains changed: again
            current = warm_guess(start, manoeuvre, settings, mesh, reference, replayed)
            current["gain_cuts"] = list(cuts)
            current["gain_box"] = box = following
        except RuntimeError as error:  # the replay onto the new mesh failed: keep this round
            _warn(
                warnings,
                log,
                f"mesh refinement stopped: replaying the optimum failed ({error_line(error)})",
            )
            break
    return result, rounds, False


def _backoff_warnings(rounds: list[dict], verification: dict, settings: OcpSettings) -> list:
    """What the rounds that raised the taut floor did not achieve (nothing if they did)."""
    backoff = max((entry.get("taut_backoff", 0.0) for entry in rounds), default=0.0)
    failing = failing_taut_checks(verification)
    if not backoff or not failing:
        return []
    label, floor = taut_bound(settings)
    count = sum("taut_backoff" in entry for entry in rounds)
    return [
        f"the collocation's {label} floor, raised by up to {backoff:.3g} above {floor:g} in "
        f"{count} round{'s' if count > 1 else ''}, did not keep the re-simulation's "
        f"{', '.join(failing)} above {floor:g} between collocation points"
    ]


def _ends_or_none(result, manoeuvre, settings):
    """:func:`~tssopt.optimal.refinement.interval_ends` (the check's and the warm start's
    integrations at once), or (None, None) if CVODES gave up: the check and the replay
    then run apart, and the one that fails says so on its own."""
    try:
        return interval_ends(result, manoeuvre, settings)
    except RuntimeError:
        return None, None


def _attempt(manoeuvre, settings, mesh, current, warm: bool, verbose: bool):
    """One IPOPT solve of a round, within its iteration budget."""
    return solve_collocation(
        manoeuvre,
        attempt_settings(settings, warm_start=warm),
        mesh,
        current,
        verbose=verbose,
        warm_start=warm,
    )


# IPOPT's verdict that the constraints cannot hold: retrying the same NLP will not help.
NO_FALLBACK = ("Infeasible_Problem_Detected", "User_Requested_Stop")


def _warn(warnings: list, log: Callable[[str], None], message: str) -> None:
    warnings.append(message)
    log(f"warning: {message}")


def _largest_error_at(manoeuvre: Manoeuvre, result: CollocationResult, components) -> dict:
    """Where a round's largest interval error is: the interval, its θ and width, the
    component (relative coordinates) and that component's error."""
    interval, component = np.unravel_index(np.argmax(components), components.shape)
    names = relative_state_names(manoeuvre.layout, manoeuvre.mechanism_size)
    return {
        "interval": int(interval),
        "theta": float(result.mesh_theta[interval]),
        "width": float(result.mesh_theta[interval + 1] - result.mesh_theta[interval]),
        "component": names[component],
        "error": float(components[interval, component]),
    }


def error_place_words(where: dict, mu_l: float = 0.0) -> str:
    """The place of the largest interval error in words, with the oscillations that the
    interval there neither resolves nor damps (:func:`unresolved_oscillations`); ``mu_l``
    is the design's reel loop gain (control.tension.mu_l)."""
    words = (
        f"in {where['component']} at θ = {where['theta']:.4g} rad (an interval of "
        f"{where['width']:.3g} rad)"
    )
    modes = where.get("unresolved") or []
    if modes:
        words += "; there " + ", ".join(
            f"an oscillation at {m['oscillation']:.4g} rad per rad of θ ({_damping_words(m)}, "
            f"mostly {' and '.join(m['components'])}) runs {m['per_interval']:.2g}x faster than "
            "the interval resolves"
            for m in modes[:2]
        )
        words += (
            ": collocation damps what the model keeps, so smaller intervals are needed "
            "wherever it rings (a damped oscillation dies out, an undamped one rings to the "
            "window's end)"
        )
        if any(name.lstrip("d").startswith("l_") for m in modes[:2] for name in m["components"]):
            # Measured with nu_l = 0.002: the ideal mechanism's Fig. 5 went from 2.7e-4 to
            # 8.0e-5 (its 1e-4 tolerance) with mu_l = 10, to the same objective; with the
            # 1 s lagged mechanism Fig. 5 stopped at 1.7e-3 with mu_l = 10 and reached
            # 9.9e-5 with 60, Fig. 4 1.7e-4 with 30 and 9.9e-5 with 60 (docs/optimize.md,
            # "Known limits"). A fact, not a cure.
            if mu_l > 0:
                words += (
                    f"; the reel's tension loop (control.tension.mu_l = {mu_l:g}) damps a "
                    "tether's axial vibration by ζ = μl / (2 m_red ω): a stronger loop "
                    "shortens its ringing, 1/(ζω) rad"
                )
            else:
                words += (
                    "; a tether's axial vibration is damped by the reel's tension loop, "
                    "control.tension.mu_l (ζ = μl / (2 m_red ω)), with which refinement "
                    "reached its tolerance on Fig. 5 and Fig. 4 (retrieve_e005.yaml, "
                    "retrieve3.yaml: μl = 60)"
                )
    return words


def _damping_words(mode: dict) -> str:
    """ζ in words: "undamped" below 1e-3 (a frozen-θ eigenvalue's ±1e-5 is not a growth)."""
    return "undamped" if abs(mode["damping"]) < 1e-3 else f"ζ = {mode['damping']:.2g}"


def _round_record(
    result: CollocationResult,
    errors: np.ndarray,
    check_time: float,
    failed_attempt: CollocationResult | None = None,
) -> dict:
    """One round's figures; a round that needed the fallback counts both attempts'
    iterations and time, and says what failed first."""
    before = failed_attempt
    attempts = [result] if before is None else [before, result]
    return {
        "intervals": result.mesh.intervals,
        "status": result.status,
        "iterations": result.iterations + (before.iterations if before else 0),
        "solve_time_s": result.solve_time + (before.solve_time if before else 0.0),
        "fallback": None
        if before is None
        else {"first_status": before.status, "first_iterations": before.iterations},
        # IPOPT's own split: NLP function and derivative evaluations; the rest of
        # solve_time_s is IPOPT itself, mostly the KKT factorisations.
        "function_time_s": sum(
            float(attempt.stats.get(f"t_wall_{name}", 0.0))
            for attempt in attempts
            for name in ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
        ),
        "build_time_s": sum(attempt.build_time for attempt in attempts),
        "interval_error_time_s": check_time,
        "max_interval_error": float(errors.max()),
        "objective": result.objective,
    }


def _replay(problem, manoeuvre, settings, result, grid) -> tuple[Trajectory, Trajectory, dict]:
    """(the collocation solution as a trajectory, its IDAS replay, their verification)."""
    collocation = _collocation_trajectory(manoeuvre, result)
    unique = collocation.theta
    window = result.window
    replay_end = max(grid[-1], manoeuvre.theta_start + window)
    replay_theta = np.union1d(np.linspace(problem.theta_start, replay_end, grid.size), unique)
    optimal = simulate(
        problem.system,
        manoeuvre.initial_state,
        replay_theta,
        inputs=optimal_inputs(manoeuvre, result),
        options=problem.options,
    )
    return collocation, optimal, verify(result, collocation, optimal, manoeuvre, settings)


def _collocation_trajectory(manoeuvre: Manoeuvre, result: CollocationResult) -> Trajectory:
    """The collocation solution at its distinct points, with the model's outputs there."""
    unique, first = np.unique(result.theta, return_index=True)
    nx = manoeuvre.layout.n_states
    return sampled_trajectory(
        manoeuvre.system,
        unique,
        result.states[first, :nx],
        optimal_inputs(manoeuvre, result),
        mechanism=result.states[first, nx:],
        status="success" if result.success else "failed",
        message=result.status,
    )


def _status(result: CollocationResult, verification: dict, weighted: dict) -> tuple[str, str]:
    """The solve's status and its one-line message."""
    if not result.success:
        status = "infeasible" if "Infeasible" in result.status else "failed"
        return status, _failure_message(result)
    if not verification["constraints_hold"]:
        failing = [k for k, c in verification["constraints"].items() if not c["holds"]]
        return "acceptable", (
            f"IPOPT {result.status}, but the re-simulation violates {', '.join(failing)} between "
            "collocation points"
        )
    modes = verification.get("modes", {})
    least = modes.get("optimal")
    if least is not None and modes.get("min_damping") is not None:
        if least["damping"] < modes["min_damping"]:
            return "acceptable", (
                f"IPOPT {result.status}, but the closed loop has a {_mode_words(least)} at "
                f"θ = {least['theta']:.4g} rad, below optimize.constraints.min_damping = "
                f"{modes['min_damping']:g}"
            )
    if not verification["agrees"]:
        differing = [
            f"{name} ({row['collocation']:.3g} against {row['resimulated']:.3g} re-simulated)"
            for name, row in verification["agreement"].items()
            if not row["agrees"]
        ]
        return "acceptable", (
            f"IPOPT {result.status}, but collocation and re-simulation differ: "
            + "; ".join(differing)
        )
    return "optimal", (
        f"IPOPT {result.status}; objective {weighted['optimal']:.4g} against the sine law's "
        f"{weighted['baseline']:.4g} (re-simulated)"
    )


LIGHT_DAMPING = 0.1
"""Below this damping ratio a pitch or roll mode is reported as lightly damped."""


def _mode_words(mode: dict) -> str:
    """'lightly damped pitch/roll mode: damping 0.04, period 26 s' and the like."""
    if mode["oscillation"] == 0:
        kind = "diverging" if mode["damping"] < 0 else "slow"
        return f"{kind} pitch/roll mode (real, {mode['rate']:.3g} rad per rad)"
    kind = "unstable" if mode["damping"] < 0 else "lightly damped"
    period = mode.get("period_s")
    return (
        f"{kind} pitch/roll mode: damping {mode['damping']:.3g}, "
        f"{mode['oscillation']:.4g} rad per rad"
        + (f", period {period:.3g} s" if period is not None else "")
    )


def damping_warnings(modes: dict) -> list[str]:
    """A warning for each design whose least damped pitch/roll mode is lightly damped."""
    warnings = []
    for name, label in (("optimal", "the optimum"), ("baseline", "the sine law")):
        mode = modes.get(name)
        if mode is not None and mode["damping"] < LIGHT_DAMPING:
            warnings.append(
                f"{label}'s closed loop has a {_mode_words(mode)} at θ = {mode['theta']:.4g} "
                f"rad (optimize.constraints.min_damping = {modes.get('min_damping')} makes "
                "its damping a condition of the design)"
            )
    return warnings


def gains_at_bounds(gains: dict, settings: OcpSettings) -> list[str]:
    """A warning for every free gain that ended on a bound of ``optimize.gains``.

    Such a gain is set by the number the user typed, not by the physics: state the
    mechanism's limits (``optimize.constraints``) that make stiffer feedback costly.
    """
    warnings = []
    for name in settings.free_gains:
        value = gains[name]
        for side, bound in zip(("lower", "upper"), settings.gain_bounds[name], strict=True):
            if abs(value - bound) <= 1e-6 * max(1.0, abs(bound)):
                warnings.append(
                    f"gain {name} = {value:.6g} is at its {side} bound (optimize.gains.{name}): "
                    "the bound sets it, not the design; state the mechanism's limits "
                    "(optimize.constraints.max_offset_speed, max_offset_stroke) or other bounds"
                )
    return warnings


def _failure_message(result: CollocationResult) -> str:
    if not result.constraint_margins:
        return f"IPOPT: {result.status}"
    name = min(result.constraint_margins, key=result.constraint_margins.get)
    if result.constraint_margins[name] < 0:
        return f"IPOPT: {result.status}; {result.worst[name]['message']}"
    return f"IPOPT: {result.status} (no path constraint violated at its last iterate)"
