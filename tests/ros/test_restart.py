"""Restart over real DDS: the simulation node killed mid-session and started
again with ``resume: checkpoint`` continues from its last checkpoint — the
rest of the graph (script, audio, recorder) never stops, the recorded mesh
stream has every frame once, and replaying the recorded handle stream
through a fresh simulation reproduces the session byte for byte. A
checkpoint that is not there is a logged ERROR and a clean start."""
from __future__ import annotations

from paper_msgs.msg import PaperMesh
from rclpy.serialization import deserialize_message

from paper_ros.io.bag import BagReader
from paper_ros.ros.nodes.audio_node import AudioNode
from paper_ros.ros.nodes.recorder_node import RecorderNode
from paper_ros.ros.nodes.script_node import ScriptNode
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.topics import HANDLES, MESH, SOUND_EVENTS
from paper_ros.ros.sessions import resimulate, same_messages


def kill(harness, node) -> None:
    """Take a node out as a crash would: no finish(), nothing saved on the way out."""
    harness.executor.remove_node(node)
    node.destroy_node()
    harness.nodes.remove(node)


class Resumed:
    """The restarted node as the harness' lockstep sees it: its counters go on from where the dead one's stopped."""

    def __init__(self, node, before: int):
        self.node, self.before = node, before

    @property
    def publishers(self):
        return list(self.node.publishers)     # rclpy's is an iterator: read it afresh each time

    def message_count(self, topic):
        return self.node.message_count(topic) + self.before

    def published_count(self, topic):
        return self.node.published_count(topic) + self.before


def test_a_killed_simulation_resumes_from_its_checkpoint_and_the_bag_replays_the_session(
        harness, tmp_path, scenarios_dir):
    sc, ck, bag = scenarios_dir / "first_sharp_feature.yaml", tmp_path / "sheet.ckpt", tmp_path / "session.mcap"
    script = harness.add(ScriptNode, scenario=str(sc), lockstep=True)
    audio = harness.add(AudioNode, reliable=True)
    rec = harness.add(RecorderNode, output=str(bag), topics=[HANDLES, MESH], log_time="header")
    sim = harness.add(SimulationNode, scenario=str(sc), lockstep=True, checkpoint=str(ck), checkpoint_interval=0.0)
    wiring = lambda s: [(s, HANDLES), (rec, HANDLES), (rec, MESH, s), (audio, SOUND_EVENTS, s)]  # noqa: E731
    assert harness.lockstep(script, wiring(sim), frames=60) == 60
    kill(harness, sim)
    again = harness.add(SimulationNode, scenario=str(sc), lockstep=True, checkpoint=str(ck), resume="checkpoint")
    assert again.sheet.frame == 60
    rest = harness.lockstep(script, wiring(Resumed(again, 60)))
    total = 60 + rest
    harness.spin_until(lambda: rec.message_count(MESH) == total and audio.processed == total,
                       what="the recorder and the audio node to take every frame")
    harness.remove(rec)
    frames = [deserialize_message(m.data, PaperMesh).frame for m in BagReader(bag).messages([MESH])]
    assert frames == list(range(total))                   # none lost, none twice
    assert audio.rejected == {} and audio.chunks > 0      # the audio stream went on across the restart
    fresh = tmp_path / "replayed.mcap"
    assert resimulate(bag, sc, fresh) == total
    assert same_messages(bag, fresh, [MESH])


def test_resume_without_a_checkpoint_starts_clean_and_says_so(harness, tmp_path):
    sim = harness.add(SimulationNode, lockstep=True, checkpoint=str(tmp_path / "none.ckpt"), resume="checkpoint")
    assert sim.sheet.frame == 0 and "no checkpoint there" in sim.resume_error
    level, text, _ = sim._status()
    assert level == b"\x02" and "started clean" in text


def test_a_restarted_audio_node_picks_the_stream_up_at_simulation_time(harness, tmp_path, scenarios_dir):
    from paper_msgs.msg import AudioChunk

    from test_audio_node import ChunkProbe
    sc = scenarios_dir / "first_sharp_feature.yaml"
    script = harness.add(ScriptNode, scenario=str(sc), lockstep=True)
    sim = harness.add(SimulationNode, scenario=str(sc), lockstep=True)
    audio = harness.add(AudioNode, reliable=True)
    probe = harness.add(ChunkProbe)
    assert harness.lockstep(script, [(sim, HANDLES), (audio, SOUND_EVENTS, sim)], frames=60) == 60
    kill(harness, audio)
    again = harness.add(AudioNode, reliable=True)
    rest = harness.lockstep(script, [(sim, HANDLES), (Resumed(again, 60), SOUND_EVENTS, Resumed(sim, 0))])
    assert sim.published == 60 + rest                     # the simulation never noticed
    harness.spin_until(lambda: again.processed == rest and again.chunks > 0, what="the new audio node to stream")
    harness.spin_until(lambda: any(c.sequence == again.chunks - 1 and c.header.stamp.sec * 10 ** 9 +
                                   c.header.stamp.nanosec >= 60 / 60 * 1e9 - 1 for c in probe.chunks),
                       what="the new node's chunks")
    new = [c for c in probe.chunks if c.header.stamp.sec * 10 ** 9 + c.header.stamp.nanosec >= 1e9 - 1e6]
    first_ns = min(c.header.stamp.sec * 10 ** 9 + c.header.stamp.nanosec for c in new)
    assert abs(first_ns - 60 / 60 * 1e9) < 1e6            # its stream starts at frame 60's time, not at 0
    assert isinstance(new[0], AudioChunk) and again.rejected == {}
