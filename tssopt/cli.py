"""The ``tssopt`` command line: ``simulate``, ``solve``, ``reproduce`` and ``sweep``.

Exit status: 0 on success, 1 when the integrator failed (what was computed is still
written), 2 for bad input (nothing is written).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import casadi

from tssopt import __version__
from tssopt.equilibrium import EquilibriumError
from tssopt.metrics import trajectory_metrics
from tssopt.params import TWO_PI
from tssopt.plotting import plot_trajectory
from tssopt.problem import Problem, ProblemError, load_problem
from tssopt.reproduce import CASES as REPRODUCE_CASES
from tssopt.results import write_csv, write_json
from tssopt.simulate import Progress, simulate

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report Ctrl-C

SIMULATE_FILES = ("trajectory.csv", "summary.json", "attitude.png", "tethers.png")


class _BadInput(Exception):
    def __init__(self, lines: Sequence[str]):
        self.lines = list(lines)


def _add_problem_arguments(command, problem_help: str, example: str) -> None:
    """The arguments every command on one problem file takes."""
    command.add_argument("problem", type=Path, help=problem_help)
    command.add_argument(
        "-o", "--output", type=Path, default=None, help="output directory (default: out/NAME)"
    )
    command.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help=f"override a value of the file, e.g. --set {example} (repeatable)",
    )
    command.add_argument(
        "--force", action="store_true", help="write into OUTDIR even if it holds earlier results"
    )
    command.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    command.add_argument(
        "--no-plots", dest="plots", action="store_false", help="write the data, not the PNGs"
    )


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tssopt",
        description="Dynamics and optimal deployment of rotating linear-array tethered "
        "satellite systems (Kumar & Yasaka 2005).",
    )
    parser.add_argument("--version", action="version", version=f"tssopt {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser(
        "simulate",
        help="simulate a problem file with IDAS",
        description="Simulate PROBLEM.yaml and write trajectory.csv, summary.json and plots.",
    )
    _add_problem_arguments(run, "problem file (YAML)", "simulate.orbits=0.1")
    solve = commands.add_parser(
        "solve",
        help="optimise a deployment/retrieval by direct collocation (IPOPT)",
        description="Optimise PROBLEM.yaml's manoeuvre (its optimize: section), verify the "
        "optimum by re-simulation and compare it with the sine law.",
    )
    _add_problem_arguments(
        solve, "problem file (YAML) with an optimize section", "optimize.mesh.intervals=200"
    )
    paper = commands.add_parser(
        "reproduce",
        help="reproduce every number of Kumar & Yasaka (2005)",
        description="Run the paper's cases and closed forms; write report.md, report.html, "
        "claims.csv and figures redrawn in the manner of Figs. 2-5.",
    )
    paper.add_argument(
        "-o", "--output", type=Path, default=Path("out/reproduce"), help="output directory"
    )
    paper.add_argument(
        "--only",
        action="append",
        choices=list(REPRODUCE_CASES),
        help="run only these parts (repeatable; default: all)",
    )
    paper.add_argument(
        "--problems", type=Path, default=None, help="directory of the bundled problem files"
    )
    paper.add_argument("--force", action="store_true", help="overwrite an earlier report")
    paper.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    sweep = commands.add_parser(
        "sweep",
        help="run a problem over a grid and/or random samples, on Dask",
        description="Run SWEEP.yaml's points (simulate, solve or replay a design) on a "
        "dask.distributed cluster; write results.csv/parquet, plots and report.md. A sweep "
        "run again into the same OUTDIR skips its finished points (docs/sweep.md).",
    )
    sweep.add_argument("sweep", type=Path, help="sweep file (YAML)")
    sweep.add_argument(
        "-o", "--output", type=Path, default=None, help="output directory (default: out/NAME)"
    )
    sweep.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="a running dask scheduler, e.g. tcp://host:8786 (default: a local cluster)",
    )
    sweep.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    sweep.add_argument(
        "--force", action="store_true", help="run every point again, even finished ones"
    )
    sweep.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    return parser


def _output_directory(problem: Problem, requested: Path | None, force: bool, files) -> Path:
    directory = requested if requested is not None else Path("out") / problem.name
    if directory.exists() and not directory.is_dir():
        raise _BadInput([f"-o {directory}: exists and is not a directory"])
    if directory.exists() and not force:
        clashes = [name for name in files if (directory / name).exists()]
        if clashes:
            raise _BadInput(
                [
                    f"-o {directory}: already holds {', '.join(clashes)}; choose another "
                    "directory or pass --force to overwrite them"
                ]
            )
    return directory


def _timed_log(quiet: bool, started: float) -> Callable[[str], None]:
    """Messages on stderr stamped with the seconds since ``started`` (none if quiet)."""

    def log(message: str) -> None:
        if not quiet:
            print(f"  [{time.perf_counter() - started:6.1f} s] {message}", file=sys.stderr)

    return log


class _ProgressPrinter:
    """Progress on stderr, only for runs that last more than a couple of seconds."""

    def __init__(self, quiet: bool, delay: float = 2.0):
        self.quiet = quiet
        self.delay = delay
        self.shown = False
        self.interactive = sys.stderr.isatty()

    def __call__(self, progress: Progress) -> None:
        if self.quiet or progress.elapsed < self.delay:
            return
        line = (
            f"  {100 * progress.fraction:5.1f}%  θ = {progress.theta / TWO_PI:.4f} of "
            f"{progress.theta_end / TWO_PI:.4f} orbits  {progress.elapsed:6.1f} s  "
            f"{progress.steps} steps"
        )
        end = "\r" if self.interactive else "\n"
        print(line, end=end, file=sys.stderr, flush=True)
        self.shown = True

    def close(self) -> None:
        if self.shown and self.interactive:
            print(file=sys.stderr)


def _simulate(arguments) -> int:
    try:
        problem = load_problem(arguments.problem, arguments.overrides)
    except ProblemError as error:
        raise _BadInput([f"{arguments.problem}: {line}" for line in error.problems]) from None
    directory = _output_directory(problem, arguments.output, arguments.force, SIMULATE_FILES)
    try:
        x0 = problem.initial_state()
    except EquilibriumError as error:
        raise _BadInput([f"{arguments.problem}: initial.spin_rate: {error}"]) from None
    if not arguments.quiet:
        print(
            f"tssopt simulate {problem.name}: {problem.system.n_bodies} satellites, "
            f"{problem.orbits:g} orbits, {problem.theta().size} samples",
            file=sys.stderr,
        )
    printer = _ProgressPrinter(arguments.quiet)
    started = time.perf_counter()
    trajectory = simulate(
        problem.system,
        x0,
        problem.theta(),
        inputs=problem.inputs,
        options=problem.options,
        progress=printer,
    )
    printer.close()
    wall = time.perf_counter() - started
    directory.mkdir(parents=True, exist_ok=True)
    write_csv(directory / "trajectory.csv", trajectory.columns())
    summary = {
        "tssopt_version": __version__,
        "casadi_version": casadi.__version__,
        "python": platform.python_version(),
        "command": " ".join(["tssopt", *sys.argv[1:]]) if sys.argv else "tssopt simulate",
        "status": trajectory.status,
        "message": trajectory.message,
        "wall_time_s": wall,
        "solver": trajectory.stats,
        "problem": problem.echo(),
        "metrics": trajectory_metrics(trajectory),
        "closed_loop": {"least_damped_mode": _least_damped_mode(problem, trajectory)},
    }
    write_json(directory / "summary.json", summary)
    if arguments.plots:
        plot_trajectory(trajectory, directory, title=problem.name)
    if not trajectory.success:
        print(f"failed: {trajectory.message}", file=sys.stderr)
        print(f"wrote what was computed to {directory}/", file=sys.stderr)
        return EXIT_FAILED
    print(
        f"{trajectory.message}: {wall:.2f} s wall, {trajectory.stats['nsteps']} steps "
        f"({trajectory.stats['method']}, rtol {problem.options.rtol:g}); wrote {directory}/"
    )
    return EXIT_OK


def _least_damped_mode(problem, trajectory) -> dict | None:
    """The run's least damped pitch/roll mode (docs/optimize.md), None without offset control."""
    from tssopt.optimal.modes import least_damped_of_run

    return least_damped_of_run(trajectory, problem.inputs, rate_unit=problem.scales.rate)


