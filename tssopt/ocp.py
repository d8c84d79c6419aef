"""Optimal deployment and retrieval by direct collocation, solved by IPOPT through CasADi.

The transcription reuses the simulator's model: the dynamics are imposed in implicit
form ``M(q, θ) z = F(q, q', θ, u)`` (``TetherArrayModel.residual``) at the collocation
points of every mesh interval, with the accelerations z as NLP variables, so there is
no second copy of the equations and no inverse of M. The model input u is built by the
same laws as in simulation: the unstretched lengths come from the profile states, the
offsets and the tension force from the feedback laws of eq. (17) with their gains.

Variables (per collocation point, scaled by nominal values from the initial guess)
    the state in *relative* coordinates: χ_i = α_i - β_j in place of α_i (and χ_i' in
    place of α_i'), which keeps the small attitude angles as variables of their own
    rather than differences of two large ones; the accelerations z = q''; the profile
    states l_j0, l_j0', l_j0'' of every tether; per interval the jerk l_j0''' (constant);
    optionally the offset- and tension-control gains and the manoeuvre's duration.

Collocation is Legendre-Gauss-Radau (default; stiffly accurate, the end of an interval
is a collocation point) or Legendre, of configurable degree, with continuity of states
and profile across intervals imposed as equalities.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from tssopt.compiled import compile_function, jit_options, jit_workspace
from tssopt.laws import (
    Inputs,
    OffsetControl,
    PiecewiseCubicLaw,
    SineLaw,
    TensionControl,
)
from tssopt.model import Layout, build_model
from tssopt.params import SystemParameters

__all__ = [
    "OFFSET_GAINS",
    "TENSION_GAINS",
    "CollocationResult",
    "Manoeuvre",
    "Mesh",
    "OcpSettings",
    "solve_collocation",
]

TWO_PI = 2.0 * math.pi
OFFSET_GAINS = ("mu_alpha", "nu_alpha", "mu_phi", "nu_phi")
TENSION_GAINS = ("mu_l", "nu_l")
GAINS = OFFSET_GAINS + TENSION_GAINS
OBJECTIVE_TERMS = ("attitude", "peak", "residual", "effort", "offset_motion", "time", "spin")
ANGLES = ("chi", "phi", "gamma", "eta")
DEFAULT_GAIN_BOUNDS = {
    # Upper bounds ten times the paper's largest gains (Table 1: mu_alpha 0.2, nu_alpha 1,
    # mu_phi 0.05, nu_phi 5): stiffer feedback always helps in the model, so they stand for
    # the offset mechanism's authority and speed. The derivative gains keep a floor: the
    # stiff pitch and roll modes the feedback creates (100-500 rad/rad) must be damped
    # physically, not by the collocation scheme (an optimum with mu_phi = 0 relied on the
    # numerical damping of Radau collocation and rang on in re-simulation). State your
    # own in optimize.gains.
    "mu_alpha": (0.05, 2.0),
    "nu_alpha": (0.0, 10.0),
    "mu_phi": (0.01, 0.5),
    "nu_phi": (0.0, 50.0),
    "mu_l": (0.0, 100.0),
    "nu_l": (0.0, 100.0),
}


@dataclass(frozen=True, kw_only=True)
class OcpSettings:
    """What is optimised, under which constraints, on which mesh, with which solver.

    Every field is documented in ``docs/optimize.md`` (the ``optimize:`` section of a
    problem file). Rates and accelerations are per radian of true anomaly; angles in
    radians.
    """

    free_profile: bool = True
    free_offset_gains: bool = False
    free_tension_gains: bool = False
    free_duration: bool = False
    weights: Mapping[str, float] = field(default_factory=lambda: {"attitude": 1.0})
    attitude_weights: Mapping[str, float] = field(
        default_factory=lambda: dict.fromkeys(ANGLES, 1.0)
    )
    target_spin_rate: float | None = None
    min_strain: float | None = 1e-6
    min_tension: float | None = None
    spin_margin: float | None = 0.1
    max_rate: float | None = None
    max_acceleration: float | None = None
    max_jerk: float | None = None
    max_attitude: float | None = None
    initial_rate: float | str | None = "law"
    initial_acceleration: float | None = 0.0
    final_rate: float | None = 0.0
    final_acceleration: float | None = 0.0
    duration_bounds: tuple[float, float] = (0.01, 2.0)
    gain_bounds: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: dict(DEFAULT_GAIN_BOUNDS)
    )
    horizon: float | None = None
    intervals: int = 100
    degree: int = 3
    points: str = "radau"
    grading: str = "spin"
    refine_tolerance: float = 1e-4
    refine_rounds: int = 4
    max_intervals: int = 1500
    jit: bool = True
    ipopt: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = set(self.weights) - set(OBJECTIVE_TERMS)
        if unknown:
            raise ValueError(
                f"weights: unknown term(s) {', '.join(sorted(unknown))}; "
                f"allowed: {', '.join(OBJECTIVE_TERMS)}"
            )
        unknown = set(self.attitude_weights) - set(ANGLES)
        if unknown:
            raise ValueError(
                f"attitude_weights: unknown angle(s) {', '.join(sorted(unknown))}; "
                f"allowed: {', '.join(ANGLES)}"
            )
        if self.points not in ("radau", "legendre"):
            raise ValueError(f"points = {self.points!r}: must be radau or legendre")
        if self.grading not in ("uniform", "spin"):
            raise ValueError(f"grading = {self.grading!r}: must be uniform or spin")


@dataclass(frozen=True, kw_only=True)
class Manoeuvre:
    """The deployment or retrieval to optimise: lengths, window, gains, initial state.

    Attributes
    ----------
    system : SystemParameters
    start_lengths, final_lengths : numpy.ndarray
        l_s and l_f of every tether.
    theta_start : float
        Start of the window [rad]; the profile is free from there.
    duration : float
        Length of the manoeuvre [rad] (the sine law's 2πτ, or a guess if free).
    horizon : float
        Length of the window [rad], >= duration; after the manoeuvre the lengths hold.
    spin_rate : float
        β0' of the initial steady spin.
    initial_state : numpy.ndarray
        x0 with l_j' = the profile's initial rate.
    gains : dict
        Offset- and tension-control gains (fixed, or the initial guess of free ones).
    offset_radius : numpy.ndarray
        r̂ of every tether (offset control).
    initial_rates : numpy.ndarray
        l_j0'(θ_start) of the profile, equal to the initial separation rates l_j'.
    saturation : float
        Offset-control saturation (fraction of r̂).
    """

    system: SystemParameters
    start_lengths: np.ndarray
    final_lengths: np.ndarray
    theta_start: float
    duration: float
    horizon: float
    spin_rate: float
    initial_state: np.ndarray
    gains: Mapping[str, float]
    offset_radius: np.ndarray
    initial_rates: np.ndarray
    saturation: float = 0.9

    @property
    def n_tethers(self) -> int:
        return self.system.n_tethers

    def inputs(self, lengths: tuple, gains: Mapping[str, float]) -> Inputs:
        """Model inputs with the given length laws and the feedback of eq. (17)."""
        offsets = OffsetControl(
            **{k: gains[k] for k in OFFSET_GAINS},
            radius=tuple(self.offset_radius),
            saturation=self.saturation,
        )
        tension = TensionControl(
            mu_l=gains["mu_l"],
            nu_l=gains["nu_l"],
            offset_lengths=tuple(self.system.offset_lengths),
        )
        return Inputs(lengths=lengths, offsets=offsets, tension=tension)

    def sine_laws(self) -> tuple:
        """The paper's sine law over the manoeuvre, per tether (the baseline and guess)."""
        return tuple(
            SineLaw(
                start_length=float(s),
                final_length=float(f),
                duration=self.duration / TWO_PI,
                start=self.theta_start / TWO_PI,
            )
            for s, f in zip(self.start_lengths, self.final_lengths, strict=True)
        )


@dataclass(frozen=True)
class Mesh:
    """Interval breakpoints in the normalised window s ∈ [0, 1]; ``end`` is the manoeuvre's end."""

    breakpoints: np.ndarray
    end: int

    @property
    def intervals(self) -> int:
        return self.breakpoints.size - 1

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.breakpoints)


