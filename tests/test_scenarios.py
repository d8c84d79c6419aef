"""Robust designs over scenarios: one profile and gain set for every stated system.

The combined NLP's exact derivatives against CasADi's automatic ones, the scenarios'
systems and initial states, and the refusals of bad scenario input by key.
"""

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.grid import Mesh
from tssopt.optimal.guess import initial_guess
from tssopt.optimal.manoeuvre import manoeuvre_of
from tssopt.optimal.scenario_nlp import ScenarioNLP
from tssopt.optimal.scenarios import scenario_manoeuvres, scenario_words
from tssopt.optimal.transcription import Transcription
from tssopt.problem import ProblemError, load_problem

PROBLEMS = Path(__file__).parent.parent / "problems"
IDEAL_FIG5 = Path(__file__).parent / "problems" / "retrieve_e005_ideal.yaml"
CASES = ({"EA": 1.1}, {"separation_rate": 0.99, "masses": 1.05, "inertias": 0.9})


@pytest.fixture(scope="module")
def fig5():
    return load_problem(PROBLEMS / "fig5.yaml")


@pytest.mark.parametrize(
    ("objective", "counted"),
    [("mean", None), ("worst", None), ("mean", [True, True, False]), ("worst", [1, 1, 0])],
)
def test_the_scenario_nlps_derivatives_equal_casadi_ad(fig5, objective, counted):
    """grad f, jac g and the Hessian of the Lagrangian of three scenarios on one profile,
    mapped from each scenario's own exact derivatives, equal CasADi's AD of the combined
    NLP at a perturbed point (the mean, and the worst case in epigraph form; with the
    third a margin's corner, which constrains but is not in the objective)."""
    settings = OcpSettings(
        intervals=3,
        jit=False,
        free_offset_gains=True,
        scenarios=CASES,
        scenario_objective=objective,
    )
    manoeuvre = scenario_manoeuvres(fig5, manoeuvre_of(fig5, settings), settings)
    mesh = Mesh(breakpoints=np.linspace(0.0, 1.0, 4), end=3)
    parts = [
        Transcription(m, settings, mesh, initial_guess("smooth", m, settings, mesh, None)[0])
        for m in (manoeuvre, *manoeuvre.scenarios)
    ]
    nlp = ScenarioNLP(parts, objective, None if counted is None else [bool(c) for c in counted])
    epigraph = (objective == "worst") * (3 if counted is None else 2)
    # The profile's collocation and continuity and the shared variables appear once.
    slices = parts[0].variables.slices
    shared = slices["S"][0].stop - slices["P"][0].start  # profile, jerk, gains, duration
    private = parts[0].variables.size - shared
    assert nlp.n_w == 3 * private + shared + (objective == "worst")
    profile_rows = np.isin(parts[0].row_keys.group, ["collocation P", "continuity P"]).sum()
    assert profile_rows > 0
    assert nlp.n_g == 3 * parts[0].n_g - 2 * profile_rows + epigraph
    rng = np.random.default_rng(0)
    w = nlp.w0 * (1 + 0.01 * rng.standard_normal(nlp.w0.size))
    w += 1e-3 * rng.standard_normal(nlp.w0.size)
    lam = rng.standard_normal(nlp.n_g)
    sigma, p = 0.7, ca.DM.zeros(0)
    lagrangian = sigma * nlp.f + ca.dot(ca.DM(lam), nlp.g)
    automatic = {
        "jac_g": ca.Function("j", [nlp.w], [ca.jacobian(nlp.g, nlp.w)])(w),
        "grad_f": ca.Function("g", [nlp.w], [ca.gradient(nlp.f, nlp.w)])(w),
        "hess_lag": ca.Function("h", [nlp.w], [ca.triu(ca.hessian(lagrangian, nlp.w)[0])])(w),
    }
    assembled = {
        "jac_g": nlp.jac_g(w, p)[1],
        "grad_f": nlp.grad_f(w, p)[1],
        "hess_lag": nlp.hess_lag(w, p, sigma, lam),
    }
    # The objective: the mean of the counted scenarios' (their worst is t, a variable).
    if objective == "mean":
        own = [
            float(ca.Function("f", [part.w], [part.f])(w[nlp.indices[k]]))
            for k, part in enumerate(parts)
        ]
        kept = [f for f, on in zip(own, counted or [1, 1, 1], strict=True) if on]
        value = float(ca.Function("f", [nlp.w], [nlp.f])(w))
        assert value == pytest.approx(np.mean(kept), rel=1e-12)
    for name, expected in automatic.items():
        expected = np.asarray(ca.densify(expected)).ravel()
        actual = np.asarray(ca.densify(assembled[name])).ravel()
        assert np.any(expected != 0), name
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(actual, expected, rtol=0, atol=1e-11 * scale, err_msg=name)


