"""The closed forms of Kumar & Yasaka (2005), eqs. (2)-(16), as plain functions.

Each docstring names its equation and says where the printed equation is garbled
(OCR) or inconsistent, and which reading is implemented. Nondimensional throughout:
lengths in L_ref, rates per radian of true anomaly, C = EA/(m2 L_ref Ω²).

The offset convention is tssopt's: a radial offset r̂ on the facing sides of two
satellites adds 2r̂ to the centre distance (the paper's -b̂_11 + b̂_21).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.optimize
from scipy.special import ellipj, ellipk

from tssopt.params import TWO_PI

__all__ = [
    "SQRT3",
    "deployment_limit_three_body",
    "deployment_limit_two_body",
    "elliptic_spin",
    "gravity_centrifugal_load",
    "mass_fractions",
    "rotates",
    "rotation_period",
    "sine_law",
    "sine_law_higher_derivatives",
    "spin_rate_after_three_body",
    "spin_rate_after_two_body",
    "spin_rate_from_tether_period",
    "strain_corrected_spin_rate",
    "taut_stiffness_three_body",
    "taut_stiffness_two_body",
    "tether_period",
    "three_body_coefficients",
    "three_body_strains",
    "two_body_separation",
    "two_body_strain",
]

SQRT3 = math.sqrt(3.0)


def sine_law(theta, *, start_length, final_length, duration, start=0.0):
    """Eq. (2): the sine deployment/retrieval law and its rate.

    ``l0 = l_s + (l_f - l_s) sin[(θ - θ0)/4τ]`` and
    ``l0' = [(l_f - l_s)/4τ] cos[(θ - θ0)/4τ]`` for ``0 <= θ - θ0 < 2πτ``; l_f and 0
    afterwards (and l_s, 0 before the start). τ and θ0 in orbits.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        l0(θ) and l0'(θ).
    """
    theta = np.asarray(theta, dtype=float)
    elapsed = theta - TWO_PI * start
    phase = elapsed / (4 * duration)
    inside = (elapsed >= 0) & (elapsed < TWO_PI * duration)
    change = final_length - start_length
    length = np.where(
        inside,
        start_length + change * np.sin(phase),
        np.where(elapsed < 0, start_length, final_length),
    )
    rate = np.where(inside, change / (4 * duration) * np.cos(phase), 0.0)
    return length, rate


def sine_law_higher_derivatives(theta, *, start_length, final_length, duration, start=0.0):
    """The second and third derivatives of the sine law (2) in its window (zero outside).

    l0" = -(Δ/4τ)² sin φ and l0''' = -(Δ/4τ)³ cos φ, φ = (θ - θ0)/4τ, Δ = l_f - l_s.
    """
    theta = np.asarray(theta, dtype=float)
    elapsed = theta - TWO_PI * start
    phase = elapsed / (4 * duration)
    inside = (elapsed >= 0) & (elapsed < TWO_PI * duration)
    change = final_length - start_length
    acceleration = np.where(inside, -change / (4 * duration) ** 2 * np.sin(phase), 0.0)
    jerk = np.where(inside, -change / (4 * duration) ** 3 * np.cos(phase), 0.0)
    return acceleration, jerk


def gravity_centrifugal_load(spin_rate, beta=0.0):
    """p4 = (1 + β')² - 1 + 3 cos² β: centrifugal plus gravity-gradient load along the line.

    The outward specific force on a point at distance ρ along a line spinning rigidly at
    β' at angle β from the local vertical (circular orbit) is p4 ρ (eqs. 3-4).
    """
    return (1 + spin_rate) ** 2 - 1 + 3 * np.cos(beta) ** 2


def two_body_strain(spin_rate, unstretched_length, *, C, f=1.0, offset=0.0, beta=0.0):
    """Eq. (4): ε = p4 (l0 + 2r̂) / [C (1 + 1/f) - p4 l0], two bodies, steady spin."""
    load = gravity_centrifugal_load(spin_rate, beta)
    return load * (unstretched_length + 2 * offset) / (C * (1 + 1 / f) - load * unstretched_length)


def two_body_separation(spin_rate, unstretched_length, *, C, f=1.0, offset=0.0, beta=0.0):
    """Eq. (4): l = C (1 + 1/f) (l0 + 2r̂) / [C (1 + 1/f) - p4 l0], the centre distance."""
    load = gravity_centrifugal_load(spin_rate, beta)
    stiffness = C * (1 + 1 / f)
    return stiffness * (unstretched_length + 2 * offset) / (stiffness - load * unstretched_length)


def mass_fractions(f1, f2):
    """μ1, μ2, μ3 = m1/m, m2/m, m3/m of three bodies (eqs. 7-8), f_i = m1/m_{i+1}."""
    total = 1 + f1 + f1 / f2
    return f1 / total, 1 / total, (f1 / f2) / total


def three_body_coefficients(f1, f2):
    """p1, p2, p3 of eq. (3) as printed, and the coupling coefficient m μ1 μ3 of eqs. (7)-(8).

    p1 = m μ1 (μ2 + μ3) and p2 = m μ3 (μ1 + μ2) are the direct terms of the static
    balance; the printed p3 = f1 (f1/f2)(3 + f1 + f1/f2)/(1 + f1 + f1/f2)² is not its
    coupling term, which is m μ1 μ3 = f1 (f1/f2)/(1 + f1 + f1/f2) (NOTES.md).

    Returns
    -------
    dict
        ``p1``, ``p2``, ``p3_printed``, ``coupling``.
    """
    total = 1 + f1 + f1 / f2
    return {
        "p1": f1 * (1 + f1 / f2) / total,
        "p2": (f1 / f2) * (1 + f1) / total,
        "p3_printed": f1 * (f1 / f2) * (3 + f1 + f1 / f2) / total**2,
        "coupling": f1 * (f1 / f2) / total,
    }


def three_body_strains(
    spin_rate, lengths, *, C, f1=1.0, f2=1.0, offset=0.0, beta=0.0, printed=False
):
    """Eq. (3): the two strains of a three-body line in steady spin.

    ``printed=False`` (default) solves the static balance that eq. (3) is Cramer's rule
    of: (C/p_j - p4 l_j0) ε_j - p4 (c/p_j) l_k0 ε_k = p4 (d_j + (c/p_j) d_k), with
    d_j = l_j0 + 2r̂ and the coupling c = m μ1 μ3. ``printed=True`` evaluates eq. (3) as
    printed: p3 for c, and without the factor p4 l_k0 on the last numerator term and
    with d_j d_k for l_j0 l_k0 in the denominator (1.35e-4 instead of 1.10e-4 for three
    equal bodies at l0 = 1000, β' = 2). ``C`` is one value for both tethers.
    """
    load = gravity_centrifugal_load(spin_rate, beta)
    coefficients = three_body_coefficients(f1, f2)
    p = (coefficients["p1"], coefficients["p2"])
    lengths = np.broadcast_to(np.asarray(lengths, dtype=float), (2,))
    d = lengths + 2 * offset
    strains = []
    for j, k in ((0, 1), (1, 0)):
        if printed:
            c = coefficients["p3_printed"]
            numerator = load * (
                (d[j] + c / p[j] * d[k]) * C / p[k]
                - load * lengths[k] * (d[j] + c / p[j] * d[k])
                + c / p[j] * (d[k] + c / p[k] * d[j])
            )
            denominator = (C / p[j] - load * lengths[j]) * (C / p[k] - load * lengths[k]) - (
                c**2 / (p[0] * p[1]) * d[j] * d[k] * load**2
            )
        else:
            c = coefficients["coupling"]
            numerator = load * (
                (d[j] + c / p[j] * d[k]) * (C / p[k] - load * lengths[k])
                + c / p[j] * load * lengths[k] * (d[k] + c / p[k] * d[j])
            )
            denominator = (C / p[j] - load * lengths[j]) * (C / p[k] - load * lengths[k]) - (
                c**2 / (p[0] * p[1]) * lengths[j] * lengths[k] * load**2
            )
        strains.append(numerator / denominator)
    return np.array(strains)


def taut_stiffness_two_body(spin_rate, unstretched_length, *, f=1.0):
    """Eq. (6): the tether stays taut in steady spin if C > [l0/(1 + 1/f)] p5.

    p5 = (1 + β')² + 2 is p4 at β = 0, its largest value over a turn: eq. (6) keeps the
    denominator of eq. (4) positive. Returns the right-hand side, the least C.
    """
    p5 = (1 + spin_rate) ** 2 + 2
    return unstretched_length / (1 + 1 / f) * p5


def taut_stiffness_three_body(spin_rate, lengths, *, f1=1.0, f2=1.0, offset=0.0, coupling="model"):
    """Eq. (5): C > p_k l_k0 p5 [1 + (p3/p_j)(d_k + (p3/p_k) d_j)/(d_j + (p3/p_j) d_k)].

    Returns the larger right-hand side of j = 1, 2 (the least C for both tethers), with
    d_j = l_j0 + 2r̂. ``coupling="model"`` uses m μ1 μ3 for p3 (see
    :func:`three_body_coefficients`), ``"printed"`` the paper's p3.
    """
    p5 = (1 + spin_rate) ** 2 + 2
    coefficients = three_body_coefficients(f1, f2)
    p = (coefficients["p1"], coefficients["p2"])
    c = coefficients["coupling" if coupling == "model" else "p3_printed"]
    lengths = np.broadcast_to(np.asarray(lengths, dtype=float), (2,))
    d = lengths + 2 * offset
    bounds = []
    for j, k in ((0, 1), (1, 0)):
        ratio = (d[k] + c / p[k] * d[j]) / (d[j] + c / p[j] * d[k])
        bounds.append(p[k] * lengths[k] * p5 * (1 + c / p[j] * ratio))
    return max(bounds)


def spin_rate_after_three_body(spin_rate, start_lengths, final_lengths, *, f1=1.0, f2=1.0):
    """Eq. (9): β_f' from the conservation of angular momentum (rigid tethers).

    ``(1 + β_f') J_f = (1 + β0') J_s`` with
    J = μ1(μ2 + μ3) l1² + μ3(μ1 + μ2) l2² + 2 μ1 μ3 l1 l2.
    """
    mu1, mu2, mu3 = mass_fractions(f1, f2)

    def inertia(lengths):
        l1, l2 = np.broadcast_to(np.asarray(lengths, dtype=float), (2,))
        return mu1 * (mu2 + mu3) * l1**2 + mu3 * (mu1 + mu2) * l2**2 + 2 * mu1 * mu3 * l1 * l2

    return inertia(start_lengths) / inertia(final_lengths) * (1 + spin_rate) - 1


def spin_rate_after_two_body(spin_rate, start_length, final_length):
    """Eq. (10): β_f' = (l_s/l_f)² (1 + β0') - 1 (rigid tether, angular momentum kept)."""
    return (start_length / final_length) ** 2 * (1 + spin_rate) - 1


def rotates(spin_rate, beta):
    """Eq. (11): |β'| > √3 |cos β|, the condition for the line to keep rotating."""
    return np.abs(spin_rate) > SQRT3 * np.abs(np.cos(beta))


def elliptic_spin(theta, spin_rate):
    """Eq. (12): the rotating rigid dumbbell, β'' + 3 sin β cos β = 0, β(0) = 0, β'(0) = β0'.

    sin β = sn(β0' θ, k), k = √3/|β0'| < 1. The printed β = asin(sn) folds β into ±90°;
    the rotating solution is the Jacobi amplitude β = am(β0' θ, k), with β' = β0' dn.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        β(θ) and β'(θ).
    """
    k = SQRT3 / abs(spin_rate)
    if not k < 1:
        raise ValueError(f"spin_rate = {spin_rate!r}: eq. (12) needs |β0'| > √3 (a rotating line)")
    sign = math.copysign(1.0, spin_rate)
    _, _, dn, amplitude = ellipj(abs(spin_rate) * np.asarray(theta, dtype=float), k**2)
    return sign * amplitude, spin_rate * dn


def rotation_period(spin_rate):
    """One full turn of β by eq. (12): 4 K(k)/|β0'| [rad of θ], k = √3/|β0'|."""
    k = SQRT3 / abs(spin_rate)
    return 4 * ellipk(k**2) / abs(spin_rate)


def tether_period(spin_rate):
    """The tether (strain) oscillation period, half a turn: 2 K(k)/|β0'| [rad of θ]."""
    return 0.5 * rotation_period(spin_rate)


def spin_rate_from_tether_period(period):
    """Invert :func:`tether_period`: the β' (at β = 0) whose half turn takes ``period`` rad."""
    return scipy.optimize.brentq(lambda rate: tether_period(rate) - period, SQRT3 * 1.0001, 1e6)


def deployment_limit_two_body(start_length, final_length, cos_beta_final):
    """Eq. (14): the smallest β0' that keeps a deployed two-body line spinning.

    From eq. (10) and eq. (11): β0' > (1 + √3 |cos β_f|)(l_f/l_s)² - 1. The paper prints
    the ratio as (l_s/l_f)², which would give 1.7 and 0 instead of its own 272 and 99 for
    200 -> 2000; the implemented ratio is the one that reproduces them.
    """
    return (1 + SQRT3 * abs(cos_beta_final)) * (final_length / start_length) ** 2 - 1


def deployment_limit_three_body(start_lengths, final_lengths, cos_beta_final, *, f1=1.0, f2=1.0):
    """Eq. (13): the three-body analogue of eq. (14), with the inertia ratio of eq. (9).

    β0' > (1 + √3|cos β_f|) J_f/J_s - 1 (the printed bracket J_s/J_f is inverted, as in
    eq. 14).
    """
    ratio = 1 + spin_rate_after_three_body(0.0, final_lengths, start_lengths, f1=f1, f2=f2)
    return (1 + SQRT3 * abs(cos_beta_final)) * ratio - 1


def strain_corrected_spin_rate(
    spin_rate, start_length, final_length, *, C, f=1.0, offset=0.0, beta0=0.0
):
    """Eqs. (15)-(16): β_f' with the tethers' stretch, two bodies.

    Eq. (15), β_f' = (l1^s/l1^f)² (1 + β0') - 1, uses the stretched centre distances:
    l1^s from eq. (4) at β0' (p6 = (1+β0')² - 1 + 3cos²β0), and l1^f from eq. (16),
    -(1 + 1/f) C l1f⁴/l10f + (1 + 2r̂/l10f)(1 + 1/f) C l1f³ + (l1s)⁴ (1 + β0')² = 0
    (the printed (l_10^f)³ of its second term is l1f³: only then is it eq. (4) at the
    final state with p4 ≈ (1 + β_f')²). The root above l10f + 2r̂ is taken.

    Returns
    -------
    dict
        ``spin_rate`` (β_f'), ``start_separation`` (l1s), ``final_separation`` (l1f).
    """
    stiffness = C * (1 + 1 / f)
    start = two_body_separation(spin_rate, start_length, C=C, f=f, offset=offset, beta=beta0)
    rest = final_length + 2 * offset

    def quartic(l1f):
        return (
            -stiffness / final_length * l1f**4
            + (1 + 2 * offset / final_length) * stiffness * l1f**3
            + start**4 * (1 + spin_rate) ** 2
        )

    upper = rest * 2
    while quartic(upper) > 0:
        upper *= 2
    final = scipy.optimize.brentq(quartic, rest, upper, xtol=1e-14 * rest, rtol=1e-15)
    return {
        "spin_rate": (start / final) ** 2 * (1 + spin_rate) - 1,
        "start_separation": start,
        "final_separation": final,
    }
