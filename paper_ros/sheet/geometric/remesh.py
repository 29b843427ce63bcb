"""Local remeshing of a flat region around a strip (Sec. 2.4.2, Step 2;
Fig. 2.9–2.12) and the insertion of singular points (Sec. 2.4.3, Fig. 2.14).

The strip's two borders decide the new region:

* two boundary edges → parallel rulings along v⊥, endpoints where the lines
  leave the sheet (``parallel_rulings``);
* a boundary edge and a singular point s → conical rulings from s
  (``conical_rulings``);
* two singular points → a degenerate region, the single edge (s₁, s₂).

The extremal rulings r_lim1, r_lim2 are the last lines, scanning away from
T_comp, that stay inside the flat region, cross no S_G edge and pass by no
singular or gripped vertex. The number of rulings keeps ρ_bound on the
boundary; endpoints on ∂S get their 3D position by cubic interpolation
along the S_P boundary.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from paper_ros.geometry.pattern2d import crosses_one, locate_each, outline_param, point_in_polygon, segment_distance
from paper_ros.sheet.geometric.structure import BOUNDARY, SINGULAR, Structure, edge_key, n_rulings
from paper_ros.sheet.geometric.surface_map import SurfaceMap


class RemeshFailed(RuntimeError):
    """No valid region could be built here this frame (the physics goes on)."""


class RulingTest:
    """Is a candidate ruling p–q admissible in flat region ``region``?

    All the tests of one candidate run in one numba call (``_ruling_ok``): the
    strip scans of remesh_from and the junction growth ask thousands a second."""

    SAMPLES = np.linspace(0.04, 0.96, 13)     # along the line, each in a flat triangle of the region

    def __init__(self, sg: Structure, labels: np.ndarray, region: int, spacing: float):
        self.sg, self.labels, self.region, self.spacing = sg, labels, region, spacing

        self.seg = sg.inner_segment_array()
        self.obstacles = np.asarray(sg.memo("obstacles", sg.interior_obstacles), np.int64).reshape(-1)
        self._T = np.ascontiguousarray(sg.flat_tris, np.int64).reshape(-1, 3)
        self.tri_in_region = np.ascontiguousarray(labels == region)
        L = getattr(sg, "slits", None)
        L = np.zeros((0, 2, 2)) if L is None else np.asarray(L, float).reshape(-1, 2, 2)
        self._slit_a, self._slit_b = np.ascontiguousarray(L[:, 0]), np.ascontiguousarray(L[:, 1])
        self._none = np.zeros(0, np.int64)

    def __call__(self, p: np.ndarray, q: np.ndarray, allowed: tuple = ()) -> bool:
        lp = self.sg.loop
        return bool(_ruling_ok(np.asarray(p, float), np.asarray(q, float), float(self.spacing),
                               lp.a, lp.b, lp.cum, lp.seg_len, float(lp.perimeter),
                               self._slit_a, self._slit_b, np.ascontiguousarray(self.sg.uv, float), self.seg,
                               np.array(allowed, np.int64) if allowed else self._none, self.obstacles,
                               self.SAMPLES, self._T, self.tri_in_region))


def ruling_test(sg: Structure, region: int, spacing: float) -> RulingTest:
    """RulingTest for flat region ``region`` of S_G as it is (labels: sg.flat_regions()),
    kept until S_G's flat triangles change (Structure.FLAT_CACHE): junction growth asks
    for the same region's test many times a frame."""
    tests = sg.memo("ruling_tests", dict)
    key = (region, spacing)
    if key not in tests:
        tests[key] = RulingTest(sg, sg.flat_regions(), region, spacing)
    return tests[key]


