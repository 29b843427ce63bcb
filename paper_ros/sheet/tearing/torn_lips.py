"""Torn lips that follow the fibre-detailed path, in the mesh a viewer draws (Sec. 3.3.4).

S_P is cut along a tear's coarse path: straight steps (the physical layer)
or the notch's lips gap/2 beside them (with S_G). The thesis draws the torn
edge from the detailed path (Eq. 3.2), the masks T_left and T_right giving
the fibres left of that path to the left lip and those right of it to the
right one (fibers.tear_masks). ``lip_layout`` makes that split geometry: each
lip of S_P is replaced by the detailed path, simplified at ``tol``
(Douglas–Peucker), so that each piece ends on the path where its mask does.

For each lip (one side of one tear):

* its vertices move, in the pattern, to their nearest points on the path,
  and the path's points between them join the lip;
* the band of S_P triangles touching the lip is triangulated again (Triangle,
  constrained by the band's outline with the new lip in it; no point added),
  one ring wider when the path runs past the band;
* every point is placed in 3D by the affine map of the band triangle it lies
  in (or nearest to, just outside the lip where the path bulges out).

The physics never sees this mesh: S_P keeps its triangles (no slivers along
the lips, no extra unknowns). A lip whose band cannot be triangulated so
stays as S_P has it. The first n vertices are S_P's (moved where their lip
is), so S_P's vertex indices stay valid; each triangle names the S_P
triangle it lies in.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import triangle

from paper_ros.geometry.pattern2d import OutlineLoop, cross2, crosses_one
from paper_ros.geometry.topology import build_topology

DETAIL_REACH = 2.5e-3   # m: a lip vertex farther than this from the detailed path is not its lip
LIP_REACH = 1.5e-3      # m: how far S_P's lip may lie from the coarse path (a cut passes through a vertex
                        # up to tear_snap × an edge off its way; S_G's notch lips are 2.5 × tear_gap off)
RINGS = 3               # the band around a lip widens up to this many rings of triangles
MERGE = 1e-6            # m: a path point this close to a lip vertex is that vertex


@dataclass(frozen=True)
class LipMesh:
    """S_P with its torn lips on the detailed paths. Rows n_physical… of P and X are new."""
    P: np.ndarray           # (n', 2) pattern positions
    X: np.ndarray           # (n', 3) positions
    F: np.ndarray           # (T', 3) triangles, ccw in the pattern
    source: np.ndarray      # (T',) the S_P triangle each came from
    n_physical: int


@dataclass(frozen=True)
class LipLayout:
    """LipMesh in the pattern alone (what changes only when S_P or a tear does): the
    vertices ``placed`` (moved or new) sit at the weights ``w`` of S_P vertices ``tri``."""
    P: np.ndarray
    F: np.ndarray
    source: np.ndarray
    n_physical: int
    placed: np.ndarray      # (k,) drawn vertices placed by an S_P triangle's affine map
    tri: np.ndarray         # (k, 3) that triangle's S_P vertices
    w: np.ndarray           # (k, 3) the weights (barycentric, possibly just outside it)

    def mesh(self, X: np.ndarray) -> LipMesh:
        """The drawn mesh at S_P's positions X (n, 3)."""
        Xd = np.zeros((len(self.P), 3))
        Xd[:self.n_physical] = X
        Xd[self.placed] = np.einsum("kj,kjd->kd", self.w, X[self.tri])
        return LipMesh(self.P, Xd, self.F, self.source, self.n_physical)