@dataclass
class CollocationResult:
    """One solve of the NLP on one mesh."""

    status: str
    success: bool
    iterations: int
    solve_time: float
    build_time: float
    mesh: Mesh
    duration: float
    gains: dict
    theta: np.ndarray  # all points (interval starts and collocation points), sorted
    states: np.ndarray  # physical x at ``theta``
    accelerations: np.ndarray  # at collocation points only, NaN elsewhere
    profile: np.ndarray  # (points, 3 n_tethers): l0, l0', l0'' per tether
    jerk: np.ndarray  # (intervals, n_tethers)
    objective: float
    objective_terms: dict
    constraint_margins: dict
    worst: dict
    variables: np.ndarray
    stats: dict
    interval_errors: np.ndarray | None = None

    def profile_laws(self) -> tuple:
        """The optimal length profile of every tether, exactly, for replay (the given laws
        when the profile was not free)."""
        if self.given_laws is not None:
            return self.given_laws
        mesh_theta = self.mesh_theta
        laws = []
        n_tethers = self.jerk.shape[1]
        starts = self.interval_start_index
        for j in range(n_tethers):
            length = self.profile[starts, 3 * j]
            rate = self.profile[starts, 3 * j + 1]
            acceleration = self.profile[starts, 3 * j + 2]
            laws.append(
                PiecewiseCubicLaw(
                    mesh=mesh_theta,
                    length=length,
                    rate=rate,
                    acceleration=acceleration,
                    jerk=self.jerk[:, j],
                )
            )
        return tuple(laws)

    mesh_theta: np.ndarray = field(default=None)
    given_laws: tuple | None = None
    interval_start_index: np.ndarray = field(default=None)


# --- the linear change to relative pitch ------------------------------------------------
def relative_coordinates(layout: Layout) -> np.ndarray:
    """T with y = T x: α_i -> χ_i = α_i - β_j(i) (and the same for the rates)."""
    transform = np.eye(layout.n_states)
    for i in range(layout.n_bodies):
        beta = layout.beta(layout.chi_tether(i))
        for offset in (0, layout.n_coordinates):
            transform[offset + layout.alpha(i), offset + beta] = -1.0
    return transform


def relative_state_names(layout: Layout) -> list[str]:
    """Names of the components of y = T x (chi_i, dchi_i in place of alpha_i, dalpha_i)."""
    return [name.replace("alpha", "chi") for name in layout.state_names]


def attitude_components(layout: Layout) -> list[tuple[int, str]]:
    """(index in y, angle name) of χ_i, φ_i, γ_i of every satellite and η_j of every tether."""
    components = []
    for i in range(layout.n_bodies):
        components += [(layout.alpha(i), "chi"), (layout.phi(i), "phi"), (layout.gamma(i), "gamma")]
    components += [(layout.eta(j), "eta") for j in range(layout.n_tethers)]
    return components


def error_line(error: Exception) -> str:
    """The last line of a (CasADi) error message, the one that says what failed."""
    lines = str(error).strip().splitlines()
    return lines[-1] if lines else type(error).__name__


# --- the per-point function --------------------------------------------------------------
def _point_function(manoeuvre: Manoeuvre, settings: OcpSettings) -> ca.Function:
    """At one collocation point: scaled residual, path-constraint values, integrands."""
    system = manoeuvre.system
    model = build_model(system.n_bodies)
    layout = model.layout
    nq, nt = layout.n_coordinates, layout.n_tethers
    transform = relative_coordinates(layout)
    inverse = np.linalg.inv(transform)
    theta = ca.SX.sym("theta")
    y = ca.SX.sym("y", layout.n_states)
    z = ca.SX.sym("z", nq)
    profile = ca.SX.sym("profile", 3 * nt)
    gains = ca.SX.sym("gains", len(GAINS))
    x = ca.mtimes(ca.DM(inverse), y)
    u, points = _inputs_expression(manoeuvre, layout, theta, x, profile, gains)
    p = ca.DM(system.vector())
    residual = model.residual(theta, x, u, p, z)
    outputs = model.outputs(theta, x, u, p)
    strain, tension_values = outputs[1], outputs[2]
    margin = settings.spin_margin if settings.spin_margin is not None else 0.0
    spin = []
    rates = []
    for j in range(nt):
        rate = x[layout.rate(layout.beta(j))]
        rates.append(rate)
        spin.append(rate**2 - 3 * (1 + margin) ** 2 * ca.cos(x[layout.beta(j)]) ** 2)
    angle_weight = {name: settings.attitude_weights.get(name, 0.0) for name in ANGLES}
    attitude = 0
    for index, name in attitude_components(layout):
        attitude += angle_weight[name] * y[index] ** 2
    # Offset motion: |d(a, c)/dθ|² along the motion, x' = (q', z).
    moving = ca.vertcat(*[ca.vertcat(pt[0][0], pt[0][2], pt[1][0], pt[1][2]) for pt in points])
    velocity = ca.vertcat(x[nq:], z)
    ydot = ca.mtimes(ca.DM(transform), velocity)
    offset_rate = ca.jtimes(moving, y, ydot)
    return ca.Function(
        "collocation_point",
        [theta, y, z, profile, gains],
        [
            residual,
            strain,
            tension_values,
            ca.vertcat(*spin),
            ca.vertcat(*rates),
            attitude,
            ca.sumsqr(offset_rate),
            ydot,
        ],
        ["theta", "y", "z", "profile", "gains"],
        ["residual", "strain", "tension", "spin", "rate", "attitude", "offset_motion", "ydot"],
    )


# --- mesh ------------------------------------------------------------------------------------
def initial_mesh(manoeuvre: Manoeuvre, settings: OcpSettings, guess_rate=None) -> Mesh:
    """Breakpoints over the window; with ``grading="spin"``, denser where β' is high."""
    end_fraction = manoeuvre.duration / manoeuvre.horizon
    total = settings.intervals
    hold = 0 if end_fraction >= 1 - 1e-12 else max(2, round(total * (1 - end_fraction) / 2))
    active = total - hold
    if settings.grading == "spin" and guess_rate is not None:
        theta_fraction, rate = guess_rate
        density = 1.0 + np.abs(rate) / max(np.median(np.abs(rate)), 1e-12)
        weight = np.concatenate(
            ([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(theta_fraction)))
        )
        inside = theta_fraction <= end_fraction + 1e-12
        target = np.linspace(0.0, weight[inside][-1], active + 1)
        manoeuvre_points = np.interp(target, weight[inside], theta_fraction[inside])
        manoeuvre_points[-1] = end_fraction
    else:
        manoeuvre_points = np.linspace(0.0, end_fraction, active + 1)
    hold_points = np.linspace(end_fraction, 1.0, hold + 1)[1:] if hold else np.zeros(0)
    breakpoints = np.concatenate((manoeuvre_points, hold_points))
    return Mesh(breakpoints=breakpoints, end=active)


# --- transcription ---------------------------------------------------------------------------
@dataclass
class _Layout:
    """Where each variable sits in the NLP vector w."""

    slices: dict
    size: int


def _add(slices, name, shape, offset):
    count = int(np.prod(shape))
    slices[name] = (slice(offset, offset + count), shape)
    return offset + count


def _sparse(rows, cols, values, shape) -> ca.DM:
    """A constant sparse matrix (duplicates summed) as a CasADi DM.

    Assembled in scipy and handed over as its compressed columns: ``ca.DM`` of a scipy
    matrix converts entry by entry (measured: 1.0 of the 1.3 s of a Fig. 5 transcription).
    """
    import scipy.sparse

    matrix = scipy.sparse.coo_matrix(
        (
            np.asarray(values, dtype=float),
            (np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)),
        ),
        shape=shape,
    ).tocsc()
    matrix.sum_duplicates()
    matrix.sort_indices()
    sparsity = ca.Sparsity(
        shape[0],
        shape[1],
        matrix.indptr.astype(np.int64).tolist(),
        matrix.indices.astype(np.int64).tolist(),
    )
    return ca.DM(sparsity, matrix.data.tolist())


