"""How `tssopt solve` does on problem files a user writes: problems/variants/*.yaml.

    python benchmarks/variants.py              # every file, one after another
    python benchmarks/variants.py v03 v05      # those whose names start so

Each file is solved as a user would, ``tssopt solve FILE`` with its defaults, in a fresh
process (one at a time: the wall times are of a solve alone on this machine), stopped
after ``--timeout`` seconds. Written to variants_results.json and printed: status,
IPOPT iterations over all rounds, wall time, the refinement's last interval error
against its tolerance, verification, and the free gains left on a bound.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
VARIANTS = HERE.parent / "problems" / "variants"


def solve(path: Path, directory: Path, timeout: float) -> dict:
    out = directory / path.stem
    started = time.perf_counter()
    command = [sys.executable, "-m", "tssopt", "solve", str(path), "-o", str(out), "-q"]
    try:
        process = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"file": path.name, "status": "timeout", "wall_s": timeout}
    wall = time.perf_counter() - started
    if not (out / "summary.json").exists():
        return {
            "file": path.name,
            "status": "error",
            "exit": process.returncode,
            "wall_s": wall,
            "message": process.stderr.strip().splitlines()[-1:],
        }
    summary = json.loads((out / "summary.json").read_text())
    verification = summary.get("verification", {})
    return {
        "file": path.name,
        "status": summary["status"],
        "exit": process.returncode,
        "wall_s": wall,
        "ipopt_iterations": summary["ipopt"]["iterations"],
        "rounds": len(summary["ipopt"]["rounds"]),
        "fallback": any(r.get("fallback") for r in summary["ipopt"]["rounds"]),
        "largest_interval_error": summary["mesh"]["largest_interval_error"],
        # Where it is, and the oscillations there that the interval cannot resolve.
        "largest_error_at": summary["mesh"].get("largest_error_at"),
        "constraints_hold": verification.get("constraints_hold"),
        "agrees": verification.get("agrees"),
        "gains_at_bounds": [w for w in summary["warnings"] if "bound" in w and "gain" in w],
        "objective": summary["objective"]["weighted_total"],
        "message": summary["message"],
    }


def _where(row: dict) -> str:
    """The largest interval error's component and θ, and the fastest oscillation there
    that its interval does not resolve."""
    where = row.get("largest_error_at")
    if not where:
        return ""
    text = f"in {where['component']} at θ = {where['theta']:.3g}"
    modes = where.get("unresolved") or []
    if modes:
        text += f" ({modes[0]['oscillation']:.0f} rad/rad, {modes[0]['per_interval']:.1f}x)"
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("only", nargs="*", help="file name prefixes (default: all)")
    parser.add_argument("--timeout", type=float, default=600.0)
    arguments = parser.parse_args()
    files = sorted(VARIANTS.glob("*.yaml"))
    if arguments.only:
        files = [f for f in files if any(f.name.startswith(p) for p in arguments.only)]
    results_path = HERE / "variants_results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    with tempfile.TemporaryDirectory() as temporary:
        for path in files:
            row = solve(path, Path(temporary), arguments.timeout)
            results[path.name] = row
            print(
                f"{path.name:30s} {row['status']:11s} {row['wall_s']:6.1f} s "
                f"{row.get('ipopt_iterations', '-')!s:>5} it  "
                f"error {row.get('largest_interval_error') or float('nan'):.1e}  "
                f"bounds {len(row.get('gains_at_bounds', []))}  {_where(row)}",
                flush=True,
            )
            results_path.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
