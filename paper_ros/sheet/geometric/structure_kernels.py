"""Compiled kernels of the geometric structure S_G (structure.py): boundary arcs and
chains between ruling ends, the polygon of a curved face between two rulings,
edge dihedrals, unique rows, face edges and marks, and triangle orientation.
Each works on plain arrays of S_G's boundary ids, parameters and pattern
positions, so Structure calls it without Python loops over its elements.
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.geometry.pattern2d import np_mod, pairwise_shoelace
from paper_ros.geometry.vec3 import unit_normal


@numba.njit(cache=True)
def boundary_arcs(ids, s, sp, sq, per):
    """Boundary vertices strictly inside the ccw arc sp → sq (by OutlineLoop.between's
    rule, 1e-12 margins) ordered from sp, and those strictly inside sq → sp ordered
    back from sp: Structure.boundary_chain's two candidates."""
    n = ids.shape[0]
    fwd_len, bwd_len = np_mod(sq - sp, per), np_mod(sp - sq, per)
    f_key, f_id, b_key, b_id = np.empty(n), np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64)
    nf = nb = 0
    for i in range(n):
        d = np_mod(s[i] - sp, per)
        if d > 1e-12 and d < fwd_len - 1e-12:
            f_key[nf], f_id[nf] = d, ids[i]
            nf += 1
        d = np_mod(s[i] - sq, per)
        if d > 1e-12 and d < bwd_len - 1e-12:
            b_key[nb], b_id[nb] = np_mod(sp - s[i], per), ids[i]
            nb += 1
    fwd = f_id[:nf][np.argsort(f_key[:nf])]
    bwd = b_id[:nb][np.argsort(b_key[:nb])]
    return fwd, bwd


@numba.njit(cache=True)
def arc_chain(ids, s_ids, per, sp, sq, p, q, av0, av1):
    """Structure.boundary_chain(p, q, (av0, av1)) on the boundary ids (ordered) and their
    parameters: the arc that holds neither avoided vertex, else the shorter one
    (OutlineLoop.arc's float modulo, np_mod's bits)."""
    fwd, bwd = boundary_arcs(ids, s_ids, sp, sq, per)
    f_bad = b_bad = False
    for a in (av0, av1):
        if a == p or a == q:
            continue
        for v in fwd:
            f_bad |= v == a
        for v in bwd:
            b_bad |= v == a
    if f_bad != b_bad:
        return bwd if f_bad else fwd
    return fwd if np_mod(sq - sp, per) <= np_mod(sp - sq, per) else bwd


@numba.njit(cache=True)
def face_polygon(ids, s, uv, per, a0, b0, a1, b1):
    """Structure._face_between's polygon (side a from a0 to a1, side b from b1 to b0,
    consecutive repeats dropped, the first against the last too) and its turn: 1 ccw
    as it is, −1 to be reversed, 0 degenerate (under three vertices), 2 too long for
    pairwise_shoelace (the caller sums it)."""
    s_ids = np.empty(ids.shape[0])
    for i in range(ids.shape[0]):
        s_ids[i] = s[ids[i]]
    parts = [np.array([a0], np.int64)]
    if a0 != a1:
        parts.append(arc_chain(ids, s_ids, per, s[a0], s[a1], a0, a1, b0, b1))
        parts.append(np.array([a1], np.int64))
    parts.append(np.array([b1], np.int64))
    if b0 != b1:
        parts.append(arc_chain(ids, s_ids, per, s[b1], s[b0], b1, b0, a0, a1))
        parts.append(np.array([b0], np.int64))
    n = 0
    for part in parts:
        n += part.shape[0]
    raw = np.empty(n, np.int64)
    k = 0
    for part in parts:
        for v in part:
            raw[k] = v
            k += 1
    keep = np.empty(n, np.int64)
    m = 0
    for i in range(n):
        if n == 1 or raw[i] != raw[i - 1]:
            keep[m] = raw[i]
            m += 1
    poly = keep[:m].copy()
    if m < 3:
        return poly, 0
    if m > 128:
        return poly, 2
    pts = np.empty((m, 2))
    for i in range(m):
        pts[i, 0], pts[i, 1] = uv[poly[i], 0], uv[poly[i], 1]
    return poly, (-1 if 0.5 * pairwise_shoelace(pts) < 0 else 1)


@numba.njit(cache=True)
def face_polygons(ids, s, uv, per, Q):
    """face_polygon of each row (a0, b0, a1, b1) of Q: the polygons back to back, their
    end offsets and their turns."""
    polys = []
    turns = np.empty(Q.shape[0], np.int64)
    ends = np.empty(Q.shape[0], np.int64)
    n = 0
    for k in range(Q.shape[0]):
        poly, turn = face_polygon(ids, s, uv, per, Q[k, 0], Q[k, 1], Q[k, 2], Q[k, 3])
        polys.append(poly)
        turns[k] = turn
        n += poly.shape[0]
        ends[k] = n
    flat = np.empty(n, np.int64)
    start = 0
    for k in range(Q.shape[0]):
        flat[start:ends[k]] = polys[k]
        start = ends[k]
    return flat, ends, turns


@numba.njit(cache=True)
def edge_dihedrals(X, T, E):
    """Unsigned angle between the unit normals of triangles E[:, 2] and E[:, 3]."""
    n = np.zeros((T.shape[0], 3))
    for t in range(T.shape[0]):
        n[t] = unit_normal(X, T[t, 0], T[t, 1], T[t, 2])
    out = np.empty(E.shape[0])
    for k in range(E.shape[0]):
        p, q = E[k, 2], E[k, 3]
        out[k] = np.arccos(min(max(n[p, 0] * n[q, 0] + n[p, 1] * n[q, 1] + n[p, 2] * n[q, 2], -1.0), 1.0))
    return out


