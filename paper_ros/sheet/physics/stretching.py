"""Membrane stretching: St. Venant–Kirchhoff on each triangle against its
pattern (Green strain, Sec. 1.2.1 / 2.3.1), in numba.

For a triangle with pattern edge matrix D_m (2×2) and rest area A₀, world
edge matrix D_s = [x₁−x₀, x₂−x₀] (3×2): F = D_s D_m⁻¹, E = ½(FᵀF − I),

    W = A₀ (μ tr(E²) + ½ λ tr(E)²),   P = ∂ψ/∂F = F S,  S = 2μE + λ tr(E) I,

with plane-stress membrane constants μ = k_s / (2(1+ν)), λ = k_s ν / (1−ν²)
(k_s = E t, N/m). ∂W/∂x_a = A₀ Σ_j P_{:,j} G_{a,j} where G = [−1 −1; 1 0; 0 1] D_m⁻¹.
The Hessian is exact; with ``psd`` the geometric-stiffness term uses the
positive part of S, which makes it positive semi-definite (the material part
2μ‖dE‖² + λ tr(dE)² always is) — what the Newton solver uses under
compression, where the exact StVK Hessian is indefinite.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rest_data(p0, p1, p2):
    """(G (3, 2), A₀) from pattern positions: G = B D_m⁻¹, B = [−1 −1; 1 0; 0 1]."""
    a, b = p1[0] - p0[0], p2[0] - p0[0]          # D_m = [[a, b], [c, d]]
    c, d = p1[1] - p0[1], p2[1] - p0[1]
    area = 0.5 * abs(a * d - b * c)
    i00, i01, i10, i11 = _inverse_2x2(a, b, c, d)
    # The product as BLAS's gemm sums it, from a +0 accumulator (the signs of zeros too)
    G = np.empty((3, 2))
    for r, (b0, b1) in enumerate(((-1.0, -1.0), (1.0, 0.0), (0.0, 1.0))):
        G[r, 0] = (0.0 + b0 * i00) + b1 * i10
        G[r, 1] = (0.0 + b0 * i01) + b1 * i11
    return G, area


@njit(cache=True)
def _inverse_2x2(a, b, c, d):
    """[[a, b], [c, d]]⁻¹ as LAPACK's getrf + getri form it (LU with partial pivoting,
    the inverse of U, then L's elimination undone), in the same operations: the same
    bits as np.linalg.inv (checked on 2·10⁵ random matrices and every triangle of the
    scenarios), without its workspace and LAPACK calls (~0.8 µs a triangle)."""
    swap = abs(c) > abs(a)
    if swap:
        a, b, c, d = c, d, a, b
    if a == 0.0:
        raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
    u11i = 1.0 / a
    l21 = c * u11i
    u22 = d - l21 * b
    if u22 == 0.0:
        raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
    u22i = 1.0 / u22
    u12i = (u11i * b) * (-u22i)
    i00, i01, i10, i11 = u11i + (-l21) * u12i, u12i, (-l21) * u22i, u22i
    if swap:                                     # getri's column interchange
        i00, i01, i10, i11 = i01, i00, i11, i10
    return i00, i01, i10, i11


@njit(cache=True)
def rest_data_all(P, F):
    """rest_data of every triangle: G (T, 3, 2) and A₀ (T,)."""
    G = np.empty((F.shape[0], 3, 2))
    area = np.empty(F.shape[0])
    for t in range(F.shape[0]):
        G[t], area[t] = rest_data(P[F[t, 0]], P[F[t, 1]], P[F[t, 2]])
    return G, area


@njit(cache=True)
def _deformation(x3, G):
    F = np.zeros((3, 2))
    for a in range(3):
        for i in range(3):
            for j in range(2):
                F[i, j] += x3[a, i] * G[a, j]
    return F


@njit(cache=True)
def _green(F):
    E = 0.5 * (F.T @ F)
    E[0, 0] -= 0.5
    E[1, 1] -= 0.5
    return E


@njit(cache=True)
def triangle_energy(x3, G, area, mu, lam):
    E = _green(_deformation(x3, G))
    tr = E[0, 0] + E[1, 1]
    return area * (mu * (E[0, 0] ** 2 + E[1, 1] ** 2 + 2.0 * E[0, 1] ** 2) + 0.5 * lam * tr * tr)


@njit(cache=True)
def triangle_energy_gradient_at(x3, G, t, area, mu, lam, g):
    """W of triangle t, and ∂W/∂x written into g (3, 3), without temporaries: G (T, 3, 2)
    is read in place (a view per triangle costs more than the arithmetic in assemble's loop)."""
    f00 = f01 = f02 = f10 = f11 = f12 = 0.0
    for a in range(3):
        ga0, ga1 = G[t, a, 0], G[t, a, 1]
        f00 += x3[a, 0] * ga0
        f01 += x3[a, 1] * ga0
        f02 += x3[a, 2] * ga0
        f10 += x3[a, 0] * ga1
        f11 += x3[a, 1] * ga1
        f12 += x3[a, 2] * ga1
    e00 = 0.5 * (f00 * f00 + f01 * f01 + f02 * f02 - 1.0)
    e11 = 0.5 * (f10 * f10 + f11 * f11 + f12 * f12 - 1.0)
    e01 = 0.5 * (f00 * f10 + f01 * f11 + f02 * f12)
    tr = e00 + e11
    s00 = 2.0 * mu * e00 + lam * tr
    s11 = 2.0 * mu * e11 + lam * tr
    s01 = 2.0 * mu * e01
    p0 = (f00 * s00 + f10 * s01, f01 * s00 + f11 * s01, f02 * s00 + f12 * s01)
    p1 = (f00 * s01 + f10 * s11, f01 * s01 + f11 * s11, f02 * s01 + f12 * s11)
    for a in range(3):
        for i in range(3):
            g[a, i] = area * (p0[i] * G[t, a, 0] + p1[i] * G[t, a, 1])
    return area * (mu * (e00 * e00 + e11 * e11 + 2.0 * e01 * e01) + 0.5 * lam * tr * tr)


@njit(cache=True)
def triangle_gradient(x3, G, area, mu, lam):
    """∂W/∂x as (3, 3): rows for the three vertices."""
    F = _deformation(x3, G)
    E = _green(F)
    tr = E[0, 0] + E[1, 1]
    S = 2.0 * mu * E
    S[0, 0] += lam * tr
    S[1, 1] += lam * tr
    P = F @ S
    return area * (G @ P.T)


@njit(cache=True)
def _positive_part_2x2(s00, s01, s11):
    """Entries of the positive part of the symmetric 2×2 [[s00, s01], [s01, s11]]."""
    m = 0.5 * (s00 + s11)
    r = np.sqrt(0.25 * (s00 - s11) ** 2 + s01 * s01)
    l1, l2 = m + r, m - r
    if l2 >= 0.0:
        return s00, s01, s11
    if l1 <= 0.0:
        return 0.0, 0.0, 0.0
    if abs(s01) > 1e-300:
        v0, v1 = l1 - s11, s01
    elif s00 >= s11:
        v0, v1 = 1.0, 0.0
    else:
        v0, v1 = 0.0, 1.0
    nv = v0 * v0 + v1 * v1
    return l1 * v0 * v0 / nv, l1 * v0 * v1 / nv, l1 * v1 * v1 / nv


@njit(cache=True)
def triangle_hessian_at(x3, G, t, area, mu, lam, psd, H, f0, f1, M, need):
    """Write ∂²W/∂x² (9, 9) of triangle t into H, vertex-major (x₀x, x₀y, x₀z, x₁x, ...):
    the 3×3 blocks (a, b) with need[3a + b] (the others are left as they are).

    With f_j the columns of F, d²ψ/dF_j dF_l = M_jl + S_jl I, where
    M_00 = (2μ+λ) f₀f₀ᵀ + μ f₁f₁ᵀ,  M_01 = λ f₀f₁ᵀ + μ f₁f₀ᵀ,  M_10 = M_01ᵀ,
    M_11 = μ f₀f₀ᵀ + (2μ+λ) f₁f₁ᵀ (material part, always PSD) and S_jl I the
    geometric part (S replaced by its positive part when psd). G (T, 3, 2) is read
    in place and f₀, f₁ (3,) and M (4, 3, 3) are the caller's scratch: assemble's loop
    allocates nothing.
    """
    for i in range(3):
        f0[i] = 0.0
        f1[i] = 0.0
    for a in range(3):
        for i in range(3):
            f0[i] += x3[a, i] * G[t, a, 0]
            f1[i] += x3[a, i] * G[t, a, 1]
    e00 = 0.5 * (_dot3(f0, f0) - 1.0)
    e11 = 0.5 * (_dot3(f1, f1) - 1.0)
    e01 = 0.5 * _dot3(f0, f1)
    tr = e00 + e11
    s00 = 2.0 * mu * e00 + lam * tr
    s11 = 2.0 * mu * e11 + lam * tr
    s01 = 2.0 * mu * e01
    if psd:
        s00, s01, s11 = _positive_part_2x2(s00, s01, s11)
    c = 2.0 * mu + lam
    # The four 3×3 blocks M_jl do not depend on the vertex pair (a, b): formed once
    # (the same expressions, so the same bits as forming them per pair).
    for i in range(3):
        for k in range(3):
            M[0, i, k] = c * f0[i] * f0[k] + mu * f1[i] * f1[k]
            M[1, i, k] = lam * f0[i] * f1[k] + mu * f1[i] * f0[k]
            M[2, i, k] = mu * f0[i] * f1[k] + lam * f1[i] * f0[k]
            M[3, i, k] = mu * f0[i] * f0[k] + c * f1[i] * f1[k]
    for a in range(3):
        ga0, ga1 = G[t, a, 0], G[t, a, 1]
        for b in range(3):
            if not need[3 * a + b]:
                continue
            gb0, gb1 = G[t, b, 0], G[t, b, 1]
            w00, w01, w10, w11 = ga0 * gb0, ga0 * gb1, ga1 * gb0, ga1 * gb1
            geo = area * (w00 * s00 + (w01 + w10) * s01 + w11 * s11)
            for i in range(3):
                for k in range(3):
                    v = area * (w00 * M[0, i, k] + w01 * M[1, i, k] + w10 * M[2, i, k] + w11 * M[3, i, k])
                    if i == k:
                        v += geo
                    H[3 * a + i, 3 * b + k] = v


@njit(cache=True)
def _dot3(a, b):
    """a·b summed in order, as BLAS's ddot sums three terms (equal bits: checked on 10⁶ pairs)."""
    s = a[0] * b[0]
    s += a[1] * b[1]
    s += a[2] * b[2]
    return s


@njit(cache=True)
def triangle_hessian(x3, G, area, mu, lam, psd):
    """∂²W/∂x² as (9, 9), vertex-major (x₀x, x₀y, x₀z, x₁x, ...)."""
    H = np.empty((9, 9))
    triangle_hessian_at(x3, G.reshape(1, 3, 2), 0, area, mu, lam, psd, H, np.empty(3), np.empty(3),
                        np.empty((4, 3, 3)), np.ones(9, np.bool_))
    return H
