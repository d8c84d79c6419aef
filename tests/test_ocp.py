"""The collocation transcription: exact derivatives, local errors, mesh refinement."""

import casadi as ca
import numpy as np
import pytest

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal import refinement
from tssopt.optimal.grid import Mesh, initial_mesh
from tssopt.optimal.guess import initial_guess
from tssopt.optimal.manoeuvre import manoeuvre_of
from tssopt.optimal.nlp import ipopt_options, solve_collocation
from tssopt.optimal.physics import relative_coordinates
from tssopt.optimal.refinement import (
    interval_ends,
    interval_error_components,
    interval_errors,
    prefetch_interval_integrator,
    refine_mesh,
    restarted_states,
)
from tssopt.optimal.transcription import Transcription
from tssopt.problem import load_problem
from tssopt.simulate import IntegratorOptions, simulate

PROBLEMS = "problems"


@pytest.fixture(scope="module")
def fig5():
    return load_problem(f"{PROBLEMS}/fig5.yaml")


CONFIGURATIONS = {
    "profile, attitude and peak": {"weights": {"attitude": 1.0, "peak": 1.0}},
    "free gains": {"free_offset_gains": True, "free_tension_gains": True},
    "mechanism and tether limits (with the start point)": {
        "free_offset_gains": True,
        "max_offset_stroke": 2e-3,
        "max_offset_speed": 30.0,
        "max_tension": 5e4,
        "max_reel_power": 3e7,
    },
    "mechanism limits with sensor noise": {
        "free_offset_gains": True,
        "max_offset_stroke": 2e-2,
        "max_offset_speed": 5.0,
        "attitude_noise": 1e-4,
        "rate_noise": 1e-3,
    },
    "free duration, every term": {
        "free_duration": True,
        "free_offset_gains": True,
        "weights": {
            "attitude": 1.0,
            "time": 1.0,
            "effort": 0.1,
            "residual": 1.0,
            "offset_motion": 0.5,
            "spin": 1.0,
        },
        "target_spin_rate": 10.0,
        "horizon": None,
        "settle": 0.0,
    },
    "free duration and a settle window after it": {
        "free_duration": True,
        "weights": {"attitude": 1.0, "time": 1.0, "effort": 0.1, "residual": 1.0},
        "horizon": None,
        "settle": 0.05,  # orbits: the last of the three intervals
    },
}


# The offset mechanism's lag (its (a, c) as NLP states): T = 5 s at Ω = 0.0011 rad/s.
LAGGED = ["control.offset.time_constant=0.0055"]


