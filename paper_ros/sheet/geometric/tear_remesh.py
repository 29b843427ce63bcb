"""S_G kept consistent while a tear advances (Sec. 3.3.3, "Remeshing", Fig. 3.20–3.23).

A tear step s_t → s_{t+1} changes the outline (torn_outline.py: a notch of
small width whose lips are new boundary). ``retear`` moves S_G onto the new
outline:

* boundary vertices take their parameter on the new loop; one that the notch
  leaves in its gap — the start point s_0, a straight tear's former tip s_t
  (Fig. 3.20 left) — is removed, unless a ruling or crease ends there: that
  end moves onto the lip on its own side;
* every corner of the new outline (the mouth, the lips' turning points where
  the path turns by more than ε_a — Fig. 3.20 right — and the tip) becomes an
  S_G boundary vertex, so the tip and each inward corner are candidate points;
* curved regions (cases 1–2): a ruling the step crosses is released and the
  face the tip lands in is split, so the region divides at the tear into
  parts that each keep ≥ 2 rulings (a part that no longer tiles its area
  turns flat). Case 2: the hole left around the tip (its face, the run of
  crossed rulings it ends and the weakly bent rulings beside it, up to
  e_sup) gets cones with apex the tip over each side's boundary chain, as a
  singular point in a curved region does (Fig. 2.14), with flat transition
  triangles to the parts. Case 1: when the next step starts at the apex of
  such cones and ends inside them, they follow: their rulings are re-aimed
  at the new tip. Rulings of the cones that would run along the outline or
  across a lip are left out, and a region whose rulings a corner snap swung
  across another's goes flat (``_untangle``);
* flat regions (case 3): the coarse triangulation is redone over the new
  outline; edges between flat regions (and pre-set creases) that the step
  crosses are dropped.
"""
from __future__ import annotations

import numpy as np

from paper_ros.geometry.pattern2d import (
    OutlineLoop,
    edges_crossing,
    point_in_polygon,
    segment_reaches_into,
    segments_cross,
)
from paper_ros.sheet.geometric.structure import BOUNDARY, CORNER, Structure, edge_key

ON_LOOP = 1e-9       # m: a vertex this close to the outline lies on it


def _split_regions(sg: Structure, steps: list, skip: set, bent=None) -> list:
    """For each curved region (but those in ``skip``), (region, parts, holes): its
    rulings cut where a step crosses a ruling or runs into a face, and for each
    tip s_{t+1} landing in a face, (s_{t+1}, lo, hi): the rulings bounding the
    tip's hole (case 2, ``_tip_cones``). ``bent(a, b)``: whether ruling a–b is bent
    past θ0; the hole then also takes the weakly bent rulings on each side, up to
    e_sup (``_widen``). Computed on the old outline."""
    out = []
    starts = [p for p, _ in steps]
    for c in sg.curved:
        if c.rid in skip:
            continue
        faces = sg.region_faces(c)
        cross = np.zeros(len(c.rulings), bool)
        cut_after = set()
        R = np.array(c.rulings, np.int64)
        tips = []
        for p, q in steps:
            cross |= segments_cross(p, q, sg.uv[R[:, 0]], sg.uv[R[:, 1]])
            for k, f in enumerate(faces):
                if segment_reaches_into(p, q, sg.uv[f]):
                    cut_after.add(k)
            if not any(np.allclose(q, p2, atol=ON_LOOP, rtol=0.0) for p2 in starts):
                k = next((k for k, f in enumerate(faces) if point_in_polygon(q, sg.uv[f])), None)
                if k is not None:
                    tips.append((q, k))
        if not cross.any() and not cut_after:
            continue
        holes = []
        gone = cross.copy()                 # rulings that no part keeps
        for q, k in tips:
            # The hole: the tip's face and the run of crossed rulings it ends (Fig. 3.22, as
            # Fig. 2.14's e_lim … e_sup); its first and last rulings give the fans their ends.
            lo, hi = k, k + 1
            while lo > 0 and cross[lo] and cross[lo - 1]:
                lo -= 1
            while hi < len(c.rulings) - 1 and cross[hi] and cross[hi + 1]:
                hi += 1
            if bent is not None:
                lo, hi = _widen(c.rulings, lo, hi, bent)
                gone[lo + 1:hi] = True
            holes.append((q, c.rulings[lo], c.rulings[hi]))
        parts, cur = [], []
        for k, r in enumerate(c.rulings):
            if gone[k]:
                parts.append(cur)
                cur = []
                continue
            cur.append(r)
            if k in cut_after:
                parts.append(cur)
                cur = []
        parts.append(cur)
        out.append((c, [p for p in parts if len(p) >= 2], holes))
    return out


