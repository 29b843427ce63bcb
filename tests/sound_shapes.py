"""Hand-built surfaces for the sound tests: regular grids, a folded strip, a half cylinder."""
from __future__ import annotations

import numpy as np

from paper_ros.sound.surface import CURVED, FLAT, SoundSurface


def grid(xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pattern vertices and ccw triangles of the grid xs × ys (vertex i*len(ys)+j at (xs[i], ys[j]))."""
    P = np.array([[x, y] for x in xs for y in ys])
    ny = len(ys)
    F = []
    for i in range(len(xs) - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            F += [(a, b, c), (a, c, d)]
    return P, np.array(F, np.int64)


def flat_square(side: float = 0.1, step: float = 0.0025) -> tuple[np.ndarray, np.ndarray]:
    xs = np.linspace(0, side, int(round(side / step)) + 1)
    return grid(xs, xs)


def bump_surface(P, F, amp: float, centre=(0.03, 0.06), width: float = 0.01) -> SoundSurface:
    """The flat sheet with a Gaussian bump of height amp (sign = curvature sign) at centre."""
    r2 = np.sum((P - np.asarray(centre)) ** 2, axis=1)
    X = np.c_[P, amp * np.exp(-0.5 * r2 / width ** 2)]
    T = len(F)
    return SoundSurface(X, P, F, np.zeros(T), np.zeros(T))


STRIP_X = np.array([0.0, 0.015, 0.03, 0.04, 0.05, 0.06, 0.07, 0.085, 0.1])
STRIP_W = 0.03


def folded_strip(angle: float, anchored=()) -> SoundSurface:
    """A 10 × 3 cm strip: flat region 0 (x < 3 cm), curved region 1 (3–7 cm,
    rulings every cm across it), flat region 2 (x > 7 cm); the part x > 5 cm
    is folded about the ruling x = 5 cm by ``angle`` (its dihedral angle)."""
    P, F = grid(STRIP_X, np.array([0.0, STRIP_W]))
    X = np.c_[P, np.zeros(len(P))]
    far = P[:, 0] > 0.05 + 1e-9
    dx = P[far, 0] - 0.05
    X[far, 0] = 0.05 + dx * np.cos(angle)
    X[far, 2] = dx * np.sin(angle)
    cx = P[F].mean(axis=1)[:, 0]
    region = np.where(cx < 0.03, 0, np.where(cx < 0.07, 1, 2))
    kinds = np.where(region == 1, CURVED, FLAT)
    rulings = [(i * 2, i * 2 + 1) for i, x in enumerate(STRIP_X) if 0.03 - 1e-9 <= x <= 0.07 + 1e-9]
    return SoundSurface(X, P, F, region, kinds, rulings, anchored=np.array(anchored, np.int64))


def strip_vertex(x: float, top: bool = False) -> int:
    return int(np.argmin(np.abs(STRIP_X - x))) * 2 + int(top)


def half_cylinder(width: float = 0.1, length: float = 0.1, n: int = 11) -> SoundSurface:
    """A width × length sheet rolled about the y axis into half a cylinder: one
    curved region, rulings along y at every grid column."""
    P, F = grid(np.linspace(0, width, n), np.array([0.0, length]))
    R = width / np.pi
    th = P[:, 0] / R
    X = np.c_[R * np.sin(th), P[:, 1], R * (1 - np.cos(th))]
    rulings = [(2 * i, 2 * i + 1) for i in range(n)]
    T = len(F)
    return SoundSurface(X, P, F, np.zeros(T), np.full(T, CURVED), rulings)
