"""Benchmarks of ``tssopt solve``: time to solution and where it goes, and how it scales.

Each solve runs as a user runs it, ``tssopt solve FILE -q`` in a fresh process, and the
split comes from the solve's own ``summary.json``: problem build (NLP assembly and
compilation), IPOPT (of which NLP function and derivative evaluations; the rest is IPOPT
itself, mostly the KKT factorisations), the per-interval error integrations of mesh
refinement (and the first build of their integrator), and the verification by
re-simulation.

Every case runs first with an empty object cache (``TSSOPT_CACHE_DIR`` in a fresh
directory: a user's first solve of a model, compiling everything) and then ``repeats``
times with that cache filled (every later solve of a model with the same structure);
the medians are of the later runs.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"

CASES = {
    "fig5 retrieval (retrieve_e005)": ("retrieve_e005", []),
    "fig4 three-body retrieval (retrieve3)": ("retrieve3", []),
    "fig3 deployment, profile and gains (deploy)": ("deploy", []),
    "six-body retrieval (retrieve6)": ("retrieve6", []),
}
TARGETS_S = {
    "fig5 retrieval (retrieve_e005)": 10.0,
    "fig4 three-body retrieval (retrieve3)": 30.0,
    "fig3 deployment, profile and gains (deploy)": 30.0,  # issue 13
    "six-body retrieval (retrieve6)": 120.0,  # issue 13
}


def side_by_side(case: str, labels: tuple[str, str], first: list[dict], second: list) -> dict:
    """Two sides' runs in turn, their medians and the ratio first / second pair by pair."""
    ratios = [a["wall_s"] / b["wall_s"] for a, b in zip(first, second, strict=True)]
    return {
        "case": case,
        labels[0]: first,
        labels[1]: second,
        f"{labels[0]}_median_s": statistics.median(r["wall_s"] for r in first),
        f"{labels[1]}_median_s": statistics.median(r["wall_s"] for r in second),
        "ratio_median": statistics.median(ratios),
        "ratios": ratios,
    }


def solve_once(name: str, overrides: list[str], cache: str, code: str | None = None) -> dict:
    """One ``tssopt solve`` in a fresh process with the object cache ``cache``: wall time
    and the summary's own split; ``code`` runs the tssopt of another checkout (its
    directory, first on PYTHONPATH), on this checkout's problem files."""
    environment = dict(os.environ, TSSOPT_CACHE_DIR=cache)
    if code is not None:
        environment["PYTHONPATH"] = os.pathsep.join([code, environment.get("PYTHONPATH", "")])
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "out"
        command = [sys.executable, "-m", "tssopt", "solve", str(PROBLEMS / f"{name}.yaml")]
        command += ["-o", str(out), "-q"]
        for override in overrides:
            command += ["--set", override]
        started = time.perf_counter()
        completed = subprocess.run(command, capture_output=True, text=True, env=environment)
        wall = time.perf_counter() - started
        summary_path = out / "summary.json"
        if not summary_path.exists():
            raise RuntimeError(f"{name} {overrides}: {completed.stderr.strip()[-500:]}")
        summary = json.loads(summary_path.read_text())
    rounds = summary["ipopt"]["rounds"]
    iterations = sum(r["iterations"] for r in rounds)
    timing = summary["timing_s"]
    return {
        "wall_s": wall,
        "exit_code": completed.returncode,
        "status": summary["status"],
        "iterations": iterations,
        "rounds": len(rounds),
        "final_intervals": rounds[-1]["intervals"],
        "build_s": timing["build_s"],
        "ipopt_s": timing["ipopt_s"],
        "function_evaluations_s": timing["function_evaluations_s"],
        "interval_errors_s": timing["interval_errors_s"],
        "verification_s": timing["verification_s"],
        "first_round_build_s": rounds[0]["build_time_s"],
        "ipopt_per_iteration_s": timing["ipopt_s"] / max(iterations, 1),
        "objective_relative_to_sine": summary["objective"]["weighted_total"]["optimal"]
        / summary["objective"]["weighted_total"]["baseline"],
    }