def simplify(poly: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the points of the polyline ``poly`` (k, 2) that Douglas–Peucker keeps
    at tolerance ``tol``: both ends, and every point farther than ``tol`` from the
    chord of the stretch it splits."""
    poly = np.ascontiguousarray(poly, float).reshape(-1, 2)
    if len(poly) <= 2:
        return np.arange(len(poly))
    return np.flatnonzero(_douglas_peucker(poly, float(tol)))


@numba.njit(cache=True)
def _douglas_peucker(poly, tol):
    n = poly.shape[0]
    keep = np.zeros(n, np.bool_)
    keep[0] = keep[n - 1] = True
    stack = np.empty((n, 2), np.int64)
    stack[0, 0], stack[0, 1] = 0, n - 1
    top = 1
    while top:
        top -= 1
        a, b = stack[top, 0], stack[top, 1]
        if b - a < 2:
            continue
        dx, dy = poly[b, 0] - poly[a, 0], poly[b, 1] - poly[a, 1]
        L = np.sqrt(dx * dx + dy * dy)
        best, arg = -1.0, a
        for i in range(a + 1, b):
            qx, qy = poly[i, 0] - poly[a, 0], poly[i, 1] - poly[a, 1]
            d = abs(dx * qy - dy * qx) / L if L > 1e-300 else np.sqrt(qx * qx + qy * qy)
            if d > best:
                best, arg = d, i
        if best > tol:
            keep[arg] = True
            stack[top, 0], stack[top, 1] = a, arg
            stack[top + 1, 0], stack[top + 1, 1] = arg, b
            top += 2
    return keep


def nearest_on_polyline(poly: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each point of pts (k, 2): (distance to the polyline poly (m, 2), the nearest
    point on it, that point's arc length from poly[0])."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    L = np.hypot(ab[:, 0], ab[:, 1])
    cum = np.r_[0.0, np.cumsum(L)]
    t = np.clip(np.einsum("kmd,md->km", pts[:, None, :] - a[None], ab) / np.maximum(L * L, 1e-300), 0.0, 1.0)
    q = a[None] + t[..., None] * ab[None]
    d = np.linalg.norm(q - pts[:, None, :], axis=2)
    j = np.argmin(d, axis=1)
    k = np.arange(len(pts))
    return d[k, j], q[k, j], cum[j] + t[k, j] * L[j]


def _boundary_edges(F: np.ndarray, n: int) -> np.ndarray:
    """(h, 2) boundary edges a→b of the triangles F (ccw), over n vertices."""
    return np.asarray(build_topology(F, n).boundary_edges, np.int64).reshape(-1, 2)


def lip_layout(P: np.ndarray, F: np.ndarray, tears: list, tol: float, near: float,
               outline: np.ndarray | None = None) -> LipLayout | None:
    """S_P (P, F) with the lips of ``tears`` [(coarse (k, 2), detail (m, 2))] on their
    detailed paths simplified at ``tol``, in the pattern (LipLayout.mesh places it);
    a lip is a run of boundary edges within ``near`` of its tear's coarse path, not
    on the sheet's first ``outline``. None when no lip changes."""
    P, F = np.asarray(P, float), np.asarray(F, np.int64)
    half = _boundary_edges(F, len(P))
    if outline is not None and len(half):            # the first outline's own edges are no lips
        on = OutlineLoop(np.asarray(outline, float)).distances(P) <= 1e-9
        half = half[~(on[half[:, 0]] & on[half[:, 1]])]
    if not len(half) or tol <= 0:
        return None
    out = _Drawn(P, F)
    claimed = np.zeros(len(half), bool)
    jobs = []
    for coarse, detail in tears:
        coarse = np.asarray(coarse, float).reshape(-1, 2)
        detail = np.asarray(detail, float).reshape(-1, 2)
        if len(coarse) < 2 or len(detail) < 2:
            continue
        a, b = P[half[:, 0]], P[half[:, 1]]
        mine = ~claimed & np.all([nearest_on_polyline(coarse, p)[0] <= near for p in (a, b, 0.5 * (a + b))], axis=0)
        claimed |= mine
        if mine.any():
            jobs += _lips_of(out, half[mine], detail[simplify(detail, tol)])
    for k, job in enumerate(jobs):                   # whose band a vertex is in: a band keeps off the others'
        for v in job[0]:
            if v not in job[-1]:
                out.side_of[v] = k
    for apart in (True, False):                      # then what is left, across the other lips' bands
        for k, job in enumerate(jobs):
            _relip_side(out, k if apart else -1, *job)
    return out.result()


class _Drawn:
    """The drawn mesh as its lips are redone: S_P's arrays, the moves, the new points
    and the band triangles replaced."""

    def __init__(self, P: np.ndarray, F: np.ndarray):
        self.P, self.F = P, F
        self.Pm = P.copy()
        self.Q = []                           # new points (pattern)
        self.placement = {}                   # drawn vertex → (S_P triangle's vertices, weights)
        self.gone = np.zeros(len(F), bool)    # S_P triangles replaced
        self.rows, self.source = [], []
        self.side_of = np.full(len(P), -1)    # the lip each moving vertex belongs to

    def place(self, verts, q: np.ndarray, T: np.ndarray) -> None:
        """Drawn vertices ``verts`` at pattern points q (k, 2), placed by the triangles of T hosting them."""
        h, w = _host(self.P, T, q)
        for v, row, wk in zip(verts, T[h], w):
            self.placement[int(v)] = (row, wk)

    def result(self) -> LipLayout | None:
        if not self.rows:
            return None
        keep = np.flatnonzero(~self.gone)
        Q = np.array(self.Q, float).reshape(-1, 2)
        placed = np.array(sorted(self.placement), np.int64)
        tri = np.array([self.placement[v][0] for v in placed], np.int64).reshape(-1, 3)
        w = np.array([self.placement[v][1] for v in placed], float).reshape(-1, 3)
        return LipLayout(np.vstack([self.Pm, Q]), np.vstack([self.F[keep]] + self.rows).astype(np.int64),
                         np.concatenate([keep] + self.source).astype(np.int64), len(self.P), placed, tri, w)


def _lips_of(out: _Drawn, lips: np.ndarray, D: np.ndarray) -> list:
    """Both lips of one tear, from its lip half-edges (a, b, c, t): linked into runs
    along the boundary, a run that goes out along one lip and back along the other
    (round an open tear's tip) split where it is farthest along D. Returns each lip
    as (vertex run, D, D's arc lengths, the vertices' arc lengths, fixed vertices)."""
    cum = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(D, axis=0), axis=1))]
    verts = np.unique(lips[:, :2])
    d, _, s = nearest_on_polyline(D, out.P[verts])
    if np.any(d > DETAIL_REACH):
        return []
    arc = dict(zip(verts.tolist(), s.tolist()))
    sides = []
    for run in _runs(lips[:, :2]):
        k = int(np.argmax([arc[v] for v in run]))
        sides += [part for part in (run[:k + 1], run[k:]) if len(part) > 1]
    count = {}
    for run in sides:
        for v in run:
            count[v] = count.get(v, 0) + 1
    fixed = {v for v, c in count.items() if c > 1}    # an open tear's tip, a vertex two lips share
    return [(run, D, cum, arc, fixed) for run in sides]


