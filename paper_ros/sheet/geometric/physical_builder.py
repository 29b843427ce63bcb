"""S_P from S_G (Sec. 2.3.2, Fig. 2.4) and the transfer of state between
successive S_P.

* Flat domain: boundary edges sampled at ρ_bound, interior points of a fixed
  hexagonal lattice of density ρ_int (the same points frame after frame, so a
  flat area keeps its vertices), Delaunay triangulated between the S_G edges.
* Curved faces: a quad (or the polygon of a face whose boundary side has more
  S_G vertices) gets one vertex at its barycentre joined to its corners; a
  cone's triangle stays a triangle. Rulings are not subdivided.
* Edges between flat regions and creases are S_P edges, not subdivided.

S_P lists the S_G vertices first, in order: S_G vertex i is S_P vertex i.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import triangle

from paper_ros.geometry.pattern2d import (
    OutlineLoop,
    inside_triangles,
    locate,
    np_mod,
    outline_param,
    outline_point_at,
    segment_distance,
)
from paper_ros.sheet.geometric.structure import Structure
from paper_ros.sheet.geometric.structure_kernels import (
    boundary_positions,
    boundary_step,
    ccw_triangles,
    face_marks,
    put_face_edges,
    unique_pairs,
)
from paper_ros.sheet.physics.mesh import hex_lattice

SPLIT_TOL = 1e-9   # a point this near a segment (share of the outline's perimeter) lies on it


@dataclass
class PhysicalLayout:
    P: np.ndarray           # (V, 2) pattern positions, S_G vertices first
    F: np.ndarray           # (T, 3)
    face: np.ndarray        # (T,) curved face index into sg.curved_faces(), −1 in the flat domain
    face_region: np.ndarray  # (nfaces,) curved region index of each curved face


@numba.njit(cache=True)
def _clear_of(lat, keep, V, segs, r):
    """keep, cleared where a lattice point lies within r of a segment V[a]–V[b] of
    segs or of a vertex of V (pattern2d.point_segment_distance's arithmetic)."""
    for i in range(lat.shape[0]):
        if not keep[i]:
            continue
        px, py = lat[i, 0], lat[i, 1]
        for k in range(segs.shape[0]):
            ax, ay = V[segs[k, 0], 0], V[segs[k, 0], 1]
            if segment_distance(px, py, ax, ay, V[segs[k, 1], 0] - ax, V[segs[k, 1], 1] - ay) < r:
                keep[i] = False
                break
        if not keep[i]:
            continue
        for v in range(V.shape[0]):
            dx, dy = px - V[v, 0], py - V[v, 1]
            if np.sqrt(dx * dx + dy * dy) < r:
                keep[i] = False
                break
    return keep


@numba.njit(cache=True)
def _split_at_points_on(P, seg, tol):
    """The segments, each split at the points of P lying on it (within tol of it,
    strictly between its ends), in order along it. Triangle without Steiner
    points (YY) cannot split a segment itself: it makes zero-area triangles
    instead (two S_G edges overlapping on a line, seen on a torn part)."""
    out = []
    for k in range(seg.shape[0]):
        a, b = seg[k, 0], seg[k, 1]
        ax, ay = P[a, 0], P[a, 1]
        dx, dy = P[b, 0] - ax, P[b, 1] - ay
        l2 = dx * dx + dy * dy
        ts = []
        vs = []
        for v in range(P.shape[0]):
            if v == a or v == b:
                continue
            px, py = P[v, 0] - ax, P[v, 1] - ay
            t = (px * dx + py * dy) / l2
            if t <= 0.0 or t >= 1.0:
                continue
            ex, ey = px - t * dx, py - t * dy
            if ex * ex + ey * ey < tol * tol:
                ts.append(t)
                vs.append(v)
        if not ts:
            out.append((a, b))
            continue
        order = np.argsort(np.array(ts))
        prev = a
        for i in order:
            out.append((prev, vs[i]))
            prev = vs[i]
        out.append((prev, b))
    res = np.empty((len(out), 2), np.int64)
    for i in range(len(out)):
        res[i, 0], res[i, 1] = out[i]
    return res


def lattice_for(loop: OutlineLoop, rho_int: float) -> np.ndarray:
    """The fixed interior lattice of the outline (kept on the loop, which does not change)."""
    memo = loop.__dict__.setdefault("_lattices", {})
    if rho_int not in memo:
        memo[rho_int] = hex_lattice(np.ascontiguousarray(loop.poly, float), rho_int)
    return memo[rho_int]


@numba.njit(cache=True)
def _boundary_and_faces(ids, s, A, B, cum, seg_len, perimeter, rho_bound, fidx, fends, first):
    """S_P's boundary samples and the segments of its boundary and curved faces.

    Each boundary edge ids[j] → ids[j+1] (cyclic) not in a curved face gets
    ceil(ρ_bound · length) − 1 samples along the outline, numbered from first
    in order; its chain of segments runs through them. Each curved face
    (fidx[fends[k−1]:fends[k]]) adds its edges, the closing one first.
    Returns (samples (q, 2), segments (e, 2))."""
    m = ids.shape[0]
    pos = boundary_positions(ids, s.shape[0])
    face_rows = np.empty((fidx.shape[0], 2), np.int64)
    put_face_edges(face_rows, 0, fidx, fends)
    curved = np.zeros(m, np.bool_)          # boundary edge j lies on a curved face
    for r in range(face_rows.shape[0]):
        u, v = face_rows[r, 0], face_rows[r, 1]
        for j in (boundary_step(pos, m, u, v), boundary_step(pos, m, v, u)):
            if j >= 0:
                curved[j] = True
    counts = np.ones(m, np.int64)
    for j in range(m):
        if not curved[j]:
            length = np_mod(s[ids[(j + 1) % m]] - s[ids[j]], perimeter)
            counts[j] = max(1, int(np.ceil(length * rho_bound - 1e-9)))
    q = 0
    for j in range(m):
        q += counts[j] - 1
    samples = np.empty((q, 2))
    segs = np.empty((m + q + fidx.shape[0], 2), np.int64)
    e = 0
    nxt = first
    for j in range(m):
        a, b = ids[j], ids[(j + 1) % m]
        k = counts[j]
        prev = a
        if k > 1:
            length = np_mod(s[b] - s[a], perimeter)
            for i in range(1, k):
                samples[nxt - first] = outline_point_at(A, B, cum, seg_len, perimeter, s[a] + length * i / k)
                segs[e, 0], segs[e, 1] = prev, nxt
                e += 1
                prev = nxt
                nxt += 1
        segs[e, 0], segs[e, 1] = prev, b
        e += 1
    segs[e:] = face_rows
    return samples, segs


def build_physical(sg: Structure, rho_bound: float, rho_int: float) -> PhysicalLayout:
    n = sg.n
    faces = sg.curved_faces()
    fidx, fends = sg.curved_face_index()
    loop = sg.loop
    # Boundary: flat edges sampled at ρ_bound, curved ones kept whole; the edges
    # of the curved faces.
    samples, segs = _boundary_and_faces(sg.boundary_ids(), sg.s, loop.a, loop.b, loop.cum, loop.seg_len,
                                        loop.perimeter, float(rho_bound), fidx, fends, n)
    pts = [sg.uv, samples]
    # Curved faces: barycentres of those with more than three corners.
    seeds = np.zeros((0, 4))
    if faces:
        seeds = face_marks(sg.uv, fidx, fends)          # [u, v, region id, 0] at the vertex means
        seeds[:, 2] = np.arange(1, len(faces) + 1)
        big = fends - np.concatenate(([0], fends[:-1])) > 3
        pts.append(seeds[big, :2])
    cut = sg.creases | sg.sharp
    if cut:
        segs = np.concatenate([segs, np.array(list(cut), np.int64).reshape(-1, 2)])

    # Lattice points in the flat domain, away from every S_G edge and vertex.
    lat = lattice_for(sg.loop, rho_int)
    if len(lat) and len(sg.flat_tris):
        spacing_ = math.sqrt(2.0 / (math.sqrt(3.0) * rho_int))
        tri, w = locate(lat, sg.uv, sg.flat_tris)
        inside = inside_triangles(lat, sg.uv, sg.flat_tris[tri], 1e-9)
        edge_pts = np.vstack(pts)
        seg_arr = unique_pairs(segs)                                       # sorted(set(segs)), as an array
        keep = _clear_of(np.ascontiguousarray(lat, float), inside.copy(), edge_pts, seg_arr, 0.45 * spacing_)
        pts.append(lat[keep])
    P = np.vstack(pts)
    seg = unique_pairs(segs, sort_rows=True)
    seg = _split_at_points_on(np.ascontiguousarray(P, float), seg, SPLIT_TOL * sg.loop.perimeter)
    seg = unique_pairs(seg, sort_rows=True)
    data = {"vertices": P, "segments": seg}
    opts = "pYYQ"
    if len(seeds):
        data["regions"] = seeds
        opts += "A"
    out = triangle.triangulate(data, opts)
    if len(out["vertices"]) != len(P):
        raise ValueError("S_P triangulation needed extra vertices: S_G edges cross")
    F = ccw_triangles(P, np.asarray(out["triangles"], np.int64))
    if len(seeds):
        face = np.rint(np.asarray(out["triangle_attributes"]).ravel()).astype(np.int64) - 1
    else:
        face = -np.ones(len(F), np.int64)
    return PhysicalLayout(P, F.astype(np.int32), face, np.array([k for k, _ in faces], np.int64))


def transfer(old_P: np.ndarray, old_F: np.ndarray, old_X: np.ndarray, old_V: np.ndarray,
             new_P: np.ndarray, boundary_loop: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """3D positions and velocities for the vertices of a new S_P.

    A vertex at the pattern position of an old one keeps its state; a new
    vertex on the old S_P boundary (``boundary_loop``, ccw) is placed by cubic
    (Catmull–Rom) interpolation along that boundary curve (Sec. 2.4.2); any
    other one — inside, or on a lip a tear has just opened — by barycentric
    interpolation in the old triangle containing it.
    """
    X = np.zeros((len(new_P), 3))
    V = np.zeros((len(new_P), 3))
    # Exact matches (to 1e-10 m; of equal old positions, the last one's state).
    match = _match_rows(np.round(old_P, 10), np.round(new_P, 10))
    done = match >= 0
    X[done], V[done] = old_X[match[done]], old_V[match[done]]
    rest = np.nonzero(~done)[0]
    if not len(rest):
        return X, V
    bl = np.asarray(boundary_loop, np.int64)
    old_loop = OutlineLoop(old_P[bl])
    curve = (old_loop.a, old_loop.b, old_loop.cum, old_loop.seg_len, old_loop.perimeter,
             np.ascontiguousarray(old_X[bl]), np.ascontiguousarray(old_V[bl]), np.ascontiguousarray(old_P[bl]))
    NP = np.ascontiguousarray(new_P, float)
    on_b = _along_boundary(rest, NP, *curve, X, V, True)
    inner = rest[~on_b]
    if len(inner):
        tri, w = locate(new_P[inner], old_P, old_F)
        idx = old_F[tri]
        X[inner] = np.einsum("kj,kjd->kd", w, old_X[idx])
        V[inner] = np.einsum("kj,kjd->kd", w, old_V[idx])
        # A point the old sheet did not cover (in a tear's gap, where a lip moved
        # in) belongs to the lip on its own side: the nearest old boundary point.
        out = inner[~inside_triangles(new_P[inner], old_P, old_F[tri], -1e-9)]
        if len(out):
            _along_boundary(out, NP, *curve, X, V, False)
    return X, V


@numba.njit(cache=True)
def _match_rows(old, new):
    """(k,) index of the last row of old equal to each row of new, −1 for none
    (what a dict from old rows to their indices answers)."""
    out = np.full(new.shape[0], -1, np.int64)
    for k in range(new.shape[0]):
        for i in range(old.shape[0] - 1, -1, -1):
            if old[i, 0] == new[k, 0] and old[i, 1] == new[k, 1]:
                out[k] = i
                break
    return out


@numba.njit(cache=True)
def _along_boundary(rows, NP, A, B, cum, seg_len, perimeter, Xb, Vb, Pb, X, V, on_only):
    """X[i], V[i] by Catmull–Rom along the old boundary at the outline parameter of
    NP[i], for each i of rows; with on_only, only for points on the boundary
    (within 1e-9 of it). Returns which rows were placed."""
    placed = np.zeros(rows.shape[0], np.bool_)
    knots = cum[:-1]
    for r in range(rows.shape[0]):
        i = rows[r]
        s, d = outline_param(A, B, cum, seg_len, perimeter, NP[i])
        if on_only and not d < 1e-9:
            continue
        _cubic_at(s, knots, Xb, Vb, perimeter, Pb, True, X[i], V[i])
        placed[r] = True
    return placed


def catmull_rom(s: float, knots: np.ndarray, X: np.ndarray, V: np.ndarray, period: float,
                 P: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Centripetal-free (uniform-in-arc) Catmull–Rom through the closed curve of
    knots (outline parameters): X and V at s.

    With the knots' pattern positions P, a knot at a corner of the outline
    takes its tangent from its own span only: a tangent averaged across the
    corner would swing the curve outside the sheet near it (a new vertex 3 mm
    from a corner landed 0.6 mm off, its edge 15 % strained)."""
    x, v = np.empty(3), np.empty(3)
    corners = P is not None
    P = np.zeros((len(knots), 2)) if P is None else np.ascontiguousarray(P, float)
    _cubic_at(float(s), np.ascontiguousarray(knots, float), np.ascontiguousarray(X, float),
              np.ascontiguousarray(V, float), float(period), P, corners, x, v)
    return x, v


@numba.njit(cache=True)
def _wrap(x, period):
    """np.mod(x, period), or period where that is 0."""
    m = np_mod(x, period)
    return m if m != 0.0 else period


@numba.njit(cache=True)
def _cubic_at(s, knots, X, V, period, P, corners, x_out, v_out):
    """catmull_rom's curve at s, written to x_out and v_out (3,); corner knots
    one-sided only when corners is set."""
    n = knots.shape[0]
    k = (np.searchsorted(knots, s, side="right") - 1) % n
    i0, i1, i2, i3 = (k - 1) % n, k, (k + 1) % n, (k + 2) % n
    s1, s2 = knots[i1], knots[i2]
    h = _wrap(s2 - s1, period)
    t = np_mod(s - s1, period) / h
    # Tangents by finite differences over the neighbouring knot spans.
    h0 = _wrap(s1 - knots[i0], period)
    h2 = _wrap(knots[i3] - s2, period)
    corner1 = corners and _is_corner(P, i0, i1, i2)
    corner2 = corners and _is_corner(P, i1, i2, i3)
    t2 = t * t
    t3 = t * t * t
    c1, c2, c3, c4 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2
    for d in range(3):
        x_out[d] = _hermite(X, d, i0, i1, i2, i3, h0, h, h2, corner1, corner2, c1, c2, c3, c4)
        v_out[d] = _hermite(V, d, i0, i1, i2, i3, h0, h, h2, corner1, corner2, c1, c2, c3, c4)


@numba.njit(cache=True)
def _hermite(Y, d, i0, i1, i2, i3, h0, h, h2, corner1, corner2, c1, c2, c3, c4):
    """Coordinate d of the cubic Hermite span Y[i1] → Y[i2] with finite-difference
    tangents (one-sided at a corner knot), basis weights c1..c4."""
    m1 = (Y[i2, d] - Y[i1, d]) if corner1 else (Y[i2, d] - Y[i0, d]) / (h0 + h) * h
    m2 = (Y[i2, d] - Y[i1, d]) if corner2 else (Y[i3, d] - Y[i1, d]) / (h + h2) * h
    return c1 * Y[i1, d] + c2 * m1 + c3 * Y[i2, d] + c4 * m2


@numba.njit(cache=True)
def _is_corner(P, a, b, c):
    """True when the outline turns at P[b] (directions P[a]→P[b] and P[b]→P[c] differ)."""
    u0, u1 = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1]
    v0, v1 = P[c, 0] - P[b, 0], P[c, 1] - P[b, 1]
    nu, nv = np.sqrt(u0 * u0 + u1 * u1), np.sqrt(v0 * v0 + v1 * v1)
    return nu > 0 and nv > 0 and u0 * v0 + u1 * v1 < 0.999 * nu * nv
