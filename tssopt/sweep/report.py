"""What a sweep leaves behind: results.parquet/csv, plots that fit it, report.md.

A grid of one key gives lines of every metric over it, a grid of two keys heat maps;
samples give histograms per design and the probability of every event (a tether went
slack, spin lost, a failed run) with its exact (Clopper–Pearson) 95 % interval.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tssopt.sweep.spec import Sweep

__all__ = ["event_probabilities", "probability_interval", "write_outputs"]

CONFIDENCE = 0.95


def probability_interval(hits: int, trials: int, confidence: float = CONFIDENCE):
    """Clopper–Pearson interval of a binomial probability (exact, conservative)."""
    from scipy.stats import beta

    if trials == 0:
        return (math.nan, math.nan)
    alpha = 1.0 - confidence
    low = 0.0 if hits == 0 else float(beta.ppf(alpha / 2, hits, trials - hits + 1))
    high = 1.0 if hits == trials else float(beta.ppf(1 - alpha / 2, hits + 1, trials - hits))
    return (low, high)


def _groups(sweep: Sweep, rows: Sequence[dict]) -> dict:
    labels = list(sweep.designs) or [None]
    return {label: [r for r in rows if r.get("design") == label] for label in labels}


def event_probabilities(sweep: Sweep, rows: Sequence[dict]) -> list[dict]:
    """Per design and event: hits, trials, probability and its 95 % interval; ``any`` is
    the union of the events."""
    table = []
    for label, group in _groups(sweep, rows).items():
        trials = len(group)
        flags = {event.name: [event.holds(r) for r in group] for event in sweep.events}
        flags["any"] = (
            [any(values) for values in zip(*flags.values(), strict=True)] if flags else []
        )
        for name, values in flags.items():
            hits = int(sum(values))
            low, high = probability_interval(hits, trials)
            table.append(
                {
                    "design": label,
                    "event": name,
                    "condition": next(
                        (e.text for e in sweep.events if e.name == name), "any of these"
                    ),
                    "hits": hits,
                    "trials": trials,
                    "probability": hits / trials if trials else math.nan,
                    "ci_low": low,
                    "ci_high": high,
                }
            )
    return table


def _numeric(rows: Sequence[dict], name: str) -> np.ndarray:
    values = [r.get(name) for r in rows]
    return np.array(
        [
            float(v) if isinstance(v, int | float) and not isinstance(v, bool) else np.nan
            for v in values
        ]
    )


def _plotted_metrics(sweep: Sweep, rows: Sequence[dict]) -> list[str]:
    names = []
    for metric in sweep.metrics:
        values = _numeric(rows, metric.name)
        if np.isfinite(values).any() and metric.name not in ("wall_time_s",):
            names.append(metric.name)
    return names[:9]


def _panels(count: int):
    from tssopt.plotting import plt

    columns = min(3, count)
    rows = math.ceil(count / columns)
    figure, axes = plt.subplots(
        rows,
        columns,
        figsize=(4.2 * columns + 1.5, 3.0 * rows),
        layout="constrained",
        squeeze=False,
    )
    for axis in axes.flat[count:]:
        axis.set_visible(False)
    return figure, list(axes.flat[:count])


def _outside_legend(figure, axis) -> None:
    """One legend for the figure, outside the data (the designs share their colours)."""
    handles, labels = axis.get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="outside right upper", fontsize=7, frameon=False)


def _save(figure, path: Path) -> Path:
    from tssopt.plotting import plt

    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _line_plot(sweep: Sweep, rows, directory: Path, names: list[str]) -> Path:

    key = sweep.grid_keys[0]
    figure, axes = _panels(len(names))
    for axis, name in zip(axes, names, strict=True):
        for label, group in _groups(sweep, rows).items():
            group = sorted(group, key=lambda r: r.get(key))
            x, y = _numeric(group, key), _numeric(group, name)
            axis.plot(x, y, "o-", ms=3, label=label or name)
            failed = np.array([r.get("exit_code") != 0 for r in group])
            if failed.any():  # a failed point has no value: marked at the lowest one
                floor = np.nanmin(y) if np.isfinite(y).any() else 0.0
                shown = np.where(np.isfinite(y[failed]), y[failed], floor)
                axis.plot(x[failed], shown, "x", color="red")
        axis.set_xlabel(key, fontsize=8)
        axis.set_ylabel(name, fontsize=8)  # a metric's name carries its unit (docs/sweep.md)
        axis.grid(True, lw=0.3)
    if sweep.designs:
        _outside_legend(figure, axes[0])
    figure.suptitle(f"{sweep.name}: metrics over {key} (x: failed point)", fontsize=10)
    return _save(figure, directory / "grid.png")


def _heat_maps(sweep: Sweep, rows, directory: Path, names: list[str]) -> Path:

    first, second = sweep.grid_keys[:2]
    group = next(iter(_groups(sweep, rows).values()))
    xs = sorted({r[first] for r in group})
    ys = sorted({r[second] for r in group})
    figure, axes = _panels(len(names))
    for axis, name in zip(axes, names, strict=True):
        grid = np.full((len(ys), len(xs)), np.nan)
        for r in group:
            value = _numeric([r], name)[0]
            grid[ys.index(r[second]), xs.index(r[first])] = value
        image = axis.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        for (i, j), value in np.ndenumerate(grid):
            bright = np.isfinite(value) and image.norm(value) > 0.6
            axis.text(
                j,
                i,
                "—" if not np.isfinite(value) else f"{value:.3g}",
                ha="center",
                va="center",
                fontsize=7,
                color="black" if bright else "white",
            )
        axis.set_xticks(range(len(xs)), [f"{x:g}" for x in xs], fontsize=7)
        axis.set_yticks(range(len(ys)), [f"{y:g}" for y in ys], fontsize=7)
        axis.set_xlabel(first, fontsize=8)
        axis.set_ylabel(second, fontsize=8)
        axis.set_title(name, fontsize=9)
        figure.colorbar(image, ax=axis, label=name)
    figure.suptitle(f"{sweep.name} (—: no value, the point failed)", fontsize=10)
    return _save(figure, directory / "heatmap.png")


def _histograms(sweep: Sweep, rows, directory: Path, names: list[str]) -> Path:

    figure, axes = _panels(len(names))
    for axis, name in zip(axes, names, strict=True):
        values = _numeric(rows, name)
        finite = values[np.isfinite(values)]
        edges = (
            np.histogram_bin_edges(finite, bins=min(30, max(5, finite.size // 5)))
            if finite.size
            else 10
        )
        for label, group in _groups(sweep, rows).items():
            data = _numeric(group, name)
            axis.hist(data[np.isfinite(data)], bins=edges, alpha=0.55, label=label or name)
        axis.set_xlabel(name, fontsize=8)
        axis.set_ylabel("points", fontsize=8)
    if sweep.designs:
        _outside_legend(figure, axes[0])
    figure.suptitle(f"{sweep.name}: distributions over {len(rows)} points", fontsize=10)
    return _save(figure, directory / "histograms.png")


def _event_plot(sweep: Sweep, events: list[dict], directory: Path) -> Path:
    from tssopt.plotting import plt

    names = list(dict.fromkeys(e["event"] for e in events))
    labels = list(dict.fromkeys(e["design"] for e in events))
    figure, axis = plt.subplots(
        figsize=(max(4.5, 1.3 * len(names) * len(labels)) + 1.5, 3.2), layout="constrained"
    )
    width = 0.8 / len(labels)
    for k, label in enumerate(labels):
        chosen = [
            next(e for e in events if e["event"] == n and e["design"] == label) for n in names
        ]
        p = np.array([e["probability"] for e in chosen])
        low = p - np.array([e["ci_low"] for e in chosen])
        high = np.array([e["ci_high"] for e in chosen]) - p
        axis.bar(
            np.arange(len(names)) + k * width,
            p,
            width,
            yerr=[low, high],
            capsize=3,
            label=label or "points",
        )
    axis.set_xticks(np.arange(len(names)) + 0.4 - width / 2, names)
    axis.set_ylim(0, 1)
    axis.set_ylabel(f"probability ({CONFIDENCE:.0%} interval)")
    _outside_legend(figure, axis)
    return _save(figure, directory / "events.png")


def write_plots(sweep: Sweep, rows: Sequence[dict], directory: Path) -> list[Path]:
    names = _plotted_metrics(sweep, rows)
    plots = []
    if not rows or not names:
        return plots
    if sweep.sample_keys:
        plots.append(_histograms(sweep, rows, directory, names))
        plots.append(_event_plot(sweep, event_probabilities(sweep, rows), directory))
    elif len(sweep.grid_keys) == 1:
        plots.append(_line_plot(sweep, rows, directory, names))
    elif len(sweep.grid_keys) >= 2:
        plots.append(_heat_maps(sweep, rows, directory, names))
    return plots


def _format(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value).replace("|", "\\|")


def _markdown_table(header: list[str], lines: list[list]) -> list[str]:
    text = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    text += ["| " + " | ".join(_format(v) for v in line) + " |" for line in lines]
    return text


def _statistics(sweep: Sweep, rows) -> list[list]:
    lines = []
    for label, group in _groups(sweep, rows).items():
        for metric in sweep.metrics:
            values = _numeric(group, metric.name)
            finite = values[np.isfinite(values)]
            if not finite.size:
                continue
            lines.append(
                [
                    label or "",
                    metric.name,
                    finite.size,
                    finite.mean(),
                    finite.std(),
                    finite.min(),
                    *np.percentile(finite, [5, 50, 95]),
                    finite.max(),
                ]
            )
    return lines


def write_report(sweep: Sweep, outcome, directory: Path, plots: list[Path]) -> Path:
    rows = outcome.rows
    lines = [f"# Sweep {sweep.name}", ""]
    if sweep.description:
        lines += [sweep.description, ""]
    lines += [
        f"- base problem: `{sweep.base}`; command: `{sweep.command}`; fixed: "
        + (", ".join(f"`{s}`" for s in sweep.fixed) or "none"),
        f"- points: {len(sweep.points)} ({outcome.ran} run now, {outcome.skipped} kept from an "
        f"earlier run, {outcome.failed} failed); status: {outcome.status}",
        f"- wall time {outcome.wall_s:.1f} s on {outcome.workers} dask workers",
        "- every point's own folder is under `points/` (its command, log and outputs);"
        " one row per point in `results.csv` and `results.parquet`",
        "",
    ]
    if sweep.designs:
        lines += ["## Designs", ""]
        for label, design in sweep.designs.items():
            text = (
                design
                if isinstance(design, str)
                else design.directory or f"solved from {design.solve}"
            )
            lines.append(
                f"- **{label}**: {text}"
                + (f" — {outcome.design_errors[label]}" if label in outcome.design_errors else "")
            )
        lines.append("")
    if sweep.events and rows:
        lines += ["## Events", ""]
        table = event_probabilities(sweep, rows)
        lines += _markdown_table(
            ["design", "event", "condition", "points", "probability", "95 % interval"],
            [
                [
                    e["design"] or "",
                    e["event"],
                    e["condition"],
                    f"{e['hits']}/{e['trials']}",
                    e["probability"],
                    f"[{e['ci_low']:.3g}, {e['ci_high']:.3g}]",
                ]
                for e in table
            ],
        )
        lines.append("")
    stats = _statistics(sweep, rows)
    if stats:
        lines += ["## Metrics", ""]
        lines += _markdown_table(
            ["design", "metric", "n", "mean", "std", "min", "p5", "median", "p95", "max"], stats
        )
        lines.append("")
    if rows and len(rows) <= 60:
        lines += ["## Points", ""]
        shown = [m.name for m in sweep.metrics][:6]
        header = [
            "index",
            *(["design"] if sweep.designs else []),
            *sweep.parameter_keys,
            "status",
            *shown,
        ]
        lines += _markdown_table(header, [[r.get(k) for k in header] for r in rows])
        lines.append("")
    failed = [r for r in rows if r.get("exit_code") != 0]
    if failed:
        lines += ["## Failed points", ""]
        for r in failed[:30]:
            values = ", ".join(f"{k}={r.get(k)!r}" for k in sweep.parameter_keys)
            lines.append(f"- point {r['index']} ({values}): {r.get('error')}")
        if len(failed) > 30:
            lines.append(f"- … and {len(failed) - 30} more (results.csv)")
        lines.append("")
    for plot in plots:
        lines += [f"![{plot.stem}]({plot.name})", ""]
    path = directory / "report.md"
    path.write_text("\n".join(lines))
    return path


def write_parquet(rows: Sequence[dict], path: Path, columns: list[str]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = {}
    for name in columns:
        values = [r.get(name) for r in rows]
        data[name] = [
            None if v is None else (repr(v) if isinstance(v, list | dict) else v) for v in values
        ]
        kinds = {type(v) for v in data[name] if v is not None}
        if kinds <= {int, float} and float in kinds:
            data[name] = [None if v is None else float(v) for v in data[name]]
        elif len(kinds) > 1:
            data[name] = [None if v is None else str(v) for v in data[name]]
    pq.write_table(pa.table(data), path)
    return path


def write_outputs(sweep: Sweep, outcome, directory: Path, columns: list[str]) -> list[Path]:
    """results.parquet (results.csv is the runner's), the plots and report.md."""
    written = [write_parquet(outcome.rows, directory / "results.parquet", columns)]
    plots = write_plots(sweep, outcome.rows, directory)
    written += plots
    written.append(write_report(sweep, outcome, directory, plots))
    return written
