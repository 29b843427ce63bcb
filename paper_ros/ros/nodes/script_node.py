"""Script node: plays a scenario file onto /paper/handles.

Parameters: ``scenario`` (path of a scenario YAML, required), ``rate`` (Hz,
0 = the scenario's), ``lockstep`` (publish only when ``step()`` is called,
for the harness), ``loop`` (start over at the end), ``wait_for_subscribers``
(hold the first frame until that many subscribers matched), ``stamp_origin``
('zero': stamps are scenario time, reproducible; 'clock': the node clock when
the first frame goes out, after any wait for subscribers, plus scenario time),
``frame_id``. A looping scenario's stamps go on increasing from one pass to
the next (a stamp that went back would be refused as stale).
"""
from __future__ import annotations

from builtin_interfaces.msg import Time
from paper_msgs.msg import Handles

from paper_ros.io.scenario import load_scenario
from paper_ros.ros.conversions import handles_to_msg
from paper_ros.ros.nodes.base import PaperNode, run_node
from paper_ros.ros.topics import HANDLES, STATE_QOS
from paper_ros.run.timeline import Timeline


class ScriptNode(PaperNode):
    def __init__(self, context=None, **params):
        super().__init__("paper_script", context=context, **params)
        path = self.param("scenario", "", "scenario YAML file")
        rate = self.param("rate", 0.0, "handle message rate in Hz (0: the scenario's)")
        self.lockstep = self.param("lockstep", False, "publish one frame per step() call")
        self.loop = self.param("loop", False, "restart the scenario at its end")
        self.wait_for_subscribers = self.param("wait_for_subscribers", 0, "subscribers to wait for")
        origin = self.param("stamp_origin", "zero", "'zero' or 'clock'")
        self.frame_id = self.param("frame_id", "world", "frame of the target poses")
        if not path:
            raise ValueError("script node: parameter 'scenario' (a scenario YAML path) is required")
        if origin not in ("zero", "clock"):
            raise ValueError(f"script node: stamp_origin must be 'zero' or 'clock', got {origin!r}")
        self.scenario = load_scenario(path)
        self.timeline = Timeline(self.scenario)
        self.rate = float(rate) or self.scenario.rate
        self.n_frames = int(self.scenario.duration * self.rate + 1e-9) + 1
        self._clock_stamps = origin == "clock"
        self._origin_ns = 0                    # clock mode: set when the first frame goes out
        self.publisher = self.create_publisher(Handles, HANDLES, STATE_QOS)
        self.frame = 0
        self.published = 0
        self.done = False
        self.get_logger().info(
            f"scenario {self.scenario.name!r}: {len(self.scenario.handles)} handles, "
            f"{self.scenario.duration:.3f} s, {self.n_frames} frames at {self.rate:g} Hz"
            + (" (lockstep)" if self.lockstep else ""))
        if not self.lockstep:
            self._timer = self.create_timer(1.0 / self.rate, self._tick)

    def published_count(self, topic: str = HANDLES) -> int:
        return self.published if topic == HANDLES else 0

    def step(self) -> bool:
        """Publish the next frame. False (nothing published) once the scenario ended."""
        if self.frame >= self.n_frames:
            if not self.loop:
                self.done = True
                return False
            self.frame = 0
            self._origin_ns += round(self.n_frames / self.rate * 1e9)     # the next pass, later
        if self.published == 0 and self._clock_stamps:
            self._origin_ns = self.get_clock().now().nanoseconds
        t = self.frame / self.rate
        ns = self._origin_ns + round(t * 1e9)
        stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        self.publisher.publish(handles_to_msg(self.timeline.at(t), stamp, self.published, self.frame_id))
        self.frame += 1
        self.published += 1
        return True

    def _tick(self) -> None:
        if self.done:
            return
        if self.published == 0 and self.publisher.get_subscription_count() < self.wait_for_subscribers:
            return
        if not self.step():
            self.get_logger().info(f"scenario {self.scenario.name!r} finished: {self.published} frames")


def main(args=None) -> int:
    return run_node(ScriptNode, args)
