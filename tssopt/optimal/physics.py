"""The physics of one collocation point, and the objective's terms on any trajectory.

:func:`point_function` is the model at one point (θ, y, z, profile, gains) with named
outputs: the residual ``M z - F`` of the dynamics, strain, tension, the spin slack, the
spin rate, the attitude and offset-motion integrands and y'. The NLP, the guess, the
constraint report and the terms of a simulated run all evaluate this one function, so a
term means the same on a collocation solution and on its IDAS replay.
:func:`terminal_terms` and :func:`peak_attitude` are the terms at the window's end and
over it.

The state is used in *relative* coordinates y = T x (χ_i = α_i - β_j in place of α_i),
which keeps the small attitude angles as variables of their own. The node model's own
coordinates already hold χ_i (:class:`tssopt.nodes.NodeLayout`): there T is the identity,
and every function here that takes a layout takes the model's own (``state_layout``).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np

from tssopt.compiled import BoundedCache
from tssopt.control import GAINS
from tssopt.inputs import Inputs, feedback_parameters
from tssopt.kinematics import orbital_rate
from tssopt.laws import PointLength
from tssopt.model import Layout
from tssopt.nodes import NodeLayout
from tssopt.ocp_settings import ANGLES, OcpSettings
from tssopt.optimal.constraints import spin_slack_squared
from tssopt.optimal.manoeuvre import Manoeuvre

__all__ = [
    "POINT_OUTPUTS",
    "attitude_components",
    "collocation_inputs",
    "component_scales",
    "peak_attitude",
    "point_function",
    "point_input_function",
    "point_outputs",
    "reeled_profile",
    "relative_coordinates",
    "relative_state_names",
    "terminal_terms",
]

POINT_OUTPUTS = (
    "residual",
    "strain",
    "tension",
    "spin",
    "rate",
    "attitude",
    "offset_motion",
    "ydot",
    "offset_stroke_sq",
    "offset_speed_sq",
    "reel_power",
)


# --- the linear change to relative pitch ------------------------------------------------
def relative_coordinates(layout: Layout | NodeLayout, mechanism: int = 0) -> np.ndarray:
    """T with y = T x: α_i -> χ_i = α_i - β_j(i) (and the same for the rates).

    ``mechanism`` states of a lagged offset mechanism, after the model's, stay as they
    are (the identity block of T). The node model's coordinates hold χ_i: T = I.
    """
    transform = np.eye(layout.n_states + mechanism)
    if isinstance(layout, NodeLayout):
        return transform
    for i in range(layout.n_bodies):
        beta = layout.beta(layout.chi_tether(i))
        for offset in (0, layout.n_coordinates):
            transform[offset + layout.alpha(i), offset + beta] = -1.0
    return transform


def relative_state_names(layout: Layout | NodeLayout, mechanism: int = 0) -> list[str]:
    """Names of the components of y = T x (chi_i, dchi_i in place of alpha_i, dalpha_i).

    A lagged mechanism's states follow, named as the inputs they set (``a_1_1`` ...).
    """
    if isinstance(layout, NodeLayout):
        names = list(layout.state_names)
        inputs = Layout(layout.n_bodies, formulation="nodes").input_names
    else:
        names = [name.replace("alpha", "chi") for name in layout.state_names]
        inputs = layout.input_names
    if mechanism:
        names += [name for name in inputs if name[0] in "ac" and not name.startswith("Q")]
    return names


def component_scales(layout: Layout | NodeLayout, relative: np.ndarray) -> np.ndarray:
    """What each component of relative states (samples, n) is measured against: its own
    largest magnitude (at least 1e-6), except that a tether's own coordinates (its beads'
    positions, its modes' amplitudes) share one scale across the line (x and z), one along
    it (y) and one for each of their rates: a bead's small coordinate is read against its
    tether's bow, so that high modes ringing at a millimetre are not errors of 100 %."""
    scale = np.maximum(np.max(np.abs(relative), axis=0), 1e-6)
    if not isinstance(layout, NodeLayout):
        return scale
    for j in range(layout.n_tethers):
        vectors = layout.controls(j)
        for axes in ((0, 2), (1,)):
            columns = [v[a] for v in vectors for a in axes if v[a] is not None]
            for group in (columns, [layout.rate(c) for c in columns]):
                if group:
                    scale[group] = scale[group].max()
    return scale


def attitude_components(layout: Layout | NodeLayout) -> list[tuple[int, str]]:
    """(index in y, angle name) of χ_i, φ_i, γ_i of every satellite and η_j of every tether.

    The node model's y holds χ, φ, γ; a tether's η is not one of its coordinates (the
    attitude objective reads it from the chain quantities, :func:`point_function`).
    """
    components = []
    chi = layout.chi if isinstance(layout, NodeLayout) else layout.alpha
    for i in range(layout.n_bodies):
        components += [(chi(i), "chi"), (layout.phi(i), "phi"), (layout.gamma(i), "gamma")]
    if isinstance(layout, Layout):
        components += [(layout.eta(j), "eta") for j in range(layout.n_tethers)]
    return components


