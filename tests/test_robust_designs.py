"""The bundled robust designs (slow): what margins and scenarios buy, and what they cost.

``retrieve_min_time_robust.yaml`` designs the minimum-time retrieval of
``retrieve_min_time.yaml`` for the default uncertainty's corners (issue 33's
item 4): replayed at each (EA ±10 %, the separation and spin rates ±1 %, the attitude
rates, the reel's speed ±1 % and lag) it stays taut and spinning through 0.1 orbit after
the reel stops, where the nominal design goes slack. ``retrieve_e005_robust.yaml`` is
Fig. 5 designed for five sampled systems.
"""

import json
from pathlib import Path

import pytest

from tssopt.cli import main

PROBLEMS = Path(__file__).parent.parent / "problems"


def _solve(path: Path, out: Path) -> tuple[int, dict]:
    code = main(["solve", str(path), "-o", str(out), "-q", "--no-plots"])
    return code, json.loads((out / "summary.json").read_text())


@pytest.mark.slow
def test_the_minimum_time_retrieval_with_margins_stays_taut_where_the_nominal_goes_slack(
    tmp_path,
):
    _, nominal = _solve(PROBLEMS / "retrieve_min_time.yaml", tmp_path / "n")
    code, robust = _solve(PROBLEMS / "retrieve_min_time_robust.yaml", tmp_path / "r")
    assert code == 0 and robust["status"] == "optimal", robust["message"]
    margins = robust["verification"]["margins"]
    assert margins["designed"] and margins["holds"]
    assert margins["min_taut_slack"] > 0 and margins["min_spin_slack"] > 0
    assert robust["settle_orbits"] == pytest.approx(0.1)
    corners = {c["words"]: c for c in margins["corners"]}
    for words in ("EA x1.1", "EA x0.9", "separation_rate x1.01", "separation_rate x0.99"):
        assert corners[words]["constraints_hold"], words
    # The nominal design, replayed at the same corners (reported, not designed for).
    replayed = nominal["verification"]["margins"]
    assert not replayed["designed"] and not replayed["holds"]
    slack = {c["words"]: c["constraints"]["taut_1"]["min_slack"] for c in replayed["corners"]}
    assert slack["EA x1.1"] < 0 and slack["EA x0.9"] < 0
    assert slack["separation_rate x0.99"] < 0
    # What the margin costs: measured 0.0348 orbit against the nominal's 0.0344.
    cost = robust["duration_orbits"]["optimal"] / nominal["duration_orbits"]["optimal"]
    assert 0.9 < cost < 1.1


@pytest.mark.slow
def test_fig5_designed_for_five_sampled_systems_holds_in_each(tmp_path):
    code, robust = _solve(PROBLEMS / "retrieve_e005_robust.yaml", tmp_path / "r")
    assert code == 0 and robust["status"] == "optimal", robust["message"]
    checks = robust["verification"]["scenarios"]
    assert len(checks) == 5 and robust["verification"]["scenarios_hold"]
    assert all(check["constraints_hold"] for check in checks)
