"""The simulated sheet: S_P state, handles, and the per-frame step.

    sheet = Sheet.rectangle(0.1, 0.1, SheetConfig())
    sheet.set_handles([HandleState("left", [0, 0], [0, 0, 0.02]), ...])
    report = sheet.step()            # one frame (cfg.frame_dt)

The step is stage 1 of the design's frame (physics on S_P, handles hard,
table and self-contact); the geometric stages build on it. Guards: a step
that fails (non-finite values, a failed Newton solve, an energy jump) is
retried with twice, four times, ... the substeps; if every retry fails (or the
handles stretch the sheet past ``max_mean_strain``, which no substep fixes) the
last good state is kept and the report says why.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from paper_ros.geometry import outline as outline_mod
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.geometric.geometric_layer import GeometricLayer
from paper_ros.sheet.grip import Grip, grip_at, grip_layout, held_offsets
from paper_ros.sheet.handles import HandleState
from paper_ros.sheet.physics.integrator import ImplicitEuler
from paper_ros.sheet.material import material
from paper_ros.sheet.physics.mesh import build_mesh
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.contact.barrier import EDGE_PATTERN_MIN, Contacts, contact_pairs, pair_distances


class HandleError(ValueError):
    """A handle that cannot be applied (non-finite pose, grip outside the sheet)."""


@dataclass
class StepReport:
    frame: int
    ok: bool
    substeps: int
    newton_iterations: int
    energy: float
    c_mean: float            # Table 2.4: mean compression max(0, (l̄ − l)/l̄) over the edges
    n_comp: float            # Table 2.4: share of edges compressed by more than 1 %
    table_contacts: np.ndarray
    self_contacts: np.ndarray
    stages_ms: dict = field(default_factory=dict)
    reason: str = ""
    converged: bool = True   # False: Newton hit its iteration cap on some substep (step still accepted)
    geometry: object = None  # GeometryReport of the S_G step (None with the geometric layer off)
    tear_advances: list = field(default_factory=list)   # tearing.Advance of each tip that moved
    strain_mean: float = 0.0 # mean |l − l̄|/l̄ over the edges: stretch counted too (stricter than c_mean)


def length_measures(strain: np.ndarray) -> tuple[float, float, float]:
    """(c_mean, n_comp, strain_mean) of per-edge strains (l − l̄)/l̄. c_mean and
    n_comp are Table 2.4's: E_length = (l̄ − l)/l̄ is the compression, and a
    stretched edge counts as no compression (not as negative compression, which
    would let stretch cancel it); strain_mean counts stretch as error too."""
    if not len(strain):
        return 0.0, 0.0, 0.0
    return (float(np.mean(np.maximum(-strain, 0.0))), float(np.mean(strain < -0.01)),
            float(np.mean(np.abs(strain))))


@dataclass
class _Physics:
    """What the physics stage of a frame left for the stages after it."""
    ok: bool
    substeps: int
    iterations: int
    energy: float
    reason: str
    converged: bool
    self_contacts: np.ndarray
    stages_ms: dict


class Sheet:
    def __init__(self, outline: np.ndarray, cfg: SheetConfig | None = None, X: np.ndarray | None = None,
                 pattern_mesh: tuple[np.ndarray, np.ndarray] | None = None):
        """``pattern_mesh`` (P, F): a fixed S_P to simulate instead of one sampled
        from the outline (physics only: needs ``geometric: false``)."""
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
        self.mesh = PhysicalMesh.build(P, F, self.material.grammage,
                                       self.material.bending_stiffness * self.cfg.bend_scale)
        self.X = np.c_[P, np.full(len(P), z0)] if X is None else X
        self.V = np.zeros_like(self.X)
        self.handles: dict[str, HandleState] = {}
        self.grips: dict[str, Grip] = {}
        self._prev_targets: dict[str, np.ndarray] = {}
        self._grip_layout = None
        self.frame = 0
        self.rng = np.random.default_rng(self.cfg.seed)
        self.is_part = False               # a piece of a torn sheet: the whole sheet steps it (pieces.py)
        self._reset_solver()
        self.parts: list | None = None     # after a tear split the sheet: one Sheet per piece (pieces.py)
        self.tearing = None
        if self.cfg.tearing:
            from paper_ros.sheet.tearing.tearing import Tearing
            self.tearing = Tearing(self.cfg, self.outline, self.rng)

    @property
    def _solver(self) -> ImplicitEuler:
        """The implicit solver of the current S_P (made on first use where
        _reset_solver left none)."""
        if self._solver_made is None:
            self._solver_made = ImplicitEuler(self.mesh, self._solver_params())
        return self._solver_made

    @_solver.setter
    def _solver(self, solver: ImplicitEuler | None) -> None:
        self._solver_made = solver

    def _reset_solver(self) -> None:
        """A new S_P: its solver now (its banded ordering is a remeshing cost), or
        on first use for a part, which the whole sheet steps."""
        self._solver = None if self.is_part else ImplicitEuler(self.mesh, self._solver_params())

    @staticmethod
    def warm_up() -> None:
        """Compile (or load from numba's cache) every kernel a step uses, on a
        tiny sheet, so the first real frame is not minutes late on a fresh install."""
        s = Sheet.rectangle(0.02, 0.02, SheetConfig(rho_bound=200.0, rho_int=20000.0))
        s.set_handles([HandleState("warm", np.zeros(2), np.array([0.0, 0.0, 0.002]))])
        s.X[-1, 2] = -1e-4  # exercise the collision and table paths too
        s.step()
        s.step()

    @classmethod
    def rectangle(cls, width: float, height: float, cfg: SheetConfig | None = None) -> "Sheet":
        return cls(outline_mod.rectangle(width, height), cfg)

    def _solver_params(self) -> dict:
        c, m = self.cfg, self.material
        ks = m.stretch_stiffness * c.stretch_scale
        return {"mu": ks / (2 * (1 + m.poisson)), "lam": ks * m.poisson / (1 - m.poisson ** 2),
                "gravity": c.gravity, "damping": c.damping, "table": c.table,
                "ztable": c.table_height, "dhat": c.contact_thickness, "kc": c.contact_stiffness,
                "friction": c.friction,
                "iterations": c.newton_iterations, "tolerance": c.newton_tolerance,
                "exact_hessian": c.exact_hessian, "exact_tail": c.exact_tail,
                "chord_every": c.newton_chord_every, "chord_below": c.newton_chord_below,
                # stacked layers touch through many edge pairs: the whole contact Hessian keeps
                # their Newton quiet (a fold at rest took 10–12 iterations with the blocks, 0–1)
                **({"rank_one_max": 64} if c.edge_contact else {})}

    # ------------------------------------------------------------------ handles
    def set_handles(self, handles: list[HandleState]) -> None:
        """Apply a handle message: new ids appear, known ids move, grip=false releases.

        Raises HandleError (and changes nothing) for non-finite values, a grip
        outside the outline, or duplicate ids.
        """
        ids = [h.id for h in handles]
        if len(set(ids)) != len(ids):
            raise HandleError(f"duplicate handle ids in {ids}")
        for h in handles:
            if not (np.all(np.isfinite(h.position)) and np.all(np.isfinite(h.orientation))
                    and np.all(np.isfinite(h.pattern_point))):
                raise HandleError(f"handle {h.id!r}: non-finite pose or pattern point")
            if float(h.orientation @ h.orientation) < 1e-18:
                raise HandleError(f"handle {h.id!r}: zero quaternion")
            # The pattern point is read only when the handle (re-)grips.
            regrip = h.grip and (h.id not in self.grips or not self.handles[h.id].grip)
            if regrip and not self._holds(h.pattern_point):
                raise HandleError(f"handle {h.id!r}: pattern point {np.round(h.pattern_point, 4).tolist()} "
                                  "is outside the sheet")
        if self.parts is not None:
            self._route_handles(handles)
            return
        for h in handles:
            prev = self.handles.get(h.id)
            self.handles[h.id] = h.copy()
            if not h.grip:
                if self.grips.pop(h.id, None) is not None:
                    self._grip_layout = None
                    if self.layer is not None:
                        self.layer.release_grip(h.id)
                self._prev_targets.pop(h.id, None)
            elif prev is None or not prev.grip or h.id not in self.grips:
                if self.layer is not None and self.layer.add_grip(h.id, h.pattern_point, self._x_at(h.pattern_point)):
                    self.apply_layout(self.layer.rebuild())
                self.grips[h.id] = self._grip_at(h.pattern_point)
                self._grip_layout = None

    def _holds(self, uv: np.ndarray) -> bool:
        """Is pattern point uv on the sheet (on one of its parts, once torn apart)?"""
        if self.parts is not None:
            from paper_ros.sheet.tearing.pieces import owner_of
            return owner_of(self.parts, uv) is not None
        return outline_mod.contains(self.outline, uv, tol=1e-6)

    def _route_handles(self, handles: list[HandleState]) -> None:
        """A torn-apart sheet: each handle to the part that holds it; a handle that
        (re-)grips goes to the part under its pattern point (released from another)."""
        from paper_ros.sheet.tearing.pieces import owner_of
        for h in handles:
            holder = next((p for p in self.parts if h.id in p.handles), None)
            regrip = h.grip and (holder is None or not holder.handles[h.id].grip)
            if regrip:
                target = owner_of(self.parts, h.pattern_point)
                if holder is not None and holder is not target:
                    holder.set_handles([HandleState(h.id, h.pattern_point, h.position, h.orientation, grip=False)])
                    holder.handles.pop(h.id, None)
                holder = target
            (holder or self.parts[0]).set_handles([h])
            self.handles[h.id] = h.copy()
        self._merge_parts()

    def add_crease(self, a: np.ndarray, b: np.ndarray, angle: float) -> None:
        """A pre-set crease from pattern point a to b (Fig. 2.26 row 4): an S_P edge,
        damaged (D) with rest dihedral ``angle``, a border between flat regions."""
        if self.layer is None or self.parts is not None:
            raise ValueError("creases need the geometric layer (geometric=true) on an untorn sheet")
        self.layer.add_crease(np.asarray(a, float), np.asarray(b, float), float(angle), self._x_at)
        self.apply_layout(self.layer.rebuild())

    def _x_at(self, uv: np.ndarray) -> np.ndarray:
        from paper_ros.geometry.pattern2d import locate
        tri, w = locate(np.asarray(uv, float)[None], self.mesh.P, self.mesh.F)
        return w[0] @ self.X[self.mesh.F[tri[0]]]

    def apply_layout(self, layout) -> None:
        """Replace S_P by the one rebuilt from S_G: state carried over
        (physical_builder.transfer), solver and grips rebuilt, plasticity
        around singular vertices (Eq. 2.1–2.2)."""
        from paper_ros.sheet.geometric.physical_builder import transfer
        from paper_ros.sheet.physics.plasticity import plastic_hinges
        old = self.mesh
        sg = self.layer.sg
        X, V = transfer(old.P, old.F, self.X, self.V, layout.P, old.topo.boundary_loops[0])
        X[:sg.n] = sg.x
        self.mesh = PhysicalMesh.build(layout.P, layout.F, self.material.grammage,
                                       self.material.bending_stiffness * self.cfg.bend_scale)
        self.X, self.V = X, V
        sing = sg.singular()
        if len(sing) or sg.crease_rest:
            rest, dmg = plastic_hinges(self.mesh.hinges, self.mesh.edges, len(layout.P), sing, X,
                                       self.cfg.theta_rest, self.cfg.damage, sg.crease_rest)
            self.mesh.set_plasticity(rest, dmg)
        self._reset_solver()
        for hid in list(self.grips):
            self.grips[hid] = self._grip_at(self.handles[hid].pattern_point)
        self._grip_layout = None

    def _grip_at(self, uv: np.ndarray) -> Grip:
        return grip_at(self.mesh.P, self.mesh.topo, uv, self.cfg.grip_radius)

    def _held(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vertices the handles hold this frame, their targets at its start and end.

        Each finger's tangent plane carries its control vertices at their
        pattern offsets, rotated by the finger's orientation; positions move
        linearly over the frame. A vertex claimed by two handles stays with the
        first. Returns (vertex indices, start targets, end targets).
        """
        if not self.grips:
            return np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3))
        ids, verts, offs, owner = self._layout()
        end = np.array([self.handles[i].position for i in ids])
        start = np.array([self._prev_targets.get(i, self.handles[i].position) for i in ids])
        local = held_offsets(offs, owner, np.array([self.handles[i].orientation for i in ids]))
        return verts, start[owner] + local, end[owner] + local

    def _layout(self) -> tuple:
        """(handle ids, held vertices, their pattern offsets, owning handle) of the grips."""
        if self._grip_layout is None:  # rebuilt only when grips change
            ids = list(self.grips)
            self._grip_layout = (ids, *grip_layout([self.grips[i] for i in ids]))
        return self._grip_layout

    def held_mask(self) -> np.ndarray:
        """(n,) bool: the vertices the handles hold (what _targets fixes)."""
        if self.parts is not None:
            return np.concatenate([p.held_mask() for p in self.parts])
        fixed = np.zeros(len(self.X), bool)
        if self.grips:
            fixed[self._layout()[1]] = True
        return fixed

    def _targets(self, s: float, held=None) -> tuple[np.ndarray, np.ndarray]:
        """Fixed mask and targets at fraction s of the frame."""
        verts, t0, t1 = self._held() if held is None else held
        fixed = np.zeros(len(self.X), bool)
        fixed[verts] = True
        targets = self.X.copy()
        targets[verts] = t0 + s * (t1 - t0)
        return fixed, targets

    # --------------------------------------------------------------------- step
    def step(self, dt: float | None = None) -> StepReport:
        dt = self.cfg.frame_dt if dt is None else dt
        if self.parts is not None:
            return self._step_parts(dt)
        ph = self._physics(dt, self._held())
        return self._after_physics(dt, ph)

    def _physics(self, dt: float, held) -> "_Physics":
        """Stage 1: the implicit step with the handles at ``held``'s targets,
        retried with more substeps on failure; the state is kept only if it
        succeeded. Then the self-contacts for the friction sound."""
        t0 = time.perf_counter()
        X0, V0 = self.X.copy(), self.V.copy()
        reason, iters, energy, ok, converged = "", 0, 0.0, False, False
        n_sub = self.cfg.substeps
        for attempt in range(self.cfg.max_substep_halvings + 1):
            try:
                ok, X, V, iters, energy, reason, converged = self._integrate(X0, V0, dt, n_sub, held)
            except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:   # a degenerate state
                ok, X, V, iters, energy, reason, converged = False, X0, V0, 0, 0.0, f"solver error: {exc}", False
            if ok:
                break
            if attempt < self.cfg.max_substep_halvings:
                n_sub *= 2
        if ok:
            stretch = float(np.mean(np.abs(self.mesh.edge_strain(X))))
            if stretch > self.cfg.max_mean_strain:   # more substeps would not help: the handles ask for it
                ok, reason = False, (f"mean edge strain {stretch:.0%} > max_mean_strain "
                                     f"{self.cfg.max_mean_strain:.0%}: the handles pull the sheet further "
                                     "apart than it reaches")
        t1 = time.perf_counter()
        self_contacts = np.zeros(0, np.int64)
        if ok:
            self.X, self.V = X, V
            if self.cfg.self_collision:
                self_contacts = self._self_contacts()
        t2 = time.perf_counter()
        return _Physics(ok, n_sub, iters, energy, reason, converged, self_contacts,
                        {"physics_ms": (t1 - t0) * 1e3, "collisions_ms": (t2 - t1) * 1e3})

    def _after_physics(self, dt: float, ph: "_Physics") -> StepReport:
        """Stages after the physics: tearing, then the geometric layer (Algorithm 1);
        the frame's report."""
        ok, reason, self_contacts = ph.ok, ph.reason, ph.self_contacts
        t2 = time.perf_counter()
        for hid in self.grips:
            self._prev_targets[hid] = self.handles[hid].position.copy()
        advances, tear_ms = [], 0.0
        if ok and self.tearing is not None:
            try:
                advances = self.tearing.step(self, dt)
            except Exception as exc:  # noqa: BLE001 — a failed cut leaves S_P as it was; the simulation goes on
                reason = f"tearing skipped this frame: {type(exc).__name__}: {exc}"
            if advances and self.cfg.geometric and self.layer is None and self.parts is None:
                self._split_into_parts()          # the tear split the sheet: one S_G per piece
            if advances and self.cfg.self_collision:
                self_contacts = self._contacts_now()
            tear_ms = (time.perf_counter() - t2) * 1e3
        geo = None
        if ok and self.layer is not None and self.parts is None:
            try:
                geo = self.layer.step(self, self.rng)
                self._keep_structure()
            except Exception as exc:  # noqa: BLE001 — a geometric-layer bug must not stop the simulation
                geo = self._recover_structure(exc)
                reason = f"geometric layer skipped this frame: {type(exc).__name__}: {exc}"
            if geo.remeshed and self.cfg.self_collision:
                self_contacts = self._contacts_now()
            if self.cfg.debug_invariants:
                from paper_ros.sheet.invariants import check_invariants
                check_invariants(self)
        z0 = self.cfg.table_height + self.cfg.contact_thickness
        table = np.nonzero(self.X[:, 2] < z0)[0] if self.cfg.table else np.zeros(0, np.int64)
        c_mean, n_comp, strain_mean = length_measures(self.mesh.edge_strain(self.X))
        report = StepReport(self.frame, ok, ph.substeps, ph.iterations, ph.energy, c_mean, n_comp, table,
                            self_contacts,
                            {**ph.stages_ms, **({"tearing_ms": tear_ms} if self.tearing is not None else {}),
                             **(geo.stages_ms if geo else {})}, reason, ok and ph.converged,
                            strain_mean=strain_mean)
        report.geometry = geo
        report.tear_advances = advances
        self.frame += 1
        return report

    def retear(self, outline: np.ndarray, steps: list) -> bool:
        """Coupled tearing: the outline with its notches changed by the tear
        ``steps`` [(s_t, s_{t+1}), …]; S_G is moved onto it (tear_remesh.retear)
        and S_P rebuilt from S_G. False (nothing changed) if S_G cannot take it."""
        from paper_ros.sheet.geometric.surface_map import SurfaceMap
        from paper_ros.sheet.geometric.tear_remesh import retear

        layer = self.layer
        layer.sg.x = self.X[:layer.sg.n].copy()      # S_G on the surface as the physics left it
        snap = layer.snapshot()
        keep = set(layer.grip_vertex.values())
        surf = SurfaceMap.of(self.mesh, self.X, self.V, layer.sg.loop)

        def bent(a: int, b: int) -> bool:            # a ruling bent past θ0 bounds a tip's hole (e_sup)
            return surf.edge_angle(a, b) > self.cfg.theta0

        for cones in (True, False):         # the tip's cones (cases 1–2) if S_G takes them, else flat
            try:
                remap = retear(layer.sg, outline, steps, self._x_at, self.cfg.tear_gap, keep,
                               snap=0.15 / self.cfg.rho_bound, cones=cones, bent=bent)
                if not layer.sg.tiles():        # regions overlapping past a lip (crumple_tear, a piece)
                    covered, area = layer.sg.coverage()
                    raise ValueError(f"torn S_G covers {covered:.6g} m² of {area:.6g} m²")
                if remap is not None:
                    layer.renumber(remap)
                layout = layer.rebuild()
                break
            except (ValueError, RuntimeError, IndexError) as exc:
                layer.restore(snap)
                layer.sg.touch()
                error = exc
        else:
            self.last_retear_error = f"{type(error).__name__}: {error}"
            return False
        self.outline = np.asarray(outline, float)
        self.apply_layout(layout)
        self._keep_structure()          # a failing geometric step falls back on the torn S_G
        return True

    def drop_geometry(self) -> None:
        """Go on with the physical layer alone (a tear is about to split the
        sheet, which S_G's single outline loop cannot hold; once it has, the
        step makes each piece a part with its own S_G, ``_split_into_parts``).
        S_P keeps its vertices, rest angles and damage: the creases stay, and
        so do the singular points (S_P vertices, which later cuts keep)."""
        if self.layer is not None:
            self._frozen_singular = self.layer.sg.singular().copy()
        self.layer = None

    def singular_vertices(self) -> np.ndarray:
        """S_P indices of the singular points (S_G's, or those it had when the
        sheet went on with the physical layer alone)."""
        if self.parts is not None:
            return self.layer.sg.singular() if self.layer is not None else \
                np.concatenate([o + p.singular_vertices() for p, o in zip(self.parts, self.part_offsets())])
        if self.layer is not None:
            return self.layer.sg.singular()
        return getattr(self, "_frozen_singular", np.zeros(0, np.int64))

    def apply_cut(self, m) -> None:
        """Take S_P as cut by a tear (mesh_cut.MeshState): the same vertices
        plus the inserted and duplicated ones, state carried; solver rebuilt."""
        self.mesh = PhysicalMesh.build(m.P, m.F, self.material.grammage,
                                       self.material.bending_stiffness * self.cfg.bend_scale)
        self.X, self.V = np.ascontiguousarray(m.X), np.ascontiguousarray(m.V)
        self._reset_solver()
        self._grip_layout = None

    def piece_ids(self) -> np.ndarray:
        """Per triangle, the connected piece it belongs to (more than one after a tear crossed the sheet)."""
        from paper_ros.sheet.tearing.mesh_cut import pieces
        if self.parts is not None:
            out, base = [], 0
            for p in self.parts:
                ids = p.piece_ids()
                out.append(ids + base)
                base += int(ids.max()) + 1 if len(ids) else 1
            return np.concatenate(out)
        return pieces(self.mesh.F, len(self.X))

    # ------------------------------------------------------------ torn apart
    def part_offsets(self) -> np.ndarray:
        """First S_P index of each part in the composite S_P."""
        return np.cumsum([0] + [len(p.X) for p in self.parts])[:-1]

    def _split_into_parts(self) -> None:
        """The physical layer has just cut S_P into pieces: each becomes a part
        with its own S_G (pieces.py); this sheet shows their union."""
        from paper_ros.sheet.tearing.pieces import MergedLayer, MergedTearing, split_into_parts
        record = self.tearing.tears
        parts = split_into_parts(self)
        for t in record:                   # an unfinished tear goes on from its part's inward corner there
            t.active, t.tip = False, -1
        self.parts = parts
        self.layer = MergedLayer(self) if any(p.layer is not None for p in parts) else None
        self.tearing = MergedTearing(self, record)
        self._merged_meshes = None
        self._merge_parts()

    def _merge_parts(self) -> bool:
        """The composite's S_P, state and grips from its parts (a part that split
        in turn gives its own parts' place to them). True when S_P changed (and
        with it the solver)."""
        from paper_ros.sheet.tearing.pieces import merged_grips, merged_mesh, merged_plasticity
        flat = []
        for p in self.parts:
            if p.parts is not None:
                self.tearing.record += p.tearing.record
                flat += p.parts
            else:
                flat.append(p)
        self.parts = flat
        if self.layer is None and any(p.layer is not None for p in flat):
            from paper_ros.sheet.tearing.pieces import MergedLayer
            self.layer = MergedLayer(self)
        meshes = [p.mesh for p in flat]
        changed = self._merged_meshes is None or len(meshes) != len(self._merged_meshes) or \
            any(a is not b for a, b in zip(meshes, self._merged_meshes))
        if changed:          # one S_P for the physics: the parts' meshes side by side, their plasticity
            self.mesh = merged_mesh(flat, self.material.grammage, self.material.bending_stiffness * self.cfg.bend_scale)
            self.mesh.set_plasticity(*merged_plasticity(flat, self.mesh))
            self._reset_solver()
            self._merged_meshes = meshes
        self.X = np.concatenate([p.X for p in flat])
        self.V = np.concatenate([p.V for p in flat])
        self.grips = merged_grips(flat, self.part_offsets())
        self._grip_layout = None
        return changed

    def _step_parts(self, dt: float) -> StepReport:
        """The physics on the union of the parts (they collide), then each part's
        tearing and geometric stages; the report in the composite's indices."""
        from paper_ros.sheet.geometric.geometric_layer import GeometryReport
        off = self.part_offsets()
        helds = [p._held() for p in self.parts]
        held = (np.concatenate([h[0] + o for h, o in zip(helds, off)]).astype(np.int64),
                np.concatenate([h[1] for h in helds]).reshape(-1, 3),
                np.concatenate([h[2] for h in helds]).reshape(-1, 3))
        ph = self._physics(dt, held)
        reps = []
        for p, o in zip(self.parts, off):
            n = len(p.X)
            if ph.ok:
                p.X, p.V = self.X[o:o + n].copy(), self.V[o:o + n].copy()
            sc = ph.self_contacts
            mine = _Physics(ph.ok, ph.substeps, ph.iterations, ph.energy, "", ph.converged,
                            sc[(sc >= o) & (sc < o + n)] - o, {})
            reps.append(p._after_physics(dt, mine))
        off = self.part_offsets()       # the parts' reports index their S_P as their stages left it
        changed = self._merge_parts()
        cat = (lambda arrs: np.concatenate(arrs).astype(np.int64) if arrs else np.zeros(0, np.int64))
        c_mean, n_comp, strain_mean = length_measures(self.mesh.edge_strain(self.X))
        stages = dict(ph.stages_ms)
        for r in reps:
            for k, v in r.stages_ms.items():
                stages[k] = stages.get(k, 0.0) + v
        self_contacts = ph.self_contacts
        if changed and self.cfg.self_collision:
            self_contacts = self._contacts_now()
        geos = [(r.geometry, o) for r, o in zip(reps, off) if r.geometry is not None]
        geo = None
        if geos:
            geo = GeometryReport(stages_ms={}, remeshed=any(g.remeshed for g, _ in geos),
                                 new_singular=[int(v) + int(o) for g, o in geos for v in g.new_singular],
                                 e_sing=[e for g, _ in geos for e in g.e_sing],
                                 events={"parts": [g.events for g, _ in geos]})
        reason = "; ".join([ph.reason] * bool(ph.reason) +
                           [f"part {k}: {r.reason}" for k, r in enumerate(reps) if r.reason])
        report = StepReport(self.frame, ph.ok, ph.substeps, ph.iterations, ph.energy, c_mean, n_comp,
                            cat([r.table_contacts + o for r, o in zip(reps, off)]), self_contacts, stages,
                            reason, ph.ok and ph.converged, strain_mean=strain_mean)
        report.geometry = geo
        report.tear_advances = [a for r in reps for a in r.tear_advances]
        self.frame += 1
        return report

    def _integrate(self, X0, V0, dt, n_sub, held):
        h = dt / n_sub
        X, V = X0, V0
        e_start = self._solver.potential(X0, X0, 0.0) + 0.5 * float(np.sum(self.mesh.mass[:, None] * V0 ** 2))
        iters = 0
        converged = True
        for k in range(n_sub):
            fixed, targets = self._targets((k + 1) / n_sub, held)
            contacts = None
            if self.cfg.self_collision:
                # Track every face a vertex could reach this step (twice its last displacement).
                th = self.cfg.contact_thickness
                speed = np.linalg.norm(V, axis=1)
                reach = 3.0 * th + 2.0 * h * float(np.max(speed))
                cell = float(np.max(self.mesh.rest_length))
                grow = None
                if self.cfg.edge_contact:      # each vertex's own reach (find_edge_contacts)
                    moved = np.linalg.norm(targets - X, axis=1)       # the held ones: this step's move
                    grow = np.minimum(2.0 * np.maximum(h * speed, moved), 0.5 * cell)
                contacts = self._contact_pairs(X, min(reach, cell), cell, grow)
            r = self._solver.step(X, V, fixed, targets, h, contacts)
            iters += r.iterations
            if not r.ok:
                return False, X0, V0, iters, r.energy, r.reason, False
            converged &= r.converged
            X, V = r.X, r.V
        kinetic = 0.5 * float(np.sum(self.mesh.mass[:, None] * V ** 2))
        e_end = r.energy + kinetic
        work = self._handle_work_bound(X0, X, held[0])
        if e_end - e_start > self.cfg.energy_jump * (abs(e_start) + 1e-6) + work:
            return False, X0, V0, iters, e_end, f"energy jump {e_start:.3g} → {e_end:.3g} J", False
        return True, X, V, iters, r.energy, "", converged

    def _handle_work_bound(self, X0, X, held_vertices) -> float:
        """Generous bound on the energy handles may inject in a step (stiff stretch times displacement²)."""
        if not len(held_vertices):
            return 0.0
        disp = float(np.max(np.linalg.norm(X[held_vertices] - X0[held_vertices], axis=1)))
        return self.material.stretch_stiffness * self.cfg.stretch_scale * disp * disp * 10.0

    def _keep_structure(self) -> None:
        """Snapshot S_G when it changed (to fall back on if a later geometric step fails)."""
        layer = self.layer
        if getattr(self, "_sg_snapshot_version", None) != layer.sg.version:
            self._sg_snapshot = layer.snapshot()
            self._sg_snapshot_version = layer.sg.version

    def _recover_structure(self, exc: Exception):
        """Back to the last good S_G, placed on the current surface, and S_P rebuilt from it."""
        from paper_ros.sheet.geometric.geometric_layer import GeometryReport

        layer = self.layer
        snap = getattr(self, "_sg_snapshot", None)
        if snap is not None:
            layer.restore(snap)
            layer.sg.x = np.array([self._x_at(uv) for uv in layer.sg.uv])
            layer.sg.touch()
            self.apply_layout(layer.rebuild())
        return GeometryReport(events={"error": f"{type(exc).__name__}: {exc}"}, remeshed=snap is not None)

    def _contacts_now(self) -> np.ndarray:
        """Self-contacts of the current S_P found afresh (after a rebuild the solver tracks no pairs)."""
        th = self.cfg.contact_thickness
        return self._touching(self._contact_pairs(self.X, th, float(np.max(self.mesh.rest_length))))

    def _contact_pairs(self, X: np.ndarray, radius: float, cell: float, grow: np.ndarray | None = None) -> Contacts:
        """self_contact.contact_pairs with this sheet's mesh and options; grow: each
        vertex's reach for the edge pairs beyond 1.5 contact thicknesses (else radius)."""
        m, th = self.mesh, self.cfg.contact_thickness
        return contact_pairs(X, m.F, m.edges if self.cfg.edge_contact else None, radius, cell, m.P,
                             EDGE_PATTERN_MIN * th, None if grow is None else (3.0 * th, grow))

    def _self_contacts(self) -> np.ndarray:
        """Vertices of the tracked self-contact pairs now closer than the contact
        thickness (reported for the friction sound)."""
        return self._touching(self._solver.contacts)

    def _touching(self, c: Contacts) -> np.ndarray:
        """Vertices of the pairs in c now closer than the contact thickness."""
        if not len(c):
            return np.zeros(0, np.int64)
        d = pair_distances(self.X, c.quads, c.kinds, c.sides)
        return np.unique(c.quads[d < self.cfg.contact_thickness].ravel())
