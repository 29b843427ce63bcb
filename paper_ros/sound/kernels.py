"""numba kernels of the audio engine's hot paths (Sec. 4.3.3–4.3.4).

* ``dipole_paths``: gains a³·cosθ/R and delays R/c of every resonator's
  direct dipole and its mirror images, at every listening position;
* ``mix_units``: a frame's crumpling clips added into the output buffer as
  Σ_j g_j·A(t − τ_j) (Eq. 4.11), fractional delays by 4-point Lagrange;
* ``friction_magnitude``: √ of Σ_i w_i·S_i(ω)·|Σ_j g_ij e^{−iωτ_ij}|²
  (Eq. 4.12), expanded as Σ_j g_j² + 2Σ_{j<l} g_j g_l cos(ω(τ_j − τ_l)), the
  cosines of the bins from two small rotation tables (no cos per bin);
* ``nearest_cells``: the bank cell of each resonator (``cell_index`` says where to look);
* ``noise_spectrum``: a colored-noise frame's random-phase spectrum, phases
  from a counter-based hash (any frame on its own, no generator state).
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def dipole_paths(centers, normals, sizes, listeners, plane_pts, plane_nrms, ref_size, ref_dist, c):
    """centers, normals (N, 3); sizes (N,); listeners (C, 3); planes (P, 3) points and unit normals.
    Returns gains and delays (s), both (N, C, P + 1); path 0 is the direct one."""
    N, C, P = centers.shape[0], listeners.shape[0], plane_pts.shape[0]
    g = np.zeros((N, C, P + 1))
    t = np.zeros((N, C, P + 1))
    y = np.empty(3)
    n = np.empty(3)
    for i in range(N):
        scale = (sizes[i] / ref_size) ** 3 * ref_dist
        for j in range(P + 1):
            if j == 0:
                for k in range(3):
                    y[k] = centers[i, k]
                    n[k] = normals[i, k]
            else:
                m = plane_nrms[j - 1]
                dy = 0.0
                dn = 0.0
                for k in range(3):
                    dy += (centers[i, k] - plane_pts[j - 1, k]) * m[k]
                    dn += normals[i, k] * m[k]
                for k in range(3):
                    y[k] = centers[i, k] - 2.0 * dy * m[k]
                    n[k] = normals[i, k] - 2.0 * dn * m[k]
            for ch in range(C):
                r0 = listeners[ch, 0] - y[0]
                r1 = listeners[ch, 1] - y[1]
                r2 = listeners[ch, 2] - y[2]
                R = max(np.sqrt(r0 * r0 + r1 * r1 + r2 * r2), 1e-3)
                g[i, ch, j] = scale * (r0 * n[0] + r1 * n[1] + r2 * n[2]) / (R * R)
                t[i, ch, j] = R / c
    return g, t


@numba.njit(cache=True)
def _fir4_at(x, i, w0, w1, w2, w3):
    """w0·x[i] + w1·x[i−1] + w2·x[i−2] + w3·x[i−3], x zero outside its range."""
    L = x.shape[0]
    acc = 0.0
    if 0 <= i < L:
        acc += w0 * x[i]
    if 0 <= i - 1 < L:
        acc += w1 * x[i - 1]
    if 0 <= i - 2 < L:
        acc += w2 * x[i - 2]
    if 0 <= i - 3 < L:
        acc += w3 * x[i - 3]
    return acc


@numba.njit(cache=True, fastmath=True)
def _fir4_into(row, off, x, w0, w1, w2, w3):
    """row[o] += Σ_q w_q·x[o − off − q] (q = 0…3) for o >= 0 (off >= −3): the four
    Lagrange taps of one path in one pass. The bulk, where every tap is inside x,
    runs over unit-stride views from 0 so that numba vectorises it."""
    L = x.shape[0]
    if L > 3:
        r = row[off + 3: off + L]
        b0, b1, b2, b3 = x[3:L], x[2:L - 1], x[1:L - 2], x[0:L - 3]
        for i in range(r.shape[0]):
            r[i] += w0 * b0[i] + w1 * b1[i] + w2 * b2[i] + w3 * b3[i]
        edges = (max(0, off), off + 3, off + L, off + L + 3)
    else:
        edges = (max(0, off), off + L + 3, off + L + 3, off + L + 3)
    for o in range(edges[0], edges[1]):
        row[o] += _fir4_at(x, o - off, w0, w1, w2, w3)
    for o in range(edges[2], edges[3]):
        row[o] += _fir4_at(x, o - off, w0, w1, w2, w3)


@numba.njit(cache=True, fastmath=True)
def _axpy_into(row, off, x, a):
    """row[off + m] += a·x[m] (off >= 0): a path on a whole-sample delay."""
    dst = row[off: off + x.shape[0]]
    for i in range(dst.shape[0]):
        dst[i] += a * x[i]


@numba.njit(cache=True)
def _earliest_direct(t, u):
    """Delay (s) of unit u's nearest direct path, over the listening positions: the
    unit's sample 0 (every path's delay is counted from it)."""
    t0 = t[u, 0, 0]
    for ch in range(t.shape[1]):
        t0 = min(t0, t[u, ch, 0])
    return t0


@numba.njit(cache=True)
def unit_extents(lens, t, fs):
    """Columns each unit writes (U,): its clip (lens), its largest path delay after
    its nearest direct path (t (U, C, J) s, ``fs`` Hz), and 3 taps."""
    U, C, J = t.shape
    out = np.empty(U, np.int64)
    for u in range(U):
        t0 = _earliest_direct(t, u)
        dmax = 0.0
        for ch in range(C):
            for j in range(J):
                dmax = max(dmax, (t[u, ch, j] - t0) * fs)
        out[u] = lens[u] + int(dmax) + 4
    return out


@numba.njit(cache=True, fastmath=True)
def mix_units(buf, col0, pool, offs, lens, scales, g, t, fs):
    """Mix a frame's crumpling units into ``buf`` (C, n), float32: unit u is the int16
    clip pool[offs[u]: offs[u] + lens[u]] × scales[u], heard along each path j as
    Σ_j g[u, ch, j]·clip(m − d_j) from column col0 (Eq. 4.11), d_j the path's
    delay after the unit's nearest direct path in samples; a fractional delay
    by 4-point Lagrange taps at k−1 … k+2, k = ⌊d⌋, a whole one by one tap."""
    U = offs.shape[0]
    C, J = g.shape[1], g.shape[2]
    for u in range(U):
        x = pool[offs[u]: offs[u] + lens[u]]
        t0 = _earliest_direct(t, u)
        for ch in range(C):
            row = buf[ch][col0:]
            for j in range(J):
                d = max((t[u, ch, j] - t0) * fs, 0.0)    # >= 0: t0 is the earliest direct path
                k = int(np.floor(d))
                f = d - k
                a = g[u, ch, j] * scales[u]
                if f == 0.0:
                    _axpy_into(row, k, x, np.float32(a))
                else:
                    _fir4_into(row, k - 1, x,
                               np.float32(a * -f * (f - 1.0) * (f - 2.0) / 6.0),
                               np.float32(a * (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0),
                               np.float32(a * -(f + 1.0) * f * (f - 2.0) / 2.0),
                               np.float32(a * (f + 1.0) * f * (f - 1.0) / 6.0))
    return buf


COMB_BLOCK = 64   # bins per block of the comb factor's two-level rotation (a power of two)


@numba.njit(cache=True, fastmath=True)
def _add_comb(out, S, base_amp, amp, x):
    """out[k] += S[k]·(base_amp + amp·cos(k·x)) for every bin k, without a cos per bin:
    cos((b + r)x) = cos(bx)cos(rx) − sin(bx)sin(rx) with r < COMB_BLOCK from a table
    built by doubling (rows r < n rotated by n·x give rows n … 2n−1, each step a
    vectorised loop) and b = 0, COMB_BLOCK, … from a rotation chain; the pass over
    the bins has no loop-carried dependency, so numba vectorises it. The pass runs
    in out's precision (float32 in the engine: twice the lanes)."""
    F = out.shape[0]
    c = np.empty(COMB_BLOCK)
    s = np.empty(COMB_BLOCK)
    c[0], s[0] = 1.0, 0.0
    cn, sn = np.cos(x), np.sin(x)
    n = 1
    while n < COMB_BLOCK:                 # (cn, sn) is the rotation by n·x
        for r in range(n):
            c[n + r] = c[r] * cn - s[r] * sn
            s[n + r] = s[r] * cn + c[r] * sn
        cn, sn = cn * cn - sn * sn, 2.0 * sn * cn
        n *= 2
    cr = np.empty(COMB_BLOCK, out.dtype)
    sr = np.empty(COMB_BLOCK, out.dtype)
    for r in range(COMB_BLOCK):
        cr[r] = amp * c[r]
        sr[r] = amp * s[r]
    k = np.empty(3, out.dtype)            # the block's scalars, in out's precision
    k[0] = base_amp
    a0 = k[0]
    cb, sb = 1.0, 0.0                     # (cn, sn) is now the rotation by COMB_BLOCK·x
    full = F // COMB_BLOCK
    for blk in range(full + 1):           # indexed, a fixed count in the bulk: it vectorises best so
        base = blk * COMB_BLOCK
        k[1], k[2] = cb, sb
        kc, ks = k[1], k[2]
        if blk < full:
            for r in range(COMB_BLOCK):
                out[base + r] += S[base + r] * (a0 + kc * cr[r] - ks * sr[r])
        else:
            for r in range(F - base):
                out[base + r] += S[base + r] * (a0 + kc * cr[r] - ks * sr[r])
        cb, sb = cb * cn - sb * sn, sb * cn + cb * sn


