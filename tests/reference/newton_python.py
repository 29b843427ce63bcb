"""The Newton loop of the implicit step written in Python: the oracle that
paper_ros.sheet.physics.newton_loop (one numba call) is checked against, bit for
bit (tests/reference/test_newton_loop.py).

``PythonNewtonEuler`` is ImplicitEuler with its ``_loop`` replaced by the same
iteration made of separate kernel calls: the PSD or exact Hessian
(``_newton_step``, the projected fallback when the exact one is not positive
definite), chord iterations that reuse the factor (``_chord_step``,
Shamanskii's method), the backtracking Armijo line search from the
collision-free fraction of the step (``_free_fraction``), and the retry with
the true (unfloored) bending gradient when a descent direction finds no
decrease.
"""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.contact.ccd import safe_fraction
from paper_ros.sheet.physics.integrator import ImplicitEuler, StepResult
from paper_ros.sheet.physics.newton_loop import (BLOCKED_BELOW, descent_slope, inertia_energy, newton_residual,
                                                 unfloored_bending_gradient)


class PythonNewtonEuler(ImplicitEuler):
    """ImplicitEuler whose Newton loop runs in Python, kernel call by kernel call."""

    def _newton_step(self, X, diag, fixed3, g) -> np.ndarray:
        """Solve H Δ = −g with the Hessian _energy last assembled. When that was the exact
        one and it is not positive definite (compressed elements near buckling), the
        projected one is assembled and used instead. Near a stable equilibrium the exact
        Hessian is positive definite and Newton converges quadratically; the projected
        one alone converges linearly there (its geometric stiffness drops the
        compressive stresses)."""
        blocks = self.blocks if len(self.contacts) or len(self.fr_idx) else None
        try:
            return self._solve(diag, fixed3, -g, blocks)
        except np.linalg.LinAlgError:
            if self._psd:
                raise
        self._psd = True
        self._energy(X, True)                     # the same gradient; the projected Hessian's values
        blocks = self.blocks if len(self.contacts) or len(self.fr_idx) else None
        return self._solve(diag, fixed3, -g, blocks)

    def _chord_step(self, g) -> np.ndarray | None:
        """−(A + U Uᵀ)⁻¹ g with the factor and contact terms of the last assembled Hessian
        (no assembly, no factorisation), or None if the solve refuses g."""
        try:
            k = self._u_count
            if k == 0:
                return self.system.apply(-g)
            return self.system.apply_low_rank(-g, self._u_idx, self._u_val, k, reuse=True)
        except np.linalg.LinAlgError:
            return None

    def _chord_next(self, step: float, age: int) -> bool:
        """Whether the iteration after a full step of ``step`` (m) reuses the factor that
        is ``age`` iterations old by then: in the projected Newton's slow tail (full steps
        under chord_below, shrinking a few % an iteration) the Hessian hardly
        changes, and a chord iteration costs an energy-and-gradient assembly and a back
        substitution instead of the Hessian's assembly and factor (Shamanskii's method:
        a fresh factor every chord_every iterations)."""
        p = self.p
        every = int(p.get("chord_every", 1))
        return every > 1 and self._psd and age < every and step < float(p.get("chord_below", 0.0))

    def _solve(self, diag, fixed3, rhs, blocks) -> np.ndarray:
        """(A + U Uᵀ) x = rhs: A the sparse system (system.factor), U the touching
        contact pairs' factors (k ≤ RANK_ONE_MAX columns; more went into A as blocks).
        Woodbury: x = y − Z (I + UᵀZ)⁻¹ Uᵀy with y = A⁻¹rhs, Z = A⁻¹U — k more
        back-substitutions and a k×k solve (system.apply_low_rank)."""
        system = self.system
        self.factorizations += 1
        try:
            system.factor(self.vals, diag, fixed3, blocks)
        except np.linalg.LinAlgError:
            self.refused_factorizations += 1
            raise
        k = self._u_count
        if k == 0:
            return system.apply(rhs)
        return system.apply_low_rank(rhs, self._u_idx, self._u_val, k)

    def _free_fraction(self, X, dx) -> float:
        """The fraction of the step dx (n, 3) that takes nothing through a layer (1 without
        collision_check)."""
        if not self.p.get("collision_check", False):
            return 1.0
        return safe_fraction(X, dx, self.mesh.F, self.mesh.edges, self._X0)

    def _line_search(self, X, dx, dx_max, slope, phi, Xt, w, exact, tail, chord_next=False):
        """Backtracking from the collision-free fraction of the step to the first Armijo
        decrease: (alpha, X, phi, elastic energy, its gradient, whether the Hessian was
        assembled there), or None when none is found down to alpha 1e-8 or the step is
        blocked. chord_next: a full step will be followed by a chord iteration
        (_chord_next), which needs no Hessian there."""
        p = self.p
        alpha = self._free_fraction(X, dx)
        if alpha < BLOCKED_BELOW:
            return None
        while alpha >= 1e-8:
            Xn = X + alpha * dx
            # The full step is assembled whole (Hessian too) unless it ends the solve: it is
            # accepted at once nearly always, and the next iteration starts from this assembly.
            # A step cut back is a sign of more cuts to come (a barrier crossed, a buckle):
            # its trials are energy-only, and the next iteration assembles where it lands.
            last = alpha * dx_max < p["tolerance"]
            whole = not last and alpha == 1.0 and not chord_next
            self._psd = not (exact or alpha * dx_max < tail)
            en, gn = self._energy(Xn, whole)
            phin = inertia_energy(Xn, Xt, self.mesh.mass, w) + en
            if np.isfinite(phin) and phin <= phi + 1e-4 * alpha * slope:
                return alpha, Xn, phin, en, gn, whole
            alpha *= 0.5
        return None

    def _unfloored_bending(self, X) -> np.ndarray:
        """The true bending gradient minus the floored one assemble returns (zero
        unless some hinge wing is squashed under bending.H_MIN): newton_loop's."""
        mesh, phys, _, _, _, work = self._kernel_args()
        return unfloored_bending_gradient(X, mesh, phys, work)

    def _loop(self, X0, V0, X, Xt, w, diag, fixed3, phi, h) -> StepResult:
        p = self.p
        self._X0 = X0                            # the collision check's reference (_free_fraction)
        fixed = self.held
        it = 0
        converged = True
        exact = bool(p.get("exact_hessian", False))
        tail = float(p.get("exact_tail", 0.0))
        step_max = np.inf                        # the last Newton step's largest vertex move (m)
        ahead = None                             # (X, e, grad, Hessian too) the line search assembled
        chord, age = False, 0                    # this iteration reuses the factor; iterations since it
        for it in range(1, p["iterations"] + 1):
            # The projected Hessian far from the solution (it picks the buckling branch), the exact
            # one where it is positive definite once the steps are under exact_tail (_newton_step).
            self._psd = not (exact or step_max < tail)
            chord = chord and self._psd
            if ahead is not None and ahead[0] is X and (ahead[3] or chord):
                e, grad = ahead[1], ahead[2]          # the accepted trial point (its Hessian in self.vals)
            else:
                e, grad = self._energy(X, not chord)
            g, bound = newton_residual(X, Xt, grad, w, self.mesh.mass, fixed)
            # H ⪰ diag(w m) (the rest is PSD), so ‖Δ‖∞ ≤ max |g_i| / (w m_i): stop without a solve.
            if bound < p["tolerance"]:
                it -= 1
                break
            searched = None
            if chord:
                dx = self._chord_step(g)
                if dx is not None:
                    finite, slope, dx_max = descent_slope(g, dx)
                    if finite and slope < 0.0:
                        dx = dx.reshape(-1, 3)
                        searched = self._line_search(X, dx, dx_max, slope, phi, Xt, w, exact, tail,
                                                     self._chord_next(dx_max, age + 1))
                if searched is None:              # the stale factor gave no decrease: a fresh step
                    chord = False
                    e, grad = self._energy(X, True)
                    g, bound = newton_residual(X, Xt, grad, w, self.mesh.mass, fixed)
            if searched is None:
                stopped = False
                for true_gradient in (False, True):
                    if true_gradient:
                        # No decrease along a descent direction: the gradient is not the energy's. A
                        # wing squashed under H_MIN gets a floored bending gradient (bending.py); the
                        # energy keeps the true one (crumple_tear, 2 frames rolled back). Once more
                        # with the true gradient: the floored Hessian stays (its conditioning is what
                        # the floor is for), and a PSD matrix makes that a descent direction too.
                        self._psd = not (exact or step_max < tail)
                        e, grad = self._energy(X, True)
                        grad = grad + self._unfloored_bending(X)
                        g, bound = newton_residual(X, Xt, grad, w, self.mesh.mass, fixed)
                    try:
                        dx = self._newton_step(X, diag, fixed3, g)
                    except np.linalg.LinAlgError as exc:  # not positive definite
                        return StepResult(False, X0, V0, it, e, f"linear solve failed: {exc}")
                    finite, slope, dx_max = descent_slope(g, dx)
                    if not finite:
                        return StepResult(False, X0, V0, it, e, "non-finite Newton step")
                    dx = dx.reshape(-1, 3)
                    if slope >= 0.0:
                        break  # no descent left: converged as far as the PSD model allows
                    stopped = self._free_fraction(X, dx) < BLOCKED_BELOW
                    if stopped:
                        break  # every way down goes through a layer: stay where it is
                    searched = self._line_search(X, dx, dx_max, slope, phi, Xt, w, exact, tail,
                                                 self._chord_next(dx_max, 1))
                    if searched is not None:
                        break
                if slope >= 0.0 or stopped:
                    break
                if searched is None:
                    return StepResult(False, X0, V0, it, phi, "line search found no decrease")
            age = age + 1 if chord else 1
            alpha, Xn, phin, en, gn, whole = searched
            X, phi = Xn, phin
            ahead = (Xn, en, gn, whole)
            step_max = alpha * dx_max
            chord = alpha == 1.0 and self._chord_next(step_max, age)
            if step_max < p["tolerance"]:
                break
        else:
            converged = False
        if not np.all(np.isfinite(X)):
            return StepResult(False, X0, V0, it, phi, "non-finite positions")
        V = (X - X0) / h
        # phi is the potential at X throughout: its elastic part without another assembly
        return StepResult(True, X, V, it, phi - inertia_energy(X, Xt, self.mesh.mass, w), "", converged)
