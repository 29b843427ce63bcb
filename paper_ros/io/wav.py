"""WAV files: a streaming 16-bit PCM sink whose header stays valid after
every write (a killed process leaves a playable file), and float ↔ PCM."""
from __future__ import annotations

import wave
from pathlib import Path

import numpy as np


def to_int16(x: np.ndarray) -> tuple[np.ndarray, int]:
    """float samples in [-1, 1] → int16, and how many had to be clipped."""
    clipped = int(np.count_nonzero(np.abs(x) > 1.0))
    return np.round(np.clip(x, -1.0, 1.0) * 32767.0).astype("<i2"), clipped


class WavSink:
    def __init__(self, path: str | Path, sample_rate: int, channels: int):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._w = wave.open(str(self.path), "wb")
        self._w.setnchannels(channels)
        self._w.setsampwidth(2)
        self._w.setframerate(sample_rate)
        self.frames = 0
        self.clipped = 0

    def write(self, samples: np.ndarray) -> None:
        """(n, channels) float samples; the header is rewritten after each call (wave does it)."""
        pcm, c = to_int16(samples)
        self.clipped += c
        self._w.writeframes(pcm.tobytes())
        self.frames += len(samples)

    def close(self) -> None:
        if self._w is not None:
            self._w.close()
            self._w = None


def read_wav(path: str | Path) -> tuple[int, np.ndarray]:
    """(sample_rate, (n, channels) float32 in [-1, 1]) of a 16-bit PCM WAV."""
    with wave.open(str(path), "rb") as w:
        if w.getsampwidth() != 2:
            raise ValueError(f"{path}: {8 * w.getsampwidth()}-bit WAV, expected 16-bit PCM")
        data = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, w.getnchannels())
        return w.getframerate(), data.astype(np.float32) / 32767.0
