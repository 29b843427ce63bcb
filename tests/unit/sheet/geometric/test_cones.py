"""Blaschke cone fitting and the segmentation of Algorithms 2–3 (Sec. 2.5.2)."""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.geometric.cones import blaschke_apex, planes_of, segment


def cone_planes(apex, n=12, t0=0.0, t1=1.2, tilt=0.6):
    """Tangent planes of the cone over the circle of generators g(t) = (cos t, sin t, tilt)."""
    t = np.linspace(t0, t1, n)
    g = np.stack([np.cos(t), np.sin(t), np.full(n, tilt)], axis=1)
    dg = np.stack([-np.sin(t), np.cos(t), np.zeros(n)], axis=1)
    normals = np.cross(g, dg)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = apex + 0.05 * g                     # a point on each ruling
    return normals, planes_of(points, normals), points


def test_apex_of_a_synthetic_cone_is_recovered():
    apex = np.array([0.03, -0.2, 0.05])
    n, w, pts = cone_planes(apex)
    fit = blaschke_apex(n, w, extent=0.05, centre=pts.mean(axis=0))
    assert fit.apex is not None
    assert np.linalg.norm(fit.apex - apex) / np.linalg.norm(apex) < 1e-6
    assert fit.error < 1e-9


def test_a_cylinder_has_its_apex_at_infinity_along_the_axis():
    axis = np.array([0.0, 1.0, 0.0])
    t = np.linspace(0.0, 1.5, 10)
    normals = np.stack([np.sin(t), np.zeros_like(t), np.cos(t)], axis=1)   # all ⊥ axis
    points = 0.05 * np.stack([np.sin(t), 0.01 * t, np.cos(t)], axis=1)      # on the cylinder r = 5 cm
    fit = blaschke_apex(normals, planes_of(points, normals), extent=0.05, centre=points.mean(axis=0))
    assert fit.apex is None
    assert abs(abs(fit.axis @ axis) - 1.0) < 1e-9
    assert fit.error < 1e-9


def test_a_two_cone_strip_is_segmented_at_the_right_ruling():
    n1, w1, p1 = cone_planes(np.array([0.0, 0.0, 0.0]), n=10, t0=0.0, t1=0.9)
    n2, w2, p2 = cone_planes(np.array([0.02, 0.3, -0.1]), n=10, t0=0.95, t1=1.9, tilt=0.3)
    normals, w, pts = np.r_[n1, n2], np.r_[w1, w2], np.r_[p1, p2]
    segs = segment(normals, w, eps=5e-4, points=pts, extent=0.05)
    fitted = [(i0, i1) for i0, i1, fit in segs if fit is not None and i1 - i0 >= 3]
    assert len(fitted) == 2
    (a0, a1), (b0, b1) = fitted
    assert a0 == 0 and b1 == 19
    # The split falls at the ruling where the second cone starts (index 10), ±1 ruling
    # (Algorithm 3 hands an ambiguous end ruling to either side).
    assert abs(a1 - 9) <= 1 and abs(b0 - 10) <= 1
    for i0, i1, fit in segs:
        if fit is not None:
            assert fit.error <= 5e-4


def _reference_segments(normals, w, eps, points, extent):
    """Algorithms 2–3 written as the recursion they are, on blaschke_apex."""
    out = []

    def fit(i0, i1):
        return blaschke_apex(normals[i0:i1 + 1], w[i0:i1 + 1], extent, points[i0:i1 + 1].mean(axis=0))

    def rec(i0, i1):
        i_f, i_b = i0, i1
        f = fit(i_f, i_b)
        while f.error > eps and i_b - i_f >= 2:
            if f.contributions[0] > f.contributions[-1]:
                i_f += 1
            else:
                i_b -= 1
            f = fit(i_f, i_b)
        if i_f > i0:
            rec(i0, i_f - 1) if i_f - 1 > i0 else out.append((i0, i0, None))
        out.append((i_f, i_b, f))
        if i_b < i1:
            rec(i_b + 1, i1) if i1 > i_b + 1 else out.append((i1, i1, None))

    rec(0, len(w) - 1)
    return out


def test_the_compiled_segmentation_is_the_recursion_bit_for_bit():
    """segment's numba stack gives the recursion's segments, apices, axes, errors and
    squared distances exactly, on strips of one to three cones or cylinders with
    noise, up to 140 rulings (numpy's pairwise sum past 8 and 128 terms)."""
    rng = np.random.default_rng(3)
    seen = {"cone": 0, "cylinder": 0, "over_128": 0}
    for trial in range(60):
        parts = []
        for _ in range(3 if trial % 10 == 0 else int(rng.integers(1, 4))):
            n = 50 if trial % 10 == 0 else int(rng.integers(1, 48))
            t0 = rng.uniform(0.0, 2.0)
            t1 = t0 + rng.uniform(0.2, 1.5)
            if rng.random() < 0.7:
                parts.append(cone_planes(rng.normal(size=3) * 0.2, n=n, t0=t0, t1=t1, tilt=rng.uniform(0.1, 1.0)))
            else:                      # a cylinder of radius 5 cm about the y axis
                t = np.linspace(t0, t1, n)
                normals = np.stack([np.sin(t), np.zeros(n), np.cos(t)], axis=1)
                parts.append((normals, None, 0.05 * np.stack([np.sin(t), 0.01 * t, np.cos(t)], axis=1)))
        normals = np.concatenate([p[0] for p in parts])
        normals += rng.normal(size=normals.shape) * 10.0 ** rng.uniform(-6, -2)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        pts = np.concatenate([p[2] for p in parts])
        w = planes_of(pts, normals)
        eps = 10.0 ** rng.uniform(-5, -3)
        got, want = segment(normals, w, eps, pts, 0.05), _reference_segments(normals, w, eps, pts, 0.05)
        assert [(a, b) for a, b, _ in got] == [(a, b) for a, b, _ in want]
        for (_, _, f), (_, _, g) in zip(got, want):
            assert (f is None) == (g is None)
            if f is None:
                continue
            seen["cylinder" if f.apex is None else "cone"] += 1
            assert f.error == g.error and np.array_equal(f.contributions, g.contributions)
            assert np.array_equal(f.apex if f.apex is not None else f.axis, g.apex if g.apex is not None else g.axis)
        seen["over_128"] += len(w) > 128
    assert min(seen.values()) > 0, seen      # cones, cylinders and strips past 128 rulings were all met
