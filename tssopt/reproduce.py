"""Every quantitative claim of Kumar & Yasaka (2005), side by side with closed forms and runs.

:func:`reproduce_paper` runs the cases of Table 1 (the bundled problem files), the
closed forms of :mod:`tssopt.analytic` and the searches for critical lengths, offsets
and spin rates, and returns the claims as :class:`Claim` rows, each with the paper's
value, the closed-form value, the simulated value and a note that explains any
difference above 5 %. ``tssopt reproduce`` writes them as ``claims.csv``,
``report.md``/``report.html`` and figures redrawn in the manner of Figs. 2-5.

Definitions used (the paper gives none):

- *strain* is ε at the attachment points; for a spinning line it oscillates over a
  turn, and "the strain" of a steady spin is its value on the local vertical (β = 0);
- *attitude peaks* are max |χ|, |φ|, |γ| of satellite 1 over the run; *steady state*
  is the second half of the run;
- *critical tether length* (offset): the smallest l0 (r̂) for which the uncontrolled
  two-body array, started in steady spin at β0' with the paper's initial rates, keeps
  max(|χ|, |φ|, |γ|) <= :data:`ATTITUDE_BOUND_DEG` over :data:`CRITICAL_HORIZON_ORBITS`
  for every value between it and the nominal design (l0 = 200, r̂ = 2): coming down by
  halving to the first loss of the bound, then bisection in log l0 (log r̂) to
  :data:`CRITICAL_TOLERANCE` relative;
- the *spin-rate limits* of a deployment: the smallest β0' for which, with control,
  the line keeps turning (min β' > 0 after the deployment: the paper's lower limit,
  cos β_f = 0) and keeps the steady-spin condition (min of |β'| - √3|cos β| > 0: its
  upper limit, |cos β_f| = 1).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from tssopt import analytic
from tssopt.claims import (
    ATTITUDE_BOUND_DEG,
    CRITICAL_HORIZON_ORBITS,
    CRITICAL_TOLERANCE,
    Reproduction,
    attitude_peak_deg,
    oscillation_period,
    peak_deg,
    turn_times,
)
from tssopt.equilibrium import EquilibriumError
from tssopt.metrics import spin_margin
from tssopt.params import TWO_PI
from tssopt.problem import Problem, load_problem
from tssopt.simulate import simulate
from tssopt.trajectory import Trajectory

__all__ = ["CASES", "Reproduction", "default_problem_directory", "reproduce_paper"]

CASES = ("fig2", "fig3", "fig4", "fig5", "critical", "stability")


def default_problem_directory() -> Path:
    """The repository's ``problems/`` directory (tssopt is installed from its checkout)."""
    return Path(__file__).resolve().parent.parent / "problems"


def _run(problem: Problem) -> Trajectory:
    return simulate(
        problem.system,
        problem.initial_state(),
        problem.theta(),
        inputs=problem.inputs,
        options=problem.options,
    )


def _problem(directory: Path, name: str, overrides: Sequence[str] = ()) -> Problem:
    return load_problem(directory / f"{name}.yaml", overrides)


def _fmt(value: float) -> str:
    return f"{value:.4g}"


