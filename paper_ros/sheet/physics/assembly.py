"""Energy, gradient and Hessian of the whole sheet (numba), and the sparse
pattern they are scattered into.

Terms: stretching of every triangle (stretching.py), bending of every hinge
(bending.py), gravity, and the table: a smooth log barrier on the height
d = z − z_table of each vertex (Li et al. 2020, IPC),

    b(d) = −κ (d − d̂)² log(d / d̂)  for 0 < d < d̂,  0 above,

C² and infinite at contact, so Newton never chatters between touching and
not touching, and the line search keeps every vertex above the table
(d̂ = contact thickness, κ = contact stiffness). The Hessian is produced either as
the values of a fixed COO list (9×9 per triangle, 12×12 per hinge, 1 per vertex
diagonal entry; the tests' reference layout), or summed straight into the 3×3
blocks of sparse_ldl.py's upper block matrix (``blk``: each element block's
offset there, −1 for the lower copies), which the solver uses: a Newton
iteration costs no sparse-structure work.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.sheet.contact.barrier import log_barrier
from paper_ros.sheet.physics.bending import dihedral_gradient_into, hinge_hessian
from paper_ros.sheet.physics.stretching import triangle_energy_gradient_at, triangle_hessian_at


def coo_pattern(F: np.ndarray, hinges: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column of every COO value assemble() writes, in its order."""
    rows, cols = [], []
    for blocks, size in ((F, 3), (hinges, 4)):
        if not len(blocks):
            continue
        dof = (3 * blocks[:, :, None] + np.arange(3)[None, None, :]).reshape(len(blocks), 3 * size)
        rows.append(np.repeat(dof, 3 * size, axis=1).ravel())
        cols.append(np.tile(dof, (1, 3 * size)).ravel())
    d = np.arange(3 * n)
    rows.append(d)
    cols.append(d)
    return np.concatenate(rows), np.concatenate(cols)



@njit(cache=True)
def assemble(X, F, G, area, mu, lam, hinges, kh, rest, wing, mass, gravity, table_on, ztable, dhat, kc, psd,
             want_hessian, vals, held, blk):
    """Total energy, gradient (n, 3) and (if want_hessian) the Hessian into vals: the COO
    values when blk is empty, else summed into the block matrix vals (flat, zeroed here)
    at blk's offsets (element_blocks: 9 per triangle, 16 per hinge, then each vertex's
    diagonal block).

    The hot path of the solver: no temporaries per element. Bending uses the
    Gauss–Newton Hessian; psd selects the projected or exact stretching
    Hessian (exact_hinge_hessians() gives the exact bending part). held (V,)
    bool: vertices a handle places; the table barrier ignores them (a finger
    may press the sheet onto the table).
    """
    n = X.shape[0]
    grad = np.zeros((n, 3))
    energy = 0.0
    pos = 0
    blocks = blk.shape[0] > 0
    if want_hessian and blocks:
        vals[:] = 0.0
    hb = 9 * F.shape[0]                     # blk: the hinges' blocks from here, the vertices' after them
    vb = hb + 16 * hinges.shape[0]
    x3 = np.empty((3, 3))
    g3 = np.empty((3, 3))
    H9 = np.empty((9, 9))
    f0, f1 = np.empty(3), np.empty(3)
    M = np.empty((4, 3, 3))
    need = np.ones(9, np.bool_)             # the triangle's blocks to form: all for COO, blk's upper ones
    for t in range(F.shape[0]):
        for a in range(3):
            for i in range(3):
                x3[a, i] = X[F[t, a], i]
        energy += triangle_energy_gradient_at(x3, G, t, area[t], mu, lam, g3)
        for a in range(3):
            for i in range(3):
                grad[F[t, a], i] += g3[a, i]
        if want_hessian:
            if blocks:
                for q in range(9):
                    need[q] = blk[9 * t + q] >= 0
            triangle_hessian_at(x3, G, t, area[t], mu, lam, psd, H9, f0, f1, M, need)
            if blocks:
                for a in range(3):
                    for b in range(3):
                        o = blk[9 * t + 3 * a + b]
                        if o < 0:
                            continue
                        for i in range(3):
                            for j in range(3):
                                vals[o + 3 * i + j] += H9[3 * a + i, 3 * b + j]
            else:
                for i in range(9):
                    for j in range(9):
                        vals[pos] = H9[i, j]
                        pos += 1
    x4 = np.empty((4, 3))
    g12 = np.empty(12)
    for h in range(hinges.shape[0]):
        for a in range(4):
            for i in range(3):
                x4[a, i] = X[hinges[h, a], i]
        theta = dihedral_gradient_into(x4, g12, wing[h, 0], wing[h, 1])
        d = theta - rest[h]
        k = kh[h]
        energy += k * d * d
        for a in range(4):
            for i in range(3):
                grad[hinges[h, a], i] += 2.0 * k * d * g12[3 * a + i]
        if want_hessian and blocks:
            for a in range(4):
                for b in range(4):
                    o = blk[hb + 16 * h + 4 * a + b]
                    if o < 0:
                        continue
                    for i in range(3):
                        gi = 2.0 * k * g12[3 * a + i]
                        for j in range(3):
                            vals[o + 3 * i + j] += gi * g12[3 * b + j]
        elif want_hessian:
            for i in range(12):
                gi = 2.0 * k * g12[i]
                for j in range(12):
                    vals[pos] = gi * g12[j]
                    pos += 1
    for i in range(n):
        energy -= mass[i] * gravity * X[i, 2]
        grad[i, 2] -= mass[i] * gravity
        hess = 0.0
        if table_on and not held[i]:
            b, db, ddb = log_barrier(X[i, 2] - ztable, dhat, kc)
            energy += b
            grad[i, 2] += db
            hess = ddb
        if want_hessian and blocks:
            vals[blk[vb + i] + 8] += hess      # entry (z, z) of the vertex's diagonal block
        elif want_hessian:
            vals[pos] = 0.0
            vals[pos + 1] = 0.0
            vals[pos + 2] = hess
            pos += 3
    return energy, grad


NO_BLOCKS = np.zeros(0, np.int64)     # assemble's blk for the COO values


@njit(cache=True)
def exact_hinge_hessians(X, hinges, kh, rest):
    """(H, 12, 12) exact bending Hessians (hyper-dual), for checks; slow to compile."""
    out = np.empty((hinges.shape[0], 12, 12))
    x4 = np.empty((4, 3))
    for h in range(hinges.shape[0]):
        for a in range(4):
            for i in range(3):
                x4[a, i] = X[hinges[h, a], i]
        out[h] = hinge_hessian(x4, kh[h], rest[h], False)
    return out
