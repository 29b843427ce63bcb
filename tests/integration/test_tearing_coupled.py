"""Tearing coupled with crumpling (Sec. 3.3.3 with the geometric layer on):
the torn outline, S_G moved onto it, junction points as candidates, the
Fig. 3.26 scenario and the crumple-and-tear session."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from conftest import REPO
from tests.tear_paths import starts_off_the_candidates
from paper_ros.sheet.tearing.retear import retear_sheet
from paper_ros.run.core_run import run_scenario
from paper_ros.geometry.outline import contains, is_simple, rectangle, signed_area
from paper_ros.sheet.sheet import length_measures
from paper_ros.geometry.pattern2d import OutlineLoop, segments_cross
from paper_ros.sheet.geometric.structure import BOUNDARY, Structure
from paper_ros.sheet.geometric.tear_remesh import lips_crossed, retear, vertex_at
from paper_ros.sheet.tearing.tearing import FINGER, JUNCTION
from paper_ros.sheet.tearing.torn_outline import extend_path, torn_outline

SCENARIOS = REPO / "config" / "scenarios"
GAP = 1e-4


def test_a_notch_keeps_the_outline_simple_and_removes_only_its_gap():
    square = rectangle(0.1, 0.1)
    path = [np.array([0.05, 0.1]), np.array([0.05, 0.07]), np.array([0.065, 0.05])]
    poly = torn_outline(square, [path], GAP)
    assert is_simple(poly) and signed_area(poly) > 0
    # A band of the gap's width along the path, tapering over the last segment to the tip.
    first, last = 0.03, float(np.hypot(0.015, 0.02))
    assert signed_area(poly) == pytest.approx(0.01 - GAP * (first + 0.5 * last), rel=1e-6)
    loop = OutlineLoop(poly)
    assert loop.param(path[-1])[1] < 1e-12                       # the tip is on the outline
    for p in (np.array([0.05, 0.09]), np.array([0.05, 0.075])):  # the path itself lies in the gap
        assert loop.param(p)[1] == pytest.approx(0.5 * GAP, rel=1e-3)
    # A second tear from another edge keeps it simple.
    both = torn_outline(square, [path, [np.array([0.0, 0.03]), np.array([0.02, 0.03])]], GAP)
    assert is_simple(both)


def test_a_tear_goes_on_from_a_slit_tip_of_the_outline():
    """A torn-off part's outline keeps an unfinished tear as a slit; the tear goes
    on from its tip: the tip turns into the two lips' corners, the notch runs on."""
    square = rectangle(0.1, 0.1)
    slit = torn_outline(square, [[np.array([0.05, 0.1]), np.array([0.05, 0.07])]], GAP)
    tip = np.array([0.05, 0.07])
    on = torn_outline(slit, [[tip, np.array([0.06, 0.05])]], GAP)
    assert is_simple(on) and signed_area(on) > 0
    longer = float(np.hypot(0.01, 0.02))
    assert signed_area(slit) - signed_area(on) == pytest.approx(GAP * (0.5 * 0.03 + 0.5 * longer), rel=0.05)
    assert min(np.linalg.norm(on - tip, axis=1)) == pytest.approx(0.5 * GAP / np.cos(0.5 * np.arctan2(0.01, 0.02)),
                                                                  rel=1e-6), "the old tip: two mitred corners"
    assert OutlineLoop(on).param(np.array([0.06, 0.05]))[1] < 1e-12, "the new tip is on the outline"


def test_straight_tear_points_leave_the_path_and_turns_stay():
    p = [np.array([0.0, 0.0]), np.array([0.01, 0.0])]
    straight = extend_path(p, np.array([0.02, 0.0005]), eps_a=0.1)       # turns by 0.05 rad
    assert len(straight) == 2 and np.allclose(straight[-1], [0.02, 0.0005])
    turned = extend_path(p, np.array([0.015, 0.005]), eps_a=0.1)         # turns by 0.79 rad
    assert len(turned) == 3 and np.allclose(turned[1], [0.01, 0.0])