def _runs(edges: np.ndarray) -> list:
    """The boundary half-edges ``edges`` (a, b) linked a→b into vertex runs, each from a
    vertex no edge ends at (a closed loop of lip edges is left out)."""
    nxt = {int(a): int(b) for a, b in edges}
    ends = set(nxt.values())
    runs = []
    for v in nxt:
        if v in ends:
            continue
        run = [v]
        while run[-1] in nxt and len(run) <= len(nxt):
            run.append(nxt[run[-1]])
        runs.append(run)
    return runs


def _relip_side(out: _Drawn, k: int, run: list, D: np.ndarray, cum: np.ndarray, arc: dict, fixed: set) -> None:
    """One lip, its vertices ``run`` in boundary order: each onto D at its arc length
    (made strictly monotone along the run, so the new lip is D itself from end to end),
    D's points between them into it, its band triangulated again."""
    s = np.array([arc[v] for v in run])
    sign = 1.0 if s[-1] >= s[0] else -1.0
    t = sign * s                                       # rising along the run, by at least 2·MERGE a vertex
    for i in range(1, len(t)):
        t[i] = max(t[i], t[i - 1] + 2.0 * MERGE)
    s = np.clip(sign * t, 0.0, cum[-1])
    pos = {v: (out.Pm[v] if v in fixed else _at_arc(D, cum, sv)) for v, sv in zip(run, s)}
    inner = {}
    for (u, w), su, sw in zip(zip(run[:-1], run[1:]), s[:-1], s[1:]):
        idx = np.flatnonzero((cum > min(su, sw) + MERGE) & (cum < max(su, sw) - MERGE))
        inner[(u, w)] = D[idx if sw > su else idx[::-1]]
    _relip_run(out, k, run, inner, pos, fixed)


