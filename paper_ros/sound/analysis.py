"""Measures of sound used by the viewer, the tests and the benchmarks:
spectrogram (Fig. 4.3/4.4 style), averaged periodogram, spectral centroid
and flatness, kurtosis."""
from __future__ import annotations

import numpy as np


def sine_window(M: int) -> np.ndarray:
    return np.sin(np.pi * (np.arange(M) + 0.5) / M)


def periodogram(x: np.ndarray, M: int = 2048) -> np.ndarray:
    """Mean |FFT(w·frame)|²/Σw² over frames at hop M/2 (the bank's convention), (M/2+1,)."""
    w = sine_window(M)
    n = (len(x) - M) // (M // 2) + 1
    if n < 1:
        raise ValueError(f"need at least {M} samples, got {len(x)}")
    idx = np.arange(M)[None, :] + (M // 2) * np.arange(n)[:, None]
    return np.mean(np.abs(np.fft.rfft(x[idx] * w, axis=1)) ** 2, axis=0) / np.sum(w * w)


def spectral_centroid(power: np.ndarray, fs: float) -> float:
    f = np.arange(len(power)) * fs / (2 * (len(power) - 1))
    return float(np.sum(f * power) / max(np.sum(power), 1e-300))


def spectral_flatness(power: np.ndarray, lo: int = 1) -> float:
    """Geometric over arithmetic mean (1 for white noise)."""
    p = power[lo:] + 1e-30
    return float(np.exp(np.mean(np.log(p))) / np.mean(p))


def kurtosis(x: np.ndarray) -> float:
    x = x - x.mean()
    return float(np.mean(x ** 4) / max(np.mean(x ** 2) ** 2, 1e-300))


def spectrogram_db(x: np.ndarray, fs: int, M: int = 1024, hop: int = 256, floor_db: float = -100.0):
    """(bins, frames) power in dB (Hann-free sine window), frequencies (Hz) and frame times (s)."""
    w = sine_window(M)
    if len(x) < M:
        x = np.r_[x, np.zeros(M - len(x))]
    n = (len(x) - M) // hop + 1
    idx = np.arange(M)[None, :] + hop * np.arange(n)[:, None]
    P = np.abs(np.fft.rfft(x[idx] * w, axis=1)) ** 2 / np.sum(w * w)
    db = np.maximum(10 * np.log10(P.T + 1e-30), floor_db)
    return db, np.arange(M // 2 + 1) * fs / M, (np.arange(n) * hop + M / 2) / fs


def spectrogram_image(x: np.ndarray, fs: int, height: int = 256, width: int = 800, top_db: float = 80.0) -> np.ndarray:
    """RGB image (height, width, 3) uint8 of the spectrogram, low frequencies at the bottom."""
    db, _, _ = spectrogram_db(x, fs)
    hi = db.max()
    v = np.clip((db - (hi - top_db)) / top_db, 0.0, 1.0)
    # resample to the image size (nearest), flip so 0 Hz is at the bottom
    rows = np.linspace(0, v.shape[0] - 1, height).astype(int)
    cols = np.linspace(0, v.shape[1] - 1, min(width, v.shape[1])).astype(int)
    v = v[rows][:, cols][::-1]
    # a dark-to-bright ramp (black → purple → orange → yellow)
    stops = np.array([[0, 0, 4], [80, 18, 123], [182, 54, 121], [251, 136, 97], [252, 253, 191]], float)
    t = v * (len(stops) - 1)
    i = np.minimum(t.astype(int), len(stops) - 2)
    f = (t - i)[..., None]
    return ((1 - f) * stops[i] + f * stops[i + 1]).astype(np.uint8)
