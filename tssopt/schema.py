"""The YAML schema of problem files (pydantic), and how its errors are told.

Types and ranges of every key live here; cross-key checks and the translation into
validated objects are :mod:`tssopt.problem`'s (the system, laws and simulation) and
:mod:`tssopt.ocp_settings`'s (the ``optimize:`` section). Every mistake becomes one
line of :class:`ProblemError` naming its key path, the value and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError

from tssopt.model import MAX_BODIES

__all__ = [
    "LAWS",
    "OptimizeSpec",
    "ProblemError",
    "ProblemSpec",
    "TaggedUnion",
    "format_path",
    "pydantic_problems",
]


class ProblemError(ValueError):
    """A problem file is wrong; ``problems`` holds one message per mistake."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


# --- numbers ---------------------------------------------------------------------------
def _number(value: Any) -> float:
    # PyYAML reads 1e8 (no dot) as a string: accept numeric strings, refuse booleans.
    if isinstance(value, bool):
        raise ValueError("expected a number, not a boolean")
    if isinstance(value, int | float):
        number = float(value)
    elif isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            raise ValueError("expected a number") from None
    else:
        raise ValueError("expected a number")
    if not math.isfinite(number):
        raise ValueError("expected a finite number")
    return number


def _number_or_list(value: Any) -> tuple[float, ...]:
    if isinstance(value, list | tuple):
        if not value:
            raise ValueError("expected a number or a non-empty list of numbers")
        return tuple(_number(v) for v in value)
    return (_number(value),)


def _inertia_triples(value: Any) -> tuple[tuple[float, ...], ...]:
    if not isinstance(value, list | tuple) or not value:
        raise ValueError("expected [Ix, Iy, Iz] or one such list per satellite")
    if all(not isinstance(v, list | tuple) for v in value):
        value = [value]
    triples = []
    for triple in value:
        numbers = _number_or_list(triple)
        if len(numbers) != 3:
            raise ValueError(f"expected [Ix, Iy, Iz], got {list(numbers)}")
        triples.append(numbers)
    return tuple(triples)


def _positive_numbers(value: Any) -> tuple[float, ...]:
    numbers = _number_or_list(value)
    for number in numbers:
        if not number > 0:
            raise ValueError(f"{number!r} must be > 0")
    return numbers


def _non_negative_numbers(value: Any) -> tuple[float, ...]:
    numbers = _number_or_list(value)
    for number in numbers:
        if not number >= 0:
            raise ValueError(f"{number!r} must be >= 0")
    return numbers


Number = Annotated[float, BeforeValidator(_number)]
Numbers = Annotated[tuple[float, ...], BeforeValidator(_number_or_list)]
PositiveNumbers = Annotated[tuple[float, ...], BeforeValidator(_positive_numbers)]
NonNegativeNumbers = Annotated[tuple[float, ...], BeforeValidator(_non_negative_numbers)]
Inertias = Annotated[tuple[tuple[float, ...], ...], BeforeValidator(_inertia_triples)]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ScalesSpec(_Spec):
    """Reference scales for the physical echo of a nondimensional problem."""

    mass: Number = Field(gt=0, description="m2 [kg]")
    length: Number = Field(gt=0, description="L_ref [m]")
    rate: Number = Field(gt=0, description="mean motion Ω [rad/s]")


class MaterialSpec(_Spec):
    """A tether of one fibre: EA = E A and λ = ρ A with A = π d²/4 (echoed in summaries)."""

    E: Number = Field(gt=0, description="Young's modulus [Pa]")
    density: Number = Field(gt=0, description="ρ [kg/m³]")
    diameter: Number = Field(gt=0, description="d [m] of a solid round line")


class PhysicalSpec(_Spec):
    """The system in SI units; tether lengths under ``tethers`` are then in metres."""

    mass: PositiveNumbers = Field(description="kg, one per satellite (or one for all)")
    inertia: Inertias = Field(description="[Ix, Iy, Iz] kg m², per satellite or one for all")
    offset: NonNegativeNumbers = Field(description="radial attachment offset r [m], per tether")
    EA: PositiveNumbers | None = Field(
        default=None, description="tether axial rigidity [N], per tether or one"
    )
    mean_motion: Number = Field(gt=0, description="Ω [rad/s]")
    tether_density: NonNegativeNumbers | None = Field(
        default=None, description="tether mass per length [kg/m], per tether or one"
    )
    material: MaterialSpec | None = None
    tether_length: PositiveNumbers | None = Field(
        default=None, description="whole tether, deployed and on the reel [m]"
    )
    tether_damping_s: NonNegativeNumbers | None = Field(
        default=None, description="the material's Kelvin-Voigt damping time [s]"
    )


ReelEnd = Literal["first", "second"]


