"""Sparse LDLᵀ of a graph Laplacian plus a diagonal, L_G + μI over a subset of
the vertices: the isometric projection's phase-2 matrix (isometry.py).

S_P's edge graph couples each vertex to ~6 others, so the factor of its
Laplacian, in minimum-degree order, has a few nonzeros per row where the dense
Cholesky it replaces had n. The same algorithms as sparse_ldl.py (Davis' LDL:
elimination tree, then the up-looking numeric factor), with scalars for its
3×3 blocks: the Laplacian is the same for x, y and z, so one scalar factor
solves the three coordinates as three right-hand sides.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.linalg.sparse_ldl import element_adjacency, elimination_tree, minimum_degree_dense, tree_reach


class GraphFactor:
    """L D Lᵀ = (L_G + μI)[free, free] for the edge graph ``edges`` of n vertices."""

    def __init__(self, edges: np.ndarray, n: int, free: np.ndarray, mu: float):
        edges = np.ascontiguousarray(edges, np.int64).reshape(-1, 2)
        free = np.ascontiguousarray(free, np.int64)
        m = len(free)
        index = np.full(n, -1, np.int64)
        index[free] = np.arange(m)
        ends = index[edges]
        inner = ends[(ends >= 0).all(axis=1)]                 # the free–free edges, in free indices
        adj = element_adjacency(inner, np.zeros((0, 4), np.int64), m)
        self.order = minimum_degree_dense(adj)                # factor position → free index
        rank = np.empty(m, np.int64)
        rank[self.order] = np.arange(m)
        # where[v]: vertex v's row in the factor (−1: fixed)
        self.where = np.full(n, -1, np.int64)
        self.where[free] = rank
        Ap, Ai, Ax = _upper_csc(edges, self.where, m, float(mu))
        parent, Lp = elimination_tree(Ap, Ai, m)
        self.Lp = Lp
        self.Li = np.empty(Lp[-1], np.int64)
        self.Lx = np.empty(Lp[-1])
        self.D = np.empty(m)
        if not ldl_scalar(Ap, Ai, Ax, parent, Lp, self.Li, self.Lx, self.D):
            raise np.linalg.LinAlgError("graph Laplacian + μI is not positive definite (μ must be > 0)")

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x (m, k) with (L_G + μI)[free, free] x = b (m, k), rows in ``free``'s order."""
        y = np.ascontiguousarray(b, float)[self.order]
        ldl_solve(self.Lp, self.Li, self.Lx, self.D, y)
        out = np.empty_like(y)
        out[self.order] = y
        return out


@njit(cache=True)
def _upper_csc(edges, where, m, mu):
    """Upper CSC (Ap, Ai, Ax) of (L_G + μI) in factor order: the degree (every edge,
    fixed ends too) plus μ on the diagonal, −1 per free–free edge (a parallel edge
    sums). Rows ascending within a column, the diagonal last."""
    diag = np.full(m, mu)
    cnt = np.ones(m + 1, np.int64)
    cnt[0] = 0
    for e in range(edges.shape[0]):
        a, b = where[edges[e, 0]], where[edges[e, 1]]
        if a >= 0:
            diag[a] += 1.0
        if b >= 0:
            diag[b] += 1.0
        if a >= 0 and b >= 0 and a != b:
            cnt[max(a, b) + 1] += 1
    Ap = np.cumsum(cnt)
    Ai = np.empty(Ap[-1], np.int64)
    Ax = np.empty(Ap[-1])
    fill = Ap[:-1].copy()
    for e in range(edges.shape[0]):
        a, b = where[edges[e, 0]], where[edges[e, 1]]
        if a >= 0 and b >= 0 and a != b:
            lo, hi = min(a, b), max(a, b)
            Ai[fill[hi]] = lo
            Ax[fill[hi]] = -1.0
            fill[hi] += 1
    for k in range(m):
        Ai[fill[k]] = k
        Ax[fill[k]] = diag[k]
        # rows ascending (insertion sort: a column has a handful of entries)
        for p in range(Ap[k] + 1, Ap[k + 1]):
            i, x = Ai[p], Ax[p]
            q = p - 1
            while q >= Ap[k] and Ai[q] > i:
                Ai[q + 1], Ax[q + 1] = Ai[q], Ax[q]
                q -= 1
            Ai[q + 1], Ax[q + 1] = i, x
    return Ap, Ai, Ax


@njit(cache=True)
def ldl_scalar(Ap, Ai, Ax, parent, Lp, Li, Lx, D):
    """A = L D Lᵀ (L unit lower by columns in Lp, Li, Lx; D diagonal) for A in upper
    CSC: Davis' up-looking LDLᵀ, row k of L from a sparse triangular solve along the
    elimination tree (sparse_ldl.ldl_numeric with scalars). False at a pivot ≤ 0."""
    n = Ap.shape[0] - 1
    Y = np.zeros(n)
    pattern = np.empty(n, np.int64)
    flag = np.empty(n, np.int64)
    lnz = np.zeros(n, np.int64)
    for k in range(n):
        top = n
        flag[k] = k
        for p in range(Ap[k], Ap[k + 1]):
            i = Ai[p]
            Y[i] += Ax[p]
            top = tree_reach(i, k, parent, flag, pattern, top)
        d = Y[k]
        Y[k] = 0.0
        for t in range(top, n):
            i = pattern[t]
            yi = Y[i]
            Y[i] = 0.0
            p2 = Lp[i] + lnz[i]
            for p in range(Lp[i], p2):
                Y[Li[p]] -= Lx[p] * yi
            lki = yi / D[i]
            d -= lki * yi
            Li[p2] = k
            Lx[p2] = lki
            lnz[i] += 1
        if not d > 0.0:
            return False
        D[k] = d
    return True


@njit(cache=True)
def ldl_solve(Lp, Li, Lx, D, x):
    """x ← (L D Lᵀ)⁻¹ x in place, x (n, k): k right-hand sides."""
    n, k = x.shape
    for j in range(n):
        for p in range(Lp[j], Lp[j + 1]):
            r, l = Li[p], Lx[p]
            for c in range(k):
                x[r, c] -= l * x[j, c]
    for j in range(n):
        for c in range(k):
            x[j, c] /= D[j]
    for j in range(n - 1, -1, -1):
        for p in range(Lp[j], Lp[j + 1]):
            r, l = Li[p], Lx[p]
            for c in range(k):
                x[j, c] -= l * x[r, c]