def _pattern(nrow: int, ncol: int, rows, cols) -> tuple[ca.Sparsity, np.ndarray]:
    """Sparsity of the (row, col) entries and, for each entry, its nonzero index."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    keys = cols * nrow + rows
    unique = np.unique(keys)
    sparsity = ca.Sparsity.triplet(nrow, ncol, (unique % nrow).tolist(), (unique // nrow).tolist())
    return sparsity, np.searchsorted(unique, keys)


_SCALE_FIELDS = ("y", "z", "p", "u", "g", "T", "residual", "strain", "tension", "spin", "rate")


def scale_vector(nominal: dict, free_gains) -> np.ndarray:
    """The nominal values the NLP point functions read, in the order they read them."""
    parts = []
    for name in _SCALE_FIELDS:
        value = nominal[name]
        parts.append(np.atleast_1d(np.asarray(value, dtype=float)))
    return np.concatenate(parts)


_POINT_FUNCTIONS: dict = {}


def _point_key(manoeuvre, settings, free_gains) -> bytes:
    import pickle

    fields = (
        manoeuvre.system.vector().tobytes(),
        manoeuvre.system.attachment_array.tobytes(),
        manoeuvre.theta_start,
        manoeuvre.horizon,
        manoeuvre.offset_radius.tobytes(),
        manoeuvre.saturation,
        tuple(sorted(manoeuvre.gains.items())),
        tuple(free_gains),
        settings.free_duration,
        settings.min_tension is not None,
        settings.spin_margin,
        tuple(sorted(settings.attitude_weights.items())),
        settings.jit,
    )
    return pickle.dumps(fields)


def _nlp_point_function(manoeuvre, settings, free_gains):
    """The point function of the NLP on scaled variables, its Jacobian and Hessian.

    Inputs ``v`` (scaled): the point's y (relative coordinates), z, profile, the
    interval's jerk, the free gains and, if free, the duration; ``s`` the point's place
    in the normalised window; ``scales`` the nominal values (:func:`scale_vector`).
    Outputs, stacked: Θ y'/y_nom, Θ (l0', l0", jerk)/p_nom, the scaled residual
    M z - F, the taut and spin constraint values, and the integrands Θ·attitude,
    Θ·offset motion and Θ·Σ jerk² of the objective.

    Built once per manoeuvre and settings (the nominal values are an input, so every
    mesh of a refinement shares them) and, with ``settings.jit``, compiled to C:
    measured 12x faster Hessians than CasADi's interpreter for a 6 s compilation.
    """
    key = _point_key(manoeuvre, settings, free_gains)
    cached = _POINT_FUNCTIONS.get(key)
    if cached is not None:
        return cached
    layout = build_model(manoeuvre.system.n_bodies).layout
    nx, nq, nt = layout.n_states, layout.n_coordinates, layout.n_tethers
    ng, nT = len(free_gains), int(settings.free_duration)
    physics = _point_function(manoeuvre, settings)
    v = ca.SX.sym("v", nx + nq + 3 * nt + nt + ng + nT)
    s = ca.SX.sym("s")
    sizes = {"y": nx, "z": nq, "p": 3 * nt, "u": nt, "g": ng, "T": 1, "residual": nq}
    sizes.update(strain=1, tension=1, spin=1, rate=1)
    scales = ca.SX.sym("scales", sum(sizes[name] for name in _SCALE_FIELDS))
    nominal = dict(
        zip(
            _SCALE_FIELDS,
            ca.vertsplit(scales, np.cumsum([0] + [sizes[n] for n in _SCALE_FIELDS]).tolist()),
            strict=True,
        )
    )
    parts = ca.vertsplit(v, np.cumsum([0, nx, nq, 3 * nt, nt, ng, nT]).tolist())
    y_s, z_s, p_s, u_s, g_s = parts[:5]
    y = y_s * nominal["y"]
    z = z_s * nominal["z"]
    profile = p_s * nominal["p"]
    jerk = u_s * nominal["u"]
    gains = []
    for name in GAINS:
        if name in free_gains:
            k = free_gains.index(name)
            gains.append(g_s[k] * nominal["g"][k])
        else:
            gains.append(manoeuvre.gains[name])
    gains = ca.vertcat(*gains)
    window = parts[5][0] * nominal["T"] if nT else manoeuvre.horizon
    theta = manoeuvre.theta_start + s * window
    residual, strain, tension, spin, rate, attitude, motion, ydot = physics(
        theta, y, z, profile, gains
    )
    rates = []
    for j in range(nt):
        rates += [profile[3 * j + 1], profile[3 * j + 2], jerk[j]]
    taut = (
        tension / nominal["tension"]
        if settings.min_tension is not None
        else strain / nominal["strain"]
    )
    blocks = {
        "ydot": window * ydot / nominal["y"],
        "pdot": window * ca.vertcat(*rates) / nominal["p"],
        "residual": residual / nominal["residual"],
        "taut": taut,
        "spin": spin / nominal["spin"],
        "rate": rate / nominal["rate"],
        "attitude": window * attitude,
        "offset_motion": window * motion,
        "effort": window * ca.sumsqr(jerk),
    }
    offsets, position = {}, 0
    for name, block in blocks.items():
        offsets[name] = position
        position += block.numel()
    o = ca.vertcat(*blocks.values())
    mu = ca.SX.sym("mu", o.numel())
    point = ca.Function("nlp_point", [v, s, scales], [o], ["v", "s", "scales"], ["o"])
    jacobian = ca.Function("nlp_point_jacobian", [v, s, scales], [ca.jacobian(o, v)])
    hessian = ca.Function(
        "nlp_point_hessian", [v, s, scales, mu], [ca.triu(ca.hessian(ca.dot(mu, o), v)[0])]
    )
    messages = []
    if settings.jit:
        try:
            point, jacobian, hessian = (compile_function(f) for f in (point, jacobian, hessian))
        except RuntimeError as error:
            messages.append(
                f"compiling the collocation functions failed ({error_line(error)}); "
                "using CasADi's interpreter (slower)"
            )
    result = (
        point,
        {
            "v": v.numel(),
            "o": o.numel(),
            "offsets": offsets,
            "jacobian": jacobian,
            "hessian": hessian,
            "warnings": messages,
        },
    )
    _POINT_FUNCTIONS[key] = result
    return result


def _terminal_function(manoeuvre, settings, nominal) -> ca.Function:
    """(residual motion, spin-target error) at the window's end, of scaled (y, profile)."""
    layout = build_model(manoeuvre.system.n_bodies).layout
    nx, nt = layout.n_states, layout.n_tethers
    v = ca.SX.sym("end", nx + 3 * nt)
    y = v[:nx] * ca.DM(nominal["y"])
    profile = v[nx:] * ca.DM(nominal["p"])
    x = ca.mtimes(ca.DM(np.linalg.inv(relative_coordinates(layout))), y)
    residual = 0
    for i in range(layout.n_bodies):
        for name in ("alpha", "phi", "gamma"):
            residual += y[layout.rate(getattr(layout, name)(i))] ** 2
    for j in range(nt):
        residual += y[layout.rate(layout.eta(j))] ** 2
        residual += (x[layout.rate(layout.length(j))] - profile[3 * j + 1]) ** 2
    target = settings.target_spin_rate
    spin = 0
    if target is not None:
        spin = sum((x[layout.rate(layout.beta(j))] - target) ** 2 for j in range(nt))
    terms = ca.vertcat(residual, spin)
    weights = ca.SX.sym("weights", 2)
    return ca.Function(
        "terminal",
        [v, weights],
        [terms, ca.jacobian(terms, v), ca.triu(ca.hessian(ca.dot(weights, terms), v)[0])],
        ["end", "weights"],
        ["terms", "jacobian", "hessian"],
    )


