"""Newton (on Warp, CPU device): the VBD cloth solver (StVK membrane,
dihedral bending) and the Style3D solver, substepped, with its ground plane;
the held particles massless and written before each substep."""
from __future__ import annotations

import numpy as np

from .common import Simulator

_PIN = None


def _pin_kernel():
    global _PIN
    if _PIN is None:
        import warp as wp

        @wp.kernel
        def pin(q: wp.array(dtype=wp.vec3), qd: wp.array(dtype=wp.vec3), idx: wp.array(dtype=wp.int32),
                tgt: wp.array(dtype=wp.vec3), vel: wp.array(dtype=wp.vec3)):
            i = wp.tid()
            q[idx[i]] = tgt[i]
            qd[idx[i]] = vel[i]
        _PIN = pin
    return _PIN


class NewtonCloth(Simulator):
    def __init__(self, scenario, stream, paper, P, F, fps, solver: str = "vbd", iterations: int = 10,
                 substeps: int = 10):
        import warp as wp
        wp.config.quiet = True
        import newton
        self.wp, self.stream, self.P, self.F, self.substeps = wp, stream, P, F, substeps
        self.name = f"newton-{solver}"
        self.setting = f"{solver}, {substeps} substeps × {iterations} iterations"
        held = stream.held
        X = stream.initial_positions(P)
        b = newton.ModelBuilder()
        if solver == "style3d":
            newton.solvers.SolverStyle3D.register_custom_attributes(b)
        b.add_ground_plane()
        common = dict(pos=wp.vec3(0.0, 0.0, 0.0), rot=wp.quat_identity(), vel=wp.vec3(0.0, 0.0, 0.0),
                      vertices=[wp.vec3(*v) for v in X], indices=F.ravel().tolist(), density=paper.grammage,
                      tri_ka=paper.lam, tri_kd=1e-5 * paper.mu, edge_kd=0.0,   # light membrane damping
                      particle_radius=0.5 * paper.thickness)
        if solver == "style3d":
            from newton.solvers import style3d
            ks = paper.youngs * paper.thickness
            style3d.add_cloth_mesh(b, scale=1.0, tri_aniso_ke=wp.vec3(ks, ks, paper.mu),
                                   edge_aniso_ke=wp.vec3(paper.bending, paper.bending, paper.bending), **common)
        else:
            b.add_cloth_mesh(scale=1.0, tri_ke=paper.mu, edge_ke=paper.bending, **common)
        for i in held:
            b.particle_mass[int(i)] = 0.0
        if solver == "vbd":
            b.color(include_bending=True)
        self.model = m = b.finalize(device="cpu")
        m.soft_contact_mu = 0.5
        if solver == "style3d":
            self.solver = newton.solvers.SolverStyle3D(m, config=newton.solvers.SolverStyle3D.Config(
                iterations=iterations))
        else:
            self.solver = newton.solvers.SolverVBD(m, iterations=iterations)
        self.s0, self.s1, self.control = m.state(), m.state(), m.control()
        self.pipe = newton.CollisionPipeline(m)
        self.contacts = self.pipe.contacts()
        self.idx = wp.array(np.asarray(held, np.int32), dtype=wp.int32, device="cpu")

    def step(self, k: int, dt: float) -> None:
        wp = self.wp
        held, start = self.stream.targets(max(k - 1, 0))
        _, end = self.stream.targets(k)
        h = dt / self.substeps
        vel = wp.array((end - start) / dt, dtype=wp.vec3, device="cpu")
        for s in range(1, self.substeps + 1):
            tgt = wp.array(start + (s / self.substeps) * (end - start), dtype=wp.vec3, device="cpu")
            wp.launch(_pin_kernel(), dim=len(held), inputs=[self.s0.particle_q, self.s0.particle_qd, self.idx,
                                                            tgt, vel], device="cpu")
            self.s0.clear_forces()
            self.pipe.collide(self.s0, self.contacts)
            self.solver.step(self.s0, self.s1, self.control, self.contacts, h)
            self.s0, self.s1 = self.s1, self.s0

    def positions(self) -> np.ndarray:
        return self.s0.particle_q.numpy().astype(float)