def _relip_run(out: _Drawn, k: int, run: list, inner: dict, pos: dict, fixed: set) -> None:
    """The band of the lip vertices ``run`` (lip k) triangulated again, up to RINGS rings
    wide and clear of the other lips' vertices (k = −1: not); where no band of the
    whole run can be, each half of it on its own."""
    movers = [v for v in run if v not in fixed]
    if not movers:
        return
    F = out.F
    free = ~out.gone
    if k >= 0:
        free &= ~np.any((out.side_of[F] >= 0) & (out.side_of[F] != k), axis=1)
    band = np.flatnonzero(free & np.any(np.isin(F, movers), axis=1))
    if not len(band):
        return                                        # redone already (or, apart, all by other lips)
    for _ in range(RINGS):
        if _retriangulate(out, band, inner, pos):
            return
        grown = np.flatnonzero(free & np.any(np.isin(F, np.unique(F[band])), axis=1))
        if len(grown) == len(band):
            break
        band = grown
    if len(run) > 2:                                  # the halves meet at a vertex the first one moves
        m = len(run) // 2
        _relip_run(out, k, run[:m + 1], inner, pos, fixed)
        _relip_run(out, k, run[m:], inner, {**pos, run[m]: out.Pm[run[m]].copy()}, fixed | {run[m]})


def _at_arc(D: np.ndarray, cum: np.ndarray, s: float) -> np.ndarray:
    """The point of the polyline D at arc length s (cum: D's arc lengths at its points)."""
    j = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(D) - 2))
    L = cum[j + 1] - cum[j]
    t = (s - cum[j]) / L if L > 0 else 0.0
    return D[j] + t * (D[j + 1] - D[j])


def _retriangulate(out: _Drawn, band: np.ndarray, inner: dict, pos: dict) -> bool:
    """The band's triangles again, with the lips of ``inner`` ((a, b) → D's points) in its
    outline and the lip vertices at ``pos``. False (nothing changed) when the band's
    outline is not one loop, the new lip runs across it, or a triangle has no area."""
    P, F = out.P, out.F
    loop = _outline_loop(F[band], len(P))
    if loop is None:
        return False
    ring = _simple(loop, inner, pos, out.Pm, len(P) + len(out.Q))
    if ring is None:
        return False
    ids, pts = ring
    inside = np.setdiff1d(np.unique(F[band]), ids)
    V = np.vstack([pts, out.Pm[inside]])
    gap = np.linalg.norm(V[:, None] - V[None], axis=2) + np.eye(len(V))
    if gap.min() < MERGE:
        return False                                  # two points in one place (Triangle cannot take it)
    seg = np.c_[np.arange(len(ids)), (np.arange(len(ids)) + 1) % len(ids)]
    try:
        tri = triangle.triangulate({"vertices": V, "segments": seg}, "pYQ")
    except (RuntimeError, ValueError):
        return False
    T = np.asarray(tri.get("triangles", np.zeros((0, 3))), np.int64)
    if len(tri["vertices"]) != len(V) or not len(T):
        return False                                  # the new lip crosses the band's outline
    e1, e2 = V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]
    area = 0.5 * cross2(e1, e2)
    T[area < 0] = T[area < 0][:, [0, 2, 1]]
    area = np.abs(area)
    poly = 0.5 * np.sum(cross2(pts, np.roll(pts, -1, axis=0)))
    if np.any(area <= 1e-14) or abs(area.sum() - poly) > 1e-9 * max(abs(poly), 1e-12):
        return False
    # Place the points by the band's own triangles, and name each new triangle's source.
    new = np.flatnonzero(ids >= len(P))
    movers = np.array([u for u in ids if u < len(P) and u in pos and np.any(pos[u] != P[u])], np.int64)
    mids = np.einsum("kjd->kd", V[T]) / 3.0
    src = band[_host(P, F[band], mids)[0]]
    out.place(ids[new], V[new], F[band])
    out.Q += list(V[new])
    if len(movers):
        out.place(movers, np.array([pos[u] for u in movers]), F[band])
        out.Pm[movers] = np.array([pos[u] for u in movers])
    index = np.r_[ids, inside]
    out.rows.append(index[T])
    out.source.append(src)
    out.gone[band] = True
    return True