class Transcription:
    """The NLP of one mesh, with exact derivatives assembled point by point.

    Every constraint and objective term is the sum of a part *linear* in the (scaled)
    NLP variables w and at most one *point term*: an output of the SX function
    ``o(v_p)`` of the variables v_p of one collocation point (its state,
    accelerations, profile, the interval's jerk, the free gains and the duration):

        g(w) = L w + B o(w),      f(w) = cᵀ o(w) + f_end(w_end) + c_T Θ,

    with constant sparse L, B, c. The Jacobian is L + B ∂o/∂w and the Hessian of the
    Lagrangian σ f + λᵀ g is Σ_p ∇²(μ_pᵀ o_p) with μ = σ c + Bᵀ λ, plus the terminal
    term's: both come from the point function's own SX Jacobian and Hessian, mapped
    over the points and scattered into the global sparsity by constant matrices. This
    costs a few evaluations of the points, against about a hundred for CasADi's
    automatic MX derivatives through the map, and builds in a fraction of the time of
    expanding the NLP to SX (``benchmarks/``). A test checks them against CasADi's AD.
    """

    def __init__(self, manoeuvre: Manoeuvre, settings: OcpSettings, mesh: Mesh, guess: dict):
        started = time.perf_counter()
        self.manoeuvre, self.settings, self.mesh = manoeuvre, settings, mesh
        self.model = build_model(manoeuvre.system.n_bodies)
        layout = self.layout = self.model.layout
        nx, nq, nt = layout.n_states, layout.n_coordinates, layout.n_tethers
        d = settings.degree
        tau = ca.collocation_points(d, settings.points)
        self.tau = np.concatenate(([0.0], np.asarray(tau, dtype=float)))
        collocation, continuity, quadrature = ca.collocation_coeff(tau)
        self.C = np.asarray(collocation)
        self.D = np.asarray(continuity).ravel()
        self.B = np.asarray(quadrature).ravel()
        N = mesh.intervals
        self.transform = relative_coordinates(layout)
        self.inverse = np.linalg.inv(self.transform)
        self.free_gains = [
            name
            for name in GAINS
            if (name in OFFSET_GAINS and settings.free_offset_gains)
            or (name in TENSION_GAINS and settings.free_tension_gains)
        ]
        ng, nT = len(self.free_gains), int(settings.free_duration)

        slices: dict = {}
        offset = 0
        offset = _add(slices, "Y", (nx, N * (d + 1) + 1), offset)
        offset = _add(slices, "Z", (nq, N * d), offset)
        offset = _add(slices, "P", (3 * nt, N * (d + 1) + 1), offset)
        offset = _add(slices, "U", (nt, N), offset)
        offset = _add(slices, "G", (ng,), offset)
        offset = _add(slices, "T", (nT,), offset)
        n_peak = int(bool(settings.weights.get("peak", 0.0)))
        offset = _add(slices, "S", (n_peak,), offset)
        self.vars = _Layout(slices, offset)
        n_w = offset
        nominal = self.nominal = self._nominal(guess)

        def index(name, row, column):
            start, shape = slices[name][0].start, slices[name][1]
            return start + row + column * shape[0]

        self.colloc_index = np.array([k * (d + 1) + r for k in range(N) for r in range(1, d + 1)])
        self.start_index = np.arange(N) * (d + 1)
        widths = mesh.widths
        s_points = np.array(
            [mesh.breakpoints[k] + self.tau[r] * widths[k] for k in range(N) for r in range(d + 1)]
            + [1.0]
        )
        self.s_points = s_points
        n_c = N * d
        interval_of = np.repeat(np.arange(N), d)
        local_of = np.tile(np.arange(1, d + 1), N)

        point, sizes = _nlp_point_function(manoeuvre, settings, self.free_gains)
        self.warnings = list(sizes["warnings"])
        nv, no, out = sizes["v"], sizes["o"], sizes["offsets"]
        scales = ca.DM(scale_vector(nominal, self.free_gains))
        if settings.min_tension is not None:
            taut_bound = settings.min_tension / nominal["tension"]
        else:
            taut_bound = (settings.min_strain or 0.0) / nominal["strain"]
        local = np.empty((nv, n_c), dtype=np.int64)
        for p in range(n_c):
            k, r = interval_of[p], local_of[p]
            column = k * (d + 1) + r
            rows = [index("Y", i, column) for i in range(nx)]
            rows += [index("Z", i, k * d + r - 1) for i in range(nq)]
            rows += [index("P", i, column) for i in range(3 * nt)]
            rows += [index("U", j, k) for j in range(nt)]
            rows += [slices["G"][0].start + g for g in range(ng)]
            rows += [slices["T"][0].start] if nT else []
            local[:, p] = rows
        w = self.w = ca.MX.sym("w", n_w)
        V = ca.reshape(w[local.ravel(order="F").tolist()], nv, n_c)
        s_row = ca.DM(s_points[self.colloc_index]).T
        shared = [False, False, True]
        o_values = ca.vec(point.map(n_c, shared, [False])(V, s_row, scales))

        # Constraints: L on w, B on the point outputs.
        L_rows, L_cols, L_vals, B_rows, B_cols, B_vals = [], [], [], [], [], []
        row = 0
        for block, height in (("Y", nx), ("P", 3 * nt)):
            target = "ydot" if block == "Y" else "pdot"
            for p in range(n_c):
                k, r = interval_of[p], local_of[p]
                if block == "P" and (k >= mesh.end or not settings.free_profile):
                    continue  # a held or given profile is fixed by bounds
                for i in range(height):
                    for m in np.flatnonzero(self.C[:, r - 1]):
                        L_rows.append(row)
                        L_cols.append(index(block, i, k * (d + 1) + m))
                        L_vals.append(self.C[m, r - 1])
                    B_rows.append(row)
                    B_cols.append(p * no + out[target] + i)
                    B_vals.append(-widths[k])
                    row += 1
        for block, height in (("Y", nx), ("P", 3 * nt)):
            for k in range(N if block == "Y" else mesh.end if settings.free_profile else 0):
                for i in range(height):
                    for m in np.flatnonzero(self.D):
                        L_rows.append(row)
                        L_cols.append(index(block, i, k * (d + 1) + m))
                        L_vals.append(self.D[m])
                    L_rows.append(row)
                    L_cols.append(index(block, i, (k + 1) * (d + 1)))
                    L_vals.append(-1.0)
                    row += 1
        lower, upper = [np.zeros(row)], [np.zeros(row)]
        # Peak objective: |angle| <= S at every collocation point (linear, epigraph form).
        components = [
            (index_, name)
            for index_, name in attitude_components(layout)
            if settings.attitude_weights.get(name, 0.0) > 0
        ]
        if n_peak:
            peak_index = slices["S"][0].start
            first = row
            for p in range(n_c):
                column = interval_of[p] * (d + 1) + local_of[p]
                for component, _ in components:
                    factor = nominal["y"][component] / nominal["S"]
                    for sign in (1.0, -1.0):
                        L_rows += [row, row]
                        L_cols += [index("Y", component, column), peak_index]
                        L_vals += [sign * factor, -1.0]
                        row += 1
            lower.append(np.full(row - first, -np.inf))
            upper.append(np.zeros(row - first))
        groups = [("residual", nq, 0.0, 0.0)]
        if settings.min_tension is not None or settings.min_strain is not None:
            groups.append(("taut", nt, taut_bound, np.inf))
        if settings.spin_margin is not None:
            groups += [("spin", nt, 0.0, np.inf), ("rate", nt, 0.0, np.inf)]
        self.groups = {}
        for name, count, low, high in groups:
            self.groups[name] = (row, count)
            for p in range(n_c):
                for i in range(count):
                    B_rows.append(row)
                    B_cols.append(p * no + out[name] + i)
                    B_vals.append(1.0)
                    row += 1
            lower.append(np.full(count * n_c, low))
            upper.append(np.full(count * n_c, high))
        n_g = row
        self.lbg, self.ubg = np.concatenate(lower), np.concatenate(upper)
        L = _sparse(L_rows, L_cols, L_vals, (n_g, n_w))
        Bmat = _sparse(B_rows, B_cols, B_vals, (n_g, no * n_c))

        # Objective.
        weights = dict(settings.weights)
        reference = guess.get("reference_terms") or {}
        self.term_reference = {}

        def weight(name):
            value = weights.get(name, 0.0)
            if not value:
                return 0.0
            base = reference.get(name)
            base = base if base is not None and base > 0 else 1.0
            self.term_reference[name] = base
            return value / base

        quadrature_weight = widths[interval_of] * self.B[local_of - 1]
        term_c = {}
        c = np.zeros(no * n_c)
        for name in ("attitude", "offset_motion", "effort"):
            vector = np.zeros(no * n_c)
            vector[np.arange(n_c) * no + out[name]] = quadrature_weight
            term_c[name] = vector
            c += weight(name) * vector
        end_local = [index("Y", i, N * (d + 1)) for i in range(nx)]
        end_local += [index("P", i, N * (d + 1)) for i in range(3 * nt)]
        w_end = w[end_local]
        end_weights = ca.DM([weight("residual"), weight("spin")])
        end_terms, end_jacobian, end_hessian = _terminal_function(manoeuvre, settings, nominal)(
            w_end, end_weights
        )
        time_weight = weight("time")
        window = self._window_expression(w)
        self.g = ca.mtimes(L, w) + ca.mtimes(Bmat, o_values)
        f = ca.dot(ca.DM(c), o_values) + ca.dot(end_weights, end_terms)
        self.f = f + time_weight * window / TWO_PI
        peak = w[slices["S"][0].start] * nominal["S"] if n_peak else ca.MX(0)
        self.f += weight("peak") * peak
        self.objective = self.f
        self.objective_scale = 1.0
        self.term_function = ca.Function(
            "terms",
            [w],
            [
                ca.vertcat(
                    ca.dot(ca.DM(term_c["attitude"]), o_values),
                    peak,
                    end_terms[0],
                    ca.dot(ca.DM(term_c["effort"]), o_values),
                    ca.dot(ca.DM(term_c["offset_motion"]), o_values),
                    window / TWO_PI,
                    end_terms[1],
                )
            ],
        )

        # Exact Jacobian of g: L + B ∂o/∂v, scattered.
        parameters = ca.MX.sym("p", 0)
        J_local, H_local = sizes["jacobian"], sizes["hessian"]
        J_rows, J_cols = J_local.sparsity_out(0).get_triplet()
        H_rows, H_cols = H_local.sparsity_out(0).get_triplet()
        J_rows, J_cols = np.asarray(J_rows), np.asarray(J_cols)
        H_rows, H_cols = np.asarray(H_rows), np.asarray(H_cols)
        nnz_J, nnz_H = J_rows.size, H_rows.size
        J_vals = J_local.map(n_c, shared, [False])(V, s_row, scales).nz[:]
        out_row = np.full(no * n_c, -1, dtype=np.int64)
        out_coef = np.zeros(no * n_c)
        out_row[np.asarray(B_cols)] = B_rows  # each point output feeds at most one row
        out_coef[np.asarray(B_cols)] = B_vals
        source = (np.arange(n_c)[:, None] * nnz_J + np.arange(nnz_J)[None, :]).ravel()
        output = (np.arange(n_c)[:, None] * no + J_rows[None, :]).ravel()
        column = local[J_cols[None, :], np.arange(n_c)[:, None]].ravel()
        used = out_row[output] >= 0
        rows_all = np.concatenate((out_row[output][used], L_rows))
        cols_all = np.concatenate((column[used], L_cols))
        jac_pattern, position = _pattern(n_g, n_w, rows_all, cols_all)
        n_points = int(used.sum())
        scatter = _sparse(
            position[:n_points],
            source[used],
            out_coef[output][used],
            (jac_pattern.nnz(), nnz_J * n_c),
        )
        constant = np.zeros(jac_pattern.nnz())
        np.add.at(constant, position[n_points:], L_vals)
        jac_nz = ca.mtimes(scatter, J_vals) + ca.DM(constant)
        self.jac_g = ca.Function(
            "jac_g",
            [w, parameters],
            [self.g, ca.MX(jac_pattern, jac_nz)],
            ["x", "p"],
            ["g", "jac_g_x"],
        )
        # Gradient of f.
        coefficient = c[output]
        nonzero = coefficient != 0
        gradient = ca.mtimes(
            _sparse(column[nonzero], source[nonzero], coefficient[nonzero], (n_w, nnz_J * n_c)),
            J_vals,
        )
        end_gradient = ca.mtimes(ca.transpose(end_jacobian), end_weights)
        gradient += ca.mtimes(
            _sparse(
                end_local, range(len(end_local)), np.ones(len(end_local)), (n_w, len(end_local))
            ),
            end_gradient,
        )
        if nT:
            start = slices["T"][0].start
            gradient += _sparse([start], [0], [time_weight * nominal["T"] / TWO_PI], (n_w, 1))
        if n_peak:
            gradient += _sparse(
                [slices["S"][0].start], [0], [weight("peak") * nominal["S"]], (n_w, 1)
            )
        self.grad_f = ca.Function(
            "grad_f", [w, parameters], [self.f, ca.densify(gradient)], ["x", "p"], ["f", "grad_f_x"]
        )
        # Hessian of the Lagrangian, upper triangle.
        sigma = ca.MX.sym("lam_f")
        lam = ca.MX.sym("lam_g", n_g)
        mu = sigma * ca.DM(c) + ca.mtimes(Bmat.T, lam)
        H_vals = H_local.map(n_c, [*shared, False], [False])(
            V, s_row, scales, ca.reshape(mu, no, n_c)
        ).nz[:]
        a = local[H_rows[None, :], np.arange(n_c)[:, None]].ravel()
        b = local[H_cols[None, :], np.arange(n_c)[:, None]].ravel()
        h_source = (np.arange(n_c)[:, None] * nnz_H + np.arange(nnz_H)[None, :]).ravel()
        e_rows, e_cols = end_hessian.sparsity().get_triplet()
        e_a = np.asarray(end_local)[np.asarray(e_rows, dtype=np.int64)]
        e_b = np.asarray(end_local)[np.asarray(e_cols, dtype=np.int64)]
        rows_all = np.concatenate((np.minimum(a, b), np.minimum(e_a, e_b)))
        cols_all = np.concatenate((np.maximum(a, b), np.maximum(e_a, e_b)))
        hess_pattern, position = _pattern(n_w, n_w, rows_all, cols_all)
        n_points = a.size
        hess_nz = ca.mtimes(
            _sparse(
                position[:n_points],
                h_source,
                np.ones(n_points),
                (hess_pattern.nnz(), nnz_H * n_c),
            ),
            H_vals,
        )
        if len(e_rows):
            hess_nz += sigma * ca.mtimes(
                _sparse(
                    position[n_points:],
                    range(len(e_rows)),
                    np.ones(len(e_rows)),
                    (hess_pattern.nnz(), len(e_rows)),
                ),
                end_hessian.nz[:],
            )
        self.hess_lag = ca.Function(
            "hess_lag",
            [w, parameters, sigma, lam],
            [ca.MX(hess_pattern, hess_nz)],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )
        self.physics_point = _point_function(manoeuvre, settings)

        lbw = np.full(n_w, -np.inf)
        ubw = np.full(n_w, np.inf)
        self._given_profile, self._given_jerk = guess["profile"], guess["jerk"]
        self._bounds(lbw, ubw, nominal)
        self.lbw, self.ubw = lbw, ubw
        self.w0 = self._pack(guess) / nominal["w"]
        self.build_time = time.perf_counter() - started

    def _window_expression(self, w):
        if self.settings.free_duration:
            start = self.vars.slices["T"][0].start
            return w[start] * self.nominal["T"]
        return ca.MX(self.manoeuvre.horizon)

    # -- scaling and packing ---------------------------------------------------------
    def _nominal(self, guess: dict) -> dict:
        layout = self.layout
        y = guess["y"]
        floor_y = np.full(layout.n_states, 1e-6)
        for j in range(layout.n_tethers):
            floor_y[layout.length(j)] = 1.0
            floor_y[layout.rate(layout.length(j))] = 1e-3
        y_nominal = np.maximum(np.max(np.abs(y), axis=1), floor_y)
        z_nominal = np.maximum(np.max(np.abs(guess["z"]), axis=1), 1e-6)
        p_nominal = np.maximum(np.max(np.abs(guess["profile"]), axis=1), 1e-3)
        u_nominal = np.maximum(np.max(np.abs(guess["jerk"]), axis=1), 1e-3)
        g_nominal = np.array(
            [max(abs(self.manoeuvre.gains[name]), 1e-2) for name in self.free_gains]
        )
        slices = self.vars.slices
        w = np.ones(self.vars.size)
        w[slices["Y"][0]] = np.repeat(y_nominal[:, None], slices["Y"][1][1], axis=1).ravel("F")
        w[slices["Z"][0]] = np.repeat(z_nominal[:, None], slices["Z"][1][1], axis=1).ravel("F")
        w[slices["P"][0]] = np.repeat(p_nominal[:, None], slices["P"][1][1], axis=1).ravel("F")
        w[slices["U"][0]] = np.repeat(u_nominal[:, None], slices["U"][1][1], axis=1).ravel("F")
        w[slices["G"][0]] = g_nominal
        if self.settings.free_duration:
            w[slices["T"][0]] = self.manoeuvre.duration
        if self.settings.weights.get("peak", 0.0):
            w[slices["S"][0]] = guess["peak"]
        residual = np.maximum(guess["residual_scale"], 1e-12 * np.max(guess["residual_scale"]))
        return {
            "S": guess.get("peak", 1.0),
            "w": w,
            "y": y_nominal,
            "z": z_nominal,
            "p": p_nominal,
            "u": u_nominal,
            "g": g_nominal,
            "T": self.manoeuvre.duration,
            "residual": np.maximum(residual, 1e-12),
            "strain": max(float(np.max(np.abs(guess["strain"]))), 1e-12),
            "tension": max(float(np.max(np.abs(guess["tension"]))), 1e-12),
            "spin": max(float(np.max(np.abs(guess["spin"]))), 1.0),
            "rate": max(float(np.max(np.abs(guess["rate"]))), 1e-3) if "rate" in guess else 1.0,
        }

    def _pack(self, guess: dict) -> np.ndarray:
        slices = self.vars.slices
        w = np.zeros(self.vars.size)
        w[slices["Y"][0]] = guess["y"].ravel("F")
        w[slices["Z"][0]] = guess["z"].ravel("F")
        w[slices["P"][0]] = guess["profile"].ravel("F")
        w[slices["U"][0]] = guess["jerk"].ravel("F")
        gains = guess.get("gains", self.manoeuvre.gains)
        w[slices["G"][0]] = [gains[name] for name in self.free_gains]
        if self.settings.free_duration:
            w[slices["T"][0]] = guess.get("duration", self.manoeuvre.duration)
        return w

    def unpack(self, w_scaled: np.ndarray) -> dict:
        w = np.asarray(w_scaled).ravel() * self.nominal["w"]
        out = {}
        for name, (index, shape) in self.vars.slices.items():
            block = w[index]
            out[name] = block.reshape(shape, order="F") if len(shape) == 2 else block
        return out

    def _bounds(self, lbw, ubw, nominal) -> None:
        settings, manoeuvre, layout = self.settings, self.manoeuvre, self.layout
        slices = self.vars.slices
        w_scale = nominal["w"]
        nt = layout.n_tethers

        def fix(name, row, column, value, upper=None):
            index, shape = slices[name]
            flat = index.start + row + column * shape[0]
            scale = w_scale[flat]
            lbw[flat] = value / scale
            ubw[flat] = (value if upper is None else upper) / scale

        def bound_row(name, row, low, high, columns=None):
            index, shape = slices[name]
            columns = range(shape[1]) if columns is None else columns
            for column in columns:
                flat = index.start + row + column * shape[0]
                lbw[flat] = low / w_scale[flat] if low is not None else -np.inf
                ubw[flat] = high / w_scale[flat] if high is not None else np.inf

        y0 = self.transform @ manoeuvre.initial_state
        for row, value in enumerate(y0):
            fix("Y", row, 0, value)
        d = settings.degree
        n_points = slices["P"][1][1]
        end_column = self.mesh.end * (d + 1)
        for j in range(nt):
            fix("P", 3 * j, 0, manoeuvre.start_lengths[j])
            if settings.initial_rate is not None:
                fix("P", 3 * j + 1, 0, manoeuvre.initial_rates[j])
            if settings.initial_acceleration is not None:
                fix("P", 3 * j + 2, 0, settings.initial_acceleration)
            # The manoeuvre ends at mesh point `end`. After it (if the window runs on) the
            # length holds, so it ends at rest. The profile there is fixed by bounds and
            # has no collocation equations (measured: fixing it takes IPOPT 28 iterations
            # on Fig. 5, leaving it to the equations 376).
            holds = end_column < n_points - 1
            for column in range(end_column, n_points):
                fix("P", 3 * j, column, manoeuvre.final_lengths[j])
                if settings.final_rate is not None or holds:
                    fix("P", 3 * j + 1, column, settings.final_rate if not holds else 0.0)
                if settings.final_acceleration is not None or holds:
                    value = settings.final_acceleration if not holds else 0.0
                    fix("P", 3 * j + 2, column, value)
            for k in range(self.mesh.end, self.mesh.intervals):
                fix("U", j, k, 0.0)
            if settings.max_rate is not None:
                bound_row("P", 3 * j + 1, -settings.max_rate, settings.max_rate, range(end_column))
            if settings.max_acceleration is not None:
                limit = settings.max_acceleration
                bound_row("P", 3 * j + 2, -limit, limit, range(end_column))
            if settings.max_jerk is not None:
                bound_row("U", j, -settings.max_jerk, settings.max_jerk, range(self.mesh.end))
            if not settings.free_profile:
                # The problem's own law (gains only): its values at every point, by bounds.
                for row in range(3 * j, 3 * j + 3):
                    for column in range(n_points):
                        fix("P", row, column, self._given_profile[row, column])
                for k in range(self.mesh.intervals):
                    fix("U", j, k, self._given_jerk[j, k])
        if settings.max_attitude is not None:
            limit = settings.max_attitude
            rows = [layout.alpha(i) for i in range(layout.n_bodies)]
            rows += [layout.phi(i) for i in range(layout.n_bodies)]
            rows += [layout.gamma(i) for i in range(layout.n_bodies)]
            rows += [layout.eta(j) for j in range(nt)]
            for row in rows:
                bound_row("Y", row, -limit, limit, range(1, slices["Y"][1][1]))
        for k, name in enumerate(self.free_gains):
            low, high = settings.gain_bounds[name]
            index = slices["G"][0].start + k
            lbw[index] = low / w_scale[index]
            ubw[index] = high / w_scale[index]
        if settings.weights.get("peak", 0.0):
            lbw[slices["S"][0]] = 0.0
        if settings.free_duration:
            index = slices["T"][0].start
            low, high = settings.duration_bounds
            lbw[index] = TWO_PI * low / w_scale[index]
            ubw[index] = TWO_PI * high / w_scale[index]


