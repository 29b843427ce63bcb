"""Fuzzing over real DDS: generated malformed and edge-case Handles and
SoundEvents go to the simulation and audio nodes; neither dies, every message
is taken (accepted or rejected), and both keep publishing.

Hypothesis draws the seed of each batch (so a failure shrinks to a seed and
replays exactly); the batch itself comes from paper_ros.ros.fuzz's catalogue of
odd values, drawn by numpy, which keeps a few hundred messages per example fast. bench/stress.py
is where the ≥ 10 000-message runs belong.
"""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from paper_msgs.msg import Handles, SoundEvents

from paper_ros.ros.fuzz import Sender, handles_batch, sound_batch
from paper_ros.ros.harness import Harness
from paper_ros.ros.nodes.audio_node import AudioNode
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.topics import HANDLES, SOUND_EVENTS
from paper_ros.ros.sessions import batch_domain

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
