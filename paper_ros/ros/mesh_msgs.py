"""A frame's SheetFrame (paper_ros.sheet.frame) → PaperMesh and MarkerArray (RViz / Foxglove)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from paper_msgs.msg import PaperMesh, TearPath
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from paper_ros.sheet.frame import SheetFrame

FLAT_RGBA = (0.55, 0.80, 0.45, 1.0)     # green like the thesis' flat regions
CURVED_RGBA = (0.70, 0.45, 0.80, 1.0)   # purple like its curved regions


def mesh_message(frame: SheetFrame, stamp, frame_id: str) -> PaperMesh:
    """The frame's PaperMesh."""
    m = PaperMesh()
    m.header.stamp = stamp
    m.header.frame_id = frame_id
    m.frame = int(frame.frame)
    m.vertices = frame.X.ravel().tolist()
    m.pattern_vertices = frame.P.ravel().tolist()
    m.triangles = frame.F.astype(np.uint32).ravel().tolist()
    m.region_ids = frame.region_ids.astype(np.uint32).tolist()
    m.region_kinds = frame.region_kinds.astype(np.uint8).tolist()
    m.singular_vertices = frame.singular.astype(np.uint32).tolist()
    m.junction_vertices = frame.junctions.astype(np.uint32).tolist()
    m.rulings = frame.rulings.astype(np.uint32).reshape(-1).tolist()
    m.piece_ids = frame.piece_ids.astype(np.uint32).tolist()
    m.tears = tear_messages(frame)
    loops = frame.boundary_loops
    m.boundary_offsets = np.cumsum([0] + [len(lp) for lp in loops]).astype(np.uint32).tolist()
    m.boundary_vertices = (np.concatenate(loops) if loops else np.zeros(0)).astype(np.uint32).tolist()
    m.table_contacts = frame.table_contacts.astype(np.uint32).tolist()
    m.self_contacts = frame.self_contacts.astype(np.uint32).tolist()
    m.c_mean = float(frame.c_mean)
    m.n_comp = float(frame.n_comp)
    return m


def tear_messages(frame: SheetFrame) -> list:
    """Every tear as a TearPath: coarse and detailed, pattern and 3D."""
    out = []
    for t in frame.tears:
        msg = TearPath(id=t.id, active=t.active)
        msg.pattern_points = t.pattern.ravel().tolist()
        msg.detail_pattern_points = t.detail.ravel().tolist()
        msg.points = t.points.ravel().tolist()
        msg.detail_points = t.detail_points.ravel().tolist()
        out.append(msg)
    return out


# Point's generated constructor costs ~4 µs, and a crumpled, torn sheet's markers hold
# ~1 500–3 000 points a frame. Where the class has exactly the slots rosidl generates,
# its points are filled in directly (~0.8 µs; the same message: tests/ros/test_mesh_msgs.py).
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


def markers_message(frame: SheetFrame, stamp, frame_id: str) -> MarkerArray:
    """The frame's markers: the sheet, its rulings, singular and junction points, tears, handles."""
    X = frame.X
    out = MarkerArray()
    tri = Marker(ns="paper/sheet", id=0, type=Marker.TRIANGLE_LIST, action=Marker.ADD)
    tri.header.stamp, tri.header.frame_id = stamp, frame_id
    tri.scale.x = tri.scale.y = tri.scale.z = 1.0
    tri.pose.orientation.w = 1.0
    tri.color = ColorRGBA(r=FLAT_RGBA[0], g=FLAT_RGBA[1], b=FLAT_RGBA[2], a=1.0)
    tri.points = _points(X[frame.F.ravel()])
    out.markers.append(tri)
    if frame.geometric:
        out.markers.append(_marker("paper/rulings", 2, Marker.LINE_LIST, stamp, frame_id, 0.0006, (0.45, 0.15, 0.55),
                                   X[frame.rulings.reshape(-1)]))
        out.markers.append(_marker("paper/singular", 3, Marker.SPHERE_LIST, stamp, frame_id, 0.003, (0.9, 0.1, 0.1),
                                   X[frame.singular]))
        out.markers.append(_marker("paper/junctions", 4, Marker.SPHERE_LIST, stamp, frame_id, 0.002, (0.95, 0.85, 0.1),
                                   X[frame.junctions]))
    elif len(frame.singular):
        out.markers.append(_marker("paper/singular", 3, Marker.SPHERE_LIST, stamp, frame_id, 0.003, (0.9, 0.1, 0.1),
                                   X[frame.singular]))
    if frame.tearing:
        segments = [np.stack([t.detail_points[:-1], t.detail_points[1:]], axis=1).reshape(-1, 3)
                    for t in frame.tears if len(t.detail_points) > 1]      # a LINE_LIST: each segment's two ends
        out.markers.append(_marker("paper/tears", 5, Marker.LINE_LIST, stamp, frame_id, 0.0005, (0.85, 0.2, 0.1),
                                   np.concatenate(segments) if segments else np.zeros((0, 3))))
    hm = Marker(ns="paper/handles", id=1, type=Marker.SPHERE_LIST, action=Marker.ADD)
    hm.header.stamp, hm.header.frame_id = stamp, frame_id
    hm.scale.x = hm.scale.y = hm.scale.z = 0.004
    hm.pose.orientation.w = 1.0
    hm.color = ColorRGBA(r=0.9, g=0.3, b=0.15, a=1.0)
    hm.points = _points(X[frame.grip_vertices])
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
