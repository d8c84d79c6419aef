"""Running a sweep on a ``dask.distributed`` cluster: resumable, with live progress.

Every point is one task (:func:`tssopt.sweep.point.run_point`) on a worker process; the
client writes each row to ``results.csv`` as it arrives. A point whose folder holds a
``row.json`` is finished and is not run again, so a sweep that was stopped (Ctrl-C, a
killed job) is resumed by running it again. A point that fails is a row with its reason;
a worker that dies is replaced by the cluster and its point run again elsewhere (after
``distributed.scheduler.allowed-failures`` deaths the point is recorded as failed).
"""

from __future__ import annotations

import csv
import json
import logging
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from tssopt.problem import ProblemError, load_problem
from tssopt.results import to_jsonable
from tssopt.sweep.point import (
    EXIT_TIMEOUT,
    ROW_FILE,
    PointTask,
    design_overrides,
    read_row,
    run_point,
)
from tssopt.sweep.spec import BASELINE, Sweep

__all__ = [
    "MANIFEST",
    "SweepClash",
    "SweepOutcome",
    "SweepProgress",
    "check_directory",
    "run_sweep",
    "table_columns",
]

MANIFEST = "sweep.json"
RESULTS_CSV = "results.csv"


class SweepClash(Exception):
    """OUTDIR holds results this sweep must not overwrite (a different sweep)."""


@dataclass(frozen=True)
class SweepProgress:
    total: int
    done: int
    failed: int
    running: int
    skipped: int
    elapsed: float

    @property
    def eta(self) -> float | None:
        new = self.done - self.skipped
        remaining = self.total - self.done
        if new <= 0 or remaining <= 0:
            return None
        return self.elapsed / new * remaining


@dataclass(frozen=True)
class SweepOutcome:
    rows: list
    status: str  # "complete" or "interrupted"
    skipped: int
    ran: int
    failed: int
    wall_s: float
    workers: int
    design_errors: dict = field(default_factory=dict)


def table_columns(sweep: Sweep) -> list[str]:
    """The columns of results.csv, in order."""
    design = ["design"] if sweep.designs else []
    return [
        "index",
        "key",
        *design,
        *sweep.parameter_keys,
        "status",
        "exit_code",
        "error",
        *(m.name for m in sweep.metrics),
        "point_wall_s",
        "timeout_s",
        "worker_pid",
    ]


def check_directory(sweep: Sweep, directory: Path, force: bool, fingerprint: dict) -> None:
    """Refuse an OUTDIR that holds another sweep's results (unless ``force``; then every
    point runs again), or anything else; writes nothing. ``fingerprint``: the sweep's
    :meth:`~tssopt.sweep.spec.Sweep.fingerprint`."""
    manifest = directory / MANIFEST
    if directory.exists() and not directory.is_dir():
        raise SweepClash(f"-o {directory}: exists and is not a directory")
    if manifest.exists() and not force:
        try:
            recorded = json.loads(manifest.read_text()).get("fingerprint")
        except ValueError:
            recorded = None
        if recorded != to_jsonable(fingerprint):
            raise SweepClash(
                f"-o {directory}: holds the results of a different sweep (another base "
                "problem, command, set or designs); choose another directory or pass --force "
                "to run every point again"
            )
    elif not manifest.exists() and directory.exists() and any(directory.iterdir()) and not force:
        raise SweepClash(
            f"-o {directory}: is not empty and holds no sweep; choose another directory or "
            "pass --force"
        )


def _write_manifest(sweep: Sweep, directory: Path, fingerprint: dict) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / MANIFEST).write_text(
        json.dumps(
            to_jsonable(
                {
                    "name": sweep.name,
                    "source": str(sweep.source),
                    "fingerprint": fingerprint,
                    "points": len(sweep.points),
                }
            ),
            indent=2,
        )
        + "\n"
    )


def _client(scheduler: str | None, workers: int | None):
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler, timeout="10s"), None
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        # A free port: the scheduler's HTTP server always starts, and a fixed one (8787)
        # clashes with a second sweep on the same machine.
        dashboard_address="127.0.0.1:0",
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster


def _point_folder(directory: Path, point) -> Path:
    return directory / "points" / f"{point.index:05d}-{point.key}"


def _error_row(sweep: Sweep, point, reason: str) -> dict:
    """The row of a point that could not run (no summary, no metrics)."""
    return {
        "index": point.index,
        "key": point.key,
        **_columns(sweep, point),
        "status": "error",
        "exit_code": None,
        "error": reason,
    }


