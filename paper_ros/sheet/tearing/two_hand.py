"""Procedural two-hand tearing (Sec. 3.2): a sheet lying on a plane, torn by
two hands, each an (index, thumb) pair of points on the sheet.

Each step the hands turn by Δθ1, Δθ2 (measured from their index→thumb
vectors). The tip advances by t = C·(Δθ1·v1 + Δθ2·v2) (Eq. 3.1), v_i the unit
vector from the tip to hand i's thumb, and the fibre walk fills in the
detailed path. The sheet is cut along the tear (mesh_cut.py) and placed:

* the two planar parts — left of the tear up to the ray tip→thumb 1, right
  of it up to the ray tip→thumb 2 — follow their hand rigidly;
* between the two rays lies a generalised cone with apex the tip: its
  directrix C joins the thumbs with two cubic Hermite curves meeting at m,
  tangents along the thumbs' line; m is lifted until each half of C is
  d_T/2 long (the thumbs' pattern distance), then C is turned about the
  thumbs' axis until |m − s| equals its pattern length (Fig. 3.4); every
  point of the wedge lies on its ruling at its pattern distance from s.

The tear starts at a random point of the edge between where the rays
thumb → index of the two hands leave the sheet.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from paper_ros.geometry.topology import build_topology
from paper_ros.sheet.tearing.fibers import FibreTexture, detail_path, extend_detail
from paper_ros.sheet.tearing.mesh_cut import MeshState, cut, insert_path, split_edge


def rigid(p_from: np.ndarray, q_from: np.ndarray, p_to: np.ndarray, q_to: np.ndarray):
    """The 2D rigid motion taking segment p→q onto the direction of p_to→q_to, p onto p_to."""
    a = np.arctan2(*(q_from - p_from)[::-1])
    b = np.arctan2(*(q_to - p_to)[::-1])
    c, s = np.cos(b - a), np.sin(b - a)
    R = np.array([[c, -s], [s, c]])
    return lambda x: (np.asarray(x) - p_from) @ R.T + p_to


def _basis(n: int) -> np.ndarray:
    """(4, n, 1) cubic Hermite basis h00, h10, h01, h11 at n parameters 0 … 1."""
    u = np.linspace(0.0, 1.0, n)[:, None]
    return np.stack([2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u, -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2])


@numba.njit(cache=True)
def _lift(th1, mid, T, half, basis, iterations):
    """Height h of m = mid + h·ẑ at which the Hermite half th1 → m (tangents T) is
    ``half`` long, by bisection on [0, 2·half] (its length grows with h)."""
    n = basis.shape[1]
    lo, hi = 0.0, 2.0 * half
    h = 0.0
    for _ in range(iterations):
        h = 0.5 * (lo + hi)
        L = 0.0
        px, py, pz = th1[0], th1[1], th1[2]
        for i in range(1, n):
            b0, b1, b2, b3 = basis[0, i, 0], basis[1, i, 0], basis[2, i, 0], basis[3, i, 0]
            x = b0 * th1[0] + b1 * T[0] + b2 * mid[0] + b3 * T[0]
            y = b0 * th1[1] + b1 * T[1] + b2 * mid[1] + b3 * T[1]
            z = b0 * th1[2] + b1 * T[2] + b2 * (mid[2] + h) + b3 * T[2]
            L += np.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
            px, py, pz = x, y, z
        if L < half:
            lo = h
        else:
            hi = h
    return h


def directrix(th1: np.ndarray, th2: np.ndarray, d_T: float, s: np.ndarray, ms_len: float,
              tangent: float = 0.5, n: int = 64) -> tuple[np.ndarray, float]:
    """The cone's directrix C (2n−1, 3) from thumb 1 to thumb 2 (Fig. 3.4 b–c) and
    the height of m above the thumbs' midpoint."""
    axis = th2 - th1
    chord = float(np.linalg.norm(axis))
    e = axis / max(chord, 1e-12)
    T = tangent * d_T * e
    mid = 0.5 * (th1 + th2)
    up = np.array([0.0, 0.0, 1.0])
    basis = _basis(n)

    def curve(h: float, phi: float = 0.0) -> np.ndarray:
        m = mid + h * up
        h00, h10, h01, h11 = basis
        c = np.vstack([h00 * th1 + h10 * T + h01 * m + h11 * T, (h00 * m + h10 * T + h01 * th2 + h11 * T)[1:]])
        if phi:
            # turn about the thumbs' axis (Rodrigues)
            v = c - th1
            c = th1 + v * np.cos(phi) + np.cross(e, v) * np.sin(phi) + np.outer(v @ e, e) * (1 - np.cos(phi))
        return c

    # lift m until each half is d_T / 2 long (60 halvings of [0, d_T]: below 1e-18 m)
    h = 0.0 if chord >= d_T else float(_lift(np.asarray(th1, float), np.asarray(mid, float), T, 0.5 * d_T,
                                             basis, 60))
    # turn C about the thumbs' axis so |m − s| keeps its pattern length (m stays above the table)
    phi = np.linspace(-np.pi / 3, np.pi / 3, 241)
    v = mid + h * up - th1
    m = th1 + np.outer(np.cos(phi), v) + np.outer(np.sin(phi), np.cross(e, v)) + \
        np.outer(1 - np.cos(phi), (v @ e) * e)
    phi_best = float(phi[np.argmin(np.abs(np.linalg.norm(m - s, axis=1) - ms_len))])
    return curve(h, phi_best), h


