"""Sound-producing events of one frame (Sec. 4.3.2, 4.4).

* Crumpling: a regular grid over the pattern is carried onto the surface
  (barycentric, Fig. 4.10); the mean curvature H at each grid node comes
  from its four direct neighbours. Nodes whose H changed sign since the last
  frame by more than ε (``crumple_threshold``) form events, one per
  connected component with the same change of sign. Amplitude: the sum of
  the curvature changes, each weighted by its grid cell's area (so it does
  not grow with the grid resolution; the thesis' plain sum at a fixed grid).
* Friction: vertices touching the table or the sheet itself, connected by
  mesh edges; one event per component, amplitude its mean sliding speed.
* Tearing: one event per advancing tear tip, from the tearing core (speed).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import ndimage

from paper_ros.geometry.components import components
from paper_ros.geometry.pattern2d import inside_triangles, locate
from paper_ros.sound.surface import SoundSurface

CRUMPLE, FRICTION, TEAR = 0, 1, 2
CONTACT_NONE, CONTACT_TABLE, CONTACT_SELF = 0, 1, 2


@dataclass
class Event:
    kind: int                          # CRUMPLE, FRICTION or TEAR
    amplitude: float                   # see the module doc; >= 0
    position: np.ndarray               # (3,) world
    triangles: np.ndarray              # S_P triangles where it happened (seeds of its resonators)
    contact: int = CONTACT_NONE
    tear_speed: float = 0.0            # m/s
    resonators: list = field(default_factory=list)
    rows: np.ndarray | None = None     # (N, 9) the resonators as rows (centre, normal, size, l_r, l_c) when
                                       # they came as arrays (a SoundEvents message): then no Resonator objects
    region_ids: np.ndarray | None = None   # (N,) with ``rows``: the S_G region of each resonator

    @property
    def resonator_count(self) -> int:
        return len(self.rows) if self.rows is not None else len(self.resonators)

    def resonator_bytes(self) -> bytes:
        """The resonators' packed rows (Resonator.packed, or ``rows``) joined, made on first
        use and kept: an event is a value (a list grown since is re-read)."""
        if self.rows is not None:
            return np.ascontiguousarray(self.rows, float).tobytes()
        cached = self.__dict__.get("_packed")
        if cached is None or cached[0] != len(self.resonators):
            cached = (len(self.resonators), b"".join([r.packed for r in self.resonators]))
            self._packed = cached
        return cached[1]

    def resonator_rows(self) -> np.ndarray:
        """The resonators as rows (N, 9) of centre, normal, size, l_r, l_c."""
        if self.rows is not None:
            return self.rows
        return np.frombuffer(self.resonator_bytes(), float).reshape(-1, 9)


@dataclass
class TearAdvance:
    """One tear tip's progress this frame, as the tearing core reports it."""
    tip: np.ndarray                    # (3,) world
    speed: float                       # m/s
    length: float                      # m torn this frame
    triangle: int = -1                 # S_P triangle at the tip (resonator seed), -1 unknown


def triangle_normals(X: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (T, 3) and areas (T,) of the triangles (X, F)."""
    n = np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]])
    a = np.linalg.norm(n, axis=1)
    return n / np.maximum(a, 1e-300)[:, None], 0.5 * a


def vertex_normals(X: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (n, 3)."""
    n = np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]])
    acc = np.zeros_like(X)
    for k in range(3):
        np.add.at(acc, F[:, k], n)
    return acc / np.maximum(np.linalg.norm(acc, axis=1), 1e-300)[:, None]


def _boundary_segments(F: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Endpoints (k, 2) of the mesh's boundary edges (half-edges without a twin)."""
    half = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]).astype(np.int64)
    n = int(half.max()) + 1 if len(half) else 1
    code = half[:, 0] * n + half[:, 1]
    twin = np.isin(half[:, 1] * n + half[:, 0], code)
    b = half[~twin]
    return P[b[:, 0]], P[b[:, 1]]


