"""Simulation benchmarks: tssopt's IDAS path against what a user would use instead.

For each case every method runs on a ladder of tolerances; each run's error is the
largest error of its final state against a tight-tolerance reference (each state
scaled by its largest magnitude over the reference run). Speed is compared at matched
accuracy: for a target error, each method's fastest run that meets it.

The scipy methods integrate the same model: the explicit right-hand side
x' = (q', M⁻¹F) and its Jacobian are evaluated through the same CasADi functions, so
only the integrator differs.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from tssopt.model import build_model
from tssopt.problem import Problem, load_problem
from tssopt.simulate import IntegratorOptions, simulate

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"

CASES = {
    "fig2a": ("fig2a.yaml", 1.0),
    "fig3": ("fig3.yaml", 1.0),
    "fig4": ("fig4.yaml", 0.5),
}

TSSOPT_METHODS = {
    "tssopt idas-dae": {"method": "idas-dae"},
    "tssopt idas-dae jit": {"method": "idas-dae", "jit": True},
    "tssopt idas-ode": {"method": "idas-ode"},
    "tssopt cvodes": {"method": "cvodes"},
}
SCIPY_METHODS = ("Radau", "BDF", "LSODA")


@dataclass
class Run:
    """One method on one case at one tolerance: wall times of the repeats and the error."""

    case: str
    method: str
    rtol: float
    wall: list
    steps: int | None
    evaluations: int
    error: float

    @property
    def median(self) -> float:
        return statistics.median(self.wall)

    def as_dict(self) -> dict:
        return {
            "case": self.case,
            "method": self.method,
            "rtol": self.rtol,
            "wall_s": self.wall,
            "wall_median_s": self.median,
            "wall_spread_s": max(self.wall) - min(self.wall),
            "steps": self.steps,
            "function_evaluations": self.evaluations,
            "final_state_error": self.error,
        }


def case_problem(case: str, samples_per_orbit: int = 200) -> tuple[Problem, np.ndarray]:
    file, orbits = CASES[case]
    problem = load_problem(PROBLEMS / file)
    count = round(orbits * samples_per_orbit) + 1
    theta = problem.theta_start + 2 * np.pi * np.linspace(0.0, orbits, count)
    return problem, theta


def reference(case: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Final state at rtol 1e-12 (IDAS), its scale, and its distance to CVODES at 1e-12."""
    problem, theta = case_problem(case)
    x0 = problem.initial_state()
    runs = {}
    for method in ("idas-dae", "cvodes"):
        options = IntegratorOptions(method=method, rtol=1e-12, atol=1e-14, max_num_steps=10**7)
        runs[method] = simulate(problem.system, x0, theta, inputs=problem.inputs, options=options)
    best = runs["idas-dae"]
    scale = np.maximum(np.max(np.abs(best.states), axis=0), 1e-3)
    spread = float(np.max(np.abs(best.final_state - runs["cvodes"].final_state) / scale))
    return best.final_state, scale, spread


def _error(final, ref, scale) -> float:
    return float(np.max(np.abs(np.asarray(final) - ref) / scale))


def run_tssopt(case, label, rtol, repeats, ref, scale) -> Run:
    problem, theta = case_problem(case)
    x0 = problem.initial_state()
    options = IntegratorOptions(rtol=rtol, atol=rtol * 1e-2, **TSSOPT_METHODS[label])
    # One untimed run builds (and for jit compiles) the integrator, as a second run in a
    # process would find it cached; build cost is measured separately.
    simulate(problem.system, x0, theta, inputs=problem.inputs, options=options)
    walls, trajectory = [], None
    for _ in range(repeats):
        started = time.perf_counter()
        trajectory = simulate(problem.system, x0, theta, inputs=problem.inputs, options=options)
        walls.append(time.perf_counter() - started)
    return Run(
        case,
        label,
        rtol,
        walls,
        trajectory.stats["nsteps"],
        trajectory.stats["nfevals"],
        _error(trajectory.final_state, ref, scale),
    )


def explicit_functions(problem: Problem):
    """x' = f(θ, x) and its Jacobian through the model's CasADi functions."""
    model = build_model(problem.system.n_bodies)
    layout = model.layout
    theta = ca.MX.sym("theta")
    x = ca.MX.sym("x", layout.n_states)
    law = problem.inputs.function(layout)
    u = law(theta, x, problem.inputs.parameter_values())
    p = problem.system.vector()
    rate = ca.vertcat(x[layout.n_coordinates :], model.accelerations(theta, x, u, p))
    rhs = ca.Function("rhs", [theta, x], [rate])
    jacobian = ca.Function("rhs_jacobian", [theta, x], [ca.jacobian(rate, x)])
    return rhs, jacobian


def run_scipy(case, method, rtol, repeats, ref, scale) -> Run:
    problem, theta = case_problem(case)
    x0 = problem.initial_state()
    rhs, jacobian = explicit_functions(problem)

    def f(t, y):
        return np.asarray(rhs(t, y)).ravel()

    def jac(t, y):
        return np.asarray(jacobian(t, y))

    walls, solution = [], None
    for _ in range(repeats):
        started = time.perf_counter()
        solution = solve_ivp(
            f,
            (theta[0], theta[-1]),
            x0,
            method=method,
            t_eval=theta,
            rtol=rtol,
            atol=rtol * 1e-2,
            jac=jac,
        )
        walls.append(time.perf_counter() - started)
    # solve_ivp does not report its step count; nfev (+ Jacobians, LU) is the work.
    error = _error(solution.y[:, -1], ref, scale) if solution.success else float("inf")
    return Run(case, f"scipy {method}", rtol, walls, None, solution.nfev, error)


def matched(runs: list[Run], target: float) -> dict:
    """Each method's fastest run whose error is at most ``target``."""
    best = {}
    for run in runs:
        if run.error <= target and (run.method not in best or run.median < best[run.method].median):
            best[run.method] = run
    return best


def build_times(repeats: int) -> dict:
    """Cold build of the 3-satellite model and integrator, in fresh processes; then warm."""
    code = (
        "import time; t = time.perf_counter();"
        "from tssopt.problem import load_problem; from tssopt.simulate import simulate;"
        "import numpy as np;"
        "p = load_problem(r'%s'); x0 = p.initial_state();"
        "t1 = time.perf_counter();"
        "tr = simulate(p.system, x0, p.theta_start + np.linspace(0, 1e-3, 2), inputs=p.inputs);"
        "t2 = time.perf_counter();"
        "tr = simulate(p.system, x0, p.theta_start + np.linspace(0, 1e-3, 2), inputs=p.inputs);"
        "t3 = time.perf_counter();"
        "print(t1 - t, tr.stats['build_time'], t2 - t1, t3 - t2)"
    ) % (PROBLEMS / "fig4.yaml")
    first, warm_build, cold_call, warm_call = [], [], [], []
    for _ in range(repeats):
        output = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.split()
        values = [float(v) for v in output]
        first.append(values[0])
        warm_build.append(values[1])
        cold_call.append(values[2])
        warm_call.append(values[3])
    return {
        "import_and_equilibrium_s": first,
        "first_simulate_s (model + integrator build + tiny run)": cold_call,
        "second_simulate_s": warm_call,
        "second_simulate_build_s": warm_build,
    }
