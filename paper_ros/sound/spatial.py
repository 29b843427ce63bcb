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
friction spectra scaled by |Σ g·e^{−iωτ}|² (Eq. 4.12); the engine's numba
versions are in kernels.py.
"""
from __future__ import annotations

import numpy as np

from paper_ros.sound.kernels import dipole_paths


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
    direct dipole and its images at each listener position (one resonator;
    the engine calls kernels.dipole_paths on all of a frame's at once)."""

    pts = np.array([p for p, _ in planes], float).reshape(-1, 3)
    nrm = np.array([n for _, n in planes], float).reshape(-1, 3)
    g, t = dipole_paths(np.asarray(center, float)[None], np.asarray(normal, float)[None], np.array([float(size)]),
                        np.asarray(listeners, float).reshape(-1, 3), pts, nrm, reference_size, reference_distance, c)
    return g[0], t[0]


def spectrum_factor(g: np.ndarray, t: np.ndarray, freqs: np.ndarray) -> np.ndarray:
    """|Σ_j g_j e^{−iωτ_j}|² per channel (channels, bins), Eq. 4.12 as written
    (the engine's kernels.friction_magnitude expands it into cosines)."""
    ph = np.exp(-2j * np.pi * freqs[None, None, :] * t[:, :, None])
    return np.abs(np.sum(g[:, :, None] * ph, axis=1)) ** 2