def _widen(rulings: list, lo: int, hi: int, bent) -> tuple[int, int]:
    """The hole lo … hi grown over the weakly bent rulings beside it, on each side up
    to e_sup: the next ruling bent past θ0, or the region's border ruling (Sec.
    2.4.3; case 2 of Sec. 3.3.3 remeshes "as for a singular point"). Weakly bent
    paper may change its ruling directions freely; e_sup stays, the flat transition
    to the rest of the region."""
    while lo > 0 and not bent(*rulings[lo]):
        lo -= 1
    while hi < len(rulings) - 1 and not bent(*rulings[hi]):
        hi += 1
    return lo, hi


def _tip_fans(sg: Structure, steps: list) -> list:
    """Case 1 (Fig. 3.21): cones whose apex is a step's start s_t (a tip's cones,
    _tip_cones) with s_{t+1} inside one of them: [(region, s_{t+1}), …]. Their apex
    moves to s_{t+1}; cones at s_t that s_{t+1} is not inside are in the list too,
    with None: they go flat with their apex."""
    out = []
    for p, q in steps:
        fans = [c for c in sg.curved if c.apex >= 0 and sg.flags[c.apex] & BOUNDARY
                and np.linalg.norm(sg.uv[c.apex] - p) < ON_LOOP]
        inside = any(point_in_polygon(q, sg.uv[f]) for c in fans for f in sg.region_faces(c))
        out += [(c, q if inside else None) for c in fans]
    return out


def _fan(sg: Structure, tip: int, ends: list, snap: float) -> list:
    """Regions of rulings (tip, v) over the boundary vertices ``ends`` in order: a ruling
    that runs along the outline (a lip's own corners) breaks the fan; each run of ≥ 2
    rulings that tiles its faces is one cone with apex the tip."""
    runs, cur = [], []
    for v in ends:
        ok = v != tip and sg.flags[v] & BOUNDARY and \
            sg.loop.param(0.5 * (sg.uv[tip] + sg.uv[v]))[1] > max(snap, 10 * ON_LOOP)
        if ok:
            cur.append((tip, v))
        else:
            runs.append(cur)
            cur = []
    runs.append(cur)
    return [r for r in runs if len(r) >= 2 and sg.region_consistent(r, tip)]


def _tip_cones(sg: Structure, c, q: np.ndarray, lo: tuple, hi: tuple, snap: float) -> None:
    """Case 2 (Fig. 3.22): s_{t+1} inside curved region c. As for a singular point in a
    curved region (Sec. 2.4.3, remesh.insert_in_curved), the rulings of the tip's hole
    (lo … hi) make way for cones with apex s_{t+1} over each side's boundary chain
    between lo's and hi's ends; the triangles (s_{t+1}, lo) and (s_{t+1}, hi) are the
    flat transitions to the rest of c. A side is the apex of a conical c: no fan there."""
    tip = vertex_at(sg.uv, q)
    if tip < 0:
        return
    (a0, b0), (a1, b1) = lo, hi
    sides = [(b0, b1, (a0, a1))]
    if c.apex < 0:
        sides.append((a0, a1, (b0, b1)))
    for u, w, avoid in sides:
        if not (sg.flags[u] & BOUNDARY and sg.flags[w] & BOUNDARY):
            continue
        ends = [u] if u == w else [u] + sg.boundary_chain(u, w, avoid) + [w]
        for rulings in _fan(sg, tip, ends, snap):
            sg.new_curved(rulings, apex=tip)


