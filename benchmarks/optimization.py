"""Benchmarks of ``tssopt solve``: time to solution and where it goes, and how it scales.

Each solve runs as a user runs it, ``tssopt solve FILE -q`` in a fresh process (so the
one-off compilation of the collocation functions to C is included), and the split comes
from the solve's own ``summary.json``: problem build (NLP assembly and compilation),
IPOPT (of which NLP function and derivative evaluations; the rest is IPOPT itself,
mostly the KKT factorisations), the per-interval error integrations of mesh refinement,
and the verification by re-simulation.
"""

from __future__ import annotations

import json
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
    "fig3 deployment gains (deploy)": ("deploy", []),
}
TARGETS_S = {
    "fig5 retrieval (retrieve_e005)": 10.0,
    "fig4 three-body retrieval (retrieve3)": 30.0,
    "fig3 deployment gains (deploy)": 120.0,
}


def solve_once(name: str, overrides: list[str]) -> dict:
    """One ``tssopt solve`` in a fresh process: wall time and the summary's own split."""
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "out"
        command = [sys.executable, "-m", "tssopt", "solve", str(PROBLEMS / f"{name}.yaml")]
        command += ["-o", str(out), "-q"]
        for override in overrides:
            command += ["--set", override]
        started = time.perf_counter()
        completed = subprocess.run(command, capture_output=True, text=True)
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


def bundled(quick: bool, repeats: int) -> dict:
    cases = list(CASES)[:1] if quick else list(CASES)
    results = {}
    for label in cases:
        name, overrides = CASES[label]
        print(f"[optimization] {label}", flush=True)
        runs = [solve_once(name, overrides) for _ in range(repeats)]
        results[label] = median_of(runs) | {"target_s": TARGETS_S[label], "runs": runs}
        print(
            f"  {results[label]['wall_s']:.1f} s, {results[label]['iterations']:.0f} iterations",
            flush=True,
        )
    return results


def _sweep(problem: str, cases: dict[str, list[str]], repeats: int) -> dict:
    """One problem solved with each case's overrides, ``repeats`` times each."""
    results = {}
    for key, overrides in cases.items():
        print(f"[optimization] {problem}, {key}", flush=True)
        runs = [solve_once(problem, overrides) for _ in range(repeats)]
        results[key] = median_of(runs) | {"runs": runs}
    return results


def interval_scaling(quick: bool, repeats: int) -> dict:
    """Fig. 5, one round (no refinement), uniform mesh of N intervals."""
    counts = (100, 200) if quick else (100, 200, 400, 800)
    cases = {
        str(count): [
            f"optimize.mesh.intervals={count}",
            "optimize.mesh.grading=uniform",
            "optimize.refine.rounds=0",
        ]
        for count in counts
    }
    return _sweep("retrieve_e005", cases, repeats)


def satellite_scaling(quick: bool, repeats: int) -> dict:
    """Fig. 4's retrieval with 2-6 satellites: the profile only, 50 intervals, one round."""
    bodies = (2, 3) if quick else (2, 3, 4, 6)
    cases = {}
    for n in bodies:
        ones = "[" + ", ".join(["1.0"] * (n - 1)) + "]"
        cases[str(n)] = [
            f"system.bodies={n}",
            f"system.f={ones}",
            f"system.g={ones}",
            "optimize.free=[profile]",
            "optimize.mesh.intervals=50",
            "optimize.refine.rounds=0",
        ]
    return _sweep("retrieve3", cases, repeats)


def markdown(results: dict) -> list[str]:
    lines = [
        "### Optimal design (`tssopt solve`, fresh process, including verification)",
        "",
        f"Measured {results.get('measured', '')}; median of {results['repeats']} runs "
        "(the scaling rows: of 2 in full mode).",
        "",
        "| problem | wall [s] | target [s] | IPOPT iterations | build [s] | IPOPT [s] "
        "(functions [s]) | interval errors [s] | verification [s] | objective / sine law |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for label, row in results["bundled"].items():
        lines.append(
            f"| {label} | {row['wall_s']:.1f} ± {row['wall_spread_s'] / 2:.1f} | "
            f"{row['target_s']:.0f} | {row['iterations']:.0f} in {row['rounds']:.0f} rounds | "
            f"{row['build_s']:.1f} | {row['ipopt_s']:.1f} ({row['function_evaluations_s']:.1f}) "
            f"| {row['interval_errors_s']:.1f} | {row['verification_s']:.1f} | "
            f"{row['objective_relative_to_sine']:.3f} |"
        )
    lines += [
        "",
        "**Intervals** (Fig. 5, uniform mesh, one round; time per IPOPT iteration should "
        "grow no faster than the interval count)",
        "",
        "| intervals | wall [s] | iterations | build [s] | IPOPT [s] | per iteration [ms] "
        "| per iteration / 100 intervals |",
        "|---|---|---|---|---|---|---|",
    ]
    scaling = results["intervals"]
    base = scaling[min(scaling, key=int)]["ipopt_per_iteration_s"]
    for count, row in scaling.items():
        lines.append(
            f"| {count} | {row['wall_s']:.1f} | {row['iterations']:.0f} | {row['build_s']:.1f} | "
            f"{row['ipopt_s']:.1f} | {1e3 * row['ipopt_per_iteration_s']:.1f} | "
            f"{row['ipopt_per_iteration_s'] / base:.2f} |"
        )
    lines += [
        "",
        "**Satellites** (Fig. 4's retrieval, profile only, 50 intervals, one round)",
        "",
        "| satellites | wall [s] | iterations | build [s] | IPOPT [s] | per iteration [ms] |",
        "|---|---|---|---|---|---|",
    ]
    for n, row in results["satellites"].items():
        lines.append(
            f"| {n} | {row['wall_s']:.1f} | {row['iterations']:.0f} | {row['build_s']:.1f} | "
            f"{row['ipopt_s']:.1f} | {1e3 * row['ipopt_per_iteration_s']:.1f} |"
        )
    lines.append("")
    return lines


def optimization_benchmarks(quick: bool) -> dict:
    repeats = 1 if quick else 3
    return {
        "repeats": repeats,
        "bundled": bundled(quick, repeats),
        "intervals": interval_scaling(quick, 1 if quick else 2),
        "satellites": satellite_scaling(quick, 1 if quick else 2),
    }
