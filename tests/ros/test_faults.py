"""Faults inside the graph, over real DDS: a step the handles make impossible
is rolled back and reported on /diagnostics while the simulation keeps
publishing; a recorder that cannot write says why and keeps running."""
from __future__ import annotations

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from paper_msgs.msg import Handles
from rclpy.node import Node

from paper_ros.ros.nodes.recorder_node import RecorderNode
from paper_ros.ros.nodes.simulation_node import SimulationNode
from paper_ros.ros.topics import DIAGNOSTICS, HANDLES, MESH, STATE_QOS
from test_simulation_node import Collector, handles_msg


class Diagnostics:
    def __init__(self, harness):
        self.node = Node("diag_listener", context=harness.context)
        harness.executor.add_node(self.node)
        self.got: list[DiagnosticStatus] = []
        self.node.create_subscription(DiagnosticArray, DIAGNOSTICS, lambda m: self.got.extend(m.status), STATE_QOS)

    def of(self, name: str) -> list[DiagnosticStatus]:
        return [s for s in self.got if s.name == name]


def pulled_apart(t: float, d: float) -> Handles:
    return handles_msg(t, [("a", (0, 0), (-d, 0, 0.0005)), ("b", (0.1, 0.1), (0.1 + d, 0.1, 0.0005))])


def test_handles_pulled_apart_beyond_the_sheet_roll_the_step_back_and_say_so(harness):
    sim = harness.add(SimulationNode, lockstep=True, self_collision=False, geometric=False)
    diag = Diagnostics(harness)
    c = Collector(harness)
    # Apart by 2 × 0.1 m a frame (6 m/s, under the speed limit), then back.
    c.queue = [pulled_apart(k / 60, d) for k, d in enumerate([0.0, 0.1, 0.2, 0.3, 0.1, 0.0])]
    harness.spin_until(lambda: diag.of("paper_ros: simulation"), what="a first diagnostics report")
    n = harness.lockstep(c, [(sim, HANDLES), (c, MESH, sim)])
    assert n == 6 and len(c.mesh) == 6                       # every frame still published
    harness.spin_until(lambda: any(s.level == DiagnosticStatus.ERROR for s in diag.of("paper_ros: simulation")),
                       what="an ERROR diagnostic")
    err = next(s for s in diag.of("paper_ros: simulation") if s.level == DiagnosticStatus.ERROR)
    assert "rolled back" in err.message and "max_mean_strain" in err.message
    values = {kv.key: kv.value for kv in err.values}
    assert int(values["steps_failed"]) >= 1
    assert sim.steps_failed == 4                              # frames 1–4 ask for too much
    X = [np.asarray(m.vertices).reshape(-1, 3) for m in c.mesh]
    assert all(np.array_equal(X[k], X[0]) for k in (1, 2, 3, 4))   # the last good state, kept
    assert sim.last_report.ok                                # frame 5, back in reach, stepped
    # Once the handles are back within reach the sheet steps again, and the next report is OK.
    sim.status.now()
    harness.spin_until(lambda: diag.of("paper_ros: simulation")[-1].level == DiagnosticStatus.OK,
                       what="an OK diagnostic after recovery")


def test_a_recorder_on_a_full_disk_stops_recording_says_why_and_keeps_running(harness):
    rec = harness.add(RecorderNode, output="/dev/full", topics=[HANDLES], flush_interval=0.05)
    diag = Diagnostics(harness)
    c = Collector(harness)
    c.queue = [pulled_apart(k / 60, 0.0) for k in range(20)]
    harness.spin_until(lambda: c.pub.get_subscription_count() >= 1, what="the recorder to subscribe")
    while c.step():
        harness.spin_for(0.02)
    harness.spin_until(lambda: rec.write_error, what="the write to fail")
    assert "No space left" in rec.write_error
    harness.spin_until(lambda: any(s.level == DiagnosticStatus.ERROR for s in diag.of("paper_ros: recorder")),
                       what="the recorder's ERROR diagnostic")
    before = len(diag.of("paper_ros: recorder"))
    harness.spin_until(lambda: len(diag.of("paper_ros: recorder")) > before, what="the recorder still reporting")
    harness.spin_until(lambda: rec.message_count(HANDLES) + rec.not_recorded == 20, what="all 20 accounted for")


def test_a_recorder_refuses_an_unwritable_path_with_the_reason(harness, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(OSError, match="cannot write .*a_file/x.mcap"):
        harness.add(RecorderNode, output=str(blocker / "x.mcap"))


def test_rejections_are_logged_once_per_cause_and_period(harness):
    sim = harness.add(SimulationNode, lockstep=True, self_collision=False, geometric=False)
    logged = [sim.log_rejection("speed", "x") for _ in range(50)] + [sim.log_rejection("stale", "y")]
    assert logged[0] and not any(logged[1:50])      # a flood of one cause: one line a second
    assert logged[50]                               # the first of another cause is not hidden by it
    assert sim._rejection_log["speed"][1] == 49     # and the next line of the flood says how many it hid


def lift(s, z):
    from paper_ros.sheet.handles import HandleState
    s.set_handles([HandleState("a", np.array([0.0, 0.0]), np.array([0.0, 0.0, z])),
                   HandleState("b", np.array([0.1, 0.1]), np.array([0.1, 0.1, 0.0005]))])
    return s.step()


def test_a_huge_time_step_keeps_the_sheet_finite_and_unstretched():
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    s = Sheet.rectangle(0.1, 0.1, SheetConfig(frame_dt=2.0, geometric=False))
    for k in range(4):
        r = lift(s, 0.02 * k)
        assert np.all(np.isfinite(s.X)) and (r.ok or r.reason)
        assert r.strain_mean < 0.05


def test_inverted_triangles_do_not_break_the_step():
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    s = Sheet.rectangle(0.1, 0.1, SheetConfig(geometric=False))
    lift(s, 0.0005)
    right = s.mesh.P[:, 0] > 0.05
    s.X[right, 0] = 0.1 - s.X[right, 0]          # the right half mirrored onto the left: every triangle flipped
    for _ in range(3):
        r = lift(s, 0.0005)
        assert r.ok and np.all(np.isfinite(s.X)) and r.strain_mean < 0.1
    # the two halves are folded onto each other, in contact: the second frame may settle
    # with the layers pressed apart (6.6 % with the whole contact Hessian), the third has let go
    assert r.strain_mean < 0.05


def test_a_diverging_step_is_retried_with_more_substeps_then_rolled_back():
    from paper_ros.sheet.config import SheetConfig
    from paper_ros.sheet.sheet import Sheet
    s = Sheet.rectangle(0.1, 0.1, SheetConfig(geometric=False))
    lift(s, 0.0005)
    X0, V0 = s.X.copy(), s.V.copy()
    kh = s.mesh.kh.copy()
    s.mesh.kh[:] = np.nan                        # a poisoned stiffness: every solve now produces NaN
    r = lift(s, 0.01)
    assert not r.ok and r.reason
    assert r.substeps == s.cfg.substeps * 2 ** s.cfg.max_substep_halvings         # the last retry's substeps
    assert np.array_equal(s.X, X0) and np.array_equal(s.V, V0)                   # the last good state, exactly
    s.mesh.kh[:] = kh
    assert lift(s, 0.01).ok                                                      # and it goes on
