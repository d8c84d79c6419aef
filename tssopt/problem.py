"""Problem files: a tethered array and a manoeuvre described in YAML, validated.

A problem file (see ``problems/*.yaml`` and ``docs/problem-files.md``) names the system
(in the paper's nondimensional ratios, or in SI units under ``system.physical``), the
orbit, the initial spin, one deployment law per tether, the control gains of eq. (17)
and the simulation settings. :func:`load_problem` reads it, applies ``--set``
overrides and returns a :class:`Problem`, or raises :class:`ProblemError` with one line
per mistake, each naming the key path, the value and what is allowed.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from tssopt.control import OFFSET_GAINS
from tssopt.equilibrium import AttitudeRates, initial_state
from tssopt.inputs import Inputs, control_gains, feedback_inputs
from tssopt.laws import ConstantLength, PiecewiseCubicLaw, ReeledLaw, SineLaw, TableLaw
from tssopt.ocp_settings import OcpSettings, settings_from_spec
from tssopt.params import (
    TWO_PI,
    PhysicalParameters,
    ReferenceScales,
    SystemParameters,
    default_attachments,
    shape_problems,
    table1_physical,
)
from tssopt.schema import (
    ConstantSpec,
    ProblemError,
    ProblemSpec,
    SineSpec,
    TableSpec,
    format_path,
    pydantic_problems,
)
from tssopt.simulate import IntegratorOptions
from tssopt.tether_spec import MaterialTether, material_tether, tether_system

__all__ = [
    "Problem",
    "ProblemError",
    "apply_override",
    "load_problem",
    "parse_problem",
    "parse_yaml",
    "read_mapping",
    "split_key_path",
]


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
    separation_rate : str, float or tuple
        ``"law"`` (l_j' starts at the commanded l_j0'), ``"zero"``, or l_j' itself (one
        number for every tether, or one each: what a replay of a solved design starts at).
    separation_factor : float
        l_j' at the start over the law's (``initial.separation_factor``; 1: as commanded).
    theta_start : float
        Initial true anomaly [rad].
    orbits, samples_per_orbit : float, int
        Horizon and output density.
    options : IntegratorOptions
        Tolerances and method.
    spec : dict
        The file's content after overrides, as validated (for the echo).
    optimize : OcpSettings or None
        The ``optimize:`` section, translated and checked (``tssopt solve``).
    source : Path or None
        The file it came from.
    offset_time_constant : float
        The offset mechanism's lag T Ω (0: ideal), kept here too because offsets with
        every gain zero are fixed attachments, whose gains ``tssopt solve`` may free.
    massive_system : SystemParameters or None
        The system with its tethers' mass when the file states a density: ``system``
        itself (``model.tether: beads``, the default then) or, with ``model.tether:
        massless``, the system a massless design is verified on.
    material : MaterialTether or None
        ``system.physical.material``: the fibre EA and λ came from (echoed).
    """

    name: str
    description: str
    system: SystemParameters
    scales: ReferenceScales
    scales_assumed: bool
    inputs: Inputs
    spin_rate: float
    rates: AttitudeRates
    separation_rate: str | float | tuple
    theta_start: float
    orbits: float
    samples_per_orbit: int
    options: IntegratorOptions
    spec: dict = field(repr=False)
    separation_factor: float = 1.0
    source: Path | None = None
    optimize: OcpSettings | None = field(default=None, repr=False)
    base: Path | None = None
    offset_time_constant: float = 0.0
    massive_system: SystemParameters | None = field(default=None, repr=False)
    material: MaterialTether | None = field(default=None, repr=False)

    def theta(self) -> np.ndarray:
        """The sample true anomalies [rad] of the run."""
        count = max(2, round(self.orbits * self.samples_per_orbit) + 1)
        return self.theta_start + TWO_PI * np.linspace(0.0, self.orbits, count)

    def initial_state(self, separation_rates=None, system=None) -> np.ndarray:
        """x0 at θ_start: the equilibrium line on the local vertical, slightly excited.

        ``separation_rates`` (l_j' at the start) default to the file's
        ``initial.separation_rate``; ``system`` to the problem's (another model of it, such
        as :attr:`massive_system`).
        """
        lengths, rates = self.inputs.commanded_lengths(self.theta_start)
        if separation_rates is None:
            if self.separation_rate == "law":
                separation_rates = self.separation_factor * np.asarray(rates, dtype=float)
            elif self.separation_rate == "zero":
                separation_rates = 0.0
            else:  # stated: l_j' itself
                stated = np.asarray(self.separation_rate, dtype=float)
                separation_rates = self.separation_factor * np.broadcast_to(stated, np.shape(rates))
        return initial_state(
            self.system if system is None else system,
            spin_rate=self.spin_rate,
            unstretched_lengths=lengths,
            rates=self.rates,
            separation_rates=separation_rates,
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
                "offset": self._offset_echo(),
                "tension": getattr(self.inputs.tension, "gains", None),
            },
            "model": {
                "tether": "beads" if self.system.massive else "massless",
                "formulation": self.system.model_formulation,
                "elements": list(self.system.elements),
                "massive_system": None
                if self.massive_system is None or self.massive_system is self.system
                else self.massive_system.as_dict(),
            },
            "material": None if self.material is None else self.material.echo(),
            "physical_scales_assumed_table1": self.scales_assumed,
            "initial": {
                "spin_rate": self.spin_rate,
                "rates": vars(self.rates),
                "separation_rate": self.separation_rate,
                "separation_factor": self.separation_factor,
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

    def _offset_echo(self) -> dict | None:
        """The offset law as flown: gains, saturation (fraction of r̂) and lag (T Ω, and
        in seconds where the scales are the user's); None with fixed attachment points."""
        offsets = self.inputs.offsets
        gains = getattr(offsets, "gains", None)
        if gains is None:
            return None
        echo = {
            **gains,
            "saturation": offsets.saturation,
            "time_constant": self.offset_time_constant,
        }
        if not self.scales_assumed:
            echo["time_constant_s"] = self.offset_time_constant / self.scales.rate
        return echo


def _describe_law(law, metres_per_unit: float) -> dict:
    """A tether law in nondimensional units and in metres."""
    if isinstance(law, ReeledLaw):
        reel = {"rate_factor": law.rate_factor, "lag": law.lag}
        return {**_describe_law(law.law, metres_per_unit), "reel": reel}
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
    exact = isinstance(law, PiecewiseCubicLaw)
    theta = law.mesh if exact else law.theta
    words = {
        "law": "table",
        "points": int(theta.size),
        "orbits": [float(theta[0] / TWO_PI), float(theta[-1] / TWO_PI)],
        "length": [float(law.length[0]), float(law.length[-1])],
        "length_m": [
            float(law.length[0] * metres_per_unit),
            float(law.length[-1] * metres_per_unit),
        ],
    }
    if exact:
        words["exact"] = "piecewise cubic (profile.csv of tssopt solve)"
    return words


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
    data = read_mapping(path)
    problems = []
    for assignment in overrides:
        try:
            apply_override(data, assignment)
        except ValueError as error:
            problems.append(str(error))
    if problems:
        raise ProblemError(problems)
    return parse_problem(data, base=path.parent, source=path)


def read_mapping(path: Path, what: str = "the problem file") -> dict:
    """A YAML file whose top level is a mapping; ProblemError says why it is not."""
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise ProblemError([f"cannot read {what} ({error.strerror})"]) from None
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(error, "problem", None) or "invalid YAML"
        raise ProblemError([f"not valid YAML{where}: {problem}"]) from None
    if not isinstance(data, dict):
        raise ProblemError(["expected a mapping of keys at the top level"])
    return data


class _Loader(yaml.SafeLoader):
    """YAML with YAML 1.2's numbers: ``1e-6``, ``1.0e8`` and ``-2E3`` are floats, not strings."""


# PyYAML follows YAML 1.1, whose floats need a dot and a signed exponent: it reads 1e-6
# and 1.0e8 as strings.
# Most keys convert it anyway, but IPOPT's options (optimize.solver) are passed as written
# and a sweep's values are applied as they come, so `tol: 1e-7` was refused as "wrong type".
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def parse_yaml(text: str) -> Any:
    """The value of a YAML document, numbers read as YAML 1.2 reads them (``1e-6`` a float).

    Raises ``yaml.YAMLError`` as :func:`yaml.safe_load` does.
    """
    return yaml.load(text, Loader=_Loader)  # a SafeLoader: no arbitrary objects


_PATH_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def split_key_path(path: str) -> list[str | int]:
    """``tethers[0].to`` (or ``tethers.0.to``) as keys: ``['tethers', 0, 'to']``; ``*`` and
    ``[*]`` stay ``'*'`` (the wildcard of a sweep's metric paths)."""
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
    keys = split_key_path(path.strip())
    if not keys:
        raise ValueError(f"--set {assignment!r}: empty key path")
    try:
        value = parse_yaml(text)
    except yaml.YAMLError:
        raise ValueError(f"--set {path}: value {text!r} is not valid YAML") from None
    node: Any = data
    for depth, key in enumerate(keys[:-1]):
        here = format_path(keys[: depth + 1])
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
            raise ValueError(f"--set {path}: {format_path(keys)} does not exist")
    elif not isinstance(node, dict):
        raise ValueError(f"--set {path}: {format_path(keys[:-1])} is not a mapping")
    node[last] = value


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
        raise ProblemError(pydantic_problems(error)) from None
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
    gains = spec.control.offset
    controlled = any(getattr(gains, k) for k in OFFSET_GAINS)
    if system is not None and controlled and np.any(system.offset_lengths == 0):
        problems.append(
            "control.offset: offset control moves the attachment points at distance r̂ from "
            "the mass centre; it needs system.offset > 0"
        )
    time_constant = _time_constant(spec.control.offset, None if assumed else scales, problems)
    if problems or system is None:
        raise ProblemError(problems or ["system: invalid"])
    if len(laws) == 1:
        laws = laws * (n - 1)
    system, massive_system = tether_system(spec, system, scales, tuple(laws), problems)
    if problems:
        raise ProblemError(problems)
    laws = _reeled_laws(spec, laws, None if assumed else scales, problems)
    if problems:
        raise ProblemError(problems)
    inputs = _inputs(spec, system, tuple(laws), time_constant)
    optimize = None
    if spec.optimize is not None:
        optimize = settings_from_spec(
            spec.optimize,
            orbits=spec.simulate.orbits,
            start_gains=control_gains(inputs),
            base=base,
            scales=None if assumed else scales,
        )
        if optimize.verify_tether and massive_system is None:
            raise ProblemError(
                [
                    "optimize.verify_tether: true replays the design on the tethers with "
                    "their mass; state it (system.tether_density, or system.physical."
                    "tether_density or material)"
                ]
            )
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
        separation_rate=spec.initial.separation_rate
        if isinstance(spec.initial.separation_rate, str | float)
        else tuple(spec.initial.separation_rate),
        separation_factor=spec.initial.separation_factor,
        theta_start=TWO_PI * settings.start,
        orbits=settings.orbits,
        samples_per_orbit=settings.samples_per_orbit,
        options=options,
        spec=spec.model_dump(by_alias=True, exclude_none=True),
        source=source,
        optimize=optimize,
        base=base,
        offset_time_constant=time_constant,
        massive_system=massive_system,
        material=material_tether(spec),
    )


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
        material = material_tether(spec)
        if material is not None and p.EA is not None:
            problems.append(
                "system.physical.EA: not allowed together with system.physical.material "
                "(EA = E π d²/4 follows from it)"
            )
        elif material is None and p.EA is None:
            problems.append(
                "system.physical.EA: required key is missing (or give system.physical.material)"
            )
        stated = (material.rigidity,) if material is not None else p.EA
        rigidity = _broadcast(stated, n - 1, "system.physical.EA", "N per tether", problems)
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
        metric = f"{spec.column}_m"
        if unit != 1.0 and re.fullmatch(r"l0_\d+", spec.column) and metric in columns:
            problems.append(
                f"{where}.column: {spec.column!r} of {path.name} is nondimensional (L_ref, as "
                f"tssopt writes profile.csv); this problem's lengths are in metres: "
                f"column: {metric}"
            )
            return None
        exact = _exact_profile(columns, spec.column, theta)
        if exact is not None:  # a profile.csv of tssopt solve: its own piecewise cubic
            return exact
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


