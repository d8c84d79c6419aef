"""The free gains from one refinement round to the next: trust region and damping.

With a lagged offset mechanism the closed loop can go unstable between two rounds, so
each round's free offset gains stay within :data:`TRUST_FACTOR` of the last round's
(:func:`gain_trust_region`); a round whose closed loop is too little damped adds a
linear condition on the gains (:func:`damping_condition`), and the next round starts
from the nearest gains that meet every condition (:func:`gains_meeting`).
"""

from __future__ import annotations

import numpy as np

from tssopt.ocp_settings import OFFSET_GAINS, OcpSettings
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.modes import damping_cut
from tssopt.optimal.nlp import CollocationResult
from tssopt.simulate import sampled_trajectory
from tssopt.trajectory import Trajectory

__all__ = [
    "DAMPING_MARGIN",
    "TRUST_FACTOR",
    "collocation_trajectory",
    "damping_condition",
    "gain_trust_region",
    "gains_meeting",
    "on_trust_edge",
    "optimal_inputs",
]

TRUST_FACTOR = 3.0
"""With a lagged mechanism each round's free offset gains stay within this factor of the
last round's (continuation in the gains: measured on Fig. 4, the first round otherwise
jumps to an unstable closed loop, least damping -0.25)."""

DAMPING_MARGIN = 0.01
"""What a damping condition asks beyond ``min_damping`` (the replay's modes differ a little)."""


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


def on_trust_edge(value: float, edges: tuple, settings: OcpSettings, name: str) -> bool:
    """True when a gain ends on its trust region's edge where that is not its own bound."""
    bounds = settings.gain_bounds[name]
    for edge, bound in zip(edges, bounds, strict=True):
        own = abs(edge - bound) <= 1e-9 * max(1.0, abs(bound))
        if not own and abs(value - edge) <= 1e-6 * max(1.0, abs(edge)):
            return True
    return False


def damping_condition(
    manoeuvre: Manoeuvre, settings: OcpSettings, result: CollocationResult, box: dict
) -> dict | None:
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
        collocation_trajectory(manoeuvre, result),
        lambda gains: manoeuvre.inputs(laws, gains),
        dict(result.gains),
        settings.free_gains,
        settings.min_damping + DAMPING_MARGIN,
        bounds={name: box.get(name, settings.gain_bounds[name]) for name in settings.free_gains},
    )


def optimal_inputs(manoeuvre: Manoeuvre, result: CollocationResult):
    """The model inputs of an optimum: its profile and gains with eq. (17), as the
    manoeuvre's reel follows the profile (:meth:`Manoeuvre.reeled`)."""
    return manoeuvre.inputs(manoeuvre.reeled(result.profile_laws()), result.gains)


def collocation_trajectory(manoeuvre: Manoeuvre, result: CollocationResult) -> Trajectory:
    """The collocation solution at its distinct points, with the model's outputs there."""
    unique, first = np.unique(result.theta, return_index=True)
    nx = manoeuvre.model.n_states
    return sampled_trajectory(
        manoeuvre.system,
        unique,
        result.states[first, :nx],
        optimal_inputs(manoeuvre, result),
        mechanism=result.states[first, nx:],
        status="success" if result.success else "failed",
        message=result.status,
    )
