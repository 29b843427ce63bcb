"""treat_compression of Algorithm 1 (Sec. 2.4.2–2.4.3): turn compressed flat
triangles into curved regions, inserting singular points where the new
rulings meet existing creases or curved regions.

Loop: most compressed flat triangle T_comp (ratio > ε_c) → strip
propagation (propagation.py) → borders → singular points for borders of
kind (c)/(d) (remesh.py) → the new region by the three remeshing cases →
retriangulate the flat domain → again, until no flat triangle is highly
compressed, or a per-frame budget is spent. A triangle where no valid
region exists is left to the physics (the thesis' "rare cases").
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numba
import numpy as np

from paper_ros.geometry.pattern2d import inside_polygon, locate, point_segment_distance, segments_cross
from paper_ros.sheet.geometric.compression import metric_tensors, min_compression_direction, stretch_analysis
from paper_ros.sheet.geometric.remesh import (
    RemeshFailed,
    boundary_vertex,
    conical_rulings,
    insert_in_curved,
    insert_on_flat_edge,
    parallel_rulings,
    ruling_test,
)
from paper_ros.sheet.geometric.strip_propagation import propagate
from paper_ros.sheet.geometric.structure import Structure, edge_key
from paper_ros.sheet.geometric.surface_map import SurfaceMap
from paper_ros.sheet.geometric.tear_remesh import lips_crossed


@dataclass
class CrumpleParams:
    eps_c: float
    theta0: float
    sigma: float
    rho_bound: float
    l_paper: float
    max_remesh: int = 4
    conflict_angle: float = 0.5
    max_new_singular: int = 1       # per frame: Algorithm 1 treats each flat region once a frame
    theta_low: float = 0.001
    ruling_compression: float = 0.005


class Deferred(RemeshFailed):
    """Would insert a singular point after this frame's quota: try next frame."""


@dataclass
class CrumpleLog:
    regions: int = 0
    singular: list = field(default_factory=list)    # new singular S_G vertices
    e_sing: list = field(default_factory=list)      # (pattern point, e_sing end p, end q) per new singular point
    cases: list = field(default_factory=list)       # ("parallel" | "conical" | "degenerate", borders)
    skipped: int = 0


def bending_compression(sg: Structure, surf: SurfaceMap, raw=None) -> tuple[np.ndarray, np.ndarray]:
    """Compression ratio of each flat S_G triangle that S_P does not share:
    the coarse ratio minus the largest in-plane compression of the S_P
    triangles inside it. What is left is chord shortening — the surface bends
    inside a triangle too coarse to follow (Sec. 2.4.2) — not the small
    membrane strain of the medium-stiffness physics."""
    ratio, vperp = raw if raw is not None else stretch_analysis(sg.uv, sg.x, sg.flat_tris)
    if not np.any(ratio > 0.0):
        return ratio, vperp       # nothing compressed: the membrane part can only lower it
    sp_ratio = surf.membrane_compression()
    tri, inside = surf.faces_in(sg.uv, sg.flat_tris)
    own = np.zeros(len(sg.flat_tris))
    np.maximum.at(own, tri[inside], np.clip(sp_ratio[inside], 0.0, None))
    return ratio - own, vperp


