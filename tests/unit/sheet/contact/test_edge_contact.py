"""Edge–edge self-contact: the pairs a vertex–face barrier cannot see (an edge
through a face with neither end over it), their barrier distance, and a solve
in which one layer falls onto another crossing it only edge on."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.physics.integrator import ImplicitEuler
from paper_ros.material import material
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.contact.proximity import find_crossings, find_edge_contacts
from paper_ros.sheet.contact.proximity import _segment_parameters
from paper_ros.sheet.contact.barrier import EDGE_EDGE, VERTEX_FACE, _edge_distance_gradient, contact_pairs


def _edge_d(a, b, c, d, side, g):
    """_edge_distance_gradient of four points (the kernel takes rows of one array)."""
    return _edge_distance_gradient(np.array([a, b, c, d], float), 0, 1, 2, 3, side, g)


def _fd(P, side):
    num = np.zeros((4, 3))
    for i in range(4):
        for k in range(3):
            Q, R = P.copy(), P.copy()
            Q[i, k] += 1e-7
            R[i, k] -= 1e-7
            num[i, k] = (_edge_d(Q[0], Q[1], Q[2], Q[3], side, np.empty((4, 3)))
                         - _edge_d(R[0], R[1], R[2], R[3], side, np.empty((4, 3)))) / 2e-7
    return num


def test_the_segment_distance_and_its_gradient():
    rng = np.random.default_rng(3)
    regimes = set()
    for _ in range(200):
        P = rng.normal(size=(4, 3))
        g = np.empty((4, 3))
        side = float(np.sign(np.cross(P[1] - P[0], P[3] - P[2]) @ (P[2] - P[0])))
        d = _edge_d(P[0], P[1], P[2], P[3], side, g)
        # the distance is that of the segments (dense sampling bounds it from above)
        t = np.linspace(0, 1, 401)[:, None]
        A, B = P[0] + t * (P[1] - P[0]), P[2] + t * (P[3] - P[2])
        sampled = np.min(np.linalg.norm(A[:, None] - B[None], axis=2))
        assert 0 < d <= sampled + 1e-12 and sampled - d < 1e-2
        s_, t_ = _segment_parameters(P, 0, 1, 2, 3)
        regimes.add((0 < s_ < 1) + (0 < t_ < 1))
        assert np.allclose(g, _fd(P, side), atol=1e-5)
        assert abs(g.sum(axis=0)).max() < 1e-12      # a rigid translation does not change it
        # inside both: the signed line distance; the other side is negative
        if 0 < s_ < 1 and 0 < t_ < 1:
            n = np.cross(P[1] - P[0], P[3] - P[2])
            assert d == pytest.approx(side * n @ (P[2] - P[0]) / np.linalg.norm(n), rel=1e-9)
            assert _edge_d(P[0], P[1], P[2], P[3], -side, g) == pytest.approx(-d)
    assert regimes == {0, 1, 2}                        # point–point, point–segment and segment–segment met


def test_edges_sliding_past_each_others_end_are_not_held():
    """Tracked across each other, then one slid beyond the other's end and lowered
    below its plane: the lines meet there, the segments do not. The segment
    distance stays positive (a line distance would be −1 mm: an infinite barrier)."""
    a, b = np.array([0.0, 0, 0]), np.array([1.0, 0, 0])
    c, d = np.array([0.5, -0.5, 1e-3]), np.array([0.5, 0.5, 1e-3])
    side = float(np.sign(np.cross(b - a, d - c) @ (c - a)))
    g = np.empty((4, 3))
    assert _edge_d(a, b, c, d, side, g) == pytest.approx(1e-3)
    shift = np.array([1.0, 0.0, -2e-3])                # to x = 1.5, 1 mm under e0's plane
    assert _edge_d(a, b, c + shift, d + shift, side, g) == pytest.approx(np.hypot(0.5, 1e-3))
    # ... but lowered where they cross, it is through: negative
    assert _edge_d(a, b, c - [0, 0, 2e-3], d - [0, 0, 2e-3], side, g) == pytest.approx(-1e-3)


def test_edge_pairs_are_the_close_crossing_ones_only():
    X = np.array([[0, 0, 0], [1, 0, 0],            # e0 along x
                  [0.5, -0.5, 1e-3], [0.5, 0.5, 1e-3],   # e1 crosses over it 1 mm up
                  [0.5, -0.5, 5e-2], [0.5, 0.5, 5e-2],   # e2 crosses 5 cm up: too far
                  [2.0, -0.5, 1e-3], [2.0, 0.5, 1e-3],   # e3 would cross beyond e0's end
                  [0.6, 1e-3, 0], [0.9, 1e-3, 0]], float)   # e4 parallel to e0, 1 mm beside
    E = np.array([[0, 1], [2, 3], [4, 5], [6, 7], [8, 9], [4, 6]], np.int64)   # e5 shares ends with e2, e3
    far = np.c_[np.arange(len(X)) * 1.0, np.zeros((len(X), 2))]          # far apart in the pattern
    pairs, side = find_edge_contacts(X, E, 2e-3, 0.1, far, 1e-3)
    assert [tuple(sorted(p)) for p in pairs] == [(0, 1)]
    # the side is that of the start: e1 above e0 along (b−a)×(d−c)
    e, f = pairs[0]
    a, b, c, d = X[E[e, 0]], X[E[e, 1]], X[E[f, 0]], X[E[f, 1]]
    assert side[0] * (np.cross(b - a, d - c) @ (c - a)) > 0
    # two edges side by side in the pattern (a hinge's sliver sides, a tear's lips) are not paired
    near = np.c_[X[:, :2], np.zeros(len(X))]
    assert len(find_edge_contacts(X, E, 2e-3, 0.1, near, 1e-3)[0]) == 0
    # ... but across one hinge, centimetres apart in the pattern, folded onto each other: paired
    E2 = np.r_[E, [[0, 2]]]
    assert [tuple(sorted(p)) for p in find_edge_contacts(X, E2, 2e-3, 0.1, far, 1e-3)[0]] == [(0, 1)]


def _two_layers() -> PhysicalMesh:
    """A 4 cm square (four triangles round its centre) and, apart in the pattern, a
    long thin strip; the strip will lie diagonally over the square."""
    sq = np.array([[0, 0], [0.04, 0], [0.04, 0.04], [0, 0.04], [0.02, 0.02]])
    st = np.array([[0.1, 0], [0.2, 0], [0.2, 0.004], [0.1, 0.004]])
    F = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [5, 6, 7], [5, 7, 8]])
    paper = material("printer")
    return PhysicalMesh.build(np.r_[sq, st], F, paper.grammage, paper.bending_stiffness)


def test_a_strip_falling_across_a_held_sheet_edge_on_rests_on_it():
    """The strip's vertices lie outside the square's outline and the square's under
    none of the strip's faces: only edges pair. Without them it falls through."""
    mesh = _two_layers()
    cfg = SheetConfig(table=False, self_collision=True)
    from paper_ros.material import material
    from paper_ros.sheet.physics.frame_step import solver_params
    prm = solver_params(cfg, material(cfg.paper))
    X = np.zeros((9, 3))
    X[:5, :2] = mesh.P[:5]
    # the strip across the square at x = 11–15 mm, 2 mm above it, its ends 3 cm beyond
    X[5:, :2] = [[0.015, -0.03], [0.015, 0.07], [0.011, 0.07], [0.011, -0.03]]
    X[5:, 2] = 0.002
    assert np.allclose(np.linalg.norm(X[mesh.edges[:, 1]] - X[mesh.edges[:, 0]], axis=1), mesh.rest_length)
    fixed = np.zeros(9, np.bool_)
    fixed[:5] = True
    V = np.zeros((9, 3))

    def fall(with_edges: bool, frames: int = 60):
        solver = ImplicitEuler(mesh, prm)
        Y, W = X.copy(), V.copy()
        crossed = 0
        for _ in range(frames):
            c = contact_pairs(Y, mesh.F, mesh.edges, 0.004, 0.05, mesh.P, 0.002)
            if not with_edges:
                c = c.subset(c.kinds == VERTEX_FACE)
            r = solver.step(Y, W, fixed, X, 1 / 60, c)
            assert r.ok, r.reason
            Y, W = r.X, r.V
            crossed += len(find_crossings(Y, mesh.F, mesh.edges))
        return Y, c, crossed

    down, c, crossed = fall(True)
    assert np.any(c.kinds == EDGE_EDGE) and not np.any(c.kinds == VERTEX_FACE)
    assert crossed == 0
    assert down[5:, 2].min() > 0.0 and down[5:, 2].max() < 0.001      # it came down, and rests on it
    assert np.abs(down[5:, 2] - down[5, 2]).max() < 1e-4
    through, _, _ = fall(False)
    assert through[5:, 2].max() < -0.01                                # without the edge pairs: through
