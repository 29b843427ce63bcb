"""Blaschke cone fitting and the segmentation of Algorithms 2–3 (Sec. 2.5.2)."""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.cones import blaschke_apex, planes_of, segment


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
