"""A sheet torn in two: each piece gets its own S_G and goes on crumpling and
tearing (pieces.py; Sec. 3.3 "the pieces go on simulating")."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.tearing.retear import retear_sheet
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.handles import HandleState
from paper_ros.geometry.outline import contains
from paper_ros.sheet.tearing.pieces import piece_outline
from paper_ros.sheet.sheet import Sheet
from paper_ros.sheet.tearing.tearing import Tear
from paper_ros.sheet.tearing.torn_outline import torn_outline

GRIPS = {"L1": (0.01, 0.05), "L2": (0.04, 0.05), "R1": (0.06, 0.05), "R2": (0.09, 0.05)}


def test_a_piece_outline_keeps_corners_and_notches_and_drops_boundary_samples():
    square = np.array([[0, 0], [0.05, 0], [0.1, 0], [0.1, 0.1], [0.0, 0.1], [0.0, 0.05]], float)
    assert np.allclose(piece_outline(square), [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]])
    notched = torn_outline(np.array([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], float),
                           [[np.array([0.05, 0.1]), np.array([0.05, 0.06])]], 1e-4)
    kept = piece_outline(notched[::-1])                  # cw in: ccw out
    assert len(kept) == len(notched) and contains(kept, np.array([0.02, 0.02]))
    assert not contains(kept, np.array([0.05, 0.08]), tol=0.0), "the notch stays cut"


def _session(frames: int, seed: int = 0):
    """A 10 cm sheet cut from the top down to 1.5 cm above the bottom, held at four
    points. The two halves are pulled 1 cm apart each, rigidly, over 0.5 s: the
    ligament tears through; from 0.5 s each inner hand pushes its piece 2 cm
    toward the outer one, so the pieces crumple. (Inner hands that push from the first
    frame buckle each strip at frame 1 with Newton at its iteration cap, and where and
    when the ligament tears is then set by rounding.)"""
    sheet = Sheet.rectangle(0.1, 0.1, SheetConfig(tearing=True, debug_invariants=True, seed=seed))
    path = [np.array([0.05, 0.1]), np.array([0.05, 0.015])]
    sheet.tearing.tears.append(Tear(0, [], list(path), list(path), outline_path=list(path)))
    assert retear_sheet(sheet, torn_outline(sheet.first_outline, [path], 1e-4), [(path[0], path[1])])
    z = float(sheet.X[0, 2])
    log = []
    for k in range(frames):
        apart = 0.01 * min(k / 30, 1.0)
        push = 0.02 * max(0.0, (k - 30) / 45)
        x = {"L1": 0.01 - apart, "L2": 0.04 - apart - push, "R1": 0.06 + apart + push, "R2": 0.09 + apart}
        sheet.set_handles([HandleState(h, np.array(p), np.array([x[h], p[1], z])) for h, p in GRIPS.items()])
        r = sheet.step()
        parts = sheet.parts or []
        n = len(sheet.X)
        log.append({"report": r, "X": sheet.X.copy(), "split": bool(parts),
                    "indices_ok": bool(np.all(r.table_contacts < n) and np.all(r.self_contacts < n)
                                       and all(v < n for v in (r.geometry.new_singular if r.geometry else []))),
                    "parts": [{"grips": sorted(p.grips), "geometric": p.layer is not None,
                               "singular": len(p.singular_vertices()),
                               "curved": len(p.layer.sg.curved) if p.layer is not None else 0} for p in parts]})
    return sheet, log


@pytest.fixture(scope="module")
def torn_in_two():
    return _session(75)


def test_a_tear_through_the_ligament_gives_two_pieces_each_with_its_own_sg(torn_in_two):
    sheet, log = torn_in_two
    split = next(k for k, f in enumerate(log) if f["split"])
    assert split <= 30, "the ligament tears while the halves are pulled apart (0.5 s)"
    assert not [f["report"].reason for f in log if f["report"].reason], "no frame skipped a stage"
    assert all(f["indices_ok"] for f in log), "the reports index the composite's S_P"
    parts = log[split]["parts"]
    assert [p["grips"] for p in parts] in (
        [["L1", "L2"], ["R1", "R2"]], [["R1", "R2"], ["L1", "L2"]]), "handles stay on the piece they grip"
    assert all(p["geometric"] for p in parts)
    assert len(set(sheet.piece_ids().tolist())) == 2
    # The composite shows the parts' union: S_P, state, grips, regions.
    assert len(sheet.X) == sum(len(p.X) for p in sheet.parts) == len(sheet.mesh.P)
    rid, kind = sheet.layer.triangle_regions()
    assert len(rid) == len(sheet.mesh.F) == len(kind)
    for hid, g in sheet.grips.items():
        assert np.linalg.norm(sheet.X[g.vertex] - sheet.handles[hid].position) < 1e-3


def test_each_piece_crumples_after_the_split(torn_in_two):
    _, log = torn_in_two
    split = next(k for k, f in enumerate(log) if f["split"])
    at, end = log[split]["parts"], log[-1]["parts"]
    assert sum(p["curved"] for p in end) > sum(p["curved"] for p in at), "new curved regions on the pieces"
    assert sum(p["singular"] for p in end) > sum(p["singular"] for p in at), "new singular points"
    assert all(p["curved"] >= 1 for p in end), "both pieces, pushed together, bend into curved regions"
    c = [f["report"].c_mean for f in log[split:]]
    assert float(np.median(c)) <= 0.01, "edge lengths still follow the pattern"


def test_a_torn_sheet_is_deterministic(torn_in_two):
    _, log = torn_in_two
    _, again = _session(len(log))
    assert all(np.array_equal(a["X"], b["X"]) for a, b in zip(log, again))
    assert [a["parts"] for a in log] == [b["parts"] for b in again]


def test_tear_ids_stay_unique_across_the_pieces(torn_in_two):
    sheet, log = torn_in_two
    ids = [t.id for t in sheet.tearing.tears]
    assert ids == list(range(len(ids)))
    for f in log:
        for a in f["report"].tear_advances:
            assert sheet.tearing.tears[a.tear].id == a.tear


def test_a_handle_that_regrips_goes_to_the_piece_under_it(torn_in_two):
    sheet, _ = torn_in_two
    left = next(p for p in sheet.parts if "L1" in p.grips)
    right = next(p for p in sheet.parts if "R1" in p.grips)
    h = sheet.handles["L1"]
    sheet.set_handles([HandleState("L1", h.pattern_point, h.position, grip=False)])
    assert "L1" not in left.grips and "L1" not in sheet.grips
    uv = np.array([0.08, 0.02])
    sheet.set_handles([HandleState("L1", uv, sheet.X[np.argmin(np.linalg.norm(sheet.mesh.P - uv, axis=1))])])
    assert "L1" in right.grips and "L1" in sheet.grips and "L1" not in left.handles
    with pytest.raises(ValueError):
        sheet.set_handles([HandleState("new", np.array([0.12, 0.05]), np.zeros(3))])    # on no piece
    assert sheet.step().ok


def test_one_solve_sees_both_pieces(monkeypatch):
    """The physics steps all parts as one S_P: a piece carried over the other is
    paired with it for self-contact (pairs whose stencil spans both parts). The carry
    starts 10 frames into the push, while the right piece is still low. The pairs are
    read where the solve receives them: a frame that rebuilds S_P replaces the
    solver, so the one left after the step may not have solved anything yet."""
    from paper_ros.sheet.physics.integrator import ImplicitEuler

    sheet, log = _session(40)
    assert sheet.parts is not None
    h = {k: sheet.handles[k] for k in GRIPS}
    sheet.set_handles([HandleState("L2", h["L2"].pattern_point, h["L2"].position, grip=False)])
    start = h["L1"].position.copy()
    right = next(p for p in sheet.parts if "R1" in p.grips)
    top = np.r_[right.X[:, :2].mean(axis=0), right.X[:, 2].max()]
    # up and over the right piece (3 cm above its top) in 1 s, then down onto it in 0.5 s:
    # the left piece hangs from L1 and lands on the right one
    path = [start + (k + 1) / 60 * (top + [0, 0, 0.03] - start) for k in range(60)] + \
        [top + [0, 0, 0.03 - 0.028 * (k + 1) / 30] for k in range(30)]
    solved = []
    solve = ImplicitEuler.step

    def spy(self, X0, V0, fixed, targets, h, contacts=None):
        solved.append(contacts)
        return solve(self, X0, V0, fixed, targets, h, contacts)
    monkeypatch.setattr(ImplicitEuler, "step", spy)
    pairs_across = 0
    for target in path:
        sheet.set_handles([HandleState("L1", h["L1"].pattern_point, target)])
        solved.clear()
        lo_n = {id(p): (o, len(p.X)) for p, o in zip(sheet.parts, sheet.part_offsets())}
        left = next(p for p in sheet.parts if "L1" in p.grips)
        r = sheet.step()
        assert r.ok, r.reason
        lo, n = lo_n[id(left)]
        for c in solved:
            on_left = (c.quads >= lo) & (c.quads < lo + n)
            pairs_across += int(np.count_nonzero(on_left.any(axis=1) & ~on_left.all(axis=1)))
    assert pairs_across > 0, "the solver kept contact pairs between the two pieces"


def test_a_grip_left_in_the_tears_gap_goes_to_the_nearest_piece():
    """A tear that runs into the point a handle grips (a corner, crumple_tear seed 2)
    leaves that point in the gap, on neither piece: the handle takes the nearest piece,
    its point moved onto that piece's edge, instead of failing the split."""
    from paper_ros.sheet.tearing.pieces import _hand_handles

    cfg = SheetConfig(tearing=True)
    gap = 2e-4
    left = Sheet(np.array([[0, 0], [0.05 - gap / 2, 0], [0.05 - gap / 2, 0.1], [0, 0.1]]), cfg)
    right = Sheet(np.array([[0.05 + gap / 2, 0], [0.1, 0], [0.1, 0.1], [0.05 + gap / 2, 0.1]]), cfg)
    whole = Sheet.rectangle(0.1, 0.1, cfg)
    z = float(whole.X[0, 2])
    handles = [HandleState("M", np.array([0.05, 0.0]), np.array([0.05, 0.0, z])),
               HandleState("R", np.array([0.09, 0.05]), np.array([0.09, 0.05, z]))]
    whole.set_handles(handles)
    _hand_handles(whole, [left, right])
    assert sorted(left.grips) == ["M"] and sorted(right.grips) == ["R"]
    assert np.allclose(left.handles["M"].pattern_point, [0.05 - gap / 2, 0.0])
    assert np.allclose(whole.handles["M"].pattern_point, [0.05, 0.0]), "the user's handle is not edited"