# --- Fig. 2 ------------------------------------------------------------------------------
def _figure2(report: Reproduction, directory: Path, log: Callable) -> None:
    paper_peaks = {2.0: (0.12, 0.019, 0.068), 20.0: (0.0016, 0.0027, 0.0084)}
    paper_strain = {2.0: 1.12e-5, 20.0: 4.52e-4}
    for name, rate in (("fig2a", 2.0), ("fig2b", 20.0)):
        log(f"{name}: two bodies spinning at β0' = {rate:g}")
        problem = _problem(directory, name)
        trajectory = _run(problem)
        report.trajectories[name] = trajectory
        columns = trajectory.columns()
        strain = analytic.two_body_strain(rate, 200.0, C=1e8, offset=2.0)
        report.add(
            f"strain at beta0'={rate:g}",
            "2",
            "tether strain on the local vertical",
            paper_strain[rate],
            float(strain),
            float(columns["strain_1"][0]),
            "eq. (4); simulated: the model's own equilibrium, the run's initial strain"
            + (". The paper's 4.52e-4 is 4.5206e-4 to three digits" if rate == 20.0 else ""),
        )
        for quantity, paper in zip(("chi", "phi", "gamma"), paper_peaks[rate], strict=True):
            ours = peak_deg(columns[f"{quantity}_1"])
            note = ""
            if abs(ours - paper) > 0.05 * paper:
                note = (
                    "max over one orbit (two and three orbits give the same); the paper's "
                    "horizon and exact initial rates are not stated"
                )
            report.add(
                f"max |{quantity}| at beta0'={rate:g}",
                "2",
                f"max |{quantity}_1| [deg]",
                paper,
                "n/a",
                ours,
                note or "max over one orbit",
            )
        turns = turn_times(trajectory)
        period = float(np.mean(np.diff(turns))) if turns.size > 1 else float(turns[0])
        closed = analytic.rotation_period(rate) / TWO_PI
        paper = 0.686 if rate == 2.0 else 0.005
        note = "eq. (12) full turn 4K(k)/β0'; simulated: mean time between turns of β1"
        if rate == 20.0:
            note += (
                ". The paper's 0.005 orbits contradicts its own eq. (12) (0.0501): a slip "
                "of a digit"
            )
        report.add(
            f"attitude period at beta0'={rate:g}",
            "2",
            "period of β (one turn) [orbits]",
            paper,
            float(closed),
            period / TWO_PI,
            note,
        )
        chi_period = oscillation_period(trajectory.theta, columns["chi_1"]) / TWO_PI
        report.add(
            f"chi period at beta0'={rate:g}",
            "2",
            "period of χ1 [orbits]",
            paper,
            float(analytic.tether_period(rate) / TWO_PI),
            chi_period,
            "χ oscillates with the tension, twice per turn: at the tether period 2K(k)/β0' "
            "(the closed form given), half the paper's 'attitude period'",
        )
        strain_period = oscillation_period(trajectory.theta, columns["strain_1"]) / TWO_PI
        report.add(
            f"tether period at beta0'={rate:g}",
            "2",
            "period of the strain [orbits]",
            0.5 * paper,
            float(analytic.tether_period(rate) / TWO_PI),
            strain_period,
            "the paper: one-half of the period of β (eq. 12)",
        )


# --- critical length and offset ----------------------------------------------------------
def _peak_attitude(directory: Path, rate: float, overrides: Sequence[str]) -> float:
    """Max of |χ|, |φ|, |γ| [deg] of the uncontrolled pair; inf if no taut start or failure."""
    problem = _problem(
        directory,
        "fig2a",
        [
            f"initial.spin_rate={rate!r}",
            f"simulate.orbits={CRITICAL_HORIZON_ORBITS!r}",
            "simulate.samples_per_orbit=400",
            "simulate.max_num_steps=200000",
            *overrides,
        ],
    )
    try:
        trajectory = _run(problem)
    except EquilibriumError:
        return math.inf
    if not trajectory.success:
        return math.inf
    return attitude_peak_deg(trajectory)


def _critical_value(evaluate: Callable[[float], float], start: float, stop: float):
    """Come down from ``start`` (halving) to the first value whose attitude peak exceeds
    the bound, then bisect (in log) between it and the last bounded one; then keep
    halving down to ``stop`` to see whether the bound holds again further down.

    The attitude peak is not monotonic in the tether length (it has a maximum near
    l0 = 5 and falls again for shorter, stiffer tethers) nor in the offset (a resonance
    near r̂ = 0.04 at β0' = 20), so "critical" is read as the first loss of the bound
    coming down from the nominal design. Returns ``(value, recovered, history)``:
    ``value`` is ``stop`` if the bound holds all the way down; ``recovered`` is the
    largest halving step below the critical value where the bound holds again, or None.
    """
    history = []

    def bounded(value):
        peak = evaluate(value)
        history.append((value, peak))
        return peak <= ATTITUDE_BOUND_DEG

    high = start
    if not bounded(high):
        return math.inf, None, history
    low = high / 2
    while not low < stop:
        if not bounded(low):
            break
        high, low = low, low / 2
    else:
        return stop, None, history
    below = low / 2
    while high / low > 1 + CRITICAL_TOLERANCE:
        middle = math.sqrt(low * high)
        if bounded(middle):
            high = middle
        else:
            low = middle
    recovered = None
    while not below < stop:
        if bounded(below):
            recovered = below
            break
        below /= 2
    return high, recovered, history


