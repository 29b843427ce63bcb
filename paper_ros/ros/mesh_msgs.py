"""A frame's SheetFrame (paper_ros.sheet.frame) → PaperMesh and MarkerArray (RViz / Foxglove)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Point
from paper_msgs.msg import PaperMesh, TearPath
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from paper_ros.ros.cdr import CdrWriter
from paper_ros.sheet.frame import SheetFrame

FLAT_RGBA = (0.55, 0.80, 0.45, 1.0)     # green like the thesis' flat regions
CURVED_RGBA = (0.70, 0.45, 0.80, 1.0)   # purple like its curved regions


def mesh_message(frame: SheetFrame, stamp, frame_id: str) -> PaperMesh:
    """The frame's PaperMesh."""
    m = PaperMesh()
    m.header.stamp = stamp
    m.header.frame_id = frame_id
    m.frame = int(frame.frame)
    d = frame.drawn()
    m.vertices = d.X.ravel().tolist()
    m.pattern_vertices = d.P.ravel().tolist()
    m.triangles = d.F.astype(np.uint32).ravel().tolist()
    m.region_ids = d.region_ids.astype(np.uint32).tolist()
    m.region_kinds = d.region_kinds.astype(np.uint8).tolist()
    m.singular_vertices = frame.singular.astype(np.uint32).tolist()
    m.junction_vertices = frame.junctions.astype(np.uint32).tolist()
    m.rulings = frame.rulings.astype(np.uint32).reshape(-1).tolist()
    m.piece_ids = d.piece_ids.astype(np.uint32).tolist()
    m.tears = tear_messages(frame)
    loops = d.boundary_loops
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


@dataclass
class MarkerSpec:
    """One list marker of a frame, before it is a message."""
    ns: str
    id: int
    type: int
    action: int
    size: float                 # scale x = y = z
    rgba: tuple
    points: np.ndarray          # (k, 3)


def marker_specs(frame: SheetFrame) -> list[MarkerSpec]:
    """The frame's markers: the sheet, its rulings, singular and junction points, tears,
    handles. A list marker with nothing to show is a DELETE (RViz keeps the last ADD otherwise)."""
    X = frame.X
    drawn = frame.drawn()

    def listed(ns, mid, kind, size, rgb, points):
        return MarkerSpec(ns, mid, kind, Marker.ADD if len(points) else Marker.DELETE, size, (*rgb, 1.0), points)

    out = [MarkerSpec("paper/sheet", 0, Marker.TRIANGLE_LIST, Marker.ADD, 1.0, (*FLAT_RGBA[:3], 1.0),
                      drawn.X[drawn.F.ravel()])]
    if frame.geometric:
        out.append(listed("paper/rulings", 2, Marker.LINE_LIST, 0.0006, (0.45, 0.15, 0.55),
                          X[frame.rulings.reshape(-1)]))
        out.append(listed("paper/singular", 3, Marker.SPHERE_LIST, 0.003, (0.9, 0.1, 0.1), X[frame.singular]))
        out.append(listed("paper/junctions", 4, Marker.SPHERE_LIST, 0.002, (0.95, 0.85, 0.1), X[frame.junctions]))
    elif len(frame.singular):
        out.append(listed("paper/singular", 3, Marker.SPHERE_LIST, 0.003, (0.9, 0.1, 0.1), X[frame.singular]))
    if frame.tearing:
        segments = [np.stack([t.detail_points[:-1], t.detail_points[1:]], axis=1).reshape(-1, 3)
                    for t in frame.tears if len(t.detail_points) > 1]      # a LINE_LIST: each segment's two ends
        out.append(listed("paper/tears", 5, Marker.LINE_LIST, 0.0005, (0.85, 0.2, 0.1),
                          np.concatenate(segments) if segments else np.zeros((0, 3))))
    out.append(listed("paper/handles", 1, Marker.SPHERE_LIST, 0.004, (0.9, 0.3, 0.15), X[frame.grip_vertices]))
    return out


def markers_message(frame: SheetFrame, stamp, frame_id: str) -> MarkerArray:
    """The frame's markers (marker_specs) as a MarkerArray."""
    out = MarkerArray()
    for sp in marker_specs(frame):
        mk = Marker(ns=sp.ns, id=sp.id, type=sp.type, action=sp.action)
        mk.header.stamp, mk.header.frame_id = stamp, frame_id
        mk.scale.x = mk.scale.y = mk.scale.z = sp.size
        mk.pose.orientation.w = 1.0
        mk.color = ColorRGBA(r=sp.rgba[0], g=sp.rgba[1], b=sp.rgba[2], a=sp.rgba[3])
        mk.points = _points(sp.points)
        out.markers.append(mk)
    return out


# The fields markers_cdr writes, in order: the installed Marker must have exactly these.
_MARKER_FIELDS = ["header", "ns", "id", "type", "action", "pose", "scale", "color", "lifetime", "frame_locked",
                  "points", "colors", "texture_resource", "texture", "uv_coordinates", "text", "mesh_resource",
                  "mesh_file", "mesh_use_embedded_materials"]
MARKERS_CDR_KNOWN = list(Marker.get_fields_and_field_types()) == _MARKER_FIELDS


def markers_cdr(frame: SheetFrame, stamp, frame_id: str) -> bytes:
    """The MarkerArray of ``markers_message`` serialized (ros/cdr.py), its points written
    as one float64 block per marker; where the installed visualization_msgs/Marker
    differs from the one this writer knows, the message is built and serialized."""
    if not MARKERS_CDR_KNOWN:
        from rclpy.serialization import serialize_message
        return serialize_message(markers_message(frame, stamp, frame_id))
    specs = marker_specs(frame)
    w = CdrWriter()
    w.u32(len(specs))
    for sp in specs:
        w.header(stamp.sec, stamp.nanosec, frame_id)
        w.string(sp.ns)
        w.i32(sp.id)
        w.i32(sp.type)
        w.i32(sp.action)
        w.f64(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)       # pose: origin, identity orientation
        w.f64(sp.size, sp.size, sp.size)               # scale
        w.f32(*sp.rgba)                                # color
        w.i32(0)                                       # lifetime 0: forever
        w.u32(0)
        w.boolean(False)                               # frame_locked
        w.f64_rows(sp.points)
        w.u32(0)                                       # colors
        w.string("")                                   # texture_resource
        w.header(0, 0, "")                             # texture: header, format, data
        w.string("")
        w.u32(0)
        w.u32(0)                                       # uv_coordinates
        w.string("")                                   # text
        w.string("")                                   # mesh_resource
        w.string("")                                   # mesh_file: filename, data
        w.u32(0)
        w.boolean(False)                               # mesh_use_embedded_materials
    return w.bytes()