def _follow_tip(sg: Structure, c, q: np.ndarray, rename: dict, snap: float) -> None:
    """Case 1: the cone's rulings re-aimed from s_t to the new tip s_{t+1}."""
    tip = vertex_at(sg.uv, q)
    if tip < 0:
        return
    for rulings in _fan(sg, tip, [rename.get(b, b) for _, b in c.rulings], snap):
        sg.new_curved(rulings, apex=tip)


def _snap_to_corners(sg: Structure, snap: float, keep: set) -> dict:
    """Merge boundary vertices that lie within ``snap`` (along the outline) of a
    corner into that corner; rename them in creases and fold edges. Returns
    the renaming (old vertex → corner) for the rulings."""
    if snap <= 0.0:
        return {}
    corners = np.nonzero(sg.flags & CORNER)[0]
    rename = {}
    for i in np.nonzero(sg.flags & BOUNDARY)[0]:
        if sg.flags[i] & CORNER or i in keep or not len(corners):
            continue
        d = np.abs(np.mod(sg.s[corners] - sg.s[i] + 0.5 * sg.loop.perimeter, sg.loop.perimeter)
                   - 0.5 * sg.loop.perimeter)
        k = int(np.argmin(d))
        if d[k] < snap:
            rename[int(i)] = int(corners[k])
            sg.flags[corners[k]] |= sg.flags[i] & ~CORNER
            sg.flags[i] = 0
    if rename:
        def r(e):
            return edge_key(rename.get(e[0], e[0]), rename.get(e[1], e[1]))
        sg.sharp = {r(e) for e in sg.sharp if r(e)[0] != r(e)[1]}
        rest = {r(e): v for e, v in sg.crease_rest.items()}
        sg.creases = {r(e) for e in sg.creases if r(e)[0] != r(e)[1]}
        sg.crease_rest = {e: v for e, v in rest.items() if e in sg.creases}
    return rename


def _renamed(rulings: list, rename: dict) -> list:
    """Rulings with merged vertices renamed; degenerate and repeated ones dropped."""
    out = []
    for a, b in rulings:
        r = (rename.get(a, a), rename.get(b, b))
        if r[0] != r[1] and (not out or r != out[-1]):
            out.append(r)
    return out


def _lip_param(loop: OutlineLoop, p: np.ndarray, other: np.ndarray, steps: list, gap: float) -> float:
    """Outline parameter for a ruling end p that a tear left in its gap: the
    point of the lip on the side of the tear where the ruling's other end lies
    (a ruling nearly along the tear would pick the wrong lip by distance alone)."""
    k = int(np.argmin([float(np.linalg.norm(p - _closest(p, a, b))) for a, b in steps]))
    a, b = steps[k]
    d = (b - a) / max(float(np.linalg.norm(b - a)), 1e-300)
    n = np.array([-d[1], d[0]])
    side = 1.0 if n @ (other - p) >= 0.0 else -1.0
    s, _ = loop.param(p + side * gap * n + 0.5 * gap * d)     # in the material on that side
    return s


def _closest(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0))
    return a + t * ab


def lips_crossed(sg: Structure) -> bool:
    """Does any ruling, crease or fold edge of S_G cross a tear lip?"""
    if not len(sg.slits):
        return False
    E = sg.rulings() + sorted(sg.creases) + sorted(sg.sharp)
    return bool(_across_lips(sg, E).any())


def _across_lips(sg: Structure, E) -> np.ndarray:
    """(k,) mask: which of the S_G edges E cross a tear lip."""
    return edges_crossing(sg.uv, E, sg.slits[:, 0], sg.slits[:, 1])