# --- initial guess ---------------------------------------------------------------------------
def make_guess(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    mesh: Mesh,
    theta: np.ndarray,
    states: np.ndarray,
    profile: np.ndarray,
    jerk: np.ndarray,
    gains: Mapping[str, float],
    *,
    duration: float | None = None,
    reference_terms: Mapping[str, float] | None = None,
) -> dict:
    """The NLP's starting point from states and profile on its points.

    Parameters
    ----------
    theta : numpy.ndarray, shape (points,)
        :func:`transcription_points` of the mesh.
    states : numpy.ndarray, shape (points, n_states)
        Physical states x there (from a simulation, or a previous solution).
    profile : numpy.ndarray, shape (points, 3 n_tethers)
        l0, l0', l0" of every tether there.
    jerk : numpy.ndarray, shape (intervals, n_tethers)
        l0''' on every interval.
    reference_terms : mapping, optional
        Objective terms that normalise the weights (default: this guess's own).

    The accelerations are M⁻¹F at the given states (consistent with the dynamics); the
    scales of the constraints come from the same evaluation.
    """
    model = build_model(manoeuvre.system.n_bodies)
    layout = model.layout
    d = settings.degree
    colloc = np.array([k * (d + 1) + r for k in range(mesh.intervals) for r in range(1, d + 1)])
    gain_vector = np.array([gains[name] for name in GAINS])
    thetas = theta[colloc][None, :]
    inputs_law = _profile_inputs_function(manoeuvre).map(colloc.size)
    u = np.asarray(inputs_law(thetas, states[colloc].T, profile[colloc].T, gain_vector))
    p = manoeuvre.system.vector()
    accelerations = np.asarray(model.accelerations.map(colloc.size)(thetas, states[colloc].T, u, p))
    forcing = np.asarray(model.forcing.map(colloc.size)(thetas, states[colloc].T, u, p))
    transform = relative_coordinates(layout)
    point = _point_function(manoeuvre, settings).map(colloc.size)
    outputs = point(
        thetas,
        transform @ states[colloc].T,
        accelerations,
        profile[colloc].T,
        np.repeat(gain_vector[:, None], colloc.size, axis=1),
    )
    selected = [
        index
        for index, name in attitude_components(layout)
        if settings.attitude_weights.get(name, 0.0) > 0
    ]
    relative = transform @ states.T
    peak = float(np.max(np.abs(relative[selected][:, colloc]))) if selected else 1.0
    guess = {
        "gains": dict(gains),
        "peak": max(peak, 1e-9),
        "y": relative,
        "z": accelerations,
        "profile": profile.T,
        "jerk": np.asarray(jerk, dtype=float).reshape(mesh.intervals, -1).T,
        "strain": np.asarray(outputs[1]),
        "tension": np.asarray(outputs[2]),
        "spin": np.asarray(outputs[3]),
        "rate": np.asarray(outputs[4]),
        "residual_scale": np.max(np.abs(forcing), axis=1),
    }
    if duration is not None:
        guess["duration"] = duration
    if reference_terms is not None:
        guess["reference_terms"] = dict(reference_terms)
    return guess


