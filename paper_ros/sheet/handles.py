"""Finger handles: the user's grip on the sheet (Sec. 2.2.2, 2.3.1).

A handle holds one pattern point and drives it to a target pose; its
orientation fixes the finger's tangent plane (local z axis = plane normal).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class HandleState:
    """One handle at one instant.

    id: stable name; pattern_point: (2,) pattern coordinates (m);
    position: (3,) target position (m, world); orientation: (4,) unit
    quaternion x, y, z, w; grip: whether the finger holds the sheet.
    """

    id: str
    pattern_point: np.ndarray
    position: np.ndarray
    orientation: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    grip: bool = True

    def copy(self) -> "HandleState":
        return HandleState(
            self.id,
            np.array(self.pattern_point, dtype=float),
            np.array(self.position, dtype=float),
            np.array(self.orientation, dtype=float),
            bool(self.grip),
        )


class HandleError(ValueError):
    """A handle that cannot be applied (non-finite pose, grip outside the sheet, duplicate id)."""


def check_handles(handles: list[HandleState]) -> None:
    """Raise HandleError for duplicate ids, a non-finite pose or pattern point, or a
    zero quaternion (where on the sheet a grip lands is the sheet's to check)."""
    ids = [h.id for h in handles]
    if len(set(ids)) != len(ids):
        raise HandleError(f"duplicate handle ids in {ids}")
    for h in handles:
        if not (np.all(np.isfinite(h.position)) and np.all(np.isfinite(h.orientation))
                and np.all(np.isfinite(h.pattern_point))):
            raise HandleError(f"handle {h.id!r}: non-finite pose or pattern point")
        if float(h.orientation @ h.orientation) < 1e-18:
            raise HandleError(f"handle {h.id!r}: zero quaternion")
