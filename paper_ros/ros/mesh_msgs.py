"""Sheet state → PaperMesh and MarkerArray (RViz / Foxglove)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from paper_msgs.msg import PaperMesh
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from paper_ros.sheet.sheet import Sheet, StepReport

FLAT_RGBA = (0.55, 0.80, 0.45, 1.0)     # green like the thesis' flat regions
CURVED_RGBA = (0.70, 0.45, 0.80, 1.0)   # purple like its curved regions


def mesh_message(sheet: Sheet, report: StepReport, stamp, frame_id: str, tears: list | None = None) -> PaperMesh:
    """The frame's PaperMesh; ``tears``: tear_messages(sheet) when the caller has them
    already (the markers use them too)."""
    m = PaperMesh()
    m.header.stamp = stamp
    m.header.frame_id = frame_id
    m.frame = int(report.frame)
    mesh = sheet.mesh
    m.vertices = sheet.X.ravel().tolist()
    m.pattern_vertices = mesh.P.ravel().tolist()
    m.triangles = mesh.F.astype(np.uint32).ravel().tolist()
    T = len(mesh.F)
    if sheet.layer is not None:
        rid, kind = sheet.layer.triangle_regions()
        sg = sheet.layer.sg
        m.region_ids = rid.astype(np.uint32).tolist()
        m.region_kinds = kind.astype(np.uint8).tolist()
        m.singular_vertices = sg.singular().astype(np.uint32).tolist()
        m.junction_vertices = sg.junctions().astype(np.uint32).tolist()
        rulings = sg.rulings() + sorted(sg.creases)
        m.rulings = np.array(rulings, np.uint32).reshape(-1).tolist()
    else:  # physics alone: one flat region (with the singular points S_G left, after a split)
        m.region_ids = [0] * T
        m.region_kinds = [PaperMesh.KIND_FLAT] * T
        m.singular_vertices = sheet.singular_vertices().astype(np.uint32).tolist()
    m.piece_ids = sheet.piece_ids().astype(np.uint32).tolist() if sheet.tearing is not None else [0] * T
    m.tears = tear_messages(sheet) if tears is None else tears
    loops = mesh.topo.boundary_loops
    m.boundary_offsets = np.cumsum([0] + [len(lp) for lp in loops]).astype(np.uint32).tolist()
    m.boundary_vertices = (np.concatenate(loops) if loops else np.zeros(0)).astype(np.uint32).tolist()
    m.table_contacts = report.table_contacts.astype(np.uint32).tolist()
    m.self_contacts = report.self_contacts.astype(np.uint32).tolist()
    m.c_mean = float(report.c_mean)
    m.n_comp = float(report.n_comp)
    return m


def tear_messages(sheet) -> list:
    """Every tear as a TearPath: coarse and detailed, pattern and 3D (3D of a lip:
    both share the pattern; the detail is placed on the surface by its pattern point)."""
    from paper_msgs.msg import TearPath

    from paper_ros.geometry.pattern2d import locate

    out = []
    if sheet.tearing is None:
        return out
    mesh = sheet.mesh
    paths = []
    for t in sheet.tearing.tears:
        paths += [np.asarray(t.pattern, float).reshape(-1, 2), np.asarray(t.detail, float).reshape(-1, 2)]
    if not paths:
        return out
    # All tears' points placed on the surface at once (locate scans the triangles per
    # call); each point lands where placing its path alone puts it.
    every = np.concatenate(paths)
    placed = np.zeros((0, 3))
    if len(every):
        tri, w = locate(every, mesh.P, mesh.F)
        placed = np.einsum("kj,kjd->kd", w, sheet.X[mesh.F[tri]])
    ends = np.cumsum([0] + [len(p) for p in paths])
    for k, t in enumerate(sheet.tearing.tears):
        coarse, detail = paths[2 * k], paths[2 * k + 1]
        msg = TearPath(id=int(t.id), active=bool(t.active))
        msg.pattern_points = coarse.ravel().tolist()
        msg.detail_pattern_points = detail.ravel().tolist()
        for j, field in ((2 * k, "points"), (2 * k + 1, "detail_points")):
            if ends[j + 1] > ends[j]:
                setattr(msg, field, placed[ends[j]:ends[j + 1]].ravel().tolist())
        out.append(msg)
    return out


# Point's generated constructor costs ~4 µs, and a crumpled, torn sheet's markers hold
# ~1 500–3 000 points a frame. Where the class has exactly the slots rosidl generates,
# its points are filled in directly (~0.8 µs; the same message: tests/test_mesh_msgs.py).
_POINT_SLOTS = set(getattr(Point, "__slots__", ())) == {"_x", "_y", "_z", "_check_fields"}
_POINT_CHECKS = Point()._check_fields if _POINT_SLOTS else False


def _points(X: np.ndarray) -> list:
    """Points of the rows of X (k, 3), from Python floats (not numpy scalars)."""
    rows = np.asarray(X, float).reshape(-1, 3).tolist()
    if not _POINT_SLOTS:
        return [Point(x=a, y=b, z=c) for a, b, c in rows]
    make, out = Point.__new__, []
    for a, b, c in rows:
        p = make(Point)
        p._x, p._y, p._z, p._check_fields = a, b, c, _POINT_CHECKS
        out.append(p)
    return out


def markers_message(sheet: Sheet, stamp, frame_id: str, tears: list | None = None) -> MarkerArray:
    """The frame's markers; ``tears`` as for mesh_message."""
    out = MarkerArray()
    tri = Marker(ns="paper/sheet", id=0, type=Marker.TRIANGLE_LIST, action=Marker.ADD)
    tri.header.stamp, tri.header.frame_id = stamp, frame_id
    tri.scale.x = tri.scale.y = tri.scale.z = 1.0
    tri.pose.orientation.w = 1.0
    tri.color = ColorRGBA(r=FLAT_RGBA[0], g=FLAT_RGBA[1], b=FLAT_RGBA[2], a=1.0)
    tri.points = _points(sheet.X[sheet.mesh.F.ravel()])
    out.markers.append(tri)
    if sheet.layer is not None:
        sg = sheet.layer.sg
        pairs = sg.rulings() + sorted(sg.creases)
        ends = np.array([v for r in pairs for v in r], np.int64)
        out.markers.append(_marker("paper/rulings", 2, Marker.LINE_LIST, stamp, frame_id, 0.0006, (0.45, 0.15, 0.55),
                                   sheet.X[ends]))
        out.markers.append(_marker("paper/singular", 3, Marker.SPHERE_LIST, stamp, frame_id, 0.003, (0.9, 0.1, 0.1),
                                   sheet.X[np.asarray(sg.singular(), np.int64)]))
        out.markers.append(_marker("paper/junctions", 4, Marker.SPHERE_LIST, stamp, frame_id, 0.002, (0.95, 0.85, 0.1),
                                   sheet.X[np.asarray(sg.junctions(), np.int64)]))
    elif len(sheet.singular_vertices()):
        out.markers.append(_marker("paper/singular", 3, Marker.SPHERE_LIST, stamp, frame_id, 0.003, (0.9, 0.1, 0.1),
                                   sheet.X[np.asarray(sheet.singular_vertices(), np.int64)]))
    if sheet.tearing is not None:
        segments = []
        for t in (tear_messages(sheet) if tears is None else tears):
            d = np.asarray(t.detail_points, float).reshape(-1, 3)
            if len(d) > 1:                # a LINE_LIST: each segment's two ends
                segments.append(np.stack([d[:-1], d[1:]], axis=1).reshape(-1, 3))
        out.markers.append(_marker("paper/tears", 5, Marker.LINE_LIST, stamp, frame_id, 0.0005, (0.85, 0.2, 0.1),
                                   np.concatenate(segments) if segments else np.zeros((0, 3))))
    hm = Marker(ns="paper/handles", id=1, type=Marker.SPHERE_LIST, action=Marker.ADD)
    hm.header.stamp, hm.header.frame_id = stamp, frame_id
    hm.scale.x = hm.scale.y = hm.scale.z = 0.004
    hm.pose.orientation.w = 1.0
    hm.color = ColorRGBA(r=0.9, g=0.3, b=0.15, a=1.0)
    hm.points = _points(sheet.X[np.array([g.vertex for g in sheet.grips.values()], np.int64)])
    if not hm.points:
        hm.action = Marker.DELETE
    out.markers.append(hm)
    return out


def _marker(ns, mid, kind, stamp, frame_id, size, rgb, points) -> Marker:
    """A list marker; DELETE when it has nothing to show (RViz keeps the last ADD otherwise)."""
    mk = Marker(ns=ns, id=mid, type=kind, action=Marker.ADD if len(points) else Marker.DELETE)
    mk.header.stamp, mk.header.frame_id = stamp, frame_id
    mk.scale.x = mk.scale.y = mk.scale.z = size
    mk.pose.orientation.w = 1.0
    mk.color = ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0)
    mk.points = _points(points)
    return mk
