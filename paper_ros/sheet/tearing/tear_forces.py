"""The tear criterion at one candidate point (Sec. 3.3.3, Eq. 3.3–3.4).

The in-plane (stretching) forces that the triangles around s exert on it are
split into two opposite clusters by the iterative bisector split: start with
b⁰ = t (the expected tear direction), cut the forces by the plane through n
(the surface normal at s) and b^i, sum each side, let b^{i+1} bisect the two
sums; stop when b settles, at most 10 iterations. The two sums, mapped to the
pattern, act like Roman's two pulling points: the energy release rate is
E_r = (|F_left| + |F_right|)·cos(θ/2), θ the angle between them, and the tear
advances along the bisector of the directions *away* from them.

A sheet of paper is inextensible but buckles under the least compression, so
it carries tension only (tension-field theory): each triangle's force on s
is made from the positive part of its stress (the second Piola–Kirchhoff
stress S of the StVK membrane with its negative principal values cut to
zero), f = −A·F·S⁺·∇N_s. A compressed sheet therefore never tears.

Where a running tear goes. The thesis' S_P is coarse: the triangles at a tip
reach centimetres, to where the sheet's tension runs along the lines from the
pulling points, and the bisector of those two pulls is Roman's hyperbola
tangent (Fig. 3.13). Our S_P is refined at a tip (its triangles reach ~4 mm);
there they see the crack's own opening field: two nearly opposite pulls
across the slit, whose bisector is set by how far they miss being opposite,
and swings by ±10–20°. So a tip's direction is taken from
the pulls of the sheet within ``tear_force_radius`` of it (pull_forces): each
triangle of that disc pulls the tip with its tensile traction towards it,
and the same bisector split, in the pattern, gives the two pulls: their
angle θ is Roman's angle between SA and SB. In E_r = (|F_left| + |F_right|)·
cos(θ/2) the forces' sizes stay those of the tip's own triangles (how hard the
sheet pulls at the tip, what E_f = C·T·D was set against); only θ comes from
the disc. With the tip's own θ, a straight tear pulled symmetrically has two
exactly opposite forces and E_r ≈ 0 however hard it is pulled (tear_equidistant
stalled from frame 80 to 165, at up to 6.4 % strain, with the disc's direction alone).

The ring's size. A triangle's force on a vertex is its stress times half the
edge opposite it (A·|∇N| = that edge / 2), so the same tension gives forces
in proportion to the size of the vertex's ring. The thesis' S_P is roughly
uniform, so one C fits every candidate; ours is not: S_P is coarse over S_G's
flat regions (rings of 3–6 cm at junctions and grip edges) and refined at a
notch (2–3 mm). Read as they come, the coarse rings passed the test under a
tension the notch did not (tears started at junctions while the sheet was
only crumpled). So E_r is read at one ring size, ``tear_ref_length``: each
force × tear_ref_length / the mean length of the candidate's edges. C was set
on the physical layer's default mesh, whose notch ring is ~9 mm (the default).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass
class TearTest:
    vertex: int
    E_r: float                 # energy release rate (N)
    E_f: float                 # fracture energy (N)
    direction: np.ndarray      # (2,) unit, pattern: where the tear would go
    F_left: np.ndarray         # (2,) pattern forces of the two clusters
    F_right: np.ndarray
    iterations: int
    kind: str = ""             # candidate kind (tearing.TIP, CORNER, FINGER, JUNCTION)

    @property
    def tears(self) -> bool:
        return self.E_r >= self.E_f and self.E_r > 0.0


@numba.njit(cache=True)
def _deformation(X, F, G, t):
    """The 3×2 deformation gradient of triangle t (pattern → 3D)."""
    Fd = np.zeros((3, 2))
    for a in range(3):
        ia = F[t, a]
        for i in range(3):
            for j in range(2):
                Fd[i, j] += X[ia, i] * G[t, a, j]
    return Fd


@numba.njit(cache=True)
def _positive_stress(Fd, mu, lam):
    """(p00, p01, p11): the StVK second Piola–Kirchhoff stress of Fd with its
    negative principal values cut to zero (all zero when nothing is in tension)."""
    C = Fd.T @ Fd
    e00, e01, e11 = 0.5 * (C[0, 0] - 1.0), 0.5 * C[0, 1], 0.5 * (C[1, 1] - 1.0)
    tr = e00 + e11
    s00, s01, s11 = 2 * mu * e00 + lam * tr, 2 * mu * e01, 2 * mu * e11 + lam * tr
    # positive part of the symmetric 2×2 stress (closed-form eigen-decomposition)
    m, d = 0.5 * (s00 + s11), np.sqrt(0.25 * (s00 - s11) ** 2 + s01 * s01)
    l1, l2 = m + d, m - d
    if l1 <= 0.0:
        return 0.0, 0.0, 0.0
    if d < 1e-300:
        return l1, 0.0, l1
    # eigenvector of l1: (l1 - s11, s01), or (s01, l1 - s00) when that one vanishes
    # (s01 = 0 with s11 > s00: the first is (0, 0), the second (0, s11 - s00))
    vx, vy = l1 - s11, s01
    nv = np.sqrt(vx * vx + vy * vy)
    if nv < 1e-300:
        vx, vy = s01, l1 - s00
        nv = np.sqrt(vx * vx + vy * vy)
    vx, vy = vx / nv, vy / nv
    a1, a2 = l1, max(l2, 0.0)
    return a1 * vx * vx + a2 * vy * vy, (a1 - a2) * vx * vy, a1 * vy * vy + a2 * vx * vx


@numba.njit(cache=True)
def tension_forces(X, P, F, G, area, mu, lam, tris, v):
    """Tensile stretching forces on vertex v from each triangle of ``tris``:
    3D (k, 3) and mapped to the pattern (k, 2) by that triangle's tangent map."""
    k = tris.shape[0]
    f3 = np.zeros((k, 3))
    f2 = np.zeros((k, 2))
    keep = np.zeros(k, np.bool_)
    for r in range(k):
        t = tris[r]
        i0, i1, i2 = F[t, 0], F[t, 1], F[t, 2]
        Fd = _deformation(X, F, G, t)
        p00, p01, p11 = _positive_stress(Fd, mu, lam)
        if p00 == 0.0 and p01 == 0.0 and p11 == 0.0:
            continue
        loc = 0 if v == i0 else (1 if v == i1 else 2)
        g0, g1 = G[t, loc, 0], G[t, loc, 1]
        q0, q1 = p00 * g0 + p01 * g1, p01 * g0 + p11 * g1
        for i in range(3):
            f3[r, i] = -area[t] * (Fd[i, 0] * q0 + Fd[i, 1] * q1)
        # pattern map Dm (DsᵀDs)⁻¹ Dsᵀ of the tangent plane
        ds1 = X[i1] - X[i0]
        ds2 = X[i2] - X[i0]
        a11, a12, a22 = ds1 @ ds1, ds1 @ ds2, ds2 @ ds2
        det = a11 * a22 - a12 * a12
        if det <= 1e-300:
            continue
        b1, b2 = ds1 @ f3[r], ds2 @ f3[r]
        c1 = (a22 * b1 - a12 * b2) / det
        c2 = (-a12 * b1 + a11 * b2) / det
        for j in range(2):
            f2[r, j] = (P[i1, j] - P[i0, j]) * c1 + (P[i2, j] - P[i0, j]) * c2
        keep[r] = True
    return f3[keep], f2[keep]


