"""Tearing (Ch. 3): the cut, the criterion, fibre paths and whole tears on the physical layer."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from paper_ros.run.core_run import run_scenario
from paper_ros.sheet.tearing.fibers import FibreTexture, detail_path
from paper_ros.sheet.tearing.mesh_cut import MeshState, is_boundary_edge, cut, insert_path, pieces, split_triangle
from paper_ros.geometry.pattern2d import segments_cross
from paper_ros.sheet.tearing.tear_forces import cluster
from paper_ros.geometry.topology import build_topology
from tests.sound_shapes import grid
from paper_ros.sheet.tearing.torn_lips import nearest_on_polyline
from tests.tear_paths import lip_deviation, starts_off_the_candidates

SCENARIOS = REPO / "config" / "scenarios"
NOTCH = np.array([0.05, 0.097])


def square_mesh(n=6):
    P, F = grid(np.linspace(0, 0.1, n), np.linspace(0, 0.1, n))
    X = np.c_[P, np.zeros(len(P))]
    return MeshState.of(P, F, X, np.zeros_like(X))


def top_vertex(m, x):
    return int(np.nonzero((np.abs(m.P[:, 1] - 0.1) < 1e-12) & (np.abs(m.P[:, 0] - x) < 1e-12))[0][0])


def test_a_cut_makes_both_lips_boundary_and_keeps_the_tip_whole():
    m = square_mesh()
    chain, reached = insert_path(m, top_vertex(m, 0.04), np.array([0.043, 0.065]))
    assert not reached and len(chain) >= 2
    n_before = len(m.P)
    new = cut(m, chain)
    assert len(new) == len(chain) - 1                  # every path vertex but the tip is doubled
    topo = build_topology(m.F, len(m.P))
    bnd = {tuple(sorted(e)) for e in topo.boundary_edges.tolist()}
    lips = [(a, b) for a, b in zip(chain[:-1], chain[1:])]
    for a, b in lips:                                   # each path edge is now on the boundary ...
        assert tuple(sorted((a, b))) in bnd or any(tuple(sorted((x, b))) in bnd for x in new)
    assert len(topo.boundary_loops) == 1                # ... of one outline that runs round the slit
    assert np.allclose(m.P[new], m.P[m.orig[new]])     # the copies share their pattern point
    assert len(m.P) == n_before + len(new)
    assert len(set(pieces(m.F, len(m.P)).tolist())) == 1


def test_a_cut_across_the_sheet_leaves_two_pieces():
    m = square_mesh()
    chain, reached = insert_path(m, top_vertex(m, 0.04), np.array([0.045, -0.01]))
    assert reached                                      # it stops where it meets the bottom edge
    cut(m, chain)
    ids = pieces(m.F, len(m.P))
    assert len(set(ids.tolist())) == 2
    e1, e2 = m.P[m.F[:, 1]] - m.P[m.F[:, 0]], m.P[m.F[:, 2]] - m.P[m.F[:, 0]]
    total = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    assert total == pytest.approx(0.01)                 # nothing lost: the slit has no width


def _tip_just_past_a_vertex():
    """A slit from the top edge down to grid vertex g, then a last 0.25 mm step past g:
    the tip with its lip's vertex close behind (what a short last step leaves)."""
    m = square_mesh()
    chain, _ = insert_path(m, top_vertex(m, 0.04), np.array([0.04, 0.08]))
    assert np.allclose(m.P[chain[-1]], [0.04, 0.08])
    q = m.P[chain[-1]] + 2.5e-4 * np.array([0.6, -0.8])
    for t, tri in enumerate(m.F):
        w = np.linalg.solve(np.c_[m.P[tri[1]] - m.P[tri[0]], m.P[tri[2]] - m.P[tri[0]]], q - m.P[tri[0]])
        if w.min() > 0 and w.sum() < 1:
            tip = split_triangle(m, t, np.r_[1 - w.sum(), w])
            break
    cut(m, chain + [tip])
    return m, tip


