"""The NLP solve: IPOPT's options, the call, and its result on the mesh.

:func:`solve_collocation` builds the :class:`~tssopt.optimal.transcription.Transcription`
of one mesh, solves it with IPOPT (exact derivatives, MUMPS or an HSL solver) and
returns a :class:`CollocationResult`: the states, profile, gains and duration at the
NLP points, the objective and its terms, and every path constraint's smallest slack.
"""

from __future__ import annotations

import contextlib
import dataclasses
import signal
import threading
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from tssopt.laws import PiecewiseCubicLaw
from tssopt.metrics import spin_threshold
from tssopt.models import chain_states
from tssopt.ocp_settings import OBJECTIVE_TERMS, OcpSettings, ipopt_option
from tssopt.optimal.constraints import (
    LIMIT_LABELS,
    active_limits,
    actuator_quantity,
    spin_slack,
    taut_slack,
)
from tssopt.optimal.grid import Mesh, TimeMap
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.multipliers import Multipliers, multipliers_on
from tssopt.optimal.physics import point_outputs
from tssopt.optimal.scenario_nlp import ScenarioNLP
from tssopt.optimal.transcription import Transcription
from tssopt.params import TWO_PI

__all__ = [
    "CollocationResult",
    "SolveInterrupted",
    "attempt_settings",
    "constraint_report",
    "fallback_settings",
    "ipopt_options",
    "solve_collocation",
]


@dataclass(frozen=True, kw_only=True)
class CollocationResult:
    """One solve of the NLP on one mesh (IPOPT's last iterate, optimal or not)."""

    status: str
    success: bool
    iterations: int
    solve_time: float
    build_time: float
    mesh: Mesh
    duration: float
    window: float  # the window's length [rad]: the duration and settle if free, else the horizon
    gains: dict
    theta: np.ndarray  # all points (interval starts and collocation points), sorted
    states: np.ndarray  # physical x at ``theta``
    accelerations: np.ndarray  # at collocation points only, NaN elsewhere
    profile: np.ndarray  # (points, 3 n_tethers): l0, l0', l0'' per tether
    jerk: np.ndarray  # (intervals, n_tethers)
    objective: float
    objective_terms: dict
    constraint_margins: dict
    worst: dict
    variables: np.ndarray
    stats: dict
    mesh_theta: np.ndarray  # θ of the interval starts and of the window's end
    given_laws: tuple | None  # the problem's own laws when the profile was not free
    interval_start_index: np.ndarray  # index in ``theta`` of each of mesh_theta
    multipliers: Multipliers | None = None  # IPOPT's, as densities over the window
    settle: float = 0.0  # of a free duration: the window after the reel stops [rad]
    scenarios: tuple = ()  # a robust design's other scenarios' results (the same profile)

    @property
    def time_map(self) -> TimeMap:
        """θ of the window's places s (the settle after a free duration's manoeuvre)."""
        theta_start = float(self.theta[0])
        if not self.settle:
            return TimeMap(theta_start, self.window)
        split = float(self.mesh.breakpoints[self.mesh.end])
        return TimeMap(theta_start, self.window - self.settle, self.settle, split)

    def profile_laws(self) -> tuple:
        """The optimal length profile of every tether, exactly, for replay (the given laws
        when the profile was not free)."""
        if self.given_laws is not None:
            return self.given_laws
        mesh_theta = self.mesh_theta
        laws = []
        n_tethers = self.jerk.shape[1]
        starts = self.interval_start_index
        for j in range(n_tethers):
            length = self.profile[starts, 3 * j]
            rate = self.profile[starts, 3 * j + 1]
            acceleration = self.profile[starts, 3 * j + 2]
            laws.append(
                PiecewiseCubicLaw(
                    mesh=mesh_theta,
                    length=length,
                    rate=rate,
                    acceleration=acceleration,
                    jerk=self.jerk[:, j],
                )
            )
        return tuple(laws)


# --- solving ---------------------------------------------------------------------------------
_STATUS_OK = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}

_HSL_SOLVERS = ("ma27", "ma57", "ma77", "ma86", "ma97")


# From this many satellites MUMPS orders the KKT matrix by nested dissection (METIS),
# below it by the quasi-dense AMD (ipopt_options). Measured 2026-12-21, IPOPT per
# iteration, Fig. 4's retrieval with the profile free and the ideal mechanism (50
# intervals, one round, two alternating pairs): 3 satellites 0.235-0.254 s (AMD) against
# 0.209-0.237 s (METIS), 4: 0.425-0.458 against 0.308-0.367, 5: 0.729-0.941 against
# 0.645-0.706; retrieve6.yaml's whole solve (6, 23 iterations over 4 rounds) 84.7-87.2 s
# against 59.5-67.2 s. On Fig. 4's own design (3, gains free, lagged) AMD took 48.6 s
# and METIS 63.1 s.
NESTED_DISSECTION_BODIES = 4


