"""Mesh refinement: the local error of every interval, and the refined mesh.

The error of an interval is measured by integrating the model across it with CVODES
from its collocation start state (:func:`interval_errors`), through one compiled
integrator per model structure parametrised by the interval; :func:`refine_mesh`
splits the intervals above the tolerance. :func:`restarted_states` is the same
integration chained from the initial state: a replay of the optimum onto new points,
the next round's warm start. :func:`interval_ends` runs the check's integrations and the
chain's at once, one on each of two threads; :func:`prefetch_interval_integrator`
compiles the integrator in a process of its own while the solve starts.
"""

from __future__ import annotations

import atexit
import pickle
import subprocess
import sys

import casadi as ca
import numpy as np

from tssopt.compiled import BoundedCache, build_integrator, jit_options, objects_are_kept
from tssopt.inputs import Inputs
from tssopt.laws import CubicLaw
from tssopt.models import build_from_key
from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.grid import Mesh
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.nlp import CollocationResult
from tssopt.optimal.physics import component_scales, relative_coordinates
from tssopt.simulate import mechanism_rate_function

__all__ = [
    "interval_ends",
    "interval_error_components",
    "interval_errors",
    "prefetch_interval_integrator",
    "refine_mesh",
    "restarted_states",
]


_INTERVAL_INTEGRATORS = BoundedCache(8)
# Compiling the interval integrator (the model's M⁻¹F and its Jacobian by the implicit
# function theorem, tssopt.model) with gcc -O1 took 13.0 s for three satellites and
# 44.9 s (0.87 GB) for six; for eight 186 s (1.9 GB, beside another solve), so beyond
# six it is interpreted.
# Six satellites' check of 50 intervals (Fig. 4's retrieval, profile free): 2.1 s
# compiled, 8.0 s interpreted. Before the Jacobian came from the residual, the
# derivative of the solve made 53 MB of C for six satellites (gcc ran for 8 minutes and
# 7.7 GB) and 27 s of compiling for three, and the same check took 43 s interpreted.
COMPILED_INTERVAL_COORDINATES = 33


def _interval_integrator(model_key: tuple, inputs: Inputs, rtol: float, jit: bool) -> ca.Function:
    """CVODES across one mesh interval, in s ∈ [0, 1]: ``xf(x0, p)``.

    ``p`` = (θ_k, h_k, the parameters of ``inputs``, the system vector), so one integrator
    (cached per model and input structure) serves every interval of every mesh and every
    problem of that structure; with ``jit`` (and at most ``COMPILED_INTERVAL_COORDINATES``
    coordinates, six satellites' chain model) its functions are compiled to C once and
    kept between runs (:mod:`tssopt.compiled`).
    """
    key = (model_key, inputs.structure(), rtol, jit)
    if key not in _INTERVAL_INTEGRATORS:
        _await_prefetch(key)
    return _INTERVAL_INTEGRATORS.get(
        key, lambda: _build_interval_integrator(model_key, inputs, rtol, jit)
    )


# Background processes compiling an interval integrator into the object cache, by key.
_PREFETCHES: dict = {}
# How long a build waits for the prefetch of its integrator before compiling it itself.
PREFETCH_WAIT_S = 900.0


