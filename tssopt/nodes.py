"""The node model: every satellite a body of its own in a frame that turns with the line,
and tethers with mass (beads or assumed modes), paid out and taken in by a reel.

Coordinates (all nondimensional, :mod:`tssopt.params`)
    ψ, the angle of the *line frame* L about the orbit normal X0 from the orbital frame;
    per satellite i its attitude: the relative pitch χ_i = α_i - β_j of the paper (β_j the
    in-plane angle of the line between the mass centres of the satellites of tether j,
    j = 1 for satellites 1 and 2, j = i - 1 beyond), roll φ_i and yaw γ_i, with
    body-to-orbital rotation ``Rx(β_j + χ_i) Rz(φ_i) Ry(γ_i)``;
    per satellite its mass centre s_i = (x, y, z) in L, relative to the orbit's reference
    point; the last satellite's z is the first's: the line from the first satellite to
    the last lies in L's x-y plane, which fixes ψ (the frame turns with the line, so the
    states vary slowly even when the line spins at hundreds of radians per radian);
    per tether its own control vectors (:mod:`tssopt.tether`): its beads' positions, or
    its modes' amplitudes (in L: x out of the orbital plane, y along the line, z across
    it in the plane).
    The system's centre of mass is not eliminated: with the tidal expansion of second
    order it moves as a free point on the orbit (Hill-Clohessy-Wiltshire), and from rest
    at the reference point it stays there (exactly, below).

Energies (per unit m2 L_ref² Ω², rates per radian of θ, ν = θ̇/Ω, κ = μ/(R³Ω²))
    T = ν² [ ½ Σ m |V|² + ½ Σ_i ω_iᵀ I_i ω_i ],
        over the satellites (at their centres) and the tethers' mass points, with
        V = r' + (1 + ψ') X × r + c(σ) (l0'/l0) ∂r/∂σ: the inertial velocity of the mass
        per unit θ̇ in L, the point's own plus, on a tether, the material's flow through it;
    V = κ [ ½ Σ m (|r|² - 3 (r·v)²) + ½ Σ_i (3 vᵢᵀ I_i vᵢ - tr I_i) ]
        + Σ_strain points ½ C_j l0_j w_e max(ε_e, 0)², v = Rx(ψ)ᵀ Y0 the local vertical;
        ε_e = |∂r/∂σ| / l0 - 1 at each strain point (each element of beads, each Gauss
        point of modes) of the tether between its attachment points, so that every part
        can go slack on its own. A taut point may also carry the material's damping,
        C τ_j ε̇ (Kelvin-Voigt, τ_j the damping time), never more than to zero tension.
Masses
    satellite i carries its own mass and the tether on its reel, λ_j (L_j - l0_j): the
    tether's mass pays out from and returns to the reeling satellite; the deployed λ_j l0_j
    sits at the tether's mass points. The total Σ m_i + Σ λ_j L_j is constant. The material
    at the reel leaves (or reaches) it with the reel's velocity; the stowed tether moves
    with its satellite's centre of mass (the spool's own inertia is left out). A tether's
    mass moves along the line between its satellites' centres (the attachment points,
    r̂ from them, carry no mass), its strain is that between the attachment points.
Equations of motion
    Lagrange's equations of L = (T - V)/ν in θ with l0_j(θ) given (the reel is a driven
    constraint): ``d/dθ(∂L/∂q') - ∂L/∂q = Q``, where the θ-derivative of the momenta
    includes their dependence on l0_j and l0_j' (the masses and the material's flow), so
    the input carries l0_j'' as well. The reel's force on the material it accelerates is
    internal: total momentum and, without external torque, angular momentum are
    conserved through deployment and retrieval (Noether: L is invariant under rotations
    about X0 when κ = 0). The tension-control force Q_l acts along the line between the
    two satellites' mass centres, as on the separation l_j of the chain model.

Massless tethers (λ = 0, one element) give the chain model's equations
(:mod:`tssopt.model`) in other coordinates; tests/test_nodes.py compares the two.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from tssopt.kinematics import (
    angular_velocity,
    orbital_rate,
    rotation,
    tether_direction,
    tidal_coefficient,
)
from tssopt.model import (
    MAX_BODIES,
    OUTPUT_NAMES,
    Layout,
    accelerations_function,
    named_outputs,
)
from tssopt.node_layout import NodeLayout

__all__ = ["NODE_OUTPUT_NAMES", "NodeArrayModel", "NodeLayout", "build_node_model"]

NODE_OUTPUT_NAMES = (
    *OUTPUT_NAMES,
    "element_strain",
    "element_tension",
    "tether_points",
    "deflection",
    "centre",
    "mass_budget",
)


@dataclass(frozen=True, eq=False)
class NodeArrayModel:
    """CasADi functions of the node model; every one takes ``(theta, x, u, p)``.

    The same functions as :class:`tssopt.model.TetherArrayModel` (``lagrangian``,
    ``mass_matrix``, ``forcing``, ``residual``, ``accelerations``, ``outputs``), on the
    node coordinates, and ``chain(x)``: the chain model's state (α, φ, γ of every
    satellite; l, β, η of every tether; their θ-rates) that the laws, constraints and
    files read, and ``from_chain(x_chain, u, p)``: the node state of a chain state with
    every tether straight between its attachment points and moving with them (the start
    of a run: :func:`tssopt.equilibrium.settle_beads` then lets the tethers find their
    shape). ``outputs`` adds ``element_strain`` and ``element_tension`` (every strain
    point of every tether), ``tether_points`` (3 x points: each tether from attachment to
    attachment, line frame, relative to the centre of mass: its beads, or its shape at 17
    even σ), ``deflection`` (2 x tethers: the tether's middle from the straight line
    between its attachment points, in the orbital plane, positive ahead of the spin, and
    along the orbit normal), ``centre`` (the system's centre of mass in L: it stays on the
    orbit) and ``mass_budget`` (satellites, deployed tethers, stowed tethers).
    """

    n_bodies: int
    layout: Layout
    nodes: NodeLayout
    lagrangian: ca.Function
    mass_matrix: ca.Function
    forcing: ca.Function
    residual: ca.Function
    accelerations: ca.Function
    outputs: ca.Function
    chain: ca.Function
    from_chain: ca.Function
    end_bends: ca.Function
    output_names: tuple = NODE_OUTPUT_NAMES

    @property
    def n_coordinates(self) -> int:
        return self.nodes.n_coordinates

    @property
    def n_states(self) -> int:
        return self.nodes.n_states

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.nodes.state_names

    def evaluate_outputs(self, theta, x, u, p) -> dict[str, np.ndarray]:
        """Outputs at one point as numpy arrays."""
        return named_outputs(self, theta, x, u, p)


class _Parts:
    """The symbolic pieces of the node model (SX), built once in :func:`_build`."""

    def __init__(self, nodes: NodeLayout, layout: Layout):
        n, nt, nq = nodes.n_bodies, nodes.n_tethers, nodes.n_coordinates
        self.nodes, self.layout = nodes, layout
        self.theta = ca.SX.sym("theta")
        self.x = ca.SX.sym("x", 2 * nq)
        self.u = ca.SX.sym("u", layout.n_inputs)
        self.p = ca.SX.sym("p", layout.n_parameters)
        self.q, self.dq = self.x[:nq], self.x[nq:]
        p = self.p
        self.eccentricity = p[0]
        self.stiffness = p[1:n]
        self.masses = p[n : 2 * n]
        self.inertias = ca.reshape(p[2 * n : 5 * n], 3, n)
        self.density = p[5 * n : 5 * n + nt]
        self.whole_length = p[5 * n + nt : 5 * n + 2 * nt]
        self.reel_second = p[5 * n + 2 * nt : 5 * n + 3 * nt]
        self.damping = p[5 * n + 3 * nt : 5 * n + 4 * nt]
        u = self.u
        self.l0 = [u[layout.input_index(j, "l0")] for j in range(nt)]
        self.dl0 = [u[layout.input_index(j, "dl0")] for j in range(nt)]
        self.ddl0 = [u[layout.input_index(j, "ddl0")] for j in range(nt)]
        self.nu = orbital_rate(self.theta, self.eccentricity)
        self.kappa = tidal_coefficient(self.theta, self.eccentricity)
        self.psi, self.dpsi = self.q[nodes.psi()], self.dq[nodes.psi()]
        self.s = [self._vector(self.q, nodes.satellite_position(i)) for i in range(n)]
        self.ds = [self._vector(self.dq, nodes.satellite_position(i)) for i in range(n)]
        self.vertical = ca.vertcat(0, ca.cos(self.psi), -ca.sin(self.psi))
        self.normal = ca.DM([1, 0, 0])

    @staticmethod
    def _vector(values, indices) -> ca.SX:
        return ca.vertcat(*[values[k] if k is not None else 0 for k in indices])

    def controls(self, j: int, values) -> ca.SX:
        """Tether j's control vectors (3 x (D + 2)) in ``values`` (q, or the rates q'):
        its satellites' centres at the ends, its own between them."""
        nodes = self.nodes
        first = self._vector(values, nodes.satellite_position(j))
        last = self._vector(values, nodes.satellite_position(j + 1))
        own = [self._vector(values, vector) for vector in nodes.controls(j)]
        return ca.horzcat(first, *own, last)

    def frame_velocity(self, position):
        """(1 + ψ') X × r: the inertial velocity a point at rest in L has, per unit θ̇."""
        return (1 + self.dpsi) * ca.cross(self.normal, position)

    def tether_angle(self, j: int):
        """β_j - ψ: tether j's in-plane angle (between its satellites' centres) in L."""
        difference = self.s[j + 1] - self.s[j]
        return ca.atan2(difference[2], difference[1])

    def pitch(self, i: int):
        """α_i - ψ = (β_j - ψ) + χ_i: satellite i's pitch in L."""
        return self.tether_angle(Layout.chi_tether(i)) + self.q[self.nodes.chi(i)]

    def body_rotation(self, i: int):
        """Satellite i's body-to-line rotation Rx(α - ψ) Rz(φ) Ry(γ)."""
        nodes = self.nodes
        return rotation(self.pitch(i), self.q[nodes.phi(i)], self.q[nodes.gamma(i)])

    def attachments(self, j: int) -> tuple:
        """Tether j's attachment points (line frame): on satellite j, on satellite j+1."""
        layout, u = self.layout, self.u
        near = layout.input_index(j, "a_near")
        far = layout.input_index(j, "a_far")
        start = self.s[j] + self.body_rotation(j) @ u[near : near + 3]
        end = self.s[j + 1] + self.body_rotation(j + 1) @ u[far : far + 3]
        return start, end

    def strain_controls(self, j: int) -> ca.SX:
        """Tether j's control vectors for its strain: the attachment points at the ends."""
        start, end = self.attachments(j)
        controls = self.controls(j, self.q)
        return ca.horzcat(start, controls[:, 1:-1], end)


