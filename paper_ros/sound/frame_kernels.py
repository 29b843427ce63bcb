"""numba kernels that do one audio-engine step in one call (engine.py drives them).

Each replaces a dozen small numpy operations whose call overhead, at 60
frames and 43 blocks a second, cost more than the arithmetic:

* ``crumple_frame``: a frame's crumpling units: dipole paths, voice
  admission (loudest path gain first, stable), bank cell, variant, mixing;
* ``friction_grain``: a frame's friction spectrum: paths, the loudest
  ``max_voices`` resonators kept (in their order), bank cells, weights
  (gain²), the power summed (Eq. 4.12);
* ``add_grain``: a windowed friction grain overlap-added into the buffer;
* ``take_block``: a block out of the buffer (units + grains), master gain,
  peak limiter, the buffer's columns cleared;
* ``frame_units``: a frame's resonator rows made one per resonator (equal rows
  merged, ``same_rows``) and their gains;
* ``kind_units``: the same for the events of one kind of a frame given as
  arrays (event_arrays.EventArrays);
* ``frame_step``: a whole frame of events: its crumpling units merged,
  admitted and mixed, its friction units merged (what the engine keeps for
  the grains), its tears counted.
"""
from __future__ import annotations

import numba
import numpy as np

from paper_ros.sound.events import CRUMPLE, FRICTION, TEAR
from paper_ros.sound.kernels import (
    dipole_paths,
    friction_magnitude,
    limit,
    mix_units,
    nearest_cells,
    noise_spectrum,
    unit_extents,
)


@numba.njit(cache=True)
def _loudest(level, n):
    """Indices of the n largest levels, loudest first, ties in input order."""
    return np.argsort(-level, kind="mergesort")[:n]


@numba.njit(cache=True)
def _levels(g, weights, power):
    """weights[i] × the loudest listening position's Σ_j |g_ij| (a clip's peak), or
    Σ_j g_ij² when ``power`` (a spectrum's power): how a resonator ranks for a voice."""
    N, C, J = g.shape
    level = np.empty(N)
    for i in range(N):
        m = 0.0
        for ch in range(C):
            s = 0.0
            for j in range(J):
                s += g[i, ch, j] * g[i, ch, j] if power else abs(g[i, ch, j])
            m = max(m, s)
        level[i] = weights[i] * m
    return level


@numba.njit(cache=True)
def crumple_frame(rows, gains, listeners, plane_pts, plane_nrm, ref_size, ref_dist, c, fs, max_voices, ends, start,
                  keys, first, n_clips, clip_off, clip_len, u01, pool, buf, col):
    """Admit and mix a frame's crumpling units (rows and gains: kind_units) starting at
    stream sample ``start``, column ``col`` of ``buf`` (C, n) float32. ``ends``: end
    samples of the units admitted before; a voice is free when its unit ended by
    ``start``. ``u01`` (N,) uniform draws pick the variants; ``keys`` is the bank's
    kernels.cell_index of the crumpling table. Returns (the ends
    still sounding and those of the units admitted, admitted, needed): when
    ``needed`` > 0 nothing was mixed, the buffer must hold ``needed`` columns from
    ``col`` (and ends is returned unchanged)."""
    N = rows.shape[0]
    live = ends[ends > start]
    free = max_voices - live.shape[0]
    g, t = dipole_paths(rows[:, 0:3], rows[:, 3:6], rows[:, 6], listeners, plane_pts, plane_nrm, ref_size, ref_dist, c)
    if N > free:
        order = _loudest(_levels(g, gains, False), max(free, 0))
    else:
        order = np.arange(N)
    U = order.shape[0]
    cells = nearest_cells(keys, rows[order, 7], rows[order, 8])
    ids = np.empty(U, np.int64)
    for u in range(U):
        ids[u] = first[cells[u]] + min(int(u01[u] * n_clips[cells[u]]), n_clips[cells[u]] - 1)
    lens = clip_len[ids]
    go, to = g[order], t[order]
    extents = unit_extents(lens, to, fs)
    need = col + (extents.max() if U else 0)
    if need > buf.shape[1]:
        return ends, 0, need - col
    mix_units(buf, col, pool, clip_off[ids], lens, gains[order] / 32767.0, go, to, fs)
    return np.concatenate((live, start + extents)), U, 0


