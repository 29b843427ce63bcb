"""The sheet's pattern outline: a simple polygon in the (u, v) plane, metres.

A rectangle by default; any simple polygon is allowed since tears change the
outline (Ch. 3).
"""
from __future__ import annotations

import numpy as np


def rectangle(width: float, height: float) -> np.ndarray:
    """Counter-clockwise rectangle [0, width] × [0, height]: (4, 2) array."""
    return np.array([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]])


def signed_area(poly: np.ndarray) -> float:
    """Shoelace area of a (n, 2) polygon; positive when counter-clockwise."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def is_simple(poly: np.ndarray) -> bool:
    """True when no two non-adjacent edges of the (n, 2) polygon intersect."""
    n = len(poly)
    if n < 3:
        return False
    a = poly
    b = np.roll(poly, -1, axis=0)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or (i + 1) % n == j:
                continue
            if _segments_intersect(a[i], b[i], a[j], b[j]):
                return False
    return True


def _segments_intersect(p1, p2, q1, q2) -> bool:
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    o1, o2 = orient(p1, p2, q1), orient(p1, p2, q2)
    o3, o4 = orient(q1, q2, p1), orient(q1, q2, p2)
    return bool(o1 != o2 and o3 != o4)


def contains(poly: np.ndarray, point: np.ndarray, tol: float = 1e-9) -> bool:
    """True when ``point`` (2,) lies inside the polygon or within ``tol`` of its border."""
    p = np.asarray(point, dtype=float)
    a = poly
    b = np.roll(poly, -1, axis=0)
    # On the border: distance to any edge below tol.
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    if np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)) <= tol:
        return True
    # Even-odd ray casting.
    crosses = (a[:, 1] > p[1]) != (b[:, 1] > p[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (p[1] - a[:, 1]) * ab[:, 0] / ab[:, 1]
    return bool(np.count_nonzero(crosses & (p[0] < x_at)) % 2 == 1)
