"""Screens of tssopt solve: what physics rules out is refused before any solve (exit 2)."""

import math
import time
from pathlib import Path

import numpy as np
import pytest

from tssopt.cli import main
from tssopt.control import OFFSET_GAINS
from tssopt.ocp_settings import DAMPED_FLOOR_GAINS, DEFAULT_GAIN_BOUNDS
from tssopt.optimal.manoeuvre import manoeuvre_of
from tssopt.optimal.modes import mode_at
from tssopt.optimal.screens import minimum_reel_time, start_damping_screen
from tssopt.problem import load_problem
from tssopt.simulate import simulate

PROBLEMS = Path(__file__).parent.parent / "problems"
# Fig. 5 with the ideal mechanism: a fast, well-known design for tests of the machinery.
IDEAL_FIG5 = Path(__file__).parent / "problems" / "retrieve_e005_ideal.yaml"


def test_minimum_reel_time_closed_forms():
    assert minimum_reel_time(1800.0, 5000.0, None, at_rest=True) == pytest.approx(0.36)
    assert minimum_reel_time(-1800.0, 5000.0, None, at_rest=False) == pytest.approx(0.36)
    # Rest to rest under |a| <= A only: accelerate half-way, brake the rest: 2 sqrt(Δ/A).
    assert minimum_reel_time(1800.0, None, 1e5, at_rest=True) == pytest.approx(2 * math.sqrt(0.018))
    # Both limits, the rate reached (Δ >= v²/A): Δ/v + v/A.
    assert minimum_reel_time(1800.0, 5000.0, 1e5, at_rest=True) == pytest.approx(0.36 + 0.05)
    # Both, the rate not reached: the triangle again.
    assert minimum_reel_time(100.0, 5000.0, 1e5, at_rest=True) == pytest.approx(2 * math.sqrt(1e-3))
    assert minimum_reel_time(0.0, 5000.0, 1e5, at_rest=True) == 0.0


def test_the_bang_coast_bang_profile_makes_it_in_the_minimum_time():
    # The bound is reached: accelerate at A to v, coast, brake at A; integrate it.
    change, rate, acceleration = 1800.0, 5000.0, 1e5
    total = minimum_reel_time(change, rate, acceleration, at_rest=True)
    theta = np.linspace(0.0, total, 200001)
    speed = np.minimum.reduce(
        [acceleration * theta, np.full_like(theta, rate), acceleration * (total - theta)]
    )
    covered = np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(theta))
    assert covered == pytest.approx(change, rel=1e-6)
    assert speed.max() <= rate * (1 + 1e-12)


def refused(capsys, tmp_path, path, *overrides):
    """Exit code, stderr and wall time of tssopt solve; a refusal writes nothing."""
    started = time.perf_counter()
    arguments = [item for o in overrides for item in ("--set", o)]
    out = tmp_path / "out"
    code = main(["solve", str(path), "-o", str(out), "-q", *arguments])
    assert code != 2 or not out.exists()
    return code, capsys.readouterr().err, time.perf_counter() - started


def test_a_reel_too_slow_for_the_duration_is_refused_at_once(capsys, tmp_path):
    # 200 -> 2000 at |l0'| <= 1000 takes 1.8 rad = 0.286 orbit; the duration may be 0.2.
    code, error, wall = refused(
        capsys,
        tmp_path,
        PROBLEMS / "deploy_min_time.yaml",
        "optimize.constraints.max_rate=1000",
        "optimize.duration.max=0.2",
        # The file's reel steps its speed at the start (initial_rate: step); held to the
        # law's rate it would start over the limit as well.
        "optimize.boundary.initial_rate=law",
    )
    assert code == 2 and wall < 30.0
    assert "infeasible before any solve" in error
    assert "max_rate = 1000" in error and "0.2865 orbit" in error
    assert "optimize.duration.max = 0.2 orbit" in error
    # It starts at the sine law's initial rate, Δ/4τ = 1800 per rad, above 1000 too.
    assert "tether 1 starts reeling at 1800" in error


def test_a_fixed_duration_too_short_for_the_reel_is_refused(capsys, tmp_path):
    # retrieve_e005: 1000 -> 500 in 0.1 orbit (0.628 rad) needs |l0'| >= 796 on average.
    code, error, _ = refused(capsys, tmp_path, IDEAL_FIG5, "optimize.constraints.max_rate=700")
    assert code == 2
    assert "tether 1 must change its length by 500" in error
    assert "the manoeuvre's 0.1 orbit" in error


def test_an_initial_state_that_breaks_a_tether_limit_is_refused(capsys, tmp_path):
    # retrieve_e005 starts at strain 6.7e-5 (C = 1e8): tension 0.91 N at Table 1's scales.
    code, error, _ = refused(capsys, tmp_path, IDEAL_FIG5, "optimize.constraints.max_tension_N=0.5")
    assert code == 2
    assert "max_tension: tether 1 starts at tension" in error and "above the limit 0.5 N" in error
    code, error, _ = refused(capsys, tmp_path, IDEAL_FIG5, "optimize.constraints.min_strain=0.001")
    assert code == 2
    assert "min_strain = 0.001: tether 1 starts at strain 6.7e-05" in error


