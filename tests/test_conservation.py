"""Integrals of the motion: the Jacobi integral (e = 0) and the angular-momentum balance."""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from tssopt.equilibrium import AttitudeRates, initial_state
from tssopt.examples import constant_inputs, orbit_samples, paper_system
from tssopt.simulate import IntegratorOptions, simulate

EXCITED = AttitudeRates(chi=0.01, phi=0.01, gamma=0.01, eta=0.01)


@pytest.mark.parametrize("n_bodies", [2, 3])
def test_jacobi_integral_over_one_orbit(n_bodies):
    # e = 0, fixed l0, no control, paper's offsets (attitude coupled to the tethers),
    # attitude and out-of-plane motion excited ten times the paper's 0.001.
    system = paper_system(n_bodies)
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=200.0, rates=EXCITED)
    trajectory = simulate(
        system,
        x0,
        orbit_samples(1.0, 200),
        inputs=constant_inputs(system, 200.0),
        options=IntegratorOptions(rtol=1e-10, atol=1e-12),
    )
    assert trajectory.success, trajectory.message
    assert np.min(trajectory.outputs["strain"]) > 0  # taut throughout
    assert np.max(np.abs(trajectory.state("phi_1"))) > 1e-3  # really excited
    jacobi = trajectory.outputs["jacobi"].ravel()
    # Measured 6e-10 (two bodies) and 6e-10 (three).
    assert np.max(np.abs(jacobi - jacobi[0])) < 1e-8 * abs(jacobi[0])


@pytest.mark.parametrize("eccentricity", [0.0, 0.1])
def test_angular_momentum_changes_by_the_gravity_gradient_torque(eccentricity):
    # The inertial angular momentum about the centre of mass along the orbit normal obeys
    # dh/dt = τ_x (tensions and the tension-control force are internal): dh/dθ = τ_x/ν.
    # h comes from the positions and velocities, τ_x from the gravity potential: two
    # different paths through the model.
    system = paper_system(3, eccentricity=eccentricity)
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=300.0, rates=EXCITED)
    theta = orbit_samples(1.0, 4000)
    trajectory = simulate(
        system,
        x0,
        theta,
        inputs=constant_inputs(system, 300.0),
        options=IntegratorOptions(rtol=1e-10, atol=1e-12),
    )
    h = trajectory.outputs["angular_momentum"][:, 0]
    nu = (1 + eccentricity * np.cos(theta)) ** 2 / (1 - eccentricity**2) ** 1.5
    torque = trajectory.outputs["gravity_torque"].ravel()
    predicted = cumulative_simpson(torque / nu, x=theta, initial=0.0)
    assert np.ptp(h) > 0.1 * abs(h[0])  # the torque matters
    assert np.max(np.abs(h - h[0] - predicted)) < 1e-7 * np.ptp(h)
