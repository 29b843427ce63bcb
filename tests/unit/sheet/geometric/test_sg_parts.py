"""Pieces of the geometric layer on hand-made input: the stretch tensor, edge
flips, the isometric projection, the S_P built from S_G."""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.geometric.compression import edge_compression, flip_edges, stretch_analysis
from paper_ros.sheet.geometric.isometry import IsometricProjection
from paper_ros.sheet.physics.mesh import build_mesh
from paper_ros.geometry.outline import rectangle
from paper_ros.sheet.geometric.physical_builder import build_physical
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.geometric.structure import BOUNDARY, Structure
from paper_ros.geometry.topology import build_topology


def test_stretch_tensor_gives_the_compression_ratio_and_the_direction_of_minimal_compression():
    uv = np.array([[0.0, 0.0], [0.03, 0.0], [0.01, 0.02]])
    T = np.array([[0, 1, 2]])
    c = np.cos(0.7), np.sin(0.7)
    # 4 % shorter along u, unchanged along v, then a rigid rotation out of the plane.
    x = np.c_[0.96 * uv[:, 0], uv[:, 1], np.zeros(3)]
    R = np.array([[c[0], 0.0, -c[1]], [0.0, 1.0, 0.0], [c[1], 0.0, c[0]]])
    ratio, vperp = stretch_analysis(uv, x @ R.T, T)
    assert abs(ratio[0] - 0.04) < 1e-12
    assert abs(abs(vperp[0] @ [0.0, 1.0]) - 1.0) < 1e-12


def test_a_compressed_edge_is_flipped_when_the_other_diagonal_is_not():
    sg = Structure.initial(rectangle(0.1, 0.1), 10.0, 0.0)     # the 4 corners only: two triangles
    assert len(sg.flat_tris) == 2
    E, _ = sg.flat_edge_dihedrals()
    a, b = E[0, :2]
    c, d = [int(v) for v in range(4) if v not in (a, b)]
    # Bring the ends of the shared diagonal 1 % closer in 3D, keep the other diagonal's length.
    mid = 0.5 * (sg.x[a] + sg.x[b])
    sg.x[a] = mid + 0.99 * (sg.x[a] - mid)
    sg.x[b] = mid + 0.99 * (sg.x[b] - mid)
    assert edge_compression(sg.uv, sg.x, a, b) > 0.001 and edge_compression(sg.uv, sg.x, c, d) <= 0.001
    assert flip_edges(sg, sg.flat_regions(), 0.001) == 1
    E, _ = sg.flat_edge_dihedrals()
    assert {int(E[0, 0]), int(E[0, 1])} == {c, d}


def test_isometric_projection_restores_lengths_with_handles_fixed_and_little_displacement():
    P, F = build_mesh(rectangle(0.1, 0.1), 120.0, 6000.0)
    topo = build_topology(F, len(P))
    rest = np.linalg.norm(P[topo.edges[:, 1]] - P[topo.edges[:, 0]], axis=1)
    rng = np.random.default_rng(3)
    X = np.c_[P, np.zeros(len(P))] + rng.normal(0.0, 2e-4, (len(P), 3))
    fixed = np.zeros(len(P), bool)
    fixed[[0, 5]] = True

    def c_mean(Y):
        return float(np.mean(np.abs(np.linalg.norm(Y[topo.edges[:, 1]] - Y[topo.edges[:, 0]], axis=1) / rest - 1)))

    before = c_mean(X)
    Y = IsometricProjection(topo.edges, rest, len(P), 1e-2).project(X, fixed, 10)
    assert np.array_equal(Y[fixed], X[fixed])
    assert c_mean(Y) < 0.2 * before
    assert float(np.mean(np.linalg.norm(Y - X, axis=1))) < 5e-4


def test_curved_quads_are_split_at_their_barycentre_and_rulings_stay_single_edges():
    sg = Structure.initial(rectangle(0.1, 0.1), 30.0, 0.0)
    ids = []
    for x in (0.04, 0.05, 0.06):
        ids.append((sg.add_vertex(np.array([x, 0.0]), np.zeros(3), BOUNDARY),
                    sg.add_vertex(np.array([x, 0.1]), np.zeros(3), BOUNDARY)))
    sg.new_curved(ids)
    sg.retriangulate()
    L = build_physical(sg, 120.0, 6000.0)
    mesh = PhysicalMesh.build(L.P, L.F, 0.08, 1e-4)
    edges = {tuple(e) for e in mesh.topo.edges.tolist()}
    for a, b in ids:
        assert (min(a, b), max(a, b)) in edges               # one S_P edge per ruling
    for fi in range(2):                                      # each quad: 4 triangles around one new vertex
        tris = L.F[L.face == fi]
        assert len(tris) == 4
        centre = set.intersection(*(set(t.tolist()) for t in tris))
        (c,) = centre
        quad = [ids[fi][0], ids[fi + 1][0], ids[fi + 1][1], ids[fi][1]]
        assert np.allclose(L.P[c], L.P[quad].mean(axis=0))
    assert abs(mesh.area.sum() - 0.01) < 1e-12


