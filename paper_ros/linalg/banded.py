"""Banded Cholesky for the Newton systems of S_P.

S_P is small and planar, so after a bandwidth-reducing ordering of its
vertices (reverse Cuthill–McKee or a sweep along a pattern axis, whichever
is narrower) the Hessian has a narrow band, factored in O(n b²), several
times faster here than a general sparse LU. The ordering and the place of
every assembled COO value in the band are computed once per topology.

The factor and the two triangular solves are our own (``band_cholesky_solve``,
right-looking, vectorised rows, zero multipliers skipped): LAPACK's dpbtrf
takes its unblocked path up to a band of 64 (a BLAS call per column), where
ours is 3–6× faster at S_P's sizes, and above it ours still wins on S_P's
systems because the factor's nonzeros stay inside the matrix's envelope,
20–80 % of the band, which ours skips and LAPACK does not. Only a nearly
full band at large n goes to LAPACK's blocked path (``_ours``).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse.csgraph import reverse_cuthill_mckee

from paper_ros.linalg.factor_order import gather, rank_one_rows, scatter_back


NUMBA_BAND = 64      # band (super-diagonals) up to which band_cholesky_solve always wins
NUMBA_WORK = 2.0e7   # above NUMBA_BAND it wins on S_P's Newton systems up to this n·band² …
FULL_BAND = 0.9      # … and beyond it still while the envelope fills less than this share of the band


def _ours(n: int, u: int, envelope: float = 1.0) -> bool:
    """Is band_cholesky_solve the faster way for this size (measured on this machine kind)?
    ``envelope``: the share of the band inside the matrix's envelope (its skyline),
    where the factor has nonzeros; ours skips the zeros outside it, LAPACK does not.
    On S_P's systems (envelope 0.2–0.8) ours won at every size measured, 2790 DOFs
    with band 203 included (12 vs 15 ms); on a full random band LAPACK's blocked
    path is 1.2–1.8× faster from n·band² ≈ 1e7 on."""
    return u <= NUMBA_BAND or n * u * u <= NUMBA_WORK or envelope < FULL_BAND


def envelope_share(qr: np.ndarray, qc: np.ndarray, n: int, u: int) -> float:
    """Share of the band (u super-diagonals, n columns) between each column's first
    nonzero row (pattern qr, qc in band order) and its diagonal."""
    top = np.arange(n)
    np.minimum.at(top, np.maximum(qr, qc), np.minimum(qr, qc))
    return float(np.sum(np.arange(n) - top + 1)) / max(n * (u + 1), 1)


class BandedSystem:
    """rows, cols: COO pattern over 3n DOFs (vertex-major) made of full 3×3 vertex blocks, as
    assembly.coo_pattern writes it. Symmetric values assumed."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, n_vertices: int, coords: np.ndarray | None = None):
        # Order vertices by the coupling the values actually have (hinges couple
        # the two opposite vertices too, which doubles the band if ignored).
        # Every coupling is a full 3×3 block: one DOF pair per block gives the vertex graph.
        first = (rows % 3 == 0) & (cols % 3 == 0)
        vr, vc = rows[first] // 3, cols[first] // 3
        adj = sp.coo_matrix((np.ones(len(vr)), (vr, vc)), shape=(n_vertices,) * 2).tocsr()
        candidates = [reverse_cuthill_mckee(adj + adj.T, symmetric_mode=True)]
        if coords is not None:  # sweeps along the pattern axes often beat RCM on sheets
            candidates += [np.lexsort((coords[:, 1], coords[:, 0])), np.lexsort((coords[:, 0], coords[:, 1]))]
        rank = min((_rank(o) for o in candidates), key=lambda r: int(np.max(np.abs(r[vr] - r[vc]))))
        self.dof_perm = (3 * rank[:, None] + np.arange(3)).ravel()  # original DOF -> band DOF
        qr, qc = self.dof_perm[rows], self.dof_perm[cols]
        self.n = 3 * n_vertices
        self.u = int(np.max(np.abs(qr - qc))) if len(qr) else 0
        self.envelope = envelope_share(qr, qc, self.n, self.u)
        keep = qr <= qc
        self.ours = _ours(self.n, self.u, self.envelope)     # our factor, or LAPACK's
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
        self.factor(vals, diag_add, fixed, blocks)
        return self.apply(rhs)

    def factor(self, vals: np.ndarray, diag_add: np.ndarray, fixed: np.ndarray,
               blocks: np.ndarray | None = None) -> None:
        """Factor the matrix of ``solve`` and keep it (and the fixed set: a boolean mask over
        the DOFs) for ``apply``. Raises LinAlgError when it is not finite or not positive definite."""
        fixed_q = np.zeros(self.n, np.bool_)
        with_blocks = blocks is not None
        finite = _load(vals, self.where, diag_add, self.diag_pos, blocks.reshape(-1) if with_blocks else _NONE,
                       self.block_pos, with_blocks, fixed, self.dof_perm, self.ab, self.u, fixed_q)
        self._fixed_q = fixed_q
        if self.ours:
            if not finite:
                raise np.linalg.LinAlgError("the Newton system is not finite")
            W, ok = band_cholesky_factor(self.ab)
            if not ok:
                raise np.linalg.LinAlgError("the banded matrix is not positive definite")
            self._factor = ("ours", W)
        else:
            self._factor = ("lapack", cholesky_banded(self.ab, lower=False, check_finite=False))

    def apply_low_rank(self, rhs: np.ndarray, idx: np.ndarray, val: np.ndarray, k: int,
                       reuse: bool = False) -> np.ndarray:
        """(A + U Uᵀ)⁻¹ rhs with the last factor of A and k rank-one terms u_j (column j:
        3-vectors val[j, a] at vertex idx[j, a], none where −1), by Woodbury:
        x = y − Z (I + UᵀZ)⁻¹ Uᵀy, y = A⁻¹rhs, Z = A⁻¹U. Fixed DOFs stay 0. (reuse: the
        sparse system's hint that U is unchanged; the banded one recomputes Z, same result.)"""
        b = self._band_rhs(rhs)
        Uq = rank_one_rows(self.dof_perm, self._fixed_q, idx, val, k)
        kind, f = self._factor
        if kind == "ours":
            x = _woodbury(f, b, Uq)
        else:
            y = cho_solve_banded((f, False), b, check_finite=False)
            Z = cho_solve_banded((f, False), Uq.T, check_finite=False)
            x = y - Z @ np.linalg.solve(np.eye(k) + Uq @ Z, Uq @ y)
        return x[self.dof_perm]

    def apply(self, rhs: np.ndarray) -> np.ndarray:
        """The solution for ``rhs`` (original order) with the last factor."""
        kind, f = self._factor
        if kind == "ours":
            x, finite = _apply(f, np.asarray(rhs, float), self.dof_perm, self._fixed_q)
            if not finite:
                raise np.linalg.LinAlgError("the Newton right-hand side is not finite")
            return x
        return cho_solve_banded((f, False), self._band_rhs(rhs), check_finite=False)[self.dof_perm]

    def _band_rhs(self, rhs: np.ndarray) -> np.ndarray:
        """rhs in the factor's DOF order, 0 on the fixed DOFs; LinAlgError if not finite."""
        b, finite = gather(np.asarray(rhs, float), self.dof_perm, self._fixed_q)
        if not finite:
            raise np.linalg.LinAlgError("the Newton right-hand side is not finite")
        return b


