"""The scaling, the packing and the bounds of a transcription's variables.

Functions of a :class:`~tssopt.optimal.transcription.Transcription` (``nlp``), once its
variables are laid out: :func:`nominal_values` (what every variable and constraint group
is divided by), :func:`packed` (a guess as the variable vector) and
:func:`variable_bounds` (the initial state, the end, the reel's, the attitude's and the
gains' limits).
"""

from __future__ import annotations

import numpy as np

from tssopt.nodes import NodeLayout
from tssopt.optimal.physics import attitude_components
from tssopt.params import TWO_PI

__all__ = ["nominal_values", "packed", "variable_bounds"]


def nominal_values(nlp, guess: dict) -> dict:
    """Nominal value of every variable and constraint group of ``nlp``, from the guess.

    The NLP works on variables divided by these (``w``), and its constraint groups are
    divided by theirs; a separation's floor is 1 and its rate's 1e-3 (L_ref and L_ref per
    rad), an angle's 1e-6 rad.
    """
    y = guess["y"]
    floor_y = _state_floors(nlp.state_layout, nlp.manoeuvre.n_states)
    y_nominal = np.maximum(np.max(np.abs(y), axis=1), floor_y)
    z_nominal = np.maximum(np.max(np.abs(guess["z"]), axis=1), 1e-6)
    p_nominal = np.maximum(np.max(np.abs(guess["profile"]), axis=1), 1e-3)
    u_nominal = np.maximum(np.max(np.abs(guess["jerk"]), axis=1), 1e-3)
    g_nominal = np.array([max(abs(nlp.manoeuvre.gains[name]), 1e-2) for name in nlp.free_gains])
    slices = nlp.variables.slices
    w = np.ones(nlp.variables.size)
    w[slices["Y"][0]] = np.repeat(y_nominal[:, None], slices["Y"][1][1], axis=1).ravel("F")
    w[slices["Z"][0]] = np.repeat(z_nominal[:, None], slices["Z"][1][1], axis=1).ravel("F")
    w[slices["P"][0]] = np.repeat(p_nominal[:, None], slices["P"][1][1], axis=1).ravel("F")
    w[slices["U"][0]] = np.repeat(u_nominal[:, None], slices["U"][1][1], axis=1).ravel("F")
    w[slices["G"][0]] = g_nominal
    if nlp.settings.free_duration:
        w[slices["T"][0]] = nlp.manoeuvre.duration
    if nlp.settings.weights.get("peak", 0.0):
        w[slices["S"][0]] = guess["peak"]
    if slices["Z0"][1][0]:
        w[slices["Z0"][0]] = z_nominal
    residual = np.maximum(guess["residual_scale"], 1e-12 * np.max(guess["residual_scale"]))
    return {
        "S": guess.get("peak", 1.0),
        "w": w,
        "y": y_nominal,
        "z": z_nominal,
        "p": p_nominal,
        "u": u_nominal,
        "g": g_nominal,
        "T": nlp.manoeuvre.duration,
        "residual": np.maximum(residual, 1e-12),
        "strain": max(float(np.max(np.abs(guess["strain"]))), 1e-12),
        "tension": max(float(np.max(np.abs(guess["tension"]))), 1e-12),
        "spin": max(float(np.max(np.abs(guess["spin"]))), 1.0),
        "rate": max(float(np.max(np.abs(guess["rate"]))), 1e-3) if "rate" in guess else 1.0,
    }


def _state_floors(layout, size: int) -> np.ndarray:
    """The least nominal value of each state: 1e-6 for an angle and its rate; a chain
    separation 1 (L_ref) and its rate 1e-3; a satellite's position, a tether's own
    coordinate (bead, mode) and their rates 1e-3 (one that starts at zero would otherwise
    be scaled by its round-off)."""
    floors = np.full(size, 1e-6)
    if isinstance(layout, NodeLayout):
        positions = [k for i in range(layout.n_bodies) for k in layout.satellite_position(i)]
        for j in range(layout.n_tethers):
            positions += layout.tether_coordinates(j)
        for index in positions:
            floors[index] = floors[layout.rate(index)] = 1e-3
        return floors
    for j in range(layout.n_tethers):
        floors[layout.length(j)] = 1.0
        floors[layout.rate(layout.length(j))] = 1e-3
    return floors


