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
from scipy.linalg import cho_factor, cho_solve


class IsometricProjection:
    def __init__(self, edges: np.ndarray, rest: np.ndarray, n: int, mu: float = 1e-2):
        self.edges, self.rest, self.n, self.mu = edges, rest, n, mu
        self._key = None
        self._fac = None

    def _factor(self, fixed: np.ndarray):
        key = fixed.tobytes()
        if key == self._key:
            return
        n, e = self.n, self.edges
        A = np.zeros((n, n))
        np.add.at(A, (e[:, 0], e[:, 0]), 1.0)
        np.add.at(A, (e[:, 1], e[:, 1]), 1.0)
        np.add.at(A, (e[:, 0], e[:, 1]), -1.0)
        np.add.at(A, (e[:, 1], e[:, 0]), -1.0)
        free = np.nonzero(~fixed)[0]
        self._free = free
        self._fac = cho_factor(A[np.ix_(free, free)] + self.mu * np.eye(len(free)))
        self._key = key

    def project(self, X: np.ndarray, fixed: np.ndarray, iterations: int = 4) -> np.ndarray:
        """Positions with edge lengths closer to the pattern's; fixed rows unchanged."""
        self._factor(fixed)
        e, free = self.edges, self._free
        X0 = X
        X = X.copy()
        for _ in range(iterations):
            d = X[e[:, 1]] - X[e[:, 0]]
            t = d * (self.rest / np.maximum(np.linalg.norm(d, axis=1), 1e-300))[:, None]
            # Dᵀ t with the fixed vertices' contribution moved to the right-hand side.
            rhs = np.zeros_like(X)
            np.add.at(rhs, e[:, 1], t)
            np.add.at(rhs, e[:, 0], -t)
            Xf = np.where(fixed[:, None], X, 0.0)
            lap_fixed = np.zeros_like(X)
            np.add.at(lap_fixed, e[:, 1], Xf[e[:, 1]] - Xf[e[:, 0]])
            np.add.at(lap_fixed, e[:, 0], Xf[e[:, 0]] - Xf[e[:, 1]])
            b = rhs[free] - lap_fixed[free] + self.mu * X0[free]
            X[free] = cho_solve(self._fac, b)
        return X
