"""Resonators: the surface pieces an event sets vibrating (Sec. 4.3.2–4.3.3).

Regions of S_G are the candidate resonators: flat regions are constrained
(no free border), curved regions unconstrained. Vibrations do not cross a
ridge — an edge whose dihedral angle exceeds a_max (0.5 rad) — nor a border
at an anchored (held) or contact vertex. From the event's regions, the
neighbouring regions are collected across passable borders; a curved region
with an inner ridge contributes only its part on the near side of the ridge
and is not propagated through.

Each resonator carries l_r (mean ruling length), l_c (total free curved
border: outline edges of a curved part that are not rulings, not held,
not touching), its
centre, normal and size a (radius of the disk of equal area, Eq. 4.1).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from paper_ros.geometry.components import components
from paper_ros.geometry.topology import edge_triangles
from paper_ros.sound.events import triangle_normals
from paper_ros.sound.surface import CURVED, SoundSurface


@dataclass
class Resonator:
    region_id: int
    l_r: float                 # m
    l_c: float                 # m
    center: np.ndarray         # (3,)
    normal: np.ndarray         # (3,) unit
    size: float                # m, a
    triangles: np.ndarray      # S_P triangles of the resonator

    def __post_init__(self) -> None:
        # The engine reads a frame's resonators as rows of one array, joined from these bytes
        # (72: centre, normal, size, l_r, l_c as float64). A resonator is a value, built once
        # per frame, so its row is made here; not a dataclass field.
        row = np.empty(9)
        row[:3] = self.center
        row[3:6] = self.normal
        row[6:] = (self.size, self.l_r, self.l_c)
        self.packed = row.tobytes()

    @property
    def constrained(self) -> bool:
        return self.l_c <= 0.0


class RegionGraph:
    """Regions split at their inner ridges into parts, and the passable
    borders between parts of different regions, for one frame's surface."""

    def __init__(self, s: SoundSurface, a_max: float = 0.5):
        self.s = s
        X, F = s.X, s.F
        T = len(F)
        self.normals, self.areas = triangle_normals(X, F)
        edges, t0, t1 = edge_triangles(F, len(X))      # undirected edges with their one or two triangles
        self.edges, self.t0, self.t1 = edges, t0, t1
        interior = t1 >= 0
        cosang = np.einsum("ij,ij->i", self.normals[t0], self.normals[np.maximum(t1, 0)])
        self.dihedral = np.where(interior, np.arccos(np.clip(cosang, -1.0, 1.0)), 0.0)
        blocked_v = np.zeros(len(X), bool)
        blocked_v[s.anchored] = True
        blocked_v[s.table_contacts] = True
        blocked_v[s.self_contacts] = True
        self.held = blocked_v[edges].any(axis=1)
        ruling = self._is_ruling(edges, s.rulings)
        self.is_ruling = ruling
        rid = s.region_ids
        same = interior & (rid[t0] == rid[np.maximum(t1, 0)])
        # Inner ridges split a curved region; parts are the components across the other inner edges.
        ridge_inside = same & ruling & (self.dihedral > a_max)
        join = same & ~ridge_inside
        self.part = components(T, t0[join], t1[join])
        self.region_of_part = np.zeros(self.part.max() + 1 if T else 0, np.int64)
        self.region_of_part[self.part] = rid
        parts_per_region = np.bincount(self.region_of_part) if T else np.zeros(0, np.int64)
        self.split_region = parts_per_region[self.region_of_part] > 1
        # Passable borders between parts of different regions (Sec. 4.3.2).
        cross = interior & (rid[t0] != rid[np.maximum(t1, 0)]) & (self.dihedral < a_max) & ~self.held
        self.length = np.linalg.norm(X[edges[:, 0]] - X[edges[:, 1]], axis=1)
        self._cache: dict[int, Resonator] = {}
        self._measures = None
        self.neighbours: dict[int, set] = {}
        for a, b in zip(self.part[t0[cross]], self.part[t1[cross]]):
            self.neighbours.setdefault(int(a), set()).add(int(b))
            self.neighbours.setdefault(int(b), set()).add(int(a))

    @staticmethod
    def _is_ruling(edges: np.ndarray, rulings: np.ndarray) -> np.ndarray:
        if not len(rulings):
            return np.zeros(len(edges), bool)
        r = np.sort(rulings, axis=1)
        n = int(max(edges.max(), r.max())) + 1
        return np.isin(edges[:, 0] * n + edges[:, 1], r[:, 0] * n + r[:, 1])

    def collect(self, seed_triangles: np.ndarray) -> list[int]:
        """Parts vibrating for an event at these triangles, in the order found."""
        seeds = [int(p) for p in dict.fromkeys(self.part[np.asarray(seed_triangles, np.int64)].tolist())]
        found, queue = list(seeds), deque(seeds)
        seen = set(seeds)
        while queue:
            p0 = queue.popleft()
            for p in sorted(self.neighbours.get(p0, ())):
                if p in seen:
                    continue
                seen.add(p)
                found.append(p)
                if not self.split_region[p]:      # whole region: vibrations go on through it
                    queue.append(p)
        return found

    def resonator(self, part: int) -> Resonator:
        if part not in self._cache:
            if self._measures is None:
                self._measures = self._measure_all()
            area, center, normal, l_r, l_c = (m[part] for m in self._measures)
            self._cache[part] = Resonator(int(self.region_of_part[part]), float(l_r), float(l_c), center, normal,
                                          float(np.sqrt(area / np.pi)), np.nonzero(self.part == part)[0])
        return self._cache[part]

    def _measure_all(self):
        """Area, centre, normal, l_r and l_c of every part at once (bincounts over triangles and edges)."""
        s, k = self.s, len(self.region_of_part)
        A = self.areas
        area = np.bincount(self.part, A, k)
        cen3 = s.X[s.F].mean(axis=1)
        center = np.stack([np.bincount(self.part, A * cen3[:, d], k) for d in range(3)], 1) / \
            np.maximum(area, 1e-300)[:, None]
        nrm = np.stack([np.bincount(self.part, A * self.normals[:, d], k) for d in range(3)], 1)
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1), 1e-300)[:, None]
        # Rulings on a part or on its border count for it (a ruling between two parts counts for both).
        p0 = self.part[self.t0]
        p1 = np.where(self.t1 >= 0, self.part[np.maximum(self.t1, 0)], -1)
        r = self.is_ruling
        both = r & (p1 >= 0) & (p1 != p0)
        idx = np.r_[p0[r], p1[both]]
        w = np.r_[self.length[r], self.length[both]]
        cnt = np.bincount(idx, minlength=k)
        l_r = np.bincount(idx, w, k) / np.maximum(cnt, 1)
        # Free curved border: outline edges of curved parts, neither held nor touching; a
        # ruling on the outline is a straight border, not a free curved one.
        free = (self.t1 < 0) & ~self.held & ~self.is_ruling & (s.region_kinds[self.t0] == CURVED)
        l_c = np.bincount(p0[free], self.length[free], k)
        return area, center, nrm, l_r, l_c

    def resonators_for(self, seed_triangles: np.ndarray) -> list[Resonator]:
        if not len(seed_triangles):
            return []
        return [self.resonator(p) for p in self.collect(seed_triangles)]
