"""``tssopt solve``'s driver: optimise a deployment/retrieval, verify it, compare.

:func:`optimize` takes a :class:`~tssopt.problem.Problem` whose tethers follow the
paper's sine law (the manoeuvre and the baseline) and its
:class:`~tssopt.ocp_settings.OcpSettings`, and

1. refuses what the reel's limits or the initial state rule out (:mod:`~tssopt.optimal.screens`);
2. simulates the baseline (the sine law with the problem's gains) with IDAS;
3. builds the initial guess from an IDAS run (the sine law by default, or a smooth
   step, or a profile file) on a mesh graded by the baseline's spin rate;
4. solves the collocation NLP with IPOPT in rounds of mesh refinement
   (:mod:`~tssopt.optimal.rounds`);
5. replays the optimal profile (exactly: piecewise cubic) and gains through IDAS with
   the full model and the same feedback (:mod:`tssopt.optimal.verification`), and a
   design on massless tethers on the tethers with their mass too
   (:mod:`tssopt.optimal.tether_check`);
6. evaluates the objective's terms for the optimum and for the baseline on the same
   window (:mod:`tssopt.optimal.terms`), the closed loop's damping and the status
   (:mod:`tssopt.optimal.messages`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tssopt.ocp_settings import GUESSES, OcpSettings, OptimizationError
from tssopt.optimal.continuation import collocation_trajectory, optimal_inputs
from tssopt.optimal.grid import initial_mesh
from tssopt.optimal.guess import initial_guess, scenario_guesses
from tssopt.optimal.manoeuvre import Manoeuvre, manoeuvre_of, spin_refusal, spin_screen
from tssopt.optimal.messages import (
    backoff_warnings,
    damping_warnings,
    gains_at_bounds,
    solve_status,
)
from tssopt.optimal.modes import least_damped_of_run
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.refinement import prefetch_interval_integrator
from tssopt.optimal.rounds import solve_rounds
from tssopt.optimal.scenarios import (
    corner_manoeuvres,
    margin_summary,
    scenario_checks,
    scenario_manoeuvres,
)
from tssopt.optimal.screens import initial_state_refusals, reel_refusals, start_damping_screen
from tssopt.optimal.terms import (
    actuator_peaks,
    minimum_jerk_effort,
    profile_effort,
    sine_law_effort,
    trajectory_terms,
    weighted_total,
)
from tssopt.optimal.tether_check import (
    massless_comparison,
    tether_verification,
    tether_warnings,
    wants_tether_verification,
)
from tssopt.optimal.verification import agreement, verify
from tssopt.params import TWO_PI
from tssopt.simulate import simulate
from tssopt.trajectory import Trajectory

if TYPE_CHECKING:
    from tssopt.problem import Problem

__all__ = ["OptimizationReport", "optimize"]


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
    tether_replay: Trajectory | None = None
    tether_check: dict = field(default_factory=dict)
    massless_check: dict = field(default_factory=dict)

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
    manoeuvre = scenario_manoeuvres(problem, manoeuvre_of(problem, settings), settings)
    _refuse(reel_refusals(manoeuvre, settings) + _spin_refusals(manoeuvre, settings))
    if manoeuvre.settle:
        log(f"settle: {manoeuvre.settle / TWO_PI:.3g} orbit after the reel stops")
    prefetch_interval_integrator(manoeuvre, settings)  # compiles beside what follows
    grid = _comparison_grid(problem, manoeuvre)
    baseline, baseline_terms = _baseline(problem, manoeuvre, settings, grid, log)
    reference = dict(baseline_terms, effort=minimum_jerk_effort(manoeuvre))
    mesh = initial_mesh(manoeuvre, settings, _spin_rates(baseline, manoeuvre))
    guess = guess if guess is not None else settings.guess
    source = guess if guess in GUESSES else "file's"
    log(f"initial guess: IDAS run of the {source} profile on {mesh.intervals} intervals")
    first, _ = initial_guess(guess, manoeuvre, settings, mesh, reference)
    if manoeuvre.scenarios:
        log(f"robust design: {len(manoeuvre.scenarios)} scenarios beside the nominal")
        first["scenarios"] = scenario_guesses(guess, manoeuvre, settings, mesh, reference)
    warnings = _screen_warnings(problem, manoeuvre, settings, baseline, log)
    replays = _Replays(problem, manoeuvre, settings, grid, log)
    outcome = solve_rounds(
        manoeuvre, settings, mesh, first, reference, warnings, verbose, log, replays.verify
    )
    result, rounds = outcome.result, outcome.rounds
    report = {"settings": settings, "manoeuvre": manoeuvre, "result": result, "rounds": rounds}
    report.update(baseline=baseline, reference=reference, warnings=warnings)
    if outcome.interrupted:
        log("interrupted: writing IPOPT's last iterate, not verified")
        return _interrupted(report, baseline_terms, _timing(started, rounds, 0.0))
    collocation, optimal, verification = replays.of(result)
    verification.update(_scenario_verification(problem, manoeuvre, settings, result, optimal, log))
    replays.time += verification.pop("time_s")
    terms = {
        "optimal_collocation": dict(result.objective_terms),
        "optimal": trajectory_terms(
            optimal, manoeuvre, settings, result.gains, result.window, profile_effort(result)
        ),
        "baseline": baseline_terms,
    }
    weighted = {name: weighted_total(values, settings, reference) for name, values in terms.items()}
    warnings += gains_at_bounds(result.gains, settings)
    warnings += backoff_warnings(rounds, verification, settings)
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
    tether_replay, tether_check = None, {}
    if wants_tether_verification(problem, settings):
        log("verification: replaying the optimum on the tethers with their mass")
        begun = time.perf_counter()
        tether_replay, tether_check = tether_verification(
            problem, manoeuvre, settings, result, optimal
        )
        replays.time += time.perf_counter() - begun
        warnings += tether_warnings(tether_check)
    massless_check = {}
    if problem.system.massive:
        log("verification: replaying the optimum on the paper's massless tethers")
        begun = time.perf_counter()
        massless_check = massless_comparison(problem, manoeuvre, settings, result, optimal)
        replays.time += time.perf_counter() - begun
    status, message = solve_status(result, verification, weighted)
    return OptimizationReport(
        **report,
        status=status,
        message=message,
        collocation=collocation,
        optimal=optimal,
        terms=terms,
        weighted=weighted,
        verification=verification,
        baseline_actuators=actuator_peaks(
            baseline, manoeuvre, settings, manoeuvre.gains, manoeuvre.horizon
        ),
        timing=_timing(started, rounds, replays.time),
        tether_replay=tether_replay,
        tether_check=tether_check,
        massless_check=massless_check,
    )


def _baseline(problem, manoeuvre, settings, grid, log) -> tuple[Trajectory, dict]:
    """The sine law's IDAS run with the problem's gains and its objective terms; refuses an
    initial state the design cannot start from."""
    samples = np.union1d(grid, [manoeuvre.theta_start + manoeuvre.horizon])
    log(f"baseline: sine law with the problem's gains, {samples.size} samples")
    baseline = simulate(
        problem.system,
        manoeuvre.baseline_state,
        samples,
        inputs=problem.inputs,
        options=problem.options,
    )
    terms = trajectory_terms(
        baseline,
        manoeuvre,
        settings,
        manoeuvre.gains,
        manoeuvre.horizon,
        sine_law_effort(manoeuvre),
    )
    _refuse(initial_state_refusals(baseline, manoeuvre, settings, problem.scales.force))
    return baseline, terms


def _scenario_verification(problem, manoeuvre, settings, result, optimal, log) -> dict:
    """Replays of the design on its scenarios and on the uncertainty's corners: every
    constraint's smallest slack in each, and the margins' summary (``time_s`` their cost)."""
    begun = time.perf_counter()
    out = {}
    stated = [other for other in manoeuvre.scenarios if not other.margin]
    margins = [other for other in manoeuvre.scenarios if other.margin]
    if not margins:  # not designed with margins: the corners are checked all the same
        margins = list(corner_manoeuvres(problem, manoeuvre, settings))
    theta = optimal.theta
    if stated:
        log(f"verification: replaying the design on its {len(stated)} scenarios")
        checks = scenario_checks(stated, settings, result, theta, problem.options)
        out["scenarios"] = checks
        out["scenarios_hold"] = all(check["constraints_hold"] for check in checks)
    if margins:
        log(f"verification: replaying the design on the uncertainty's {len(margins)} corners")
        checks = scenario_checks(margins, settings, result, theta, problem.options)
        out["margins"] = {
            "uncertainty": dict(settings.uncertainty),
            "designed": settings.margins,
            "corners": checks,
            **margin_summary(checks),
        }
        if settings.margins:
            out["scenarios_hold"] = out.get("scenarios_hold", True) and out["margins"]["holds"]
    out["time_s"] = time.perf_counter() - begun
    return out


def _spin_refusals(manoeuvre: Manoeuvre, settings: OcpSettings) -> list[str]:
    refusal = spin_refusal(manoeuvre, settings)
    return [] if refusal is None else [refusal]


def _screen_warnings(problem, manoeuvre, settings, baseline, log) -> list[str]:
    """What the angular-momentum and start-damping screens warn of before the solve."""
    warnings = []
    screen = spin_screen(manoeuvre, settings)
    if screen is not None:
        warnings.append(screen)
        log(f"warning: {screen}")
    damping = start_damping_screen(baseline, manoeuvre, settings, problem.scales.rate)
    if damping is not None:
        warnings.append(damping["message"])
        log(f"warning: {damping['message']}")
    return warnings


class _Replays:
    """The IDAS replays of the rounds' optima; the last one is kept with its time."""

    def __init__(self, problem, manoeuvre, settings, grid, log):
        self.problem, self.manoeuvre, self.settings, self.grid = problem, manoeuvre, settings, grid
        self.log = log
        self.result: CollocationResult | None = None
        self.replay: tuple | None = None
        self.time = 0.0

    def verify(self, candidate: CollocationResult) -> dict:
        """Replay ``candidate`` and return its verification (the rounds' taut check)."""
        self.log("verification: re-simulating the optimum with IDAS")
        begun = time.perf_counter()
        self.replay = _replay(self.problem, self.manoeuvre, self.settings, candidate, self.grid)
        self.result = candidate
        verification = self.replay[2]
        if self.manoeuvre.scenarios:  # a robust design: the taut back-off sees them all
            theta, options = self.replay[1].theta, self.problem.options
            verification = dict(verification)
            verification["scenario_replays"] = scenario_checks(
                self.manoeuvre.scenarios, self.settings, candidate, theta, options
            )
        self.time += time.perf_counter() - begun
        return verification

    def of(self, result: CollocationResult) -> tuple[Trajectory, Trajectory, dict]:
        """(collocation, replay, verification) of ``result``, replayed if not yet."""
        if self.result is not result:  # the rounds kept an earlier optimum
            self.verify(result)
        return self.replay


