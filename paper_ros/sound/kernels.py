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


@numba.njit(cache=True)
def mix_unit(buf, col0, clip, scale, g, d):
    """buf[:, col0 + m] += Σ_j g[ch, j]·scale·clip(m − d[ch, j]) for an int16 clip;
    d >= 0 in samples. Writes len(clip) + floor(max d) + 4 columns from col0."""
    C, J = g.shape
    L = clip.shape[0]
    kmax = 0
    for ch in range(C):
        for j in range(J):
            kmax = max(kmax, int(np.floor(d[ch, j])))
    n_out = L + kmax + 4
    pad = kmax + 4
    x = np.zeros(L + 2 * pad + 4)              # the clip as floats, zero-padded both sides
    for n in range(L):
        x[pad + n] = clip[n] * scale
    acc = np.empty(n_out)
    for ch in range(C):
        acc[:] = 0.0
        for j in range(J):
            k = int(np.floor(d[ch, j]))
            f = d[ch, j] - k
            w = (-f * (f - 1.0) * (f - 2.0) / 6.0, (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0,
                 -(f + 1.0) * f * (f - 2.0) / 2.0, (f + 1.0) * f * (f - 1.0) / 6.0)
            for tap in range(4):
                wt = w[tap] * g[ch, j]
                if wt == 0.0:                  # an integer delay is one tap
                    continue
                s0 = pad - (k - 1 + tap)       # acc[m] takes clip[m - (k - 1 + tap)]
                for m in range(n_out):
                    acc[m] += wt * x[s0 + m]
        for m in range(n_out):
            buf[ch, col0 + m] += acc[m]
    return buf


@numba.njit(cache=True)
def friction_power(spectra, keys, w, g, t, df):
    """(C, F) power: Σ_i w_i·spectra[keys_i]·|Σ_j g_ij e^{−iωτ_ij}|², ω = 2π·k·df."""
    N, C, J = g.shape
    F = spectra.shape[1]
    out = np.zeros((C, F))
    npair = J * (J - 1) // 2
    base = np.zeros(N)
    amp = np.zeros((N, npair))
    cr = np.zeros((N, npair))
    sr = np.zeros((N, npair))
    c = np.zeros((N, npair))
    s = np.zeros((N, npair))
    for ch in range(C):
        for i in range(N):
            b = 0.0
            for j in range(J):
                b += g[i, ch, j] * g[i, ch, j]
            base[i] = w[i] * b
            p = 0
            for j in range(J):
                for l in range(j + 1, J):
                    x = 2.0 * np.pi * df * (t[i, ch, j] - t[i, ch, l])
                    amp[i, p] = 2.0 * w[i] * g[i, ch, j] * g[i, ch, l]
                    cr[i, p], sr[i, p] = np.cos(x), np.sin(x)
                    c[i, p], s[i, p] = 1.0, 0.0
                    p += 1
        for k in range(F):
            acc = 0.0
            for i in range(N):
                v = base[i]
                for p in range(npair):
                    v += amp[i, p] * c[i, p]
                    cn = c[i, p] * cr[i, p] - s[i, p] * sr[i, p]     # rotate by x: cos, sin of (k+1)x
                    s[i, p] = s[i, p] * cr[i, p] + c[i, p] * sr[i, p]
                    c[i, p] = cn
                acc += v * spectra[keys[i], k]
            out[ch, k] = acc
    return out
