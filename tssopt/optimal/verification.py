"""Verification of an optimum by re-simulation: states, and constraints between points.

The optimal profile and gains are replayed through IDAS with the full model
(:func:`tssopt.simulate.simulate`); :func:`verify` compares the replay with the
collocation solution at its points and checks every path constraint on the replay's
samples, between the collocation points.
"""

from __future__ import annotations

import math

import numpy as np

from tssopt.metrics import spin_margin
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import (
    LIMITS,
    active_limits,
    noise_reserves,
    spin_slack,
    taut_bound,
    taut_slack,
)
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.physics import (
    component_scales,
    relative_coordinates,
    relative_state_names,
)
from tssopt.optimal.terms import actuator_peaks, weighted_terms
from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = [
    "ACTUATOR_TOLERANCE",
    "BACKOFF_FACTOR",
    "TERM_TOLERANCE",
    "agreement",
    "failing_taut_checks",
    "replay_actuators",
    "replay_checks",
    "taut_backoff",
    "verify",
]

TERM_TOLERANCE = 0.05
"""Largest |re-simulated - collocation| of a weighted objective term, as a fraction of the
collocation's weighted total."""

ACTUATOR_TOLERANCE = 0.10
"""Largest relative difference of an actuator's peak between re-simulation and collocation."""


def verify(
    result: CollocationResult,
    collocation: Trajectory,
    optimal: Trajectory,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
) -> dict:
    """Collocation against re-simulation, and the constraints between collocation points."""
    position = {t: k for k, t in enumerate(optimal.theta)}
    rows = [position[t] for t in collocation.theta if t in position]
    # Compared in relative coordinates (χ, not α = χ + β), each state over its largest
    # magnitude in the collocation solution (at least 1e-6).
    transform = relative_coordinates(optimal.state_layout, manoeuvre.mechanism_size)
    simulated = optimal.extended_states[rows] @ transform.T
    colocated = collocation.extended_states[: len(rows)] @ transform.T
    scale = component_scales(optimal.state_layout, colocated)
    absolute = np.abs(simulated - colocated)
    difference = absolute / scale
    worst = np.unravel_index(np.argmax(difference), difference.shape)
    names = relative_state_names(optimal.state_layout, manoeuvre.mechanism_size)
    actuators = _actuator_comparison(result, collocation, optimal, manoeuvre, settings)
    checks = replay_checks(optimal, manoeuvre, settings, result.window, actuators)
    return {
        "actuators": actuators,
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
        "samples": int(np.sum(optimal.theta <= manoeuvre.theta_start + result.window + 1e-9)),
        "window_orbits": result.window / TWO_PI,  # with a free duration's settle
    }


def replay_checks(
    run: Trajectory, manoeuvre: Manoeuvre, settings: OcpSettings, window: float, actuators: dict
) -> dict:
    """Every path constraint of ``settings`` on a replay's samples in the window.

    Taut per element (one for a massless tether), the spin condition per tether, the peak
    attitude and each stated actuator limit (``actuators[name]["resimulated"]`` its peak,
    with its noise reserve); each check's least slack, where and whether it holds.
    """
    layout = run.layout
    window_end = manoeuvre.theta_start + window
    inside = run.theta <= window_end + 1e-9
    checks = {}
    for j, (first, last) in enumerate(run.system.element_slices):
        # Every element of the tether (one for a massless tether) at every sample.
        strain = run.outputs["element_strain"][inside, first:last].min(axis=1)
        tension = run.outputs["element_tension"][inside, first:last].min(axis=1)
        slack, label, _ = taut_slack(strain, tension, settings)
        floor = taut_bound(settings)[1]
        tolerance = 1e-2 * max(floor, 1e-12 if label == "tension" else 1e-9)
        k = int(np.argmin(slack))
        checks[f"taut_{j + 1}"] = {
            "min_slack": float(slack[k]),
            "theta": float(run.theta[inside][k]),
            "tolerance": tolerance,
            "holds": bool(slack[k] >= -tolerance),
        }
        if settings.spin_margin is not None:
            beta = run.state(f"beta_{j + 1}")[inside]
            rate = run.state(f"dbeta_{j + 1}")[inside]
            slack = spin_slack(beta, rate, settings.spin_margin)
            k = int(np.argmin(slack))
            tolerance = 1e-3 * math.sqrt(3)
            checks[f"spin_{j + 1}"] = {
                "min_slack": float(slack[k]),
                "theta": float(run.theta[inside][k]),
                "tolerance": tolerance,
                "holds": bool(slack[k] >= -tolerance),
                "min_plain_spin_margin": float(spin_margin(beta, rate).min()),
            }
    if settings.max_attitude is not None:
        columns = run.columns()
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
    for name, _, limit, _, _ in active_limits(settings):
        peak = actuators[name]["resimulated"]
        reserve = actuators[name].get("noise_reserve", 0.0)
        tolerance = 1e-2 * limit
        checks[name] = {
            "min_slack": limit - reserve - peak,
            "theta": actuators[name]["theta"],
            "tolerance": tolerance,
            "holds": bool(peak + reserve <= limit + tolerance),
        }
    return checks


