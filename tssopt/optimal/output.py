"""What ``tssopt solve`` writes: profile, runs, summary, report and plots.

The files of :data:`SOLVE_FILES` and the plots, from an
:class:`~tssopt.optimal.driver.OptimizationReport`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tssopt.control import GAINS
from tssopt.metrics import trajectory_metrics
from tssopt.ocp_settings import OBJECTIVE_TERMS
from tssopt.optimal.constraints import LIMIT_LABELS
from tssopt.optimal.driver import OptimizationReport
from tssopt.optimal.messages import error_place_words
from tssopt.params import TWO_PI
from tssopt.tether_report import plot_tether_shape, shape_columns

if TYPE_CHECKING:
    from tssopt.problem import Problem

__all__ = ["SOLVE_FILES", "TETHER_FILES", "metrics_side_by_side", "summary_of", "write_solution"]


def metrics_side_by_side(report: OptimizationReport) -> dict:
    """trajectory_metrics of the optimum (re-simulated) and of the baseline (None for a
    run that is not there: an interrupted solve is not re-simulated)."""
    return {
        label: trajectory_metrics(run) if run is not None else None
        for label, run in (("optimal", report.optimal), ("baseline", report.baseline))
    }


SOLVE_FILES = (
    "profile.csv",
    "optimal.csv",
    "baseline.csv",
    "collocation.csv",
    "summary.json",
    "report.md",
)
"""What every solve writes (and the plots, unless told not to)."""

TETHER_FILES = ("tether_replay.csv", "tether_shape.csv")
"""What a solve with tethers of mass writes too: the replay on them
(:mod:`tssopt.optimal.tether_check`), the shape of the tethers with mass."""


def profile_columns(report: OptimizationReport, metres_per_unit: float) -> dict:
    """θ and every tether's l0, l0', l0" at the NLP points, and the jerk of their interval,
    nondimensional (L_ref, per radian of θ: what ``guess:`` reads), and l0 in metres
    (``l0_j_m``, at the problem's scales: what a ``table`` law of an SI problem reads)."""
    result = report.result
    theta = np.unique(result.theta)
    columns = {"theta": theta, "orbits": theta / TWO_PI}
    laws = result.profile_laws()
    for j, law in enumerate(laws, start=1):
        length, rate, acceleration, jerk = law.derivatives(theta)
        columns[f"l0_{j}"] = length
        columns[f"dl0_{j}"] = rate
        columns[f"ddl0_{j}"] = acceleration
        columns[f"dddl0_{j}"] = jerk
    for j in range(1, len(laws) + 1):
        columns[f"l0_{j}_m"] = columns[f"l0_{j}"] * metres_per_unit
    return columns


_UNITS = {  # limit name -> (ReferenceScales unit, SI unit)
    "offset_stroke": ("length", "m"),
    "offset_speed": ("speed", "m/s"),
    "max_tension": ("force", "N"),
    "reel_power": ("power", "W"),
}


def actuator_summary(report: OptimizationReport, problem: Problem) -> dict:
    """Peak stroke, speed, tension and reel power: optimum (collocation and re-simulated)
    and sine law, with the limits and their margins, nondimensional and in SI units."""
    summary = {
        "units": "nondimensional (L_ref, L_ref Ω, m2 L_ref Ω², m2 L_ref² Ω³); *_si in SI",
        "scales_assumed_table1": problem.scales_assumed,
    }
    compared = report.verification.get("actuators", {})
    for name, (unit, si) in _UNITS.items():
        factor = getattr(problem.scales, unit)
        entry = dict(compared.get(name, {}))
        entry["baseline"] = report.baseline_actuators.get(name, {}).get("peak")
        limit = entry.get("limit")
        if limit is not None and "resimulated" in entry:
            entry["margin"] = limit - entry.get("noise_reserve", 0.0) - entry["resimulated"]
        for key in ("collocation", "resimulated", "baseline", "limit", "noise_reserve", "margin"):
            if entry.get(key) is not None:
                entry[f"{key}_si"] = entry[key] * factor
        entry["si_unit"] = si
        summary[name] = entry
    return summary


def summary_of(report: OptimizationReport, problem: Problem) -> dict:
    """The JSON summary: status, solver, objective terms, gains, metrics, verification."""
    result = report.result
    kept = _kept_round(report)  # the round whose optimum is kept (a failed one has no errors)
    return {
        "status": report.status,
        "message": report.message,
        "warnings": report.warnings,
        "ipopt": {
            "status": result.status,
            "iterations": sum(r["iterations"] for r in report.rounds),
            "time_s": report.timing["ipopt_s"],
            "rounds": report.rounds,
        },
        "timing_s": report.timing,
        "objective": {
            "weights": dict(report.settings.weights),
            "attitude_weights": dict(report.settings.attitude_weights),
            "weighted_total": report.weighted,
            "terms": report.terms,
            "reference": report.reference,
            "reference_note": "each weighted term is divided by its reference: the sine "
            "law's value, but for effort the minimum-jerk rest-to-rest profile's 720 Δ²/T⁵",
        },
        "gains": {"optimal": result.gains, "baseline": dict(report.manoeuvre.gains)},
        "duration_orbits": {
            "optimal": result.duration / TWO_PI,
            "baseline": report.manoeuvre.duration / TWO_PI,
        },
        "settle_orbits": result.settle / TWO_PI,
        "metrics": metrics_side_by_side(report),
        "verification": report.verification,
        "actuators": actuator_summary(report, problem),
        "collocation_constraint_margins": result.constraint_margins,
        "mesh": {
            "intervals": result.mesh.intervals,
            "degree": report.settings.degree,
            "points": report.settings.points,
            "largest_interval_error": kept.get("max_interval_error"),
            "largest_error_at": kept.get("largest_error_at"),
        },
        "tether_check": _tether_check_summary(report.tether_check, problem),
        "massless_check": _tether_check_summary(report.massless_check, problem),
        "problem": problem.echo(),
    }


def _tether_check_summary(check: dict, problem: Problem) -> dict | None:
    """A replay on the other tether model (with mass, or massless), with the tethers' mass
    and the actuators' peaks in SI units too (None when the solve made none)."""
    if not check:
        return None
    summary = dict(check)
    summary["model"] = dict(
        check["model"],
        tether_mass_kg=[mass * problem.scales.mass for mass in check["model"]["tether_mass"]],
    )
    actuators = {}
    for name, (unit, si) in _UNITS.items():
        factor = getattr(problem.scales, unit)
        entry = dict(check["actuators"].get(name, {}))
        for key in ("resimulated", "massless", "limit", "noise_reserve"):
            if entry.get(key) is not None:
                entry[f"{key}_si"] = entry[key] * factor
        entry["si_unit"] = si
        actuators[name] = entry
    summary["actuators"] = actuators
    return summary


def _kept_round(report: OptimizationReport) -> dict:
    """The record of the last round with interval errors (the round whose optimum is kept)."""
    return next((r for r in reversed(report.rounds) if np.isfinite(r["max_interval_error"])), {})


def write_solution(
    report: OptimizationReport, problem: Problem, directory: Path, *, plots: bool = True
) -> list[Path]:
    """Write every file of ``tssopt solve`` into ``directory`` (``plots=False``: no PNGs,
    as in a sweep's points)."""
    from tssopt.plotting import plot_attitude, plot_profiles, plot_tethers, plt
    from tssopt.results import write_csv, write_json

    directory.mkdir(parents=True, exist_ok=True)
    written = [write_csv(directory / "profile.csv", profile_columns(report, problem.scales.length))]
    for name, trajectory in (
        ("optimal.csv", report.optimal),
        ("baseline.csv", report.baseline),
        ("collocation.csv", report.collocation),
        ("tether_replay.csv", report.tether_replay),
    ):
        if trajectory is not None:
            written.append(write_csv(directory / name, trajectory.columns()))
    shaped = _shaped_run(report)
    if shaped is not None:  # the shape of the tethers with mass (tssopt.tether_report)
        columns = shape_columns(shaped, problem.scales.length)
        written.append(write_csv(directory / "tether_shape.csv", columns))
    checks = report.verification.get("scenarios")
    if checks:  # a robust design: every scenario's replay, one row each
        written.append(write_csv(directory / "scenarios.csv", scenario_columns(checks)))
    summary = summary_of(report, problem)
    written.append(write_json(directory / "summary.json", summary))
    shown = [
        (run, label)
        for run, label in (
            (report.optimal, "optimal (re-simulated)"),
            (report.baseline, "sine law"),
            (report.tether_replay, "optimal on the tethers with mass"),
        )
        if run is not None
    ]
    runs, labels = [run for run, _ in shown], [label for _, label in shown]
    figures = {
        "attitude.png": lambda: plot_attitude(runs, labels, title=f"{problem.name}: attitude"),
        "tethers.png": lambda: plot_tethers(runs, labels, title=f"{problem.name}: tethers"),
        "profile.png": lambda: plot_profiles(report, title=f"{problem.name}: length profiles"),
    }
    if shaped is not None and plots:
        written.append(plot_tether_shape(shaped, directory, problem.scales.length))
    for name, draw in figures.items() if plots else ():
        figure = draw()
        figure.savefig(directory / name, dpi=110)
        plt.close(figure)
        written.append(directory / name)
    markdown = _report_markdown(report, problem, summary, plots=plots)
    (directory / "report.md").write_text(markdown)
    written.append(directory / "report.md")
    return written


def _shaped_run(report: OptimizationReport):
    """The run whose tethers have mass (the optimum's, or its replay on them), or None."""
    runs = (report.optimal, report.tether_replay)
    return next((run for run in runs if run is not None and run.massive), None)


def _actuator_lines(actuators: dict) -> list[str]:
    """The actuators' table of report.md (SI units)."""
    lines = [
        "",
        "## Mechanism and tether (peaks over the window, SI units"
        + (", Table 1's scales assumed" if actuators["scales_assumed_table1"] else "")
        + ")",
        "",
        "| quantity | optimal (collocation) | optimal (re-simulated) | re-sim / colloc. "
        "| sine law | limit | noise reserve | margin |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def cell(entry, key):
        value = entry.get(f"{key}_si")
        return "—" if value is None else f"{value:.3g}"

    for name, label in LIMIT_LABELS.items():
        entry = actuators[name]
        ratio = entry.get("ratio")
        lines.append(
            f"| {label} [{entry['si_unit']}] | {cell(entry, 'collocation')} | "
            f"{cell(entry, 'resimulated')} | {'—' if ratio is None else f'{ratio:.3g}'} | "
            f"{cell(entry, 'baseline')} | {cell(entry, 'limit')} | "
            f"{cell(entry, 'noise_reserve')} | {cell(entry, 'margin')} |"
        )
    return lines


def _model_words(model: dict) -> str:
    return ", ".join(
        f"{kind} {count} ({mass:.3g} kg deployed at most)"
        for kind, count, mass in zip(
            model["tether"], model["elements"], model["tether_mass_kg"], strict=True
        )
    )


def _comparison_rows(check: dict) -> list[str]:
    """The with-mass / massless table of a replay on the other tether model."""
    lines = ["| quantity | with mass | massless | difference |", "|---|---|---|---|"]
    for group, rows in check["against_massless"].items():
        for name, row in rows.items():
            if "difference" in row:
                lines.append(
                    f"| {group} {name} | {row['with_mass']:.4g} | {row['massless']:.4g} | "
                    f"{row['difference']:.3g} |"
                )
            else:
                lines.append(f"| {group} {name} | {row['with_mass']} | {row['massless']} | |")
    for name, label in LIMIT_LABELS.items():
        entry = check["actuators"][name]
        limit = entry.get("limit_si")
        lines.append(
            f"| {label} [{entry['si_unit']}] | {entry['resimulated_si']:.3g} | "
            f"{entry['massless_si']:.3g} | limit {'—' if limit is None else f'{limit:.3g}'} |"
        )
    return lines


def _tether_check_lines(check: dict | None) -> list[str]:
    """report.md's replay on the tethers with their mass, beside the massless replay."""
    if check is None:
        return []
    lines = [
        "",
        f"## On the tethers with their mass ({_model_words(check['model'])})",
        "",
        "The optimum's profile and gains replayed on the tethers with their mass "
        "(tether_replay.csv), beside its replay on the massless model it was designed on. "
        f"Constraints hold: {check['constraints_hold']}.",
        "",
        *_comparison_rows(check),
        "",
    ]
    for name, entry in check["constraints"].items():
        lines.append(
            f"- {name}: smallest slack {entry['min_slack']:.3g} (tolerance "
            f"{entry['tolerance']:.1g}): {'holds' if entry['holds'] else 'VIOLATED'}"
        )
    return lines


def _massless_check_lines(check: dict | None) -> list[str]:
    """report.md's replay of a design made with the tethers' mass on massless tethers."""
    if check is None:
        return []
    return [
        "",
        f"## What the paper's massless model says of this design ({_model_words(check['model'])})",
        "",
        "The optimum, designed on the tethers with their mass, replayed on massless tethers "
        f"(the same profile, gains and feedback; {check['massless_status']}): where the "
        "two columns agree, the cheaper model would have been enough.",
        "",
        *_comparison_rows(check),
    ]


def _mode_lines(modes: dict) -> list[str]:
    """report.md's least damped pitch and roll modes (frozen-θ linearisation)."""
    if not modes:
        return []
    lines = [
        "",
        "## Closed-loop modes (pitch and roll, linearised at 101 points of the window)",
        "",
        "| design | least damping ratio | rate [rad/rad] | period [s] | at θ [rad] |",
        "|---|---|---|---|---|",
    ]
    for name, label in (("optimal", "optimum"), ("baseline", "sine law")):
        mode = modes.get(name)
        if mode is None:
            lines.append(f"| {label} | — (no offset control) | | | |")
            continue
        period = mode.get("period_s")
        lines.append(
            f"| {label} | {mode['damping']:.3g} | {mode['oscillation']:.4g} | "
            f"{'—' if period is None else f'{period:.3g}'} | {mode['theta']:.4g} |"
        )
    if modes.get("min_damping") is not None:
        lines += ["", f"Required (optimize.constraints.min_damping): {modes['min_damping']:g}."]
    return lines


def scenario_columns(checks: list[dict]) -> dict:
    """scenarios.csv: per scenario its factors (1 where unchanged), every constraint's
    smallest slack in its replay and whether they all hold (1/0)."""
    factors = sorted({key for check in checks for key in check["factors"]})
    names = list(checks[0]["constraints"])
    columns = {"scenario": [check["scenario"] for check in checks]}
    for key in factors:
        columns[key] = [check["factors"].get(key, 1.0) for check in checks]
    for name in names:
        columns[f"min_slack_{name}"] = [check["constraints"][name]["min_slack"] for check in checks]
    columns["holds"] = [int(check["constraints_hold"]) for check in checks]
    return {key: np.asarray(values, dtype=float) for key, values in columns.items()}


def _scenario_lines(verification: dict) -> list[str]:
    """The report's section on a robust design's scenarios (none for a nominal design)."""
    checks = verification.get("scenarios")
    if not checks:
        return []
    lines = [
        "",
        "## Scenarios (the same profile and gains, each scenario's system; scenarios.csv)",
        "",
        "| scenario | " + " | ".join(checks[0]["constraints"]) + " | holds |",
        "|---|" + "---|" * (len(checks[0]["constraints"]) + 1),
    ]
    for check in checks:
        slacks = " | ".join(f"{c['min_slack']:.3g}" for c in check["constraints"].values())
        lines.append(f"| {check['words']} | {slacks} | {check['constraints_hold']} |")
    return lines


def _settle_words(summary: dict) -> str:
    """Where the verified window ends, when a free duration's settle runs on after it."""
    settle = summary.get("settle_orbits", 0.0)
    if not settle:
        return ""
    duration = summary["duration_orbits"]["optimal"]
    return (
        f", over the manoeuvre's {duration:.4g} orbit and the {settle:.3g} orbit after the "
        "reel stops (optimize.settle)"
    )


def _report_markdown(
    report: OptimizationReport, problem: Problem, summary: dict, *, plots: bool = True
) -> str:
    metrics = summary["metrics"]
    terms = report.terms
    lines = [
        f"# tssopt solve: {problem.name}",
        "",
        f"**{report.status}**: {report.message}",
        "",
    ]
    lines += [f"- warning: {warning}" for warning in report.warnings]
    lines += [
        "",
        "## Objective (re-simulated optimum against the sine law, same window)",
        "",
        "| term | weight | optimal (collocation) | optimal (re-simulated) | sine law |",
        "|---|---|---|---|---|",
    ]
    for name in OBJECTIVE_TERMS:
        lines.append(
            f"| {name} | {report.settings.weights.get(name, 0.0):g} | "
            f"{terms['optimal_collocation'].get(name, float('nan')):.4g} | "
            f"{terms.get('optimal', {}).get(name, float('nan')):.4g} | "
            f"{terms['baseline'][name]:.4g} |"
        )
    lines.append(
        f"| **weighted total** | | {report.weighted['optimal_collocation']:.4g} | "
        f"{report.weighted.get('optimal', float('nan')):.4g} | "
        f"{report.weighted['baseline']:.4g} |"
    )
    lines += ["", "## Peak attitude over the run [deg] (satellite 1, tether 1)", ""]
    lines += ["| | χ | φ | γ | η | min strain | min spin margin |", "|---|---|---|---|---|---|---|"]
    for label in ("optimal", "baseline"):
        if metrics[label] is None:
            continue
        satellite = metrics[label]["satellites"][0]["max_abs_deg"]
        tether = metrics[label]["tethers"][0]
        lines.append(
            f"| {label} | {satellite['chi']:.3g} | {satellite['phi']:.3g} | "
            f"{satellite['gamma']:.3g} | {tether['max_abs_eta_deg']:.3g} | "
            f"{tether['strain']['min']:.3g} | {tether['spin_margin_min']:.3g} |"
        )
    gains = summary["gains"]
    lines += ["", "## Gains", "", "| gain | optimal | baseline |", "|---|---|---|"]
    for name in GAINS:
        lines.append(f"| {name} | {gains['optimal'][name]:.4g} | {gains['baseline'][name]:.4g} |")
    lines += _actuator_lines(summary["actuators"])
    verification = report.verification
    lines += [
        "",
        "## Verification by re-simulation (IDAS, full model, same feedback)",
        "",
        f"- largest state difference from the collocation solution: "
        f"{verification.get('max_state_difference', float('nan')):.3g} of its range "
        f"({verification.get('max_state_difference_state')}, θ = "
        f"{verification.get('max_state_difference_theta', float('nan')):.4g} rad)",
        f"- constraints hold between the collocation points: "
        f"{verification.get('constraints_hold')} ({verification.get('samples')} samples)"
        + _settle_words(summary),
        "- collocation and re-simulation agree on every weighted term (5 % of the total) and "
        f"every actuator's peak (10 %): {verification.get('agrees')}",
    ]
    for name, row in verification.get("agreement", {}).items():
        if not row["agrees"]:
            lines.append(
                f"  - {name}: {row['collocation']:.4g} (collocation) against "
                f"{row['resimulated']:.4g} (re-simulated): DIFFERS"
            )
    for name, check in verification.get("constraints", {}).items():
        lines.append(
            f"  - {name}: smallest slack {check['min_slack']:.3g} (tolerance "
            f"{check['tolerance']:.1g}): {'holds' if check['holds'] else 'VIOLATED'}"
        )
    lines += _scenario_lines(verification)
    lines += _mode_lines(verification.get("modes", {}))
    lines += _tether_check_lines(summary["tether_check"])
    lines += _massless_check_lines(summary["massless_check"])
    lines += ["", "## Mesh", ""]
    for number, entry in enumerate(report.rounds, start=1):
        raised = entry.get("taut_backoff")
        lines.append(
            f"- round {number}: {entry['intervals']} intervals, IPOPT {entry['status']} in "
            f"{entry['iterations']} iterations ({entry['solve_time_s']:.1f} s), largest "
            f"interval error {entry['max_interval_error']:.2e}"
            + (
                f"; the collocation's taut floor raised by {raised:.3g}, because the "
                "re-simulation went below it between collocation points"
                if raised
                else ""
            )
        )
    where = _kept_round(report).get("largest_error_at")
    if where is not None:
        words = error_place_words(where, report.result.gains["mu_l"])
        lines.append(f"- the largest interval error is {words}")
    if plots:
        lines += ["", "![profile](profile.png)", "", "![tethers](tethers.png)", ""]
        lines += ["![attitude](attitude.png)", ""]
        if _shaped_run(report) is not None:
            lines += ["![tether shape](tether_shape.png)", ""]
    return "\n".join(lines)