def ipopt_options(settings: OcpSettings, verbose: bool, bodies: int = 2) -> tuple[dict, list[str]]:
    """IPOPT options for the NLP of a chain of ``bodies`` satellites; a requested HSL
    solver without its library falls back.

    Returns the options and a list of warnings for the user.
    """
    requested = dict(settings.ipopt)
    warnings = []
    linear_solver = str(requested.pop("linear_solver", "mumps"))
    library = requested.pop("hsl_library", None)
    options = {
        "ipopt.tol": 1e-8,
        "ipopt.acceptable_tol": 1e-6,
        "ipopt.max_iter": 1000,
        "ipopt.mu_strategy": "adaptive",
        # The adaptive barrier's free mode can hold mu at its cap (10^-0.7 on
        # variants/v09, 10^-1.1 on Fig. 4) while the infeasibility wanders at 1e3-1e4;
        # judged by the KKT error instead of the objective-constraint filter, IPOPT leaves
        # that mode once the error stops falling. Measured, first rounds (all rounds):
        # Fig. 4 27 iterations against 96 (57 against 126), deploy_min_time 115 against
        # 262 (136 against 283), deploy 54 against 49 (132 against 135), v09 125 where it
        # wandered for 400; Fig. 5, its mechanism and deploy_profile took the same path;
        # every objective the same to 5 digits. The probing oracle (mu_oracle) instead:
        # Fig. 4 19, v09 37, but Fig. 5's mechanism 167 against 21, deploy_min_time 676
        # and a worse deploy_profile (0.926 against 0.855).
        "ipopt.adaptive_mu_globalization": "kkt-error",
        # Measured on Fig. 5: a tiny regularisation of the constraint block in every KKT
        # factorisation (delta_c ~ 1e-8 mu^0.25) takes IPOPT from 253 iterations to 23:
        # the stiff feedback modes make the KKT matrix nearly singular.
        "ipopt.perturb_always_cd": "yes",
        # Measured on Fig. 5 (benchmarks/): our own variable and constraint scaling makes
        # IPOPT's gradient-based scaling counterproductive (MUMPS's options: below).
        "ipopt.nlp_scaling_method": "none",
        # IPOPT's least-squares estimate of the first multipliers costs one more KKT
        # factorisation per round, and on Fig. 5 it was discarded anyway (max |y_c| 2.4e3,
        # above IPOPT's 1000): without it the same iterations reach the same objective in
        # 0.92x the wall time (whole process, 3 pairs); deploy_profile's optimum moved 5e-7.
        "ipopt.constr_mult_init_max": 0.0,
        "ipopt.print_level": 5 if verbose else 0,
        "ipopt.print_frequency_iter": 1,
        "ipopt.sb": "yes",
        "print_time": False,
        "expand": bool(requested.pop("expand", False)),
        "exact_derivatives": requested.pop("exact_derivatives", True),
    }
    if linear_solver in _HSL_SOLVERS:
        if library is None or not _library_loads(library):
            warnings.append(
                f"linear solver {linear_solver} needs an HSL library (optimize.solver.hsl_library);"
                f" {'none given' if library is None else repr(library) + ' does not load'}: "
                "using MUMPS"
            )
            linear_solver = "mumps"
        else:
            options["ipopt.hsllib"] = str(library)
    options["ipopt.linear_solver"] = linear_solver
    if linear_solver == "mumps":
        # Measured (benchmarks/): MUMPS's own scaling costs 8-11x the factorisation time
        # on the ideal mechanism's Fig. 5; on the lagged Fig. 4 it is cheaper but MUMPS's
        # inertia then needs a Hessian shift to the end of a round (CHANGELOG). The
        # quasi-dense AMD ordering (6) against AMF (2), which had been measured 2.8x
        # faster than the automatic choice: IPOPT time of the bundled designs, one run
        # each, 7.7 s against 9.7 s (Fig. 5, 53 against 51 iterations), 48.6 against 55.7
        # (Fig. 4, 101 against 91), 20.8 against 35.4 (Fig. 3, 93 against 116); METIS (5)
        # took Fig. 4 63.1 s for 102; from NESTED_DISSECTION_BODIES satellites METIS is
        # the faster one.
        options["ipopt.mumps_scaling"] = 0
        options["ipopt.mumps_pivot_order"] = 6 if bodies < NESTED_DISSECTION_BODIES else 5
    for key, value in requested.items():
        name, value = ipopt_option(key, value)
        options[name] = value
    return options, warnings


