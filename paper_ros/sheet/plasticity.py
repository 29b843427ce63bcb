"""Fibre damage around singular vertices (Sec. 2.3.3, Eq. 2.1–2.2).

For a singular vertex i with N_i S_P edges around it: θ_i = Θ_rest/N_i and
d_i = D/N_i (0 for other vertices). An edge (i, j) gets the rest dihedral
angle θ_i + θ_j — signed like the edge's current bend, so the crease keeps
the side it was folded to — and the damage d_i + d_j, which scales its
bending stiffness by 1/(1 + d). Singular points so stay marked after every
handle is released.
"""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.bending import dihedral


def plastic_hinges(hinges: np.ndarray, edges: np.ndarray, n_vertices: int, singular: np.ndarray,
                   X: np.ndarray, theta_rest: float, damage: float,
                   creases: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(rest angle, damage) per hinge. ``creases`` maps pre-set crease edges
    (a, b) to their rest angle: those hinges get it, and damage D."""
    deg = np.zeros(n_vertices)
    np.add.at(deg, edges.ravel(), 1.0)
    th = np.zeros(n_vertices)
    dm = np.zeros(n_vertices)
    s = np.asarray(singular, np.int64)
    if len(s):
        th[s] = theta_rest / deg[s]
        dm[s] = damage / deg[s]
    a, b = hinges[:, 0], hinges[:, 1]
    mag = th[a] + th[b]
    rest = np.zeros(len(hinges))
    for k in np.nonzero(mag > 0)[0]:
        h = hinges[k]
        cur = float(dihedral(X[h[0]], X[h[1]], X[h[2]], X[h[3]]))
        rest[k] = np.copysign(mag[k], cur if cur != 0.0 else 1.0)
    dmg = dm[a] + dm[b]
    if creases:
        for k, (ha, hb) in enumerate(zip(a.tolist(), b.tolist())):
            key = (min(ha, hb), max(ha, hb))
            if key in creases:
                rest[k] = creases[key]
                dmg[k] += damage
    return rest, dmg