def _masses_and_velocities(parts: _Parts) -> list[tuple]:
    """(position, mass, inertial velocity) in L of every mass of the system.

    A satellite's own mass with its stowed tether at its centre; each tether's mass points
    with their share of λ l0 and the material's velocity.
    """
    nodes = parts.nodes
    stowed = [0] * nodes.n_bodies
    for j in range(nodes.n_tethers):
        on_reel = parts.density[j] * (parts.whole_length[j] - parts.l0[j])
        stowed[j] += (1 - parts.reel_second[j]) * on_reel
        stowed[j + 1] += parts.reel_second[j] * on_reel
    masses = [
        (parts.s[i], parts.masses[i] + stowed[i], parts.ds[i] + parts.frame_velocity(parts.s[i]))
        for i in range(nodes.n_bodies)
    ]
    for j, basis in enumerate(nodes.bases):
        controls = parts.controls(j, parts.q)
        rates = parts.controls(j, parts.dq)
        positions = ca.mtimes(controls, ca.DM(basis.mass_values.T))
        point_rates = ca.mtimes(rates, ca.DM(basis.mass_values.T))
        slopes = ca.mtimes(controls, ca.DM(basis.mass_slopes.T))
        flow = parts.dl0[j] / parts.l0[j]
        for k, fraction in enumerate(basis.mass_fractions):
            material = 1 - fraction - parts.reel_second[j]
            position = positions[:, k]
            velocity = (
                point_rates[:, k] + parts.frame_velocity(position) + material * flow * slopes[:, k]
            )
            mass = parts.density[j] * parts.l0[j] * basis.mass_weights[k]
            masses.append((position, mass, velocity))
    return masses


