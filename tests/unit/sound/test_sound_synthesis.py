"""Synthesis (Sec. 4.3.3–4.4): colored noise, friction and crumpling units,
spatialization, tearing, determinism and block-size invariance."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sound.analysis import kurtosis, periodogram, spectral_centroid, spectral_flatness
from paper_ros.sound.bank import CONSTRAINED, SoundBank
from paper_ros.sound.colored_noise import ColoredNoise
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.default_bank import default_bank
from paper_ros.sound.engine import AudioEngine, render_frames
from paper_ros.sound.event_arrays import EventArrays
from paper_ros.sound.events import CRUMPLE, FRICTION, TEAR, Event
from paper_ros.sound.resonators import Resonator
from paper_ros.sound.spatial import ears, paths, planes_of, spectrum_factor

FS, M = 44100, 2048
DT = 1.0 / 60


def resonator(l_r, l_c, center=(0.05, 0.05, 0.03), normal=(0.0, -1.0, 0.0), size=None):
    size = np.sqrt(l_r * max(l_c, l_r) / 2 / np.pi) if size is None else size
    return Resonator(0, l_r, l_c, np.array(center, float), np.array(normal, float), size, np.zeros(0, int))


def event(kind, amplitude, res=(), speed=0.0, pos=(0.05, 0.05, 0.03)):
    return Event(kind, amplitude, np.array(pos, float), np.zeros(0, int), tear_speed=speed, resonators=list(res))


def ola(noise: ColoredNoise, mag: np.ndarray, frames: int) -> np.ndarray:
    out = np.zeros((frames + 1) * noise.hop)
    for j in range(frames):
        out[j * noise.hop: j * noise.hop + noise.M] += noise.frame(j, mag[None])[0]
    return out[noise.M: frames * noise.hop]       # where every sample has its two frames


def third_octave_db(power, fs, lo=200.0, hi=16000.0):
    f = np.arange(len(power)) * fs / (2 * (len(power) - 1))
    edges = lo * 2.0 ** (np.arange(0, np.log2(hi / lo) * 3 + 1) / 3)
    return np.array([10 * np.log10(power[(f >= a) & (f < b)].mean()) for a, b in zip(edges[:-1], edges[1:])])


def test_colored_noise_has_its_target_spectrum_within_1_db():
    target = default_bank(FS, M).friction[(10.0, 10.0)]
    x = ola(ColoredNoise(M, 1, seed=3), np.sqrt(target), 900)       # ≈ 21 s
    err = third_octave_db(periodogram(x, M), FS) - third_octave_db(target, FS)
    assert np.max(np.abs(err)) <= 1.0, err
    # and overall: its variance is the spectrum's (bank convention)
    two_sided = target[0] + target[-1] + 2 * target[1:-1].sum()
    assert np.var(x) == pytest.approx(two_sided / M, rel=0.03)


def test_sine_window_keeps_power_constant_across_the_hop_where_hann_flutters():
    noise = ColoredNoise(M, 1, seed=1)
    mag = np.ones((1, M // 2 + 1))
    hann = np.hanning(M + 2)[1:-1]

    def flutter(window):
        acc = np.zeros(noise.hop)
        n = 400
        for j in range(n):
            raw = noise.frame(j, mag)[0] / noise.window          # unwindowed frame
            prev = noise.frame(j - 1, mag)[0] / noise.window
            # the second half of frame j-1 overlaps the first half of frame j
            y = window[noise.hop:] * prev[noise.hop:] + window[:noise.hop] * raw[:noise.hop]
            acc += y ** 2
        acc /= n
        smooth = np.convolve(acc, np.ones(64) / 64, mode="valid")
        return 10 * np.log10(smooth.max() / smooth.min())
    assert flutter(noise.window) < 0.8
    assert flutter(hann) > 2.0


def friction_sound(res, seconds=3.0, speed=0.1, cfg=None):
    frames = [(k, DT, [event(FRICTION, speed, [res])]) for k in range(int(seconds / DT))]
    return render_frames(frames, cfg or SoundConfig(limiter=False), tail=0.0)[:, 0]


def test_friction_centroid_falls_as_the_sheet_grows_a6_a5_a4():
    sheets = {"A6": (0.105, 0.148), "A5": (0.148, 0.210), "A4": (0.210, 0.297)}
    cents = {}
    for name, (lr, lc) in sheets.items():
        x = friction_sound(resonator(lr, lc, size=np.sqrt(lr * lc / np.pi)))
        cents[name] = spectral_centroid(periodogram(x[M:], M), FS)
    assert cents["A6"] > cents["A5"] > cents["A4"], cents


def test_flat_sheet_friction_is_quieter_and_whiter_than_a_curved_one():
    flat = friction_sound(resonator(0.21, 0.0, size=0.1))         # constrained: no free border
    curved = friction_sound(resonator(0.21, 0.297, size=0.1))
    pf, pc = periodogram(flat[M:], M), periodogram(curved[M:], M)
    assert np.sqrt(np.mean(flat ** 2)) < 0.5 * np.sqrt(np.mean(curved ** 2))
    assert spectral_flatness(pf) > spectral_flatness(pc) + 0.2


def test_image_source_first_notch_at_half_a_wavelength_of_path_difference():
    d, listener = 0.04, np.array([0.6, 0.0, 0.10])
    centre, normal = np.array([0.0, 0.0, d]), np.array([1.0, 0.0, 0.0])   # dipole facing the listener
    planes = planes_of(True, 0.0, [])
    g, t = paths(centre, normal, 0.05, listener[None], planes, 0.05, 1.0, 343.0)
    dR = np.linalg.norm(listener - centre * [1, 1, -1]) - np.linalg.norm(listener - centre)
    f = np.linspace(20, 20000, 200000)
    H = spectrum_factor(g, t, f)[0]
    first_min = f[np.nonzero((H[1:-1] < H[:-2]) & (H[1:-1] < H[2:]))[0][0] + 1]
    assert first_min == pytest.approx(343.0 / (2 * dR), rel=0.002)
    # the engine's friction shows the same notch (white constrained spectrum)
    cfg = SoundConfig(listener=listener.tolist(), limiter=False)
    x = friction_sound(Resonator(0, 0.0, 0.0, centre, normal, 0.05, np.zeros(0, int)), seconds=6.0, cfg=cfg)
    p = periodogram(x[M:], M)
    fb = np.arange(len(p)) * FS / M
    k = int(round(343.0 / (2 * dR) / (FS / M)))
    ref = np.r_[p[int(k * 0.5): int(k * 0.7)], p[int(k * 1.3): int(k * 1.5)]].mean()
    assert 10 * np.log10(ref / p[k - 1:k + 2].mean()) > 10.0, fb[k]


def impulse_bank() -> SoundBank:
    click = np.zeros(64, np.int16)
    click[0] = 32767
    base = default_bank(FS, M)
    return SoundBank(FS, M, {CONSTRAINED: [click]}, dict(base.friction))


def test_crumple_unit_is_the_direct_dipole_plus_its_delayed_image():
    centre, normal = np.array([0.0, 0.0, 0.05]), np.array([1.0, 0.0, 0.0])
    listener = np.array([0.5, 0.0, 0.2])
    cfg = SoundConfig(listener=listener.tolist(), master_gain=1.0, limiter=False)
    eng = AudioEngine(cfg, impulse_bank())
    r = Resonator(0, 0.0, 0.0, centre, normal, 0.05, np.zeros(0, int))
    eng.add_frame(0, DT, [event(CRUMPLE, 0.002, [r])])
    y = eng.render(2048)[:, 0]
    g, t = paths(centre, normal, 0.05, listener[None], eng.planes, 0.05, 1.0, 343.0)
    lag = (t[0, 1] - t[0, 0]) * FS
    assert y[0] == pytest.approx(g[0, 0], rel=1e-3)              # direct path at the frame's first sample
    k = int(np.floor(lag))
    assert np.argmax(np.abs(y[2:])) + 2 in (k, k + 1)            # the image, (R̃ − R)/c later
    assert y[k - 1:k + 3].sum() == pytest.approx(g[0, 1], rel=1e-3)   # 4-tap fractional delay keeps the gain


def test_tear_crackle_kurtosis_grows_with_alpha_and_rms_with_speed():
    def tear(alpha, speed, seconds=2.0):
        cfg = SoundConfig(tear_alpha=alpha, table_reflection=False)
        frames = [(k, DT, [event(TEAR, 0.001, speed=speed)]) for k in range(int(seconds / DT))]
        return render_frames(frames, cfg, tail=0.0)[:, 0]
    k = [kurtosis(tear(a, 0.1)) for a in (1.0, 10.0, 100.0)]
    assert k[0] < k[1] < k[2] and k[0] < 6 and k[2] > 30, k      # w·r: 3·(1/5)/(1/3)² = 5.4
    rms = [np.sqrt(np.mean(tear(100.0, v) ** 2)) for v in (0.05, 0.1, 0.2)]
    assert rms[0] < rms[1] < rms[2]
    assert rms[2] / rms[1] == pytest.approx(2.0, rel=0.25)       # amplitude linear in speed


def session_frames(n=150):
    out = []
    for k in range(n):
        ev = []
        if k % 17 == 3:
            ev.append(event(CRUMPLE, 0.003 * (1 + k % 3), [resonator(0.1, 0.2), resonator(0.05, 0.0)]))
        if 20 < k < 120:
            ev.append(event(FRICTION, 0.02 + 0.001 * k, [resonator(0.1, 0.1)]))
        if 60 < k < 90:
            ev.append(event(TEAR, 0.001, speed=0.05 + 0.002 * k))
        out.append((k, DT, ev))
    return out


def test_a_frame_as_arrays_sounds_as_its_events_and_converts_back():
    frames = session_frames()
    as_arrays = [(k, dt, EventArrays.from_events(ev)) for k, dt, ev in frames]
    cfg = SoundConfig(channels=2)
    assert np.array_equal(render_frames(frames, cfg), render_frames(as_arrays, cfg))
    k, dt, ev = next(f for f in frames if len(f[2]) == 3)
    back = EventArrays.from_events(ev).events()
    assert [(e.kind, e.amplitude, e.tear_speed) for e in back] == [(e.kind, e.amplitude, e.tear_speed) for e in ev]
    for a, b in zip(back, ev):
        assert np.array_equal(a.resonator_rows(), b.resonator_rows())
        assert np.array_equal(a.position, b.position)
    assert len(EventArrays.empty()) == 0 and EventArrays.empty().offsets.tolist() == [0]


@pytest.mark.parametrize("channels", [1, 2])
def test_blocks_of_any_size_give_the_same_stream(channels):
    cfg = SoundConfig(channels=channels)
    ref = render_frames(session_frames(), cfg, block=2048)
    for block in (64, 512):
        other = render_frames(session_frames(), cfg, block=block)
        assert other.shape == ref.shape
        assert np.max(np.abs(other - ref)) <= 1e-7
    # no discontinuity at the joins: the steps across block borders are like the steps inside
    x = ref[:, 0]
    steps = np.abs(np.diff(x))
    joins = steps[np.arange(1023, len(steps), 1024)]
    assert joins.max() <= steps.max() and np.mean(joins) < 3 * np.mean(steps) + 1e-9


def test_limiter_holds_the_mix_under_its_threshold_and_unit_gains_saturate():
    loud = [(k, DT, [event(CRUMPLE, 5.0, [resonator(0.2, 0.3, size=0.1)] * 3),
                     event(FRICTION, 3.0, [resonator(0.2, 0.3, size=0.1)])]) for k in range(30)]
    y = render_frames(loud, SoundConfig())
    assert np.abs(y).max() <= 0.9 + 1e-6
    raw = render_frames(loud, SoundConfig(limiter=False))
    assert np.abs(raw).max() > 1.0                          # it had work to do
    quiet = render_frames(session_frames(40), SoundConfig(crumple_gain=0.2, friction_gain=0.2))
    assert np.array_equal(quiet, render_frames(session_frames(40), SoundConfig(crumple_gain=0.2, friction_gain=0.2,
                                                                            limiter=False)))
    eng = AudioEngine(SoundConfig(max_unit_gain=8.0))
    rows, gains = eng.units_of([event(CRUMPLE, 1.0, [resonator(0.1, 0.2)])], CRUMPLE)
    assert gains[0] == 8.0                                  # 500 × the reference amplitude plays at ×8
    assert rows[0, 7:].tolist() == [0.1, 0.2]               # l_r, l_c


def test_same_seed_same_samples_other_seed_other_samples():
    a = render_frames(session_frames(), SoundConfig(seed=5))
    b = render_frames(session_frames(), SoundConfig(seed=5))
    c = render_frames(session_frames(), SoundConfig(seed=6))
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_stereo_ears_hear_a_source_on_the_right_louder_on_the_right():
    cfg = SoundConfig(channels=2, listener=[0.0, 0.0, 0.3], table_reflection=False)
    r = resonator(0.1, 0.2, center=(0.5, 0.0, 0.3), normal=(-1.0, 0.0, 0.0))
    x = render_frames([(k, DT, [event(FRICTION, 0.1, [r])]) for k in range(60)], cfg)
    left, right = np.sqrt(np.mean(x ** 2, axis=0))
    assert right > left
    assert ears([0, 0, 0.3], [1, 0, 0], 2, 0.18)[1, 0] == pytest.approx(0.09)


def test_a_burst_of_1000_resonators_keeps_the_voice_limit_and_the_stream():
    cfg = SoundConfig(max_voices=32)
    eng = AudioEngine(cfg)
    burst = [event(CRUMPLE, 0.001 * (1 + i % 7), [resonator(0.1, 0.2, center=(0.001 * i, 0.0, 0.01))])
             for i in range(1000)]
    eng.add_frame(0, DT, burst)
    eng.add_frame(1, DT, [])
    y = eng.render(eng.available())
    assert np.all(np.isfinite(y))
    assert eng.stats["units"] == 32 and eng.stats["dropped_units"] == 1000 - 32
    assert len(y) == round(2 * DT * FS)


def test_events_of_a_frame_on_one_resonator_are_one_unit_at_their_summed_amplitude():
    r, other = resonator(0.1, 0.2), resonator(0.1, 0.2, center=(0.02, 0.0, 0.01))
    amps = [0.0004, 0.0002, 0.0001]
    merged = AudioEngine(SoundConfig())
    merged.add_frame(0, DT, [event(CRUMPLE, a, [r]) for a in amps] + [event(CRUMPLE, 0.0003, [other])])
    assert merged.stats["units"] == 2 and merged.stats["merged_units"] == 2 and merged.stats["dropped_units"] == 0
    rows, gains = merged.units_of([event(CRUMPLE, a, [r]) for a in amps] + [event(CRUMPLE, 0.0003, [other])],
                                  CRUMPLE)
    assert len(rows) == 2 and gains == pytest.approx([sum(amps) / 0.002, 0.0003 / 0.002])
    # the sum of the powers for friction: √(Σ g²) is the merged gain
    rows, gains = merged.units_of([event(FRICTION, a, [r]) for a in amps], FRICTION)
    assert len(rows) == 1 and gains[0] == pytest.approx(np.sqrt(sum((a / 0.05) ** 2 for a in amps)))
    # one clip at the summed amplitude sounds as loud as the three would together on one variant
    one = render_frames([(0, DT, [event(CRUMPLE, sum(amps), [r])])], SoundConfig(limiter=False))
    three = render_frames([(0, DT, [event(CRUMPLE, a, [r]) for a in amps])], SoundConfig(limiter=False))
    assert np.array_equal(one, three)


def test_late_frames_sound_from_now_and_restarts_carry_on():
    eng = AudioEngine(SoundConfig())
    for k in range(10):
        eng.add_frame(k, DT, [])
    eng.render(eng.available())
    eng.add_frame(0, DT, [event(CRUMPLE, 0.004, [resonator(0.1, 0.2)])])     # the simulation restarted
    assert eng.stats["frame_restarts"] == 1
    y = eng.render(eng.available())
    assert np.abs(y[:10]).max() > 0            # its sound starts at the stream's present, not in the past


def test_default_bank_is_synthesized_small_and_shape_dependent():
    b = default_bank(FS, M)
    assert b.synthesized and "synthesized" in b.description
    assert b.memory_bytes() <= 10e6
    assert len(b.crumple) == 82 and len(b.friction) == 82         # 9 × 9 grid plus (0, 0)
    # clac clips are a few ms, flap bursts last longer on larger pieces
    assert max(len(c) for c in b.crumple[CONSTRAINED]) / FS < 0.02
    assert np.mean([len(c) for c in b.crumple[(2.5, 2.5)]]) < np.mean([len(c) for c in b.crumple[(30.0, 30.0)]])
    f = lambda k: spectral_centroid(b.friction[k], FS)  # noqa: E731
    assert f((2.5, 2.5)) > f((10.0, 10.0)) > f((30.0, 30.0))
    assert b.cell("crumple", 0.11, 0.19) == (10.0, 20.0)
    assert b.cell("crumple", 0.11, 0.0) == CONSTRAINED
    assert b.cell("friction", 0.5, 0.5) == (30.0, 30.0)


def test_friction_power_kernel_matches_eq_4_12():
    from paper_ros.sound.kernels import dipole_paths, friction_power

    rng = np.random.default_rng(2)
    N, planes = 5, planes_of(True, 0.0, [1.0, 0.0, 0.0, -1.0, 0.0, 0.0])      # table and a wall at x = 1 m
    c = rng.uniform(0, 0.1, (N, 3))
    n = rng.normal(size=(N, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    lis = ears([0.05, -0.4, 0.3], [1, 0, 0], 2, 0.18)
    pts = np.array([p for p, _ in planes])
    nrm = np.array([q for _, q in planes])
    g, t = dipole_paths(c, n, rng.uniform(0.01, 0.05, N), lis, pts, nrm, 0.05, 1.0, 343.0)
    spectra = rng.uniform(0.5, 1.0, (3, M // 2 + 1))
    keys, w = rng.integers(0, 3, N), rng.uniform(0.1, 1.0, N)
    fast = friction_power(spectra, keys, w, g, t, FS / M)
    freqs = np.arange(M // 2 + 1) * FS / M
    ref = sum(w[i] * spectra[keys[i]][None] * spectrum_factor(g[i], t[i], freqs) for i in range(N))
    assert np.allclose(fast, ref, rtol=1e-9, atol=1e-12)


def test_a_jump_in_the_frame_count_is_not_rendered_as_silence():
    eng = AudioEngine(SoundConfig())
    eng.add_frame(0, DT, [])
    eng.add_frame(2 ** 40, DT, [event(CRUMPLE, 0.004, [resonator(0.1, 0.2)])])
    assert eng.stats["frame_jumps"] == 1
    assert eng.available() == 2 * round(DT * FS)          # two frames of audio, not 2^40
    y = eng.render(eng.available())
    assert np.abs(y[round(DT * FS):]).max() > 0           # the event sounds right after the first frame
    eng.add_frame(2 ** 40 + 3, DT, [])                     # a short gap stays silence, in time
    assert eng.available() == 3 * round(DT * FS)


def test_voices_go_to_the_loudest_resonators_first():
    from paper_ros.sound.frame_kernels import _levels, _loudest

    rng = np.random.default_rng(3)
    g, w = rng.normal(size=(20, 2, 3)), rng.uniform(size=20)
    peak = w * np.abs(g).sum(axis=2).max(axis=1)            # a clip: its loudest ear's summed path gains
    power = w * (g ** 2).sum(axis=2).max(axis=1)            # a spectrum: its loudest ear's power
    assert np.allclose(_levels(g, w, False), peak) and np.allclose(_levels(g, w, True), power)
    assert list(_loudest(peak, 5)) == list(np.argsort(-peak, kind="stable")[:5])
    tied = np.array([1.0, 2.0, 2.0, 0.5])
    assert list(_loudest(tied, 3)) == [1, 2, 0]              # ties keep their order
