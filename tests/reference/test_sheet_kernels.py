"""The geometric layer's numba kernels against the numpy formulations they
replaced: same bits where the replacement promised them (point location, the
outline parameter, polygon areas, boundary arcs, lattice clearing), the same
maths to rounding elsewhere (stretch tensors, the isometric projection), and
S_G snapshots that do not share what an edit changes."""
from __future__ import annotations

import copy
import functools

import numpy as np
import scipy.sparse as sp
import triangle

from conftest import REPO
from paper_ros.geometry import pattern2d
from paper_ros.sheet.geometric.compression import metric_tensors, stretch_analysis
from paper_ros.sheet.geometric.isometry import IsometricProjection
from paper_ros.geometry.outline import rectangle
from paper_ros.sheet.geometric.physical_builder import _clear_of
from paper_ros.sheet.geometric.structure import BOUNDARY, CurvedRegion, Structure
from paper_ros.sheet.geometric.surface_map import SurfaceMap

cross2 = pattern2d.cross2


@functools.lru_cache(maxsize=None)
def _session(name: str, frames: int):
    """The sheet after ``frames`` frames of a scenario, simulated once per test process and
    shared by the tests below: read it, deep-copy what you edit."""
    from paper_ros.run.core_run import run_scenario

    return run_scenario(f"config/scenarios/{name}.yaml", frames=frames)[0]


def random_mesh(rng, n=15):
    V = rng.random((n, 2))
    F = np.asarray(triangle.triangulate({"vertices": V}, "Q")["triangles"], np.int64)
    return V, F


def numpy_locate(points, V, F):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    det = cross2(b - a, c - a)
    d = points[:, None, :] - a[None]
    w1 = cross2(d, (c - a)[None]) / det[None]
    w2 = cross2((b - a)[None], d) / det[None]
    w0 = 1.0 - w1 - w2
    tri = np.argmax(np.minimum(np.minimum(w0, w1), w2), axis=1)
    k = np.arange(len(points))
    w = np.clip(np.stack([w0[k, tri], w1[k, tri], w2[k, tri]], axis=1), 0.0, None)
    return tri, w / w.sum(axis=1, keepdims=True)


def test_locate_is_the_numpy_formulation_bit_for_bit():
    rng = np.random.default_rng(0)
    for _ in range(50):
        V, F = random_mesh(rng)
        pts = rng.normal(size=(12, 2)) * 0.6 + 0.5          # inside and outside the mesh
        tri, w = pattern2d.locate(pts, V, F)
        tri0, w0 = numpy_locate(pts, V, F)
        assert np.array_equal(tri, tri0) and np.array_equal(w, w0)


def test_locate_passes_over_a_triangle_of_zero_area():
    """A sliver whose corners are collinear in floating point (crumple_tear's S_G had one,
    from the triangulator's exact predicates): no division by zero, the point is found in
    the triangle that holds it; with no triangle of any area, a weight of 1 on a corner."""
    V = np.array([[0.08112370456802546, 0.060760348523272195], [0.08076532458756513, 0.056526750285840935],
                  [0.08075006562647731, 0.05634649381425045], [0.0, 0.0], [0.2, 0.0], [0.0, 0.2]])
    F = np.array([[0, 1, 2], [3, 4, 5]])
    a, b, c = V[F[0]]
    assert (b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0] == 0.0
    for p in ([0.05, 0.05], b):
        tri, w = pattern2d.locate(np.array([p]), V, F)
        assert tri[0] == 1 and np.all(np.isfinite(w)) and abs(w.sum() - 1.0) < 1e-12
    tri, w = pattern2d.locate(np.array([[0.05, 0.05]]), V, F[:1])
    assert np.array_equal(w, [[1.0, 0.0, 0.0]])


