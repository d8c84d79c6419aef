"""The sweep file of ``tssopt sweep``: its schema, its points and what is read from each.

A sweep names a base problem file, the command run at every point (``simulate``,
``solve``, or ``replay``: a solved design re-simulated on perturbed problems), the points
(a ``grid`` of key paths as in ``--set``, and/or ``samples`` drawn from distributions)
and the metrics read from every point's ``summary.json``. :func:`load_sweep` checks all
of it, and builds and validates every point's problem, before anything runs.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from tssopt.problem import (
    ProblemError,
    apply_override,
    load_problem,
    read_mapping,
    split_key_path,
)
from tssopt.schema import TaggedUnion, _number, pydantic_problems

__all__ = [
    "BASELINE",
    "DEFAULT_EVENTS",
    "DEFAULT_METRICS",
    "Event",
    "Metric",
    "Sweep",
    "SweepPoint",
    "load_sweep",
    "metric_value",
    "parse_event",
]

BASELINE = "baseline"  # a replay "design" that is the base problem's own law and gains
Command = Literal["simulate", "solve", "replay"]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RangeSpec(_Spec):
    """Evenly spaced values: ``{start, stop, num}`` (both ends included, ``log`` for a
    geometric progression) or ``{start, stop, step}``."""

    start: float
    stop: float
    num: int | None = Field(default=None, ge=1, le=100_000)
    step: float | None = Field(default=None, gt=0)
    log: bool = False

    @model_validator(mode="after")
    def _one_of_num_step(self):
        if (self.num is None) == (self.step is None):
            raise ValueError("give either num or step")
        if self.log and (self.step is not None or self.start <= 0 or self.stop <= 0):
            raise ValueError("log needs num and a positive start and stop")
        return self

    def values(self) -> list[float]:
        if self.num is not None:
            space = np.geomspace if self.log else np.linspace
            return [float(v) for v in space(self.start, self.stop, self.num)]
        count = math.floor(abs(self.stop - self.start) / self.step + 1e-9) + 1
        sign = 1.0 if self.stop >= self.start else -1.0
        return [float(self.start + sign * k * self.step) for k in range(count)]


class UniformSpec(_Spec):
    distribution: Literal["uniform"]
    low: float
    high: float
    relative: bool = False

    @model_validator(mode="after")
    def _ordered(self):
        if not self.low < self.high:
            raise ValueError(f"low {self.low!r} must be < high {self.high!r}")
        return self

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


class NormalSpec(_Spec):
    distribution: Literal["normal"]
    mean: float
    std: float = Field(gt=0)
    relative: bool = False

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.mean, self.std))


class LognormalSpec(_Spec):
    """``median · exp(sigma · N(0, 1))``: a positive factor or value."""

    distribution: Literal["lognormal"]
    median: float = Field(gt=0)
    sigma: float = Field(gt=0)
    relative: bool = False

    def draw(self, rng: np.random.Generator) -> float:
        return float(self.median * math.exp(self.sigma * rng.standard_normal()))


Distribution = Annotated[
    UniformSpec | NormalSpec | LognormalSpec, Field(discriminator="distribution")
]


class SamplesSpec(_Spec):
    count: int = Field(ge=1, le=1_000_000)
    seed: int = Field(default=0, ge=0)
    parameters: dict[str, Distribution] = Field(min_length=1)


class MetricSpec(_Spec):
    """A path into summary.json (``*`` or ``[*]`` matches every key or element) and how
    several matches are reduced to one number."""

    path: str = Field(min_length=1)
    reduce: Literal["max", "min", "mean", "max_abs", "sum"] | None = None


class DesignSpec(_Spec):
    """A solved design to replay: a ``tssopt solve`` output directory, or a problem file
    that the sweep solves first (once, into OUTDIR/designs/LABEL)."""

    directory: str | None = None
    solve: str | None = None

    @model_validator(mode="after")
    def _one_source(self):
        if (self.directory is None) == (self.solve is None):
            raise ValueError("give either directory or solve")
        return self


class SweepSpec(_Spec):
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    base: str = Field(min_length=1)
    command: Command
    set: list[str] = Field(default_factory=list)
    grid: dict[str, list[Any] | RangeSpec] = Field(default_factory=dict)
    samples: SamplesSpec | None = None
    designs: dict[str, Literal["baseline"] | DesignSpec] | None = None
    metrics: dict[str, str | MetricSpec] = Field(default_factory=dict)
    events: dict[str, str] | None = None
    timeout_s: float | None = Field(default=None, gt=0)


# --- metrics and events ----------------------------------------------------------------
@dataclass(frozen=True)
class Metric:
    """One column of results: read from a point's summary.json."""

    name: str
    path: str
    reduce: str | None = None


