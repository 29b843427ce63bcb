"""The sparse block LDLᵀ of the Newton systems (linalg/sparse_ldl.py) against dense and
scipy sparse solves: same solutions, same refusals, less fill than a reverse
Cuthill–McKee band."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.physics.assembly import coo_pattern
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.sheet import Sheet
from paper_ros.linalg.sparse_ldl import SparseSystem, minimum_degree


def sheet_pattern(width: float = 0.2, height: float = 0.15):
    """A real S_P's Newton pattern (triangles and hinges) and its pattern coordinates."""
    s = Sheet.rectangle(width, height, SheetConfig(geometric=False))
    m = s.mesh
    rows, cols = coo_pattern(m.F, m.hinges, len(m.P))
    return rows, cols, len(m.P), m.P


def symmetric_values(rows, cols, n_dof, rng, shift):
    """Random symmetric COO values on the pattern (duplicates summed) and the dense matrix,
    shifted by shift·I so it is positive definite."""
    key = rows * n_dof + cols
    uniq, inv = np.unique(np.minimum(rows, cols) * n_dof + np.maximum(rows, cols), return_inverse=True)
    sym = rng.normal(size=len(uniq))[inv]            # the same value on (i, j) and (j, i)
    count = np.bincount(key, minlength=n_dof * n_dof)[key]
    vals = sym / count                                # duplicates of one entry sum to it
    A = np.zeros((n_dof, n_dof))
    np.add.at(A, (rows, cols), vals)
    return vals, A + shift * np.eye(n_dof)


def sheet_system(seed: int, diag_value: float):
    """A sheet's pattern with random symmetric values, a constant diagonal and the first
    vertex fixed: (rows, cols, nv, P, vals, A, diag, fixed, rng)."""
    rows, cols, nv, P = sheet_pattern()
    n = 3 * nv
    rng = np.random.default_rng(seed)
    vals, A = symmetric_values(rows, cols, n, rng, 0.0)
    fixed = np.zeros(n, bool)
    fixed[:3] = True
    return rows, cols, nv, P, vals, A, np.full(n, diag_value), fixed, rng


def dense_solution(M, rhs, fixed):
    x = np.zeros_like(rhs)
    x[~fixed] = np.linalg.solve(M[np.ix_(~fixed, ~fixed)], rhs[~fixed])
    return x


def test_the_solution_is_the_dense_one_with_fixed_dofs_diagonal_and_vertex_blocks():
    rows, cols, nv, P = sheet_pattern()
    n = 3 * nv
    rng = np.random.default_rng(0)
    vals, A = symmetric_values(rows, cols, n, rng, 0.0)
    diag = rng.uniform(30.0, 60.0, n)
    B = rng.normal(size=(nv, 3, 3))
    blocks = B @ B.transpose(0, 2, 1)                 # symmetric PSD vertex blocks
    fixed = np.zeros(n, bool)
    fixed[3 * 5:3 * 7] = True                         # two held vertices
    M = A + np.diag(diag)
    for v in range(nv):
        M[3 * v:3 * v + 3, 3 * v:3 * v + 3] += blocks[v]
    rhs = rng.normal(size=n)
    s = SparseSystem(rows, cols, nv)
    x = s.solve(s.values_from_coo(vals), diag, fixed, rhs, blocks)
    ref = dense_solution(M, rhs, fixed)
    assert np.all(x[fixed] == 0.0)
    assert np.allclose(x, ref, rtol=1e-10, atol=1e-13)
    # the factor is kept: apply solves again without refactoring
    rhs2 = rng.normal(size=n)
    assert np.allclose(s.apply(rhs2), dense_solution(M, rhs2, fixed), rtol=1e-10, atol=1e-13)


def test_it_matches_scipys_sparse_solve_on_a_sheet():
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import spsolve

    rows, cols, nv, P, vals, _, diag, fixed, rng = sheet_system(1, 50.0)
    rhs = rng.normal(size=3 * nv)
    sp = SparseSystem(rows, cols, nv)
    a = sp.solve(sp.values_from_coo(vals), diag, fixed, rhs)
    free = ~fixed
    A = (coo_matrix((vals, (rows, cols)), shape=(3 * nv, 3 * nv)).tocsr() + np.diag(diag))[free][:, free]
    b = np.zeros_like(rhs)
    b[free] = spsolve(coo_matrix(A).tocsc(), rhs[free])
    assert np.allclose(a, b, rtol=1e-10, atol=1e-13)


