"""The physical layer behaves like a sheet: it settles, buckles, meets its
handles, rests on the table, does not pass through itself, survives bad steps,
and is deterministic — physics alone (geometric=False): the geometric layer
is tested in test_crumpling.py."""
from __future__ import annotations


import numpy as np
import pytest
from scipy.optimize import brentq

from conftest import REPO
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.handles import HandleState
from paper_ros.sheet.contact.crossings import count_crossings
from paper_ros.sheet.contact.proximity import find_crossings
from paper_ros.sheet.sheet import HandleError, Sheet

W = 0.10


def H(hid, uv, pos, grip=True, q=(0.0, 0.0, 0.0, 1.0)):
    return HandleState(hid, np.array(uv, float), np.array(pos, float), np.array(q, float), grip)


def kinetic(sheet):
    return 0.5 * float(np.sum(sheet.mesh.mass[:, None] * sheet.V ** 2))


def test_two_corners_settle_to_rest_and_handles_are_met():
    s = Sheet.rectangle(W, W, SheetConfig(geometric=False, table=False, self_collision=False))
    s.X[:, 2] = 0.05
    handles = [H("a", (0, 0), (0, 0, 0.05)), H("b", (W, 0), (W, 0, 0.05))]
    s.set_handles(handles)
    ke = []
    for _ in range(240):
        r = s.step()
        assert r.ok, r.reason
        ke.append(kinetic(s))
    assert max(ke[:30]) > 1e-7          # it moved (sagged) ...
    assert ke[-1] < 1e-12               # ... and came to rest
    for h in handles:
        v = s.grips[h.id].vertex
        assert np.array_equal(s.X[v], h.position)  # hard constraints are met exactly
    far = np.abs(s.mesh.P[:, 1] - W) < 1e-9
    assert np.all(s.X[far, 2] < 0.05 - 0.005)      # the free edge hangs down


def _edge_handles(s, closer):
    """Handles on every boundary vertex of the left and right edges, moved `closer` each."""
    P = s.mesh.P
    out = []
    for v in np.nonzero((P[:, 0] < 1e-9) | (P[:, 0] > W - 1e-9))[0]:
        side = 1.0 if P[v, 0] < W / 2 else -1.0
        out.append(H(f"e{v}", P[v], (P[v, 0] + side * closer, P[v, 1], 0.05)))
    return out


def test_compressed_sheet_buckles_out_of_plane_instead_of_compressing():
    s = Sheet.rectangle(W, W, SheetConfig(geometric=False, table=False, self_collision=False, gravity=0.0))
    s.X[:, 2] = 0.05
    s.X[:, 2] += 1e-4 * np.sin(np.pi * s.mesh.P[:, 0] / W)  # the imperfection every real sheet has
    frames = 90
    for k in range(frames + 60):
        f = min(k / frames, 1.0)
        s.set_handles(_edge_handles(s, 0.05 * W * f))  # each edge 5 %: 10 % closer in all
        r = s.step()
        assert r.ok, r.reason
    mid = np.abs(s.mesh.P[:, 0] - W / 2) < 0.2 * W
    rise = float(np.max(np.abs(s.X[mid, 2] - 0.05)))
    # Arc height of an inextensible strip of length W whose ends are 0.9 W apart
    # (circular arc): sin(a)/a = 0.9, h = W/(2a) (1 - cos a).
    a = brentq(lambda t: np.sin(t) / t - 0.9, 1e-3, np.pi - 1e-3)
    arc = W / (2 * a) * (1 - np.cos(a))
    strain = s.mesh.edge_strain(s.X)
    compression = float(np.mean(np.maximum(-strain, 0.0)))
    print(f"buckle rise {rise * 1000:.2f} mm = {rise / arc:.2f} of the inextensible arc {arc * 1000:.2f} mm; "
          f"mean in-plane edge compression {compression * 100:.3f} %")
    assert rise >= 0.25 * arc
    assert compression <= 0.02


