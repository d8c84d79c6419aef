"""Tethers with mass against the paper's massless ones, side by side in one run.

    python benchmarks/tethers.py [--repeats 3] [--solve] [--solve-repeats 1]

simulate: ``tssopt simulate`` of Fig. 3's deployment on its nylon line
(``problems/fig3-nylon.yaml``, 0.3 orbit) with its mass (8 beads) and on the massless
model (``model.tether=massless``), in fresh processes, in turn (A B A B ...), on one
filled object cache; the ratio is taken pair by pair. The massive run's own wall time
includes the massless run it writes beside itself (``massless.csv``), so the
integration alone (``wall_time_s`` of the summary) is compared too.

solve (``--solve``): ``tssopt solve`` of Fig. 5's retrieval on the Dyneema-class line
(``problems/retrieve_dyneema.yaml``) designed on the tether with its mass and on the
massless model (``model.tether=massless``, ``optimize.verify_tether=false``: the same
problem file, mechanism and mesh), in turn, cold then warm.

Writes ``tethers_results.json`` and prints a markdown table (medians).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from optimization import side_by_side, solve_once

HERE = Path(__file__).resolve().parent
PROBLEMS = HERE.parent / "problems"

SIMULATE = ("fig3-nylon", ["simulate.orbits=0.3"])
MASSLESS = ["model.tether=massless"]
SOLVE = "retrieve_dyneema"
SOLVE_MASSLESS = ["model.tether=massless", "optimize.verify_tether=false"]


def simulate_once(name: str, overrides: list[str], cache: str) -> dict:
    """One ``tssopt simulate`` in a fresh process: its wall time and the summary."""
    environment = dict(os.environ, TSSOPT_CACHE_DIR=cache)
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "out"
        command = [sys.executable, "-m", "tssopt", "simulate", str(PROBLEMS / f"{name}.yaml")]
        command += ["-o", str(out), "-q", "--no-plots"]
        for override in overrides:
            command += ["--set", override]
        started = time.perf_counter()
        completed = subprocess.run(command, capture_output=True, text=True, env=environment)
        wall = time.perf_counter() - started
        if completed.returncode != 0:
            raise RuntimeError(f"{name} {overrides}: {completed.stderr.strip()[-500:]}")
        summary = json.loads((out / "summary.json").read_text())
    return {
        "wall_s": wall,
        "status": summary["status"],
        "integration_s": summary["wall_time_s"],
        "steps": summary["solver"].get("nsteps"),
    }


def _side_by_side(case: str, massive: list[dict], massless: list[dict]) -> dict:
    """Both sides' runs, their medians and the ratio massive / massless pair by pair."""
    return side_by_side(case, ("massive", "massless"), massive, massless)


def simulate_pair(repeats: int) -> dict:
    name, overrides = SIMULATE
    with tempfile.TemporaryDirectory(prefix="tssopt-tethers-") as cache:
        simulate_once(name, overrides, cache)  # fill the cache
        simulate_once(name, overrides + MASSLESS, cache)
        massive, massless = [], []
        for _ in range(repeats):
            massive.append(simulate_once(name, overrides, cache))
            massless.append(simulate_once(name, overrides + MASSLESS, cache))
    row = _side_by_side(f"{name} {' '.join(overrides)}", massive, massless)
    row["integration_ratio_median"] = statistics.median(
        a["integration_s"] / b["integration_s"] for a, b in zip(massive, massless, strict=True)
    )
    return row


def solve_pair(repeats: int) -> dict:
    with (
        tempfile.TemporaryDirectory(prefix="tssopt-massive-") as cache_massive,
        tempfile.TemporaryDirectory(prefix="tssopt-massless-") as cache_massless,
    ):
        cold = {
            "massive": solve_once(SOLVE, [], cache_massive),
            "massless": solve_once(SOLVE, SOLVE_MASSLESS, cache_massless),
        }
        massive, massless = [], []
        for _ in range(repeats):
            massive.append(solve_once(SOLVE, [], cache_massive))
            massless.append(solve_once(SOLVE, SOLVE_MASSLESS, cache_massless))
    return {**_side_by_side(SOLVE, massive, massless), "cold": cold}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--solve", action="store_true", help="also the Fig. 5 designs")
    parser.add_argument("--solve-repeats", type=int, default=1)
    args = parser.parse_args()
    results = {"date": time.strftime("%Y-%m-%d"), "simulate": simulate_pair(args.repeats)}
    if args.solve:
        results["solve"] = solve_pair(args.solve_repeats)
    (HERE / "tethers_results.json").write_text(json.dumps(results, indent=2))
    print("| case | with mass [s] | massless [s] | ratio (paired median) |")
    print("|---|---|---|---|")
    for key in ("simulate", "solve"):
        if key in results:
            row = results[key]
            print(
                f"| {key} {row['case']} | {row['massive_median_s']:.2f} | "
                f"{row['massless_median_s']:.2f} | {row['ratio_median']:.2f} |"
            )


if __name__ == "__main__":
    main()
