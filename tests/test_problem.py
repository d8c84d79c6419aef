"""Problem files: the keys of the issue work as written; every class of bad input is named."""

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from tssopt.control import OffsetControl, TensionControl
from tssopt.laws import SineLaw, TableLaw
from tssopt.model import build_model
from tssopt.problem import (
    ProblemError,
    apply_override,
    load_problem,
    parse_problem,
    parse_yaml,
)

PROBLEMS = Path(__file__).parent.parent / "problems"

ISSUE_EXAMPLE = """
name: fig3-deploy                # Kumar & Yasaka (2005) Fig. 3
system:                          # nondimensional, the paper's notation
  bodies: 2
  C: 1.0e8                       # EA / (m2 Lref Ω²)
  f: [1.0]                       # m1 / m_{i+1}, i = 1..bodies-1
  g: [1.0]                       # Ix1 / Ix_{i+1}
  K1: -0.5                       # (Ix − Iy)/Iz  (scalar: every satellite)
  K2: 0.3                        # (Ix − Iz)/Iy
  offset: 2.0                    # r̂
orbit: {e: 0.0}
initial:
  spin_rate: 280.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
  separation_rate: law
tethers:
  - {law: sine, from: 200, to: 2000, orbits: 0.25, start: 0.0}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.001, nu_phi: 1.0}
  tension: {mu_l: 0.0, nu_l: 0.0}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
"""


def example():
    return yaml.safe_load(ISSUE_EXAMPLE)


def problems_of(data):
    with pytest.raises(ProblemError) as caught:
        parse_problem(data)
    return caught.value.problems


def test_the_issue_example_parses_as_written():
    problem = parse_problem(example())
    assert problem.name == "fig3-deploy"
    assert problem.system.n_bodies == 2
    assert problem.system.stiffness == (1e8,)
    np.testing.assert_allclose(problem.system.K1, [-0.5, -0.5])
    law = problem.inputs.lengths[0]
    assert isinstance(law, SineLaw)
    assert (law.start_length, law.final_length, law.duration) == (200.0, 2000.0, 0.25)
    assert isinstance(problem.inputs.offsets, OffsetControl)
    assert problem.inputs.offsets.gains == {
        "mu_alpha": 0.1,
        "nu_alpha": 1.0,
        "mu_phi": 0.001,
        "nu_phi": 1.0,
    }
    assert problem.theta().size == 2001
    assert problem.theta()[-1] == pytest.approx(2 * math.pi)
    x0 = problem.initial_state()
    layout = build_model(2).layout
    assert x0[layout.state_index("dl_1")] == pytest.approx((2000 - 200) / (4 * 0.25))


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_bundled_problem_loads(path):
    from tssopt.models import build

    problem = load_problem(path)
    assert problem.system.n_bodies >= 2
    # The chain model's 2 (6n - 3) states, or the node model's own.
    assert problem.initial_state().shape == (build(problem.system).n_states,)
    if problem.system.model_formulation == "chain":
        assert build(problem.system).n_states == 2 * (6 * problem.system.n_bodies - 3)


def test_scalars_broadcast_and_one_tether_entry_applies_to_all():
    data = example()
    data["system"].update(bodies=4, f=1.0, g=1.0, offset=1.5)
    problem = parse_problem(data)
    assert len(problem.inputs.lengths) == 3
    np.testing.assert_allclose(problem.system.offset_lengths, [3.0, 3.0, 3.0])


def test_physical_form_converts_through_the_parameter_layer():
    problem = load_problem(PROBLEMS / "fig3-physical.yaml")
    reference_length = math.sqrt(500.0 / 25.0)
    assert problem.system.stiffness[0] == pytest.approx(1.4e4 / (25 * reference_length * 0.0011**2))
    law = problem.inputs.lengths[0]
    assert law.start_length == pytest.approx(900.0 / reference_length)
    assert problem.scales.length == pytest.approx(reference_length)
    assert not problem.scales_assumed


def test_overrides_set_values_by_key_path():
    data = example()
    apply_override(data, "simulate.orbits=0.05")
    apply_override(data, "tethers[0].to=1500")
    apply_override(data, "tethers.0.orbits=0.2")
    apply_override(data, "control.tension.mu_l=2")
    problem = parse_problem(data)
    assert problem.orbits == 0.05
    assert problem.inputs.lengths[0].final_length == 1500.0
    assert problem.inputs.lengths[0].duration == 0.2
    assert isinstance(problem.inputs.tension, TensionControl)


