"""Physical and nondimensional parameters of a linear tethered-satellite array.

This is the only module that knows SI units. Everything else in tssopt works in the
nondimensional form of Kumar & Yasaka (2005):

- lengths in units of the reference length ``L_ref = sqrt(Ix1 / m2)`` [m],
- masses in units of the mass ``m2`` of satellite 2 [kg],
- moments of inertia in units of ``m2 L_ref**2 = Ix1`` [kg m²],
- forces in units of ``m2 L_ref Ω²`` [N] (Ω the mean motion of the orbit),
- time replaced by the true anomaly θ [rad]; rates are ``d/dθ``.

In that form the tether stiffness is ``C_j = EA_j / (m2 L_ref Ω²)`` and the mass and
inertia ratios are the paper's ``f_i = m1 / m_{i+1}`` and ``g_i = Ix1 / Ix_{i+1}``
(i = 1 .. n-1); the inertia shape of satellite i is ``K_i1 = (Ix - Iy) / Iz`` and
``K_i2 = (Ix - Iz) / Iy``.

Satellites are numbered 1..n along the line; tether j joins satellites j and j+1. In
Python, arrays are indexed from 0 (satellite i is row ``i - 1``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "EARTH_MU",
    "EARTH_RADIUS",
    "TWO_PI",
    "PhysicalParameters",
    "ReferenceScales",
    "SystemParameters",
    "default_attachments",
    "inertias_from_shape",
    "mean_motion_from_altitude",
    "shape_from_inertias",
    "shape_problems",
    "table1_physical",
]

EARTH_MU = 3.986004418e14
"""Earth's gravitational parameter GM [m³/s²] (WGS-84)."""

EARTH_RADIUS = 6_378_137.0
"""Earth's equatorial radius [m] (WGS-84)."""

TWO_PI = 2.0 * math.pi
"""Radians of true anomaly per orbit: θ [rad] = TWO_PI × orbits (the time unit of the files)."""


def mean_motion_from_altitude(
    altitude: float, *, eccentricity: float = 0.0, mu: float = EARTH_MU
) -> float:
    """Mean motion Ω [rad/s] of an orbit whose perigee is ``altitude`` [m] above Earth.

    The semi-major axis is ``a = (R_E + altitude) / (1 - e)``; ``Ω = sqrt(mu / a³)``.
    """
    if not altitude > -EARTH_RADIUS:
        raise ValueError(f"altitude = {altitude!r} m: must put the perigee above Earth's centre")
    _check_eccentricity(eccentricity, "eccentricity")
    semi_major_axis = (EARTH_RADIUS + altitude) / (1.0 - eccentricity)
    return math.sqrt(mu / semi_major_axis**3)


def inertias_from_shape(ix: float, k1: float, k2: float) -> tuple[float, float, float]:
    """Principal inertias (Ix, Iy, Iz) from Ix and the paper's shape ratios K1 and K2.

    ``K1 = (Ix - Iy)/Iz`` and ``K2 = (Ix - Iz)/Iy`` (Nomenclature).

    Solving the two definitions for Iy and Iz gives
    ``Iy = Ix (1 - K1) / (1 - K1 K2)`` and ``Iz = Ix (1 - K2) / (1 - K1 K2)``.

    Raises
    ------
    ValueError
        If (K1, K2) does not describe a rigid body (see :func:`shape_problems`).
    """
    problems = shape_problems(k1, k2)
    if problems:
        raise ValueError("; ".join(problems))
    denominator = 1.0 - k1 * k2
    return ix, ix * (1.0 - k1) / denominator, ix * (1.0 - k2) / denominator


