"""Length laws used for optimal profiles: the quintic step and the exact piecewise cubic."""

import casadi as ca
import numpy as np
import pytest

from tssopt.laws import PiecewiseCubicLaw, SmoothStepLaw

TWO_PI = 2 * np.pi


def _casadi_law(law):
    theta = ca.SX.sym("theta")
    params = ca.SX.sym("p", law.parameter_values().size)
    length, rate = law.expression(theta, params)
    function = ca.Function("law", [theta, params], [length, rate])
    return lambda t: [float(v) for v in function(t, law.parameter_values())]


@pytest.mark.parametrize(("rate", "acceleration"), [(0.0, 0.0), (1145.9, 0.0), (300.0, -2000.0)])
def test_smooth_step_meets_its_end_conditions(rate, acceleration):
    law = SmoothStepLaw(
        start_length=200.0,
        final_length=2000.0,
        duration=0.25,
        start=0.1,
        initial_rate=rate,
        initial_acceleration=acceleration,
    )
    start, end = TWO_PI * 0.1, TWO_PI * 0.35
    length, first, second, _ = law.derivatives(np.array([start, end]))
    np.testing.assert_allclose(length, [200.0, 2000.0], rtol=1e-13)
    np.testing.assert_allclose(first, [rate, 0.0], atol=1e-9)
    np.testing.assert_allclose(second, [acceleration, 0.0], atol=1e-7)
    # Held outside the window.
    held_length, held_rate = law.derivatives(np.array([0.0, 3.0 * TWO_PI]))[:2]
    np.testing.assert_allclose(held_length, [200.0, 2000.0], rtol=1e-13)
    np.testing.assert_array_equal(held_rate, [0.0, 0.0])


def test_smooth_step_from_rest_is_the_minimum_jerk_polynomial():
    law = SmoothStepLaw(start_length=100.0, final_length=50.0, duration=0.5)
    s = np.linspace(0, 1, 11)
    length = law.derivatives(s * TWO_PI * 0.5)[0]
    np.testing.assert_allclose(length, 100 - 50 * (10 * s**3 - 15 * s**4 + 6 * s**5), rtol=1e-14)


def test_smooth_step_derivatives_are_consistent():
    law = SmoothStepLaw(start_length=200.0, final_length=2000.0, duration=0.25, initial_rate=900.0)
    theta = np.linspace(0.05, 1.5, 40)
    h = 1e-5
    values = law.derivatives(theta)
    for order in range(3):
        plus = law.derivatives(theta + h)[order]
        minus = law.derivatives(theta - h)[order]
        scale = np.max(np.abs(values[order + 1]))
        np.testing.assert_allclose((plus - minus) / (2 * h), values[order + 1], atol=1e-6 * scale)
    evaluate = _casadi_law(law)
    for t in (-0.1, 0.0, 0.3, 1.0, 1.57, 2.0):
        length, rate = law.derivatives(np.array(t))[:2]
        np.testing.assert_allclose(evaluate(t), [length, rate], rtol=1e-13, atol=1e-10)


def _cubic_law(seed=0):
    rng = np.random.default_rng(seed)
    mesh = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.2, 12)])
    jerk = rng.normal(0, 50, 12)
    length, rate, acceleration = [200.0], [10.0], [-3.0]
    for k, width in enumerate(np.diff(mesh)):
        a, b, c, d = length[-1], rate[-1], acceleration[-1], jerk[k]
        length.append(a + width * (b + width * (c / 2 + width * d / 6)))
        rate.append(b + width * (c + width * d / 2))
        acceleration.append(c + width * d)
    return PiecewiseCubicLaw(
        mesh=mesh, length=length, rate=rate, acceleration=acceleration, jerk=jerk
    )


def test_piecewise_cubic_replays_the_collocation_profile_exactly():
    law = _cubic_law()
    evaluate = _casadi_law(law)
    # At the mesh points and inside every interval, the CasADi lookup equals the
    # closed-form cubic of that interval.
    theta = np.sort(np.r_[law.mesh, 0.5 * (law.mesh[1:] + law.mesh[:-1])])
    for t in theta:
        length, rate, _ = law.evaluate(t)
        np.testing.assert_allclose(evaluate(t), [length, rate], rtol=1e-12, atol=1e-12)
    # Continuous to C² across the mesh points: the left limit of each interval is the
    # next interval's start value.
    ends = law.mesh[1:-1]
    left = law.evaluate(ends - 1e-9)
    right = law.evaluate(ends + 1e-9)
    for order, scale in enumerate((1e-6, 1e-6, 1e-6)):
        np.testing.assert_allclose(left[order], right[order], atol=scale * 100)
    # Held outside.
    assert evaluate(law.mesh[0] - 1.0) == [200.0, 0.0]
    assert evaluate(law.mesh[-1] + 1.0)[1] == 0.0


def test_piecewise_cubic_rejects_inconsistent_arrays():
    with pytest.raises(ValueError, match="jerk: expected 2 values"):
        PiecewiseCubicLaw(
            mesh=[0, 1, 2], length=[1, 1, 1], rate=[0, 0, 0], acceleration=[0, 0, 0], jerk=[0]
        )
    with pytest.raises(ValueError, match="strictly increasing"):
        PiecewiseCubicLaw(mesh=[0, 0], length=[1, 1], rate=[0, 0], acceleration=[0, 0], jerk=[0])


def test_cubic_pieces_equal_the_piecewise_law_inside_their_intervals():
    law = _cubic_law(seed=3)
    for k, piece in enumerate(law.pieces()):
        evaluate = _casadi_law(piece)
        for t in np.linspace(law.mesh[k], law.mesh[k + 1], 5)[:-1]:
            length, rate, _ = law.evaluate(t)
            np.testing.assert_allclose(evaluate(t), [length, rate], rtol=1e-12, atol=1e-12)