def clear_lips(sg: Structure) -> None:
    """No S_G edge may cross a lip once the lips have moved (an edge that ended at
    the old tip, a ruling whose end went to a lip): sharp edges and creases that
    do are dropped, a curved region is split at a ruling that does. Touches S_G
    when it changes anything; a no-op on a sheet without tears."""
    if not len(sg.slits):
        return
    changed = False
    sharp = list(sg.sharp)
    for e, bad in zip(sharp, _across_lips(sg, sharp)):
        if bad:
            sg.sharp.discard(e)
            changed = True
    creases = list(sg.creases)
    for e, bad in zip(creases, _across_lips(sg, creases)):
        if bad:
            sg.creases.discard(e)
            sg.crease_rest.pop(e, None)
            changed = True
    for c in list(sg.curved):
        bad = np.nonzero(_across_lips(sg, c.rulings))[0].tolist()
        if not bad:
            continue
        changed = True
        sg.curved.remove(c)
        cuts = [-1] + bad + [len(c.rulings)]
        for k0, k1 in zip(cuts[:-1], cuts[1:]):
            part = c.rulings[k0 + 1:k1]
            if len(part) >= 2 and sg.region_consistent(part, c.apex):
                sg.new_curved(part, apex=c.apex)
    if changed:
        sg.touch()


def _ends(sg: Structure) -> dict:
    """Boundary vertex → the other end of one ruling, crease or fold edge that ends there."""
    other = {}
    for r in sg.rulings() + sorted(sg.creases) + sorted(sg.sharp):
        a, b = r
        other.setdefault(a, b)
        other.setdefault(b, a)
    return other


def retear(sg: Structure, outline: np.ndarray, steps: list, x_at, gap: float,
           keep: set = frozenset(), snap: float = 0.0, cones: bool = True, bent=None) -> np.ndarray | None:
    """Move S_G onto the torn ``outline`` after the tear ``steps`` [(s_t, s_{t+1}), …]
    (pattern points). ``x_at(uv)`` gives the current surface point; a boundary
    vertex closer than ``snap`` to a corner of the new outline (a mouth, a lip's
    turn, a tip) merges into it, so no sliver edge is left beside a tear.
    ``cones``: a tip landing in a curved region gets cones around it (case 2), a
    tip's cones follow it (case 1); without, those areas go flat. ``bent(a, b)``
    (S_G vertex ids, before the tear): whether ruling a–b is bent past θ0; given,
    a tip's hole in a curved region reaches e_sup on each side (``_widen``).
    Returns the compaction's old → new vertex map (None when no vertex went)."""
    moving = _tip_fans(sg, steps)
    for c, _ in moving:
        sg.curved.remove(c)
    split = _split_regions(sg, steps, skip={c.rid for c, _ in moving}, bent=bent if cones else None)
    for c, parts, _ in split:
        sg.curved.remove(c)
    for a, b in list(sg.sharp):
        if any(segments_cross(p, q, sg.uv[[a]], sg.uv[[b]])[0] for p, q in steps):
            sg.sharp.discard((a, b))
    for e in list(sg.creases):
        if any(segments_cross(p, q, sg.uv[[e[0]]], sg.uv[[e[1]]])[0] for p, q in steps):
            sg.creases.discard(e)
            sg.crease_rest.pop(e, None)

    loop = OutlineLoop(np.asarray(outline, float))
    sg.loop = loop
    other = _ends(sg)
    for c, parts, holes in split:               # the parts' and holes' ends count as ends too
        for part in parts + [[lo, hi] for _, lo, hi in holes]:
            for a, b in part:
                other.setdefault(a, b)
                other.setdefault(b, a)
    for i in np.nonzero(sg.flags & BOUNDARY)[0]:
        sg.flags[i] &= ~CORNER                  # corners are the new outline's (added below)
        s, d = loop.param(sg.uv[i])
        if d > ON_LOOP:
            if i in other:                      # onto the lip on the side of its ruling
                s = _lip_param(loop, sg.uv[i], sg.uv[other[i]], steps, gap)
                sg.uv[i] = loop.point(s)
                sg.x[i] = x_at(sg.uv[i])
            elif i in keep:                     # a grip on the torn edge: the nearest lip
                sg.uv[i] = loop.point(s)
                sg.x[i] = x_at(sg.uv[i])
            else:
                sg.flags[i] = 0                 # left in the gap: removed by compact()
                continue
        sg.s[i] = s
    for p in loop.poly:
        sg.add_vertex(p, x_at(p), BOUNDARY | CORNER, tol=ON_LOOP)
    sg.slits = lip_edges(sg)
    rename = _snap_to_corners(sg, snap, keep)
    trusted = set()                             # regions this tear leaves as they were
    for c in list(sg.curved):
        if any(v in rename for r in c.rulings for v in r):
            c.rulings = _renamed(c.rulings, rename)
            if not sg.region_consistent(c.rulings, c.apex):
                sg.curved.remove(c)
        else:
            trusted.add(c.rid)
    def renamed_ends(ends):
        return [rename.get(v, v) for v in ends]

    for c, parts, holes in split:
        for part in parts:
            part = _renamed(part, rename)
            if sg.region_consistent(part, c.apex):
                sg.new_curved(part, apex=c.apex)
        if cones:
            for q, lo, hi in holes:
                _tip_cones(sg, c, q, tuple(renamed_ends(lo)), tuple(renamed_ends(hi)), snap)
    if cones:
        for c, q in moving:
            if q is not None:
                _follow_tip(sg, c, q, rename, snap)
    _untangle(sg, trusted)
    clear_lips(sg)
    sg.touch()
    remap = sg.compact(keep_extra=set(keep))
    if remap is None:
        sg.retriangulate()
    return remap


