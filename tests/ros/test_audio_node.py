"""The audio node over real DDS: gap-free chunks under bursts, rejections,
and a round trip simulation → bag → offline synthesis."""
from __future__ import annotations

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from paper_msgs.msg import AudioChunk, SoundEvents
from rclpy.qos import QoSProfile, ReliabilityPolicy

from paper_ros.ros.harness import Harness
from paper_ros.ros.conversions import sound_events_to_msg
from paper_ros.ros.nodes.audio_node import AudioNode
from paper_ros.ros.nodes.base import PaperNode
from paper_ros.ros.topics import AUDIO, SOUND_EVENTS, STATE_QOS
from paper_ros.sound.events import CRUMPLE, Event
from paper_ros.sound.resonators import Resonator
from paper_ros.ros.sessions import batch_domain

DT = 1.0 / 60


def crumple(amplitude=0.004, size=0.05, kind=CRUMPLE, x=0.05):
    """A core crumpling event with one resonator at (x, 0.05, 0.02) (the messages are made by
    sound_events_to_msg)."""
    r = Resonator(1, 0.1, 0.2, np.array([x, 0.05, 0.02]), np.array([0.0, -1.0, 0.0]), size, np.zeros(0, np.int64))
    return Event(kind, amplitude, np.array([0.05, 0.05, 0.02]), np.zeros(0, np.int64), resonators=[r])


class FramePublisher(PaperNode):
    """Publishes one SoundEvents message per step from a list of event lists."""

    def __init__(self, frames, context=None):
        super().__init__("test_sound_frames", context=context)
        self.frames, self.k = frames, 0
        self.pub = self.create_publisher(SoundEvents, SOUND_EVENTS, STATE_QOS)

    def step(self) -> bool:
        if self.k >= len(self.frames):
            return False
        msg = SoundEvents(frame=self.k, frame_dt=DT)
        ns = round(self.k * DT * 1e9)
        msg.header.stamp = Time(sec=ns // 10 ** 9, nanosec=ns % 10 ** 9)
        ev = self.frames[self.k]
        events = ev(msg) if callable(ev) else ev            # a callable may spoil the message itself
        self.pub.publish(sound_events_to_msg(events, self.k, msg.frame_dt, msg.header.stamp))
        self.k += 1
        return True

    def published_count(self, topic):
        return self.k if topic == SOUND_EVENTS else 0


class ChunkProbe(PaperNode):
    def __init__(self, context=None, reliable=True):
        super().__init__("test_audio_probe", context=context)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE if reliable else
                         ReliabilityPolicy.BEST_EFFORT)
        self.chunks: list[AudioChunk] = []
        self.create_subscription(AudioChunk, AUDIO, self.chunks.append, qos)

    def message_count(self, topic):
        return len(self.chunks) if topic == AUDIO else 0


def run_frames(frames, **audio_params):
    with Harness(domain_id=batch_domain()) as h:
        pub = h.add(FramePublisher, frames=frames)
        audio = h.add(AudioNode, reliable=True, **audio_params)
        probe = h.add(ChunkProbe)
        h.lockstep(pub, [(audio, SOUND_EVENTS), (probe, AUDIO, audio)])
        return audio, list(probe.chunks)


def assert_gap_free(chunks, n_frames, chunk=1024, fs=44100):
    assert [c.sequence for c in chunks] == list(range(len(chunks)))
    assert all(c.chunk_size == chunk and len(c.float32_data) == chunk for c in chunks)
    stamps = [c.header.stamp.sec * 10 ** 9 + c.header.stamp.nanosec for c in chunks]
    steps = np.diff(stamps)
    assert np.all(np.abs(steps - chunk * 1e9 / fs) <= 1)            # monotonic, one chunk apart
    assert len(chunks) == math.floor(round(n_frames * DT * fs) / chunk)


def test_stream_is_gap_free_under_a_burst_of_1000_events_in_one_frame():
    frames = [[] for _ in range(60)]
    # 1000 resonators (events on one resonator would be one unit: engine.py merges them)
    frames[10] = [crumple(0.001 * (1 + i % 5), x=0.05 + 1e-5 * i) for i in range(1000)]
    frames[45] = [crumple()]                 # once the burst's voices have rung out: admitted
    audio, chunks = run_frames(frames, max_voices=32)
    assert_gap_free(chunks, 60)
    x = np.concatenate([np.asarray(c.float32_data) for c in chunks])
    assert np.all(np.isfinite(x)) and np.abs(x).max() > 0
    assert audio.engine.stats["dropped_units"] == 1000 - 32
    assert x[: round(10 * DT * 44100)].max() == 0.0                 # silence before the first event
    assert max(audio.latency_chunks) <= 1.0