def test_a_tip_just_past_a_vertex_tears_on_in_every_forward_direction():
    """The walk used to pass through the lip's vertex behind the tip when the ray left
    the first triangle near it: a step along the outline, refused, so the tip never moved."""
    ahead = np.array([0.6, -0.8])                     # the slit's last direction
    for deg in range(-85, 90, 5):                     # every way within 85° of straight on
        m, tip = _tip_just_past_a_vertex()
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        d = np.array([c * ahead[0] - s * ahead[1], s * ahead[0] + c * ahead[1]])
        chain, reached = insert_path(m, tip, m.P[tip] + 0.004 * d, snap=0.1)
        assert len(chain) >= 2 and not reached, deg
        assert not any(is_boundary_edge(m.F, a, b) for a, b in zip(chain[:-1], chain[1:])), deg
        end = m.P[chain[-1]]                          # it got where it was sent (within the snap)
        assert np.linalg.norm(end - (m.P[tip] + 0.004 * d)) < 0.1 * 0.02, deg


def test_cluster_splits_two_opposite_pulls_and_settles_fast():
    rng = np.random.default_rng(0)
    n = np.array([0.0, 0.0, 1.0])
    left = np.c_[-1 - rng.uniform(0, 0.3, 4), rng.uniform(-0.4, 0.4, 4), np.zeros(4)]
    right = np.c_[1 + rng.uniform(0, 0.3, 3), rng.uniform(-0.4, 0.4, 3), np.zeros(3)]
    forces = np.r_[left, right]
    L, R, b, it = cluster(forces, np.array([0.3, 1.0, 0.0]), n)        # a poor first guess of the tear direction
    assert set(np.nonzero(L)[0]) | set(np.nonzero(R)[0]) == set(range(7))
    groups = {frozenset(np.nonzero(L)[0]), frozenset(np.nonzero(R)[0])}
    assert groups == {frozenset(range(4)), frozenset(range(4, 7))}
    assert it <= 10
    Fl, Fr = forces[L].sum(0), forces[R].sum(0)
    bis = Fl / np.linalg.norm(Fl) + Fr / np.linalg.norm(Fr)
    assert abs(bis / np.linalg.norm(bis) @ b) == pytest.approx(1.0)


def test_the_pulls_on_a_tip_come_from_its_own_piece_within_the_radius():
    """pull_forces: a triangle pulls with its tensile traction towards the tip,
    A·S⁺·u / R, if its centroid lies within R and the sheet joins it to the tip
    inside the disc. Two pieces side by side (a cut along x = 0.05): the left one
    stretched along y, the right one along x; a tip on the left sees only y-pulls."""
    from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
    from paper_ros.sheet.tearing.tear_forces import pull_forces

    Pl, Fl = grid(np.linspace(0, 0.05, 6), np.linspace(0, 0.1, 11))
    Pr, Fr = grid(np.linspace(0.05, 0.1, 6), np.linspace(0, 0.1, 11))
    P, F = np.r_[Pl, Pr], np.r_[Fl, Fr + len(Pl)]
    mesh = PhysicalMesh.build(P, F, 0.08, 1e-4)
    X = np.c_[P, np.zeros(len(P))]
    X[:len(Pl), 1] *= 1.01                                   # left: 1 % along y
    X[len(Pl):, 0] = 0.05 + (X[len(Pl):, 0] - 0.05) * 1.01   # right: 1 % along x
    v = int(np.argmin(np.linalg.norm(P - [0.04, 0.05], axis=1)))
    tris, starts = mesh.incidence()
    mu, R = 1e3, 0.03
    pulls = pull_forces(X, mesh.P, mesh.F, mesh.G, mesh.area, mu, 0.0, tris, starts, v, R)
    c = P[F].mean(axis=1) - P[v]
    r = np.linalg.norm(c, axis=1)
    near = np.nonzero((r < R) & (np.arange(len(F)) < len(Fl)))[0]
    assert len(pulls) == len(near) < np.count_nonzero(r < R)   # the right piece's triangles do not pull
    assert np.abs(pulls[:, 0]).max() < 1e-12 * np.abs(pulls[:, 1]).max()
    S = mu * (1.01 ** 2 - 1.0)                                # 2μ·E_yy, E_yy = (1.01² − 1)/2
    expect = mesh.area[near] * S * np.abs(c[near, 1]) / r[near] / R
    assert np.sort(np.abs(pulls[:, 1])) == pytest.approx(np.sort(expect), rel=1e-9)
    assert pull_forces(X, mesh.P, mesh.F, mesh.G, mesh.area, mu, 0.0, tris, starts, v, 1e-9).shape == (0, 2)


