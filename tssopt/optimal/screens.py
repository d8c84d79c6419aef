"""What physics rules out before any solve: closed-form checks, each naming its limit.

A problem refused here would keep IPOPT busy for minutes before it declared itself
infeasible (or never did); each check is a bound no design can beat:

- the reel: a tether that must change its length by Δ with |l0'| ≤ v needs at least
  Δ/v of θ; with |l0"| ≤ A as well and starting and ending at rest, at least
  Δ/v + v/A (or 2√(Δ/A) when the reel never reaches v) — the time-optimal bang-coast-bang
  profile;
- the initial state, which no design changes: its strain against ``min_strain`` and its
  tension against ``max_tension``.

The angular-momentum screen of the spin condition (eq. 9/10) is
:func:`tssopt.optimal.manoeuvre.spin_screen`: an estimate with rigid tethers, so it
warns rather than refuses.
"""

from __future__ import annotations

import math

import numpy as np

from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.settings import OcpSettings
from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = ["initial_state_refusals", "minimum_reel_time", "reel_refusals"]


def minimum_reel_time(
    change: float, max_rate: float | None, max_acceleration: float | None, at_rest: bool
) -> float:
    """The least θ [rad] in which a reel changes a length by ``change`` (nondimensional).

    Parameters
    ----------
    change : float
        |l0_final - l0_start|.
    max_rate, max_acceleration : float or None
        Bounds on |l0'| [per rad] and |l0"| [per rad²].
    at_rest : bool
        Whether l0' is zero at both ends (the acceleration bound then applies).
    """
    change = abs(change)
    if change == 0.0:
        return 0.0
    accelerating = max_acceleration is not None and at_rest
    if max_rate is None:
        return 2.0 * math.sqrt(change / max_acceleration) if accelerating else 0.0
    if not accelerating:
        return change / max_rate
    if change >= max_rate**2 / max_acceleration:  # reaches the rate limit: coasts there
        return change / max_rate + max_rate / max_acceleration
    return 2.0 * math.sqrt(change / max_acceleration)


def reel_refusals(manoeuvre: Manoeuvre, settings: OcpSettings) -> list[str]:
    """Why the reel limits cannot make the length change in the time allowed (or [])."""
    if settings.max_rate is None and settings.max_acceleration is None:
        return []
    if settings.free_duration:
        allowed = settings.duration_bounds[1] * TWO_PI
        where = f"optimize.duration.max = {settings.duration_bounds[1]:g} orbit"
    else:
        allowed = manoeuvre.duration
        where = f"the manoeuvre's {manoeuvre.duration / TWO_PI:.4g} orbit (the tethers' law)"
    refusals = []
    for j in range(manoeuvre.n_tethers):
        start_rate = manoeuvre.initial_rates[j] if settings.initial_rate is not None else None
        if start_rate is not None and settings.max_rate is not None:
            if abs(start_rate) > settings.max_rate * (1.0 + 1e-9):
                refusals.append(
                    f"optimize.constraints.max_rate = {settings.max_rate:g}: tether {j + 1} "
                    f"starts reeling at {abs(start_rate):.4g} (optimize.boundary.initial_rate)"
                )
        at_rest = start_rate is not None and abs(start_rate) < 1e-12 and settings.final_rate == 0.0
        change = float(manoeuvre.final_lengths[j] - manoeuvre.start_lengths[j])
        needed = minimum_reel_time(change, settings.max_rate, settings.max_acceleration, at_rest)
        if needed > allowed * (1.0 + 1e-9):
            limits = ", ".join(
                f"{name} = {value:g}"
                for name, value in (
                    ("max_rate", settings.max_rate),
                    ("max_acceleration", settings.max_acceleration if at_rest else None),
                )
                if value is not None
            )
            refusals.append(
                f"optimize.constraints: tether {j + 1} must change its length by "
                f"{abs(change):.4g}, which with {limits} takes at least "
                f"{needed / TWO_PI:.4g} orbit, longer than {where}: no profile can do it"
            )
    return refusals


def initial_state_refusals(
    baseline: Trajectory, manoeuvre: Manoeuvre, settings: OcpSettings, newtons: float
) -> list[str]:
    """Why the initial state itself breaks a tether constraint (or []): at θ_start every
    design has the same strain and tension (the baseline run's first sample).
    ``newtons``: N per nondimensional force (m2 L_ref Ω²), for the message."""
    columns = baseline.columns()
    first = int(np.searchsorted(baseline.theta, manoeuvre.theta_start - 1e-12))
    refusals = []
    for j in range(1, manoeuvre.n_tethers + 1):
        strain = float(columns[f"strain_{j}"][first])
        tension = float(columns[f"tension_{j}"][first])
        if settings.min_strain is not None and strain < settings.min_strain:
            refusals.append(
                f"optimize.constraints.min_strain = {settings.min_strain:g}: tether {j} "
                f"starts at strain {strain:.3g} (initial state), so no design keeps it taut"
            )
        if settings.max_tension is not None and tension > settings.max_tension:
            refusals.append(
                f"optimize.constraints.max_tension: tether {j} starts at tension "
                f"{tension * newtons:.4g} N (the initial state), above the limit "
                f"{settings.max_tension * newtons:.4g} N: the initial spin already overloads it"
            )
    return refusals
