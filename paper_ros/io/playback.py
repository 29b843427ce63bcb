"""Live playback through ``sounddevice`` (PortAudio), when there is a device.

Optional: ``pip install sounddevice`` (and the system's libportaudio2). When
the module, the library or an output device is missing, ``open_playback``
returns None and a one-line reason; the audio stream goes on regardless.
"""
from __future__ import annotations

import collections
import threading

import numpy as np


class LivePlayback:
    """Chunks are queued; PortAudio's callback takes them (silence on underrun)."""

    def __init__(self, sd, sample_rate: int, channels: int, max_queue: int = 64):
        self._q: collections.deque = collections.deque(maxlen=max_queue)
        self._lock = threading.Lock()
        self._buf = np.zeros((0, channels), np.float32)
        self.underruns = 0
        self._stream = sd.OutputStream(samplerate=sample_rate, channels=channels, dtype="float32",
                                       callback=self._callback)
        self._stream.start()

    def _callback(self, out, frames, time, status) -> None:  # noqa: ARG002 — PortAudio's signature
        with self._lock:
            while len(self._buf) < frames and self._q:
                self._buf = np.concatenate([self._buf, self._q.popleft()])
            n = min(frames, len(self._buf))
            out[:n] = self._buf[:n]
            out[n:] = 0.0
            self._buf = self._buf[n:]
            if n < frames:
                self.underruns += 1

    def write(self, chunk: np.ndarray) -> None:
        with self._lock:
            self._q.append(np.asarray(chunk, np.float32))

    def close(self) -> None:
        self._stream.stop()
        self._stream.close()


def open_playback(sample_rate: int, channels: int) -> tuple[LivePlayback | None, str]:
    try:
        import sounddevice as sd
    except ImportError:
        return None, "live playback off: the sounddevice module is not installed (pip install sounddevice)"
    except OSError as exc:
        return None, f"live playback off: PortAudio is not available ({exc})"
    try:
        sd.query_devices(kind="output")
        return LivePlayback(sd, sample_rate, channels), "live playback on the default output device"
    except Exception as exc:  # noqa: BLE001 — PortAudio reports a missing device in many ways
        return None, f"live playback off: no audio output device ({exc})"
