"""Problem files: a tethered array and a manoeuvre described in YAML, validated.

A problem file (see ``problems/*.yaml`` and ``docs/problem-files.md``) names the system
(in the paper's nondimensional ratios, or in SI units under ``system.physical``), the
orbit, the initial spin, one deployment law per tether, the control gains of eq. (17)
and the simulation settings. :func:`load_problem` reads it, applies ``--set``
overrides and returns a :class:`Problem`, or raises :class:`ProblemError` with one line
per mistake, each naming the key path, the value and what is allowed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError

from tssopt.equilibrium import AttitudeRates, initial_state
from tssopt.laws import (
    ConstantLength,
    FixedOffsets,
    Inputs,
    NoTension,
    OffsetControl,
    SineLaw,
    TableLaw,
    TensionControl,
)
from tssopt.model import MAX_BODIES
from tssopt.params import (
    PhysicalParameters,
    ReferenceScales,
    SystemParameters,
    default_attachments,
    shape_problems,
    table1_physical,
)
from tssopt.simulate import IntegratorOptions

__all__ = ["Problem", "ProblemError", "apply_override", "load_problem", "parse_problem"]

TWO_PI = 2.0 * math.pi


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


class PhysicalSpec(_Spec):
    """The system in SI units; tether lengths under ``tethers`` are then in metres."""

    mass: PositiveNumbers = Field(description="kg, one per satellite (or one for all)")
    inertia: Inertias = Field(description="[Ix, Iy, Iz] kg m², per satellite or one for all")
    offset: NonNegativeNumbers = Field(description="radial attachment offset r [m], per tether")
    EA: PositiveNumbers = Field(description="tether axial rigidity [N], per tether or one")
    mean_motion: Number = Field(gt=0, description="Ω [rad/s]")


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
    separation_rate: Literal["law", "zero"] = "law"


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


class TensionGainsSpec(_Spec):
    mu_l: Number = Field(default=0.0, ge=0)
    nu_l: Number = Field(default=0.0, ge=0)


class ControlSpec(_Spec):
    offset: OffsetGainsSpec = OffsetGainsSpec()
    tension: TensionGainsSpec = TensionGainsSpec()


class SimulateSpec(_Spec):
    orbits: Number = Field(default=1.0, gt=0)
    samples_per_orbit: int = Field(default=2000, ge=1, le=10_000_000)
    start: Number = 0.0
    rtol: Number = Field(default=1e-8, gt=0, lt=1)
    atol: Number = Field(default=1e-10, gt=0, lt=1)
    method: Literal["idas-dae", "idas-ode", "cvodes"] = "idas-dae"
    max_num_steps: int = Field(default=500_000, ge=1)
    jit: bool = False


_GAIN_NAMES = ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi", "mu_l", "nu_l")
_OBJECTIVE_NAMES = ("attitude", "peak", "residual", "effort", "offset_motion", "time", "spin")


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


class BoundarySpec(_Spec):
    initial_rate: Literal["law", "free"] | Number = "law"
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
    rounds: int = Field(default=4, ge=0, le=20)
    max_intervals: int = Field(default=1500, ge=2)


class AttitudeWeightsSpec(_Spec):
    chi: Number = Field(default=1.0, ge=0)
    phi: Number = Field(default=1.0, ge=0)
    gamma: Number = Field(default=1.0, ge=0)
    eta: Number = Field(default=1.0, ge=0)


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
    mesh: MeshSpec = MeshSpec()
    refine: RefineSpec = RefineSpec()
    guess: str = "smooth"
    solver: dict[str, Any] = Field(default_factory=dict)


class ProblemSpec(_Spec):
    name: str = Field(min_length=1)
    description: str = ""
    system: SystemSpec
    orbit: OrbitSpec = OrbitSpec()
    initial: InitialSpec
    tethers: list[TetherSpec] = Field(min_length=1)
    control: ControlSpec = ControlSpec()
    simulate: SimulateSpec = SimulateSpec()
    optimize: OptimizeSpec | None = None


# --- the validated problem ----------------------------------------------------------------
@dataclass(frozen=True, kw_only=True, eq=False)
class Problem:
    """A validated problem: the system, its inputs and how to simulate it.

    Attributes
    ----------
    name, description : str
        From the file.
    system : SystemParameters
        Nondimensional parameters.
    scales : ReferenceScales
        The physical units (from ``system.physical``, ``system.scales`` or Table 1).
    scales_assumed : bool
        True when the scales are Table 1's by default (the file gave none).
    inputs : Inputs
        Length laws, offset and tension control.
    spin_rate : float
        β0' of every tether.
    rates : AttitudeRates
        Initial χ', φ', γ', η'.
    separation_rate : str
        ``"law"`` (l_j' starts at the commanded l_j0') or ``"zero"``.
    theta_start : float
        Initial true anomaly [rad].
    orbits, samples_per_orbit : float, int
        Horizon and output density.
    options : IntegratorOptions
        Tolerances and method.
    spec : dict
        The file's content after overrides, as validated (for the echo).
    source : Path or None
        The file it came from.
    """

    name: str
    description: str
    system: SystemParameters
    scales: ReferenceScales
    scales_assumed: bool
    inputs: Inputs
    spin_rate: float
    rates: AttitudeRates
    separation_rate: str
    theta_start: float
    orbits: float
    samples_per_orbit: int
    options: IntegratorOptions
    spec: dict = field(repr=False)
    source: Path | None = None
    optimize: OptimizeSpec | None = field(default=None, repr=False)
    base: Path | None = None

    def theta(self) -> np.ndarray:
        """The sample true anomalies [rad] of the run."""
        count = max(2, round(self.orbits * self.samples_per_orbit) + 1)
        return self.theta_start + TWO_PI * np.linspace(0.0, self.orbits, count)

    def initial_state(self) -> np.ndarray:
        """x0 at θ_start: the equilibrium line on the local vertical, slightly excited."""
        lengths, rates = self.inputs.commanded_lengths(self.theta_start)
        return initial_state(
            self.system,
            spin_rate=self.spin_rate,
            unstretched_lengths=lengths,
            rates=self.rates,
            separation_rates=rates if self.separation_rate == "law" else 0.0,
            theta=self.theta_start,
        )

    def echo(self) -> dict:
        """The problem in full, nondimensional and physical, for summary files."""
        return {
            "name": self.name,
            "description": self.description,
            "source": str(self.source) if self.source else None,
            "file": self.spec,
            "nondimensional": self.system.as_dict(),
            "physical": self.system.to_physical(self.scales).as_dict(),
            "tethers": [_describe_law(law, self.scales.length) for law in self.inputs.lengths],
            "control": {
                "offset": getattr(self.inputs.offsets, "gains", None),
                "tension": getattr(self.inputs.tension, "gains", None),
            },
            "physical_scales_assumed_table1": self.scales_assumed,
            "initial": {
                "spin_rate": self.spin_rate,
                "rates": vars(self.rates),
                "separation_rate": self.separation_rate,
                "theta_start": self.theta_start,
            },
            "simulate": {
                "orbits": self.orbits,
                "samples_per_orbit": self.samples_per_orbit,
                "rtol": self.options.rtol,
                "atol": self.options.atol,
                "method": self.options.method,
            },
        }


def _describe_law(law, metres_per_unit: float) -> dict:
    """A tether law in nondimensional units and in metres."""
    if isinstance(law, ConstantLength):
        return {"law": "constant", "length": law.length, "length_m": law.length * metres_per_unit}
    if isinstance(law, SineLaw):
        return {
            "law": "sine",
            "from": law.start_length,
            "to": law.final_length,
            "from_m": law.start_length * metres_per_unit,
            "to_m": law.final_length * metres_per_unit,
            "orbits": law.duration,
            "start_orbits": law.start,
        }
    return {
        "law": "table",
        "points": int(law.theta.size),
        "orbits": [float(law.theta[0] / TWO_PI), float(law.theta[-1] / TWO_PI)],
        "length": [float(law.length[0]), float(law.length[-1])],
        "length_m": [
            float(law.length[0] * metres_per_unit),
            float(law.length[-1] * metres_per_unit),
        ],
    }


def load_problem(path: str | Path, overrides: Sequence[str] = ()) -> Problem:
    """Read, override and validate a problem file.

    Parameters
    ----------
    path : str or Path
        The YAML file.
    overrides : sequence of str
        ``key.path=value`` assignments (``--set``); the value is read as YAML.

    Raises
    ------
    ProblemError
        With one message per mistake in the file or in the overrides.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise ProblemError([f"cannot read the problem file ({error.strerror})"]) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(error, "problem", None) or "invalid YAML"
        raise ProblemError([f"not valid YAML{where}: {problem}"]) from None
    if not isinstance(data, dict):
        raise ProblemError(["expected a mapping of keys at the top level"])
    problems = []
    for assignment in overrides:
        try:
            apply_override(data, assignment)
        except ValueError as error:
            problems.append(str(error))
    if problems:
        raise ProblemError(problems)
    return parse_problem(data, base=path.parent, source=path)


