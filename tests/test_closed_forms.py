"""Closed-form limits of the model (issue 2): libration frequencies, eq. (12), elliptic dumbbell."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline
from scipy.special import ellipk

from tssopt.equilibrium import AttitudeRates, initial_state
from tssopt.examples import constant_inputs, orbit_samples, paper_system, stable_inertia_system
from tssopt.model import build_model
from tssopt.simulate import IntegratorOptions, simulate

NO_RATES = AttitudeRates(chi=0.0, phi=0.0, gamma=0.0, eta=0.0)
TIGHT = IntegratorOptions(rtol=1e-10, atol=1e-12)


def crossings(trajectory, name, level=0.0):
    """θ where a state crosses ``level``, from a cubic Hermite fit of it and its rate."""
    values = trajectory.state(name) - level
    rates = trajectory.state("d" + name)
    return CubicHermiteSpline(trajectory.theta, values, rates).roots(extrapolate=False)


def angular_frequency(trajectory, name):
    """Mean angular frequency [rad per rad of θ] from the zero crossings of a state."""
    roots = crossings(trajectory, name)
    assert roots.size >= 6, f"{name} crossed zero only {roots.size} times"
    half_period = (roots[-1] - roots[0]) / (roots.size - 1)
    return math.pi / half_period


def librating_pair(rates):
    """Two satellites with zero offsets at rest on the local vertical, given initial rates."""
    system = stable_inertia_system(2, offset=0.0)
    x0 = initial_state(system, spin_rate=0.0, unstretched_lengths=200.0, rates=NO_RATES)
    layout = build_model(2).layout
    for name, value in rates.items():
        x0[layout.state_index(name)] = value
    return system, x0


def test_in_plane_and_out_of_plane_libration_frequencies():
    # Rigid dumbbell, circular orbit: β'' + 3 sin β cos β = 0 and η'' + 4 η = 0 for small
    # motion: frequencies √3 and 2 per radian of θ. The tether acts through the mass
    # centres (zero offsets), so the satellites' attitude does not enter.
    system, x0 = librating_pair({"dbeta_1": 1e-4, "deta_1": 1e-4})
    trajectory = simulate(
        system, x0, orbit_samples(3.0, 400), inputs=constant_inputs(system, 200.0), options=TIGHT
    )
    assert trajectory.success, trajectory.message
    assert angular_frequency(trajectory, "beta_1") == pytest.approx(math.sqrt(3.0), rel=1e-5)
    assert angular_frequency(trajectory, "eta_1") == pytest.approx(2.0, rel=1e-5)
    # Decoupled: the satellites, started at rest in the orbital frame, stay there.
    assert np.max(np.abs(trajectory.state("alpha_1"))) < 1e-12


def test_satellite_pitch_libration_frequency():
    # A rigid satellite librating in pitch about the local vertical: ω² = 3 (Iz - Iy)/Ix.
    system, x0 = librating_pair({"dalpha_1": 1e-4})
    ix, iy, iz = system.inertias[0]
    trajectory = simulate(
        system, x0, orbit_samples(3.0, 400), inputs=constant_inputs(system, 200.0), options=TIGHT
    )
    expected = math.sqrt(3.0 * (iz - iy) / ix)
    assert angular_frequency(trajectory, "alpha_1") == pytest.approx(expected, rel=1e-5)
    # The other satellite and the tether are untouched.
    assert np.max(np.abs(trajectory.state("alpha_2"))) < 1e-12
    assert np.max(np.abs(trajectory.state("beta_1"))) < 1e-12


def test_spinning_array_turn_period_is_eq12():
    # Eq. (12): sin β = sn(β0' θ, k), k = √3/β0'; one full turn of β takes 4K(k)/β0'.
    # β0' = 2: 0.6864 orbits (the paper's 0.686). The satellites' own inertia and gravity
    # gradient shift it by 2(Iz - Iy - Ix)/(μ l²) ≈ -1.6e-4 relative; measured -1.3e-4.
    system = paper_system(2)
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=200.0)
    trajectory = simulate(
        system, x0, orbit_samples(0.75, 400), inputs=constant_inputs(system, 200.0), options=TIGHT
    )
    turn = crossings(trajectory, "beta_1", level=2 * math.pi)
    k = math.sqrt(3.0) / 2.0
    expected = 4 * ellipk(k**2) / 2.0
    assert expected / (2 * math.pi) == pytest.approx(0.6864, abs=5e-5)
    assert turn.size == 1
    assert turn[0] == pytest.approx(expected, rel=1e-3)
    assert turn[0] == pytest.approx(expected, rel=3e-4)


def elliptic_dumbbell(theta, e, spin_rate):
    """(1 + e cos θ) β'' - 2 e sin θ (1 + β') + 3 sin β cos β = 0, β(0) = 0, β'(0) = β0'."""

    def rhs(t, y):
        beta, rate = y
        return [
            rate,
            (2 * e * math.sin(t) * (1 + rate) - 1.5 * math.sin(2 * beta)) / (1 + e * math.cos(t)),
        ]

    solution = solve_ivp(
        rhs,
        (theta[0], theta[-1]),
        [0.0, spin_rate],
        t_eval=theta,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    return solution.y[0]


def elliptic_run(C, spin_rate, options):
    system = stable_inertia_system(2, C=C, offset=0.0, eccentricity=0.1)
    x0 = initial_state(system, spin_rate=spin_rate, unstretched_lengths=200.0, rates=NO_RATES)
    theta = orbit_samples(1.0, 400)
    trajectory = simulate(system, x0, theta, inputs=constant_inputs(system, 200.0), options=options)
    assert trajectory.success, trajectory.message
    return np.max(np.abs(trajectory.state("beta_1") - elliptic_dumbbell(theta, 0.1, spin_rate)))


@pytest.mark.parametrize("spin_rate", [2.0, 0.3])
def test_elliptic_orbit_follows_the_rigid_dumbbell(spin_rate):
    # e = 0.1, zero offsets, C = 1e10: β(θ) of the full model against the rigid dumbbell.
    options = IntegratorOptions(rtol=1e-9, atol=1e-9)
    assert elliptic_run(1e10, spin_rate, options) < 1e-4


def test_elastic_difference_from_the_rigid_dumbbell_falls_as_one_over_C():
    options = IntegratorOptions(rtol=1e-9, atol=1e-9)
    soft, stiff = elliptic_run(1e8, 2.0, options), elliptic_run(1e10, 2.0, options)
    # Measured 4.4e-4 and 4.2e-6: a ratio of 106 for a stiffness ratio of 100.
    assert 50 < soft / stiff < 200