def treat_compression(sg: Structure, surf: SurfaceMap, rng: np.random.Generator, prm: CrumpleParams,
                      failed: dict) -> CrumpleLog:
    """Remesh compressed flat regions in place. ``failed`` maps a triangle's
    vertex triple to the ratio at which it last failed (kept by the caller
    across frames, so hopeless triangles are retried only when worse)."""
    log = CrumpleLog()
    spacing = 1.0 / prm.rho_bound
    for _ in range(prm.max_remesh):
        if not len(sg.flat_tris):
            break
        raw = stretch_analysis(sg.uv, sg.x, sg.flat_tris)
        if not np.any(raw[0] > prm.eps_c):
            break
        ratio, vperp = bending_compression(sg, surf, raw)
        keys = sg.memo("flat_keys", lambda: [tuple(t) for t in np.sort(sg.flat_tris, axis=1).tolist()])
        room = sg.memo("flat_inradius", lambda: _inradius(sg.uv, sg.flat_tris)) >= 0.25 * spacing
        last = np.array([failed.get(k, 0.0) for k in keys]) if failed else np.zeros(len(keys))
        ok = (ratio > prm.eps_c) & (ratio > 1.5 * last) & room
        if not ok.any():
            break
        t = int(np.argmax(np.where(ok, ratio, -np.inf)))
        sg.e_sing_log = []
        snapshot = copy.deepcopy(sg)
        regions_before = {tuple(c.rulings) for c in sg.curved}
        quota = len(log.singular) < prm.max_new_singular
        try:
            case = remesh_from(sg, surf, rng, prm, t, _region_direction(sg, surf, t, ratio, prm.eps_c), spacing,
                               quota)
            if len(sg.slits) and (not sg.tiles() or lips_crossed(sg)):
                # A band or fan that a tear's tip pokes into: its rulings each pass the
                # lips but a face between two of them overlaps the rest.
                raise RemeshFailed("the new region overlaps another across a tear")
            if any(sg.holds_obstacle(c) for c in sg.curved if tuple(c.rulings) not in regions_before):
                # A fan or band whose faces pass over a singular point (a torn-off part's S_G
                # starts flat around the singular points it inherits, pieces.py).
                raise RemeshFailed("the new region covers a singular point")
            log.regions += 1
            log.cases.append(case)
            log.singular += case[2]
            log.e_sing += [(sg.uv[v].copy(), p, q) for v, p, q in sg.e_sing_log if v in case[2]]
        except Deferred:
            sg.restore(snapshot)
            break
        except RemeshFailed:
            sg.restore(snapshot)
            failed[keys[t]] = float(ratio[t])
            log.skipped += 1
        except ValueError:      # the triangulator refused: crossing constraints — keep the old structure
            sg.restore(snapshot)
            failed[keys[t]] = float(ratio[t])
            log.skipped += 1
    treat_ruling_compression(sg, surf, rng, prm, log)
    return log


def treat_ruling_compression(sg: Structure, surf: SurfaceMap, rng, prm: CrumpleParams, log: CrumpleLog) -> None:
    """A strongly bent ruling (dihedral > θ0) that S_P shortens by more than ``ruling_compression``
    buckles: a singular point appears on it, drawn by the law of Sec. 2.4.3
    (uniform along e_sing, normal across), and the rulings beyond it converge
    to it (insert_in_curved with e_lim = e_sing). Rulings are straight lines
    of the surface; this is the compression a curved region cannot take by
    bending (its weakly bent rulings are released instead, junctions.py).
    At most the frame's remaining singular-point quota."""
    spacing = 1.0 / prm.rho_bound
    while len(log.singular) < prm.max_new_singular:
        best = None
        for ci, c in enumerate(sg.curved):
            if c.apex >= 0 or len(c.rulings) < 3:
                continue
            for k, (a, b) in enumerate(c.rulings):
                if surf.edge_angle(a, b) <= prm.theta0:
                    continue
                rest = math.dist(sg.uv[a], sg.uv[b])
                comp = (rest - math.dist(surf.X[a], surf.X[b])) / rest
                if comp > prm.ruling_compression and (best is None or comp > best[0]):
                    best = (comp, ci, k)
        if best is None or failed_ruling(sg, best):
            return
        _, ci, k = best
        sg.e_sing_log = []
        snapshot = copy.deepcopy(sg)
        c = sg.curved[ci]
        try:
            before, after = c.rulings[:k + 1], c.rulings[k:]
            if len(after) < 2:
                before, after = c.rulings[k:][::-1], c.rulings[:k + 1][::-1]
            sg.curved.pop(ci)
            if len(before) >= 2:
                sg.new_curved(before)
            part = sg.new_curved(after)
            s = insert_in_curved(sg, sg.curved.index(part), after[0], rng, surf, prm.theta0, prm.sigma, spacing)
            _drop_enclosed_sharp(sg)
            sg.retriangulate()
            log.singular.append(s)
            log.cases.append(("ruling", ("curved",), [s]))
            log.regions += 1
            log.e_sing += [(sg.uv[v].copy(), p, q) for v, p, q in sg.e_sing_log]
        except (RemeshFailed, ValueError):
            sg.restore(snapshot)
            sg.failed_rulings.add((sg.version, ci, k))
            return


def failed_ruling(sg: Structure, best) -> bool:
    return (sg.version, best[1], best[2]) in sg.failed_rulings