def _reel_ends(value: Any) -> tuple[str, ...]:
    return tuple(value) if isinstance(value, list | tuple) else (value,)


ReelEnds = Annotated[tuple[ReelEnd, ...], BeforeValidator(_reel_ends)]


class SystemSpec(_Spec):
    bodies: int = Field(ge=2, le=MAX_BODIES)
    C: PositiveNumbers | None = None
    f: PositiveNumbers | None = None
    g: PositiveNumbers | None = None
    K1: Numbers | None = None
    K2: Numbers | None = None
    offset: NonNegativeNumbers | None = None
    scales: ScalesSpec | None = None
    physical: PhysicalSpec | None = None
    # Tethers with mass, nondimensional (beside C): λ in m2 / L_ref, the whole length in
    # L_ref, the damping time in 1/Ω; the reel's end: first (satellite j) or second (j+1).
    tether_density: NonNegativeNumbers | None = None
    tether_length: PositiveNumbers | None = None
    tether_damping: NonNegativeNumbers | None = None
    reel: ReelEnds | None = None


def _positive_integers(value: Any) -> tuple[int, ...]:
    values = value if isinstance(value, list | tuple) else [value]
    if not values:
        raise ValueError("expected a number of elements or one per tether")
    numbers = []
    for item in values:
        if isinstance(item, bool) or not isinstance(item, int):
            raise ValueError(f"{item!r}: expected a whole number of elements")
        if item < 1:
            raise ValueError(f"{item!r}: a tether needs at least 1 element")
        numbers.append(item)
    return tuple(numbers)


PositiveIntegers = Annotated[tuple[int, ...], BeforeValidator(_positive_integers)]


class ModelSpec(_Spec):
    """How the tethers are modelled (docs/problem-files.md, "Tethers with mass")."""

    tether: Literal["massless", "beads", "modes"] | None = None
    elements: PositiveIntegers | None = None  # beads: elements of each tether
    modes: int | None = Field(default=None, ge=1, le=12)  # modes: across the line, each way
    axial_modes: int | None = Field(default=None, ge=0, le=12)  # modes: along the line
    formulation: Literal["auto", "chain", "nodes"] = "auto"


class OrbitSpec(_Spec):
    e: Number = Field(default=0.0, ge=0, lt=1)


class RatesSpec(_Spec):
    chi: Number = 0.001
    phi: Number = 0.001
    gamma: Number = 0.001
    eta: Number = 0.001


class InitialSpec(_Spec):
    spin_rate: Number
    rates: RatesSpec = RatesSpec()
    separation_rate: Literal["law", "zero"] | Number | list[Number] = "law"
    # The satellites' true separation rate over the law's (a measured state's error): a
    # sweep's Monte Carlo draws it; tssopt solve designs from the state it gives.
    separation_factor: Number = Field(default=1.0, gt=0)


class SineSpec(_Spec):
    law: Literal["sine"]
    from_: Number = Field(alias="from", gt=0)
    to: Number = Field(gt=0)
    orbits: Number = Field(gt=0)
    start: Number = 0.0


class ConstantSpec(_Spec):
    law: Literal["constant"]
    length: Number = Field(gt=0)


class TableSpec(_Spec):
    law: Literal["table"]
    file: str | None = None
    column: str = "l0_1"
    orbits: Numbers | None = None
    length: Numbers | None = None


TetherSpec = Annotated[SineSpec | ConstantSpec | TableSpec, Field(discriminator="law")]


class OffsetGainsSpec(_Spec):
    mu_alpha: Number = Field(default=0.0, ge=0)
    nu_alpha: Number = Field(default=0.0, ge=0)
    mu_phi: Number = Field(default=0.0, ge=0)
    nu_phi: Number = Field(default=0.0, ge=0)
    saturation: Number = Field(default=0.9, gt=0, lt=1)
    # The mechanism's first-order lag (docs/optimize.md): T Ω, or T in seconds.
    time_constant: Number | None = Field(default=None, ge=0)
    time_constant_s: Number | None = Field(default=None, ge=0)


class TensionGainsSpec(_Spec):
    mu_l: Number = Field(default=0.0, ge=0)
    nu_l: Number = Field(default=0.0, ge=0)


class ReelSpec(_Spec):
    """How the reels follow the tethers' length laws (docs/problem-files.md): their speed
    over the commanded and their lag (nondimensional τΩ, or in seconds)."""

    rate_factor: Number = Field(default=1.0, gt=0)
    lag: Number | None = Field(default=None, ge=0)
    lag_s: Number | None = Field(default=None, ge=0)


class ControlSpec(_Spec):
    offset: OffsetGainsSpec = OffsetGainsSpec()
    tension: TensionGainsSpec = TensionGainsSpec()
    reel: ReelSpec = ReelSpec()


