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
from functools import lru_cache

import numba
import numpy as np
import triangle

from paper_ros.sheet.mesh import hex_lattice
from paper_ros.sheet.pattern2d import OutlineLoop, inside_triangles, locate, segment_distance
from paper_ros.sheet.structure import Structure, _ccw, edge_key, face_index, face_marks


SPLIT_TOL = 1e-9   # a point this near a segment (share of the outline's perimeter) lies on it


@dataclass
class PhysicalLayout:
    P: np.ndarray           # (V, 2) pattern positions, S_G vertices first
    F: np.ndarray           # (T, 3)
    face: np.ndarray        # (T,) curved face index into sg.curved_faces(), −1 in the flat domain
    face_region: np.ndarray  # (nfaces,) curved region index of each curved face


@lru_cache(maxsize=8)
def _lattice(outline_key: bytes, n: int, rho_int: float) -> np.ndarray:
    outline = np.frombuffer(outline_key).reshape(n, 2)
    return hex_lattice(outline, rho_int)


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


def _unique_pairs(pairs: np.ndarray) -> np.ndarray:
    """The distinct rows of an (k, 2) array of non-negative ints, sorted as tuples
    (np.unique(pairs, axis=0) by one key per row: a tenth of its time)."""
    if not len(pairs):
        return pairs.reshape(0, 2)
    n = int(pairs.max()) + 1
    key = np.unique(pairs[:, 0] * n + pairs[:, 1])
    return np.stack([key // n, key % n], axis=1)


def lattice_for(loop: OutlineLoop, rho_int: float) -> np.ndarray:
    poly = np.ascontiguousarray(loop.poly)
    return _lattice(poly.tobytes(), len(poly), rho_int)


def build_physical(sg: Structure, rho_bound: float, rho_int: float) -> PhysicalLayout:
    n = sg.n
    pts = [sg.uv]
    segs = []
    nxt = n

    # Boundary: flat edges sampled at ρ_bound, curved ones kept whole.
    curved_b = sg.curved_boundary_edges()
    bnd = sg.boundary_edges()
    ab = np.array(bnd, np.int64).reshape(-1, 2)
    lengths = np.mod(sg.s[ab[:, 1]] - sg.s[ab[:, 0]], sg.loop.perimeter)     # loop.arc of each edge
    counts = np.maximum(1, np.ceil(lengths * rho_bound - 1e-9)).astype(np.int64).tolist()
    for (a, b), length, k in zip(bnd, lengths.tolist(), counts):
        if edge_key(a, b) in curved_b:
            k = 1
        chain = [a]
        if k > 1:
            ss = sg.s[a] + length * np.arange(1, k) / k
            pts.append(sg.loop.point(ss))
            chain += list(range(nxt, nxt + k - 1))
            nxt += k - 1
        chain.append(b)
        segs += list(zip(chain[:-1], chain[1:]))

    # Curved faces: barycentres and their edges.
    faces = sg.curved_faces()
    seeds = np.zeros((0, 4))
    if faces:
        for _, f in faces:
            segs += [(f[i - 1], f[i]) for i in range(len(f))]
        seeds = face_marks(sg.uv, *face_index(faces))          # [u, v, region id, 0] at the vertex means
        seeds[:, 2] = np.arange(1, len(faces) + 1)
        big = np.array([len(f) > 3 for _, f in faces])
        pts.append(seeds[big, :2])
    for a, b in sg.creases | sg.sharp:
        segs.append((a, b))

    # Lattice points in the flat domain, away from every S_G edge and vertex.
    lat = lattice_for(sg.loop, rho_int)
    if len(lat) and len(sg.flat_tris):
        spacing_ = math.sqrt(2.0 / (math.sqrt(3.0) * rho_int))
        tri, w = locate(lat, sg.uv, sg.flat_tris)
        inside = inside_triangles(lat, sg.uv, sg.flat_tris[tri], 1e-9)
        edge_pts = np.vstack(pts)
        seg_arr = _unique_pairs(np.array(segs, np.int64).reshape(-1, 2))   # sorted(set(segs)), as an array
        keep = _clear_of(np.ascontiguousarray(lat, float), inside.copy(), edge_pts, seg_arr, 0.45 * spacing_)
        pts.append(lat[keep])
    P = np.vstack(pts)
    seg = _unique_pairs(np.sort(np.array(segs, np.int64).reshape(-1, 2), axis=1))
    seg = _split_at_points_on(np.ascontiguousarray(P, float), seg, SPLIT_TOL * sg.loop.perimeter)
    seg = _unique_pairs(np.sort(seg, axis=1))
    data = {"vertices": P, "segments": seg}
    opts = "pYYQ"
    if len(seeds):
        data["regions"] = seeds
        opts += "A"
    out = triangle.triangulate(data, opts)
    if len(out["vertices"]) != len(P):
        raise ValueError("S_P triangulation needed extra vertices: S_G edges cross")
    F = _ccw(P, np.asarray(out["triangles"], np.int64))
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
    # Exact matches.
    key = {tuple(p): i for i, p in enumerate(np.round(old_P, 10).tolist())}
    match = np.array([key.get(tuple(p), -1) for p in np.round(new_P, 10).tolist()], np.int64)
    done = match >= 0
    X[done], V[done] = old_X[match[done]], old_V[match[done]]
    rest = np.nonzero(~done)[0]
    if not len(rest):
        return X, V
    bl = np.asarray(boundary_loop, np.int64)
    old_loop = OutlineLoop(old_P[bl])
    knots = old_loop.cum[:-1]
    Xb, Vb, Pb = old_X[bl], old_V[bl], old_P[bl]
    on_b = []
    for i in rest:
        s, d = old_loop.param(new_P[i])
        if d < 1e-9:
            X[i], V[i] = _catmull_rom(s, knots, Xb, Vb, old_loop.perimeter, Pb)
            on_b.append(i)
    placed = np.zeros(len(new_P), np.bool_)      # rest minus on_b, in order (setdiff1d's answer:
    placed[on_b] = True                           # rest is sorted and unique)
    inner = rest[~placed[rest]]
    if len(inner):
        tri, w = locate(new_P[inner], old_P, old_F)
        idx = old_F[tri]
        X[inner] = np.einsum("kj,kjd->kd", w, old_X[idx])
        V[inner] = np.einsum("kj,kjd->kd", w, old_V[idx])
        # A point the old sheet did not cover (in a tear's gap, where a lip moved
        # in) belongs to the lip on its own side: the nearest old boundary point.
        out = inner[~inside_triangles(new_P[inner], old_P, old_F[tri], -1e-9)]
        for i in out:
            s, _ = old_loop.param(new_P[i])
            X[i], V[i] = _catmull_rom(s, knots, Xb, Vb, old_loop.perimeter, Pb)
    return X, V


def _catmull_rom(s: float, knots: np.ndarray, X: np.ndarray, V: np.ndarray, period: float,
                 P: np.ndarray | None = None):
    """Centripetal-free (uniform-in-arc) Catmull–Rom through the closed curve of knots.

    With the knots' pattern positions P, a knot at a corner of the outline
    takes its tangent from its own span only: a tangent averaged across the
    corner would swing the curve outside the sheet near it (a new vertex 3 mm
    from a corner landed 0.6 mm off, its edge 15 % strained)."""
    n = len(knots)
    k = int(np.searchsorted(knots, s, side="right") - 1) % n
    i0, i1, i2, i3 = (k - 1) % n, k, (k + 1) % n, (k + 2) % n
    s1, s2 = knots[i1], knots[i2]
    h = np.mod(s2 - s1, period) or period
    t = np.mod(s - s1, period) / h
    # Tangents by finite differences over the neighbouring knot spans.
    h0 = np.mod(s1 - knots[i0], period) or period
    h2 = np.mod(knots[i3] - s2, period) or period

    corner1 = P is not None and _is_corner(P[i0], P[i1], P[i2])
    corner2 = P is not None and _is_corner(P[i1], P[i2], P[i3])

    def interp(Y):
        m1 = (Y[i2] - Y[i1]) if corner1 else (Y[i2] - Y[i0]) / (h0 + h) * h
        m2 = (Y[i2] - Y[i1]) if corner2 else (Y[i3] - Y[i1]) / (h + h2) * h
        t2, t3 = t * t, t * t * t
        return ((2 * t3 - 3 * t2 + 1) * Y[i1] + (t3 - 2 * t2 + t) * m1
                + (-2 * t3 + 3 * t2) * Y[i2] + (t3 - t2) * m2)

    return interp(X), interp(V)


def _is_corner(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    """True when the outline turns at b (pattern directions a→b and b→c differ)."""
    u, v = b - a, c - b
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    return bool(nu > 0 and nv > 0 and u @ v < 0.999 * nu * nv)
