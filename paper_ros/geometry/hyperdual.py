"""Second-order forward-mode differentiation for small kernels (numba).

A hyper-dual number is (v, g, H): value, gradient (n,) and Hessian (n, n)
with respect to n inputs. The helpers below compose exactly, so a kernel
written with them yields its analytic gradient and Hessian (used for the
exact bending Hessian and to check closed forms). Cost is O(n²) per
operation: fine for n = 12 in tests and exact-Hessian mode, not the hot path.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def variables(x):
    """Each entry of x as an independent hyper-dual: list of (v, g, H)."""
    n = x.shape[0]
    out = []
    for i in range(n):
        g = np.zeros(n)
        g[i] = 1.0
        out.append((x[i], g, np.zeros((n, n))))
    return out


@njit(cache=True)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def mul(a, b):
    return (a[0] * b[0], a[1] * b[0] + b[1] * a[0],
            a[2] * b[0] + b[2] * a[0] + np.outer(a[1], b[1]) + np.outer(b[1], a[1]))


@njit(cache=True)
def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@njit(cache=True)
def func(a, f, df, d2f):
    """f(a) given f, f', f'' at a[0]."""
    return (f, df * a[1], df * a[2] + d2f * np.outer(a[1], a[1]))


@njit(cache=True)
def sqrt(a):
    s = np.sqrt(a[0])
    return func(a, s, 0.5 / s, -0.25 / (s * a[0]))


@njit(cache=True)
def atan2(y, x):
    """atan2 of two hyper-duals: d = (x dy − y dx)/r², second order by the quotient rule."""
    r2 = x[0] * x[0] + y[0] * y[0]
    g = (x[0] * y[1] - y[0] * x[1]) / r2
    # d/d(.) of (x y' − y x') / r²
    num_g = x[0] * y[2] - y[0] * x[2] + np.outer(x[1], y[1]) - np.outer(y[1], x[1])
    r2_g = 2.0 * (x[0] * x[1] + y[0] * y[1])
    H = num_g / r2 - np.outer(r2_g, (x[0] * y[1] - y[0] * x[1])) / (r2 * r2)
    return (np.arctan2(y[0], x[0]), g, 0.5 * (H + H.T))


@njit(cache=True)
def cross(a, b):
    """Cross product of 3-vectors given as tuples of hyper-duals."""
    return (sub(mul(a[1], b[2]), mul(a[2], b[1])),
            sub(mul(a[2], b[0]), mul(a[0], b[2])),
            sub(mul(a[0], b[1]), mul(a[1], b[0])))


@njit(cache=True)
def dot(a, b):
    return add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]))


@njit(cache=True)
def vsub(a, b):
    return (sub(a[0], b[0]), sub(a[1], b[1]), sub(a[2], b[2]))
