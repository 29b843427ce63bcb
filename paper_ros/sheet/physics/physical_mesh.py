"""S_P with everything the solver needs precomputed from the pattern.

Arrays (V vertices, T triangles, H hinges): P (V, 2) pattern positions (m);
F (T, 3); G (T, 3, 2) shape-function gradients; area (T,) rest areas (m²);
hinges (H, 4); kh (H,) bending stiffness per hinge (N·m); rest_angle (H,)
θ̄ (rad); damage (H,) d; mass (V,) lumped masses (kg); edges (E, 2) and
rest_length (E,) for the isometry measures.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.geometry.topology import Topology, build_topology
from paper_ros.sheet.physics.bending import hinge_stiffnesses, wing_floors
from paper_ros.sheet.physics.stretching import rest_data_all

DEGENERATE_AREA = 1e-9   # a triangle under this share of the largest one's area is refused


@dataclass
class PhysicalMesh:
    P: np.ndarray
    F: np.ndarray
    topo: Topology
    G: np.ndarray
    area: np.ndarray
    hinges: np.ndarray
    kh: np.ndarray
    rest_angle: np.ndarray
    damage: np.ndarray
    mass: np.ndarray
    edges: np.ndarray
    rest_length: np.ndarray
    bending_stiffness: float

    @classmethod
    def build(cls, P: np.ndarray, F: np.ndarray, grammage: float, bending_stiffness: float) -> "PhysicalMesh":
        P = np.ascontiguousarray(P, float)
        F = np.ascontiguousarray(F, np.int64)
        topo = build_topology(F, len(P))
        G, area = rest_data_all(P, F)
        # Three nearly collinear pattern points (a tear's lip remeshed: areas of 1e-20 m²
        # were seen) would make a stretching stiffness ∝ 1/area of 1e51 and no factor.
        if np.any(area <= DEGENERATE_AREA * max(float(np.max(area, initial=0.0)), 1e-300)):
            raise ValueError("degenerate triangle in the pattern mesh")
        mass = np.zeros(len(P))
        np.add.at(mass, F.ravel(), np.repeat(area * grammage / 3.0, 3))
        hinges = np.ascontiguousarray(topo.hinges)
        mesh = cls(P, F, topo, G, area, hinges, np.zeros(len(hinges)), np.zeros(len(hinges)),
                   np.zeros(len(hinges)), mass, topo.edges,
                   np.linalg.norm(P[topo.edges[:, 1]] - P[topo.edges[:, 0]], axis=1), bending_stiffness)
        mesh.set_plasticity(np.zeros(len(hinges)), np.zeros(len(hinges)))
        return mesh

    def set_plasticity(self, rest_angle: np.ndarray, damage: np.ndarray) -> None:
        """Per-hinge θ̄ and damage d; stiffness becomes k_b/(1+d) (Sec. 2.3.3)."""
        self.rest_angle = np.ascontiguousarray(rest_angle, float)
        self.damage = np.ascontiguousarray(damage, float)
        if getattr(self, "_kh0", None) is None:        # the undamaged stiffness: the pattern's only
            P, h = np.ascontiguousarray(self.P, float), np.ascontiguousarray(self.hinges, np.int64)
            self._kh0 = hinge_stiffnesses(P, h, float(self.bending_stiffness))
        self.kh = self._kh0 / (1.0 + self.damage)

    @property
    def wing(self) -> np.ndarray:
        """(H, 2) least |n|² of each hinge's wings in the bending gradient (bending.wing_floors), made once."""
        w = getattr(self, "_wing", None)
        if w is None:
            P, h = np.ascontiguousarray(self.P, float), np.ascontiguousarray(self.hinges, np.int64)
            w = self._wing = wing_floors(P, h)
        return w

    def vertex_triangles(self, v: int) -> np.ndarray:
        """The triangles holding vertex v, ascending (as np.nonzero((F == v).any(axis=1))[0])."""
        tris, starts = self.incidence()
        return tris[starts[v]:starts[v + 1]]

    def incidence(self) -> tuple[np.ndarray, np.ndarray]:
        """(tris, starts): vertex v's triangles, ascending, are tris[starts[v]:starts[v + 1]].
        Made once per mesh (the tear tests ask for every candidate's)."""
        inc = getattr(self, "_incidence", None)
        if inc is None:
            flat = self.F.ravel()
            order = np.argsort(flat, kind="stable")
            starts = np.searchsorted(flat[order], np.arange(len(self.P) + 1))
            inc = self._incidence = (np.ascontiguousarray(order // 3, np.int64), np.ascontiguousarray(starts, np.int64))
        return inc

    def edge_strain(self, X: np.ndarray) -> np.ndarray:
        """(l − l̄)/l̄ per edge: negative under compression."""
        e = self.edges
        return np.linalg.norm(X[e[:, 1]] - X[e[:, 0]], axis=1) / self.rest_length - 1.0
