"""numba kernels of the audio engine's hot paths (Sec. 4.3.3–4.3.4).

* ``dipole_paths``: gains a³·cosθ/R and delays R/c of every resonator's
  direct dipole and its mirror images, at every listening position;
* ``mix_unit``: one crumpling clip added into the output buffer as
  Σ_j g_j·A(t − τ_j) (Eq. 4.11), fractional delays by 4-point Lagrange;
* ``friction_power``: Σ_i w_i·S_i(ω)·|Σ_j g_ij e^{−iωτ_ij}|² (Eq. 4.12),
  expanded as Σ_j g_j² + 2Σ_{j<l} g_j g_l cos(ω(τ_j − τ_l)), the cosines of
  successive bins by rotating (cos kx, sin kx) by x (no cos per bin).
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


@numba.njit(cache=True, fastmath=True)
def _axpy_into(row, start, clip, a):
    """row[start + n] += a·clip[n], skipping indices before 0 (one tap of a fractional delay)."""
    n0 = max(0, -start)
    dst = row[start + n0: start + clip.shape[0]]
    src = clip[n0:]
    for i in range(dst.shape[0]):        # plain indices: numba vectorises this loop
        dst[i] += a * src[i]


@numba.njit(cache=True)
def mix_unit(buf, col0, clip, scale, g, d):
    """buf[:, col0 + m] += Σ_j g[ch, j]·scale·clip(m − d[ch, j]) for an int16 clip;
    d >= 0 in samples (4-point Lagrange taps at offsets k−1 … k+2, k = ⌊d⌋; one
    tap when d is whole). Writes at most len(clip) + ⌊max d⌋ + 3 columns from col0."""
    C, J = g.shape
    for ch in range(C):
        row = buf[ch]
        for j in range(J):
            k = int(np.floor(d[ch, j]))
            f = d[ch, j] - k
            w = (-f * (f - 1.0) * (f - 2.0) / 6.0, (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0,
                 -(f + 1.0) * f * (f - 2.0) / 2.0, (f + 1.0) * f * (f - 1.0) / 6.0)
            a = g[ch, j] * scale
            for tap in range(4):
                if w[tap] != 0.0:
                    _axpy_into(row[col0:], k - 1 + tap, clip, w[tap] * a)
    return buf


LANES = 8


@numba.njit(cache=True, fastmath=True)
def _add_cosines(h, amp, x):
    """h[k] += amp·cos(k·x) for every k: LANES interleaved rotations by LANES·x
    (independent chains, so the loop vectorises; no cos per bin)."""
    c = np.empty(LANES)
    s = np.empty(LANES)
    for r in range(LANES):
        c[r] = np.cos(r * x)
        s[r] = np.sin(r * x)
    cl, sl = np.cos(LANES * x), np.sin(LANES * x)
    for b in range(0, h.shape[0], LANES):
        blk = h[b:b + LANES]
        for r in range(LANES):
            blk[r] += amp * c[r]
            cn = c[r] * cl - s[r] * sl
            s[r] = s[r] * cl + c[r] * sl
            c[r] = cn


@numba.njit(cache=True, fastmath=True)
def _add_product(dst, a, b):
    for k in range(dst.shape[0]):
        dst[k] += a[k] * b[k]


@numba.njit(cache=True)
def friction_power(spectra, keys, w, g, t, df):
    """(C, F) power: Σ_i w_i·spectra[keys_i]·|Σ_j g_ij e^{−iωτ_ij}|², ω = 2π·k·df."""
    N, C, J = g.shape
    F = spectra.shape[1]
    out = np.zeros((C, F))
    h = np.empty(((F + LANES - 1) // LANES) * LANES)
    for ch in range(C):
        for i in range(N):
            b = 0.0
            for j in range(J):
                b += g[i, ch, j] * g[i, ch, j]
            h[:] = w[i] * b
            for j in range(J):
                for l in range(j + 1, J):
                    _add_cosines(h, 2.0 * w[i] * g[i, ch, j] * g[i, ch, l],
                                 2.0 * np.pi * df * (t[i, ch, j] - t[i, ch, l]))
            _add_product(out[ch], spectra[keys[i]], h[:F])
    return out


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