@numba.njit(cache=True, fastmath=True)
def friction_magnitude(spectra, keys, w, g, t, df):
    """(C, F) amplitude √P of the friction power
    P = Σ_i w_i·spectra[keys_i]·|Σ_j g_ij e^{−iωτ_ij}|², ω = 2π·k·df (Eq. 4.12),
    |·|² expanded as Σ_j g_j² + 2Σ_{j<l} g_j g_l cos(ω(τ_j − τ_l)): one fused
    pass over the bins per resonator and pair of paths (_add_comb), in the
    spectra's precision; the amplitude is float64."""
    N, C, J = g.shape
    F = spectra.shape[1]
    acc = np.zeros((C, F), spectra.dtype)
    out = np.empty((C, F))
    for ch in range(C):
        o = acc[ch]
        for i in range(N):
            b = 0.0
            for j in range(J):
                b += g[i, ch, j] * g[i, ch, j]
            S = spectra[keys[i]]
            if J == 1:
                _add_comb(o, S, w[i] * b, 0.0, 0.0)
            for j in range(J):
                for l in range(j + 1, J):
                    _add_comb(o, S, w[i] * b if (j == 0 and l == 1) else 0.0,
                              2.0 * w[i] * g[i, ch, j] * g[i, ch, l], 2.0 * np.pi * df * (t[i, ch, j] - t[i, ch, l]))
        for f in range(F):
            out[ch, f] = np.sqrt(max(o[f], 0.0))
    return out