# A warm-started refinement round starts at the last optimum, with a small barrier.
_WARM_START_OPTIONS = {"ipopt.mu_init": 1e-5}
# ... and from its multipliers (:mod:`tssopt.optimal.multipliers`), pushed only a little
# into the interior, with a smaller barrier still. Measured on the bundled designs, IPOPT
# iterations of all warm rounds, with these options against the primal point alone:
# Fig. 5 12 against 24, Fig. 4 25 against 73, Fig. 5's mechanism 28 against 66, deploy
# 86 against 91, deploy_min_time 21 against 61, the same designs. With mu_init 1e-5
# deploy_min_time took 38 and the mechanism 46; with pushes and mu_init 1e-9 deploy's
# round 2 took 96 to a worse design (objective 0.206 against 0.185).
_MULTIPLIER_START_OPTIONS = {
    "ipopt.mu_init": 1e-7,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
}
# Warm rounds keep IPOPT's adaptive barrier with a lagged mechanism too. They used the
# monotone one (measured on Fig. 5 with its 1 s mechanism, then retrieve_e005_mechanism
# .yaml: the adaptive strategy's barrier rose from 1e-6 to 3e-2 in two iterations and lost
# round 3 after 150). Since the barrier is judged by the KKT error (ipopt_options) the
# adaptive one is the better one again, measured on the lagged bundled designs (all rounds,
# the same gains, meshes and interval errors): Fig. 5 53 IPOPT iterations against 83,
# Fig. 4 106 against 145, deploy_profile 39 against 45, deploy_min_time 193 against 197,
# deploy 133 against 132.


# IPOPT iterations of one attempt (unless optimize.solver sets max_iter). The bundled
# designs' largest first round takes 198 (deploy_min_time's), a warm-started refinement
# round at most 35 (deploy's fourth); the rounds the fallback rescued had wandered for
# hundreds of slow iterations, and were then solved in 83 and 118. A refinement round
# that needs more than 150 is lost: the round before it is kept.
ATTEMPT_ITERATIONS = 400
WARM_ATTEMPT_ITERATIONS = 150


def attempt_settings(settings: OcpSettings, warm_start: bool = False) -> OcpSettings:
    """The settings of one IPOPT attempt: at most :data:`ATTEMPT_ITERATIONS` iterations
    (:data:`WARM_ATTEMPT_ITERATIONS` for a warm-started refinement round) unless the
    user gave ``max_iter``."""
    if "max_iter" in settings.ipopt:
        return settings
    budget = WARM_ATTEMPT_ITERATIONS if warm_start else ATTEMPT_ITERATIONS
    return _with_ipopt(settings, max_iter=budget)


def fallback_settings(settings: OcpSettings) -> tuple[OcpSettings, str]:
    """The settings of the one retry after an IPOPT failure, and what they change.

    The other KKT regularisation: ``perturb_always_cd`` (on by default, measured to take
    Fig. 5 from 253 iterations to 23) can also trap IPOPT. Measured on minimum-time
    deployments that failed with it (deploy_min_time.yaml at |l0'| <= 3500, β0' = 350:
    inf_du 1e10 and still wandering after 120 s), without it the same round converged in
    83 iterations, 25 s.
    """
    current = str(settings.ipopt.get("perturb_always_cd", "yes"))
    other = "no" if current == "yes" else "yes"
    changed = _with_ipopt(settings, perturb_always_cd=other)
    return changed, f"IPOPT again with perturb_always_cd = {other}"


def _with_ipopt(settings: OcpSettings, **options) -> OcpSettings:
    """The settings with these IPOPT options added to (or replacing) the user's."""
    return dataclasses.replace(settings, ipopt={**settings.ipopt, **options})


def _library_loads(path) -> bool:
    import ctypes

    try:
        ctypes.CDLL(str(path))
    except OSError:
        return False
    return True


