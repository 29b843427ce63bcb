"""MCAP bags: record → replay byte-identity, independent readers, corruption."""
from __future__ import annotations

import re
import shutil
import subprocess

import pytest
from paper_msgs.msg import Handles, PaperMesh
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from conftest import bin_path
from paper_ros.io.bag import BagReader
from paper_ros.ros.nodes.recorder_node import RecorderNode
from paper_ros.ros.nodes.replay_node import ReplayNode
from paper_ros.ros.topics import HANDLES, MESH, STATE_QOS
from paper_ros.ros.sessions import record_scenario, replay_into, same_messages


class TwoTopicProducer:
    """Publishes Handles and PaperMesh messages alternately, one per step()."""

    def __init__(self, harness, n):
        self.node = Node("producer", context=harness.context)
        harness.executor.add_node(self.node)
        self.pubs = {HANDLES: self.node.create_publisher(Handles, HANDLES, STATE_QOS),
                     MESH: self.node.create_publisher(PaperMesh, MESH, STATE_QOS)}
        self.publishers = list(self.pubs.values())
        self.n, self.k = n, 0
        self.counts = {HANDLES: 0, MESH: 0}

    def published_count(self, topic):
        return self.counts[topic]

    def step(self):
        if self.k >= self.n:
            return False
        if self.k % 3 == 2:
            m = PaperMesh(frame=self.k, vertices=[float(self.k)] * 9, triangles=[0, 1, 2])
            self.pubs[MESH].publish(m)
            self.counts[MESH] += 1
        else:
            self.pubs[HANDLES].publish(Handles(sequence=self.k))
            self.counts[HANDLES] += 1
        self.k += 1
        return True


@pytest.fixture
def two_topic_bag(harness, tmp_path):
    out = tmp_path / "two.mcap"
    prod = TwoTopicProducer(harness, 60)
    rec = harness.add(RecorderNode, output=str(out))  # default: every /paper/* topic
    harness.lockstep(prod, [(rec, HANDLES), (rec, MESH)])
    harness.remove(rec)
    return out


def test_record_replay_same_bytes_same_order(two_topic_bag, tmp_path):
    msgs = list(BagReader(two_topic_bag).messages())
    assert [m.topic for m in msgs] == [MESH if k % 3 == 2 else HANDLES for k in range(60)]
    again = tmp_path / "again.mcap"
    assert replay_into(two_topic_bag, again) == 60
    assert same_messages(two_topic_bag, again)
    # A topic subset replays only that topic, still in order.
    only = tmp_path / "only.mcap"
    assert replay_into(two_topic_bag, only, topics=[MESH]) == 20
    assert [deserialize_message(m.data, PaperMesh).frame for m in BagReader(only).messages()] == \
        [k for k in range(60) if k % 3 == 2]