def test_numbers_with_an_exponent_are_numbers(tmp_path):
    # YAML 1.1 (PyYAML) reads 1e-6 and 1.0e8 as strings; what a user means is a number.
    assert parse_yaml("[1e-6, 1.0e8, -2E3, 1.5e+2, .5e1, 7, 1e, e5, x1e3]") == [
        1e-6,
        1e8,
        -2000.0,
        150.0,
        5.0,
        7,
        "1e",
        "e5",
        "x1e3",
    ]
    data = yaml.safe_load((PROBLEMS / "retrieve_e005.yaml").read_text())
    data["optimize"]["solver"] = {"tol": "1e-7"}  # as PyYAML would have read tol: 1e-7
    text = yaml.safe_dump(data).replace("'1e-7'", "1e-7")
    (tmp_path / "p.yaml").write_text(text)
    assert "tol: 1e-7" in text
    problem = load_problem(tmp_path / "p.yaml", ["optimize.solver.acceptable_tol=1e-5"])
    assert problem.optimize.ipopt == {"tol": 1e-7, "acceptable_tol": 1e-5}


@pytest.mark.parametrize(
    ("assignment", "message"),
    [("simulate.orbits", "expected key.path=value"), ("tethers[3].to=1", r"tethers\[3\]")],
)
def test_bad_overrides_are_named(assignment, message):
    with pytest.raises(ValueError, match=message):
        apply_override(example(), assignment)


def test_table_law_from_a_csv_file(tmp_path):
    orbits = np.linspace(0.0, 0.25, 50)
    lengths = 200 + 1800 * np.sin(2 * np.pi * orbits / 1.0)
    (tmp_path / "profile.csv").write_text(
        "orbits,l0_1\n"
        + "".join(f"{float(o)!r},{float(v)!r}\n" for o, v in zip(orbits, lengths, strict=True))
    )
    data = example()
    data["tethers"] = [{"law": "table", "file": "profile.csv"}]
    problem = parse_problem(data, base=tmp_path)
    law = problem.inputs.lengths[0]
    assert isinstance(law, TableLaw)
    np.testing.assert_allclose(law.theta, 2 * np.pi * orbits)


# --- bad input: one class per test, each message names the key -------------------------
def mutate(change):
    data = example()
    change(data)
    return data


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        # unknown keys
        (lambda d: d["system"].update(mass_ratio=2), "system.mass_ratio: unknown key"),
        (lambda d: d.update(simulat={"orbits": 1}), "simulat: unknown key"),
        (lambda d: d["tethers"][0].update(speed=3), r"tethers\[0\].speed: unknown key"),
        # wrong types
        (lambda d: d["system"].update(C="stiff"), "system.C: expected a number"),
        (lambda d: d["system"].update(bodies="two"), "system.bodies: .*valid integer"),
        (lambda d: d["simulate"].update(orbits=True), "simulate.orbits: expected a number"),
        (lambda d: d["tethers"][0].update(law="spiral"), r"tethers\[0\].law: 'spiral'"),
        # missing required keys
        (lambda d: d.pop("name"), "name: required key is missing"),
        (lambda d: d["initial"].pop("spin_rate"), "initial.spin_rate: required key"),
        (lambda d: d["system"].pop("C"), "system.C: required key is missing"),
        (lambda d: d["tethers"][0].pop("to"), r"tethers\[0\].to: required key"),
        # non-physical values
        (lambda d: d["tethers"][0].update(to=0), r"tethers\[0\].to: .*greater than 0"),
        (lambda d: d["tethers"][0].update({"from": -5}), r"tethers\[0\].from: .*greater than 0"),
        (lambda d: d["system"].update(C=0), "system.C: 0.0 must be > 0"),
        (lambda d: d["system"].update(C=-1e8), r"system.C: -100000000.0 must be > 0"),
        (lambda d: d["system"].update(f=[-2.0]), r"system.f: -2.0 must be > 0"),
        (lambda d: d["orbit"].update(e=1.0), "orbit.e: .*less than 1"),
        (lambda d: d["orbit"].update(e=-0.1), "orbit.e: .*greater than or equal to 0"),
        (lambda d: d["system"].update(K1=1.5), "system.K1: satellite 1: K1 = 1.5"),
        (lambda d: d["system"].update(K1=-1.0, K2=-1.0), "system.K1, system.K2: satellite 1"),
        (lambda d: d["system"].update(K2=[0.3, 1.0]), "system.K2: satellite 2: K2 = 1.0"),
        (lambda d: d["tethers"][0].update(to=200), r"tethers\[0\].to: 200.0 equals from"),
        (lambda d: d["system"].update(f=[1.0, 2.0]), "system.f: expected 1 or 1 values"),
        (lambda d: d["simulate"].update(rtol=2), "simulate.rtol: .*less than 1"),
        (lambda d: d["control"]["offset"].update(nu_alpha=-1), "control.offset.nu_alpha"),
        (lambda d: d.update(tethers=[d["tethers"][0]] * 3), "tethers: 3 entries for 1 tethers"),
        (lambda d: d["system"].update(offset=0.0), "control.offset: offset control"),
    ],
)
def test_bad_input_names_the_key(change, expected):
    problems = problems_of(mutate(change))
    assert any(re.search(expected, line) for line in problems), problems