def _parallel_region(xs):
    """S_G of a flat 10 cm square with one curved region of vertical rulings at xs."""
    sg = Structure.initial(rectangle(0.1, 0.1), 30.0, 0.0)
    rulings = []
    for x in xs:
        a = sg.add_vertex(np.array([x, 0.0]), np.array([x, 0.0, 0.0]), BOUNDARY)
        b = sg.add_vertex(np.array([x, 0.1]), np.array([x, 0.1, 0.0]), BOUNDARY)
        rulings.append((a, b))
    sg.new_curved(rulings)
    sg.retriangulate()
    assert sg.tiles()
    return sg


def _cones_at(sg, tip):
    """Pattern ends (rounded) of the cones whose apex is the tip, one sorted list per cone."""
    return sorted(sorted((round(float(sg.uv[b][0]), 6), round(float(sg.uv[b][1]), 6)) for a, b in c.rulings)
                  for c in sg.curved if c.apex == tip and all(a == tip for a, _ in c.rulings))


def _parallel_parts(sg):
    return sorted(sorted(round(float(sg.uv[a][0]), 6) for a, _ in c.rulings) for c in sg.curved if c.apex < 0)


def test_a_tear_into_a_curved_region_puts_cones_around_its_tip():
    """Case 2 (Fig. 3.22): the crossed rulings and the tip's face make way for two
    cones with apex the tip, over the boundary chains between the crossed run's
    first ruling and the first ruling beyond the tip, which stays."""
    xs = [0.03, 0.04, 0.05, 0.06, 0.07]
    sg = _parallel_region(xs)
    path = [np.array([0.0, 0.05]), np.array([0.045, 0.05])]          # crosses x = 0.03, 0.04; tip before 0.05
    outline = torn_outline(rectangle(0.1, 0.1), [path], GAP)
    retear(sg, outline, [(path[0], path[1])], lambda uv: np.r_[uv, 0.0], GAP)
    assert sg.tiles(), "flat and curved regions tile the torn pattern"
    assert not lips_crossed(sg)
    assert _parallel_parts(sg) == [[0.05, 0.06, 0.07]], "the region beyond the tip keeps its rulings"
    tip = vertex_at(sg.uv, path[-1])
    assert tip >= 0 and sg.flags[tip] & BOUNDARY, "the tip is an S_G boundary vertex"
    def side(y):     # the S_G boundary vertices on that edge from the crossed run's first ruling to 0.05
        return sorted((round(float(u), 6), y) for u, w in sg.uv[sg.flags & BOUNDARY > 0]
                      if abs(w - y) < 1e-9 and 0.03 - 1e-9 <= u <= 0.05 + 1e-9)
    assert _cones_at(sg, tip) == [side(0.0), side(0.1)]
    assert {(0.03, 0.0), (0.04, 0.0), (0.05, 0.0)} <= set(side(0.0))
    assert vertex_at(sg.uv, path[0]) < 0, "s_0 left S_G: the mouth's two corners replace it"
    # Without cones (Sheet.retear's fallback) the hole goes flat.
    sg = _parallel_region(xs)
    retear(sg, outline, [(path[0], path[1])], lambda uv: np.r_[uv, 0.0], GAP, cones=False)
    assert sg.tiles() and _parallel_parts(sg) == [[0.05, 0.06, 0.07]] and len(sg.curved) == 1