@pytest.mark.parametrize(
    ("name", "lagged"),
    [(name, False) for name in CONFIGURATIONS if "noise" not in name]
    + [
        ("mechanism and tether limits (with the start point)", True),
        ("free gains", True),
        ("mechanism limits with sensor noise", True),
    ],
)
def test_assembled_derivatives_equal_casadi_ad(fig5, name, lagged):
    """grad f, jac g and the Hessian of the Lagrangian, assembled point by point, equal
    CasADi's automatic derivatives of the same NLP at a perturbed point."""
    settings = OcpSettings(intervals=3, jit=False, **CONFIGURATIONS[name])
    problem = load_problem(f"{PROBLEMS}/fig5.yaml", LAGGED) if lagged else fig5
    manoeuvre = manoeuvre_of(problem, settings)
    assert manoeuvre.mechanism_size == (4 if lagged else 0)
    end = 2 if manoeuvre.settle else 3
    breakpoints = np.linspace(0.0, 1.0, 4)
    if manoeuvre.settle:  # the manoeuvre's end where the guess's window puts it
        breakpoints[1:3] = np.array([0.5, 1.0]) * manoeuvre.duration / manoeuvre.horizon
    mesh = Mesh(breakpoints=breakpoints, end=end)
    guess, _ = initial_guess("smooth", manoeuvre, settings, mesh, None)
    nlp = Transcription(manoeuvre, settings, mesh, guess)
    if manoeuvre.settle:  # the last interval's points are the settle's: θ' = its length
        coefficients = np.asarray(nlp.points.arguments[0])
        np.testing.assert_allclose(coefficients[3, -3:], manoeuvre.settle / (1 - breakpoints[2]))
    rng = np.random.default_rng(0)
    w = nlp.w0 * (1 + 0.01 * rng.standard_normal(nlp.w0.size)) + 1e-3 * rng.standard_normal(
        nlp.w0.size
    )
    lam = rng.standard_normal(nlp.g.numel())
    sigma = 0.7
    p = ca.DM.zeros(0)
    jacobian = ca.Function("j", [nlp.w], [ca.jacobian(nlp.g, nlp.w)])
    gradient = ca.Function("g", [nlp.w], [ca.gradient(nlp.f, nlp.w)])
    lagrangian = sigma * nlp.f + ca.dot(ca.DM(lam), nlp.g)
    hessian = ca.Function("h", [nlp.w], [ca.triu(ca.hessian(lagrangian, nlp.w)[0])])

    def dense(m):
        return np.asarray(ca.densify(m))

    pairs = {
        "jac_g": (dense(nlp.jac_g(w, p)[1]), dense(jacobian(w))),
        "grad_f": (dense(nlp.grad_f(w, p)[1]).ravel(), dense(gradient(w)).ravel()),
        "hess_lag": (dense(nlp.hess_lag(w, p, sigma, lam)), dense(hessian(w))),
    }
    for label, (assembled, automatic) in pairs.items():
        assert np.any(automatic != 0), label
        scale = np.max(np.abs(automatic))
        np.testing.assert_allclose(assembled, automatic, rtol=0, atol=1e-11 * scale, err_msg=label)


def test_refine_mesh_splits_where_the_error_is_and_respects_the_limit():
    mesh = Mesh(breakpoints=np.linspace(0.0, 1.0, 6), end=4)
    errors = np.array([1e-3, 1e-6, 2e-4, 1e-6, 1e-8])
    refined = refine_mesh(mesh, errors, tolerance=1e-4, degree=3, limit=100)
    # (1e-3/1e-4)^(1/4) = 1.78 -> 2 parts; 2e-4 -> 2 parts; the others stay.
    assert refined.intervals == 7
    np.testing.assert_allclose(refined.breakpoints[:3], [0.0, 0.1, 0.2])
    assert refined.end == 6  # the manoeuvre's end stays a mesh point
    np.testing.assert_allclose(refined.breakpoints[refined.end], 0.8)
    many = refine_mesh(mesh, np.array([1e4, 1e-6, 1.0, 1e-6, 1e-8]), 1e-4, 3, limit=100)
    assert many.intervals == 8 + 1 + 8 + 1 + 1  # capped at 8 parts
    limited = refine_mesh(mesh, np.array([1e4, 1e-6, 1.0, 1e-6, 1e-8]), 1e-4, 3, limit=12)
    assert limited.intervals == 12
    # The worst interval keeps its split; the lesser one gives up first.
    assert np.diff(limited.breakpoints)[0] == pytest.approx(0.2 / 8)


def test_the_check_and_the_replay_run_at_once_give_the_numbers_of_each_alone(fig5):
    """interval_ends runs the error check's integrations (each interval from its
    collocation start) and the warm start's chain (from the initial state) on two threads
    at once: both equal, to the last bit, what each gives when run alone."""
    settings = OcpSettings(intervals=12, jit=False, grading="uniform", weights={"attitude": 1.0})
    manoeuvre = manoeuvre_of(fig5, settings)
    mesh = initial_mesh(manoeuvre, settings)
    guess, _ = initial_guess("smooth", manoeuvre, settings, mesh, None)
    result, _, _ = solve_collocation(manoeuvre, settings, mesh, guess)
    assert result.success, result.status
    local, chained = interval_ends(result, manoeuvre, settings)
    every, ends = np.arange(mesh.intervals), np.ones(mesh.intervals)
    alone = restarted_states(result, manoeuvre, settings, every, ends)
    chain = restarted_states(result, manoeuvre, settings, every, ends, chained=True)
    assert np.array_equal(local, alone) and np.array_equal(chained, chain)
    assert not np.array_equal(local, chained)  # two different integrations
    assert np.array_equal(
        interval_errors(result, manoeuvre, settings),
        np.max(interval_error_components(result, manoeuvre, settings, ends=local), axis=1),
    )


