"""Coupled tearing's remesh of the whole sheet (Sec. 3.3.3): the outline with its
notches changed by a tear step moves S_G onto it (geometric/tear_remesh.retear),
and S_P is rebuilt from S_G with the state carried over."""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.geometric.surface_map import SurfaceMap
from paper_ros.sheet.geometric.tear_remesh import retear as retear_structure


def retear_sheet(sheet, outline: np.ndarray, steps: list) -> bool:
    """Move ``sheet`` onto ``outline`` after the tear ``steps`` [(s_t, s_{t+1}), …].
    False (nothing changed, ``sheet.last_retear_error`` says why) if S_G cannot take it:
    with the tip's cones (cases 1–2) first, else with the tip's region flat."""
    layer, cfg = sheet.layer, sheet.cfg
    layer.sg.x = sheet.X[:layer.sg.n].copy()      # S_G on the surface as the physics left it
    snap = layer.snapshot()
    keep = set(layer.grip_vertex.values())
    surf = SurfaceMap.of(sheet.mesh, sheet.X, sheet.V, layer.sg.loop)

    def bent(a: int, b: int) -> bool:            # a ruling bent past θ0 bounds a tip's hole (e_sup)
        return surf.edge_angle(a, b) > cfg.theta0

    for cones in (True, False):
        try:
            remap = retear_structure(layer.sg, outline, steps, sheet.x_at, cfg.tear_gap, keep,
                                     snap=0.15 / cfg.rho_bound, cones=cones, bent=bent)
            if not layer.sg.tiles():        # regions overlapping past a lip (crumple_tear, a piece)
                covered, area = layer.sg.coverage()
                raise ValueError(f"torn S_G covers {covered:.6g} m² of {area:.6g} m²")
            if remap is not None:
                layer.renumber(remap)
            layout = layer.rebuild()
            break
        except (ValueError, RuntimeError, IndexError) as exc:
            layer.restore(snap)
            layer.sg.touch()
            error = exc
    else:
        sheet.last_retear_error = f"{type(error).__name__}: {error}"
        return False
    sheet.outline = np.asarray(outline, float)
    sheet.apply_layout(layout)
    layer.keep()                    # a failing geometric step falls back on the torn S_G
    return True