@numba.njit(cache=True)
def friction_power(spectra, keys, w, g, t, df):
    """(C, F) power of ``friction_magnitude`` (the square of it)."""
    m = friction_magnitude(spectra, keys, w, g, t, df)
    return m * m


def cell_index(keys: np.ndarray) -> tuple:
    """What ``nearest_cells`` searches, for a table whose rows 1… are ``keys`` (K, 2)
    in cm: (keys, axis_r, axis_c, rows) where, when the keys are every pair of their
    distinct l_r and l_c values (the bank's grid), rows[i, j] is the table row of
    (axis_r[i], axis_c[j]) and the nearest cell is found axis by axis; otherwise
    the axes are empty and every key is tried."""
    keys = np.ascontiguousarray(keys, float).reshape(-1, 2)
    ar, ac = np.unique(keys[:, 0]), np.unique(keys[:, 1])
    rows = np.zeros((len(ar), len(ac)), np.int64)
    if len(keys) == len(ar) * len(ac) and len(keys):
        rows[np.searchsorted(ar, keys[:, 0]), np.searchsorted(ac, keys[:, 1])] = 1 + np.arange(len(keys))
    if not len(keys) or rows.min() == 0:
        ar, ac, rows = np.zeros(0), np.zeros(0), np.zeros((0, 0), np.int64)
    return keys, ar, ac, rows


