"""A torn sheet's pieces, each with its own S_G (Sec. 3.3: "the pieces go on
simulating, crumpling and tearing").

S_G holds one outline loop. When a tear reaches the boundary, the coupled
step hands the cut to the physical layer (tearing._hand_over); the S_P that
comes out has one connected component per piece. ``split_into_parts`` makes
each component a Sheet of its own: its outline is the component's boundary
(collinear S_P boundary points dropped), its S_G starts flat over that outline
with the singular points that fall inside it, its S_P is rebuilt from that S_G
with the 3D state carried over from the component (physical_builder.transfer),
and the handles that gripped the component grip the part. The parts share the
sheet's generator and fibre texture (one seeded stream), and draw tear ids from
one counter.

The composite sheet (Sheet with ``parts``: ``split`` makes it, ``step_parts``
steps it, ``route_handles`` hands each handle to its part) shows the
union to the rest of the system — S_P, state, grips, regions, rulings,
singular and junction points, tears — through the facades below, with each
part's vertex indices offset by the vertices of the parts before it.

The physics steps the union as one S_P (one solver: the parts collide with
each other); then each part runs its tearing and geometric stages on its own
piece, and the union is rebuilt when one of them changed its S_P.
"""
from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from paper_ros.geometry.outline import contains, signed_area
from paper_ros.geometry.pattern2d import OutlineLoop
from paper_ros.sheet.contact.pairs import touching_now
from paper_ros.sheet.geometric.geometric_layer import GeometryReport
from paper_ros.sheet.geometric.structure import SINGULAR
from paper_ros.sheet.geometric.tear_remesh import lip_edges
from paper_ros.sheet.grip import Grip
from paper_ros.sheet.handles import HandleState
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.report import PhysicsResult, StepReport, length_measures
from paper_ros.sheet.tearing.mesh_cut import pieces

RELAX = 10            # isometric projection rounds (× isometry_iterations) on a part's first S_P
COLLINEAR = 1e-5      # m: a boundary point this close to the line through its neighbours is not a corner


def piece_outline(poly: np.ndarray, tol: float = COLLINEAR) -> np.ndarray:
    """The ccw outline of an S_P boundary loop: points that lie within ``tol`` of
    the segment between their kept neighbours dropped (an S_P boundary samples
    straight edges; its corners, a notch's lips and a cut's turns stay)."""
    poly = np.asarray(poly, float)
    if signed_area(poly) < 0.0:
        poly = poly[::-1]
    keep = list(range(len(poly)))
    changed = True
    while changed and len(keep) > 3:
        changed = False
        for k in range(len(keep)):
            if len(keep) <= 3:
                break
            a, p, b = poly[keep[k - 1]], poly[keep[k]], poly[keep[(k + 1) % len(keep)]]
            ab = b - a
            t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0))
            if np.linalg.norm(a + t * ab - p) < tol:
                del keep[k]
                changed = True
                break
    return poly[keep]


def _component(mesh: PhysicalMesh, X, V, tri: np.ndarray):
    """(P, F, X, V, global vertex ids) of the triangles ``tri`` as a mesh of their own."""
    F = mesh.F[tri]
    verts = np.unique(F)
    local = np.full(len(mesh.P), -1, np.int64)
    local[verts] = np.arange(len(verts))
    return mesh.P[verts], local[F], X[verts], V[verts], verts


