"""Colored noise by inverse FFT with random phase (Sec. 4.3.3, [RDRD92]).

Frame j (M samples, starting at sample j·M/2) is irfft(√(M·S_k)·e^{iω_k})
with ω_k uniform in [−π, π], windowed by the sine (√Hann) window and
overlap-added at hop M/2. sin² + cos² = 1, so independent frames sum to a
constant power (a Hann window would leave a ≈3 dB flutter at the hop rate),
and the noise's expected periodogram is S (bank convention, bank.py).

The phases of frame j are a counter-based hash of (seed, j, bin)
(kernels.noise_spectrum): any frame can be made on its own, so the stream
does not depend on how it is cut into blocks, and no generator is kept.
The iFFT is planned once (pyfftw).
"""
from __future__ import annotations

import numpy as np
import pyfftw

from paper_ros.sound.kernels import noise_spectrum

STREAM_FRICTION = 1   # hash stream tag of the friction phases
PHASORS = np.exp(2j * np.pi * (np.arange(1 << 12) + 0.5) / (1 << 12) - 1j * np.pi)   # e^{iω}, ω ∈ (−π, π), 64 KB


class ColoredNoise:
    def __init__(self, M: int, channels: int, seed: int):
        self.M, self.hop, self.channels, self.seed = M, M // 2, channels, int(seed)
        self.window = np.sin(np.pi * (np.arange(M) + 0.5) / M)
        # √M/M: the √(M·S) of the module doc, over the M that the unnormalised FFTW inverse multiplies by
        self.scale = float(1.0 / np.sqrt(M))
        self._in = pyfftw.empty_aligned((channels, M // 2 + 1), dtype="complex128")
        self._ifft = pyfftw.builders.irfft(self._in, n=M, axis=-1, threads=1,
                                           planner_effort="FFTW_ESTIMATE")
        self._out = self._ifft.output_array
        self._key_prefix = ((self.seed & 0x7FFFFFF) << 36) | (STREAM_FRICTION << 32)

    def key(self, j: int) -> int:
        """The hash key of frame j: (seed, stream, j) in one 63-bit word."""
        return self._key_prefix | ((int(j) + (1 << 31)) & 0xFFFFFFFF)

    @property
    def spectrum(self) -> np.ndarray:
        """The iFFT's input (channels, bins) complex: write a frame's spectrum here, then ``transform``
        (which destroys it: a complex-to-real FFTW plan works in its input)."""
        return self._ifft.input_array

    def transform(self) -> np.ndarray:
        """irfft of ``spectrum`` (channels, M): the iFFT's own output array, valid until the next call."""
        self._ifft.execute()
        return self._out

    def raw(self, j: int, magnitude: np.ndarray) -> np.ndarray:
        """Frame j (channels, M) before the window, for the amplitude spectrum √S
        (channels, bins): the iFFT's own output array, valid until the next call."""
        noise_spectrum(self.spectrum, np.ascontiguousarray(magnitude, float).reshape(self.channels, -1),
                       self.scale, self.key(j), PHASORS)
        return self.transform()

    def frame(self, j: int, magnitude: np.ndarray) -> np.ndarray:
        """Windowed frame j (channels, M) for the amplitude spectrum √S (channels, bins)."""
        return self.raw(j, magnitude) * self.window[None]
