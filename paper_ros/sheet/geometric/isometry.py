"""Isometric projection of S_P against its pattern (Sec. 2.5.3, [SRH*15]).

Two phases, iterated:

1. edge directions: for each edge the vector of pattern length closest to
   the current one, t_e = l̄_e (x_j − x_i)/‖x_j − x_i‖ (the optimum of
   ‖v − (x_j − x_i)‖ under ‖v‖ = l̄_e);
2. vertex positions: least squares Σ_e ‖x_j − x_i − t_e‖² + μ Σ_i ‖x_i − x_i⁰‖²
   with the handle-held vertices fixed (μ keeps the displacement minimal).

The phase-2 matrix DᵀD + μI depends only on the mesh and the fixed set; its
sparse LDLᵀ factor (graph_ldl.py: DᵀD is the edge graph's Laplacian) is computed
once and reused across iterations and frames (the last few fixed sets' factors
are kept: a frame whose contact keeps vertices back projects twice, with two
fixed sets, and the next frame starts with the first). The products with D and
Dᵀ run over the edges, not as matrices, and all the rounds of a projection run
in one numba call (_project).
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.linalg.graph_ldl import GraphFactor, ldl_solve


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
def _project(X0, edges, rest, mu, where, Lp, Li, Lx, D, iterations, tol):
    """IsometricProjection.project's arithmetic: a copy of X0 after the rounds. Phase 1
    is _scatter_targets, phase 2 a solve with the factor (Lp, Li, Lx, D) of the free rows
    (where[v]: vertex v's row, −1 when fixed); it stops after a round that leaves every
    edge within tol of its length."""
    n, m = X0.shape[0], D.shape[0]
    X = X0.copy()
    acc = np.empty((n, 3))
    # The fixed vertices' part of DᵀD x, moved to the right-hand side (constant).
    Xf = np.zeros((n, 3))
    for v in range(n):
        if where[v] < 0:
            Xf[v] = X0[v]
    _scatter_targets(Xf, edges, np.zeros(0), acc)
    rhs0 = np.empty((m, 3))
    for v in range(n):
        r = where[v]
        if r >= 0:
            for c in range(3):
                rhs0[r, c] = mu * X0[v, c] - acc[v, c]
    y = np.empty((m, 3))
    for _ in range(iterations):
        _scatter_targets(X, edges, rest, acc)
        for v in range(n):
            r = where[v]
            if r >= 0:
                for c in range(3):
                    y[r, c] = acc[v, c] + rhs0[r, c]
        ldl_solve(Lp, Li, Lx, D, y)
        for v in range(n):
            r = where[v]
            if r >= 0:
                for c in range(3):
                    X[v, c] = y[r, c]
        if _worst_error(X, edges, rest) < tol:
            break
    return X


class IsometricProjection:
    def __init__(self, edges: np.ndarray, rest: np.ndarray, n: int, mu: float = 1e-2):
        self.edges = np.ascontiguousarray(edges, np.int64).reshape(-1, 2)
        self.rest, self.n, self.mu = np.ascontiguousarray(rest, float), n, mu
        self._factors: dict[bytes, GraphFactor] = {}      # fixed mask -> factor of its free rows

    FACTORS_KEPT = 4

    def _factor(self, fixed: np.ndarray) -> GraphFactor:
        key = fixed.tobytes()
        if key not in self._factors:
            if len(self._factors) >= self.FACTORS_KEPT:
                del self._factors[next(iter(self._factors))]       # the oldest
            self._factors[key] = GraphFactor(self.edges, self.n, np.nonzero(~fixed)[0], self.mu)
        return self._factors[key]

    def project(self, X: np.ndarray, fixed: np.ndarray, iterations: int = 4, tol: float = 1e-4) -> np.ndarray:
        """Positions with edge lengths closer to the pattern's; fixed rows unchanged.
        Stops early once every edge is within ``tol`` (relative) of its length."""
        X = np.ascontiguousarray(X, float)
        if self._worst(X) < tol:
            return X.copy()
        fac = self._factor(fixed)
        return _project(X, self.edges, self.rest, float(self.mu), fac.where, fac.Lp, fac.Li, fac.Lx, fac.D,
                        int(iterations), float(tol))

    def _worst(self, X: np.ndarray) -> float:
        return float(_worst_error(X, self.edges, self.rest)) if len(self.edges) else 0.0
