"""What a solve says in words: its status and message, and its warnings.

Every sentence ``tssopt solve`` prints about a design is made here, from the numbers the
driver collected, so that the wording of a status, a mode or a limit is written once.
"""

from __future__ import annotations

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import taut_bound
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.verification import failing_taut_checks

__all__ = [
    "LIGHT_DAMPING",
    "backoff_warnings",
    "damping_warnings",
    "error_place_words",
    "failure_message",
    "gains_at_bounds",
    "mode_words",
    "solve_status",
]

LIGHT_DAMPING = 0.1
"""Below this damping ratio a pitch or roll mode is reported as lightly damped."""


def solve_status(result: CollocationResult, verification: dict, weighted: dict) -> tuple[str, str]:
    """The solve's status and its one-line message."""
    if not result.success:
        status = "infeasible" if "Infeasible" in result.status else "failed"
        return status, failure_message(result)
    if not verification["constraints_hold"]:
        failing = [k for k, c in verification["constraints"].items() if not c["holds"]]
        return "acceptable", (
            f"IPOPT {result.status}, but the re-simulation violates {', '.join(failing)} between "
            "collocation points"
        )
    if not verification.get("scenarios_hold", True):
        checks = verification.get("scenarios", [])
        if verification.get("margins", {}).get("designed"):
            checks = checks + verification["margins"]["corners"]
        failing = [_scenario_failure(check) for check in checks]
        return "acceptable", (
            f"IPOPT {result.status}, but the re-simulation of scenario(s) "
            + "; ".join(words for words in failing if words)
            + " violates a constraint"
        )
    modes = verification.get("modes", {})
    least = modes.get("optimal")
    if least is not None and modes.get("min_damping") is not None:
        if least["damping"] < modes["min_damping"]:
            return "acceptable", (
                f"IPOPT {result.status}, but the closed loop has a {mode_words(least)} at "
                f"θ = {least['theta']:.4g} rad, below optimize.constraints.min_damping = "
                f"{modes['min_damping']:g}"
            )
    if not verification["agrees"]:
        differing = [
            f"{name} ({row['collocation']:.3g} against {row['resimulated']:.3g} re-simulated)"
            for name, row in verification["agreement"].items()
            if not row["agrees"]
        ]
        return "acceptable", (
            f"IPOPT {result.status}, but collocation and re-simulation differ: "
            + "; ".join(differing)
        )
    return "optimal", (
        f"IPOPT {result.status}; objective {weighted['optimal']:.4g} against the sine law's "
        f"{weighted['baseline']:.4g} (re-simulated)"
    )


def _scenario_failure(check: dict) -> str:
    """``EA x1.1 (taut_1)``: a scenario whose replay broke a constraint ("" if none)."""
    if check["constraints_hold"]:
        return ""
    broken = [name for name, c in check["constraints"].items() if not c["holds"]]
    return f"{check['words']} ({', '.join(broken) or check['resimulation_status']})"


def failure_message(result: CollocationResult) -> str:
    """Why IPOPT's result is not an optimum, with the worst path constraint it broke."""
    if not result.constraint_margins:
        return f"IPOPT: {result.status}"
    name = min(result.constraint_margins, key=result.constraint_margins.get)
    if result.constraint_margins[name] < 0:
        return f"IPOPT: {result.status}; {result.worst[name]['message']}"
    return f"IPOPT: {result.status} (no path constraint violated at its last iterate)"


def mode_words(mode: dict) -> str:
    """'lightly damped pitch/roll mode: damping 0.04, period 26 s' and the like."""
    if mode["oscillation"] == 0:
        kind = "diverging" if mode["damping"] < 0 else "slow"
        return f"{kind} pitch/roll mode (real, {mode['rate']:.3g} rad per rad)"
    kind = "unstable" if mode["damping"] < 0 else "lightly damped"
    period = mode.get("period_s")
    return (
        f"{kind} pitch/roll mode: damping {mode['damping']:.3g}, "
        f"{mode['oscillation']:.4g} rad per rad"
        + (f", period {period:.3g} s" if period is not None else "")
    )


def damping_warnings(modes: dict) -> list[str]:
    """A warning for each design whose least damped pitch/roll mode is lightly damped."""
    warnings = []
    for name, label in (("optimal", "the optimum"), ("baseline", "the sine law")):
        mode = modes.get(name)
        if mode is not None and mode["damping"] < LIGHT_DAMPING:
            warnings.append(
                f"{label}'s closed loop has a {mode_words(mode)} at θ = {mode['theta']:.4g} "
                f"rad (optimize.constraints.min_damping = {modes.get('min_damping')} makes "
                "its damping a condition of the design)"
            )
    return warnings


