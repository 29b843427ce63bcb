"""The bank builder on recordings in the formats a recorder writes (io/sound_bank.py):
44.1 and 48 kHz, mono and stereo, 16-bit, 24-bit and float WAV, named as the README
says. What it cannot use — a name it cannot read, a silent clip, a rate below the
bank's — is refused with the file and the reason."""
from __future__ import annotations

import wave

import numpy as np
import pytest
from scipy.io import wavfile

from paper_ros.io.sound_bank import BankError, build_bank, load_bank
from paper_ros.sound.bank import CONSTRAINED

FS = 44100


def write_24bit(path, rate: int, x: np.ndarray) -> None:
    """x (n,) or (n, channels) in [-1, 1] as 24-bit PCM (scipy writes no 24-bit)."""
    x = np.asarray(x, float).reshape(len(x), -1)
    v = np.round(np.clip(x, -1, 1) * (2 ** 23 - 1)).astype("<i4")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(x.shape[1])
        w.setsampwidth(3)
        w.setframerate(rate)
        w.writeframes(v.reshape(-1).view(np.uint8).reshape(-1, 4)[:, :3].tobytes())


def burst(rate: int) -> np.ndarray:
    """A 900 Hz flap decaying over 50 ms after 40 ms of silence, 0.3 s in all."""
    t = np.arange(int(0.26 * rate)) / rate
    return np.r_[np.zeros(int(0.04 * rate)), 0.5 * np.sin(2 * np.pi * 900 * t) * np.exp(-t / 0.05)]


def recordings(folder, rng):
    """One of each format; returns what each file is."""
    folder.mkdir()
    wavfile.write(folder / "crumple_lr10_lc20_a.wav", 44100, (burst(44100) * 32767).astype(np.int16))
    write_24bit(folder / "crumple_lr10_lc20_b.wav", 48000, np.c_[burst(48000), burst(48000)])   # 24-bit stereo
    wavfile.write(folder / "clac_1.wav", 48000, (0.2 * rng.standard_normal(400)).astype(np.float32))
    wavfile.write(folder / "clac_2.wav", 44100, np.c_[(rng.standard_normal(400) * 6000).astype(np.int16),
                                                      (rng.standard_normal(400) * 6000).astype(np.int16)])
    t = np.arange(48000) / 48000
    write_24bit(folder / "friction_lr10_lc20.wav", 48000, 0.4 * np.sin(2 * np.pi * 3000 * t)
                + 0.01 * rng.standard_normal(len(t)))
    white = 0.1 * rng.standard_normal(44100)
    wavfile.write(folder / "friction_flat.wav", 44100, np.c_[white, white].astype(np.float32))


def test_every_format_a_recorder_writes_builds_a_bank(tmp_path):
    recordings(tmp_path / "rec", np.random.default_rng(0))
    build_bank(tmp_path / "rec", tmp_path / "bank", sample_rate=FS)
    b = load_bank(tmp_path / "bank", FS)
    assert set(b.crumple) == {CONSTRAINED, (10.0, 20.0)} and set(b.friction) == {CONSTRAINED, (10.0, 20.0)}
    assert len(b.crumple[(10.0, 20.0)]) == 2 and len(b.crumple[CONSTRAINED]) == 2
    a16, b24 = (np.asarray(c, float) for c in b.crumple[(10.0, 20.0)])
    n = min(len(a16), len(b24))
    assert abs(len(a16) - len(b24)) <= 0.01 * n                       # 48 kHz resampled to the bank's rate
    assert np.corrcoef(a16[:n], b24[:n])[0, 1] > 0.99                  # the same flap, 16-bit and 24-bit
    spectrum = b.friction[(10.0, 20.0)]
    peak_hz = np.argmax(spectrum) * FS / (2 * (len(spectrum) - 1))
    assert abs(peak_hz - 3000.0) <= FS / 2048                          # the 48 kHz tone where it was


@pytest.mark.parametrize("name, write, reason", [
    ("crumple10_20.wav", lambda p: wavfile.write(p, FS, (burst(FS) * 32767).astype(np.int16)),
     "cannot tell what crumple10_20.wav is"),
    ("clac_9.wav", lambda p: wavfile.write(p, FS, np.zeros(400, np.int16)), "clac_9.wav is silent"),
    ("crumple_lr5_lc10.wav", lambda p: wavfile.write(p, FS, np.full(400, 10, np.int16)),   # −70 dBFS hiss
     "crumple_lr5_lc10.wav is silent"),
    ("friction_lr5_lc10.wav", lambda p: wavfile.write(p, 22050, (0.1 * np.random.default_rng(1).standard_normal(
        22050)).astype(np.float32)), "friction_lr5_lc10.wav is recorded at 22050 Hz, below the bank's 44100 Hz"),
])
def test_what_cannot_be_used_is_refused_with_the_file_and_the_reason(tmp_path, name, write, reason):
    recordings(tmp_path / "rec", np.random.default_rng(0))
    write(tmp_path / "rec" / name)
    with pytest.raises(BankError, match=reason):
        build_bank(tmp_path / "rec", tmp_path / "bank", sample_rate=FS)
    assert not (tmp_path / "bank").exists()                           # nothing half-written
