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

import numba
import numpy as np

from paper_ros.sheet.geometric.structure import Structure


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
    compressed (Fig. 2.5). Returns the number of flips; sg.flat_tris is edited.
    Each round flips the first admissible edge in flat_edges' order (_first_flip)."""
    flips = 0
    locked = np.array(sorted(sg.sharp | sg.creases), np.int64).reshape(-1, 2)
    uv, x = np.ascontiguousarray(sg.uv, float), np.ascontiguousarray(sg.x, float)
    lab = np.ascontiguousarray(labels, np.int64)
    for _ in range(max_flips):
        E = sg.flat_edges()
        if not len(E):
            break
        T = sg.flat_tris
        k, n0, n1 = _first_flip(np.ascontiguousarray(E, np.int64), np.ascontiguousarray(T, np.int64), uv, x, lab,
                                locked, float(eps_c))
        if k < 0:
            break
        t0, t1 = int(E[k, 2]), int(E[k, 3])
        T[t0], T[t1] = n0, n1
        sg.touch_flat()
        flips += 1
    return flips


@numba.njit(cache=True)
def _first_flip(E, T, uv, x, labels, locked, eps_c):
    """The first row k of E = [a, b, t0, t1] whose edge is compressed (c_e > ε_c), lies
    inside one flat region, is no sharp edge or crease (``locked``, sorted pairs), and
    whose other diagonal c–d is not compressed and cuts a–b (a convex quad): (k, the
    two new triangles ccw). k = −1: none. The Python rule's arithmetic, bit for bit
    (its reference: tests/reference/test_sheet_kernels.py, _flip_edges_reference)."""
    none = np.zeros(3, np.int64)
    for k in range(E.shape[0]):
        a, b, t0, t1 = E[k, 0], E[k, 1], E[k, 2], E[k, 3]
        if not _compression_of_nb(uv, x, a, b) > eps_c:
            continue
        if labels[t0] != labels[t1]:
            continue
        lo, hi = min(a, b), max(a, b)
        held = False
        for i in range(locked.shape[0]):
            if locked[i, 0] == lo and locked[i, 1] == hi:
                held = True
        if held:
            continue
        c = d = -1
        for j in range(3):
            if c < 0 and T[t0, j] != a and T[t0, j] != b:
                c = T[t0, j]
            if d < 0 and T[t1, j] != a and T[t1, j] != b:
                d = T[t1, j]
        if _compression_of_nb(uv, x, c, d) > eps_c:
            continue
        if _orient_nb(uv, c, d, a) * _orient_nb(uv, c, d, b) >= 0:
            continue                              # not a convex quad in the pattern
        ok0, n0 = _tri_ccw_nb(uv, c, d, a)
        ok1, n1 = _tri_ccw_nb(uv, d, c, b)
        if not ok0 or not ok1:
            continue
        return k, n0, n1
    return -1, none, none


@numba.njit(cache=True)
def _compression_of_nb(uv, x, a, b):
    u0, u1 = uv[b, 0] - uv[a, 0], uv[b, 1] - uv[a, 1]
    x0, x1, x2 = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1], x[b, 2] - x[a, 2]
    rest = np.sqrt(u0 * u0 + u1 * u1)
    return (rest - np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)) / rest


@numba.njit(cache=True)
def _orient_nb(uv, a, b, c):
    return np.sign((uv[b, 0] - uv[a, 0]) * (uv[c, 1] - uv[a, 1]) - (uv[b, 1] - uv[a, 1]) * (uv[c, 0] - uv[a, 0]))


@numba.njit(cache=True)
def _tri_ccw_nb(uv, i, j, k):
    d = (uv[j, 0] - uv[i, 0]) * (uv[k, 1] - uv[i, 1]) - (uv[j, 1] - uv[i, 1]) * (uv[k, 0] - uv[i, 0])
    out = np.empty(3, np.int64)
    out[0], out[1], out[2] = i, j, k
    if abs(d) < 1e-12:
        return False, out
    if not d > 0:
        out[1], out[2] = k, j
    return True, out

