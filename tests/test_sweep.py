"""``tssopt sweep``: sweep files, points, metrics, and real runs on a dask LocalCluster.

The runs use real ``dask.distributed`` clusters of 2 worker processes (no mocks): a grid
whose rows must equal the single runs, a Monte Carlo replay of a solved design, a sweep
stopped by Ctrl-C and killed mid-way then resumed, and a worker killed mid-point.
"""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from tssopt.cli import main
from tssopt.problem import load_problem
from tssopt.sweep import load_sweep, probability_interval, run_sweep
from tssopt.sweep.runner import _finished
from tssopt.sweep.spec import Metric, metric_value

PROBLEMS = Path(__file__).parent.parent / "problems"
# Fig. 5 with the ideal mechanism: a fast, well-known design for tests of the machinery.
IDEAL_FIG5 = Path(__file__).parent / "problems" / "retrieve_e005_ideal.yaml"
FIG5 = PROBLEMS / "fig5.yaml"
SHORT = ["simulate.orbits=0.05", "simulate.samples_per_orbit=400"]


def write_sweep(directory: Path, name: str = "sweep.yaml", **keys) -> Path:
    spec = {"name": "test", "base": str(FIG5), "command": "simulate", "set": SHORT, **keys}
    path = directory / name
    path.write_text(yaml.safe_dump(spec))
    return path


def coarse_design(directory: Path, rounds: int) -> Path:
    """The ideal-mechanism Fig. 5 design on 40 intervals, ``rounds`` of refinement."""
    coarse = yaml.safe_load((IDEAL_FIG5).read_text())
    coarse["optimize"]["mesh"]["intervals"] = 40
    coarse["optimize"]["refine"]["rounds"] = rounds
    path = directory / "design.yaml"
    path.write_text(yaml.safe_dump(coarse))
    return path


def rows_of(directory: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(directory.glob("points/*/row.json"))]


# --- the sweep file ----------------------------------------------------------------------
BAD_SWEEPS = {
    "unknown key": ({"grid": {"initial.spin_rate": [2]}, "colour": 1}, "colour: unknown key"),
    "bad command": ({"command": "fly"}, "command: Input should be"),
    "no such problem key": ({"grid": {"system.nope": [1, 2]}}, "system.nope: unknown key"),
    "value out of range": ({"grid": {"orbit.e": [0.1, 1.5]}}, "point 1 (orbit.e=1.5): orbit.e"),
    "empty grid list": ({"grid": {"initial.spin_rate": []}}, "grid.initial.spin_rate: expected"),
    "range without num or step": (
        {"grid": {"initial.spin_rate": {"start": 2, "stop": 3}}},
        "give either num or step",
    ),
    "bad distribution": (
        {"samples": {"count": 2, "parameters": {"system.C": {"distribution": "cauchy"}}}},
        "'cauchy' is not a distribution",
    ),
    "relative on a word": (
        {
            "samples": {
                "count": 2,
                "parameters": {
                    "name": {"distribution": "uniform", "low": 0.9, "high": 1.1, "relative": True}
                },
            }
        },
        "samples.parameters.name: relative needs a number",
    ),
    "event on no metric": (
        {"grid": {"initial.spin_rate": [2]}, "events": {"slack": "strain_min < 0"}},
        "events.slack: 'strain_min' is not a metric",
    ),
    "designs without replay": (
        {"grid": {"initial.spin_rate": [2]}, "designs": {"sine": "baseline"}},
        "designs: only for command replay",
    ),
    "replay without designs": ({"command": "replay"}, "designs: required for command replay"),
    "replay of a folder without a design": (
        {"command": "replay", "designs": {"x": {"directory": "/nonexistent"}}},
        "designs.x.directory: '/nonexistent' holds no profile.csv",
    ),
    "solve of a file without optimize": ({"command": "solve"}, "has no optimize section"),
    "bad fixed set": ({"set": ["simulate.orbits"]}, "set: --set 'simulate.orbits'"),
}