def split_into_parts(sheet) -> list:
    """The sheet's S_P components as sheets of its own class, with their own S_G
    (module docstring). ``sheet`` has just been cut by the physical layer (its
    layer dropped)."""
    Sheet = type(sheet)
    mesh, cfg = sheet.mesh, sheet.cfg
    pid = pieces(mesh.F, len(mesh.P))
    singular = sheet.singular_vertices()
    counter = sheet.tearing.id_source if sheet.tearing.id_source is not None else \
        itertools.count(len(sheet.tearing.tears))
    tips = [np.asarray(t.outline_path[-1] if t.outline_path else mesh.P[t.tip], float)
            for t in sheet.tearing.tears if t.active and (t.outline_path or t.tip >= 0)]
    parts = []
    for k in range(int(pid.max()) + 1):
        P, F, X, V, verts = _component(mesh, sheet.X, sheet.V, np.nonzero(pid == k)[0])
        mine = set(verts.tolist())
        inside = [int(np.searchsorted(verts, v)) for v in singular if v in mine]
        sub = PhysicalMesh.build(P, F, sheet.material.grammage, sheet.material.bending_stiffness * cfg.bend_scale)
        loops = sub.topo.boundary_loops
        outer = max(loops, key=lambda lp: abs(signed_area(P[lp])))
        outline = piece_outline(P[outer])
        try:
            part = Sheet(outline, cfg)
            part.is_part = True                     # its solver made only if it steps: the whole sheet steps it
            _carry_geometry(part, sheet, sub, X, V, [v for v in inside if not sub.topo.is_boundary[v]])
        except (ValueError, RuntimeError, IndexError, np.linalg.LinAlgError):
            # S_G cannot take this outline (a sliver): the piece goes on with S_P alone.
            part = Sheet(outline, replace(cfg, geometric=False), X=X.copy(), pattern_mesh=(P, F))
            part.V = V.copy()
            part.frozen_singular = np.array(inside, np.int64)
        part.rng = sheet.rng
        part.frame = sheet.frame
        part.is_part = True
        part.reset_solver()
        if part.tearing is not None:
            part.tearing.rng = sheet.rng
            part.tearing.texture = sheet.tearing.texture
            part.tearing.id_source = counter
            part.tearing.frame = sheet.tearing.frame
            part.tearing.mouths = [np.asarray(t.pattern[0]) for t in sheet.tearing.tears]
            part.tearing.damaged = [q for q in tips if contains(outline, q, tol=1e-6)]
        parts.append(part)
    _hand_handles(sheet, parts)
    for part in parts:          # a resampled S_P carries interpolation error (creases cut across): relax it
        if part.layer is not None and part.cfg.isometry_iterations > 0:
            part.layer.project(part, RELAX * part.cfg.isometry_iterations)
    return parts


def _carry_geometry(part, sheet, sub: PhysicalMesh, X, V, singular_local: list) -> None:
    """Part's S_G over its outline (flat, with the component's singular points),
    placed on the component's surface; S_P rebuilt from it with the state carried."""
    part.mesh, part.X, part.V = sub, X, V          # the component stands as the part's previous S_P
    sg = part.layer.sg
    sg.first_loop = OutlineLoop(sheet.first_outline)   # lips (not on the sheet's first outline) stay slits
    for v in singular_local:
        uv = sub.P[v]
        if sg.loop.param(uv)[1] > 0.25 / part.cfg.rho_bound:      # not on the piece's edge
            sg.add_vertex(uv, X[v], SINGULAR)
    sg.x = np.array([part.x_at(uv) for uv in sg.uv])
    sg.slits = lip_edges(sg)
    sg.retriangulate()
    part.apply_layout(part.layer.rebuild())


def _hand_handles(sheet, parts: list) -> None:
    """Every handle goes to the part holding its pattern point (a released one to the first).
    A gripping handle whose point the cut left in the tear's gap (a corner the tear ran
    into) goes to the nearest part, its point moved onto that part's edge (< the gap)."""
    for hid, h in sheet.handles.items():
        part = owner_of(parts, h.pattern_point) if h.grip else None
        if part is None and h.grip and hid in sheet.grips:
            part, uv = nearest_part(parts, h.pattern_point)
            h = h.copy()
            h.pattern_point = uv
        part = part if part is not None else parts[0]
        if h.grip and hid in sheet.grips:
            part.set_handles([h])
            if hid in sheet.prev_targets:
                part.prev_targets[hid] = sheet.prev_targets[hid].copy()
        else:
            part.handles[hid] = h.copy()


def nearest_part(parts: list, uv: np.ndarray):
    """(part, point): the part whose outline passes nearest to uv, and that nearest point."""
    best = None
    for p in parts:
        loop = OutlineLoop(p.outline)
        s, d = loop.param(uv)
        if best is None or d < best[0]:
            best = (d, p, loop.point(s))
    return best[1], best[2]


def owner_of(parts: list, uv: np.ndarray):
    """The part whose outline holds pattern point uv (None when none does)."""
    for p in parts:
        if contains(p.outline, uv, tol=1e-6):
            return p
    return None


# ------------------------------------------------------------ the composite
def part_offsets(parts: list) -> np.ndarray:
    """First S_P index of each part in the composite S_P."""
    return np.cumsum([0] + [len(p.X) for p in parts])[:-1]


def split(sheet) -> None:
    """The physical layer has just cut S_P into pieces: each becomes a part
    with its own S_G (split_into_parts); ``sheet`` shows their union."""
    record = sheet.tearing.tears
    parts = split_into_parts(sheet)
    for t in record:                   # an unfinished tear goes on from its part's inward corner there
        t.active, t.tip = False, -1
    sheet.parts = parts
    sheet.layer = MergedLayer(sheet) if any(p.layer is not None for p in parts) else None
    sheet.tearing = MergedTearing(sheet, record)
    sheet.parts_meshes = None
    merge(sheet)