def test_a_tips_hole_reaches_e_sup_the_next_ruling_bent_past_theta0():
    """Case 2 remeshes as for a singular point (Sec. 2.4.3): beyond the tip, the weakly
    bent rulings go too, up to e_sup, the first one bent past θ0, which stays."""
    xs = [0.03, 0.04, 0.05, 0.06, 0.07]
    path = [np.array([0.0, 0.05]), np.array([0.045, 0.05])]          # crosses x = 0.03, 0.04; tip before 0.05
    outline = torn_outline(rectangle(0.1, 0.1), [path], GAP)
    for strong, kept in (({0.06, 0.07}, [[0.06, 0.07]]), (set(xs), [[0.05, 0.06, 0.07]])):
        sg = _parallel_region(xs)
        x_of = sg.uv[:, 0].copy()                     # S_G ids before the tear

        def bent(a, b):
            return round(float(x_of[a]), 6) in strong

        retear(sg, outline, [(path[0], path[1])], lambda uv: np.r_[uv, 0.0], GAP, bent=bent)
        assert sg.tiles() and not lips_crossed(sg)
        assert _parallel_parts(sg) == kept, strong
        tip = vertex_at(sg.uv, path[-1])
        far = kept[0][0]                              # e_sup: the cones reach its ends
        for y in (0.0, 0.1):
            ends = {p for c in _cones_at(sg, tip) for p in c if p[1] == y}
            assert max(ends)[0] == pytest.approx(far) and min(ends)[0] == pytest.approx(0.03)


def test_of_two_regions_whose_rulings_cross_the_untouched_one_stays():
    """A ruling end snapped to a new corner can swing across a neighbour's ruling
    (on crumple_tear; the triangulator then refuses every later tear step).
    _untangle drops the region the tear touched; the one it left as it was stays."""
    from paper_ros.sheet.geometric.tear_remesh import _untangle

    sg = _parallel_region([0.03, 0.04])
    kept = sg.curved[0]
    a = sg.add_vertex(np.array([0.02, 0.0]), np.array([0.02, 0.0, 0.0]), BOUNDARY)
    b = sg.add_vertex(np.array([0.05, 0.1]), np.array([0.05, 0.1, 0.0]), BOUNDARY)
    c = sg.add_vertex(np.array([0.06, 0.1]), np.array([0.06, 0.1, 0.0]), BOUNDARY)
    swung = sg.new_curved([(a, b), (a, c)])                   # a fan across both rulings
    assert swung is not None and len(sg.curved) == 2
    _untangle(sg, {kept.rid})
    assert [r.rid for r in sg.curved] == [kept.rid]
    sg.retriangulate()
    assert sg.tiles()


def test_a_tear_inside_one_face_gets_a_cone_on_the_far_side_and_the_cone_follows_the_tip():
    sg = _parallel_region([0.03, 0.04, 0.05, 0.06, 0.07])
    path = [np.array([0.045, 0.0]), np.array([0.045, 0.02])]         # between the rulings at 0.04 and 0.05
    retear(sg, torn_outline(rectangle(0.1, 0.1), [path], GAP), [(path[0], path[1])],
           lambda uv: np.r_[uv, 0.0], GAP)
    assert _parallel_parts(sg) == [[0.03, 0.04], [0.05, 0.06, 0.07]]
    assert sg.tiles() and not lips_crossed(sg)
    tip = vertex_at(sg.uv, path[-1])
    # The face's rulings stay; the near side's chain runs along the lips (no cone there).
    assert _cones_at(sg, tip) == [[(0.04, 0.1), (0.05, 0.1)]]
    # Case 1 (Fig. 3.21): the next step ends inside that cone: its apex moves to the new tip.
    path.append(np.array([0.046, 0.04]))
    retear(sg, torn_outline(rectangle(0.1, 0.1), [path], GAP), [(path[1], path[2])],
           lambda uv: np.r_[uv, 0.0], GAP)
    assert sg.tiles() and not lips_crossed(sg)
    new_tip = vertex_at(sg.uv, path[-1])
    assert new_tip >= 0 and vertex_at(sg.uv, path[1]) < 0, "the straight tear's former tip left S_G"
    assert _cones_at(sg, new_tip) == [[(0.04, 0.1), (0.05, 0.1)]]
    assert _parallel_parts(sg) == [[0.03, 0.04], [0.05, 0.06, 0.07]]