def unique_pairs(pairs: np.ndarray, sort_rows: bool = False) -> np.ndarray:
    """The distinct rows of an (k, 2) array of non-negative ints, sorted as tuples;
    with sort_rows, of the rows each sorted first (as np.unique(np.sort(pairs, 1),
    axis=0), by one int64 key per row)."""
    return _unique_rows(np.ascontiguousarray(pairs, np.int64).reshape(-1, 2), sort_rows)


@numba.njit(cache=True)
def _unique_rows(pairs, sort_rows):
    k = pairs.shape[0]
    if k == 0:
        return np.empty((0, 2), np.int64)
    n = pairs.max() + 1
    keys = np.empty(k, np.int64)
    for i in range(k):
        a, b = pairs[i, 0], pairs[i, 1]
        if sort_rows and b < a:
            a, b = b, a
        keys[i] = a * n + b
    keys = np.sort(keys)
    out = np.empty((k, 2), np.int64)
    m = 0
    for i in range(k):
        if i == 0 or keys[i] != keys[i - 1]:
            out[m, 0], out[m, 1] = keys[i] // n, keys[i] % n
            m += 1
    return out[:m].copy()


@numba.njit(cache=True)
def put_face_edges(rows, e, fidx, fends):
    """Write the edges of the faces fidx[fends[k−1]:fends[k]] (each face's closing
    edge first, as (f[i−1], f[i]) for i from 0) into rows from row e; the next row."""
    start = 0
    for k in range(fends.shape[0]):
        for i in range(start, fends[k]):
            rows[e, 0] = fidx[i - 1] if i > start else fidx[fends[k] - 1]
            rows[e, 1] = fidx[i]
            e += 1
        start = fends[k]
    return e


@numba.njit(cache=True)
def segment_rows(ids, fidx, fends, cut):
    """Structure.segments() as sorted unique rows (a < b): the boundary edges
    ids[j]–ids[j+1] (cyclic), the curved faces' edges and the rows of cut."""
    m, e = ids.shape[0], 0
    rows = np.empty((m + fidx.shape[0] + cut.shape[0], 2), np.int64)
    for j in range(m):
        rows[e, 0], rows[e, 1] = ids[j], ids[(j + 1) % m]
        e += 1
    e = put_face_edges(rows, e, fidx, fends)
    for i in range(cut.shape[0]):
        rows[e, 0], rows[e, 1] = cut[i, 0], cut[i, 1]
        e += 1
    return _unique_rows(rows, True)


@numba.njit(cache=True)
def boundary_positions(ids, n):
    """(n,) position of each vertex in the ordered boundary ids, −1 off the boundary."""
    pos = np.full(n, -1, np.int64)
    for j in range(ids.shape[0]):
        pos[ids[j]] = j
    return pos


@numba.njit(cache=True)
def boundary_step(pos, m, p, q):
    """j when p → q is boundary edge j (ids[j] → ids[j+1], cyclic, of m), else −1."""
    if pos[p] >= 0 and pos[q] >= 0 and pos[q] == (pos[p] + 1) % m:
        return pos[p]
    return -1


@numba.njit(cache=True)
def off_boundary_rows(rows, ids, n):
    """The rows that are no boundary edge ids[j]–ids[j+1] (cyclic), either way round."""
    m = ids.shape[0]
    pos = boundary_positions(ids, n)
    keep = np.ones(rows.shape[0], np.bool_)
    for r in range(rows.shape[0]):
        a, b = rows[r, 0], rows[r, 1]
        keep[r] = boundary_step(pos, m, a, b) < 0 and boundary_step(pos, m, b, a) < 0
    return rows[keep]


def face_index(faces: list) -> tuple[np.ndarray, np.ndarray]:
    """[(region, polygon), ...] → (vertex ids back to back, end offsets) for face_marks."""
    if not faces:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    idx = np.array([v for _, f in faces for v in f], np.int64)
    return idx, np.cumsum([len(f) for _, f in faces]).astype(np.int64)


@numba.njit(cache=True)
def face_marks(uv, idx, ends):
    """triangle's region rows [u, v, 1, 0] at the vertex mean of each face
    (face k: idx[ends[k-1]:ends[k]]), summed in order as np.mean does over rows."""
    out = np.zeros((ends.shape[0], 4))
    start = 0
    for k in range(ends.shape[0]):
        su, sv = 0.0, 0.0
        for j in range(start, ends[k]):
            su += uv[idx[j], 0]
            sv += uv[idx[j], 1]
        n = ends[k] - start
        out[k, 0], out[k, 1], out[k, 2] = su / n, sv / n, 1.0
        start = ends[k]
    return out


def ccw_triangles(uv: np.ndarray, T: np.ndarray) -> np.ndarray:
    """T (int64 copy) with each triangle's last two corners swapped where it is cw in uv."""
    return _ccw_rows(np.ascontiguousarray(uv, float), np.ascontiguousarray(T, np.int64).reshape(-1, 3))


@numba.njit(cache=True)
def _ccw_rows(uv, T):
    out = T.copy()
    for t in range(T.shape[0]):
        i, j, k = T[t, 0], T[t, 1], T[t, 2]
        e1x, e1y = uv[j, 0] - uv[i, 0], uv[j, 1] - uv[i, 1]
        e2x, e2y = uv[k, 0] - uv[i, 0], uv[k, 1] - uv[i, 1]
        if e1x * e2y - e1y * e2x < 0:
            out[t, 1], out[t, 2] = k, j
    return out
