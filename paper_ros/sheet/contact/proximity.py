"""Proximity queries between non-adjacent parts of the sheet (numba):
vertex–triangle pairs closer than a distance (on a uniform spatial hash),
edge–edge pairs closer than a distance and edge–triangle crossings (sorted
boxes). self_contact.py turns the first two into barriers of the implicit
solve; the third is an invariant check and the
isometric projection's contact guard (``revert_new_crossings``).
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def closest_on_triangle(X, ip, ia, ib, ic):
    """Barycentric (u, v, w) of the point of triangle abc closest to p, all rows
    of X (Ericson 2005, 5.1.5). Rows by index, in scalars (see _segment_parameters)."""
    ab0, ab1, ab2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
    ac0, ac1, ac2 = X[ic, 0] - X[ia, 0], X[ic, 1] - X[ia, 1], X[ic, 2] - X[ia, 2]
    ap0, ap1, ap2 = X[ip, 0] - X[ia, 0], X[ip, 1] - X[ia, 1], X[ip, 2] - X[ia, 2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0 and d2 <= 0:
        return 1.0, 0.0, 0.0
    bp0, bp1, bp2 = X[ip, 0] - X[ib, 0], X[ip, 1] - X[ib, 1], X[ip, 2] - X[ib, 2]
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0 and d4 <= d3:
        return 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        v = d1 / (d1 - d3)
        return 1.0 - v, v, 0.0
    cp0, cp1, cp2 = X[ip, 0] - X[ic, 0], X[ip, 1] - X[ic, 1], X[ip, 2] - X[ic, 2]
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0 and d5 <= d6:
        return 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        w = d2 / (d2 - d6)
        return 1.0 - w, 0.0, w
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - w, w
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return 1.0 - v - w, v, w


@njit(cache=True)
def _cell_keys(X, size):
    keys = np.empty(X.shape[0], np.int64)
    for i in range(X.shape[0]):
        ix = np.int64(np.floor(X[i, 0] / size)) & 0x1FFFFF
        iy = np.int64(np.floor(X[i, 1] / size)) & 0x1FFFFF
        iz = np.int64(np.floor(X[i, 2] / size)) & 0x1FFFFF
        keys[i] = (ix << 42) | (iy << 21) | iz
    return keys


@njit(cache=True)
def find_contacts(X, X0, F, delta, cell):
    """Pairs (vertex, triangle) closer than delta, with barycentrics and the
    side sign the vertex had at X0. Returns (pairs (k, 2), bary (k, 3), side (k,)).
    In scalars: no temporary array per triangle or candidate."""
    keys = _cell_keys(X, cell)
    order = np.argsort(keys)
    sk = keys[order]
    pairs = []
    barys = []
    sides = []
    lo = np.empty(3)
    hi = np.empty(3)
    for t in range(F.shape[0]):
        ia, ib, ic = F[t, 0], F[t, 1], F[t, 2]
        for k in range(3):
            lo[k] = min(min(X[ia, k], X[ib, k]), X[ic, k]) - delta
            hi[k] = max(max(X[ia, k], X[ib, k]), X[ic, k]) + delta
        n0, n1, n2 = _cross_rows(X, ia, ib, ic)
        nn = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if nn < 1e-300:
            continue
        n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn
        m0, m1, m2 = _cross_rows(X0, ia, ib, ic)
        mm = max(np.sqrt(m0 * m0 + m1 * m1 + m2 * m2), 1e-300)
        m0, m1, m2 = m0 / mm, m1 / mm, m2 / mm
        i0, i1 = np.int64(np.floor(lo[0] / cell)), np.int64(np.floor(hi[0] / cell))
        j0, j1 = np.int64(np.floor(lo[1] / cell)), np.int64(np.floor(hi[1] / cell))
        k0, k1 = np.int64(np.floor(lo[2] / cell)), np.int64(np.floor(hi[2] / cell))
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    key = ((i & 0x1FFFFF) << 42) | ((j & 0x1FFFFF) << 21) | (k & 0x1FFFFF)
                    s = np.searchsorted(sk, key)
                    while s < sk.shape[0] and sk[s] == key:
                        v = order[s]
                        s += 1
                        if v == ia or v == ib or v == ic:
                            continue
                        dpl = (X[v, 0] - X[ia, 0]) * n0 + (X[v, 1] - X[ia, 1]) * n1 + (X[v, 2] - X[ia, 2]) * n2
                        d0 = (X0[v, 0] - X0[ia, 0]) * m0 + (X0[v, 1] - X0[ia, 1]) * m1 + (X0[v, 2] - X0[ia, 2]) * m2
                        if abs(dpl) >= delta and dpl * d0 >= 0.0:
                            continue  # far from the plane and did not cross it
                        if X[v, 0] < lo[0] or X[v, 0] > hi[0] or X[v, 1] < lo[1] or X[v, 1] > hi[1] or \
                                X[v, 2] < lo[2] or X[v, 2] > hi[2]:
                            continue
                        u, vv, w = closest_on_triangle(X, v, ia, ib, ic)
                        e0 = X[v, 0] - (u * X[ia, 0] + vv * X[ib, 0] + w * X[ic, 0])
                        e1 = X[v, 1] - (u * X[ia, 1] + vv * X[ib, 1] + w * X[ic, 1])
                        e2 = X[v, 2] - (u * X[ia, 2] + vv * X[ib, 2] + w * X[ic, 2])
                        if e0 * e0 + e1 * e1 + e2 * e2 < delta * delta or \
                                (dpl * d0 < 0.0 and u > 0 and vv > 0 and w > 0):
                            pairs.append((v, t))
                            barys.append((u, vv, w))
                            sides.append(1.0 if d0 >= 0.0 else -1.0)
    out_p = np.empty((len(pairs), 2), np.int64)
    out_b = np.empty((len(pairs), 3))
    out_s = np.empty(len(pairs))
    for i in range(len(pairs)):
        out_p[i, 0], out_p[i, 1] = pairs[i]
        out_b[i, 0], out_b[i, 1], out_b[i, 2] = barys[i]
        out_s[i] = sides[i]
    return out_p, out_b, out_s


@njit(cache=True, inline="always")
def _cross_rows(X, ia, ib, ic):
    """(X[ib] − X[ia]) × (X[ic] − X[ia]) as three scalars."""
    u0, u1, u2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
    v0, v1, v2 = X[ic, 0] - X[ia, 0], X[ic, 1] - X[ia, 1], X[ic, 2] - X[ia, 2]
    return u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0


@njit(cache=True)
def _edge_boxes(X, edges, pad):
    """Each edge's axis-aligned box grown by its pad (m,): (lo (m, 3), hi (m, 3))."""
    m = edges.shape[0]
    lo = np.empty((m, 3))
    hi = np.empty((m, 3))
    for e in range(m):
        for k in range(3):
            u, w = X[edges[e, 0], k], X[edges[e, 1], k]
            lo[e, k] = min(u, w) - pad[e]
            hi[e, k] = max(u, w) + pad[e]
    return lo, hi


