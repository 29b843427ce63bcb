"""The self-intersection count (sheet/contact/crossings.py): exact, and blind to
triangles that only share a vertex."""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.contact.crossings import count_crossings, intersecting_pairs


def grid(n: int = 20) -> tuple[np.ndarray, np.ndarray]:
    u, v = np.meshgrid(np.linspace(0.0, 0.1, n), np.linspace(0.0, 0.1, n))
    X = np.c_[u.ravel(), v.ravel(), np.zeros(n * n)]
    F = [[i * n + j, i * n + j + 1, i * n + j + n] for i in range(n - 1) for j in range(n - 1)]
    F += [[i * n + j + 1, i * n + j + n + 1, i * n + j + n] for i in range(n - 1) for j in range(n - 1)]
    return X, np.array(F)


def test_a_flat_or_bent_sheet_has_none():
    X, F = grid()
    assert count_crossings(X, F) == 0
    bent = X.copy()
    bent[:, 2] = 0.03 * np.sin(40 * X[:, 0])          # waves, no layer through another
    assert count_crossings(bent, F) == 0


def test_a_triangle_through_another_is_one_pair_and_a_touch_at_a_vertex_none():
    X = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, -0.5], [0.3, 0.2, 0.5], [0.25, 0.6, 0.0]], float)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    assert intersecting_pairs(X, F).tolist() == [[0, 1]]
    X[3:, 2] += 2.0
    assert count_crossings(X, F) == 0
    # two triangles sharing a vertex and crossing through each other there: not counted
    Y = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.5, -0.5], [0.5, 0.5, 0.5]], float)
    assert count_crossings(Y, np.array([[0, 1, 2], [0, 3, 4]])) == 0


def test_a_sheet_folded_through_itself_counts_its_crossings_and_folded_above_none():
    X, F = grid()
    folded = X.copy()
    right = X[:, 0] > 0.05
    folded[right, 0] = 0.1 - X[right, 0]                  # the right half laid back over the left ...
    folded[right, 2] = 0.01 * np.sin(60 * X[right, 1])    # ... weaving through it
    assert count_crossings(folded, F) > 0
    lifted = folded.copy()
    lifted[right, 2] = 1e-7 + (X[right, 0] - 0.05)         # a fold: above the left half everywhere
    assert count_crossings(lifted, F) == 0


def test_the_two_sides_of_a_fresh_slit_touch_and_do_not_cross():
    """A cut doubles the vertices along it in place: the lips share no vertex index but
    every point, and they are not a crossing."""
    n = 20
    X, F = grid(n)
    slit = [i * n + n // 2 for i in range(n // 2)]            # half a column, from the bottom edge
    copy = {v: len(X) + k for k, v in enumerate(slit)}
    X = np.concatenate([X, X[slit]])
    right = X[F].mean(axis=1)[:, 0] > X[slit[0], 0]           # triangles right of the slit take the copies
    G = F.copy()
    for t in np.flatnonzero(right):
        G[t] = [copy.get(int(v), int(v)) for v in F[t]]
    assert count_crossings(X, G) == 0
    bent = X.copy()
    bent[:, 2] = 0.02 * np.sin(30 * X[:, 1])                   # bent along the slit, lips still together
    assert count_crossings(bent, G) == 0
