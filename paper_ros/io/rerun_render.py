"""A recorded bag → a rerun recording (.rrd), offline.

Each topic's messages are logged on the ``sim_time`` timeline (message
header stamps when present, else the recording time). What is drawn grows
with the simulation: for now the finger handles (3D points, tangent-plane
normals, grip state) and a per-frame handle count.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import rerun as rr
from paper_msgs.msg import Handles
from rclpy.serialization import deserialize_message
from scipy.spatial.transform import Rotation

from paper_ros.io.bag import BagReader
from paper_ros.nodes.topics import HANDLES


def log_handles(msg: Handles, rec: rr.RecordingStream) -> None:
    """Log one Handles message: points, normals (finger plane z axis), grip colours."""
    if not msg.handles:
        rec.log("world/handles", rr.Clear(recursive=True))
        return
    pos = np.array([[h.target.position.x, h.target.position.y, h.target.position.z] for h in msg.handles])
    quat = np.array([[h.target.orientation.x, h.target.orientation.y, h.target.orientation.z,
                      h.target.orientation.w] for h in msg.handles])
    normals = Rotation.from_quat(quat).apply([0.0, 0.0, 0.01])
    colors = np.array([[230, 80, 40] if h.grip else [120, 120, 120] for h in msg.handles], dtype=np.uint8)
    labels = [h.id for h in msg.handles]
    rec.log("world/handles", rr.Points3D(pos, colors=colors, radii=0.002, labels=labels))
    rec.log("world/handles/normals", rr.Arrows3D(origins=pos, vectors=normals, colors=colors))
    uv = np.array([[h.pattern_u, h.pattern_v] for h in msg.handles])
    rec.log("pattern/handles", rr.Points2D(uv, colors=colors, radii=0.002, labels=labels))
    rec.log("stats/handles", rr.Scalars(float(len(msg.handles))))


def render_bag(bag: str | Path, out: str | Path, progress: Callable[[int], None] | None = None) -> dict:
    """Write ``out`` (.rrd) from ``bag``; returns counts per topic drawn.

    progress: called with the number of messages handled so far.
    """
    reader = BagReader(bag)
    rec = rr.RecordingStream("paper_ros", recording_id=Path(bag).stem)
    rec.save(str(out))
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    drawn: dict[str, int] = {}
    for i, m in enumerate(reader.messages()):
        if m.topic == HANDLES:
            msg = deserialize_message(m.data, Handles)
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            rec.set_time("sim_time", duration=stamp)
            rec.set_time("frame", sequence=int(msg.sequence))
            log_handles(msg, rec)
            drawn[m.topic] = drawn.get(m.topic, 0) + 1
        if progress is not None:
            progress(i + 1)
    rec.flush()
    rr.disconnect(rec) if hasattr(rr, "disconnect") else None
    return {"drawn": drawn, "errors": [str(e) for e in reader.errors]}