def weighted_components(
    layout: Layout | NodeLayout, attitude_weights: Mapping[str, float]
) -> list[int]:
    """Indices in y of the attitude angles with a positive weight."""
    return [
        index for index, name in attitude_components(layout) if attitude_weights.get(name, 0.0) > 0
    ]


def peak_attitude(
    layout: Layout | NodeLayout, relative: np.ndarray, attitude_weights: Mapping[str, float]
) -> float | None:
    """max |angle| over the weighted angles of relative states y (n_states, points).

    None when no angle has a weight (the peak term then has nothing to bound).
    """
    selected = weighted_components(layout, attitude_weights)
    if not selected:
        return None
    return float(np.max(np.abs(relative[selected])))


# --- the model input at a collocation point ---------------------------------------------
def collocation_inputs(manoeuvre: Manoeuvre) -> Inputs:
    """The feedback inputs of the manoeuvre with each length given at the point."""
    lengths = tuple(PointLength() for _ in range(manoeuvre.n_tethers))
    return manoeuvre.inputs(lengths, dict.fromkeys(GAINS, 0.0))


def reeled_profile(manoeuvre: Manoeuvre, theta, profile):
    """(l0, l0', l0") of every tether as the manoeuvre's reel makes them of the command.

    :class:`~tssopt.laws.ReeledLaw` at one point: the command τ late, by the point's own
    Taylor series to second order (its error τ³ |jerk| / 6, 1e-10 L_ref for a 0.05 s lag
    on the bundled retrievals), at its initial rate before θ0 + τ, its speed times k. An
    exact reel (the nominal's) returns the profile itself.
    """
    if manoeuvre.exact_reel:
        return profile
    factor, lag = manoeuvre.reel_rate, manoeuvre.reel_lag
    elapsed = theta - manoeuvre.theta_start
    parts = []
    for j in range(manoeuvre.n_tethers):
        length, rate, acceleration = profile[3 * j], profile[3 * j + 1], profile[3 * j + 2]
        start, initial = manoeuvre.start_lengths[j], manoeuvre.initial_rates[j]
        if lag > 0:
            early = elapsed < lag
            length = ca.if_else(
                early,
                start + initial * elapsed,
                length - lag * (rate - initial) + lag**2 * acceleration / 2,
            )
            rate = ca.if_else(early, initial, rate - lag * acceleration)
            acceleration = ca.if_else(early, 0.0, acceleration)
        parts += [start + factor * (length - start), factor * rate, factor * acceleration]
    return ca.vertcat(*parts)


def _point_parameters(manoeuvre: Manoeuvre, theta, profile, gains) -> tuple[Inputs, ca.SX]:
    """The point's inputs and their parameters: lengths (l0, l0', l0") from the profile,
    as the manoeuvre's reel follows it (:func:`reeled_profile`)."""
    inputs = collocation_inputs(manoeuvre)
    profile = reeled_profile(manoeuvre, theta, profile)
    lengths = []
    for j in range(manoeuvre.n_tethers):
        lengths += [profile[3 * j], profile[3 * j + 1], profile[3 * j + 2]]
    return inputs, feedback_parameters(inputs, lengths, gains)


def _point_input(manoeuvre: Manoeuvre, theta, x, profile, gains) -> ca.SX:
    """u at a point (x extended by a lagged mechanism's states), eq. (17) with ``gains``."""
    inputs, parameters = _point_parameters(manoeuvre, theta, profile, gains)
    return inputs.model_expression(manoeuvre.model, theta, x, parameters)


def _mechanism_rates(manoeuvre: Manoeuvre, theta, x, profile, gains) -> ca.SX:
    """w' of a lagged mechanism at the extended state x (empty for an ideal one)."""
    inputs, parameters = _point_parameters(manoeuvre, theta, profile, gains)
    eccentricity = manoeuvre.system.eccentricity
    return inputs.model_mechanism_rates(manoeuvre.model, theta, x, parameters, eccentricity)


def point_input_function(manoeuvre: Manoeuvre) -> ca.Function:
    """``u(theta, x, profile, gains)``: the model input at a point, as a Function.

    x is the extended state (x, w) when the mechanism has a lag.
    """
    theta = ca.SX.sym("theta")
    x = ca.SX.sym("x", manoeuvre.n_states)
    profile = ca.SX.sym("profile", 3 * manoeuvre.n_tethers)
    gains = ca.SX.sym("gains", len(GAINS))
    u = _point_input(manoeuvre, theta, x, profile, gains)
    return ca.Function("profile_inputs", [theta, x, profile, gains], [u])


