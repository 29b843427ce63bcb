"""paper_msgs ↔ core data (paper_ros.sheet.handles)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose
from paper_msgs.msg import Handle, Handles

from paper_ros.sheet.handles import HandleState
from paper_ros.sound.events import CONTACT_SELF, TEAR, Event
from paper_ros.sound.resonators import Resonator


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


# ---------------------------------------------------------------- sound events
def sound_events_to_msg(events: list, frame: int, frame_dt: float, stamp, frame_id: str = "world"):
    """Core events (paper_ros.sound.events.Event with resonators) → SoundEvents."""
    from geometry_msgs.msg import Point, Vector3
    from paper_msgs.msg import Resonator as ResonatorMsg
    from paper_msgs.msg import SoundEvent, SoundEvents

    msg = SoundEvents()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.frame = int(frame)
    msg.frame_dt = float(frame_dt)
    for e in events:
        m = SoundEvent(kind=int(e.kind), amplitude=float(e.amplitude), contact=int(e.contact),
                       tear_speed=float(e.tear_speed))
        m.position = Point(x=float(e.position[0]), y=float(e.position[1]), z=float(e.position[2]))
        for r in e.resonators:
            rm = ResonatorMsg(region_id=int(r.region_id), l_r=float(r.l_r), l_c=float(r.l_c), size=float(r.size),
                              constrained=bool(r.constrained))
            rm.center = Point(x=float(r.center[0]), y=float(r.center[1]), z=float(r.center[2]))
            rm.normal = Vector3(x=float(r.normal[0]), y=float(r.normal[1]), z=float(r.normal[2]))
            m.resonators.append(rm)
        msg.events.append(m)
    return msg


MAX_TEAR_SPEED = 100.0   # m/s: paper tears far slower; beyond this a tear event is refused
MAX_RESONATORS = 4096    # per event, a bound on absurd messages only: a torn, crumpled sheet's event
                         # can reach a hundred (the engine's voice limit decides what sounds)


class SoundMessageError(ValueError):
    """A SoundEvents message the audio side refuses; the text says why, ``cause``
    names the kind of problem (for counting rejections)."""

    def __init__(self, text: str, cause: str):
        super().__init__(text)
        self.cause = cause


def sound_events_from_msg(msg, max_events: int = 10000, max_resonators: int = MAX_RESONATORS) -> list:
    """SoundEvents → core events, checked: kinds known, amplitudes, sizes and
    speeds finite and >= 0, normals non-zero, counts bounded. Raises SoundMessageError."""

    if not (np.isfinite(msg.frame_dt) and 0 < msg.frame_dt <= 1.0):
        raise SoundMessageError(f"frame_dt {msg.frame_dt!r} s is not in (0, 1]", "frame_dt")
    if len(msg.events) > max_events:
        raise SoundMessageError(f"{len(msg.events)} events in one frame (at most {max_events})", "count")
    out = []
    for i, m in enumerate(msg.events):
        if m.kind > TEAR:
            raise SoundMessageError(f"event {i}: unknown kind {m.kind}", "kind")
        if m.contact > CONTACT_SELF:
            raise SoundMessageError(f"event {i}: unknown contact {m.contact}", "contact")
        pos = np.array([m.position.x, m.position.y, m.position.z])
        if not (np.isfinite(m.amplitude) and m.amplitude >= 0 and np.isfinite(m.tear_speed)
                and 0 <= m.tear_speed <= MAX_TEAR_SPEED and np.all(np.isfinite(pos))):
            raise SoundMessageError(f"event {i}: amplitude, tear speed and position must be finite, amplitude >= 0, "
                                    f"0 <= tear speed <= {MAX_TEAR_SPEED:g} m/s (got {m.amplitude!r}, {m.tear_speed!r})",
                                    "event value")
        if len(m.resonators) > max_resonators:
            raise SoundMessageError(f"event {i}: {len(m.resonators)} resonators (at most {max_resonators})", "count")
        res = []
        for j, r in enumerate(m.resonators):
            c = np.array([r.center.x, r.center.y, r.center.z])
            n = np.array([r.normal.x, r.normal.y, r.normal.z])
            vals = np.r_[c, n, r.l_r, r.l_c, r.size]
            if not np.all(np.isfinite(vals)) or min(r.l_r, r.l_c, r.size) < 0 or np.linalg.norm(n) < 1e-9 \
                    or r.size > 10.0:
                raise SoundMessageError(f"event {i} resonator {j}: needs finite centre, a non-zero normal and "
                                        f"0 <= l_r, l_c, size (size <= 10 m)", "resonator value")
            res.append(Resonator(int(r.region_id), float(r.l_r), float(r.l_c), c, n / np.linalg.norm(n),
                                 float(r.size), np.zeros(0, np.int64)))
        out.append(Event(int(m.kind), float(m.amplitude), pos, np.zeros(0, np.int64), int(m.contact),
                         float(m.tear_speed), res))
    return out
