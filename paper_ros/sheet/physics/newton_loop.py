"""ImplicitEuler's Newton loop as one numba call (the sparse LDLᵀ solver's path).

The loop of integrator.ImplicitEuler.step, statement for statement: the same
kernels (assemble, the contact and friction terms, the sparse factor and its
Woodbury solve) in the same order, so the same bits as its Python
formulation (tests/reference/newton_python.py, the oracle it is tested
against). What
it saves is the interpreter between the kernels: a Newton iteration of a
79-vertex S_P makes some twenty numba calls from Python, each paying its
argument checks (3 µs for assemble's 21), and the loop's own bookkeeping,
about a quarter of the physics stage.

The tuples the caller packs (ImplicitEuler._kernel_args):
  mesh  (F, G, area, hinges, kh, rest_angle, wing, mass)
  phys  (mu, lam, gravity, table, ztable, dhat, kc)
  opts  (iterations, tolerance, exact, tail, chord_every, chord_below, rank_one_on, rank_one_max)
  cont  (quads, kinds, sides) of the self-contact pairs tracked this step
  fric  (idx, x0, lam, eps) of the table-friction vertices
  work  (vals, blk, held, blocks, u_idx, u_val): the Hessian buffer and its block offsets,
        the fixed vertices, the per-vertex contact blocks, the rank-one contact factors
  sysd  the SparseSystem's arrays (diag, rank, Bp, Bi, Ax, parent, Lp, Li, Lx, Dinv,
        dof_perm, fixed_q), factored in place
  ccd   (on, edges, X0): with on, every line search starts at the largest fraction of
        the Newton step that takes no vertex through a triangle and no edge through an
        edge (contact/ccd.safe_fraction, the mesh's triangles and these edges, the
        distances kept those of X0, the step's start); a step the check stops short of
        any progress ends the loop where it is (``blocked``)
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.linalg.factor_order import gather, rank_one_rows
from paper_ros.linalg.sparse_ldl import factor_apply, ldl_numeric, load_factor_values, woodbury_apply, woodbury_terms
from paper_ros.sheet.contact.barrier import contact_rank_one, contact_terms
from paper_ros.sheet.contact.ccd import safe_fraction
from paper_ros.sheet.physics.assembly import assemble

# newton_loop's status, and why a linear solve was refused (integrator.LOOP_FAILURES)
DONE, SOLVE_FAILED, NONFINITE_STEP, NO_DECREASE, NONFINITE_X = 0, 1, 2, 3, 4
LIN_OK, LIN_NOT_FINITE, LIN_NOT_PD, LIN_RHS, LIN_SINGULAR = 0, 1, 2, 3, 4


@njit(cache=True)
def inertia_energy(X, Xt, mass, w):
    """½ w Σ_i m_i ‖x_i − x̃_i‖², the inertial part of Φ."""
    s = 0.0
    for i in range(X.shape[0]):
        d0, d1, d2 = X[i, 0] - Xt[i, 0], X[i, 1] - Xt[i, 1], X[i, 2] - Xt[i, 2]
        s += mass[i] * (d0 * d0 + d1 * d1 + d2 * d2)
    return 0.5 * w * s


@njit(cache=True, error_model="numpy")
def newton_residual(X, Xt, grad, w, mass, fixed):
    """∇Φ per DOF, w m_i (x_i − x̃_i) + ∇E, zero on fixed vertices (3n,), and
    max_i |g_i| / (w m_i), the bound on the Newton step's size (inf when any g_i is
    not finite: the solve then refuses the system)."""
    n = X.shape[0]
    g = np.empty(3 * n)
    bound = 0.0
    finite = True
    for i in range(n):
        for c in range(3):
            v = 0.0 if fixed[i] else w * mass[i] * (X[i, c] - Xt[i, c]) + grad[i, c]
            g[3 * i + c] = v
            finite &= np.isfinite(v)
            bound = max(bound, abs(v) / (w * mass[i]))
    return g, bound if finite else np.inf


@njit(cache=True)
def descent_slope(g, dx):
    """(every dx finite, g·dx, max |dx|)."""
    s, m = 0.0, 0.0
    for k in range(dx.shape[0]):
        if not np.isfinite(dx[k]):
            return False, 0.0, np.inf
        s += g[k] * dx[k]
        m = max(m, abs(dx[k]))
    return True, s, m


@njit(cache=True)
def _friction(X, idx, x0, lam, eps, grad, want_hessian, blocks):
    """The lagged friction potential (ImplicitEuler._setup_friction's pairs): energy returned,
    gradient added to grad, Hessian blocks to blocks (n, 3, 3) when asked. The exact
    Hessian is PSD as it is: μλ[(f₁/y)(I − ûûᵀ) + f₁′ ûûᵀ], f₁′ = 2/ε − 2y/ε² below ε
    and 0 above ((f₁/y)·I instead would over-stiffen the slip direction by 1/y)."""
    e = 0.0
    for k in range(idx.shape[0]):
        i = idx[k]
        u0, u1 = X[i, 0] - x0[k, 0], X[i, 1] - x0[k, 1]
        y = np.sqrt(u0 * u0 + u1 * u1)
        if y < eps:
            f0 = -y ** 3 / (3 * eps * eps) + y * y / eps + eps / 3.0
            f1y = 2.0 / eps - y / (eps * eps)
            f1p = 2.0 / eps - 2.0 * y / (eps * eps)
        else:
            f0 = y
            f1y = 1.0 / max(y, 1e-300)
            f1p = 0.0
        e += lam[k] * f0
        a = lam[k] * f1y
        grad[i, 0] += a * u0
        grad[i, 1] += a * u1
        if want_hessian:
            r = max(y, 1e-300)
            h0, h1 = u0 / r, u1 / r
            b = lam[k] * f1p - a
            blocks[i, 0, 0] += a + b * h0 * h0
            blocks[i, 0, 1] += b * h0 * h1
            blocks[i, 1, 0] += b * h1 * h0
            blocks[i, 1, 1] += a + b * h1 * h1
    return e


@njit(cache=True)
def energy_and_gradient(X, want_hessian, psd, u_count, mesh, phys, opts, cont, fric, work):
    """ImplicitEuler._energy: (energy, gradient, rank-one contact count)."""
    F, G, area, hinges, kh, rest, wing, mass = mesh
    mu, lam, gravity, table, ztable, dhat, kc = phys
    vals, blk, held, blocks, u_idx, u_val = work
    quads, kinds, sides = cont
    e, grad = assemble(X, F, G, area, mu, lam, hinges, kh, rest, wing, mass, gravity, table, ztable, dhat, kc,
                       psd, want_hessian, vals, held, blk)
    nc, nf = quads.shape[0], fric[0].shape[0]
    if nc or nf:
        blocks[:] = 0.0
    if want_hessian:
        u_count = 0
    if nc:
        if want_hessian and opts[6]:
            u_count = contact_rank_one(X, quads, kinds, sides, dhat, kc, held, u_idx, u_val)
            if u_count > opts[7]:
                u_count = 0
        e += contact_terms(X, quads, kinds, sides, dhat, kc, held, want_hessian, grad, blocks, u_count == 0)
    if nf:
        e += _friction(X, fric[0], fric[1], fric[2], fric[3], grad, want_hessian, blocks)
    return e, grad, u_count


@njit(cache=True)
def unfloored_bending_gradient(X, mesh, phys, work):
    """ImplicitEuler._unfloored_bending."""
    F, G, area, hinges, kh, rest, wing, mass = mesh
    ztable, dhat, kc = phys[4], phys[5], phys[6]
    vals, blk, held = work[0], work[1], work[2]
    true = assemble(X, F, G, area, 0.0, 0.0, hinges, kh, rest, np.zeros_like(wing), mass, 0.0, False, ztable,
                    dhat, kc, True, False, vals, held, blk)[1]
    floored = assemble(X, F, G, area, 0.0, 0.0, hinges, kh, rest, wing, mass, 0.0, False, ztable,
                       dhat, kc, True, False, vals, held, blk)[1]
    return true - floored


@njit(cache=True)
def _factor(vals, diag_add, blocks, with_blocks, fixed3, sysd):
    """SparseSystem.factor in place: LIN_OK or why it was refused."""
    diag, rank, Bp, Bi, Ax, parent, Lp, Li, Lx, Dinv, perm, fixed_q = sysd
    fixed_q[:] = False
    if not load_factor_values(vals, diag_add, diag, blocks, with_blocks, fixed3, rank, Bp, Bi, Ax, fixed_q):
        return LIN_NOT_FINITE
    if not ldl_numeric(Bp, Bi, Ax, parent, Lp, Li, Lx, Dinv):
        return LIN_NOT_PD
    return LIN_OK


@njit(cache=True)
def _low_rank_terms(u_idx, u_val, k, sysd):
    """SparseSystem.apply_low_rank's (Uq, Z, C) for the current factor."""
    Lp, Li, Lx, Dinv, perm, fixed_q = sysd[6], sysd[7], sysd[8], sysd[9], sysd[10], sysd[11]
    Uq = rank_one_rows(perm, fixed_q, u_idx, u_val, k)
    Z, C = woodbury_terms(Lp, Li, Lx, Dinv, Uq)
    return Uq, Z, C


@njit(cache=True)
def _apply_system(rhs, k, u_idx, u_val, lr, lr_valid, sysd):
    """SparseSystem.apply (k = 0) or apply_low_rank (k rank-one terms; lr = (Uq, Z, C),
    computed here unless lr_valid): (x, LIN_OK or why refused, lr, lr_valid)."""
    Lp, Li, Lx, Dinv, perm, fixed_q = sysd[6], sysd[7], sysd[8], sysd[9], sysd[10], sysd[11]
    if k == 0:
        x, finite = factor_apply(Lp, Li, Lx, Dinv, rhs, perm, fixed_q)
        return x, (LIN_OK if finite else LIN_RHS), lr, lr_valid
    b, finite = gather(rhs, perm, fixed_q)
    if not finite:
        return rhs, LIN_RHS, lr, lr_valid
    if not lr_valid:
        lr = _low_rank_terms(u_idx, u_val, k, sysd)
        lr_valid = True
    try:
        x = woodbury_apply(Lp, Li, Lx, Dinv, b, lr[0], lr[1], lr[2])
    except Exception:                       # np.linalg.solve's singular C
        return rhs, LIN_SINGULAR, lr, lr_valid
    return x[perm], LIN_OK, lr, lr_valid


@njit(cache=True)
def _newton_solve(g, diag, blocks, with_blocks, fixed3, u_count, lr, work, sysd):
    """ImplicitEuler._solve for −g: the last assembled Hessian factored with the
    diagonal and the contact blocks, then its solve (Woodbury with u_count rank-one
    terms, whose (Uq, Z, C) are made afresh): (dx, LIN_OK or why refused, lr, lr_valid)."""
    lin = _factor(work[0], diag, blocks, with_blocks, fixed3, sysd)
    if lin != LIN_OK:
        return g, lin, lr, False
    return _apply_system(-g, u_count, work[4], work[5], lr, False, sysd)


@njit(cache=True)
def _chord_next(step, age, psd, opts):
    """ImplicitEuler._chord_next."""
    every = opts[4]
    return every > 1 and psd and age < every and step < opts[5]


@njit(cache=True)
def _line_search(X, dx, dx_max, slope, phi, Xt, w, psd, u_count, chord_next, mesh, phys, opts, cont, fric,
                 work, alpha):
    """ImplicitEuler._line_search from step fraction ``alpha`` (1, or the collision-free
    fraction): (found, alpha, Xn, phin, en, gn, whole, psd, u_count)."""
    tol, exact, tail = opts[1], opts[2], opts[3]
    while alpha >= 1e-8:
        Xn = X + alpha * dx
        last = alpha * dx_max < tol
        whole = not last and alpha == 1.0 and not chord_next
        psd = not (exact or alpha * dx_max < tail)
        en, gn, u_count = energy_and_gradient(Xn, whole, psd, u_count, mesh, phys, opts, cont, fric, work)
        phin = inertia_energy(Xn, Xt, mesh[7], w) + en
        if np.isfinite(phin) and phin <= phi + 1e-4 * alpha * slope:
            return True, alpha, Xn, phin, en, gn, whole, psd, u_count
        alpha *= 0.5
    return False, alpha, X, phi, 0.0, X, False, psd, u_count


BLOCKED_BELOW = 1e-6      # a collision-free fraction below this is no step: the loop ends


@njit(cache=True)
def _free_fraction(X, dx, mesh, ccd):
    """The fraction of dx (n, 3) the line search may start from (``ccd`` in the module docstring)."""
    if not ccd[0]:
        return 1.0
    return safe_fraction(X, dx, mesh[0], ccd[1], ccd[2])


@njit(cache=True)
def newton_loop(X, Xt, w, diag, fixed3, phi, mesh, phys, opts, cont, fric, work, sysd, ccd):
    """The Newton iterations of ImplicitEuler.step from its first guess X (potential phi):
    (status, why a solve was refused, X, iterations, energy, converged, psd, u_count,
    factorisations, factorisations refused). energy: the elastic energy at X when status
    is DONE, else the energy where it failed (integrator.LOOP_FAILURES says why)."""
    iterations, tol, exact, tail = opts[0], opts[1], opts[2], opts[3]
    mass, fixed = mesh[7], work[2]
    blocks = work[3]
    with_blocks = cont[0].shape[0] > 0 or fric[0].shape[0] > 0
    u_idx, u_val = work[4], work[5]
    empty = np.zeros((0, 0))
    lr = (empty, empty, empty)
    lr_valid = False
    psd = not exact
    u_count = 0
    step_max = np.inf
    have_ahead, ahead_whole = False, False
    ahead_e, ahead_g = 0.0, X
    chord, age = False, 0
    converged = True
    slope, dx_max, alpha = 0.0, 0.0, 1.0
    e = 0.0
    Xn, phin, en, gn, whole = X, phi, 0.0, X, False
    it = 0
    capped = True
    factors = refused = 0
    stopped = False
    for it in range(1, iterations + 1):
        psd = not (exact or step_max < tail)
        chord = chord and psd
        if have_ahead and (ahead_whole or chord):
            e, grad = ahead_e, ahead_g
        else:
            e, grad, u_count = energy_and_gradient(X, not chord, psd, u_count, mesh, phys, opts, cont, fric, work)
        g, bound = newton_residual(X, Xt, grad, w, mass, fixed)
        if bound < tol:
            it -= 1
            capped = False
            break
        searched = False
        if chord:
            dx, lin, lr, lr_valid = _apply_system(-g, u_count, u_idx, u_val, lr, lr_valid, sysd)
            if lin == LIN_OK:
                finite, slope, dx_max = descent_slope(g, dx)
                if finite and slope < 0.0:
                    free = _free_fraction(X, dx.reshape(-1, 3), mesh, ccd)
                    if free >= BLOCKED_BELOW:
                        nxt = _chord_next(dx_max, age + 1, psd, opts)
                        searched, alpha, Xn, phin, en, gn, whole, psd, u_count = _line_search(
                            X, dx.reshape(-1, 3), dx_max, slope, phi, Xt, w, psd, u_count, nxt, mesh, phys,
                            opts, cont, fric, work, free)
            if not searched:                # the stale factor gave no decrease: a fresh step
                chord = False
                e, grad, u_count = energy_and_gradient(X, True, psd, u_count, mesh, phys, opts, cont, fric, work)
                g, bound = newton_residual(X, Xt, grad, w, mass, fixed)
        if not searched:
            for true_gradient in (False, True):
                if true_gradient:
                    psd = not (exact or step_max < tail)
                    e, grad, u_count = energy_and_gradient(X, True, psd, u_count, mesh, phys, opts, cont, fric, work)
                    grad = grad + unfloored_bending_gradient(X, mesh, phys, work)
                    g, bound = newton_residual(X, Xt, grad, w, mass, fixed)
                # _newton_step: the Hessian last assembled, the projected one if that is refused
                dx, lin, lr, lr_valid = _newton_solve(g, diag, blocks, with_blocks, fixed3, u_count, lr, work, sysd)
                factors += 1
                refused += lin == LIN_NOT_FINITE or lin == LIN_NOT_PD
                if lin != LIN_OK:
                    if psd:
                        return SOLVE_FAILED, lin, X, it, e, False, psd, u_count, factors, refused
                    psd = True
                    _, _, u_count = energy_and_gradient(X, True, psd, u_count, mesh, phys, opts, cont, fric, work)
                    dx, lin, lr, lr_valid = _newton_solve(g, diag, blocks, with_blocks, fixed3, u_count, lr, work,
                                                          sysd)
                    factors += 1
                    refused += lin == LIN_NOT_FINITE or lin == LIN_NOT_PD
                    if lin != LIN_OK:
                        return SOLVE_FAILED, lin, X, it, e, False, psd, u_count, factors, refused
                finite, slope, dx_max = descent_slope(g, dx)
                if not finite:
                    return NONFINITE_STEP, LIN_OK, X, it, e, False, psd, u_count, factors, refused
                if slope >= 0.0:
                    break                   # no descent left: converged as far as the PSD model allows
                free = _free_fraction(X, dx.reshape(-1, 3), mesh, ccd)
                if free < BLOCKED_BELOW:
                    stopped = True          # every way down goes through a layer: stay where it is
                    break
                nxt = _chord_next(dx_max, 1, psd, opts)
                searched, alpha, Xn, phin, en, gn, whole, psd, u_count = _line_search(
                    X, dx.reshape(-1, 3), dx_max, slope, phi, Xt, w, psd, u_count, nxt, mesh, phys, opts, cont,
                    fric, work, free)
                if searched:
                    break
            if slope >= 0.0 or stopped:
                capped = False
                break
            if not searched:
                return NO_DECREASE, LIN_OK, X, it, phi, False, psd, u_count, factors, refused
        age = age + 1 if chord else 1
        X, phi = Xn, phin
        have_ahead, ahead_e, ahead_g, ahead_whole = True, en, gn, whole
        step_max = alpha * dx_max
        chord = alpha == 1.0 and _chord_next(step_max, age, psd, opts)
        if step_max < tol:
            capped = False
            break
    if capped:
        converged = False
    if not np.all(np.isfinite(X)):
        return NONFINITE_X, LIN_OK, X, it, phi, False, psd, u_count, factors, refused
    return DONE, LIN_OK, X, it, phi - inertia_energy(X, Xt, mass, w), converged, psd, u_count, factors, refused