def _fig3_with_a_mechanism(time_constant_s: float, gains: str = "{}"):
    """deploy.yaml (Fig. 3, β0' = 280, 1183 N at the start, min_damping 0.1) with another
    lag and ``gains`` as its gain bounds (the default ones: no derivative floor, since the
    file states min_damping)."""
    return load_problem(
        PROBLEMS / "deploy.yaml",
        [
            f"control.offset.time_constant_s={time_constant_s}",
            "control.offset.mu_alpha=0.1",
            "control.offset.mu_phi=0.01",
            f"optimize.gains={gains}",
        ],
    )


OLD_FLOORS = (
    "{"
    + ", ".join(f"{name}: {list(DEFAULT_GAIN_BOUNDS[name])}" for name in DAMPED_FLOOR_GAINS)
    + "}"
)
"""The derivative gains' default floors for a file that states no min_damping."""


def _screen(problem):
    settings = problem.optimize
    manoeuvre = manoeuvre_of(problem, settings)
    theta = manoeuvre.theta_start + np.linspace(0.0, 1e-3, 3)
    baseline = simulate(
        problem.system,
        manoeuvre.baseline_state,
        theta,
        inputs=problem.inputs,
        options=problem.options,
    )
    started = time.perf_counter()
    screen = start_damping_screen(baseline, manoeuvre, settings, problem.scales.rate)
    return screen, manoeuvre, baseline, time.perf_counter() - started


def test_a_mechanism_too_slow_for_fig3s_loop_is_named_in_seconds():
    """At Fig. 3's start the tension (1183 N) makes the pitch and roll loop far faster
    than a 1 s mechanism: no gains within the default bounds damp it to 0.1 (measured
    best 0.026, a 0.37 s period). A 0.1 s mechanism does better: with the derivative
    floors of a file without min_damping (μα ≥ 0.05, μφ ≥ 0.01) 0.071, not enough; without
    them some grid gains meet 0.1 (deploy.yaml's design: μα 0.0068, μφ 0.0026), so no
    warning. The best damping is the least damped mode of the gains it names, and no
    worse than the file's own gains'."""
    slow, manoeuvre, baseline, wall = _screen(_fig3_with_a_mechanism(1.0))
    assert wall < 10.0
    assert slow is not None and slow["damping"] < 0.1
    message = slow["message"]
    assert "optimize.constraints.min_damping = 0.1" in message
    assert "control.offset.time_constant_s" in message and "lag 1 s" in message
    assert f"{slow['mode']['period_s']:.3g} s" in message
    bounds = _fig3_with_a_mechanism(1.0).optimize.gain_bounds
    for name in OFFSET_GAINS:
        low, high = bounds[name]
        assert low <= slow["gains"][name] <= high

    def damping(gains):
        inputs = manoeuvre.inputs(manoeuvre.sine_laws(), gains)
        return mode_at(manoeuvre.system, inputs, baseline.theta[:1], baseline.extended_states[:1])[
            "damping"
        ]

    assert damping(slow["gains"]) == pytest.approx(slow["damping"], rel=1e-9)
    assert damping(dict(manoeuvre.gains)) <= slow["damping"]
    fast, *_ = _screen(_fig3_with_a_mechanism(0.1, OLD_FLOORS))
    assert fast is not None and slow["damping"] < fast["damping"] < 0.1
    assert fast["gains"]["mu_alpha"] >= 0.05 and fast["gains"]["mu_phi"] >= 0.01
    assert _screen(_fig3_with_a_mechanism(0.1))[0] is None
    # With the gains fixed only the file's are judged, and the message says so.
    fixed = load_problem(
        PROBLEMS / "deploy.yaml",
        ["control.offset.time_constant_s=1.0", "optimize.free=[profile]"],
    )
    held, *_ = _screen(fixed)
    assert held is not None and held["damping"] < 0.1
    assert "the file's offset gains (control.offset)" in held["message"]
    assert "other gains may damp it" in held["message"]


def test_the_damping_screen_is_silent_where_the_gains_can_meet_it():
    """The bundled mechanism files (Fig. 5's and Fig. 4's 1 s lag, Fig. 3's 0.1 s): their
    own gains damp the start beyond 0.1, so no warning; and the ideal mechanism has no lag
    to screen."""
    for name in ("retrieve_e005", "retrieve3", "deploy"):
        assert _screen(load_problem(PROBLEMS / f"{name}.yaml"))[0] is None, name
    ideal = load_problem(IDEAL_FIG5, ["optimize.constraints.min_damping=0.1"])
    assert _screen(ideal)[0] is None