def shape_problems(k1: float, k2: float) -> list[str]:
    """Why (K1, K2) is not the inertia shape of a rigid body (empty list if it is).

    With Ix = 1, Iy = (1 - K1)/D and Iz = (1 - K2)/D, D = 1 - K1 K2. For -1 <= K < 1
    both are positive and the triangle inequalities hold: Ix <= Iy + Iz, Iy <= Ix + Iz
    and Iz <= Ix + Iy reduce to (1 - K1)(1 - K2) >= 0, (1 + K1)(1 - K2) >= 0 and
    (1 + K2)(1 - K1) >= 0. K = 1 gives a zero inertia (a rod) and K1 = K2 = -1 a zero Ix.
    """
    problems = []
    for name, value in (("K1", k1), ("K2", k2)):
        if not (math.isfinite(value) and -1.0 <= value < 1.0):
            problems.append(
                f"{name} = {value!r}: a rigid body (with no zero principal inertia) has "
                "-1 <= (Ix - Iy)/Iz < 1 and -1 <= (Ix - Iz)/Iy < 1"
            )
    if not problems and k1 * k2 >= 1.0:
        problems.append(f"K1 = {k1!r}, K2 = {k2!r}: give Ix = 0 relative to Iy and Iz")
    return problems


def shape_from_inertias(ix: float, iy: float, iz: float) -> tuple[float, float]:
    """The paper's (K1, K2) = ((Ix - Iy)/Iz, (Ix - Iz)/Iy) of one satellite."""
    return (ix - iy) / iz, (ix - iz) / iy


def default_attachments(n_bodies: int, offset: float | Sequence[float]) -> np.ndarray:
    """Attachment points on the facing sides of neighbouring satellites.

    Tether j is attached at ``(0, +r, 0)`` in the body frame of satellite j and at
    ``(0, -r, 0)`` in that of satellite j+1, where the body y axis is the one aligned
    with the tether (χ = φ = γ = 0). The centre distance of an aligned pair is then
    ``l_j = l_j0 (1 + ε_j) + 2 r`` (Kumar & Yasaka 2005, Fig. 2: Δl1 = l1 - 204 for
    l0 = 200, r̂ = 2). A middle satellite thus carries two attachment points, one facing
    each neighbour; the paper's rule ``b_ij = (-1)^i r`` would put both on one spot.

    The paper measures b along the axis pointing from satellite j+1 towards satellite j
    (its eq. 4 reads ``l = l0(1+ε) - b_11 + b_21`` with ``b_11 = -r``, ``b_21 = +r``);
    tssopt's y axis points from satellite j towards j+1, so ``b_tssopt = -b_paper``.

    Parameters
    ----------
    n_bodies : int
        Number of satellites n >= 2.
    offset : float or sequence of float
        Radial offset r̂ (nondimensional, or metres when used by the physical layer):
        one value for every tether end, or one per tether.

    Returns
    -------
    numpy.ndarray, shape (n_bodies - 1, 2, 3)
        ``[j, 0]`` is the point of tether j+1 on satellite j+1 (Python indices from 0),
        ``[j, 1]`` the point on satellite j+2, each as body-frame (a, b, c).
    """
    n_tethers = n_bodies - 1
    radii = np.broadcast_to(np.asarray(offset, dtype=float), (n_tethers,))
    points = np.zeros((n_tethers, 2, 3))
    points[:, 0, 1] = radii
    points[:, 1, 1] = -radii
    return points


def _triangle_violation(inertia: Sequence[float]) -> bool:
    ix, iy, iz = inertia
    tolerance = 1e-12 * (ix + iy + iz)
    return ix > iy + iz + tolerance or iy > ix + iz + tolerance or iz > ix + iy + tolerance


def _check_eccentricity(value: float, name: str) -> None:
    if not (math.isfinite(value) and 0.0 <= value < 1.0):
        raise ValueError(f"{name} = {value!r}: must lie in [0, 1) for a closed Keplerian orbit")


def _as_tuple(values: Sequence[float] | np.ndarray, length: int, name: str) -> tuple[float, ...]:
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        array = np.full(length, float(array))
    if array.shape != (length,):
        raise ValueError(f"{name}: expected {length} values, got shape {array.shape}")
    return tuple(float(v) for v in array)


def _as_inertias(values, n_bodies: int, name: str) -> tuple[tuple[float, float, float], ...]:
    array = np.asarray(values, dtype=float)
    if array.shape == (3,):
        array = np.tile(array, (n_bodies, 1))
    if array.shape != (n_bodies, 3):
        raise ValueError(f"{name}: expected ({n_bodies}, 3) principal inertias, got {array.shape}")
    return tuple((float(a), float(b), float(c)) for a, b, c in array)


