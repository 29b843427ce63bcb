"""One frame of the sheet as a value of arrays: what the ROS layer, the sound
side, a viewer or a test reads, without reaching into the sheet.

    snap = snapshot(sheet, sheet.step())

Shapes: n vertices, T triangles. Indices are S_P vertex or triangle indices.
Every array is a copy or a fresh array: a later step does not change a snapshot.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from paper_ros.geometry.pattern2d import locate
from paper_ros.geometry.topology import build_topology
from paper_ros.sheet.report import StepReport
from paper_ros.sheet.tearing.torn_lips import LIP_REACH, LipLayout, LipMesh, lip_layout


@dataclass(frozen=True)
class TearTrack:
    """One tear: its coarse path and its fibre-detailed path, in the pattern (m)
    and placed on the surface (each point at its pattern point's place in S_P)."""
    id: int
    active: bool
    pattern: np.ndarray            # (k, 2)
    detail: np.ndarray             # (m, 2)
    points: np.ndarray             # (k, 3)
    detail_points: np.ndarray      # (m, 3)


@dataclass(frozen=True)
class SheetFrame:
    frame: int
    X: np.ndarray                  # (n, 3) positions (m, world)
    V: np.ndarray                  # (n, 3) velocities (m/s)
    P: np.ndarray                  # (n, 2) pattern positions (m)
    F: np.ndarray                  # (T, 3) triangles, ccw in the pattern
    region_ids: np.ndarray         # (T,) S_G region of each triangle
    region_kinds: np.ndarray       # (T,) uint8: 0 flat, 1 curved (PaperMesh.KIND_FLAT, KIND_CURVED)
    singular: np.ndarray           # (s,) singular vertices (cone apices)
    junctions: np.ndarray          # (j,) junction vertices of S_G
    rulings: np.ndarray            # (r, 2) rulings, then creases, as vertex pairs
    piece_ids: np.ndarray          # (T,) connected piece of each triangle (all 0 before a tear splits)
    boundary_loops: list           # [(b,) int64] S_P boundary loops
    tears: list                    # [TearTrack]
    table_contacts: np.ndarray     # (c,) vertices touching the table
    self_contacts: np.ndarray      # (c,) vertices touching the sheet itself
    grip_vertices: np.ndarray      # (g,) the vertex each gripping handle holds, in grip order
    anchored: np.ndarray           # (a,) sorted: every vertex a handle holds (grip vertex and controls)
    c_mean: float                  # Table 2.4's mean compression
    n_comp: float                  # Table 2.4's share of edges compressed over 1 %
    table_height: float            # m
    geometric: bool                # the geometric layer is on (regions, rulings, junctions are S_G's)
    tearing: bool                  # tearing is on (piece ids and tears are meaningful)
    report: StepReport = field(repr=False)
    lips: LipMesh | None = field(default=None, repr=False)   # S_P with torn lips on the detailed paths

    @property
    def tear_advances(self) -> list:
        """The tearing core's advances of this frame (tearing.Advance)."""
        return self.report.tear_advances

    def drawn(self) -> "DrawnMesh":
        """The mesh to draw and publish: S_P, with its torn lips on the detailed paths
        when there are any (torn_lips.py). Vertex indices < len(X) are S_P's."""
        if self.lips is None:
            return DrawnMesh(self.X, self.P, self.F, self.region_ids, self.region_kinds, self.piece_ids,
                             self.boundary_loops)
        L = self.lips
        loops = [np.asarray(lp, np.int64) for lp in build_topology(L.F, len(L.P)).boundary_loops]
        return DrawnMesh(L.X, L.P, L.F, self.region_ids[L.source], self.region_kinds[L.source],
                         self.piece_ids[L.source], loops)


@dataclass(frozen=True)
class DrawnMesh:
    """A frame's mesh as drawn (SheetFrame.drawn): per-triangle arrays follow its F."""
    X: np.ndarray
    P: np.ndarray
    F: np.ndarray
    region_ids: np.ndarray
    region_kinds: np.ndarray
    piece_ids: np.ndarray
    boundary_loops: list


def snapshot(sheet, report: StepReport) -> SheetFrame:
    """The sheet after ``report = sheet.step()`` as a SheetFrame."""
    mesh = sheet.mesh
    T = len(mesh.F)
    if sheet.layer is not None:
        rid, kind = sheet.layer.triangle_regions()
        sg = sheet.layer.sg
        singular = np.asarray(sg.singular(), np.int64)
        junctions = np.asarray(sg.junctions(), np.int64)
        rulings = np.array(sg.rulings() + sorted(sg.creases), np.int64).reshape(-1, 2)
    else:  # physics alone: one flat region (with the singular points S_G left, after a split)
        rid, kind = np.zeros(T, np.int64), np.zeros(T, np.uint8)
        singular = np.asarray(sheet.singular_vertices(), np.int64)
        junctions = np.zeros(0, np.int64)
        rulings = np.zeros((0, 2), np.int64)
    tearing = sheet.tearing is not None
    tracks = tear_tracks(sheet) if tearing else []
    grips = list(sheet.grips.values())
    held = [np.r_[g.vertex, g.controls] for g in grips]
    return SheetFrame(
        frame=int(report.frame), X=sheet.X.copy(), V=sheet.V.copy(), P=mesh.P, F=mesh.F,
        region_ids=np.asarray(rid, np.int64), region_kinds=np.asarray(kind, np.uint8),
        singular=singular, junctions=junctions, rulings=rulings,
        piece_ids=np.array(sheet.piece_ids(), np.int64) if tearing else np.zeros(T, np.int64),
        boundary_loops=[np.asarray(lp, np.int64) for lp in mesh.topo.boundary_loops],
        tears=tracks,
        table_contacts=np.asarray(report.table_contacts, np.int64),
        self_contacts=np.asarray(report.self_contacts, np.int64),
        grip_vertices=np.array([g.vertex for g in grips], np.int64),
        anchored=np.unique(np.concatenate(held)).astype(np.int64) if held else np.zeros(0, np.int64),
        c_mean=float(report.c_mean), n_comp=float(report.n_comp), table_height=float(sheet.cfg.table_height),
        geometric=sheet.layer is not None, tearing=tearing, report=report,
        lips=torn_lips(sheet, tracks))


def torn_lips(sheet, tracks: list) -> LipMesh | None:
    """S_P with the lips of the tears ``tracks`` on their detailed paths (None: no tear,
    or ``fiber_lip_tolerance`` 0). The pattern side is kept on the sheet
    (``drawn_lips``) until S_P or a tear changes; a frame only places it."""
    if not tracks or sheet.cfg.fiber_lip_tolerance <= 0:
        return None
    mesh = sheet.mesh
    key = hashlib.blake2b(digest_size=16)
    for a in [mesh.P, mesh.F] + [x for t in tracks for x in (t.pattern, t.detail)]:
        key.update(np.ascontiguousarray(a).tobytes())
        key.update(b"|")
    cached = getattr(sheet, "drawn_lips", None)
    if cached is None or cached[0] != key.digest():
        cached = (key.digest(), lips_layout_of(sheet, tracks))
        sheet.drawn_lips = cached
    return None if cached[1] is None else cached[1].mesh(sheet.X)


def lips_layout_of(sheet, tracks: list) -> LipLayout | None:
    """torn_lips' pattern side, made anew: lips lie on the coarse path within the cut's
    snap (torn_lips.LIP_REACH) or the notch's mitred half-width (2.5 × tear_gap)."""
    cfg = sheet.cfg
    return lip_layout(sheet.mesh.P, sheet.mesh.F, [(t.pattern, t.detail) for t in tracks], cfg.fiber_lip_tolerance,
                      max(LIP_REACH, 2.6 * cfg.tear_gap), getattr(sheet, "first_outline", getattr(sheet, "outline", None)))


def tear_tracks(sheet) -> list[TearTrack]:
    """Every tear's paths, coarse and detailed, placed on the surface. All points are
    located at once (locate scans the triangles per call); each point lands where
    placing its path alone puts it."""
    mesh = sheet.mesh
    tears = list(sheet.tearing.tears)
    paths = []
    for t in tears:
        paths += [np.asarray(t.pattern, float).reshape(-1, 2), np.asarray(t.detail, float).reshape(-1, 2)]
    if not paths:
        return []
    every = np.concatenate(paths)
    placed = np.zeros((0, 3))
    if len(every):
        tri, w = locate(every, mesh.P, mesh.F)
        placed = np.einsum("kj,kjd->kd", w, sheet.X[mesh.F[tri]])
    ends = np.cumsum([0] + [len(p) for p in paths])
    return [TearTrack(int(t.id), bool(t.active), paths[2 * k], paths[2 * k + 1],
                      placed[ends[2 * k]:ends[2 * k + 1]], placed[ends[2 * k + 1]:ends[2 * k + 2]])
            for k, t in enumerate(tears)]
