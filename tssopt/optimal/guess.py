"""The NLP's starting points: an IDAS run of a guess law, or the last optimum replayed.

:func:`initial_guess` simulates the guess law (the sine law, the smooth step or a
profile file) on exactly the NLP points of the first mesh; :func:`warm_guess` replays
the last round's optimum onto the refined mesh. :func:`make_guess` turns states and a
profile on the points into the NLP's guess, with the accelerations and constraint
scales from the model there.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from tssopt.control import GAINS
from tssopt.laws import PiecewiseCubicLaw, SmoothStepLaw
from tssopt.ocp_settings import OcpSettings, OptimizationError
from tssopt.optimal.grid import CollocationGrid, Mesh
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.physics import (
    peak_attitude,
    point_input_function,
    point_outputs,
    relative_coordinates,
)
from tssopt.optimal.refinement import restarted_states
from tssopt.params import TWO_PI
from tssopt.results import read_csv
from tssopt.simulate import simulate

__all__ = ["initial_guess", "make_guess", "scenario_guesses", "warm_guess"]


def make_guess(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    mesh: Mesh,
    theta: np.ndarray,
    states: np.ndarray,
    profile: np.ndarray,
    jerk: np.ndarray,
    gains: Mapping[str, float],
    *,
    duration: float | None = None,
    reference_terms: Mapping[str, float] | None = None,
) -> dict:
    """The NLP's starting point from states and profile on its points.

    Parameters
    ----------
    theta : numpy.ndarray, shape (points,)
        :meth:`CollocationGrid.theta` of the mesh.
    states : numpy.ndarray, shape (points, manoeuvre.n_states)
        Physical states x there (from a simulation, or a previous solution), extended by
        a lagged mechanism's (a, c) if it has one.
    profile : numpy.ndarray, shape (points, 3 n_tethers)
        l0, l0', l0" of every tether there.
    jerk : numpy.ndarray, shape (intervals, n_tethers)
        l0''' on every interval.
    reference_terms : mapping, optional
        Objective terms that normalise the weights (default: this guess's own).

    The accelerations are M⁻¹F at the given states (consistent with the dynamics); the
    scales of the constraints come from the same evaluation.
    """
    model = manoeuvre.model
    layout = manoeuvre.state_layout
    nx = model.n_states
    colloc = CollocationGrid.of(mesh, settings).collocation_index
    gain_vector = np.array([gains[name] for name in GAINS])
    thetas = theta[colloc][None, :]
    inputs_law = point_input_function(manoeuvre).map(colloc.size)
    u = np.asarray(inputs_law(thetas, states[colloc].T, profile[colloc].T, gain_vector))
    p = manoeuvre.system.vector()
    model_states = states[colloc, :nx].T
    accelerations = np.asarray(model.accelerations.map(colloc.size)(thetas, model_states, u, p))
    u0 = point_input_function(manoeuvre)(theta[0], states[0], profile[0], gain_vector)
    start_accelerations = np.asarray(model.accelerations(theta[0], states[0, :nx], u0, p)).ravel()
    forcing = np.asarray(model.forcing.map(colloc.size)(thetas, model_states, u, p))
    transform = relative_coordinates(layout, manoeuvre.mechanism_size)
    outputs = point_outputs(
        manoeuvre,
        settings,
        theta[colloc],
        transform @ states[colloc].T,
        accelerations,
        profile[colloc].T,
        gains,
    )
    relative = transform @ states.T
    peak = peak_attitude(layout, relative[:, colloc], settings.attitude_weights)
    peak = 1.0 if peak is None else peak
    guess = {
        "gains": dict(gains),
        "peak": max(peak, 1e-9),
        "y": relative,
        "z": accelerations,
        "z0": start_accelerations,
        "profile": profile.T,
        "jerk": np.asarray(jerk, dtype=float).reshape(mesh.intervals, -1).T,
        "strain": outputs["strain"],
        "tension": outputs["tension"],
        "spin": outputs["spin"],
        "rate": outputs["rate"],
        "residual_scale": np.max(np.abs(forcing), axis=1),
    }
    if duration is not None:
        guess["duration"] = duration
    if reference_terms is not None:
        guess["reference_terms"] = dict(reference_terms)
    return guess


def _profile_from_laws(laws, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(profile at θ as (points, 3 nt), a function giving the jerk at θ)."""
    columns = []
    for law in laws:
        length, rate, acceleration, _ = law.derivatives(theta)
        columns += [length, rate, acceleration]
    return np.column_stack(columns)


def _jerk_of_laws(laws, mesh: Mesh, window: float, theta_start: float) -> np.ndarray:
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


def _guess_laws(kind, manoeuvre: Manoeuvre) -> tuple:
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


def initial_guess(kind, manoeuvre, settings, mesh, reference_terms) -> tuple[dict, np.ndarray]:
    """A guess dict and its points, from an IDAS run of the guess law on exactly them."""
    laws = _guess_laws(kind, manoeuvre)
    inputs = manoeuvre.inputs(manoeuvre.reeled(laws), manoeuvre.gains)  # as its reel does
    theta = CollocationGrid.of(mesh, settings).theta(manoeuvre.theta_start, manoeuvre.horizon)
    unique, inverse = np.unique(theta, return_inverse=True)
    # The sine law starts at its own commanded rate (the paper's l'_j0 = l'_je).
    start = manoeuvre.baseline_state if kind == "sine" else manoeuvre.initial_state
    trajectory = simulate(manoeuvre.system, start, unique, inputs=inputs)
    if not trajectory.success:
        raise OptimizationError(
            f"optimize.guess: the IDAS run of the guess failed: {trajectory.message}"
        )
    states = trajectory.extended_states[inverse]
    profile = _profile_from_laws(laws, theta)
    jerk = _jerk_of_laws(laws, mesh, manoeuvre.horizon, manoeuvre.theta_start)
    guess = make_guess(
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


def warm_guess(
    result: CollocationResult, manoeuvre, settings, mesh, reference_terms, chain_ends=None
) -> dict:
    """The next round's guess: the last optimum replayed onto the refined mesh's points.

    The replay (CVODES through the compiled interval integrator,
    :func:`~tssopt.optimal.refinement.restarted_states` with ``chained``; ``chain_ends``
    are its interval ends when :func:`~tssopt.optimal.refinement.interval_ends` has
    computed them) is dynamically consistent, so only the discretisation error of the new
    mesh remains. Measured on Fig. 4, IPOPT
    iterations of rounds 2-5: 15, 27, 15, 16 (an IDAS replay: 15, 15, 14, 16; restarting
    each old interval from its collocation state, consistent only within intervals:
    15, 16, 25, 46). Fig. 5: 6 per round with any of the three. The guess carries the
    optimum's ``multipliers`` too, from which IPOPT starts its duals (Fig. 4's rounds
    2-5 then take 8, 6, 5, 6; Fig. 5's 3 each).
    """
    time_map = result.time_map  # the refined mesh keeps the manoeuvre's end (its split)
    theta = time_map.theta(CollocationGrid.of(mesh, settings).places)
    old = CollocationGrid.of(result.mesh, settings)
    k, fraction = old.locate(time_map.places(theta))
    if not manoeuvre.exact_reel:  # the interval integrator's cubics are the command's
        states = _reeled_replay(result, manoeuvre, theta)
    else:
        states = restarted_states(
            result, manoeuvre, settings, k, fraction, chained=True, chain_ends=chain_ends
        )
    laws = result.profile_laws()
    profile = _profile_from_laws(laws, theta)
    k_mid, _ = old.locate(0.5 * (mesh.breakpoints[:-1] + mesh.breakpoints[1:]))
    guess = make_guess(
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
    guess["multipliers"] = result.multipliers  # IPOPT starts from its duals as well
    if manoeuvre.scenarios:  # a robust design: every scenario's motion, the same profile
        guess["scenarios"] = [
            warm_guess(replace(own, gains=result.gains), other, settings, mesh, reference_terms)
            for own, other in zip(result.scenarios, manoeuvre.scenarios, strict=True)
        ]
    return guess


def _reeled_replay(result: CollocationResult, manoeuvre: Manoeuvre, theta) -> np.ndarray:
    """A scenario's states at ``theta``: an IDAS replay of ``result`` through its reel."""
    inputs = manoeuvre.inputs(manoeuvre.reeled(result.profile_laws()), result.gains)
    unique, inverse = np.unique(theta, return_inverse=True)
    run = simulate(manoeuvre.system, manoeuvre.initial_state, unique, inputs=inputs)
    if not run.success:
        raise RuntimeError(f"the scenario's replay failed: {run.message}")
    return run.extended_states[inverse]


def scenario_guesses(kind, manoeuvre, settings, mesh, reference_terms) -> list[dict]:
    """The initial guess of every scenario of a robust design (none for a nominal one)."""
    return [
        initial_guess(kind, other, settings, mesh, reference_terms)[0]
        for other in manoeuvre.scenarios
    ]
