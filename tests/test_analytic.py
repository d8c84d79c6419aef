"""The paper's closed forms (tssopt.analytic), each against an independent value."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tssopt import analytic
from tssopt.equilibrium import EquilibriumError, steady_spin
from tssopt.examples import paper_system, sine_inputs


def test_sine_law_matches_the_casadi_law():
    theta = np.linspace(-0.5, 3.0, 41)
    lengths, rates = analytic.sine_law(
        theta, start_length=200.0, final_length=2000.0, duration=0.25, start=0.0
    )
    inputs = sine_inputs(paper_system(2), start_length=200.0, final_length=2000.0, duration=0.25)
    for t, length, rate in zip(theta, lengths, rates, strict=True):
        l0, dl0 = inputs.commanded_lengths(t)
        assert length == pytest.approx(l0[0], rel=1e-14)
        assert rate == pytest.approx(dl0[0], rel=1e-14, abs=1e-12)
    # By hand: at θ = 2πτ/2 the phase is π/4.
    middle = analytic.sine_law(
        [math.pi / 4], start_length=200.0, final_length=2000.0, duration=0.25
    )
    assert middle[0][0] == pytest.approx(200 + 1800 * math.sin(math.pi / 4))
    assert middle[1][0] == pytest.approx(1800 * math.cos(math.pi / 4))


def test_two_body_strain_and_separation_eq4():
    # By hand: p4 = 9 - 1 + 3 = 11; ε = 11·204/(2e8 - 2200); l = 2e8·204/(2e8 - 2200).
    assert analytic.gravity_centrifugal_load(2.0) == 11.0
    strain = analytic.two_body_strain(2.0, 200.0, C=1e8, offset=2.0)
    assert strain == pytest.approx(11 * 204 / (2e8 - 2200), rel=1e-14)
    separation = analytic.two_body_separation(2.0, 200.0, C=1e8, offset=2.0)
    assert separation == pytest.approx(2e8 * 204 / (2e8 - 2200), rel=1e-14)
    assert separation == pytest.approx(200 * (1 + strain) + 4, rel=1e-14)
    # And the model's own equilibrium (an independent path, tssopt.equilibrium).
    model = steady_spin(paper_system(2), spin_rate=2.0, unstretched_lengths=200.0)
    assert model.strains[0] == pytest.approx(strain, rel=1e-9)


def test_three_body_strains_eq3():
    coefficients = analytic.three_body_coefficients(1.0, 1.0)
    assert coefficients["p1"] == pytest.approx(2 / 3)
    assert coefficients["p3_printed"] == pytest.approx(5 / 9)
    assert coefficients["coupling"] == pytest.approx(1 / 3)
    assert analytic.mass_fractions(1.0, 1.0) == pytest.approx((1 / 3, 1 / 3, 1 / 3))
    balance = analytic.three_body_strains(2.0, 1000.0, C=1e8, offset=2.0)
    printed = analytic.three_body_strains(2.0, 1000.0, C=1e8, offset=2.0, printed=True)
    # Outer bodies at l from the centre of mass: ε = p4 (l0 + 2r̂)/(C - p4 l0), by hand.
    np.testing.assert_allclose(balance, 11 * 1004 / (1e8 - 11000), rtol=1e-12)
    np.testing.assert_allclose(printed, 1.35e-4, rtol=5e-3)  # NOTES.md's literal reading
    # Unequal masses and lengths: the model's equilibrium.
    system = paper_system(3).with_changes(masses=[2.0, 1.0, 0.5])
    model = steady_spin(system, spin_rate=3.0, unstretched_lengths=[700.0, 400.0])
    f1, f2 = system.f
    np.testing.assert_allclose(
        analytic.three_body_strains(3.0, [700.0, 400.0], C=1e8, f1=f1, f2=f2, offset=2.0),
        model.strains,
        rtol=1e-7,
    )


def test_taut_conditions_eq5_eq6_bound_the_model_equilibrium():
    # Below the eq. (6) stiffness the model has no taut equilibrium; above it, it has.
    least = analytic.taut_stiffness_two_body(20.0, 200.0)
    assert least == pytest.approx(200 / 2 * (21**2 + 2))
    steady_spin(paper_system(2, C=1.01 * least), spin_rate=20.0, unstretched_lengths=200.0)
    with pytest.raises(EquilibriumError):
        steady_spin(paper_system(2, C=0.99 * least), spin_rate=20.0, unstretched_lengths=200.0)
    least3 = analytic.taut_stiffness_three_body(20.0, 200.0, offset=0.0)
    steady_spin(
        paper_system(3, C=1.01 * least3, offset=0.0), spin_rate=20.0, unstretched_lengths=200.0
    )
    with pytest.raises(EquilibriumError):
        steady_spin(
            paper_system(3, C=0.5 * least3, offset=0.0), spin_rate=20.0, unstretched_lengths=200.0
        )


def test_spin_rate_after_deployment_eq9_eq10():
    # By hand (NOTES.md): eq. (10) 0.1² · 281 - 1 = 1.81; eq. (9) (2²)(3) - 1 = 11.
    assert analytic.spin_rate_after_two_body(280.0, 200.0, 2000.0) == pytest.approx(1.81)
    assert analytic.spin_rate_after_three_body(2.0, 1000.0, 500.0) == pytest.approx(11.0)
    # A vanishing third body reduces eq. (9) to eq. (10) for tether 1.
    assert analytic.spin_rate_after_three_body(
        5.0, [300.0, 300.0], [600.0, 600.0], f1=1.0, f2=1e12
    ) == pytest.approx(analytic.spin_rate_after_two_body(5.0, 300.0, 600.0), rel=1e-9)


def test_rotation_condition_eq11():
    assert analytic.rotates(2.0, 0.0) and not analytic.rotates(1.7, 0.0)
    assert analytic.rotates(0.1, math.pi / 2)


def test_elliptic_solution_eq12_against_the_ode():
    theta = np.linspace(0.0, 6.0, 61)
    beta, rate = analytic.elliptic_spin(theta, 2.0)
    ode = solve_ivp(
        lambda t, y: [y[1], -3 * math.sin(y[0]) * math.cos(y[0])],
        (0, 6.0),
        [0.0, 2.0],
        t_eval=theta,
        rtol=1e-12,
        atol=1e-12,
        method="DOP853",
    )
    np.testing.assert_allclose(beta, ode.y[0], atol=1e-9)
    np.testing.assert_allclose(rate, ode.y[1], atol=1e-9)
    assert beta[-1] > math.pi  # the rotating solution, not asin(sn) folded into ±π/2
    with pytest.raises(ValueError, match="needs"):
        analytic.elliptic_spin(theta, 1.5)


def test_periods_of_eq12():
    # NOTES.md: β0' = 2 turns in 0.6864 orbits; β' = 2.735 has a 0.2070-orbit tether period.
    assert analytic.rotation_period(2.0) / (2 * math.pi) == pytest.approx(0.6864, abs=5e-5)
    assert analytic.rotation_period(20.0) / (2 * math.pi) == pytest.approx(0.0501, abs=5e-5)
    assert analytic.tether_period(2.735) / (2 * math.pi) == pytest.approx(0.2070, abs=5e-5)
    assert analytic.spin_rate_from_tether_period(analytic.tether_period(2.735)) == pytest.approx(
        2.735, rel=1e-10
    )
    # The turn period is also the ODE's: β reaches 2π at 4K/β0'.
    turn = analytic.rotation_period(3.0)
    ode = solve_ivp(
        lambda t, y: [y[1], -1.5 * math.sin(2 * y[0])],
        (0, 2 * turn),
        [0.0, 3.0],
        events=lambda t, y: y[0] - 2 * math.pi,
        rtol=1e-12,
        atol=1e-12,
        method="DOP853",
    )
    assert ode.t_events[0][0] == pytest.approx(turn, rel=1e-9)


def test_deployment_limits_eq13_eq14():
    # NOTES.md: 272.2 for |cos β_f| = 1 and 99 for cos β_f = 0 (200 -> 2000).
    assert analytic.deployment_limit_two_body(200.0, 2000.0, 1.0) == pytest.approx(
        272.205, abs=1e-3
    )
    assert analytic.deployment_limit_two_body(200.0, 2000.0, 0.0) == pytest.approx(99.0)
    # At the limit, eq. (10) leaves exactly √3|cos β_f|.
    limit = analytic.deployment_limit_two_body(300.0, 700.0, 0.6)
    assert analytic.spin_rate_after_two_body(limit, 300.0, 700.0) == pytest.approx(
        math.sqrt(3) * 0.6
    )
    limit3 = analytic.deployment_limit_three_body([400.0, 300.0], [900.0, 800.0], 1.0)
    assert analytic.spin_rate_after_three_body(
        limit3, [400.0, 300.0], [900.0, 800.0]
    ) == pytest.approx(math.sqrt(3))


def test_strain_corrected_spin_rate_eq15_eq16():
    result = analytic.strain_corrected_spin_rate(280.0, 200.0, 2000.0, C=1e8, offset=2.0)
    start, final = result["start_separation"], result["final_separation"]
    # l1s is eq. (4) at β0' = 280 (strain 0.0875) ...
    assert start == pytest.approx(analytic.two_body_separation(280.0, 200.0, C=1e8, offset=2.0))
    # ... and l1f satisfies eq. (4) at the final spin with p4 ≈ (1 + β_f')², the
    # approximation eq. (16) is built on.
    load = (1 + result["spin_rate"]) ** 2
    assert final == pytest.approx(2e8 * 2004 / (2e8 - load * 2000), rel=1e-12)
    assert result["spin_rate"] == pytest.approx((start / final) ** 2 * 281 - 1, rel=1e-14)
    # Rigid tethers (C -> ∞, no offsets) give back eq. (10).
    rigid = analytic.strain_corrected_spin_rate(280.0, 200.0, 2000.0, C=1e16, offset=0.0)
    assert rigid["spin_rate"] == pytest.approx(1.81, rel=1e-6)