def _ring(loop: list, inner: dict, pos: dict, P: np.ndarray, first: int):
    """The band's new outline: (ids, points, the lip edge each segment lies on or None);
    a vertex is at ``pos`` or else at P (the drawn mesh's places); new points are
    numbered from ``first``."""
    ids, pts, on = [], [], []
    for k, u in enumerate(loop):
        w = loop[(k + 1) % len(loop)]
        run = inner.get((u, w), ())
        ids.append(u)
        pts.append(pos.get(u, P[u]))
        on += [(u, w) if (u, w) in inner else None] * (len(run) + 1)
        for p in run:
            ids.append(first)
            pts.append(p)
            first += 1
    return np.array(ids), np.array(pts), on


def _crossings(ring: np.ndarray) -> set:
    """Indices of the segments (ring[i], ring[i+1]) of the closed ring that cross another."""
    return set(np.flatnonzero(_ring_crossings(np.ascontiguousarray(ring, float), 1e-10)).tolist())


@numba.njit(cache=True)
def _ring_crossings(ring, tol):
    n = ring.shape[0]
    bad = np.zeros(n, np.bool_)
    for i in range(n):
        i1 = (i + 1) % n
        for j in range(i + 2, n):
            if (j + 1) % n == i:
                continue                              # the segments next to each other share a point
            j1 = (j + 1) % n
            if crosses_one(ring[i, 0], ring[i, 1], ring[i1, 0], ring[i1, 1],
                           ring[j, 0], ring[j, 1], ring[j1, 0], ring[j1, 1], tol):
                bad[i] = bad[j] = True
    return bad


def _simple(loop: list, inner: dict, pos: dict, P: np.ndarray, first: int):
    """_ring of a simple outline: the lip edges whose new run crosses the outline (by a
    tear's mouth the path may wander past the sheet's edge; a snapped vertex may sit
    across it) stay straight. None when a crossing involves no such run."""
    inner = dict(inner)
    while True:
        ids, pts, on = _ring(loop, inner, pos, P, first)
        bad = _crossings(pts)
        if not bad:
            return ids, pts
        runs = {on[i] for i in bad if on[i] is not None and len(inner[on[i]])}
        if not runs:
            return None
        for e in runs:
            inner[e] = inner[e][:0]


def _outline_loop(T: np.ndarray, n: int) -> list | None:
    """The boundary of the triangles T (ccw, over n vertices) as one vertex loop in ccw
    order, or None when it is not one simple loop."""
    half = _boundary_edges(T, n)
    if not len(half):
        return None
    nxt = {}
    for a, b in half.tolist():
        if a in nxt:
            return None                               # two boundary edges leave a: a pinch
        nxt[a] = b
    start = half[0, 0]
    loop, v = [int(start)], int(nxt[int(start)])
    while v != start:
        loop.append(v)
        v = nxt.get(v)
        if v is None or len(loop) > len(nxt):
            return None
    return loop if len(loop) == len(nxt) else None


def _barycentric(P: np.ndarray, T: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(k, m, 3) barycentric weights of the points q (k, 2) in the triangles T (m, 3)."""
    A, B, C = P[T[:, 0]][None], P[T[:, 1]][None], P[T[:, 2]][None]
    qq = q[:, None, :]
    den = cross2(B - A, C - A)
    wb = cross2(qq - A, C - A) / den
    wc = cross2(B - A, qq - A) / den
    return np.stack([1.0 - wb - wc, wb, wc], axis=2)


def _host(P: np.ndarray, T: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index into T of the triangle each point of q lies in, or is nearest to in
    barycentric terms (the largest smallest weight), and the point's weights there (k, 3)."""
    w = _barycentric(P, T, q)
    h = np.argmax(w.min(axis=2), axis=1)
    return h, w[np.arange(len(q)), h]
