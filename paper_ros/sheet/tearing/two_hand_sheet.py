"""The two-hand tearing mode (Sec. 3.2) behind the Sheet interface the nodes use.

Four handles drive it: ``left_index``, ``left_thumb``, ``right_index``,
``right_thumb`` (their pattern points are where the fingers hold the sheet,
their positions are read in the table plane). Everything else — the mesh
message, the markers, the sound events, the recorder — sees a sheet whose
S_P is cut along the tear and placed by the procedural model each frame.
"""
from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np

from paper_ros.material import material
from paper_ros.sheet.handles import HandleError, HandleState
from paper_ros.sheet.physics.mesh import build_mesh
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.report import StepReport, length_measures
from paper_ros.sheet.tearing.mesh_cut import pieces
from paper_ros.sheet.tearing.tearing import Advance
from paper_ros.sheet.tearing.two_hand import Hand, TwoHandTear

FINGERS = ("left_index", "left_thumb", "right_index", "right_thumb")


class TwoHandSheet:
    def __init__(self, outline: np.ndarray, cfg):

        self.cfg = cfg
        self.outline = np.asarray(outline, float)
        self.material = material(cfg.paper)
        self.P0, self.F0 = build_mesh(self.outline, cfg.rho_bound, cfg.rho_int)
        self.mesh = PhysicalMesh.build(self.P0, self.F0, self.material.grammage, self.material.bending_stiffness)
        self.X = np.c_[self.P0, np.zeros(len(self.P0))]
        self.V = np.zeros_like(self.X)
        self.handles: dict[str, HandleState] = {}
        self.grips: dict = {}
        self.layer = None
        self.frame = 0
        self.rng = np.random.default_rng(cfg.seed)
        self.model: TwoHandTear | None = None
        self.tearing = SimpleNamespace(tears=[])

    def set_handles(self, handles: list[HandleState]) -> None:
        for h in handles:
            if h.id not in FINGERS:
                raise HandleError(f"two-hand mode: unknown handle {h.id!r}; expected {', '.join(FINGERS)}")
            if not (np.all(np.isfinite(h.position)) and np.all(np.isfinite(h.pattern_point))):
                raise HandleError(f"handle {h.id!r}: non-finite pose or pattern point")
        for h in handles:
            self.handles[h.id] = h.copy()

    def _poses(self):
        if not all(f in self.handles for f in FINGERS):
            return None
        return tuple((self.handles[f"{s}_index"].position[:2], self.handles[f"{s}_thumb"].position[:2])
                     for s in ("left", "right"))

    def step(self, dt: float | None = None):
        dt = self.cfg.frame_dt if dt is None else dt
        t0 = time.perf_counter()
        poses = self._poses()
        advances = []
        reason = "" if poses else "two-hand mode waits for the four finger handles"
        if poses is not None:
            if self.model is None:
                hands = tuple(Hand(self.handles[f"{s}_index"].pattern_point.copy(),
                                   self.handles[f"{s}_thumb"].pattern_point.copy()) for s in ("left", "right"))
                self.model = TwoHandTear(self.P0, self.F0, hands, self.rng, C=self.cfg.two_hand_c,
                                         pixel=self.cfg.fiber_pixel)
            n_before = len(self.model.P)
            torn = self.model.step(poses)
            if len(self.model.P) != n_before or self.mesh.F.shape != self.model.F.shape:
                self.mesh = PhysicalMesh.build(self.model.P, self.model.F, self.material.grammage,
                                               self.material.bending_stiffness)
            X = self.model.X
            self.V = (X - self.X[:len(X)] if len(self.X) >= len(X) else np.zeros_like(X)) / dt
            self.V[len(self.X):] = 0.0
            self.X = X
            if torn > 0:
                advances.append(Advance(0, X[self.model.tip_vertex].copy(), torn / dt, torn))
            m = self.model
            self.tearing.tears = [SimpleNamespace(id=0, pattern=list(m.path), detail=list(m.detail),
                                                  active=True, length=float(np.linalg.norm(
                                                      np.diff(np.array(m.path), axis=0), axis=1).sum())
                                                  if len(m.path) > 1 else 0.0)]
        c_mean, n_comp, strain_mean = length_measures(self.mesh.edge_strain(self.X))
        report = StepReport(self.frame, True, 1, 0, 0.0, c_mean, n_comp, np.nonzero(np.abs(self.X[:, 2]) < 1e-9)[0],
                            np.zeros(0, np.int64), {"two_hand_ms": (time.perf_counter() - t0) * 1e3}, reason,
                            strain_mean=strain_mean)
        report.tear_advances = advances
        self.frame += 1
        return report

    def piece_ids(self) -> np.ndarray:
        return pieces(self.mesh.F, len(self.X))

    def add_crease(self, *a) -> None:
        raise ValueError("two-hand mode: pre-set creases need the geometric layer")

    def singular_vertices(self) -> np.ndarray:
        """No crumpling in the procedural mode: no singular points."""
        return np.zeros(0, np.int64)