_PATH_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _split_path(path: str) -> list[str | int]:
    keys: list[str | int] = []
    for name, index in _PATH_TOKEN.findall(path):
        if index:
            keys.append(int(index))
        elif name.isdigit():
            keys.append(int(name))
        else:
            keys.append(name)
    return keys


def apply_override(data: dict, assignment: str) -> None:
    """Apply ``key.path=value`` to the loaded file (``tethers[0].to=1500`` or ``tethers.0.to``)."""
    if "=" not in assignment:
        raise ValueError(f"--set {assignment!r}: expected key.path=value")
    path, _, text = assignment.partition("=")
    keys = _split_path(path.strip())
    if not keys:
        raise ValueError(f"--set {assignment!r}: empty key path")
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ValueError(f"--set {path}: value {text!r} is not valid YAML") from None
    node: Any = data
    for depth, key in enumerate(keys[:-1]):
        here = _format_path(keys[: depth + 1])
        if isinstance(key, int):
            if not isinstance(node, list) or key >= len(node):
                raise ValueError(f"--set {path}: {here} does not exist")
            node = node[key]
        else:
            if not isinstance(node, dict):
                raise ValueError(f"--set {path}: {here} is not a mapping")
            node = node.setdefault(key, {})
    last = keys[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"--set {path}: {_format_path(keys)} does not exist")
    elif not isinstance(node, dict):
        raise ValueError(f"--set {path}: {_format_path(keys[:-1])} is not a mapping")
    node[last] = value


