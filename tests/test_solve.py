"""``tssopt solve``: the bundled designs, their verification, and what goes wrong clearly.

The fast tests solve Fig. 5's retrieval on a coarse mesh; the ``slow`` ones run the
bundled problem files as shipped and check the claims of docs/optimize.md.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from tssopt import analytic
from tssopt.cli import main
from tssopt.model import build_model
from tssopt.optimal import SOLVE_FILES
from tssopt.optimal.manoeuvre import manoeuvre_of, predicted_final_spin_rate, spin_screen
from tssopt.optimal.physics import relative_state_names
from tssopt.problem import ProblemError, load_problem
from tssopt.results import read_csv

PROBLEMS = Path(__file__).parent.parent / "problems"
# Fig. 5 with the ideal mechanism: a fast, well-known design for tests of the machinery.
IDEAL_FIG5 = Path(__file__).parent / "problems" / "retrieve_e005_ideal.yaml"
PAPER_STEADY_STATE_DEG = {"chi": 2.5e-3, "phi": 1.5e-4, "gamma": 3.5e-3, "eta": 2.2e-4}


def solve(*arguments):
    return main(["solve", *map(str, arguments)])


def summary_of(directory: Path) -> dict:
    return json.loads((directory / "summary.json").read_text())


def test_start_gains_outside_their_bounds_are_named(tmp_path):
    with pytest.raises(ProblemError, match=r"control\.offset\.mu_phi = 0\.01 .*\[0\.05, 0\.5\]"):
        load_problem(PROBLEMS / "deploy.yaml", ["optimize.gains.mu_phi=[0.05, 0.5]"])
    out = tmp_path / "out"
    code = solve(PROBLEMS / "deploy.yaml", "-o", out, "--set", "optimize.gains.mu_phi=[0.05,0.5]")
    assert code == 2
    assert not out.exists()


def test_nothing_free_is_refused():
    with pytest.raises(ProblemError, match=r"optimize\.free: nothing to optimise"):
        load_problem(IDEAL_FIG5, ["optimize.free=[]"])


def test_coarse_fig5_retrieval_beats_the_sine_law_and_is_verified(tmp_path):
    out = tmp_path / "out"
    code = solve(
        IDEAL_FIG5,
        "-o",
        out,
        "-q",
        "--set",
        "optimize.mesh.intervals=40",
        "--set",
        "optimize.refine.rounds=1",
    )
    assert code == 0
    for name in SOLVE_FILES:
        assert (out / name).stat().st_size > 0, name
    summary = summary_of(out)
    assert summary["status"] == "optimal"
    totals = summary["objective"]["weighted_total"]
    # The re-simulated optimum, not only the collocation value, beats the sine law.
    assert totals["optimal"] < 0.2 * totals["baseline"]
    assert totals["optimal"] == pytest.approx(totals["optimal_collocation"], rel=0.05)
    assert summary["verification"]["constraints_hold"]
    gains = summary["gains"]["optimal"]
    assert gains["nu_phi"] > summary["gains"]["baseline"]["nu_phi"]
    profile = read_csv(out / "profile.csv")
    assert profile["l0_1"][0] == pytest.approx(1000.0)
    assert profile["l0_1"][-1] == pytest.approx(500.0)
    assert abs(profile["dl0_1"][-1]) < 1e-9  # ends at rest
    optimal = read_csv(out / "optimal.csv")
    baseline = read_csv(out / "baseline.csv")
    assert optimal["orbits"][-1] == pytest.approx(baseline["orbits"][-1])
    assert "strain_1" in optimal and "l0_1" in read_csv(out / "collocation.csv")
    report = (out / "report.md").read_text()
    assert "sine law" in report
    # Refinement stops above its tolerance on this coarse mesh, and says where.
    where = summary["mesh"]["largest_error_at"]
    assert where["error"] == summary["mesh"]["largest_interval_error"] > 1e-4
    assert where["component"] in relative_state_names(build_model(2).layout)
    assert 0.0 <= where["theta"] < where["theta"] + where["width"] <= np.pi + 1e-9
    assert all(mode["per_interval"] > 1.0 for mode in where["unresolved"])
    place = f"in {where['component']} at θ = {where['theta']:.4g} rad"
    assert any("mesh refinement stopped" in w and place in w for w in summary["warnings"])
    assert f"the largest interval error is {place}" in report
    # Nothing computed is overwritten without --force.
    again = solve(IDEAL_FIG5, "-o", out, "-q")
    assert again == 2


@pytest.mark.slow
@pytest.mark.parametrize("name", ["retrieve_e005", "retrieve3", "deploy", "deploy_profile"])
def test_bundled_design_beats_the_sine_law_in_re_simulation(name, tmp_path):
    out = tmp_path / name
    assert solve(PROBLEMS / f"{name}.yaml", "-o", out, "-q") == 0
    summary = summary_of(out)
    totals = summary["objective"]["weighted_total"]
    assert summary["verification"]["constraints_hold"]
    assert summary["verification"]["max_state_difference"] < 0.1
    if name == "deploy_profile":
        # The profile alone: the baseline already has deploy.yaml's designed gains.
        assert totals["optimal"] < 0.95 * totals["baseline"]
    else:
        # Profile and gains through a lagged mechanism with noisy sensors (measured: 0.294
        # Fig. 5, 0.422 Fig. 4, 0.185 Fig. 3; 0.063 and 0.044 with the ideal mechanism).
        assert totals["optimal"] < 0.5 * totals["baseline"], totals
    if name == "deploy_profile":
        # Fig. 3's steady state (the last half orbit) with deploy.yaml's mechanism and
        # gains: the profile keeps the pitch and roll the objective weights below the sine
        # law's with the same gains (measured 1.80e-3 against 1.84e-3 deg, 2.04e-4 against
        # 2.11e-4), χ within the paper's 2.5e-3 deg (its lost gains, an ideal mechanism),
        # and the libration η, which offsets cannot reach, at the paper's 2.2e-4 deg.
        def steady(design):
            return summary["metrics"][design]["satellites"][0]["max_abs_deg_last_half"]

        for angle in ("chi", "phi"):
            assert steady("optimal")[angle] < steady("baseline")[angle], angle
        assert steady("optimal")["chi"] < PAPER_STEADY_STATE_DEG["chi"]
        tether = summary["metrics"]["optimal"]["tethers"][0]
        assert tether["max_abs_eta_deg_last_half"] < 1.05 * PAPER_STEADY_STATE_DEG["eta"]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "inside"),
    [
        # Fig. 5 and Fig. 4, a 1 s lag: the speed with the noise's reserve sets να, μφ,
        # νφ, the damping requirement μα (rate feedback, the noisiest).
        ("retrieve_e005", ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")),
        ("retrieve3", ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")),
        # Fig. 3, profile and gains together, a 0.1 s lag at 1183 N: every gain inside.
        ("deploy", ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")),
    ],
)
def test_a_real_mechanism_sets_the_gains_by_its_speed_and_noise(name, inside, tmp_path):
    """A lagged mechanism with sensor noise: the offset speed plus the noise's reserve
    binds, the gains end inside their bounds (set by that limit and the damping
    requirement, not by the bounds), the replay agrees, refinement reaches its tolerance,
    and the closed loop keeps its damping."""
    out = tmp_path / name
    assert solve(PROBLEMS / f"{name}.yaml", "-o", out, "-q") == 0
    summary = summary_of(out)
    assert summary["status"] == "optimal", summary["message"]
    speed = summary["actuators"]["offset_speed"]
    assert speed["noise_reserve"] > 0.5 * speed["limit"]
    assert speed["resimulated"] + speed["noise_reserve"] == pytest.approx(speed["limit"], rel=2e-2)
    assert summary["verification"]["constraints"]["offset_speed"]["holds"]
    assert summary["verification"]["agrees"]
    gains = summary["gains"]["optimal"]
    bounds = load_problem(PROBLEMS / f"{name}.yaml").optimize.gain_bounds
    for gain in inside:
        low, high = bounds[gain]
        assert low + 1e-3 * high < gains[gain] < high * (1 - 1e-3), (gain, gains[gain])
    flagged = ("at its upper bound", "at its lower bound", "trust region", "refinement stopped")
    assert not any(flag in w for flag in flagged for w in summary["warnings"])
    modes = summary["verification"]["modes"]
    assert modes["optimal"]["damping"] >= modes["min_damping"]
    totals = summary["objective"]["weighted_total"]
    assert totals["optimal"] < 0.5 * totals["baseline"]


@pytest.mark.slow
def test_a_damping_requirement_moves_the_gains_until_the_loop_meets_it(tmp_path):
    """min_damping 0.2 on Fig. 5's design (its optimum with 0.1 has 0.111): the rounds add
    linear conditions on the gains until the least damped mode meets it, in the replay
    too; the objective cannot beat the design with 0.1 (0.2943; measured 0.2983, three
    conditions, least damping 0.212, 92 IPOPT iterations with monotone warm rounds)."""
    out = tmp_path / "damped"
    arguments = ["-o", out, "-q", "--set=optimize.constraints.min_damping=0.2"]
    assert solve(PROBLEMS / "retrieve_e005.yaml", *arguments) == 0
    summary = summary_of(out)
    assert summary["status"] == "optimal", summary["message"]
    assert summary["verification"]["modes"]["optimal"]["damping"] >= 0.2
    assert 0.2943 * (1 - 1e-3) < summary["objective"]["weighted_total"]["optimal"] < 1.0
    assert summary["verification"]["constraints_hold"]


@pytest.mark.slow
def test_minimum_time_deployment_is_shorter_than_the_papers(tmp_path):
    out = tmp_path / "out"
    assert solve(PROBLEMS / "deploy_min_time.yaml", "-o", out, "-q") == 0
    summary = summary_of(out)
    assert summary["verification"]["constraints_hold"]
    assert summary["duration_orbits"]["baseline"] == pytest.approx(0.25)
    assert summary["duration_orbits"]["optimal"] < 0.5 * 0.25
    rate = read_csv(out / "profile.csv")["dl0_1"]
    assert max(abs(rate)) <= 5000.0 * (1 + 1e-6)
    # The 11 kW brake binds (at the start, where the tension is largest) in the replay.
    power = summary["actuators"]["reel_power"]
    assert 0.99 * power["limit"] < power["resimulated"] <= power["limit"] * (1 + 1e-4)
    assert summary["verification"]["constraints"]["reel_power"]["holds"]


def test_deploying_too_far_is_refused_before_any_solve_with_the_reason(tmp_path, capsys):
    """200 -> 4000 from β0' = 280: angular momentum leaves β' = -0.27 (eq. 10), less than
    half of the 0.794 that keeps (1 + 0.1)√3|cos β| after the reel stops (eq. 12). Until
    the refusal (issue 33) IPOPT searched for minutes and failed with the same reason."""
    out = tmp_path / "out"
    overrides = ["tethers.0.to=4000", "optimize.free=[profile]", "optimize.mesh.intervals=60"]
    code = solve(PROBLEMS / "deploy.yaml", "-o", out, "-q", *[f"--set={o}" for o in overrides])
    assert code == 2
    message = capsys.readouterr().err
    assert "cannot keep spinning" in message and "beta' = -0.271" in message
    assert not out.exists()  # refused before anything was computed


@pytest.mark.parametrize(
    ("name", "overrides"),
    [("deploy", []), ("retrieve3", []), ("deploy", ["tethers.0.to=4000"])],
)
def test_angular_momentum_screen_matches_eqs_9_and_10(name, overrides):
    problem = load_problem(PROBLEMS / f"{name}.yaml", overrides)
    settings = problem.optimize
    manoeuvre = manoeuvre_of(problem, settings)
    extra = problem.system.offset_lengths[0]  # the centre distance is l0 + 2 r̂
    start, final = manoeuvre.start_lengths + extra, manoeuvre.final_lengths + extra
    if problem.system.n_bodies == 2:
        expected = analytic.spin_rate_after_two_body(manoeuvre.spin_rate, start[0], final[0])
    else:
        expected = analytic.spin_rate_after_three_body(manoeuvre.spin_rate, start, final)
    assert predicted_final_spin_rate(manoeuvre) == pytest.approx(expected, rel=1e-12)
    warning = spin_screen(manoeuvre, settings)
    if "tethers.0.to=4000" in overrides:
        assert expected < 0 and "expect it infeasible" in warning
    else:
        assert warning is None


def test_a_failed_refinement_check_keeps_the_round_and_says_why(tmp_path, monkeypatch):
    """If CVODES gives up in the interval-error check, the solve keeps the round it has,
    verifies and writes it, and warns why the refinement stopped (no traceback)."""
    from tssopt.optimal import rounds

    def failing(*args, **kwargs):
        raise RuntimeError("Error in Function::call for 'interval'\nCV_TOO_MUCH_WORK")

    monkeypatch.setattr(rounds, "interval_error_components", failing)
    out = tmp_path / "out"
    settings = ["--set", "optimize.mesh.intervals=40", "--set", "optimize.refine.rounds=2"]
    code = solve(IDEAL_FIG5, "-o", out, "-q", *settings)
    assert code == 0
    summary = summary_of(out)
    assert summary["status"] == "optimal"
    assert len(summary["ipopt"]["rounds"]) == 1
    assert summary["ipopt"]["rounds"][0]["max_interval_error"] is None
    assert any(
        "interval-error check failed (CV_TOO_MUCH_WORK)" in warning
        for warning in summary["warnings"]
    )


def test_ctrl_c_during_ipopt_stops_at_once_writes_the_last_iterate_and_exits_130(tmp_path):
    """SIGINT while IPOPT iterates: no verification, the last iterate written and marked
    interrupted, exit 130 (IPOPT's own output, line-buffered, says when it iterates)."""
    import shutil
    import signal
    import subprocess
    import sys
    import time

    if shutil.which("stdbuf") is None:
        pytest.skip("needs coreutils' stdbuf to see IPOPT's iterations as they come")
    out = tmp_path / "out"
    command = ["stdbuf", "-oL", sys.executable, "-m", "tssopt", "solve"]
    command += [str(PROBLEMS / "retrieve3.yaml"), "-o", str(out)]
    process = subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    for line in process.stdout:  # IPOPT's iteration table, round 1
        if line.startswith("   2 "):
            break
    process.send_signal(signal.SIGINT)
    sent = time.perf_counter()
    _, error = process.communicate(timeout=120)
    assert process.returncode == 130, error
    assert time.perf_counter() - sent < 30  # no verification, no further rounds
    assert "interrupted during IPOPT" in error
    summary = summary_of(out)
    assert summary["status"] == "interrupted"
    assert len(summary["ipopt"]["rounds"]) == 1
    assert (out / "profile.csv").exists() and (out / "collocation.csv").exists()
    assert not (out / "optimal.csv").exists()  # not re-simulated


def test_an_ipopt_failure_is_retried_once_with_the_other_regularisation(tmp_path):
    # Three iterations cannot converge: the round fails, the fallback (perturb_always_cd
    # flipped) runs once, also fails, and the report says what was tried and counts both.
    out = tmp_path / "out"
    sets = ["optimize.mesh.intervals=40", "optimize.refine.rounds=0", "optimize.solver.max_iter=3"]
    code = solve(IDEAL_FIG5, "-o", out, "-q", *[f"--set={s}" for s in sets])
    assert code == 1
    summary = summary_of(out)
    (record,) = summary["ipopt"]["rounds"]
    assert record["fallback"] == {
        "first_status": "Maximum_Iterations_Exceeded",
        "first_iterations": 3,
    }
    assert record["iterations"] == 6 and summary["ipopt"]["iterations"] == 6
    assert any(
        "fallback (IPOPT again with perturb_always_cd = no)" in w for w in summary["warnings"]
    )


def test_a_round_with_the_fallback_counts_both_attempts_build_and_evaluations():
    # The first attempt builds (and compiles) the NLP, the fallback rebuilds it from the
    # cache: the round's build and evaluation times are both attempts', as its
    # iterations and IPOPT time are.
    from types import SimpleNamespace

    from tssopt.optimal.rounds import round_record

    def attempt(iterations, solve, build, evaluation):
        stats = {"t_wall_nlp_hess_l": evaluation, "t_wall_nlp_jac_g": 0.5}
        mesh = SimpleNamespace(intervals=40)
        return SimpleNamespace(
            mesh=mesh,
            status="Solve_Succeeded",
            iterations=iterations,
            solve_time=solve,
            build_time=build,
            stats=stats,
            objective=0.3,
        )

    first, second = attempt(20, 30.0, 250.0, 2.0), attempt(7, 4.0, 1.5, 1.0)
    record = round_record(second, np.array([1e-5]), 0.2, first)
    assert record["iterations"] == 27
    assert record["solve_time_s"] == pytest.approx(34.0)
    assert record["build_time_s"] == pytest.approx(251.5)
    assert record["function_time_s"] == pytest.approx(4.0)
    alone = round_record(second, np.array([1e-5]), 0.2)
    assert (alone["build_time_s"], alone["function_time_s"]) == (1.5, 1.5)


def test_the_fallback_settings_flip_the_regularisation():
    from tssopt.optimal.nlp import fallback_settings, ipopt_options

    settings = load_problem(IDEAL_FIG5).optimize
    assert ipopt_options(settings, False)[0]["ipopt.perturb_always_cd"] == "yes"
    changed, description = fallback_settings(settings)
    assert ipopt_options(changed, False)[0]["ipopt.perturb_always_cd"] == "no"
    assert fallback_settings(changed)[0].ipopt["perturb_always_cd"] == "yes"
    assert "perturb_always_cd = no" in description


def test_the_fallback_takes_over_a_round_whose_first_attempt_fails(tmp_path, monkeypatch):
    """The first attempt really fails (starved to 3 IPOPT iterations, with the default
    regularisation): the fallback, IPOPT again with the other one (perturb_always_cd no),
    solves the round, and the summary records both. (The minimum-time deployment this
    was first measured on, deploy_min_time.yaml at |l0'| <= 3500 from β0' = 350, is
    refused by its mechanism's 1300 N since the file states it, and without those limits
    its first attempt now converges: 124 iterations.)"""
    import dataclasses

    from tssopt.optimal import rounds

    real, regularisations = rounds.solve_collocation, []

    def first_attempt_starved(manoeuvre, settings, mesh, guess, **options):
        regularisation = str(settings.ipopt.get("perturb_always_cd", "yes"))
        regularisations.append(regularisation)
        if regularisation == "yes":
            settings = dataclasses.replace(settings, ipopt={**settings.ipopt, "max_iter": 3})
        return real(manoeuvre, settings, mesh, guess, **options)

    monkeypatch.setattr(rounds, "solve_collocation", first_attempt_starved)
    out = tmp_path / "out"
    sets = ["optimize.mesh.intervals=40", "optimize.refine.rounds=0"]
    code = solve(IDEAL_FIG5, "-o", out, "-q", *[f"--set={s}" for s in sets])
    summary = summary_of(out)
    assert regularisations == ["yes", "no"]
    (record,) = summary["ipopt"]["rounds"]
    assert record["fallback"]["first_status"] == "Maximum_Iterations_Exceeded"
    assert record["status"] == "Solve_Succeeded"
    assert code == 0 and summary["status"] == "optimal"
    assert summary["verification"]["constraints_hold"]
    assert any("the fallback" in warning for warning in summary["warnings"])


def test_a_failed_refinement_round_keeps_the_round_before_it(tmp_path, monkeypatch):
    """Round 2 (and its fallback) really fail, starved to 2 IPOPT iterations: the solve
    keeps round 1's optimum, verifies and writes it, and says why refinement stopped."""
    import dataclasses

    from tssopt.optimal import rounds

    real, calls = rounds.solve_collocation, []

    def second_round_starved(manoeuvre, settings, mesh, guess, **options):
        calls.append(mesh.intervals)
        if len(calls) > 1:
            settings = dataclasses.replace(settings, ipopt={**settings.ipopt, "max_iter": 2})
        return real(manoeuvre, settings, mesh, guess, **options)

    monkeypatch.setattr(rounds, "solve_collocation", second_round_starved)
    out = tmp_path / "out"
    sets = ["optimize.mesh.intervals=40", "optimize.refine.rounds=1"]
    code = solve(IDEAL_FIG5, "-o", out, "-q", *[f"--set={s}" for s in sets])
    summary = summary_of(out)
    first, second = summary["ipopt"]["rounds"]
    assert first["status"] == "Solve_Succeeded" and first["intervals"] == 40
    assert second["status"] == "Maximum_Iterations_Exceeded" and second["fallback"] is not None
    assert len(calls) == 3 and calls[1] == calls[2] > 40
    assert summary["mesh"]["intervals"] == 40  # the kept optimum is round 1's
    assert summary["mesh"]["largest_interval_error"] == first["max_interval_error"]
    assert code == 0 and summary["status"] == "optimal"
    assert any("the optimum of round 1 (40 intervals" in w for w in summary["warnings"])


def test_the_place_of_the_largest_error_names_the_oscillation_and_what_damps_it():
    from tssopt.optimal.messages import error_place_words

    where = {"component": "dchi_2", "theta": 0.1928, "width": 0.0119}
    axial = {"oscillation": 460.7, "damping": 2e-5, "per_interval": 5.48}
    libration = {"oscillation": 120.0, "damping": 0.05, "per_interval": 1.4}
    assert error_place_words(where) == "in dchi_2 at θ = 0.1928 rad (an interval of 0.0119 rad)"
    words = error_place_words({**where, "unresolved": [{**axial, "components": ["dl_1", "l_1"]}]})
    assert "an oscillation at 460.7 rad per rad of θ (undamped, mostly dl_1 and l_1)" in words
    assert "runs 5.5x faster than the interval resolves" in words
    assert "control.tension.mu_l" in words
    assert "Fig. 5 and Fig. 4 (retrieve_e005.yaml, retrieve3.yaml: μl = 60)" in words
    looped = error_place_words({**where, "unresolved": [{**axial, "components": ["dl_1"]}]}, 10.0)
    assert "the reel's tension loop (control.tension.mu_l = 10) damps" in looped
    assert "Fig. 5" not in looped
    words = error_place_words(
        {**where, "unresolved": [{**libration, "components": ["dphi_1", "phi_1"]}]}
    )
    assert "(ζ = 0.05, mostly dphi_1 and phi_1)" in words
    assert "control.tension" not in words


def _coarse_fig5_replayed_below_the_floor(monkeypatch, shortfall, times):
    """Optimise the coarse Fig. 5 retrieval (40 intervals, no refinement) with its first
    ``times`` re-simulations (every one if None) made to report tether 1 ``shortfall``
    below its strain floor; returns the report and the results that were re-simulated."""
    from tssopt.optimal import driver

    real, replayed = driver._replay, []

    def replay(problem, manoeuvre, settings, result, grid):
        collocation, optimal, verification = real(problem, manoeuvre, settings, result, grid)
        replayed.append(result)
        if times is None or len(replayed) <= times:
            verification["constraints"]["taut_1"].update(min_slack=-shortfall, holds=False)
            verification["constraints_hold"] = False
        return collocation, optimal, verification

    monkeypatch.setattr(driver, "_replay", replay)
    sets = ["optimize.mesh.intervals=40", "optimize.refine.rounds=0"]
    return driver.optimize(load_problem(IDEAL_FIG5, sets)), replayed


def test_a_replay_below_the_taut_floor_raises_the_collocation_floor_on_the_same_mesh(
    monkeypatch,
):
    """The coarse Fig. 5 retrieval, whose first re-simulation is made to report tether 1
    going 5e-5 below its strain floor between collocation points (its real smallest slack
    is 6.6e-5): the same 40 intervals are solved again with the collocation's floor raised
    by 1.5 x 5e-5, which the new optimum holds at every point, and optimize() verifies the
    re-simulation of that optimum (the rounds' own, not a third)."""
    from tssopt.optimal.verification import BACKOFF_FACTOR

    report, replayed = _coarse_fig5_replayed_below_the_floor(monkeypatch, 5e-5, times=1)
    first, second = report.rounds
    backoff = BACKOFF_FACTOR * 5e-5
    assert first["intervals"] == second["intervals"] == 40
    assert "taut_backoff" not in first and second["taut_backoff"] == pytest.approx(backoff)
    # Against the file's floor (1e-6): the raised floor binds where the slack was 6.6e-5.
    assert report.result.constraint_margins["taut_1"] == pytest.approx(backoff, rel=1e-6)
    assert len(replayed) == 2 and replayed[-1] is report.result
    assert report.verification["constraints"]["taut_1"]["min_slack"] > 0.5 * backoff
    assert report.status == "optimal", report.message
    assert not any("taut floor" in warning for warning in report.warnings)


def test_the_taut_back_off_is_the_largest_shortfall_with_a_margin():
    """v05's minimum-time retrieval went 2.13e-6 below its 1e-6 strain floor between points:
    the collocation's floor rises by 1.5 x that, and a second shortfall adds to the first."""
    from tssopt.ocp_settings import OcpSettings
    from tssopt.optimal.verification import taut_backoff

    def checks(*slacks):
        return {
            "constraints": {
                f"taut_{j}": {"min_slack": slack, "holds": slack >= -1e-8}
                for j, slack in enumerate(slacks, start=1)
            }
            | {"spin_1": {"min_slack": -1.0, "holds": False}}  # not the floor's to fix
        }

    settings = OcpSettings(min_strain=1e-6)
    assert taut_backoff(checks(-2.13e-6, 4e-5), settings) == pytest.approx(3.195e-6)
    raised = OcpSettings(min_strain=1e-6, taut_backoff=3.195e-6)
    assert taut_backoff(checks(-4e-7, -1e-7), raised) == pytest.approx(3.195e-6 + 6e-7)
    assert taut_backoff(checks(-5e-9, 1e-6), settings) is None  # within the tolerance
    assert taut_backoff(checks(-2e-6), OcpSettings(min_strain=None)) is None  # no floor


def test_a_back_off_that_does_not_help_stops_after_two_rounds_and_says_so(monkeypatch):
    """Every re-simulation is made to report tether 1 1e-5 below its floor: the floor is
    raised twice (1.5e-5, then 3.0e-5: each adds 1.5 x the shortfall), no more, and the
    solve ends `acceptable` with a warning that names what was tried."""
    from tssopt.optimal import rounds
    from tssopt.optimal.verification import BACKOFF_FACTOR

    report, _ = _coarse_fig5_replayed_below_the_floor(monkeypatch, 1e-5, times=None)
    raised = [entry.get("taut_backoff") for entry in report.rounds]
    step = BACKOFF_FACTOR * 1e-5
    assert raised[0] is None and raised[1:] == pytest.approx([step, 2 * step])
    assert rounds.BACKOFF_ROUNDS == 2 and len(report.rounds) == 3
    assert report.status == "acceptable" and "violates taut_1" in report.message
    (warning,) = [w for w in report.warnings if "floor, raised" in w]
    assert f"raised by up to {2 * step:.3g} above 1e-06 in 2 rounds" in warning


def _coarse_dyneema_design(out: Path, *model: str) -> dict:
    """Fig. 5 (ideal mechanism) on its Dyneema line's density, 40 intervals, one round."""
    sets = [
        "optimize.mesh.intervals=40",
        "optimize.refine.rounds=0",
        "system.tether_density=2.3255e-5",
        *model,
    ]
    assert solve(IDEAL_FIG5, "-o", out, "-q", *[f"--set={item}" for item in sets]) in (0, 1)
    return summary_of(out)


def test_a_massless_design_is_replayed_on_its_tether_with_mass(tmp_path):
    """A file that states the tether's density (Fig. 5's Dyneema line, 0.58 kg) but designs
    on the massless model: the solve replays the optimum on the tether with its mass too
    (beads, 4 elements) and reports both side by side. The Coriolis bow turns the
    satellites by its end angle (the massless χ peak is 0.0065°, with mass 0.44°, the
    bend at the start) and the spin after the retrieval is 0.5 % lower (the tether's own
    momentum)."""
    out = tmp_path / "out"
    summary = _coarse_dyneema_design(out, "model.tether=massless", "model.elements=4")
    check = summary["tether_check"]
    assert check["model"]["tether"] == ["beads"] and check["model"]["elements"] == [4]
    assert check["model"]["tether_mass_kg"][0] == pytest.approx(0.581, rel=1e-3)
    assert check["resimulation_status"] == "success"
    assert set(check["constraints"]) >= {"taut_1", "spin_1", "offset_speed", "offset_stroke"}
    against = check["against_massless"]
    spin = against["tether_1"]["final_spin_rate"]
    assert spin["massless"] == pytest.approx(
        summary["metrics"]["optimal"]["tethers"][0]["spin_rate"]["final"]
    )
    assert -0.01 < spin["relative"] < -0.002
    chi = against["satellite_1"]["max_abs_chi_deg"]
    assert chi["with_mass"] > 10 * chi["massless"]
    replay = read_csv(out / "tether_replay.csv")
    assert {"strain_1_1", "strain_1_4", "bow_in_1"} <= set(replay)
    assert replay["theta"][-1] == pytest.approx(read_csv(out / "optimal.csv")["theta"][-1])
    assert {"bow_in_1_m", "strain_1_4"} <= set(read_csv(out / "tether_shape.csv"))
    assert (out / "tether_shape.png").stat().st_size > 0
    assert "## On the tethers with their mass (beads 4" in (out / "report.md").read_text()


def test_verifying_on_a_tether_with_mass_needs_its_density(tmp_path, capsys):
    out = tmp_path / "out"
    assert solve(IDEAL_FIG5, "-o", out, "--verify-tether") == 2
    assert "optimize.verify_tether: true replays the design" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.slow  # 184 s on an empty object cache (the node model's collocation compiles)
def test_a_design_on_the_tether_with_mass_says_how_far_the_massless_model_is_off(tmp_path):
    """Designed on Fig. 5's Dyneema line (2 elements, a coarse mesh): the solve replays the
    optimum on massless tethers as well and puts both side by side (summary.json's
    massless_check, report.md). The massless model misses the tether's own momentum (its
    spin after the retrieval is higher, by about 0.5 %) and the satellites' turn to the
    tether's bowed ends (its χ peak is smaller)."""
    out = tmp_path / "out"
    summary = _coarse_dyneema_design(out, "model.elements=2")
    assert summary["tether_check"] is None  # designed with the mass: nothing to verify on it
    check = summary["massless_check"]
    assert check["massless_status"] == "success"
    assert check["model"]["tether"] == ["beads"] and check["model"]["elements"] == [2]
    spin = check["against_massless"]["tether_1"]["final_spin_rate"]
    assert spin["with_mass"] == pytest.approx(
        summary["metrics"]["optimal"]["tethers"][0]["spin_rate"]["final"]
    )
    assert 0.002 < -spin["relative"] < 0.01
    chi = check["against_massless"]["satellite_1"]["max_abs_chi_deg"]
    assert chi["with_mass"] > 2 * chi["massless"]
    assert check["actuators"]["offset_speed"]["massless_si"] > 0
    report = (out / "report.md").read_text()
    assert "## What the paper's massless model says of this design (beads 2" in report


def test_at_the_interval_limit_gains_on_their_trust_edge_take_another_round_on_that_mesh(
    tmp_path,
):
    """Fig. 5 with its lagged mechanism on a mesh already at refine.max_intervals: its first
    round ends with gains on the edge of the round's trust region, so the next round solves
    the same mesh again instead of stopping there (it stopped before, and warned)."""
    out = tmp_path / "out"
    sets = [
        "optimize.mesh.intervals=40",
        "optimize.refine.rounds=2",
        "optimize.refine.max_intervals=40",
    ]
    code = solve(PROBLEMS / "retrieve_e005.yaml", "-o", out, "-q", *[f"--set={s}" for s in sets])
    assert code in (0, 1)
    rounds = summary_of(out)["ipopt"]["rounds"]
    assert len(rounds) >= 2
    assert len({entry["intervals"] for entry in rounds}) == 1


def test_the_point_functions_know_how_many_elements_a_tether_has():
    """Two designs in one process on tethers of the same density and other element counts
    get point functions of their own size (they shared one before: a 30-state design was
    handed a 42-state function)."""
    from tssopt.optimal.physics import point_function

    sizes = []
    for elements in (2, 3):
        problem = load_problem(
            IDEAL_FIG5, ["system.tether_density=2.3255e-5", f"model.elements={elements}"]
        )
        manoeuvre = manoeuvre_of(problem, problem.optimize)
        sizes.append(point_function(manoeuvre, problem.optimize).size1_in(1))
    assert sizes[1] - sizes[0] == 6  # one more bead: three coordinates and their rates
