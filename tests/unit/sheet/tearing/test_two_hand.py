"""Procedural two-hand tearing (Sec. 3.2): the cone, the tear direction, the start."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.physics.mesh import build_mesh
from paper_ros.geometry.outline import rectangle
from paper_ros.sheet.tearing.two_hand import Hand, TwoHandTear, directrix

HANDS = (Hand(np.array([0.07, 0.13]), np.array([0.09, 0.11])), Hand(np.array([0.13, 0.13]), np.array([0.11, 0.11])))


def make(seed=0, C=0.02):
    P, F = build_mesh(rectangle(0.2, 0.15), 120.0, 6000.0)
    return TwoHandTear(P, F, HANDS, np.random.default_rng(seed), C=C, min_step=1e-4)


def rotated(th, a1, a2):
    """Hand poses turned by a1 (left, ccw) and a2 (right, cw) about the tear's start."""
    out = []
    for h, a in ((HANDS[0], a1), (HANDS[1], -a2)):
        c, s = np.cos(a), np.sin(a)
        R = np.array([[c, -s], [s, c]])
        piv = th.path[0]
        out.append(((h.index - piv) @ R.T + piv, (h.thumb - piv) @ R.T + piv))
    return tuple(out)


@pytest.mark.parametrize("squeeze", [1.0, 0.9, 0.7, 0.5])
def test_cone_directrix_keeps_the_thumbs_pattern_distance(squeeze):
    d_T = 0.02
    th1, th2 = np.array([0.0, 0.0, 0.0]), np.array([squeeze * d_T, 0.0, 0.0])
    s = np.array([0.01, 0.03, 0.0])
    c, h = directrix(th1, th2, d_T, s, 0.03)
    L = np.linalg.norm(np.diff(c, axis=0), axis=1).sum()
    assert L == pytest.approx(d_T, rel=0.01)                       # within 1 %
    assert np.allclose(c[0], th1) and np.allclose(c[-1], th2)
    if squeeze < 1:
        assert h > 0                                               # squeezed: the paper rises between the thumbs
    m = c[len(c) // 2]
    assert np.linalg.norm(m - s) == pytest.approx(0.03, rel=0.01)  # |m − s| keeps its pattern length


def test_tear_starts_between_where_the_index_rays_leave_the_sheet():
    for seed in range(5):
        th = make(seed)
        x, y = th.path[0]
        assert y == pytest.approx(0.15) and 0.05 - 1e-9 <= x <= 0.17 + 1e-9
    assert make(1).path[0][0] != make(2).path[0][0]


def test_one_hand_turning_tears_towards_its_thumb_both_towards_their_bisector():
    th = make()
    s0 = th.path[0].copy()
    th.step(rotated(th, 0.0, 0.0))
    th.step(rotated(th, 0.02, 0.0))                                # the left hand alone
    t = th.path[-1] - s0
    v1 = (HANDS[0].thumb - s0) / np.linalg.norm(HANDS[0].thumb - s0)
    assert np.degrees(np.arccos(t @ v1 / np.linalg.norm(t))) < 12.0   # Eq. 3.1 (mesh vertices passed within snap)
    assert np.linalg.norm(t) == pytest.approx(0.02 * 0.02, rel=0.3)   # |t| = C·Δθ
    th2 = make()
    s0 = th2.path[0].copy()
    for k in range(1, 11):
        th2.step(rotated(th2, 0.01 * k, 0.01 * k))
    t = th2.path[-1] - s0
    v1 = (HANDS[0].thumb - s0) / np.linalg.norm(HANDS[0].thumb - s0)
    v2 = (HANDS[1].thumb - s0) / np.linalg.norm(HANDS[1].thumb - s0)
    b = (v1 + v2) / np.linalg.norm(v1 + v2)
    assert np.degrees(np.arccos(t @ b / np.linalg.norm(t))) < 15.0


def test_planar_parts_are_rigid_and_the_cone_keeps_ruling_lengths():
    th = make()
    for k in range(1, 21):
        th.step(rotated(th, 0.01 * k, 0.01 * k))
    P, F, X = th.P, th.F, th.X
    s = th.apex
    flat = np.abs(X[:, 2]) < 1e-12
    e = np.unique(np.sort(np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1), axis=0)
    both_flat = flat[e[:, 0]] & flat[e[:, 1]]
    l3 = np.linalg.norm(X[e[:, 0]] - X[e[:, 1]], axis=1)
    l2 = np.linalg.norm(P[e[:, 0]] - P[e[:, 1]], axis=1)
    # edges inside one planar part keep their length exactly
    rigid = both_flat & (np.abs(l3 - l2) < 1e-9)
    assert rigid.sum() > 0.5 * both_flat.sum()
    lifted = ~flat
    assert lifted.any()                                            # the cone rises between the thumbs
    r3 = np.linalg.norm(X[lifted] - s, axis=1)
    r2 = np.linalg.norm(P[lifted] - th.tip, axis=1)
    assert np.allclose(r3, r2, rtol=1e-6)                          # every cone point at its pattern distance from s


def test_two_hand_tear_is_deterministic():
    a, b = make(3), make(3)
    for k in range(1, 8):
        a.step(rotated(a, 0.01 * k, 0.005 * k))
        b.step(rotated(b, 0.01 * k, 0.005 * k))
    assert np.array_equal(a.X, b.X) and np.array_equal(np.array(a.detail), np.array(b.detail))


def test_two_hand_scenario_through_the_nodes(tmp_path):
    """The mode behind the simulation node: handles in, a torn mesh and tear sound events out."""
    from rclpy.serialization import deserialize_message
    from paper_msgs.msg import PaperMesh, SoundEvents

    from paper_ros.ros.conversions import sound_events_from_msg

    from paper_ros.io.bag import BagReader
    from paper_ros.ros.topics import HANDLES, MESH, SOUND_EVENTS
    from paper_ros.runtime.paths import scenario_path
    from paper_ros.ros.sessions import simulate_scenario

    bag = tmp_path / "th.mcap"
    run = simulate_scenario(scenario_path("two_hand_tear"), bag, topics=[HANDLES, MESH, SOUND_EVENTS])
    assert run["frames"] == 181 and not run["rejected"]
    meshes = [deserialize_message(m.data, PaperMesh) for m in BagReader(bag).messages([MESH])]
    last = meshes[-1]
    assert len(last.tears) == 1 and len(last.tears[0].pattern_points) >= 8
    X = np.asarray(last.vertices).reshape(-1, 3)
    assert X[:, 2].max() > 0.01                                    # the cone between the thumbs
    # The published mesh's lips lie on the tear's detailed path (Sec. 3.3.4): within
    # 0.25 mm, which the mesh's own cut (0.45 mm off the path here) misses.
    from paper_ros.io.scenario import load_scenario
    from tests.tear_paths import lip_deviation

    P, F = np.asarray(last.pattern_vertices).reshape(-1, 2), np.asarray(last.triangles).reshape(-1, 3)
    details = [np.asarray(t.detail_pattern_points).reshape(-1, 2) for t in last.tears]
    outline = load_scenario(scenario_path("two_hand_tear")).sheet.outline
    assert max(lip_deviation(P, F, details, outline)) <= 2.5e-4
    events = [e for m in BagReader(bag).messages([SOUND_EVENTS])
              for e in sound_events_from_msg(deserialize_message(m.data, SoundEvents))]
    tears = [e for e in events if e.kind == SoundEvents.KIND_TEAR]
    assert tears and all(e.tear_speed > 0 for e in tears)