# ----------------------------------------------------------------- scenarios
def _sg_checks(sheet, tears) -> dict:
    """S_G against the tears of a sheet (or piece) with the geometric layer on."""
    tips = [vertex_at(sheet.mesh.P, t.outline_path[-1]) for t in tears if t.active and t.outline_path]
    return {"lips_crossed": lips_crossed(sheet.layer.sg),
            "tips_on_boundary": all(v >= 0 and sheet.mesh.topo.is_boundary[v] for v in tips),
            # the coarse path is the path the outline is cut along (s_t dropped by the ε_a rule too)
            "path_is_cut": all(len(t.pattern) == len(t.outline_path) and np.allclose(t.pattern, t.outline_path)
                               for t in tears if t.outline_path)}


def _record(name: str, **overrides):
    log = {"frames": [], "reasons": [], "first": None, "singular_before": None}

    def on_frame(k, sheet, r):
        tr = sheet.tearing
        coupled = sheet.layer is not None and sheet.parts is None
        if r.reason:
            log["reasons"].append((k, r.reason))
        if r.tear_advances and log["first"] is None:
            a = r.tear_advances[0]
            log["first"] = (k, a.test.kind, tr.tears[a.tear].pattern[0].copy())
            log["singular_before"] = [sheet.layer.sg.uv[v].copy() for v in sheet.layer.sg.singular()] if coupled else []
        n = len(sheet.X)
        entry = {"coupled": coupled, "c_mean": r.c_mean, "strain": r.strain_mean,
                 "indices_ok": bool(np.all(r.table_contacts < n) and np.all(r.self_contacts < n)),
                 "torn": sum(t.length for t in tr.tears), "parts": None}
        if sheet.parts is not None:
            entry["parts"] = [{"geometric": p.layer is not None, "handles": sorted(p.grips),
                               # (a tear run into the gripped point leaves it in the gap: < tear_gap off)
                               "held": all(contains(p.outline, p.handles[h].pattern_point, p.cfg.tear_gap) and
                                           np.linalg.norm(p.X[g.vertex] - p.handles[h].position) < 1e-3
                                           for h, g in p.grips.items()),
                               "singular": len(p.singular_vertices()),
                               "curved": len(p.layer.sg.curved) if p.layer is not None else 0,
                               "c_mean": length_measures(p.mesh.edge_strain(p.X))[0],
                               "beyond_reach": _beyond_reach(p)} for p in sheet.parts]
        if coupled and tr.tears:
            entry.update(_sg_checks(sheet, tr.tears))
            entry["singular"] = [sheet.layer.sg.uv[v].copy() for v in sheet.layer.sg.singular()]
        if sheet.parts is not None:                 # the same on each piece that tears on with an S_G of its own
            entry["piece_checks"] = [_sg_checks(p, p.tearing.tears) for p in sheet.parts
                                     if p.layer is not None and p.tearing is not None and p.tearing.tears]
        log["frames"].append(entry)

    sheet, reports = run_scenario(SCENARIOS / f"{name}.yaml", on_frame=on_frame, debug_invariants=True, **overrides)
    return sheet, reports, log


@pytest.fixture(scope="module")
def junction_tear():
    return _record("tear_junction")


def test_a_bent_sheet_flattened_tears_where_a_flat_part_meets_the_bend(junction_tear):
    """Fig. 3.26: the near border, flattened by the hands and pulled past its length,
    tears at the edge of a part kept flat: an S_G junction point or the edge of a
    finger's flat patch (Sec. 3.3.2 names both as junctions of a flat part and the
    rest), on the near half of the sheet, not on the far border the hands keep bent."""
    sheet, reports, log = junction_tear
    assert log["first"] is not None, "the flattened border tears"
    frame, kind, start = log["first"]
    assert kind in (JUNCTION, FINGER), f"the first tear starts at a {kind} point"
    assert OutlineLoop(rectangle(0.1, 0.1)).param(start)[1] < 1e-9, "on the border of the sheet"
    assert start[1] < 0.05, f"on the flattened near half, not at {start}"
    # S_G's invariants held every frame (debug_invariants raises into the reason otherwise).
    assert not [r for r in log["reasons"] if "geometric layer" in r[1]], log["reasons"][:3]
    assert getattr(sheet, "last_retear_error", None) is None