def _rank(order: np.ndarray) -> np.ndarray:
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order))
    return rank


_NONE = np.zeros(0)


@njit(cache=True)
def _load(vals, where, diag_add, diag_pos, blocks, block_pos, with_blocks, fixed, dof_perm, ab, u, fixed_q):
    """BandedSystem.factor's matrix into ab (upper band storage) in one call: the COO
    values, the diagonal, the vertex blocks, the fixed DOFs as the identity's rows
    (fixed_q: them in band order, filled). Returns whether ab is finite."""
    flat = ab.reshape(-1)
    _fill(vals, where, flat)
    for k in range(diag_pos.shape[0]):
        flat[diag_pos[k]] += diag_add[k]
    if with_blocks:
        _fill(blocks, block_pos, flat, False)
    for k in range(fixed.shape[0]):
        if fixed[k]:
            fixed_q[dof_perm[k]] = True
    _fix(ab, u, fixed_q)
    return np.isfinite(flat).all()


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
    """Rows and columns of the fixed DOFs set to the identity's (band storage)."""
    n = ab.shape[1]
    for r in range(n):
        if not fixed[r]:
            continue
        for j in range(r, min(r + u, n - 1) + 1):        # row r, upper part: A[r, j]
            ab[u + r - j, j] = 0.0
        for i in range(max(r - u, 0), r + 1):             # column r: A[i, r]
            ab[u + i - r, r] = 0.0
        ab[u, r] = 1.0


