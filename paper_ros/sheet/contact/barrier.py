"""Self-contact inside the implicit solve: vertex–face and edge–edge barriers (numba).

At the start of a step every vertex whose projection falls inside a
non-adjacent triangle, within ``radius`` of its plane, is paired with it, and
every two edges sharing no vertex, millimetres apart in the pattern, within
``radius`` (an edge passing through a face with neither end
over it, which no vertex–face pair sees). Each pair is a stencil of four
vertices: a vertex–face pair (a, b, c, p) with the signed plane distance
d = s · N·(p − a)/|N|, N = (b−a)×(c−a); an edge–edge pair (a, b, c, d) with
the segments' distance, signed s · N·(c − a)/|N|, N = (b−a)×(d−c), where
both closest points are inside (``_edge_distance_gradient``); s the side at
the step start. d enters the incremental potential through the same log
barrier as the table (log_barrier), so the line search can never
take the pair through each other. Gradient exact; Hessian
Gauss–Newton b''(d) ∇d ∇dᵀ: rank one per pair, coupling the vertex with
the face's corners, which may lie anywhere in the factor's order. So the
solver keeps it as its factors u = √b''·∇d (``contact_rank_one``) and
adds them to the sparse factorisation by the Woodbury identity
(integrator.py), one back-substitution per pair. ``contact_terms`` with
``blocks_on`` instead adds only each vertex's 3×3 diagonal block (PSD too,
and within the factor's pattern): cheaper, but it stiffens the pair against
moving together, and a torn flap that carries its contact along converges
linearly. The solver keeps the blocks where more pairs touch than
``ImplicitEuler.RANK_ONE_MAX`` (a crumpled ball), where the back-substitutions
would cost more than the iterations they save.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from paper_ros.sheet.contact.proximity import closest_gap, find_contacts, find_edge_contacts

VERTEX_FACE, EDGE_EDGE = 0, 1
EDGE_SIN_MIN = 0.1       # edges closer to parallel than ~6° are left to the vertex–face pairs
EDGE_PATTERN_MIN = 4.0   # edges closer in the pattern than this many contact thicknesses are not paired
                         # (a hinge's sliver sides, a tear's lips; Sheet passes it)
EDGE_SIN_OFF = 1e-6      # a pair turned parallel has no crossing side: its distance is unsigned


@njit(cache=True)
def log_barrier(d, dhat, kappa):
    """(b, b', b'') of the IPC log barrier at distance d > 0 (inf at or below 0, 0 from
    dhat on): b = −κ (d − d̂)² ln(d/d̂). The table's and every self-contact pair's."""
    if d >= dhat:
        return 0.0, 0.0, 0.0
    if d <= 0.0:
        return np.inf, 0.0, 0.0
    r = d - dhat
    lg = np.log(d / dhat)
    return (-kappa * r * r * lg, -kappa * (2.0 * r * lg + r * r / d),
            -kappa * (2.0 * lg + 4.0 * r / d - r * r / (d * d)))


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


def contact_pairs(X0: np.ndarray, F: np.ndarray, edges: np.ndarray | None, radius: float, cell: float,
                  P: np.ndarray | None = None, pattern_min: float = 0.0,
                  edge_grow: tuple[float, np.ndarray] | None = None) -> Contacts:
    """The vertex–face pairs within radius, then the edge–edge pairs (none without
    ``edges``; P the pattern positions, with them: edges closer than pattern_min there
    are not paired), tracked for this step. The edge pairs are within radius too, or,
    with edge_grow = (delta, grow), within find_edge_contacts' per-vertex reach."""
    pairs, bary, side = find_contacts(X0, X0, F, radius, cell)
    f = np.ascontiguousarray
    vf, side = _face_pairs(f(X0, float), f(F, np.int64), f(pairs, np.int64).reshape(-1, 2),
                           f(bary, float).reshape(-1, 3), f(side, float).reshape(-1), 1e-3 * radius)
    ee, es = np.zeros((0, 4), np.int64), np.zeros(0)
    if edges is not None:
        edges = np.ascontiguousarray(edges, np.int64)
        P3 = np.zeros((len(X0), 3))
        P3[:, :2] = P
        delta, grow = (radius, None) if edge_grow is None else edge_grow
        ep, es = find_edge_contacts(X0, edges, delta, EDGE_SIN_MIN, P3, pattern_min, grow)
        ee = np.ascontiguousarray(np.c_[edges[ep[:, 0]], edges[ep[:, 1]]].astype(np.int64).reshape(-1, 4))
        # not already (nearly) touching: the barrier is infinite at 0, as for the faces above
        apart = pair_distances(X0, ee, np.full(len(ee), EDGE_EDGE, np.int64), es) > 1e-3 * radius
        ee, es = ee[apart], es[apart]
    quads = np.concatenate([vf, ee]).astype(np.int64)      # (np.r_ costs ~10 µs a call: every frame)
    kinds = np.full(len(quads), EDGE_EDGE, np.int64)
    kinds[:len(vf)] = VERTEX_FACE
    return Contacts(quads, np.concatenate([side, es]).astype(float), kinds)


