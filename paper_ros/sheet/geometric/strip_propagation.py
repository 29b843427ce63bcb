"""Strip propagation in the pattern (Sec. 2.4.2, Step 1; Fig. 2.7–2.8).

From the most compressed triangle T_comp, imaginary rulings along v⊥ are
propagated through the flat region F, one edge at a time, in both
directions, until each side meets a *border*:

(a) the edge is shared with another triangle of F → take that triangle and
    go on through its edge most transverse to the propagation direction;
(b) the edge is on the paper boundary ∂S → the border is that edge;
(c) the edge is shared with another flat region (or is a crease) → a
    singular point will be inserted on it (e_lim = the edge);
(d) the edge is a ruling of a curved region C → a singular point will be
    inserted inside C (e_lim = that ruling).

When T_comp's edge most transverse to v⊥ faces a singular vertex, that
vertex is the border on its side (Fig. 2.7 bottom): every ruling passes
through it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paper_ros.sheet.geometric.structure import SINGULAR, Structure, edge_key


@dataclass
class Border:
    kind: str                  # "boundary" | "singular" | "flat" | "curved"
    edge: tuple = ()           # the edge met (boundary, flat: e_lim; curved: the ruling e_lim)
    vertex: int = -1           # "singular": the existing apex
    region: int = -1           # "curved": index into sg.curved; "flat": the other flat region label
    direction: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class Strip:
    triangles: list            # flat triangle indices crossed (T_comp first)
    borders: tuple             # (Border, Border): towards +d and −d
    vperp: np.ndarray


def _transversality(uv, a, b, d) -> float:
    """1 − |cos| of the angle between edge a–b and d: 1 when orthogonal."""
    e = uv[b] - uv[a]
    return 1.0 - abs(float(e @ d)) / max(float(np.linalg.norm(e)), 1e-300)


def edge_maps(sg: Structure):
    """Half-edge → flat triangle, boundary edge set, ruling → (region, index)."""
    half = {}
    for t, (i, j, k) in enumerate(np.asarray(sg.flat_tris).tolist()):     # Python ints: no numpy scalar per row
        half[(i, j)] = half[(j, k)] = half[(k, i)] = t
    boundary = {edge_key(*e) for e in sg.boundary_edges()}
    rulings = {}
    for ci, c in enumerate(sg.curved):
        for ri, r in enumerate(c.rulings):
            rulings[edge_key(*r)] = (ci, ri)
    return half, boundary, rulings


def propagate(sg: Structure, labels: np.ndarray, t_comp: int, vperp: np.ndarray, crease_bent=None,
              max_steps: int = 500) -> Strip | None:
    """Borders of the strip through T_comp along ±v⊥ (None if the walk loops).

    crease_bent(edge) → bool says whether a crease is bent over θ0 now; a
    crease that is not is crossed like any edge inside the region (case (c)
    needs "the dihedral angle of e being larger than θ0"). Without it every
    crease is a border."""
    bent = crease_bent or (lambda e: True)
    uv, T = sg.uv, sg.flat_tris
    half, boundary, rulings = edge_maps(sg)
    tri = [int(v) for v in T[t_comp]]
    edges = [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])]
    score = [_transversality(uv, a, b, vperp) for a, b in edges]
    order = np.argsort(score)[::-1]
    centre = uv[tri].mean(axis=0)
    e1 = edges[order[0]]
    opposite = next(v for v in tri if v not in e1)
    d1 = vperp if float((uv[list(e1)].mean(axis=0) - centre) @ vperp) >= 0 else -vperp
    if sg.flags[opposite] & SINGULAR:
        b2 = Border("singular", vertex=opposite, direction=-d1)
        b1, strip1 = _walk(sg, labels, half, boundary, rulings, t_comp, e1, d1, max_steps, bent)
        if b1 is None:
            return None
        return Strip([t_comp] + strip1, (b1, b2), vperp)
    e2 = edges[order[1]]
    b1, s1 = _walk(sg, labels, half, boundary, rulings, t_comp, e1, d1, max_steps, bent)
    b2, s2 = _walk(sg, labels, half, boundary, rulings, t_comp, e2, -d1, max_steps, bent)
    if b1 is None or b2 is None:
        return None
    return Strip([t_comp] + s1 + s2, (b1, b2), vperp)


def _walk(sg, labels, half, boundary, rulings, t, e, d, max_steps, bent):
    uv, T = sg.uv, sg.flat_tris
    region = labels[t]
    seen = {t}
    strip = []
    a, b = e
    for _ in range(max_steps):
        k = edge_key(a, b)
        # The triangle on the other side of a→b is the owner of half-edge b→a.
        other = half.get((b, a))
        if k in rulings:
            ci, ri = rulings[k]
            return Border("curved", edge=k, region=ci, direction=d), strip
        if other is None:
            if k in boundary:
                return Border("boundary", edge=k, direction=d), strip
            return None, strip   # an S_G edge with nothing beyond: inconsistent structure
        if (k in sg.creases and bent(k)) or labels[other] != region:
            return Border("flat", edge=k, region=int(labels[other]), direction=d), strip
        if other in seen:
            return None, strip
        seen.add(other)
        strip.append(int(other))
        tri = [int(v) for v in T[other]]
        cands = [(x, y) for x, y in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])) if edge_key(x, y) != k]
        a, b = max(cands, key=lambda xy: _transversality(uv, xy[0], xy[1], d))
        t = other
    return None, strip