@dataclass
class Hand:
    index: np.ndarray            # pattern points the fingers hold
    thumb: np.ndarray


@dataclass
class TwoHandTear:
    P: np.ndarray                # (n, 2) pattern mesh (cut along the tear)
    F: np.ndarray
    hands: tuple                 # (Hand, Hand): pattern points
    rng: np.random.Generator
    C: float = 0.02              # m per rad: tear speed of Eq. 3.1
    pixel: float = 2.5e-4
    tangent: float = 0.5         # Hermite tangent magnitude × d_T
    tip: np.ndarray = None       # pattern position of the tip
    path: list = field(default_factory=list)
    detail: list = field(default_factory=list)
    X: np.ndarray = None
    curve: np.ndarray = None
    min_step: float = 0.001      # m: the advance accumulates until it is this long, then the mesh is cut
    _angles: np.ndarray = None
    tip_vertex: int = -1
    _pending: np.ndarray = None

    def __post_init__(self):
        lo, hi = self.P.min(axis=0), self.P.max(axis=0)
        self.texture = FibreTexture(lo, hi, self.pixel, 0.002, self.rng)
        self.tip = self._start()
        self.path = [self.tip.copy()]
        self.detail = [self.tip.copy()]
        self.X = np.c_[self.P, np.zeros(len(self.P))]
        self.V = np.zeros_like(self.X)
        m = MeshState.of(self.P, self.F, self.X, self.V)
        # the start point becomes a boundary vertex of the mesh
        v = self._boundary_vertex_at(m, self.tip, split_edge)
        self.P, self.F, self.tip_vertex = m.P, m.F, v
        self.X, self.V = m.X, m.V

    def _start(self) -> np.ndarray:
        """A random point of the edge between where the rays thumb → index leave the sheet."""
        lo, hi = self.P.min(axis=0), self.P.max(axis=0)
        hits = []
        for h in self.hands:
            d = h.index - h.thumb
            ts = [t for k in range(2) for t in ((lo[k] - h.thumb[k]) / d[k], (hi[k] - h.thumb[k]) / d[k])
                  if abs(d[k]) > 1e-12 and t > 0]
            hits.append(h.thumb + min(ts) * d)
        a, b = hits
        return a + self.rng.uniform() * (b - a)

    @staticmethod
    def _boundary_vertex_at(m: MeshState, p: np.ndarray, split_edge) -> int:
        topo = build_topology(m.F, len(m.P))
        best = None
        for a, b in topo.boundary_edges:
            ab = m.P[b] - m.P[a]
            w = float(np.clip((p - m.P[a]) @ ab / (ab @ ab), 0.0, 1.0))
            d = np.linalg.norm(m.P[a] + w * ab - p)
            if best is None or d < best[0]:
                best = (d, a, b, w)
        _, a, b, w = best
        if w < 0.1:
            return int(a)
        if w > 0.9:
            return int(b)
        return split_edge(m, int(a), int(b), w)

    def step(self, hand_poses: tuple) -> float:
        """hand_poses: ((index_xy, thumb_xy), (index_xy, thumb_xy)) on the plane.
        Returns the length torn in this step."""
        ang = np.array([np.arctan2(*(np.asarray(t) - np.asarray(i))[::-1]) for i, t in hand_poses])
        if self._angles is None:
            self._angles = ang
        dtheta = np.abs(np.angle(np.exp(1j * (ang - self._angles))))
        self._angles = ang
        v = [(h.thumb - self.tip) / max(np.linalg.norm(h.thumb - self.tip), 1e-12) for h in self.hands]
        t = self.C * (dtheta[0] * v[0] + dtheta[1] * v[1])          # Eq. 3.1
        self._pending = t if self._pending is None else self._pending + t
        t = self._pending
        torn = 0.0
        if np.linalg.norm(t) >= self.min_step:
            self._pending = None
            m = MeshState.of(self.P, self.F, self.X, self.V)
            chain, _ = insert_path(m, self.tip_vertex, self.tip + t)
            if len(chain) >= 2:
                cut(m, chain)
                new = m.P[chain[-1]].copy()
                self.detail = extend_detail(self.detail, detail_path(self.texture, self.tip, new, 0.5, 0.001))
                torn = float(np.linalg.norm(new - self.tip))
                self.tip, self.tip_vertex = new, chain[-1]
                self.path.append(new.copy())
                self.P, self.F, self.X, self.V = m.P, m.F, m.X, m.V
        self._place(hand_poses)
        return torn

    def _place(self, hand_poses) -> None:
        """3D positions: the planar parts rigidly with their hands, the wedge on the cone."""
        (i1, t1), (i2, t2) = [(np.asarray(i, float), np.asarray(t, float)) for i, t in hand_poses]
        h1, h2 = self.hands
        T1 = rigid(h1.thumb, h1.index, t1, i1)
        T2 = rigid(h2.thumb, h2.index, t2, i2)
        s2 = 0.5 * (T1(self.tip) + T2(self.tip))
        s = np.r_[s2, 0.0]
        self.apex = s
        th1, th2 = np.r_[t1, 0.0], np.r_[t2, 0.0]
        d_T = float(np.linalg.norm(h2.thumb - h1.thumb))
        mbar = 0.5 * (h1.thumb + h2.thumb)
        self.curve, _ = directrix(th1, th2, d_T, s, float(np.linalg.norm(mbar - self.tip)), self.tangent)
        # the curve's arc length parameter, and its pattern counterpart along thumb 1 → thumb 2
        seg = np.linalg.norm(np.diff(self.curve, axis=0), axis=1)
        arc = np.r_[0.0, np.cumsum(seg)]
        a1 = np.arctan2(*(h1.thumb - self.tip)[::-1])
        a2 = np.arctan2(*(h2.thumb - self.tip)[::-1])
        span = (a2 - a1) % (2 * np.pi)
        if span > np.pi:                     # the wedge is the smaller angle between the two rays
            a1, a2, span = a2, a1, 2 * np.pi - span
            first, second = T2, T1
        else:
            first, second = T1, T2
        back = np.arctan2(*(self.path[-2] - self.tip)[::-1]) if len(self.path) > 1 else a1 + np.pi
        # a point just inside each vertex's triangles tells which side of the cut a copy is on
        cen = np.zeros((len(self.P), 2))
        cnt = np.zeros(len(self.P))
        tri_c = self.P[self.F].mean(axis=1)
        for k in range(3):
            np.add.at(cen, self.F[:, k], tri_c)
            np.add.at(cnt, self.F[:, k], 1)
        side_pt = cen / np.maximum(cnt, 1)[:, None]
        d = self.P - self.tip
        ang = np.arctan2(side_pt[:, 1] - self.tip[1], side_pt[:, 0] - self.tip[0])
        rel = (ang - a1) % (2 * np.pi)
        wedge = rel <= span
        X = np.zeros((len(self.P), 3))
        # the wedge: on the ruling through s and the directrix point at the same arc length
        a_th, b_th = (h1.thumb, h2.thumb) if first is T1 else (h2.thumb, h1.thumb)
        u = _ray_segment(self.tip, d[wedge], a_th, b_th)
        L = u * d_T if first is T1 else d_T - u * d_T
        c = np.stack([np.interp(L, arc, self.curve[:, k]) for k in range(3)], axis=1)
        r = np.linalg.norm(d[wedge], axis=1)
        dirn = (c - s) / np.maximum(np.linalg.norm(c - s, axis=1), 1e-12)[:, None]
        X[wedge] = s + r[:, None] * dirn
        # the planar parts: between the back ray and the first ray, or the second
        relb = (back - a1) % (2 * np.pi)
        on_first = ~wedge & (rel > relb)
        on_second = ~wedge & ~on_first
        X[on_first, :2] = first(self.P[on_first])
        X[on_second, :2] = second(self.P[on_second])
        self.X = X


def _ray_segment(o, d, a, b) -> np.ndarray:
    """Parameters u ∈ [0, 1] on a→b where the lines o + λ·d[i] cross it (d (k, 2))."""
    ab = b - a
    d = np.asarray(d, float).reshape(-1, 2)
    den = d[:, 0] * ab[1] - d[:, 1] * ab[0]
    num = (a[0] - o[0]) * d[:, 1] - (a[1] - o[1]) * d[:, 0]
    u = np.where(np.abs(den) > 1e-15, num / np.where(np.abs(den) > 1e-15, den, 1.0), 0.5)
    return np.clip(u, 0.0, 1.0)
