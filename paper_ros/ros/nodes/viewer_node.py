"""Viewer node: a live rerun view of a session (sheet, handles, pattern view).

Subscribes to /paper/handles and /paper/mesh and logs them as
paper_ros.ros.rerun_render does for bags, on the ``sim_time`` timeline.
Parameters: ``output`` (write an .rrd there), ``serve`` (serve the stream
over gRPC; view it with ``rerun --connect``), ``spawn`` (start a rerun
viewer window; needs a display). With none of them set it writes
``out/viewer.rrd``.
"""
from __future__ import annotations

from pathlib import Path

import rerun as rr
from paper_msgs.msg import Handles, PaperMesh

from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.rerun_render import log_handles, log_mesh
from paper_ros.ros.topics import HANDLES, MESH, STATE_QOS


class ViewerNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_viewer", context=context, **params)
        output = self.param("output", "", ".rrd file to write")
        serve = self.param("serve", False, "serve over gRPC for `rerun --connect`")
        spawn = self.param("spawn", False, "spawn a viewer window")
        if not (output or serve or spawn):
            output = "out/viewer.rrd"
        self.rec = rr.RecordingStream("paper_ros", recording_id="live")
        sinks = []
        if output:
            Path(output).parent.mkdir(parents=True, exist_ok=True)
            sinks.append(rr.FileSink(str(output)))
        if serve:
            url = self.rec.serve_grpc()
            self.get_logger().info(f"serving the session: rerun --connect {url}")
        if spawn:
            self.rec.spawn()
        if sinks:
            self.rec.set_sinks(*sinks)
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self.counts = {HANDLES: 0, MESH: 0}
        self.create_subscription(Handles, HANDLES, self._on_handles, STATE_QOS)
        self.create_subscription(PaperMesh, MESH, self._on_mesh, STATE_QOS)
        self.done = False

    def message_count(self, topic: str) -> int:
        return self.counts.get(topic, 0)

    def _on_handles(self, msg: Handles) -> None:
        self.rec.set_time("sim_time", duration=msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        log_handles(msg, self.rec)
        self.counts[HANDLES] += 1

    def _on_mesh(self, msg: PaperMesh) -> None:
        self.rec.set_time("sim_time", duration=msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        self.rec.set_time("frame", sequence=int(msg.frame))
        log_mesh(msg, self.rec)
        self.counts[MESH] += 1

    def finish(self) -> None:
        """Flush and close the sinks: an .rrd gets its footer only on disconnect."""
        self.rec.flush()
        self.rec.disconnect()


def main(args=None) -> int:
    return run_node(ViewerNode, args)
