"""Tearing S_P: insert a pattern segment into the mesh, then cut along it.

``insert_path`` walks from a boundary vertex towards a pattern point through
the triangles, splitting the edges it crosses (or passing through a vertex
when it crosses within ``snap`` of one) and inserting the end point, and
stops early where it meets the boundary (the tear then reaches the
outline). ``cut`` duplicates every vertex whose triangles the cut edges
separate, so both lips become boundary: the pattern keeps one position for
both copies (the slit has no width), their 3D positions are free to part.
A tear that runs from boundary to boundary leaves two connected pieces.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.geometry.components import components


@dataclass
class MeshState:
    """The arrays a cut edits: pattern, triangles (ccw), positions, velocities, original ids."""
    P: np.ndarray
    F: np.ndarray
    X: np.ndarray
    V: np.ndarray
    orig: np.ndarray            # (n,) for each vertex, the vertex it was copied from (itself if none)

    @classmethod
    def of(cls, P, F, X, V) -> "MeshState":
        return cls(np.array(P, float), np.array(F, np.int64), np.array(X, float), np.array(V, float),
                   np.arange(len(P)))

    def add_vertex(self, p, x, v, orig=-1) -> int:
        self.P = np.vstack([self.P, p])
        self.X = np.vstack([self.X, x])
        self.V = np.vstack([self.V, v])
        i = len(self.P) - 1
        self.orig = np.r_[self.orig, i if orig < 0 else orig]
        return i


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _edge_triangles(F, a, b):
    return np.nonzero(((F == a) | (F == b)).sum(axis=1) == 2)[0]


def split_edge(m: MeshState, a: int, b: int, w: float) -> int:
    """New vertex at (1−w)·a + w·b; each triangle on the edge becomes two."""
    i = m.add_vertex((1 - w) * m.P[a] + w * m.P[b], (1 - w) * m.X[a] + w * m.X[b], (1 - w) * m.V[a] + w * m.V[b])
    new = []
    for t in _edge_triangles(m.F, a, b):
        tri = list(m.F[t])
        c = [v for v in tri if v != a and v != b][0]
        k = tri.index(c)
        x, y = tri[(k + 1) % 3], tri[(k + 2) % 3]          # ccw: c, x, y with {x, y} = {a, b}
        m.F[t] = [c, x, i]
        new.append([c, i, y])
    m.F = np.vstack([m.F, np.array(new, np.int64).reshape(-1, 3)])
    return i


def split_triangle(m: MeshState, t: int, w: np.ndarray) -> int:
    a, b, c = m.F[t]
    i = m.add_vertex(w @ m.P[[a, b, c]], w @ m.X[[a, b, c]], w @ m.V[[a, b, c]])
    m.F[t] = [a, b, i]
    m.F = np.vstack([m.F, [[b, c, i], [c, a, i]]])
    return i


def is_boundary_edge(F, a, b) -> bool:
    return len(_edge_triangles(F, a, b)) == 1


def insert_path(m: MeshState, v0: int, target: np.ndarray, snap: float = 0.2) -> tuple[list[int], bool]:
    """Walk from vertex v0 towards pattern point ``target``, making the path
    edges of the mesh. Returns (vertex chain from v0, reached_boundary)."""
    chain = [v0]
    target = np.asarray(target, float)
    for _ in range(10000):
        c = chain[-1]
        d = target - m.P[c]
        if np.linalg.norm(d) < 1e-9:
            return chain, False
        # the triangle around c whose corner at c contains the direction d
        step = None
        for t in np.nonzero((m.F == c).any(axis=1))[0]:
            tri = list(m.F[t])
            k = tri.index(c)
            a, b = tri[(k + 1) % 3], tri[(k + 2) % 3]
            ea, eb = m.P[a] - m.P[c], m.P[b] - m.P[c]
            if _cross(ea, d) >= -1e-14 * np.linalg.norm(d) and _cross(d, eb) >= -1e-14 * np.linalg.norm(d):
                step = (t, a, b, ea, eb)
                break
        if step is None:
            return chain, False              # the way out of c leaves the sheet: stop here
        t, a, b, ea, eb = step
        # where the ray c + s·d leaves the triangle through edge ab: c + s·d = a + w·(b − a)
        ab = m.P[b] - m.P[a]
        den = _cross(d, ab)
        s = _cross(m.P[a] - m.P[c], ab) / den if abs(den) > 1e-300 else np.inf
        w = _cross(m.P[a] - m.P[c], d) / den if abs(den) > 1e-300 else 0.5
        if s >= 1.0:                          # the target is inside this triangle
            area = _cross(ea, eb)
            wa = _cross(d, eb) / area
            wb = _cross(ea, d) / area
            weight = {c: 1 - wa - wb, a: wa, b: wb}
            bary = np.array([weight[int(v)] for v in m.F[t]])       # in the triangle's stored order
            L = min(np.linalg.norm(ab), np.linalg.norm(ea), np.linalg.norm(eb))
            # (not through a vertex the outline joins to c: that step would run along a lip)
            near = [v for v, wt in ((a, wa), (b, wb))
                    if np.linalg.norm(target - m.P[v]) < snap * L and not is_boundary_edge(m.F, c, v)]
            if near:
                chain.append(near[0])
            elif 1 - wa - wb < snap * 0.5:    # on (or by) the far edge
                chain.append(split_edge(m, a, b, float(np.clip(wb / max(wa + wb, 1e-12), 0.0, 1.0))))
            elif min(wa, wb) < 1e-3:          # along an edge from c: split that edge
                e = a if wa > wb else b
                chain.append(split_edge(m, c, e, float(np.clip(max(wa, wb), 0.0, 1.0))))
            else:
                chain.append(split_triangle(m, t, bary))
            v = chain[-1]
            return chain, _is_boundary(m.F, v) and v != v0
        if w < snap:
            nxt = a
        elif w > 1 - snap:
            nxt = b
        else:
            nxt = None
        if nxt is not None and is_boundary_edge(m.F, c, nxt):
            # Passing through nxt would run along the outline (c is a tip with its lip's
            # vertex close behind): cross ab just off that vertex instead.
            nxt, w = None, min(max(w, snap), 1.0 - snap)
        if nxt is not None:
            chain.append(nxt)
            if _is_boundary(m.F, nxt):
                return chain, True
            continue
        on_boundary = is_boundary_edge(m.F, a, b)
        chain.append(split_edge(m, a, b, float(w)))
        if on_boundary:
            return chain, True
    raise RuntimeError("insert_path: no progress")


def _is_boundary(F, v) -> bool:
    tris = F[(F == v).any(axis=1)]
    count = {}
    for tri in tris:
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            if v in (a, b):
                key = (min(a, b), max(a, b))
                count[key] = count.get(key, 0) + 1
    return any(n == 1 for n in count.values())


def cut(m: MeshState, chain: list[int]) -> list[int]:
    """Separate the triangles on the two sides of the chain's edges; returns the new vertices."""
    cut_edges = {(min(m.orig[a], m.orig[b]), max(m.orig[a], m.orig[b])) for a, b in zip(chain[:-1], chain[1:])}
    created = []
    for v in chain:
        tris = np.nonzero((m.F == v).any(axis=1))[0]
        parent = {int(t): int(t) for t in tris}

        def find(t):
            while parent[t] != t:
                parent[t] = parent[parent[t]]
                t = parent[t]
            return t
        by_edge: dict[int, list[int]] = {}
        for t in tris:
            for w in m.F[t]:
                if w != v:
                    by_edge.setdefault(int(w), []).append(int(t))
        for w, ts in by_edge.items():
            key = (min(m.orig[v], m.orig[w]), max(m.orig[v], m.orig[w]))
            if len(ts) == 2 and key not in cut_edges:
                parent[find(ts[0])] = find(ts[1])
        groups: dict[int, list[int]] = {}
        for t in tris:
            groups.setdefault(find(int(t)), []).append(int(t))
        for g in list(groups.values())[1:]:
            i = m.add_vertex(m.P[v], m.X[v], m.V[v], orig=int(m.orig[v]))
            for t in g:
                m.F[t][m.F[t] == v] = i
            created.append(i)
    return created


def pieces(F: np.ndarray, n: int) -> np.ndarray:
    """Piece id of each triangle: connected components across shared edges."""

    T = len(F)
    e = np.sort(np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1)
    key = e[:, 0] * n + e[:, 1]
    owner = np.tile(np.arange(T), 3)
    order = np.argsort(key, kind="stable")
    k, o = key[order], owner[order]
    same = k[1:] == k[:-1]
    return components(T, o[:-1][same], o[1:][same])
