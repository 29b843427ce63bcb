"""Isometric projection of S_P against its pattern (Sec. 2.5.3, [SRH*15]).

Two phases, iterated:

1. edge directions: for each edge the vector of pattern length closest to
   the current one, t_e = l̄_e (x_j − x_i)/‖x_j − x_i‖ (the optimum of
   ‖v − (x_j − x_i)‖ under ‖v‖ = l̄_e);
2. vertex positions: least squares Σ_e ‖x_j − x_i − t_e‖² + μ Σ_i ‖x_i − x_i⁰‖²
   with the handle-held vertices fixed (μ keeps the displacement minimal).

The phase-2 matrix DᵀD + μI depends only on the mesh and the fixed set; its
Cholesky factor is computed once and reused across iterations and frames.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cho_factor, cho_solve


class IsometricProjection:
    def __init__(self, edges: np.ndarray, rest: np.ndarray, n: int, mu: float = 1e-2):
        self.edges, self.rest, self.n, self.mu = edges, rest, n, mu
        self._key = None
        self._fac = None
        m = len(edges)
        rows = np.repeat(np.arange(m), 2)
        # D: (m, n) edge-difference operator, (D x)_e = x_b − x_a.
        self.D = sp.csr_matrix((np.tile([-1.0, 1.0], m), (rows, edges.ravel())), shape=(m, n))
        if n < 600:               # small meshes: dense products beat sparse call overhead
            self.D = self.D.toarray()
            self.DT = np.ascontiguousarray(self.D.T)
        else:
            self.DT = self.D.T.tocsr()

    def _factor(self, fixed: np.ndarray):
        key = fixed.tobytes()
        if key == self._key:
            return
        A = self.DT @ self.D
        A = A.toarray() if sp.issparse(A) else A
        free = np.nonzero(~fixed)[0]
        self._free = free
        self._fac = cho_factor(A[np.ix_(free, free)] + self.mu * np.eye(len(free)))
        self._key = key

    def project(self, X: np.ndarray, fixed: np.ndarray, iterations: int = 4, tol: float = 1e-4) -> np.ndarray:
        """Positions with edge lengths closer to the pattern's; fixed rows unchanged.
        Stops early once every edge is within ``tol`` (relative) of its length."""
        if self._worst(X) < tol:
            return X.copy()
        self._factor(fixed)
        free = self._free
        X0 = X
        X = X.copy()
        Xf = np.where(fixed[:, None], X, 0.0)
        # The fixed vertices' part of DᵀD x, moved to the right-hand side (constant).
        lap_fixed = (self.DT @ (self.D @ Xf))[free]
        for _ in range(iterations):
            d = self.D @ X
            t = d * (self.rest / np.maximum(np.linalg.norm(d, axis=1), 1e-300))[:, None]
            b = (self.DT @ t)[free] - lap_fixed + self.mu * X0[free]
            X[free] = cho_solve(self._fac, b)
            if self._worst(X) < tol:
                break
        return X

    def _worst(self, X: np.ndarray) -> float:
        d = self.D @ X
        return float(np.max(np.abs(np.linalg.norm(d, axis=1) / self.rest - 1.0))) if len(d) else 0.0