def test_the_integrator_compiled_in_another_process_is_the_one_the_check_uses(
    fig5, tmp_path, monkeypatch
):
    """prefetch_interval_integrator compiles the first check's interval integrator in a
    process of its own into the object cache; the check then builds it from the cache:
    its generated sources hash to the objects already there (the wrapper compiles only a
    key it lacks), so the cache holds no new object afterwards."""
    import dataclasses

    monkeypatch.setenv("TSSOPT_CACHE_DIR", str(tmp_path))
    settings = OcpSettings(intervals=12, grading="uniform", weights={"attitude": 1.0})
    assert settings.jit and settings.free_profile
    manoeuvre = manoeuvre_of(fig5, settings)
    refinement._stop_prefetches()  # none left by an earlier test's solve
    refinement._INTERVAL_INTEGRATORS.clear()
    assert prefetch_interval_integrator(manoeuvre, settings)
    (process,) = refinement._PREFETCHES.values()
    assert process.wait(timeout=600) == 0
    prefetched = sorted(path.name for path in tmp_path.glob("*.o"))
    assert prefetched  # the integrator's functions, compiled
    interpreted = dataclasses.replace(settings, jit=False)  # no collocation objects
    mesh = initial_mesh(manoeuvre, interpreted)
    guess, _ = initial_guess("smooth", manoeuvre, interpreted, mesh, None)
    result, _, _ = solve_collocation(manoeuvre, interpreted, mesh, guess)
    assert result.success, result.status
    errors = interval_errors(result, manoeuvre, settings)  # the compiled integrator
    assert np.all(np.isfinite(errors))
    assert sorted(path.name for path in tmp_path.glob("*.o")) == prefetched
    assert not prefetch_interval_integrator(manoeuvre, settings)  # held by this process now
    np.testing.assert_allclose(errors, interval_errors(result, manoeuvre, interpreted), rtol=1e-6)


@pytest.mark.parametrize("lagged", [False, True], ids=["ideal mechanism", "lagged mechanism"])
def test_collocation_error_falls_at_the_order_of_radau_collocation(lagged):
    """The collocated end state against an IDAS run of the same inputs: as the intervals
    double, the difference falls by 2^p with p >= 3 (Radau IIA with 3 points: order 5 at
    mesh points for smooth problems, 4 with the stiff order reduction; measured 4.3, 3.5).

    The profile is the sine law (nothing free: the NLP only solves the collocation
    equations). The tether is softened to C = 1e6 so its axial vibration is resolved by
    these meshes; with C = 1e8 that mode (~1e4 rad/rad) is damped by the scheme, not
    resolved, and the difference does not fall until the mesh resolves it.
    """
    problem = load_problem(f"{PROBLEMS}/fig5.yaml", ["system.C=1e6", *(LAGGED * lagged)])
    errors = []
    for intervals in (20, 40, 80):
        settings = OcpSettings(
            intervals=intervals,
            free_profile=False,
            jit=False,
            grading="uniform",
            weights={"attitude": 1.0},
        )
        manoeuvre = manoeuvre_of(problem, settings)
        mesh = initial_mesh(manoeuvre, settings)
        guess, _ = initial_guess("sine", manoeuvre, settings, mesh, None)
        result, transcription, _ = solve_collocation(manoeuvre, settings, mesh, guess)
        assert result.success, result.status
        replay = simulate(
            manoeuvre.system,
            manoeuvre.initial_state,
            np.array([manoeuvre.theta_start, result.theta[-1]]),
            inputs=manoeuvre.inputs(result.profile_laws(), result.gains),
            options=IntegratorOptions(rtol=1e-11, atol=1e-13),
        )
        transform = relative_coordinates(transcription.layout, manoeuvre.mechanism_size)
        collocated = transform @ result.states[-1]
        simulated = transform @ replay.extended_states[-1]
        scale = np.maximum(np.abs(transform @ result.states.T).max(axis=1), 1e-6)
        errors.append(np.max(np.abs(collocated - simulated) / scale))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-5, errors
    assert np.all(orders >= 3.0), (errors, orders)


