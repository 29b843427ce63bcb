"""Where a finger holds a triangle mesh (Sec. 2.3.1): the vertex nearest the
gripped pattern point and the tangent-plane control vertices around it —
two boundary neighbours at a corner, those plus one inner neighbour on the
border, four ring neighbours (nearest the ±u, ±v directions) inside — kept
within ``grip_radius`` of the vertex (0: a pinch, no controls). The same rule grips S_P and, in
bench/peers.py, the other simulators' meshes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from paper_ros.geometry.topology import Topology


@dataclass
class Grip:
    """Where a gripping handle holds the mesh: its vertex and the tangent-plane
    control vertices, with the pattern offsets of both from the point the
    handle grips: zero for the vertex when it was inserted there."""

    vertex: int
    controls: np.ndarray   # (k,) vertex indices
    offsets: np.ndarray    # (k, 2) pattern offsets of the controls from the gripped point
    vertex_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))  # of the vertex itself

    def vertices(self) -> np.ndarray:
        """The held vertices, the grip vertex first."""
        return np.concatenate([[self.vertex], self.controls]).astype(np.int64)

    def pattern_offsets(self) -> np.ndarray:
        """(1 + k, 2) pattern offsets of vertices() from the gripped point."""
        return np.vstack([self.vertex_offset[None], self.offsets])


def grip_at(P: np.ndarray, topo: Topology, uv: np.ndarray, grip_radius: float) -> Grip:
    """The grip of a finger at pattern point ``uv`` on the mesh (P, topo)."""
    v = int(np.argmin(np.linalg.norm(P - uv, axis=1)))
    nb = topo.neighbours[v]
    if topo.is_boundary[v]:
        bnb = [u for u in nb if topo.is_boundary[u] and _boundary_edge(topo, v, u)]
        controls = list(bnb)
        if not _is_corner(P, v, bnb):
            inner = [u for u in nb if not topo.is_boundary[u]]
            if inner:
                controls.append(min(inner, key=lambda u: np.linalg.norm(P[u] - P[v])))
    else:
        d = P[nb] - P[v]
        ang = np.arctan2(d[:, 1], d[:, 0])
        controls = []
        for target in (0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi):
            diff = np.abs(np.angle(np.exp(1j * (ang - target))))
            for i in np.argsort(diff):
                if nb[i] not in controls:
                    controls.append(int(nb[i]))
                    break
    # The finger's plane is local: a neighbour far away (a long ruling on a
    # coarse curved region) is not under the finger.
    controls = np.array([u for u in controls if np.linalg.norm(P[u] - P[v]) <= grip_radius], np.int64)
    # The gripped point: the vertex itself when it was inserted there (S_G grips), else the
    # pattern point, which the vertex and its controls keep their offsets from.
    at = P[v] if np.linalg.norm(P[v] - uv) <= 1e-6 else np.asarray(uv, float)
    return Grip(v, controls, P[controls] - at, P[v] - at)


def _boundary_edge(topo: Topology, a: int, b: int) -> bool:
    e = topo.boundary_edges
    return bool(np.any((e[:, 0] == a) & (e[:, 1] == b)) or np.any((e[:, 0] == b) & (e[:, 1] == a)))


def _is_corner(P: np.ndarray, v: int, bnb: list) -> bool:
    if len(bnb) != 2:
        return True
    d1, d2 = P[bnb[0]] - P[v], P[bnb[1]] - P[v]
    cos = d1 @ d2 / (np.linalg.norm(d1) * np.linalg.norm(d2))
    return cos > -0.99  # not a straight continuation of the border


@numba.njit(cache=True)
def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(k, 3, 3) rotations of (k, 4) quaternions (x, y, z, w), normalised.
    (numba: the numpy version's dozen small array calls took ~0.1 ms a frame.)"""
    R = np.empty((q.shape[0], 3, 3))
    for h in range(q.shape[0]):
        n = np.sqrt(q[h, 0] * q[h, 0] + q[h, 1] * q[h, 1] + q[h, 2] * q[h, 2] + q[h, 3] * q[h, 3])
        x, y, z, w = q[h, 0] / n, q[h, 1] / n, q[h, 2] / n, q[h, 3] / n
        R[h, 0, 0], R[h, 0, 1], R[h, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        R[h, 1, 0], R[h, 1, 1], R[h, 1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        R[h, 2, 0], R[h, 2, 1], R[h, 2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    return R


def grip_layout(grips: list[Grip]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, pattern offsets, owning grip index) of everything the grips
    hold; a vertex claimed by two grips stays with the first."""
    verts = np.concatenate([g.vertices() for g in grips])
    offs = np.concatenate([g.pattern_offsets() for g in grips])
    owner = np.repeat(np.arange(len(grips)), [len(g.controls) + 1 for g in grips])
    keep = np.sort(np.unique(verts, return_index=True)[1])
    return verts[keep], offs[keep], owner[keep]


def held_offsets(offs: np.ndarray, owner: np.ndarray, quats: np.ndarray) -> np.ndarray:
    """3D offsets of held vertices from their finger: each finger's tangent
    plane carries its vertices at their pattern offsets, rotated by its orientation."""
    return _rotate_offsets(rotation_matrices(np.ascontiguousarray(quats, float)), np.asarray(owner, np.int64),
                           np.ascontiguousarray(offs, float))


@numba.njit(cache=True)
def _rotate_offsets(R, owner, offs):
    """R[owner[k]] · (offs[k], 0) for every held vertex k."""
    out = np.empty((offs.shape[0], 3))
    for k in range(offs.shape[0]):
        h = owner[k]
        for i in range(3):
            out[k, i] = R[h, i, 0] * offs[k, 0] + R[h, i, 1] * offs[k, 1]
    return out


def grip_targets(grips: list[Grip], positions: np.ndarray, quats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Held vertices and their 3D targets for fingers at ``positions`` with
    orientations ``quats``. Returns (vertices, targets)."""
    if not grips:
        return np.zeros(0, np.int64), np.zeros((0, 3))
    verts, offs, owner = grip_layout(grips)
    return verts, np.asarray(positions, float)[owner] + held_offsets(offs, owner, quats)