def test_every_problem_is_reported_at_once():
    def several(d):
        d["system"]["C"] = -1
        d["orbit"]["e"] = 2
        d["tethers"][0]["to"] = 200

    problems = problems_of(mutate(several))
    assert any(line.startswith("system.C") for line in problems)
    assert any(line.startswith("orbit.e") for line in problems)


def test_physical_and_nondimensional_keys_exclude_each_other():
    data = yaml.safe_load((PROBLEMS / "fig3-physical.yaml").read_text())
    data["system"]["C"] = 1e8
    assert any("system.C: not allowed together" in line for line in problems_of(data))


def test_a_stated_damping_requirement_replaces_the_derivative_gain_floors():
    """The default floors of μα and μφ (0.05, 0.01) stand for a damping requirement; a
    file that states min_damping gets floors of 0 (the requirement sets them), the
    proportional gains keep theirs, and bounds the file states win either way."""
    plain = load_problem(PROBLEMS / "retrieve3.yaml", ["optimize.constraints.min_damping=0"])
    assert plain.optimize.gain_bounds["mu_alpha"] == (0.05, 2.0)
    assert plain.optimize.gain_bounds["mu_phi"] == (0.01, 0.5)
    damped = load_problem(PROBLEMS / "retrieve3.yaml")
    assert damped.optimize.min_damping == 0.1
    assert damped.optimize.gain_bounds["mu_alpha"] == (0.0, 2.0)
    assert damped.optimize.gain_bounds["mu_phi"] == (0.0, 0.5)
    for name in ("nu_alpha", "nu_phi", "mu_l", "nu_l"):
        assert damped.optimize.gain_bounds[name] == plain.optimize.gain_bounds[name]
    stated = load_problem(PROBLEMS / "deploy.yaml")  # optimize.gains: mu's from 0.0003
    assert stated.optimize.gain_bounds["mu_alpha"] == (0.0003, 2.0)


# --- tethers with mass --------------------------------------------------------------------
@pytest.mark.parametrize(
    ("assignments", "expected"),
    [
        (["system.tether_density=-1"], "system.tether_density: -1.0 must be >= 0"),
        (["system.tether_density=1e-5", "model.elements=0"], "model.elements: 0: a tether"),
        (["system.tether_density=1e-5", "model.elements=2.5"], "model.elements: 2.5: expected"),
        (["system.reel=middle"], "system.reel[0]: Input should be 'first' or 'second'"),
        (["model.tether=beads"], "model.tether: 'beads' models a tether's mass"),
        (["system.tether_density=1e-5", "system.tether_length=500"], "system.tether_length:"),
        (["system.tether_density=1e-5", "model.formulation=chain"], "model.formulation:"),
        (["model.elements=4"], "model.elements: a massless tether is one element"),
        (["system.tether_density=[1e-5, 2e-5]"], "system.tether_density: expected 1 or 1"),
    ],
)
def test_bad_tether_keys_are_named(assignments, expected):
    with pytest.raises(ProblemError) as error:
        load_problem(PROBLEMS / "retrieve_e005.yaml", assignments)
    assert any(expected in line for line in error.value.problems), error.value.problems