def test_the_pulls_tear_along_their_bisector_on_the_side_of_the_tear():
    """pull_test: two clusters of pulls along the rays to A and to B; their opening
    cos(θ/2) (Eq. 3.4), and the tear goes away from both, along the bisector (Roman's
    hyperbola tangent), never back into its own slit; pulls that do not form two
    clusters, or pull straight across, open nothing."""
    from paper_ros.sheet.tearing.tear_forces import pull_test

    a, b = np.radians(125.0), np.radians(40.0)
    ua, ub = np.array([np.cos(a), np.sin(a)]), np.array([np.cos(b), np.sin(b)])
    pulls = np.array([3.0 * ua, 1.0 * ua, 0.5 * ua, 2.0 * ub, 0.2 * ub])
    want = -(ua + ub) / np.linalg.norm(ua + ub)
    opening, d, fl, fr, it = pull_test(pulls, np.array([0.0, -1.0]))
    assert d == pytest.approx(want, abs=1e-12) and it <= 10
    assert {round(np.linalg.norm(fl), 9), round(np.linalg.norm(fr), 9)} == {4.5, 2.2}
    assert opening == pytest.approx(np.cos(0.5 * (a - b)), rel=1e-12)
    assert pull_test(pulls, np.array([0.3, -1.0]) / np.hypot(0.3, 1.0))[1] == pytest.approx(want, abs=1e-12)
    assert pull_test(pulls, np.array([0.0, 1.0]))[1] == pytest.approx(-want, abs=1e-12)    # the tear's side
    t = np.array([0.6, -0.8])
    opening, d, *_ = pull_test(np.array([ua, 2.0 * ua]), t)                # one cluster only
    assert opening == 0.0 and np.array_equal(d, t)
    opening, d, *_ = pull_test(np.array([ua, -ua]), t)                     # straight across the tip
    assert opening == pytest.approx(0.0, abs=1e-12) and np.array_equal(d, t)


def test_detail_path_stays_in_its_band_and_is_reproducible():
    tex = FibreTexture([0, 0], [0.1, 0.1], 2.5e-4, 0.002, np.random.default_rng(4))
    a, b = np.array([0.02, 0.08]), np.array([0.05, 0.04])
    p = detail_path(tex, a, b, 0.5, 0.001)
    assert np.allclose(p[0], a) and np.allclose(p[-1], b)
    d = (b - a) / np.linalg.norm(b - a)
    lateral = np.abs((p - a) @ np.array([-d[1], d[0]]))
    assert lateral.max() < 0.003                               # within 3 mm of the coarse segment
    assert lateral.max() > 2.5e-4                              # and not a straight line: fibre details
    assert np.all(np.diff((p - a) @ d) > -1e-9)                # never backwards
    again = detail_path(FibreTexture([0, 0], [0.1, 0.1], 2.5e-4, 0.002, np.random.default_rng(4)), a, b, 0.5, 0.001)
    assert np.array_equal(p, again)
    other = detail_path(FibreTexture([0, 0], [0.1, 0.1], 2.5e-4, 0.002, np.random.default_rng(5)), a, b, 0.5, 0.001)
    assert not np.array_equal(p, other)


@pytest.fixture(scope="module")
def equidistant():
    return run_scenario(SCENARIOS / "tear_equidistant.yaml")


@pytest.fixture(scope="module")
def unequal():
    return run_scenario(SCENARIOS / "tear_unequal.yaml")


