"""Compression of the coarse flat triangles of S_G (Sec. 2.4.1–2.4.2).

* Edge compression c_e = (l̄ − l)/l̄ and the flip rule: an edge between two
  triangles of one flat region is flipped when it is compressed (c_e > ε_c)
  and the other diagonal is not.
* Stretch tensor U = (FᵀF)^½ of each triangle, F = [e0 e1][ē0 ē1]⁻¹ mapping
  pattern edge vectors to 3D ones ([RPC*10]): FᵀF = Ē⁻ᵀ (EᵀE) Ē⁻¹ is the
  pattern-space metric, so its eigenvectors are pattern directions. The
  smallest eigenvalue λ < 1 gives the compression ratio 1 − λ; its
  eigenvector v is the direction of maximal compression and v⊥ the
  direction of minimal compression, along which rulings are laid.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from paper_ros.sheet.structure import Structure, edge_key


def edge_compression(uv: np.ndarray, x: np.ndarray, a, b) -> np.ndarray:
    rest = np.linalg.norm(uv[b] - uv[a], axis=-1)
    return (rest - np.linalg.norm(x[b] - x[a], axis=-1)) / rest


def metric_tensors(uv: np.ndarray, x: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(m, 2, 2) FᵀF of each triangle, in pattern coordinates."""
    Eb = np.stack([uv[T[:, 1]] - uv[T[:, 0]], uv[T[:, 2]] - uv[T[:, 0]]], axis=2)    # (m, 2, 2)
    E3 = np.stack([x[T[:, 1]] - x[T[:, 0]], x[T[:, 2]] - x[T[:, 0]]], axis=2)       # (m, 3, 2)
    gram = np.einsum("mki,mkj->mij", E3, E3)
    inv = np.linalg.inv(Eb)
    return np.einsum("mki,mkl,mlj->mij", inv, gram, inv)


def min_compression_direction(C: np.ndarray) -> np.ndarray:
    """Unit pattern direction v⊥ of minimal compression of a (2, 2) metric tensor."""
    w, vec = np.linalg.eigh(C)
    v = vec[:, 0]
    return np.array([-v[1], v[0]])


def stretch_analysis(uv: np.ndarray, x: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per triangle: compression ratio 1 − λ_min(U) (≤ 0 when not compressed)
    and the unit pattern direction v⊥ of minimal compression. (m,), (m, 2)."""
    T = np.ascontiguousarray(T, np.int64).reshape(-1, 3)
    return _stretch(np.ascontiguousarray(uv, float), np.ascontiguousarray(x, float), T)


@numba.njit(cache=True)
def _stretch(uv, x, T):
    """stretch_analysis per triangle, closed form: C = Ē⁻ᵀ (EᵀE) Ē⁻¹ (2×2, symmetric),
    λ_min(C) = (a+d)/2 − √(((a−d)/2)² + b²), its eigenvector v (the direction of
    maximal compression) and v⊥ = (−v_y, v_x). When C is isotropic any v serves;
    (1, 0) is taken, as LAPACK does. A triangle of zero pattern area has ratio 0."""
    m = T.shape[0]
    ratio = np.empty(m)
    vperp = np.empty((m, 2))
    for k in range(m):
        i, j, l = T[k, 0], T[k, 1], T[k, 2]
        p, r = uv[j, 0] - uv[i, 0], uv[j, 1] - uv[i, 1]          # ē0
        q, s = uv[l, 0] - uv[i, 0], uv[l, 1] - uv[i, 1]          # ē1
        g00 = g01 = g11 = 0.0
        for c in range(3):
            f0, f1 = x[j, c] - x[i, c], x[l, c] - x[i, c]
            g00 += f0 * f0
            g01 += f0 * f1
            g11 += f1 * f1
        det = p * s - q * r
        if det == 0.0:            # a sliver collinear in floating point (crumple_tear's S_G had one):
            ratio[k] = 0.0        # no area to measure, so not compressed (and no room for a ruling)
            vperp[k, 0], vperp[k, 1] = 0.0, -1.0
            continue
        # Ē⁻¹ = [[s, −q], [−r, p]] / det
        i00, i01, i10, i11 = s / det, -q / det, -r / det, p / det
        m00, m01 = g00 * i00 + g01 * i10, g00 * i01 + g01 * i11   # M = G Ē⁻¹
        m10, m11 = g01 * i00 + g11 * i10, g01 * i01 + g11 * i11
        a = i00 * m00 + i10 * m10                                 # C = Ē⁻ᵀ M
        b = i00 * m01 + i10 * m11
        d = i01 * m01 + i11 * m11
        h = 0.5 * (a - d)
        rad = np.sqrt(h * h + b * b)
        lam = 0.5 * (a + d) - rad
        ratio[k] = 1.0 - np.sqrt(max(lam, 0.0))
        # eigenvector of λ_min from the row of C − λI with the larger entries (stable)
        if rad == 0.0:
            vx, vy = 1.0, 0.0
        elif h <= 0.0:            # a <= d: v near the x axis
            vx, vy = rad - h, -b
        else:
            vx, vy = -b, rad + h
        nv = np.sqrt(vx * vx + vy * vy)
        vperp[k, 0], vperp[k, 1] = vy / nv, -vx / nv          # the sign LAPACK gives (eigh)
    return ratio, vperp


def flip_edges(sg: Structure, labels: np.ndarray, eps_c: float, max_flips: int = 64) -> int:
    """Flip compressed edges inside flat regions whose other diagonal is not
    compressed (Fig. 2.5). Returns the number of flips; sg.flat_tris is edited."""
    flips = 0
    locked = sg.sharp | sg.creases
    for _ in range(max_flips):
        E = sg.flat_edges()
        T = sg.flat_tris
        done = False
        hot = edge_compression(sg.uv, sg.x, E[:, 0], E[:, 1]) > eps_c if len(E) else np.zeros(0, bool)
        for a, b, t0, t1 in E[hot].tolist():
            if labels[t0] != labels[t1] or edge_key(a, b) in locked:
                continue
            c = next(v for v in T[t0].tolist() if v not in (a, b))
            d = next(v for v in T[t1].tolist() if v not in (a, b))
            if _compression_of(sg.uv, sg.x, c, d) > eps_c:
                continue
            if _orient(sg.uv, c, d, a) * _orient(sg.uv, c, d, b) >= 0:
                continue  # not a convex quad in the pattern
            n0, n1 = _tri_ccw(sg.uv, (c, d, a)), _tri_ccw(sg.uv, (d, c, b))
            if n0 is None or n1 is None:
                continue
            T[t0], T[t1] = n0, n1
            sg.touch_flat()
            flips += 1
            done = True
            break
        if not done:
            break
    return flips


def _compression_of(uv: np.ndarray, x: np.ndarray, a: int, b: int) -> float:
    """edge_compression of one edge, in floats (the same sums: norm adds the squares in order)."""
    u0, u1 = uv[b, 0] - uv[a, 0], uv[b, 1] - uv[a, 1]
    x0, x1, x2 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    rest = math.sqrt(u0 * u0 + u1 * u1)
    return (rest - math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)) / rest


def _orient(uv, a, b, c) -> float:
    u, v = uv[b] - uv[a], uv[c] - uv[a]
    return float(np.sign(u[0] * v[1] - u[1] * v[0]))


def _tri_ccw(uv, tri, min_area=1e-12):
    a, b, c = (uv[i] for i in tri)
    d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    if abs(d) < min_area:
        return None
    return tri if d > 0 else (tri[0], tri[2], tri[1])