def gains_at_bounds(gains: dict, settings: OcpSettings) -> list[str]:
    """A warning for every free gain that ended on a bound of ``optimize.gains``.

    Such a gain is set by the number the user typed, not by the physics: state the
    mechanism's limits (``optimize.constraints``) that make stiffer feedback costly.
    """
    warnings = []
    for name in settings.free_gains:
        value = gains[name]
        for side, bound in zip(("lower", "upper"), settings.gain_bounds[name], strict=True):
            if abs(value - bound) <= 1e-6 * max(1.0, abs(bound)):
                warnings.append(
                    f"gain {name} = {value:.6g} is at its {side} bound (optimize.gains.{name}): "
                    "the bound sets it, not the design; state the mechanism's limits "
                    "(optimize.constraints.max_offset_speed, max_offset_stroke) or other bounds"
                )
    return warnings


def backoff_warnings(rounds: list[dict], verification: dict, settings: OcpSettings) -> list:
    """What the rounds that raised the taut floor did not achieve (nothing if they did)."""
    backoff = max((entry.get("taut_backoff", 0.0) for entry in rounds), default=0.0)
    failing = failing_taut_checks(verification)
    if not backoff or not failing:
        return []
    label, floor = taut_bound(settings)
    count = sum("taut_backoff" in entry for entry in rounds)
    return [
        f"the collocation's {label} floor, raised by up to {backoff:.3g} above {floor:g} in "
        f"{count} round{'s' if count > 1 else ''}, did not keep the re-simulation's "
        f"{', '.join(failing)} above {floor:g} between collocation points"
    ]


def error_place_words(where: dict, mu_l: float = 0.0) -> str:
    """The place of the largest interval error in words, with the oscillations that the
    interval there neither resolves nor damps
    (:func:`~tssopt.optimal.modes.unresolved_oscillations`); ``mu_l`` is the design's reel
    loop gain (control.tension.mu_l)."""
    words = (
        f"in {where['component']} at θ = {where['theta']:.4g} rad (an interval of "
        f"{where['width']:.3g} rad)"
    )
    modes = where.get("unresolved") or []
    if not modes:
        return words
    words += "; there " + ", ".join(
        f"an oscillation at {m['oscillation']:.4g} rad per rad of θ ({_damping_words(m)}, "
        f"mostly {' and '.join(m['components'])}) runs {m['per_interval']:.2g}x faster than "
        "the interval resolves"
        for m in modes[:2]
    )
    words += (
        ": collocation damps what the model keeps, so smaller intervals are needed "
        "wherever it rings (a damped oscillation dies out, an undamped one rings to the "
        "window's end)"
    )
    if any(name.lstrip("d").startswith("l_") for m in modes[:2] for name in m["components"]):
        words += _axial_words(mu_l)
    return words


def _axial_words(mu_l: float) -> str:
    """What damps a tether's axial vibration, for a largest error in a separation l_j.

    Measured with nu_l = 0.002: the ideal mechanism's Fig. 5 went from 2.7e-4 to 8.0e-5
    (its 1e-4 tolerance) with mu_l = 10, to the same objective; with the 1 s lagged
    mechanism Fig. 5 stopped at 1.7e-3 with mu_l = 10 and reached 9.9e-5 with 60, Fig. 4
    1.7e-4 with 30 and 9.9e-5 with 60 (docs/optimize.md, "Known limits"). A fact, not a
    cure.
    """
    if mu_l > 0:
        return (
            f"; the reel's tension loop (control.tension.mu_l = {mu_l:g}) damps a "
            "tether's axial vibration by ζ = μl / (2 m_red ω): a stronger loop "
            "shortens its ringing, 1/(ζω) rad"
        )
    return (
        "; a tether's axial vibration is damped by the reel's tension loop, "
        "control.tension.mu_l (ζ = μl / (2 m_red ω)), with which refinement "
        "reached its tolerance on Fig. 5 and Fig. 4 (retrieve_e005.yaml, "
        "retrieve3.yaml: μl = 60)"
    )


def _damping_words(mode: dict) -> str:
    """ζ in words: "undamped" below 1e-3 (a frozen-θ eigenvalue's ±1e-5 is not a growth)."""
    return "undamped" if abs(mode["damping"]) < 1e-3 else f"ζ = {mode['damping']:.2g}"
