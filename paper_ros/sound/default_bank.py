"""The default sound bank: synthesized, not recorded (say so where it is used).

The thesis recorded its databases (Sec. 4.3.5: 80 g/m² printer paper on a
wooden table, 1 m away). Without recordings we synthesize one per paper
preset (paper_ros.material) and per cell of the same (l_r, l_c) grid, from
the physics the chapter appeals to, so that the sound depends on the
resonator and the paper as recordings would:

* a resonator is a plate l_r × l_c/2 of the paper; its bending modes
  f_mn = (π/2)·κ·((m/L_x)² + (n/L_y)²), κ = √(D/ρh) from the paper's E,
  thickness and grammage, are few and widely spaced on a small piece, dense
  on a large one, and lower on a softer, thinner paper;
* a vibrating plate radiates as a dipole, whose efficiency falls off below
  f_c ≈ c/(2πL), L = √(L_x·L_y) (Sec. 4.3.4): smaller pieces sound higher;
* the fibre network damps bending waves shorter than its floc size λ_f: the
  roll-off sits where the bending wavelength 2π√(κ/ω) reaches λ_f, i.e. at
  f_loss = 2πκ/λ_f², 7 kHz for printer paper (λ_f ≈ 7.8 mm) and lower on a
  softer sheet. The clac clicks' band scales with κ the same way.

Clips: "flap" bursts (unconstrained crumpling, 0.1–0.35 s, longer for larger
pieces) are noise shaped by that spectrum under a fast attack and
exponential decay; "clac" clips (constrained, cell (0, 0)) are trains of a
few sub-millisecond clicks within ~4 ms whose energies follow the power law
p(E) ∝ E^−α, α = 1.4, of crumpling noise (Houle & Sethna 1996). Friction
spectra: the same modal and radiation shape; constrained friction (0, 0) is
a whiter, 10 dB quieter spectrum. Deterministic: a fixed seed of its own.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from paper_ros.material import Material, material
from paper_ros.sound.bank import CONSTRAINED, GRID_CM, SoundBank

SEED = 20160711            # the bank's own seed (not the session's): the bank is data
C_AIR = 343.0
F_LOSS_PRINTER = 7000.0    # Hz, roll-off (4th order) of printer paper's internal losses
CLAC_LOW, CLAC_HIGH = 1500.0, 14000.0   # Hz, printer paper's click band (scaled by κ for others)
CLIP_VARIANTS = 3
CLAC_VARIANTS = 8
POWER_LAW_ALPHA = 1.4
FRICTION_VARIANCE = 0.005   # friction at 0.1 m/s: about 20 dB under a crumpling clip's peak


def plate_modes(lx: float, ly: float, f_max: float, kappa: float) -> np.ndarray:
    """Bending-mode frequencies (Hz) below f_max of a simply supported plate lx × ly (m)
    whose bending waves have κ = √(D/ρh) (m²/s)."""
    c = 0.5 * np.pi * kappa
    m_max = int(np.sqrt(f_max / c) * lx) + 1
    n_max = int(np.sqrt(f_max / c) * ly) + 1
    m, n = np.meshgrid(np.arange(1, m_max + 1), np.arange(1, n_max + 1), indexing="ij")
    f = c * ((m / lx) ** 2 + (n / ly) ** 2)
    return np.sort(f[f < f_max])


class PaperAcoustics:
    """What the bank reads of a paper: κ = √(D/ρh) and the loss roll-off f_loss ∝ κ."""

    def __init__(self, paper: Material):
        self.name = paper.name
        self.kappa = paper.plate_wave_constant
        self.scale = self.kappa / material("printer").plate_wave_constant
        self.f_loss = F_LOSS_PRINTER * self.scale


def resonator_spectrum(l_r: float, l_c: float, freqs: np.ndarray, paper: PaperAcoustics,
                       peak_bins: float = 3.0) -> np.ndarray:
    """Power shape (unnormalised) of a resonator l_r × l_c (m) of ``paper`` at ``freqs``
    (Hz): modal density smoothed over ``peak_bins`` bins × dipole radiation × losses."""
    lx, ly = max(l_r, 1e-3), max(0.5 * l_c, 1e-3)
    df = freqs[1] - freqs[0]
    modes = plate_modes(lx, ly, float(freqs[-1]), paper.kappa)
    hist = np.histogram(modes, bins=len(freqs), range=(freqs[0] - 0.5 * df, freqs[-1] + 0.5 * df))[0].astype(float)
    k = np.arange(-int(4 * peak_bins), int(4 * peak_bins) + 1)
    kernel = np.exp(-0.5 * (k / peak_bins) ** 2)
    density = np.convolve(hist, kernel / kernel.sum(), mode="same")
    modal = 0.15 + density / max(density[freqs > 200].mean(), 1e-12)
    fc = C_AIR / (2 * np.pi * np.sqrt(lx * ly))
    radiation = (freqs / fc) ** 4 / (1.0 + (freqs / fc) ** 4)
    loss = 1.0 / (1.0 + (freqs / paper.f_loss) ** 4)
    return modal * radiation * loss


def constrained_spectrum(freqs: np.ndarray) -> np.ndarray:
    """Constrained friction: nearly white from 150 Hz to the loss roll-off."""
    hp = (freqs / 150.0) ** 2 / (1.0 + (freqs / 150.0) ** 2)
    return hp / (1.0 + (freqs / 12000.0) ** 2)


def _normalise_power(s: np.ndarray, variance: float) -> np.ndarray:
    """Scale a spectrum (bank convention) so its sound has this variance."""
    two_sided = s[0] + s[-1] + 2.0 * s[1:-1].sum()
    return s * variance * (2 * (len(s) - 1)) / two_sided


def _shaped_noise(rng, n: int, fs: int, shape_fn) -> np.ndarray:
    """n samples of white noise filtered (by FFT) to the power shape shape_fn(freqs)."""
    from scipy.fft import next_fast_len

    m = next_fast_len(n, real=True)
    spec = np.fft.rfft(rng.standard_normal(m))
    f = np.fft.rfftfreq(m, 1.0 / fs)
    f[0] = f[1]
    return np.fft.irfft(spec * np.sqrt(shape_fn(f)), m)[:n]


def flap_clip(rng, l_r: float, l_c: float, fs: int, paper: PaperAcoustics) -> np.ndarray:
    size = np.sqrt(max(l_r, 1e-3) * max(0.5 * l_c, 1e-3))
    dur = min(0.35, 0.10 + 0.25 * size / 0.2) * rng.uniform(0.85, 1.15)
    n = int(dur * fs)
    t = np.arange(n) / fs
    tau = dur / 5.0
    env = (1.0 - np.exp(-t / 0.0015)) * np.exp(-t / tau)
    x = _shaped_noise(rng, n, fs, lambda f: resonator_spectrum(l_r, l_c, f, paper, peak_bins=1.5)) * env
    return x / np.max(np.abs(x)) * 0.5


def clac_clip(rng, fs: int, paper: PaperAcoustics) -> np.ndarray:
    n = int(0.015 * fs)
    out = np.zeros(n)
    k = 1 + rng.poisson(2.0)
    # Energies from p(E) ∝ E^-α on [1, 100] (inverse CDF of the truncated Pareto law).
    u = rng.uniform(size=k)
    a1 = 1.0 - POWER_LAW_ALPHA
    energy = (1.0 + u * (100.0 ** a1 - 1.0)) ** (1.0 / a1)
    for e in energy:
        start = int(rng.uniform(0, 0.004) * fs)
        m = n - start
        t = np.arange(m) / fs
        tau = rng.uniform(0.0003, 0.0008)
        lo, hi = CLAC_LOW * paper.scale, CLAC_HIGH * paper.scale
        burst = _shaped_noise(rng, m, fs, lambda f: (f / lo) ** 2 / (1 + (f / lo) ** 2)
                              / (1 + (f / hi) ** 2)) * np.exp(-t / tau)
        out[start:] += np.sqrt(e) * burst / max(np.sqrt(np.mean(burst[: max(1, int(tau * fs))] ** 2)), 1e-12)
    return out / np.max(np.abs(out)) * 0.5


def _int16(x: np.ndarray) -> np.ndarray:
    return np.round(np.clip(x, -1.0, 1.0) * 32767.0).astype(np.int16)


@lru_cache(maxsize=8)
def default_bank(sample_rate: int = 44100, spectrum_size: int = 2048, paper: str = "printer") -> SoundBank:
    """The synthesized bank of ``paper`` (a preset of paper_ros.material) for this sample
    rate and M (cached: built once per process). KeyError names the known papers."""
    m = material(paper)
    acoustics = PaperAcoustics(m)
    rng = np.random.default_rng(SEED)
    freqs = np.arange(spectrum_size // 2 + 1) * sample_rate / spectrum_size
    f = freqs.copy()
    f[0] = f[1]
    crumple = {CONSTRAINED: [_int16(clac_clip(rng, sample_rate, acoustics)) for _ in range(CLAC_VARIANTS)]}
    friction = {CONSTRAINED: _normalise_power(constrained_spectrum(f), FRICTION_VARIANCE * 0.1)}
    friction[CONSTRAINED][0] = 0.0
    for lr in GRID_CM:
        for lc in GRID_CM:
            key = (lr, lc)
            crumple[key] = [_int16(flap_clip(rng, lr / 100, lc / 100, sample_rate, acoustics))
                            for _ in range(CLIP_VARIANTS)]
            s = _normalise_power(resonator_spectrum(lr / 100, lc / 100, f, acoustics), FRICTION_VARIANCE)
            s[0] = 0.0
            friction[key] = s
    bank = SoundBank(sample_rate, spectrum_size, crumple, friction, synthesized=True,
                     material=f"{m.name} paper {m.grammage * 1000:.0f} g/m²",
                     description=f"synthesized default bank (paper_ros.sound.default_bank): plate modes, dipole "
                                 f"radiation and losses of {m.name} paper (κ = {acoustics.kappa:.4f} m²/s, "
                                 f"f_loss = {acoustics.f_loss:.0f} Hz); no recordings")
    bank.check()
    return bank
