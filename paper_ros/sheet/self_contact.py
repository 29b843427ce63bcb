"""Self-contact inside the implicit solve: a vertex–face plane barrier (numba).

At the start of a step every vertex whose projection falls inside a
non-adjacent triangle, within ``radius`` of its plane, is paired with it; the
pair's signed plane distance d = s · N·(p − a)/|N| (N = (b−a)×(c−a), s the
side at the step start) enters the incremental potential through the same
log barrier as the table (assembly.table_barrier), so the line search can
never take the vertex through that triangle. Gradient exact; Hessian
Gauss–Newton b''(d) ∇d ∇dᵀ: rank one per pair, coupling the vertex with
the face's corners, which may lie anywhere in S_P's banded order. So the
solver keeps it as its factors u = √b''·∇d (``contact_rank_one``) and
adds them to the banded factorisation by the Woodbury identity
(integrator.py), one back-substitution per pair. ``contact_terms`` with
``blocks_on`` instead adds only each vertex's 3×3 diagonal block (PSD too,
and banded): cheaper, but it stiffens the pair against moving together, and
a torn flap that carries its contact along converged linearly (NOTES,
session 9). The solver keeps the blocks where more pairs touch than
``ImplicitEuler.RANK_ONE_MAX`` (a crumpled ball), where the back-substitutions
would cost more than the iterations they save.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.sheet.assembly import table_barrier
from paper_ros.sheet.self_collision import find_contacts


def contact_pairs(X0: np.ndarray, F: np.ndarray, radius: float, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """(pairs (k, 2) [vertex, triangle], side (k,)) tracked for this step."""
    pairs, bary, side = find_contacts(X0, X0, F, radius, cell)
    inside = np.all(bary > 1e-6, axis=1)
    # Not already (nearly) in the face's plane: the barrier is infinite there.
    if len(pairs):
        a, b, c = X0[F[pairs[:, 1], 0]], X0[F[pairs[:, 1], 1]], X0[F[pairs[:, 1], 2]]
        n = np.cross(b - a, c - a)
        d = np.abs(np.einsum("ij,ij->i", n, X0[pairs[:, 0]] - a)) / np.maximum(np.linalg.norm(n, axis=1), 1e-300)
        inside &= d > 1e-3 * radius
    return np.ascontiguousarray(pairs[inside]), np.ascontiguousarray(side[inside])


@njit(cache=True)
def _plane_distance_gradient(p, a, b, c, s, g):
    """d and ∂d/∂(a, b, c, p) into g (4, 3). In scalars: no temporary arrays for
    the hundreds of pairs a crumpled sheet tracks."""
    ba0, ba1, ba2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ca0, ca1, ca2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    pa0, pa1, pa2 = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    N0, N1, N2 = ba1 * ca2 - ba2 * ca1, ba2 * ca0 - ba0 * ca2, ba0 * ca1 - ba1 * ca0      # ba × ca
    nN = np.sqrt(N0 * N0 + N1 * N1 + N2 * N2)
    D = N0 * pa0 + N1 * pa1 + N2 * pa2
    b0, b1, b2 = ca1 * pa2 - ca2 * pa1, ca2 * pa0 - ca0 * pa2, ca0 * pa1 - ca1 * pa0      # ∂D/∂b = ca × pa
    c0, c1, c2 = pa1 * ba2 - pa2 * ba1, pa2 * ba0 - pa0 * ba2, pa0 * ba1 - pa1 * ba0      # ∂D/∂c = pa × ba
    h0, h1, h2 = N0 / nN, N1 / nN, N2 / nN
    nb0, nb1, nb2 = ca1 * h2 - ca2 * h1, ca2 * h0 - ca0 * h2, ca0 * h1 - ca1 * h0         # ca × N̂
    nc0, nc1, nc2 = h1 * ba2 - h2 * ba1, h2 * ba0 - h0 * ba2, h0 * ba1 - h1 * ba0         # N̂ × ba
    n2 = nN * nN
    g[1, 0], g[1, 1], g[1, 2] = s * (b0 / nN - D * nb0 / n2), s * (b1 / nN - D * nb1 / n2), s * (b2 / nN - D * nb2 / n2)
    g[2, 0], g[2, 1], g[2, 2] = s * (c0 / nN - D * nc0 / n2), s * (c1 / nN - D * nc1 / n2), s * (c2 / nN - D * nc2 / n2)
    g[3, 0], g[3, 1], g[3, 2] = s * N0 / nN, s * N1 / nN, s * N2 / nN
    for i in range(3):
        g[0, i] = -(g[1, i] + g[2, i] + g[3, i])
    return s * D / nN


@njit(cache=True)
def contact_rank_one(X, F, pairs, side, dhat, kappa, held, idx, val):
    """The Gauss–Newton Hessian of each touching pair as its factor u = √b''·∇d:
    corner vertices into idx (k, 4) (−1 where held) and values into val (k, 4, 3).
    Returns the number of pairs written (those within d̂)."""
    g = np.empty((4, 3))
    m = 0
    for k in range(pairs.shape[0]):
        v, t = pairs[k, 0], pairs[k, 1]
        ids = (F[t, 0], F[t, 1], F[t, 2], v)
        d = _plane_distance_gradient(X[v], X[ids[0]], X[ids[1]], X[ids[2]], side[k], g)
        b, db, ddb = table_barrier(d, dhat, kappa)
        if b == 0.0 or not np.isfinite(b) or ddb <= 0.0:
            continue
        r = np.sqrt(ddb)
        for a in range(4):
            idx[m, a] = -1 if held[ids[a]] else ids[a]
            for i in range(3):
                val[m, a, i] = r * g[a, i]
        m += 1
    return m


@njit(cache=True)
def contact_terms(X, F, pairs, side, dhat, kappa, held, want_hessian, grad, blocks, blocks_on=True):
    """Add the barrier's energy (returned), gradient (into grad (n, 3)) and,
    with ``blocks_on``, per-vertex 3×3 Hessian blocks (into blocks (n, 3, 3))."""
    energy = 0.0
    g = np.empty((4, 3))
    for k in range(pairs.shape[0]):
        v, t = pairs[k, 0], pairs[k, 1]
        ids = (F[t, 0], F[t, 1], F[t, 2], v)
        d = _plane_distance_gradient(X[v], X[ids[0]], X[ids[1]], X[ids[2]], side[k], g)
        b, db, ddb = table_barrier(d, dhat, kappa)
        if b == 0.0:
            continue
        if not np.isfinite(b):
            return np.inf
        energy += b
        for a in range(4):
            if held[ids[a]]:
                continue
            for i in range(3):
                grad[ids[a], i] += db * g[a, i]
            if want_hessian and blocks_on:
                for i in range(3):
                    for j in range(3):
                        blocks[ids[a], i, j] += ddb * g[a, i] * g[a, j]
    return energy


@njit(cache=True)
def pair_distances(X, F, pairs, side):
    """Signed plane distance of every tracked pair at positions X."""
    out = np.empty(pairs.shape[0])
    g = np.empty((4, 3))
    for k in range(pairs.shape[0]):
        v, t = pairs[k, 0], pairs[k, 1]
        out[k] = _plane_distance_gradient(X[v], X[F[t, 0]], X[F[t, 1]], X[F[t, 2]], side[k], g)
    return out
