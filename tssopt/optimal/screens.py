"""What physics rules out before any solve: closed-form checks, each naming its limit.

A problem refused here would keep IPOPT busy for minutes before it declared itself
infeasible (or never did); each check is a bound no design can beat:

- the reel: a tether that must change its length by Δ with |l0'| ≤ v needs at least
  Δ/v of θ; with |l0"| ≤ A as well and starting and ending at rest, at least
  Δ/v + v/A (or 2√(Δ/A) when the reel never reaches v) — the time-optimal bang-coast-bang
  profile;
- the initial state, which no design changes: its strain against ``min_strain`` and its
  tension against ``max_tension``.

:func:`start_damping_screen` estimates, by a grid over ``optimize.gains``, whether any
gains let a lagged offset mechanism damp the pitch and roll loop at the window's start as
``min_damping`` asks: it warns (a grid is no proof), in seconds, where IPOPT would search
for minutes.

The angular-momentum screen of the spin condition (eq. 9/10) is
:func:`tssopt.optimal.manoeuvre.spin_screen`: an estimate with rigid tethers, so it
warns rather than refuses.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from tssopt.control import OFFSET_GAINS
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.params import TWO_PI
from tssopt.trajectory import Trajectory

__all__ = [
    "initial_state_refusals",
    "minimum_reel_time",
    "reel_refusals",
    "start_damping_screen",
]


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
        fixed = settings.initial_rate not in (None, "step")
        start_rate = manoeuvre.initial_rates[j] if fixed else None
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


START_GRID = 4
"""Values per free offset gain in :func:`start_damping_screen` (4⁴ = 256 closed loops)."""


def _grid_values(low: float, high: float) -> np.ndarray:
    """``START_GRID`` values spanning [low, high] geometrically (0 and three decades up
    to ``high`` when ``low`` is 0)."""
    if low > 0:
        return np.geomspace(low, high, START_GRID)
    if high <= 0:
        return np.array([low, high])
    return np.concatenate(([low], np.geomspace(1e-3 * high, high, START_GRID - 1)))


def start_damping_screen(
    baseline: Trajectory, manoeuvre: Manoeuvre, settings: OcpSettings, rate: float | None
) -> dict | None:
    """The best damping of the pitch and roll loop at θ_start over a grid of the gains.

    With a lagged offset mechanism and ``min_damping``, the least damped controlled mode
    (:func:`tssopt.optimal.modes.mode_at`) is found at the initial state, which
    every design shares (the baseline run's first sample, the mechanism at rest), for the
    file's gains and for every point of a grid over the free offset gains' bounds
    (``optimize.gains``; :data:`START_GRID` values each, the fixed gains as given).

    Parameters
    ----------
    rate : float or None
        Ω [rad/s] (the problem's scales), to state the mode's period and the lag in s.

    Returns
    -------
    dict or None
        None when the screen does not apply (no lag, no ``min_damping``) or some grid
        point meets ``min_damping``; else ``damping`` (the best found), its ``gains``,
        ``mode`` and ``message``, a warning that names the limit.
    """
    from tssopt.optimal.modes import mode_at

    if not settings.min_damping or not manoeuvre.mechanism_size:
        return None
    free = [name for name in OFFSET_GAINS if name in settings.free_gains]
    axes = [_grid_values(*settings.gain_bounds[name]) for name in free]
    first = int(np.searchsorted(baseline.theta, manoeuvre.theta_start - 1e-12))
    theta = baseline.theta[first : first + 1]
    states = baseline.extended_states[first : first + 1]
    best = None
    for values in itertools.chain([()], itertools.product(*axes)):
        gains = dict(manoeuvre.gains, **dict(zip(free, values, strict=False)))
        inputs = manoeuvre.inputs(manoeuvre.sine_laws(), gains)
        mode = mode_at(baseline.system, inputs, theta, states, rate_unit=rate)
        if mode is None:
            continue
        if mode["damping"] >= settings.min_damping:
            return None
        if best is None or mode["damping"] > best["damping"]:
            best = {"damping": mode["damping"], "gains": gains, "mode": mode}
    if best is None:
        return None
    mode = best["mode"]
    if rate is not None:
        period = f"{mode['period_s']:.3g} s" if mode.get("period_s") else "not oscillating"
        lag = f"{manoeuvre.time_constant / rate:.3g} s"
    else:
        period = (
            f"{2 * math.pi / mode['oscillation']:.3g} rad of θ"
            if mode["oscillation"]
            else "not oscillating"
        )
        lag = f"T Ω = {manoeuvre.time_constant:.3g}"
    searched = (
        f"no gains on a grid of optimize.gains ({START_GRID} values per free offset gain)"
        if free
        else "the file's offset gains (control.offset) do not"
    )
    best["message"] = (
        f"optimize.constraints.min_damping = {settings.min_damping:g}: at the window's "
        f"start {searched} damp the pitch and roll loop better than {best['damping']:.3g} "
        f"(period {period}, the mechanism's lag {lag}; at "
        + ", ".join(f"{name} = {best['gains'][name]:.3g}" for name in OFFSET_GAINS)
        + "): this mechanism is too slow for this loop; a faster one "
        f"(control.offset.time_constant_s) or {'lower gain bounds' if free else 'other gains'}"
        " may damp it"
    )
    return best