def _profile_inputs_function(manoeuvre: Manoeuvre) -> ca.Function:
    """u(θ, x, profile, gains): the model input with the lengths from the profile states."""
    layout = build_model(manoeuvre.system.n_bodies).layout
    theta = ca.SX.sym("theta")
    x = ca.SX.sym("x", layout.n_states)
    profile = ca.SX.sym("profile", 3 * layout.n_tethers)
    gains = ca.SX.sym("gains", len(GAINS))
    u, _ = _inputs_expression(manoeuvre, layout, theta, x, profile, gains)
    return ca.Function("profile_inputs", [theta, x, profile, gains], [u])


def _inputs_expression(manoeuvre, layout, theta, x, profile, gains):
    """u and the attachment points, from the profile states and the feedback of eq. (17)."""
    system = manoeuvre.system
    offsets = OffsetControl(radius=tuple(manoeuvre.offset_radius), saturation=manoeuvre.saturation)
    tension = TensionControl(offset_lengths=tuple(system.offset_lengths))
    offset_params = ca.vertcat(gains[:4], ca.DM(manoeuvre.offset_radius))
    tension_params = ca.vertcat(gains[4:6], ca.DM(system.offset_lengths))
    lengths = [(profile[3 * j], profile[3 * j + 1]) for j in range(layout.n_tethers)]
    points = offsets.expression(layout, theta, x, offset_params)
    forces = tension.expression(layout, theta, x, lengths, tension_params)
    entries = []
    for j in range(layout.n_tethers):
        entries += [lengths[j][0], lengths[j][1], points[j][0], points[j][1], forces[j]]
    return ca.vertcat(*entries), points