@njit(cache=True, inline="always")
def _segment_parameters(X, ia, ib, ic, id_):
    """(s, t) of the closest points a + s(b − a), c + t(d − c) of the segments
    ab, cd of rows ia, ib, ic, id_ of X (Ericson 2005, 5.1.9; segments of nonzero
    length). Rows by index, in scalars: a numba array view per point costs more
    than the arithmetic (its reference count), ~4× in the contact loops."""
    a0, a1, a2 = X[ia, 0], X[ia, 1], X[ia, 2]
    c0, c1, c2 = X[ic, 0], X[ic, 1], X[ic, 2]
    u0, u1, u2 = X[ib, 0] - a0, X[ib, 1] - a1, X[ib, 2] - a2
    v0, v1, v2 = X[id_, 0] - c0, X[id_, 1] - c1, X[id_, 2] - c2
    r0, r1, r2 = a0 - c0, a1 - c1, a2 - c2
    A = u0 * u0 + u1 * u1 + u2 * u2
    E = v0 * v0 + v1 * v1 + v2 * v2
    G = v0 * r0 + v1 * r1 + v2 * r2
    C = u0 * r0 + u1 * r1 + u2 * r2
    B = u0 * v0 + u1 * v1 + u2 * v2
    den = A * E - B * B
    s = min(max((B * G - C * E) / den, 0.0), 1.0) if den > 0.0 else 0.0
    t = (B * s + G) / E
    if t < 0.0:
        t = 0.0
        s = min(max(-C / A, 0.0), 1.0)
    elif t > 1.0:
        t = 1.0
        s = min(max((B - C) / A, 0.0), 1.0)
    return s, t