def median_of(runs: list[dict]) -> dict:
    """Median of every numeric field, with the spread of the wall time."""
    keys = [k for k, v in runs[0].items() if isinstance(v, int | float)]
    out = {k: statistics.median(r[k] for r in runs) for k in keys}
    out["wall_spread_s"] = max(r["wall_s"] for r in runs) - min(r["wall_s"] for r in runs)
    out["status"] = [r["status"] for r in runs]
    return out


def cold_and_warm(name: str, overrides: list[str], repeats: int) -> dict:
    """A first run on an empty object cache, then ``repeats`` runs on the filled one."""
    with tempfile.TemporaryDirectory(prefix="tssopt-benchmark-cache-") as cache:
        cold = solve_once(name, overrides, cache)
        runs = [solve_once(name, overrides, cache) for _ in range(repeats)]
    result = median_of(runs) | {"cold": cold, "runs": runs}
    print(
        f"  first run {cold['wall_s']:.1f} s; then {result['wall_s']:.1f} s, "
        f"{result['iterations']:.0f} iterations, {result['status']}",
        flush=True,
    )
    return result


def bundled(quick: bool, repeats: int) -> dict:
    cases = list(CASES)[:1] if quick else list(CASES)
    results = {}
    for label in cases:
        name, overrides = CASES[label]
        print(f"[optimization] {label}", flush=True)
        results[label] = cold_and_warm(name, overrides, repeats) | {"target_s": TARGETS_S[label]}
    return results


def _sweep(problem: str, cases: dict[str, list[str]], repeats: int) -> dict:
    """One problem solved with each case's overrides (a first run, then ``repeats``)."""
    results = {}
    for key, overrides in cases.items():
        print(f"[optimization] {problem}, {key}", flush=True)
        results[key] = cold_and_warm(problem, overrides, repeats)
    return results


def interval_scaling(quick: bool, repeats: int) -> dict:
    """Fig. 5, one round (no refinement), N intervals graded by the spin rate (the default
    mesh: a uniform 400-interval mesh did not converge in 7 minutes)."""
    counts = (100, 200) if quick else (100, 200, 400, 800)
    cases = {
        str(count): [f"optimize.mesh.intervals={count}", "optimize.refine.rounds=0"]
        for count in counts
    }
    return _sweep("retrieve_e005", cases, repeats)


IDEAL_MECHANISM = [
    "control.offset.time_constant_s=0",
    "optimize.constraints.attitude_noise_deg=null",
    "optimize.constraints.rate_noise_deg_s=null",
    "optimize.constraints.min_damping=0",
    "control.tension.mu_l=30",
]
"""retrieve3.yaml as it was before it stated its mechanism's lag and sensor noise (the
same settings, checked when this was written): the scaling rows keep measuring one
problem across versions."""


def satellite_overrides(n: int) -> list[str]:
    """retrieve3.yaml's overrides for ``n`` equal satellites with the ideal mechanism, the
    profile only, 50 intervals, one round."""
    ones = "[" + ", ".join(["1.0"] * (n - 1)) + "]"
    return [
        *IDEAL_MECHANISM,
        f"system.bodies={n}",
        f"system.f={ones}",
        f"system.g={ones}",
        "optimize.free=[profile]",
        "optimize.mesh.intervals=50",
        "optimize.refine.rounds=0",
    ]


SCALING_ITERATIONS = 20
"""IPOPT's iteration cap in the satellite sweep: the rows up to six satellites converge in
7-16 iterations, and eight satellites were not converged after 64 (about 10 s each), so
the row measures the cost of an iteration, not a design."""


def satellite_scaling(quick: bool, repeats: int) -> dict:
    """Fig. 4's retrieval with 2-8 satellites: the profile only, 50 intervals, one round,
    at most ``SCALING_ITERATIONS`` IPOPT iterations."""
    bodies = (2, 3) if quick else (2, 3, 4, 5, 6, 7, 8)
    cap = f"optimize.solver.max_iter={SCALING_ITERATIONS}"
    cases = {str(n): [*satellite_overrides(n), cap] for n in bodies}
    return _sweep("retrieve3", cases, repeats)