def _format_path(location: Sequence) -> str:
    text = ""
    for key in location:
        if isinstance(key, int):
            text += f"[{key}]"
        else:
            text += ("." if text else "") + str(key)
    return text or "(top level)"


_UNION_TAGS = {"sine", "constant", "table"}


def _pydantic_problems(error: ValidationError) -> list[str]:
    problems = []
    for item in error.errors():
        location = list(item["loc"])
        # Drop the discriminator tag pydantic inserts after a tether index.
        location = [
            key
            for k, key in enumerate(location)
            if not (key in _UNION_TAGS and k > 0 and isinstance(location[k - 1], int))
        ]
        where = _format_path(location)
        message = item["msg"].removeprefix("Value error, ")
        kind = item["type"]
        if kind == "extra_forbidden":
            problems.append(f"{where}: unknown key (value {item['input']!r})")
        elif kind == "missing":
            problems.append(f"{where}: required key is missing")
        elif kind == "union_tag_invalid":
            law = item["input"].get("law") if isinstance(item["input"], dict) else None
            problems.append(f"{where}.law: {law!r} is not a law; allowed: sine, constant, table")
        elif kind == "union_tag_not_found":
            problems.append(f"{where}.law: required key is missing (sine, constant or table)")
        else:
            problems.append(f"{where}: {message} (got {item['input']!r})")
    return problems


def _broadcast(values, count: int, where: str, what: str, problems: list) -> tuple | None:
    if values is None:
        return None
    if len(values) == 1:
        return tuple(values) * count
    if len(values) != count:
        problems.append(f"{where}: expected 1 or {count} values ({what}), got {len(values)}")
        return None
    return tuple(values)


