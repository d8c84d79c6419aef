"""The systems a robust design must fly: the nominal one and its stated scenarios.

A scenario (``optimize.scenarios``) is the nominal problem with some of what is not known
before flight changed by a factor: the tethers' rigidity EA, the satellites' masses and
inertias, the tethers' mass, the initial separation, spin and attitude rates. One
profile and one gain set are optimised over all of them in one NLP
(:mod:`tssopt.optimal.scenario_nlp`): the reel and the controller are the same in every
scenario, the satellites' motion is each scenario's own.

The profile starts at the nominal separation rate in every scenario: the reel is
commanded from what navigation says, and a scenario's separation rate is what the
satellites really do.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from tssopt.ocp_settings import SCENARIO_FACTORS, OcpSettings
from tssopt.optimal.continuation import optimal_inputs
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.verification import replay_actuators, replay_checks
from tssopt.params import SystemParameters
from tssopt.simulate import simulate

__all__ = [
    "SCENARIO_FACTORS",
    "corner_manoeuvres",
    "corners",
    "margin_summary",
    "scenario_checks",
    "scenario_manoeuvres",
    "scenario_problem",
    "scenario_words",
]


def _scaled_system(system: SystemParameters, scenario: Mapping[str, float]) -> SystemParameters:
    """The system with the scenario's factors on EA, masses, inertias and tether mass."""
    masses = np.broadcast_to(scenario.get("masses", 1.0), (system.n_bodies,))
    inertia = scenario.get("inertias", 1.0)
    changes = {
        "stiffness": tuple(scenario.get("EA", 1.0) * np.asarray(system.stiffness, dtype=float)),
        "masses": tuple(np.asarray(system.masses, dtype=float) * masses),
        "inertias": tuple(tuple(inertia * np.asarray(row, dtype=float)) for row in system.inertias),
    }
    if system.massive:
        density = np.asarray(system.tether_density, dtype=float)
        changes["tether_density"] = tuple(scenario.get("tether_density", 1.0) * density)
    return dataclasses.replace(system, **changes)


def scenario_problem(problem, scenario: Mapping[str, float]):
    """The problem of one scenario: its system, spin and attitude rates scaled."""
    rates = problem.rates
    factor = scenario.get("attitude_rates", 1.0)
    return dataclasses.replace(
        problem,
        system=_scaled_system(problem.system, scenario),
        spin_rate=scenario.get("spin_rate", 1.0) * problem.spin_rate,
        rates=dataclasses.replace(
            rates,
            chi=factor * rates.chi,
            phi=factor * rates.phi,
            gamma=factor * rates.gamma,
            eta=factor * rates.eta,
        ),
    )


def corners(settings: OcpSettings, system: SystemParameters) -> list[dict[str, float]]:
    """The corners of ``optimize.uncertainty``: each relative error δ at 1 + δ and 1 - δ,
    one at a time (the tether's mass only on a tether that has one); the reel's lag at
    itself (a lag is late, never early)."""
    cases = []
    for key, error in settings.uncertainty.items():
        if key == "reel_lag_s":
            cases += [{key: error}] if error > 0 else []
        elif error > 0 and (key != "tether_density" or system.massive):
            cases += [{key: 1.0 + error}, {key: max(1.0 - error, 0.0)}]
    return cases


def _scenario_manoeuvre(
    problem, nominal: Manoeuvre, scenario: Mapping[str, float], margin: bool = False
) -> Manoeuvre:
    """The nominal manoeuvre flown by the scenario's system from its initial state."""
    perturbed = scenario_problem(problem, scenario)
    rates = nominal.initial_rates * scenario.get("separation_rate", 1.0)
    state = perturbed.initial_state(separation_rates=rates)
    return dataclasses.replace(
        nominal,
        system=perturbed.system,
        spin_rate=perturbed.spin_rate,
        initial_state=state,
        baseline_state=state,
        scenarios=(),
        factors=dict(scenario),
        margin=margin,
        reel_rate=scenario.get("reel_rate", 1.0),
        # At the problem's scales (Table 1's when the file states none): τ Ω.
        reel_lag=scenario.get("reel_lag_s", 0.0) * problem.scales.rate,
    )


def scenario_manoeuvres(problem, nominal: Manoeuvre, settings: OcpSettings) -> Manoeuvre:
    """The nominal manoeuvre with its scenarios (:attr:`Manoeuvre.scenarios`) attached:
    the stated ones, then, when the design keeps margins (``optimize.uncertainty``
    stated), the uncertainty's corners."""
    others = [_scenario_manoeuvre(problem, nominal, s) for s in settings.scenarios]
    if settings.margins:
        others += corner_manoeuvres(problem, nominal, settings)
    return dataclasses.replace(nominal, scenarios=tuple(others)) if others else nominal


def corner_manoeuvres(problem, nominal: Manoeuvre, settings: OcpSettings) -> tuple:
    """The uncertainty's corners as manoeuvres, for the verification of any design."""
    cases = corners(settings, nominal.system)
    return tuple(_scenario_manoeuvre(problem, nominal, c, margin=True) for c in cases)


def scenario_checks(scenarios, settings: OcpSettings, result, theta, options) -> list:
    """Every scenario's IDAS replay of the design: its constraints' smallest slacks.

    The profile and gains of ``result`` (the nominal's collocation result) flown by each
    of ``scenarios`` (manoeuvres) from its own initial state, checked like the nominal's
    replay (:func:`~tssopt.optimal.verification.replay_checks`) over the same window.
    """
    checks = []
    for number, other in enumerate(scenarios, start=1):
        scenario = other.factors
        run = simulate(
            other.system,
            other.initial_state,
            theta,
            inputs=optimal_inputs(other, result),
            options=options,
        )
        actuators = replay_actuators(run, other, settings, result)
        constraints = replay_checks(run, other, settings, result.window, actuators)
        checks.append(
            {
                "scenario": number,
                "factors": dict(scenario),
                "words": scenario_words(scenario),
                "resimulation_status": run.status,
                "constraints": constraints,
                "constraints_hold": bool(run.success)
                and all(c["holds"] for c in constraints.values()),
                "margin": other.margin,
            }
        )
    return checks


def margin_summary(checks: list[dict]) -> dict:
    """The smallest strain (taut) and spin slacks over corner replays, and where."""
    summary = {}
    for kind in ("taut", "spin"):
        rows = [
            (c["min_slack"], check["words"], name)
            for check in checks
            for name, c in check["constraints"].items()
            if name.startswith(kind)
        ]
        if rows:
            slack, words, name = min(rows)
            summary[f"min_{kind}_slack"] = slack
            summary[f"min_{kind}_at"] = f"{words} ({name})"
    summary["holds"] = all(check["constraints_hold"] for check in checks)
    return summary


def scenario_words(scenario: Mapping[str, float]) -> str:
    """A scenario as words: ``EA x1.1, separation_rate x0.99`` (``nominal`` if none)."""
    changed = [
        f"{key} {value:g}" if key == "reel_lag_s" else f"{key} x{value:g}"
        for key, value in scenario.items()
        if value != (0.0 if key == "reel_lag_s" else 1.0)
    ]
    return ", ".join(changed) if changed else "nominal"
