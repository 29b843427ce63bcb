"""Sheet state → PaperMesh and markers (ros/mesh_msgs.py): the fast paths build the
messages the plain constructors would."""
from __future__ import annotations

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point

from conftest import REPO
from paper_ros.run.core_run import run_scenario
from paper_ros.ros import mesh_msgs
from paper_ros.geometry.pattern2d import locate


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
    sheet, _ = torn
    mesh = sheet.mesh
    for msg, t in zip(mesh_msgs.tear_messages(sheet), sheet.tearing.tears):
        for pts, got in ((t.pattern, msg.points), (t.detail, msg.detail_points)):
            pts = np.asarray(pts, float).reshape(-1, 2)
            tri, w = locate(pts, mesh.P, mesh.F)
            want = np.einsum("kj,kjd->kd", w, sheet.X[mesh.F[tri]])
            assert np.array_equal(np.asarray(got).reshape(-1, 3), want)


def test_shared_tear_messages_give_the_same_mesh_and_markers(torn):
    sheet, report = torn
    stamp = Time(sec=1)
    tears = mesh_msgs.tear_messages(sheet)
    assert mesh_msgs.mesh_message(sheet, report, stamp, "paper", tears) == \
        mesh_msgs.mesh_message(sheet, report, stamp, "paper")
    shared = mesh_msgs.markers_message(sheet, stamp, "paper", tears)
    assert shared == mesh_msgs.markers_message(sheet, stamp, "paper")
    segments = next(m for m in shared.markers if m.ns == "paper/tears")
    assert len(segments.points) == sum(2 * (len(t.detail) - 1) for t in sheet.tearing.tears if len(t.detail) > 1)
