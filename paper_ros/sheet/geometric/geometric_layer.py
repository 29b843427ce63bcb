"""The geometric step (Algorithm 1, Fig. 2.3 c–h) interleaved with the physics.

After each physics step on S_P:

  (c) S_G vertices take their S_P positions;
  (f) junction points move (junctions.py), a relaxed curved region turns flat;
  (g) each curved region is segmented into cones and its rulings aligned
      (ruling_update.py);
  (d) compressed edges of flat regions are flipped (compression.py);
  (e) compressed flat regions become curved, with singular points where the
      new rulings meet creases or curved regions (crumpling.py);
  (h) S_P is rebuilt from S_G if its topology changed (physical_builder.py),
      with plasticity around singular points (plasticity.py);
  and S_P is projected to isometry with its pattern (isometry.py).

Flat regions split at an S_G edge where the sheet is folded: its dihedral
angle exceeds θ_high while the sheet is planar on both sides (the S_P
normals inside either triangle stay within min(θ_high, angle/3) of it) and
neither side is compressed; it rejoins under θ_low. A smooth bend seen
through coarse triangles is not a fold: it is compression, and becomes a
curved region.
"""
from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from paper_ros.geometry.pattern2d import locate, point_in_polygon
from paper_ros.geometry.vec3 import unit_normal
from paper_ros.sheet.contact.proximity import revert_new_crossings
from paper_ros.sheet.geometric.compression import flip_edges, stretch_analysis
from paper_ros.sheet.geometric.crumpling import CrumpleLog, CrumpleParams, treat_compression
from paper_ros.sheet.geometric.isometry import IsometricProjection
from paper_ros.sheet.geometric.junctions import update_junctions
from paper_ros.sheet.geometric.physical_builder import PhysicalLayout, build_physical
from paper_ros.sheet.geometric.ruling_update import update_rulings
from paper_ros.sheet.geometric.structure import BOUNDARY, COARSE, HANDLE, SINGULAR, Structure, edge_key
from paper_ros.sheet.geometric.surface_map import SurfaceMap
from paper_ros.sheet.geometric.tear_remesh import clear_lips, lips_crossed


@numba.njit(cache=True)
def _normal_spread(x, T, X, F, tri, inside):
    """Per coarse triangle T[i] (positions x): the largest angle between its normal
    and the normal of an S_P face F[f] (positions X) inside it (tri[f] = i, inside[f])."""
    nc = np.empty((T.shape[0], 3))
    for i in range(T.shape[0]):
        nc[i] = unit_normal(x, T[i, 0], T[i, 1], T[i, 2])
    spread = np.zeros(T.shape[0])
    for f in range(F.shape[0]):
        if not inside[f]:
            continue
        i = tri[f]
        ns = unit_normal(X, F[f, 0], F[f, 1], F[f, 2])
        spread[i] = max(spread[i], np.arccos(min(max(ns @ nc[i], -1.0), 1.0)))
    return spread


@dataclass
class GeometryReport:
    stages_ms: dict = field(default_factory=dict)
    new_singular: list = field(default_factory=list)
    e_sing: list = field(default_factory=list)   # (s̄, e_sing end p, end q) of each new singular point (pattern)
    remeshed: bool = False
    events: dict = field(default_factory=dict)


