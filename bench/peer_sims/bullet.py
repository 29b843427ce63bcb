"""PyBullet's deformable world: the sheet as a mass-spring cloth (edge springs
plus bending springs) on a ground plane; each finger a kinematic body, moved
before each substep, with its held nodes anchored to it."""
from __future__ import annotations

import os
import tempfile

import numpy as np

from .common import Simulator


class Bullet(Simulator):
    name = "pybullet"

    def __init__(self, scenario, stream, paper, P, F, fps, substeps: int = 10, iterations: int = 100,
                 stiffness_scale: float = 1.0, damping: float = 0.0):
        import pybullet as p
        self.p, self.stream, self.P, self.F, self.substeps = p, stream, P, F, substeps
        self.setting = f"mass-spring, {substeps} substeps, {iterations} solver iterations"
        if stiffness_scale != 1.0:
            self.setting += f", springs ×{stiffness_scale:g}"
        self.cid = c = p.connect(p.DIRECT)
        p.resetSimulation(p.RESET_USE_DEFORMABLE_WORLD, physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=iterations, physicsClientId=c)
        p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c), physicsClientId=c)
        X = stream.initial_positions(P)
        fd, path = tempfile.mkstemp(suffix=".obj")
        with os.fdopen(fd, "w") as f:
            f.writelines(f"v {x:.9f} {y:.9f} {z:.9f}\n" for x, y, z in X)
            f.writelines(f"f {a + 1} {b + 1} {d + 1}\n" for a, b, d in F)
        ks = paper.youngs * paper.thickness * stiffness_scale
        try:
            self.body = p.loadSoftBody(path, basePosition=[0, 0, 0], scale=1.0,
                                       mass=float(paper.grammage * _area(P, F)),
                                       useNeoHookean=0, useMassSpring=1, useBendingSprings=1,
                                       springElasticStiffness=ks, springDampingStiffness=damping,
                                       springBendingStiffness=paper.bending / np.mean(_edge_lengths(P, F)) ** 2,
                                       useSelfCollision=0, frictionCoeff=0.5, useFaceContact=1,
                                       collisionMargin=paper.thickness, physicsClientId=c)
        finally:
            os.unlink(path)
        n, verts = p.getMeshData(self.body, -1, flags=p.MESH_DATA_SIMULATION_MESH, physicsClientId=c)
        got = np.array(verts)
        if n != len(P) or np.max(np.abs(got - X)) > 1e-6:
            raise RuntimeError("pybullet reordered the mesh's nodes; positions cannot be mapped back")
        # One kinematic body per finger, its nodes anchored at their offsets in the finger's frame.
        self.fingers = []
        hs = stream.timeline.at(0.0)
        for g, h in zip(stream.grips, hs):
            fb = p.createMultiBody(0, -1, -1, list(h.position), list(h.orientation), physicsClientId=c)
            self.fingers.append(fb)
            for v in g.vertices():
                p.createSoftBodyAnchor(self.body, int(v), fb, -1, physicsClientId=c)
        p.setTimeStep(1.0 / fps / substeps, physicsClientId=c)

    def step(self, k: int, dt: float) -> None:
        p, c = self.p, self.cid
        tl, fps = self.stream.timeline, self.stream.fps
        for s in range(1, self.substeps + 1):
            t = (k - 1 + s / self.substeps) / fps if k > 0 else 0.0
            for fb, h in zip(self.fingers, tl.at(max(t, 0.0))):
                p.resetBasePositionAndOrientation(fb, list(h.position), list(h.orientation), physicsClientId=c)
            p.stepSimulation(physicsClientId=c)

    def positions(self) -> np.ndarray:
        _, verts = self.p.getMeshData(self.body, -1, flags=self.p.MESH_DATA_SIMULATION_MESH,
                                      physicsClientId=self.cid)
        return np.array(verts, float)

    def close(self) -> None:
        self.p.disconnect(physicsClientId=self.cid)


def _area(P, F):
    a, b, c = P[F[:, 0]], P[F[:, 1]], P[F[:, 2]]
    return float(0.5 * np.abs(np.cross(b - a, c - a)).sum())


def _edge_lengths(P, F):
    e = np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]
    return np.linalg.norm(P[e[:, 0]] - P[e[:, 1]], axis=1)
