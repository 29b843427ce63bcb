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