def test_coupled_tears_keep_sg_consistent_and_the_creases(junction_tear):
    _, _, log = junction_tear
    torn = [f for f in log["frames"] if f["coupled"] and f["torn"] > 0]
    checks = [f for f in torn] + [c for f in log["frames"] for c in f.get("piece_checks", [])]
    assert len(torn) >= 3 and len(checks) >= 10                # (it splits after 4 such frames, then tears on)
    assert not any(f["lips_crossed"] for f in checks), "no S_G edge crosses a lip"
    assert all(f["tips_on_boundary"] for f in checks), "each tip is an S_P boundary vertex"
    assert all(f["path_is_cut"] for f in checks), "each coarse path runs where the outline is cut"
    before = log["singular_before"]
    assert before, "the bend made singular points before the tear"
    for f in torn:                                    # singular points persist through the tear
        for s in before:
            assert min(np.linalg.norm(np.asarray(f["singular"]) - s, axis=1)) < 1e-9


def test_coupled_lips_follow_the_detailed_path(junction_tear):
    """Sec. 3.3.4 with S_G on: the drawn mesh's lips (S_G's notch, S_P's lips along it)
    lie on the detailed path (within 0.25 mm), not gap/2 beside the coarse one (0.48 mm
    off the path here)."""
    from paper_ros.sheet.frame import snapshot
    from tests.tear_paths import lip_deviation

    sheet, reports, _ = junction_tear
    frame = snapshot(sheet, reports[-1])
    assert frame.lips is not None and frame.tears
    drawn = frame.drawn()
    details = [t.detail for t in frame.tears]
    assert max(lip_deviation(drawn.P, drawn.F, details, sheet.first_outline)) <= 2.5e-4
    assert max(lip_deviation(frame.P, frame.F, details, sheet.first_outline)) > 2.5e-4   # S_P's own lips do not


@pytest.fixture(scope="module")
def crumple_tear():
    return _record("crumple_tear")


def _beyond_reach(piece) -> bool:
    """Do two handles of the piece hold points farther apart in 3D than the piece's
    pattern lets them be? (Path lengths over S_P's edges bound the geodesic in the
    pattern from above, so True is certain.) Such a piece is being stretched, not
    crumpled: its compression is the load's."""
    verts = [g.vertex for g in piece.grips.values()]
    if len(verts) < 2:
        return False
    m = piece.mesh
    graph = sp.csr_matrix((m.rest_length, (m.edges[:, 0], m.edges[:, 1])), shape=(len(m.P),) * 2)
    d = dijkstra(graph, directed=False, indices=verts)
    return any(np.linalg.norm(piece.X[verts[i]] - piece.X[verts[j]]) > d[i, verts[j]]
               for i in range(len(verts)) for j in range(i + 1, len(verts)))


def _worst_piece_c_mean(log) -> tuple[float, int] | None:
    """Median over the frames from the split on of the worst c_mean among the pieces
    not pulled beyond their reach, and on how many of those frames such a piece has
    singular points (None: no such frame)."""
    split = next(k for k, f in enumerate(log["frames"]) if f["parts"] is not None)
    within = [[p for p in f["parts"] if not p["beyond_reach"]] for f in log["frames"][split:]]
    within = [ps for ps in within if ps]
    if not within:
        return None
    return (float(np.median([max(p["c_mean"] for p in ps) for ps in within])),
            sum(any(p["singular"] for p in ps) for ps in within))


