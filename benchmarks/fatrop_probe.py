"""FATROP against IPOPT+MUMPS on tssopt's own first-round NLP (issue 13's probe).

Issue 13 names FATROP (CasADi's ``nlpsol('fatrop')``, a Riccati-based interior point
method) as the candidate for a structure-exploiting KKT solve, and asks that it be
measured on our real NLP before a transcription is written for it. This script does that
without a new transcription: it captures the first round's NLP of ``tssopt solve``, puts
its variables in stage order (interval k's start state x_k, then everything else of
interval k as u_k) and its rows in FATROP's order (interval k's continuity rows, negated
into x_{k+1} - D X_k, then its other rows), and hands the same functions and bounds to
both solvers from the same initial point.

Only NLPs without global variables are in its reach (free gains, a free duration or a
peak term would have to be carried as stage states): the satellite sweep's problem, the
profile alone with the ideal mechanism::

    timeout 900 python benchmarks/fatrop_probe.py 2            # two satellites
    PROBE_FATROP='{"linsol_perturbed_mode": true}' timeout 900 python benchmarks/fatrop_probe.py 2

``PROBE_MAX_ITER`` caps both solvers (default 60), ``PROBE_FATROP`` adds FATROP options
and ``PROBE_NLPSOL`` options of CasADi's interface (JSON, e.g. ``{"convexify_strategy":
"eigen-reflect"}``), ``PROBE_PRINT=1`` prints FATROP's iterations. FATROP's iteration cap does not
bound its restoration phase: run it under ``timeout``. With its default
``linsol_lu_fact_tol`` FATROP finds our stages' equality rows rank deficient (they are
not: 90 rows in 91 free controls, collocation and dynamics); ``PROBE_FATROP='
{"linsol_lu_fact_tol": 1e-14}'`` lets it take real steps.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import scipy.sparse as sparse

sys.path.insert(0, str(Path(__file__).resolve().parent))

from optimization import PROBLEMS, satellite_overrides

import tssopt.optimal.nlp as nlp_module
from tssopt.cli import main

REAL_NLPSOL = ca.nlpsol
GLOBAL_BLOCKS = ("G", "T", "S")


def variable_stages(transcription) -> tuple[np.ndarray, np.ndarray]:
    """Each variable's interval (the window's end is interval N) and whether it is an
    interval's start value."""
    grid, variables = transcription.grid, transcription.variables
    d, intervals = grid.degree, grid.intervals
    stage = np.full(variables.size, -1)
    start = np.zeros(variables.size, dtype=bool)
    for name in GLOBAL_BLOCKS:
        if variables.slices[name][1][0]:
            raise SystemExit(f"the NLP has global variables ({name}): out of this probe's reach")
    for name in ("Y", "P", "Z", "U"):
        rows, columns = variables.slices[name][1]
        column = np.arange(columns)
        index = variables.index(name, np.arange(rows)[:, None], column[None, :])
        if name in ("Y", "P"):
            stage[index] = np.minimum(column // (d + 1), intervals)
            start[index] = column % (d + 1) == 0
        else:
            stage[index] = column // d if name == "Z" else column
    stage[variables.slices["Z0"][0]] = 0
    assert (stage >= 0).all()
    return stage, start


def _rows(matrix: ca.DM) -> sparse.csr_matrix:
    """A CasADi sparse matrix as SciPy's, by rows."""
    return sparse.csc_matrix(
        (np.array(matrix.nonzeros()), np.array(matrix.row()), np.array(matrix.colind())),
        shape=matrix.shape,
    ).tocsr()


def stage_order(transcription):
    """The permutations of w and g into FATROP's order, the rows' signs and the sizes."""
    stage, start = variable_stages(transcription)
    intervals = transcription.grid.intervals
    pattern = transcription.jac_g.sparsity_out(1)
    jacobian = _rows(ca.DM(pattern, 1.0))
    linear = _rows(transcription._L_matrix)
    gap = np.char.startswith(transcription.row_keys.group.astype(str), "continuity")
    row_stage = np.full(pattern.size1(), -1)
    successor = np.full(pattern.size1(), -1)
    for i in range(pattern.size1()):
        columns = jacobian.indices[jacobian.indptr[i] : jacobian.indptr[i + 1]]
        stages = stage[columns]
        row_stage[i] = stages.min()
        if gap[i]:  # D X_k - x_{k+1}: one start of the next interval, coefficient -1
            (ahead,) = columns[stages == stages.min() + 1]
            assert start[ahead] and linear[i, ahead] == -1.0
            successor[i] = ahead
        else:
            assert stages.min() == stages.max(), "a row reaches into two intervals"
    order, nx, nu = [], [], []
    for k in range(intervals + 1):
        states = list(successor[gap & (row_stage == k - 1)])
        taken = set(states)
        controls = [j for j in np.flatnonzero(stage == k) if j not in taken]
        order += states + controls
        nx.append(len(states))
        nu.append(len(controls))
    row_order, ng = [], []
    for k in range(intervals + 1):
        path = np.flatnonzero(~gap & (row_stage == k))
        row_order += [*np.flatnonzero(gap & (row_stage == k)), *path]
        ng.append(path.size)
    order, row_order = np.array(order), np.array(row_order)
    assert np.array_equal(np.sort(order), np.arange(stage.size))
    assert np.array_equal(np.sort(row_order), np.arange(pattern.size1()))
    sign = np.where(gap[row_order], -1.0, 1.0)
    return order, row_order, sign, {"N": intervals, "nx": nx, "nu": nu, "ng": ng}


def compare(transcription, options: dict, call: dict) -> dict:
    """IPOPT (tssopt's options and derivatives) and FATROP on the same NLP and point."""
    order, row_order, sign, sizes = stage_order(transcription)
    inverse = np.empty(order.size, dtype=np.int64)
    inverse[order] = np.arange(order.size)
    w_stage = ca.MX.sym("w", order.size)
    w = w_stage[inverse.tolist()]
    f = ca.Function("f", [transcription.w], [transcription.f])(w)
    g = ca.Function("g", [transcription.w], [transcription.g])(w)[row_order.tolist()]
    g = g * ca.DM(sign)
    lower = np.asarray(call["lbg"]).ravel()[row_order] * sign
    upper = np.asarray(call["ubg"]).ravel()[row_order] * sign
    bounds = {
        "lbg": np.where(sign > 0, lower, upper),
        "ubg": np.where(sign > 0, upper, lower),
        **{key: np.asarray(call[key]).ravel()[order] for key in ("x0", "lbx", "ubx")},
    }
    iterations = int(os.environ.get("PROBE_MAX_ITER", 60))
    report = {
        "stages": sizes["N"],
        "nx": sorted(set(sizes["nx"][1:])),
        "nu": sorted(set(sizes["nu"])),
        "ng": [min(sizes["ng"][:-1]), max(sizes["ng"][:-1])],
    }
    # The reordered NLP is the same NLP: f and g at the same point, up to the order.
    x0 = np.asarray(call["x0"]).ravel()
    reordered = ca.Function("reordered", [w_stage], [f, g])(bounds["x0"])
    original = ca.Function("original", [transcription.w], [transcription.f, transcription.g])(x0)
    report["objective_at_x0"] = [float(original[0]), float(reordered[0])]
    report["largest_row_difference_at_x0"] = float(
        np.max(
            np.abs(
                np.asarray(original[1]).ravel()[row_order] * sign - np.asarray(reordered[1]).ravel()
            )
        )
    )
    print(json.dumps(report), flush=True)
    nlp = {"x": transcription.w, "f": transcription.f, "g": transcription.g}
    solver = REAL_NLPSOL("ipopt", "ipopt", nlp, {**options, "ipopt.max_iter": iterations})
    started = time.perf_counter()
    solution = solver(**call)
    report["ipopt"] = _summary(solver.stats(), solution, time.perf_counter() - started)
    print("IPOPT", json.dumps(report["ipopt"]), flush=True)
    fatrop = {"max_iter": iterations, "tol": 1e-8, "print_level": 0}
    if os.environ.get("PROBE_PRINT"):
        fatrop["print_level"] = 10
    fatrop.update(json.loads(os.environ.get("PROBE_FATROP", "{}")))
    structure = {"structure_detection": "manual", **sizes}
    extra = json.loads(os.environ.get("PROBE_NLPSOL", "{}"))
    solver = REAL_NLPSOL(
        "fatrop",
        "fatrop",
        {"x": w_stage, "f": f, "g": g},
        {**structure, "fatrop": fatrop, "print_time": False, **extra},
    )
    started = time.perf_counter()
    solution = solver(**bounds)
    stats = solver.stats()
    report["fatrop"] = _summary(stats, solution, time.perf_counter() - started)
    split = ("compute_sd_time", "eval_hess_time", "eval_jac_time", "time_total")
    report["fatrop"] |= {name: round(stats["fatrop"][name], 3) for name in split}
    print("FATROP", json.dumps(report["fatrop"]), flush=True)
    return report


def _summary(stats: dict, solution: dict, seconds: float) -> dict:
    return {
        "status": stats["return_status"],
        "iterations": stats["iter_count"],
        "objective": float(solution["f"]),
        "seconds": round(seconds, 3),
    }


def probe(bodies: int) -> None:
    """Run ``tssopt solve`` on the sweep's problem up to its first NLP, compare, stop."""
    captured = {}

    class Recording(nlp_module.Transcription):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            captured["transcription"] = self

    def nlpsol(name, plugin, nlp, options):
        def solve(**call):
            compare(captured["transcription"], options, call)
            raise SystemExit(0)

        return solve

    nlp_module.Transcription = Recording
    nlp_module.ca.nlpsol = nlpsol
    arguments = ["solve", str(PROBLEMS / "retrieve3.yaml"), "-q", "--force"]
    arguments += ["-o", os.environ.get("PROBE_OUT", "/tmp/tssopt-fatrop-probe")]
    for override in satellite_overrides(bodies):
        arguments += ["--set", override]
    main(arguments)


if __name__ == "__main__":
    probe(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
