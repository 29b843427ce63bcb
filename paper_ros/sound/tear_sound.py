"""Procedural tearing sound (Sec. 4.4.1): white noise × r^α, per sample.

u[m] = w[m]·r[m]^α with w ~ N(0, 1) and r ~ U(0, 1): α = 1 is (nearly) white,
a large α (100) leaves rare strong bursts — the crackle of fibre bonds
breaking. E[r^{2α}] = 1/(2α+1), so u·√(2α+1) has unit RMS whatever α.
Amplitude and pitch both grow linearly with the tear speed: the source u is
read at ``speed / ref_speed`` source samples per output sample (faster
tears: closer bursts, higher pitch; Fig. 4.23), scaled by the same factor.

u is made in blocks of 4096 from generators seeded by (seed, block): any
stretch can be read on its own (block-size invariance of the stream).
"""
from __future__ import annotations

import numpy as np

STREAM_TEAR = 2
BLOCK = 4096


class CrackleSource:
    def __init__(self, alpha: float, seed: int):
        self.alpha, self.seed = float(alpha), int(seed)
        self.norm = np.sqrt(2.0 * self.alpha + 1.0)
        self._blocks: dict[int, np.ndarray] = {}

    def block(self, b: int) -> np.ndarray:
        if b not in self._blocks:
            rng = np.random.default_rng([self.seed, STREAM_TEAR, b])
            w = rng.standard_normal(BLOCK)
            r = rng.uniform(size=BLOCK)
            self._blocks[b] = w * r ** self.alpha * self.norm
            if len(self._blocks) > 64:
                self._blocks.pop(min(self._blocks))
        return self._blocks[b]

    def read(self, phase: np.ndarray) -> np.ndarray:
        """u at fractional source positions ``phase`` (>= 0), linearly interpolated."""
        i = np.floor(phase).astype(np.int64)
        f = phase - i
        lo, hi = int(i.min()) // BLOCK, (int(i.max()) + 1) // BLOCK
        src = np.concatenate([self.block(b) for b in range(lo, hi + 1)])
        j = i - lo * BLOCK
        return (1.0 - f) * src[j] + f * src[j + 1]