@numba.njit(cache=True)
def _ruling_ok(p, q, spacing, LA, LB, cum, seg_len, perimeter, slit_a, slit_b, uv, seg, allowed, obstacles,
               samples, T, tri_in_region):
    """RulingTest, in order: long enough; not along the boundary; across no tear lip;
    across no inner S_G edge (those ending at an allowed vertex excepted); passing no
    obstacle (singular point, grip) closer than 0.3 spacing; every sample inside a
    flat triangle of the region (barycentric weights > −1e-9)."""
    d0, d1 = q[0] - p[0], q[1] - p[1]
    if np.sqrt(d0 * d0 + d1 * d1) < 0.5 * spacing:
        return False
    mid = np.empty(2)
    mid[0], mid[1] = 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])
    if outline_param(LA, LB, cum, seg_len, perimeter, mid)[1] < 0.25 * spacing:
        return False                                     # runs along the boundary: not a ruling
    for i in range(slit_a.shape[0]):
        if crosses_one(p[0], p[1], q[0], q[1], slit_a[i, 0], slit_a[i, 1], slit_b[i, 0], slit_b[i, 1], 1e-10):
            return False                                 # across a tear's gap
    for i in range(seg.shape[0]):
        a, b = seg[i, 0], seg[i, 1]
        skip = False
        for v in allowed:
            if a == v or b == v:
                skip = True
        if not skip and crosses_one(p[0], p[1], q[0], q[1], uv[a, 0], uv[a, 1], uv[b, 0], uv[b, 1], 1e-10):
            return False
    for o in obstacles:
        skip = False
        for v in allowed:
            if o == v:
                skip = True
        if skip:
            continue
        if segment_distance(uv[o, 0], uv[o, 1], p[0], p[1], d0, d1) < 0.3 * spacing:
            return False
    k = samples.shape[0]
    pts = np.empty((k, 2))
    for i in range(k):
        pts[i, 0] = p[0] + samples[i] * d0
        pts[i, 1] = p[1] + samples[i] * d1
    tri, _ = locate_each(pts, uv, T)
    for i in range(k):
        if not tri_in_region[tri[i]]:
            return False
    for i in range(k):
        t = tri[i]
        a0, a1 = uv[T[t, 0], 0], uv[T[t, 0], 1]
        ba0, ba1 = uv[T[t, 1], 0] - a0, uv[T[t, 1], 1] - a1
        ca0, ca1 = uv[T[t, 2], 0] - a0, uv[T[t, 2], 1] - a1
        pa0, pa1 = pts[i, 0] - a0, pts[i, 1] - a1
        det = ba0 * ca1 - ba1 * ca0
        w1 = (pa0 * ca1 - pa1 * ca0) / det
        w2 = (ba0 * pa1 - ba1 * pa0) / det
        if not (w1 > -1e-9 and w2 > -1e-9 and 1 - w1 - w2 > -1e-9):
            return False
    return True


def boundary_vertex(sg: Structure, p: np.ndarray, surf: SurfaceMap, snap: float) -> int:
    """S_G vertex on ∂S at (or snapped to an existing one near) pattern point p."""
    s, _ = sg.loop.param(p)
    ids = sg.boundary_ids()
    if len(ids):
        d = np.abs(np.mod(sg.s[ids] - s + 0.5 * sg.loop.perimeter, sg.loop.perimeter) - 0.5 * sg.loop.perimeter)
        i = int(np.argmin(d))
        if d[i] < snap:
            return int(ids[i])
    return sg.add_vertex(sg.loop.point(s), surf.x_on_boundary(s), BOUNDARY)


def parallel_rulings(sg: Structure, test: RulingTest, centre: np.ndarray, vperp: np.ndarray,
                     rho_bound: float, l_paper: float, bent=None) -> list:
    """Chords (p, q) parallel to v⊥ between r_lim1 and r_lim2 (pattern points).

    ``bent(p, q)`` → bool: is S_P bent along that chord? The band is trimmed
    at both ends to where it is ("the deformation may not affect the whole
    region", Sec. 2.4.2); the chord through T_comp always stays."""
    v = np.array([-vperp[1], vperp[0]])
    sp = test.spacing
    step = 0.25 * sp

    def chord(o):
        ch = sg.loop.chord(centre + o * v, vperp)
        if ch is None:
            return None
        p, q = ch
        mid = 0.5 * (p + q)
        if sg.loop.param(mid)[1] < sp or not test(p, q):
            return None
        return p, q

    if chord(0.0) is None:
        raise RemeshFailed("the line through T_comp along v⊥ is not admissible")
    lo = hi = 0.0
    while hi < l_paper and chord(hi + step) is not None:
        hi += step
    while lo > -l_paper and chord(lo - step) is not None:
        lo -= step
    if bent is not None:
        while hi > 0.0 and not bent(*chord(hi)):
            hi = max(0.0, hi - step)
        while lo < 0.0 and not bent(*chord(lo)):
            lo = min(0.0, lo + step)
    if hi - lo < 0.5 * sp:
        raise RemeshFailed("the admissible band is narrower than half the boundary spacing")
    p0, q0 = chord(lo)
    p1, q1 = chord(hi)
    n = max(n_rulings(np.linalg.norm(p1 - p0), rho_bound), n_rulings(np.linalg.norm(q1 - q0), rho_bound))
    out = []
    for o in np.linspace(lo, hi, n):
        c = chord(o)
        if c is not None:
            out.append(c)
    return out


