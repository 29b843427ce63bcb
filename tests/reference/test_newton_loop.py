"""The Newton loop compiled in one numba call (physics/newton_loop.py) against its
Python formulation (tests/reference/newton_python.py): the same steps, bit for bit."""
from __future__ import annotations

import hashlib

import numpy as np
import pytest

from conftest import REPO
from paper_ros.run.core_run import run_scenario
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.physics.integrator import ImplicitEuler
from paper_ros.sheet.sheet import HandleState, Sheet
from paper_ros.linalg.sparse_ldl import SparseSystem
from reference.newton_python import PythonNewtonEuler

SCENARIOS = REPO / "config" / "scenarios"
SOLVER_SITE = "paper_ros.sheet.sheet.ImplicitEuler"          # where the sheet makes its solvers


def _session(monkeypatch, compiled: bool, name: str, frames: int, **overrides) -> tuple[list, list, dict]:
    """Per frame: the positions' digest and Newton iterations; and what the solver met."""
    if not compiled:
        monkeypatch.setattr(SOLVER_SITE, PythonNewtonEuler)
    digests, iterations = [], []
    seen = {"contact pairs": 0, "Woodbury solves": 0, "friction vertices": 0, "factorisations": 0,
            "refused": 0}
    last = {}                                               # the solver the next frame's physics runs on
    woodbury = SparseSystem.apply_low_rank

    def counted(self, *a, **kw):                            # the Python loop's solves with rank-one contact
        seen["Woodbury solves"] += 1
        return woodbury(self, *a, **kw)
    monkeypatch.setattr(SparseSystem, "apply_low_rank", counted)

    def on_frame(k, sheet, report):
        digests.append(hashlib.sha1(sheet.X.tobytes() + sheet.V.tobytes()).hexdigest())
        iterations.append(report.newton_iterations)
        if last:
            seen["factorisations"] += last["solver"].factorizations - last["count"]
            seen["refused"] += last["solver"].refused_factorizations - last["refused"]
        sol = sheet.solver
        last.update(solver=sol, count=sol.factorizations, refused=sol.refused_factorizations)
        seen["contact pairs"] += len(sol.contacts)
        seen["friction vertices"] += len(sol.fr_idx)

    run_scenario(SCENARIOS / f"{name}.yaml", frames=frames, on_frame=on_frame, **overrides)
    return digests, iterations, seen


@pytest.mark.parametrize("name, frames, overrides", [
    ("free_play", 100, {}),                                 # self-contact, friction, chord steps, remeshing
    ("cylinder_second_bend", 90, {"exact_hessian": True}),  # the exact Hessian and its projected fallback
])
def test_the_compiled_loop_takes_the_python_loops_steps_bit_for_bit(monkeypatch, name, frames, overrides):
    ref, ref_it, seen = _session(monkeypatch, False, name, frames, **overrides)
    out, out_it, out_seen = _session(monkeypatch, True, name, frames, **overrides)
    assert len(ref) == len(out) == frames
    first = next((k for k, (a, b) in enumerate(zip(ref, out)) if a != b), None)
    assert first is None, f"frame {first} differs"
    assert out_it == ref_it
    assert out_seen["factorisations"] == seen["factorisations"] > 0
    assert out_seen["refused"] == seen["refused"]
    if overrides.get("exact_hessian"):
        assert seen["refused"] > 0, seen                    # the projected fallback was taken
    assert sum(ref_it) > 3 * frames                         # Newton had work to do
    if not overrides:
        assert seen["contact pairs"] > 0 and seen["Woodbury solves"] > 0 and seen["friction vertices"] > 0, seen


def test_the_compiled_loop_refuses_a_bad_step_as_the_python_loop_does(monkeypatch):
    """A velocity that is not finite: both loops refuse the step with the same reason and
    hand back the step's start."""
    s = Sheet.rectangle(0.05, 0.05, SheetConfig(geometric=False))
    s.set_handles([HandleState("a", np.zeros(2), np.array([0.0, 0.0, 0.002]))])
    s.step()
    sol = s.solver
    fixed = s.held_mask()
    V0 = s.V.copy()
    V0[3, 1] = np.nan
    results = [cls(s.mesh, sol.p).step(s.X.copy(), V0, fixed, s.X.copy(), 1.0 / 60.0)
               for cls in (PythonNewtonEuler, ImplicitEuler)]
    py, nb = results
    assert not py.ok and not nb.ok
    assert nb.reason == py.reason and nb.reason.startswith("linear solve failed")
    assert nb.iterations == py.iterations
    assert np.array_equal(nb.X, s.X) and np.array_equal(py.X, s.X)