def _columns(sweep: Sweep, point) -> dict:
    columns = {"design": point.design} if sweep.designs else {}
    columns.update({key: point.parameters.get(key) for key in sweep.parameter_keys})
    return columns


def _design_sources(sweep: Sweep, directory: Path, client, log, force: bool) -> tuple[dict, dict]:
    """label -> extra --set assignments for a replay design, and label -> why it failed.
    Designs given as problem files are solved first (once: kept in OUTDIR/designs;
    ``force`` solves them again)."""
    extra, errors, solving = {}, {}, {}
    for label, design in sweep.designs.items():
        if design == BASELINE:
            extra[label] = ()
        elif design.directory is not None:
            extra[label] = design_overrides(Path(design.directory))
        else:
            folder = directory / "designs" / _safe(label)
            row = None if force else read_row(folder)
            if row is not None and row.get("base") == design.solve and _usable(row):
                extra[label] = design_overrides(folder)
                continue
            log(f"solving design {label!r} ({Path(design.solve).name}) first")
            task = PointTask(
                -1, label, "solve", design.solve, (), str(folder), (), {"base": design.solve}, True
            )
            solving[label] = client.submit(
                run_point, task, pure=False, key=f"design-{_safe(label)}"
            )
    for label, future in solving.items():
        try:
            row = future.result()
        except Exception as error:  # the worker died solving it, say: the reason is data
            row = {"status": "error", "error": f"{type(error).__name__}: {error}"}
        if _usable(row):
            extra[label] = design_overrides(directory / "designs" / _safe(label))
        else:
            errors[label] = f"design {label!r} could not be solved: {row['error']}"
    for label, overrides in extra.items():
        try:
            load_problem(sweep.base, (*sweep.fixed, *overrides))
        except ProblemError as error:
            errors[label] = f"design {label!r} does not fit the base problem: " + "; ".join(
                error.problems
            )
    return extra, errors


def _usable(row: dict) -> bool:
    """A solved design worth replaying: optimal, or acceptable (its report says why)."""
    return row.get("status") in ("optimal", "acceptable")


def _safe(label: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in label)


class _Table:
    """results.csv, a row appended as each point finishes."""

    def __init__(self, path: Path, columns: list[str]):
        self.path, self.columns = path, columns

    def start(self, rows: list[dict]) -> None:
        with self.path.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, self.columns, extrasaction="ignore")
            writer.writeheader()
            for row in sorted(rows, key=lambda r: r["index"]):
                writer.writerow(_csv_row(row))

    def append(self, row: dict) -> None:
        with self.path.open("a", newline="") as handle:
            csv.DictWriter(handle, self.columns, extrasaction="ignore").writerow(_csv_row(row))


def _csv_row(row: dict) -> dict:
    return {
        k: (json.dumps(v) if isinstance(v, list | dict) else "" if v is None else v)
        for k, v in row.items()
    }


def _finished(row: dict, sweep: Sweep) -> bool:
    """Kept by a resumed sweep: a result, or a failure of the run itself (exit 1), or a
    point stopped at a timeout no shorter than this sweep's. Errors that may not recur
    (an exception, a worker that died) are run again."""
    code = row.get("exit_code")
    if code == EXIT_TIMEOUT:
        return sweep.timeout_s is not None and (row.get("timeout_s") or 0) >= sweep.timeout_s
    return code in (0, 1)


def _failed(row: dict) -> bool:
    return row.get("exit_code") != 0