def parse_problem(data: dict, *, base: Path | None = None, source: Path | None = None) -> Problem:
    """Validate a loaded problem mapping; see :func:`load_problem`."""
    try:
        spec = ProblemSpec.model_validate(data)
    except ValidationError as error:
        raise ProblemError(_pydantic_problems(error)) from None
    problems: list[str] = []
    n = spec.system.bodies
    system, scales, assumed, length_unit = _system(spec, problems)
    tether_specs = spec.tethers
    if len(tether_specs) not in (1, n - 1):
        problems.append(
            f"tethers: {len(tether_specs)} entries for {n - 1} tethers; give one entry for all "
            f"or one per tether"
        )
        tether_specs = tether_specs[:1]
    laws = [
        _length_law(t, k if len(tether_specs) > 1 else 0, length_unit, base, problems)
        for k, t in enumerate(tether_specs)
    ]
    if spec.optimize is not None:
        _check_optimize(spec.optimize, base, problems)
    gains = spec.control.offset
    controlled = any(getattr(gains, k) for k in ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi"))
    if system is not None and controlled and np.any(system.offset_lengths == 0):
        problems.append(
            "control.offset: offset control moves the attachment points at distance r̂ from "
            "the mass centre; it needs system.offset > 0"
        )
    if problems or system is None:
        raise ProblemError(problems or ["system: invalid"])
    if len(laws) == 1:
        laws = laws * (n - 1)
    inputs = _inputs(spec, system, tuple(laws))
    settings = spec.simulate
    options = IntegratorOptions(
        rtol=settings.rtol,
        atol=settings.atol,
        method=settings.method,
        max_num_steps=settings.max_num_steps,
        jit=settings.jit,
    )
    return Problem(
        name=spec.name,
        description=spec.description,
        system=system,
        scales=scales,
        scales_assumed=assumed,
        inputs=inputs,
        spin_rate=spec.initial.spin_rate,
        rates=AttitudeRates(**spec.initial.rates.model_dump()),
        separation_rate=spec.initial.separation_rate,
        theta_start=TWO_PI * settings.start,
        orbits=settings.orbits,
        samples_per_orbit=settings.samples_per_orbit,
        options=options,
        spec=spec.model_dump(by_alias=True, exclude_none=True),
        source=source,
        optimize=spec.optimize,
        base=base,
    )


def _check_optimize(spec: OptimizeSpec, base: Path | None, problems: list) -> None:
    """Cross-key checks of the optimize section (types and ranges are the schema's)."""
    for name, weight in spec.objective.items():
        if name not in _OBJECTIVE_NAMES:
            problems.append(
                f"optimize.objective.{name}: unknown term; allowed: {', '.join(_OBJECTIVE_NAMES)}"
            )
        elif weight < 0:
            problems.append(f"optimize.objective.{name}: {weight!r} must be >= 0")
    if not any(spec.objective.values()):
        problems.append("optimize.objective: every weight is zero; give at least one term")
    if spec.objective.get("spin") and spec.target_spin_rate is None:
        problems.append("optimize.target_spin_rate: required by the spin objective term")
    if not spec.free:
        problems.append(
            "optimize.free: nothing to optimise; list any of profile, offset_gains, "
            "tension_gains, duration"
        )
    if spec.objective.get("time") and "duration" not in spec.free:
        problems.append("optimize.objective.time: needs 'duration' in optimize.free")
    if "duration" in spec.free and spec.horizon is not None:
        problems.append("optimize.horizon: with a free duration the window is the manoeuvre")
    for name in spec.gains:
        if name not in _GAIN_NAMES:
            problems.append(
                f"optimize.gains.{name}: unknown gain; allowed: {', '.join(_GAIN_NAMES)}"
            )
    for name, (low, _) in spec.gains.items():
        if low < 0:
            problems.append(f"optimize.gains.{name}: lower bound {low!r} must be >= 0")
    if spec.duration.min > spec.duration.max:
        problems.append(
            f"optimize.duration: min {spec.duration.min!r} exceeds max {spec.duration.max!r}"
        )
    if spec.guess not in ("sine", "smooth"):
        path = Path(spec.guess)
        if not path.is_absolute() and base is not None:
            path = base / path
        if not path.is_file():
            problems.append(
                f"optimize.guess: {spec.guess!r} is neither sine, smooth nor a readable "
                "profile file"
            )
    constraints = spec.constraints
    if constraints.min_strain is not None and constraints.min_tension is not None:
        problems.append("optimize.constraints: give min_strain or min_tension, not both")


def _system(spec: ProblemSpec, problems: list):
    """SystemParameters, scales, whether they are assumed, and the length unit [m]."""
    s = spec.system
    n = s.bodies
    e = spec.orbit.e
    if s.physical is not None:
        given = [k for k in ("C", "f", "g", "K1", "K2", "offset", "scales") if getattr(s, k)]
        for key in given:
            problems.append(f"system.{key}: not allowed together with system.physical")
        p = s.physical
        masses = _broadcast(p.mass, n, "system.physical.mass", "kg per satellite", problems)
        inertias = _broadcast(
            p.inertia, n, "system.physical.inertia", "[Ix, Iy, Iz] per satellite", problems
        )
        offsets = _broadcast(p.offset, n - 1, "system.physical.offset", "m per tether", problems)
        rigidity = _broadcast(p.EA, n - 1, "system.physical.EA", "N per tether", problems)
        if problems:
            return None, None, False, 1.0
        try:
            physical = PhysicalParameters(
                masses=masses,
                inertias=inertias,
                EA=rigidity,
                attachments=default_attachments(n, offsets),
                mean_motion=p.mean_motion,
                eccentricity=e,
            )
        except ValueError as error:
            problems.append(f"system.physical: {error}")
            return None, None, False, 1.0
        return physical.to_nondimensional(), physical.scales, False, physical.scales.length

    missing = [k for k in ("C",) if getattr(s, k) is None]
    for key in missing:
        problems.append(f"system.{key}: required key is missing (or give system.physical)")
    stiffness = _broadcast(s.C, n - 1, "system.C", "one per tether", problems)
    f = _broadcast(s.f or (1.0,), n - 1, "system.f", "m1/m_{i+1}, i = 1..bodies-1", problems)
    g = _broadcast(s.g or (1.0,), n - 1, "system.g", "Ix1/Ix_{i+1}, i = 1..bodies-1", problems)
    k1 = _broadcast(s.K1 or (-0.5,), n, "system.K1", "one per satellite", problems)
    k2 = _broadcast(s.K2 or (0.3,), n, "system.K2", "one per satellite", problems)
    offset = _broadcast(s.offset or (2.0,), n - 1, "system.offset", "r̂ per tether", problems)
    if k1 is not None and k2 is not None:
        for i, (a, b) in enumerate(zip(k1, k2, strict=True)):
            for message in shape_problems(a, b):
                if ", K2 =" in message:
                    keys = "system.K1, system.K2"
                else:
                    keys = "system.K1" if message.startswith("K1 =") else "system.K2"
                problems.append(f"{keys}: satellite {i + 1}: {message}")
    if problems:
        return None, None, False, 1.0
    system = SystemParameters.from_ratios(
        n_bodies=n, C=stiffness, f=f, g=g, K1=k1, K2=k2, offset=offset, eccentricity=e
    )
    if s.scales is not None:
        scales = ReferenceScales(mass=s.scales.mass, length=s.scales.length, rate=s.scales.rate)
        return system, scales, False, 1.0
    return system, table1_physical(n).scales, True, 1.0


def _length_law(spec, index: int, unit: float, base: Path | None, problems: list):
    where = f"tethers[{index}]"
    if isinstance(spec, ConstantSpec):
        return ConstantLength(length=spec.length / unit)
    if isinstance(spec, SineSpec):
        if spec.to == spec.from_:
            problems.append(
                f"{where}.to: {spec.to!r} equals from; a sine law must change the length "
                "(use law: constant)"
            )
            return None
        return SineLaw(
            start_length=spec.from_ / unit,
            final_length=spec.to / unit,
            duration=spec.orbits,
            start=spec.start,
        )
    return _table_law(spec, where, unit, base, problems)


def _table_law(spec: TableSpec, where: str, unit: float, base: Path | None, problems: list):
    if (spec.file is None) == (spec.orbits is None):
        problems.append(f"{where}: give either file or orbits and length")
        return None
    if spec.file is not None:
        from tssopt.results import read_csv

        path = Path(spec.file)
        if not path.is_absolute() and base is not None:
            path = base / path
        try:
            columns = read_csv(path)
        except (OSError, ValueError, StopIteration) as error:
            problems.append(f"{where}.file: cannot read {str(path)!r} ({error})")
            return None
        if spec.column not in columns:
            problems.append(
                f"{where}.column: {spec.column!r} is not a column of {path.name} "
                f"(columns: {', '.join(columns)})"
            )
            return None
        if "theta" in columns:
            theta = columns["theta"]
        elif "orbits" in columns:
            theta = TWO_PI * columns["orbits"]
        else:
            problems.append(f"{where}.file: {path.name} has neither a theta nor an orbits column")
            return None
        length = columns[spec.column]
    else:
        if spec.length is None or len(spec.length) != len(spec.orbits):
            problems.append(f"{where}.length: give one length per entry of orbits")
            return None
        theta = TWO_PI * np.asarray(spec.orbits)
        length = np.asarray(spec.length)
    try:
        return TableLaw(theta=theta, length=np.asarray(length) / unit)
    except ValueError as error:
        problems.append(f"{where}: {error}")
        return None


def _inputs(spec: ProblemSpec, system: SystemParameters, laws: tuple) -> Inputs:
    gains = spec.control.offset
    radii = np.linalg.norm(system.attachment_array[:, 0, :], axis=1)
    if any(getattr(gains, k) for k in ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")):
        offsets = OffsetControl(
            mu_alpha=gains.mu_alpha,
            nu_alpha=gains.nu_alpha,
            mu_phi=gains.mu_phi,
            nu_phi=gains.nu_phi,
            radius=tuple(radii),
            saturation=gains.saturation,
        )
    else:
        offsets = FixedOffsets(attachments=system.attachment_array)
    tension = spec.control.tension
    if tension.mu_l or tension.nu_l:
        tension_law = TensionControl(
            mu_l=tension.mu_l, nu_l=tension.nu_l, offset_lengths=tuple(system.offset_lengths)
        )
    else:
        tension_law = NoTension()
    return Inputs(lengths=laws, offsets=offsets, tension=tension_law)