def test_equidistant_pull_tears_along_the_perpendicular_bisector(equidistant):
    sheet, reports = equidistant
    assert all(r.ok for r in reports)
    tear = sheet.tearing.tears[0]
    p = np.array(tear.pattern)
    assert np.allclose(p[0], NOTCH)                            # it starts at the notch, an inward corner
    assert p[-1][1] == pytest.approx(0.0, abs=1e-9) and not tear.active   # ... and runs to the far edge
    deviation = np.abs(p[:, 0] - 0.05)
    assert deviation.mean() <= 0.02 * 0.1                      # ≤ 2 % of the sheet's width
    ids = sheet.piece_ids()
    assert len(set(ids.tolist())) == 2
    # both pieces keep their pattern lengths (the tear released the strain)
    strain = np.abs(sheet.mesh.edge_strain(sheet.X))
    assert strain.mean() <= 0.01
    # torn length and sound input add up
    torn = sum(a.length for r in reports for a in r.tear_advances)
    assert torn == pytest.approx(sum(t.length for t in sheet.tearing.tears), rel=1e-9)


def test_unequal_pull_follows_the_bisector_of_the_pulling_points(unequal):
    """Roman's hyperbolae: the tangent bisects the directions to the two pulling
    points. Measured on the coarse path with chords over ±2 points (8 mm)."""
    sheet, _ = unequal
    A, B = np.array([0.03, 0.1]), np.array([0.09, 0.1])
    p = np.array(sheet.tearing.tears[0].pattern)
    assert len(p) > 10
    errs = []
    for k in range(2, len(p) - 2):
        tan = (p[k + 2] - p[k - 2]) / np.linalg.norm(p[k + 2] - p[k - 2])
        a, b = (p[k] - A) / np.linalg.norm(p[k] - A), (p[k] - B) / np.linalg.norm(p[k] - B)
        errs.append(np.degrees(np.arccos(np.clip(tan @ ((a + b) / np.linalg.norm(a + b)), -1, 1))))
    errs = np.array(errs)
    assert errs.max() <= 10.0, errs.round(1)                    # at every point
    # it curves towards the nearer point's side, as the hyperbola |SA| − |SB| = const does
    assert p[-1][0] < 0.05 - 0.005


def test_tears_never_cross(equidistant, unequal):
    for sheet, _ in (equidistant, unequal):
        segs = [(np.array(t.pattern[i]), np.array(t.pattern[i + 1])) for t in sheet.tearing.tears
                for i in range(len(t.pattern) - 1)]
        for i in range(len(segs)):
            for j in range(i + 2, len(segs)):
                a, b = segs[i]
                c, d = segs[j]
                if min(np.linalg.norm(x - y) for x in (a, b) for y in (c, d)) < 1e-9:
                    continue                                   # consecutive or branching at a point
                assert not segments_cross(a, b, c[None], d[None])[0]


def test_tears_start_only_at_candidate_points(equidistant, unequal):
    for sheet, _ in (equidistant, unequal):
        assert not starts_off_the_candidates(sheet, sheet.cfg.tear_gap)
    # (the check sees a tear that starts inside the sheet)
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    from paper_ros.sheet.tearing.tearing import Tear
    sheet = Sheet.rectangle(0.1, 0.1, SheetConfig(tearing=True, geometric=False))
    inside = [np.array([0.05, 0.05]), np.array([0.05, 0.04])]
    sheet.tearing.tears.append(Tear(0, [], inside))
    assert [b[0] for b in starts_off_the_candidates(sheet, sheet.cfg.tear_gap)] == [0]


def notch_scenario(tmp_path, handles: str, params: str = "") -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(f"""name: t
seed: 0
sheet:
  outline: [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.052, 0.1], [0.05, 0.097], [0.048, 0.1], [0.0, 0.1]]
  params: {{geometric: false, tearing: true{params}}}
rate: 60
interpolation: linear
handles:
{handles}
duration: 1.5
""")
    return p


PULL = """  - {id: a, pattern_point: [0.03, 0.1], keyframes: [{t: 0.0, position: [0.03, 0.1, 0.0005]}, {t: 1.5, position: [0.0, 0.1, 0.0005]}]}
  - {id: b, pattern_point: [0.07, 0.1], keyframes: [{t: 0.0, position: [0.07, 0.1, 0.0005]}, {t: 1.5, position: [0.1, 0.1, 0.0005]}]}"""