_COMMON = {
    "peak_attitude_deg": ("satellites[*].max_abs_deg.*", "max"),
    "peak_attitude_last_half_deg": ("satellites[*].max_abs_deg_last_half.*", "max"),
    "min_strain": ("tethers[*].strain.min", "min"),
    "max_strain": ("tethers[*].strain.max", "max"),
    "min_spin_margin": ("tethers[*].spin_margin_min", "min"),
    "final_spin_rate": ("tethers[*].spin_rate.final", "min"),
}


def _default_metrics(command: str) -> tuple[Metric, ...]:
    prefix = "metrics.optimal." if command == "solve" else "metrics."
    metrics = [Metric(name, prefix + path, reduce) for name, (path, reduce) in _COMMON.items()]
    if command == "solve":
        metrics += [
            Metric("objective", "objective.weighted_total.optimal"),
            Metric("baseline_objective", "objective.weighted_total.baseline"),
            Metric("duration_orbits", "duration_orbits.optimal"),
            Metric("ipopt_iterations", "ipopt.iterations"),
            Metric("wall_time_s", "timing_s.total_s"),
        ]
    else:
        metrics.append(Metric("wall_time_s", "wall_time_s"))
    return tuple(metrics)


DEFAULT_METRICS = {command: _default_metrics(command) for command in ("simulate", "replay")}
DEFAULT_METRICS["solve"] = _default_metrics("solve")
DEFAULT_EVENTS = {
    "simulate": {
        "failed": "status != success",
        "slack": "min_strain < 0",
        "spin_lost": "min_spin_margin < 0",
    },
    "solve": {
        "not_optimal": "status != optimal",
        "slack": "min_strain < 0",
        "spin_lost": "min_spin_margin < 0",
    },
}
DEFAULT_EVENTS["replay"] = DEFAULT_EVENTS["simulate"]

_OPERATORS = {
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
}
_CONDITION = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|==|!=|<|>)\s*(\S+)\s*$")


@dataclass(frozen=True)
class Event:
    """``metric OP value``: e.g. ``min_strain < 0`` (a tether went slack). A point whose
    metric is missing (it failed before writing one) is counted by ``status`` only."""

    name: str
    metric: str
    operator: str
    value: float | str

    def holds(self, row: dict) -> bool:
        value = row.get(self.metric)
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return self.metric == "status"
        if isinstance(self.value, str) != isinstance(value, str):
            return False
        return bool(_OPERATORS[self.operator](value, self.value))

    @property
    def text(self) -> str:
        return f"{self.metric} {self.operator} {self.value}"


def parse_event(name: str, condition: str, columns: Sequence[str]) -> Event:
    """Read ``metric OP value``; ValueError names what is wrong."""
    match = _CONDITION.match(condition)
    if match is None:
        raise ValueError(f"{condition!r} is not 'metric OP value' (OP one of < <= > >= == !=)")
    metric, operator, text = match.groups()
    if metric not in columns:
        raise ValueError(
            f"{metric!r} is not a metric of this sweep (metrics: {', '.join(columns)})"
        )
    try:
        value: float | str = float(text)
    except ValueError:
        if operator not in ("==", "!="):
            raise ValueError(f"{text!r}: only == and != compare with a word") from None
        value = text
    return Event(name, metric, operator, value)


def _matches(node: Any, keys: list[str | int]) -> list[Any]:
    if not keys:
        return [node]
    key, rest = keys[0], keys[1:]
    if key == "*":
        children = (
            node.values() if isinstance(node, dict) else node if isinstance(node, list) else []
        )
        return [m for child in children for m in _matches(child, rest)]
    if isinstance(node, dict) and key in node:
        return _matches(node[key], rest)
    if isinstance(node, list) and isinstance(key, int) and key < len(node):
        return _matches(node[key], rest)
    return []


_REDUCE = {"max": max, "min": min, "sum": sum, "mean": lambda v: sum(v) / len(v)}


def metric_value(summary: dict, metric: Metric) -> Any:
    """The metric's value in a summary (None where the path is not there)."""
    found = [v for v in _matches(summary, split_key_path(metric.path)) if v is not None]
    if not found:
        return None
    if metric.reduce is None:
        return found[0]
    numbers = [float(v) for v in found if isinstance(v, int | float) and not isinstance(v, bool)]
    if not numbers:
        return None
    if metric.reduce == "max_abs":
        return max(abs(v) for v in numbers)
    return float(_REDUCE[metric.reduce](numbers))


