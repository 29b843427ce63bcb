"""Sound events and resonators (Sec. 4.3.2) on hand-built surfaces and a real sheet."""
from __future__ import annotations


import numpy as np
import pytest

from conftest import REPO
from paper_ros.sound.config import SoundConfig
from paper_ros.sound.events import CONTACT_TABLE, CRUMPLE, FRICTION, EventDetector
from paper_ros.sound.frame_events import SoundEventSource
from paper_ros.sound.resonators import RegionGraph
from paper_ros.sound.surface import SoundSurface
from paper_ros.run.frame import sound_surface
from paper_ros.sheet.frame import snapshot
from tests.sound_shapes import STRIP_W, bump_surface, flat_square, folded_strip, half_cylinder, strip_vertex

SCENARIOS = REPO / "config" / "scenarios"


@pytest.fixture(scope="module")
def square():
    return flat_square()


def test_curvature_of_a_bump_matches_its_laplacian(square):
    P, F = square
    det = EventDetector(grid_spacing=0.005)
    H, x = det.grid.curvature(bump_surface(P, F, 1e-3))
    i, j = np.unravel_index(np.nanargmax(np.abs(H)), H.shape)
    # H = ½ Δz at small slopes: −A/s² at the top of a bump of height A, width s (normal up)
    assert x[i, j, :2] == pytest.approx([0.03, 0.06], abs=1e-9)
    assert H[i, j] == pytest.approx(-1e-3 / 1e-4, rel=0.08)


def test_a_curvature_flip_is_one_crumpling_event_where_it_happened(square):
    P, F = square
    det = EventDetector(grid_spacing=0.005, crumple_threshold=5.0)
    assert det.crumpling(bump_surface(P, F, 1e-3)) == []            # first frame: nothing to compare with
    assert det.crumpling(bump_surface(P, F, 1e-3)) == []            # unchanged: silent
    events = det.crumpling(bump_surface(P, F, -1e-3))               # the bump snaps through
    assert len(events) == 1
    e = events[0]
    assert e.kind == CRUMPLE
    assert np.linalg.norm(e.position[:2] - [0.03, 0.06]) < 0.004
    # its seed triangles are under the bump, nowhere else
    cen = P[F[e.triangles]].mean(axis=1)
    assert np.max(np.linalg.norm(cen - [0.03, 0.06], axis=1)) < 0.02
    # amplitude: Σ|ΔH|·h² over the flipped nodes, at least the centre node's 2A/s²·h²
    assert e.amplitude > 2 * 10.0 * 0.005 ** 2


def test_small_flips_and_non_flips_are_silent(square):
    P, F = square
    det = EventDetector(grid_spacing=0.005, crumple_threshold=5.0)
    det.crumpling(bump_surface(P, F, 1e-4))
    assert det.crumpling(bump_surface(P, F, -1e-4)) == []          # |ΔH| = 2 /m < ε
    det.crumpling(bump_surface(P, F, 1e-3))
    assert det.crumpling(bump_surface(P, F, 2e-3)) == []           # larger, same sign


def test_friction_events_are_contact_patches_with_their_mean_sliding_speed(square):
    P, F = square
    X = np.c_[P, np.zeros(len(P))]
    V = np.zeros_like(X)
    near_a = np.nonzero(np.linalg.norm(P - [0.02, 0.02], axis=1) < 0.006)[0]
    near_b = np.nonzero(np.linalg.norm(P - [0.08, 0.08], axis=1) < 0.006)[0]
    V[near_a] = [0.03, 0.04, 0.0]        # 5 cm/s along the table
    V[near_b] = [0.0, 0.01, 0.5]         # 1 cm/s along it (the lift does not slide)
    T = len(F)
    s = SoundSurface(X, P, F, np.zeros(T), np.zeros(T), V=V, table_contacts=np.r_[near_a, near_b])
    ev = sorted(EventDetector().friction(s), key=lambda e: e.position[0])
    assert [e.kind for e in ev] == [FRICTION, FRICTION] and all(e.contact == CONTACT_TABLE for e in ev)
    assert ev[0].amplitude == pytest.approx(0.05) and ev[1].amplitude == pytest.approx(0.01)
    V[near_b] = [0.0, 0.001, 0.0]        # below friction_min_speed: silent
    assert len(EventDetector(friction_min_speed=0.002).friction(s)) == 1


def _regions(res):
    return sorted({r.region_id for r in res})