def test_a_compressed_sheet_never_tears(tmp_path):
    """Opposite edges pushed 15 % closer (it bends like cylinder_bend): the notch
    between them is squeezed, not pulled, and nothing tears."""
    rows = []
    for side, x0, x1 in (("l", 0.0, 0.0075), ("r", 0.1, 0.0925)):
        for k, y in enumerate((0.0, 0.05, 0.1)):
            rows.append(f"  - {{id: {side}{k}, pattern_point: [{x0}, {y}], keyframes: [{{t: 0.0, position: [{x0}, {y}, "
                        f"0.0005]}}, {{t: 1.5, position: [{x1}, {y}, 0.0005]}}]}}")
    sheet, reports = run_scenario(notch_scenario(tmp_path, "\n".join(rows)))
    assert all(r.ok for r in reports)
    assert sheet.X[:, 2].max() > 0.01                          # it did buckle
    assert sheet.tearing.tears == []
    notch = [t for t in sheet.tearing.tested if np.allclose(sheet.mesh.P[t.vertex], NOTCH)]
    assert notch and notch[0].E_r < notch[0].E_f


def test_griffith_threshold_and_speed(tmp_path):
    strong, _ = run_scenario(notch_scenario(tmp_path, PULL, ", tear_c: 1000000.0"))
    assert strong.tearing.tears == []                           # E_r never reaches E_f: no growth
    weak, reports = run_scenario(notch_scenario(tmp_path, PULL, ", tear_max_step: 0.02"))
    adv = [a for r in reports for a in r.tear_advances]
    assert adv                                                  # above the threshold: growth
    for a in adv:                                               # every step was a passing test
        assert a.test.E_r >= a.test.E_f
    # the step is V·E_r (mesh vertices are passed through within tear_snap of an edge)
    er = np.array([a.test.E_r for a in adv])
    ln = np.array([a.length for a in adv])
    V = weak.cfg.tear_speed
    short = V * er < weak.cfg.tear_max_step
    assert np.corrcoef(er[short], ln[short])[0, 1] > 0.8
    assert np.median(ln[short] / (V * er[short])) == pytest.approx(1.0, abs=0.25)


def test_tearing_is_deterministic(equidistant):
    sheet, _ = equidistant
    again, _ = run_scenario(SCENARIOS / "tear_equidistant.yaml")
    assert np.array_equal(sheet.X, again.X) and np.array_equal(sheet.mesh.F, again.mesh.F)
    assert all(np.array_equal(np.array(a.detail), np.array(b.detail))
               for a, b in zip(sheet.tearing.tears, again.tearing.tears))


def test_the_torn_lips_follow_the_detailed_path_as_the_masks_split_it(unequal):
    """Sec. 3.3.4 as geometry: the drawn (and published) mesh's lips lie on the detailed
    path, and each piece holds the fibres its mask gives it: where T_left is cut away
    the right piece is, and the other way round."""
    from paper_ros.geometry.pattern2d import locate_each
    from paper_ros.sheet.frame import snapshot
    from paper_ros.sheet.tearing.fibers import tear_masks

    sheet, reports = unequal
    frame = snapshot(sheet, reports[-1])
    drawn = frame.drawn()
    details = [t.detail for t in frame.tears]
    to_outline, to_path = lip_deviation(drawn.P, drawn.F, details, sheet.first_outline)
    assert to_outline <= 5e-4 and to_path <= 5e-4, (to_outline, to_path)
    straight = lip_deviation(frame.P, frame.F, details, sheet.first_outline)    # S_P's own lips: the coarse cut
    assert max(straight) > 5e-4, straight
    # The masks: a pixel of the band one lip's mask removes lies in the other piece.
    D = details[0]
    lo, hi, pixel = sheet.first_outline.min(axis=0), sheet.first_outline.max(axis=0), 2.5e-4
    left, right = tear_masks(D, lo, hi, pixel, 0.001)
    iu, iv = np.nonzero((left == 0) | (right == 0))
    q = lo + pixel * np.c_[iu, iv]
    far = nearest_on_polyline(D, q)[0] > 2.5e-4                 # off the path by more than the lips' tolerance
    q, cut_left = q[far], (left[iu, iv] == 0)[far]
    tri, w = locate_each(q, drawn.P, drawn.F.astype(np.int64))
    inside = w.min(axis=1) >= -1e-9
    assert inside.mean() > 0.95
    piece = drawn.piece_ids[tri]
    assert len(set(piece[inside & cut_left])) == 1 and len(set(piece[inside & ~cut_left])) == 1
    assert set(piece[inside & cut_left]) != set(piece[inside & ~cut_left])