def _replay(problem, manoeuvre, settings, result, grid) -> tuple[Trajectory, Trajectory, dict]:
    """(the collocation solution as a trajectory, its IDAS replay, their verification)."""
    collocation = collocation_trajectory(manoeuvre, result)
    replay_end = max(grid[-1], manoeuvre.theta_start + result.window)
    replay_theta = np.union1d(
        np.linspace(problem.theta_start, replay_end, grid.size), collocation.theta
    )
    optimal = simulate(
        problem.system,
        manoeuvre.initial_state,
        replay_theta,
        inputs=optimal_inputs(manoeuvre, result),
        options=problem.options,
    )
    return collocation, optimal, verify(result, collocation, optimal, manoeuvre, settings)


def _interrupted(report: dict, baseline_terms: dict, timing: dict) -> OptimizationReport:
    """The report of a solve the user interrupted: IPOPT's last iterate, not verified."""
    result, rounds = report["result"], report["rounds"]
    settings, reference = report["settings"], report["reference"]
    terms = {"optimal_collocation": dict(result.objective_terms), "baseline": baseline_terms}
    return OptimizationReport(
        **report,
        status="interrupted",
        message=f"interrupted during IPOPT (round {len(rounds)}, after "
        f"{result.iterations} iterations): its last iterate, not an optimum, not verified",
        collocation=collocation_trajectory(report["manoeuvre"], result),
        terms=terms,
        weighted={k: weighted_total(v, settings, reference) for k, v in terms.items()},
        timing=timing,
    )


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
    rates = [baseline.state(f"dbeta_{j + 1}") for j in range(manoeuvre.n_tethers)]
    return fraction, np.abs(np.column_stack(rates)[in_window]).max(axis=1)
