"""Every paper_msgs type round-trips through a real DDS publisher/subscriber."""
from __future__ import annotations

import array

import pytest
from paper_msgs.msg import AudioChunk, Handle, Handles, PaperMesh, SoundEvents, TearPath
from rclpy.node import Node

from paper_ros.ros.topics import AUDIO_QOS, STATE_QOS


def _handles():
    m = Handles()
    m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id = 3, 250, "world"
    m.sequence = 7
    h = Handle(id="left", pattern_u=0.01, pattern_v=0.02, grip=True)
    h.target.position.x, h.target.position.z = 0.5, -0.25
    h.target.orientation.y, h.target.orientation.w = 0.6, 0.8
    m.handles = [h, Handle(id="right", grip=False)]
    return m


def _mesh():
    m = PaperMesh()
    m.frame = 42
    m.vertices = [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1, 0.01]
    m.pattern_vertices = [0.0, 0.0, 0.1, 0.0, 0.0, 0.1]
    m.triangles = [0, 1, 2]
    m.region_ids, m.region_kinds, m.piece_ids = [5], [PaperMesh.KIND_CURVED], [0]
    m.singular_vertices, m.junction_vertices, m.rulings = [2], [1], [0, 1]
    m.boundary_offsets, m.boundary_vertices = [0, 3], [0, 1, 2]
    m.tears = [TearPath(id=1, pattern_points=[0.0, 0.05, 0.02, 0.05], points=[0.0, 0.05, 0.0, 0.02, 0.05, 0.0],
                        detail_pattern_points=[0.0, 0.05], detail_points=[0.0, 0.05, 0.0], active=True)]
    m.table_contacts, m.self_contacts = [0, 1], [2]
    m.c_mean, m.n_comp = 0.0017, 0.01
    return m


def _events():
    """A crumple with one resonator, a friction event on the table, a tear."""
    return SoundEvents(
        frame=9, frame_dt=1 / 60,
        kinds=[SoundEvents.KIND_CRUMPLE, SoundEvents.KIND_FRICTION, SoundEvents.KIND_TEAR],
        amplitudes=[2.5, 0.1, 0.002], positions=[0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        contacts=[SoundEvents.CONTACT_NONE, SoundEvents.CONTACT_TABLE, SoundEvents.CONTACT_NONE],
        tear_speeds=[0.0, 0.0, 0.12], resonator_offsets=[0, 1, 1, 1], region_ids=[3], l_r=[0.05], l_c=[0.1],
        centers=[0.05, 0.05, 0.01], normals=[0.0, 0.0, 1.0], sizes=[0.07], constrained=[False])


def _audio():
    m = AudioChunk(sample_rate=44100, channels=2, sample_format="F32LE", chunk_size=4, sequence=11)
    m.float32_data = [0.0, 0.5, -0.5, 1.0, 0.25, -0.25, 0.125, -1.0]
    return m


def _same(a, b) -> bool:
    """Field-wise equality that treats array.array and lists alike."""
    if hasattr(a, "get_fields_and_field_types"):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.get_fields_and_field_types())
    if isinstance(a, (list, array.array)) or hasattr(a, "tolist"):
        la, lb = list(a), list(b)
        return len(la) == len(lb) and all(_same(x, y) for x, y in zip(la, lb))
    return a == b


@pytest.mark.parametrize("make,qos", [(_handles, STATE_QOS), (_mesh, STATE_QOS), (_events, STATE_QOS),
                                      (_audio, AUDIO_QOS)], ids=["Handles", "PaperMesh", "SoundEvents", "AudioChunk"])
def test_round_trip_over_dds(harness, make, qos):
    sent = make()
    node = Node("roundtrip", context=harness.context)
    harness.executor.add_node(node)
    got = []
    topic = f"/paper/test_{type(sent).__name__.lower()}"
    node.create_subscription(type(sent), topic, got.append, qos)
    pub = node.create_publisher(type(sent), topic, qos)
    harness.spin_until(lambda: pub.get_subscription_count() >= 1, 10, "match")
    # Best-effort audio may drop the very first sample while discovery settles: resend until one arrives.
    harness.spin_until(lambda: (pub.publish(sent), harness.spin_once(0.05), bool(got))[-1], 10, "delivery")
    assert _same(sent, got[0]) and sent is not got[0]
    harness.executor.remove_node(node)
    node.destroy_node()

