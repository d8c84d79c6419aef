"""After the manoeuvre: the settle window of a free duration and the angular-momentum refusal.

A free-duration design's window runs on for a settle window after the reel stops
(:func:`tssopt.optimal.manoeuvre.settle_window`), in which its constraints hold and its
verification replays it; a manoeuvre whose end angular momentum rules out by a wide
margin is refused before any solve (:func:`tssopt.optimal.manoeuvre.spin_refusal`).
"""

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

from tssopt.cli import main
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.grid import Mesh, TimeMap
from tssopt.optimal.manoeuvre import (
    manoeuvre_of,
    predicted_final_spin_rate,
    settle_window,
    spin_refusal,
    spin_screen,
)
from tssopt.params import TWO_PI
from tssopt.problem import ProblemError, load_problem

PROBLEMS = Path(__file__).parent.parent / "problems"
MIN_TIME_RETRIEVAL = PROBLEMS / "variants" / "v05_min_time_retrieval.yaml"
# 300 -> 1500 from β0' = 40 on e = 0.05: angular momentum leaves β' = 0.675 (narrow).
NARROW = ["tethers.0.from=300", "tethers.0.to=1500", "initial.spin_rate=40", "orbit.e=0.05"]
# 1000 -> 800 from β0' = 0.6: β' = 1.49, which keeps the spin condition only if the reel
# stops with the line near the local horizontal; half a turn takes 2.1 rad.
BETWEEN = ["tethers.0.to=800", "initial.spin_rate=0.6"]
# 300 -> 1700: β' = 0.305, less than half of the 0.794 that spin_margin 0.1 needs (wide).
WIDE = ["tethers.0.from=300", "tethers.0.to=1700", "initial.spin_rate=40", "orbit.e=0.05"]


def test_a_time_map_of_one_phase_is_the_window_scaled_exactly():
    places = np.linspace(0.0, 1.0, 17)
    single = TimeMap(0.3, 2.5)
    np.testing.assert_array_equal(single.theta(places), 0.3 + places * 2.5)
    np.testing.assert_allclose(single.places(single.theta(places)), places, rtol=0, atol=1e-15)