def _elements(parts: _Parts) -> tuple[list, list, object, object]:
    """Per strain point: strain and tension; the strain energy and the material damping's
    generalised force.

    The damping is Kelvin-Voigt's: while a point is taut its tension is C (ε + τ ε̇)
    (never below zero), τ the tether's damping time; ε̇ = ν ε' follows the tether's
    coordinates and the reel (l0'), not the attachment points' own motion.
    """
    nodes = parts.nodes
    strains, tensions = [], []
    energy = 0
    damping_force = ca.SX.zeros(nodes.n_coordinates)
    driven = ca.vertcat(parts.q, *parts.l0)
    driven_rates = ca.vertcat(parts.dq, *parts.dl0)
    for j, basis in enumerate(nodes.bases):
        slopes = ca.mtimes(parts.strain_controls(j), ca.DM(basis.strain_slopes.T))
        for e, weight in enumerate(basis.strain_weights):
            stretched = ca.norm_2(slopes[:, e])
            strain = stretched / parts.l0[j] - 1
            taut = ca.fmax(strain, 0)
            energy += 0.5 * parts.stiffness[j] * parts.l0[j] * weight * taut**2
            rate = parts.nu * ca.jtimes(strain, driven, driven_rates)
            damped = ca.if_else(
                strain > 0,
                ca.fmax(parts.stiffness[j] * parts.damping[j] * rate, -parts.stiffness[j] * taut),
                0,
            )
            # The damping's virtual work: -tension δ(length of the point's share).
            damping_force -= damped * weight * ca.gradient(stretched, parts.q)
            strains.append(strain)
            tensions.append(parts.stiffness[j] * taut + damped)
    return strains, tensions, energy, damping_force


