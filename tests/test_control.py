"""Deployment laws and the control laws of eq. (17)."""

import math
from pathlib import Path

import numpy as np
import pytest

from tssopt.control import FixedOffsets, NoTension, OffsetControl, TensionControl
from tssopt.equilibrium import initial_state
from tssopt.examples import orbit_samples, paper_initial_state, paper_system
from tssopt.inputs import Inputs
from tssopt.laws import ConstantLength, SineLaw, TableLaw
from tssopt.model import build_model
from tssopt.problem import load_problem
from tssopt.simulate import IntegratorOptions, simulate

PROBLEMS = Path(__file__).parent.parent / "problems"


def test_sine_law_is_eq2():
    law = SineLaw(start_length=200.0, final_length=2000.0, duration=0.25, start=0.1)
    inputs = Inputs(lengths=(law,), offsets=FixedOffsets(attachments=np.zeros((1, 2, 3))))
    start = 2 * math.pi * 0.1
    for theta in (0.0, start, start + 0.3, start + 2 * math.pi * 0.25, 5.0):
        lengths, rates = inputs.commanded_lengths(theta)
        elapsed = theta - start
        if elapsed < 0:
            expected = (200.0, 0.0)
        elif elapsed < 2 * math.pi * 0.25:
            phase = elapsed / (4 * 0.25)
            expected = (200 + 1800 * math.sin(phase), 1800 / (4 * 0.25) * math.cos(phase))
        else:
            expected = (2000.0, 0.0)
        assert lengths[0] == pytest.approx(expected[0], rel=1e-14)
        assert rates[0] == pytest.approx(expected[1], rel=1e-14, abs=1e-9)


def test_table_law_interpolates_smoothly():
    theta = np.linspace(0.0, math.pi / 2, 60)
    table = TableLaw(theta=theta, length=200 + 1800 * np.sin(theta))
    inputs = Inputs(lengths=(table,), offsets=FixedOffsets(attachments=np.zeros((1, 2, 3))))
    for value in (0.1, 0.77, 1.5):
        lengths, rates = inputs.commanded_lengths(value)
        assert lengths[0] == pytest.approx(200 + 1800 * math.sin(value), rel=1e-6)
        assert rates[0] == pytest.approx(1800 * math.cos(value), rel=1e-3)
    # Held at its ends outside the table, at rest.
    assert inputs.commanded_lengths(3.0)[0][0] == pytest.approx(2000.0, rel=1e-12)
    assert inputs.commanded_lengths(3.0)[1][0] == 0.0


def controlled_inputs(system, gains, length=200.0):
    return Inputs(
        lengths=(ConstantLength(length=length),) * system.n_tethers,
        offsets=OffsetControl(**gains, radius=(2.0,) * system.n_tethers),
    )


def accelerations(system, inputs, x):
    model = build_model(system.n_bodies)
    u = inputs.evaluate(0.0, x)
    return np.asarray(model.accelerations(0.0, x, u, system.vector())).ravel(), model.layout


@pytest.mark.parametrize(("name", "gain"), [("alpha", "nu_alpha"), ("phi", "nu_phi")])
def test_offset_control_torques_restore_pitch_and_roll(name, gain):
    # Tilt satellite 2 (the far end of tether 1) and satellite 1 (the near end): with the
    # proportional gain on, the angular acceleration must point back towards zero.
    system = paper_system(2)
    x = initial_state(system, spin_rate=2.0, unstretched_lengths=200.0)
    free = Inputs(
        lengths=(ConstantLength(length=200.0),),
        offsets=FixedOffsets(attachments=system.attachment_array),
    )
    controlled = controlled_inputs(system, {gain: 1.0})
    layout = build_model(2).layout
    for satellite in (0, 1):
        tilted = x.copy()
        index = layout.alpha(satellite) if name == "alpha" else layout.phi(satellite)
        tilted[index] += 1e-3
        without, _ = accelerations(system, free, tilted)
        with_control, _ = accelerations(system, controlled, tilted)
        assert with_control[index] < without[index] - 1.0  # a restoring torque, not noise


def test_offset_control_keeps_the_offset_length():
    control = OffsetControl(mu_alpha=3.0, nu_alpha=30.0, mu_phi=2.0, nu_phi=40.0, radius=(2.0, 2.0))
    inputs = Inputs(lengths=(ConstantLength(length=200.0),) * 2, offsets=control)
    rng = np.random.default_rng(0)
    layout = build_model(3).layout
    for _ in range(5):
        x = rng.uniform(-0.5, 0.5, layout.n_states)
        u = inputs.evaluate(0.0, x)
        for j in range(2):
            for end in ("near", "far"):
                point = [u[layout.input_index(j, f"{axis}_{end}")] for axis in "abc"]
                assert np.linalg.norm(point) == pytest.approx(2.0, rel=1e-12)
                assert math.hypot(point[0], point[2]) <= 0.9 * 2.0 + 1e-12