def _as_attachments(values, n_tethers: int, name: str) -> tuple:
    array = np.asarray(values, dtype=float)
    if array.shape != (n_tethers, 2, 3):
        raise ValueError(
            f"{name}: expected ({n_tethers}, 2, 3) body-frame attachment vectors, got {array.shape}"
        )
    return tuple(tuple(tuple(float(c) for c in end) for end in tether) for tether in array)


def _validate_bodies(masses, inertias, stiffness, attachments, eccentricity, names) -> None:
    mass_name, inertia_name, stiffness_name, attachment_name = names
    for i, mass in enumerate(masses, start=1):
        if not (math.isfinite(mass) and mass > 0.0):
            raise ValueError(f"{mass_name}[{i}] = {mass!r}: a satellite mass must be positive")
    for i, inertia in enumerate(inertias, start=1):
        if not all(math.isfinite(v) and v > 0.0 for v in inertia):
            raise ValueError(
                f"{inertia_name}[{i}] = {inertia!r}: principal inertias must be positive"
            )
        if _triangle_violation(inertia):
            raise ValueError(
                f"{inertia_name}[{i}] = {inertia!r}: violates the triangle inequality "
                "(each principal inertia must not exceed the sum of the other two)"
            )
    for j, value in enumerate(stiffness, start=1):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(
                f"{stiffness_name}[{j}] = {value!r}: tether stiffness must be positive"
            )
    for j, tether in enumerate(attachments, start=1):
        if not all(math.isfinite(c) for end in tether for c in end):
            raise ValueError(f"{attachment_name}[{j}] = {tether!r}: must be finite")
    _check_eccentricity(eccentricity, "eccentricity")


