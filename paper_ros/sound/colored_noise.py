"""Colored noise by inverse FFT with random phase (Sec. 4.3.3, [RDRD92]).

Frame j (M samples, starting at sample j·M/2) is irfft(√(M·S_k)·e^{iω_k})
with ω_k uniform in [−π, π], windowed by the sine (√Hann) window and
overlap-added at hop M/2. sin² + cos² = 1, so independent frames sum to a
constant power (a Hann window would leave a ≈3 dB flutter at the hop rate),
and the noise's expected periodogram is S (bank convention, bank.py).

Phases of frame j come from a generator seeded by (seed, j // 64): any frame
can be made on its own, so the stream does not depend on how it is cut into
blocks. The iFFT is planned once (pyfftw).
"""
from __future__ import annotations

import numpy as np
import pyfftw

STREAM_FRICTION = 1   # generator stream tag of the friction phases
PHASE_BLOCK = 64      # frames whose phases one generator draws
_PHASORS = np.exp(2j * np.pi * (np.arange(1 << 16) + 0.5) / (1 << 16) - 1j * np.pi)   # e^{iω}, ω ∈ (−π, π)


class ColoredNoise:
    def __init__(self, M: int, channels: int, seed: int):
        self.M, self.hop, self.channels, self.seed = M, M // 2, channels, int(seed)
        self.window = np.sin(np.pi * (np.arange(M) + 0.5) / M)
        self._block_id, self._block = None, None
        self._in = pyfftw.empty_aligned((channels, M // 2 + 1), dtype="complex128")
        self._ifft = pyfftw.builders.irfft(self._in, n=M, axis=-1, threads=1,
                                           planner_effort="FFTW_ESTIMATE")

    def phases(self, j: int) -> np.ndarray:
        """Unit phasors of frame j (bins,), the same for every channel (one source, several ears).
        Drawn PHASE_BLOCK frames at a time from a generator seeded by (seed, block)."""
        b, i = divmod(int(j), PHASE_BLOCK)
        if self._block_id != b:
            rng = np.random.default_rng([self.seed, STREAM_FRICTION, b & 0xFFFFFFFFFFFF])
            # uniform phases on a 2^16-step circle: a table lookup instead of exp() per bin
            self._block = _PHASORS[rng.integers(0, len(_PHASORS), (PHASE_BLOCK, self.M // 2 + 1))]
            self._block[:, 0] = 0.0                                   # no DC
            self._block[:, -1] = np.where(self._block[:, -1].real < 0, -1.0, 1.0)   # the Nyquist bin is real
            self._block_id = b
        return self._block[i]

    def frame(self, j: int, magnitude: np.ndarray) -> np.ndarray:
        """Windowed frame j (channels, M) for the amplitude spectrum √S (channels, bins)."""
        self._in[:] = magnitude * np.sqrt(self.M) * self.phases(j)[None]
        return self._ifft() * self.window[None]