def _region_direction(sg: Structure, surf: SurfaceMap, t: int, ratio: np.ndarray, eps_c: float) -> np.ndarray:
    """v⊥ for T_comp.

    Under isometry the direction of minimal compression of a chord triangle is
    the surface's direction of zero curvature inside it. Read off the
    stretch tensor of one coarse triangle it is skewed by the triangle's shape
    (three chords fit a quadratic metric to a bend that is not one); it is
    taken instead as the least eigenvector of S_P's bending tensor over the
    compressed triangles of T_comp's flat region (SurfaceMap.curvature_tensor),
    and from their area-weighted stretch tensors if S_P is not bent there.
    """
    labels = sg.flat_regions()
    T = sg.flat_tris
    sel = (labels == labels[t]) & (ratio > eps_c)
    sel[t] = True
    tris = T[sel]

    K = surf.curvature_tensor(lambda pts: _inside_any(pts, sg.uv, tris))
    w, vec = np.linalg.eigh(K)
    if w[1] > 1e-12 and w[0] < 0.5 * w[1]:
        return vec[:, 0]
    C = metric_tensors(sg.uv, sg.x, T[sel])
    e1, e2 = sg.uv[T[sel, 1]] - sg.uv[T[sel, 0]], sg.uv[T[sel, 2]] - sg.uv[T[sel, 0]]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    return min_compression_direction(np.einsum("m,mij->ij", area, C))


