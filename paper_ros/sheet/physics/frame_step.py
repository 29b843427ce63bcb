"""Stage 1 of a frame: the implicit step of S_P over one frame, guarded (Sec. 2.3.1).

The frame is ``substeps`` implicit Euler steps (integrator.ImplicitEuler) with
the handles' targets moving linearly across it and the self-contact pairs each
vertex could reach tracked per substep. A frame that fails — non-finite values,
a refused Newton solve, or an energy jump beyond what the handles could have
put in — is retried with twice, four times, ... the substeps; if every retry
fails, or the handles stretch the sheet past ``max_mean_strain`` (which no
substep fixes), the caller keeps the last good state and reports why.
"""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.contact.pairs import find_pairs


def solver_params(cfg, material) -> dict:
    """ImplicitEuler's parameters from the sheet's config and paper (Lamé from E·t and ν)."""
    c, m = cfg, material
    ks = m.stretch_stiffness * c.stretch_scale
    return {"mu": ks / (2 * (1 + m.poisson)), "lam": ks * m.poisson / (1 - m.poisson ** 2),
            "gravity": c.gravity, "damping": c.damping, "table": c.table,
            "ztable": c.table_height, "dhat": c.contact_thickness, "kc": c.contact_stiffness,
            "friction": c.friction,
            "iterations": c.newton_iterations, "tolerance": c.newton_tolerance,
            "exact_hessian": c.exact_hessian, "exact_tail": c.exact_tail,
            "chord_every": c.newton_chord_every, "chord_below": c.newton_chord_below,
            # not on a sheet that tears: a slit's lips start touching, and the check's one step
            # fraction for the whole sheet, held back by pairs along them, froze the pieces; with
            # the lips left out, the steps it ended early left the sheet stretched where the
            # Griffith test reads it, and it tore many times more (docs/limits.md)
            "collision_check": c.collision_check and c.self_collision and not c.tearing,
            # stacked layers touch through many edge pairs: the whole contact Hessian keeps
            # their Newton quiet (a fold at rest took 10–12 iterations with the blocks, 0–1)
            **({"rank_one_max": 64} if c.edge_contact else {})}


def frame_targets(X: np.ndarray, held: tuple, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Fixed mask (n,) and targets (n, 3) at fraction s of the frame; held is
    (vertices, start targets, end targets)."""
    verts, t0, t1 = held
    fixed = np.zeros(len(X), bool)
    fixed[verts] = True
    targets = X.copy()
    targets[verts] = t0 + s * (t1 - t0)
    return fixed, targets


def handle_work_bound(stretch_k: float, X0: np.ndarray, X: np.ndarray, held_vertices: np.ndarray) -> float:
    """Generous bound on the energy handles may inject in a step (stiff stretch times displacement²)."""
    if not len(held_vertices):
        return 0.0
    disp = float(np.max(np.linalg.norm(X[held_vertices] - X0[held_vertices], axis=1)))
    return stretch_k * disp * disp * 10.0


def integrate(solver, mesh, cfg, stretch_k: float, X0: np.ndarray, V0: np.ndarray, dt: float, n_sub: int,
              held: tuple) -> tuple:
    """n_sub implicit steps over dt: (ok, X, V, Newton iterations, energy, reason, converged)."""
    h = dt / n_sub
    X, V = X0, V0
    e_start = solver.potential(X0, X0, 0.0) + 0.5 * float(np.sum(mesh.mass[:, None] * V0 ** 2))
    iters = 0
    converged = True
    for k in range(n_sub):
        fixed, targets = frame_targets(X, held, (k + 1) / n_sub)
        contacts = None
        if cfg.self_collision:
            # Track every face a vertex could reach this step (twice its last displacement).
            th = cfg.contact_thickness
            speed = np.linalg.norm(V, axis=1)
            reach = 3.0 * th + 2.0 * h * float(np.max(speed))
            cell = float(np.max(mesh.rest_length))
            grow = None
            if cfg.edge_contact:      # each vertex's own reach (find_edge_contacts)
                moved = np.linalg.norm(targets - X, axis=1)       # the held ones: this step's move
                grow = np.minimum(2.0 * np.maximum(h * speed, moved), 0.5 * cell)
            contacts = find_pairs(mesh, cfg, X, min(reach, cell), cell, grow)
        r = solver.step(X, V, fixed, targets, h, contacts)
        iters += r.iterations
        if not r.ok:
            return False, X0, V0, iters, r.energy, r.reason, False
        converged &= r.converged
        X, V = r.X, r.V
    kinetic = 0.5 * float(np.sum(mesh.mass[:, None] * V ** 2))
    e_end = r.energy + kinetic
    work = handle_work_bound(stretch_k, X0, X, held[0])
    if e_end - e_start > cfg.energy_jump * (abs(e_start) + 1e-6) + work:
        return False, X0, V0, iters, e_end, f"energy jump {e_start:.3g} → {e_end:.3g} J", False
    return True, X, V, iters, r.energy, "", converged


def guarded_frame(solver, mesh, cfg, stretch_k: float, X: np.ndarray, V: np.ndarray, dt: float,
                  held: tuple) -> tuple:
    """The frame with retries (module docstring): (ok, X, V, substeps, Newton iterations,
    energy, reason, converged); X, V are the start state unless ok."""
    X0, V0 = X.copy(), V.copy()
    reason, iters, energy, ok, converged = "", 0, 0.0, False, False
    n_sub = cfg.substeps
    for attempt in range(cfg.max_substep_halvings + 1):
        try:
            ok, X, V, iters, energy, reason, converged = integrate(solver, mesh, cfg, stretch_k, X0, V0, dt,
                                                                   n_sub, held)
        except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:   # a degenerate state
            ok, X, V, iters, energy, reason, converged = False, X0, V0, 0, 0.0, f"solver error: {exc}", False
        if ok:
            break
        if attempt < cfg.max_substep_halvings:
            n_sub *= 2
    if ok:
        stretch = float(np.mean(np.abs(mesh.edge_strain(X))))
        if stretch > cfg.max_mean_strain:   # more substeps would not help: the handles ask for it
            ok, reason = False, (f"mean edge strain {stretch:.0%} > max_mean_strain "
                                 f"{cfg.max_mean_strain:.0%}: the handles pull the sheet further "
                                 "apart than it reaches")
    return ok, X, V, n_sub, iters, energy, reason, converged
