"""The sparse block LDLᵀ of the Newton systems (sparse_ldl.py) against dense solves and the
banded Cholesky: same solutions, same refusals, less fill."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.physics.assembly import coo_pattern
from paper_ros.linalg.banded import BandedSystem
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.handles import HandleState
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


def test_it_matches_the_banded_cholesky_on_a_sheet():
    rows, cols, nv, P, vals, _, diag, fixed, rng = sheet_system(1, 50.0)
    rhs = rng.normal(size=3 * nv)
    sp = SparseSystem(rows, cols, nv)
    a = sp.solve(sp.values_from_coo(vals), diag, fixed, rhs)
    b = BandedSystem(rows, cols, nv, P).solve(vals, diag, fixed, rhs)
    assert np.allclose(a, b, rtol=1e-10, atol=1e-13)


def test_minimum_degree_leaves_less_fill_than_the_band():
    rows, cols, nv, P = sheet_pattern()
    s = SparseSystem(rows, cols, nv)
    band = BandedSystem(rows, cols, nv, P)
    assert sorted(s.rank) == list(range(nv))
    # the band stores n (u + 1) entries; the LDLᵀ factor a fraction of them
    assert s.factor_nonzeros + 9 * nv < 0.5 * band.n * (band.u + 1), (s.factor_nonzeros, band.n, band.u)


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
    """LinAlgError, as BandedSystem: the integrator's cue to try the projected Hessian or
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


def test_the_linear_solver_is_a_checked_parameter():
    with pytest.raises(ValueError, match="linear_solver"):
        SheetConfig.from_dict({"linear_solver": "lu"})
    assert SheetConfig().linear_solver == "ldl"        # the default since session 17 (NOTES)
    assert SheetConfig.from_dict({"linear_solver": "banded"}).linear_solver == "banded"


def test_both_solvers_step_a_sheet_to_the_same_state():
    """The two solvers differ in rounding only: a short smooth bend ends within a micrometre."""
    out = []
    for solver in ("ldl", "banded"):
        s = Sheet.rectangle(0.2, 0.15, SheetConfig(linear_solver=solver))
        for k in range(20):
            lift = 0.02 * k / 20
            s.set_handles(_lift_handles(lift))
            assert s.step().ok
        out.append(s.X.copy())
    assert np.max(np.abs(out[0] - out[1])) < 1e-6


def _lift_handles(lift):
    q = np.array([0.0, 0.0, 0.0, 1.0])
    return [HandleState("a", np.array([0.0, 0.0]), np.array([0.0, 0.0, lift]), q, True),
            HandleState("b", np.array([0.2, 0.0]), np.array([0.2, 0.0, lift]), q, True)]


def test_the_hessian_assembled_into_the_blocks_is_the_coo_one_bit_for_bit():
    """assemble with element_blocks sums each entry in the COO list's order: the same bits
    as scattering the COO values, and the same dense matrix; a wrong layout is refused."""
    from paper_ros.sheet.physics.assembly import NO_BLOCKS, assemble

    s = Sheet.rectangle(0.2, 0.15, SheetConfig(geometric=False))
    m, p = s.mesh, s._solver.p
    rng = np.random.default_rng(4)
    X = s.X + 1e-3 * rng.standard_normal(s.X.shape)
    X[:, 2] = np.abs(X[:, 2]) + 1e-4              # some vertices within the table barrier's reach
    rows, cols = coo_pattern(m.F, m.hinges, len(m.P))
    sp = SparseSystem(rows, cols, len(m.P))
    coo, blocks = np.zeros(len(rows)), np.zeros(sp.values_size)
    held = np.zeros(len(m.P), np.bool_)
    for psd in (True, False):
        args = (X, m.F, m.G, m.area, p["mu"], p["lam"], m.hinges, m.kh, m.rest_angle, m.wing, m.mass,
                p["gravity"], True, p["ztable"], p["dhat"], p["kc"], psd, True)
        e0, g0 = assemble(*args, coo, held, NO_BLOCKS)
        e1, g1 = assemble(*args, blocks, held, sp.element_blocks(m.F, m.hinges))
        assert e0 == e1 and np.array_equal(g0, g1)
        assert np.array_equal(blocks, sp.values_from_coo(coo))
        dense = np.zeros((sp.n, sp.n))
        np.add.at(dense, (rows, cols), coo)
        assert np.allclose(sp.to_dense(blocks), dense, rtol=0, atol=1e-12 * np.abs(dense).max())
    with pytest.raises(ValueError, match="block layout"):
        sp.factor(coo, np.ones(sp.n), held.repeat(3))


def test_the_system_made_from_the_elements_is_the_one_made_from_the_coo_list():
    """SparseSystem.of_elements (what the integrator builds on every new S_P) gives the
    COO constructor's ordering, pattern and elimination tree, so the same factors: on a
    flat sheet, a crumpled one (singular points, rulings) and a torn piece."""
    from paper_ros.run.core_run import run_scenario

    meshes = [Sheet.rectangle(0.2, 0.15, SheetConfig(geometric=False)).mesh]
    meshes.append(run_scenario("config/scenarios/first_sharp_feature.yaml", frames=60)[0].mesh)
    torn, _ = run_scenario("config/scenarios/tear_equidistant.yaml")
    assert len(set(torn.piece_ids().tolist())) == 2
    meshes.append(torn.mesh)
    for m in meshes:
        rows, cols = coo_pattern(m.F, m.hinges, len(m.P))
        a, b = SparseSystem(rows, cols, len(m.P)), SparseSystem.of_elements(m.F, m.hinges, len(m.P))
        for name in ("rank", "dof_perm", "Bp", "Bi", "diag", "parent", "Lp"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert a.values_size == b.values_size
        assert np.array_equal(a.element_blocks(m.F, m.hinges), b.element_blocks(m.F, m.hinges))
    with pytest.raises(ValueError, match="COO pattern"):
        b.values_from_coo(np.zeros(len(rows)))
