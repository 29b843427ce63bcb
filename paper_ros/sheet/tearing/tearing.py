"""General hybrid tearing (Sec. 3.3), on S_P.

Each frame, after the physics:

1. candidate points (Sec. 3.3.2): the tips of the tears, the inward corners
   of the pattern outline (singular by default), and the boundary points at
   the edge of each gripping finger's flat patch;
2. at each, the fracture energy E_f = C·T_fibers(u, v)·d_p (d_p = D at a tear
   tip, 1 elsewhere) against the energy release rate E_r of the two
   clustered forces (tear_forces.py); if E_r ≥ E_f the tip advances by
   V·E_r (at most ``tear_max_step``) along the bisector (Sec. 3.3.3);
3. the step becomes mesh edges and the mesh is cut along them
   (mesh_cut.py); the detailed path between the two tips is the fibre
   texture walk (fibers.py, Sec. 3.3.4).

A tear whose tip meets the boundary (the outline or another tear's lip)
ends there: the sheet may fall into pieces, which go on simulating.

With the geometric layer on (tearing coupled with crumpling), the junction
points of S_G are candidates too, a tear step is the straight segment
s_t → s_{t+1} of Sec. 3.3.3, and the outline itself changes: the tear is a
notch of width ``tear_gap`` (torn_outline.py), S_G is moved onto it
(tear_remesh.py: cases 1–3, the ε_a rule) and S_P rebuilt from S_G. S_G
holds one outline loop, so a step that would reach the boundary (splitting
the sheet) is cut by the physical layer (``_hand_over``, that tear alone);
the sheet then falls into parts, each with an S_G of its own over its piece
(pieces.py), which go on simulating, crumpling and tearing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from paper_ros.geometry.pattern2d import far_from, point_segment_distance
from paper_ros.sheet.geometric.tear_remesh import ON_LOOP, vertex_at
from paper_ros.sheet.physics.frame_step import solver_params
from paper_ros.sheet.tearing.fibers import FibreTexture, detail_path, extend_detail
from paper_ros.sheet.tearing.mesh_cut import MeshState, cut, insert_path, is_boundary_edge
from paper_ros.sheet.tearing.retear import retear_sheet
from paper_ros.sheet.tearing.tear_forces import TearTest, tear_tests
from paper_ros.sheet.tearing.torn_outline import cut_notch, extend_path, torn_outline

TIP, CORNER, FINGER, JUNCTION = "tip", "corner", "finger", "junction"
MIN_STEP = 2.5e-4     # m: shorter tear steps are not cut (they would leave sliver triangles)
IDLE_FRAMES = 30      # a tear whose tip has not moved for this many frames no longer counts toward max_tears
START_COS = 0.5       # a new tear leaves within 60° of its candidate's bisector


@dataclass
class Tear:
    id: int
    chain: list                      # S_P vertices of the coarse path, from its start
    pattern: list                    # coarse pattern points s_0 … s_t (with S_G: those the ε_a rule keeps)
    detail: list = field(default_factory=list)   # detailed pattern polyline, s_0 … s_t
    tip: int = -1                    # S_P vertex at the tip (-1 once the tear reached the boundary)
    active: bool = True
    outline_path: list = field(default_factory=list)   # geometric layer: s_0, turning points, tip (the notch)
    moved: int = 0                   # Tearing.frame of the tear's last advance

    @property
    def length(self) -> float:
        p = np.asarray(self.pattern)
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


@dataclass
class Advance:
    """One tip's progress in a frame (the tear sound's input, Sec. 4.4)."""
    tear: int
    tip: np.ndarray                  # (3,) world position of the new tip
    speed: float                     # m/s
    length: float                    # m torn this frame
    triangle: int = -1
    test: TearTest | None = None


class Tearing:
    def __init__(self, cfg, outline: np.ndarray, rng: np.random.Generator):
        self.cfg = cfg
        self.rng = rng
        lo, hi = outline.min(axis=0), outline.max(axis=0)
        self._tex_box = (lo, hi)
        self._texture: FibreTexture | None = None
        self.tears: list[Tear] = []
        self.id_source = None                # a torn-off part's tears draw ids from the whole sheet's counter
        self.mouths: list = []               # where earlier tears (before the sheet fell into parts) started
        self.damaged: list = []              # their tips, where this part's outline now has an inward corner
        self.frame = 0                       # steps taken (the tears' idle clock)
        self.tested: list[TearTest] = []     # last frame's tests (for the viewer and the tests)
        # Pattern points that may be inward corners: the outline's own reflex corners, and the
        # points where a tear's path turns by more than ε_a (Fig. 3.20); all S_P copies there qualify.
        self.corner_points = [p for k, p in enumerate(outline)
                              if _interior_angle(outline[k - 1], p, outline[(k + 1) % len(outline)])[0]
                              > np.pi + cfg.eps_a]

    @property
    def texture(self) -> FibreTexture:
        """T_fibers, made on first use from the sheet's generator (one seeded stream)."""
        if self._texture is None:
            c = self.cfg
            self._texture = FibreTexture(self._tex_box[0], self._tex_box[1], c.fiber_pixel, c.fiber_scale, self.rng)
        return self._texture

    @texture.setter
    def texture(self, texture: FibreTexture) -> None:
        """A piece of a torn sheet shares the whole sheet's texture (pieces.py)."""
        self._texture = texture

    def resistances(self, uv: np.ndarray) -> np.ndarray:
        """T_fibers at each of the points uv (k, 2), in [1 − fiber_contrast, 1]
        (contrast 1: the texture's full [0, 1])."""
        return 1.0 - self.cfg.fiber_contrast * (1.0 - self.texture.values(uv))

    # ------------------------------------------------------------- candidates
    def candidates(self, sheet) -> list[tuple[int, str, np.ndarray]]:
        """(vertex, kind, expected tear direction in the pattern) of every candidate point."""
        mesh = sheet.mesh
        P = mesh.P
        self._resolve_tips(sheet)
        tips = {t.tip: t for t in self.tears if t.active}
        out = []
        corner = np.zeros(len(P), bool)
        if self.corner_points:
            Q = np.array(self.corner_points, float)
            corner = np.any(np.linalg.norm(P[:, None, :] - Q[None], axis=2) < 1e-9, axis=1)
        held = set()
        for g in sheet.grips.values():
            held.add(int(g.vertex))
            held.update(int(v) for v in g.controls)
        junction = set()
        sg = sheet.layer.sg if sheet.layer is not None else None
        if sg is not None:
            junction = set(int(v) for v in sg.junctions())
        eps = self.cfg.eps_a
        for loop in mesh.topo.boundary_loops:
            n = len(loop)
            starts = self._starts(sg, P[loop]) if sg is not None else None
            loop = loop.tolist()
            for k in range(n):
                v, prev, nxt = loop[k], loop[k - 1], loop[(k + 1) % n]
                if v in tips:
                    out.append((v, TIP, _interior_angle(P[prev], P[v], P[nxt])[1]))
                    continue
                if starts is not None:
                    off, clear = starts[0][k], starts[1][k]
                    if off:                       # a lip: only an inward corner clear of the tips
                        if not clear:
                            continue
                        angle, bis = _interior_angle(P[prev], P[v], P[nxt])
                        if angle > np.pi + eps:   # the tear branches there
                            out.append((v, CORNER, bis))
                        continue
                    if not clear:                 # on the first outline, by a tear's mouth
                        continue
                if v in held:
                    # Held: the grip's reaction is among the forces on v, so the two clusters
                    # are not the sheet's pulls on either side of a crack (Eq. 3.3 assumes v
                    # free); the free points at the grip's edge are the candidates instead.
                    continue
                finger = prev in held or nxt in held
                if not (corner[v] or v in junction or finger):
                    continue                       # no candidate: skip its angle
                angle, bis = _interior_angle(P[prev], P[v], P[nxt])
                if corner[v] and angle > np.pi + eps:
                    out.append((v, CORNER, bis))
                elif v in junction:
                    out.append((v, JUNCTION, bis))
                elif finger:
                    out.append((v, FINGER, bis))
        return out

    def _resolve_tips(self, sheet) -> None:
        """With the geometric layer, S_P is rebuilt from S_G: find each tip's vertex by its pattern point."""
        if sheet.layer is None:
            return
        for t in self.tears:
            if t.active and t.outline_path:
                t.tip = vertex_at(sheet.mesh.P, t.outline_path[-1])

    def _starts(self, sg, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coupled mode: where may a new tear start, for each of the points pts (k, 2)?
        (off, clear): off the first outline (on a lip), and clear of what bars a start
        there. On the first outline a tear starts clear of the tears' starts and
        mouths (by 4 × tear_max_step); on a lip only at an inward corner (the path
        turned there by more than ε_a, Fig. 3.20 right: the caller tests the angle)
        clear of the active tips (by tear_max_step): the tear branches. With no first
        outline nothing starts (off, and never clear)."""
        k = len(pts)
        if sg.first_loop is None:
            return np.ones(k, bool), np.zeros(k, bool)
        off = sg.first_loop.distances(pts) > ON_LOOP
        tips = [t.outline_path[-1] for t in self.tears if t.active and t.outline_path]
        starts = [t.pattern[0] for t in self.tears] + self.mouths
        pts = np.ascontiguousarray(pts, float)
        clear = np.where(off, far_from(pts, np.array(tips, float).reshape(-1, 2), self.cfg.tear_max_step),
                         far_from(pts, np.array(starts, float).reshape(-1, 2), 4.0 * self.cfg.tear_max_step))
        return off, clear

    # ------------------------------------------------------------------ step
    def step(self, sheet, dt: float) -> list[Advance]:
        """Test every candidate on the current state; advance what tears. Edits sheet's S_P
        (and S_G with the geometric layer on)."""
        self.frame += 1
        if sheet.layer is not None:
            return self._step_coupled(sheet, dt)
        return self._step_mesh(sheet, dt)

    def _new_id(self) -> int:
        return len(self.tears) if self.id_source is None else next(self.id_source)

    def _propagating(self) -> int:
        """Tears at once (what ``max_tears`` bounds): active tears whose tip moved in the last
        IDLE_FRAMES frames. A tear the load has left stays a tear (its tip is still a candidate)
        but no longer keeps a new one from starting where the load now is."""
        return sum(1 for t in self.tears if t.active and self.frame - t.moved <= IDLE_FRAMES)

    def _tests(self, sheet) -> list[TearTest]:
        """The tear test at every candidate; those that tear into the sheet, most
        loaded (E_r / E_f) first."""
        c = self.cfg
        params = solver_params(sheet.cfg, sheet.material)
        mu, lam = params["mu"], params["lam"]
        cands = self.candidates(sheet)
        self.tested = []
        if not cands:
            return []
        P = sheet.mesh.P
        verts = np.array([v for v, _, _ in cands], np.int64)
        d_p = np.array([c.tear_damage if kind == TIP or self._damaged(P[v]) else 1.0 for v, kind, _ in cands])
        E_f = c.tear_c * self.resistances(P[verts]) * d_p
        go = []
        tips = np.array([kind == TIP for _, kind, _ in cands])
        for (v, kind, bis), test in zip(cands, tear_tests(sheet.mesh, sheet.X, verts, [b for _, _, b in cands],
                                                          mu, lam, E_f, c.tear_force_radius, tips,
                                                          c.tear_ref_length)):
            test.kind = kind
            self.tested.append(test)
            # Into the sheet; a new tear within 60° of the bisector (one that grazes the
            # boundary would cut a sliver off the edge, which the fibres do not allow).
            if test.tears and test.direction @ bis > (0.0 if kind == TIP else START_COS):
                go.append(test)
        go.sort(key=lambda t: -t.E_r / max(t.E_f, 1e-300))
        return go

    def _damaged(self, p: np.ndarray) -> bool:
        """Is p the tip of a tear that was under way when the sheet fell into parts
        (its damage D stays: the tear goes on from there as easily as before)?"""
        return any(np.linalg.norm(p - q) < 2.0 * self.cfg.tear_gap for q in self.damaged)

    def _admitted(self, go: list, used: set, pending_new, through: dict | None = None):
        """(test, vertex, tear or None, step length) of each test that may move this
        frame: one step per vertex (``used``), new tears within ``max_tears``
        (``pending_new()``: the steps already planned, when tears are added after), steps of at least MIN_STEP
        (shorter ones would leave slivers; the energy is released later)."""
        tips = {t.tip: t for t in self.tears if t.active}
        for test in go:
            v = test.vertex
            if v in used:
                continue
            tear = tips.get(v)
            active = self._propagating()                            # the mesh step adds tears as it goes
            if tear is None and active + pending_new() >= self.cfg.max_tears:
                continue
            step = (through or {}).get(v, min(self.cfg.tear_speed * test.E_r, self.cfg.tear_max_step))
            if step >= MIN_STEP:
                yield test, v, tear, step

    def _step_mesh(self, sheet, dt: float, through: dict | None = None) -> list[Advance]:
        """Physical layer alone: the step follows S_P's edges and S_P is cut along them.
        ``through``: vertex → step length that carries its tear to the boundary
        (the coupled mode's last step, see ``_hand_over``)."""
        c = self.cfg
        go = self._tests(sheet)
        if through is not None:                      # the hand-over: only the tear that splits the sheet
            go = [t for t in go if t.vertex in through]
        if not go:
            return []
        m = MeshState.of(sheet.mesh.P, sheet.mesh.F, sheet.X, sheet.V)
        advances, used = [], set()
        for test, v, tear, step in self._admitted(go, used, lambda: 0, through):
            start = m.P[v].copy()
            chain, reached = insert_path(m, v, start + step * test.direction, snap=self.cfg.tear_snap)
            if len(chain) < 2 or _runs_along_boundary(m.F, chain):
                continue                              # nothing to tear: the step follows the outline
            cut(m, chain)
            used.update(chain)
            if tear is None:
                tear = Tear(self._new_id(), [v], [start], [start])
                self.tears.append(tear)
            tear.chain += chain[1:]
            end = m.P[chain[-1]].copy()
            if len(tear.pattern) >= 2:               # s_t becomes a corner if the path turns there by > ε_a
                d0, d1 = start - tear.pattern[-2], end - start
                turn = abs(np.arctan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1))
                if turn > c.eps_a:
                    self.corner_points.append(start)
            tear.pattern.append(end)
            tear.moved = self.frame
            tear.detail = extend_detail(tear.detail, detail_path(self.texture, start, end, c.fiber_blend, c.fiber_band))
            tear.tip = -1 if reached else chain[-1]
            tear.active = not reached
            tear.outline_path = []
            length = float(np.linalg.norm(end - start))
            advances.append(Advance(tear.id, m.X[chain[-1]].copy(), length / dt, length, -1, test))
        if advances:
            sheet.apply_cut(m)
        return advances

    def _step_coupled(self, sheet, dt: float) -> list[Advance]:
        """Geometric layer on: straight steps s_t → s_{t+1}, the outline notched,
        S_G moved onto it (tear_remesh.retear), S_P rebuilt (module docstring)."""
        c = self.cfg
        go = self._tests(sheet)
        if not go:
            return []
        sg = sheet.layer.sg
        margin = 0.25 / c.rho_bound
        moves, used = [], set()
        for test, v, tear, step in self._admitted(go, used, lambda: len(moves)):
            start = np.asarray(tear.outline_path[-1] if tear else sheet.mesh.P[v], float)
            d = test.direction
            ahead = sg.loop.chord(start + 1e-7 * d, d)
            if ahead is None:
                continue
            left = float(np.linalg.norm(ahead[1] - start))
            if left <= step + margin:                 # this step splits the sheet: S_G has one loop
                return self._hand_over(sheet, dt, {v: left + margin})
            end = start + step * d
            obs = sg.interior_obstacles()
            if len(obs) and np.min(point_segment_distance(sg.uv[obs], start, end)) < margin:
                continue                              # a singular point or grip ahead: the tear waits
            used.add(v)
            moves.append((tear, v, start, end, test))
        if not moves:
            return []
        try:
            paths, slot, outline = self._notched(sheet, moves)
        except ValueError:
            # A new tear's mouth too near a corner of the outline (a torn-off part's outline
            # has close corners at its lips): that tear does not start; the others go on.
            moves = [m for m in moves if m[0] is not None] + \
                [m for m in moves if m[0] is None and self._cuts(sheet, m)][:1]
            if not moves:
                return []
            paths, slot, outline = self._notched(sheet, moves)
        ends3 = [sheet.x_at(end) for _, _, _, end, _ in moves]
        if not retear_sheet(sheet, outline, [(s0, s1) for _, _, s0, s1, _ in moves]):
            return []                                 # S_G refused the new outline: no tear this frame
        advances = []
        for (tear, v, start, end, test), x3 in zip(moves, ends3):
            if tear is None:
                tear = Tear(self._new_id(), [], [start], [start])
                self.tears.append(tear)
            tear.outline_path = paths[slot[v]]
            tear.pattern = list(tear.outline_path)   # the coarse path is the cut's (s_t the ε_a rule drops)
            tear.moved = self.frame
            tear.detail = extend_detail(tear.detail, detail_path(self.texture, start, end, c.fiber_blend, c.fiber_band))
            length = float(np.linalg.norm(end - start))
            advances.append(Advance(tear.id, x3, length / dt, length, -1, test))
        self._resolve_tips(sheet)
        return advances

    def _notched(self, sheet, moves: list):
        """The tears' paths with this frame's moves, each move's path index, and the
        outline they notch (torn_outline; ValueError where a notch cannot be cut)."""
        live = [t for t in self.tears if t.active and t.outline_path]
        paths = [list(t.outline_path) for t in live]
        slot = {}
        for tear, v, start, end, test in moves:
            if tear is None:
                slot[v] = len(paths)
                paths.append([start, end])
            else:
                slot[v] = live.index(tear)
                paths[slot[v]] = extend_path(paths[slot[v]], end, self.cfg.eps_a)
        return paths, slot, torn_outline(sheet.first_outline, paths, self.cfg.tear_gap)

    def _cuts(self, sheet, move) -> bool:
        """Can the outline take this new tear's notch alone?"""
        try:
            cut_notch(np.asarray(sheet.outline, float), np.array([move[2], move[3]]), self.cfg.tear_gap)
            return True
        except ValueError:
            return False

    def _hand_over(self, sheet, dt: float, through: dict) -> list[Advance]:
        """Go on with the physical layer alone (see the module docstring); the
        tear that reaches the boundary goes through this frame (a ligament
        thinner than a quarter of the boundary spacing is not left standing)."""
        self._resolve_tips(sheet)
        poly = sheet.outline
        tip_points = [t.outline_path[-1] for t in self.tears if t.active and t.outline_path]
        for k, p in enumerate(poly):        # the lips' inward corners stay candidates
            angle, _ = _interior_angle(poly[k - 1], p, poly[(k + 1) % len(poly)])
            if angle > np.pi + self.cfg.eps_a and not any(np.linalg.norm(p - q) < 1e-9 for q in tip_points):
                self.corner_points.append(p.copy())
        chains = [list(t.chain) for t in self.tears]
        for t in self.tears:
            t.chain = [t.tip] if t.active else []
        layer, corners = sheet.layer, len(self.corner_points)
        sheet.drop_geometry()
        advances = self._step_mesh(sheet, dt, through)
        if not advances:                              # nothing cut after all: S_G goes on as it was
            sheet.layer = layer
            del self.corner_points[corners:]
            for t, ch in zip(self.tears, chains):
                t.chain = ch
        return advances


def _runs_along_boundary(F: np.ndarray, chain: list) -> bool:
    """True when a step of the chain is already an edge of the boundary (cutting it changes nothing)."""
    return any(is_boundary_edge(F, a, b) for a, b in zip(chain[:-1], chain[1:]))


def _interior_angle(p_prev, p, p_next) -> tuple[float, np.ndarray]:
    """Angle of the material at boundary vertex p (loops are ccw around the
    material) and its bisector, pointing into the material."""
    px, py = float(p[0]), float(p[1])
    a = math.atan2(float(p_next[1]) - py, float(p_next[0]) - px)     # direction to the next vertex
    b = math.atan2(float(p_prev[1]) - py, float(p_prev[0]) - px)     # direction to the previous one
    angle = (b - a) % (2 * math.pi)
    if angle < 1e-9:
        angle = 2 * math.pi                      # a slit's tip: the lips leave together
    mid = a + 0.5 * angle
    return angle, np.array([math.cos(mid), math.sin(mid)])

