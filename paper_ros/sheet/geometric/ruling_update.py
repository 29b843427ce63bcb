"""update_ruling of Algorithm 1 (Sec. 2.5.2, Fig. 2.17–2.19): segment each
curved region into generalised cones and align its rulings with them.

For each cone of the segmentation (cones.py) the apex is projected onto
the ruling that fits it best; its pattern image ā (same ruling coordinate)
is where the pattern rulings of that cone must converge (a cylinder's
rulings are made parallel instead). Boundary endpoints are re-sampled on
those lines; their 3D positions come from the S_P boundary curve. Where two
successive cones' extreme rulings would cross, they are joined at a shared
boundary point b, the apex of the gap cone between them. A region whose
apex is an interior singular point is one cone already: only its boundary
sampling is kept at ρ_bound. Endpoints move only when the change exceeds
``tol`` (no remeshing for sub-millimetre drifts).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from paper_ros.geometry.outline import contains
from paper_ros.geometry.pattern2d import crosses_one, segment_distance
from paper_ros.sheet.geometric.cones import pattern_apex, planes_of, row_mean, segment
from paper_ros.sheet.geometric.remesh import boundary_vertex
from paper_ros.sheet.geometric.structure import Structure
from paper_ros.sheet.geometric.surface_map import SurfaceMap
from paper_ros.sheet.geometric.tear_remesh import crosses_slit


def ruling_frame(sg: Structure, surf: SurfaceMap, rulings: list):
    """Normals (N, 3), plane offsets w (N,) and 3D midpoints of the rulings, or None."""
    normals = surf.edge_normals(rulings)
    if normals is None:
        return None
    _orient_family(normals)
    r = np.array(rulings)
    mids = 0.5 * (sg.x[r[:, 0]] + sg.x[r[:, 1]])
    return normals, planes_of(mids, normals), mids


@numba.njit(cache=True)
def _orient_family(normals):
    """One orientation along the family: each normal flipped to face like the one before."""
    for i in range(1, normals.shape[0]):
        if normals[i, 0] * normals[i - 1, 0] + normals[i, 1] * normals[i - 1, 1] + normals[i, 2] * normals[i - 1, 2] < 0:
            for a in range(3):
                normals[i, a] = -normals[i, a]


def update_rulings(sg: Structure, surf: SurfaceMap, eps_blaschke: float, rho_bound: float,
                   tol: float) -> dict:
    out = {"cones": 0, "aligned": 0, "densified": 0}
    spacing = 1.0 / rho_bound
    for c in sg.curved:
        if c.apex < 0 and len(c.rulings) >= 3:
            frame = ruling_frame(sg, surf, c.rulings)
            if frame is not None:
                normals, w, mids = frame
                extent = _extent(mids)
                segs = segment(normals, w, eps_blaschke, mids, extent)
                out["cones"] += sum(1 for s in segs if s[2] is not None)
                new = _aligned(sg, c.rulings, segs, tol)
                if new is not None and _admissible(sg, c, new):
                    mark, old = sg.mark(), list(c.rulings)
                    c.rulings = _materialise(sg, surf, new, spacing)
                    if sg.region_consistent(c.rulings, c.apex) and not sg.holds_obstacle(c):
                        sg.touch()
                        out["aligned"] += 1
                    else:          # faces would overlap: keep the old rulings, drop the new vertices
                        c.rulings = old
                        sg.undo_vertices(mark)
        # Whether a border gap wants a ruling is a question of the pattern alone: asked
        # again only once S_G or the region changed since it last found none.
        key = (sg.version, tuple(c.rulings), c.apex)
        if getattr(c, "_dense_at", None) != key:
            if _gap_may_exceed(sg, c, 1.6 * spacing) and _densify(sg, surf, c, spacing):
                out["densified"] += 1
            else:
                c._dense_at = key
    return out


def _pt(sg, v):
    return sg.uv[v] if isinstance(v, (int, np.integer)) else v


def _materialise(sg, surf, rulings, spacing) -> list:
    """Turn endpoint pattern points into S_G boundary vertices."""
    out = []
    for a, b in rulings:
        a = a if isinstance(a, (int, np.integer)) else boundary_vertex(sg, a, surf, 0.2 * spacing)
        b = b if isinstance(b, (int, np.integer)) else boundary_vertex(sg, b, surf, 0.2 * spacing)
        r = (int(a), int(b))
        if r[0] != r[1] and (not out or r != out[-1]):
            out.append(r)
    return out


def _aligned(sg, rulings, segs, tol):
    """Rulings re-aimed at their cone's apex image; an endpoint is an S_G vertex
    id when it stays within tol, else the new pattern point. None: no change."""
    new = []
    moved = False
    for i0, i1, fit in segs:
        sub = rulings[i0:i1 + 1]
        if fit is None or i1 - i0 < 3:
            new += sub          # three planes always meet: no evidence for an apex
            continue
        j = i0 + int(np.argmin(fit.contributions))
        a, b = rulings[j]
        kind, val = pattern_apex(fit, sg.x[a], sg.x[b], sg.uv[a], sg.uv[b])
        if kind == "point" and contains(sg.loop.poly, val, tol=-1e-9):
            new += sub          # apex inside the sheet: left to singular-point insertion
            continue
        if _already_aligned(sg, sub, kind, val, tol):
            new += sub
            continue
        for k, (ra, rb) in enumerate(sub):
            if i0 + k == j:
                new.append((ra, rb))
                continue
            m = 0.5 * (sg.uv[ra] + sg.uv[rb])
            d = val if kind == "direction" else m - val
            d = d / np.linalg.norm(d)
            ch = sg.loop.chord(m, d)
            if ch is None:
                new.append((ra, rb))
                continue
            p, q = ch
            ua, ub = sg.uv[ra], sg.uv[rb]
            if _dist(p, ua) + _dist(q, ub) > _dist(q, ua) + _dist(p, ub):
                p, q = q, p
            na = ra if _dist(p, ua) < tol else p
            nb = rb if _dist(q, ub) < tol else q
            moved |= na is p or nb is q
            new.append((na, nb))
    if not moved:
        return None
    # Gap cones: successive rulings that cross are joined at a shared boundary point.
    for k in range(len(new) - 1):
        (a0, b0), (a1, b1) = new[k], new[k + 1]
        P = [_pt(sg, v) for v in (a0, b0, a1, b1)]
        if crosses_one(P[0][0], P[0][1], P[1][0], P[1][1], P[2][0], P[2][1], P[3][0], P[3][1], 1e-10):
            new[k + 1] = (a0, b1) if np.linalg.norm(P[0] - P[2]) < np.linalg.norm(P[1] - P[3]) else (a1, b0)
    return new if len(new) >= 2 else None


def _dist(p: np.ndarray, q: np.ndarray) -> float:
    """‖p − q‖ of two pattern points, in floats (np.linalg.norm's sum of the two squares)."""
    d0, d1 = float(p[0] - q[0]), float(p[1] - q[1])
    return math.sqrt(d0 * d0 + d1 * d1)


def _already_aligned(sg, sub, kind, val, tol) -> bool:
    """Would re-aiming move no endpoint by more than tol? (Endpoint shift ≈ half
    the ruling's length × the sine of its angle to the target direction.)"""
    return bool(_aligned_within(np.ascontiguousarray(sg.uv, float), np.array(sub, np.int64).reshape(-1, 2),
                                np.asarray(val, float), kind == "direction", float(tol)))


@numba.njit(cache=True)
def _aligned_within(uv, r, val, direction, tol):
    """_already_aligned per ruling r[k]: 0.5 L sin(angle to the target) < tol for all."""
    for k in range(r.shape[0]):
        a0, a1, b0, b1 = uv[r[k, 0], 0], uv[r[k, 0], 1], uv[r[k, 1], 0], uv[r[k, 1], 1]
        d0, d1 = b0 - a0, b1 - a1
        L = np.sqrt(d0 * d0 + d1 * d1)
        if direction:
            t0, t1 = val[0], val[1]
        else:
            t0, t1 = 0.5 * (a0 + b0) - val[0], 0.5 * (a1 + b1) - val[1]
        nt = max(np.sqrt(t0 * t0 + t1 * t1), 1e-300)
        t0, t1 = t0 / nt, t1 / nt
        sin = abs(d0 * t1 - d1 * t0) / max(L, 1e-300)
        if not 0.5 * L * sin < tol:
            return False
    return True


@numba.njit(cache=True)
def _extent(mids):
    """Largest distance of the rulings' midpoints from their mean, + 1e-9 (the scale
    at which a far apex counts as a cylinder)."""
    c = row_mean(mids, 0, mids.shape[0] - 1)
    big = 0.0
    for i in range(mids.shape[0]):
        d0, d1, d2 = mids[i, 0] - c[0], mids[i, 1] - c[1], mids[i, 2] - c[2]
        big = max(big, np.sqrt(d0 * d0 + d1 * d1 + d2 * d2))
    return big + 1e-9


def _admissible(sg: Structure, c, new: list) -> bool:
    """New rulings cross neither each other nor any other S_G edge (the other regions'
    faces, creases, sharp edges; those at a ruling's own vertices excepted), nor a tear
    lip, and pass no interior obstacle (singular point, grip) closer than 0.1 mm. One
    numba call (_rulings_ok): the re-aimed rulings of a region are tested on most frames."""
    k_c = next(k for k, o in enumerate(sg.curved) if o is c)
    fe = _face_edges(sg)
    seg = np.sort(np.vstack([fe[fe[:, 0] != k_c, 1:], np.array(list(sg.creases | sg.sharp), np.int64).reshape(-1, 2)]),
                  axis=1)
    ids = np.array([[v if isinstance(v, (int, np.integer)) else -1 for v in r] for r in new], np.int64).reshape(-1, 2)
    pts = np.array([[_pt(sg, a), _pt(sg, b)] for a, b in new], float).reshape(-1, 2, 2)
    L = getattr(sg, "slits", None)
    L = np.zeros((0, 2, 2)) if L is None else np.asarray(L, float).reshape(-1, 2, 2)
    f = np.ascontiguousarray
    return bool(_rulings_ok(f(pts[:, 0]), f(pts[:, 1]), ids, f(sg.uv, float), f(seg), f(L[:, 0]), f(L[:, 1]),
                            f(sg.interior_obstacles(), np.int64)))


def _face_edges(sg: Structure) -> np.ndarray:
    """(E, 3) [region, a, b] of every curved face's edges (cached with the faces)."""
    def compute():
        rows = [(k, f[i - 1], f[i]) for k, f in sg.curved_faces() for i in range(len(f))]
        return np.array(rows, np.int64).reshape(-1, 3)
    return sg.memo("face_edges", compute)


@numba.njit(cache=True)
def _rulings_ok(A, B, ids, uv, seg, slit_a, slit_b, obs):
    """_admissible's tests for the rulings A[i]–B[i] (ids[i]: their S_G vertices, −1 for
    a new point), by crosses_one with a 1e-10 margin."""
    k = A.shape[0]
    for i in range(k):
        p0, p1, q0, q1 = A[i, 0], A[i, 1], B[i, 0], B[i, 1]
        for j in range(slit_a.shape[0]):
            if crosses_one(p0, p1, q0, q1, slit_a[j, 0], slit_a[j, 1], slit_b[j, 0], slit_b[j, 1], 1e-10):
                return False
        for j in range(seg.shape[0]):
            a, b = seg[j, 0], seg[j, 1]
            if a == ids[i, 0] or a == ids[i, 1] or b == ids[i, 0] or b == ids[i, 1]:
                continue
            if crosses_one(p0, p1, q0, q1, uv[a, 0], uv[a, 1], uv[b, 0], uv[b, 1], 1e-10):
                return False
        for j in range(i + 1, k):
            if crosses_one(p0, p1, q0, q1, A[j, 0], A[j, 1], B[j, 0], B[j, 1], 1e-10):
                return False
    for i in range(k):
        ab0, ab1 = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1]
        for o in obs:
            if o == ids[i, 0] or o == ids[i, 1]:
                continue
            if segment_distance(uv[o, 0], uv[o, 1], A[i, 0], A[i, 1], ab0, ab1) < 1e-4:
                return False
    return True