@njit(cache=True)
def _face_pairs(X, F, pairs, bary, side, d_min):
    """The vertex–face pairs to track, as stencils (a, b, c, p) with their sides: those
    whose vertex projects inside the face (barycentrics > 1e-6) and is not already
    (nearly) in its plane (distance > d_min: the barrier is infinite there)."""
    k = pairs.shape[0]
    quads = np.empty((k, 4), np.int64)
    sides = np.empty(k)
    m = 0
    for r in range(k):
        if not (bary[r, 0] > 1e-6 and bary[r, 1] > 1e-6 and bary[r, 2] > 1e-6):
            continue
        ia, ib, ic, ip = F[pairs[r, 1], 0], F[pairs[r, 1], 1], F[pairs[r, 1], 2], pairs[r, 0]
        u0, u1, u2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
        v0, v1, v2 = X[ic, 0] - X[ia, 0], X[ic, 1] - X[ia, 1], X[ic, 2] - X[ia, 2]
        n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        q0, q1, q2 = X[ip, 0] - X[ia, 0], X[ip, 1] - X[ia, 1], X[ip, 2] - X[ia, 2]
        d = abs(n0 * q0 + n1 * q1 + n2 * q2) / max(np.sqrt(n0 * n0 + n1 * n1 + n2 * n2), 1e-300)
        if d > d_min:
            quads[m, 0], quads[m, 1], quads[m, 2], quads[m, 3] = ia, ib, ic, ip
            sides[m] = side[r]
            m += 1
    return quads[:m].copy(), sides[:m].copy()


@njit(cache=True, inline="always")
def _plane_distance_gradient(X, ip, ia, ib, ic, s, g):
    """d and ∂d/∂(a, b, c, p) into g (4, 3), for the rows ip, ia, ib, ic of X. In
    scalars, rows by index: no temporary arrays or views for the hundreds of
    pairs a crumpled sheet tracks."""
    ba0, ba1, ba2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
    ca0, ca1, ca2 = X[ic, 0] - X[ia, 0], X[ic, 1] - X[ia, 1], X[ic, 2] - X[ia, 2]
    pa0, pa1, pa2 = X[ip, 0] - X[ia, 0], X[ip, 1] - X[ia, 1], X[ip, 2] - X[ia, 2]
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


