"""3D positions and angles of S_G features read off the current S_P.

S_G changes in the pattern; its new vertices get 3D positions from the
simulated surface: points on ∂S by cubic interpolation along the S_P
boundary curve (Sec. 2.4.2), interior points (singular vertices) by
barycentric interpolation in the S_P triangle that contains them
(Sec. 2.4.3). Ruling angles are the dihedral angles of S_P at the ruling.
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.geometry.pattern2d import OutlineLoop, locate, point_segment_distance
from paper_ros.geometry.vec3 import cross3
from paper_ros.sheet.geometric.compression import stretch_analysis
from paper_ros.sheet.geometric.physical_builder import catmull_rom
from paper_ros.sheet.physics.bending import dihedrals


class SurfaceMap:
    def __init__(self, P: np.ndarray, F: np.ndarray, X: np.ndarray, V: np.ndarray,
                 hinges: np.ndarray, boundary_loop: np.ndarray, loop: OutlineLoop, static: dict | None = None):
        """``static``: a dict kept with the mesh, to cache what depends on its
        pattern only (boundary parameters, the hinge index) across frames."""
        self.P, self.F, self.X, self.V, self.loop = P, F, X, V, loop
        static = {} if static is None else static
        if "bs" not in static:
            s = np.array([loop.param(P[v])[0] for v in boundary_loop])
            order = np.argsort(s)
            static["bl"], static["bs"] = boundary_loop[order], s[order]
            static["hinge"] = {(min(a, b), max(a, b)): k for k, (a, b, _, _) in enumerate(hinges.tolist())}
        self._bl, self._bs, self._hinge = static["bl"], static["bs"], static["hinge"]
        self._static = static
        self.hinges = hinges
        self._abs_angles: list | None = None      # edge_angle's |dihedrals|, made on first use

    @classmethod
    def of(cls, mesh, X: np.ndarray, V: np.ndarray, loop: OutlineLoop) -> "SurfaceMap":
        """For a PhysicalMesh: its static part is cached on the mesh object."""
        if not hasattr(mesh, "_surface_static"):
            mesh._surface_static = {}
        return cls(mesh.P, mesh.F, X, V, mesh.hinges, mesh.topo.boundary_loops[0], loop, mesh._surface_static)

    @property
    def angles(self) -> np.ndarray:
        """Signed dihedral angle of every S_P hinge (cached)."""
        if getattr(self, "_angles", None) is None:
            self._angles = dihedrals(self.X, self.hinges) if len(self.hinges) else np.zeros(0)
        return self._angles

    def curvature_tensor(self, inside) -> np.ndarray:
        """Pattern-space bending tensor K = Σ |θ_h| ‖ē_h‖ n̄_h n̄_hᵀ over the hinges
        whose pattern midpoint satisfies ``inside`` (n̄ the unit pattern normal
        of the hinge edge): a discrete curvature measure (normal-cycle style)
        whose least eigenvector is the direction of zero curvature — the
        rulings of a developable bend."""
        h = self.hinges
        e = self.P[h[:, 1]] - self.P[h[:, 0]]
        mid = 0.5 * (self.P[h[:, 1]] + self.P[h[:, 0]])
        sel = inside(mid)
        if not sel.any():
            return np.zeros((2, 2))
        e = e[sel]
        L = np.linalg.norm(e, axis=1)
        n = np.stack([-e[:, 1], e[:, 0]], axis=1) / L[:, None]
        w = np.abs(self.angles[sel]) * L
        return np.einsum("k,ki,kj->ij", w, n, n)

    def bending_near(self, p: np.ndarray, q: np.ndarray, radius: float) -> float:
        """Largest |dihedral| of the S_P hinges whose pattern midpoint lies
        within ``radius`` of the segment p–q (0 if none): is the sheet bent
        along this line?"""
        if getattr(self, "_hmid", None) is None:
            h = self.hinges
            self._hmid = 0.5 * (self.P[h[:, 0]] + self.P[h[:, 1]])
        near = point_segment_distance(self._hmid, p, q) < radius
        return float(np.max(np.abs(self.angles[near]))) if near.any() else 0.0

    def membrane_compression(self) -> np.ndarray:
        """1 − λ_min of the stretch tensor of every S_P triangle (cached)."""
        if getattr(self, "_membrane", None) is None:
            self._membrane = stretch_analysis(self.P, self.X, self.F)[0]
        return self._membrane

    def centroids(self) -> np.ndarray:
        return self.P[self.F].mean(axis=1)

    def faces_in(self, uv: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For every S_P face: the triangle of (uv, T) holding its pattern centroid
        and whether it lies strictly inside. Both meshes are fixed in the pattern
        between topology changes, so this is kept for this S_P while uv and T
        are the same (compared by content: S_G edits can be undone)."""
        key = (uv.tobytes(), np.asarray(T).tobytes())
        hit = self._static.get("faces_in")
        if hit is None or hit[0] != key:
            tri, w = locate(self.centroids(), uv, T)
            hit = (key, tri, w.min(axis=1) > 1e-9)
            self._static["faces_in"] = hit
        return hit[1], hit[2]

    def x_at(self, uv: np.ndarray) -> np.ndarray:
        tri, w = locate(np.asarray(uv, float)[None], self.P, self.F)
        return w[0] @ self.X[self.F[tri[0]]]

    def x_on_boundary(self, s: float) -> np.ndarray:
        return catmull_rom(s, self._bs, self.X[self._bl], self.V[self._bl], self.loop.perimeter,
                            self.P[self._bl])[0]

    def edge_angle(self, a: int, b: int) -> float:
        """|dihedral| of S_P at edge a–b (0 when it is not an interior S_P edge)."""
        k = self._hinge.get((a, b) if a < b else (b, a))
        if k is None:
            return 0.0
        if self._abs_angles is None:       # a list: no numpy scalar per query
            self._abs_angles = np.abs(self.angles).tolist()
        return self._abs_angles[k]

    def edge_normals(self, edges: list) -> np.ndarray | None:
        """(k, 3) mean unit normals of the two S_P triangles at each edge (the
        tangent plane along a ruling), or None if one is not an interior S_P edge."""
        ks = [self._hinge.get((min(a, b), max(a, b))) for a, b in edges]
        if any(k is None for k in ks):
            return None
        n = _hinge_normals(np.ascontiguousarray(self.X, float), self.hinges[ks])
        return None if np.isnan(n).any() else n


@numba.njit(cache=True)
def _hinge_normals(X, h):
    """(k, 3) normalised sum of the unit normals of the two triangles (h0, h1, h2)
    and (h0, h3, h1) of each hinge; NaN rows where the sum vanishes."""
    out = np.empty((h.shape[0], 3))
    for k in range(h.shape[0]):
        a, b, c, d = h[k, 0], h[k, 1], h[k, 2], h[k, 3]
        e = X[b] - X[a]
        n1 = cross3(e, X[c] - X[a])
        n2 = cross3(X[d] - X[a], e)
        n = n1 / np.sqrt(n1 @ n1) + n2 / np.sqrt(n2 @ n2)
        nn = np.sqrt(n @ n)
        for i in range(3):
            out[k, i] = n[i] / nn if nn >= 1e-12 else np.nan
    return out