@dataclass(frozen=True, kw_only=True)
class SystemParameters:
    """Nondimensional parameters of an n-satellite linear array (Kumar & Yasaka 2005).

    Parameters
    ----------
    masses : sequence of float, length n
        Satellite masses m_i / m2 (so ``masses[1] == 1`` for a system defined by the
        paper's ratios: m1 = f1, m_{i+1} = f1 / f_i).
    inertias : sequence of (Ix, Iy, Iz), length n
        Principal moments of inertia of each satellite divided by m2 L_ref² = Ix1; x is
        the pitch axis (orbit normal when α = 0), y the axis aligned with the tether.
    stiffness : sequence of float, length n - 1
        C_j = EA_j / (m2 L_ref Ω²) of each tether.
    attachments : array-like, shape (n - 1, 2, 3)
        Default body-frame attachment points (â, b̂, ĉ) of each tether end, in units of
        L_ref: ``[j][0]`` on satellite j, ``[j][1]`` on satellite j+1 (see
        :func:`default_attachments`). Offset control moves them at run time.
    eccentricity : float
        Orbital eccentricity e in [0, 1).
    """

    masses: tuple[float, ...]
    inertias: tuple[tuple[float, float, float], ...]
    stiffness: tuple[float, ...]
    attachments: tuple = field(repr=False)
    eccentricity: float = 0.0

    def __post_init__(self) -> None:
        n_bodies = len(np.atleast_1d(self.masses))
        if n_bodies < 2:
            raise ValueError(f"masses: a linear array needs at least 2 satellites, got {n_bodies}")
        object.__setattr__(self, "masses", _as_tuple(self.masses, n_bodies, "masses"))
        object.__setattr__(self, "inertias", _as_inertias(self.inertias, n_bodies, "inertias"))
        object.__setattr__(self, "stiffness", _as_tuple(self.stiffness, n_bodies - 1, "stiffness"))
        object.__setattr__(
            self, "attachments", _as_attachments(self.attachments, n_bodies - 1, "attachments")
        )
        object.__setattr__(self, "eccentricity", float(self.eccentricity))
        _validate_bodies(
            self.masses,
            self.inertias,
            self.stiffness,
            self.attachments,
            self.eccentricity,
            ("masses", "inertias", "stiffness", "attachments"),
        )

    @classmethod
    def from_ratios(
        cls,
        *,
        n_bodies: int,
        C: float | Sequence[float],
        f: float | Sequence[float] = 1.0,
        g: float | Sequence[float] = 1.0,
        K1: float | Sequence[float] = -0.5,
        K2: float | Sequence[float] = 0.3,
        offset: float | Sequence[float] = 2.0,
        eccentricity: float = 0.0,
    ) -> SystemParameters:
        """Build the parameters from the paper's ratios (its Nomenclature).

        Parameters
        ----------
        n_bodies : int
            Number of satellites n >= 2.
        C : float or sequence
            Tether stiffness EA / (m2 L_ref Ω²), one value or one per tether.
        f, g : float or sequence of length n - 1
            Mass ratios m1/m_{i+1} and pitch-inertia ratios Ix1/Ix_{i+1}.
        K1, K2 : float or sequence of length n
            Inertia shape (Ix - Iy)/Iz and (Ix - Iz)/Iy of each satellite.
        offset : float or sequence of length n - 1
            Radial attachment offset r̂ of each tether (both ends).
        eccentricity : float
            Orbital eccentricity e.
        """
        if not (isinstance(n_bodies, int | np.integer) and n_bodies >= 2):
            raise ValueError(f"n_bodies = {n_bodies!r}: must be an integer >= 2")
        f_values = np.asarray(_as_tuple(f, n_bodies - 1, "f"))
        g_values = np.asarray(_as_tuple(g, n_bodies - 1, "g"))
        for name, values in (("f", f_values), ("g", g_values)):
            for i, value in enumerate(values, start=1):
                if not (math.isfinite(value) and value > 0.0):
                    raise ValueError(f"{name}[{i}] = {value!r}: ratio must be positive")
        k1_values = _as_tuple(K1, n_bodies, "K1")
        k2_values = _as_tuple(K2, n_bodies, "K2")
        f1 = f_values[0]
        masses = np.concatenate(([f1], f1 / f_values))
        pitch_inertias = np.concatenate(([1.0], 1.0 / g_values))
        inertias = []
        for i, (ix, k1, k2) in enumerate(
            zip(pitch_inertias, k1_values, k2_values, strict=True), start=1
        ):
            problems = shape_problems(k1, k2)
            if problems:
                raise ValueError(f"satellite {i}: " + "; ".join(problems))
            inertias.append(inertias_from_shape(ix, k1, k2))
        return cls(
            masses=masses,
            inertias=inertias,
            stiffness=_as_tuple(C, n_bodies - 1, "C"),
            attachments=default_attachments(n_bodies, offset),
            eccentricity=eccentricity,
        )

    # --- shape -----------------------------------------------------------------------
    @property
    def n_bodies(self) -> int:
        """Number of satellites n."""
        return len(self.masses)

    @property
    def n_tethers(self) -> int:
        """Number of tethers n - 1."""
        return len(self.masses) - 1

    # --- the paper's ratios ----------------------------------------------------------
    @property
    def f(self) -> np.ndarray:
        """Mass ratios f_i = m1 / m_{i+1}, i = 1..n-1."""
        masses = np.asarray(self.masses)
        return masses[0] / masses[1:]

    @property
    def g(self) -> np.ndarray:
        """Pitch-inertia ratios g_i = Ix1 / Ix_{i+1}, i = 1..n-1."""
        ix = self.inertia_array[:, 0]
        return ix[0] / ix[1:]

    @property
    def K1(self) -> np.ndarray:
        """Inertia shape (Ix - Iy)/Iz of each satellite."""
        i = self.inertia_array
        return (i[:, 0] - i[:, 1]) / i[:, 2]

    @property
    def K2(self) -> np.ndarray:
        """Inertia shape (Ix - Iz)/Iy of each satellite."""
        i = self.inertia_array
        return (i[:, 0] - i[:, 2]) / i[:, 1]

    @property
    def inertia_array(self) -> np.ndarray:
        """Principal inertias as an (n, 3) array."""
        return np.asarray(self.inertias, dtype=float)

    @property
    def attachment_array(self) -> np.ndarray:
        """Default attachment points as an (n - 1, 2, 3) array."""
        return np.asarray(self.attachments, dtype=float).reshape(self.n_tethers, 2, 3)

    @property
    def offset_lengths(self) -> np.ndarray:
        """Geometric length ``|b_j| + |b_{j+1}|`` the attachments add to each tether, shape (n-1,).

        For the default facing-side attachments this is 2 r̂, the ``2|b̂_j|`` of eq. (17).
        """
        return np.linalg.norm(self.attachment_array, axis=2).sum(axis=1)

    def with_changes(self, **changes) -> SystemParameters:
        """A copy with some fields replaced (validated again)."""
        values = {
            "masses": self.masses,
            "inertias": self.inertias,
            "stiffness": self.stiffness,
            "attachments": self.attachments,
            "eccentricity": self.eccentricity,
        }
        values.update(changes)
        return SystemParameters(**values)

    def vector(self) -> np.ndarray:
        """The model's numeric parameter vector p (see :class:`tssopt.model.ParameterLayout`)."""
        return np.concatenate(
            (
                [self.eccentricity],
                self.stiffness,
                self.masses,
                self.inertia_array.reshape(-1),
            )
        )

    def to_physical(self, scales: ReferenceScales) -> PhysicalParameters:
        """Physical parameters for the given reference mass, length and mean motion."""
        return PhysicalParameters(
            masses=np.asarray(self.masses) * scales.mass,
            inertias=self.inertia_array * scales.inertia,
            EA=np.asarray(self.stiffness) * scales.force,
            attachments=self.attachment_array * scales.length,
            mean_motion=scales.rate,
            eccentricity=self.eccentricity,
        )

    def as_dict(self) -> dict:
        """A JSON-ready description, with the paper's ratios beside the raw values."""
        return {
            "n_bodies": self.n_bodies,
            "C": list(self.stiffness),
            "f": self.f.tolist(),
            "g": self.g.tolist(),
            "K1": self.K1.tolist(),
            "K2": self.K2.tolist(),
            "masses": list(self.masses),
            "inertias": [list(i) for i in self.inertias],
            "attachments": self.attachment_array.tolist(),
            "eccentricity": self.eccentricity,
        }