def _inradius(uv: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Inradius 2A/perimeter of each triangle: a triangle thinner than a
    fraction of the ruling spacing has no room for a ruling, and its three
    chords say little about a direction."""
    a, b, c = uv[T[:, 0]], uv[T[:, 1]], uv[T[:, 2]]
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    per = np.linalg.norm(b - a, axis=1) + np.linalg.norm(c - b, axis=1) + np.linalg.norm(a - c, axis=1)
    return 2.0 * area / per


def _inside_any(pts: np.ndarray, uv: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Mask of points strictly inside one of the triangles."""
    a, b, c = uv[tris[:, 0]], uv[tris[:, 1]], uv[tris[:, 2]]
    d = pts[:, None, :] - a[None]
    ab, ac = (b - a)[None], (c - a)[None]
    det = ab[..., 0] * ac[..., 1] - ab[..., 1] * ac[..., 0]
    w1 = (d[..., 0] * ac[..., 1] - d[..., 1] * ac[..., 0]) / det
    w2 = (ab[..., 0] * d[..., 1] - ab[..., 1] * d[..., 0]) / det
    return ((w1 > 1e-9) & (w2 > 1e-9) & (1 - w1 - w2 > 1e-9)).any(axis=1)


def remesh_from(sg: Structure, surf: SurfaceMap, rng, prm: CrumpleParams, t: int, vperp: np.ndarray,
                spacing: float, may_add_singular: bool = True) -> tuple:
    """One strip from flat triangle t; returns (case, border kinds, new singular vertices)."""
    labels = sg.flat_regions()
    strip = propagate(sg, labels, t, vperp, lambda e: surf.edge_angle(*e) > prm.theta0)
    if strip is None:
        raise RemeshFailed("strip propagation looped")
    centre = sg.uv[sg.flat_tris[t]].mean(axis=0)
    kinds = tuple(b.kind for b in strip.borders)
    new_sing = []
    apices = []
    for b in strip.borders:
        if b.kind in ("flat", "curved") and not _conflicts(sg, b.edge, strip.vperp, prm.conflict_angle):
            continue   # the rulings run alongside it: no conflict, no singular point (junctions grow instead)
        if b.kind in ("flat", "curved") and not may_add_singular:
            raise Deferred("singular-point quota of this frame spent")
        if b.kind == "singular":
            apices.append(b.vertex)
        elif b.kind == "flat":
            s = insert_on_flat_edge(sg, b.edge, rng, surf, spacing)
            apices.append(s)
            new_sing.append(s)
        elif b.kind == "curved":
            s = insert_in_curved(sg, b.region, b.edge, rng, surf, prm.theta0, prm.sigma, spacing)
            apices.append(s)
            new_sing.append(s)
    if new_sing:
        sg.retriangulate()
    labels = sg.flat_regions()
    tri, _ = locate(centre[None], sg.uv, sg.flat_tris)
    region = int(labels[tri[0]])
    test = ruling_test(sg, region, spacing)
    snap = 0.25 * spacing

    def bent(p, q):
        return surf.bending_near(p, q, 0.5 * spacing) >= prm.theta_low

    if not apices:
        chords = parallel_rulings(sg, test, centre, strip.vperp, prm.rho_bound, prm.l_paper, bent)
        if len(chords) < 2:
            raise RemeshFailed("fewer than two admissible parallel rulings")
        rulings = []
        for p, q in chords:
            r = (boundary_vertex(sg, p, surf, snap), boundary_vertex(sg, q, surf, snap))
            if r[0] != r[1] and (not rulings or r != rulings[-1]):
                rulings.append(r)
        if len(rulings) < 2 or not sg.region_consistent(rulings):
            raise RemeshFailed("parallel rulings collapsed onto existing vertices or overlap")
        sg.new_curved(rulings)
        case = "parallel"
    elif len(apices) == 1:
        pts = conical_rulings(sg, test, apices[0], centre, prm.rho_bound, bent=bent)
        bs = []
        for q in pts:
            v = boundary_vertex(sg, q, surf, snap)
            if not bs or v != bs[-1]:
                bs.append(v)
        if len(bs) < 2:
            if not new_sing:
                raise RemeshFailed("fewer than two admissible conical rulings")
            case = "singular-only"
        else:
            rulings = [(apices[0], v) for v in bs]
            if not sg.region_consistent(rulings, apices[0]):
                raise RemeshFailed("the conical rulings would overlap")
            sg.new_curved(rulings, apex=apices[0])
            case = "conical"
    else:
        s1, s2 = apices
        if s1 == s2 or not _direct_ok(sg, s1, s2):
            if not new_sing:
                raise RemeshFailed("the degenerate edge between the two singular points is not admissible")
        else:
            sg.creases.add(edge_key(s1, s2))
        case = "degenerate"
    _drop_enclosed_sharp(sg)
    sg.retriangulate()
    return case, kinds, new_sing


def _conflicts(sg: Structure, edge: tuple, vperp: np.ndarray, min_angle: float) -> bool:
    """New rulings along v⊥ conflict with the edge met (Sec. 2.4.2 (c), (d)) when
    they cross it at more than ``min_angle``."""
    e = sg.uv[edge[1]] - sg.uv[edge[0]]
    cos = abs(float(e @ vperp)) / max(float(np.linalg.norm(e)), 1e-300)
    return np.arccos(min(cos, 1.0)) > min_angle


def _direct_ok(sg: Structure, s1: int, s2: int) -> bool:
    """A crease between two singular points crosses no S_G edge and passes by no other vertex."""
    if edge_key(s1, s2) in sg.segments():
        return False
    seg = np.array(sorted(sg.segments()), np.int64).reshape(-1, 2)
    keep = ~np.isin(seg, [s1, s2]).any(axis=1)
    if segments_cross(sg.uv[s1], sg.uv[s2], sg.uv[seg[keep, 0]], sg.uv[seg[keep, 1]]).any():
        return False
    others = np.array([v for v in range(sg.n) if v not in (s1, s2)])
    return not len(others) or float(np.min(point_segment_distance(sg.uv[others], sg.uv[s1], sg.uv[s2]))) > 1e-5


def _drop_enclosed_sharp(sg: Structure) -> None:
    """Sharp flat–flat edges now inside a curved face are no longer edges of the flat domain."""
    if not sg.sharp or not sg.curved_faces():
        return
    edges = list(sg.sharp)
    fidx, fends = sg.curved_face_index()
    drop = _enclosed(np.array(edges, np.int64), np.ascontiguousarray(sg.uv, float), fidx, fends)
    for e, d in zip(edges, drop.tolist()):
        if d:
            sg.sharp.discard(e)


@numba.njit(cache=True)
def _enclosed(E, uv, fidx, fends):
    """(k,) bool: is edge E[i] (a < b) an edge of a curved face (fidx[fends[j−1]:fends[j]]),
    or is its midpoint inside one (point_in_polygon's even-odd test)?"""
    out = np.zeros(E.shape[0], np.bool_)
    start = 0
    for j in range(fends.shape[0]):
        m = fends[j] - start
        poly = np.empty((m, 2))
        for i in range(m):
            poly[i, 0], poly[i, 1] = uv[fidx[start + i], 0], uv[fidx[start + i], 1]
        for k in range(E.shape[0]):
            if out[k]:
                continue
            a, b = E[k, 0], E[k, 1]
            for i in range(m):
                p, q = fidx[start + (i - 1) % m], fidx[start + i]
                if min(p, q) == a and max(p, q) == b:
                    out[k] = True
                    break
            if not out[k]:
                mx, my = (uv[a, 0] + uv[b, 0]) / 2.0, (uv[a, 1] + uv[b, 1]) / 2.0
                out[k] = inside_polygon(mx, my, poly)
        start = fends[j]
    return out
