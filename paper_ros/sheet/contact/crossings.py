"""Self-intersections of a sheet's surface, counted robustly: how far a state is
from intersection-free (the ``crossings`` of bench/sheet_step.py).

Two triangles that share no vertex intersect when an edge of one pierces the
other. Candidates come from the IPC Toolkit's broad phase (``ipctk.LBVH``
over the edges and faces, no inflation); each is decided by
``ipctk.is_edge_intersecting_triangle``, whose orientation tests are exact
(Shewchuk's predicates), so the count does not depend on round-off. Pairs
that share a vertex are not counted: they meet at that vertex whatever their
shape. Vertices at exactly the same point count as one here: the two sides of
a fresh slit (a tear cut on the physical layer doubles its vertices in place)
touch along it, they do not cross.
"""
from __future__ import annotations

import numpy as np

from paper_ros.geometry.topology import edge_triangles


def intersecting_pairs(X: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Pairs (k, 2) of triangles (i < j, sharing no vertex) of the surface (X, F) that
    intersect, in order."""
    import ipctk

    X = np.asfortranarray(X, float)
    F = np.asarray(F, np.int64).reshape(-1, 3)
    if len(F) < 2:
        return np.zeros((0, 2), np.int64)
    edges, t0, t1 = edge_triangles(F, len(X))
    owners = np.c_[t0, t1]
    same = np.unique(X, axis=0, return_inverse=True)[1].reshape(-1)    # one id per point in space
    Fs, Es = same[F], same[edges]
    bp = ipctk.LBVH()
    bp.build(X, np.asfortranarray(edges, np.int32), np.asfortranarray(F, np.int32), 0.0)
    cand = np.array([(c.edge_id, c.face_id) for c in bp.detect_edge_face_candidates()], np.int64).reshape(-1, 2)
    e, f = edges[cand[:, 0]], F[cand[:, 1]]
    es, fs = Es[cand[:, 0]], Fs[cand[:, 1]]
    free = ~((es[:, :1] == fs) | (es[:, 1:] == fs)).any(axis=1)      # the edge has no point of the face
    pairs = set()
    for (ei, fi), (a, b), (p, q, r) in zip(cand[free], e[free], f[free]):
        if not ipctk.is_edge_intersecting_triangle(X[a], X[b], X[p], X[q], X[r]):
            continue
        for t in owners[ei]:
            if t >= 0 and not np.isin(Fs[t], Fs[fi]).any():
                pairs.add((min(int(t), int(fi)), max(int(t), int(fi))))
    return np.array(sorted(pairs), np.int64).reshape(-1, 2)


def count_crossings(X: np.ndarray, F: np.ndarray) -> int:
    """How many triangle pairs of (X, F) intersect (``intersecting_pairs``)."""
    return len(intersecting_pairs(X, F))