def merge(sheet) -> bool:
    """The composite's S_P, state and grips from its parts (a part that split
    in turn gives its own parts' place to them). True when S_P changed (and
    with it the solver)."""
    flat = []
    for p in sheet.parts:
        if p.parts is not None:
            sheet.tearing.record += p.tearing.record
            flat += p.parts
        else:
            flat.append(p)
    sheet.parts = flat
    if sheet.layer is None and any(p.layer is not None for p in flat):
        sheet.layer = MergedLayer(sheet)
    meshes = [p.mesh for p in flat]
    changed = sheet.parts_meshes is None or len(meshes) != len(sheet.parts_meshes) or \
        any(a is not b for a, b in zip(meshes, sheet.parts_meshes))
    if changed:          # one S_P for the physics: the parts' meshes side by side, their plasticity
        m = sheet.material
        sheet.mesh = merged_mesh(flat, m.grammage, m.bending_stiffness * sheet.cfg.bend_scale)
        sheet.mesh.set_plasticity(*merged_plasticity(flat, sheet.mesh))
        sheet.reset_solver()
        sheet.parts_meshes = meshes
    sheet.X = np.concatenate([p.X for p in flat])
    sheet.V = np.concatenate([p.V for p in flat])
    sheet.grips = merged_grips(flat, part_offsets(flat))
    sheet.grips_changed()
    return changed


def route_handles(sheet, handles: list) -> None:
    """A torn-apart sheet: each handle to the part that holds it; a handle that
    (re-)grips goes to the part under its pattern point (released from another)."""
    for h in handles:
        holder = next((p for p in sheet.parts if h.id in p.handles), None)
        regrip = h.grip and (holder is None or not holder.handles[h.id].grip)
        if regrip:
            target = owner_of(sheet.parts, h.pattern_point)
            if holder is not None and holder is not target:
                holder.set_handles([HandleState(h.id, h.pattern_point, h.position, h.orientation, grip=False)])
                holder.handles.pop(h.id, None)
            holder = target
        (holder or sheet.parts[0]).set_handles([h])
        sheet.handles[h.id] = h.copy()
    merge(sheet)


def step_parts(sheet, dt: float) -> StepReport:
    """The physics on the union of the parts (they collide), then each part's
    tearing and geometric stages; the report in the composite's indices."""
    off = part_offsets(sheet.parts)
    helds = [p.held() for p in sheet.parts]
    held = (np.concatenate([h[0] + o for h, o in zip(helds, off)]).astype(np.int64),
            np.concatenate([h[1] for h in helds]).reshape(-1, 3),
            np.concatenate([h[2] for h in helds]).reshape(-1, 3))
    ph = sheet.physics(dt, held)
    reps = []
    for p, o in zip(sheet.parts, off):
        n = len(p.X)
        if ph.ok:
            p.X, p.V = sheet.X[o:o + n].copy(), sheet.V[o:o + n].copy()
        sc = ph.self_contacts
        mine = PhysicsResult(ph.ok, ph.substeps, ph.iterations, ph.energy, "", ph.converged,
                             sc[(sc >= o) & (sc < o + n)] - o, {})
        reps.append(p.after_physics(dt, mine))
    off = part_offsets(sheet.parts)     # the parts' reports index their S_P as their stages left it
    changed = merge(sheet)
    cat = (lambda arrs: np.concatenate(arrs).astype(np.int64) if arrs else np.zeros(0, np.int64))
    c_mean, n_comp, strain_mean = length_measures(sheet.mesh.edge_strain(sheet.X))
    stages = dict(ph.stages_ms)
    for r in reps:
        for k, v in r.stages_ms.items():
            stages[k] = stages.get(k, 0.0) + v
    self_contacts = ph.self_contacts
    if changed and sheet.cfg.self_collision:
        self_contacts = touching_now(sheet.mesh, sheet.cfg, sheet.X)
    geos = [(r.geometry, o) for r, o in zip(reps, off) if r.geometry is not None]
    geo = None
    if geos:
        geo = GeometryReport(stages_ms={}, remeshed=any(g.remeshed for g, _ in geos),
                             new_singular=[int(v) + int(o) for g, o in geos for v in g.new_singular],
                             e_sing=[e for g, _ in geos for e in g.e_sing],
                             events={"parts": [g.events for g, _ in geos]})
    reason = "; ".join([ph.reason] * bool(ph.reason) +
                       [f"part {k}: {r.reason}" for k, r in enumerate(reps) if r.reason])
    report = StepReport(sheet.frame, ph.ok, ph.substeps, ph.iterations, ph.energy, c_mean, n_comp,
                        cat([r.table_contacts + o for r, o in zip(reps, off)]), self_contacts, stages,
                        reason, ph.ok and ph.converged, strain_mean=strain_mean, held_moves=ph.held_moves)
    report.geometry = geo
    report.tear_advances = [a for r in reps for a in r.tear_advances]
    sheet.frame += 1
    return report


