"""Fibre damage around singular vertices (Sec. 2.3.3, Eq. 2.1–2.2).

For a singular vertex i with N_i S_P edges around it: θ_i = Θ_rest/N_i and
d_i = D/N_i (0 for other vertices). An edge (i, j) gets the rest dihedral
angle θ_i + θ_j — signed like the edge's current bend, so the crease keeps
the side it was folded to — and the damage d_i + d_j, which scales its
bending stiffness by 1/(1 + d). Singular points so stay marked after every
handle is released.
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.sheet.physics.bending import dihedral


def plastic_hinges(hinges: np.ndarray, edges: np.ndarray, n_vertices: int, singular: np.ndarray,
                   X: np.ndarray, theta_rest: float, damage: float,
                   creases: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(rest angle, damage) per hinge. ``creases`` maps pre-set crease edges
    (a, b) to their rest angle: those hinges get it, and damage D."""
    deg = np.bincount(np.asarray(edges, np.int64).ravel(), minlength=n_vertices).astype(float)   # N_i
    th = np.zeros(n_vertices)
    dm = np.zeros(n_vertices)
    s = np.asarray(singular, np.int64)
    if len(s):
        th[s] = theta_rest / deg[s]
        dm[s] = damage / deg[s]
    a, b = hinges[:, 0], hinges[:, 1]
    rest = _signed_rest(np.ascontiguousarray(hinges, np.int64), np.ascontiguousarray(X, float), th)
    dmg = dm[a] + dm[b]
    if creases:
        for k, (ha, hb) in enumerate(zip(a.tolist(), b.tolist())):
            key = (min(ha, hb), max(ha, hb))
            if key in creases:
                rest[k] = creases[key]
                dmg[k] += damage
    return rest, dmg


@numba.njit(cache=True)
def _signed_rest(hinges, X, th):
    """θ_a + θ_b per hinge (a, b, c, d), signed like its current dihedral angle
    (positive where it is flat); 0 where neither end is singular."""
    rest = np.zeros(hinges.shape[0])
    for k in range(hinges.shape[0]):
        mag = th[hinges[k, 0]] + th[hinges[k, 1]]
        if mag > 0:
            cur = dihedral(X[hinges[k, 0]], X[hinges[k, 1]], X[hinges[k, 2]], X[hinges[k, 3]])
            rest[k] = np.copysign(mag, cur if cur != 0.0 else 1.0)
    return rest
