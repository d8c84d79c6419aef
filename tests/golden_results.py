"""The bundled designs' numbers, recorded once and compared after every change.

``python tests/golden_results.py`` solves every bundled design (``DESIGNS`` below) with
its file's settings and writes ``tests/golden/bundled_designs.json``: per design the IPOPT
status, iterations and objective of every round, the collocation, re-simulated and sine-law
objective totals, the optimal gains and duration, and the verification figures.
``tests/test_golden.py`` (slow) solves them again and compares. Re-record only for a change
of result that is explained and accepted in CHANGELOG.md.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

PROBLEMS = Path(__file__).parent.parent / "problems"
FIXTURES = Path(__file__).parent / "problems"
GOLDEN = Path(__file__).parent / "golden" / "bundled_designs.json"
# name -> (problem file, --set overrides). The coarse Fig. 5 (the ideal mechanism's, a test
# fixture since the bundled file states its lag and noise) is the default suite's check.
DESIGNS = {
    "retrieve_e005": (PROBLEMS / "retrieve_e005.yaml", ()),
    "retrieve3": (PROBLEMS / "retrieve3.yaml", ()),
    "deploy": (PROBLEMS / "deploy.yaml", ()),
    "deploy_profile": (PROBLEMS / "deploy_profile.yaml", ()),
    "deploy_min_time": (PROBLEMS / "deploy_min_time.yaml", ()),
    "retrieve_e005_coarse": (
        FIXTURES / "retrieve_e005_ideal.yaml",
        ("optimize.mesh.intervals=40", "optimize.refine.rounds=1"),
    ),
}


def design_numbers(name: str) -> dict:
    """Solve one design of ``DESIGNS`` as ``tssopt solve`` does and return its pinned numbers."""
    from tssopt.optimal import optimize
    from tssopt.optimal.output import summary_of
    from tssopt.problem import load_problem

    path, overrides = DESIGNS[name]
    problem = load_problem(path, overrides)
    report = optimize(problem)
    summary = summary_of(report, problem)
    verification = summary["verification"]
    return {
        "status": summary["status"],
        "rounds": [
            {
                "intervals": r["intervals"],
                "status": r["status"],
                "iterations": r["iterations"],
                "objective": r["objective"],
                "max_interval_error": r["max_interval_error"],
            }
            for r in summary["ipopt"]["rounds"]
        ],
        "weighted_total": summary["objective"]["weighted_total"],
        "gains": summary["gains"]["optimal"],
        "duration_orbits": summary["duration_orbits"]["optimal"],
        "verification": {
            "max_state_difference": verification["max_state_difference"],
            "max_state_difference_state": verification["max_state_difference_state"],
            "constraints_hold": verification["constraints_hold"],
            "min_slack": {k: c["min_slack"] for k, c in verification["constraints"].items()},
        },
    }


def main(names: list[str]) -> None:
    recorded = json.loads(GOLDEN.read_text()) if GOLDEN.exists() else {}
    for name in names or list(DESIGNS):
        print(f"solving {name} ...", flush=True)
        recorded[name] = design_numbers(name)
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        GOLDEN.write_text(json.dumps(recorded, indent=2, sort_keys=True) + "\n")
        print(json.dumps(recorded[name]["weighted_total"]), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