def test_a_time_map_with_a_settle_is_continuous_and_its_widths_add_to_the_window():
    mesh = Mesh(breakpoints=np.array([0.0, 0.2, 0.5, 0.75, 1.0]), end=2)
    split = mesh.breakpoints[mesh.end]
    time_map = TimeMap(1.0, 0.4, 0.6, split)
    theta = time_map.theta(mesh.breakpoints)
    # The manoeuvre's 0.4 rad over s in [0, 0.5], the settle's 0.6 over [0.5, 1].
    np.testing.assert_allclose(theta, [1.0, 1.16, 1.4, 1.7, 2.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(time_map.interval_widths(mesh), np.diff(theta), atol=1e-15)
    np.testing.assert_allclose(time_map.places(theta), mesh.breakpoints, atol=1e-15)
    # (a, b, da, db): θ = θ0 + a T + b, dθ/ds = da T + db, on either side of the split.
    a, b, da, db = time_map.point_coefficients(mesh, [0.1, 0.6], [0, 2])
    T = 0.4
    np.testing.assert_allclose(1.0 + a * T + b, time_map.theta([0.1, 0.6]), atol=1e-15)
    np.testing.assert_allclose(da * T + db, [0.8, 1.2], atol=1e-15)
    with pytest.raises(ValueError, match="split"):
        TimeMap(0.0, 1.0, 0.5, 1.0)


def test_the_default_settle_is_half_a_turn_of_the_line_between_its_bounds():
    retrieval = load_problem(MIN_TIME_RETRIEVAL)
    manoeuvre = manoeuvre_of(retrieval, retrieval.optimize)
    # 1000 -> 500 from β0' = 2: eq. (10) leaves β' ≈ 11, half a turn in 0.29 rad, so the
    # least settle (0.1 orbit) holds.
    assert predicted_final_spin_rate(manoeuvre) == pytest.approx(11.0, rel=0.02)
    assert manoeuvre.settle == pytest.approx(0.1 * TWO_PI, rel=1e-12)
    assert manoeuvre.horizon == pytest.approx(manoeuvre.duration + manoeuvre.settle, rel=1e-12)
    narrow = load_problem(PROBLEMS / "deploy_min_time.yaml", NARROW)
    slow = manoeuvre_of(narrow, narrow.optimize)
    rate = predicted_final_spin_rate(slow)
    assert rate == pytest.approx(0.675, abs=1e-3)
    # π / 0.675 = 4.65 rad is more than the largest default, 0.5 orbit.
    assert slow.settle == pytest.approx(math.pi, rel=1e-12)
    fast = load_problem(MIN_TIME_RETRIEVAL, BETWEEN)
    manoeuvre = manoeuvre_of(fast, fast.optimize)
    rate = predicted_final_spin_rate(manoeuvre)
    assert 1.0 < math.pi / rate < math.pi  # between the bounds: half a turn itself
    assert settle_window(manoeuvre, fast.optimize) == pytest.approx(math.pi / rate, rel=1e-12)
    stated = load_problem(MIN_TIME_RETRIEVAL, ["optimize.settle=0.25"])
    assert manoeuvre_of(stated, stated.optimize).settle == pytest.approx(0.25 * TWO_PI)


def test_settle_is_refused_for_a_fixed_duration_and_below_zero():
    with pytest.raises(ProblemError, match=r"optimize\.settle: 0\.1 orbits, but the duration"):
        load_problem(PROBLEMS / "fig5.yaml", ["optimize.settle=0.1"])
    with pytest.raises(ProblemError, match=r"optimize\.settle"):
        load_problem(MIN_TIME_RETRIEVAL, ["optimize.settle=-0.1"])
    with pytest.raises(ValueError, match=r"optimize\.settle: -1"):
        OcpSettings(free_duration=True, settle=-1.0)


def test_the_spin_needed_after_the_stop_is_eq_12s_integral():
    """With the reel stopped, β'² − 3cos²β = C (eq. 12): a line that stops horizontal at
    β'_f keeps (1 + m)√3|cos β| iff β'_f² ≥ 3((1 + m)² − 1). Checked on the integral's own
    solution: at the vertical β'² = β'_f² + 3."""
    margin = 0.1
    needed = math.sqrt(3 * ((1 + margin) ** 2 - 1))
    assert needed == pytest.approx(0.7937, abs=1e-4)
    at_vertical = math.sqrt(needed**2 + 3)
    assert at_vertical == pytest.approx((1 + margin) * math.sqrt(3), rel=1e-12)
    problem = load_problem(PROBLEMS / "deploy_min_time.yaml", NARROW)
    settings = problem.optimize
    manoeuvre = manoeuvre_of(problem, settings)
    assert spin_refusal(manoeuvre, settings) is None  # 0.675: narrow, warned and tried
    assert "below the 0.794" in spin_screen(manoeuvre, settings)
    wide = load_problem(PROBLEMS / "deploy_min_time.yaml", WIDE)
    manoeuvre = manoeuvre_of(wide, wide.optimize)
    assert predicted_final_spin_rate(manoeuvre) == pytest.approx(0.31, abs=0.01)
    assert "cannot keep spinning" in spin_refusal(manoeuvre, wide.optimize)
    # Between 0.794 and 1.905 the stop's orientation decides: the screen says how.
    retrieval = load_problem(MIN_TIME_RETRIEVAL, BETWEEN)
    manoeuvre = manoeuvre_of(retrieval, retrieval.optimize)
    rate = predicted_final_spin_rate(manoeuvre)
    assert needed < rate < (1 + margin) * math.sqrt(3)
    angle = 90 - math.degrees(math.acos(math.sqrt((rate**2 - needed**2) / 3)))
    assert f"within {angle:.3g} deg of the local horizontal" in spin_screen(
        manoeuvre, retrieval.optimize
    )


def test_a_manoeuvre_angular_momentum_rules_out_is_refused_in_seconds(tmp_path, capsys):
    out = tmp_path / "out"
    started = time.perf_counter()
    code = main(
        ["solve", str(PROBLEMS / "deploy_min_time.yaml"), "-o", str(out), "-q"]
        + [f"--set={o}" for o in WIDE]
    )
    elapsed = time.perf_counter() - started
    assert code == 2
    message = capsys.readouterr().err
    assert "optimize.constraints.spin_margin = 0.1" in message
    assert "beta' = 0.305" in message and "cannot keep spinning" in message
    assert elapsed < 20.0  # before the baseline, the guess and any compilation


def test_a_minimum_time_retrieval_holds_its_constraints_through_the_settle(tmp_path):
    """v05 (1000 -> 500 from β0' = 2, |l0'| <= 3000), with the reel's tension loop (μl =
    60 damps the axial ringing after the stop) and two refinement rounds: the window is
    the free duration and 0.1 orbit after it, the profile holds there, the verification's
    replay covers it and its constraints hold; the time term is the manoeuvre's alone."""
    out = tmp_path / "out"
    overrides = ["control.tension.mu_l=60", "optimize.refine.rounds=2"]
    code = main(
        ["solve", str(MIN_TIME_RETRIEVAL), "-o", str(out), "-q"] + [f"--set={o}" for o in overrides]
    )
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0, summary["message"]
    duration = summary["duration_orbits"]["optimal"]
    assert 0.02 < duration < 0.06
    assert summary["settle_orbits"] == pytest.approx(0.1, rel=1e-12)
    verification = summary["verification"]
    assert verification["constraints_hold"]
    assert verification["window_orbits"] == pytest.approx(duration + 0.1, rel=1e-9)
    assert summary["objective"]["terms"]["optimal"]["time"] == pytest.approx(duration, rel=1e-9)
    profile = np.genfromtxt(out / "profile.csv", delimiter=",", names=True)
    after = profile["orbits"] > duration + 1e-6
    assert after.sum() > 10
    np.testing.assert_allclose(profile["l0_1"][after], 500.0, rtol=0, atol=1e-9)


def test_a_reel_rate_limit_keeps_the_profile_starting_at_the_separation_rate():
    """With max_rate the profile's rate at the start stays fixed to the satellites'
    separation rate (boundary.initial_rate: law); the limit bounded it to ±3000 before."""
    import dataclasses

    from tssopt.optimal.grid import initial_mesh
    from tssopt.optimal.guess import initial_guess
    from tssopt.optimal.transcription import Transcription

    problem = load_problem(MIN_TIME_RETRIEVAL, ["optimize.mesh.intervals=10"])
    settings = dataclasses.replace(problem.optimize, jit=False)
    manoeuvre = manoeuvre_of(problem, settings)
    mesh = initial_mesh(manoeuvre, settings)
    guess, _ = initial_guess(settings.guess, manoeuvre, settings, mesh, None)
    nlp = Transcription(manoeuvre, settings, mesh, guess)
    start = nlp.variables.index("P", 1, 0)
    scale = nlp.nominal["w"][start]
    assert nlp.lbw[start] * scale == nlp.ubw[start] * scale == pytest.approx(-1250.0)
    inside = nlp.variables.index("P", 1, 5)
    assert nlp.ubw[inside] * nlp.nominal["w"][inside] == pytest.approx(3000.0)
