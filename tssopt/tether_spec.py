"""A problem file's tethers with mass: density, material, whole length, reel, model.

:func:`tether_system` turns the keys of ``system`` (``tether_density``, ``tether_length``,
``tether_damping``, ``reel``; or in SI units ``system.physical.tether_density`` [kg/m],
``material`` {E, density, diameter}, ``tether_length`` [m], ``tether_damping_s`` [s]) and
of ``model`` (``tether``, ``elements``, ``formulation``) into the system a problem
simulates and designs, and the system with the tethers' mass (for a file that states a
density but asks for the massless model, the one its design can be verified on).
Every mistake is one line naming the key (:class:`tssopt.schema.ProblemError`).
"""

from __future__ import annotations

import math

import numpy as np

from tssopt.laws import ConstantLength, PiecewiseCubicLaw, SineLaw, TableLaw
from tssopt.params import ReferenceScales, SystemParameters

__all__ = [
    "DEFAULT_AXIAL",
    "DEFAULT_DAMPING_S",
    "DEFAULT_ELEMENTS",
    "DEFAULT_MODES",
    "DEFAULT_TETHER",
    "MaterialTether",
    "largest_length",
    "material_tether",
    "tether_system",
]

DEFAULT_TETHER = "beads"
"""The representation of a tether with mass when ``model.tether`` is not stated."""

DEFAULT_MODES = 2
"""Modes across the line (each way) of ``model.tether: modes`` when none are stated."""

DEFAULT_AXIAL = 2
"""Of them, along the line too (the tension's distribution along a spinning tether)."""

DEFAULT_ELEMENTS = 8
"""Elements of a tether with mass when ``model.elements`` is not stated: the first
transverse frequency within 1 % of the continuous string's (tests/test_tether_mass.py:
1.6 % with 6, 0.07 % with 48) at a cost that the designs can carry (docs/model.md)."""

DEFAULT_DAMPING_S = 0.05
"""The Kelvin-Voigt damping time [s] of a tether with mass when none is stated: a loss of
1.5 % of critical at the 0.1 Hz of Fig. 5's tether mode, as synthetic-fibre lines have, and
enough to keep the beads' own axial modes (~4 Hz) from ringing (nine times fewer IDAS
steps on Fig. 5's retrieval, the same motion to 1e-5)."""


class MaterialTether:
    """EA and λ of a solid round line: A = π d²/4, EA = E A, λ = ρ A (SI units)."""

    def __init__(self, modulus: float, density: float, diameter: float):
        self.modulus, self.density, self.diameter = modulus, density, diameter
        self.area = math.pi * diameter**2 / 4

    @property
    def rigidity(self) -> float:
        """EA [N]."""
        return self.modulus * self.area

    @property
    def linear_density(self) -> float:
        """λ [kg/m]."""
        return self.density * self.area

    def echo(self) -> dict:
        return {
            "E_Pa": self.modulus,
            "density_kg_m3": self.density,
            "diameter_m": self.diameter,
            "area_m2": self.area,
            "EA_N": self.rigidity,
            "tether_density_kg_m": self.linear_density,
        }


def material_tether(spec) -> MaterialTether | None:
    """The ``system.physical.material`` section as a :class:`MaterialTether` (or None)."""
    physical = spec.system.physical
    if physical is None or physical.material is None:
        return None
    material = physical.material
    return MaterialTether(material.E, material.density, material.diameter)


def largest_length(law) -> float:
    """The largest unstretched length a length law commands (its whole tether, if the reel
    is full at its shortest and empty at its longest)."""
    if isinstance(law, ConstantLength):
        return law.length
    if isinstance(law, SineLaw):
        return max(law.start_length, law.final_length)
    if isinstance(law, TableLaw | PiecewiseCubicLaw):
        return float(np.max(law.length))
    raise TypeError(f"{type(law).__name__}: no largest length")


def _per_tether(values, count: int, key: str, problems: list):
    if values is None:
        return None
    values = tuple(values)
    if len(values) == 1:
        return values * count
    if len(values) != count:
        problems.append(f"{key}: expected 1 or {count} values (one per tether), got {len(values)}")
        return None
    return values


