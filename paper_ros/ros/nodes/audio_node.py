"""Audio node: /paper/sound_events in; /paper/audio (AudioChunk) out.

Each SoundEvents message (one per simulation frame) is handed to the audio
engine (paper_ros.sound.engine); every chunk of ``chunk_size`` samples whose
events are known is published at once, so an event's first samples leave
within one chunk of its frame. The stream follows simulation time: chunk
stamps are the simulation time of their first sample, sequence numbers
count up by one, frames without events give silence, a frame that never
arrived is silence too (no gap). Samples: F32LE or S16LE (``sample_format``).

Parameters: every synthesis field of SoundConfig (paper_ros/sound/config.py,
same names), ``wav_path`` (also write a 16-bit WAV; empty: none),
``playback`` (live output through sounddevice when a device exists; a
notice otherwise), ``reliable`` (reliable QoS instead of the sensor-data
convention: for lossless lockstep recording), ``frame_id``.

Bad messages (non-finite or negative amplitudes and sizes, unknown kinds,
absurd counts) are rejected with a throttled log and counted per cause; the
stream keeps going.
"""
from __future__ import annotations

from dataclasses import fields

import numpy as np
from builtin_interfaces.msg import Time
from paper_msgs.msg import AudioChunk, SoundEvents
from rclpy.qos import QoSProfile, ReliabilityPolicy

from paper_ros.io.playback import open_playback
from paper_ros.io.sound_bank import load_bank
from paper_ros.io.wav import WavSink, to_int16
from paper_ros.ros.conversions import SoundMessageError, sound_arrays_from_msg
from paper_ros.ros.diagnostics import OK, WARN, StatusPublisher, counters
from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.topics import AUDIO, AUDIO_QOS, SOUND_EVENTS, STATE_QOS
from paper_ros.sound.config import DETECTION_FIELDS, SoundConfig
from paper_ros.sound.engine import AudioEngine, warm_up_engine


def _describe(name: str) -> str:
    return f"sound synthesis parameter {name} (paper_ros/sound/config.py)"


class AudioNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_audio", context=context, **params)
        from rcl_interfaces.msg import ParameterDescriptor
        from rclpy.exceptions import ParameterUninitializedException
        from rclpy.parameter import Parameter

        values = {}
        for f in fields(SoundConfig):
            if f.name in DETECTION_FIELDS:
                continue
            default = getattr(SoundConfig(), f.name)
            if isinstance(default, list) and not default:   # an empty list has no type of its own
                self.declare_parameter(f.name, Parameter.Type.DOUBLE_ARRAY,
                                       ParameterDescriptor(description=_describe(f.name)))
                try:
                    values[f.name] = list(self.get_parameter(f.name).value)
                except ParameterUninitializedException:
                    values[f.name] = []
            else:
                v = self.param(f.name, default, _describe(f.name))
                values[f.name] = list(v) if isinstance(default, list) else v
        self.cfg = SoundConfig.from_dict(values)
        wav = self.param("wav_path", "", "also write the stream to this 16-bit WAV file")
        playback = self.param("playback", False, "live playback through sounddevice")
        reliable = self.param("reliable", False, "reliable QoS (lossless recording) instead of sensor data")
        self.frame_id = self.param("frame_id", "world", "frame of the chunk headers")
        bank = None
        if self.cfg.bank:
            bank = load_bank(self.cfg.bank, self.cfg.sample_rate)
        self.engine = AudioEngine(self.cfg, bank)
        b = self.engine.bank
        if not reliable:           # live: the engine's kernels loaded before the first events
            warm_up_engine(self.cfg, b)
        self.get_logger().info(
            f"sound bank: {'SYNTHESIZED default bank (no recordings)' if b.synthesized else self.cfg.bank} — "
            f"{sum(len(v) for v in b.crumple.values())} clips, {len(b.friction)} spectra, "
            f"{b.memory_bytes() / 1e6:.1f} MB; {self.cfg.sample_rate} Hz, {self.cfg.channels} ch, "
            f"chunks of {self.cfg.chunk_size}")
        self.wav = None
        if wav:
            self.wav = WavSink(wav, self.cfg.sample_rate, self.cfg.channels)
        self.player = None
        if playback:
            self.player, note = open_playback(self.cfg.sample_rate, self.cfg.channels)
            self.get_logger().info(note)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE) if reliable else AUDIO_QOS
        self.pub = self.create_publisher(AudioChunk, AUDIO, qos)
        self.create_subscription(SoundEvents, SOUND_EVENTS, self._on_events, STATE_QOS)
        self.processed = 0
        self.chunks = 0
        self.rejected: dict[str, int] = {}
        self._origin_ns: int | None = None
        # Per frame with events: chunks of stream time from the frame's arrival to its first sample's chunk.
        self.latency_chunks: list[float] = []
        self._pending: list[tuple[int, int]] = []   # (first sample, stream known-until when the frame came)
        self._marks = (0, 0)   # (rejections, dropped units) at the last diagnostics report
        self.done = False
        self.status = StatusPublisher(self, "paper_ros: audio", self._status,
                                      float(self.param("diagnostics_period", 1.0, "seconds between reports")))

    def _status(self):
        rejected, dropped = sum(self.rejected.values()), self.engine.stats["dropped_units"]
        new_rej, new_drop = rejected - self._marks[0], dropped - self._marks[1]
        self._marks = (rejected, dropped)
        parts = ([f"{new_rej} sound-event message(s) rejected"] if new_rej else []) + \
                ([f"{new_drop} unit(s) over the voice limit dropped"] if new_drop else [])
        values = {"chunks": self.chunks, "samples": self.engine.rendered, "event_messages": self.processed,
                  **{f"engine/{k}": v for k, v in self.engine.stats.items()}, **counters("rejected", self.rejected)}
        return (WARN, "; ".join(parts), values) if parts else (OK, "streaming", values)

    # consumer / producer counters for the harness
    def message_count(self, topic: str) -> int:
        return self.processed if topic == SOUND_EVENTS else 0

    def published_count(self, topic: str) -> int:
        return self.chunks if topic == AUDIO else 0

    def _on_events(self, msg: SoundEvents) -> None:
        self.processed += 1
        try:
            events = sound_arrays_from_msg(msg)
        except SoundMessageError as exc:
            self.rejected[exc.cause] = self.rejected.get(exc.cause, 0) + 1
            self.log_rejection(exc.cause, f"rejected sound events of frame {msg.frame} ({exc.cause}): {exc}")
            return
        if self._origin_ns is None:
            self._origin_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        try:
            first = self.engine.add_frame(int(msg.frame), float(msg.frame_dt), events)
            if events:
                self._pending.append((first, self.engine.known))
        except ValueError as exc:
            self.rejected["frame"] = self.rejected.get("frame", 0) + 1
            self.log_rejection("frame", f"rejected frame {msg.frame}: {exc}")
            return
        self._publish_ready()

    def _publish_ready(self) -> None:
        n = self.cfg.chunk_size
        while self.engine.available() >= n:
            self._publish(self.engine.render(n))

    def _publish(self, samples: np.ndarray) -> None:
        c = self.cfg
        m = AudioChunk()
        ns = (self._origin_ns or 0) + (self.engine.rendered - len(samples)) * 1_000_000_000 // c.sample_rate
        m.header.stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        m.header.frame_id = self.frame_id
        m.sample_rate, m.channels, m.sample_format = c.sample_rate, c.channels, c.sample_format
        m.chunk_size = len(samples)
        m.sequence = self.chunks
        if c.sample_format == "F32LE":
            m.float32_data = samples.ravel()
        else:
            m.int16_data = to_int16(samples)[0].ravel()
        self.pub.publish(m)
        self.chunks += 1
        end = self.engine.rendered
        while self._pending and self._pending[0][0] < end:
            _, came = self._pending.pop(0)
            self.latency_chunks.append(max(self.engine.known - came, 0) / c.chunk_size)
        if self.wav is not None:
            self.wav.write(samples)
        if self.player is not None:
            self.player.write(samples)

    def finish(self) -> None:
        """Let the last sounds ring out into one more full chunk, then close the WAV."""
        if self._origin_ns is not None and self.engine.available() > 0:
            self.engine.known = self.engine.rendered + self.cfg.chunk_size * -(-self.engine.available()
                                                                               // self.cfg.chunk_size)
            self._publish_ready()
        if self.wav is not None:
            self.wav.close()
            self.get_logger().info(f"wrote {self.wav.frames} samples to {self.wav.path}"
                                   + (f" ({self.wav.clipped} clipped)" if self.wav.clipped else ""))
        if self.player is not None:
            self.player.close()


def main(args=None) -> int:
    return run_node(AudioNode, args)