def _offset_coordinates(layout: Layout, u) -> ca.SX:
    """(a, c) of both ends of every tether: the coordinates offset control moves."""
    names = ("a_near", "c_near", "a_far", "c_far")
    return ca.vertcat(
        *[u[layout.input_index(j, name)] for j in range(layout.n_tethers) for name in names]
    )


def _attachment_points(layout: Layout, u) -> list[ca.SX]:
    """(a, b, c) of the near and the far end of every tether, in that order."""
    return [
        ca.vertcat(*[u[layout.input_index(j, f"{axis}_{end}")] for axis in "abc"])
        for j in range(layout.n_tethers)
        for end in ("near", "far")
    ]


def _actuators(manoeuvre: Manoeuvre, theta, x, y, ydot, u, tension) -> dict:
    """The mechanism's and the reel's quantities at a point, per unit of τ = Ω t.

    ``offset_stroke_sq``: |p - p_nominal|² of every attachment point (nominal (0, ±r̂, 0));
    ``offset_speed_sq``: |dp/dτ|² = |dp/dθ|² ν²; ``reel_power``: T_j dl0_j/dτ, each tether.
    """
    layout = manoeuvre.layout
    rate = orbital_rate(theta, manoeuvre.system.eccentricity)  # dθ/dτ
    strokes, speeds = [], []
    points = _attachment_points(layout, u)
    for k, point in enumerate(points):
        radius = manoeuvre.offset_radius[k // 2]
        nominal = ca.DM([0.0, radius if k % 2 == 0 else -radius, 0.0])
        strokes.append(ca.sumsqr(point - nominal))
        speeds.append(ca.sumsqr(ca.jtimes(point, y, ydot)) * rate**2)
    power = [tension[j] * u[layout.input_index(j, "dl0")] * rate for j in range(layout.n_tethers)]
    return {
        "offset_stroke_sq": ca.vertcat(*strokes),
        "offset_speed_sq": ca.vertcat(*speeds),
        "reel_power": ca.vertcat(*power),
    }


_POINT_FUNCTIONS = BoundedCache(32)


def point_function(manoeuvre: Manoeuvre, settings: OcpSettings) -> ca.Function:
    """The model at one collocation point, ``f(theta, y, z, profile, gains)``.

    Inputs: θ, relative state y, accelerations z = q'', profile (l0, l0', l0" per
    tether), the six gains (``GAINS`` order). Outputs (:data:`POINT_OUTPUTS`):
    ``residual`` M z - F; ``strain``, ``tension`` per element (a massless tether is one);
    ``spin`` the squared spin
    slack (:func:`~tssopt.optimal.constraints.spin_slack_squared`) and ``rate`` β' per
    tether; ``attitude`` the weighted Σ angle²; ``offset_motion`` |d(a, c)/dθ|² of the
    attachment points along the motion; ``ydot`` y'; and the actuators' quantities of
    :func:`_actuators` (per attachment point, near and far end of each tether in turn).
    """
    key = (
        manoeuvre.system.model_key,  # the structure: formulation, bodies, elements
        manoeuvre.system.vector().tobytes(),
        manoeuvre.system.attachment_array.tobytes(),
        manoeuvre.offset_radius.tobytes(),
        manoeuvre.saturation,
        manoeuvre.time_constant,
        (manoeuvre.reel_rate, manoeuvre.reel_lag),  # with where its reel starts
        manoeuvre.start_lengths.tobytes(),
        np.asarray(manoeuvre.initial_rates).tobytes(),
        settings.spin_margin,
        tuple(sorted(settings.attitude_weights.items())),
    )
    return _POINT_FUNCTIONS.get(key, lambda: _build_point_function(manoeuvre, settings))


def _build_point_function(manoeuvre: Manoeuvre, settings: OcpSettings) -> ca.Function:
    system = manoeuvre.system
    model = manoeuvre.model
    layout = model.layout
    nq, nx, nt = model.n_coordinates, model.n_states, layout.n_tethers
    transform = relative_coordinates(manoeuvre.state_layout, manoeuvre.mechanism_size)
    inverse = np.linalg.inv(transform)
    theta = ca.SX.sym("theta")
    y = ca.SX.sym("y", manoeuvre.n_states)
    z = ca.SX.sym("z", nq)
    profile = ca.SX.sym("profile", 3 * nt)
    gains = ca.SX.sym("gains", len(GAINS))
    extended = ca.mtimes(ca.DM(inverse), y)
    x = extended[:nx]
    u = _point_input(manoeuvre, theta, extended, profile, gains)
    mechanism = _mechanism_rates(manoeuvre, theta, extended, profile, gains)
    p = ca.DM(system.vector())
    residual = model.residual(theta, x, u, p, z)
    outputs = model.outputs(theta, x, u, p)
    named = dict(zip(model.output_names, outputs, strict=True))
    strain, tension_values = named["element_strain"], named["element_tension"]
    chain = x if layout.formulation == "chain" else model.chain(x)
    spin = []
    rates = []
    for j in range(nt):
        rate = chain[layout.rate(layout.beta(j))]
        rates.append(rate)
        spin.append(spin_slack_squared(chain[layout.beta(j)], rate, settings.spin_margin, ca.cos))
    angle_weight = {name: settings.attitude_weights.get(name, 0.0) for name in ANGLES}
    attitude = 0
    for index, name in attitude_components(manoeuvre.state_layout):
        attitude += angle_weight[name] * y[index] ** 2
    if layout.formulation == "nodes":  # η is a chain quantity there, not a coordinate
        for j in range(nt):
            attitude += angle_weight["eta"] * chain[layout.eta(j)] ** 2
    # Offset motion: |d(a, c)/dθ|² along the motion, x' = (q', z, w').
    moving = _offset_coordinates(layout, u)
    velocity = ca.vertcat(x[nq:], z, mechanism)
    ydot = ca.mtimes(ca.DM(transform), velocity)
    offset_rate = ca.jtimes(moving, y, ydot)
    actuators = _actuators(manoeuvre, theta, x, y, ydot, u, named["tension"])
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
            actuators["offset_stroke_sq"],
            actuators["offset_speed_sq"],
            actuators["reel_power"],
        ],
        ["theta", "y", "z", "profile", "gains"],
        list(POINT_OUTPUTS),
    )


