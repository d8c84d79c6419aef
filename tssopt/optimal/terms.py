"""The objective's terms on any trajectory, and how they are weighed.

:func:`trajectory_terms` evaluates every term of the objective on a simulated run with
the same point function and end terms the NLP uses (:mod:`tssopt.optimal.physics`), so
the sine law, the collocation solution and its IDAS replay are compared term by term.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import simpson, trapezoid

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import LIMITS, actuator_quantity
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.physics import (
    peak_attitude,
    point_outputs,
    relative_coordinates,
    terminal_terms,
)
from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = [
    "actuator_peaks",
    "minimum_jerk_effort",
    "profile_effort",
    "sine_law_effort",
    "trajectory_terms",
    "weighted_terms",
    "weighted_total",
]


def trajectory_terms(
    trajectory: Trajectory,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    gains,
    window: float,
    effort: float,
) -> dict:
    """The objective's terms evaluated on a simulated run over [θ_start, θ_start + window].

    The integrals use the trapezoidal rule on the run's samples (which include the window's
    end); ``effort`` (∫ jerk² dθ) is computed from the profile itself.
    """
    layout = trajectory.state_layout
    theta, relative, profile, outputs = _window_outputs(
        trajectory, manoeuvre, settings, gains, window
    )
    attitude = outputs["attitude"].ravel()
    motion = outputs["offset_motion"].ravel()
    chain = manoeuvre.model.chain if trajectory.layout.formulation == "nodes" else None
    final = terminal_terms(layout, settings.target_spin_rate, chain)(
        y=relative[: layout.n_states, -1], profile=profile[-1]
    )
    peak = peak_attitude(layout, relative, settings.attitude_weights)
    # Trapezoids: the samples are not evenly spaced (collocation points are merged in).
    return {
        "attitude": float(trapezoid(attitude, x=theta)),
        "peak": 0.0 if peak is None else peak,
        "residual": float(final["residual"]),
        "effort": float(effort),
        "offset_motion": float(trapezoid(motion, x=theta)),
        "time": (window - manoeuvre.settle) / TWO_PI,  # the settle is not the manoeuvre's
        "spin": float(final["spin"]),
    }


def _window_outputs(trajectory, manoeuvre, settings, gains, window):
    """(θ, y, profile, point outputs) of a run's samples in [θ_start, θ_start + window]."""
    layout = trajectory.layout
    inside = trajectory.theta <= manoeuvre.theta_start + window + 1e-9
    theta = trajectory.theta[inside]
    profile = np.zeros((theta.size, 3 * layout.n_tethers))
    for j in range(layout.n_tethers):
        profile[:, 3 * j] = trajectory.input(f"l0_{j + 1}")[inside]
        profile[:, 3 * j + 1] = trajectory.input(f"dl0_{j + 1}")[inside]
        if layout.formulation == "nodes":  # the tether's flow reads the reel's l0''
            profile[:, 3 * j + 2] = trajectory.input(f"ddl0_{j + 1}")[inside]
    transform = relative_coordinates(trajectory.state_layout, manoeuvre.mechanism_size)
    relative = transform @ trajectory.extended_states[inside].T
    outputs = point_outputs(
        manoeuvre,
        settings,
        theta,
        relative,
        trajectory.accelerations[inside].T,
        profile.T,
        gains,
    )
    return theta, relative, profile, outputs


def actuator_peaks(
    trajectory: Trajectory, manoeuvre: Manoeuvre, settings: OcpSettings, gains, window: float
) -> dict:
    """Largest offset stroke and speed, tension and |reel power| of a run over the window.

    Nondimensional (:class:`~tssopt.ocp_settings.OcpSettings` says the units), each
    with the θ where it peaks and, for the offsets, which attachment point (``point`` k:
    the near end of tether k // 2 + 1 for even k, its far end for odd k).
    """
    theta, _, _, outputs = _window_outputs(trajectory, manoeuvre, settings, gains, window)
    peaks = {}
    for name, (_, output, squared, _) in LIMITS.items():
        quantity = actuator_quantity(outputs[output], squared)
        where, k = np.unravel_index(int(np.argmax(quantity)), quantity.shape)
        peaks[name] = {
            "peak": float(quantity[where, k]),
            "theta": float(theta[k]),
            ("point" if name.startswith("offset") else "tether"): int(where),
        }
    return peaks


def weighted_terms(terms: dict, settings: OcpSettings, reference: dict) -> dict:
    """weight · term / reference of every weighted term (reference 1 where it is not > 0)."""
    weighted = {}
    for name, weight in settings.weights.items():
        if weight:
            base = reference.get(name) or 1.0
            weighted[name] = weight * terms[name] / (base if base > 0 else 1.0)
    return weighted


def weighted_total(terms: dict, settings: OcpSettings, reference: dict) -> float:
    """Σ weight · term / reference over the weighted terms."""
    total = 0.0
    for value in weighted_terms(terms, settings, reference).values():
        total += value
    return total


def minimum_jerk_effort(manoeuvre: Manoeuvre) -> float:
    """∫ jerk² dθ of the minimum-jerk rest-to-rest profiles: 720 Δ²/T⁵ per tether.

    The reference of the effort term. The sine law's own jerk integral is smaller but
    not comparable: its acceleration jumps to zero at its end, an impulse of jerk the
    integral does not see, which any profile that ends smoothly must spread out.
    """
    change = manoeuvre.final_lengths - manoeuvre.start_lengths
    return float(np.sum(720.0 * change**2 / manoeuvre.duration**5))


def profile_effort(result: CollocationResult) -> float:
    """∫ jerk² dθ of the optimal profile (exact: the jerk is constant per interval)."""
    widths = np.diff(result.mesh_theta)
    return float(np.sum(widths[:, None] * result.jerk**2))


def sine_law_effort(manoeuvre: Manoeuvre) -> float:
    """∫ jerk² dθ of the manoeuvre's sine laws (Simpson's rule on 4001 points)."""
    theta = manoeuvre.theta_start + np.linspace(0.0, manoeuvre.duration, 4001)
    return float(
        sum(simpson(law.derivatives(theta)[3] ** 2, x=theta) for law in manoeuvre.sine_laws())
    )