@dataclass(frozen=True, kw_only=True)
class ReferenceScales:
    """The units of the nondimensional form.

    Parameters
    ----------
    mass : float
        m2 [kg].
    length : float
        L_ref = sqrt(Ix1 / m2) [m].
    rate : float
        Mean motion Ω [rad/s].
    """

    mass: float
    length: float
    rate: float

    def __post_init__(self) -> None:
        for name in ("mass", "length", "rate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} = {value!r}: reference scale must be positive")

    @property
    def inertia(self) -> float:
        """m2 L_ref² [kg m²] (= Ix1)."""
        return self.mass * self.length**2

    @property
    def force(self) -> float:
        """m2 L_ref Ω² [N], the unit of tension and of the generalised force on l."""
        return self.mass * self.length * self.rate**2

    @property
    def speed(self) -> float:
        """L_ref Ω [m/s], the unit of a speed per unit of τ = Ω t (the offset mechanism's)."""
        return self.length * self.rate

    @property
    def power(self) -> float:
        """m2 L_ref² Ω³ [W]: tension times a speed (the reel's power)."""
        return self.force * self.speed

    @property
    def torque(self) -> float:
        """m2 L_ref² Ω² [N m]."""
        return self.inertia * self.rate**2

    @property
    def angular_momentum(self) -> float:
        """m2 L_ref² Ω [kg m²/s]."""
        return self.inertia * self.rate

    @property
    def orbital_period(self) -> float:
        """2π / Ω [s]."""
        return TWO_PI / self.rate