def test_boundary_interpolation_does_not_swing_round_a_corner():
    """A point 3.5 mm from a corner of a flat sheet, placed by the cubic along
    the S_P boundary, lies on the sheet: the corner knot's tangent is one-sided.
    (Averaged across the corner it lands ~0.6 mm off and strains its edges.)"""
    from paper_ros.sheet.geometric.physical_builder import catmull_rom
    P = np.array([[0.0, 0.0], [0.05, 0.0], [0.1, 0.0], [0.1, 0.05], [0.1, 0.1], [0.05, 0.1], [0.0, 0.1],
                  [0.0, 0.05]])
    s = 0.05 * np.arange(len(P))          # arc length of each knot along the loop (perimeter 0.4)
    X, V = np.c_[P, np.zeros(len(P))], np.zeros((len(P), 3))
    for arc, want in ((0.3 - 0.0035, [0.0035, 0.1, 0.0]), (0.3 + 0.0035, [0.0, 0.1 - 0.0035, 0.0])):
        x, _ = catmull_rom(arc, s, X, V, 0.4, P)
        assert np.linalg.norm(x - want) < 1e-9
        x_averaged, _ = catmull_rom(arc, s, X, V, 0.4)
        assert np.linalg.norm(x_averaged - want) > 1e-4   # what the corner rule prevents


def test_compaction_renumbers_the_failed_remeshes_and_the_grips():
    """The layer remembers failed remeshes by S_G vertex triple; Structure.compact
    renumbers S_G, so the memo must follow (it named other triangles before)."""
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.geometric.geometric_layer import GeometricLayer

    layer = GeometricLayer(rectangle(0.1, 0.1), SheetConfig(), 0.0)
    layer.failed = {(0, 3, 5): 0.02, (1, 2, 4): 0.03, (2, 5, 6): 0.04}
    layer.grip_vertex = {"a": 5, "b": 1}
    remap = np.array([0, -1, 1, 2, 3, 4, 5])          # vertex 1 dropped, the rest shift down
    layer.renumber(remap)
    assert layer.failed == {(0, 2, 4): 0.02, (1, 4, 5): 0.04}
    assert layer.grip_vertex == {"a": 4}


def test_a_refused_ruling_leaves_sg_as_it_was():
    """A ruling that _densify (or the alignment) tries and the region check refuses
    leaves S_G as it was: no new boundary point, the same version, so S_P is not
    rebuilt for it. (It used to keep the point until compaction and touch S_G:
    crumple_tear's torn piece rebuilt S_P on 62 frames for a point that the
    compaction dropped again each frame.)"""
    from paper_ros.sheet.geometric.ruling_update import _densify
    from paper_ros.sheet.geometric.surface_map import SurfaceMap

    sg = Structure.initial(rectangle(0.1, 0.1), 30.0, 0.0)
    ids = [(sg.add_vertex(np.array([x, 0.0]), np.zeros(3), BOUNDARY),
            sg.add_vertex(np.array([x, 0.1]), np.zeros(3), BOUNDARY)) for x in (0.02, 0.08)]
    c = sg.new_curved(ids)
    sg.retriangulate()
    L = build_physical(sg, 30.0, 6000.0)
    mesh = PhysicalMesh.build(L.P, L.F, 0.08, 1e-4)
    X = np.c_[mesh.P, np.zeros(len(mesh.P))]
    surf = SurfaceMap.of(mesh, X, np.zeros_like(X), sg.loop)
    n, version, uv, flags = sg.n, sg.version, sg.uv.copy(), sg.flags.copy()
    sg.region_consistent = lambda rulings, apex=-1: False      # the trial is refused
    assert not _densify(sg, surf, c, 1.0 / 30.0)
    assert (sg.n, sg.version) == (n, version)
    assert np.array_equal(sg.uv, uv) and np.array_equal(sg.flags, flags) and c.rulings == ids
    del sg.region_consistent
    assert _densify(sg, surf, c, 1.0 / 30.0)                    # allowed: a ruling between the two
    assert sg.version != version and len(c.rulings) == 3 and sg.n > n
    assert np.allclose(sg.uv[list(c.rulings[1])], [[0.05, 0.0], [0.05, 0.1]])