def solve_collocation(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    mesh: Mesh,
    guess: dict,
    *,
    verbose: bool = False,
    warm_start: bool = False,
) -> tuple[CollocationResult, Transcription, list[str]]:
    """Build and solve the NLP on one mesh.

    ``warm_start`` says the guess is a previous optimum (mesh refinement): IPOPT then starts
    with a small barrier parameter instead of pushing the guess into the interior, and
    from the guess's ``multipliers`` (that optimum's, :mod:`tssopt.optimal.multipliers`)
    if it has them.
    """
    transcription = Transcription(manoeuvre, settings, mesh, guess)
    # The gains' conditions and trust region are the design's, so every scenario's too.
    shared = {key: guess[key] for key in ("gain_cuts", "gain_box") if key in guess}
    parts = [transcription] + [
        Transcription(other, settings, mesh, {**own, **shared})
        for other, own in zip(manoeuvre.scenarios, guess.get("scenarios", ()), strict=True)
    ]
    counted = [True] + [not other.margin for other in manoeuvre.scenarios]
    nlp_of = (
        ScenarioNLP(parts, settings.scenario_objective, counted)
        if len(parts) > 1
        else transcription
    )
    options, warnings = ipopt_options(settings, verbose, manoeuvre.system.n_bodies)
    starts = {"x0": nlp_of.w0}
    if warm_start:
        multipliers = guess.get("multipliers")
        if multipliers is not None:
            guesses = [guess, *guess.get("scenarios", ())]
            on_parts = [
                multipliers_on(own["multipliers"], part.row_keys, part.variable_keys)
                for own, part in zip(guesses, parts, strict=True)
            ]
            if nlp_of is transcription:
                starts["lam_g0"], starts["lam_x0"] = on_parts[0]
            else:
                starts["lam_g0"], starts["lam_x0"] = nlp_of.starting_multipliers(on_parts)
        dual = _MULTIPLIER_START_OPTIONS if multipliers is not None else {}
        chosen = {ipopt_option(key, value)[0] for key, value in settings.ipopt.items()}
        for key, value in {**_WARM_START_OPTIONS, **dual}.items():
            if key not in chosen:  # what the user set stays
                options[key] = value
    nlp = {"x": nlp_of.w, "f": nlp_of.f, "g": nlp_of.g}
    started = time.perf_counter()
    exact = options.pop("exact_derivatives", True)
    if exact is True:
        exact = "grad_f,jac_g,hess_lag"
    for name in str(exact).split(",") if exact else ():
        options[name] = getattr(nlp_of, name)
    solver = ca.nlpsol("tssopt_ocp", "ipopt", nlp, options)
    build_time = nlp_of.build_time + time.perf_counter() - started
    started = time.perf_counter()
    with _interrupts() as interrupted:
        solution = solver(**starts, lbx=nlp_of.lbw, ubx=nlp_of.ubw, lbg=nlp_of.lbg, ubg=nlp_of.ubg)
    solve_time = time.perf_counter() - started
    stats = solver.stats()
    if nlp_of is transcription:
        result = _result(transcription, solution, stats, solve_time, build_time)
    else:  # the nominal's result, carrying every other scenario's
        results = [
            _result(part, nlp_of.scenario_solution(solution, k), stats, solve_time, build_time)
            for k, part in enumerate(parts)
        ]
        result = dataclasses.replace(results[0], scenarios=tuple(results[1:]))
    if interrupted:
        raise SolveInterrupted(result)
    return result, transcription, warnings


class SolveInterrupted(KeyboardInterrupt):
    """Ctrl-C during IPOPT; ``result`` is its last iterate (not an optimum)."""

    def __init__(self, result: CollocationResult):
        super().__init__("interrupted during IPOPT")
        self.result = result


@contextlib.contextmanager
def _interrupts():
    """Note a Ctrl-C during the block (IPOPT catches the KeyboardInterrupt itself).

    CasADi stops IPOPT when the signal handler raises and reports
    ``NonIpopt_Exception_Thrown``; the list yielded says it was the user. Outside the main
    thread (no signal handler there) nothing is changed.
    """
    noted: list[bool] = []
    if threading.current_thread() is not threading.main_thread():
        yield noted
        return

    def handler(signum, frame):
        noted.append(True)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield noted
    finally:
        signal.signal(signal.SIGINT, previous)