@njit(cache=True, inline="always")
def _edge_distance_gradient(X, ia, ib, ic, id_, side, g):
    """Distance of segments ab and cd (rows ia, ib, ic, id_ of X), and its gradient
    in (a, b, c, d) into g (4, 3).

    |w|, w = P − Q between the closest points P = a + s(b − a), Q = c + t(d − c);
    its gradient by the envelope theorem (s, t minimise |w| over [0, 1]², a box
    that does not move): ∂a = (1 − s)ŵ, ∂b = sŵ, ∂c = −(1 − t)ŵ, ∂d = −tŵ. Where
    both closest points are inside (the only place edges can pass through each
    other) it is signed: side · (b − a)×(d − c) · (Q − P) / |…|, the pair's
    side at the step start making it positive, so a crossing is an infinite
    barrier as for the vertex–face pairs. Past an end it is the unsigned
    point–segment or point–point distance: edges that slide past each other's
    ends are not held by lines that meet beyond them."""
    s, t, w0, w1, w2 = closest_gap(X, ia, ib, ic, id_)
    dist = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    sign = 1.0
    if 0.0 < s < 1.0 and 0.0 < t < 1.0:
        u0, u1, u2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
        v0, v1, v2 = X[id_, 0] - X[ic, 0], X[id_, 1] - X[ic, 1], X[id_, 2] - X[ic, 2]
        N0, N1, N2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        n2 = N0 * N0 + N1 * N1 + N2 * N2
        if n2 > EDGE_SIN_OFF * EDGE_SIN_OFF * (u0 * u0 + u1 * u1 + u2 * u2) * (v0 * v0 + v1 * v1 + v2 * v2) \
                and side * (N0 * w0 + N1 * w1 + N2 * w2) > 0.0:     # Q − P = −w against N·side: crossed
            sign = -1.0
    if dist <= 0.0:
        for i in range(4):
            for k in range(3):
                g[i, k] = 0.0
        return 0.0
    h0, h1, h2 = sign * w0 / dist, sign * w1 / dist, sign * w2 / dist
    g[0, 0], g[0, 1], g[0, 2] = (1.0 - s) * h0, (1.0 - s) * h1, (1.0 - s) * h2
    g[1, 0], g[1, 1], g[1, 2] = s * h0, s * h1, s * h2
    g[2, 0], g[2, 1], g[2, 2] = -(1.0 - t) * h0, -(1.0 - t) * h1, -(1.0 - t) * h2
    g[3, 0], g[3, 1], g[3, 2] = -t * h0, -t * h1, -t * h2
    return sign * dist


@njit(cache=True, inline="always")
def _distance_gradient(X, quads, k, kind, s, g):
    """Stencil k's signed distance, its gradient in its vertices into g (4, 3)."""
    if kind == 0:
        return _plane_distance_gradient(X, quads[k, 3], quads[k, 0], quads[k, 1], quads[k, 2], s, g)
    return _edge_distance_gradient(X, quads[k, 0], quads[k, 1], quads[k, 2], quads[k, 3], s, g)


@njit(cache=True)
def contact_rank_one(X, quads, kinds, side, dhat, kappa, held, idx, val):
    """The Gauss–Newton Hessian of each touching pair as its factor u = √b''·∇d:
    stencil vertices into idx (k, 4) (−1 where held) and values into val (k, 4, 3).
    Returns the number of pairs written (those within d̂)."""
    g = np.empty((4, 3))
    m = 0
    for k in range(quads.shape[0]):
        d = _distance_gradient(X, quads, k, kinds[k], side[k], g)
        b, db, ddb = log_barrier(d, dhat, kappa)
        if b == 0.0 or not np.isfinite(b) or ddb <= 0.0:
            continue
        r = np.sqrt(ddb)
        for a in range(4):
            v = quads[k, a]
            idx[m, a] = -1 if held[v] else v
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
        d = _distance_gradient(X, quads, k, kinds[k], side[k], g)
        b, db, ddb = log_barrier(d, dhat, kappa)
        if b == 0.0:
            continue
        if not np.isfinite(b):
            return np.inf
        energy += b
        for a in range(4):
            v = quads[k, a]
            if held[v]:
                continue
            for i in range(3):
                grad[v, i] += db * g[a, i]
            if want_hessian and blocks_on:
                for i in range(3):
                    for j in range(3):
                        blocks[v, i, j] += ddb * g[a, i] * g[a, j]
    return energy


@njit(cache=True)
def pair_distances(X, quads, kinds, side):
    """Signed distance of every tracked pair at positions X."""
    out = np.empty(quads.shape[0])
    g = np.empty((4, 3))
    for k in range(quads.shape[0]):
        out[k] = _distance_gradient(X, quads, k, kinds[k], side[k], g)
    return out
