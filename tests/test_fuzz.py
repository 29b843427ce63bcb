"""Property-based fuzzing over real DDS: generated malformed and edge-case
Handles and SoundEvents go to the simulation and audio nodes; neither dies,
every message is taken (accepted or rejected), and both keep publishing.
(bench/stress.py is where the ≥ 10 000-message runs belong; here a few hundred.)"""
from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Vector3
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paper_msgs.msg import Handle, Handles, Resonator, SoundEvent, SoundEvents

from paper_ros.harness import Harness
from paper_ros.nodes.audio_node import AudioNode
from paper_ros.nodes.base import PaperNode
from paper_ros.nodes.simulation_node import SimulationNode
from paper_ros.nodes.topics import AUDIO, HANDLES, MESH, SOUND_EVENTS, STATE_QOS
from paper_ros.session import batch_domain

ODD = st.sampled_from([0.0, -0.0, 1e-300, -1e-9, 0.05, 0.1, 1.0, -1.0, 3.0, 1e6, -1e6, math.inf, -math.inf, math.nan])
NUM = st.one_of(ODD, st.floats(-0.2, 0.2, allow_nan=False))


@st.composite
def handle(draw):
    h = Handle(id=draw(st.sampled_from(["a", "b", "a", "", "é", "x" * 300])), grip=draw(st.booleans()))
    h.pattern_u, h.pattern_v = draw(NUM), draw(NUM)
    p, q = h.target.position, h.target.orientation
    p.x, p.y, p.z = draw(NUM), draw(NUM), draw(NUM)
    q.x, q.y, q.z, q.w = draw(NUM), draw(NUM), draw(NUM), draw(NUM)
    return h


@st.composite
def handles_msg(draw):
    m = Handles(sequence=draw(st.integers(0, 2 ** 32)))
    m.header.frame_id = draw(st.sampled_from(["world", "", "elsewhere"]))
    m.header.stamp = Time(sec=draw(st.integers(0, 100)), nanosec=draw(st.integers(0, 999_999_999)))
    m.handles = draw(st.lists(handle(), max_size=4))
    return m


@st.composite
def sound_event(draw):
    e = SoundEvent(kind=draw(st.integers(0, 255)), amplitude=draw(NUM), contact=draw(st.integers(0, 255)),
                   tear_speed=draw(NUM))
    e.position = Point(x=draw(NUM), y=draw(NUM), z=draw(NUM))
    for _ in range(draw(st.integers(0, 3))):
        e.resonators.append(Resonator(region_id=draw(st.integers(0, 2 ** 32 - 1)), l_r=draw(NUM), l_c=draw(NUM),
                                      size=draw(NUM), constrained=draw(st.booleans()),
                                      center=Point(x=draw(NUM), y=draw(NUM), z=draw(NUM)),
                                      normal=Vector3(x=draw(NUM), y=draw(NUM), z=draw(NUM))))
    return e


@st.composite
def sound_msg(draw):
    m = SoundEvents(frame=draw(st.integers(0, 2 ** 40)), frame_dt=draw(st.sampled_from([1 / 60, 0.0, -1.0, 2.0,
                                                                                          math.nan, 1e-6])))
    m.events = draw(st.lists(sound_event(), max_size=6))
    return m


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


@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.lists(handles_msg(), min_size=50, max_size=50))
def test_fuzzed_handles_never_stop_the_simulation(msgs):
    with Harness(domain_id=batch_domain()) as h:
        send = h.add(Sender, msgs=msgs, topic=HANDLES, msg_type=Handles)
        sim = h.add(SimulationNode, lockstep=True, width=0.05, height=0.05, rho_bound=80.0, rho_int=2000.0)
        n = h.lockstep(send, [(sim, HANDLES)])
        assert n == len(msgs) and sim.processed == len(msgs)
        assert sim.published == len(msgs)                     # one mesh per message, accepted or not
        assert np.all(np.isfinite(sim.sheet.X))


@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.lists(sound_msg(), min_size=50, max_size=50))
def test_fuzzed_sound_events_never_stop_the_audio(msgs):
    good = SoundEvents(frame_dt=1 / 60)
    with Harness(domain_id=batch_domain()) as h:
        send = h.add(Sender, msgs=msgs + [good], topic=SOUND_EVENTS, msg_type=SoundEvents)
        audio = h.add(AudioNode, reliable=True)
        h.lockstep(send, [(audio, SOUND_EVENTS)])
        assert audio.processed == len(msgs) + 1
        before = audio.chunks
        for k in range(1, 40):                                 # the stream goes on after the storm
            good.frame = int(audio.engine._last_frame or 0) + k
            send.msgs.append(SoundEvents(frame=good.frame, frame_dt=1 / 60))
        h.lockstep(send, [(audio, SOUND_EVENTS)])
        assert audio.chunks > before
        x = audio.engine.render(0)
        assert x.shape[0] == 0
