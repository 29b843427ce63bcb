"""Sound banks on disk: round trip, validation errors, built from recordings."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from scipy.io import wavfile

from paper_ros.io.sound_bank import MANIFEST, BankError, build_bank, load_bank, save_bank
from paper_ros.sound.analysis import spectral_centroid
from paper_ros.sound.bank import CONSTRAINED, SoundBank
from paper_ros.sound.default_bank import default_bank

FS, M = 44100, 2048


def small_bank() -> SoundBank:
    b = default_bank(FS, M)
    keep = [CONSTRAINED, (10.0, 20.0), (5.0, 5.0)]
    return SoundBank(FS, M, {k: b.crumple[k][:2] for k in keep}, {k: b.friction[k] for k in keep},
                     synthesized=True, description="test")


@pytest.fixture
def bank_dir(tmp_path):
    d = tmp_path / "bank"
    save_bank(small_bank(), d)
    return d


def test_round_trip(bank_dir):
    b, ref = load_bank(bank_dir, FS), small_bank()
    assert set(b.crumple) == set(ref.crumple) and b.synthesized
    for k in ref.crumple:
        assert all(np.array_equal(x, y) for x, y in zip(b.crumple[k], ref.crumple[k]))
        assert np.allclose(b.friction[k], ref.friction[k])


def test_full_default_bank_round_trip_keeps_its_size(tmp_path):
    save_bank(default_bank(FS, M), tmp_path / "d")
    b = load_bank(tmp_path / "d")
    assert b.memory_bytes() == default_bank(FS, M).memory_bytes() <= 10e6


def edit(bank_dir, fn):
    m = yaml.safe_load((bank_dir / MANIFEST).read_text())
    fn(m)
    (bank_dir / MANIFEST).write_text(yaml.safe_dump(m))


@pytest.mark.parametrize("change, message", [
    (lambda m: m.update(format="other"), "format is 'other'"),
    (lambda m: m.update(version=9), "version 9 not supported"),
    (lambda m: m.update(sample_rate="fast"), "sample_rate must be a positive integer"),
    (lambda m: m.update(spectrum_size=1001), "spectrum_size must be an even integer"),
    (lambda m: m.update(colour="blue"), "unknown key 'colour'"),
    (lambda m: m.update(crumple=[]), "'crumple' must be a non-empty list"),
    (lambda m: m["crumple"][0].update(files=[]), "needs a non-empty 'files' list"),
    (lambda m: m["crumple"][1].update(l_c=0), "l_c = 0 is the constrained cell"),
    (lambda m: m["crumple"][1].update(l_r="big"), "needs numeric l_r and l_c"),
    (lambda m: m["crumple"][0]["files"].append("crumple/nope.wav"), "missing clip"),
    (lambda m: m["friction"][0].update(file="friction/nope.npy"), "missing spectrum"),
    (lambda m: m.update(crumple=[c for c in m["crumple"] if c["l_r"] != 0]), "no constrained crumpling"),
    (lambda m: m.update(friction=[c for c in m["friction"] if c["l_r"] != 0]), "no constrained friction"),
])
def test_bad_manifests_are_rejected_with_the_reason(bank_dir, change, message):
    edit(bank_dir, change)
    with pytest.raises(BankError, match=message):
        load_bank(bank_dir)


def test_bad_files_are_rejected_with_the_reason(bank_dir, tmp_path):
    with pytest.raises(BankError, match="no bank.yaml manifest"):
        load_bank(tmp_path)
    with pytest.raises(BankError, match="not a directory"):
        load_bank(tmp_path / "absent")
    with pytest.raises(BankError, match="audio runs at 48000 Hz"):
        load_bank(bank_dir, 48000)
    clip = sorted((bank_dir / "crumple").iterdir())[0]
    wavfile.write(clip, 22050, np.zeros(100, np.int16))
    with pytest.raises(BankError, match="is at 22050 Hz"):
        load_bank(bank_dir)
    wavfile.write(clip, FS, np.zeros((100, 2), np.int16))
    with pytest.raises(BankError, match="must be mono"):
        load_bank(bank_dir)
    clip.write_bytes(b"RIFF not really")
    with pytest.raises(BankError, match="not a readable WAV"):
        load_bank(bank_dir)
    shutil.copy(sorted((bank_dir / "crumple").iterdir())[-1], clip)
    spec = sorted((bank_dir / "friction").iterdir())[0]
    np.save(spec, np.ones(100))
    with pytest.raises(BankError, match=r"expected \(1025,\)"):
        load_bank(bank_dir)
    np.save(spec, -np.ones(1025))
    with pytest.raises(BankError, match="negative or non-finite"):
        load_bank(bank_dir)
    (bank_dir / MANIFEST).write_text("format: [unclosed")
    with pytest.raises(BankError, match="not valid YAML"):
        load_bank(bank_dir)


def test_bank_built_from_recordings(tmp_path):
    rng = np.random.default_rng(0)
    src = tmp_path / "rec"
    src.mkdir()
    rate = 48000                                              # not the bank's rate: resampled
    t = np.arange(int(0.3 * rate)) / rate
    burst = (np.sin(2 * np.pi * 900 * t) * np.exp(-t / 0.05) * 0.5 * 32767).astype(np.int16)
    wavfile.write(src / "crumple_lr10_lc20_a.wav", rate, np.r_[np.zeros(2000, np.int16), burst])
    wavfile.write(src / "clac_1.wav", rate, (rng.standard_normal(300) * 3000).astype(np.int16))
    white = rng.standard_normal(rate) * 0.1
    low = np.convolve(white, np.ones(8) / 8, mode="same")     # a duller friction
    wavfile.write(src / "friction_lr10_lc20.wav", rate, low.astype(np.float32))
    wavfile.write(src / "friction_flat.wav", rate, np.c_[white, white].astype(np.float32))   # stereo: mixed down
    seen = []
    bank = build_bank(src, tmp_path / "bank", progress=lambda i, n: seen.append((i, n)))
    assert seen[-1] == (4, 4)
    b = load_bank(tmp_path / "bank", FS)
    assert not b.synthesized and set(b.crumple) == {CONSTRAINED, (10.0, 20.0)}
    clip = b.crumple[(10.0, 20.0)][0]
    assert abs(len(clip) - 0.3 * FS) < 0.05 * FS               # leading silence trimmed, resampled
    assert spectral_centroid(b.friction[(10.0, 20.0)], FS) < 0.5 * spectral_centroid(b.friction[CONSTRAINED], FS)
    assert b.memory_bytes() == bank.memory_bytes()
    (src / "mystery.wav").write_bytes((src / "clac_1.wav").read_bytes())
    with pytest.raises(BankError, match="cannot tell what mystery.wav is"):
        build_bank(src, tmp_path / "bank2")


def test_grid_lookup_finds_the_same_cells_as_trying_every_key():
    from paper_ros.sound.kernels import cell_index, nearest_cells

    bank = default_bank(44100, 2048)
    keys = np.array(bank.cell_list("crumple")[1:], float)
    grid = cell_index(keys)
    assert len(grid[1]) == 9 and len(grid[2]) == 9                 # the default bank is the thesis' full grid
    brute = (grid[0], np.zeros(0), np.zeros(0), np.zeros((0, 0), np.int64))
    rng = np.random.default_rng(4)
    l_r, l_c = rng.uniform(0.0, 0.4, 5000), rng.uniform(-0.05, 0.4, 5000)
    assert np.array_equal(nearest_cells(grid, l_r, l_c), nearest_cells(brute, l_r, l_c))
    # not a full grid (one cell missing): every key is tried, as numpy's argmin does
    partial = cell_index(keys[1:])
    assert len(partial[1]) == 0
    d = ((keys[1:, None, :] - 100.0 * np.stack([l_r, l_c], 1)[None]) ** 2).sum(axis=2)
    expected = np.where(l_c <= 0.0, 0, 1 + np.argmin(d, axis=0))
    assert np.array_equal(nearest_cells(partial, l_r, l_c), expected)
