"""Symmetries of the model: reversing the satellites' order, and the planar subset."""

import math

import numpy as np

from tssopt.equilibrium import AttitudeRates, initial_state
from tssopt.examples import constant_inputs, orbit_samples, paper_system
from tssopt.model import build_model
from tssopt.params import SystemParameters
from tssopt.simulate import IntegratorOptions, simulate

OPTIONS = IntegratorOptions(rtol=1e-10, atol=1e-12)


def reversed_system(system: SystemParameters) -> SystemParameters:
    """The same array numbered from the other end.

    Satellite i becomes n+1-i and tether j becomes n-j. Each body frame is turned by π
    about its x axis (so that its y axis again points along the new tether direction),
    which maps a body-frame attachment (a, b, c) to (a, -b, -c), and the two ends of a
    tether swap.
    """
    flip = np.array([1.0, -1.0, -1.0])
    attachments = system.attachment_array[::-1, ::-1, :] * flip
    return SystemParameters(
        masses=system.masses[::-1],
        inertias=system.inertias[::-1],
        stiffness=system.stiffness[::-1],
        attachments=attachments,
        eccentricity=system.eccentricity,
    )


def reversed_state(x: np.ndarray, n_bodies: int) -> np.ndarray:
    """The state of the renumbered array: α + π, -φ, -γ; β + π, -η; l unchanged."""
    layout = build_model(n_bodies).layout
    y = np.empty_like(x)
    for rates in (False, True):
        shift = layout.n_coordinates if rates else 0
        turn = 0.0 if rates else math.pi
        for i in range(n_bodies):
            k = n_bodies - 1 - i
            y[shift + layout.alpha(k)] = x[shift + layout.alpha(i)] + turn
            y[shift + layout.phi(k)] = -x[shift + layout.phi(i)]
            y[shift + layout.gamma(k)] = -x[shift + layout.gamma(i)]
        for j in range(n_bodies - 1):
            k = n_bodies - 2 - j
            y[shift + layout.length(k)] = x[shift + layout.length(j)]
            y[shift + layout.beta(k)] = x[shift + layout.beta(j)] + turn
            y[shift + layout.eta(k)] = -x[shift + layout.eta(j)]
    return y


def test_reversing_the_satellites_gives_the_mirrored_motion():
    # Unequal satellites, tethers and lopsided attachment points, eccentric orbit, every
    # coordinate perturbed: nothing in the set-up is symmetric but the numbering.
    rng = np.random.default_rng(3)
    n_bodies = 3
    facing = np.array([[[0, 2.0, 0], [0, -2.0, 0]]] * 2)
    system = SystemParameters(
        masses=[1.4, 1.0, 0.7],
        inertias=[[1.0, 1.2, 0.6], [0.8, 0.9, 0.5], [1.3, 1.0, 0.9]],
        stiffness=[1e8, 6e7],
        attachments=facing + rng.uniform(-0.1, 0.1, (2, 2, 3)),
        eccentricity=0.05,
    )
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=[300.0, 200.0])
    x0 += rng.uniform(-1e-4, 1e-4, x0.size)
    theta = orbit_samples(0.5, 200)
    forward = simulate(
        system, x0, theta, inputs=constant_inputs(system, [300.0, 200.0]), options=OPTIONS
    )
    mirror = reversed_system(system)
    backward = simulate(
        mirror,
        reversed_state(x0, n_bodies),
        theta,
        inputs=constant_inputs(mirror, [200.0, 300.0]),
        options=OPTIONS,
    )
    mapped = np.array([reversed_state(x, n_bodies) for x in forward.states])
    scale = np.maximum(np.max(np.abs(mapped), axis=0), 1.0)
    # Two runs of the same motion agree to the integration error (measured 7e-8 here).
    assert np.max(np.abs(backward.states - mapped) / scale) < 1e-6
    np.testing.assert_allclose(
        backward.outputs["strain"][:, ::-1], forward.outputs["strain"], rtol=1e-6, atol=1e-12
    )


def test_planar_motion_stays_planar():
    system = paper_system(3)
    in_plane = AttitudeRates(chi=0.01, phi=0.0, gamma=0.0, eta=0.0)
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=200.0, rates=in_plane)
    trajectory = simulate(
        system, x0, orbit_samples(1.0, 200), inputs=constant_inputs(system, 200.0), options=OPTIONS
    )
    assert np.max(np.abs(trajectory.outputs["chi"])) > 1e-3  # the in-plane attitude moves
    for name in ("phi_1", "phi_2", "gamma_3", "eta_1", "eta_2", "dgamma_2", "deta_1"):
        assert np.max(np.abs(trajectory.state(name))) < 1e-15  # round-off (measured 6e-22)
