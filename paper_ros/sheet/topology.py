"""Connectivity derived from a triangle list: edges, hinges, boundary.

F (T, 3) int triangles, counter-clockwise in the pattern. A hinge is an
interior edge (a, b) with the opposite vertex c of the triangle (a, b, c) and
d of the triangle (b, a, d); bending acts on hinges.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Topology:
    edges: np.ndarray           # (E, 2) unique undirected edges, a < b
    hinges: np.ndarray          # (H, 4) [a, b, c, d] per interior edge
    boundary_edges: np.ndarray  # (B, 2) directed along the ccw boundary
    boundary_loops: list        # list of (k,) vertex index arrays, ccw
    is_boundary: np.ndarray     # (V,) bool
    neighbours: list            # per vertex: sorted array of adjacent vertices


def build_topology(F: np.ndarray, n_vertices: int) -> Topology:
    half = {}
    for i, j, k in np.asarray(F).tolist():       # Python ints: no numpy scalar per vertex
        half[(i, j)] = k
        half[(j, k)] = i
        half[(k, i)] = j
    edges, hinges, bnd = set(), [], []
    for (a, b), c in half.items():
        edges.add((min(a, b), max(a, b)))
        if (b, a) in half:
            if a < b:
                hinges.append((a, b, c, half[(b, a)]))
        else:
            bnd.append((a, b))
    is_b = np.zeros(n_vertices, bool)
    for a, b in bnd:
        is_b[a] = is_b[b] = True
    nxt = {a: b for a, b in bnd}
    loops, seen = [], set()
    for a, _ in sorted(bnd):
        if a in seen:
            continue
        loop, v = [], a
        while v not in seen:
            seen.add(v)
            loop.append(v)
            v = nxt[v]
        loops.append(np.array(loop, np.int64))
    nbrs = [set() for _ in range(n_vertices)]
    for a, b in edges:
        nbrs[a].add(b)
        nbrs[b].add(a)
    return Topology(np.array(sorted(edges), np.int64).reshape(-1, 2), np.array(hinges, np.int64).reshape(-1, 4),
                    np.array(bnd, np.int64).reshape(-1, 2), loops, is_b,
                    [np.array(sorted(s), np.int64) for s in nbrs])