def _result(transcription, solution, stats, solve_time, build_time) -> CollocationResult:
    manoeuvre, settings, mesh = transcription.manoeuvre, transcription.settings, transcription.mesh
    w_scaled = np.asarray(solution["x"]).ravel()
    values = transcription.unpack(w_scaled)
    duration = float(values["T"][0]) if settings.free_duration else manoeuvre.duration
    time_map = transcription.time_map(duration)
    grid = transcription.grid
    theta = time_map.theta(grid.places)
    states = (transcription.inverse @ values["Y"]).T
    accelerations = np.full((theta.size, manoeuvre.model.n_coordinates), np.nan)
    accelerations[grid.collocation_index] = values["Z"].T
    gains = dict(manoeuvre.gains)
    for k, name in enumerate(transcription.free_gains):
        gains[name] = float(values["G"][k])
    terms = np.asarray(transcription.term_function(w_scaled)).ravel()
    margins, worst = constraint_report(transcription, theta, states, values, gains)
    starts = np.concatenate((grid.start_index, [theta.size - 1]))
    status = stats.get("return_status", "unknown")
    return CollocationResult(
        status=status,
        success=status in _STATUS_OK,
        iterations=int(stats.get("iter_count", 0)),
        solve_time=solve_time,
        build_time=build_time,
        mesh=mesh,
        duration=duration,
        window=time_map.window,
        settle=time_map.settle,
        gains=gains,
        theta=theta,
        states=states,
        accelerations=accelerations,
        profile=values["P"].T,
        jerk=values["U"].T,
        objective=float(solution["f"]),
        objective_terms=dict(zip(OBJECTIVE_TERMS, terms.tolist(), strict=True)),
        constraint_margins=margins,
        worst=worst,
        variables=w_scaled,
        stats={k: v for k, v in stats.items() if isinstance(v, int | float | str | bool)},
        mesh_theta=theta[starts],
        given_laws=None if settings.free_profile else manoeuvre.sine_laws(),
        interval_start_index=starts,
        multipliers=Multipliers.of(
            transcription.row_keys,
            solution["lam_g"],
            transcription.variable_keys,
            solution["lam_x"],
        ),
    )


def constraint_report(transcription, theta, states, values, gains) -> tuple[dict, dict]:
    """Smallest slack of every path constraint at the collocation points, and where."""
    settings, layout = transcription.settings, transcription.layout
    colloc = transcription.grid.collocation_index
    outputs = point_outputs(
        transcription.manoeuvre,
        settings,
        theta[colloc],
        values["Y"][:, colloc],
        values["Z"],
        values["P"][:, colloc],
        gains,
    )
    rate = outputs["rate"]
    margins, worst = {}, {}
    chain = chain_states(transcription.manoeuvre.model, states[colloc])
    for j, (first, last) in enumerate(transcription.manoeuvre.system.element_slices):
        slack, label, quantity = taut_slack(
            outputs["strain"][first:last], outputs["tension"][first:last], settings
        )
        element, k = np.unravel_index(int(np.argmin(slack)), slack.shape)
        slack, quantity = slack[element], quantity[element]
        where = f" (element {element + 1} of {last - first})" if last - first > 1 else ""
        margins[f"taut_{j + 1}"] = float(slack[k])
        worst[f"taut_{j + 1}"] = {
            "theta": float(theta[colloc][k]),
            label: float(quantity[k]),
            "message": f"tether {j + 1}{where} cannot stay taut: {label} {quantity[k]:.3g} at "
            f"θ = {theta[colloc][k]:.4g} rad ({theta[colloc][k] / TWO_PI:.4g} orbits)",
        }
        beta = chain[:, layout.beta(j)]
        required = spin_threshold(beta, settings.spin_margin or 0.0)
        spin = spin_slack(beta, rate[j], settings.spin_margin)
        k = int(np.argmin(spin))
        margins[f"spin_{j + 1}"] = float(spin[k])
        worst[f"spin_{j + 1}"] = {
            "theta": float(theta[colloc][k]),
            "spin_rate": float(rate[j][k]),
            "message": f"tether {j + 1} cannot keep spinning: β' = {rate[j][k]:.3g} against "
            f"(1 + margin)·√3|cos β| = {required[k]:.3g} "
            f"at θ = {theta[colloc][k]:.4g} rad ({theta[colloc][k] / TWO_PI:.4g} orbits)",
        }
    for name, output, limit, squared, _ in active_limits(settings):
        quantity = actuator_quantity(outputs[output], squared)
        where, k = np.unravel_index(int(np.argmax(quantity)), quantity.shape)
        margins[name] = float(limit - quantity[where, k])
        worst[name] = {
            "theta": float(theta[colloc][k]),
            "value": float(quantity[where, k]),
            "message": f"{LIMIT_LABELS[name]} {quantity[where, k]:.3g} exceeds its limit "
            f"{limit:.3g} at θ = {theta[colloc][k]:.4g} rad ({theta[colloc][k] / TWO_PI:.4g} "
            "orbits)",
        }
    return margins, worst