def test_sheet_dropped_on_the_table_rests_without_penetration():
    cfg = SheetConfig(geometric=False, table_height=0.0)
    s = Sheet.rectangle(W, W, cfg)
    s.X[:, 2] = 0.02 + 0.005 * s.mesh.P[:, 0] / W  # tilted, 2 cm up
    lowest = []
    for _ in range(150):
        r = s.step()
        assert r.ok, r.reason
        lowest.append(float(np.min(s.X[:, 2])))
    assert min(lowest) > 0.0                          # never through the table
    assert np.max(s.X[:, 2]) < cfg.contact_thickness  # lying on it
    assert kinetic(s) < 1e-10
    assert len(r.table_contacts) == len(s.X)


def _segment_hits_triangle(p, q, a, b, c):
    """Segment pq crosses triangle abc (Möller–Trumbore, strict interior)."""
    d = q - p
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = e1 @ h
    if abs(det) < 1e-20:
        return False
    f = 1.0 / det
    s = p - a
    u = f * (s @ h)
    qv = np.cross(s, e1)
    v = f * (d @ qv)
    t = f * (e2 @ qv)
    return 1e-9 < u and 1e-9 < v and u + v < 1 - 1e-9 and 1e-9 < t < 1 - 1e-9


def self_intersections(X, F, edges):
    count = 0
    for a, b in edges:
        for t in F:
            if a in t or b in t:
                continue
            if _segment_hits_triangle(X[a], X[b], *X[t]):
                count += 1
    return count


@pytest.mark.parametrize("edge_contact", [False, True])
def test_folding_onto_itself_does_not_self_intersect(edge_contact):
    s = Sheet.rectangle(W, 0.04, SheetConfig(geometric=False, rho_int=8000.0, edge_contact=edge_contact))
    # Hold the left edge on the table; carry the right edge over onto the left half,
    # the fingers turning it over (about y) as a hand would.
    frames = 150
    contacts = 0
    for k in range(frames + 60):
        f = min(k / frames, 1.0)
        ang = np.pi * f
        x = 0.55 * W + 0.45 * W * np.cos(ang)
        z = 0.0009 + (W / 2) * np.sin(ang) * 0.6  # ends 0.9 mm up: on the lower layer
        turn = (0.0, np.sin(-ang / 2), 0.0, np.cos(-ang / 2))
        s.set_handles([H("p", (W, 0.0), (x, 0.0, z), q=turn), H("q", (W, 0.04), (x, 0.04, z), q=turn),
                       H("a", (0, 0), (0, 0, 0.0003)), H("b", (0, 0.04), (0, 0.04, 0.0003))])
        r = s.step()
        assert r.ok, r.reason
        contacts = max(contacts, len(r.self_contacts))
        if k % 10 == 0:
            assert self_intersections(s.X, s.mesh.F, s.mesh.edges) == 0, f"frame {k}"
            assert len(find_crossings(s.X, s.mesh.F, s.mesh.edges)) == 0
    top = s.mesh.P[:, 0] > 0.6 * W
    assert np.max(s.X[top, 0]) < 0.5 * W                 # the right part is over the left half
    assert np.min(s.X[:, 2]) > 0.0
    assert r.newton_iterations < 10  # at rest, folded, the solve is quiet
    assert self_intersections(s.X, s.mesh.F, s.mesh.edges) == 0
    assert contacts > 0                                  # and the layers touched


def test_bad_handles_are_rejected_and_change_nothing():
    s = Sheet.rectangle(W, W)
    with pytest.raises(HandleError, match="non-finite"):
        s.set_handles([H("a", (0, 0), (np.nan, 0, 0))])
    with pytest.raises(HandleError, match="outside the sheet"):
        s.set_handles([H("a", (0.2, 0.0), (0, 0, 0))])
    with pytest.raises(HandleError, match="duplicate"):
        s.set_handles([H("a", (0, 0), (0, 0, 0)), H("a", (W, 0), (0, 0, 0))])
    assert not s.handles and not s.grips


