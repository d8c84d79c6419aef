"""The solve's rounds: solve, check every interval's error, refine, solve again.

:func:`solve_rounds` runs the rounds of one design. A round solves the collocation NLP
on its mesh (once per solve, a failed round is tried again with the other KKT
regularisation), estimates each interval's local error
(:func:`~tssopt.optimal.refinement.interval_error_components`) and decides what follows:
a finer mesh where the error is above the tolerance, the same mesh with the taut floor
raised where the re-simulation went below it between points
(:func:`~tssopt.optimal.verification.taut_backoff`), new gain conditions where the closed
loop is too little damped (:mod:`tssopt.optimal.continuation`), or the end. The state
that passes from round to round is one :class:`_Rounds` object.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from tssopt.compiled import error_line
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import taut_bound
from tssopt.optimal.continuation import (
    DAMPING_MARGIN,
    TRUST_FACTOR,
    damping_condition,
    gain_trust_region,
    gains_meeting,
    on_trust_edge,
    optimal_inputs,
)
from tssopt.optimal.grid import Mesh
from tssopt.optimal.guess import warm_guess
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.messages import error_place_words
from tssopt.optimal.modes import unresolved_oscillations
from tssopt.optimal.nlp import (
    CollocationResult,
    SolveInterrupted,
    attempt_settings,
    fallback_settings,
    solve_collocation,
)
from tssopt.optimal.physics import relative_state_names
from tssopt.optimal.refinement import interval_ends, interval_error_components, refine_mesh
from tssopt.optimal.verification import taut_backoff

__all__ = ["BACKOFF_ROUNDS", "NO_FALLBACK", "RoundsOutcome", "round_record", "solve_rounds"]

BACKOFF_ROUNDS = 2
"""Most rounds that raise the collocation's taut floor after a re-simulation went below it
(:func:`~tssopt.optimal.verification.taut_backoff`), beyond ``refine.rounds``."""

# IPOPT's verdict that the constraints cannot hold: retrying the same NLP will not help.
NO_FALLBACK = ("Infeasible_Problem_Detected", "User_Requested_Stop")


@dataclass(frozen=True)
class RoundsOutcome:
    """The rounds' result: the optimum kept, every round's record, and whether the user
    interrupted IPOPT (the result is then its last iterate)."""

    result: CollocationResult
    rounds: list
    interrupted: bool


def solve_rounds(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    mesh: Mesh,
    current: dict,
    reference: dict,
    warnings: list,
    verbose: bool,
    log: Callable[[str], None],
    replay_of: Callable[[CollocationResult], dict] | None = None,
) -> RoundsOutcome:
    """Solve, check every interval's error, refine and re-solve, up to the limits.

    When the rounds are done (refined to the tolerance or at a limit), ``replay_of``
    re-simulates the optimum and returns its verification; if the re-simulation goes
    below the taut floor between collocation points, the same mesh is solved again with
    the collocation's floor raised (at most ``BACKOFF_ROUNDS`` times, beyond the
    refinement's rounds). ``warnings`` receives what the rounds have to say.
    """
    rounds = _Rounds(manoeuvre, settings, mesh, current, reference, warnings, log, replay_of)
    for number in itertools.count():
        log(f"round {number + 1}: {rounds.mesh.intervals} intervals, degree {settings.degree}")
        try:
            result, failed_attempt = rounds.solve(number, verbose)
        except SolveInterrupted as interruption:
            return rounds.interrupted(interruption.result)
        if not result.success and rounds.previous is not None:
            return rounds.keep_previous(result, failed_attempt, number)
        errors, final, chain_ends = rounds.check(result, failed_attempt, number)
        if not result.success or not np.all(np.isfinite(errors)):
            break
        if not rounds.advance(result, errors, final, chain_ends, number):
            break
    return RoundsOutcome(result, rounds.records, False)


class _Rounds:
    """What passes from one round to the next: settings, mesh, warm start, gain conditions."""

    def __init__(self, manoeuvre, settings, mesh, current, reference, warnings, log, replay_of):
        self.manoeuvre, self.settings, self.mesh = manoeuvre, settings, mesh
        self.current, self.reference = current, reference
        self.warnings, self.log, self.replay_of = warnings, log, replay_of
        self.records: list[dict] = []
        self.fallback_used = False
        self.previous: CollocationResult | None = None  # the last round that converged
        self.cuts: list[dict] = []  # linear conditions on the gains that keep the loop damped
        self.box = gain_trust_region(manoeuvre, settings, manoeuvre.gains)  # this round's gains
        current["gain_box"] = self.box
        self.backoffs = 0  # rounds that raised the taut floor, each one beyond refinement's

    # -- one round ---------------------------------------------------------------------
    def solve(self, number: int, verbose: bool) -> tuple[CollocationResult, object]:
        """The round's IPOPT solve; once per solve, a failure is tried with the fallback."""
        warm = number > 0
        result, _, solver_warnings = _attempt(
            self.manoeuvre, self.settings, self.mesh, self.current, warm, verbose
        )
        failed_attempt = None
        if not result.success and not self.fallback_used and result.status not in NO_FALLBACK:
            self.fallback_used = True
            self.settings, description = fallback_settings(self.settings)
            failed_attempt = result
            self.log(
                f"  IPOPT {result.status} after {result.iterations} iterations "
                f"({result.solve_time:.1f} s); fallback: {description}"
            )
            result, _, solver_warnings = _attempt(
                self.manoeuvre, self.settings, self.mesh, self.current, warm, verbose
            )
            self.warnings.append(
                f"round {number + 1}: IPOPT {failed_attempt.status} after "
                f"{failed_attempt.iterations} iterations; the fallback ({description}) "
                f"ended {result.status} after {result.iterations} more"
            )
        self.warnings += [w for w in solver_warnings if w not in self.warnings]
        return result, failed_attempt

    def interrupted(self, result: CollocationResult) -> RoundsOutcome:
        self.records.append(round_record(result, np.full(self.mesh.intervals, np.nan), 0.0))
        return RoundsOutcome(result, self.records, True)

    def keep_previous(self, result, failed_attempt, number: int) -> RoundsOutcome:
        """A refinement round that fails does not undo the round before it."""
        self.records.append(
            round_record(result, np.full(self.mesh.intervals, np.nan), 0.0, failed_attempt)
        )
        if self.settings.taut_backoff:  # a round that raised the taut floor failed
            self.records[-1]["taut_backoff"] = self.settings.taut_backoff
        self._warn(
            f"mesh refinement stopped: round {number + 1} ({self.mesh.intervals} "
            f"intervals) ended {result.status}; the optimum of round {number} "
            f"({self.previous.mesh.intervals} intervals, largest interval error "
            f"{self.records[-2]['max_interval_error']:.2e} against the tolerance "
            f"{self.settings.refine_tolerance:.1e}) is kept"
        )
        return RoundsOutcome(self.previous, self.records, False)

    def check(self, result, failed_attempt, number: int):
        """Every interval's error, recorded: (errors, whether no round follows, the
        warm start's integrations or None)."""
        settings = self.settings
        checked = time.perf_counter()
        self.last_round = number >= settings.refine_rounds + self.backoffs
        # At the interval limit a round can still follow on the same mesh, for gains held
        # at their trust edge or a new damping condition (advance decides).
        final = self.last_round
        # No round follows the last: its check runs alone, on both threads.
        local_ends, chain_ends = (
            (None, None) if final else _ends_or_none(result, self.manoeuvre, settings)
        )
        try:
            components = interval_error_components(
                result, self.manoeuvre, settings, ends=local_ends
            )
            errors = components.max(axis=1)
        except RuntimeError as error:  # CVODES gave up on an interval: keep this round
            components = None
            errors = np.full(self.mesh.intervals, np.nan)
            self._warn(
                f"mesh refinement stopped: the interval-error check failed ({error_line(error)})"
            )
        record = round_record(result, errors, time.perf_counter() - checked, failed_attempt)
        if settings.taut_backoff:  # this round's collocation held its tethers above the floor
            record["taut_backoff"] = settings.taut_backoff
        if components is not None:
            record["largest_error_at"] = _largest_error_at(self.manoeuvre, result, components)
        self.records.append(record)
        self.log(
            f"  IPOPT {result.status} after {result.iterations} iterations "
            f"({result.solve_time:.1f} s); largest interval error {errors.max():.2e}"
        )
        return errors, final, chain_ends

    def advance(self, result, errors, final: bool, chain_ends, number: int) -> bool:
        """Decide what follows a converged round; False when the rounds are done."""
        self.previous = result
        following, cut, held = self._gain_conditions(result)
        resolved = errors.max() <= self.settings.refine_tolerance
        done = resolved and cut is None and not held
        at_limit = self.mesh.intervals >= self.settings.max_intervals
        stuck = at_limit and cut is None and not held  # a same-mesh round would change nothing
        backoff = None
        ending = done or final or stuck
        if ending and self.replay_of is not None and self.backoffs < BACKOFF_ROUNDS:
            backoff = taut_backoff(self.replay_of(result), self.settings)
        if backoff is not None:  # the same mesh again, its taut floor raised
            self._raise_taut_floor(backoff, number)
        elif done:
            return False
        elif final or stuck:
            self._warn_at_the_limit(result, errors, resolved, cut, held)
            return False
        if not resolved and backoff is None and not at_limit:  # else the same mesh again
            settings = self.settings
            self.mesh = refine_mesh(
                self.mesh,
                errors,
                settings.refine_tolerance,
                settings.degree,
                settings.max_intervals,
            )
        return self._warm_start(result, cut, following, chain_ends)

    # -- the steps of advance ------------------------------------------------------------
    def _gain_conditions(self, result):
        """(the next round's trust region, a new damping condition or None, the gains held
        at this round's trust edge)."""
        settings = self.settings
        following = gain_trust_region(self.manoeuvre, settings, result.gains)
        cut = damping_condition(self.manoeuvre, settings, result, following)
        if cut is not None:
            self.cuts.append(cut)
            self.log(
                f"  least damping {cut['damping']:.3g} at θ = {cut['theta']:.4g} rad, below "
                f"{settings.min_damping + DAMPING_MARGIN:g} (min_damping + {DAMPING_MARGIN:g}): "
                "the next round asks the gains for "
                f"{cut['target']:.3g}{' (what their bounds allow)' if cut['partial'] else ''} "
                f"(condition {len(self.cuts)})"
            )
        held = [
            name
            for name in self.box
            if on_trust_edge(result.gains[name], self.box[name], settings, name)
        ]
        if held:
            self.log(f"  {', '.join(held)} at the edge of this round's trust region: it moves on")
        return following, cut, held

    def _raise_taut_floor(self, backoff: float, number: int) -> None:
        self.backoffs += 1
        label, floor = taut_bound(self.settings)
        self.log(
            f"  the re-simulation goes below the taut floor between collocation points: "
            f"the next round keeps the collocation's {label} {backoff:.3g} above "
            f"{floor:g} (round {number + 2}, not counted in refine.rounds)"
        )
        self.settings = replace(self.settings, taut_backoff=backoff)

    def _warn_at_the_limit(self, result, errors, resolved: bool, cut, held) -> None:
        """What the last round left undone: the tolerance, the trust edge, the damping."""
        settings = self.settings
        if not resolved:
            where = self.records[-1]["largest_error_at"]
            where["unresolved"] = unresolved_oscillations(
                self.manoeuvre.system,
                optimal_inputs(self.manoeuvre, result),
                where["theta"],
                result.states[result.interval_start_index[where["interval"]]],
                where["width"],
            )
            self.warnings.append(
                f"mesh refinement stopped at the {'round' if self.last_round else 'interval'} "
                f"limit with a largest interval error of {errors.max():.2e} "
                f"(tolerance {settings.refine_tolerance:.1e}), "
                f"{error_place_words(where, result.gains['mu_l'])}"
            )
        if held:
            self.warnings.append(
                f"the round limit came before {', '.join(held)} left the edge of the "
                f"gains' trust region (x{TRUST_FACTOR:g} a round from the start): raise "
                "optimize.refine.rounds"
            )
        if cut is not None and cut["damping"] < settings.min_damping:
            self.warnings.append(
                f"the round limit came before the closed loop's damping reached "
                f"optimize.constraints.min_damping = {settings.min_damping:g} "
                f"({cut['damping']:.3g} at the last round)"
            )

    def _warm_start(self, result, cut, following, chain_ends) -> bool:
        """The next round's start, where its gain conditions hold; False if it failed."""
        start = result
        if cut is not None:
            gains = gains_meeting(result.gains, self.cuts, following, self.settings)
            start = replace(result, gains=gains)
        try:
            replayed = chain_ends if start is result else None  # the gains changed: again
            self.current = warm_guess(
                start, self.manoeuvre, self.settings, self.mesh, self.reference, replayed
            )
        except RuntimeError as error:  # the replay onto the new mesh failed: keep this round
            self._warn(
                f"mesh refinement stopped: replaying the optimum failed ({error_line(error)})"
            )
            return False
        self.current["gain_cuts"] = list(self.cuts)
        self.current["gain_box"] = self.box = following
        return True

    def _warn(self, message: str) -> None:
        self.warnings.append(message)
        self.log(f"warning: {message}")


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


def _largest_error_at(manoeuvre: Manoeuvre, result: CollocationResult, components) -> dict:
    """Where a round's largest interval error is: the interval, its θ and width, the
    component (relative coordinates) and that component's error."""
    interval, component = np.unravel_index(np.argmax(components), components.shape)
    names = relative_state_names(manoeuvre.state_layout, manoeuvre.mechanism_size)
    return {
        "interval": int(interval),
        "theta": float(result.mesh_theta[interval]),
        "width": float(result.mesh_theta[interval + 1] - result.mesh_theta[interval]),
        "component": names[component],
        "error": float(components[interval, component]),
    }


def round_record(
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