@pytest.mark.parametrize("case", BAD_SWEEPS, ids=list(BAD_SWEEPS))
def test_bad_sweep_files_are_refused(case, tmp_path, capsys):
    keys, expected = BAD_SWEEPS[case]
    path = write_sweep(tmp_path, **keys)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "-q"]) == 2
    error = capsys.readouterr().err
    assert expected in error, error
    assert "Traceback" not in error
    assert not out.exists()


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        (["--workers", "0"], "--workers 0: expected"),
        (["--workers", "2", "--scheduler", "tcp://x:1"], "only for the local cluster"),
    ],
)
def test_bad_worker_options_are_refused(options, expected, tmp_path, capsys):
    path = write_sweep(tmp_path, grid={"initial.spin_rate": [2.0]})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), *options]) == 2
    assert expected in capsys.readouterr().err
    assert not out.exists()


def test_an_unreachable_scheduler_is_bad_input_and_writes_nothing(tmp_path, capsys):
    path = write_sweep(tmp_path, grid={"initial.spin_rate": [2.0]})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in capsys.readouterr().err
    assert not out.exists()


def test_grid_ranges_samples_and_relative_draws(tmp_path):
    path = write_sweep(
        tmp_path,
        grid={
            "initial.spin_rate": {"start": 2.0, "stop": 3.0, "step": 0.5},
            "control.offset.mu_alpha": {"start": 0.1, "stop": 10, "num": 3, "log": True},
        },
        samples={
            "count": 4,
            "seed": 7,
            "parameters": {
                "system.C": {"distribution": "uniform", "low": 0.8, "high": 1.2, "relative": True},
                "initial.rates.chi": {"distribution": "normal", "mean": 0.001, "std": 1e-4},
            },
        },
    )
    sweep = load_sweep(path)
    assert len(sweep.points) == 3 * 3 * 4
    assert sorted({p.parameters["initial.spin_rate"] for p in sweep.points}) == [2.0, 2.5, 3.0]
    gains = sorted({p.parameters["control.offset.mu_alpha"] for p in sweep.points})
    assert gains == pytest.approx([0.1, 1.0, 10.0])
    # EA ±20 % of fig5's C = 1e8; the same samples at every grid point (common numbers).
    stiffness = [p.parameters["system.C"] for p in sweep.points[:4]]
    assert all(0.8e8 <= c <= 1.2e8 for c in stiffness)
    assert [p.parameters["system.C"] for p in sweep.points[4:8]] == stiffness
    # Each sample has its own stream: more samples keep the first ones (and their keys).
    spec = yaml.safe_load(path.read_text())
    spec["samples"]["count"] = 6
    more = load_sweep(
        write_sweep(tmp_path, "more.yaml", **{k: spec[k] for k in ("grid", "samples")})
    )
    assert [p.key for p in more.points[:4]] == [p.key for p in sweep.points[:4]]
    assert len({p.key for p in sweep.points}) == len(sweep.points)
    # The point's problem carries the drawn values.
    problem = load_problem(FIG5, sweep.points[5].overrides)
    assert problem.system.stiffness[0] == pytest.approx(sweep.points[5].parameters["system.C"])


def test_metric_paths_with_wildcards():
    summary = {
        "metrics": {
            "satellites": [
                {"max_abs_deg": {"chi": 0.1, "phi": 0.3}},
                {"max_abs_deg": {"chi": 0.2}},
            ],
            "tethers": [{"strain": {"min": -1e-5}}, {"strain": {"min": 2e-5}}],
        }
    }
    assert metric_value(summary, Metric("a", "metrics.satellites[*].max_abs_deg.*", "max")) == 0.3
    assert metric_value(summary, Metric("b", "metrics.tethers[*].strain.min", "min")) == -1e-5
    assert metric_value(summary, Metric("c", "metrics.tethers[1].strain.min")) == 2e-5
    assert metric_value(summary, Metric("d", "metrics.tethers[5].strain.min")) is None
    assert metric_value(summary, Metric("e", "metrics.satellites.*.max_abs_deg.chi", "mean")) == (
        pytest.approx(0.15)
    )


def test_clopper_pearson_interval():
    # Closed forms: 0 of n gives [0, 1 - (alpha/2)^(1/n)]; n of n its mirror.
    low, high = probability_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(1 - 0.025 ** (1 / 10))
    low, high = probability_interval(10, 10)
    assert high == 1.0 and low == pytest.approx(0.025 ** (1 / 10))
    low, high = probability_interval(5, 10)  # tabulated: [0.1871, 0.8129]
    assert (low, high) == pytest.approx((0.18709, 0.81291), abs=1e-5)