class SimulateSpec(_Spec):
    orbits: Number = Field(default=1.0, gt=0)
    samples_per_orbit: int = Field(default=2000, ge=1, le=10_000_000)
    start: Number = 0.0
    rtol: Number = Field(default=1e-8, gt=0, lt=1)
    atol: Number = Field(default=1e-10, gt=0, lt=1)
    method: Literal["idas-dae", "idas-ode", "cvodes"] = "idas-dae"
    max_num_steps: int = Field(default=500_000, ge=1)
    jit: bool = False


def _bounds_pair(value: Any) -> tuple[float, float]:
    numbers = _number_or_list(value)
    if len(numbers) != 2 or not numbers[0] <= numbers[1]:
        raise ValueError("expected [low, high] with low <= high")
    return numbers


Bounds = Annotated[tuple[float, float], BeforeValidator(_bounds_pair)]


class ConstraintsSpec(_Spec):
    min_strain: Number | None = Field(default=1e-6, ge=0)
    min_tension: Number | None = Field(default=None, ge=0)
    spin_margin: Number | None = Field(default=0.1, ge=0)
    max_rate: Number | None = Field(default=None, gt=0)
    max_acceleration: Number | None = Field(default=None, gt=0)
    max_jerk: Number | None = Field(default=None, gt=0)
    max_attitude_deg: Number | None = Field(default=None, gt=0)
    # The mechanism and the tether (docs/optimize.md): nondimensional, or in SI units.
    max_offset_stroke: Number | None = Field(default=None, gt=0)
    max_offset_stroke_m: Number | None = Field(default=None, gt=0)
    max_offset_speed: Number | None = Field(default=None, gt=0)
    max_offset_speed_m_s: Number | None = Field(default=None, gt=0)
    max_tension: Number | None = Field(default=None, gt=0)
    max_tension_N: Number | None = Field(default=None, gt=0)
    max_reel_power: Number | None = Field(default=None, gt=0)
    max_reel_power_W: Number | None = Field(default=None, gt=0)
    # The sensors' 1σ errors the offset law feeds back: the stroke and speed limits keep
    # noise_sigmas of the motion they command in reserve (docs/optimize.md).
    attitude_noise: Number | None = Field(default=None, ge=0)
    attitude_noise_deg: Number | None = Field(default=None, ge=0)
    rate_noise: Number | None = Field(default=None, ge=0)
    rate_noise_deg_s: Number | None = Field(default=None, ge=0)
    noise_sigmas: Number = Field(default=3.0, gt=0)
    # The least damping ratio of the closed loop's pitch and roll modes (verification):
    # 0 refuses only an unstable loop; below 0.1 a warning says it is lightly damped.
    min_damping: Number | None = Field(default=0.0, ge=0, lt=1)


class BoundarySpec(_Spec):
    initial_rate: Literal["law", "step", "free"] | Number = "law"
    initial_acceleration: Literal["free"] | Number = 0.0
    final_rate: Literal["free"] | Number = 0.0
    final_acceleration: Literal["free"] | Number = 0.0


class DurationSpec(_Spec):
    min: Number = Field(default=0.01, gt=0)
    max: Number = Field(default=2.0, gt=0)


class MeshSpec(_Spec):
    intervals: int = Field(default=100, ge=2, le=20000)
    degree: int = Field(default=3, ge=1, le=9)
    points: Literal["radau", "legendre"] = "radau"
    grading: Literal["spin", "uniform"] = "spin"


class RefineSpec(_Spec):
    tolerance: Number = Field(default=1e-4, gt=0)
    rounds: int = Field(default=6, ge=0, le=20)
    max_intervals: int = Field(default=1500, ge=2)


class AttitudeWeightsSpec(_Spec):
    chi: Number = Field(default=1.0, ge=0)
    phi: Number = Field(default=1.0, ge=0)
    gamma: Number = Field(default=1.0, ge=0)
    eta: Number = Field(default=1.0, ge=0)


class ScenarioUniformSpec(_Spec):
    distribution: Literal["uniform"]
    low: Number = Field(gt=0)
    high: Number = Field(gt=0)


class ScenarioNormalSpec(_Spec):
    distribution: Literal["normal"]
    mean: Number = Field(gt=0)
    std: Number = Field(gt=0)


ScenarioDistribution = Annotated[
    ScenarioUniformSpec | ScenarioNormalSpec, Field(discriminator="distribution")
]


class ScenarioSamplesSpec(_Spec):
    count: int = Field(ge=1, le=64)
    seed: int = 0
    parameters: dict[str, ScenarioDistribution]


