"""The geometric layer S_G (Ch. 2): strip propagation and remeshing on
hand-built pattern configurations, and the thesis' set-ups run through the
sheet core with every S_G invariant checked each frame."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from conftest import REPO
from paper_ros.run.core_run import run_scenario, sheet_for
from paper_ros.io.scenario import load_scenario
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.geometric.crumpling import CrumpleParams, remesh_from
from paper_ros.geometry.pattern2d import locate
from paper_ros.sheet.geometric.strip_propagation import propagate
from paper_ros.sheet.sheet import Sheet
from paper_ros.sheet.geometric.structure import BOUNDARY, SINGULAR
from paper_ros.sheet.geometric.surface_map import SurfaceMap

SCENARIOS = REPO / "config" / "scenarios"
W = 0.10


# ------------------------------------------------------------------ helpers
def bent_sheet(radius=0.08) -> Sheet:
    """A 10 cm sheet wrapped isometrically on a cylinder whose rulings run along v."""
    s = Sheet.rectangle(W, W, SheetConfig(table=False))
    bend(s, radius)
    return s


def bend(s: Sheet, radius=0.08) -> None:
    P = s.mesh.P
    u = P[:, 0] - W / 2
    s.X = np.c_[W / 2 + radius * np.sin(u / radius), P[:, 1], radius * (1 - np.cos(u / radius))]
    s.layer.sg.x = s.X[:s.layer.sg.n].copy()


def rebuild(s: Sheet) -> None:
    s.layer.sg.retriangulate()
    s.apply_layout(s.layer.rebuild())
    bend(s)


def surface(s: Sheet) -> SurfaceMap:
    return SurfaceMap.of(s.mesh, s.X, s.V, s.layer.sg.loop)


def tri_at(sg, point) -> int:
    tri, w = locate(np.array([point], float), sg.uv, sg.flat_tris)
    assert w.min() > 0, "point not inside a flat triangle"
    return int(tri[0])


def params(cfg: SheetConfig) -> CrumpleParams:
    return CrumpleParams(cfg.eps_c, cfg.theta0, cfg.sigma, cfg.rho_bound, cfg.l_paper, theta_low=cfg.theta_low)


def add_rulings(sg, xs) -> None:
    """A curved region of parallel rulings from the bottom edge to the top edge at the given u."""
    rulings = []
    for x in xs:
        a = sg.add_vertex(np.array([x, 0.0]), np.array([x, 0.0, 0.0]), BOUNDARY)
        b = sg.add_vertex(np.array([x, W]), np.array([x, W, 0.0]), BOUNDARY)
        rulings.append((a, b))
    sg.new_curved(rulings)
    sg.retriangulate()


def facing(sg, tri, v) -> np.ndarray:
    """Unit pattern direction normal to the edge of ``tri`` opposite vertex v."""
    a, b = [int(x) for x in tri if x != v]
    e = sg.uv[b] - sg.uv[a]
    return np.array([-e[1], e[0]]) / np.linalg.norm(e)


def kinds(strip):
    return sorted(b.kind for b in strip.borders)


# --------------------------------------------------- strip propagation cases
def test_strip_through_the_same_region_reaches_the_boundary_on_both_sides():
    s = Sheet.rectangle(W, W)
    sg = s.layer.sg
    t = tri_at(sg, (0.05, 0.05))
    strip = propagate(sg, sg.flat_regions(), t, np.array([0.0, 1.0]))
    assert kinds(strip) == ["boundary", "boundary"]
    # One border on the bottom edge, one on the top edge.
    vs = [sg.uv[list(b.edge)][:, 1] for b in strip.borders]
    assert sorted(float(v.mean()) for v in vs) == [0.0, W]


def test_strip_meeting_a_curved_region_stops_at_its_border_ruling():
    s = Sheet.rectangle(W, W)
    sg = s.layer.sg
    add_rulings(sg, [0.07, 0.08, 0.09])
    t = tri_at(sg, (0.03, 0.05))
    strip = propagate(sg, sg.flat_regions(), t, np.array([1.0, 0.0]))
    assert kinds(strip) == ["boundary", "curved"]
    met = next(b for b in strip.borders if b.kind == "curved")
    assert np.allclose(sg.uv[list(met.edge)][:, 0], 0.07)


def test_strip_meeting_another_flat_region_stops_at_the_crease():
    s = Sheet.rectangle(W, W)
    s.add_crease([0.06, 0.0], [0.06, W], 0.3)
    sg = s.layer.sg
    t = tri_at(sg, (0.03, 0.05))
    strip = propagate(sg, sg.flat_regions(), t, np.array([1.0, 0.0]), lambda e: True)
    assert kinds(strip) == ["boundary", "flat"]
    met = next(b for b in strip.borders if b.kind == "flat")
    assert np.allclose(sg.uv[list(met.edge)][:, 0], 0.06)


def test_a_singular_vertex_opposite_the_most_transverse_edge_is_a_border():
    s = Sheet.rectangle(W, W)
    sg = s.layer.sg
    v = sg.add_vertex(np.array([0.05, 0.05]), np.array([0.05, 0.05, 0.0]), SINGULAR)
    sg.retriangulate()
    around = [t for t, tri in enumerate(sg.flat_tris) if v in tri]
    assert around
    for t in around:
        vperp = facing(sg, sg.flat_tris[t], v)                 # the opposite edge is fully transverse
        strip = propagate(sg, sg.flat_regions(), t, vperp)
        assert any(bd.kind == "singular" and bd.vertex == v for bd in strip.borders)


# -------------------------------------------------------- remeshing cases
def test_two_boundary_borders_give_parallel_rulings_along_v_perp():
    s = bent_sheet()
    sg, cfg = s.layer.sg, s.cfg
    t = tri_at(sg, (0.05, 0.05))
    case, borders, new = remesh_from(sg, surface(s), np.random.default_rng(0), params(cfg), t,
                                     np.array([0.0, 1.0]), 1.0 / cfg.rho_bound)
    assert case == "parallel" and borders == ("boundary", "boundary") and new == []
    (c,) = sg.curved
    assert len(c.rulings) >= 3
    for a, b in c.rulings:
        d = sg.uv[b] - sg.uv[a]
        assert abs(d[0]) / np.linalg.norm(d) < 0.03          # along v (snapping may tilt by ≤ 2 mm / 10 cm)
        assert {round(float(sg.uv[a, 1]), 9), round(float(sg.uv[b, 1]), 9)} == {0.0, W}


def test_a_boundary_and_a_singular_point_give_conical_rulings():
    s = bent_sheet()
    sg = s.layer.sg
    v = sg.add_vertex(np.array([0.05, 0.05]), np.array([0.05, 0.05, 0.0]), SINGULAR)
    rebuild(s)
    sg, cfg = s.layer.sg, s.cfg
    done = False
    for t, tri in enumerate(sg.flat_tris):
        if v not in tri:
            continue
        vperp = facing(sg, tri, v)
        trial = copy.deepcopy(sg)
        try:
            case, borders, new = remesh_from(trial, surface(s), np.random.default_rng(0), params(cfg), t,
                                             vperp, 1.0 / cfg.rho_bound)
        except Exception:
            continue
        assert case == "conical" and new == []
        (c,) = trial.curved
        assert c.apex == v and all(r[0] == v for r in c.rulings) and len(c.rulings) >= 2
        assert all(trial.flags[r[1]] & BOUNDARY for r in c.rulings)
        done = True
        break
    assert done, "no triangle around the singular point gave a conical region"


def test_two_singular_borders_give_a_degenerate_edge():
    s = bent_sheet()
    s.add_crease([0.075, 0.0], [0.075, W], 0.3)
    sg = s.layer.sg
    v = sg.add_vertex(np.array([0.03, 0.05]), np.array([0.03, 0.05, 0.0]), SINGULAR)
    rebuild(s)
    sg, cfg = s.layer.sg, s.cfg
    found = None
    for t, tri in enumerate(sg.flat_tris):
        if v not in tri or sg.uv[tri].mean(axis=0)[0] < 0.03:
            continue
        vperp = facing(sg, tri, v)
        strip = propagate(sg, sg.flat_regions(), t, vperp, lambda e: True)
        if strip is not None and kinds(strip) == ["flat", "singular"]:
            found = (t, vperp)
            break
    assert found is not None
    case, borders, new = remesh_from(sg, surface(s), np.random.default_rng(0), params(cfg), found[0], found[1],
                                     1.0 / cfg.rho_bound)
    assert case == "degenerate" and len(new) == 1
    s2 = new[0]
    assert abs(sg.uv[s2, 0] - 0.075) < 1e-9                 # on e_lim, the crease
    assert (min(v, s2), max(v, s2)) in sg.creases          # the one-ruling region (s1, s2)


# ------------------------------------------------------------ scenarios
def run(name, **kw):
    return run_scenario(SCENARIOS / f"{name}.yaml", debug_invariants=True, **kw)


def test_length_measures_are_table_2_4s_compression_and_the_plain_strain():
    from paper_ros.sheet.sheet import length_measures
    c_mean, n_comp, strain = length_measures(np.array([-0.02, 0.03, 0.0, -0.005]))
    assert c_mean == pytest.approx(0.025 / 4)             # the stretched edge is no compression ...
    assert n_comp == pytest.approx(0.25)                  # ... one edge compressed by more than 1 %
    assert strain == pytest.approx(0.055 / 4)             # |strain| counts the stretch as error too
    assert length_measures(np.zeros(0)) == (0.0, 0.0, 0.0)


def test_a_smooth_cylinder_bend_makes_no_singular_point_and_keeps_isometry():
    sheet, reports = run("cylinder_bend")
    sg = sheet.layer.sg
    assert all(r.ok for r in reports)
    assert len(sg.singular()) == 0
    assert sg.curved, "the bend is a curved region"
    for a, b in sg.rulings():                              # rulings along the cylinder axis
        d = sg.uv[b] - sg.uv[a]
        assert abs(d[0]) / np.linalg.norm(d) < 0.1
    c_mean = np.mean([r.c_mean for r in reports])
    n_comp = np.mean([r.n_comp for r in reports])
    strain = np.mean([r.strain_mean for r in reports])
    print(f"cylinder_bend: c_mean {100 * c_mean:.3f} %, n_comp {100 * n_comp:.3f} %, |strain| {100 * strain:.3f} %")
    assert c_mean <= 0.005 and n_comp <= 0.02
    assert strain <= 0.005                                 # stretch too, not only compression


def test_an_orthogonal_second_bend_creates_singular_points():
    sheet, reports = run("cylinder_second_bend")
    assert all(r.ok for r in reports)
    first = next(k for k, r in enumerate(reports) if r.geometry.new_singular)
    assert first > 60, "no singular point while the first, smooth bend is made"
    assert len(sheet.layer.sg.singular()) >= 1


@pytest.fixture(scope="module")
def before_first_singular():
    """first_sharp_feature run up to the frame before its first singular point."""
    sc = load_scenario(SCENARIOS / "first_sharp_feature.yaml")
    probe, reports = run_scenario(sc, on_frame=lambda k, s, r: bool(r.geometry.new_singular))
    k_first = len(reports) - 1
    sheet, _ = run_scenario(sc, frames=k_first)
    return sc, sheet, k_first


def first_singular(sc, sheet, k_first, seed, sigma):
    s = copy.deepcopy(sheet)
    s.rng = np.random.default_rng(seed)
    s.layer.prm.sigma = sigma
    _, reports = run_scenario(sc, sheet=s, start=k_first, frames=k_first + 3,
                              on_frame=lambda k, sh, r: bool(r.geometry.new_singular))
    (pos, p, q), *_ = reports[-1].geometry.e_sing
    e = q - p
    n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
    along = float((pos - p) @ e / (e @ e))
    return pos, float((pos - p) @ n), along, (tuple(np.round(p, 9)), tuple(np.round(q, 9)))


def test_first_singular_point_lands_near_e_sing_with_the_spread_sigma_sets(before_first_singular):
    sc, sheet, k_first = before_first_singular
    spread = {}
    for sigma in (0.001, 0.01):
        runs = [first_singular(sc, sheet, k_first, seed, sigma) for seed in range(20)]
        edges = {r[3] for r in runs}
        assert len(edges) == 1, "the same handle stream meets the same e_sing for every seed"
        across = np.array([r[1] for r in runs])
        along = np.array([r[2] for r in runs])
        spread[sigma] = float(np.std(across))
        print(f"sigma {sigma}: across-edge std {1000 * spread[sigma]:.2f} mm, along in "
              f"[{along.min():.2f}, {along.max():.2f}]")
        assert np.all(np.abs(across) < 4 * sigma)           # normal law exp(−d²/σ²): |d| < 4σ
        assert along.max() - along.min() > 0.3              # uniform along the edge
    assert spread[0.001] < spread[0.01]
    assert spread[0.001] < 0.0015                          # σ/√2 = 0.7 mm


def test_singular_points_persist_after_release_and_the_sheet_stays_marked():
    counts = []
    sheet, reports = run("singular_unload", on_frame=lambda k, s, r: counts.append(len(s.layer.sg.singular())))
    release = int(2.6 * 60)
    assert counts[release] >= 1
    assert all(b >= a for a, b in zip(counts, counts[1:]))  # singular points are never removed
    assert len(sheet.grips) == 2 and len(reports) > release + 60
    # The damaged hinges around the singular points keep their rest angle: the sheet
    # does not return flat — unlike the same run without plasticity (Eq. 2.1–2.2 off).
    plain, _ = run("singular_unload", theta_rest=0.0, damage=0.0)
    assert len(plain.layer.sg.singular()) >= 1
    marked = around_singular(sheet)
    unmarked = around_singular(plain)
    print(f"largest angle at a singular point after unloading: {marked:.4f} rad with plasticity, "
          f"{unmarked:.6f} rad without")
    assert marked > 0.05 and marked > 50 * unmarked


def around_singular(sheet) -> float:
    from paper_ros.sheet.physics.bending import dihedrals
    m, sing = sheet.mesh, sheet.layer.sg.singular()
    near = np.isin(m.hinges[:, 0], sing) | np.isin(m.hinges[:, 1], sing)
    return float(np.abs(dihedrals(sheet.X, m.hinges))[near].max())


def test_a_relaxed_curved_region_returns_to_flat(tmp_path):
    raw = yaml.safe_load((SCENARIOS / "cylinder_bend.yaml").read_text())
    for h in raw["handles"]:
        k0, k1 = h["keyframes"]
        h["keyframes"] = [k0, k1, {"t": 1.5, "position": k1["position"]}, {"t": 2.5, "position": k0["position"]}]
    raw["duration"] = 4.0
    path = tmp_path / "relax.yaml"
    path.write_text(yaml.safe_dump(raw))
    curved = []
    sheet, reports = run_scenario(path, debug_invariants=True,
                                  on_frame=lambda k, s, r: curved.append(len(s.layer.sg.curved)))
    assert max(curved[:90]) >= 1, "the bend made a curved region"
    assert curved[-1] == 0, "the relaxed sheet is flat again"
    assert len(sheet.layer.sg.singular()) == 0


def test_same_seed_same_frames_and_another_seed_moves_the_singular_point():
    sc = load_scenario(SCENARIOS / "first_sharp_feature.yaml")
    a, _ = run_scenario(sc, frames=110)
    b, _ = run_scenario(sc, frames=110)
    assert np.array_equal(a.X, b.X) and np.array_equal(a.layer.sg.uv, b.layer.sg.uv)
    c, _ = run_scenario(sc, frames=110, seed=7)
    assert not np.array_equal(a.layer.sg.uv[a.layer.sg.singular()], c.layer.sg.uv[c.layer.sg.singular()])


def test_a_pre_set_crease_is_a_damaged_folded_edge():
    sheet = sheet_for(load_scenario(SCENARIOS / "newspaper.yaml"))
    m = sheet.mesh
    on = [k for k, (a, b, _, _) in enumerate(m.hinges)
          if abs(m.P[a, 0] - 0.05) < 1e-9 and abs(m.P[b, 0] - 0.05) < 1e-9]
    assert on and np.allclose(m.rest_angle[on], 0.6)
    assert np.all(m.damage[on] >= sheet.cfg.damage)


@pytest.mark.parametrize("name", ["twisted_strip", "free_play", "newspaper"])
def test_the_other_thesis_scenarios_run_with_every_invariant_holding(name):
    sheet, reports = run(name, frames=150)
    assert all(r.ok for r in reports)
    if name in ("twisted_strip", "newspaper"):             # smooth: Table 2.4's isometry targets hold
        assert np.mean([r.c_mean for r in reports]) <= 0.005
        assert np.mean([r.n_comp for r in reports]) <= 0.02
        assert np.mean([r.strain_mean for r in reports]) <= 0.005


def test_the_progressive_crumple_gathers_singular_points_and_keeps_its_lengths():
    """Fig. 2.26 row 3: eight pinching fingers crumple the sheet. Singular points
    accumulate as the fingers close in, and the lengths stay within the crumple's
    target (Table 2.4: c_mean ≤ 1.5 % over the run; 0.84 % here, seeds 0–7 give 0.67–2.07 %)."""
    sheet, reports = run("progressive_crumple")
    assert all(r.ok for r in reports)
    counts = [len(r.geometry.new_singular) for r in reports]
    half = sum(counts[:len(counts) // 2])
    assert 0 < half < sum(counts)                          # progressively: some in each half of the run
    assert len(sheet.singular_vertices()) >= 10
    c_mean = np.mean([r.c_mean for r in reports])
    print(f"progressive_crumple: {len(sheet.singular_vertices())} singular points, c_mean {100 * c_mean:.3f} %, "
          f"n_comp {100 * np.mean([r.n_comp for r in reports]):.2f} %")
    assert c_mean <= 0.015


def test_a_failing_geometric_step_is_survived_and_the_structure_restored(monkeypatch):
    import paper_ros.sheet.geometric.geometric_layer as gl

    sc = load_scenario(SCENARIOS / "first_sharp_feature.yaml")
    sheet, _ = run_scenario(sc, frames=95, debug_invariants=True)
    real = gl.treat_compression

    def broken(*a, **kw):
        a[0].curved.append(a[0].curved[0])          # corrupt S_G (a region twice), then fail
        raise ZeroDivisionError("injected")

    monkeypatch.setattr(gl, "treat_compression", broken)
    sheet, reports = run_scenario(sc, sheet=sheet, start=95, frames=98)
    assert all(r.ok for r in reports) and "geometric layer skipped this frame" in reports[0].reason
    from paper_ros.sheet.invariants import check_invariants
    check_invariants(sheet)                                  # the last good S_G is back, S_P matches it
    monkeypatch.setattr(gl, "treat_compression", real)
    sheet, reports = run_scenario(sc, sheet=sheet, start=98, frames=110,
                                  on_frame=lambda k, s, r: check_invariants(s))
    assert all(r.ok and r.geometry and "error" not in r.geometry.events for r in reports)


def test_an_end_that_keeps_giving_way_waits_twice_as_long_each_time(monkeypatch):
    """Junction hysteresis (Sec. 2.5.1) with the settle back-off: an end that grew
    is left settle_frames frames, and each time it shrank before, twice as long —
    so a border that cannot hold its bend no longer grows back every 11 frames."""
    from paper_ros.sheet.geometric import junctions
    from paper_ros.sheet.geometric.junctions import MAX_BACKOFF, SETTLE_FRAMES

    s = bent_sheet()
    sg = s.layer.sg
    add_rulings(sg, [0.04, 0.05, 0.06, 0.07])
    rebuild(s)
    c = sg.curved[0]
    angles = {}

    class Surf:                       # the S_P angle at each ruling, as the test sets it
        X = surface(s).X

        @staticmethod
        def edge_angle(a, b):
            return angles.get(tuple(sorted((a, b))), 0.05)

    grown = []
    monkeypatch.setattr(junctions, "_grow", lambda sg_, surf, c_, end, th, sp: grown.append(end) or True)
    lo, hi = 1e-3, 1e-2

    def frame():
        return junctions.update_junctions(sg, Surf, lo, hi, 120.0)

    first = tuple(sorted(c.rulings[0]))
    settles = []
    for cycle in range(3):
        angles.clear()
        angles[tuple(sorted(c.rulings[-1]))] = 0.005     # the other end: neither grows nor shrinks
        angles[tuple(sorted(c.rulings[0]))] = 0.05       # bent: the first end grows (stubbed)
        n_grown = len(grown)
        frame()
        assert len(grown) == n_grown + 1 and grown[-1] == 0
        settles.append(c.settle[0])
        angles[tuple(sorted(c.rulings[0]))] = 0.0        # the bend falls back: it may give way ...
        waited = 0
        while frame()["shrunk"] == 0:                      # ... only once its settle has run out
            waited += 1
            assert waited <= SETTLE_FRAMES << MAX_BACKOFF
        assert waited == settles[-1] - 1
        c.rulings.insert(0, first)                         # the stub grew nothing: put the ruling back
    assert settles == [SETTLE_FRAMES, 2 * SETTLE_FRAMES, 4 * SETTLE_FRAMES]
    assert c.swings[0] == 3


def test_a_ruling_grown_during_the_settle_does_not_split_its_region(monkeypatch):
    """An end that grows twice makes its first new ruling inner. That ruling lies
    where S_P was flat, under θ_low, like a grown border: the region is not split
    there until the end's settle has run out (singular_unload seed 1 grew, grew and
    split every three frames for 100 frames with 8 projection rounds)."""
    from paper_ros.sheet.geometric import junctions
    from paper_ros.sheet.geometric.junctions import SETTLE_FRAMES

    s = bent_sheet()
    sg = s.layer.sg
    add_rulings(sg, [0.04, 0.05, 0.06, 0.07])
    rebuild(s)
    c = sg.curved[0]
    spare = iter([0.03, 0.02])
    angles = {}

    class Surf:                       # S_G's own positions: no ruling is compressed
        X = property(lambda self: sg.x)

        @staticmethod
        def edge_angle(a, b):
            return angles.get(tuple(sorted((a, b))), 0.005)     # between θ_low and θ_high

    def grow(sg_, surf, c_, end, th, sp):                       # a real new ruling at the first end
        x = next(spare)
        a = sg_.add_vertex(np.array([x, 0.0]), np.array([x, 0.0, 0.0]), BOUNDARY)
        b = sg_.add_vertex(np.array([x, W]), np.array([x, W, 0.0]), BOUNDARY)
        c_.rulings.insert(0, (a, b))
        return True
    monkeypatch.setattr(junctions, "_grow", grow)

    def frame():
        return junctions.update_junctions(sg, Surf(), 1e-3, 1e-2, 120.0, eps_c=5e-3, theta0=1e-2)

    for _ in range(2):                                          # the first end grows twice
        angles[tuple(sorted(c.rulings[0]))] = 0.05
        assert frame()["grown"] == 1
        angles.pop(tuple(sorted(c.rulings[1])))
    assert c.young == [2, 0]
    first_grown = tuple(sorted(c.rulings[1]))
    angles.clear()
    angles[first_grown] = 0.0                                   # inner now, and flat
    waited = 0
    while frame()["split"] == 0:
        waited += 1
        assert c in sg.curved and waited < 4 * SETTLE_FRAMES
    assert waited == SETTLE_FRAMES                              # the settle the second growth set
    assert c not in sg.curved                                   # then it may split there, as before