def transcription_points(manoeuvre: Manoeuvre, settings: OcpSettings, mesh: Mesh, window=None):
    """θ of every NLP point (interval starts, collocation points, the end), in order."""
    tau = np.concatenate(
        ([0.0], np.asarray(ca.collocation_points(settings.degree, settings.points)))
    )
    widths = mesh.widths
    s_points = np.array(
        [
            mesh.breakpoints[k] + tau[r] * widths[k]
            for k in range(mesh.intervals)
            for r in range(tau.size)
        ]
        + [1.0]
    )
    window = manoeuvre.horizon if window is None else window
    return manoeuvre.theta_start + s_points * window


# --- solving ---------------------------------------------------------------------------------
_STATUS_OK = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}

_HSL_SOLVERS = ("ma27", "ma57", "ma77", "ma86", "ma97")


def ipopt_options(settings: OcpSettings, verbose: bool) -> tuple[dict, list[str]]:
    """IPOPT options for the NLP; a requested HSL solver without its library falls back.

    Returns the options and a list of warnings for the user.
    """
    requested = dict(settings.ipopt)
    warnings = []
    linear_solver = str(requested.pop("linear_solver", "mumps"))
    library = requested.pop("hsl_library", None)
    options = {
        "ipopt.tol": 1e-8,
        "ipopt.acceptable_tol": 1e-6,
        "ipopt.max_iter": 1000,
        "ipopt.mu_strategy": "adaptive",
        # Measured on Fig. 5: a tiny regularisation of the constraint block in every KKT
        # factorisation (delta_c ~ 1e-8 mu^0.25) takes IPOPT from 253 iterations to 23:
        # the stiff feedback modes make the KKT matrix nearly singular.
        "ipopt.perturb_always_cd": "yes",
        # Measured on Fig. 5 (benchmarks/): our own variable and constraint scaling makes
        # IPOPT's gradient-based scaling counterproductive, and MUMPS with the AMF
        # ordering (2) factors this KKT structure 2.8x faster than its automatic choice.
        "ipopt.nlp_scaling_method": "none",
        "ipopt.print_level": 5 if verbose else 0,
        "ipopt.print_frequency_iter": 1,
        "ipopt.sb": "yes",
        "print_time": False,
        "expand": bool(requested.pop("expand", False)),
        "exact_derivatives": requested.pop("exact_derivatives", True),
    }
    if linear_solver in _HSL_SOLVERS:
        if library is None or not _library_loads(library):
            warnings.append(
                f"linear solver {linear_solver} needs an HSL library (optimize.solver.hsl_library);"
                f" {'none given' if library is None else repr(library) + ' does not load'}: "
                "using MUMPS"
            )
            linear_solver = "mumps"
        else:
            options["ipopt.hsllib"] = str(library)
    options["ipopt.linear_solver"] = linear_solver
    if linear_solver == "mumps":
        # Measured (benchmarks/): MUMPS's own scaling costs 8-11x the factorisation time
        # here; with it off and AMF ordering the KKT solves are no longer the bottleneck.
        options["ipopt.mumps_scaling"] = 0
        options["ipopt.mumps_pivot_order"] = 2
    for key, value in requested.items():
        if isinstance(value, bool):  # YAML reads yes/no as booleans; IPOPT wants strings
            value = "yes" if value else "no"
        options[key if key.startswith("ipopt.") else f"ipopt.{key}"] = value
    return options, warnings


_WARM_START_OPTIONS = {"ipopt.mu_init": 1e-5}


def _library_loads(path) -> bool:
    import ctypes

    try:
        ctypes.CDLL(str(path))
    except OSError:
        return False
    return True


def solve_collocation(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    mesh: Mesh,
    guess: dict,
    *,
    verbose: bool = False,
    warm_start: bool = False,
) -> tuple[CollocationResult, Transcription, list[str]]:
    """Build and solve the NLP on one mesh.

    ``warm_start`` says the guess is a previous optimum (mesh refinement): IPOPT then starts
    with a small barrier parameter instead of pushing the guess into the interior.
    """
    transcription = Transcription(manoeuvre, settings, mesh, guess)
    options, warnings = ipopt_options(settings, verbose)
    if warm_start:
        for key, value in _WARM_START_OPTIONS.items():
            options.setdefault(key, value)
    nlp = {"x": transcription.w, "f": transcription.f, "g": transcription.g}
    started = time.perf_counter()
    exact = options.pop("exact_derivatives", True)
    if exact is True:
        exact = "grad_f,jac_g,hess_lag"
    for name in str(exact).split(",") if exact else ():
        options[name] = getattr(transcription, name)
    solver = ca.nlpsol("tssopt_ocp", "ipopt", nlp, options)
    build_time = transcription.build_time + time.perf_counter() - started
    x0 = transcription.w0
    started = time.perf_counter()
    solution = solver(
        x0=x0,
        lbx=transcription.lbw,
        ubx=transcription.ubw,
        lbg=transcription.lbg,
        ubg=transcription.ubg,
    )
    solve_time = time.perf_counter() - started
    stats = solver.stats()
    result = _result(
        transcription, np.asarray(solution["x"]).ravel(), stats, solve_time, build_time
    )
    result.objective = float(solution["f"]) * transcription.objective_scale
    return result, transcription, warnings


def _result(transcription, w_scaled, stats, solve_time, build_time) -> CollocationResult:
    manoeuvre, settings, mesh = transcription.manoeuvre, transcription.settings, transcription.mesh
    layout = transcription.layout
    values = transcription.unpack(w_scaled)
    duration = float(values["T"][0]) if settings.free_duration else manoeuvre.duration
    window = duration if settings.free_duration else manoeuvre.horizon
    theta = transcription_points(manoeuvre, settings, mesh, window)
    states = (transcription.inverse @ values["Y"]).T
    accelerations = np.full((theta.size, layout.n_coordinates), np.nan)
    accelerations[transcription.colloc_index] = values["Z"].T
    gains = dict(manoeuvre.gains)
    for k, name in enumerate(transcription.free_gains):
        gains[name] = float(values["G"][k])
    terms = np.asarray(transcription.term_function(w_scaled)).ravel()
    margins, worst = _constraint_report(transcription, theta, states, values, gains)
    starts = np.concatenate((transcription.start_index, [theta.size - 1]))
    status = stats.get("return_status", "unknown")
    return CollocationResult(
        status=status,
        success=status in _STATUS_OK,
        iterations=int(stats.get("iter_count", 0)),
        solve_time=solve_time,
        build_time=build_time,
        mesh=mesh,
        duration=duration,
        gains=gains,
        theta=theta,
        states=states,
        accelerations=accelerations,
        profile=values["P"].T,
        jerk=values["U"].T,
        objective=float("nan"),
        objective_terms=dict(zip(OBJECTIVE_TERMS, terms.tolist(), strict=True)),
        constraint_margins=margins,
        worst=worst,
        variables=w_scaled,
        stats={k: v for k, v in stats.items() if isinstance(v, int | float | str | bool)},
        mesh_theta=theta[starts],
        given_laws=None if settings.free_profile else manoeuvre.sine_laws(),
        interval_start_index=starts,
    )


def _constraint_report(transcription, theta, states, values, gains) -> tuple[dict, dict]:
    """Smallest slack of every path constraint at the collocation points, and where."""
    settings, layout = transcription.settings, transcription.layout
    colloc = transcription.colloc_index
    point = transcription.physics_point.map(colloc.size)
    gain_vector = np.array([gains[name] for name in GAINS])
    outputs = point(
        theta[colloc][None, :],
        values["Y"][:, colloc],
        values["Z"],
        values["P"][:, colloc],
        np.repeat(gain_vector[:, None], colloc.size, axis=1),
    )
    strain, tension, rate = (np.asarray(outputs[k]) for k in (1, 2, 4))
    margins, worst = {}, {}
    for j in range(layout.n_tethers):
        if settings.min_tension is not None:
            slack = tension[j] - settings.min_tension
            label, quantity = "tension", tension[j]
        else:
            bound = settings.min_strain if settings.min_strain is not None else 0.0
            slack = strain[j] - bound
            label, quantity = "strain", strain[j]
        k = int(np.argmin(slack))
        margins[f"taut_{j + 1}"] = float(slack[k])
        worst[f"taut_{j + 1}"] = {
            "theta": float(theta[colloc][k]),
            label: float(quantity[k]),
            "message": f"tether {j + 1} cannot stay taut: {label} {quantity[k]:.3g} at "
            f"θ = {theta[colloc][k]:.4g} rad ({theta[colloc][k] / TWO_PI:.4g} orbits)",
        }
        beta = states[colloc, layout.beta(j)]
        margin_factor = 1 + (settings.spin_margin or 0.0)
        spin_slack = rate[j] - margin_factor * math.sqrt(3) * np.abs(np.cos(beta))
        k = int(np.argmin(spin_slack))
        margins[f"spin_{j + 1}"] = float(spin_slack[k])
        worst[f"spin_{j + 1}"] = {
            "theta": float(theta[colloc][k]),
            "spin_rate": float(rate[j][k]),
            "message": f"tether {j + 1} cannot keep spinning: β' = {rate[j][k]:.3g} against "
            f"(1 + margin)·√3|cos β| = {margin_factor * math.sqrt(3) * abs(math.cos(beta[k])):.3g} "
            f"at θ = {theta[colloc][k]:.4g} rad ({theta[colloc][k] / TWO_PI:.4g} orbits)",
        }
    return margins, worst