# --- real runs on a dask LocalCluster ------------------------------------------------------
def test_grid_sweep_on_two_workers_equals_the_single_runs(tmp_path, capsys):
    # Two spin rates × two step budgets: the 60-step points fail (the integrator stops),
    # are recorded with their reason, and do not stop the sweep.
    path = write_sweep(
        tmp_path,
        grid={"initial.spin_rate": [2.0, 3.0], "simulate.max_num_steps": [60, 500000]},
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "--workers", "2", "-q"]) == 0
    rows = rows_of(out)
    assert len(rows) == 4 and len({r["worker_pid"] for r in rows}) == 2
    failed = [r for r in rows if r["exit_code"] != 0]
    assert {r["simulate.max_num_steps"] for r in failed} == {60}
    assert all(r["status"] == "failed" and "failed:" in r["error"] for r in failed)
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["index"] for r in table] == [0, 1, 2, 3]
    csv_lines = (out / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 5
    for row in (r for r in rows if r["exit_code"] == 0):
        # The same number as a tssopt simulate run by hand, and as the point's own summary.
        single = tmp_path / f"single-{row['index']}"
        sets = [*SHORT, f"initial.spin_rate={row['initial.spin_rate']}"]
        assert (
            main(
                [
                    "simulate",
                    str(FIG5),
                    "-o",
                    str(single),
                    "-q",
                    *(item for s in sets for item in ("--set", s)),
                ]
            )
            == 0
        )
        metrics = json.loads((single / "summary.json").read_text())["metrics"]
        strains = [t["strain"]["min"] for t in metrics["tethers"]]
        assert row["min_strain"] == pytest.approx(min(strains), rel=1e-9)
        peaks = [v for s in metrics["satellites"] for v in s["max_abs_deg"].values()]
        assert row["peak_attitude_deg"] == pytest.approx(max(peaks), rel=1e-9)
        parquet_row = table[row["index"]]
        assert parquet_row["min_strain"] == row["min_strain"]
    assert (out / "heatmap.png").stat().st_size > 0
    report = (out / "report.md").read_text()
    assert "| failed | status != success | 2/4 |" in report
    # Run again: every point is kept, nothing rerun or rewritten.
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("points/*/row.json")}
    capsys.readouterr()
    assert main(["sweep", str(path), "-o", str(out), "-q"]) == 0
    assert "0 run now, 4 kept" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in out.glob("points/*/row.json")} == stamps
    # Another sweep into the same folder is refused; --force runs it all again.
    other = write_sweep(
        tmp_path, "other.yaml", grid={"initial.spin_rate": [2.5]}, set=[*SHORT, "orbit.e=0.0"]
    )
    assert main(["sweep", str(other), "-o", str(out), "-q"]) == 2
    assert "holds the results of a different sweep" in capsys.readouterr().err


def test_monte_carlo_replay_of_a_solved_design(tmp_path):
    design_file = coarse_design(tmp_path, rounds=1)
    path = write_sweep(
        tmp_path,
        base=str(IDEAL_FIG5),
        command="replay",
        set=["simulate.orbits=0.12", "simulate.samples_per_orbit=400"],
        designs={"optimum": {"solve": str(design_file)}, "sine": "baseline"},
        samples={
            "count": 3,
            "seed": 1,
            "parameters": {
                "system.C": {"distribution": "uniform", "low": 0.8, "high": 1.2, "relative": True}
            },
        },
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "--workers", "2", "-q"]) == 0
    rows = rows_of(out)
    assert len(rows) == 6 and all(r["exit_code"] == 0 for r in rows)
    design = json.loads((out / "designs" / "optimum" / "summary.json").read_text())
    for row in rows:
        folder = next(out.glob(f"points/*-{row['key']}"))
        echo = json.loads((folder / "summary.json").read_text())["problem"]
        if row["design"] == "optimum":  # the design's gains and its tabulated profile
            gains = design["gains"]["optimal"]
            assert echo["control"]["offset"]["mu_alpha"] == pytest.approx(gains["mu_alpha"])
            assert echo["tethers"][0]["law"] == "table"
        else:  # the base file's own law and gains
            assert echo["tethers"][0]["law"] == "sine"
            assert echo["control"]["offset"]["mu_alpha"] == pytest.approx(0.2)
    # The same samples for both designs (common random numbers).
    by_design = {
        d: sorted(r["system.C"] for r in rows if r["design"] == d) for d in ("optimum", "sine")
    }
    assert by_design["optimum"] == by_design["sine"]
    assert (out / "histograms.png").stat().st_size > 0 and (out / "events.png").stat().st_size > 0
    assert "| optimum | slack | min_strain < 0.0 | 0/3 |" in (out / "report.md").read_text()


