"""Junction points between flat and curved regions (Sec. 2.5.1, Fig. 2.15–2.16).

For each curved region C and each of its two border rulings, θ_CF is the
dihedral angle there (S_P's angle at the ruling edge):

* θ_CF < θ_low  → the flat region grows: the border ruling is dropped (its
  junction points slide to the next ruling), while the angle stays < θ_low;
* θ_CF > θ_high → C grows by one ruling spacing into the flat region, so the
  simulation can smooth the angle out — only if the new ruling is admissible
  (it never sweeps a singular point or grip into C) and, when the junction
  point is shared with another region beyond, only if θ_CF > θ_opp.

If every ruling of C is under θ_low, C becomes flat.
"""
from __future__ import annotations

import math

import numpy as np

from paper_ros.geometry.pattern2d import locate, point_in_polygon
from paper_ros.sheet.geometric.remesh import boundary_vertex, ruling_test
from paper_ros.sheet.geometric.structure import BOUNDARY, Structure, edge_key
from paper_ros.sheet.geometric.surface_map import SurfaceMap
from paper_ros.sheet.geometric.tear_remesh import crosses_slit

SETTLE_FRAMES = 10   # frames a grown end is left before it may shrink (doubled per earlier shrink)
MAX_BACKOFF = 5      # an end's settle is at most settle_frames · 2^MAX_BACKOFF frames


def update_junctions(sg: Structure, surf: SurfaceMap, theta_low: float, theta_high: float,
                     rho_bound: float, settle_frames: int = SETTLE_FRAMES, eps_c: float | None = None,
                     theta0: float | None = None) -> dict:
    """Returns counts {'flattened', 'shrunk', 'grown', 'split'}; sg is edited.

    An end that has just grown is left ``settle_frames`` frames before it may
    shrink again: the new border ruling lies where S_P was flat, so its angle
    starts under θ_low and the simulation needs a few steps to spread the
    bend onto it ("enabling subsequent simulation steps to smooth out this
    angle"); without the wait the junction oscillates grow/shrink. The wait
    doubles each time that end has shrunk before (up to 2^MAX_BACKOFF): where
    the bend does not spread onto the new ruling (it stays compressed, or its
    angle falls back under θ_low), the end would otherwise give way and grow
    back every settle_frames + 1 frames, rebuilding S_P twice a cycle. For
    the same reason a ruling an end grew during its settle does not split C
    when it is inner (the end grew again beyond it): see _young.

    With ``eps_c`` and ``theta0``, a border ruling that S_P compresses by more
    than ε_c while it is bent less than θ0 is released too: a ruling is a
    straight line of the surface and cannot shorten, and a weakly bent one
    may change direction freely (Sec. 2.4.3) — the flat region that takes
    it over is then analysed for compression like any other. An inner ruling
    that gives way so splits its region in two."""

    def released(r):
        if surf.edge_angle(*r) < theta_low:
            return True
        if eps_c is None:
            return False
        if len(uv) <= max(r):          # a vertex made this step: S_P has no position for it yet
            return False
        a, b = r
        rest = math.dist(uv[a], uv[b])
        comp = (rest - math.dist(X[a], X[b])) / rest
        return comp > eps_c and surf.edge_angle(*r) < theta0

    uv, X = sg.uv.tolist(), surf.X[:len(sg.uv)].tolist()    # as lists: no numpy call per ruling
    out = {"flattened": 0, "shrunk": 0, "grown": 0, "split": 0}
    spacing = 1.0 / rho_bound
    for c in list(sg.curved):
        ang = [surf.edge_angle(*r) for r in c.rulings]
        if max(ang) < theta_low:
            sg.curved.remove(c)
            sg.retriangulate()
            out["flattened"] += 1
            continue
        inner = [k for k in range(1, len(c.rulings) - 1)
                 if eps_c is not None and not _young(c, k) and released(c.rulings[k])]
        if inner:
            # An inner ruling gives way: the region splits there, the face around it turns flat.
            k = inner[0]
            before, after = c.rulings[:k], c.rulings[k + 1:]
            sg.curved.remove(c)
            for part in (before, after):
                if len(part) >= 2:
                    sg.new_curved(part, apex=c.apex)
            sg.retriangulate()
            out["split"] += 1
            continue
        for side, end in enumerate((0, -1)):
            changed = False
            if c.settle[side] > 0:
                c.settle[side] -= 1
                if c.settle[side] == 0:
                    c.young[side] = 0
            while c.settle[side] == 0 and len(c.rulings) > 2 and released(c.rulings[end]):
                c.rulings.pop(end)
                changed = True
            if changed:
                c.swings[side] += 1
                out["shrunk"] += 1
                sg.retriangulate()
                continue
            theta_cf = surf.edge_angle(*c.rulings[end])
            if theta_cf > theta_high and c.blocked[side] != sg.version:
                grown = _grow(sg, surf, c, end, theta_cf, spacing)
                if grown:
                    c.settle[side] = settle_frames << min(c.swings[side], MAX_BACKOFF)
                    c.young[side] += 1
                    out["grown"] += 1
                    sg.retriangulate()   # the next test must see this region's new extent
                elif grown is False:
                    c.blocked[side] = sg.version   # geometry forbids it: retried once S_G changes
    return out


