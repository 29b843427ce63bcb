"""Sparse LDLᵀ for the Newton systems of S_P, with a minimum-degree ordering.

A banded Cholesky pays for every entry inside its band; on a cut or
crumpled S_P the band is wide (116–128 on the torn sheets) while each vertex
couples to ~10 others. Here the vertices are ordered by minimum degree
(on the vertex graph, each vertex one 3×3 block), the factor's pattern and
elimination tree are computed once per topology, and every Newton iteration
runs the numeric up-looking LDLᵀ of T. A. Davis' LDL (ACM TOMS 31, 2005) over
the nonzeros only: row k of L from a sparse triangular solve along the
elimination tree, d_k from what is left of the diagonal.

The matrix is the Hessian on assembly.coo_pattern's pattern, a diagonal,
per-vertex 3×3 blocks, and fixed DOFs as identity rows; the methods are
factor, apply, apply_low_rank, solve. The Hessian's values come in the
factor's own block layout (assemble writes them there through
``element_blocks``; ``values_from_coo`` converts COO values). A block pivot
D_k that is not positive definite means the matrix is not, which is what the
exact-Hessian fallback needs to know (newton_loop.py).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.linalg.factor_order import gather, rank_one_rows, scatter_back


@njit(cache=True)
def minimum_degree(indptr, indices, n):
    """Vertex order by minimum degree on the graph (CSR, symmetric, self loops ignored):
    repeatedly the vertex of fewest uneliminated neighbours (the lowest index among
    equals), its neighbours then joined into a clique (the factor's fill). Dense
    adjacency: S_P has a few hundred vertices, the dense baseline ~900."""
    adj = np.zeros((n, n), np.bool_)
    for v in range(n):
        for p in range(indptr[v], indptr[v + 1]):
            u = indices[p]
            adj[v, u] = True
            adj[u, v] = True
    return minimum_degree_dense(adj)


@njit(cache=True)
def element_adjacency(F, hinges, n):
    """The vertex graph of the Newton matrix as a dense (n, n) bool matrix: the vertex
    pairs of every triangle and hinge (hinges couple opposite vertices too) and every
    vertex with itself — the 3×3 blocks assembly.coo_pattern lists, one entry each."""
    adj = np.zeros((n, n), np.bool_)
    for v in range(n):
        adj[v, v] = True
    for E in (F, hinges):
        m = E.shape[1]
        for t in range(E.shape[0]):
            for a in range(m):
                for b in range(m):
                    adj[E[t, a], E[t, b]] = True
    return adj


@njit(cache=True)
def minimum_degree_dense(adj):
    """minimum_degree on a dense symmetric adjacency (self loops ignored; adj is used up)."""
    n = adj.shape[0]
    for v in range(n):
        adj[v, v] = False
    deg = np.zeros(n, np.int64)
    for v in range(n):
        deg[v] = adj[v].sum()
    done = np.zeros(n, np.bool_)
    order = np.empty(n, np.int64)
    nb = np.empty(n, np.int64)
    for k in range(n):
        best, v = n + 1, -1
        for u in range(n):
            if not done[u] and deg[u] < best:
                best, v = deg[u], u
        order[k] = v
        done[v] = True
        m = 0
        for u in range(n):
            if adj[v, u] and not done[u]:
                nb[m] = u
                m += 1
        for a in range(m):
            ua = nb[a]
            adj[ua, v] = False
            for b in range(a + 1, m):
                ub = nb[b]
                adj[ua, ub] = True
                adj[ub, ua] = True
        for a in range(m):
            ua = nb[a]
            c = 0
            for u in range(n):
                if adj[ua, u] and not done[u]:
                    c += 1
            deg[ua] = c
    return order


@njit(cache=True)
def _number_blocks(pos):
    """The upper block CSC (Bp, Bi) of the blocks marked pos[a, b] >= 0 (a ≤ b), which
    are numbered in place: pos[a, b] becomes the block's index (column b, rows ascending)."""
    nv = pos.shape[0]
    Bp = np.zeros(nv + 1, np.int64)
    m = 0
    for b in range(nv):
        for a in range(b + 1):
            if pos[a, b] >= 0:
                pos[a, b] = m
                m += 1
        Bp[b + 1] = m
    Bi = np.empty(m, np.int64)
    for b in range(nv):
        for a in range(b + 1):
            if pos[a, b] >= 0:
                Bi[pos[a, b]] = a
    return Bp, Bi


@njit(cache=True)
def block_pattern(rows, cols, rank, nv):
    """The upper block CSC pattern (Bp, Bi) of the permuted matrix (vertex blocks of 3×3;
    every diagonal block present), and where each COO value goes: where[k] is its flat
    index into the blocks (9 per block, row-major), −1 for the lower copies of the
    off-diagonal blocks (the matrix is symmetric: the upper one is read)."""
    pos = np.full((nv, nv), -1, np.int64)
    for v in range(nv):
        pos[v, v] = 0
    for k in range(rows.shape[0]):
        a, b = rank[rows[k] // 3], rank[cols[k] // 3]
        if a < b:
            pos[a, b] = 0
    Bp, Bi = _number_blocks(pos)
    where = np.empty(rows.shape[0], np.int64)
    for k in range(rows.shape[0]):
        r, c = rows[k], cols[k]
        a, b = rank[r // 3], rank[c // 3]
        where[k] = -1 if a > b else 9 * pos[a, b] + 3 * (r % 3) + c % 3
    diag = np.empty(nv, np.int64)
    for v in range(nv):
        diag[v] = pos[v, v]
    return Bp, Bi, where, diag


@njit(cache=True)
def block_pattern_dense(adj, rank):
    """block_pattern's (Bp, Bi, diag) from element_adjacency: the same pattern, without
    the COO list (where is only for values_from_coo)."""
    nv = rank.shape[0]
    pos = np.full((nv, nv), -1, np.int64)
    for v in range(nv):
        pos[v, v] = 0
    for u in range(nv):
        for v in range(nv):
            if adj[u, v]:
                a, b = rank[u], rank[v]
                if a <= b:
                    pos[a, b] = 0
    Bp, Bi = _number_blocks(pos)
    diag = np.empty(nv, np.int64)
    for v in range(nv):
        diag[v] = pos[v, v]
    return Bp, Bi, diag


@njit(cache=True)
def elimination_tree(Ap, Ai, n):
    """(parent, Lp) of LDLᵀ for the upper CSC pattern (Ap, Ai): the elimination tree and
    the column pointers of L (Davis' ldl_symbolic)."""
    parent = np.full(n, -1, np.int64)
    flag = np.empty(n, np.int64)
    lnz = np.zeros(n, np.int64)
    for k in range(n):
        flag[k] = k
        for p in range(Ap[k], Ap[k + 1]):
            i = Ai[p]
            while i < k and flag[i] != k:
                if parent[i] == -1:
                    parent[i] = k
                lnz[i] += 1
                flag[i] = k
                i = parent[i]
    Lp = np.zeros(n + 1, np.int64)
    for k in range(n):
        Lp[k + 1] = Lp[k] + lnz[k]
    return parent, Lp


@njit(cache=True, inline="always")
def tree_reach(i, k, parent, flag, pattern, top):
    """Row k's nonzero pattern in L (Davis' LDL): the path from i up the elimination
    tree to a node already flagged for k, pushed onto pattern[top:] in topological
    order (pattern[:length] is the scratch stack). Returns the new top."""
    length = 0
    while flag[i] != k:
        pattern[length] = i
        length += 1
        flag[i] = k
        i = parent[i]
    while length > 0:
        top -= 1
        length -= 1
        pattern[top] = pattern[length]
    return top


@njit(cache=True, fastmath={"nnan", "ninf", "nsz", "contract"}, error_model="numpy")
def _inverse_spd3(S, out):
    """out = S⁻¹ for a symmetric 3×3 S (its lower part read) by Cholesky; False when S
    is not positive definite."""
    a = S[0, 0]
    if not a > 0.0:
        return False
    l00 = np.sqrt(a)
    l10 = S[1, 0] / l00
    l20 = S[2, 0] / l00
    a = S[1, 1] - l10 * l10
    if not a > 0.0:
        return False
    l11 = np.sqrt(a)
    l21 = (S[2, 1] - l20 * l10) / l11
    a = S[2, 2] - l20 * l20 - l21 * l21
    if not a > 0.0:
        return False
    l22 = np.sqrt(a)
    # M = L⁻¹ (lower), S⁻¹ = Mᵀ M
    m00 = 1.0 / l00
    m11 = 1.0 / l11
    m22 = 1.0 / l22
    m10 = -l10 * m00 * m11
    m21 = -l21 * m11 * m22
    m20 = -(l20 * m00 + l21 * m10) * m22
    out[0, 0] = m00 * m00 + m10 * m10 + m20 * m20
    out[1, 1] = m11 * m11 + m21 * m21
    out[2, 2] = m22 * m22
    out[0, 1] = out[1, 0] = m10 * m11 + m20 * m21
    out[0, 2] = out[2, 0] = m20 * m22
    out[1, 2] = out[2, 1] = m21 * m22
    return True


@njit(cache=True, fastmath={"nnan", "ninf", "nsz", "contract"}, error_model="numpy")
def ldl_numeric(Bp, Bi, Ax, parent, Lp, Li, Lx, Dinv):
    """A = L D Lᵀ by 3×3 blocks (L unit lower, by block columns in Lp, Li, Lx (m, 3, 3);
    D block diagonal, kept as its inverse Dinv (nv, 3, 3)) for A in upper block CSC
    (Bp, Bi, Ax (m, 3, 3)): Davis' up-looking LDLᵀ with blocks for scalars. Block row k
    of L: Y = A[:k, k] is solved against L along the reach of column k in the
    elimination tree, Y_i = D_i L_kiᵀ, so L_ki = Y_iᵀ D_i⁻¹ and D_k = A_kk − Σ L_ki Y_i.
    Returns False at the first D_k that is not positive definite (then A is not). A must
    be finite."""
    nv = Bp.shape[0] - 1
    Y = np.zeros((nv, 3, 3))
    pattern = np.empty(nv, np.int64)
    flag = np.empty(nv, np.int64)
    lnz = np.zeros(nv, np.int64)
    Dk = np.empty((3, 3))
    for k in range(nv):
        top = nv
        flag[k] = k
        for p in range(Bp[k], Bp[k + 1]):
            i = Bi[p]
            Y[i] += Ax[p]
            top = tree_reach(i, k, parent, flag, pattern, top)
        Dk[:] = Y[k]
        Y[k] = 0.0
        for t in range(top, nv):
            i = pattern[t]
            Yb = Y[i]                      # Y_i in scalars (no aliasing with the Y_r below)
            y00, y01, y02 = Yb[0, 0], Yb[0, 1], Yb[0, 2]
            y10, y11, y12 = Yb[1, 0], Yb[1, 1], Yb[1, 2]
            y20, y21, y22 = Yb[2, 0], Yb[2, 1], Yb[2, 2]
            Yb[:] = 0.0
            p2 = Lp[i] + lnz[i]
            for p in range(Lp[i], p2):     # Y_r −= L_ri Y_i
                Yr, L = Y[Li[p]], Lx[p]
                for a in range(3):
                    l0, l1, l2 = L[a, 0], L[a, 1], L[a, 2]
                    Yr[a, 0] -= l0 * y00 + l1 * y10 + l2 * y20
                    Yr[a, 1] -= l0 * y01 + l1 * y11 + l2 * y21
                    Yr[a, 2] -= l0 * y02 + l1 * y12 + l2 * y22
            L, Di = Lx[p2], Dinv[i]        # L_ki = Y_iᵀ D_i⁻¹
            for b in range(3):
                d0, d1, d2 = Di[0, b], Di[1, b], Di[2, b]
                L[0, b] = y00 * d0 + y10 * d1 + y20 * d2
                L[1, b] = y01 * d0 + y11 * d1 + y21 * d2
                L[2, b] = y02 * d0 + y12 * d1 + y22 * d2
            for a in range(3):             # D_k −= L_ki Y_i
                l0, l1, l2 = L[a, 0], L[a, 1], L[a, 2]
                Dk[a, 0] -= l0 * y00 + l1 * y10 + l2 * y20
                Dk[a, 1] -= l0 * y01 + l1 * y11 + l2 * y21
                Dk[a, 2] -= l0 * y02 + l1 * y12 + l2 * y22
            Li[p2] = k
            lnz[i] += 1
        if not _inverse_spd3(Dk, Dinv[k]):
            return False
    return True


@njit(cache=True, fastmath={"nnan", "ninf", "nsz", "contract"}, error_model="numpy")
def ldl_apply(Lp, Li, Lx, Dinv, b):
    """x with L D Lᵀ x = b (ldl_numeric's factor), b (3 nv,) in the factor's order."""
    nv = Dinv.shape[0]
    x = b.reshape(nv, 3).copy()
    for j in range(nv):                      # L y = b
        x0, x1, x2 = x[j, 0], x[j, 1], x[j, 2]
        for p in range(Lp[j], Lp[j + 1]):
            L, xr = Lx[p], x[Li[p]]
            for a in range(3):
                xr[a] -= L[a, 0] * x0 + L[a, 1] * x1 + L[a, 2] * x2
    for j in range(nv):                      # z = D⁻¹ y
        D = Dinv[j]
        x0, x1, x2 = x[j, 0], x[j, 1], x[j, 2]
        for a in range(3):
            x[j, a] = D[a, 0] * x0 + D[a, 1] * x1 + D[a, 2] * x2
    for j in range(nv - 1, -1, -1):          # Lᵀ x = z
        s0, s1, s2 = x[j, 0], x[j, 1], x[j, 2]
        for p in range(Lp[j], Lp[j + 1]):
            L, xr = Lx[p], x[Li[p]]
            s0 -= L[0, 0] * xr[0] + L[1, 0] * xr[1] + L[2, 0] * xr[2]
            s1 -= L[0, 1] * xr[0] + L[1, 1] * xr[1] + L[2, 1] * xr[2]
            s2 -= L[0, 2] * xr[0] + L[1, 2] * xr[1] + L[2, 2] * xr[2]
        x[j, 0], x[j, 1], x[j, 2] = s0, s1, s2
    return x.reshape(-1)


@njit(cache=True)
def _scatter(vals, src, dst, out):
    """COO values into the flat block matrix out: vals[src[k]] added at dst[k] (the upper
    copies only, so no branch per value)."""
    out[:] = 0.0
    for k in range(src.shape[0]):
        out[dst[k]] += vals[src[k]]


@njit(cache=True)
def element_blocks(F, hinges, rank, Bp, Bi):
    """assemble's blk: the flat offset in the block matrix of each element block — (a, b)
    of every triangle (9), then of every hinge (16), −1 where rank[a] > rank[b] (the
    lower copy) — then of each vertex's diagonal block."""
    nv = rank.shape[0]
    blk = np.empty(9 * F.shape[0] + 16 * hinges.shape[0] + nv, np.int64)
    k = 0
    for E in (F, hinges):
        m = E.shape[1]
        for t in range(E.shape[0]):
            for a in range(m):
                for b in range(m):
                    blk[k] = _offset(rank[E[t, a]], rank[E[t, b]], Bp, Bi)
                    k += 1
    for v in range(nv):
        blk[k] = _offset(rank[v], rank[v], Bp, Bi)
        k += 1
    return blk


@njit(cache=True)
def _offset(i, j, Bp, Bi):
    """Flat offset of block (i, j) of the upper block CSC, −1 if i > j; raises if absent."""
    if i > j:
        return -1
    for p in range(Bp[j], Bp[j + 1]):
        if Bi[p] == i:
            return 9 * p
    raise ValueError("element block outside the matrix pattern")


@njit(cache=True)
def load_factor_values(vals, diag_add, diag, blocks, with_blocks, fixed, rank, Bp, Bi, Ax, fixed_q):
    """SparseSystem.factor's matrix into Ax (upper block CSC in factor order, (m, 3, 3)) in
    one call: the assembled values (vals, flat, in Ax's layout), the diagonal, the vertex
    blocks, the fixed DOFs as the identity's rows and columns (fixed_q: them in factor
    order, filled). Returns whether Ax is finite."""
    flat = Ax.reshape(-1)
    flat[:] = vals
    nv = rank.shape[0]
    for v in range(nv):
        B = Ax[diag[rank[v]]]
        for c in range(3):
            B[c, c] += diag_add[3 * v + c]
        if with_blocks:
            B += blocks[v]
    fixed_v = np.zeros(nv, np.bool_)        # factor blocks with a fixed DOF
    for k in range(fixed.shape[0]):
        if fixed[k]:
            fixed_q[3 * rank[k // 3] + k % 3] = True
            fixed_v[rank[k // 3]] = True
    for j in range(nv):
        for p in range(Bp[j], Bp[j + 1]):
            i = Bi[p]
            if not (fixed_v[i] or fixed_v[j]):
                continue
            for a in range(3):
                for b in range(3):
                    if fixed_q[3 * i + a] or fixed_q[3 * j + b]:
                        Ax[p, a, b] = 1.0 if (i == j and a == b) else 0.0
    for k in range(flat.shape[0]):
        if not np.isfinite(flat[k]):
            return False
    return True


@njit(cache=True)
def factor_apply(Lp, Li, Lx, Dinv, rhs, perm, fixed_q):
    """SparseSystem.apply: rhs into factor order (0 on the fixed DOFs), the solves, back.
    (x, True), or (rhs, False) when rhs is not finite."""
    b, finite = gather(rhs, perm, fixed_q)
    if not finite:
        return rhs, False
    return scatter_back(ldl_apply(Lp, Li, Lx, Dinv, b), perm), True


@njit(cache=True)
def woodbury_terms(Lp, Li, Lx, Dinv, Uq):
    """Z = A⁻¹Uqᵀ (as rows) and C = I + Uq Z for Woodbury, A = L D Lᵀ (k = rows of Uq)."""
    k = Uq.shape[0]
    Z = np.empty_like(Uq)
    for j in range(k):
        Z[j] = ldl_apply(Lp, Li, Lx, Dinv, Uq[j])
    return Z, np.eye(k) + Uq @ Z.T


@njit(cache=True)
def woodbury_apply(Lp, Li, Lx, Dinv, b, Uq, Z, C):
    """(A + Uqᵀ Uq)⁻¹ b = y − Zᵀ C⁻¹ Uq y with y = A⁻¹b (woodbury_terms' Z and C)."""
    y = ldl_apply(Lp, Li, Lx, Dinv, b)
    s = np.linalg.solve(C, Uq @ y)
    return y - Z.T @ s


class SparseSystem:
    """rows, cols: COO pattern over 3n DOFs (vertex-major) made of full 3×3 vertex blocks, as
    assembly.coo_pattern writes it. Symmetric values assumed (the upper part is read).

    The matrix values ``factor`` takes are in the factor's own layout (``values_size``
    doubles: 3×3 blocks of the upper block CSC), as assembly.assemble writes them with
    ``element_blocks``; ``values_from_coo`` converts COO values."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, n_vertices: int):
        # The vertex graph: one DOF pair per 3×3 block (hinges couple opposite vertices too).
        first = (rows % 3 == 0) & (cols % 3 == 0)
        vr, vc = rows[first] // 3, cols[first] // 3
        key = np.unique(np.concatenate([vr * n_vertices + vc, vc * n_vertices + vr]))
        indptr = np.zeros(n_vertices + 1, np.int64)
        np.cumsum(np.bincount(key // n_vertices, minlength=n_vertices), out=indptr[1:])
        self._order(minimum_degree(indptr, (key % n_vertices).astype(np.int64), n_vertices))
        self.Bp, self.Bi, where, self.diag = block_pattern(rows.astype(np.int64), cols.astype(np.int64),
                                                           self.rank, n_vertices)
        self.src = np.flatnonzero(where >= 0)       # the COO values read (upper copies) and where they go
        self.dst = where[self.src]
        self._symbolic()

    @classmethod
    def of_elements(cls, F: np.ndarray, hinges: np.ndarray, n_vertices: int) -> "SparseSystem":
        """The system of assemble's Hessian on a mesh (triangles F, hinges), straight from
        its elements: the same ordering and pattern as from coo_pattern's COO list
        (tested), a tenth of the set-up time (S_P is rebuilt on a third of the frames of a
        crumpling session). values_from_coo needs the COO constructor."""
        out = object.__new__(cls)
        adj = element_adjacency(np.ascontiguousarray(F, np.int64),
                                np.ascontiguousarray(hinges, np.int64).reshape(-1, 4), n_vertices)
        out._order(minimum_degree_dense(adj.copy()))
        out.Bp, out.Bi, out.diag = block_pattern_dense(adj, out.rank)
        out.src = out.dst = None
        out._symbolic()
        return out

    def _order(self, order: np.ndarray) -> None:
        """Vertex order of the factor (order[k]: the vertex eliminated k-th)."""
        n_vertices = len(order)
        self.rank = np.empty(n_vertices, np.int64)                    # vertex -> factor block
        self.rank[order] = np.arange(n_vertices)
        self.dof_perm = (3 * self.rank[:, None] + np.arange(3)).ravel()   # original DOF -> factor DOF
        self.n = 3 * n_vertices

    def _symbolic(self) -> None:
        """The elimination tree, L's pattern and the numeric arrays for the pattern (Bp, Bi)."""
        n_vertices = len(self.rank)
        self.Ax = np.zeros((len(self.Bi), 3, 3))
        self.values_size = self.Ax.size
        self.parent, self.Lp = elimination_tree(self.Bp, self.Bi, n_vertices)
        self.Li = np.empty(self.Lp[-1], np.int64)
        self.Lx = np.empty((self.Lp[-1], 3, 3))
        self.Dinv = np.empty((n_vertices, 3, 3))
        self.fixed_q = np.zeros(self.n, np.bool_)
        self.low_rank = None                 # apply_low_rank's (Uq, Z, C) for the current factor

    def element_blocks(self, F: np.ndarray, hinges: np.ndarray) -> np.ndarray:
        """assemble's blk for the mesh this system was built on (element_blocks)."""
        return element_blocks(np.ascontiguousarray(F, np.int64), np.ascontiguousarray(hinges, np.int64).reshape(-1, 4),
                              self.rank, self.Bp, self.Bi)

    def values_from_coo(self, vals: np.ndarray) -> np.ndarray:
        """COO values (in the pattern's order) in the factor's layout."""
        if self.src is None:
            raise ValueError("values_from_coo needs a SparseSystem made from the COO pattern "
                             "(SparseSystem(rows, cols, n)), not of_elements")
        out = np.empty(self.values_size)
        _scatter(np.asarray(vals, float), self.src, self.dst, out)
        return out

    def to_dense(self, vals: np.ndarray) -> np.ndarray:
        """The symmetric matrix of values in the factor's layout, dense, in the original DOF
        order (for checks)."""
        B = np.asarray(vals, float).reshape(-1, 3, 3)
        D = np.zeros((self.n, self.n))
        for j in range(len(self.Bp) - 1):
            for p in range(self.Bp[j], self.Bp[j + 1]):
                i = self.Bi[p]
                D[3 * i:3 * i + 3, 3 * j:3 * j + 3] = B[p]
                if i != j:
                    D[3 * j:3 * j + 3, 3 * i:3 * i + 3] = B[p].T
        return D[np.ix_(self.dof_perm, self.dof_perm)]

    @property
    def factor_nonzeros(self) -> int:
        """Scalar nonzeros of L below its diagonal blocks (the fill the ordering left)."""
        return 9 * int(self.Lp[-1])

    def solve(self, vals: np.ndarray, diag_add: np.ndarray, fixed: np.ndarray, rhs: np.ndarray,
              blocks: np.ndarray | None = None) -> np.ndarray:
        """Solve (H + diag(diag_add) + blockdiag(blocks)) x = rhs with fixed DOFs held at 0
        (all in original order; blocks (n_vertices, 3, 3) symmetric; H's values in the
        factor's layout)."""
        self.factor(vals, diag_add, fixed, blocks)
        return self.apply(rhs)

    def factor(self, vals: np.ndarray, diag_add: np.ndarray, fixed: np.ndarray,
               blocks: np.ndarray | None = None) -> None:
        """Factor the matrix of ``solve`` and keep it for ``apply``. Raises LinAlgError when
        it is not finite or not positive definite."""
        fixed_q = np.zeros(self.n, np.bool_)
        with_blocks = blocks is not None
        if len(vals) != self.values_size:
            raise ValueError(f"SparseSystem.factor takes {self.values_size} values in its block layout, "
                             f"got {len(vals)} (COO values: values_from_coo)")
        finite = load_factor_values(vals, diag_add, self.diag, blocks if with_blocks else _NONE, with_blocks,
                       fixed, self.rank, self.Bp, self.Bi, self.Ax, fixed_q)
        self.fixed_q = fixed_q
        self.low_rank = None                 # apply_low_rank's terms belong to one factor
        if not finite:
            raise np.linalg.LinAlgError("the Newton system is not finite")
        if not ldl_numeric(self.Bp, self.Bi, self.Ax, self.parent, self.Lp, self.Li, self.Lx, self.Dinv):
            raise np.linalg.LinAlgError("the sparse matrix is not positive definite")

    def apply(self, rhs: np.ndarray) -> np.ndarray:
        """The solution for ``rhs`` (original order) with the last factor."""
        x, finite = factor_apply(self.Lp, self.Li, self.Lx, self.Dinv, np.asarray(rhs, float), self.dof_perm, self.fixed_q)
        if not finite:
            raise np.linalg.LinAlgError("the Newton right-hand side is not finite")
        return x

    def apply_low_rank(self, rhs: np.ndarray, idx: np.ndarray, val: np.ndarray, k: int,
                       reuse: bool = False) -> np.ndarray:
        """(A + U Uᵀ)⁻¹ rhs with the last factor of A and k rank-one terms u_j (column j:
        3-vectors val[j, a] at vertex idx[j, a], none where −1), by Woodbury. Fixed DOFs stay 0.
        reuse: the terms are those of the last call since this factor (a chord iteration):
        its k back substitutions A⁻¹U are kept, and only rhs's is done (the same result)."""
        b, finite = gather(np.asarray(rhs, float), self.dof_perm, self.fixed_q)
        if not finite:
            raise np.linalg.LinAlgError("the Newton right-hand side is not finite")
        if not reuse or self.low_rank is None:
            Uq = rank_one_rows(self.dof_perm, self.fixed_q, idx, val, k)
            self.low_rank = (Uq, *woodbury_terms(self.Lp, self.Li, self.Lx, self.Dinv, Uq))
        Uq, Z, C = self.low_rank
        x = woodbury_apply(self.Lp, self.Li, self.Lx, self.Dinv, b, Uq, Z, C)
        return x[self.dof_perm]


_NONE = np.zeros((0, 3, 3))