# --- points ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepPoint:
    """One run of the sweep: its parameters (columns of the results) and the ``--set``
    assignments that make its problem from the base file."""

    index: int
    key: str
    design: str | None
    parameters: dict
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class Sweep:
    """A checked sweep file: everything :mod:`tssopt.sweep.runner` needs."""

    name: str
    description: str
    source: Path
    base: Path
    command: str
    fixed: tuple[str, ...]
    points: tuple[SweepPoint, ...]
    metrics: tuple[Metric, ...]
    events: tuple[Event, ...]
    designs: dict = field(default_factory=dict)  # label -> "baseline" | DesignSpec
    grid_keys: tuple[str, ...] = ()
    sample_keys: tuple[str, ...] = ()
    timeout_s: float | None = None

    @property
    def parameter_keys(self) -> tuple[str, ...]:
        return self.grid_keys + self.sample_keys

    def fingerprint(self) -> dict:
        """What makes two runs of this sweep the same sweep (for resuming)."""
        return {
            "base": str(self.base),
            "base_sha1": hashlib.sha1(self.base.read_bytes()).hexdigest(),
            "command": self.command,
            "set": list(self.fixed),
            "designs": {k: _design_text(v) for k, v in self.designs.items()},
        }


def _design_text(design) -> str:
    """A design's identity: where it comes from and the content of its files."""
    if design == BASELINE:
        return BASELINE
    if design.directory:
        files = [Path(design.directory) / name for name in ("profile.csv", "summary.json")]
        text = f"directory:{design.directory}"
    else:
        files = [Path(design.solve)]
        text = f"solve:{design.solve}"
    digest = hashlib.sha1()
    for path in files:
        digest.update(path.read_bytes() if path.exists() else b"")
    return f"{text}@{digest.hexdigest()[:12]}"


def _assignment(path: str, value: Any) -> str:
    return f"{path}={json.dumps(value)}"


def _point_key(command: str, design: str | None, overrides: Sequence[str]) -> str:
    text = json.dumps({"command": command, "design": design, "set": list(overrides)})
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def _value_at(data: Any, path: str) -> Any:
    node = data
    for key in split_key_path(path):
        if isinstance(key, int) and isinstance(node, list) and key < len(node):
            node = node[key]
        elif isinstance(key, str) and isinstance(node, dict) and key in node:
            node = node[key]
        else:
            return None
    return node


def _scaled(base_value: Any, factor: float) -> Any:
    if isinstance(base_value, list):
        return [_scaled(v, factor) for v in base_value]
    return _number(base_value) * factor


def _read_yaml(path: Path, what: str) -> dict:
    try:
        return read_mapping(path, repr(str(path)))
    except ProblemError as error:
        raise ProblemError([f"{what}: {line}" for line in error.problems]) from None


def _grid_points(spec: SweepSpec) -> list[dict]:
    axes = [
        (key, values.values() if isinstance(values, RangeSpec) else list(values))
        for key, values in spec.grid.items()
    ]
    return [
        dict(zip([k for k, _ in axes], combo, strict=True))
        for combo in itertools.product(*[v for _, v in axes])
    ]


def _sample_points(spec: SweepSpec, base_data: dict, problems: list) -> list[dict]:
    if spec.samples is None:
        return [{}]
    samples = spec.samples
    for key, distribution in samples.parameters.items():
        if distribution.relative and not _is_number_or_numbers(_value_at(base_data, key)):
            problems.append(
                f"samples.parameters.{key}: relative needs a number (or list of numbers) at "
                f"{key} in the base problem; it holds {_value_at(base_data, key)!r}"
            )
    if problems:
        return []
    points = []
    for i in range(samples.count):
        # One stream per sample: adding samples keeps the earlier ones (resumable).
        rng = np.random.default_rng([samples.seed, i])
        values = {}
        for key, distribution in samples.parameters.items():
            draw = distribution.draw(rng)
            values[key] = (
                _scaled(_value_at(base_data, key), draw) if distribution.relative else draw
            )
        points.append(values)
    return points


def _is_number_or_numbers(value: Any) -> bool:
    if isinstance(value, list):
        return bool(value) and all(_is_number_or_numbers(v) for v in value)
    try:
        _number(value)  # as problem files read them: PyYAML gives 1.0e8 as a string
    except ValueError:
        return False
    return True


def _metrics(spec: SweepSpec) -> tuple[Metric, ...]:
    metrics = list(DEFAULT_METRICS[spec.command])
    names = {m.name for m in metrics}
    for name, given in spec.metrics.items():
        metric = (
            Metric(name, given)
            if isinstance(given, str)
            else Metric(name, given.path, given.reduce)
        )
        if name in names:
            metrics = [metric if m.name == name else m for m in metrics]
        else:
            metrics.append(metric)
    return tuple(metrics)


def _events(spec: SweepSpec, metrics: Sequence[Metric], problems: list) -> tuple[Event, ...]:
    given = DEFAULT_EVENTS[spec.command] if spec.events is None else spec.events
    columns = ["status", "exit_code", *(m.name for m in metrics)]
    events = []
    for name, condition in given.items():
        try:
            events.append(parse_event(name, condition, columns))
        except ValueError as error:
            problems.append(f"events.{name}: {error}")
    return tuple(events)