def _chain_state(parts: _Parts):
    """The chain model's (q, q') of the node state: α, φ, γ; l, β, η; their rates."""
    nodes = parts.nodes
    q = []
    for i in range(nodes.n_bodies):
        q += [parts.psi + parts.pitch(i), parts.q[nodes.phi(i)], parts.q[nodes.gamma(i)]]
    for j in range(nodes.n_tethers):
        difference = parts.s[j + 1] - parts.s[j]
        length = ca.norm_2(difference)
        q += [length, parts.psi + parts.tether_angle(j), ca.asin(-difference[0] / length)]
    q = ca.vertcat(*q)
    return ca.vertcat(q, ca.jtimes(q, parts.q, parts.dq))


def _tether_points(parts: _Parts) -> list:
    """Every tether's shape from attachment point to attachment point (line frame)."""
    columns = []
    for j, basis in enumerate(parts.nodes.bases):
        columns.append(ca.mtimes(parts.strain_controls(j), ca.DM(basis.shape_values.T)))
    return columns


def _deflections(parts: _Parts) -> ca.SX:
    """(in-plane, out-of-plane) offset of every tether's middle from its attachment chord."""
    columns = []
    for j, basis in enumerate(parts.nodes.bases):
        start, end = parts.attachments(j)
        middle = ca.mtimes(parts.strain_controls(j), ca.DM(basis.middle()))
        along = (end - start) / ca.norm_2(end - start)
        offset = middle - start
        offset = offset - ca.dot(offset, along) * along
        ahead = ca.cross(parts.normal, along)
        columns.append(ca.vertcat(ca.dot(offset, ahead), offset[0]))
    return ca.horzcat(*columns)


def _tether_outputs(parts: _Parts, tensions) -> tuple[list, list, list]:
    """Per tether: the attachment points' distance, the strain of that chord and the
    tension at the reel's end (its first or last strain point)."""
    distances, overall_strains, reel_tensions = [], [], []
    first = 0
    for j, basis in enumerate(parts.nodes.bases):
        start, end = parts.attachments(j)
        distance = ca.norm_2(end - start)
        distances.append(distance)
        overall_strains.append((distance - parts.l0[j]) / parts.l0[j])
        last = first + basis.strain_points - 1
        reel_tensions.append(
            (1 - parts.reel_second[j]) * tensions[first] + parts.reel_second[j] * tensions[last]
        )
        first = last + 1
    return distances, overall_strains, reel_tensions


def _mass_budget(parts: _Parts) -> ca.SX:
    """(satellites, deployed tethers, stowed tethers): their sum is constant."""
    tethers = range(parts.nodes.n_tethers)
    deployed = sum(parts.density[j] * parts.l0[j] for j in tethers)
    on_reels = sum(parts.density[j] * (parts.whole_length[j] - parts.l0[j]) for j in tethers)
    return ca.vertcat(ca.sum1(parts.masses), deployed, on_reels)