def _critical(report: Reproduction, directory: Path, log: Callable) -> None:
    searches = {
        ("length", 2.0): (60.0, 200.0, 0.5),
        ("length", 20.0): (0.8, 200.0, 0.5),
        ("offset", 2.0): (0.4, 2.0, 1e-4),
        ("offset", 20.0): (0.004, 2.0, 1e-4),
    }
    for (kind, rate), (paper, start, stop) in searches.items():
        log(f"critical {kind} at β0' = {rate:g}: bisection")
        if kind == "length":

            def evaluate(value, rate=rate):
                return _peak_attitude(directory, rate, [f"tethers[0].length={value!r}"])

        else:

            def evaluate(value, rate=rate):
                return _peak_attitude(directory, rate, [f"system.offset={value!r}"])

        value, recovered, history = _critical_value(evaluate, start, stop)
        report.searches[f"critical {kind} beta0'={rate:g}"] = {
            "bound_deg": ATTITUDE_BOUND_DEG,
            "horizon_orbits": CRITICAL_HORIZON_ORBITS,
            "from": start,
            "down_to": stop,
            "result": value,
            "bounded_again_at": recovered,
            "evaluations": history,
        }
        other = "r̂ = 2" if kind == "length" else "l0 = 200"
        note = (
            f"coming down from {start:g}, the {kind} at which max(|χ|,|φ|,|γ|) first exceeds "
            f"{ATTITUDE_BOUND_DEG:g} deg over {CRITICAL_HORIZON_ORBITS:g} orbit(s) without "
            f"control ({other}); the paper does not define 'critical', the bound sets the value"
        )
        if value == stop:
            worst = max(peak for _, peak in history)
            note += (
                f"; the bound holds down to {stop:g} (largest peak {worst:.3g} deg), "
                "so no critical value exists above it"
            )
        elif recovered is not None:
            peak = dict(history)[recovered]
            note += (
                f"; further down the bound holds again ({peak:.3g} deg at {recovered:.3g}): "
                "the peak is not monotonic, the band of large attitude lies between"
            )
        report.add(
            f"critical {kind} at beta0'={rate:g}",
            "2",
            f"critical tether {kind}" + (" l0" if kind == "length" else " r̂"),
            paper,
            "n/a",
            value,
            note,
        )


# --- Fig. 3 ------------------------------------------------------------------------------
def _figure3(report: Reproduction, directory: Path, log: Callable) -> None:
    log("fig3: deployment 200 -> 2000 from β0' = 280 with control")
    trajectory = _run(_problem(directory, "fig3"))
    report.trajectories["fig3"] = trajectory
    log("fig3: the same without control")
    report.trajectories["fig3-uncontrolled"] = _run(_problem(directory, "fig3-uncontrolled"))
    _figure3_spin_rates(report, trajectory)
    _figure3_strains(report, trajectory)
    _figure3_period_and_attitude(report, trajectory)
    log("fig3: spin-rate limits of the deployment (bisection on β0')")
    _spin_limits(report, directory)


_FIG3_END = TWO_PI * 0.25  # the deployment ends at 0.25 orbit
_FIG3_RIGID = analytic.spin_rate_after_two_body(280.0, 200.0, 2000.0)


def _fig3_stretched() -> dict:
    return analytic.strain_corrected_spin_rate(280.0, 200.0, 2000.0, C=1e8, offset=2.0)


