"""Connectivity derived from a triangle list: edges, hinges, boundary.

F (T, 3) int triangles, counter-clockwise in the pattern. A hinge is an
interior edge (a, b) with the opposite vertex c of the triangle (a, b, c) and
d of the triangle (b, a, d); bending acts on hinges.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass
class Topology:
    edges: np.ndarray           # (E, 2) unique undirected edges, a < b
    hinges: np.ndarray          # (H, 4) [a, b, c, d] per interior edge
    boundary_edges: np.ndarray  # (B, 2) directed along the ccw boundary
    boundary_loops: list        # list of (k,) vertex index arrays, ccw
    is_boundary: np.ndarray     # (V,) bool
    neighbours: object          # neighbours[v]: sorted array of v's adjacent vertices (CSRRows or list)


class CSRRows:
    """Row v of a CSR adjacency as an array (topo.neighbours[v]): made per access, not per mesh."""

    def __init__(self, ptr: np.ndarray, idx: np.ndarray):
        self.ptr, self.idx = ptr, idx

    def __len__(self) -> int:
        return len(self.ptr) - 1

    def __getitem__(self, v: int) -> np.ndarray:
        return self.idx[self.ptr[v]:self.ptr[v + 1]]


def build_topology(F: np.ndarray, n_vertices: int) -> Topology:
    """Edges (sorted), hinges and boundary half-edges in the order of the half-edges
    (triangle by triangle, edges i→j, j→k, k→i), boundary loops from the smallest
    boundary half-edge on, neighbours sorted. The tables in numba (_half_edges: S_P is
    rebuilt on a third of a crumpling session's frames); a mesh that repeats a
    directed edge (not a consistently oriented manifold) takes the dictionary path."""
    F = np.ascontiguousarray(F, np.int64).reshape(-1, 3)
    ok, edges, hinges, bnd, nb_ptr, nb_idx = _half_edges(F, n_vertices)
    if not ok:
        return _build_topology_dict(F, n_vertices)
    is_b = np.zeros(n_vertices, bool)
    is_b[bnd.ravel()] = True
    flat, ends = _loops_nb(bnd, n_vertices)
    loops = [flat[a:b] for a, b in zip([0] + ends[:-1].tolist(), ends.tolist())]
    return Topology(edges, hinges, bnd, loops, is_b, CSRRows(nb_ptr, nb_idx))


@njit(cache=True)
def _loops_nb(bnd, n):
    """_loops on an (B, 2) array: the loops back to back, and their end offsets."""
    m = bnd.shape[0]
    nxt = np.full(n, -1, np.int64)
    for q in range(m):                    # a vertex leaving twice: the last half-edge, as the dict
        nxt[bnd[q, 0]] = bnd[q, 1]
    key = np.empty(m, np.int64)
    for q in range(m):
        key[q] = bnd[q, 0] * n + bnd[q, 1]
    order = np.argsort(key)               # sorted(bnd): by source, then target
    seen = np.zeros(n, np.bool_)
    flat = np.empty(m, np.int64)
    ends = np.empty(m, np.int64)
    k = nl = 0
    for q in order:
        v = bnd[q, 0]
        if seen[v]:
            continue
        while not seen[v]:
            seen[v] = True
            flat[k] = v
            k += 1
            v = nxt[v]
            if v < 0:
                raise ValueError("a boundary chain that does not close")
        ends[nl] = k
        nl += 1
    return flat[:k].copy(), ends[:nl].copy()


def _loops(bnd: list) -> list:
    """Boundary loops (vertex arrays, ccw) of the directed boundary half-edges."""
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
    return loops


@njit(cache=True)
def _half_edge_keys(F, n):
    """(ok, key, order, sorted keys) of the half-edges of the triangles F: half-edge 3t + e
    is i→j, j→k, k→i for e = 0, 1, 2, keyed a·n + b; ok False when a key repeats (a
    directed edge twice: not a consistently oriented manifold)."""
    T = F.shape[0]
    key = np.empty(3 * T, np.int64)
    for t in range(T):
        i, j, k = F[t, 0], F[t, 1], F[t, 2]
        key[3 * t], key[3 * t + 1], key[3 * t + 2] = i * n + j, j * n + k, k * n + i
    order = np.argsort(key)
    skey = key[order]
    for q in range(1, skey.shape[0]):
        if skey[q] == skey[q - 1]:
            return False, key, order, skey
    return True, key, order, skey


@njit(cache=True)
def _half_edges(F, n):
    """(ok, edges, hinges, boundary half-edges, neighbour CSR) of build_topology; ok False
    when a directed edge repeats. A half-edge a→b of triangle (a, b, c) is the key a·n + b
    with opposite vertex c; its twin b→a is found by binary search in the sorted keys."""
    ok, key, order, skey = _half_edge_keys(F, n)
    if not ok:
        return (False, np.zeros((0, 2), np.int64), np.zeros((0, 4), np.int64), np.zeros((0, 2), np.int64),
                np.zeros(1, np.int64), np.zeros(0, np.int64))
    m = key.shape[0]
    opp = np.empty(m, np.int64)                  # the vertex opposite half-edge 3t + e: F[t, e + 2]
    for q in range(m):
        opp[q] = F[q // 3, (q % 3 + 2) % 3]
    hinges = np.empty((m, 4), np.int64)
    bnd = np.empty((m, 2), np.int64)
    ekey = np.empty(m, np.int64)
    nh = nb = 0
    for q in range(m):
        a, b = key[q] // n, key[q] % n
        ekey[q] = min(a, b) * n + max(a, b)
        r = np.searchsorted(skey, b * n + a)
        if r < m and skey[r] == b * n + a:
            if a < b:
                hinges[nh, 0], hinges[nh, 1], hinges[nh, 2], hinges[nh, 3] = a, b, opp[q], opp[order[r]]
                nh += 1
        else:
            bnd[nb, 0], bnd[nb, 1] = a, b
            nb += 1
    ukey = np.unique(ekey)
    edges = np.empty((ukey.shape[0], 2), np.int64)
    deg = np.zeros(n + 1, np.int64)
    for e in range(ukey.shape[0]):
        a, b = ukey[e] // n, ukey[e] % n
        edges[e, 0], edges[e, 1] = a, b
        deg[a + 1] += 1
        deg[b + 1] += 1
    ptr = np.cumsum(deg)
    fill = ptr[:-1].copy()
    idx = np.empty(2 * ukey.shape[0], np.int64)
    for e in range(ukey.shape[0]):                # edges sorted: each row comes out sorted
        a, b = edges[e, 0], edges[e, 1]
        idx[fill[a]] = b
        fill[a] += 1
        idx[fill[b]] = a
        fill[b] += 1
    return True, edges, hinges[:nh].copy(), bnd[:nb].copy(), ptr, idx


def _build_topology_dict(F: np.ndarray, n_vertices: int) -> Topology:
    """build_topology by dictionaries of half-edges (a repeated directed edge: the last
    triangle's opposite vertex, at the first one's place)."""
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
    nbrs = [set() for _ in range(n_vertices)]
    for a, b in edges:
        nbrs[a].add(b)
        nbrs[b].add(a)
    return Topology(np.array(sorted(edges), np.int64).reshape(-1, 2), np.array(hinges, np.int64).reshape(-1, 4),
                    np.array(bnd, np.int64).reshape(-1, 2), _loops(bnd), is_b,
                    [np.array(sorted(s), np.int64) for s in nbrs])


def edge_triangles(F: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(edges (m, 2) a < b sorted, t0 (m,), t1 (m,)): every undirected edge of the
    triangles F over n vertices, with the first triangle that holds it (in the order
    of the half-edges: edges 0→1 of every triangle, then 1→2, then 2→0) and the
    second, −1 on the boundary."""
    F = np.asarray(F, np.int64).reshape(-1, 3)
    he = np.sort(np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1)
    owner = np.tile(np.arange(len(F)), 3)
    keys, inv, count = np.unique(he[:, 0] * n + he[:, 1], return_inverse=True, return_counts=True)
    edges = np.c_[keys // n, keys % n]
    order = np.argsort(inv, kind="stable")
    first = np.r_[0, np.cumsum(count)[:-1]].astype(np.int64)
    t0 = owner[order[first]]
    t1 = np.where(count == 2, owner[order[np.minimum(first + 1, len(order) - 1)]], -1)
    return edges, t0, t1


@njit(cache=True)
def interior_edge_triangles(F, n):
    """(ok, rows (E, 4) [a, b, t, t']) of every interior edge a < b of the triangles F:
    t holds the half-edge a→b, t' its twin b→a, in the order of the half-edges (as a
    dictionary of half-edges iterates); ok False when a directed edge repeats."""
    ok, key, order, skey = _half_edge_keys(F, n)
    m = key.shape[0]
    rows = np.empty((m, 4), np.int64)
    if not ok:
        return False, rows[:0]
    nr = 0
    for q in range(m):
        a, b = key[q] // n, key[q] % n
        if a < b:
            r = np.searchsorted(skey, b * n + a)
            if r < m and skey[r] == b * n + a:
                rows[nr, 0], rows[nr, 1], rows[nr, 2], rows[nr, 3] = a, b, q // 3, order[r] // 3
                nr += 1
    return True, rows[:nr].copy()


@njit(cache=True)
def union_labels(n_items, pairs, join):
    """Component labels (0, 1, … in the order of their roots) of the union-find over n_items joined along pairs[k] where join[k], in order
    (union: the root of the first under the root of the second; find with path halving)."""
    parent = np.arange(n_items)
    for k in range(pairs.shape[0]):
        if not join[k]:
            continue
        j = pairs[k, 1]                  # parent[find(i)] = find(j): Python finds j first
        while parent[j] != j:
            parent[j] = parent[parent[j]]
            j = parent[j]
        i = pairs[k, 0]
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        parent[i] = j
    roots = np.empty(n_items, np.int64)
    is_root = np.zeros(n_items, np.int64)
    for i in range(n_items):
        r = i
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        roots[i] = r
        is_root[r] = 1
    rank = np.cumsum(is_root) - 1          # labels numbered by root, as np.unique's inverse
    for i in range(n_items):
        roots[i] = rank[roots[i]]
    return roots