@dataclass(frozen=True, kw_only=True)
class PhysicalParameters:
    """Physical parameters of an n-satellite linear array (SI units).

    Parameters
    ----------
    masses : sequence of float, length n
        Satellite masses [kg].
    inertias : array-like, shape (n, 3) or (3,)
        Principal moments of inertia (Ix, Iy, Iz) [kg m²] of each satellite.
    EA : float or sequence of float
        Axial rigidity of each tether [N].
    attachments : array-like, shape (n - 1, 2, 3)
        Body-frame attachment vectors of each tether end [m] (see
        :func:`default_attachments`, which builds them from a radial offset).
    mean_motion : float
        Mean motion Ω of the orbit [rad/s] (see :func:`mean_motion_from_altitude`).
    eccentricity : float
        Orbital eccentricity in [0, 1).
    """

    masses: tuple[float, ...]
    inertias: tuple[tuple[float, float, float], ...]
    EA: tuple[float, ...]
    attachments: tuple = field(repr=False)
    mean_motion: float
    eccentricity: float = 0.0

    def __post_init__(self) -> None:
        n_bodies = len(np.atleast_1d(self.masses))
        if n_bodies < 2:
            raise ValueError(f"masses: a linear array needs at least 2 satellites, got {n_bodies}")
        object.__setattr__(self, "masses", _as_tuple(self.masses, n_bodies, "masses"))
        object.__setattr__(self, "inertias", _as_inertias(self.inertias, n_bodies, "inertias"))
        object.__setattr__(self, "EA", _as_tuple(self.EA, n_bodies - 1, "EA"))
        object.__setattr__(
            self, "attachments", _as_attachments(self.attachments, n_bodies - 1, "attachments")
        )
        object.__setattr__(self, "mean_motion", float(self.mean_motion))
        object.__setattr__(self, "eccentricity", float(self.eccentricity))
        _validate_bodies(
            self.masses,
            self.inertias,
            self.EA,
            self.attachments,
            self.eccentricity,
            ("masses [kg]", "inertias [kg m2]", "EA [N]", "attachments [m]"),
        )
        if not (math.isfinite(self.mean_motion) and self.mean_motion > 0.0):
            raise ValueError(f"mean_motion = {self.mean_motion!r} rad/s: must be positive")

    @property
    def n_bodies(self) -> int:
        """Number of satellites n."""
        return len(self.masses)

    @property
    def scales(self) -> ReferenceScales:
        """Reference scales: m2, L_ref = sqrt(Ix1 / m2) and Ω."""
        m2 = self.masses[1]
        ix1 = self.inertias[0][0]
        return ReferenceScales(mass=m2, length=math.sqrt(ix1 / m2), rate=self.mean_motion)

    def to_nondimensional(self) -> SystemParameters:
        """The nondimensional parameters (C, mass and inertia ratios, r̂) of the paper."""
        s = self.scales
        return SystemParameters(
            masses=np.asarray(self.masses) / s.mass,
            inertias=np.asarray(self.inertias) / s.inertia,
            stiffness=np.asarray(self.EA) / s.force,
            attachments=np.asarray(self.attachments) / s.length,
            eccentricity=self.eccentricity,
        )

    def as_dict(self) -> dict:
        """A JSON-ready description in SI units."""
        s = self.scales
        return {
            "masses_kg": list(self.masses),
            "inertias_kg_m2": [list(i) for i in self.inertias],
            "EA_N": list(self.EA),
            "attachments_m": np.asarray(self.attachments).tolist(),
            "mean_motion_rad_s": self.mean_motion,
            "eccentricity": self.eccentricity,
            "reference_length_m": s.length,
            "reference_mass_kg": s.mass,
            "orbital_period_s": s.orbital_period,
        }


def table1_physical(n_bodies: int = 2, *, eccentricity: float = 0.0) -> PhysicalParameters:
    """The physical system of the paper's Table 1.

    Ix1 = 500 kg m², m2 = 25 kg, Ω = 0.0011 rad/s, radial offset r_b = 9 m,
    EA = 1.4e4 N; equal satellites (f = g = 1) with K1 = -0.5 and K2 = 0.3.
    Nondimensionally this is C ≈ 1.03e8 and r̂ ≈ 2.01 (the paper rounds to 1e8 and 2).
    """
    inertia = inertias_from_shape(500.0, -0.5, 0.3)
    return PhysicalParameters(
        masses=[25.0] * n_bodies,
        inertias=[inertia] * n_bodies,
        EA=1.4e4,
        attachments=default_attachments(n_bodies, 9.0),
        mean_motion=0.0011,
        eccentricity=eccentricity,
    )
