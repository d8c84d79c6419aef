"""The CasADi Lagrangian model against Kane's method in sympy (tests/kane_reference.py)."""

import casadi as ca
import numpy as np
import pytest
from kane_reference import two_body_accelerations

from tssopt.model import build_model
from tssopt.params import SystemParameters


def random_case(rng, eccentricity, taut=True):
    system = SystemParameters(
        masses=rng.uniform(0.5, 2.0, 2),
        inertias=[rng.uniform(0.8, 1.2, 3) for _ in range(2)],
        stiffness=[rng.uniform(1e3, 1e5)],
        attachments=rng.uniform(-1.0, 1.0, (1, 2, 3)),
        eccentricity=eccentricity,
    )
    model = build_model(2)
    layout = model.layout
    x = np.concatenate((rng.uniform(-1.0, 1.0, 9), rng.uniform(-2.0, 2.0, 9)))
    x[layout.length(0)] = rng.uniform(20.0, 40.0)
    theta = rng.uniform(0, 2 * np.pi)
    u = np.zeros(layout.n_inputs)
    u[2:8] = system.attachment_array.reshape(-1)
    u[8] = rng.uniform(-5.0, 5.0)  # tension-control force on l
    distance = model.evaluate_outputs(theta, x, u, system.vector())["distance"][0]
    u[0] = distance * (0.97 if taut else 1.05)  # l0 below the distance: taut
    u[1] = rng.uniform(-1.0, 1.0)  # dl0 does not enter the dynamics
    return system, model, theta, x, u


@pytest.mark.parametrize("eccentricity", [0.0, 0.3])
@pytest.mark.parametrize("taut", [True, False])
def test_accelerations_equal_kanes_method(eccentricity, taut):
    rng = np.random.default_rng(7 + int(taut) + int(10 * eccentricity))
    for _ in range(5):
        system, model, theta, x, u = random_case(rng, eccentricity, taut)
        reference, kane_mass_matrix = two_body_accelerations(theta, x, u, system)
        ddq = np.asarray(model.accelerations(theta, x, u, system.vector())).ravel()
        # Round-off: measured differences are 1e-16 of the largest acceleration.
        assert np.max(np.abs(ddq - reference)) < 1e-12 * np.max(np.abs(reference))
        # M = ∂²L/∂q'² with L = (T - V)/ν is ν times the time-domain mass matrix.
        nu = (1 + eccentricity * np.cos(theta)) ** 2 / (1 - eccentricity**2) ** 1.5
        mass_matrix = np.asarray(model.mass_matrix(theta, x, u, system.vector()))
        np.testing.assert_allclose(mass_matrix, nu * kane_mass_matrix, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("eccentricity", [0.0, 0.3])
def test_residual_vanishes_at_kanes_accelerations(eccentricity):
    """The implicit residual (IDAS, collocation) is Lagrange's equations, not a copy of M, F."""
    rng = np.random.default_rng(31 + int(10 * eccentricity))
    for taut in (True, False):
        system, model, theta, x, u = random_case(rng, eccentricity, taut)
        reference, _ = two_body_accelerations(theta, x, u, system)
        p = system.vector()
        residual = np.asarray(model.residual(theta, x, u, p, reference)).ravel()
        forcing = np.asarray(model.forcing(theta, x, u, p)).ravel()
        # Round-off of the largest generalised force (measured 2e-16 to 5e-15).
        assert np.max(np.abs(residual)) < 1e-12 * np.max(np.abs(forcing))


def random_line(rng, n_bodies):
    """A random taut state of an n-satellite line: (model, θ, x, u, p)."""
    model = build_model(n_bodies)
    layout = model.layout
    system = SystemParameters(
        masses=rng.uniform(0.5, 2.0, n_bodies),
        inertias=[rng.uniform(0.8, 1.2, 3) for _ in range(n_bodies)],
        stiffness=rng.uniform(1e3, 1e5, n_bodies - 1),
        attachments=rng.uniform(-1.0, 1.0, (n_bodies - 1, 2, 3)),
        eccentricity=0.2,
    )
    x = np.concatenate(
        (
            rng.uniform(-1.0, 1.0, layout.n_coordinates),
            rng.uniform(-2.0, 2.0, layout.n_coordinates),
        )
    )
    u = rng.uniform(-1.0, 1.0, layout.n_inputs)
    for j in range(layout.n_tethers):
        x[layout.length(j)] = rng.uniform(20.0, 40.0)
        u[layout.input_index(j, "l0")] = 0.97 * x[layout.length(j)]
    theta = rng.uniform(0, 2 * np.pi)
    return model, theta, x, u, system.vector()


@pytest.mark.parametrize("n_bodies", [2, 3, 4, 6])
def test_residual_is_mass_matrix_times_accelerations_minus_forcing(n_bodies):
    """The residual's directional derivative of the momenta equals M q'' - F (any q'')."""
    rng = np.random.default_rng(n_bodies)
    for _ in range(3):
        model, theta, x, u, p = random_line(rng, n_bodies)
        ddq = rng.uniform(-3.0, 3.0, model.layout.n_coordinates)
        mass_matrix = np.asarray(model.mass_matrix(theta, x, u, p))
        forcing = np.asarray(model.forcing(theta, x, u, p)).ravel()
        expected = mass_matrix @ ddq - forcing
        residual = np.asarray(model.residual(theta, x, u, p, ddq)).ravel()
        scale = np.max(np.abs(mass_matrix)) * np.max(np.abs(ddq)) + np.max(np.abs(forcing))
        assert np.max(np.abs(residual - expected)) < 1e-12 * scale


@pytest.mark.parametrize("n_bodies", [2, 3, 6])
def test_acceleration_jacobian_is_the_derivative_of_the_solve(n_bodies):
    """The accelerations' Jacobian (implicit function theorem on the residual, which the
    integrators use) equals CasADi's own derivative of M⁻¹F through the solve, and
    central differences."""
    rng = np.random.default_rng(40 + n_bodies)
    model, theta, x, u, p = random_line(rng, n_bodies)
    symbols = [
        ca.MX.sym(name, size)
        for name, size in zip("txup", (1, x.size, u.size, p.size), strict=True)
    ]
    solve = ca.solve(model.mass_matrix(*symbols), model.forcing(*symbols))
    point = (theta, x, u, p)
    ours = {}
    for argument in symbols:
        jacobian = ca.Function(
            "ours", symbols, [ca.jacobian(model.accelerations(*symbols), argument)]
        )
        theirs = ca.Function("theirs", symbols, [ca.jacobian(solve, argument)])
        ours[argument.name()] = np.asarray(jacobian(*point))
        expected = np.asarray(theirs(*point))
        scale = np.max(np.abs(expected))
        # Round-off: measured 2e-16 to 2e-14 of the largest entry.
        assert np.max(np.abs(ours[argument.name()] - expected)) < 1e-11 * scale
    step = 1e-6
    columns = []
    for i in range(x.size):
        shift = np.zeros(x.size)
        shift[i] = step
        plus = np.asarray(model.accelerations(theta, x + shift, u, p)).ravel()
        minus = np.asarray(model.accelerations(theta, x - shift, u, p)).ravel()
        columns.append((plus - minus) / (2 * step))
    expected = np.column_stack(columns)
    # Truncation (h²) and round-off (ε/h) of the differences: measured 3e-9 to 4e-9.
    error = np.max(np.abs(ours["x"] - expected))
    assert error < 1e-7 * np.max(np.abs(expected))
