"""Generalised cones fitted to the rulings of a curved region (Sec. 2.5.2).

Blaschke model: an oriented plane n·x + w = 0 is the point (n, w) of the
cylinder u₁²+u₂²+u₃² = 1 in R⁴; the tangent planes of a cone with apex a lie
in the hyperplane n·a + w = 0. The apex best fitting N tangent planes
(one per ruling, n constant along it) minimises Eq. 2.3,

    e(a) = Σ (n_i·a + w_i)²,

a linear least-squares problem. A cylinder has its apex at infinity; it is
recognised on the homogeneous form of the same problem (blaschke_apex).

Segmentation (Algorithms 2–3): fit all rulings; while the error exceeds
ε_Blaschke drop the end ruling (first or last) whose plane is farther from
the apex; recurse on the dropped runs at either end. The error compared with
ε_Blaschke (a length, 0.5 % of L_paper) is the RMS plane–apex distance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from paper_ros.geometry.pattern2d import pairwise_sum

FAR = 10.0   # an apex farther than FAR × the rulings' extent is at infinity (a cylinder)


@dataclass
class ConeFit:
    apex: np.ndarray | None      # (3,) or None at infinity (a cylinder)
    axis: np.ndarray | None      # (3,) direction of the rulings of a cylinder
    error: float                 # RMS distance of the tangent planes to the apex (m)
    contributions: np.ndarray    # (N,) squared distances (n_i·a + w_i)²


def blaschke_apex(normals: np.ndarray, w: np.ndarray, extent: float | None = None,
                  centre: np.ndarray | None = None) -> ConeFit:
    """Apex of the tangent planes n_i·x + w_i = 0 (Eq. 2.3), possibly at infinity.

    A cylinder's planes share no finite point (all contain the axis direction),
    so first the homogeneous problem min Σ (n_i·a + w_i a₀)² over unit (a, a₀)
    — planes taken about ``centre``, offsets scaled by ``extent`` — decides
    where the apex is: a₀ ≈ 0 (apex farther than FAR × extent) means a
    cylinder with axis a. A finite apex is then the least-squares solution of
    Eq. 2.3 proper. The error is the RMS plane–apex distance (for a cylinder,
    the planes' tilt from the axis times extent)."""
    N = np.ascontiguousarray(normals, float).reshape(-1, 3)
    w = np.ascontiguousarray(w, float).reshape(-1)
    c = np.zeros(3) if centre is None else np.ascontiguousarray(centre, float)
    L = 1.0 if extent is None else float(extent)
    cyl, v, res = _blaschke(N, w, c, L)
    err = float(np.sqrt(res.mean()))
    return ConeFit(None, v, err, res) if cyl else ConeFit(v, None, err, res)


@numba.njit(cache=True)
def _blaschke(N, w, c, L):
    """blaschke_apex's arithmetic: (is a cylinder, its axis or the apex, the
    squared distances (N,)). The homogeneous problem's solution is the last
    right singular vector of [N | (w + N·c)/L]."""
    M = np.empty((N.shape[0], 4))
    M[:, :3] = N
    M[:, 3] = (w + N @ c) / L
    _, _, Vt = np.linalg.svd(M)
    a, a0 = Vt[-1, :3].copy(), Vt[-1, 3]
    na = np.sqrt(a @ a)
    if abs(a0) * FAR <= na and w.shape[0] >= 2:
        axis = a / na
        r = N @ axis * L
        return True, axis, r * r
    apex = np.linalg.lstsq(N, -w)[0]
    r = N @ apex + w
    return False, apex, r * r


def planes_of(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """w_i so that the plane through points[i] with normal normals[i] is n·x + w = 0."""
    return -np.einsum("ij,ij->i", normals, points)


def segment(normals: np.ndarray, w: np.ndarray, eps: float, points: np.ndarray | None = None,
            extent: float | None = None) -> list:
    """Algorithms 2–3: [(i_first, i_last, ConeFit), ...] covering 0 … N−1 in
    order (ConeFit None for a lone ruling). ``points`` (N, 3) on the rulings and
    ``extent`` let far apices count as cylinders (blaschke_apex): each run is
    fitted about the mean of its points. One numba call (_segments)."""
    N = np.ascontiguousarray(normals, float).reshape(-1, 3)
    w = np.ascontiguousarray(w, float).reshape(-1)
    P = np.zeros((0, 3)) if points is None else np.ascontiguousarray(points, float).reshape(-1, 3)
    L = 1.0 if extent is None else float(extent)
    first, last, fitted, cyl, vec, err, res = _segments(N, w, P, L, float(eps))
    out = []
    for k in range(len(first)):
        i0, i1 = int(first[k]), int(last[k])
        if not fitted[k]:
            out.append((i0, i1, None))
            continue
        v, r = vec[k].copy(), res[i0:i1 + 1].copy()
        out.append((i0, i1, ConeFit(None, v, float(err[k]), r) if cyl[k] else ConeFit(v, None, float(err[k]), r)))
    return out


@numba.njit(cache=True)
def row_mean(P, i0, i1):
    """Mean of rows i0 … i1 of P (k, 3), added one after the other as ndarray.mean(axis=0)
    adds them: the same bits."""
    c = np.zeros(3)
    for i in range(i0, i1 + 1):
        for a in range(3):
            c[a] += P[i, a]
    return c / (i1 - i0 + 1)


@numba.njit(cache=True)
def _fit_run(N, w, P, L, i0, i1, res):
    """blaschke_apex of rulings i0 … i1 about the mean of their points (origin when P is
    empty); writes the squared distances into res[i0:i1+1]. Returns (is a cylinder,
    axis or apex, RMS error)."""
    n = i1 - i0 + 1
    c = row_mean(P, i0, i1) if P.shape[0] > 0 else np.zeros(3)
    cyl, v, r = _blaschke(np.ascontiguousarray(N[i0:i1 + 1]), np.ascontiguousarray(w[i0:i1 + 1]), c, L)
    res[i0:i1 + 1] = r
    return cyl, v, np.sqrt(pairwise_sum(res, i0, n) / n)


@numba.njit(cache=True)
def _segments(N, w, P, L, eps):
    """Algorithms 2–3 over rulings 0 … M−1: fit a run; while its error exceeds eps drop
    the end ruling whose plane lies farther from the apex; the dropped runs at either
    end are segmented in turn (a stack, not recursion: each run's segmentation is its
    own, so the order they are taken in does not matter). Returns the segments sorted
    by first ruling: first, last, fitted (False: a lone ruling), is a cylinder, axis or
    apex (S, 3), error (S,), and the squared distances of every ruling (M,)."""
    M = w.shape[0]
    res = np.zeros(M)
    first = np.empty(M, np.int64)
    last = np.empty(M, np.int64)
    fitted = np.zeros(M, np.bool_)
    cyl = np.zeros(M, np.bool_)
    vec = np.zeros((M, 3))
    err = np.zeros(M)
    S = 0
    stack = [(0, M - 1)]
    while len(stack):
        i0, i1 = stack.pop()
        i_f, i_b = i0, i1
        is_cyl, v, e = _fit_run(N, w, P, L, i_f, i_b, res)
        while e > eps and i_b - i_f >= 2:
            if res[i_f] > res[i_b]:
                i_f += 1
            else:
                i_b -= 1
            is_cyl, v, e = _fit_run(N, w, P, L, i_f, i_b, res)
        first[S], last[S], fitted[S], cyl[S], vec[S], err[S] = i_f, i_b, True, is_cyl, v, e
        S += 1
        if i_f > i0:
            if i_f - 1 > i0:
                stack.append((i0, i_f - 1))
            else:
                first[S], last[S] = i0, i0
                S += 1
        if i_b < i1:
            if i1 > i_b + 1:
                stack.append((i_b + 1, i1))
            else:
                first[S], last[S] = i1, i1
                S += 1
    o = np.argsort(first[:S])
    return first[o], last[o], fitted[o], cyl[o], vec[o], err[o], res


def pattern_apex(fit: ConeFit, xa: np.ndarray, xb: np.ndarray, ua: np.ndarray, ub: np.ndarray):
    """Image in the pattern of the apex projected on the ruling (xa, xb) ↔ (ua, ub):
    the point at the same ruling coordinate (isometry keeps it). Returns
    ('point', ā) or ('direction', pattern direction of the ruling) for a cylinder."""
    if fit.apex is None:
        d = ub - ua
        return "direction", d / np.linalg.norm(d)
    e = xb - xa
    t = float((fit.apex - xa) @ e / (e @ e))
    return "point", ua + t * (ub - ua)
