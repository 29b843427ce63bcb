"""Dipole spatialization with image sources (Sec. 4.3.4, Eq. 4.6–4.12).

A resonator of size a at y with normal n, heard at x, radiates
p ≈ a³ (cos θ / R) A(t − R/c) (Eq. 4.6, the common factor 2ρ/(3πc)
dropped). A rigid plane adds the image dipole: position mirrored, normal
mirrored (ñ = n − 2(n·m)m for the plane normal m), so a dipole normal to the
table cancels its image as it comes down onto it, and one parallel to the
table doubles. Gains here are relative to a resonator of ``reference_size``
at ``reference_distance`` facing the listener (gain 1).

``paths`` gives, per listener position, every (gain, delay) of the direct
source and its images; clips are mixed as Σ g·A(t − τ) (Eq. 4.11) and
friction spectra scaled by |Σ g·e^{−iωτ}|² (Eq. 4.12).
"""
from __future__ import annotations

import numpy as np


def planes_of(table_reflection: bool, table_height: float, walls: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """Mirror planes (point, unit normal): the table, then each wall."""
    out = []
    if table_reflection:
        out.append((np.array([0.0, 0.0, table_height]), np.array([0.0, 0.0, 1.0])))
    w = np.asarray(walls, float).reshape(-1, 6)
    for row in w:
        n = row[3:] / max(np.linalg.norm(row[3:]), 1e-300)
        out.append((row[:3].copy(), n))
    return out


def ears(listener, right, channels: int, ear_distance: float) -> np.ndarray:
    """(channels, 3) listening positions: the head, or its left and right ears."""
    c = np.asarray(listener, float)
    if channels == 1:
        return c[None]
    r = np.asarray(right, float)
    r = r / max(np.linalg.norm(r), 1e-300)
    return np.stack([c - 0.5 * ear_distance * r, c + 0.5 * ear_distance * r])


def paths(center: np.ndarray, normal: np.ndarray, size: float, listeners: np.ndarray, planes: list,
          reference_size: float, reference_distance: float, c: float) -> tuple[np.ndarray, np.ndarray]:
    """Gains (channels, 1 + planes) and delays in seconds (same shape) of the
    direct dipole and its images at each listener position."""
    src = [(np.asarray(center, float), np.asarray(normal, float))]
    for p0, m in planes:
        y, n = src[0]
        src.append((y - 2.0 * np.dot(y - p0, m) * m, n - 2.0 * np.dot(n, m) * m))
    scale = (size / reference_size) ** 3 * reference_distance
    g = np.zeros((len(listeners), len(src)))
    t = np.zeros_like(g)
    for j, (y, n) in enumerate(src):
        Rv = listeners - y
        R = np.maximum(np.linalg.norm(Rv, axis=1), 1e-3)
        g[:, j] = scale * (Rv @ n) / R / R      # a³ cos θ / R, cos θ = R̂·n
        t[:, j] = R / c
    return g, t


def spectrum_factor(g: np.ndarray, t: np.ndarray, freqs: np.ndarray) -> np.ndarray:
    """|Σ_j g_j e^{−iωτ_j}|² per channel (channels, bins), Eq. 4.12."""
    ph = np.exp(-2j * np.pi * freqs[None, None, :] * t[:, :, None])
    return np.abs(np.sum(g[:, :, None] * ph, axis=1)) ** 2


def fractional_delay(x: np.ndarray, d: float) -> np.ndarray:
    """x delayed by d >= 0 samples (4-point Lagrange interpolation); length len(x) + ceil(d) + 2."""
    k = int(np.floor(d))
    f = d - k
    # Lagrange weights for taps at offsets -1, 0, 1, 2 around the fractional point.
    w = np.array([-f * (f - 1) * (f - 2) / 6, (f + 1) * (f - 1) * (f - 2) / 2,
                  -(f + 1) * f * (f - 2) / 2, (f + 1) * f * (f - 1) / 6])
    y = np.zeros(len(x) + k + 3)
    for i, wi in enumerate(w):
        y[k + i: k + i + len(x)] += wi * x
    # taps were laid from -1: shift left by one so a zero delay is the identity
    return y[1:]
