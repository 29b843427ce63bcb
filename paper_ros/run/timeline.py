"""Handle poses of a scenario at any time: keyframe interpolation.

Positions: ``step`` holds the last keyframe, ``linear`` interpolates
piecewise linearly, ``cubic`` uses the monotone cubic Hermite (PCHIP) curve
through the keyframes, which never overshoots a keyframe (a finger told to stop
at the table does not dip under it). Orientations: spherical linear
interpolation between keyframes (held for ``step``). A handle exists from its
first keyframe on and holds its last pose after the last one; its grip is the
last grip event at or before t (true before any event).

Both curves are sampled here without scipy's per-call overhead (up to 1.6 ms a
frame on ten handles: more than a sheet step), with the same arithmetic, so the
same bits (tests/unit/run/test_timeline_fast.py): the PCHIP polynomial by the power sum
in the order scipy's PPoly adds it (not Horner's), and an orientation held over a
segment (its relative rotation exactly zero) as the quaternion scipy's slerp
returns anywhere on it; a turning one by the kernels scipy's Slerp calls
(from_rotvec, compose_quat and the normalising from_quat), called directly.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.spatial.transform import Rotation, Slerp

try:        # scipy's own quaternion kernels, without the Rotation wrappers' overhead (same bits)
    from scipy.spatial.transform import _rotation_cy as _quat_kernels
except ImportError:  # another scipy layout: the public Slerp
    _quat_kernels = None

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
        self._held = self._held_orientations()
        self._rq = self._slerp.rotations.as_quat() if self._slerp is not None else None

    def _held_orientations(self) -> list:
        """Per keyframe segment, the quaternion slerp gives all along it when its relative
        rotation is exactly zero (rotvec·α is then zero for every α: the same input to
        from_rotvec, so the same output), else None."""
        if self._slerp is None:
            return []
        held = []
        for i, rv in enumerate(self._slerp.rotvecs):
            mid = 0.5 * (self.times[i] + self.times[i + 1])
            held.append(self._slerp([mid]).as_quat()[0] if not np.any(rv) else None)
        return held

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
        return _ppoly_at(self._pchip, t)

    def _orientation(self, t: float) -> np.ndarray:
        if self._slerp is None or self.spec.interpolation == "step":
            i = int(np.searchsorted(self.times, t, side="right")) - 1
            return self._quats[max(i, 0)].copy()
        i = max(int(np.searchsorted(self.times, t)) - 1, 0)   # Slerp's segment: [t_i, t_i+1), t_0 in the first
        q = self._held[i]
        if q is not None:
            return q.copy()
        if _quat_kernels is None:
            return self._slerp([t]).as_quat()[0]
        sl = self._slerp                                   # Slerp.__call__'s arithmetic, one time
        alpha = (t - sl.times[i]) / sl.timedelta[i]
        step = _quat_kernels.from_rotvec((sl.rotvecs[i] * alpha)[None])
        return _quat_kernels.from_quat(_quat_kernels.compose_quat(self._rq[i][None], step))[0]

    def _grip(self, t: float) -> bool:
        grip = True
        for e in self.spec.events:
            if e.t <= t + 1e-12:
                grip = e.grip
        return grip


def _ppoly_at(pp: PchipInterpolator, t: float) -> np.ndarray:
    """pp(t) for a scalar t inside pp's breakpoints, as scipy's PPoly evaluates it: the
    interval [x_i, x_i+1) (the last one closed), s = t − x_i, and
    res = 0 + c₃ + c₂ s + c₁ s² + c₀ s³ summed in that order, s^k by repeated products."""
    x, c = pp.x, pp.c
    i = min(max(int(np.searchsorted(x, t, side="right")) - 1, 0), len(x) - 2)
    s = t - x[i]
    res = np.zeros(c.shape[2:])
    z = 1.0
    k = c.shape[0]
    for kp in range(k):
        res = res + c[k - kp - 1, i] * z
        if kp < k - 1:
            z *= s
    return res


class Timeline:
    """All handle tracks of a scenario, sampled at the scenario's rate."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.tracks = [HandleTrack(h) for h in scenario.handles]

    def at(self, t: float) -> list[HandleState]:
        """Handles present at time t (s), in scenario order."""
        return [s for s in (tr.at(t) for tr in self.tracks) if s is not None]
