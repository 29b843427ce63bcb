"""The two sound databases of Sec. 4.3.3, in memory.

* crumpling: per (l_r, l_c) cell several short clips (time domain); the
  (0, 0) cell holds the "clac" clips of constrained resonators;
* friction: per cell one power spectrum of an M-point frame, stored
  one-sided (M/2 + 1 bins from 0 to fs/2); (0, 0) is constrained friction.

Spectra follow one convention throughout: bin k holds the expected
periodogram |FFT(w·x)|²/Σw² of the sound at frequency k·fs/M (two-sided
value), so a white noise of variance σ² has every bin equal to σ².
Clips are kept as int16 (full scale 1.0) to stay within the ≤ 10 MB budget.
Keys are (l_r, l_c) in centimetres, as the thesis' grid is written.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paper_ros.sound.kernels import cell_index, nearest_cells

GRID_CM = (2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0)
CONSTRAINED = (0.0, 0.0)


@dataclass
class SoundBank:
    sample_rate: int
    spectrum_size: int                                  # M
    crumple: dict = field(default_factory=dict)         # (l_r_cm, l_c_cm) -> [int16 clip, ...]
    friction: dict = field(default_factory=dict)        # (l_r_cm, l_c_cm) -> (M/2+1,) float64
    synthesized: bool = False
    description: str = ""
    material: str = ""

    def __post_init__(self) -> None:
        self._keys_c = np.array([k for k in self.crumple if k != CONSTRAINED], float).reshape(-1, 2)
        self._keys_f = np.array([k for k in self.friction if k != CONSTRAINED], float).reshape(-1, 2)
        self._index: dict[str, tuple] = {}

    @property
    def bins(self) -> int:
        return self.spectrum_size // 2 + 1

    def cell(self, table: str, l_r: float, l_c: float) -> tuple[float, float]:
        """Closest recorded cell of ``table`` ("crumple" or "friction") for a
        resonator (metres in); l_c = 0 (constrained) → (0, 0)."""
        return self.cell_list(table)[int(self.cell_rows(table, [l_r], [l_c])[0])]

    def cell_list(self, table: str) -> list:
        """The cells of a table in the order ``cell_rows`` numbers them: (0, 0) first."""
        keys = self._keys_c if table == "crumple" else self._keys_f
        return [CONSTRAINED] + [(float(a), float(b)) for a, b in keys]

    def cell_rows(self, table: str, l_r: np.ndarray, l_c: np.ndarray) -> np.ndarray:
        """Vectorised ``cell`` (metres in; l_c = 0 is constrained):
        each resonator's row in ``cell_list(table)``."""

        return nearest_cells(self.cell_index(table), np.atleast_1d(np.asarray(l_r, float)),
                             np.atleast_1d(np.asarray(l_c, float)))

    def cell_index(self, table: str) -> tuple:
        """kernels.cell_index of a table's keys (made once)."""

        if table not in self._index:
            self._index[table] = cell_index(self._keys_c if table == "crumple" else self._keys_f)
        return self._index[table]

    def memory_bytes(self) -> int:
        clips = sum(c.nbytes for v in self.crumple.values() for c in v)
        return clips + sum(s.nbytes for s in self.friction.values())

    def check(self) -> None:
        """Raise ValueError when the bank cannot serve every resonator."""
        if CONSTRAINED not in self.crumple or not self.crumple[CONSTRAINED]:
            raise ValueError("sound bank: no constrained crumpling ('clac') clips in cell (0, 0)")
        if CONSTRAINED not in self.friction:
            raise ValueError("sound bank: no constrained friction spectrum in cell (0, 0)")
        for k, clips in self.crumple.items():
            if not clips:
                raise ValueError(f"sound bank: crumpling cell {k} has no clips")
        for k, s in self.friction.items():
            if s.shape != (self.bins,):
                raise ValueError(f"sound bank: friction cell {k} has {s.shape} bins, expected ({self.bins},)")