def test_a_density_makes_the_tether_a_chain_of_beads_with_its_defaults():
    from tssopt.tether_spec import DEFAULT_DAMPING_S, DEFAULT_ELEMENTS

    problem = load_problem(PROBLEMS / "retrieve_e005.yaml", ["system.tether_density=2.3e-5"])
    system = problem.system
    assert system.model_formulation == "nodes" and system.massive
    assert system.elements == (DEFAULT_ELEMENTS,)
    assert system.tether_length == (1000.0,)  # the largest length of the sine law
    assert system.tether_damping[0] == pytest.approx(DEFAULT_DAMPING_S * 0.0011)
    assert system.reel == ("first",)
    assert problem.massive_system is system
    echo = problem.echo()
    assert echo["model"]["tether"] == "beads"
    assert echo["physical"]["tether_mass_kg"][0] == pytest.approx(2.3e-5 * 1000.0 * 25.0)


def test_a_massless_model_keeps_the_stated_density_for_its_verification():
    problem = load_problem(
        PROBLEMS / "retrieve_e005.yaml", ["system.tether_density=2.3e-5", "model.tether=massless"]
    )
    assert problem.system.model_formulation == "chain" and not problem.system.massive
    assert problem.massive_system.massive and problem.massive_system.tether_density == (2.3e-5,)


def test_a_material_gives_EA_and_the_density_and_they_are_echoed():
    problem = load_problem(PROBLEMS / "fig3-nylon.yaml")
    scales = problem.scales
    area = math.pi * 2.4378e-3**2 / 4
    assert problem.system.stiffness[0] * scales.force == pytest.approx(3.0e9 * area)
    assert problem.system.tether_density[0] * scales.mass / scales.length == pytest.approx(
        1140.0 * area
    )
    echo = problem.echo()["material"]
    assert echo["EA_N"] == pytest.approx(1.4e4, rel=1e-3)
    assert echo["tether_density_kg_m"] == pytest.approx(5.32e-3, rel=1e-3)
    data = yaml.safe_load((PROBLEMS / "fig3-nylon.yaml").read_text())
    data["system"]["physical"]["EA"] = 1.4e4
    with pytest.raises(ProblemError, match=r"system\.physical\.EA: not allowed together"):
        parse_problem(data)


def test_the_echo_gives_the_offset_law_as_flown():
    """The gains, the saturation and the lag (T Ω; seconds only with the user's scales)."""
    problem = load_problem(PROBLEMS / "retrieve_e005.yaml")  # states its scales, a 1 s lag
    offset = problem.echo()["control"]["offset"]
    assert offset["saturation"] == 0.9
    assert offset["time_constant_s"] == pytest.approx(1.0)
    assert offset["time_constant"] == pytest.approx(0.0011)
    assert offset["nu_alpha"] == problem.inputs.offsets.nu_alpha
    nondimensional = load_problem(PROBLEMS / "fig3.yaml", ["control.offset.time_constant=0.002"])
    offset = nondimensional.echo()["control"]["offset"]
    assert offset["time_constant"] == pytest.approx(0.002) and "time_constant_s" not in offset
    fixed = load_problem(PROBLEMS / "fig2a.yaml").echo()["control"]["offset"]
    assert fixed is None


def test_a_metric_table_law_refuses_a_profiles_nondimensional_column(tmp_path):
    """profile.csv carries l0_j in L_ref and l0_j_m in metres: an SI file must read metres."""
    rows = [(k / 20, 200 + 90 * k) for k in range(6)]
    (tmp_path / "profile.csv").write_text(
        "orbits,l0_1,l0_1_m\n" + "".join(f"{o},{v},{v * 20**0.5}\n" for o, v in rows)
    )
    data = yaml.safe_load((PROBLEMS / "fig3-physical.yaml").read_text())
    data["tethers"] = [{"law": "table", "file": str(tmp_path / "profile.csv")}]
    lines = problems_of(data)
    assert any("l0_1_m" in line and "tethers[0].column" in line for line in lines), lines
    data["tethers"] = [{"law": "table", "file": str(tmp_path / "profile.csv"), "column": "l0_1_m"}]
    law = parse_problem(data).inputs.lengths[0]
    assert law.length[0] == pytest.approx(200.0)  # metres back to L_ref