def _gap_may_exceed(sg: Structure, c, limit: float) -> bool:
    """Whether _densify could find a border gap over ``limit``: False only when every
    gap of C's rulings is clearly under it (then _densify would change nothing)."""
    r = np.array(c.rulings, np.int64)
    return bool(_max_gap(np.ascontiguousarray(sg.s, float), r, float(sg.loop.perimeter), c.apex >= 0)
                >= limit * (1.0 - 1e-9))


@numba.njit(cache=True)
def _max_gap(s, r, perimeter, fan):
    """Largest boundary gap between consecutive rulings r[k], r[k+1], measured along
    the outline the short way (at the apex end too unless the region is a fan)."""
    big = 0.0
    for k in range(r.shape[0] - 1):
        for end in range(2):
            if end == 0 and fan:
                continue
            p, q = r[k, end], r[k + 1, end]
            if p == q:
                continue
            g = (s[q] - s[p]) % perimeter
            big = max(big, min(g, perimeter - g))
    return big


def _densify(sg: Structure, surf: SurfaceMap, c, spacing: float) -> bool:
    """Insert a ruling wherever consecutive boundary endpoints are more than
    1.6 spacings apart (keeps ρ_bound along each cone's border)."""
    changed = False
    k = 0
    while k < len(c.rulings) - 1:
        (a0, b0), (a1, b1) = c.rulings[k], c.rulings[k + 1]
        gap_b = sg.loop.arc(*sorted((sg.s[b0], sg.s[b1]), key=float)) if b0 != b1 else 0.0
        gap_b = min(gap_b, sg.loop.perimeter - gap_b)
        if c.apex >= 0:
            gap_a = 0.0
        else:
            gap_a = sg.loop.arc(sg.s[a0], sg.s[a1]) if a0 != a1 else 0.0
            gap_a = min(gap_a, sg.loop.perimeter - gap_a)
        if max(gap_a, gap_b) > 1.6 * spacing:
            mark = sg.mark()
            mb = _mid_param(sg, b0, b1) if b0 != b1 else None
            nb = b0 if mb is None else boundary_vertex(sg, sg.loop.point(mb), surf, 1e-9)
            if c.apex >= 0:
                na = c.apex
            else:
                ma = _mid_param(sg, a0, a1) if a0 != a1 else None
                na = a0 if ma is None else boundary_vertex(sg, sg.loop.point(ma), surf, 1e-9)
            kept = False
            if na != nb and (na, nb) not in c.rulings and not crosses_slit(sg, sg.uv[na], sg.uv[nb]):
                trial = c.rulings[:k + 1] + [(na, nb)] + c.rulings[k + 1:]
                if sg.region_consistent(trial, c.apex):
                    c.rulings = trial
                    changed = kept = True
                    k += 1
                    sg.touch()
            if not kept:                  # refused: S_G as it was (the new boundary points go)
                sg.undo_vertices(mark)
        k += 1
    return changed


def _mid_param(sg: Structure, p: int, q: int) -> float:
    fwd = sg.loop.arc(sg.s[p], sg.s[q])
    if fwd <= 0.5 * sg.loop.perimeter:
        return float(sg.s[p] + 0.5 * fwd)
    return float(sg.s[q] + 0.5 * (sg.loop.perimeter - fwd))
