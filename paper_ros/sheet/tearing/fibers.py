"""Fibre texture and detailed tear paths (Sec. 3.2.2, 3.3.4).

T_fibers: a seeded 2D gradient (Perlin) noise over the pattern, a few
octaves, mapped to [0, 1]: the fibres' resistance at each pixel. Between two
coarse tear tips s_t → s_{t+1}, a Gaussian stress field G_t centred on the
segment is blended in, ν = (1 − p)·T_fibers + p·G_t (Eq. 3.2), and the path
walks from pixel to pixel, always to the neighbour with the largest ν among
those that make an angle < π/2 with the direction to s_{t+1} (Fig. 3.8) —
and, so that it never goes backward, not against s_t → s_{t+1} either —
until it reaches s_{t+1}'s pixel.
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.geometry.pattern2d import cross2, segments_cross

SAME_POINT = 1e-6     # m: a detailed path coming back this close to a point is back at it
LOOP_WINDOW = 64      # points: a step's detail is checked for loops against this much of the path before it


@numba.njit(cache=True)
def _fade(t):
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


@numba.njit(cache=True)
def perlin(u, v, grads, perm):
    """Gradient noise at (u, v) in lattice units, about [-0.7, 0.7]."""
    i0, j0 = int(np.floor(u)), int(np.floor(v))
    fu, fv = u - i0, v - j0
    n = perm.shape[0]
    out = np.zeros(4)
    for k in range(4):
        di, dj = k & 1, k >> 1
        h = perm[(perm[(i0 + di) % n] + j0 + dj) % n]
        out[k] = grads[h, 0] * (fu - di) + grads[h, 1] * (fv - dj)
    a, b = _fade(fu), _fade(fv)
    x0 = out[0] + a * (out[1] - out[0])
    x1 = out[2] + a * (out[3] - out[2])
    return x0 + b * (x1 - x0)


@numba.njit(cache=True)
def _texture(nu, nv, pixel, scale, octaves, grads, perm):
    T = np.zeros((nu, nv))
    for i in range(nu):
        for j in range(nv):
            amp, freq, acc, norm = 1.0, 1.0, 0.0, 0.0
            for _ in range(octaves):
                acc += amp * perlin(i * pixel / scale * freq, j * pixel / scale * freq, grads, perm)
                norm += amp
                amp *= 0.5
                freq *= 2.0
            T[i, j] = acc / norm
    return T


class FibreTexture:
    """T_fibers over the pattern box [lo, hi] at ``pixel`` metres per pixel."""

    def __init__(self, lo, hi, pixel: float, scale: float, rng: np.random.Generator, octaves: int = 4):
        self.lo = np.asarray(lo, float)
        self.pixel = float(pixel)
        hi = np.asarray(hi, float)
        self.shape = tuple(int(np.ceil((hi[k] - self.lo[k]) / pixel)) + 1 for k in range(2))
        ang = rng.uniform(0, 2 * np.pi, 256)
        grads = np.c_[np.cos(ang), np.sin(ang)]
        perm = rng.permutation(256).astype(np.int64)
        T = _texture(self.shape[0], self.shape[1], self.pixel, float(scale), int(octaves), grads, perm)
        lo_t, hi_t = T.min(), T.max()
        self.T = (T - lo_t) / max(hi_t - lo_t, 1e-12)

    def pixel_of(self, uv) -> tuple[int, int]:
        i, j = self._pixels(uv)
        return int(i[0]), int(j[0])

    def _pixels(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """Pixel rows and columns of the points uv ((2,) or (k, 2)), clamped to the texture."""
        ij = np.round((np.asarray(uv, float).reshape(-1, 2) - self.lo) / self.pixel).astype(int)
        return np.clip(ij[:, 0], 0, self.shape[0] - 1), np.clip(ij[:, 1], 0, self.shape[1] - 1)

    def point_of(self, ij) -> np.ndarray:
        return self.lo + self.pixel * np.asarray(ij, float)

    def value(self, uv) -> float:
        return float(self.values(uv)[0])

    def values(self, uv: np.ndarray) -> np.ndarray:
        """The texture at each of the points uv (k, 2)."""
        return self.T[self._pixels(uv)]


@numba.njit(cache=True)
def _walk(T, i0, j0, i1, j1, p, sigma_px, max_steps):
    """Pixel path (k, 2) from (i0, j0) to (i1, j1) on ν = (1−p)T + pG (Eq. 3.2)."""
    path = np.empty((max_steps + 1, 2), np.int64)
    path[0, 0], path[0, 1] = i0, j0
    n = 1
    i, j = i0, j0
    dx, dy = float(i1 - i0), float(j1 - j0)
    L2 = max(dx * dx + dy * dy, 1e-12)
    while (i != i1 or j != j1) and n <= max_steps:
        ti, tj = float(i1 - i), float(j1 - j)
        if abs(ti) <= 1.0 and abs(tj) <= 1.0:       # s_{t+1} is a neighbour: step onto it
            path[n, 0], path[n, 1] = i1, j1
            n += 1
            break
        best, bi, bj = -1.0, i, j
        for di in range(-1, 2):
            for dj in range(-1, 2):
                if di == 0 and dj == 0:
                    continue
                if di * ti + dj * tj <= 0.0:          # only forward: angle < π/2 with the way to s_{t+1}
                    continue
                if di * dx + dj * dy < 0.0:           # ... and never back along s_t → s_{t+1}
                    continue
                a, b = i + di, j + dj
                if a < 0 or b < 0 or a >= T.shape[0] or b >= T.shape[1]:
                    continue
                # distance of the pixel to the segment s_t s_{t+1}, for the Gaussian stress field
                w = ((a - i0) * dx + (b - j0) * dy) / L2
                w = min(max(w, 0.0), 1.0)
                ex, ey = a - (i0 + w * dx), b - (j0 + w * dy)
                G = np.exp(-0.5 * (ex * ex + ey * ey) / (sigma_px * sigma_px))
                nu = (1.0 - p) * T[a, b] + p * G
                if nu > best:
                    best, bi, bj = nu, a, b
        if bi == i and bj == j:
            break
        i, j = bi, bj
        path[n, 0], path[n, 1] = i, j
        n += 1
    return path[:n]


def detail_path(tex: FibreTexture, s0, s1, blend: float, band: float) -> np.ndarray:
    """Detailed pattern path (k, 2) from s0 to s1 (both included): the greedy
    walk of Fig. 3.8 with a Gaussian stress field of width ``band`` (m)."""
    i0, j0 = tex.pixel_of(s0)
    i1, j1 = tex.pixel_of(s1)
    steps = 4 * (abs(i1 - i0) + abs(j1 - j0)) + 8
    pix = _walk(tex.T, i0, j0, i1, j1, float(blend), max(band / tex.pixel, 0.5), steps)
    pts = tex.point_of(pix)
    pts[0], pts[-1] = s0, s1
    return pts


def unlooped(poly: np.ndarray, since: int = 0) -> np.ndarray:
    """The polyline with its loops cut out: a point the path comes back to keeps its
    first visit only, and where segment i crosses a later segment j the points
    between go and the crossing point joins i to j (a torn path does not cross
    itself; the fibre walk of one step may go back over the previous step's pixels
    by the tip they share). Loops are looked for from point ``since`` on."""
    poly = np.asarray(poly, float).reshape(-1, 2)
    i = since
    while i < len(poly) - 2:                          # a point the path comes back to: the loop goes
        back = np.flatnonzero(np.linalg.norm(poly[i + 2:] - poly[i], axis=1) < SAME_POINT)
        if len(back):
            poly = np.vstack([poly[:i + 1], poly[i + 3 + int(back[-1]):]])
        i += 1
    i = since
    while i < len(poly) - 3:
        A, B = poly[i + 2:-1], poly[i + 3:]
        hit = np.flatnonzero(segments_cross(poly[i], poly[i + 1], A, B))
        if not len(hit):
            i += 1
            continue
        j = i + 2 + int(hit[-1])                      # the last crossing: the largest loop
        p, r = poly[i], poly[i + 1] - poly[i]
        q, u = poly[j], poly[j + 1] - poly[j]
        x = p + r * (cross2(q - p, u) / cross2(r, u))
        poly = np.vstack([poly[:i + 1], x[None], poly[j + 1:]])
        i += 1
    return poly


def extend_detail(detail: list, step: np.ndarray) -> list:
    """A tear's detailed path (list of points, s_0 … s_t) with the next step's path
    (its first point s_t) appended, without the loop the two may make by s_t."""
    since = max(len(detail) - LOOP_WINDOW, 0)
    return list(unlooped(np.vstack([np.asarray(detail, float).reshape(-1, 2), np.asarray(step, float)[1:]]), since))


def tear_masks(detail: np.ndarray, lo, hi, pixel: float, band: float) -> tuple[np.ndarray, np.ndarray]:
    """Alpha masks T_left, T_right (Sec. 3.3.4, Fig. 3.24) of one tear over the
    pattern box [lo, hi] at ``pixel`` m: 255 where the paper shows, 0 where it
    is torn away. Within ``band`` of the detailed path (k, 2), T_left keeps
    only what lies left of the path (the left lip's texture), T_right only what
    lies right of it; away from the path both are opaque. Row i is u, column j is v."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    shape = tuple(int(np.ceil((hi[k] - lo[k]) / pixel)) + 1 for k in range(2))
    left = np.full(shape, 255, np.uint8)
    right = left.copy()
    d = np.asarray(detail, float).reshape(-1, 2)
    if len(d) < 2:
        return left, right
    iu, iv = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    q = lo + pixel * np.c_[iu.ravel(), iv.ravel()]
    a, b = d[:-1], d[1:]
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    u = ab / np.sqrt(L2)[:, None]
    best = np.full(len(q), np.inf)
    side = np.zeros(len(q))
    for k in range(len(a)):            # nearest segment of the path, and the side of it
        t = np.clip(((q - a[k]) @ ab[k]) / L2[k], 0.0, 1.0)
        e = q - (a[k] + t[:, None] * ab[k])
        dist = np.einsum("ij,ij->i", e, e)
        closer = dist < best
        best[closer] = dist[closer]
        # nearest to a corner of the path: the side of the corner's mean direction
        # (the segment's own line puts points by a sharp turn on the wrong side)
        tan = np.broadcast_to(u[k], (len(q), 2)).copy()
        if k > 0:
            tan[t <= 0.0] = u[k - 1] + u[k]
        if k < len(a) - 1:
            tan[t >= 1.0] = u[k] + u[k + 1]
        side[closer] = cross2(tan[closer], e[closer])
    near = (np.sqrt(best) < band).reshape(shape)
    side = side.reshape(shape)
    left[near & (side < 0)] = 0
    right[near & (side > 0)] = 0
    return left, right
