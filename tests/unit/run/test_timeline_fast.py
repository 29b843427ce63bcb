"""The timeline's own sampling of the keyframe curves gives scipy's bits.

timeline.py evaluates the PCHIP positions and the held orientations itself
(scipy's per-call overhead was 0.2-3.6 ms a frame on the shipped scenarios,
in the script node's 60 Hz tick); a scenario's handle stream must not change by a
bit, or every recorded session would.
"""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.io.scenario import load_scenario, parse_scenario
from paper_ros.run.timeline import HandleTrack, Timeline, _ppoly_at


def _scipy_position(tr: HandleTrack, t: float) -> np.ndarray:
    return np.asarray(tr._pchip(t), dtype=float)


def _scipy_orientation(tr: HandleTrack, t: float) -> np.ndarray:
    return tr._slerp([t]).as_quat()[0]


def _times(tr: HandleTrack, rate: float, rng: np.random.Generator) -> np.ndarray:
    """The frame times inside the track, its keyframes, and random times between them."""
    t0, t1 = tr.times[0], tr.times[-1]
    frames = np.arange(np.ceil(t0 * rate), np.floor(t1 * rate) + 1) / rate
    return np.concatenate([frames[(frames >= t0) & (frames <= t1)], tr.times, rng.uniform(t0, t1, 500)])


def _tracks(scenarios_dir):
    for p in sorted(scenarios_dir.glob("*.yaml")):
        sc = load_scenario(p)
        for tr in Timeline(sc).tracks:
            if len(tr.times) > 1:
                yield sc, tr


@pytest.mark.parametrize("kernels", [True, False])
def test_positions_and_orientations_match_scipy_bit_for_bit(scenarios_dir, kernels, monkeypatch):
    if not kernels:                               # the fallback on a scipy without _rotation_cy
        monkeypatch.setattr("paper_ros.run.timeline._quat_kernels", None)
    rng = np.random.default_rng(0)
    checked = held = turning = 0
    for sc, tr in _tracks(scenarios_dir):
        for t in _times(tr, sc.rate, rng):
            t = float(t)
            if tr.spec.interpolation == "cubic":
                assert np.array_equal(tr._position(t), _scipy_position(tr, t)), (sc.name, tr.spec.id, t)
            if tr.spec.interpolation != "step":
                q = tr._orientation(t)
                assert np.array_equal(q, _scipy_orientation(tr, t)), (sc.name, tr.spec.id, t)
                is_held = tr._held[max(int(np.searchsorted(tr.times, t)) - 1, 0)] is not None
                held += is_held
                turning += not is_held
            checked += 1
    assert checked > 10_000 and held > 5_000 and turning > 1_000   # every path ran


def test_a_rotating_segment_still_slerps_and_a_held_one_returns_a_copy():
    data = {"name": "r", "handles": [{"id": "h", "pattern_point": [0, 0], "keyframes": [
        {"t": 0.0, "position": [0, 0, 0]}, {"t": 1.0, "position": [0.01, 0, 0.02]},
        {"t": 2.0, "position": [0.02, 0, 0.02], "rpy": [0.0, 0.5, 0.0]}]}], "duration": 2.0}
    tr = Timeline(parse_scenario(data)).tracks[0]
    assert tr._held[0] is not None and tr._held[1] is None
    a = tr._orientation(0.5)
    a[0] = 7.0                                    # the caller's copy, not the track's
    assert np.array_equal(tr._orientation(0.5), [0.0, 0.0, 0.0, 1.0])
    mid = tr._orientation(1.5)
    assert np.array_equal(mid, _scipy_orientation(tr, 1.5))
    assert np.isclose(2 * np.arcsin(np.linalg.norm(mid[:3])), 0.25)    # half of the 0.5 rad pitch


@pytest.mark.parametrize("t", [0.0, 1.0, 2.5, 4.0, 0.3, 3.999999999])
def test_ppoly_at_the_breakpoints_and_inside(t):
    from scipy.interpolate import PchipInterpolator
    x = np.array([0.0, 1.0, 2.5, 4.0])
    y = np.random.default_rng(1).normal(size=(4, 3))
    p = PchipInterpolator(x, y, axis=0)
    assert np.array_equal(_ppoly_at(p, t), p(t))
    assert np.allclose(_ppoly_at(p, float(x[2])), y[2], rtol=0, atol=1e-15)