@numba.njit(cache=True)
def pull_forces(X, P, F, G, area, mu, lam, tris, starts, v, radius):
    """The pulls on v from the sheet around it (pattern, (k, 2)): every triangle
    whose pattern centroid lies within ``radius`` of v and that the sheet joins to
    v inside that disc (a walk over shared vertices from v's own triangles, so a
    piece torn off or a lip reached only around another tear does not pull) pulls v
    with its tensile traction towards v, f = A·S⁺·u / radius, u the unit vector
    from v to its centroid (for a triangle at v of size ~radius this is its force
    −A·S⁺·∇N_v of tension_forces)."""
    nt = F.shape[0]
    seen_t = np.zeros(nt, np.bool_)
    seen_v = np.zeros(P.shape[0], np.bool_)
    queue = np.empty(P.shape[0], np.int64)
    queue[0] = v
    seen_v[v] = True
    head, tail = 0, 1
    out = np.zeros((nt, 2))
    k = 0
    r2 = radius * radius
    while head < tail:
        w = queue[head]
        head += 1
        for t in tris[starts[w]:starts[w + 1]]:
            if seen_t[t]:
                continue
            seen_t[t] = True
            cx = (P[F[t, 0], 0] + P[F[t, 1], 0] + P[F[t, 2], 0]) / 3.0 - P[v, 0]
            cy = (P[F[t, 0], 1] + P[F[t, 1], 1] + P[F[t, 2], 1]) / 3.0 - P[v, 1]
            d2 = cx * cx + cy * cy
            if d2 >= r2:
                continue
            for a in range(3):
                ia = F[t, a]
                if not seen_v[ia]:
                    seen_v[ia] = True
                    queue[tail] = ia
                    tail += 1
            p00, p01, p11 = _positive_stress(_deformation(X, F, G, t), mu, lam)
            if (p00 == 0.0 and p01 == 0.0 and p11 == 0.0) or d2 == 0.0:
                continue
            d = np.sqrt(d2)
            ux, uy = cx / d, cy / d
            out[k, 0] = area[t] * (p00 * ux + p01 * uy) / radius
            out[k, 1] = area[t] * (p01 * ux + p11 * uy) / radius
            k += 1
    return out[:k]


