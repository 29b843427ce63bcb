"""The script node publishes exactly the handle stream its scenario defines."""
from __future__ import annotations

import numpy as np
from paper_msgs.msg import Handles

from paper_ros.io.scenario import load_scenario
from paper_ros.ros.conversions import handles_from_msg
from paper_ros.ros.nodes.script_node import ScriptNode
from paper_ros.ros.topics import HANDLES, STATE_QOS
from paper_ros.run.timeline import Timeline


class Sink:
    """A consumer for the harness: counts and keeps what arrives on a topic."""

    def __init__(self, harness, topic, msg_type):
        from rclpy.node import Node

        self.node = Node("sink", context=harness.context)
        self.msgs = []
        self.node.create_subscription(msg_type, topic, self.msgs.append, STATE_QOS)
        harness.executor.add_node(self.node)
        self.topic = topic

    def message_count(self, topic):
        return len(self.msgs) if topic == self.topic else 0


def test_lockstep_stream_matches_keyframes(harness, scenarios_dir):
    path = scenarios_dir / "two_corner_lift.yaml"
    script = harness.add(ScriptNode, scenario=str(path), lockstep=True)
    sink = Sink(harness, HANDLES, Handles)
    n = harness.lockstep(script, [(sink, HANDLES)])
    sc = load_scenario(path)
    assert n == sc.frame_count == len(sink.msgs) == 181
    tl = Timeline(sc)
    for k, msg in enumerate(sink.msgs):
        assert msg.sequence == k
        t = k / sc.rate
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == round(t * 1e9)
        got = handles_from_msg(msg)
        want = tl.at(t)
        assert [h.id for h in got] == [h.id for h in want]
        for g, w in zip(got, want):
            assert np.array_equal(g.position, w.position) and g.grip == w.grip
            assert np.allclose(g.orientation, w.orientation)
    # The keyframes themselves: frame 60 is t = 1 s, frame 120 is t = 2 s.
    by_id = {h.id: h for h in handles_from_msg(sink.msgs[60])}
    assert np.allclose(by_id["left"].position, [0.01, 0.0, 0.04])
    assert np.allclose(by_id["right"].position, [0.09, 0.0, 0.04])
    last = {h.id: h for h in handles_from_msg(sink.msgs[-1])}
    assert np.allclose(last["left"].position, [0.02, 0.0, 0.05])
    assert last["right"].grip is False and last["left"].grip is True


def test_rate_override_resamples(harness, scenarios_dir):
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True, rate=10.0)
    sink = Sink(harness, HANDLES, Handles)
    assert harness.lockstep(script, [(sink, HANDLES)]) == 21  # 2 s at 10 Hz, t = 0 included
    assert [len(m.handles) for m in sink.msgs[:6]] == [1, 1, 1, 1, 1, 2]  # picker appears at 0.5 s


def test_timer_mode_plays_to_the_end(harness, scenarios_dir):
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), rate=200.0,
                         wait_for_subscribers=1)
    sink = Sink(harness, HANDLES, Handles)
    harness.spin_until(lambda: script.done and len(sink.msgs) == script.published, 20, "scenario end")
    assert script.published == 401
    assert [m.sequence for m in sink.msgs] == list(range(401))


def test_missing_scenario_parameter_is_an_error(harness):
    import pytest

    with pytest.raises(ValueError, match="scenario"):
        harness.add(ScriptNode)


def test_clock_stamps_start_when_the_first_frame_goes_out_and_a_loop_keeps_them_increasing(harness, scenarios_dir):
    """stamp_origin 'clock': a script that waited before its first frame (for subscribers)
    stamps from when it starts playing, so the stamps tell when each pose was meant to
    go out; a looping scenario's stamps go on increasing past its end."""
    import time

    sc = load_scenario(scenarios_dir / "regrip.yaml")
    script = harness.add(ScriptNode, scenario=str(scenarios_dir / "regrip.yaml"), lockstep=True, loop=True,
                         stamp_origin="clock")
    sink = Sink(harness, HANDLES, Handles)
    time.sleep(0.5)                                          # the wait before the first frame
    before = script.get_clock().now().nanoseconds
    harness.lockstep(script, [(sink, HANDLES)], frames=sc.frame_count + 5)
    stamps = [m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec for m in sink.msgs]
    assert len(stamps) == sc.frame_count + 5
    assert 0 <= stamps[0] - before < 0.2e9                   # not half a second in the past
    assert all(b > a for a, b in zip(stamps, stamps[1:]))    # across the loop too
    assert abs((stamps[sc.frame_count] - stamps[0]) * 1e-9 - sc.frame_count / sc.rate) < 1e-6