def _solve(arguments) -> int:
    from tssopt.optimal import SOLVE_FILES, OptimizationError, optimize, write_solution

    try:
        problem = load_problem(arguments.problem, arguments.overrides)
    except ProblemError as error:
        raise _BadInput([f"{arguments.problem}: {line}" for line in error.problems]) from None
    if problem.optimize is None:
        raise _BadInput(
            [f"{arguments.problem}: optimize: required key is missing (see docs/optimize.md)"]
        )
    directory = _output_directory(problem, arguments.output, arguments.force, SOLVE_FILES)
    started = time.perf_counter()
    log = _timed_log(arguments.quiet, started)

    try:
        report = optimize(problem, verbose=not arguments.quiet, log=log)
    except OptimizationError as error:
        raise _BadInput([f"{arguments.problem}: {error}"]) from None
    except EquilibriumError as error:
        raise _BadInput([f"{arguments.problem}: initial.spin_rate: {error}"]) from None
    write_solution(report, problem, directory, plots=arguments.plots)
    stream = sys.stdout if report.status == "optimal" else sys.stderr
    print(f"{report.status}: {report.message}", file=stream)
    for warning in report.warnings:
        print(f"warning: {warning}", file=stream)
    print(f"wrote {directory}/ in {time.perf_counter() - started:.1f} s", file=stream)
    if report.status == "interrupted":
        return EXIT_INTERRUPTED
    return EXIT_OK if report.status == "optimal" else EXIT_FAILED


