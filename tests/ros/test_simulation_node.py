"""The simulation node over real DDS: handles in, mesh and markers out, bad
input rejected with its reason while the node keeps publishing, and a bag's
handle stream re-simulated byte for byte."""
from __future__ import annotations

import numpy as np
import pytest
from paper_msgs.msg import Handle, Handles, PaperMesh
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from paper_ros.io.bag import BagReader
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.topics import HANDLES, MARKERS, MESH, STATE_QOS
from paper_ros.ros.sessions import resimulate, same_messages, simulate_scenario


class Collector:
    def __init__(self, harness):
        self.node = Node("collector", context=harness.context)
        harness.executor.add_node(self.node)
        self.mesh, self.markers = [], []
        self.node.create_subscription(PaperMesh, MESH, self.mesh.append, STATE_QOS)
        self.node.create_subscription(MarkerArray, MARKERS, self.markers.append, STATE_QOS)
        self.pub = self.node.create_publisher(Handles, HANDLES, STATE_QOS)
        self.publishers = [self.pub]
        self.queue = []
        self.sent = 0

    def message_count(self, topic):
        return {MESH: len(self.mesh), MARKERS: len(self.markers)}.get(topic, 0)

    def published_count(self, topic):
        return self.sent if topic == HANDLES else 0

    def step(self):
        if not self.queue:
            return False
        self.pub.publish(self.queue.pop(0))
        self.sent += 1
        return True


def handles_msg(t, items, frame_id="world"):
    m = Handles()
    ns = round(t * 1e9)
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.header.frame_id = frame_id
    for hid, uv, pos in items:
        h = Handle(id=hid, pattern_u=float(uv[0]), pattern_v=float(uv[1]), grip=True)
        h.target.position.x, h.target.position.y, h.target.position.z = map(float, pos)
        h.target.orientation.w = 1.0
        m.handles.append(h)
    return m


def test_handles_in_mesh_out_and_bad_input_rejected(harness):
    sim = harness.add(SimulationNode, lockstep=True, self_collision=False)
    c = Collector(harness)
    good = lambda t, z: handles_msg(t, [("a", (0, 0), (0, 0, z)), ("b", (0.1, 0), (0.1, 0, z))])  # noqa: E731
    c.queue = [good(k / 60, 0.0005 + 0.0003 * k) for k in range(10)]
    bad = [
        handles_msg(0.16, [("a", (0, 0), (1.0, 0, 0.01))]),                     # a 1 m jump in one frame
        handles_msg(0.2, [("a", (0, 0), (float("nan"), 0, 0))]),                # non-finite
        handles_msg(0.21, [("a", (0, 0), (50.0, 0, 0))]),                       # beyond the workspace
        handles_msg(0.23, [("a", (0, 0), (0, 0, 0.01)), ("a", (0.1, 0), (0, 0, 0.01))]),  # duplicate id
        handles_msg(0.24, [("c", (0.5, 0.5), (0, 0, 0.01))]),                   # grip outside the sheet
        handles_msg(0.25, [("a", (0, 0), (0, 0, 0.01))], frame_id="map"),       # unknown frame
        handles_msg(0.01, [("a", (0, 0), (0, 0, 0.01))]),                       # stale stamp
    ]
    c.queue += bad + [good(0.3, 0.004)]
    n = harness.lockstep(c, [(sim, HANDLES), (c, MESH, sim), (c, MARKERS, sim)])
    assert n == 18 and len(c.mesh) == 18 and len(c.markers) == 18  # one frame per message, bad ones too
    assert sim.rejected == {"non-finite": 1, "workspace": 1, "speed": 1, "handle": 2, "frame": 1, "stale": 1}
    last = c.mesh[-1]
    X = np.asarray(last.vertices).reshape(-1, 3)
    P = np.asarray(last.pattern_vertices).reshape(-1, 2)
    a = int(np.argmin(np.linalg.norm(P - [0, 0], axis=1)))
    assert np.array_equal(X[a], [0, 0, 0.004])  # the last good message is the one applied
    assert len(last.triangles) == 3 * len(last.region_ids) and last.frame == 17
    assert last.boundary_offsets[-1] == len(last.boundary_vertices) > 0
    assert c.markers[-1].markers[0].type == c.markers[-1].markers[0].TRIANGLE_LIST


def test_markers_are_made_only_for_a_subscriber_and_at_their_rate(harness):
    """No MarkerArray while nobody subscribes (the mesh goes out all the same); with a
    subscriber and markers_rate 10 Hz at 60 Hz frames, every sixth frame has one."""
    quiet = harness.add(SimulationNode, lockstep=True, self_collision=False)
    c = Collector(harness)
    c.node.destroy_subscription(next(s for s in c.node.subscriptions if s.topic_name == MARKERS))
    c.queue = [handles_msg(k / 60, [("a", (0, 0), (0, 0, 0.001 * k))]) for k in range(12)]
    assert harness.lockstep(c, [(quiet, HANDLES), (c, MESH, quiet)]) == 12
    assert len(c.mesh) == 12 and quiet.markers_published == 0

    harness.remove(quiet)
    sparse = harness.add(SimulationNode, lockstep=True, self_collision=False, markers_rate=10.0)
    c2 = Collector(harness)
    c2.queue = [handles_msg(k / 60, [("a", (0, 0), (0, 0, 0.001 * k))]) for k in range(13)]
    assert harness.lockstep(c2, [(sparse, HANDLES), (c2, MESH, sparse), (c2, MARKERS, sparse)]) == 13
    assert len(c2.mesh) == 13 and len(c2.markers) == sparse.markers_published == 3       # frames 0, 6, 12


def test_scenario_session_resimulates_identically(tmp_path, scenarios_dir):
    bag, again = tmp_path / "s.mcap", tmp_path / "again.mcap"
    run = simulate_scenario(scenarios_dir / "regrip.yaml", bag)
    assert run["frames"] == 61 and not run["rejected"]
    counts = {t: i.message_count for t, i in BagReader(bag).topics().items()}
    assert counts == {HANDLES: 61, MESH: 61, MARKERS: 61}
    assert resimulate(bag, scenarios_dir / "regrip.yaml", again) == 61
    assert same_messages(bag, again, [MESH])


def test_bad_parameters_refuse_to_start(harness):
    with pytest.raises(ValueError, match="rho_bound"):
        harness.add(SimulationNode, rho_bound=-1.0)
    with pytest.raises(ValueError, match="paper"):
        harness.add(SimulationNode, paper="papyrus")


def test_viewer_node_writes_a_live_recording(harness, tmp_path, scenarios_dir):
    import subprocess

    from conftest import bin_path
    from paper_ros.ros.nodes.script_node import ScriptNode
    from paper_ros.ros.nodes.viewer_node import ViewerNode

    rrd = tmp_path / "live.rrd"
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True)
    sim = harness.add(SimulationNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True)
    viewer = harness.add(ViewerNode, output=str(rrd))
    assert harness.lockstep(script, [(sim, HANDLES), (viewer, HANDLES), (viewer, MESH, sim)]) == 61
    harness.remove(viewer)
    v = subprocess.run([bin_path("rerun"), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert v.returncode == 0, v.stderr
    printed = subprocess.run([bin_path("rerun"), "rrd", "print", str(rrd)], capture_output=True, text=True).stdout
    for entity in ("/world/sheet", "/world/handles", "/pattern/triangles", "/pattern/outline"):
        assert entity in printed