@numba.njit(cache=True)
def pull_test(pulls, t):
    """Roman's geometry from the pulls (k, 2): the bisector split (in the pattern,
    started from t) into F_left and F_right, the opening cos(θ/2) of Eq. 3.4 (θ
    the angle between them), and the direction away from both, on the side of t (a
    tip does not turn back into its own slit). Pulls that do not form two
    clusters open nothing (0) and leave t.
    Returns (cos(θ/2), direction, F_left, F_right, iterations)."""
    k = pulls.shape[0]
    f3 = np.zeros((k, 3))
    f3[:, :2] = pulls
    b0 = np.array([t[0], t[1], 0.0])
    left, _, _, it = cluster(f3, b0, np.array([0.0, 0.0, 1.0]))
    fl, fr = side_sums(pulls, left)
    nl, nr = np.sqrt(fl @ fl), np.sqrt(fr @ fr)
    if nl == 0.0 or nr == 0.0:
        return 0.0, t.copy(), fl, fr, it
    cth = min(max(fl @ fr / (nl * nr), -1.0), 1.0)
    opening = np.cos(0.5 * np.arccos(cth))
    away = -(fl / nl + fr / nr)
    na = np.sqrt(away @ away)
    if na < 1e-12:
        return opening, t.copy(), fl, fr, it
    away /= na
    if away @ t < 0.0:
        away = -away
    return opening, away, fl, fr, it


@numba.njit(cache=True)
def side_sums(forces, left):
    """(the sum of the rows of ``forces`` where ``left``, the sum of the others), added in row order."""
    fl = np.zeros(forces.shape[1])
    fr = np.zeros(forces.shape[1])
    for r in range(forces.shape[0]):
        if left[r]:
            fl += forces[r]
        else:
            fr += forces[r]
    return fl, fr


@numba.njit(cache=True)
def cluster(forces, b0, n, iterations=10):
    """Iterative bisector split of ``forces`` (k, 3) around the surface normal n.
    Returns (left mask, right mask, b, iterations used)."""
    k = forces.shape[0]
    b = b0 / max(np.sqrt(b0 @ b0), 1e-300)
    left = np.zeros(k, np.bool_)
    it = 0
    for it in range(1, iterations + 1):
        d = np.cross(b, n)
        new_left = forces @ d > 0.0
        Fl, Fr = side_sums(forces, new_left)
        nl, nr = np.sqrt(Fl @ Fl), np.sqrt(Fr @ Fr)
        if nl == 0.0 or nr == 0.0:
            left = new_left
            break
        nb = Fl / nl + Fr / nr
        nn = np.sqrt(nb @ nb)
        if nn < 1e-12:                                # exactly opposite: keep the plane
            left = new_left
            break
        nb = nb / nn
        done = np.all(new_left == left) and np.max(np.abs(nb - b)) < 1e-9
        left, b = new_left, nb
        if done:
            break
    return left, ~left, b, it


def tear_tests(mesh, X: np.ndarray, verts: np.ndarray, t_pattern: np.ndarray, mu: float, lam: float,
               E_f: np.ndarray, radius: float = 0.0, far: np.ndarray | None = None,
               ref_length: float = 0.0) -> list[TearTest]:
    """The criterion at each vertex of ``verts``; t_pattern (k, 2): the expected tear
    directions in the pattern (each the first split plane), E_f (k,) the fracture
    energies. Where ``far`` (k,) is set and radius > 0, θ and the direction are those of
    the pulls within ``radius`` (pull_forces, pull_test) instead of the vertex's own
    triangles' (their forces' sizes stay E_r's). With ``ref_length`` > 0, E_r is read
    at that ring size (module doc). One numba call for all of them (_tear_tests)."""
    verts = np.ascontiguousarray(verts, np.int64).reshape(-1)
    t_pattern = np.ascontiguousarray(t_pattern, float).reshape(-1, 2)
    far = np.zeros(len(verts), np.bool_) if far is None else np.ascontiguousarray(far, np.bool_).reshape(-1)
    tris, starts = mesh.incidence()
    E_r, direction, Fl, Fr, its = _tear_tests(np.ascontiguousarray(X, float), mesh.P, mesh.F, mesh.G, mesh.area,
                                               mu, lam, tris, starts, verts, t_pattern, float(radius), far,
                                               float(ref_length))
    return [TearTest(int(v), float(E_r[k]), float(E_f[k]), direction[k], Fl[k], Fr[k], int(its[k]))
            for k, v in enumerate(verts)]