def test_a_failing_step_is_rolled_back():
    s = Sheet.rectangle(W, W, SheetConfig(geometric=False, table=False, self_collision=False, max_substep_halvings=1,
                                          newton_iterations=2))
    s.set_handles([H("a", (0, 0), (0, 0, 0))])
    s.step()
    before = s.X.copy()
    s.X[5, 0] = np.nan  # a corrupted state: every attempt yields non-finite values
    s.V[5, 0] = np.nan
    corrupt = s.X.copy()
    r = s.step()
    assert not r.ok and r.reason
    assert np.array_equal(s.X, corrupt, equal_nan=True)  # nothing new was accepted
    s.X, s.V = before, np.zeros_like(before)             # the caller restores, stepping goes on
    assert s.step().ok


def _fold_dragging_the_fingers_through(collision_check: bool) -> Sheet:
    # The same fold, but the fingers keep their tangent planes horizontal while
    # turning the edge over: their control vertices are dragged through the
    # lower layer.
    s = Sheet.rectangle(W, 0.04, SheetConfig(geometric=False, rho_int=8000.0, collision_check=collision_check))
    for k in range(150):
        ang = np.pi * min(k / 120, 1.0)
        x = 0.55 * W + 0.45 * W * np.cos(ang)
        z = 0.0009 + (W / 2) * np.sin(ang) * 0.6
        s.set_handles([H("p", (W, 0.0), (x, 0.0, z)), H("q", (W, 0.04), (x, 0.04, z)),
                       H("a", (0, 0), (0, 0, 0.0003)), H("b", (0, 0.04), (0, 0.04, 0.0003))])
        assert s.step().ok
    return s


def test_fingers_that_force_a_layer_through_win_without_the_check_and_the_crossing_is_detected():
    # Handles are hard constraints, so without the collision check they win; the
    # crossing query (numba) must see what the brute-force check sees.
    s = _fold_dragging_the_fingers_through(False)
    brute = self_intersections(s.X, s.mesh.F, s.mesh.edges)
    fast = find_crossings(s.X, s.mesh.F, s.mesh.edges)
    assert brute > 0 and len(fast) == brute


def test_with_the_check_fingers_that_would_force_a_layer_through_are_held_short_and_counted():
    # 14 crossing triangle pairs without the check at the end of the fold, 4 with it:
    # the edge pairs pressed together have no barrier and close a tenth of their gap a
    # step (docs/limits.md)
    without = count_crossings(*(lambda s: (s.X, s.mesh.F))(_fold_dragging_the_fingers_through(False)))
    s = _fold_dragging_the_fingers_through(True)
    assert s.solver.held_moves > 0
    assert count_crossings(s.X, s.mesh.F) <= without / 3


def test_release_and_regrip():
    s = Sheet.rectangle(W, W, SheetConfig(geometric=False, self_collision=False))
    s.set_handles([H("a", (0, 0), (0, 0, 0.03))])
    for _ in range(30):
        s.step()
    assert "a" in s.grips
    s.set_handles([H("a", (0, 0), (0, 0, 0.03), grip=False)])
    for _ in range(60):
        assert s.step().ok
    assert "a" not in s.grips and np.max(s.X[:, 2]) < 0.03  # it fell
    s.set_handles([H("a", (W, W), (W, W, 0.02))])
    for _ in range(20):
        s.step()
    assert np.array_equal(s.X[s.grips["a"].vertex], [W, W, 0.02])


def test_same_inputs_same_frames():
    def run():
        s = Sheet.rectangle(W, W, SheetConfig(geometric=False, seed=3))
        out = []
        for k in range(40):
            s.set_handles([H("a", (0, 0), (0.001 * k, 0, 0.0005 + 0.001 * k)), H("b", (W, 0), (W, 0, 0.0005))])
            s.step()
            out.append(s.X.copy())
        return np.array(out)

    assert np.array_equal(run(), run())