def band_cholesky_solve(ab: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, bool]:
    """Solve A x = b for A symmetric positive definite in upper band storage
    (ab[u + i − j, j] = A[i, j], i <= j, as LAPACK and scipy keep it). Returns
    (x, True), or (b, False) when A is not positive definite. A and b must be
    finite (band_cholesky_factor)."""
    W, ok = band_cholesky_factor(ab)
    return (band_cholesky_apply(W, b), True) if ok else (b, False)


@njit(cache=True, fastmath=True, error_model="numpy")
def band_cholesky_factor(ab):
    """A = UᵀU for A in upper band storage (band_cholesky_solve), right-looking:
    row j of U, then the trailing triangle loses its outer product; rows are
    contiguous (W[i, d] = U[i, i + d]), so every inner loop is a vectorised axpy.
    Returns (W, True), or (W, False) when a pivot is not positive (A is not
    positive definite). A must be finite: fastmath assumes no NaN or inf
    (BandedSystem checks before calling)."""
    u1, n = ab.shape
    u = u1 - 1
    W = np.zeros((n, u1))
    for d in range(u1):
        src = ab[u - d]
        for i in range(n - d):
            W[i, d] = src[i + d]
    for j in range(n):
        p = W[j, 0]
        if not p > 0.0:
            return W, False
        p = np.sqrt(p)
        wj = W[j]
        wj[0] = p
        m = min(u, n - 1 - j)
        inv = 1.0 / p
        for d in range(1, m + 1):
            wj[d] *= inv
        for d1 in range(1, m + 1):
            a = wj[d1]
            if a == 0.0:
                continue
            src = wj[d1: m + 1]
            dst = W[j + d1][0: m + 1 - d1]
            for k in range(dst.shape[0]):
                dst[k] -= a * src[k]
    return W, True


@njit(cache=True, fastmath=True, error_model="numpy")
def band_cholesky_apply(W, b):
    """x with UᵀU x = b, U from band_cholesky_factor (two band triangular solves)."""
    n, u1 = W.shape
    u = u1 - 1
    y = b.copy()
    for j in range(n):                       # Uᵀ y = b
        y[j] /= W[j, 0]
        m = min(u, n - 1 - j)
        yj = y[j]
        seg = y[j + 1: j + 1 + m]
        wj = W[j, 1: m + 1]
        for k in range(m):
            seg[k] -= wj[k] * yj
    for i in range(n - 1, -1, -1):           # U x = y
        m = min(u, n - 1 - i)
        s = y[i]
        seg = y[i + 1: i + 1 + m]
        wi = W[i, 1: m + 1]
        for k in range(m):
            s -= wi[k] * seg[k]
        y[i] = s / W[i, 0]
    return y


@njit(cache=True)
def _apply(W, rhs, perm, fixed_q):
    """BandedSystem.apply with our factor: rhs into band order (0 on the fixed DOFs),
    the two triangular solves, back to the original order. (x, True), or (rhs, False)
    when rhs is not finite."""
    b, finite = gather(rhs, perm, fixed_q)
    if not finite:
        return rhs, False
    return scatter_back(band_cholesky_apply(W, b), perm), True


@njit(cache=True)
def _woodbury(W, b, Uq):
    """(A + Uqᵀ Uq)⁻¹ b, A = WᵀW by its band Cholesky factor W, by Woodbury (k = rows of Uq)."""
    k = Uq.shape[0]
    y = band_cholesky_apply(W, b)
    Z = np.empty_like(Uq)
    for j in range(k):
        Z[j] = band_cholesky_apply(W, Uq[j])
    C = np.eye(k) + Uq @ Z.T
    s = np.linalg.solve(C, Uq @ y)
    return y - Z.T @ s