def _crosses_any(p: np.ndarray, q: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(…) mask: does segment p–q (…, 2) cross any segment A[k]–B[k]? An end of A–B
    lying on p–q counts (a lip vertex on a grid line); collinear overlaps do not."""
    shape = p.shape[:-1]
    if not len(A):
        return np.zeros(shape, bool)
    f = lambda a: np.ascontiguousarray(a, float).reshape(-1, 2)
    return _crossing_mask(f(p), f(q), f(A), f(B)).reshape(shape)


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _crossing_mask(p, q, A, B):
    """_crosses_any over rows (numba: the grid's ~800 lines against a torn outline's
    ~100 segments, each time S_P changes; numpy's broadcast took ~2 ms of it)."""
    out = np.zeros(p.shape[0], np.bool_)
    for i in range(p.shape[0]):
        px, py, qx, qy = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
        for k in range(A.shape[0]):
            ax, ay, bx, by = A[k, 0], A[k, 1], B[k, 0], B[k, 1]
            d1, d2 = _orient(px, py, qx, qy, ax, ay), _orient(px, py, qx, qy, bx, by)
            d3, d4 = _orient(ax, ay, bx, by, px, py), _orient(ax, ay, bx, by, qx, qy)
            if d1 * d2 <= 0 and d3 * d4 < 0:
                out[i] = True
                break
    return out


class CurvatureGrid:
    """The pattern grid of Fig. 4.10 and its mean curvature, frame after frame."""

    def __init__(self, spacing: float):
        self.h = float(spacing)
        self._key = None
        self.H_prev: np.ndarray | None = None

    def _place(self, s: SoundSurface) -> None:
        """Grid nodes inside the pattern, their triangles and weights (redone when S_P changes)."""

        lo, hi = s.P.min(axis=0), s.P.max(axis=0)
        if self.H_prev is None:  # the grid is fixed in the pattern for the whole session
            self.origin = lo
            self.shape = tuple(int(np.floor((hi[k] - lo[k]) / self.h + 1e-9)) + 1 for k in range(2))
        nu, nv = self.shape
        iu, iv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        uv = self.origin + self.h * np.c_[iu.ravel(), iv.ravel()]
        tri, w = locate(uv, s.P, s.F)
        inside = inside_triangles(uv, s.P, s.F[tri], -1e-9)
        self.tri, self.w = tri, w
        self.inside = inside.reshape(nu, nv)
        # A node has a curvature when it and its four direct neighbours lie on the sheet
        # and no grid edge to them crosses the outline (a tear's lips: the two sides of a
        # cut move apart, and a stencil across it measures the gap, not a bend).
        m = self.inside
        pts = uv.reshape(nu, nv, 2)
        A, B = _boundary_segments(s.F, s.P)
        across_u = _crosses_any(pts[:-1], pts[1:], A, B)          # (nu-1, nv): (i, j)–(i+1, j)
        across_v = _crosses_any(pts[:, :-1], pts[:, 1:], A, B)    # (nu, nv-1): (i, j)–(i, j+1)
        ok = np.zeros_like(m)
        ok[1:-1, 1:-1] = (m[1:-1, 1:-1] & m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]
                          & ~across_u[:-1, 1:-1] & ~across_u[1:, 1:-1] & ~across_v[1:-1, :-1] & ~across_v[1:-1, 1:])
        self.valid = ok
        self._key = s.key()

    def curvature(self, s: SoundSurface) -> tuple[np.ndarray, np.ndarray]:
        """Mean curvature H (nu, nv) at the grid nodes (nan where undefined) and their 3D positions.

        The map pattern → surface is (nearly) isometric, so the Laplace–Beltrami
        operator is the plain Laplacian in pattern coordinates:
        H = ½ n·(x_uu + x_vv), by central differences on the grid.
        """
        if self._key != s.key():
            self._place(s)
        nu, nv = self.shape
        x = np.einsum("kj,kjd->kd", self.w, s.X[s.F[self.tri]]).reshape(nu, nv, 3)
        vn = vertex_normals(s.X, s.F)
        n = np.einsum("kj,kjd->kd", self.w, vn[s.F[self.tri]]).reshape(nu, nv, 3)
        lap = np.zeros_like(x)
        lap[1:-1, 1:-1] = (x[:-2, 1:-1] + x[2:, 1:-1] + x[1:-1, :-2] + x[1:-1, 2:] - 4 * x[1:-1, 1:-1])
        H = 0.5 * np.einsum("ijd,ijd->ij", lap, n) / (self.h * self.h)
        H[~self.valid] = np.nan
        return H, x


class EventDetector:
    """Finds the crumpling and friction events of each frame (stateful: H of the last frame)."""

    def __init__(self, grid_spacing: float = 0.005, crumple_threshold: float = 5.0,
                 friction_min_speed: float = 0.002):
        self.grid = CurvatureGrid(grid_spacing)
        self.eps = float(crumple_threshold)
        self.min_speed = float(friction_min_speed)

    def crumpling(self, s: SoundSurface) -> list[Event]:
        H, x = self.grid.curvature(s)
        prev, self.grid.H_prev = self.grid.H_prev, H
        if prev is None or prev.shape != H.shape:
            return []
        dH = np.abs(H - prev)
        with np.errstate(invalid="ignore"):
            flips = (np.sign(H) != np.sign(prev)) & (dH > self.eps) & np.isfinite(dH)
            up = flips & (H > 0)
        events = []
        cell = self.grid.h ** 2
        tri = self.grid.tri.reshape(H.shape)
        for mask in (up, flips & ~up):
            labels, k = ndimage.label(mask)   # 4-connected components
            for c in range(1, k + 1):
                sel = labels == c
                events.append(Event(CRUMPLE, float(dH[sel].sum() * cell), x[sel].mean(axis=0),
                                    np.unique(tri[sel])))
        return events

    def friction(self, s: SoundSurface) -> list[Event]:
        events = []
        for verts, contact in ((s.table_contacts, CONTACT_TABLE), (s.self_contacts, CONTACT_SELF)):
            if not len(verts) or s.V is None:
                continue
            speed = _sliding_speed(s, verts, contact)
            for comp in _vertex_components(s.F, verts, len(s.X)):
                v = float(speed[comp].mean())
                if v < self.min_speed:
                    continue
                tris = np.nonzero(np.isin(s.F, verts[comp]).any(axis=1))[0]
                events.append(Event(FRICTION, v, s.X[verts[comp]].mean(axis=0), tris, contact))
        return events

    def detect(self, s: SoundSurface, tears: list[TearAdvance] = ()) -> list[Event]:
        """Every event of this frame: crumpling, friction, then tearing."""
        out = self.crumpling(s) + self.friction(s)
        for t in tears:
            if t.length > 0 and np.isfinite(t.speed):
                tris = np.array([t.triangle] if t.triangle >= 0 else [], np.int64)
                out.append(Event(TEAR, float(t.length), np.asarray(t.tip, float), tris, tear_speed=float(t.speed)))
        return out


def _sliding_speed(s: SoundSurface, verts: np.ndarray, contact: int) -> np.ndarray:
    """Speed of each contact vertex along the surface it slides on: the table
    plane, or its own tangent plane for self-contact."""
    v = s.V[verts]
    if contact == CONTACT_TABLE:
        return np.linalg.norm(v[:, :2], axis=1)
    n = vertex_normals(s.X, s.F)[verts]
    return np.linalg.norm(v - np.sum(v * n, axis=1, keepdims=True) * n, axis=1)


def _vertex_components(F: np.ndarray, verts: np.ndarray, n: int) -> list[np.ndarray]:
    """Connected components (as index arrays into ``verts``) of the mesh edges among ``verts``."""
    local = -np.ones(n, np.int64)
    local[verts] = np.arange(len(verts))
    e = np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]
    e = e[(local[e[:, 0]] >= 0) & (local[e[:, 1]] >= 0)]
    lab = components(len(verts), local[e[:, 0]], local[e[:, 1]])
    order = np.argsort(lab, kind="stable")
    return np.split(order, np.cumsum(np.bincount(lab))[:-1])