def _squeeze(exact: bool, frames: int = 60):
    """test_compressed_sheet_buckles…'s set-up with Newton's Hessian chosen: the sheet, the
    iterations a frame, and how many times the exact Hessian was refused (factorisations
    the solver counts as refused: not positive definite)."""
    cfg = SheetConfig(geometric=False, table=False, self_collision=False, gravity=0.0, exact_hessian=exact)
    s = Sheet.rectangle(W, W, cfg)
    s.X[:, 2] = 0.05 + 1e-4 * np.sin(np.pi * s.mesh.P[:, 0] / W)
    its = []
    for k in range(frames):
        s.set_handles(_edge_handles(s, 0.05 * W * min(k / 40, 1.0)))
        r = s.step()
        assert r.ok, r.reason
        its.append(r.newton_iterations)
    return s, float(np.mean(its)), s.solver.refused_factorizations   # one solver: no S_P rebuild


def test_the_exact_hessian_in_newtons_tail_ends_the_slow_linear_tail():
    """exact_tail: the projected Hessian while the steps are large (it decides where the
    sheet buckles), the exact one (where positive definite) once they are under 10 µm.
    On progressive_crumple with pressing fingers (15 mm tangent-plane patches), the first
    frame from 150 on that the projected Newton ends at its 40-iteration cap creeping
    under 10 µm steps (at ~0.98 per iteration) converges with the exact tail. Capped
    frames whose steps stay above 10 µm are not that tail: there exact_tail never takes
    over and the frame is the same bit for bit (frame 155; 27 of the 73 capped frames
    of 150-249 converge sooner with it)."""
    import copy

    from paper_ros.run.core_run import run_scenario
    from paper_ros.io.scenario import load_scenario

    sc = load_scenario(REPO / "config" / "scenarios" / "progressive_crumple.yaml")
    # (edge contact off: the frame of this creep was found without it; with it the capped
    # frames' tails are the contact pairs' as well, which the exact stretching Hessian
    # does not change)
    # (chord iterations off: they are the other remedy for that tail, tested below; the
    # collision check off: it shortens steps of its own, and these frames were found without it)
    sheet, _ = run_scenario(sc, frames=150, exact_tail=0.0, grip_radius=0.015, edge_contact=False,
                            newton_chord_every=1, collision_check=False)
    for k in range(150, 250):
        s0 = copy.deepcopy(sheet)
        _, (r0,) = run_scenario(sc, sheet=s0, start=k, frames=k + 1)
        if r0.newton_iterations == sheet.cfg.newton_iterations and not r0.converged:
            s1 = copy.deepcopy(sheet)
            s1.solver.p["exact_tail"] = 1e-5
            _, (r1,) = run_scenario(sc, sheet=s1, start=k, frames=k + 1)
            if not np.array_equal(s1.X, s0.X):       # the exact tail took over
                break
        sheet = s0
    else:
        pytest.fail("no frame of 150-249 ends at the iteration cap in steps under 10 µm")
    assert r1.converged and r1.newton_iterations < r0.newton_iterations, (k, r0.newton_iterations,
                                                                         r1.newton_iterations)
    # the same sheet, but for what the creep had left (µm steps shrinking by 0.98 go ~50 steps
    # further: 0.58 mm on this frame)
    assert np.max(np.abs(s1.X - s0.X)) < 1e-3


