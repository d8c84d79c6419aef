"""What a worker does for one point of a sweep: run the command, read its metrics.

A point runs a ``tssopt`` command (:func:`tssopt.commands.run_problem_command`) in the
worker's process (so each worker keeps its compiled-object cache between points) into its
own folder, exactly as a user would run it by hand (``command.txt`` says how), and writes
``row.json`` last: a folder with a row is a finished point.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from tssopt.commands import EXIT_INTERRUPTED, ProblemRun, run_problem_command
from tssopt.control import OFFSET_GAINS, TENSION_GAINS
from tssopt.results import read_csv, to_jsonable
from tssopt.sweep.spec import Metric, metric_value

__all__ = ["EXIT_TIMEOUT", "ROW_FILE", "PointTask", "design_overrides", "read_row", "run_point"]

ROW_FILE = "row.json"
EXIT_TIMEOUT = 124  # as GNU timeout reports a command it stopped


@dataclass(frozen=True)
class PointTask:
    """One point, as sent to a worker (plain data: it is pickled)."""

    index: int
    key: str
    command: str  # the tssopt command the point runs: simulate or solve
    base: str
    overrides: tuple[str, ...]
    folder: str
    metrics: tuple[Metric, ...]
    columns: dict  # the point's parameters and design, copied into its row
    plots: bool = False  # the command's PNGs (a design's: yes; a point's: the sweep draws its own)
    timeout_s: float | None = None  # run in a process of its own, stopped after this long


def design_overrides(directory: Path, n_tethers: int | None = None) -> tuple[str, ...]:
    """``--set`` assignments that replay a solved design: every tether's length from its
    profile.csv (law: table), the optimal gains from its summary.json, no optimize."""
    directory = Path(directory)
    summary = json.loads((directory / "summary.json").read_text())
    columns = read_csv(directory / "profile.csv")
    numbered = (re.fullmatch(r"l0_(\d+)", name) for name in columns)
    tethers = sorted(int(match[1]) for match in numbered if match)
    # An SI problem's table laws are in metres: its profile.csv's l0_j_m columns.
    metres = "physical" in summary.get("problem", {}).get("file", {}).get("system", {})
    if n_tethers is not None and len(tethers) != n_tethers:
        raise ValueError(
            f"{directory}: profile.csv has {len(tethers)} tethers, the problem {n_tethers}"
        )
    profile = str((directory / "profile.csv").resolve())
    # A replay simulates: the optimize section (whose gain bounds may not contain the
    # design's gains) is not part of it.
    overrides = ["optimize=null"]
    overrides += [
        f"tethers[{j - 1}]="
        + json.dumps({"law": "table", "file": profile, "column": f"l0_{j}{'_m' if metres else ''}"})
        for j in tethers
    ]
    # The replay starts where the solve started: the satellites' separation rates of its
    # collocation (a design may leave the reel at another rate, boundary.initial_rate: step).
    collocation = directory / "collocation.csv"
    if collocation.exists():
        first = read_csv(collocation)
        rates = [float(first[f"dl_{j}"][0]) for j in tethers if f"dl_{j}" in first]
        if len(rates) == len(tethers):
            overrides.append(f"initial.separation_rate={json.dumps(rates)}")
    for name, value in summary["gains"]["optimal"].items():
        group = "offset" if name in OFFSET_GAINS else "tension" if name in TENSION_GAINS else None
        if group is not None:
            overrides.append(f"control.{group}.{name}={float(value)!r}")
    return tuple(overrides)


def _failure_reason(log_text: str, summary: dict | None, code: int | None) -> str | None:
    if code == 0:
        return None
    lines = [line.strip() for line in log_text.splitlines() if line.strip()]
    flagged = [line for line in lines if line.startswith(("error:", "failed:", "interrupted"))]
    if flagged:
        return "; ".join(flagged)[:500]
    if summary is not None and summary.get("message"):
        return str(summary["message"])[:500]
    return (lines[-1] if lines else f"exit {code}")[:500]


def run_point(task: PointTask) -> dict:
    """Run one point in this process; return (and write) its row of results."""
    folder = Path(task.folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / ROW_FILE).unlink(missing_ok=True)
    # A point's plots cost as much as a short simulation: not drawn unless asked for
    # (command.txt without --no-plots draws them).
    argv = [task.command, task.base, "-o", str(folder), "--force", "-q"]
    argv += [] if task.plots else ["--no-plots"]
    for assignment in task.overrides:
        argv += ["--set", assignment]
    command_line = " ".join(["tssopt", *(json.dumps(a) if " " in a else a for a in argv)])
    (folder / "command.txt").write_text(command_line + "\n")
    run = ProblemRun(
        problem=Path(task.base),
        overrides=tuple(task.overrides),
        output=folder,
        force=True,
        quiet=True,
        plots=task.plots,
        command_line=command_line,
    )
    started = time.perf_counter()
    code: int | None
    timed_out = False
    with (folder / "log.txt").open("w") as log:
        if task.timeout_s is None:
            with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
                try:
                    code = run_problem_command(task.command, run)
                except Exception:  # a point's failure is data, not a crash
                    traceback.print_exc(file=log)
                    code = None
        else:  # a process of its own, stopped at the time limit
            try:
                code = subprocess.run(
                    [sys.executable, "-m", "tssopt", *argv],
                    stdout=log,
                    stderr=log,
                    timeout=task.timeout_s,
                    check=False,
                ).returncode
            except subprocess.TimeoutExpired:
                code, timed_out = EXIT_TIMEOUT, True
    point_wall = time.perf_counter() - started
    if code == EXIT_INTERRUPTED:  # not finished: no row, so a resumed sweep runs it again
        raise KeyboardInterrupt(f"point {task.index} was interrupted")
    summary_path = folder / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else None
    if timed_out:
        summary = None  # what a stopped run left is not its result
        reason = f"stopped at the sweep's timeout_s ({task.timeout_s:g} s)"
    elif code is None:  # in-process: main raised
        reason = "tssopt raised " + (folder / "log.txt").read_text().strip().splitlines()[-1]
    else:
        reason = _failure_reason((folder / "log.txt").read_text(), summary, code)
    row = {
        "index": task.index,
        "key": task.key,
        **task.columns,
        "status": summary.get("status") if summary else "timeout" if timed_out else "error",
        "exit_code": code,
        "error": reason,
        "point_wall_s": point_wall,
        "timeout_s": task.timeout_s,
        "worker_pid": os.getpid(),
    }
    for metric in task.metrics:
        # to_jsonable: a non-finite number is None (valid JSON, an empty cell)
        row[metric.name] = to_jsonable(metric_value(summary, metric)) if summary else None
    _write_row(folder, row)
    return row


def _write_row(folder: Path, row: dict) -> None:
    temporary = folder / (ROW_FILE + ".tmp")
    temporary.write_text(json.dumps(to_jsonable(row), indent=1) + "\n")
    os.replace(temporary, folder / ROW_FILE)


def read_row(folder: Path) -> dict | None:
    """A finished point's row, or None if the point did not finish."""
    path = Path(folder) / ROW_FILE
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None
