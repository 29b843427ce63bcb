"""The audio engine: frames of sound events in, PCM samples out (Sec. 4.3.3–4.4, Algorithm 4).

Per event and resonator:
* crumpling — the nearest (l_r, l_c) cell of the bank, a random variant,
  gain ∝ the event amplitude, spatialized in the time domain (Eq. 4.11:
  direct dipole plus delayed image per mirror plane) and mixed in from the
  event's frame on;
* friction — the cell's power spectrum × (gain ∝ sliding speed)² × the
  dipole/image factor (Eq. 4.12), summed over the frame's resonators; the
  sum is turned into sound by ColoredNoise (iFFT, random phase, M, hop M/2);
* tearing — the r^α crackle (tear_sound.py), amplitude and pitch ∝ speed.

Time: frame k of the simulation starts at sample round(k·frame_dt·fs) after
the first frame heard. ``add_frame`` must come before the samples of that
frame are rendered; ``available()`` says how far the events are known. Every
sample is a function of the events and the seed only: rendering in blocks
of any size gives the same stream.

Voice limit: at most ``max_voices`` crumpling units sound at once. A frame's
new units are ranked by gain·(a/a_ref)³/R and admitted loudest first while
voices are free; the others are dropped (``stats['dropped_units']``). A
sounding unit is never cut (no click). Friction keeps the ``max_voices``
loudest resonators of a frame the same way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paper_ros.sound.bank import SoundBank
from paper_ros.sound.colored_noise import ColoredNoise
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.events import CRUMPLE, FRICTION, TEAR
from paper_ros.sound.spatial import ears, fractional_delay, paths, planes_of, spectrum_factor
from paper_ros.sound.tear_sound import CrackleSource

CRUMPLE_REF = 0.002    # m: event amplitude (∫|ΔH| dA) that plays a clip at gain 1
FRICTION_REF = 0.05    # m/s: sliding speed that plays a spectrum at gain 1
TEAR_LEVEL = 0.02      # RMS of the tear crackle at tear_ref_speed, 1 m away


@dataclass
class _Voice:
    start: int
    data: np.ndarray       # (channels, L) float32, spatialized and scaled


@dataclass
class _Tear:
    start: int
    end: int
    gains: np.ndarray      # (channels,)
    pitch: float
    phase0: float


class AudioEngine:
    def __init__(self, cfg: SoundConfig, bank: SoundBank | None = None):
        from paper_ros.sound.default_bank import default_bank

        self.cfg = cfg
        self.fs, self.M = cfg.sample_rate, cfg.spectrum_size
        self.bank = bank if bank is not None else default_bank(cfg.sample_rate, cfg.spectrum_size)
        if self.bank.sample_rate != self.fs or self.bank.spectrum_size != self.M:
            raise ValueError(f"sound bank is {self.bank.sample_rate} Hz / M={self.bank.spectrum_size}, "
                             f"the engine {self.fs} Hz / M={self.M}")
        self.channels = cfg.channels
        self.rng = np.random.default_rng([cfg.seed, 0])         # unit choice (variants)
        self.listeners = ears(cfg.listener, cfg.listener_right, cfg.channels, cfg.ear_distance)
        self.planes = planes_of(cfg.table_reflection, cfg.table_height, cfg.walls)
        self.freqs = np.arange(self.M // 2 + 1) * self.fs / self.M
        self.noise = ColoredNoise(self.M, self.channels, cfg.seed)
        self.crackle = CrackleSource(cfg.tear_alpha, cfg.seed)
        self.voices: list[_Voice] = []
        self.tears: list[_Tear] = []
        self.tear_phase = 0.0
        self.friction: list[tuple[int, np.ndarray | None]] = [(0, None)]   # (from sample, √S (channels, bins))
        self._grains: dict[int, np.ndarray | None] = {}
        self.rendered = 0            # next sample to render
        self.known = 0               # events are known for samples < known
        self._origin: int | None = None
        self._last_frame: int | None = None
        self._offset = 0             # samples added to a frame's start after a restart of the frame count
        self.stats = {"frames": 0, "events": 0, "units": 0, "dropped_units": 0, "late_events": 0,
                      "frame_restarts": 0}

    # ------------------------------------------------------------------ events
    def frame_start(self, frame: int, frame_dt: float) -> int:
        return self._offset + int(round((frame - self._origin) * frame_dt * self.fs))

    def add_frame(self, frame: int, frame_dt: float, events: list) -> None:
        """The events of simulation frame ``frame`` (lasting ``frame_dt`` s)."""
        if not (np.isfinite(frame_dt) and 0 < frame_dt <= 1.0):
            raise ValueError(f"frame_dt must be in (0, 1] s, got {frame_dt!r}")
        if self._origin is None:
            self._origin = frame
        elif self._last_frame is not None and frame <= self._last_frame:
            # The simulation restarted its count: carry on from where the stream is.
            self.stats["frame_restarts"] += 1
            self._origin, self._offset = frame, max(self.known, self.rendered)
        self._last_frame = frame
        start = self.frame_start(frame, frame_dt)
        end = self.frame_start(frame + 1, frame_dt)
        if start < self.rendered:            # late: sound from now on, never rewrite the past
            self.stats["late_events"] += len(events)
            shift = self.rendered - start
            start, end = start + shift, end + shift
        self.stats["frames"] += 1
        self.stats["events"] += len(events)
        crumples = [e for e in events if e.kind == CRUMPLE]
        self._add_crumples(start, crumples)
        self._set_friction(start, [e for e in events if e.kind == FRICTION])
        self._add_tears(start, end, [e for e in events if e.kind == TEAR])
        self.known = max(self.known, end)

    def _paths(self, r):
        c = self.cfg
        return paths(np.asarray(r.center, float), np.asarray(r.normal, float), float(r.size), self.listeners,
                     self.planes, c.reference_size, c.reference_distance, c.speed_of_sound)

    def _loudness(self, r) -> float:
        """Rough level of a resonator at the listener, a³/R (ranks units before the exact paths)."""
        R = max(float(np.linalg.norm(np.asarray(r.center, float) - self.listeners.mean(axis=0))), 1e-3)
        return (float(r.size) / self.cfg.reference_size) ** 3 / R

    def _ranked(self, units: list, keep: int) -> list:
        """The ``keep`` loudest (level, ...) units, loudest first; the rest counted as dropped."""
        units.sort(key=lambda u: -u[0])
        self.stats["dropped_units"] += max(len(units) - keep, 0)
        return units[:keep]

    def _add_crumples(self, start: int, events: list) -> None:
        units = [(g * self._loudness(r), g, r) for e in events
                 for g in (self.cfg.crumple_gain * e.amplitude / CRUMPLE_REF,) for r in e.resonators]
        if not units:
            return
        sounding = sum(1 for v in self.voices if v.start + v.data.shape[1] > start)
        for _, gain, r in self._ranked(units, max(self.cfg.max_voices - sounding, 0)):
            g, t = self._paths(r)
            key = self.bank.crumple_key(r.l_r, r.l_c, r.constrained)
            clips = self.bank.crumple[key]
            clip = clips[int(self.rng.integers(len(clips)))].astype(np.float64) * (gain / 32767.0)
            d = (t - float(t[:, 0].min())) * self.fs       # delays relative to the nearest direct path
            data = np.zeros((self.channels, len(clip) + int(np.ceil(d.max())) + 3))
            for ch in range(self.channels):
                for j in range(g.shape[1]):
                    y = fractional_delay(clip, float(d[ch, j])) * g[ch, j]
                    data[ch, :len(y)] += y
            self.voices.append(_Voice(start, data.astype(np.float32)))
            self.stats["units"] += 1

    def _set_friction(self, start: int, events: list) -> None:
        units = [(w * self._loudness(r) ** 2, w, r) for e in events
                 for w in ((self.cfg.friction_gain * e.amplitude / FRICTION_REF) ** 2,) for r in e.resonators]
        power = None
        for _, w, r in self._ranked(units, self.cfg.max_voices):
            key = self.bank.friction_key(r.l_r, r.l_c, r.constrained)
            g, t = self._paths(r)
            p = w * self.bank.friction[key][None, :] * spectrum_factor(g, t, self.freqs)
            power = p if power is None else power + p
            self.stats["units"] += 1
        mag = None if power is None else np.sqrt(power)
        if self.friction[-1][0] == start:
            self.friction[-1] = (start, mag)
        else:
            self.friction.append((start, mag))

    def _add_tears(self, start: int, end: int, events: list) -> None:
        for e in events:
            pitch = max(float(e.tear_speed), 0.0) / self.cfg.tear_ref_speed
            if pitch <= 0:
                continue
            R = np.maximum(np.linalg.norm(self.listeners - np.asarray(e.position, float), axis=1), 1e-3)
            gains = TEAR_LEVEL * self.cfg.tear_gain * pitch * self.cfg.reference_distance / R
            self.tears.append(_Tear(start, end, gains, pitch, self.tear_phase))
            self.tear_phase += pitch * (end - start)
            self.stats["units"] += 1

    # --------------------------------------------------------------- rendering
    def available(self) -> int:
        """Samples that can be rendered now (events known)."""
        return max(self.known - self.rendered, 0)

    def render(self, n: int) -> np.ndarray:
        """The next n samples, (n, channels) float32, master gain applied."""
        a, b = self.rendered, self.rendered + n
        out = np.zeros((self.channels, n))
        self._mix_voices(out, a, b)
        self._mix_friction(out, a, b)
        self._mix_tears(out, a, b)
        self.rendered = b
        return (out.T * self.cfg.master_gain).astype(np.float32)

    def _mix_voices(self, out, a, b) -> None:
        keep = []
        for v in self.voices:
            s0, s1 = max(a, v.start), min(b, v.start + v.data.shape[1])
            if s1 > s0:
                out[:, s0 - a:s1 - a] += v.data[:, s0 - v.start:s1 - v.start]
            if v.start + v.data.shape[1] > b:
                keep.append(v)
        self.voices = keep

    def _magnitude_at(self, sample: int):
        starts = [s for s, _ in self.friction]
        i = int(np.searchsorted(starts, max(sample, 0), side="right")) - 1
        return self.friction[max(i, 0)][1]

    def _mix_friction(self, out, a, b) -> None:
        hop, M = self.noise.hop, self.M
        for j in range((a - M) // hop + 1, (b - 1) // hop + 1):
            if j not in self._grains:
                mag = self._magnitude_at(j * hop)
                self._grains[j] = None if mag is None else self.noise.frame(j, mag)
            grain = self._grains[j]
            if grain is None:
                continue
            g0 = j * hop
            s0, s1 = max(a, g0), min(b, g0 + M)
            out[:, s0 - a:s1 - a] += grain[:, s0 - g0:s1 - g0]
        # forget what no later block needs
        for j in [j for j in self._grains if j * hop + M <= b]:
            del self._grains[j]
        while len(self.friction) > 1 and self.friction[1][0] <= (b - M) // hop * hop:
            self.friction.pop(0)

    def _mix_tears(self, out, a, b) -> None:
        keep = []
        for t in self.tears:
            s0, s1 = max(a, t.start), min(b, t.end)
            if s1 > s0:
                phase = t.phase0 + t.pitch * (np.arange(s0, s1) - t.start)
                u = self.crackle.read(phase)
                out[:, s0 - a:s1 - a] += t.gains[:, None] * u[None]
            if t.end > b:
                keep.append(t)
        self.tears = keep


def render_frames(frames, cfg: SoundConfig, bank: SoundBank | None = None, block: int = 1024,
                  tail: float = 0.5) -> np.ndarray:
    """Offline: ``frames`` = iterable of (frame, frame_dt, events); all of them
    rendered (plus ``tail`` seconds for the last sounds to ring out) in blocks
    of ``block`` samples. Returns (n, channels) float32."""
    eng = AudioEngine(cfg, bank)
    chunks = []
    for frame, dt, events in frames:
        eng.add_frame(frame, dt, events)
        while eng.available() >= block:
            chunks.append(eng.render(block))
    eng.known += int(tail * eng.fs)
    while eng.available() > 0:
        chunks.append(eng.render(min(block, eng.available())))
    return np.concatenate(chunks) if chunks else np.zeros((0, cfg.channels), np.float32)
