"""Steady-spin equilibria of the model against the paper's eqs. (3)-(4) and a static balance."""

import math

import numpy as np
import pytest
import scipy.optimize

from tssopt.equilibrium import EquilibriumError, initial_state, steady_spin
from tssopt.examples import paper_system
from tssopt.model import build_model
from tssopt.params import SystemParameters


def eq4_strain(spin_rate, l0, offset, f, C, beta=0.0):
    """Kumar & Yasaka (2005) eq. (4), two bodies, with p4 = (1+β')² - 1 + 3cos²β."""
    p4 = (1 + spin_rate) ** 2 - 1 + 3 * math.cos(beta) ** 2
    return p4 * (l0 + 2 * offset) / (C * (1 + 1 / f) - p4 * l0)


def static_balance_strains(masses, lengths, offsets, C, load):
    """Independent N-body balance: a line under the outward specific load ``load`` x distance.

    Each satellite i at s_i along the line feels m_i·load·(s_i - s̄); the tension in tether j
    balances everything on its near side: T_j = load Σ_{i<=j} m_i (s̄ - s_i) = C_j ε_j, with
    l_j = l_j0 (1 + ε_j) + offset_j.
    """
    masses = np.asarray(masses, dtype=float)

    def residual(strains):
        separations = np.asarray(lengths) * (1 + strains) + offsets
        s = np.concatenate(([0.0], np.cumsum(separations)))
        centre = masses @ s / masses.sum()
        tensions = load * np.cumsum(masses * (centre - s))[:-1]
        return np.asarray(C) * strains - tensions

    return scipy.optimize.fsolve(residual, np.full(len(lengths), 1e-4), xtol=1e-14)


@pytest.mark.parametrize(
    ("spin_rate", "paper_value"),
    [(2.0, 1.12e-5), (20.0, 4.52e-4), (280.0, 0.0875)],  # Fig. 2 text and Fig. 3 text
)
def test_two_body_strain_matches_eq4(spin_rate, paper_value):
    system = paper_system(2)
    equilibrium = steady_spin(system, spin_rate=spin_rate, unstretched_lengths=200.0)
    expected = eq4_strain(spin_rate, 200.0, 2.0, 1.0, 1e8)
    assert equilibrium.strains[0] == pytest.approx(expected, rel=1e-6)
    assert equilibrium.strains[0] == pytest.approx(paper_value, rel=5e-3)
    # Centre distance l = l0 (1 + ε) + 2 r̂ (Fig. 2: Δl1 = l1 - 204).
    assert equilibrium.separations[0] == pytest.approx(200.0 * (1 + expected) + 4.0, rel=1e-12)
    assert equilibrium.tensions[0] == pytest.approx(1e8 * expected, rel=1e-6)


def test_strain_values_computed_by_hand():
    # Eq. (4) by hand: 11·204/(2e8 - 2200), 443·204/(2e8 - 88600), 78963·204/(2e8 - 15792600).
    # The paper prints 1.12e-5, 4.52e-4 and 0.0875; the second is 4.5206e-4 (4.520e-4 truncated).
    system = paper_system(2)
    strains = [
        steady_spin(system, spin_rate=rate, unstretched_lengths=200.0).strains[0]
        for rate in (2.0, 20.0, 280.0)
    ]
    np.testing.assert_allclose(strains, [1.1220123e-5, 4.5206037e-4, 8.7447366e-2], rtol=1e-6)


def test_off_vertical_equilibrium_uses_the_gravity_gradient_along_the_line():
    system = paper_system(2)
    beta = 1.0
    equilibrium = steady_spin(system, spin_rate=3.0, unstretched_lengths=300.0, beta=beta)
    expected = eq4_strain(3.0, 300.0, 2.0, 1.0, 1e8, beta=beta)
    assert equilibrium.strains[0] == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("theta", [0.0, math.pi / 2, math.pi])
def test_eccentric_orbit_equilibrium(theta):
    # In time: l̈ = l (θ̇ + β̇)² + (μ/R³) l (3cos²β - 1) - T/μ_r; with θ̇ = Ων and β̇ = Ων β',
    # l' = l'' = 0 gives T/μ_r = l [ν²(1+β')² + κ(3cos²β - 1)].
    e = 0.05
    system = paper_system(2, eccentricity=e)
    spin_rate, l0, offset = 2.0, 200.0, 2.0
    nu = (1 + e * math.cos(theta)) ** 2 / (1 - e**2) ** 1.5
    kappa = ((1 + e * math.cos(theta)) / (1 - e**2)) ** 3
    load = nu**2 * (1 + spin_rate) ** 2 + 2 * kappa
    expected = load * (l0 + 2 * offset) / (2e8 - load * l0)
    equilibrium = steady_spin(system, spin_rate=spin_rate, unstretched_lengths=l0, theta=theta)
    assert equilibrium.strains[0] == pytest.approx(expected, rel=1e-6)


