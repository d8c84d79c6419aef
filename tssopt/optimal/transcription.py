"""The NLP of one mesh: variables, constraints, objective, bounds and exact derivatives.

Variables (per NLP point, scaled by nominal values from the initial guess): the state
in relative coordinates y, the accelerations z = q'' (collocation points only), the
profile states l_j0, l_j0', l_j0'' of every tether, per interval the jerk l_j0'''
(constant); optionally the free gains, the duration and the peak bound S.

The dynamics are imposed in implicit form ``M(q, θ) z = F(q, q', θ, u)`` at every
collocation point (the simulator's own model, no inverse of M), with continuity of
states and profile across intervals. :class:`Transcription` builds the NLP in steps
(like rockit's ``add_variables``, ``add_constraints``, ``set_initial``):
:meth:`~Transcription._add_variables`, :meth:`~Transcription._add_constraints`,
:meth:`~Transcription._add_objective`, :meth:`~Transcription._add_derivatives`, then the
scaling, bounds and initial point (:mod:`tssopt.optimal.bounds`). The point function it
scatters is :mod:`tssopt.optimal.point_nlp`'s, the scatter of derivatives
:mod:`tssopt.optimal.assembly`'s.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from tssopt.ocp_settings import OcpSettings
from tssopt.optimal.assembly import PointMap, sparse_matrix
from tssopt.optimal.bounds import nominal_values, packed, variable_bounds
from tssopt.optimal.constraints import active_limits, taut_bound
from tssopt.optimal.grid import CollocationGrid, Mesh, TimeMap
from tssopt.optimal.manoeuvre import Manoeuvre
from tssopt.optimal.multipliers import PlaceKeys
from tssopt.optimal.physics import attitude_components, relative_coordinates
from tssopt.optimal.point_nlp import nlp_point_function, scale_vector, scaled_terminal_function
from tssopt.params import TWO_PI

__all__ = ["Transcription", "VariableLayout"]


@dataclass(frozen=True)
class VariableLayout:
    """Where each block of variables sits in the NLP vector w: name -> (slice, shape)."""

    slices: dict
    size: int

    def index(self, name: str, row, column=0):
        """Position in w of entry (row, column) of block ``name`` (column-major); integers,
        or integer arrays that broadcast."""
        start, shape = self.slices[name][0].start, self.slices[name][1]
        return start + row + column * shape[0]

    def start(self, name: str) -> int:
        return self.slices[name][0].start


def _joined(blocks: list) -> np.ndarray:
    """The blocks of entries as one array (an empty one for none)."""
    return np.concatenate(blocks) if blocks else np.zeros(0)


def _variable_layout(blocks: list[tuple[str, tuple]]) -> VariableLayout:
    slices, offset = {}, 0
    for name, shape in blocks:
        count = int(np.prod(shape))
        slices[name] = (slice(offset, offset + count), shape)
        offset += count
    return VariableLayout(slices, offset)


class Transcription:
    """The NLP of one mesh, with exact derivatives assembled point by point.

    Attributes after construction: ``w`` (the MX variables), ``f`` and ``g``,
    ``grad_f``, ``jac_g`` and ``hess_lag`` (CasADi Functions of the exact derivatives,
    checked against CasADi's AD by a test), ``lbw``/``ubw``, ``lbg``/``ubg``, ``w0``
    (scaled initial point), ``term_function`` (every objective term of w, in
    ``OBJECTIVE_TERMS`` order), ``nominal`` (the scales), ``grid``, ``variables`` and
    ``groups`` (first row and count per point of each path-constraint group).
    """

    def __init__(self, manoeuvre: Manoeuvre, settings: OcpSettings, mesh: Mesh, guess: dict):
        started = time.perf_counter()
        self.manoeuvre, self.settings, self.mesh = manoeuvre, settings, mesh
        self.layout = manoeuvre.layout
        self.state_layout = manoeuvre.state_layout
        self.grid = CollocationGrid.of(mesh, settings)
        self.transform = relative_coordinates(self.state_layout, manoeuvre.mechanism_size)
        self.inverse = np.linalg.inv(self.transform)
        self.free_gains = settings.free_gains
        self._add_variables()
        self.nominal = nominal_values(self, guess)
        self.variable_keys = self._variable_keys()
        self._nlp_point = nlp_point_function(manoeuvre, settings)
        self.warnings = list(self._nlp_point["warnings"])
        self._map_points()
        self._cuts = tuple(guess.get("gain_cuts", ()))
        self.gain_box = dict(guess.get("gain_box", {}))
        self._add_constraints()
        self._add_objective(guess.get("reference_terms") or {})
        self._add_derivatives()
        self.lbw, self.ubw = variable_bounds(self, guess["profile"], guess["jerk"])
        self.w0 = packed(self, guess) / self.nominal["w"]
        self.build_time = time.perf_counter() - started

    # -- variables ---------------------------------------------------------------------
    def _add_variables(self) -> None:
        layout, settings, grid = self.layout, self.settings, self.grid
        nx, nq, nt = self.manoeuvre.n_states, self.manoeuvre.model.n_coordinates, layout.n_tethers
        N, d = grid.intervals, grid.degree
        self.variables = _variable_layout(
            [
                ("Y", (nx, grid.n_points)),
                ("Z", (nq, N * d)),
                ("P", (3 * nt, grid.n_points)),
                ("U", (nt, N)),
                ("G", (len(self.free_gains),)),
                ("T", (int(settings.free_duration),)),
                ("S", (int(bool(settings.weights.get("peak", 0.0))),)),
                # The accelerations at the window's start, where the mechanism's limits
                # are imposed too (the state is the initial one; the offsets' speed there
                # follows from the gains through the dynamics).
                ("Z0", (nq if active_limits(settings) else 0,)),
            ]
        )
        self.w = ca.MX.sym("w", self.variables.size)

    def _variable_keys(self) -> PlaceKeys:
        """Each variable's block, entry, place in the window and weight (its multipliers)."""
        grid, scale = self.grid, self.nominal["w"]
        d, widths = grid.degree, self.mesh.widths
        point_interval = np.minimum(np.arange(grid.n_points) // (d + 1), grid.intervals - 1)
        columns = {
            "Y": (grid.places, widths[point_interval]),
            "P": (grid.places, widths[point_interval]),
            "Z": (grid.places[grid.collocation_index], grid.quadrature_weights),
            "U": (0.5 * (self.mesh.breakpoints[:-1] + self.mesh.breakpoints[1:]), widths),
        }
        # An interval's start (and the window's end) shares its place with the last
        # collocation point before it.
        start = np.zeros(grid.n_points, dtype=bool)
        start[grid.start_index] = True
        start[-1] = True
        group, component, place, weight = [], [], [], []
        for name, (index, shape) in self.variables.slices.items():
            rows, count = (shape[0], shape[1]) if len(shape) == 2 else (shape[0], 1)
            column = np.repeat(np.arange(count), rows)  # column-major, as in w
            places, widths_of = columns.get(name, (np.zeros(1), np.ones(1)))
            starts = start[column] if name in ("Y", "P") else np.zeros(column.size, dtype=bool)
            group += [f"{name} at a start" if s else name for s in starts]
            component.append(np.tile(np.arange(rows), count))
            place.append(places[column])
            # A start's multiplier is a value of the costate (the initial state's, say),
            # not a density: like a continuity condition's, it has no width.
            weight.append(np.where(starts, 1.0, widths_of[column]) * scale[index])
        return PlaceKeys(
            group=np.array(group, dtype=object),
            component=np.concatenate(component),
            place=np.concatenate(place),
            weight=np.concatenate(weight),
        )

    def _map_points(self) -> None:
        """Which variables every collocation point reads, and its outputs o as MX."""
        layout, grid, index = self.layout, self.grid, self.variables.index
        nx, nq, nt = self.manoeuvre.n_states, self.manoeuvre.model.n_coordinates, layout.n_tethers
        d = grid.degree
        ng, nT = len(self.free_gains), int(self.settings.free_duration)
        self.n_collocation = grid.collocation_index.size
        start_point = bool(self.variables.slices["Z0"][1][0])
        columns = []
        for k, r in zip(grid.interval_of, grid.local_of, strict=True):
            z_rows = [index("Z", i, k * d + r - 1) for i in range(nq)]
            columns.append((k, k * (d + 1) + r, z_rows))
        if start_point:
            columns.append((0, 0, [index("Z0", i) for i in range(nq)]))
        local = np.empty((self._nlp_point["v"], len(columns)), dtype=np.int64)
        for p, (k, column, z_rows) in enumerate(columns):
            rows = [index("Y", i, column) for i in range(nx)]
            rows += z_rows
            rows += [index("P", i, column) for i in range(3 * nt)]
            rows += [index("U", j, k) for j in range(nt)]
            rows += [self.variables.start("G") + g for g in range(ng)]
            rows += [self.variables.start("T")] if nT else []
            local[:, p] = rows
        places = grid.places[grid.collocation_index]
        intervals = np.asarray(grid.interval_of)
        if start_point:
            places, intervals = np.append(places, 0.0), np.append(intervals, 0)
        s_row = ca.DM(self.time_map().point_coefficients(self.mesh, places, intervals))
        scales = ca.DM(scale_vector(self.nominal))
        self.points = PointMap(
            local=local,
            n_outputs=self._nlp_point["o"],
            arguments=[s_row, scales],
            shared=[False, True],
        )
        self.o_values = ca.vec(self.points.values(self._nlp_point["point"], self.w))

    # -- constraints -------------------------------------------------------------------
    def _add_constraints(self) -> None:
        """g = L w + B o: collocation and continuity, the peak epigraph, path constraints."""
        # Entries come in blocks of arrays, in row order: (rows, columns, values) of L and
        # B, and (group, component, place, weight) of every row (PlaceKeys).
        self._L = ([], [], [])
        self._B = ([], [], [])
        self._row = 0
        self._row_keys = ([], [], [], [])
        self._lower, self._upper = [], []
        self._add_collocation()
        self._add_continuity()
        self._lower.append(np.zeros(self._row))
        self._upper.append(np.zeros(self._row))
        self._add_peak_epigraph()
        self._add_path_constraints()
        self._add_gain_cuts()
        self.n_g = self._row
        group, component, place, weight = (_joined(keys) for keys in self._row_keys)
        self.row_keys = PlaceKeys(
            group=group.astype(object),
            component=component.astype(np.int64),
            place=place.astype(float),
            weight=weight.astype(float),
        )
        self._L = tuple(_joined(entries) for entries in self._L)
        self._B = tuple(_joined(entries) for entries in self._B)
        self.lbg, self.ubg = np.concatenate(self._lower), np.concatenate(self._upper)
        n_w, no, n_c = self.variables.size, self.points.n_outputs, self.points.n_points
        self._L_matrix = sparse_matrix(*self._L, (self.n_g, n_w))
        self._B_matrix = sparse_matrix(*self._B, (self.n_g, no * n_c))
        self.g = ca.mtimes(self._L_matrix, self.w) + ca.mtimes(self._B_matrix, self.o_values)

    def _linear(self, rows, columns, values) -> None:
        """Entries of L (arrays, or scalars for one)."""
        for entries, part in zip(self._L, (rows, columns, values), strict=True):
            entries.append(np.atleast_1d(part))

    def _point_term(self, rows, outputs, values) -> None:
        """Entries of B: row, the output's index in the mapped o, coefficient."""
        for entries, part in zip(self._B, (rows, outputs, values), strict=True):
            entries.append(np.atleast_1d(part))

    def _new_rows(self, group, component, place, weight) -> np.ndarray:
        """Append rows with these keys (arrays of one length, or a group name for all);
        returns their indices."""
        count = np.size(component)
        rows = np.arange(self._row, self._row + count)
        for keys, part in zip(
            self._row_keys,
            (np.full(count, group, dtype=object), component, place, weight),
            strict=True,
        ):
            keys.append(np.broadcast_to(np.asarray(part), (count,)))
        self._row += count
        return rows

    def _add_collocation(self) -> None:
        """Σ_m C[m, r] x_m - h · x'(point r) = 0 for the states and the free profile.

        Rows are ordered by point, then component; each row's L entries by m.
        """
        grid, settings, mesh = self.grid, self.settings, self.mesh
        C, d = grid.differentiation, grid.degree
        no, out = self.points.n_outputs, self._nlp_point["offsets"]
        nx, nt = self.manoeuvre.n_states, self.layout.n_tethers
        places, weights = grid.places, grid.quadrature
        k_all, r_all = np.asarray(grid.interval_of), np.asarray(grid.local_of)
        for block, height in (("Y", nx), ("P", 3 * nt)):
            target = "ydot" if block == "Y" else "pdot"
            scale = np.asarray(self.nominal[block.lower()])
            points = np.arange(k_all.size)
            if block == "P":  # a held or given profile is fixed by bounds
                points = points[(k_all < mesh.end) & settings.free_profile]
            k, r = k_all[points], r_all[points]
            component = np.tile(np.arange(height), points.size)
            k_row, r_row = np.repeat(k, height), np.repeat(r, height)
            rows = self._new_rows(
                f"collocation {block}",
                component,
                places[k_row * (d + 1) + r_row],
                weights[r_row - 1] * scale[component],
            )
            # L: C[m, r - 1] x_m for every m with a nonzero coefficient, in m's order.
            coefficient = C[:, r_row - 1].T  # (rows, d + 1)
            m = np.broadcast_to(np.arange(d + 1), coefficient.shape)
            used = coefficient != 0
            column = (k_row * (d + 1))[:, None] + m
            self._linear(
                np.broadcast_to(rows[:, None], used.shape)[used],
                self.variables.index(block, component[:, None], column)[used],
                coefficient[used],
            )
            self._point_term(
                rows,
                np.repeat(points, height) * no + out[target] + component,
                -mesh.widths[k_row],
            )

    def _add_continuity(self) -> None:
        """Σ_m D[m] x_m = x at the next interval's start."""
        grid, settings, mesh = self.grid, self.settings, self.mesh
        D, d = grid.continuity, grid.degree
        nx, nt = self.manoeuvre.n_states, self.layout.n_tethers
        for block, height in (("Y", nx), ("P", 3 * nt)):
            intervals = grid.intervals if block == "Y" else mesh.end if settings.free_profile else 0
            scale = np.asarray(self.nominal[block.lower()])
            k = np.repeat(np.arange(intervals), height)
            component = np.tile(np.arange(height), intervals)
            rows = self._new_rows(
                f"continuity {block}",
                component,
                grid.places[(k + 1) * (d + 1)],
                scale[component],
            )
            # L: D[m] x_m for every nonzero D[m], then -x at the next start.
            m = np.flatnonzero(D)
            columns = np.hstack((k[:, None] * (d + 1) + m, (k[:, None] + 1) * (d + 1)))
            values = np.broadcast_to(np.append(D[m], -1.0), columns.shape)
            self._linear(
                np.repeat(rows, m.size + 1),
                self.variables.index(block, component[:, None], columns).ravel(),
                values.ravel(),
            )

    def _add_peak_epigraph(self) -> None:
        """Peak objective: |angle| <= S at every collocation point (linear, epigraph form)."""
        if not self.variables.slices["S"][1][0]:
            return
        grid, nominal = self.grid, self.nominal
        d = grid.degree
        components = [
            component
            for component, name in attitude_components(self.state_layout)
            if self.settings.attitude_weights.get(name, 0.0) > 0
        ]
        components = np.asarray(components, dtype=np.int64)
        first = self._row
        # Rows by point, then component, then sign (+, -).
        points = np.arange(grid.interval_of.size)
        column = np.asarray(grid.interval_of) * (d + 1) + np.asarray(grid.local_of)
        shape = (points.size, components.size, 2)
        p_row = np.broadcast_to(points[:, None, None], shape).ravel()
        component = np.broadcast_to(components[None, :, None], shape).ravel()
        sign = np.broadcast_to(np.array([1.0, -1.0]), shape).ravel()
        rows = self._new_rows(
            np.where(sign > 0, "peak +", "peak -"),
            component,
            grid.places[column[p_row]],
            grid.quadrature_weights[p_row] * nominal["S"],
        )
        # L: ±(y_nom / S_nom) y then -S, in every row.
        factor = nominal["y"][component] / nominal["S"]
        y_index = self.variables.index("Y", component, column[p_row])
        self._linear(
            np.repeat(rows, 2),
            np.column_stack((y_index, np.full(rows.size, self.variables.start("S")))).ravel(),
            np.column_stack((sign * factor, np.full(rows.size, -1.0))).ravel(),
        )
        self._lower.append(np.full(self._row - first, -np.inf))
        self._upper.append(np.zeros(self._row - first))

    def _add_path_constraints(self) -> None:
        """The dynamics' residual, taut tethers and spin at every collocation point."""
        settings, nominal = self.settings, self.nominal
        nq, nt = self.manoeuvre.model.n_coordinates, self.layout.n_tethers
        ne = sum(self.manoeuvre.system.elements)  # taut: every element of every tether
        no, out, n_c = self.points.n_outputs, self._nlp_point["offsets"], self.points.n_points
        quantity, bound = taut_bound(settings)
        groups = [("residual", nq, 0.0, 0.0)]
        if settings.min_tension is not None or settings.min_strain is not None:
            floor = bound + settings.taut_backoff  # the solve's back-off, if any
            groups.append(("taut", ne, floor / nominal[quantity], np.inf))
        if settings.spin_margin is not None:
            groups += [("spin", nt, 0.0, np.inf), ("rate", nt, 0.0, np.inf)]
        for name, _, _, _, two_sided in active_limits(settings):
            count = {"offset_stroke": 2 * nt, "offset_speed": 2 * nt, "max_tension": ne}
            groups.append((name, count.get(name, nt), -1.0 if two_sided else -np.inf, 1.0))
        limits = {name for name, *_ in active_limits(settings)}
        scales = {"residual": nominal["residual"], "taut": np.full(ne, nominal[quantity])}
        scales.update(spin=np.full(nt, nominal["spin"]), rate=np.full(nt, nominal["rate"]))
        places = self.grid.places[self.grid.collocation_index]
        weights = self.grid.quadrature_weights
        self.groups = {}
        for name, count, low, high in groups:
            # The dynamics and the limits hold at the start point too (if there is one).
            points = n_c if name in limits or name == "residual" else self.n_collocation
            scale = scales.get(name, np.ones(count))  # a limit's row is relative to it
            self.groups[name] = (self._row, count)
            p = np.repeat(np.arange(points), count)
            component = np.tile(np.arange(count), points)
            inner = p < self.n_collocation  # else the window's start, a point of no interval
            rows = self._new_rows(
                np.where(inner, name, f"{name} at the start"),
                component,
                np.where(inner, places[np.minimum(p, places.size - 1)], 0.0),
                np.where(inner, weights[np.minimum(p, weights.size - 1)], 1.0) * scale[component],
            )
            self._point_term(rows, p * no + out[name] + component, np.ones(rows.size))
            self._lower.append(np.full(count * points, low))
            self._upper.append(np.full(count * points, high))

    def _add_gain_cuts(self) -> None:
        """Linear conditions on the free gains: Σ c_k g_k >= lower (the damping's cuts,
        :func:`~tssopt.optimal.modes.damping_cut`)."""
        if not self._cuts:
            return
        start, nominal = self.variables.start("G"), self.nominal["g"]
        for number, cut in enumerate(self._cuts):
            (row,) = self._new_rows("damping condition", [number], [0.0], [1.0])
            for k, name in enumerate(self.free_gains):
                coefficient = cut["coefficients"].get(name, 0.0)
                if coefficient:
                    self._linear(row, start + k, coefficient * nominal[k])
        self._lower.append(np.array([cut["lower"] for cut in self._cuts]))
        self._upper.append(np.full(len(self._cuts), np.inf))

    # -- objective ---------------------------------------------------------------------
    def _add_objective(self, reference: dict) -> None:
        """f = Σ weight/reference · term: integrals, end terms, time and peak."""
        settings, grid, variables = self.settings, self.grid, self.variables
        no, out, n_c = self.points.n_outputs, self._nlp_point["offsets"], self.points.n_points
        self.term_reference = {}

        def weight(name):
            value = settings.weights.get(name, 0.0)
            if not value:
                return 0.0
            base = reference.get(name)
            base = base if base is not None and base > 0 else 1.0
            self.term_reference[name] = base
            return value / base

        quadrature_weight = grid.quadrature_weights
        term_c = {}
        c = np.zeros(no * n_c)
        for name in ("attitude", "offset_motion", "effort"):
            vector = np.zeros(no * n_c)
            vector[np.arange(self.n_collocation) * no + out[name]] = quadrature_weight
            term_c[name] = vector
            c += weight(name) * vector
        self._c = c
        last = grid.n_points - 1
        nx, nt = self.manoeuvre.model.n_states, self.layout.n_tethers
        self._end_local = [variables.index("Y", i, last) for i in range(nx)]
        self._end_local += [variables.index("P", i, last) for i in range(3 * nt)]
        self._end_weights = ca.DM([weight("residual"), weight("spin")])
        self._terminal = scaled_terminal_function(self.manoeuvre, settings, self.nominal)
        end_terms, self._end_jacobian, self._end_hessian = self._terminal(
            self.w[self._end_local], self._end_weights
        )
        self._time_weight = weight("time")
        window = self._window_expression()
        o_values = self.o_values
        f = ca.dot(ca.DM(c), o_values) + ca.dot(self._end_weights, end_terms)
        self.f = f + self._time_weight * window / TWO_PI
        n_peak = variables.slices["S"][1][0]
        peak = self.w[variables.start("S")] * self.nominal["S"] if n_peak else ca.MX(0)
        self._peak_weight = weight("peak")
        self.f += self._peak_weight * peak
        self.term_function = ca.Function(
            "terms",
            [self.w],
            [
                ca.vertcat(
                    ca.dot(ca.DM(term_c["attitude"]), o_values),
                    peak,
                    end_terms[0],
                    ca.dot(ca.DM(term_c["effort"]), o_values),
                    ca.dot(ca.DM(term_c["offset_motion"]), o_values),
                    window / TWO_PI,
                    end_terms[1],
                )
            ],
        )

    def time_map(self, duration: float | None = None) -> TimeMap:
        """θ of the window's places for a manoeuvre of ``duration`` [rad] (the guess's if
        None): a free duration's manoeuvre and its settle, or the fixed horizon."""
        manoeuvre = self.manoeuvre
        if not self.settings.free_duration:
            return TimeMap(manoeuvre.theta_start, manoeuvre.horizon)
        duration = manoeuvre.duration if duration is None else duration
        if not manoeuvre.settle:
            return TimeMap(manoeuvre.theta_start, duration)
        split = float(self.mesh.breakpoints[self.mesh.end])
        return TimeMap(manoeuvre.theta_start, duration, manoeuvre.settle, split)

    def _window_expression(self):
        if self.settings.free_duration:
            return self.w[self.variables.start("T")] * self.nominal["T"]
        return ca.MX(self.manoeuvre.horizon)

    # -- exact derivatives -------------------------------------------------------------
    def _add_derivatives(self) -> None:
        """jac_g, grad_f and hess_lag from the point functions' own derivatives."""
        w, variables, nominal = self.w, self.variables, self.nominal
        n_w, n_g = variables.size, self.n_g
        parameters = ca.MX.sym("p", 0)
        jac_pattern, jac_nz, parts = self.points.jacobian(
            self._nlp_point["jacobian"], w, *self._B, self._L, n_g, n_w
        )
        self.jac_g = ca.Function(
            "jac_g",
            [w, parameters],
            [self.g, ca.MX(jac_pattern, jac_nz)],
            ["x", "p"],
            ["g", "jac_g_x"],
        )
        gradient = self.points.gradient(parts, self._c, n_w)
        end_local = self._end_local
        end_gradient = ca.mtimes(ca.transpose(self._end_jacobian), self._end_weights)
        gradient += ca.mtimes(
            sparse_matrix(
                end_local, range(len(end_local)), np.ones(len(end_local)), (n_w, len(end_local))
            ),
            end_gradient,
        )
        if self.settings.free_duration:
            start = variables.start("T")
            scale = self._time_weight * nominal["T"] / TWO_PI
            gradient += sparse_matrix([start], [0], [scale], (n_w, 1))
        if variables.slices["S"][1][0]:
            scale = self._peak_weight * nominal["S"]
            gradient += sparse_matrix([variables.start("S")], [0], [scale], (n_w, 1))
        self.grad_f = ca.Function(
            "grad_f", [w, parameters], [self.f, ca.densify(gradient)], ["x", "p"], ["f", "grad_f_x"]
        )
        sigma = ca.MX.sym("lam_f")
        lam = ca.MX.sym("lam_g", n_g)
        mu = sigma * ca.DM(self._c) + ca.mtimes(self._B_matrix.T, lam)
        hess_pattern, hess_nz, end_scatter = self.points.hessian(
            self._nlp_point["hessian"], w, mu, end_local, self._end_hessian, n_w
        )
        if end_scatter is not None:
            hess_nz += sigma * ca.mtimes(end_scatter, self._end_hessian.nz[:])
        self.hess_lag = ca.Function(
            "hess_lag",
            [w, parameters, sigma, lam],
            [ca.MX(hess_pattern, hess_nz)],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )

    # -- the variables of a solution --------------------------------------------------
    def unpack(self, w_scaled: np.ndarray) -> dict:
        """The blocks of variables (``Y``, ``Z``, ``P`` ...) of a scaled solution, unscaled."""
        w = np.asarray(w_scaled).ravel() * self.nominal["w"]
        out = {}
        for name, (index, shape) in self.variables.slices.items():
            block = w[index]
            out[name] = block.reshape(shape, order="F") if len(shape) == 2 else block
        return out
