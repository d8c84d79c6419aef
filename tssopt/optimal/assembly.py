"""Sparse assembly of the NLP's derivatives from per-point derivatives (no physics here).

Every constraint and objective term of the transcription is the sum of a part linear in
the NLP variables w and at most one output of a point function o(v_p) of the variables
v_p of one collocation point:

    g(w) = L w + B o(w),      f(w) = cᵀ o(w) + (terms of the window's end),

with constant sparse L, B, c. The Jacobian is L + B ∂o/∂w and the Hessian of the
Lagrangian σ f + λᵀ g is Σ_p ∇²(μ_pᵀ o_p) with μ = σ c + Bᵀ λ. The functions here
scatter the point functions' own sparse Jacobians and Hessians, mapped over the points,
into the global sparsity by constant matrices: a few evaluations of the points, against
about a hundred for CasADi's automatic MX derivatives through the map.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse

__all__ = ["PointMap", "pattern", "sparse_matrix"]


def sparse_matrix(rows, cols, values, shape) -> ca.DM:
    """A constant sparse matrix (duplicates summed) as a CasADi DM.

    Assembled in scipy and handed over as its compressed columns: ``ca.DM`` of a scipy
    matrix converts entry by entry (measured: 1.0 of the 1.3 s of a Fig. 5 transcription).
    """
    matrix = scipy.sparse.coo_matrix(
        (
            np.asarray(values, dtype=float),
            (np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)),
        ),
        shape=shape,
    ).tocsc()
    matrix.sum_duplicates()
    matrix.sort_indices()
    sparsity = ca.Sparsity(
        shape[0],
        shape[1],
        matrix.indptr.astype(np.int64).tolist(),
        matrix.indices.astype(np.int64).tolist(),
    )
    return ca.DM(sparsity, matrix.data.tolist())


def pattern(nrow: int, ncol: int, rows, cols) -> tuple[ca.Sparsity, np.ndarray]:
    """Sparsity of the (row, col) entries and, for each entry, its nonzero index."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    keys = cols * nrow + rows  # column-major order
    # Sorted and deduplicated by hand: NumPy 2's np.unique hashes (measured on 4e5 random
    # keys: 0.50 s against 0.01 s for the sort).
    ordered = np.sort(keys)
    unique = ordered[np.concatenate(([True], ordered[1:] != ordered[:-1]))]
    column_starts = np.searchsorted(unique // nrow, np.arange(ncol + 1))
    sparsity = ca.Sparsity(nrow, ncol, column_starts.tolist(), (unique % nrow).tolist())
    return sparsity, np.searchsorted(unique, keys)


@dataclass(frozen=True)
class PointMap:
    """A point function mapped over the collocation points of an NLP.

    Attributes
    ----------
    local : numpy.ndarray of int, shape (n_v, n_points)
        For point p, the index in w of each of its point variables v_p.
    n_outputs : int
        Size of the point function's output o.
    arguments : list
        The mapped inputs after v (shared ones as single columns).
    shared : list of bool
        Which of ``arguments`` are the same for every point.
    """

    local: np.ndarray
    n_outputs: int
    arguments: list
    shared: list

    @property
    def n_points(self) -> int:
        return self.local.shape[1]

    def values(self, function: ca.Function, w: ca.MX, *extra) -> ca.MX:
        """``function(v_p, arguments..., extra...)`` of every point, as MX."""
        V = ca.reshape(w[self.local.ravel(order="F").tolist()], self.local.shape[0], self.n_points)
        shared = [False, *self.shared] + [False] * len(extra)
        return function.map(self.n_points, shared, [False])(V, *self.arguments, *extra)

    def jacobian(self, jacobian: ca.Function, w: ca.MX, B_rows, B_cols, B_vals, L, n_g, n_w):
        """(sparsity, nonzeros) of L + B ∂o/∂w, and what the gradient of cᵀ o needs.

        Each point output feeds at most one row of B (the transcription is built so).
        Returns the Jacobian's sparsity and nonzeros, the mapped Jacobian values and, for
        every nonzero of them, its source index, its output and its column in w.
        """
        L_rows, L_cols, L_vals = L
        n_c, no = self.n_points, self.n_outputs
        J_rows, J_cols = (np.asarray(v) for v in jacobian.sparsity_out(0).get_triplet())
        nnz_J = J_rows.size
        J_vals = self.values(jacobian, w).nz[:]
        out_row = np.full(no * n_c, -1, dtype=np.int64)
        out_coef = np.zeros(no * n_c)
        out_row[np.asarray(B_cols)] = B_rows
        out_coef[np.asarray(B_cols)] = B_vals
        source = (np.arange(n_c)[:, None] * nnz_J + np.arange(nnz_J)[None, :]).ravel()
        output = (np.arange(n_c)[:, None] * no + J_rows[None, :]).ravel()
        column = self.local[J_cols[None, :], np.arange(n_c)[:, None]].ravel()
        used = out_row[output] >= 0
        rows_all = np.concatenate((out_row[output][used], L_rows))
        cols_all = np.concatenate((column[used], L_cols))
        jac_pattern, position = pattern(n_g, n_w, rows_all, cols_all)
        n_points = int(used.sum())
        scatter = sparse_matrix(
            position[:n_points],
            source[used],
            out_coef[output][used],
            (jac_pattern.nnz(), nnz_J * n_c),
        )
        constant = np.zeros(jac_pattern.nnz())
        np.add.at(constant, position[n_points:], L_vals)
        jac_nz = ca.mtimes(scatter, J_vals) + ca.DM(constant)
        return jac_pattern, jac_nz, (J_vals, source, output, column, nnz_J)

    def gradient(self, parts, c: np.ndarray, n_w: int) -> ca.MX:
        """∇(cᵀ o) from the mapped Jacobian ``parts`` of :meth:`jacobian`."""
        J_vals, source, output, column, nnz_J = parts
        coefficient = c[output]
        nonzero = coefficient != 0
        scatter = sparse_matrix(
            column[nonzero], source[nonzero], coefficient[nonzero], (n_w, nnz_J * self.n_points)
        )
        return ca.mtimes(scatter, J_vals)

    def hessian(self, hessian: ca.Function, w: ca.MX, mu: ca.MX, end_local, end_hessian, n_w):
        """(sparsity, nonzeros of the points' part, scatter of the end term's nonzeros).

        ``mu`` (n_outputs × n_points) weighs the outputs of each point; ``end_hessian``
        is the (upper) Hessian of the terms at the window's end over ``end_local``.
        """
        n_c = self.n_points
        H_rows, H_cols = (np.asarray(v) for v in hessian.sparsity_out(0).get_triplet())
        nnz_H = H_rows.size
        H_vals = self.values(hessian, w, ca.reshape(mu, self.n_outputs, n_c)).nz[:]
        a = self.local[H_rows[None, :], np.arange(n_c)[:, None]].ravel()
        b = self.local[H_cols[None, :], np.arange(n_c)[:, None]].ravel()
        h_source = (np.arange(n_c)[:, None] * nnz_H + np.arange(nnz_H)[None, :]).ravel()
        e_rows, e_cols = end_hessian.sparsity().get_triplet()
        e_a = np.asarray(end_local)[np.asarray(e_rows, dtype=np.int64)]
        e_b = np.asarray(end_local)[np.asarray(e_cols, dtype=np.int64)]
        rows_all = np.concatenate((np.minimum(a, b), np.minimum(e_a, e_b)))
        cols_all = np.concatenate((np.maximum(a, b), np.maximum(e_a, e_b)))
        hess_pattern, position = pattern(n_w, n_w, rows_all, cols_all)
        n_points = a.size
        hess_nz = ca.mtimes(
            sparse_matrix(
                position[:n_points],
                h_source,
                np.ones(n_points),
                (hess_pattern.nnz(), nnz_H * n_c),
            ),
            H_vals,
        )
        end_scatter = None
        if len(e_rows):
            end_scatter = sparse_matrix(
                position[n_points:],
                range(len(e_rows)),
                np.ones(len(e_rows)),
                (hess_pattern.nnz(), len(e_rows)),
            )
        return hess_pattern, hess_nz, end_scatter
