"""Implicit (backward) Euler with Newton iterations on S_P (Sec. 2.3.1).

One step of length h minimises the incremental potential

    Φ(x) = (1 + c h) / (2h²) ‖x − x̃‖²_M + E(x),   x̃ = xₙ + h vₙ / (1 + c h)

(c: mass-proportional damping), then vₙ₊₁ = (x − xₙ)/h. Handles are hard
constraints: their DOFs are set to the targets and removed from the Newton
system (identity rows). Each Newton system H Δ = −∇Φ uses the PSD Hessian
(assembly.py) — or, with ``exact_hessian``, the exact stretching Hessian
wherever it is positive definite, the projected one where it is not — and the
sparse block LDLᵀ of linalg/sparse_ldl.py, which refuses a matrix that is not
positive definite; a backtracking line search on Φ keeps every iteration a
descent step. The whole loop is one numba call (newton_loop.py).
Self-contact pairs tracked for the step (contact/barrier.py) add their
barrier to Φ, so no iterate takes a vertex through a face. At most
``iterations`` Newton steps
are taken (an inexact implicit Euler: a step that has not met ``tolerance``
by then is kept, as it still lowered Φ, and reported unconverged). Coulomb friction against the table is
a lagged friction potential inside the same minimisation (IPC, Li et al. 2020): for each vertex touching
the table at the step's start, with normal force λ from the barrier there and tangential displacement
u over the step, D = μ λ f₀(‖u‖), f₀ smoothing the stick/slip switch below ε_v h. Static friction then
holds in positions too, and a sheet at rest on the table is at an equilibrium of the next solve.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.linalg.sparse_ldl import SparseSystem
from paper_ros.sheet.contact.barrier import Contacts, pair_distances
from paper_ros.sheet.contact.ccd import safe_fraction
from paper_ros.sheet.physics.newton_loop import (
    LIN_NOT_FINITE,
    LIN_NOT_PD,
    LIN_RHS,
    LIN_SINGULAR,
    NO_DECREASE,
    NONFINITE_STEP,
    NONFINITE_X,
    SOLVE_FAILED,
    inertia_energy,
    newton_loop,
)
from paper_ros.sheet.physics.newton_loop import energy_and_gradient as _energy_kernel

# What newton_loop's status and refusal codes mean, as a step result's reason.
LOOP_FAILURES = {NONFINITE_STEP: "non-finite Newton step", NO_DECREASE: "line search found no decrease",
                 NONFINITE_X: "non-finite positions"}
LINEAR_REFUSALS = {LIN_NOT_FINITE: "the Newton system is not finite",
                   LIN_NOT_PD: "the sparse matrix is not positive definite",
                   LIN_RHS: "the Newton right-hand side is not finite",
                   LIN_SINGULAR: "Matrix is singular to machine precision."}


@dataclass
class StepResult:
    ok: bool
    X: np.ndarray
    V: np.ndarray
    iterations: int
    energy: float
    reason: str = ""
    converged: bool = True


class ImplicitEuler:
    """Newton solver for one mesh topology.

    mesh: object with F, G, area, hinges, kh, rest_angle, mass (see physics.py);
    params: mu, lam (N/m), gravity (m/s²), damping (1/s), table (bool), ztable (m),
    dhat (m), kc (N/m), friction μ, iterations, tolerance (m).
    """

    def __init__(self, mesh, params: dict):
        self.mesh = mesh
        self.p = params
        n = len(mesh.mass)
        # assemble sums the Hessian straight into the sparse factor's blocks
        self.system = SparseSystem.of_elements(mesh.F, mesh.hinges, n)
        self.blk = self.system.element_blocks(mesh.F, mesh.hinges)
        self.vals = np.zeros(self.system.values_size)
        self.mass3 = np.repeat(mesh.mass, 3)
        self.held = np.zeros(n, np.bool_)
        self.contacts = Contacts.none()           # self-contact pairs tracked this step (self_contact.py)
        self.blocks = np.zeros((n, 3, 3))
        self.fr_idx = np.zeros(0, np.int64)      # table-friction vertices of the current step
        self._psd = True                         # the stretching Hessian _energy assembles: projected or exact
        self.factorizations = 0                  # Newton systems factored so far (both loops count them)
        self.held_moves = 0                      # steps whose handles' moves were cut short (collision_check)
        self.refused_factorizations = 0          # ... of which refused (not finite, not positive definite)
        # Touching self-contact pairs' rank-one Hessians u uᵀ (self_contact.py), added to the
        # factored solve by Woodbury: vertices (k, 4) and values (k, 4, 3), the first _u_count.
        self._u_idx, self._u_val, self._u_count = np.zeros((0, 4), np.int64), np.zeros((0, 4, 3)), 0

    RANK_ONE_CONTACT = True                      # False: contact Hessian as per-vertex blocks only (A/B)
    RANK_ONE_MAX = 4                             # more touching pairs than this: their blocks instead (cost;
                                                 # 64 with edge_contact: stacked layers)

    def _energy(self, X, want_hessian):
        """(energy, gradient) at X, the Hessian into self.vals (and the contact blocks and
        rank-one terms) when asked: newton_loop.energy_and_gradient, the compiled loop's own."""
        e, grad, self._u_count = _energy_kernel(X, want_hessian, self._psd, self._u_count, *self._kernel_args())
        return e, grad

    def _kernel_args(self) -> tuple:
        """The tuples newton_loop's kernels take (mesh, phys, opts, cont, fric, work: its
        module docstring), the rank-one buffers grown to the tracked pairs."""
        p, m, c = self.p, self.mesh, self.contacts
        if len(c) > len(self._u_idx):
            self._u_idx, self._u_val = np.zeros((len(c), 4), np.int64), np.zeros((len(c), 4, 3))
        fr = ((self.fr_idx, self.fr_x0, self.fr_lam, self.fr_eps) if len(self.fr_idx)
              else (self.fr_idx, np.zeros((0, 2)), np.zeros(0), 0.0))
        return ((m.F, m.G, m.area, m.hinges, m.kh, m.rest_angle, m.wing, m.mass),
                (float(p["mu"]), float(p["lam"]), float(p["gravity"]), bool(p["table"]), float(p["ztable"]),
                 float(p["dhat"]), float(p["kc"])),
                (int(p["iterations"]), float(p["tolerance"]), bool(p.get("exact_hessian", False)),
                 float(p.get("exact_tail", 0.0)), int(p.get("chord_every", 1)), float(p.get("chord_below", 0.0)),
                 bool(self.RANK_ONE_CONTACT), int(p.get("rank_one_max", self.RANK_ONE_MAX))),
                (c.quads, c.kinds, c.sides), fr,
                (self.vals, self.blk, self.held, self.blocks, self._u_idx, self._u_val))

    def _setup_friction(self, X0, fixed, h):
        """Lagged normal forces λ = −b′(d) of the vertices touching the table at the step's start."""
        p = self.p
        self.fr_idx = np.zeros(0, np.int64)
        if not (p["table"] and p["friction"] > 0):
            return
        d = X0[:, 2] - p["ztable"]
        touch = np.nonzero((d < p["dhat"]) & (d > 0) & ~fixed)[0]
        if not len(touch):
            return
        dd, dh, k = d[touch], p["dhat"], p["kc"]
        r = dd - dh
        lam = k * (2.0 * r * np.log(dd / dh) + r * r / dd)
        self.fr_idx, self.fr_lam, self.fr_x0 = touch, p["friction"] * lam, X0[touch, :2].copy()
        self.fr_eps = p.get("friction_eps_v", 1e-3) * h

    def potential(self, X, Xt, w):
        e, _ = self._energy(X, False)
        return inertia_energy(X, Xt, self.mesh.mass, w) + e

    def _first_guess(self, X0, guess, fixed, targets) -> np.ndarray:
        """Newton's start: the handles' targets, the free vertices at ``guess`` kept
        strictly above the table (its barrier is infinite at it, and its Hessian
        past what the factor can take a hair above it)."""
        p = self.p
        X = np.where(fixed[:, None], targets, guess)
        if p["table"]:
            floor = p["ztable"] + 0.5 * np.clip(X0[:, 2] - p["ztable"], 1e-3 * p["dhat"], p["dhat"])
            X[:, 2] = np.where(fixed, X[:, 2], np.maximum(X[:, 2], floor))
        return X

    def _stop_handles(self, X0, X, fixed):
        """With collision_check, the handles of the first guess X move first, alone: where
        that would take the sheet through itself they stop short (``held_moves``).
        Returns X with the handles where they stopped."""
        Xh = np.where(fixed[:, None], X, X0)
        a = safe_fraction(X0, Xh - X0, self.mesh.F, self.mesh.edges, X0)
        if a >= 1.0:
            return X
        self.held_moves += 1
        return np.where(fixed[:, None], X0 + a * (Xh - X0), X)

    def _free_start(self, X0, X, fixed):
        """Then the free vertices of X, from X0, as far along their guess as stays free of
        crossings (the handles already where X has them)."""
        Xh = np.where(fixed[:, None], X, X0)
        b = safe_fraction(Xh, X - Xh, self.mesh.F, self.mesh.edges, X0)
        return X if b >= 1.0 else Xh + b * (X - Xh)

    def step(self, X0: np.ndarray, V0: np.ndarray, fixed: np.ndarray, targets: np.ndarray, h: float,
             contacts: Contacts | None = None) -> StepResult:
        """fixed: (n,) bool vertices held by handles; targets: (n, 3) their positions at the step's end;
        contacts: self_contact.contact_pairs' pairs to keep apart during the solve."""
        self.contacts = Contacts.none() if contacts is None else contacts
        p = self.p
        c = p["damping"]
        w = (1.0 + c * h) / (h * h)
        self.held = fixed
        self._setup_friction(X0, fixed, h)
        Xt = X0 + h * V0 / (1.0 + c * h)
        X = self._first_guess(X0, Xt, fixed, targets)
        check = p.get("collision_check", False)
        if check:
            X = self._free_start(X0, self._stop_handles(X0, X, fixed), fixed)
            targets = np.where(fixed[:, None], X, targets)      # where the handles stopped
        fixed3 = np.repeat(fixed, 3)
        diag = w * self.mass3
        phi = self.potential(X, Xt, w)
        if not np.isfinite(phi) and len(self.contacts):
            # The inertial guess took a pair through each other: start the free vertices back
            # along the way from where they are (every tracked pair is apart there). If the
            # handles' targets still put a vertex through a tracked face, the finger wins: drop
            # those pairs. (a pair's barrier is finite exactly where its signed distance is > 0)
            for beta in (0.5, 0.25, 0.125, 0.0625, 0.0):
                X = self._first_guess(X0, X0 + beta * (Xt - X0), fixed, targets)
                if check:
                    X = self._free_start(X0, X, fixed)
                phi = self.potential(X, Xt, w)
                if np.isfinite(phi):
                    break
            if not np.isfinite(phi):
                c = self.contacts
                self.contacts = c.subset(pair_distances(X, c.quads, c.kinds, c.sides) > 0.0)
                phi = self.potential(X, Xt, w)
        return self._loop(X0, V0, X, Xt, w, diag, fixed3, phi, h)


    def _loop(self, X0, V0, X, Xt, w, diag, fixed3, phi, h) -> StepResult:
        """Newton iterations from X to the step's end, in one numba call (newton_loop.newton_loop)."""
        s = self.system
        ccd = (bool(self.p.get("collision_check", False)), np.ascontiguousarray(self.mesh.edges, np.int64), X0)
        status, lin, X, it, energy, converged, self._psd, self._u_count, factors, refused = newton_loop(
            X, Xt, w, diag, fixed3, phi, *self._kernel_args(),
            (s.diag, s.rank, s.Bp, s.Bi, s.Ax, s.parent, s.Lp, s.Li, s.Lx, s.Dinv, s.dof_perm, s.fixed_q), ccd)
        s.low_rank = None                        # the loop's Woodbury terms stayed in it
        self.factorizations += factors
        self.refused_factorizations += refused
        if status == SOLVE_FAILED:
            return StepResult(False, X0, V0, it, energy, f"linear solve failed: {LINEAR_REFUSALS[lin]}")
        if status != 0:
            return StepResult(False, X0, V0, it, energy, LOOP_FAILURES[status])
        return StepResult(True, X, (X - X0) / h, it, energy, "", converged)
