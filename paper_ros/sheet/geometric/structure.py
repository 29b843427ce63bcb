"""The geometric structure S_G (Sec. 2.2.2): flat and curved regions over a
small set of vertices, in the pattern and in 3D.

Vertices are boundary points (corners, the coarse boundary samples, ruling
endpoints, junctions), interior singular points (cone apices: persistent,
never removed) and the points handles grip. Their 3D positions are those of
the same vertices of S_P, which always lists the S_G vertices first, in
order (``Structure.n`` of them).

* A curved region is an ordered list of rulings ``(a, b)`` — two boundary
  vertices, or an interior singular apex ``a`` and a boundary vertex ``b`` —
  with one face (a quad, or a polygon when the boundary between two ruling
  ends has further S_G vertices) between consecutive rulings.
* The rest of the pattern, the flat domain, is triangulated over the S_G
  vertices (``flat_tris``); a flat region is a maximal set of those triangles
  connected across edges whose dihedral angle is ≤ θ0 (Sec. 2.4). Edges
  between flat regions (``sharp``) and degenerate one-ruling regions
  (``creases``) are kept as edges of S_P.

``version`` changes with every change of topology; S_P is rebuilt when it
does (physical_builder.py).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, fields

import numpy as np
import triangle

from paper_ros.geometry.pattern2d import OutlineLoop, point_in_polygon, polygon_area
from paper_ros.geometry.topology import interior_edge_triangles, union_labels
from paper_ros.sheet.geometric.structure_kernels import (
    boundary_arcs,
    ccw_triangles,
    edge_dihedrals,
    face_index,
    face_marks,
    face_polygon,
    face_polygons,
    off_boundary_rows,
    segment_rows,
)

BOUNDARY, SINGULAR, HANDLE, CORNER, COARSE = 1, 2, 4, 8, 16


@dataclass
class CurvedRegion:
    rulings: list            # [(a, b), ...] ordered across the region
    apex: int = -1           # interior singular vertex shared by every ruling, or -1
    rid: int = -1            # stable id (for colours and the audio side)
    settle: list = field(default_factory=lambda: [0, 0])  # frames each end (first, last) may not shrink
    blocked: list = field(default_factory=lambda: [-1, -1])  # S_G version at which growing that end failed
    swings: list = field(default_factory=lambda: [0, 0])  # times each end has shrunk (junctions.py: its settle doubles)
    young: list = field(default_factory=lambda: [0, 0])   # rulings each end grew during its current settle

    def copy(self) -> "CurvedRegion":
        """Every field, its lists copied (a snapshot's region: junctions.py's counters
        included, which a restore must not reset). The field names
        are read once (dataclasses.fields per copy was half a snapshot's time)."""
        d = self.__dict__
        new = object.__new__(CurvedRegion)
        new.__dict__ = {k: list(d[k]) if type(d[k]) is list else d[k] for k in _REGION_FIELDS}
        return new


_REGION_FIELDS = tuple(f.name for f in fields(CurvedRegion))


def edge_key(a: int, b: int) -> tuple[int, int]:
    return (a, b) if a < b else (b, a)


@dataclass
class Structure:
    loop: OutlineLoop
    uv: np.ndarray                    # (n, 2)
    x: np.ndarray                     # (n, 3)
    flags: np.ndarray                 # (n,) bit set of BOUNDARY, SINGULAR, HANDLE, CORNER, COARSE
    s: np.ndarray                     # (n,) outline parameter (nan inside)
    curved: list = field(default_factory=list)
    creases: set = field(default_factory=set)
    crease_rest: dict = field(default_factory=dict)   # pre-set creases: edge → rest dihedral angle (rad)
    sharp: set = field(default_factory=set)
    flat_tris: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))
    version: int = 0
    next_rid: int = 0
    e_sing_log: list = field(default_factory=list)    # (singular vertex, e_sing pattern ends) as inserted
    failed_rulings: set = field(default_factory=set)  # (version, region, ruling) where no singular point fitted
    first_loop: OutlineLoop | None = None             # the outline before any tear (lips are the rest)
    slits: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))   # tear lips (tear_remesh.py)
    _cache: dict = field(default_factory=dict, repr=False)
    _faces: dict = field(default_factory=dict, repr=False)   # region_faces' memo (_face_memo)

    # ----------------------------------------------------------------- build
    @classmethod
    def initial(cls, outline: np.ndarray, rho_coarse: float, z: float) -> "Structure":
        """Flat sheet: the outline's corners and ``rho_coarse`` samples per metre
        of boundary (Sec. 2.6.1 samples a 10 cm square with 12 vertices)."""
        loop = OutlineLoop(outline)
        params, flags = [], []
        for i, L in enumerate(loop.seg_len):
            k = max(1, int(round(L * rho_coarse)))
            for j in range(k):
                params.append(loop.cum[i] + L * j / k)
                flags.append(BOUNDARY | COARSE | (CORNER if j == 0 else 0))
        s = np.array(params)
        uv = loop.point(s)
        sg = cls(loop, uv, np.c_[uv, np.full(len(uv), z)], np.array(flags, np.int64), s, first_loop=loop)
        sg.retriangulate()
        return sg

    @property
    def n(self) -> int:
        return len(self.uv)

    def touch(self) -> None:
        """Record a change of topology: S_P is rebuilt, cached queries recomputed.
        Every edit of vertices, rulings, creases, sharp edges or flat_tris calls it
        (touch_flat: an edit of flat_tris alone)."""
        self.version += 1
        self._cache.clear()
        self._tri_sig = None

    # the cached queries that read flat_tris
    FLAT_CACHE = ("flat_edges", "flat_regions", "ruling_tests", "flat_keys", "flat_inradius")

    def touch_flat(self) -> None:
        """Record a change of flat_tris alone (a retriangulation, an edge flip): S_P is
        rebuilt, but the queries on the boundary and the curved regions stay cached."""
        self.version += 1
        for key in self.FLAT_CACHE:
            self._cache.pop(key, None)
        self._tri_sig = None

    def __deepcopy__(self, memo) -> "Structure":
        """A snapshot for undoing edits: arrays, regions and their lists, sets and
        dicts copied; the outline loops shared (they are replaced, never changed);
        derived queries (the cache) recomputed on demand. copy.deepcopy's generic
        walk took ~2 ms a snapshot."""
        out = object.__new__(type(self))
        for k, v in self.__dict__.items():
            if isinstance(v, np.ndarray):
                v = v.copy()
            elif isinstance(v, OutlineLoop):
                pass
            elif k == "_cache":
                v = {}
            elif k == "_tri_sig":
                pass                      # immutable: shared
            elif k == "curved":
                v = [c.copy() for c in v]
            elif isinstance(v, (set, dict, list)):
                v = copy.copy(v)          # of tuples, numbers and arrays no edit changes in place
            else:
                v = copy.deepcopy(v, memo)
            out.__dict__[k] = v
        return out

    def restore(self, snap: "Structure") -> None:
        """Back to a deep copy taken earlier, version included: nothing changed."""
        self.__dict__.update(snap.__dict__)

    def mark(self) -> tuple:
        """What undo_vertices() goes back to: the vertices and the version, before a
        trial that may only add vertices (rulings are the caller's to put back)."""
        return self.n, self.version, self._tri_sig, self.flags.copy(), self._faces

    def undo_vertices(self, mark: tuple) -> None:
        """Back to mark(): the vertices added since are dropped (nothing may use them)
        and the version is the old one, so a trial that was refused leaves S_G as it
        was and S_P is not rebuilt for it."""
        n, version, tri_sig, flags, faces = mark
        self.uv, self.x, self.flags, self.s = self.uv[:n], self.x[:n], flags, self.s[:n]
        self._cache.clear()
        self.version, self._tri_sig, self._faces = version, tri_sig, faces

    def memo(self, name, fn):
        """fn(), computed once until S_G next changes (what the stages derive from S_G
        and read several times a frame: obstacles, ruling tests, face edges, …)."""
        if name not in self._cache:
            self._cache[name] = fn()
        return self._cache[name]

    def add_vertex(self, uv: np.ndarray, x: np.ndarray, flags: int, tol: float = 1e-7) -> int:
        """Index of the vertex at uv (an existing one within tol gains the flags)."""
        uv = np.asarray(uv, float)
        if self.n:
            d = np.linalg.norm(self.uv - uv, axis=1)
            i = int(np.argmin(d))
            if d[i] < tol:
                self.flags[i] |= flags
                return i
        s = np.nan
        if flags & BOUNDARY:
            s, _ = self.loop.param(uv)
        self.uv = np.vstack([self.uv, uv[None]])
        self.x = np.vstack([self.x, np.asarray(x, float)[None]])
        self.flags = np.append(self.flags, np.int64(flags))
        self.s = np.append(self.s, float(s))
        self.touch()
        return self.n - 1

    def new_curved(self, rulings: list, apex: int = -1) -> CurvedRegion:
        c = CurvedRegion(list(rulings), apex, self.next_rid)
        self.next_rid += 1
        self.curved.append(c)
        self.touch()
        return c

    # ------------------------------------------------------------- boundary
    def boundary_ids(self) -> np.ndarray:
        def compute():
            ids = np.nonzero(self.flags & BOUNDARY)[0]
            return ids[np.argsort(self.s[ids], kind="stable")]
        return self.memo("boundary_ids", compute)

    def boundary_chain(self, p: int, q: int, avoid: tuple = ()) -> list:
        """S_G boundary vertices strictly between p and q along the outline, on
        the arc that contains none of ``avoid`` (the shorter arc when both do
        or neither does)."""
        ids = self.boundary_ids()
        sp, sq = self.s[p], self.s[q]
        fwd, bwd = boundary_arcs(ids, self.s[ids], float(sp), float(sq), float(self.loop.perimeter))
        fwd, bwd = fwd.tolist(), bwd.tolist()
        av = [a for a in avoid if a not in (p, q)]
        f_bad = any(a in fwd for a in av)
        b_bad = any(a in bwd for a in av)
        if f_bad != b_bad:
            return bwd if f_bad else fwd
        return fwd if self.loop.arc(sp, sq) <= self.loop.arc(sq, sp) else bwd

    # ---------------------------------------------------------------- faces
    def region_faces(self, c: CurvedRegion) -> list:
        """Polygons (vertex id lists, ccw in the pattern) between consecutive rulings.
        The lists are the memo's own (_face_memo): read them, do not edit them."""
        memo = self._face_memo()
        out = []
        for (a0, b0), (a1, b1) in zip(c.rulings[:-1], c.rulings[1:]):
            key = (a0, b0, a1, b1)
            poly = memo.get(key, False)
            if poly is False:
                poly = memo[key] = self._face_between(a0, b0, a1, b1)
            if poly is not None:
                out.append(poly)
        return out

    def _face_between(self, a0: int, b0: int, a1: int, b1: int) -> list | None:
        """The face between rulings (a0, b0) and (a1, b1), ccw; None when it is degenerate
        (one numba call, face_polygon: S_P's rebuilds recompute a few dozen a frame)."""
        poly, turn = face_polygon(self.boundary_ids(), self.s, np.ascontiguousarray(self.uv, float),
                                float(self.loop.perimeter), a0, b0, a1, b1)
        if turn == 0:
            return None
        poly = poly.tolist()
        if turn == 2:                     # past pairwise_shoelace's 128 vertices: numpy's sum
            turn = -1 if polygon_area(self.uv[poly]) < 0 else 1
        return poly[::-1] if turn < 0 else poly

    def _face_memo(self) -> dict:
        """Faces by ruling pair. A face depends only on its two rulings, the boundary (its
        vertices in order, their outline parameters and pattern positions, the outline) and
        the pattern position of an apex, so the memo outlives edits elsewhere (touch()) while
        the boundary stays. Interior vertices never move in the pattern and keep their ids
        until compact(), which clears the memo."""
        memo = self._cache.get("face_memo")
        if memo is None:
            ids = self.boundary_ids()
            sig = (ids.tobytes(), self.s[ids].tobytes(), self.uv[ids].tobytes())
            if self._faces.get("loop") is self.loop and self._faces.get("sig") == sig:
                memo = self._faces["faces"]
            else:
                memo = {}
                self._faces = {"loop": self.loop, "sig": sig, "faces": memo}
            self._cache["face_memo"] = memo
        return memo

    def region_consistent(self, rulings: list, apex: int = -1) -> bool:
        """Do these rulings make faces that tile their region without overlap?
        (The faces' areas add up to the area of the region's outline: first
        ruling, one side's boundary chain, last ruling, the other side's.)"""
        if len(rulings) < 2:
            return False
        faces = self.region_faces(CurvedRegion(list(rulings), apex))
        total = sum(abs(polygon_area(self.uv[f])) for f in faces)
        (a0, b0), (a1, b1) = rulings[0], rulings[-1]
        side_a = [a0] if a0 == a1 else [a0] + self._chain_along(rulings, 0) + [a1]
        side_b = [b1] if b0 == b1 else [b1] + self._chain_along(rulings[::-1], 1) + [b0]
        outline = side_a + side_b
        outline = [v for i, v in enumerate(outline) if v != outline[i - 1]]
        if len(outline) < 3:
            return False
        hull = abs(polygon_area(self.uv[outline]))
        return hull > 0 and abs(total - hull) <= 1e-9 + 1e-6 * hull

    def _chain_along(self, rulings: list, side: int) -> list:
        """Boundary vertices strictly between the first and last endpoints of one
        side, following the rulings' order face by face."""
        out = []
        for r0, r1 in zip(rulings[:-1], rulings[1:]):
            p, q = r0[side], r1[side]
            if p != q:
                other = (r0[1 - side], r1[1 - side])
                out += self.boundary_chain(p, q, other) + [q]
        if out and out[-1] == rulings[-1][side]:
            out = out[:-1]
        return [v for i, v in enumerate(out) if i == 0 or v != out[i - 1]]

    def holds_obstacle(self, c: CurvedRegion) -> bool:
        """Does an interior vertex other than c's apex (a singular point, an
        interior grip) lie inside one of c's faces?"""
        obs = [o for o in self.interior_obstacles() if o != c.apex]
        if not obs:
            return False
        for f in self.region_faces(c):
            if any(o not in f and point_in_polygon(self.uv[o], self.uv[f]) for o in obs):
                return True
        return False

    def curved_faces(self) -> list:
        """[(region index, polygon), ...] over all curved regions (region_faces of each;
        the faces not in the memo made in one numba call)."""
        return self.memo("faces", self._all_faces)

    def _all_faces(self) -> list:
        memo = self._face_memo()
        pairs = [[(a0, b0, a1, b1) for (a0, b0), (a1, b1) in zip(c.rulings[:-1], c.rulings[1:])]
                 for c in self.curved]
        missing = list(dict.fromkeys(key for keys in pairs for key in keys if key not in memo))
        if missing:
            memo.update(zip(missing, self._faces_between(missing)))
        return [(k, memo[key]) for k, keys in enumerate(pairs) for key in keys if memo[key] is not None]

    def _faces_between(self, quads: list) -> list:
        """_face_between of each (a0, b0, a1, b1) of quads, in one numba call."""
        flat, ends, turns = face_polygons(self.boundary_ids(), self.s, np.ascontiguousarray(self.uv, float),
                                        float(self.loop.perimeter), np.array(quads, np.int64).reshape(-1, 4))
        flat, out, start = flat.tolist(), [], 0
        for end, turn in zip(ends.tolist(), turns.tolist()):
            poly, start = flat[start:end], end
            if turn == 0:
                out.append(None)
                continue
            if turn == 2:                 # past pairwise_shoelace's 128 vertices: numpy's sum
                turn = -1 if polygon_area(self.uv[poly]) < 0 else 1
            out.append(poly[::-1] if turn < 0 else poly)
        return out

    def curved_face_index(self) -> tuple[np.ndarray, np.ndarray]:
        """curved_faces() as face_index's arrays: (vertex ids back to back, end offsets)."""
        return self.memo("face_index", lambda: face_index(self.curved_faces()))

    def rulings(self) -> list:
        return [r for c in self.curved for r in c.rulings]

    def ruling_vertices(self) -> set:
        return {v for r in self.rulings() for v in r}

    def boundary_edges(self) -> list:
        """Consecutive boundary vertices (a, b) along the outline, as Python ints (the
        cache's own list: read it, do not edit it)."""
        def compute():
            ids = self.boundary_ids().tolist()
            return [(ids[i], ids[(i + 1) % len(ids)]) for i in range(len(ids))]
        return self.memo("boundary_edges", compute)

    def segment_array(self) -> np.ndarray:
        """np.array(sorted(self.segments())) as (k, 2) int64, in one numba call (cached)."""
        def compute():
            cut = np.array(list(self.creases | self.sharp), np.int64).reshape(-1, 2)
            return segment_rows(self.boundary_ids(), *self.curved_face_index(), cut)
        return self.memo("segment_array", compute)

    def inner_segment_array(self) -> np.ndarray:
        """segment_array() without the boundary edges (cached)."""
        return self.memo("inner_segments", lambda: off_boundary_rows(self.segment_array(), self.boundary_ids(),
                                                                    max(self.n, 1)))

    def segments(self) -> set:
        """Every edge S_P must keep: the boundary, curved faces, creases, sharp edges."""
        def compute():
            seg = {edge_key(*e) for e in self.boundary_edges()}
            for _, f in self.curved_faces():
                for i in range(len(f)):
                    seg.add(edge_key(f[i - 1], f[i]))
            return seg | self.creases | self.sharp
        return set(self.memo("segments", compute))

    # ------------------------------------------------------------ flat part
    def retriangulate(self) -> None:
        """Constrained Delaunay triangulation of the flat domain over the S_G
        vertices (curved faces are left out). Asked again with nothing edited since
        (no touch, the same vertices, regions, creases and sharp edges: a stage that
        retriangulated, then the layer's step), the triangulation is kept: the same
        input gives the same triangles. The version and caches change as if it ran."""
        sig = self._triangulation_input()
        kept = self.__dict__.get("_tri_sig")
        self.touch()
        if kept is not None and kept[0] == sig and kept[1] == self.flat_tris.tobytes():
            self.touch_flat()
            self._tri_sig = kept
            return
        faces = self.curved_faces()
        seg = self.segment_array()
        # Edges of the current flat triangulation that are sharp stay (self.sharp) — the rest is free.
        data = {"vertices": self.uv, "segments": seg}
        if faces:
            # One region mark per curved face, at the mean of its vertices.
            data["regions"] = face_marks(self.uv, *self.curved_face_index())
        holes = bool(faces)
        out = triangle.triangulate(data, "pAQ" if holes else "pQ")
        if len(out["vertices"]) != self.n:
            raise ValueError("S_G triangulation needed extra vertices: crossing constraints")
        T = np.asarray(out["triangles"], np.int64)
        if holes:
            T = T[np.asarray(out["triangle_attributes"]).ravel() < 0.5]
        T = ccw_triangles(self.uv, T)
        self.flat_tris = T
        self.touch_flat()
        self._tri_sig = (sig, T.tobytes())

    def _triangulation_input(self) -> tuple:
        """What retriangulate reads: the outline, the vertices (pattern, flags, outline
        parameters), the curved regions, creases and sharp edges."""
        return (self.loop.poly.tobytes(), self.uv.tobytes(), self.flags.tobytes(), self.s.tobytes(),
                tuple((tuple(map(tuple, c.rulings)), c.apex) for c in self.curved),
                frozenset(self.creases), frozenset(self.sharp))

    def flat_edges(self) -> np.ndarray:
        """Interior edges of the flat triangulation as (E, 4) [a, b, t0, t1] (cached)."""
        def compute():
            T = np.ascontiguousarray(self.flat_tris, np.int64).reshape(-1, 3)
            ok, rows = interior_edge_triangles(T, max(self.n, 1))
            if ok:
                return rows
            half = {}                    # a directed edge twice: the dictionary's answer
            for t, (i, j, k) in enumerate(T.tolist()):
                for a, b in ((i, j), (j, k), (k, i)):
                    half[(a, b)] = t
            rows = [(a, b, t, half[(b, a)]) for (a, b), t in half.items() if a < b and (b, a) in half]
            return np.array(rows, np.int64).reshape(-1, 4)
        return self.memo("flat_edges", compute)

    def flat_edge_dihedrals(self) -> tuple[np.ndarray, np.ndarray]:
        """Interior edges of the flat triangulation as (E, 4) [a, b, t0, t1] and
        their unsigned dihedral angles from the 3D positions."""
        T = self.flat_tris
        E = self.flat_edges()
        if not len(E):
            return E, np.zeros(0)
        return E, edge_dihedrals(np.ascontiguousarray(self.x, float), np.ascontiguousarray(T, np.int64), E)

    def flat_regions(self) -> np.ndarray:
        """(m,) region label per flat triangle: components across non-sharp, non-crease edges (cached)."""
        return self.memo("flat_regions", self._flat_regions)

    def _flat_regions(self) -> np.ndarray:
        """Union-find of the flat triangles across their shared edges but the sharp
        ones and creases (union_labels), labels numbered by root."""
        E = self.flat_edges()
        cut = self.sharp | self.creases
        join = np.ones(len(E), np.bool_)
        if cut and len(E):
            n = max(self.n, 1)
            keys = np.array([a * n + b for a, b in cut], np.int64)      # edge_key order: a < b
            join = ~np.isin(E[:, 0] * n + E[:, 1], keys)
        return union_labels(len(self.flat_tris), np.ascontiguousarray(E[:, 2:4]), join)

    # ------------------------------------------------------------- clean-up
    def compact(self, keep_extra: set = frozenset()) -> np.ndarray | None:
        """Drop vertices nothing needs any more (a boundary point that has lost
        its ruling, a released interior grip). Returns the old→new map (−1
        removed) or None when nothing changed."""
        used = self.ruling_vertices() | {v for e in self.creases for v in e} | set(keep_extra)
        keep = (self.flags[:self.n] & (SINGULAR | CORNER | COARSE | HANDLE)) != 0
        keep[[i for i in used if 0 <= i < self.n]] = True
        if keep.all():
            return None
        remap = -np.ones(self.n, np.int64)
        remap[keep] = np.arange(int(keep.sum()))
        self._faces = {}                  # ids change meaning: the face memo goes
        self.uv, self.x, self.flags, self.s = self.uv[keep], self.x[keep], self.flags[keep], self.s[keep]
        for c in self.curved:
            c.rulings = [(int(remap[a]), int(remap[b])) for a, b in c.rulings]
            c.apex = int(remap[c.apex]) if c.apex >= 0 else -1
        self.touch()
        self.creases = {edge_key(int(remap[a]), int(remap[b])) for a, b in self.creases}
        self.crease_rest = {edge_key(int(remap[a]), int(remap[b])): v for (a, b), v in self.crease_rest.items()}
        self.sharp = {edge_key(int(remap[a]), int(remap[b])) for a, b in self.sharp
                      if remap[a] >= 0 and remap[b] >= 0}
        self.retriangulate()
        return remap

    # -------------------------------------------------------------- queries
    def coverage(self) -> tuple[float, float]:
        """(area of the flat triangles and curved faces, area of the outline):
        equal when the regions tile the pattern."""
        T = self.flat_tris
        a, b, c = self.uv[T[:, 0]], self.uv[T[:, 1]], self.uv[T[:, 2]]
        flat = 0.5 * float(np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum())
        curved = sum(abs(polygon_area(self.uv[f])) for _, f in self.curved_faces())
        return flat + curved, abs(polygon_area(self.loop.poly))

    def tiles(self, rel: float = 1e-6) -> bool:
        covered, area = self.coverage()
        return abs(covered - area) <= rel * area

    def singular(self) -> np.ndarray:
        return np.nonzero(self.flags & SINGULAR)[0]

    def junctions(self) -> np.ndarray:
        """Boundary vertices where a curved region meets a flat one (ends of border rulings)."""
        out = set()
        for c in self.curved:
            for r in (c.rulings[0], c.rulings[-1]):
                out.update(v for v in r if self.flags[v] & BOUNDARY)
        return np.array(sorted(out), np.int64)

    def interior_obstacles(self) -> np.ndarray:
        """Interior vertices no new ruling may pass through: singular points and grips."""
        return np.nonzero(~(self.flags & BOUNDARY).astype(bool))[0]


def n_rulings(length: float, rho_bound: float) -> int:
    """Rulings across a span of boundary so the samples keep ρ_bound (≥ 2: the two borders)."""
    return max(2, int(math.ceil(length * rho_bound - 1e-9)) + 1)