def _figure3_spin_rates(report: Reproduction, trajectory: Trajectory) -> None:
    """β' at and after the end of the deployment against eqs. (10) and (15)."""
    theta, rate = trajectory.theta, trajectory.columns()["dbeta_1"]
    at_end = int(np.argmin(np.abs(theta - _FIG3_END)))
    after = theta >= _FIG3_END
    end = _FIG3_END
    rigid, stretched = _FIG3_RIGID, _fig3_stretched()
    late = turn_times(trajectory)
    late = late[late >= end]
    turn_average = (
        float(TWO_PI * (late.size - 1) / (late[-1] - late[0])) if late.size > 1 else float("nan")
    )
    report.add(
        "spin rate at end of deployment",
        "3",
        "β' at θ = 0.25 orbit",
        2.12,
        float(rigid),
        float(rate[at_end]),
        f"eq. (10) gives 1.81. After the deployment β' swings between "
        f"{rate[after].min():.3f} and {rate[after].max():.3f} over each turn (gravity "
        f"gradient, β'² + 3 sin²β = const): the paper's 2.12 is its minimum "
        f"({rate[after].min():.3f}) and its 2.735 the maximum",
    )
    report.add(
        "spin rate eq. (10)",
        "3",
        "β_f' by eq. (10)",
        1.65,
        float(rigid),
        "n/a",
        "(l_s/l_f)²(1 + β0') - 1 = 0.01·281 - 1 = 1.81: the paper's 1.65 is an arithmetic "
        "slip (its own strain for eq. 10, 6.02e-5, is eq. 4 at β' = 1.65 and β = 90°)",
    )
    report.add(
        "spin rate eq. (15)",
        "3",
        "β_f' by eqs. (15)-(16)",
        2.25,
        float(stretched["spin_rate"]),
        turn_average,
        "eq. (16) solved as printed (its (l_10^f)³ read as (l_1^f)³) gives 2.432; simulated: "
        "turn-averaged β' after the deployment (2π per turn time), which angular-momentum "
        "arguments predict; the paper's 2.25 could not be reproduced from eqs. (15)-(16)",
    )


def _figure3_strains(report: Reproduction, trajectory: Trajectory) -> None:
    """The strain at the start and after the deployment against eqs. (4), (10), (15)."""
    strain = trajectory.columns()["strain_1"]
    after = trajectory.theta >= _FIG3_END
    rigid, stretched = _FIG3_RIGID, _fig3_stretched()
    report.add(
        "initial strain fig3",
        "3",
        "strain at β0' = 280",
        0.0875,
        float(analytic.two_body_strain(280.0, 200.0, C=1e8, offset=2.0)),
        float(strain[0]),
        "eq. (4)",
    )
    report.add(
        "final strain fig3",
        "3",
        "strain after deployment",
        8.7e-4,
        float(analytic.two_body_strain(stretched["spin_rate"], 2000.0, C=1e8, offset=2.0)),
        float(strain[after].min()),
        f"simulated: the minimum after the deployment (it swings "
        f"{strain[after].min():.3g}-{strain[after].max():.3g} over each turn); closed "
        "form: eq. (4) at the eq. (15) spin on the vertical. The paper's 8.7e-4 is 8.7e-5, "
        "the minimum over a turn: eq. (4) at β' = 2.12 and β = 90° gives 8.73e-5, and its "
        "eq. (15) value 9.58e-4 is eq. (4) at β' = 2.25 and β = 90°, 9.58e-5",
    )
    report.add(
        "final strain eq. (10)",
        "3",
        "strain by eqs. (4)+(10)",
        6.02e-5,
        float(analytic.two_body_strain(rigid, 2000.0, C=1e8, offset=2.0, beta=math.pi / 2)),
        "n/a",
        "eq. (4) at β = 90° with the eq. (10) spin: 6.9e-5 for 1.81; with the paper's 1.65 "
        "it is 6.03e-5, the paper's value",
    )
    report.add(
        "final strain eq. (15)",
        "3",
        "strain by eqs. (4)+(15)",
        9.58e-4,
        float(
            analytic.two_body_strain(
                stretched["spin_rate"], 2000.0, C=1e8, offset=2.0, beta=math.pi / 2
            )
        ),
        "n/a",
        "eq. (4) at β = 90° and the eq. (15) spin; with the paper's 2.25 it is 9.58e-5: "
        "the printed 9.58e-4 is an exponent slip",
    )