@numba.njit(cache=True)
def _nearest(axis, v):
    """Index of the value of the sorted ``axis`` nearest to v (the lower one on a tie)."""
    best, arg = np.inf, 0
    for i in range(axis.shape[0]):
        d = abs(axis[i] - v)
        if d < best:
            best, arg = d, i
    return arg


@numba.njit(cache=True)
def nearest_cells(index, l_r, l_c):
    """Row of each resonator (metres) in a table whose row 0 is the constrained
    cell and rows 1… the keys of ``index`` (cell_index): 0 when l_c <= 0, else
    the nearest key (axis by axis on a full grid, where it is the same cell)."""
    keys, ar, ac, rows = index
    out = np.zeros(l_r.shape[0], np.int64)
    for i in range(l_r.shape[0]):
        if l_c[i] <= 0.0 or keys.shape[0] == 0:
            continue
        a, b = 100.0 * l_r[i], 100.0 * l_c[i]
        if ar.shape[0]:
            out[i] = rows[_nearest(ar, a), _nearest(ac, b)]
            continue
        best, arg = np.inf, 0
        for k in range(keys.shape[0]):
            d = (keys[k, 0] - a) ** 2 + (keys[k, 1] - b) ** 2
            if d < best:
                best, arg = d, k
        out[i] = 1 + arg
    return out


@numba.njit(cache=True, fastmath=True)
def noise_spectrum(out, magnitude, scale, key, phasors):
    """out (C, F) = scale·magnitude·e^{iφ_k}, φ_k uniform on the circle of ``phasors``
    (a power-of-two table) from hash(key, k), the same for every channel (one
    source, several ears); no DC, and a real Nyquist bin of random sign.
    Two passes: the hashes alone (integer ops only, so numba vectorises them),
    then the table look-ups."""
    C, F = magnitude.shape
    shift = np.uint64(64 - int(np.log2(phasors.shape[0])))
    base = np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)
    h = np.empty(F, np.uint64)
    for k in range(F):                    # splitmix64's finaliser of base + k·(odd constant)
        z = base + np.uint64(k) * np.uint64(0xD1B54A32D192ED03)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        h[k] = z ^ (z >> np.uint64(31))
    for ch in range(C):
        o, m = out[ch], magnitude[ch]
        for k in range(1, F - 1):
            o[k] = scale * m[k] * phasors[h[k] >> shift]
        o[0] = 0j
        o[F - 1] = scale * m[F - 1] * (1.0 if (h[F - 1] & np.uint64(1)) else -1.0)


@numba.njit(cache=True)
def limit(x, env, threshold, release):
    """Peak limiter in place on x (n, C): the envelope jumps to each new peak
    and decays by ``release`` per sample; gain = min(1, threshold/envelope).
    ``env`` (1,) carries the state from block to block, so the result does not
    depend on how the stream is cut. Returns the samples whose gain was < 1."""
    n, C = x.shape
    limited = 0
    e = env[0]
    for i in range(n):
        peak = 0.0
        for c in range(C):
            peak = max(peak, abs(x[i, c]))
        e = max(peak, e * release)
        if e > threshold:
            g = threshold / e
            limited += 1
            for c in range(C):
                x[i, c] *= g
    env[0] = e
    return limited