def test_vibrations_stop_at_a_ridge_sharper_than_a_max():
    seed = np.array([0])                               # a triangle of flat region 0
    s = folded_strip(0.8)
    g = RegionGraph(s, a_max=0.5)
    res = g.resonators_for(seed)
    assert _regions(res) == [0, 1]
    curved = [r for r in res if r.region_id == 1][0]
    # only the part of the curved region before its inner ridge (x = 5 cm)
    assert np.all(s.P[s.F[curved.triangles]].mean(axis=1)[:, 0] < 0.05)
    # (l_r, l_c) of that part: rulings 3 cm long; its free border is 2 × 2 cm
    assert curved.l_r == pytest.approx(STRIP_W)
    assert curved.l_c == pytest.approx(0.04)
    assert not curved.constrained
    flat = [r for r in res if r.region_id == 0][0]
    assert flat.constrained and flat.l_c == 0.0
    # a gentler fold lets them through the whole strip
    assert _regions(RegionGraph(folded_strip(0.3), a_max=0.5).resonators_for(seed)) == [0, 1, 2]
    # an event past the ridge sets that part and the far flat region going, not the near side
    far = np.nonzero(s.P[s.F].mean(axis=1)[:, 0] > 0.055)[0]
    far_seed = far[s.region_ids[far] == 1][:1]
    res = g.resonators_for(far_seed)
    assert _regions(res) == [1, 2]
    assert np.all(s.P[s.F[res[0].triangles]].mean(axis=1)[:, 0] > 0.05)


def test_vibrations_stop_at_an_anchored_point():
    held = folded_strip(0.3, anchored=[strip_vertex(0.03)])        # a finger on the flat/curved border
    assert _regions(RegionGraph(held, 0.5).resonators_for(np.array([0]))) == [0]
    # a finger on the free border shortens l_c by its two border edges
    s = folded_strip(0.3, anchored=[strip_vertex(0.05, top=True)])
    c = [r for r in RegionGraph(s, 0.5).resonators_for(np.array([0])) if r.region_id == 1][0]
    assert c.l_c == pytest.approx(2 * 0.04 - 0.02)


def test_half_cylinder_resonator_parameters():
    s = half_cylinder(0.1, 0.1)
    (r,) = RegionGraph(s, 0.5).resonators_for(np.array([0]))
    assert r.l_r == pytest.approx(0.1)                   # every ruling spans the sheet
    assert r.l_c == pytest.approx(0.2, rel=0.01)         # both curved borders (chords of the roll)
    assert r.size == pytest.approx(np.sqrt(0.01 / np.pi), rel=0.01)
    assert abs(r.normal[0]) > 0.99                       # the arch (about y, bulging along x) faces x


def test_bent_sheet_has_one_unconstrained_resonator_spanning_it():
    """cylinder_bend through the real sheet core: the curved region's rulings
    cross the 10 cm sheet; its free border is the curved edges away from the fingers."""
    from paper_ros.run.core_run import run_scenario

    sheet, reports = run_scenario(SCENARIOS / "cylinder_bend.yaml")
    s = sound_surface(snapshot(sheet, reports[-1]))
    g = RegionGraph(s, 0.5)
    curved = [g.resonator(p) for p in range(len(g.region_of_part))
              if s.region_kinds[np.nonzero(g.part == p)[0][0]] == 1]
    assert curved, "cylinder_bend should end with a curved region"
    big = max(curved, key=lambda r: r.size)
    assert big.l_r == pytest.approx(0.1, rel=0.05)
    assert 0.1 < big.l_c <= 0.2 + 1e-9


def test_scenario_events_are_deterministic():
    from paper_ros.run.core_run import run_scenario

    def events():
        src, out = SoundEventSource(SoundConfig()), []
        run_scenario(SCENARIOS / "first_sharp_feature.yaml", frames=130,
                     on_frame=lambda k, sh, r: out.extend((k, e.kind, round(e.amplitude, 12), len(e.resonators))
                                                          for e in src.frame(sound_surface(snapshot(sh, r)))))
        return out
    a = events()
    assert any(k == CRUMPLE for _, k, _, _ in a) and a == events()


def test_grid_lines_crossing_the_outline_are_the_brute_force_ones():
    """events._crosses_any (numba) against the orientation test written out in numpy:
    random segments, and ends exactly on grid lines (a lip vertex on a grid line counts,
    a collinear overlap does not)."""
    from paper_ros.sound.events import _crosses_any

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    rng = np.random.default_rng(1)
    hits = 0
    for trial in range(100):
        k = int(rng.integers(0, 40))
        A, B = rng.random((k, 2)), rng.random((k, 2))
        if trial % 3 == 0 and k:
            A[:, 0] = np.round(A[:, 0] * 10) / 10
        g = np.round(rng.random((8, 6, 2)) * 10) / 10
        p, q = g[:-1], g[1:]
        got = _crosses_any(p, q, A, B)
        P, Q, a, b = p.reshape(-1, 1, 2), q.reshape(-1, 1, 2), A[None], B[None]
        want = ((orient(P, Q, a) * orient(P, Q, b) <= 0) & (orient(a, b, P) * orient(a, b, Q) < 0)).any(axis=1)
        assert got.shape == p.shape[:-1] and np.array_equal(got.ravel(), want)
        hits += int(got.sum())
    assert hits > 0
    assert not _crosses_any(np.zeros((3, 2)), np.ones((3, 2)), np.zeros((0, 2)), np.zeros((0, 2))).any()
