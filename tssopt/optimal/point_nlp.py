"""The NLP's function of one collocation point, on scaled variables, compiled once.

:func:`nlp_point_function` wraps the model at one point
(:func:`~tssopt.optimal.physics.point_function`) in the NLP's scaling: its inputs are one
point's scaled variables, its outputs the blocks of the constraints and objective
integrands that :class:`~tssopt.optimal.transcription.Transcription` scatters, with their
exact Jacobian and Hessian. It is built (and, with ``settings.jit``,
compiled to C) once per manoeuvre and settings: every mesh of a refinement shares it, the
nominal values being one of its inputs (:func:`scale_vector`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from tssopt.compiled import BoundedCache, compile_function, error_line
from tssopt.control import GAINS
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.constraints import active_limits, noise_reserves, taut_bound
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.physics import point_function, terminal_terms

__all__ = ["SCALE_FIELDS", "nlp_point_function", "scale_vector", "scaled_terminal_function"]

# The nominal values the scaled point function reads, in the order it reads them.
SCALE_FIELDS = ("y", "z", "p", "u", "g", "T", "residual", "strain", "tension", "spin", "rate")


def scale_vector(nominal: dict) -> np.ndarray:
    """The nominal values the NLP point functions read, in the order they read them."""
    return np.concatenate(
        [np.atleast_1d(np.asarray(nominal[name], dtype=float)) for name in SCALE_FIELDS]
    )


_NLP_POINT_FUNCTIONS = BoundedCache(16)


def _nlp_point_key(manoeuvre: Manoeuvre, settings: OcpSettings) -> tuple:
    return (
        manoeuvre.system.model_key,  # the structure: formulation, bodies, elements
        manoeuvre.system.vector().tobytes(),
        manoeuvre.system.attachment_array.tobytes(),
        manoeuvre.theta_start,
        manoeuvre.horizon,
        manoeuvre.offset_radius.tobytes(),
        manoeuvre.saturation,
        manoeuvre.time_constant,
        (manoeuvre.reel_rate, manoeuvre.reel_lag),  # and where the reel starts, for them:
        manoeuvre.start_lengths.tobytes(),
        np.asarray(manoeuvre.initial_rates).tobytes(),
        tuple(sorted(manoeuvre.gains.items())),
        settings.free_gains,
        settings.free_duration,
        settings.min_tension is not None,
        settings.spin_margin,
        tuple(sorted(settings.attitude_weights.items())),
        settings.jit,
        tuple(active_limits(settings)),
        (settings.attitude_noise, settings.rate_noise, settings.noise_sigmas),
    )


def nlp_point_function(manoeuvre: Manoeuvre, settings: OcpSettings) -> dict:
    """The point function of the NLP on scaled variables, its Jacobian and Hessian.

    Inputs ``v`` (scaled): the point's y (relative coordinates), z, profile, the
    interval's jerk, the free gains and, if free, the duration; ``s`` the point's place
    in the normalised window, as the four coefficients of
    :meth:`~tssopt.optimal.grid.TimeMap.point_coefficients`; ``scales`` the nominal
    values (:func:`scale_vector`).
    Outputs, stacked: Θ y'/y_nom, Θ (l0', l0", jerk)/p_nom, the scaled residual
    M z - F, the taut and spin constraint values, and the integrands Θ·attitude,
    Θ·offset motion and Θ·Σ jerk² of the objective; ``offsets`` says where each block
    starts.

    Built once per manoeuvre and settings (the nominal values are an input, so every
    mesh of a refinement shares them) and, with ``settings.jit``, compiled to C:
    measured 12x faster Hessians than CasADi's interpreter for a 6 s compilation.
    """
    return _NLP_POINT_FUNCTIONS.get(
        _nlp_point_key(manoeuvre, settings), lambda: _build_nlp_point(manoeuvre, settings)
    )


def _build_nlp_point(manoeuvre: Manoeuvre, settings: OcpSettings) -> dict:
    layout = manoeuvre.layout
    nx, nq, nt = manoeuvre.n_states, manoeuvre.model.n_coordinates, layout.n_tethers
    free_gains = settings.free_gains
    ng, nT = len(free_gains), int(settings.free_duration)
    physics = point_function(manoeuvre, settings)
    v = ca.SX.sym("v", nx + nq + 3 * nt + nt + ng + nT)
    # The point's place: θ = θ_start + a T + b and dθ/ds = da T + db with a free duration
    # T (grid.TimeMap.point_coefficients), θ = θ_start + a · horizon for a fixed one.
    s = ca.SX.sym("s", 4)
    sizes = {"y": nx, "z": nq, "p": 3 * nt, "u": nt, "g": ng, "T": 1, "residual": nq}
    sizes.update(strain=1, tension=1, spin=1, rate=1)
    scales = ca.SX.sym("scales", sum(sizes[name] for name in SCALE_FIELDS))
    nominal = dict(
        zip(
            SCALE_FIELDS,
            ca.vertsplit(scales, np.cumsum([0] + [sizes[n] for n in SCALE_FIELDS]).tolist()),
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
    if nT:
        duration = parts[5][0] * nominal["T"]
        theta = manoeuvre.theta_start + (s[0] * duration + s[1])
        window = s[2] * duration + s[3]  # dθ/ds
    else:
        window = manoeuvre.horizon
        theta = manoeuvre.theta_start + s[0] * window
    out = physics(theta=theta, y=y, z=z, profile=profile, gains=gains)
    rates = []
    for j in range(nt):
        rates += [profile[3 * j + 1], profile[3 * j + 2], jerk[j]]
    taut_quantity, _ = taut_bound(settings)
    blocks = {
        "ydot": window * out["ydot"] / nominal["y"],
        "pdot": window * ca.vertcat(*rates) / nominal["p"],
        "residual": out["residual"] / nominal["residual"],
        "taut": out[taut_quantity] / nominal[taut_quantity],
        "spin": out["spin"] / nominal["spin"],
        "rate": out["rate"] / nominal["rate"],
        "attitude": window * out["attitude"],
        "offset_motion": window * out["offset_motion"],
        "effort": window * ca.sumsqr(jerk),
    }
    gain_values = {name: gains[k] for k, name in enumerate(GAINS)}
    reserves = noise_reserves(
        gain_values, settings, manoeuvre.time_constant, manoeuvre.system.eccentricity
    )
    for name, output, limit, squared, _ in active_limits(settings):
        if name in reserves:
            # |quantity| + the noise's reserve <= limit; the root smoothed by 1e-3 limit
            # (a conservative 0.05 % where the quantity is near its limit).
            root = ca.sqrt(out[output] + (1e-3 * limit) ** 2)
            blocks[name] = (root + reserves[name]) / limit
        else:
            blocks[name] = out[output] / (limit**2 if squared else limit)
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
    return {
        "point": point,
        "jacobian": jacobian,
        "hessian": hessian,
        "v": v.numel(),
        "o": o.numel(),
        "offsets": offsets,
        "warnings": messages,
    }


def scaled_terminal_function(manoeuvre: Manoeuvre, settings: OcpSettings, nominal: dict):
    """(residual, spin) at the window's end of scaled (y, profile), its Jacobian and the
    Hessian of their weighted sum."""
    model = manoeuvre.model
    nx, nt = model.n_states, model.layout.n_tethers
    v = ca.SX.sym("end", nx + 3 * nt)
    y = v[:nx] * ca.DM(nominal["y"][:nx])
    profile = v[nx:] * ca.DM(nominal["p"])
    chain = getattr(model, "chain", None) if model.layout.formulation == "nodes" else None
    end = terminal_terms(manoeuvre.state_layout, settings.target_spin_rate, chain)(
        y=y, profile=profile
    )
    terms = ca.vertcat(end["residual"], end["spin"])
    weights = ca.SX.sym("weights", 2)
    return ca.Function(
        "terminal",
        [v, weights],
        [terms, ca.jacobian(terms, v), ca.triu(ca.hessian(ca.dot(weights, terms), v)[0])],
        ["end", "weights"],
        ["terms", "jacobian", "hessian"],
    )