def _figure3_period_and_attitude(report: Reproduction, trajectory: Trajectory) -> None:
    """The tether period after the deployment (eq. 12) and the steady-state attitude."""
    columns, theta = trajectory.columns(), trajectory.theta
    rate = columns["dbeta_1"]
    after = theta >= _FIG3_END
    # β' swings twice per turn, with the tension: its period is the tether period, free
    # of the ripple of the axial vibration that the strain itself carries.
    period = oscillation_period(theta[after], rate[after]) / TWO_PI
    report.add(
        "tether period after deployment",
        "3",
        "tether (tension) period after deployment [orbits]",
        0.207,
        float(analytic.tether_period(2.735) / TWO_PI),
        period,
        "closed form: eq. (12)'s 2K(k)/β' at the paper's β_f' = 2.735; simulated: the "
        "period of β' after the deployment, which swings with the tension twice per turn",
    )
    report.add(
        "spin rate from tether period",
        "3",
        "β_f' that gives the tether period",
        2.735,
        float(analytic.spin_rate_from_tether_period(0.207 * TWO_PI)),
        float(rate[after].max()),
        "eq. (12) inverted; simulated: the largest β' after the deployment (at β = 0, "
        "where eq. 12's β0' is defined)",
    )
    second_half = theta >= 0.5 * theta[-1]
    paper = {"chi": 2.5e-3, "phi": 1.5e-4, "gamma": 3.5e-3, "eta": 2.2e-4}
    for name, value in paper.items():
        ours = peak_deg(columns[f"{name}_1"][second_half])
        note = "second half of the run, with the gains of fig3.yaml (Table 1's are lost to OCR)"
        if abs(ours - value) > 0.05 * value:
            note += "; other gains give other peaks (tssopt solve optimises them)"
        report.add(
            f"steady-state |{name}| fig3", "3", f"max |{name}_1| [deg]", value, "n/a", ours, note
        )


def _deployment_margin(directory: Path, rate: float) -> tuple[float, float]:
    """(min β', min spin margin) after Fig. 3's controlled deployment from β0' = rate."""
    problem = _problem(
        directory, "fig3", [f"initial.spin_rate={rate!r}", "simulate.samples_per_orbit=1000"]
    )
    trajectory = _run(problem)
    after = trajectory.theta >= TWO_PI * 0.25
    beta = trajectory.state("beta_1")[after]
    rate_after = trajectory.state("dbeta_1")[after]
    return float(rate_after.min()), float(spin_margin(beta, rate_after).min())


def _bisect_rate(condition: Callable[[float], bool], low: float, high: float) -> float:
    while high - low > 0.5:
        middle = 0.5 * (low + high)
        if condition(middle):
            high = middle
        else:
            low = middle
    return high