def _reeled_laws(spec: ProblemSpec, laws: list, scales, problems: list) -> list:
    """The laws as the reels follow them (``control.reel``: speed factor and lag), or as
    they are when the reels follow exactly."""
    reel = spec.control.reel
    if reel.lag is not None and reel.lag_s is not None:
        problems.append("control.reel: give lag or lag_s, not both")
        return laws
    lag = reel.lag or 0.0
    if reel.lag_s is not None:
        if scales is None:
            problems.append(
                "control.reel.lag_s: needs the problem's scales (system.physical or "
                "system.scales); or give lag (τΩ)"
            )
            return laws
        lag = reel.lag_s * scales.rate
    if reel.rate_factor == 1.0 and lag == 0.0:
        return laws
    start = TWO_PI * spec.simulate.start
    return [ReeledLaw(law=law, start=start, rate_factor=reel.rate_factor, lag=lag) for law in laws]


def _exact_profile(columns: dict, column: str, theta) -> PiecewiseCubicLaw | None:
    """The exact piecewise cubic of a ``tssopt solve`` profile.csv (l0_j, dl0_j, ddl0_j and
    dddl0_j, nondimensional, at its collocation points), or None for another table.

    An optimum is a cubic with constant jerk on each interval; replayed through the
    B-spline of its l0 column alone its rate is off (on a minimum-time retrieval enough to
    let the tether go slack, measured). A θ that two rows share (an interval's end and the
    next one's start) keeps the later row, whose jerk is the next interval's.
    """
    match = re.fullmatch(r"l0_(\d+)(_m)?", column)
    if match is None:
        return None
    names = [f"{prefix}l0_{match[1]}" for prefix in ("", "d", "dd", "ddd")]
    if not all(name in columns for name in names):
        return None
    last = theta.size - 1 - np.unique(theta[::-1], return_index=True)[1]  # later rows
    rows = np.sort(last)
    values = [np.asarray(columns[name], dtype=float)[rows] for name in names]
    return PiecewiseCubicLaw(
        mesh=np.asarray(theta, dtype=float)[rows],
        length=values[0],
        rate=values[1],
        acceleration=values[2],
        jerk=values[3][:-1],
    )


def _time_constant(offset, scales, problems: list) -> float:
    """The offset mechanism's lag T̂ = T Ω from either key (0: ideal mechanism)."""
    if offset.time_constant is not None and offset.time_constant_s is not None:
        problems.append("control.offset: give time_constant or time_constant_s, not both")
        return 0.0
    if offset.time_constant_s is not None:
        if scales is None:
            problems.append(
                "control.offset.time_constant_s: seconds need the problem's physical scales "
                "(system.physical or system.scales); or give time_constant (T Ω)"
            )
            return 0.0
        return float(offset.time_constant_s) * scales.rate
    return float(offset.time_constant or 0.0)


def _inputs(spec: ProblemSpec, system: SystemParameters, laws: tuple, time_constant) -> Inputs:
    gains = {**spec.control.offset.model_dump(), **spec.control.tension.model_dump()}
    return feedback_inputs(
        laws,
        gains,
        system,
        saturation=spec.control.offset.saturation,
        time_constant=time_constant,
        keep_zero_gains=False,
    )
