"""Invariants of S_G and its S_P, checked every frame in debug mode
(SheetConfig.debug_invariants) and by the tests.

1. S_G vertices are the first S_P vertices, at the same pattern positions.
2. The regions cover the pattern exactly: flat triangles plus curved faces
   have the outline's area, and so do the S_P triangles.
3. No singular point (nor interior grip) lies inside a curved region unless
   it is that region's apex.
4. Rulings are straight in 3D: each is a single S_P edge (never subdivided),
   between two boundary vertices or the region's apex and a boundary vertex.
"""
from __future__ import annotations

import numpy as np

from paper_ros.geometry.pattern2d import point_in_polygon
from paper_ros.sheet.geometric.structure import BOUNDARY


class InvariantError(AssertionError):
    """S_G or S_P is inconsistent (a bug, not bad input)."""


def check_invariants(sheet, tol: float = 1e-9) -> None:
    layer = sheet.layer
    if layer is None:
        return
    sg, mesh = layer.sg, sheet.mesh
    n = sg.n
    if len(mesh.P) < n or not np.allclose(mesh.P[:n], sg.uv, atol=1e-12):
        raise InvariantError("S_G vertices are not the first S_P vertices")
    covered, area = sg.coverage()
    faces = sg.curved_faces()
    if abs(covered - area) > 1e-6 * area:
        raise InvariantError(f"regions cover {covered:.9g} m² of a {area:.9g} m² sheet")
    if abs(float(mesh.area.sum()) - area) > 1e-6 * area:
        raise InvariantError(f"S_P covers {mesh.area.sum():.9g} m² of a {area:.9g} m² sheet")
    for s in sg.interior_obstacles():       # singular points and interior grips
        for k, f in faces:
            if s in f or sg.curved[k].apex == s:
                continue
            if point_in_polygon(sg.uv[s], sg.uv[f]):
                raise InvariantError(f"interior vertex {s} lies inside curved region {k}")
    edges = {tuple(e) for e in mesh.topo.edges.tolist()}
    for k, cr in enumerate(sg.curved):
        for r in cr.rulings:
            if (min(r), max(r)) not in edges:
                raise InvariantError(f"ruling {r} of region {k} is not a single S_P edge")
            ends_ok = all(sg.flags[v] & BOUNDARY or v == cr.apex for v in r)
            if not ends_ok:
                raise InvariantError(f"ruling {r} of region {k} ends at an interior vertex that is not its apex")