BACKOFF_FACTOR = 1.5
"""How much beyond the re-simulation's shortfall below the taut floor the collocation's
floor is raised (:func:`taut_backoff`)."""


def taut_backoff(verification: dict, settings: OcpSettings) -> float | None:
    """How far above the taut floor the collocation should keep its tethers, or None.

    When the re-simulation goes below the floor (``min_strain`` or ``min_tension``)
    between collocation points while the collocation holds it at its points, the two
    differ by what collocation does not resolve there: on a minimum-time retrieval
    (``problems/variants/v05``) the strain rings at the tether's axial frequency and
    touches the floor at points, and its troughs in the re-simulation lie about 2e-6
    lower. The collocation's floor is then raised by ``BACKOFF_FACTOR`` times the largest
    shortfall, beyond any back-off it had (``settings.taut_backoff``), and the design
    solved again; the re-simulation is still checked against the floor itself. None when
    every taut check holds, or the collocation has no taut constraint to raise.
    """
    if settings.min_strain is None and settings.min_tension is None:
        return None
    failing = failing_taut_checks(verification)
    if not failing:
        return None
    shortfall = max(-check["min_slack"] for check in failing.values())
    return settings.taut_backoff + BACKOFF_FACTOR * shortfall


def failing_taut_checks(verification: dict) -> dict:
    """The taut checks (``taut_1`` ...) of a verification that do not hold, by name; a
    robust design's scenario replays (``scenario_replays``) as ``s2:taut_1`` ..."""
    failing = {
        name: check
        for name, check in verification.get("constraints", {}).items()
        if name.startswith("taut_") and not check["holds"]
    }
    for replay in verification.get("scenario_replays", ()):
        for name, check in replay["constraints"].items():
            if name.startswith("taut_") and not check["holds"]:
                failing[f"s{replay['scenario']}:{name}"] = check
    return failing


def replay_actuators(run, manoeuvre, settings, result) -> dict:
    """Each actuator's peak in a replay of ``result``, with its noise reserve: what
    :func:`replay_checks` reads (for a replay that has no collocation to compare with)."""
    peaks = actuator_peaks(run, manoeuvre, settings, result.gains, result.window)
    reserves = noise_reserves(
        result.gains, settings, manoeuvre.time_constant, manoeuvre.system.eccentricity
    )
    return {
        name: {"resimulated": peak["peak"], "theta": peak["theta"]}
        | ({"noise_reserve": float(reserves[name])} if name in reserves else {})
        for name, peak in peaks.items()
    }


def _actuator_comparison(result, collocation, optimal, manoeuvre, settings) -> dict:
    """Each actuator's peak at the collocation points and in the re-simulation.

    ``ratio`` re-simulated / collocation shows what the collocation did not resolve (a
    fast closed-loop mode that the scheme damps and the replay shows).
    """
    collocated = actuator_peaks(collocation, manoeuvre, settings, result.gains, result.window)
    replayed = actuator_peaks(optimal, manoeuvre, settings, result.gains, result.window)
    reserves = noise_reserves(
        result.gains, settings, manoeuvre.time_constant, manoeuvre.system.eccentricity
    )
    comparison = {}
    for name in LIMITS:
        low, high = collocated[name]["peak"], replayed[name]["peak"]
        comparison[name] = {
            "collocation": low,
            "resimulated": high,
            "theta": replayed[name]["theta"],
            "ratio": high / low if low > 0 else float("inf") if high > 0 else 1.0,
            "limit": getattr(settings, LIMITS[name][0]),
        }
        if name in reserves:
            comparison[name]["noise_reserve"] = float(reserves[name])
    return comparison


def agreement(terms: dict, settings: OcpSettings, reference: dict, actuators: dict) -> dict:
    """Every weighted objective term and every actuator's peak, collocation against replay.

    A term agrees when its weighted values differ by at most :data:`TERM_TOLERANCE` of the
    collocation's weighted total; an actuator when its peaks differ by at most
    :data:`ACTUATOR_TOLERANCE` (relative). What does not agree is what the collocation did
    not resolve: the optimum is then not reported as plainly optimal.
    """
    collocated = weighted_terms(terms["optimal_collocation"], settings, reference)
    replayed = weighted_terms(terms["optimal"], settings, reference)
    scale = max(abs(sum(collocated.values())), 1e-12)
    rows = {}
    for name, value in collocated.items():
        difference = abs(replayed[name] - value)
        rows[f"term {name}"] = {
            "collocation": value,
            "resimulated": replayed[name],
            "difference": difference,
            "tolerance": TERM_TOLERANCE * scale,
            "agrees": bool(difference <= TERM_TOLERANCE * scale),
        }
    for name, entry in actuators.items():
        low, high = entry["collocation"], entry["resimulated"]
        difference = abs(high - low) / max(abs(low), abs(high), 1e-300)
        rows[f"peak {name}"] = {
            "collocation": low,
            "resimulated": high,
            "difference": difference,
            "tolerance": ACTUATOR_TOLERANCE,
            "agrees": bool(difference <= ACTUATOR_TOLERANCE),
        }
    return rows