def test_a_scenario_is_the_nominal_manoeuvre_flown_by_its_own_system(fig5):
    settings = OcpSettings(scenarios=CASES)
    nominal = manoeuvre_of(fig5, settings)
    manoeuvre = scenario_manoeuvres(fig5, nominal, settings)
    stiff, heavy = manoeuvre.scenarios
    assert stiff.system.stiffness[0] == pytest.approx(1.1 * nominal.system.stiffness[0])
    assert heavy.system.masses == pytest.approx(tuple(1.05 * np.array(nominal.system.masses)))
    assert heavy.system.inertias[0] == pytest.approx(
        tuple(0.9 * np.array(nominal.system.inertias[0]))
    )
    # The reel is commanded from the nominal state: every profile starts at its rate; the
    # satellites of the second scenario separate 1 % slower.
    layout = nominal.layout
    rate = layout.rate(layout.length(0))
    for other in manoeuvre.scenarios:
        np.testing.assert_array_equal(other.initial_rates, nominal.initial_rates)
    assert stiff.initial_state[rate] == pytest.approx(nominal.initial_state[rate], rel=1e-12)
    assert heavy.initial_state[rate] == pytest.approx(0.99 * nominal.initial_state[rate], rel=1e-12)
    assert scenario_words(CASES[1]) == "separation_rate x0.99, masses x1.05, inertias x0.9"


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("optimize.scenarios={cases: []}", r"optimize\.scenarios\.cases: empty"),
        (
            "optimize.scenarios={cases: [{EB: 1.1}]}",
            r"cases\[0\]\.EB: unknown; a scenario's factors are EA",
        ),
        (
            "optimize.scenarios={cases: [{EA: 1.1}, {EA: -0.1}]}",
            r"cases\[1\]\.EA: -0\.1 must be a factor > 0",
        ),
        ("optimize.scenarios={}", r"optimize\.scenarios: give cases"),
        (
            "optimize.scenarios={samples: {count: 3, parameters: "
            "{mass: {distribution: uniform, low: 0.9, high: 1.1}}}}",
            r"samples\.parameters\.mass: unknown",
        ),
        (
            "optimize.scenarios={cases: [{EA: 1.1}], objective: median}",
            r"optimize\.scenarios\.objective",
        ),
    ],
)
def test_bad_scenarios_are_refused_by_key(override, message):
    with pytest.raises(ProblemError, match=message):
        load_problem(IDEAL_FIG5, [override])


def test_sampled_scenarios_are_drawn_with_their_seed():
    override = (
        "optimize.scenarios={samples: {count: 4, seed: 7, parameters: "
        "{EA: {distribution: uniform, low: 0.9, high: 1.1}, "
        "separation_rate: {distribution: normal, mean: 1.0, std: 0.005}}}}"
    )
    first = load_problem(IDEAL_FIG5, [override]).optimize.scenarios
    again = load_problem(IDEAL_FIG5, [override]).optimize.scenarios
    assert first == again and len(first) == 4
    rng = np.random.default_rng(7)
    expected = []
    for _ in range(4):
        expected.append({"EA": rng.uniform(0.9, 1.1), "separation_rate": rng.normal(1.0, 0.005)})
    for case, want in zip(first, expected, strict=True):
        assert case == pytest.approx(want, rel=1e-15)


COARSE = ["optimize.mesh.intervals=40", "optimize.refine.rounds=1"]


def _solved(tmp_path, overrides):
    from tssopt.cli import main

    out = tmp_path / "out"
    code = main(
        ["solve", str(IDEAL_FIG5), "-o", str(out), "-q", "--no-plots"]
        + [f"--set={o}" for o in COARSE + overrides]
    )
    return code, json.loads((out / "summary.json").read_text()), out


