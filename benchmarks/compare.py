"""Before and after, side by side: ``tssopt solve`` of one code against another's.

    python benchmarks/compare.py --before REF [--repeats 2] [CASE ...]

``REF`` is a git revision (checked out into a temporary worktree) or the directory of
another checkout. Each case is solved by both, in turn, in fresh processes: first on an
empty object cache each (compiling everything), then ``repeats`` times each on its filled
cache, alternating before and after so that a drift of the machine's speed falls on both.
Both read this checkout's problem files. Writes ``compare_results.json`` and prints a
markdown table (medians of the warm runs, their ratio after / before).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from optimization import satellite_overrides, solve_once

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


CASES = {
    "fig5": ("retrieve_e005", []),
    "fig4": ("retrieve3", []),
    "fig3": ("deploy", []),
    "sats3": ("retrieve3", satellite_overrides(3)),  # profile only, 50 intervals, one round
    "sats4": ("retrieve3", satellite_overrides(4)),
    "sats6": ("retrieve3", satellite_overrides(6)),
    "v04": ("variants/v04_retrieve3_short", []),  # three bodies, profile, a user's file
}


def compare(case: str, before: str, repeats: int) -> dict:
    """Cold runs of both, then ``repeats`` warm pairs, before and after in turn."""
    name, overrides = CASES[case]
    with (
        tempfile.TemporaryDirectory(prefix="tssopt-before-") as cache_before,
        tempfile.TemporaryDirectory(prefix="tssopt-after-") as cache_after,
    ):
        runs = {"before": [], "after": []}
        cold = {
            "before": solve_once(name, overrides, cache_before, before),
            "after": solve_once(name, overrides, cache_after, str(ROOT)),
        }
        for _ in range(repeats):
            runs["before"].append(solve_once(name, overrides, cache_before, before))
            runs["after"].append(solve_once(name, overrides, cache_after, str(ROOT)))
    row = {"cold": cold, "runs": runs}
    for side in ("before", "after"):
        row[side] = {
            key: statistics.median(run[key] for run in runs[side])
            for key in ("wall_s", "iterations", "build_s", "ipopt_s", "interval_errors_s")
        }
    row["ratio"] = row["after"]["wall_s"] / row["before"]["wall_s"]
    row["cold_ratio"] = cold["after"]["wall_s"] / cold["before"]["wall_s"]
    print(
        f"[compare] {case}: first run {cold['before']['wall_s']:.1f} -> "
        f"{cold['after']['wall_s']:.1f} s; then {row['before']['wall_s']:.1f} -> "
        f"{row['after']['wall_s']:.1f} s (x{row['ratio']:.2f})",
        flush=True,
    )
    return row


def markdown(results: dict, before: str, repeats: int) -> str:
    lines = [
        f"Before: `{before}`; after: this checkout. Warm: median of {repeats} runs each on "
        "a filled object cache; first run: an empty one.",
        "",
        "| case | first run before [s] | first run after [s] | before [s] | after [s] | "
        "after / before | iterations before / after | interval errors before / after [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for case, row in results.items():
        b, a = row["before"], row["after"]
        lines.append(
            f"| {case} | {row['cold']['before']['wall_s']:.1f} | "
            f"{row['cold']['after']['wall_s']:.1f} | {b['wall_s']:.1f} | {a['wall_s']:.1f} | "
            f"{row['ratio']:.2f} | {b['iterations']:.0f} / {a['iterations']:.0f} | "
            f"{b['interval_errors_s']:.1f} / {a['interval_errors_s']:.1f} |"
        )
    return "\n".join(lines)


def _checkout(revision: str, directory: str) -> str:
    """A directory holding ``revision``'s code: itself, or a new worktree of it."""
    if Path(revision).is_dir():
        return str(Path(revision).resolve())
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", directory, revision],
        check=True,
        capture_output=True,
    )
    return directory


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", required=True, help="git revision or checkout directory")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--output", type=Path, default=HERE / "compare_results.json")
    parser.add_argument("cases", nargs="*", help=f"some of {', '.join(CASES)} (default: all)")
    arguments = parser.parse_args()
    unknown = sorted(set(arguments.cases) - set(CASES))
    if unknown:
        parser.error(f"unknown case(s) {', '.join(unknown)}: choose from {', '.join(CASES)}")
    cases = arguments.cases or list(CASES)
    with tempfile.TemporaryDirectory(prefix="tssopt-worktree-") as directory:
        worktree = str(Path(directory) / "before")
        before = _checkout(arguments.before, worktree)
        try:
            results = {case: compare(case, before, arguments.repeats) for case in cases}
        finally:
            if before == worktree:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", worktree],
                    check=False,
                )
    arguments.output.write_text(
        json.dumps(
            {"before": arguments.before, "repeats": arguments.repeats, "results": results}, indent=1
        )
    )
    print(markdown(results, arguments.before, arguments.repeats))


if __name__ == "__main__":
    sys.exit(main())
