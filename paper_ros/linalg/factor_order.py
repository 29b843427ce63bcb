"""Vectors into and out of a Newton factor's DOF order (sparse_ldl.py).

Both factors number the DOFs by their own vertex ordering (``perm``: original
DOF → factor DOF) and hold the fixed DOFs as identity rows, whose right-hand
side is 0 (``fixed_q``: the fixed DOFs in factor order).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def gather(rhs, perm, fixed_q):
    """(rhs in factor order with the fixed DOFs 0, whether it is finite)."""
    b = np.zeros(perm.shape[0])
    for i in range(perm.shape[0]):
        b[perm[i]] = rhs[i]
    for q in range(b.shape[0]):
        if fixed_q[q]:
            b[q] = 0.0
    return b, np.isfinite(b).all()


@njit(cache=True)
def scatter_back(y, perm):
    """y (factor order) in the original DOF order."""
    x = np.empty_like(y)
    for i in range(perm.shape[0]):
        x[i] = y[perm[i]]
    return x


@njit(cache=True)
def rank_one_rows(perm, fixed_q, idx, val, k):
    """The k rank-one factors u_j (3-vectors val[j, a] at vertex idx[j, a], none where −1)
    as rows of Uq (k, n), in factor order, 0 on the fixed DOFs."""
    Uq = np.zeros((k, perm.shape[0]))
    for j in range(k):
        for a in range(4):
            v = idx[j, a]
            if v < 0:
                continue
            for c in range(3):
                q = perm[3 * v + c]
                if not fixed_q[q]:
                    Uq[j, q] = val[j, a, c]
    return Uq
