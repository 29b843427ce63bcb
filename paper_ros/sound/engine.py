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

Unit gains saturate at ``max_unit_gain`` (a violent flip does not play a clip
at ×100), and a peak limiter (``limiter``) keeps the mix under 0.9.

Time: frame k of the simulation starts at sample round(k·frame_dt·fs) after
the first frame heard. Missing frames are silence, up to MAX_GAP (1 s); a
longer jump, or a count that goes back, continues from the stream's present. ``add_frame`` must come before the samples of that
frame are rendered; ``available()`` says how far the events are known. Every
sample is a function of the events and the seed only: rendering in blocks
of any size gives the same stream.

Units: a frame's events become one unit per resonator. Several events of a
frame that set the same resonator vibrating are one resonance, so their
resonators are merged (frame_kernels.kind_units, ``stats['merged_units']``): a
crumpling clip plays once at the sum of their amplitudes, friction keeps the
sum of their powers.

Voice limit: at most ``max_voices`` crumpling units sound at once. Mixing a
unit costs its clip's length once, when it starts, whatever else sounds, so
the default limit sits far above what a session needs; it bounds the work of
a runaway stream. When it binds, a frame's new units are ranked by their
loudest path gain at the listener and admitted loudest first while voices
are free; the others are dropped
(``stats['dropped_units']``). A sounding unit is never cut (no click): it is
mixed, whole and spatialized, into the output buffer when it starts.
Friction keeps the ``max_voices`` loudest resonators of a frame the same way.