def test_bad_events_are_rejected_and_the_stream_goes_on():
    def nan_amp(msg):
        return [crumple(float("nan"))]

    def bad_size(msg):
        return [crumple(size=-1.0)]

    def bad_kind(msg):
        return [crumple(kind=9)]

    def bad_dt(msg):
        msg.frame_dt = 0.0
        return []
    frames = [[] for _ in range(40)]
    frames[5], frames[6], frames[7], frames[8] = nan_amp, bad_size, bad_kind, bad_dt
    frames[9] = [crumple()]
    audio, chunks = run_frames(frames)
    assert sum(audio.rejected.values()) == 4
    assert_gap_free(chunks, 40)
    x = np.concatenate([np.asarray(c.float32_data) for c in chunks])
    assert np.abs(x[round(9 * DT * 44100):]).max() > 0              # the good frame after them sounds


def test_an_event_with_a_hundred_resonators_is_taken_and_an_absurd_one_refused():
    """A torn, crumpled sheet's events reach ~100 resonators (crumple_tear, seed 0: 97);
    the audio side used to refuse the whole frame past 64. The bound is for absurd
    messages only; the engine's voice limit decides what sounds."""
    from paper_ros.ros.conversions import MAX_RESONATORS, SoundMessageError, sound_events_from_msg

    def event(n):
        e = crumple()
        e.resonators = [e.resonators[0]] * n
        return sound_events_to_msg([e], 0, DT, Time())

    (ev,) = sound_events_from_msg(event(100))
    assert ev.resonator_count == 100
    with pytest.raises(SoundMessageError, match="resonators") as err:
        sound_events_from_msg(event(MAX_RESONATORS + 1))
    assert err.value.cause == "count"


def test_s16_stereo_chunks_and_a_wav_sink(tmp_path):
    from paper_ros.io.wav import read_wav

    frames = [[crumple()] if k == 3 else [] for k in range(30)]
    wav = tmp_path / "a.wav"
    with Harness(domain_id=batch_domain()) as h:
        pub = h.add(FramePublisher, frames=frames)
        audio = h.add(AudioNode, reliable=True, channels=2, sample_format="S16LE", wav_path=str(wav))
        probe = h.add(ChunkProbe)
        h.lockstep(pub, [(audio, SOUND_EVENTS), (probe, AUDIO, audio)])
        chunks = list(probe.chunks)
        h.remove(audio)                      # closes the WAV after one ring-out chunk
    assert all(c.channels == 2 and len(c.int16_data) == 2 * 1024 and not len(c.float32_data) for c in chunks)
    fs, x = read_wav(wav)
    assert fs == 44100 and x.shape[1] == 2 and len(x) == (len(chunks) + 1) * 1024
    pcm = np.concatenate([np.asarray(c.int16_data, np.int16).reshape(-1, 2) for c in chunks])
    assert np.array_equal(np.round(x[: len(pcm)] * 32767).astype(np.int16), pcm)


def test_bad_bank_refuses_to_start_with_the_reason(tmp_path):
    from paper_ros.io.sound_bank import BankError

    with Harness(domain_id=batch_domain()) as h:
        with pytest.raises(BankError, match="no bank.yaml manifest"):
            h.add(AudioNode, bank=str(tmp_path))
        with pytest.raises(ValueError, match="'channels' must be 1 or 2"):
            h.add(AudioNode, channels=5)


def test_playback_without_a_device_is_a_notice_not_a_failure():
    from paper_ros.io.playback import open_playback

    player, note = open_playback(44100, 1)
    if player is not None:        # a machine with a sound card: the real path runs
        player.close()
        pytest.skip("an output device exists here")
    assert note.startswith("live playback off")
    with Harness(domain_id=batch_domain()) as h:
        audio = h.add(AudioNode, playback=True)
        assert audio.player is None


def test_simulation_to_bag_to_offline_synthesis_round_trip(tmp_path):
    """The live graph's audio equals the offline synthesis of the recorded sound events, sample for sample."""
    from rclpy.serialization import deserialize_message

    from paper_ros.io.bag import BagReader
    from paper_ros.ros.conversions import sound_events_from_msg
    from paper_ros.ros.topics import HANDLES, MESH
    from paper_ros.runtime.paths import scenario_path
    from paper_ros.ros.sessions import simulate_scenario
    from paper_ros.sound.config import SoundConfig
    from paper_ros.sound.engine import render_frames

    bag = tmp_path / "s.mcap"
    run = simulate_scenario(scenario_path("first_sharp_feature"), bag, topics=[HANDLES, MESH, SOUND_EVENTS, AUDIO])
    reader = BagReader(bag)
    ev = [deserialize_message(m.data, SoundEvents) for m in reader.messages([SOUND_EVENTS])]
    au = [deserialize_message(m.data, AudioChunk) for m in reader.messages([AUDIO])]
    assert len(ev) == run["frames"] and [e.frame for e in ev] == list(range(run["frames"]))
    assert sum(len(e.kinds) for e in ev) == run["sound_events"] > 0
    assert [a.sequence for a in au] == list(range(len(au))) and len(au) == run["audio"]["chunks"]
    live = np.concatenate([np.asarray(a.float32_data, np.float32) for a in au])
    offline = render_frames(((e.frame, e.frame_dt, sound_events_from_msg(e)) for e in ev), SoundConfig())[:, 0]
    assert np.abs(live).max() > 0.01
    assert np.array_equal(live, offline[: len(live)])