def _untangle(sg: Structure, trusted: set) -> None:
    """A curved region whose rulings cross a crease, a fold edge or another region's
    rulings goes (its area flat): a ruling end snapped to a new corner can swing
    across a neighbour's (the triangulator would refuse S_G). The creases, fold
    edges and the regions in ``trusted`` (untouched by this tear) are kept first."""
    segs = sorted(sg.creases) + sorted(sg.sharp)
    for c in sorted(sg.curved, key=lambda c: c.rid not in trusted):
        if segs:
            S = np.array(segs, np.int64)
            if edges_crossing(sg.uv, c.rulings, sg.uv[S[:, 0]], sg.uv[S[:, 1]]).any():
                sg.curved.remove(c)
                continue
        segs += list(c.rulings)


def lip_edges(sg: Structure) -> np.ndarray:
    """(k, 2, 2) pattern segments of the outline that are tear lips (not on the
    sheet's first outline): no new ruling may cross them (the gap is thin)."""
    first = getattr(sg, "first_loop", None)
    if first is None:
        return np.zeros((0, 2, 2))
    poly = sg.loop.poly
    a, b = poly, np.roll(poly, -1, axis=0)
    mid = 0.5 * (a + b)
    lip = np.array([first.param(m)[1] > ON_LOOP for m in mid], bool)
    return np.stack([a[lip], b[lip]], axis=1)


def crosses_slit(sg: Structure, p: np.ndarray, q: np.ndarray) -> bool:
    """Does the pattern segment p–q cross a tear lip?"""
    L = getattr(sg, "slits", None)
    if L is None or not len(L):
        return False
    return bool(segments_cross(p, q, L[:, 0], L[:, 1]).any())


def vertex_at(P: np.ndarray, uv: np.ndarray, tol: float = ON_LOOP) -> int:
    """Index of the vertex of P at pattern point uv, or −1."""
    d = np.linalg.norm(P - np.asarray(uv, float), axis=1)
    i = int(np.argmin(d))
    return i if d[i] < tol else -1


