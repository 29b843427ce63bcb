"""Load over real DDS: a handle flood (as fast as a thread sends) into a 60 Hz
simulation builds no backlog — the newest pose wins, one per frame — and the
superseded count adds up. (A burst of 1000 sound events in one frame:
tests/ros/test_audio_node.py.) The age of the applied pose under a real 1 kHz
publisher, and whether it grows, is measured by bench/stress.py (timing is
no test's business)."""
from __future__ import annotations

import threading
import time

from paper_msgs.msg import Handles, PaperMesh

from paper_ros.ros.nodes.base import PaperNode
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.topics import HANDLES, MESH, STATE_QOS
from test_simulation_node import handles_msg


class Flood(PaperNode):
    """Publishes handle messages from its own thread as fast as every ``period`` s, stamped with the clock."""

    def __init__(self, period: float = 0.001, context=None):
        super().__init__("test_handle_flood", context=context)
        self.pub = self.create_publisher(Handles, HANDLES, STATE_QOS)
        self.meshes = 0
        self.create_subscription(PaperMesh, MESH, self._on_mesh, STATE_QOS)
        self.period, self.sent, self._stop = period, 0, threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _on_mesh(self, _msg) -> None:
        self.meshes += 1

    def _run(self) -> None:
        while not self._stop.is_set():
            t = self.get_clock().now().nanoseconds * 1e-9
            z = 0.002 + 0.002 * ((self.sent % 1000) / 1000)      # slow up-and-down of 2 mm
            self.pub.publish(handles_msg(t, [("a", (0, 0), (0, 0, z)), ("b", (0.05, 0), (0.05, 0, z))]))
            self.sent += 1
            time.sleep(self.period)

    def stop(self) -> None:
        self._stop.set()
        self.thread.join()


def test_a_1khz_handle_stream_into_a_60hz_sheet_builds_no_backlog(harness):
    sim = harness.add(SimulationNode, width=0.05, height=0.05, rho_bound=80.0, rho_int=2000.0, geometric=False,
                      self_collision=False, sound=False)
    flood = harness.add(Flood)
    harness.spin_until(lambda: flood.pub.get_subscription_count() >= 1, what="the simulation to subscribe")
    flood.thread.start()
    try:
        harness.spin_until(lambda: flood.meshes >= 60, timeout=60, what="60 frames under the flood")
    finally:
        flood.stop()
    # Let the intake drain. How many of the sent messages it takes is the machine's business: the
    # reader keeps the last 100 (STATE_QOS), so a slow minute of this VM loses some to the newer
    # ones, by design (bench/stress.py measures the rate); what is tested is that none is lost
    # inside the node and that frames take the newest.
    last, still = -1, time.monotonic()
    def drained() -> bool:
        nonlocal last, still
        if sim.received != last:
            last, still = sim.received, time.monotonic()
        return sim.received >= flood.sent or time.monotonic() - still > 0.5
    harness.spin_until(drained, timeout=20, what="the intake to drain")
    # Every message taken off the wire was applied (or rejected) once, or superseded and counted.
    applied = sim.processed
    assert sim.received <= flood.sent
    assert not sim.rejected
    assert sim.skipped >= sim.received - applied - 1 and sim.skipped > 0
    assert applied <= sim.published + 1                 # at most one pose applied per frame: the newest
    assert sim.received > sim.published                 # more poses came than frames used: it ran at frame rate
    # No backlog: what the frames applied was the newest pose (never a queue's old head).
    assert len(sim.handle_age_ms) == applied