# --- accuracy between points ----------------------------------------------------------------
_INTERVAL_INTEGRATORS: dict = {}
# Compiling the interval integrator (the model's M⁻¹F and its Jacobian) with gcc -O1 took
# 12.9 s for two satellites and 27 s for three; for six it ran for over 8 minutes and
# 7.7 GB before it was stopped. Beyond this many satellites the integrator is interpreted.
COMPILED_INTERVAL_BODIES = 3


def _interval_integrator(n_bodies: int, inputs: Inputs, rtol: float, jit: bool) -> ca.Function:
    """CVODES across one mesh interval, in s ∈ [0, 1]: ``xf(x0, p)``.

    ``p`` = (θ_k, h_k, the parameters of ``inputs``, the system vector), so one integrator
    (cached per model and input structure) serves every interval of every mesh and every
    problem of that structure; with ``jit`` (and at most ``COMPILED_INTERVAL_BODIES``
    satellites) its functions are compiled to C once and kept between runs
    (:mod:`tssopt.compiled`).
    """
    key = (n_bodies, inputs.structure(), rtol, jit)
    integrator = _INTERVAL_INTEGRATORS.get(key)
    if integrator is not None:
        return integrator
    model = build_model(n_bodies)
    layout = model.layout
    nq = layout.n_coordinates
    x = ca.MX.sym("x", layout.n_states)
    s = ca.MX.sym("s")
    start, width = ca.MX.sym("start"), ca.MX.sym("width")
    law = ca.MX.sym("law", inputs.parameter_values().size)
    system = ca.MX.sym("system", layout.n_parameters)
    theta = start + s * width
    u = inputs.function(layout)(theta, x, law)
    z = model.accelerations(theta, x, u, system)
    dae = {
        "x": x,
        "t": s,
        "p": ca.vertcat(start, width, law, system),
        "ode": width * ca.vertcat(x[nq:], z),
    }
    options = {"abstol": 1e-14, "reltol": rtol, "max_num_steps": 100000}
    if jit and n_bodies <= COMPILED_INTERVAL_BODIES:
        try:
            with jit_workspace():
                integrator = ca.integrator(
                    "interval", "cvodes", dae, 0.0, 1.0, {**options, **jit_options(("-O1",))}
                )
        except RuntimeError as error:
            warnings.warn(
                f"compiling the interval integrator failed ({error_line(error)}); "
                "using CasADi's interpreter (slower)",
                RuntimeWarning,
                stacklevel=3,
            )
    if integrator is None:
        integrator = ca.integrator("interval", "cvodes", dae, 0.0, 1.0, options)
    _INTERVAL_INTEGRATORS[key] = integrator
    return integrator


def interval_errors(
    result: CollocationResult, manoeuvre: Manoeuvre, settings: OcpSettings, rtol: float = 1e-10
) -> np.ndarray:
    """Local error of every mesh interval, by integrating the model across it.

    From the collocation state at the start of each interval, the model (the solution's
    profile and gains) is integrated with CVODES to the interval's end and compared with
    the collocation state there, component by component in relative coordinates
    (χ, φ, γ, l, β, η and their rates), each over its largest magnitude in the solution
    (at least 1e-6). This is the interval's local truncation error; unlike the
    residual of the dynamics between collocation points it is not inflated by the stiff
    pitch and roll modes that strong offset feedback creates (measured on Fig. 5: a
    residual of 20 where the local error is 3e-3).

    Returns
    -------
    numpy.ndarray, shape (N,)
        The largest relative error of each interval.
    """
    layout = build_model(manoeuvre.system.n_bodies).layout
    d = settings.degree
    N = result.mesh.intervals
    first = np.arange(N) * (d + 1)
    integrated = restarted_states(result, manoeuvre, settings, np.arange(N), np.ones(N), rtol=rtol)
    ends = result.states[first + d + 1]  # the next interval's start (continuity)
    transform = relative_coordinates(layout)
    error = (integrated - ends) @ transform.T
    scale = np.maximum(np.max(np.abs(result.states @ transform.T), axis=0), 1e-6)
    return np.max(np.abs(error) / scale, axis=1)


def restarted_states(
    result: CollocationResult,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    intervals: np.ndarray,
    fractions: np.ndarray,
    *,
    chained: bool = False,
    rtol: float = 1e-10,
) -> np.ndarray:
    """States at θ_k + f h_k, integrated across interval k from a state at θ_k.

    The state at θ_k is the collocation state there (``chained=False``: the interval's
    local behaviour, as the refinement's error check needs) or, with ``chained``, the end
    of the same integration across intervals 0..k-1 from the initial state: a replay of
    the whole optimum, as IDAS would give it, through the one compiled integrator.

    Parameters
    ----------
    intervals : numpy.ndarray of int, shape (M,)
        The mesh interval k of each requested point.
    fractions : numpy.ndarray, shape (M,)
        Its place f in [0, 1] in that interval (f = 0 returns the state at θ_k).

    Returns
    -------
    numpy.ndarray, shape (M, n_states)
        Physical states x, integrated by CVODES with the solution's profile and gains.
    """
    layout = build_model(manoeuvre.system.n_bodies).layout
    N = result.mesh.intervals
    intervals = np.asarray(intervals, dtype=int)
    fractions = np.asarray(fractions, dtype=float)
    first = np.arange(N) * (settings.degree + 1)
    window = result.duration if settings.free_duration else manoeuvre.horizon
    widths = result.mesh.widths * window
    laws = result.profile_laws()
    if settings.free_profile:
        pieces = [law.pieces() for law in laws]
        law_values = [
            manoeuvre.inputs(tuple(piece[k] for piece in pieces), result.gains) for k in range(N)
        ]
    else:
        law_values = [manoeuvre.inputs(laws, result.gains)] * N
    integrator = _interval_integrator(layout.n_bodies, law_values[0], rtol, settings.jit)
    system = manoeuvre.system.vector()
    law_parameters = np.column_stack([inputs.parameter_values() for inputs in law_values])

    def parameters(k, fraction):
        return np.vstack(
            (
                result.theta[first[k]],
                fraction * widths[k],
                law_parameters[:, k],
                np.repeat(system[:, None], np.size(k), axis=1),
            )
        )

    if chained:
        chain = integrator.mapaccum("chain", N, ["x0"], ["xf"])
        ends = np.asarray(chain(x0=result.states[0], p=parameters(np.arange(N), 1.0))["xf"]).T
        starts = np.vstack((result.states[:1], ends[:-1]))
    else:
        starts = result.states[first]
    states = starts[intervals].copy()
    moving = np.flatnonzero(fractions > 0)
    if moving.size:
        mapped = integrator.map(moving.size, "thread", 2)
        p = parameters(intervals[moving], fractions[moving])
        states[moving] = np.asarray(mapped(x0=states[moving].T, p=p)["xf"]).T
    return states


def refine_mesh(mesh: Mesh, errors: np.ndarray, tolerance: float, degree: int, limit: int) -> Mesh:
    """Split every interval whose error exceeds ``tolerance``.

    An interval of error e is split into ⌈(e/tol)^(1/(degree+1))⌉ equal parts (2 to 8):
    the local error of Radau collocation falls at least as h^(degree+1), even for the
    stiff components. If that would exceed ``limit`` intervals, the least erroneous
    splits are given up first.
    """
    parts = np.ones(mesh.intervals, dtype=int)
    over = errors > tolerance
    ratio = errors[over] / tolerance
    parts[over] = np.clip(np.ceil(ratio ** (1.0 / (degree + 1))).astype(int), 2, 8)
    order = np.argsort(errors)  # least erroneous first
    position = 0
    while parts.sum() > limit and position < order.size:
        k = order[position]
        if parts[k] > 1:
            parts[k] -= 1
        else:
            position += 1
    breakpoints = [mesh.breakpoints[0]]
    end = 0
    for k in range(mesh.intervals):
        new = np.linspace(mesh.breakpoints[k], mesh.breakpoints[k + 1], parts[k] + 1)[1:]
        breakpoints.extend(new)
        if k < mesh.end:
            end += parts[k]
    return Mesh(breakpoints=np.array(breakpoints), end=end)
