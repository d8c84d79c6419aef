"""Problem files a user writes (problems/variants/): each loads and runs; solved with
their defaults in the slow suite, where those measured not to converge are strict
expected failures (benchmarks/variants_results.json has the figures)."""

import json
from pathlib import Path

import pytest

from tssopt.cli import main

VARIANTS = sorted((Path(__file__).parent.parent / "problems" / "variants").glob("*.yaml"))

# Measured with benchmarks/variants.py (2 cores); a strict xfail turns red once it passes.
# (v05 was one until the solve raised the collocation's taut floor where the
# re-simulation went below it: optimal since, in 5 rounds, 22.5 s.)
NOT_YET: dict[str, str] = {}
# Solved only with a wall-time limit per IPOPT call that hands over to the fallback. (v09
# was, while its first attempt wandered for 400 iterations; since IPOPT's barrier is
# judged by the KKT error it converges with its defaults: 147 iterations, 41 s.)
# v06's first attempt wanders since (measured 2026-12-22, and on the commit of 2026-12-21
# as well; 81 iterations, 48 s when benchmarked on 2026-12-18): with the limit the
# fallback solves it (337 + 92 iterations in round 1, objective 0.3531 as benchmarked,
# 160 s); without it the suite waited more than 28 minutes.
WALL_LIMITED: set[str] = {"v06_min_time_deploy"}


@pytest.mark.parametrize("path", VARIANTS, ids=lambda p: p.stem)
def test_every_variant_loads_and_simulates(path, tmp_path):
    out = tmp_path / "out"
    sets = ["--set", "simulate.orbits=0.01", "--no-plots", "-q"]
    assert main(["simulate", str(path), "-o", str(out), *sets]) == 0


def _marked(path):
    reason = NOT_YET.get(path.stem)
    marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
    return pytest.param(path, marks=marks, id=path.stem)


@pytest.mark.slow
@pytest.mark.parametrize("path", [_marked(p) for p in VARIANTS])
def test_every_variant_is_solved_and_verified_with_its_defaults(path, tmp_path):
    out = tmp_path / "out"
    # The known failures get 120 s per IPOPT call, not the hours they could wander.
    limited = path.stem in NOT_YET or path.stem in WALL_LIMITED
    limit = ["--set", "optimize.solver.max_wall_time=120"] if limited else []
    code = main(["solve", str(path), "-o", str(out), "-q", "--no-plots", *limit])
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["status"] == "optimal", summary["message"]
    assert summary["verification"]["constraints_hold"] and summary["verification"]["agrees"]