@numba.njit(cache=True)
def ring_length(P, F, vt, v):
    """Mean pattern length of the edges of v's triangles ``vt`` that end at v (the ring's size)."""
    s, n = 0.0, 0
    for t in vt:
        for a in range(3):
            if F[t, a] == v:
                continue
            dx, dy = P[F[t, a], 0] - P[v, 0], P[F[t, a], 1] - P[v, 1]
            s += np.sqrt(dx * dx + dy * dy)
            n += 1
    return s / max(n, 1)


@numba.njit(cache=True)
def _tear_tests(X, P, F, G, area, mu, lam, tris, starts, verts, t_pattern, radius, far, ref_length):
    """tear_tests' arithmetic per candidate v: the tension forces of v's triangles,
    the bisector split about the area-weighted normal at v, started from t_pattern
    mapped to 3D by v's first triangle (Ds Dm⁻¹), then Eq. 3.4 in the pattern,
    read at the ring size ``ref_length`` when it is > 0 (module doc).
    Returns (E_r, direction, F_left, F_right, iterations)."""
    k = verts.shape[0]
    E_r = np.zeros(k)
    direction = np.empty((k, 2))
    FL = np.zeros((k, 2))
    FR = np.zeros((k, 2))
    its = np.zeros(k, np.int64)
    for c in range(k):
        v = verts[c]
        vt = tris[starts[v]:starts[v + 1]]
        direction[c, 0], direction[c, 1] = t_pattern[c, 0], t_pattern[c, 1]
        forces, pf = tension_forces(X, P, F, G, area, mu, lam, vt, v)
        if forces.shape[0] < 2:
            continue
        n = np.zeros(3)
        for t in vt:
            u = X[F[t, 1]] - X[F[t, 0]]
            w = X[F[t, 2]] - X[F[t, 0]]
            n += np.cross(u, w)
        n = n / max(np.sqrt(n @ n), 1e-300)
        t0 = vt[0]
        i0, i1, i2 = F[t0, 0], F[t0, 1], F[t0, 2]
        m00, m10 = P[i1, 0] - P[i0, 0], P[i1, 1] - P[i0, 1]        # Dm = [P1 − P0 | P2 − P0]
        m01, m11 = P[i2, 0] - P[i0, 0], P[i2, 1] - P[i0, 1]
        det = m00 * m11 - m01 * m10
        a0 = (m11 * t_pattern[c, 0] - m01 * t_pattern[c, 1]) / det   # Dm⁻¹ t
        a1 = (-m10 * t_pattern[c, 0] + m00 * t_pattern[c, 1]) / det
        b0 = (X[i1] - X[i0]) * a0 + (X[i2] - X[i0]) * a1             # Ds Dm⁻¹ t
        left, right, _, it = cluster(forces, b0, n)
        its[c] = it
        fl, fr = side_sums(pf, left)
        if ref_length > 0.0:                                      # the forces at the ring size ref_length
            size = ref_length / ring_length(P, F, vt, v)
            fl, fr = fl * size, fr * size
        FL[c], FR[c] = fl, fr
        nl, nr = np.sqrt(fl @ fl), np.sqrt(fr @ fr)
        if nl == 0.0 or nr == 0.0:
            continue
        if far[c] and radius > 0.0:                               # θ and the direction: the pulls around v
            opening, direction[c], _, _, _ = pull_test(
                pull_forces(X, P, F, G, area, mu, lam, tris, starts, v, radius), t_pattern[c])
            E_r[c] = (nl + nr) * opening
            continue
        cth = min(max(fl @ fr / (nl * nr), -1.0), 1.0)
        E_r[c] = (nl + nr) * np.cos(0.5 * np.arccos(cth))        # θ: the angle between the two pulls
        away = -(fl / nl + fr / nr)
        na = np.sqrt(away @ away)
        if na > 1e-12:
            direction[c] = away / na
    return E_r, direction, FL, FR, its
