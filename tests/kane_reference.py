"""An independent derivation of the two-body equations: Kane's method in sympy.physics.mechanics.

Nothing here is shared with ``tssopt.model``: the kinematics come from sympy's reference
frames (angular velocities and point velocities by its own frame algebra), the dynamics
from Kane's method in the time domain, and the loads are applied as vectors:

- gravity gradient on each point mass: F = -κ m (ρ - 3 (ρ·Y0) Y0);
- gravity-gradient torque on each body: τ = 3 κ Y0 x (I·Y0);
- tether tension T = C max(ε, 0) along the line between the attachment points;
- the generalised force Q on l as equal and opposite forces along the line of centres.

Time is in units of 1/Ω (so θ̇ = ν(θ)); the result is converted to θ as independent
variable: q̇ = ν q', q̈ = ν² q'' + ν ν_θ q'.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp
import sympy.physics.mechanics as me


@functools.lru_cache(maxsize=1)
def _two_body_kane():
    q = me.dynamicsymbols("a1 p1 g1 a2 p2 g2 l b h")
    u = me.dynamicsymbols("u1:10")
    theta = me.dynamicsymbols("theta")
    a1, p1, g1, a2, p2, g2, length, beta, eta = q
    m1, m2, kappa, tension, force = sp.symbols("m1 m2 kappa T Q")
    ix1, iy1, iz1, ix2, iy2, iz2 = sp.symbols("Ix1 Iy1 Iz1 Ix2 Iy2 Iz2")
    o1 = sp.symbols("o1x o1y o1z")
    o2 = sp.symbols("o2x o2y o2z")

    inertial = me.ReferenceFrame("N")
    orbit = inertial.orientnew("O", "Axis", (theta, inertial.x))
    body1 = orbit.orientnew("B1", "Body", (a1, p1, g1), "XZY")
    body2 = orbit.orientnew("B2", "Body", (a2, p2, g2), "XZY")
    line = orbit.orientnew("L", "Body", (beta, eta, 0), "XZY")

    centre = me.Point("S")
    centre.set_vel(inertial, 0)
    centre1 = centre.locatenew("P1", -m2 / (m1 + m2) * length * line.y)
    centre2 = centre.locatenew("P2", m1 / (m1 + m2) * length * line.y)
    for point in (centre1, centre2):
        point.set_vel(inertial, point.pos_from(centre).dt(inertial))
    end1 = centre1.locatenew("A", o1[0] * body1.x + o1[1] * body1.y + o1[2] * body1.z)
    end2 = centre2.locatenew("B", o2[0] * body2.x + o2[1] * body2.y + o2[2] * body2.z)
    end1.v2pt_theory(centre1, inertial, body1)
    end2.v2pt_theory(centre2, inertial, body2)

    inertia1 = me.inertia(body1, ix1, iy1, iz1)
    inertia2 = me.inertia(body2, ix2, iy2, iz2)
    sat1 = me.RigidBody("S1", centre1, body1, m1, (inertia1, centre1))
    sat2 = me.RigidBody("S2", centre2, body2, m2, (inertia2, centre2))

    vertical = orbit.y
    loads = []
    for point, mass in ((centre1, m1), (centre2, m2)):
        rho = point.pos_from(centre)
        loads.append((point, -kappa * mass * (rho - 3 * rho.dot(vertical) * vertical)))
    for frame, inertia in ((body1, inertia1), (body2, inertia2)):
        loads.append((frame, 3 * kappa * vertical.cross(inertia.dot(vertical))))
    span = end2.pos_from(end1)
    direction = span / sp.sqrt(span.dot(span))
    loads.append((end1, tension * direction))
    loads.append((end2, -tension * direction))
    loads.append((centre2, force * line.y))
    loads.append((centre1, -force * line.y))

    kinematics = [qi.diff() - ui for qi, ui in zip(q, u, strict=True)]
    kane = me.KanesMethod(inertial, q_ind=q, u_ind=u, kd_eqs=kinematics)
    kane.kanes_equations([sat1, sat2], loads)

    rate, acceleration = sp.symbols("thetadot thetaddot")
    theta_value = sp.Symbol("th")
    q_values = sp.symbols("q0:9")
    u_values = sp.symbols("u0:9")
    replacements = {theta.diff(me.dynamicsymbols._t, 2): acceleration, theta.diff(): rate}
    mass_matrix = kane.mass_matrix.subs(replacements)
    forcing = kane.forcing.subs(replacements)
    plain = dict(
        zip(
            list(u) + list(q) + [theta],
            list(u_values) + list(q_values) + [theta_value],
            strict=True,
        )
    )
    mass_matrix = me.msubs(mass_matrix, plain)
    forcing = me.msubs(forcing, plain)
    arguments = [
        theta_value,
        rate,
        acceleration,
        q_values,
        u_values,
        m1,
        m2,
        (ix1, iy1, iz1),
        (ix2, iy2, iz2),
        o1,
        o2,
        kappa,
        tension,
        force,
    ]
    distance = me.msubs(sp.sqrt(span.dot(span)), plain)
    return (
        sp.lambdify(arguments, mass_matrix, "numpy"),
        sp.lambdify(arguments, forcing, "numpy"),
        sp.lambdify(arguments, distance, "numpy"),
    )


def two_body_accelerations(theta, x, u, system):
    """q'' of the two-body model at (θ, x, u) by Kane's method, and its time-domain mass matrix.

    Parameters follow tssopt's conventions (state order, inputs per tether) only at this
    boundary; the derivation itself is independent.
    """
    mass_matrix_f, forcing_f, distance_f = _two_body_kane()
    e = system.eccentricity
    nu = (1 + e * np.cos(theta)) ** 2 / (1 - e**2) ** 1.5
    dnu = 2 * (1 + e * np.cos(theta)) * (-e * np.sin(theta)) / (1 - e**2) ** 1.5
    kappa = ((1 + e * np.cos(theta)) / (1 - e**2)) ** 3
    q, dq = np.asarray(x[:9]), np.asarray(x[9:])
    rate = nu
    acceleration = nu * dnu
    speeds = nu * dq
    l0 = u[0]
    near, far = u[2:5], u[5:8]
    force = u[8]
    m1, m2 = system.masses
    inertia1, inertia2 = system.inertias
    common = (theta, rate, acceleration, q, speeds, m1, m2, inertia1, inertia2, near, far, kappa)
    distance = distance_f(*common, 0.0, 0.0)
    strain = (distance - l0) / l0
    tension = system.stiffness[0] * max(strain, 0.0)
    args = (*common, tension, force)
    mass_matrix = np.asarray(mass_matrix_f(*args), dtype=float)
    forcing = np.asarray(forcing_f(*args), dtype=float).ravel()
    speed_rates = np.linalg.solve(mass_matrix, forcing)
    return (speed_rates - nu * dnu * dq) / nu**2, mass_matrix