DISTRIBUTIONS = TaggedUnion(
    "parameters", "distribution", ("uniform", "normal", "lognormal"), "a distribution"
)


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file, and validate the problem of every point.

    Raises
    ------
    ProblemError
        One message per mistake, each naming its key (``grid.X``, ``samples...``, or the
        first point whose problem is wrong, with that problem's key).
    """
    path = Path(path)
    data = _read_yaml(path, "sweep file")
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as error:
        raise ProblemError(pydantic_problems(error, DISTRIBUTIONS)) from None
    problems: list[str] = []
    base = (path.parent / spec.base).resolve()
    base_data = _read_yaml(base, f"base {spec.base}")
    for assignment in spec.set:
        try:
            apply_override(base_data, assignment)
        except ValueError as error:
            problems.append(f"set: {error}")
    for key in spec.grid:
        if key in (spec.samples.parameters if spec.samples else {}):
            problems.append(f"grid.{key}: also under samples.parameters; give it once")
        values = spec.grid[key]
        if isinstance(values, list) and not values:
            problems.append(f"grid.{key}: expected a non-empty list or a range")
    designs = _designs(spec, path, problems)
    metrics = _metrics(spec)
    events = _events(spec, metrics, problems)
    samples = _sample_points(spec, base_data, problems)
    if problems:
        raise ProblemError(problems)
    points = _points(spec, _grid_points(spec), samples, designs)
    _validate_points(base, points, spec, problems)
    if problems:
        raise ProblemError(problems)
    return Sweep(
        name=spec.name,
        description=spec.description.strip(),
        source=path.resolve(),
        base=base,
        command=spec.command,
        fixed=tuple(spec.set),
        points=tuple(points),
        metrics=metrics,
        events=events,
        designs=designs,
        grid_keys=tuple(spec.grid),
        sample_keys=tuple(spec.samples.parameters) if spec.samples else (),
        timeout_s=spec.timeout_s,
    )


def _designs(spec: SweepSpec, path: Path, problems: list) -> dict:
    if spec.command != "replay":
        if spec.designs is not None:
            problems.append(f"designs: only for command replay (this sweep runs {spec.command})")
        return {}
    if not spec.designs:
        problems.append(
            "designs: required for command replay (label: directory, solve or baseline)"
        )
        return {}
    designs = {}
    for label, design in spec.designs.items():
        if design == BASELINE:
            designs[label] = BASELINE
            continue
        source = design.directory or design.solve
        resolved = str((path.parent / source).resolve())
        if design.directory is not None:
            folder = Path(resolved)
            for name in ("profile.csv", "summary.json"):
                if not (folder / name).is_file():
                    problems.append(
                        f"designs.{label}.directory: {source!r} holds no {name} "
                        "(a tssopt solve output directory)"
                    )
            designs[label] = DesignSpec(directory=resolved)
        else:
            try:
                problem = load_problem(resolved)
            except ProblemError as error:
                problems += [f"designs.{label}.solve: {source}: {line}" for line in error.problems]
                continue
            if problem.optimize is None:
                problems.append(f"designs.{label}.solve: {source} has no optimize section")
            designs[label] = DesignSpec(solve=resolved)
    return designs


def _points(spec: SweepSpec, grid: list[dict], samples: list[dict], designs: dict) -> list:
    labels: list[str | None] = list(designs) or [None]
    points = []
    for grid_values, sample_values, label in itertools.product(grid, samples, labels):
        values = {**grid_values, **sample_values}
        overrides = (*spec.set, *(_assignment(k, v) for k, v in values.items()))
        # A one-element list (system.f of two bodies) is shown as its number.
        parameters = {
            k: v[0] if isinstance(v, list) and len(v) == 1 else v for k, v in values.items()
        }
        points.append(
            SweepPoint(
                index=len(points),
                key=_point_key(spec.command, label, overrides),
                design=label,
                parameters=copy.deepcopy(parameters),
                overrides=overrides,
            )
        )
    return points


def _validate_points(base: Path, points: Sequence[SweepPoint], spec: SweepSpec, problems: list):
    """Build every point's problem (solve: with its optimize section) before anything runs;
    report each distinct mistake once, with the first point that makes it."""
    seen: dict[str, int] = {}
    for point in points:
        try:
            problem = load_problem(base, point.overrides)
        except ProblemError as error:
            for line in error.problems:
                seen.setdefault(line, point.index)
            continue
        if spec.command == "solve" and problem.optimize is None:
            seen.setdefault("the base problem has no optimize section (command solve)", point.index)
    for line, index in seen.items():
        values = ", ".join(f"{k}={v!r}" for k, v in points[index].parameters.items())
        problems.append(f"point {index} ({values or 'base'}): {line}")
