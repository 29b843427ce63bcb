"""The simulated sheet: its state, its handles, and one frame's pipeline.

    sheet = Sheet.rectangle(0.1, 0.1, SheetConfig())
    sheet.set_handles([HandleState("left", [0, 0], [0, 0, 0.02]), ...])
    report = sheet.step()            # one frame (cfg.frame_dt)

A frame runs its stages in order, each in its own package:
  1. physics (physics/frame_step.py): the implicit step on S_P with the handles
     hard, the table and self-contact; retried with more substeps on failure,
     and the last good state kept if every retry fails;
  2. tearing (tearing/): candidate points, force clustering, the Griffith test,
     propagation, and the cut of S_G or S_P (Ch. 3);
  3. the geometric layer (geometric/): S_P → S_G, folds, junctions, cones,
     compression and singular points, S_G → S_P rebuild, isometric projection
     (Ch. 2, Algorithm 1).
Once a tear has cut the sheet apart, it is a composite: ``parts`` are Sheets of
their own, one per piece, and tearing/pieces.py steps them.
"""
from __future__ import annotations

import time

import numpy as np

from paper_ros.geometry import outline as outline_mod
from paper_ros.geometry.pattern2d import locate
from paper_ros.material import material
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.contact.pairs import touching, touching_now
from paper_ros.sheet.geometric.geometric_layer import GeometricLayer
from paper_ros.sheet.geometric.physical_builder import transfer
from paper_ros.sheet.grip import Grip, grip_at, grip_layout, held_offsets
from paper_ros.sheet.handles import HandleError, HandleState, check_handles
from paper_ros.sheet.invariants import check_invariants
from paper_ros.sheet.physics.frame_step import guarded_frame, solver_params
from paper_ros.sheet.physics.integrator import ImplicitEuler
from paper_ros.sheet.physics.mesh import build_mesh
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.physics.plasticity import plastic_hinges
from paper_ros.sheet.report import PhysicsResult, StepReport, length_measures
from paper_ros.sheet.tearing import pieces
from paper_ros.sheet.tearing.mesh_cut import pieces as connected_pieces
from paper_ros.sheet.tearing.tearing import Tearing

__all__ = ["HandleError", "HandleState", "Sheet", "StepReport"]


