"""The sheet's pattern outline: a simple polygon in the (u, v) plane, metres.

A rectangle by default; any simple polygon is allowed since tears change the
outline (Ch. 3).
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.geometry.pattern2d import inside_polygon, outline_distance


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
    """True when ``point`` (2,) lies inside the polygon or within ``tol`` of its border
    (even-odd ray casting; one numba call: ruling alignment asks on most frames)."""
    p = np.asarray(point, dtype=float).reshape(2)
    return bool(_contains(np.ascontiguousarray(poly, float).reshape(-1, 2), float(p[0]), float(p[1]), float(tol)))


@numba.njit(cache=True)
def _contains(poly, px, py, tol):
    """contains' arithmetic: within tol of a side, else the even-odd ray crossings."""
    return outline_distance(px, py, poly) <= tol or inside_polygon(px, py, poly)