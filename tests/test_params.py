"""Physical <-> nondimensional parameters (Kumar & Yasaka 2005, Nomenclature and Table 1)."""

import math

import numpy as np
import pytest

from tssopt.params import (
    PhysicalParameters,
    ReferenceScales,
    SystemParameters,
    default_attachments,
    inertias_from_shape,
    mean_motion_from_altitude,
    shape_from_inertias,
    table1_physical,
)


def test_table1_gives_the_papers_C_and_offset():
    # Table 1: Ix1 = 500 kg m², m2 = 25 kg, Ω = 0.0011 rad/s, r = 9 m, EA = 1.4e4 N.
    system = table1_physical().to_nondimensional()
    reference_length = math.sqrt(500.0 / 25.0)  # 4.472 m ("4.5 m" in the paper)
    expected_C = 1.4e4 / (25.0 * reference_length * 0.0011**2)
    assert system.stiffness[0] == pytest.approx(expected_C, rel=1e-12)
    assert system.stiffness[0] == pytest.approx(1.03e8, rel=5e-3)  # the paper rounds to 1e8
    assert system.attachment_array[0, 0, 1] == pytest.approx(9.0 / reference_length, rel=1e-12)
    assert system.attachment_array[0, 0, 1] == pytest.approx(2.0, abs=0.015)  # "r̂ = 2"
    np.testing.assert_allclose(system.f, [1.0])
    np.testing.assert_allclose(system.g, [1.0])
    np.testing.assert_allclose(system.K1, [-0.5, -0.5], rtol=1e-12)
    np.testing.assert_allclose(system.K2, [0.3, 0.3], rtol=1e-12)


def test_inertias_from_shape_invert_the_definitions():
    # NOTES.md: K1 = -0.5, K2 = 0.3 give Iy ≈ 1.304 Ix and Iz ≈ 0.609 Ix.
    ix, iy, iz = inertias_from_shape(1.0, -0.5, 0.3)
    assert iy == pytest.approx(1.5 / 1.15, rel=1e-14)
    assert iz == pytest.approx(0.7 / 1.15, rel=1e-14)
    assert shape_from_inertias(ix, iy, iz) == pytest.approx((-0.5, 0.3), rel=1e-14)


@pytest.mark.parametrize(
    ("k1", "k2", "message"),
    [
        (1.5, 0.0, "K1 = 1.5"),
        (0.0, -1.2, "K2 = -1.2"),
        (1.0, 0.0, "K1 = 1.0"),
        (-1.0, -1.0, "Ix = 0"),
    ],
)
def test_impossible_inertia_shapes_are_named(k1, k2, message):
    with pytest.raises(ValueError, match=message):
        inertias_from_shape(1.0, k1, k2)


def test_ratios_build_masses_and_inertias_as_the_nomenclature_says():
    # f_i = m1/m_{i+1}, g_i = Ix1/Ix_{i+1}: f = (2, 4) means m1 = 2 m2 = 4 m3.
    system = SystemParameters.from_ratios(
        n_bodies=3, C=1e8, f=[2.0, 4.0], g=[0.5, 2.0], K1=[-0.5, 0.1, 0.2], K2=0.3, offset=1.0
    )
    np.testing.assert_allclose(system.masses, [2.0, 1.0, 0.5])
    np.testing.assert_allclose(system.inertia_array[:, 0], [1.0, 2.0, 0.5])
    np.testing.assert_allclose(system.f, [2.0, 4.0])
    np.testing.assert_allclose(system.g, [0.5, 2.0])
    np.testing.assert_allclose(system.K1, [-0.5, 0.1, 0.2], rtol=1e-12)
    np.testing.assert_allclose(system.K2, [0.3, 0.3, 0.3], rtol=1e-12)


def test_physical_round_trip_with_odd_scales():
    physical = PhysicalParameters(
        masses=[13.0, 7.0, 29.0],
        inertias=[[11.0, 9.0, 4.0], [3.0, 2.5, 1.0], [40.0, 30.0, 20.0]],
        EA=[2.0e3, 5.0e4],
        attachments=np.arange(12.0).reshape(2, 2, 3) * 0.1,
        mean_motion=1.3e-3,
        eccentricity=0.02,
    )
    system = physical.to_nondimensional()
    assert system.masses[1] == 1.0
    assert system.inertias[0][0] == pytest.approx(1.0)
    back = system.to_physical(physical.scales)
    np.testing.assert_allclose(back.masses, physical.masses, rtol=1e-14)
    np.testing.assert_allclose(back.inertias, physical.inertias, rtol=1e-14)
    np.testing.assert_allclose(back.EA, physical.EA, rtol=1e-14)
    np.testing.assert_allclose(back.attachments, physical.attachments, rtol=1e-14, atol=1e-15)
    assert back.mean_motion == physical.mean_motion
    assert back.eccentricity == physical.eccentricity


def test_reference_scales_units():
    scales = ReferenceScales(mass=25.0, length=math.sqrt(20.0), rate=0.0011)
    assert scales.inertia == pytest.approx(500.0)
    assert scales.force == pytest.approx(25.0 * math.sqrt(20.0) * 0.0011**2)
    assert scales.orbital_period == pytest.approx(2 * math.pi / 0.0011)


def test_mean_motion_from_altitude_matches_kepler():
    # 500 km circular: a = 6878.137 km, n = sqrt(mu/a^3) = 1.1068e-3 rad/s (period 94.6 min).
    rate = mean_motion_from_altitude(500e3)
    assert rate == pytest.approx(math.sqrt(3.986004418e14 / 6878137.0**3), rel=1e-14)
    assert 2 * math.pi / rate / 60 == pytest.approx(94.62, abs=0.01)


def test_default_attachments_face_the_neighbours():
    points = default_attachments(3, 2.0)
    np.testing.assert_array_equal(points[:, 0], [[0, 2, 0], [0, 2, 0]])
    np.testing.assert_array_equal(points[:, 1], [[0, -2, 0], [0, -2, 0]])
    system = SystemParameters.from_ratios(n_bodies=3, C=1e8, offset=2.0)
    np.testing.assert_allclose(system.offset_lengths, [4.0, 4.0])


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"masses": [1.0, -1.0]}, r"masses\[2\] = -1.0"),
        ({"stiffness": [0.0]}, r"stiffness\[1\] = 0.0"),
        ({"eccentricity": 1.0}, r"eccentricity = 1.0"),
        ({"inertias": [[1, 1, 3], [1, 1, 1]]}, r"inertias\[1\].*triangle"),
        ({"masses": [1.0]}, "at least 2"),
    ],
)
def test_bad_parameters_are_named(changes, message):
    base = SystemParameters.from_ratios(n_bodies=2, C=1e8)
    with pytest.raises(ValueError, match=message):
        base.with_changes(**changes)
