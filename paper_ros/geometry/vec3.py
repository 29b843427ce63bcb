"""Small 3D vector kernels shared by the numba code of the sheet."""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def cross3(a, b):
    """a × b of two 3-vectors."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def unit_normal(X, a, b, c):
    """Unit normal of triangle (a, b, c) of positions X: (X_b − X_a) × (X_c − X_a) normalised
    (its length floored at 1e-300, so a degenerate triangle gives a zero normal, not NaN)."""
    n = cross3(X[b] - X[a], X[c] - X[a])
    return n / max(np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1e-300)