def test_minimum_degree_leaves_less_fill_than_a_reverse_cuthill_mckee_band():
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    rows, cols, nv, P = sheet_pattern()
    s = SparseSystem(rows, cols, nv)
    assert sorted(s.rank) == list(range(nv))
    # the vertex graph's RCM band: a banded Cholesky stores n (u + 1) entries
    vr, vc = rows // 3, cols // 3
    g = coo_matrix((np.ones(len(vr)), (vr, vc)), shape=(nv, nv)).tocsr()
    order = reverse_cuthill_mckee(g, symmetric_mode=True)
    pos = np.empty(nv, np.int64)
    pos[order] = np.arange(nv)
    u = 3 * int(np.max(np.abs(pos[vr] - pos[vc]))) + 2
    n = 3 * nv
    assert s.factor_nonzeros + 9 * nv < 0.5 * n * (u + 1), (s.factor_nonzeros, n, u)


def test_minimum_degree_eliminates_a_star_centre_last():
    """A star: eliminating the centre first would join every leaf to every other."""
    n = 8
    nbrs = [list(range(1, n))] + [[0]] * (n - 1)
    indptr = np.cumsum([0] + [len(x) for x in nbrs])
    order = minimum_degree(indptr.astype(np.int64), np.concatenate(nbrs).astype(np.int64), n)
    assert order[-1] == 0 or order[-2] == 0          # the centre ties with the last leaf
    assert sorted(order) == list(range(n))


@pytest.mark.parametrize("bad", [-1.0e3, np.nan, np.inf])
def test_it_refuses_what_it_cannot_factor(bad):
    """LinAlgError: the integrator's cue to try the projected Hessian or
    smaller steps."""
    rows, cols, nv, _ = sheet_pattern()
    n = 3 * nv
    vals, _ = symmetric_values(rows, cols, n, np.random.default_rng(2), 0.0)
    diag = np.full(n, 50.0)
    diag[17] = bad
    s = SparseSystem(rows, cols, nv)
    vals = s.values_from_coo(vals)
    with pytest.raises(np.linalg.LinAlgError):
        s.solve(vals, diag, np.zeros(n, bool), np.ones(n))
    with pytest.raises(np.linalg.LinAlgError):
        s.factor(vals, np.full(n, 50.0), np.zeros(n, bool))
        rhs = np.ones(n)
        rhs[4] = np.nan
        s.apply(rhs)


def test_an_indefinite_matrix_with_positive_diagonal_is_refused():
    """Not positive definite though every diagonal entry is positive: only the pivots tell."""
    rows, cols = np.meshgrid(np.arange(6), np.arange(6), indexing="ij")
    rows, cols = rows.ravel(), cols.ravel()
    A = np.eye(6)
    A[0, 3] = A[3, 0] = 2.0                          # [[1, 2], [2, 1]] couples DOF 0 and 3
    s = SparseSystem(rows, cols, 2)
    with pytest.raises(np.linalg.LinAlgError):
        s.solve(s.values_from_coo(A.ravel()), np.zeros(6), np.zeros(6, bool), np.ones(6))
    A[0, 3] = A[3, 0] = 0.5
    x = s.solve(s.values_from_coo(A.ravel()), np.zeros(6), np.zeros(6, bool), np.ones(6))
    assert np.allclose(A @ x, np.ones(6))


def test_rank_one_terms_added_by_woodbury_match_the_dense_solve():
    rows, cols, nv, _, vals, A, diag, fixed, rng = sheet_system(3, 40.0)
    n = 3 * nv
    k = 3
    idx = np.array([[4, 20, 21, nv - 1], [0, 5, 15, 28], [2, 9, -1, 25]])
    val = rng.normal(size=(k, 4, 3)) * 5.0
    M = A + np.diag(diag)
    for j in range(k):
        u = np.zeros(n)
        for a in range(4):
            if idx[j, a] >= 0:
                u[3 * idx[j, a]:3 * idx[j, a] + 3] = val[j, a]
        M += np.outer(u, u)
    rhs = rng.normal(size=n)
    s = SparseSystem(rows, cols, nv)
    s.factor(s.values_from_coo(vals), diag, fixed)
    x = s.apply_low_rank(rhs, idx, val, k)
    assert np.allclose(x, dense_solution(M, rhs, fixed), rtol=1e-9, atol=1e-12)
    assert np.all(x[fixed] == 0.0)
