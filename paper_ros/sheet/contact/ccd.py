"""Continuous collision check of a linear motion of the sheet (numba).

``safe_fraction(X, D, F, edges, R)`` is the largest α ≤ 1 such that moving
every vertex from X to X + αD takes no vertex through a triangle and no edge
through another edge: each pair whose swept boxes overlap keeps ``keep(d_R)``
along the whole motion, d_R its distance in the reference state R (the
implicit step's start, so that the Newton iterations of one step share one
allowance): ``KEEP``·d_R, but at least ``FLOOR`` (a pair that starts a step
farther than that never comes closer), and 0.9·d_R for a pair already under it
(a layer pushed by a handle against another closes on it by a tenth of the
gap a step, not to nothing); never more than 0.9 of its distance now.

Per pair it is additive conservative advancement (ACCD, Li et al. 2021,
"Codimensional incremental potential contact"): the stencil's displacements
taken relative to their mean, l = |Δp| + max|Δcorner| (vertex–triangle) or
max|Δ first edge| + max|Δ second edge| (edge–edge) bounds how fast the
distance can fall per unit of α, so advancing by (d − d_keep)/l from a point
where the distance is d cannot reach d_keep; the distance is then measured
again and the advance repeated. The relative displacements make a rigid
motion of a stencil free (a sheet sliding over the table in its plane).
A pair touching in the reference state (closer than ``D_MIN``: doubled
vertices in one place) is not checked: no distance kept can hold it apart. A
pair pressed together with no barrier between them (an edge pair without
``edge_contact``) creeps down to it in time and may then cross
(docs/limits.md).

Broad phase: the swept boxes (start and end position, no inflation) sorted
by their lowest x, as proximity.find_crossings does.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.sheet.contact.proximity import closest_gap, closest_on_triangle

KEEP = 0.1          # the fraction of a pair's starting distance the motion keeps
FLOOR = 1e-5        # m, ... and at least this (a fiftieth of the default contact thickness)
D_MIN = 1e-9        # m: pairs closer than this in the reference state are touching, not checked
ADVANCES = 64       # advancement rounds per pair before it settles for the α reached


@njit(cache=True, inline="always")
def _point_triangle_distance(X, ip, ia, ib, ic):
    u, v, w = closest_on_triangle(X, ip, ia, ib, ic)
    d0 = X[ip, 0] - u * X[ia, 0] - v * X[ib, 0] - w * X[ic, 0]
    d1 = X[ip, 1] - u * X[ia, 1] - v * X[ib, 1] - w * X[ic, 1]
    d2 = X[ip, 2] - u * X[ia, 2] - v * X[ib, 2] - w * X[ic, 2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, inline="always")
def _edge_edge_distance(X, ia, ib, ic, id_):
    _, _, w0, w1, w2 = closest_gap(X, ia, ib, ic, id_)
    return np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)


@njit(cache=True, inline="always")
def _distance(X, q, kind):
    if kind == 0:
        return _point_triangle_distance(X, q[3], q[0], q[1], q[2])
    return _edge_edge_distance(X, q[0], q[1], q[2], q[3])


@njit(cache=True, inline="always")
def _off_mean(D, v, m0, m1, m2):
    a0, a1, a2 = D[v, 0] - m0, D[v, 1] - m1, D[v, 2] - m2
    return np.sqrt(a0 * a0 + a1 * a1 + a2 * a2)


@njit(cache=True, inline="always")
def _speed_bound(D, q, kind):
    """l: how fast the stencil's distance can fall per unit α (module docstring)."""
    m0 = (D[q[0], 0] + D[q[1], 0] + D[q[2], 0] + D[q[3], 0]) * 0.25
    m1 = (D[q[0], 1] + D[q[1], 1] + D[q[2], 1] + D[q[3], 1]) * 0.25
    m2 = (D[q[0], 2] + D[q[1], 2] + D[q[2], 2] + D[q[3], 2]) * 0.25
    r0, r1 = _off_mean(D, q[0], m0, m1, m2), _off_mean(D, q[1], m0, m1, m2)
    r2, r3 = _off_mean(D, q[2], m0, m1, m2), _off_mean(D, q[3], m0, m1, m2)
    if kind == 0:                       # (a, b, c, p): the point against the triangle's corners
        return r3 + max(max(r0, r1), r2)
    return max(r0, r1) + max(r2, r3)


@njit(cache=True)
def pair_fraction(X, D, R, q, kind, alpha_max, Y, idx):
    """The α ≤ alpha_max to which the pair ``q`` (vertex–triangle (a, b, c, p), kind 0, or
    edge–edge (a, b, c, d), kind 1) may move along D keeping keep(d_R) of its distance
    (Y (4, 3), idx = 0…3: work space for the stencil's moved corners)."""
    l = _speed_bound(D, q, kind)
    if l == 0.0:
        return alpha_max
    d0 = _distance(X, q, kind)
    if l * alpha_max <= 0.1 * d0:       # keep is at most 0.9·d0: clear without the reference
        return alpha_max
    dr = _distance(R, q, kind)
    if dr < D_MIN:
        return alpha_max
    keep = min(max(KEEP * dr, min(FLOOR, 0.9 * dr)), 0.9 * d0)
    if l * alpha_max <= d0 - keep:
        return alpha_max
    t, d = 0.0, d0
    for _ in range(ADVANCES):
        step = 0.9 * (d - keep) / l
        t = min(t + step, alpha_max)
        if t >= alpha_max or step < 1e-6 * alpha_max:
            return t
        for k in range(4):
            for c in range(3):
                Y[k, c] = X[q[k], c] + t * D[q[k], c]
        d = _distance(Y, idx, kind)
    return t


