"""One frame's sound events as struct of arrays: the layout of a SoundEvents
message and of what the audio engine reads.

E events and R resonators; event i's resonators are rows
``offsets[i] … offsets[i+1] − 1`` of ``rows`` (R, 9): centre, normal, size,
l_r, l_c (Resonator.packed's order). The engine takes a whole frame in one
numba call (frame_kernels.frame_step), so no Python object per event or
resonator is made on the way from the message to the mixer.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.sound.events import Event

ROW_WIDTH = 9   # centre (3), normal (3), size, l_r, l_c


@dataclass
class EventArrays:
    kinds: np.ndarray         # (E,) uint8: CRUMPLE, FRICTION, TEAR
    amplitudes: np.ndarray    # (E,) float64
    positions: np.ndarray     # (E, 3) float64
    contacts: np.ndarray      # (E,) uint8
    tear_speeds: np.ndarray   # (E,) float64, m/s
    offsets: np.ndarray       # (E + 1,) int64, from 0 to R
    rows: np.ndarray          # (R, 9) float64, C-contiguous
    region_ids: np.ndarray    # (R,) int64

    def __len__(self) -> int:
        return len(self.kinds)

    @classmethod
    def empty(cls) -> "EventArrays":
        z = np.zeros(0)
        return cls(np.zeros(0, np.uint8), z, np.zeros((0, 3)), np.zeros(0, np.uint8), z, np.zeros(1, np.int64),
                   np.zeros((0, ROW_WIDTH)), np.zeros(0, np.int64))

    @classmethod
    def from_events(cls, events: list[Event]) -> "EventArrays":
        """Core events (with Resonator objects or rows) → arrays."""
        if not events:
            return cls.empty()
        counts = [e.resonator_count for e in events]
        packed = b"".join([e.resonator_bytes() for e in events])
        regions = [e.region_ids if e.rows is not None else np.array([r.region_id for r in e.resonators], np.int64)
                   for e in events]
        return cls(np.array([e.kind for e in events], np.uint8), np.array([e.amplitude for e in events], float),
                   np.array([np.asarray(e.position, float).reshape(3) for e in events]),
                   np.array([e.contact for e in events], np.uint8),
                   np.array([e.tear_speed for e in events], float), np.cumsum([0] + counts).astype(np.int64),
                   np.frombuffer(packed, float).reshape(-1, ROW_WIDTH).copy(),
                   np.concatenate(regions).astype(np.int64))

    def events(self) -> list[Event]:
        """Arrays → core events, each holding its resonators as rows (views of ``rows``)."""
        o, none = self.offsets, np.zeros(0, np.int64)
        return [Event(int(self.kinds[i]), float(self.amplitudes[i]), self.positions[i].copy(), none,
                      int(self.contacts[i]), float(self.tear_speeds[i]), [], self.rows[o[i]:o[i + 1]],
                      self.region_ids[o[i]:o[i + 1]]) for i in range(len(self.kinds))]
