"""Rotations, angular velocities and the Keplerian orbit, as CasADi expressions.

Frames (Kumar & Yasaka 2005, Fig. 1): the orbital frame X0 Y0 Z0 has its origin at the
system centre of mass, X0 along the orbit normal, Y0 along the local vertical (away
from Earth) and Z0 = X0 x Y0 (along the orbital velocity of a circular orbit). It
rotates about X0 at the true-anomaly rate dθ/dt.

A satellite's body frame follows from three successive rotations: pitch α about X0,
roll φ about the new Z, yaw γ about the new Y, so body-to-orbital components are
``R = Rx(α) Rz(φ) Ry(γ)``. A tether's direction follows from β about X0 (in-plane
swing from the local vertical, positive in the sense of the orbital motion, so the
inertial spin rate of the line is Ω(1 + β') in a circular orbit) and η about the new Z
(out-of-plane swing): ``e = Rx(β) Rz(η) (0, 1, 0)``.

Every function accepts CasADi SX/MX symbols or plain floats.
"""

from __future__ import annotations

import casadi as ca

__all__ = [
    "angular_velocity",
    "orbital_rate",
    "rotation",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "tether_direction",
    "tidal_coefficient",
]


def rotation_x(angle):
    """Rotation matrix about x by ``angle`` [rad] (body-to-parent components)."""
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def rotation_y(angle):
    """Rotation matrix about y by ``angle`` [rad] (body-to-parent components)."""
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def rotation_z(angle):
    """Rotation matrix about z by ``angle`` [rad] (body-to-parent components)."""
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def rotation(alpha, phi, gamma):
    """Body-to-orbital rotation ``Rx(α) Rz(φ) Ry(γ)`` of the paper's pitch-roll-yaw sequence."""
    return rotation_x(alpha) @ rotation_z(phi) @ rotation_y(gamma)


def angular_velocity(frame_rate, phi, gamma, dalpha, dphi, dgamma):
    """Inertial angular velocity of a satellite in body components.

    Parameters
    ----------
    frame_rate : scalar
        Rotation rate of the orbital frame about X0 (dθ/dt, or 1 when rates are per
        radian of true anomaly).
    phi, gamma : scalar
        Roll and yaw angles [rad]; pitch does not enter (it is about X0).
    dalpha, dphi, dgamma : scalar
        Euler-angle rates, in the same time unit as ``frame_rate``.

    Returns
    -------
    casadi expression, shape (3, 1)
        ``Ry(γ)ᵀ Rz(φ)ᵀ (θ' + α') X + Ry(γ)ᵀ φ' Z + γ' Y`` in body axes.
    """
    ry_t = rotation_y(gamma).T
    about_x = ry_t @ rotation_z(phi).T @ ca.vertcat(frame_rate + dalpha, 0, 0)
    about_z = ry_t @ ca.vertcat(0, 0, dphi)
    return about_x + about_z + ca.vertcat(0, dgamma, 0)


def tether_direction(beta, eta):
    """Unit vector ``Rx(β) Rz(η) Y`` from satellite j to satellite j+1, orbital components."""
    return ca.vertcat(-ca.sin(eta), ca.cos(eta) * ca.cos(beta), ca.cos(eta) * ca.sin(beta))


def orbital_rate(theta, eccentricity):
    """Nondimensional true-anomaly rate ν(θ) = (dθ/dt) / Ω = (1 + e cos θ)² / (1 - e²)^{3/2}.

    Keplerian orbit with mean motion Ω; ν = 1 for a circular orbit.
    """
    return (1 + eccentricity * ca.cos(theta)) ** 2 / (1 - eccentricity**2) ** 1.5


def tidal_coefficient(theta, eccentricity):
    """Nondimensional gravity-gradient strength κ(θ) = μ / (R³ Ω²) = ((1 + e cos θ)/(1 - e²))³.

    R = a (1 - e²) / (1 + e cos θ) is the orbit radius and Ω² = μ / a³.
    """
    return ((1 + eccentricity * ca.cos(theta)) / (1 - eccentricity**2)) ** 3