@njit(cache=True, inline="always")
def closest_gap(X, ia, ib, ic, id_):
    """(s, t, w) for the segments ab, cd of rows ia, ib, ic, id_ of X: their
    closest points' parameters and w = (a + s(b − a)) − (c + t(d − c)) as three scalars."""
    s, t = _segment_parameters(X, ia, ib, ic, id_)
    return (s, t, X[ia, 0] + s * (X[ib, 0] - X[ia, 0]) - X[ic, 0] - t * (X[id_, 0] - X[ic, 0]),
            X[ia, 1] + s * (X[ib, 1] - X[ia, 1]) - X[ic, 1] - t * (X[id_, 1] - X[ic, 1]),
            X[ia, 2] + s * (X[ib, 2] - X[ia, 2]) - X[ic, 2] - t * (X[id_, 2] - X[ic, 2]))


def find_edge_contacts(X: np.ndarray, edges: np.ndarray, delta: float, sin_min: float, P3: np.ndarray,
                       pattern_min: float, grow: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """_find_edge_contacts with every pair's reach delta, or with grow (n,), each
    vertex's own reach beyond delta/2: an edge reaches delta/2 plus the larger
    grow of its ends, and two edges are paired within the sum of their reaches.
    (A crumpling sheet's fastest vertex would otherwise set one reach for all of
    it: progressive_crumple tracked ~1600 edge pairs a step, nearly all of them
    neighbours a few millimetres apart on the sheet that no step could close.)"""
    edges = np.ascontiguousarray(edges, np.int64)
    pad = np.full(len(edges), 0.5 * delta)
    if grow is not None and len(edges):
        pad += np.maximum(grow[edges[:, 0]], grow[edges[:, 1]])
    return _find_edge_contacts(X, edges, pad, sin_min, P3, pattern_min)


@njit(cache=True)
def _find_edge_contacts(X, edges, pad, sin_min, P3, pattern_min):
    """Pairs of edges closer than the sum of their pads (segment distance), not nearly parallel
    (sine of their angle above sin_min): they hold the crossings a vertex–face
    test misses, where an edge passes through a face with neither end over it.
    Edges that share a vertex are not paired, nor edges closer than pattern_min
    in the pattern (P3: pattern positions, z = 0): they touch on the flat sheet
    already (S_P's slivers put the two sides of a hinge 0.7 mm apart; a tear's
    lips, a tear gap apart, butt in the sheet's plane and would push each other
    apart at the tip). Edges a few millimetres apart in the pattern are paired
    even across one hinge: a crease folded flat and on would take them through
    each other. Returns (pairs (k, 2) of edge indices, side (k,) the sign of
    (b−a)×(d−c) · (c−a) now).

    Broad phase as find_crossings: boxes sorted by their lowest x."""
    m = edges.shape[0]
    elo, ehi = _edge_boxes(X, edges, pad)
    order = np.argsort(elo[:, 0])
    out = []
    sides = []
    for i in range(m):
        e = order[i]
        ia, ib = edges[e, 0], edges[e, 1]
        u0, u1, u2 = X[ib, 0] - X[ia, 0], X[ib, 1] - X[ia, 1], X[ib, 2] - X[ia, 2]
        A = u0 * u0 + u1 * u1 + u2 * u2
        for j in range(i + 1, m):
            f = order[j]
            if elo[f, 0] > ehi[e, 0]:
                break
            if ehi[f, 1] < elo[e, 1] or elo[f, 1] > ehi[e, 1] or ehi[f, 2] < elo[e, 2] or elo[f, 2] > ehi[e, 2]:
                continue
            ic, id_ = edges[f, 0], edges[f, 1]
            if ic == ia or ic == ib or id_ == ia or id_ == ib:
                continue
            v0, v1, v2 = X[id_, 0] - X[ic, 0], X[id_, 1] - X[ic, 1], X[id_, 2] - X[ic, 2]
            E = v0 * v0 + v1 * v1 + v2 * v2
            n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
            if n0 * n0 + n1 * n1 + n2 * n2 <= sin_min * sin_min * A * E:
                continue                        # nearly parallel: no crossing side to keep
            _, _, w0, w1, w2 = closest_gap(X, ia, ib, ic, id_)
            reach = pad[e] + pad[f]
            if w0 * w0 + w1 * w1 + w2 * w2 >= reach * reach:
                continue
            _, _, q0, q1, _ = closest_gap(P3, ia, ib, ic, id_)
            if q0 * q0 + q1 * q1 < pattern_min * pattern_min:
                continue
            r0, r1, r2 = X[ia, 0] - X[ic, 0], X[ia, 1] - X[ic, 1], X[ia, 2] - X[ic, 2]
            out.append((e, f))
            sides.append(1.0 if -(n0 * r0 + n1 * r1 + n2 * r2) >= 0.0 else -1.0)
    res = np.empty((len(out), 2), np.int64)
    side = np.empty(len(out))
    for k in range(len(out)):
        res[k, 0], res[k, 1] = out[k]
        side[k] = sides[k]
    return res, side


@njit(cache=True)
def _segment_triangle(p, q, a, b, c):
    """Parameter t in (0, 1) where segment pq crosses the interior of abc, or −1
    (Möller–Trumbore, in scalars: no temporary arrays in find_crossings' loop)."""
    d0, d1, d2 = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    e10, e11, e12 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    e20, e21, e22 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    h0, h1, h2 = d1 * e22 - d2 * e21, d2 * e20 - d0 * e22, d0 * e21 - d1 * e20      # d × e2
    det = e10 * h0 + e11 * h1 + e12 * h2
    if abs(det) < 1e-24:
        return -1.0
    f = 1.0 / det
    s0, s1, s2 = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    u = f * (s0 * h0 + s1 * h1 + s2 * h2)
    if u <= 0.0 or u >= 1.0:
        return -1.0
    q0, q1, q2 = s1 * e12 - s2 * e11, s2 * e10 - s0 * e12, s0 * e11 - s1 * e10     # s × e1
    v = f * (d0 * q0 + d1 * q1 + d2 * q2)
    if v <= 0.0 or u + v >= 1.0:
        return -1.0
    t = f * (e20 * q0 + e21 * q1 + e22 * q2)
    if t <= 0.0 or t >= 1.0:
        return -1.0
    return t


@njit(cache=True, inline="always")
def _normal(a, b, c):
    """(b − a) × (c − a), unnormalised."""
    return ((b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
            (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


@njit(cache=True, inline="always")
def _pierces(q0, q1, a, b, c, nx, ny, nz):
    """Narrow phase: does segment q0–q1 pierce triangle abc (normal n)?"""
    s0 = (q0[0] - a[0]) * nx + (q0[1] - a[1]) * ny + (q0[2] - a[2]) * nz
    s1 = (q1[0] - a[0]) * nx + (q1[1] - a[1]) * ny + (q1[2] - a[2]) * nz
    if s0 * s1 >= 0.0:
        return False  # both ends on one side of the plane: no crossing
    return _segment_triangle(q0, q1, a, b, c) > 0.0


@njit(cache=True)
def find_crossings(X, F, edges):
    """(edge, triangle) pairs where a mesh edge pierces a non-adjacent triangle, by
    triangle, then by the edges' order below.

    Broad phase: the edges' boxes sorted by their lowest x. A triangle scans the
    edges that start before its box ends and, of the short ones (x-extent up to
    twice the median), only those that start at most that extent before its box
    does: the others end before it. S_G's rulings span the sheet, so the long
    edges (and a spatial hash's cells) would have to be scanned whole anyway."""
    m = edges.shape[0]
    elo, ehi = _edge_boxes(X, edges, np.zeros(m))
    span = ehi[:, 0] - elo[:, 0]
    reach = 2.0 * np.median(span) if m else 0.0
    short = span <= reach
    order = np.argsort(elo[:, 0])
    s_idx = order[short[order]]                  # the short edges, by lowest x
    l_idx = order[~short[order]]                 # the long ones, by lowest x
    xs_s = elo[s_idx, 0]
    xs_l = elo[l_idx, 0]
    out = []
    for t in range(F.shape[0]):
        ia, ib, ic = F[t, 0], F[t, 1], F[t, 2]
        a, b, c = X[ia], X[ib], X[ic]
        lo0, hi0 = min(a[0], b[0], c[0]), max(a[0], b[0], c[0])
        lo1, hi1 = min(a[1], b[1], c[1]), max(a[1], b[1], c[1])
        lo2, hi2 = min(a[2], b[2], c[2]), max(a[2], b[2], c[2])
        nx, ny, nz = _normal(a, b, c)
        for group in range(2):
            idx = s_idx if group == 0 else l_idx
            xs = xs_s if group == 0 else xs_l
            # a short edge that starts more than `reach` before lo0 ends before it (a
            # margin over the rounding of span: the scan may only take in more)
            first = np.searchsorted(xs, lo0 - reach * (1.0 + 1e-9) - 1e-12, side="left") if group == 0 else 0
            for k in range(first, np.searchsorted(xs, hi0, side="right")):
                e = idx[k]
                if ehi[e, 0] < lo0 or ehi[e, 1] < lo1 or elo[e, 1] > hi1 or ehi[e, 2] < lo2 or elo[e, 2] > hi2:
                    continue
                p0, p1 = edges[e, 0], edges[e, 1]
                if p0 == ia or p0 == ib or p0 == ic or p1 == ia or p1 == ib or p1 == ic:
                    continue
                if _pierces(X[p0], X[p1], a, b, c, nx, ny, nz):
                    out.append((e, t))
    res = np.empty((len(out), 2), np.int64)
    for i in range(len(out)):
        res[i, 0], res[i, 1] = out[i]
    return res


@njit(cache=True)
def crossing_pairs(X, F, edges, pairs):
    """For each (edge, triangle) of pairs: would find_crossings(X, F, edges) list it?
    The same tests in the same arithmetic (boxes, shared vertices, the plane's sides,
    Möller–Trumbore), for these pairs only."""
    out = np.zeros(pairs.shape[0], np.bool_)
    for k in range(pairs.shape[0]):
        e, t = pairs[k, 0], pairs[k, 1]
        ia, ib, ic = F[t, 0], F[t, 1], F[t, 2]
        p0, p1 = edges[e, 0], edges[e, 1]
        if p0 == ia or p0 == ib or p0 == ic or p1 == ia or p1 == ib or p1 == ic:
            continue
        a, b, c, q0, q1 = X[ia], X[ib], X[ic], X[p0], X[p1]
        inside = True
        for i in range(3):
            lo, hi = min(a[i], b[i], c[i]), max(a[i], b[i], c[i])
            if max(q0[i], q1[i]) < lo or min(q0[i], q1[i]) > hi:
                inside = False
        if inside:
            nx, ny, nz = _normal(a, b, c)
            out[k] = _pierces(q0, q1, a, b, c, nx, ny, nz)
    return out


def revert_new_crossings(X0: np.ndarray, X1: np.ndarray, F: np.ndarray, edges: np.ndarray,
                         memo: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """X1 (a geometric move of X0: the isometric projection) with the vertices of every
    edge–triangle crossing that X0 does not have put back at X0, round after round
    until none is new. Each round puts back at least one vertex (a crossing among
    put-back vertices only is one of X0's), so it ends. Returns (X, the (n,) mask put back).
    ``memo``: a dict kept by a caller that asks again about the same X0 (which of the
    pairs asked about so far X0 has: only the pairs X has are ever tested on X0)."""
    F = np.ascontiguousarray(F, np.int64)
    edges = np.ascontiguousarray(edges, np.int64)
    X = np.array(X1, float)
    back = np.zeros(len(X), np.bool_)
    now = find_crossings(X, F, edges)
    if not len(now):                          # nearly always: nothing to compare with X0
        return X, back
    old = {} if memo is None else memo.setdefault("old", {})
    X0 = np.ascontiguousarray(X0, float)
    while True:
        pairs = list(map(tuple, now.tolist()))
        ask = [p for p in pairs if p not in old]
        if ask:
            old.update(zip(ask, crossing_pairs(X0, F, edges, np.array(ask, np.int64)).tolist()))
        new = [p for p in pairs if not old[p]]
        if not new:
            return X, back
        e, t = np.array(new, np.int64).T
        back[edges[e].ravel()] = True
        back[F[t].ravel()] = True
        X[back] = X0[back]
        now = find_crossings(X, F, edges)