class Sheet:
    def __init__(self, outline: np.ndarray, cfg: SheetConfig | None = None, X: np.ndarray | None = None,
                 pattern_mesh: tuple[np.ndarray, np.ndarray] | None = None):
        """outline (k, 2): the pattern's boundary, ccw (m). ``pattern_mesh`` (P, F): a fixed
        S_P to simulate instead of one sampled from the outline (physics only: needs
        ``geometric: false``). X (n, 3): start positions (default: flat on the table)."""
        self.cfg = cfg or SheetConfig()
        self.cfg.validate()
        self.outline = np.asarray(outline, float)
        self.first_outline = self.outline.copy()     # before any tear (the torn outline is built from it)
        self.material = material(self.cfg.paper)
        z0 = self.cfg.table_height + self.cfg.contact_thickness
        if pattern_mesh is not None and self.cfg.geometric:
            raise ValueError("a fixed pattern mesh needs geometric: false (S_G builds its own S_P)")
        self.layer = GeometricLayer(self.outline, self.cfg, z0) if self.cfg.geometric else None
        if self.layer is not None:
            P, F = self.layer.layout.P, self.layer.layout.F
        elif pattern_mesh is not None:
            P, F = (np.asarray(a) for a in pattern_mesh)
        else:
            P, F = build_mesh(self.outline, self.cfg.rho_bound, self.cfg.rho_int)
        self.mesh = self._physical_mesh(P, F)
        self.X = np.c_[P, np.full(len(P), z0)] if X is None else X
        self.V = np.zeros_like(self.X)
        self.handles: dict[str, HandleState] = {}
        self.grips: dict[str, Grip] = {}
        self.prev_targets: dict[str, np.ndarray] = {}    # each grip's position at the frame's start
        self._grip_layout = None
        self.frame = 0
        self.rng = np.random.default_rng(self.cfg.seed)
        self.frozen_singular = np.zeros(0, np.int64)    # singular points S_G left when it was dropped
        self.is_part = False               # a piece of a torn sheet: the whole sheet steps it (pieces.py)
        self._solver: ImplicitEuler | None = None
        self.reset_solver()
        self.parts: list | None = None     # after a tear split the sheet: one Sheet per piece (pieces.py)
        self.parts_meshes: list | None = None   # the parts' meshes the union S_P was built from
        self._pieces: tuple | None = None       # (mesh, piece ids) of the last piece_ids()
        self.tearing = Tearing(self.cfg, self.outline, self.rng) if self.cfg.tearing else None

    # ---------------------------------------------------------------- set-up
    @classmethod
    def rectangle(cls, width: float, height: float, cfg: SheetConfig | None = None) -> "Sheet":
        return cls(outline_mod.rectangle(width, height), cfg)

    @staticmethod
    def warm_up() -> None:
        """Compile (or load from numba's cache) every kernel a step uses, on a
        tiny sheet, so the first real frame is not minutes late on a fresh install."""
        s = Sheet.rectangle(0.02, 0.02, SheetConfig(rho_bound=200.0, rho_int=20000.0))
        s.set_handles([HandleState("warm", np.zeros(2), np.array([0.0, 0.0, 0.002]))])
        s.X[-1, 2] = -1e-4  # exercise the collision and table paths too
        s.step()
        s.step()

    def _physical_mesh(self, P: np.ndarray, F: np.ndarray) -> PhysicalMesh:
        return PhysicalMesh.build(P, F, self.material.grammage, self.material.bending_stiffness * self.cfg.bend_scale)

    @property
    def solver(self) -> ImplicitEuler:
        """The implicit solver of the current S_P (made on first use where reset_solver left none)."""
        if self._solver is None:
            self._solver = ImplicitEuler(self.mesh, solver_params(self.cfg, self.material))
        return self._solver

    def reset_solver(self) -> None:
        """A new S_P: its solver now (its ordering is a remeshing cost), or on first use
        for a part, which the whole sheet steps."""
        self._solver = None if self.is_part else ImplicitEuler(self.mesh, solver_params(self.cfg, self.material))

    # --------------------------------------------------------------- handles
    def set_handles(self, handles: list[HandleState]) -> None:
        """Apply a handle message: new ids appear, known ids move, grip=false releases.

        Raises HandleError (and changes nothing) for non-finite values, a grip
        outside the outline, or duplicate ids.
        """
        check_handles(handles)
        for h in handles:
            # The pattern point is read only when the handle (re-)grips.
            regrip = h.grip and (h.id not in self.grips or not self.handles[h.id].grip)
            if regrip and not self.holds(h.pattern_point):
                raise HandleError(f"handle {h.id!r}: pattern point {np.round(h.pattern_point, 4).tolist()} "
                                  "is outside the sheet")
        if self.parts is not None:
            pieces.route_handles(self, handles)
            return
        for h in handles:
            prev = self.handles.get(h.id)
            self.handles[h.id] = h.copy()
            if not h.grip:
                if self.grips.pop(h.id, None) is not None:
                    self.grips_changed()
                    if self.layer is not None:
                        self.layer.release_grip(h.id)
                self.prev_targets.pop(h.id, None)
            elif prev is None or not prev.grip or h.id not in self.grips:
                if self.layer is not None and self.layer.add_grip(h.id, h.pattern_point, self.x_at(h.pattern_point)):
                    self.apply_layout(self.layer.rebuild())
                self.grips[h.id] = self._grip_at(h.pattern_point)
                self.grips_changed()

    def holds(self, uv: np.ndarray) -> bool:
        """Is pattern point uv on the sheet (on one of its parts, once torn apart)?"""
        if self.parts is not None:
            return pieces.owner_of(self.parts, uv) is not None
        return outline_mod.contains(self.outline, uv, tol=1e-6)

    def grips_changed(self) -> None:
        """Grips were added, removed or moved to other vertices: their layout is made again."""
        self._grip_layout = None

    def _grip_at(self, uv: np.ndarray) -> Grip:
        return grip_at(self.mesh.P, self.mesh.topo, uv, self.cfg.grip_radius)

    def _layout(self) -> tuple:
        """(handle ids, held vertices, their pattern offsets, owning handle) of the grips."""
        if self._grip_layout is None:  # rebuilt only when grips change
            ids = list(self.grips)
            self._grip_layout = (ids, *grip_layout([self.grips[i] for i in ids]))
        return self._grip_layout

    def held(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vertices the handles hold this frame, their targets at its start and end.

        Each finger's tangent plane carries its control vertices at their
        pattern offsets, rotated by the finger's orientation; positions move
        linearly over the frame. A vertex claimed by two handles stays with the
        first. Returns (vertex indices (k,), start targets (k, 3), end targets (k, 3)).
        """
        if not self.grips:
            return np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3))
        ids, verts, offs, owner = self._layout()
        end = np.array([self.handles[i].position for i in ids])
        start = np.array([self.prev_targets.get(i, self.handles[i].position) for i in ids])
        local = held_offsets(offs, owner, np.array([self.handles[i].orientation for i in ids]))
        return verts, start[owner] + local, end[owner] + local

    def held_mask(self) -> np.ndarray:
        """(n,) bool: the vertices the handles hold."""
        if self.parts is not None:
            return np.concatenate([p.held_mask() for p in self.parts])
        fixed = np.zeros(len(self.X), bool)
        if self.grips:
            fixed[self._layout()[1]] = True
        return fixed

    # ---------------------------------------------------------------- S_P edits
    def x_at(self, uv: np.ndarray) -> np.ndarray:
        """(3,) the surface point at pattern point uv (barycentric in its S_P triangle)."""
        tri, w = locate(np.asarray(uv, float)[None], self.mesh.P, self.mesh.F)
        return w[0] @ self.X[self.mesh.F[tri[0]]]

    def add_crease(self, a: np.ndarray, b: np.ndarray, angle: float) -> None:
        """A pre-set crease from pattern point a to b (Fig. 2.26 row 4): an S_P edge,
        damaged (D) with rest dihedral ``angle``, a border between flat regions."""
        if self.layer is None or self.parts is not None:
            raise ValueError("creases need the geometric layer (geometric=true) on an untorn sheet")
        self.layer.add_crease(np.asarray(a, float), np.asarray(b, float), float(angle), self.x_at)
        self.apply_layout(self.layer.rebuild())

    def apply_layout(self, layout) -> None:
        """Replace S_P by the one rebuilt from S_G: state carried over
        (physical_builder.transfer), solver and grips rebuilt, plasticity
        around singular vertices (Eq. 2.1–2.2)."""
        old = self.mesh
        sg = self.layer.sg
        X, V = transfer(old.P, old.F, self.X, self.V, layout.P, old.topo.boundary_loops[0])
        X[:sg.n] = sg.x
        self.mesh = self._physical_mesh(layout.P, layout.F)
        self.X, self.V = X, V
        sing = sg.singular()
        if len(sing) or sg.crease_rest:
            rest, dmg = plastic_hinges(self.mesh.hinges, self.mesh.edges, len(layout.P), sing, X,
                                       self.cfg.theta_rest, self.cfg.damage, sg.crease_rest)
            self.mesh.set_plasticity(rest, dmg)
        self.reset_solver()
        for hid in list(self.grips):
            self.grips[hid] = self._grip_at(self.handles[hid].pattern_point)
        self.grips_changed()

    def apply_cut(self, m) -> None:
        """Take S_P as cut by a tear (mesh_cut.MeshState): the same vertices
        plus the inserted and duplicated ones, state carried; solver rebuilt."""
        self.mesh = self._physical_mesh(m.P, m.F)
        self.X, self.V = np.ascontiguousarray(m.X), np.ascontiguousarray(m.V)
        self.reset_solver()
        self.grips_changed()

    def drop_geometry(self) -> None:
        """Go on with the physical layer alone (a tear is about to split the
        sheet, which S_G's single outline loop cannot hold; once it has, the
        step makes each piece a part with its own S_G, pieces.split). S_P keeps
        its vertices, rest angles and damage: the creases stay, and so do the
        singular points (S_P vertices, which later cuts keep)."""
        if self.layer is not None:
            self.frozen_singular = self.layer.sg.singular().copy()
        self.layer = None

    # ------------------------------------------------------------------ a frame
    def step(self, dt: float | None = None) -> StepReport:
        """One frame of ``dt`` seconds (default cfg.frame_dt): every stage, and its report."""
        dt = self.cfg.frame_dt if dt is None else dt
        if self.parts is not None:
            return pieces.step_parts(self, dt)
        return self.after_physics(dt, self.physics(dt, self.held()))

    def physics(self, dt: float, held: tuple) -> PhysicsResult:
        """Stage 1 with the handles at ``held``'s targets (physics/frame_step.py); the
        state is kept only if it succeeded. Then the self-contacts for the friction sound."""
        t0 = time.perf_counter()
        holds = self.solver.held_moves
        ok, X, V, n_sub, iters, energy, reason, converged = guarded_frame(
            self.solver, self.mesh, self.cfg, self.material.stretch_stiffness * self.cfg.stretch_scale,
            self.X, self.V, dt, held)
        holds = self.solver.held_moves - holds
        t1 = time.perf_counter()
        self_contacts = np.zeros(0, np.int64)
        if ok:
            self.X, self.V = X, V
            if self.cfg.self_collision:
                self_contacts = touching(self.X, self.solver.contacts, self.cfg.contact_thickness)
        t2 = time.perf_counter()
        return PhysicsResult(ok, n_sub, iters, energy, reason, converged, self_contacts,
                             {"physics_ms": (t1 - t0) * 1e3, "collisions_ms": (t2 - t1) * 1e3}, holds)

    def after_physics(self, dt: float, ph: PhysicsResult) -> StepReport:
        """The stages after the physics: tearing, then the geometric layer; the frame's report."""
        ok, reason, self_contacts = ph.ok, ph.reason, ph.self_contacts
        t2 = time.perf_counter()
        for hid in self.grips:
            self.prev_targets[hid] = self.handles[hid].position.copy()
        advances, tear_ms = [], 0.0
        if ok and self.tearing is not None:
            try:
                advances = self.tearing.step(self, dt)
            except Exception as exc:  # noqa: BLE001 — a failed cut leaves S_P as it was; the simulation goes on
                reason = f"tearing skipped this frame: {type(exc).__name__}: {exc}"
            if advances and self.cfg.geometric and self.layer is None and self.parts is None:
                pieces.split(self)          # the tear split the sheet: one S_G per piece
            if advances and self.cfg.self_collision:
                self_contacts = touching_now(self.mesh, self.cfg, self.X)
            tear_ms = (time.perf_counter() - t2) * 1e3
        geo = None
        if ok and self.layer is not None and self.parts is None:
            try:
                geo = self.layer.step(self, self.rng)
                self.layer.keep()
            except Exception as exc:  # noqa: BLE001 — a geometric-layer bug must not stop the simulation
                geo = self.layer.recover(self, exc)
                reason = f"geometric layer skipped this frame: {type(exc).__name__}: {exc}"
            if geo.remeshed and self.cfg.self_collision:
                self_contacts = touching_now(self.mesh, self.cfg, self.X)
            if self.cfg.debug_invariants:
                check_invariants(self)
        z0 = self.cfg.table_height + self.cfg.contact_thickness
        table = np.nonzero(self.X[:, 2] < z0)[0] if self.cfg.table else np.zeros(0, np.int64)
        c_mean, n_comp, strain_mean = length_measures(self.mesh.edge_strain(self.X))
        report = StepReport(self.frame, ok, ph.substeps, ph.iterations, ph.energy, c_mean, n_comp, table,
                            self_contacts,
                            {**ph.stages_ms, **({"tearing_ms": tear_ms} if self.tearing is not None else {}),
                             **(geo.stages_ms if geo else {})}, reason, ok and ph.converged,
                            strain_mean=strain_mean, held_moves=ph.held_moves)
        report.geometry = geo
        report.tear_advances = advances
        self.frame += 1
        return report

    # ------------------------------------------------------------------ queries
    def part_offsets(self) -> np.ndarray:
        """First S_P index of each part in the composite S_P."""
        return pieces.part_offsets(self.parts)

    def singular_vertices(self) -> np.ndarray:
        """S_P indices of the singular points (S_G's, or those it had when the
        sheet went on with the physical layer alone)."""
        if self.parts is not None:
            return self.layer.sg.singular() if self.layer is not None else \
                np.concatenate([o + p.singular_vertices() for p, o in zip(self.parts, self.part_offsets())])
        if self.layer is not None:
            return self.layer.sg.singular()
        return self.frozen_singular

    def piece_ids(self) -> np.ndarray:
        """(T,) per triangle, the connected piece it belongs to (more than one after a tear
        crossed the sheet). Found once per S_P (every change of S_P is a new mesh)."""
        if self._pieces is not None and self._pieces[0] is self.mesh:
            return self._pieces[1]
        if self.parts is not None:
            out, base = [], 0
            for p in self.parts:
                ids = p.piece_ids()
                out.append(ids + base)
                base += int(ids.max()) + 1 if len(ids) else 1
            ids = np.concatenate(out)
        else:
            ids = connected_pieces(self.mesh.F, len(self.X))
        self._pieces = (self.mesh, ids)
        return ids
