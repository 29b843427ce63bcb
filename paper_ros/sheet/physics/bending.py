"""Discrete-shell bending (Grinspun et al. 2003), per hinge, in numba.

For a hinge (a, b, c, d) — edge a→b, c opposite in triangle (a, b, c), d
opposite in (b, a, d) — with signed dihedral angle θ (0 when flat):

    E = k_e (θ − θ̄)²,   k_e = k_b / (1 + d_e) · ‖ē‖² / (Ā₁ + Ā₂)

the (θ−θ̄)² ‖ē‖/h̄_e form of Grinspun et al. (h̄_e a third of the mean rest
height across the edge; Tamstorf & Grinspun 2013), with the constant chosen
so that a cylinder of curvature κ on an equilateral mesh stores the plate
energy ½ k_b κ² per unit area (summing the three edge directions gives
3/2 · c κ², hence c = k_b/3 on the 3‖ē‖²/(Ā₁+Ā₂) weight). θ̄ and the damage
d_e are the plasticity hooks of Sec. 2.3.3 (Eq. 2.1–2.2).

Gradient: the closed form of the dihedral angle's gradient (Bridson, Marino
& Fedkiw 2003). Hessian: exact via hyper-dual numbers (``hinge_hessian``),
or the Gauss–Newton approximation 2 k_e ∇θ ∇θᵀ (``psd=True``), PSD and what
the Newton solver uses.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from paper_ros.geometry import hyperdual as hd
from paper_ros.geometry.vec3 import cross3

# A wing whose area is under H_MIN of its pattern area is a triangle squashed flat in 3D
# (area strain below −99.9 %): its normal, so θ, is undefined and ∇θ ~ 1/height blew the
# Newton matrix up past what a Cholesky survives (entries of 1e22, crumple_tear seed 3).
# The gradient takes that area as its floor (``wing_floors``); every sound
# triangle is above it, and there nothing changes. The floor is relative to the wing's own
# pattern area: S_P's curved regions hold long slivers (height 0.2 % of a 12 cm ruling).
H_MIN = 1e-3


@njit(cache=True)
def dihedral(xa, xb, xc, xd):
    """Signed dihedral angle at edge a→b between triangles (a,b,c) and (b,a,d)."""
    e = xb - xa
    n1 = cross3(e, xc - xa)
    n2 = cross3(xd - xa, e)
    le = np.sqrt(e @ e)
    s = (cross3(n1, n2) @ e) / le
    return np.arctan2(s, n1 @ n2)


@njit(cache=True)
def dihedrals(X, hinges):
    """Signed dihedral angle of every hinge (H,)."""
    out = np.empty(len(hinges))
    for k in range(len(hinges)):
        out[k] = dihedral(X[hinges[k, 0]], X[hinges[k, 1]], X[hinges[k, 2]], X[hinges[k, 3]])
    return out


@njit(cache=True)
def dihedral_gradient(xa, xb, xc, xd):
    """(θ, ∇θ) with ∇θ as (4, 3): rows for a, b, c, d (BMF03 closed form)."""
    e = xb - xa
    le = np.sqrt(e @ e)
    n1 = cross3(e, xc - xa)
    n2 = cross3(xd - xa, e)
    n1sq = n1 @ n1
    n2sq = n2 @ n2
    s = (cross3(n1, n2) @ e) / le
    theta = np.arctan2(s, n1 @ n2)
    g = np.zeros((4, 3))
    g[2] = -le / n1sq * n1
    g[3] = -le / n2sq * n2
    ehat = e / le
    # Projections of the opposite vertices on the edge direction.
    tc_a = (xc - xa) @ ehat
    tc_b = (xb - xc) @ ehat
    td_a = (xd - xa) @ ehat
    td_b = (xb - xd) @ ehat
    g[0] = (tc_b / le) * (le / n1sq) * n1 + (td_b / le) * (le / n2sq) * n2
    g[1] = (tc_a / le) * (le / n1sq) * n1 + (td_a / le) * (le / n2sq) * n2
    return theta, g


@njit(cache=True)
def wing_floors(P, hinges):
    """(H, 2): (H_MIN · 2Ā)² of each hinge's two wings (a, b, c) and (b, a, d), Ā the
    pattern area: the least |n|² dihedral_gradient_into divides by."""
    out = np.empty((hinges.shape[0], 2))
    for h in range(hinges.shape[0]):
        pa, pb = P[hinges[h, 0]], P[hinges[h, 1]]
        e = pb - pa
        for w in range(2):
            q = P[hinges[h, 2 + w]] - pa
            out[h, w] = (H_MIN * (e[0] * q[1] - e[1] * q[0])) ** 2
    return out


@njit(cache=True)
def dihedral_gradient_into(x4, g, floor1=0.0, floor2=0.0):
    """θ, with ∇θ written into g (12,) (same closed form as dihedral_gradient);
    |n1|², |n2|² taken as at least floor1, floor2 (``wing_floors``)."""
    ax, ay, az = x4[0, 0], x4[0, 1], x4[0, 2]
    ex, ey, ez = x4[1, 0] - ax, x4[1, 1] - ay, x4[1, 2] - az
    cx, cy, cz = x4[2, 0] - ax, x4[2, 1] - ay, x4[2, 2] - az
    dx, dy, dz = x4[3, 0] - ax, x4[3, 1] - ay, x4[3, 2] - az
    # n1 = e × c, n2 = d × e
    n1x, n1y, n1z = ey * cz - ez * cy, ez * cx - ex * cz, ex * cy - ey * cx
    n2x, n2y, n2z = dy * ez - dz * ey, dz * ex - dx * ez, dx * ey - dy * ex
    le = np.sqrt(ex * ex + ey * ey + ez * ez)
    n1sq = max(n1x * n1x + n1y * n1y + n1z * n1z, floor1)
    n2sq = max(n2x * n2x + n2y * n2y + n2z * n2z, floor2)
    mx, my, mz = n1y * n2z - n1z * n2y, n1z * n2x - n1x * n2z, n1x * n2y - n1y * n2x
    theta = np.arctan2((mx * ex + my * ey + mz * ez) / le, n1x * n2x + n1y * n2y + n1z * n2z)
    ux, uy, uz = ex / le, ey / le, ez / le
    tc_a = cx * ux + cy * uy + cz * uz
    td_a = dx * ux + dy * uy + dz * uz
    tc_b = le - tc_a
    td_b = le - td_a
    k1 = 1.0 / n1sq
    k2 = 1.0 / n2sq
    g[6], g[7], g[8] = -le * k1 * n1x, -le * k1 * n1y, -le * k1 * n1z
    g[9], g[10], g[11] = -le * k2 * n2x, -le * k2 * n2y, -le * k2 * n2z
    g[0] = tc_b * k1 * n1x + td_b * k2 * n2x
    g[1] = tc_b * k1 * n1y + td_b * k2 * n2y
    g[2] = tc_b * k1 * n1z + td_b * k2 * n2z
    g[3] = tc_a * k1 * n1x + td_a * k2 * n2x
    g[4] = tc_a * k1 * n1y + td_a * k2 * n2y
    g[5] = tc_a * k1 * n1z + td_a * k2 * n2z
    return theta


@njit(cache=True)
def hinge_stiffnesses(P, hinges, kb):
    """k_e = kb · ‖ē‖²/(Ā₁+Ā₂) of every hinge (a, b, c, d; edge a–b) from the pattern P (n, 2)."""
    out = np.empty(hinges.shape[0])
    for h in range(hinges.shape[0]):
        pa, pb, pc, pd = P[hinges[h, 0]], P[hinges[h, 1]], P[hinges[h, 2]], P[hinges[h, 3]]
        e = pb - pa
        a1 = 0.5 * abs(e[0] * (pc - pa)[1] - e[1] * (pc - pa)[0])
        a2 = 0.5 * abs(e[0] * (pd - pa)[1] - e[1] * (pd - pa)[0])
        out[h] = kb * (e @ e) / (a1 + a2)
    return out


@njit(cache=True)
def hinge_energy(x4, k, rest):
    """E for one hinge; x4 (4, 3) positions of a, b, c, d."""
    t = dihedral(x4[0], x4[1], x4[2], x4[3])
    return k * (t - rest) ** 2


@njit(cache=True)
def hinge_gradient(x4, k, rest):
    """∂E/∂x as (4, 3)."""
    t, g = dihedral_gradient(x4[0], x4[1], x4[2], x4[3])
    return 2.0 * k * (t - rest) * g


@njit(cache=True)
def hinge_hessian(x4, k, rest, psd):
    """∂²E/∂x² as (12, 12): exact (hyper-dual) or Gauss–Newton when psd."""
    if psd:
        t, g = dihedral_gradient(x4[0], x4[1], x4[2], x4[3])
        gf = g.reshape(12)
        return 2.0 * k * np.outer(gf, gf)
    v = hd.variables(x4.reshape(12))
    xa = (v[0], v[1], v[2])
    xb = (v[3], v[4], v[5])
    xc = (v[6], v[7], v[8])
    xd = (v[9], v[10], v[11])
    e = hd.vsub(xb, xa)
    n1 = hd.cross(e, hd.vsub(xc, xa))
    n2 = hd.cross(hd.vsub(xd, xa), e)
    le = hd.sqrt(hd.dot(e, e))
    s_num = hd.dot(hd.cross(n1, n2), e)
    # s = s_num / le: atan2(s, c) = atan2(s_num, c · le) since le > 0.
    theta = hd.atan2(s_num, hd.mul(hd.dot(n1, n2), le))
    d = theta[0] - rest
    return 2.0 * k * (np.outer(theta[1], theta[1]) + d * theta[2])