def test_bag_layout_is_rosbag2s(two_topic_bag):
    from mcap.reader import make_reader

    with open(two_topic_bag, "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        schemas = {s.name: s for s in summary.schemas.values()}
        assert set(schemas) == {"paper_msgs/msg/Handles", "paper_msgs/msg/PaperMesh"}
        text = schemas["paper_msgs/msg/PaperMesh"].data.decode()
        assert schemas["paper_msgs/msg/PaperMesh"].encoding == "ros2msg"
        for dep in ("std_msgs/Header", "builtin_interfaces/Time", "paper_msgs/TearPath"):
            assert f"\n{'=' * 80}\nMSG: {dep}\n" in text
        assert "/msg/" not in "".join(re.findall(r"^MSG: .*$", text, re.M))
        for ch in summary.channels.values():
            assert ch.message_encoding == "cdr"
            assert "reliability: reliable" in ch.metadata["offered_qos_profiles"]
            assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "rosbag2" in meta and "topics_with_message_count" in meta["rosbag2"]["serialized_metadata"]
        assert summary.statistics.chunk_count >= 1 and summary.chunk_indexes[0].compression == "zstd"


def test_rosbags_reads_it_independently(two_topic_bag):
    from rosbags.highlevel import AnyReader

    with AnyReader([two_topic_bag]) as reader:
        for c in reader.connections:
            # rosbags learns the types from the bag's own schemas.
            assert c.msgtype in ("paper_msgs/msg/Handles", "paper_msgs/msg/PaperMesh")
        frames = [reader.deserialize(raw, c.msgtype).frame
                  for c, _, raw in reader.messages() if c.topic == MESH]
    assert frames == [k for k in range(60) if k % 3 == 2]


def _rerun(*args):
    return subprocess.run([bin_path("rerun"), *args], capture_output=True, text=True, timeout=120)


def test_rerun_mcap_check_and_convert_decode_every_channel(two_topic_bag, tmp_path):
    check = _rerun("mcap", "check", str(two_topic_bag))
    assert check.returncode == 0, check.stderr
    assert re.search(r"^ok\s+\d+\s+\d+\s+/paper/handles\s+—", check.stdout, re.M), check.stdout
    assert re.search(r"^ok\s+\d+\s+\d+\s+/paper/mesh\s+—", check.stdout, re.M), check.stdout
    rrd = tmp_path / "conv.rrd"
    conv = _rerun("mcap", "convert", "-d", "ros2_reflection", "--disable-raw-fallback", str(two_topic_bag),
                  "-o", str(rrd))
    assert conv.returncode == 0, conv.stderr
    printed = _rerun("rrd", "print", str(rrd))
    rows: dict[str, int] = {}
    for n, entity in re.findall(r"with (\d+) rows .* - (/\S+) - data columns", printed.stdout):
        rows[entity] = rows.get(entity, 0) + int(n)
    assert rows == {HANDLES: 40, MESH: 20}


def _three_chunk_bag(path):
    """30 Handles messages (sequence 0..29) in three flushed chunks of ten."""
    from paper_ros.io.bag import BagWriter
    from rclpy.serialization import serialize_message

    with BagWriter(path) as w:
        w.add_topic(HANDLES, "paper_msgs/msg/Handles")
        for k in range(30):
            w.write(HANDLES, serialize_message(Handles(sequence=k)), log_time=k)
            if k % 10 == 9:
                w.flush()
    data = bytearray(path.read_bytes())
    chunks = [m.start() for m in re.finditer(b"\x06", data) if _is_chunk(data, m.start())]
    assert len(chunks) == 3
    return data, chunks


def test_truncated_bag_plays_what_is_readable(harness, tmp_path):
    data, chunks = _three_chunk_bag(tmp_path / "full.mcap")
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bytes(data[: chunks[2] + 50]))  # in the middle of the third chunk
    reader = BagReader(cut)
    seqs = [deserialize_message(m.data, Handles).sequence for m in reader.messages()]
    assert seqs == list(range(20))
    assert not reader.complete and len(reader.errors) == 1
    assert reader.errors[0].offset == chunks[2] and f"byte offset {chunks[2]}" in str(reader.errors[0])
    replay = harness.add(ReplayNode, bag=str(cut), lockstep=True)
    assert replay.total == 20 and replay.errors


def test_corrupt_chunk_is_skipped_and_reported_with_its_offset(harness, tmp_path):
    data, chunks = _three_chunk_bag(tmp_path / "multi.mcap")
    data[chunks[1] + 60: chunks[1] + 80] = b"\xff" * 20  # garble the second chunk's payload
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    reader = BagReader(bad)
    seqs = [deserialize_message(m.data, Handles).sequence for m in reader.messages()]
    assert seqs == list(range(10)) + list(range(20, 30))
    assert len(reader.errors) == 1 and reader.errors[0].offset == chunks[1]
    assert f"byte offset {chunks[1]}" in str(reader.errors[0])
    replay = harness.add(ReplayNode, bag=str(bad), lockstep=True)
    assert replay.total == 20


def _is_chunk(data: bytes, o: int) -> bool:
    """A plausible Chunk record at o: length field fits and a compression string follows."""
    import struct

    if o + 9 > len(data):
        return False
    length = struct.unpack_from("<Q", data, o + 1)[0]
    if not (40 < length < len(data)):
        return False
    body = o + 9
    comp_len = struct.unpack_from("<I", data, body + 8 + 8 + 8 + 4)[0]
    return data[body + 32: body + 32 + comp_len] == b"zstd"


def test_not_a_bag(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not an mcap file at all")
    reader = BagReader(junk)
    assert list(reader.messages()) == []
    assert reader.errors and reader.errors[0].offset == 0
    with pytest.raises(FileNotFoundError):
        BagReader(tmp_path / "missing.mcap")


def test_scenario_bag_replays_identically(tmp_path, scenarios_dir):
    bag, again = tmp_path / "s.mcap", tmp_path / "s2.mcap"
    assert record_scenario(scenarios_dir / "regrip.yaml", bag)["frames"] == 61
    assert replay_into(bag, again) == 61
    assert same_messages(bag, again)
    assert shutil.which(bin_path("paper-ros"))


def test_lockstep_recording_carries_scenario_time(tmp_path, scenarios_dir):
    bag = tmp_path / "timed.mcap"
    record_scenario(scenarios_dir / "regrip.yaml", bag)
    times = [m.log_time for m in BagReader(bag).messages()]
    assert times == [round(k / 30 * 1e9) for k in range(61)]  # so replay at x1 is scenario pace


def test_header_stamp_from_cdr():
    from rclpy.serialization import serialize_message

    from paper_ros.io.msgdef import header_stamp_ns, starts_with_header

    m = Handles()
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 345
    assert header_stamp_ns(serialize_message(m)) == 12_000_000_345
    assert starts_with_header("paper_msgs/msg/Handles") and starts_with_header("paper_msgs/msg/SoundEvents")
    assert not starts_with_header("paper_msgs/msg/Handle")
