"""The bundled designs' numbers do not move by accident (``tests/golden_results.py``).

Every design is solved again with its file's settings and compared with the recorded run:
the IPOPT status, iterations and mesh of every round exactly, objectives, gains, duration
and the verification figures to 1e-9 relative. A refactoring must pass this unchanged; a
change of result is re-recorded (``python tests/golden_results.py NAME``) only when it is
explained and accepted in CHANGELOG.md.
"""

import json

import pytest
from golden_results import DESIGNS, GOLDEN, design_numbers

RECORDED = json.loads(GOLDEN.read_text())
RELATIVE = 1e-9


def _compare(actual, expected, where: str) -> list[str]:
    """Every difference between two nested records, named by its key path."""
    if isinstance(expected, dict):
        problems = (
            [f"{where}: keys {sorted(actual)} != {sorted(expected)}"]
            if set(actual) != set(expected)
            else []
        )
        for key in expected.keys() & actual.keys():
            problems += _compare(actual[key], expected[key], f"{where}.{key}")
        return problems
    if isinstance(expected, list):
        if len(actual) != len(expected):
            return [f"{where}: {len(actual)} entries != {len(expected)}"]
        problems = []
        for k, (a, e) in enumerate(zip(actual, expected, strict=True)):
            problems += _compare(a, e, f"{where}[{k}]")
        return problems
    if isinstance(expected, float) and not isinstance(actual, bool):
        if actual != pytest.approx(expected, rel=RELATIVE, abs=1e-300):
            return [f"{where}: {actual!r} != {expected!r}"]
        return []
    return [] if actual == expected else [f"{where}: {actual!r} != {expected!r}"]


def _check(name: str) -> None:
    problems = _compare(design_numbers(name), RECORDED[name], name)
    assert not problems, "\n".join(problems)


def test_every_design_is_recorded():
    assert set(RECORDED) == set(DESIGNS)


def test_coarse_fig5_numbers_are_unchanged():
    _check("retrieve_e005_coarse")


@pytest.mark.parametrize("name", ["deploy_profile", "deploy_min_time"])
def test_files_that_fly_deploys_gains_state_its_recorded_design(name):
    """deploy_profile.yaml and deploy_min_time.yaml copy deploy.yaml's designed gains
    (4 significant digits at least): a change of that design must be carried over."""
    from golden_results import PROBLEMS

    from tssopt.control import OFFSET_GAINS
    from tssopt.inputs import control_gains
    from tssopt.problem import load_problem

    designed = RECORDED["deploy"]["gains"]
    stated = control_gains(load_problem(PROBLEMS / f"{name}.yaml").inputs)
    for gain in (*OFFSET_GAINS, "mu_l", "nu_l"):
        assert float(f"{stated[gain]:.4g}") == float(f"{designed[gain]:.4g}"), gain


@pytest.mark.slow
@pytest.mark.parametrize("name", [name for name in DESIGNS if not name.endswith("_coarse")])
def test_bundled_design_numbers_are_unchanged(name):
    _check(name)
