"""The one-process harness: lockstep determinism, waits, node lifecycle."""
from __future__ import annotations

import pytest

from paper_ros.ros.harness import Harness, HarnessTimeout
from paper_ros.io.bag import BagReader
from paper_ros.ros.nodes.recorder_node import RecorderNode
from paper_ros.ros.nodes.script_node import ScriptNode
from paper_ros.ros.topics import HANDLES
from paper_ros.ros.sessions import record_scenario, same_messages


def test_lockstep_runs_are_identical(tmp_path, scenarios_dir):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    record_scenario(scenarios_dir / "two_corner_lift.yaml", a)
    record_scenario(scenarios_dir / "two_corner_lift.yaml", b)
    assert same_messages(a, b)
    assert sum(t.message_count for t in BagReader(a).topics().values()) == 181


def test_lockstep_stops_after_frames(harness, tmp_path, scenarios_dir):
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "two_corner_lift.yaml"), lockstep=True)
    rec = harness.add(RecorderNode, output=str(tmp_path / "x.mcap"), topics=[HANDLES])
    assert harness.lockstep(script, [(rec, HANDLES)], frames=10) == 10
    assert rec.message_count(HANDLES) == 10 and not script.done


def test_spin_until_times_out_with_what_it_waited_for(harness):
    with pytest.raises(HarnessTimeout, match="the impossible"):
        harness.spin_until(lambda: False, timeout=0.2, what="the impossible")


def test_lockstep_without_consumer_times_out(harness, scenarios_dir):
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True)

    class Deaf:
        def message_count(self, topic):
            return 0

    with pytest.raises(HarnessTimeout, match="match"):
        harness.lockstep(script, [(Deaf(), HANDLES)], timeout=0.5)


def test_two_harnesses_in_one_process_are_independent(tmp_path, scenarios_dir):
    with Harness() as h1, Harness() as h2:
        s = h1.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True)
        r = h1.add(RecorderNode, output=str(tmp_path / "h1.mcap"), topics=[HANDLES])
        assert h1.lockstep(s, [(r, HANDLES)]) == 61
        assert h2.context is not h1.context and not h2.nodes