def test_the_crumple_and_tear_session_crumples_then_tears_through_its_regions(crumple_tear):
    sheet, reports, log = crumple_tear
    frame, kind, start = log["first"]
    assert len(log["singular_before"]) >= 1, "crumpled (singular points) before it tears"
    assert not [r for r in log["reasons"] if "geometric layer" in r[1]], log["reasons"][:3]
    coupled = [f for f in log["frames"] if f["coupled"] and f["torn"] > 0]
    assert coupled and max(f["torn"] for f in coupled) > 0.05, "more than 5 cm torn with S_G on"
    assert all(f["path_is_cut"] for f in coupled), "each coarse path runs where the outline is cut"
    # Isometry while it crumples (the pull past the sheet's length strains it afterwards: that is the load).
    crumpling = log["frames"][:frame]
    assert float(np.median([f["c_mean"] for f in crumpling])) <= 0.005
    assert float(np.median([f["strain"] for f in crumpling])) <= 0.005
    # A tear that reaches the border splits the sheet; each piece goes on with its own S_G,
    # crumples, and tears on (a and b, on one piece, pull it apart: a third piece).
    split = next(k for k, f in enumerate(log["frames"]) if f["parts"] is not None)
    after = log["frames"][split]["parts"]
    assert len(after) == 2
    assert all(f["indices_ok"] for f in log["frames"]), "contacts index the S_P of their frame"
    assert all(p["geometric"] for p in after), "every piece has an S_G of its own"
    final = log["frames"][-1]["parts"]
    assert len(final) == len(set(sheet.piece_ids().tolist())) >= 2     # a piece tearing in two again: next test
    assert all(p["geometric"] for p in final)
    # (a piece tearing on, in two again: the next test, over seeds)
    assert sorted(h for p in final for h in p["handles"]) == ["a", "b", "near_left", "near_right"]
    frames = log["frames"]          # (on a split frame a grip point is placed by the surface, the next it is held)
    assert all(p["held"] for f, e in zip(frames[split + 1:], frames[split:]) if len(f["parts"]) == len(e["parts"])
               for p in f["parts"]), "each handle grips the piece under its pattern point, and holds it where it is"
    assert max(sum(p["curved"] for p in f["parts"]) for f in frames[split:]) > \
        sum(p["curved"] for p in after), "the pieces crumple: new curved regions"
    assert sum(p["singular"] for p in final) > sum(p["singular"] for p in after), "and new singular points"
    paths = [np.asarray(t.pattern) for t in sheet.tearing.tears]
    for i, p in enumerate(paths):                     # tears never cross themselves or each other
        for j, q in enumerate(paths):
            for a in range(len(p) - 1):
                for b in range(len(q) - 1):
                    if i == j and abs(a - b) <= 1:
                        continue
                    assert not segments_cross(p[a], p[a + 1], q[b:b + 1], q[b + 1:b + 2])[0], (i, a, j, b)
    # (the pieces' edge lengths: the next test, over seeds)


def test_the_torn_pieces_keep_their_lengths_while_they_crumple(crumple_tear):
    """Edge lengths still match the pattern on the pieces from the split on, while a, b and
    near_left crumple them: the crumple's target (c_mean ≤ 1.5 %), worst piece, median
    over the frames (single frames whose S_P was rebuilt carry more), and the
    median of that over seeds 0–3: the pieces a session tears into, and so this figure,
    differ from seed to seed. A piece whose handles are farther apart than its pattern
    reaches is stretched by the script, not crumpled, and is left out: on seeds 0 and 3
    a and b end on one piece and pull it ~8 cm past its reach for every frame after the
    split."""
    first = crumple_tear[2]
    measured = [_worst_piece_c_mean(first)]
    pieces = [len(first["frames"][-1]["parts"] or [])]
    for seed in (1, 2, 3):
        _, _, log = _record("crumple_tear", seed=seed)
        pieces.append(len(log["frames"][-1]["parts"] or []))
        if any(f["parts"] is not None for f in log["frames"]):
            measured.append(_worst_piece_c_mean(log))
    measured = [m for m in measured if m is not None]
    worst = [c for c, _ in measured]
    assert sum(crumpled > 0 for _, crumpled in measured) >= 2, measured   # crumpled pieces were measured
    assert max(worst) <= 0.02, worst
    assert float(np.median(worst)) <= 0.015, worst
    # A piece tears in two again: a and b, on one piece, pull it apart (seeds 2 and 3 end
    # in several pieces)
    assert max(pieces) >= 3, pieces


