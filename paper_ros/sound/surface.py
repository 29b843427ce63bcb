"""What the sound side reads of the sheet each frame: S_P, its regions, and
what holds or touches it (Sec. 4.3.2 reuses the geometric structure).

A SoundSurface is plain arrays, so it can be made from a frame of the live
sheet (paper_ros.run.frame.sound_surface) or from a recorded PaperMesh
(paper_ros.ros.conversions), and built by hand in tests.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FLAT, CURVED = 0, 1


@dataclass
class SoundSurface:
    X: np.ndarray                    # (n, 3) world positions (m)
    P: np.ndarray                    # (n, 2) pattern positions (m)
    F: np.ndarray                    # (T, 3) triangles, counter-clockwise in the pattern
    region_ids: np.ndarray           # (T,) S_G region of each triangle
    region_kinds: np.ndarray         # (T,) FLAT or CURVED
    rulings: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))  # (k, 2) vertex pairs
    V: np.ndarray | None = None      # (n, 3) velocities (m/s); None: unknown
    anchored: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))       # held by a handle
    table_contacts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    self_contacts: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    table_height: float = 0.0

    def __post_init__(self) -> None:
        self.X = np.asarray(self.X, float).reshape(-1, 3)
        self.P = np.asarray(self.P, float).reshape(-1, 2)
        self.F = np.asarray(self.F, np.int64).reshape(-1, 3)
        self.region_ids = np.asarray(self.region_ids, np.int64).reshape(-1)
        self.region_kinds = np.asarray(self.region_kinds, np.int64).reshape(-1)
        self.rulings = np.asarray(self.rulings, np.int64).reshape(-1, 2)
        for name in ("anchored", "table_contacts", "self_contacts"):
            setattr(self, name, np.asarray(getattr(self, name), np.int64).reshape(-1))
        n, T = len(self.X), len(self.F)
        if len(self.P) != n:
            raise ValueError(f"sound surface: {len(self.P)} pattern vertices for {n} vertices")
        if len(self.region_ids) != T or len(self.region_kinds) != T:
            raise ValueError("sound surface: region ids and kinds need one entry per triangle")
        for name in ("F", "rulings", "anchored", "table_contacts", "self_contacts"):
            a = getattr(self, name)
            if a.size and (a.min() < 0 or a.max() >= n):
                raise ValueError(f"sound surface: {name} index out of range 0..{n - 1}")
        if self.V is not None:
            self.V = np.asarray(self.V, float).reshape(-1, 3)
            if len(self.V) != n:
                raise ValueError("sound surface: one velocity per vertex")

    def key(self) -> int:
        """Changes when the mesh (pattern and triangles) changes: S_P was rebuilt."""
        return hash((self.P.tobytes(), self.F.tobytes()))

