"""Run the benchmarks, write benchmarks/results.json and the table in benchmarks/README.md.

    python benchmarks/run.py            # full: every case, tolerance ladder, 3 repeats
    python benchmarks/run.py --quick    # Fig. 3 only, a short ladder, 1 repeat
    python benchmarks/run.py --only optimization   # one section; the other is kept
    python benchmarks/run.py --only solves         # the bundled solves only
    python benchmarks/run.py --only satellites     # the satellite sweep only (2-8)

Every figure is the median of the repeats (their spread is in results.json); ratios
are measured side by side in the same run.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import statistics
import sys
from pathlib import Path

import casadi
import numpy
import scipy

sys.path.insert(0, str(Path(__file__).resolve().parent))

import optimization
import simulation

import tssopt

HERE = Path(__file__).resolve().parent
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "tssopt": tssopt.__version__,
        "casadi": casadi.__version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
    }


def _report(run):
    print(f"  {run.method:22s} rtol {run.rtol:.0e}  {run.median:8.3f} s  error {run.error:.1e}")
    return run


def simulation_benchmarks(quick: bool) -> dict:
    cases = ["fig3"] if quick else list(simulation.CASES)
    repeats = 1 if quick else 3
    tssopt_ladder = [1e-7, 1e-8, 1e-9] if quick else [1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
    scipy_ladder = [1e-6, 1e-7, 1e-8] if quick else [1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    results = {}
    for case in cases:
        print(f"[simulation] {case}: reference (rtol 1e-12)", flush=True)
        ref, scale, spread = simulation.reference(case)
        runs = []
        for label in simulation.TSSOPT_METHODS:
            for rtol in tssopt_ladder:
                runs.append(_report(simulation.run_tssopt(case, label, rtol, repeats, ref, scale)))
        for method in simulation.SCIPY_METHODS:
            for rtol in scipy_ladder:
                runs.append(_report(simulation.run_scipy(case, method, rtol, repeats, ref, scale)))
        default = next(r for r in runs if r.method == "tssopt idas-dae" and r.rtol == 1e-8)
        target = max(default.error, 10 * spread)
        best = simulation.matched(runs, target)
        baseline = best.get("tssopt idas-dae", default)
        comparison = {
            method: {
                "rtol": run.rtol,
                "wall_median_s": run.median,
                "error": run.error,
                "ratio_to_tssopt_idas_dae": run.median / baseline.median,
            }
            for method, run in sorted(best.items(), key=lambda item: item[1].median)
        }
        results[case] = {
            "reference_spread_idas_vs_cvodes": spread,
            "target_error": target,
            "matched": comparison,
            "unmatched_methods": sorted({r.method for r in runs} - set(best)),
            "runs": [r.as_dict() for r in runs],
        }
    print("[simulation] build times (fresh processes)", flush=True)
    results["build_3_satellites"] = simulation.build_times(repeats)
    return results


def _fmt(seconds: float) -> str:
    return f"{seconds:.3f}" if seconds < 10 else f"{seconds:.1f}"


def measured(info: dict, repeats: int, quick: bool) -> str:
    """The line that says when, where and how a section was measured."""
    return (
        f"Measured {info['date']} on {info['cpu']} ({info['cores']} cores), Python "
        f"{info['python']}, CasADi {info['casadi']}, NumPy {info['numpy']}, SciPy "
        f"{info['scipy']}, tssopt {info['tssopt']}; median of {repeats} runs "
        f"({'quick' if quick else 'full'} mode)."
    )


def markdown(results: dict) -> str:
    machines = results.get("machines", {})
    simulation_info = machines.get("simulation", results["machine"])
    lines = [
        "### Simulation at matched accuracy",
        "",
        measured(simulation_info, results["repeats"], results["quick"]),
        "",
        "Each method's fastest run whose final-state error is at most the target (the error "
        "of `tssopt idas-dae` at its default rtol 1e-8, or ten times the reference's own "
        "uncertainty).",
        "",
    ]
    for case, data in results["simulation"].items():
        if case == "build_3_satellites":
            continue
        lines += [
            f"**{case}** (target error {data['target_error']:.1e}; reference IDAS vs CVODES at "
            f"1e-12: {data['reference_spread_idas_vs_cvodes']:.1e})",
            "",
            "| method | rtol | wall [s] | error | time / tssopt idas-dae |",
            "|---|---|---|---|---|",
        ]
        for method, row in data["matched"].items():
            lines.append(
                f"| {method} | {row['rtol']:.0e} | {_fmt(row['wall_median_s'])} | "
                f"{row['error']:.1e} | {row['ratio_to_tssopt_idas_dae']:.2f} |"
            )
        if data["unmatched_methods"]:
            lines.append(
                f"| {', '.join(data['unmatched_methods'])} | — | — | did not reach the target "
                "on the ladder | — |"
            )
        lines.append("")
    build = results["simulation"]["build_3_satellites"]
    lines += [
        "### Building the three-satellite model and integrator",
        "",
        "| | median [s] | spread [s] |",
        "|---|---|---|",
    ]
    for name, values in build.items():
        lines.append(
            f"| {name} | {_fmt(statistics.median(values))} | {max(values) - min(values):.3f} |"
        )
    lines.append("")
    if "optimization" in results:
        optimization_info = machines.get("optimization", results["machine"])
        lines += optimization.markdown(
            results["optimization"],
            measured(optimization_info, results["repeats"], results["quick"]),
        )
    return "\n".join(lines)


def update_readme(table: str) -> None:
    readme = HERE / "README.md"
    text = readme.read_text()
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    readme.write_text(text[:start] + "\n" + table + "\n" + text[end:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one case, short ladder, 1 repeat")
    parser.add_argument("--output", type=Path, default=HERE / "results.json")
    parser.add_argument(
        "--only",
        choices=("simulation", "optimization", "solves", "satellites"),
        help="run one section and keep the other's last results from --output ('solves', "
        "'satellites': only the bundled solves or the satellite sweep of the optimisation "
        "section, keeping the rest of it)",
    )
    arguments = parser.parse_args()
    results = json.loads(arguments.output.read_text()) if arguments.only else {}
    machines = results.setdefault("machines", {})
    for section in ("simulation", "optimization"):  # results kept from an earlier run
        if section in results and "machine" in results:
            machines.setdefault(section, results["machine"])
    results.update(
        {"machine": machine(), "quick": arguments.quick, "repeats": 1 if arguments.quick else 3}
    )
    if arguments.only is None or arguments.only == "simulation":
        results["simulation"] = simulation_benchmarks(arguments.quick)
        machines["simulation"] = machine()
    if arguments.only == "solves":
        repeats = 1 if arguments.quick else 3
        results["optimization"]["bundled"] = optimization.bundled(arguments.quick, repeats)
        earlier = machines.get("optimization", {}).get("date", "earlier")
        machines["optimization"] = machine()
        results["optimization"]["note"] = (
            f"The bundled solves were measured {machines['optimization']['date']}, the "
            f"interval and satellite sweeps {earlier}."
        )
    elif arguments.only == "satellites":
        results["optimization"]["satellites"] = optimization.satellite_scaling(False, 1)
        results["optimization"]["satellites_measured"] = machine()["date"]
    elif arguments.only != "simulation":
        results["optimization"] = optimization.optimization_benchmarks(arguments.quick)
        machines["optimization"] = machine()
    arguments.output.write_text(json.dumps(results, indent=2, default=_json_default) + "\n")
    update_readme(markdown(results))
    print(f"wrote {arguments.output} and {HERE / 'README.md'}")


def _json_default(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(type(value))


if __name__ == "__main__":
    main()