def test_a_replay_sweep_takes_the_tether_model_as_a_parameter(tmp_path):
    """A massless design replayed on the massless tether and on the same tether with its
    mass (Fig. 5's Dyneema line, 4 beads): model.tether is a grid parameter like any other
    key, and the rows say what the mass did."""
    design_file = coarse_design(tmp_path, rounds=0)
    path = write_sweep(
        tmp_path,
        base=str(IDEAL_FIG5),
        command="replay",
        set=[
            "simulate.orbits=0.1",
            "simulate.samples_per_orbit=400",
            "system.tether_density=2.3255e-5",
            "model.elements=4",
        ],
        designs={"optimum": {"solve": str(design_file)}},
        grid={"model.tether": ["massless", "beads"]},
        metrics={
            "final_spin_rate": {"path": "metrics.tethers[*].spin_rate.final", "reduce": "min"},
            "peak_chi_deg": {"path": "metrics.satellites[*].max_abs_deg.chi", "reduce": "max"},
        },
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "--workers", "1", "-q"]) == 0
    rows = {row["model.tether"]: row for row in rows_of(out)}
    assert set(rows) == {"massless", "beads"}
    assert all(row["exit_code"] == 0 for row in rows.values())
    heavy, light = rows["beads"], rows["massless"]
    # The tether's own momentum lowers the spin after the retrieval by about 0.5 %, and
    # its bow turns the satellites by its end angle (0.4° against 0.007°).
    assert -0.01 < heavy["final_spin_rate"] / light["final_spin_rate"] - 1 < -0.002
    assert heavy["peak_chi_deg"] > 10 * light["peak_chi_deg"]
    folder = next(out.glob(f"points/*-{heavy['key']}"))
    assert (folder / "tether_shape.csv").stat().st_size > 0


def test_a_point_over_its_timeout_is_stopped_and_recorded(tmp_path):
    # Fifty orbits of Fig. 5 take a minute; the 8 s limit stops them, the short run (a
    # process of its own: about 2 s) finishes.
    path = write_sweep(tmp_path, grid={"simulate.orbits": [0.01, 50.0]}, timeout_s=8.0)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "-o", str(out), "--workers", "2", "-q"]) == 0
    short, long = sorted(rows_of(out), key=lambda r: r["simulate.orbits"])
    assert short["exit_code"] == 0 and short["status"] == "success"
    assert long["exit_code"] == 124 and long["status"] == "timeout"
    assert "timeout_s (8 s)" in long["error"] and long["min_strain"] is None
    assert 8.0 <= long["point_wall_s"] < 20.0
    # Kept when resumed with the same limit; to be run again when the limit is raised.
    assert main(["sweep", str(path), "-o", str(out), "-q"]) == 0
    assert rows_of(out)[1]["point_wall_s"] == long["point_wall_s"]
    sweep = load_sweep(path)
    assert _finished(long, sweep)
    assert not _finished(long, dataclasses.replace(sweep, timeout_s=60.0))


POINTS = 24  # of the interrupted sweep


