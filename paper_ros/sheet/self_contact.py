"""Self-contact inside the implicit solve: vertex–face and edge–edge barriers (numba).

At the start of a step every vertex whose projection falls inside a
non-adjacent triangle, within ``radius`` of its plane, is paired with it, and
every two edges neither sharing a vertex nor joined by one (the sides of a
hinge) whose closest points lie inside both and within ``radius`` (an edge passing through a face with neither end over it,
which no vertex–face pair sees). Each pair is a stencil of four vertices: a
vertex–face pair (a, b, c, p) with the signed plane distance
d = s · N·(p − a)/|N|, N = (b−a)×(c−a); an edge–edge pair (a, b, c, d) with
the signed line distance d = s · N·(c − a)/|N|, N = (b−a)×(d−c); s the side
at the step start. d enters the incremental potential through the same log
barrier as the table (assembly.table_barrier), so the line search can never
take the pair through each other. Gradient exact; Hessian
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

from typing import NamedTuple

import numpy as np
from numba import njit

from paper_ros.sheet.assembly import table_barrier
from paper_ros.sheet.self_collision import find_contacts, find_edge_contacts, vertex_neighbours

VERTEX_FACE, EDGE_EDGE = 0, 1
EDGE_SIN_MIN = 0.1       # edges closer to parallel than ~6° are left to the vertex–face pairs
EDGE_SIN_OFF = 1e-6      # ... and a pair turned parallel during the step lets go (letting go
                         # at 0.05 cost cylinder_second_bend 12.6 → 20.1 Newton iterations a frame)


class Contacts(NamedTuple):
    """Pairs tracked for one step: quads (k, 4) their stencils' vertices
    (a, b, c, p) or (a, b, c, d), sides (k,) ±1, kinds (k,) VERTEX_FACE or EDGE_EDGE."""
    quads: np.ndarray
    sides: np.ndarray
    kinds: np.ndarray

    @staticmethod
    def none() -> "Contacts":
        return Contacts(np.zeros((0, 4), np.int64), np.zeros(0), np.zeros(0, np.int64))

    def subset(self, keep: np.ndarray) -> "Contacts":
        return Contacts(np.ascontiguousarray(self.quads[keep]), np.ascontiguousarray(self.sides[keep]),
                        np.ascontiguousarray(self.kinds[keep]))

    def __len__(self) -> int:
        return len(self.quads)


def contact_pairs(X0: np.ndarray, F: np.ndarray, edges: np.ndarray | None, radius: float, cell: float) -> Contacts:
    """The vertex–face pairs, then the edge–edge pairs (none without ``edges``), tracked for this step."""
    pairs, bary, side = find_contacts(X0, X0, F, radius, cell)
    inside = np.all(bary > 1e-6, axis=1)
    # Not already (nearly) in the face's plane: the barrier is infinite there.
    if len(pairs):
        a, b, c = X0[F[pairs[:, 1], 0]], X0[F[pairs[:, 1], 1]], X0[F[pairs[:, 1], 2]]
        n = np.cross(b - a, c - a)
        d = np.abs(np.einsum("ij,ij->i", n, X0[pairs[:, 0]] - a)) / np.maximum(np.linalg.norm(n, axis=1), 1e-300)
        inside &= d > 1e-3 * radius
    pairs, side = pairs[inside], side[inside]
    vf = np.c_[F[pairs[:, 1]], pairs[:, 0]].astype(np.int64)
    if edges is None:
        return Contacts(np.ascontiguousarray(vf, np.int64).reshape(-1, 4), np.ascontiguousarray(side, float),
                        np.zeros(len(vf), np.int64))
    edges = np.ascontiguousarray(edges, np.int64)
    ep, es = find_edge_contacts(X0, edges, radius, EDGE_SIN_MIN, *vertex_neighbours(edges, len(X0)))
    ee = np.c_[edges[ep[:, 0]], edges[ep[:, 1]]].astype(np.int64).reshape(-1, 4)
    quads = np.ascontiguousarray(np.r_[vf.reshape(-1, 4), ee])
    kinds = np.r_[np.full(len(vf), VERTEX_FACE), np.full(len(ee), EDGE_EDGE)].astype(np.int64)
    sides = np.ascontiguousarray(np.r_[side, es], float)
    if len(ee):
        d = pair_distances(X0, quads, kinds, sides)
        keep = (kinds == VERTEX_FACE) | (d > 1e-3 * radius)
        return Contacts(quads, sides, kinds).subset(keep)
    return Contacts(quads, sides, kinds)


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
def _line_distance_gradient(a, b, c, d, s, g):
    """Signed distance of lines ab and cd along N = u × v (u = b − a, v = d − c,
    w = c − a): s·N·w/|N|, and its gradient in (a, b, c, d) into g (4, 3).
    ∂(N·w)/∂u = v × w, ∂/∂v = w × u, ∂/∂w = N; ∂|N|/∂u = v × N̂, ∂|N|/∂v = N̂ × u.
    Lines turned parallel during the step (sine under EDGE_SIN_OFF) have no common
    normal: they give a far distance and no force."""
    u0, u1, u2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    v0, v1, v2 = d[0] - c[0], d[1] - c[1], d[2] - c[2]
    w0, w1, w2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    N0, N1, N2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    n2 = N0 * N0 + N1 * N1 + N2 * N2
    if n2 <= EDGE_SIN_OFF * EDGE_SIN_OFF * (u0 * u0 + u1 * u1 + u2 * u2) * (v0 * v0 + v1 * v1 + v2 * v2):
        for i in range(4):
            for k in range(3):
                g[i, k] = 0.0
        return 1.0
    nN = np.sqrt(n2)
    D = N0 * w0 + N1 * w1 + N2 * w2
    h0, h1, h2 = N0 / nN, N1 / nN, N2 / nN
    du0, du1, du2 = v1 * w2 - v2 * w1, v2 * w0 - v0 * w2, v0 * w1 - v1 * w0           # v × w
    dv0, dv1, dv2 = w1 * u2 - w2 * u1, w2 * u0 - w0 * u2, w0 * u1 - w1 * u0           # w × u
    nu0, nu1, nu2 = v1 * h2 - v2 * h1, v2 * h0 - v0 * h2, v0 * h1 - v1 * h0           # v × N̂
    nv0, nv1, nv2 = h1 * u2 - h2 * u1, h2 * u0 - h0 * u2, h0 * u1 - h1 * u0           # N̂ × u
    gu0, gu1, gu2 = s * (du0 / nN - D * nu0 / n2), s * (du1 / nN - D * nu1 / n2), s * (du2 / nN - D * nu2 / n2)
    gv0, gv1, gv2 = s * (dv0 / nN - D * nv0 / n2), s * (dv1 / nN - D * nv1 / n2), s * (dv2 / nN - D * nv2 / n2)
    gw0, gw1, gw2 = s * h0, s * h1, s * h2
    g[0, 0], g[0, 1], g[0, 2] = -gu0 - gw0, -gu1 - gw1, -gu2 - gw2
    g[1, 0], g[1, 1], g[1, 2] = gu0, gu1, gu2
    g[2, 0], g[2, 1], g[2, 2] = gw0 - gv0, gw1 - gv1, gw2 - gv2
    g[3, 0], g[3, 1], g[3, 2] = gv0, gv1, gv2
    return s * D / nN


@njit(cache=True)
def _distance_gradient(X, q, kind, s, g):
    """The stencil's signed distance, its gradient in q's vertices into g (4, 3)."""
    if kind == 0:
        return _plane_distance_gradient(X[q[3]], X[q[0]], X[q[1]], X[q[2]], s, g)
    return _line_distance_gradient(X[q[0]], X[q[1]], X[q[2]], X[q[3]], s, g)


@njit(cache=True)
def contact_rank_one(X, quads, kinds, side, dhat, kappa, held, idx, val):
    """The Gauss–Newton Hessian of each touching pair as its factor u = √b''·∇d:
    stencil vertices into idx (k, 4) (−1 where held) and values into val (k, 4, 3).
    Returns the number of pairs written (those within d̂)."""
    g = np.empty((4, 3))
    m = 0
    for k in range(quads.shape[0]):
        q = quads[k]
        d = _distance_gradient(X, q, kinds[k], side[k], g)
        b, db, ddb = table_barrier(d, dhat, kappa)
        if b == 0.0 or not np.isfinite(b) or ddb <= 0.0:
            continue
        r = np.sqrt(ddb)
        for a in range(4):
            idx[m, a] = -1 if held[q[a]] else q[a]
            for i in range(3):
                val[m, a, i] = r * g[a, i]
        m += 1
    return m


@njit(cache=True)
def contact_terms(X, quads, kinds, side, dhat, kappa, held, want_hessian, grad, blocks, blocks_on=True):
    """Add the barrier's energy (returned), gradient (into grad (n, 3)) and,
    with ``blocks_on``, per-vertex 3×3 Hessian blocks (into blocks (n, 3, 3))."""
    energy = 0.0
    g = np.empty((4, 3))
    for k in range(quads.shape[0]):
        q = quads[k]
        d = _distance_gradient(X, q, kinds[k], side[k], g)
        b, db, ddb = table_barrier(d, dhat, kappa)
        if b == 0.0:
            continue
        if not np.isfinite(b):
            return np.inf
        energy += b
        for a in range(4):
            if held[q[a]]:
                continue
            for i in range(3):
                grad[q[a], i] += db * g[a, i]
            if want_hessian and blocks_on:
                for i in range(3):
                    for j in range(3):
                        blocks[q[a], i, j] += ddb * g[a, i] * g[a, j]
    return energy


@njit(cache=True)
def pair_distances(X, quads, kinds, side):
    """Signed distance of every tracked pair at positions X."""
    out = np.empty(quads.shape[0])
    g = np.empty((4, 3))
    for k in range(quads.shape[0]):
        out[k] = _distance_gradient(X, quads[k], kinds[k], side[k], g)
    return out
