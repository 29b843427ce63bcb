"""Banded Cholesky for the Newton systems of S_P.

S_P is small and planar, so after a bandwidth-reducing ordering of its
vertices (reverse Cuthill–McKee or a sweep along a pattern axis, whichever
is narrower) the Hessian has a narrow band; LAPACK's banded Cholesky (dpbtrf
through scipy.linalg.cholesky_banded) then factors it in O(n b²), several
times faster here than a general sparse LU. The ordering and the place of
every assembled COO value in the band are computed once per topology.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse.csgraph import reverse_cuthill_mckee


class BandedSystem:
    """rows, cols: COO pattern over 3n DOFs (vertex-major). Symmetric values assumed."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, n_vertices: int, coords: np.ndarray | None = None):
        # Order vertices by the coupling the values actually have (hinges couple
        # the two opposite vertices too, which doubles the band if ignored).
        vr, vc = rows // 3, cols // 3
        adj = sp.coo_matrix((np.ones(len(vr)), (vr, vc)), shape=(n_vertices,) * 2).tocsr()
        candidates = [reverse_cuthill_mckee(adj + adj.T, symmetric_mode=True)]
        if coords is not None:  # sweeps along the pattern axes often beat RCM on sheets
            candidates += [np.lexsort((coords[:, 1], coords[:, 0])), np.lexsort((coords[:, 0], coords[:, 1]))]
        rank = min((_rank(o) for o in candidates), key=lambda r: int(np.max(np.abs(r[vr] - r[vc]))))
        self.dof_perm = (3 * rank[:, None] + np.arange(3)).ravel()  # original DOF -> band DOF
        qr, qc = self.dof_perm[rows], self.dof_perm[cols]
        self.n = 3 * n_vertices
        self.u = int(np.max(np.abs(qr - qc))) if len(qr) else 0
        keep = qr <= qc
        self.where = np.where(keep, (self.u + qr - qc) * self.n + qc, -1).astype(np.int64)
        self.ab = np.zeros((self.u + 1, self.n))
        self.diag_pos = self.u * self.n + self.dof_perm  # band flat index of each DOF's diagonal
        # Band flat index of entry (i, j) of each vertex's own 3×3 block (upper part), -1 below.
        q = self.dof_perm.reshape(-1, 3)
        qi, qj = q[:, :, None], q[:, None, :]
        self.block_pos = np.where(qi <= qj, (self.u + qi - qj) * self.n + qj, -1).reshape(-1)

    def solve(self, vals: np.ndarray, diag_add: np.ndarray, fixed: np.ndarray, rhs: np.ndarray,
              blocks: np.ndarray | None = None) -> np.ndarray:
        """Solve (H + diag(diag_add) + blockdiag(blocks)) x = rhs with fixed DOFs held at 0
        (all in original order; blocks (n_vertices, 3, 3) symmetric)."""
        flat = self.ab.reshape(-1)
        _fill(vals, self.where, flat)
        flat[self.diag_pos] += diag_add
        if blocks is not None:
            _fill(blocks.reshape(-1), self.block_pos, flat, False)
        fixed_q = np.zeros(self.n, np.bool_)
        fixed_q[self.dof_perm[fixed]] = True
        _fix(self.ab, self.u, fixed_q)
        b = np.zeros(self.n)
        b[self.dof_perm] = rhs
        b[fixed_q] = 0.0
        c = cholesky_banded(self.ab, lower=False, check_finite=False)
        x = cho_solve_banded((c, False), b, check_finite=False)
        return x[self.dof_perm]


def _rank(order: np.ndarray) -> np.ndarray:
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order))
    return rank


@njit(cache=True)
def _fill(vals, where, flat, clear=True):
    if clear:
        flat[:] = 0.0
    for k in range(vals.shape[0]):
        w = where[k]
        if w >= 0:
            flat[w] += vals[k]


@njit(cache=True)
def _fix(ab, u, fixed):
    n = ab.shape[1]
    for j in range(n):
        for i in range(u + 1):
            r = j - u + i
            if r < 0:
                continue
            if fixed[r] or fixed[j]:
                ab[i, j] = 1.0 if r == j else 0.0