class GeometricLayer:
    def __init__(self, outline: np.ndarray, cfg, z0: float):
        self.cfg = cfg
        self.sg = Structure.initial(outline, cfg.rho_coarse, z0)
        self.failed: dict = {}
        self.grip_vertex: dict = {}
        self.layout = build_physical(self.sg, cfg.rho_bound, cfg.rho_int)
        self.built_version = self.sg.version
        self.iso: IsometricProjection | None = None
        self.prm = CrumpleParams(cfg.eps_c, cfg.theta0, cfg.sigma, cfg.rho_bound, cfg.l_paper, cfg.max_remesh,
                                  theta_low=cfg.theta_low, ruling_compression=cfg.ruling_compression)
        self._kept: tuple | None = None           # the last good S_G (keep), and its version
        self._kept_version: int | None = None

    # ---------------------------------------------------------------- grips
    def add_grip(self, hid: str, uv: np.ndarray, x: np.ndarray) -> bool:
        """Make a handle's grip point an S_G vertex (unless it falls in a curved
        face: then the nearest S_P vertex is gripped). True if S_G changed."""
        sg = self.sg
        if any(point_in_polygon(uv, sg.uv[f]) for _, f in sg.curved_faces()):
            return False
        s, d = sg.loop.param(uv)
        on_b = d < 1e-6
        p = sg.loop.point(s) if on_b else uv
        before = sg.version
        v = sg.add_vertex(p, x, HANDLE | (BOUNDARY if on_b else 0), tol=1e-6)
        self.grip_vertex[hid] = v
        if sg.version != before:
            sg.retriangulate()
            return True
        return False

    def add_crease(self, a: np.ndarray, b: np.ndarray, angle: float, x_at) -> None:
        sg = self.sg
        ids = []
        for p in (a, b):
            s, d = sg.loop.param(p)
            on_b = d < 1e-6
            q = sg.loop.point(s) if on_b else p
            ids.append(sg.add_vertex(q, x_at(q), (BOUNDARY | COARSE) if on_b else SINGULAR, tol=1e-6))
        key = edge_key(*ids)
        sg.creases.add(key)
        sg.crease_rest[key] = angle
        sg.retriangulate()

    def release_grip(self, hid: str) -> None:
        v = self.grip_vertex.pop(hid, None)
        if v is not None and v not in self.grip_vertex.values():
            self.sg.flags[v] &= ~HANDLE

    # ----------------------------------------------------------------- step
    def step(self, sheet, rng: np.random.Generator) -> GeometryReport:
        cfg, sg = self.cfg, self.sg
        rep = GeometryReport()
        t0 = time.perf_counter()
        mesh = sheet.mesh
        sg.x = sheet.X[:sg.n].copy()
        surf = SurfaceMap.of(mesh, sheet.X, sheet.V, sg.loop)
        self._update_folds(sheet, surf)
        rep.events["junctions"] = self._guarded(rep, "junctions", lambda: update_junctions(
            sg, surf, cfg.theta_low, cfg.theta_high, cfg.rho_bound, eps_c=cfg.ruling_compression, theta0=cfg.theta0))
        t1 = time.perf_counter()
        eps_b = cfg.eps_blaschke_frac * cfg.l_paper
        rep.events["cones"] = self._guarded(rep, "cones", lambda: update_rulings(
            sg, surf, eps_b, cfg.rho_bound, cfg.align_tolerance / cfg.rho_bound))
        t2 = time.perf_counter()
        if sg.version != self.built_version:
            sg.retriangulate()
        labels = sg.flat_regions()
        rep.events["flips"] = flip_edges(sg, labels, cfg.eps_c)
        log = self._guarded(rep, "crumple", lambda: treat_compression(sg, surf, rng, self.prm, self.failed))
        if log is None:
            log = CrumpleLog()
        rep.new_singular = list(log.singular)
        rep.e_sing = list(log.e_sing)
        rep.events["crumple"] = {"regions": log.regions, "cases": [c[0] for c in log.cases], "skipped": log.skipped}
        remap = sg.compact(keep_extra=set(self.grip_vertex.values()))
        if remap is not None:
            self.renumber(remap)
            rep.new_singular = [int(remap[v]) for v in rep.new_singular if remap[v] >= 0]
        t3 = time.perf_counter()
        if sg.version != self.built_version:
            sheet.apply_layout(self.rebuild())
            rep.remeshed = True
        t4 = time.perf_counter()
        if cfg.isometry_iterations > 0:
            # A rebuilt S_P carries interpolation error: relax it longer.
            # (and how many vertices it left where the physics put them: contact)
            rep.events["kept_back"] = self.project(sheet, cfg.isometry_iterations * (5 if rep.remeshed else 1))
        t5 = time.perf_counter()
        rep.stages_ms = {"junctions_ms": (t1 - t0) * 1e3, "cone_fitting_ms": (t2 - t1) * 1e3,
                         "remeshing_ms": (t3 - t2 + t4 - t3) * 1e3, "isometry_ms": (t5 - t4) * 1e3}
        return rep

    def snapshot(self) -> tuple:
        """What restore() goes back to: S_G (a deep copy) and what the layer keeps by its vertices."""
        return copy.deepcopy(self.sg), dict(self.grip_vertex), dict(self.failed)

    def restore(self, snap: tuple) -> None:
        """Back to a snapshot() (it stays usable for another restore). The caller places
        S_G on the surface if it must, then touches it: S_P is rebuilt from it."""
        self.sg, self.grip_vertex, self.failed = copy.deepcopy(snap[0]), dict(snap[1]), dict(snap[2])

    def keep(self) -> None:
        """Snapshot S_G when it changed: what ``recover`` falls back on if a later step fails."""
        if self._kept_version != self.sg.version:
            self._kept = self.snapshot()
            self._kept_version = self.sg.version

    def recover(self, sheet, exc: Exception) -> GeometryReport:
        """Back to the last kept S_G, placed on the sheet's current surface, and the
        sheet's S_P rebuilt from it; the report names the error."""
        snap = self._kept
        if snap is not None:
            self.restore(snap)
            self.sg.x = np.array([sheet.x_at(uv) for uv in self.sg.uv])
            self.sg.touch()
            sheet.apply_layout(self.rebuild())
        return GeometryReport(events={"error": f"{type(exc).__name__}: {exc}"}, remeshed=snap is not None)

    def renumber(self, remap: np.ndarray) -> None:
        """Follow Structure.compact's old→new vertex map (−1: removed) in what the
        layer keeps by S_G vertex: the grips, and the failed remeshes' vertex triples
        (a triple with a removed vertex names no triangle any more)."""
        self.grip_vertex = {h: int(remap[v]) for h, v in self.grip_vertex.items() if remap[v] >= 0}
        failed = {}
        for key, ratio in self.failed.items():
            new = remap[list(key)]
            if (new >= 0).all():
                failed[tuple(sorted(int(v) for v in new))] = ratio
        self.failed = failed

    def _guarded(self, rep: GeometryReport, stage: str, edit):
        """Run one S_G edit; on a torn sheet or a non-convex outline (a torn-off
        piece's), undo it if it leaves an edge across a tear's lip or regions
        that no longer tile the pattern (a band, fan or grown end that passes by
        a tip or an inward corner can do both: crumple_tear's pieces once
        covered 0.4 % more than their area). Returns edit's result, or None
        when undone."""
        sg = self.sg
        if not len(sg.slits) and sg.loop.convex:
            return edit()
        snap = copy.deepcopy(sg)
        try:
            out = edit()
            clear_lips(sg)
            if sg.version == snap.version:     # nothing changed: nothing to check
                return out
            sg.retriangulate()
            ok = sg.tiles() and not lips_crossed(sg)
        except ValueError:              # crossing constraints in the triangulator
            ok = False
        if ok:
            return out
        sg.restore(snap)
        rep.events.setdefault("undone", []).append(stage)
        return None

    def rebuild(self) -> PhysicalLayout:
        self.layout = build_physical(self.sg, self.cfg.rho_bound, self.cfg.rho_int)
        self.built_version = self.sg.version
        self.iso = None
        return self.layout

    def project(self, sheet, iterations: int) -> int:
        """S_P towards isometry with its pattern (Sec. 2.5.3), the held vertices fixed,
        adding no crossing of its own. Returns how many vertices contact kept back."""
        m = sheet.mesh
        if self.iso is None:
            self.iso = IsometricProjection(m.edges, m.rest_length, len(m.P), self.cfg.isometry_weight)
        fixed = sheet.held_mask()
        X = self._projected(sheet.X, fixed, iterations)
        back = np.zeros(len(X), np.bool_)
        if self.cfg.self_collision:
            # The projection knows no contact: where it would push an edge through a
            # layer, those vertices keep the physics' positions (the solve's barriers
            # hold only for the side a pair starts on), and the rest is projected again
            # around them.
            memo: dict = {}                  # sheet.X's own crossings, found once
            for rounds in range(self.REPROJECT + 1):
                put_back, more = revert_new_crossings(sheet.X, X, m.F, m.edges, memo)
                if not more.any():
                    break
                if rounds == self.REPROJECT or not np.any(more & ~back):
                    X, back = put_back, back | more
                    break
                back |= more
                X = self._projected(sheet.X, fixed | back, iterations)
        sheet.X = X
        return int(back.sum())

    REPROJECT = 3        # projections at most around the vertices a crossing keeps back

    def _projected(self, X0: np.ndarray, fixed: np.ndarray, iterations: int) -> np.ndarray:
        X = self.iso.project(X0, fixed, iterations)
        if self.cfg.table:
            floor = self.cfg.table_height + 0.5 * self.cfg.contact_thickness
            X[:, 2] = np.where(fixed, X[:, 2], np.maximum(X[:, 2], np.minimum(X0[:, 2], floor)))
        return X

    def _update_folds(self, sheet, surf: SurfaceMap) -> None:
        """Hysteresis on the edges that split flat regions (module docstring)."""
        sg, cfg = self.sg, self.cfg
        E, ang = sg.flat_edge_dihedrals()
        rows = E.tolist()                 # lists: no numpy scalar per edge below
        present = {edge_key(a, b): k for k, (a, b, _, _) in enumerate(rows)}
        changed = False
        for e in list(sg.sharp):
            k = present.get(e)
            if k is None or ang[k] < cfg.theta_low:
                sg.sharp.discard(e)
                changed = True
        cand = np.nonzero(ang > cfg.theta_high)[0]
        if len(cand):
            spread = self._planarity(sheet, surf)
            ratio, _ = stretch_analysis(sg.uv, sg.x, sg.flat_tris)
            angles = ang.tolist()
            for k in cand.tolist():
                a, b, t0, t1 = rows[k]
                key = edge_key(a, b)
                if key in sg.sharp or key in sg.creases:
                    continue
                lim = min(cfg.theta_high, angles[k] / 3.0)
                if spread[t0] < lim and spread[t1] < lim and ratio[t0] <= cfg.eps_c and ratio[t1] <= cfg.eps_c:
                    sg.sharp.add(key)
                    changed = True
        if changed:
            sg.touch()

    def _planarity(self, sheet, surf: SurfaceMap) -> np.ndarray:
        """Per flat S_G triangle: the largest angle between an S_P triangle
        normal inside it and the coarse triangle's normal."""
        sg, m = self.sg, sheet.mesh
        T = sg.flat_tris
        X = sheet.X
        tri, inside = surf.faces_in(sg.uv, T)
        return _normal_spread(np.ascontiguousarray(sg.x, float), np.ascontiguousarray(T, np.int64),
                              np.ascontiguousarray(X, float), m.F, tri, inside)

    # ------------------------------------------------------------- queries
    def triangle_regions(self) -> tuple[np.ndarray, np.ndarray]:
        """Per S_P triangle: region id and kind (0 flat, 1 curved). Flat regions
        are numbered first, then curved ones. Cached until S_G or S_P changes."""
        return self.sg.memo(("triangle_regions", id(self.layout)), self._triangle_regions)

    def _triangle_regions(self) -> tuple[np.ndarray, np.ndarray]:
        L, sg = self.layout, self.sg
        labels = sg.flat_regions()
        nf = int(labels.max()) + 1 if len(labels) else 0
        rid = np.zeros(len(L.F), np.int64)
        kind = (L.face >= 0).astype(np.uint8)
        flat = L.face < 0
        if flat.any() and len(sg.flat_tris):
            cen = L.P[L.F[flat]].mean(axis=1)
            tri, _ = locate(cen, sg.uv, sg.flat_tris)
            rid[flat] = labels[tri]
        if (~flat).any():
            rid[~flat] = nf + L.face_region[L.face[~flat]]
        return rid, kind