def tether_system(
    spec,
    system: SystemParameters,
    scales: ReferenceScales,
    laws: tuple,
    problems: list,
) -> tuple[SystemParameters, SystemParameters | None]:
    """(the system simulated and designed, the system with the tethers' mass or None).

    ``scales`` converts the SI keys (the problem's own scales, or Table 1's for a
    nondimensional file that states none, as for its other echoes).
    """
    count = system.n_tethers
    physical = spec.system.physical
    model = spec.model
    density, length, damping = _nondimensional(spec, count, scales, problems)
    reel = _per_tether(spec.system.reel, count, "system.reel", problems)
    elements = _per_tether(model.elements, count, "model.elements", problems)
    stated = density is not None and any(value > 0 for value in density)
    if model.tether in ("beads", "modes") and not stated:
        key = "system.physical.tether_density" if physical is not None else "system.tether_density"
        problems.append(
            f"model.tether: {model.tether!r} models a tether's mass; state it ({key}"
            + (" or system.physical.material)" if physical is not None else ")")
        )
    representation = model.tether if model.tether in ("beads", "modes") else DEFAULT_TETHER
    if representation != "modes" and (model.modes is not None or model.axial_modes is not None):
        problems.append("model.modes, model.axial_modes: only with model.tether: modes")
    if representation == "modes" and elements is not None:
        problems.append("model.elements: only with model.tether: beads (modes: model.modes)")
    count_modes = model.modes if model.modes is not None else DEFAULT_MODES
    axial = model.axial_modes if model.axial_modes is not None else min(DEFAULT_AXIAL, count_modes)
    if representation == "modes" and axial > count_modes:
        problems.append(f"model.axial_modes: {axial} of {count_modes} modes; at most model.modes")
    if model.formulation == "chain" and stated and model.tether != "massless":
        problems.append(
            "model.formulation: 'chain' has massless tethers; a tether with mass needs "
            "'nodes' or 'auto' (or model.tether: massless)"
        )
    if problems:
        return system, None
    whole = length or tuple(largest_length(law) for law in laws)
    short = [j for j in range(count) if whole[j] < largest_length(laws[j]) * (1 - 1e-12)]
    for j in short:
        key = "system.physical.tether_length" if physical is not None else "system.tether_length"
        unit = scales.length if physical is not None else 1.0
        problems.append(
            f"{key}: tether {j + 1} is {whole[j] * unit:.6g} long but its law deploys "
            f"{largest_length(laws[j]) * unit:.6g}"
        )
    if problems:
        return system, None
    fields = {"formulation": model.formulation}
    if reel is not None:
        fields["reel"] = reel
    massive = None
    if stated:
        if representation == "modes":
            fields.update(representation="modes", axial_modes=axial)
            counts = (count_modes,) * count
        else:
            counts = elements or (DEFAULT_ELEMENTS,) * count
        massive = system.with_changes(
            tether_density=density,
            tether_length=whole,
            tether_damping=damping if damping is not None else DEFAULT_DAMPING_S * scales.rate,
            elements=counts,
            **fields,
        )
    if massive is not None and model.tether != "massless":
        return massive, massive
    if massive is None and elements is not None and any(value != 1 for value in elements):
        problems.append("model.elements: a massless tether is one element (state a density)")
        return system, None
    # Massless with a density stated: the elements size the tether a design is verified on.
    return system.with_changes(**fields), massive


def _nondimensional(spec, count: int, scales: ReferenceScales, problems: list):
    """(λ, whole length, damping time) per tether from either the SI or the ratio keys."""
    physical = spec.system.physical
    nondimensional = spec.system
    if physical is not None:
        for key in ("tether_density", "tether_length", "tether_damping"):
            if getattr(nondimensional, key) is not None:
                problems.append(
                    f"system.{key}: not allowed together with system.physical (give "
                    f"system.physical.{key}{'_s' if key == 'tether_damping' else ''})"
                )
        if physical.material is not None and physical.tether_density is not None:
            problems.append(
                "system.physical.tether_density: not allowed together with "
                "system.physical.material (λ = ρ π d²/4 follows from it)"
            )
        material = material_tether(spec)
        density_si = (material.linear_density,) if material else physical.tether_density
        density = _per_tether(density_si, count, "system.physical.tether_density", problems)
        length = _per_tether(
            physical.tether_length, count, "system.physical.tether_length", problems
        )
        damping = _per_tether(
            physical.tether_damping_s, count, "system.physical.tether_damping_s", problems
        )
        return (
            None if density is None else tuple(v * scales.length / scales.mass for v in density),
            None if length is None else tuple(v / scales.length for v in length),
            None if damping is None else tuple(v * scales.rate for v in damping),
        )
    return (
        _per_tether(nondimensional.tether_density, count, "system.tether_density", problems),
        _per_tether(nondimensional.tether_length, count, "system.tether_length", problems),
        _per_tether(nondimensional.tether_damping, count, "system.tether_damping", problems),
    )
