"""paper_msgs ↔ core data (paper_ros.sheet.handles)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose
from paper_msgs.msg import Handle, Handles

from paper_ros.sheet.handles import HandleState


def handle_to_msg(h: HandleState) -> Handle:
    m = Handle()
    m.id = h.id
    m.pattern_u, m.pattern_v = float(h.pattern_point[0]), float(h.pattern_point[1])
    p = Pose()
    p.position.x, p.position.y, p.position.z = (float(x) for x in h.position)
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = (float(x) for x in h.orientation)
    m.target = p
    m.grip = bool(h.grip)
    return m


def handle_from_msg(m: Handle) -> HandleState:
    p, q = m.target.position, m.target.orientation
    return HandleState(m.id, np.array([m.pattern_u, m.pattern_v]), np.array([p.x, p.y, p.z]),
                       np.array([q.x, q.y, q.z, q.w]), bool(m.grip))


def handles_to_msg(handles: list[HandleState], stamp, sequence: int, frame_id: str = "world") -> Handles:
    msg = Handles()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.sequence = int(sequence)
    msg.handles = [handle_to_msg(h) for h in handles]
    return msg


def handles_from_msg(msg: Handles) -> list[HandleState]:
    return [handle_from_msg(m) for m in msg.handles]
