"""The physical mesh S_P built from a pattern outline (Sec. 2.3.2).

The boundary is sampled uniformly at ``rho_bound`` vertices per metre, the
interior isotropically at ``rho_int`` vertices per m² (a hexagonal lattice,
so flat regions are "uniformly and isotropically sampled" and symmetric
set-ups stay symmetric), and the result is a constrained Delaunay
triangulation (Shewchuk's Triangle) with no Steiner points on the boundary.

See also: paper_ros.geometry.topology for edges and hinges of the result.
"""
from __future__ import annotations

import math

import numba
import numpy as np
import triangle

from paper_ros.geometry.pattern2d import inside_polygon, outline_distance


def sample_boundary(outline: np.ndarray, rho_bound: float) -> np.ndarray:
    """Points along the closed (n, 2) polygon: its corners plus, on every side,
    ceil(length · rho_bound) − 1 evenly spaced points. Returns (k, 2)."""
    pts = []
    n = len(outline)
    for i in range(n):
        a, b = outline[i], outline[(i + 1) % n]
        segs = max(1, int(math.ceil(np.linalg.norm(b - a) * rho_bound - 1e-9)))
        for s in range(segs):
            pts.append(a + (b - a) * (s / segs))
    return np.array(pts)


def hex_lattice(outline: np.ndarray, rho_int: float, margin_frac: float = 0.5) -> np.ndarray:
    """Hexagonal lattice points of density rho_int (per m²) strictly inside the
    outline, at least margin_frac · spacing from it. Returns (k, 2)."""
    spacing = math.sqrt(2.0 / (math.sqrt(3.0) * rho_int))
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    dy = spacing * math.sqrt(3.0) / 2.0
    rows = int((hi[1] - lo[1]) / dy) + 1
    cols = int((hi[0] - lo[0]) / spacing) + 1
    # Centre the lattice in the bounding box so symmetric sheets get symmetric meshes.
    y0 = lo[1] + 0.5 * ((hi[1] - lo[1]) - (rows - 1) * dy)
    pts = []
    for r in range(rows):
        shift = 0.5 * spacing if r % 2 else 0.0
        xs = lo[0] + shift + spacing * np.arange(cols + 1)
        xs = xs - 0.5 * (xs[-1] + xs[0]) + 0.5 * (lo[0] + hi[0]) if len(xs) else xs
        for x in xs:
            pts.append((x, y0 + r * dy))
    pts = np.array(pts) if pts else np.zeros((0, 2))
    keep = _inside_by(np.ascontiguousarray(pts, float), np.ascontiguousarray(outline, float), margin_frac * spacing)
    return pts[keep] if keep.any() else np.zeros((0, 2))


@numba.njit(cache=True)
def _inside_by(pts, poly, r):
    """Mask of the points inside the polygon (even–odd rule) and at least r from
    its border (the distance to every side), in scalars (per point in numpy, a
    torn sheet's lattice took 13 ms)."""
    n = pts.shape[0]
    keep = np.zeros(n, np.bool_)
    for i in range(n):
        px, py = pts[i, 0], pts[i, 1]
        near = outline_distance(px, py, poly)
        keep[i] = near > 0.0 and near >= r and inside_polygon(px, py, poly)
    return keep


def build_mesh(outline: np.ndarray, rho_bound: float, rho_int: float,
               extra_points: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the sheet.

    outline: (n, 2) counter-clockwise polygon (m); rho_bound (1/m); rho_int (1/m²);
    extra_points: (k, 2) interior points that must be vertices (e.g. handle grips).
    Returns P (V, 2) pattern positions — boundary vertices first, in order — and
    F (T, 3) counter-clockwise triangles (int32).
    """
    boundary = sample_boundary(np.asarray(outline, float), rho_bound)
    interior = hex_lattice(np.asarray(outline, float), rho_int)
    if extra_points is not None and len(extra_points):
        interior = _merge_points(interior, np.asarray(extra_points, float), boundary)
    nb = len(boundary)
    seg = np.c_[np.arange(nb), (np.arange(nb) + 1) % nb]
    verts = np.vstack([boundary, interior]) if len(interior) else boundary
    out = triangle.triangulate({"vertices": verts, "segments": seg}, "pYQ")
    P = np.asarray(out["vertices"], float)
    F = np.asarray(out["triangles"], np.int32)
    if len(P) != len(verts):
        raise ValueError("triangulation added vertices: the outline may self-intersect")
    # Counter-clockwise orientation in the pattern.
    e1, e2 = P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]]
    d = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    F[d < 0] = F[d < 0][:, [0, 2, 1]]
    return P, F


def _merge_points(interior: np.ndarray, extra: np.ndarray, boundary: np.ndarray) -> np.ndarray:
    """Interior lattice plus required points; lattice points too close to a required one are dropped."""
    if not len(interior):
        return extra
    spacing = np.inf
    if len(interior) > 1:
        d = np.linalg.norm(interior[:, None] - interior[None], axis=2)
        spacing = np.min(d[d > 0])
    keep = np.ones(len(interior), bool)
    for e in extra:
        keep &= np.linalg.norm(interior - e, axis=1) > 0.5 * spacing
    onb = [e for e in extra if np.min(np.linalg.norm(boundary - e, axis=1)) > 1e-9]
    return np.vstack([interior[keep]] + ([np.array(onb)] if onb else []))