def test_a_detailed_path_that_comes_back_over_itself_loses_the_loop():
    """Where one step's walk crosses the previous step's pixels (by the tip they share),
    the loop goes: the path stays simple and keeps both ends."""
    from paper_ros.geometry.pattern2d import segments_cross
    from paper_ros.sheet.tearing.fibers import extend_detail

    before = [np.array([0.0, 0.0]), np.array([1e-3, 0.0]), np.array([2e-3, 0.0])]
    step = np.array([[2e-3, 0.0], [2e-3, 5e-4], [1.5e-3, 5e-4], [1.5e-3, -5e-4], [1.5e-3, -2e-3]])
    path = np.array(extend_detail(before, step))
    assert np.array_equal(path[0], before[0]) and np.array_equal(path[-1], step[-1])
    assert len(path) < len(before) + len(step) - 1
    for i in range(len(path) - 1):
        later = np.arange(i + 2, len(path) - 1)
        assert not segments_cross(path[i], path[i + 1], path[later], path[later + 1]).any()
    back = extend_detail(before, np.array([[2e-3, 0.0], [2e-3, 1e-3], [1e-3, 0.0], [1e-3, -1e-3]]))
    assert np.allclose(back, [[0.0, 0.0], [1e-3, 0.0], [1e-3, -1e-3]])   # a point visited twice: its first visit


def test_the_tear_gap_is_checked():
    from paper_ros.sheet.config import SheetConfig

    SheetConfig.from_dict({"tearing": True})            # coupled with the geometric layer: allowed
    for bad in (0.0, -1e-4, 0.002):
        with pytest.raises(ValueError, match="tear_gap"):
            SheetConfig.from_dict({"tearing": True, "tear_gap": bad})
    for bad in (-1e-4, 0.002):
        with pytest.raises(ValueError, match="fiber_lip_tolerance"):
            SheetConfig.from_dict({"tearing": True, "fiber_lip_tolerance": bad})


def test_tension_of_a_triangle_stretched_along_one_axis_only():
    """s01 = 0 with s11 > s00: the first eigenvector formula vanishes (numba raised
    ZeroDivisionError there); the force on the far vertex is the pull along y."""
    from paper_ros.sheet.tearing.tear_forces import tension_forces

    P = np.array([[0.0, 0.0], [1e-2, 0.0], [0.0, 1e-2]])
    F = np.array([[0, 1, 2]], np.int32)
    Di = np.linalg.inv(np.stack([P[1] - P[0], P[2] - P[0]], axis=1))
    G = np.zeros((1, 3, 2))
    G[0, 1], G[0, 2], G[0, 0] = Di[0], Di[1], -Di[0] - Di[1]
    X = np.c_[P * [1.0, 1.01], np.zeros(3)]                  # 1 % along y, nothing along x
    f3, f2 = tension_forces(X, P, F, G, np.array([5e-5]), 1e3, 0.0, np.array([0], np.int64), 2)
    assert f2.shape == (1, 2) and abs(f2[0, 0]) < 1e-12 and f2[0, 1] < 0.0


