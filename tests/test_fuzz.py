"""Fuzzing over real DDS: generated malformed and edge-case Handles and
SoundEvents go to the simulation and audio nodes; neither dies, every message
is taken (accepted or rejected), and both keep publishing.

Hypothesis draws the seed of each batch (so a failure shrinks to a seed and
replays exactly); the batch itself is drawn from a catalogue of odd values
(non-finite, huge, negative, zero, empty and duplicate ids, unknown kinds) by
numpy, which keeps a few hundred messages per example fast. bench/stress.py
is where the ≥ 10 000-message runs belong.
"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from hypothesis import given, settings
from hypothesis import strategies as st
from paper_msgs.msg import Handle, Handles, Resonator, SoundEvent, SoundEvents

from paper_ros.harness import Harness
from paper_ros.nodes.audio_node import AudioNode
from paper_ros.nodes.base import PaperNode
from paper_ros.nodes.simulation_node import SimulationNode
from paper_ros.nodes.topics import HANDLES, SOUND_EVENTS, STATE_QOS
from paper_ros.session import batch_domain

ODD = np.array([0.0, -0.0, 1e-300, -1e-9, 0.01, 0.025, 0.05, 0.1, 1.0, -1.0, 3.0, 1e6, -1e6,
                math.inf, -math.inf, math.nan])
BATCH = 150


def num(rng) -> float:
    return float(ODD[rng.integers(len(ODD))] if rng.uniform() < 0.5 else rng.uniform(-0.12, 0.12))


def handles_batch(seed: int) -> list:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(BATCH):
        m = Handles(sequence=int(rng.integers(0, 2 ** 32)))
        m.header.frame_id = ["world", "", "elsewhere"][int(rng.integers(3))] if rng.uniform() < 0.3 else "world"
        m.header.stamp = Time(sec=int(rng.integers(0, 3)), nanosec=int(rng.integers(0, 10 ** 9)))
        for _ in range(int(rng.integers(0, 5))):
            h = Handle(id=["a", "b", "a", "", "é", "x" * 300][int(rng.integers(6))], grip=bool(rng.integers(2)))
            h.pattern_u, h.pattern_v = num(rng), num(rng)
            p, q = h.target.position, h.target.orientation
            p.x, p.y, p.z = num(rng), num(rng), num(rng)
            q.x, q.y, q.z, q.w = num(rng), num(rng), num(rng), num(rng)
            m.handles.append(h)
        out.append(m)
    return out


def sound_batch(seed: int) -> list:
    rng = np.random.default_rng(seed)
    out = []
    for k in range(BATCH):
        m = SoundEvents(frame=int(rng.choice([k, k, k, 2 ** 40, 0, k - 5 if k > 5 else k])),
                        frame_dt=float(rng.choice([1 / 60, 1 / 60, 1 / 60, 0.0, -1.0, 2.0, math.nan, 1e-6])))
        for _ in range(int(rng.integers(0, 6))):
            e = SoundEvent(kind=int(rng.choice([0, 1, 2, 3, 255])), amplitude=num(rng),
                           contact=int(rng.choice([0, 1, 2, 7])), tear_speed=num(rng))
            e.position = Point(x=num(rng), y=num(rng), z=num(rng))
            for _ in range(int(rng.integers(0, 4))):
                e.resonators.append(Resonator(region_id=int(rng.integers(0, 2 ** 32)), l_r=num(rng), l_c=num(rng),
                                              size=num(rng), constrained=bool(rng.integers(2)),
                                              center=Point(x=num(rng), y=num(rng), z=num(rng)),
                                              normal=Vector3(x=num(rng), y=num(rng), z=num(rng))))
            m.events.append(e)
        out.append(m)
    return out


class Sender(PaperNode):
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


@settings(max_examples=3, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_fuzzed_handles_never_stop_the_simulation(seed):
    msgs = handles_batch(seed)
    with Harness(domain_id=batch_domain()) as h:
        send = h.add(Sender, msgs=msgs, topic=HANDLES, msg_type=Handles)
        sim = h.add(SimulationNode, lockstep=True, width=0.05, height=0.05, rho_bound=80.0, rho_int=2000.0,
                    geometric=False)
        n = h.lockstep(send, [(sim, HANDLES)])
        assert n == len(msgs) and sim.processed == len(msgs)
        assert sim.published == len(msgs)                     # one mesh per message, accepted or not
        assert sum(sim.rejected.values()) > 0                 # the batch did hold bad messages
        assert np.all(np.isfinite(sim.sheet.X))


@settings(max_examples=3, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_fuzzed_sound_events_never_stop_the_audio(seed):
    msgs = sound_batch(seed)
    with Harness(domain_id=batch_domain()) as h:
        send = h.add(Sender, msgs=msgs, topic=SOUND_EVENTS, msg_type=SoundEvents)
        audio = h.add(AudioNode, reliable=True)
        h.lockstep(send, [(audio, SOUND_EVENTS)])
        assert audio.processed == len(msgs)
        assert sum(audio.rejected.values()) > 0
        before = audio.chunks
        last = int(audio.engine._last_frame or 0)
        send.msgs += [SoundEvents(frame=last + k, frame_dt=1 / 60) for k in range(1, 40)]
        h.lockstep(send, [(audio, SOUND_EVENTS)])             # the stream goes on after the storm
        assert audio.chunks > before
        assert audio.engine.available() < audio.cfg.chunk_size