def test_outline_parameter_is_the_numpy_formulation_bit_for_bit():
    rng = np.random.default_rng(1)
    for _ in range(50):
        ang = np.sort(rng.random(rng.integers(3, 9))) * 2 * np.pi
        loop = pattern2d.OutlineLoop(np.c_[np.cos(ang), np.sin(ang)] * 0.1)
        ab = loop.b - loop.a
        for p in rng.normal(size=(10, 2)) * 0.1:
            t = np.clip(np.einsum("ij,ij->i", p - loop.a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
            d = np.linalg.norm(loop.a + t[:, None] * ab - p, axis=1)
            i = int(np.argmin(d))
            assert loop.param(p) == (float(np.mod(loop.cum[i] + t[i] * loop.seg_len[i], loop.perimeter)),
                                     float(d[i]))


def test_outline_points_are_the_numpy_formulation_bit_for_bit():
    """OutlineLoop.point on an array of parameters (in numba): np.mod, the
    segment by searchsorted, a + t (b − a), as numpy computed them, wrapped parameters,
    knots and signed zeros included, in the input's shape."""
    rng = np.random.default_rng(3)
    for _ in range(100):
        ang = np.sort(rng.random(rng.integers(3, 12))) * 2 * np.pi
        loop = pattern2d.OutlineLoop(np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.02, 0.1))
        s = np.r_[rng.uniform(-2, 3, 50) * loop.perimeter, loop.cum, -loop.cum, 0.0, -0.0]
        m = np.mod(s, loop.perimeter)
        i = np.clip(np.searchsorted(loop.cum, m, side="right") - 1, 0, len(loop.a) - 1)
        t = (m - loop.cum[i]) / loop.seg_len[i]
        expect = loop.a[i] + t[:, None] * (loop.b[i] - loop.a[i])
        assert np.array_equal(loop.point(s).view(np.uint64), expect.view(np.uint64))
        assert loop.point(s.reshape(-1, 1)).shape == (len(s), 1, 2)
        assert np.array_equal(loop.point(np.float64(s[0])), expect[0])


def test_batch_outline_distances_and_clearance_are_the_per_point_ones():
    """Tearing.candidates asks every boundary vertex at once: the same answers as one by one."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        ang = np.sort(rng.random(rng.integers(3, 9))) * 2 * np.pi
        loop = pattern2d.OutlineLoop(np.c_[np.cos(ang), np.sin(ang)] * 0.1)
        pts = rng.normal(size=(15, 2)) * 0.1
        assert np.array_equal(loop.distances(pts), [loop.param(p)[1] for p in pts])
        Q = rng.normal(size=(int(rng.integers(0, 4)), 2)) * 0.1
        r = 0.05
        expect = [all(np.linalg.norm(p - q) > r for q in Q) for p in pts]
        assert pattern2d.far_from(pts, Q.reshape(-1, 2), r).tolist() == expect


def test_segment_reaching_into_a_polygon_is_the_sampled_numpy_test():
    """tear_remesh asks whether a tear step reaches into a curved face: nine samples
    along it strictly inside, or a proper crossing of a side, as numpy did it."""
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(300):
        ang = np.sort(rng.random(rng.integers(3, 7))) * 2 * np.pi
        poly = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.01, 0.05) + rng.normal(size=2) * 0.02
        p, q = rng.normal(size=(2, 2)) * 0.04
        samples = p + np.linspace(0.05, 1.0, 9)[:, None] * (q - p)
        expect = (any(pattern2d.point_in_polygon(x, poly) for x in samples)
                  or bool(pattern2d.segments_cross(p, q, poly, np.roll(poly, -1, axis=0)).any()))
        assert pattern2d.segment_reaches_into(p, q, poly) == expect
        hits += expect
    assert 30 < hits < 270                         # both answers were exercised


def test_polygon_area_sums_like_np_sum():
    rng = np.random.default_rng(2)
    for n in range(3, 140):
        P = rng.random((n, 2))
        assert pattern2d.polygon_area(P) == 0.5 * float(np.sum(cross2(P, np.roll(P, -1, axis=0))))
    assert pattern2d.polygon_area(rectangle(0.2, 0.1)) > 0        # ccw outlines are positive


def test_pairwise_sum_is_np_sum_bit_for_bit():
    """pairwise_sum (numba, no recursion) adds in numpy's order: every length to 300, past
    the 8- and 128-term blocks and the splits, and long runs, also from an offset."""
    rng = np.random.default_rng(4)
    for n in [*range(0, 301), 1000, 4099]:
        a = rng.random(n + 5) ** 3 * 10.0 ** rng.uniform(-6, 2)
        assert pattern2d.pairwise_sum(a, 0, n) == float(np.sum(a[:n]))
        assert pattern2d.pairwise_sum(a, 5, n) == float(np.sum(a[5:n + 5]))


def test_boundary_chain_is_the_numpy_formulation():
    sg = Structure.initial(rectangle(0.1, 0.07), 60.0, 0.0)
    loop, ids = sg.loop, sg.boundary_ids()
    for p in ids:
        for q in ids:
            if p == q:
                continue
            fwd = ids[loop.between(sg.s[ids], sg.s[p], sg.s[q])]
            bwd = ids[loop.between(sg.s[ids], sg.s[q], sg.s[p])]
            fwd = list(fwd[np.argsort(np.mod(sg.s[fwd] - sg.s[p], loop.perimeter))])
            bwd = list(bwd[np.argsort(np.mod(sg.s[p] - sg.s[bwd], loop.perimeter))])
            short = fwd if loop.arc(sg.s[p], sg.s[q]) <= loop.arc(sg.s[q], sg.s[p]) else bwd
            assert sg.boundary_chain(p, q) == short
            if fwd and bwd:                          # a vertex to avoid picks the other arc
                assert sg.boundary_chain(p, q, avoid=(fwd[0],)) == bwd
                assert sg.boundary_chain(p, q, avoid=(bwd[0],)) == fwd


def test_lattice_clearing_is_the_per_segment_numpy_loop():
    rng = np.random.default_rng(3)
    V = rng.random((20, 2))
    segs = rng.integers(0, 20, (30, 2))
    segs = segs[segs[:, 0] != segs[:, 1]]
    lat = rng.random((300, 2))
    r = 0.03
    keep = np.ones(len(lat), bool)
    for a, b in segs:
        keep &= pattern2d.point_segment_distance(lat, V[a], V[b]) >= r
    keep &= np.min(np.linalg.norm(lat[:, None] - V[None], axis=2), axis=1) >= r
    assert np.array_equal(_clear_of(lat, np.ones(len(lat), bool), V, segs, r), keep)
    assert 0 < keep.sum() < len(lat)


def test_stretch_analysis_matches_the_eigendecomposition():
    rng = np.random.default_rng(4)
    uv = rng.random((40, 2))
    x = np.c_[uv * rng.uniform(0.9, 1.05, (40, 2)), rng.random(40) * 0.01]
    T = np.array([rng.choice(40, 3, replace=False) for _ in range(200)])
    ratio, vperp = stretch_analysis(uv, x, T)
    C = metric_tensors(uv, x, T)
    w, vec = np.linalg.eigh(C)
    assert np.allclose(ratio, 1.0 - np.sqrt(np.clip(w[:, 0], 0.0, None)), atol=1e-12)
    # v⊥ is the eigenvector of the larger eigenvalue, with the sign LAPACK gives it
    assert np.allclose(np.einsum("mij,mj->mi", C, vperp), w[:, 1:] * vperp, atol=1e-10)
    assert np.allclose(vperp, np.stack([-vec[:, 1, 0], vec[:, 0, 0]], axis=1), atol=1e-9)


def test_stretch_analysis_calls_a_sliver_of_zero_area_uncompressed():
    """The collinear corners of test_locate_passes_over_a_triangle_of_zero_area: no division
    by zero (it stopped crumple_tear's geometric layer at frame 172), ratio 0."""
    uv = np.array([[0.08112370456802546, 0.060760348523272195], [0.08076532458756513, 0.056526750285840935],
                   [0.08075006562647731, 0.05634649381425045], [0.0, 0.0], [0.2, 0.0], [0.0, 0.2]])
    x = np.c_[uv * 0.9, np.zeros(6)]
    ratio, vperp = stretch_analysis(uv, x, np.array([[0, 1, 2], [3, 4, 5]]))
    assert ratio[0] == 0.0 and abs(ratio[1] - 0.1) < 1e-12
    assert np.allclose(np.linalg.norm(vperp, axis=1), 1.0)


def test_isometric_projection_is_the_sparse_least_squares_it_describes():
    rng = np.random.default_rng(5)
    V, F = random_mesh(rng, 25)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    X0 = np.c_[V, np.zeros(len(V))] * 0.1
    rest = np.linalg.norm(X0[E[:, 1]] - X0[E[:, 0]], axis=1)
    X = X0 + rng.normal(size=X0.shape) * 1e-3
    fixed = np.zeros(len(V), bool)
    fixed[:3] = True
    mu = 1e-2
    Y = IsometricProjection(E, rest, len(V), mu).project(X, fixed, iterations=1, tol=0.0)
    # One round by hand: t_e = l̄ d/|d|, then min Σ‖D y − t‖² + μ‖y − x‖² over the free rows.
    D = sp.csr_matrix((np.tile([-1.0, 1.0], len(E)), (np.repeat(np.arange(len(E)), 2), E.ravel())),
                      shape=(len(E), len(V))).toarray()
    d = D @ X
    t = d * (rest / np.linalg.norm(d, axis=1))[:, None]
    free = ~fixed
    A = D[:, free].T @ D[:, free] + mu * np.eye(free.sum())
    b = D[:, free].T @ (t - D[:, fixed] @ X[fixed]) + mu * X[free]
    want = X.copy()
    want[free] = np.linalg.solve(A, b)
    assert np.allclose(Y, want, atol=1e-12) and np.array_equal(Y[fixed], X[fixed])


def test_isometric_projection_keeps_a_factor_per_fixed_set():
    """Alternating fixed sets (a frame whose contact keeps vertices back projects with
    two) reuse their factors: the same bits as a projection made fresh each time."""
    rng = np.random.default_rng(6)
    V, F = random_mesh(rng, 25)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    X0 = np.c_[V, np.zeros(len(V))] * 0.1
    rest = np.linalg.norm(X0[E[:, 1]] - X0[E[:, 0]], axis=1)
    masks = [np.zeros(len(V), bool) for _ in range(6)]
    for k, m in enumerate(masks):
        m[:3 + k] = True
    iso = IsometricProjection(E, rest, len(V))
    for m in masks[:2] * 3 + masks:
        X = X0 + rng.normal(size=X0.shape) * 1e-3
        assert np.array_equal(iso.project(X, m, tol=0.0), IsometricProjection(E, rest, len(V)).project(X, m, tol=0.0))
    assert len(iso._factors) == IsometricProjection.FACTORS_KEPT


def test_a_structure_snapshot_shares_nothing_an_edit_changes():
    sg = Structure.initial(rectangle(0.1, 0.1), 40.0, 0.0)
    b = [int(v) for v in np.nonzero(sg.flags & BOUNDARY)[0][:4]]
    sg.curved.append(CurvedRegion([(b[0], b[1]), (b[2], b[3])], -1, 7))
    sg.sharp.add((b[0], b[2]))
    snap = copy.deepcopy(sg)
    sg.curved[0].rulings.pop()
    sg.curved[0].settle[0] = 5
    sg.flags[b[0]] = 0
    sg.flat_tris[0] = sg.flat_tris[1]
    sg.sharp.clear()
    sg.x[:] = 1.0
    assert snap.curved[0].rulings == [(b[0], b[1]), (b[2], b[3])] and snap.curved[0].settle == [0, 0]
    assert snap.flags[b[0]] & BOUNDARY and (b[0], b[2]) in snap.sharp and not np.any(snap.x == 1.0)
    assert not np.array_equal(snap.flat_tris[0], snap.flat_tris[1])
    assert snap.loop is sg.loop                      # outlines are replaced, never edited: shared
    sg.restore(snap)
    assert sg.curved[0].rulings == [(b[0], b[1]), (b[2], b[3])]


def test_a_snapshot_keeps_every_field_of_a_curved_region():
    """A restore puts back the junction counters too: were ``young`` left out of the
    snapshot copy, every failed remesh attempt's restore would reset it and the
    young-ruling rule of junctions.py would lapse."""
    import dataclasses
    sg = Structure.initial(rectangle(0.1, 0.1), 30.0, 0.0)
    b = [int(v) for v in np.nonzero(sg.flags & BOUNDARY)[0][:4]]
    c = CurvedRegion([(b[0], b[1]), (b[2], b[3])], -1, 7, [3, 4], [11, 12], [1, 2], [2, 1])
    sg.curved.append(c)
    snap = copy.deepcopy(sg)
    c.settle[0], c.blocked[1], c.swings[0], c.young[1] = 0, -1, 9, 0   # edits after the snapshot:
    c.rulings.append((b[1], b[2]))                                     # its lists are its own
    sg.restore(snap)
    back = sg.curved[0]
    assert dataclasses.asdict(back) == dataclasses.asdict(
        CurvedRegion([(b[0], b[1]), (b[2], b[3])], -1, 7, [3, 4], [11, 12], [1, 2], [2, 1]))


def test_region_faces_memo_is_what_a_fresh_computation_gives_across_edits():
    """The faces between two rulings are memoised while the boundary stays; an edit
    elsewhere keeps them, a new boundary vertex between the rulings' ends replaces them."""
    sg = Structure.initial(rectangle(0.1, 0.1), 30.0, 0.0)
    rulings = []
    for x in (0.04, 0.05, 0.06):
        a = sg.add_vertex(np.array([x, 0.0]), np.array([x, 0.0, 0.0]), BOUNDARY)
        b = sg.add_vertex(np.array([x, 0.1]), np.array([x, 0.1, 0.0]), BOUNDARY)
        rulings.append((a, b))
    c = sg.new_curved(rulings)

    def fresh():
        return [f for f in (sg._face_between(a0, b0, a1, b1)
                            for (a0, b0), (a1, b1) in zip(c.rulings[:-1], c.rulings[1:])) if f is not None]

    first = sg.region_faces(c)
    assert first == fresh() and len(first) == 2 and all(len(f) == 4 for f in first)
    sg.add_vertex(np.array([0.02, 0.05]), np.array([0.02, 0.05, 0.0]), 2)   # an interior vertex elsewhere
    again = sg.region_faces(c)
    assert again == first and all(a is b for a, b in zip(again, first))      # reused, not recomputed
    v = sg.add_vertex(np.array([0.045, 0.0]), np.array([0.045, 0.0, 0.0]), BOUNDARY)  # between two ends
    faces = sg.region_faces(c)
    assert faces == fresh() and v in faces[0] and len(faces[0]) == 5
    snap = copy.deepcopy(sg)
    assert snap.region_faces(snap.curved[0]) == faces


def test_the_numba_topology_is_the_dictionary_one():
    """build_topology's numba tables (edges, hinges and boundary half-edges in half-edge
    order, loops, neighbours) equal the dictionary path's on a flat, a crumpled and a
    torn S_P; a mesh repeating a directed edge takes the dictionary path."""
    from paper_ros.run.core_run import run_scenario
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    from paper_ros.geometry.topology import _build_topology_dict, build_topology

    meshes = [Sheet.rectangle(0.2, 0.15, SheetConfig(geometric=False)).mesh,
              run_scenario("config/scenarios/first_sharp_feature.yaml", frames=60)[0].mesh]
    torn, _ = run_scenario("config/scenarios/tear_equidistant.yaml")
    assert len(torn.mesh.topo.boundary_loops) == 2            # two pieces
    meshes.append(torn.mesh)
    for m in meshes:
        a, b = build_topology(m.F, len(m.P)), _build_topology_dict(m.F, len(m.P))
        for name in ("edges", "hinges", "boundary_edges", "is_boundary"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
            assert getattr(a, name).dtype == getattr(b, name).dtype
        assert len(a.boundary_loops) == len(b.boundary_loops)
        assert all(np.array_equal(p, q) for p, q in zip(a.boundary_loops, b.boundary_loops))
        assert len(a.neighbours) == len(b.neighbours) == len(m.P)
        assert all(np.array_equal(a.neighbours[v], b.neighbours[v]) for v in range(len(m.P)))
    F = np.array([[0, 1, 2], [0, 1, 3]])                       # 0→1 twice: not consistently oriented
    t = build_topology(F, 4)
    assert t.hinges.shape == (0, 4) and isinstance(t.neighbours, list)


def _admissible_reference(sg, c, new):
    """ruling_update._admissible in numpy, the oracle of its numba kernel."""
    from paper_ros.geometry.pattern2d import point_segment_distance, segments_cross
    from paper_ros.sheet.geometric.ruling_update import _pt
    from paper_ros.sheet.geometric.structure import edge_key
    from paper_ros.sheet.geometric.tear_remesh import crosses_slit

    others = set()
    k_c = next(k for k, o in enumerate(sg.curved) if o is c)
    for k, f in sg.curved_faces():
        if k != k_c:
            others |= {edge_key(f[i - 1], f[i]) for i in range(len(f))}
    others |= sg.creases | sg.sharp
    seg = np.array(sorted(others), np.int64).reshape(-1, 2)
    ids = [tuple(v if isinstance(v, (int, np.integer)) else -1 for v in r) for r in new]
    pts = [(_pt(sg, a), _pt(sg, b)) for a, b in new]
    for i, ((pa, pb), r) in enumerate(zip(pts, ids)):
        if crosses_slit(sg, pa, pb):
            return False
        if len(seg):
            keep = ~np.isin(seg, [v for v in r if v >= 0]).any(axis=1)
            if segments_cross(pa, pb, sg.uv[seg[keep, 0]], sg.uv[seg[keep, 1]]).any():
                return False
        for qa, qb in pts[i + 1:]:
            if segments_cross(pa, pb, qa[None], qb[None])[0]:
                return False
    obs = sg.interior_obstacles()
    for (pa, pb), r in zip(pts, ids):
        o = [v for v in obs if v not in r]
        if o and np.min(point_segment_distance(sg.uv[o], pa, pb)) < 1e-4:
            return False
    return True


def test_ruling_admissibility_in_numba_is_the_numpy_test():
    """_admissible (one numba call) answers as the numpy version did, on a crumpled and a
    torn S_G, for its own rulings, rulings moved a little, and random chords mixing S_G
    vertices and new points; both answers occur."""
    from paper_ros.sheet.geometric.ruling_update import _admissible

    rng = np.random.default_rng(3)
    answers = []
    for name, frames in (("progressive_crumple", 250), ("crumple_tear", 200)):
        sheet = _session(name, frames)
        layers = [sheet.layer] if sheet.parts is None else [p.layer for p in sheet.parts]
        for layer in layers:
            sg = layer.sg
            for c in sg.curved:
                trials = [list(c.rulings)]
                for _ in range(6):
                    moved = []
                    for a, b in c.rulings:
                        a = sg.uv[a] + rng.normal(0, 2e-3, 2) if rng.random() < 0.5 else a
                        b = sg.uv[b] + rng.normal(0, 2e-3, 2) if rng.random() < 0.5 else b
                        moved.append((a, b))
                    trials.append(moved)
                    v = rng.integers(0, sg.n, 4).tolist()
                    trials.append([(v[0], v[1]), (sg.uv[v[2]] + rng.normal(0, 1e-2, 2), v[3])])
                for new in trials:
                    got, want = _admissible(sg, c, new), _admissible_reference(sg, c, new)
                    assert got == want
                    answers.append(got)
    assert any(answers) and not all(answers)


def _contains_reference(poly, point, tol):
    """outline.contains in numpy, the oracle of its numba kernel."""
    p = np.asarray(point, dtype=float)
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    if np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)) <= tol:
        return True
    crosses = (a[:, 1] > p[1]) != (b[:, 1] > p[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (p[1] - a[:, 1]) * ab[:, 0] / ab[:, 1]
    return bool(np.count_nonzero(crosses & (p[0] < x_at)) % 2 == 1)


def test_point_in_outline_in_numba_is_the_numpy_test():
    """outline.contains (numba) answers as the numpy version on a notched outline and a
    torn piece's, for points inside, outside, on the border and on its vertices, with
    negative, zero and positive tolerances."""
    from paper_ros.geometry.outline import contains

    rng = np.random.default_rng(5)
    notched = np.array([[0.0, 0.0], [0.14, 0.0], [0.14, 0.1], [0.052, 0.1], [0.05, 0.097], [0.048, 0.1],
                        [0.0, 0.1]])
    star = np.array([[np.cos(a) * r, np.sin(a) * r] for a, r in
                     zip(np.linspace(0, 2 * np.pi, 14, endpoint=False), [0.05, 0.02] * 7)])
    inside = 0
    for poly in (notched, star):
        pts = np.vstack([rng.uniform(poly.min(0) - 0.01, poly.max(0) + 0.01, (400, 2)), poly,
                         0.5 * (poly + np.roll(poly, -1, axis=0))])
        for p in pts:
            for tol in (-1e-9, 0.0, 1e-6, 2e-3):
                got = contains(poly, p, tol)
                assert got == _contains_reference(poly, p, tol), (p, tol)
                inside += got
    assert 0 < inside < 4 * 2 * 414


def _flat_edges_and_regions_reference(sg):
    """Structure.flat_edges and flat_regions as they were written with dictionaries."""
    from paper_ros.sheet.geometric.structure import edge_key

    half = {}
    for t, (i, j, k) in enumerate(sg.flat_tris.tolist()):
        for a, b in ((i, j), (j, k), (k, i)):
            half[(a, b)] = t
    E = np.array([(a, b, t, half[(b, a)]) for (a, b), t in half.items() if a < b and (b, a) in half],
                 np.int64).reshape(-1, 4)
    parent = list(range(len(sg.flat_tris)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    cut = sg.sharp | sg.creases
    for a, b, t0, t1 in E.tolist():
        if edge_key(a, b) not in cut:
            parent[find(t0)] = find(t1)
    _, labels = np.unique([find(i) for i in range(len(parent))], return_inverse=True)
    return E, labels.astype(np.int64)


def test_flat_edges_and_regions_in_numba_are_the_dictionary_ones():
    """S_G's flat interior edges (half-edge order) and flat-region labels equal the
    dictionary/union-find versions on crumpled, creased and torn S_G, with and
    without sharp edges; some sheets have several flat regions."""

    several = 0
    for name, frames in (("progressive_crumple", 250), ("newspaper", 60), ("crumple_tear", 200),
                         ("first_sharp_feature", 120)):
        sheet = _session(name, frames)
        layers = [sheet.layer] if sheet.parts is None else [p.layer for p in sheet.parts]
        for layer in layers:
            sg = copy.deepcopy(layer.sg)                # edited below: the shared session stays as it is
            for sharp in (set(sg.sharp), set()):
                sg.sharp = sharp
                sg.touch()
                E, labels = _flat_edges_and_regions_reference(sg)
                assert np.array_equal(sg.flat_edges(), E)
                assert np.array_equal(sg.flat_regions(), labels)
                several += labels.max(initial=0) > 0
    assert several > 0


def test_vertex_face_pairs_in_numba_are_the_numpy_ones():
    """contact_pairs' vertex–face filter (inside the face, not in its plane) gives the
    pairs the numpy version gave, on a crumpled sheet touching itself."""
    from paper_ros.run.core_run import run_scenario
    from paper_ros.sheet.contact.proximity import find_contacts
    from paper_ros.sheet.contact.barrier import _face_pairs

    sheet, _ = run_scenario("config/scenarios/progressive_crumple.yaml", frames=300)
    X, F = sheet.X, sheet.mesh.F
    counts = []
    for radius in (sheet.cfg.contact_thickness, 3 * sheet.cfg.contact_thickness, 0.02):
        pairs, bary, side = find_contacts(X, X, F, radius, float(np.max(sheet.mesh.rest_length)))
        inside = np.all(bary > 1e-6, axis=1)
        a, b, c = X[F[pairs[:, 1], 0]], X[F[pairs[:, 1], 1]], X[F[pairs[:, 1], 2]]
        n = np.cross(b - a, c - a)
        d = np.abs(np.einsum("ij,ij->i", n, X[pairs[:, 0]] - a)) / np.maximum(np.linalg.norm(n, axis=1), 1e-300)
        inside &= d > 1e-3 * radius
        want = np.c_[F[pairs[inside, 1]], pairs[inside, 0]].astype(np.int64)
        got, sides = _face_pairs(X, F.astype(np.int64), pairs, bary, side.astype(float), 1e-3 * radius)
        assert np.array_equal(got, want) and np.array_equal(sides, side[inside])
        counts.append(len(got))
    assert counts[-1] > counts[0] and counts[-1] > 0 and np.count_nonzero(~inside) > 0


def test_a_retriangulation_with_nothing_edited_keeps_the_triangles_and_counts_as_one():
    """Structure.retriangulate asked again with the same input keeps the triangulation
    (the one a fresh triangulation gives) and bumps the version as a run does; a flip,
    a touch or a changed region makes it triangulate again."""
    from paper_ros.run.core_run import run_scenario

    sheet, _ = run_scenario("config/scenarios/progressive_crumple.yaml", frames=200)
    sg = sheet.layer.sg
    assert sg.curved
    sg.retriangulate()
    T, v = sg.flat_tris.copy(), sg.version
    sg.retriangulate()                                         # kept
    assert np.array_equal(sg.flat_tris, T) and sg.version == v + 2
    sg._tri_sig = None                                         # forced: a fresh triangulation
    sg.retriangulate()
    assert np.array_equal(sg.flat_tris, T)
    sg.flat_tris[[0, 1]] = sg.flat_tris[[1, 0]]                # edited in place (as a flip does) ...
    sg.touch_flat()                                            # ... and said so
    sg.retriangulate()
    assert np.array_equal(sg.flat_tris, T)
    c = max(sg.curved, key=lambda r: len(r.rulings))
    assert len(c.rulings) > 2
    c.rulings = c.rulings[1:]                                  # an edit nobody touched for
    sg.retriangulate()
    changed = sg.flat_tris.copy()
    assert len(changed) > len(T)                               # it ran: the dropped face is flat now
    sg._tri_sig = None
    sg.retriangulate()
    assert np.array_equal(sg.flat_tris, changed)


def test_the_projection_factor_is_the_edge_operators_normal_matrix():
    """graph_ldl's L D Lᵀ, in its minimum-degree order, is (DᵀD + μI) over the free
    vertices, D the edge-difference operator (scipy's product); its solve is that
    matrix's, for three right-hand sides; and L has far fewer entries than the dense
    Cholesky it replaces."""
    import scipy.sparse as sp

    from paper_ros.sheet.config import SheetConfig
    from paper_ros.linalg.graph_ldl import GraphFactor
    from paper_ros.sheet.sheet import Sheet

    m = Sheet.rectangle(0.1, 0.07, SheetConfig(geometric=False)).mesh
    E, n = m.edges.astype(np.int64), len(m.P)
    D = sp.csr_matrix((np.tile([-1.0, 1.0], len(E)), (np.repeat(np.arange(len(E)), 2), E.ravel())), shape=(len(E), n))
    fixed = np.zeros(n, bool)
    fixed[[0, 5, n - 1]] = True
    free = np.nonzero(~fixed)[0]
    mu = 1e-2
    A = (D.T @ D).toarray()[np.ix_(free, free)] + mu * np.eye(len(free))
    fac = GraphFactor(E, n, free, mu)
    k = len(free)
    L = np.eye(k)
    for j in range(k):
        L[fac.Li[fac.Lp[j]:fac.Lp[j + 1]], j] = fac.Lx[fac.Lp[j]:fac.Lp[j + 1]]
    P = A[np.ix_(fac.order, fac.order)]
    assert np.allclose(L @ np.diag(fac.D) @ L.T, P, rtol=0, atol=1e-12)
    b = np.random.default_rng(3).normal(size=(k, 3))
    assert np.allclose(fac.solve(b), np.linalg.solve(A, b), rtol=0, atol=1e-10)
    assert fac.Lp[-1] < 0.25 * k * (k - 1) / 2


def test_ruling_alignment_distances_and_orientation_are_numpys():
    """ruling_update._dist gives np.linalg.norm's bits on pattern points, and
    _orient_family flips the normals the Python loop flipped."""
    from paper_ros.sheet.geometric.ruling_update import _dist, _orient_family

    rng = np.random.default_rng(11)
    P, Q = rng.uniform(-0.2, 0.2, (20000, 2)), rng.uniform(-0.2, 0.2, (20000, 2))
    assert all(_dist(p, q) == np.linalg.norm(p - q) for p, q in zip(P, Q))
    N = rng.normal(size=(40, 3))
    want = N.copy()
    for i in range(1, len(want)):
        if want[i] @ want[i - 1] < 0:
            want[i] = -want[i]
    got = N.copy()
    _orient_family(got)
    assert np.array_equal(got, want) and not np.array_equal(got, N)


def test_curved_faces_are_the_python_formulation_of_the_boundary_chains():
    """Structure._face_between in one numba call: the polygon between two
    rulings as the Python formulation built it from boundary_chain (the arc holding neither
    avoided vertex, else the shorter; consecutive repeats dropped; reversed when
    clockwise), on every ruling pair of a bent, flattened and torn sheet and on random
    quadruples of its boundary vertices."""

    from paper_ros.run.core_run import run_scenario
    from paper_ros.geometry.pattern2d import polygon_area

    def reference(sg, a0, b0, a1, b1):
        side_a = [a0] if a0 == a1 else [a0] + sg.boundary_chain(a0, a1, (b0, b1)) + [a1]
        side_b = [b1] if b0 == b1 else [b1] + sg.boundary_chain(b1, b0, (a0, a1)) + [b0]
        poly = side_a + side_b
        poly = [v for i, v in enumerate(poly) if v != poly[i - 1]] if len(poly) > 1 else poly
        if len(poly) < 3:
            return None
        return poly[::-1] if polygon_area(sg.uv[poly]) < 0 else poly

    rng = np.random.default_rng(4)
    seen = {"rulings": 0, "random": 0, "degenerate": 0}

    def on_frame(k, sheet, report):
        for layer in [sheet.layer] if sheet.parts is None else [p.layer for p in sheet.parts]:
            check(k, layer.sg)

    def check(k, sg):
        quads = [(a0, b0, a1, b1) for c in sg.curved for (a0, b0), (a1, b1) in zip(c.rulings[:-1], c.rulings[1:])]
        seen["rulings"] += len(quads)
        ids = sg.boundary_ids()
        for _ in range(8):
            quads.append(tuple(int(v) for v in rng.choice(ids, 4)))
            seen["random"] += 1
        for q in quads:
            got = sg._face_between(*q)
            assert got == reference(sg, *q), (k, q)
            seen["degenerate"] += got is None

    run_scenario(REPO / "config" / "scenarios" / "tear_junction.yaml", frames=139,
                 on_frame=on_frame)
    assert seen["rulings"] > 200 and seen["degenerate"] > 0, seen


def test_densify_is_skipped_only_where_it_finds_no_gap():
    """update_rulings asks _densify only when _gap_may_exceed says a border gap may be
    over 1.6 spacings: whenever it says no, every gap (measured as _densify measures it)
    is under the limit and _densify changes nothing; both answers occur. On crumpled and
    torn S_G, with their own rulings and with inner rulings dropped (wider gaps)."""
    from paper_ros.sheet.geometric.ruling_update import _densify, _gap_may_exceed

    rng = np.random.default_rng(5)
    answers = []
    for name, frames in (("progressive_crumple", 250), ("crumple_tear", 200)):
        sheet = _session(name, frames)
        for piece in [sheet] if sheet.parts is None else sheet.parts:
            layer = piece.layer
            spacing = 1.0 / layer.cfg.rho_bound
            surf = SurfaceMap.of(piece.mesh, piece.X, piece.V, layer.sg.loop)
            for k in range(len(layer.sg.curved)):
                for drop in (0, 1, 2):
                    sg = copy.deepcopy(layer.sg)
                    c = sg.curved[k]
                    for _ in range(min(drop, len(c.rulings) - 2)):
                        c.rulings.pop(int(rng.integers(1, len(c.rulings) - 1)))
                    may = _gap_may_exceed(sg, c, 1.6 * spacing)
                    answers.append(may)
                    assert may or _max_gap_reference(sg, c) <= 1.6 * spacing
                    if not may:
                        before = (list(c.rulings), sg.n, sg.version)
                        assert not _densify(sg, surf, c, spacing)
                        assert (list(c.rulings), sg.n, sg.version) == before
    assert any(answers) and not all(answers)


def _max_gap_reference(sg, c) -> float:
    """_densify's own measure of the border gaps, pair by pair."""
    big = 0.0
    for (a0, b0), (a1, b1) in zip(c.rulings, c.rulings[1:]):
        gap_b = sg.loop.arc(*sorted((sg.s[b0], sg.s[b1]), key=float)) if b0 != b1 else 0.0
        gap_b = min(gap_b, sg.loop.perimeter - gap_b)
        gap_a = 0.0
        if c.apex < 0 and a0 != a1:
            gap_a = sg.loop.arc(sg.s[a0], sg.s[a1])
            gap_a = min(gap_a, sg.loop.perimeter - gap_a)
        big = max(big, gap_a, gap_b)
    return big


def _flip_edges_reference(sg, labels, eps_c, max_flips=64) -> int:
    """flip_edges as it was written in numpy and Python before _first_flip."""
    import math

    from paper_ros.sheet.geometric.compression import edge_compression
    from paper_ros.sheet.geometric.structure import edge_key

    def compression_of(a, b):
        u0, u1 = sg.uv[b, 0] - sg.uv[a, 0], sg.uv[b, 1] - sg.uv[a, 1]
        x0, x1, x2 = sg.x[b, 0] - sg.x[a, 0], sg.x[b, 1] - sg.x[a, 1], sg.x[b, 2] - sg.x[a, 2]
        rest = math.sqrt(u0 * u0 + u1 * u1)
        return (rest - math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)) / rest

    def orient(a, b, c):
        u, v = sg.uv[b] - sg.uv[a], sg.uv[c] - sg.uv[a]
        return float(np.sign(u[0] * v[1] - u[1] * v[0]))

    def ccw(tri):
        a, b, c = (sg.uv[i] for i in tri)
        d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if abs(d) < 1e-12:
            return None
        return tri if d > 0 else (tri[0], tri[2], tri[1])

    flips = 0
    locked = sg.sharp | sg.creases
    for _ in range(max_flips):
        E, T = sg.flat_edges(), sg.flat_tris
        done = False
        hot = edge_compression(sg.uv, sg.x, E[:, 0], E[:, 1]) > eps_c if len(E) else np.zeros(0, bool)
        for a, b, t0, t1 in E[hot].tolist():
            if labels[t0] != labels[t1] or edge_key(a, b) in locked:
                continue
            c = next(v for v in T[t0].tolist() if v not in (a, b))
            d = next(v for v in T[t1].tolist() if v not in (a, b))
            if compression_of(c, d) > eps_c or orient(c, d, a) * orient(c, d, b) >= 0:
                continue
            n0, n1 = ccw((c, d, a)), ccw((d, c, b))
            if n0 is None or n1 is None:
                continue
            T[t0], T[t1] = n0, n1
            sg.touch_flat()
            flips += 1
            done = True
            break
        if not done:
            break
    return flips


def test_edge_flips_in_numba_are_the_python_rule():
    """flip_edges (_first_flip in numba) flips the same edges, into the same triangles, as
    the Python rule it replaced, on crumpled and torn S_G with their 3D positions
    squeezed and stretched in random directions (many edges compressed); flips occur."""
    from paper_ros.sheet.geometric.compression import flip_edges

    rng = np.random.default_rng(11)
    flipped = 0
    for name, frames in (("progressive_crumple", 250), ("crumple_tear", 200), ("free_play", 120)):
        sheet = _session(name, frames)
        for piece in [sheet] if sheet.parts is None else sheet.parts:
            for trial in range(8):
                a, b = copy.deepcopy(piece.layer.sg), copy.deepcopy(piece.layer.sg)
                if trial:
                    squeeze = np.diag(np.r_[rng.uniform(0.9, 1.02, 2), 1.0])
                    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
                    a.x = b.x = (a.x - a.x.mean(axis=0)) @ (rot @ squeeze @ rot.T).T
                    b.x = a.x.copy()
                labels = a.flat_regions()
                eps = float(rng.choice([1e-3, 5e-3, 2e-2]))
                n = flip_edges(a, labels, eps)
                assert n == _flip_edges_reference(b, labels.copy(), eps)
                assert np.array_equal(a.flat_tris, b.flat_tris) and a.version == b.version
                flipped += n
    assert flipped > 0


def test_ruling_alignment_measures_in_numba_are_the_numpy_ones():
    """_aligned_within and _extent give numpy's answers (the threshold test bit for bit
    on both sides of tol, the extent exactly) on random rulings, apices and directions."""
    from paper_ros.sheet.geometric.ruling_update import _aligned_within, _extent

    rng = np.random.default_rng(8)
    answers = []
    for trial in range(300):
        uv = rng.uniform(0.0, 0.2, (30, 2))
        r = rng.integers(0, 30, (int(rng.integers(1, 12)), 2))
        direction = trial % 2 == 0
        val = rng.normal(size=2) if direction else rng.uniform(-0.5, 0.7, 2)
        if direction:
            val /= np.linalg.norm(val)
        pa, pb = uv[r[:, 0]], uv[r[:, 1]]
        d = pb - pa
        L = np.linalg.norm(d, axis=1)
        mid = 0.5 * (pa + pb)
        target = np.broadcast_to(val, mid.shape) if direction else mid - val
        target = target / np.maximum(np.linalg.norm(target, axis=1, keepdims=True), 1e-300)
        shift = 0.5 * L * (np.abs(d[:, 0] * target[:, 1] - d[:, 1] * target[:, 0]) / np.maximum(L, 1e-300))
        for tol in (float(np.max(shift)), float(np.nextafter(np.max(shift), np.inf)), float(np.median(shift))):
            want = bool(np.all(shift < tol))
            assert _aligned_within(uv, r, val, direction, tol) == want
            answers.append(want)
        mids = rng.normal(size=(int(rng.integers(1, 20)), 3)) * 0.05
        assert _extent(mids) == float(np.max(np.linalg.norm(mids - mids.mean(axis=0), axis=1))) + 1e-9
    assert any(answers) and not all(answers)


def _build_physical_reference(sg, rho_bound, rho_int):
    """build_physical's Python formulation, its oracle (per edge and per face in
    Python, the curved boundary edges from Structure's set): (P, F, face)."""
    import math

    from paper_ros.geometry.pattern2d import inside_triangles, locate
    from paper_ros.sheet.geometric.physical_builder import _split_at_points_on, lattice_for
    from paper_ros.sheet.geometric.structure import edge_key
    from paper_ros.sheet.geometric.structure_kernels import face_index, face_marks

    pts, segs, nxt = [sg.uv], [], sg.n
    faces = sg.curved_faces()
    b = {edge_key(*e) for e in sg.boundary_edges()}
    curved_b = {edge_key(f[i - 1], f[i]) for _, f in faces for i in range(len(f))} & b
    for a, c in sg.boundary_edges():
        length = float(np.mod(sg.s[c] - sg.s[a], sg.loop.perimeter))
        k = 1 if edge_key(a, c) in curved_b else max(1, int(np.ceil(length * rho_bound - 1e-9)))
        chain = [a]
        if k > 1:
            pts.append(sg.loop.point(sg.s[a] + length * np.arange(1, k) / k))
            chain += list(range(nxt, nxt + k - 1))
            nxt += k - 1
        segs += list(zip(chain, chain[1:] + [c]))
    seeds = np.zeros((0, 4))
    if faces:
        for _, f in faces:
            segs += [(f[i - 1], f[i]) for i in range(len(f))]
        seeds = face_marks(sg.uv, *face_index(faces))
        seeds[:, 2] = np.arange(1, len(faces) + 1)
        pts.append(seeds[np.array([len(f) > 3 for _, f in faces]), :2])
    segs += list(sg.creases | sg.sharp)
    lat = lattice_for(sg.loop, rho_int)
    if len(lat) and len(sg.flat_tris):
        tri, _ = locate(lat, sg.uv, sg.flat_tris)
        inside = inside_triangles(lat, sg.uv, sg.flat_tris[tri], 1e-9)
        seg_arr = np.array(sorted(set(segs)), np.int64)
        keep = _clear_of(np.ascontiguousarray(lat, float), inside.copy(), np.vstack(pts), seg_arr,
                         0.45 * math.sqrt(2.0 / (math.sqrt(3.0) * rho_int)))
        pts.append(lat[keep])
    P = np.vstack(pts)
    seg = np.array(sorted({edge_key(a, c) for a, c in segs}), np.int64)
    seg = _split_at_points_on(P, seg, 1e-9 * sg.loop.perimeter)
    data = {"vertices": P, "segments": np.unique(np.sort(seg, axis=1), axis=0)}
    if len(seeds):
        data["regions"] = seeds
    out = triangle.triangulate(data, "pYYQA" if len(seeds) else "pYYQ")
    F = _ccw_reference(P, np.asarray(out["triangles"], np.int64))
    face = (np.rint(np.asarray(out["triangle_attributes"]).ravel()).astype(np.int64) - 1 if len(seeds)
            else -np.ones(len(F), np.int64))
    return P, F, face


def _ccw_reference(uv, T):
    e1, e2 = uv[T[:, 1]] - uv[T[:, 0]], uv[T[:, 2]] - uv[T[:, 0]]
    cw = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    T = T.copy()
    T[cw] = T[cw][:, [0, 2, 1]]
    return T


def test_unique_pairs_and_ccw_in_numba_are_numpys():
    """unique_pairs is np.unique over rows (each row sorted first when asked) and
    ccw_triangles is the vectorised orientation swap, on random pairs and random triangles of
    both orientations (and empty input)."""
    from paper_ros.sheet.geometric.structure_kernels import ccw_triangles, unique_pairs

    rng = np.random.default_rng(12)
    for k in (0, 1, 5, 60, 400):
        pairs = rng.integers(0, 40, (k, 2))
        assert np.array_equal(unique_pairs(pairs), np.unique(pairs, axis=0).reshape(-1, 2))
        assert np.array_equal(unique_pairs(pairs, sort_rows=True),
                              np.unique(np.sort(pairs, axis=1), axis=0).reshape(-1, 2))
        uv, T = rng.random((30, 2)), rng.integers(0, 30, (k, 3))
        assert np.array_equal(ccw_triangles(uv, T), _ccw_reference(uv, T))
    assert (_ccw_reference(uv, T) != T).any()


def _transfer_reference(old_P, old_F, old_X, old_V, new_P, boundary_loop):
    """transfer's Python formulation, its oracle: a dict of rounded positions,
    then the Catmull–Rom per vertex in Python (numpy's norms and dot for the corner
    test), barycentric inside."""
    from paper_ros.geometry.pattern2d import OutlineLoop, inside_triangles, locate

    def corner(a, b, c):
        u, v = b - a, c - b
        nu, nv = np.linalg.norm(u), np.linalg.norm(v)
        return bool(nu > 0 and nv > 0 and u @ v < 0.999 * nu * nv)

    def cubic(s, knots, X, V, period, P):
        n = len(knots)
        k = int(np.searchsorted(knots, s, side="right") - 1) % n
        i0, i1, i2, i3 = (k - 1) % n, k, (k + 1) % n, (k + 2) % n
        s1, s2 = knots[i1], knots[i2]
        h = np.mod(s2 - s1, period) or period
        t = np.mod(s - s1, period) / h
        h0 = np.mod(s1 - knots[i0], period) or period
        h2 = np.mod(knots[i3] - s2, period) or period
        c1, c2 = corner(P[i0], P[i1], P[i2]), corner(P[i1], P[i2], P[i3])

        def interp(Y):
            m1 = (Y[i2] - Y[i1]) if c1 else (Y[i2] - Y[i0]) / (h0 + h) * h
            m2 = (Y[i2] - Y[i1]) if c2 else (Y[i3] - Y[i1]) / (h + h2) * h
            t2, t3 = t * t, t * t * t
            return ((2 * t3 - 3 * t2 + 1) * Y[i1] + (t3 - 2 * t2 + t) * m1
                    + (-2 * t3 + 3 * t2) * Y[i2] + (t3 - t2) * m2)
        return interp(X), interp(V)

    X, V = np.zeros((len(new_P), 3)), np.zeros((len(new_P), 3))
    key = {tuple(p): i for i, p in enumerate(np.round(old_P, 10).tolist())}
    match = np.array([key.get(tuple(p), -1) for p in np.round(new_P, 10).tolist()], np.int64)
    done = match >= 0
    X[done], V[done] = old_X[match[done]], old_V[match[done]]
    rest = np.nonzero(~done)[0]
    if not len(rest):
        return X, V
    bl = np.asarray(boundary_loop, np.int64)
    loop = OutlineLoop(old_P[bl])
    knots, Xb, Vb, Pb = loop.cum[:-1], old_X[bl], old_V[bl], old_P[bl]
    inner = []
    for i in rest:
        s, d = loop.param(new_P[i])
        if d < 1e-9:
            X[i], V[i] = cubic(s, knots, Xb, Vb, loop.perimeter, Pb)
        else:
            inner.append(i)
    inner = np.array(inner, np.int64)
    if len(inner):
        tri, w = locate(new_P[inner], old_P, old_F)
        X[inner] = np.einsum("kj,kjd->kd", w, old_X[old_F[tri]])
        V[inner] = np.einsum("kj,kjd->kd", w, old_V[old_F[tri]])
        for i in inner[~inside_triangles(new_P[inner], old_P, old_F[tri], -1e-9)]:
            X[i], V[i] = cubic(loop.param(new_P[i])[0], knots, Xb, Vb, loop.perimeter, Pb)
    return X, V


def _check_segment_arrays(sg):
    """Structure.segment_array and inner_segment_array (numba) are the sorted sets, and
    curved_faces (the faces made in one batch) are _face_between's one by one."""
    from paper_ros.sheet.geometric.structure import edge_key

    want = [(k, f) for k, c in enumerate(sg.curved) for (a0, b0), (a1, b1) in zip(c.rulings[:-1], c.rulings[1:])
            for f in [sg._face_between(a0, b0, a1, b1)] if f is not None]
    assert sg.curved_faces() == want
    segs = sg.segments()
    bnd = {edge_key(*e) for e in sg.boundary_edges()}
    assert np.array_equal(sg.segment_array(), np.array(sorted(segs), np.int64).reshape(-1, 2))
    assert np.array_equal(sg.inner_segment_array(), np.array(sorted(segs - bnd), np.int64).reshape(-1, 2))
    assert sg.segment_array().dtype == sg.inner_segment_array().dtype == np.int64


def test_s_p_rebuild_and_state_transfer_in_numba_are_the_python_formulation():
    """build_physical (boundary samples, chains and face edges in one numba call) and
    transfer (matching and Catmull–Rom in numba) give the Python formulation's S_P
    and state bit for bit, and S_G's segment rows are its sorted segment sets:
    every frame of a bent, flattened and torn sheet, the
    state carried from each S_P to the next frame's, and to an S_P sampled twice as
    densely (new vertices on the boundary, inside, and at old positions)."""

    from paper_ros.run.core_run import run_scenario
    from paper_ros.sheet.geometric.physical_builder import build_physical, transfer

    seen = {"frames": 0, "faces": 0, "carried": 0, "new": 0}
    last = {}

    def check(sheet):
        sg, cfg = sheet.layer.sg, sheet.layer.cfg
        _check_segment_arrays(sg)
        for rho_bound in (cfg.rho_bound, 2 * cfg.rho_bound):
            got = build_physical(sg, rho_bound, cfg.rho_int)
            P, F, face = _build_physical_reference(sg, rho_bound, cfg.rho_int)
            assert np.array_equal(got.P, P) and np.array_equal(got.F, F) and np.array_equal(got.face, face)
            seen["faces"] += int(face.max()) + 1
            mesh = sheet.mesh
            args = (mesh.P, mesh.F, sheet.X, sheet.V, got.P, mesh.topo.boundary_loops[0])
            for a, b in zip(transfer(*args), _transfer_reference(*args)):
                assert np.array_equal(a, b)
            seen["carried"] += 1
            seen["new"] += len(got.P) - len(np.intersect1d(np.round(got.P, 10).view(complex),
                                                                   np.round(mesh.P, 10).view(complex)))
        if "mesh" in last:                        # last frame's S_P carried to this one's
            old = last["mesh"]
            args = (old.P, old.F, last["X"], last["V"], sheet.mesh.P, old.topo.boundary_loops[0])
            for a, b in zip(transfer(*args), _transfer_reference(*args)):
                assert np.array_equal(a, b)
        last.update(mesh=sheet.mesh, X=sheet.X.copy(), V=sheet.V.copy())
        seen["frames"] += 1

    def on_frame(k, sheet, report):
        if sheet.parts is None:
            check(sheet)

    run_scenario(REPO / "config" / "scenarios" / "tear_junction.yaml", frames=139,
                 on_frame=on_frame)
    assert seen["frames"] > 100 and seen["faces"] > 100 and seen["new"] > 100, seen


def test_sharp_edges_enclosed_by_curved_faces_are_the_python_rule():
    """_drop_enclosed_sharp (one numba call, _enclosed) drops the same sharp edges as the
    Python rule it replaced (an edge of a curved face, or its midpoint inside one), on
    crumpled and torn S_G, with their sharp sets widened by random flat edges and face
    edges so that both kinds of drop and keeps occur."""
    from paper_ros.sheet.geometric.crumpling import _drop_enclosed_sharp
    from paper_ros.geometry.pattern2d import point_in_polygon
    from paper_ros.sheet.geometric.structure import edge_key

    def reference(sg):
        faces = [f for _, f in sg.curved_faces()]
        face_edges = {edge_key(f[i - 1], f[i]) for f in faces for i in range(len(f))}
        for e in list(sg.sharp):
            if e in face_edges or any(point_in_polygon(sg.uv[list(e)].mean(axis=0), sg.uv[f]) for f in faces):
                sg.sharp.discard(e)

    rng = np.random.default_rng(13)
    seen = {"dropped": 0, "kept": 0}
    for name, frames in (("progressive_crumple", 250), ("crumple_tear", 200)):
        sheet = _session(name, frames)
        for piece in [sheet] if sheet.parts is None else sheet.parts:
            sg = piece.layer.sg
            _check_segment_arrays(sg)
            faces = [f for _, f in sg.curved_faces()]
            pool = [edge_key(int(a), int(b)) for a, b in sg.flat_edges()[:, :2]]
            pool += [edge_key(f[i - 1], f[i]) for f in faces for i in range(len(f))]
            pool += [edge_key(*map(int, rng.choice(sg.n, 2, replace=False))) for _ in range(20)]
            for trial in range(6):
                a, b = copy.deepcopy(sg), copy.deepcopy(sg)
                extra = {pool[i] for i in rng.choice(len(pool), min(len(pool), 25), replace=False)}
                a.sharp |= extra
                b.sharp |= extra
                before = set(a.sharp)
                _drop_enclosed_sharp(a)
                reference(b)
                assert a.sharp == b.sharp and list(a.sharp) == list(b.sharp)
                seen["dropped"] += len(before - a.sharp)
                seen["kept"] += len(a.sharp)
    assert seen["dropped"] > 20 and seen["kept"] > 20, seen