def test_chord_iterations_reach_the_fresh_newtons_sheet_with_far_fewer_factorisations():
    """newton_chord_every: in the projected Newton's slow tail (full steps under
    newton_chord_below) the factor is reused for up to that many iterations. On
    progressive_crumple's frames 150-159 (four of them at the 40-iteration cap, creeping
    in µm steps) each frame, from the same state, ends within 2 µm of the Newton that
    refactors every iteration, in as many iterations or at most one more, and the ten
    frames take under half its factorisations (0.5 µm and 108 of 271 when measured)."""
    import copy

    from paper_ros.run.core_run import run_scenario
    from paper_ros.io.scenario import load_scenario

    sc = load_scenario(REPO / "config" / "scenarios" / "progressive_crumple.yaml")
    sheet, _ = run_scenario(sc, frames=150, newton_chord_every=1)
    factors = {1: 0, 8: 0}
    for k in range(150, 160):
        ends = {}
        for every in (1, 8):
            s = copy.deepcopy(sheet)
            s.solver.p["chord_every"] = every
            sol = s.solver                         # the frame's physics runs on it (a rebuild after
            before = sol.factorizations             # it makes the next frame's solver)
            _, (r,) = run_scenario(sc, sheet=s, start=k, frames=k + 1)
            assert r.ok
            factors[every] += sol.factorizations - before
            ends[every] = (s, r.newton_iterations)
        (fresh, it_fresh), (chord, it_chord) = ends[1], ends[8]
        assert it_fresh <= it_chord <= it_fresh + 1, (k, it_fresh, it_chord)
        assert np.max(np.abs(chord.X - fresh.X)) < 2e-6, k
        sheet = fresh
    assert factors[1] >= 10, factors                # refactoring every iteration: some each frame
    assert factors[8] < factors[1] / 2, factors


def test_exact_hessian_newton_reaches_the_same_sheet_in_fewer_iterations():
    """exact_hessian: the exact stretching Hessian where it is positive definite (refused
    and replaced by the projected one where compression makes it indefinite): the
    same equilibria, fewer Newton iterations; the sparse LDLᵀ must tell an indefinite
    matrix from a positive definite one."""
    s0, it0, refused0 = _squeeze(False)
    s1, it1, refused1 = _squeeze(True)
    assert refused0 == 0 and refused1 > 0          # the fallback was exercised
    assert it1 < it0
    assert np.max(np.abs(s1.X - s0.X)) < 1e-5      # m: both solve to 1 µm steps


def test_the_contact_hessian_enters_the_newton_solve_whole():
    """Touching self-contact pairs add their rank-one Gauss–Newton Hessians u uᵀ
    (vertex and face corners coupled, anywhere in the factor's order) to the factored
    solve by Woodbury: the result is the dense solve of A + Σ u uᵀ."""
    s = Sheet.rectangle(W, W, SheetConfig(geometric=False))
    s.set_handles([H("a", [0.0, 0.0], [0.0, 0.0, 0.0005])])
    s.step()
    sol = s.solver
    n = len(s.X)
    X = s.X + 1e-4 * np.random.default_rng(0).standard_normal(s.X.shape)
    sol.held = s.held_mask()
    sol._psd = True                                         # the projected Hessian: positive definite
    sol._energy(X, True)
    rng = np.random.default_rng(1)
    k = 4
    sol._u_idx = rng.choice(n, size=(k, 4), replace=False)
    sol._u_idx[0, 1] = -1                                   # a held corner: no entries
    sol._u_val = rng.standard_normal((k, 4, 3)) * 30.0
    sol._u_count = k
    fixed3 = np.repeat(sol.held, 3)
    diag = 3600.0 * sol.mass3
    rhs = rng.standard_normal(3 * n)
    sol.system.factor(sol.vals, diag, fixed3, None)
    x = sol.system.apply_low_rank(rhs, sol._u_idx, sol._u_val, k)
    A = sol.system.to_dense(sol.vals) + np.diag(diag)      # the Hessian assembled in the factor's blocks
    for j in range(k):
        u = np.zeros(3 * n)
        for a in range(4):
            if sol._u_idx[j, a] >= 0:
                u[3 * sol._u_idx[j, a]:3 * sol._u_idx[j, a] + 3] = sol._u_val[j, a]
        A += np.outer(u, u)
    free = ~fixed3
    ref = np.zeros(3 * n)
    ref[free] = np.linalg.solve(A[np.ix_(free, free)], rhs[free])
    assert np.allclose(x, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())
    assert np.all(x[fixed3] == 0.0)


