"""Checks on a session's tear paths shared by the tearing test files."""
from __future__ import annotations

import numpy as np

from paper_ros.geometry.pattern2d import OutlineLoop, point_segment_distance


def starts_off_the_candidates(sheet, gap: float) -> list:
    """The tears that did not start where a tear may (Sec. 3.3.2: every candidate point
    is on the boundary): on the sheet's first outline (an inward corner, a junction, a
    point by a finger) or on an earlier tear (a lip's inward corner, within the tear
    gap of that tear's path). Returns (id, start, distances) of the others."""
    loop = OutlineLoop(sheet.first_outline)
    tears = sorted(sheet.tearing.tears, key=lambda t: t.id)
    bad = []
    for k, t in enumerate(tears):
        s = np.asarray(t.pattern[0], float)
        on_outline = loop.param(s)[1]
        on_tear = min([point_segment_distance(s[None], np.asarray(a, float), np.asarray(b, float))[0]
                       for u in tears[:k] for a, b in zip(u.pattern[:-1], u.pattern[1:])] or [np.inf])
        if on_outline > 1e-9 and on_tear > gap:
            bad.append((t.id, s, on_outline, on_tear))
    return bad


def lip_deviation(P: np.ndarray, F: np.ndarray, details: list, outline: np.ndarray) -> tuple[float, float]:
    """How far a drawn mesh's torn lips are from the tears' detailed paths (m):
    (the largest distance of a detailed path's point to the mesh's boundary, the
    largest distance of a boundary vertex off the first ``outline`` and within 3 mm
    of a path to the nearest path)."""
    from paper_ros.geometry.topology import build_topology
    from paper_ros.sheet.tearing.torn_lips import nearest_on_polyline

    E = np.asarray(build_topology(np.asarray(F, np.int64), len(P)).boundary_edges)
    seg = np.stack([P[E[:, 0]], P[E[:, 1]]], axis=1)
    to_outline = max(float(np.min(np.stack([nearest_on_polyline(s, np.asarray(D, float))[0] for s in seg]),
                                  axis=0).max()) for D in details)
    V = np.unique(E.ravel())
    V = V[OutlineLoop(outline).distances(P[V]) > 1e-7]
    d = np.min(np.stack([nearest_on_polyline(np.asarray(D, float), P[V])[0] for D in details]), axis=0)
    return to_outline, float(d[d < 3e-3].max()) if (d < 3e-3).any() else 0.0