def _sweep_process(path: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "tssopt", "sweep", str(path), "-o", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a shell's job: Ctrl-C reaches all
        # A suite started in the background of a script inherits SIGINT ignored, and so
        # would the sweep (Python keeps an ignored SIGINT): Ctrl-C as a terminal sends it.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _wait_for_rows(out: Path, count: int, process: subprocess.Popen, timeout: float = 120.0):
    deadline = time.monotonic() + timeout
    while len(rows_of(out)) < count:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the sweep made no progress"
        time.sleep(0.1)


def test_ctrl_c_and_a_killed_sweep_lose_nothing_finished(tmp_path):
    # 24 points: with 8 the whole sweep once finished (8/8 at 4.3 s) before the Ctrl-C
    # sent after its second row arrived.
    path = write_sweep(
        tmp_path,
        set=["simulate.orbits=0.1", "simulate.samples_per_orbit=400"],
        grid={"initial.spin_rate": {"start": 2.0, "stop": 3.4, "num": POINTS}},
    )
    out = tmp_path / "out"
    process = _sweep_process(path, out)
    _wait_for_rows(out, 2, process)
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C
    _, error = process.communicate(timeout=60)
    assert process.returncode == 130, error
    assert "run the same command to resume" in error
    kept = {p: p.stat().st_mtime_ns for p in out.glob("points/*/row.json")}
    assert len(kept) >= 2
    assert len((out / "results.csv").read_text().splitlines()) == 1 + len(kept)
    # Now killed outright, mid-way, after at least one more point.
    process = _sweep_process(path, out)
    _wait_for_rows(out, len(kept) + 1, process)
    os.killpg(process.pid, signal.SIGKILL)
    process.communicate(timeout=30)
    finished = {p: p.stat().st_mtime_ns for p in out.glob("points/*/row.json")}
    assert all(finished[p] == kept[p] for p in kept)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "tssopt",
            "sweep",
            str(path),
            "-o",
            str(out),
            "--workers",
            "2",
            "-q",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert f"{len(finished)} kept" in result.stdout
    rows = rows_of(out)
    assert len(rows) == POINTS and all(r["exit_code"] == 0 for r in rows)
    assert all(p.stat().st_mtime_ns == finished[p] for p in finished)


def test_a_worker_that_dies_mid_point_is_replaced_and_its_point_rerun(tmp_path):
    from dask.distributed import Client, LocalCluster

    path = write_sweep(
        tmp_path,
        set=["simulate.orbits=0.3", "simulate.samples_per_orbit=400"],
        grid={"initial.spin_rate": [2.0, 2.5, 3.0, 3.5]},
    )
    sweep = load_sweep(path)
    out = tmp_path / "out"
    with LocalCluster(
        n_workers=2, threads_per_worker=1, dashboard_address="127.0.0.1:0"
    ) as cluster:
        with Client(cluster) as client:
            pids = client.run(os.getpid)
            outcome = {}
            thread = threading.Thread(
                target=lambda: outcome.update(
                    result=run_sweep(sweep, out, scheduler=cluster.scheduler_address)
                )
            )
            thread.start()
            deadline = time.monotonic() + 60
            while not any(client.processing().values()):
                assert time.monotonic() < deadline
                time.sleep(0.05)
            time.sleep(0.3)  # inside the point
            busy, keys = next((a, k) for a, k in client.processing().items() if k)
            victim = pids[busy]
            os.kill(victim, signal.SIGKILL)
            thread.join(timeout=240)
    result = outcome["result"]
    assert result.status == "complete" and result.failed == 0
    assert len(result.rows) == 4 and all(r["exit_code"] == 0 for r in result.rows)
    # The points the dead worker held were run again, by another worker process.
    lost = {key.removeprefix("point-") for key in keys}
    rerun = [r for r in result.rows if r["key"] in lost]
    assert rerun and all(r["worker_pid"] != victim for r in rerun)
    assert all(np.isfinite(r["peak_attitude_deg"]) for r in result.rows)


@pytest.mark.parametrize("physical", [False, True])
def test_a_replayed_design_reads_its_profile_in_the_problems_length_unit(tmp_path, physical):
    """profile.csv has l0_j (L_ref) and l0_j_m (metres): an SI problem's replay reads metres."""
    from tssopt.sweep.point import design_overrides

    system = {"physical": {"mass": 25.0}} if physical else {"C": 1e8}
    summary = {"problem": {"file": {"system": system}}, "gains": {"optimal": {"nu_alpha": 2.0}}}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    (tmp_path / "profile.csv").write_text("theta,l0_1,dl0_1,l0_1_m\n0,1,0,4.47\n1,2,0,8.94\n")
    overrides = design_overrides(tmp_path, n_tethers=1)
    table = json.loads(next(o for o in overrides if o.startswith("tethers[0]=")).split("=", 1)[1])
    assert table["column"] == ("l0_1_m" if physical else "l0_1")
    assert "control.offset.nu_alpha=2.0" in overrides
