"""Malformed and edge-case messages for fuzzing the nodes (tests/ros/test_fuzz.py,
bench/stress.py): a catalogue of odd values — non-finite, huge, negative,
zero, empty and duplicate ids, unknown kinds, frame counts that jump or go
back — drawn by a seeded numpy generator, and a node that publishes a list
of messages one per harness step."""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from paper_msgs.msg import Handle, Handles, SoundEvents

from paper_ros.ros.nodes.base import PaperNode
from paper_ros.ros.topics import STATE_QOS

ODD = np.array([0.0, -0.0, 1e-300, -1e-9, 0.01, 0.025, 0.05, 0.1, 1.0, -1.0, 3.0, 1e6, -1e6,
                math.inf, -math.inf, math.nan])


def num(rng) -> float:
    return float(ODD[rng.integers(len(ODD))] if rng.uniform() < 0.5 else rng.uniform(-0.12, 0.12))


def handles_batch(seed: int, n: int = 150) -> list:
    """n Handles messages, mostly malformed, from the catalogue (seeded)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        m = Handles(sequence=int(rng.integers(0, 2 ** 32)))
        m.header.frame_id = ["world", "", "elsewhere"][int(rng.integers(3))] if rng.uniform() < 0.3 else "world"
        # mostly in order (60 Hz), now and then back in time
        t = (seed * n + k) / 60.0 - (rng.uniform(0, 2.0) if rng.uniform() < 0.1 else 0.0)
        ns = max(int(t * 1e9), 0)
        m.header.stamp = Time(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9)
        for _ in range(int(rng.integers(0, 5))):
            h = Handle(id=["a", "b", "a", "", "é", "x" * 300][int(rng.integers(6))], grip=bool(rng.integers(2)))
            h.pattern_u, h.pattern_v = num(rng), num(rng)
            p, q = h.target.position, h.target.orientation
            p.x, p.y, p.z = num(rng), num(rng), num(rng)
            q.x, q.y, q.z, q.w = num(rng), num(rng), num(rng), num(rng)
            m.handles.append(h)
        out.append(m)
    return out


def sound_batch(seed: int, n: int = 150) -> list:
    """n SoundEvents messages, mostly malformed, from the catalogue (seeded): bad values
    (non-finite, negative, huge), unknown kinds and contacts, and arrays whose lengths
    or resonator offsets do not agree."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        m = SoundEvents(frame=int(rng.choice([k, k, k, 2 ** 40, 0, k - 5 if k > 5 else k])),
                        frame_dt=float(rng.choice([1 / 60, 1 / 60, 1 / 60, 0.0, -1.0, 2.0, math.nan, 1e-6])))
        E = int(rng.integers(0, 6))
        counts = rng.integers(0, 4, E)
        R = int(counts.sum())
        m.kinds = [int(rng.choice([0, 1, 2, 3, 255])) for _ in range(E)]
        m.amplitudes = [num(rng) for _ in range(E)]
        m.positions = [num(rng) for _ in range(3 * E)]
        m.contacts = [int(rng.choice([0, 1, 2, 7])) for _ in range(E)]
        m.tear_speeds = [num(rng) for _ in range(E)]
        m.resonator_offsets = np.cumsum(np.r_[0, counts]).astype(np.uint32).tolist()
        m.region_ids = rng.integers(0, 2 ** 32, R).astype(np.uint32).tolist()
        for name, width in (("l_r", 1), ("l_c", 1), ("sizes", 1), ("centers", 3), ("normals", 3)):
            setattr(m, name, [num(rng) for _ in range(width * R)])
        m.constrained = [bool(b) for b in rng.integers(0, 2, R)]
        shape = int(rng.integers(0, 8))           # one in eight: arrays that do not agree
        if shape == 0 and E:
            m.positions = m.positions[:-1]
        elif shape == 1:
            m.resonator_offsets = list(reversed(m.resonator_offsets)) if E else [3]
        elif shape == 2 and R:
            m.sizes = m.sizes[1:]
        out.append(m)
    return out


class Sender(PaperNode):
    """Publishes ``msgs`` on ``topic``, one per step() (a lockstep producer)."""

    def __init__(self, msgs, topic, msg_type, context=None):
        super().__init__("test_fuzz_sender", context=context)
        self.msgs, self.topic, self.k = msgs, topic, 0
        self.pub = self.create_publisher(msg_type, topic, STATE_QOS)

    def step(self) -> bool:
        if self.k >= len(self.msgs):
            return False
        self.pub.publish(self.msgs[self.k])
        self.k += 1
        return True

    def published_count(self, topic):
        return self.k if topic == self.topic else 0