def _spin_limits(report: Reproduction, directory: Path) -> None:
    cache: dict[float, tuple[float, float]] = {}

    def margins(rate):
        if rate not in cache:
            cache[rate] = _deployment_margin(directory, rate)
        return cache[rate]

    lower = _bisect_rate(lambda r: margins(r)[0] > 0, 40.0, 400.0)
    upper = _bisect_rate(lambda r: margins(r)[1] > 0, 40.0, 400.0)
    report.searches["deployment spin-rate limits"] = {
        "evaluations": {f"{k:g}": v for k, v in sorted(cache.items())}
    }

    def stretched_limit(target):
        def gap(rate):
            result = analytic.strain_corrected_spin_rate(rate, 200.0, 2000.0, C=1e8, offset=2.0)
            return result["spin_rate"] - target

        import scipy.optimize

        return float(scipy.optimize.brentq(gap, 2.0, 1000.0))

    rows = (
        (
            "upper",
            272.0,
            238.0,
            analytic.deployment_limit_two_body(200.0, 2000.0, 1.0),
            stretched_limit(analytic.SQRT3),
            upper,
            "min(|β'| - √3|cos β|) > 0",
        ),
        (
            "lower",
            99.0,
            100.0,
            analytic.deployment_limit_two_body(200.0, 2000.0, 0.0),
            stretched_limit(0.0),
            lower,
            "min β' > 0",
        ),
    )
    for label, paper_rigid, paper_stretched, closed, stretched, simulated, target in rows:
        shared = (
            f"simulated: smallest β0' (to 0.5) whose controlled deployment keeps {target} "
            f"after it, {simulated:.1f}. In the model both conditions switch together (upper "
            f"{upper:.1f}, lower {lower:.1f}): by the energy integral of eq. (12), β'² = "
            "β'(0)² - 3 sin²β over a turn, so β' > 0 at β = 90° exactly when β' > √3 on the "
            "vertical. The paper's two limits apply eq. (10)'s final spin at β = 0 and at "
            "90° and so bracket the one real limit"
        )
        report.add(
            f"{label} beta0' limit eq. (14)",
            "3",
            f"{label} limit on β0' by eq. (14)",
            paper_rigid,
            float(closed),
            float(simulated),
            "eq. (14) with the ratio (l_f/l_s)² (printed inverted); " + shared,
        )
        report.add(
            f"{label} beta0' limit eq. (15)",
            "3",
            f"{label} limit on β0' by eq. (15)",
            paper_stretched,
            stretched,
            float(simulated),
            f"eqs. (15)-(16) solved for the β0' whose final spin is √3 (upper) or 0 (lower): "
            f"{stretched:.1f} against the paper's {paper_stretched:g}; " + shared,
        )


# --- Fig. 4 ------------------------------------------------------------------------------
def _figure4(report: Reproduction, directory: Path, log: Callable) -> None:
    log("fig4: three bodies, retrieval 1000 -> 500")
    trajectory = _run(_problem(directory, "fig4"))
    report.trajectories["fig4"] = trajectory
    columns = trajectory.columns()
    end = int(np.argmin(np.abs(trajectory.theta - TWO_PI * 0.1)))
    rigid = analytic.spin_rate_after_three_body(2.0, 1000.0, 500.0)
    report.add(
        "spin rate after retrieval fig4",
        "4",
        "β' at the end of retrieval",
        10.3,
        float(rigid),
        float(columns["dbeta_1"][end]),
        f"closed form eq. (9) (the paper cites eq. 15 for 11, eq. 9 gives it); β' then "
        f"swings {columns['dbeta_1'][end:].min():.2f}-{columns['dbeta_1'][end:].max():.2f}",
    )
    late = turn_times(trajectory)
    late = late[late >= trajectory.theta[end]]
    averaged = float(TWO_PI * (late.size - 1) / (late[-1] - late[0])) if late.size > 1 else math.nan
    momentum = trajectory.outputs["angular_momentum"][:, 0]
    loss = float(momentum[end] / momentum[0] - 1)
    corrected = (1 + rigid) * (1 + loss) - 1
    report.add(
        "turn-averaged spin after retrieval fig4",
        "4",
        "2π / time per turn after the retrieval",
        10.3,
        float(rigid),
        averaged,
        f"eq. (9) assumes the angular momentum kept; the gravity-gradient torque changes it "
        f"by {100 * loss:+.1f} % during the retrieval (simulated), and eq. (9) with that "
        f"change gives {corrected:.2f} ({100 * (averaged / corrected - 1):+.1f} % from the "
        "simulation, the rest is the tethers' stretch)",
    )
    initial = analytic.three_body_strains(2.0, 1000.0, C=1e8, offset=2.0)[0]
    report.add(
        "initial strain fig4",
        "4",
        "strain at β0' = 2, l0 = 1000",
        1.5e-4,
        float(initial),
        float(columns["strain_1"][0]),
        "eq. (3) with the coupling coefficient of eqs. (7)-(8) (as printed it gives 1.35e-4); "
        "simulated: the model's equilibrium on the local vertical, where the strain is "
        "largest. No reading of the model gives the paper's 1.5e-4",
    )
    final_rate = float(columns["dbeta_1"][end])
    report.add(
        "final strain fig4",
        "4",
        "strain at the end of retrieval",
        7.8e-4,
        float(analytic.three_body_strains(rigid, 500.0, C=1e8, offset=2.0)[0]),
        float(columns["strain_1"][end:].max()),
        f"closed form: eq. (3) at the eq. (9) spin 11 (as printed, eq. 3 gives "
        f"{analytic.three_body_strains(rigid, 500.0, C=1e8, offset=2.0, printed=True)[0]:.2g}, "
        f"the paper's 1e-3); simulated: the largest strain after the retrieval "
        f"(β' = {final_rate:.2f} at its end)",
    )