def test_the_whole_contact_hessian_takes_fewer_newton_iterations(monkeypatch):
    """The per-vertex blocks alone stiffen a touching pair against moving together (a
    layer carrying its contact along converges linearly); with the rank-one terms
    free_play, whose layers touch and slide as it is folded (388 pair-frames), needs a
    quarter fewer iterations. (Without the collision check, whose shortened and ended
    steps would be counted with them.)"""
    from paper_ros.run.core_run import run_scenario
    from paper_ros.sheet.physics.integrator import ImplicitEuler

    scenario = REPO / "config" / "scenarios" / "free_play.yaml"
    its = {}
    for whole in (False, True):
        monkeypatch.setattr(ImplicitEuler, "RANK_ONE_CONTACT", whole)
        _, reports = run_scenario(scenario, collision_check=False)
        assert all(r.ok for r in reports)
        its[whole] = sum(r.newton_iterations for r in reports)
    assert its[True] <= 0.9 * its[False], its


def test_a_pinching_finger_holds_its_point_only_and_a_pressing_one_its_plane():
    """grip_radius 0: the finger pinches (its vertex alone is held); the default presses
    (tangent-plane controls around it, Sec. 2.3.1). A negative radius is refused."""
    handle = [H("c", (0, 0), (0, 0, 0.01))]
    pinch = Sheet.rectangle(W, W, SheetConfig(geometric=False, grip_radius=0.0))
    press = Sheet.rectangle(W, W, SheetConfig(geometric=False))
    for s in (pinch, press):
        s.set_handles(handle)
    assert len(pinch.grips["c"].controls) == 0 and pinch.held_mask().sum() == 1
    assert len(press.grips["c"].controls) == 2 and press.held_mask().sum() == 3   # a corner: its two border neighbours
    with pytest.raises(ValueError, match="grip_radius"):
        SheetConfig.from_dict({"grip_radius": -0.01})


def test_a_geometric_move_through_another_layer_is_put_back_and_the_rest_kept():
    """revert_new_crossings (the isometric projection's contact guard): the vertices of
    a crossing the move made go back; a crossing already there and far moves stay."""
    from paper_ros.sheet.contact.proximity import revert_new_crossings
    from paper_ros.geometry.topology import build_topology

    X0 = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0],                  # A, flat
                   [0.2, 0.2, 0.1], [0.2, 0.2, 0.3], [0.5, 0.2, 0.3],  # B, above A
                   [5, 0, 0], [6, 0, 0], [5, 1, 0]], float)          # C, far away
    F = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    edges = build_topology(F, len(X0)).edges
    X1 = X0.copy()
    X1[3, 2] = -0.1                                                  # B's corner pushed through A
    X1[6] += (0.0, 0.0, 0.01)
    X, back = revert_new_crossings(X0, X1, F, edges)
    assert len(find_crossings(X1, F, edges)) > 0
    assert len(find_crossings(X, F, edges)) == 0
    assert back.sum() == 6 and np.array_equal(X[:6], X0[:6]) and np.array_equal(X[6:], X1[6:])
    # a crossing X0 already has is not the move's: nothing goes back for it
    X, back = revert_new_crossings(X1, X1 + (0.0, 0.0, 0.0), F, edges)
    assert not back.any() and np.array_equal(X, X1)


def test_the_pairwise_crossing_test_lists_what_find_crossings_lists():
    """crossing_pairs (revert_new_crossings asks it about X0 for the pairs the move has)
    answers for each (edge, triangle) exactly as find_crossings' broad and narrow phase
    do: on a sheet crumpled by noise of its mean edge length, every pair."""
    from paper_ros.sheet.contact.proximity import crossing_pairs

    s = Sheet.rectangle(W, W, SheetConfig(geometric=False))
    F, edges = s.mesh.F, s.mesh.edges
    rng = np.random.default_rng(3)
    X = s.X + rng.normal(0.0, float(np.mean(s.mesh.rest_length)), s.X.shape)
    listed = {tuple(p) for p in find_crossings(X, F, edges).tolist()}
    assert len(listed) > 20
    pairs = np.array([(e, t) for e in range(len(edges)) for t in range(len(F))], np.int64)
    said = crossing_pairs(X, F, edges, pairs)
    assert {tuple(p) for p in pairs[said].tolist()} == listed
