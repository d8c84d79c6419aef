"""A design replayed on its tethers with their mass: what the massless model left out.

A design made on the paper's massless tether is flown on a line that weighs something
(docs/model.md, "Tethers with mass"). :func:`tether_verification` replays the optimum, its
profile and gains through the same feedback, on the problem's system with the tethers'
mass (:attr:`tssopt.problem.Problem.massive_system`) from the same initial motion (the
tethers settled in the initial spin), checks the design's constraints on it (taut now
every element) and puts its actuator peaks and metrics beside the design's own replay.
A design made on the tethers with their mass is replayed the other way
(:func:`massless_comparison`): on the paper's massless tethers, to say how far the
cheaper model is off for it.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from tssopt.metrics import trajectory_metrics
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import LIMITS, noise_reserves
from tssopt.optimal.continuation import optimal_inputs
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.terms import actuator_peaks
from tssopt.optimal.verification import replay_checks
from tssopt.simulate import simulate
from tssopt.tether_report import mass_effect
from tssopt.trajectory import Trajectory

if TYPE_CHECKING:
    from tssopt.problem import Problem

__all__ = [
    "massless_comparison",
    "tether_verification",
    "tether_warnings",
    "wants_tether_verification",
]


def wants_tether_verification(problem: Problem, settings: OcpSettings) -> bool:
    """Whether the solve replays its optimum on the tethers with their mass too.

    ``optimize.verify_tether`` says; unset, a design on the massless model of a file that
    states the tether's density is.
    """
    other = problem.massive_system is not None and problem.massive_system is not problem.system
    if settings.verify_tether is None:
        return other
    return bool(settings.verify_tether) and other


def tether_verification(
    problem: Problem,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    result: CollocationResult,
    design_replay: Trajectory,
) -> tuple[Trajectory, dict]:
    """(the replay on the massive tethers, its verification beside the design's replay).

    The verification has ``constraints`` (:func:`replay_checks`: every element taut, the
    spin condition, each stated limit), ``constraints_hold``, ``actuators`` (each peak with
    mass and without, and its limit) and ``against_massless``
    (:func:`tssopt.tether_report.mass_effect`: final spin, peak attitude, least strain).
    """
    system = problem.massive_system
    run, massive = _replay_on(system, problem, manoeuvre, result, design_replay)
    actuators = _actuators(settings, result, (run, massive), (design_replay, manoeuvre))
    reserves = noise_reserves(result.gains, settings, manoeuvre.time_constant, system.eccentricity)
    for name in actuators.keys() & reserves.keys():
        actuators[name]["noise_reserve"] = float(reserves[name])
    checks = replay_checks(run, massive, settings, result.window, actuators)
    return run, {
        "what": "the optimum replayed on the tethers with their mass (tether_replay.csv), "
        "beside its replay on the massless model it was designed on",
        "model": _tether_model(system, manoeuvre),
        "resimulation_status": run.status,
        "constraints": checks,
        "constraints_hold": all(check["holds"] for check in checks.values()),
        "actuators": actuators,
        "against_massless": mass_effect(trajectory_metrics(run), trajectory_metrics(design_replay)),
    }


def massless_comparison(
    problem: Problem,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    result: CollocationResult,
    design_replay: Trajectory,
) -> dict:
    """How far the paper's massless model is off for a design made on tethers with mass.

    The optimum's profile and gains replayed on the problem's system with massless tethers
    (the same feedback, the same initial spin), beside the design's own replay:
    ``against_massless`` (:func:`tssopt.tether_report.mass_effect`: final spin, peak
    attitude, least strain) and ``actuators`` (each peak with mass and without).
    """
    system = problem.system.massless(formulation="auto")
    run, massless = _replay_on(system, problem, manoeuvre, result, design_replay)
    return {
        "what": "the optimum, designed on the tethers with their mass, replayed on the "
        "paper's massless tethers: how far the massless model is off for it",
        "model": _tether_model(manoeuvre.system, manoeuvre),
        "massless_status": run.status,
        "actuators": _actuators(settings, result, (design_replay, manoeuvre), (run, massless)),
        "against_massless": mass_effect(trajectory_metrics(design_replay), trajectory_metrics(run)),
    }


def _replay_on(system, problem: Problem, manoeuvre: Manoeuvre, result, design_replay):
    """(the optimum replayed on ``system`` from the same initial spin, the manoeuvre on it)."""
    start = problem.initial_state(separation_rates=manoeuvre.initial_rates, system=system)
    other = dataclasses.replace(manoeuvre, system=system, initial_state=start, baseline_state=start)
    run = simulate(
        system,
        start,
        design_replay.theta,
        inputs=optimal_inputs(manoeuvre, result),
        options=problem.options,
    )
    return run, other


def _actuators(settings: OcpSettings, result, with_mass: tuple, massless: tuple) -> dict:
    """Each limited quantity's peak on the tethers with mass and on the massless ones."""
    peaks = {
        side: actuator_peaks(run, manoeuvre, settings, result.gains, result.window)
        for side, (run, manoeuvre) in (("with_mass", with_mass), ("massless", massless))
    }
    return {
        name: {
            "resimulated": peaks["with_mass"][name]["peak"],
            "massless": peaks["massless"][name]["peak"],
            "theta": peaks["with_mass"][name]["theta"],
            "limit": getattr(settings, LIMITS[name][0]),
        }
        for name in LIMITS
    }


def _tether_model(system, manoeuvre: Manoeuvre) -> dict:
    """The tethers with mass: representation, elements, the most mass deployed."""
    lengths = np.maximum(manoeuvre.start_lengths, manoeuvre.final_lengths)
    return {
        "tether": [kind for kind, _, _ in system.tether_discretisation],
        "elements": [count for _, count, _ in system.tether_discretisation],
        "tether_mass": [float(m) for m in system.tether_mass(lengths)],
    }


def tether_warnings(check: dict) -> list[str]:
    """One warning per constraint the design breaks on the tethers with their mass."""
    if not check:
        return []
    model = check["model"]
    words = ", ".join(
        f"{kind} {count}" for kind, count in zip(model["tether"], model["elements"], strict=True)
    )
    warnings = []
    if check["resimulation_status"] != "success":
        warnings.append(
            f"on the tethers with their mass ({words}) the replay did not reach the end: "
            f"{check['resimulation_status']}"
        )
    for name, entry in check["constraints"].items():
        if not entry["holds"]:
            warnings.append(
                f"on the tethers with their mass ({words}) {name} does not hold: smallest "
                f"slack {entry['min_slack']:.3g} (tether_check in summary.json)"
            )
    return warnings