# --------------------------------------------------------------- facades
class MergedStructure:
    """The parts' S_G queries in the composite S_P's indices (read only).
    ``uv`` and ``x`` are all of S_P's: every S_G vertex is an S_P vertex."""

    def __init__(self, sheet):
        self._sheet = sheet

    @property
    def uv(self) -> np.ndarray:
        return self._sheet.mesh.P

    @property
    def x(self) -> np.ndarray:
        return self._sheet.X

    def _each(self):
        for part, off in zip(self._sheet.parts, part_offsets(self._sheet.parts)):
            yield part, part.layer.sg if part.layer is not None else None, off

    def singular(self) -> np.ndarray:
        got = [off + part.singular_vertices() for part, _, off in self._each()]
        return np.concatenate(got).astype(np.int64) if got else np.zeros(0, np.int64)

    def junctions(self) -> np.ndarray:
        got = [off + sg.junctions() for _, sg, off in self._each() if sg is not None]
        return np.concatenate(got).astype(np.int64) if got else np.zeros(0, np.int64)

    def rulings(self) -> list:
        return [(a + off, b + off) for _, sg, off in self._each() if sg is not None for a, b in sg.rulings()]

    @property
    def creases(self) -> set:
        return {(a + off, b + off) for _, sg, off in self._each() if sg is not None for a, b in sg.creases}

    @property
    def curved(self) -> list:
        return [c for _, sg, _ in self._each() if sg is not None for c in sg.curved]


class MergedLayer:
    """What the system reads of the geometric layer, over all parts."""

    def __init__(self, sheet):
        self._sheet = sheet
        self.sg = MergedStructure(sheet)

    def triangle_regions(self) -> tuple[np.ndarray, np.ndarray]:
        """Per S_P triangle: region id (each part's numbered after the previous part's) and kind."""
        rids, kinds, base = [], [], 0
        for part in self._sheet.parts:
            if part.layer is not None:
                rid, kind = part.layer.triangle_regions()
            else:
                rid, kind = np.zeros(len(part.mesh.F), np.int64), np.zeros(len(part.mesh.F), np.uint8)
            rids.append(rid + base)
            kinds.append(kind)
            base += int(rid.max()) + 1 if len(rid) else 1
        return np.concatenate(rids), np.concatenate(kinds)


class MergedTearing:
    """The tears of a composite sheet: those before the split, then the parts' (ids are global)."""

    def __init__(self, sheet, record: list):
        self._sheet = sheet
        self.record = record

    @property
    def tears(self) -> list:
        got = list(self.record) + [t for p in self._sheet.parts if p.tearing is not None for t in p.tearing.tears]
        return sorted(got, key=lambda t: t.id)

    @property
    def tested(self) -> list:
        return [t for p in self._sheet.parts if p.tearing is not None for t in p.tearing.tested]


def merged_mesh(parts: list, grammage: float, bending: float) -> PhysicalMesh:
    """The parts' S_P side by side, each part's indices after the previous parts'."""
    off = np.cumsum([0] + [len(p.mesh.P) for p in parts])
    P = np.concatenate([p.mesh.P for p in parts])
    F = np.concatenate([p.mesh.F + o for p, o in zip(parts, off)])
    return PhysicalMesh.build(P, F, grammage, bending)


def merged_plasticity(parts: list, mesh: PhysicalMesh) -> tuple[np.ndarray, np.ndarray]:
    """(rest angle, damage) per hinge of the merged S_P, from the parts' hinges."""
    value = {}
    for p, off in zip(parts, np.cumsum([0] + [len(q.mesh.P) for q in parts])):
        for h, r, d in zip((p.mesh.hinges + off).tolist(), p.mesh.rest_angle, p.mesh.damage):
            value[tuple(h)] = (r, d)
            value[(h[1], h[0], h[3], h[2])] = (r, d)     # the same hinge seen from its other side
    got = [value.get(tuple(h), (0.0, 0.0)) for h in mesh.hinges.tolist()]
    rest = np.array([g[0] for g in got], float)
    damage = np.array([g[1] for g in got], float)
    return rest, damage


def merged_grips(parts: list, offsets: np.ndarray) -> dict:
    out = {}
    for part, off in zip(parts, offsets):
        for hid, g in part.grips.items():
            out[hid] = Grip(int(g.vertex) + int(off), np.asarray(g.controls, np.int64) + int(off), g.offsets,
                            g.vertex_offset)
    return out
