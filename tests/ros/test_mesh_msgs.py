"""A frame's snapshot (sheet/frame.py) → PaperMesh and markers (ros/mesh_msgs.py): the
snapshot is a value, and the fast paths build the messages the plain constructors would."""
from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point

from conftest import REPO
from paper_ros.run.core_run import run_scenario
from paper_ros.ros import mesh_msgs
from paper_ros.geometry.pattern2d import locate
from paper_ros.sheet.frame import snapshot
from paper_ros.sheet.tearing.mesh_cut import pieces


def test_points_are_the_points_the_constructor_makes():
    X = np.random.default_rng(0).normal(size=(50, 3))
    want = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in X]
    got = mesh_msgs._points(X)
    assert got == want and all(type(p) is Point for p in got)
    assert [(p.x, p.y, p.z) for p in got] == [tuple(r) for r in X.tolist()]
    assert mesh_msgs._points(np.zeros((0, 3))) == []


@pytest.fixture(scope="module")
def torn():
    sheet, reports = run_scenario(REPO / "config" / "scenarios" / "tear_unequal.yaml", frames=60)
    assert len(sheet.tearing.tears) >= 1 and len(sheet.tearing.tears[0].detail) > 10
    return sheet, reports[-1]


def test_tear_paths_are_placed_on_the_surface_point_by_point(torn):
    """All tears' points are located in one call; each lands where locating its own
    path alone puts it."""
    sheet, report = torn
    mesh = sheet.mesh
    for msg, t in zip(mesh_msgs.tear_messages(snapshot(sheet, report)), sheet.tearing.tears):
        for pts, got in ((t.pattern, msg.points), (t.detail, msg.detail_points)):
            pts = np.asarray(pts, float).reshape(-1, 2)
            tri, w = locate(pts, mesh.P, mesh.F)
            want = np.einsum("kj,kjd->kd", w, sheet.X[mesh.F[tri]])
            assert np.array_equal(np.asarray(got).reshape(-1, 3), want)


def test_a_frame_is_a_value_that_later_steps_leave_alone(torn):
    """The messages come from the snapshot alone: a step after it changes neither the
    snapshot nor the messages made from it."""
    import copy

    sheet, report = copy.deepcopy(torn)
    stamp = Time(sec=1)
    frame = snapshot(sheet, report)
    mesh, markers = mesh_msgs.mesh_message(frame, stamp, "paper"), mesh_msgs.markers_message(frame, stamp, "paper")
    X = frame.X.copy()
    sheet.step()
    assert not np.array_equal(sheet.X, X) and np.array_equal(frame.X, X)
    assert mesh_msgs.mesh_message(frame, stamp, "paper") == mesh
    assert mesh_msgs.markers_message(frame, stamp, "paper") == markers
    segments = next(m for m in markers.markers if m.ns == "paper/tears")
    assert len(segments.points) == sum(2 * (len(t.detail) - 1) for t in frame.tears if len(t.detail) > 1)


def test_piece_ids_are_the_connected_components_of_the_current_mesh(torn):
    """Found once per S_P and kept: still the components of the mesh the sheet has."""
    sheet, report = torn
    first = sheet.piece_ids()
    assert sheet.piece_ids() is first                         # the same S_P: not searched again
    assert np.array_equal(first, pieces(sheet.mesh.F, len(sheet.X)))
    assert np.array_equal(snapshot(sheet, report).piece_ids, first)


def test_markers_written_as_cdr_are_the_message_the_constructors_make(torn):
    """The published bytes (ros/cdr.py) read back as the MarkerArray built object by object
    and serialized by rclpy (the wire holds colours as float32), on a torn sheet with the
    geometric layer, and on one with nothing held."""
    import dataclasses

    from rclpy.serialization import deserialize_message, serialize_message
    from visualization_msgs.msg import MarkerArray

    def wire(msg):
        return deserialize_message(serialize_message(msg), MarkerArray)

    assert mesh_msgs.MARKERS_CDR_KNOWN
    sheet, report = torn
    stamp = Time(sec=3, nanosec=250_000_000)
    frame = snapshot(sheet, report)
    want = wire(mesh_msgs.markers_message(frame, stamp, "paper"))
    got = deserialize_message(mesh_msgs.markers_cdr(frame, stamp, "paper"), MarkerArray)
    assert got == want
    assert {m.ns for m in got.markers} >= {"paper/sheet", "paper/tears", "paper/handles"}
    drawn = frame.drawn()                                   # the sheet as drawn: its lips on the tears' paths
    assert frame.lips is not None and len(drawn.F) > len(frame.F)
    assert len(got.markers[0].points) == 3 * len(drawn.F)
    loose, rep = run_scenario(REPO / "config" / "scenarios" / "cylinder_bend.yaml", frames=3)
    bare = snapshot(loose, rep[-1])
    bare = dataclasses.replace(bare, grip_vertices=bare.grip_vertices[:0])
    want = wire(mesh_msgs.markers_message(bare, stamp, "world"))
    assert deserialize_message(mesh_msgs.markers_cdr(bare, stamp, "world"), MarkerArray) == want
    assert want.markers[-1].action == want.markers[-1].DELETE
    assert "paper/rulings" in {m.ns for m in want.markers}
