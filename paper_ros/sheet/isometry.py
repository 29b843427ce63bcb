"""Isometric projection of S_P against its pattern (Sec. 2.5.3, [SRH*15]).

Two phases, iterated:

1. edge directions: for each edge the vector of pattern length closest to
   the current one, t_e = l̄_e (x_j − x_i)/‖x_j − x_i‖ (the optimum of
   ‖v − (x_j − x_i)‖ under ‖v‖ = l̄_e);
2. vertex positions: least squares Σ_e ‖x_j − x_i − t_e‖² + μ Σ_i ‖x_i − x_i⁰‖²
   with the handle-held vertices fixed (μ keeps the displacement minimal).

The phase-2 matrix DᵀD + μI depends only on the mesh and the fixed set; its
Cholesky factor is computed once and reused across iterations and frames (the
last few fixed sets' factors are kept: a frame whose contact keeps vertices back
projects twice, with two fixed sets, and the next frame starts with the first).
The products with D and Dᵀ run over the edges (numba), not as matrices.
"""
from __future__ import annotations

import numba
import numpy as np
from scipy.linalg import cho_factor
from scipy.linalg.lapack import dpotrs


@numba.njit(cache=True)
def _worst_error(X, edges, rest):
    """max_e |‖x_b − x_a‖ / l̄_e − 1|."""
    w = 0.0
    for e in range(edges.shape[0]):
        a, b = edges[e, 0], edges[e, 1]
        d0, d1, d2 = X[b, 0] - X[a, 0], X[b, 1] - X[a, 1], X[b, 2] - X[a, 2]
        w = max(w, abs(np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / rest[e] - 1.0))
    return w


@numba.njit(cache=True)
def _scatter_targets(X, edges, rest, out):
    """out = Dᵀ t with t_e = l̄_e (x_b − x_a)/‖x_b − x_a‖ (phase 1), or Dᵀ D X when
    ``rest`` is empty (the edge vectors themselves)."""
    out[:] = 0.0
    unit = rest.shape[0] > 0
    for e in range(edges.shape[0]):
        a, b = edges[e, 0], edges[e, 1]
        d0, d1, d2 = X[b, 0] - X[a, 0], X[b, 1] - X[a, 1], X[b, 2] - X[a, 2]
        f = rest[e] / max(np.sqrt(d0 * d0 + d1 * d1 + d2 * d2), 1e-300) if unit else 1.0
        out[b, 0] += f * d0
        out[b, 1] += f * d1
        out[b, 2] += f * d2
        out[a, 0] -= f * d0
        out[a, 1] -= f * d1
        out[a, 2] -= f * d2


@numba.njit(cache=True)
def _edge_laplacian(edges, n):
    """DᵀD (n, n) of the edge-difference operator: degree on the diagonal, −1 per edge."""
    L = np.zeros((n, n))
    for e in range(edges.shape[0]):
        a, b = edges[e, 0], edges[e, 1]
        L[a, a] += 1.0
        L[b, b] += 1.0
        L[a, b] -= 1.0
        L[b, a] -= 1.0
    return L


class IsometricProjection:
    def __init__(self, edges: np.ndarray, rest: np.ndarray, n: int, mu: float = 1e-2):
        self.edges = np.ascontiguousarray(edges, np.int64).reshape(-1, 2)
        self.rest, self.n, self.mu = np.ascontiguousarray(rest, float), n, mu
        self._factors: dict[bytes, tuple] = {}      # fixed mask -> (free vertices, Cholesky factor)
        self._laplacian = None                        # DᵀD, dense (formed once)

    FACTORS_KEPT = 4

    def _factor(self, fixed: np.ndarray):
        key = fixed.tobytes()
        if key not in self._factors:
            if self._laplacian is None:
                # D (m, n): the edge differences, (D x)_e = x_b − x_a; DᵀD is the graph
                # Laplacian, whole numbers, so summed edge by edge it is exact.
                self._laplacian = _edge_laplacian(self.edges, self.n)
            A = self._laplacian
            free = np.nonzero(~fixed)[0]
            if len(self._factors) >= self.FACTORS_KEPT:
                del self._factors[next(iter(self._factors))]       # the oldest
            self._factors[key] = (free, cho_factor(A[np.ix_(free, free)] + self.mu * np.eye(len(free))))
        self._free, self._fac = self._factors[key]

    def project(self, X: np.ndarray, fixed: np.ndarray, iterations: int = 4, tol: float = 1e-4) -> np.ndarray:
        """Positions with edge lengths closer to the pattern's; fixed rows unchanged.
        Stops early once every edge is within ``tol`` (relative) of its length."""
        X = np.ascontiguousarray(X, float)
        if self._worst(X) < tol:
            return X.copy()
        self._factor(fixed)
        free = self._free
        X0 = X
        X = X.copy()
        Xf = np.where(fixed[:, None], X, 0.0)
        acc = np.empty_like(X)
        # The fixed vertices' part of DᵀD x, moved to the right-hand side (constant).
        _scatter_targets(Xf, self.edges, np.zeros(0), acc)
        rhs0 = self.mu * X0[free] - acc[free]
        c, lower = self._fac
        for _ in range(iterations):
            _scatter_targets(X, self.edges, self.rest, acc)
            x, info = dpotrs(c, acc[free] + rhs0, lower=lower)
            if info != 0:
                raise np.linalg.LinAlgError(f"isometric projection: dpotrs info {info}")
            X[free] = x
            if self._worst(X) < tol:
                break
        return X

    def _worst(self, X: np.ndarray) -> float:
        return float(_worst_error(X, self.edges, self.rest)) if len(self.edges) else 0.0
