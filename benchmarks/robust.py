"""A robust design over five scenarios against the nominal design, side by side in one run.

    python benchmarks/robust.py [--repeats 1] [--case fig5|min_time]

``fig5``: ``tssopt solve`` of Fig. 5's retrieval with its 1 s mechanism and sensor noise
(``problems/retrieve_e005.yaml``) as it is, and with five sampled scenarios
(``optimize.scenarios.samples``: EA uniform in [0.9, 1.1], the initial separation rate
normal about 1 with σ 0.005), in fresh processes, in turn (A B A B ...), on one object
cache filled by a first pair that is not counted. ``min_time``: the minimum-time
retrieval (``retrieve_min_time.yaml``) against the same with margins
(``retrieve_min_time_robust.yaml``: the uncertainty's eleven corners).

Writes ``robust_results.json`` and prints a markdown table (medians, the ratio pair by
pair). Issue 33's target: five scenarios on Fig. 5 within 5x the nominal wall time.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from optimization import side_by_side, solve_once

HERE = Path(__file__).resolve().parent
FIVE_SCENARIOS = (
    "optimize.scenarios={samples: {count: 5, seed: 33, parameters: "
    "{EA: {distribution: uniform, low: 0.9, high: 1.1}, "
    "separation_rate: {distribution: normal, mean: 1.0, std: 0.005}}}}"
)
CASES = {
    "fig5": (("retrieve_e005", []), ("retrieve_e005", [FIVE_SCENARIOS])),
    "min_time": (
        ("retrieve_min_time", []),
        ("retrieve_min_time_robust", []),
    ),
}


def pair(case: str, repeats: int, cache: str) -> dict:
    """The nominal and the robust solve in turn, ``repeats`` times after a warm-up pair."""
    (nominal_name, nominal_set), (robust_name, robust_set) = CASES[case]
    solve_once(nominal_name, nominal_set, cache)  # fill the object cache for both
    solve_once(robust_name, robust_set, cache)
    nominal, robust = [], []
    for _ in range(repeats):
        nominal.append(solve_once(nominal_name, nominal_set, cache))
        robust.append(solve_once(robust_name, robust_set, cache))
    return side_by_side(case, ("robust", "nominal"), robust, nominal)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--case", choices=sorted(CASES), action="append")
    arguments = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as cache:
        for case in arguments.case or ["fig5"]:
            results.append(pair(case, arguments.repeats, cache))
    (HERE / "robust_results.json").write_text(json.dumps(results, indent=2) + "\n")
    print("| case | nominal [s] | robust [s] | ratio | iterations (nominal, robust) |")
    print("|---|---|---|---|---|")
    for row in results:
        iterations = (row["nominal"][0]["iterations"], row["robust"][0]["iterations"])
        print(
            f"| {row['case']} | {row['nominal_median_s']:.1f} | {row['robust_median_s']:.1f} "
            f"| {row['ratio_median']:.2f} | {iterations[0]}, {iterations[1]} |"
        )


if __name__ == "__main__":
    main()