# --- Fig. 5 and the stability condition ---------------------------------------------------
def _figure5(report: Reproduction, directory: Path, log: Callable) -> None:
    log("fig5: retrieval on an orbit with e = 0.05, with control")
    trajectory = _run(_problem(directory, "fig5"))
    report.trajectories["fig5"] = trajectory
    log("fig5: the same without control")
    free = _run(
        _problem(
            directory,
            "fig5",
            [
                "control.offset.mu_alpha=0",
                "control.offset.nu_alpha=0",
                "control.offset.mu_phi=0",
                "control.offset.nu_phi=0",
            ],
        )
    )
    report.trajectories["fig5-uncontrolled"] = free
    second_half = trajectory.theta >= 0.5 * trajectory.theta[-1]
    for name in ("chi", "phi", "gamma"):
        ours = attitude_peak_deg(trajectory, (name,), second_half)
        uncontrolled = attitude_peak_deg(free, (name,), second_half)
        report.add(
            f"bounded |{name}| fig5",
            "5",
            f"max |{name}_1| [deg], second half, e = 0.05",
            "bounded",
            "n/a",
            ours,
            f"with control; without it {uncontrolled:.3g} deg",
        )


def _stability(report: Reproduction, directory: Path, log: Callable) -> None:
    for rate in (280.0, 150.0):
        log(f"stability: controlled deployment from β0' = {rate:g}")
        problem = _problem(directory, "fig3", [f"initial.spin_rate={rate!r}"])
        trajectory = _run(problem)
        report.trajectories[f"fig3-spin{rate:g}"] = trajectory
        after = trajectory.theta >= TWO_PI * 0.25
        beta = trajectory.state("beta_1")[after]
        rate_after = trajectory.state("dbeta_1")[after]
        margin = float(spin_margin(beta, rate_after).min())
        peak = attitude_peak_deg(trajectory, mask=after)
        final = analytic.spin_rate_after_two_body(rate, 200.0, 2000.0)
        report.add(
            f"steady-spin condition beta0'={rate:g}",
            "3",
            "min(|β'| - √3|cos β|) after deployment, with control",
            "> 0 required for stability",
            float(final - analytic.SQRT3),
            margin,
            f"closed form: eq. (10) β_f' - √3; max attitude after deployment {peak:.3g} deg"
            + (
                ", the condition holds and the attitude stays small"
                if margin > 0
                else ", the condition fails: the line stops spinning steadily"
            ),
        )


_SECTIONS = {
    "fig2": _figure2,
    "critical": _critical,
    "fig3": _figure3,
    "fig4": _figure4,
    "fig5": _figure5,
    "stability": _stability,
}


def reproduce_paper(
    only: Iterable[str] | None = None,
    *,
    problems: str | Path | None = None,
    log: Callable[[str], None] = lambda message: None,
) -> Reproduction:
    """Run the paper's cases and closed forms; return every claim with our values.

    Parameters
    ----------
    only : iterable of str, optional
        A subset of :data:`CASES` (default: all).
    problems : path, optional
        Directory with the bundled problem files (default: the repository's).
    log : callable
        Receives a line per step (progress).
    """
    selected = list(CASES) if only is None else list(only)
    unknown = [name for name in selected if name not in _SECTIONS]
    if unknown:
        raise ValueError(
            f"only: unknown case(s) {', '.join(unknown)}; choose from {', '.join(CASES)}"
        )
    directory = Path(problems) if problems is not None else default_problem_directory()
    report = Reproduction()
    for name in CASES:
        if name in selected:
            _SECTIONS[name](report, directory, log)
    return report
