"""Handle poses of a scenario at any time: keyframe interpolation.

Positions: ``step`` holds the last keyframe, ``linear`` interpolates
piecewise linearly, ``cubic`` uses the monotone cubic Hermite (PCHIP) curve
through the keyframes, which never overshoots a keyframe (a finger told to stop
at the table does not dip under it). Orientations: spherical linear
interpolation between keyframes (held for ``step``). A handle exists from its
first keyframe on and holds its last pose after the last one; its grip is the
last grip event at or before t (true before any event).
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.spatial.transform import Rotation, Slerp

from paper_ros.io.scenario import HandleSpec, Scenario
from paper_ros.sheet.handles import HandleState


class HandleTrack:
    """Interpolates one handle's keyframes. ``at(t)`` is None before it appears."""

    def __init__(self, spec: HandleSpec):
        self.spec = spec
        self.times = np.array([k.t for k in spec.keyframes])
        self.positions = np.array([k.position for k in spec.keyframes])
        quats = np.array([k.orientation for k in spec.keyframes])
        self._pchip = PchipInterpolator(self.times, self.positions, axis=0) if len(self.times) > 1 else None
        self._slerp = Slerp(self.times, Rotation.from_quat(quats)) if len(self.times) > 1 else None
        self._quats = quats

    def at(self, t: float) -> HandleState | None:
        if t < self.times[0] - 1e-12:
            return None
        tc = float(np.clip(t, self.times[0], self.times[-1]))
        return HandleState(self.spec.id, self.spec.pattern_point.copy(), self._position(tc),
                           self._orientation(tc), self._grip(t))

    def _position(self, t: float) -> np.ndarray:
        mode = self.spec.interpolation
        if self._pchip is None or mode == "step":
            i = int(np.searchsorted(self.times, t, side="right")) - 1
            return self.positions[max(i, 0)].copy()
        if mode == "linear":
            return np.array([np.interp(t, self.times, self.positions[:, d]) for d in range(3)])
        return np.asarray(self._pchip(t), dtype=float)

    def _orientation(self, t: float) -> np.ndarray:
        if self._slerp is None or self.spec.interpolation == "step":
            i = int(np.searchsorted(self.times, t, side="right")) - 1
            return self._quats[max(i, 0)].copy()
        return self._slerp([t]).as_quat()[0]

    def _grip(self, t: float) -> bool:
        grip = True
        for e in self.spec.events:
            if e.t <= t + 1e-12:
                grip = e.grip
        return grip


class Timeline:
    """All handle tracks of a scenario, sampled at the scenario's rate."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.tracks = [HandleTrack(h) for h in scenario.handles]

    def at(self, t: float) -> list[HandleState]:
        """Handles present at time t (s), in scenario order."""
        return [s for s in (tr.at(t) for tr in self.tracks) if s is not None]