def test_every_design_reports_its_margins_at_the_uncertaintys_corners(tmp_path):
    """Without optimize.uncertainty the default errors' corners are replayed and reported
    (EA, separation, spin and attitude rates and the reel's speed at 1 ± δ, the reel's
    lag at itself: 11 replays), not designed for."""
    code, summary, _ = _solved(tmp_path, [])
    margins = summary["verification"]["margins"]
    assert not margins["designed"]
    assert margins["uncertainty"]["EA"] == 0.1
    assert [c["words"] for c in margins["corners"]][:4] == [
        "EA x1.1",
        "EA x0.9",
        "separation_rate x1.01",
        "separation_rate x0.99",
    ]
    assert len(margins["corners"]) == 11
    assert margins["corners"][-1]["words"] == "reel_lag_s 0.05"
    slacks = [c["constraints"]["taut_1"]["min_slack"] for c in margins["corners"]]
    assert margins["min_taut_slack"] == pytest.approx(min(slacks))
    assert margins["min_taut_at"].endswith("(taut_1)")
    assert code == 0 and summary["status"] == "optimal"  # reported, not a condition


def test_a_design_with_margins_keeps_its_constraints_in_every_corner(tmp_path):
    """optimize.uncertainty stated: its corners constrain the design (EA ±10 % here)."""
    stated = (
        "optimize.uncertainty={EA: 0.1, separation_rate: 0, spin_rate: 0, attitude_rates: 0,"
        " reel_rate: 0, reel_lag_s: 0}"
    )
    code, summary, _ = _solved(tmp_path, [stated])
    margins = summary["verification"]["margins"]
    assert margins["designed"] and len(margins["corners"]) == 2
    assert margins["holds"] and summary["verification"]["scenarios_hold"]
    assert "scenarios" not in summary["verification"]  # corners are not stated scenarios
    assert code == 0, summary["message"]


def test_a_reel_that_lags_and_misjudges_its_speed_follows_the_command_exactly():
    """ReeledLaw: l0'(θ) = k P'(θ - τ), the command at its initial rate before it
    starts; the length starts at the command's and the change is k times it."""
    from tssopt.laws import PiecewiseCubicLaw, ReeledLaw, SineLaw

    sine = SineLaw(start_length=1000.0, final_length=500.0, duration=0.1, start=0.0)
    mesh = np.linspace(0.0, 2 * np.pi * 0.1, 41)
    length, rate, acceleration, _ = sine.derivatives(mesh)
    jerk = np.diff(acceleration) / np.diff(mesh)
    command = PiecewiseCubicLaw(
        mesh=mesh, length=length, rate=rate, acceleration=acceleration, jerk=jerk
    )
    k, lag = 1.02, 0.01
    reel = ReeledLaw(law=command, start=0.0, rate_factor=k, lag=lag)
    theta = np.linspace(0.0, mesh[-1] + 0.05, 500)
    _, reel_rate, _ = reel.evaluate(theta)
    _, command_rate, _ = command.evaluate(np.maximum(theta - lag, 0.0))
    before = theta < lag
    expected = np.where(before, k * command.rate[0], k * command_rate)
    inside = theta <= mesh[-1] + lag
    np.testing.assert_allclose(reel_rate[inside], expected[inside], rtol=0, atol=1e-9 * 5e3)
    (start,), *_ = reel.evaluate(0.0)
    (end,), *_ = reel.evaluate(mesh[-1] + lag)
    assert start == pytest.approx(1000.0, abs=1e-12)
    command_end, *_ = command.evaluate(mesh[-1])
    assert end - 1000.0 == pytest.approx(k * (command_end - 1000.0) + k * command.rate[0] * lag)