def test_zero_gains_reproduce_the_uncontrolled_system():
    system = paper_system(2)
    law = SineLaw(start_length=200.0, final_length=600.0, duration=0.1)
    uncontrolled = Inputs(lengths=(law,), offsets=FixedOffsets(attachments=system.attachment_array))
    zero = Inputs(
        lengths=(law,),
        offsets=OffsetControl(radius=(2.0,)),
        tension=TensionControl(mu_l=0.0, nu_l=0.0, offset_lengths=(4.0,)),
    )
    # Exactly the same model input and accelerations at any state ...
    rng = np.random.default_rng(1)
    layout = build_model(2).layout
    for _ in range(10):
        x = rng.uniform(-1.0, 1.0, layout.n_states)
        x[layout.length(0)] = 300.0
        theta = rng.uniform(0.0, 1.0)
        np.testing.assert_array_equal(uncontrolled.evaluate(theta, x), zero.evaluate(theta, x))
    # ... so the same motion, to the integration error (the feedback law's Jacobian has
    # another sparsity pattern, hence another sequence of steps).
    x0 = paper_initial_state(system, spin_rate=20.0, lengths=200.0, inputs=uncontrolled)
    theta = orbit_samples(0.1, 500)
    options = IntegratorOptions(rtol=1e-10, atol=1e-12)
    a = simulate(system, x0, theta, inputs=uncontrolled, options=options)
    b = simulate(system, x0, theta, inputs=zero, options=options)
    np.testing.assert_array_equal(a.inputs[0], b.inputs[0])
    scale = np.maximum(np.max(np.abs(a.states), axis=0), 1e-3)
    assert np.max(np.abs(a.states - b.states) / scale) < 1e-7  # measured 2.6e-8


def test_tension_control_is_eq17():
    system = paper_system(2)
    inputs = Inputs(
        lengths=(SineLaw(start_length=200.0, final_length=400.0, duration=0.1),),
        offsets=FixedOffsets(attachments=system.attachment_array),
        tension=TensionControl(mu_l=3.0, nu_l=0.5, offset_lengths=(4.0,)),
    )
    layout = build_model(2).layout
    x = initial_state(system, spin_rate=2.0, unstretched_lengths=200.0)
    x[layout.length(0)] = 205.0
    x[layout.rate(layout.length(0))] = 100.0
    u = inputs.evaluate(0.0, x)
    l0, dl0 = u[layout.input_index(0, "l0")], u[layout.input_index(0, "dl0")]
    expected = -3.0 * (100.0 - dl0) - 0.5 * (205.0 - l0 - 4.0)
    assert u[layout.input_index(0, "Q_l")] == pytest.approx(expected, rel=1e-14)
    without = Inputs(lengths=inputs.lengths, offsets=inputs.offsets, tension=NoTension())
    assert without.evaluate(0.0, x)[layout.input_index(0, "Q_l")] == 0.0


def test_fig3_attitude_grows_without_control_and_stays_bounded_with_it():
    # The paper: without control "the system amplitudes become quite high during
    # deployment"; eq. (17) keeps them small. Measured over one orbit: max |χ| 23.8 deg
    # uncontrolled against 0.0097 deg controlled (0.0041 deg in the second half).
    problems = {}
    for name in ("fig3-uncontrolled", "fig3"):
        problem = load_problem(PROBLEMS / f"{name}.yaml")
        trajectory = simulate(
            problem.system,
            problem.initial_state(),
            problem.theta(),
            inputs=problem.inputs,
            options=problem.options,
        )
        assert trajectory.success, trajectory.message
        problems[name] = trajectory
    free, controlled = problems["fig3-uncontrolled"], problems["fig3"]
    peak = {k: np.degrees(np.max(np.abs(t.outputs["chi"]))) for k, t in problems.items()}
    assert peak["fig3-uncontrolled"] > 5.0
    assert peak["fig3"] < 0.05
    half = controlled.theta > math.pi
    for name, bound in (("phi_1", 1e-3), ("gamma_1", 1e-2), ("eta_1", 1e-3)):
        assert np.degrees(np.max(np.abs(controlled.state(name)[half]))) < bound
    roll_free = np.degrees(np.max(np.abs(free.state("phi_1"))))
    assert roll_free > 1.0
    assert np.min(controlled.outputs["strain"]) > 0  # taut throughout with tension control
