"""Planar geometry in the pattern (u, v): the outline as a parametrised
loop, chords of lines across it, segment crossings and point location.

Every geometric decision of S_G (Sec. 2.4–2.5) is taken in the pattern,
where the sheet is flat and lengths are exact; these are its tools.
"""
from __future__ import annotations

import math

import numba
import numpy as np


class OutlineLoop:
    """A closed ccw polygon with an arc-length parameter s ∈ [0, perimeter)."""

    def __init__(self, outline: np.ndarray):
        self.poly = np.asarray(outline, float)
        self.a = self.poly
        self.b = _next_rows(self.poly)
        self.seg_len = np.linalg.norm(self.b - self.a, axis=1)
        self.cum = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.perimeter = float(self.cum[-1])
        e = self.b - self.a
        turn = cross2(e, _next_rows(e))
        scale = float(np.max(np.abs(self.poly), initial=1.0)) ** 2
        self.convex = bool(np.all(turn >= -1e-12 * scale))     # no inward corner (ccw)

    def point(self, s) -> np.ndarray:
        """(…, 2) pattern points at parameters s (wrapped)."""
        if isinstance(s, (float, int, np.floating)):        # one point: no numpy call per step
            return outline_point_at(self.a, self.b, self.cum, self.seg_len, self.perimeter, float(s))
        s = np.asarray(s, float)
        out = _points(self.a, self.b, self.cum, self.seg_len, self.perimeter, np.ascontiguousarray(s.reshape(-1)))
        return out.reshape(s.shape + (2,))

    def param(self, p: np.ndarray) -> tuple[float, float]:
        """(s, distance) of the closest point of the outline to p (2,)."""
        s, d = outline_param(self.a, self.b, self.cum, self.seg_len, self.perimeter, np.asarray(p, float))
        return float(s), float(d)

    def distances(self, pts: np.ndarray) -> np.ndarray:
        """param(p)[1] of each point of pts (k, 2), in one call."""
        return _distances(self.a, self.b, self.cum, self.seg_len, self.perimeter,
                          np.ascontiguousarray(pts, float).reshape(-1, 2))

    def arc(self, s0: float, s1: float) -> float:
        """Length of the ccw arc from s0 to s1."""
        return float(s1 - s0) % self.perimeter      # Python's float % is np.mod's, bit for bit

    def between(self, s: np.ndarray, s0: float, s1: float) -> np.ndarray:
        """Mask of parameters strictly inside the ccw arc s0 → s1."""
        d = np.mod(np.asarray(s) - s0, self.perimeter)
        return (d > 1e-12) & (d < self.arc(s0, s1) - 1e-12)

    def chord(self, c: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Endpoints (p_minus, p_plus) of the line c + t d (c inside) clipped to the
        piece of the sheet that contains c; None when c is outside."""
        c, d = np.asarray(c, float), np.asarray(d, float)
        found, t_neg, t_pos = _chord(self.a, self.b, c[0], c[1], d[0], d[1])
        if not found:
            return None
        return c + t_neg * d, c + t_pos * d


@numba.njit(cache=True)
def _points(A, B, cum, seg_len, perimeter, s):
    """OutlineLoop.point for parameters s (k,): outline_point_at's arithmetic (np.mod, the
    segment by searchsorted, a + t (b − a)) per point, (k, 2)."""
    out = np.empty((s.shape[0], 2))
    for k in range(s.shape[0]):
        out[k] = outline_point_at(A, B, cum, seg_len, perimeter, s[k])
    return out


@numba.njit(cache=True)
def outline_point_at(A, B, cum, seg_len, perimeter, s):
    """OutlineLoop.point for one parameter, the same arithmetic as the array path."""
    s = np_mod(s, perimeter)
    i = min(max(np.searchsorted(cum, s, side="right") - 1, 0), A.shape[0] - 1)
    t = (s - cum[i]) / seg_len[i]
    out = np.empty(2)
    out[0] = A[i, 0] + t * (B[i, 0] - A[i, 0])
    out[1] = A[i, 1] + t * (B[i, 1] - A[i, 1])
    return out


@numba.njit(cache=True)
def _chord(A, B, c0, c1, d0, d1):
    """OutlineLoop.chord: line parameters of the nearest side crossings behind
    (t < 0) and ahead (t > 0) of c; found is False without one of each."""
    t_neg, t_pos = -np.inf, np.inf
    any_neg = any_pos = False
    for i in range(A.shape[0]):
        ab0, ab1 = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1]
        den = d0 * ab1 - d1 * ab0
        if not abs(den) > 1e-15:
            continue
        ac0, ac1 = A[i, 0] - c0, A[i, 1] - c1
        t = (ac0 * ab1 - ac1 * ab0) / den
        u = (ac0 * d1 - ac1 * d0) / den
        if not (u >= -1e-12 and u <= 1 + 1e-12):
            continue
        if t < 0:
            any_neg = True
            t_neg = max(t_neg, t)
        elif t > 0:
            any_pos = True
            t_pos = min(t_pos, t)
    return any_neg and any_pos, t_neg, t_pos


@numba.njit(cache=True)
def outline_param(A, B, cum, seg_len, perimeter, p):
    """OutlineLoop.param: the nearest point of each side (parameter clipped to the
    side), the first nearest side, its outline parameter wrapped (np.mod's rule)."""
    best, i_best, t_best = np.inf, 0, 0.0
    for i in range(A.shape[0]):
        ab0, ab1 = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1]
        t = ((p[0] - A[i, 0]) * ab0 + (p[1] - A[i, 1]) * ab1) / (ab0 * ab0 + ab1 * ab1)
        t = min(max(t, 0.0), 1.0) if not np.isnan(t) else t
        dx, dy = A[i, 0] + t * ab0 - p[0], A[i, 1] + t * ab1 - p[1]
        d = np.sqrt(dx * dx + dy * dy)
        if d < best or (np.isnan(d) and not np.isnan(best)):
            best, i_best, t_best = d, i, t
            if np.isnan(d):
                break
    return np_mod(cum[i_best] + t_best * seg_len[i_best], perimeter), best


