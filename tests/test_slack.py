"""Slack tethers: the unilateral spring's kink, checked against known answers.

Two satellites with zero offsets start with the tether just straight (d = l0) and
approaching (l' < 0): the tether goes slack at once, the satellites coast, the tether
snaps taut, bounces, and so on (38 slack/taut transitions in one orbit). While slack the
relative motion of two point masses under the tidal (second-order) gravity of a circular
orbit is exactly the Hill-Clohessy-Wiltshire motion, a closed form. Across the bounces,
an event-located reference (each smooth piece integrated separately by an 8th-order
Runge-Kutta method, restarting at every transition) gives the answer that stepping over
the kinks must reproduce.
"""

import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline

from tssopt.examples import constant_inputs, orbit_samples, stable_inertia_system
from tssopt.model import build_model
from tssopt.simulate import IntegratorOptions, simulate

L0 = 200.0
APPROACH, SWING, OUT_OF_PLANE = -100.0, 0.2, 0.1  # l', β', η' at θ = 0


@pytest.fixture(scope="module")
def bouncing():
    system = stable_inertia_system(2, offset=0.0)
    layout = build_model(2).layout
    x0 = np.zeros(layout.n_states)
    x0[layout.length(0)] = L0
    x0[layout.rate(layout.length(0))] = APPROACH
    x0[layout.rate(layout.beta(0))] = SWING
    x0[layout.rate(layout.eta(0))] = OUT_OF_PLANE
    return system, x0, constant_inputs(system, L0), orbit_samples(1.0, 2000)


def hcw_state(theta):
    """Relative position and velocity (orbital axes: normal, radial, along-track) by HCW.

    x'' = -x, y'' - 2 z' - 3 y = 0, z'' + 2 y' = 0, solved by the matrix exponential.
    """
    system_matrix = np.zeros((6, 6))
    system_matrix[0:3, 3:6] = np.eye(3)
    system_matrix[3, 0] = -1.0
    system_matrix[4, 1], system_matrix[4, 5] = 3.0, 2.0
    system_matrix[5, 4] = -2.0
    start = np.array([0.0, L0, 0.0, -L0 * OUT_OF_PLANE, APPROACH, L0 * SWING])
    return scipy.linalg.expm(system_matrix * theta) @ start


def relative_position(trajectory):
    length, beta, eta = (trajectory.state(name) for name in ("l_1", "beta_1", "eta_1"))
    return np.column_stack(
        (
            -length * np.sin(eta),
            length * np.cos(eta) * np.cos(beta),
            length * np.cos(eta) * np.sin(beta),
        )
    )


def event_located_reference(system, x0, inputs, theta_end):
    """Final state by DOP853 on each smooth piece, restarting at every slack/taut event."""
    model = build_model(2)
    u = inputs.evaluate(0.0, x0)
    p = system.vector()
    x = ca.MX.sym("x", model.layout.n_states)
    rhs = ca.Function("rhs", [x], [ca.vertcat(x[9:], model.accelerations(0, x, u, p))])
    distance = ca.Function("distance", [x], [model.outputs(0, x, u, p)[0]])

    def gap(t, y):
        return float(distance(y)) - L0

    gap.terminal = True
    t, y, events = 0.0, np.asarray(x0, dtype=float), []
    while t < theta_end:
        # Step off the kink first, so that the event just passed does not fire again.
        nudge = solve_ivp(
            lambda s, v: np.asarray(rhs(v)).ravel(),
            (t, t + 1e-9),
            y,
            method="DOP853",
            rtol=1e-13,
            atol=1e-13,
        )
        t, y = nudge.t[-1], nudge.y[:, -1]
        piece = solve_ivp(
            lambda s, v: np.asarray(rhs(v)).ravel(),
            (t, theta_end),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
            events=gap,
        )
        if piece.status == 1:
            t, y = piece.t_events[0][0], piece.y_events[0][0]
            events.append(t)
        else:
            t, y = theta_end, piece.y[:, -1]
    return y, np.array(events)


def test_free_flight_is_hill_clohessy_wiltshire(bouncing):
    system, x0, inputs, _ = bouncing
    # First return to d = l0 on the closed form (0.28600 rad).
    first_return = scipy.optimize.brentq(
        lambda t: np.linalg.norm(hcw_state(t)[:3]) - L0, 1e-3, 3.0, xtol=1e-15
    )
    # Samples every 1e-6 rad around the return resolve where the tether snaps taut.
    theta = np.concatenate((np.linspace(0.0, 0.285, 200), np.linspace(0.2851, 0.2871, 2001)))
    trajectory = simulate(
        system, x0, theta, inputs=inputs, options=IntegratorOptions(rtol=1e-10, atol=1e-12)
    )
    coasting = theta < first_return
    expected = np.array([hcw_state(t)[:3] for t in theta[coasting]])
    error = np.max(np.abs(relative_position(trajectory)[coasting] - expected))
    assert error < 1e-7 * L0
    assert np.all(trajectory.outputs["strain"][coasting] <= 0)
    assert np.all(trajectory.outputs["tension"][coasting] == 0)
    separation = CubicHermiteSpline(theta, trajectory.state("l_1") - L0, trajectory.state("dl_1"))
    crossing = separation.roots(extrapolate=False)
    crossing = crossing[crossing > 1e-3][0]
    assert crossing == pytest.approx(first_return, rel=1e-8)


def test_bounces_match_an_event_located_reference(bouncing):
    system, x0, inputs, theta = bouncing
    reference, events = event_located_reference(system, x0, inputs, theta[-1])
    assert events.size == 38
    assert events[0] == pytest.approx(
        scipy.optimize.brentq(lambda t: np.linalg.norm(hcw_state(t)[:3]) - L0, 1e-3, 3.0), rel=1e-10
    )
    errors = {}
    for rtol in (1e-8, 1e-10):
        trajectory = simulate(
            system, x0, theta, inputs=inputs, options=IntegratorOptions(rtol=rtol, atol=rtol * 1e-2)
        )
        scale = np.maximum(np.max(np.abs(trajectory.states), axis=0), 1.0)
        errors[rtol] = np.max(np.abs(trajectory.final_state - reference) / scale)
    # Measured: 1.4e-4 at rtol = 1e-8 and 4.4e-6 at 1e-10, errors that fall with the tolerance.
    assert errors[1e-10] < 2e-5
    assert errors[1e-8] / errors[1e-10] > 10


def test_jacobi_integral_survives_the_bounces(bouncing):
    system, x0, inputs, theta = bouncing
    trajectory = simulate(
        system, x0, theta, inputs=inputs, options=IntegratorOptions(rtol=1e-10, atol=1e-12)
    )
    strain = trajectory.outputs["strain"].ravel()
    assert np.sum(np.diff(np.sign(strain)) != 0) >= 30  # many transitions between samples
    jacobi = trajectory.outputs["jacobi"].ravel()
    assert np.max(np.abs(jacobi - jacobi[0])) < 2e-7 * abs(jacobi[0])
    assert math.isfinite(jacobi[-1])