def test_hsl_solver_without_its_library_falls_back_to_mumps_with_a_warning(tmp_path):
    missing = tmp_path / "libhsl.so"
    for library in (None, missing):
        ipopt = {"linear_solver": "ma57"}
        if library is not None:
            ipopt["hsl_library"] = str(library)
        options, warnings = ipopt_options(OcpSettings(ipopt=ipopt), verbose=False)
        assert options["ipopt.linear_solver"] == "mumps"
        assert len(warnings) == 1 and "ma57" in warnings[0] and "using MUMPS" in warnings[0]
    options, warnings = ipopt_options(
        OcpSettings(ipopt={"linear_solver": "spral", "max_iter": 7, "warm_start": True}),
        verbose=False,
    )
    assert options["ipopt.linear_solver"] == "spral" and not warnings
    assert options["ipopt.max_iter"] == 7 and options["ipopt.warm_start"] == "yes"


def test_mumps_orders_longer_chains_by_nested_dissection_unless_the_user_chose():
    from tssopt.optimal.nlp import NESTED_DISSECTION_BODIES

    def order(bodies, ipopt=None):
        options, _ = ipopt_options(OcpSettings(ipopt=ipopt or {}), False, bodies)
        return options["ipopt.mumps_pivot_order"]

    assert NESTED_DISSECTION_BODIES == 4
    assert [order(n) for n in (2, 3, 4, 6, 8)] == [6, 6, 5, 5, 5]
    assert order(6, {"mumps_pivot_order": 6}) == 6 and order(2, {"mumps_pivot_order": 5}) == 5
    options, _ = ipopt_options(OcpSettings(ipopt={"linear_solver": "spral"}), False, 6)
    assert "ipopt.mumps_pivot_order" not in options


@pytest.mark.parametrize("profile", ["given sine law", "piecewise cubic"])
def test_interval_errors_equal_idas_runs_restarted_at_each_interval(fig5, profile):
    """interval_errors (CVODES through the one cached, parametrised integrator) against
    independent IDAS runs of the full input law, restarted at each interval's start."""
    import dataclasses

    settings = OcpSettings(
        intervals=12, free_profile=False, jit=False, grading="uniform", weights={"attitude": 1.0}
    )
    manoeuvre = manoeuvre_of(fig5, settings)
    mesh = initial_mesh(manoeuvre, settings)
    guess, _ = initial_guess("sine", manoeuvre, settings, mesh, None)
    result, transcription, _ = solve_collocation(manoeuvre, settings, mesh, guess)
    assert result.success, result.status
    if profile == "piecewise cubic":
        # The profile states and jerk of the NLP as a free profile's cubic pieces.
        result = dataclasses.replace(result, given_laws=None)
        settings = dataclasses.replace(settings, free_profile=True)
    errors = interval_errors(result, manoeuvre, settings)
    inputs = manoeuvre.inputs(result.profile_laws(), result.gains)
    transform = relative_coordinates(transcription.layout)
    scale = np.maximum(np.abs(transform @ result.states.T).max(axis=1), 1e-6)
    first = np.arange(mesh.intervals) * (settings.degree + 1)
    checked = 0
    for k in np.argsort(errors)[-4:]:
        start, end = first[k], first[k] + settings.degree + 1
        run = simulate(
            manoeuvre.system,
            result.states[start],
            result.theta[[start, end]],
            inputs=inputs,
            options=IntegratorOptions(rtol=1e-11, atol=1e-13),
        )
        independent = np.max(np.abs(transform @ (run.states[-1] - result.states[end])) / scale)
        assert errors[k] == pytest.approx(independent, rel=1e-3), (k, errors[k], independent)
        checked += errors[k] > 1e-6
    assert checked >= 2, errors