def test_the_nlp_sees_the_reel_a_scenario_states(fig5):
    """The point function's reel (physics.reeled_profile) is ReeledLaw at the points, to
    the second order of its Taylor series: a 2 % speed error and a lag of 2e-3 rad on a
    piecewise cubic command, the errors within τ³|u|/6, τ²|u|/2 and τ|u| (l0, l0', l0")."""
    import dataclasses

    from tssopt.laws import PiecewiseCubicLaw, ReeledLaw
    from tssopt.optimal.grid import CollocationGrid
    from tssopt.optimal.physics import reeled_profile

    settings = OcpSettings(intervals=8, jit=False)
    nominal = manoeuvre_of(fig5, settings)
    lag = 2e-3
    reel = dataclasses.replace(nominal, reel_rate=1.02, reel_lag=lag)
    mesh = Mesh(breakpoints=np.linspace(0.0, 1.0, 9), end=8)
    guess, _ = initial_guess("smooth", nominal, settings, mesh, None)
    grid = CollocationGrid.of(mesh, settings)
    theta = grid.theta(nominal.theta_start, nominal.horizon)
    starts = np.append(grid.start_index, theta.size - 1)
    # A continuous piecewise cubic: the guess's jerks integrated from its start.
    jerk, mesh_theta = guess["jerk"].T, theta[starts]
    state = [list(guess["profile"][:, 0])]
    for k, h in enumerate(np.diff(mesh_theta)):
        a, b, c = state[-1]
        d = jerk[k, 0]
        state.append([a + h * (b + h * (c / 2 + h * d / 6)), b + h * (c + h * d / 2), c + h * d])
    state = np.array(state)
    command = PiecewiseCubicLaw(
        mesh=mesh_theta,
        length=state[:, 0],
        rate=state[:, 1],
        acceleration=state[:, 2],
        jerk=jerk[:, 0],
    )
    profile = np.column_stack(command.evaluate(theta))  # the NLP's points on it
    reeled = ReeledLaw(law=command, start=nominal.theta_start, rate_factor=1.02, lag=lag)
    expected = np.column_stack(reeled.evaluate(theta))
    theta_s, p_s = ca.SX.sym("t"), ca.SX.sym("p", 3)
    point = ca.Function("reel", [theta_s, p_s], [reeled_profile(reel, theta_s, p_s)])
    u = 1.02 * np.max(np.abs(jerk))
    bound = np.array([lag**3 * u / 6, lag**2 * u / 2, lag * u]) * (1 + 1e-6) + 1e-9
    got = np.array(
        [np.asarray(point(t, values)).ravel() for t, values in zip(theta, profile, strict=True)]
    )
    assert np.all(np.abs(got - expected) <= bound)
    assert np.max(np.abs(got - expected)[:, 2]) > 1e-3 * bound[2]  # the second order's error


def test_a_problem_states_how_its_reel_follows_the_laws():
    """control.reel: the laws as ReeledLaw, the lag in seconds at the problem's scales;
    lag_s without scales, both lags, and tssopt solve of a reeled law are refused."""
    from tssopt.laws import ReeledLaw
    from tssopt.ocp_settings import OptimizationError

    retrieval = PROBLEMS / "variants" / "v05_min_time_retrieval.yaml"
    problem = load_problem(retrieval, ["control.reel={rate_factor: 1.01, lag_s: 0.05}"])
    (law,) = problem.inputs.lengths
    assert isinstance(law, ReeledLaw) and law.rate_factor == 1.01
    assert law.lag == pytest.approx(0.05 * problem.scales.rate, rel=1e-15)  # τΩ
    assert problem.echo()["tethers"][0]["reel"] == {"rate_factor": 1.01, "lag": law.lag}
    with pytest.raises(ProblemError, match=r"control\.reel\.lag_s: needs the problem's scales"):
        load_problem(PROBLEMS / "fig5.yaml", ["control.reel.lag_s=0.05"])
    with pytest.raises(ProblemError, match=r"control\.reel: give lag or lag_s, not both"):
        load_problem(retrieval, ["control.reel={lag: 1e-4, lag_s: 0.05}"])
    with pytest.raises(OptimizationError, match=r"control\.reel: tssopt solve designs the command"):
        manoeuvre_of(problem, problem.optimize)


def test_a_solved_profile_is_replayed_as_its_own_piecewise_cubic(tmp_path):
    """A table law of a profile.csv with its rate, acceleration and jerk columns is the
    optimum's exact cubic (a θ two rows share keeps the later row's jerk)."""
    from tssopt.laws import PiecewiseCubicLaw

    theta = np.array([0.0, 0.1, 0.1, 0.25, 0.4])
    rows = [
        (0.0, 1000.0, -1250.0, 0.0, -3.0e5),
        (0.1, 1000.0 - 125.0 - 50.0, -1250.0 - 1500.0, -3.0e4, -3.0e5),
        (0.1, 1000.0 - 125.0 - 50.0, -1250.0 - 1500.0, -3.0e4, 2.0e5),
        (0.25, 600.0, -900.0, 0.0, 2.0e5),
        (0.4, 500.0, 0.0, 0.0, 2.0e5),
    ]
    (tmp_path / "profile.csv").write_text(
        "theta,l0_1,dl0_1,ddl0_1,dddl0_1\n" + "".join(",".join(map(str, r)) + "\n" for r in rows)
    )
    problem = load_problem(
        IDEAL_FIG5,
        [f'tethers[0]={{"law": "table", "file": "{tmp_path / "profile.csv"}"}}', "optimize=null"],
    )
    (law,) = problem.inputs.lengths
    assert isinstance(law, PiecewiseCubicLaw)
    np.testing.assert_array_equal(law.mesh, np.unique(theta))
    np.testing.assert_array_equal(law.jerk, [-3.0e5, 2.0e5, 2.0e5])
    assert problem.echo()["tethers"][0]["exact"].startswith("piecewise cubic")