def _rotational(parts: _Parts):
    """The satellites' rotational kinetic energy, their bodies' tidal potential and
    their spin angular momentum (orbital-frame components)."""
    nodes, q, dq = parts.nodes, parts.q, parts.dq
    rotational, body_tidal = 0, 0
    body_momentum = ca.DM.zeros(3, 1)
    for i in range(nodes.n_bodies):
        pitch, phi, gamma = parts.pitch(i), q[nodes.phi(i)], q[nodes.gamma(i)]
        rates = ca.jtimes(pitch, q, dq), dq[nodes.phi(i)], dq[nodes.gamma(i)]
        inertia = parts.inertias[:, i]
        omega = angular_velocity(1, phi, gamma, parts.dpsi + rates[0], rates[1], rates[2])
        rotational += 0.5 * ca.dot(omega, inertia * omega)
        body_to_orbit = rotation(parts.psi + pitch, phi, gamma)
        vertical_body = body_to_orbit.T @ ca.DM([0, 1, 0])
        body_tidal += 0.5 * (3 * ca.dot(vertical_body, inertia * vertical_body) - ca.sum1(inertia))
        body_momentum += body_to_orbit @ (inertia * omega)
    return rotational, body_tidal, body_momentum


def _build(n_bodies: int, tethers: tuple) -> NodeArrayModel:
    nodes = NodeLayout(n_bodies, tethers)
    layout = Layout(n_bodies, formulation="nodes")
    parts = _Parts(nodes, layout)
    theta, x, u, p, q, dq = parts.theta, parts.x, parts.u, parts.p, parts.q, parts.dq
    nq = nodes.n_coordinates

    masses = _masses_and_velocities(parts)
    translational = sum(0.5 * mass * ca.dot(velocity, velocity) for _, mass, velocity in masses)
    point_tidal = sum(
        0.5 * mass * (ca.dot(r, r) - 3 * ca.dot(r, parts.vertical) ** 2) for r, mass, _ in masses
    )
    total_mass = sum(mass for _, mass, _ in masses)
    centre = sum(mass * r for r, mass, _ in masses) / total_mass
    rotational, body_tidal, body_momentum = _rotational(parts)
    strains, tensions, strain_energy, damping_force = _elements(parts)
    gravity = parts.kappa * (point_tidal + body_tidal)
    kinetic = parts.nu**2 * (translational + rotational)
    lagrangian = (kinetic - gravity - strain_energy) / parts.nu

    chain_state = _chain_state(parts)
    generalised_force = damping_force
    for j in range(nodes.n_tethers):
        separation = chain_state[3 * n_bodies + 3 * j]
        generalised_force += u[layout.input_index(j, "Q_l")] * ca.gradient(separation, q)
    momenta = ca.gradient(lagrangian, dq)
    # d/dθ of the momenta along the motion: q'' and (q', 1, l0', l0'') in (q, θ, l0, l0').
    ddq = ca.SX.sym("ddq", nq)
    driven = ca.vertcat(q, theta, *parts.l0, *parts.dl0)
    driven_rates = ca.vertcat(dq, 1, *parts.dl0, *parts.ddl0)
    momentum_rate_without_ddq = ca.jtimes(momenta, driven, driven_rates)
    total_momentum_rate = ca.jtimes(momenta, dq, ddq) + momentum_rate_without_ddq
    force_terms = ca.gradient(lagrangian, q) + generalised_force / parts.nu
    residual = total_momentum_rate - force_terms

    angular_momentum = 0
    for r, mass, velocity in masses:
        angular_momentum += mass * ca.cross(r - centre, velocity)
    rotate = _rotation_x(parts.psi)
    angular_momentum = parts.nu * (rotate @ angular_momentum + body_momentum)
    whole_line_rotation = ca.DM.zeros(nq)
    whole_line_rotation[nodes.psi()] = 1
    chi = ca.vertcat(
        *[
            chain_state[3 * i] - chain_state[3 * n_bodies + 3 * layout.chi_tether(i) + 1]
            for i in range(n_bodies)
        ]
    )
    distances, overall_strains, reel_tensions = _tether_outputs(parts, tensions)
    outputs = [
        ca.vertcat(*distances),
        ca.vertcat(*overall_strains),
        ca.vertcat(*reel_tensions),
        ca.horzcat(*[rotate @ (s - centre) for s in parts.s]),
        chi,
        angular_momentum,
        ca.dot(dq, momenta) - lagrangian,
        -ca.jtimes(gravity, q, whole_line_rotation),
        ca.vertcat(*strains),
        ca.vertcat(*tensions),
        ca.horzcat(*[points - centre for points in _tether_points(parts)]),
        _deflections(parts),
        centre,
        _mass_budget(parts),
    ]
    args, names = [theta, x, u, p], ["theta", "x", "u", "p"]

    def function(name, outputs, output_names):
        return ca.Function(name, args, outputs, names, output_names)

    mass_matrix = function("mass_matrix", [ca.jacobian(momenta, dq)], ["M"])
    forcing = function("forcing", [force_terms - momentum_rate_without_ddq], ["F"])
    residual_jacobian = ca.Function(
        "residual_jacobian",
        [*args, ddq],
        [ca.jacobian(residual, ca.vertcat(*args))],
        [*names, "ddq"],
        ["jacobian"],
    )
    return NodeArrayModel(
        n_bodies=n_bodies,
        layout=layout,
        nodes=nodes,
        lagrangian=function("lagrangian", [lagrangian], ["L"]),
        mass_matrix=mass_matrix,
        forcing=forcing,
        residual=ca.Function("residual", [*args, ddq], [residual], [*names, "ddq"], ["residual"]),
        accelerations=accelerations_function(mass_matrix, forcing, residual_jacobian, names),
        outputs=function("outputs", outputs, list(NODE_OUTPUT_NAMES)),
        chain=ca.Function("chain", [x], [chain_state], ["x"], ["x_chain"]),
        from_chain=_from_chain(parts),
        end_bends=_end_bends(parts),
    )


