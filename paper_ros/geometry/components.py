"""Connected components by union–find (numba): a frame's contact patches and
resonator parts are found every frame, where scipy's sparse graph set-up
costs more than the search itself."""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@numba.njit(cache=True)
def components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Labels 0..k-1 (k components, numbered by first appearance) of n nodes joined by edges (a[i], b[i])."""
    parent = np.arange(n)
    for i in range(len(a)):
        ra, rb = _find(parent, a[i]), _find(parent, b[i])
        if ra != rb:
            if ra < rb:
                parent[rb] = ra
            else:
                parent[ra] = rb
    label = -np.ones(n, np.int64)
    out = np.empty(n, np.int64)
    k = 0
    for i in range(n):
        r = _find(parent, i)
        if label[r] < 0:
            label[r] = k
            k += 1
        out[i] = label[r]
    return out