def test_three_equal_bodies_against_the_static_balance_and_eq3():
    # l0 = 1000, β' = 2 (Fig. 4's start). The model's equilibrium is the static balance
    # (outer bodies at distance l from the centre of mass): ε = p4 (l0 + 2r̂)/(C - p4 l0).
    system = paper_system(3)
    equilibrium = steady_spin(system, spin_rate=2.0, unstretched_lengths=1000.0)
    p4, l0, d, C = 11.0, 1000.0, 1004.0, 1e8
    balance = p4 * d / (C - p4 * l0)
    np.testing.assert_allclose(equilibrium.strains, [balance, balance], rtol=1e-6)
    assert balance == pytest.approx(1.1045e-4, rel=1e-4)

    # Eq. (3) as printed (OCR'd) uses p3 = f1(f1/f2)(3+f1+f1/f2)/(1+f1+f1/f2)^2 = 5/9 and
    # lacks a p4 l_k0 factor: it gives 1.35e-4, 22% above the balance. With the coupling
    # coefficient of eqs. (7)-(8), m μ1 μ3 = 1/3, and the missing factor restored (Cramer's
    # rule on the two balance equations) it is the model's value. See docs/model.md.
    p1 = p2 = 2.0 / 3.0
    p3_printed = 5.0 / 9.0
    printed = (
        p4
        * (
            (d + p3_printed / p1 * d) * C / p2
            - p4 * l0 * (d + p3_printed / p1 * d)
            + p3_printed / p1 * (d + p3_printed / p2 * d)
        )
        / ((C / p1 - p4 * l0) * (C / p2 - p4 * l0) - p3_printed**2 / (p1 * p2) * d * d * p4**2)
    )
    assert printed == pytest.approx(1.35e-4, rel=5e-3)
    p3 = 1.0 / 3.0
    corrected = (
        p4
        * ((d + p3 / p1 * d) * (C / p2 - p4 * l0) + p3 / p1 * p4 * l0 * (d + p3 / p2 * d))
        / ((C / p1 - p4 * l0) * (C / p2 - p4 * l0) - p3**2 / (p1 * p2) * l0 * l0 * p4**2)
    )
    np.testing.assert_allclose(equilibrium.strains, [corrected, corrected], rtol=1e-6)


@pytest.mark.parametrize("n_bodies", [3, 4, 6])
def test_unequal_n_body_line_against_the_static_balance(n_bodies):
    rng = np.random.default_rng(n_bodies)
    f = rng.uniform(0.5, 2.0, n_bodies - 1)
    system = SystemParameters.from_ratios(
        n_bodies=n_bodies, C=rng.uniform(5e7, 2e8, n_bodies - 1), f=f, g=1.0, offset=1.5
    )
    lengths = rng.uniform(100.0, 800.0, n_bodies - 1)
    spin_rate = 4.0
    equilibrium = steady_spin(system, spin_rate=spin_rate, unstretched_lengths=lengths)
    load = (1 + spin_rate) ** 2 - 1 + 3.0
    expected = static_balance_strains(
        system.masses, lengths, system.offset_lengths, system.stiffness, load
    )
    np.testing.assert_allclose(equilibrium.strains, expected, rtol=1e-6)
    # The state it returns really is an equilibrium of the separations: l'' = 0.
    model = build_model(n_bodies)
    from tssopt.examples import constant_inputs

    u = constant_inputs(system, lengths).evaluate(0.0, equilibrium.state)
    ddq = np.asarray(model.accelerations(0.0, equilibrium.state, u, system.vector())).ravel()
    length_accelerations = ddq[[model.layout.length(j) for j in range(n_bodies - 1)]]
    assert np.max(np.abs(length_accelerations)) < 1e-9 * np.max(equilibrium.tensions)


def test_no_taut_equilibrium_is_reported_with_the_tether():
    # C (1 + 1/f) = 2000 < p4 l0 = 443 x 200: eq. (6) fails, the tether cannot hold the line.
    system = paper_system(2, C=1e3)
    with pytest.raises(EquilibriumError, match="tether 1 cannot be taut"):
        steady_spin(system, spin_rate=20.0, unstretched_lengths=200.0)


def test_initial_state_is_the_papers():
    system = paper_system(3)
    x0 = initial_state(system, spin_rate=2.0, unstretched_lengths=1000.0, separation_rates=[5, 6])
    layout = build_model(3).layout
    values = dict(zip(layout.state_names, x0, strict=True))
    for i in (1, 2, 3):
        assert values[f"alpha_{i}"] == values[f"phi_{i}"] == values[f"gamma_{i}"] == 0.0
        assert values[f"dalpha_{i}"] == pytest.approx(2.001)  # β0' + χ'
        assert values[f"dphi_{i}"] == values[f"dgamma_{i}"] == 0.001
    for j in (1, 2):
        assert values[f"beta_{j}"] == values[f"eta_{j}"] == 0.0
        assert values[f"dbeta_{j}"] == 2.0
        assert values[f"deta_{j}"] == 0.001
    assert (values["dl_1"], values["dl_2"]) == (5.0, 6.0)