@numba.njit(cache=True)
def friction_grain(rows, gains, listeners, plane_pts, plane_nrm, ref_size, ref_dist, c, max_voices, keys, spectra, df,
                   spectrum, scale, key, phasors):
    """Amplitude spectrum (C, F) of one frame's friction (rows and gains: kind_units):
    paths, the ``max_voices`` loudest resonators kept, bank cells, weights gain²,
    then kernels.friction_magnitude; made only for frames a grain reads. The
    grain's random-phase spectrum (kernels.noise_spectrum with ``scale``, ``key``,
    ``phasors``) is written into ``spectrum`` (C, F) complex, ready for the iFFT."""
    N = rows.shape[0]
    g, t = dipole_paths(rows[:, 0:3], rows[:, 3:6], rows[:, 6], listeners, plane_pts, plane_nrm, ref_size, ref_dist, c)
    w = gains * gains
    if N > max_voices:
        keep = np.sort(_loudest(_levels(g, w, True), max_voices))
        g, t, w, rows = g[keep], t[keep], w[keep], rows[keep]
    cells = nearest_cells(keys, rows[:, 7].copy(), rows[:, 8].copy())
    mag = friction_magnitude(spectra, cells, w, g, t, df)
    noise_spectrum(spectrum, mag, scale, key, phasors)
    return mag


@numba.njit(cache=True)
def count_after(ends, sample):
    """How many of ``ends`` are after ``sample`` (the units still sounding then)."""
    n = 0
    for e in ends:
        n += e > sample
    return n


@numba.njit(cache=True, fastmath=True)
def add_grain(buf, col, raw, window, skip):
    """buf[ch, col + m − skip] += raw[ch, m]·window[m] for m >= skip (raw: an unwindowed
    iFFT frame (C, M), buf the C rows of the friction grains)."""
    C, M = raw.shape
    for ch in range(C):
        dst = buf[ch][col: col + M - skip]
        src = raw[ch][skip:]
        win = window[skip:]
        for m in range(dst.shape[0]):
            dst[m] += src[m] * win[m]


@numba.njit(cache=True, fastmath=True)
def _sum_rows(y, buf, c0, C, gain):
    """y[i, ch] = (buf[ch, c0 + i] + buf[C + ch, c0 + i])·gain; those columns cleared."""
    n = y.shape[0]
    for ch in range(C):
        u = buf[ch][c0: c0 + n]
        f = buf[C + ch][c0: c0 + n]
        for i in range(n):
            y[i, ch] = (u[i] + f[i]) * gain
            u[i] = 0.0
            f[i] = 0.0


@numba.njit(cache=True)
def take_block(buf, c0, n, C, gain, env, threshold, release, limiter):
    """The block buf[:C] + buf[C:2C] at columns c0 … c0+n−1 as (n, C) float32, × gain,
    through the peak limiter (kernels.limit: envelope jumps to a peak, decays by
    ``release`` a sample, gain min(1, threshold/envelope)) when ``limiter``;
    the columns are cleared. Returns (block, samples whose gain was < 1)."""
    y = np.empty((n, C), np.float32)
    _sum_rows(y, buf, c0, C, np.float32(gain))
    limited = limit(y, env, threshold, release) if limiter else 0
    return y, limited


@numba.njit(cache=True)
def _row_hash(rows, i):
    """splitmix64 over the bits of row i."""
    h = np.uint64(0x9E3779B97F4A7C15)
    bits = rows[i].view(np.uint64)
    for k in range(bits.shape[0]):
        z = h ^ bits[k]
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        h = z ^ (z >> np.uint64(31))
    return h


@numba.njit(cache=True)
def same_rows(rows):
    """(first, group): the index of each distinct row's first appearance, in order,
    and each row's group (0 … len(first) − 1, its distinct row's rank). Rows are equal
    when their bits are; equal hashes are checked row by row."""
    N = rows.shape[0]
    h = np.empty(N, np.uint64)
    for i in range(N):
        h[i] = _row_hash(rows, i)
    order = np.argsort(h, kind="mergesort")         # equal hashes together, in row order
    leader = np.arange(N)                           # the first equal row of each row
    a = 0
    while a < N:
        b = a + 1
        while b < N and h[order[b]] == h[order[a]]:
            b += 1
        for p in range(a + 1, b):                   # a run of equal hashes: compare rows
            i = order[p]
            for q in range(a, p):
                j = order[q]
                if leader[j] == j and np.all(rows[i] == rows[j]):
                    leader[i] = j
                    break
        a = b
    group = np.empty(N, np.int64)
    first = np.empty(N, np.int64)
    n = 0
    for i in range(N):                              # ranks in order of first appearance
        if leader[i] == i:
            group[i] = n
            first[n] = i
            n += 1
        else:
            group[i] = group[leader[i]]
    return first[:n], group