def test_no_curvature_is_measured_across_a_tear():
    """The sound's curvature grid (Sec. 4.3.2) must not difference across a cut: the
    two lips move apart and a stencil spanning them would hear a step, not a bend."""
    from paper_ros.sound.events import CurvatureGrid
    from paper_ros.sound.surface import SoundSurface

    m = square_mesh(11)
    chain, reached = insert_path(m, top_vertex(m, 0.05), np.array([0.05, 0.03]))
    assert not reached
    cut(m, chain)
    F = np.asarray(m.F)
    X = np.c_[m.P, np.zeros(len(m.P))]
    # Lift everything on the right of the slit by its own rigid motion (a flap raised
    # along x = 0.05 above y = 0.03): each side stays planar.
    right = np.zeros(len(m.P), bool)
    cen = m.P[F].mean(axis=1)
    for t in np.nonzero((cen[:, 0] > 0.05) & (cen[:, 1] > 0.03))[0]:
        right[F[t]] = True
    right &= ~np.isin(np.arange(len(m.P)), [v for v in range(len(m.P)) if m.P[v, 0] < 0.05 - 1e-12])
    X[right, 2] += 0.004 * (m.P[right, 1] - 0.03) / 0.07
    s = SoundSurface(X, m.P, F, np.zeros(len(F), np.int64), np.zeros(len(F), np.int64))
    grid = CurvatureGrid(0.004)
    H, _ = grid.curvature(s)
    uv = grid.origin + grid.h * np.stack(np.meshgrid(np.arange(grid.shape[0]), np.arange(grid.shape[1]),
                                                     indexing="ij"), axis=-1)
    near = (np.abs(uv[..., 0] - 0.05) < grid.h) & (uv[..., 1] > 0.035)
    assert near.any() and not grid.valid[near].any(), "nodes whose stencil spans the slit have no H"
    far = grid.valid & (np.abs(uv[..., 0] - 0.05) > 1.5 * grid.h) & (uv[..., 1] > 0.045)
    assert far.any() and np.nanmax(np.abs(H[far])) < 1e-6, "each side on its own is flat"


def test_a_tear_the_load_has_left_does_not_hold_a_new_one_back():
    """max_tears bounds the tears propagating at once: a tear whose tip has not moved for
    IDLE_FRAMES frames stays (its tip is still a candidate) but no longer keeps a new tear
    from starting where the load now is — before, four stalled tears let crumple_tear
    overstretch on seeds 2 and 3 while inward corners passed the Griffith test 300-fold."""
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.tearing.tear_forces import TearTest
    from paper_ros.sheet.tearing.tearing import IDLE_FRAMES, Tear, Tearing

    cfg = SheetConfig(tearing=True, max_tears=1)
    t = Tearing(cfg, np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]), np.random.default_rng(0))
    old = Tear(0, [3], [np.zeros(2)], tip=3, moved=1)
    t.tears.append(old)
    new = TearTest(7, 100.0, 1.0, np.array([0.0, -1.0]), np.zeros(2), np.zeros(2), 1)

    def admitted():
        return [v for _, v, _, _ in t._admitted([new], set(), lambda: 0)]

    t.frame = 1 + IDLE_FRAMES
    assert t._propagating() == 1 and admitted() == []        # the old tear still counts
    t.frame = 2 + IDLE_FRAMES
    assert t._propagating() == 0 and admitted() == [7]       # idle: the new one may start
    assert old.active and old.tip == 3                       # ... and the old one is still a tear


def _edge_vertex_under_tension(n: int, ref_length: float) -> float:
    """E_r at the middle of the top edge of an n×n grid on a 10 cm sheet stretched 1 % along x."""
    from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
    from paper_ros.sheet.tearing.tear_forces import tear_tests

    P, F = grid(np.linspace(0, 0.1, n), np.linspace(0, 0.1, n))
    mesh = PhysicalMesh.build(P, F, 0.08, 1e-4)
    X = np.c_[P * [1.01, 1.0], np.zeros(len(P))]
    v = int(np.argmin(np.abs(P[:, 0] - 0.05) + np.abs(P[:, 1] - 0.1)))
    test, = tear_tests(mesh, X, np.array([v]), np.array([[0.0, -1.0]]), 1e4, 0.0, np.array([1.0]),
                       ref_length=ref_length)
    return test.E_r


def test_the_release_rate_of_a_tension_does_not_depend_on_the_triangles_size():
    """Nodal forces grow with the triangles (f = A·F·S·∇N ∝ the ring's size): the same
    1 % tension gives a 4× larger E_r on a grid 4× coarser. Read at one ring size
    (tear_ref_length), the two agree, so a coarse S_P triangle at a grip or a junction
    does not pass the Griffith test where a fine one under the same tension would not."""
    coarse, fine = _edge_vertex_under_tension(5, 0.0), _edge_vertex_under_tension(17, 0.0)
    assert coarse / fine == pytest.approx(4.0, rel=0.05)
    coarse, fine = _edge_vertex_under_tension(5, 0.009), _edge_vertex_under_tension(17, 0.009)
    assert coarse == pytest.approx(fine, rel=0.05) and coarse > 0.0