def point_outputs(
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    theta: np.ndarray,
    relative: np.ndarray,
    accelerations: np.ndarray,
    profile: np.ndarray,
    gains: Mapping[str, float],
) -> dict[str, np.ndarray]:
    """:func:`point_function` at many points, by output name.

    Parameters
    ----------
    theta : (M,); relative : (n_states, M) y; accelerations : (n_q, M) z;
    profile : (3 n_tethers, M); gains : the six gains.

    Returns
    -------
    dict of numpy.ndarray, each (size of the output, M).
    """
    count = np.size(theta)
    gain_vector = np.array([gains[name] for name in GAINS])
    values = point_function(manoeuvre, settings).map(count)(
        theta=np.reshape(theta, (1, count)),
        y=relative,
        z=accelerations,
        profile=profile,
        gains=np.repeat(gain_vector[:, None], count, axis=1),
    )
    return {name: np.asarray(value) for name, value in values.items()}


# --- the terms at the window's end ------------------------------------------------------
def terminal_terms(
    layout: Layout | NodeLayout, target_spin_rate: float | None, chain: ca.Function | None = None
) -> ca.Function:
    """``(residual, spin)`` at the window's end, of the relative state y and the profile.

    ``residual`` is the motion left when the manoeuvre is over: Σ of the squared attitude
    rates (χ', φ', γ' of every satellite, η' of every tether) and of each separation
    rate's difference from its commanded l0'; ``spin`` Σ (β' - target)² (0 without a
    target). The node model's (``layout`` a NodeLayout) reads η', l' and β' from its
    ``chain`` function.
    """
    nx, nt = layout.n_states, layout.n_tethers
    y = ca.SX.sym("y", nx)
    profile = ca.SX.sym("profile", 3 * nt)
    if isinstance(layout, NodeLayout):
        names = Layout(layout.n_bodies)
        x = chain(y)
        residual = 0
        for i in range(layout.n_bodies):
            for index in (layout.chi(i), layout.phi(i), layout.gamma(i)):
                residual += y[layout.rate(index)] ** 2
    else:
        names = layout
        x = ca.mtimes(ca.DM(np.linalg.inv(relative_coordinates(layout))), y)
        residual = 0
        for i in range(layout.n_bodies):
            for name in ("alpha", "phi", "gamma"):
                residual += y[layout.rate(getattr(layout, name)(i))] ** 2
    for j in range(nt):
        eta_rate = y if names is layout else x
        residual += eta_rate[names.rate(names.eta(j))] ** 2
        residual += (x[names.rate(names.length(j))] - profile[3 * j + 1]) ** 2
    spin = 0
    if target_spin_rate is not None:
        spin = sum((x[names.rate(names.beta(j))] - target_spin_rate) ** 2 for j in range(nt))
    return ca.Function(
        "terminal_terms",
        [y, profile],
        [residual, spin],
        ["y", "profile"],
        ["residual", "spin"],
    )
