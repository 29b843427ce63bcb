"""The pattern outline of a sheet with tears, for the geometric layer (Sec. 3.3.3).

S_G and the S_P built from it are triangulations of a simple polygon, so a
tear that has not yet crossed the sheet is cut into the outline as a notch
of small width ``gap``: the polygon runs in along one lip to the tip and
back along the other. Each lip lies gap/2 from the coarse tear path (mitred
at its turning points), so the notch's area is gap × length and the lips'
lengths differ from the path's by O(gap·turn). The physics does not see the
gap (the two lips start at the same 3D points and move apart freely); it
only keeps the pattern a simple polygon where point location, the outline
parameter and Triangle stay unambiguous.

A coarse path is [s_0, turning points …, tip]: s_0 on the outline, every
later point strictly inside it. Points where the path turns by less than
ε_a are dropped from it (Fig. 3.20 left: s_t leaves S_G), see
``extend_path``.
"""
from __future__ import annotations

import numpy as np

from paper_ros.geometry.pattern2d import OutlineLoop, cross2


def extend_path(path: list, new_tip: np.ndarray, eps_a: float) -> list:
    """The coarse path with its tip moved on to ``new_tip``: the old tip s_t
    stays a point of the path (it is split in two lips, a corner) when the
    path turns there by more than ε_a, and is dropped otherwise."""
    path = [np.asarray(p, float) for p in path]
    new_tip = np.asarray(new_tip, float)
    if len(path) >= 2:
        d0, d1 = path[-1] - path[-2], new_tip - path[-1]
        turn = abs(np.arctan2(cross2(d0, d1), d0 @ d1))
        if turn <= eps_a:
            return path[:-1] + [new_tip]
    return path + [new_tip]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-300)


def _left(d: np.ndarray) -> np.ndarray:
    return np.array([-d[1], d[0]])


def lips(path: np.ndarray, gap: float) -> tuple[np.ndarray, np.ndarray]:
    """Interior points of the left and right lips (path points 1 … t−1 offset by
    ±gap/2 along the mitred normal); the tip is shared, the mouth is found on
    the outline."""
    left, right = [], []
    for k in range(1, len(path) - 1):
        n0 = _left(_unit(path[k] - path[k - 1]))
        n1 = _left(_unit(path[k + 1] - path[k]))
        m = _unit(n0 + n1)
        off = 0.5 * gap / max(float(m @ n0), 0.2)     # mitre, capped at 5× for hairpin turns
        left.append(path[k] + off * m)
        right.append(path[k] - off * m)
    return np.array(left).reshape(-1, 2), np.array(right).reshape(-1, 2)


def _mouth(poly: np.ndarray, p0: np.ndarray, d: np.ndarray, offset: float) -> np.ndarray:
    """Where the line parallel to the first path segment at ``offset`` (left
    positive) meets the outline next to s_0."""
    q = p0 + offset * _left(d)
    a, b = poly, np.roll(poly, -1, axis=0)
    e = b - a
    den = cross2(np.broadcast_to(d, e.shape), e)
    ok = np.abs(den) > 1e-18
    aq = a - q
    t = np.where(ok, cross2(aq, e) / np.where(ok, den, 1.0), np.inf)
    u = np.where(ok, cross2(aq, np.broadcast_to(d, e.shape)) / np.where(ok, den, 1.0), -1.0)
    hit = ok & (u >= -1e-9) & (u <= 1 + 1e-9)
    if not hit.any():
        raise ValueError("a tear's lip does not meet the outline at its start")
    i = int(np.argmin(np.where(hit, np.abs(t), np.inf)))
    if abs(t[i]) > 50 * abs(offset) + 1e-9:
        raise ValueError("a tear starts too close to a corner of the outline to cut its mouth")
    return q + t[i] * d


def cut_notch(poly: np.ndarray, path: np.ndarray, gap: float) -> np.ndarray:
    """The ccw polygon ``poly`` with the notch of one coarse path cut into it."""
    path = np.asarray(path, float)
    if len(path) < 2:
        return poly
    k = _slit_tip(poly, path[0])
    if k >= 0:
        return _continue_slit(poly, k, path, gap)
    loop = OutlineLoop(poly)
    d = _unit(path[1] - path[0])
    mL, mR = _mouth(poly, path[0], d, 0.5 * gap), _mouth(poly, path[0], d, -0.5 * gap)
    sL, sR = loop.param(mL)[0], loop.param(mR)[0]
    left, right = lips(path, gap)
    tip = path[-1][None]
    if loop.arc(sL, sR) <= loop.arc(sR, sL):       # walking ccw the left mouth comes first
        first, second, s1, s2 = mL, mR, sL, sR
        notch = np.vstack([left, tip, right[::-1]])
    else:
        first, second, s1, s2 = mR, mL, sR, sL
        notch = np.vstack([right, tip, left[::-1]])
    s_v = loop.cum[:-1]
    keep = loop.between(s_v, s2, s1)
    idx = np.nonzero(keep)[0]
    idx = idx[np.argsort(np.mod(s_v[idx] - s2, loop.perimeter))]
    out = np.vstack([second[None], poly[idx], first[None], notch])
    return _dedupe(out)


SLIT_WEDGE = 0.3      # rad: a vertex whose outside wedge is narrower than this is the tip of a slit


def _slit_tip(poly: np.ndarray, p: np.ndarray) -> int:
    """Index of the vertex of ``poly`` at p when it is the tip of a notch (the
    material all around it but a thin wedge: an earlier tear's tip, which a
    torn-off part's outline keeps), else −1."""
    d = np.linalg.norm(poly - p, axis=1)
    k = int(np.argmin(d))
    if d[k] > 1e-9:
        return -1
    a, b = poly[k - 1] - p, poly[(k + 1) % len(poly)] - p
    wedge = abs(np.arctan2(cross2(a, b), a @ b))
    return k if wedge < SLIT_WEDGE and cross2(b, a) < 0.0 else -1   # reflex: material all around


def _continue_slit(poly: np.ndarray, k: int, path: np.ndarray, gap: float) -> np.ndarray:
    """The notch of ``path`` going on from the slit tip poly[k] = path[0]: the
    tip becomes a turning point of the slit (its two lips gap/2 from it, mitred
    between the slit's direction and the path's), the notch runs in from there."""
    p0 = path[0]
    prev, nxt = poly[k - 1], poly[(k + 1) % len(poly)]
    u = _unit(p0 - 0.5 * (prev + nxt))                 # the slit's direction, into the material
    left, right = lips(np.vstack([p0 - u, path]), gap)   # p0 an interior point: its lips mitred
    tip = path[-1][None]
    if cross2(u, prev - p0) > 0.0:                     # walking ccw, the left lip comes first
        notch = np.vstack([left, tip, right[::-1]])
    else:
        notch = np.vstack([right, tip, left[::-1]])
    return _dedupe(np.vstack([poly[:k], notch, poly[k + 1:]]))


def _dedupe(poly: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    keep = np.linalg.norm(poly - np.roll(poly, 1, axis=0), axis=1) > tol
    return poly[keep]


def torn_outline(outline: np.ndarray, paths: list, gap: float) -> np.ndarray:
    """The outline with every open tear's notch, in the order the tears began."""
    poly = np.asarray(outline, float)
    for p in paths:
        poly = cut_notch(poly, np.asarray(p, float), gap)
    return poly