@njit(cache=True, inline="always")
def _pair_if_moving(X, D, R, moving, q, kind, alpha, Y, idx):
    """α after the pair q (pair_fraction), unchanged when none of its vertices moves."""
    if not (moving[q[0]] or moving[q[1]] or moving[q[2]] or moving[q[3]]):
        return alpha
    return min(alpha, pair_fraction(X, D, R, q, kind, alpha, Y, idx))


@njit(cache=True)
def _swept_boxes(X, D, rows):
    """Boxes of the primitives whose vertices are rows (m, r) over the motion X → X + D,
    sorted by their lowest x: (B (m, 6) lo_x, lo_y, lo_z, hi_x, hi_y, hi_z in that
    order, ids (m,) the primitive of each, the widest box's x extent)."""
    m, r = rows.shape
    box = np.empty((m, 6))
    for e in range(m):
        for c in range(3):
            a, b = np.inf, -np.inf
            for k in range(r):
                v = rows[e, k]
                x0, x1 = X[v, c], X[v, c] + D[v, c]
                a = min(a, min(x0, x1))
                b = max(b, max(x0, x1))
            box[e, c], box[e, 3 + c] = a, b
    ids = np.argsort(box[:, 0])
    B = np.empty((m, 6))
    width = 0.0
    for i in range(m):
        B[i] = box[ids[i]]
        width = max(width, B[i, 3] - B[i, 0])
    return B, ids, width


@njit(cache=True)
def _vertex_face_fraction(X, D, R, F, moving, alpha):
    """safe_fraction's vertex–triangle pairs: vertices and faces swept against each other
    in order of their lowest x (a face can start at most ``width`` before a vertex it meets)."""
    V, vid, _ = _swept_boxes(X, D, np.arange(X.shape[0]).reshape(-1, 1))
    B, fid, width = _swept_boxes(X, D, F)
    nf = B.shape[0]
    q = np.empty(4, np.int64)
    Y, idx = np.empty((4, 3)), np.arange(4)
    s = 0
    for i in range(V.shape[0]):
        p = vid[i]
        x0, y0, z0, x1, y1, z1 = V[i, 0], V[i, 1], V[i, 2], V[i, 3], V[i, 4], V[i, 5]
        while s < nf and B[s, 0] < x0 - width:
            s += 1
        for j in range(s, nf):
            if B[j, 0] > x1:
                break
            if B[j, 3] < x0 or B[j, 4] < y0 or B[j, 1] > y1 or B[j, 5] < z0 or B[j, 2] > z1:
                continue
            f = fid[j]
            a, b, c = F[f, 0], F[f, 1], F[f, 2]
            if p == a or p == b or p == c:
                continue
            q[0], q[1], q[2], q[3] = a, b, c, p
            alpha = _pair_if_moving(X, D, R, moving, q, 0, alpha, Y, idx)
    return alpha


@njit(cache=True)
def _edge_edge_fraction(X, D, R, edges, moving, alpha):
    """safe_fraction's edge–edge pairs: each edge against those after it in order of lowest x."""
    B, eid, _ = _swept_boxes(X, D, edges)
    m = B.shape[0]
    q = np.empty(4, np.int64)
    Y, idx = np.empty((4, 3)), np.arange(4)
    for i in range(m):
        e = eid[i]
        ia, ib = edges[e, 0], edges[e, 1]
        x1, y0, z0, y1, z1 = B[i, 3], B[i, 1], B[i, 2], B[i, 4], B[i, 5]
        for j in range(i + 1, m):
            if B[j, 0] > x1:
                break
            if B[j, 4] < y0 or B[j, 1] > y1 or B[j, 5] < z0 or B[j, 2] > z1:
                continue
            f = eid[j]
            ic, id_ = edges[f, 0], edges[f, 1]
            if ic == ia or ic == ib or id_ == ia or id_ == ib:
                continue
            q[0], q[1], q[2], q[3] = ia, ib, ic, id_
            alpha = _pair_if_moving(X, D, R, moving, q, 1, alpha, Y, idx)
    return alpha


@njit(cache=True)
def safe_fraction(X, D, F, edges, R):
    """The largest α ≤ 1 for which X → X + αD keeps every vertex–triangle and
    edge–edge pair apart (module docstring; R the reference state of the allowances);
    1 when nothing moves toward anything."""
    n = X.shape[0]
    moving = np.zeros(n, np.bool_)
    for i in range(n):
        moving[i] = D[i, 0] != 0.0 or D[i, 1] != 0.0 or D[i, 2] != 0.0
    alpha = _vertex_face_fraction(X, D, R, F, moving, 1.0)
    return _edge_edge_fraction(X, D, R, edges, moving, alpha)