def conical_rulings(sg: Structure, test: RulingTest, apex: int, towards: np.ndarray,
                    rho_bound: float, allowed: tuple = (), bent=None) -> list:
    """Boundary points b of rulings (apex, b) fanning from the apex towards
    ``towards``, trimmed like parallel_rulings to where S_P is bent."""
    s_uv = sg.uv[apex]
    phi0 = math.atan2(*(towards - s_uv)[::-1])
    allowed = tuple(allowed) + (apex,)

    def hit(phi):
        d = np.array([math.cos(phi), math.sin(phi)])
        ch = sg.loop.chord(s_uv + 1e-9 * d, d)
        if ch is None:
            return None
        q = ch[1]
        return q if test(s_uv, q, allowed) else None

    if hit(phi0) is None:
        raise RemeshFailed("the ray from the singular point through T_comp is not admissible")
    dphi = 0.02
    hi = lo = phi0
    while hi - phi0 < 0.5 * math.pi and hit(hi + dphi) is not None:
        hi += dphi
    while phi0 - lo < 0.5 * math.pi and hit(lo - dphi) is not None:
        lo -= dphi
    if bent is not None:
        while hi > phi0 and not bent(s_uv, hit(hi)):
            hi = max(phi0, hi - dphi)
        while lo < phi0 and not bent(s_uv, hit(lo)):
            lo = min(phi0, lo + dphi)
    q_lo, q_hi = hit(lo), hit(hi)
    s_lo, s_hi = sg.loop.param(q_lo)[0], sg.loop.param(q_hi)[0]
    arc = sg.loop.arc(s_lo, s_hi)
    if arc > 0.5 * sg.loop.perimeter:        # the fan runs the other way round
        s_lo, s_hi, arc = s_hi, s_lo, sg.loop.perimeter - arc
    if arc < 0.5 * test.spacing:
        raise RemeshFailed("the admissible fan is too narrow")
    n = n_rulings(arc, rho_bound)
    pts = sg.loop.point(s_lo + arc * np.linspace(0.0, 1.0, n))
    return [q for q in pts if test(s_uv, q, allowed)]


# ---------------------------------------------------------------- singular points
def sample_near_edge(rng: np.random.Generator, p: np.ndarray, q: np.ndarray, sigma: float) -> np.ndarray:
    """χ(s̄) ∝ exp(−d²/σ²): uniform along the edge, normal across it (std σ/√2), Sec. 2.4.3."""
    t = rng.uniform()
    e = q - p
    n = np.array([-e[1], e[0]]) / max(float(np.linalg.norm(e)), 1e-300)
    return p + t * e + rng.normal(0.0, sigma / math.sqrt(2.0)) * n


def insert_on_flat_edge(sg: Structure, edge: tuple, rng: np.random.Generator, surf: SurfaceMap,
                        spacing: float) -> int:
    """Singular point at a random position on e_lim shared by two flat regions
    (e_sing = e_lim); the edge becomes a degenerate one-ruling region."""
    a, b = edge
    pa, pb = sg.uv[a], sg.uv[b]
    L = float(np.linalg.norm(pb - pa))
    if L < spacing:
        # Singular points are kept for good: on a short edge each new one would land
        # between the last two, halving the gap frame after frame (0.46 mm → 22 µm
        # in five frames of progressive_crumple), a pile of slivers S_P cannot bend.
        raise RemeshFailed("e_lim is shorter than the boundary spacing: no room for a singular point")
    margin = min(0.45, 0.5 * spacing / L)
    for _ in range(20):
        t = rng.uniform()
        if margin <= t <= 1 - margin:
            break
    else:
        t = 0.5
    p = pa + t * (pb - pa)
    if sg.loop.param(p)[1] < 0.3 * spacing:
        raise RemeshFailed("e_lim runs along the boundary")
    s = sg.add_vertex(p, surf.x_at(p), SINGULAR)
    sg.e_sing_log.append((s, pa.copy(), pb.copy()))
    k = edge_key(a, b)
    sg.sharp.discard(k)
    sg.creases.discard(k)
    sg.creases |= {edge_key(a, s), edge_key(s, b)}
    if k in sg.crease_rest:                      # a pre-set crease keeps its fold on both halves
        rest = sg.crease_rest.pop(k)
        sg.crease_rest[edge_key(a, s)] = sg.crease_rest[edge_key(s, b)] = rest
    return s


