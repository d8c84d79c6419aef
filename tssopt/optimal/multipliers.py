"""IPOPT's multipliers of one optimum, carried to the next refinement round's mesh.

A multiplier of a collocation NLP approximates a continuous function of the place s in
the window times the row's quadrature weight (Radau collocation: the costate p(s) times
the point's weight for a collocation equation, p(s) itself for a continuity condition,
the density of a path constraint's multiplier times the point's h·w for a path
constraint). Divided by that weight, and by the row's scaling, it is a density that does
not depend on the mesh: :class:`Multipliers` keeps those densities, per group and
component, and :func:`multipliers_on` interpolates them at another mesh's rows and
multiplies by their weights. IPOPT then starts a warm-started round from the last
optimum's duals as well as its (replayed) primal point, instead of estimating the
constraint multipliers by least squares and setting every bound multiplier to one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Multipliers", "PlaceKeys", "multipliers_on"]


@dataclass(frozen=True)
class PlaceKeys:
    """What each entry of an NLP vector (the constraint rows, or the variables) stands for.

    ``group`` names the equation or variable block, ``component`` the entry within it,
    ``place`` is the point's place s in the window [0, 1] (0 for a scalar) and
    ``weight`` what the entry's multiplier is of its density: the point's quadrature
    weight (or h) times the row's or variable's scaling.
    """

    group: np.ndarray  # str
    component: np.ndarray  # int
    place: np.ndarray
    weight: np.ndarray

    def __len__(self) -> int:
        return self.place.size

    def series(self) -> dict[tuple[str, int], np.ndarray]:
        """Indices of every (group, component), in their order in the vector."""
        if not len(self):
            return {}
        names, group = np.unique(self.group.astype(str), return_inverse=True)
        width = int(self.component.max(initial=0)) + 1
        code = group.ravel() * width + self.component
        order = np.argsort(code, kind="stable")
        codes, firsts = np.unique(code[order], return_index=True)
        return {
            (str(names[c // width]), int(c % width)): rows
            for c, rows in zip(codes, np.split(order, firsts[1:]), strict=True)
        }


@dataclass(frozen=True)
class Multipliers:
    """One optimum's constraint and bound multipliers as densities over the window.

    Each of ``constraints`` and ``bounds`` maps (group, component) to (places, densities),
    sorted by place.
    """

    constraints: dict
    bounds: dict

    @classmethod
    def of(cls, rows: PlaceKeys, lam_g, variables: PlaceKeys, lam_x) -> Multipliers:
        """From IPOPT's ``lam_g`` and ``lam_x`` on the rows and variables so described."""
        return cls(_densities(rows, lam_g), _densities(variables, lam_x))


def _densities(keys: PlaceKeys, values) -> dict:
    values = np.asarray(values, dtype=float).ravel()
    densities = {}
    for key, index in keys.series().items():
        order = np.argsort(keys.place[index], kind="stable")
        index = index[order]
        densities[key] = (keys.place[index], values[index] / keys.weight[index])
    return densities


def multipliers_on(multipliers: Multipliers, rows: PlaceKeys, variables: PlaceKeys):
    """(lam_g0, lam_x0) for another mesh's rows and variables.

    Each density is interpolated linearly in s (held beyond its first and last place);
    an entry whose group and component the old optimum did not have (a new damping
    condition, say) starts at zero.
    """
    return _on(multipliers.constraints, rows), _on(multipliers.bounds, variables)


def _on(densities: dict, keys: PlaceKeys) -> np.ndarray:
    values = np.zeros(len(keys))
    for key, index in keys.series().items():
        if key in densities:
            places, density = densities[key]
            values[index] = keys.weight[index] * np.interp(keys.place[index], places, density)
    return values