class ScenariosSpec(_Spec):
    """``optimize.scenarios``: the systems a robust design must fly besides the nominal
    (factors on its parameters; docs/optimize.md "Robust designs")."""

    cases: list[dict[str, Number]] | None = None
    samples: ScenarioSamplesSpec | None = None
    objective: Literal["mean", "worst"] = "mean"


class UncertaintySpec(_Spec):
    """``optimize.uncertainty``: relative ± errors of what is not known before flight;
    the verification replays their corners, and ``design`` keeps every constraint in
    them (docs/optimize.md "Margins")."""

    EA: Number | None = Field(default=None, ge=0, lt=1)
    tether_density: Number | None = Field(default=None, ge=0, lt=1)
    separation_rate: Number | None = Field(default=None, ge=0, lt=1)
    spin_rate: Number | None = Field(default=None, ge=0, lt=1)
    attitude_rates: Number | None = Field(default=None, ge=0)
    reel_rate: Number | None = Field(default=None, ge=0, lt=1)
    reel_lag_s: Number | None = Field(default=None, ge=0)
    design: bool = True


class OptimizeSpec(_Spec):
    """The ``optimize:`` section (``tssopt solve``); see docs/optimize.md."""

    free: list[Literal["profile", "offset_gains", "tension_gains", "duration"]] = ["profile"]
    objective: dict[str, Number] = Field(default_factory=lambda: {"attitude": 1.0, "effort": 1e-3})
    attitude_weights: AttitudeWeightsSpec = AttitudeWeightsSpec()
    target_spin_rate: Number | None = None
    constraints: ConstraintsSpec = ConstraintsSpec()
    boundary: BoundarySpec = BoundarySpec()
    duration: DurationSpec = DurationSpec()
    gains: dict[str, Bounds] = Field(default_factory=dict)
    horizon: Number | None = Field(default=None, gt=0)
    # With a free duration: the window after the reel stops [orbits] (None: the default
    # of tssopt.optimal.manoeuvre.settle_window; 0: none).
    settle: Number | None = Field(default=None, ge=0)
    scenarios: ScenariosSpec | None = None
    uncertainty: UncertaintySpec | None = None
    mesh: MeshSpec = MeshSpec()
    refine: RefineSpec = RefineSpec()
    guess: str = "smooth"
    # Replay the optimum on the tethers with their mass too (default: when a file that
    # designs on the massless model states the tether's density).
    verify_tether: bool | None = None
    solver: dict[str, Any] = Field(default_factory=dict)


class ProblemSpec(_Spec):
    name: str = Field(min_length=1)
    description: str = ""
    system: SystemSpec
    orbit: OrbitSpec = OrbitSpec()
    initial: InitialSpec
    tethers: list[TetherSpec] = Field(min_length=1)
    model: ModelSpec = ModelSpec()
    control: ControlSpec = ControlSpec()
    simulate: SimulateSpec = SimulateSpec()
    optimize: OptimizeSpec | None = None


def format_path(location: Sequence) -> str:
    text = ""
    for key in location:
        if isinstance(key, int):
            text += f"[{key}]"
        else:
            text += ("." if text else "") + str(key)
    return text or "(top level)"


@dataclass(frozen=True)
class TaggedUnion:
    """A list or mapping (``under``) whose items are a union chosen by the key ``tag``;
    pydantic puts the chosen member's name in an error's location after the item."""

    under: str
    tag: str
    members: tuple[str, ...]
    noun: str


LAWS = TaggedUnion("tethers", "law", ("sine", "constant", "table"), "a law")


def pydantic_problems(error: ValidationError, union: TaggedUnion = LAWS) -> list[str]:
    """One line per mistake: its key path, what is wrong and the value given."""
    members = union.members
    choices = ", ".join(members[:-1]) + " or " + members[-1]
    problems = []
    for item in error.errors():
        location = list(item["loc"])
        # Drop the member's name pydantic inserts after an item of the union.
        location = [
            key
            for k, key in enumerate(location)
            if not (key in members and k >= 2 and location[k - 2] == union.under)
        ]
        where = format_path(location)
        message = item["msg"].removeprefix("Value error, ")
        kind = item["type"]
        if kind == "extra_forbidden":
            problems.append(f"{where}: unknown key (value {item['input']!r})")
        elif kind == "missing":
            problems.append(f"{where}: required key is missing")
        elif kind == "union_tag_invalid":
            given = item["input"].get(union.tag) if isinstance(item["input"], dict) else None
            problems.append(
                f"{where}.{union.tag}: {given!r} is not {union.noun}; allowed: {', '.join(members)}"
            )
        elif kind == "union_tag_not_found":
            problems.append(f"{where}.{union.tag}: required key is missing ({choices})")
        else:
            problems.append(f"{where}: {message} (got {item['input']!r})")
    return problems