def packed(nlp, guess: dict) -> np.ndarray:
    """The guess as ``nlp``'s variable vector w (unscaled)."""
    slices = nlp.variables.slices
    w = np.zeros(nlp.variables.size)
    w[slices["Y"][0]] = guess["y"].ravel("F")
    w[slices["Z"][0]] = guess["z"].ravel("F")
    w[slices["P"][0]] = guess["profile"].ravel("F")
    w[slices["U"][0]] = guess["jerk"].ravel("F")
    gains = guess.get("gains", nlp.manoeuvre.gains)
    w[slices["G"][0]] = [gains[name] for name in nlp.free_gains]
    if nlp.settings.free_duration:
        w[slices["T"][0]] = guess.get("duration", nlp.manoeuvre.duration)
    if slices["Z0"][1][0]:
        w[slices["Z0"][0]] = guess["z0"]
    return w


def variable_bounds(
    nlp, given_profile: np.ndarray, given_jerk: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Scaled bounds (lbw, ubw) of ``nlp``'s w: the initial state and profile, the end,
    reel and gain limits.

    ``given_profile`` and ``given_jerk`` are the problem's own law at the points (the
    profile when it is not free).
    """
    settings, manoeuvre, layout = nlp.settings, nlp.manoeuvre, nlp.layout
    slices = nlp.variables.slices
    w_scale = nlp.nominal["w"]
    nt = layout.n_tethers
    lbw = np.full(nlp.variables.size, -np.inf)
    ubw = np.full(nlp.variables.size, np.inf)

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

    y0 = nlp.transform @ manoeuvre.initial_extended_state
    for row, value in enumerate(y0):
        fix("Y", row, 0, value)
    d = settings.degree
    n_points = slices["P"][1][1]
    end_column = nlp.mesh.end * (d + 1)
    for j in range(nt):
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
        for k in range(nlp.mesh.end, nlp.mesh.intervals):
            fix("U", j, k, 0.0)
        if settings.max_rate is not None:
            bound_row("P", 3 * j + 1, -settings.max_rate, settings.max_rate, range(end_column))
        if settings.max_acceleration is not None:
            limit = settings.max_acceleration
            bound_row("P", 3 * j + 2, -limit, limit, range(end_column))
        if settings.max_jerk is not None:
            bound_row("U", j, -settings.max_jerk, settings.max_jerk, range(nlp.mesh.end))
        # The start after the reel's limits, which must not free it (they did until
        # 2026-12-22: with max_rate the profile left at -1331 per rad while the
        # satellites separated at the law's -1250; the screens refuse a start over them).
        fix("P", 3 * j, 0, manoeuvre.start_lengths[j])
        if settings.initial_rate not in (None, "step"):  # "step": the reel steps its speed
            fix("P", 3 * j + 1, 0, manoeuvre.initial_rates[j])
        if settings.initial_acceleration is not None:
            fix("P", 3 * j + 2, 0, settings.initial_acceleration)
        if not settings.free_profile:
            # The problem's own law (gains only): its values at every point, by bounds.
            for row in range(3 * j, 3 * j + 3):
                for column in range(n_points):
                    fix("P", row, column, given_profile[row, column])
            for k in range(nlp.mesh.intervals):
                fix("U", j, k, given_jerk[j, k])
    if settings.max_attitude is not None:
        limit = settings.max_attitude
        rows = [index for index, _ in attitude_components(nlp.state_layout)]
        for row in rows:
            bound_row("Y", row, -limit, limit, range(1, slices["Y"][1][1]))
    for k, name in enumerate(nlp.free_gains):
        low, high = nlp.gain_box.get(name, settings.gain_bounds[name])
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
    return lbw, ubw