@numba.njit(cache=True)
def _distances(A, B, cum, seg_len, perimeter, pts):
    out = np.empty(pts.shape[0])
    for k in range(pts.shape[0]):
        out[k] = outline_param(A, B, cum, seg_len, perimeter, pts[k])[1]
    return out


@numba.njit(cache=True)
def far_from(pts, Q, r):
    """(k,) bool: is each point of pts (k, 2) farther than r from every point of Q (m, 2)?
    (|p − q| as np.linalg.norm computes it for one pair: the squares summed in order.)"""
    out = np.ones(pts.shape[0], np.bool_)
    for k in range(pts.shape[0]):
        for j in range(Q.shape[0]):
            dx, dy = pts[k, 0] - Q[j, 0], pts[k, 1] - Q[j, 1]
            if not np.sqrt(dx * dx + dy * dy) > r:
                out[k] = False
                break
    return out


@numba.njit(cache=True)
def np_mod(a, b):
    """a mod b with the sign of b, as np.mod computes it (same bits)."""
    m = np.fmod(a, b)
    if m != 0.0:
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = math.copysign(0.0, b)
    return m


def _next_rows(a: np.ndarray) -> np.ndarray:
    """np.roll(a, -1, axis=0) (row i+1 at i, the first row last) at a third of its cost."""
    return np.concatenate([a[1:], a[:1]])


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def segments_cross(p: np.ndarray, q: np.ndarray, A: np.ndarray, B: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """(k,) mask: does segment p–q properly cross A[i]–B[i] (touching at an
    endpoint does not count)?"""
    if not len(A):
        return np.zeros(0, bool)
    f = np.ascontiguousarray
    return _cross_mask(f(p, float).reshape(2), f(q, float).reshape(2), f(A, float).reshape(-1, 2),
                       f(B, float).reshape(-1, 2), float(tol))


@numba.njit(cache=True)
def _cross_mask(p, q, A, B, tol):
    """segments_cross, one segment at a time (crosses_one)."""
    out = np.zeros(A.shape[0], np.bool_)
    for i in range(A.shape[0]):
        out[i] = crosses_one(p[0], p[1], q[0], q[1], A[i, 0], A[i, 1], B[i, 0], B[i, 1], tol)
    return out


def edges_crossing(uv: np.ndarray, E, A: np.ndarray, B: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """(k,) mask: does edge E[i] (vertex ids into uv) properly cross any segment A[j]–B[j]?
    One numba call for all edges (crosses_one, pair by pair)."""
    E = np.asarray(E, np.int64).reshape(-1, 2)
    if not len(E) or not len(A):
        return np.zeros(len(E), bool)
    f = np.ascontiguousarray
    return _edges_crossing(f(uv, float), E, f(A, float).reshape(-1, 2), f(B, float).reshape(-1, 2), float(tol))


@numba.njit(cache=True)
def crosses_one(p0, p1, q0, q1, a0, a1, b0, b1, tol):
    """Does p–q properly cross a–b: p + t r meets a + u s with both t and u strictly
    inside (0, 1) by more than tol (in length)?"""
    r0, r1 = q0 - p0, q1 - p1
    lt = tol / max(np.sqrt(r0 * r0 + r1 * r1), 1e-300)
    s0, s1 = b0 - a0, b1 - a1
    den = r0 * s1 - r1 * s0
    if not abs(den) > 1e-18:
        return False
    pa0, pa1 = a0 - p0, a1 - p1
    t = (pa0 * s1 - pa1 * s0) / den
    u = (pa0 * r1 - pa1 * r0) / den
    lu = tol / max(np.sqrt(s0 * s0 + s1 * s1), 1e-300)
    return (t > lt) and (t < 1 - lt) and (u > lu) and (u < 1 - lu)


@numba.njit(cache=True)
def _edges_crossing(uv, E, A, B, tol):
    out = np.zeros(E.shape[0], np.bool_)
    for i in range(E.shape[0]):
        p, q = E[i, 0], E[i, 1]
        for j in range(A.shape[0]):
            if crosses_one(uv[p, 0], uv[p, 1], uv[q, 0], uv[q, 1], A[j, 0], A[j, 1], B[j, 0], B[j, 1], tol):
                out[i] = True
                break
    return out


def point_segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point of P (k, 2) to the segment a–b."""
    ab = b - a
    t = np.clip((P - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - P, axis=1)


def locate(points: np.ndarray, V: np.ndarray, F: np.ndarray, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Triangle index and barycentric weights of each point in the mesh (V, F).

    Points outside every triangle get the triangle of largest minimum weight
    (the closest in barycentric terms), weights clipped and renormalised.
    Returns (tri (k,), w (k, 3)).
    """
    return locate_each(np.ascontiguousarray(points, float).reshape(-1, 2), np.ascontiguousarray(V, float),
                   np.ascontiguousarray(F, np.int64).reshape(-1, 3))


@numba.njit(cache=True)
def locate_each(points, V, F):
    """locate, point by point: the barycentric weights in every triangle, the first
    triangle with the largest smallest weight (a NaN counts as largest, as np.argmax
    takes it; triangles of zero area are passed over), weights clipped at 0 and
    divided by their sum."""
    k, T = points.shape[0], F.shape[0]
    tri = np.zeros(k, np.int64)
    w = np.zeros((k, 3))
    for i in range(k):
        px, py = points[i, 0], points[i, 1]
        best, arg = -np.inf, 0
        b0 = b1 = b2 = 0.0
        for t in range(T):
            ax, ay = V[F[t, 0], 0], V[F[t, 0], 1]
            ex, ey = V[F[t, 1], 0] - ax, V[F[t, 1], 1] - ay
            fx, fy = V[F[t, 2], 0] - ax, V[F[t, 2], 1] - ay
            det = ex * fy - ey * fx
            if det == 0.0:          # a sliver whose corners are collinear in floating point
                continue            # (crumple_tear's S_G once had one): no point is inside it
            dx, dy = px - ax, py - ay
            w1 = (dx * fy - dy * fx) / det
            w2 = (ex * dy - ey * dx) / det
            w0 = 1.0 - w1 - w2
            worst = np.nan if (np.isnan(w0) or np.isnan(w1) or np.isnan(w2)) else min(min(w0, w1), w2)
            if np.isnan(worst) or worst > best:
                best, arg, b0, b1, b2 = worst, t, w0, w1, w2
                if np.isnan(worst):
                    break
        tri[i] = arg
        b0 = b0 if (b0 > 0.0 or np.isnan(b0)) else 0.0
        b1 = b1 if (b1 > 0.0 or np.isnan(b1)) else 0.0
        b2 = b2 if (b2 > 0.0 or np.isnan(b2)) else 0.0
        tot = (b0 + b1) + b2
        if not tot > 0.0:           # no triangle with an area: its first corner, by convention
            b0, tot = 1.0, 1.0
        w[i, 0], w[i, 1], w[i, 2] = b0 / tot, b1 / tot, b2 / tot
    return tri, w


def inside_triangles(p: np.ndarray, uv: np.ndarray, T: np.ndarray, eps: float) -> np.ndarray:
    """(k,) mask: is point p[i] inside triangle T[i] (vertex indices into uv), every
    barycentric weight above eps (eps < 0 lets points on the border in)?"""
    a, b, c = uv[T[:, 0]], uv[T[:, 1]], uv[T[:, 2]]
    det = cross2(b - a, c - a)
    w1 = cross2(p - a, c - a) / det
    w2 = cross2(b - a, p - a) / det
    return (w1 > eps) & (w2 > eps) & (1 - w1 - w2 > eps)


def point_in_polygon(p: np.ndarray, poly: np.ndarray) -> bool:
    """Even-odd test, strict interior (points on the border may go either way)."""
    return inside_polygon(float(p[0]), float(p[1]), np.ascontiguousarray(poly, np.float64))


SEGMENT_SAMPLES = np.linspace(0.05, 1.0, 9)     # where segment_reaches_into samples p → q


def segment_reaches_into(p: np.ndarray, q: np.ndarray, poly: np.ndarray) -> bool:
    """Does the segment p–q reach inside the polygon: one of the points
    p + f (q − p), f in SEGMENT_SAMPLES, strictly inside it, or p–q properly
    crossing one of its sides (segments_cross)?"""
    f = np.ascontiguousarray
    return bool(_reaches_into(f(p, float).reshape(2), f(q, float).reshape(2), f(poly, np.float64),
                              SEGMENT_SAMPLES))


@numba.njit(cache=True)
def _reaches_into(p, q, poly, f):
    d0, d1 = q[0] - p[0], q[1] - p[1]
    for k in range(f.shape[0]):
        if inside_polygon(p[0] + f[k] * d0, p[1] + f[k] * d1, poly):
            return True
    m = poly.shape[0]
    for i in range(m):
        j = (i + 1) % m
        if crosses_one(p[0], p[1], q[0], q[1], poly[i, 0], poly[i, 1], poly[j, 0], poly[j, 1], 1e-10):
            return True
    return False


@numba.njit(cache=True, inline="always")
def segment_distance(px, py, ax, ay, abx, aby):
    """Distance of the point (px, py) to the segment from (ax, ay) along (abx, aby)
    (point_segment_distance's arithmetic, in scalars; the kernels that clear points
    of edges and obstacles share it)."""
    t = min(max(((px - ax) * abx + (py - ay) * aby) / max(abx * abx + aby * aby, 1e-300), 0.0), 1.0)
    dx, dy = ax + t * abx - px, ay + t * aby - py
    return np.sqrt(dx * dx + dy * dy)


@numba.njit(cache=True, inline="always")
def outline_distance(px, py, poly):
    """Distance of (px, py) to the closed polygon's sides."""
    m = poly.shape[0]
    near = np.inf
    for k in range(m):
        ax, ay = poly[k, 0], poly[k, 1]
        near = min(near, segment_distance(px, py, ax, ay, poly[(k + 1) % m, 0] - ax, poly[(k + 1) % m, 1] - ay))
    return near


@numba.njit(cache=True)
def inside_polygon(px, py, poly):
    inside = False
    n = poly.shape[0]
    for i in range(n):
        ax, ay = poly[i, 0], poly[i, 1]
        bx, by = poly[(i + 1) % n, 0], poly[(i + 1) % n, 1]
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def polygon_area(poly: np.ndarray) -> float:
    """Signed area (ccw positive), the shoelace sum added as numpy's np.sum adds it."""
    poly = np.ascontiguousarray(poly, float)
    if len(poly) > 128:
        return 0.5 * float(np.sum(cross2(poly, np.roll(poly, -1, axis=0))))
    return 0.5 * pairwise_shoelace(poly)


@numba.njit(cache=True)
def pairwise_sum(a, lo, n):
    """a[lo:lo+n] summed in numpy's pairwise order (np.sum and ndarray.mean of a 1-D
    array): blocks of up to 128 terms by _pairwise_block; a longer run is split in two
    (the first part a multiple of 8 terms, about half) and the parts' sums added. The
    same bits as numpy's. (An explicit stack: numba's cache breaks recursive functions,
    whose callers segfaulted when loaded from it.)"""
    if n <= 128:
        return _pairwise_block(a, lo, n)
    vals = [0.0]
    vals.pop()
    todo = [(lo, n, False)]          # (start, length, combine the last two sums)
    while len(todo):
        start, m, combine = todo.pop()
        if combine:
            right = vals.pop()
            vals.append(vals.pop() + right)
        elif m <= 128:
            vals.append(_pairwise_block(a, start, m))
        else:
            m2 = m // 2
            m2 -= m2 % 8
            todo.append((start, m, True))
            todo.append((start + m2, m - m2, False))
            todo.append((start, m2, False))          # popped first: the left part's sum
    return vals[0]


@numba.njit(cache=True)
def _pairwise_block(a, lo, n):
    """numpy's pairwise sum of a[lo:lo+n] for n <= 128: below 8 terms one after the other;
    else eight running sums combined as ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)), then the rest."""
    if n < 8:
        s = 0.0
        for i in range(lo, lo + n):
            s += a[i]
        return s
    r = a[lo:lo + 8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            r[j] += a[lo + i + j]
        i += 8
    s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        s += a[lo + i]
        i += 1
    return s


@numba.njit(cache=True)
def pairwise_shoelace(poly):
    """Σ_i p_i × p_{i+1} in numpy's pairwise order (pairwise_sum), so the area is the
    same bits as np.sum over the same terms."""
    n = poly.shape[0]
    c = np.empty(n)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        c[i] = poly[i, 0] * poly[j, 1] - poly[i, 1] * poly[j, 0]
    return pairwise_sum(c, 0, n)