REPRODUCE_FILES = ("claims.csv", "report.md", "report.html")


def _reproduce(arguments) -> int:
    from tssopt.reproduce import default_problem_directory, reproduce_paper
    from tssopt.reproduce_report import write_report

    problems = arguments.problems or default_problem_directory()
    if not (problems / "fig2a.yaml").exists():
        raise _BadInput(
            [f"--problems {problems}: no fig2a.yaml there; point it at the repository's problems/"]
        )
    directory = arguments.output
    if directory.exists() and not arguments.force:
        clashes = [name for name in REPRODUCE_FILES if (directory / name).exists()]
        if clashes:
            raise _BadInput(
                [f"-o {directory}: already holds {', '.join(clashes)}; pass --force to overwrite"]
            )
    started = time.perf_counter()
    log = _timed_log(arguments.quiet, started)

    reproduction = reproduce_paper(arguments.only, problems=problems, log=log)
    write_report(reproduction, directory)
    over = sum(
        1
        for claim in reproduction.claims
        if isinstance(claim.rel_diff_paper, float) and abs(claim.rel_diff_paper) > 0.05
    )
    print(
        f"{len(reproduction.claims)} claims ({over} differ from the paper by more than 5 %, "
        f"each with a note) in {time.perf_counter() - started:.0f} s; wrote {directory}/report.md"
    )
    return EXIT_OK


def _sweep(arguments) -> int:
    from tssopt.sweep import SweepClash, load_sweep, run_sweep, table_columns, write_outputs
    from tssopt.sweep.runner import print_progress

    if arguments.workers is not None and arguments.workers < 1:
        raise _BadInput([f"--workers {arguments.workers}: expected a number of processes >= 1"])
    if arguments.workers is not None and arguments.scheduler is not None:
        raise _BadInput(["--workers: only for the local cluster, not with --scheduler"])
    started = time.perf_counter()
    log = _timed_log(arguments.quiet, started)

    try:
        sweep = load_sweep(arguments.sweep)
    except ProblemError as error:
        raise _BadInput([f"{arguments.sweep}: {line}" for line in error.problems]) from None
    directory = arguments.output if arguments.output is not None else Path("out") / sweep.name
    log(
        f"tssopt sweep {sweep.name}: {len(sweep.points)} points of {sweep.command} "
        f"on {sweep.base.name}"
    )
    try:
        outcome = run_sweep(
            sweep,
            directory,
            scheduler=arguments.scheduler,
            workers=arguments.workers,
            force=arguments.force,
            progress=print_progress(arguments.quiet),
            log=log,
        )
    except SweepClash as error:
        raise _BadInput([str(error)]) from None
    except OSError as error:
        if arguments.scheduler is None:
            raise
        raise _BadInput([f"--scheduler {arguments.scheduler}: cannot connect ({error})"]) from None
    if not arguments.quiet and sys.stderr.isatty():
        print(file=sys.stderr)
    write_outputs(sweep, outcome, directory, table_columns(sweep))
    print(
        f"sweep {outcome.status}: {len(outcome.rows)} of {len(sweep.points)} points "
        f"({outcome.ran} run now, {outcome.skipped} kept, {outcome.failed} failed) in "
        f"{outcome.wall_s:.1f} s; wrote {directory}/report.md"
    )
    if outcome.status == "interrupted":
        print(
            "interrupted: the finished points are kept; run the same command to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    everything_failed = outcome.rows and outcome.failed == len(outcome.rows)
    return EXIT_FAILED if everything_failed or outcome.design_errors else EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tssopt`` console script."""
    arguments = _parser().parse_args(argv)
    try:
        if arguments.command == "simulate":
            return _simulate(arguments)
        if arguments.command == "reproduce":
            return _reproduce(arguments)
        if arguments.command == "solve":
            return _solve(arguments)
        if arguments.command == "sweep":
            return _sweep(arguments)
    except _BadInput as error:
        for line in error.lines:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