def run_sweep(
    sweep: Sweep,
    directory: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    force: bool = False,
    progress: Callable[[SweepProgress], None] | None = None,
    log: Callable[[str], None] = lambda message: None,
) -> SweepOutcome:
    """Run every unfinished point of ``sweep`` into ``directory`` and collect the rows.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://host:8786``); default: a
        LocalCluster of ``workers`` processes (one per core).
    force : bool
        Run every point again, finished or not.
    progress : callable, optional
        Called with a :class:`SweepProgress` as points finish (and every second).
    """
    started = time.perf_counter()
    fingerprint = sweep.fingerprint()  # reads the base file and the designs' files
    check_directory(sweep, directory, force, fingerprint)
    rows, todo = {}, []
    for point in sweep.points:
        row = None if force else read_row(_point_folder(directory, point))
        if row is not None and row.get("key") == point.key and _finished(row, sweep):
            rows[point.index] = row
        else:
            todo.append(point)
    skipped = len(rows)
    if skipped:
        log(f"{skipped} of {len(sweep.points)} points already finished in {directory}/ (kept)")
    # Connect before writing anything: an unreachable scheduler leaves OUTDIR as it was.
    client, cluster = _client(scheduler, workers) if todo else (None, None)
    _write_manifest(sweep, directory, fingerprint)
    for point in todo if force else ():
        (_point_folder(directory, point) / ROW_FILE).unlink(missing_ok=True)
    table = _Table(directory / RESULTS_CSV, table_columns(sweep))
    table.start(list(rows.values()))
    status, workers_used, design_errors = "complete", 0, {}
    if client is not None:
        try:
            workers_used = len(client.scheduler_info()["workers"])
            log(f"{len(todo)} points to run on {workers_used} dask workers")
            if client.dashboard_link:
                log(f"dask dashboard: {client.dashboard_link}")
            extra, design_errors = (
                _design_sources(sweep, directory, client, log, force) if sweep.designs else ({}, {})
            )
            status = _run_points(
                sweep,
                directory,
                todo,
                extra,
                design_errors,
                client,
                table,
                rows,
                progress,
                started,
                skipped,
            )
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    # A point a worker finished while the client was stopping has its row on disk.
    for point in todo:
        row = read_row(_point_folder(directory, point))
        if point.index not in rows and row is not None and row.get("key") == point.key:
            rows[point.index] = row
    ordered = [rows[index] for index in sorted(rows)]
    table.start(ordered)
    return SweepOutcome(
        rows=ordered,
        status=status,
        skipped=skipped,
        ran=len(ordered) - skipped,
        failed=sum(map(_failed, ordered)),
        wall_s=time.perf_counter() - started,
        workers=workers_used,
        design_errors=design_errors,
    )


def _run_points(
    sweep, directory, todo, extra, design_errors, client, table, rows, progress, started, skipped
) -> str:
    """Submit the points, collect their rows as they finish; "complete" or "interrupted"."""
    from dask.distributed import wait

    futures = {}
    try:
        for point in todo:
            if point.design in design_errors:
                row = _error_row(sweep, point, design_errors[point.design])
                rows[point.index] = row
                table.append(row)
                continue
            task = PointTask(
                index=point.index,
                key=point.key,
                command="solve" if sweep.command == "solve" else "simulate",
                base=str(sweep.base),
                overrides=point.overrides + extra.get(point.design, ()),
                folder=str(_point_folder(directory, point)),
                metrics=sweep.metrics,
                columns=_columns(sweep, point),
                timeout_s=sweep.timeout_s,
            )
            futures[client.submit(run_point, task, pure=False, key=f"point-{point.key}")] = point
        n_workers = max(len(client.scheduler_info()["workers"]), 1)
        pending, last_report = set(futures), 0.0
        while pending:
            try:
                done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:  # nothing finished this second
                done = set()
            for future in done:
                row = _row_of(future, futures[future], sweep)
                rows[row["index"]] = row
                table.append(row)
            now = time.perf_counter()
            if progress is not None and (done or now - last_report > 1.0):
                last_report = now
                queued = sum(len(v) for v in client.processing().values())
                progress(
                    SweepProgress(
                        total=len(sweep.points),
                        done=len(rows),
                        failed=sum(map(_failed, rows.values())),
                        running=min(queued, n_workers),
                        skipped=skipped,
                        elapsed=now - started,
                    )
                )
    except KeyboardInterrupt:
        for future in futures:
            future.cancel()
        return "interrupted"
    return "complete"


def _row_of(future, point, sweep: Sweep) -> dict:
    """The point's row; a task that raised (its worker died too often, say) is a row too."""
    try:
        return future.result()
    except Exception as error:  # recorded, never stops the sweep
        reason = f"{type(error).__name__}: {error}"
        if type(error).__name__ == "KilledWorker":
            reason = f"the worker running this point died repeatedly ({error})"
        return _error_row(sweep, point, reason[:500])


def progress_line(progress: SweepProgress) -> str:
    eta = progress.eta
    eta_text = "" if eta is None else f", ETA {eta:4.0f} s"
    return (
        f"  [{progress.elapsed:6.1f} s] {progress.done}/{progress.total} done "
        f"({progress.failed} failed), {progress.running} running{eta_text}"
    )


def print_progress(quiet: bool) -> Callable[[SweepProgress], None] | None:
    if quiet:
        return None
    interactive = sys.stderr.isatty()
    shown = {"done": -1}

    def show(progress: SweepProgress) -> None:
        # A terminal gets a live line; a log file a line per finished point.
        if not interactive and progress.done == shown["done"]:
            return
        shown["done"] = progress.done
        end = "\r" if interactive else "\n"
        print(progress_line(progress), end=end, file=sys.stderr, flush=True)

    return show