def insert_in_curved(sg: Structure, ci: int, e_lim: tuple, rng: np.random.Generator, surf: SurfaceMap,
                     theta0: float, sigma: float, spacing: float) -> int:
    """Singular point inside curved region C met by the strip at its border
    ruling e_lim (Fig. 2.8d, 2.13, 2.14 left/middle).

    e_sing is the first ruling from e_lim on with a dihedral angle > θ0 (the
    last one if none); the point is drawn near it. The rulings from e_lim up
    to e_sup (the next ruling over θ0, or C's far border) are replaced by
    cones with apex s — the weakly bent ones before e_sing may change
    direction freely, as flat paper does — and the triangle (s, e_sup) is
    the flat transition to the rest of C.
    """
    c = sg.curved[ci]
    R = list(c.rulings)
    if edge_key(*R[0]) != edge_key(*e_lim):
        R = R[::-1]
    ang = [surf.edge_angle(*r) for r in R]
    k = next((i for i, a in enumerate(ang) if a > theta0), len(R) - 1)
    sup = next((i for i in range(k + 1, len(R)) if ang[i] > theta0), len(R) - 1)
    hole = _hole_polygon(sg, c, R, sup)
    a, b = R[k]
    p = None
    for _ in range(32):
        cand = sample_near_edge(rng, sg.uv[a], sg.uv[b], sigma)
        if not point_in_polygon(cand, sg.uv[hole]) or sg.loop.param(cand)[1] < 0.5 * spacing:
            continue
        if np.min(np.linalg.norm(sg.uv - cand, axis=1)) < 0.3 * spacing:
            continue
        p = cand
        break
    if p is None:
        raise RemeshFailed("no admissible position for the singular point near e_sing")
    s = sg.add_vertex(p, surf.x_at(p), SINGULAR)
    sg.e_sing_log.append((s, sg.uv[a].copy(), sg.uv[b].copy()))
    keep = R[sup:]
    if c.apex >= 0:
        fan_b = [R[0][1]] + sg.boundary_chain(R[0][1], R[sup][1], (c.apex,)) + [R[sup][1]]
        sg.creases.add(edge_key(s, c.apex))
        fans = [fan_b]
    else:
        a0, b0 = R[0]
        a1, b1 = R[sup]
        fan_a = [a0] + sg.boundary_chain(a0, a1, (b0, b1)) + [a1] if a0 != a1 else [a0]
        fan_b = [b0] + sg.boundary_chain(b0, b1, (a0, a1)) + [b1] if b0 != b1 else [b0]
        fans = [fan_a, fan_b]
    if len(keep) >= 2:
        c.rulings = keep
    else:
        sg.curved.pop(ci)
    for f in fans:
        if len(f) >= 2:
            sg.new_curved([(s, v) for v in f], apex=s)
    sg.touch()
    return s


def _hole_polygon(sg: Structure, c, R: list, sup: int) -> list:
    """Pattern polygon of C between R[0] and R[sup]."""
    if c.apex >= 0:
        b0, b1 = R[0][1], R[sup][1]
        return [c.apex, b0] + sg.boundary_chain(b0, b1, (c.apex,)) + [b1]
    (a0, b0), (a1, b1) = R[0], R[sup]
    side_a = [a0] + (sg.boundary_chain(a0, a1, (b0, b1)) if a0 != a1 else []) + ([a1] if a1 != a0 else [])
    side_b = [b1] + (sg.boundary_chain(b1, b0, (a0, a1)) if b0 != b1 else []) + ([b0] if b0 != b1 else [])
    return side_a + side_b
