"""paper_msgs ↔ core data: handles (paper_ros.sheet.handles) and sound events
(paper_ros.sound.events), the latter as struct-of-arrays messages: a few
buffer copies each way, no message object per event or resonator."""
from __future__ import annotations

import array

import numpy as np
from geometry_msgs.msg import Pose
from paper_msgs.msg import Handle, Handles, SoundEvents

from paper_ros.sheet.handles import HandleState
from paper_ros.sound.event_arrays import EventArrays
from paper_ros.sound.events import CONTACT_SELF, TEAR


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
def _typed(code: str, values, dtype) -> array.array:
    """``values`` as the array.array a typed message field holds (one buffer copy)."""
    out = array.array(code)
    out.frombytes(np.ascontiguousarray(values, dtype).tobytes())
    return out


def sound_events_to_msg(events: list, frame: int, frame_dt: float, stamp, frame_id: str = "world") -> SoundEvents:
    """Core events (paper_ros.sound.events.Event with resonators) → SoundEvents, through
    the frame's arrays (EventArrays.from_events)."""
    msg = SoundEvents()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.frame = int(frame)
    msg.frame_dt = float(frame_dt)
    a = EventArrays.from_events(events)
    msg.resonator_offsets = _typed("I", a.offsets, np.uint32)
    if not events:
        return msg
    msg.kinds = _typed("B", a.kinds, np.uint8)
    msg.amplitudes = _typed("d", a.amplitudes, float)
    msg.positions = _typed("d", a.positions.ravel(), float)
    msg.contacts = _typed("B", a.contacts, np.uint8)
    msg.tear_speeds = _typed("d", a.tear_speeds, float)
    rows = a.rows
    msg.region_ids = _typed("I", a.region_ids, np.uint32)
    msg.centers = _typed("d", rows[:, :3].ravel(), float)
    msg.normals = _typed("d", rows[:, 3:6].ravel(), float)
    msg.sizes = _typed("d", rows[:, 6], float)
    msg.l_r = _typed("d", rows[:, 7], float)
    msg.l_c = _typed("d", rows[:, 8], float)
    msg.constrained = (rows[:, 8] <= 0.0).tolist()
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


def _field(msg, name: str, dtype, length: int) -> np.ndarray:
    """A typed field as an array of ``length`` entries (SoundMessageError 'shape' if not)."""
    a = np.asarray(getattr(msg, name), dtype)
    if a.shape != (length,):
        raise SoundMessageError(f"field {name} has {a.size} entries, expected {length}", "shape")
    return a


def sound_events_from_msg(msg, max_events: int = 10000, max_resonators: int = MAX_RESONATORS) -> list:
    """SoundEvents → core events (each with its resonators as rows), checked as
    ``sound_arrays_from_msg`` checks them. Raises SoundMessageError."""
    return sound_arrays_from_msg(msg, max_events, max_resonators).events()


def sound_arrays_from_msg(msg, max_events: int = 10000, max_resonators: int = MAX_RESONATORS) -> EventArrays:
    """SoundEvents → the frame's arrays (what the audio engine reads), checked: array
    lengths consistent, kinds known, amplitudes, sizes and speeds finite and >= 0,
    normals non-zero, counts bounded. Raises SoundMessageError."""
    if not (np.isfinite(msg.frame_dt) and 0 < msg.frame_dt <= 1.0):
        raise SoundMessageError(f"frame_dt {msg.frame_dt!r} s is not in (0, 1]", "frame_dt")
    E = len(msg.kinds)
    if E > max_events:
        raise SoundMessageError(f"{E} events in one frame (at most {max_events})", "count")
    kinds = _field(msg, "kinds", np.uint8, E)
    amps = _field(msg, "amplitudes", float, E)
    pos = _field(msg, "positions", float, 3 * E).reshape(E, 3)
    contacts = _field(msg, "contacts", np.uint8, E)
    speeds = _field(msg, "tear_speeds", float, E)
    offs = np.asarray(msg.resonator_offsets, np.int64)
    if E == 0 and len(offs) == 0:
        offs = np.zeros(1, np.int64)
    if offs.shape != (E + 1,) or offs[0] != 0 or np.any(np.diff(offs) < 0):
        raise SoundMessageError(f"resonator_offsets must be E + 1 = {E + 1} non-decreasing entries from 0", "shape")
    R = int(offs[-1])
    if E and int(np.max(np.diff(offs))) > max_resonators:
        i = int(np.argmax(np.diff(offs)))
        raise SoundMessageError(f"event {i}: {int(offs[i + 1] - offs[i])} resonators (at most {max_resonators})",
                                "count")
    region = _field(msg, "region_ids", np.int64, R)
    centers = _field(msg, "centers", float, 3 * R).reshape(R, 3)
    normals = _field(msg, "normals", float, 3 * R).reshape(R, 3)
    sizes, l_r, l_c = (_field(msg, f, float, R) for f in ("sizes", "l_r", "l_c"))
    _field(msg, "constrained", bool, R)
    bad = np.nonzero(kinds > TEAR)[0]
    if len(bad):
        raise SoundMessageError(f"event {bad[0]}: unknown kind {kinds[bad[0]]}", "kind")
    bad = np.nonzero(contacts > CONTACT_SELF)[0]
    if len(bad):
        raise SoundMessageError(f"event {bad[0]}: unknown contact {contacts[bad[0]]}", "contact")
    ok = np.isfinite(amps) & (amps >= 0) & np.isfinite(speeds) & (speeds >= 0) & (speeds <= MAX_TEAR_SPEED) \
        & np.all(np.isfinite(pos), axis=1)
    if not ok.all():
        i = int(np.argmin(ok))
        raise SoundMessageError(f"event {i}: amplitude, tear speed and position must be finite, amplitude >= 0, "
                                f"0 <= tear speed <= {MAX_TEAR_SPEED:g} m/s (got {amps[i]!r}, {speeds[i]!r})",
                                "event value")
    rows = np.empty((R, 9))
    rows[:, :3], rows[:, 6], rows[:, 7], rows[:, 8] = centers, sizes, l_r, l_c
    with np.errstate(invalid="ignore", over="ignore"):
        norm = np.linalg.norm(normals, axis=1)
        ok = np.all(np.isfinite(rows[:, [0, 1, 2, 6, 7, 8]]), axis=1) & np.all(np.isfinite(normals), axis=1) \
            & (np.minimum(np.minimum(l_r, l_c), sizes) >= 0) & (norm >= 1e-9) & (sizes <= 10.0)
    if not ok.all():
        j = int(np.argmin(ok))
        i = int(np.searchsorted(offs, j, side="right") - 1)
        raise SoundMessageError(f"event {i} resonator {j - int(offs[i])}: needs finite centre, a non-zero normal and "
                                f"0 <= l_r, l_c, size (size <= 10 m)", "resonator value")
    rows[:, 3:6] = normals / norm[:, None]
    return EventArrays(kinds, amps, pos, contacts, speeds, offs, rows, region)