def _end_bends(parts: _Parts) -> ca.Function:
    """``(x, u) -> bends``: how far each tether leaves its attachment points off their chord.

    Per tether j the in-plane angle [rad] from the chord between its attachment points to
    its direction at its first end and at its last (its first and last element, or the
    modal shape's slope): ``(δ_1,near, δ_1,far, δ_2,near, ...)``. A straight tether (a
    massless one) has none; the offset law adds them to the line's angle β_j, so that it
    feeds back each satellite's pitch relative to the tether where it holds it
    (:meth:`tssopt.control.OffsetControl.commanded`).
    """
    bends = []
    for j, basis in enumerate(parts.nodes.bases):
        start, end = parts.attachments(j)
        chord = end - start
        chord_angle = ca.atan2(chord[2], chord[1])
        controls = parts.strain_controls(j)
        for slope in basis.end_slopes:
            direction = ca.mtimes(controls, ca.DM(slope))
            bends.append(_wrapped(ca.atan2(direction[2], direction[1]) - chord_angle))
    return ca.Function("end_bends", [parts.x, parts.u], [ca.vertcat(*bends)], ["x", "u"], ["bends"])


def _from_chain(parts: _Parts) -> ca.Function:
    """``(x_chain, u, p) -> x``: the node state of a chain state, tethers straight.

    The beads sit evenly between the attachment points (a mode's amplitude is 0) and move
    with them; the centre of mass is at the orbit's point, at rest (its place and the
    tether's and the reel's masses move together as l0 changes).
    """
    nodes, layout = parts.nodes, parts.layout
    n, nt = nodes.n_bodies, nodes.n_tethers
    chain_layout = Layout(n)
    x_chain = ca.SX.sym("x_chain", chain_layout.n_states)
    q_chain, dq_chain = x_chain[: chain_layout.n_coordinates], x_chain[chain_layout.n_coordinates :]
    u = parts.u
    satellites = [ca.DM.zeros(3, 1)]
    for j in range(nt):
        direction = tether_direction(q_chain[chain_layout.beta(j)], q_chain[chain_layout.eta(j)])
        satellites.append(satellites[-1] + q_chain[chain_layout.length(j)] * direction)
    attitude = [
        rotation(
            q_chain[chain_layout.alpha(i)],
            q_chain[chain_layout.phi(i)],
            q_chain[chain_layout.gamma(i)],
        )
        for i in range(n)
    ]
    own = {}  # (tether, control vector) -> its value (orbital frame before the shift)
    for j, basis in enumerate(nodes.bases):
        if basis.kind != "beads":
            continue
        near, far = layout.input_index(j, "a_near"), layout.input_index(j, "a_far")
        start = satellites[j] + attitude[j] @ u[near : near + 3]
        end = satellites[j + 1] + attitude[j + 1] @ u[far : far + 3]
        for k in range(basis.controls):
            own[j, k] = start + ((k + 1) / (basis.controls + 1)) * (end - start)
    # The centre of mass, with every tether's mass on its straight line.
    weighted, total = 0, 0
    for i in range(n):
        mass = parts.masses[i]
        for j in range(nt):
            on_reel = parts.density[j] * (parts.whole_length[j] - parts.l0[j])
            if j == i:
                mass = mass + (1 - parts.reel_second[j]) * on_reel
            if j + 1 == i:
                mass = mass + parts.reel_second[j] * on_reel
        weighted, total = weighted + mass * satellites[i], total + mass
    for j, basis in enumerate(nodes.bases):
        controls = [satellites[j]]
        controls += [own.get((j, k), ca.DM.zeros(3, 1)) for k in range(basis.controls)]
        controls.append(satellites[j + 1])
        if basis.kind == "modes":  # the straight line: amplitudes 0, no offset in the sum
            controls[1:-1] = [ca.DM.zeros(3, 1)] * basis.controls
        points = ca.mtimes(ca.horzcat(*controls), ca.DM(basis.mass_values.T))
        for k, weight in enumerate(basis.mass_weights):
            mass = parts.density[j] * parts.l0[j] * weight
            weighted, total = weighted + mass * points[:, k], total + mass
    centre = weighted / total
    chord = satellites[-1] - satellites[0]
    psi = q_chain[chain_layout.beta(0)] + _wrapped(
        ca.atan2(chord[2], chord[1]) - q_chain[chain_layout.beta(0)]
    )
    back = _rotation_x(psi).T
    q = ca.SX.zeros(nodes.n_coordinates)
    q[nodes.psi()] = psi
    for i in range(n):
        tether = chain_layout.chi_tether(i)
        q[nodes.chi(i)] = q_chain[chain_layout.alpha(i)] - q_chain[chain_layout.beta(tether)]
        q[nodes.phi(i)] = q_chain[chain_layout.phi(i)]
        q[nodes.gamma(i)] = q_chain[chain_layout.gamma(i)]
        local = back @ (satellites[i] - centre)
        for axis, index in enumerate(nodes.satellite_position(i)):
            if not (i == n - 1 and axis == 2):
                q[index] = local[axis]
    for (j, k), value in own.items():
        local = back @ (value - centre)
        for axis, index in enumerate(nodes.controls(j)[k]):
            q[index] = local[axis]
    # The state's rates: the chain's, and l0' moving the centre of mass (the masses shift).
    driven = ca.vertcat(q_chain, *parts.l0)
    driven_rates = ca.vertcat(dq_chain, *parts.dl0)
    rates = ca.jtimes(q, driven, driven_rates)
    return ca.Function(
        "from_chain", [x_chain, u, parts.p], [ca.vertcat(q, rates)], ["x_chain", "u", "p"], ["x"]
    )


def _wrapped(angle):
    """angle in (-π, π]."""
    return ca.atan2(ca.sin(angle), ca.cos(angle))


def _rotation_x(angle):
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


@functools.cache
def build_node_model(n_bodies: int, tethers: tuple) -> NodeArrayModel:
    """The node model of ``n_bodies`` satellites whose tethers are ``tethers``, built once.

    Parameters
    ----------
    n_bodies : int
        Number of satellites n >= 2.
    tethers : tuple of (str, int, int)
        Each tether's discretisation (:class:`NodeLayout`): ``("beads", 1, 0)`` a massless
        tether or one whose mass rides its satellites.
    """
    if not (isinstance(n_bodies, int | np.integer) and 2 <= n_bodies <= MAX_BODIES):
        raise ValueError(f"n_bodies = {n_bodies!r}: must be an integer in [2, {MAX_BODIES}]")
    tethers = tuple((str(kind), int(count), int(axial)) for kind, count, axial in tethers)
    return _build(int(n_bodies), tethers)