Layout (for speed; frame_kernels.py does each step in one numba call): one
float32 buffer, rows 0…C−1 the crumpling units (mixed when they start),
rows C…2C−1 the friction grains (overlap-added when a block first reaches
them; a frame's friction spectrum is made only if a grain reads it). A
block is the sum of the two, taken and cleared. A frame's events arrive as
arrays (event_arrays.EventArrays: a SoundEvents message's layout; a list of
Event is packed into it), and frame_kernels.frame_step takes the whole frame
in one call.
"""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

from paper_ros.sound.bank import SoundBank
from paper_ros.sound.colored_noise import PHASORS, ColoredNoise
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.default_bank import default_bank
from paper_ros.sound.event_arrays import EventArrays
from paper_ros.sound.events import CRUMPLE, FRICTION, TEAR
from paper_ros.sound.frame_kernels import add_grain, count_after, frame_step, friction_grain, kind_units, take_block
from paper_ros.sound.spatial import ears, planes_of
from paper_ros.sound.tear_sound import CrackleSource

CRUMPLE_REF = 0.002    # m: event amplitude (∫|ΔH| dA) that plays a clip at gain 1
FRICTION_REF = 0.05    # m/s: sliding speed that plays a spectrum at gain 1
MAX_GAP = 1.0          # s: a longer jump in the frame count is not filled with silence
MAX_PITCH = 16.0       # the tear crackle's speed-up (and gain) saturates here
LIMIT_THRESHOLD = 0.9  # the mix's peak limiter (cfg.limiter) holds samples under this
LIMIT_RELEASE = 0.05   # s, its release time
UNIFORM_BLOCK = 4096   # uniform draws made at a time for the variant choice
TEAR_LEVEL = 0.005     # RMS of the tear crackle at tear_ref_speed, 1 m away (its bursts peak ~20× higher)


@dataclass
class _Tear:
    start: int
    end: int
    gains: np.ndarray      # (channels,)
    pitch: float
    phase0: float


@dataclass
class _Friction:
    """One frame's friction units: rows and gains (AudioEngine.units_of); the spectrum is made when a grain needs it."""
    start: int
    rows: np.ndarray
    gains: np.ndarray
    magnitude: np.ndarray | None = None


class AudioEngine:
    def __init__(self, cfg: SoundConfig, bank: SoundBank | None = None):

        self.cfg = cfg
        self.fs, self.M = cfg.sample_rate, cfg.spectrum_size
        self.bank = bank if bank is not None else default_bank(cfg.sample_rate, cfg.spectrum_size, cfg.paper)
        if self.bank.sample_rate != self.fs or self.bank.spectrum_size != self.M:
            raise ValueError(f"sound bank is {self.bank.sample_rate} Hz / M={self.bank.spectrum_size}, "
                             f"the engine {self.fs} Hz / M={self.M}")
        self.channels = cfg.channels
        self.rng = np.random.default_rng([cfg.seed, 0])         # unit choice (variants)
        self._u01, self._u01_next = np.zeros(0), 0
        self.listeners = ears(cfg.listener, cfg.listener_right, cfg.channels, cfg.ear_distance)
        planes = planes_of(cfg.table_reflection, cfg.table_height, cfg.walls)
        self._plane_pts = np.array([p for p, _ in planes], float).reshape(-1, 3)
        self._plane_nrm = np.array([n for _, n in planes], float).reshape(-1, 3)
        self.planes = planes
        self.freqs = np.arange(self.M // 2 + 1) * self.fs / self.M
        self._fspectra = np.array([self.bank.friction[k] for k in self.bank.cell_list("friction")], np.float32)  # half the cache
        # Every clip in one int16 pool (mix_units reads them by offset): cell row r holds
        # variants _first[r] … _first[r] + _n_clips[r] − 1.
        cells = [self.bank.crumple[k] for k in self.bank.cell_list("crumple")]
        clips = [c for v in cells for c in v]
        self._n_clips = np.array([len(v) for v in cells], np.int64)
        self._first = np.r_[0, np.cumsum(self._n_clips)[:-1]].astype(np.int64)
        self._clip_len = np.array([len(c) for c in clips], np.int64)
        self._clip_off = np.r_[0, np.cumsum(self._clip_len)[:-1]].astype(np.int64)
        self._pool = np.concatenate(clips).astype(np.int16)
        self._longest_clip = int(self._clip_len.max())
        self._cells_c = self.bank.cell_index("crumple")
        self._cells_f = self.bank.cell_index("friction")
        self.noise = ColoredNoise(self.M, self.channels, cfg.seed)
        self.crackle = CrackleSource(cfg.tear_alpha, cfg.seed)
        # Crumpling units are mixed, whole, into this buffer as they start; buf[:, 0] is sample buf_start.
        # rows 0…C−1 hold the crumpling units, rows C…2C−1 the friction grains (apart, so that each
        # sample's sum is made in one order whatever the block size); float32 halves the mixing cost.
        self._buf = np.zeros((2 * self.channels, 1 << 15), np.float32)
        self._buf_start = 0
        self._ends = np.zeros(0, np.int64)      # end samples of the crumpling units admitted
        self.tears: list[_Tear] = []
        self.tear_phase = 0.0
        self.friction: list[_Friction | None] = []
        self._friction_starts: list[int] = []
        self._next_grain = -1        # friction grains before this one are in the buffer (grain −1 ends at M/2)
        self.rendered = 0            # next sample to render
        self.known = 0               # events are known for samples < known
        self._origin: int | None = None
        self._last_frame: int | None = None
        self._offset = 0             # samples added to a frame's start after a restart of the frame count
        self.stats = {"frames": 0, "events": 0, "units": 0, "merged_units": 0, "dropped_units": 0,
                      "late_events": 0, "frame_restarts": 0, "frame_jumps": 0, "limited_samples": 0}
        self._env = np.zeros(1)
        self._release = float(np.exp(-1.0 / (LIMIT_RELEASE * self.fs)))

    # ------------------------------------------------------------------ events
    def frame_start(self, frame: int, frame_dt: float) -> int:
        return self._offset + int(round((frame - self._origin) * frame_dt * self.fs))

    def add_frame(self, frame: int, frame_dt: float, events: list | EventArrays) -> int:
        """The events of simulation frame ``frame`` (lasting ``frame_dt`` s).
        Returns the stream sample where they start (after any late or jump shift)."""
        if not (math.isfinite(frame_dt) and 0 < frame_dt <= 1.0):
            raise ValueError(f"frame_dt must be in (0, 1] s, got {frame_dt!r}")
        if self._origin is None:
            self._origin = frame
        elif self._last_frame is not None and frame <= self._last_frame:
            # The simulation restarted its count: carry on from where the stream is.
            self.stats["frame_restarts"] += 1
            self._origin, self._offset = frame, max(self.known, self.rendered)
        self._last_frame = frame
        start = self.frame_start(frame, frame_dt)
        if start - max(self.known, self.rendered) > MAX_GAP * self.fs:
            # Frames went missing for more than MAX_GAP (or the count jumped): go on from the
            # stream's present instead of rendering the whole gap as silence.
            self.stats["frame_jumps"] += 1
            self._origin, self._offset = frame, max(self.known, self.rendered)
            start = self.frame_start(frame, frame_dt)
        end = self.frame_start(frame + 1, frame_dt)
        n_events = len(events)
        if start < self.rendered:            # late: sound from now on, never rewrite the past
            self.stats["late_events"] += n_events
            shift = self.rendered - start
            start, end = start + shift, end + shift
        self.stats["frames"] += 1
        self.stats["events"] += n_events
        friction = None
        if n_events:
            friction = self._mix_frame(start, end, events if isinstance(events, EventArrays)
                                       else EventArrays.from_events(events))
        self._set_friction(start, friction)
        self.known = max(self.known, end)
        return start

    def _mix_frame(self, start: int, end: int, ev: EventArrays) -> _Friction | None:
        """A frame's events in one numba call (frame_kernels.frame_step): crumpling units
        merged, admitted and mixed; friction units merged (returned for the grains);
        then its tears, if any."""
        c = self.cfg
        u01 = self._uniforms(len(ev.rows))
        need = self._longest_clip + 64          # room for most units; frame_step says when not
        while need:
            col = self._reserve(start, need)
            (self._ends, units, admitted, need, merged_c, f_rows, f_gains, merged_f, tears) = frame_step(
                ev.kinds, ev.amplitudes, ev.offsets, ev.rows, c.crumple_gain / CRUMPLE_REF,
                c.friction_gain / FRICTION_REF, c.max_unit_gain, self.listeners, self._plane_pts, self._plane_nrm,
                c.reference_size, c.reference_distance, c.speed_of_sound, float(self.fs), c.max_voices, self._ends,
                start, self._cells_c, self._first, self._n_clips, self._clip_off, self._clip_len, u01, self._pool,
                self._buf[:self.channels], col)
        self._u01_next += units                 # the draws the crumpling units took
        n = len(f_rows)
        kept = min(n, c.max_voices)
        s = self.stats
        s["units"] += admitted + kept
        s["dropped_units"] += units - admitted + n - kept
        s["merged_units"] += merged_c + merged_f
        if tears:
            self._add_tears(start, end, ev)
        return _Friction(start, f_rows, f_gains) if n else None

    def units_of(self, events: list | EventArrays, kind: int) -> tuple[np.ndarray, np.ndarray]:
        """The units (rows (U, 9), gains (U,)) a frame's events of ``kind`` (CRUMPLE or
        FRICTION) make, as the engine mixes them: one per resonator the frame sets
        vibrating (frame_kernels.kind_units). A resonator that several events set
        vibrating is one resonance: a crumpling unit plays once at the sum of their
        amplitudes (Sec. 4.3.3: a clip's magnitude is linear in its event's); friction
        keeps the sum of their powers (Eq. 4.12 sums power). Gains are capped at
        max_unit_gain."""
        ev = events if isinstance(events, EventArrays) else EventArrays.from_events(events)
        c = self.cfg
        gain = c.crumple_gain / CRUMPLE_REF if kind == CRUMPLE else c.friction_gain / FRICTION_REF
        rows, gains, _ = kind_units(ev.kinds, ev.amplitudes, ev.offsets, ev.rows, kind, gain, c.max_unit_gain,
                                    kind == FRICTION)
        return rows, gains

    def _uniforms(self, n: int) -> np.ndarray:
        """The next n uniform draws of the engine's generator (drawn UNIFORM_BLOCK at a
        time), not yet consumed: the caller advances ``_u01_next`` by what it used."""
        if self._u01_next + n > len(self._u01):
            self._u01 = np.concatenate((self._u01[self._u01_next:], self.rng.random(max(UNIFORM_BLOCK, n))))
            self._u01_next = 0
        return self._u01[self._u01_next: self._u01_next + n]

    def _reserve(self, start: int, n: int) -> int:
        """Column of sample ``start`` in the buffer, grown or compacted so n columns fit."""
        col = start - self._buf_start
        if col + n <= self._buf.shape[1] and col <= self._buf.shape[1] // 2:
            return col                                                 # fits as it is
        if start - self._buf_start > self._buf.shape[1] // 2:        # drop what is rendered
            cut = self.rendered - self._buf_start
            self._buf = np.concatenate([self._buf[:, cut:], np.zeros((2 * self.channels, cut), np.float32)], axis=1)
            self._buf_start = self.rendered
        need = start - self._buf_start + n
        if need > self._buf.shape[1]:
            extra = max(need - self._buf.shape[1], self._buf.shape[1])
            self._buf = np.concatenate([self._buf, np.zeros((2 * self.channels, extra), np.float32)], axis=1)
        return start - self._buf_start

    def _set_friction(self, start: int, entry: _Friction | None) -> None:
        """Keep the frame's friction units (None: silent); their spectrum is made when a grain reads it."""
        if self._friction_starts and self._friction_starts[-1] == start:
            self.friction[-1] = entry
        else:
            self.friction.append(entry)
            self._friction_starts.append(start)

    def _add_tears(self, start: int, end: int, ev: EventArrays) -> None:
        for i in np.flatnonzero(ev.kinds == TEAR):
            pitch = min(max(float(ev.tear_speeds[i]), 0.0) / self.cfg.tear_ref_speed, MAX_PITCH)
            if pitch <= 0:
                continue
            R = np.maximum(np.linalg.norm(self.listeners - ev.positions[i], axis=1), 1e-3)
            gains = TEAR_LEVEL * self.cfg.tear_gain * pitch * self.cfg.reference_distance / R
            self.tears.append(_Tear(start, end, gains, pitch, self.tear_phase))
            self.tear_phase += pitch * (end - start)
            self.stats["units"] += 1

    def sounding(self, sample: int) -> int:
        """Crumpling units still sounding at ``sample``."""
        return count_after(self._ends, sample)

    # --------------------------------------------------------------- rendering
    def available(self) -> int:
        """Samples that can be rendered now (events known)."""
        return max(self.known - self.rendered, 0)

    def render(self, n: int) -> np.ndarray:
        """The next n samples, (n, channels) float32, master gain applied."""
        a, b = self.rendered, self.rendered + n
        self._add_grains(b)
        c0 = self._reserve(a, n)
        if self.tears:
            self._mix_tears(self._buf[:self.channels, c0:c0 + n], a, b)
        y, limited = take_block(self._buf, c0, n, self.channels, float(self.cfg.master_gain), self._env,
                                LIMIT_THRESHOLD, self._release, bool(self.cfg.limiter))
        self.stats["limited_samples"] += limited
        self.rendered = b
        return y

    def _grain(self, j: int):
        """Friction grain j before its window (channels, M), or None when silent: the
        spectrum of the frame holding sample j·hop (made once per frame), random phases, iFFT."""
        if not self.friction:
            return None
        i = max(bisect_right(self._friction_starts, max(j * self.noise.hop, 0)) - 1, 0)
        e = self.friction[i]
        if e is None:
            return None
        if e.magnitude is not None:
            return self.noise.raw(j, e.magnitude)
        c = self.cfg
        e.magnitude = friction_grain(e.rows, e.gains, self.listeners, self._plane_pts, self._plane_nrm, c.reference_size,
                                     c.reference_distance, c.speed_of_sound, c.max_voices, self._cells_f,
                                     self._fspectra, self.fs / self.M, self.noise.spectrum, self.noise.scale,
                                     self.noise.key(j), PHASORS)
        return self.noise.transform()

    def _add_grains(self, b: int) -> None:
        """Overlap-add into the buffer every friction grain that starts before sample b
        (grain j spans j·hop … j·hop + M; its spectrum is the frame's at j·hop)."""
        hop, M = self.noise.hop, self.M
        while self._next_grain * hop < b:
            j = self._next_grain
            self._next_grain += 1
            raw = self._grain(j)
            if raw is None:
                continue
            skip = max(self.rendered - j * hop, 0)           # the part of grain −1 before sample 0
            col = self._reserve(j * hop + skip, M - skip)
            add_grain(self._buf[self.channels:], col, raw, self.noise.window, skip)
        # forget the frames no later grain reads
        first_needed = self._next_grain * hop
        while len(self._friction_starts) > 1 and self._friction_starts[1] <= first_needed:
            self._friction_starts.pop(0)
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


def warm_up_engine(cfg: SoundConfig, bank: SoundBank | None = None) -> None:
    """Load every kernel of the engine (numba's cache) on a throwaway engine: a frame of
    one crumpling, friction and tear event, one of two events on one resonator (the
    merge), and the chunks they make; so that a live stream's first events do not wait."""
    eng = AudioEngine(cfg, bank)
    row = np.array([[0.05, 0.05, 0.01, 0.0, 0.0, 1.0, 0.03, 0.05, 0.02]])
    pos = np.full((3, 3), 0.05)
    one = EventArrays(np.array([CRUMPLE, FRICTION, TEAR], np.uint8), np.array([0.002, 0.05, 0.001]), pos,
                      np.zeros(3, np.uint8), np.array([0.0, 0.0, 0.05]), np.array([0, 1, 2, 2], np.int64),
                      np.repeat(row, 2, axis=0), np.zeros(2, np.int64))
    two = EventArrays(np.array([CRUMPLE, CRUMPLE], np.uint8), np.array([0.001, 0.001]), pos[:2],
                      np.zeros(2, np.uint8), np.zeros(2), np.array([0, 1, 2], np.int64),
                      np.repeat(row, 2, axis=0), np.zeros(2, np.int64))
    eng.add_frame(0, 1.0 / 60, one)
    eng.add_frame(1, 1.0 / 60, two)
    while eng.available() >= cfg.chunk_size:
        eng.render(cfg.chunk_size)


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
