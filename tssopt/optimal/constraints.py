"""The path constraints of a design, as slacks: taut tethers and a rotating line.

One statement of each, used by the NLP (:mod:`tssopt.optimal.physics`), the constraint
report of a collocation solution (:mod:`tssopt.optimal.nlp`), the verification of its
re-simulation (:mod:`tssopt.optimal.verification`) and the screen before solving
(:mod:`tssopt.optimal.manoeuvre`). A slack is >= 0 where the constraint holds.
"""

from __future__ import annotations

import numpy as np

from tssopt.metrics import spin_threshold
from tssopt.optimal.settings import OcpSettings

__all__ = ["spin_slack", "spin_slack_squared", "taut_bound", "taut_slack"]


def spin_slack(beta, rate, margin: float | None):
    """β' - (1 + margin) √3 |cos β| (eq. 11 with a margin): the line keeps rotating.

    Signed in β': a design spins in the positive sense.
    """
    return rate - spin_threshold(beta, margin or 0.0)


def spin_slack_squared(beta, rate, margin: float | None, cos):
    """β'² - 3 (1 + margin)² cos² β: :func:`spin_slack` squared, smooth for the NLP.

    With β' >= 0 imposed beside it, it holds exactly where :func:`spin_slack` does; ``cos``
    is the cosine of the expression's kind (``casadi.cos`` for the NLP). The factor 3 is
    written as such, not as √3², to keep the NLP's numbers (and the golden results).
    """
    margin = margin if margin is not None else 0.0
    return rate**2 - 3 * (1 + margin) ** 2 * cos(beta) ** 2


def taut_bound(settings: OcpSettings) -> tuple[str, float]:
    """Which quantity keeps a tether taut (``"tension"`` or ``"strain"``) and its floor."""
    if settings.min_tension is not None:
        return "tension", settings.min_tension
    return "strain", settings.min_strain if settings.min_strain is not None else 0.0


def taut_slack(strain, tension, settings: OcpSettings) -> tuple[np.ndarray, str, np.ndarray]:
    """(slack, the quantity's name, its values): tension or strain above its floor."""
    label, bound = taut_bound(settings)
    quantity = tension if label == "tension" else strain
    return quantity - bound, label, quantity


# The mechanism's and the tether's limits: name -> (OcpSettings field, point output,
# whether the output is the quantity squared, whether the limit bounds |quantity|).
LIMITS = {
    "offset_stroke": ("max_offset_stroke", "offset_stroke_sq", True, False),
    "offset_speed": ("max_offset_speed", "offset_speed_sq", True, False),
    "max_tension": ("max_tension", "tension", False, False),
    "reel_power": ("max_reel_power", "reel_power", False, True),
}


LIMIT_LABELS = {
    "offset_stroke": "offset stroke",
    "offset_speed": "offset speed",
    "max_tension": "tension",
    "reel_power": "reel power",
}


def active_limits(settings: OcpSettings) -> list[tuple[str, str, float, bool, bool]]:
    """(name, point output, limit, squared, two-sided) of every limit the settings give."""
    active = []
    for name, (field, output, squared, two_sided) in LIMITS.items():
        limit = getattr(settings, field)
        if limit is not None:
            active.append((name, output, float(limit), squared, two_sided))
    return active


def actuator_quantity(values: np.ndarray, squared: bool) -> np.ndarray:
    """|quantity| from a point output (the square root of a squared one)."""
    return np.sqrt(np.maximum(values, 0.0)) if squared else np.abs(values)
