"""The continuous collision check (sheet/contact/ccd.py) and the intersection-free
stepping it gives the implicit solve (collision_check)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import REPO
from paper_ros.run.core_run import run_scenario
from paper_ros.sheet.contact.ccd import FLOOR, KEEP, safe_fraction
from paper_ros.sheet.contact.crossings import count_crossings
from paper_ros.sheet.physics.frame_step import solver_params
from paper_ros.sheet.physics.integrator import ImplicitEuler
from paper_ros.sheet.physics.physical_mesh import PhysicalMesh
from paper_ros.sheet.config import SheetConfig
from paper_ros.material import PRESETS

TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)


def test_a_point_driven_through_a_triangle_stops_short_keeping_its_share_of_the_gap():
    X = np.r_[TRIANGLE, [[0.2, 0.2, 1.0]]]
    D = np.zeros_like(X)
    D[3, 2] = -2.0                                 # through the triangle at α = 0.5
    a = safe_fraction(X, D, np.array([[0, 1, 2]]), np.array([[0, 1], [1, 2], [2, 0]]), X)
    gap = X[3, 2] + a * D[3, 2]
    assert 0.0 < a < 0.5
    assert KEEP * 1.0 * 0.99 <= gap <= KEEP * 1.0 * 1.1    # what it may close, and not much less


def test_an_edge_driven_through_an_edge_stops_short_and_a_rigid_motion_is_free():
    X = np.array([[-1, 0, 1], [1, 0, 1], [0, -1, 0], [0, 1, 0]], float)
    E = np.array([[0, 1], [2, 3]])
    D = np.zeros_like(X)
    D[:2, 2] = -2.0
    a = safe_fraction(X, D, np.zeros((0, 3), np.int64), E, X)
    assert 0.0 < a < 0.5 and 1.0 + a * D[0, 2] >= KEEP * 0.99
    rigid = np.tile([0.5, 0.3, -0.7], (4, 1))       # everything together: nothing comes closer
    assert safe_fraction(X, rigid, np.zeros((0, 3), np.int64), E, X) == 1.0
    apart = np.zeros_like(X)
    apart[:2, 2] = 0.5                             # moving away
    assert safe_fraction(X, apart, np.zeros((0, 3), np.int64), E, X) == 1.0


def test_a_pair_closer_than_the_floor_closes_by_a_tenth_of_its_reference_gap_at_most():
    d = 0.1 * FLOOR
    X = np.r_[TRIANGLE, [[0.2, 0.2, d]]]
    D = np.zeros_like(X)
    D[3, 2] = -2 * d
    a = safe_fraction(X, D, np.array([[0, 1, 2]]), np.array([[0, 1], [1, 2], [2, 0]]), X)
    assert 0.9 * d * 0.99 <= X[3, 2] + a * D[3, 2] < d


def _two_triangle_solver():
    """Two separate triangles of one S_P: one flat on z = 0.01, one above it, its corner 3
    held (a finger) and everything else free."""
    P = np.array([[0, 0], [0.02, 0], [0, 0.02], [0.05, 0], [0.07, 0], [0.05, 0.02]], float)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    cfg = SheetConfig(table=False, gravity=0.0, collision_check=True)
    mat = PRESETS[cfg.paper]
    mesh = PhysicalMesh.build(P, F, mat.grammage, mat.bending_stiffness)
    solver = ImplicitEuler(mesh, solver_params(cfg, mat))
    X = np.array([[0, 0, 0.01], [0.02, 0, 0.01], [0, 0.02, 0.01],
                  [0.004, 0.004, 0.012], [0.024, 0.004, 0.012], [0.004, 0.024, 0.012]], float)
    return solver, mesh, X


def test_a_handle_that_would_drive_a_layer_through_another_is_held_short_and_counted():
    solver, mesh, X = _two_triangle_solver()
    fixed = np.zeros(6, bool)
    fixed[3:] = True                               # the upper triangle held whole, pushed down through
    targets = X.copy()
    targets[3:, 2] -= 0.004
    r = solver.step(X, np.zeros_like(X), fixed, targets, 1 / 60)
    assert r.ok
    assert solver.held_moves == 1
    assert count_crossings(r.X, mesh.F) == 0
    assert np.all(r.X[3:, 2] > r.X[0, 2])          # still above the lower layer


@pytest.mark.parametrize("name", ["cylinder_second_bend"])
def test_a_session_stays_free_of_crossings_with_the_check_and_not_without(name):
    """cylinder_second_bend's second bend lays the sheet on itself: without the check its
    physics takes layers through each other in dozens of frames."""
    counts = {}
    for on in (False, True):
        seen = []
        run_scenario(REPO / "config" / "scenarios" / f"{name}.yaml", collision_check=on,
                     on_frame=lambda k, s, r: seen.append(count_crossings(s.X, s.mesh.F)))
        counts[on] = seen
    assert sum(counts[False]) > 0
    assert sum(counts[True]) == 0
