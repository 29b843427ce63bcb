"""pypbd (PositionBasedDynamics): XPBD distance constraints and XPBD
isometric bending (Bender et al.), substepped, the held particles massless and
moved by hand. pypbd has no ground plane of its own for particles, so the table
is a projection after each substep (z ≥ 0, downward velocity removed), done
in Python: its cost is in pypbd's times."""
from __future__ import annotations

import numpy as np

from .common import Simulator

CLOTH_XPBD_DISTANCE = 4      # pypbd's cloth model ids
BENDING_XPBD_ISOMETRIC = 3


def _to_pbd(X):      # ours (z up) → pypbd (y up), a proper rotation
    return np.c_[X[:, 0], X[:, 2], -X[:, 1]]


def _from_pbd(Y):
    return np.c_[Y[:, 0], -Y[:, 2], Y[:, 1]]


class PBD(Simulator):
    name = "pypbd"

    def __init__(self, scenario, stream, paper, P, F, fps, iterations: int = 5, substeps: int = 5):
        import pypbd as pbd
        from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
        self.pbd, self.stream, self.P, self.F = pbd, stream, P, F
        self.setting = f"XPBD distance + isometric bending, {substeps} substeps × {iterations} iterations"
        self.substeps = substeps
        sim = pbd.Simulation.getCurrent()
        if sim.getModel() is not None:
            sim.getModel().cleanup()
        sim.initDefault()
        model = sim.getModel()
        held = stream.held
        X = stream.initial_positions(P)
        self.tm = model.addTriangleModel(list(_to_pbd(X)), F.ravel().tolist(), testMesh=False)
        self.pd = model.getParticles()
        mass = PhysicalMesh.build(P, F, paper.grammage, paper.bending).mass
        for i, m in enumerate(mass):
            self.pd.setMass(i, float(m))
        model.addClothConstraints(self.tm, CLOTH_XPBD_DISTANCE, paper.youngs * paper.thickness, 0, 0, 0,
                                  paper.poisson, paper.poisson, False, False)
        model.addBendingConstraints(self.tm, BENDING_XPBD_ISOMETRIC, paper.bending)
        for i in held:
            self.pd.setMass(int(i), 0.0)
        ts = sim.getTimeStep()
        ts.setValueUInt(pbd.TimeStepController.NUM_SUB_STEPS, 1)   # we substep, to project onto the table
        ts.setValueUInt(pbd.TimeStepController.MAX_ITERATIONS, iterations)
        self.ts, self.model = ts, model
        self.tmgr = pbd.TimeManager.getCurrent()

    def step(self, k: int, dt: float) -> None:
        held, start = self.stream.targets(max(k - 1, 0))
        _, end = self.stream.targets(k)
        self.tmgr.setTimeStepSize(dt / self.substeps)
        pd = self.pd
        for s in range(1, self.substeps + 1):
            tgt = _to_pbd(start + (s / self.substeps) * (end - start))
            for i, x in zip(held, tgt):
                pd.setPosition(int(i), x)
            self.ts.step(self.model)
            Y = np.asarray(pd.getVertices())
            for i in np.nonzero(Y[:, 1] < 0.0)[0]:
                x = Y[i].copy()
                x[1] = 0.0
                pd.setPosition(int(i), x)
                v = np.array(pd.getVelocity(int(i))).ravel()
                if v[1] < 0:
                    v[1] = 0.0
                    pd.setVelocity(int(i), v)

    def positions(self) -> np.ndarray:
        return _from_pbd(np.asarray(self.pd.getVertices()))
