"""The banded Cholesky of the Newton systems against LAPACK's, and its refusal of an indefinite matrix."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import cho_solve_banded, cholesky_banded

from paper_ros.linalg.banded import NUMBA_BAND, band_cholesky_solve


def band_matrix(n: int, u: int, rng, shift: float) -> tuple[np.ndarray, np.ndarray]:
    """A random symmetric band matrix (n, u super-diagonals) + shift·I, dense and in upper band storage."""
    A = np.zeros((n, n))
    for k in range(u + 1):
        v = rng.normal(size=n - k)
        A += np.diag(v, k) + (np.diag(v, -k) if k else 0.0)
    A += shift * np.eye(n)
    ab = np.zeros((u + 1, n))
    for k in range(u + 1):
        ab[u - k, k:] = np.diag(A, k)
    return A, ab


@pytest.mark.parametrize("n,u", [(1, 0), (7, 3), (30, 29), (270, 30), (600, NUMBA_BAND)])
def test_band_solve_matches_lapack(n, u):
    rng = np.random.default_rng(n + u)
    A, ab = band_matrix(n, u, rng, 6.0 * (u + 1))
    b = rng.normal(size=n)
    x, ok = band_cholesky_solve(ab, b)
    assert ok
    ref = cho_solve_banded((cholesky_banded(ab, lower=False), False), b)
    assert np.allclose(x, ref, rtol=1e-12, atol=1e-14)
    assert np.allclose(A @ x, b, rtol=1e-10, atol=1e-12)


def test_band_solve_refuses_an_indefinite_matrix():
    rng = np.random.default_rng(1)
    _, ab = band_matrix(50, 5, rng, 0.0)
    ab[-1, 20] = -1.0                       # a negative diagonal: not positive definite
    _, ok = band_cholesky_solve(ab, np.ones(50))
    assert not ok


def test_the_newton_system_refuses_what_it_cannot_factor():
    """BandedSystem.solve raises LinAlgError (the integrator's cue to retry smaller steps)."""
    from paper_ros.linalg.banded import BandedSystem

    rows, cols = np.meshgrid(np.arange(6), np.arange(6), indexing="ij")
    system = BandedSystem(rows.ravel(), cols.ravel(), 2)
    vals = np.eye(6).ravel()
    fixed = np.zeros(6, bool)
    assert np.allclose(system.solve(vals, np.zeros(6), fixed, np.arange(6.0)), np.arange(6.0))
    for bad in (-1.0, np.nan):
        v = vals.copy()
        v[0] = bad
        with pytest.raises(np.linalg.LinAlgError):
            system.solve(v, np.zeros(6), fixed, np.ones(6))


def test_rank_one_terms_added_by_woodbury_match_the_dense_solve():
    """BandedSystem.apply_low_rank, on both factor paths (ours and LAPACK's)."""
    import paper_ros.linalg.banded as banded
    from paper_ros.linalg.banded import BandedSystem

    rng = np.random.default_rng(3)
    n = 30                                         # vertices of a chain: DOF blocks coupled to the next
    rows, cols = [], []
    for v in range(n - 1):
        for i in range(6):
            for j in range(6):
                rows.append(3 * v + i)
                cols.append(3 * v + j)
    rows, cols = np.array(rows), np.array(cols)
    P = np.c_[np.linspace(0, 1, n), np.zeros(n)]
    vals = rng.normal(size=len(rows))
    A = np.zeros((3 * n, 3 * n))
    np.add.at(A, (rows, cols), vals)
    A = A + A.T
    sym = A[rows, cols] / np.bincount(rows * 3 * n + cols, minlength=9 * n * n)[rows * 3 * n + cols]
    diag = np.full(3 * n, 40.0)
    fixed = np.zeros(3 * n, bool)
    fixed[:3] = True
    k = 3
    idx = np.array([[4, 20, 21, 29], [0, 5, 15, 28], [2, 9, -1, 25]])
    val = rng.normal(size=(k, 4, 3)) * 5.0
    M = A + np.diag(diag)
    for j in range(k):
        u = np.zeros(3 * n)
        for a in range(4):
            if idx[j, a] >= 0:
                u[3 * idx[j, a]:3 * idx[j, a] + 3] = val[j, a]
        M += np.outer(u, u)
    rhs = rng.normal(size=3 * n)
    ref = np.zeros(3 * n)
    ref[~fixed] = np.linalg.solve(M[np.ix_(~fixed, ~fixed)], rhs[~fixed])
    for ours in (True, False):
        s = BandedSystem(rows, cols, 3 * n // 3, P)
        real = banded._ours
        banded._ours = lambda *a, o=ours: o
        try:
            s.factor(sym, diag, fixed)
        finally:
            banded._ours = real
        x = s.apply_low_rank(rhs, idx, val, k)
        assert np.allclose(x, ref, rtol=1e-9, atol=1e-12), ours
        assert np.all(x[fixed] == 0.0)