def markdown(results: dict, measured: str) -> list[str]:
    lines = [
        "### Optimal design (`tssopt solve`, fresh process, including verification)",
        "",
        measured,
        "",
        *([results["note"], ""] if results.get("note") else []),
        f"Median of {results['repeats']} runs with the object cache filled (the scaling "
        "rows: of 2 in full mode); *first run*: the same solve on an empty cache, "
        "compiling the collocation functions and the interval integrator to C.",
        "",
        "| problem | first run [s] | wall [s] | target [s] | IPOPT iterations | build [s] | "
        "IPOPT [s] (functions [s]) | interval errors [s] | verification [s] | "
        "objective / sine law |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, row in results["bundled"].items():
        lines.append(
            f"| {label} | {row['cold']['wall_s']:.1f} | "
            f"{row['wall_s']:.1f} ± {row['wall_spread_s'] / 2:.1f} | "
            f"{row['target_s']:.0f} | {row['iterations']:.0f} in {row['rounds']:.0f} rounds | "
            f"{row['build_s']:.1f} | {row['ipopt_s']:.1f} ({row['function_evaluations_s']:.1f}) "
            f"| {row['interval_errors_s']:.1f} | {row['verification_s']:.1f} | "
            f"{row['objective_relative_to_sine']:.3f} |"
        )
    lines += [
        "",
        "**Intervals** (Fig. 5, spin-graded mesh, one round; time per IPOPT iteration "
        "should grow no faster than the interval count)",
        "",
        "| intervals | status | first run [s] | wall [s] | iterations | build [s] | IPOPT [s] "
        "| per iteration [ms] | per iteration / (intervals / 100) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    scaling = results["intervals"]
    smallest = min(scaling, key=int)
    base = scaling[smallest]["ipopt_per_iteration_s"]
    for count, row in scaling.items():
        relative = row["ipopt_per_iteration_s"] / base / (int(count) / int(smallest))
        lines.append(
            f"| {count} | {', '.join(sorted(set(row['status'])))} | {row['cold']['wall_s']:.1f} | "
            f"{row['wall_s']:.1f} | {row['iterations']:.0f} | {row['build_s']:.1f} | "
            f"{row['ipopt_s']:.1f} | {1e3 * row['ipopt_per_iteration_s']:.1f} | {relative:.2f} |"
        )
    lines += [
        "",
        f"**Satellites** (Fig. 4's retrieval, profile only, 50 intervals, one round, at most "
        f"{SCALING_ITERATIONS} IPOPT iterations; the first run's build is mostly compiling)",
        "",
        *(
            [f"Measured {results['satellites_measured']}, one run after the first.", ""]
            if results.get("satellites_measured")
            else []
        ),
        "| satellites | status | first run [s] (build, interval errors) | wall [s] | "
        "iterations | build [s] | IPOPT [s] | per iteration [ms] | per iteration / fewest |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    satellites = results["satellites"]
    fewest = satellites[min(satellites, key=int)]["ipopt_per_iteration_s"]
    for n, row in satellites.items():
        cold = row["cold"]
        lines.append(
            f"| {n} | {', '.join(sorted(set(row['status'])))} | {cold['wall_s']:.1f} "
            f"({cold['build_s']:.1f}, {cold['interval_errors_s']:.1f}) | {row['wall_s']:.1f} | "
            f"{row['iterations']:.0f} | {row['build_s']:.1f} | {row['ipopt_s']:.1f} | "
            f"{1e3 * row['ipopt_per_iteration_s']:.1f} | "
            f"{row['ipopt_per_iteration_s'] / fewest:.1f} |"
        )
    lines.append("")
    return lines


def optimization_benchmarks(quick: bool) -> dict:
    repeats = 1 if quick else 3
    return {
        "repeats": repeats,
        "bundled": bundled(quick, repeats),
        "note": "",
        "intervals": interval_scaling(quick, 1 if quick else 2),
        "satellites": satellite_scaling(quick, 1 if quick else 2),
    }