def prefetch_interval_integrator(
    manoeuvre: Manoeuvre, settings: OcpSettings, rtol: float = 1e-10
) -> bool:
    """Start compiling the first error check's interval integrator in another process.

    On an empty object cache the integrator's compilation (three satellites: about
    13 s, six: about 45 s) would wait for the first round's IPOPT; started with the
    solve, it runs on the other core while the baseline, the guess and the collocation
    functions are built and compiled, and the check finds the object in the cache
    (:mod:`tssopt.compiled`). With the cache filled the process only finds it there.
    Nothing is started without the object cache, beyond ``COMPILED_INTERVAL_COORDINATES``, or
    when this process holds the integrator already. Returns whether a process started.
    """
    model_key = manoeuvre.system.model_key
    if not settings.jit or not _compiled(manoeuvre.model) or not objects_are_kept():
        return False
    if settings.free_profile:  # the check's inputs: one cubic piece of each tether's profile
        zero = CubicLaw(start=0.0, length=0.0, rate=0.0, acceleration=0.0, jerk=0.0)
        laws = (zero,) * manoeuvre.layout.n_tethers
    else:
        laws = manoeuvre.sine_laws()
    inputs = manoeuvre.inputs(laws, manoeuvre.gains)
    key = (model_key, inputs.structure(), rtol, True)
    if key in _INTERVAL_INTEGRATORS or key in _PREFETCHES:
        return False
    try:
        process = subprocess.Popen(
            [sys.executable, "-m", "tssopt.optimal._prefetch"],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        process.stdin.write(pickle.dumps((model_key, inputs, rtol)))
        process.stdin.close()
    except OSError:  # no process: the check compiles the integrator itself
        return False
    _PREFETCHES[key] = process
    return True


def _await_prefetch(key) -> None:
    """Let a running prefetch of ``key`` finish (it started first, so it ends first)."""
    process = _PREFETCHES.pop(key, None)
    if process is None:
        return
    try:
        process.wait(timeout=PREFETCH_WAIT_S)
    except subprocess.TimeoutExpired:
        process.kill()


@atexit.register
def _stop_prefetches() -> None:
    """A solve that ends early (refused, interrupted) leaves no compiler running."""
    for process in _PREFETCHES.values():
        if process.poll() is None:
            process.kill()
            process.wait()
    _PREFETCHES.clear()


def _compiled(model) -> bool:
    """Whether the interval integrator of ``model`` is compiled (with ``jit``): up to
    six satellites' chain model (45 s of gcc, 0.87 GB), or a node model as large."""
    return model.n_coordinates <= COMPILED_INTERVAL_COORDINATES


def _absolute_tolerance(model) -> float:
    """CVODES's abstol on an interval: 1e-14 for massless tethers; 1e-10 where tethers have
    mass, whose light beads' accelerations carry more round-off than 1e-14 (on Fig. 5's
    Dyneema line CVODES failed on every interval with 1e-14)."""
    nodes = getattr(model, "nodes", None)
    if nodes is not None and any(basis.n_coordinates for basis in nodes.bases):
        return 1e-10
    return 1e-14


def _build_interval_integrator(model_key: tuple, inputs: Inputs, rtol: float, jit: bool):
    model = build_from_key(model_key)
    layout = model.layout
    nq, nx = model.n_coordinates, model.n_states
    x = ca.MX.sym("x", nx + inputs.mechanism_size(layout))
    s = ca.MX.sym("s")
    start, width = ca.MX.sym("start"), ca.MX.sym("width")
    law = ca.MX.sym("law", inputs.parameter_values().size)
    system = ca.MX.sym("system", layout.n_parameters)
    theta = start + s * width
    u = inputs.function(model)(theta, x, law)
    z = model.accelerations(theta, x[:nx], u, system)
    mechanism = mechanism_rate_function(model, inputs)(theta, x, law, system[0])
    dae = {
        "x": x,
        "t": s,
        "p": ca.vertcat(start, width, law, system),
        "ode": width * ca.vertcat(x[nq:nx], z, mechanism),
    }
    options = {"abstol": _absolute_tolerance(model), "reltol": rtol, "max_num_steps": 100000}
    compiled = jit and _compiled(model)
    return build_integrator(
        "interval",
        "cvodes",
        dae,
        0.0,
        1.0,
        options,
        jit=jit_options() if compiled else None,
        failure="compiling the interval integrator failed ({}); "
        "using CasADi's interpreter (slower)",
        stacklevel=7,
    )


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
    return np.max(interval_error_components(result, manoeuvre, settings, rtol), axis=1)


def interval_error_components(
    result: CollocationResult,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    rtol: float = 1e-10,
    *,
    ends: np.ndarray | None = None,
) -> np.ndarray:
    """The relative error of every component of every interval (:func:`interval_errors`).

    ``ends`` are the integrated interval ends if already computed (the first of
    :func:`interval_ends`).

    Returns
    -------
    numpy.ndarray, shape (N, manoeuvre.n_states)
        |integrated - collocated| at each interval's end over each component's largest
        magnitude, in relative coordinates (:func:`~tssopt.optimal.physics.relative_state_names`).
    """
    N = result.mesh.intervals
    if ends is None:
        ends = restarted_states(result, manoeuvre, settings, np.arange(N), np.ones(N), rtol=rtol)
    # The next interval's start (continuity); the last is the window's end.
    collocated = result.states[result.interval_start_index[1:]]
    transform = relative_coordinates(manoeuvre.state_layout, manoeuvre.mechanism_size)
    error = (ends - collocated) @ transform.T
    scale = component_scales(manoeuvre.state_layout, result.states @ transform.T)
    return np.abs(error) / scale


def interval_ends(
    result: CollocationResult, manoeuvre: Manoeuvre, settings: OcpSettings, rtol: float = 1e-10
) -> tuple[np.ndarray, np.ndarray]:
    """Every interval's end integrated from its collocation start, and from the initial state.

    The first is what the error check compares (:func:`interval_error_components`), the
    second the chained replay's (:func:`restarted_states` with ``chained``), the next
    round's warm start. Each is a run of N integrations through the same integrator, so
    they run at once, one on each of two threads: the numbers are those of the two runs
    apart, in the time of the longer (the serial chain).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray), each of shape (N, manoeuvre.n_states)
    """
    N = result.mesh.intervals
    integrator, parameters = _interval_setup(result, manoeuvre, settings, rtol)
    starts = result.states[result.interval_start_index[:-1]].T
    p = parameters(np.arange(N), 1.0)
    nx, n_p = starts.shape[0], p.shape[0]
    x0, p_all = ca.MX.sym("x0", nx, N), ca.MX.sym("p", n_p, N)
    local = ca.Function("local", [x0, p_all], [integrator.map(N)(x0=x0, p=p_all)["xf"]])
    chain = integrator.mapaccum("chain", N, ["x0"], ["xf"])(x0=x0[:, 0], p=p_all)["xf"]
    chained = ca.Function("chained", [x0, p_all], [chain])
    both = ca.Function.conditional("ends", [local], chained).map(2, "thread", 2)
    ends = np.asarray(both(np.array([[0.0, 1.0]]), np.hstack((starts, starts)), np.hstack((p, p))))
    return ends[:, :N].T, ends[:, N:].T


def _interval_setup(result: CollocationResult, manoeuvre: Manoeuvre, settings, rtol: float):
    """The interval integrator of ``result`` and ``parameters(k, fraction)``: its ``p``
    for integrating over the fraction of each interval k (vectorised)."""
    N = result.mesh.intervals
    first = result.interval_start_index[:-1]
    widths = result.time_map.interval_widths(result.mesh)
    laws = result.profile_laws()
    if settings.free_profile:
        pieces = [law.pieces() for law in laws]
        law_values = [
            manoeuvre.inputs(tuple(piece[k] for piece in pieces), result.gains) for k in range(N)
        ]
    else:
        law_values = [manoeuvre.inputs(laws, result.gains)] * N
    integrator = _interval_integrator(manoeuvre.system.model_key, law_values[0], rtol, settings.jit)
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

    return integrator, parameters


def restarted_states(
    result: CollocationResult,
    manoeuvre: Manoeuvre,
    settings: OcpSettings,
    intervals: np.ndarray,
    fractions: np.ndarray,
    *,
    chained: bool = False,
    chain_ends: np.ndarray | None = None,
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
    chain_ends : numpy.ndarray, shape (N, manoeuvre.n_states), optional
        With ``chained``, the chain's interval ends if already computed (the second of
        :func:`interval_ends`).

    Returns
    -------
    numpy.ndarray, shape (M, manoeuvre.n_states)
        Physical states x (extended by a lagged mechanism's), integrated by CVODES with
        the solution's profile and gains.
    """
    N = result.mesh.intervals
    intervals = np.asarray(intervals, dtype=int)
    fractions = np.asarray(fractions, dtype=float)
    integrator, parameters = _interval_setup(result, manoeuvre, settings, rtol)
    if chained:
        if chain_ends is None:
            chain = integrator.mapaccum("chain", N, ["x0"], ["xf"])
            chain_ends = np.asarray(
                chain(x0=result.states[0], p=parameters(np.arange(N), 1.0))["xf"]
            ).T
        starts = np.vstack((result.states[:1], chain_ends[:-1]))
    else:
        starts = result.states[result.interval_start_index[:-1]]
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
