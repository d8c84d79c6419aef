"""One NLP over every scenario of a robust design: one profile and gain set, K motions.

Each scenario k (the nominal first) has its own :class:`~tssopt.optimal.transcription.
Transcription` on the same mesh, with its variables w_k. They share the profile, the jerk,
the free gains and the duration (blocks ``P``, ``U``, ``G``, ``T``) and each keeps its own
states and accelerations (``Y``, ``Z``, ``Z0``). The combined variables are

    w = [Y_1 Z_1, Y_2 Z_2, ..., Y_K Z_K, P U G T S, Z0_1, ..., Z0_K],

an order in which every w_k = E_k w keeps its own order (so each scenario's upper
triangular Hessian stays upper triangular in w). The constraints are every scenario's,
those on the shared variables alone (the profile's collocation and continuity, the gains'
damping conditions) once; the objective is the mean of the scenarios it counts, or their
worst case in epigraph form (an extra variable t ≥ f_k); a margin's corner scenario
(:mod:`tssopt.optimal.scenarios`) only constrains. The derivatives are the scenarios' own exact
ones, mapped by the constant selections E_k.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from tssopt.optimal.assembly import sparse_matrix
from tssopt.optimal.transcription import Transcription

__all__ = ["SHARED_BLOCKS", "SHARED_ROW_GROUPS", "ScenarioNLP"]

SHARED_BLOCKS = ("P", "U", "G", "T", "S")
"""The variable blocks every scenario shares: the profile, its jerk, gains, duration."""
SHARED_ROW_GROUPS = ("collocation P", "continuity P", "damping condition")
"""Constraint groups on the shared variables alone: imposed once, by the nominal."""


class ScenarioNLP:
    """The NLP of K transcriptions that share the reel's profile and the gains.

    Attributes: ``w``, ``f``, ``g``, ``grad_f``, ``jac_g``, ``hess_lag`` as for
    :class:`Transcription`, ``lbw``/``ubw``, ``lbg``/``ubg``, ``w0``; ``parts`` the
    scenarios' transcriptions (the nominal first), ``indices[k]`` the positions of w_k in
    w, ``rows[k]`` which of scenario k's constraints are in g (all of the nominal's).
    """

    def __init__(
        self, parts: list[Transcription], objective: str = "mean", counted: list | None = None
    ):
        started = time.perf_counter()
        self.parts, self.objective = parts, objective
        # Which scenarios the objective counts: the margins' corners (issue 33) only
        # constrain, the stated scenarios and the nominal are the objective's.
        self.counted = np.ones(len(parts), dtype=bool) if counted is None else np.array(counted)
        self.counted[0] = True
        first = parts[0]
        self.settings, self.mesh, self.manoeuvre = first.settings, first.mesh, first.manoeuvre
        self._check_layouts()
        self.indices = self._indices()
        worst = objective == "worst" and int(self.counted.sum()) > 1
        self.n_w = self._size + int(worst)
        self.w = ca.MX.sym("w", self.n_w)
        self.rows = [np.arange(first.n_g)] + [
            np.flatnonzero(~np.isin(part.row_keys.group, SHARED_ROW_GROUPS)) for part in parts[1:]
        ]
        self._build(worst)
        self._bounds(worst)
        self.build_time = sum(part.build_time for part in parts) + time.perf_counter() - started

    # -- the layout ----------------------------------------------------------------------
    def _check_layouts(self) -> None:
        first = self.parts[0]
        for part in self.parts[1:]:
            if part.variables.slices != first.variables.slices:
                raise ValueError("scenarios must share the NLP's layout (model structure, mesh)")
            for name in SHARED_BLOCKS:
                block = first.variables.slices[name][0]
                if not np.array_equal(part.nominal["w"][block], first.nominal["w"][block]):
                    raise ValueError(f"scenarios scale the shared block {name} differently")

    def _indices(self) -> list[np.ndarray]:
        """Where each scenario's w_k sits in w (see the module docstring)."""
        slices = self.parts[0].variables.slices
        head = np.arange(slices["Y"][0].start, slices["Z"][0].stop)  # Y and Z
        shared = np.arange(slices["P"][0].start, slices["S"][0].stop)  # P U G T S
        tail = np.arange(slices["Z0"][0].start, slices["Z0"][0].stop)
        K = len(self.parts)
        self._size = K * head.size + shared.size + K * tail.size
        indices = []
        for k in range(K):
            local = np.empty(self.parts[0].variables.size, dtype=np.int64)
            local[head] = k * head.size + np.arange(head.size)
            local[shared] = K * head.size + np.arange(shared.size)
            local[tail] = K * head.size + shared.size + k * tail.size + np.arange(tail.size)
            indices.append(local)
        return indices

    def _selection(self, k: int) -> ca.DM:
        """E_k: w_k = E_k w."""
        index = self.indices[k]
        shape = (index.size, self.n_w)
        return sparse_matrix(np.arange(index.size), index, np.ones(index.size), shape)

    # -- functions -----------------------------------------------------------------------
    def _build(self, worst: bool) -> None:
        """f, g and their exact derivatives from every scenario's (module docstring)."""
        counted = np.flatnonzero(self.counted)
        weights = np.where(self.counted, 1.0 / counted.size, 0.0)  # the mean's
        epigraph = {k: number for number, k in enumerate(counted)} if worst else {}
        p = ca.MX.sym("p", 0)
        sigma = ca.MX.sym("lam_f")
        n_rows = int(sum(rows.size for rows in self.rows))
        lam = ca.MX.sym("lam_g", n_rows + len(epigraph))
        t = self.w[self.n_w - 1] if worst else None
        objectives, constraints, jacobians, gradients, hessian = [], [], [], [], 0
        first_row = 0
        for k, part in enumerate(self.parts):
            E = self._selection(k)
            w_k = ca.mtimes(E, self.w)
            rows = self.rows[k].tolist()
            objectives.append(ca.Function("f", [part.w], [part.f])(w_k))
            constraints.append(ca.Function("g", [part.w], [part.g])(w_k)[rows])
            jacobians.append(ca.mtimes(part.jac_g(w_k, p)[1][rows, :], E))
            gradients.append(ca.mtimes(ca.transpose(E), part.grad_f(w_k, p)[1]))
            count = len(rows)
            scatter = sparse_matrix(rows, np.arange(count), np.ones(count), (part.n_g, count))
            own = ca.mtimes(scatter, lam[first_row : first_row + count])
            first_row += count
            # The mean's σ w_k on each f_k, or the epigraph row f_k - t <= 0's multiplier.
            if worst:
                on_f = lam[n_rows + epigraph[k]] if k in epigraph else ca.MX(0)
            else:
                on_f = sigma * weights[k]
            h_k = part.hess_lag(w_k, p, on_f, own)
            hessian = hessian + ca.mtimes(ca.mtimes(ca.transpose(E), h_k), E)
        if worst:
            unit = sparse_matrix([0], [self.n_w - 1], [1.0], (1, self.n_w))
            self.f = t
            self.g = ca.vertcat(*constraints, *[objectives[k] - t for k in epigraph])
            jacobians += [ca.transpose(gradients[k]) - unit for k in epigraph]
            gradient = sparse_matrix([self.n_w - 1], [0], [1.0], (self.n_w, 1))
        else:
            self.f = sum(weights[k] * objectives[k] for k in counted)
            self.g = ca.vertcat(*constraints)
            gradient = sum(weights[k] * gradients[k] for k in counted)
        self.n_g = self.g.numel()
        self.jac_g = ca.Function(
            "jac_g", [self.w, p], [self.g, ca.vertcat(*jacobians)], ["x", "p"], ["g", "jac_g_x"]
        )
        self.grad_f = ca.Function(
            "grad_f", [self.w, p], [self.f, ca.densify(gradient)], ["x", "p"], ["f", "grad_f_x"]
        )
        self.hess_lag = ca.Function(
            "hess_lag",
            [self.w, p, sigma, lam],
            [ca.triu(hessian)],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )

    def _bounds(self, worst: bool) -> None:
        lbw, ubw, w0 = (np.zeros(self.n_w) for _ in range(3))
        for k in reversed(range(len(self.parts))):  # the nominal's shared entries last
            part, index = self.parts[k], self.indices[k]
            lbw[index], ubw[index], w0[index] = part.lbw, part.ubw, part.w0
        lbg = [part.lbg[rows] for part, rows in zip(self.parts, self.rows, strict=True)]
        ubg = [part.ubg[rows] for part, rows in zip(self.parts, self.rows, strict=True)]
        if worst:
            counted = [part for part, on in zip(self.parts, self.counted, strict=True) if on]
            lbw[-1], ubw[-1] = -np.inf, np.inf
            w0[-1] = max(float(ca.Function("f", [p.w], [p.f])(p.w0)) for p in counted)
            lbg.append(np.full(len(counted), -np.inf))
            ubg.append(np.zeros(len(counted)))
        self.lbw, self.ubw, self.w0 = lbw, ubw, w0
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)

    # -- a solution, per scenario ----------------------------------------------------------
    def scenario_solution(self, solution: dict, k: int) -> dict:
        """Scenario k's share of IPOPT's solution: its x, the mean objective, its
        constraints' multipliers (the shared ones the nominal's) and its bounds'."""
        x = np.asarray(solution["x"]).ravel()
        lam_g = np.asarray(solution["lam_g"]).ravel()
        lam_x = np.asarray(solution["lam_x"]).ravel()
        part = self.parts[k]
        offsets = np.cumsum([0] + [rows.size for rows in self.rows])
        own = np.zeros(part.n_g)
        nominal = lam_g[: self.rows[0].size]
        own[:] = nominal if k == 0 else 0.0
        if k > 0:
            shared = np.isin(part.row_keys.group, SHARED_ROW_GROUPS)
            own[shared] = nominal[shared]
            own[self.rows[k]] = lam_g[offsets[k] : offsets[k + 1]]
        return {
            "x": x[self.indices[k]],
            "f": solution["f"],
            "lam_g": own,
            "lam_x": lam_x[self.indices[k]],
        }

    def starting_multipliers(self, per_scenario: list[tuple]) -> tuple[np.ndarray, np.ndarray]:
        """(lam_g0, lam_x0) of w from each scenario's (lam_g, lam_x) on its own NLP."""
        lam_g = [np.asarray(g)[rows] for (g, _), rows in zip(per_scenario, self.rows, strict=True)]
        extra = self.n_g - sum(rows.size for rows in self.rows)
        if extra:  # the epigraph rows of the worst case
            lam_g.append(np.zeros(extra))
        lam_x = np.zeros(self.n_w)
        for k in reversed(range(len(self.parts))):
            lam_x[self.indices[k]] = np.asarray(per_scenario[k][1]).ravel()
        return np.concatenate(lam_g), lam_x
