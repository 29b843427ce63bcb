"""The tear criterion at one candidate point (Sec. 3.3.3, Eq. 3.3–3.4).

The in-plane (stretching) forces that the triangles around s exert on it are
split into two opposite clusters by the iterative bisector split: start with
b⁰ = t (the expected tear direction), cut the forces by the plane through n
(the surface normal at s) and b^i, sum each side, let b^{i+1} bisect the two
sums; stop when b settles, at most 10 iterations. The two sums, mapped to the
pattern, act like Roman's two pulling points: the energy release rate is
E_r = (|F_left| + |F_right|)·cos(θ/2), θ the angle between them, and the tear
advances along the bisector of the directions *away* from them.

A sheet of paper is inextensible but buckles under the least compression, so
it carries tension only (tension-field theory): each triangle's force on s
is made from the positive part of its stress (the second Piola–Kirchhoff
stress S of the StVK membrane with its negative principal values cut to
zero), f = −A·F·S⁺·∇N_s. A compressed sheet therefore never tears.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np



@dataclass
class TearTest:
    vertex: int
    E_r: float                 # energy release rate (N)
    E_f: float                 # fracture energy (N)
    direction: np.ndarray      # (2,) unit, pattern: where the tear would go
    F_left: np.ndarray         # (2,) pattern forces of the two clusters
    F_right: np.ndarray
    iterations: int

    @property
    def tears(self) -> bool:
        return self.E_r >= self.E_f and self.E_r > 0.0


def vertex_forces(mesh, X: np.ndarray, v: int, mu: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Tensile stretching forces (k, 3) on vertex v from each adjacent triangle,
    and those triangles' 3D → pattern maps (k, 2, 3)."""
    tris = np.nonzero((mesh.F == v).any(axis=1))[0]
    forces, maps = [], []
    for t in tris:
        ids = mesh.F[t]
        x3 = X[ids]
        G = mesh.G[t]
        Fd = x3.T @ G                                                     # (3, 2) deformation gradient
        E = 0.5 * (Fd.T @ Fd - np.eye(2))                                 # Green strain
        S = 2 * mu * E + lam * np.trace(E) * np.eye(2)                    # StVK stress
        w, Q = np.linalg.eigh(S)
        S_plus = (Q * np.maximum(w, 0.0)) @ Q.T                           # tension only
        if not np.any(w > 0):
            continue
        f = -mesh.area[t] * Fd @ S_plus @ G[int(np.nonzero(ids == v)[0][0])]
        Ds = np.stack([x3[1] - x3[0], x3[2] - x3[0]], axis=1)             # (3, 2)
        Dm = np.stack([mesh.P[ids[1]] - mesh.P[ids[0]], mesh.P[ids[2]] - mesh.P[ids[0]]], axis=1)  # (2, 2)
        forces.append(f)
        maps.append(Dm @ np.linalg.pinv(Ds))                               # tangent plane → pattern
    return np.array(forces).reshape(-1, 3), np.array(maps).reshape(-1, 2, 3)


def cluster(forces: np.ndarray, b0: np.ndarray, n: np.ndarray, iterations: int = 10):
    """Iterative bisector split of ``forces`` (k, 3) around the surface normal n.
    Returns (left mask, right mask, b, iterations used)."""
    b = b0 / max(np.linalg.norm(b0), 1e-300)
    left = np.zeros(len(forces), bool)
    it = 0
    for it in range(1, iterations + 1):
        d = np.cross(b, n)
        side = forces @ d
        new_left = side > 0
        Fl, Fr = forces[new_left].sum(axis=0), forces[~new_left].sum(axis=0)
        nl, nr = np.linalg.norm(Fl), np.linalg.norm(Fr)
        if nl == 0 or nr == 0:
            left = new_left
            break
        nb = Fl / nl + Fr / nr
        if np.linalg.norm(nb) < 1e-12:            # exactly opposite: keep the plane
            left = new_left
            break
        nb /= np.linalg.norm(nb)
        done = np.array_equal(new_left, left) and np.allclose(nb, b, atol=1e-9)
        left, b = new_left, nb
        if done:
            break
    return left, ~left, b, it


def tear_test(mesh, X: np.ndarray, v: int, t_pattern: np.ndarray, normal: np.ndarray, to_world: np.ndarray,
              mu: float, lam: float, E_f: float) -> TearTest:
    """The criterion at vertex v. t_pattern: the expected tear direction in
    the pattern (the first split plane); to_world (3, 2): pattern → 3D map at v."""
    forces, maps = vertex_forces(mesh, X, v, mu, lam)
    zero = np.zeros(2)
    if len(forces) < 2:
        return TearTest(v, 0.0, E_f, t_pattern, zero, zero, 0)
    b0 = to_world @ t_pattern
    left, right, _, it = cluster(forces, b0, normal)
    pf = np.einsum("kij,kj->ki", maps, forces)                  # each force in the pattern
    Fl, Fr = pf[left].sum(axis=0), pf[right].sum(axis=0)
    nl, nr = np.linalg.norm(Fl), np.linalg.norm(Fr)
    if nl == 0 or nr == 0:
        return TearTest(v, 0.0, E_f, t_pattern, Fl, Fr, it)
    cos = np.clip(Fl @ Fr / (nl * nr), -1.0, 1.0)
    theta = np.arccos(cos)                                      # the angle between the two pulls
    E_r = (nl + nr) * np.cos(0.5 * theta)
    away = -(Fl / nl + Fr / nr)
    na = np.linalg.norm(away)
    direction = away / na if na > 1e-12 else t_pattern
    return TearTest(v, float(E_r), float(E_f), direction, Fl, Fr, it)
