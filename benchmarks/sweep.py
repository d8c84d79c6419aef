"""What ``tssopt sweep`` buys: a 16-point sweep on 2 local dask workers against the same
16 runs one after another, and the cost per point as the points grow.

    python benchmarks/sweep.py            # 3 repeats of each, writes sweep_results.json
    python benchmarks/sweep.py --quick    # 1 repeat

The points are Fig. 5's retrieval (problems/fig5.yaml, half an orbit, 2000 samples per
orbit) at 16 initial spin rates 2.0-3.5. Every figure is the median of the repeats, in
one run on one machine; the serial runs are what a shell loop does (``tssopt simulate``,
one fresh process per point) and ``tssopt sweep --workers 1`` (one worker process).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
PROBLEM = HERE.parent / "problems" / "fig5.yaml"


def spin_rates(count: int) -> list[float]:
    return [round(2.0 + 1.5 * k / max(count - 1, 1), 6) for k in range(count)]


def sweep_file(directory: Path, count: int) -> Path:
    path = directory / f"sweep{count}.yaml"
    spec = {
        "name": f"bench{count}",
        "base": str(PROBLEM),
        "command": "simulate",
        "grid": {"initial.spin_rate": spin_rates(count)},
    }
    path.write_text(yaml.safe_dump(spec))
    return path


def timed(command: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - started


def tssopt(*arguments: str) -> list[str]:
    return [sys.executable, "-m", "tssopt", *arguments]


def serial_shell_loop(directory: Path, count: int) -> float:
    started = time.perf_counter()
    for k, rate in enumerate(spin_rates(count)):
        out = directory / f"serial-{k}"
        subprocess.run(
            tssopt(
                "simulate",
                str(PROBLEM),
                "-o",
                str(out),
                "--force",
                "-q",
                "--set",
                f"initial.spin_rate={rate}",
            ),
            check=True,
            capture_output=True,
        )
    return time.perf_counter() - started


def sweep_run(directory: Path, count: int, workers: int, tag: str) -> float:
    out = directory / f"sweep-{tag}-{count}-{workers}"
    return timed(
        tssopt(
            "sweep",
            str(sweep_file(directory, count)),
            "-o",
            str(out),
            "--force",
            "-q",
            "--workers",
            str(workers),
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    arguments = parser.parse_args()
    repeats = 1 if arguments.quick else 3
    results = {"repeats": repeats, "problem": "fig5.yaml, 0.5 orbit", "runs": {}}
    with tempfile.TemporaryDirectory() as temporary:
        directory = Path(temporary)
        cases = {
            "16 points, tssopt simulate one after another": lambda r: serial_shell_loop(
                directory, 16
            ),
            "16 points, tssopt sweep --workers 1": lambda r: sweep_run(directory, 16, 1, str(r)),
            "16 points, tssopt sweep --workers 2": lambda r: sweep_run(directory, 16, 2, str(r)),
        }
        for count in (4, 8, 32):
            cases[f"{count} points, tssopt sweep --workers 2"] = lambda r, count=count: sweep_run(
                directory, count, 2, str(r)
            )
        for label, run in cases.items():
            times = [run(r) for r in range(repeats)]
            results["runs"][label] = {"median_s": statistics.median(times), "times_s": times}
            print(f"{label:48s} {statistics.median(times):7.2f} s", flush=True)
    serial = results["runs"]["16 points, tssopt simulate one after another"]["median_s"]
    one = results["runs"]["16 points, tssopt sweep --workers 1"]["median_s"]
    two = results["runs"]["16 points, tssopt sweep --workers 2"]["median_s"]
    results["speedup_2_workers_vs_shell_loop"] = serial / two
    results["speedup_2_workers_vs_1_worker"] = one / two
    print(f"2 workers: {serial / two:.2f}x the shell loop, {one / two:.2f}x one worker")
    for count in (4, 8, 16, 32):
        median = results["runs"][f"{count} points, tssopt sweep --workers 2"]["median_s"]
        print(f"{count:3d} points on 2 workers: {median / count:.3f} s per point")
    (HERE / "sweep_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