@numba.njit(cache=True)
def frame_units(rows, amps, gain, cap, power):
    """(rows, gains, merged) of a frame's units from its resonator rows (N, 9) and their
    events' amplitudes (N,): equal rows merged in order of first appearance; a unit's
    gain is min(gain·Σ amplitude, cap), or with ``power`` √Σ min(gain·amplitude, cap)²
    (friction sums power); ``merged`` rows were folded into an earlier equal one."""
    N = rows.shape[0]
    if N < 2:
        first = np.arange(N)
        group = np.arange(N)
    else:
        first, group = same_rows(rows)
    U = first.shape[0]
    acc = np.zeros(U)
    for i in range(N):
        if power:
            g = min(gain * amps[i], cap)
            acc[group[i]] += g * g
        else:
            acc[group[i]] += amps[i]
    gains = np.empty(U)
    for u in range(U):
        gains[u] = np.sqrt(acc[u]) if power else min(gain * acc[u], cap)
    return (rows if U == N else rows[first]), gains, N - U


@numba.njit(cache=True)
def kind_units(kinds, amps, offs, rows, kind, gain, cap, power):
    """frame_units over the resonators of the frame's events of ``kind`` (E events,
    event i's rows offs[i] … offs[i+1] − 1 of ``rows`` (R, 9)), in event order.
    One event's resonators are distinct parts (RegionGraph.collect): they are
    not merged, and each plays at min(gain·amplitude, cap)."""
    n_events, R = 0, 0
    for i in range(kinds.shape[0]):
        if kinds[i] == kind:
            n_events += 1
            R += offs[i + 1] - offs[i]
    sel = np.empty((R, rows.shape[1]))
    a = np.empty(R)
    r = 0
    for i in range(kinds.shape[0]):
        if kinds[i] == kind:
            for j in range(offs[i], offs[i + 1]):
                sel[r] = rows[j]
                a[r] = amps[i]
                r += 1
    if n_events == 1:
        g = np.empty(R)
        for j in range(R):
            g[j] = min(gain * a[j], cap)
        return sel, g, 0
    return frame_units(sel, a, gain, cap, power)


@numba.njit(cache=True)
def frame_step(kinds, amps, offs, rows, crumple_gain, friction_gain, cap, listeners, plane_pts, plane_nrm, ref_size,
               ref_dist, c, fs, max_voices, ends, start, keys, first, n_clips, clip_off, clip_len, u01, pool, buf, col):
    """One frame of events (arrays, as kind_units reads them) in one call: the
    crumpling units (kind_units, gains crumple_gain·amplitude) admitted and mixed
    by crumple_frame from ``start`` at column ``col`` of ``buf``, drawing their
    variants from u01[:units] (u01 holds at least R draws); the friction units
    (kind_units with power, gains friction_gain·speed). Returns (ends, units,
    admitted, needed, crumple merged, friction rows, friction gains, friction
    merged, tears); when ``needed`` > 0 nothing was mixed (crumple_frame)."""
    crows, cgains, cmerged = kind_units(kinds, amps, offs, rows, CRUMPLE, crumple_gain, cap, False)
    units = crows.shape[0]
    admitted, need = 0, 0
    if units:
        ends, admitted, need = crumple_frame(crows, cgains, listeners, plane_pts, plane_nrm, ref_size, ref_dist, c, fs,
                                             max_voices, ends, start, keys, first, n_clips, clip_off, clip_len,
                                             u01[:units], pool, buf, col)
    frows, fgains, fmerged = kind_units(kinds, amps, offs, rows, FRICTION, friction_gain, cap, True)
    tears = 0
    for i in range(kinds.shape[0]):
        tears += kinds[i] == TEAR
    return ends, units, admitted, need, cmerged, frows, fgains, fmerged, tears