def test_coupled_tears_start_only_at_candidate_points(junction_tear, crumple_tear):
    """Junctions and inward corners of the first outline, points by a finger, lips'
    inward corners (branches): all on the boundary of the sheet or of a piece."""
    sheets = [junction_tear[0], crumple_tear[0]]
    assert all(sheet.tearing.tears for sheet in sheets)
    assert sum(len(sheet.tearing.tears) for sheet in sheets) >= 4
    for sheet in sheets:
        assert not starts_off_the_candidates(sheet, GAP)


def test_a_lips_inward_corner_is_a_candidate_and_a_branch_cuts_cleanly():
    """Fig. 3.20 right: where the coupled tear turned by more than ε_a, one lip has
    an inward corner; it is a candidate (the tear may branch there) and a branch
    from it keeps the outline simple and S_G consistent."""
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    from paper_ros.sheet.tearing.tearing import CORNER, Tear

    sheet = Sheet.rectangle(0.1, 0.1, SheetConfig(tearing=True, debug_invariants=True))
    path = [np.array([0.05, 0.1]), np.array([0.05, 0.07]), np.array([0.07, 0.055])]   # turns by 0.93 rad
    tear = Tear(0, [], list(path), list(path), outline_path=list(path))
    sheet.tearing.tears.append(tear)
    assert retear_sheet(sheet, torn_outline(sheet.first_outline, [path], GAP), [(path[0], path[1]), (path[1], path[2])])
    P = sheet.mesh.P
    corners = [v for v, kind, _ in sheet.tearing.candidates(sheet) if kind == CORNER]
    assert len(corners) == 1
    c = P[corners[0]]
    assert 0.4 * GAP < np.linalg.norm(c - path[1]) < 2 * GAP, "at the turn, on the lip of the inner side"
    branch = [c.copy(), c + np.array([-0.01, -0.012])]
    outline = torn_outline(sheet.first_outline, [path, branch], GAP)
    assert is_simple(outline)
    assert retear_sheet(sheet, outline, [(branch[0], branch[1])])
    sg = sheet.layer.sg
    assert sg.tiles() and not lips_crossed(sg)
    from paper_ros.sheet.invariants import check_invariants
    check_invariants(sheet)


def test_no_held_vertex_is_a_candidate_where_a_tear_may_start():
    """Both layers on, tear_unequal: S_G's junction points include the grips' vertices,
    whose forces hold the grip's reaction (Eq. 3.3's two clusters assume a free point);
    they are never candidates, the free points at a grip's edge are."""
    held_junctions, kinds = 0, set()

    def on_frame(k, sheet, report):
        nonlocal held_junctions
        held = set()
        for g in sheet.grips.values():
            held.add(int(g.vertex))
            held.update(int(v) for v in g.controls)
        held_junctions += len(held & {int(v) for v in sheet.layer.sg.junctions()})
        cands = sheet.tearing.candidates(sheet)
        kinds.update(kind for _, kind, _ in cands)
        assert not held & {v for v, _, _ in cands}, f"frame {k}: a held vertex is a candidate"
        grips = sheet.mesh.P[sorted(held)]
        for t in sheet.tearing.tears:                               # no tear left from a held point
            assert np.min(np.linalg.norm(grips - np.asarray(t.pattern[0]), axis=1)) > 1e-6

    run_scenario(SCENARIOS / "tear_unequal.yaml", frames=12, on_frame=on_frame, geometric=True)
    assert held_junctions > 0, "the scenario no longer has a junction at a grip: the test tests nothing"
    assert "finger" in kinds