def _young(c, k: int) -> bool:
    """Whether ruling k of C grew during its end's current settle. Such a
    ruling lies where S_P was flat and starts under θ_low, like a grown border
    ruling; once the end grows again it is inner, and splitting C there would
    undo the growth the next frame (singular_unload seed 1 with 8 projection
    rounds: grow, grow, split, every three frames for 100 frames)."""
    return k < c.young[0] or k > len(c.rulings) - 1 - c.young[1]


def _outward(sg: Structure, v_border: int, v_next: int, step: float) -> float | None:
    """Parameter of the point one step beyond v_border, away from v_next."""
    if v_border == v_next or not (sg.flags[v_border] & BOUNDARY):
        return None
    fwd = sg.loop.arc(sg.s[v_border], sg.s[v_next])
    back = sg.loop.perimeter - fwd
    return float(sg.s[v_border] - step if fwd < back else sg.s[v_border] + step)


def _grow(sg: Structure, surf: SurfaceMap, c, end: int, theta_cf: float, spacing: float) -> bool | None:
    """Add one ruling beyond the border; False if no admissible ruling, None if the
    opposite-region rule says not now."""
    r0, r1 = c.rulings[end], c.rulings[end + 1 if end == 0 else end - 1]
    if c.apex >= 0:
        sb = _outward(sg, r0[1], r1[1], spacing)
        if sb is None:
            return False
        pa, pb = sg.uv[c.apex], sg.loop.point(sb)
    else:
        sa, sb = _outward(sg, r0[0], r1[0], spacing), _outward(sg, r0[1], r1[1], spacing)
        if sa is None or sb is None:
            return False
        pa, pb = sg.loop.point(sa), sg.loop.point(sb)
    # The flat region beyond the border: the one holding the point just outside it.
    mid_out = 0.5 * (pa + pb)
    if not len(sg.flat_tris):
        return False
    tri, w = locate(mid_out[None], sg.uv, sg.flat_tris)
    if w.min() <= 0.0:
        return False
    labels = sg.flat_regions()          # (after the cheaper test: half the calls end above)
    test = ruling_test(sg, int(labels[tri[0]]), spacing)
    allowed = (c.apex,) if c.apex >= 0 else ()
    if not test(pa, pb, allowed):
        return False
    # Nothing interior (singular point, grip) may be swept into C between r0 and the new
    # ruling, nor a crease or another region: the swept area lies in the one flat region.
    swept = np.array([sg.uv[r0[0]], sg.uv[r0[1]], pb, pa])
    obs = [o for o in sg.interior_obstacles() if o not in allowed and o not in r0]
    if any(point_in_polygon(sg.uv[o], swept) for o in obs):
        return False
    cen = swept.mean(axis=0)
    probes = np.vstack([cen[None], 0.5 * (swept + cen)])
    ptri, pw = locate(probes, sg.uv, sg.flat_tris)
    if pw.min() <= 1e-9 or np.any(labels[ptri] != labels[tri[0]]):
        return False
    for e in sg.creases | sg.sharp:
        if point_in_polygon(sg.uv[list(e)].mean(axis=0), swept):
            return False
    # Opposite-region rule (Fig. 2.16): a junction point shared with another region beyond F.
    theta_opp = _opposite_angle(sg, surf, c, r0)
    if theta_opp is not None and theta_cf <= theta_opp:
        return None              # the angles change frame to frame: not a lasting block
    snap = 0.2 * spacing
    a = c.apex if c.apex >= 0 else boundary_vertex(sg, pa, surf, snap)
    b = boundary_vertex(sg, pb, surf, snap)
    new = (a, b)
    if a == b or edge_key(*new) == edge_key(*r0) or crosses_slit(sg, sg.uv[a], sg.uv[b]):
        return False
    trial = [new] + c.rulings if end == 0 else c.rulings + [new]
    sg.touch()
    if not sg.region_consistent(trial, c.apex):
        return False
    c.rulings = trial
    return True


def _opposite_angle(sg: Structure, surf: SurfaceMap, c, r0) -> float | None:
    """Largest angle of another region's border (curved border ruling or crease)
    that shares a junction point of r0, if any."""
    best = None
    ends = {v for v in r0 if sg.flags[v] & BOUNDARY}
    for o in sg.curved:
        if o is c:
            continue
        for r in (o.rulings[0], o.rulings[-1]):
            if ends & set(r):
                a = surf.edge_angle(*r)
                best = a if best is None else max(best, a)
    for e in sg.creases | sg.sharp:
        if ends & set(e):
            a = surf.edge_angle(*e)
            best = a if best is None else max(best, a)
    return best
